//! `lucent reference`: renders a scene offline on the CPU with the reference renderer (exact
//! visibility, the BSSRDF integrated over each object's whole surface) and writes a linear EXR
//! whose metadata records how it was made, as the truth that real-time images are measured against.
//! Its options, output checks, progress bar and writing are shared with `lucent truth`
//! ([`OfflineArgs`]).

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use lucent_engine::reference::{self, ReferenceOptions};
use lucent_engine::systems::Overrides;
use lucent_engine::world::Scene;
use lucent_formats::atomic::{self, Kind};
use lucent_formats::image::HdrImage;
use lucent_formats::scene::{BssrdfModel, Settings};
use std::path::{Path, PathBuf};

/// The options of the offline renderers (`reference` and `truth`).
#[derive(clap::Args)]
pub struct OfflineArgs {
    /// The scene file (RON).
    pub scene: PathBuf,
    /// Output EXR (linear radiance; metadata keys lucent.renderer, lucent.spp, lucent.seed,
    /// lucent.seconds, ...).
    #[arg(
        short = 'o',
        long = "out",
        visible_alias = "output",
        value_name = "EXR"
    )]
    pub out: PathBuf,
    /// Camera samples per pixel; error falls as 1/sqrt(spp).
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

impl OfflineArgs {
    /// Checks `--spp`, loads the scene, checks the outputs before a long render (kinds, folders,
    /// never one of the scene's own files), prints the scene's warnings and applies `--size`,
    /// `--seed` and the command's own `overrides`.
    pub fn load(&self, overrides: Overrides) -> anyhow::Result<Scene> {
        check_spp("--spp", self.spp)?;
        let mut scene = Scene::load(&self.scene)
            .with_context(|| format!("loading {}", self.scene.display()))?;
        let inputs = scene.file.inputs();
        atomic::check_output(&self.out, &[Kind::Exr], &inputs)?;
        if let Some(p) = &self.png {
            atomic::check_output(p, &[Kind::Png], &inputs)?;
            atomic::check_distinct(&[&self.out, p])?;
        }
        for w in &scene.warnings {
            eprintln!("warning: {w}");
        }
        let overrides = Overrides {
            size: self.size,
            seed: self.seed,
            ..overrides
        };
        overrides.apply(&mut scene)?;
        Ok(scene)
    }

    /// Writes the rendered image to `--out` (and tone mapped to `--png`).
    pub fn write(&self, image: HdrImage, settings: &Settings) -> anyhow::Result<()> {
        write_outputs(image, &self.scene, settings, &self.out, self.png.as_deref())
    }
}

/// `--spp` (or another samples-per-pixel option named `flag`): 1 to
/// [`lucent_formats::limits::MAX_SPP`].
pub fn check_spp(flag: &str, spp: u32) -> anyhow::Result<()> {
    lucent_formats::limits::check_spp(spp).map_err(|e| anyhow::anyhow!("{flag} {spp}: {e}"))
}

/// A progress bar over `total` pixels with the time elapsed and left (hidden with --quiet).
pub fn progress_bar(total: u64) -> ProgressBar {
    let bar = super::progress_bar(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{bar:40}] {percent:>3}% {elapsed_precise} elapsed, {eta_precise} left",
        )
        .expect("the progress template is valid")
        .progress_chars("=> "),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// Writes `image` (with the scene's path in its metadata) to `out`, and tone mapped with the
/// frame's exposure and tone curve to `png` if asked.
pub fn write_outputs(
    mut image: HdrImage,
    scene: &Path,
    settings: &Settings,
    out: &Path,
    png: Option<&Path>,
) -> anyhow::Result<()> {
    image
        .metadata
        .push(("lucent.scene".into(), scene.display().to_string()));
    lucent_formats::image::write_exr(out, &image)
        .with_context(|| format!("writing {}", out.display()))?;
    info!("wrote {}", out.display());
    if let Some(p) = png {
        let ldr =
            lucent_engine::tonemap::tonemap_image(&image, settings.exposure, settings.tone_map);
        lucent_formats::image::write_png(p, &ldr)
            .with_context(|| format!("writing {}", p.display()))?;
        info!("wrote {}", p.display());
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub offline: OfflineArgs,
    /// BSSRDF model: `directional`, `standard` or `tabulated` [default: the scene's
    /// settings.model].
    #[arg(long, value_parser = super::parse_model)]
    pub model: Option<BssrdfModel>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let scene = args.offline.load(Overrides {
        model: args.model,
        ..Default::default()
    })?;
    let opts = ReferenceOptions {
        spp: args.offline.spp,
        seed: scene.settings.seed,
    };
    let frame = lucent_engine::extract::extract(&scene);
    let (w, h) = frame.settings.size;
    let triangles: usize = frame
        .objects
        .iter()
        .map(|o| scene.assets.meshes[o.mesh.0].indices.len())
        .sum();
    info!(
        "{}: {w}x{h}, {} spp, seed {}, model {}, {} objects ({triangles} triangles), {} lights, {} threads",
        args.offline.scene.display(),
        opts.spp,
        opts.seed,
        frame.settings.model().name(),
        frame.objects.len(),
        frame.lights.len(),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    let bar = progress_bar(u64::from(w) * u64::from(h));
    let (image, stats) = reference::render_with_stats(&frame, &scene.assets, &opts, &|done, _| {
        bar.set_position(done)
    });
    bar.finish_and_clear();
    info!(
        "{:.1} s: {} BSSRDF evaluations, {:.3} M evaluations/s",
        stats.seconds,
        stats.bssrdf_evaluations,
        stats.bssrdf_evaluations_per_second() * 1e-6
    );
    args.offline.write(image, &frame.settings)
}
