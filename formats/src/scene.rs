//! The RON scene format: camera, render settings, objects with meshes and materials, lights.
//!
//! Every struct rejects unknown fields, so a misspelt key is an error that lists the valid ones
//! rather than a silently ignored setting. Paths inside a scene are relative to the scene file.
//! Directions are in scene coordinates (right-handed, +y up by convention).

use crate::envlights::EnvironmentLights;
use crate::error::{Error, Result};
use crate::limits::{self, show, show3};
use crate::lowdiscrepancy::radical_inverse;
use crate::material::{Material, Resolved, Rgb};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A whole scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Millimetres per scene unit. Material coefficients are per millimetre, so they are
    /// multiplied by this once at load time.
    pub unit_mm: f32,
    pub camera: Camera,
    #[serde(default)]
    pub settings: Settings,
    pub objects: Vec<Object>,
    pub lights: Vec<Light>,
}

/// A pinhole camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    #[serde(default = "y_up")]
    pub up: [f32; 3],
    /// Vertical field of view in degrees.
    #[serde(default = "default_fov")]
    pub fov_y_deg: f32,
}

fn y_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}

fn default_fov() -> f32 {
    35.0
}

/// Render settings; every field has a default (the seed thesis's, where it gives one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// Output image size in pixels (width, height).
    pub size: (u32, u32),
    /// N: BSSRDF samples per radiance-map texel, per light, per frame.
    pub samples: u32,
    /// W_s: radiance-map size in texels (square, one layer per direction).
    pub radiance_size: u32,
    /// W_l: light-map size in texels (square, one per directional or point light).
    pub light_size: u32,
    /// Frames accumulated by `lucent render` (progressive refinement).
    pub frames: u32,
    /// Linear scale applied before tone mapping.
    pub exposure: f32,
    pub tone_map: ToneMap,
    /// Seed of every random choice (sample pattern rotations), for reproducible images.
    pub seed: u64,
    pub model: BssrdfModel,
    /// M: number of precomputed disk sample points.
    pub disk_points: u32,
    /// Depth bias of the radiance-map visibility test, in scene units.
    pub depth_bias: f32,
    /// Background colour (linear RGB) where no object or environment is seen.
    pub background: Rgb,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            size: (512, 512),
            samples: 32,
            radiance_size: 512,
            light_size: 512,
            frames: 100,
            exposure: 1.0,
            tone_map: ToneMap::default(),
            seed: 1,
            model: BssrdfModel::Directional,
            disk_points: 1000,
            depth_bias: 0.0024,
            background: [0.0; 3],
        }
    }
}

/// Mapping from linear radiance to display values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ToneMap {
    /// The seed's `1 - exp(-x)` followed by a display gamma (1.8 in the thesis).
    Exponential { gamma: f32 },
    /// Clamp to [0, 1] and encode with the sRGB transfer function.
    Srgb,
}

impl Default for ToneMap {
    fn default() -> Self {
        ToneMap::Exponential { gamma: 1.8 }
    }
}

/// Which diffusion BSSRDF integrates light under the surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum BssrdfModel {
    /// Frisvad et al. 2014.
    #[default]
    Directional,
    /// Jensen et al. 2001, for comparison.
    Standard,
}

/// A mesh instance with a material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Object {
    /// A name for messages and the player; defaults to the mesh's file stem.
    #[serde(default)]
    pub name: Option<String>,
    /// OBJ, glTF or GLB file, relative to the scene file.
    pub mesh: PathBuf,
    #[serde(default)]
    pub transform: Transform,
    pub material: Material,
    /// Radiance-map camera directions (translucent objects only).
    #[serde(default)]
    pub directions: Directions,
    /// For a glTF or GLB mesh: the one primitive this object is (none: every primitive of the
    /// file's scene, merged into one mesh).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub primitive: Option<GltfPrimitive>,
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

/// Object-to-world transform: scale, then rotation (Euler angles in degrees about x, then y,
/// then z), then translation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Transform {
    pub translation: [f32; 3],
    pub rotation_deg: [f32; 3],
    /// Uniform scale (uniform so that normals and distances stay consistent).
    pub scale: f32,
}

