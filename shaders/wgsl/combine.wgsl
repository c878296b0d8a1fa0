// Combination (METHOD.md section 5, step 3): the scene from the camera, in linear HDR.
// Translucent points average the accumulated radiance maps over the fixed layers that see them
// (depth test with bias), or where none does read their object's camera layer, times
// T(eta, n . w_o), plus GGX specular per light; opaque points are Lambertian. A second target
// records per pixel which layers gave the subsurface light, for the coverage count. Direct light
// is shadowed through the light maps. Pixels that see no object show the environment map
// (equirectangular, lucent_formats::envlights convention) or the background colour.

#include "inc/lights.wgsl"
#include "inc/shading.wgsl"
#include "inc/mesh.wgsl"
#include "inc/layers.wgsl"
#include "inc/texture.wgsl"

@group(1) @binding(0) var<uniform> frame: FrameRaw;
@group(1) @binding(1) var<storage, read> views: array<ViewRaw>;
@group(1) @binding(2) var<storage, read> lights: array<LightRaw>;
@group(1) @binding(3) var lightmap_pos: texture_2d_array<f32>;
@group(1) @binding(4) var geometry: texture_2d_array<u32>;
@group(1) @binding(5) var accum: texture_2d_array<u32>;
@group(1) @binding(6) var background_map: texture_2d<f32>;

// 1 where light `li` reaches x (light-map shadow test), else 0.
fn visibility(li: u32, x: vec3<f32>, n_l: f32) -> f32 {
    let light = lights[li];
    let face = light_face(light, x);
    let lview = views[light.first_view + face];
    let q = project(lview.view_proj, x);
    if (q.w <= 0.0) {
        return 1.0;
    }
    let t = ndc_to_texel(q.xy, frame.light_size);
    if (!in_map(t, frame.light_size)) {
        return 1.0;
    }
    let s = textureLoad(lightmap_pos, t, i32(light.first_layer + face), 0);
    if (s.w == 0.0) {
        return 1.0;
    }
    var texel = light.texel;
    if (light.kind == LIGHT_POINT) {
        texel *= length(x - light.dir.xyz) / light.focus_distance;
    }
    // Constant bias plus a slope term: a texel spans texel / cos of depth on a tilted surface.
    let bias = frame.depth_bias + 2.0 * texel / max(n_l, 0.25);
    return select(0.0, 1.0, light_depth(light, lview, x) <= light_depth(light, lview, s.xyz) + bias);
}

// Weight w times the accumulated radiance of texel t of layer v's tile (rgb) and w (a), or 0
// where w is 0 or the texel is a camera-layer texel that was not accumulated (not in use).
fn tap_radiance(v: ViewRaw, t: vec2<i32>, w: f32) -> vec4<f32> {
    if (w <= 0.0) {
        return vec4<f32>(0.0);
    }
    let at = page_texel(v, t);
    let page = 2 * i32(v.page);
    let a = unpack_radiance(vec2<u32>(
        textureLoad(accum, at, page, 0).x,
        textureLoad(accum, at, page + 1, 0).x,
    ));
    if (a.w == 0.0) {
        return vec4<f32>(0.0);
    }
    return vec4<f32>(w * a.xyz * frame.accumulation_scale, w);
}

// The bilinearly interpolated accumulated radiance of layer v at x (rgb) and the weight of the
// taps that hold x's surface (a), with a depth tolerance of `texels` texels (layer_taps). While
// the layer holds few frames (FRAME_FILTER, FRAME_FILTER_CAMERA), the spatial filter instead.
fn layer_radiance(v: ViewRaw, x: vec3<f32>, texels: f32) -> vec4<f32> {
    let bit = select(FRAME_FILTER, FRAME_FILTER_CAMERA, v.layer_kind == LAYER_CAMERA);
    if ((frame.flags & bit) != 0u) {
        return filtered_radiance(v, x, texels);
    }
    let taps = layer_taps(geometry, v, x, frame.depth_bias, texels);
    if (all(taps.weight == vec4<f32>(0.0))) {
        return vec4<f32>(0.0);
    }
    return tap_radiance(v, taps.base, taps.weight.x)
        + tap_radiance(v, taps.base + vec2<i32>(1, 0), taps.weight.y)
        + tap_radiance(v, taps.base + vec2<i32>(0, 1), taps.weight.z)
        + tap_radiance(v, taps.base + vec2<i32>(1, 1), taps.weight.w);
}

