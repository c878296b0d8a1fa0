// The tabulated S_d: the WGSL twin of lucent_engine::bssrdf::tabulated (Slab::point, Slab::value,
// source_flux, dipole_exitant_flux, thin_correction, sd_tabulated), same names and order of
// operations; a test compares the two. The slabs are tabulated::gpu_slabs in a texture, two
// texels per cell: each material's cells a rectangle from texel (MaterialRaw.slab_scale.w,
// slab_offset.w), x = 2 (radial bin * (SLAB_AZIMUTH - 1) + azimuth cell) + ring, y = channel *
// (SLAB_COS_NODES - 1) + cos_i cell (the grid's counts in inc/constants.wgsl); texel 0 of a cell
// ring k, texel 1 ring k + 1, each (v[ci][j], v[ci][j + 1], v[ci + 1][j], v[ci + 1][j + 1]),
// S_d per squared length unit (docs/BSSRDF.md "The tabulated model").

#include "inc/bssrdf.wgsl"
#include "inc/constants.wgsl"

@group(0) @binding(3) var sd_slabs: texture_2d<f32>;

// Where a lookup's coordinates fall on the grid (SlabPoint): the lower node and the upper's
// weight in cos_i and in phi, and ln r.
struct TabPoint {
    cos_k: u32,
    cos_f: f32,
    phi_j: u32,
    phi_f: f32,
    ln_r: f32,
}

// The lower of two evenly spaced nodes around position v (node units, clamped to the n nodes).
fn tab_even_lower(v: f32, n: u32) -> u32 {
    return min(u32(clamp(v, 0.0, f32(n - 1u))), n - 2u);
}

const TAB_PI: f32 = 3.14159265358979;

fn tab_point(cos_i: f32, phi: f32, r: f32) -> TabPoint {
    let c = clamp(cos_i * f32(SLAB_COS_NODES - 1u), 0.0, f32(SLAB_COS_NODES - 1u));
    let k = tab_even_lower(c, SLAB_COS_NODES);
    let v = clamp(phi / TAB_PI * f32(SLAB_AZIMUTH) - 0.5, 0.0, f32(SLAB_AZIMUTH - 1u));
    let j = tab_even_lower(v, SLAB_AZIMUTH);
    return TabPoint(k, c - f32(k), j, v - f32(j), log(max(r, 1e-30)));
}

// One ring of a cell, bilinear in cos_i and phi.
fn tab_ring(v: vec4<f32>, p: TabPoint) -> f32 {
    let row_a = v.x * (1.0 - p.phi_f) + v.y * p.phi_f;
    let row_b = v.z * (1.0 - p.phi_f) + v.w * p.phi_f;
    return row_a * (1.0 - p.cos_f) + row_b * p.cos_f;
}

// S_d of channel c at p (Slab::value), from the material's rectangle origin and the channel's
// radial scale and offset: the cell around r, bilinear in cos_i and phi at its two rings,
// log-linear between them, linear where one of them is 0.
fn tab_value(origin: vec2<u32>, c: u32, scale: f32, offset: f32, p: TabPoint) -> f32 {
    let u = p.ln_r * scale + offset;
    if (!(u < f32(SLAB_RADIAL))) {
        return 0.0;
    }
    let t = max(u - 0.5, 0.0);
    let k0 = min(u32(t), SLAB_RADIAL - 1u);
    let fk = t - f32(k0);
    let x = origin.x + 2u * (k0 * (SLAB_AZIMUTH - 1u) + p.phi_j);
    let y = origin.y + c * (SLAB_COS_NODES - 1u) + p.cos_k;
    let near = tab_ring(textureLoad(sd_slabs, vec2<u32>(x, y), 0), p);
    let far = tab_ring(textureLoad(sd_slabs, vec2<u32>(x + 1u, y), 0), p);
    if (near > 0.0 && far > 0.0) {
        return near * pow(far / near, fk);
    }
    return near * (1.0 - fk) + far * fk;
}

// The largest thin_correction factor (MAX_THIN_CORRECTION): keeps S_d finite where xo comes
// close to the dipole's real source.
const TAB_MAX_THIN_CORRECTION: f32 = 100.0;

// One diffusion source's exitant flux at xo, up to alpha' / (4 pi), from d2 = |xo - xs|^2 and
// t = (xo - xs) . no: t (1 + sigma_tr d) exp(-sigma_tr d) / d^3.
fn tab_source_flux(sigma_tr: f32, z_r: f32, d2: f32, t: f32) -> f32 {
    // d > 0 even where xo meets a source (a part thinner than z_r); d2 >= 0 despite rounding.
    let d = max(sqrt(max(d2, 0.0)), 1e-3 * z_r);
    return t * (1.0 + sigma_tr * d) * exp(-sigma_tr * d) / (d * d * d);
}

