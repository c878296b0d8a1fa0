//! The disk sampler of `lucent_engine::sampling`: the per-frame estimator is unbiased for every
//! pattern and every channel (its mean converges to closed-form integrals); the default pattern
//! has lower per-frame variance than plain random points; the channel mixture (METHOD.md section
//! 5) lowers the variance of a coloured medium's short-range channels, and the bound (the
//! object's bounding circle) that of an integrand which vanishes outside it. (The WGSL sampler
//! against its CPU twin is in `engine/src/gpu/twin_tests.rs`.)
//!
//! Truth is independent of the code under test: closed-form disk integrals of `e^(-a r)` and the
//! standard dipole's total diffuse reflectance `R_total`
//! (Jensen et al. 2001; METHOD.md section 4), whose profile `R_d` is written out here from the
//! paper rather than taken from the engine.
//!
//! `cargo test --workspace --test sampling -- --nocapture` prints the variance tables.

use lucent_engine::rng::SplitMix64;
use lucent_engine::sampling::disk::{
    Bound, DISK_SQUASH_MIN, Disk, EQUAL_MIX, FrameOffset, Squash, estimate, exp_disk_integral,
};
use lucent_engine::sampling::pattern::{PatternKind, disk_pattern};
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

/// Rates of three channels and a near field (which the equal mixture gives no weight).
fn rates(channels: [f32; 3], near: f32) -> [f32; 4] {
    [channels[0], channels[1], channels[2], near]
}

