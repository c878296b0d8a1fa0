//! `lucent reference`: renders a scene offline on the CPU with the reference renderer (exact
//! visibility, the BSSRDF integrated over each object's whole surface) and writes a linear EXR
//! whose metadata records how it was made, as the truth that real-time images are measured against.

use anyhow::{Context, bail};
use indicatif::ProgressStyle;
use lucent_engine::reference::{self, ReferenceOptions};
use lucent_engine::world::Scene;
use lucent_formats::atomic::{self, Kind};
use lucent_formats::scene::BssrdfModel;
use std::path::PathBuf;

/// Most samples per pixel: a million already takes days on a desktop CPU.
const MAX_SPP: u32 = 1 << 20;

#[derive(clap::Args)]
pub struct Args {
    /// The scene file (RON).
    pub scene: PathBuf,
    /// Output EXR (linear radiance; metadata keys lucent.spp, lucent.seed, lucent.seconds, ...).
    #[arg(
        short = 'o',
        long = "out",
        visible_alias = "output",
        value_name = "EXR"
    )]
    pub out: PathBuf,
    /// Camera samples per pixel (each takes one subsurface sample); error falls as 1/sqrt(spp).
    #[arg(long, default_value_t = 64)]
    pub spp: u32,
    /// Seed of the random numbers [default: the scene's settings.seed].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Image size as WIDTHxHEIGHT [default: the scene's settings.size].
    #[arg(long, value_name = "WxH", value_parser = super::parse_size)]
    pub size: Option<(u32, u32)>,
    /// BSSRDF model: `directional` or `standard` [default: the scene's settings.model].
    #[arg(long, value_parser = super::parse_model)]
    pub model: Option<BssrdfModel>,
    /// Also write the image tone mapped with the scene's exposure and tone curve (PNG).
    #[arg(long, value_name = "PNG")]
    pub png: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if args.spp == 0 || args.spp > MAX_SPP {
        bail!(
            "--spp {}: expected 1 to {MAX_SPP} samples per pixel",
            args.spp
        );
    }
    let mut scene =
        Scene::load(&args.scene).with_context(|| format!("loading {}", args.scene.display()))?;
    let inputs = scene.file.inputs();
    atomic::check_output(&args.out, &[Kind::Exr], &inputs)?;
    if let Some(p) = &args.png {
        atomic::check_output(p, &[Kind::Png], &inputs)?;
        atomic::check_distinct(&[&args.out, p])?;
    }
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(size) = args.size {
        scene.settings.size = size;
    }
    if let Some(model) = args.model {
        scene.settings.model = model;
    }
    let opts = ReferenceOptions {
        spp: args.spp,
        seed: args.seed.unwrap_or(scene.settings.seed),
    };
    let frame = lucent_engine::extract::extract(&scene);
    let (w, h) = frame.settings.size;
    let triangles: usize = frame
        .objects
        .iter()
        .map(|o| scene.assets.meshes[o.mesh.0].indices.len())
        .sum();
    println!(
        "{}: {w}x{h}, {} spp, seed {}, {:?} dipole, {} objects ({triangles} triangles), {} lights, {} threads",
        args.scene.display(),
        opts.spp,
        opts.seed,
        frame.settings.model,
        frame.objects.len(),
        frame.lights.len(),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    let bar = super::progress_bar(u64::from(w) * u64::from(h));
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{bar:40}] {percent:>3}% {elapsed_precise} elapsed, {eta_precise} left",
        )
        .expect("the progress template is valid")
        .progress_chars("=> "),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    let (mut image, stats) =
        reference::render_with_stats(&frame, &scene.assets, &opts, &|done, _| {
            bar.set_position(done)
        });
    bar.finish_and_clear();
    image
        .metadata
        .push(("lucent.scene".into(), args.scene.display().to_string()));
    lucent_formats::image::write_exr(&args.out, &image)
        .with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} in {:.1} s: {} BSSRDF evaluations, {:.3} M evaluations/s",
        args.out.display(),
        stats.seconds,
        stats.bssrdf_evaluations,
        stats.bssrdf_evaluations_per_second() * 1e-6
    );
    if let Some(p) = &args.png {
        let ldr = lucent_engine::tonemap::tonemap_image(
            &image,
            frame.settings.exposure,
            frame.settings.tone_map,
        );
        lucent_formats::image::write_png(p, &ldr)
            .with_context(|| format!("writing {}", p.display()))?;
        println!("wrote {}", p.display());
    }
    Ok(())
}
