//! `lucent truth`: renders a scene with the volumetric path tracer (`lucent_engine::truth`),
//! every translucent object a closed homogeneous medium with its full coefficients, and writes a
//! linear EXR whose metadata records how it was made: the physical truth that the models (and
//! `lucent reference`, which integrates them) are measured against (docs/TRUTH.md).

use super::reference::{OfflineArgs, check_spp, progress_bar, write_outputs};
use anyhow::bail;
use lucent_engine::extract::{FrameData, ObjectKind};
use lucent_engine::reference::{self, ReferenceOptions};
use lucent_engine::systems::Overrides;
use lucent_engine::truth::{self, TruthOptions, compare};
use lucent_engine::world::Scene;
use lucent_formats::image::HdrImage;
use lucent_formats::scene::BssrdfModel;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub offline: OfflineArgs,
    /// Then render the same frame with the reference renderer (`lucent reference`) for each
    /// model (both dipoles and the tabulated model) at this many samples per pixel, and print
    /// each model's mean ratio to the truth per channel and its block error (the table of
    /// docs/TRUTH.md).
    #[arg(long, value_name = "SPP")]
    pub compare: Option<u32>,
    /// With --compare: also write the reference renders as `<DIR>/<model>.exr`.
    #[arg(long, value_name = "DIR", requires = "compare")]
    pub compare_out: Option<PathBuf>,
    /// With --compare: read the truth from the existing `--out` EXR (a `lucent truth` render
    /// of the same size) instead of rendering it again.
    #[arg(long, requires = "compare")]
    pub reuse: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(spp) = args.compare {
        check_spp("--compare", spp)?;
    }
    if let Some(dir) = &args.compare_out
        && !dir.is_dir()
    {
        bail!("--compare-out {}: the folder does not exist", dir.display());
    }
    let scene = args.offline.load(Overrides::default())?;
    let opts = TruthOptions {
        spp: args.offline.spp,
        seed: scene.settings.seed,
    };
    let frame = lucent_engine::extract::extract(&scene);
    for o in &frame.objects {
        let textured = match &o.kind {
            ObjectKind::Translucent { material, .. } => material.texture.is_some(),
            ObjectKind::Opaque(op) => op.texture.is_some(),
        };
        if textured {
            eprintln!(
                "warning: object \"{}\": texture ignored (the path tracer renders each object in one colour: an opaque one's albedo, a translucent one's medium, that of the texture's mean)",
                o.name
            );
        }
    }
    let (w, h) = frame.settings.size;
    info!(
        "{}: {w}x{h}, {} spp (one path per channel each), seed {}, {} objects, {} lights, {} threads",
        args.offline.scene.display(),
        opts.spp,
        opts.seed,
        frame.objects.len(),
        frame.lights.len(),
        rayon::current_num_threads()
    );
    let image = if args.reuse {
        reused_truth(&args, &frame)?
    } else {
        let bar = progress_bar(u64::from(w) * u64::from(h));
        let result = truth::render(&frame, &scene.assets, &opts, &|done, _| {
            bar.set_position(done)
        });
        bar.finish_and_clear();
        let (image, stats) =
            result.map_err(|e| anyhow::anyhow!("{}: {e}", args.offline.scene.display()))?;
        info!(
            "{:.1} s: {} scattering events, {:.3} M events/s",
            stats.seconds,
            stats.events,
            stats.events as f64 / stats.seconds.max(1e-9) * 1e-6
        );
        args.offline.write(image.clone(), &frame.settings)?;
        image
    };
    if let Some(spp) = args.compare {
        compare(&args, &frame, &scene, &image, spp)?;
    }
    Ok(())
}

/// The truth image `--reuse` reads: the `--out` EXR, which must be a truth render of the frame's
/// size.
fn reused_truth(args: &Args, frame: &FrameData) -> anyhow::Result<HdrImage> {
    let path = &args.offline.out;
    let image = lucent_formats::image::read_exr(path)?;
    let renderer = image
        .metadata
        .iter()
        .find(|(k, _)| k == "lucent.renderer")
        .map(|(_, v)| v.as_str());
    if renderer != Some("cpu-truth") {
        bail!(
            "--reuse: {} is not a `lucent truth` render (lucent.renderer = {})",
            path.display(),
            renderer.unwrap_or("missing")
        );
    }
    let (w, h) = frame.settings.size;
    if (image.width, image.height) != (w as usize, h as usize) {
        bail!(
            "--reuse: {} is {}x{}, the frame {w}x{h}",
            path.display(),
            image.width,
            image.height
        );
    }
    Ok(image)
}

/// Renders the frame with the reference renderer for each model and prints how far each is
/// from the truth `image` (a row saying why for a model that cannot render the scene).
fn compare(
    args: &Args,
    frame: &FrameData,
    scene: &Scene,
    image: &HdrImage,
    spp: u32,
) -> anyhow::Result<()> {
    println!("| model | mean ratio R / G / B | block error |");
    println!("|---|---|---|");
    for model in BssrdfModel::ALL {
        let label = model.name();
        if let Err(e) = scene.check_model(model) {
            println!("| {label} | - | - ({e}) |");
            continue;
        }
        let mut settings = frame.settings.clone();
        settings.model = Some(model);
        let frame = FrameData {
            settings,
            ..frame.clone()
        };
        let opts = ReferenceOptions {
            spp,
            seed: frame.settings.seed,
        };
        let (w, h) = frame.settings.size;
        let bar = progress_bar(u64::from(w) * u64::from(h));
        let render = reference::render(&frame, &scene.assets, &opts, &|done, _| {
            bar.set_position(done)
        });
        bar.finish_and_clear();
        let ratio = compare::mean_ratio(&render, image)?;
        let block = compare::block_error(&render, image)?;
        println!(
            "| {label} | {:.3} / {:.3} / {:.3} | {} |",
            ratio[0],
            ratio[1],
            ratio[2],
            block.map_or("-".into(), |b| format!("{b:.3}"))
        );
        if let Some(dir) = &args.compare_out {
            let path = dir.join(format!("{label}.exr"));
            write_outputs(render, &args.offline.scene, &frame.settings, &path, None)?;
        }
    }
    Ok(())
}
