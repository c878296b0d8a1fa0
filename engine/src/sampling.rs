//! Precomputed disk sample patterns for the radiance-accumulation pass and the CPU twin of its
//! disk sampler (METHOD.md section 5).
//!
//! The pass integrates `T S_d` over a disk of radius `R` around the light-map projection of each
//! radiance-map texel, with N samples per texel per light per frame. Instead of drawing fresh
//! random numbers on the GPU, a pattern of M points is computed once here and uploaded.
//!
//! # The form the shader consumes
//!
//! [`disk_pattern`] returns M points `(u1, u2)` in `[0, 1)^2`, the *unwarped* sample space. For
//! texel `t` in frame `f` the shader:
//!
//! 1. takes N consecutive points `pattern[(start + j) % M]`, `j = 0..N`, with `start` any integer
//!    (for example hashed from `t` and `f`);
//! 2. shifts them toroidally by a random `(d1, d2)` in `[0, 1)^2` hashed from `t` and `f`:
//!    `u = fract(p + d)` (a Cranley-Patterson rotation; `d2` is the classic rotation of the disk,
//!    `d1` makes the radii random too, which is what makes the estimator unbiased for any pattern:
//!    every shifted point is uniform in `[0, 1)^2`);
//! 3. warps each point with [`Disk::warp`]: the angle from `u2`, the radius from the
//!    inverse at `u1` of the CDF of a mixture of exponential pdfs (the three channels' ranges,
//!    weighted by their share of the luminance, and the near field), truncated where the
//!    object's bounding sphere ends (see [`Disk`]);
//!    the weight is the inverse of the area density, and the estimate is
//!    `sum weight * f(r, phi) / N`.
//!
//! [`estimate`] is the CPU twin of those three steps; the measurements and tests use it, and
//! `tests/tests/sampling.rs` compares [`Disk::warp`] with the WGSL sampler.
//!
//! # Patterns
//!
//! - [`PatternKind::Random`]: independent uniform points.
//! - [`PatternKind::Halton`]: the 2-D Halton sequence (bases 2 and 3); consecutive runs of it are
//!   well spread, which is what step 1 uses.
//! - [`PatternKind::BlueNoise`]: points relaxed with Lloyd's algorithm on the torus `[0, 1)^2`
//!   (so the toroidal shift keeps their spacing), with exact Voronoi cells from spade's Delaunay
//!   triangulation. Uniform spacing in the unwarped square is spacing under the exponential
//!   density on the disk, because the warp carries the uniform measure to that density. Each
//!   coordinate is then snapped to the centre of its rank's stratum (even 1-D projections), and
//!   the points are ordered so that runs of consecutive ones are spread: position `p` takes the
//!   nearest not yet placed point to the `p`-th Halton point.
//!
//! # Which is the default (measured)
//!
//! Per-frame mean squared error of [`estimate`] against the closed-form integral, relative to
//! plain random points, over 6000 random frame offsets (`cargo test --workspace --test
//! sampling -- --nocapture`), for the standard dipole `R_d` (potato, three channels, the
//! channel mixture) / `e^(-2 sigma r)` / `e^(-sigma r) (1 + 0.9 cos phi)`, relative errors
//! summed over the channels. The estimator is unbiased, so this is its variance. Plain random
//! points at M = 1000, N = 32 give 11.6 / 8.0 / 21.8 % RMS error per frame and channel:
//!
//! | M, N | Halton | blue noise |
//! |---|---|---|
//! | 1000, 32 (thesis defaults) | 0.001 / 0.002 / 0.18 | 0.020 / 0.022 / 0.24 |
//! | 1000, 8 | 0.030 / 0.035 / 0.43 | 0.057 / 0.061 / 0.45 |
//! | 32, 32 (whole pattern per frame) | 0.002 / 0.002 / 0.29 | < 0.001 / < 0.001 / 0.18 |
//!
//! Windows of N out of a larger M are what the settings ask for (`disk_points` M = 1000,
//! `samples` N = 32), and there Halton wins, so it is the default. A pass that uses the whole
//! pattern every frame (M = N) does better with [`PatternKind::BlueNoise`].

use crate::rng::{SplitMix64, radical_inverse};
use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};
use std::f64::consts::PI;

