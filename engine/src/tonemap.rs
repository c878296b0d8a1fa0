//! Tone mapping from linear radiance to 8-bit display values, shared by the real-time renderer
//! (its WGSL twin is `shaders/wgsl/inc/tonemap.wgsl`), the reference renderer and `lucent diff`,
//! so that images compared with each other went through exactly the same curve.

use glam::Vec3;
use lucent_formats::image::{HdrImage, LdrImage};
use lucent_formats::scene::ToneMap;

/// GPU encoding of [`ToneMap`]: (kind, gamma) as the WGSL `tonemap` function takes them.
pub fn gpu_params(tone_map: ToneMap) -> (u32, f32) {
    use lucent_shaders::constants::{TONE_MAP_EXPONENTIAL, TONE_MAP_SRGB};
    match tone_map {
        ToneMap::Exponential { gamma } => (TONE_MAP_EXPONENTIAL, gamma),
        ToneMap::Srgb => (TONE_MAP_SRGB, 2.4),
    }
}

/// sRGB transfer function for a value in [0, 1].
pub fn srgb_encode(c: f32) -> f32 {
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Display value in [0, 1] per channel.
pub fn tonemap(rgb: Vec3, exposure: f32, tone_map: ToneMap) -> Vec3 {
    let x = (rgb * exposure).max(Vec3::ZERO);
    match tone_map {
        ToneMap::Exponential { gamma } => (Vec3::ONE - (-x).exp()).powf(1.0 / gamma),
        ToneMap::Srgb => {
            let c = x.min(Vec3::ONE);
            Vec3::new(srgb_encode(c.x), srgb_encode(c.y), srgb_encode(c.z))
        }
    }
}

/// Quantises a display value to 8 bits (round to nearest).
pub fn quantise(c: Vec3) -> [u8; 3] {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    [q(c.x), q(c.y), q(c.z)]
}

/// Tone maps a whole HDR image to an 8-bit image; NaN pixels become black.
pub fn tonemap_image(image: &HdrImage, exposure: f32, tone_map: ToneMap) -> LdrImage {
    LdrImage {
        width: image.width,
        height: image.height,
        pixels: image
            .pixels
            .iter()
            .map(|p| {
                let v = Vec3::from(*p);
                let v = if v.is_finite() { v } else { Vec3::ZERO };
                quantise(tonemap(v, exposure, tone_map))
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_matches_closed_form_and_is_monotone() {
        let t = ToneMap::Exponential { gamma: 1.8 };
        let y = tonemap(Vec3::splat(1.0), 1.0, t).x;
        assert!((y - (1.0 - (-1.0f32).exp()).powf(1.0 / 1.8)).abs() < 1e-6);
        let mut last = -1.0;
        for i in 0..100 {
            let v = tonemap(Vec3::splat(i as f32 * 0.1), 1.0, t).x;
            assert!(v > last);
            last = v;
        }
        assert!(last < 1.0);
    }

    #[test]
    fn srgb_is_continuous_at_the_knee() {
        let a = srgb_encode(0.0031308);
        let b = srgb_encode(0.0031309);
        assert!((a - b).abs() < 1e-5);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-6);
    }
}
