//! `lucent quality`: regenerates `docs/QUALITY.md`, the measured comparison of the real-time
//! renderer with the offline reference renderer: N = 10, 100 and 1000 samples per texel in one
//! frame, a converged accumulation with each BSSRDF model, each against the committed reference
//! EXR of its scene or a reference of its own model, with FLIP and RMSE figures and side-by-side
//! images with their heat maps; then each model, converged, against the physical truth
//! (`lucent truth` EXRs, [`truth`]).
//!
//! One command rewrites the whole page and its images (`docs/img/quality_*.png`):
//! `lucent quality` from the workspace root.

mod truth;

use super::bssrdf::model_label;
use anyhow::{Context, bail};
use indicatif::ProgressStyle;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::plan::MAX_ACCUMULATED_FRAMES;
use lucent_engine::imagediff::{self, FlipResult, HdrMetrics};
use lucent_engine::reference::ReferenceOptions;
use lucent_engine::systems::Overrides;
use lucent_engine::tonemap::tonemap_image;
use lucent_engine::world::Scene;
use lucent_formats::atomic::{self, Kind};
use lucent_formats::image::{HdrImage, LdrImage, read_exr, write_png};
use lucent_formats::limits;
use lucent_formats::scene::{BssrdfModel, ToneMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// Folder of reference EXRs (`lucent reference`), each named after its scene's file stem.
    #[arg(long, default_value = "tests/reference")]
    pub references: PathBuf,
    /// Folder of the scenes the references were rendered from.
    #[arg(long, default_value = "content/scenes")]
    pub scenes: PathBuf,
    /// Folder of truth EXRs (`lucent truth`), each beside the scene of the same stem.
    #[arg(long, default_value = "tests/truth")]
    pub truths: PathBuf,
    /// The page to write.
    #[arg(long, default_value = "docs/QUALITY.md")]
    pub out: PathBuf,
    /// Folder for the comparison strips, linked from the page by a path relative to it.
    #[arg(long, default_value = "docs/img")]
    pub images: PathBuf,
    /// Samples per texel per frame N of the single-frame comparisons (each 1 to 4096, as
    /// `render --samples`).
    #[arg(long, value_delimiter = ',', default_value = "10,100,1000", value_parser = super::parse_samples)]
    pub samples: Vec<u32>,
    /// N of the converged renders (each BSSRDF model).
    #[arg(long, default_value_t = 100, value_parser = super::parse_samples)]
    pub converged_samples: u32,
    /// Frames accumulated by the converged renders, 1 to 1024 (the radiance maps stop refining
    /// after 1024); the default gives them the sample budget of the N = 1000 single frame,
    /// spread over frames with fresh sample rotations.
    #[arg(
        long,
        default_value_t = 10,
        value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_ACCUMULATED_FRAMES))
    )]
    pub converged_frames: u32,
    /// Radiance-map size W_s (overrides the scenes' value, which is sized for full-resolution
    /// views; the references are small).
    #[arg(long, default_value_t = 256, value_parser = super::parse_radiance_size)]
    pub radiance_size: u32,
    /// Light-map size W_l (overrides the scenes' value).
    #[arg(long, default_value_t = 512, value_parser = super::parse_light_size)]
    pub light_size: u32,
    /// Samples per pixel of the standard-dipole and tabulated-model references rendered on the
    /// fly (the committed references use the directional dipole), at most 2^20 as `reference
    /// --spp`; 0 compares those models with the directional reference only.
    #[arg(long, default_value_t = 1024, value_parser = parse_model_reference_spp)]
    pub model_reference_spp: u32,
    /// Integer magnification of the images in the strips, 1 to 8 (nearest neighbour, so pixels
    /// stay pixels); each strip must stay within 16384 pixels a side.
    #[arg(long, default_value_t = 2, value_parser = parse_scale)]
    pub scale: u32,
}

/// Parses `--model-reference-spp`: 0 (no model references) or the range of `reference --spp`.
fn parse_model_reference_spp(text: &str) -> Result<u32, String> {
    super::checked(text, super::whole(text), |&spp| match spp {
        0 => Ok(()),
        _ => limits::check_spp(spp).map_err(|e| limits::OutOfRange {
            expected: format!("0 (no model references) or {}", e.expected),
        }),
    })
}