impl Default for Transform {
    fn default() -> Self {
        Transform {
            translation: [0.0; 3],
            rotation_deg: [0.0; 3],
            scale: 1.0,
        }
    }
}

/// The K directions from which a translucent object's radiance maps are rendered.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Directions {
    /// An explicit list of view directions (need not be normalised).
    Authored(Vec<[f32; 3]>),
    /// K points of a spherical Fibonacci lattice: nearly uniform.
    Fibonacci(u32),
    /// K points from the 2-3 Halton sequence mapped to the sphere.
    Halton(u32),
}

impl Default for Directions {
    fn default() -> Self {
        Directions::Fibonacci(16)
    }
}

impl Directions {
    /// Number of directions K.
    pub fn count(&self) -> usize {
        match self {
            Directions::Authored(v) => v.len(),
            Directions::Fibonacci(k) | Directions::Halton(k) => *k as usize,
        }
    }

    /// The unit direction vectors.
    pub fn vectors(&self) -> Vec<[f32; 3]> {
        match self {
            Directions::Authored(v) => v.iter().map(|d| normalize(*d)).collect(),
            Directions::Fibonacci(k) => {
                let k = *k as usize;
                let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
                (0..k)
                    .map(|i| {
                        let y = 1.0 - (2.0 * i as f64 + 1.0) / k as f64;
                        let phi = golden * i as f64;
                        sphere_point(y, phi)
                    })
                    .collect()
            }
            Directions::Halton(k) => (0..*k as usize)
                .map(|i| {
                    let y = 1.0 - 2.0 * radical_inverse(i as u64 + 1, 2);
                    let phi = 2.0 * std::f64::consts::PI * radical_inverse(i as u64 + 1, 3);
                    sphere_point(y, phi)
                })
                .collect(),
        }
    }
}

fn sphere_point(y: f64, phi: f64) -> [f32; 3] {
    let r = (1.0 - y * y).max(0.0).sqrt();
    [(r * phi.cos()) as f32, y as f32, (r * phi.sin()) as f32]
}

fn normalize(v: [f32; 3]) -> [f32; 3] {
    let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    [v[0] / len, v[1] / len, v[2] / len]
}

/// A light source. Radiometric values are linear RGB; `color` multiplies the scalar strength.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Light {
    /// A distant light. `direction` points from the scene towards the light (w_l in METHOD.md);
    /// `irradiance` is measured on a surface perpendicular to it.
    Directional {
        direction: [f32; 3],
        #[serde(default = "white")]
        color: Rgb,
        irradiance: f32,
        #[serde(default = "yes")]
        enabled: bool,
    },
    /// An isotropic point light of radiant intensity `intensity` (per steradian).
    Point {
        position: [f32; 3],
        #[serde(default = "white")]
        color: Rgb,
        intensity: f32,
        #[serde(default = "yes")]
        enabled: bool,
    },
    /// An environment, as the directional lights `lucent import-env` wrote, with an optional
    /// equirectangular EXR drawn as background.
    Environment {
        lights: PathBuf,
        #[serde(default)]
        background: Option<PathBuf>,
        #[serde(default = "one")]
        scale: f32,
        #[serde(default = "yes")]
        enabled: bool,
    },
}

fn white() -> Rgb {
    [1.0; 3]
}

fn yes() -> bool {
    true
}

fn one() -> f32 {
    1.0
}

impl Light {
    pub fn enabled(&self) -> bool {
        match self {
            Light::Directional { enabled, .. }
            | Light::Point { enabled, .. }
            | Light::Environment { enabled, .. } => *enabled,
        }
    }
}

/// RON options used for every Lucent file: `Some(..)` may be omitted around optional values.
pub(crate) fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Parses scene text; `path` is only used in error messages. A leading UTF-8 byte-order mark
/// is skipped (some editors write one).
pub fn parse(text: &str, path: &Path) -> Result<Scene> {
    ron_options()
        .from_str::<Scene>(text.strip_prefix('\u{feff}').unwrap_or(text))
        .map_err(|e| Error::ron(path, e))
}