// The geometry of x = xo - xi that the exitant flux reads (FluxGeometry).
struct TabFluxGeometry {
    r2: f32,
    x_ni: f32,
    x_no: f32,
    ni_no: f32,
}

// The diffusion exitant flux at xo through no, up to alpha' / (4 pi) (dipole_exitant_flux): the
// standard dipole of Jensen et al. 2001 (real source z_r below xi, negative image z_v above it),
// plus both mirrored with signs reversed in xo's own extrapolated boundary (h = (z_v - z_r) / 2
// outside xo), weighted by (1 - ni . no) / 2; for q = xo - xs the mirror's |q'|^2 = |q|^2 +
// 4 h (q . no + h) and q' . no = -(q . no) - 2 h.
fn tab_dipole_exitant_flux(sigma_tr: f32, z_r: f32, z_v: f32, g: TabFluxGeometry) -> f32 {
    let h = 0.5 * (z_v - z_r);
    let real_d2 = g.r2 + z_r * (2.0 * g.x_ni + z_r);
    let real_t = g.x_no + z_r * g.ni_no;
    let image_d2 = g.r2 - z_v * (2.0 * g.x_ni - z_v);
    let image_t = g.x_no - z_v * g.ni_no;
    let dipole = tab_source_flux(sigma_tr, z_r, real_d2, real_t)
        - tab_source_flux(sigma_tr, z_r, image_d2, image_t);
    let weight = 0.5 * (1.0 - g.ni_no);
    if (weight > 0.0) {
        let at_xo = tab_source_flux(sigma_tr, z_r, image_d2 + 4.0 * h * (image_t + h), -image_t - 2.0 * h)
            - tab_source_flux(sigma_tr, z_r, real_d2 + 4.0 * h * (real_t + h), -real_t - 2.0 * h);
        return dipole + weight * at_xo;
    }
    return dipole;
}

// The geometry's factor on the half-space table's value for one channel (thin_correction): the
// dipole's flux at the true xo through no over that at xo moved onto xi's tangent plane at the
// same chord, applied to the multiply scattered fraction alpha_p.
fn tab_thin_correction(sigma_tr: f32, z_r: f32, z_v: f32, alpha_p: f32, g: TabFluxGeometry) -> f32 {
    let plane = tab_dipole_exitant_flux(sigma_tr, z_r, z_v, TabFluxGeometry(g.r2, 0.0, 0.0, 1.0));
    if (!(plane > 0.0)) {
        return 1.0;
    }
    let ratio = min(max(tab_dipole_exitant_flux(sigma_tr, z_r, z_v, g), 0.0) / plane, TAB_MAX_THIN_CORRECTION);
    return 1.0 + alpha_p * (ratio - 1.0);
}

// Tabulated S_d(x_i, w_i; x_o) per channel, Fresnel factors excluded: the material's slab at the
// chord, the angle of incidence and the azimuth in xi's tangent plane, times tab_thin_correction
// where xo and no leave that plane.
fn sd_tabulated(m: MaterialRaw, xi: vec3<f32>, ni: vec3<f32>, wi: vec3<f32>, xo: vec3<f32>, no: vec3<f32>) -> vec3<f32> {
    let x = xo - xi;
    let r2 = dot(x, x);
    let r = sqrt(r2);
    let cos_i = clamp(dot(wi, ni), 0.0, 1.0);
    // Azimuth in the tangent plane at x_i from the direction the refracted light travels.
    let x_ni = dot(x, ni);
    let forward = ni * cos_i - wi;
    let across = x - ni * x_ni;
    let lengths = length(forward) * length(across);
    var phi = 0.5 * TAB_PI;
    if (lengths > 1e-12 * (1.0 + r2)) {
        phi = acos(clamp(dot(forward, across) / lengths, -1.0, 1.0));
    }
    let p = tab_point(cos_i, phi, r);
    let first = vec2<u32>(u32(m.slab_scale.w), u32(m.slab_offset.w));
    let g = TabFluxGeometry(r2, x_ni, dot(x, no), dot(ni, no));
    return vec3<f32>(
        tab_value(first, 0u, m.slab_scale.x, m.slab_offset.x, p) * tab_thin_correction(m.sigma_tr.x, m.z_r.x, m.z_v.x, m.alpha_p.x, g),
        tab_value(first, 1u, m.slab_scale.y, m.slab_offset.y, p) * tab_thin_correction(m.sigma_tr.y, m.z_r.y, m.z_v.y, m.alpha_p.y, g),
        tab_value(first, 2u, m.slab_scale.z, m.slab_offset.z, p) * tab_thin_correction(m.sigma_tr.z, m.z_r.z, m.z_v.z, m.alpha_p.z, g),
    );
}
