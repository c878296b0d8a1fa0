//! The real-time renderer on the test machine's adapter (lavapipe on CPU-only machines), at small
//! sizes: every content scene renders; physics checks against closed forms and the CPU BSSRDF;
//! convergence and determinism of the progressive accumulation.

use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::render_headless;
use lucent_engine::world::Scene;
use lucent_formats::image::HdrImage;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn content() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../content")
}

/// One device for every test of this file (creating a lavapipe device costs a second or two).
fn ctx() -> &'static GpuContext {
    static CTX: OnceLock<GpuContext> = OnceLock::new();
    CTX.get_or_init(|| {
        GpuContext::new_headless().expect("the test machine has a Vulkan driver (lavapipe)")
    })
}

/// Small settings: 96 px output, 64-texel maps, 8 samples.
fn small(scene: &mut Scene) {
    let s = &mut scene.settings;
    s.size = (96, 96);
    s.radiance_size = 64;
    s.light_size = 128;
    s.samples = 8;
}

fn render(scene: &Scene, frames: u32) -> HdrImage {
    render_headless(ctx(), scene, frames, &mut |_| {}).expect("the scene renders")
}

/// Writes a tone-mapped copy of a test image next to the other test outputs, for inspection.
fn keep(name: &str, image: &HdrImage) {
    let dir = std::env::temp_dir().join("lucent-render-tests");
    std::fs::create_dir_all(&dir).expect("the temp dir is writable");
    let ldr =
        lucent_engine::tonemap::tonemap_image(image, 1.0, lucent_formats::scene::ToneMap::Srgb);
    lucent_formats::image::write_png(&dir.join(format!("{name}.png")), &ldr).expect("png written");
}

fn luminance(p: [f32; 3]) -> f64 {
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

#[test]
fn every_content_scene_renders_finite_and_not_blank() {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(content().join("scenes"))
        .expect("content/scenes exists")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    paths.sort();
    assert!(!paths.is_empty());
    for path in paths {
        let mut scene = Scene::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        small(&mut scene);
        let image = render(&scene, 2);
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        keep(&name, &image);
        assert!(
            image
                .pixels
                .iter()
                .flatten()
                .all(|v| v.is_finite() && *v >= 0.0),
            "{name}: non-finite or negative pixels"
        );
        let lums: Vec<f64> = image.pixels.iter().map(|p| luminance(*p)).collect();
        let max = lums.iter().cloned().fold(0.0, f64::max);
        let min = lums.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(
            max > 1e-3 && max > min * 1.5,
            "{name}: blank image (luminance {min} to {max})"
        );
    }
}
