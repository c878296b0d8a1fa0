//! The real-time renderer on the test machine's adapter (lavapipe on CPU-only machines), at small
//! sizes: every content scene renders; physics checks against closed forms and the CPU BSSRDF;
//! convergence and determinism of the progressive accumulation.

use lucent_engine::gpu::context::GpuError;
use lucent_engine::gpu::{headless, render_headless};
use lucent_engine::world::Scene;
use lucent_formats::image::HdrImage;
use lucent_tests::gpu;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

fn content() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../content")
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
    render_headless(gpu(), scene, frames, &mut |_| {}).expect("the scene renders")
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
    let paths = lucent_tests::content_scenes();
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

/// A scene from RON text, with paths relative to `content/scenes/`.
fn scene_from(text: &str) -> Scene {
    let path = content().join("scenes/test.ron");
    let parsed = lucent_formats::scene::parse(text, &path).expect("test scene parses");
    let file = lucent_formats::scene::validate(&path, parsed).expect("test scene is valid");
    Scene::from_file(file).expect("test scene loads")
}

/// A flat translucent slab lit at normal incidence: away from its edges the exitant radiance is
/// `E T(eta, n.w_o) T(eta, 1) Integral S_d dA + specular` (METHOD.md section 5), with the plane
/// integral of S_d taken on the CPU by a fine radial quadrature of `bssrdf::sd_directional`.
/// Two media: one whose diffusion length D is about a light-map texel, and potato, whose D is a
/// third of a texel (the sharp near field must not be smeared over whole texels).
#[test]
fn slab_at_normal_incidence_matches_the_plane_integral() {
    slab_case(
        "Reduced(sigma_s_prime: (0.05, 0.1, 0.2), sigma_a: (0.05, 0.05, 0.05), eta: 1.3, roughness: 0.4)",
        150.0,
        128,
    );
    slab_case(
        "Reduced(sigma_s_prime: (0.68, 0.70, 0.63), sigma_a: (0.0024, 0.009, 0.12), eta: 1.3, roughness: 0.4)",
        300.0,
        512,
    );
}

fn slab_case(medium: &str, half_size_mm: f32, light_size: u32) {
    let mut scene = scene_from(&format!(
        r#"Scene(
    unit_mm: 1.0,
    camera: (eye: (0.0, 173.2, 100.0), target: (0.0, 0.0, 0.0), fov_y_deg: 8.0),
    settings: (size: (48, 48), samples: 32, radiance_size: 64, light_size: {light_size}, model: Directional),
    objects: [(
        mesh: "../meshes/plane.obj",
        transform: (scale: {half_size_mm}),
        material: {medium},
        directions: Fibonacci(8),
    )],
    lights: [Directional(direction: (0.0, 1.0, 0.0), irradiance: 2.0)],
)"#
    ));
    scene.settings.seed = 7;
    let frame = lucent_engine::extract::extract(&scene);
    let lucent_engine::extract::ObjectKind::Translucent { material, .. } = &frame.objects[0].kind
    else {
        panic!("the slab is translucent")
    };
    let m = lucent_engine::bssrdf::MaterialRaw::new(&material.medium);
    let eta = material.medium.eta;
    // Integral of S_d over the plane: 2 pi Integral r S_d(r) dr out to 40 ranges.
    let sigma = lucent_engine::bssrdf::sampling_sigma(&m) as f64;
    let (steps, r_max) = (40_000, 40.0 / sigma);
    let mut integral = [0.0f64; 3];
    for i in 0..steps {
        let r = (i as f64 + 0.5) * r_max / steps as f64;
        let y = glam::Vec3::Y;
        let sd = lucent_engine::bssrdf::sd_directional(
            &m,
            glam::Vec3::new(r as f32, 0.0, 0.0),
            y,
            y,
            glam::Vec3::ZERO,
            y,
        );
        for c in 0..3 {
            integral[c] += 2.0 * std::f64::consts::PI * r * sd[c] as f64 * r_max / steps as f64;
        }
    }
    let image = render(&scene, 8);
    keep("slab", &image);
    let e = 2.0f64;
    let t_in = lucent_engine::bssrdf::fresnel_t(1.0, eta) as f64;
    let (w, h) = (image.width, image.height);
    let mut got = [0.0f64; 3];
    let mut want = [0.0f64; 3];
    for y in 0..h {
        for x in 0..w {
            let ndc = (
                ((x as f32 + 0.5) / w as f32) * 2.0 - 1.0,
                1.0 - ((y as f32 + 0.5) / h as f32) * 2.0,
            );
            let d = frame.camera.ray_direction(ndc.0, ndc.1);
            let wo = -d;
            let t_out = lucent_engine::bssrdf::fresnel_t(wo.y, eta) as f64;
            let spec = lucent_engine::shading::specular(
                glam::Vec3::Y,
                wo,
                glam::Vec3::Y,
                material.roughness,
                eta,
            ) as f64;
            let p = image.get(x, y);
            for c in 0..3 {
                got[c] += p[c] as f64;
                want[c] += e * t_out * t_in * integral[c] + spec * e;
            }
        }
    }
    for c in 0..3 {
        let ratio = got[c] / want[c];
        eprintln!("slab {medium}, channel {c}: rendered / expected = {ratio:.4}");
        assert!(
            (ratio - 1.0).abs() < 0.05,
            "{medium}, channel {c}: rendered {} against {} (ratio {ratio:.4}; plane integral of S_d {:.5})",
            got[c] / (w * h) as f64,
            want[c] / (w * h) as f64,
            integral[c]
        );
    }
}

