//! glTF and GLB files as scenes: a file built here (three nodes under rotations and scales, its
//! own hard-edge normals, a camera, a directional and a point light, a KHR_materials_volume +
//! ior material, a preset through `extras.lucent` and an opaque floor) is checked against
//! values computed by hand, rendered, imported to RON and rendered again to the same image; and
//! hostile variants of it end in clear errors.

mod common;

use common::Outcome;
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

/// Standard base64 with padding (RFC 4648), for `data:` URIs.
fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The binary data: a unit cube (24 vertices, one normal per face, so its edges are hard) and
/// a unit floor quad, each as positions, normals and u16 indices.
struct Geometry {
    bytes: Vec<u8>,
    /// (byte offset, byte length) of each buffer view, in the order the JSON names them.
    views: Vec<(usize, usize)>,
}

const CUBE_FACES: [[f32; 3]; 6] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];

fn geometry() -> Geometry {
    let mut pos = Vec::new();
    let mut nrm = Vec::new();
    let mut idx: Vec<u16> = Vec::new();
    for n in CUBE_FACES {
        let n = glam::Vec3::from(n);
        // Two axes in the face with u x v = n, so the quad is counter-clockwise seen from outside.
        let u = if n.x.abs() > 0.5 {
            glam::Vec3::Y
        } else {
            glam::Vec3::X
        };
        let v = n.cross(u);
        let base = pos.len() as u16;
        for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            pos.push(0.5 * (n + a * u + b * v));
            nrm.push(n);
        }
        idx.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    let floor_pos = [
        [-1.0, 0.0, 1.0],
        [1.0, 0.0, 1.0],
        [1.0, 0.0, -1.0],
        [-1.0, 0.0, -1.0],
    ];
    let floor_idx: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut bytes = Vec::new();
    let mut views = Vec::new();
    let mut push = |data: Vec<u8>, bytes: &mut Vec<u8>| {
        views.push((bytes.len(), data.len()));
        bytes.extend(data);
        while !bytes.len().is_multiple_of(4) {
            bytes.push(0);
        }
    };
    let f32s = |v: &[[f32; 3]]| v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
    let vec3 = |v: &[glam::Vec3]| v.iter().map(|p| p.to_array()).collect::<Vec<_>>();
    push(f32s(&vec3(&pos)), &mut bytes);
    push(f32s(&vec3(&nrm)), &mut bytes);
    push(
        idx.iter().flat_map(|i| i.to_le_bytes()).collect(),
        &mut bytes,
    );
    push(f32s(&floor_pos), &mut bytes);
    push(f32s(&[[0.0, 1.0, 0.0]; 4]), &mut bytes);
    push(
        floor_idx.iter().flat_map(|i| i.to_le_bytes()).collect(),
        &mut bytes,
    );
    Geometry { bytes, views }
}

/// The test scene's JSON; `buffer` is the buffer object (a data URI, or the GLB chunk).
fn scene_json(g: &Geometry, buffer: &str) -> String {
    let views: Vec<String> = g
        .views
        .iter()
        .map(|(o, l)| format!(r#"{{"buffer": 0, "byteOffset": {o}, "byteLength": {l}}}"#))
        .collect();
    format!(
        r#"{{
  "asset": {{"version": "2.0", "generator": "lucent tools/tests/gltf.rs"}},
  "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_volume", "KHR_materials_ior", "KHR_materials_transmission"],
  "scene": 0,
  "scenes": [{{"nodes": [0, 1, 3, 4, 5, 6]}}],
  "nodes": [
    {{"name": "slab", "mesh": 0, "translation": [-0.6, 0.0, 0.0], "rotation": [0.0, 0.25881905, 0.0, 0.9659258], "scale": [0.5, 0.3, 0.4]}},
    {{"name": "turntable", "rotation": [0.0, 0.70710678, 0.0, 0.70710678], "children": [2]}},
    {{"name": "gem", "mesh": 1, "translation": [1.0, 0.0, 0.0], "scale": [0.5, 0.5, 0.5]}},
    {{"name": "floor", "mesh": 2, "translation": [0.0, -0.5, 0.0], "scale": [3.0, 1.0, 3.0]}},
    {{"name": "cam", "camera": 0, "translation": [0.0, 0.5, 4.0]}},
    {{"name": "sun", "rotation": [-0.5, 0.0, 0.0, 0.8660254], "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}},
    {{"name": "bulb", "translation": [1.0, 1.5, 1.0], "extensions": {{"KHR_lights_punctual": {{"light": 1}}}}}}
  ],
  "cameras": [{{"type": "perspective", "perspective": {{"yfov": 0.6, "aspectRatio": 1.0, "znear": 0.01}}}}],
  "extensions": {{"KHR_lights_punctual": {{"lights": [
    {{"type": "directional", "color": [1.0, 0.9, 0.8], "intensity": 2.0}},
    {{"type": "point", "intensity": 5.0}}
  ]}}}},
  "materials": [
    {{"name": "jade", "pbrMetallicRoughness": {{"baseColorFactor": [0.5, 0.8, 0.6, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.4}},
      "extensions": {{"KHR_materials_volume": {{"attenuationColor": [0.5, 0.8, 0.6], "attenuationDistance": 0.01}},
                     "KHR_materials_ior": {{"ior": 1.45}}, "KHR_materials_transmission": {{"transmissionFactor": 1.0}}}},
      "extras": {{"lucent": {{"sigma_s": [2.0, 2.2, 2.5], "g": 0.1}}}}}},
    {{"name": "stone", "pbrMetallicRoughness": {{"metallicFactor": 0.0, "roughnessFactor": 0.3}}, "extras": {{"lucent": {{"preset": "marble"}}}}}},
    {{"name": "ground", "pbrMetallicRoughness": {{"baseColorFactor": [0.6, 0.55, 0.5, 1.0], "metallicFactor": 0.0}}}}
  ],
  "meshes": [
    {{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1}}, "indices": 2, "material": 0}}]}},
    {{"primitives": [{{"attributes": {{"POSITION": 0, "NORMAL": 1}}, "indices": 2, "material": 1}}]}},
    {{"primitives": [{{"attributes": {{"POSITION": 3, "NORMAL": 4}}, "indices": 5, "material": 2}}]}}
  ],
  "buffers": [{buffer}],
  "bufferViews": [{views}],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 24, "type": "VEC3", "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]}},
    {{"bufferView": 1, "componentType": 5126, "count": 24, "type": "VEC3"}},
    {{"bufferView": 2, "componentType": 5123, "count": 36, "type": "SCALAR"}},
    {{"bufferView": 3, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, 0, -1], "max": [1, 0, 1]}},
    {{"bufferView": 4, "componentType": 5126, "count": 4, "type": "VEC3"}},
    {{"bufferView": 5, "componentType": 5123, "count": 6, "type": "SCALAR"}}
  ]
}}"#,
        views = views.join(", ")
    )
}

