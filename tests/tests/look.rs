//! Materials by how they look, on the real-time renderer: a ball whose colour is C (the look
//! form in RON, or KHR_materials_volume_scatter's multiscatterColor in glTF) renders like a
//! Lambertian ball of albedo C under a directional light, and the two forms of one material
//! render the same image.

use lucent_engine::gpu::render_headless;
use lucent_engine::world::Scene;
use lucent_formats::image::HdrImage;
use lucent_formats::material::Resolved;
use lucent_formats::scene::BssrdfModel;
use lucent_tests::gpu;
use std::path::{Path, PathBuf};

const COLOUR: [f32; 3] = [0.8, 0.5, 0.35];
/// Towards the light, as a RON scene writes it; the glTF light node's +Z.
const LIGHT: [f32; 3] = [-0.6, 0.6, 0.5];
const IRRADIANCE: f32 = 5.0;
/// Millimetres per scene unit, and the ball's radius in scene units (30 mm).
const UNIT_MM: f32 = 10.0;
const SCALE: f32 = 0.3;
/// The mean free path in mm, a small part of the ball's radius so that the ball is a
/// half-space to the light (the look's definition); in the glTF file it is the
/// attenuationDistance (file units) over which attenuationColor 1/e remains.
const MEAN_FREE_PATH_MM: f32 = 0.5;

fn content() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../content")
}

fn out_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent-look-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("the temp dir is writable");
    dir
}

/// Renders the scene at `path` with the tabulated model, the one whose photon simulation the
/// look is inverted with (under the directional dipole, which returns more light than the
/// simulation at high albedo, the same ball is 1.3 to 1.5 times as bright).
fn render(path: &Path, seed: u64) -> (Scene, HdrImage) {
    let mut scene = Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let s = &mut scene.settings;
    s.size = (96, 96);
    s.radiance_size = 128;
    s.light_size = 256;
    s.samples = 16;
    s.seed = seed;
    s.model = BssrdfModel::Tabulated;
    let image = render_headless(gpu(), &scene, 8, &mut |_| {}).expect("the scene renders");
    (scene, image)
}

/// The mean of each channel over the pixels the ball covers (where the opaque ball's image is
/// not black: the background is black and the ball's lit side faces the camera).
fn ball_mean(image: &HdrImage, mask: &[bool]) -> [f64; 3] {
    let n = mask.iter().filter(|&&m| m).count() as f64;
    let mut sum = [0.0; 3];
    for (p, _) in image.pixels.iter().zip(mask).filter(|(_, m)| **m) {
        for c in 0..3 {
            sum[c] += p[c] as f64;
        }
    }
    sum.map(|s| s / n)
}

