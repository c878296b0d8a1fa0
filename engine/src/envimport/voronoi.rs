//! Voronoi weights (METHOD.md section 7): every texel goes to its nearest light, and each light
//! receives the radiant power of its region, so the lights' total is the map's exactly; and the
//! Lloyd steps that first move each light to the luminance-weighted centre of its region.

use super::Progress;
use super::map::{EnvMap, Grid, SEGMENT, luminance};
use super::per_row;
use glam::DVec3;
use rayon::prelude::*;

/// What one light's Voronoi cell holds.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Cell {
    /// Radiant power: sum of L times texel solid angle (RGB).
    pub power: [f64; 3],
}

/// Widest grid the Lloyd steps run on: an 8k map is reduced to blocks of 8 x 8 texels, which
/// moves the lights almost exactly as far at a sixty-fourth of the cost (the final regions and
/// weights are always computed at full resolution, so the totals stay exact).
const RELAX_WIDTH: usize = 1024;

/// Luminance moments `sum Y omega w` of the map's non-black blocks of texels, in row order.
/// A block's moment is all a Lloyd step needs: its direction decides the nearest light (for one
/// texel it is the texel's centre direction) and the light's new direction is the normalised sum
/// of its blocks' moments.
pub(super) fn moments(map: &EnvMap, grid: &Grid, progress: Progress) -> Vec<DVec3> {
    let block = map.width.div_ceil(RELAX_WIDTH).max(1);
    let cw = map.width.div_ceil(block);
    let rows = per_row(map.height.div_ceil(block), "moments", progress, |r| {
        let mut out = vec![DVec3::ZERO; cw];
        for j in r * block..((r + 1) * block).min(map.height) {
            let omega = grid.omega[j];
            for (i, p) in map.pixels[j * map.width..(j + 1) * map.width]
                .iter()
                .enumerate()
            {
                let y = luminance(p.map(f64::from));
                if y > 0.0 {
                    out[i / block] += grid.centre(i, j) * (y * omega);
                }
            }
        }
        out
    });
    rows.into_iter()
        .flatten()
        .filter(|m| *m != DVec3::ZERO)
        .collect()
}

/// One Lloyd step: each light moves to the normalised luminance moment of its region (a light
/// with an empty region stays where it is).
pub(super) fn lloyd_step(points: &[DVec3], dirs: &[DVec3]) -> Vec<DVec3> {
    let parts: Vec<Vec<DVec3>> = points
        .par_chunks(4096)
        .map(|chunk| {
            let mut acc = vec![DVec3::ZERO; dirs.len()];
            for m in chunk {
                // argmax d . m is the nearest light to m's direction: |m| > 0 only scales.
                acc[nearest(dirs, *m)] += *m;
            }
            acc
        })
        .collect();
    // Summed serially in chunk order so the result does not depend on thread scheduling.
    let mut acc = vec![DVec3::ZERO; dirs.len()];
    for part in parts {
        for (a, b) in acc.iter_mut().zip(part) {
            *a += b;
        }
    }
    acc.iter()
        .zip(dirs)
        .map(|(m, d)| m.try_normalize().unwrap_or(*d))
        .collect()
}

/// Index of the direction nearest to `w` (largest dot product; ties to the lower index).
pub(super) fn nearest(dirs: &[DVec3], w: DVec3) -> usize {
    let mut best = 0;
    let mut best_dot = f64::NEG_INFINITY;
    for (k, d) in dirs.iter().enumerate() {
        let dot = d.dot(w);
        if dot > best_dot {
            best_dot = dot;
            best = k;
        }
    }
    best
}

