// Light incidence and light-map shadow tests, the WGSL twin of lucent_engine::shading::incident.
// Needs inc/frame.wgsl (LightRaw, ViewRaw) and a `lightmap_pos` texture_2d_array<f32> binding
// holding world position (xyz) and object id (w, 0 = empty) per light-map texel.

#include "inc/frame.wgsl"

struct Incident {
    // Unit vector towards the light.
    wl: vec3<f32>,
    // Irradiance perpendicular to wl.
    e: vec3<f32>,
    // Distance to the light (a large number for directional lights).
    dist: f32,
}

fn incident(light: LightRaw, x: vec3<f32>) -> Incident {
    if (light.kind == LIGHT_DIRECTIONAL) {
        return Incident(light.dir.xyz, light.colour.xyz, 1e30);
    }
    let to = light.dir.xyz - x;
    let d2 = max(dot(to, to), 1e-12);
    let d = sqrt(d2);
    return Incident(to / d, light.colour.xyz / d2, d);
}

// Which of the light's maps sees x: 0 for a single map; for a cube map the face of x's major
// axis seen from the light, in the order +x, -x, +y, -y, +z, -z (lucent_engine::gpu::raw::CUBE_FACES).
fn light_face(light: LightRaw, x: vec3<f32>) -> u32 {
    if (light.faces <= 1u) {
        return 0u;
    }
    let d = x - light.dir.xyz;
    let a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        return select(1u, 0u, d.x >= 0.0);
    }
    if (a.y >= a.z) {
        return select(3u, 2u, d.y >= 0.0);
    }
    return select(5u, 4u, d.z >= 0.0);
}

// Distance of x from the light along what the light map measures: along the light's axis for a
// directional light, from the light for a point light.
fn light_depth(light: LightRaw, view: ViewRaw, x: vec3<f32>) -> f32 {
    if (light.kind == LIGHT_DIRECTIONAL) {
        return dot(x - view.eye, view.axis);
    }
    return length(x - light.dir.xyz);
}
