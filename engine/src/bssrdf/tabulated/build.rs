//! Filling the table: one photon simulation ([`crate::bssrdf::montecarlo::walk`]) per node of
//! (eta, g, albedo, cos theta_i), scored into the slice's (radius, azimuth) bins, then scaled so
//! that the plane integral of the slice's interpolant is the simulated total exitant fraction over
//! `H(eta)` (the module header's convention).

use super::{Node, Table};
use crate::bssrdf::hemispherical_transmittance;
use crate::bssrdf::montecarlo::{self, McSetup};

/// What to tabulate.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildOptions {
    pub etas: Vec<f32>,
    /// Henyey-Greenstein asymmetry nodes, increasing from 0, below 1.
    pub g: Vec<f32>,
    /// The first albedo node simulated at the nodes `g > 0`; the albedos above it read the
    /// `g = 0` slices ([`Table::g_first_s`]).
    pub g_first_s: usize,
    /// Albedo nodes `s = sqrt(1 - alpha')`, increasing, in (0, 1).
    pub s: Vec<f32>,
    /// `cos theta_i` nodes, increasing, in (0, 1].
    pub cos_i: Vec<f32>,
    pub radial: usize,
    pub azimuth: usize,
    pub photons: u64,
    pub seed: u64,
}

impl BuildOptions {
    /// The shipped table's axes: eta 1 to 1.6 (index-matched, the presets' 1.3 and marble's 1.5
    /// are nodes); albedo nodes from `alpha' = 1e-4` (`s = 0.99995`, beer's and merlot's red;
    /// below it the table reads the single-scattering limit `S_d` proportional to `alpha'`) to
    /// `alpha' = 0.999975` (`s = 0.005`, beyond cream's red), spaced about 1.45 times in `s`
    /// towards albedo 1 where the profile widens fastest; `theta_i` from 0 to 84 deg. The
    /// asymmetry `g` from 0 to 0.984 (beer's 0.982), `1 - g` halving from node to node (what
    /// changes with `g` is the forward peak's reach, about `1 / (1 - g)` scattering lengths),
    /// simulated for the albedos up to `alpha' = 0.96` (`s = 0.2`; above it the similarity
    /// relation holds, [`Table::g_first_s`]).
    pub fn shipped(photons: u64) -> BuildOptions {
        BuildOptions {
            etas: vec![1.0, 1.15, 1.3, 1.4, 1.5, 1.6],
            g: vec![0.0, 0.5, 0.75, 0.875, 0.9375, 0.96875, 0.984375],
            g_first_s: 11,
            s: vec![
                0.005, 0.007, 0.01, 0.014, 0.02, 0.03, 0.045, 0.065, 0.09, 0.12, 0.16, 0.2, 0.26,
                0.33, 0.41, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.995, 0.999, 0.99995,
            ],
            cos_i: vec![0.1, 0.3, 0.55, 0.8, 1.0],
            radial: 40,
            azimuth: 8,
            photons,
            seed: 1,
        }
    }
}

/// The albedo nodes from this `s` (`alpha' <= 0.19`) simulate [`LOW_ALBEDO_PHOTONS`] times the
/// photons of a slice: there a photon's walk is a few events long, and the light that comes back
/// is a rare event (forward scattering at low albedo: beer, merlot return under 1e-4 of it), so
/// the extra photons cost little time and remove most of the noise.
const LOW_ALBEDO_S: f32 = 0.9;
/// How many times the photons of a slice the low-albedo slices simulate.
const LOW_ALBEDO_PHOTONS: u64 = 10;

/// Photons simulated for a slice at albedo node `s` when a slice has `photons`.
pub fn slice_photons(photons: u64, s: f32) -> u64 {
    if s >= LOW_ALBEDO_S {
        photons * LOW_ALBEDO_PHOTONS
    } else {
        photons
    }
}

/// Origin of the radial log coordinate, in mean free paths.
const INNER_MFP: f32 = 0.01;
/// The radial grid ends `OUTER_MFP` mean free paths plus `OUTER_RANGES` scattering ranges from
/// the point of incidence: the profile falls as `exp(-sigma_tr r)`, so what lies beyond is below
/// 1e-7 of the total.
const OUTER_MFP: f32 = 2.0;
const OUTER_RANGES: f32 = 16.0;

/// Simulates every slice (`progress(done, total)` after each) and returns the table; the same
/// options give the same bytes (each slice's random streams follow from the seed and its node).
pub fn build(opts: &BuildOptions, progress: &dyn Fn(usize, usize)) -> Table {
    let mut table = Table {
        etas: opts.etas.clone(),
        g: opts.g.clone(),
        g_first_s: opts.g_first_s,
        s: opts.s.clone(),
        cos_i: opts.cos_i.clone(),
        radial: opts.radial,
        azimuth: opts.azimuth,
        inner: INNER_MFP,
        outer_mfp: OUTER_MFP,
        outer_ranges: OUTER_RANGES,
        photons: opts.photons,
        values: Vec::new(),
        anisotropic: Vec::new(),
    };
    let nodes = table.nodes();
    let total = nodes.len();
    for (done, node) in nodes.into_iter().enumerate() {
        let slice = simulate_slice(&table, opts, node);
        if node.g == 0 {
            table.values.extend(slice);
        } else {
            table.anisotropic.extend(slice);
        }
        progress(done + 1, total);
    }
    table
}