/// Mean luminance over the pixels where `mask` holds.
fn mean_where(image: &HdrImage, mask: &[bool]) -> f64 {
    let (sum, n) = image
        .pixels
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .fold((0.0, 0usize), |(s, n), (p, _)| (s + luminance(*p), n + 1));
    assert!(n > 0, "empty mask");
    sum / n as f64
}

/// The potato bunny lit from behind: its thin ears pass light through, so they must be much
/// brighter than the same ears made of a white opaque material, which only the few faces turned
/// towards the light can show.
#[test]
fn back_lit_ears_glow_brighter_than_opaque_ones() {
    let path = content().join("scenes/bunny_potato.ron");
    let mut translucent = Scene::load(&path).expect("bunny scene loads");
    small(&mut translucent);
    let mut file = lucent_formats::scene::load(&path).expect("bunny scene loads");
    for m in &mut file.materials {
        assert!(
            matches!(m, lucent_formats::material::Resolved::Translucent { .. }),
            "the bunny is translucent"
        );
        *m = lucent_formats::material::Resolved::Opaque { albedo: [0.9; 3] };
    }
    let mut opaque = Scene::from_file(file).expect("bunny scene loads");
    small(&mut opaque);
    let a = render(&translucent, 4);
    let b = render(&opaque, 4);
    keep("ears_translucent", &a);
    keep("ears_opaque", &b);
    // The ears: the top fifth of the rows the bunny covers (seen in the translucent image).
    let covered: Vec<bool> = a.pixels.iter().map(|p| luminance(*p) > 1e-4).collect();
    let rows: Vec<usize> = (0..a.height)
        .filter(|y| (0..a.width).any(|x| covered[y * a.width + x]))
        .collect();
    let (top, bottom) = (rows[0], *rows.last().unwrap());
    let limit = top + (bottom - top) / 5;
    let ears: Vec<bool> = (0..a.pixels.len())
        .map(|i| covered[i] && i / a.width <= limit)
        .collect();
    let (lt, lo) = (mean_where(&a, &ears), mean_where(&b, &ears));
    eprintln!("ears: translucent {lt:.4}, opaque {lo:.4}");
    assert!(
        lt > 2.0 * lo,
        "back-lit ears: translucent {lt} is not clearly brighter than opaque {lo}"
    );
}

