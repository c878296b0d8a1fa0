//! glTF and GLB geometry: the document and its buffers (GLB chunk, `data:` URIs or regular files
//! in its folder), the node hierarchy walked to world matrices (trees only), and every accessor
//! checked to lie inside its buffer before it is read.
//!
//! A file downloaded from anywhere must not make Lucent read any file of the machine, so an
//! external buffer's URI must stay inside the glTF file's folder (no absolute path, no `..` out
//! of it, no symbolic link leading out) unless [`ALLOW_OUTSIDE_VAR`] is set to `1`.

use super::triangles::{Mesh, Uvs, check_elements, check_uvs, offset};
use crate::error::{Error, Result};
use crate::gltf_extensions::reads_extension;
use crate::{files, guard};
use std::path::{Component, Path, PathBuf};

/// The environment variable that, set to `1`, lets glTF buffer URIs name files outside the glTF
/// file's folder (absolute paths, `..` above the folder, links leading out of it).
pub const ALLOW_OUTSIDE_VAR: &str = "LUCENT_GLTF_ALLOW_OUTSIDE";

/// Parses glTF (JSON) or GLB bytes into one mesh: every triangle primitive of the file's scene,
/// in world coordinates, merged; external buffers are resolved against `folder` (none: only
/// embedded buffers are allowed). See [`GltfFile::parse`] for what is checked.
pub fn parse_gltf(bytes: &[u8], folder: Option<&Path>, path: &Path) -> Result<Mesh> {
    let file = GltfFile::parse(bytes, folder, path)?;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut indices = Vec::new();
    let mut uvs = Uvs::default();
    for &(node, _) in &file.nodes {
        let Some(mesh) = file.gltf.document.nodes().nth(node).and_then(|n| n.mesh()) else {
            continue;
        };
        for prim in mesh.primitives() {
            if prim.mode() != gltf::mesh::Mode::Triangles
                || prim.get(&gltf::Semantic::Positions).is_none()
            {
                continue;
            }
            let part = file.primitive_parts(node, prim.index(), path)?;
            check_elements(path, positions.len() + part.positions.len(), "vertices")?;
            check_elements(path, indices.len() + part.indices.len(), "triangles")?;
            let base = positions.len() as u32;
            uvs.push(part.uvs, part.positions.len());
            positions.extend(part.positions);
            normals.extend(part.normals);
            indices.extend(part.indices.iter().map(|t| offset(t, base)));
        }
    }
    let mut mesh = Mesh::with_normals(path, positions, normals, indices)?;
    mesh.uvs = uvs.finish();
    Ok(mesh)
}

/// A parsed glTF or GLB file: its document, its buffers, and the nodes of its scene (the default
/// scene, else the first) with their world matrices, parents before children.
pub(crate) struct GltfFile {
    pub(crate) gltf: gltf::Gltf,
    buffers: Vec<Vec<u8>>,
    /// The files the external buffers were read from (inputs of a command reading the file).
    pub(crate) external: Vec<PathBuf>,
    /// The scene's index in the file's `scenes`.
    pub(crate) scene: usize,
    /// `(node index, world matrix)` in depth-first order from the scene's roots.
    pub(crate) nodes: Vec<(usize, glam::Mat4)>,
}

/// One primitive's vertices and triangles in world coordinates; a zero normal stands for a
/// vertex the file gives no normal (see [`Mesh::with_normals`]).
pub(crate) struct Part {
    pub(crate) positions: Vec<[f32; 3]>,
    pub(crate) normals: Vec<[f32; 3]>,
    pub(crate) indices: Vec<[u32; 3]>,
    /// TEXCOORD_0, checked (one per position, finite); `None` where the primitive has none.
    pub(crate) uvs: Option<Vec<[f32; 2]>>,
}

impl GltfFile {
    /// Reads a glTF or GLB file; external buffers are looked up beside it.
    pub(crate) fn open(path: &Path) -> Result<GltfFile> {
        let bytes = files::read_regular(path)?;
        let folder = path.parent().unwrap_or_else(|| Path::new("."));
        GltfFile::parse(&bytes, Some(folder), path)
    }