/// How the M disk points are placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PatternKind {
    /// Independent uniform points (the baseline).
    Random,
    /// The Halton sequence in bases 2 and 3 (the seed does not change it).
    Halton,
    /// Lloyd-relaxed points on the torus, ordered for windows (see the module header).
    BlueNoise,
}

impl Default for PatternKind {
    /// The pattern with the lowest measured per-frame variance for windows of N out of M points
    /// (module header).
    fn default() -> Self {
        PatternKind::Halton
    }
}

impl PatternKind {
    pub const ALL: [PatternKind; 3] = [
        PatternKind::Random,
        PatternKind::Halton,
        PatternKind::BlueNoise,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PatternKind::Random => "random",
            PatternKind::Halton => "halton",
            PatternKind::BlueNoise => "blue-noise",
        }
    }
}

/// Lloyd iterations of the blue-noise pattern; the spacing stops improving visibly after ~30.
const LLOYD_ITERATIONS: usize = 40;

/// M points `(u1, u2)` in `[0, 1)^2` (see the module header for how the shader uses them).
/// `m = 0` gives an empty pattern.
pub fn disk_pattern(kind: PatternKind, m: usize, seed: u64) -> Vec<[f32; 2]> {
    let points: Vec<[f64; 2]> = match kind {
        PatternKind::Random => {
            let mut rng = SplitMix64::new(seed);
            (0..m).map(|_| [rng.next_f64(), rng.next_f64()]).collect()
        }
        PatternKind::Halton => (1..=m as u64)
            .map(|i| [radical_inverse(i, 2), radical_inverse(i, 3)])
            .collect(),
        PatternKind::BlueNoise => {
            let mut rng = SplitMix64::new(seed);
            let mut p: Vec<[f64; 2]> = (0..m).map(|_| [rng.next_f64(), rng.next_f64()]).collect();
            for _ in 0..LLOYD_ITERATIONS {
                p = lloyd_step_torus(&p);
            }
            order_for_windows(stratify_projections(p))
        }
    };
    points
        .into_iter()
        .map(|[a, b]| [to_unit_f32(a), to_unit_f32(b)])
        .collect()
}

/// Rounds to f32 while staying in `[0, 1)` (a value just below 1 would round to 1.0).
fn to_unit_f32(x: f64) -> f32 {
    let v = x.rem_euclid(1.0) as f32;
    if v >= 1.0 { 0.0 } else { v }
}

/// A site of the periodic triangulation (an original point or one of its translated copies).
struct Site {
    p: Point2<f64>,
}

impl HasPosition for Site {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.p
    }
}

/// One Lloyd step on the unit torus: every point moves to the centroid of its Voronoi cell.
/// The torus is made by surrounding the points with their 8 translated copies; the cells of the
/// originals (inserted first, so vertex `i` is point `i`) are then bounded and exact.
fn lloyd_step_torus(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    if points.len() < 3 {
        return points.to_vec();
    }
    let mut sites = Vec::with_capacity(points.len() * 9);
    for (dx, dy) in std::iter::once((0.0, 0.0)).chain(
        [-1.0, 0.0, 1.0]
            .into_iter()
            .flat_map(|dx| [-1.0, 0.0, 1.0].map(|dy| (dx, dy)))
            .filter(|&d| d != (0.0, 0.0)),
    ) {
        sites.extend(points.iter().map(|[x, y]| Site {
            p: Point2::new(x + dx, y + dy),
        }));
    }
    let dt =
        DelaunayTriangulation::<Site>::bulk_load_stable(sites).expect("pattern points are finite");
    if dt.num_vertices() != points.len() * 9 {
        // Coincident points were merged, so indices no longer match: leave the set unchanged
        // (random f64 points coincide with probability zero).
        return points.to_vec();
    }
    dt.vertices()
        .take(points.len())
        .map(|v| {
            let corners: Vec<Point2<f64>> = v
                .as_voronoi_face()
                .adjacent_edges()
                .filter_map(|e| e.from().position())
                .collect();
            let c = polygon_centroid(&corners).unwrap_or(v.position());
            [c.x.rem_euclid(1.0), c.y.rem_euclid(1.0)]
        })
        .collect()
}