/// An opaque floor under a translucent ball, lit from straight above: the floor point below the
/// ball's centre is in its shadow; without the ball it is lit with `albedo / pi * E`.
#[test]
fn an_object_in_the_light_path_casts_a_shadow() {
    let text = |with_ball: bool| {
        let ball = if with_ball {
            r#"(mesh: "../meshes/sphere_1848.obj", transform: (translation: (0.0, 4.0, 0.0), scale: 0.1), material: Preset(name: "potato"), directions: Fibonacci(4)),"#
        } else {
            ""
        };
        format!(
            r#"Scene(
    unit_mm: 10.0,
    camera: (eye: (0.0, 12.0, 12.0), target: (0.0, 0.0, 0.0), fov_y_deg: 30.0),
    settings: (size: (64, 64), samples: 4, radiance_size: 32, light_size: 256),
    objects: [
        {ball}
        (mesh: "../meshes/plane.obj", transform: (scale: 6.0), material: Opaque(albedo: (0.5, 0.5, 0.5))),
    ],
    lights: [Directional(direction: (0.0, 1.0, 0.0), irradiance: 4.0)],
)"#
        )
    };
    let with = render(&scene_from(&text(true)), 1);
    let without = render(&scene_from(&text(false)), 1);
    keep("shadow_with", &with);
    keep("shadow_without", &without);
    // The camera looks at the origin, the shadow centre, through the image centre; a point
    // near the edge of the floor is lit in both.
    let centre = |img: &HdrImage| luminance(img.get(img.width / 2, img.height / 2));
    let lit = 0.5 / std::f64::consts::PI * 4.0;
    assert!(
        (centre(&without) / lit - 1.0).abs() < 0.01,
        "unshadowed floor {} (expected {lit})",
        centre(&without)
    );
    assert!(
        centre(&with) < 0.05 * lit,
        "the floor under the ball is not in shadow: {}",
        centre(&with)
    );
    let edge = |img: &HdrImage| luminance(img.get(img.width / 2, img.height - 4));
    assert!(
        (edge(&with) / edge(&without) - 1.0).abs() < 1e-3,
        "the ball darkens the floor outside its shadow"
    );
}

/// Disabling a light (as the player does) gives exactly the image of the scene without it, and
/// the light did contribute before.
#[test]
fn turning_a_light_off_removes_its_contribution() {
    let text = |point: bool| {
        let p = if point {
            r#"Point(position: (8.0, 6.0, 6.0), intensity: 300.0),"#
        } else {
            ""
        };
        format!(
            r#"Scene(
    unit_mm: 10.0,
    camera: (eye: (0.0, 0.0, 14.0), target: (0.0, 0.0, 0.0), fov_y_deg: 30.0),
    settings: (size: (64, 64), samples: 8, radiance_size: 64, light_size: 128),
    objects: [(mesh: "../meshes/sphere_1848.obj", transform: (scale: 0.3), material: Preset(name: "potato"), directions: Fibonacci(8))],
    lights: [Directional(direction: (-0.6, 0.6, 0.5), irradiance: 5.0), {p}],
)"#
        )
    };
    let mut both = scene_from(&text(true));
    let full = render(&both, 2);
    // The point light is the second light of the file.
    assert!(lucent_engine::systems::set_light_enabled(
        &mut both, 1, false
    ));
    let off = render(&both, 2);
    let only = render(&scene_from(&text(false)), 2);
    keep("light_both", &full);
    keep("light_off", &off);
    assert_eq!(
        off.pixels, only.pixels,
        "a disabled light still changes the image"
    );
    for i in 0..lucent_engine::systems::lights(&both).len() {
        lucent_engine::systems::set_light_enabled(&mut both, i, false);
    }
    let dark = render(&both, 1);
    assert!(
        dark.pixels.iter().all(|p| *p == [0.0; 3]),
        "with every light off the image is not black"
    );
    let sum = |img: &HdrImage| img.pixels.iter().map(|p| luminance(*p)).sum::<f64>();
    assert!(
        sum(&full) > 1.2 * sum(&off),
        "the point light contributed nothing: {} vs {}",
        sum(&full),
        sum(&off)
    );
}

