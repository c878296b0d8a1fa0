//! `lucent bench`: the thesis's benchmark tables (frame time by N, W_s and K for three model
//! sizes, split by pass), GPU memory by category against the thesis's formula, BSSRDF throughput,
//! scaling fits and the speed-up over the CPU reference at equal quality. Markdown to stdout,
//! optionally CSV, JSON and a chart of the pass split (PNG or SVG).

use crate::bench::measure::{self, Frames, Measurement, Model, Setup, Sweep};
use crate::bench::report::{self, Results};
use crate::bench::{motion, noise, plot, scaling, speedup};
use anyhow::{Context, bail};
use clap::ValueEnum;
use indicatif::ProgressStyle;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::world::Scene;
use lucent_formats::atomic::{self, Kind};
use lucent_formats::scene::BssrdfModel;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Preset {
    /// A reduced grid (small maps and image, few frames, the 10^6 model in the N table only)
    /// that finishes within minutes on a CPU-only machine (lavapipe); not comparable with the
    /// thesis's absolute figures.
    Quick,
    /// The thesis's full grid: three models, N in {1, 10, 50, 100}, W_s in {256, 512, 1024},
    /// K in {4, 8, 16, 32}, 512x512 image; for a real GPU. `seed` names it too.
    #[value(alias = "seed")]
    Thesis,
}