/// A RON scene of the ball with `material`, the camera 14 units in front of it.
fn ron_scene(dir: &Path, material: &str) -> PathBuf {
    let mesh = content().join("meshes/sphere_1848.obj");
    let text = format!(
        "Scene(
    unit_mm: {UNIT_MM:?},
    camera: (eye: (0.0, 0.0, 14.0), target: (0.0, 0.0, 0.0), fov_y_deg: 30.0),
    objects: [(name: \"ball\", mesh: {mesh:?}, transform: (scale: {SCALE:?}), material: {material})],
    lights: [Directional(direction: ({}, {}, {}), irradiance: {IRRADIANCE:?})],
)",
        LIGHT[0], LIGHT[1], LIGHT[2]
    );
    let path = dir.join("ball.ron");
    std::fs::write(&path, text).expect("the scene is written");
    path
}

/// The same scene as a glTF file: the OBJ ball's vertices in a buffer beside it, a camera, a
/// KHR_lights_punctual sun and one material (`material`, a glTF material object).
fn gltf_scene(dir: &Path, material: &str) -> PathBuf {
    let mesh = lucent_formats::mesh::load(&content().join("meshes/sphere_1848.obj"))
        .expect("the ball mesh loads");
    let mut bin = Vec::new();
    for p in mesh.positions.iter().chain(&mesh.normals) {
        for v in p {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    for t in &mesh.indices {
        for i in t {
            bin.extend_from_slice(&i.to_le_bytes());
        }
    }
    std::fs::write(dir.join("ball.bin"), &bin).expect("the buffer is written");
    let n = mesh.positions.len();
    let (lo, hi) = mesh
        .positions
        .iter()
        .fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| {
            (
                std::array::from_fn(|c| lo[c].min(p[c])),
                std::array::from_fn(|c| hi[c].max(p[c])),
            )
        });
    // The rotation that turns +Z onto the direction towards the light (the light shines down
    // its node's -Z).
    let z = glam::Vec3::Z;
    let to = glam::Vec3::from(LIGHT).normalize();
    let q = glam::Quat::from_rotation_arc(z, to);
    let json = format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_volume", "KHR_materials_volume_scatter", "KHR_materials_diffuse_transmission", "KHR_materials_ior"],
  "extensions": {{"KHR_lights_punctual": {{"lights": [{{"type": "directional", "intensity": {IRRADIANCE:?}}}]}}}},
  "scene": 0,
  "scenes": [{{"nodes": [0, 1, 2], "extras": {{"lucent": {{"unit_mm": {UNIT_MM:?}}}}}}}],
  "nodes": [
    {{"name": "ball", "mesh": 0, "scale": [{SCALE:?}, {SCALE:?}, {SCALE:?}]}},
    {{"camera": 0, "translation": [0.0, 0.0, 14.0]}},
    {{"rotation": [{}, {}, {}, {}], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}
  ],
  "cameras": [{{"type": "perspective", "perspective": {{"yfov": {}, "aspectRatio": 1.0, "znear": 0.1}}}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1}}, "indices": 2, "material": 0}}]}}],
  "materials": [{material}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": {n}, "type": "VEC3", "min": [{}, {}, {}], "max": [{}, {}, {}]}},
    {{"bufferView": 1, "componentType": 5126, "count": {n}, "type": "VEC3"}},
    {{"bufferView": 2, "componentType": 5125, "count": {}, "type": "SCALAR"}}
  ],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": {}}},
    {{"buffer": 0, "byteOffset": {}, "byteLength": {}}},
    {{"buffer": 0, "byteOffset": {}, "byteLength": {}}}
  ],
  "buffers": [{{"uri": "ball.bin", "byteLength": {}}}]
}}"#,
        q.x,
        q.y,
        q.z,
        q.w,
        30f32.to_radians(),
        lo[0],
        lo[1],
        lo[2],
        hi[0],
        hi[1],
        hi[2],
        3 * mesh.indices.len(),
        12 * n,
        12 * n,
        12 * n,
        24 * n,
        12 * mesh.indices.len(),
        bin.len(),
    );
    let path = dir.join("ball.gltf");
    std::fs::write(&path, json).expect("the scene is written");
    path
}

/// KHR_materials_volume_scatter as its specification reads: the extinction from the
/// attenuation over a distance, the colour from multiscatterColor.
fn volume_scatter_material() -> String {
    let distance = MEAN_FREE_PATH_MM / UNIT_MM;
    let e = (-1.0f32).exp();
    format!(
        r#"{{"name": "wax", "pbrMetallicRoughness": {{"metallicFactor": 0.0, "roughnessFactor": 0.3}},
  "extensions": {{
    "KHR_materials_diffuse_transmission": {{"diffuseTransmissionFactor": 1.0}},
    "KHR_materials_ior": {{"ior": 1.4}},
    "KHR_materials_volume": {{"attenuationColor": [{e}, {e}, {e}], "attenuationDistance": {distance}}},
    "KHR_materials_volume_scatter": {{"multiscatterColor": [{}, {}, {}]}}
  }}}}"#,
        COLOUR[0], COLOUR[1], COLOUR[2]
    )
}

