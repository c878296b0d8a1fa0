//! Systems: plain functions that change a [`Scene`]'s world between frames (the player's orbit
//! camera, light toggles, changes, additions and removals of lights, setting overrides,
//! reloading the scene file when it changes, the frame clock). They never touch the GPU; the
//! renderers see their effect only through [`crate::extract`].

use crate::world::{
    Camera, DirectionalLight, Enabled, EnvironmentLight, PointLight, RadianceDirections, Scene,
};
use glam::{Quat, Vec3};
use lucent_formats::scene::{BssrdfModel, Directions, MapDensity, ToneMap};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// Largest elevation of the orbit camera above or below the target, in radians: the view
/// matrix degenerates when the eye is straight above the target along `up`.
pub const MAX_ELEVATION: f32 = 89.0 * std::f32::consts::PI / 180.0;

/// Orbits the camera's eye around its target: `d_yaw` about the camera's `up` axis, `d_pitch`
/// about the horizontal right axis (positive raises the eye), both in radians. The distance to
/// the target is kept and the elevation is clamped to [`MAX_ELEVATION`].
pub fn orbit(camera: &mut Camera, d_yaw: f32, d_pitch: f32) {
    let up = camera.up.normalize_or(Vec3::Y);
    let offset = camera.eye - camera.target;
    let distance = offset.length();
    if distance <= 0.0 || !distance.is_finite() {
        return;
    }
    let dir = offset / distance;
    let elevation = dir.dot(up).clamp(-1.0, 1.0).asin();
    let new_elevation = (elevation + d_pitch).clamp(-MAX_ELEVATION, MAX_ELEVATION);
    // A rotation by +angle about `a` turns `v` towards `a x v`; with `a = dir x up`,
    // `a x dir = up - (dir . up) dir`, so a positive angle tilts `dir` towards `up`.
    let right = dir.cross(up).normalize_or(up.any_orthonormal_vector());
    let pitched = Quat::from_axis_angle(right, new_elevation - elevation) * dir;
    let rotated = Quat::from_axis_angle(up, d_yaw) * pitched;
    camera.eye = camera.target + rotated.normalize() * distance;
}

/// Moves the eye along the view axis so that its distance to the target is multiplied by
/// `factor` (clamped to a positive range so the camera never passes through the target).
pub fn zoom(camera: &mut Camera, factor: f32) {
    let offset = camera.eye - camera.target;
    let factor = if factor.is_finite() {
        factor.clamp(1e-3, 1e3)
    } else {
        1.0
    };
    camera.eye = camera.target + offset * factor;
}

/// Zoom factor for a scroll of `lines` wheel lines (positive = towards the target): each line
/// moves 10 % closer, so zooming in and out by the same amount returns to the start.
pub fn scroll_zoom_factor(lines: f32) -> f32 {
    0.9f32.powf(lines)
}

/// The scene's camera: orbit it (see [`orbit`]).
pub fn orbit_camera(scene: &mut Scene, d_yaw: f32, d_pitch: f32) {
    orbit(&mut scene.camera_mut(), d_yaw, d_pitch);
}

/// The scene's camera: zoom it (see [`zoom`]).
pub fn zoom_camera(scene: &mut Scene, factor: f32) {
    zoom(&mut scene.camera_mut(), factor);
}

/// What kind of light a [`LightInfo`] describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LightKind {
    Directional,
    Point,
    Environment,
}

/// A light as the player lists it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LightInfo {
    pub(crate) entity: hecs::Entity,
    pub kind: LightKind,
    pub enabled: bool,
}