/// Parses `--scale`, the strips' magnification.
fn parse_scale(text: &str) -> Result<u32, String> {
    super::checked(text, super::whole(text), |&k| {
        limits::check_magnification(k)
    })
}

/// One real-time configuration compared with the reference.
#[derive(Clone)]
struct Config {
    label: String,
    samples: u32,
    frames: u32,
    model: BssrdfModel,
}

/// What one comparison measured.
struct Row {
    label: String,
    /// Which reference the row is measured against.
    against: &'static str,
    flip: FlipResult,
    hdr: HdrMetrics,
    /// Mean value of the image over the reference's.
    brightness: f64,
    seconds: f64,
    image: LdrImage,
}

struct SceneReport {
    name: String,
    reference_note: String,
    rows: Vec<Row>,
    /// The reference and each row's image above their heat maps ([`compose_strip`]).
    strip_image: LdrImage,
}

/// The file name of a scene's strip in the images folder, as the page links it.
fn strip_name(scene: &str) -> String {
    format!("quality_{scene}.png")
}

/// Checks the page and every strip by the output rule before any render: none may be a file
/// the comparisons read (the reference and truth EXRs, the scenes and every file they read).
/// Creates the images folder; returns the strips' paths in the order of `cases`.
fn check_outputs(
    args: &Args,
    cases: &[(String, PathBuf, PathBuf)],
    truth_cases: &[(String, PathBuf, PathBuf)],
) -> anyhow::Result<Vec<PathBuf>> {
    let mut inputs = Vec::new();
    for (_, scene, image) in cases.iter().chain(truth_cases) {
        inputs.push(image.clone());
        let file = lucent_formats::scene::load(scene)
            .with_context(|| format!("loading {}", scene.display()))?;
        inputs.extend(file.inputs());
    }
    atomic::check_output(&args.out, &[Kind::Text], &inputs).context("--out")?;
    std::fs::create_dir_all(&args.images)
        .with_context(|| format!("--images: creating {}", args.images.display()))?;
    let strips: Vec<PathBuf> = cases
        .iter()
        .map(|(name, ..)| args.images.join(strip_name(name)))
        .collect();
    for strip in &strips {
        atomic::check_output(strip, &[Kind::Png], &inputs).context("--images")?;
    }
    Ok(strips)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let run_start = Instant::now();
    let cases = find_cases(&args.references, &args.scenes, "reference")?;
    let mut configs: Vec<Config> = args
        .samples
        .iter()
        .map(|&n| Config {
            label: format!("N = {n}, 1 frame"),
            samples: n,
            frames: 1,
            model: BssrdfModel::Directional,
        })
        .collect();
    for model in BssrdfModel::ALL {
        configs.push(Config {
            label: format!(
                "{}, N = {} x {} frames",
                model_label(model),
                args.converged_samples,
                args.converged_frames
            ),
            samples: args.converged_samples,
            frames: args.converged_frames,
            model,
        });
    }
    let truth_cases = truth::find_cases(&args.truths)?;
    // Everything that can fail is checked before the first render: each strip's size (the
    // reference, then one column per row of its table) and every output path.
    let model_references = if args.model_reference_spp > 0 {
        BssrdfModel::ALL.len() - 1
    } else {
        0
    };
    let columns = 1 + configs.len() + model_references;
    let mut references = Vec::new();
    for (name, _, reference_path) in &cases {
        let reference = read_exr(reference_path)?;
        let (w, h) = strip_size((reference.width, reference.height), columns, args.scale);
        let max = limits::MAX_IMAGE_SIDE;
        if w > max || h > max {
            bail!(
                "--scale {}: the strip of {name} would be {w}x{h} pixels ({columns} images of \
                 {}x{} side by side), beyond {max} a side; lower --scale",
                args.scale,
                reference.width,
                reference.height
            );
        }
        references.push(reference);
    }
    let strips = check_outputs(&args, &cases, &truth_cases)?;
    let ctx = GpuContext::new_headless()?;
    let renders = cases.len() * configs.len() + truth_cases.len() * BssrdfModel::ALL.len();
    let bar = super::progress_bar(renders as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} renders, {elapsed} elapsed, ~{eta} left  {msg}",
        )
        .expect("the progress template is valid"),
    );
    let mut reports = Vec::new();
    for ((name, scene_path, reference_path), reference) in cases.iter().zip(references) {
        let mut scene = Scene::load(scene_path)?;
        let fixed = Overrides {
            size: Some((reference.width as u32, reference.height as u32)),
            radiance_size: Some(args.radiance_size),
            light_size: Some(args.light_size),
            ..Default::default()
        };
        fixed.apply(&mut scene)?;
        let (exposure, tone_map) = (scene.settings.exposure, scene.settings.tone_map);
        let mut rows = Vec::new();
        let mut model_reference = None;
        for c in &configs {
            let config = Overrides {
                samples: Some(c.samples),
                frames: Some(c.frames),
                model: Some(c.model),
                ..Default::default()
            };
            config
                .apply(&mut scene)
                .with_context(|| format!("{name}: {}", c.label))?;
            if c.model != BssrdfModel::Directional && args.model_reference_spp > 0 {
                bar.set_message(format!("{name}: {} reference", model_label(c.model)));
                let spp = args.model_reference_spp;
                let opts = ReferenceOptions {
                    spp,
                    seed: scene.settings.seed,
                };
                let frame = lucent_engine::extract::extract(&scene);
                let start = Instant::now();
                let model_ref =
                    lucent_engine::reference::render(&frame, &scene.assets, &opts, &|_, _| {});
                let seconds = start.elapsed().as_secs_f64();
                rows.push(compare(
                    &reference,
                    &model_ref,
                    format!("{} reference, {spp} spp", model_label(c.model)),
                    "directional reference",
                    seconds,
                    (exposure, tone_map),
                )?);
                model_reference = Some(model_ref);
            }
            bar.set_message(format!("{name}: {}", c.label));
            let start = Instant::now();
            let rt = lucent_engine::gpu::render_headless(&ctx, &scene, c.frames, &mut |_| {})
                .with_context(|| format!("rendering {} ({})", scene_path.display(), c.label))?;
            let seconds = start.elapsed().as_secs_f64();
            let (truth, against) = match &model_reference {
                Some(model_ref) if c.model != BssrdfModel::Directional => {
                    (model_ref, "its model's reference")
                }
                _ => (&reference, "directional reference"),
            };
            rows.push(
                compare(
                    truth,
                    &rt,
                    c.label.clone(),
                    against,
                    seconds,
                    (exposure, tone_map),
                )
                .with_context(|| format!("{name}: {}", c.label))?,
            );
            bar.inc(1);
        }
        let reference_image = tonemap_image(&reference, exposure, tone_map);
        reports.push(SceneReport {
            name: name.clone(),
            reference_note: reference_note(&reference, reference_path),
            strip_image: compose_strip(&reference_image, &rows, args.scale),
            rows,
        });
    }
    let truth_reports = truth::measure(&args, &ctx, &truth_cases, &bar)?;
    bar.finish_and_clear();
    // The strips are written with the page, after every render, so that a failed run leaves
    // the previous page and its images together.
    for (report, path) in reports.iter().zip(&strips) {
        write_png(path, &report.strip_image)?;
    }
    let image_link = relative_link(&args.out, &args.images);
    let minutes = run_start.elapsed().as_secs_f64() / 60.0;
    let mut page = render_page(&args, &ctx.adapter_name(), &reports, &image_link, minutes);
    page.push_str(&truth::render_section(&args, &truth_reports));
    page.push_str(GOLDEN_SECTION);
    atomic::write_bytes(&args.out, Kind::Text, page.as_bytes())?;
    println!(
        "wrote {} and {} strips in {}",
        args.out.display(),
        reports.len(),
        args.images.display()
    );
    Ok(())
}

