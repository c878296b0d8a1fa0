//! Irradiance (METHOD.md section 7): the map's luminance irradiance `E(n)` on a set of normals,
//! the lights' on the same normals, and the error figures the importer reports between them
//! (over the 26 normals of [`cube_normals`]).

use super::map::{EnvMap, Grid, SEGMENT, luminance};
use super::{Progress, per_row};
use glam::{DVec3, Vec3};
use lucent_formats::envlights::{EnvLight, IrradianceError};

/// The 26 normals the irradiance error is measured over: the 6 axis directions, the 12 edge and
/// the 8 corner diagonals of a cube.
pub fn cube_normals() -> Vec<Vec3> {
    let mut out = Vec::with_capacity(26);
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if (x, y, z) != (0, 0, 0) {
                    out.push(Vec3::new(x as f32, y as f32, z as f32).normalize());
                }
            }
        }
    }
    out
}

/// The map's irradiance luminance `E(n) = integral L(w) max(0, n . w) dw` for each normal,
/// summed over texel centres with each texel's exact solid angle.
///
/// Rows are cut into segments of [`SEGMENT`] texels within angle `r` of the segment's centre
/// `c`. Where `n . c >= sin r` every texel of the segment faces `n`, so the clamped sum is
/// exactly `n . sum(Y omega w)`; where `n . c <= -sin r` none does. Only segments straddling the
/// horizon of `n` are summed texel by texel.
pub fn map_irradiance(map: &EnvMap, normals: &[Vec3], progress: Progress) -> Vec<f64> {
    let grid = Grid::new(map.width, map.height);
    let normals: Vec<DVec3> = normals.iter().map(|n| n.as_dvec3()).collect();
    let rows = per_row(map.height, "irradiance", progress, |j| {
        let mut e = vec![0.0f64; normals.len()];
        let row = &map.pixels[j * map.width..(j + 1) * map.width];
        for start in (0..map.width).step_by(SEGMENT) {
            let end = (start + SEGMENT).min(map.width);
            let (c, r) = grid.segment(j, start, end);
            let texels = || {
                row.iter()
                    .enumerate()
                    .take(end)
                    .skip(start)
                    .map(|(i, p)| (grid.centre(i, j), luminance(p.map(f64::from))))
            };
            let moment: DVec3 = texels().map(|(w, y)| w * y).sum();
            if moment == DVec3::ZERO {
                continue;
            }
            // The margin covers rounding; a segment wrongly sent texel by texel only costs time.
            let margin = r.sin() + 1e-9;
            for (e, n) in e.iter_mut().zip(&normals) {
                let nc = n.dot(c);
                if nc >= margin {
                    *e += n.dot(moment);
                } else if nc > -margin {
                    *e += texels().map(|(w, y)| y * n.dot(w).max(0.0)).sum::<f64>();
                }
            }
        }
        e.iter().map(|v| v * grid.omega[j]).collect::<Vec<f64>>()
    });
    // Summed serially in row order so the result does not depend on thread scheduling.
    let mut e = vec![0.0f64; normals.len()];
    for r in rows {
        for (a, b) in e.iter_mut().zip(r) {
            *a += b;
        }
    }
    e
}

/// Irradiance luminance of a set of lights on a surface with normal `n`.
pub fn lights_irradiance(lights: &[EnvLight], n: Vec3) -> f64 {
    lights
        .iter()
        .map(|l| {
            let cos = f64::from(n.dot(Vec3::from(l.direction))).max(0.0);
            luminance(l.irradiance.map(f64::from)) * cos
        })
        .sum()
}

/// Error figures of the lights against the map's irradiance `truth` over the cube normals.
/// Normals receiving under 1e-4 of the largest E(n) (a map black below the horizon) are left
/// out of the relative figures, where a relative error means nothing; the RMS figure, normalised
/// by the mean E(n), covers all of them.
pub fn irradiance_error(truth: &[f64], lights: &[EnvLight]) -> IrradianceError {
    let normals = cube_normals();
    let mean = truth.iter().sum::<f64>() / truth.len() as f64;
    let largest = truth.iter().cloned().fold(0.0, f64::max);
    let (mut sum_rel, mut max_rel, mut counted, mut sum_sq) = (0.0f64, 0.0f64, 0, 0.0f64);
    for (n, &e) in normals.iter().zip(truth) {
        let el = lights_irradiance(lights, *n);
        if e > 1e-4 * largest {
            let rel = (el - e).abs() / e;
            sum_rel += rel;
            max_rel = max_rel.max(rel);
            counted += 1;
        }
        sum_sq += ((el - e) / mean).powi(2);
    }
    IrradianceError {
        mean_relative: (sum_rel / counted.max(1) as f64) as f32,
        max_relative: max_rel as f32,
        rms_normalised: (sum_sq / truth.len() as f64).sqrt() as f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envimport::map::tests::{quiet, textured_map};

    #[test]
    fn segmented_irradiance_is_the_texel_sum() {
        let (w, h) = (300, 150);
        let m = textured_map(w, h);
        let grid = Grid::new(w, h);
        let normals = cube_normals();
        let fast = map_irradiance(&m, &normals, &quiet);
        for (n, f) in normals.iter().zip(&fast) {
            let n = n.as_dvec3();
            let mut brute = 0.0;
            for j in 0..h {
                for i in 0..w {
                    let y = luminance(m.pixels[j * w + i].map(f64::from));
                    brute += y * grid.omega[j] * n.dot(grid.centre(i, j)).max(0.0);
                }
            }
            assert!((f - brute).abs() <= 1e-10 * brute, "{n}: {f} vs {brute}");
        }
    }
}
