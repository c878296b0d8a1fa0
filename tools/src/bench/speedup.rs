//! Speed-up at equal quality: how long the real-time renderer takes to converge, and how long
//! the CPU reference renderer takes to reach the same FLIP error.
//!
//! 1. A high-spp reference image is the truth.
//! 2. The real-time renderer accumulates frames; at checkpoints its image is compared with the
//!    truth (FLIP after the scene's tone curve). Its error levels off at its bias (light-map
//!    resolution, disk truncation, K directions); "converged" is the first checkpoint within
//!    10 % of the final error, and its time is the summed wall time of the frames up to it
//!    (readbacks and FLIP excluded).
//! 3. The reference renderer is run at increasing spp with another seed and compared with the
//!    truth; the time at which its FLIP error equals the real-time renderer's final error is
//!    interpolated between the two spp that bracket it (log time against log error).
//!
//! The ratio of the two times is the speed-up at equal quality.
//!
//! Beside it, in the same run: the reference renderer's rate of S_d evaluations (of the truth
//! render) and the bare rate of the directional dipole on the same material and thread count
//! ([`bare_rate`], what `lucent bssrdf MATERIAL --bench` prints). An S_d evaluation is one
//! (x_i, x_o) pair evaluated for the three channels in both; the reference renderer's also
//! carry their share of the rays: the ray that found x_i (a light's or a probe's) and, for a
//! probe's, the shadow ray that found it lit, shared by the exit points of x_i's pool (the camera
//! hits of a 2 x 2 pixel tile).

use super::stats::fit_line;
use glam::Vec3;
use lucent_engine::bssrdf::{self, MaterialRaw};
use lucent_engine::extract::ObjectKind;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::headless;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::imagediff::flip_ldr;
use lucent_engine::reference::{self, ReferenceOptions};
use lucent_engine::rng::Pcg32;
use lucent_engine::tonemap::tonemap_image;
use lucent_engine::world::Scene;
use lucent_formats::image::{HdrImage, LdrImage};
use std::ops::ControlFlow;
use std::time::Instant;

/// How much work the comparison does.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Real-time frames accumulated (checkpoints at powers of two and at the last frame).
    pub frames: u32,
    /// Samples per pixel of the truth image.
    pub truth_spp: u32,
    /// The largest reference spp tried when looking for the real-time renderer's error; keep
    /// it well below `truth_spp`, or the truth's own noise sets the errors measured.
    pub max_spp: u32,
}

/// How a reference time was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// Interpolated between two spp that bracket the error.
    Interpolated,
    /// Already one spp reaches the error: the time is at most this.
    AtMost,
    /// Even `max_spp` does not reach it: extrapolated along the power law (log time linear in
    /// log error) through the last three spp.
    Extrapolated,
    /// Even `max_spp` does not reach it and too few points to extrapolate: at least this.
    AtLeast,
}

#[derive(Debug, Clone)]
pub struct Speedup {
    pub truth_spp: u32,
    pub truth_seconds: f64,
    /// CPU reference BSSRDF evaluations per second (the truth render's).
    pub cpu_evaluations_per_second: f64,
    /// Bare directional S_d evaluations per second on the scene's first translucent material,
    /// with as many threads, measured right after the truth render.
    pub bare_evaluations_per_second: f64,
    /// (frames, seconds, mean FLIP) of the real-time renderer.
    pub realtime: Vec<(u32, f64, f32)>,
    pub final_flip: f32,
    /// The frames and time at which the real-time renderer came within 10 % of `final_flip`.
    pub converged_frames: u32,
    pub converged_seconds: f64,
    /// (spp, seconds, mean FLIP) of the reference renderer.
    pub reference: Vec<(u32, f64, f32)>,
    pub reference_seconds: f64,
    pub bound: Bound,
}

impl Speedup {
    pub fn ratio(&self) -> f64 {
        self.reference_seconds / self.converged_seconds.max(1e-9)
    }

    /// The reference renderer's S_d rate as a fraction of the bare rate.
    pub fn evaluation_ratio(&self) -> f64 {
        self.cpu_evaluations_per_second / self.bare_evaluations_per_second.max(1e-9)
    }
}

/// Number of (x_o, w_i) pairs of a bare S_d measurement.
pub const BARE_CASES: usize = 1 << 20;

