//! The reference renderer's subsurface term: a one-sample, unbiased estimate at `x_o` of
//!
//! ```text
//! sum_lights Integral_A S_d(x_i, w_l; x_o) T(eta, n_i.w_l) E (n_i.w_l) V(x_i) dA_i
//! ```
//!
//! over the surface of `x_o`'s object (without the exit Fresnel factor), with the entry point
//! `x_i` drawn by one of two strategies and weighted by the density with which the mixture of
//! both produces it (one-sample multiple importance sampling with balance weights, Veach 1997,
//! section 9.2.4):
//!
//! - **Probe rays** (pbrt-v3, `SeparableBSSRDF::Sample_Sp`): pick an axis among the normal,
//!   tangent and bitangent at `x_o` and a colour channel, draw a point on the plane through
//!   `x_o` perpendicular to the axis at an exponentially distributed radius (area pdf
//!   `sigma e^(-sigma r) / (2 pi r)`, METHOD.md section 5), and use every hit of the line
//!   through it along the axis with the object. For axis `a` the line density maps to surface
//!   density by `|n_g . a|`:
//!   `q_probe(x_i) = sum_axes P_a |n_g . a| (1/3) sum_channels sigma_c e^(-sigma_c r_a) / (2 pi r_a)`
//!   with `r_a` the distance from `x_o` to `x_i` projected on that axis's plane. It reaches
//!   every point of the surface, lit or not, and needs a shadow ray per hit and light.
//! - **Light rays** (the real-time method's disk in the light map, METHOD.md section 5, with
//!   exact visibility): pick a directional light and a channel, draw a point on the plane
//!   through `x_o` perpendicular to the light's direction `w_l` the same way, and follow the
//!   line through it from the light into the scene. Its first hit, if it belongs to the object,
//!   is the entry point: lit by construction, so that light needs no shadow ray, and
//!   `q_light(x_i) = [x_i is the first hit from l] |n_g . w_l| (1/3) sum_channels
//!   sigma_c e^(-sigma_c r_l) / (2 pi r_l)`, `r_l` the distance from `x_o` to `x_i` projected
//!   on that plane. It reaches only lit points, which are the only ones that contribute.
//!
//! The light strategy is chosen with probability `P`, the fraction of the frame's lights that
//! are directional (split evenly among them), the probes otherwise. The estimate is
//! `f(x_i) / q(x_i)` with `q = (1 - P) q_probe + P / L sum_l q_light,l`, summed over the hits a
//! probe uses, so `E[estimate] = Integral f dA` exactly, provided `q > 0` wherever `f > 0`: a
//! point a directional light reaches is the first hit of its line from that light, so the light
//! strategies reach every point the directional lights contribute at, and the probes (`P < 1`
//! whenever there is a point light) every point at all. Without point lights no probe is
//! needed: a probe mostly finds unlit points (the far side of a back-lit object, a shadowed
//! region), each costing a shadow ray, where a light ray yields a lit one without.
//!
//! Entry points far from `x_o` are kept by Russian roulette with a probability that falls like
//! `S_d` itself, drawn once per sample, so each ray needs to look only as far as the farthest
//! distance that can survive.

use super::{Medium, Reference, SurfacePoint, sampling};
use crate::bssrdf;
use crate::extract::LightData;
use crate::rng::Pcg32;
use crate::shading;
use glam::Vec3;

/// Probabilities of the three probe axes: the normal at `x_o`, then its tangent and bitangent
/// (pbrt-v3's `SeparableBSSRDF::Sample_Sp`): the normal axis finds the nearby surface of a
/// gently curved object, the tangent axes find it where the surface bends away.
const AXIS_PROBABILITY: [f32; 3] = [0.5, 0.25, 0.25];

/// Entry-point samples per estimate: the camera ray, specular term and exit Fresnel factor of a
/// translucent hit are shared by this many S_d samples, whose variance dominates.
const SAMPLES: u32 = 8;

/// Hits farther than this many scattering ranges (of the longest channel) from `x_o` are kept
/// with a probability that falls like `S_d` itself (Russian roulette, unbiased).
const ROULETTE_RANGES: f32 = 4.0;

/// Smallest survival probability of Russian roulette (bounds the weight of a survivor).
const ROULETTE_FLOOR: f32 = 1e-3;

/// What every entry point of one estimate shares.
struct Exit<'m> {
    xo: SurfacePoint,
    medium: &'m Medium,
    /// The probe axes at `x_o`: shading normal, tangent, bitangent.
    axes: [Vec3; 3],
    /// Probability of the light strategy (0 without directional lights).
    light_probability: f32,
}

/// Survival probability of an entry point at `dist` from `x_o`: 1 within `ROULETTE_RANGES`
/// ranges, then `exp(-(dist sigma_min - ROULETTE_RANGES))`, at least `ROULETTE_FLOOR`.
fn survival(medium: &Medium, dist: f32) -> f32 {
    (-(dist * medium.sigma_min - ROULETTE_RANGES).max(0.0))
        .exp()
        .max(ROULETTE_FLOOR)
}

