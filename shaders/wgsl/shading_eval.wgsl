// Evaluates the surface shading twins on a list of cases, so a test can compare the WGSL
// functions of inc/shading.wgsl and inc/lights.wgsl with lucent_engine::shading on the CPU.

#include "inc/shading.wgsl"
#include "inc/lights.wgsl"

struct ShadingCase {
    // (normal, roughness)
    n: vec4<f32>,
    // (view direction, eta)
    wo: vec4<f32>,
    // (light direction, 0)
    wl: vec4<f32>,
    // (shading point, 0)
    x: vec4<f32>,
    light: LightRaw,
}

@group(0) @binding(0) var<storage, read> cases: array<ShadingCase>;
// Per case: (specular, ggx_d(n . h), smith_g1(n . wo), lambert(1).x), then (incident wl, dist),
// then (incident E, 0).
@group(0) @binding(1) var<storage, read_write> results: array<vec4<f32>>;

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= arrayLength(&cases)) {
        return;
    }
    let c = cases[i];
    let alpha = max(c.n.w * c.n.w, MIN_ALPHA);
    let h = normalize(c.wo.xyz + c.wl.xyz);
    results[3u * i] = vec4<f32>(
        specular(c.n.xyz, c.wo.xyz, c.wl.xyz, c.n.w, c.wo.w),
        ggx_d(dot(c.n.xyz, h), alpha),
        smith_g1(max(dot(c.n.xyz, c.wo.xyz), 1e-4), alpha),
        lambert(vec3<f32>(1.0)).x,
    );
    let inc = incident(c.light, c.x.xyz);
    results[3u * i + 1u] = vec4<f32>(inc.wl, min(inc.dist, 1e30));
    results[3u * i + 2u] = vec4<f32>(inc.e, 0.0);
}