/// Every light of the scene, in file order, then those [`add_light`] added.
pub fn lights(scene: &Scene) -> Vec<LightInfo> {
    let w = &scene.world;
    let mut out: Vec<LightInfo> = Vec::new();
    let mut push = |entity, kind, on: &Enabled| {
        out.push(LightInfo {
            entity,
            kind,
            enabled: on.0,
        })
    };
    for (e, _, on) in w
        .query::<(hecs::Entity, &DirectionalLight, &Enabled)>()
        .iter()
    {
        push(e, LightKind::Directional, on);
    }
    for (e, _, on) in w.query::<(hecs::Entity, &PointLight, &Enabled)>().iter() {
        push(e, LightKind::Point, on);
    }
    for (e, _, on) in w
        .query::<(hecs::Entity, &EnvironmentLight, &Enabled)>()
        .iter()
    {
        push(e, LightKind::Environment, on);
    }
    // Entities are spawned in file order, so their ids are too.
    out.sort_by_key(|l| l.entity.id());
    out
}

/// Turns the `index`-th light (file order) on or off. Returns false if there is no such light.
pub fn set_light_enabled(scene: &mut Scene, index: usize, on: bool) -> bool {
    let Some(light) = lights(scene).get(index).copied() else {
        return false;
    };
    match scene.world.get::<&mut Enabled>(light.entity) {
        Ok(mut enabled) => {
            enabled.0 = on;
            true
        }
        Err(_) => false,
    }
}

/// A change to one light's emission or placement ([`set_light`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightChange {
    /// Multiplies what the light gives off, per channel (linear RGB): a directional light's
    /// irradiance, a point light's intensity, every light of an environment. The renderer keeps
    /// the light maps and restarts the accumulation.
    Scale(Vec3),
    /// A directional light's direction towards the light (any length above 0): its light map
    /// is rendered again.
    Direction(Vec3),
    /// A point light's position: its light maps are rendered again.
    Position(Vec3),
}

/// Why [`set_light`] changed nothing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum LightChangeError {
    #[error("the scene has no light {index} ({count} lights)")]
    NoLight { index: usize, count: usize },
    #[error("light {index} is not of the kind this change applies to")]
    Kind { index: usize },
    #[error("the change is not finite, or a scale below 0, or a direction of length 0")]
    Value,
    #[error(
        "the scene's lights would need {needed} light maps (expected at most {limit}: one per \
         directional light, six per point light, one per light of an environment)"
    )]
    TooManyLightMaps { needed: usize, limit: usize },
}

/// A light to add to a loaded scene ([`add_light`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NewLight {
    /// Towards the light (any length above 0), and the irradiance on a surface facing it
    /// (colour times strength, linear RGB, each at least 0).
    Directional { direction: Vec3, irradiance: Vec3 },
    /// Where it is, and its radiant intensity per steradian (linear RGB, each at least 0).
    Point { position: Vec3, intensity: Vec3 },
}

/// Light maps the scene's lights need, enabled or not (as a scene file's are counted).
fn light_maps_needed(scene: &Scene) -> usize {
    let w = &scene.world;
    lucent_formats::limits::light_maps(
        w.query::<&DirectionalLight>().iter().count(),
        w.query::<&PointLight>().iter().count(),
        w.query::<&EnvironmentLight>()
            .iter()
            .map(|env| env.lights.len())
            .sum(),
    )
}

/// Adds a light, on, and returns its index in [`lights`] (the last: ids grow as lights are
/// spawned, unless a removed light's id is used again, which puts the new light in its place).
/// The renderer renders the light maps again and restarts the accumulation; the radiance maps
/// stay where the light-map array has room (a light removed or turned off before left its
/// layers), else every map is rendered again in a larger array. Nothing changes on an error.
pub fn add_light(scene: &mut Scene, light: NewLight) -> Result<usize, LightChangeError> {
    let (valid, maps) = match light {
        NewLight::Directional {
            direction,
            irradiance,
        } => (
            direction.is_finite()
                && direction.length_squared() > 0.0
                && irradiance.is_finite()
                && irradiance.min_element() >= 0.0,
            lucent_formats::limits::light_maps(1, 0, 0),
        ),
        NewLight::Point {
            position,
            intensity,
        } => (
            position.is_finite() && intensity.is_finite() && intensity.min_element() >= 0.0,
            lucent_formats::limits::light_maps(0, 1, 0),
        ),
    };
    if !valid {
        return Err(LightChangeError::Value);
    }
    let needed = light_maps_needed(scene) + maps;
    let limit = lucent_formats::limits::MAX_LIGHT_MAPS;
    if needed > limit {
        return Err(LightChangeError::TooManyLightMaps { needed, limit });
    }
    let entity = match light {
        NewLight::Directional {
            direction,
            irradiance,
        } => scene.world.spawn((
            DirectionalLight {
                direction: direction.normalize(),
                irradiance,
            },
            Enabled(true),
        )),
        NewLight::Point {
            position,
            intensity,
        } => scene.world.spawn((
            PointLight {
                position,
                intensity,
            },
            Enabled(true),
        )),
    };
    Ok(lights(scene)
        .iter()
        .position(|l| l.entity == entity)
        .expect("the light was just spawned"))
}