/// Reads a RON file as text: it must be a regular file (not a folder, FIFO or device) and valid
/// UTF-8 ([`decode_text`]).
pub(crate) fn read_text(path: &Path) -> Result<String> {
    decode_text(read_regular(path)?, path)
}

/// Turns a RON file's bytes into text: invalid UTF-8 is reported with the line and column of
/// the first bad byte; `path` is only used in messages.
pub fn decode_text(bytes: Vec<u8>, path: &Path) -> Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let good = std::str::from_utf8(good).expect("the prefix up to valid_up_to is UTF-8");
        let line = good.matches('\n').count() + 1;
        let col = good.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Error::Parse {
            path: path.to_path_buf(),
            line,
            col,
            message: format!(
                "invalid UTF-8 (byte 0x{:02x}); Lucent's RON files are UTF-8 text",
                e.as_bytes()[good.len()]
            ),
        }
    })
}

/// Reads a whole file that must be a regular file: a folder, FIFO or device is refused before it
/// is opened (reading a FIFO would block, a device would never end).
pub(crate) fn read_regular(path: &Path) -> Result<Vec<u8>> {
    check_regular(path)?;
    std::fs::read(path).map_err(|e| Error::io(path, e))
}

/// Fails unless `path` is (or links to) an existing regular file of at most
/// [`limits::MAX_FILE_BYTES`], naming what it is instead.
pub(crate) fn check_regular(path: &Path) -> Result<()> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_file() {
        if meta.len() > limits::MAX_FILE_BYTES {
            return Err(Error::invalid(
                path,
                format!(
                    "{} bytes is larger than Lucent reads ({} bytes)",
                    meta.len(),
                    limits::MAX_FILE_BYTES
                ),
            ));
        }
        return Ok(());
    }
    let what = if meta.is_dir() {
        "a folder"
    } else {
        crate::atomic::special_kind(&meta)
    };
    Err(Error::invalid(
        path,
        format!("is {what}, not a regular file"),
    ))
}

/// The first identifier of RON text after a byte-order mark, white space, comments and
/// `#![enable(...)]` attributes (`Scene`, `EnvironmentLights`), if there is one.
pub(crate) fn leading_identifier(text: &str) -> Option<&str> {
    let mut rest = text.strip_prefix('\u{feff}').unwrap_or(text);
    loop {
        rest = rest.trim_start();
        if let Some(r) = rest.strip_prefix("//") {
            rest = r.split_once('\n').map_or("", |(_, after)| after);
        } else if let Some(r) = rest.strip_prefix("/*") {
            rest = r.split_once("*/").map_or("", |(_, after)| after);
        } else if let Some(r) = rest.strip_prefix("#!") {
            rest = r.split_once(']').map_or("", |(_, after)| after);
        } else {
            break;
        }
    }
    let end = rest
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    (end > 0).then(|| &rest[..end])
}

/// Serialises a scene to pretty RON that [`parse`] reads back to an equal scene.
pub fn to_ron(scene: &Scene) -> String {
    let pretty = ron::ser::PrettyConfig::new()
        .struct_names(true)
        .depth_limit(4);
    ron_options()
        .to_string_pretty(scene, pretty)
        .expect("a Scene always serialises: it has no maps with non-string keys")
}

/// A parsed and validated scene together with where it came from.
#[derive(Debug, Clone)]
pub struct SceneFile {
    pub path: PathBuf,
    pub scene: Scene,
    /// Per object, the resolved material (same order as `scene.objects`).
    pub materials: Vec<Resolved>,
    /// Per object, the resolved mesh path.
    pub mesh_paths: Vec<PathBuf>,
    /// Per light, the environment lights it references (None for other kinds).
    pub environments: Vec<Option<EnvironmentLights>>,
    /// What the file holds that the scene leaves out (a glTF file's textures, spot cones, ...).
    pub warnings: Vec<String>,
    /// A glTF scene's own parsed file, for [`crate::mesh::Loader::for_scene`].
    pub(crate) parsed_gltf: crate::mesh::ParsedGltf,
}

