// Radiance accumulation (METHOD.md section 5, step 2): for every covered radiance-map texel x_o
// and every light, N samples of the light's projection plane on a disk around x_o's projection,
// looked up in the light map, estimate
//     L(x_o) = sum over lights of Integral over the plane of T(eta, n_i . w_l) S_d(x_i, w_l; x_o) E dp
// (the cosine n_i . w_l cancels against the projected measure). The result is averaged with the
// previous frames' (progressive refinement); T(eta, w_o) is applied when the maps are viewed.
//
// Sampling: M precomputed points u in [0, 1)^2 (lucent_engine::sampling), N consecutive ones from
// a hashed aligned start with a hashed digital shift per texel, light and frame, warped onto the disk by
// inc/disk.wgsl: the radius from the inverse CDF of a mixture of exponential pdfs (the three
// channels' ranges and the near field), truncated where the object's bounding sphere ends, the
// angle from the arc that lies inside it, and the weight the inverse of the area density
// divided by N; the disk is squashed along the tilt of the surface the light enters by.
//
// Point lights use the exact change of measure to the light's solid angle: with the plane
// through x_o perpendicular to the light's axis at distance d_o, dOmega = d_o / |p - x_l|^3 dp, so
// the integrand is T S_d I d_o / |p - x_l|^3, with w_l = normalize(x_l - x_i). This equals the
// surface integral of T S_d (I / |x_l - x_i|^2) (n_i . w_l) dA that the reference renderer takes.
//
// Camera layers (one per translucent object, seen from the camera) accumulate only the texels
// that no fixed layer fully sees, where the combination pass may need them; the others are
// marked not in use. Their running mean restarts whenever the camera moves
// (FrameRaw.camera_frames_before frames before this one). After a small motion of lights or
// objects the running means go on from a part of their history instead of restarting
// (lucent_engine::gpu::reuse).
//
// Each radiance layer is a tile of the atlas pages (ViewRaw.tile and page). The running mean of
// page p's texels is kept in layers 2p and 2p + 1 of `accum`, its two words (pack_radiance).

#include "inc/lights.wgsl"
#include "inc/bssrdf.wgsl"
#include "inc/tabulated.wgsl"
#include "inc/disk.wgsl"
#include "inc/layers.wgsl"

@group(0) @binding(0) var<uniform> frame: FrameRaw;
@group(0) @binding(1) var<storage, read> views: array<ViewRaw>;
@group(0) @binding(2) var<storage, read> lights: array<LightRaw>;
@group(0) @binding(4) var<storage, read> materials: array<MaterialRaw>;
@group(0) @binding(5) var<storage, read> pattern: array<vec2<f32>>;
@group(0) @binding(6) var lightmap_pos: texture_2d_array<f32>;
@group(0) @binding(7) var lightmap_normal: texture_2d_array<u32>;
@group(0) @binding(8) var geometry: texture_2d_array<u32>;
@group(0) @binding(9) var accum: texture_storage_2d_array<r32uint, read_write>;

// Orthonormal basis perpendicular to a unit vector (Duff et al. 2017).
fn basis(a: vec3<f32>) -> mat2x3<f32> {
    let s = select(-1.0, 1.0, a.z >= 0.0);
    let p = -1.0 / (s + a.z);
    let q = a.x * a.y * p;
    return mat2x3<f32>(
        vec3<f32>(1.0 + s * a.x * a.x * p, s * q, -s * a.x),
        vec3<f32>(q, s + a.y * a.y * p, -a.y),
    );
}

// Where the light ray through the plane point p meets the tangent plane of the light-map texel
// (stored point xt, normal nt): the entry point at sub-texel precision, so that the sharp near
// field of S_d (width about D) is not smeared over whole texels. Kept to within two texels of
// xt, which also rules out grazing texels.
fn entry_point(light: LightRaw, p: vec3<f32>, xt: vec3<f32>, nt: vec3<f32>) -> vec3<f32> {
    var origin = p;
    var dir = -light.dir.xyz;
    var texel = light.texel;
    if (light.kind == LIGHT_POINT) {
        origin = light.dir.xyz;
        dir = normalize(p - origin);
        texel *= length(xt - origin) / light.focus_distance;
    }
    let denom = dot(dir, nt);
    if (denom > -0.05) {
        return xt;
    }
    let x = origin + dir * (dot(xt - origin, nt) / denom);
    if (length(x - xt) > 2.0 * texel) {
        return xt;
    }
    return x;
}

