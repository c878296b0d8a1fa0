//! Surface shading shared by the real-time renderer and the CPU reference renderer: the
//! Lambertian term of opaque objects, the GGX specular reflection of translucent ones and the
//! incident light of each light kind. The WGSL twin is `shaders/wgsl/inc/shading.wgsl` (same
//! names, same order); both renderers must shade with exactly these formulas so that their
//! images can be compared.
//!
//! Conventions: every vector is a unit vector pointing away from the surface point (`n` the
//! outward normal, `wo` towards the viewer, `wl` towards the light). Reflected radiance is
//! `brdf * E * max(0, n . wl) * visibility`, with `E` the irradiance perpendicular to `wl`.

use crate::bssrdf::fresnel_r;
use crate::extract::LightData;
use glam::Vec3;
use std::f32::consts::PI;

/// Smallest GGX alpha: a perfect mirror (roughness 0) reflects a delta light into a single
/// direction, which neither renderer can resolve, so it is drawn as a very sharp lobe instead.
pub const MIN_ALPHA: f32 = 1e-3;

/// Lambertian BRDF, `albedo / pi` (1/sr).
pub fn lambert(albedo: Vec3) -> Vec3 {
    albedo / PI
}

/// GGX normal distribution (Walter et al. 2007, eq. 33) for `n_h = n . h`.
pub fn ggx_d(n_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let t = n_h * n_h * (a2 - 1.0) + 1.0;
    a2 / (PI * t * t)
}

/// Smith masking for one direction under GGX (Walter et al. 2007, eq. 34), `n_v = n . v > 0`.
pub fn smith_g1(n_v: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    2.0 * n_v / (n_v + (a2 + (1.0 - a2) * n_v * n_v).sqrt())
}

/// Specular BRDF of a dielectric surface of relative index `eta` (1/sr): the microfacet model
/// `D G F / (4 (n.wo) (n.wl))` with GGX `D`, separable Smith `G = G1(wo) G1(wl)`, the exact
/// Fresnel reflectance `fresnel_r(h . wo, eta)` and `alpha = roughness^2`. Zero when either
/// direction is below the surface.
pub fn specular(n: Vec3, wo: Vec3, wl: Vec3, roughness: f32, eta: f32) -> f32 {
    let n_o = n.dot(wo);
    let n_l = n.dot(wl);
    if n_o <= 0.0 || n_l <= 0.0 {
        return 0.0;
    }
    let h = (wo + wl).normalize();
    let alpha = (roughness * roughness).max(MIN_ALPHA);
    let d = ggx_d(n.dot(h), alpha);
    let g = smith_g1(n_o, alpha) * smith_g1(n_l, alpha);
    let f = fresnel_r(h.dot(wo).clamp(0.0, 1.0), eta);
    d * g * f / (4.0 * n_o * n_l)
}

/// Light arriving at `x` from one light: the unit direction towards the light, the irradiance
/// perpendicular to that direction, and the distance to the light (infinite for a directional
/// light). A point light of intensity `I` gives `E = I / d^2` with `d` the distance from `x`
/// (METHOD.md section 5; at a subsurface entry point `x` is `x_i`, never `x_o`).
pub fn incident(light: &LightData, x: Vec3) -> (Vec3, Vec3, f32) {
    match light {
        LightData::Directional(l) => (l.direction, l.irradiance, f32::INFINITY),
        LightData::Point(l) => {
            let to = l.position - x;
            let d2 = to.length_squared().max(1e-12);
            let d = d2.sqrt();
            (to / d, l.intensity / d2, d)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integral over the hemisphere of `f(wo, wl) (n . wl) dwl` by a midpoint rule in
    /// (cos theta, phi), fine enough for lobes of alpha >= 0.04.
    fn directional_albedo(wo: Vec3, roughness: f32, eta: f32) -> f64 {
        let n = Vec3::Z;
        let (nt, np) = (2000, 400);
        let mut sum = 0.0f64;
        for i in 0..nt {
            let c = (i as f32 + 0.5) / nt as f32;
            let s = (1.0 - c * c).sqrt();
            for j in 0..np {
                let phi = 2.0 * PI * (j as f32 + 0.5) / np as f32;
                let wl = Vec3::new(s * phi.cos(), s * phi.sin(), c);
                sum += (specular(n, wo, wl, roughness, eta) * c) as f64;
            }
        }
        sum * (2.0 * std::f64::consts::PI) / (nt * np) as f64
    }

    #[test]
    fn lambert_integrates_to_albedo() {
        // Integral of cos over the hemisphere is pi.
        let a = Vec3::new(0.2, 0.5, 0.9);
        assert!((lambert(a) * PI - a).abs().max_element() < 1e-6);
    }

    #[test]
    fn smooth_specular_reflects_normal_fresnel() {
        // A narrow lobe at normal view reflects F(0) = ((eta - 1) / (eta + 1))^2 of the light
        // (masking is negligible for a narrow lobe): 0.04 for eta = 1.5.
        let albedo = directional_albedo(Vec3::Z, 0.2, 1.5);
        let f0 = ((1.5f64 - 1.0) / 2.5).powi(2);
        assert!((albedo / f0 - 1.0).abs() < 0.03, "albedo {albedo}, F0 {f0}");
    }

    #[test]
    fn specular_conserves_energy_and_is_reciprocal() {
        for rough in [0.3, 0.6, 1.0] {
            for theta in [0.0f32, 0.6, 1.2] {
                let wo = Vec3::new(theta.sin(), 0.0, theta.cos());
                let a = directional_albedo(wo, rough, 1.3);
                assert!(a > 0.0 && a < 1.0, "rough {rough} theta {theta}: {a}");
            }
        }
        let wo = Vec3::new(0.3, -0.2, 0.9).normalize();
        let wl = Vec3::new(-0.5, 0.4, 0.6).normalize();
        let a = specular(Vec3::Z, wo, wl, 0.5, 1.3);
        let b = specular(Vec3::Z, wl, wo, 0.5, 1.3);
        assert!(a > 0.0 && (a - b).abs() < 1e-6 * a.max(1.0));
        assert_eq!(specular(Vec3::Z, wo, -wl, 0.5, 1.3), 0.0);
    }

    #[test]
    fn point_light_falls_off_with_distance_from_x() {
        let l = LightData::Point(crate::world::PointLight {
            position: Vec3::new(0.0, 0.0, 2.0),
            intensity: Vec3::splat(8.0),
        });
        let (wl, e, d) = incident(&l, Vec3::ZERO);
        assert!((wl - Vec3::Z).length() < 1e-6 && (d - 2.0).abs() < 1e-6);
        assert!((e - Vec3::splat(2.0)).abs().max_element() < 1e-6);
    }
}
