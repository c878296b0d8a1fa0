// Tone mapping, the WGSL twin of lucent_engine::tonemap (same names, same order).
// TONE_MAP_EXPONENTIAL: the seed's 1 - exp(-x) followed by x^(1/gamma); TONE_MAP_SRGB: clamp
// and sRGB encode.

#include "inc/constants.wgsl"

fn srgb_encode(c: f32) -> f32 {
    if (c <= 0.0031308) {
        return 12.92 * c;
    }
    return 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

fn tonemap(rgb: vec3<f32>, exposure: f32, kind: u32, gamma: f32) -> vec3<f32> {
    let x = max(rgb * exposure, vec3<f32>(0.0));
    if (kind == TONE_MAP_EXPONENTIAL) {
        return pow(vec3<f32>(1.0) - exp(-x), vec3<f32>(1.0 / gamma));
    }
    let c = min(x, vec3<f32>(1.0));
    return vec3<f32>(srgb_encode(c.x), srgb_encode(c.y), srgb_encode(c.z));
}
