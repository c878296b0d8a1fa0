//! `lucent import-env`: turns an equirectangular EXR environment map into the directional
//! lights a scene's `Environment` light reads. The work on the pixels is
//! `lucent_engine::envimport`'s; this command reads the map, writes the light list and the
//! preview by the output rule (`lucent_formats::atomic`), and names the file and the flag in the
//! importer's errors. `--compare` prints both weightings' irradiance errors for maps; `--bench`
//! times imports.

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use lucent_engine::envimport::{self, EnvMap, ImportError, Options, Progress};
use lucent_formats::atomic::{self, Kind};
use lucent_formats::envlights::{EnvironmentLights, Method};
use lucent_formats::image::HdrImage;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How each light's irradiance is chosen.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// E = L / (count pdf): every draw carries the same luminance.
    Importance,
    /// E = radiant power of the texels nearer to the light than to any other (exact total).
    Voronoi,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Importance => Method::Importance,
            MethodArg::Voronoi => Method::Voronoi,
        }
    }
}

fn default_method() -> MethodArg {
    match envimport::DEFAULT_METHOD {
        Method::Importance => MethodArg::Importance,
        Method::Voronoi => MethodArg::Voronoi,
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// Equirectangular EXR map(s) (+y up, the map's centre looks along +z; see docs/ENVIRONMENT.md).
    /// Exactly one unless --compare.
    pub maps: Vec<PathBuf>,
    /// Output light list (RON), written atomically; never the input.
    #[arg(short = 'o', long = "out", visible_alias = "output", value_name = "RON", required_unless_present_any = ["compare", "bench"])]
    pub output: Option<PathBuf>,
    /// Number of directions drawn (draws landing in the same texel merge into one light).
    #[arg(long, default_value_t = 16)]
    pub count: usize,
    /// Seed of the low-discrepancy points; the same seed gives the same lights.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Light weighting; the default had the lower irradiance error on the shipped maps.
    #[arg(long, value_enum, default_value_t = default_method())]
    pub method: MethodArg,
    /// Lloyd relaxation steps for voronoi weights: each moves every light to the luminance-weighted
    /// centre of its region (more even lights, lower error on diffuse maps).
    #[arg(long, default_value_t = envimport::DEFAULT_RELAX)]
    pub relax: u32,
    /// Accept maps that are not twice as wide as tall.
    #[arg(long)]
    pub allow_aspect: bool,
    /// Also write a PNG of the tone-mapped map with the lights and their regions marked.
    #[arg(long)]
    pub preview: Option<PathBuf>,
    /// Print the irradiance error of every weighting for each map instead of writing lights.
    #[arg(long, conflicts_with_all = ["output", "preview", "bench"])]
    pub compare: bool,
    /// Time the import of a synthetic 1024 x 512 and 8192 x 4096 map and print the figures.
    #[arg(long, conflicts_with_all = ["output", "preview", "compare"])]
    pub bench: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let options = Options {
        count: args.count,
        seed: args.seed,
        method: args.method.into(),
        relax: args.relax,
    };
    if args.bench {
        return bench(&options);
    }
    if args.compare {
        anyhow::ensure!(!args.maps.is_empty(), "--compare needs at least one map");
        return compare(&args, &options);
    }
    let [input] = args.maps.as_slice() else {
        anyhow::bail!(
            "expected exactly one input map, got {} (use --compare for several)",
            args.maps.len()
        );
    };
    let job = FileJob {
        input: input.clone(),
        output: args.output.clone().expect("clap requires --out here"),
        preview: args.preview.clone(),
        allow_aspect: args.allow_aspect,
        options,
    };
    let bar = progress_bar();
    let result = import_file(&job, &|stage, done, total| {
        bar.set_message(stage);
        bar.set_length(total);
        bar.set_position(done);
    });
    bar.finish_and_clear();
    let file = result?;
    if file.negative_pixels > 0 {
        let [r, g, b] = file.negative_energy_change.map(|v| 100.0 * v);
        eprintln!(
            "warning: {}: {} pixels have negative values (ringing); clamping them would add {r:+.3} %, {g:+.3} %, {b:+.3} % (R, G, B) to the map's energy, so each channel was scaled back to its signed total",
            input.display(),
            file.negative_pixels
        );
    }
    println!(
        "{}: {} lights ({:?}, seed {}) -> {}",
        input.display(),
        file.lights.len(),
        file.method,
        file.seed,
        job.output.display()
    );
    println!(
        "  total {:?}, lights {:?}; {} invalid pixels read as zero",
        file.total, file.lights_total, file.invalid_pixels
    );
    println!(
        "  irradiance error over 26 normals: mean {:.2} %, max {:.2} %, RMS/mean {:.2} %",
        100.0 * file.error.mean_relative,
        100.0 * file.error.max_relative,
        100.0 * file.error.rms_normalised
    );
    if let Some(p) = &job.preview {
        println!("  preview {}", p.display());
    }
    Ok(())
}

fn progress_bar() -> ProgressBar {
    let bar = super::progress_bar(1);
    bar.set_style(
        ProgressStyle::with_template("{spinner} {msg:>10} [{bar:40}] {pos}/{len}")
            .expect("the progress template is valid")
            .progress_chars("=> "),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

fn compare(args: &Args, options: &Options) -> anyhow::Result<()> {
    let variants = [
        ("importance", Method::Importance, 0),
        ("voronoi", Method::Voronoi, 0),
        ("voronoi relax 2", Method::Voronoi, 2),
        ("voronoi relax 8", Method::Voronoi, 8),
        ("voronoi relax 16", Method::Voronoi, 16),
    ];
    println!(
        "count {}, seed {}: RMS over the 26 cube normals of (E_lights - E) / mean E, mean and max |E_lights - E| / E, total error",
        options.count, options.seed
    );
    println!(
        "{:<12} {:<16} {:>7} {:>8} {:>8} {:>10} {:>7}",
        "map", "method", "lights", "rms %", "mean %", "max %", "total %"
    );
    for path in &args.maps {
        let map = read_map(path, args.allow_aspect)?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        for (label, method, relax) in variants {
            let o = Options {
                method,
                relax,
                ..*options
            };
            let r = envimport::import(&map, &o, &|_, _, _| {}).map_err(|e| explain(path, e))?;
            let lt = r.lights_total();
            let total_err = (0..3)
                .map(|k| ((lt[k] - r.total[k]) / r.total[k]).abs())
                .fold(0.0, f64::max);
            println!(
                "{:<12} {:<16} {:>7} {:>8.2} {:>8.2} {:>10.2} {:>7.3}",
                name,
                label,
                r.lights.len(),
                100.0 * r.error.rms_normalised,
                100.0 * r.error.mean_relative,
                100.0 * r.error.max_relative,
                100.0 * total_err
            );
        }
    }
    Ok(())
}

/// A sky-like synthetic map: a horizon gradient, a textured ground, and a small bright sun.
fn synthetic(width: usize, height: usize) -> HdrImage {
    let mut img = HdrImage::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let u = (x as f32 + 0.5) / width as f32;
            let v = (y as f32 + 0.5) / height as f32;
            let d = lucent_formats::envlights::uv_to_direction(u, v);
            let sun = [0.5f32, 0.6, 0.62];
            let n = (sun[0] * sun[0] + sun[1] * sun[1] + sun[2] * sun[2]).sqrt();
            let cos_sun = (d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]) / n;
            let p = if d[1] > 0.0 {
                let sky = 0.3 + 0.7 * d[1];
                [0.4 * sky, 0.6 * sky, 1.0 * sky]
            } else {
                let t = 0.2 + 0.05 * ((40.0 * u).sin() * (25.0 * v).cos());
                [t, 0.8 * t, 0.6 * t]
            };
            img.pixels[y * width + x] = if cos_sun > 0.99996 {
                [5.0e4, 4.5e4, 4.0e4]
            } else {
                p
            };
        }
    }
    img
}