/// Pairs each EXR of `images` (renders of `lucent <command>`: `reference` or `truth`) with the
/// scene of the same stem in `scenes`.
fn find_cases(
    images: &Path,
    scenes: &Path,
    command: &str,
) -> anyhow::Result<Vec<(String, PathBuf, PathBuf)>> {
    let entries = std::fs::read_dir(images).with_context(|| {
        format!(
            "listing {command} images in {} (run from the workspace root, or pass the folder)",
            images.display()
        )
    })?;
    let mut cases = Vec::new();
    for entry in entries {
        let path = entry
            .with_context(|| format!("listing {}", images.display()))?
            .path();
        if !path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("exr"))
        {
            continue;
        }
        let name = path
            .file_stem()
            .expect("a file with an extension has a stem")
            .to_string_lossy()
            .into_owned();
        let scene = scenes.join(format!("{name}.ron"));
        if !scene.is_file() {
            bail!(
                "{command} image {} has no scene {} (the images are named after the scene they \
                 render)",
                path.display(),
                scene.display()
            );
        }
        cases.push((name, scene, path));
    }
    cases.sort();
    if cases.is_empty() {
        bail!(
            "no {command} EXRs in {}: make them with `lucent {command} <scene> -o {}/<scene>.exr`",
            images.display(),
            images.display()
        );
    }
    Ok(cases)
}