impl SceneFile {
    /// Resolves a path written in the scene file against the scene's folder.
    pub fn resolve(&self, written: &Path) -> PathBuf {
        resolve_relative(&self.path, written)
    }

    /// The display name of object `i`.
    pub fn object_name(&self, i: usize) -> String {
        object_name(&self.scene.objects[i], i)
    }
}

fn object_name(o: &Object, i: usize) -> String {
    o.name.clone().unwrap_or_else(|| {
        o.mesh
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| format!("object {i}"))
    })
}

fn resolve_relative(referrer: &Path, written: &Path) -> PathBuf {
    if written.is_absolute() {
        return written.to_path_buf();
    }
    referrer
        .parent()
        .unwrap_or_else(|| Path::new("."))
        .join(written)
}

/// Reads, parses and validates a scene file: values are checked, presets are looked up, and
/// every file the scene references must exist (environment light lists are loaded too). A
/// `.gltf` or `.glb` file is a scene too, converted by [`crate::gltf_scene`].
pub fn load(path: &Path) -> Result<SceneFile> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if matches!(ext.as_str(), "gltf" | "glb") {
        return crate::gltf_scene::load(path);
    }
    if let Some(what) = match ext.as_str() {
        "obj" => Some("a mesh"),
        "exr" | "png" => Some("an image"),
        _ => None,
    } {
        return Err(Error::invalid(
            path,
            format!(
                "this is {what}, not a scene (a scene is a .ron file whose objects name meshes, or a .gltf or .glb file)"
            ),
        ));
    }
    let text = read_text(path)?;
    if leading_identifier(&text) == Some("EnvironmentLights") {
        return Err(Error::invalid(
            path,
            "this is a light list written by `lucent import-env`, not a scene (an Environment light of a scene reads it)",
        ));
    }
    let scene = parse(&text, path)?;
    validate(path, scene)
}

/// Validates an already parsed scene as [`load`] does; `path` locates relative files.
pub fn validate(path: &Path, scene: Scene) -> Result<SceneFile> {
    let bad = |m: String| Error::invalid(path, m);
    let (lo, hi) = limits::UNIT_MM;
    if !(scene.unit_mm >= lo && scene.unit_mm <= hi) {
        return Err(bad(format!(
            "unit_mm = {} is invalid (expected millimetres per scene unit, {lo:e} to {hi:e})",
            show(scene.unit_mm)
        )));
    }
    check_camera(&scene.camera).map_err(bad)?;
    check_settings(&scene.settings).map_err(bad)?;
    if scene.objects.is_empty() {
        return Err(bad("the scene has no objects".into()));
    }
    if scene.objects.len() > limits::MAX_OBJECTS {
        return Err(bad(format!(
            "the scene has {} objects (at most {})",
            scene.objects.len(),
            limits::MAX_OBJECTS
        )));
    }
    let mut materials = Vec::new();
    let mut mesh_paths = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        let what = format!("object \"{}\"", object_name(o, i));
        let m = o
            .material
            .resolve(&format!("{what} material"))
            .map_err(bad)?;
        if let Resolved::Translucent { medium, .. } = m {
            check_medium_in_scene_units(&what, &medium, scene.unit_mm).map_err(bad)?;
        }
        check_transform(&what, &o.transform).map_err(bad)?;
        if matches!(m, Resolved::Translucent { .. }) {
            let k = o.directions.count();
            if k == 0 || k > limits::MAX_DIRECTIONS as usize {
                return Err(bad(format!(
                    "{what} directions: K = {k} (expected 1 to {} radiance-map directions)",
                    limits::MAX_DIRECTIONS
                )));
            }
            if let Directions::Authored(v) = &o.directions
                && let Some(d) = v.iter().find(|d| !is_direction(d))
            {
                return Err(bad(format!(
                    "{what} directions: {} is not a direction (expected a non-zero vector, components within {:e})",
                    show3(d),
                    limits::MAX_COORDINATE
                )));
            }
        }
        mesh_paths.push(existing(path, "mesh", &o.mesh)?);
        materials.push(m);
    }
    let mut environments = Vec::new();
    for (i, l) in scene.lights.iter().enumerate() {
        environments.push(check_light(path, i, l)?);
    }
    check_light_maps(&scene.lights, &environments).map_err(bad)?;
    Ok(SceneFile {
        path: path.to_path_buf(),
        scene,
        materials,
        mesh_paths,
        environments,
        warnings: Vec::new(),
        parsed_gltf: Default::default(),
    })
}

