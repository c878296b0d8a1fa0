//! Frame-time measurements of the real-time renderer, the way the thesis measured them: one model
//! under one directional light, one parameter varied at a time, time per frame split by pass.
//!
//! Each setting gets a fresh [`Renderer`], so its first frame renders everything (light maps,
//! radiance-map geometry, accumulation, combination). Later frames only accumulate and combine,
//! because light maps and radiance geometry are re-rendered only when something moves; the
//! thesis re-rendered every map every frame, so its figures compare with our *first* frame, and the
//! steady-state frame is what a user sees while the image refines.

use super::stats::{Summary, summarise};
use anyhow::{Context, bail};
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::coverage::Coverage;
use lucent_engine::gpu::headless;
use lucent_engine::gpu::memory::MemoryReport;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::gpu::timing::{Pass, PassStats, PerPass};
use lucent_engine::systems::Overrides;
use lucent_engine::world::Scene;
use lucent_formats::material::Material;
use lucent_formats::scene::{self, BssrdfModel, MapDensity};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// One of the thesis's model sizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Model {
    /// The thesis's label for the triangle count: "10^4", "10^5" or "10^6".
    pub class: &'static str,
    /// File name under `content/meshes/`.
    pub mesh: &'static str,
}

/// The parameters one measurement varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Setup {
    /// N: samples per radiance-map texel per light per frame.
    pub n: u32,
    /// W_s: radiance-map size.
    pub ws: u32,
    /// K: radiance-map directions.
    pub k: u32,
    /// W_l: light-map size.
    pub wl: u32,
    /// Camera image size.
    pub size: (u32, u32),
}

/// Which of the thesis's tables a measurement belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sweep {
    /// Potato, varying N.
    N,
    /// Ketchup, varying W_s.
    Ws,
    /// Ketchup, varying K.
    K,
}

impl Sweep {
    pub fn name(self) -> &'static str {
        match self {
            Sweep::N => "N",
            Sweep::Ws => "W_s",
            Sweep::K => "K",
        }
    }

    pub fn material(self) -> &'static str {
        match self {
            Sweep::N => "potato",
            Sweep::Ws | Sweep::K => "ketchup",
        }
    }

    /// The value of the varied parameter in a setup.
    pub fn value(self, s: &Setup) -> u32 {
        match self {
            Sweep::N => s.n,
            Sweep::Ws => s.ws,
            Sweep::K => s.k,
        }
    }
}

/// Everything measured for one model and setup.
#[derive(Debug, Clone)]
pub struct Measurement {
    pub sweep: Sweep,
    pub class: &'static str,
    pub mesh: &'static str,
    pub triangles: usize,
    pub setup: Setup,
    /// Wall time of the first (full) frame, submit to device idle.
    pub first_wall_ms: f64,
    /// GPU time of each pass of the first frame (timestamp queries; `None` without them).
    pub first_passes: PerPass<Option<f64>>,
    /// Wall time of the steady-state frames after warm-up.
    pub steady_wall: Summary,
    /// GPU time of each pass of the steady-state frames (`None`: not run, or no timestamps).
    pub steady_passes: PerPass<Option<Summary>>,
    /// Steady-state frames measured.
    pub frames: usize,
    pub memory: MemoryReport,
    /// Pixel coverage of the last frame (holes: visible translucent pixels no layer sees).
    pub coverage: Option<Coverage>,
}

impl Measurement {
    /// BSSRDF sample evaluations per second of the accumulation pass: every radiance-map texel
    /// slot (K W_s^2) times N samples times the lights (one), over the pass's GPU time. Empty
    /// texels return early, so this counts the work of a fully covered map: it is the rate the
    /// pass sustains per slot, an upper bound on the S_d evaluations actually made.
    pub fn accumulation_rate(&self) -> Option<f64> {
        let ms = self.steady_passes[Pass::Accumulate]?.median;
        let s = &self.setup;
        let evaluations = s.k as f64 * (s.ws as f64).powi(2) * s.n as f64;
        Some(evaluations / (ms * 1e-3))
    }
}

/// Loads the benchmark scene of a model: `content/scenes/dragon_ketchup.ron` (camera, light,
/// transform; every dragon resolution shares the same coordinates) with the mesh and the preset
/// replaced.
pub fn load_scene(content: &Path, model: &Model, material: &str) -> anyhow::Result<Scene> {
    let base = content.join("scenes").join("dragon_ketchup.ron");
    let file = scene::load(&base).with_context(|| format!("loading {}", base.display()))?;
    let mut s = file.scene;
    let object = s
        .objects
        .first_mut()
        .with_context(|| format!("{} has no object", base.display()))?;
    object.mesh = PathBuf::from("../meshes").join(model.mesh);
    match &mut object.material {
        Material::Preset { name, .. } => *name = material.to_string(),
        _ => bail!(
            "{}: the benchmark expects the object's material to be a preset",
            base.display()
        ),
    }
    if s.lights.len() != 1 {
        bail!(
            "{}: the benchmark expects exactly one directional light, found {} lights",
            base.display(),
            s.lights.len()
        );
    }
    let file = scene::validate(&base, s)
        .with_context(|| format!("{} with mesh {}", base.display(), model.mesh))?;
    Scene::from_file(file).with_context(|| format!("loading mesh {}", model.mesh))
}

