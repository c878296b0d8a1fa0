//! A scene that moves, driven by a host's own systems: the host keeps its components (`Roll`,
//! `Orbit`) in a `hecs::World` of its own beside Lucent's scene, keyed by the `ObjectId`s the
//! scene hands out, and each frame writes their effect through Lucent's change calls
//! (`Scene::set_transform`, `systems::set_light`, `Scene::spawn_object`). The renderer redoes only
//! what each change affects; the example prints what every frame redid
//! (`Renderer::last_work`) and writes the last frame as a PNG.
//!
//! ```sh
//! cargo run --release -p lucent-engine --example motion -- out.png
//! ```

mod demo;

use glam::{Quat, Vec3};
use lucent_engine::extract::extract;
use lucent_engine::gpu::context::GpuContext;
use lucent_engine::gpu::renderer::Renderer;
use lucent_engine::systems::{LightChange, set_light};
use lucent_engine::world::{ObjectId, Scene};
use std::path::PathBuf;

/// The host's component: an object that rolls along x on the floor, `speed` scene units a
/// frame, turning as a ball of `radius` rolls.
struct Roll {
    object: ObjectId,
    speed: f32,
    radius: f32,
}

/// The host's component: the scene's `light`-th light circles the vertical axis, `step` radians
/// a frame, at `elevation` radians above the horizon.
struct Orbit {
    light: usize,
    step: f32,
    elevation: f32,
}

/// Frames the example renders; the second ball appears at the middle one.
const FRAMES: u32 = 12;

fn roll(host: &hecs::World, scene: &mut Scene) {
    for roll in host.query::<&Roll>().iter() {
        let Some(mut t) = scene.transform(roll.object) else {
            continue;
        };
        t.translation.x += roll.speed;
        t.rotation = Quat::from_rotation_z(-roll.speed / roll.radius) * t.rotation;
        scene.set_transform(roll.object, t);
    }
}

fn orbit(host: &hecs::World, scene: &mut Scene, frame: u32) {
    for orbit in host.query::<&Orbit>().iter() {
        let a = orbit.step * frame as f32;
        let (s, c) = orbit.elevation.sin_cos();
        let towards = Vec3::new(c * a.cos(), s, c * a.sin());
        // The demo's light is directional; a scene whose light is not would refuse the turn.
        let _ = set_light(scene, orbit.light, LightChange::Direction(towards));
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out: PathBuf = std::env::args_os()
        .nth(1)
        .ok_or("usage: motion OUT.png")?
        .into();
    let mut scene = demo::scene((192, 144), 1)?;
    let sphere = scene
        .object_named("marble sphere")
        .ok_or("the demo has a marble sphere")?;
    let mut host = hecs::World::new();
    host.spawn((Roll {
        object: sphere,
        speed: -0.04,
        radius: 1.0,
    },));
    host.spawn((Orbit {
        light: 0,
        step: 0.15,
        elevation: 0.9,
    },));

    let ctx = GpuContext::new_headless()?;
    let mut renderer = Renderer::new(&ctx, &scene)?;
    for frame in 0..FRAMES {
        if frame == FRAMES / 2 {
            let skin = lucent_formats::material::Material::Preset {
                name: "skin1".into(),
                density: 1.0,
                roughness: 0.3,
            };
            let place = lucent_engine::world::Transform {
                translation: Vec3::new(1.6, 0.5, 0.4),
                rotation: Quat::IDENTITY,
                scale: 0.5,
            };
            let ball = scene.spawn_object("skin ball", sphere, &skin, place)?;
            host.spawn((Roll {
                object: ball,
                speed: 0.03,
                radius: 0.5,
            },));
        }
        roll(&host, &mut scene);
        orbit(&host, &mut scene, frame);
        renderer.render_frame(&ctx, &extract(&scene))?;
        let work = renderer.last_work().ok_or("a frame was rendered")?;
        println!(
            "frame {frame:2}: light maps {}, radiance geometry of objects {:?} ({} layers), \
             {} layers accumulated, {} frames in the running mean",
            if work.light_maps { "rendered" } else { "kept" },
            work.radiance_objects,
            work.radiance_layers,
            work.accumulated_layers,
            renderer.accumulated_frames()
        );
    }
    let s = &scene.settings;
    let png =
        lucent_engine::tonemap::tonemap_image(&renderer.read_hdr(&ctx), s.exposure, s.tone_map);
    lucent_formats::image::write_png(&out, &png)?;
    println!(
        "{}: {} x {}, {FRAMES} frames on {}",
        out.display(),
        png.width,
        png.height,
        ctx.adapter_name()
    );
    Ok(())
}
