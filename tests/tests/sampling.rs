//! The disk sampler of `lucent_engine::sampling`: the per-frame estimator is unbiased for every
//! pattern and every channel (its mean converges to closed-form integrals); the default pattern
//! has lower per-frame variance than plain random points; the channel mixture (METHOD.md section
//! 5) lowers the variance of a coloured medium's short-range channels, and the depth that of a
//! point behind the lit surface. (The WGSL sampler against its CPU twin is in
//! `engine/src/gpu/twin_tests.rs`.)
//!
//! Truth is independent of the code under test: closed-form disk integrals of `e^(-a r)` and the
//! standard dipole's total diffuse reflectance `R_total`
//! (Jensen et al. 2001; METHOD.md section 4), whose profile `R_d` is written out here from the
//! paper rather than taken from the engine.
//!
//! `cargo test --workspace --test sampling -- --nocapture` prints the variance tables.

use lucent_engine::rng::SplitMix64;
use lucent_engine::sampling::{
    Disk, FrameOffset, PatternKind, disk_pattern, estimate, exp_disk_integral,
};
use std::f64::consts::PI;

/// Potato (METHOD.md section 4), per mm.
const SIGMA_A: [f64; 3] = [0.0024, 0.0090, 0.12];
const SIGMA_S_PRIME: [f64; 3] = [0.68, 0.70, 0.55];
const ETA: f64 = 1.3;

#[derive(Clone, Copy)]
struct Dipole {
    alpha: f64,
    sigma_tr: f64,
    z_r: f64,
    z_v: f64,
    a: f64,
}

impl Dipole {
    fn potato(channel: usize) -> Dipole {
        let (sigma_a, sigma_s) = (SIGMA_A[channel], SIGMA_S_PRIME[channel]);
        let sigma_t = sigma_a + sigma_s;
        let d = 1.0 / (3.0 * sigma_t);
        let f_dr = -1.440 / (ETA * ETA) + 0.710 / ETA + 0.668 + 0.0636 * ETA;
        let a = (1.0 + f_dr) / (1.0 - f_dr);
        let z_r = 1.0 / sigma_t;
        Dipole {
            alpha: sigma_s / sigma_t,
            sigma_tr: (sigma_a / d).sqrt(),
            z_r,
            z_v: z_r + 4.0 * a * d,
            a,
        }
    }

    /// `R_d(r)` of Jensen et al. 2001, eq. 4 with the 1/d^3 terms.
    fn r_d(&self, r: f64) -> f64 {
        let dr = (r * r + self.z_r * self.z_r).sqrt();
        let dv = (r * r + self.z_v * self.z_v).sqrt();
        let s = self.sigma_tr;
        self.alpha / (4.0 * PI)
            * (self.z_r * (s * dr + 1.0) * (-s * dr).exp() / dr.powi(3)
                + self.z_v * (s * dv + 1.0) * (-s * dv).exp() / dv.powi(3))
    }

    /// `R_total`: the plane integral of `R_d`, in closed form.
    fn r_total(&self) -> f64 {
        let k = (3.0 * (1.0 - self.alpha)).sqrt();
        self.alpha / 2.0 * (1.0 + (-(4.0 / 3.0) * self.a * k).exp()) * (-k).exp()
    }
}

/// An integrand over the disk (per channel), the sampler, and the true integrals.
struct Case {
    name: &'static str,
    disk: Disk,
    truth: [f64; 3],
    f: Box<dyn Fn(f32, f32) -> [f32; 3]>,
}

fn potato() -> [Dipole; 3] {
    [0, 1, 2].map(Dipole::potato)
}

fn cases() -> Vec<Case> {
    let dipoles = potato();
    let sigma = dipoles.map(|d| d.sigma_tr as f32);
    let grey = |truth: f64| [truth; 3];
    let falloff = [1.0f32, 3.0, 8.0];
    vec![
        Case {
            name: "std dipole (potato), R = 30/sigma_min",
            // The tail beyond 30 / sigma_tr is below e^-30 of the total.
            disk: Disk::new(sigma, 30.0 / sigma[0], 0.0),
            truth: dipoles.map(|d| d.r_total()),
            f: Box::new(move |r, _| dipoles.map(|d| d.r_d(r as f64) as f32)),
        },
        Case {
            name: "e^(-2 sigma r), R = 6/sigma",
            disk: Disk::new([1.0; 3], 6.0, 0.0),
            truth: grey(exp_disk_integral(2.0, 6.0)),
            f: Box::new(|r, _| [(-2.0 * r).exp(); 3]),
        },
        Case {
            name: "e^(-sigma r) (1 + 0.9 cos phi), R = 4/sigma",
            disk: Disk::new([1.0; 3], 4.0, 0.0),
            truth: grey(exp_disk_integral(1.0, 4.0)),
            f: Box::new(|r, phi| [(-r).exp() * (1.0 + 0.9 * phi.cos()); 3]),
        },
        Case {
            name: "e^(-a_k r), a = (1, 3, 8), R = 8",
            disk: Disk::new(falloff, 8.0, 0.0),
            truth: falloff.map(|a| exp_disk_integral(a as f64, 8.0)),
            f: Box::new(move |r, _| falloff.map(|a| (-a * r).exp())),
        },
        Case {
            name: "e^(-a_k s) / s, s = |(r, 2)|, depth 2, R = 8",
            disk: Disk::new(falloff, 8.0, 2.0),
            truth: falloff.map(|a| buried_exp_integral(a as f64, 2.0, 8.0)),
            f: Box::new(move |r, _| {
                let s = (r * r + 4.0).sqrt();
                falloff.map(|a| (-a * s).exp() / s)
            }),
        },
        Case {
            // Any depth keeps the estimator unbiased, even one the integrand does not have.
            name: "e^(-sigma r), depth 3, R = 8",
            disk: Disk::new([1.0; 3], 8.0, 3.0),
            truth: grey(exp_disk_integral(1.0, 8.0)),
            f: Box::new(|r, _| [(-r).exp(); 3]),
        },
    ]
}

