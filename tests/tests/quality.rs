//! Quality against the reference: converged real-time renders of the reference scenes must be
//! close to the committed offline references in `tests/reference/` (made by `lucent reference`,
//! their spp and time in the EXR metadata), by FLIP mean and by mean brightness.
//!
//! The FLIP thresholds were set from measurement with a margin (docs/QUALITY.md has the figures);
//! the brightness check catches a gross normalisation error (a wrong estimator weight, a missing
//! Fresnel factor), which changes the mean by far more than a few percent.

use lucent_engine::gpu::context::GpuContext;
use lucent_engine::imagediff::{flip_hdr, mean_value};
use lucent_engine::world::Scene;
use lucent_formats::image::{read_exr, write_png};
use std::path::Path;

/// One reference comparison.
struct Case {
    /// Scene file stem: the scene is `content/scenes/<name>.ron`, the reference
    /// `tests/reference/<name>.exr`.
    name: &'static str,
    /// Largest acceptable FLIP mean of the tone-mapped images.
    max_flip_mean: f32,
}

/// FLIP thresholds: the measured figure times 1.5, a margin for other adapters and seeds that is
/// still far below what a visible error costs (the standard dipole scores 0.18 on sphere_potato).
const CASES: &[Case] = &[
    // Measured 0.0140 on lavapipe (2026-12-14).
    Case {
        name: "sphere_potato",
        max_flip_mean: 0.021,
    },
    // Measured 0.0118 on lavapipe (2026-12-14).
    Case {
        name: "sphere_grapefruit",
        max_flip_mean: 0.018,
    },
    // Measured 0.0081 on lavapipe (2026-12-14).
    Case {
        name: "bunny_potato",
        max_flip_mean: 0.013,
    },
    // Measured 0.0210 on lavapipe (2026-12-14).
    Case {
        name: "dragon_ketchup",
        max_flip_mean: 0.032,
    },
];

/// Real-time and reference mean values must agree within this fraction.
const BRIGHTNESS_TOLERANCE: f64 = 0.03;

/// Converged real-time settings: enough samples that noise is small next to the thresholds, few
/// enough that all four scenes render in well under a minute on lavapipe.
const SAMPLES: u32 = 32;
const FRAMES: u32 = 4;
const RADIANCE_SIZE: u32 = 256;
const LIGHT_SIZE: u32 = 512;

#[test]
fn converged_real_time_images_match_the_references() {
    let ctx = GpuContext::new_headless().unwrap_or_else(|e| panic!("{e}"));
    let out = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("CARGO_TARGET_TMPDIR is target/tmp")
        .join("quality");
    std::fs::create_dir_all(&out).expect("target/quality is creatable");
    let mut failures = Vec::new();
    for case in CASES {
        let ws = lucent_tests::workspace_root();
        let reference_path = ws
            .join("tests/reference")
            .join(format!("{}.exr", case.name));
        let reference = read_exr(&reference_path).unwrap_or_else(|e| {
            panic!(
                "{e}: make it with `lucent reference content/scenes/{}.ron -o {}`",
                case.name,
                reference_path.display()
            )
        });
        let scene_path = ws.join("content/scenes").join(format!("{}.ron", case.name));
        let mut scene = Scene::load(&scene_path).unwrap_or_else(|e| panic!("{e}"));
        let s = &mut scene.settings;
        s.size = (reference.width as u32, reference.height as u32);
        s.samples = SAMPLES;
        s.frames = FRAMES;
        s.radiance_size = RADIANCE_SIZE;
        s.light_size = LIGHT_SIZE;
        let (exposure, tone_map) = (s.exposure, s.tone_map);
        let rt = lucent_engine::gpu::render_headless(&ctx, &scene, FRAMES, &mut |_| {})
            .unwrap_or_else(|e| panic!("{}: {e}", scene_path.display()));
        let flip = flip_hdr(&reference, &rt, exposure, tone_map)
            .unwrap_or_else(|e| panic!("{}: {e}", case.name));
        let ratio = mean_value(&rt) / mean_value(&reference);
        eprintln!(
            "{}: FLIP mean {:.4} (max {}), p99 {:.4}; brightness real-time / reference = {:.4}",
            case.name, flip.mean, case.max_flip_mean, flip.p99, ratio
        );
        let mut problems = Vec::new();
        if flip.mean > case.max_flip_mean {
            problems.push(format!(
                "FLIP mean {:.4} exceeds {}",
                flip.mean, case.max_flip_mean
            ));
        }
        if (ratio - 1.0).abs() > BRIGHTNESS_TOLERANCE {
            problems.push(format!(
                "mean brightness differs by {:+.1} % (real-time / reference = {ratio:.4}; allowed {} %)",
                (ratio - 1.0) * 100.0,
                BRIGHTNESS_TOLERANCE * 100.0
            ));
        }
        if !problems.is_empty() {
            let actual = out.join(format!("{}-actual.png", case.name));
            let diff = out.join(format!("{}-difference.png", case.name));
            let expected = out.join(format!("{}-reference.png", case.name));
            let tm = |img| lucent_engine::tonemap::tonemap_image(img, exposure, tone_map);
            write_png(&actual, &tm(&rt)).expect("target/quality is writable");
            write_png(&expected, &tm(&reference)).expect("target/quality is writable");
            write_png(&diff, &flip.heat_map).expect("target/quality is writable");
            failures.push(format!(
                "{}: {}; images: {}, {}, {}",
                case.name,
                problems.join("; "),
                expected.display(),
                actual.display(),
                diff.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
