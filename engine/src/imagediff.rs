//! Image comparison: NVIDIA FLIP (Andersson et al. 2020, "FLIP: A Difference Evaluator for
//! Alternating Images", through the `nv-flip` bindings) for display images, and RMSE, relative
//! MSE and PSNR for linear HDR images. `lucent diff`, the golden-image tests and the quality
//! report all measure with these functions, so their figures mean the same thing everywhere.
//!
//! HDR images are compared with FLIP only after the shared tone curve ([`crate::tonemap`]): FLIP
//! models a viewer looking at a display, and the display image is what a user of Lucent sees.

use crate::tonemap::tonemap_image;
use lucent_formats::image::{HdrImage, LdrImage};
use lucent_formats::scene::ToneMap;

/// Pixels per degree of visual angle FLIP assumes: the FLIP paper's default viewer (0.7 m from a
/// 0.7 m wide 4K monitor), the value the FLIP tools and most published figures use.
pub const PIXELS_PER_DEGREE: f32 = nv_flip::DEFAULT_PIXELS_PER_DEGREE;

/// FLIP statistics of one comparison. Errors are per pixel in [0, 1]; 0 means indistinguishable.
#[derive(Debug, Clone)]
pub struct FlipResult {
    /// Mean FLIP error over all pixels (the single figure the FLIP authors recommend).
    pub mean: f32,
    /// Median per-pixel error.
    pub median: f32,
    /// 95th percentile: 95 % of the pixels have an error at most this large.
    pub p95: f32,
    /// 99th percentile.
    pub p99: f32,
    /// Largest per-pixel error.
    pub max: f32,
    /// The per-pixel error map coloured with FLIP's magma map (black = no error, yellow = 1).
    pub heat_map: LdrImage,
}

/// Pixel-wise error figures of two linear HDR images, over all pixels and the three channels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HdrMetrics {
    /// Root mean squared difference, in the images' radiance units.
    pub rmse: f64,
    /// Relative MSE: mean of `(test - ref)^2 / (ref^2 + 0.01)`, as in Rousselle et al. 2011, so
    /// that dark regions count as much as bright ones while black pixels do not divide by zero.
    pub rel_mse: f64,
    /// Peak signal-to-noise ratio in dB, `10 log10(peak^2 / MSE)` with `peak` the reference's
    /// largest channel value (HDR has no fixed white, so the peak is the reference's own).
    /// Infinite for identical images.
    pub psnr: f64,
}

/// Why two images cannot be compared.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    #[error(
        "image sizes differ: reference is {}x{}, test is {}x{}",
        reference.0, reference.1, test.0, test.1
    )]
    Size {
        reference: (usize, usize),
        test: (usize, usize),
    },
    #[error("the images are empty (0 pixels)")]
    Empty,
    /// A non-finite pixel marks a broken render, and would make every figure NaN.
    #[error(
        "the {which} image has {count} pixels with NaN or infinite values (first at x = {x}, y = {y})"
    )]
    NonFinite {
        which: &'static str,
        count: usize,
        x: usize,
        y: usize,
    },
}

/// Offset in the relative-MSE denominator (see [`HdrMetrics::rel_mse`]).
const REL_MSE_EPSILON: f64 = 0.01;

/// FLIP of an 8-bit sRGB-encoded test image against its reference.
pub fn flip_ldr(reference: &LdrImage, test: &LdrImage) -> Result<FlipResult, CompareError> {
    same_size(
        (reference.width, reference.height),
        (test.width, test.height),
    )?;
    if reference.width == 0 || reference.height == 0 {
        return Err(CompareError::Empty);
    }
    let (w, h) = (reference.width as u32, reference.height as u32);
    let flat = |img: &LdrImage| -> Vec<u8> { img.pixels.iter().flatten().copied().collect() };
    let error_map = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &flat(reference)),
        nv_flip::FlipImageRgb8::with_data(w, h, &flat(test)),
        PIXELS_PER_DEGREE,
    );
    let heat = error_map.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    let heat_map = LdrImage {
        width: reference.width,
        height: reference.height,
        pixels: heat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    };
    let mut errors = error_map.to_vec();
    // FLIP's own pool reports error-weighted percentiles from a histogram; plain per-pixel
    // percentiles of the exact values are easier to state as a threshold ("99 % of the pixels
    // are below ..."), so sort instead.
    errors.sort_by(f32::total_cmp);
    let mean = (errors.iter().map(|&e| e as f64).sum::<f64>() / errors.len() as f64) as f32;
    Ok(FlipResult {
        mean,
        median: percentile(&errors, 0.5),
        p95: percentile(&errors, 0.95),
        p99: percentile(&errors, 0.99),
        max: *errors.last().expect("the error map has at least one pixel"),
        heat_map,
    })
}

