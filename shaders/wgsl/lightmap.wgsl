// Light-map pass (METHOD.md section 5, step 1): the scene seen from one light, storing per texel
// the world position and object id of the first surface the light reaches, and its normal; in
// scenes where a translucent object has a texture (fs_tinted), also the tint of the light entering
// there: the texture's colour over its mean (lucent_engine::world::EntryTint), 1 elsewhere.

#include "inc/mesh.wgsl"
#include "inc/texture.wgsl"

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

struct TintedOut {
    @location(0) position_id: vec4<f32>,
    // The packed normal and the packed tint (pack_rgb9e5).
    @location(1) normal_tint: vec2<u32>,
}

@fragment
fn fs_tinted(in: VertexOut) -> TintedOut {
    var tint = vec3<f32>(1.0);
    if (object.kind == OBJECT_TRANSLUCENT && object.texture > 0u) {
        tint = object_texture(object, in.uv) * object.albedo;
    }
    var out: TintedOut;
    out.position_id = vec4<f32>(in.world, f32(object.id));
    out.normal_tint = vec2<u32>(pack_normal(normalize(in.normal)), pack_rgb9e5(tint));
    return out;
}
