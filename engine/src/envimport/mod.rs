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
//!
//! The importer works on plain data: the map's pixels ([`EnvMap`]) and the [`Options`] in, the
//! lights and their error figures ([`Import`]) out. Reading the EXR and writing the light list
//! and the preview are the command line's (`lucent import-env`).
//!
//! - [`map`]: the sanitised map and the texel grid's geometry;
//! - [`distribution`]: the luminance CDF and the draws from it;
//! - [`voronoi`]: the Voronoi weights and the Lloyd relaxation;
//! - [`irradiance`]: the irradiance of the map and of the lights, and the error figures;
//! - [`preview`]: the tone-mapped map with the lights and their regions marked.

mod distribution;
mod irradiance;
mod map;
mod preview;
mod voronoi;

pub use irradiance::{cube_normals, irradiance_error, lights_irradiance, map_irradiance};
pub use map::{EnvMap, LUMA, Ringing, luminance};
pub use preview::preview;

use distribution::Density;
use glam::DVec3;
use lucent_formats::envlights::{EnvLight, EnvironmentLights, IrradianceError, Method};
use map::Grid;
use rayon::prelude::*;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// Most Lloyd relaxation steps: the irradiance error stops falling after about 16
/// (docs/ENVIRONMENT.md), and each step costs a pass over the map.
pub const MAX_RELAX: u32 = 64;

/// Largest light count accepted: every light costs the renderer a light map, and the Voronoi pass
/// costs one dot product per texel and light, so more than this is a mistake, not an environment.
pub const MAX_COUNT: usize = 256;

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
            return Err(ImportError::Count {
                count: self.count,
                max: MAX_COUNT,
            });
        }
        if self.relax > MAX_RELAX {
            return Err(ImportError::Relax {
                relax: self.relax,
                max: MAX_RELAX,
            });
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

/// What is wrong with a map or the options; each names the value at fault and the limit it
/// broke. The caller names the file (the importer never sees one).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImportError {
    #[error(
        "the map is {width} x {height} pixels; an equirectangular map must be exactly twice as wide as it is tall"
    )]
    Aspect { width: usize, height: usize },
    #[error("the map has no pixels ({width} x {height}, {pixels} values)")]
    Empty {
        width: usize,
        height: usize,
        pixels: usize,
    },
    #[error(
        "the map is black everywhere ({invalid} pixels were NaN or infinite and read as zero; negative values do not count as light): there is no light to import"
    )]
    Black { invalid: u64 },
    #[error("the light count must be between 1 and {max}, got {count}")]
    Count { count: usize, max: usize },
    #[error("the Lloyd relaxation steps must be at most {max}, got {relax}")]
    Relax { relax: u32, max: u32 },
    #[error(
        "pixel ({x}, {y}) is {value:?}, above the {max:e} radiance an environment map may hold (a damaged file?)"
    )]
    TooBright {
        x: usize,
        y: usize,
        value: [f32; 3],
        max: f32,
    },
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

    /// The light list of this import of `map`, read from the file `source`.
    pub fn to_file(&self, source: &Path, map: &EnvMap, opts: &Options) -> EnvironmentLights {
        EnvironmentLights {
            source: source.to_path_buf(),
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
    map::check_size(map.width, map.height, map.pixels.len())?;
    let grid = Grid::new(map.width, map.height);
    let density = Density::new(map, &grid, progress);
    if density.total_luminance <= 0.0 {
        return Err(ImportError::Black {
            invalid: map.invalid_pixels,
        });
    }
    let drawn = density.draw(map, &grid, opts);
    let (lights, total) = match opts.method {
        Method::Importance => {
            let total = map.radiant_total(&grid, progress);
            // E = L / (count pdf_w) with pdf_w = Y omega / (S omega) = Y / S per unit solid
            // angle, i.e. L S / (count Y): every draw carries luminance S / count.
            let lights = drawn
                .iter()
                .map(|d| {
                    let l = map.pixels[d.texel.1 * map.width + d.texel.0].map(f64::from);
                    let k = d.draws * density.total_luminance / (opts.count as f64 * luminance(l));
                    (d.direction_sum.normalize(), l.map(|c| c * k))
                })
                .collect::<Vec<_>>();
            (lights, total)
        }
        Method::Voronoi => {
            let mut dirs: Vec<DVec3> = drawn.iter().map(|d| d.direction_sum.normalize()).collect();
            if opts.relax > 0 {
                let points = voronoi::moments(map, &grid, progress);
                for step in 0..opts.relax {
                    progress("relax", u64::from(step), u64::from(opts.relax));
                    dirs = voronoi::lloyd_step(&points, &dirs);
                }
            }
            let cells = voronoi::voronoi(map, &grid, &dirs, progress);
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

#[cfg(test)]
mod tests {
    use super::*;
    use lucent_formats::image::HdrImage;
    use map::tests::{quiet, textured_map};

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
        let m = EnvMap::new(img).expect("a valid map");
        let opts = Options {
            method: Method::Importance,
            ..Options::default()
        };
        let r = import(&m, &opts, &quiet).expect("import");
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

    #[test]
    fn bad_options_name_the_value_and_the_limit() {
        let too_many = Options {
            count: MAX_COUNT + 1,
            ..Options::default()
        };
        assert_eq!(
            too_many.check(),
            Err(ImportError::Count {
                count: 257,
                max: 256
            })
        );
        let relax = Options {
            relax: 65,
            ..Options::default()
        };
        let e = relax.check().unwrap_err().to_string();
        assert!(e.contains("at most 64") && e.contains("65"), "{e}");
        assert!(!e.contains("--"), "the engine names no flag: {e}");
    }
}
