//! The real-time estimator's noise at equal work, so that every change to the accumulation
//! pass's sampling is judged by the same two numbers per scene:
//!
//! - **noise after one frame**: the seed-to-seed relative RMS of two one-frame images that
//!   differ only in the sample pattern's seed, `sqrt(mean (a - b)^2 / 2) / mean (a + b) / 2`
//!   over the luminance of the pixels either image lights (the `/ 2` because the difference of
//!   two independent estimates has twice the variance of one);
//! - **frames to FLIP 0.02**: how many accumulated frames (checked at powers of two) bring the
//!   tone-mapped image within FLIP mean 0.02 of a converged image of another seed, so the
//!   converged image's own noise is independent of the one measured;
//! - **noise at equal time**: a frame's median wall time `t` beside the noise after one second
//!   of frames, `RMS_1 sqrt(t / 1 s)` (the running mean of `1 s / t` independent frames), so
//!   that a sampler which costs more per frame is judged by what it buys per second: its
//!   variance times its frame time.

use anyhow::Context;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::headless;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::imagediff::flip_ldr;
use lucent_engine::systems::Overrides;
use lucent_engine::tonemap::tonemap_image;
use lucent_engine::world::Scene;
use lucent_formats::image::HdrImage;
use lucent_formats::scene::BssrdfModel;
use std::ops::ControlFlow;
use std::path::Path;

/// What one measurement renders.
#[derive(Debug, Clone, Copy)]
pub struct Plan {
    pub size: (u32, u32),
    /// N, W_s and W_l of every render.
    pub samples: u32,
    pub radiance_size: u32,
    pub light_size: u32,
    /// Frames of the converged image, and the most frames tried to reach the FLIP target.
    pub converged_frames: u32,
    pub max_frames: u32,
    /// The FLIP mean to reach.
    pub flip_target: f32,
}

/// The scenes measured: a high-albedo medium back-lit, a low-albedo one with a detailed mesh and a
/// nearly white one.
pub const SCENES: [&str; 3] = ["bunny_potato", "dragon_ketchup", "sphere_grapefruit"];

/// One scene's figures.
#[derive(Debug, Clone)]
pub struct Row {
    pub scene: String,
    pub relative_rms: f64,
    /// The first checked frame count within the FLIP target, or `None` if `max_frames` did not
    /// reach it; with the FLIP mean at that count (or at `max_frames`).
    pub frames_to_target: Option<u32>,
    pub flip_at: f32,
    /// The median wall time of the frames after the first, in ms (`None` with one frame).
    pub frame_ms: Option<f64>,
}

impl Row {
    /// The relative RMS after one second of frames (see the module header).
    pub fn noise_after_one_second(&self) -> Option<f64> {
        self.frame_ms
            .map(|ms| self.relative_rms * (ms / 1000.0).sqrt())
    }
}

fn luminance(p: [f32; 3]) -> f64 {
    0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
}

/// The seed-to-seed relative RMS of two estimates of the same image (see the module header);
/// 0 for two black images.
pub fn relative_rms(a: &HdrImage, b: &HdrImage) -> f64 {
    let (mut squares, mut sum, mut n) = (0.0f64, 0.0f64, 0usize);
    for (pa, pb) in a.pixels.iter().zip(&b.pixels) {
        let (la, lb) = (luminance(*pa), luminance(*pb));
        if la <= 0.0 && lb <= 0.0 {
            continue;
        }
        squares += (la - lb) * (la - lb);
        sum += 0.5 * (la + lb);
        n += 1;
    }
    if n == 0 || sum <= 0.0 {
        return 0.0;
    }
    let n = n as f64;
    (squares / n / 2.0).sqrt() / (sum / n)
}

/// The scene's frame with the sample pattern's seed replaced.
fn frame_with_seed(scene: &Scene, seed: u64) -> lucent_engine::extract::FrameData {
    let mut frame = lucent_engine::extract::extract(scene);
    frame.settings.seed = seed;
    frame
}

/// A renderer that has accumulated `frames` frames of the scene with the given seed.
fn render(ctx: &GpuContext, scene: &Scene, seed: u64, frames: u32) -> anyhow::Result<Renderer> {
    let frame = frame_with_seed(scene, seed);
    let mut renderer = Renderer::new(ctx, scene)?;
    headless::run(ctx, &mut renderer, &frame, frames, |_, _| {
        Ok::<_, anyhow::Error>(ControlFlow::Continue(()))
    })?;
    Ok(renderer)
}