/// The look form of the same material.
fn look_material() -> String {
    format!(
        "Look(colour: ({}, {}, {}), distance: ({d:?}, {d:?}, {d:?}), eta: 1.4, roughness: 0.3)",
        COLOUR[0],
        COLOUR[1],
        COLOUR[2],
        d = MEAN_FREE_PATH_MM
    )
}

#[test]
fn a_ball_of_colour_c_looks_like_a_lambertian_ball_of_albedo_c() {
    let dir = out_dir("lambert");
    let opaque = format!(
        r#"{{"name": "clay", "pbrMetallicRoughness": {{"metallicFactor": 0.0, "baseColorFactor": [{}, {}, {}, 1.0]}}}}"#,
        COLOUR[0], COLOUR[1], COLOUR[2]
    );
    let (_, lambert) = render(&gltf_scene(&dir, &opaque), 1);
    let (scene, translucent) = render(&gltf_scene(&dir, &volume_scatter_material()), 1);
    let Resolved::Translucent { medium, .. } = scene.file.materials[0] else {
        panic!(
            "the volume-scatter ball is translucent: {:?}",
            scene.file.materials[0]
        );
    };
    eprintln!("derived medium: {medium:?}");
    let mask: Vec<bool> = lambert.pixels.iter().map(|p| p[0] > 0.0).collect();
    let (want, got) = (ball_mean(&lambert, &mask), ball_mean(&translucent, &mask));
    eprintln!("Lambertian ball {want:?}, volume-scatter ball {got:?}");
    for c in 0..3 {
        let ratio = got[c] / want[c];
        assert!(
            (ratio - 1.0).abs() <= 0.15,
            "channel {c}: the ball of multiscatterColor {COLOUR:?} is {ratio:.3} x the Lambertian ball of that albedo"
        );
    }
}

/// The two forms give the same coefficients, and images that differ by no more than two seeds
/// of one of them do (the light's direction and the camera's field of view pass through a
/// rotation and radians in the glTF file, so the maps are fitted a rounding apart and their
/// noise differs): the same image up to noise.
#[test]
fn the_look_form_and_khr_volume_scatter_render_the_same_image() {
    let dir = out_dir("same");
    let gltf_path = gltf_scene(&dir, &volume_scatter_material());
    let (gltf, from_gltf) = render(&gltf_path, 1);
    let (_, other_seed) = render(&gltf_path, 2);
    let (ron, from_ron) = render(&ron_scene(&dir, &look_material()), 1);
    let (Resolved::Translucent { medium: a, .. }, Resolved::Translucent { medium: b, .. }) =
        (gltf.file.materials[0], ron.file.materials[0])
    else {
        panic!("both balls are translucent");
    };
    for c in 0..3 {
        for (x, y) in [(a.sigma_a[c], b.sigma_a[c]), (a.sigma_s[c], b.sigma_s[c])] {
            assert!((x - y).abs() <= 1e-4 * y.abs().max(1.0), "{a:?} vs {b:?}");
        }
    }
    let all = vec![true; from_ron.pixels.len()];
    let (mg, mr) = (ball_mean(&from_gltf, &all), ball_mean(&from_ron, &all));
    for c in 0..3 {
        assert!(
            (mr[c] / mg[c] - 1.0).abs() < 0.01,
            "channel {c}: RON mean {} vs glTF mean {}",
            mr[c],
            mg[c]
        );
    }
    let tone = lucent_formats::scene::ToneMap::Srgb;
    let flip = |a: &HdrImage, b: &HdrImage| {
        lucent_engine::imagediff::flip_hdr(a, b, 1.0, tone)
            .expect("the images compare")
            .mean
    };
    let (forms, seeds) = (flip(&from_gltf, &from_ron), flip(&from_gltf, &other_seed));
    eprintln!("FLIP mean between the two forms {forms:.4}, between two seeds {seeds:.4}");
    assert!(
        forms <= 1.25 * seeds,
        "the two forms differ more (FLIP {forms}) than two seeds (FLIP {seeds})"
    );
}