/// What the reference's metadata says about how it was made.
fn reference_note(reference: &HdrImage, path: &Path) -> String {
    let get = |k: &str| reference.meta(k).unwrap_or("?").to_string();
    format!(
        "`{}`: {}x{}, {} spp, seed {}, {} dipole, {} s",
        path.display(),
        reference.width,
        reference.height,
        get("lucent.spp"),
        get("lucent.seed"),
        get("lucent.model"),
        get("lucent.seconds")
    )
}

/// Measures `image` against `truth` for one row of the table.
fn compare(
    truth: &HdrImage,
    image: &HdrImage,
    label: String,
    against: &'static str,
    seconds: f64,
    (exposure, tone_map): (f32, ToneMap),
) -> anyhow::Result<Row> {
    let flip = imagediff::flip_hdr(truth, image, exposure, tone_map)?;
    let hdr = imagediff::hdr_metrics(truth, image)?;
    Ok(Row {
        label,
        against,
        flip,
        hdr,
        brightness: imagediff::mean_value(image) / imagediff::mean_value(truth).max(1e-12),
        seconds,
        image: tonemap_image(image, exposure, tone_map),
    })
}

/// Nearest-neighbour magnification by an integer factor.
fn magnify(img: &LdrImage, k: usize) -> LdrImage {
    LdrImage {
        width: img.width * k,
        height: img.height * k,
        pixels: (0..img.width * img.height * k * k)
            .map(|i| {
                let (x, y) = (i % (img.width * k), i / (img.width * k));
                img.pixels[(y / k) * img.width + x / k]
            })
            .collect(),
    }
}

/// White space between the images of a strip, in pixels.
const GAP: usize = 4;

/// The size of a strip of `columns` images of `(width, height)` pixels magnified `scale` times,
/// in two rows.
fn strip_size((width, height): (usize, usize), columns: usize, scale: u32) -> (usize, usize) {
    let scale = scale as usize;
    (
        columns * width * scale + (columns - 1) * GAP,
        2 * height * scale + GAP,
    )
}

/// Two rows: the reference and each row's image on top, black under the reference and each
/// image's FLIP heat map below, every image magnified `scale` times.
fn compose_strip(reference: &LdrImage, rows: &[Row], scale: u32) -> LdrImage {
    let (width, height) = strip_size((reference.width, reference.height), 1 + rows.len(), scale);
    let scale = scale as usize;
    let reference = &magnify(reference, scale);
    let (w, h) = (reference.width, reference.height);
    let gap = GAP;
    let mut strip = LdrImage {
        width,
        height,
        pixels: vec![[255, 255, 255]; width * height],
    };
    let black = LdrImage {
        width: w,
        height: h,
        pixels: vec![[0, 0, 0]; w * h],
    };
    let mut paste = |img: &LdrImage, column: usize, row: usize| {
        let (x0, y0) = (column * (w + gap), row * (h + gap));
        for y in 0..h {
            for x in 0..w {
                strip.pixels[(y0 + y) * strip.width + x0 + x] = img.pixels[y * w + x];
            }
        }
    };
    paste(reference, 0, 0);
    paste(&black, 0, 1);
    for (i, r) in rows.iter().enumerate() {
        paste(&magnify(&r.image, scale), i + 1, 0);
        paste(&magnify(&r.flip.heat_map, scale), i + 1, 1);
    }
    strip
}