/// The medium as the renderers use it (coefficients per scene unit) must keep sigma_tr and the
/// diffusion constants finite: see [`limits::MAX_COEFFICIENT`].
fn check_medium_in_scene_units(
    what: &str,
    medium: &crate::material::Medium,
    unit_mm: f32,
) -> std::result::Result<(), String> {
    let m = medium.scaled(unit_mm);
    let max = limits::MAX_COEFFICIENT;
    for (name, v) in [("sigma_a", m.sigma_a), ("sigma_s", m.sigma_s)] {
        if !limits::within(&v, max) {
            return Err(format!(
                "{what} material: {name} x density x unit_mm = {} per scene unit is beyond {max:e} (lower the density or the coefficients, or unit_mm)",
                show3(&v)
            ));
        }
    }
    let sp = m.sigma_s_prime();
    for (c, (a, s)) in m.sigma_a.iter().zip(sp).enumerate() {
        let extinction = a + s;
        if extinction < limits::MIN_EXTINCTION {
            return Err(format!(
                "{what} material: channel {c} has sigma_a + sigma_s' = {} per scene unit, below {:e} (raise the density or unit_mm)",
                show(extinction),
                limits::MIN_EXTINCTION
            ));
        }
    }
    let tr = m.sigma_tr();
    if !tr.iter().all(|v| v.is_finite()) {
        return Err(format!(
            "{what} material: sigma_tr = {} per scene unit is not finite",
            show3(&tr)
        ));
    }
    Ok(())
}

fn check_transform(what: &str, t: &Transform) -> std::result::Result<(), String> {
    let max = limits::MAX_COORDINATE;
    if !limits::within(&t.translation, max) {
        return Err(format!(
            "{what} transform: translation {} (expected components within {max:e} scene units)",
            show3(&t.translation)
        ));
    }
    if !limits::within(&t.rotation_deg, 1e5) {
        return Err(format!(
            "{what} transform: rotation_deg {} (expected angles within 1e5 degrees)",
            show3(&t.rotation_deg)
        ));
    }
    if !(t.scale > 0.0 && t.scale <= max) {
        return Err(format!(
            "{what} transform: scale = {} (expected 0 < scale <= {max:e})",
            show(t.scale)
        ));
    }
    Ok(())
}

impl SceneFile {
    /// Every file this scene reads: the scene itself, meshes, light lists and background maps
    /// (what no output of a command rendering it may replace).
    pub fn inputs(&self) -> Vec<PathBuf> {
        let mut files = vec![self.path.clone()];
        files.extend(self.mesh_paths.iter().cloned());
        for l in &self.scene.lights {
            if let Light::Environment {
                lights, background, ..
            } = l
            {
                files.push(self.resolve(lights));
                files.extend(background.as_ref().map(|b| self.resolve(b)));
            }
        }
        files
    }

