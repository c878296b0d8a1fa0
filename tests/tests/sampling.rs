//! The disk sample patterns of `lucent_engine::sampling`: the per-frame estimator is unbiased for
//! every pattern (its mean converges to closed-form integrals) and the default pattern has lower
//! per-frame variance than plain random points.
//!
//! Truth is independent of the code under test: the closed-form disk integral of `e^(-a r)` and
//! the standard dipole's total diffuse reflectance `R_total` (Jensen et al. 2001; METHOD.md
//! section 4), whose profile `R_d` is written out here from the paper rather than taken from the
//! engine.
//!
//! `cargo test -p lucent-tests --test sampling -- --nocapture` prints the variance table.

use lucent_engine::rng::SplitMix64;
use lucent_engine::sampling::{
    FrameOffset, PatternKind, disk_pattern, estimate, exp_disk_integral,
};

/// Potato, red channel (METHOD.md section 4), per mm.
const SIGMA_A: f64 = 0.0024;
const SIGMA_S_PRIME: f64 = 0.68;
const ETA: f64 = 1.3;

struct Dipole {
    alpha: f64,
    sigma_tr: f64,
    z_r: f64,
    z_v: f64,
    a: f64,
}

impl Dipole {
    fn potato_red() -> Dipole {
        let sigma_t = SIGMA_A + SIGMA_S_PRIME;
        let d = 1.0 / (3.0 * sigma_t);
        let f_dr = -1.440 / (ETA * ETA) + 0.710 / ETA + 0.668 + 0.0636 * ETA;
        let a = (1.0 + f_dr) / (1.0 - f_dr);
        let z_r = 1.0 / sigma_t;
        Dipole {
            alpha: SIGMA_S_PRIME / sigma_t,
            sigma_tr: (SIGMA_A / d).sqrt(),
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
        self.alpha / (4.0 * std::f64::consts::PI)
            * (self.z_r * (s * dr + 1.0) * (-s * dr).exp() / dr.powi(3)
                + self.z_v * (s * dv + 1.0) * (-s * dv).exp() / dv.powi(3))
    }

    /// `R_total`: the plane integral of `R_d`, in closed form.
    fn r_total(&self) -> f64 {
        let k = (3.0 * (1.0 - self.alpha)).sqrt();
        self.alpha / 2.0 * (1.0 + (-(4.0 / 3.0) * self.a * k).exp()) * (-k).exp()
    }
}

/// An integrand over the disk, the sampling parameters, and its true integral.
struct Case {
    name: &'static str,
    sigma: f32,
    radius: f32,
    truth: f64,
    f: Box<dyn Fn(f32, f32) -> f32>,
}

fn cases() -> Vec<Case> {
    let dipole = Dipole::potato_red();
    let s = dipole.sigma_tr as f32;
    let truth = dipole.r_total();
    vec![
        Case {
            name: "std dipole (potato red), R = 30/sigma",
            sigma: s,
            // The tail beyond 30 / sigma_tr is below e^-30 of the total.
            radius: 30.0 / s,
            truth,
            f: Box::new(move |r, _| dipole.r_d(r as f64) as f32),
        },
        Case {
            name: "e^(-2 sigma r), R = 6/sigma",
            sigma: 1.0,
            radius: 6.0,
            truth: exp_disk_integral(2.0, 6.0),
            f: Box::new(|r, _| (-2.0 * r).exp()),
        },
        Case {
            name: "e^(-sigma r) (1 + 0.9 cos phi), R = 4/sigma",
            sigma: 1.0,
            radius: 4.0,
            truth: exp_disk_integral(1.0, 4.0),
            f: Box::new(|r, phi| (-r).exp() * (1.0 + 0.9 * phi.cos())),
        },
    ]
}

/// Per-frame statistics over `frames` random frame offsets: the mean, the sample variance, and
/// the mean squared error against the closed form (the per-frame variance measured from the
/// independent truth rather than from the estimates' own mean).
struct Stats {
    mean: f64,
    var: f64,
    mse: f64,
}

fn frame_stats(pattern: &[[f32; 2]], n: usize, case: &Case, frames: usize, seed: u64) -> Stats {
    let mut rng = SplitMix64::new(seed);
    let (mut sum, mut sum2, mut err2) = (0.0, 0.0, 0.0);
    for _ in 0..frames {
        let offset = FrameOffset::random(&mut rng, pattern.len());
        let e = estimate(pattern, n, offset, case.sigma, case.radius, &case.f) as f64;
        sum += e;
        sum2 += e * e;
        err2 += (e - case.truth).powi(2);
    }
    let mean = sum / frames as f64;
    Stats {
        mean,
        var: (sum2 / frames as f64 - mean * mean).max(0.0),
        mse: err2 / frames as f64,
    }
}

const FRAMES: usize = 6000;

#[test]
fn every_pattern_is_unbiased() {
    for case in cases() {
        for kind in PatternKind::ALL {
            let pattern = disk_pattern(kind, 1000, 11);
            let Stats { mean, var, .. } = frame_stats(&pattern, 32, &case, FRAMES, 5);
            let std_err = (var / FRAMES as f64).sqrt();
            // 5 standard errors, plus f32 rounding of the per-sample arithmetic.
            let tol = 5.0 * std_err + 1e-4 * case.truth;
            assert!(
                (mean - case.truth).abs() < tol,
                "{} / {}: mean {mean} vs closed form {} (tolerance {tol})",
                case.name,
                kind.name(),
                case.truth
            );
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
            let var_random = frame_stats(&random, n, &case, FRAMES, 5).mse;
            let mut line = format!(
                "  M = {m:4}, N = {n:2}, {:46} (random: {:5.1} % RMS per frame)",
                case.name,
                100.0 * var_random.sqrt() / case.truth
            );
            for kind in PatternKind::ALL {
                let var = frame_stats(&disk_pattern(kind, m, 11), n, &case, FRAMES, 5).mse;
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