// The spatial filter for maps with little history (the seed's "blurring" of noise): a tent of
// radius two texels over the 4 x 4 texels around x's projection, each tap kept only where it
// holds x's surface (tap_valid, as layer_taps). Against the bilinear taps it averages about
// four times as many texels' independent estimates (their sample rotations differ), for a
// blur of about one texel more; the combination reads the maps this way only during the first
// frames after a restart (lucent_engine::gpu::plan), so a converged image is unchanged.
fn filtered_radiance(v: ViewRaw, x: vec3<f32>, texels: f32) -> vec4<f32> {
    let q = project(v.view_proj, x);
    if (q.w <= 0.0) {
        return vec4<f32>(0.0);
    }
    let depth = layer_depth(v, x);
    let bias = (frame.depth_bias + texels * v.texel) / v.depth_range;
    let f = vec2<f32>(q.x * 0.5 + 0.5, 0.5 - q.y * 0.5) * vec2<f32>(v.tile.zw) - vec2<f32>(0.5);
    let base = vec2<i32>(floor(f)) - vec2<i32>(1);
    var sum = vec4<f32>(0.0);
    for (var c = 0u; c < 16u; c += 1u) {
        let t = base + vec2<i32>(i32(c % 4u), i32(c / 4u));
        let d = abs(vec2<f32>(t) - f);
        let tent = max(vec2<f32>(1.0) - 0.5 * d, vec2<f32>(0.0));
        sum += tap_radiance(v, t, tent.x * tent.y * tap_valid(geometry, v, t, depth, bias));
    }
    return sum;
}

struct Subsurface {
    radiance: vec3<f32>,
    // Which layers gave the light (the coverage target's codes, counted by coverage.wgsl): the
    // fixed layers (SEEN_FIXED), only the camera layer (SEEN_CAMERA) or none, a hole (SEEN_NONE).
    seen: u32,
}

// Average over the fixed radiance-map layers that see x (normal n); where none does, the
// object's camera layer, which sees what the camera sees.
fn subsurface(x: vec3<f32>, n: vec3<f32>) -> Subsurface {
    let first = frame.first_layer_view + object.first_layer;
    var sum = vec4<f32>(0.0);
    for (var k = 0u; k < object.layers; k += 1u) {
        let v = views[first + k];
        if (faces_layer(v, x, n)) {
            sum += layer_radiance(v, x, 2.0);
        }
    }
    if (sum.w > 0.0) {
        return Subsurface(sum.xyz / sum.w, SEEN_FIXED);
    }
    let camera_view = views[frame.first_layer_view + object.camera_layer];
    let texels = camera_layer_texels(camera_view, x, n);
    let camera = layer_radiance(camera_view, x, texels);
    if (camera.w > 0.0) {
        return Subsurface(camera.xyz / camera.w, SEEN_CAMERA);
    }
    let near = camera_texels_around(camera_view, x, texels);
    if (near.w > 0.0) {
        return Subsurface(near.xyz / near.w, SEEN_CAMERA);
    }
    return Subsurface(vec3<f32>(0.0), SEEN_NONE);
}

// The mean of the accumulated camera-layer texels of x's surface in the 4 x 4 block around x's
// projection: for parts thinner than a texel (horns, claws), whose pixel centre the camera hits
// while the four nearest texel centres miss them.
fn camera_texels_around(v: ViewRaw, x: vec3<f32>, texels: f32) -> vec4<f32> {
    let q = project(v.view_proj, x);
    let depth = layer_depth(v, x);
    let bias = (frame.depth_bias + texels * v.texel) / v.depth_range;
    let f = vec2<f32>(q.x * 0.5 + 0.5, 0.5 - q.y * 0.5) * vec2<f32>(v.tile.zw) - vec2<f32>(0.5);
    let base = vec2<i32>(floor(f)) - vec2<i32>(1);
    var sum = vec4<f32>(0.0);
    for (var c = 0u; c < 16u; c += 1u) {
        let t = base + vec2<i32>(i32(c % 4u), i32(c / 4u));
        sum += tap_radiance(v, t, tap_valid(geometry, v, t, depth, bias));
    }
    return sum;
}