#[derive(clap::Args)]
pub struct Args {
    /// Which grid to run.
    #[arg(long, value_enum, default_value_t = Preset::Quick)]
    pub preset: Preset,
    /// The content folder (scenes and meshes).
    #[arg(long, default_value = "content")]
    pub content: PathBuf,
    /// Also write one CSV row per measurement.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Also write everything as JSON.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Also draw the pass split of the first (full) frames of the N table as a stacked bar
    /// chart (PNG, or SVG for a name ending in .svg).
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Steady-state frames measured per setting (default: the preset's).
    #[arg(long)]
    pub frames: Option<u32>,
    /// Leave out the speed-up against the CPU reference renderer (its slowest part).
    #[arg(long)]
    pub skip_speedup: bool,
    /// Leave out the frame-time tables (memory, throughput of the reference and the speed-up
    /// only).
    #[arg(long)]
    pub skip_tables: bool,
    /// Leave out the noise at equal N (one-frame seed-to-seed noise and frames to FLIP 0.02 on
    /// three content scenes).
    #[arg(long)]
    pub skip_noise: bool,
    /// Leave out the scaling table (1, 4, 16 and 64 translucent objects: map memory, frame
    /// time and FLIP against the reference).
    #[arg(long)]
    pub skip_scaling: bool,
    /// Leave out the motion table (a light orbiting and an object sliding at three speeds:
    /// FLIP against the converged state and frame time, restarting against reusing the
    /// history).
    #[arg(long)]
    pub skip_motion: bool,
    /// BSSRDF model of every table (frame time, memory, speed-up and noise): `directional`,
    /// `standard` or `tabulated` (default: the scenes' own: the directional dipole in the
    /// thesis scenes).
    #[arg(long, value_parser = super::parse_model)]
    pub model: Option<BssrdfModel>,
}

/// The motion table's settings (both presets, for the same reason as [`NOISE`]).
const MOTION: motion::Plan = motion::Plan {
    size: (128, 128),
    samples: 8,
    radiance_size: 256,
    light_size: 512,
    still_frames: 8,
    moving_frames: 12,
    compare_every: 4,
    converged_frames: 32,
};

/// What one preset runs.
struct Grid {
    /// Models of the N table, and of the W_s and K tables.
    models_n: Vec<Model>,
    models_ws_k: Vec<Model>,
    size: (u32, u32),
    wl: u32,
    /// N sweep at (K, W_s); W_s sweep at (N, K); K sweep at (N, W_s).
    n_values: Vec<u32>,
    ws_values: Vec<u32>,
    k_values: Vec<u32>,
    n_fixed: u32,
    k_fixed: u32,
    ws_fixed: u32,
    frames: Frames,
    speedup_setup: Setup,
    speedup: speedup::Plan,
    noise: noise::Plan,
    scaling: scaling::Plan,
    motion: motion::Plan,
}

const MODELS: [Model; 3] = [
    Model {
        class: "10^4",
        mesh: "dragon_11k.obj",
    },
    Model {
        class: "10^5",
        mesh: "dragon_202k.obj",
    },
    Model {
        class: "10^6",
        mesh: "dragon_871k.obj",
    },
];

/// The noise measurement's settings (both presets: small enough for a CPU driver, so the
/// figures of every machine compare); the thesis preset converges further.
const NOISE: noise::Plan = noise::Plan {
    size: (128, 128),
    samples: 32,
    radiance_size: 256,
    light_size: 512,
    converged_frames: 64,
    max_frames: 32,
    flip_target: 0.02,
};

fn grid(preset: Preset) -> Grid {
    match preset {
        Preset::Thesis => Grid {
            models_n: MODELS.to_vec(),
            models_ws_k: MODELS.to_vec(),
            size: (512, 512),
            wl: 512,
            n_values: vec![1, 10, 50, 100],
            ws_values: vec![256, 512, 1024],
            k_values: vec![4, 8, 16, 32],
            n_fixed: 50,
            k_fixed: 16,
            ws_fixed: 512,
            frames: Frames {
                warmup: 3,
                measured: 10,
            },
            speedup_setup: Setup {
                n: 32,
                ws: 512,
                k: 16,
                wl: 512,
                size: (256, 256),
            },
            speedup: speedup::Plan {
                frames: 256,
                truth_spp: 4096,
                max_spp: 1024,
            },
            noise: noise::Plan {
                converged_frames: 512,
                max_frames: 256,
                ..NOISE
            },
            motion: motion::Plan {
                converged_frames: 256,
                ..MOTION
            },
            scaling: scaling::Plan {
                size: (512, 512),
                samples: 32,
                frames: 8,
                reference_spp: 1024,
            },
        },
        Preset::Quick => Grid {
            // The 10^6 model costs seconds per first frame on lavapipe: N table only.
            models_n: MODELS.to_vec(),
            models_ws_k: MODELS[..2].to_vec(),
            size: (128, 128),
            wl: 256,
            n_values: vec![1, 10, 50, 100],
            ws_values: vec![64, 128, 256],
            k_values: vec![4, 8, 16, 32],
            n_fixed: 50,
            k_fixed: 8,
            ws_fixed: 128,
            frames: Frames {
                warmup: 2,
                measured: 5,
            },
            speedup_setup: Setup {
                n: 32,
                ws: 256,
                k: 16,
                wl: 256,
                size: (256, 256),
            },
            // The real-time error levels off within a few frames; the truth has 4x the
            // largest reference spp so that its own noise stays below the errors measured.
            speedup: speedup::Plan {
                frames: 16,
                truth_spp: 2048,
                max_spp: 512,
            },
            noise: NOISE,
            motion: MOTION,
            scaling: scaling::Plan {
                size: (128, 128),
                samples: 32,
                frames: 8,
                reference_spp: 1024,
            },
        },
    }
}

/// Refuses a report path before any work: a name without the extension `ext`, or one the
/// output rule of `lucent_formats::atomic` refuses (a missing folder, a symbolic link, a
/// folder, a file of another kind). `flag` names the option in the message.
fn check_output(path: &Path, ext: &str, flag: &str) -> anyhow::Result<()> {
    let ok = path
        .extension()
        .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case(ext));
    if !ok {
        bail!("{flag} {}: expected a .{ext} file name", path.display());
    }
    atomic::check_output(path, &[Kind::Text], &[])
        .with_context(|| format!("{flag} {}", path.display()))?;
    Ok(())
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(p) = &args.csv {
        check_output(p, "csv", "--csv")?;
    }
    if let Some(p) = &args.json {
        check_output(p, "json", "--json")?;
    }
    if let Some(p) = &args.plot {
        crate::chart::check_path(p, "--plot")?;
    }
    if args.frames == Some(0) {
        bail!("--frames 0: at least one steady-state frame is measured");
    }
    if !args.content.join("scenes").is_dir() {
        bail!(
            "content folder {} has no scenes/ (run from the repository root or pass --content)",
            args.content.display()
        );
    }
    let mut g = grid(args.preset);
    if let Some(f) = args.frames {
        g.frames.measured = f;
    }
    let start = Instant::now();
    let ctx = GpuContext::new_headless()?;
    let preset = match args.preset {
        Preset::Quick => "quick",
        Preset::Thesis => "thesis",
    };

