// Light-map pass (METHOD.md section 5, step 1): the scene seen from one light, storing per texel
// the world position and object id of the first surface the light reaches, and its normal.

#include "inc/mesh.wgsl"

struct LightMapOut {
    @location(0) position_id: vec4<f32>,
    @location(1) normal: u32,
}

@fragment
fn fs_main(in: VertexOut) -> LightMapOut {
    var out: LightMapOut;
    out.position_id = vec4<f32>(in.world, f32(object.id));
    out.normal = pack_normal(normalize(in.normal));
    return out;
}
