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
//! are directional (split evenly among them), the probes otherwise. For one exit point the
//! estimate is `f(x_i) / q(x_i)` with `q = (1 - P) q_probe + P / L sum_l q_light,l`, summed over
//! the hits a probe uses, so `E[estimate] = Integral f dA` exactly, provided `q > 0` wherever
//! `f > 0`: a point a directional light reaches is the first hit of its line from that light, so
//! the light strategies reach every point the directional lights contribute at, and the probes
//! (`P < 1` whenever there is a point light) every point at all. Without point lights no probe is
//! needed: a probe mostly finds unlit points (the far side of a back-lit object, a shadowed
//! region), each costing a shadow ray, where a light ray yields a lit one without.
//!
//! Entry points far from `x_o` are kept by Russian roulette with a probability `s(x_i)` that
//! falls like `S_d` itself, drawn once per sample, so each ray needs to look only as far as the
//! farthest distance that can survive; a kept point's density is then `q s`.
//!
//! **Pooled exit points.** The camera samples of neighbouring pixels (one tile of the image, on
//! one object) share their entry points: each exit point `x_o,j` of the pool draws `SAMPLES`
//! entry points with its own densities `q_j s_j`, and every exit point `x_o,B` of the pool is
//! estimated from all of them with the balance heuristic over the pool's strategies (Veach
//! 1997, section 9.2.2, multi-sample MIS):
//!
//! ```text
//! F_B = sum_i f_B(x_i) / (SAMPLES sum_j q_j(x_i) s_j(x_i))
//! ```
//!
//! `E[F_B] = sum_j SAMPLES Integral q_j s_j f_B / (SAMPLES sum_k q_k s_k) dA = Integral f_B dA`,
//! unbiased for every exit point wherever the others lie, since its own `q_B s_B` is in the sum.
//! One ray then serves every exit point of the pool; the lights' visibility and Fresnel factors
//! at `x_i` are found once, and only S_d and the densities are evaluated per pair. Within a
//! pixel's footprint of a few scattering ranges the pooled points are as useful to each pixel as
//! its own; neighbouring pixels' estimates become correlated, each stays unbiased. A pool of one
//! exit point is the single-point estimate above.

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

/// Entry-point samples per exit point: the camera ray, specular term and exit Fresnel factor of
/// a translucent hit are shared by this many S_d samples, and a pool of four exit points (a
/// 2 x 2 tile) gives each of them four times as many. Pooling lowers each pixel's noise but not
/// that of a mean over many pixels, which the number of distinct entry points sets: with 4 per
/// exit point a 64 x 64 bunny_potato image at 32 spp has its mean 0.5 % off the 8-per-point
/// figure, against 0.1 % for 8 pooled.
const SAMPLES: u32 = 8;

/// Hits farther than this many scattering ranges (of the longest channel) from `x_o` are kept
/// with a probability that falls like `S_d` itself (Russian roulette, unbiased).
const ROULETTE_RANGES: f32 = 4.0;

/// Smallest survival probability of Russian roulette (bounds the weight of a survivor).
const ROULETTE_FLOOR: f32 = 1e-3;

/// An exit point of a pool with its probe axes (shading normal, tangent, bitangent).
#[derive(Clone, Copy)]
struct Exit {
    xo: SurfacePoint,
    axes: [Vec3; 3],
}

/// An entry point kept by its own sample's roulette and reached by at least one light.
#[derive(Clone, Copy)]
struct Entry {
    xi: SurfacePoint,
    /// Its lights in [`Pool::lit`]: `lit[first..first + count]`.
    first: usize,
    count: usize,
    /// `SAMPLES sum_j q_j s_j` over the pool's exit points: the estimate of each exit point `B`
    /// adds `f_B / density`.
    density: f32,
}

