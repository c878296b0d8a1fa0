// Radiance-map geometry pass (METHOD.md section 5, step 2): one translucent object seen
// orthographically from one of its K directions, storing per texel the depth and normal of the
// visible surface point (the position follows from the texel and the depth).

#include "inc/frame.wgsl"

@group(0) @binding(0) var<uniform> view: ViewRaw;
@group(0) @binding(1) var<uniform> object: ObjectRaw;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
}

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> VertexOut {
    let world = (object.model * vec4<f32>(position, 1.0)).xyz;
    var out: VertexOut;
    out.clip = view.view_proj * vec4<f32>(world, 1.0);
    out.normal = (object.model * vec4<f32>(normal, 0.0)).xyz;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) u32 {
    // Orthographic projection: the fragment depth is the linear depth in the layer.
    return pack_geometry(in.clip.z, normalize(in.normal));
}
