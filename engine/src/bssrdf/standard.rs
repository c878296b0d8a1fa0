//! The standard dipole of Jensen et al. 2001 (METHOD.md section 4), kept for comparison.
//! WGSL twin: `sd_standard` in `shaders/wgsl/inc/bssrdf.wgsl`.

use super::MaterialRaw;
use glam::Vec3;

/// Diffuse Fresnel reflectance fit `F_dr(eta)` (Jensen et al. 2001, eq. 5 of the paper's
/// appendix; METHOD.md section 4).
pub fn standard_fdr(eta: f32) -> f32 {
    -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta
}

/// One channel of `R_d(r)`: real source at depth `z_r`, virtual source at height `z_v`.
fn rd_channel(alpha_p: f32, sigma_tr: f32, z_r: f32, z_v: f32, r2: f32) -> f32 {
    let d_r = (r2 + z_r * z_r).sqrt();
    let d_v = (r2 + z_v * z_v).sqrt();
    let real = z_r * (sigma_tr * d_r + 1.0) * (-sigma_tr * d_r).exp() / (d_r * d_r * d_r);
    let virt = z_v * (sigma_tr * d_v + 1.0) * (-sigma_tr * d_v).exp() / (d_v * d_v * d_v);
    alpha_p / (4.0 * std::f32::consts::PI) * (real + virt)
}

/// Standard dipole `S_d = R_d(|x_o - x_i|) / pi` per channel (mm^-2 sr^-1 for mm inputs).
pub fn sd_standard(m: &MaterialRaw, xi: Vec3, xo: Vec3) -> Vec3 {
    let x = xo - xi;
    let r2 = x.dot(x);
    let c = |k: usize| {
        rd_channel(m.alpha_p[k], m.sigma_tr[k], m.z_r[k], m.z_v[k], r2) / std::f32::consts::PI
    };
    Vec3::new(c(0), c(1), c(2))
}

/// Closed-form total diffuse reflectance of the standard dipole, the plane integral of `R_d`
/// (Jensen et al. 2001; METHOD.md section 4), for reduced albedo `alpha_p` and index `eta`.
pub fn standard_r_total(alpha_p: f64, eta: f64) -> f64 {
    let f_dr = standard_fdr(eta as f32) as f64;
    let a = (1.0 + f_dr) / (1.0 - f_dr);
    let s = (3.0 * (1.0 - alpha_p)).sqrt();
    0.5 * alpha_p * (1.0 + (-(4.0 / 3.0) * a * s).exp()) * (-s).exp()
}
