// Per-frame and per-scene data shared by every pass, the WGSL twin of
// lucent_engine::gpu::raw (same names, same field order, checked by a test there), plus the
// packings the maps use. The kind and flag codes are the constants of inc/constants.wgsl.

#include "inc/constants.wgsl"

// Global constants of one frame.
struct FrameRaw {
    // Output size in pixels.
    width: u32,
    height: u32,
    // Light-map size W_l in texels.
    light_size: u32,
    lights: u32,
    // Points M of the disk pattern.
    pattern_points: u32,
    // The BSSRDF model: MODEL_DIRECTIONAL, MODEL_STANDARD or MODEL_TABULATED.
    model: u32,
    // The 64-bit seed.
    seed_low: u32,
    seed_high: u32,
    // Frames accumulated in the fixed layers before this one.
    frames_before: u32,
    // Frames accumulated in the camera layers before this one.
    camera_frames_before: u32,
    // FRAME_BACKGROUND_MAP.
    flags: u32,
    // Index in `views` of the first radiance-layer view.
    first_layer_view: u32,
    // Depth bias in scene units.
    depth_bias: f32,
    // Disk radius in units of 1/sigma.
    disk_radius: f32,
    // The radiance maps hold radiance / accumulation_scale, which keeps them near 1 (far from
    // the ends of pack_radiance's range) for any light strength.
    accumulation_scale: f32,
    // The index of this frame's sample rotations in the fixed and the camera layers: their
    // frames since the last restart (more than frames_before after a motion kept part of the
    // history, lucent_engine::gpu::reuse).
    sequence: u32,
    camera_sequence: u32,
    pad2: f32,
    pad3: f32,
    pad4: f32,
    // Background colour (linear RGB, w = 1) where no object and no map is seen.
    background: vec4<f32>,
}

// A view: the camera, a light map or one radiance-map layer (256 bytes, so that it can be bound
// with a dynamic uniform offset as well as read from a storage array).
struct ViewRaw {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    // Camera or light position, or for orthographic views the eye point.
    eye: vec3<f32>,
    // VIEW_ORTHOGRAPHIC or VIEW_PERSPECTIVE.
    projection: u32,
    // Unit viewing direction.
    axis: vec3<f32>,
    // World units per texel at the view's focus.
    texel: f32,
    // Radiance layers: the object's index, its first fixed layer and its K, and LAYER_FIXED or
    // LAYER_CAMERA.
    object: u32,
    object_first_layer: u32,
    object_layers: u32,
    layer_kind: u32,
    // far - near and near: distances along axis from the eye in world units.
    depth_range: f32,
    near: f32,
    // Radiance layers: the atlas page of the layer's tile.
    page: u32,
    pad0: f32,
    // Radiance layers: the object's bounding sphere (centre, radius).
    bounds: vec4<f32>,
    // Radiance layers: the layer's texels in its page (x, y, width, height); the view's image
    // maps onto exactly these.
    tile: vec4<u32>,
    pad: array<vec4<f32>, 2>,
}

// An object instance (256 bytes for the same reason as ViewRaw).
struct ObjectRaw {
    model: mat4x4<f32>,
    // Object index + 1 (0 marks an empty light-map texel).
    id: u32,
    // OBJECT_OPAQUE or OBJECT_TRANSLUCENT.
    kind: u32,
    // Translucent: the first fixed radiance layer and the layer count K.
    first_layer: u32,
    layers: u32,
    // Opaque: the albedo. Translucent with a texture: per channel one over its mean colour.
    albedo: vec3<f32>,
    // Translucent: the camera layer.
    camera_layer: u32,
    // Translucent: the relative index of refraction and the GGX roughness.
    eta: f32,
    roughness: f32,
    // Its texture, index + 1 into the texture table (0: none): an opaque object's base colour,
    // a translucent one's entry tint (whose scale, one over the texture's mean, is `albedo`).
    // The texture transform's rows: uv' = (dot(uv_u.xyz, (u, v, 1)), dot(uv_v.xyz, (u, v, 1))).
    texture: u32,
    pad0: f32,
    uv_u: vec4<f32>,
    uv_v: vec4<f32>,
    pad: array<vec4<f32>, 7>,
}

