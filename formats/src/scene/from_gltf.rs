//! A glTF or GLB file as a whole scene: the same [`Scene`] a RON file gives, with one object per
//! triangle primitive of every node (in the file's world coordinates, named after the node), the
//! first perspective camera (else one that frames every object), KHR_lights_punctual lights and
//! materials from KHR_materials_volume, KHR_materials_ior, KHR_materials_transmission,
//! KHR_materials_diffuse_transmission or an `extras.lucent` block (docs/SCENE.md, section 11),
//! and each object's volume as the file describes it (KHR_materials_volume and
//! KHR_materials_volume_scatter, in [`SceneFile::volumes`]).
//!
//! glTF's unit is the metre, so the scene's `unit_mm` is 1000 unless the scene's
//! `extras.lucent.unit_mm` says otherwise. Whatever the file holds that the scene cannot show
//! (textures, animations, spot cones, ...) is listed in [`SceneFile::warnings`].
//!
//! Geometry (hierarchy, accessors, buffers) is read by [`crate::mesh::GltfFile`]; the
//! extensions and extras are read here from the file's JSON, which the `gltf` crate keeps only
//! for the extensions it knows. Materials are converted in `material`, volumes read in
//! `volume`; what is left out is collected by `warnings`.

mod animation;
mod material;
mod textures;
mod volume;
mod warnings;

pub use material::DEFAULT_SIGMA_S;
pub use volume::{TextureRef, VolumeScatter};

use super::types::{
    Camera, Directions, Light, Object, Scene, SceneFile, Settings, TextureUse, Transform,
};
use super::validate::validate_gltf;
use crate::animation::{Playing, Pose, Rig};
use crate::error::{Error, Result};
use crate::files;
use crate::mesh::{GltfFile, GltfPrimitive};
use crate::texture::{ColourSpace, Texture};
use glam::{Mat4, Vec3};
use material::{Converted, convert_material, multiscatter_texture};
use serde::Deserialize;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use textures::read_texture;
use warnings::{Warnings, lucent_extras, number_field, rgb_field};

/// Default vertical field of view of a framing camera, in degrees.
const FRAMING_FOV_DEG: f32 = 35.0;

/// Height in pixels of the image when the file's camera gives an aspect ratio (the width follows).
const IMAGE_HEIGHT: u32 = 512;

/// Reads a `.gltf` or `.glb` file and validates it as a scene ([`validate`]), in its rest pose.
pub fn load(path: &Path) -> Result<SceneFile> {
    load_posed(path, None)
}

/// Reads a `.gltf` or `.glb` file posed by its animations at a time (`None`: the rest pose, the
/// nodes' own transforms), and validates it as a scene.
pub fn load_posed(path: &Path, pose: Option<Pose>) -> Result<SceneFile> {
    parse_posed(&files::read_regular(path)?, path, pose)
}

/// The scene of a `.gltf` or `.glb` file's bytes in its rest pose, as [`load`] makes it; `path`
/// is where the file would be (external buffers are looked up beside it, objects refer to it,
/// messages name it).
pub fn parse(bytes: &[u8], path: &Path) -> Result<SceneFile> {
    parse_posed(bytes, path, None)
}

/// The scene of a `.gltf` or `.glb` file's bytes posed at `pose`, as [`load_posed`] makes it.
/// Every node the animations move carries its objects, camera and lights along, and the meshes
/// are placed by the posed world matrices exactly as by the file's own.
pub fn parse_posed(bytes: &[u8], path: &Path, pose: Option<Pose>) -> Result<SceneFile> {
    let folder = path.parent().unwrap_or_else(|| Path::new("."));
    let mut file = GltfFile::parse(bytes, Some(folder), path)?;
    let json = raw_json(bytes, path)?;
    let mut rig_warnings = Warnings::default();
    let rig = animation::read_rig(&file, &parents(&file), &mut rig_warnings)
        .map_err(|m| Error::invalid(path, format!("glTF: {m}")))?;
    if let Some(pose) = pose {
        pose_nodes(&mut file, &rig, pose)
            .map_err(|m| Error::invalid(path, format!("glTF: {m}")))?;
    }
    let converted = convert(&file, &json, path, Some(folder))?;
    let mut scene_file = validate_gltf(path, converted.scene, &file.external)?;
    scene_file.warnings = converted.warnings;
    for w in rig_warnings.list {
        if !scene_file.warnings.contains(&w) {
            scene_file.warnings.push(w);
        }
    }
    scene_file.rig = Rig {
        camera_node: converted.camera_node,
        light_nodes: converted.light_nodes,
        ..rig
    };
    scene_file.pose = pose;
    scene_file.volumes = converted.volumes;
    scene_file.textures = converted.textures;
    scene_file.object_textures = converted.object_textures;
    // Every object's mesh is this file, under the path the objects resolve to.
    if let Some(mesh_path) = scene_file.mesh_paths.first() {
        scene_file.parsed_gltf =
            crate::mesh::ParsedGltf(Some((mesh_path.clone(), std::sync::Arc::new(file))));
    }
    Ok(scene_file)
}