/// The images folder as seen from the page's folder (both given relative to the same root).
fn relative_link(page: &Path, images: &Path) -> String {
    let page_dir = page.parent().unwrap_or(Path::new(""));
    match images.strip_prefix(page_dir) {
        Ok(rest) => rest.display().to_string(),
        Err(_) => images.display().to_string(),
    }
}

/// The page; `minutes` is how long the run that measured it took.
fn render_page(
    args: &Args,
    adapter: &str,
    reports: &[SceneReport],
    image_link: &str,
    minutes: f64,
) -> String {
    let mut p = String::new();
    let samples: Vec<String> = args.samples.iter().map(u32::to_string).collect();
    let standard = if args.model_reference_spp > 0 {
        format!(
            "The committed references use the directional dipole. For the standard dipole and the\n\
             tabulated model a reference of the same scene is rendered with `lucent reference --model\n\
             standard` (`tabulated`) at {} spp: its row against the directional reference is the\n\
             difference between the models alone, and the model's real-time row is measured against it.\n",
            args.model_reference_spp
        )
    } else {
        "The references use the directional dipole, so the rows of the other models measure the\n\
         difference between the models plus the real-time approximations.\n"
            .to_string()
    };
    let _ = writeln!(
        p,
        "# Quality: the real-time renderer against the offline reference\n\n\
         <!-- Generated by `lucent quality` (tools/src/cmd/quality/); edit the generator, not this page. -->\n\n\
         Each scene's real-time image is compared with an offline reference of the same scene, camera,\n\
         lights and BSSRDF (`lucent reference`: exact visibility, the whole surface integrated, no light\n\
         maps, no radiance-map directions, no disk truncation; `tests/reference/README.md` says how each\n\
         was made). Regenerate this page and its images from the workspace root with\n\n\
         ```sh\n\
         cargo run -p lucent-tools -- quality --samples {} --converged-samples {} --converged-frames {} \\\n    \
         --model-reference-spp {} --radiance-size {} --light-size {}\n\
         ```\n\n\
         (this run took {minutes:.0} minutes on two CPU cores shared with other jobs; the defaults\n\
         take longer). Real-time settings: the scene's own, except the size (the reference's),\n\
         W_s = {}, W_l = {}, and N and frames as in each row: N = {} in one frame each, then N = {}\n\
         accumulated over {} frames (a fresh rotation of the sample pattern per frame) with each\n\
         BSSRDF model. Adapter: {adapter}.\n\n{standard}",
        samples.join(","),
        args.converged_samples,
        args.converged_frames,
        args.model_reference_spp,
        args.radiance_size,
        args.light_size,
        args.radiance_size,
        args.light_size,
        samples.join(", "),
        args.converged_samples,
        args.converged_frames,
    );
    p.push_str(
        "## How to read the figures\n\n\
         - **FLIP** (NVIDIA, Andersson et al. 2020) models how different two images look to a viewer at\n  \
         67 pixels per degree; per pixel in [0, 1], 0 = indistinguishable. Both images go through the\n  \
         scene's tone curve first (`lucent_engine::tonemap`). Mean, 95th and 99th percentile over the pixels.\n\
         - **RMSE**, **relMSE** (`mean((img - ref)^2 / (ref^2 + 0.01))`) and **PSNR** (peak = the\n  \
         reference's brightest channel) are taken on the linear HDR values, all pixels and channels.\n\
         - **Brightness** is the image's mean value over the reference's: a normalisation error (a wrong\n  \
         estimator weight, a missing Fresnel factor) shows here first.\n\
         - The noise left in a reference adds to every figure of its scene (`tests/reference/README.md`\n  \
         gives its residual RMSE); compare the rows of one scene with each other.\n\
         - Times are wall-clock seconds of the whole render (set-up included) on the adapter above, or\n  \
         on the CPU for a reference; they are not frame times (`lucent bench` measures those).\n\n\
         Images: top row the reference, then one column per row of the table; bottom row the FLIP\n\
         heat map of each against the reference of its row (black = no visible difference, yellow =\n\
         large).\n\n",
    );
    p.push_str(
        "## Summary\n\nFLIP mean of the converged real-time images and of the model difference.\n\n\
         | scene | directional, real-time vs reference | standard, real-time vs its reference | tabulated, real-time vs its reference | standard vs directional (model) | tabulated vs directional (model) |\n\
         |---|---|---|---|---|---|\n",
    );
    for r in reports {
        let find = |pred: &dyn Fn(&Row) -> bool| {
            r.rows
                .iter()
                .find(|row| pred(row))
                .map(|row| format!("{:.4}", row.flip.mean))
                .unwrap_or_else(|| "-".into())
        };
        let _ = writeln!(
            p,
            "| {} | {} | {} | {} | {} | {} |",
            r.name,
            find(&|row| row.label.starts_with("directional dipole,")),
            find(&|row| row.label.starts_with("standard dipole,")),
            find(&|row| row.label.starts_with("tabulated model,")),
            find(&|row| row.label.starts_with("standard dipole reference")),
            find(&|row| row.label.starts_with("tabulated model reference")),
        );
    }
    p.push('\n');
    for r in reports {
        let _ = writeln!(p, "## {}\n\nReference: {}\n", r.name, r.reference_note);
        p.push_str(
            "| image | against | FLIP mean | FLIP p95 | FLIP p99 | RMSE | relMSE | PSNR (dB) | brightness | time (s) |\n\
             |---|---|---|---|---|---|---|---|---|---|\n",
        );
        for row in &r.rows {
            let _ = writeln!(
                p,
                "| {} | {} | {:.4} | {:.4} | {:.4} | {:.5} | {:.5} | {:.2} | {:.3} | {:.1} |",
                row.label,
                row.against,
                row.flip.mean,
                row.flip.p95,
                row.flip.p99,
                row.hdr.rmse,
                row.hdr.rel_mse,
                row.hdr.psnr,
                row.brightness,
                row.seconds
            );
        }
        let labels: Vec<&str> = std::iter::once("reference")
            .chain(r.rows.iter().map(|row| row.label.as_str()))
            .collect();
        let _ = writeln!(
            p,
            "\n![{}: {}]({}/{})\n\nColumns: {}.\n",
            r.name,
            labels.join(" | "),
            image_link,
            strip_name(&r.name),
            labels.join("; ")
        );
    }
    p
}

