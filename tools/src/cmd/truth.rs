//! `lucent truth`: renders a scene with the volumetric path tracer (`lucent_engine::truth`),
//! every translucent object a closed homogeneous medium with its full coefficients, and writes a
//! linear EXR whose metadata records how it was made: the physical truth that the models (and
//! `lucent reference`, which integrates them) are measured against (docs/TRUTH.md).

use super::reference::{check_outputs, progress_bar, write_outputs};
use anyhow::{Context, bail};
use lucent_engine::truth::{self, TruthOptions};
use lucent_engine::world::Scene;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The scene file (RON).
    pub scene: PathBuf,
    /// Output EXR (linear radiance; metadata keys lucent.renderer, lucent.spp, lucent.seed,
    /// lucent.seconds, lucent.scattering_events, lucent.scene).
    #[arg(short, long, value_name = "EXR")]
    pub out: PathBuf,
    /// Camera samples per pixel (each traces one path per colour channel); error falls as
    /// 1/sqrt(spp).
    #[arg(long, default_value_t = 64)]
    pub spp: u32,
    /// Seed of the random numbers [default: the scene's settings.seed].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Image size as WIDTHxHEIGHT [default: the scene's settings.size].
    #[arg(long, value_name = "WxH", value_parser = super::parse_size)]
    pub size: Option<(u32, u32)>,
    /// Also write the image tone mapped with the scene's exposure and tone curve (PNG).
    #[arg(long, value_name = "PNG")]
    pub png: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if args.spp == 0 {
        bail!("--spp 0: at least one sample per pixel is needed");
    }
    check_outputs(&args.out, args.png.as_deref(), &args.scene)?;
    let mut scene =
        Scene::load(&args.scene).with_context(|| format!("loading {}", args.scene.display()))?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(size) = args.size {
        scene.settings.size = size;
    }
    let opts = TruthOptions {
        spp: args.spp,
        seed: args.seed.unwrap_or(scene.settings.seed),
    };
    let frame = lucent_engine::extract::extract(&scene);
    let (w, h) = frame.settings.size;
    println!(
        "{}: {w}x{h}, {} spp (one path per channel each), seed {}, {} objects, {} lights, {} threads",
        args.scene.display(),
        opts.spp,
        opts.seed,
        frame.objects.len(),
        frame.lights.len(),
        rayon::current_num_threads()
    );
    let bar = progress_bar(u64::from(w) * u64::from(h));
    let result = truth::render(&frame, &scene.assets, &opts, &|done, _| {
        bar.set_position(done)
    });
    bar.finish_and_clear();
    let (image, stats) = result.map_err(|e| anyhow::anyhow!("{}: {e}", args.scene.display()))?;
    println!(
        "{:.1} s: {} scattering events, {:.3} M events/s",
        stats.seconds,
        stats.events,
        stats.events as f64 / stats.seconds.max(1e-9) * 1e-6
    );
    write_outputs(
        image,
        &args.scene,
        &frame.settings,
        &args.out,
        args.png.as_deref(),
    )
}