/// Moves the file's nodes to their world matrices at `pose`; a pose that makes any of them
/// non-finite (a cubic spline's tangents far out of range, say) is refused.
fn pose_nodes(file: &mut GltfFile, rig: &Rig, pose: Pose) -> std::result::Result<(), String> {
    if rig.animations.is_empty() {
        return Err("the file has no animations to pose the scene with".into());
    }
    if let Playing::One(i) = pose.playing
        && i >= rig.animations.len()
    {
        return Err(format!(
            "animation {i} does not exist (the file has {}: {})",
            rig.animations.len(),
            animation_list(rig)
        ));
    }
    if !pose.seconds.is_finite() {
        return Err(format!(
            "time {} s (expected a finite number of seconds)",
            pose.seconds
        ));
    }
    let worlds = rig.worlds(pose.playing, pose.seconds);
    for (node, world) in &mut file.nodes {
        if !worlds[*node].is_finite() {
            return Err(format!(
                "at {} s the animations give node {node} a transform that is not finite",
                pose.seconds
            ));
        }
        *world = worlds[*node];
    }
    Ok(())
}

/// The animations of a rig as a message lists them: index and name.
pub fn animation_list(rig: &Rig) -> String {
    rig.animations
        .iter()
        .enumerate()
        .map(|(i, a)| format!("{i} \"{}\"", a.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The file's JSON as a tree: the whole file for `.gltf`, the JSON chunk of a GLB.
fn raw_json(bytes: &[u8], path: &Path) -> Result<Value> {
    let bad = |m: String| Error::mesh(path, format!("glTF: {m}"));
    let text: std::borrow::Cow<[u8]> = if bytes.starts_with(b"glTF") {
        gltf::Glb::from_slice(bytes)
            .map_err(|e| bad(e.to_string()))?
            .json
    } else {
        bytes.into()
    };
    serde_json::from_slice(&text).map_err(|e| bad(e.to_string()))
}

/// `extras.lucent` of the file's scene.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneExtras {
    /// Millimetres per unit of the file's coordinates (glTF's metre: 1000).
    unit_mm: Option<f32>,
    /// The render settings' exposure.
    exposure: Option<f32>,
}

/// A glTF document as a scene: the scene, what it leaves out, and per object the volume of its
/// material ([`SceneFile::volumes`]) and its base-colour texture among the decoded ones
/// ([`SceneFile::object_textures`]).
struct ConvertedScene {
    scene: Scene,
    warnings: Vec<String>,
    volumes: Vec<Option<VolumeScatter>>,
    textures: Vec<Arc<Texture>>,
    object_textures: Vec<Option<TextureUse>>,
    /// The node of the camera used and the nodes of the lights, in the lights' order.
    camera_node: Option<usize>,
    light_nodes: Vec<usize>,
}

/// Turns the parsed file into a scene, the list of what it leaves out and the objects'
/// volumes.
fn convert(
    file: &GltfFile,
    json: &Value,
    path: &Path,
    folder: Option<&Path>,
) -> Result<ConvertedScene> {
    let bad = |m: String| Error::invalid(path, format!("glTF: {m}"));
    let mut warnings = Warnings::default();
    let scene_json = &json["scenes"][file.scene];
    let extras: SceneExtras = lucent_extras(scene_json)
        .map(|v| {
            serde_json::from_value(v.clone())
                .map_err(|e| bad(format!("scene {} extras.lucent: {e}", file.scene)))
        })
        .transpose()?
        .unwrap_or_default();
    let unit_mm = extras.unit_mm.unwrap_or(1000.0);
    let file_name = path
        .file_name()
        .map(std::path::PathBuf::from)
        .ok_or_else(|| bad("the path has no file name".into()))?;
    warnings.top_level(json, file);

    let mut materials: BTreeMap<Option<usize>, Converted> = BTreeMap::new();
    let mut objects = Vec::new();
    let mut volumes = Vec::new();
    // The file's textures decoded so far (by texture index), and each object's use of one.
    let mut decoded: BTreeMap<usize, usize> = BTreeMap::new();
    let mut textures: Vec<Arc<Texture>> = Vec::new();
    let mut object_textures = Vec::new();
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    let mut camera = None;
    let mut lights = Vec::new();
    let mut light_nodes = Vec::new();
    let parents = parents(file);
    let light_count = json["extensions"]["KHR_lights_punctual"]["lights"]
        .as_array()
        .map_or(0, Vec::len);
    for &(node, world) in &file.nodes {
        let node_json = &json["nodes"][node];
        let label = node_label(node_json, node);
        check_node_transform(node_json, &label).map_err(bad)?;
        if let Some(m) = node_json.get("mesh").and_then(Value::as_u64) {
            let mesh_json = &json["meshes"][m as usize];
            let prims = mesh_json["primitives"].as_array().map_or(0, Vec::len);
            if mesh_json.get("weights").is_some() {
                warnings.push(format!("{label}: morph target weights ignored"));
            }
            for k in 0..prims {
                let prim = &mesh_json["primitives"][k];
                if prim.get("mode").and_then(Value::as_u64).unwrap_or(4) != 4 {
                    warnings.push(format!(
                        "{label}: primitive {k} is not made of triangles (mode {}); left out",
                        prim["mode"]
                    ));
                    continue;
                }
                if prim["attributes"].get("POSITION").is_none() {
                    warnings.push(format!("{label}: primitive {k} has no positions; left out"));
                    continue;
                }
                warnings.attributes(prim);
                if objects.len() >= crate::limits::MAX_OBJECTS {
                    return Err(bad(format!(
                        "more than {} triangle primitives (at most {} objects)",
                        crate::limits::MAX_OBJECTS,
                        crate::limits::MAX_OBJECTS
                    )));
                }
                let mesh = file.primitive(node, k, path)?;
                let (a, b) = mesh.bounds();
                lo = lo.min(Vec3::from(a));
                hi = hi.max(Vec3::from(b));
                let material_index = prim.get("material").and_then(Value::as_u64);
                let material_index = material_index.map(|i| i as usize);
                // Each texture of the file decoded once: its index in `textures`, and it.
                let mut decode = |texture: usize| -> Result<(usize, Arc<Texture>)> {
                    if let Some(&i) = decoded.get(&texture) {
                        return Ok((i, textures[i].clone()));
                    }
                    let t = Arc::new(
                        read_texture(file, json, folder, texture, ColourSpace::Srgb)
                            .map_err(bad)?,
                    );
                    textures.push(t.clone());
                    decoded.insert(texture, textures.len() - 1);
                    Ok((textures.len() - 1, t))
                };
                let converted = match materials.get(&material_index) {
                    Some(m) => m.clone(),
                    None => {
                        let multiscatter =
                            match multiscatter_texture(json, material_index, &mut warnings)
                                .map_err(bad)?
                            {
                                Some(t) => Some((t, decode(t.texture)?.1.mean())),
                                None => None,
                            };
                        let m = convert_material(
                            json,
                            material_index,
                            unit_mm,
                            &mut warnings,
                            multiscatter,
                        )
                        .map_err(bad)?;
                        materials.insert(material_index, m.clone());
                        m
                    }
                };
                let Converted {
                    material,
                    volume,
                    texture,
                } = converted;
                let texture_use = match texture {
                    Some(t) => Some(TextureUse {
                        texture: decode(t.texture)?.0,
                        transform: t.transform,
                    }),
                    None => None,
                };
                let name = if prims > 1 {
                    format!("{} #{k}", label.name)
                } else {
                    label.name.clone()
                };
                objects.push(Object {
                    name: Some(name),
                    mesh: file_name.clone(),
                    transform: Transform::default(),
                    material,
                    directions: Directions::default(),
                    primitive: Some(GltfPrimitive { node, index: k }),
                });
                volumes.push(volume);
                object_textures.push(texture_use);
            }
        }
        if node_json.get("skin").is_some() {
            warnings.push(format!(
                "{label}: skin ignored (the mesh is drawn in its rest pose)"
            ));
        }
        if let Some(c) = node_json.get("camera").and_then(Value::as_u64) {
            let cam = &json["cameras"][c as usize];
            match cam["type"].as_str() {
                Some("perspective") if camera.is_none() => camera = Some((c, node, world)),
                Some("perspective") => warnings.push(format!(
                    "{label}: camera {c} ignored (the first perspective camera is used)"
                )),
                other => warnings.push(format!(
                    "{label}: camera {c} of type {} ignored (only perspective cameras are used)",
                    other.unwrap_or("none")
                )),
            }
        }
        if let Some(index) = node_json["extensions"]["KHR_lights_punctual"].get("light") {
            let l = index
                .as_u64()
                .filter(|&l| l < light_count as u64)
                .ok_or_else(|| {
                    let expected = match light_count {
                        0 => "the file has no KHR_lights_punctual lights".to_string(),
                        1 => "expected 0, the index of the file's only KHR_lights_punctual light"
                            .to_string(),
                        n => format!(
                            "expected the index of one of the file's {n} KHR_lights_punctual lights, 0 to {}",
                            n - 1
                        ),
                    };
                    bad(format!(
                        "{label}: extensions.KHR_lights_punctual.light = {index}: light {index} does not exist ({expected})"
                    ))
                })?;
            let light = &json["extensions"]["KHR_lights_punctual"]["lights"][l as usize];
            let converted = convert_light(light, l, &label, world, unit_mm, &mut warnings)
                .map_err(bad)?
                .ok_or_else(|| {
                    bad(collapsed(
                        file,
                        json,
                        &parents,
                        node,
                        &format!("directional light {l}"),
                    ))
                })?;
            lights.push(converted);
            light_nodes.push(node);
        }
    }
    let file_textures = json["textures"].as_array().map_or(0, Vec::len);
    if file_textures > decoded.len() {
        warnings.push(format!(
            "{} of the file's {file_textures} textures unused (Lucent reads the base colour texture of opaque materials)",
            file_textures - decoded.len()
        ));
    }
    if objects.is_empty() {
        return Err(bad(
            "the file's scene has no triangle primitives (a scene needs at least one object)"
                .into(),
        ));
    }
    if lights.is_empty() {
        warnings
            .push("the file has no KHR_lights_punctual lights: only the background shows".into());
    }
    let mut settings = Settings::default();
    if let Some(e) = extras.exposure {
        settings.exposure = e;
    }
    let camera_node = camera.map(|(_, node, _)| node);
    let camera = match camera {
        Some((c, node, world)) => {
            let cam = &json["cameras"][c as usize]["perspective"];
            if let Some(aspect) = cam.get("aspectRatio").and_then(Value::as_f64) {
                settings.size = (
                    image_width(aspect).map_err(|e| bad(format!("camera {c}: {e}")))?,
                    IMAGE_HEIGHT,
                );
            }
            // znear is required and zfar optional; a clipping plane only hides what the
            // scene holds, and Lucent fits both planes to the scene.
            if cam.get("zfar").is_some() {
                warnings.push(format!(
                    "camera {c}: zfar ignored (Lucent fits its clipping planes to the scene)"
                ));
            }
            let yfov = cam["yfov"].as_f64().unwrap_or(f64::NAN) as f32;
            node_camera(world, yfov.to_degrees(), (lo, hi)).ok_or_else(|| {
                bad(collapsed(
                    file,
                    json,
                    &parents,
                    node,
                    &format!("camera {c}"),
                ))
            })?
        }
        None => {
            warnings.push(
                "the file has no perspective camera: a camera framing every object is used".into(),
            );
            framing_camera((lo, hi))
        }
    };
    Ok(ConvertedScene {
        scene: Scene {
            unit_mm,
            camera,
            settings,
            objects,
            lights,
        },
        warnings: warnings.list,
        volumes,
        textures,
        object_textures,
        camera_node,
        light_nodes,
    })
}

/// A node's name for messages and objects: its `name`, else `node N`.
struct NodeLabel {
    name: String,
    index: usize,
}

impl std::fmt::Display for NodeLabel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "node {} \"{}\"", self.index, self.name)
    }
}

