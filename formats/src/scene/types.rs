//! The scene's types: what a RON scene file holds, read and written by serde as they are, and
//! [`SceneFile`], a validated scene with where it came from.

use super::from_gltf::VolumeScatter;
use crate::animation::{Pose, Rig};
use crate::envlights::EnvironmentLights;
use crate::lowdiscrepancy::radical_inverse;
use crate::material::{Material, Resolved, Rgb};
use crate::mesh::{self, GltfPrimitive, ParsedGltf};
use crate::texture::{Texture, UvTransform};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
    /// W_s: the largest radiance-map side in texels (one map per direction). Under
    /// [`MapDensity::Screen`] each object's maps take fewer texels where fewer suffice.
    pub radiance_size: u32,
    /// How many texels each object's radiance maps get.
    pub map_density: MapDensity,
    /// The most GPU memory all maps of a frame (light maps, radiance-map geometry and
    /// accumulation) may take, in MiB; under [`MapDensity::Screen`] the radiance maps are made
    /// coarser until they fit.
    pub map_budget_mib: u32,
    /// W_l: light-map size in texels (square, one per directional or point light).
    pub light_size: u32,
    /// Frames accumulated by `lucent render` (progressive refinement).
    pub frames: u32,
    /// Linear scale applied before tone mapping.
    pub exposure: f32,
    pub tone_map: ToneMap,
    /// Seed of every random choice (sample pattern rotations), for reproducible images.
    pub seed: u64,
    /// The BSSRDF model; `None` (the default) leaves the choice to the renderer, which takes
    /// the most faithful model that renders every material of the scene ([`BssrdfModel::FAITHFUL`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model: Option<BssrdfModel>,
    /// M: number of precomputed disk sample points.
    pub disk_points: u32,
    /// Depth bias of the radiance-map visibility test, in scene units.
    pub depth_bias: f32,
    /// Temporal reuse: after a small move of a light or an object, the radiance maps' running
    /// mean keeps up to this many frames of its history (each new frame weighs at least
    /// 1 / (history + 1)) instead of restarting; fewer the faster the change, none after a turn
    /// of more than a fraction of a degree a frame (a kept history trails moving shadows). 0
    /// restarts on every change.
    pub history: u32,
    /// The spatial filter: while the radiance maps hold fewer frames than this (after a
    /// restart), the combination reads them through a wider filter (a tent over 4 x 4 texels
    /// instead of the bilinear 2 x 2), trading about a texel of blur for a quarter of the noise;
    /// 0 never filters. A converged image is unchanged.
    pub filter_frames: u32,
    /// Background colour (linear RGB) where no object or environment is seen.
    pub background: Rgb,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            size: (512, 512),
            samples: 32,
            radiance_size: 512,
            map_density: MapDensity::default(),
            map_budget_mib: DEFAULT_MAP_BUDGET_MIB,
            light_size: 512,
            frames: 100,
            exposure: 1.0,
            tone_map: ToneMap::default(),
            seed: 1,
            model: None,
            disk_points: 1000,
            depth_bias: 0.0024,
            history: DEFAULT_HISTORY,
            filter_frames: DEFAULT_FILTER_FRAMES,
            background: [0.0; 3],
        }
    }
}

impl Settings {
    /// The model the renderers use: the scene's choice, which a loaded scene always has
    /// (`Scene::from_file` in the engine resolves `None`), else the most faithful model.
    pub fn model(&self) -> BssrdfModel {
        self.model.unwrap_or(BssrdfModel::FAITHFUL[0])
    }
}

/// The default of [`Settings::history`].
pub const DEFAULT_HISTORY: u32 = 16;

/// The default of [`Settings::filter_frames`].
pub const DEFAULT_FILTER_FRAMES: u32 = 4;

/// The default of [`Settings::map_budget_mib`]: room for a few dozen translucent objects at
/// the seed's settings, small beside a mid-range GPU's memory and a software adapter's.
pub const DEFAULT_MAP_BUDGET_MIB: u32 = 128;

/// How the radiance maps' texels are given out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum MapDensity {
    /// A radiance-map texel is about one screen pixel on the object (at its distance from the
    /// camera), each map fitted to the object's outline seen from its direction, at most W_s
    /// texels a side, all of them coarser together where the budget requires.
    #[default]
    Screen,
    /// Every map W_s x W_s texels fitted to the object's bounding sphere, as the seed thesis
    /// has it (its benchmark's memory figures assume this); the budget is not applied.
    Uniform,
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BssrdfModel {
    /// Frisvad et al. 2014, the seed thesis's model.
    Directional,
    /// Jensen et al. 2001, for comparison.
    Standard,
    /// `S_d` from a table of the half-space photon simulation (docs/BSSRDF.md).
    Tabulated,
}