/// For a roulette number `u`: the distance from `x_o` beyond which no entry point survives
/// (`survival(d) <= u` there), with a margin for rounding; `None` when every distance does.
fn survival_reach(medium: &Medium, u: f32, eps: f32) -> Option<f32> {
    (u >= ROULETTE_FLOOR).then(|| (ROULETTE_RANGES - u.ln()) / medium.sigma_min * 1.001 + eps)
}

/// The area density on a plane of the disk sampling (a channel chosen uniformly, its
/// exponential radius) at distance `r` from the centre.
fn disk_pdf(medium: &Medium, r: f32) -> f32 {
    medium
        .sigma
        .iter()
        .map(|&s| sampling::exponential_area_pdf(s, r))
        .sum::<f32>()
        / 3.0
}

/// A point of the plane through `centre` spanned by `p1` and `p2`, at a radius drawn from a
/// uniformly chosen channel's exponential distribution and a uniform angle; also the radius.
fn disk_point(medium: &Medium, centre: Vec3, p1: Vec3, p2: Vec3, rng: &mut Pcg32) -> (Vec3, f32) {
    let channel = ((rng.f32() * 3.0) as usize).min(2);
    let r = sampling::sample_exponential(medium.sigma[channel], rng.f32());
    let phi = 2.0 * std::f32::consts::PI * rng.f32();
    (centre + r * (phi.cos() * p1 + phi.sin() * p2), r)
}

