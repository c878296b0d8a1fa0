//! Golden-image regression tests: every scene in `content/scenes/` is rendered by the real-time
//! renderer at a small size with a fixed seed, tone mapped, and compared with
//! `tests/golden/<scene>.png` by NVIDIA FLIP against per-scene thresholds.
//!
//! On a failure the actual image and the FLIP heat map are written to
//! `target/golden/<scene>-actual.png` and `target/golden/<scene>-difference.png`, and the panic
//! message says so. A missing golden image fails the test (it is never created silently).
//! After an intended change, look at the actual images, then regenerate the goldens with
//!
//! ```text
//! LUCENT_BLESS=1 cargo test -p lucent-tests --test golden
//! ```
//!
//! and commit `tests/golden/`. docs/QUALITY.md describes the procedure.

use lucent_engine::gpu::context::GpuContext;
use lucent_engine::imagediff::flip_ldr;
use lucent_engine::tonemap::tonemap_image;
use lucent_engine::world::Scene;
use lucent_formats::image::{HdrImage, read_png, write_png};
use std::path::{Path, PathBuf};

/// Image width and height. Small, so that all scenes together render on lavapipe on two cores
/// in well under a minute.
const SIZE: u32 = 128;
/// W_s and W_l: enough texels for a 128-pixel view of each object.
const MAP_SIZE: u32 = 128;
/// N per frame and frames accumulated: a little noise remains, which the thresholds allow for.
const SAMPLES: u32 = 16;
const FRAMES: u32 = 16;
const SEED: u64 = 20261214;

/// The seed, unless `LUCENT_GOLDEN_SEED` overrides it: rendering with another seed and reading the
/// FLIP figures printed (`-- --nocapture`) is how the thresholds below are measured.
fn seed() -> u64 {
    match std::env::var("LUCENT_GOLDEN_SEED") {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("LUCENT_GOLDEN_SEED = {v:?} is not a whole number")),
        Err(_) => SEED,
    }
}

/// A golden comparison passes when the FLIP mean and 99th percentile are at most these.
#[derive(Clone, Copy, Debug)]
struct Threshold {
    mean: f32,
    p99: f32,
}

/// Per-scene thresholds, keyed by file stem. Each was set from measurement (see docs/QUALITY.md):
/// about twice the FLIP between two renders that differ only in the seed, i.e. above what a
/// different GPU's rounding can cause, far below what a wrong weight or a lost term causes.
/// Measured on lavapipe at commit 844b10a (seeds 2 and 3 against the goldens of the default
/// seed): FLIP mean / p99 in the comments.
const THRESHOLDS: &[(&str, Threshold)] = &[
    // 0.0039-0.0043 / 0.040-0.046
    ("bunny_potato", t(0.009, 0.095)),
    // 0.0086-0.0088 / 0.049-0.051
    ("dragon_ketchup", t(0.018, 0.105)),
    // 0.0151-0.0153 / 0.096-0.097 (its 16 lights share N, so each frame is noisier)
    ("env_studio", t(0.031, 0.195)),
    // 0.0076-0.0077 / 0.056-0.057
    ("marble_bunny", t(0.016, 0.115)),
    // 0.0052 / 0.044
    ("point_lit", t(0.011, 0.09)),
    // 0.0056-0.0057 / 0.051-0.052
    ("shadow", t(0.012, 0.105)),
    // 0.0099-0.0103 / 0.042-0.043
    ("sphere_grapefruit", t(0.021, 0.09)),
    // 0.0138-0.0140 / 0.071
    ("sphere_potato", t(0.028, 0.145)),
    // Measured at the atlas's introduction (seed 2 against the golden of the default seed):
    // 0.0037 / 0.047.
    ("still_life16", t(0.008, 0.095)),
];

const fn t(mean: f32, p99: f32) -> Threshold {
    Threshold { mean, p99 }
}

/// For scenes not in [`THRESHOLDS`] yet: about the noisiest measured scene's figures.
const DEFAULT_THRESHOLD: Threshold = t(0.028, 0.145);

/// A brightness error this large must fail every scene's thresholds; otherwise the thresholds
/// are too loose to catch a normalisation bug and the test says so.
const SENSITIVITY_EXPOSURE: f32 = 1.25;

/// `target/golden/`, found from the temporary folder Cargo gives integration tests.
fn output_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("CARGO_TARGET_TMPDIR is target/tmp")
        .join("golden")
}

fn threshold(name: &str) -> Threshold {
    THRESHOLDS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .unwrap_or(DEFAULT_THRESHOLD)
}

fn scenes() -> Vec<PathBuf> {
    let scenes = lucent_tests::content_scenes();
    assert!(
        !scenes.is_empty(),
        "no scenes (*.ron) in content/scenes: nothing to test"
    );
    scenes
}

