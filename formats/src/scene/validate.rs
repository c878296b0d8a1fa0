//! Validation of a parsed scene: every value that reaches a renderer is finite and within
//! [`crate::limits`], presets resolve, referenced files exist, light maps fit; errors name the
//! object or light and the field.

use super::types::{
    Camera, Directions, Light, Scene, SceneFile, Settings, TextureUse, ToneMap, Transform,
};
use super::types::{len, object_name, resolve_relative};
use crate::envlights::EnvironmentLights;
use crate::error::{Error, Result};
use crate::files;
use crate::limits::{self, show, show3};
use crate::material::{Material, Resolved, Rgb};
use crate::texture::{self, ColourSpace, Texture, UvTransform};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Validates an already parsed scene as [`load`] does; `path` locates relative files.
///
/// [`load`]: super::load
pub fn validate(path: &Path, scene: Scene) -> Result<SceneFile> {
    check(path, scene, Meshes::Files)
}

/// Validates the scene of the glTF file at `path` whose objects are all primitives of that
/// file, already parsed: `external` are the files its buffers were read from.
pub(super) fn validate_gltf(path: &Path, scene: Scene, external: &[PathBuf]) -> Result<SceneFile> {
    check(path, scene, Meshes::ThisGltf(external))
}

/// Validates a scene whose meshes are held in memory by the caller (a scene built in code):
/// every check of [`validate`], except that an object's `mesh` is the mesh's name, not a file
/// that must exist. `path` names the scene in messages and locates environment light lists.
pub fn validate_in_memory(path: &Path, scene: Scene) -> Result<SceneFile> {
    check(path, scene, Meshes::InMemory)
}

/// Where the objects' meshes come from.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Meshes<'a> {
    /// Files named by the objects, relative to the scene.
    Files,
    /// The glTF file being loaded as the scene, with the files of its external buffers.
    ThisGltf(&'a [PathBuf]),
    /// Meshes the caller holds; the objects' `mesh` fields are their names.
    InMemory,
}

