//! The discrete sampling density over texels, luminance times texel solid angle (METHOD.md
//! section 7), inverted through a marginal (rows) and a conditional (columns) CDF, and the draws
//! of the Sobol' points through it.

use super::map::{EnvMap, Grid, luminance};
use super::{Options, Progress, per_row};
use crate::rng::sobol_points;
use glam::DVec3;
use std::f64::consts::PI;

/// The discrete sampling density over texels: luminance times texel solid angle.
pub(super) struct Density {
    /// Per row: sum over the row of Y * omega.
    row_weight: Vec<f64>,
    /// Marginal CDF over rows, normalised (last entry 1).
    row_cdf: Vec<f64>,
    /// Integral of luminance over the sphere (sum of Y * omega).
    pub total_luminance: f64,
}

/// The draws that landed in one texel (a small sun catches several, merged into one light).
pub(super) struct Draw {
    /// The texel's (column, row).
    pub texel: (usize, usize),
    /// Sum of the drawn directions.
    pub direction_sum: DVec3,
    /// How many draws landed there.
    pub draws: f64,
}

impl Density {
    pub fn new(map: &EnvMap, grid: &Grid, progress: Progress) -> Density {
        let row_weight = per_row(map.height, "density", progress, |j| {
            let row = &map.pixels[j * map.width..(j + 1) * map.width];
            row.iter().map(|p| luminance(p.map(f64::from))).sum::<f64>() * grid.omega[j]
        });
        let total_luminance: f64 = row_weight.iter().sum();
        let mut acc = 0.0;
        let row_cdf = row_weight
            .iter()
            .map(|w| {
                acc += w;
                acc / total_luminance
            })
            .collect();
        Density {
            row_weight,
            row_cdf,
            total_luminance,
        }
    }

    /// `opts.count` Sobol' points of seed `opts.seed` through the density, merging draws that
    /// land in the same texel, in the order of their first draw.
    pub fn draw(&self, map: &EnvMap, grid: &Grid, opts: &Options) -> Vec<Draw> {
        let mut drawn: Vec<Draw> = Vec::new();
        for xi in sobol_points(opts.count, opts.seed) {
            let (i, j, w) = self.sample(map, grid, xi);
            match drawn.iter_mut().find(|d| d.texel == (i, j)) {
                Some(d) => {
                    d.direction_sum += w;
                    d.draws += 1.0;
                }
                None => drawn.push(Draw {
                    texel: (i, j),
                    direction_sum: w,
                    draws: 1.0,
                }),
            }
        }
        drawn
    }

    /// Inverts the marginal then the conditional CDF: the texel (i, j) holding `xi` and the
    /// point's direction, uniformly distributed in solid angle within that texel (the density is
    /// piecewise constant per texel, so its solid-angle pdf is exactly P_ij / omega_j).
    fn sample(&self, map: &EnvMap, grid: &Grid, xi: [f64; 2]) -> (usize, usize, DVec3) {
        let last = self
            .row_weight
            .iter()
            .rposition(|&w| w > 0.0)
            .expect("a map with positive total luminance has a lit row");
        let j = self.row_cdf.partition_point(|&c| c <= xi[0]).min(last);
        let below = if j == 0 { 0.0 } else { self.row_cdf[j - 1] };
        let fv = ((xi[0] - below) / (self.row_cdf[j] - below)).clamp(0.0, 1.0);
        // The conditional CDF is only needed for the few rows that are sampled.
        let row = &map.pixels[j * map.width..(j + 1) * map.width];
        let ys: Vec<f64> = row.iter().map(|p| luminance(p.map(f64::from))).collect();
        let sum: f64 = ys.iter().sum();
        let target = xi[1] * sum;
        let mut acc = 0.0;
        let mut i = ys
            .iter()
            .rposition(|&y| y > 0.0)
            .expect("a sampled row has a lit texel");
        let mut fu = 0.5;
        for (k, &y) in ys.iter().enumerate() {
            if y > 0.0 && acc + y > target {
                i = k;
                fu = ((target - acc) / y).clamp(0.0, 1.0);
                break;
            }
            acc += y;
        }
        let cos_t = grid.cos_edge[j] + fv * (grid.cos_edge[j + 1] - grid.cos_edge[j]);
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let phi = 2.0 * PI * (i as f64 + fu) / grid.width as f64;
        (
            i,
            j,
            DVec3::new(sin_t * phi.sin(), cos_t, -sin_t * phi.cos()),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envimport::map::tests::quiet;
    use lucent_formats::image::HdrImage;

    #[test]
    fn draws_land_in_proportion_to_luminance_times_solid_angle() {
        // Two lit texels of one row with luminance 1 and 3: with 256 stratified draws the
        // brighter one receives 3/4 of them, and each direction lies inside its texel.
        let (w, h) = (16, 8);
        let mut img = HdrImage::new(w, h);
        img.pixels[2 * w + 3] = [1.0; 3];
        img.pixels[2 * w + 11] = [3.0; 3];
        let map = EnvMap::new(img).expect("a valid map");
        let grid = Grid::new(w, h);
        let density = Density::new(&map, &grid, &quiet);
        let opts = Options {
            count: 256,
            ..Options::default()
        };
        let drawn = density.draw(&map, &grid, &opts);
        assert_eq!(drawn.len(), 2);
        let bright = drawn
            .iter()
            .find(|d| d.texel == (11, 2))
            .expect("the bright texel is drawn");
        assert_eq!(bright.draws, 192.0);
        for d in &drawn {
            let dir = d.direction_sum.normalize();
            let centre = grid.centre(d.texel.0, d.texel.1);
            // Half a texel's diagonal at this resolution is under 20 degrees.
            assert!(
                dir.dot(centre) > 20f64.to_radians().cos(),
                "{dir} vs {centre}"
            );
        }
    }
}
