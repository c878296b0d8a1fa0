// Disk sampling of the accumulation pass (METHOD.md section 5), the WGSL twin of
// lucent_engine::sampling::Disk (same names, same order of operations; a test compares them).
//
// A point u of [0, 1)^2 becomes a point of the disk of radius R around x_o's projection: the
// angle is 2 pi u2 and the radius is the inverse at u1 of the CDF
//     F(r) = (1/3) sum_k (1 - e^(-sigma_k r)) / c_k,   c_k = 1 - e^(-sigma_k R),
// the equal mixture of the three channels' truncated exponential pdfs. Every channel then gets
// samples at its own range (a strongly coloured medium's short-range channels are not left to
// the widest channel's pdf), and because the radius stays a monotone function of u1 alone the
// pattern's stratification carries over whole. Equal sigmas give the single exponential pdf.

#include "inc/frame.wgsl"

// Newton steps of the inverse CDF. F is concave, so from a start below the root the steps climb
// monotonically; from the largest sigma's own inverse the residual is at f32 rounding after 7
// steps for sigma ratios up to 100 (lucent_engine::sampling tests).
const DISK_NEWTON_STEPS: u32 = 7u;

struct Disk {
    // The radial pdfs' sigma per channel and their truncation constants c_k = 1 - e^(-sigma_k R).
    sigma: vec3<f32>,
    c: vec3<f32>,
    radius: f32,
}

fn disk_new(sigma: vec3<f32>, radius: f32) -> Disk {
    return Disk(sigma, vec3<f32>(1.0) - exp(-sigma * radius), radius);
}

struct DiskSample {
    // Distance from the centre, in [0, R).
    r: f32,
    // Angle in radians, in [0, 2 pi).
    phi: f32,
    // Inverse of the mixture's area density at the sample; divide by N for the estimator weight.
    weight: f32,
}

fn disk_warp(disk: Disk, u: vec2<f32>) -> DiskSample {
    // The root lies between the channels' own inverses; the smallest is below it.
    let own = -log(vec3<f32>(1.0) - u.x * disk.c) / disk.sigma;
    var r = min(min(own.x, own.y), own.z);
    for (var i = 0u; i < DISK_NEWTON_STEPS; i += 1u) {
        let e = exp(-disk.sigma * r);
        let cdf = dot((vec3<f32>(1.0) - e) / disk.c, vec3<f32>(1.0));
        let pdf = dot(disk.sigma * e / disk.c, vec3<f32>(1.0));
        r = clamp(r + (3.0 * u.x - cdf) / pdf, 0.0, disk.radius);
    }
    // Radial density of the mixture at r, times 3.
    let density = dot(disk.sigma * exp(-disk.sigma * r) / disk.c, vec3<f32>(1.0));
    return DiskSample(r, 2.0 * PI * u.y, 3.0 * 2.0 * PI * r / density);
}
