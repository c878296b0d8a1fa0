//! Textures on opaque surfaces: a card whose base colour is the content checker, facing the
//! camera under a light from behind the camera, shows every square of the checker at the
//! radiance a Lambertian surface of that colour has (irradiance x albedo / pi), in the
//! real-time image and the reference renderer's alike (both sample the texture the same way,
//! `lucent_formats::texture::Texture::sample` and `inc/texture.wgsl`).

use lucent_engine::gpu::render_headless;
use lucent_engine::reference::ReferenceOptions;
use lucent_engine::world::Scene;
use lucent_formats::image::{HdrImage, LdrImage, write_png};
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

/// The mean of each channel over the 4 x 4 pixels around the point (cx, cy) of `image`.
fn block_mean(image: &HdrImage, cx: f32, cy: f32) -> [f64; 3] {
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

/// The mean over the centre of the checker square (i, j) as it appears in the image (the card
/// spans `lo..hi` pixels on both axes).
fn square_mean(image: &HdrImage, lo: f32, hi: f32, i: u32, j: u32) -> [f64; 3] {
    let cell = (hi - lo) / 8.0;
    block_mean(
        image,
        lo + (i as f32 + 0.5) * cell,
        lo + (j as f32 + 0.5) * cell,
    )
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

/// A closed box of half-size 2 centred at the origin whose front face (+z) carries the whole
/// texture (u along x, v down along y, as in glTF) and whose other faces sample its corner: each
/// face has its own vertices, split at the edges as textured meshes are.
fn textured_box(dir: &Path) -> PathBuf {
    let mut obj = String::from("# a textured box, written by tests/tests/textures.rs\n");
    // Each face: its normal and two axes spanning it (u right, v down as seen from outside).
    let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]),
        ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]),
        ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, -1.0, 0.0]),
        ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]),
        ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
    ];
    for (f, (n, u, v)) in faces.iter().enumerate() {
        for (a, b) in [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let p: [f32; 3] = std::array::from_fn(|k| 2.0 * (n[k] + a * u[k] + b * v[k]));
            obj += &format!("v {} {} {}\n", p[0], p[1], p[2]);
            // OBJ's v points up the image; the front face spans it, the others its corner.
            let (s, t) = if f == 0 {
                ((a + 1.0) / 2.0, (1.0 - b) / 2.0)
            } else {
                (0.01, 0.99)
            };
            obj += &format!("vt {s} {t}\n");
        }
        obj += &format!("vn {} {} {}\n", n[0], n[1], n[2]);
        let (i, k) = (4 * f + 1, f + 1);
        obj += &format!(
            "f {i}/{i}/{k} {}/{}/{k} {}/{}/{k}\n",
            i + 2,
            i + 2,
            i + 1,
            i + 1
        );
        obj += &format!(
            "f {i}/{i}/{k} {}/{}/{k} {}/{}/{k}\n",
            i + 3,
            i + 3,
            i + 2,
            i + 2
        );
    }
    let path = dir.join("box.obj");
    std::fs::write(&path, obj).expect("the box is written");
    path
}

/// Four vertical stripes of two colours, 4 texels each (sRGB).
const STRIPES: [[u8; 3]; 2] = [[230, 80, 40], [60, 160, 220]];

/// The box facing the camera under a light from above right of the camera, its material a look
/// of colour `colour` (times the stripes where `textured`), index-matched (eta 1: no specular
/// reflection, which no texture tints) and with a mean free path far below a stripe's width, so
/// that the light leaving a point entered within its own stripe.
fn box_scene(dir: &Path, colour: [f32; 3], textured: bool) -> Scene {
    let png = dir.join("stripes.png");
    let stripes = LdrImage {
        width: 16,
        height: 1,
        pixels: (0..16).map(|x| STRIPES[(x / 4) % 2]).collect(),
    };
    write_png(&png, &stripes).expect("the stripes are written");
    let texture = if textured {
        format!(", texture: {png:?}")
    } else {
        String::new()
    };
    let text = format!(
        "Scene(
    unit_mm: 10.0,
    camera: (eye: (0.0, 0.0, 16.0), target: (0.0, 0.0, 0.0), fov_y_deg: 20.0),
    settings: (size: (96, 96), radiance_size: 256, light_size: 256, samples: 16, model: Tabulated),
    objects: [(
        name: \"box\",
        mesh: {:?},
        material: Look(colour: ({}, {}, {}), distance: (0.05, 0.05, 0.05), eta: 1.0{texture}),
    )],
    lights: [Directional(direction: (0.4, 0.3, 1.0), irradiance: 3.0)],
)",
        textured_box(dir),
        colour[0],
        colour[1],
        colour[2]
    );
    let path = dir.join(if textured {
        "textured.ron"
    } else {
        "plain.ron"
    });
    std::fs::write(&path, text).expect("the scene is written");
    Scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The mean over the centre of stripe `i` of the box's front face, which spans `lo..hi` pixels
