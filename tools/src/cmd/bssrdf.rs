//! `lucent bssrdf`: the diffusion profile `S_d` of a material along the plane of incidence, for
//! choosing materials by eye (table, CSV, plot), plus the Monte Carlo comparison of
//! docs/BSSRDF.md (`--monte-carlo`), the energy audit (`--energy`: each model's total diffuse
//! reflectance beside the photon simulation's, also used by `lucent check`) and a CPU/GPU
//! evaluation benchmark (`--bench`).
//!
//! Geometry: a flat surface at z = 0 with normal +z, light entering at x_i = origin from the
//! direction w_i = (-sin theta, 0, cos theta), so negative distances lie on the side the light
//! comes from. Values are S_d in mm^-2 sr^-1 with the Fresnel factors excluded.

mod plot;
mod tabulate;

use anyhow::{Context, bail};
use glam::Vec3;
use lucent_engine::bssrdf::energy::Audit;
use lucent_engine::bssrdf::{self, MaterialRaw, montecarlo};
use lucent_formats::material::{Material, Medium, Resolved};
use lucent_formats::scene::BssrdfModel;
use plot::{Plot, Series, Style};
use std::path::PathBuf;
use std::time::Instant;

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
    /// Also draw both models' profiles (all three channels, log scale) to this PNG; with
    /// `--monte-carlo`, the binned comparison instead.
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
    #[arg(long, value_name = "PHOTONS")]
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
    #[arg(long, value_name = "PHOTONS")]
    pub energy: Option<u64>,
    /// Regenerate the tabulated model's table (docs/BSSRDF.md) into this file, with
    /// `--photons` photons per slice and `--seed`.
    #[arg(long, value_name = "OUT")]
    pub tabulate: Option<PathBuf>,
    /// Photons per slice of `--tabulate`.
    #[arg(long, default_value_t = 200_000, requires = "tabulate")]
    pub photons: u64,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(out) = &args.tabulate {
        return tabulate::run(out, args.photons, args.seed);
    }
    if let Some(photons) = args.energy {
        if photons < montecarlo::BATCHES {
            bail!(
                "--energy {photons} is too few photons (expected at least {})",
                montecarlo::BATCHES
            );
        }
        if args.material.is_none() && args.sigma_a.is_none() && args.sigma_s.is_none() {
            return energy_all_presets(photons, args.seed);
        }
        let (name, medium) = material(&args)?;
        return energy(&name, &medium, photons, args.seed);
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
        // Fail before minutes of Monte Carlo rather than after.
        let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
        if parent.is_some_and(|p| !p.is_dir()) {
            bail!(
                "--plot {}: the output folder does not exist",
                path.display()
            );
        }
    }
    let raw = MaterialRaw::new(&medium);
    if args.bench {
        return bench(&raw);
    }
    if let Some(photons) = args.monte_carlo {
        return monte_carlo(&args, &name, &medium, photons);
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
        let n = 801;
        let xs: Vec<f32> = (0..n)
            .map(|i| -extent + 2.0 * extent * i as f32 / (n - 1) as f32)
            .collect();
        let mut series = Vec::new();
        for (c, &color) in CHANNEL.iter().enumerate() {
            let curve =
                |f: &dyn Fn(f32) -> Vec3| xs.iter().map(|&x| (x as f64, f(x)[c] as f64)).collect();
            series.push(Series {
                color,
                style: Style::Solid,
                points: curve(&dd),
                errors: None,
            });
            series.push(Series {
                color,
                style: Style::Dashed,
                points: curve(&sd),
                errors: None,
            });
        }
        let title = format!("{name}: S_D, LIGHT AT {} DEG FROM THE LEFT", args.incidence);
        write_plot(
            path,
            &Plot {
                title: &title,
                x_label: "DISTANCE ALONG THE PLANE OF INCIDENCE (MM)",
                y_label: "S_D (MM^-2 SR^-1)",
                series,
                legend: vec![
                    ("DIRECTIONAL".into(), Style::Solid, [40, 40, 40]),
                    ("STANDARD".into(), Style::Dashed, [40, 40, 40]),
                ],
                log_y: true,
            },
        )?;
    }
    Ok(())
}

