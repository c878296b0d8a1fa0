// Evaluates the disk sampler of inc/disk.wgsl on a list of cases, so a test can compare it with
// its CPU twin lucent_engine::sampling::Disk.

#include "inc/disk.wgsl"

struct DiskCase {
    // (sigma per channel, disk radius R)
    sigma_radius: vec4<f32>,
    // (u1, u2, 0, 0)
    u: vec4<f32>,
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
    let disk = disk_new(c.sigma_radius.xyz, c.sigma_radius.w);
    let s = disk_warp(disk, c.u.xy);
    results[i] = vec4<f32>(s.r, s.phi, s.weight, 0.0);
}
