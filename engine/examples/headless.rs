//! Lucent as a library, without a window: a scene built in code (an icosphere of marble on an
//! opaque floor, a directional light, a camera) rendered on the default adapter and written as a
//! PNG.
//!
//! ```sh
//! cargo run -p lucent-engine --example headless -- out.png
//! ```

use lucent_engine::builder::{SceneBuilder, camera, icosphere, preset};
use lucent_engine::gpu::{context::GpuContext, render_headless};
use lucent_formats::material::Material;
use lucent_formats::scene::{Light, Settings, Transform};
use std::path::PathBuf;

/// A square of side 2 in the y = 0 plane, facing up.
const FLOOR: [[f32; 3]; 4] = [
    [-1.0, 0.0, -1.0],
    [-1.0, 0.0, 1.0],
    [1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
];
const FLOOR_TRIANGLES: [[u32; 3]; 2] = [[0, 1, 2], [0, 2, 3]];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out: PathBuf = std::env::args_os()
        .nth(1)
        .ok_or("usage: headless OUT.png")?
        .into();
    let (sphere, sphere_triangles) = icosphere(3);
    // Small maps and few frames: a quick picture on a software driver too.
    let settings = Settings {
        size: (256, 192),
        samples: 16,
        radiance_size: 128,
        light_size: 256,
        frames: 8,
        ..Settings::default()
    };
    // One scene unit is 10 mm: a sphere 20 mm across, where marble's scattering shows.
    let scene = SceneBuilder::new(10.0, camera([0.0, 2.2, 6.0], [0.0, 0.8, 0.0], 35.0))
        .settings(settings)
        .object_from_slices(
            "marble sphere",
            &sphere,
            &sphere_triangles,
            preset("marble"),
            Transform {
                translation: [0.0, 1.0, 0.0],
                ..Transform::default()
            },
        )
        .object_from_slices(
            "floor",
            &FLOOR,
            &FLOOR_TRIANGLES,
            Material::Opaque {
                albedo: [0.5, 0.45, 0.4],
            },
            Transform {
                scale: 4.0,
                ..Transform::default()
            },
        )
        .light(Light::Directional {
            direction: [-0.5, 1.0, 0.6],
            color: [1.0, 0.95, 0.9],
            irradiance: 3.0,
            enabled: true,
        })
        .build()?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let ctx = GpuContext::new_headless()?;
    let s = &scene.settings;
    let hdr = render_headless(&ctx, &scene, s.frames, &mut |_| {})?;
    let png = lucent_engine::tonemap::tonemap_image(&hdr, s.exposure, s.tone_map);
    lucent_formats::image::write_png(&out, &png)?;
    println!(
        "{}: {} x {}, {} frames on {}",
        out.display(),
        png.width,
        png.height,
        s.frames,
        ctx.adapter_name()
    );
    Ok(())
}
