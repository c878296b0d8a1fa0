//! Monte Carlo photon simulation in a semi-infinite homogeneous medium: the independent ground
//! truth the dipoles are compared with (METHOD.md section 4, last paragraph).
//!
//! Geometry: the medium fills `z < 0` below a flat boundary of relative index `eta`, normal +z.
//! A collimated beam arrives at the origin from the direction `w_i = (-sin theta, 0, cos theta)`
//! (the light is on the -x side), refracts in, and each photon random-walks with exponential free
//! paths of extinction `sigma_t = sigma_a + sigma_s`, Henyey-Greenstein scattering of asymmetry
//! `g`, and its weight multiplied by the single-scattering albedo at every event. A photon that
//! reaches the boundary from inside is split by the exact Fresnel reflectance: the transmitted
//! part `weight * (1 - F)` is scored where it crosses, the reflected part continues.
//!
//! What the bins measure (the estimator): photons start with weight 1 *after* entering, so the
//! entry factor `T(eta, w_i)` is divided out, as it is in `S_d`. The scored weight per unit area
//! is the radiant exitance `M(x_o)` per unit entered flux, i.e. `Integral over the outgoing
//! hemisphere of S(x_i, w_i; x_o, w_o) / T(eta, w_i) cos(theta_o) dw_o`. For a model of the form
//! `S = T(eta, w_i) S_d T(eta, w_o)` that integral is `S_d * H` with
//! `H = Integral T(eta, w_o) cos(theta_o) dw_o` ([`hemispherical_transmittance`], exact
//! quadrature). So `S_d^MC = (sum of scored weights in a bin) / (photons * bin area * H)`, an
//! angle-averaged (cosine-weighted) `S_d` that is compared with the model's `S_d` averaged over the
//! same bin area. Bins are annular sectors of half-angle `sector` around +x (forward, away from the
//! light) and -x (backward, towards the light). The answer includes every scattering order
//! (single scattering too), which is what a real material does.

use super::{MaterialRaw, hemispherical_transmittance};
use crate::rng::Xoshiro256StarStar;
use glam::Vec3;
use lucent_formats::material::Medium;

/// One colour channel of a medium and the experiment to run on it.
#[derive(Debug, Clone)]
pub struct McSetup {
    pub sigma_a: f64,
    pub sigma_s: f64,
    pub g: f64,
    pub eta: f64,
    /// Angle of incidence of the beam from the normal, in degrees.
    pub incidence_deg: f64,
    pub photons: u64,
    pub seed: u64,
    /// Radial bin edges (length unit of the coefficients), increasing.
    pub edges: Vec<f64>,
    /// Half-angle of the forward and backward sectors, radians.
    pub sector: f64,
}

/// Binned `S_d` estimates with standard errors (from the spread of independent batches).
#[derive(Debug, Clone)]
pub struct McResult {
    pub forward: Vec<f64>,
    pub forward_err: Vec<f64>,
    pub backward: Vec<f64>,
    pub backward_err: Vec<f64>,
    /// Photons simulated and scattering events taken (for reporting the cost).
    pub photons: u64,
    pub events: u64,
    /// Everything that left the medium anywhere, per entered photon (1 without absorption).
    pub total_exitant: f64,
    /// The standard error of `total_exitant` (from the spread of the batches).
    pub total_exitant_err: f64,
}

/// Independent batches: results do not depend on the number of threads, and their spread gives
/// the statistical error.
pub const BATCHES: u64 = 64;

/// The most scattering events of one photon. In a medium that absorbs, Russian roulette ends a
/// photon long before (its weight falls as `albedo^n`); without absorption a walk's return to
/// the surface has a heavy-tailed length, and this bound keeps the simulation's time finite
/// for any medium, at the cost of the weight of the rare photons still inside after it.
pub const MAX_PHOTON_EVENTS: u32 = 1 << 20;