fn cases() -> Vec<Case> {
    let dipoles = potato();
    let sigma = dipoles.map(|d| d.sigma_tr as f32);
    let near = 1.0 / dipoles[0].z_r as f32;
    let grey = |truth: f64| [truth; 3];
    let falloff = [1.0f32, 3.0, 8.0];
    let soft = [0.3f32, 0.6, 1.0];
    vec![
        Case {
            name: "std dipole (potato), R = 30/sigma_min",
            // The tail beyond 30 / sigma_tr is below e^-30 of the total.
            disk: Disk::new(rates(sigma, near), EQUAL_MIX, 30.0 / sigma[0], Bound::NONE),
            truth: dipoles.map(|d| d.r_total()),
            f: Box::new(move |r, _| dipoles.map(|d| d.r_d(r as f64) as f32)),
        },
        Case {
            name: "std dipole (potato), near field 0.25, R = 30/sigma_min",
            disk: Disk::new(
                rates(sigma, near),
                [0.25, 0.4, 0.1, 0.25],
                30.0 / sigma[0],
                Bound::NONE,
            ),
            truth: dipoles.map(|d| d.r_total()),
            f: Box::new(move |r, _| dipoles.map(|d| d.r_d(r as f64) as f32)),
        },
        Case {
            name: "e^(-2 sigma r), R = 6/sigma",
            disk: Disk::new(rates([1.0; 3], 4.0), EQUAL_MIX, 6.0, Bound::NONE),
            truth: grey(exp_disk_integral(2.0, 6.0)),
            f: Box::new(|r, _| [(-2.0 * r).exp(); 3]),
        },
        Case {
            name: "e^(-sigma r) (1 + 0.9 cos phi), R = 4/sigma",
            disk: Disk::new(rates([1.0; 3], 4.0), EQUAL_MIX, 4.0, Bound::NONE),
            truth: grey(exp_disk_integral(1.0, 4.0)),
            f: Box::new(|r, phi| [(-r).exp() * (1.0 + 0.9 * phi.cos()); 3]),
        },
        Case {
            name: "e^(-a_k r), a = (1, 3, 8), R = 8",
            disk: Disk::new(rates(falloff, 20.0), EQUAL_MIX, 8.0, Bound::NONE),
            truth: falloff.map(|a| exp_disk_integral(a as f64, 8.0)),
            f: Box::new(move |r, _| falloff.map(|a| (-a * r).exp())),
        },
        Case {
            // Uneven weights keep it unbiased for every channel, the starved ones included.
            name: "e^(-a_k r), a = (1, 3, 8), weights (0.1, 0.1, 0.55, 0.25), R = 8",
            disk: Disk::new(
                rates(falloff, 20.0),
                [0.1, 0.1, 0.55, 0.25],
                8.0,
                Bound::NONE,
            ),
            truth: falloff.map(|a| exp_disk_integral(a as f64, 8.0)),
            f: Box::new(move |r, _| falloff.map(|a| (-a * r).exp())),
        },
        Case {
            // An integrand that vanishes outside a circle the disk centre is inside of, but not
            // at its centre: the bound truncates the radius and cuts the arcs.
            name: "e^(-a_k q) inside the circle q < 2, q from 1.5 away, a = (0.3, 0.6, 1)",
            disk: Disk::new(rates(soft, 20.0), EQUAL_MIX, 8.0, OFF_CENTRE),
            truth: soft.map(|a| exp_disk_integral(a as f64, 2.0)),
            f: Box::new(move |r, phi| {
                let q = off_centre(r, phi);
                soft.map(|a| if q < 2.0 { (-a * q).exp() } else { 0.0 })
            }),
        },
        Case {
            name: "1 inside the circle q < 2, q from 1.5 away, weights (0.45, 0.2, 0.1, 0.25)",
            disk: Disk::new(
                rates(falloff, 20.0),
                [0.45, 0.2, 0.1, 0.25],
                8.0,
                OFF_CENTRE,
            ),
            truth: grey(4.0 * PI),
            f: Box::new(|r, phi| [if off_centre(r, phi) < 2.0 { 1.0 } else { 0.0 }; 3]),
        },
        // The squash of a lit x_o (sampling::Squash), steeper than the renderer's least factor:
        // a footprint it follows, one it does not (at the least factor: a steeper squash of a
        // footprint it does not follow leaves a heavy tail of weights), and one inside a
        // bounding circle.
        squashed(
            "squash 0.5, e^(-a_k |S^-1 p|), a = (1, 3, 8), R = 30",
            0.5,
            rates(falloff, 20.0),
            30.0,
            None,
            falloff.map(|a| 0.5 * exp_disk_integral(a as f64, 60.0)),
            move |p, s| {
                let q = s.invert(p);
                falloff.map(|a| (-a * q[0].hypot(q[1])).exp())
            },
        ),
        squashed(
            "least squash, e^(-a_k |p|), a = (1, 3, 8), R = 30",
            DISK_SQUASH_MIN,
            rates(falloff, 20.0),
            30.0,
            None,
            // The squashed disk holds the disk of radius 30 (S only shortens the tilt's
            // direction), beyond which the integrand is below e^-30.
            falloff.map(|a| exp_disk_integral(a as f64, 30.0)),
            move |p, _| falloff.map(|a| (-a * p[0].hypot(p[1])).exp()),
        ),
        squashed(
            "squash 0.5, e^(-a_k q) inside the circle q < 2, q from 1.5 away, a = (0.3, 0.6, 1)",
            0.5,
            rates(soft, 20.0),
            8.0,
            Some(([1.5, 0.0], 2.0)),
            soft.map(|a| exp_disk_integral(a as f64, 2.0)),
            move |p, _| {
                let q = (p[0] - 1.5).hypot(p[1]);
                soft.map(|a| if q < 2.0 { (-a * q).exp() } else { 0.0 })
            },
        ),
    ]
}