impl Setup {
    /// N, W_s, W_l, the image size and K (a Fibonacci lattice, as the thesis's directions, on
    /// every translucent object) as overrides, with the BSSRDF model chosen for the run. The
    /// maps are the thesis's, W_s x W_s each (`MapDensity::Uniform`), so that the tables'
    /// W_s means what the thesis's does.
    pub fn overrides(&self, model: Option<BssrdfModel>) -> Overrides {
        Overrides {
            samples: Some(self.n),
            radiance_size: Some(self.ws),
            map_density: Some(MapDensity::Uniform),
            light_size: Some(self.wl),
            size: Some(self.size),
            directions: Some(self.k),
            model,
            ..Default::default()
        }
    }
}

/// How many frames to take.
#[derive(Debug, Clone, Copy)]
pub struct Frames {
    /// Steady-state frames rendered and thrown away after the first frame.
    pub warmup: u32,
    /// Steady-state frames measured.
    pub measured: u32,
}

/// Measures one setup on a scene its [`Setup::overrides`] were applied to.
pub fn measure(
    ctx: &GpuContext,
    scene: &Scene,
    sweep: Sweep,
    model: &Model,
    setup: Setup,
    frames: Frames,
) -> anyhow::Result<Measurement> {
    let mut renderer = Renderer::new(ctx, scene)?;
    renderer.set_timing(ctx, true);
    let frame = lucent_engine::extract::extract(scene);
    // The first frame, the warm-up frames, then the measured ones.
    let measured_from = 2 + frames.warmup;
    let total = measured_from - 1 + frames.measured.max(1);
    let mut first_wall_ms = 0.0;
    let mut first_passes = PerPass::default();
    let mut wall = Vec::new();
    let mut passes = PassStats::default();
    headless::run(ctx, &mut renderer, &frame, total, |renderer, done| {
        let timings = renderer.last_timings();
        if done.count == 1 {
            first_wall_ms = done.wall_ms;
            first_passes = timings.map(|t| t.ms).unwrap_or_default();
        } else if done.count >= measured_from {
            wall.push(done.wall_ms);
            if let Some(t) = timings {
                passes.add(&t);
            }
        }
        Ok::<_, anyhow::Error>(ControlFlow::Continue(()))
    })?;
    let steady_passes = PerPass::from_fn(|pass| {
        let t = passes.times(pass);
        (!t.is_empty()).then(|| summarise(t))
    });
    Ok(Measurement {
        sweep,
        class: model.class,
        mesh: model.mesh,
        triangles: scene.assets.meshes.iter().map(|m| m.indices.len()).sum(),
        setup,
        first_wall_ms,
        first_passes,
        steady_wall: summarise(&wall),
        steady_passes,
        frames: wall.len(),
        memory: renderer.memory(),
        coverage: renderer.coverage(ctx, true),
    })
}

/// The GPU memory of one setup: a renderer's allocations after its first frame.
pub fn memory_of(ctx: &GpuContext, scene: &Scene) -> anyhow::Result<MemoryReport> {
    let mut renderer = Renderer::new(ctx, scene)?;
    let frame = lucent_engine::extract::extract(scene);
    headless::run(ctx, &mut renderer, &frame, 1, |_, _| {
        Ok::<_, anyhow::Error>(ControlFlow::Continue(()))
    })?;
    Ok(renderer.memory())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn content() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../content")
    }

    #[test]
    fn benchmark_scene_takes_the_model_preset_and_setup() {
        let model = Model {
            class: "10^4",
            mesh: "dragon_11k.obj",
        };
        let mut scene = load_scene(&content(), &model, "potato").expect("the scene loads");
        // dragon_11k.obj has 11,102 triangles (content/CREDITS.md).
        assert_eq!(scene.assets.meshes[0].indices.len(), 11_102);
        let setup = Setup {
            n: 7,
            ws: 64,
            k: 5,
            wl: 128,
            size: (32, 16),
        };
        setup
            .overrides(None)
            .apply(&mut scene)
            .expect("no model or light to refuse");
        let s = &scene.settings;
        assert_eq!(
            (s.samples, s.radiance_size, s.light_size, s.size),
            (7, 64, 128, (32, 16))
        );
        let frame = lucent_engine::extract::extract(&scene);
        let (dirs, t): (Vec<usize>, Vec<lucent_engine::world::Translucent>) = frame
            .objects
            .iter()
            .filter_map(|o| match &o.kind {
                lucent_engine::extract::ObjectKind::Translucent {
                    material,
                    directions,
                } => Some((directions.len(), *material)),
                lucent_engine::extract::ObjectKind::Opaque(_) => None,
            })
            .unzip();
        assert_eq!(dirs, vec![5]);
        // The file's ketchup was swapped for potato, in scene units as the world converts it.
        let potato = lucent_formats::material::preset("potato").expect("potato is a preset");
        assert_eq!(t[0].medium, potato.medium.scaled(scene.unit_mm));
    }

    #[test]
    fn a_missing_mesh_is_named_in_the_error() {
        let model = Model {
            class: "10^4",
            mesh: "no_such_mesh.obj",
        };
        let e = load_scene(&content(), &model, "potato")
            .err()
            .expect("no such mesh");
        assert!(format!("{e:#}").contains("no_such_mesh.obj"), "{e:#}");
    }
}