// The light-map texel that the light ray through the plane point p falls on: its texel, layer
// and stored (entry point, object id + 1); the id is 0 where the ray leaves the map.
struct LightMapHit {
    texel: vec2<i32>,
    layer: i32,
    pos_id: vec4<f32>,
}

fn light_map_hit(light: LightRaw, p: vec3<f32>) -> LightMapHit {
    let wl_size = frame.light_size;
    let face = light_face(light, p);
    var hit = LightMapHit(vec2<i32>(0), i32(light.first_layer + face), vec4<f32>(0.0));
    let q = project(views[light.first_view + face].view_proj, p);
    if (q.w <= 0.0) {
        return hit;
    }
    hit.texel = ndc_to_texel(q.xy, wl_size);
    if (in_map(hit.texel, wl_size)) {
        hit.pos_id = textureLoad(lightmap_pos, hit.texel, hit.layer, 0);
    }
    return hit;
}

// The circle on the disk's plane (through x_o, perpendicular to the light's axis) outside which
// no light ray meets the object's bounding sphere (centre, radius), widened by two light-map
// texels because a sample reads the texel it falls in: the disk sampler's support
// (inc/disk.wgsl). Its centre lies offset from x_o, in the unit direction towards (0 where it is
// x_o itself).
struct BoundingCircle {
    towards: vec3<f32>,
    offset: f32,
    radius: f32,
}

fn bounding_circle(light: LightRaw, bounds: vec4<f32>, xo: vec3<f32>, axis: vec3<f32>, d_o: f32) -> BoundingCircle {
    if (light.kind == LIGHT_DIRECTIONAL) {
        let to_c = bounds.xyz - xo;
        let across = to_c - dot(to_c, axis) * axis;
        let offset = length(across);
        let radius = bounds.w + 2.0 * light.texel;
        if (offset <= 1e-6 * radius) {
            return BoundingCircle(vec3<f32>(0.0), 0.0, radius);
        }
        return BoundingCircle(across / offset, offset, radius);
    }
    // A point light: the rays that meet the sphere lie in the cone of half-angle
    // asin(radius / |c - x_l|) (plus two texels' angle) around the direction to its centre, so
    // at most beta + that angle from the axis (beta the angle between them), and they cross the
    // plane at distance d_o from the light within d_o tan of it of x_o. Without such a bound (the
    // light inside the sphere, or rays parallel to the plane) the circle is unbounded.
    let unbounded = BoundingCircle(vec3<f32>(0.0), 0.0, 3.0e38);
    let to_c = bounds.xyz - light.dir.xyz;
    let dc = length(to_c);
    if (dc <= bounds.w) {
        return unbounded;
    }
    let beta = acos(clamp(dot(to_c / dc, axis), -1.0, 1.0));
    let widest = beta + asin(bounds.w / dc) + 2.0 * light.texel / light.focus_distance;
    if (widest >= 0.49 * PI) {
        return unbounded;
    }
    return BoundingCircle(vec3<f32>(0.0), 0.0, d_o * tan(widest));
}

