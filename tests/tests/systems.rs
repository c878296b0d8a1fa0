//! The player's systems on real scene files: reloading keeps the last good scene when an edit
//! does not load, carries the user's camera and light toggles across a good reload, and the
//! watcher notices edits only when it looks (at most once per interval).

use glam::Vec3;
use lucent_engine::systems::{
    Overrides, Reload, SceneWatcher, lights, orbit_camera, reload_if_changed, set_light_enabled,
};
use lucent_engine::world::{Camera, Scene};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn sphere_mesh() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/meshes/sphere_1848.obj")
}

/// A scene text with one potato sphere, one directional light of `irradiance` and a point light.
fn scene_text(irradiance: f32, camera_z: f32) -> String {
    format!(
        r#"Scene(
    unit_mm: 10.0,
    camera: (eye: (0.0, 0.0, {camera_z:?}), target: (0.0, 0.0, 0.0)),
    objects: [(mesh: {mesh:?}, transform: (scale: 0.3), material: Preset(name: "potato"))],
    lights: [
        Directional(direction: (0.0, 1.0, 0.0), irradiance: {irradiance:?}),
        Point(position: (3.0, 3.0, 3.0), intensity: 10.0),
    ],
)
"#,
        mesh = sphere_mesh().display().to_string()
    )
}

fn camera(scene: &mut Scene) -> Camera {
    *scene.camera_mut()
}

fn directional_irradiance(scene: &Scene) -> Vec3 {
    lucent_engine::extract::extract(scene)
        .lights
        .iter()
        .find_map(|l| match l {
            lucent_engine::extract::LightData::Directional(d) => Some(d.irradiance),
            _ => None,
        })
        .expect("the scene has a directional light")
}

/// Writes `text` and makes sure the modification time differs from the previous write (file
/// systems with coarse timestamps would otherwise hide the edit).
fn write_edit(path: &Path, text: &str) {
    let before = std::fs::metadata(path).and_then(|m| m.modified()).ok();
    for _ in 0..200 {
        std::fs::write(path, text).expect("temp dir is writable");
        let after = std::fs::metadata(path).and_then(|m| m.modified()).ok();
        if after != before {
            return;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    panic!("modification time of {} did not change", path.display());
}

#[test]
fn reload_keeps_last_good_scene_and_user_state() {
    let dir = std::env::temp_dir().join(format!("lucent-systems-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("scene.ron");
    std::fs::write(&path, scene_text(2.0, 10.0)).expect("write scene");
    let mut scene = Scene::load(&path).expect("the test scene loads");
    let interval = Duration::from_millis(500);
    let mut watcher = SceneWatcher::new(&path, interval);
    let overrides = Overrides {
        samples: Some(7),
        ..Default::default()
    };
    let t0 = Instant::now();
    assert_eq!(
        reload_if_changed(&mut watcher, &mut scene, &overrides, t0),
        Reload::Unchanged
    );

    // The user orbits and switches the point light off.
    orbit_camera(&mut scene, 0.5, 0.2);
    let user_camera = camera(&mut scene);
    assert!(set_light_enabled(&mut scene, 1, false));

    // A bad edit: the scene stays as it was, and the error names the file and position.
    write_edit(&path, "Scene(unit_mm: 10.0, camera: oops");
    // Within the interval the watcher does not look.
    assert_eq!(
        reload_if_changed(
            &mut watcher,
            &mut scene,
            &overrides,
            t0 + Duration::from_millis(100)
        ),
        Reload::Unchanged
    );
    let t1 = t0 + Duration::from_millis(600);
    match reload_if_changed(&mut watcher, &mut scene, &overrides, t1) {
        Reload::Failed(msg) => {
            assert!(msg.contains("scene.ron"), "error names the file: {msg}");
            assert!(msg.contains(":1:"), "error gives the line: {msg}");
        }
        other => panic!("a bad edit must fail to reload, got {other:?}"),
    }
    assert!(watcher.error.is_some());
    assert_eq!(directional_irradiance(&scene), Vec3::splat(2.0));
    assert_eq!(camera(&mut scene), user_camera);
    assert!(!lights(&scene)[1].enabled);
    assert_eq!(
        scene.settings.samples, 32,
        "a failed reload applies nothing"
    );

    // A good edit of the directional light only: it reloads, the new irradiance is used, the
    // user's camera (file camera unchanged), the point light toggle and the override survive.
    write_edit(&path, &scene_text(3.0, 10.0));
    let t2 = t1 + Duration::from_millis(600);
    assert_eq!(
        reload_if_changed(&mut watcher, &mut scene, &overrides, t2),
        Reload::Reloaded
    );
    assert!(watcher.error.is_none());
    assert_eq!(directional_irradiance(&scene), Vec3::splat(3.0));
    assert_eq!(camera(&mut scene), user_camera);
    assert!(!lights(&scene)[1].enabled);
    assert_eq!(scene.settings.samples, 7);

    // An edit of the camera in the file wins over the user's camera.
    write_edit(&path, &scene_text(3.0, 12.0));
    let t3 = t2 + Duration::from_millis(600);
    assert_eq!(
        reload_if_changed(&mut watcher, &mut scene, &overrides, t3),
        Reload::Reloaded
    );
    assert_eq!(camera(&mut scene).eye, Vec3::new(0.0, 0.0, 12.0));
    std::fs::remove_dir_all(&dir).ok();
}