impl BssrdfModel {
    /// Every model, in the order the command line, the player and reports list them.
    pub const ALL: [BssrdfModel; 3] = [
        BssrdfModel::Directional,
        BssrdfModel::Standard,
        BssrdfModel::Tabulated,
    ];

    /// The models a scene that chooses none is rendered with, most faithful first: the first
    /// that renders every material of the scene. Measured against the volumetric path tracer
    /// (docs/QUALITY.md, twelve scenes), the tabulated model is within 3.5 % per channel on the
    /// spheres and 28 % on the bunny's thin parts; the standard dipole is 6 % bright to 59 %
    /// dark and the directional dipole 19 % dark to 84x bright. The standard dipole renders the
    /// media outside the table (albedo 1, eta above 1.6).
    pub const FAITHFUL: [BssrdfModel; 2] = [BssrdfModel::Tabulated, BssrdfModel::Standard];

    /// The name the command line, file metadata and reports use.
    pub fn name(self) -> &'static str {
        match self {
            BssrdfModel::Directional => "directional",
            BssrdfModel::Standard => "standard",
            BssrdfModel::Tabulated => "tabulated",
        }
    }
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
    let len = len(&v);
    [v[0] / len, v[1] / len, v[2] / len]
}

pub(super) fn len(v: &[f32; 3]) -> f32 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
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

/// A texture a material uses: its index in [`SceneFile::textures`] and the transform of the
/// texture coordinates it is looked up with (glTF's KHR_texture_transform; the identity for a
/// RON scene's texture).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TextureUse {
    pub texture: usize,
    pub transform: UvTransform,
}

/// A parsed and validated scene together with where it came from.
#[derive(Debug, Clone)]
pub struct SceneFile {
    pub path: PathBuf,
    pub scene: Scene,
    /// Per object, the resolved material (same order as `scene.objects`).
    pub materials: Vec<Resolved>,
    /// Per object, the resolved mesh path (the mesh's name where the meshes are in memory).
    pub mesh_paths: Vec<PathBuf>,
    /// The files the meshes read besides themselves: the external buffers of glTF meshes.
    pub mesh_inputs: Vec<PathBuf>,
    /// Per light, the environment lights it references (None for other kinds).
    pub environments: Vec<Option<EnvironmentLights>>,
    /// What the file holds that the scene leaves out (a glTF file's textures, spot cones, ...).
    pub warnings: Vec<String>,
    /// Per object, the volume of its glTF material as the file gives it (KHR_materials_volume
    /// and KHR_materials_volume_scatter, with their defaults); `None` for a material with
    /// neither extension and for every object of a RON scene. The objects' materials take at
    /// most the absorption from it.
    pub volumes: Vec<Option<VolumeScatter>>,
    /// The decoded textures the objects' materials use (each image once).
    pub textures: Vec<Arc<Texture>>,
    /// Per object, the texture its base colour is multiplied by (opaque materials; an index
    /// into `textures`) and how its texture coordinates are transformed.
    pub object_textures: Vec<Option<TextureUse>>,
    /// A glTF scene's node hierarchy and animations (empty for a RON scene and a file without
    /// animations); [`super::from_gltf::load_posed`] poses the scene with them.
    pub rig: Rig,
    /// The time the scene is posed at (its meshes, camera and lights placed by the animations
    /// at that time), `None` for the rest pose.
    pub pose: Option<Pose>,
    /// The meshes are held by the caller ([`super::validate_in_memory`]), not read from files.
    pub meshes_in_memory: bool,
    /// A glTF scene's own parsed file, for [`SceneFile::mesh_loader`].
    pub(crate) parsed_gltf: ParsedGltf,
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

    /// A loader of the objects' meshes that starts with the glTF file the scene itself was read
    /// from (a glTF scene), so its meshes come from that parse.
    pub fn mesh_loader(&self) -> mesh::Loader {
        mesh::Loader::with_parsed(&self.parsed_gltf)
    }
}

pub(super) fn object_name(o: &Object, i: usize) -> String {
    o.name.clone().unwrap_or_else(|| {
        o.mesh
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| format!("object {i}"))
    })
}

pub(super) fn resolve_relative(referrer: &Path, written: &Path) -> PathBuf {
    if written.is_absolute() {
        return written.to_path_buf();
    }
    referrer
        .parent()
        .unwrap_or_else(|| Path::new("."))
        .join(written)
}

#[cfg(test)]
mod tests {
    use super::*;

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
