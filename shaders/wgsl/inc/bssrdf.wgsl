// The BSSRDF diffusion term S_d: the WGSL twin of lucent_engine::bssrdf (directional dipole of
// Frisvad et al. 2014, METHOD.md section 3; standard dipole of Jensen et al. 2001, section 4).
// Same names and same order of operations as the CPU code; a test compares the two.
// w_i points from x_i towards the light; normals are outward unit vectors; Fresnel factors are
// excluded.

#include "inc/fresnel.wgsl"
#include "inc/constants.wgsl"

const BSSRDF_PI: f32 = 3.14159265358979;

// Per-material constants, filled by MaterialRaw::new on the CPU (xyz = RGB where per channel).
struct MaterialRaw {
    sigma_tr: vec4<f32>,
    d: vec4<f32>,
    de: vec4<f32>,
    sigma_t: vec4<f32>,
    alpha_p: vec4<f32>,
    z_r: vec4<f32>,
    z_v: vec4<f32>,
    // (eta, C_phi(eta), C_E(eta), A)
    fresnel: vec4<f32>,
    // (norm = 1 / (4 C_phi(1 / eta)), r_min, sampling sigma, 0)
    misc: vec4<f32>,
    // The channels' weights of the disk sampler's mixture where x_o is not lit (xyz), per
    // material (lucent_engine::bssrdf::channel_mix).
    disk_mix: vec4<f32>,
    // The tabulated model's slab (inc/tabulated.wgsl): the channels' radial scales (xyz) and the
    // column of the material's first cell in the slab texture (w); the radial offsets (xyz) and
    // its row (w).
    slab_scale: vec4<f32>,
    slab_offset: vec4<f32>,
    // The Henyey-Greenstein asymmetry (xyz); only the slab's construction on the CPU reads it.
    g: vec4<f32>,
}

// Constants of one colour channel.
struct BssrdfChannel {
    d: f32,
    de: f32,
    sigma_tr: f32,
    sigma_t: f32,
}

// S'(X, w, R) from the dot products X.w, w.n_o, X.n_o (true vectors) and the corrected distance R.
fn bssrdf_s_prime(m: MaterialRaw, ch: BssrdfChannel, xw: f32, wn: f32, xn: f32, r: f32) -> f32 {
    let c_phi = m.fresnel.y;
    let c_e = m.fresnel.z;
    let norm = m.misc.x;
    let str_ = ch.sigma_tr * r;
    let one_str = 1.0 + str_;
    let r2 = r * r;
    let fluence = c_phi * (r2 / ch.d + 3.0 * one_str * xw);
    let flux = c_e
        * (3.0 * ch.d * one_str * wn
            - (one_str + 3.0 * ch.d * (3.0 * one_str + str_ * str_) * xw / r2) * xn);
    return norm / (4.0 * BSSRDF_PI * BSSRDF_PI) * exp(-str_) / (r2 * r) * (fluence - flux);
}

// One channel of S_d = max(0, S'(x, w12, d_r) - S'(X_v, w_v, d_v)).
fn bssrdf_sd_channel(
    m: MaterialRaw,
    ch: BssrdfChannel,
    x: vec3<f32>,
    r2: f32,
    w12: vec3<f32>,
    ni_star: vec3<f32>,
    w_v: vec3<f32>,
    no: vec3<f32>,
) -> f32 {
    let a = m.fresnel.w;
    let r_min = m.misc.y;
    let mu0 = -dot(no, w12);
    let xw12 = dot(x, w12);
    let cos_beta = -sqrt(max(r2 - xw12 * xw12, 0.0) / (r2 + ch.de * ch.de));
    // Front-lit: distance corrected for the ray's direction; back-lit: one mean free path.
    var dr2: f32;
    if (mu0 > 0.0) {
        dr2 = r2 + ch.d * mu0 * (ch.d * mu0 - 2.0 * ch.de * cos_beta);
    } else {
        dr2 = r2 + 1.0 / (3.0 * ch.sigma_t * 3.0 * ch.sigma_t);
    }
    let d_r = max(sqrt(dr2), r_min);
    // Virtual source x_v = x_i + 2 A de n_i*, so X_v = x - 2 A de n_i*.
    let xv = x - ni_star * (2.0 * a * ch.de);
    let d_v = max(length(xv), r_min);
    let real = bssrdf_s_prime(m, ch, xw12, dot(w12, no), dot(x, no), d_r);
    let virt = bssrdf_s_prime(m, ch, dot(xv, w_v), dot(w_v, no), dot(xv, no), d_v);
    return max(real - virt, 0.0);
}

