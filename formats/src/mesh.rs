//! Triangle meshes from Wavefront OBJ (tobj) and glTF/GLB (gltf), in one plain type, with the
//! checks a renderer needs: finite vertices, indices in range, at least one triangle, normals
//! (the file's own, so hard edges stay hard; area-weighted where the file has none), texture
//! coordinates (OBJ `vt`, glTF `TEXCOORD_0`; finite, one per vertex) and the count of boundary
//! and non-manifold edges, since the radiance-map method assumes closed surfaces for
//! translucent objects.
//!
//! This module holds loading by extension, OBJ reading and the scene's mesh loader; `triangles`
//! holds the mesh type with its checks, normals and topology, and `gltf_file` reads glTF/GLB
//! geometry (hierarchy, accessors, buffers).

mod gltf_file;
#[cfg(test)]
pub(crate) use gltf_file::tests::glb;
mod triangles;

pub use gltf_file::{ALLOW_OUTSIDE_VAR, parse_gltf};
pub(crate) use gltf_file::{GltfFile, external_files, relative_file};
pub use triangles::{Mesh, Topology, area_weighted_normals};

use crate::error::{Error, Result};
use crate::{files, guard};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use triangles::{Uvs, check_elements, check_uvs, offset};

/// Loads an OBJ, glTF or GLB file by extension. The file must be a regular file (not a folder,
/// FIFO or device) of at most [`crate::limits::MAX_FILE_BYTES`].
pub fn load(path: &Path) -> Result<Mesh> {
    let ext = extension(path);
    if !matches!(ext.as_str(), "obj" | "gltf" | "glb") {
        return Err(Error::mesh(
            path,
            format!("unknown mesh extension \"{ext}\" (expected .obj, .gltf or .glb)"),
        ));
    }
    let bytes = files::read_regular(path)?;
    if ext == "obj" {
        parse_obj(&bytes, path)
    } else {
        let folder = path.parent().unwrap_or_else(|| Path::new("."));
        parse_gltf(&bytes, Some(folder), path)
    }
}

/// Parses OBJ bytes; `path` is only used in messages. Only geometry is read: `mtllib`
/// statements are ignored (Lucent's materials come from the scene), so an OBJ can never make
/// Lucent open another file. The file's `vn` normals and `vt` texture coordinates are kept (a
/// vertex with another normal or texture coordinate on another face is a separate vertex, so
/// hard edges stay hard and UV seams stay seams). OBJ's `vt` put v = 0 at the bottom of the
/// image; the mesh's [`Mesh::uvs`] put it at the top, so v is flipped. Objects of the file
/// without `vt` get (0, 0) where another object has texture coordinates, and so does an object
/// whose faces give `vt` at some corners only (its coordinates cannot be matched to its vertices;
/// its geometry is read as it always was).
pub fn parse_obj(bytes: &[u8], path: &Path) -> Result<Mesh> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _materials) = guard::decode(path, "OBJ", || {
        tobj::load_obj_buf(&mut std::io::Cursor::new(bytes), &options, |_| {
            Err(tobj::LoadError::OpenFileFailed)
        })
        .map_err(|e| Error::mesh(path, format!("OBJ: {e}")))
    })?;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut indices = Vec::new();
    let mut uvs = Uvs::default();
    for model in &models {
        let m = &model.mesh;
        let vertices = m.positions.len() / 3;
        check_elements(path, positions.len() + vertices, "vertices")?;
        check_elements(path, indices.len() + m.indices.len() / 3, "triangles")?;
        let base = positions.len() as u32;
        positions.extend(m.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        if m.normals.len() == m.positions.len() {
            normals.extend(m.normals.chunks_exact(3).map(|n| [n[0], n[1], n[2]]));
        } else {
            normals.resize(positions.len(), [0.0; 3]);
        }
        // tobj gives coordinates only to the vertices of corners with a vt index, so they
        // cannot be matched to the vertices when some corners have none.
        let part = if m.texcoords.len() != 2 * vertices {
            None
        } else {
            let bad =
                |e: String| Error::mesh(path, format!("OBJ: object \"{}\": vt: {e}", model.name));
            let vt: Vec<[f32; 2]> = m.texcoords.chunks_exact(2).map(|t| [t[0], t[1]]).collect();
            check_uvs(&vt).map_err(bad)?;
            Some(vt.into_iter().map(|[u, v]| [u, 1.0 - v]).collect())
        };
        uvs.push(part, vertices);
        indices.extend(m.indices.chunks_exact(3).map(|t| offset(t, base)));
    }
    let mut mesh = Mesh::with_normals(path, positions, normals, indices)?;
    mesh.uvs = uvs.finish();
    Ok(mesh)
}

/// One primitive of a glTF file, in the file's world coordinates (its node's transform and
/// every ancestor's applied), as `lucent import-gltf` writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GltfPrimitive {
    /// Index of the node in the file's `nodes`.
    pub node: usize,
    /// Index of the primitive in the node's mesh.
    pub index: usize,
}

