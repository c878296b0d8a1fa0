//! The map the importer works on: an equirectangular image with every pixel finite and
//! non-negative ([`EnvMap`]), and the per-row and per-column trigonometry of its texel centres
//! with each row's exact texel solid angle ([`Grid`]).

use super::{ImportError, Progress, per_row};
use glam::DVec3;
use lucent_formats::image::HdrImage;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Rec. 709 luminance weights (METHOD.md section 7).
pub const LUMA: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// Luminance of a linear RGB value.
pub fn luminance(rgb: [f64; 3]) -> f64 {
    LUMA[0] * rgb[0] + LUMA[1] * rgb[1] + LUMA[2] * rgb[2]
}

/// Texels per row segment in the Voronoi and irradiance passes (see [`Grid::segment`]).
pub(super) const SEGMENT: usize = 32;

/// An equirectangular map with every pixel finite and non-negative.
#[derive(Debug, Clone)]
pub struct EnvMap {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<[f32; 3]>,
    /// Pixels that held a NaN or an infinity (read as black).
    pub invalid_pixels: u64,
    /// Pixels with a negative channel (ringing), and what that did to the map's energy.
    pub ringing: Ringing,
}

/// Negative values in a map: resampled and lossily compressed HDR maps ring slightly below zero
/// near bright features. Clamping them alone would add energy against the map's signed integral
/// (+6 to +20 % in a channel on real maps), so after clamping each channel is scaled back to its
/// signed total: the importer samples a non-negative map whose channel integrals are the file's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Ringing {
    /// Pixels with at least one negative channel.
    pub pixels: u64,
    /// Per channel: the relative change of the integral that clamping alone would have made
    /// (clamped / signed - 1); 0 where nothing was negative.
    pub clamp_change: [f64; 3],
    /// Per channel: the factor applied after clamping (signed / clamped; 0 for a channel whose
    /// signed integral is not positive).
    pub scale: [f64; 3],
}

/// A map must have pixels, as many as its size says.
pub(super) fn check_size(width: usize, height: usize, pixels: usize) -> Result<(), ImportError> {
    if width == 0 || height == 0 || pixels != width * height {
        return Err(ImportError::Empty {
            width,
            height,
            pixels,
        });
    }
    Ok(())
}

impl EnvMap {
    /// Takes an image over, sanitising it: a pixel with a NaN or infinite channel becomes black
    /// (nothing in it can be trusted) and is counted; negative channels are clamped to zero and
    /// each channel is then scaled to keep its signed integral ([`Ringing`]). An empty image, or
    /// a finite value above `lucent_formats::limits::MAX_MAP_RADIANCE` (a damaged file, whose
    /// sums would overflow), is refused.
    pub fn new(image: HdrImage) -> Result<EnvMap, ImportError> {
        let HdrImage {
            width,
            height,
            mut pixels,
            ..
        } = image;
        check_size(width, height, pixels.len())?;
        let max = lucent_formats::limits::MAX_MAP_RADIANCE;
        if let Some(i) = pixels
            .iter()
            .position(|p| p.iter().any(|&c| c.is_finite() && c > max))
        {
            return Err(ImportError::TooBright {
                x: i % width,
                y: i / width,
                value: pixels[i],
                max,
            });
        }
        let omega = Grid::new(width, height).omega;
        // Per row: (invalid pixels, negative pixels, signed and clamped integrals per channel).
        let rows: Vec<(u64, u64, [f64; 3], [f64; 3])> = pixels
            .par_chunks_mut(width)
            .zip(omega.par_iter())
            .map(|(row, &w)| {
                let (mut bad, mut negative) = (0, 0);
                let (mut signed, mut clamped) = ([0.0f64; 3], [0.0f64; 3]);
                for p in row.iter_mut() {
                    if p.iter().any(|c| !c.is_finite()) {
                        *p = [0.0; 3];
                        bad += 1;
                        continue;
                    }
                    if p.iter().any(|&c| c < 0.0) {
                        negative += 1;
                    }
                    for c in 0..3 {
                        signed[c] += f64::from(p[c]);
                        p[c] = p[c].max(0.0);
                        clamped[c] += f64::from(p[c]);
                    }
                }
                (bad, negative, signed.map(|v| v * w), clamped.map(|v| v * w))
            })
            .collect();
        let mut invalid = 0;
        let mut ringing = Ringing {
            scale: [1.0; 3],
            ..Ringing::default()
        };
        let (mut signed, mut clamped) = ([0.0f64; 3], [0.0f64; 3]);
        for (b, n, s, c) in rows {
            invalid += b;
            ringing.pixels += n;
            for k in 0..3 {
                signed[k] += s[k];
                clamped[k] += c[k];
            }
        }
        if ringing.pixels > 0 {
            for k in 0..3 {
                let (s, c) = (signed[k], clamped[k]);
                if c > s {
                    ringing.scale[k] = if s > 0.0 { s / c } else { 0.0 };
                    ringing.clamp_change[k] = if s > 0.0 { c / s - 1.0 } else { f64::INFINITY };
                }
            }
            let scale = ringing.scale.map(|v| v as f32);
            pixels.par_iter_mut().for_each(|p| {
                for k in 0..3 {
                    p[k] *= scale[k];
                }
            });
        }
        Ok(EnvMap {
            width,
            height,
            pixels,
            invalid_pixels: invalid,
            ringing,
        })
    }

