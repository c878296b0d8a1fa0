// Combination (METHOD.md section 5, step 3): the scene from the camera, in linear HDR.
// Translucent points average the accumulated radiance maps over the layers that see them (depth
// test with bias), times T(eta, n . w_o), plus GGX specular per light; opaque points are
// Lambertian. Direct light is shadowed through the light maps. Pixels that see no object show the
// environment map (equirectangular, lucent_formats::envlights convention) or the background colour.

#include "inc/lights.wgsl"
#include "inc/shading.wgsl"
#include "inc/mesh.wgsl"

@group(1) @binding(0) var<uniform> frame: FrameRaw;
@group(1) @binding(1) var<storage, read> views: array<ViewRaw>;
@group(1) @binding(2) var<storage, read> lights: array<LightRaw>;
@group(1) @binding(3) var lightmap_pos: texture_2d_array<f32>;
@group(1) @binding(4) var geometry: texture_2d_array<u32>;
@group(1) @binding(5) var<storage, read> accum: array<vec2<u32>>;
@group(1) @binding(6) var background_map: texture_2d<f32>;

// 1 where light `li` reaches x (light-map shadow test), else 0.
fn visibility(li: u32, x: vec3<f32>, n_l: f32) -> f32 {
    let light = lights[li];
    let face = light_face(light, x);
    let lview = views[light.info.y + face];
    let q = project(lview.view_proj, x);
    if (q.w <= 0.0) {
        return 1.0;
    }
    let t = ndc_to_texel(q.xy, frame.size.z);
    if (!in_map(t, frame.size.z)) {
        return 1.0;
    }
    let s = textureLoad(lightmap_pos, t, i32(light.info.z + face), 0);
    if (s.w == 0.0) {
        return 1.0;
    }
    var texel = light.params.x;
    if (light.info.x == 1u) {
        texel *= length(x - light.dir.xyz) / light.params.y;
    }
    // Constant bias plus a slope term: a texel spans texel / cos of depth on a tilted surface.
    let bias = frame.params.x + 2.0 * texel / max(n_l, 0.25);
    return select(0.0, 1.0, light_depth(light, lview, x) <= light_depth(light, lview, s.xyz) + bias);
}

fn accumulated(index: u32) -> vec3<f32> {
    let a = accum[index];
    return vec3<f32>(unpack2x16float(a.x), unpack2x16float(a.y).x) * frame.params.z;
}

// Average over the radiance-map layers that see x (normal n) of the bilinearly interpolated
// accumulated radiance; texels of another surface (depth differing by more than the bias) are
// left out.
fn subsurface(x: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let ws = frame.size.w;
    let first = frame.views.x + object.info.z;
    var total = vec3<f32>(0.0);
    var weight = 0.0;
    for (var k = 0u; k < object.info.w; k += 1u) {
        let layer_view = views[first + k];
        // A layer whose camera sees the surface from behind cannot see x (closed surfaces); this
        // also keeps the far side of parts thinner than the bias (ears) from taking the near
        // side's radiance. The margin allows for interpolated normals near silhouettes.
        if (dot(n, layer_view.axis.xyz) > 0.2) {
            continue;
        }
        let layer = object.info.z + k;
        let q = project(layer_view.view_proj, x);
        let bias = (frame.params.x + 2.0 * layer_view.axis.w) / layer_view.extent.x;
        let f = vec2<f32>(q.x * 0.5 + 0.5, 0.5 - q.y * 0.5) * f32(ws) - vec2<f32>(0.5);
        let base = vec2<i32>(floor(f));
        let fr = f - floor(f);
        for (var c = 0u; c < 4u; c += 1u) {
            let o = vec2<i32>(i32(c & 1u), i32(c >> 1u));
            let t = base + o;
            if (!in_map(t, ws)) {
                continue;
            }
            let g = textureLoad(geometry, t, i32(layer), 0).x;
            if (g == EMPTY_TEXEL || abs(q.z - geometry_depth(g)) > bias) {
                continue;
            }
            let w2 = select(vec2<f32>(1.0) - fr, fr, vec2<i32>(o) == vec2<i32>(1));
            let w = w2.x * w2.y;
            total += w * accumulated((layer * ws + u32(t.y)) * ws + u32(t.x));
            weight += w;
        }
    }
    if (weight <= 0.0) {
        return vec3<f32>(0.0);
    }
    return total / weight;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let x = in.world;
    var n = normalize(in.normal);
    if (!front) {
        n = -n;
    }
    let wo = normalize(view.eye.xyz - x);
    var colour = vec3<f32>(0.0);
    let translucent = object.info.y == 1u;
    if (translucent) {
        let eta = object.surface.x;
        colour = fresnel_t(clamp(dot(n, wo), 0.0, 1.0), eta) * subsurface(x, n);
    }
    for (var li = 0u; li < frame.counts.x; li += 1u) {
        let inc = incident(lights[li], x);
        let n_l = dot(n, inc.wl);
        if (n_l <= 0.0) {
            continue;
        }
        let lit = inc.e * n_l * visibility(li, x, n_l);
        if (translucent) {
            colour += specular(n, wo, inc.wl, object.surface.y, object.surface.x) * lit;
        } else {
            colour += lambert(object.surface.xyz) * lit;
        }
    }
    return vec4<f32>(colour, 1.0);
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
fn fs_background(in: BackgroundOut) -> @location(0) vec4<f32> {
    if (frame.seed.w == 0u) {
        return vec4<f32>(frame.background.xyz, 1.0);
    }
    let ndc = vec2<f32>(in.clip.x / f32(frame.size.x) * 2.0 - 1.0, 1.0 - in.clip.y / f32(frame.size.y) * 2.0);
    let camera = views[0];
    let far = unproject(camera.inv_view_proj, vec3<f32>(ndc, 0.5));
    let d = normalize(far - camera.eye.xyz);
    return vec4<f32>(sample_background(direction_to_uv(d)), 1.0);
}
