// The vertex stage every mesh pass shares (light maps, radiance-map geometry, combination):
// one object's triangles, transformed by its model matrix and seen by one view.

#include "inc/frame.wgsl"

@group(0) @binding(0) var<uniform> view: ViewRaw;
@group(0) @binding(1) var<uniform> object: ObjectRaw;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // The mesh's texture coordinates (glTF's: (0, 0) the image's top-left corner).
    @location(2) uv: vec2<f32>,
}

@vertex
fn vs_main(
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
) -> VertexOut {
    let world = (object.model * vec4<f32>(position, 1.0)).xyz;
    var out: VertexOut;
    out.clip = view.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    // Transforms have uniform scale, so the model matrix maps normals up to length.
    out.normal = (object.model * vec4<f32>(normal, 0.0)).xyz;
    out.uv = uv;
    return out;
}
