// Textures of the scene (lucent_engine::gpu::textures): one table entry per texture and all
// texels in one buffer, linear RGBA as half floats (two words a texel), sampled bilinearly
// with the wrap of each axis applied to the texel indices, exactly as
// lucent_formats::texture::Texture::sample does on the CPU.

#include "inc/frame.wgsl"

// One texture: where its texels start, its size and its wrap codes (TEXTURE_WRAP_*) along u
// and v.
struct TextureRaw {
    first_texel: u32,
    width: u32,
    height: u32,
    wrap: u32,
}

// The table and the texels, at bindings 7 and 8 of group 1 of the pass that includes this (the
// combination): storage arrays cannot be passed to functions.
@group(1) @binding(7) var<storage, read> textures: array<TextureRaw>;
@group(1) @binding(8) var<storage, read> texels: array<vec2<u32>>;

fn wrap_index(i: i32, n: i32, mode: u32) -> i32 {
    if (mode == TEXTURE_WRAP_CLAMP) {
        return clamp(i, 0, n - 1);
    }
    if (mode == TEXTURE_WRAP_MIRROR) {
        let m = ((i % (2 * n)) + 2 * n) % (2 * n);
        return select(m, 2 * n - 1 - m, m >= n);
    }
    return ((i % n) + n) % n;
}

fn texel_at(t: TextureRaw, x: i32, y: i32) -> vec4<f32> {
    let w = texels[t.first_texel + u32(y) * t.width + u32(x)];
    return vec4<f32>(unpack2x16float(w.x), unpack2x16float(w.y));
}

// The bilinear sample at uv (glTF's convention: (0, 0) the top-left corner, texel centres at
// (i + 0.5) / size), per axis x = u n - 0.5, the texels floor(x) and floor(x) + 1 wrapped,
// mixed by x - floor(x).
fn sample_texture(t: TextureRaw, uv: vec2<f32>) -> vec4<f32> {
    let size = vec2<i32>(i32(t.width), i32(t.height));
    let p = uv * vec2<f32>(size) - vec2<f32>(0.5);
    let base = floor(p);
    let f = p - base;
    // Beyond 2^24 a float holds no fraction of a texel; the clamp keeps the indices far from
    // i32 overflow.
    let b = vec2<i32>(clamp(base, vec2<f32>(-16777216.0), vec2<f32>(16777216.0)));
    let ws = t.wrap & 0xffu;
    let wt = t.wrap >> 8u;
    let x0 = wrap_index(b.x, size.x, ws);
    let x1 = wrap_index(b.x + 1, size.x, ws);
    let y0 = wrap_index(b.y, size.y, wt);
    let y1 = wrap_index(b.y + 1, size.y, wt);
    let top = mix(texel_at(t, x0, y0), texel_at(t, x1, y0), f.x);
    let bottom = mix(texel_at(t, x0, y1), texel_at(t, x1, y1), f.x);
    return mix(top, bottom, f.y);
}

// The colour of object o's texture (o.texture > 0) at the mesh's texture coordinates uv, moved by
// the object's texture transform.
fn object_texture(o: ObjectRaw, uv: vec2<f32>) -> vec3<f32> {
    let h = vec3<f32>(uv, 1.0);
    let st = vec2<f32>(dot(o.uv_u.xyz, h), dot(o.uv_v.xyz, h));
    return sample_texture(textures[o.texture - 1u], st).rgb;
}