// Directional dipole S_d(x_i, w_i; x_o) per channel.
fn sd_directional(
    m: MaterialRaw,
    xi: vec3<f32>,
    ni: vec3<f32>,
    wi: vec3<f32>,
    xo: vec3<f32>,
    no: vec3<f32>,
) -> vec3<f32> {
    let eta = m.fresnel.x;
    let r_min = m.misc.y;
    let x = xo - xi;
    let r2 = dot(x, x);
    // Refracted ray w12 (into the medium); the clamp only guards total internal reflection.
    let inv_eta = 1.0 / eta;
    let cos_i = dot(wi, ni);
    let w12 = inv_eta * (cos_i * ni - wi)
        - ni * sqrt(max(1.0 - inv_eta * inv_eta * (1.0 - cos_i * cos_i), 0.0));
    // Modified tangent-plane normal; n_i where it is undefined (r ~ 0 or x parallel to n_i).
    let nx = cross(ni, x);
    var ni_star = ni;
    if (r2 > r_min * r_min && dot(nx, nx) > 1e-12 * r2) {
        ni_star = cross(normalize(x), normalize(nx));
    }
    let w_v = w12 - 2.0 * dot(w12, ni_star) * ni_star;
    let ch_r = BssrdfChannel(m.d.x, m.de.x, m.sigma_tr.x, m.sigma_t.x);
    let ch_g = BssrdfChannel(m.d.y, m.de.y, m.sigma_tr.y, m.sigma_t.y);
    let ch_b = BssrdfChannel(m.d.z, m.de.z, m.sigma_tr.z, m.sigma_t.z);
    return vec3<f32>(
        bssrdf_sd_channel(m, ch_r, x, r2, w12, ni_star, w_v, no),
        bssrdf_sd_channel(m, ch_g, x, r2, w12, ni_star, w_v, no),
        bssrdf_sd_channel(m, ch_b, x, r2, w12, ni_star, w_v, no),
    );
}

// One channel of the standard dipole's R_d(r).
fn bssrdf_rd_channel(alpha_p: f32, sigma_tr: f32, z_r: f32, z_v: f32, r2: f32) -> f32 {
    let d_r = sqrt(r2 + z_r * z_r);
    let d_v = sqrt(r2 + z_v * z_v);
    let real = z_r * (sigma_tr * d_r + 1.0) * exp(-sigma_tr * d_r) / (d_r * d_r * d_r);
    let virt = z_v * (sigma_tr * d_v + 1.0) * exp(-sigma_tr * d_v) / (d_v * d_v * d_v);
    return alpha_p / (4.0 * BSSRDF_PI) * (real + virt);
}

// Standard dipole S_d = R_d(|x_o - x_i|) / pi per channel.
fn sd_standard(m: MaterialRaw, xi: vec3<f32>, xo: vec3<f32>) -> vec3<f32> {
    let x = xo - xi;
    let r2 = dot(x, x);
    return vec3<f32>(
        bssrdf_rd_channel(m.alpha_p.x, m.sigma_tr.x, m.z_r.x, m.z_v.x, r2),
        bssrdf_rd_channel(m.alpha_p.y, m.sigma_tr.y, m.z_r.y, m.z_v.y, r2),
        bssrdf_rd_channel(m.alpha_p.z, m.sigma_tr.z, m.z_r.z, m.z_v.z, r2),
    ) / BSSRDF_PI;
}

// The sigma of the exponential disk-sampling pdf (METHOD.md section 5), clamped above zero.
fn sampling_sigma(m: MaterialRaw) -> f32 {
    return m.misc.z;
}

// The rates of the disk sampler's components (inc/disk.wgsl): each channel's sigma_tr, but never
// below the common sampling sigma (which keeps a channel with sigma_tr = 0 at a finite range), and
// the near field's 1 / z_r (the shortest mean free path), the range over which S_d falls from its
// peak at x_o's own lit surface.
fn disk_rates(m: MaterialRaw) -> vec4<f32> {
    let z_r = min(min(m.z_r.x, m.z_r.y), m.z_r.z);
    return vec4<f32>(max(m.sigma_tr.xyz, vec3<f32>(sampling_sigma(m))), 1.0 / z_r);
}

// The weights of the disk sampler's components (inc/disk.wgsl), summing to 1: the near field's
// DISK_NEAR_FIELD (inc/constants.wgsl) where x_o is lit (0 elsewhere: behind the lit surface S_d
// has no peak at x_o), the rest shared by the channels as the material's weights
// (MaterialRaw.disk_mix: each channel's share of the luminance, never below a floor).
fn disk_mix(m: MaterialRaw, lit: bool) -> vec4<f32> {
    let near = select(0.0, DISK_NEAR_FIELD, lit);
    return vec4<f32>(m.disk_mix.xyz * (1.0 - near), near);
}