/// FLIP of two HDR images after both went through the same tone curve.
pub fn flip_hdr(
    reference: &HdrImage,
    test: &HdrImage,
    exposure: f32,
    tone_map: ToneMap,
) -> Result<FlipResult, CompareError> {
    same_size(
        (reference.width, reference.height),
        (test.width, test.height),
    )?;
    flip_ldr(
        &tonemap_image(reference, exposure, tone_map),
        &tonemap_image(test, exposure, tone_map),
    )
}

/// RMSE, relative MSE and PSNR of a linear HDR test image against its reference. A non-finite
/// pixel in either image is an error: it marks a broken render, and would make every figure NaN.
pub fn hdr_metrics(reference: &HdrImage, test: &HdrImage) -> Result<HdrMetrics, CompareError> {
    same_size(
        (reference.width, reference.height),
        (test.width, test.height),
    )?;
    if reference.pixels.is_empty() {
        return Err(CompareError::Empty);
    }
    for (what, img) in [("reference", reference), ("test", test)] {
        let bad = img
            .pixels
            .iter()
            .filter(|p| !p.iter().all(|c| c.is_finite()));
        let count = bad.clone().count();
        if count > 0 {
            let first = img
                .pixels
                .iter()
                .position(|p| !p.iter().all(|c| c.is_finite()))
                .expect("there is at least one non-finite pixel");
            return Err(CompareError::NonFinite {
                which: what,
                count,
                x: first % img.width,
                y: first / img.width,
            });
        }
    }
    let (mut se, mut rel, mut peak) = (0.0f64, 0.0f64, 0.0f64);
    for (r, t) in reference.pixels.iter().zip(&test.pixels) {
        for c in 0..3 {
            let (r, t) = (r[c] as f64, t[c] as f64);
            let d2 = (t - r) * (t - r);
            se += d2;
            rel += d2 / (r * r + REL_MSE_EPSILON);
            peak = peak.max(r);
        }
    }
    let n = (reference.pixels.len() * 3) as f64;
    let mse = se / n;
    let psnr = if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (peak * peak / mse).log10()
    };
    Ok(HdrMetrics {
        rmse: mse.sqrt(),
        rel_mse: rel / n,
        psnr,
    })
}

/// Mean of the per-pixel mean of the three channels: a brightness figure for checking that two
/// renderers agree in overall normalisation.
pub fn mean_value(image: &HdrImage) -> f64 {
    let sum: f64 = image
        .pixels
        .iter()
        .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
        .sum();
    sum / image.pixels.len().max(1) as f64
}

/// The test image must be the reference's size (`(width, height)` of each).
pub(crate) fn same_size(
    reference: (usize, usize),
    test: (usize, usize),
) -> Result<(), CompareError> {
    if reference == test {
        Ok(())
    } else {
        Err(CompareError::Size { reference, test })
    }
}