/// Photons per channel of the audit `lucent check` runs: enough for a standard error of about
/// 1 % of the exitant fraction, far below the 25 % it warns at.
pub const CHECK_PHOTONS: u64 = 2048;

/// How far a model may be off the simulation in any channel before `lucent check` warns.
pub const WARN_RELATIVE_ERROR: f64 = 0.25;

/// The model as a sentence names it.
fn model_label(model: BssrdfModel) -> String {
    match model {
        BssrdfModel::Directional | BssrdfModel::Standard => format!("{} dipole", model.name()),
        BssrdfModel::Tabulated => "tabulated model".into(),
    }
}

/// A warning when `model` returns more than 25 % more or less light than the photon
/// simulation of `medium` in any channel, naming the closest model a scene can choose (none
/// for a medium the tabulated model does not cover).
pub fn energy_warning(medium: &Medium, model: BssrdfModel) -> Option<String> {
    let audit = Audit::new(medium, CHECK_PHOTONS, 1);
    if audit.worst_error(model)? <= WARN_RELATIVE_ERROR {
        return None;
    }
    let ratio = audit.ratio(model)?;
    let closest = audit.closest();
    Some(format!(
        "the {} returns {:.2} / {:.2} / {:.2} times the light the photon simulation of this \
         medium returns (R / G / B, total diffuse reflectance at normal incidence), more than {:.0} % \
         off; the closest model is {} (worst channel {:+.0} %); see `lucent bssrdf --energy`",
        model_label(model),
        ratio[0],
        ratio[1],
        ratio[2],
        100.0 * WARN_RELATIVE_ERROR,
        closest.name(),
        100.0 * signed_worst(&audit, closest).unwrap_or(0.0)
    ))
}

/// The signed relative error of `model`'s worst channel (None where it does not cover the
/// medium).
fn signed_worst(audit: &Audit, model: BssrdfModel) -> Option<f64> {
    audit
        .ratio(model)?
        .iter()
        .map(|r| r - 1.0)
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
}

