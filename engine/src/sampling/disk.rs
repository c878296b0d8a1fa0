//! The disk sampler of the accumulation pass (CPU twin of `inc/disk.wgsl`): a pattern point,
//! digitally shifted, warped onto the disk around a texel's light-map projection by the inverse
//! CDF of a mixture of exponential densities (the channels' ranges and the near field), with the
//! weight of the estimator, and the squash that maps the disk onto the light's plane.

use super::pattern::{digital_shift, window_start};
use crate::rng::SplitMix64;
pub use lucent_shaders::constants::{DISK_NEAR_FIELD, DISK_SQUASH_MIN};
use std::f64::consts::PI;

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

/// The weights of the disk sampler's components (twin of `disk_mix` in
/// `shaders/wgsl/inc/bssrdf.wgsl`), summing to 1: the near field's [`DISK_NEAR_FIELD`] where
/// `x_o` is `lit`, the rest shared by the channels as the material's [`crate::bssrdf::channel_mix`].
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
