//! The documented upper limits of Lucent's inputs (README, "Inputs and outputs"), the range
//! checks that the scene validator and the command line's flags share, and the formatting of
//! out-of-range values in messages.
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

/// The most frames of history the temporal reuse keeps (`settings.history`), and of the
/// spatial filter (`settings.filter_frames`): the frames after which the accumulation stops.
pub const MAX_HISTORY: u32 = 1024;

/// Smallest side of a radiance or light map, and the largest of each (W_s, W_l), in texels.
pub const MIN_MAP_SIZE: u32 = 8;
pub const MAX_RADIANCE_SIZE: u32 = 4096;
pub const MAX_LIGHT_SIZE: u32 = 8192;

/// Range of the map budget (`map_budget_mib`), in MiB: from a phone's share to most of a
/// large GPU's memory.
pub const MAP_BUDGET_MIB: (u32, u32) = (4, 65536);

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

/// Light maps that `directional` directional lights, `point` point lights and `environment`
/// lights of environment maps need (what [`MAX_LIGHT_MAPS`] bounds).
pub fn light_maps(directional: usize, point: usize, environment: usize) -> usize {
    directional + 6 * point + environment
}

/// Most objects in a scene.
pub const MAX_OBJECTS: usize = 4096;

/// Most vertices and triangles of one mesh (the 871k-triangle dragon fits forty times).
pub const MAX_MESH_ELEMENTS: usize = 1 << 25;

/// Largest mesh or image file read, in bytes (glTF buffers included).
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// Largest image side in pixels (EXR maps and PNG images read).
pub const MAX_IMAGE_SIDE: usize = 16384;

/// Most samples per pixel of the offline renderers (`reference --spp`, `truth --spp` and
/// `--compare`, `quality --model-reference-spp`): a million already takes days on a desktop CPU.
pub const MAX_SPP: u32 = 1 << 20;

/// Most photons per channel of one photon simulation (`bssrdf --monte-carlo`, `bssrdf
/// --energy`): ten times the documented runs; marble at 10^7 photons takes about 30 minutes
/// on two cores, and the energy table of every preset about 4 hours.
pub const MAX_PHOTONS: u64 = 10_000_000;

/// Most photons per slice of `bssrdf --tabulate` (720 slices): five times the default and fifty
/// times the shipped table, about 6 CPU-hours (3 hours on two cores).
pub const MAX_TABLE_PHOTONS: u64 = 1_000_000;

/// Largest integer magnification of `quality`'s comparison strips (each strip must also stay
/// within [`MAX_IMAGE_SIDE`]).
pub const MAX_MAGNIFICATION: u32 = 8;

/// A value outside its documented range, with the range in words. The caller names the field
/// or flag and shows the value as it was written: the scene validator as
/// `settings: exposure = 0 (expected ...)`, the command line as `--exposure 0: expected ...`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("expected {expected}")]
pub struct OutOfRange {
    pub expected: String,
}

/// `Ok` when `ok`, else the range `expected` describes.
fn in_range(ok: bool, expected: impl FnOnce() -> String) -> Result<(), OutOfRange> {
    if ok {
        Ok(())
    } else {
        Err(OutOfRange {
            expected: expected(),
        })
    }
}

/// An image size: 1 to [`MAX_IMAGE_SIDE`] pixels each side.
pub fn check_size((width, height): (u32, u32)) -> Result<(), OutOfRange> {
    let max = MAX_IMAGE_SIDE as u32;
    in_range(
        (1..=max).contains(&width) && (1..=max).contains(&height),
        || format!("1 to {max} pixels each"),
    )
}

/// N: 1 to [`MAX_SAMPLES`] samples.
pub fn check_samples(samples: u32) -> Result<(), OutOfRange> {
    in_range((1..=MAX_SAMPLES).contains(&samples), || {
        format!("1 to {MAX_SAMPLES} per texel per frame")
    })
}

/// K: 1 to [`MAX_DIRECTIONS`] radiance-map directions.
pub fn check_directions(directions: usize) -> Result<(), OutOfRange> {
    in_range((1..=MAX_DIRECTIONS as usize).contains(&directions), || {
        format!("1 to {MAX_DIRECTIONS} radiance-map directions")
    })
}

/// A radiance or light map side: [`MIN_MAP_SIZE`] to `max` ([`MAX_RADIANCE_SIZE`] or
/// [`MAX_LIGHT_SIZE`]) texels.
pub fn check_map_size(size: u32, max: u32) -> Result<(), OutOfRange> {
    in_range((MIN_MAP_SIZE..=max).contains(&size), || {
        format!("{MIN_MAP_SIZE} to {max} texels")
    })
}

/// A map budget within [`MAP_BUDGET_MIB`].
pub fn check_map_budget(mib: u32) -> Result<(), OutOfRange> {
    let (lo, hi) = MAP_BUDGET_MIB;
    in_range((lo..=hi).contains(&mib), || format!("{lo} to {hi} MiB"))
}