/// Progressive refinement: the per-pixel variance across seeds falls as 1 / frames (the maps
/// read without the spatial filter, which smooths the first frames).
#[test]
fn variance_across_seeds_falls_as_one_over_frames() {
    let path = content().join("scenes/sphere_potato.ron");
    let variance = |frames: u32| {
        let images: Vec<HdrImage> = (0..6)
            .map(|seed| {
                let mut scene = Scene::load(&path).expect("sphere scene loads");
                small(&mut scene);
                scene.settings.samples = 2;
                scene.settings.filter_frames = 0;
                scene.settings.seed = 100 + seed;
                render(&scene, frames)
            })
            .collect();
        let n = images.len() as f64;
        (0..images[0].pixels.len())
            .map(|i| {
                let v: Vec<f64> = images.iter().map(|img| luminance(img.pixels[i])).collect();
                let mean = v.iter().sum::<f64>() / n;
                v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
            })
            .sum::<f64>()
    };
    let (v1, v4) = (variance(1), variance(4));
    let ratio = v1 / v4;
    eprintln!("variance 1 frame {v1:.4e}, 4 frames {v4:.4e}, ratio {ratio:.2}");
    assert!(
        v1 > 0.0 && (2.8..5.5).contains(&ratio),
        "variance ratio 1 -> 4 frames is {ratio} (expected about 4)"
    );
}

/// The running mean of a long accumulation stays where a short one is: each frame's update
/// is small against the mean after many frames, and rounding it in the map's storage must not
/// push the mean one way (the expected change of the mean is 0 once the first frames set it).
#[test]
fn a_long_accumulation_keeps_its_mean() {
    let path = content().join("scenes/sphere_potato.ron");
    let mut scene = Scene::load(&path).expect("sphere scene loads");
    let s = &mut scene.settings;
    s.size = (32, 32);
    s.radiance_size = 32;
    s.light_size = 64;
    s.samples = 4;
    lucent_engine::systems::set_radiance_directions(&mut scene, 4);
    let mean = |frames: u32| lucent_engine::imagediff::mean_value(&render(&scene, frames));
    let (short, long) = (mean(16), mean(256));
    eprintln!("mean after 16 frames {short:.5}, after 256 {long:.5}");
    assert!(
        (long / short - 1.0).abs() < 0.01,
        "the mean moved from {short:.5} after 16 frames to {long:.5} after 256"
    );
}

/// The same seed on the same adapter gives the same image, bit for bit; another seed does not.
#[test]
fn same_seed_gives_identical_images() {
    let path = content().join("scenes/shadow.ron");
    let run = |seed: u64| {
        let mut scene = Scene::load(&path).expect("shadow scene loads");
        small(&mut scene);
        scene.settings.seed = seed;
        render(&scene, 3)
    };
    let (a, b, c) = (run(5), run(5), run(6));
    assert_eq!(a.pixels, b.pixels);
    assert_ne!(a.pixels, c.pixels);
}

