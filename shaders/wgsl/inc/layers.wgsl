// Which radiance-map texels see a surface point: the lookup the combination pass makes to read
// the accumulated radiance, and the accumulation pass makes to find the camera-layer texels that
// no fixed layer sees. One function for both, so that they agree on what "seen" means.

#include "inc/frame.wgsl"

// The four bilinear taps of one layer around a point's projection: the first texel and the
// weight of each tap (x: base, y: base + (1, 0), z: base + (0, 1), w: base + (1, 1)), 0 for taps
// outside the map, empty, or on another surface. Written out tap by tap rather than indexed in a
// loop: a dynamically indexed vector costs a round trip through memory on CPU drivers.
struct Taps {
    base: vec2<i32>,
    weight: vec4<f32>,
}

// A layer whose view sees the surface (normal n) from behind cannot see x (closed surfaces);
// this also keeps the far side of parts thinner than the bias (ears) from taking the near side's
// radiance. The margin allows for interpolated normals near silhouettes. Perspective (camera)
// layers look along the ray from their eye.
fn faces_layer(v: ViewRaw, x: vec3<f32>, n: vec3<f32>) -> bool {
    var d = v.axis;
    if (v.projection == VIEW_PERSPECTIVE) {
        d = normalize(x - v.eye);
    }
    return dot(n, d) <= 0.2;
}

// Whether texel t (relative to the tile) lies in radiance layer v's tile, and where it lies in
// the atlas page.
fn in_tile(v: ViewRaw, t: vec2<i32>) -> bool {
    return all(t >= vec2<i32>(0)) && all(t < vec2<i32>(v.tile.zw));
}

fn page_texel(v: ViewRaw, t: vec2<i32>) -> vec2<i32> {
    return vec2<i32>(v.tile.xy) + t;
}

// 1 if texel t of layer v's tile holds the surface at layer depth `depth` (within `bias`), else 0.
fn tap_valid(geometry: texture_2d_array<u32>, v: ViewRaw, t: vec2<i32>, depth: f32, bias: f32) -> f32 {
    if (!in_tile(v, t)) {
        return 0.0;
    }
    let g = textureLoad(geometry, page_texel(v, t), i32(v.page), 0).x;
    return select(1.0, 0.0, g == EMPTY_TEXEL || abs(depth - geometry_depth(g)) > bias);
}

// Taps of layer v (its tile of the atlas pages `geometry`) that hold the surface at x: texels
// whose stored depth differs from x's by more than the bias (a constant plus `texels` texels, in
// layer depth units) belong to another surface.
fn layer_taps(geometry: texture_2d_array<u32>, v: ViewRaw, x: vec3<f32>, depth_bias: f32, texels: f32) -> Taps {
    let q = project(v.view_proj, x);
    let f = vec2<f32>(q.x * 0.5 + 0.5, 0.5 - q.y * 0.5) * vec2<f32>(v.tile.zw) - vec2<f32>(0.5);
    let base = vec2<i32>(floor(f));
    if (q.w <= 0.0) {
        return Taps(base, vec4<f32>(0.0));
    }
    let fr = f - floor(f);
    let depth = layer_depth(v, x);
    let bias = (depth_bias + texels * v.texel) / v.depth_range;
    let valid = vec4<f32>(
        tap_valid(geometry, v, base, depth, bias),
        tap_valid(geometry, v, base + vec2<i32>(1, 0), depth, bias),
        tap_valid(geometry, v, base + vec2<i32>(0, 1), depth, bias),
        tap_valid(geometry, v, base + vec2<i32>(1, 1), depth, bias),
    );
    let bilinear = vec4<f32>(
        (1.0 - fr.x) * (1.0 - fr.y),
        fr.x * (1.0 - fr.y),
        (1.0 - fr.x) * fr.y,
        fr.x * fr.y,
    );
    return Taps(base, valid * bilinear);
}

// Texels of depth tolerance for a layer that sees the surface (normal n) at x: two, as the
// layers' own resolution blurs depth by about that much, plus the depth a tilted surface gains
// across two texels (2 tan theta, theta between n and the viewing ray, capped at 20). Fixed
// layers keep two texels: they are only read where they face the surface (faces_layer). The
// camera layer sees the surface at any slope, and its taps are of the same surface the camera
// sees, so a tolerance growing towards grazing angles keeps silhouettes from being holes.
fn camera_layer_texels(v: ViewRaw, x: vec3<f32>, n: vec3<f32>) -> f32 {
    let c = max(abs(dot(n, normalize(x - v.eye))), 0.05);
    return 2.0 + 2.0 * sqrt(1.0 - c * c) / c;
}