/// The pairs of the bare S_d measurement, the same on every run: `x_i` at the origin, `x_o`
/// uniform on the square of 8 scattering ranges a side around it on the plane z = 0 (both
/// normals +z), `w_i` uniform over the upper hemisphere.
pub fn bare_cases(raw: &MaterialRaw, n: usize) -> Vec<(Vec3, Vec3)> {
    let range = 4.0 / bssrdf::sampling_sigma(raw);
    // Any fixed sequence of uniform numbers does here; a fixed seed keeps the pairs, and so
    // the measured rate, the same from run to run.
    let mut rng = Pcg32::new(0, 0);
    let mut next = || rng.f32();
    (0..n)
        .map(|_| {
            let xo = Vec3::new(next() * 2.0 - 1.0, next() * 2.0 - 1.0, 0.0) * range;
            let phi = next() * std::f32::consts::TAU;
            let ct = next();
            let st = (1.0 - ct * ct).sqrt();
            (xo, Vec3::new(st * phi.cos(), st * phi.sin(), ct))
        })
        .collect()
}

/// Evaluations per second of `sd` over `cases`: on one thread, and on every thread of rayon's
/// pool. Each call is one S_d evaluation (one pair, three channels).
pub fn bare_rate(
    cases: &[(Vec3, Vec3)],
    sd: &(dyn Fn(&(Vec3, Vec3)) -> Vec3 + Sync),
) -> (f64, f64) {
    use rayon::prelude::*;
    let n = cases.len() as f64;
    let t = Instant::now();
    let s1: f32 = cases.iter().map(|c| sd(c).x).sum();
    let single = n / t.elapsed().as_secs_f64();
    let t = Instant::now();
    let s2: f32 = cases.par_iter().map(|c| sd(c).x).sum();
    let multi = n / t.elapsed().as_secs_f64();
    std::hint::black_box((s1, s2));
    (single, multi)
}

/// The bare directional S_d rate on every thread for `raw`.
pub fn bare_directional_rate(raw: &MaterialRaw) -> f64 {
    let cases = bare_cases(raw, BARE_CASES);
    let n = Vec3::Z;
    bare_rate(&cases, &|c| {
        bssrdf::sd_directional(raw, Vec3::ZERO, n, c.1, c.0, n)
    })
    .1
}

fn display(scene: &Scene, hdr: &HdrImage) -> LdrImage {
    tonemap_image(hdr, scene.settings.exposure, scene.settings.tone_map)
}

fn flip(truth: &LdrImage, test: &LdrImage) -> anyhow::Result<f32> {
    flip_ldr(truth, test)
        .map(|f| f.mean)
        .map_err(|e| anyhow::anyhow!("FLIP: {e}"))
}

/// Runs the comparison on a scene whose settings (size, N, W_s, K) are already set;
/// `progress(stage)` names each step as it starts.
pub fn run(
    ctx: &GpuContext,
    scene: &Scene,
    plan: &Plan,
    progress: &dyn Fn(String),
) -> anyhow::Result<Speedup> {
    let frame = lucent_engine::extract::extract(scene);
    let seed = scene.settings.seed;
    progress(format!("reference truth, {} spp", plan.truth_spp));
    let (truth_hdr, truth_stats) = reference::render_with_stats(
        &frame,
        &scene.assets,
        &ReferenceOptions {
            spp: plan.truth_spp,
            seed: seed ^ 0x7275_7468,
        },
        &|_, _| {},
    );
    let truth = display(scene, &truth_hdr);
    let bare_evaluations_per_second = frame
        .objects
        .iter()
        .find_map(|o| match &o.kind {
            ObjectKind::Translucent { material, .. } => Some(MaterialRaw::new(&material.medium)),
            ObjectKind::Opaque(_) => None,
        })
        .map_or(0.0, |raw| bare_directional_rate(&raw));

    progress(format!("real-time renderer, {} frames", plan.frames));
    let mut renderer = Renderer::new(ctx, scene)?;
    let mut realtime = Vec::new();
    let mut seconds = 0.0;
    let frames = plan.frames.max(1);
    headless::run(ctx, &mut renderer, &frame, frames, |renderer, done| {
        seconds += done.wall_ms * 1e-3;
        let i = done.count;
        if i.is_power_of_two() || i == frames {
            let e = flip(&truth, &display(scene, &renderer.read_hdr(ctx)))?;
            realtime.push((i, seconds, e));
        }
        Ok::<_, anyhow::Error>(ControlFlow::Continue(()))
    })?;
    let final_flip = realtime.last().expect("at least one checkpoint").2;
    let &(converged_frames, converged_seconds, _) = realtime
        .iter()
        .find(|c| c.2 <= 1.1 * final_flip)
        .expect("the last checkpoint is within 10 % of itself");

    let mut ref_curve: Vec<(u32, f64, f32)> = Vec::new();
    let mut spp = 1;
    while spp <= plan.max_spp.max(1) {
        progress(format!("reference at {spp} spp"));
        let (hdr, stats) = reference::render_with_stats(
            &frame,
            &scene.assets,
            &ReferenceOptions { spp, seed },
            &|_, _| {},
        );
        let e = flip(&truth, &display(scene, &hdr))?;
        ref_curve.push((spp, stats.seconds, e));
        if e <= final_flip {
            break;
        }
        spp *= 2;
    }
    let (reference_seconds, bound) = time_to_error(&ref_curve, final_flip);
    Ok(Speedup {
        truth_spp: plan.truth_spp,
        truth_seconds: truth_stats.seconds,
        cpu_evaluations_per_second: truth_stats.bssrdf_evaluations_per_second(),
        bare_evaluations_per_second,
        realtime,
        final_flip,
        converged_frames,
        converged_seconds,
        reference: ref_curve,
        reference_seconds,
        bound,
    })
}