fn node_label(node: &Value, index: usize) -> NodeLabel {
    NodeLabel {
        name: node
            .get("name")
            .and_then(Value::as_str)
            .map_or_else(|| format!("node {index}"), str::to_string),
        index,
    }
}

/// The image width in pixels of a camera's `aspectRatio` at [`IMAGE_HEIGHT`] pixels high, within
/// the image size limit.
fn image_width(aspect: f64) -> std::result::Result<u32, String> {
    let max = crate::limits::MAX_IMAGE_SIDE as f64;
    let height = f64::from(IMAGE_HEIGHT);
    let width = (height * aspect).round();
    if !(1.0..=max).contains(&width) {
        return Err(format!(
            "aspectRatio = {} (expected width / height from {:.3} to {}: the image is {IMAGE_HEIGHT} pixels high and 1 to {max} wide)",
            number(aspect),
            0.5 / height,
            max / height
        ));
    }
    Ok(width as u32)
}

/// A number of the file as a message shows it: exponent notation where plain digits would run
/// long (1e30, 1e-30).
fn number(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Each node's parent in the file's hierarchy (None for roots).
fn parents(file: &GltfFile) -> Vec<Option<usize>> {
    let nodes = &file.gltf.document;
    let mut parents = vec![None; nodes.nodes().count()];
    for n in nodes.nodes() {
        for c in n.children() {
            parents[c.index()] = Some(n.index());
        }
    }
    parents
}

/// Refuses a node's own transform that glTF does not allow or that no renderer can use: a
/// rotation that is not a unit quaternion (glTF 2.0, section 5.25: unit quaternions), and a
/// translation or scale beyond [`crate::limits::MAX_COORDINATE`] or not finite.
fn check_node_transform(node: &Value, label: &NodeLabel) -> std::result::Result<(), String> {
    let numbers = |key: &str| -> Option<Vec<f64>> {
        node.get(key)?
            .as_array()
            .map(|a| a.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect())
    };
    let show = |v: &[f64]| {
        let parts: Vec<String> = v.iter().map(|&x| number(x)).collect();
        format!("({})", parts.join(", "))
    };
    if let Some(q) = numbers("rotation") {
        let length = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        // Exporters round their quaternions to a few digits; 1e-3 allows that and no more.
        if !(1.0 - 1e-3..=1.0 + 1e-3).contains(&length) {
            return Err(format!(
                "{label}: rotation {} is not a unit quaternion (length {}; expected x, y, z, w of length 1)",
                show(&q),
                number(length)
            ));
        }
    }
    let max = f64::from(crate::limits::MAX_COORDINATE);
    for key in ["translation", "scale"] {
        if let Some(v) = numbers(key)
            && !v.iter().all(|x| x.is_finite() && x.abs() <= max)
        {
            return Err(format!(
                "{label}: {key} {} (expected components within {max:e})",
                show(&v)
            ));
        }
    }
    Ok(())
}

/// Why the world transform of `node` leaves its `what` (a camera, a directional light) without
/// a direction: the node on its path to the root whose own transform flattens space (a zero
/// scale, or a matrix without an inverse), named with that field.
fn collapsed(
    file: &GltfFile,
    json: &Value,
    parents: &[Option<usize>],
    node: usize,
    what: &str,
) -> String {
    let nodes: Vec<gltf::Node> = file.gltf.document.nodes().collect();
    let owner = node_label(&json["nodes"][node], node);
    let mut at = Some(node);
    while let Some(n) = at {
        let label = node_label(&json["nodes"][n], n);
        let field = match nodes[n].transform() {
            gltf::scene::Transform::Decomposed { scale, .. } if scale.contains(&0.0) => {
                let s = scale.map(|c| number(c.into()));
                Some(format!("scale ({}, {}, {})", s[0], s[1], s[2]))
            }
            gltf::scene::Transform::Matrix { matrix } => {
                let m = Mat4::from_cols_array_2d(&matrix);
                (glam::Mat3::from_mat4(m).determinant() == 0.0).then(|| "matrix (singular)".into())
            }
            gltf::scene::Transform::Decomposed { .. } => None,
        };
        if let Some(field) = field {
            return format!(
                "{label}: {field} leaves {what} of {owner} without a direction (expected non-zero scale components on a node with a camera or directional light and on its parents)"
            );
        }
        at = parents[n];
    }
    format!(
        "{owner}: its world transform (its own and its parents' combined) leaves {what} without a direction"
    )
}

/// The camera of a node: at the node's origin, looking down its -Z with +Y up (glTF 2.0,
/// section 3.10.1); the target lies on the view axis as far ahead as the centre of the
/// objects' bounds (or one unit), so that the player's orbit turns about what the camera sees.
/// None where the node's world transform flattens the view or up direction to nothing.
fn node_camera(world: Mat4, fov_y_deg: f32, (lo, hi): (Vec3, Vec3)) -> Option<Camera> {
    let eye = world.transform_point3(Vec3::ZERO);
    let forward = world_direction(world, Vec3::NEG_Z)?;
    let up = world_direction(world, Vec3::Y)?;
    let ahead = (0.5 * (lo + hi) - eye).dot(forward);
    let distance = if ahead.is_finite() && ahead > 1e-3 {
        ahead
    } else {
        1.0
    };
    Some(Camera {
        eye: eye.to_array(),
        target: (eye + forward * distance).to_array(),
        up: up.to_array(),
        fov_y_deg,
    })
}

/// The unit vector along `v` moved by `world` (a direction, so without its translation); None
/// where the matrix flattens it to nothing.
fn world_direction(world: Mat4, v: Vec3) -> Option<Vec3> {
    let d = world.transform_vector3(v).normalize_or_zero();
    (d != Vec3::ZERO).then_some(d)
}

/// A camera that sees the whole bounding sphere of the objects, from the +Z side and a little
/// above (the view glTF viewers start with).
fn framing_camera((lo, hi): (Vec3, Vec3)) -> Camera {
    let centre = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-3);
    let half = (FRAMING_FOV_DEG.to_radians() * 0.5).sin();
    let eye = centre + Vec3::new(0.0, 0.3, 1.0).normalize() * (1.1 * radius / half);
    Camera {
        eye: eye.to_array(),
        target: centre.to_array(),
        up: [0.0, 1.0, 0.0],
        fov_y_deg: FRAMING_FOV_DEG,
    }
}

