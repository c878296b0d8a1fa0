//! How the radiance maps follow a change: the spatial filter that reads maps of few frames
//! (less noise in the first frames, the same image once they hold more), and the temporal reuse
//! that keeps part of the history after a small move (less noise than a restart, and the same
//! image as a restart once the scene stands still long enough).

use glam::Vec3;
use lucent_engine::builder::{SceneBuilder, camera, icosphere, preset};
use lucent_engine::extract::extract;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::world::Scene;
use lucent_formats::image::HdrImage;
use lucent_formats::scene::{Light, Settings, Transform};

/// A potato sphere over an opaque floor under one directional light, at `settings`.
fn scene(settings: Settings) -> Scene {
    let (positions, triangles) = icosphere(3);
    let floor = Transform {
        translation: [0.0, -2.0, 0.0],
        scale: 1.0,
        ..Transform::default()
    };
    SceneBuilder::new(10.0, camera([0.0, 1.0, 6.0], [0.0; 3], 35.0))
        .settings(settings)
        .object_from_slices(
            "ball",
            &positions,
            &triangles,
            preset("potato"),
            Transform::default(),
        )
        .object_from_slices(
            "floor",
            &positions,
            &triangles,
            lucent_formats::material::Material::Opaque {
                albedo: [0.5; 3],
                texture: None,
            },
            floor,
        )
        .light(Light::Directional {
            direction: [0.4, 1.0, 0.3],
            color: [1.0; 3],
            irradiance: 3.0,
            enabled: true,
        })
        .build()
        .expect("a valid scene")
}

/// Small and noisy: 48 x 48 pixels, N = 2.
fn settings(seed: u64, history: u32, filter_frames: u32) -> Settings {
    Settings {
        size: (48, 48),
        samples: 2,
        radiance_size: 48,
        light_size: 128,
        seed,
        history,
        filter_frames,
        ..Settings::default()
    }
}

/// `frames` frames of the scene as it is; the renderer, to go on with.
fn frames(renderer: &mut Renderer, scene: &Scene, frames: u32) -> HdrImage {
    let ctx = lucent_tests::gpu();
    for _ in 0..frames {
        renderer
            .render_frame(ctx, &extract(scene))
            .expect("the frame renders");
    }
    renderer.read_hdr(ctx)
}

fn render(scene: &Scene, count: u32) -> HdrImage {
    let mut renderer = Renderer::new(lucent_tests::gpu(), scene).expect("a renderer");
    frames(&mut renderer, scene, count)
}

/// The relative RMS difference of two images' luminance over the pixels either lights, and
/// the ratio of their means there.
fn compare(a: &HdrImage, b: &HdrImage) -> (f64, f64) {
    let y = |p: [f32; 3]| f64::from(Vec3::from(p).dot(Vec3::new(0.2126, 0.7152, 0.0722)));
    let (mut squares, mut sa, mut sb, mut n) = (0.0, 0.0, 0.0, 0usize);
    for (pa, pb) in a.pixels.iter().zip(&b.pixels) {
        let (ya, yb) = (y(*pa), y(*pb));
        if ya <= 0.0 && yb <= 0.0 {
            continue;
        }
        squares += (ya - yb) * (ya - yb);
        sa += ya;
        sb += yb;
        n += 1;
    }
    let n = n.max(1) as f64;
    ((squares / n).sqrt() / (0.5 * (sa + sb) / n), sa / sb)
}

/// The filter reads a one-frame image with less noise (seed-to-seed) at the same brightness;
/// once the maps hold `filter_frames` frames the image is the unfiltered one, bit for bit.
#[test]
fn the_filter_lowers_the_first_frames_noise_and_leaves_later_frames_alone() {
    let one = |seed, filter| render(&scene(settings(seed, 0, filter)), 1);
    let (plain, _) = compare(&one(1, 0), &one(2, 0));
    let (filtered, _) = compare(&one(1, 4), &one(2, 4));
    let (_, brightness) = compare(&one(1, 4), &render(&scene(settings(3, 0, 0)), 32));
    eprintln!(
        "one-frame noise {plain:.4} plain, {filtered:.4} filtered; brightness {brightness:.4}"
    );
    assert!(filtered < 0.7 * plain, "{filtered} against {plain}");
    assert!((brightness - 1.0).abs() < 0.03, "{brightness}");
    let four = |filter| render(&scene(settings(1, 0, filter)), 4);
    assert_eq!(four(4).pixels, four(0).pixels);
}

/// After 8 still frames the ball moves by a thousandth of its radius: with a history kept the
/// next frame is closer to the converged image of the new state than a restart is, and it
/// counts the frames kept; frames of the still scene then bring it to the converged image.
#[test]
fn a_kept_history_lowers_the_noise_after_a_small_move() {
    let moved = |s: &mut Scene| {
        let ball = s.object_named("ball").expect("the ball");
        let mut t = s.transform(ball).expect("placed");
        t.translation.x += 0.001;
        assert!(s.set_transform(ball, t));
    };
    let mut converged = scene(settings(3, 0, 0));
    moved(&mut converged);
    let converged = render(&converged, 64);
    let after_move = |history| {
        let mut s = scene(settings(1, history, 0));
        let mut renderer = Renderer::new(lucent_tests::gpu(), &s).expect("a renderer");
        frames(&mut renderer, &s, 8);
        moved(&mut s);
        let image = frames(&mut renderer, &s, 1);
        let kept = renderer.accumulated_frames();
        let later = frames(&mut renderer, &s, 32);
        (
            compare(&image, &converged).0,
            kept,
            compare(&later, &converged),
        )
    };
    let (restart, restart_frames, _) = after_move(0);
    let (reuse, reuse_frames, (later, brightness)) = after_move(16);
    eprintln!("after the move: {restart:.4} restarted, {reuse:.4} with the history kept");
    assert_eq!((restart_frames, reuse_frames), (1, 9));
    assert!(reuse < 0.6 * restart, "{reuse} against {restart}");
    assert!(
        later < restart && (brightness - 1.0).abs() < 0.01,
        "{later}, {brightness}"
    );
}