// A light: LIGHT_DIRECTIONAL (dir = unit vector towards the light, colour = irradiance) or
// LIGHT_POINT (dir = position, colour = intensity per steradian).
struct LightRaw {
    kind: u32,
    // Index in `views` of its first light-map view, and its first light-map layer.
    first_view: u32,
    first_layer: u32,
    // Light maps: 1, or 6 for a point light's cube map.
    faces: u32,
    dir: vec4<f32>,
    colour: vec4<f32>,
    // Light-map texel size in world units at the focus.
    texel: f32,
    // Distance to the focus.
    focus_distance: f32,
    // Samples per texel for this light: N, or its share for an environment's lights.
    samples: u32,
    pad0: f32,
}

const PI: f32 = 3.14159265358979;

// Octahedral map of a unit vector to [-1, 1]^2 (Meyer et al. 2010).
fn oct_encode(n: vec3<f32>) -> vec2<f32> {
    let p = n.xy / (abs(n.x) + abs(n.y) + abs(n.z));
    if (n.z >= 0.0) {
        return p;
    }
    return (vec2<f32>(1.0) - abs(p.yx)) * select(vec2<f32>(-1.0), vec2<f32>(1.0), p >= vec2<f32>(0.0));
}

fn oct_decode(e: vec2<f32>) -> vec3<f32> {
    var n = vec3<f32>(e.x, e.y, 1.0 - abs(e.x) - abs(e.y));
    let t = max(-n.z, 0.0);
    n.x += select(t, -t, n.x >= 0.0);
    n.y += select(t, -t, n.y >= 0.0);
    return normalize(n);
}

// Radiance-map geometry texel: depth in [0, 1] as 16-bit unorm (low half) and the normal as two
// 8-bit snorm octahedral coordinates (high half). Texels that geometry covers never equal
// EMPTY_TEXEL because layer depths stay inside (1/6, 5/6).
fn pack_geometry(depth: f32, n: vec3<f32>) -> u32 {
    let d = u32(round(clamp(depth, 0.0, 1.0) * 65535.0));
    return d | (pack4x8snorm(vec4<f32>(oct_encode(n), 0.0, 0.0)) << 16u);
}

fn geometry_depth(t: u32) -> f32 {
    return f32(t & 0xffffu) / 65535.0;
}

fn geometry_normal(t: u32) -> vec3<f32> {
    return oct_decode(unpack4x8snorm(t >> 16u).xy);
}

// Light-map normal: two 16-bit snorm octahedral coordinates.
fn pack_normal(n: vec3<f32>) -> u32 {
    return pack2x16snorm(oct_encode(n));
}

fn unpack_normal(t: u32) -> vec3<f32> {
    return oct_decode(unpack2x16snorm(t));
}

// Entry tint of a light-map texel (lucent_engine::world::EntryTint): three 9-bit mantissas
// sharing a 5-bit exponent (the layout of Rgb9e5Ufloat, which cannot be rendered to), each
// channel within half of 2^-9 of the largest, from 0 to 65408.
fn pack_rgb9e5(c: vec3<f32>) -> u32 {
    let v = clamp(c, vec3<f32>(0.0), vec3<f32>(65408.0));
    let top = max(v.x, max(v.y, v.z));
    // The shared exponent e brings the largest below 1 (at least 2^-15, the format's least);
    // log2's rounding at a power of two is caught by the carry test.
    var e = max(-15, i32(floor(log2(max(top, 1e-30)))) + 1);
    var step = exp2(f32(e - 9));
    if (round(top / step) >= 512.0) {
        e += 1;
        step *= 2.0;
    }
    let q = vec3<u32>(round(v / step));
    return q.x | (q.y << 9u) | (q.z << 18u) | (u32(e + 15) << 27u);
}

fn unpack_rgb9e5(w: u32) -> vec3<f32> {
    let step = exp2(f32(i32(w >> 27u) - 24));
    return vec3<f32>(f32(w & 0x1ffu), f32((w >> 9u) & 0x1ffu), f32((w >> 18u) & 0x1ffu)) * step;
}