    /// Checks that object `i`'s mesh, with the mesh's `(min, max)` bounds in file coordinates,
    /// stays within [`limits::MAX_COORDINATE`] of the origin after the object's transform
    /// (rotation keeps lengths, so `scale |p| + |t|` bounds every transformed vertex).
    pub fn check_placement(&self, i: usize, bounds: ([f32; 3], [f32; 3])) -> Result<()> {
        let t = &self.scene.objects[i].transform;
        let (lo, hi) = bounds;
        let reach: f64 = (0..3)
            .map(|c| f64::from(lo[c].abs().max(hi[c].abs())).powi(2))
            .sum::<f64>()
            .sqrt();
        let placed = f64::from(t.scale) * reach + f64::from(len(&t.translation));
        let max = f64::from(limits::MAX_COORDINATE);
        if placed > max {
            return Err(Error::invalid(
                &self.path,
                format!(
                    "object \"{}\": its mesh {} reaches {reach:e} from its origin, {placed:e} scene units after scale and translation (expected within {max:e}; lower the scale)",
                    self.object_name(i),
                    self.mesh_paths[i].display()
                ),
            ));
        }
        Ok(())
    }
}

/// Counts the light maps the lights need (see [`limits::MAX_LIGHT_MAPS`]).
fn check_light_maps(
    lights: &[Light],
    environments: &[Option<EnvironmentLights>],
) -> std::result::Result<(), String> {
    let (mut directional, mut point, mut from_env) = (0usize, 0usize, 0usize);
    for (l, env) in lights.iter().zip(environments) {
        match l {
            Light::Directional { .. } => directional += 1,
            Light::Point { .. } => point += 1,
            Light::Environment { .. } => {
                from_env += env.as_ref().map_or(0, |e| e.lights.len());
            }
        }
    }
    let maps = directional + 6 * point + from_env;
    if maps > limits::MAX_LIGHT_MAPS {
        let mut parts = Vec::new();
        if directional > 0 {
            parts.push(format!("{directional} directional lights (1 each)"));
        }
        if point > 0 {
            parts.push(format!("{point} point lights (6 each)"));
        }
        if from_env > 0 {
            parts.push(format!("{from_env} environment lights (1 each)"));
        }
        return Err(format!(
            "the lights need {maps} light maps: {}; at most {} are supported",
            parts.join(", "),
            limits::MAX_LIGHT_MAPS
        ));
    }
    Ok(())
}

fn existing(referrer: &Path, what: &'static str, written: &Path) -> Result<PathBuf> {
    let resolved = resolve_relative(referrer, written);
    match std::fs::metadata(&resolved) {
        Ok(m) if m.is_file() => Ok(resolved),
        Ok(m) => Err(Error::NotAFile {
            referrer: referrer.to_path_buf(),
            what,
            written: written.display().to_string(),
            resolved,
            is: if m.is_dir() {
                "a folder"
            } else {
                crate::atomic::special_kind(&m)
            },
        }),
        Err(_) => Err(Error::MissingFile {
            referrer: referrer.to_path_buf(),
            what,
            written: written.display().to_string(),
            resolved,
        }),
    }
}

fn check_light(path: &Path, i: usize, l: &Light) -> Result<Option<EnvironmentLights>> {
    let bad = |m: String| Error::invalid(path, format!("light {i}: {m}"));
    let max = limits::MAX_RADIOMETRIC;
    // Colour and strength separately, then their product, which is what the renderers use.
    let check_strength = |name: &str, c: &Rgb, v: f32| {
        if !c.iter().all(|x| x.is_finite() && *x >= 0.0) {
            return Err(bad(format!("color {} must be finite and >= 0", show3(c))));
        }
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(format!("{name} = {} must be finite and >= 0", show(v))));
        }
        if c.iter().any(|x| x * v > max) {
            return Err(bad(format!(
                "{name} x color = {} is beyond {max:e}",
                show3(&c.map(|x| x * v))
            )));
        }
        Ok(())
    };
    match l {
        Light::Directional {
            direction,
            color,
            irradiance,
            ..
        } => {
            if !is_direction(direction) {
                return Err(bad(format!(
                    "direction {} is not a direction (expected a non-zero vector towards the light, components within {:e})",
                    show3(direction),
                    limits::MAX_COORDINATE
                )));
            }
            check_strength("irradiance", color, *irradiance)?;
            Ok(None)
        }
        Light::Point {
            position,
            color,
            intensity,
            ..
        } => {
            if !limits::within(position, limits::MAX_COORDINATE) {
                return Err(bad(format!(
                    "position {} (expected components within {:e} scene units)",
                    show3(position),
                    limits::MAX_COORDINATE
                )));
            }
            check_strength("intensity", color, *intensity)?;
            Ok(None)
        }
        Light::Environment {
            lights,
            background,
            scale,
            ..
        } => {
            if !(scale.is_finite() && *scale >= 0.0) {
                return Err(bad(format!(
                    "scale = {} must be finite and >= 0",
                    show(*scale)
                )));
            }
            let lights_path = existing(path, "environment lights", lights)?;
            if let Some(bg) = background {
                existing(path, "environment background", bg)?;
            }
            let env = crate::envlights::load(&lights_path)?;
            if let Some((j, l)) = env
                .lights
                .iter()
                .enumerate()
                .find(|(_, l)| l.irradiance.iter().any(|e| e * scale > max))
            {
                return Err(bad(format!(
                    "scale {} times the irradiance {} of light {j} of {} is beyond {max:e}",
                    show(*scale),
                    show3(&l.irradiance),
                    lights_path.display()
                )));
            }
            Ok(Some(env))
        }
    }
}

