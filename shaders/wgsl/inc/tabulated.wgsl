// The tabulated S_d: the WGSL twin of lucent_engine::bssrdf::tabulated (Table::eval,
// Table::slice_value, dipole_exitant_flux, thin_correction, any_tangent, sd_tabulated; the
// mirror closure is tab_mirror), same names and order of operations; a test compares the
// two. The table is Table::gpu_words in a storage buffer: a header of eight words (node counts
// of eta, s and cos_i, radial and azimuth bins, inner, outer_mfp, outer_ranges), the three axes'
// nodes, then the values [eta][s][cos_i][radial][azimuth] (S_d / alpha' per squared mean free
// path; docs/BSSRDF.md "The tabulated model").

#include "inc/bssrdf.wgsl"

@group(0) @binding(3) var<storage, read> sd_table: array<f32>;

const TAB_PI: f32 = 3.14159265358979;
// Words before the nodes.
const TAB_HEADER: u32 = 8u;

// Where x falls between the n nodes from word `first`: the lower node and the upper's weight.
struct TabBracket {
    k: u32,
    f: f32,
}

fn tab_bracket(first: u32, n: u32, x: f32) -> TabBracket {
    if (n == 1u || x <= sd_table[first]) {
        return TabBracket(0u, 0.0);
    }
    if (x >= sd_table[first + n - 1u]) {
        return TabBracket(n - 2u, 1.0);
    }
    var k = 0u;
    for (var i = 1u; i + 1u < n; i += 1u) {
        if (sd_table[first + i] <= x) {
            k = i;
        }
    }
    let lo = sd_table[first + k];
    return TabBracket(k, (x - lo) / (sd_table[first + k + 1u] - lo));
}

// Outer edge of the radial grid of albedo node s, in mean free paths.
fn tab_outer(s: f32) -> f32 {
    return sd_table[6] + sd_table[7] / (sqrt(3.0) * s);
}

// The radial bin position of r (mean free paths) on the grid of albedo node s, in bin units.
fn tab_radial_position(s: f32, r_in: f32) -> f32 {
    let inner = sd_table[5];
    let r = max(r_in, inner * 1e-3);
    return log(r / inner) / log(tab_outer(s) / inner) * sd_table[3];
}

fn tab_at(start: u32, k: u32, j: u32, nr: u32, np: u32) -> f32 {
    if (k < nr) {
        return sd_table[start + k * np + j];
    }
    return 0.0;
}

// One slice's value at radial position u and azimuth phi in [0, pi]: log-linear in r and linear
// in phi between bin centres, constant inside the first centre, zero from the outer edge.
fn tab_slice_value(start: u32, u: f32, phi: f32) -> f32 {
    let nr = u32(sd_table[3]);
    let np = u32(sd_table[4]);
    if (u >= f32(nr)) {
        return 0.0;
    }
    let t = max(u - 0.5, 0.0);
    let k0 = min(u32(t), nr - 1u);
    let fk = t - f32(k0);
    let v = clamp(phi / TAB_PI * f32(np) - 0.5, 0.0, f32(np - 1u));
    let j0 = min(u32(v), np - 1u);
    let j1 = min(j0 + 1u, np - 1u);
    let fj = v - f32(j0);
    let near = tab_at(start, k0, j0, nr, np) * (1.0 - fj) + tab_at(start, k0, j1, nr, np) * fj;
    let far = tab_at(start, k0 + 1u, j0, nr, np) * (1.0 - fj) + tab_at(start, k0 + 1u, j1, nr, np) * fj;
    if (near > 0.0 && far > 0.0) {
        return near * pow(far / near, fk);
    }
    return near * (1.0 - fk) + far * fk;
}

// S_d per squared mean free path at distance r (mean free paths) and azimuth phi for light
// entering at cos_i into a medium of reduced albedo alpha and index eta (clamped to the table).
fn tab_eval(eta: f32, alpha_in: f32, cos_i: f32, r: f32, phi: f32) -> f32 {
    let ne = u32(sd_table[0]);
    let ns = u32(sd_table[1]);
    let nc = u32(sd_table[2]);
    let len = u32(sd_table[3]) * u32(sd_table[4]);
    let alpha = clamp(alpha_in, 0.0, 1.0);
    let s = sqrt(1.0 - alpha);
    let eb = tab_bracket(TAB_HEADER, ne, eta);
    let ab = tab_bracket(TAB_HEADER + ne, ns, s);
    let cb = tab_bracket(TAB_HEADER + ne + ns, nc, cos_i);
    let values = TAB_HEADER + ne + ns + nc;
    var sum = 0.0;
    for (var de = 0u; de < 2u; de += 1u) {
        let we = select(1.0 - eb.f, eb.f, de == 1u);
        for (var da = 0u; da < 2u; da += 1u) {
            let wa = select(1.0 - ab.f, ab.f, da == 1u);
            let a = min(ab.k + da, ns - 1u);
            let u = tab_radial_position(sd_table[TAB_HEADER + ne + a], r);
            for (var dc = 0u; dc < 2u; dc += 1u) {
                let wc = select(1.0 - cb.f, cb.f, dc == 1u);
                let w = we * wa * wc;
                if (w > 0.0) {
                    let e = min(eb.k + de, ne - 1u);
                    let c = min(cb.k + dc, nc - 1u);
                    sum += w * tab_slice_value(values + ((e * ns + a) * nc + c) * len, u, phi);
                }
            }
        }
    }
    return sum * alpha;
}

// S_d of one channel: reduced extinction 1 / z_r, reduced albedo alpha_p.
fn tab_channel(eta: f32, z_r: f32, alpha_p: f32, cos_i: f32, r: f32, phi: f32) -> f32 {
    let sigma_t_p = 1.0 / z_r;
    return sigma_t_p * sigma_t_p * tab_eval(eta, alpha_p, cos_i, r * sigma_t_p, phi);
}