/// The test scene as glTF with its buffer in a data URI.
fn gltf_text() -> String {
    let g = geometry();
    let buffer = format!(
        r#"{{"byteLength": {}, "uri": "data:application/octet-stream;base64,{}"}}"#,
        g.bytes.len(),
        base64(&g.bytes)
    );
    scene_json(&g, &buffer)
}

/// The test scene as GLB: the JSON chunk and the binary chunk (glTF 2.0, section 4.4).
fn glb_bytes() -> Vec<u8> {
    let g = geometry();
    let mut json = scene_json(&g, &format!(r#"{{"byteLength": {}}}"#, g.bytes.len())).into_bytes();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + g.bytes.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(0x4E4F_534Au32.to_le_bytes());
    out.extend(json);
    out.extend((g.bytes.len() as u32).to_le_bytes());
    out.extend(0x004E_4942u32.to_le_bytes());
    out.extend(&g.bytes);
    out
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
            out.contains("(24 vertices, 12 triangles): translucent \"coefficients\", eta = 1.45"),
            "{out}"
        );
        assert!(out.contains("gem: scene.gl"), "{out}");
        assert!(out.contains("translucent \"marble\", eta = 1.5"), "{out}");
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
            albedo: [0.6, 0.55, 0.5]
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
    let mut loader = Loader::for_scene(&file);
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

#[test]
fn render_and_imported_ron_give_the_same_image() {
    let f = Folder::new("render");
    let glb = f.write("scene.glb", glb_bytes());
    let flags = [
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
    let render = |scene: &Path, out: &Path| {
        let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"render", &scene, &"-o", &out];
        for a in &flags {
            args.push(a);
        }
        let o = lucent(&args);
        assert!(o.ok, "{}{}", o.stdout, o.stderr);
    };
    let direct = f.dir.join("direct.png");
    render(&glb, &direct);
    let image = lucent_formats::image::read_png(&direct).unwrap();
    let lit = image
        .pixels
        .iter()
        .filter(|p| p.iter().any(|&c| c > 20))
        .count();
    assert!(
        lit > image.pixels.len() / 4,
        "the scene is lit: {lit} bright pixels"
    );

    std::fs::create_dir_all(f.dir.join("ron")).unwrap();
    let ron = f.dir.join("ron/scene.ron");
    let o = lucent(&[&"import-gltf", &glb, &"-o", &ron]);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
    let text = std::fs::read_to_string(&ron).unwrap();
    assert!(
        text.contains("mesh: \"../scene.glb\"")
            && text.contains("primitive: GltfPrimitive(\n                node: 2,"),
        "{text}"
    );
    let imported = f.dir.join("imported.png");
    render(&ron, &imported);
    let o = lucent(&[&"diff", &direct, &imported, &"--max-mean", &"0.01"]);
    assert!(o.ok, "{}{}", o.stdout, o.stderr);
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
        "1 animations ignored",
    ] {
        assert!(
            o.stdout.contains(&format!("warning: {w}")),
            "`{w}` missing from\n{}",
            o.stdout
        );
    }
}
