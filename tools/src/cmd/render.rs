//! `lucent render`: renders a scene headless with the real-time renderer, accumulating frames
//! until the image's estimated noise is below `--noise` or `--frames` are done, and writes a
//! tone-mapped PNG or a linear EXR.

use anyhow::Context;
use indicatif::ProgressStyle;
use lucent_engine::convergence::Convergence;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::headless;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::gpu::timing::{Pass, PassStats};
use lucent_engine::systems::Overrides;
use lucent_engine::world::Scene;
use lucent_formats::animation::{Playing, Pose};
use lucent_formats::atomic::{self, Kind};
use std::io::IsTerminal;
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
    /// The most frames to accumulate (default: the scene's `frames`); fewer when the image
    /// converges first (`--noise`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub frames: Option<u32>,
    /// Stop once the image's estimated noise is below this, in per cent: the relative RMS of its
    /// luminance, estimated at every power-of-two frame count from the image at half as many
    /// frames (from `filter_frames` frames on, whose images the spatial filter no longer
    /// smooths). 0 renders every frame.
    #[arg(long, value_name = "PERCENT", default_value_t = DEFAULT_NOISE_PERCENT, value_parser = parse_noise)]
    pub noise: f64,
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
    /// stdout instead of text on stderr (one per image of a sequence).
    #[arg(long)]
    pub json: bool,
    /// Pose a glTF scene by its animations at this time, in seconds; `START..END` renders an
    /// image sequence at `--fps` images a second, from START up to and including END, each
    /// image its own still rendered to `--noise`, written as `OUT_0000.png`, `OUT_0001.png`, ...
    #[arg(long, value_name = "SECONDS", value_parser = parse_time)]
    pub time: Option<Times>,
    /// Images a second of a `--time START..END` sequence.
    #[arg(long, default_value_t = 24.0, value_parser = parse_fps)]
    pub fps: f32,
    /// The animation to play, by index or name as `lucent check` lists them (default: all of
    /// the file's animations together).
    #[arg(long, value_name = "INDEX|NAME", requires = "time")]
    pub animation: Option<String>,
}

/// What `--time` asks for: one time, or a range of an image sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Times {
    At(f32),
    Range(f32, f32),
}

/// Most images of one sequence.
const MAX_SEQUENCE: usize = 100_000;

fn parse_time(text: &str) -> Result<Times, String> {
    let seconds = |t: &str| match t.trim().parse::<f32>() {
        Ok(v) if v.is_finite() && v.abs() <= 1e6 => Ok(v),
        _ => Err(format!(
            "`{t}` is not a time (expected seconds, a number within 1e6, or START..END)"
        )),
    };
    match text.split_once("..") {
        None => Ok(Times::At(seconds(text)?)),
        Some((a, b)) => {
            let (a, b) = (seconds(a)?, seconds(b)?);
            if b < a {
                return Err(format!("`{text}`: the sequence ends before it starts"));
            }
            Ok(Times::Range(a, b))
        }
    }
}

fn parse_fps(text: &str) -> Result<f32, String> {
    match text.parse::<f32>() {
        Ok(v) if v.is_finite() && (0.001..=1000.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "`{text}` is not a frame rate (expected images a second, from 0.001 to 1000)"
        )),
    }
}

/// The times of the images to render: one, or a sequence's `start + i / fps` up to `end`.
fn image_times(times: Times, fps: f32) -> anyhow::Result<Vec<f32>> {
    match times {
        Times::At(t) => Ok(vec![t]),
        Times::Range(a, b) => {
            // A small tolerance keeps END itself when it falls on a frame (0..2 at 24 fps has 49).
            let count = ((b - a) * fps * (1.0 + 1e-6)).floor() as usize + 1;
            if count > MAX_SEQUENCE {
                anyhow::bail!(
                    "--time {a}..{b} at {fps} images a second is {count} images (at most {MAX_SEQUENCE})"
                );
            }
            Ok((0..count).map(|i| a + i as f32 / fps).collect())
        }
    }
}

/// The file an image of a sequence is written to: `OUT_NNNN.EXT` beside `OUT.EXT`.
fn sequence_path(output: &std::path::Path, index: usize) -> PathBuf {
    let stem = output
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let ext = output
        .extension()
        .map_or_else(String::new, |e| format!(".{}", e.to_string_lossy()));
    output.with_file_name(format!("{stem}_{index:04}{ext}"))
}

/// Which animations `--animation` names among the scene's, as `lucent check` lists them.
fn playing(
    rig: &lucent_formats::animation::Rig,
    wanted: Option<&str>,
    path: &std::path::Path,
) -> anyhow::Result<Playing> {
    let Some(wanted) = wanted else {
        return Ok(Playing::All);
    };
    let by_index = wanted
        .parse::<usize>()
        .ok()
        .filter(|&i| i < rig.animations.len());
    let by_name = rig.animations.iter().position(|a| a.name == wanted);
    match by_name.or(by_index) {
        Some(i) => Ok(Playing::One(i)),
        None if rig.animations.is_empty() => {
            anyhow::bail!(
                "{}: --animation {wanted}: the scene has no animations",
                path.display()
            )
        }
        None => anyhow::bail!(
            "{}: --animation {wanted}: no such animation (the scene has {})",
            path.display(),
            lucent_formats::scene::from_gltf::animation_list(rig)
        ),
    }
}

/// The default of `--noise`: a per cent of relative RMS noise, below which the accumulated
/// image looks smooth (the bunny of the main job reaches it in 32 frames at N = 32).
const DEFAULT_NOISE_PERCENT: f64 = 1.0;

