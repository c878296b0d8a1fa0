// Disk sampling of the accumulation pass (METHOD.md section 5), the WGSL twin of
// lucent_engine::sampling::Disk (same names, same order of operations; a test compares them).
//
// A point u of [0, 1)^2 becomes a point of the disk of radius R around x_o's projection. The
// radius r is the inverse at u1 of the CDF
//     F(r) = sum_k w_k (1 - e^(-sigma_k r)) / c_k,   c_k = 1 - e^(-sigma_k R'),
// a mixture of four truncated exponential pdfs (rates and weights from disk_rates and disk_mix
// in inc/bssrdf.wgsl): the three channels' ranges, weighted by each channel's expected share of
// the luminance, so that a strongly coloured medium's short-range channels are not left to the
// widest channel's pdf and a dark channel does not take the samples of a bright one, and the
// near field of S_d at x_o's own lit surface.
//
// The support: the integrand vanishes outside the object's bounding circle on the disk's plane
// (radius B, centre at distance b from the disk centre, along the angle 0), so the radius is
// truncated at R' = min(R, b + B), and on a circle of radius r > B - b the angle is drawn
// uniformly from the arc inside the bounding circle, |phi| < theta(r) with
//     cos theta(r) = (r^2 + b^2 - B^2) / (2 r b),
// theta = pi where the whole circle is inside. Because dA = r dr dphi, the area density is
// F'(r) / (2 theta(r) r), positive wherever the integrand can be (the estimator stays
// unbiased). The radius is a monotone function of u1 alone and the angle one of u2 at a given
// radius, so the pattern's stratification carries over whole.
//
// The points: a window of N consecutive points of the pattern (lucent_engine::sampling), starting
// at a hashed multiple of the power of two at or above N, so that with the default pattern, the
// Sobol' (0, 2)-sequence, every window is a (0, m, 2)-net (one point in every elementary box of
// area 2^-m); and a digital shift, the XOR of each coordinate's 24 fixed-point bits with a
// hashed mask, which keeps that net property and makes every point uniform on the 2^-24 grid,
// so the estimator is unbiased for any pattern.

#include "inc/frame.wgsl"

// Newton steps of the inverse CDF. F is concave, so from a start below the root the steps climb
// monotonically; from the smallest of the components' own inverses the residual is at f32
// rounding after them for rate ratios up to 300 (lucent_engine::sampling tests).
const DISK_NEWTON_STEPS: u32 = 7u;

// The first point of the window of n points out of count for the hash h (twin of
// lucent_engine::sampling::window_start).
fn disk_window_start(h: u32, count: u32, n: u32) -> u32 {
    let block = 1u << firstLeadingBit(max(n, 1u) * 2u - 1u);
    return (h % max(count / block, 1u)) * block;
}

// The pattern point p with its 24 fixed-point bits XORed with mask (lucent_engine::sampling's
// digital shift).
fn disk_point(p: vec2<f32>, mask: vec2<u32>) -> vec2<f32> {
    return vec2<f32>(vec2<u32>(p * 16777216.0) ^ mask) * (1.0 / 16777216.0);
}

// The squash. S_d falls with the distance from x_o to the entry point, which lies on the
// surface the light enters by; near the light ray through x_o that surface is a plane with
// normal n. The light ray through the plane point x_o + v meets it |v| / c further along it
// where v points along the tilt t (the unit direction of n's part across the light's axis a),
// c = |n . a|, and |v| where v is across it. So S_d's footprint on the disk's plane is squashed
// by c along t: where x_o is lit (n = n_o) the near field's, behind the lit surface (n that of
// the light-map texel under x_o) the spread around the entry point nearest x_o. The disk is
// sampled in unsquashed coordinates q and mapped to the plane by p = S q = q + (c - 1) (q . t) t
// (det S = c: the weight is c times the disk's). The bounding circle (centre b, radius B) lies
// inside the circle of centre S^-1 b and radius B / c of the q coordinates, and the disk of
// radius R inside that of radius R / c, so the support still covers the plane's disk. c is kept
// at or above DISK_SQUASH_MIN: the surface is a plane only near the ray, and where it curves
// away a steep squash leaves the plane's far side to a pdf tail that S_d does not follow
// (lucent_engine::sampling::Squash; DISK_SQUASH_MIN is in inc/constants.wgsl).