/// `digits` decimals, or `-` where the model does not cover the medium.
fn value_or_dash(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// The audit of one medium, one row per channel.
fn energy(name: &str, medium: &Medium, photons: u64, seed: u64) -> anyhow::Result<()> {
    let start = Instant::now();
    let audit = Audit::new(medium, photons, seed);
    println!(
        "### {name}: total diffuse reflectance at normal incidence, eta = {} ({photons} photons \
         per channel, seed {seed}, {:.1} s)",
        medium.eta,
        start.elapsed().as_secs_f64()
    );
    println!();
    println!(
        "| channel | directional | standard | tabulated | Monte Carlo | directional / MC | \
         standard / MC | tabulated / MC |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let ratios = BssrdfModel::ALL.map(|m| audit.ratio(m));
    for (c, label) in ["R", "G", "B"].iter().enumerate() {
        let (mc, err) = audit.monte_carlo[c];
        let fraction = |m: BssrdfModel| value_or_dash(audit.model(m).map(|v| v[c]), 4);
        let ratio = |k: usize| value_or_dash(ratios[k].map(|v| v[c]), 3);
        println!(
            "| {label} | {} | {} | {} | {mc:.4} +- {err:.4} | {} | {} | {} |",
            fraction(BssrdfModel::Directional),
            fraction(BssrdfModel::Standard),
            fraction(BssrdfModel::Tabulated),
            ratio(0),
            ratio(1),
            ratio(2)
        );
    }
    println!();
    let closest = audit.closest();
    println!(
        "closest model: {} (worst channel {:+.1} %)",
        closest.name(),
        100.0 * signed_worst(&audit, closest).unwrap_or(0.0)
    );
    Ok(())
}

/// The audit of every preset, one row each.
fn energy_all_presets(photons: u64, seed: u64) -> anyhow::Result<()> {
    let start = Instant::now();
    println!(
        "Total diffuse reflectance at normal incidence (R / G / B), {photons} photons per channel, \
         seed {seed}; ratios are model / Monte Carlo."
    );
    println!();
    println!(
        "| preset | eta | Monte Carlo | directional | ratio | standard | ratio | tabulated | ratio \
         | closest |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let rgb = |v: Option<[f64; 3]>, digits: usize| {
        v.map_or("-".into(), |v| {
            format!("{:.digits$} / {:.digits$} / {:.digits$}", v[0], v[1], v[2])
        })
    };
    for p in lucent_formats::material::PRESETS {
        let audit = Audit::new(&p.medium, photons, seed);
        let closest = audit.closest();
        let columns: Vec<String> = BssrdfModel::ALL
            .iter()
            .map(|&m| format!("{} | {}", rgb(audit.model(m), 3), rgb(audit.ratio(m), 2)))
            .collect();
        println!(
            "| {} | {} | {} | {} | {} ({:+.0} %) |",
            p.name,
            p.medium.eta,
            rgb(Some(audit.monte_carlo.map(|m| m.0)), 3),
            columns.join(" | "),
            closest.name(),
            100.0 * signed_worst(&audit, closest).unwrap_or(0.0)
        );
    }
    eprintln!("{:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}

/// Colours of the R, G, B channels in plots.
const CHANNEL: [[u8; 3]; 3] = [[200, 30, 30], [20, 140, 40], [30, 60, 210]];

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
                .resolve("explicit coefficients")
                .map_err(anyhow::Error::msg)?
            {
                Resolved::Translucent { medium, .. } => Ok(("custom".to_string(), medium)),
                Resolved::Opaque { .. } => unreachable!("coefficients always resolve to a medium"),
            }
        }
    }
}

fn write_plot(path: &std::path::Path, plot: &Plot) -> anyhow::Result<()> {
    let img = plot::render(plot);
    lucent_formats::image::write_png(path, &img)
        .with_context(|| format!("writing the plot {}", path.display()))?;
    eprintln!(
        "wrote {} (solid: directional, dashed: standard; red/green/blue: channels)",
        path.display()
    );
    Ok(())
}

fn monte_carlo(args: &Args, name: &str, medium: &Medium, photons: u64) -> anyhow::Result<()> {
    if photons < montecarlo::BATCHES {
        bail!(
            "--monte-carlo {photons} is too few photons (expected at least {})",
            montecarlo::BATCHES
        );
    }
    let bar = indicatif::ProgressBar::new(3);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} channels {elapsed}")
            .expect("a valid progress template")
            .progress_chars("=> "),
    );
    bar.set_message(format!("Monte Carlo, {photons} photons per channel"));
    let start = Instant::now();
    let cmp = montecarlo::compare(medium, args.incidence as f64, photons, args.seed, &|done| {
        bar.set_position(done as u64)
    })
    .map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    println!(
        "### {name}, {} deg incidence: {photons} photons per channel, seed {}, {seconds:.1} s",
        args.incidence, args.seed
    );
    println!();
    println!(
        "S_d in mm^-2 sr^-1 averaged over annular sectors of +-{} deg around +x (forward, away \
         from the light) and -x (backward); MC +- one standard error; dipole columns give the \
         relative error against MC.",
        montecarlo::SECTOR_DEG
    );
    println!();
    println!("| channel | r (mm) | r sigma_tr | side | MC | directional | standard |");
    println!("|---|---|---|---|---|---|---|");
    let label = ["R", "G", "B"];
    for ch in &cmp.channels {
        let str_ = medium.sigma_tr()[ch.channel] as f64;
        for (side, (mc, err), dd, sd) in [
            (
                "fwd",
                (&ch.mc.forward, &ch.mc.forward_err),
                &ch.directional[0],
                &ch.standard[0],
            ),
            (
                "bwd",
                (&ch.mc.backward, &ch.mc.backward_err),
                &ch.directional[1],
                &ch.standard[1],
            ),
        ] {
            for k in 0..mc.len() {
                let (r0, r1) = (ch.edges[k], ch.edges[k + 1]);
                println!(
                    "| {} | {:.2}-{:.2} | {:.2}-{:.2} | {side} | {:.4e} +- {:.1}% | {:+.1}% | {:+.1}% |",
                    label[ch.channel],
                    r0,
                    r1,
                    r0 * str_,
                    r1 * str_,
                    mc[k],
                    100.0 * err[k] / mc[k],
                    100.0 * (dd[k] / mc[k] - 1.0),
                    100.0 * (sd[k] / mc[k] - 1.0)
                );
            }
        }
    }
    println!();
    println!(
        "| channel | RMS rel. error directional | RMS rel. error standard | scattering events |"
    );
    println!("|---|---|---|---|");
    for ch in &cmp.channels {
        println!(
            "| {} | {:.4} | {:.4} | {} |",
            label[ch.channel], ch.rms_directional, ch.rms_standard, ch.mc.events
        );
    }
    println!(
        "| all | {:.4} | {:.4} | |",
        cmp.rms_directional, cmp.rms_standard
    );
    if let Some(path) = &args.plot {
        plot_comparison(path, name, args.incidence, &cmp)?;
    }
    Ok(())
}

