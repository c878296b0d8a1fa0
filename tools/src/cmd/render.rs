//! `lucent render`: renders a scene headless with the real-time renderer, accumulating a number
//! of frames, and writes a tone-mapped PNG or a linear EXR.

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::world::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (RON).
    pub scene: PathBuf,
    /// Output image: `.png` (tone mapped with the scene's exposure and curve) or `.exr` (linear HDR).
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub settings: super::SettingsArgs,
    /// Frames to accumulate (default: the scene's `frames`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: Option<u32>,
    /// W_l: light-map size in texels (default: the scene's).
    #[arg(long, value_parser = clap::value_parser!(u32).range(8..=8192))]
    pub light_size: Option<u32>,
    /// Seed of the sample-pattern rotations (default: the scene's); a fixed seed gives the same
    /// image on the same adapter.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Measure each pass with GPU timestamp queries and print the mean times (each frame then
    /// waits for its timestamps; the image is unchanged).
    #[arg(long)]
    pub timings: bool,
}

enum Format {
    Png,
    Exr,
}

fn output_format(path: &Path) -> anyhow::Result<Format> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => Ok(Format::Png),
        Some("exr") => Ok(Format::Exr),
        _ => bail!(
            "output {}: unknown image type (expected a .png or .exr file name)",
            path.display()
        ),
    }
}

/// Applies the command-line overrides to the loaded scene (clap has checked their ranges, the
/// same as the scene file's).
fn apply_overrides(scene: &mut Scene, args: &Args) {
    args.settings.overrides().apply(scene);
    let s = &mut scene.settings;
    if let Some(f) = args.frames {
        s.frames = f;
    }
    if let Some(v) = args.light_size {
        s.light_size = v;
    }
    if let Some(seed) = args.seed {
        s.seed = seed;
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let format = output_format(&args.output)?;
    if let (Ok(a), Ok(b)) = (args.scene.canonicalize(), args.output.canonicalize())
        && a == b
    {
        bail!(
            "output {} is the scene file itself; choose another name",
            args.output.display()
        );
    }
    let mut scene =
        Scene::load(&args.scene).with_context(|| format!("loading {}", args.scene.display()))?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    apply_overrides(&mut scene, &args);
    let ctx = GpuContext::new_headless()?;
    let cap = lucent_engine::gpu::renderer::MAX_ACCUMULATED_FRAMES;
    if scene.settings.frames > cap {
        eprintln!(
            "warning: {} frames requested; the radiance maps stop refining after {cap}, so {cap} are rendered",
            scene.settings.frames
        );
        scene.settings.frames = cap;
    }
    let frames = scene.settings.frames;
    let bar = ProgressBar::new(frames as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} frames ({elapsed}, eta {eta})")
            .expect("the progress template is valid")
            .progress_chars("=> "),
    );
    bar.set_message(format!("rendering on {}", ctx.adapter_name()));
    let start = Instant::now();
    let mut renderer = Renderer::new(&ctx, &scene)?;
    if args.timings && !renderer.set_timing(&ctx, true) {
        eprintln!(
            "warning: {} has no timestamp queries; --timings reports wall time only",
            ctx.adapter_name()
        );
    }
    let frame = lucent_engine::extract::extract(&scene);
    // Per pass: (sum of ms, frames) over the frames after the first, and the first frame's.
    let mut pass_sums = [(0.0f64, 0u32); 4];
    let mut first_frame = None;
    let mut first_wall = 0.0;
    for i in 0..frames {
        let t0 = Instant::now();
        renderer.render_frame(&ctx, &frame)?;
        ctx.device
            .poll(wgpu::PollType::wait_indefinitely())
            .context("the GPU stopped while rendering")?;
        if i == 0 {
            first_wall = t0.elapsed().as_secs_f64();
            first_frame = renderer.last_timings();
        } else if let Some(t) = renderer.last_timings() {
            for (sum, ms) in pass_sums.iter_mut().zip(t.ms) {
                if let Some(ms) = ms {
                    sum.0 += ms;
                    sum.1 += 1;
                }
            }
        }
        bar.inc(1);
    }
    let mut hdr = renderer.read_hdr(&ctx);
    bar.finish_and_clear();
    let elapsed = start.elapsed().as_secs_f64();
    let s = &scene.settings;
    hdr.metadata.extend([
        ("lucent.renderer".to_string(), "real-time".to_string()),
        ("lucent.adapter".to_string(), ctx.adapter_name()),
        ("lucent.frames".to_string(), frames.to_string()),
        ("lucent.samples".to_string(), s.samples.to_string()),
        ("lucent.seed".to_string(), s.seed.to_string()),
    ]);
    match format {
        Format::Png => {
            let ldr = lucent_engine::tonemap::tonemap_image(&hdr, s.exposure, s.tone_map);
            lucent_formats::image::write_png(&args.output, &ldr)?;
        }
        Format::Exr => lucent_formats::image::write_exr(&args.output, &hdr)?,
    }
    let memory = renderer.memory();
    if args.timings {
        let later = start.elapsed().as_secs_f64() - first_wall;
        eprintln!("first frame: {:.1} ms wall", 1000.0 * first_wall);
        if frames > 1 {
            eprintln!(
                "later frames: {:.1} ms wall each",
                1000.0 * later / (frames - 1) as f64
            );
        }
        for (g, name) in lucent_engine::gpu::timing::PASSES.iter().enumerate() {
            let first = first_frame.and_then(|t| t.ms[g]);
            let (sum, n) = pass_sums[g];
            let later = (n > 0).then(|| sum / n as f64);
            let show = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2} ms"));
            eprintln!(
                "  {name:<18} first frame {:>12}, later frames {:>12}",
                show(first),
                show(later)
            );
        }
        eprintln!("{memory}");
        if let Some(c) = renderer.coverage(&ctx, true) {
            eprintln!("last frame: {c}");
        }
    }
    eprintln!(
        "wrote {} ({}x{}, {frames} frames, N = {}) in {elapsed:.2} s ({:.1} ms/frame) on {}; GPU memory {:.1} MiB (maps {:.1} MiB)",
        args.output.display(),
        s.size.0,
        s.size.1,
        s.samples,
        1000.0 * elapsed / frames as f64,
        ctx.adapter_name(),
        memory.total() as f64 / 1048576.0,
        memory.maps() as f64 / 1048576.0,
    );
    Ok(())
}