/// Closed form of `Integral over the disk of radius R of e^(-a s) / s dA` with
/// `s = sqrt(r^2 + d^2)`: `dA = 2 pi s ds`, so it is `2 pi / a (e^(-a d) - e^(-a S))`,
/// `S = sqrt(R^2 + d^2)`.
fn buried_exp_integral(a: f64, depth: f64, radius: f64) -> f64 {
    let edge = (radius * radius + depth * depth).sqrt();
    2.0 * PI / a * ((-a * depth).exp() - (-a * edge).exp())
}

/// Per-frame statistics per channel over `frames` random frame offsets: the mean, the sample
/// variance, and the mean squared error against the closed form (the per-frame variance measured
/// from the independent truth rather than from the estimates' own mean).
struct Stats {
    mean: [f64; 3],
    var: [f64; 3],
    mse: [f64; 3],
}

fn frame_stats(pattern: &[[f32; 2]], n: usize, case: &Case, frames: usize, seed: u64) -> Stats {
    let mut rng = SplitMix64::new(seed);
    let (mut sum, mut sum2, mut err2) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    for _ in 0..frames {
        let offset = FrameOffset::random(&mut rng, pattern.len());
        let e = estimate(pattern, n, offset, &case.disk, &case.f);
        for c in 0..3 {
            let e = e[c] as f64;
            sum[c] += e;
            sum2[c] += e * e;
            err2[c] += (e - case.truth[c]).powi(2);
        }
    }
    let mean = sum.map(|s| s / frames as f64);
    Stats {
        mean,
        var: [0, 1, 2].map(|c| (sum2[c] / frames as f64 - mean[c] * mean[c]).max(0.0)),
        mse: err2.map(|e| e / frames as f64),
    }
}

/// The relative mean squared error summed over the channels: the figure the comparisons rank by.
fn relative_mse(case: &Case, s: &Stats) -> f64 {
    (0..3).map(|c| s.mse[c] / case.truth[c].powi(2)).sum()
}

const FRAMES: usize = 6000;

#[test]
fn every_pattern_is_unbiased() {
    for case in cases() {
        for kind in PatternKind::ALL {
            let pattern = disk_pattern(kind, 1000, 11);
            let Stats { mean, var, .. } = frame_stats(&pattern, 32, &case, FRAMES, 5);
            for c in 0..3 {
                let std_err = (var[c] / FRAMES as f64).sqrt();
                // 5 standard errors, plus f32 rounding of the per-sample arithmetic.
                let tol = 5.0 * std_err + 1e-4 * case.truth[c];
                assert!(
                    (mean[c] - case.truth[c]).abs() < tol,
                    "{} / {} / channel {c}: mean {} vs closed form {} (tolerance {tol})",
                    case.name,
                    kind.name(),
                    mean[c],
                    case.truth[c]
                );
            }
        }
    }
}

#[test]
fn default_pattern_beats_random() {
    let default = PatternKind::default();
    println!(
        "per-frame mean squared error against the closed form, relative to plain random points \
         (N samples from M points):"
    );
    for (m, n) in [(1000, 32), (1000, 8), (32, 32)] {
        for case in cases() {
            let random = disk_pattern(PatternKind::Random, m, 11);
            let var_random = relative_mse(&case, &frame_stats(&random, n, &case, FRAMES, 5));
            let mut line = format!(
                "  M = {m:4}, N = {n:2}, {:44} (random: {:5.1} % RMS per frame and channel)",
                case.name,
                100.0 * (var_random / 3.0).sqrt()
            );
            for kind in PatternKind::ALL {
                let stats = frame_stats(&disk_pattern(kind, m, 11), n, &case, FRAMES, 5);
                let var = relative_mse(&case, &stats);
                line += &format!(" {} {:.3}", kind.name(), var / var_random);
                if kind == default {
                    // Variance estimates from 6000 frames are good to a few percent; demand a
                    // clear gain.
                    assert!(
                        var < 0.8 * var_random,
                        "{}: default {} variance {var} is not clearly below random {var_random} (M = {m}, N = {n})",
                        case.name,
                        kind.name()
                    );
                }
            }
            println!("{line}");
        }
    }
}