fn light_contribution(li: u32, obj_id: u32, m: MaterialRaw, bounds: vec4<f32>, xo: vec3<f32>, no: vec3<f32>, key: u32) -> vec3<f32> {
    let light = lights[li];
    var axis: vec3<f32>;
    var d_o = 0.0;
    if (light.kind == LIGHT_DIRECTIONAL) {
        axis = -light.dir.xyz;
    } else {
        let to_x = xo - light.dir.xyz;
        d_o = length(to_x);
        axis = to_x / max(d_o, 1e-20);
    }
    // Whether x_o is lit: the light ray through it reaches this object first, at x_o itself
    // (within two texels along the axis). Then S_d peaks at x_o, and the disk sampler gives its
    // near field a component.
    let centre = light_map_hit(light, xo);
    let lit = u32(centre.pos_id.w) == obj_id
        && dot(xo - centre.pos_id.xyz, axis) <= 2.0 * light.texel;
    // The light enters through a surface that the disk's plane sees squashed along its tilt
    // (inc/disk.wgsl): x_o's own where it is lit, else the light-map texel's under x_o where
    // that is this object's. The disk is sampled in unsquashed coordinates q and mapped to the
    // plane by p = S q, with the bounding circle and the radius taken over.
    var squash = DiskSquash(vec3<f32>(0.0), 1.0);
    if (lit) {
        squash = disk_squash_new(no, axis);
    } else if (u32(centre.pos_id.w) == obj_id) {
        let entry = textureLoad(lightmap_normal, centre.texel, centre.layer, 0).x;
        squash = disk_squash_new(unpack_normal(entry), axis);
    }
    let plane_circle = bounding_circle(light, bounds, xo, axis, d_o);
    let towards = disk_unsquash(squash, plane_circle.towards * plane_circle.offset);
    var circle = BoundingCircle(vec3<f32>(0.0), 0.0, min(plane_circle.radius / squash.factor, 3.0e38));
    if (length(towards) > 1e-6 * circle.radius) {
        circle = BoundingCircle(normalize(towards), length(towards), circle.radius);
    }
    var uv = basis(axis);
    if (circle.offset > 0.0) {
        uv = mat2x3<f32>(circle.towards, cross(axis, circle.towards));
    }
    let disk = disk_new(
        disk_rates(m),
        disk_mix(m, lit),
        frame.disk_radius / sampling_sigma(m) / squash.factor,
        circle.offset,
        circle.radius,
    );
    // N samples, split among an environment's lights (LightRaw.samples).
    let n = light.samples;
    let count = frame.pattern_points;
    let h0 = pcg(key ^ pcg(li + 0x68e31da4u));
    let h = pcg(h0);
    let start = disk_window_start(h, count, n);
    let mask = vec2<u32>(pcg(h), pcg(h ^ 0x5bd1e995u)) >> vec2<u32>(8u);
    let eta = m.fresnel.x;
    var sum = vec3<f32>(0.0);
    for (var j = 0u; j < n; j += 1u) {
        let ds = disk_warp(disk, disk_point(pattern[(start + j) % count], mask));
        let p = xo + disk_squash(squash, ds.r * (cos(ds.phi) * uv[0] + sin(ds.phi) * uv[1]));
        let hit = light_map_hit(light, p);
        // Samples on empty texels or on another object see no light entering this one.
        if (u32(hit.pos_id.w) != obj_id) {
            continue;
        }
        let entry = textureLoad(lightmap_normal, hit.texel, hit.layer, 0);
        let ni = unpack_normal(entry.x);
        let xi = entry_point(light, p, hit.pos_id.xyz, ni);
        var wl: vec3<f32>;
        var e: vec3<f32>;
        if (light.kind == LIGHT_DIRECTIONAL) {
            wl = light.dir.xyz;
            e = light.colour.xyz;
        } else {
            wl = normalize(light.dir.xyz - xi);
            let lp = length(p - light.dir.xyz);
            e = light.colour.xyz * d_o / (lp * lp * lp);
        }
        var sd: vec3<f32>;
        if (frame.model == MODEL_DIRECTIONAL) {
            sd = sd_directional(m, xi, ni, wl, xo, no);
        } else if (frame.model == MODEL_STANDARD) {
            sd = sd_standard(m, xi, xo);
        } else {
            sd = sd_tabulated(m, xi, ni, wl, xo, no);
        }
        // A texture scales the light entering at x_i by its colour there (lightmap.wgsl).
        if ((frame.flags & FRAME_ENTRY_TINT) != 0u) {
            e *= unpack_rgb9e5(entry.y);
        }
        sum += squash.factor * ds.weight * fresnel_t(max(dot(ni, wl), 0.0), eta) * sd * e;
    }
    return sum / f32(n);
}