    /// Parses glTF (JSON) or GLB bytes; external buffers are resolved against `folder` (none:
    /// only embedded buffers are allowed). Images are never read. The node hierarchy must be a
    /// forest (glTF 2.0, section 3.5.3).
    pub(crate) fn parse(bytes: &[u8], folder: Option<&Path>, path: &Path) -> Result<GltfFile> {
        let bad = |m: String| Error::mesh(path, format!("glTF: {m}"));
        let gltf = guard::decode(path, "glTF", || {
            let gltf =
                gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| bad(e.to_string()))?;
            validate(&gltf).map_err(|e| bad(e.to_string()))?;
            Ok(gltf)
        })?;
        let (buffers, external) = gltf_buffers(&gltf, folder, path)?;
        let doc = &gltf.document;
        let scene = doc
            .default_scene()
            .or_else(|| doc.scenes().next())
            .ok_or_else(|| bad("the file has no scene".into()))?;
        let mut seen = vec![false; doc.nodes().count()];
        let mut stack = Vec::new();
        let roots: Vec<gltf::Node> = scene.nodes().collect();
        for n in roots.into_iter().rev() {
            visit(n, glam::Mat4::IDENTITY, &mut seen, &mut stack, path)?;
        }
        let mut nodes = Vec::new();
        while let Some((node, parent)) = stack.pop() {
            let local = glam::Mat4::from_cols_array_2d(&node.transform().matrix());
            let world = parent * local;
            nodes.push((node.index(), world));
            let children: Vec<gltf::Node> = node.children().collect();
            for c in children.into_iter().rev() {
                visit(c, world, &mut seen, &mut stack, path)?;
            }
        }
        let scene = scene.index();
        Ok(GltfFile {
            gltf,
            buffers,
            external,
            scene,
            nodes,
        })
    }

    /// The world matrix of node `node`, if it is in the scene.
    pub(crate) fn world(&self, node: usize) -> Option<glam::Mat4> {
        self.nodes.iter().find(|(n, _)| *n == node).map(|(_, m)| *m)
    }

    /// Primitive `index` of node `node`'s mesh as a checked mesh in world coordinates.
    pub(crate) fn primitive(&self, node: usize, index: usize, path: &Path) -> Result<Mesh> {
        let part = self.primitive_parts(node, index, path)?;
        let mut mesh = Mesh::with_normals(path, part.positions, part.normals, part.indices)?;
        mesh.uvs = part.uvs;
        Ok(mesh)
    }

    /// Reads primitive `index` of node `node`'s mesh: positions moved by the node's world matrix,
    /// the file's normals (if any) by its inverse transpose, and the triangles turned around
    /// where the matrix mirrors (a negative determinant, glTF 2.0 section 3.7.4), so they stay
    /// counter-clockwise, and TEXCOORD_0 as it is (float, or unsigned byte or short normalised
    /// to [0, 1]; the other sets are listed as ignored by the scene conversion). Only plain
    /// accessors of the types the specification allows are read.
    pub(crate) fn primitive_parts(&self, node: usize, index: usize, path: &Path) -> Result<Part> {
        use gltf::accessor::{DataType, Dimensions};
        let bad = |m: String| Error::mesh(path, format!("glTF: node {node}: {m}"));
        let world = self
            .world(node)
            .ok_or_else(|| bad("is not in the file's scene".into()))?;
        let n = self
            .gltf
            .document
            .nodes()
            .nth(node)
            .ok_or_else(|| bad("does not exist".into()))?;
        let mesh = n.mesh().ok_or_else(|| bad("has no mesh".into()))?;
        let bad = |m: String| bad(format!("mesh {} primitive {index}: {m}", mesh.index()));
        let prim = mesh.primitives().nth(index).ok_or_else(|| {
            bad(format!(
                "does not exist (the mesh has {} primitives)",
                mesh.primitives().count()
            ))
        })?;
        if prim.mode() != gltf::mesh::Mode::Triangles {
            return Err(bad(format!("mode {:?} (expected Triangles)", prim.mode())));
        }
        let pos = prim
            .get(&gltf::Semantic::Positions)
            .ok_or_else(|| bad("has no POSITION attribute".into()))?;
        check_accessor(&pos, &self.buffers, &[DataType::F32], Dimensions::Vec3)
            .map_err(|m| bad(format!("POSITION accessor {}: {m}", pos.index())))?;
        check_elements(path, pos.count(), "vertices")?;
        let normal_acc = prim.get(&gltf::Semantic::Normals);
        if let Some(a) = &normal_acc {
            check_accessor(a, &self.buffers, &[DataType::F32], Dimensions::Vec3)
                .map_err(|m| bad(format!("NORMAL accessor {}: {m}", a.index())))?;
            if a.count() != pos.count() {
                return Err(bad(format!(
                    "NORMAL accessor {} has {} elements for {} positions",
                    a.index(),
                    a.count(),
                    pos.count()
                )));
            }
        }
        let uv_acc = prim.get(&gltf::Semantic::TexCoords(0));
        if let Some(a) = &uv_acc {
            let what = format!("TEXCOORD_0 accessor {}", a.index());
            check_accessor(
                a,
                &self.buffers,
                &[DataType::F32, DataType::U8, DataType::U16],
                Dimensions::Vec2,
            )
            .map_err(|m| bad(format!("{what}: {m}")))?;
            if a.data_type() != DataType::F32 && !a.normalized() {
                return Err(bad(format!(
                    "{what}: component type {:?} is not normalized (glTF allows texture coordinates as floats or as normalized unsigned bytes or shorts)",
                    a.data_type()
                )));
            }
            if a.count() != pos.count() {
                return Err(bad(format!(
                    "{what} has {} elements for {} positions",
                    a.count(),
                    pos.count()
                )));
            }
        }
        let idx_acc = prim.indices();
        if let Some(a) = &idx_acc {
            check_accessor(
                a,
                &self.buffers,
                &[DataType::U8, DataType::U16, DataType::U32],
                Dimensions::Scalar,
            )
            .map_err(|m| bad(format!("index accessor {}: {m}", a.index())))?;
            check_elements(path, a.count() / 3, "triangles")?;
        }
        let reader = prim.reader(|b| self.buffers.get(b.index()).map(Vec::as_slice));
        let read = reader
            .read_positions()
            .ok_or_else(|| bad("positions could not be read".into()))?;
        let positions: Vec<[f32; 3]> = read
            .map(|p| world.transform_point3(glam::Vec3::from(p)).to_array())
            .collect();
        let normal_matrix = glam::Mat3::from_mat4(world).inverse().transpose();
        let normals: Vec<[f32; 3]> = match reader.read_normals() {
            Some(read) => read
                .map(|v| {
                    (normal_matrix * glam::Vec3::from(v))
                        .normalize_or_zero()
                        .to_array()
                })
                .collect(),
            None if normal_acc.is_none() => vec![[0.0; 3]; positions.len()],
            None => return Err(bad("normals could not be read".into())),
        };
        let uvs = match (reader.read_tex_coords(0), &uv_acc) {
            (Some(read), Some(a)) => {
                let uvs: Vec<[f32; 2]> = read.into_f32().collect();
                check_uvs(&uvs)
                    .map_err(|m| bad(format!("TEXCOORD_0 accessor {}: {m}", a.index())))?;
                Some(uvs)
            }
            (_, None) => None,
            (None, Some(_)) => return Err(bad("texture coordinates could not be read".into())),
        };
        let count = positions.len() as u32;
        let idx: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None if idx_acc.is_none() => (0..count).collect(),
            None => return Err(bad("indices could not be read".into())),
        };
        let mirrored = glam::Mat3::from_mat4(world).determinant() < 0.0;
        let indices = idx
            .chunks_exact(3)
            .map(|t| {
                if mirrored {
                    [t[0], t[2], t[1]]
                } else {
                    [t[0], t[1], t[2]]
                }
            })
            .collect();
        Ok(Part {
            positions,
            normals,
            indices,
            uvs,
        })
    }
}

