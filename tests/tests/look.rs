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
    s.model = Some(BssrdfModel::Tabulated);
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

fn ball() -> PathBuf {
    content().join("meshes/sphere_1848.obj")
}

/// A RON scene of the ball (`mesh`) with `material`, the camera 14 units in front of it.
fn ron_scene(dir: &Path, mesh: &Path, material: &str) -> PathBuf {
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

/// Texture coordinates of a point of the ball by latitude: v from 0 at the top (+y) to 1 at
/// the bottom, u by longitude. A texture that varies along v only (horizontal stripes) has no
/// seam where u wraps around.
fn latitude_uv(p: [f32; 3]) -> [f32; 2] {
    let r = glam::Vec3::from(p).length();
    let u = 0.5 + p[2].atan2(p[0]) / std::f32::consts::TAU;
    [u, (p[1] / r).clamp(-1.0, 1.0).acos() / std::f32::consts::PI]
}

/// The ball with latitude texture coordinates as an OBJ file in `dir` (OBJ's v points up the
/// image).
fn ball_with_uvs(dir: &Path) -> PathBuf {
    let mesh = lucent_formats::mesh::load(&ball()).expect("the ball mesh loads");
    let mut obj = String::from("# the content ball with latitude texture coordinates\n");
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        let [u, v] = latitude_uv(*p);
        obj += &format!(
            "v {} {} {}\nvt {u} {}\nvn {} {} {}\n",
            p[0],
            p[1],
            p[2],
            1.0 - v,
            n[0],
            n[1],
            n[2]
        );
    }
    for t in &mesh.indices {
        let [a, b, c] = t.map(|i| i + 1);
        obj += &format!("f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}\n");
    }
    let path = dir.join("ball_uv.obj");
    std::fs::write(&path, obj).expect("the ball is written");
    path
}

/// Two horizontal stripes (sRGB): the upper half of the image red, the lower half blue, as
/// `stripes.png` in `dir`. On the ball, the northern hemisphere is red and the southern blue.
fn stripes(dir: &Path) -> PathBuf {
    let colours = [[235, 70, 40], [70, 150, 225]];
    let image = lucent_formats::image::LdrImage {
        width: 1,
        height: 16,
        pixels: (0..16).map(|y| colours[y / 8]).collect(),
    };
    let path = dir.join("stripes.png");
    lucent_formats::image::write_png(&path, &image).expect("the stripes are written");
    path
}

/// The same scene as a glTF file: the OBJ ball's vertices in a buffer beside it, a camera, a
/// KHR_lights_punctual sun and one material (`material`, a glTF material object). With
/// `textured`, the vertices carry latitude texture coordinates and the file's one texture is
/// `stripes.png` beside it.
fn gltf_scene(dir: &Path, material: &str, textured: bool) -> PathBuf {
    let mesh = lucent_formats::mesh::load(&ball()).expect("the ball mesh loads");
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
    let mut json: serde_json::Value = serde_json::from_str(&json).expect("the JSON is valid");
    if textured {
        let offset = bin.len();
        for p in &mesh.positions {
            for v in latitude_uv(*p) {
                bin.extend_from_slice(&v.to_le_bytes());
            }
        }
        json["bufferViews"]
            .as_array_mut()
            .expect("an array")
            .push(serde_json::json!({"buffer": 0, "byteOffset": offset, "byteLength": 8 * n}));
        json["accessors"].as_array_mut().expect("an array").push(
            serde_json::json!({"bufferView": 3, "componentType": 5126, "count": n, "type": "VEC2"}),
        );
        json["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 3.into();
        json["textures"] = serde_json::json!([{"source": 0}]);
        json["images"] = serde_json::json!([{"uri": "stripes.png"}]);
        json["buffers"][0]["byteLength"] = bin.len().into();
    }
    std::fs::write(dir.join("ball.bin"), &bin).expect("the buffer is written");
    let path = dir.join("ball.gltf");
    std::fs::write(&path, json.to_string()).expect("the scene is written");
    path
}

/// KHR_materials_volume_scatter as its specification reads: the extinction from the
/// attenuation over a distance, the colour from multiscatterColor (or the file's texture 0 with
/// `textured`).
fn volume_scatter_material(textured: bool) -> String {
    let texture = if textured {
        r#", "multiscatterColorTexture": {"index": 0}"#
    } else {
        ""
    };
    let distance = MEAN_FREE_PATH_MM / UNIT_MM;
    let e = (-1.0f32).exp();
    format!(
        r#"{{"name": "wax", "pbrMetallicRoughness": {{"metallicFactor": 0.0, "roughnessFactor": 0.3}},
  "extensions": {{
    "KHR_materials_diffuse_transmission": {{"diffuseTransmissionFactor": 1.0}},
    "KHR_materials_ior": {{"ior": 1.4}},
    "KHR_materials_volume": {{"attenuationColor": [{e}, {e}, {e}], "attenuationDistance": {distance}}},
    "KHR_materials_volume_scatter": {{"multiscatterColor": [{}, {}, {}]{texture}}}
  }}}}"#,
        COLOUR[0], COLOUR[1], COLOUR[2]
    )
}