/// Loads a scene with the golden settings applied over its own.
fn load_small(path: &Path) -> Scene {
    let mut scene =
        Scene::load(path).unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
    let s = &mut scene.settings;
    s.size = (SIZE, SIZE);
    s.radiance_size = MAP_SIZE;
    s.light_size = MAP_SIZE;
    s.samples = SAMPLES;
    s.frames = FRAMES;
    s.seed = seed();
    scene
}

fn render(ctx: &GpuContext, scene: &Scene) -> HdrImage {
    lucent_engine::gpu::render_headless(ctx, scene, FRAMES, &mut |_| {})
        .unwrap_or_else(|e| panic!("{}: render failed: {e}", scene.file.path.display()))
}

/// Compares one scene; returns a failure message or None.
fn check(ctx: &GpuContext, path: &Path, bless: bool) -> Option<String> {
    let name = path
        .file_stem()
        .expect("scene files have names")
        .to_string_lossy()
        .into_owned();
    let scene = load_small(path);
    let (exposure, tone_map) = (scene.settings.exposure, scene.settings.tone_map);
    let hdr = render(ctx, &scene);
    let actual = tonemap_image(&hdr, exposure, tone_map);
    let golden = lucent_tests::workspace_root()
        .join("tests/golden")
        .join(format!("{name}.png"));
    let out = output_dir();
    let actual_path = out.join(format!("{name}-actual.png"));
    let diff_path = out.join(format!("{name}-difference.png"));
    if bless {
        std::fs::create_dir_all(golden.parent().expect("golden path has a folder"))
            .expect("tests/golden is creatable");
        write_png(&golden, &actual).unwrap_or_else(|e| panic!("blessing {name}: {e}"));
        eprintln!("blessed {}", golden.display());
        return None;
    }
    std::fs::create_dir_all(&out).expect("target/golden is creatable");
    if !golden.is_file() {
        write_png(&actual_path, &actual).expect("target/golden is writable");
        return Some(format!(
            "{name}: no golden image {}; the render is in {}. If it looks right, bless it: \
             LUCENT_BLESS=1 cargo test -p lucent-tests --test golden",
            golden.display(),
            actual_path.display()
        ));
    }
    let expected = read_png(&golden).unwrap_or_else(|e| panic!("{e}"));
    let t = threshold(&name);
    let flip = match flip_ldr(&expected, &actual) {
        Ok(f) => f,
        Err(e) => {
            write_png(&actual_path, &actual).expect("target/golden is writable");
            return Some(format!(
                "{name}: {e} (golden {}, actual {}); re-bless after a size change",
                golden.display(),
                actual_path.display()
            ));
        }
    };
    // The thresholds must be able to fail: a 25 % brightness error has to exceed them.
    let brighter = tonemap_image(&hdr, exposure * SENSITIVITY_EXPOSURE, tone_map);
    let sens = flip_ldr(&expected, &brighter).expect("same size as the render above");
    eprintln!(
        "{name}: FLIP mean {:.5} (max {}), p99 {:.5} (max {}); {SENSITIVITY_EXPOSURE} x brighter: mean {:.5}, p99 {:.5}",
        flip.mean, t.mean, flip.p99, t.p99, sens.mean, sens.p99
    );
    if flip.mean > t.mean || flip.p99 > t.p99 {
        write_png(&actual_path, &actual).expect("target/golden is writable");
        write_png(&diff_path, &flip.heat_map).expect("target/golden is writable");
        return Some(format!(
            "{name}: FLIP mean {:.5} (threshold {}), p99 {:.5} (threshold {}) against {}; \
             actual image: {}, heat map: {}",
            flip.mean,
            t.mean,
            flip.p99,
            t.p99,
            golden.display(),
            actual_path.display(),
            diff_path.display()
        ));
    }
    // Stale outputs of an earlier failure would mislead whoever looks in target/golden.
    let _ = std::fs::remove_file(&actual_path);
    let _ = std::fs::remove_file(&diff_path);
    if sens.mean <= t.mean && sens.p99 <= t.p99 {
        return Some(format!(
            "{name}: thresholds (mean {}, p99 {}) are too loose: a {} x brighter image passes \
             them (mean {:.5}, p99 {:.5}); tighten them in tests/tests/golden.rs",
            t.mean, t.p99, SENSITIVITY_EXPOSURE, sens.mean, sens.p99
        ));
    }
    None
}

#[test]
fn scenes_match_their_golden_images() {
    let bless = std::env::var_os("LUCENT_BLESS").is_some_and(|v| v == "1");
    let ctx = GpuContext::new_headless().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", ctx.adapter_name());
    let failures: Vec<String> = scenes()
        .iter()
        .filter_map(|p| check(&ctx, p, bless))
        .collect();
    assert!(
        failures.is_empty(),
        "{} golden comparison(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
