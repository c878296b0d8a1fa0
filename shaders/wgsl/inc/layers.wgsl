// Which radiance-map texels see a surface point: the lookup the combination pass makes to read
// the accumulated radiance, and the accumulation pass makes to find the camera-layer texels that
// no fixed layer sees. One function for both, so that they agree on what "seen" means.

#include "inc/frame.wgsl"

// The four bilinear taps of one layer around a point's projection: the first texel and the
// weight of each tap (c = 0..3 at base + (c & 1, c >> 1)), 0 for taps outside the map, empty, or
// on another surface.
struct Taps {
    base: vec2<i32>,
    weight: vec4<f32>,
}

fn tap_texel(t: Taps, c: u32) -> vec2<i32> {
    return t.base + vec2<i32>(i32(c & 1u), i32(c >> 1u));
}

// A layer whose view sees the surface (normal n) from behind cannot see x (closed surfaces);
// this also keeps the far side of parts thinner than the bias (ears) from taking the near side's
// radiance. The margin allows for interpolated normals near silhouettes. Perspective (camera)
// layers look along the ray from their eye.
fn faces_layer(v: ViewRaw, x: vec3<f32>, n: vec3<f32>) -> bool {
    var d = v.axis.xyz;
    if (v.eye.w == 1.0) {
        d = normalize(x - v.eye.xyz);
    }
    return dot(n, d) <= 0.2;
}

// Taps of layer `layer` (view v, geometry `geometry`, ws x ws texels) that hold the surface at x:
// texels whose stored depth differs from x's by more than the bias (a constant plus `texels`
// texels, in layer depth units) belong to another surface.
fn layer_taps(geometry: texture_2d_array<u32>, v: ViewRaw, layer: u32, x: vec3<f32>, ws: u32, depth_bias: f32, texels: f32) -> Taps {
    let q = project(v.view_proj, x);
    let depth = layer_depth(v, x);
    let bias = (depth_bias + texels * v.axis.w) / v.extent.x;
    let f = vec2<f32>(q.x * 0.5 + 0.5, 0.5 - q.y * 0.5) * f32(ws) - vec2<f32>(0.5);
    let base = vec2<i32>(floor(f));
    let fr = f - floor(f);
    var taps = Taps(base, vec4<f32>(0.0));
    if (q.w <= 0.0) {
        return taps;
    }
    for (var c = 0u; c < 4u; c += 1u) {
        let t = tap_texel(taps, c);
        if (!in_map(t, ws)) {
            continue;
        }
        let g = textureLoad(geometry, t, i32(layer), 0).x;
        if (g == EMPTY_TEXEL || abs(depth - geometry_depth(g)) > bias) {
            continue;
        }
        let o = vec2<i32>(i32(c & 1u), i32(c >> 1u));
        let w2 = select(vec2<f32>(1.0) - fr, fr, o == vec2<i32>(1));
        taps.weight[c] = w2.x * w2.y;
    }
    return taps;
}

// Texels of depth tolerance for a layer that sees the surface (normal n) at x: two, as the
// layers' own resolution blurs depth by about that much, plus the depth a tilted surface gains
// across two texels (2 tan theta, theta between n and the viewing ray, capped at 20). Fixed
// layers keep two texels: they are only read where they face the surface (faces_layer). The
// camera layer sees the surface at any slope, and its taps are of the same surface the camera
// sees, so a tolerance growing towards grazing angles keeps silhouettes from being holes.
fn camera_layer_texels(v: ViewRaw, x: vec3<f32>, n: vec3<f32>) -> f32 {
    let c = max(abs(dot(n, normalize(x - v.eye.xyz))), 0.05);
    return 2.0 + 2.0 * sqrt(1.0 - c * c) / c;
}
