//! When a progressive render has converged enough to stop.
//!
//! The renderer's image after `n` frames is the running mean `I_n` of `n` independent frame
//! estimates (each frame draws its own windows and shifts of the disk pattern), so its variance
//! per pixel is `sigma^2 / n`. The mean of the first `n / 2` frames, `I_{n/2}`, differs from it by
//! `(S_2 - S_1) / n`, where `S_1` and `S_2` are the sums of the two halves: a difference whose
//! variance is `(n/2 + n/2) sigma^2 / n^2 = sigma^2 / n` again. The root mean square of
//! `I_n - I_{n/2}` is therefore an unbiased estimate of the noise of `I_n` itself, from two
//! read-backs and no second accumulation buffer. [`Convergence`] takes the image at every
//! power-of-two frame count and compares it with the one at half that count.

use lucent_formats::image::HdrImage;

/// Rec. 709 luminance, the brightness the noise is measured in.
fn luminance(p: [f32; 3]) -> f64 {
    0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
}

/// The estimated relative noise of `now`, the running mean after `2k` frames, from `half`, the
/// same accumulation after `k` frames: the RMS luminance difference over the mean luminance of
/// the pixels that differ at all. Pixels without accumulated light (the background, opaque
/// surfaces) are the same in both and count for neither. 0 where nothing differs; `None` for
/// images of different sizes.
pub fn relative_noise(now: &HdrImage, half: &HdrImage) -> Option<f64> {
    if (now.width, now.height) != (half.width, half.height) {
        return None;
    }
    let (mut squares, mut brightness, mut count) = (0.0f64, 0.0f64, 0usize);
    for (&a, &b) in now.pixels.iter().zip(&half.pixels) {
        let d = luminance(a) - luminance(b);
        if d != 0.0 {
            squares += d * d;
            brightness += luminance(a).abs();
            count += 1;
        }
    }
    if count == 0 || brightness <= 0.0 {
        return Some(0.0);
    }
    let n = count as f64;
    Some((squares / n).sqrt() / (brightness / n))
}

/// Follows a progressive render's noise at its checkpoints.
#[derive(Debug, Clone)]
pub struct Convergence {
    /// The image at the last checkpoint and its frame count.
    last: Option<(u32, HdrImage)>,
}

impl Default for Convergence {
    fn default() -> Convergence {
        Convergence::new()
    }
}

impl Convergence {
    pub fn new() -> Convergence {
        Convergence { last: None }
    }

    /// Whether the image after `frames` frames is wanted: every power of two from 2.
    pub fn is_checkpoint(frames: u32) -> bool {
        frames >= 2 && frames.is_power_of_two()
    }

    /// Takes the running mean after `frames` frames (a checkpoint) and returns its estimated
    /// relative noise when the previous checkpoint was at half as many frames of the same
    /// accumulation.
    pub fn observe(&mut self, frames: u32, image: HdrImage) -> Option<f64> {
        let noise = match &self.last {
            Some((before, half)) if before * 2 == frames => relative_noise(&image, half),
            _ => None,
        };
        self.last = Some((frames, image));
        noise
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// Running means of a noisy image: pixel `i` has mean `1 + i / n` and per-frame noise of
    /// standard deviation `sigma` times its mean; the background (the last quarter) is 0.
    fn running_means(frames: u32, sigma: f64, seed: u64) -> Vec<HdrImage> {
        let (w, h) = (32, 32);
        let mut rng = SplitMix64::new(seed);
        let mut sums = vec![0.0f64; w * h];
        let mut out = Vec::new();
        for f in 1..=frames {
            for (i, s) in sums.iter_mut().enumerate() {
                if i >= w * h * 3 / 4 {
                    continue;
                }
                let mean = 1.0 + i as f64 / (w * h) as f64;
                // A sum of 12 uniforms less 6: mean 0, variance 1.
                let g: f64 = (0..12).map(|_| rng.next_f64()).sum::<f64>() - 6.0;
                *s += mean * (1.0 + sigma * g);
            }
            let mut image = HdrImage::new(w, h);
            for (p, s) in image.pixels.iter_mut().zip(&sums) {
                let v = (s / f as f64) as f32;
                *p = [v; 3];
            }
            out.push(image);
        }
        out
    }

    /// The estimate follows the true relative noise `sigma / sqrt(n)` of the running mean.
    #[test]
    fn estimates_the_noise_of_the_running_mean() {
        let sigma = 0.2;
        let means = running_means(64, sigma, 5);
        let mut c = Convergence::new();
        let mut seen = Vec::new();
        for (i, image) in means.into_iter().enumerate() {
            let frames = i as u32 + 1;
            if Convergence::is_checkpoint(frames)
                && let Some(noise) = c.observe(frames, image)
            {
                seen.push((frames, noise));
            }
        }
        assert_eq!(
            seen.iter().map(|s| s.0).collect::<Vec<_>>(),
            [4, 8, 16, 32, 64]
        );
        for (frames, noise) in seen {
            let truth = sigma / f64::from(frames).sqrt();
            assert!(
                (noise / truth - 1.0).abs() < 0.1,
                "{frames} frames: estimate {noise}, true {truth}"
            );
        }
    }

    #[test]
    fn a_still_image_has_no_noise_and_other_sizes_none() {
        let a = HdrImage::new(4, 4);
        assert_eq!(relative_noise(&a, &a), Some(0.0));
        assert_eq!(relative_noise(&a, &HdrImage::new(4, 5)), None);
        let mut c = Convergence::new();
        assert_eq!(c.observe(2, a.clone()), None);
        assert_eq!(c.observe(8, a), None, "8 is not twice the last checkpoint");
    }
}