// The largest thin_correction factor (MAX_THIN_CORRECTION): keeps S_d finite where x_o comes
// close to the dipole's real source.
const TAB_MAX_THIN_CORRECTION: f32 = 100.0;

// The diffusion exitant flux at xo through a surface of outward normal no, up to alpha' / (4 pi)
// (dipole_exitant_flux): the standard dipole of Jensen et al. 2001 (real source z_r below xi,
// negative image z_v above it), each source (xo - xs) . no (1 + sigma_tr d) exp(-sigma_tr d) /
// d^3, plus both mirrored with signs reversed in xo's own extrapolated boundary, weighted by
// (1 - ni . no) / 2.
fn tab_dipole_source(xo: vec3<f32>, no: vec3<f32>, xs: vec3<f32>, sign: f32, sigma_tr: f32, z_r: f32) -> f32 {
    let to = xo - xs;
    // d > 0 even where xo meets a source (a part thinner than z_r).
    let d = max(length(to), 1e-3 * z_r);
    return sign * dot(to, no) * (1.0 + sigma_tr * d) * exp(-sigma_tr * d) / (d * d * d);
}

// xs mirrored in the plane through `boundary` of normal no.
fn tab_mirror(xs: vec3<f32>, boundary: vec3<f32>, no: vec3<f32>) -> vec3<f32> {
    return xs + no * (2.0 * dot(boundary - xs, no));
}

fn tab_dipole_exitant_flux(sigma_tr: f32, z_r: f32, z_v: f32, xi: vec3<f32>, ni: vec3<f32>, xo: vec3<f32>, no: vec3<f32>) -> f32 {
    let real = xi - ni * z_r;
    let image = xi + ni * z_v;
    let boundary = xo + no * (0.5 * (z_v - z_r));
    let dipole = tab_dipole_source(xo, no, real, 1.0, sigma_tr, z_r)
        + tab_dipole_source(xo, no, image, -1.0, sigma_tr, z_r);
    let at_xo = tab_dipole_source(xo, no, tab_mirror(real, boundary, no), -1.0, sigma_tr, z_r)
        + tab_dipole_source(xo, no, tab_mirror(image, boundary, no), 1.0, sigma_tr, z_r);
    return dipole + 0.5 * (1.0 - dot(ni, no)) * at_xo;
}

// The geometry's factor on the half-space table's value for one channel: the dipole's flux at
// the true xo through no over that at on_plane (xo moved onto xi's tangent plane), applied to the
// multiply scattered fraction alpha'.
fn tab_thin_correction(sigma_tr: f32, z_r: f32, z_v: f32, alpha_p: f32, xi: vec3<f32>, ni: vec3<f32>, xo: vec3<f32>, no: vec3<f32>, on_plane: vec3<f32>) -> f32 {
    let plane = tab_dipole_exitant_flux(sigma_tr, z_r, z_v, xi, ni, on_plane, ni);
    if (!(plane > 0.0)) {
        return 1.0;
    }
    let ratio = min(max(tab_dipole_exitant_flux(sigma_tr, z_r, z_v, xi, ni, xo, no), 0.0) / plane, TAB_MAX_THIN_CORRECTION);
    return 1.0 + alpha_p * (ratio - 1.0);
}

// A unit vector perpendicular to the unit vector n (Duff et al. 2017), n.z = 0 taken as positive.
fn tab_any_tangent(n: vec3<f32>) -> vec3<f32> {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    return vec3<f32>(n.x * n.y * a, sign + n.y * n.y * a, -n.y);
}

// Tabulated S_d(x_i, w_i; x_o) per channel, Fresnel factors excluded: the half-space table times
// tab_thin_correction where xo and no leave xi's tangent plane.
fn sd_tabulated(m: MaterialRaw, xi: vec3<f32>, ni: vec3<f32>, wi: vec3<f32>, xo: vec3<f32>, no: vec3<f32>) -> vec3<f32> {
    let x = xo - xi;
    let r = length(x);
    let cos_i = clamp(dot(wi, ni), 0.0, 1.0);
    // Azimuth in the tangent plane at x_i from the direction the refracted light travels.
    let forward = ni * cos_i - wi;
    let across = x - ni * dot(x, ni);
    let lengths = length(forward) * length(across);
    var phi = 0.5 * TAB_PI;
    if (lengths > 1e-12 * (1.0 + r * r)) {
        phi = acos(clamp(dot(forward, across) / lengths, -1.0, 1.0));
    }
    // xo moved onto the tangent plane at the same chord and azimuth.
    let across_len = length(across);
    var tangent = tab_any_tangent(ni);
    if (across_len > 1e-6 * r) {
        tangent = across / across_len;
    }
    let on_plane = xi + tangent * r;
    let eta = m.fresnel.x;
    let sd = vec3<f32>(
        tab_channel(eta, m.z_r.x, m.alpha_p.x, cos_i, r, phi),
        tab_channel(eta, m.z_r.y, m.alpha_p.y, cos_i, r, phi),
        tab_channel(eta, m.z_r.z, m.alpha_p.z, cos_i, r, phi),
    );
    return sd * vec3<f32>(
        tab_thin_correction(m.sigma_tr.x, m.z_r.x, m.z_v.x, m.alpha_p.x, xi, ni, xo, no, on_plane),
        tab_thin_correction(m.sigma_tr.y, m.z_r.y, m.z_v.y, m.alpha_p.y, xi, ni, xo, no, on_plane),
        tab_thin_correction(m.sigma_tr.z, m.z_r.z, m.z_v.z, m.alpha_p.z, xi, ni, xo, no, on_plane),
    );
}
