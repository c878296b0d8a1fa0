//! Textures on opaque surfaces: a card whose base colour is the content checker, facing the
//! camera under a light from behind the camera, shows every square of the checker at the
//! radiance a Lambertian surface of that colour has (irradiance x albedo / pi), in the
//! real-time image and the reference renderer's alike (both sample the texture the same way,
//! `lucent_formats::texture::Texture::sample` and `inc/texture.wgsl`).

use lucent_engine::gpu::render_headless;
use lucent_engine::reference::ReferenceOptions;
use lucent_engine::world::Scene;
use lucent_formats::image::HdrImage;
use lucent_formats::texture::{ColourSpace, load};
use lucent_tests::gpu;
use std::path::{Path, PathBuf};

const SIZE: u32 = 128;

fn content() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../content")
}

/// The card (meshes/card.obj turned to face +z) filling most of the view, lit head-on.
fn card_scene() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent-textures-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("the temp dir is writable");
    let text = format!(
        "Scene(
    unit_mm: 10.0,
    camera: (eye: (0.0, 0.0, 10.0), target: (0.0, 0.0, 0.0), fov_y_deg: 30.0),
    objects: [(
        name: \"card\",
        mesh: {:?},
        transform: (rotation_deg: (90.0, 0.0, 0.0), scale: 2.0),
        material: Opaque(albedo: (1.0, 1.0, 1.0), texture: {:?}),
    )],
    lights: [Directional(direction: (0.0, 0.0, 1.0), irradiance: 3.0)],
)",
        content().join("meshes/card.obj"),
        content().join("textures/checker.png"),
    );
    let path = dir.join("card.ron");
    std::fs::write(&path, text).expect("the scene is written");
    path
}

/// The mean of each channel over the 4 x 4 pixels at the centre of the checker square
/// (i, j) as it appears in the image (the card spans `lo..hi` pixels on both axes).
fn square_mean(image: &HdrImage, lo: f32, hi: f32, i: u32, j: u32) -> [f64; 3] {
    let cell = (hi - lo) / 8.0;
    let (cx, cy) = (lo + (i as f32 + 0.5) * cell, lo + (j as f32 + 0.5) * cell);
    let mut sum = [0.0; 3];
    for y in (cy as i32 - 2)..(cy as i32 + 2) {
        for x in (cx as i32 - 2)..(cx as i32 + 2) {
            let p = image.pixels[(y as u32 * image.width as u32 + x as u32) as usize];
            for c in 0..3 {
                sum[c] += p[c] as f64 / 16.0;
            }
        }
    }
    sum
}

#[test]
fn a_base_colour_texture_shows_its_squares_as_the_reference_does() {
    let mut scene = Scene::load(&card_scene()).unwrap_or_else(|e| panic!("{e}"));
    scene.settings.size = (SIZE, SIZE);
    scene.settings.light_size = 128;
    let realtime = render_headless(gpu(), &scene, 1, &mut |_| {}).expect("the scene renders");
    let frame = lucent_engine::extract::extract(&scene);
    let opts = ReferenceOptions { spp: 16, seed: 3 };
    let reference = lucent_engine::reference::render(&frame, &scene.assets, &opts, &|_, _| {});
    // The card's half-width 2 units at 10 units, over a 30 degree field of view.
    let half = 2.0 / (10.0 * 15f32.to_radians().tan()) * SIZE as f32 / 2.0;
    let (lo, hi) = (SIZE as f32 / 2.0 - half, SIZE as f32 / 2.0 + half);
    let checker = load(&content().join("textures/checker.png"), ColourSpace::Srgb).unwrap();
    assert_eq!((checker.width, checker.height), (64, 64));
    // Irradiance 3 head-on on a Lambertian surface: radiance 3 albedo / pi.
    // Each square is 8 x 8 texels of one colour; its centre's 4 x 4 pixels read only those.
    let expect = |i: u32, j: u32| {
        let t = checker.texels[((j * 8 + 4) * 64 + i * 8 + 4) as usize];
        [0, 1, 2].map(|c| 3.0 * t[c] as f64 / std::f64::consts::PI)
    };
    let mut checked = 0;
    for j in 1..7 {
        for i in 1..7 {
            let (rt, rf, want) = (
                square_mean(&realtime, lo, hi, i, j),
                square_mean(&reference, lo, hi, i, j),
                expect(i, j),
            );
            for c in 0..3 {
                // Both renderers filter the texture alike, so they agree square by square.
                assert!(
                    (rt[c] / rf[c] - 1.0).abs() < 0.03,
                    "square ({i}, {j}) channel {c}: real-time {} vs reference {}",
                    rt[c],
                    rf[c]
                );
                assert!(
                    (rt[c] / want[c] - 1.0).abs() < 0.03,
                    "square ({i}, {j}) channel {c}: real-time {} vs E albedo / pi = {}",
                    rt[c],
                    want[c]
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 36);
}
