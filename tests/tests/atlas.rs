//! Many translucent objects within the map budget: `content/scenes/still_life16.ron` (sixteen
//! objects of eight presets over three shared meshes) at the seed's settings takes at most 96 MiB
//! of maps, and its image under the default map density is as close to the CPU reference
//! (`tests/reference/still_life16.exr`) as one with every map 128 x 128 texels (the renderer's
//! maps before they followed the screen), by mean brightness per channel and by block error.

use lucent_engine::gpu::headless;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::systems::{LightChange, Overrides, set_light};
use lucent_engine::truth::compare::{block_error, mean_ratio};
use lucent_engine::world::Scene;
use lucent_formats::image::{HdrImage, read_exr};
use lucent_formats::scene::MapDensity;
use std::ops::ControlFlow;

fn scene(overrides: Overrides) -> Scene {
    let path = lucent_tests::workspace_root().join("content/scenes/still_life16.ron");
    let mut scene =
        Scene::load(&path).unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
    overrides.apply(&mut scene).expect("valid overrides");
    scene
}

/// Renders `frames` frames; returns the image and the map memory in bytes.
fn render(scene: &Scene, frames: u32) -> (HdrImage, u64) {
    let ctx = lucent_tests::gpu();
    let mut renderer = Renderer::new(ctx, scene).expect("renderer");
    let frame = lucent_engine::extract::extract(scene);
    headless::run(ctx, &mut renderer, &frame, frames, |_, _| {
        Ok::<_, lucent_engine::gpu::context::GpuError>(ControlFlow::Continue(()))
    })
    .expect("frames render");
    (renderer.read_hdr(ctx), renderer.memory().maps())
}

#[test]
fn sixteen_objects_fit_the_budget_at_the_seed_settings() {
    let (_, maps) = render(
        &scene(Overrides {
            size: Some((512, 512)),
            samples: Some(1),
            directions: Some(16),
            radiance_size: Some(512),
            light_size: Some(512),
            ..Default::default()
        }),
        1,
    );
    let mib = maps as f64 / (1024.0 * 1024.0);
    println!("still_life16 at K = 16, W_s = W_l = 512, 512x512: maps {mib:.1} MiB");
    assert!(mib <= 96.0, "{mib:.1} MiB of maps");
}

#[test]
fn sixteen_objects_match_the_reference_as_closely_as_uniform_maps() {
    let reference_path = lucent_tests::workspace_root().join("tests/reference/still_life16.exr");
    let reference =
        read_exr(&reference_path).unwrap_or_else(|e| panic!("{}: {e}", reference_path.display()));
    let settings = |density| Overrides {
        size: Some((128, 128)),
        samples: Some(32),
        light_size: Some(512),
        seed: Some(3),
        map_density: Some(density),
        ..Default::default()
    };
    let (screen, _) = render(&scene(settings(MapDensity::Screen)), 8);
    let (uniform, _) = render(
        &scene(Overrides {
            radiance_size: Some(128),
            ..settings(MapDensity::Uniform)
        }),
        8,
    );
    let figures = |image: &HdrImage| {
        let ratio = mean_ratio(image, &reference).expect("same size");
        let block = block_error(image, &reference)
            .expect("same size")
            .expect("the reference is lit");
        (ratio, block)
    };
    let (screen_ratio, screen_block) = figures(&screen);
    let (uniform_ratio, uniform_block) = figures(&uniform);
    println!(
        "screen density: brightness {screen_ratio:.4?}, block error {screen_block:.4}; \
         uniform 128: brightness {uniform_ratio:.4?}, block error {uniform_block:.4}"
    );
    for (c, r) in screen_ratio.iter().enumerate() {
        assert!(
            (r - 1.0).abs() <= 0.03,
            "channel {c}: {r:.4} of the reference"
        );
    }
    // The block error of an 8-frame image carries its noise (about 0.002 between seeds).
    assert!(
        screen_block <= uniform_block + 0.003,
        "block error {screen_block:.4} against {uniform_block:.4} with uniform 128 x 128 maps"
    );
}

/// A host moves one of still_life16's 16 objects through the scene's API: the next frame
/// renders the light maps and that object's radiance maps again and no other object's; a frame
/// after it renders no maps. Dimming the light renders no maps (only the accumulation
/// restarts); turning it renders the light maps again, and no radiance maps.
#[test]
fn moving_one_of_sixteen_objects_renders_only_its_maps_again() {
    let mut scene = scene(Overrides::default());
    scene.settings.size = (64, 64);
    scene.settings.radiance_size = 64;
    scene.settings.light_size = 128;
    scene.settings.samples = 2;
    let ctx = lucent_tests::gpu();
    let mut renderer = Renderer::new(ctx, &scene).expect("the renderer is made");
    let frame = |scene: &Scene, renderer: &mut Renderer| {
        renderer
            .render_frame(ctx, &lucent_engine::extract::extract(scene))
            .expect("the frame renders");
        renderer.last_work().cloned().expect("a frame was rendered")
    };
    let first = frame(&scene, &mut renderer);
    let objects = scene.objects();
    let translucent = first.radiance_objects.clone();
    assert!(first.light_maps && translucent.len() == 16, "{first:?}");
    let still = frame(&scene, &mut renderer);
    assert!(
        !still.light_maps && still.radiance_objects.is_empty(),
        "{still:?}"
    );

    let (id, name) = objects[translucent[5]].clone();
    let mut t = scene.transform(id).expect("an object of the scene");
    t.translation.x += 0.25 * t.scale;
    assert!(scene.set_transform(id, t), "{name} moves");
    let moved = frame(&scene, &mut renderer);
    assert!(moved.light_maps, "{moved:?}");
    assert_eq!(
        moved.radiance_objects,
        vec![translucent[5]],
        "only {name}'s maps"
    );
    assert!(moved.accumulated_layers > 0);
    let after = frame(&scene, &mut renderer);
    assert!(
        !after.light_maps && after.radiance_objects.is_empty(),
        "{after:?}"
    );

    // A transform that is not a placement changes nothing.
    let mut nan = t;
    nan.scale = f32::NAN;
    assert!(!scene.set_transform(id, nan));
    assert_eq!(scene.transform(id), Some(t));

    let dim = LightChange::Scale(glam::Vec3::new(0.5, 0.6, 0.7));
    set_light(&mut scene, 0, dim).expect("the scene's first light dims");
    let dimmed = frame(&scene, &mut renderer);
    assert!(
        !dimmed.light_maps && dimmed.radiance_objects.is_empty(),
        "{dimmed:?}"
    );
    assert!(dimmed.accumulated_layers > 0);
    let turn = LightChange::Direction(glam::Vec3::new(0.3, 1.0, -0.4));
    set_light(&mut scene, 0, turn).expect("the scene's first light turns");
    let turned = frame(&scene, &mut renderer);
    assert!(
        turned.light_maps && turned.radiance_objects.is_empty(),
        "{turned:?}"
    );
}
