//! `lucent bssrdf`: the diffusion profile `S_d` of a material along the plane of incidence, for
//! choosing materials by eye (table, CSV, plot), plus the Monte Carlo comparison of
//! docs/BSSRDF.md (`--monte-carlo`), the energy audit (`--energy`: each model's total diffuse
//! reflectance beside the photon simulation's, also used by `lucent check`), a CPU/GPU
//! evaluation benchmark (`--bench`) and the regeneration of the tabulated model's table
//! (`--tabulate`).
//!
//! Geometry: a flat surface at z = 0 with normal +z, light entering at x_i = origin from the
//! direction w_i = (-sin theta, 0, cos theta), so negative distances lie on the side the light
//! comes from. Values are S_d in mm^-2 sr^-1 with the Fresnel factors excluded.

pub mod bench;
mod energy;
mod monte_carlo;
mod plot;
mod tabulate;

pub use energy::{energy_warning, model_label};

use anyhow::bail;
use glam::Vec3;
use lucent_engine::bssrdf::{self, MaterialRaw, montecarlo};
use lucent_formats::limits;
use lucent_formats::material::{Material, Medium, Resolved};
use std::path::PathBuf;

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Model {
    /// Frisvad et al. 2014.
    Directional,
    /// Jensen et al. 2001.
    Standard,
    /// Both, side by side.
    Both,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Table,
    /// A header line `distance_mm,r,g,b`, then one row per distance (with `--model both`:
    /// `distance_mm,dir_r,dir_g,dir_b,std_r,std_g,std_b`).
    Csv,
}

#[derive(clap::Args)]
pub struct Args {
    /// A material preset (see `lucent materials`). Leave out to give `--sigma-a` and `--sigma-s`.
    pub material: Option<String>,
    /// Angle of the light from the normal, in degrees (0 to 90).
    #[arg(long, default_value_t = 0.0)]
    pub incidence: f32,
    /// Which dipole to print.
    #[arg(long, value_enum, default_value_t = Model::Directional)]
    pub model: Model,
    /// Distances from the point of incidence along the plane of incidence, in mm, comma
    /// separated; negative values lie on the side the light comes from.
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        default_value = "-8,-4,-2,-1,-0.5,-0.25,0,0.25,0.5,1,2,4,8"
    )]
    pub distances: Vec<f32>,
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Also draw both models' profiles (all three channels, log scale) to this file (PNG, or
    /// SVG for a name ending in .svg); with `--monte-carlo`, the binned comparison instead, and
    /// the relative errors beside it as `<name>_error.png` (or `.svg`).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Explicit absorption coefficient sigma_a in mm^-1 (r,g,b) instead of a preset.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub sigma_a: Option<Vec<f32>>,
    /// Explicit scattering coefficient sigma_s in mm^-1 (r,g,b).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub sigma_s: Option<Vec<f32>>,
    /// Henyey-Greenstein asymmetry g (r,g,b) for explicit coefficients.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub g: Option<Vec<f32>>,
    /// Relative index of refraction for explicit coefficients.
    #[arg(long, default_value_t = 1.3)]
    pub eta: f32,
    /// Run the Monte Carlo photon simulation with this many photons per channel and compare
    /// both dipoles with it (bins from 0.5 to 5 scattering ranges 1/sigma_tr, 30 degree sectors
    /// either side); prints a Markdown table.
    #[arg(long, value_name = "PHOTONS", value_parser = parse_photons)]
    pub monte_carlo: Option<u64>,
    /// Seed of the Monte Carlo simulation.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print evaluations per second of each model on the CPU (one thread and all threads) and,
    /// when a GPU adapter exists, on the GPU.
    #[arg(long)]
    pub bench: bool,
    /// Energy audit: print each model's total diffuse reflectance at normal incidence (the
    /// fraction of the entered light it lets out, 4 pi C_phi(1/eta) times the plane integral of
    /// S_d) beside the photon simulation's with this many photons per channel. Without a
    /// material: one row for every preset (the table of docs/BSSRDF.md).
    #[arg(long, value_name = "PHOTONS", value_parser = parse_photons)]
    pub energy: Option<u64>,
    /// Regenerate the tabulated model's table (docs/BSSRDF.md) into this file, with
    /// `--photons` photons per slice and `--seed`.
    #[arg(long, value_name = "OUT")]
    pub tabulate: Option<PathBuf>,
    /// Photons per slice of `--tabulate`.
    #[arg(long, default_value_t = 200_000, requires = "tabulate", value_parser = parse_table_photons)]
    pub photons: u64,
}

