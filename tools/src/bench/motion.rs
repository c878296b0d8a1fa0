//! The motion table: how far a frame of a moving scene is from the converged image of the same
//! state, and what the frame costs, for three ways the radiance maps can follow a change: a
//! plain **restart** on every change (`history: 0`, `filter_frames: 0`), a restart read through
//! the **spatial filter** while the maps hold few frames (`filter_frames`), and the filter with
//! **reuse** of part of the history (`history`, `lucent_engine::gpu::reuse`).
//!
//! Scene `shadow` (a potato bunny, a potato ball casting a shadow on it and an opaque floor, one
//! directional light). Each run accumulates a few frames of the still scene, then moves it
//! every frame: the light orbiting about the vertical, or the ball sliding sideways, each at
//! three speeds. At a few frames of the motion the tone-mapped image is compared (FLIP mean) with
//! a converged render of that frame's state with another seed, so the converged image's own
//! noise is independent of the one measured. Frame times are the medians of the moving frames'
//! wall times.

use super::stats::summarise;
use anyhow::Context;
use glam::{Quat, Vec3};
use lucent_engine::extract::{LightData, extract};
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::headless;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::imagediff::flip_ldr;
use lucent_engine::systems::{self, LightChange, Overrides};
use lucent_engine::tonemap::tonemap_image;
use lucent_engine::world::{ObjectId, Scene, Transform};
use lucent_formats::image::LdrImage;
use lucent_formats::scene::DEFAULT_FILTER_FRAMES;
use std::ops::ControlFlow;
use std::path::Path;

/// What the table renders.
#[derive(Debug, Clone, Copy)]
pub struct Plan {
    pub size: (u32, u32),
    /// N, W_s and W_l of every render.
    pub samples: u32,
    pub radiance_size: u32,
    pub light_size: u32,
    /// Frames of the still scene before the motion starts.
    pub still_frames: u32,
    /// Frames of motion, and every how many of them the image is compared.
    pub moving_frames: u32,
    pub compare_every: u32,
    /// Frames of each converged image.
    pub converged_frames: u32,
}

/// The content scene moved.
pub const SCENE: &str = "shadow";
/// The object that slides.
const MOVER: &str = "ball";

/// A motion at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Motion {
    /// The light turns about the vertical by this many degrees a frame.
    LightOrbit { degrees: f32 },
    /// The ball slides along x by this fraction of its bounding radius a frame.
    Slide { radii: f32 },
}

/// The motions measured.
pub const MOTIONS: [Motion; 6] = [
    Motion::LightOrbit { degrees: 0.5 },
    Motion::LightOrbit { degrees: 2.0 },
    Motion::LightOrbit { degrees: 8.0 },
    Motion::Slide { radii: 0.005 },
    Motion::Slide { radii: 0.02 },
    Motion::Slide { radii: 0.08 },
];

impl Motion {
    pub fn describe(&self) -> String {
        match self {
            Motion::LightOrbit { degrees } => format!("light orbit, {degrees} deg / frame"),
            Motion::Slide { radii } => {
                format!("ball slides, {} % of its radius / frame", 100.0 * radii)
            }
        }
    }
}

/// The ways measured: (name, `history`, `filter_frames`).
pub const SCHEMES: [(&str, u32, u32); 3] = [
    ("restart", 0, 0),
    ("filter", 0, DEFAULT_FILTER_FRAMES),
    ("filter + reuse", REUSE_HISTORY, DEFAULT_FILTER_FRAMES),
];

/// The history the reuse column keeps at most.
const REUSE_HISTORY: u32 = 16;

/// One motion's figures, in the order of [`SCHEMES`].
#[derive(Debug, Clone)]
pub struct Row {
    pub motion: Motion,
    pub flip: [f32; 3],
    pub frame_ms: [f64; 3],
}

/// The still scene and what a motion moves in it.
struct Stage {
    scene: Scene,
    light: Vec3,
    ball: ObjectId,
    ball_at: Transform,
    ball_radius: f32,
}

impl Stage {
    fn load(content: &Path, plan: &Plan) -> anyhow::Result<Stage> {
        let path = content.join("scenes").join(format!("{SCENE}.ron"));
        let mut scene =
            Scene::load(&path).with_context(|| format!("loading {}", path.display()))?;
        Overrides {
            size: Some(plan.size),
            samples: Some(plan.samples),
            radiance_size: Some(plan.radiance_size),
            light_size: Some(plan.light_size),
            ..Default::default()
        }
        .apply(&mut scene)?;
        let frame = extract(&scene);
        let Some(LightData::Directional(light)) = frame.lights.first() else {
            anyhow::bail!("{} has no directional light first", path.display());
        };
        let ball = scene
            .object_named(MOVER)
            .with_context(|| format!("{} has no object {MOVER:?}", path.display()))?;
        let ball_at = scene.transform(ball).context("the ball's transform")?;
        let mesh = frame
            .objects
            .iter()
            .find(|o| o.name == MOVER)
            .context("the ball in the frame")?
            .mesh;
        let reach = scene.assets.meshes[mesh.0]
            .positions
            .iter()
            .map(|p| Vec3::from(*p).length())
            .fold(0.0, f32::max);
        Ok(Stage {
            light: light.direction,
            ball_radius: reach * ball_at.scale,
            scene,
            ball,
            ball_at,
        })
    }

