//! The rough dielectric boundary of a translucent object in [`super`]: GGX microfacets with
//! `alpha = roughness^2`, separable Smith masking and the exact Fresnel reflectance, reflecting
//! and refracting (Walter, Marschner, Li, Torrance 2007, "Microfacet models for refraction
//! through rough surfaces"). [`eval`] is the BSDF for next-event estimation towards delta
//! lights, [`sample`] continues the random walk; both use the same `D`, `G` and `F`, so
//! `E[weight g(w_o)] = Integral f |n.w_o| g(w_o) dw_o` (tested below).
//!
//! Directions point away from the surface: `wi` towards where the path came from (the camera
//! side), `wo` towards the light or the continuation. `n` is the outward normal and `eta` the
//! object's index relative to the outside. The BSDF leaves out the radiance factor
//! `(eta_i / eta_o)^2` of refraction: every path that contributes enters an object and leaves it
//! again through boundaries of the same index, so those factors multiply to 1.

use crate::bssrdf::fresnel_r;
use crate::reference::sampling::basis;
use crate::shading::{self, MIN_ALPHA, ggx_d, smith_g1};
use glam::Vec3;

/// The GGX alpha of a roughness, with the renderers' smallest alpha ([`MIN_ALPHA`]).
pub fn alpha(roughness: f32) -> f32 {
    (roughness * roughness).max(MIN_ALPHA)
}

/// The normal on `wi`'s side and the index of the far side relative to `wi`'s side.
fn orient(n: Vec3, wi: Vec3, eta: f32) -> (Vec3, f32) {
    if wi.dot(n) >= 0.0 {
        (n, eta)
    } else {
        (-n, 1.0 / eta)
    }
}

/// A sampled continuation: the new direction and `f |n.wo| / pdf`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub wo: Vec3,
    pub weight: f32,
}

/// Samples the continuation of a path arriving from `wi`: a microfacet normal `m` with density
/// `D(m) (m.n)` (Walter et al. eq. 35-36), reflection with probability `F(wi.m)` and refraction
/// otherwise, weight `|wi.m| G / (|wi.n| |m.n|)` (eq. 41). `None` where the estimator is zero
/// (`m` faces away from `wi`, or the new direction lands on the wrong side).
pub fn sample(n: Vec3, wi: Vec3, eta: f32, roughness: f32, u: [f32; 3]) -> Option<Sample> {
    let (ns, eta_rel) = orient(n, wi, eta);
    let cos_i = wi.dot(ns);
    if cos_i <= 0.0 {
        return None;
    }
    let a = alpha(roughness);
    let m = sample_normal(ns, a, u[0], u[1]);
    let cos_m = m.dot(ns);
    let c = wi.dot(m);
    if c <= 0.0 {
        return None;
    }
    let reflected = u[2] < fresnel_r(c, eta_rel);
    let wo = if reflected {
        (2.0 * c * m - wi).normalize()
    } else {
        // Total internal reflection has F = 1, so it never refracts here.
        refract(wi, m, eta_rel)?
    };
    let cos_o = wo.dot(ns);
    if (reflected && cos_o <= 0.0) || (!reflected && cos_o >= 0.0) {
        return None;
    }
    let weight = c * smith_g1(cos_i, a) * smith_g1(cos_o.abs(), a) / (cos_i * cos_m);
    Some(Sample { wo, weight })
}

/// A microfacet normal around `ns` with density `D(m) (m.n)` (Walter et al. eq. 35-36).
fn sample_normal(ns: Vec3, a: f32, u0: f32, u1: f32) -> Vec3 {
    let tan2 = a * a * u0 / (1.0 - u0).max(1e-12);
    let cos_m = 1.0 / (1.0 + tan2).sqrt();
    let sin_m = (1.0 - cos_m * cos_m).max(0.0).sqrt();
    let phi = 2.0 * std::f32::consts::PI * u1;
    let (t, b) = basis(ns);
    t * (sin_m * phi.cos()) + b * (sin_m * phi.sin()) + ns * cos_m
}

/// `wi` refracted through the microfacet `m` into the side of relative index `eta_rel`
/// (Walter et al. eq. 40 with their `eta = 1 / eta_rel`); `None` at total internal reflection.
fn refract(wi: Vec3, m: Vec3, eta_rel: f32) -> Option<Vec3> {
    let c = wi.dot(m);
    let e = 1.0 / eta_rel;
    let k = 1.0 + e * e * (c * c - 1.0);
    (k >= 0.0).then(|| ((e * c - k.sqrt()) * m - e * wi).normalize())
}