/// Parses the photons per channel of `--monte-carlo` and `--energy`: at least one per
/// independent batch of the simulation, at most [`limits::MAX_PHOTONS`].
fn parse_photons(text: &str) -> Result<u64, String> {
    super::checked(text, super::whole(text), |&n| {
        limits::check_photons(n, montecarlo::BATCHES, limits::MAX_PHOTONS)
    })
}

/// Parses the photons per slice of `--tabulate`, at most [`limits::MAX_TABLE_PHOTONS`].
fn parse_table_photons(text: &str) -> Result<u64, String> {
    super::checked(text, super::whole(text), |&n| {
        limits::check_photons(n, montecarlo::BATCHES, limits::MAX_TABLE_PHOTONS)
    })
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(out) = &args.tabulate {
        return tabulate::run(out, args.photons, args.seed);
    }
    if let Some(photons) = args.energy {
        if args.material.is_none() && args.sigma_a.is_none() && args.sigma_s.is_none() {
            return energy::all_presets(photons, args.seed);
        }
        let (name, medium) = material(&args)?;
        return energy::one(&name, &medium, photons, args.seed);
    }
    let (name, medium) = material(&args)?;
    if !args.incidence.is_finite() || !(0.0..=90.0).contains(&args.incidence) {
        bail!(
            "--incidence {} is out of range (expected 0 to 90 degrees from the normal)",
            args.incidence
        );
    }
    if let Some(bad) = args.distances.iter().find(|d| !d.is_finite()) {
        bail!("--distances contains {bad} (expected finite distances in mm)");
    }
    if let Some(path) = &args.plot {
        // Fail before minutes of Monte Carlo rather than after, and before the first of the
        // comparison's two figures is written.
        crate::chart::check_path(path, "--plot")?;
        if args.monte_carlo.is_some() {
            let errors = plot::error_path(path);
            crate::chart::check_path(&errors, "--plot (its error figure)")?;
        }
    }
    let raw = MaterialRaw::new(&medium);
    if args.bench {
        return bench::run(&raw);
    }
    if let Some(photons) = args.monte_carlo {
        return monte_carlo::run(&args, &name, &medium, photons);
    }
    if args.distances.is_empty() {
        bail!("--distances is empty (expected at least one distance in mm)");
    }
    let theta = args.incidence.to_radians();
    let wi = Vec3::new(-theta.sin(), 0.0, theta.cos());
    let dd = |x: f32| {
        bssrdf::sd_directional(
            &raw,
            Vec3::ZERO,
            Vec3::Z,
            wi,
            Vec3::new(x, 0.0, 0.0),
            Vec3::Z,
        )
    };
    let sd = |x: f32| bssrdf::sd_standard(&raw, Vec3::ZERO, Vec3::new(x, 0.0, 0.0));
    match args.format {
        Format::Csv => {
            match args.model {
                Model::Both => println!("distance_mm,dir_r,dir_g,dir_b,std_r,std_g,std_b"),
                _ => println!("distance_mm,r,g,b"),
            }
            for &x in &args.distances {
                let v = |s: Vec3| format!("{:e},{:e},{:e}", s.x, s.y, s.z);
                match args.model {
                    Model::Directional => println!("{x},{}", v(dd(x))),
                    Model::Standard => println!("{x},{}", v(sd(x))),
                    Model::Both => println!("{x},{},{}", v(dd(x)), v(sd(x))),
                }
            }
        }
        Format::Table => {
            println!(
                "{name}: sigma_a = {:?}, sigma_s' = {:?} mm^-1, eta = {}; range 1/sigma_tr = {} mm",
                medium.sigma_a,
                medium.sigma_s_prime(),
                medium.eta,
                fmt3(
                    medium
                        .sigma_tr()
                        .map(|s| if s > 0.0 { 1.0 / s } else { f32::INFINITY })
                )
            );
            println!(
                "S_d in mm^-2 sr^-1 (Fresnel factors excluded), light at {} deg from the normal, \
                 coming from the negative side",
                args.incidence
            );
            let cols = |s: Vec3| format!("{:>11.4e} {:>11.4e} {:>11.4e}", s.x, s.y, s.z);
            let head = |m: &str| format!("{:^35}", format!("{m} (R G B)"));
            match args.model {
                Model::Both => {
                    println!("{:>8}  {}  {}", "mm", head("directional"), head("standard"))
                }
                Model::Directional => println!("{:>8}  {}", "mm", head("directional")),
                Model::Standard => println!("{:>8}  {}", "mm", head("standard")),
            }
            for &x in &args.distances {
                match args.model {
                    Model::Directional => println!("{x:>8}  {}", cols(dd(x))),
                    Model::Standard => println!("{x:>8}  {}", cols(sd(x))),
                    Model::Both => println!("{x:>8}  {}  {}", cols(dd(x)), cols(sd(x))),
                }
            }
        }
    }
    if let Some(path) = &args.plot {
        let extent = args.distances.iter().fold(0f32, |a, d| a.max(d.abs()));
        let extent = if extent > 0.0 { extent } else { 1.0 };
        plot::write(
            path,
            &plot::profile(&name, args.incidence, extent, &dd, &sd),
        )?;
    }
    Ok(())
}