/// The static part of the page: how the image tests work and how to bless new golden images.
const GOLDEN_SECTION: &str = "\
## Image tests

- `cargo test -p lucent-tests --test quality` renders the reference scenes with the real-time
  renderer at the references' size (N = 32 over 4 frames, W_s = 256, W_l = 512: nearly the
  converged figures above at a fraction of the time) and asserts a FLIP mean below a per-scene
  threshold (a table in `tests/tests/quality.rs`, measured with a margin) and a mean brightness
  within 3 % of the reference.
- `cargo test -p lucent-tests --test golden` renders every scene in `content/scenes/` at 128 x 128
  (W_s = W_l = 128, N = 16, 16 frames, fixed seed) and compares it with `tests/golden/<scene>.png`
  by FLIP mean and 99th percentile thresholds (a table in `tests/tests/golden.rs`; scenes not in it
  get a default). Each threshold is set from measurement, about twice the FLIP between two renders
  that differ only in their seed, and the test also checks that a 25 % brighter image would fail it,
  so the thresholds stay tight enough to catch a normalisation error.
- On a failure the test writes `target/golden/<scene>-actual.png` and
  `target/golden/<scene>-difference.png` (FLIP heat map) and names them in its message.
- A scene without a golden image fails the test: goldens are never created silently.
- After an intended change to the renderer or a scene, look at the actual images, then regenerate
  every golden image and commit them:

  ```sh
  LUCENT_BLESS=1 cargo test -p lucent-tests --test golden
  git add tests/golden
  ```
- Any two images can be compared by hand with `lucent diff expected.png actual.png --out heat.png`
  (EXR pairs also get RMSE, relative MSE and PSNR); `--max-mean F` and `--max-p99 F` make it exit
  with status 1 when exceeded, for scripts and CI.
";