/// on both axes.
fn stripe_mean(image: &HdrImage, lo: f32, hi: f32, i: u32) -> [f64; 3] {
    let cell = (hi - lo) / 4.0;
    block_mean(image, lo + (i as f32 + 0.5) * cell, (lo + hi) / 2.0)
}

/// Spatially varying albedo: the light entering a translucent object is scaled by the texture's
/// colour there over its mean (the coefficients are the mean colour's). Where the colour is
/// constant over many scattering ranges, the exitant light is the untextured object's times that
/// ratio, exactly: the closed form this test holds both renderers to, stripe by stripe.
#[test]
fn a_translucent_texture_scales_the_light_entering_by_its_colour_over_its_mean() {
    let dir = std::env::temp_dir().join(format!("lucent-sss-texture-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("the temp dir is writable");
    let colour = [0.9, 0.85, 0.8];
    let textured = box_scene(&dir, colour, true);
    let stripes = load(&dir.join("stripes.png"), ColourSpace::Srgb).expect("the stripes load");
    let mean = stripes.mean();
    // The untextured box has the textured one's coefficients: those of colour x mean.
    let plain = box_scene(&dir, std::array::from_fn(|c| colour[c] * mean[c]), false);
    std::fs::remove_dir_all(&dir).expect("the temp dir is removed");
    let frames = 4;
    let textured_rt = render_headless(gpu(), &textured, frames, &mut |_| {}).expect("renders");
    let plain_rt = render_headless(gpu(), &plain, frames, &mut |_| {}).expect("renders");
    let frame = lucent_engine::extract::extract(&textured);
    let opts = ReferenceOptions { spp: 16, seed: 5 };
    let reference = lucent_engine::reference::render(&frame, &textured.assets, &opts, &|_, _| {});
    // The front face's half-width 2 at distance 14 over a 20 degree field of view.
    let size = textured.settings.size.0 as f32;
    let half = 2.0 / (14.0 * 10f32.to_radians().tan()) * size / 2.0;
    let (lo, hi) = (size / 2.0 - half, size / 2.0 + half);
    for i in 0..4 {
        let stripe = stripes.texels[(i * 4 + 2) as usize];
        let (t, p, r) = (
            stripe_mean(&textured_rt, lo, hi, i),
            stripe_mean(&plain_rt, lo, hi, i),
            stripe_mean(&reference, lo, hi, i),
        );
        eprintln!(
            "stripe {i}: textured {t:.4?}, untextured {p:.4?}, reference {r:.4?}, m / mean {:.4?}",
            [0, 1, 2].map(|c| stripe[c] / mean[c])
        );
        for c in 0..3 {
            let want = stripe[c] as f64 / mean[c] as f64;
            // The tint is packed with a shared exponent: each channel within 2^-9 of the
            // largest, m / mean = 1.94 here.
            assert!(
                (t[c] / p[c] - want).abs() < 0.01 * want + 1.94 / 512.0,
                "stripe {i} channel {c}: textured / untextured = {} (expected m / mean = {want})",
                t[c] / p[c]
            );
            assert!(
                (t[c] / r[c] - 1.0).abs() < 0.05,
                "stripe {i} channel {c}: real-time {} vs reference {}",
                t[c],
                r[c]
            );
        }
    }
}