/// A direction across the boundary from `wi` drawn from the transmission lobe alone (no
/// reflection), with its density `pdf` (1/sr): the direction into which light arriving along
/// `-wi` refracts through a microfacet drawn as in [`sample`]. [`super`] draws it at the boundary
/// in front of a scattering event, with `wi` towards a light, to aim at where the light enters.
/// `None` where the facet faces away from `wi` or the direction stays on `wi`'s side.
pub fn sample_transmission(
    n: Vec3,
    wi: Vec3,
    eta: f32,
    roughness: f32,
    u: [f32; 2],
) -> Option<(Vec3, f32)> {
    let (ns, eta_rel) = orient(n, wi, eta);
    if wi.dot(ns) <= 0.0 {
        return None;
    }
    let m = sample_normal(ns, alpha(roughness), u[0], u[1]);
    if wi.dot(m) <= 0.0 {
        return None;
    }
    let wo = refract(wi, m, eta_rel)?;
    let pdf = transmission_pdf(n, wi, wo, eta, roughness);
    (pdf > 0.0).then_some((wo, pdf))
}

/// The microfacet through which `wi` refracts into `wo` (on the far side of `ns`, relative
/// index `eta_rel`): the half vector of Walter et al. eq. 16 on `ns`'s side, with `wi.h > 0`
/// and `wo.h < 0`.
struct Refraction {
    h: Vec3,
    ci: f32,
    co: f32,
}

/// [`Refraction`] of `wi` into `wo`, `None` where no microfacet refracts one into the other.
fn refraction(ns: Vec3, wi: Vec3, wo: Vec3, eta_rel: f32) -> Option<Refraction> {
    let mut h = -(wi + wo * eta_rel).normalize_or_zero();
    if h.dot(ns) < 0.0 {
        h = -h;
    }
    let (ci, co) = (wi.dot(h), wo.dot(h));
    (ci > 0.0 && co < 0.0).then_some(Refraction { h, ci, co })
}

/// The density (1/sr) with which [`sample_transmission`] draws `wo` from `wi`: `D(m) (m.n)`
/// times the Jacobian `eta_rel^2 |wo.m| / (wi.m + eta_rel wo.m)^2` of the refracted direction
/// (Walter et al. eq. 17), `m` the half vector of eq. 16; 0 where `wo` is on `wi`'s side.
pub fn transmission_pdf(n: Vec3, wi: Vec3, wo: Vec3, eta: f32, roughness: f32) -> f32 {
    let (ns, eta_rel) = orient(n, wi, eta);
    if wi.dot(ns) <= 0.0 || wo.dot(ns) >= 0.0 {
        return 0.0;
    }
    let Some(Refraction { h, ci, co }) = refraction(ns, wi, wo, eta_rel) else {
        return 0.0;
    };
    let cos_m = h.dot(ns);
    let denom = ci + eta_rel * co;
    ggx_d(cos_m, alpha(roughness)) * cos_m * eta_rel * eta_rel * (-co) / (denom * denom)
}

