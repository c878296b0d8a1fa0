// Per-frame and per-scene data shared by every pass, the WGSL twin of
// lucent_engine::gpu::raw (same names, same field order), plus the packings the maps use.

// Global constants of one frame.
struct FrameRaw {
    // (output width, output height, light-map size W_l, radiance-map size W_s)
    size: vec4<u32>,
    // (number of lights, samples N per texel per light, pattern points M, model: 0 directional, 1 standard)
    counts: vec4<u32>,
    // (seed low bits, seed high bits, frames accumulated before this one, 1 if a background map is bound)
    seed: vec4<u32>,
    // (depth bias in scene units, disk radius in units of 1/sigma, accumulation scale, 0): the
    // radiance maps hold radiance / scale, which keeps half floats in range for any light strength.
    params: vec4<f32>,
    // Background colour (linear RGB) where no object and no map is seen.
    background: vec4<f32>,
    // (index of the first radiance-layer view, light-map layers, frames accumulated in the
    //  camera layers before this one, first layer of the accumulation dispatch)
    views: vec4<u32>,
}

// A view: the camera, a light map or one radiance-map layer (256 bytes, so that it can be bound
// with a dynamic uniform offset as well as read from a storage array).
struct ViewRaw {
    view_proj: mat4x4<f32>,
    inv_view_proj: mat4x4<f32>,
    // Camera or light position (w = 1), or for orthographic views the eye point (w = 0).
    eye: vec4<f32>,
    // Unit viewing direction (xyz); w = world units per texel at the view's focus.
    axis: vec4<f32>,
    // Radiance layers: (object index, the object's first fixed layer, its K, 1 for the camera
    // layer and 0 for a fixed one).
    info: vec4<u32>,
    // (far - near, near: distances along axis from the eye in world units, 0, 0)
    extent: vec4<f32>,
    pad: array<vec4<f32>, 4>,
}

// An object instance (256 bytes for the same reason as ViewRaw).
struct ObjectRaw {
    model: mat4x4<f32>,
    // (object id = index + 1, kind: 0 opaque 1 translucent, first radiance layer, layer count K)
    info: vec4<u32>,
    // Opaque: albedo (xyz). Translucent: (eta, roughness, 0, 0).
    surface: vec4<f32>,
    // (the translucent object's camera layer, 0, 0, 0)
    camera: vec4<u32>,
    pad: array<vec4<f32>, 9>,
}

// A light: kind 0 directional (dir = unit vector towards the light, colour = irradiance),
// kind 1 point (dir = position, colour = intensity per steradian).
struct LightRaw {
    // (kind, first view index, first light-map layer, faces: 1, or 6 for a point light's cube map)
    info: vec4<u32>,
    dir: vec4<f32>,
    colour: vec4<f32>,
    // (light-map texel size in world units at the focus, distance to the focus,
    //  samples per texel for this light: N, or its share for an environment's lights, 0)
    params: vec4<f32>,
}

const PI: f32 = 3.14159265358979;

// Radiance-map geometry texel value of a texel no surface covers.
const EMPTY_TEXEL: u32 = 0xffffffffu;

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
    return (dot(x - v.eye.xyz, v.axis.xyz) - v.extent.y) / v.extent.x;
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

fn to_unit(h: u32) -> f32 {
    return f32(h >> 8u) * (1.0 / 16777216.0);
}
