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
    /// Texture coordinates, one per position, in glTF's convention: (0, 0) is the image's
    /// top-left corner (where its first row starts) and v grows downwards. `None` where the file
    /// gives none, rather than an empty list, so a mesh cannot claim coordinates for some of
    /// its vertices only.
    pub uvs: Option<Vec<[f32; 2]>>,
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
    /// Builds a mesh from positions and triangles, checking them and computing normals; it has
    /// no texture coordinates.
    pub fn new(path: &Path, positions: Vec<[f32; 3]>, indices: Vec<[u32; 3]>) -> Result<Mesh> {
        let mut mesh = Mesh {
            positions,
            normals: Vec::new(),
            indices,
            uvs: None,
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
            uvs: None,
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

    /// Counts boundary and non-manifold edges between welded vertices: vertices whose positions
    /// agree within a millionth of the mesh's largest coordinate are one point. A file splits a
    /// vertex where its normal or texture coordinates change (a hard edge, a UV seam) and the
    /// surface stays closed there, so only positions identify the surface's points; a real crack
    /// (positions further apart) still counts as a boundary.
    pub fn topology(&self) -> Topology {
        let ids = weld(&self.positions);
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

/// Largest distance between two positions that [`weld`] takes for one point, relative to the
/// largest coordinate of the mesh: about eight f32 rounding steps of that coordinate, so a seam
/// vertex that an exporter computed twice (a sphere's `sin(2 pi)` beside its `sin(0)`) is one
/// point, and two vertices a hundredth of a millimetre apart on a metre-sized mesh are two.
const WELD_TOLERANCE: f32 = 1e-6;

/// Each vertex's welded vertex: the earliest vertex kept as a point of its own whose position
/// lies within the tolerance of this one's in every coordinate ([`WELD_TOLERANCE`] times the
/// largest absolute coordinate), else itself, which is then kept. Positions are hashed on a
/// grid of cells twice the tolerance wide, so the vertices within the tolerance of a position
/// lie in at most two cells per axis and every vertex looks at no more than eight cells. A chain of vertices each within the
/// tolerance of the next but not of the first stays several points: the tolerance only absorbs
/// rounding, it does not close gaps.
fn weld(positions: &[[f32; 3]]) -> Vec<u32> {
    let largest = positions
        .iter()
        .flatten()
        .fold(0.0f32, |m, c| m.max(c.abs()));
    let tolerance = WELD_TOLERANCE * largest;
    // Every position is the origin when the tolerance is 0; any cell size then does.
    let cell = if tolerance > 0.0 {
        2.0 * f64::from(tolerance)
    } else {
        1.0
    };
    let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut ids = Vec::with_capacity(positions.len());
    for (i, p) in positions.iter().enumerate() {
        let x = p.map(|c| f64::from(c) / cell);
        // Per axis, the cells of x - 1/2 and x + 1/2 (in cell widths: the tolerance).
        let span = x.map(|c| [(c - 0.5).floor() as i64, (c + 0.5).floor() as i64]);
        let near = |q: &[f32; 3]| (0..3).all(|k| (q[k] - p[k]).abs() <= tolerance);
        let mut found: Option<u32> = None;
        for a in span[0] {
            for b in span[1] {
                for c in span[2] {
                    for &j in cells.get(&[a, b, c]).into_iter().flatten() {
                        if near(&positions[j as usize]) && found.is_none_or(|f| j < f) {
                            found = Some(j);
                        }
                    }
                }
            }
        }
        ids.push(found.unwrap_or_else(|| {
            cells
                .entry(x.map(|c| c.floor() as i64))
                .or_default()
                .push(i as u32);
            i as u32
        }));
    }
    ids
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

/// Checks that every texture coordinate a file gives is finite (the readers match their count
/// to the vertices, each in its file's terms). The message names neither the file nor the
/// attribute; the reader adds both.
pub(super) fn check_uvs(uvs: &[[f32; 2]]) -> std::result::Result<(), String> {
    match uvs.iter().position(|t| !t.iter().all(|c| c.is_finite())) {
        Some(i) => Err(format!(
            "texture coordinate {i} = ({}, {}) is not finite",
            uvs[i][0], uvs[i][1]
        )),
        None => Ok(()),
    }
}

/// The texture coordinates of a mesh merged from parts (OBJ objects, glTF primitives) of which
/// some may have none: those get (0, 0), and the mesh has coordinates if any part has, so a
/// file whose textured and untextured parts make one mesh keeps the textured parts'.
#[derive(Default)]
pub(super) struct Uvs {
    uvs: Vec<[f32; 2]>,
    any: bool,
}

impl Uvs {
    /// Appends a part of `vertices` vertices with its coordinates, checked by the reader.
    pub(super) fn push(&mut self, part: Option<Vec<[f32; 2]>>, vertices: usize) {
        match part {
            Some(uvs) => {
                self.any = true;
                self.uvs.extend(uvs);
            }
            None => self.uvs.resize(self.uvs.len() + vertices, [0.0; 2]),
        }
    }

    pub(super) fn finish(self) -> Option<Vec<[f32; 2]>> {
        self.any.then_some(self.uvs)
    }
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

    /// A cube with corners at +-1 as textured files store it: four vertices per face with the face's normal,
    /// `skip` faces left out (in the order -x, +x, -y, +y, -z, +z).
    fn split_cube(skip: &[usize]) -> Mesh {
        let (mut p, mut n, mut t) = (Vec::new(), Vec::new(), Vec::new());
        for face in (0..6).filter(|f| !skip.contains(f)) {
            let (axis, s) = (face / 2, if face % 2 == 0 { -1.0 } else { 1.0 });
            let base = p.len() as u32;
            // The face's two other axes, in the order whose cross product is +axis; a -axis
            // face walks its corners the other way round, so both are counter-clockwise.
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
            for k in 0..4 {
                let (a, b) = corners[if s > 0.0 { k } else { 3 - k }];
                let mut q = [0.0f32; 3];
                (q[axis], q[u], q[v]) = (s, a, b);
                p.push(q);
                let mut normal = [0.0f32; 3];
                normal[axis] = s;
                n.push(normal);
            }
            t.extend([[base, base + 1, base + 2], [base, base + 2, base + 3]]);
        }
        Mesh::with_normals(Path::new("cube"), p, n, t).unwrap()
    }

    #[test]
    fn split_normals_and_uv_seams_keep_a_surface_closed() {
        let cube = split_cube(&[]);
        assert_eq!(cube.positions.len(), 24);
        assert_eq!(
            cube.normals[0],
            [-1.0, 0.0, 0.0],
            "the file's normals are kept"
        );
        assert!(cube.topology().is_closed(), "{:?}", cube.topology());
        // A UV sphere as exporters write it: every ring has a first and a last vertex on the
        // seam (longitude 0 and 2 pi, computed separately, so not bitwise equal) and each pole
        // is one vertex per segment (the south pole's `sin(pi)` is not exactly 0 either).
        let (rings, segments) = (8u32, 12u32);
        let mut p = Vec::new();
        for i in 0..=rings {
            let theta = std::f32::consts::PI * i as f32 / rings as f32;
            for j in 0..=segments {
                let phi = std::f32::consts::TAU * j as f32 / segments as f32;
                p.push([
                    theta.sin() * phi.cos(),
                    theta.cos(),
                    theta.sin() * phi.sin(),
                ]);
            }
        }
        let at = |i: u32, j: u32| i * (segments + 1) + j;
        assert!(
            (1..rings).any(|i| p[at(i, 0) as usize] != p[at(i, segments) as usize]),
            "the seam's positions should differ by rounding"
        );
        let mut t = Vec::new();
        for i in 0..rings {
            for j in 0..segments {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                if i > 0 {
                    t.push([a, d, c]);
                }
                if i + 1 < rings {
                    t.push([a, c, b]);
                }
            }
        }
        let sphere = Mesh::new(Path::new("sphere"), p, t).unwrap();
        assert_eq!(sphere.topology().degenerate_triangles, 0);
        assert!(sphere.topology().is_closed(), "{:?}", sphere.topology());
        for t in &sphere.indices {
            let [a, b, c] = t.map(|i| sphere.positions[i as usize]);
            let n = cross(sub(b, a), sub(c, a));
            assert!(
                (0..3).map(|k| a[k] * n[k]).sum::<f32>() > 0.0,
                "inward: {t:?}"
            );
        }
    }

    #[test]
    fn holes_and_cracks_still_open_a_split_surface() {
        assert_eq!(split_cube(&[5]).topology().boundary_edges, 4);
        // The +z face moved out by 1e-4, a hundred times the weld tolerance at coordinates of
        // 1: a crack along its four edges and the four edges of its neighbours.
        let mut cracked = split_cube(&[]);
        for q in &mut cracked.positions[20..] {
            q[2] += 1e-4;
        }
        let t = cracked.topology();
        assert_eq!((t.boundary_edges, t.non_manifold_edges), (8, 0));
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