/// Radiance is linear in the light strength, also far outside the range of the half floats
/// the radiance maps are stored in (they hold radiance relative to the strongest light).
#[test]
fn radiance_scales_linearly_with_extreme_light_strengths() {
    let path = content().join("scenes/sphere_potato.ron");
    let run = |factor: f32| {
        let mut file = lucent_formats::scene::load(&path).expect("sphere scene loads");
        for l in &mut file.scene.lights {
            if let lucent_formats::scene::Light::Directional { irradiance, .. } = l {
                *irradiance *= factor;
            }
        }
        let mut scene = Scene::from_file(file).expect("sphere scene loads");
        small(&mut scene);
        render(&scene, 2)
    };
    let (base, strong, weak) = (run(1.0), run(1e7), run(1e-7));
    for (img, factor) in [(&strong, 1e7f64), (&weak, 1e-7)] {
        let mut worst = 0.0f64;
        for (p, q) in img.pixels.iter().zip(&base.pixels) {
            for c in 0..3 {
                assert!(p[c].is_finite(), "factor {factor}: non-finite pixel");
                let want = q[c] as f64 * factor;
                worst = worst.max((p[c] as f64 - want).abs() / (want.abs() + 1e-3 * factor));
            }
        }
        assert!(worst < 1e-2, "factor {factor}: relative deviation {worst}");
    }
}

/// One renderer across changes, as the player uses it: moving the camera or resizing the output
/// keeps the accumulated frames; moving a light restarts them and gives exactly what a fresh
/// renderer gives for the new light (so the light maps and radiance maps were redone).
#[test]
fn changes_restart_accumulation_only_when_they_change_the_result() {
    use lucent_engine::extract::{LightData, extract};
    use lucent_engine::gpu::renderer::Renderer;
    let mut scene = Scene::load(&content().join("scenes/shadow.ron")).expect("shadow scene loads");
    small(&mut scene);
    let mut frame = extract(&scene);
    let mut r = Renderer::new(gpu(), &scene).expect("renderer");
    for _ in 0..3 {
        r.render_frame(gpu(), &frame).expect("frame");
    }
    assert_eq!(r.accumulated_frames(), 3);
    let eye = frame.camera.eye + glam::Vec3::new(2.0, 0.0, 0.0);
    frame.camera = lucent_engine::extract::CameraData::new(
        &lucent_engine::world::Camera {
            eye,
            target: glam::Vec3::new(0.0, 4.0, 0.0),
            up: glam::Vec3::Y,
            fov_y_deg: 32.0,
        },
        96,
        96,
    );
    r.render_frame(gpu(), &frame).expect("frame");
    assert_eq!(
        r.accumulated_frames(),
        4,
        "a camera move restarted the accumulation"
    );
    let LightData::Directional(l) = &mut frame.lights[0] else {
        panic!("the shadow scene has a directional light")
    };
    l.direction = glam::Vec3::new(0.5, 1.0, 0.3).normalize();
    r.render_frame(gpu(), &frame).expect("frame");
    assert_eq!(
        r.accumulated_frames(),
        1,
        "a light move did not restart the accumulation"
    );
    let moved = r.read_hdr(gpu());
    let mut fresh = Renderer::new(gpu(), &scene).expect("renderer");
    fresh.render_frame(gpu(), &frame).expect("frame");
    assert_eq!(
        moved.pixels,
        fresh.read_hdr(gpu()).pixels,
        "stale maps after a light move"
    );
    // A new output size (a window resize) keeps the accumulated maps.
    frame.settings.size = (80, 64);
    frame.camera.aspect = 80.0 / 64.0;
    r.render_frame(gpu(), &frame).expect("frame");
    assert_eq!(
        r.accumulated_frames(),
        2,
        "a resize restarted the accumulation"
    );
    let resized = r.read_hdr(gpu());
    assert_eq!((resized.width, resized.height), (80, 64));
    assert!(resized.pixels.iter().any(|p| luminance(*p) > 1e-3));
}

