//! The player's systems on real scene files: reloading keeps the last good scene when an edit
//! does not load, carries the user's camera and light toggles across a good reload, and the
//! watcher notices edits only when it looks (at most once per interval).

use glam::Vec3;
use lucent_engine::gpu::renderer::{FrameWork, Renderer};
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

/// The mean colour of an image's pixels whose luminance passes `above`, and how many there are.
fn mean_lit(image: &lucent_formats::image::HdrImage, above: f32) -> (Vec3, usize) {
    let lit: Vec<Vec3> = image
        .pixels
        .iter()
        .map(|&p| Vec3::from(p))
        .filter(|p| p.dot(Vec3::new(0.2126, 0.7152, 0.0722)) > above)
        .collect();
    let n = lit.len().max(1);
    (lit.iter().sum::<Vec3>() / n as f32, lit.len())
}

/// `scene_text` at the size and map sizes of the tests that render frames.
fn small_scene_text(irradiance: f32, camera_z: f32) -> String {
    scene_text(irradiance, camera_z).replace(
        "unit_mm: 10.0,",
        "unit_mm: 10.0,\n    settings: (size: (32, 32), samples: 4, radiance_size: 32, light_size: 64),",
    )
}

/// Writes `text` as the scene file of a scratch folder named after `test` and loads it.
fn load_scratch(test: &str, text: &str) -> Scene {
    let dir = std::env::temp_dir().join(format!("lucent-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let path = dir.join("scene.ron");
    std::fs::write(&path, text).expect("written");
    Scene::load(&path).expect("the scene loads")
}

/// Renders one frame of `scene`: what the renderer redid, and the image.
fn render(renderer: &mut Renderer, scene: &Scene) -> (FrameWork, lucent_formats::image::HdrImage) {
    let ctx = lucent_tests::gpu();
    renderer
        .render_frame(ctx, &lucent_engine::extract::extract(scene))
        .expect("the frame renders");
    let work = renderer.last_work().cloned().expect("a frame was rendered");
    (work, renderer.read_hdr(ctx))
}

/// A host gives objects other materials through `Scene::set_material`: a translucent object's
/// new medium renders no map again and restarts the accumulation (potato turned to marble:
/// the sphere's blue, potato's most absorbed colour, grows), an opaque object's albedo renders
/// no map either; a material of the other kind, an unknown preset or a medium the scene's model
/// cannot render is refused naming the object, and changes nothing.
#[test]
fn a_new_material_renders_no_map_again() {
    use lucent_formats::material::Material;
    let text = format!(
        r#"Scene(
    unit_mm: 10.0,
    camera: (eye: (0.0, 0.0, 12.0), target: (0.0, 0.0, 0.0)),
    settings: (size: (32, 32), samples: 4, radiance_size: 32, light_size: 64, model: Tabulated),
    objects: [
        (name: "sphere", mesh: {mesh:?}, transform: (scale: 0.3), material: Preset(name: "potato")),
        (name: "card", mesh: {mesh:?}, transform: (translation: (0.0, 0.0, -6.0), scale: 0.6),
         material: Opaque(albedo: (0.8, 0.8, 0.8))),
    ],
    lights: [Directional(direction: (0.3, 0.4, 1.0), irradiance: 4.0)],
)
"#,
        mesh = sphere_mesh().display().to_string()
    );
    let mut scene = load_scratch("set-material", &text);
    let sphere = scene.object_named("sphere").expect("the sphere");
    let card = scene.object_named("card").expect("the card");
    let mut renderer = Renderer::new(lucent_tests::gpu(), &scene).expect("the renderer is made");
    let (first, potato) = render(&mut renderer, &scene);
    assert!(
        first.light_maps && first.radiance_objects == vec![0],
        "{first:?}"
    );
    render(&mut renderer, &scene);
    assert!(renderer.accumulated_frames() >= 2);

    let marble = Material::Preset {
        name: "marble".into(),
        density: 1.0,
        roughness: 0.3,
    };
    scene
        .set_material(sphere, &marble)
        .expect("marble is translucent");
    let (changed, marble_image) = render(&mut renderer, &scene);
    assert!(
        !changed.light_maps && changed.radiance_objects.is_empty(),
        "{changed:?}"
    );
    assert!(changed.accumulated_layers > 0, "{changed:?}");
    assert_eq!(
        renderer.accumulated_frames(),
        1,
        "the accumulation restarts"
    );
    let (before, lit_before) = mean_lit(&potato, 0.05);
    let (after, lit_after) = mean_lit(&marble_image, 0.05);
    assert!(
        lit_before > 20 && lit_after > 20,
        "{lit_before} {lit_after}"
    );
    assert!(after.z > 1.5 * before.z, "blue {} -> {}", before.z, after.z);

    let grey = Material::Opaque {
        albedo: [0.2, 0.2, 0.2],
        texture: None,
    };
    scene.set_material(card, &grey).expect("the card is opaque");
    let (recoloured, _) = render(&mut renderer, &scene);
    assert!(
        !recoloured.light_maps && recoloured.radiance_objects.is_empty(),
        "{recoloured:?}"
    );

    let objects = lucent_engine::extract::extract(&scene).objects;
    let refused = |scene: &mut Scene, id, m: &Material| {
        scene.set_material(id, m).expect_err("refused").to_string()
    };
    let kind = refused(&mut scene, sphere, &grey);
    assert!(
        kind.contains("\"sphere\"") && kind.contains("translucent"),
        "{kind}"
    );
    let unknown = Material::Preset {
        name: "quartz".into(),
        density: 1.0,
        roughness: 0.3,
    };
    let unknown = refused(&mut scene, sphere, &unknown);
    assert!(
        unknown.contains("\"sphere\"") && unknown.contains("quartz"),
        "{unknown}"
    );
    let spectralon = Material::Preset {
        name: "spectralon".into(),
        density: 1.0,
        roughness: 0.3,
    };
    let model = refused(&mut scene, sphere, &spectralon);
    assert!(
        model.contains("\"sphere\"") && model.contains("tabulated"),
        "{model}"
    );
    assert_eq!(lucent_engine::extract::extract(&scene).objects, objects);
}

/// A host adds a light to a loaded scene and removes it again (`systems::add_light`,
/// `remove_light`): the added light brightens the image; its removal renders the light maps
/// again and no radiance-map geometry (the light-map array keeps the removed light's layer), and
/// the first frame after it is the scene's first frame again, bit for bit (the same maps, the
/// same random numbers); turning a light off and on, and adding one in the removed one's place,
/// render no radiance-map geometry either. A light that is not finite, one past the light-map
/// limit, and a light index past the last are refused.
#[test]
fn an_added_light_lights_the_scene_and_its_removal_restores_it() {
    use lucent_engine::systems::{LightChangeError, NewLight, add_light, remove_light};
    let mut scene = load_scratch("add-light", &small_scene_text(2.0, 12.0));
    let mut renderer = Renderer::new(lucent_tests::gpu(), &scene).expect("the renderer is made");
    let total = |image: &lucent_formats::image::HdrImage| -> f32 {
        image.pixels.iter().map(|p| p[0] + p[1] + p[2]).sum()
    };
    let (_, original) = render(&mut renderer, &scene);
    let count = lights(&scene).len();

    let from_the_camera = NewLight::Directional {
        direction: Vec3::new(0.0, 0.0, 1.0),
        irradiance: Vec3::new(3.0, 3.0, 3.0),
    };
    let index = add_light(&mut scene, from_the_camera).expect("a directional light is added");
    assert_eq!((index, lights(&scene).len()), (count, count + 1));
    let (added, lit) = render(&mut renderer, &scene);
    assert!(added.light_maps, "{added:?}");
    assert!(
        total(&lit) > 1.5 * total(&original),
        "{} vs {}",
        total(&lit),
        total(&original)
    );

    remove_light(&mut scene, index).expect("the added light is removed");
    assert_eq!(lights(&scene).len(), count);
    let (removed, restored) = render(&mut renderer, &scene);
    assert!(
        removed.light_maps && removed.radiance_objects.is_empty(),
        "{removed:?}"
    );
    assert_eq!(restored.pixels, original.pixels);
    assert!(set_light_enabled(&mut scene, 0, false));
    let (off, _) = render(&mut renderer, &scene);
    assert!(set_light_enabled(&mut scene, 0, true));
    let (on, _) = render(&mut renderer, &scene);
    add_light(&mut scene, from_the_camera).expect("added again");
    let (again, _) = render(&mut renderer, &scene);
    for work in [off, on, again] {
        assert!(
            work.light_maps && work.radiance_objects.is_empty(),
            "{work:?}"
        );
    }

    let nan = NewLight::Point {
        position: Vec3::NAN,
        intensity: Vec3::ONE,
    };
    assert_eq!(add_light(&mut scene, nan), Err(LightChangeError::Value));
    let point = NewLight::Point {
        position: Vec3::new(0.0, 5.0, 0.0),
        intensity: Vec3::ONE,
    };
    // The scene's lights take 1 + 6 + 1 maps; 41 point lights more take 246, one more 252.
    for _ in 0..41 {
        add_light(&mut scene, point).expect("within the limit");
    }
    let err = add_light(&mut scene, point).expect_err("past the limit");
    assert!(err.to_string().contains("260 light maps"), "{err}");
    assert!(matches!(
        remove_light(&mut scene, 100),
        Err(LightChangeError::NoLight { index: 100, .. })
    ));
}

/// A host spawns a second sphere, an instance of the first one's mesh, and despawns it
/// (`Scene::spawn_object`, `despawn_object`): the new sphere is drawn and gets radiance maps of
/// its own; after its removal the first frame is the scene's first frame again, bit for bit. A
/// transform that is not a placement and an id that is no longer an object are refused.
#[test]
fn a_spawned_object_is_drawn_and_its_despawning_restores_the_scene() {
    use lucent_engine::world::{ObjectChangeError, Transform};
    use lucent_formats::material::Material;
    let mut scene = load_scratch("spawn", &small_scene_text(2.0, 14.0));
    let mut renderer = Renderer::new(lucent_tests::gpu(), &scene).expect("the renderer is made");
    let drawn = |image: &lucent_formats::image::HdrImage| {
        image
            .pixels
            .iter()
            .filter(|p| p[0] + p[1] + p[2] > 0.0)
            .count()
    };
    let (_, original) = render(&mut renderer, &scene);
    let (first, _) = scene.objects()[0].clone();
    let marble = Material::Preset {
        name: "marble".into(),
        density: 1.0,
        roughness: 0.3,
    };
    let beside = Transform {
        translation: Vec3::new(2.2, 0.0, 0.0),
        rotation: glam::Quat::IDENTITY,
        scale: 0.2,
    };
    let second = scene
        .spawn_object("second", first, &marble, beside)
        .expect("a marble sphere beside the first");
    assert_eq!(scene.objects().len(), 2);
    assert_eq!(scene.transform(second), Some(beside));
    let (spawned, both) = render(&mut renderer, &scene);
    assert_eq!(spawned.radiance_objects, vec![0, 1], "{spawned:?}");
    assert!(
        drawn(&both) > drawn(&original) + 10,
        "{} vs {}",
        drawn(&both),
        drawn(&original)
    );

    assert!(scene.despawn_object(second));
    assert!(!scene.despawn_object(second), "already gone");
    assert_eq!(scene.objects().len(), 1);
    let (_, restored) = render(&mut renderer, &scene);
    assert_eq!(restored.pixels, original.pixels);

    let nowhere = Transform {
        scale: 0.0,
        ..beside
    };
    assert!(matches!(
        scene.spawn_object("flat", first, &marble, nowhere),
        Err(ObjectChangeError::Placement { .. })
    ));
    assert!(matches!(
        scene.spawn_object("orphan", second, &marble, beside),
        Err(ObjectChangeError::NoObject)
    ));
    assert_eq!(scene.objects().len(), 1);
}