struct CombineOut {
    @location(0) colour: vec4<f32>,
    // SEEN_OPAQUE for opaque objects and the background, else Subsurface.seen.
    @location(1) seen: u32,
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> CombineOut {
    let x = in.world;
    var n = normalize(in.normal);
    let wo = normalize(view.eye - x);
    // The back of a triangle (an open mesh seen from behind) is shaded with the normal turned
    // towards the viewer, unless the vertex normal already faces the viewer: then the triangle's
    // winding is inverted (scanned meshes have such triangles at non-manifold edges) and turning
    // the normal would make an outer surface point inwards, leaving it black.
    if (!front && dot(n, wo) < 0.0) {
        n = -n;
    }
    var colour = vec3<f32>(0.0);
    var seen = SEEN_OPAQUE;
    let translucent = object.kind == OBJECT_TRANSLUCENT;
    // Opaque: the albedo times the base-colour texture at the transformed coordinates.
    var albedo = object.albedo;
    if (!translucent && object.texture > 0u) {
        albedo *= object_texture(object, in.uv);
    }
    if (translucent) {
        let s = subsurface(x, n);
        colour = fresnel_t(clamp(dot(n, wo), 0.0, 1.0), object.eta) * s.radiance;
        seen = s.seen;
    }
    for (var li = 0u; li < frame.lights; li += 1u) {
        let inc = incident(lights[li], x);
        let n_l = dot(n, inc.wl);
        if (n_l <= 0.0) {
            continue;
        }
        let lit = inc.e * n_l * visibility(li, x, n_l);
        if (translucent) {
            colour += specular(n, wo, inc.wl, object.roughness, object.eta) * lit;
        } else {
            colour += lambert(albedo) * lit;
        }
    }
    return CombineOut(vec4<f32>(colour, 1.0), seen);
}

struct BackgroundOut {
    @builtin(position) clip: vec4<f32>,
}

// One triangle covering the screen.
@vertex
fn vs_background(@builtin(vertex_index) i: u32) -> BackgroundOut {
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - vec2<f32>(1.0);
    return BackgroundOut(vec4<f32>(p, 1.0, 1.0));
}

// Equirectangular coordinates of a unit direction (lucent_formats::envlights::direction_to_uv).
fn direction_to_uv(d: vec3<f32>) -> vec2<f32> {
    let phi = atan2(d.x, -d.z);
    let u = fract(phi / (2.0 * PI));
    let v = acos(clamp(d.y, -1.0, 1.0)) / PI;
    return vec2<f32>(u, v);
}

// Bilinear lookup with texel centres at (i + 0.5) / size, wrapping in u and clamping in v.
fn sample_background(uv: vec2<f32>) -> vec3<f32> {
    let size = vec2<i32>(textureDimensions(background_map));
    let f = uv * vec2<f32>(size) - vec2<f32>(0.5);
    let base = vec2<i32>(floor(f));
    let fr = f - floor(f);
    var sum = vec3<f32>(0.0);
    for (var c = 0u; c < 4u; c += 1u) {
        let o = vec2<i32>(i32(c & 1u), i32(c >> 1u));
        var t = base + o;
        t.x = ((t.x % size.x) + size.x) % size.x;
        t.y = clamp(t.y, 0, size.y - 1);
        let w2 = select(vec2<f32>(1.0) - fr, fr, o == vec2<i32>(1));
        sum += w2.x * w2.y * textureLoad(background_map, t, 0).xyz;
    }
    return sum;
}

@fragment
fn fs_background(in: BackgroundOut) -> CombineOut {
    if ((frame.flags & FRAME_BACKGROUND_MAP) == 0u) {
        return CombineOut(vec4<f32>(frame.background.xyz, 1.0), SEEN_OPAQUE);
    }
    let ndc = vec2<f32>(in.clip.x / f32(frame.width) * 2.0 - 1.0, 1.0 - in.clip.y / f32(frame.height) * 2.0);
    let camera = views[0];
    let far = unproject(camera.inv_view_proj, vec3<f32>(ndc, 0.5));
    let d = normalize(far - camera.eye);
    return CombineOut(vec4<f32>(sample_background(direction_to_uv(d)), 1.0), SEEN_OPAQUE);
}
