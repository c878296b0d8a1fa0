// The player's presentation pass (lucent_engine::gpu::present): draws one of the renderer's
// images into a rectangle of the window's surface.
//   PRESENT_FINAL: the final linear HDR image, tone mapped like every other Lucent image;
//   PRESENT_LIGHT_MAP: a light map layer: the stored surface normal as colour, black where no surface;
//   PRESENT_RADIANCE_MAP: a radiance map layer: the accumulated radiance, tone mapped, black where empty.
// The rectangle is set with the pass viewport; fragments map to source texels by nearest
// neighbour, so what is shown is exactly what is stored.

#include "inc/frame.wgsl"
#include "inc/tonemap.wgsl"

// The twin of lucent_engine::gpu::present::PresentRaw.
struct PresentRaw {
    // Target rectangle in framebuffer pixels: (x, y, width, height).
    rect: vec4<f32>,
    // Size of the source image or layer in texels.
    source_width: u32,
    source_height: u32,
    // PRESENT_FINAL, PRESENT_LIGHT_MAP or PRESENT_RADIANCE_MAP, and the array layer shown (a
    // light map, or the atlas page of a radiance layer).
    mode: u32,
    layer: u32,
    // The first texel shown (a radiance layer's tile in its page).
    origin: vec2<u32>,
    pad: vec2<u32>,
    exposure: f32,
    // Gamma of TONE_MAP_EXPONENTIAL.
    gamma: f32,
    // TONE_MAP_EXPONENTIAL or TONE_MAP_SRGB.
    tone_map: u32,
    // 1 if the target re-encodes to sRGB on write.
    srgb_target: u32,
}

@group(0) @binding(0) var<uniform> p: PresentRaw;
@group(0) @binding(1) var hdr: texture_2d<f32>;
@group(0) @binding(2) var lightmap_pos: texture_2d_array<f32>;
@group(0) @binding(3) var lightmap_normal: texture_2d_array<u32>;
@group(0) @binding(4) var geometry: texture_2d_array<u32>;
@group(0) @binding(5) var accum: texture_2d_array<u32>;

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // One triangle covering the viewport.
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

// Inverse of the sRGB transfer function, for targets that encode on write.
fn srgb_decode(c: f32) -> f32 {
    if (c <= 0.04045) {
        return c / 12.92;
    }
    return pow((c + 0.055) / 1.055, 2.4);
}

fn display(rgb: vec3<f32>) -> vec4<f32> {
    var v = rgb;
    if (p.srgb_target == 1u) {
        v = vec3<f32>(srgb_decode(v.x), srgb_decode(v.y), srgb_decode(v.z));
    }
    return vec4<f32>(v, 1.0);
}

fn tone(rgb: vec3<f32>) -> vec3<f32> {
    return tonemap(rgb, p.exposure, p.tone_map, p.gamma);
}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let local = (pos.xy - p.rect.xy) / p.rect.zw;
    let size = vec2<f32>(f32(p.source_width), f32(p.source_height));
    let t = vec2<i32>(clamp(floor(local * size), vec2<f32>(0.0), size - 1.0));
    let layer = i32(p.layer);
    if (p.mode == PRESENT_LIGHT_MAP) {
        let pos_id = textureLoad(lightmap_pos, t, layer, 0);
        if (pos_id.w < 0.5) {
            return display(vec3<f32>(0.0));
        }
        let n = unpack_normal(textureLoad(lightmap_normal, t, layer, 0).x);
        return display(n * 0.5 + 0.5);
    }
    if (p.mode == PRESENT_RADIANCE_MAP) {
        let at = t + vec2<i32>(p.origin);
        if (textureLoad(geometry, at, layer, 0).x == EMPTY_TEXEL) {
            return display(vec3<f32>(0.0));
        }
        let words = vec2<u32>(
            textureLoad(accum, at, 2 * layer, 0).x,
            textureLoad(accum, at, 2 * layer + 1, 0).x,
        );
        return display(tone(unpack_radiance(words).rgb));
    }
    let c = textureLoad(hdr, t, 0).rgb;
    // NaN or infinite pixels show black, as in lucent_engine::tonemap::tonemap_image.
    let finite = all(c == c) && all(abs(c) <= vec3<f32>(3.0e38));
    return display(select(vec3<f32>(0.0), tone(c), finite));
}
