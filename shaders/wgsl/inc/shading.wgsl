// Surface shading, the WGSL twin of lucent_engine::shading (same names, same order): the
// Lambertian BRDF of opaque objects and the GGX specular BRDF of translucent ones. Vectors are
// unit vectors pointing away from the surface; reflected radiance is
// brdf * E * max(0, n . wl) * visibility.

#include "inc/fresnel.wgsl"

const MIN_ALPHA: f32 = 1e-3;

fn lambert(albedo: vec3<f32>) -> vec3<f32> {
    return albedo / 3.14159265358979;
}

// GGX normal distribution (Walter et al. 2007, eq. 33).
fn ggx_d(n_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let t = n_h * n_h * (a2 - 1.0) + 1.0;
    return a2 / (3.14159265358979 * t * t);
}

// Smith masking for one direction under GGX (Walter et al. 2007, eq. 34).
fn smith_g1(n_v: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    return 2.0 * n_v / (n_v + sqrt(a2 + (1.0 - a2) * n_v * n_v));
}

// D G F / (4 (n.wo) (n.wl)) with alpha = roughness^2 and F = fresnel_r(h . wo, eta).
fn specular(n: vec3<f32>, wo: vec3<f32>, wl: vec3<f32>, roughness: f32, eta: f32) -> f32 {
    let n_o = dot(n, wo);
    let n_l = dot(n, wl);
    if (n_o <= 0.0 || n_l <= 0.0) {
        return 0.0;
    }
    let h = normalize(wo + wl);
    let alpha = max(roughness * roughness, MIN_ALPHA);
    let d = ggx_d(dot(n, h), alpha);
    let g = smith_g1(n_o, alpha) * smith_g1(n_l, alpha);
    let f = fresnel_r(clamp(dot(h, wo), 0.0, 1.0), eta);
    return d * g * f / (4.0 * n_o * n_l);
}