/// The time at which a (spp, seconds, error) curve reaches `target`, interpolating log seconds
/// linearly in log error between the bracketing points, or extrapolating the last three points'
/// power law past the end (Monte Carlo error falls as a power of time).
pub fn time_to_error(curve: &[(u32, f64, f32)], target: f32) -> (f64, Bound) {
    let Some(i) = curve.iter().position(|c| c.2 <= target) else {
        let last = curve.last().map_or(0.0, |c| c.1);
        let tail = &curve[curve.len().saturating_sub(3)..];
        let pts: Vec<(f64, f64)> = tail.iter().map(|c| ((c.2 as f64).ln(), c.1.ln())).collect();
        return match fit_line(&pts) {
            // Only a falling error extrapolates; a flat or rising tail is a noise floor.
            Some(l) if tail.len() == 3 && l.slope < 0.0 => {
                let t = (l.slope * (target as f64).max(1e-12).ln() + l.intercept).exp();
                (t.max(last), Bound::Extrapolated)
            }
            _ => (last, Bound::AtLeast),
        };
    };
    if i == 0 {
        return (curve[0].1, Bound::AtMost);
    }
    let (a, b) = (curve[i - 1], curve[i]);
    let (ea, eb, et) = (
        (a.2 as f64).ln(),
        (b.2 as f64).ln(),
        (target as f64).max(1e-12).ln(),
    );
    let f = if ea == eb { 1.0 } else { (et - ea) / (eb - ea) };
    let lt = a.1.ln() + f * (b.1.ln() - a.1.ln());
    (lt.exp(), Bound::Interpolated)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_to_error_interpolates_a_power_law() {
        // Error falling as 1/sqrt(t): t = 4 gives 0.5, t = 16 gives 0.25; 0.35355 is at t = 8.
        let curve = [(1, 1.0, 1.0), (4, 4.0, 0.5), (16, 16.0, 0.25)];
        let (t, b) = time_to_error(&curve, 0.5f32 / 2f32.sqrt());
        assert_eq!(b, Bound::Interpolated);
        assert!((t - 8.0).abs() < 1e-3, "{t}");
    }

    #[test]
    fn time_to_error_bounds_outside_the_curve() {
        let curve = [(1, 2.0, 0.1), (2, 4.0, 0.05)];
        assert_eq!(time_to_error(&curve, 0.2), (2.0, Bound::AtMost));
        assert_eq!(time_to_error(&curve, 0.01), (4.0, Bound::AtLeast));
    }

    #[test]
    fn time_to_error_extrapolates_a_falling_power_law() {
        // Error = 1/sqrt(t): error 0.125 is reached at t = 64.
        let curve: Vec<(u32, f64, f32)> = [1.0f64, 4.0, 16.0]
            .iter()
            .enumerate()
            .map(|(i, &t)| (1 << i, t, (1.0 / t.sqrt()) as f32))
            .collect();
        let (t, b) = time_to_error(&curve, 0.125);
        assert_eq!(b, Bound::Extrapolated);
        assert!((t - 64.0).abs() < 0.1, "{t}");
        // A flat tail is a noise floor and is not extrapolated.
        let flat = [(1, 1.0, 0.1), (2, 2.0, 0.1), (4, 4.0, 0.1)];
        assert_eq!(time_to_error(&flat, 0.05), (4.0, Bound::AtLeast));
    }
}