/// Two figures of a Monte Carlo comparison: bin-averaged profiles (log scale) at `path`, and
/// the dipoles' relative errors against the simulation by distance in scattering ranges at
/// `<stem>_error.png`. Each side of the point of incidence is its own curve.
fn plot_comparison(
    path: &std::path::Path,
    name: &str,
    incidence: f32,
    cmp: &montecarlo::Comparison,
) -> anyhow::Result<()> {
    let mut profiles = Vec::new();
    let mut errors = Vec::new();
    for ch in &cmp.channels {
        let color = CHANNEL[ch.channel];
        // The first edge is RANGE_EDGES[0] / sigma_tr.
        let str_ = montecarlo::RANGE_EDGES[0] / ch.edges[0];
        let centres: Vec<f64> = ch.edges.windows(2).map(|e| 0.5 * (e[0] + e[1])).collect();
        for (side, sign) in [(0usize, 1.0), (1, -1.0)] {
            let mc = if side == 0 {
                &ch.mc.forward
            } else {
                &ch.mc.backward
            };
            let mc_err = if side == 0 {
                &ch.mc.forward_err
            } else {
                &ch.mc.backward_err
            };
            let at = |v: &[f64]| -> Vec<(f64, f64)> {
                centres.iter().zip(v).map(|(r, s)| (sign * r, *s)).collect()
            };
            profiles.push(Series {
                color,
                style: Style::Solid,
                points: at(&ch.directional[side]),
                errors: None,
            });
            profiles.push(Series {
                color,
                style: Style::Dashed,
                points: at(&ch.standard[side]),
                errors: None,
            });
            profiles.push(Series {
                color,
                style: Style::Markers,
                points: at(mc),
                errors: Some(mc_err.clone()),
            });
            let rel = |model: &[f64]| -> Vec<(f64, f64)> {
                centres
                    .iter()
                    .zip(model.iter().zip(mc))
                    .map(|(r, (m, t))| (sign * r * str_, 100.0 * (m / t - 1.0)))
                    .collect()
            };
            errors.push(Series {
                color,
                style: Style::Solid,
                points: rel(&ch.directional[side]),
                errors: None,
            });
            errors.push(Series {
                color,
                style: Style::Dashed,
                points: rel(&ch.standard[side]),
                errors: None,
            });
            // The simulation's own standard error, as a band around zero.
            let noise: Vec<(f64, f64)> = centres.iter().map(|r| (sign * r * str_, 0.0)).collect();
            let pct: Vec<f64> = mc_err.iter().zip(mc).map(|(e, t)| 100.0 * e / t).collect();
            errors.push(Series {
                color,
                style: Style::Markers,
                points: noise,
                errors: Some(pct),
            });
        }
    }
    let legend = |mc: &str| {
        vec![
            ("DIRECTIONAL".to_string(), Style::Solid, [40, 40, 40]),
            ("STANDARD".to_string(), Style::Dashed, [40, 40, 40]),
            (mc.to_string(), Style::Markers, [40, 40, 40]),
        ]
    };
    let title = format!("{name}: MONTE CARLO VS DIPOLES, {incidence} DEG FROM THE LEFT");
    write_plot(
        path,
        &Plot {
            title: &title,
            x_label: "BIN CENTRE ALONG THE PLANE OF INCIDENCE (MM)",
            y_label: "BIN-AVERAGED S_D (MM^-2 SR^-1)",
            series: profiles,
            legend: legend("MONTE CARLO"),
            log_y: true,
        },
    )?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let error_path = path.with_file_name(format!("{stem}_error.png"));
    let title = format!("{name}: DIPOLE ERROR VS MONTE CARLO, {incidence} DEG");
    write_plot(
        &error_path,
        &Plot {
            title: &title,
            x_label: "BIN CENTRE IN SCATTERING RANGES (R SIGMA_TR)",
            y_label: "RELATIVE ERROR (%)",
            series: errors,
            legend: legend("MC STD. ERROR"),
            log_y: false,
        },
    )
}