impl Reference<'_> {
    /// The subsurface estimate at `xo` (see the module documentation); `evaluations` counts
    /// the S_d evaluations.
    pub(super) fn subsurface(
        &self,
        xo: &SurfacePoint,
        medium: &Medium,
        rng: &mut Pcg32,
        evaluations: &mut u64,
    ) -> Vec3 {
        let (t, b) = sampling::basis(xo.shading);
        let exit = Exit {
            xo: *xo,
            medium,
            axes: [xo.shading, t, b],
            light_probability: self.directional.len() as f32
                / self.frame.lights.len().max(1) as f32,
        };
        let mut sum = Vec3::ZERO;
        for _ in 0..SAMPLES {
            sum += if rng.f32() < exit.light_probability {
                let n = self.directional.len();
                let light = ((rng.f32() * n as f32) as usize).min(n - 1);
                self.light_sample(&exit, light, rng, evaluations)
            } else {
                self.probe_sample(&exit, rng, evaluations)
            };
        }
        sum / SAMPLES as f32
    }

    /// The probe strategy: every hit of a line along a probe axis.
    fn probe_sample(&self, exit: &Exit, rng: &mut Pcg32, evaluations: &mut u64) -> Vec3 {
        let u = rng.f32();
        let a = if u < AXIS_PROBABILITY[0] {
            0
        } else if u < AXIS_PROBABILITY[0] + AXIS_PROBABILITY[1] {
            1
        } else {
            2
        };
        let axes = &exit.axes;
        let (on_plane, r) = disk_point(
            exit.medium,
            exit.xo.x,
            axes[(a + 1) % 3],
            axes[(a + 2) % 3],
            rng,
        );
        let object = &self.objects[exit.xo.object as usize];
        // The line `on_plane + s axis` meets the object only inside its bounding sphere:
        // `s` in [-along - chord, -along + chord]. A line that misses the sphere finds nothing.
        let axis = axes[a];
        let from_centre = on_plane - object.centre;
        let along = from_centre.dot(axis);
        let off_axis2 = from_centre.length_squared() - along * along;
        let reach2 = (object.radius + self.eps).powi(2);
        if off_axis2 > reach2 {
            return Vec3::ZERO;
        }
        let chord = (reach2 - off_axis2).sqrt();
        // The hits that survive the roulette lie within d_max of x_o, on the part
        // |s| <= sqrt(d_max^2 - r^2) of the line around `on_plane` (s = 0).
        let u_keep = rng.f32();
        let mut reach = chord;
        if let Some(d_max) = survival_reach(exit.medium, u_keep, self.eps) {
            if d_max <= r {
                return Vec3::ZERO;
            }
            reach = (d_max * d_max - r * r).sqrt();
        }
        let s_lo = (-along - chord).max(-reach);
        let s_hi = (-along + chord).min(reach);
        if s_lo >= s_hi {
            return Vec3::ZERO;
        }
        let mut sum = Vec3::ZERO;
        self.bvh.for_each_hit(
            on_plane + axis * s_lo,
            axis,
            0.0,
            s_hi - s_lo,
            exit.xo.object,
            |h| {
                let xi = self.surface_point(&h);
                sum += self.entry(exit, &xi, u_keep, None, evaluations);
            },
        );
        sum
    }

    /// The light strategy for `self.directional[light]`: the first hit of a line from the
    /// light through a disk point around `x_o`.
    fn light_sample(
        &self,
        exit: &Exit,
        light: usize,
        rng: &mut Pcg32,
        evaluations: &mut u64,
    ) -> Vec3 {
        let wl = self.directional[light].1;
        let (p1, p2) = sampling::basis(wl);
        let (y, r) = disk_point(exit.medium, exit.xo.x, p1, p2, rng);
        // The line `y + s wl` enters the scene's sphere at s = -along + chord on the light's
        // side; the ray starts there and runs along -wl.
        let from_centre = y - self.scene_centre;
        let along = from_centre.dot(wl);
        let off_axis2 = from_centre.length_squared() - along * along;
        let radius2 = self.scene_radius * self.scene_radius;
        if off_axis2 > radius2 {
            return Vec3::ZERO;
        }
        let chord = (radius2 - off_axis2).sqrt();
        let s_start = -along + chord;
        // Past s = -sqrt(d_max^2 - r^2) (the far side of x_o) no first hit survives the
        // roulette; nearer ones must all be seen, since any of them hides what lies behind.
        let u_keep = rng.f32();
        let mut s_end = -along - chord;
        if let Some(d_max) = survival_reach(exit.medium, u_keep, self.eps) {
            if d_max <= r {
                return Vec3::ZERO;
            }
            s_end = s_end.max(-(d_max * d_max - r * r).sqrt());
        }
        if s_start <= s_end {
            return Vec3::ZERO;
        }
        let Some(hit) = self
            .bvh
            .closest(y + wl * s_start, -wl, 0.0, s_start - s_end)
        else {
            return Vec3::ZERO;
        };
        let xi = self.surface_point(&hit);
        if xi.object != exit.xo.object {
            // Another object hides the light from this line: the point it would have given
            // is unlit, a sample of value zero.
            return Vec3::ZERO;
        }
        self.entry(
            exit,
            &xi,
            u_keep,
            Some(self.directional[light].0),
            evaluations,
        )
    }

    /// The weighted contribution `f(x_i) / (q(x_i) survival)` of an entry point, or zero when it
    /// does not survive the roulette number `u_keep` or no light reaches it. `lit_by` is the
    /// index in `frame.lights` of a light known to reach `xi` (the light strategy's own).
    fn entry(
        &self,
        exit: &Exit,
        xi: &SurfacePoint,
        u_keep: f32,
        lit_by: Option<usize>,
        evaluations: &mut u64,
    ) -> Vec3 {
        let (xo, m) = (&exit.xo, exit.medium);
        let d = xi.x - xo.x;
        let keep = survival(m, d.length());
        if u_keep >= keep {
            return Vec3::ZERO;
        }
        let mut f = Vec3::ZERO;
        // The light strategies' densities at xi: for each directional light that reaches xi
        // (xi is then the first hit of its line from the light), |n_g . w_l| times the disk
        // density at xi's distance from x_o projected on the light's plane.
        let mut q_light = 0.0;
        for (l, light) in self.frame.lights.iter().enumerate() {
            let (wl, e, dist_l) = shading::incident(light, xi.x);
            // The area measure's cosine is the triangle's (like the light map's projection in
            // the real-time method); Fresnel and S_d see the shading normal.
            let cos = xi.geometric.dot(wl);
            if cos <= 0.0 || (lit_by != Some(l) && !self.visible(xi, wl, dist_l)) {
                continue;
            }
            if let LightData::Directional(_) = light {
                q_light += cos * disk_pdf(m, d.reject_from_normalized(wl).length());
            }
            *evaluations += 1;
            let sd = bssrdf::sd(self.model, &m.raw, xi.x, xi.shading, wl, xo.x, xo.shading);
            let t_i = bssrdf::fresnel_t(xi.shading.dot(wl).clamp(0.0, 1.0), m.eta);
            f += sd * e * (t_i * cos);
        }
        // An unlit or shadowed entry point adds nothing: its density is not needed.
        if f == Vec3::ZERO {
            return Vec3::ZERO;
        }
        // The first hit from a light faces it on a closed mesh; on an open one a back face can
        // be the first hit too, and is then produced by that light's strategy.
        if !self.objects[xo.object as usize].closed {
            for &(_, wl) in &self.directional {
                let cos = xi.geometric.dot(wl);
                if cos < 0.0 && self.visible(xi, wl, f32::INFINITY) {
                    q_light -= cos * disk_pdf(m, d.reject_from_normalized(wl).length());
                }
            }
        }
        let p = exit.light_probability;
        let mut q_probe = 0.0;
        if p < 1.0 {
            for (k, axis) in exit.axes.iter().enumerate() {
                let rk = d.reject_from_normalized(*axis).length();
                q_probe += AXIS_PROBABILITY[k] * xi.geometric.dot(*axis).abs() * disk_pdf(m, rk);
            }
        }
        let n = self.directional.len().max(1) as f32;
        let q = (1.0 - p) * q_probe + p / n * q_light;
        // q is positive for any point a sample can produce; NaN or 0 only from rounding.
        if q.is_nan() || q <= 0.0 {
            return Vec3::ZERO;
        }
        f / (q * keep)
    }
}