/// Peak resident memory of this process so far, in MiB (Linux; None elsewhere).
fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

fn bench(options: &Options) -> anyhow::Result<()> {
    let dir = std::env::temp_dir().join(format!("lucent-import-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    println!(
        "import-env benchmark: {} threads, count {}, build profile {}",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        options.count,
        if cfg!(debug_assertions) {
            "dev"
        } else {
            "release"
        }
    );
    println!(
        "{:<12} {:<11} {:>9} {:>10} {:>11} {:>10} {:>10}",
        "size", "method", "read s", "import s", "preview s", "total s", "peak MiB"
    );
    let result = (|| -> anyhow::Result<()> {
        for (w, h) in [(1024, 512), (8192, 4096)] {
            let path = dir.join(format!("synthetic_{w}x{h}.exr"));
            lucent_formats::image::write_exr(&path, &synthetic(w, h))?;
            for method in [Method::Importance, Method::Voronoi] {
                let o = Options { method, ..*options };
                let t0 = Instant::now();
                let map: EnvMap = read_map(&path, false)?;
                let t1 = Instant::now();
                // When each stage of the import started, for the breakdown line.
                let stages = std::sync::Mutex::new(Vec::<(&'static str, Instant)>::new());
                let r = envimport::import(&map, &o, &|stage, _, _| {
                    let mut s = stages.lock().expect("no stage callback panics");
                    if s.last().is_none_or(|(last, _)| *last != stage) {
                        s.push((stage, Instant::now()));
                    }
                })
                .map_err(|e| explain(&path, e))?;
                let t2 = Instant::now();
                let _ = envimport::preview(&map, &r.lights, 2048);
                let t3 = Instant::now();
                println!(
                    "{:<12} {:<11} {:>9.3} {:>10.3} {:>11.3} {:>10.3} {:>10}",
                    format!("{w}x{h}"),
                    format!("{method:?}").to_lowercase(),
                    (t1 - t0).as_secs_f64(),
                    (t2 - t1).as_secs_f64(),
                    (t3 - t2).as_secs_f64(),
                    (t3 - t0).as_secs_f64(),
                    peak_rss_mib()
                        .map(|m| format!("{m:.0}"))
                        .unwrap_or("?".into())
                );
                let stages = stages.into_inner().expect("no stage callback panics");
                let ends = stages.iter().skip(1).map(|(_, t)| *t).chain([t2]);
                let breakdown: Vec<String> = stages
                    .iter()
                    .zip(ends)
                    .map(|((name, t), end)| format!("{name} {:.3}", (end - *t).as_secs_f64()))
                    .collect();
                println!("{:<12} import stages (s): {}", "", breakdown.join(", "));
            }
            std::fs::remove_file(&path).with_context(|| format!("removing {}", path.display()))?;
        }
        Ok(())
    })();
    // Best effort: the folder is ours and only held the synthetic maps.
    let _ = std::fs::remove_dir_all(&dir);
    result
}

/// What `lucent import-env` asks for.
#[derive(Debug, Clone)]
struct FileJob {
    input: PathBuf,
    output: PathBuf,
    preview: Option<PathBuf>,
    allow_aspect: bool,
    options: Options,
}

/// Reads a map file into a sanitised [`EnvMap`], checking its aspect ratio unless allowed.
fn read_map(path: &Path, allow_aspect: bool) -> anyhow::Result<EnvMap> {
    let image = lucent_formats::image::read_exr(path)?;
    let map = EnvMap::new(image).map_err(|e| explain(path, e))?;
    if !allow_aspect {
        map.check_aspect().map_err(|e| explain(path, e))?;
    }
    Ok(map)
}

/// The whole import: every output checked before the map is read, then read, import, and write
/// the lights (and the preview), each atomically.
fn import_file(job: &FileJob, progress: Progress) -> anyhow::Result<EnvironmentLights> {
    job.options.check().map_err(|e| explain(&job.input, e))?;
    let inputs = std::slice::from_ref(&job.input);
    atomic::check_output(&job.output, &[Kind::LightList], inputs)?;
    if let Some(p) = &job.preview {
        atomic::check_output(p, &[Kind::Png], inputs)?;
        atomic::check_distinct(&[&job.output, p])?;
    }
    progress("reading", 0, 1);
    let map = read_map(&job.input, job.allow_aspect)?;
    let result =
        envimport::import(&map, &job.options, progress).map_err(|e| explain(&job.input, e))?;
    let file = result.to_file(&job.input, &map, &job.options);
    lucent_formats::envlights::save(&job.output, &file)?;
    if let Some(p) = &job.preview {
        progress("preview", 0, 1);
        lucent_formats::image::write_png(p, &envimport::preview(&map, &file.lights, 2048))?;
    }
    Ok(file)
}

/// The importer's error in this command's terms: a fault of the map names the map's file, a
/// value that came from a flag names the flag, and the aspect error the flag that allows it.
fn explain(map: &Path, e: ImportError) -> anyhow::Error {
    match e {
        ImportError::Aspect { .. } => anyhow::anyhow!(
            "{}: {e} (pass --allow-aspect to import it anyway)",
            map.display()
        ),
        ImportError::Count { .. } => anyhow::anyhow!("--count: {e}"),
        ImportError::Relax { .. } => anyhow::anyhow!("--relax: {e}"),
        ImportError::Empty { .. } | ImportError::Black { .. } | ImportError::TooBright { .. } => {
            anyhow::anyhow!("{}: {e}", map.display())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: Args,
    }

    fn parse(argv: &[&str]) -> Result<Args, clap::Error> {
        Cli::try_parse_from(std::iter::once("import-env").chain(argv.iter().copied()))
            .map(|c| c.args)
    }

    #[test]
    fn defaults_and_conflicts() {
        let a = parse(&["map.exr", "-o", "out.ron"]).expect("plain import parses");
        assert_eq!(a.count, 16);
        assert!(a.method == default_method() && a.relax == envimport::DEFAULT_RELAX);
        assert!(parse(&["map.exr"]).is_err(), "--out is required");
        assert!(parse(&["--compare", "a.exr", "b.exr"]).is_ok());
        assert!(parse(&["--compare", "a.exr", "-o", "x.ron"]).is_err());
        assert!(parse(&["--bench"]).is_ok());
        assert!(parse(&["--bench", "--compare"]).is_err());
        assert!(parse(&["map.exr", "-o", "x.ron", "--method", "sideways"]).is_err());
    }

    #[test]
    fn run_writes_a_loadable_light_list() {
        let dir =
            std::env::temp_dir().join(format!("lucent-import-env-cli-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let map = dir.join("sky.exr");
        lucent_formats::image::write_exr(&map, &synthetic(64, 32)).expect("write map");
        let out = dir.join("sky_lights.ron");
        let args = parse(&[
            map.to_str().expect("utf-8 temp path"),
            "-o",
            out.to_str().expect("utf-8 temp path"),
            "--method",
            "importance",
            "--count",
            "8",
        ])
        .expect("parses");
        run(args).expect("import runs");
        let env = lucent_formats::envlights::load(&out).expect("output loads");
        assert_eq!(env.method, Method::Importance);
        assert!(!env.lights.is_empty() && env.lights.len() <= 8);
        let missing = parse(&[
            map.to_str().expect("utf-8"),
            "-o",
            "/nonexistent-lucent/x.ron",
        ])
        .expect("parses");
        let e = run(missing).expect_err("missing folder");
        assert!(format!("{e:#}").contains("does not exist"), "{e:#}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    fn quiet(_: &'static str, _: u64, _: u64) {}

    fn temp_dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("lucent-import-env-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).expect("temp dir");
        d
    }

    fn job(dir: &Path, input: &Path) -> FileJob {
        FileJob {
            input: input.to_path_buf(),
            output: dir.join("lights.ron"),
            preview: None,
            allow_aspect: false,
            options: Options::default(),
        }
    }

    fn write_map(path: &Path, image: &HdrImage) {
        lucent_formats::image::write_exr(path, image).expect("write map");
    }

    #[test]
    fn file_import_writes_lights_and_preview() {
        let dir = temp_dir("file");
        let input = dir.join("sky.exr");
        write_map(&input, &synthetic(128, 64));
        let mut j = job(&dir, &input);
        j.preview = Some(dir.join("preview.png"));
        let file = import_file(&j, &quiet).expect("import");
        let back = lucent_formats::envlights::load(&j.output).expect("written file loads");
        assert_eq!(back, file);
        assert_eq!(back.source, input);
        assert!(!back.lights.is_empty() && back.lights.len() <= 16);
        let png = lucent_formats::image::read_png(&dir.join("preview.png")).expect("preview");
        assert_eq!((png.width, png.height), (128, 64));
        // Each light is marked by a yellow dot at its direction.
        for l in &back.lights {
            let (u, v) = lucent_formats::envlights::direction_to_uv(l.direction);
            let x = ((u * 128.0) as usize).min(127);
            let y = ((v * 64.0) as usize).min(63);
            assert_eq!(png.pixels[y * 128 + x], [255, 230, 0], "no marker at {l:?}");
        }
        // Region outlines are drawn.
        assert!(png.pixels.contains(&[0, 255, 255]));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn not_an_exr_or_truncated_names_the_file() {
        let dir = temp_dir("badexr");
        let fake = dir.join("fake.exr");
        std::fs::write(&fake, b"not an exr at all").expect("write");
        let e = import_file(&job(&dir, &fake), &quiet)
            .unwrap_err()
            .to_string();
        assert!(e.contains("fake.exr") && e.contains("EXR"), "{e}");
        let good = dir.join("good.exr");
        write_map(&good, &synthetic(64, 32));
        let bytes = std::fs::read(&good).expect("read");
        let cut = dir.join("cut.exr");
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
        let e = import_file(&job(&dir, &cut), &quiet)
            .unwrap_err()
            .to_string();
        assert!(e.contains("cut.exr"), "{e}");
        assert!(
            !dir.join("lights.ron").exists(),
            "no output after a failed import"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn map_errors_name_the_file_and_the_flag() {
        let dir = temp_dir("errors");
        let wide = dir.join("wide.exr");
        write_map(&wide, &synthetic(96, 32));
        let e = import_file(&job(&dir, &wide), &quiet)
            .unwrap_err()
            .to_string();
        for part in ["wide.exr", "96 x 32", "twice as wide", "--allow-aspect"] {
            assert!(e.contains(part), "`{part}` missing: {e}");
        }
        let mut j = job(&dir, &wide);
        j.allow_aspect = true;
        j.output = dir.join("wide_lights.ron");
        assert!(!import_file(&j, &quiet).expect("allowed").lights.is_empty());
        let black = dir.join("black.exr");
        let mut img = HdrImage::new(64, 32);
        img.pixels[5] = [-1.0; 3];
        write_map(&black, &img);
        let e = import_file(&job(&dir, &black), &quiet)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("black.exr") && e.contains("black everywhere"),
            "{e}"
        );
        let mut j = job(&dir, &black);
        j.options.count = 0;
        let e = import_file(&j, &quiet).unwrap_err().to_string();
        assert!(e.contains("--count") && e.contains("got 0"), "{e}");
        assert!(!dir.join("lights.ron").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn missing_output_folder_or_the_input_as_output_is_refused() {
        let dir = temp_dir("out");
        let input = dir.join("sky.exr");
        write_map(&input, &synthetic(64, 32));
        let mut j = job(&dir, &input);
        j.output = dir.join("missing").join("lights.ron");
        let e = import_file(&j, &quiet).unwrap_err().to_string();
        assert!(e.contains("does not exist") && e.contains("missing"), "{e}");
        assert!(!dir.join("missing").exists());
        let before = std::fs::read(&input).expect("read");
        let mut j = job(&dir, &input);
        j.output = dir.join(".").join("sky.exr");
        let e = import_file(&j, &quiet).unwrap_err().to_string();
        assert!(e.contains("is an input of this command"), "{e}");
        let mut j = job(&dir, &input);
        j.preview = Some(input.clone());
        assert!(import_file(&j, &quiet).is_err());
        assert_eq!(
            std::fs::read(&input).expect("read"),
            before,
            "the input was changed"
        );
        let entries = std::fs::read_dir(&dir).expect("dir").count();
        assert_eq!(entries, 1, "a refused import left files behind");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