/// CPU (and GPU, when there is one) evaluations per second of both models on random pairs of
/// points within a few scattering ranges on a plane.
pub fn bench(raw: &MaterialRaw) -> anyhow::Result<()> {
    use crate::bench::speedup::{BARE_CASES, bare_cases, bare_rate};
    let n = BARE_CASES;
    let cases = bare_cases(raw, n);
    let n_ = Vec3::Z;
    let dd = |c: &(Vec3, Vec3)| bssrdf::sd_directional(raw, Vec3::ZERO, n_, c.1, c.0, n_);
    let sd = |c: &(Vec3, Vec3)| bssrdf::sd_standard(raw, Vec3::ZERO, c.0);
    let threads = rayon::current_num_threads();
    println!(
        "CPU: {n} evaluations per run, {threads} threads; build profile: {}",
        if cfg!(debug_assertions) {
            "dev (opt-level 1 for Lucent's crates)"
        } else {
            "release"
        }
    );
    for (label, f) in [
        (
            "directional",
            &dd as &(dyn Fn(&(Vec3, Vec3)) -> Vec3 + Sync),
        ),
        ("standard", &sd),
    ] {
        let (single, multi) = bare_rate(&cases, f);
        println!(
            "  {label:<12} {:>8.2} M evaluations/s (1 thread)  {:>8.2} M evaluations/s ({threads} threads)",
            single / 1e6,
            multi / 1e6
        );
    }
    match lucent_engine::gpu::context::GpuContext::new_headless() {
        Err(e) => println!("GPU: skipped ({e})"),
        Ok(ctx) => {
            use lucent_engine::gpu::twin::{
                EvalCaseRaw, GpuEvaluator, MODEL_DIRECTIONAL, MODEL_STANDARD,
            };
            println!("GPU: {}, {n} evaluations per dispatch", ctx.adapter_name());
            for (label, model) in [
                ("directional", MODEL_DIRECTIONAL),
                ("standard", MODEL_STANDARD),
            ] {
                let gpu_cases: Vec<EvalCaseRaw> = cases
                    .iter()
                    .map(|c| EvalCaseRaw {
                        xi: [0.0; 3],
                        material: 0,
                        ni: [0.0, 0.0, 1.0],
                        model,
                        wi: c.1.extend(0.0).to_array(),
                        xo: c.0.extend(0.0).to_array(),
                        no: [0.0, 0.0, 1.0, 0.0],
                    })
                    .collect();
                let ev = GpuEvaluator::new(&ctx, std::slice::from_ref(raw), &gpu_cases)?;
                ev.dispatch(&ctx, 1)?;
                let repeats = 8;
                let t = Instant::now();
                ev.dispatch(&ctx, repeats)?;
                let rate = (n as f64 * repeats as f64) / t.elapsed().as_secs_f64();
                println!(
                    "  {label:<12} {:>8.2} M evaluations/s (wall clock, {repeats} dispatches)",
                    rate / 1e6
                );
            }
        }
    }
    Ok(())
}