/// Removes the `index`-th light (file order), of any kind. The renderer renders the light maps
/// again and restarts the accumulation; the radiance maps stay.
pub fn remove_light(scene: &mut Scene, index: usize) -> Result<(), LightChangeError> {
    let all = lights(scene);
    let light = all.get(index).ok_or(LightChangeError::NoLight {
        index,
        count: all.len(),
    })?;
    scene
        .world
        .despawn(light.entity)
        .expect("a listed light is an entity of the world");
    Ok(())
}

/// Changes the `index`-th light (file order); nothing changes on an error.
pub fn set_light(
    scene: &mut Scene,
    index: usize,
    change: LightChange,
) -> Result<(), LightChangeError> {
    let all = lights(scene);
    let Some(light) = all.get(index).copied() else {
        return Err(LightChangeError::NoLight {
            index,
            count: all.len(),
        });
    };
    let valid = match change {
        LightChange::Scale(f) => f.is_finite() && f.min_element() >= 0.0,
        LightChange::Direction(d) => d.is_finite() && d.length_squared() > 0.0,
        LightChange::Position(p) => p.is_finite(),
    };
    if !valid {
        return Err(LightChangeError::Value);
    }
    let w = &mut scene.world;
    let e = light.entity;
    let kind = Err(LightChangeError::Kind { index });
    match (light.kind, change) {
        (LightKind::Directional, LightChange::Scale(f)) => {
            w.get::<&mut DirectionalLight>(e).map_or(kind, |mut l| {
                l.irradiance *= f;
                Ok(())
            })
        }
        (LightKind::Directional, LightChange::Direction(d)) => {
            w.get::<&mut DirectionalLight>(e).map_or(kind, |mut l| {
                l.direction = d.normalize();
                Ok(())
            })
        }
        (LightKind::Point, LightChange::Scale(f)) => {
            w.get::<&mut PointLight>(e).map_or(kind, |mut l| {
                l.intensity *= f;
                Ok(())
            })
        }
        (LightKind::Point, LightChange::Position(p)) => {
            w.get::<&mut PointLight>(e).map_or(kind, |mut l| {
                l.position = p;
                Ok(())
            })
        }
        (LightKind::Environment, LightChange::Scale(f)) => {
            w.get::<&mut EnvironmentLight>(e).map_or(kind, |mut env| {
                for l in &mut env.lights {
                    l.irradiance *= f;
                }
                Ok(())
            })
        }
        _ => kind,
    }
}

/// Gives every translucent object `k` radiance-map directions on a spherical Fibonacci lattice
/// (the scene format's default kind), replacing authored ones.
pub fn set_radiance_directions(scene: &mut Scene, k: u32) {
    let dirs: Vec<Vec3> = Directions::Fibonacci(k)
        .vectors()
        .into_iter()
        .map(Vec3::from)
        .collect();
    for d in scene.world.query_mut::<&mut RadianceDirections>() {
        d.0 = dirs.clone();
    }
}