/// The look form of the same material; `texture` replaces the colour, as glTF's does.
fn look_material(texture: Option<&Path>) -> String {
    let (colour, texture) = match texture {
        Some(t) => ([1.0; 3], format!(", texture: {t:?}")),
        None => (COLOUR, String::new()),
    };
    format!(
        "Look(colour: ({}, {}, {}), distance: ({d:?}, {d:?}, {d:?}), eta: 1.4, roughness: 0.3{texture})",
        colour[0],
        colour[1],
        colour[2],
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
    let (_, lambert) = render(&gltf_scene(&dir, &opaque, false), 1);
    let (scene, translucent) = render(&gltf_scene(&dir, &volume_scatter_material(false), false), 1);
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
/// noise differs): the same image up to noise. Returns the glTF image.
fn same_image(dir: &Path, textured: bool) -> HdrImage {
    let texture = textured.then(|| stripes(dir));
    let gltf_path = gltf_scene(dir, &volume_scatter_material(textured), textured);
    let (gltf, from_gltf) = render(&gltf_path, 1);
    let (_, other_seed) = render(&gltf_path, 2);
    let mesh = if textured { ball_with_uvs(dir) } else { ball() };
    let ron_path = ron_scene(dir, &mesh, &look_material(texture.as_deref()));
    let (ron, from_ron) = render(&ron_path, 1);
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
    from_gltf
}

#[test]
fn the_look_form_and_khr_volume_scatter_render_the_same_image() {
    same_image(&out_dir("same"), false);
}

/// With a multiscatterColorTexture (the look form's texture), both forms render the same
/// two-coloured ball: the hemispheres' colours are seen where they are, red above, blue below.
#[test]
fn a_multiscatter_texture_is_seen_and_renders_as_its_look_form_does() {
    let image = same_image(&out_dir("textured"), true);
    // The ball's radius in pixels (0.3 units at 14, over a 30 degree field of view); pixels away
    // from the equator by a quarter of the radius or more, inside 0.9 of the outline.
    let (w, h) = (image.width, image.height);
    let radius = SCALE / (14.0 * 15f32.to_radians().tan()) * h as f32 / 2.0;
    let mut sums = [[0.0f64; 3]; 2];
    for y in 0..h {
        for x in 0..w {
            let sx = ((x as f32 + 0.5) - w as f32 / 2.0) / radius;
            let sy = -((y as f32 + 0.5) - h as f32 / 2.0) / radius;
            if sx * sx + sy * sy > 0.81 || sy.abs() < 0.25 {
                continue;
            }
            let half = usize::from(sy < 0.0);
            let p = image.pixels[y * w + x];
            for c in 0..3 {
                sums[half][c] += p[c] as f64;
            }
        }
    }
    let (north, south) = (sums[0][0] / sums[0][2], sums[1][0] / sums[1][2]);
    eprintln!("red / blue: {north:.3} in the northern hemisphere, {south:.3} in the southern");
    // Untextured, both hemispheres have the medium's one colour (the white highlight, in the
    // north, makes the north the bluer): the texture must turn that round by far. (The stripes'
    // exact colours are held to a closed form in tests/tests/textures.rs, without a highlight.)
    assert!(
        north > 2.5 * south,
        "the red north (red / blue {north}) and the blue south ({south}) are not seen apart"
    );
}
