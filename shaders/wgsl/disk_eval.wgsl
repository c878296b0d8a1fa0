// Evaluates the disk sampler of inc/disk.wgsl on a list of cases, so a test can compare it with
// its CPU twin lucent_engine::sampling::Disk.

#include "inc/disk.wgsl"

struct DiskCase {
    // The components' rates and weights.
    sigma: vec4<f32>,
    mix: vec4<f32>,
    // (u1, u2, disk radius R, 0)
    u_radius: vec4<f32>,
    // (the bounding circle's offset b, its radius B, 0, 0)
    bound: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> cases: array<DiskCase>;
// Per case: (r, phi, weight, 0).
@group(0) @binding(1) var<storage, read_write> results: array<vec4<f32>>;

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= arrayLength(&cases)) {
        return;
    }
    let c = cases[i];
    let disk = disk_new(c.sigma, c.mix, c.u_radius.z, c.bound.x, c.bound.y);
    let s = disk_warp(disk, c.u_radius.xy);
    results[i] = vec4<f32>(s.r, s.phi, s.weight, 0.0);
}