/// The real-time renderer against the CPU reference renderer (exact visibility, BSSRDF sampled
/// over whole surfaces, an independent implementation of the same frame data): the mean
/// radiance of the image and of every bright 8 x 8 block agree, for a front-lit sphere, the
/// back-lit bunny (thin ears: looser) and a point light.
#[test]
fn agrees_with_the_reference_renderer() {
    // A point light inside the scene's bounds (the floor reaches past it): its light maps are the
    // six faces of a cube map.
    let inside = scene_from(
        r#"Scene(
    unit_mm: 10.0,
    camera: (eye: (0.0, 6.0, 14.0), target: (0.0, 1.0, 0.0), fov_y_deg: 35.0),
    objects: [
        (mesh: "../meshes/sphere_1848.obj", transform: (translation: (0.0, 2.0, 0.0), scale: 0.3), material: Preset(name: "potato"), directions: Fibonacci(12)),
        (mesh: "../meshes/plane.obj", transform: (scale: 12.0), material: Opaque(albedo: (0.5, 0.5, 0.5))),
    ],
    lights: [Point(position: (2.0, 5.0, 1.0), intensity: 60.0)],
)"#,
    );
    let cases = [
        ("sphere_potato", 0.03, 0.1),
        ("bunny_potato", 0.04, 0.25),
        ("point_lit", 0.03, 0.1),
        ("point_inside", 0.03, 0.1),
    ];
    for (name, tol_mean, tol_block) in cases {
        let mut scene = if name == "point_inside" {
            scene_from(&lucent_formats::scene::to_ron(&inside.file.scene))
        } else {
            Scene::load(&content().join(format!("scenes/{name}.ron"))).expect("scene loads")
        };
        small(&mut scene);
        scene.settings.size = (64, 64);
        scene.settings.radiance_size = 128;
        scene.settings.light_size = 256;
        scene.settings.samples = 16;
        let rt = render(&scene, 6);
        let frame = lucent_engine::extract::extract(&scene);
        let opts = lucent_engine::reference::ReferenceOptions { spp: 128, seed: 3 };
        let reference = lucent_engine::reference::render(&frame, &scene.assets, &opts, &|_, _| {});
        keep(&format!("{name}_rt"), &rt);
        keep(&format!("{name}_reference"), &reference);
        let mean = |img: &HdrImage| {
            img.pixels.iter().map(|p| luminance(*p)).sum::<f64>() / img.pixels.len() as f64
        };
        let (a, b) = (mean(&rt), mean(&reference));
        // 8 x 8 pixel blocks: averaging takes out most of the reference's own noise and the
        // aliasing of the real-time image (one sample per pixel) at silhouettes.
        let (w, h) = (rt.width, rt.height);
        let block = |img: &HdrImage, bx: usize, by: usize| {
            (0..64)
                .map(|i| luminance(img.get(bx * 8 + i % 8, by * 8 + i / 8)))
                .sum::<f64>()
                / 64.0
        };
        let blocks: Vec<(f64, f64)> = (0..(w / 8) * (h / 8))
            .map(|i| {
                (
                    block(&rt, i % (w / 8), i / (w / 8)),
                    block(&reference, i % (w / 8), i / (w / 8)),
                )
            })
            .collect();
        let brightest = blocks.iter().map(|b| b.1).fold(0.0, f64::max);
        let worst = blocks
            .iter()
            .filter(|b| b.1 > 0.2 * brightest)
            .map(|b| (b.0 / b.1 - 1.0).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{name}: mean real-time {a:.5}, reference {b:.5}; worst bright 8x8 block {worst:.3}"
        );
        assert!(
            (a / b - 1.0).abs() < tol_mean,
            "{name}: mean {a} against the reference's {b}"
        );
        assert!(
            worst < tol_block,
            "{name}: an 8x8 block differs by {worst} from the reference's"
        );
    }
}