// Accumulated radiance texel: the running mean's three channels as 21-bit unsigned floats
// (6-bit exponent, 15-bit mantissa: 2^-30 to 2^32 relative to FrameRaw.accumulation_scale,
// rounded to within 2^-16 of the value) in two words, and one bit that marks the texel in use (0: a
// camera-layer texel the fixed layers see, left out). Each frame moves the mean by
// (x - mean) / (n + 1), which after hundreds of frames is a few units in the last place of a
// half float: a rounding that leans one way (round toward zero, as blending units may do on
// half-float targets) then drifts the mean by per cents, and plain rounding to nearest stalls it.
// Here the update is rounded to nearest at 2^-16, where it stays many units in the last place
// for every frame the accumulation takes (MAX_ACCUMULATED_FRAMES).
fn pack_unsigned21(v: f32) -> u32 {
    if (!(v > 0.0)) {
        return 0u;
    }
    // Round to nearest on the 8 mantissa bits dropped; a carry moves into the exponent.
    let b = bitcast<u32>(min(v, 4.0e9)) + 0x80u;
    let e = b >> 23u;
    if (e <= 96u) {
        return 0u;
    }
    return ((e - 96u) << 15u) | ((b >> 8u) & 0x7fffu);
}

fn unpack_unsigned21(c: u32) -> f32 {
    if (c == 0u) {
        return 0.0;
    }
    return bitcast<f32>((((c >> 15u) + 96u) << 23u) | ((c & 0x7fffu) << 8u));
}

fn pack_radiance(rgb: vec3<f32>, in_use: bool) -> vec2<u32> {
    let r = pack_unsigned21(rgb.x);
    let g = pack_unsigned21(rgb.y);
    let b = pack_unsigned21(rgb.z);
    return vec2<u32>(r | (g << 21u), (g >> 11u) | (b << 10u) | select(0u, 1u << 31u, in_use));
}

// The mean (rgb) and 1 where the texel is in use, else 0 (a).
fn unpack_radiance(w: vec2<u32>) -> vec4<f32> {
    let r = unpack_unsigned21(w.x & 0x1fffffu);
    let g = unpack_unsigned21((w.x >> 21u) | ((w.y & 0x3ffu) << 11u));
    let b = unpack_unsigned21((w.y >> 10u) & 0x1fffffu);
    return vec4<f32>(r, g, b, f32(w.y >> 31u));
}

// Texel of normalised device coordinates in a square map of `size` texels (y down in texels).
fn ndc_to_texel(ndc: vec2<f32>, size: u32) -> vec2<i32> {
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    return vec2<i32>(floor(uv * f32(size)));
}

fn in_map(t: vec2<i32>, size: u32) -> bool {
    return all(t >= vec2<i32>(0)) && all(t < vec2<i32>(i32(size)));
}

fn project(m: mat4x4<f32>, p: vec3<f32>) -> vec4<f32> {
    let c = m * vec4<f32>(p, 1.0);
    return vec4<f32>(c.xyz / c.w, c.w);
}

fn unproject(m: mat4x4<f32>, ndc: vec3<f32>) -> vec3<f32> {
    let c = m * vec4<f32>(ndc, 1.0);
    return c.xyz / c.w;
}

// Depth of x in a radiance layer, linear in the distance along the view's axis: 0 at the near
// plane, 1 at the far one. For orthographic layers it equals the projected depth; for the
// perspective camera layers it keeps the 16-bit depth as fine at the back as at the front.
fn layer_depth(v: ViewRaw, x: vec3<f32>) -> f32 {
    return (dot(x - v.eye, v.axis) - v.near) / v.depth_range;
}

// The point of a radiance layer at normalised device coordinates xy and layer depth d: on the
// texel's ray, the distance along the axis grows linearly from the near point to the far one
// (orthographic or perspective alike).
fn layer_point(v: ViewRaw, xy: vec2<f32>, d: f32) -> vec3<f32> {
    let near = unproject(v.inv_view_proj, vec3<f32>(xy, 0.0));
    let far = unproject(v.inv_view_proj, vec3<f32>(xy, 1.0));
    return mix(near, far, d);
}

// PCG hash (Jarzynski and Olano 2020): decorrelated per-texel, per-frame random numbers.
fn pcg(v: u32) -> u32 {
    let s = v * 747796405u + 2891336453u;
    let w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
    return (w >> 22u) ^ w;
}