impl GltfFile {
    /// The components of a float accessor, or of a normalised integer one where `types` allows
    /// integers (glTF 2.0, section 3.11: animation outputs may be normalised bytes or shorts),
    /// element after element, as floats: signed `c / max` clamped at -1, unsigned `c / max`.
    pub(crate) fn read_floats(
        &self,
        a: &gltf::Accessor,
        types: &[gltf::accessor::DataType],
        dims: gltf::accessor::Dimensions,
    ) -> std::result::Result<Vec<f32>, String> {
        use gltf::accessor::DataType;
        check_accessor(a, &self.buffers, types, dims)?;
        if a.data_type() != DataType::F32 && !a.normalized() {
            return Err(format!(
                "component type {:?} is not normalized (integers must be normalized here)",
                a.data_type()
            ));
        }
        let view = a.view().ok_or("has no buffer view")?;
        let buffer = &self.buffers[view.buffer().index()];
        let size = a.data_type().size();
        let per = a.dimensions().multiplicity();
        let stride = view.stride().unwrap_or(a.size());
        let start = view.offset() + a.offset();
        let mut out = Vec::with_capacity(a.count() * per);
        for i in 0..a.count() {
            for c in 0..per {
                let at = start + i * stride + c * size;
                let b = &buffer[at..at + size];
                out.push(match a.data_type() {
                    DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                    DataType::I8 => (f32::from(b[0] as i8) / 127.0).max(-1.0),
                    DataType::U8 => f32::from(b[0]) / 255.0,
                    DataType::I16 => {
                        (f32::from(i16::from_le_bytes([b[0], b[1]])) / 32767.0).max(-1.0)
                    }
                    DataType::U16 => f32::from(u16::from_le_bytes([b[0], b[1]])) / 65535.0,
                    DataType::U32 => {
                        return Err("component type U32 cannot be read as floats".into());
                    }
                });
            }
        }
        Ok(out)
    }
}

