//! Environment import (METHOD.md section 7): turns an equirectangular environment map into a
//! few directional lights that reproduce its irradiance, for `lucent import-env`.
//!
//! Directions are drawn with density proportional to luminance times texel solid angle (the
//! `Y sin(theta)` density of METHOD.md section 7: a texel's exact solid angle
//! `(2 pi / W) (cos theta_0 - cos theta_1) = (2 pi / W) 2 sin(theta_c) sin(pi / 2H)` is exactly
//! proportional to the sine at its centre row) through a marginal (rows) and conditional
//! (columns) CDF, fed with a digitally shifted Sobol' (0, 2)-sequence so that the result is
//! deterministic for a seed and evenly spread. Two weightings are offered ([`Method`]):
//! importance weights `L / (count pdf)` and Voronoi weights (each light receives the radiant
//! power of the texels nearer to it than to any other light, optionally after a few Lloyd
//! relaxation steps that move each light to the luminance-weighted centre of its region).
//!
//! The orientation convention is the one of [`lucent_formats::envlights`] (+y up, the map's
//! centre looks along +z), shared with the renderers' background lookup.

use crate::rng::sobol_points;
use glam::{DVec3, Vec3};
use lucent_formats::envlights::{EnvLight, EnvironmentLights, IrradianceError, Method};
use lucent_formats::image::{HdrImage, LdrImage};
use rayon::prelude::*;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Rec. 709 luminance weights (METHOD.md section 7).
pub const LUMA: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// Most Lloyd relaxation steps: the irradiance error stops falling after about 16
/// (docs/ENVIRONMENT.md), and each step costs a pass over the map.
pub const MAX_RELAX: u32 = 64;

/// Largest light count accepted: every light costs the renderer a light map, and the Voronoi pass
/// costs one dot product per texel and light, so more than this is a mistake, not an environment.
pub const MAX_COUNT: usize = 256;

/// Luminance of a linear RGB value.
pub fn luminance(rgb: [f64; 3]) -> f64 {
    LUMA[0] * rgb[0] + LUMA[1] * rgb[1] + LUMA[2] * rgb[2]
}

/// How the lights are chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Number of directions drawn; lights landing in the same texel are merged, so the result
    /// may hold fewer.
    pub count: usize,
    /// Seed of the digital shift applied to the low-discrepancy points.
    pub seed: u64,
    pub method: Method,
    /// Lloyd relaxation steps for [`Method::Voronoi`] (ignored by importance weights).
    pub relax: u32,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            count: 16,
            seed: 1,
            method: DEFAULT_METHOD,
            relax: DEFAULT_RELAX,
        }
    }
}

impl Options {
    /// Checks the count and relaxation steps against [`MAX_COUNT`] and [`MAX_RELAX`].
    pub fn check(&self) -> Result<(), ImportError> {
        if self.count == 0 || self.count > MAX_COUNT {
            return Err(ImportError::Count(self.count));
        }
        if self.relax > MAX_RELAX {
            return Err(ImportError::Relax(self.relax));
        }
        Ok(())
    }
}

/// The default weighting: Voronoi had the lower irradiance error on every shipped map
/// (docs/ENVIRONMENT.md has the measured table).
pub const DEFAULT_METHOD: Method = Method::Voronoi;

/// Default Lloyd steps for Voronoi weights: on the shipped maps 8 steps cut the irradiance
/// error to about a quarter of plain Voronoi's, and more steps gain little (docs/ENVIRONMENT.md).
pub const DEFAULT_RELAX: u32 = 8;

