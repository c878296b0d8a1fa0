//! `lucent diff`: measures how far a rendered image is from an expected one, with NVIDIA FLIP for
//! display images and RMSE, relative MSE and PSNR (plus FLIP after tone mapping) for EXR, and
//! optionally fails when a threshold is exceeded so that scripts and CI can gate on it.

use super::{parse_tone_map, tone_map_name};
use anyhow::{Context, bail};
use lucent_engine::imagediff::{self, FlipResult};
use lucent_formats::image::{read_exr, read_png, write_png};
use lucent_formats::scene::ToneMap;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The expected image (the reference), PNG or EXR.
    pub expected: PathBuf,
    /// The image to judge, in the same format and size as the expected one.
    pub actual: PathBuf,
    /// Write the FLIP error heat map here (PNG, magma colours: black = no visible difference).
    #[arg(long, value_name = "PNG")]
    pub out: Option<PathBuf>,
    /// Fail (exit status 1) when the FLIP mean error exceeds this value (0 to 1). Missing or
    /// unreadable images, or images that cannot be compared, exit with status 2.
    #[arg(long, value_name = "F")]
    pub max_mean: Option<f32>,
    /// Fail (exit status 1) when the 99th percentile of the FLIP error exceeds this value.
    #[arg(long, value_name = "F")]
    pub max_p99: Option<f32>,
    /// EXR only: linear scale applied to both images before tone mapping for FLIP [default: 1].
    #[arg(long, value_parser = super::parse_exposure)]
    pub exposure: Option<f32>,
    /// EXR only: tone curve applied before FLIP: `exp:GAMMA` (1 - exp(-x), then display gamma)
    /// or `srgb` (clamp, sRGB encoding) [default: the scenes' default, `exp:1.8`].
    #[arg(long, value_parser = parse_tone_map)]
    pub tone_map: Option<ToneMap>,
    /// Print the figures as one JSON object on stdout (`flip_mean`, `flip_p99`, ..., `rmse` for
    /// EXR, `passed`) instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Format {
    Png,
    Exr,
}

impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(match self {
            Format::Png => "a PNG image",
            Format::Exr => "an EXR image",
        })
    }
}

fn format_of(path: &Path) -> anyhow::Result<Format> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("png") => Ok(Format::Png),
        Some("exr") => Ok(Format::Exr),
        _ => bail!(
            "{}: unsupported image type (expected a .png or .exr file)",
            path.display()
        ),
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    for (flag, v) in [("--max-mean", args.max_mean), ("--max-p99", args.max_p99)] {
        if let Some(v) = v
            && !(0.0..=1.0).contains(&v)
        {
            bail!("{flag} {v} is outside FLIP's range 0 to 1");
        }
    }
    let (fe, fa) = (format_of(&args.expected)?, format_of(&args.actual)?);
    if fe != fa {
        bail!(
            "{} is {} but {} is {}: compare images of the same format (tone map the EXR with `lucent render` first)",
            args.expected.display(),
            fe,
            args.actual.display(),
            fa
        );
    }
    if fe == Format::Png && (args.exposure.is_some() || args.tone_map.is_some()) {
        bail!(
            "--exposure and --tone-map apply to EXR images only; {} and {} are already tone mapped",
            args.expected.display(),
            args.actual.display()
        );
    }
    let exposure = args.exposure.unwrap_or(1.0);
    let tone_map = args.tone_map.unwrap_or_default();
    if let Some(out) = &args.out {
        let inputs = [args.expected.clone(), args.actual.clone()];
        lucent_formats::atomic::check_output(out, &[lucent_formats::atomic::Kind::Png], &inputs)?;
    }
    let pair = || {
        format!(
            "comparing {} with {}",
            args.expected.display(),
            args.actual.display()
        )
    };
    let mut report = serde_json::json!({
        "expected": args.expected.display().to_string(),
        "actual": args.actual.display().to_string(),
    });
    let flip = match fe {
        Format::Png => {
            let expected = read_png(&args.expected)?;
            let actual = read_png(&args.actual)?;
            imagediff::flip_ldr(&expected, &actual).with_context(pair)?
        }
        Format::Exr => {
            let expected = read_exr(&args.expected)?;
            let actual = read_exr(&args.actual)?;
            let m = imagediff::hdr_metrics(&expected, &actual).with_context(pair)?;
            let (mean_expected, mean_actual) = (
                imagediff::mean_value(&expected),
                imagediff::mean_value(&actual),
            );
            if !args.json {
                println!("RMSE     {:.6}", m.rmse);
                println!("relMSE   {:.6}", m.rel_mse);
                println!("PSNR     {:.2} dB", m.psnr);
                println!("mean value {mean_expected:.6} expected, {mean_actual:.6} actual");
                println!(
                    "FLIP after tone map {}, exposure {exposure}:",
                    tone_map_name(tone_map)
                );
            }
            report["rmse"] = m.rmse.into();
            report["rel_mse"] = m.rel_mse.into();
            report["psnr_db"] = m.psnr.into();
            report["mean_expected"] = mean_expected.into();
            report["mean_actual"] = mean_actual.into();
            report["tone_map"] = tone_map_name(tone_map).into();
            report["exposure"] = exposure.into();
            imagediff::flip_hdr(&expected, &actual, exposure, tone_map).with_context(pair)?
        }
    };
    if let Some(out) = &args.out {
        write_png(out, &flip.heat_map)?;
        report["heat_map"] = out.display().to_string().into();
    }
    let verdict = check_thresholds(&flip, args.max_mean, args.max_p99);
    if args.json {
        for (key, v) in [
            ("flip_mean", flip.mean),
            ("flip_median", flip.median),
            ("flip_p95", flip.p95),
            ("flip_p99", flip.p99),
            ("flip_max", flip.max),
        ] {
            report[key] = v.into();
        }
        report["passed"] = verdict.is_ok().into();
        println!("{report}");
    } else {
        print_flip(&flip);
        if let Some(out) = &args.out {
            println!("heat map written to {}", out.display());
        }
    }
    verdict
}