/// Centroid of a simple polygon (either orientation); `None` if it is degenerate.
fn polygon_centroid(corners: &[Point2<f64>]) -> Option<Point2<f64>> {
    let n = corners.len();
    if n < 3 {
        return None;
    }
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let p = corners[i];
        let q = corners[(i + 1) % n];
        let cross = p.x * q.y - q.x * p.y;
        a += cross;
        cx += (p.x + q.x) * cross;
        cy += (p.y + q.y) * cross;
    }
    if a.abs() < 1e-300 {
        return None;
    }
    Some(Point2::new(cx / (3.0 * a), cy / (3.0 * a)))
}

/// Replaces each coordinate by the centre of its rank's stratum, `(rank + 0.5) / M`: the points
/// keep their 2-D arrangement (they move by less than their spacing) and gain perfectly even 1-D
/// projections, which the mostly radial BSSRDF integrand rewards.
fn stratify_projections(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let m = points.len();
    for axis in [0, 1] {
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&a, &b| points[a][axis].total_cmp(&points[b][axis]));
        for (rank, i) in order.into_iter().enumerate() {
            points[i][axis] = (rank as f64 + 0.5) / m as f64;
        }
    }
    points
}

/// Orders points so that every run of consecutive ones is spread over the square: position `p`
/// takes the not yet placed point nearest (on the torus) to the `p`-th Halton point, so windows
/// inherit the Halton sequence's even spread of consecutive runs while keeping the relaxed
/// spacing of the whole set.
fn order_for_windows(points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let m = points.len();
    let mut placed = vec![false; m];
    let mut out = Vec::with_capacity(m);
    for p in 1..=m as u64 {
        let h = [radical_inverse(p, 2), radical_inverse(p, 3)];
        let (best, _) = points
            .iter()
            .enumerate()
            .filter(|(i, _)| !placed[*i])
            .map(|(i, q)| (i, torus_dist2(h, *q)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("one point is left for each position");
        placed[best] = true;
        out.push(points[best]);
    }
    out
}

fn torus_dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = |x: f64, y: f64| {
        let t = (x - y).abs();
        t.min(1.0 - t)
    };
    d(a[0], b[0]).powi(2) + d(a[1], b[1]).powi(2)
}

/// A warped disk sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskSample {
    /// Distance from the disk centre, in `[0, R')` (the truncated radius, see [`Disk`]).
    pub r: f32,
    /// Angle in radians from the direction of the bounding circle's centre, in `[-pi, pi)`.
    pub phi: f32,
    /// Inverse of the area density at the sample (METHOD.md section 5). Divide by N for the
    /// estimator weight `w_j`.
    pub weight: f32,
}

/// Newton steps of the inverse CDF in [`Disk::warp`] (twin of `DISK_NEWTON_STEPS` in
/// `shaders/wgsl/inc/disk.wgsl`); the tests show the residual at f32 rounding after them.
pub const DISK_NEWTON_STEPS: usize = 7;

/// Components of the disk sampler's radial mixture: one per colour channel, and the near field.
pub const DISK_COMPONENTS: usize = 4;

/// Equal weights of the channels' components, none for the near field.
pub const EQUAL_MIX: [f32; DISK_COMPONENTS] = [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 0.0];

/// The circle on the disk's plane outside which the integrand vanishes (the object's bounding
/// sphere seen along the light, `bounding_circle` in `shaders/wgsl/accumulate.wgsl`): its centre
/// lies `offset` from the disk's centre, at angle 0, and it has radius `radius`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    pub offset: f32,
    pub radius: f32,
}

impl Bound {
    /// No bound: the whole disk.
    pub const NONE: Bound = Bound {
        offset: 0.0,
        radius: f32::MAX,
    };
}