fn check(path: &Path, scene: Scene, meshes: Meshes) -> Result<SceneFile> {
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
    let (textures, object_textures) = load_textures(path, &scene)?;
    let mut materials = Vec::new();
    let mut mesh_paths = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        let what = format!("object \"{}\"", object_name(o, i));
        let texture_mean = object_textures[i].map(|t| textures[t.texture].mean());
        let m = o
            .material
            .resolve(&format!("{what} material"), texture_mean)
            .map_err(|e| bad(e.to_string()))?;
        if let Resolved::Translucent { medium, .. } = m {
            check_medium_in_scene_units(&what, &medium, scene.unit_mm).map_err(bad)?;
        }
        check_transform(&what, &o.transform).map_err(bad)?;
        if matches!(m, Resolved::Translucent { .. }) {
            let k = o.directions.count();
            if let Err(e) = limits::check_directions(k) {
                return Err(bad(format!("{what} directions: K = {k} ({e})")));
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
        mesh_paths.push(match meshes {
            Meshes::Files | Meshes::ThisGltf(_) => existing(path, "mesh", &o.mesh)?,
            Meshes::InMemory => o.mesh.clone(),
        });
        materials.push(m);
    }
    let mut environments = Vec::new();
    for (i, l) in scene.lights.iter().enumerate() {
        environments.push(check_light(path, i, l)?);
    }
    check_light_maps(&scene.lights, &environments).map_err(bad)?;
    let mesh_inputs = match meshes {
        Meshes::Files => gltf_buffer_files(&mesh_paths)?,
        Meshes::ThisGltf(external) => external.to_vec(),
        Meshes::InMemory => Vec::new(),
    };
    // A glTF scene's loader fills in its materials' volumes and textures after this.
    let volumes = vec![None; scene.objects.len()];
    Ok(SceneFile {
        path: path.to_path_buf(),
        scene,
        materials,
        mesh_paths,
        mesh_inputs,
        environments,
        warnings: Vec::new(),
        volumes,
        textures,
        object_textures,
        meshes_in_memory: meshes == Meshes::InMemory,
        parsed_gltf: Default::default(),
        rig: Default::default(),
        pose: None,
    })
}

/// The decoded textures of a scene, and each object's use of one.
type Textures = (Vec<Arc<Texture>>, Vec<Option<TextureUse>>);

/// The textures the objects' materials name (opaque base colours and translucent looks; each
/// file decoded once, sRGB), resolved against the scene's folder, and each object's use of one.
fn load_textures(path: &Path, scene: &Scene) -> Result<Textures> {
    let mut files: Vec<PathBuf> = Vec::new();
    let mut textures = Vec::new();
    let mut uses = Vec::new();
    for o in &scene.objects {
        let (Material::Opaque {
            texture: Some(t), ..
        }
        | Material::Look {
            texture: Some(t), ..
        }) = &o.material
        else {
            uses.push(None);
            continue;
        };
        let file = resolve_relative(path, Path::new(t));
        let index = match files.iter().position(|f| *f == file) {
            Some(i) => i,
            None => {
                textures.push(Arc::new(texture::load(&file, ColourSpace::Srgb)?));
                files.push(file);
                files.len() - 1
            }
        };
        uses.push(Some(TextureUse {
            texture: index,
            transform: UvTransform::default(),
        }));
    }
    Ok((textures, uses))
}

/// The external buffer files of the glTF and GLB files among `mesh_paths` (each file once),
/// with their URIs checked as loading the meshes will check them.
fn gltf_buffer_files(mesh_paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut seen = Vec::new();
    let mut files = Vec::new();
    for p in mesh_paths {
        let ext = p.extension().map(|e| e.to_ascii_lowercase());
        let gltf = ext.is_some_and(|e| e == "gltf" || e == "glb");
        if gltf && !seen.contains(p) {
            seen.push(p.clone());
            files.extend(crate::mesh::external_files(p)?);
        }
    }
    Ok(files)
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
    /// Every file this scene reads: the scene itself, meshes and the external buffers of glTF
    /// meshes, light lists and background maps (what no output of a command rendering it may
    /// replace).
    pub fn inputs(&self) -> Vec<PathBuf> {
        let mut files = vec![self.path.clone()];
        if !self.meshes_in_memory {
            files.extend(self.mesh_paths.iter().cloned());
        }
        files.extend(self.mesh_inputs.iter().cloned());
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
    let maps = limits::light_maps(directional, point, from_env);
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
            is: files::special_kind(&m),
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
    limits::check_size(s.size).map_err(|e| format!("settings: size = ({w}, {h}) ({e})"))?;
    for (name, v, max) in [
        ("radiance_size", s.radiance_size, limits::MAX_RADIANCE_SIZE),
        ("light_size", s.light_size, limits::MAX_LIGHT_SIZE),
    ] {
        limits::check_map_size(v, max).map_err(|e| format!("settings: {name} = {v} ({e})"))?;
    }
    limits::check_map_budget(s.map_budget_mib)
        .map_err(|e| format!("settings: map_budget_mib = {} ({e})", s.map_budget_mib))?;
    limits::check_samples(s.samples)
        .map_err(|e| format!("settings: samples = {} ({e})", s.samples))?;
    if s.frames == 0 {
        return Err("settings: frames must be at least 1".into());
    }
    if s.disk_points == 0 || s.disk_points > 65536 {
        return Err(format!(
            "settings: disk_points = {} (expected 1 to 65536)",
            s.disk_points
        ));
    }
    for (name, v) in [("history", s.history), ("filter_frames", s.filter_frames)] {
        if v > limits::MAX_HISTORY {
            return Err(format!(
                "settings: {name} = {v} (expected 0 to {} frames)",
                limits::MAX_HISTORY
            ));
        }
    }
    limits::check_exposure(s.exposure)
        .map_err(|e| format!("settings: exposure = {} ({e})", show(s.exposure)))?;
    if !(s.depth_bias >= 0.0 && s.depth_bias <= limits::MAX_COORDINATE) {
        return Err(format!(
            "settings: depth_bias = {} (expected 0 to {:e} scene units)",
            show(s.depth_bias),
            limits::MAX_COORDINATE
        ));
    }
    if let ToneMap::Exponential { gamma } = s.tone_map {
        limits::check_gamma(gamma)
            .map_err(|e| format!("settings: tone_map gamma = {} ({e})", show(gamma)))?;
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