fn print_flip(f: &FlipResult) {
    println!("FLIP mean   {:.6}", f.mean);
    println!("FLIP median {:.6}", f.median);
    println!("FLIP p95    {:.6}", f.p95);
    println!("FLIP p99    {:.6}", f.p99);
    println!("FLIP max    {:.6}", f.max);
}

fn check_thresholds(
    f: &FlipResult,
    max_mean: Option<f32>,
    max_p99: Option<f32>,
) -> anyhow::Result<()> {
    let mut failed = Vec::new();
    if let Some(t) = max_mean
        && f.mean > t
    {
        failed.push(format!("FLIP mean {:.6} exceeds --max-mean {t}", f.mean));
    }
    if let Some(t) = max_p99
        && f.p99 > t
    {
        failed.push(format!("FLIP p99 {:.6} exceeds --max-p99 {t}", f.p99));
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(super::Verdict(failed.join("; ")).into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thresholds_name_the_one_that_failed() {
        let f = FlipResult {
            mean: 0.1,
            median: 0.05,
            p95: 0.3,
            p99: 0.5,
            max: 0.9,
            heat_map: lucent_formats::image::LdrImage {
                width: 0,
                height: 0,
                pixels: Vec::new(),
            },
        };
        assert!(check_thresholds(&f, Some(0.2), Some(0.6)).is_ok());
        let e = check_thresholds(&f, Some(0.2), Some(0.4))
            .unwrap_err()
            .to_string();
        assert!(e.contains("--max-p99") && !e.contains("--max-mean"), "{e}");
        let e = check_thresholds(&f, Some(0.05), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--max-mean"), "{e}");
    }

    fn args(expected: &Path, actual: &Path) -> Args {
        Args {
            expected: expected.to_path_buf(),
            actual: actual.to_path_buf(),
            out: None,
            max_mean: None,
            max_p99: None,
            exposure: None,
            tone_map: None,
            json: false,
        }
    }

    fn grey(w: usize, h: usize, v: u8) -> lucent_formats::image::LdrImage {
        lucent_formats::image::LdrImage {
            width: w,
            height: h,
            pixels: vec![[v; 3]; w * h],
        }
    }

    #[test]
    fn run_writes_the_heat_map_and_fails_on_a_threshold_or_a_size_mismatch() {
        let dir = std::env::temp_dir().join(format!("lucent-diff-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b, c) = (dir.join("a.png"), dir.join("b.png"), dir.join("c.png"));
        write_png(&a, &grey(16, 16, 100)).unwrap();
        write_png(&b, &grey(16, 16, 160)).unwrap();
        write_png(&c, &grey(16, 8, 100)).unwrap();
        let heat = dir.join("heat.png");
        let mut ok = args(&a, &b);
        ok.out = Some(heat.clone());
        ok.max_mean = Some(1.0);
        run(ok).unwrap();
        assert_eq!(read_png(&heat).unwrap().width, 16);
        let mut strict = args(&a, &b);
        strict.max_mean = Some(0.01);
        let e = run(strict).unwrap_err().to_string();
        assert!(e.contains("exceeds --max-mean 0.01"), "{e}");
        let e = format!("{:#}", run(args(&a, &c)).unwrap_err());
        assert!(
            e.contains("a.png") && e.contains("c.png") && e.contains("16x16") && e.contains("16x8"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unknown_extension_is_an_error_naming_the_file() {
        let e = format_of(Path::new("shot.jpg")).unwrap_err().to_string();
        assert!(e.contains("shot.jpg") && e.contains(".png or .exr"), "{e}");
    }
}