    /// Checks the 2:1 aspect ratio of an equirectangular map.
    pub fn check_aspect(&self) -> Result<(), ImportError> {
        if self.width != 2 * self.height {
            return Err(ImportError::Aspect {
                width: self.width,
                height: self.height,
            });
        }
        Ok(())
    }

    /// Integral of the map's radiance over the sphere (RGB), sum of L times texel solid angle.
    pub(super) fn radiant_total(&self, grid: &Grid, progress: Progress) -> [f64; 3] {
        let rows = per_row(self.height, "total", progress, |j| {
            let mut t = [0.0f64; 3];
            for p in &self.pixels[j * self.width..(j + 1) * self.width] {
                for k in 0..3 {
                    t[k] += f64::from(p[k]);
                }
            }
            t.map(|v| v * grid.omega[j])
        });
        let mut t = [0.0; 3];
        for r in rows {
            for k in 0..3 {
                t[k] += r[k];
            }
        }
        t
    }
}

/// Per-row and per-column trigonometry of a map's texel centres, and each row's texel solid angle.
pub(super) struct Grid {
    pub width: usize,
    /// cos(theta) at the top edge of each row and one past the last (the nadir).
    pub cos_edge: Vec<f64>,
    cos_c: Vec<f64>,
    sin_c: Vec<f64>,
    /// Solid angle of one texel of each row: (2 pi / W) (cos theta_top - cos theta_bottom).
    pub omega: Vec<f64>,
    sin_phi: Vec<f64>,
    cos_phi: Vec<f64>,
}

impl Grid {
    pub fn new(width: usize, height: usize) -> Grid {
        let cos_edge: Vec<f64> = (0..=height)
            .map(|j| (PI * j as f64 / height as f64).cos())
            .collect();
        let theta_c = |j: usize| PI * (j as f64 + 0.5) / height as f64;
        let phi_c = |i: usize| 2.0 * PI * (i as f64 + 0.5) / width as f64;
        Grid {
            width,
            omega: (0..height)
                .map(|j| 2.0 * PI / width as f64 * (cos_edge[j] - cos_edge[j + 1]))
                .collect(),
            cos_edge,
            cos_c: (0..height).map(|j| theta_c(j).cos()).collect(),
            sin_c: (0..height).map(|j| theta_c(j).sin()).collect(),
            sin_phi: (0..width).map(|i| phi_c(i).sin()).collect(),
            cos_phi: (0..width).map(|i| phi_c(i).cos()).collect(),
        }
    }

    /// Centre direction of texels `start..end` of row `j`, and the largest angle between it and
    /// a texel centre of the segment (the first and last are the farthest).
    pub fn segment(&self, j: usize, start: usize, end: usize) -> (DVec3, f64) {
        let phi = PI * (start + end) as f64 / self.width as f64;
        let s = self.sin_c[j];
        let c = DVec3::new(s * phi.sin(), self.cos_c[j], -s * phi.cos());
        (c, c.dot(self.centre(start, j)).clamp(-1.0, 1.0).acos())
    }