    /// Poses the scene at `frame` frames into the motion (0: still).
    fn pose(&mut self, motion: Motion, frame: u32) -> anyhow::Result<()> {
        let t = frame as f32;
        match motion {
            Motion::LightOrbit { degrees } => {
                let d = Quat::from_rotation_y((degrees * t).to_radians()) * self.light;
                systems::set_light(&mut self.scene, 0, LightChange::Direction(d))?;
            }
            Motion::Slide { radii } => {
                let mut at = self.ball_at;
                at.translation.x += radii * t * self.ball_radius;
                anyhow::ensure!(self.scene.set_transform(self.ball, at), "placing the ball");
            }
        }
        Ok(())
    }

    fn display(&self, renderer: &Renderer, ctx: &GpuContext) -> LdrImage {
        let s = &self.scene.settings;
        tonemap_image(&renderer.read_hdr(ctx), s.exposure, s.tone_map)
    }
}

/// The frames of the motion at which the images are compared.
fn checkpoints(plan: &Plan) -> impl Iterator<Item = u32> {
    (1..=plan.moving_frames).filter(move |f| f % plan.compare_every == 0)
}

/// Measures every motion; `stage` reports what is being rendered.
pub fn measure(
    ctx: &GpuContext,
    content: &Path,
    plan: &Plan,
    stage: &dyn Fn(&str),
) -> anyhow::Result<Vec<Row>> {
    let mut rows = Vec::new();
    for motion in MOTIONS {
        let mut s = Stage::load(content, plan)?;
        let mut converged = Vec::new();
        for f in checkpoints(plan) {
            stage(&format!("{}: converged frame {f}", motion.describe()));
            s.pose(motion, f)?;
            let mut frame = extract(&s.scene);
            frame.settings.seed ^= 0x9e37_79b9_7f4a_7c15;
            let mut renderer = Renderer::new(ctx, &s.scene)?;
            headless::run(ctx, &mut renderer, &frame, plan.converged_frames, |_, _| {
                Ok::<_, anyhow::Error>(ControlFlow::Continue(()))
            })?;
            converged.push(s.display(&renderer, ctx));
        }
        let mut flip = [0.0f32; 3];
        let mut frame_ms = [0.0f64; 3];
        for (i, (name, history, filter_frames)) in SCHEMES.into_iter().enumerate() {
            stage(&format!("{}: {name}", motion.describe()));
            s.pose(motion, 0)?;
            s.scene.settings.history = history;
            s.scene.settings.filter_frames = filter_frames;
            let mut renderer = Renderer::new(ctx, &s.scene)?;
            headless::run(
                ctx,
                &mut renderer,
                &extract(&s.scene),
                plan.still_frames,
                |_, _| Ok::<_, anyhow::Error>(ControlFlow::Continue(())),
            )?;
            let (mut flips, mut times) = (Vec::new(), Vec::new());
            for f in 1..=plan.moving_frames {
                s.pose(motion, f)?;
                headless::run(ctx, &mut renderer, &extract(&s.scene), 1, |_, done| {
                    times.push(done.wall_ms);
                    Ok::<_, anyhow::Error>(ControlFlow::Continue(()))
                })?;
                if f % plan.compare_every == 0 {
                    let image = s.display(&renderer, ctx);
                    let reference = &converged[flips.len()];
                    flips.push(
                        flip_ldr(reference, &image)
                            .map_err(|e| anyhow::anyhow!("FLIP: {e}"))?
                            .mean,
                    );
                }
            }
            flip[i] = flips.iter().sum::<f32>() / flips.len().max(1) as f32;
            frame_ms[i] = summarise(&times).median;
        }
        rows.push(Row {
            motion,
            flip,
            frame_ms,
        });
    }
    Ok(rows)
}

/// The Markdown section of `lucent bench`'s report.
pub fn markdown(plan: &Plan, rows: &[Row]) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\n## Motion\n\nScene `{SCENE}` at {}x{}, N = {}, W_s = {}, W_l = {}: {} frames of the still \
         scene, then {} frames of motion; FLIP mean against a {}-frame render of the same state \
         (another seed), averaged over every {}th frame of the motion; frame time, the median of \
         the moving frames. Restart: `history: 0, filter_frames: 0`; filter: `filter_frames: \
         {DEFAULT_FILTER_FRAMES}`; reuse: `history: {REUSE_HISTORY}`. Ratios against restart.\n",
        plan.size.0,
        plan.size.1,
        plan.samples,
        plan.radiance_size,
        plan.light_size,
        plan.still_frames,
        plan.moving_frames,
        plan.converged_frames,
        plan.compare_every,
    );
    let _ = writeln!(
        out,
        "| motion | FLIP, restart | filter | filter + reuse | frame, restart | filter | filter + reuse |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|");
    for r in rows {
        let f = |i: usize| r.flip[i] / r.flip[0].max(f32::MIN_POSITIVE);
        let t = |i: usize| r.frame_ms[i] / r.frame_ms[0].max(f64::MIN_POSITIVE);
        let _ = writeln!(
            out,
            "| {} | {:.4} | {:.4} ({:.2}) | {:.4} ({:.2}) | {:.1} ms | {:.2} | {:.2} |",
            r.motion.describe(),
            r.flip[0],
            r.flip[1],
            f(1),
            r.flip[2],
            f(2),
            r.frame_ms[0],
            t(1),
            t(2),
        );
    }
    out
}
