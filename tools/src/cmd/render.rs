//! `lucent render`: renders a scene headless with the real-time renderer, accumulating a number
//! of frames, and writes a tone-mapped PNG or a linear EXR.

use anyhow::Context;
use indicatif::ProgressStyle;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::headless;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::gpu::timing::{Pass, PassStats};
use lucent_engine::systems::Overrides;
use lucent_engine::world::Scene;
use lucent_formats::atomic::{self, Kind};
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (RON).
    pub scene: PathBuf,
    /// Output image: `.png` (tone mapped with the scene's exposure and curve) or `.exr` (linear HDR).
    #[arg(
        short = 'o',
        long = "out",
        visible_alias = "output",
        value_name = "IMAGE"
    )]
    pub output: PathBuf,
    #[command(flatten)]
    pub settings: super::SettingsArgs,
    /// Frames to accumulate (default: the scene's `frames`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: Option<u32>,
    /// W_l: light-map size in texels (default: the scene's).
    #[arg(long, value_parser = super::parse_light_size)]
    pub light_size: Option<u32>,
    /// Seed of the sample-pattern rotations (default: the scene's); a fixed seed gives the same
    /// image on the same adapter.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Measure each pass with GPU timestamp queries and print the mean times (each frame then
    /// waits for its timestamps; the image is unchanged).
    #[arg(long)]
    pub timings: bool,
    /// Turn off the light with this index (file order, from 0, as `lucent check` lists them and
    /// the player's panel shows them); repeat for several.
    #[arg(long, value_name = "INDEX")]
    pub light_off: Vec<usize>,
    /// Print the summary (output, settings, times, memory, pass timings) as one JSON object on
    /// stdout instead of text on stderr.
    #[arg(long)]
    pub json: bool,
}

/// Every setting the command line overrides (clap has checked their ranges, the same as the
/// scene file's; [`Overrides::apply`] checks what depends on the scene).
fn overrides(args: &Args) -> Overrides {
    Overrides {
        frames: args.frames,
        light_size: args.light_size,
        seed: args.seed,
        lights_off: args.light_off.clone(),
        ..args.settings.overrides()
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut scene =
        Scene::load(&args.scene).with_context(|| format!("loading {}", args.scene.display()))?;
    let format = atomic::check_output(&args.output, &[Kind::Png, Kind::Exr], &scene.file.inputs())?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    overrides(&args).apply(&mut scene)?;
    let ctx = GpuContext::new_headless()?;
    let cap = lucent_engine::gpu::plan::MAX_ACCUMULATED_FRAMES;
    if scene.settings.frames > cap {
        eprintln!(
            "warning: {} frames requested; the radiance maps stop refining after {cap}, so {cap} are rendered",
            scene.settings.frames
        );
        scene.settings.frames = cap;
    }
    let frames = scene.settings.frames;
    let bar = super::progress_bar(frames as u64);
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
    // Per pass: the frames after the first, and the first frame.
    let mut later = PassStats::default();
    let mut first_frame = None;
    let mut first_wall = 0.0;
    headless::run(&ctx, &mut renderer, &frame, frames, |renderer, done| {
        if done.count == 1 {
            first_wall = done.wall_ms * 1e-3;
            first_frame = renderer.last_timings();
        } else if let Some(t) = renderer.last_timings() {
            later.add(&t);
        }
        bar.inc(1);
        Ok::<_, anyhow::Error>(ControlFlow::Continue(()))
    })?;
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
    if format == Kind::Png {
        let ldr = lucent_engine::tonemap::tonemap_image(&hdr, s.exposure, s.tone_map);
        lucent_formats::image::write_png(&args.output, &ldr)?;
    } else {
        lucent_formats::image::write_exr(&args.output, &hdr)?;
    }
    let memory = renderer.memory();
    let later_wall = (frames > 1)
        .then(|| 1000.0 * (start.elapsed().as_secs_f64() - first_wall) / (frames - 1) as f64);
    let passes: Vec<(&str, Option<f64>, Option<f64>)> = Pass::iter()
        .map(|pass| {
            (
                pass.name(),
                first_frame.and_then(|t| t.ms[pass]),
                later.mean(pass),
            )
        })
        .collect();
    if args.json {
        let mut summary = serde_json::json!({
            "output": args.output.display().to_string(),
            "scene": args.scene.display().to_string(),
            "adapter": ctx.adapter_name(),
            "width": s.size.0,
            "height": s.size.1,
            "frames": frames,
            "samples": s.samples,
            "seed": s.seed,
            "model": format!("{:?}", s.model),
            "seconds": elapsed,
            "ms_per_frame": 1000.0 * elapsed / frames as f64,
            "gpu_memory_bytes": memory.total(),
            "map_memory_bytes": memory.maps(),
        });
        if args.timings {
            summary["first_frame_wall_ms"] = (1000.0 * first_wall).into();
            summary["later_frame_wall_ms"] = later_wall.into();
            summary["passes"] = passes
                .iter()
                .map(|(name, first, later)| {
                    serde_json::json!({"pass": name, "first_frame_ms": first, "later_frames_ms": later})
                })
                .collect();
        }
        println!("{summary}");
        return Ok(());
    }
    if args.timings {
        eprintln!("first frame: {:.1} ms wall", 1000.0 * first_wall);
        if let Some(ms) = later_wall {
            eprintln!("later frames: {ms:.1} ms wall each");
        }
        let show = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2} ms"));
        for (name, first, later) in &passes {
            eprintln!(
                "  {name:<18} first frame {:>12}, later frames {:>12}",
                show(*first),
                show(*later)
            );
        }
        eprintln!("{memory}");
        if let Some(c) = renderer.coverage(&ctx, true) {
            eprintln!("last frame: {c}");
        }
    }
    if !crate::quiet() {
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
    }
    Ok(())
}