fn check_camera(c: &Camera) -> std::result::Result<(), String> {
    let max = limits::MAX_COORDINATE;
    for (name, v) in [("eye", &c.eye), ("target", &c.target)] {
        if !limits::within(v, max) {
            return Err(format!(
                "camera: {name} {} (expected components within {max:e} scene units)",
                show3(v)
            ));
        }
    }
    if !is_direction(&c.up) {
        return Err(format!(
            "camera: up {} is not a direction (expected a non-zero vector, components within {max:e})",
            show3(&c.up)
        ));
    }
    let view = [
        c.target[0] - c.eye[0],
        c.target[1] - c.eye[1],
        c.target[2] - c.eye[2],
    ];
    if len(&view) < limits::MIN_DIRECTION {
        return Err("camera: eye and target coincide".into());
    }
    if !(c.fov_y_deg > 0.01 && c.fov_y_deg < 179.0) {
        return Err(format!(
            "camera: fov_y_deg = {} (expected 0.01 < fov < 179 degrees)",
            show(c.fov_y_deg)
        ));
    }
    Ok(())
}

fn check_settings(s: &Settings) -> std::result::Result<(), String> {
    let (w, h) = s.size;
    let max = limits::MAX_IMAGE_SIDE as u32;
    if w == 0 || h == 0 || w > max || h > max {
        return Err(format!(
            "settings: size = ({w}, {h}) (expected 1 to {max} pixels each)"
        ));
    }
    for (name, v, max) in [
        ("radiance_size", s.radiance_size, limits::MAX_RADIANCE_SIZE),
        ("light_size", s.light_size, limits::MAX_LIGHT_SIZE),
    ] {
        if !(limits::MIN_MAP_SIZE..=max).contains(&v) {
            return Err(format!(
                "settings: {name} = {v} (expected {} to {max} texels)",
                limits::MIN_MAP_SIZE
            ));
        }
    }
    if s.samples == 0 || s.samples > limits::MAX_SAMPLES {
        return Err(format!(
            "settings: samples = {} (expected 1 to {} per texel per frame)",
            s.samples,
            limits::MAX_SAMPLES
        ));
    }
    if s.frames == 0 {
        return Err("settings: frames must be at least 1".into());
    }
    if s.disk_points == 0 || s.disk_points > 65536 {
        return Err(format!(
            "settings: disk_points = {} (expected 1 to 65536)",
            s.disk_points
        ));
    }
    if !(s.exposure > 0.0 && s.exposure <= limits::MAX_EXPOSURE) {
        return Err(format!(
            "settings: exposure = {} (expected 0 < exposure <= {:e})",
            show(s.exposure),
            limits::MAX_EXPOSURE
        ));
    }
    if !(s.depth_bias >= 0.0 && s.depth_bias <= limits::MAX_COORDINATE) {
        return Err(format!(
            "settings: depth_bias = {} (expected 0 to {:e} scene units)",
            show(s.depth_bias),
            limits::MAX_COORDINATE
        ));
    }
    if let ToneMap::Exponential { gamma } = s.tone_map {
        let (lo, hi) = limits::GAMMA;
        if !(gamma >= lo && gamma <= hi) {
            return Err(format!(
                "settings: tone_map gamma = {} (expected {lo} to {hi})",
                show(gamma)
            ));
        }
    }
    let b = &s.background;
    if !b.iter().all(|v| *v >= 0.0 && *v <= limits::MAX_RADIOMETRIC) {
        return Err(format!(
            "settings: background = {} (expected linear RGB, each 0 to {:e})",
            show3(b),
            limits::MAX_RADIOMETRIC
        ));
    }
    Ok(())
}