/// The disk sampler of one texel and light (twin of `Disk` in `shaders/wgsl/inc/disk.wgsl`;
/// METHOD.md section 5): a radius `r` from the mixture with weights `w_k` of
/// [`DISK_COMPONENTS`] truncated exponential pdfs `sigma_k e^(-sigma_k r) / c_k` on `[0, R')`,
/// `c_k = 1 - e^(-sigma_k R')`, and an angle uniform on the arc of the circle of radius `r`
/// that lies inside the [`Bound`] (the whole circle where it lies inside).
///
/// Why: `S_d` falls off like `e^(-sigma_tr r)` per channel, so three rates are the channels'
/// `sigma_tr` ([`disk_rates`]): a strongly coloured medium's short-range channels are not left
/// to the widest channel's pdf, and the weights ([`disk_mix`]) give each channel its share of
/// the luminance. Where `x_o` is lit, `S_d` peaks at `x_o` over about a mean free path `z_r`,
/// the fourth rate's range. No light enters the object outside its bounding circle, so the
/// radius is truncated at `R' = min(R, b + B)` and the angle kept inside the circle: no sample
/// is spent where the integrand is 0. Because `dA = r dr dphi`, the area density is
/// `q(r) / (2 theta(r) r)` with `q` the mixture's density and `theta(r)` the arc's half-width,
/// positive wherever the integrand can be, so the estimator stays unbiased whatever weights
/// are chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disk {
    /// The components' rates; each must be positive ([`disk_rates`] clamps them like
    /// `bssrdf::sampling_sigma`).
    pub sigma: [f32; DISK_COMPONENTS],
    /// The components' weights `w_k`.
    pub mix: [f32; DISK_COMPONENTS],
    /// Truncation constants `c_k = 1 - e^(-sigma_k R')`.
    pub c: [f32; DISK_COMPONENTS],
    /// The components' weights over their truncation constants, `w_k / c_k`.
    pub mix_c: [f32; DISK_COMPONENTS],
    /// `R'`, the largest radius.
    pub reach: f32,
    /// The bounding circle's centre's distance `b` from the disk centre and its radius `B`.
    pub offset: f32,
    pub bound: f32,
}

impl Disk {
    /// The sampler of the disk of radius `radius` inside `bound`, with weights `mix`
    /// (non-negative, summing to 1).
    pub fn new(
        sigma: [f32; DISK_COMPONENTS],
        mix: [f32; DISK_COMPONENTS],
        radius: f32,
        bound: Bound,
    ) -> Disk {
        let reach = radius.min(bound.offset + bound.radius);
        let c = sigma.map(|s| 1.0 - (-s * reach).exp());
        Disk {
            sigma,
            mix,
            c,
            mix_c: std::array::from_fn(|k| mix[k] / c[k]),
            reach,
            offset: bound.offset,
            bound: bound.radius,
        }
    }

    /// The half-width `theta(r)` of the arc of the circle of radius `r` inside the bounding
    /// circle: `pi` where the whole circle is inside, else `cos theta = (r^2 + b^2 - B^2) / (2 r b)`.
    fn arc(&self, r: f32) -> f32 {
        if r <= self.bound - self.offset {
            return std::f32::consts::PI;
        }
        let c = (r * r + self.offset * self.offset - self.bound * self.bound)
            / (2.0 * r * self.offset).max(1e-30);
        c.clamp(-1.0, 1.0).acos()
    }

    /// Maps `(u1, u2)` in `[0, 1)^2` to the disk: `r = F^-1(u1)` with
    /// `F(r) = sum_k w_k (1 - e^(-sigma_k r)) / c_k`, solved by Newton steps from a bound below
    /// the root (`F` is concave, so the steps climb monotonically to it), and `phi = theta(r) (2 u2 - 1)`. The radius is
    /// a monotone function of `u1` alone and the angle one of `u2` at a given radius, so the
    /// pattern's stratification carries over whole.
    pub fn warp(&self, u: [f32; 2]) -> DiskSample {
        // Two bounds below the root: the smallest of the weighted components' own inverses
        // F_k^-1(u), where every F_k is at most u, and F_k^-1((u - 1 + w_k) / w_k), where F is
        // at most 1 - w_k + w_k F_k = u (the tighter for u near 1).
        let own: [f32; DISK_COMPONENTS] = std::array::from_fn(|k| {
            if self.mix[k] <= 0.0 {
                3.0e38
            } else {
                -(1.0 - u[0] * self.c[k]).ln() / self.sigma[k]
            }
        });
        let tail: [f32; DISK_COMPONENTS] = std::array::from_fn(|k| {
            let v = ((u[0] - 1.0 + self.mix[k]) / self.mix[k].max(1e-30)).max(0.0);
            -(1.0 - v * self.c[k]).ln() / self.sigma[k]
        });
        let mut r = own
            .into_iter()
            .fold(f32::INFINITY, f32::min)
            .max(tail.into_iter().fold(0.0, f32::max));
        for _ in 0..DISK_NEWTON_STEPS {
            let e = self.sigma.map(|s| (-s * r).exp());
            let cdf: f32 = (0..DISK_COMPONENTS)
                .map(|k| (1.0 - e[k]) * self.mix_c[k])
                .sum();
            let pdf: f32 = (0..DISK_COMPONENTS)
                .map(|k| self.sigma[k] * e[k] * self.mix_c[k])
                .sum();
            r = (r + (u[0] - cdf) / pdf).clamp(0.0, self.reach);
        }
        // Density of the mixture at r.
        let density: f32 = (0..DISK_COMPONENTS)
            .map(|k| self.sigma[k] * (-self.sigma[k] * r).exp() * self.mix_c[k])
            .sum();
        let arc = self.arc(r);
        DiskSample {
            r,
            phi: arc * (2.0 * u[1] - 1.0),
            weight: 2.0 * arc * r / density,
        }
    }
}