/// The `gltf` crate's validation of the whole document, except that an extension Lucent reads
/// from the JSON itself ([`reads_extension`]) may be listed in
/// `extensionsRequired`: the crate refuses those it does not implement, and Blender's exporter
/// requires KHR_lights_punctual in every file with a light.
fn validate(gltf: &gltf::Gltf) -> std::result::Result<(), gltf::Error> {
    use gltf::json::validation::{Error as Invalid, Validate};
    let root = gltf.document.as_json();
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, error| {
        let path = path();
        let read_here = matches!(error, Invalid::Unsupported)
            && root.extensions_required.iter().enumerate().any(|(i, e)| {
                reads_extension(e)
                    && path.as_str()
                        == gltf::json::Path::new()
                            .field("extensionsRequired")
                            .index(i)
                            .value_str(e)
                            .as_str()
            });
        if !read_here {
            errors.push((path, error));
        }
    });
    if errors.is_empty() {
        Ok(())
    } else {
        Err(gltf::Error::Validation(errors))
    }
}

/// A node waiting in the hierarchy walk, with its parent's world matrix.
type Pending<'a> = (gltf::Node<'a>, glam::Mat4);

/// Queues a node of the hierarchy walk; a node reached a second time means a cycle or a node
/// with two parents, which glTF forbids (and which would make the walk endless).
fn visit<'a>(
    node: gltf::Node<'a>,
    parent: glam::Mat4,
    seen: &mut [bool],
    stack: &mut Vec<Pending<'a>>,
    path: &Path,
) -> Result<()> {
    if std::mem::replace(&mut seen[node.index()], true) {
        return Err(Error::mesh(
            path,
            format!(
                "glTF: node {} is reached twice in the scene's hierarchy (a cycle, or a node with two parents): glTF nodes form trees",
                node.index()
            ),
        ));
    }
    stack.push((node, parent));
    Ok(())
}