    /// Direction of a texel's centre (the [`lucent_formats::envlights::uv_to_direction`] convention).
    pub fn centre(&self, i: usize, j: usize) -> DVec3 {
        let s = self.sin_c[j];
        DVec3::new(s * self.sin_phi[i], self.cos_c[j], -s * self.cos_phi[i])
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use glam::Vec3;

    /// A progress report that shows nothing.
    pub fn quiet(_: &'static str, _: u64, _: u64) {}

    /// A map with texture in every channel, for the segment shortcuts' brute-force checks.
    pub fn textured_map(w: usize, h: usize) -> EnvMap {
        let mut img = HdrImage::new(w, h);
        for (k, p) in img.pixels.iter_mut().enumerate() {
            let v = ((k * 7919) % 101) as f32 / 100.0;
            *p = [v, 0.5 * v + 0.1, 1.0 - v];
        }
        EnvMap::new(img).expect("a valid map")
    }

    #[test]
    fn grid_matches_the_format_convention() {
        let g = Grid::new(16, 8);
        for &(i, j) in &[(0, 0), (5, 3), (15, 7), (8, 4)] {
            let u = (i as f32 + 0.5) / 16.0;
            let v = (j as f32 + 0.5) / 8.0;
            let d = Vec3::from(lucent_formats::envlights::uv_to_direction(u, v));
            assert!((g.centre(i, j).as_vec3() - d).length() < 1e-5);
        }
        let sphere: f64 = g.omega.iter().sum::<f64>() * 16.0;
        assert!((sphere - 4.0 * PI).abs() < 1e-9, "{sphere}");
    }

    #[test]
    fn nan_pixels_are_zeroed_and_negative_ones_keep_the_signed_totals() {
        let mut img = HdrImage::new(4, 2);
        img.pixels[0] = [f32::NAN, 1.0, 1.0];
        img.pixels[1] = [-0.5, 2.0, 3.0];
        img.pixels[2] = [f32::INFINITY, 0.0, 0.0];
        img.pixels[3] = [1.0, 1.0, 1.0];
        let m = EnvMap::new(img).expect("a valid map");
        assert_eq!(m.invalid_pixels, 2);
        assert_eq!(m.ringing.pixels, 1);
        assert_eq!(m.pixels[0], [0.0; 3]);
        assert_eq!(m.pixels[2], [0.0; 3]);
        // Both pixels of the top row have the same solid angle: the red channel's signed sum
        // there is 1 - 0.5 = 0.5 against a clamped sum of 1, so red is halved; green and blue
        // had nothing negative and are untouched.
        assert_eq!(m.pixels[1], [0.0, 2.0, 3.0]);
        assert_eq!(m.pixels[3], [0.5, 1.0, 1.0]);
        assert!((m.ringing.scale[0] - 0.5).abs() < 1e-12, "{:?}", m.ringing);
        assert!(
            (m.ringing.clamp_change[0] - 1.0).abs() < 1e-12,
            "{:?}",
            m.ringing
        );
        assert_eq!(m.ringing.scale[1..], [1.0, 1.0]);
    }

    #[test]
    fn ringing_keeps_each_channel_total_of_the_signed_map() {
        // A textured map with slight negative ringing in every channel: the sanitised map's
        // per-channel integral equals the brute-force signed integral of the original.
        let (w, h) = (64, 32);
        let mut img = HdrImage::new(w, h);
        for (k, p) in img.pixels.iter_mut().enumerate() {
            let v = ((k * 7919) % 101) as f32 / 100.0;
            *p = [v - 0.2, 0.5 * v - 0.05, 1.0 - v - 0.1];
        }
        let grid = Grid::new(w, h);
        let signed: Vec<f64> = (0..3)
            .map(|c| {
                (0..w * h)
                    .map(|k| f64::from(img.pixels[k][c]) * grid.omega[k / w])
                    .sum()
            })
            .collect();
        let m = EnvMap::new(img).expect("a valid map");
        assert!(m.pixels.iter().all(|p| p.iter().all(|&c| c >= 0.0)));
        let total = m.radiant_total(&grid, &quiet);
        for c in 0..3 {
            assert!(
                (total[c] - signed[c]).abs() < 0.01 * signed[c],
                "channel {c}: {} vs signed {}",
                total[c],
                signed[c]
            );
            assert!(m.ringing.clamp_change[c] > 0.01, "{:?}", m.ringing);
        }
    }

    #[test]
    fn empty_and_over_bright_maps_are_refused_with_their_values() {
        let e = EnvMap::new(HdrImage::new(0, 0)).unwrap_err();
        assert!(matches!(e, ImportError::Empty { width: 0, .. }), "{e}");
        let mut img = HdrImage::new(8, 4);
        img.pixels[2 * 8 + 5] = [1.0, 3e38, 1.0];
        let e = EnvMap::new(img).unwrap_err();
        assert!(
            matches!(e, ImportError::TooBright { x: 5, y: 2, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("above the 1e10"), "{e}");
    }
}