/// A usable direction as written: finite components within the coordinate limit (so the squared
/// length cannot overflow when it is normalised) and not too short.
fn is_direction(v: &[f32; 3]) -> bool {
    limits::within(v, limits::MAX_COORDINATE) && len(v) >= limits::MIN_DIRECTION
}

fn len(v: &[f32; 3]) -> f32 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
Scene(
    unit_mm: 10.0,
    camera: (eye: (0, 0, 5), target: (0, 0, 0)),
    objects: [
        (mesh: "sphere.obj", material: Preset(name: "potato")),
    ],
    lights: [
        Directional(direction: (0, 1, 0), irradiance: 1.0),
    ],
)"#;

    #[test]
    fn minimal_scene_takes_defaults() {
        let s = parse(MINIMAL, Path::new("m.ron")).unwrap();
        assert_eq!(s.settings, Settings::default());
        assert_eq!(s.objects[0].directions, Directions::Fibonacci(16));
        assert_eq!(s.camera.up, [0.0, 1.0, 0.0]);
    }

    #[test]
    fn round_trip_is_equal() {
        let mut s = parse(MINIMAL, Path::new("m.ron")).unwrap();
        s.objects[0].directions = Directions::Authored(vec![[1.0, 0.0, 0.0], [0.0, 0.5, 0.5]]);
        s.lights.push(Light::Environment {
            lights: "env.ron".into(),
            background: Some("env.exr".into()),
            scale: 2.0,
            enabled: false,
        });
        let text = to_ron(&s);
        let again = parse(&text, Path::new("again.ron")).unwrap();
        assert_eq!(s, again, "{text}");
    }

    #[test]
    fn syntax_error_names_line_and_column() {
        let text = "Scene(\n    unit_mm: 10.0,\n    camera: (eye: (0, 0, 5) target: (0, 0, 0)),\n";
        let err = parse(text, Path::new("broken.ron"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("broken.ron:3:"), "{err}");
    }

    #[test]
    fn misspelt_field_lists_valid_ones() {
        let text = MINIMAL.replace("unit_mm", "units_mm");
        let err = parse(&text, Path::new("s.ron")).unwrap_err().to_string();
        assert!(err.contains("units_mm"), "{err}");
        assert!(err.contains("unit_mm") && err.contains("camera"), "{err}");
    }

    #[test]
    fn missing_field_is_named() {
        let text = MINIMAL.replace("mesh: \"sphere.obj\", ", "");
        let err = parse(&text, Path::new("s.ron")).unwrap_err().to_string();
        assert!(err.contains("mesh"), "{err}");
    }

    #[test]
    fn fibonacci_and_halton_are_unit_and_spread() {
        for d in [Directions::Fibonacci(16), Directions::Halton(16)] {
            let v = d.vectors();
            assert_eq!(v.len(), 16);
            for a in &v {
                assert!((len(a) - 1.0).abs() < 1e-5);
            }
            let mean: [f32; 3] =
                std::array::from_fn(|c| v.iter().map(|a| a[c]).sum::<f32>() / 16.0);
            assert!(
                len(&mean) < 0.2,
                "{d:?} directions are lopsided: mean {mean:?}"
            );
        }
    }
}
