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
//! 1. takes N consecutive points `pattern[(start + j) % M]`, `j = 0..N`, with `start` a
//!    multiple of the power of two `P >= N` hashed from `t` and `f` ([`window_start`]): with the
//!    default pattern, the Sobol' (0, 2)-sequence, every such window of `P = N` points is a
//!    `(0, m, 2)`-net, one point in each elementary box `2^-a x 2^-(m - a)` (Niederreiter 1992,
//!    ch. 4), so the radii and the angles are stratified at once and jointly;
//! 2. shifts them digitally by a random mask `(d1, d2)` of 24 bits hashed from `t` and `f`:
//!    every coordinate's 24 fixed-point bits are XORed with its mask ([`digital_shift`]). A
//!    digital shift keeps the net property (it permutes the elementary boxes), and every shifted
//!    point is uniform on the `2^-24` grid of `[0, 1)^2`, which is what makes the estimator
//!    unbiased for any pattern;
//! 3. warps each point with [`Disk::warp`]: the angle from `u2`, the radius from the
//!    inverse at `u1` of the CDF of a mixture of exponential pdfs (the three channels' ranges,
//!    weighted by their share of the luminance, and the near field), truncated where the
//!    object's bounding sphere ends (see [`Disk`]);
//!    the weight is the inverse of the area density, and the estimate is
//!    `sum weight * f(r, phi) / N`. The disk's point is then mapped onto the light's plane by a
//!    [`Squash`] along the tilt of the surface the light enters by, which multiplies the weight
//!    by its factor.
//!
//! [`estimate`] is the CPU twin of those three steps (the squash is the integrand's to apply,
//! as `tests/tests/sampling.rs` does); the measurements and tests use it, and
//! `engine/src/gpu/twin_tests.rs` compares [`Disk::warp`] with the WGSL sampler.
//!
//! # Patterns
//!
//! - [`PatternKind::Random`]: independent uniform points.
//! - [`PatternKind::Halton`]: the 2-D Halton sequence (bases 2 and 3); consecutive runs of it are
//!   well spread.
//! - [`PatternKind::Sobol`]: the first two dimensions of the Sobol' sequence, a (0, 2)-sequence
//!   in base 2 ([`crate::rng::sobol_points`]); its aligned windows are nets, and the digital
//!   shift of step 2 keeps them so.
//! - [`PatternKind::BlueNoise`]: points relaxed with Lloyd's algorithm on the torus `[0, 1)^2`
//!   (a toroidal shift would keep their spacing; the digital shift of step 2 does not), with
//!   exact Voronoi cells from spade's Delaunay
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
//! points at M = 1000, N = 32 give 11.5 / 7.7 / 23.4 % RMS error per frame and channel:
//!
//! | M, N | Halton | Sobol' | blue noise |
//! |---|---|---|---|
//! | 1000, 32 (thesis defaults) | 0.001 / 0.001 / 0.13 | < 0.001 / < 0.001 / 0.032 | 0.11 / 0.13 / 0.17 |
//! | 1000, 8 | 0.037 / 0.038 / 0.38 | 0.002 / 0.005 / 0.18 | 0.15 / 0.15 / 0.41 |
//! | 32, 32 (whole pattern per frame) | 0.001 / 0.002 / 0.26 | < 0.001 / < 0.001 / 0.064 | < 0.001 / < 0.001 / 0.23 |
//!
//! The Sobol' windows are nets, so they stratify the radius and the angle jointly, which the
//! angular integrand shows most (4 to 6 times below Halton); it is the default. On the
//! renderer's scenes it gives 7-20 % less one-frame noise than Halton windows under a toroidal
//! shift (docs/PERFORMANCE.md, "Noise at equal N").

use crate::rng::{SplitMix64, radical_inverse};
pub use lucent_shaders::constants::{DISK_NEAR_FIELD, DISK_SQUASH_MIN};
use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};
use std::f64::consts::PI;

/// How the M disk points are placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PatternKind {
    /// Independent uniform points (the baseline).
    Random,
    /// The Halton sequence in bases 2 and 3 (the seed does not change it).
    Halton,
    /// The Sobol' (0, 2)-sequence with a digital shift from the seed.
    Sobol,
    /// Lloyd-relaxed points on the torus, ordered for windows (see the module header).
    BlueNoise,
}

impl Default for PatternKind {
    /// The pattern with the lowest measured per-frame variance for windows of N out of M points
    /// (module header).
    fn default() -> Self {
        PatternKind::Sobol
    }
}

impl PatternKind {
    pub const ALL: [PatternKind; 4] = [
        PatternKind::Random,
        PatternKind::Halton,
        PatternKind::Sobol,
        PatternKind::BlueNoise,
    ];