/// The radial bin edges of albedo node `s` (mean free paths): 0, then log-spaced.
fn edges(table: &Table, s: f32) -> Vec<f64> {
    let (inner, outer) = (table.inner as f64, table.outer(s) as f64);
    let mut edges = vec![0.0];
    edges.extend(
        (1..=table.radial).map(|k| inner * (outer / inner).powf(k as f64 / table.radial as f64)),
    );
    edges
}

/// The slice of `node` of `opts` on the radial grid of `table`: bin averages of `S_d` from
/// [`slice_photons`] photons, normalised (module header). In reduced mean free paths
/// (`sigma_t' = 1`): `sigma_a = 1 - alpha'`, `sigma_s = alpha' / (1 - g)`.
pub fn simulate_slice(table: &Table, opts: &BuildOptions, node: Node) -> Vec<f32> {
    let Node {
        eta: e,
        g,
        s: a,
        cos_i: c,
    } = node;
    let (eta, s, cos_i) = (opts.etas[e], opts.s[a], opts.cos_i[c]);
    let photons = slice_photons(opts.photons, s);
    let g = opts.g[g] as f64;
    // The g = 0 slices keep the streams they had before the table had a g axis.
    let seed = opts
        .seed
        .wrapping_mul(1_000_003)
        .wrapping_add(((e * 1000 + a) * 1000 + c) as u64 + node.g as u64 * 1_000_000_000);
    let (nr, np) = (table.radial, table.azimuth);
    let alpha = 1.0 - (s as f64).powi(2);
    let edges = edges(table, s);
    let outer = edges[nr];
    let setup = McSetup {
        sigma_a: 1.0 - alpha,
        sigma_s: alpha / (1.0 - g),
        g,
        eta: eta as f64,
        incidence_deg: (cos_i as f64).clamp(-1.0, 1.0).acos().to_degrees(),
        photons,
        seed,
        edges: edges.clone(),
        sector: std::f64::consts::PI,
    };
    let sigma_tr = 3f64.sqrt() * s as f64;
    let init = || (vec![0.0f64; nr * np], 0.0f64);
    let score = |state: &mut (Vec<f64>, f64), x: f64, y: f64, w: f64| {
        state.1 += w;
        let r = (x * x + y * y).sqrt();
        if r >= outer {
            return;
        }
        let k = edges.partition_point(|&e| e <= r) - 1;
        let phi = y.abs().atan2(x);
        let j = ((phi / std::f64::consts::PI * np as f64) as usize).min(np - 1);
        state.0[k * np + j] += w;
    };
    let (batches, per_batch) = montecarlo::walk(&setup, outer + 4.0 / sigma_tr, &init, &score);
    let n = (per_batch * montecarlo::BATCHES) as f64;
    let mut sums = vec![0.0f64; nr * np];
    let mut exitant = 0.0;
    for ((bins, out), _) in &batches {
        for (sum, b) in sums.iter_mut().zip(bins) {
            *sum += b;
        }
        exitant += out;
    }
    exitant /= n;
    let h = hemispherical_transmittance(eta);
    // Each azimuth bin stands for the sectors at +phi and -phi: area (pi / np)(r1^2 - r0^2).
    let mut values: Vec<f64> = (0..nr * np)
        .map(|i| {
            let k = i / np;
            let area = std::f64::consts::PI / np as f64 * (edges[k + 1].powi(2) - edges[k].powi(2));
            sums[i] / (n * area * h)
        })
        .collect();
    if cos_i >= 1.0 {
        // At normal incidence there is no preferred azimuth: the bins of a ring are one estimate.
        for ring in values.chunks_mut(np) {
            let mean = ring.iter().sum::<f64>() / np as f64;
            ring.fill(mean);
        }
    }
    let slice: Vec<f32> = values.iter().map(|&v| (v / alpha) as f32).collect();
    let integral = alpha * slice_plane_integral(table, s, &slice);
    let scale = if integral > 0.0 {
        exitant / h / integral
    } else {
        0.0
    };
    slice.iter().map(|&v| (v as f64 * scale) as f32).collect()
}

/// `Integral over the plane dA` of one slice's interpolant ([`Table::slice_value`]), in
/// squared mean free paths: midpoint rule in (log r, phi), eight steps per bin in each, plus the
/// disk inside the first centre where the interpolant is constant in r.
pub fn slice_plane_integral(table: &Table, s: f32, slice: &[f32]) -> f64 {
    let (inner, outer) = (table.inner as f64, table.outer(s) as f64);
    let log_span = (outer / inner).ln();
    let steps_r = table.radial * 8;
    let steps_phi = table.azimuth * 8;
    let dphi = std::f64::consts::PI / steps_phi as f64;
    let ring = |u: f64| -> f64 {
        (0..steps_phi)
            .map(|j| table.slice_value(slice, u as f32, ((j as f64 + 0.5) * dphi) as f32) as f64)
            .sum::<f64>()
            * dphi
            * 2.0
    };
    // Inside the first bin centre (u < 0.5) the value does not depend on r.
    let r_half = inner * (0.5 / table.radial as f64 * log_span).exp();
    let mut sum = 0.5 * r_half * r_half * ring(0.25);
    let du = (table.radial as f64 - 0.5) / steps_r as f64;
    for i in 0..steps_r {
        let u = 0.5 + (i as f64 + 0.5) * du;
        let r = inner * (u / table.radial as f64 * log_span).exp();
        // dA = r dr dphi, dr = r (log_span / radial) du.
        sum += ring(u) * r * r * log_span / table.radial as f64 * du;
    }
    sum
}