struct DiskSquash {
    tilt: vec3<f32>,
    factor: f32,
}

fn disk_squash_new(n: vec3<f32>, axis: vec3<f32>) -> DiskSquash {
    let across = n - dot(n, axis) * axis;
    if (length(across) <= 1e-4) {
        return DiskSquash(vec3<f32>(0.0), 1.0);
    }
    return DiskSquash(normalize(across), max(abs(dot(n, axis)), DISK_SQUASH_MIN));
}

// p = S q.
fn disk_squash(s: DiskSquash, q: vec3<f32>) -> vec3<f32> {
    return q + (s.factor - 1.0) * dot(q, s.tilt) * s.tilt;
}

// q = S^-1 p.
fn disk_unsquash(s: DiskSquash, p: vec3<f32>) -> vec3<f32> {
    return p + (1.0 / s.factor - 1.0) * dot(p, s.tilt) * s.tilt;
}

struct Disk {
    // The components' rates, their weights w_k, their truncation constants
    // c_k = 1 - e^(-sigma_k R') and the weights over those, w_k / c_k.
    sigma: vec4<f32>,
    mix: vec4<f32>,
    c: vec4<f32>,
    mix_c: vec4<f32>,
    // R', the largest radius.
    reach: f32,
    // The bounding circle: its centre's distance b from the disk centre and its radius B.
    offset: f32,
    bound: f32,
}

fn disk_new(sigma: vec4<f32>, mix: vec4<f32>, radius: f32, offset: f32, bound: f32) -> Disk {
    let reach = min(radius, offset + bound);
    let c = vec4<f32>(1.0) - exp(-sigma * reach);
    return Disk(sigma, mix, c, mix / c, reach, offset, bound);
}

struct DiskSample {
    // Distance from the centre, in [0, R').
    r: f32,
    // Angle in radians from the direction of the bounding circle's centre, in [-pi, pi).
    phi: f32,
    // Inverse of the area density at the sample; divide by N for the estimator weight.
    weight: f32,
}

// The half-width theta(r) of the arc of the circle of radius r inside the bounding circle.
fn disk_arc(disk: Disk, r: f32) -> f32 {
    if (r <= disk.bound - disk.offset) {
        return PI;
    }
    let c = (r * r + disk.offset * disk.offset - disk.bound * disk.bound) / max(2.0 * r * disk.offset, 1e-30);
    return acos(clamp(c, -1.0, 1.0));
}

fn disk_warp(disk: Disk, u: vec2<f32>) -> DiskSample {
    // Two bounds below the root: the smallest of the weighted components' own inverses
    // F_k^-1(u), where every F_k is at most u, and F_k^-1((u - 1 + w_k) / w_k), where F is at
    // most 1 - w_k + w_k F_k = u (the tighter for u near 1).
    let own = select(
        -log(vec4<f32>(1.0) - u.x * disk.c) / disk.sigma,
        vec4<f32>(3.0e38),
        disk.mix <= vec4<f32>(0.0),
    );
    let v = max((u.x - 1.0 + disk.mix) / max(disk.mix, vec4<f32>(1e-30)), vec4<f32>(0.0));
    let tail = -log(vec4<f32>(1.0) - v * disk.c) / disk.sigma;
    var r = max(min(min(own.x, own.y), min(own.z, own.w)), max(max(tail.x, tail.y), max(tail.z, tail.w)));
    for (var i = 0u; i < DISK_NEWTON_STEPS; i += 1u) {
        let e = exp(-disk.sigma * r);
        let cdf = dot(vec4<f32>(1.0) - e, disk.mix_c);
        let pdf = dot(disk.sigma * e, disk.mix_c);
        r = clamp(r + (u.x - cdf) / pdf, 0.0, disk.reach);
    }
    // Density of the mixture at r.
    let density = dot(disk.sigma * exp(-disk.sigma * r), disk.mix_c);
    let arc = disk_arc(disk, r);
    return DiskSample(r, arc * (2.0 * u.y - 1.0), 2.0 * arc * r / density);
}