/// What went wrong with an import; every message names the file or value at fault.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error(transparent)]
    File(#[from] lucent_formats::Error),
    #[error(
        "{}: the map is {width} x {height} pixels; an equirectangular map must be exactly twice as wide as it is tall",
        path.display()
    )]
    Aspect {
        path: PathBuf,
        width: usize,
        height: usize,
    },
    #[error("{}: the map has no pixels", path.display())]
    Empty { path: PathBuf },
    #[error(
        "{}: the map is black everywhere ({invalid} pixels were NaN or infinite and read as zero; negative values do not count as light): there is no light to import",
        path.display()
    )]
    Black { path: PathBuf, invalid: u64 },
    #[error("the light count must be between 1 and {MAX_COUNT}, got {0}")]
    Count(usize),
    #[error("the Lloyd relaxation steps must be at most {MAX_RELAX}, got {0}")]
    Relax(u32),
    #[error(
        "{}: pixel ({x}, {y}) is {value:?}, above the {max:e} radiance an environment map may hold (a damaged file?)",
        path.display(),
        max = lucent_formats::limits::MAX_MAP_RADIANCE
    )]
    TooBright {
        path: PathBuf,
        x: usize,
        y: usize,
        value: [f32; 3],
    },
}

/// An equirectangular map with every pixel finite and non-negative.
#[derive(Debug, Clone)]
pub struct EnvMap {
    /// Where the map came from (used in error messages and the output's `source`).
    pub source: PathBuf,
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

impl EnvMap {
    /// Takes an image over, sanitising it: a pixel with a NaN or infinite channel becomes black
    /// (nothing in it can be trusted) and is counted; negative channels are clamped to zero and
    /// each channel is then scaled to keep its signed integral ([`Ringing`]).
    pub fn new(source: impl Into<PathBuf>, image: HdrImage) -> EnvMap {
        let HdrImage {
            width,
            height,
            mut pixels,
            ..
        } = image;
        let omega = Grid::new(width.max(1), height).omega;
        // Per row: (invalid pixels, negative pixels, signed and clamped integrals per channel).
        let rows: Vec<(u64, u64, [f64; 3], [f64; 3])> = pixels
            .par_chunks_mut(width.max(1))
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
        EnvMap {
            source: source.into(),
            width,
            height,
            pixels,
            invalid_pixels: invalid,
            ringing,
        }
    }