/// Per-frame relative RMS per channel of one case with the default pattern (M = 1000, N = 32).
fn relative_rms(case: &Case) -> [f64; 3] {
    let pattern = disk_pattern(PatternKind::default(), 1000, 11);
    let s = frame_stats(&pattern, 32, case, FRAMES, 5);
    [0, 1, 2].map(|c| s.mse[c].sqrt() / case.truth[c])
}

/// The channel mixture against sampling every channel with the widest channel's sigma (the
/// single pdf it replaces), on potato's three dipole profiles: the short-range blue channel,
/// which the single pdf samples at seven times its range, must gain a factor of several in RMS,
/// and the widest channel, which keeps a third of the samples at its own range, must not lose
/// more than the mixture's bound (its density is at least a third of the single pdf's, so the
/// variance can grow by at most about 3, the RMS by sqrt 3).
#[test]
fn channel_mixture_lowers_the_noise_of_short_range_channels() {
    let dipoles = potato();
    let sigma = dipoles.map(|d| d.sigma_tr as f32);
    let radius = 30.0 / sigma[0];
    let truth = dipoles.map(|d| d.r_total());
    let profile = move |r: f32, _: f32| dipoles.map(|d| d.r_d(r as f64) as f32);
    let single = relative_rms(&Case {
        name: "single pdf",
        disk: Disk::new([sigma[0]; 3], radius, 0.0),
        truth,
        f: Box::new(profile),
    });
    let mixture = relative_rms(&Case {
        name: "mixture",
        disk: Disk::new(sigma, radius, 0.0),
        truth,
        f: Box::new(profile),
    });
    println!(
        "potato per-frame relative RMS (r, g, b): single pdf {single:.4?}, mixture {mixture:.4?}"
    );
    assert!(
        mixture[2] < 0.3 * single[2],
        "blue: mixture {} against single {}",
        mixture[2],
        single[2]
    );
    assert!(
        mixture[0] < 1.8 * single[0],
        "red: mixture {} against single {}",
        mixture[0],
        single[0]
    );
}

/// `Integral over the disk of radius R of 2 pi r g(sqrt(r^2 + d^2)) dr
/// = Integral from d to sqrt(R^2 + d^2) of 2 pi s g(s) ds`, by Simpson's rule in `s`.
fn buried_integral(g: impl Fn(f64) -> f64, depth: f64, radius: f64) -> f64 {
    let edge = (radius * radius + depth * depth).sqrt();
    let steps = 20_000;
    let h = (edge - depth) / steps as f64;
    let f = |i: usize| {
        let s = depth + i as f64 * h;
        2.0 * PI * s * g(s)
    };
    let inner: f64 = (1..steps)
        .map(|i| if i % 2 == 1 { 4.0 } else { 2.0 } * f(i))
        .sum();
    h / 3.0 * (f(0) + inner + f(steps))
}

/// The depth against none on a back-lit profile: potato's dipole `R_d` seen from a point two red
/// ranges behind the lit surface, `R_d(sqrt(r^2 + d^2))`, which is flat in `r` out to about `d`.
/// The exponential pdf in `r` puts most samples where the profile is no higher than at the
/// disk's middle; the depth must lower the RMS of the red and green channels, which carry the
/// light through that depth, by a factor of two or more. Blue keeps e^-14 of its surface value
/// there; its RMS must stay within a few percent (the weighted integrand no longer vanishes at
/// t = 0, so the pattern's toroidal shift, which wraps u1 around, cuts a jump into it and the
/// Halton pattern's advantage over random points shrinks).
#[test]
fn depth_lowers_the_noise_behind_the_lit_surface() {
    let dipoles = potato();
    let sigma = dipoles.map(|d| d.sigma_tr as f32);
    let radius = 8.0 / sigma[0];
    let depth = 2.0 / sigma[0];
    let truth = dipoles.map(|d| buried_integral(|s| d.r_d(s), f64::from(depth), f64::from(radius)));
    let profile = move |r: f32, _: f32| {
        let s = f64::from(r).hypot(f64::from(depth));
        dipoles.map(|d| d.r_d(s) as f32)
    };
    let flat = relative_rms(&Case {
        name: "depth 0",
        disk: Disk::new(sigma, radius, 0.0),
        truth,
        f: Box::new(profile),
    });
    let deep = relative_rms(&Case {
        name: "depth d",
        disk: Disk::new(sigma, radius, depth),
        truth,
        f: Box::new(profile),
    });
    println!(
        "potato at depth 2 / sigma_red, relative RMS (r, g, b): depth 0 {flat:.4?}, depth d {deep:.4?}"
    );
    for c in 0..2 {
        assert!(
            deep[c] < 0.5 * flat[c],
            "channel {c}: depth d {} against depth 0 {}",
            deep[c],
            flat[c]
        );
    }
    assert!(
        deep[2] < 0.05,
        "blue: depth d {} against depth 0 {}",
        deep[2],
        flat[2]
    );
}
