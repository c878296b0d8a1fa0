//! The directional dipole of Frisvad, Hachisuka and Kjeldsen 2014 (METHOD.md section 3).
//! WGSL twin: `sd_directional` in `shaders/wgsl/inc/bssrdf.wgsl` (same names, same order).

use super::MaterialRaw;
use glam::Vec3;

/// Constants of one colour channel.
struct Channel {
    d: f32,
    de: f32,
    sigma_tr: f32,
    sigma_t: f32,
}

/// `S'(X, w, R)` of METHOD.md section 3, given the dot products `X . w`, `w . n_o`, `X . n_o`
/// (true vectors) and the corrected distance `R` (which enters only the scalar terms).
fn s_prime(m: &MaterialRaw, ch: &Channel, xw: f32, wn: f32, xn: f32, r: f32) -> f32 {
    let c_phi = m.fresnel[1];
    let c_e = m.fresnel[2];
    let norm = m.misc[0];
    let str_ = ch.sigma_tr * r;
    let one_str = 1.0 + str_;
    let r2 = r * r;
    let pi = std::f32::consts::PI;
    let fluence = c_phi * (r2 / ch.d + 3.0 * one_str * xw);
    let flux = c_e
        * (3.0 * ch.d * one_str * wn
            - (one_str + 3.0 * ch.d * (3.0 * one_str + str_ * str_) * xw / r2) * xn);
    norm / (4.0 * pi * pi) * (-str_).exp() / (r2 * r) * (fluence - flux)
}

/// One channel of `S_d = max(0, S'(x, w12, d_r) - S'(X_v, w_v, d_v))`.
#[allow(clippy::too_many_arguments)]
fn sd_channel(
    m: &MaterialRaw,
    ch: &Channel,
    x: Vec3,
    r2: f32,
    w12: Vec3,
    ni_star: Vec3,
    w_v: Vec3,
    no: Vec3,
) -> f32 {
    let a = m.fresnel[3];
    let r_min = m.misc[1];
    let mu0 = -no.dot(w12);
    let xw12 = x.dot(w12);
    let cos_beta = -((r2 - xw12 * xw12).max(0.0) / (r2 + ch.de * ch.de)).sqrt();
    // Front-lit: the distance to the real source corrected for the ray's direction; back-lit
    // (mu0 <= 0, x_o's normal faces away from the refracted ray): one mean free path.
    let dr2 = if mu0 > 0.0 {
        r2 + ch.d * mu0 * (ch.d * mu0 - 2.0 * ch.de * cos_beta)
    } else {
        r2 + 1.0 / (3.0 * ch.sigma_t * 3.0 * ch.sigma_t)
    };
    let d_r = dr2.sqrt().max(r_min);
    // Virtual source x_v = x_i + 2 A de n_i*, so X_v = x_o - x_v = x - 2 A de n_i*.
    let xv = x - ni_star * (2.0 * a * ch.de);
    let d_v = xv.length().max(r_min);
    let real = s_prime(m, ch, xw12, w12.dot(no), x.dot(no), d_r);
    let virt = s_prime(m, ch, xv.dot(w_v), w_v.dot(no), xv.dot(no), d_v);
    (real - virt).max(0.0)
}

/// Directional dipole `S_d(x_i, w_i; x_o)` per channel (mm^-2 sr^-1 for mm inputs), Fresnel
/// factors excluded. `w_i` points from `x_i` towards the light; `n_i`, `n_o` are outward unit
/// normals.
pub fn sd_directional(m: &MaterialRaw, xi: Vec3, ni: Vec3, wi: Vec3, xo: Vec3, no: Vec3) -> Vec3 {
    let eta = m.fresnel[0];
    let r_min = m.misc[1];
    let x = xo - xi;
    let r2 = x.dot(x);
    // Refracted ray w12 (into the medium). It is a unit vector for either sign of w_i . n_i;
    // the clamp only guards total internal reflection when eta < 1.
    let inv_eta = 1.0 / eta;
    let cos_i = wi.dot(ni);
    let w12 = inv_eta * (cos_i * ni - wi)
        - ni * (1.0 - inv_eta * inv_eta * (1.0 - cos_i * cos_i))
            .max(0.0)
            .sqrt();
    // Modified tangent-plane normal n_i* = normalize(x) x normalize(n_i x x); it is undefined
    // when r ~ 0 or x is parallel to n_i, where n_i itself is used.
    let nx = ni.cross(x);
    let ni_star = if r2 > r_min * r_min && nx.dot(nx) > 1e-12 * r2 {
        x.normalize().cross(nx.normalize())
    } else {
        ni
    };
    let w_v = w12 - 2.0 * w12.dot(ni_star) * ni_star;
    let channel = |k: usize| Channel {
        d: m.d[k],
        de: m.de[k],
        sigma_tr: m.sigma_tr[k],
        sigma_t: m.sigma_t[k],
    };
    Vec3::new(
        sd_channel(m, &channel(0), x, r2, w12, ni_star, w_v, no),
        sd_channel(m, &channel(1), x, r2, w12, ni_star, w_v, no),
        sd_channel(m, &channel(2), x, r2, w12, ni_star, w_v, no),
    )
}