    /// Checks the 2:1 aspect ratio of an equirectangular map.
    pub fn check_aspect(&self) -> Result<(), ImportError> {
        if self.width != 2 * self.height {
            return Err(ImportError::Aspect {
                path: self.source.clone(),
                width: self.width,
                height: self.height,
            });
        }
        Ok(())
    }
}

/// Per-row and per-column trigonometry of a map's texel centres, and each row's texel solid angle.
struct Grid {
    width: usize,
    /// cos(theta) at the top edge of each row and one past the last (the nadir).
    cos_edge: Vec<f64>,
    cos_c: Vec<f64>,
    sin_c: Vec<f64>,
    /// Solid angle of one texel of each row: (2 pi / W) (cos theta_top - cos theta_bottom).
    omega: Vec<f64>,
    sin_phi: Vec<f64>,
    cos_phi: Vec<f64>,
}

impl Grid {
    fn new(width: usize, height: usize) -> Grid {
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
    fn segment(&self, j: usize, start: usize, end: usize) -> (DVec3, f64) {
        let phi = PI * (start + end) as f64 / self.width as f64;
        let s = self.sin_c[j];
        let c = DVec3::new(s * phi.sin(), self.cos_c[j], -s * phi.cos());
        (c, c.dot(self.centre(start, j)).clamp(-1.0, 1.0).acos())
    }

    /// Direction of a texel's centre (the [`lucent_formats::envlights::uv_to_direction`] convention).
    fn centre(&self, i: usize, j: usize) -> DVec3 {
        let s = self.sin_c[j];
        DVec3::new(s * self.sin_phi[i], self.cos_c[j], -s * self.cos_phi[i])
    }
}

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

/// Reports progress as (stage, done, total); called from worker threads.
pub type Progress<'a> = &'a (dyn Fn(&'static str, u64, u64) + Sync);

/// Runs `f` over the rows in parallel, in row order, reporting progress for `stage`.
fn per_row<T: Send>(
    height: usize,
    stage: &'static str,
    progress: Progress,
    f: impl Fn(usize) -> T + Sync + Send,
) -> Vec<T> {
    let done = AtomicU64::new(0);
    let total = height as u64;
    progress(stage, 0, total);
    (0..height)
        .into_par_iter()
        .map(|j| {
            let r = f(j);
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            // Throttle: a bar redrawn per row of an 8k map costs more than the row.
            if d.is_multiple_of(64) || d == total {
                progress(stage, d, total);
            }
            r
        })
        .collect()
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

/// The discrete sampling density over texels: luminance times texel solid angle.
struct Density {
    /// Per row: sum over the row of Y * omega.
    row_weight: Vec<f64>,
    /// Marginal CDF over rows, normalised (last entry 1).
    row_cdf: Vec<f64>,
    /// Integral of luminance over the sphere (sum of Y * omega).
    total_luminance: f64,
}

impl Density {
    fn new(map: &EnvMap, grid: &Grid, progress: Progress) -> Density {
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

/// Result of an import, before it is written.
#[derive(Debug, Clone)]
pub struct Import {
    pub lights: Vec<EnvLight>,
    /// Integral of the map's radiance over the sphere (RGB).
    pub total: [f64; 3],
    /// Luminance irradiance of the map on the [`cube_normals`].
    pub truth: Vec<f64>,
    pub error: IrradianceError,
}

impl Import {
    /// Sum of the lights' irradiances (RGB).
    pub fn lights_total(&self) -> [f64; 3] {
        let mut t = [0.0; 3];
        for l in &self.lights {
            for (a, b) in t.iter_mut().zip(l.irradiance) {
                *a += f64::from(b);
            }
        }
        t
    }

    /// The output file's contents.
    pub fn to_file(&self, map: &EnvMap, opts: &Options) -> EnvironmentLights {
        EnvironmentLights {
            source: map.source.clone(),
            method: opts.method,
            seed: opts.seed,
            total: self.total.map(|v| v as f32),
            lights_total: self.lights_total().map(|v| v as f32),
            invalid_pixels: map.invalid_pixels,
            negative_pixels: map.ringing.pixels,
            negative_energy_change: map.ringing.clamp_change.map(|v| v as f32),
            error: self.error.clone(),
            lights: self.lights.clone(),
        }
    }
}

/// Draws the lights from a map (any aspect ratio; [`EnvMap::check_aspect`] is the caller's).
pub fn import(map: &EnvMap, opts: &Options, progress: Progress) -> Result<Import, ImportError> {
    opts.check()?;
    if map.width == 0 || map.height == 0 || map.pixels.len() != map.width * map.height {
        return Err(ImportError::Empty {
            path: map.source.clone(),
        });
    }
    let grid = Grid::new(map.width, map.height);
    let density = Density::new(map, &grid, progress);
    if density.total_luminance <= 0.0 {
        return Err(ImportError::Black {
            path: map.source.clone(),
            invalid: map.invalid_pixels,
        });
    }
    // Draw, merging draws that land in the same texel (a small sun catches several).
    let mut drawn: Vec<((usize, usize), DVec3, f64)> = Vec::new();
    for xi in sobol_points(opts.count, opts.seed) {
        let (i, j, w) = density.sample(map, &grid, xi);
        match drawn.iter_mut().find(|(t, _, _)| *t == (i, j)) {
            Some((_, sum, n)) => {
                *sum += w;
                *n += 1.0;
            }
            None => drawn.push(((i, j), w, 1.0)),
        }
    }
    let (lights, total) = match opts.method {
        Method::Importance => {
            let total = radiant_total(map, &grid, progress);
            // E = L / (count pdf_w) with pdf_w = Y omega / (S omega) = Y / S per unit solid
            // angle, i.e. L S / (count Y): every draw carries luminance S / count.
            let lights = drawn
                .iter()
                .map(|&((i, j), sum, n)| {
                    let l = map.pixels[j * map.width + i].map(f64::from);
                    let k = n * density.total_luminance / (opts.count as f64 * luminance(l));
                    (sum.normalize(), l.map(|c| c * k))
                })
                .collect::<Vec<_>>();
            (lights, total)
        }
        Method::Voronoi => {
            let mut dirs: Vec<DVec3> = drawn.iter().map(|(_, s, _)| s.normalize()).collect();
            if opts.relax > 0 {
                let points = moments(map, &grid, progress);
                for step in 0..opts.relax {
                    progress("relax", u64::from(step), u64::from(opts.relax));
                    dirs = lloyd_step(&points, &dirs);
                }
            }
            let cells = voronoi(map, &grid, &dirs, progress);
            let mut total = [0.0; 3];
            for c in &cells {
                for (t, p) in total.iter_mut().zip(c.power) {
                    *t += p;
                }
            }
            let lights = cells
                .iter()
                .zip(&dirs)
                .map(|(c, d)| (*d, c.power))
                .collect::<Vec<_>>();
            (lights, total)
        }
    };
    let lights: Vec<EnvLight> = lights
        .into_iter()
        .filter(|(_, e)| luminance(*e) > 0.0)
        .map(|(d, e)| EnvLight {
            direction: d.as_vec3().normalize().to_array(),
            irradiance: e.map(|v| v as f32),
        })
        .collect();
    let truth = map_irradiance(map, &cube_normals(), progress);
    let error = irradiance_error(&truth, &lights);
    Ok(Import {
        lights,
        total,
        truth,
        error,
    })
}

/// Integral of the map's radiance over the sphere (RGB), sum of L times texel solid angle.
fn radiant_total(map: &EnvMap, grid: &Grid, progress: Progress) -> [f64; 3] {
    let rows = per_row(map.height, "total", progress, |j| {
        let mut t = [0.0f64; 3];
        for p in &map.pixels[j * map.width..(j + 1) * map.width] {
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

/// What one light's Voronoi cell holds.
#[derive(Debug, Clone, Copy, Default)]
struct Cell {
    /// Radiant power: sum of L times texel solid angle (RGB).
    power: [f64; 3],
}

/// Widest grid the Lloyd steps run on: an 8k map is reduced to blocks of 8 x 8 texels, which
/// moves the lights almost exactly as far at a sixty-fourth of the cost (the final regions and
/// weights are always computed at full resolution, so the totals stay exact).
const RELAX_WIDTH: usize = 1024;

/// Luminance moments `sum Y omega w` of the map's non-black blocks of texels, in row order.
/// A block's moment is all a Lloyd step needs: its direction decides the nearest light (for one
/// texel it is the texel's centre direction) and the light's new direction is the normalised sum
/// of its blocks' moments.
fn moments(map: &EnvMap, grid: &Grid, progress: Progress) -> Vec<DVec3> {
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
fn lloyd_step(points: &[DVec3], dirs: &[DVec3]) -> Vec<DVec3> {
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
fn nearest(dirs: &[DVec3], w: DVec3) -> usize {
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

/// Texels per row segment in the Voronoi pass (see [`voronoi`]).
const SEGMENT: usize = 32;

/// Assigns every texel to its nearest direction and sums each cell's power.
///
/// Each row is cut into segments of [`SEGMENT`] texels. A segment whose texel centres lie within
/// angle `r` of its centre `c` can only contain texels nearest to a direction `d_k` with
/// `angle(c, d_k) <= min_j angle(c, d_j) + 2 r` (triangle inequality on the sphere); most
/// segments have a single such candidate and skip the per-texel search, which is what makes an
/// 8k map affordable. The result is the brute-force assignment, ties included.
fn voronoi(map: &EnvMap, grid: &Grid, dirs: &[DVec3], progress: Progress) -> Vec<Cell> {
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

/// The preview: the tone-mapped map (at most `max_width` wide, box-filtered), each light's
/// Voronoi region outlined in cyan and each light marked by a yellow dot ringed in black.
pub fn preview(map: &EnvMap, lights: &[EnvLight], max_width: usize) -> LdrImage {
    let pw = map.width.min(max_width).max(1);
    let ph = ((map.height * pw) as f64 / map.width as f64)
        .round()
        .max(1.0) as usize;
    // Exposure from a high percentile of luminance, so a sun does not darken the rest.
    let mut ys: Vec<f32> = map
        .pixels
        .iter()
        .step_by((map.pixels.len() / 65536).max(1))
        .map(|p| luminance(p.map(f64::from)) as f32)
        .collect();
    ys.sort_by(f32::total_cmp);
    let p90 = ys.get(ys.len() * 9 / 10).copied().unwrap_or(1.0);
    let exposure = if p90 > 0.0 { 1.0 / p90 } else { 1.0 };
    let tone = lucent_formats::scene::ToneMap::default();
    let mut pixels: Vec<[u8; 3]> = (0..ph)
        .into_par_iter()
        .flat_map_iter(|y| {
            let y0 = y * map.height / ph;
            let y1 = ((y + 1) * map.height / ph).max(y0 + 1);
            (0..pw).map(move |x| {
                let x0 = x * map.width / pw;
                let x1 = ((x + 1) * map.width / pw).max(x0 + 1);
                let mut sum = Vec3::ZERO;
                for yy in y0..y1 {
                    for xx in x0..x1 {
                        sum += Vec3::from(map.pixels[yy * map.width + xx]);
                    }
                }
                let mean = sum / ((y1 - y0) * (x1 - x0)) as f32;
                crate::tonemap::quantise(crate::tonemap::tonemap(mean, exposure, tone))
            })
        })
        .collect();
    let dirs: Vec<DVec3> = lights
        .iter()
        .map(|l| Vec3::from(l.direction).as_dvec3())
        .collect();
    if dirs.is_empty() {
        return LdrImage {
            width: pw,
            height: ph,
            pixels,
        };
    }
    let grid = Grid::new(pw, ph);
    let labels: Vec<usize> = (0..ph * pw)
        .into_par_iter()
        .map(|k| nearest(&dirs, grid.centre(k % pw, k / pw)))
        .collect();
    for y in 0..ph {
        for x in 0..pw {
            let l = labels[y * pw + x];
            // The map wraps around in u, so the right neighbour of the last column is the first.
            let right = labels[y * pw + (x + 1) % pw];
            let down = if y + 1 < ph {
                labels[(y + 1) * pw + x]
            } else {
                l
            };
            if l != right || l != down {
                pixels[y * pw + x] = [0, 255, 255];
            }
        }
    }
    for l in lights {
        let (u, v) = lucent_formats::envlights::direction_to_uv(l.direction);
        let cx = u * pw as f32;
        let cy = v * ph as f32;
        let r = (pw as f32 / 256.0).clamp(3.0, 8.0);
        let reach = (r + 2.0).ceil() as i64;
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                let y = cy as i64 + dy;
                if y < 0 || y >= ph as i64 {
                    continue;
                }
                let x = (cx as i64 + dx).rem_euclid(pw as i64);
                let d = ((dx as f32).powi(2) + (dy as f32).powi(2)).sqrt();
                let k = y as usize * pw + x as usize;
                if d <= r {
                    pixels[k] = [255, 230, 0];
                } else if d <= r + 1.5 {
                    pixels[k] = [0, 0, 0];
                }
            }
        }
    }
    LdrImage {
        width: pw,
        height: ph,
        pixels,
    }
}

/// What `lucent import-env` asks for.
#[derive(Debug, Clone)]
pub struct FileJob {
    pub input: PathBuf,
    pub output: PathBuf,
    pub preview: Option<PathBuf>,
    pub allow_aspect: bool,
    pub options: Options,
}

/// Reads a map file into a sanitised [`EnvMap`], checking its aspect ratio unless allowed.
pub fn read_map(path: &Path, allow_aspect: bool) -> Result<EnvMap, ImportError> {
    let image = lucent_formats::image::read_exr(path)?;
    let max = lucent_formats::limits::MAX_MAP_RADIANCE;
    if let Some(i) = image
        .pixels
        .iter()
        .position(|p| p.iter().any(|&c| c.is_finite() && c > max))
    {
        return Err(ImportError::TooBright {
            path: path.to_path_buf(),
            x: i % image.width,
            y: i / image.width,
            value: image.pixels[i],
        });
    }
    let map = EnvMap::new(path, image);
    if map.width == 0 || map.height == 0 {
        return Err(ImportError::Empty {
            path: path.to_path_buf(),
        });
    }
    if !allow_aspect {
        map.check_aspect()?;
    }
    Ok(map)
}

/// The whole of `lucent import-env`: read, import, write the lights (and the preview), atomically.
pub fn import_file(job: &FileJob, progress: Progress) -> Result<EnvironmentLights, ImportError> {
    use lucent_formats::atomic::{self, Kind};
    job.options.check()?;
    let inputs = std::slice::from_ref(&job.input);
    atomic::check_output(&job.output, &[Kind::LightList], inputs)?;
    if let Some(p) = &job.preview {
        atomic::check_output(p, &[Kind::Png], inputs)?;
        atomic::check_distinct(&[&job.output, p])?;
    }
    progress("reading", 0, 1);
    let map = read_map(&job.input, job.allow_aspect)?;
    let result = import(&map, &job.options, progress)?;
    let file = result.to_file(&map, &job.options);
    lucent_formats::envlights::save(&job.output, &file)?;
    if let Some(p) = &job.preview {
        progress("preview", 0, 1);
        lucent_formats::image::write_png(p, &preview(&map, &file.lights, 2048))?;
    }
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quiet(_: &'static str, _: u64, _: u64) {}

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
        let m = EnvMap::new("x.exr", img);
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
        let m = EnvMap::new("ring.exr", img);
        assert!(m.pixels.iter().all(|p| p.iter().all(|&c| c >= 0.0)));
        let total = radiant_total(&m, &grid, &quiet);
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

    /// A map with texture in every channel, for the segment shortcuts' brute-force checks.
    fn textured_map(w: usize, h: usize) -> EnvMap {
        let mut img = HdrImage::new(w, h);
        for (k, p) in img.pixels.iter_mut().enumerate() {
            let v = ((k * 7919) % 101) as f32 / 100.0;
            *p = [v, 0.5 * v + 0.1, 1.0 - v];
        }
        EnvMap::new("t.exr", img)
    }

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

    #[test]
    fn output_does_not_depend_on_the_thread_count() {
        let m = textured_map(1100, 550);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("thread pool")
                .install(|| import(&m, &Options::default(), &quiet).expect("import"))
        };
        let (a, b) = (run(1), run(3));
        assert_eq!(a.lights, b.lights);
        assert_eq!(a.error, b.error);
    }

    #[test]
    fn merged_draws_keep_the_importance_total() {
        // One lit texel: every draw lands there and merges into one light carrying S.
        let mut img = HdrImage::new(16, 8);
        img.pixels[3 * 16 + 5] = [2.0, 1.0, 0.5];
        let m = EnvMap::new("sun.exr", img);
        let opts = Options {
            method: Method::Importance,
            ..Options::default()
        };
        let r = import(&m, &opts, &quiet).unwrap();
        assert_eq!(r.lights.len(), 1);
        let t = r.lights_total();
        for k in 0..3 {
            assert!(
                (t[k] - r.total[k]).abs() < 1e-5 * r.total[k],
                "{t:?} vs {:?}",
                r.total
            );
        }
    }
}
