//! Triangle meshes from Wavefront OBJ (tobj) and glTF/GLB (gltf), in one plain type, with the
//! checks a renderer needs: finite vertices, indices in range, at least one triangle, normals
//! (the file's own, so hard edges stay hard; area-weighted where the file has none) and the
//! count of boundary and non-manifold edges, since the radiance-map method assumes closed
//! surfaces for translucent objects.
//!
//! This module holds loading by extension, OBJ reading and the scene's mesh loader; `triangles`
//! holds the mesh type with its checks, normals and topology, and `gltf_file` reads glTF/GLB
//! geometry (hierarchy, accessors, buffers).

mod gltf_file;
mod triangles;

pub use gltf_file::{ALLOW_OUTSIDE_VAR, parse_gltf};
pub(crate) use gltf_file::{GltfFile, external_files};
pub use triangles::{Mesh, Topology, area_weighted_normals};

use crate::error::{Error, Result};
use crate::{files, guard};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use triangles::{check_elements, offset};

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
/// Lucent open another file. The file's `vn` normals are kept (a vertex with another normal on
/// another face is a separate vertex, so hard edges stay hard).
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
    for model in &models {
        let m = &model.mesh;
        check_elements(path, positions.len() + m.positions.len() / 3, "vertices")?;
        check_elements(path, indices.len() + m.indices.len() / 3, "triangles")?;
        let base = positions.len() as u32;
        positions.extend(m.positions.chunks_exact(3).map(|p| [p[0], p[1], p[2]]));
        if m.normals.len() == m.positions.len() {
            normals.extend(m.normals.chunks_exact(3).map(|n| [n[0], n[1], n[2]]));
        } else {
            normals.resize(positions.len(), [0.0; 3]);
        }
        indices.extend(m.indices.chunks_exact(3).map(|t| offset(t, base)));
    }
    Mesh::with_normals(path, positions, normals, indices)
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