/// The buffers of a glTF document: the GLB binary chunk, `data:` URIs, or files in the mesh's
/// folder (regular files only, within the size limit; no other URI scheme), with the paths of
/// the files read.
fn gltf_buffers(
    gltf: &gltf::Gltf,
    folder: Option<&Path>,
    path: &Path,
) -> Result<(Vec<Vec<u8>>, Vec<PathBuf>)> {
    let bad = |m: String| Error::mesh(path, format!("glTF: {m}"));
    let mut blob = gltf.blob.clone();
    let mut out = Vec::new();
    let mut external = Vec::new();
    for buffer in gltf.document.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                bad(format!(
                    "buffer {i} refers to a binary chunk the file does not have"
                ))
            })?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                gltf::buffer::Data::from_source(buffer.source(), None)
                    .map_err(|e| bad(format!("buffer {i}: {e}")))?
                    .0
            }
            gltf::buffer::Source::Uri(uri) => {
                let file = buffer_file(folder, i, uri, path)?;
                let data = files::read_regular(&file)?;
                external.push(file);
                data
            }
        };
        if data.len() < buffer.length() {
            return Err(bad(format!(
                "buffer {i} holds {} bytes but declares {}",
                data.len(),
                buffer.length()
            )));
        }
        out.push(data);
    }
    Ok((out, external))
}

/// The files the external buffers of the glTF or GLB file at `path` name, found without reading
/// the buffers (a GLB's binary chunk is not read): the inputs a scene with this mesh has besides
/// the file itself. The URIs are checked as loading the file checks them.
pub(crate) fn external_files(path: &Path) -> Result<Vec<PathBuf>> {
    let bad = |m: String| Error::mesh(path, format!("glTF: {m}"));
    let json = files::read_range(path, glb_json_range(path)?)?;
    let root: serde_json::Value = serde_json::from_slice(&json).map_err(|e| bad(e.to_string()))?;
    let folder = path.parent().unwrap_or_else(|| Path::new("."));
    let buffers = root["buffers"].as_array().map_or(&[][..], Vec::as_slice);
    let mut out = Vec::new();
    for (i, buffer) in buffers.iter().enumerate() {
        // A buffer without a URI is the GLB chunk; a malformed one is reported by the full parse.
        if let Some(uri) = buffer["uri"].as_str()
            && !uri.starts_with("data:")
        {
            out.push(buffer_file(Some(folder), i, uri, path)?);
        }
    }
    Ok(out)
}