/// Assigns every texel to its nearest direction and sums each cell's power.
///
/// Each row is cut into segments of [`SEGMENT`] texels ([`Grid::segment`]). A segment whose texel centres lie within
/// angle `r` of its centre `c` can only contain texels nearest to a direction `d_k` with
/// `angle(c, d_k) <= min_j angle(c, d_j) + 2 r` (triangle inequality on the sphere); most
/// segments have a single such candidate and skip the per-texel search, which is what makes an
/// 8k map affordable. The result is the brute-force assignment, ties included.
pub(super) fn voronoi(map: &EnvMap, grid: &Grid, dirs: &[DVec3], progress: Progress) -> Vec<Cell> {
    let rows = per_row(map.height, "voronoi", progress, |j| {
        let mut cells = vec![Cell::default(); dirs.len()];
        let omega = grid.omega[j];
        let row = &map.pixels[j * map.width..(j + 1) * map.width];
        let mut candidates: Vec<usize> = Vec::with_capacity(dirs.len());
        let mut sub: Vec<DVec3> = Vec::with_capacity(dirs.len());
        for start in (0..map.width).step_by(SEGMENT) {
            let end = (start + SEGMENT).min(map.width);
            let (c, r) = grid.segment(j, start, end);
            let angles: Vec<f64> = dirs
                .iter()
                .map(|d| d.dot(c).clamp(-1.0, 1.0).acos())
                .collect();
            let closest = angles.iter().cloned().fold(f64::INFINITY, f64::min);
            // The margin covers rounding in acos; an extra candidate only costs time.
            let limit = closest + 2.0 * r + 1e-9;
            candidates.clear();
            candidates.extend((0..dirs.len()).filter(|&k| angles[k] <= limit));
            sub.clear();
            sub.extend(candidates.iter().map(|&k| dirs[k]));
            for (i, p) in row.iter().enumerate().take(end).skip(start) {
                if p.iter().all(|&v| v == 0.0) {
                    continue;
                }
                let k = if candidates.len() == 1 {
                    candidates[0]
                } else {
                    // Candidates keep index order, so ties go to the lower index as in `nearest`.
                    candidates[nearest(&sub, grid.centre(i, j))]
                };
                for (a, &b) in cells[k].power.iter_mut().zip(p) {
                    *a += f64::from(b);
                }
            }
        }
        for c in &mut cells {
            c.power = c.power.map(|v| v * omega);
        }
        cells
    });
    let mut cells = vec![Cell::default(); dirs.len()];
    for r in rows {
        for (a, b) in cells.iter_mut().zip(r) {
            for (x, y) in a.power.iter_mut().zip(b.power) {
                *x += y;
            }
        }
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envimport::map::tests::{quiet, textured_map};
    use crate::rng::sobol_points;
    use glam::Vec3;

    #[test]
    fn segmented_voronoi_is_the_brute_force_assignment() {
        // A textured map and scattered directions (some close together, one at the pole):
        // every cell's power must equal the texel-by-texel nearest-direction sum exactly.
        let (w, h) = (300, 150);
        let m = textured_map(w, h);
        let grid = Grid::new(w, h);
        let mut dirs: Vec<DVec3> = sobol_points(23, 5)
            .iter()
            .map(|p| {
                let d = lucent_formats::envlights::uv_to_direction(p[0] as f32, p[1] as f32);
                Vec3::from(d).as_dvec3()
            })
            .collect();
        dirs.push(DVec3::Y);
        dirs.push((dirs[0] + DVec3::splat(1e-4)).normalize());
        let fast = voronoi(&m, &grid, &dirs, &quiet);
        let mut brute = vec![[0.0f64; 3]; dirs.len()];
        for j in 0..h {
            let mut row = vec![[0.0f64; 3]; dirs.len()];
            for i in 0..w {
                let p = m.pixels[j * w + i];
                let k = nearest(&dirs, grid.centre(i, j));
                for c in 0..3 {
                    row[k][c] += f64::from(p[c]);
                }
            }
            for (b, r) in brute.iter_mut().zip(row) {
                for c in 0..3 {
                    b[c] += r[c] * grid.omega[j];
                }
            }
        }
        for (f, b) in fast.iter().zip(&brute) {
            for c in 0..3 {
                assert!(
                    (f.power[c] - b[c]).abs() <= 1e-12 * b[c].max(1.0),
                    "{:?} vs {b:?}",
                    f.power
                );
            }
        }
    }
}
