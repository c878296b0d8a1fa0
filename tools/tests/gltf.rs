//! glTF and GLB files as scenes: a file built here (three nodes under rotations and scales, its
//! own hard-edge normals, a camera, a directional and a point light, a KHR_materials_volume +
//! ior material, a preset through `extras.lucent` and an opaque floor) is checked against
//! values computed by hand, rendered, imported to RON and rendered again to the same image; and
//! hostile variants of it end in clear errors.

mod common;
#[path = "gltf/generated.rs"]
mod generated;
#[path = "gltf/messages.rs"]
mod messages;

use common::Outcome;
use generated::{CUBE_FACES, POSE_TIME, animated_gltf, glb_bytes, gltf_text};
use lucent_formats::material::Material;
use lucent_formats::mesh::Loader;
use lucent_formats::scene::{self, Light};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A temporary folder, removed on drop.
struct Folder {
    dir: PathBuf,
}

impl Folder {
    fn new(name: &str) -> Folder {
        let dir = std::env::temp_dir().join(format!("lucent-gltf-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Folder { dir }
    }

    fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
        let p = self.dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }
}

impl Drop for Folder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// Runs `lucent` with a deadline of 300 s (see `common::run_lucent`).
fn lucent(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Outcome {
    common::run_lucent(args, Duration::from_secs(300))
}

/// The numbers of the first line of `text` containing `marker`, after the marker.
fn numbers_after(text: &str, marker: &str) -> Vec<f32> {
    let line = text
        .lines()
        .find(|l| l.contains(marker))
        .unwrap_or_else(|| panic!("no line with `{marker}` in\n{text}"));
    let rest = &line[line.find(marker).unwrap() + marker.len()..];
    rest.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
        .filter_map(|t| t.parse().ok())
        .collect()
}

fn assert_close(got: &[f32], want: &[f32], what: &str) {
    assert!(
        got.len() >= want.len() && got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-4),
        "{what}: got {got:?}, expected {want:?}"
    );
}

#[test]
fn check_lists_objects_lights_camera_and_eta_computed_by_hand() {
    let f = Folder::new("check");
    for path in [
        f.write("scene.gltf", gltf_text()),
        f.write("scene.glb", glb_bytes()),
    ] {
        let o = lucent(&[&"check", &path]);
        assert!(o.ok, "{}{}", o.stdout, o.stderr);
        let out = &o.stdout;
        // glTF's metre: 1000 mm per scene unit.
        assert!(
            out.contains("1 scene unit = 1000 mm; output 512x512"),
            "{out}"
        );
        // The camera sits at its node's origin and looks down -Z; yfov 0.6 rad.
        let cam = numbers_after(out, "camera: eye");
        assert_close(&cam[..3], &[0.0, 0.5, 4.0], "eye");
        assert_close(&cam[3..6], &[0.0, 0.5, cam[5]], "target straight ahead");
        assert!(cam[5] < 4.0, "target in front of the eye: {cam:?}");
        assert_close(&cam[6..], &[0.0, 1.0, 0.0, 0.6f32.to_degrees()], "up, fov");
        // Every primitive is an object named after its node, with its material.
        assert!(out.contains("slab: scene.gl"), "{out}");
        assert!(
            // sigma_a = ln(1 / attenuationColor) / 10 mm, sigma_s and g from extras.lucent.
            out.contains("(24 vertices, 12 triangles): translucent \"coefficients\", sigma_a = (0.0693, 0.0223, 0.0511) per mm, sigma_s = (2.0000, 2.2000, 2.5000) per mm, g = (0.1000, 0.1000, 0.1000), eta = 1.45"),
            "{out}"
        );
        assert!(out.contains("gem: scene.gl"), "{out}");
        assert!(out.contains("translucent \"marble\", sigma_a = "), "{out}");
        assert!(
            out.contains("g = (0.0000, 0.0000, 0.0000), eta = 1.5, K"),
            "{out}"
        );
        assert!(out.contains("floor: scene.gl"), "{out}");
        assert!(
            out.contains("(4 vertices, 2 triangles): opaque, albedo [0.6, 0.55, 0.5]"),
            "{out}"
        );
        // The sun's node turns -60 degrees about x: +Z goes to (0, sin 60, cos 60).
        let sun = numbers_after(out, "directional towards");
        assert_close(&sun, &[0.0, 0.8660254, 0.5, 1.0, 0.9, 0.8, 2.0], "sun");
        let bulb = numbers_after(out, "point at");
        assert_close(&bulb, &[1.0, 1.5, 1.0, 1.0, 1.0, 1.0, 5.0], "bulb");
        // The only warning is the energy audit's about the dipole (a property of the medium, not
        // of the file): nothing in this file is ignored.
        assert!(
            out.lines()
                .filter(|l| l.contains("warning"))
                .all(|l| l.contains("the directional dipole returns")),
            "nothing in this file is ignored:\n{out}"
        );
    }
}

#[test]
fn transforms_materials_and_hard_normals_match_hand_computation() {
    let f = Folder::new("library");
    let path = f.write("scene.glb", glb_bytes());
    let file = scene::load(&path).unwrap();
    let s = &file.scene;
    assert_eq!(s.unit_mm, 1000.0);
    let names: Vec<String> = (0..s.objects.len()).map(|i| file.object_name(i)).collect();
    assert_eq!(names, ["slab", "gem", "floor"]);
    // KHR_materials_volume: sigma_a = -ln(color) / 10 mm; ior 1.45; extras.lucent sigma_s, g.
    let Material::Coefficients {
        sigma_a,
        sigma_s,
        g,
        eta,
        roughness,
        ..
    } = s.objects[0].material
    else {
        panic!("jade is given by coefficients: {:?}", s.objects[0].material)
    };
    let want = [0.5f32, 0.8, 0.6].map(|c| -c.ln() / 10.0);
    assert_close(&sigma_a, &want, "sigma_a");
    assert_eq!(
        (sigma_s, g, eta, roughness),
        ([2.0, 2.2, 2.5], [0.1; 3], 1.45, 0.4)
    );
    assert!(matches!(&s.objects[1].material, Material::Preset { name, .. } if name == "marble"));
    assert_eq!(
        s.objects[2].material,
        Material::Opaque {
            albedo: [0.6, 0.55, 0.5],
            texture: None
        }
    );
    assert!(matches!(s.lights[1], Light::Point { intensity: 5.0, .. }));

    let mut loader = Loader::default();
    // gem: the turntable's 90 degrees about y after the gem's translation (1, 0, 0) and scale
    // 0.5: the corner (0.5, 0.5, 0.5) goes to (1.25, 0.25, 0.25), then (x, z) -> (z, -x).
    let gem = loader.load(&path, s.objects[1].primitive).unwrap();
    let corner = gem
        .positions
        .iter()
        .position(|p| (glam::Vec3::from(*p) - glam::vec3(0.25, 0.25, -1.25)).length() < 1e-5)
        .unwrap_or_else(|| panic!("no corner at (0.25, 0.25, -1.25): {:?}", gem.positions));
    // The +x face's normal turns to -z.
    let n = glam::Vec3::from(gem.normals[corner]);
    assert!((n - glam::Vec3::NEG_Z).length() < 1e-5, "{n}");
    // slab: rotation 30 degrees about y and the non-uniform scale (0.5, 0.3, 0.4). Its faces
    // stay planes, so every vertex normal is the rotated face normal, and each corner keeps
    // three different normals: the edges stay hard.
    let slab = loader.load(&path, s.objects[0].primitive).unwrap();
    let r = glam::Quat::from_rotation_y(30f32.to_radians());
    let faces: Vec<glam::Vec3> = CUBE_FACES
        .iter()
        .map(|n| r * glam::Vec3::from(*n))
        .collect();
    for (i, n) in slab.normals.iter().enumerate() {
        let n = glam::Vec3::from(*n);
        assert!(
            (n - faces[i / 4]).length() < 1e-5,
            "vertex {i}: normal {n}, face normal {}",
            faces[i / 4]
        );
    }
    let p = glam::Vec3::from(slab.positions[0]);
    let at_corner: Vec<glam::Vec3> = (0..24)
        .filter(|&i| (glam::Vec3::from(slab.positions[i]) - p).length() < 1e-6)
        .map(|i| glam::Vec3::from(slab.normals[i]))
        .collect();
    assert_eq!(at_corner.len(), 3, "three faces meet at a cube corner");
    assert!(
        at_corner[0].dot(at_corner[1]).abs() < 1e-5 && at_corner[1].dot(at_corner[2]).abs() < 1e-5
    );
    // The slab's corner (0.5, 0.5, 0.5) is (0.25, 0.15, 0.2) after the scale, rotated and moved.
    let want = r * glam::vec3(0.25, 0.15, 0.2) + glam::vec3(-0.6, 0.0, 0.0);
    assert!(
        slab.positions
            .iter()
            .any(|q| (glam::Vec3::from(*q) - want).length() < 1e-5),
        "no slab corner at {want}"
    );
}

/// A glTF scene's meshes come from the parse made when the scene was read: with the file gone
/// afterwards they still load.
#[test]
fn a_gltf_scene_is_parsed_once() {
    let f = Folder::new("once");
    let path = f.write("scene.gltf", gltf_text());
    let file = scene::load(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    let mut loader = file.mesh_loader();
    for (i, o) in file.scene.objects.iter().enumerate() {
        let mesh = loader.load(&file.mesh_paths[i], o.primitive);
        assert!(mesh.is_ok(), "object {i}: {:?}", mesh.err());
    }
    // Without the scene's parse, the file is read again (and is not there).
    let o = &file.scene.objects[0];
    assert!(
        Loader::default()
            .load(&file.mesh_paths[0], o.primitive)
            .is_err()
    );
}

#[test]
fn obj_normals_are_kept() {
    let f = Folder::new("obj");
    // Two triangles folded along x = 0 with one normal per face: the fold stays sharp.
    let obj = "v 0 0 0\nv 0 1 0\nv -1 0 1\nv 1 0 1\nvn -0.70710678 0 0.70710678\nvn 0.70710678 0 0.70710678\nf 1//1 3//1 2//1\nf 1//2 2//2 4//2\n";
    let path = f.write("fold.obj", obj);
    let m = lucent_formats::mesh::load(&path).unwrap();
    let s = std::f32::consts::FRAC_1_SQRT_2;
    assert_eq!(
        m.positions.len(),
        6,
        "a vertex with two normals is two vertices"
    );
    for (face, want) in [[-s, 0.0, s], [s, 0.0, s]].into_iter().enumerate() {
        for &v in &m.indices[face] {
            let n = glam::Vec3::from(m.normals[v as usize]);
            assert!(
                (n - glam::Vec3::from(want)).length() < 1e-6,
                "face {face}: {n}"
            );
        }
    }
    // Split vertices at one position still close the surface.
    assert_eq!(
        m.topology().boundary_edges,
        4,
        "the fold's shared edge is no boundary"
    );
}

/// The flags of a small, quick render: size, frames, samples, directions, map size.
const SMALL: [&str; 10] = [
    "--size",
    "48x48",
    "--frames",
    "2",
    "--samples",
    "4",
    "--directions",
    "4",
    "--radiance-size",
    "32",
];

/// Renders `scene` to `out` at a small size and few frames.
fn render_small(scene: &Path, out: &Path) {
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"render", &scene, &"-o", &out];
    for a in &SMALL {
        args.push(a);
    }
    let o = lucent(&args);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
}

/// Fails unless more than a quarter of the PNG's pixels are lit.
fn assert_lit(png: &Path) {
    let image = lucent_formats::image::read_png(png).unwrap();
    let lit = image
        .pixels
        .iter()
        .filter(|p| p.iter().any(|&c| c > 20))
        .count();
    assert!(
        lit > image.pixels.len() / 4,
        "the scene is lit: {lit} bright pixels"
    );
}

/// Imports `gltf` to `ron/scene.ron` in the folder, renders it and fails unless the image is
/// the direct render `direct` of the glTF file (FLIP mean at most 0.01); returns the RON text.
fn import_renders_the_same(f: &Folder, gltf: &Path, direct: &Path) -> String {
    std::fs::create_dir_all(f.dir.join("ron")).unwrap();
    let ron = f.dir.join("ron/scene.ron");
    let o = lucent(&[&"import-gltf", &gltf, &"-o", &ron]);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    let imported = f.dir.join("imported.png");
    render_small(&ron, &imported);
    let o = lucent(&[&"diff", &direct, &imported, &"--max-mean", &"0.01"]);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    std::fs::read_to_string(&ron).unwrap()
}

#[test]
fn render_and_imported_ron_give_the_same_image() {
    let f = Folder::new("render");
    let glb = f.write("scene.glb", glb_bytes());
    let direct = f.dir.join("direct.png");
    render_small(&glb, &direct);
    assert_lit(&direct);
    let text = import_renders_the_same(&f, &glb, &direct);
    assert!(
        text.contains("mesh: \"../scene.glb\"")
            && text.contains("primitive: GltfPrimitive(\n                node: 2,"),
        "{text}"
    );
    // The importer never writes over its input, and writes scenes only.
    let o = lucent(&[&"import-gltf", &glb, &"-o", &f.dir.join("scene.png")]);
    assert!(!o.ok && o.stderr.contains(".ron"), "{}", o.stderr);
}

/// `lucent check` on `json` written as a .gltf file fails with every part of `expect` in its
/// message.
fn check_fails(f: &Folder, name: &str, json: &str, expect: &[&str]) {
    let path = f.write(name, json);
    let o = lucent(&[&"check", &path]);
    assert!(!o.ok, "{name} was accepted:\n{}", o.stdout);
    for e in expect {
        assert!(
            o.stderr.contains(e),
            "{name}: `{e}` missing from\n{}",
            o.stderr
        );
    }
}

#[test]
fn hostile_scenes_are_clear_errors() {
    let f = Folder::new("hostile");
    let good = gltf_text();
    // A cycle through the turntable and the gem.
    let cycle = good.replace(
        r#""scale": [0.5, 0.5, 0.5]}"#,
        r#""scale": [0.5, 0.5, 0.5], "children": [1]}"#,
    );
    check_fails(
        &f,
        "cycle.gltf",
        &cycle,
        &["cycle.gltf", "reached twice", "trees"],
    );
    // Float indices.
    let float = good.replace(
        r#""componentType": 5123, "count": 36"#,
        r#""componentType": 5126, "count": 36"#,
    );
    check_fails(
        &f,
        "float.gltf",
        &float,
        &["float.gltf", "index accessor 2", "F32"],
    );
    // A count far beyond the buffer.
    let huge = good.replace(
        r#""count": 24, "type": "VEC3", "min""#,
        r#""count": 2000000000, "type": "VEC3", "min""#,
    );
    check_fails(
        &f,
        "huge.gltf",
        &huge,
        &["huge.gltf", "POSITION accessor 0"],
    );
    // Normals that do not match the positions.
    let normals = good.replace(
        r#""count": 24, "type": "VEC3"}"#,
        r#""count": 4, "type": "VEC3"}"#,
    );
    check_fails(
        &f,
        "normals.gltf",
        &normals,
        &["normals.gltf", "NORMAL accessor 1", "4 elements for 24"],
    );
    // Values the scene cannot hold.
    let laser = good.replace(r#""type": "point""#, r#""type": "laser""#);
    check_fails(
        &f,
        "laser.gltf",
        &laser,
        &["laser.gltf", "node 6 \"bulb\": light 1", "\"laser\""],
    );
    let black = good.replace(
        r#""attenuationColor": [0.5, 0.8, 0.6]"#,
        r#""attenuationColor": [0.0, 0.8, 0.6]"#,
    );
    check_fails(
        &f,
        "black.gltf",
        &black,
        &["black.gltf", "material 0 \"jade\"", "attenuationColor"],
    );
    let typo = good.replace(r#""preset": "marble""#, r#""presett": "marble""#);
    check_fails(
        &f,
        "typo.gltf",
        &typo,
        &["typo.gltf", "material 1 \"stone\"", "presett"],
    );
    let eta = good.replace(r#""ior": 1.45"#, r#""ior": 1e30"#);
    check_fails(&f, "eta.gltf", &eta, &["eta.gltf", "slab", "eta"]);
    let bright = good.replace(r#""intensity": 2.0"#, r#""intensity": 1e30"#);
    check_fails(
        &f,
        "bright.gltf",
        &bright,
        &["bright.gltf", "light 0", "irradiance"],
    );
    let nolight = good.replace(r#"{"light": 1}"#, r#"{"light": 7}"#);
    check_fails(
        &f,
        "nolight.gltf",
        &nolight,
        &["nolight.gltf", "light 7 does not exist"],
    );
    let fov = good.replace(r#""yfov": 0.6"#, r#""yfov": -1.0"#);
    check_fails(&f, "fov.gltf", &fov, &["fov.gltf"]);
}

#[test]
fn ignored_parts_are_warnings() {
    let f = Folder::new("warnings");
    let text = gltf_text()
        .replace(r#""type": "point""#, r#""type": "spot", "spot": {"outerConeAngle": 0.5}"#)
        .replace(r#""metallicFactor": 0.0}}"#, r#""metallicFactor": 0.0}, "emissiveFactor": [0.1, 0.0, 0.0]}"#)
        .replace(r#""NORMAL": 1}, "indices": 2, "material": 1"#, r#""NORMAL": 1, "COLOR_0": 1}, "indices": 2, "material": 1"#)
        .replace(r#""cameras": [{"type": "perspective""#, r#""animations": [{"channels": [], "samplers": []}], "cameras": [{"type": "perspective""#);
    let path = f.write("extra.gltf", text);
    let o = lucent(&[&"check", &path]);
    assert!(o.ok, "{}", o.stderr);
    for w in [
        "node 6 \"bulb\": light 1: spot light approximated by a point light",
        "material 2 \"ground\": emissiveFactor ignored",
        "vertex attribute COLOR_0 ignored",
    ] {
        assert!(
            o.stdout.contains(&format!("warning: {w}")),
            "`{w}` missing from\n{}",
            o.stdout
        );
    }
}

/// content/gltf/translucent_scene.glb, exported by Blender's glTF exporter from
/// content/gltf/make_translucent_scene.py.
fn blender_scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/gltf/translucent_scene.glb")
}

/// A Blender direction (+Z up, -Y forward) in glTF's frame (+Y up, +Z forward), as the exporter
/// converts every position and direction.
fn from_blender(v: glam::Vec3) -> glam::Vec3 {
    glam::Vec3::new(v.x, v.z, -v.y)
}

/// Blender's XYZ Euler angles in degrees as a rotation (X first, then Y, then Z).
fn blender_rotation(deg: [f32; 3]) -> glam::Quat {
    let [x, y, z] = deg.map(f32::to_radians);
    glam::Quat::from_euler(glam::EulerRot::ZYX, z, y, x)
}

#[test]
fn the_blender_scene_is_checked_as_the_script_built_it() {
    let o = lucent(&[&"check", &blender_scene()]);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    let out = &o.stdout;
    // The script's scene custom property `lucent`, exported as the scene's extras.
    assert!(out.contains("1 scene unit = 10 mm"), "{out}");
    // A 4:3 render resolution gives the camera's aspect ratio: 512 rows, 683 columns.
    assert!(out.contains("output 683x512"), "{out}");
    // The camera at Blender (0, -6.5, 3.2), turned 66 degrees about X, a 40 mm lens on the
    // 36 mm sensor: the vertical field of view of a 4:3 image is 2 atan(18 / 40 * 3 / 4).
    let cam = numbers_after(out, "camera: eye");
    let turn = blender_rotation([66.0, 0.0, 0.0]);
    let forward = from_blender(turn * glam::Vec3::NEG_Z);
    let up = from_blender(turn * glam::Vec3::Y);
    let eye = from_blender(glam::Vec3::new(0.0, -6.5, 3.2));
    assert_close(&cam[..3], &eye.to_array(), "eye");
    let seen = (glam::Vec3::from_slice(&cam[3..6]) - eye).normalize();
    assert_close(&seen.to_array(), &forward.to_array(), "view direction");
    assert_close(&cam[6..9], &up.to_array(), "up");
    let fov = 2.0 * (18.0f32 / 40.0 * 0.75).atan().to_degrees();
    assert!((cam[9] - fov).abs() < 1e-3, "fov {} vs {fov}", cam[9]);
    // Smooth icosphere (Blender's 3 subdivisions: 320 faces, 2 + 320 / 2 vertices shared by
    // their faces), cube with sharp edges (4 vertices per face, 24), floor quad.
    let marble = lucent_formats::material::preset("marble")
        .unwrap()
        .medium
        .eta;
    for expect in [
        // Without extras.lucent.sigma_s the scattering is 1 per mm (glTF has no coefficient).
        "Jade sphere: translucent_scene.glb (162 vertices, 320 triangles): translucent \"coefficients\", sigma_a = (0.0525, 0.0112, 0.0399) per mm, sigma_s = (1.0000, 1.0000, 1.0000) per mm, g = (0.0000, 0.0000, 0.0000), eta = 1.4,".to_string(),
        format!("g = (0.0000, 0.0000, 0.0000), eta = {marble}, K"),
        "Marble cube: translucent_scene.glb (24 vertices, 12 triangles): translucent \"marble\", sigma_a = ".to_string(),
        "Floor: translucent_scene.glb (4 vertices, 2 triangles): opaque, albedo [0.5, 0.45, 0.4]".to_string(),
    ] {
        assert!(out.contains(&expect), "`{expect}` missing from\n{out}");
    }
    // The sun: 3 W/m^2 at 683 lm/W, shining down its local -Z.
    let sun = numbers_after(out, "directional towards");
    let towards = from_blender(blender_rotation([40.0, 25.0, 20.0]) * glam::Vec3::Z);
    assert_close(
        &sun[..6],
        &[towards.x, towards.y, towards.z, 1.0, 1.0, 1.0],
        "sun",
    );
    assert!(
        (sun[6] - 3.0 * 683.0).abs() < 0.5,
        "sun irradiance {}",
        sun[6]
    );
    // Point and spot: W / (4 pi) at 683 lm/W in candela, divided by (0.01 m per unit)^2.
    let points: Vec<Vec<f32>> = out
        .lines()
        .filter(|l| l.contains("point at"))
        .map(|l| numbers_after(l, "point at"))
        .collect();
    assert_eq!(points.len(), 2, "{out}");
    for (p, (at, colour, watts)) in points.iter().zip([
        ([-2.5, -2.0, 2.5], [1.0, 0.85, 0.7], 0.05f32),
        ([2.0, 2.5, 3.0], [1.0, 1.0, 1.0], 0.03),
    ]) {
        let at = from_blender(glam::Vec3::from(at)).to_array();
        assert_close(&p[..6], &[at, colour].concat(), "point light");
        let intensity = watts * 683.0 / (4.0 * std::f32::consts::PI) / 1e-4;
        assert!(
            (p[6] / intensity - 1.0).abs() < 1e-4,
            "{} vs {intensity}",
            p[6]
        );
    }
    // What the scene leaves out is listed.
    for expect in [
        "node 7 \"Spot\": light 2: spot light approximated by a point light",
        "material 0 \"Jade\": KHR_materials_volume: thicknessFactor ignored",
        "material 0 \"Jade\": translucent without extras.lucent.sigma_s",
        "material 2 \"Floor\": doubleSided ignored",
        "camera 0: zfar ignored",
    ] {
        assert!(out.contains(expect), "`{expect}` missing from\n{out}");
    }
}

#[test]
fn the_blender_scene_renders_and_its_ron_import_renders_the_same() {
    let f = Folder::new("blender");
    let direct = f.dir.join("direct.png");
    render_small(&blender_scene(), &direct);
    assert_lit(&direct);
    let text = import_renders_the_same(&f, &blender_scene(), &direct);
    assert!(text.contains("exposure: 0.00146"), "{text}");
}

/// `lucent render --time T` of an animated file is the image of the same scene with its nodes
/// posed, by hand, where the animation's closed-form motion puts them at T: for translation,
/// rotation (carrying a child) and non-uniform scale channels, with each interpolation. The
/// rest pose differs from the posed scene, so a time that is not applied fails the test.
#[test]
fn render_at_a_time_is_the_scene_posed_at_that_time() {
    let f = Folder::new("animated");
    for interpolation in ["LINEAR", "STEP", "CUBICSPLINE"] {
        let (animated, posed) = animated_gltf(interpolation);
        let animated = f.write(&format!("{interpolation}.gltf"), animated);
        let posed = f.write(&format!("{interpolation}_posed.gltf"), posed);
        let (timed_png, posed_png, rest_png) = (
            f.dir.join(format!("{interpolation}_timed.png")),
            f.dir.join(format!("{interpolation}_posed.png")),
            f.dir.join(format!("{interpolation}_rest.png")),
        );
        render_small(&posed, &posed_png);
        assert_lit(&posed_png);
        let time = POSE_TIME.to_string();
        let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> =
            vec![&"render", &animated, &"-o", &timed_png, &"--time", &time];
        args.extend(SMALL.iter().map(|a| a as &dyn AsRef<std::ffi::OsStr>));
        let o = lucent(&args);
        assert!(o.ok, "{interpolation}: {}{}", o.stdout, o.stderr);
        let o = lucent(&[&"diff", &posed_png, &timed_png, &"--max-mean", &"0.01"]);
        assert!(o.ok, "{interpolation}: {}{}", o.stdout, o.stderr);
        eprintln!("{interpolation}, posed against --time: {}", o.stdout.trim());
        render_small(&animated, &rest_png);
        let o = lucent(&[&"diff", &posed_png, &rest_png, &"--max-mean", &"0.01"]);
        eprintln!("{interpolation}, posed against rest: {}", o.stdout.trim());
        assert!(
            !o.ok,
            "{interpolation}: the rest pose renders like the posed scene, so the test cannot tell"
        );
    }
}

/// `lucent check` lists an animation with its length, channels and interpolation; a time range
/// renders one image per frame of the rate, named by number; a RON scene, a missing animation
/// and a bad range are clear errors.
#[test]
fn animations_are_listed_and_rendered_as_sequences() {
    let f = Folder::new("sequence");
    let (animated, _) = animated_gltf("LINEAR");
    let animated = f.write("anim.gltf", animated);
    let o = lucent(&[&"check", &animated]);
    assert!(o.ok, "{}", o.stderr);
    assert!(
        o.stdout
            .contains("0 \"motion\": 2.000 s, 3 channels on 3 nodes (LINEAR)"),
        "{}",
        o.stdout
    );
    let out = f.dir.join("seq.png");
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![
        &"render",
        &animated,
        &"-o",
        &out,
        &"--time",
        &"0..1",
        &"--fps",
        &"2",
        &"--animation",
        &"motion",
    ];
    args.extend(SMALL.iter().map(|a| a as &dyn AsRef<std::ffi::OsStr>));
    let o = lucent(&args);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    for i in 0..3 {
        assert_lit(&f.dir.join(format!("seq_{i:04}.png")));
    }
    assert!(!f.dir.join("seq_0003.png").exists() && !out.exists());
    let o = lucent(&[
        &"diff",
        &f.dir.join("seq_0000.png"),
        &f.dir.join("seq_0002.png"),
        &"--max-mean",
        &"0.01",
    ]);
    assert!(
        !o.ok,
        "the first and last images of the sequence are the same"
    );
    for (scene, flags, expect) in [
        (
            &animated,
            vec!["--animation", "walk"],
            "no such animation (the scene has 0 \"motion\")",
        ),
        (&animated, vec!["--time", "2..1"], "ends before it starts"),
        (
            &animated,
            vec!["--time", "1..2", "--fps", "0"],
            "not a frame rate",
        ),
    ] {
        let time = ["--time", "1"];
        let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"render", scene, &"-o", &out];
        if !flags.contains(&"--time") {
            args.extend(time.iter().map(|a| a as &dyn AsRef<std::ffi::OsStr>));
        }
        args.extend(flags.iter().map(|a| a as &dyn AsRef<std::ffi::OsStr>));
        let o = lucent(&args);
        assert!(
            !o.ok && o.stderr.contains(expect),
            "{flags:?}: {}",
            o.stderr
        );
    }
    let ron = Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/scenes/sphere_potato.ron");
    let o = lucent(&[&"render", &ron, &"-o", &out, &"--time", &"1"]);
    assert!(
        !o.ok && o.stderr.contains("a RON scene has no animations"),
        "{}",
        o.stderr
    );
}

/// Playing an animation on a loaded scene moves its objects through their transforms, with the
/// renderer kept: after the move the image is that of the scene loaded posed at the time. A
/// motion that transforms cannot show (the gem's uneven scale) is refused, with nothing moved.
#[test]
fn posing_a_loaded_scene_moves_its_objects_as_loading_it_posed_does() {
    use lucent_engine::animate::{NotRigid, pose};
    use lucent_engine::extract::extract;
    use lucent_engine::gpu::context::GpuContext;
    use lucent_engine::gpu::renderer::Renderer;
    use lucent_engine::world::Scene;
    use lucent_formats::animation::{Playing, Pose};
    let f = Folder::new("pose");
    let (uneven, _) = animated_gltf("LINEAR");
    let uneven = f.write("uneven.gltf", &uneven);
    let mut scene = Scene::load(&uneven).unwrap();
    let before: Vec<_> = scene
        .objects()
        .iter()
        .map(|(id, _)| scene.transform(*id))
        .collect();
    assert_eq!(
        pose(&mut scene, Playing::All, POSE_TIME),
        Err(NotRigid::Uneven {
            object: "gem".into()
        })
    );
    let after: Vec<_> = scene
        .objects()
        .iter()
        .map(|(id, _)| scene.transform(*id))
        .collect();
    assert_eq!(before, after, "a refused pose moves nothing");
    // Without the scale channel the motion is rigid: the slab slides, the turntable turns the gem.
    let rigid = std::fs::read_to_string(&uneven).unwrap().replacen(
        r#", {"sampler": 2, "target": {"node": 2, "path": "scale"}}"#,
        "",
        1,
    );
    let rigid = f.write("rigid.gltf", rigid);
    let small = |mut s: Scene| {
        let st = &mut s.settings;
        st.size = (48, 48);
        st.samples = 4;
        st.radiance_size = 32;
        lucent_engine::systems::set_radiance_directions(&mut s, 4);
        s
    };
    let ctx = GpuContext::new_headless().unwrap();
    let render = |renderer: &mut Renderer, scene: &Scene| {
        for _ in 0..4 {
            renderer.render_frame(&ctx, &extract(scene)).unwrap();
        }
        renderer.read_hdr(&ctx)
    };
    let mut scene = small(Scene::load(&rigid).unwrap());
    let mut renderer = Renderer::new(&ctx, &scene).unwrap();
    let rest = render(&mut renderer, &scene);
    pose(&mut scene, Playing::All, POSE_TIME).unwrap();
    let moved = render(&mut renderer, &scene);
    let work = renderer.last_work();
    let seconds = POSE_TIME;
    let posed = small(
        Scene::load_posed(
            &rigid,
            Some(Pose {
                playing: Playing::All,
                seconds,
            }),
        )
        .unwrap(),
    );
    let loaded = render(&mut Renderer::new(&ctx, &posed).unwrap(), &posed);
    let tone = lucent_formats::scene::ToneMap::Srgb;
    let flip = |a, b| {
        lucent_engine::imagediff::flip_hdr(a, b, 1.0, tone)
            .unwrap()
            .mean
    };
    let (same, apart) = (flip(&moved, &loaded), flip(&rest, &loaded));
    eprintln!(
        "FLIP posed in place against loaded posed {same:.4}, rest against posed {apart:.4}; {work:?}"
    );
    assert!(
        same <= 0.01,
        "posed in place differs from loaded posed: FLIP mean {same}"
    );
    assert!(
        apart > 0.03,
        "the motion does not show: FLIP mean {apart} from the rest pose"
    );
}