/// A glTF file parsed while a glTF scene was loaded (its resolved path and the parse), kept in
/// the scene's [`crate::scene::SceneFile`] so that its mesh loader
/// ([`crate::scene::SceneFile::mesh_loader`]) does not parse it again.
#[derive(Clone, Default)]
pub struct ParsedGltf(pub(crate) Option<(std::path::PathBuf, Arc<GltfFile>)>);

impl std::fmt::Debug for ParsedGltf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("ParsedGltf")
            .field(&self.0.as_ref().map(|(path, _)| path))
            .finish()
    }
}

/// Loads the meshes of a scene's objects: a whole OBJ or glTF file, or one primitive of a glTF
/// file, parsing each glTF file once however many of its primitives the scene uses.
#[derive(Default)]
pub struct Loader {
    gltf: HashMap<std::path::PathBuf, Arc<GltfFile>>,
}

impl Loader {
    /// A loader that starts with an already parsed glTF file, so the meshes of that file come
    /// from that parse.
    pub(crate) fn with_parsed(parsed: &ParsedGltf) -> Loader {
        let mut loader = Loader::default();
        if let Some((path, file)) = &parsed.0 {
            loader.gltf.insert(path.clone(), file.clone());
        }
        loader
    }

    /// The mesh of `path`, or of its primitive `primitive` (glTF and GLB only).
    pub fn load(&mut self, path: &Path, primitive: Option<GltfPrimitive>) -> Result<Mesh> {
        let Some(p) = primitive else {
            return load(path);
        };
        if !matches!(extension(path).as_str(), "gltf" | "glb") {
            return Err(Error::mesh(
                path,
                "`primitive` selects a part of a glTF or GLB file, and this is not one",
            ));
        }
        let file = match self.gltf.entry(path.to_path_buf()) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(Arc::new(GltfFile::open(path)?))
            }
        };
        file.primitive(p.node, p.index, path)
    }
}

fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square of two triangles in object `square`, split along its diagonal's UV seam
    /// (corner 1 has two `vt`), and a triangle without `vt` in object `plain`.
    const OBJ: &str = "o square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
        vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.25\n\
        f 1/1 2/2 3/3\nf 1/5 3/3 4/4\n\
        o plain\nv 2 0 0\nv 3 0 0\nv 2 1 0\nf 5 6 7\n";

    #[test]
    fn obj_texture_coordinates_are_kept_with_v_flipped() {
        let m = parse_obj(OBJ.as_bytes(), Path::new("uv.obj")).unwrap();
        // Corner 1 with two texture coordinates is two vertices; the seam stays closed.
        assert_eq!(m.positions.len(), 8);
        let uvs = m.uvs.as_ref().unwrap();
        let expect = [
            ([0.0, 0.0, 0.0], [0.0, 1.0]),
            ([1.0, 0.0, 0.0], [1.0, 1.0]),
            ([1.0, 1.0, 0.0], [1.0, 0.0]),
            ([0.0, 0.0, 0.0], [0.5, 0.75]),
            ([0.0, 1.0, 0.0], [0.0, 0.0]),
            // The object without vt.
            ([2.0, 0.0, 0.0], [0.0, 0.0]),
        ];
        for (p, uv) in expect {
            assert!(
                m.positions
                    .iter()
                    .zip(uvs)
                    .any(|(q, t)| *q == p && *t == uv),
                "no vertex at {p:?} with uv {uv:?}: {:?}",
                m.positions.iter().zip(uvs).collect::<Vec<_>>()
            );
        }
        let t = m.topology();
        assert_eq!(
            (t.boundary_edges, t.non_manifold_edges),
            (7, 0),
            "the square's 4 sides and the triangle's 3"
        );
        let plain = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        assert_eq!(
            parse_obj(plain.as_bytes(), Path::new("p.obj")).unwrap().uvs,
            None
        );
    }

    #[test]
    fn bad_obj_texture_coordinates_name_the_file_and_vt() {
        // Some corners without vt: the geometry loads, without texture coordinates.
        let partial = OBJ.replace("f 1/5 3/3 4/4", "f 1 3 4");
        let mesh = parse_obj(partial.as_bytes(), Path::new("partial.obj")).expect("loads");
        let full = parse_obj(OBJ.as_bytes(), Path::new("full.obj")).expect("loads");
        assert_eq!(mesh.indices.len(), full.indices.len());
        let nan = OBJ.replace("vt 1 1\n", "vt 1 nan\n");
        let e = parse_obj(nan.as_bytes(), Path::new("nan.obj")).unwrap_err();
        let e = e.to_string();
        assert!(
            e.starts_with("nan.obj: ")
                && e.contains("vt: texture coordinate 2 = (1, NaN) is not finite"),
            "{e}"
        );
    }
}