/// Measures one content scene (`content/scenes/<name>.ron`) at the plan's settings, with the
/// BSSRDF model chosen for the run (default: the scene's).
pub fn measure(
    ctx: &GpuContext,
    content: &Path,
    name: &str,
    plan: &Plan,
    model: Option<BssrdfModel>,
) -> anyhow::Result<Row> {
    let path = content.join("scenes").join(format!("{name}.ron"));
    let mut scene = Scene::load(&path).with_context(|| format!("loading {}", path.display()))?;
    let overrides = Overrides {
        size: Some(plan.size),
        samples: Some(plan.samples),
        radiance_size: Some(plan.radiance_size),
        light_size: Some(plan.light_size),
        model,
        ..Default::default()
    };
    overrides.apply(&mut scene)?;
    // The sampler's own noise: the first frames are not read through the spatial filter.
    scene.settings.filter_frames = 0;
    let display =
        |hdr: &HdrImage| tonemap_image(hdr, scene.settings.exposure, scene.settings.tone_map);
    let second = render(ctx, &scene, 2, 1)?.read_hdr(ctx);
    let converged = display(&render(ctx, &scene, 3, plan.converged_frames)?.read_hdr(ctx));
    // One run of seed 1 gives both the first one-frame image and the checkpoints.
    let frame = frame_with_seed(&scene, 1);
    let mut renderer = Renderer::new(ctx, &scene)?;
    let (mut relative_rms_1, mut flip_at, mut frames_to_target) = (0.0, f32::INFINITY, None);
    let mut wall_ms = Vec::new();
    headless::run(
        ctx,
        &mut renderer,
        &frame,
        plan.max_frames,
        |renderer, done| {
            let i = done.count;
            if i > 1 {
                wall_ms.push(done.wall_ms);
            }
            if i.is_power_of_two() || i == plan.max_frames {
                let hdr = renderer.read_hdr(ctx);
                if i == 1 {
                    relative_rms_1 = relative_rms(&hdr, &second);
                }
                flip_at = flip_ldr(&converged, &display(&hdr))
                    .map_err(|e| anyhow::anyhow!("FLIP: {e}"))?
                    .mean;
                if flip_at <= plan.flip_target {
                    frames_to_target = Some(i);
                    return Ok(ControlFlow::Break(()));
                }
            }
            Ok::<_, anyhow::Error>(ControlFlow::Continue(()))
        },
    )?;
    Ok(Row {
        scene: name.into(),
        relative_rms: relative_rms_1,
        frames_to_target,
        flip_at,
        frame_ms: median(wall_ms),
    })
}

fn median(mut values: Vec<f64>) -> Option<f64> {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(values[n / 2]),
        _ => Some(0.5 * (values[n / 2 - 1] + values[n / 2])),
    }
}

/// The Markdown section of `lucent bench`'s report.
pub fn markdown(plan: &Plan, rows: &[Row]) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "\n## Noise at equal N\n\n{}x{}, N = {}, W_s = {}, W_l = {}; relative RMS of two one-frame \
         images (seeds 1 and 2); frames (checked at powers of two) to FLIP mean {} against a \
         {}-frame image of seed 3; at equal time: the median wall time of a frame after the first \
         (of the frames to the FLIP target) and the relative RMS after one second of such \
         frames, RMS sqrt(frame time / 1 s).\n",
        plan.size.0,
        plan.size.1,
        plan.samples,
        plan.radiance_size,
        plan.light_size,
        plan.flip_target,
        plan.converged_frames
    );
    let _ = writeln!(
        out,
        "| scene | relative RMS, 1 frame | frames to FLIP {} | frame time | relative RMS after 1 s |",
        plan.flip_target
    );
    let _ = writeln!(out, "|---|---|---|---|---|");
    for r in rows {
        let frames = match r.frames_to_target {
            Some(f) => format!("{f} (FLIP {:.4})", r.flip_at),
            None => format!("> {} (FLIP {:.4})", plan.max_frames, r.flip_at),
        };
        let time = r.frame_ms.map_or("-".into(), |ms| format!("{ms:.1} ms"));
        let equal_time = r
            .noise_after_one_second()
            .map_or("-".into(), |n| format!("{:.3} %", 100.0 * n));
        let _ = writeln!(
            out,
            "| {} | {:.2} % | {frames} | {time} | {equal_time} |",
            r.scene,
            100.0 * r.relative_rms
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use lucent_engine::rng::SplitMix64;

    /// The equal-time figure is the one-frame noise of `1 s / t` frames averaged: a frame of
    /// 250 ms and 4 % noise gives 4 % / sqrt(4) after one second.
    #[test]
    fn noise_at_equal_time_scales_with_the_root_of_the_frame_time() {
        let row = Row {
            scene: "s".into(),
            relative_rms: 0.04,
            frames_to_target: None,
            flip_at: 0.1,
            frame_ms: median(vec![300.0, 250.0, 100.0]),
        };
        assert_eq!(row.frame_ms, Some(250.0));
        assert!((row.noise_after_one_second().unwrap() - 0.02).abs() < 1e-12);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(Vec::new()), None);
    }

    fn image(values: impl Iterator<Item = f32>) -> HdrImage {
        let pixels: Vec<[f32; 3]> = values.map(|v| [v; 3]).collect();
        let mut img = HdrImage::new(pixels.len(), 1);
        img.pixels = pixels;
        img
    }

    /// Two estimates `m (1 +- e)` with independent signs: each has relative noise `e`.
    #[test]
    fn relative_rms_recovers_a_known_noise_level() {
        let (m, e) = (2.0f32, 0.1f32);
        let n = 10_000;
        // Independent signs: two generators of different seeds.
        let signs = |seed: u64| {
            let mut rng = SplitMix64::new(seed);
            (0..n).map(move |_| if rng.next_u64() >> 63 == 0 { 1.0 } else { -1.0 })
        };
        let a = image(signs(1).map(|s| m * (1.0 + e * s)));
        let b = image(signs(2).map(|s| m * (1.0 + e * s)));
        let r = relative_rms(&a, &b);
        assert!((r - f64::from(e)).abs() < 0.01, "{r}");
        assert_eq!(relative_rms(&a, &a), 0.0);
        // Unlit pixels in both images do not count.
        let mut dark = a.clone();
        dark.pixels
            .extend(std::iter::repeat_n([0.0; 3], n as usize));
        let mut dark_b = b.clone();
        dark_b
            .pixels
            .extend(std::iter::repeat_n([0.0; 3], n as usize));
        assert!((relative_rms(&dark, &dark_b) - r).abs() < 1e-12);
    }
}