// Whether one of the fixed layers first..first + k sees the point x (normal n) with all four of
// its bilinear taps, facing it squarely: then the combination pass finds the fixed layers'
// radiance at x and at every pixel next to it, and the camera layer is not needed there. The
// test is stricter than the combination's (any tap of any facing layer) so that pixels near the
// edge of what the fixed layers see still find accumulated camera texels.
fn fixed_layers_see(first: u32, k: u32, x: vec3<f32>, n: vec3<f32>) -> bool {
    for (var j = 0u; j < k; j += 1u) {
        let v = views[frame.first_layer_view + first + j];
        if (dot(n, v.axis) > 0.0) {
            continue;
        }
        let taps = layer_taps(geometry, v, x, frame.depth_bias, 2.0);
        if (dot(taps.weight, vec4<f32>(1.0)) >= 0.999) {
            return true;
        }
    }
    return false;
}

struct TileOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) layer: u32,
}

// One triangle covering the viewport, which the pass sets to the layer's tile size at the
// origin of the geometry pass's scratch target; the layer is the draw's instance.
@vertex
fn vs_tile(@builtin(vertex_index) i: u32, @builtin(instance_index) layer: u32) -> TileOut {
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - vec2<f32>(1.0);
    return TileOut(vec4<f32>(p, 0.0, 1.0), layer);
}

// One frame's estimate x (radiance / scale) of one texel of the layer's tile, folded into its
// running mean: mean' = mean + (x - mean) / (n + 1), n frames before this one, read and written
// in place as inc/frame.wgsl's pack_radiance. The colour target is only the raster's extent
// (written with an empty mask): the result goes to `accum`, each fragment to its own texel.
@fragment
fn fs_main(in: TileOut) -> @location(0) u32 {
    let layer = in.layer;
    let view = views[frame.first_layer_view + layer];
    let local = vec2<i32>(floor(in.clip.xy));
    let at = page_texel(view, local);
    let page = i32(view.page);
    let texel = textureLoad(geometry, at, page, 0).x;
    if (texel == EMPTY_TEXEL) {
        return 0u;
    }
    let obj = view.object;
    let m = materials[obj];
    let size = vec2<f32>(view.tile.zw);
    let ndc = vec2<f32>(
        (f32(local.x) + 0.5) / size.x * 2.0 - 1.0,
        1.0 - (f32(local.y) + 0.5) / size.y * 2.0,
    );
    let xo = layer_point(view, ndc, geometry_depth(texel));
    let no = geometry_normal(texel);
    let camera = view.layer_kind == LAYER_CAMERA;
    var words = vec2<u32>(0u);
    if (!(camera && fixed_layers_see(view.object_first_layer, view.object_layers, xo, no))) {
        let before = select(frame.frames_before, frame.camera_frames_before, camera);
        let sequence = select(frame.sequence, frame.camera_sequence, camera);
        // One key per texel and frame, from the seed: rotations differ per texel and per frame.
        let index = (layer << 24u) ^ (u32(local.y) << 12u) ^ u32(local.x);
        let key = pcg(index ^ pcg(frame.seed_low ^ pcg(frame.seed_high ^ pcg(sequence))));
        var l = vec3<f32>(0.0);
        for (var li = 0u; li < frame.lights; li += 1u) {
            l += light_contribution(li, obj + 1u, m, view.bounds, xo, no, key);
        }
        var mean = l / frame.accumulation_scale;
        // A texel that held no radiance (one a motion uncovered) starts afresh.
        if (before > 0u) {
            let old = unpack_radiance(vec2<u32>(
                textureLoad(accum, at, 2 * page).x,
                textureLoad(accum, at, 2 * page + 1).x,
            ));
            if (old.w > 0.5) {
                mean = old.xyz + (mean - old.xyz) / f32(before + 1u);
            }
        }
        words = pack_radiance(mean, true);
    }
    textureStore(accum, at, 2 * page, vec4<u32>(words.x));
    textureStore(accum, at, 2 * page + 1, vec4<u32>(words.y));
    return 0u;
}