/// The rates of the disk sampler's components (twin of `disk_rates` in
/// `shaders/wgsl/inc/bssrdf.wgsl`): each channel's `sigma_tr`, but never below the common
/// sampling sigma, which keeps a channel with `sigma_tr = 0` at a finite range, and the near
/// field's `1 / z_r` (the shortest mean free path), the range over which `S_d` falls from its
/// peak at a lit `x_o`.
pub fn disk_rates(m: &crate::bssrdf::MaterialRaw) -> [f32; DISK_COMPONENTS] {
    let floor = crate::bssrdf::sampling_sigma(m);
    let z_r = m.z_r[0].min(m.z_r[1]).min(m.z_r[2]);
    [
        m.sigma_tr[0].max(floor),
        m.sigma_tr[1].max(floor),
        m.sigma_tr[2].max(floor),
        1.0 / z_r,
    ]
}

/// The smallest weight of a channel's component in [`channel_mix`], so that no channel starves.
pub const DISK_MIX_FLOOR: f32 = 0.1;

/// The near-field component's weight where `x_o` is lit (twin of `DISK_NEAR_FIELD` in
/// `shaders/wgsl/inc/bssrdf.wgsl`; 0 elsewhere: behind the lit surface `S_d` has no peak at
/// `x_o`). Measured (PERFORMANCE.md, "Noise at equal N"): of 0, 0.15, 0.25, 0.35 and 0.45,
/// 0.25 gave the lowest noise on the bunny and none higher on the grapefruit.
pub const DISK_NEAR_FIELD: f32 = 0.25;

/// Rec. 709 luminance weights, the figure the mixture's weights aim at.
const LUMINANCE: [f32; 3] = [0.2126, 0.7152, 0.0722];

/// The channels' weights of the disk sampler's mixture (stored per material in
/// `MaterialRaw::disk_mix`), summing to 1: shared in proportion to each channel's expected share
/// of the luminance, the Rec. 709 weight times the standard dipole's total diffuse reflectance
/// ([`crate::bssrdf::standard_r_total`], Jensen et al. 2001), each channel's part
/// `DISK_MIX_FLOOR + (1 - 3 DISK_MIX_FLOOR) share` so that none falls below the floor.
pub fn channel_mix(alpha_p: [f32; 4], eta: f32) -> [f32; 3] {
    let share: [f32; 3] = std::array::from_fn(|k| {
        let reflectance = crate::bssrdf::standard_r_total(f64::from(alpha_p[k]), f64::from(eta));
        LUMINANCE[k] * reflectance as f32
    });
    let total = share.iter().sum::<f32>().max(1e-30);
    share.map(|x| DISK_MIX_FLOOR + (1.0 - 3.0 * DISK_MIX_FLOOR) * x / total)
}

/// The weights of the disk sampler's components (twin of `disk_mix` in
/// `shaders/wgsl/inc/bssrdf.wgsl`), summing to 1: the near field's [`DISK_NEAR_FIELD`] where
/// `x_o` is `lit`, the rest shared by the channels as the material's [`channel_mix`].
pub fn disk_mix(m: &crate::bssrdf::MaterialRaw, lit: bool) -> [f32; DISK_COMPONENTS] {
    let w = m.disk_mix;
    let near = if lit { DISK_NEAR_FIELD } else { 0.0 };
    [
        w[0] * (1.0 - near),
        w[1] * (1.0 - near),
        w[2] * (1.0 - near),
        near,
    ]
}

/// The per-texel, per-frame choice of step 1 and 2 of the module header.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameOffset {
    /// Index of the first of the N consecutive points.
    pub start: usize,
    /// Toroidal shift added to every point.
    pub shift: [f32; 2],
}