/// The maps at the seed's sizes (K = 16, W_s = W_l = 512, one light, 512 x 512): every map
/// W_s x W_s (`MapDensity::Uniform`, the seed's layout) takes 59 MiB, against the 193 MB the seed
/// needed: per radiance texel 4 bytes of geometry and 8 of accumulated radiance, in the 16 fixed
/// layers and the camera layer, the geometry pass's scratch target (4 + 4 bytes per texel), per
/// light-map texel 16 + 4 bytes and its depth buffer. Under the default density, with each map
/// fitted to the bunny's outline at about a screen pixel per texel, at most 32 MiB.
#[test]
fn maps_at_the_seed_sizes_fit_in_32_mib() {
    let mut scene =
        Scene::load(&content().join("scenes/bunny_potato.ron")).expect("bunny scene loads");
    scene.settings.samples = 1;
    assert_eq!(
        (
            scene.settings.size,
            scene.settings.radiance_size,
            scene.settings.light_size
        ),
        ((512, 512), 512, 512)
    );
    let maps = |scene: &Scene| {
        let frame = lucent_engine::extract::extract(scene);
        let mut r = lucent_engine::gpu::renderer::Renderer::new(gpu(), scene).expect("renderer");
        r.render_frame(gpu(), &frame).expect("frame");
        eprintln!("{}", r.memory());
        r.memory().maps()
    };
    let screen = maps(&scene);
    assert!(screen <= 32 << 20, "{} MiB", screen >> 20);
    scene.settings.map_density = lucent_formats::scene::MapDensity::Uniform;
    let texels = 512u64 * 512;
    let expected = (16 + 1) * texels * (4 + 8) + texels * (4 + 4) + texels * (16 + 4 + 4);
    assert_eq!(maps(&scene), expected);
}

/// An environment's 16 lights split the N samples per texel among themselves (as the seed thesis
/// does): the estimate stays unbiased, so the image converges to the one where every light gets
/// all N, at a sixteenth of the accumulation cost per frame.
#[test]
fn environment_lights_sharing_n_converge_to_the_same_image() {
    use lucent_engine::gpu::renderer::Renderer;
    let mut scene = Scene::load(&content().join("scenes/env_studio.ron")).expect("scene loads");
    small(&mut scene);
    scene.settings.samples = 16;
    let shared = lucent_engine::extract::extract(&scene);
    assert_eq!(shared.light_groups, vec![16; 16]);
    let mut own = shared.clone();
    own.light_groups = vec![1; own.lights.len()];
    let mean = |frame: &lucent_engine::extract::FrameData, frames: u32| {
        let mut r = Renderer::new(gpu(), &scene).expect("renderer");
        headless::run(gpu(), &mut r, frame, frames, |_, _| {
            Ok::<_, GpuError>(ControlFlow::Continue(()))
        })
        .expect("frames");
        let img = r.read_hdr(gpu());
        img.pixels.iter().map(|p| luminance(*p)).sum::<f64>() / img.pixels.len() as f64
    };
    let (a, b) = (mean(&shared, 16), mean(&own, 2));
    assert!(
        (a / b - 1.0).abs() < 0.02,
        "shared N: mean {a}, own N per light: mean {b}"
    );
}

/// The frame loop calls back once per frame, in order, and stops where the callback breaks:
/// the renderer has accumulated exactly the frames the loop reports.
#[test]
fn the_frame_loop_stops_where_the_callback_breaks() {
    use lucent_engine::gpu::renderer::Renderer;
    let mut scene = Scene::load(&content().join("scenes/bunny_potato.ron")).expect("scene loads");
    small(&mut scene);
    let frame = lucent_engine::extract::extract(&scene);
    let mut r = Renderer::new(gpu(), &scene).expect("renderer");
    let mut seen = Vec::new();
    let ran = headless::run(gpu(), &mut r, &frame, 10, |r, done| {
        seen.push((done.count, r.accumulated_frames()));
        assert!(done.wall_ms > 0.0);
        Ok::<_, GpuError>(if done.count == 3 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        })
    })
    .expect("frames");
    assert_eq!(ran, 3);
    assert_eq!(seen, vec![(1, 1), (2, 2), (3, 3)]);
    let all = headless::run(gpu(), &mut r, &frame, 2, |_, _| {
        Ok::<_, GpuError>(ControlFlow::Continue(()))
    })
    .expect("frames");
    assert_eq!((all, r.accumulated_frames()), (2, 5));
}