/// Exact unpolarised Fresnel reflectance in f64 for light inside the medium hitting the
/// boundary (relative index of the far side to this side `n = 1 / eta`).
fn fresnel_inside(cos_i: f64, eta: f64) -> f64 {
    let n = 1.0 / eta;
    let sin2_t = (1.0 - cos_i * cos_i) / (n * n);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (cos_i - n * cos_t) / (cos_i + n * cos_t);
    let rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// Samples a Henyey-Greenstein direction around `d`.
fn scatter(d: [f64; 3], g: f64, rng: &mut Xoshiro256StarStar) -> [f64; 3] {
    let u = rng.next_f64();
    let cos_t = if g.abs() < 1e-4 {
        2.0 * u - 1.0
    } else {
        let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
        ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
    };
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = 2.0 * std::f64::consts::PI * rng.next_f64();
    let (sp, cp) = phi.sin_cos();
    // Orthonormal basis around d (Duff et al. 2017, branchless).
    let sign = 1f64.copysign(d[2]);
    let a = -1.0 / (sign + d[2]);
    let b = d[0] * d[1] * a;
    let t = [1.0 + sign * d[0] * d[0] * a, sign * b, -sign * d[0]];
    let bt = [b, sign + d[1] * d[1] * a, -d[1]];
    let (x, y) = (sin_t * cp, sin_t * sp);
    std::array::from_fn(|k| x * t[k] + y * bt[k] + cos_t * d[k])
}

/// The random walk of every photon of `setup` (its bins and sector are not used here), in
/// [`BATCHES`] parallel batches, each with its own random stream and scoring state from `init`:
/// `score(state, x, y, w)` is called wherever the weight `w` leaves the medium at `(x, y, 0)`.
/// A photon farther than `r_kill` from the point of incidence, or after [`MAX_PHOTON_EVENTS`]
/// events, is ended. Returns each batch's
/// state and scattering-event count, and the photons per batch. Deterministic for a given seed.
pub fn walk<S: Send>(
    setup: &McSetup,
    r_kill: f64,
    init: &(dyn Fn() -> S + Sync),
    score: &(dyn Fn(&mut S, f64, f64, f64) + Sync),
) -> (Vec<(S, u64)>, u64) {
    let theta = setup.incidence_deg.to_radians();
    // Snell: the refracted ray travels towards +x and down.
    let sin_t = theta.sin() / setup.eta;
    let dir0 = [sin_t, 0.0, -(1.0 - sin_t * sin_t).sqrt()];
    let sigma_t = setup.sigma_a + setup.sigma_s;
    let albedo = setup.sigma_s / sigma_t;
    let per_batch = setup.photons.div_ceil(BATCHES);
    let batches = crate::parallel::map_indices(BATCHES as usize, &|batch| {
        let mut rng = Xoshiro256StarStar::new(setup.seed, batch as u64);
        let mut state = init();
        let mut events = 0u64;
        for _ in 0..per_batch {
            let mut p = [0.0f64; 3];
            let mut d = dir0;
            let mut w = 1.0f64;
            for _ in 0..MAX_PHOTON_EVENTS {
                events += 1;
                let s = -(1.0 - rng.next_f64()).ln() / sigma_t;
                if p[2] + s * d[2] >= 0.0 {
                    // Reaches the boundary: move to it, split by Fresnel, reflect.
                    let t = -p[2] / d[2];
                    p = [p[0] + t * d[0], p[1] + t * d[1], 0.0];
                    let f = fresnel_inside(d[2], setup.eta);
                    score(&mut state, p[0], p[1], w * (1.0 - f));
                    w *= f;
                    d[2] = -d[2];
                } else {
                    p = std::array::from_fn(|k| p[k] + s * d[k]);
                    w *= albedo;
                    d = scatter(d, setup.g, &mut rng);
                }
                // Russian roulette keeps the estimate unbiased while ending faint paths.
                if w < 1e-2 {
                    if rng.next_f64() < 0.1 {
                        w *= 10.0;
                    } else {
                        break;
                    }
                }
                if p[0] * p[0] + p[1] * p[1] + p[2] * p[2] > r_kill * r_kill {
                    break;
                }
            }
        }
        (state, events)
    });
    (batches, per_batch)
}

/// Runs the simulation (in parallel; deterministic for a given seed).
pub fn simulate(setup: &McSetup) -> McResult {
    let nbins = setup.edges.len() - 1;
    let sigma_tr = (3.0 * setup.sigma_a * (setup.sigma_a + setup.sigma_s * (1.0 - setup.g))).sqrt();
    let r_outer = *setup.edges.last().expect("at least one bin edge");
    // Photons this far from the origin return to the bins with negligible weight (the diffusion
    // Green's function falls as exp(-sigma_tr d)); without absorption nothing is killed.
    let r_kill = if sigma_tr > 0.0 {
        r_outer + 12.0 / sigma_tr
    } else {
        f64::INFINITY
    };
    let cos_sector = setup.sector.cos();
    let init = || (vec![0.0; nbins], vec![0.0; nbins], 0.0f64);
    let score = |state: &mut (Vec<f64>, Vec<f64>, f64), x: f64, y: f64, w: f64| {
        let (fwd, bwd, total) = state;
        *total += w;
        let r = (x * x + y * y).sqrt();
        if r < setup.edges[0] || r >= r_outer {
            return;
        }
        let bin = setup.edges.partition_point(|&e| e <= r) - 1;
        let c = x / r;
        if c >= cos_sector {
            fwd[bin] += w;
        } else if -c >= cos_sector {
            bwd[bin] += w;
        }
    };
    let (walked, per_batch) = walk(setup, r_kill, &init, &score);
    let batches: Vec<(Vec<f64>, Vec<f64>, u64, f64)> = walked
        .into_iter()
        .map(|((fwd, bwd, total), events)| (fwd, bwd, events, total))
        .collect();
    let h = hemispherical_transmittance(setup.eta as f32);
    let n_batch = per_batch as f64;
    let area = |k: usize| setup.sector * (setup.edges[k + 1].powi(2) - setup.edges[k].powi(2));
    type Batch = (Vec<f64>, Vec<f64>, u64, f64);
    let stats = |pick: &dyn Fn(&Batch) -> &Vec<f64>| {
        let mut mean = vec![0.0; nbins];
        let mut err = vec![0.0; nbins];
        for k in 0..nbins {
            let scale = 1.0 / (n_batch * area(k) * h);
            let vals: Vec<f64> = batches.iter().map(|b| pick(b)[k] * scale).collect();
            let m = vals.iter().sum::<f64>() / BATCHES as f64;
            let var = vals.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (BATCHES as f64 - 1.0);
            mean[k] = m;
            err[k] = (var / BATCHES as f64).sqrt();
        }
        (mean, err)
    };
    let totals: Vec<f64> = batches.iter().map(|b| b.3 / n_batch).collect();
    let (forward, forward_err) = stats(&|b| &b.0);
    let (backward, backward_err) = stats(&|b| &b.1);
    McResult {
        forward,
        forward_err,
        backward,
        backward_err,
        photons: per_batch * BATCHES,
        events: batches.iter().map(|b| b.2).sum(),
        total_exitant: totals.iter().sum::<f64>() / BATCHES as f64,
        total_exitant_err: {
            let m = totals.iter().sum::<f64>() / BATCHES as f64;
            let var = totals.iter().map(|t| (t - m).powi(2)).sum::<f64>() / (BATCHES as f64 - 1.0);
            (var / BATCHES as f64).sqrt()
        },
    }
}

/// A model's `S_d` (one channel) averaged over the same annular sector as an MC bin, by a
/// midpoint rule in (r, phi) weighted by r. `forward` picks the sector around +x.
pub fn model_bin_average(
    f: &dyn Fn(Vec3) -> f32,
    r0: f64,
    r1: f64,
    sector: f64,
    forward: bool,
) -> f64 {
    let (nr, nphi) = (24, 24);
    let centre = if forward { 0.0 } else { std::f64::consts::PI };
    let mut sum = 0.0;
    let mut wsum = 0.0;
    for i in 0..nr {
        let r = r0 + (r1 - r0) * (i as f64 + 0.5) / nr as f64;
        for j in 0..nphi {
            let phi = centre - sector + 2.0 * sector * (j as f64 + 0.5) / nphi as f64;
            let p = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, 0.0);
            sum += f(p) as f64 * r;
            wsum += r;
        }
    }
    sum / wsum
}