/// Every setting the `lucent` command line and the player's panel can change over the scene
/// file's: one place that checks and writes them, so `render`, `play` and the other
/// subcommands apply a flag the same way. The player keeps its overrides across reloads of
/// the scene file ([`reload`] applies them to the new scene).
///
/// Values are taken as given: the command line's parsers check each against the scene format's
/// range for the same setting (`lucent_formats::limits`) before it gets here. What depends on
/// the scene (whether the model can render its materials, which lights exist) is checked by
/// [`Overrides::apply`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// Rendered image size in pixels.
    pub size: Option<(u32, u32)>,
    /// N, samples per texel per light per frame.
    pub samples: Option<u32>,
    /// K, radiance-map directions per translucent object.
    pub directions: Option<u32>,
    /// W_s, radiance-map size in texels.
    pub radiance_size: Option<u32>,
    /// The budget of all maps of a frame, in MiB.
    pub map_budget_mib: Option<u32>,
    /// How the radiance maps' texels are given out.
    pub map_density: Option<MapDensity>,
    /// W_l, light-map size in texels.
    pub light_size: Option<u32>,
    /// Linear exposure before the tone curve.
    pub exposure: Option<f32>,
    /// BSSRDF model of every translucent object.
    pub model: Option<BssrdfModel>,
    /// Tone curve of display output.
    pub tone_map: Option<ToneMap>,
    /// Frames a headless render accumulates.
    pub frames: Option<u32>,
    /// Seed of the random numbers: the real-time renderer's sample-pattern rotations (`lucent
    /// reference` and `lucent truth` seed the offline renderers with it too).
    pub seed: Option<u64>,
    /// Lights turned off, by index in file order (as [`lights`] lists them).
    pub lights_off: Vec<usize>,
}

/// Why [`Overrides::apply`] refused a set of overrides. The messages name the setting by the
/// `lucent` flag that sets it, as the user typed it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OverrideError {
    /// The model cannot render one of the scene's materials.
    #[error("--model {}: {message}", model.name())]
    Model {
        model: BssrdfModel,
        /// Which object it cannot render, and why ([`Scene::check_model`]).
        message: String,
    },
    /// A light index past the scene's last light.
    #[error("--light-off {index}: the scene has {count} lights (indices 0 to {})", count.saturating_sub(1))]
    Light { index: usize, count: usize },
}

impl Overrides {
    /// Writes the overridden values into the scene, after checking the ones that depend on it:
    /// the model must render every translucent object and each light turned off must exist. A
    /// refused set leaves the scene untouched.
    pub fn apply(&self, scene: &mut Scene) -> Result<(), OverrideError> {
        self.check(scene)?;
        let s = &mut scene.settings;
        if let Some(size) = self.size {
            s.size = size;
        }
        if let Some(n) = self.samples {
            s.samples = n;
        }
        if let Some(w) = self.radiance_size {
            s.radiance_size = w;
        }
        if let Some(b) = self.map_budget_mib {
            s.map_budget_mib = b;
        }
        if let Some(d) = self.map_density {
            s.map_density = d;
        }
        if let Some(w) = self.light_size {
            s.light_size = w;
        }
        if let Some(e) = self.exposure {
            s.exposure = e;
        }
        if let Some(m) = self.model {
            s.model = Some(m);
        }
        if let Some(t) = self.tone_map {
            s.tone_map = t;
        }
        if let Some(f) = self.frames {
            s.frames = f;
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        if let Some(k) = self.directions {
            set_radiance_directions(scene, k);
        }
        for &i in &self.lights_off {
            set_light_enabled(scene, i, false);
        }
        Ok(())
    }

    /// Whether [`Overrides::apply`] would accept these overrides for `scene`.
    pub fn check(&self, scene: &Scene) -> Result<(), OverrideError> {
        if let Some(model) = self.model {
            scene
                .check_model(model)
                .map_err(|message| OverrideError::Model { model, message })?;
        }
        let count = lights(scene).len();
        if let Some(&index) = self.lights_off.iter().find(|&&i| i >= count) {
            return Err(OverrideError::Light { index, count });
        }
        Ok(())
    }

    /// Takes over every setting `newer` overrides, keeping the others; its lights turned off
    /// are added to these.
    pub fn merge(&mut self, newer: Overrides) {
        // Taken apart field by field so that a field added to the struct cannot be missed here.
        let Overrides {
            size,
            samples,
            directions,
            radiance_size,
            map_budget_mib,
            map_density,
            light_size,
            exposure,
            model,
            tone_map,
            frames,
            seed,
            lights_off,
        } = newer;
        self.size = size.or(self.size);
        self.samples = samples.or(self.samples);
        self.directions = directions.or(self.directions);
        self.radiance_size = radiance_size.or(self.radiance_size);
        self.map_budget_mib = map_budget_mib.or(self.map_budget_mib);
        self.map_density = map_density.or(self.map_density);
        self.light_size = light_size.or(self.light_size);
        self.exposure = exposure.or(self.exposure);
        self.model = model.or(self.model);
        self.tone_map = tone_map.or(self.tone_map);
        self.frames = frames.or(self.frames);
        self.seed = seed.or(self.seed);
        for i in lights_off {
            if !self.lights_off.contains(&i) {
                self.lights_off.push(i);
            }
        }
    }
}

/// Watches a scene file's modification time, looking at most once per `interval`.
#[derive(Debug)]
pub struct SceneWatcher {
    pub path: PathBuf,
    pub interval: Duration,
    mtime: Option<SystemTime>,
    last_poll: Option<Instant>,
    /// The error of the last failed reload, until a reload succeeds.
    pub error: Option<String>,
}

impl SceneWatcher {
    /// Starts watching; the file as it is now counts as seen.
    pub fn new(path: &Path, interval: Duration) -> SceneWatcher {
        SceneWatcher {
            path: path.to_path_buf(),
            interval,
            mtime: modified(path),
            last_poll: None,
            error: None,
        }
    }

