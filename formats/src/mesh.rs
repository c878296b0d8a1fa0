//! Triangle meshes from Wavefront OBJ (tobj) and glTF/GLB (gltf), in one plain type, with the
//! checks a renderer needs: finite vertices, indices in range, at least one triangle, normals
//! (area-weighted when the file has none) and the count of boundary and non-manifold edges,
//! since the radiance-map method assumes closed surfaces for translucent objects.

use crate::error::{Error, Result};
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

/// Edge statistics of a mesh's index buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Topology {
    /// Edges used by exactly one triangle (holes).
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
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

    fn validate(&self, path: &Path) -> Result<()> {
        if self.indices.is_empty() {
            return Err(Error::mesh(path, "no triangles"));
        }
        if let Some((i, p)) = self
            .positions
            .iter()
            .enumerate()
            .find(|(_, p)| !p.iter().all(|v| v.is_finite()))
        {
            return Err(Error::mesh(
                path,
                format!("vertex {i} is not finite: {p:?}"),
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
    /// boundary, as it does for the renderer's rasterised surfaces).
    pub fn topology(&self) -> Topology {
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &self.indices {
            let v = *t;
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
        }
    }
}

/// Loads an OBJ, glTF or GLB file by extension.
pub fn load(path: &Path) -> Result<Mesh> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "obj" => load_obj(path),
        "gltf" | "glb" => load_gltf(path),
        _ => Err(Error::mesh(
            path,
            format!("unknown mesh extension \"{ext}\" (expected .obj, .gltf or .glb)"),
        )),
    }
}

fn load_obj(path: &Path) -> Result<Mesh> {
    if !path.is_file() {
        return Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "file not found"),
        ));
    }
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _materials) =
        tobj::load_obj(path, &options).map_err(|e| Error::mesh(path, format!("OBJ: {e}")))?;
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for model in &models {
        let m = &model.mesh;
        let base = positions.len() as u32;
        positions.extend(m.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        indices.extend(
            m.indices
                .chunks_exact(3)
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
    }
    Mesh::new(path, positions, indices)
}

fn load_gltf(path: &Path) -> Result<Mesh> {
    let (doc, buffers, _images) =
        gltf::import(path).map_err(|e| Error::mesh(path, format!("glTF: {e}")))?;
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| Error::mesh(path, "glTF file has no scene"))?;
    let mut stack: Vec<(gltf::Node, [[f32; 4]; 4])> =
        scene.nodes().map(|n| (n, IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let world = mat_mul(&parent, &node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                if prim.mode() != gltf::mesh::Mode::Triangles {
                    continue;
                }
                let reader = prim.reader(|b| Some(&buffers[b.index()]));
                let Some(pos) = reader.read_positions() else {
                    continue;
                };
                let base = positions.len() as u32;
                positions.extend(pos.map(|p| transform_point(&world, p)));
                let count = positions.len() as u32 - base;
                let idx: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..count).collect(),
                };
                indices.extend(
                    idx.chunks_exact(3)
                        .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
                );
            }
        }
        stack.extend(node.children().map(|c| (c, world)));
    }
    Mesh::new(path, positions, indices)
}

const IDENTITY: [[f32; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Column-major 4x4 product a * b (glTF's layout).
fn mat_mul(a: &[[f32; 4]; 4], b: &[[f32; 4]; 4]) -> [[f32; 4]; 4] {
    std::array::from_fn(|col| {
        std::array::from_fn(|row| (0..4).map(|k| a[k][row] * b[col][k]).sum())
    })
}

fn transform_point(m: &[[f32; 4]; 4], p: [f32; 3]) -> [f32; 3] {
    std::array::from_fn(|row| m[0][row] * p[0] + m[1][row] * p[1] + m[2][row] * p[2] + m[3][row])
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

    /// One triangle in a node scaled by 2 and moved to z = 5: the loader applies node transforms.
    const GLTF_TRIANGLE: &str = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "translation": [0, 0, 5], "scale": [2, 2, 2]}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}], "buffers": [{"byteLength": 44, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA="}], "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}], "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}, {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]}"#;

    #[test]
    fn gltf_triangle_loads_with_node_transform() {
        let dir = std::env::temp_dir().join(format!("lucent-gltf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("tri.gltf");
        std::fs::write(&path, GLTF_TRIANGLE).unwrap();
        let m = load(&path).unwrap();
        assert_eq!(m.indices, vec![[0, 1, 2]]);
        assert_eq!(
            m.positions,
            vec![[0.0, 0.0, 5.0], [2.0, 0.0, 5.0], [0.0, 2.0, 5.0]]
        );
        assert_eq!(m.normals[0], [0.0, 0.0, 1.0]);
        std::fs::remove_dir_all(&dir).unwrap();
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
        assert!(e.to_string().contains("vertex 2 is not finite"), "{e}");
    }
}
