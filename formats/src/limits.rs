//! The documented upper limits of Lucent's inputs (README, "Inputs and outputs"), and the
//! formatting of out-of-range values in messages.
//!
//! The limits keep every value that reaches a renderer finite in 32-bit floats, products
//! included: a position within [`MAX_COORDINATE`] has a squared length (and a cross product of
//! edges) far below `f32::MAX`, a coefficient within [`MAX_COEFFICIENT`] keeps
//! `sigma_tr = sqrt(3 sigma_a sigma_t')` and `1 / sigma_t'` finite, and a radiometric value within
//! [`MAX_RADIOMETRIC`] summed over every light, sample and frame stays finite.

/// Largest distance from the origin of any position or vector component, in scene units (meshes
/// after their object's scale and translation, camera, point lights, directions as written).
pub const MAX_COORDINATE: f32 = 1e7;

/// Smallest length of a direction as written (directions need not be unit vectors).
pub const MIN_DIRECTION: f32 = 1e-6;

/// N: most BSSRDF samples per radiance-map texel, per light, per frame.
pub const MAX_SAMPLES: u32 = 4096;

/// K: most radiance-map directions of one translucent object.
pub const MAX_DIRECTIONS: u32 = 64;

/// Smallest side of a radiance or light map, and the largest of each (W_s, W_l), in texels.
pub const MIN_MAP_SIZE: u32 = 8;
pub const MAX_RADIANCE_SIZE: u32 = 4096;
pub const MAX_LIGHT_SIZE: u32 = 8192;

/// `unit_mm` range: millimetres per scene unit.
pub const UNIT_MM: (f32, f32) = (1e-6, 1e6);

/// Largest absorption or scattering coefficient after density and unit conversion, per scene
/// unit; the extinction sigma_a + sigma_s' must also be at least [`MIN_EXTINCTION`] in every
/// channel (a thinner medium would scatter light over more than a million scene units).
pub const MAX_COEFFICIENT: f32 = 1e6;

/// Smallest extinction sigma_a + sigma_s' per scene unit of a translucent material.
pub const MIN_EXTINCTION: f32 = 1e-6;

/// Largest light strength (irradiance or intensity times colour, environment light irradiance
/// times scale) and background colour.
pub const MAX_RADIOMETRIC: f32 = 1e12;

/// Largest radiance of an environment map's pixel: the map's integral over the sphere (at most
/// 4 pi times this), and so every imported light, stays within [`MAX_RADIOMETRIC`].
pub const MAX_MAP_RADIANCE: f32 = 1e10;

/// Largest exposure, and range of the exponential tone map's display gamma.
pub const MAX_EXPOSURE: f32 = 1e6;
pub const GAMMA: (f32, f32) = (0.01, 100.0);

/// Most light maps a scene may need: one per directional light (an environment's lights count
/// one each), six per point light (a cube map). 256 is the texture-array size every wgpu
/// adapter supports.
pub const MAX_LIGHT_MAPS: usize = 256;

/// Most objects in a scene.
pub const MAX_OBJECTS: usize = 4096;

/// Most vertices and triangles of one mesh (the 871k-triangle dragon fits forty times).
pub const MAX_MESH_ELEMENTS: usize = 1 << 25;

/// Largest mesh or image file read, in bytes (glTF buffers included).
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// Largest image side in pixels (EXR maps and PNG images read).
pub const MAX_IMAGE_SIDE: usize = 16384;

/// A value for a message: an infinity is what a too-large literal (beyond 3.4e38) reads as, so
/// say so instead of printing `inf`.
pub fn show(v: f32) -> String {
    if v.is_infinite() {
        let sign = if v < 0.0 { "-" } else { "" };
        format!("{sign}inf (a number beyond the 3.4e38 range of 32-bit floats)")
    } else {
        format!("{v}")
    }
}

/// Shows an RGB or XYZ triple with [`show`].
pub fn show3(v: &[f32; 3]) -> String {
    format!("({}, {}, {})", show(v[0]), show(v[1]), show(v[2]))
}

/// Whether every component is finite and within `max` in magnitude.
pub fn within(v: &[f32; 3], max: f32) -> bool {
    v.iter().all(|c| c.is_finite() && c.abs() <= max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn infinity_is_explained_and_limits_keep_products_finite() {
        assert!(show(f32::INFINITY).contains("3.4e38"));
        assert_eq!(show(2.5), "2.5");
        // Edge cross products of meshes within the coordinate limit stay finite.
        let e = 2.0 * MAX_COORDINATE;
        assert!((e * e * e * e * 3.0).is_finite());
        let st = 2.0 * MAX_COEFFICIENT;
        assert!((3.0 * MAX_COEFFICIENT * st).sqrt().is_finite());
        assert!((1.0 / (3.0 * MIN_EXTINCTION)).is_finite());
    }
}
