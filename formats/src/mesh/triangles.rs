//! The mesh type, an indexed triangle list checked when it is built, and what is computed from
//! its triangles: normals, bounds, area and the edge topology.

use crate::error::{Error, Result};
use crate::limits;
use std::collections::HashMap;
use std::path::Path;

/// An indexed triangle mesh in its file's coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<[f32; 3]>,
    /// Counter-clockwise triangles (outward normals by the right-hand rule).
    pub indices: Vec<[u32; 3]>,
}

/// Edge statistics of a mesh's index buffer, and its triangles that cover no area.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Topology {
    /// Edges used by exactly one triangle (holes).
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Triangles of zero area: a repeated index, or positions that coincide or lie on one line
    /// (a node scaled by 0 flattens every triangle of its mesh). They cover no pixel.
    pub degenerate_triangles: usize,
}

impl Topology {
    pub fn is_closed(&self) -> bool {
        self.boundary_edges == 0 && self.non_manifold_edges == 0
    }
}

impl Mesh {
    /// Builds a mesh from positions and triangles, checking them and computing normals.
    pub fn new(path: &Path, positions: Vec<[f32; 3]>, indices: Vec<[u32; 3]>) -> Result<Mesh> {
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            indices,
        };
        mesh.validate(path)?;
        mesh.normals = area_weighted_normals(&mesh.positions, &mesh.indices);
        Ok(mesh)
    }

    /// Builds a mesh from positions, the file's normals (one per position) and triangles,
    /// checking them (one normal per position). The file's normals are kept, normalised; a vertex whose normal is zero or
    /// not finite (the file gives none) gets the area-weighted normal of [`Mesh::new`].
    pub fn with_normals(
        path: &Path,
        positions: Vec<[f32; 3]>,
        normals: Vec<[f32; 3]>,
        indices: Vec<[u32; 3]>,
    ) -> Result<Mesh> {
        if normals.len() != positions.len() {
            return Err(Error::mesh(
                path,
                format!(
                    "{} normals for {} vertices (expected one per vertex)",
                    normals.len(),
                    positions.len()
                ),
            ));
        }
        let mut mesh = Mesh {
            positions,
            normals,
            indices,
        };
        mesh.validate(path)?;
        let usable = |n: &[f32; 3]| n.iter().all(|c| c.is_finite()) && len(*n) > 1e-6;
        if !mesh.normals.iter().all(usable) {
            let computed = area_weighted_normals(&mesh.positions, &mesh.indices);
            for (n, c) in mesh.normals.iter_mut().zip(computed) {
                if !usable(n) {
                    *n = c;
                }
            }
        }
        for n in &mut mesh.normals {
            let l = len(*n);
            *n = n.map(|c| c / l);
        }
        Ok(mesh)
    }

    fn validate(&self, path: &Path) -> Result<()> {
        if self.indices.is_empty() {
            return Err(Error::mesh(path, "no triangles"));
        }
        if let Some((i, p)) = self
            .positions
            .iter()
            .enumerate()
            .find(|(_, p)| !limits::within(p, limits::MAX_COORDINATE))
        {
            return Err(Error::mesh(
                path,
                format!(
                    "vertex {i} = {} is not finite or not within {:e} of the origin",
                    limits::show3(p),
                    limits::MAX_COORDINATE
                ),
            ));
        }
        let n = self.positions.len();
        if let Some((t, tri)) = self
            .indices
            .iter()
            .enumerate()
            .find(|(_, tri)| tri.iter().any(|&i| i as usize >= n))
        {
            return Err(Error::mesh(
                path,
                format!("triangle {t} has index out of range: {tri:?} with {n} vertices"),
            ));
        }
        Ok(())
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in &self.positions {
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        (lo, hi)
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        self.indices
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.positions[i as usize]);
                0.5 * len(cross(sub(b, a), sub(c, a))) as f64
            })
            .sum()
    }

    /// Counts boundary and non-manifold edges of the index buffer (the usual definition: vertices
    /// are identified by index, so a crack between coincident but distinct vertices counts as a
    /// boundary, as it does for the renderer's rasterised surfaces). Vertices at one position
    /// with different normals are one vertex here: a file splits them for a hard edge, not a
    /// crack.
    pub fn topology(&self) -> Topology {
        let mut first: HashMap<[u32; 3], u32> = HashMap::new();
        let ids: Vec<u32> = (0..self.positions.len() as u32)
            .map(|i| {
                let key = self.positions[i as usize].map(|v| (v + 0.0).to_bits());
                let j = *first.entry(key).or_insert(i);
                if self.normals.get(j as usize) == self.normals.get(i as usize) {
                    i
                } else {
                    j
                }
            })
            .collect();
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &self.indices {
            let v = t.map(|i| ids[i as usize]);
            if v[0] == v[1] || v[1] == v[2] || v[0] == v[2] {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (v[k], v[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        Topology {
            boundary_edges: edges.values().filter(|&&c| c == 1).count(),
            non_manifold_edges: edges.values().filter(|&&c| c > 2).count(),
            degenerate_triangles: self
                .indices
                .iter()
                .filter(|t| is_degenerate(t.map(|i| self.positions[i as usize])))
                .count(),
        }
    }
}

/// Whether a triangle has no area: its edge vectors' cross product vanishes against their
/// lengths (the sine of the angle between them is below 1e-7, near the f32 rounding of a
/// position), which covers coincident positions and three points on a line alike.
fn is_degenerate([a, b, c]: [[f32; 3]; 3]) -> bool {
    let (e1, e2) = (sub(b, a), sub(c, a));
    len(cross(e1, e2)) <= 1e-7 * len(e1) * len(e2)
}

pub(super) fn check_elements(path: &Path, n: usize, what: &str) -> Result<()> {
    if n > limits::MAX_MESH_ELEMENTS {
        return Err(Error::mesh(
            path,
            format!("more than {} {what}", limits::MAX_MESH_ELEMENTS),
        ));
    }
    Ok(())
}

/// A triangle's indices moved past the `base` vertices of earlier parts; an index that would
/// overflow saturates, so [`Mesh::new`] reports it as out of range.
pub(super) fn offset(t: &[u32], base: u32) -> [u32; 3] {
    [0, 1, 2].map(|k| t[k].saturating_add(base))
}

/// Vertex normals as the area-weighted average of the adjacent face normals (the unnormalised
/// cross product is twice the area, so summing it weights by area). Vertices at the same
/// position share a normal, so seams in the index buffer do not show as creases.
pub fn area_weighted_normals(positions: &[[f32; 3]], indices: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut weld: HashMap<[u32; 3], usize> = HashMap::new();
    let ids: Vec<usize> = positions
        .iter()
        .map(|p| {
            let next = weld.len();
            *weld.entry(p.map(|v| (v + 0.0).to_bits())).or_insert(next)
        })
        .collect();
    let mut acc = vec![[0.0f32; 3]; weld.len()];
    for t in indices {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        for &i in t {
            let s = &mut acc[ids[i as usize]];
            for k in 0..3 {
                s[k] += n[k];
            }
        }
    }
    ids.iter()
        .map(|&i| {
            let n = acc[i];
            let l = len(n);
            if l > 0.0 {
                [n[0] / l, n[1] / l, n[2] / l]
            } else {
                [0.0, 1.0, 0.0]
            }
        })
        .collect()
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn len(a: [f32; 3]) -> f32 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        (
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
    }

    #[test]
    fn closed_tetrahedron_has_outward_normals() {
        let (p, i) = tetra();
        let m = Mesh::new(Path::new("t"), p, i).unwrap();
        assert!(m.topology().is_closed());
        let n = m.normals[0];
        assert!(
            n.iter().all(|&v| v < 0.0),
            "origin normal should point outward: {n:?}"
        );
    }

    #[test]
    fn open_and_non_manifold_edges_are_counted() {
        let (p, mut i) = tetra();
        i.pop();
        let m = Mesh::new(Path::new("t"), p.clone(), i).unwrap();
        assert_eq!(m.topology().boundary_edges, 3);
        let (_, mut i) = tetra();
        i.push([0, 1, 2]);
        let m = Mesh::new(Path::new("t"), p, i).unwrap();
        assert_eq!(m.topology().non_manifold_edges, 3);
    }

    #[test]
    fn zero_area_triangles_are_counted() {
        let (p, i) = tetra();
        assert_eq!(
            Mesh::new(Path::new("t"), p.clone(), i.clone())
                .unwrap()
                .topology()
                .degenerate_triangles,
            0
        );
        // A repeated index, three points on a line, and the whole mesh scaled by zero.
        let mut line = p.clone();
        line.push([2.0, 0.0, 0.0]);
        let m = Mesh::new(Path::new("t"), line, vec![[0, 0, 1], [0, 1, 4], [0, 2, 1]]).unwrap();
        assert_eq!(m.topology().degenerate_triangles, 2);
        let flat = vec![[0.0; 3]; 4];
        let m = Mesh::new(Path::new("t"), flat, i).unwrap();
        assert_eq!(m.topology().degenerate_triangles, 4);
    }

    #[test]
    fn bad_meshes_are_refused() {
        let (mut p, i) = tetra();
        let e = Mesh::new(Path::new("a.obj"), p.clone(), vec![[0, 1, 9]]).unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
        let e = Mesh::new(Path::new("a.obj"), p.clone(), vec![]).unwrap_err();
        assert!(e.to_string().contains("no triangles"), "{e}");
        p[2][1] = f32::NAN;
        let e = Mesh::new(Path::new("a.obj"), p, i).unwrap_err();
        assert!(
            e.to_string()
                .contains("vertex 2 = (0, NaN, 0) is not finite"),
            "{e}"
        );
    }
}