fn fmt3(v: [f32; 3]) -> String {
    format!("{:.3}, {:.3}, {:.3}", v[0], v[1], v[2])
}

/// The medium from a preset name or explicit coefficients.
fn material(args: &Args) -> anyhow::Result<(String, Medium)> {
    let explicit = args.sigma_a.is_some() || args.sigma_s.is_some() || args.g.is_some();
    match (&args.material, explicit) {
        (Some(_), true) => bail!("give either a material preset or --sigma-a/--sigma-s, not both"),
        (Some(name), false) => {
            let p = lucent_formats::material::preset(name).ok_or_else(|| {
                anyhow::anyhow!(
                    "unknown material \"{name}\"; known presets: {}",
                    lucent_formats::material::preset_names()
                )
            })?;
            Ok((p.name.to_string(), p.medium))
        }
        (None, _) => {
            let rgb = |v: &Option<Vec<f32>>, flag: &str| -> anyhow::Result<Option<[f32; 3]>> {
                match v {
                    None => Ok(None),
                    Some(v) => <[f32; 3]>::try_from(v.as_slice()).map(Some).map_err(|_| {
                        anyhow::anyhow!("{flag} needs three values r,g,b (got {})", v.len())
                    }),
                }
            };
            let (Some(sigma_a), Some(sigma_s)) = (
                rgb(&args.sigma_a, "--sigma-a")?,
                rgb(&args.sigma_s, "--sigma-s")?,
            ) else {
                bail!(
                    "name a material preset or give both --sigma-a and --sigma-s (mm^-1); known presets: {}",
                    lucent_formats::material::preset_names()
                );
            };
            let m = Material::Coefficients {
                sigma_a,
                sigma_s,
                g: rgb(&args.g, "--g")?.unwrap_or([0.0; 3]),
                eta: args.eta,
                density: 1.0,
                roughness: 0.3,
            };
            match m
                .resolve("explicit coefficients", None)
                .map_err(anyhow::Error::msg)?
            {
                Resolved::Translucent { medium, .. } => Ok(("custom".to_string(), medium)),
                Resolved::Opaque { .. } => unreachable!("coefficients always resolve to a medium"),
            }
        }
    }
}