/// Nearest-rank percentile of sorted values, `p` in [0, 1].
fn percentile(sorted: &[f32], p: f64) -> f32 {
    let rank = (p * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth gradient with some structure, so FLIP's spatial filters have something to see.
    fn test_pattern(w: usize, h: usize) -> LdrImage {
        LdrImage {
            width: w,
            height: h,
            pixels: (0..w * h)
                .map(|i| {
                    let (x, y) = (i % w, i / w);
                    [
                        (x * 255 / w) as u8,
                        (y * 255 / h) as u8,
                        if (x / 8 + y / 8) % 2 == 0 { 200 } else { 60 },
                    ]
                })
                .collect(),
        }
    }

    /// Adds `amount` to every channel of every pixel in the centre square (saturating).
    fn brighten_centre(img: &LdrImage, amount: u8) -> LdrImage {
        let mut out = img.clone();
        for y in img.height / 4..3 * img.height / 4 {
            for x in img.width / 4..3 * img.width / 4 {
                let p = &mut out.pixels[y * img.width + x];
                for c in p.iter_mut() {
                    *c = c.saturating_add(amount);
                }
            }
        }
        out
    }

    #[test]
    fn identical_ldr_images_have_zero_flip() {
        let a = test_pattern(64, 48);
        let r = flip_ldr(&a, &a).unwrap();
        assert_eq!(
            (r.mean, r.median, r.p95, r.p99, r.max),
            (0.0, 0.0, 0.0, 0.0, 0.0)
        );
        assert_eq!((r.heat_map.width, r.heat_map.height), (64, 48));
    }

    #[test]
    fn larger_perturbation_gives_larger_flip() {
        let a = test_pattern(64, 64);
        let small = flip_ldr(&a, &brighten_centre(&a, 8)).unwrap();
        let large = flip_ldr(&a, &brighten_centre(&a, 40)).unwrap();
        assert!(
            small.mean > 0.0,
            "a visible change must have a non-zero error"
        );
        assert!(
            large.mean > 1.5 * small.mean && large.p99 > small.p99,
            "small {small:?} vs large {large:?}"
        );
        // Only the centre quarter changed, so at least half of the pixels are (almost) exact.
        assert!(large.median < large.p95);
        // Percentiles are ordered by construction.
        assert!(large.median <= large.p95 && large.p95 <= large.p99 && large.p99 <= large.max);
    }

    #[test]
    fn heat_map_is_black_where_there_is_no_error() {
        let a = test_pattern(32, 32);
        let r = flip_ldr(&a, &a).unwrap();
        let black = nv_flip::magma_lut().to_vec();
        assert!(r.heat_map.pixels.iter().all(|p| p[..] == black[..3]));
    }

    #[test]
    fn size_mismatch_is_an_error() {
        let e = flip_ldr(&test_pattern(8, 8), &test_pattern(8, 9))
            .unwrap_err()
            .to_string();
        assert!(e.contains("8x8") && e.contains("8x9"), "{e}");
        let e = hdr_metrics(&HdrImage::new(4, 4), &HdrImage::new(5, 4))
            .unwrap_err()
            .to_string();
        assert!(e.contains("4x4") && e.contains("5x4"), "{e}");
    }

    #[test]
    fn hdr_metrics_match_closed_form() {
        // Reference: constant 2.0 everywhere; test: half of the pixels offset by +0.5 in every
        // channel. MSE = 0.5 * 0.25 = 0.125; relative MSE = 0.125 / (4 + 0.01);
        // PSNR = 10 log10(2^2 / 0.125) = 10 log10(32).
        let mut reference = HdrImage::new(4, 2);
        reference.pixels.fill([2.0; 3]);
        let mut test = reference.clone();
        for p in test.pixels.iter_mut().take(4) {
            *p = [2.5; 3];
        }
        let m = hdr_metrics(&reference, &test).unwrap();
        assert!((m.rmse - 0.125f64.sqrt()).abs() < 1e-9, "{m:?}");
        assert!((m.rel_mse - 0.125 / 4.01).abs() < 1e-9, "{m:?}");
        assert!((m.psnr - 10.0 * 32f64.log10()).abs() < 1e-9, "{m:?}");
    }

    #[test]
    fn identical_hdr_images_have_zero_error_and_infinite_psnr() {
        let mut a = HdrImage::new(3, 3);
        for (i, p) in a.pixels.iter_mut().enumerate() {
            *p = [i as f32 * 0.3, 1.0, 5.0];
        }
        let m = hdr_metrics(&a, &a).unwrap();
        assert_eq!((m.rmse, m.rel_mse), (0.0, 0.0));
        assert!(m.psnr.is_infinite());
        let f = flip_hdr(&a, &a, 1.0, ToneMap::default()).unwrap();
        assert_eq!(f.mean, 0.0);
    }

    #[test]
    fn nan_pixel_is_reported_with_its_position() {
        let a = HdrImage::new(4, 4);
        let mut b = a.clone();
        b.pixels[4 * 2 + 1] = [f32::NAN, 0.0, 0.0];
        let e = hdr_metrics(&a, &b).unwrap_err().to_string();
        assert!(
            e.contains("test image has 1 pixels") && e.contains("x = 1, y = 2"),
            "{e}"
        );
    }

    #[test]
    fn hdr_flip_grows_with_the_error() {
        let mut a = HdrImage::new(32, 32);
        for (i, p) in a.pixels.iter_mut().enumerate() {
            let v = (i % 32) as f32 / 16.0;
            *p = [v, 0.5 * v, 0.25];
        }
        let scaled = |s: f32| {
            let mut b = a.clone();
            b.pixels
                .iter_mut()
                .for_each(|p| p.iter_mut().for_each(|c| *c *= s));
            b
        };
        let t = ToneMap::default();
        let small = flip_hdr(&a, &scaled(1.05), 1.0, t).unwrap().mean;
        let large = flip_hdr(&a, &scaled(1.5), 1.0, t).unwrap().mean;
        assert!(0.0 < small && small < large, "{small} vs {large}");
        let m_small = hdr_metrics(&a, &scaled(1.05)).unwrap();
        let m_large = hdr_metrics(&a, &scaled(1.5)).unwrap();
        assert!(m_small.rmse < m_large.rmse && m_small.psnr > m_large.psnr);
    }

    #[test]
    fn percentile_is_nearest_rank() {
        let v: Vec<f32> = (1..=100).map(|i| i as f32).collect();
        assert_eq!(percentile(&v, 0.5), 50.0);
        assert_eq!(percentile(&v, 0.99), 99.0);
        assert_eq!(percentile(&v, 1.0), 100.0);
        assert_eq!(percentile(&[3.0], 0.95), 3.0);
    }
}
