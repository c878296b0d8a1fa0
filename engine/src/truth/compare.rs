//! How far a model's image is from the truth: the mean ratio per channel (the model's sum over
//! the image divided by the truth's; with a black background that is the ratio of the object's
//! mean brightness) and the block error, the median over 4 x 4-pixel blocks of the relative
//! luminance error (blocks the truth leaves black are skipped). docs/TRUTH.md reports both.

use crate::envimport::luminance;
use crate::imagediff::{self, CompareError};
use lucent_formats::image::HdrImage;

/// Side of the blocks of [`block_error`], in pixels.
pub const BLOCK: usize = 4;

/// The model's image must be the truth's size (the truth is the reference of the comparison).
fn same_size(model: &HdrImage, truth: &HdrImage) -> Result<(), CompareError> {
    imagediff::same_size((truth.width, truth.height), (model.width, model.height))
}

/// Per channel, the model image's sum divided by the truth's (NaN where the truth is black).
pub fn mean_ratio(model: &HdrImage, truth: &HdrImage) -> Result<[f64; 3], CompareError> {
    same_size(model, truth)?;
    let sum = |img: &HdrImage, c: usize| img.pixels.iter().map(|p| p[c] as f64).sum::<f64>();
    Ok(std::array::from_fn(|c| sum(model, c) / sum(truth, c)))
}

/// The median over [`BLOCK`] x [`BLOCK`]-pixel blocks of `|L_model - L_truth| / L_truth`, with `L`
/// the block's mean luminance; blocks where the truth is black are left out (None if all are).
pub fn block_error(model: &HdrImage, truth: &HdrImage) -> Result<Option<f64>, CompareError> {
    same_size(model, truth)?;
    let block_luminance = |img: &HdrImage, bx: usize, by: usize| {
        let mut sum = 0.0;
        for y in by * BLOCK..((by + 1) * BLOCK).min(img.height) {
            for x in bx * BLOCK..((bx + 1) * BLOCK).min(img.width) {
                sum += luminance(img.get(x, y).map(f64::from));
            }
        }
        sum
    };
    let mut errors = Vec::new();
    for by in 0..truth.height.div_ceil(BLOCK) {
        for bx in 0..truth.width.div_ceil(BLOCK) {
            let t = block_luminance(truth, bx, by);
            if t > 0.0 {
                errors.push((block_luminance(model, bx, by) - t).abs() / t);
            }
        }
    }
    if errors.is_empty() {
        return Ok(None);
    }
    errors.sort_by(f64::total_cmp);
    let mid = errors.len() / 2;
    Ok(Some(if errors.len() % 2 == 1 {
        errors[mid]
    } else {
        0.5 * (errors[mid - 1] + errors[mid])
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_and_block_errors_of_known_images() {
        let mut truth = HdrImage::new(8, 4);
        for (i, p) in truth.pixels.iter_mut().enumerate() {
            *p = if i % 8 < 4 { [1.0, 2.0, 0.0] } else { [0.0; 3] };
        }
        let mut model = truth.clone();
        for p in &mut model.pixels {
            *p = [p[0] * 1.5, p[1] * 0.5, 0.0];
        }
        let r = mean_ratio(&model, &truth).expect("same size");
        assert!((r[0] - 1.5).abs() < 1e-12 && (r[1] - 0.5).abs() < 1e-12 && r[2].is_nan());
        // One lit block; its luminance error is that of (1.5, 1, 0) against (1, 2, 0).
        let l = |rgb: [f64; 3]| luminance(rgb);
        let want = (l([1.5, 1.0, 0.0]) - l([1.0, 2.0, 0.0])).abs() / l([1.0, 2.0, 0.0]);
        let got = block_error(&model, &truth)
            .expect("same size")
            .expect("a lit block");
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        assert_eq!(
            mean_ratio(&HdrImage::new(2, 2), &truth),
            Err(CompareError::Size {
                reference: (8, 4),
                test: (2, 2)
            })
        );
        assert_eq!(
            block_error(&model, &HdrImage::new(8, 4)).expect("same size"),
            None
        );
    }
}
