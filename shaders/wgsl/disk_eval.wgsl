// Evaluates the disk sampler of inc/disk.wgsl (its points, window start and warp) and its rates and weights (disk_rates and
// disk_mix in inc/bssrdf.wgsl) on a list of cases, so a test can compare them with their CPU
// twins in lucent_engine::sampling.

#include "inc/bssrdf.wgsl"
#include "inc/disk.wgsl"

struct DiskCase {
    // The components' rates and weights.
    sigma: vec4<f32>,
    mix: vec4<f32>,
    // (u1, u2, disk radius R, 0)
    u_radius: vec4<f32>,
    // (the bounding circle's offset b, its radius B, pattern size M, window size N)
    bound: vec4<f32>,
    // (the material whose rates and weights to give, 1 where x_o is lit, the digital shift's
    // masks, the first also the window start's hash)
    material: vec4<u32>,
}

@group(0) @binding(0) var<storage, read> materials: array<MaterialRaw>;
@group(0) @binding(1) var<storage, read> cases: array<DiskCase>;
// Per case: (r, phi, weight) of the case's sampler at the shifted point and the window start,
// then the material's rates and weights.
@group(0) @binding(2) var<storage, read_write> results: array<vec4<f32>>;

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= arrayLength(&cases)) {
        return;
    }
    let c = cases[i];
    let disk = disk_new(c.sigma, c.mix, c.u_radius.z, c.bound.x, c.bound.y);
    let s = disk_warp(disk, disk_point(c.u_radius.xy, c.material.zw));
    let start = disk_window_start(c.material.z, u32(c.bound.z), u32(c.bound.w));
    let m = materials[c.material.x];
    results[3u * i] = vec4<f32>(s.r, s.phi, s.weight, f32(start));
    results[3u * i + 1u] = disk_rates(m);
    results[3u * i + 2u] = disk_mix(m, c.material.y == 1u);
}
