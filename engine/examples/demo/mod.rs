//! The scene both examples build in code: an icosphere of marble resting on an opaque floor,
//! a directional light and a camera, at 10 mm per scene unit (a sphere 20 mm across, where
//! marble's scattering shows).

use lucent_engine::builder::{SceneBuilder, camera, icosphere, preset};
use lucent_engine::world::Scene;
use lucent_formats::material::Material;
use lucent_formats::scene::{Light, Settings, Transform};

/// A square of side 2 in the y = 0 plane, facing up.
const FLOOR: [[f32; 3]; 4] = [
    [-1.0, 0.0, -1.0],
    [-1.0, 0.0, 1.0],
    [1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
];
const FLOOR_TRIANGLES: [[u32; 3]; 2] = [[0, 1, 2], [0, 2, 3]];

/// The scene, rendered at `size` pixels for `frames` frames; small maps, so that a software
/// driver draws it quickly too.
pub fn scene(size: (u32, u32), frames: u32) -> lucent_formats::Result<Scene> {
    let (sphere, sphere_triangles) = icosphere(3);
    let settings = Settings {
        size,
        samples: 16,
        radiance_size: 128,
        light_size: 256,
        frames,
        ..Settings::default()
    };
    SceneBuilder::new(10.0, camera([0.0, 2.2, 6.0], [0.0, 0.8, 0.0], 35.0))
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
                texture: None,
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
        .build()
}