    pub fn name(self) -> &'static str {
        match self {
            PatternKind::Random => "random",
            PatternKind::Halton => "halton",
            PatternKind::Sobol => "sobol",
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
        PatternKind::Sobol => crate::rng::sobol_points(m, seed),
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
        .map(|[a, b]| [to_grid(a), to_grid(b)])
        .collect()
}

/// The fixed-point resolution of the points: 24 bits, which an f32 in `[0, 1)` holds exactly.
const GRID: f64 = 16_777_216.0;

/// `x` modulo 1 truncated to the `2^-24` grid: exact in f32 and in `[0, 1)`, and the leading bits
/// of a net's coordinates (which decide its elementary boxes) unchanged.
fn to_grid(x: f64) -> f32 {
    ((x.rem_euclid(1.0) * GRID).floor().min(GRID - 1.0) / GRID) as f32
}

/// The first point of the window of `n` points out of `m` (step 1 of the module header; twin of
/// `disk_window_start` in `shaders/wgsl/inc/disk.wgsl`) for the hash `h`: a multiple of the
/// power of two at or above `n`, 0 where the pattern holds fewer.
pub fn window_start(h: u32, m: usize, n: usize) -> usize {
    let block = n.max(1).next_power_of_two();
    (h as usize % (m / block).max(1)) * block
}

/// The point `p` with the 24 fixed-point bits of each coordinate XORed with `mask` (step 2 of the
/// module header; twin of `disk_point` in `shaders/wgsl/inc/disk.wgsl`).
pub fn digital_shift(p: [f32; 2], mask: [u32; 2]) -> [f32; 2] {
    std::array::from_fn(|k| {
        let bits = (f64::from(p[k]) * GRID) as u32;
        ((bits ^ mask[k]) as f64 / GRID) as f32
    })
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

/// The squash of the disk's plane along the tilt of the surface the light enters by (twin of
/// `DiskSquash` in `shaders/wgsl/inc/disk.wgsl`, which explains it): the disk is sampled in
/// unsquashed coordinates `q` and mapped to the plane by `p = S q = q + (c - 1) (q . t) t`,
/// `c` = `factor`, `t` = `tilt` (a unit vector of the plane, here in 2-D coordinates of it), so
/// the weight is `c` times the disk's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Squash {
    pub tilt: [f32; 2],
    pub factor: f32,
}

impl Squash {
    /// No squash.
    pub const NONE: Squash = Squash {
        tilt: [1.0, 0.0],
        factor: 1.0,
    };

    /// The squash for a surface whose normal makes the cosine `cos` with the light's axis, tilted
    /// towards `tilt` (a unit vector).
    pub fn new(tilt: [f32; 2], cos: f32) -> Squash {
        Squash {
            tilt,
            factor: cos.abs().max(DISK_SQUASH_MIN),
        }
    }

    /// `q + (factor - 1) (q . t) t`: `S q` for `factor = c`, `S^-1 q` for `1 / c`.
    fn map(&self, q: [f32; 2], factor: f32) -> [f32; 2] {
        let along = (factor - 1.0) * (q[0] * self.tilt[0] + q[1] * self.tilt[1]);
        [q[0] + along * self.tilt[0], q[1] + along * self.tilt[1]]
    }

    /// The plane point of the unsquashed point `q`, `S q`.
    pub fn apply(&self, q: [f32; 2]) -> [f32; 2] {
        self.map(q, self.factor)
    }

    /// The unsquashed point of the plane point `p`, `S^-1 p`.
    pub fn invert(&self, p: [f32; 2]) -> [f32; 2] {
        self.map(p, 1.0 / self.factor)
    }

    /// The circle of the unsquashed coordinates that holds the plane's circle of centre `centre`
    /// and radius `radius`: centre `S^-1 centre`, radius `radius / c`.
    pub fn bound(&self, centre: [f32; 2], radius: f32) -> ([f32; 2], f32) {
        (self.invert(centre), radius / self.factor)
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
    /// The digital shift's masks, 24 bits each.
    pub mask: [u32; 2],
}

impl FrameOffset {
    /// A uniformly random offset for windows of `n` out of `m` points (the shader hashes texel
    /// and frame instead).
    pub fn random(rng: &mut SplitMix64, m: usize, n: usize) -> FrameOffset {
        FrameOffset {
            start: window_start(rng.next_u64() as u32, m, n),
            mask: [(rng.next_u64() >> 40) as u32, (rng.next_u64() >> 40) as u32],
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
        let s = disk.warp(digital_shift(pattern[(offset.start + j) % m], offset.mask));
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
mod tests;
