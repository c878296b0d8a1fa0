//! `lucent reference`: renders a scene offline on the CPU with the reference renderer (exact
//! visibility, the BSSRDF integrated over each object's whole surface) and writes a linear EXR
//! whose metadata records how it was made, as the truth that real-time images are measured against.

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use lucent_engine::reference::{self, ReferenceOptions};
use lucent_engine::world::Scene;
use lucent_formats::scene::BssrdfModel;
use std::path::{Path, PathBuf};

/// The options of the offline renderers (`reference` and `truth`).
#[derive(clap::Args)]
pub struct OfflineArgs {
    /// The scene file (RON).
    pub scene: PathBuf,
    /// Output EXR (linear radiance; metadata keys lucent.renderer, lucent.spp, lucent.seed,
    /// lucent.seconds, ...).
    #[arg(short, long, value_name = "EXR")]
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
    /// Checks the options and the outputs before a long render, loads the scene (printing its
    /// warnings) and applies `--size`.
    pub fn load(&self) -> anyhow::Result<Scene> {
        if self.spp == 0 {
            bail!("--spp 0: at least one sample per pixel is needed");
        }
        check_outputs(&self.out, self.png.as_deref(), &self.scene)?;
        let mut scene = Scene::load(&self.scene)
            .with_context(|| format!("loading {}", self.scene.display()))?;
        for w in &scene.warnings {
            eprintln!("warning: {w}");
        }
        if let Some(size) = self.size {
            scene.settings.size = size;
        }
        Ok(scene)
    }

    /// The seed: `--seed`, or the scene's.
    pub fn seed(&self, scene: &Scene) -> u64 {
        self.seed.unwrap_or(scene.settings.seed)
    }

    /// Writes the rendered image to `--out` (and `--png`).
    pub fn write(
        &self,
        image: lucent_formats::image::HdrImage,
        settings: &lucent_formats::scene::Settings,
    ) -> anyhow::Result<()> {
        write_outputs(image, &self.scene, settings, &self.out, self.png.as_deref())
    }
}

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub offline: OfflineArgs,
    /// BSSRDF model: `directional` or `standard` [default: the scene's settings.model].
    #[arg(long, value_parser = parse_model)]
    pub model: Option<BssrdfModel>,
}

fn parse_model(text: &str) -> Result<BssrdfModel, String> {
    match text.to_ascii_lowercase().as_str() {
        "directional" => Ok(BssrdfModel::Directional),
        "standard" => Ok(BssrdfModel::Standard),
        _ => Err(format!(
            "unknown model `{text}` (expected `directional` or `standard`)"
        )),
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut scene = args.offline.load()?;
    if let Some(model) = args.model {
        scene.settings.model = model;
    }
    let opts = ReferenceOptions {
        spp: args.offline.spp,
        seed: args.offline.seed(&scene),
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
        args.offline.scene.display(),
        opts.spp,
        opts.seed,
        frame.settings.model,
        frame.objects.len(),
        frame.lights.len(),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    let bar = progress_bar(u64::from(w) * u64::from(h));
    let (image, stats) = reference::render_with_stats(&frame, &scene.assets, &opts, &|done, _| {
        bar.set_position(done)
    });
    bar.finish_and_clear();
    println!(
        "{:.1} s: {} BSSRDF evaluations, {:.3} M evaluations/s",
        stats.seconds,
        stats.bssrdf_evaluations,
        stats.bssrdf_evaluations_per_second() * 1e-6
    );
    args.offline.write(image, &frame.settings)
}

/// Checks before a long render that `out` is an EXR and `png` (if any) a PNG in existing
/// folders, and that neither is the scene file itself.
pub fn check_outputs(out: &Path, png: Option<&Path>, scene: &Path) -> anyhow::Result<()> {
    let is_ext = |p: &Path, ext: &str| {
        p.extension()
            .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case(ext))
    };
    if !is_ext(out, "exr") {
        bail!(
            "output {} must end in .exr (the image is linear HDR)",
            out.display()
        );
    }
    if let Some(p) = png
        && !is_ext(p, "png")
    {
        bail!("--png {} must end in .png", p.display());
    }
    // A long render must not end in "folder does not exist": check the outputs' folders first.
    for out in std::iter::once(out).chain(png) {
        let folder = match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if !folder.is_dir() {
            bail!(
                "output folder {} of {} does not exist",
                folder.display(),
                out.display()
            );
        }
    }
    if same_file(out, scene) {
        bail!(
            "output {} is the scene file itself; choose another path",
            out.display()
        );
    }
    Ok(())
}

/// A progress bar over `total` pixels with the time elapsed and left.
pub fn progress_bar(total: u64) -> ProgressBar {
    let bar = ProgressBar::new(total);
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
    mut image: lucent_formats::image::HdrImage,
    scene: &Path,
    settings: &lucent_formats::scene::Settings,
    out: &Path,
    png: Option<&Path>,
) -> anyhow::Result<()> {
    image
        .metadata
        .push(("lucent.scene".into(), scene.display().to_string()));
    lucent_formats::image::write_exr(out, &image)
        .with_context(|| format!("writing {}", out.display()))?;
    println!("wrote {}", out.display());
    if let Some(p) = png {
        let ldr =
            lucent_engine::tonemap::tonemap_image(&image, settings.exposure, settings.tone_map);
        lucent_formats::image::write_png(p, &ldr)
            .with_context(|| format!("writing {}", p.display()))?;
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// Whether two paths name the same existing file (so an output never replaces the input).
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}