impl FrameOffset {
    /// A uniformly random offset (the shader hashes texel and frame instead).
    pub fn random(rng: &mut SplitMix64, m: usize) -> FrameOffset {
        FrameOffset {
            start: (rng.next_u64() % m.max(1) as u64) as usize,
            shift: [rng.next_f64() as f32, rng.next_f64() as f32],
        }
    }
}

/// One frame's disk estimate of `Integral over the disk f(r, phi) dA` per channel with `n`
/// points of `pattern` (the CPU twin of the accumulation shader's loop). An empty pattern or
/// `n = 0` gives 0.
pub fn estimate(
    pattern: &[[f32; 2]],
    n: usize,
    offset: FrameOffset,
    disk: &Disk,
    f: impl Fn(f32, f32) -> [f32; 3],
) -> [f32; 3] {
    let m = pattern.len();
    if m == 0 || n == 0 {
        return [0.0; 3];
    }
    let mut sum = [0.0f32; 3];
    for j in 0..n {
        let p = pattern[(offset.start + j) % m];
        let u = [
            to_unit_f32((p[0] + offset.shift[0]) as f64),
            to_unit_f32((p[1] + offset.shift[1]) as f64),
        ];
        let s = disk.warp(u);
        let v = f(s.r, s.phi);
        for (acc, x) in sum.iter_mut().zip(v) {
            *acc += s.weight * x;
        }
    }
    sum.map(|x| x / n as f32)
}