/// The BSDF `f(wi, wo)` (1/sr): on `wi`'s side the GGX reflection of [`shading::specular`]
/// (with the relative index seen from that side), across the boundary the transmission of
/// Walter et al. eq. 21 with the half vector of eq. 16.
pub fn eval(n: Vec3, wi: Vec3, wo: Vec3, eta: f32, roughness: f32) -> f32 {
    let (ns, eta_rel) = orient(n, wi, eta);
    let cos_i = wi.dot(ns);
    let cos_o = wo.dot(ns);
    if cos_i <= 0.0 || cos_o == 0.0 {
        return 0.0;
    }
    if cos_o > 0.0 {
        return shading::specular(ns, wi, wo, roughness, eta_rel);
    }
    let Some(Refraction { h, ci, co }) = refraction(ns, wi, wo, eta_rel) else {
        return 0.0;
    };
    let a = alpha(roughness);
    let denom = ci + eta_rel * co;
    (1.0 - fresnel_r(ci, eta_rel))
        * ggx_d(h.dot(ns), a)
        * smith_g1(cos_i, a)
        * smith_g1(-cos_o, a)
        * ci
        * (-co)
        * eta_rel
        * eta_rel
        / (cos_i * (-cos_o) * denom * denom)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Pcg32;
    use std::f32::consts::PI;

    /// Midpoint quadrature over the sphere of directions, `nt` bands even in `cos theta` by `np`
    /// in `phi`: `f(w, d_omega)` at each node.
    fn over_sphere(nt: usize, np: usize, mut f: impl FnMut(Vec3, f64)) {
        let d_omega = (2.0 / nt as f64) * (2.0 * std::f64::consts::PI / np as f64);
        for i in 0..nt {
            let mu = -1.0 + 2.0 * (i as f32 + 0.5) / nt as f32;
            let s = (1.0 - mu * mu).sqrt();
            for j in 0..np {
                let phi = 2.0 * PI * (j as f32 + 0.5) / np as f32;
                f(Vec3::new(s * phi.cos(), s * phi.sin(), mu), d_omega);
            }
        }
    }

    /// The sampled weights, histogrammed by the cosine of the new direction, equal the
    /// quadrature of `eval |n.wo|` over the same bands: from outside and from inside (total
    /// internal reflection included), at normal and oblique arrival.
    #[test]
    fn sampling_agrees_with_evaluation() {
        let n = Vec3::Z;
        let bands = 16;
        for (eta, roughness) in [(1.3f32, 0.5f32), (1.0 / 1.3, 0.5), (1.5, 0.3)] {
            for theta in [0.1f32, 0.9, 1.3] {
                let wi = Vec3::new(theta.sin(), 0.0, theta.cos());
                let mut rng = Pcg32::new(9, 1);
                let count = 400_000;
                let mut sampled = vec![0.0f64; bands];
                for _ in 0..count {
                    if let Some(s) =
                        sample(n, wi, eta, roughness, [rng.f32(), rng.f32(), rng.f32()])
                    {
                        let k = (((s.wo.z + 1.0) * 0.5 * bands as f32) as usize).min(bands - 1);
                        sampled[k] += s.weight as f64 / count as f64;
                    }
                }
                let mut quadrature = vec![0.0f64; bands];
                over_sphere(1600, 400, |wo, d_omega| {
                    let k = (((wo.z + 1.0) * 0.5 * bands as f32) as usize).min(bands - 1);
                    quadrature[k] +=
                        (eval(n, wi, wo, eta, roughness) * wo.z.abs()) as f64 * d_omega;
                });
                let total: f64 = quadrature.iter().sum();
                assert!(
                    total <= 1.0 + 1e-2,
                    "eta {eta} theta {theta}: albedo {total}"
                );
                for k in 0..bands {
                    let (a, b) = (sampled[k], quadrature[k]);
                    assert!(
                        (a - b).abs() < 0.02 * b + 2e-3,
                        "eta {eta} theta {theta} band {k}: sampled {a}, quadrature {b}"
                    );
                }
            }
        }
    }

    /// The directions [`sample_transmission`] draws, histogrammed over cells of the sphere of
    /// directions, have the density [`transmission_pdf`] gives them: from outside and inside,
    /// at two angles, a narrower and a wide lobe; and the density integrates to at most 1.
    /// (Lobes much narrower than a cell would need a finer quadrature than the cells' 16 x 16.)
    #[test]
    fn transmission_sampling_has_its_stated_density() {
        let n = Vec3::Z;
        let (nt, np) = (48usize, 48usize);
        for (eta, roughness) in [(1.3f32, 0.45f32), (1.3, 0.7), (1.0 / 1.3, 0.5)] {
            for theta in [0.35f32, 0.8] {
                let wi = Vec3::new(theta.sin(), 0.0, theta.cos());
                let cell = |w: Vec3| {
                    let i = (((w.z + 1.0) * 0.5 * nt as f32) as usize).min(nt - 1);
                    let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
                    let j = ((phi / (2.0 * PI) * np as f32) as usize).min(np - 1);
                    i * np + j
                };
                let count = 400_000;
                let mut rng = Pcg32::new(3, 7);
                let mut sampled = vec![0.0f64; nt * np];
                for _ in 0..count {
                    if let Some((wo, pdf)) =
                        sample_transmission(n, wi, eta, roughness, [rng.f32(), rng.f32()])
                    {
                        let stated = transmission_pdf(n, wi, wo, eta, roughness);
                        assert!((pdf - stated).abs() <= 1e-4 * stated, "{pdf} vs {stated}");
                        sampled[cell(wo)] += 1.0 / count as f64;
                    }
                }
                let mut quadrature = vec![0.0f64; nt * np];
                over_sphere(nt * 16, np * 16, |wo, d_omega| {
                    quadrature[cell(wo)] +=
                        transmission_pdf(n, wi, wo, eta, roughness) as f64 * d_omega;
                });
                let total: f64 = quadrature.iter().sum();
                assert!(total <= 1.0 + 1e-2, "eta {eta} theta {theta}: {total}");
                for k in 0..nt * np {
                    let (a, b) = (sampled[k], quadrature[k]);
                    // Binomial noise of a cell holding a fraction b of the samples: 5 sigma.
                    let sigma = (b.max(1e-6) / count as f64).sqrt();
                    assert!(
                        (a - b).abs() < 5.0 * sigma + 0.03 * b + 1e-4,
                        "eta {eta} theta {theta} cell {k}: sampled {a}, density {b}"
                    );
                }
            }
        }
    }
}