/// Model predictions for every bin of `setup`, channel `c` of `m`, for the directional dipole
/// (light from `w_i` in the x-z plane, flat surface, normal +z) and the standard dipole:
/// `(directional forward, directional backward, standard forward, standard backward)`.
pub fn model_bins(m: &MaterialRaw, c: usize, setup: &McSetup) -> [Vec<f64>; 4] {
    let theta = setup.incidence_deg.to_radians() as f32;
    let wi = Vec3::new(-theta.sin(), 0.0, theta.cos());
    let n = Vec3::Z;
    let dd = |p: Vec3| super::sd_directional(m, Vec3::ZERO, n, wi, p, n)[c];
    let sd = |p: Vec3| super::sd_standard(m, Vec3::ZERO, p)[c];
    let bins = |f: &dyn Fn(Vec3) -> f32, forward: bool| -> Vec<f64> {
        setup
            .edges
            .windows(2)
            .map(|e| model_bin_average(f, e[0], e[1], setup.sector, forward))
            .collect()
    };
    [
        bins(&dd, true),
        bins(&dd, false),
        bins(&sd, true),
        bins(&sd, false),
    ]
}

/// Root-mean-square relative error of `model` against `truth` over both sides.
pub fn rms_relative_error(model: &[f64], truth: &[f64]) -> f64 {
    let n = model.len() as f64;
    (model
        .iter()
        .zip(truth)
        .map(|(m, t)| ((m - t) / t).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// Bin edges of the comparison, in scattering ranges `1 / sigma_tr`.
pub const RANGE_EDGES: [f64; 9] = [0.5, 0.75, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0];
/// Half-angle of the forward and backward sectors of the comparison.
pub const SECTOR_DEG: f64 = 30.0;

/// The comparison of both models with the simulation for one colour channel.
#[derive(Debug, Clone)]
pub struct ChannelComparison {
    pub channel: usize,
    /// Bin edges in the medium's length unit.
    pub edges: Vec<f64>,
    pub mc: McResult,
    /// Bin averages of `S_d`: `[forward, backward]`.
    pub directional: [Vec<f64>; 2],
    pub standard: [Vec<f64>; 2],
    pub rms_directional: f64,
    pub rms_standard: f64,
}

/// The comparison over the three channels, with RMS relative errors pooled over all bins.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub channels: Vec<ChannelComparison>,
    pub rms_directional: f64,
    pub rms_standard: f64,
}

/// Simulates every channel of `medium` at `incidence_deg` with `photons` photons each and
/// compares both dipoles over 0.5 to 5 scattering ranges on both sides of the point of
/// incidence. Fails for a channel without absorption (no scattering range to bin by).
/// `progress` is called with the number of channels done.
pub fn compare(
    medium: &Medium,
    incidence_deg: f64,
    photons: u64,
    seed: u64,
    progress: &dyn Fn(usize),
) -> Result<Comparison, String> {
    let m = MaterialRaw::new(medium);
    let mut channels = Vec::new();
    let (mut all_truth, mut all_dd, mut all_sd) = (Vec::new(), Vec::new(), Vec::new());
    for c in 0..3 {
        let sigma_tr = m.sigma_tr[c] as f64;
        if sigma_tr <= 0.0 || medium.sigma_s[c] <= 0.0 {
            return Err(format!(
                "channel {c} has sigma_a = {} and sigma_s = {}: the Monte Carlo comparison needs \
                 absorption and scattering in every channel",
                medium.sigma_a[c], medium.sigma_s[c]
            ));
        }
        let setup = McSetup {
            sigma_a: medium.sigma_a[c] as f64,
            sigma_s: medium.sigma_s[c] as f64,
            g: medium.g[c] as f64,
            eta: medium.eta as f64,
            incidence_deg,
            photons,
            seed: seed.wrapping_add(c as u64 * 1_000_003),
            edges: RANGE_EDGES.iter().map(|e| e / sigma_tr).collect(),
            sector: SECTOR_DEG.to_radians(),
        };
        let mc = simulate(&setup);
        let [df, db, sf, sb] = model_bins(&m, c, &setup);
        let truth: Vec<f64> = mc.forward.iter().chain(&mc.backward).copied().collect();
        let dd: Vec<f64> = df.iter().chain(&db).copied().collect();
        let sd: Vec<f64> = sf.iter().chain(&sb).copied().collect();
        let rms_directional = rms_relative_error(&dd, &truth);
        let rms_standard = rms_relative_error(&sd, &truth);
        all_truth.extend(truth);
        all_dd.extend(dd);
        all_sd.extend(sd);
        channels.push(ChannelComparison {
            channel: c,
            edges: setup.edges,
            mc,
            directional: [df, db],
            standard: [sf, sb],
            rms_directional,
            rms_standard,
        });
        progress(c + 1);
    }
    Ok(Comparison {
        channels,
        rms_directional: rms_relative_error(&all_dd, &all_truth),
        rms_standard: rms_relative_error(&all_sd, &all_truth),
    })
}

/// [`compare`] for a named preset.
pub fn compare_preset(
    name: &str,
    incidence_deg: f64,
    photons: u64,
    seed: u64,
) -> Result<Comparison, String> {
    let p = lucent_formats::material::preset(name).ok_or_else(|| {
        format!(
            "unknown preset \"{name}\"; known presets: {}",
            lucent_formats::material::preset_names()
        )
    })?;
    compare(&p.medium, incidence_deg, photons, seed, &|_| {})
}