/// A light that reaches an entry point: its direction and the factors of `f` that do not depend
/// on the exit point, `E m(x_i) T(eta, n_i.w_l) (n_g.w_l)` (`m` the entry tint of a textured
/// medium, else 1).
#[derive(Clone, Copy)]
struct Lit {
    wl: Vec3,
    weight: Vec3,
}

/// The buffers of one pool, kept between pools so that no sample allocates.
#[derive(Default)]
pub(super) struct Pool {
    exits: Vec<Exit>,
    entries: Vec<Entry>,
    lit: Vec<Lit>,
    /// Per entry and directional light (`entry * directional + light`): `|n_g . w_l|` where the
    /// entry point is the first hit of its line from that light, else 0 (the light strategy's
    /// density without the disk factor).
    first_hit: Vec<f32>,
}

/// Survival probability of an entry point at `dist` from `x_o`: 1 within `ROULETTE_RANGES`
/// ranges, then `exp(-(dist sigma_min - ROULETTE_RANGES))`, at least `ROULETTE_FLOOR`.
fn survival(medium: &Medium, dist: f32) -> f32 {
    let beyond = dist * medium.sigma_min - ROULETTE_RANGES;
    if beyond <= 0.0 {
        return 1.0;
    }
    (-beyond).exp().max(ROULETTE_FLOOR)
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
    /// The subsurface estimates at the exit points `exits`, all on one object of `medium` (see
    /// the module documentation), written to `out` (one per exit point); `evaluations` counts
    /// the S_d evaluations.
    pub(super) fn subsurface(
        &self,
        exits: &[SurfacePoint],
        medium: &Medium,
        rng: &mut Pcg32,
        pool: &mut Pool,
        evaluations: &mut u64,
        out: &mut [Vec3],
    ) {
        pool.exits.clear();
        pool.entries.clear();
        pool.lit.clear();
        pool.first_hit.clear();
        pool.exits.extend(exits.iter().map(|xo| {
            let (t, b) = sampling::basis(xo.shading);
            Exit {
                xo: *xo,
                axes: [xo.shading, t, b],
            }
        }));
        let light_probability = self.light_probability();
        for j in 0..exits.len() {
            let exit = pool.exits[j];
            for _ in 0..SAMPLES {
                if rng.f32() < light_probability {
                    let n = self.directional.len();
                    let light = ((rng.f32() * n as f32) as usize).min(n - 1);
                    self.light_sample(&exit, medium, light, rng, pool);
                } else {
                    self.probe_sample(&exit, medium, rng, pool);
                }
            }
        }
        let directional = self.directional.len();
        for (e, entry) in pool.entries.iter_mut().enumerate() {
            let first_hit = &pool.first_hit[e * directional..(e + 1) * directional];
            let q: f32 = pool
                .exits
                .iter()
                .map(|exit| self.density(exit, medium, &entry.xi, first_hit))
                .sum();
            entry.density = SAMPLES as f32 * q;
        }
        for (exit, o) in pool.exits.iter().zip(out.iter_mut()) {
            let xo = &exit.xo;
            let mut sum = Vec3::ZERO;
            for entry in &pool.entries {
                // q is positive for any point a sample can produce; NaN or 0 only from rounding.
                if entry.density.is_nan() || entry.density <= 0.0 {
                    continue;
                }
                let xi = &entry.xi;
                let mut f = Vec3::ZERO;
                for lit in &pool.lit[entry.first..entry.first + entry.count] {
                    let sd = medium.sd.sd(xi.x, xi.shading, lit.wl, xo.x, xo.shading);
                    f += sd * lit.weight;
                }
                *evaluations += entry.count as u64;
                sum += f / entry.density;
            }
            *o = sum;
        }
    }

    /// Probability of the light strategy: the fraction of the lights that are directional.
    fn light_probability(&self) -> f32 {
        self.directional.len() as f32 / self.frame.lights.len().max(1) as f32
    }

    /// `q_j(x_i) s_j(x_i)`: the density with which exit point `exit`'s samples produce and keep
    /// the entry point `xi`, whose light strategies' factors are `first_hit`.
    fn density(&self, exit: &Exit, medium: &Medium, xi: &SurfacePoint, first_hit: &[f32]) -> f32 {
        let d = xi.x - exit.xo.x;
        let p = self.light_probability();
        let mut q_light = 0.0;
        for (&(_, wl), &cos) in self.directional.iter().zip(first_hit) {
            if cos > 0.0 {
                q_light += cos * disk_pdf(medium, d.reject_from_normalized(wl).length());
            }
        }
        let mut q_probe = 0.0;
        if p < 1.0 {
            for (k, axis) in exit.axes.iter().enumerate() {
                let rk = d.reject_from_normalized(*axis).length();
                q_probe +=
                    AXIS_PROBABILITY[k] * xi.geometric.dot(*axis).abs() * disk_pdf(medium, rk);
            }
        }
        let n = self.directional.len().max(1) as f32;
        ((1.0 - p) * q_probe + p / n * q_light) * survival(medium, d.length())
    }

    /// The probe strategy: every hit of a line along a probe axis.
    fn probe_sample(&self, exit: &Exit, medium: &Medium, rng: &mut Pcg32, pool: &mut Pool) {
        let u = rng.f32();
        let a = if u < AXIS_PROBABILITY[0] {
            0
        } else if u < AXIS_PROBABILITY[0] + AXIS_PROBABILITY[1] {
            1
        } else {
            2
        };
        let axes = &exit.axes;
        let (on_plane, r) =
            disk_point(medium, exit.xo.x, axes[(a + 1) % 3], axes[(a + 2) % 3], rng);
        let object = &self.objects[exit.xo.object as usize];
        // The line `on_plane + s axis` meets the object only inside its bounding sphere:
        // `s` in [-along - chord, -along + chord]. A line that misses the sphere finds nothing.
        let axis = axes[a];
        let from_centre = on_plane - object.centre;
        let along = from_centre.dot(axis);
        let off_axis2 = from_centre.length_squared() - along * along;
        let reach2 = (object.radius + self.eps).powi(2);
        if off_axis2 > reach2 {
            return;
        }
        let chord = (reach2 - off_axis2).sqrt();
        // The hits that survive the roulette lie within d_max of x_o, on the part
        // |s| <= sqrt(d_max^2 - r^2) of the line around `on_plane` (s = 0).
        let u_keep = rng.f32();
        let mut reach = chord;
        if let Some(d_max) = survival_reach(medium, u_keep, self.eps) {
            if d_max <= r {
                return;
            }
            reach = (d_max * d_max - r * r).sqrt();
        }
        let s_lo = (-along - chord).max(-reach);
        let s_hi = (-along + chord).min(reach);
        if s_lo >= s_hi {
            return;
        }
        self.bvh.for_each_hit(
            on_plane + axis * s_lo,
            axis,
            0.0,
            s_hi - s_lo,
            exit.xo.object,
            |h| {
                let xi = self.surface_point(&h);
                self.keep(exit, medium, &xi, u_keep, None, pool);
            },
        );
    }

    /// The light strategy for `self.directional[light]`: the first hit of a line from the
    /// light through a disk point around `x_o`.
    fn light_sample(
        &self,
        exit: &Exit,
        medium: &Medium,
        light: usize,
        rng: &mut Pcg32,
        pool: &mut Pool,
    ) {
        let wl = self.directional[light].1;
        let (p1, p2) = sampling::basis(wl);
        let (y, r) = disk_point(medium, exit.xo.x, p1, p2, rng);
        // The line `y + s wl` enters the scene's sphere at s = -along + chord on the light's
        // side; the ray starts there and runs along -wl.
        let from_centre = y - self.scene_centre;
        let along = from_centre.dot(wl);
        let off_axis2 = from_centre.length_squared() - along * along;
        let radius2 = self.scene_radius * self.scene_radius;
        if off_axis2 > radius2 {
            return;
        }
        let chord = (radius2 - off_axis2).sqrt();
        let s_start = -along + chord;
        // Past s = -sqrt(d_max^2 - r^2) (the far side of x_o) no first hit survives the
        // roulette; nearer ones must all be seen, since any of them hides what lies behind.
        let u_keep = rng.f32();
        let mut s_end = -along - chord;
        if let Some(d_max) = survival_reach(medium, u_keep, self.eps) {
            if d_max <= r {
                return;
            }
            s_end = s_end.max(-(d_max * d_max - r * r).sqrt());
        }
        if s_start <= s_end {
            return;
        }
        let Some(hit) = self
            .bvh
            .closest(y + wl * s_start, -wl, 0.0, s_start - s_end)
        else {
            return;
        };
        let xi = self.surface_point(&hit);
        // Another object hiding the light from this line makes the point it would have given
        // unlit: a sample of value zero.
        if xi.object == exit.xo.object {
            let lit_by = self.directional[light].0;
            self.keep(exit, medium, &xi, u_keep, Some(lit_by), pool);
        }
    }

    /// Adds `xi`, drawn by `exit`'s sample with roulette number `u_keep`, to the pool's entry
    /// points if it survives the roulette and a light reaches it, with the lights that do and
    /// its first-hit factors. `lit_by` is the index in `frame.lights` of a light known to reach
    /// `xi` (the light strategy's own).
    fn keep(
        &self,
        exit: &Exit,
        medium: &Medium,
        xi: &SurfacePoint,
        u_keep: f32,
        lit_by: Option<usize>,
        pool: &mut Pool,
    ) {
        if u_keep >= survival(medium, (xi.x - exit.xo.x).length()) {
            return;
        }
        let first = pool.lit.len();
        let first_factor = pool.first_hit.len();
        // The light strategies reach xi from each directional light that lights it (xi is then
        // the first hit of its line from the light). The first hit from a light faces it on a
        // closed mesh; on an open one a back face can be the first hit too, and is then produced
        // by that light's strategy (its visibility is looked up below, once xi is known to
        // matter).
        let mut back_faces = false;
        let tint = medium.entry_tint(xi);
        for (l, light) in self.frame.lights.iter().enumerate() {
            let (wl, e, dist_l) = shading::incident(light, xi.x);
            // The area measure's cosine is the triangle's (like the light map's projection in
            // the real-time method); Fresnel and S_d see the shading normal.
            let cos = xi.geometric.dot(wl);
            let lit = cos > 0.0 && (lit_by == Some(l) || self.visible(xi, wl, dist_l));
            if let LightData::Directional(_) = light {
                back_faces |= cos < 0.0;
                pool.first_hit.push(if lit { cos } else { 0.0 });
            }
            if lit {
                let t_i = bssrdf::fresnel_t(xi.shading.dot(wl).clamp(0.0, 1.0), medium.eta);
                pool.lit.push(Lit {
                    wl,
                    weight: e * tint * (t_i * cos),
                });
            }
        }
        let count = pool.lit.len() - first;
        // An unlit or shadowed entry point adds nothing: its density is not needed.
        if pool.lit[first..].iter().all(|l| l.weight == Vec3::ZERO) {
            pool.lit.truncate(first);
            pool.first_hit.truncate(first_factor);
            return;
        }
        if back_faces && !self.objects[exit.xo.object as usize].closed {
            for (k, &(_, wl)) in self.directional.iter().enumerate() {
                let cos = xi.geometric.dot(wl);
                if cos < 0.0 && self.visible(xi, wl, f32::INFINITY) {
                    pool.first_hit[first_factor + k] = -cos;
                }
            }
        }
        pool.entries.push(Entry {
            xi: *xi,
            first,
            count,
            density: 0.0,
        });
    }
}
