// Disk sampling of the accumulation pass (METHOD.md section 5), the WGSL twin of
// lucent_engine::sampling::Disk (same names, same order of operations; a test compares them).
//
// A point u of [0, 1)^2 becomes a point of the disk of radius R around x_o's projection: the
// angle is 2 pi u2, and the radius r is such that t = s - d, with s = sqrt(r^2 + d^2) the
// distance from a point at depth d below the disk centre, is the inverse at u1 of the CDF
//     F(t) = (1/3) sum_k (1 - e^(-sigma_k t)) / c_k,   c_k = 1 - e^(-sigma_k T),
//     T = sqrt(R^2 + d^2) - d,
// the equal mixture of the three channels' truncated exponential pdfs (rates from disk_rates in
// inc/bssrdf.wgsl), so a strongly coloured medium's short-range channels are not left to the
// widest channel's pdf. Where x_o
// lies a depth d behind the lit surface, S_d ~ e^(-sigma s) is flat in r for r < d, and the depth
// keeps samples off the disk centre. Because dA = 2 pi s ds, the area density is the mixture's
// density over 2 pi s, positive on the whole disk for any d >= 0 (the estimator stays unbiased).
// The radius is a monotone function of u1 alone, so the pattern's stratification carries over
// whole.

#include "inc/frame.wgsl"

// Newton steps of the inverse CDF. F is concave, so from a start below the root the steps climb
// monotonically; from the smallest of the components' own inverses the residual is at f32
// rounding after them for rate ratios up to 300 (lucent_engine::sampling tests).
const DISK_NEWTON_STEPS: u32 = 7u;
// Components of the mixture, one per colour channel (the vec3 below).
const DISK_COMPONENTS: f32 = 3.0;

struct Disk {
    // The components' rates and their truncation constants c_k = 1 - e^(-sigma_k T).
    sigma: vec3<f32>,
    c: vec3<f32>,
    // The depth d >= 0 and T = sqrt(R^2 + d^2) - d, the largest t.
    depth: f32,
    reach: f32,
}

// The depth is clamped to [0, R]: beyond R the pdf is nearly uniform on the disk anyway, and T
// would round to 0.
fn disk_new(sigma: vec3<f32>, radius: f32, depth_in: f32) -> Disk {
    let depth = clamp(depth_in, 0.0, radius);
    let reach = sqrt(radius * radius + depth * depth) - depth;
    return Disk(sigma, vec3<f32>(1.0) - exp(-sigma * reach), depth, reach);
}

struct DiskSample {
    // Distance from the centre, in [0, R).
    r: f32,
    // Angle in radians, in [0, 2 pi).
    phi: f32,
    // Inverse of the area density at the sample; divide by N for the estimator weight.
    weight: f32,
}

fn disk_warp(disk: Disk, u: vec2<f32>) -> DiskSample {
    // The root lies between the components' own inverses; the smallest is below it.
    let own = -log(vec3<f32>(1.0) - u.x * disk.c) / disk.sigma;
    var t = min(min(own.x, own.y), own.z);
    for (var i = 0u; i < DISK_NEWTON_STEPS; i += 1u) {
        let e = exp(-disk.sigma * t);
        let cdf = dot((vec3<f32>(1.0) - e) / disk.c, vec3<f32>(1.0));
        let pdf = dot(disk.sigma * e / disk.c, vec3<f32>(1.0));
        t = clamp(t + (DISK_COMPONENTS * u.x - cdf) / pdf, 0.0, disk.reach);
    }
    // Density of the mixture at t, times DISK_COMPONENTS.
    let density = dot(disk.sigma * exp(-disk.sigma * t) / disk.c, vec3<f32>(1.0));
    return DiskSample(
        sqrt(t * (t + 2.0 * disk.depth)),
        2.0 * PI * u.y,
        DISK_COMPONENTS * 2.0 * PI * (t + disk.depth) / density,
    );
}
