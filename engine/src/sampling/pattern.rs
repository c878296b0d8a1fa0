//! The disk patterns: M points in the unwarped square `[0, 1)^2` (the module header of
//! [`super`] says how the accumulation pass reads them), the windows the pass takes of them and
//! their digital shift.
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
//! Per-frame mean squared error of [`super::disk::estimate`] against the closed-form integral, relative to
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
use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};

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