    /// Whether the file's modification time changed since the last look. Looks only if
    /// `interval` has passed since the previous look at `now`.
    pub fn changed(&mut self, now: Instant) -> bool {
        if let Some(last) = self.last_poll
            && now.saturating_duration_since(last) < self.interval
        {
            return false;
        }
        self.last_poll = Some(now);
        let mtime = modified(&self.path);
        if mtime != self.mtime {
            self.mtime = mtime;
            true
        } else {
            false
        }
    }
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

/// The outcome of [`reload_if_changed`].
#[derive(Debug, Clone, PartialEq)]
pub enum Reload {
    Unchanged,
    /// The scene was replaced by the file's new content.
    Reloaded,
    /// The file changed but does not load; the scene was kept. The message names the file
    /// and, for syntax errors, the line and column.
    Failed(String),
}

/// Replaces `scene` with the file at `path` if it loads and takes `overrides`; otherwise leaves
/// `scene` untouched and returns the error (for refused overrides, an [`OverrideError`]'s message
/// after the file's name: an edit may add a material the overridden model cannot render, or
/// remove a light turned off). What the user changed interactively survives: `overrides` are
/// applied to the new scene, the camera is kept if the file's camera did not change, and light
/// toggles are kept for lights the file did not change (same index, same definition).
pub fn reload(scene: &mut Scene, path: &Path, overrides: &Overrides) -> lucent_formats::Result<()> {
    let mut new = Scene::load(path)?;
    if new.file.scene.camera == scene.file.scene.camera {
        let camera = *scene.camera_mut();
        *new.camera_mut() = camera;
    }
    let old_lights = lights(scene);
    let kept: Vec<(usize, bool)> = scene
        .file
        .scene
        .lights
        .iter()
        .zip(new.file.scene.lights.iter())
        .enumerate()
        .filter(|(_, (old_def, new_def))| old_def == new_def)
        .filter_map(|(i, _)| old_lights.get(i).map(|l| (i, l.enabled)))
        .collect();
    for (i, on) in kept {
        set_light_enabled(&mut new, i, on);
    }
    overrides
        .apply(&mut new)
        .map_err(|e| lucent_formats::Error::Invalid {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    *scene = new;
    Ok(())
}

/// The reload system: if the watched file changed, reloads it (see [`reload`]) and records
/// the error, if any, in `watcher.error` until a later reload succeeds.
pub fn reload_if_changed(
    watcher: &mut SceneWatcher,
    scene: &mut Scene,
    overrides: &Overrides,
    now: Instant,
) -> Reload {
    if !watcher.changed(now) {
        return Reload::Unchanged;
    }
    match reload(scene, &watcher.path, overrides) {
        Ok(()) => {
            watcher.error = None;
            Reload::Reloaded
        }
        Err(e) => {
            let message = e.to_string();
            watcher.error = Some(message.clone());
            Reload::Failed(message)
        }
    }
}

/// Frame clock: counts frames and smooths the frame time for display.
#[derive(Debug, Clone)]
pub struct FrameClock {
    last: Option<Instant>,
    /// Frames ticked so far.
    pub frames: u64,
    /// Exponentially smoothed frame time in seconds (about the last 20 frames).
    pub smoothed: f64,
    /// Time of the last frame alone, in seconds.
    pub last_dt: f64,
}

impl Default for FrameClock {
    fn default() -> Self {
        FrameClock {
            last: None,
            frames: 0,
            smoothed: 0.0,
            last_dt: 0.0,
        }
    }
}

impl FrameClock {
    /// Records a frame ending at `now`.
    pub fn tick(&mut self, now: Instant) {
        if let Some(last) = self.last {
            let dt = now.saturating_duration_since(last).as_secs_f64();
            self.last_dt = dt;
            self.smoothed = if self.frames <= 1 {
                dt
            } else {
                0.95 * self.smoothed + 0.05 * dt
            };
        }
        self.last = Some(now);
        self.frames += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(eye: Vec3) -> Camera {
        Camera {
            eye,
            target: Vec3::new(1.0, 2.0, 3.0),
            up: Vec3::Y,
            fov_y_deg: 35.0,
        }
    }

    /// A yaw of +90 degrees about +y is the right-handed rotation that takes +z to +x.
    #[test]
    fn yaw_rotates_about_up_right_handed() {
        let mut c = camera(Vec3::new(1.0, 2.0, 8.0));
        orbit(&mut c, std::f32::consts::FRAC_PI_2, 0.0);
        assert!(
            (c.eye - Vec3::new(6.0, 2.0, 3.0)).length() < 1e-5,
            "{}",
            c.eye
        );
    }

    /// Pitch raises the eye by the given angle, keeps the distance, and stops short of the pole.
    #[test]
    fn pitch_raises_and_clamps() {
        let mut c = camera(Vec3::new(1.0, 2.0, 8.0));
        orbit(&mut c, 0.0, 30f32.to_radians());
        let off = c.eye - c.target;
        assert!((off.length() - 5.0).abs() < 1e-5);
        assert!(
            (off.y - 5.0 * 30f32.to_radians().sin()).abs() < 1e-5,
            "{off}"
        );
        assert!(
            off.x.abs() < 1e-5 && off.z > 0.0,
            "stays in its vertical plane: {off}"
        );
        orbit(&mut c, 0.0, 3.0);
        let off = c.eye - c.target;
        let elevation = (off.y / off.length()).asin();
        assert!(
            (elevation - MAX_ELEVATION).abs() < 1e-4,
            "{}",
            elevation.to_degrees()
        );
        orbit(&mut c, 0.0, -10.0);
        let off = c.eye - c.target;
        assert!(((off.y / off.length()).asin() + MAX_ELEVATION).abs() < 1e-4);
    }

    #[test]
    fn full_turn_returns_and_zoom_inverts() {
        let start = Vec3::new(-2.0, 4.0, 7.0);
        let mut c = camera(start);
        for _ in 0..8 {
            orbit(&mut c, std::f32::consts::TAU / 8.0, 0.0);
        }
        assert!((c.eye - start).length() < 1e-4, "{}", c.eye);
        zoom(&mut c, scroll_zoom_factor(3.0));
        let d = (c.eye - c.target).length();
        let d0 = (start - c.target).length();
        assert!((d - d0 * 0.9f32.powi(3)).abs() < 1e-4);
        zoom(&mut c, scroll_zoom_factor(-3.0));
        assert!((c.eye - start).length() < 1e-4);
    }

    /// A tetrahedron of `material` lit by two lights, in code.
    fn two_light_scene(material: lucent_formats::material::Material) -> Scene {
        use crate::builder::{SceneBuilder, camera};
        use lucent_formats::scene::{Light, Transform};
        let sun = Light::Directional {
            direction: [0.0, 1.0, 0.0],
            color: [1.0; 3],
            irradiance: 1.0,
            enabled: true,
        };
        let lamp = Light::Point {
            position: [2.0, 2.0, 2.0],
            color: [1.0; 3],
            intensity: 10.0,
            enabled: true,
        };
        SceneBuilder::new(10.0, camera([0.0, 0.0, 5.0], [0.0; 3], 40.0))
            .object_from_slices(
                "tetra",
                &[
                    [0.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0],
                    [0.0, 1.0, 0.0],
                    [0.0, 0.0, 1.0],
                ],
                &[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
                material,
                Transform::default(),
            )
            .light(sun)
            .light(lamp)
            .build()
            .expect("the test scene builds")
    }

    #[test]
    fn overrides_apply_every_setting_and_turn_lights_off() {
        let mut scene = two_light_scene(crate::builder::preset("marble"));
        let overrides = Overrides {
            size: Some((64, 48)),
            samples: Some(3),
            directions: Some(5),
            radiance_size: Some(128),
            map_budget_mib: Some(40),
            map_density: Some(MapDensity::Uniform),
            light_size: Some(256),
            exposure: Some(2.5),
            model: Some(BssrdfModel::Standard),
            tone_map: Some(ToneMap::Srgb),
            frames: Some(9),
            seed: Some(42),
            lights_off: vec![1],
        };
        overrides.apply(&mut scene).expect("a good set applies");
        let s = &scene.settings;
        assert_eq!(s.size, (64, 48));
        assert_eq!((s.samples, s.radiance_size, s.light_size), (3, 128, 256));
        assert_eq!((s.map_budget_mib, s.map_density), (40, MapDensity::Uniform));
        assert_eq!(
            (s.exposure, s.model(), s.tone_map),
            (2.5, BssrdfModel::Standard, ToneMap::Srgb)
        );
        assert_eq!((s.frames, s.seed), (9, 42));
        let on: Vec<bool> = lights(&scene).iter().map(|l| l.enabled).collect();
        assert_eq!(on, [true, false]);
        for d in scene.world.query_mut::<&RadianceDirections>() {
            assert_eq!(d.0.len(), 5);
        }
    }

    #[test]
    fn overrides_refuse_a_missing_light_and_a_model_that_cannot_render_the_scene() {
        let mut scene = two_light_scene(crate::builder::preset("marble"));
        let before = scene.settings.clone();
        let past_the_end = Overrides {
            samples: Some(3),
            lights_off: vec![0, 2],
            ..Default::default()
        };
        let e = past_the_end.apply(&mut scene).unwrap_err();
        assert_eq!(e, OverrideError::Light { index: 2, count: 2 });
        assert_eq!(
            e.to_string(),
            "--light-off 2: the scene has 2 lights (indices 0 to 1)"
        );
        assert_eq!(scene.settings, before, "a refused set changes nothing");
        assert!(lights(&scene).iter().all(|l| l.enabled));

        // Without absorption the light spreads without bound: no table holds that profile.
        let lossless = lucent_formats::material::Material::Coefficients {
            sigma_a: [0.0; 3],
            sigma_s: [1.0; 3],
            g: [0.0; 3],
            eta: 1.3,
            density: 1.0,
            roughness: 0.3,
        };
        let mut scene = two_light_scene(lossless);
        // Choosing no model, the scene gets the most faithful one that renders it, and says why.
        assert_eq!(scene.settings.model(), BssrdfModel::Standard);
        assert!(
            scene
                .warnings
                .iter()
                .any(|w| w.starts_with("settings.model: object \"tetra\"")
                    && w.ends_with(
                        "is rendered with the standard model (set settings.model to choose one)"
                    )),
            "{:?}",
            scene.warnings
        );
        assert_eq!(
            two_light_scene(crate::builder::preset("marble"))
                .settings
                .model(),
            BssrdfModel::Tabulated
        );
        let tabulated = Overrides {
            model: Some(BssrdfModel::Tabulated),
            ..Default::default()
        };
        let e = tabulated.apply(&mut scene).unwrap_err().to_string();
        assert!(e.starts_with("--model tabulated: object \"tetra\""), "{e}");
        assert_ne!(scene.settings.model(), BssrdfModel::Tabulated);
    }

    #[test]
    fn lights_change_by_kind_and_refuse_what_does_not_apply() {
        let mut scene = two_light_scene(crate::builder::preset("marble"));
        let emission = |scene: &Scene| {
            let frame = crate::extract::extract(scene);
            frame
                .lights
                .iter()
                .map(|l| match l {
                    crate::extract::LightData::Directional(d) => d.irradiance,
                    crate::extract::LightData::Point(p) => p.intensity,
                })
                .collect::<Vec<_>>()
        };
        let before = emission(&scene);
        let half_red = Vec3::new(0.5, 1.0, 1.0);
        assert_eq!(
            set_light(&mut scene, 0, LightChange::Scale(half_red)),
            Ok(())
        );
        assert_eq!(emission(&scene), vec![before[0] * half_red, before[1]]);
        assert_eq!(
            set_light(
                &mut scene,
                1,
                LightChange::Position(Vec3::new(0.0, 3.0, 0.0))
            ),
            Ok(())
        );
        assert_eq!(
            set_light(
                &mut scene,
                0,
                LightChange::Direction(Vec3::new(0.0, 0.0, 2.0))
            ),
            Ok(())
        );
        let frame = crate::extract::extract(&scene);
        match (frame.lights[0], frame.lights[1]) {
            (crate::extract::LightData::Directional(d), crate::extract::LightData::Point(p)) => {
                assert_eq!(d.direction, Vec3::Z);
                assert_eq!(p.position, Vec3::new(0.0, 3.0, 0.0));
            }
            other => panic!("{other:?}"),
        }
        let snapshot = crate::extract::extract(&scene).lights;
        for (index, change, error) in [
            (
                2,
                LightChange::Scale(Vec3::ONE),
                LightChangeError::NoLight { index: 2, count: 2 },
            ),
            (
                1,
                LightChange::Direction(Vec3::X),
                LightChangeError::Kind { index: 1 },
            ),
            (
                0,
                LightChange::Position(Vec3::X),
                LightChangeError::Kind { index: 0 },
            ),
            (
                0,
                LightChange::Scale(Vec3::splat(-1.0)),
                LightChangeError::Value,
            ),
            (
                0,
                LightChange::Direction(Vec3::ZERO),
                LightChangeError::Value,
            ),
            (1, LightChange::Position(Vec3::NAN), LightChangeError::Value),
        ] {
            assert_eq!(
                set_light(&mut scene, index, change),
                Err(error),
                "{change:?}"
            );
        }
        assert_eq!(
            crate::extract::extract(&scene).lights,
            snapshot,
            "refusals change nothing"
        );
    }

    #[test]
    fn merged_overrides_keep_what_the_newer_leave_alone() {
        let mut o = Overrides {
            samples: Some(4),
            exposure: Some(2.0),
            lights_off: vec![0],
            ..Default::default()
        };
        o.merge(Overrides {
            samples: Some(8),
            lights_off: vec![0, 1],
            ..Default::default()
        });
        assert_eq!(o.samples, Some(8));
        assert_eq!(o.exposure, Some(2.0));
        assert_eq!(o.lights_off, [0, 1]);
    }

    #[test]
    fn frame_clock_counts_and_smooths() {
        let t0 = Instant::now();
        let mut clock = FrameClock::default();
        for i in 0..50 {
            clock.tick(t0 + Duration::from_millis(10 * i));
        }
        assert_eq!(clock.frames, 50);
        assert!((clock.smoothed - 0.010).abs() < 1e-6);
        assert!((clock.last_dt - 0.010).abs() < 1e-9);
    }
}