/// A KHR_lights_punctual light placed by its node's world matrix. glTF gives directional
/// lights in lux (lm/m^2) and point lights in candela (lm/sr) with distances in metres; the
/// scene's point light divides its intensity by the squared distance in scene units, so the
/// candela are divided by (metres per scene unit)^2 and both kinds stay in lux. None for a
/// directional light whose node's world matrix flattens its direction to nothing.
fn convert_light(
    light: &Value,
    index: u64,
    node: &NodeLabel,
    world: Mat4,
    unit_mm: f32,
    warnings: &mut Warnings,
) -> std::result::Result<Option<Light>, String> {
    let what = format!("{node}: light {index}");
    if !light.is_object() {
        return Err(format!(
            "{what} does not exist in the file's KHR_lights_punctual lights"
        ));
    }
    let color = rgb_field(light, "color", [1.0; 3]).map_err(|e| format!("{what}: {e}"))?;
    let intensity = number_field(light, "intensity", 1.0).map_err(|e| format!("{what}: {e}"))?;
    warnings.unknown_keys(
        light,
        &what,
        &[
            "type",
            "color",
            "intensity",
            "name",
            "spot",
            "range",
            "extras",
        ],
    );
    if light.get("range").is_some() {
        warnings.push(format!(
            "{what}: range ignored (Lucent's point lights fall off with the squared distance everywhere)"
        ));
    }
    let metres_per_unit = unit_mm / 1000.0;
    let point = Light::Point {
        position: world.transform_point3(Vec3::ZERO).to_array(),
        color,
        intensity: intensity / (metres_per_unit * metres_per_unit),
        enabled: true,
    };
    match light["type"].as_str() {
        // The light shines down the node's -Z, so it lies towards +Z.
        Some("directional") => Ok(world_direction(world, Vec3::Z).map(|d| Light::Directional {
            direction: d.to_array(),
            color,
            irradiance: intensity,
            enabled: true,
        })),
        Some("point") => Ok(Some(point)),
        Some("spot") => {
            warnings.push(format!(
                "{what}: spot light approximated by a point light (its cone is ignored)"
            ));
            Ok(Some(point))
        }
        other => Err(format!(
            "{what}: type {} (expected \"directional\", \"point\" or \"spot\")",
            other.map_or("missing".to_string(), |t| format!("\"{t}\""))
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;

    /// Loads a glTF scene of two triangles (the same data: positions and indices in a `data:`
    /// URI), the first with material 0 `skin`, the second with the opaque material 1, written
    /// to a folder of its own as `name`.
    fn load_volume_scene(skin: Value, name: &str) -> Result<SceneFile> {
        let json = serde_json::json!({
            "asset": {"version": "2.0"},
            "extensionsUsed": ["KHR_materials_volume", "KHR_materials_volume_scatter", "KHR_materials_transmission"],
            "scene": 0,
            "scenes": [{"nodes": [0, 1]}],
            "nodes": [{"mesh": 0, "name": "face"}, {"mesh": 1, "translation": [0, 0, 1]}],
            "meshes": [
                {"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]},
                {"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 1}]}
            ],
            "materials": [skin, {"name": "wall"}],
            "textures": [{"source": 0}],
            "images": [{"uri": "skin.png"}],
            "buffers": [{"byteLength": 44, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA="}],
            "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
            "accessors": [
                {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
            ]
        });
        let dir = std::env::temp_dir().join(format!("lucent-volume-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = image::RgbImage::from_raw(2, 1, vec![200, 120, 90, 100, 60, 40]).unwrap();
        png.save(dir.join("skin.png")).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, json.to_string()).unwrap();
        let file = load(&path);
        std::fs::remove_dir_all(&dir).unwrap();
        file
    }

    /// An opaque material's baseColorTexture reaches the scene file decoded (once, however many
    /// objects use it) with its KHR_texture_transform; a translucent material's is named as
    /// ignored.
    #[test]
    fn a_base_colour_texture_is_decoded_once_with_its_transform() {
        let json = serde_json::json!({
            "asset": {"version": "2.0"},
            "extensionsUsed": ["KHR_texture_transform", "KHR_materials_transmission"],
            "scene": 0,
            "scenes": [{"nodes": [0, 1, 2]}],
            "nodes": [{"mesh": 0}, {"mesh": 1, "translation": [0, 0, 1]}, {"mesh": 2, "translation": [0, 0, 2]}],
            "meshes": [
                {"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]},
                {"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]},
                {"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 1}]}
            ],
            "materials": [
                {"name": "wall", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0,
                    "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.0], "scale": [2.0, 2.0]}}}}},
                {"name": "jade", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}},
                    "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0}}}
            ],
            "textures": [{"source": 0, "sampler": 0}],
            "samplers": [{"wrapS": 33071}],
            "images": [{"uri": "wall.png"}],
            "buffers": [{"byteLength": 44, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA="}],
            "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
            "accessors": [
                {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
            ]
        });
        let dir = std::env::temp_dir().join(format!("lucent-basecolour-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = image::RgbImage::from_raw(2, 1, vec![255, 255, 255, 0, 0, 0]).unwrap();
        png.save(dir.join("wall.png")).unwrap();
        let path = dir.join("scene.gltf");
        std::fs::write(&path, json.to_string()).unwrap();
        let file = load(&path);
        std::fs::remove_dir_all(&dir).unwrap();
        let file = file.unwrap();
        assert_eq!(file.textures.len(), 1);
        let t = &file.textures[0];
        assert_eq!((t.width, t.height), (2, 1));
        assert_eq!(t.texels[0], [1.0, 1.0, 1.0, 1.0]);
        assert_eq!(t.wrap[0], crate::texture::Wrap::ClampToEdge);
        let wall = file.object_textures[0].expect("the wall is textured");
        assert_eq!(file.object_textures[1], Some(wall));
        assert_eq!(wall.texture, 0);
        assert_eq!(wall.transform.apply([0.0, 0.0]), [0.5, 0.0]);
        assert_eq!(wall.transform.apply([1.0, 1.0]), [2.5, 2.0]);
        assert_eq!(file.object_textures[2], None);
        let ignored = "material 1 \"jade\": baseColorTexture ignored";
        assert!(
            file.warnings.iter().any(|w| w.starts_with(ignored)),
            "{:?}",
            file.warnings
        );
        assert!(
            !file
                .warnings
                .iter()
                .any(|w| w.contains("\"wall\": pbrMetallicRoughness")),
            "{:?}",
            file.warnings
        );
    }

    fn skin(scatter: Value) -> Value {
        serde_json::json!({
            "name": "skin",
            "extensions": {
                "KHR_materials_transmission": {"transmissionFactor": 1.0},
                "KHR_materials_volume": {
                    "attenuationColor": [0.5, 0.8, 0.9],
                    "attenuationDistance": 0.01,
                    "thicknessTexture": {"index": 0}
                },
                "KHR_materials_volume_scatter": scatter
            }
        })
    }

    #[test]
    fn a_material_volume_reaches_the_scene_file_and_its_scattering_the_material() {
        let scatter = serde_json::json!({
            "multiscatterColor": [0.572, 0.227, 0.075],
            "multiscatterColorTexture": {"index": 0},
            "scatterAnisotropy": 0.3
        });
        let file = load_volume_scene(skin(scatter), "skin.gltf").unwrap();
        let [Some(v), None] = &file.volumes[..] else {
            panic!("{:?}", file.volumes)
        };
        assert_eq!(
            (v.attenuation_color, v.attenuation_distance),
            ([0.5, 0.8, 0.9], 0.01)
        );
        assert_eq!(v.multiscatter_color, [0.572, 0.227, 0.075]);
        assert_eq!(v.scatter_anisotropy, 0.3);
        assert_eq!(
            v.multiscatter_color_texture,
            Some(TextureRef {
                index: 0,
                tex_coord: 0
            })
        );
        // The extinction is the attenuation's, as without scattering (the extension's default
        // multi-scatter albedo 0 scatters nothing), now split between absorption and scattering.
        let plain = load_volume_scene(skin(serde_json::json!({})), "plain.gltf").unwrap();
        let coefficients = |f: &SceneFile| match &f.scene.objects[0].material {
            Material::Coefficients {
                sigma_a,
                sigma_s,
                g,
                ..
            } => (*sigma_a, *sigma_s, *g),
            m => panic!("{m:?}"),
        };
        let (a, s, g) = coefficients(&file);
        let (plain_a, plain_s, _) = coefficients(&plain);
        assert_eq!((plain_s, g), ([0.0; 3], [0.3; 3]));
        for c in 0..3 {
            assert!(
                (a[c] + s[c] - plain_a[c]).abs() < 1e-6 * plain_a[c],
                "{a:?} {s:?}"
            );
            assert!(s[c] > 0.0);
        }
        // The multi-scatter colour texture is the skin's; the wall has none.
        assert_eq!(file.object_textures[0].map(|t| t.texture), Some(0));
        assert_eq!(file.object_textures[1], None);
        let w = &file.warnings;
        let expect = "material 0 \"skin\": KHR_materials_volume: thicknessTexture ignored";
        assert!(
            w.iter().any(|m| m == expect),
            "`{expect}` missing from {w:?}"
        );
        assert!(
            !w.iter().any(|m| m.contains("multiscatterColorTexture")),
            "{w:?}"
        );
        for used in ["multiscatterColor ignored", "scatterAnisotropy ignored"] {
            assert!(!w.iter().any(|m| m.contains(used)), "{used}: {w:?}");
        }
        assert!(
            !w.iter()
                .any(|m| m.contains("extension KHR_materials_volume_scatter")),
            "{w:?}"
        );
    }

    #[test]
    fn a_bad_volume_value_names_the_file_the_material_and_the_field() {
        let bad = skin(serde_json::json!({"scatterAnisotropy": 1.5}));
        let e = load_volume_scene(bad, "bad.gltf").unwrap_err().to_string();
        assert!(
            e.contains("bad.gltf: glTF: material 0 \"skin\": KHR_materials_volume_scatter.scatterAnisotropy = 1.5 (expected more than -1 and less than 1)"),
            "{e}"
        );
    }

    #[test]
    fn lights_look_down_their_node_minus_z_in_lux() {
        let mut w = Warnings::default();
        let label = node_label(&serde_json::json!({"name": "sun"}), 3);
        // A node turned -90 degrees about x: its -Z points down (-Y), so the light lies towards +Y.
        let world = Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
        let sun = serde_json::json!({"type": "directional", "intensity": 3.0});
        let Light::Directional {
            direction,
            irradiance,
            ..
        } = convert_light(&sun, 0, &label, world, 1000.0, &mut w)
            .unwrap()
            .unwrap()
        else {
            panic!("a directional light")
        };
        assert!(
            (Vec3::from(direction) - Vec3::Y).length() < 1e-6,
            "{direction:?}"
        );
        assert_eq!(irradiance, 3.0);
        // 8 cd in a file whose unit is 0.5 m: at 2 units (1 m) the irradiance is 8 lux = I / 2^2.
        let bulb = serde_json::json!({"type": "spot", "intensity": 8.0});
        let Light::Point { intensity, .. } =
            convert_light(&bulb, 1, &label, Mat4::IDENTITY, 500.0, &mut w)
                .unwrap()
                .unwrap()
        else {
            panic!("a point light")
        };
        assert_eq!(intensity / 4.0, 8.0);
        assert!(
            w.list.iter().any(|m| m.contains("spot light approximated")),
            "{:?}",
            w.list
        );
    }
}