/// Samples per pixel of an offline render: 1 to [`MAX_SPP`].
pub fn check_spp(spp: u32) -> Result<(), OutOfRange> {
    in_range((1..=MAX_SPP).contains(&spp), || {
        format!("1 to {MAX_SPP} samples per pixel")
    })
}

/// Photons of a simulation: `at_least` (the simulation's independent batches) to `max`
/// ([`MAX_PHOTONS`] per channel or [`MAX_TABLE_PHOTONS`] per slice).
pub fn check_photons(photons: u64, at_least: u64, max: u64) -> Result<(), OutOfRange> {
    in_range((at_least..=max).contains(&photons), || {
        format!("{at_least} to {max} photons")
    })
}

/// A magnification of images in a figure: 1 to [`MAX_MAGNIFICATION`].
pub fn check_magnification(scale: u32) -> Result<(), OutOfRange> {
    in_range((1..=MAX_MAGNIFICATION).contains(&scale), || {
        format!("1 to {MAX_MAGNIFICATION} (an integer magnification)")
    })
}

/// A linear exposure: above 0, at most [`MAX_EXPOSURE`] (NaN fails both).
pub fn check_exposure(exposure: f32) -> Result<(), OutOfRange> {
    in_range(exposure > 0.0 && exposure <= MAX_EXPOSURE, || {
        format!("0 < exposure <= {MAX_EXPOSURE:e}")
    })
}

/// The exponential tone map's display gamma, within [`GAMMA`] (NaN fails).
pub fn check_gamma(gamma: f32) -> Result<(), OutOfRange> {
    let (lo, hi) = GAMMA;
    in_range(gamma >= lo && gamma <= hi, || format!("{lo} to {hi}"))
}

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

    #[test]
    fn range_checks_take_their_bounds_and_refuse_beyond_them() {
        let max = MAX_IMAGE_SIDE as u32;
        assert!(check_size((1, max)).is_ok());
        for bad in [(0, 5), (5, 0), (max + 1, 5)] {
            assert!(
                check_size(bad).unwrap_err().expected.contains("16384"),
                "{bad:?}"
            );
        }
        assert!(check_samples(1).is_ok() && check_samples(MAX_SAMPLES).is_ok());
        assert!(check_samples(0).is_err() && check_samples(MAX_SAMPLES + 1).is_err());
        assert!(check_directions(MAX_DIRECTIONS as usize).is_ok());
        assert!(check_directions(0).is_err() && check_directions(65).is_err());
        assert!(
            check_map_budget(MAP_BUDGET_MIB.0).is_ok()
                && check_map_budget(MAP_BUDGET_MIB.1).is_ok()
        );
        assert!(check_map_budget(MAP_BUDGET_MIB.0 - 1).is_err());
        assert!(check_map_budget(MAP_BUDGET_MIB.1 + 1).is_err());
        assert!(check_map_size(MIN_MAP_SIZE, MAX_RADIANCE_SIZE).is_ok());
        assert!(check_map_size(MIN_MAP_SIZE - 1, MAX_RADIANCE_SIZE).is_err());
        assert!(check_map_size(MAX_LIGHT_SIZE, MAX_RADIANCE_SIZE).is_err());
        assert!(check_exposure(MAX_EXPOSURE).is_ok() && check_exposure(1e-30).is_ok());
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY, 2.0 * MAX_EXPOSURE] {
            assert!(check_exposure(bad).is_err(), "{bad}");
        }
        assert!(check_spp(1).is_ok() && check_spp(MAX_SPP).is_ok());
        assert!(check_spp(0).is_err() && check_spp(MAX_SPP + 1).is_err());
        assert!(check_photons(64, 64, MAX_PHOTONS).is_ok());
        assert!(check_photons(MAX_PHOTONS, 64, MAX_PHOTONS).is_ok());
        for bad in [0, 63, MAX_PHOTONS + 1, u64::MAX] {
            assert!(check_photons(bad, 64, MAX_PHOTONS).is_err(), "{bad}");
        }
        assert_eq!(
            check_photons(1, 64, 1000).unwrap_err().to_string(),
            "expected 64 to 1000 photons"
        );
        assert!(check_magnification(1).is_ok() && check_magnification(MAX_MAGNIFICATION).is_ok());
        assert!(check_magnification(0).is_err() && check_magnification(1_000_000).is_err());
        assert!(check_gamma(GAMMA.0).is_ok() && check_gamma(GAMMA.1).is_ok());
        for bad in [0.0, f32::NAN, 1000.0] {
            assert!(check_gamma(bad).is_err(), "{bad}");
        }
        assert_eq!(
            check_gamma(0.0).unwrap_err().to_string(),
            "expected 0.01 to 100"
        );
    }
}