/// Closed form of `Integral over the disk of radius R of e^(-a r) dA
/// = 2 pi / a^2 (1 - e^(-a R) (1 + a R))` (integration by parts of `2 pi r e^(-a r)`).
pub fn exp_disk_integral(a: f64, radius: f64) -> f64 {
    2.0 * PI / (a * a) * (1.0 - (-a * radius).exp() * (1.0 + a * radius))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_are_in_the_unit_square_and_sized() {
        for kind in PatternKind::ALL {
            let p = disk_pattern(kind, 200, 7);
            assert_eq!(p.len(), 200, "{kind:?}");
            assert!(
                p.iter().flatten().all(|&v| (0.0..1.0).contains(&v)),
                "{kind:?}"
            );
        }
        assert!(disk_pattern(PatternKind::BlueNoise, 0, 1).is_empty());
        assert_eq!(disk_pattern(PatternKind::BlueNoise, 2, 1).len(), 2);
    }

    /// Lloyd relaxation must spread the points: the smallest toroidal distance between two
    /// points of a relaxed set is far above that of random points (for 256 uniform random points
    /// it is typically ~0.003; an ideal hexagonal packing gives ~0.067).
    #[test]
    fn blue_noise_spreads_points() {
        let min_dist = |p: &[[f32; 2]]| {
            let mut best = f32::MAX;
            for i in 0..p.len() {
                for j in i + 1..p.len() {
                    let d = |a: f32, b: f32| {
                        let t = (a - b).abs();
                        t.min(1.0 - t)
                    };
                    let dx = d(p[i][0], p[j][0]);
                    let dy = d(p[i][1], p[j][1]);
                    best = best.min((dx * dx + dy * dy).sqrt());
                }
            }
            best
        };
        let blue = min_dist(&disk_pattern(PatternKind::BlueNoise, 256, 3));
        let random = min_dist(&disk_pattern(PatternKind::Random, 256, 3));
        assert!(blue > 0.04, "relaxed minimum distance {blue}");
        assert!(blue > 5.0 * random, "relaxed {blue} vs random {random}");
    }

    /// The radial CDF `G(r)` of the sampler from its definition (the mixture of exponentials
    /// with weights `mix`, truncated at `R'`), and the area density `G'(r) / (2 theta r)` by a
    /// central difference, with the arc's half-width `theta` from the law of cosines;
    /// independent of `warp`'s weight formula.
    fn radial(
        sigma: [f32; DISK_COMPONENTS],
        mix: [f32; DISK_COMPONENTS],
        truncated: f32,
        bound: Bound,
        r: f64,
    ) -> (f64, f64) {
        let truncated = f64::from(truncated);
        let cdf = |r: f64| -> f64 {
            (0..DISK_COMPONENTS)
                .map(|k| {
                    let s = f64::from(sigma[k]);
                    f64::from(mix[k]) * (1.0 - (-s * r).exp()) / (1.0 - (-s * truncated).exp())
                })
                .sum()
        };
        let (b, big) = (f64::from(bound.offset), f64::from(bound.radius));
        let theta = if r + b <= big {
            std::f64::consts::PI
        } else {
            ((r * r + b * b - big * big) / (2.0 * r * b)).acos()
        };
        let h = 1e-6 * truncated;
        let density = (cdf(r + h) - cdf(r - h)) / (2.0 * h) / (2.0 * theta * r);
        (cdf(r), density)
    }

    #[test]
    fn warp_inverts_the_radial_cdf_and_weights_by_its_density() {
        let radius = 3.0;
        // Grey, coloured, and rate ratios of 12 to 300 (ketchup's channels differ by about 12),
        // with a near field 4 to 40 times shorter than the shortest channel; equal and uneven
        // weights (down to the floor), with and without the near field; no bound, one that
        // truncates the radius and one that also cuts the circles' arcs.
        let rates = [
            [2.0, 2.0, 2.0, 8.0],
            [2.0, 5.0, 9.0, 40.0],
            [2.0, 21.0, 24.0, 100.0],
            [0.5, 5.0, 50.0, 200.0],
            [0.5, 0.6, 150.0, 25.0],
        ];
        let mixes = [
            EQUAL_MIX,
            [0.8, 0.1, 0.1, 0.0],
            [0.075, 0.075, 0.6, 0.25],
            [0.2, 0.5, 0.05, 0.25],
        ];
        let bounds = [
            Bound::NONE,
            Bound {
                offset: 0.0,
                radius: 1.5,
            },
            Bound {
                offset: 1.0,
                radius: 1.2,
            },
        ];
        for sigma in rates {
            for mix in mixes {
                for bound in bounds {
                    let disk = Disk::new(sigma, mix, radius, bound);
                    let truncated = radius.min(bound.offset + bound.radius);
                    let s = disk.warp([0.999_999, 0.75]);
                    assert!(
                        s.r < truncated && s.r > 0.9 * truncated,
                        "{sigma:?} {mix:?} {bound:?}: r {}",
                        s.r
                    );
                    for i in 1..200 {
                        let u1 = i as f32 / 200.0;
                        let w = disk.warp([u1, 0.75]);
                        let (cdf, pdf) = radial(sigma, mix, truncated, bound, w.r as f64);
                        // The residual of the inverse CDF after the Newton steps: f32 rounding.
                        assert!(
                            (cdf - u1 as f64).abs() < 4e-6,
                            "{sigma:?} {mix:?} {bound:?}, u1 {u1}: G(r) = {cdf}"
                        );
                        assert!(
                            (w.weight as f64 * pdf - 1.0).abs() < 2e-4,
                            "{sigma:?} {mix:?} {bound:?}, u1 {u1}: weight {} against 1 / pdf {}",
                            w.weight,
                            1.0 / pdf
                        );
                        // The sample lies inside the bounding circle, at the arc's three
                        // quarters.
                        let (x, y) = (w.r * w.phi.cos(), w.r * w.phi.sin());
                        let inside = (x - bound.offset).hypot(y);
                        assert!(
                            inside <= bound.radius * (1.0 + 1e-5),
                            "{bound:?}: r {}, phi {} is {inside} from the centre",
                            w.r,
                            w.phi
                        );
                    }
                }
            }
        }
    }

    /// The weights: a bright channel takes the samples of a dark one (ketchup: red carries most
    /// of the luminance), no channel falls below the floor, the near field takes its share only
    /// where `x_o` is lit, and they sum to 1.
    #[test]
    fn weights_follow_the_luminance_share() {
        let ketchup = crate::bssrdf::MaterialRaw::new(
            &lucent_formats::material::preset("ketchup")
                .expect("ketchup is a preset")
                .medium,
        );
        for lit in [false, true] {
            let w = disk_mix(&ketchup, lit);
            let near = if lit { DISK_NEAR_FIELD } else { 0.0 };
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6, "{w:?}");
            assert_eq!(w[3], near);
            assert!(w[0] > 0.6 * (1.0 - near), "{w:?}");
            for k in 1..3 {
                assert!(w[k] >= DISK_MIX_FLOOR * (1.0 - near) * 0.999, "{w:?}");
            }
        }
    }
}