    // Every (sweep, model, setup), N table first as in the thesis.
    let mut jobs: Vec<(Sweep, Model, Setup)> = Vec::new();
    let setup = |n, ws, k| Setup {
        n,
        ws,
        k,
        wl: g.wl,
        size: g.size,
    };
    let sweeps = if args.skip_tables {
        Vec::new()
    } else {
        vec![Sweep::N, Sweep::Ws, Sweep::K]
    };
    for sweep in sweeps {
        let models = if sweep == Sweep::N {
            &g.models_n
        } else {
            &g.models_ws_k
        };
        for model in models {
            let values = match sweep {
                Sweep::N => &g.n_values,
                Sweep::Ws => &g.ws_values,
                Sweep::K => &g.k_values,
            };
            for &v in values {
                let s = match sweep {
                    Sweep::N => setup(v, g.ws_fixed, g.k_fixed),
                    Sweep::Ws => setup(g.n_fixed, v, g.k_fixed),
                    Sweep::K => setup(g.n_fixed, g.ws_fixed, v),
                };
                jobs.push((sweep, *model, s));
            }
        }
    }
    let noise_jobs = if args.skip_noise {
        0
    } else {
        noise::SCENES.len()
    };
    let scaling_jobs = if args.skip_scaling {
        0
    } else {
        scaling::COUNTS.len()
    };
    let bar = super::progress_bar(
        jobs.len() as u64
            + 1
            + u64::from(!args.skip_speedup)
            + noise_jobs as u64
            + scaling_jobs as u64
            + u64::from(!args.skip_motion),
    );
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ({elapsed})")
            .expect("the progress template is valid")
            .progress_chars("=> "),
    );
    let mut measurements: Vec<Measurement> = Vec::new();
    // The driver compiles its pipelines on first use (seconds on lavapipe): one throwaway
    // measurement keeps that out of the first setting's figures.
    let mut warm = jobs.is_empty();
    // Scenes are loaded once per model and material (the 10^6 mesh takes seconds to read).
    let mut loaded: Option<((&'static str, &'static str), Scene)> = None;
    for (sweep, model, s) in jobs {
        let key = (model.mesh, sweep.material());
        if loaded.as_ref().is_none_or(|(k, _)| *k != key) {
            bar.set_message(format!("loading {}", model.mesh));
            let scene = measure::load_scene(&args.content, &model, sweep.material())?;
            loaded = Some((key, scene));
        }
        let scene = &mut loaded.as_mut().expect("the scene was just loaded").1;
        bar.set_message(format!(
            "{} {}, N = {}, K = {}, W_s = {}",
            model.class,
            sweep.material(),
            s.n,
            s.k,
            s.ws
        ));
        s.overrides(args.model).apply(scene)?;
        if !warm {
            measure::measure(&ctx, scene, sweep, &model, s, g.frames)?;
            warm = true;
        }
        let m = measure::measure(&ctx, scene, sweep, &model, s, g.frames).with_context(|| {
            format!(
                "measuring {} with N = {}, K = {}, W_s = {}",
                model.mesh, s.n, s.k, s.ws
            )
        })?;
        measurements.push(m);
        bar.inc(1);
    }
    drop(loaded);

    bar.set_message("memory at K = 16, W_s = W_l = 512");
    let mem_setup = Setup {
        n: 1,
        ws: 512,
        k: 16,
        wl: 512,
        size: g.size,
    };
    let mut scene = measure::load_scene(&args.content, &MODELS[0], "ketchup")?;
    mem_setup.overrides(args.model).apply(&mut scene)?;
    let memory = measure::memory_of(&ctx, &scene)?;
    bar.inc(1);

    let speedup = if args.skip_speedup {
        None
    } else {
        let path = args.content.join("scenes").join("bunny_potato.ron");
        let mut scene =
            Scene::load(&path).with_context(|| format!("loading {}", path.display()))?;
        g.speedup_setup.overrides(args.model).apply(&mut scene)?;
        let sp = speedup::run(&ctx, &scene, &g.speedup, &|stage| {
            bar.set_message(format!("speed-up: {stage}"))
        })?;
        bar.inc(1);
        Some((g.speedup_setup, sp))
    };
    let mut noise_rows = Vec::new();
    for name in &noise::SCENES[..noise_jobs] {
        bar.set_message(format!("noise at equal N: {name}"));
        noise_rows.push(noise::measure(
            &ctx,
            &args.content,
            name,
            &g.noise,
            args.model,
        )?);
        bar.inc(1);
    }
    let mut scaling_rows = Vec::new();
    for &count in &scaling::COUNTS[..scaling_jobs] {
        let row = scaling::measure(&ctx, &args.content, count, &g.scaling, &|stage| {
            bar.set_message(format!("scaling, {count} objects: {stage}"))
        })
        .with_context(|| format!("the scaling table's {count} objects"))?;
        scaling_rows.push(row);
        bar.inc(1);
    }
    let motion_rows = if args.skip_motion {
        Vec::new()
    } else {
        let rows = motion::measure(&ctx, &args.content, &g.motion, &|stage| {
            bar.set_message(format!("motion, {stage}"))
        })
        .context("the motion table")?;
        bar.inc(1);
        rows
    };
    bar.finish_and_clear();

    let results = Results {
        preset: match args.model {
            Some(model) => format!("{preset} --model {}", model.name()),
            None => preset.into(),
        },
        adapter: ctx.adapter_name(),
        timestamps: ctx.has_timestamps(),
        release: !cfg!(debug_assertions),
        warmup: g.frames.warmup,
        measurements,
        memory: Some((mem_setup, memory)),
        speedup,
        seconds: start.elapsed().as_secs_f64(),
    };
    print!("{}", report::markdown(&results));
    if !noise_rows.is_empty() {
        print!("{}", noise::markdown(&g.noise, &noise_rows));
    }
    if !scaling_rows.is_empty() {
        print!("{}", scaling::markdown(&g.scaling, &scaling_rows));
    }
    if !motion_rows.is_empty() {
        print!("{}", motion::markdown(&g.motion, &motion_rows));
    }
    isolated_evaluations()?;
    let text = Kind::Text;
    if let Some(p) = &args.csv {
        atomic::write_bytes(p, text, report::csv(&results)?.as_bytes())?;
        eprintln!("wrote {}", p.display());
    }
    if let Some(p) = &args.json {
        atomic::write_bytes(p, text, report::json(&results)?.as_bytes())?;
        eprintln!("wrote {}", p.display());
    }
    if let Some(p) = &args.plot {
        let chart = plot::pass_split(&results.measurements, &results.adapter);
        crate::chart::write(p, &chart)?;
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// Appends the bare S_d benchmark (what `lucent bssrdf potato --bench` prints: evaluations per
/// second of both dipoles on the CPU and the GPU, without texture reads) to the report.
fn isolated_evaluations() -> anyhow::Result<()> {
    let potato = lucent_formats::material::preset("potato").context("the potato preset")?;
    println!("\n## Isolated S_d evaluations (`lucent bssrdf potato --bench`)\n\n```");
    crate::cmd::bssrdf::bench::run(&lucent_engine::bssrdf::MaterialRaw::new(&potato.medium))?;
    println!("```");
    Ok(())
}