/// A case of the squashed sampler (METHOD.md section 5): the disk samples the unsquashed
/// coordinates `q` of the plane (radius `radius / c`, inside the circle that holds the plane's
/// bounding circle `(centre, radius)`, angle 0 towards that circle's centre), the plane point is
/// `p = S q` and the weight `c` times the disk's, for the squash `c = factor` along the angle
/// 0.7. `g(p, S)` is the integrand over the plane.
fn squashed(
    name: &'static str,
    factor: f32,
    sigma: [f32; 4],
    radius: f32,
    circle: Option<([f32; 2], f32)>,
    truth: [f64; 3],
    g: impl Fn([f32; 2], &Squash) -> [f32; 3] + 'static,
) -> Case {
    let squash = Squash {
        tilt: [0.7f32.cos(), 0.7f32.sin()],
        factor,
    };
    let (bound, angle) = match circle {
        None => (Bound::NONE, 0.0),
        Some((centre, r)) => {
            let (c, b) = squash.bound(centre, r);
            (
                Bound {
                    offset: c[0].hypot(c[1]),
                    radius: b,
                },
                c[1].atan2(c[0]),
            )
        }
    };
    Case {
        name,
        disk: Disk::new(sigma, EQUAL_MIX, radius / squash.factor, bound),
        truth,
        f: Box::new(move |r, phi| {
            let p = squash.apply([r * (phi + angle).cos(), r * (phi + angle).sin()]);
            g(p, &squash).map(|v| v * squash.factor)
        }),
    }
}

/// The bounding circle of the off-centre cases: radius 2, its centre 1.5 from the disk's along
/// the angle 0.
const OFF_CENTRE: Bound = Bound {
    offset: 1.5,
    radius: 2.0,
};

/// The distance `q` of the disk point `(r, phi)` from [`OFF_CENTRE`]'s centre.
fn off_centre(r: f32, phi: f32) -> f32 {
    (r * phi.cos() - OFF_CENTRE.offset).hypot(r * phi.sin())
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
        let offset = FrameOffset::random(&mut rng, pattern.len(), n);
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

/// Per-frame relative RMS per channel of one case with the pattern `kind` (M = 1000, N = 32).
fn relative_rms(case: &Case, kind: PatternKind) -> [f64; 3] {
    let pattern = disk_pattern(kind, 1000, 11);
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
    let single = relative_rms(
        &Case {
            name: "single pdf",
            disk: Disk::new([sigma[0]; 4], EQUAL_MIX, radius, Bound::NONE),
            truth,
            f: Box::new(profile),
        },
        PatternKind::default(),
    );
    let mixture = relative_rms(
        &Case {
            name: "mixture",
            disk: Disk::new(rates(sigma, 1.0), EQUAL_MIX, radius, Bound::NONE),
            truth,
            f: Box::new(profile),
        },
        PatternKind::default(),
    );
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

/// The bound against none on an integrand that vanishes outside a circle of radius 2 whose
/// centre lies 1.5 from the disk's, inside a disk of radius 8: without the bound most samples
/// fall where the integrand is 0, with it none does, so the variance must fall by half or more
/// in every channel. (The sharpest channel, `e^(-8 q)`, is a spot that few samples hit; there the
/// gain is the density's at the spot, about 3: 1.4 from the radius truncated at 3.5 instead of 8
/// and 2.15 from the arc, `2 theta(1.5) = 2.92` instead of `2 pi`.)
#[test]
fn bound_lowers_the_noise_of_an_integrand_inside_it() {
    let falloff = [1.0f32, 3.0, 8.0];
    let truth = falloff.map(|a| exp_disk_integral(a as f64, 2.0));
    let inside = move |r: f32, phi: f32| {
        let q = off_centre(r, phi);
        falloff.map(|a| if q < 2.0 { (-a * q).exp() } else { 0.0 })
    };
    let whole = relative_rms(
        &Case {
            name: "no bound",
            disk: Disk::new(rates([0.3; 3], 1.0), EQUAL_MIX, 8.0, Bound::NONE),
            truth,
            f: Box::new(inside),
        },
        PatternKind::default(),
    );
    let bounded = relative_rms(
        &Case {
            name: "bound",
            disk: Disk::new(rates([0.3; 3], 1.0), EQUAL_MIX, 8.0, OFF_CENTRE),
            truth,
            f: Box::new(inside),
        },
        PatternKind::default(),
    );
    println!(
        "off-centre circle, relative RMS (r, g, b): no bound {whole:.4?}, bound {bounded:.4?}"
    );
    for c in 0..3 {
        assert!(
            bounded[c] < 0.5f64.sqrt() * whole[c],
            "channel {c}: bound {} against none {}",
            bounded[c],
            whole[c]
        );
    }
}