fn parse_noise(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if (0.0..=100.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "`{text}` is not a noise level (expected per cent from 0, every frame, to 100)"
        )),
    }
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
    let load = |pose| {
        Scene::load_posed(&args.scene, pose)
            .with_context(|| format!("loading {}", args.scene.display()))
    };
    let Some(times) = args.time else {
        let scene = load(None)?;
        for w in &scene.warnings {
            eprintln!("warning: {w}");
        }
        return render_one(&args, &GpuContext::new_headless()?, scene, &args.output);
    };
    // The rest pose gives the file's animations (and refuses a scene without any), so that
    // --animation is checked before the first image.
    let rest = load(None)?;
    let playing = playing(&rest.file.rig, args.animation.as_deref(), &args.scene)?;
    let times = image_times(times, args.fps)?;
    let ctx = GpuContext::new_headless()?;
    for (i, &seconds) in times.iter().enumerate() {
        let scene = load(Some(Pose { playing, seconds }))?;
        if i == 0 {
            for w in &scene.warnings {
                eprintln!("warning: {w}");
            }
        }
        let output = if times.len() == 1 {
            args.output.clone()
        } else {
            sequence_path(&args.output, i)
        };
        if times.len() > 1 && !crate::quiet() && !args.json {
            eprintln!("image {}/{} at {seconds:.3} s", i + 1, times.len());
        }
        render_one(&args, &ctx, scene, &output)?;
    }
    Ok(())
}

/// Renders one still of `scene` (loaded, not yet overridden) to `output`, and reports it.
fn render_one(
    args: &Args,
    ctx: &GpuContext,
    mut scene: Scene,
    output: &std::path::Path,
) -> anyhow::Result<()> {
    let format = atomic::check_output(output, &[Kind::Png, Kind::Exr], &scene.file.inputs())?;
    overrides(args).apply(&mut scene)?;
    let cap = lucent_engine::gpu::plan::MAX_ACCUMULATED_FRAMES;
    if scene.settings.frames > cap {
        eprintln!(
            "warning: {} frames requested; the radiance maps stop refining after {cap}, so {cap} are rendered",
            scene.settings.frames
        );
        scene.settings.frames = cap;
    }
    let cap_frames = scene.settings.frames;
    let bar = super::progress_bar(cap_frames as u64);
    // A log (CI, a pipe) gets a line per checkpoint instead of the bar, which it would not show.
    let log_lines = !crate::quiet() && !std::io::stderr().is_terminal();
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} frames ({elapsed}, eta {eta})")
            .expect("the progress template is valid")
            .progress_chars("=> "),
    );
    bar.set_message(format!("rendering on {}", ctx.adapter_name()));
    let start = Instant::now();
    let mut renderer = Renderer::new(ctx, &scene)?;
    if args.timings && !renderer.set_timing(ctx, true) {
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
    let mut convergence = Convergence::new();
    let mut noise = None;
    let frames = headless::run(ctx, &mut renderer, &frame, cap_frames, |renderer, done| {
        if done.count == 1 {
            first_wall = done.wall_ms * 1e-3;
            first_frame = renderer.last_timings();
        } else if let Some(t) = renderer.last_timings() {
            later.add(&t);
        }
        bar.inc(1);
        // The images the spatial filter reads (the first `filter_frames`) are smoother than
        // their running mean: the estimate compares unfiltered ones only.
        let unfiltered = done.count >= scene.settings.filter_frames;
        if args.noise > 0.0 && unfiltered && Convergence::is_checkpoint(done.count) {
            noise = convergence
                .observe(done.count, renderer.read_hdr(ctx))
                .map(|n| 100.0 * n);
            if let Some(n) = noise {
                bar.set_message(format!(
                    "rendering on {} (noise {n:.2} %)",
                    ctx.adapter_name()
                ));
            }
        }
        let converged = noise.is_some_and(|n| n < args.noise);
        let last = converged || done.count == cap_frames;
        if log_lines && (Convergence::is_checkpoint(done.count) || last) {
            let noise = noise.map_or(String::new(), |n| format!(", noise {n:.2} %"));
            eprintln!(
                "frame {}/{cap_frames}: {:.1} s{noise}",
                done.count,
                start.elapsed().as_secs_f64()
            );
        }
        Ok::<_, anyhow::Error>(if converged {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        })
    })?;
    let mut hdr = renderer.read_hdr(ctx);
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
        lucent_formats::image::write_png(output, &ldr)?;
    } else {
        lucent_formats::image::write_exr(output, &hdr)?;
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
            "output": output.display().to_string(),
            "scene": args.scene.display().to_string(),
            "adapter": ctx.adapter_name(),
            "width": s.size.0,
            "height": s.size.1,
            "frames": frames,
            "max_frames": cap_frames,
            "noise_percent": noise,
            "samples": s.samples,
            "seed": s.seed,
            "model": s.model().name(),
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
        if let Some(c) = renderer.coverage(ctx, true) {
            eprintln!("last frame: {c}");
        }
    }
    if !crate::quiet() {
        let noise = noise.map_or(String::new(), |n| format!(", noise {n:.2} %"));
        eprintln!(
            "wrote {} ({}x{}, {frames} frames{noise}, N = {}) in {elapsed:.2} s ({:.1} ms/frame) on {}; GPU memory {:.1} MiB (maps {:.1} MiB)",
            output.display(),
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
