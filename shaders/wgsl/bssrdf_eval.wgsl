// Evaluates S_d for a list of cases, so tests can compare the WGSL dipoles with the CPU ones
// (lucent_engine::gpu::twin::GpuEvaluator) and benchmarks can time them. One invocation per case.

#include "inc/bssrdf.wgsl"
#include "inc/tabulated.wgsl"
#include "inc/constants.wgsl"

// One evaluation: material index and model (MODEL_DIRECTIONAL, MODEL_STANDARD or
// MODEL_TABULATED) ride in the vec3s' padding. The tabulated model's slabs are at binding 3
// (inc/tabulated.wgsl).
struct EvalCase {
    xi: vec3<f32>,
    material: u32,
    ni: vec3<f32>,
    model: u32,
    wi: vec4<f32>,
    xo: vec4<f32>,
    no: vec4<f32>,
}

@group(0) @binding(0) var<storage, read> materials: array<MaterialRaw>;
@group(0) @binding(1) var<storage, read> cases: array<EvalCase>;
@group(0) @binding(2) var<storage, read_write> results: array<vec4<f32>>;

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= arrayLength(&cases)) {
        return;
    }
    let c = cases[i];
    let m = materials[c.material];
    var s: vec3<f32>;
    if (c.model == MODEL_DIRECTIONAL) {
        s = sd_directional(m, c.xi, c.ni, c.wi.xyz, c.xo.xyz, c.no.xyz);
    } else if (c.model == MODEL_STANDARD) {
        s = sd_standard(m, c.xi, c.xo.xyz);
    } else {
        s = sd_tabulated(m, c.xi, c.ni, c.wi.xyz, c.xo.xyz, c.no.xyz);
    }
    results[i] = vec4<f32>(s, 0.0);
}
