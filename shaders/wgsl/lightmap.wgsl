// Light-map pass (METHOD.md section 5, step 1): the scene seen from one light, storing per texel
// the world position and object id of the first surface the light reaches, and its normal.

#include "inc/frame.wgsl"

@group(0) @binding(0) var<uniform> view: ViewRaw;
@group(0) @binding(1) var<uniform> object: ObjectRaw;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> VertexOut {
    let world = (object.model * vec4<f32>(position, 1.0)).xyz;
    var out: VertexOut;
    out.clip = view.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    // Transforms have uniform scale, so the model matrix maps normals up to length.
    out.normal = (object.model * vec4<f32>(normal, 0.0)).xyz;
    return out;
}

struct LightMapOut {
    @location(0) position_id: vec4<f32>,
    @location(1) normal: u32,
}

@fragment
fn fs_main(in: VertexOut) -> LightMapOut {
    var out: LightMapOut;
    out.position_id = vec4<f32>(in.world, f32(object.info.x));
    out.normal = pack_normal(normalize(in.normal));
    return out;
}