/// The byte range of a file's JSON: the JSON chunk of a GLB (glTF 2.0, section 4.4: a 12-byte
/// header, then the chunk's length and type), else the whole file.
fn glb_json_range(path: &Path) -> Result<std::ops::Range<u64>> {
    let head = files::read_range(path, 0..20)?;
    if !head.starts_with(b"glTF") {
        return Ok(0..u64::MAX);
    }
    let word = |at: usize| {
        head.get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    match (word(12), word(16)) {
        (Some(length), Some(0x4E4F_534A)) => Ok(20..20 + u64::from(length)),
        _ => Err(Error::mesh(
            path,
            "glTF: a GLB file whose first chunk is not its JSON",
        )),
    }
}

/// The file an external buffer's URI names: percent-decoded, resolved against `folder` (none:
/// only embedded buffers are allowed) and, unless [`ALLOW_OUTSIDE_VAR`] is `1`, inside it. A
/// refused URI is named without touching the file, so nothing about it (its size, whether it
/// exists) shows in the message.
fn buffer_file(folder: Option<&Path>, i: usize, uri: &str, path: &Path) -> Result<PathBuf> {
    relative_file(folder, uri, "buffer", "the mesh")
        .map_err(|m| Error::mesh(path, format!("glTF: buffer {i}: {m}")))
}

/// The file a glTF file's URI names (a `kind`, `buffer` or `image`, read from a file that is
/// `relative_to` in messages): no other URI scheme; percent-decoded; relative to `folder`, none
/// meaning embedded data only; unless [`ALLOW_OUTSIDE_VAR`] is `1`, inside the folder: no
/// absolute path, no `..` above it, no symbolic link out of it. A refused URI is named without
/// touching the file.
pub(crate) fn relative_file(
    folder: Option<&Path>,
    uri: &str,
    kind: &str,
    relative_to: &str,
) -> std::result::Result<PathBuf, String> {
    if uri.contains(':') {
        return Err(format!(
            "URI `{uri}` is not supported (expected a data: URI or a file name relative to {relative_to})"
        ));
    }
    let name = percent_decode(uri)
        .ok_or_else(|| format!("URI `{uri}` is not valid percent-encoded UTF-8"))?;
    let folder = folder
        .ok_or_else(|| format!("external file `{name}` where only embedded {kind}s are allowed"))?;
    // A bare file name's folder is the empty path: the working directory.
    let folder = Some(folder)
        .filter(|f| !f.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let file = folder.join(&name);
    if std::env::var_os(ALLOW_OUTSIDE_VAR).is_some_and(|v| v == "1") {
        return Ok(file);
    }
    let outside = |how: &str| {
        format!(
            "URI `{uri}` {how}; a glTF file's {kind}s are read from its own folder ({}) and \
             below (set {ALLOW_OUTSIDE_VAR}=1 to allow other files)",
            folder.display()
        )
    };
    let mut depth = 0usize;
    for c in Path::new(&name).components() {
        match c {
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            Component::ParentDir if depth > 0 => depth -= 1,
            Component::ParentDir => return Err(outside("leads out of the folder through `..`")),
            Component::RootDir | Component::Prefix(_) => {
                return Err(outside("is an absolute path"));
            }
        }
    }
    // A symbolic link inside the folder may still point anywhere: compare the real paths of
    // what exists (a missing file is reported by the read, by its name in the folder).
    if let (Ok(real), Ok(real_folder)) = (file.canonicalize(), folder.canonicalize())
        && !real.starts_with(&real_folder)
    {
        return Err(outside("leads out of the folder through a symbolic link"));
    }
    Ok(file)
}

/// Decodes `%XX` escapes of a URI reference; `None` when the result is not UTF-8.
fn percent_decode(uri: &str) -> Option<String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%'
            && i + 2 < b.len()
            && let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2]))
        {
            out.push((h * 16 + l) as u8);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Checks that an accessor can be read without surprises: a plain (not sparse) accessor of one
/// of `types` and `dims`, whose elements all lie inside its buffer view and buffer.
fn check_accessor(
    a: &gltf::Accessor,
    buffers: &[Vec<u8>],
    types: &[gltf::accessor::DataType],
    dims: gltf::accessor::Dimensions,
) -> std::result::Result<(), String> {
    if !types.contains(&a.data_type()) || a.dimensions() != dims {
        return Err(format!(
            "component type {:?} {:?} (expected {types:?} {dims:?})",
            a.data_type(),
            a.dimensions()
        ));
    }
    if a.sparse().is_some() {
        return Err("sparse accessors are not supported".into());
    }
    let view = a.view().ok_or("has no buffer view")?;
    let count = a.count() as u64;
    if count == 0 {
        return Err("has no elements".into());
    }
    let elem = a.size() as u64;
    let stride = view.stride().map_or(elem, |s| s as u64);
    if stride < elem {
        return Err(format!(
            "byte stride {stride} is smaller than an element ({elem} bytes)"
        ));
    }
    let end = stride
        .checked_mul(count - 1)
        .and_then(|v| v.checked_add(elem))
        .and_then(|v| v.checked_add(a.offset() as u64));
    if end.is_none_or(|e| e > view.length() as u64) {
        return Err(format!(
            "{count} elements at offset {} with stride {stride} do not fit in buffer view {} ({} bytes)",
            a.offset(),
            view.index(),
            view.length()
        ));
    }
    let buffer_len = buffers
        .get(view.buffer().index())
        .map_or(0, |b| b.len() as u64);
    if (view.offset() as u64)
        .checked_add(view.length() as u64)
        .is_none_or(|e| e > buffer_len)
    {
        return Err(format!(
            "buffer view {} (offset {}, {} bytes) does not fit in buffer {} ({buffer_len} bytes)",
            view.index(),
            view.offset(),
            view.length(),
            view.buffer().index()
        ));
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// One triangle in a node scaled by 2 and moved to z = 5: the loader applies node transforms.
    const GLTF_TRIANGLE: &str = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "translation": [0, 0, 5], "scale": [2, 2, 2]}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}], "buffers": [{"byteLength": 44, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA="}], "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}], "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}, {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]}"#;

    #[test]
    fn buffer_uris_stay_inside_the_folder() {
        let folder = std::env::temp_dir();
        let file = |uri: &str| buffer_file(Some(&folder), 0, uri, Path::new("s.gltf"));
        assert_eq!(file("a/../b%20c.bin").unwrap(), folder.join("a/../b c.bin"));
        for (uri, how) in [
            ("../x.bin", "through `..`"),
            ("a/../../x.bin", "through `..`"),
            ("/etc/passwd", "absolute path"),
            ("%2Fetc%2Fpasswd", "absolute path"),
        ] {
            let e = file(uri).unwrap_err().to_string();
            assert!(
                e.contains(how) && e.contains(ALLOW_OUTSIDE_VAR),
                "{uri}: {e}"
            );
        }
        assert!(
            file("http://x/b.bin")
                .unwrap_err()
                .to_string()
                .contains("not supported")
        );
        let e = buffer_file(None, 0, "b.bin", Path::new("s.gltf")).unwrap_err();
        assert!(e.to_string().contains("only embedded buffers"), "{e}");
    }

    #[test]
    fn gltf_triangle_loads_with_node_transform() {
        let m = parse_gltf(GLTF_TRIANGLE.as_bytes(), None, Path::new("tri.gltf")).unwrap();
        assert_eq!(m.indices, vec![[0, 1, 2]]);
        assert_eq!(
            m.positions,
            vec![[0.0, 0.0, 5.0], [2.0, 0.0, 5.0], [0.0, 2.0, 5.0]]
        );
        assert_eq!(m.normals[0], [0.0, 0.0, 1.0]);
    }

    /// A GLB file of `json` with `bin` as its binary chunk (glTF 2.0, section 4.4: each chunk
    /// padded to 4 bytes, the JSON with spaces).
    pub(crate) fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
        let mut json = json.as_bytes().to_vec();
        json.resize(json.len().next_multiple_of(4), b' ');
        let mut bin = bin.to_vec();
        bin.resize(bin.len().next_multiple_of(4), 0);
        let word = |n: usize| (n as u32).to_le_bytes();
        let mut out = b"glTF".to_vec();
        out.extend(word(2));
        out.extend(word(12 + 8 + json.len() + 8 + bin.len()));
        out.extend(word(json.len()));
        out.extend(b"JSON");
        out.extend(json);
        out.extend(word(bin.len()));
        out.extend(b"BIN\0");
        out.extend(bin);
        out
    }

    /// One triangle whose TEXCOORD_0 is `count` elements of `component_type` (a glTF code:
    /// 5126 float, 5123 unsigned short, 5121 unsigned byte) stored in `uv_bytes`, and a second
    /// primitive with the same positions and no texture coordinates.
    fn textured(component_type: u32, normalized: bool, count: usize, uv_bytes: &[u8]) -> Vec<u8> {
        let positions: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let mut bin: Vec<u8> = positions.iter().flat_map(|c| c.to_le_bytes()).collect();
        bin.extend(uv_bytes);
        let json = format!(
            r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
            "nodes": [{{"mesh": 0}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}}}, {{"attributes": {{"POSITION": 0}}}}]}}],
            "buffers": [{{"byteLength": {}}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": {}}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
                {{"bufferView": 1, "componentType": {component_type}, "normalized": {normalized}, "count": {count}, "type": "VEC2"}}]}}"#,
            bin.len(),
            uv_bytes.len()
        );
        glb(&json, &bin)
    }

    #[test]
    fn gltf_texture_coordinates_are_read_as_floats_or_normalized_integers() {
        let floats: [f32; 6] = [0.25, 0.5, 1.0, 0.0, -2.0, 3.5];
        let bytes: Vec<u8> = floats.iter().flat_map(|c| c.to_le_bytes()).collect();
        let m = parse_gltf(&textured(5126, false, 3, &bytes), None, Path::new("f.glb")).unwrap();
        assert_eq!(m.positions.len(), 6);
        // The second primitive has no TEXCOORD_0: its vertices get (0, 0).
        assert_eq!(
            m.uvs,
            Some(vec![
                [0.25, 0.5],
                [1.0, 0.0],
                [-2.0, 3.5],
                [0.0, 0.0],
                [0.0, 0.0],
                [0.0, 0.0]
            ])
        );
        // Normalized unsigned shorts and bytes: the integer over 65535 or 255.
        let shorts: [u16; 6] = [0, 65535, 32768, 0, 65535, 13107];
        let bytes: Vec<u8> = shorts.iter().flat_map(|c| c.to_le_bytes()).collect();
        let file =
            GltfFile::parse(&textured(5123, true, 3, &bytes), None, Path::new("s.glb")).unwrap();
        let uvs = file
            .primitive(0, 0, Path::new("s.glb"))
            .unwrap()
            .uvs
            .unwrap();
        assert_eq!(uvs[0], [0.0, 1.0]);
        for (uv, raw) in uvs.iter().flatten().zip(shorts) {
            assert!((uv - f32::from(raw) / 65535.0).abs() < 1e-7, "{uvs:?}");
        }
        assert_eq!(file.primitive(0, 1, Path::new("s.glb")).unwrap().uvs, None);
        let bytes = [0u8, 255, 51, 0, 255, 128];
        let m = parse_gltf(&textured(5121, true, 3, &bytes), None, Path::new("b.glb")).unwrap();
        let uvs = m.uvs.unwrap();
        assert_eq!(uvs[0], [0.0, 1.0]);
        for (uv, raw) in uvs[..3].iter().flatten().zip(bytes) {
            assert!((uv - f32::from(raw) / 255.0).abs() < 1e-7, "{uvs:?}");
        }
    }

    #[test]
    fn bad_gltf_texture_coordinates_are_refused_by_file_and_attribute() {
        let refused = |glb: Vec<u8>| {
            parse_gltf(&glb, None, Path::new("uv.glb"))
                .unwrap_err()
                .to_string()
        };
        let floats = |v: [f32; 6]| -> Vec<u8> { v.iter().flat_map(|c| c.to_le_bytes()).collect() };
        let e = refused(textured(
            5126,
            false,
            3,
            &floats([0.0, 0.0, 1.0, f32::NAN, 0.0, 1.0]),
        ));
        assert!(
            e.starts_with("uv.glb: ")
                && e.contains(
                    "TEXCOORD_0 accessor 1: texture coordinate 1 = (1, NaN) is not finite"
                ),
            "{e}"
        );
        let e = refused(textured(5126, false, 2, &floats([0.0; 6])));
        assert!(
            e.contains("uv.glb")
                && e.contains("TEXCOORD_0 accessor 1 has 2 elements for 3 positions"),
            "{e}"
        );
        let e = refused(textured(5123, false, 3, &[0; 12]));
        assert!(
            e.contains("uv.glb")
                && e.contains("TEXCOORD_0 accessor 1: component type U16 is not normalized"),
            "{e}"
        );
        let e = refused(textured(5125, false, 3, &[0; 24]));
        assert!(
            e.contains("TEXCOORD_0 accessor 1: component type U32 Vec2"),
            "{e}"
        );
    }

    #[test]
    fn a_huge_gltf_index_in_a_second_primitive_is_out_of_range_not_an_overflow() {
        // A second primitive whose indices (0xffffffff, 0, 1) live in a second buffer: the
        // first index plus the first primitive's three vertices would overflow a u32.
        let json = GLTF_TRIANGLE
            .replace(
                r#"{"attributes": {"POSITION": 0}, "indices": 1}"#,
                r#"{"attributes": {"POSITION": 0}, "indices": 1}, {"attributes": {"POSITION": 0}, "indices": 2}"#,
            )
            .replace(
                r#""count": 3, "type": "SCALAR"}"#,
                r#""count": 3, "type": "SCALAR"}, {"bufferView": 2, "componentType": 5125, "count": 3, "type": "SCALAR"}"#,
            )
            .replace(
                r#""byteLength": 6}"#,
                r#""byteLength": 6}, {"buffer": 1, "byteOffset": 0, "byteLength": 12}"#,
            )
            .replace(
                r#"AAAA="}"#,
                r#"AAAA="}, {"byteLength": 12, "uri": "data:application/octet-stream;base64,/////wAAAAABAAAA"}"#,
            );
        let e = parse_gltf(json.as_bytes(), None, Path::new("two.gltf")).unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
    }
}
