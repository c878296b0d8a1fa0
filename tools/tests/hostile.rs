//! Hostile and careless input to the `lucent` command line: every case ends in a clear error
//! (non-zero exit, a message naming the file and the field or limit) or a correct result,
//! never a panic, a hang, a NaN or a destroyed input. Each case works in its own temporary
//! folder; none of them needs a GPU (outputs are refused before any rendering starts).

#[path = "hostile/commands.rs"]
mod commands;
mod common;

use common::Outcome;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// A temporary folder with a triangle mesh, removed on drop.
struct Folder {
    dir: PathBuf,
}

impl Folder {
    fn new(name: &str) -> Folder {
        let dir =
            std::env::temp_dir().join(format!("lucent-hostile-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        Folder { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
        let p = self.path(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    /// A scene from its parts: `camera`, `settings` (may be empty), objects and lights.
    fn scene(&self, name: &str, parts: &Parts) -> PathBuf {
        self.write(
            name,
            format!(
                "Scene(\n    unit_mm: {},\n    camera: {},\n    settings: ({}),\n    objects: [{}],\n    lights: [{}],\n)\n",
                parts.unit_mm, parts.camera, parts.settings, parts.objects, parts.lights
            ),
        )
    }

    fn mkfifo(&self, name: &str) -> Option<PathBuf> {
        let p = self.path(name);
        let ok = Command::new("mkfifo")
            .arg(&p)
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(p)
    }
}

impl Drop for Folder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

struct Parts {
    unit_mm: &'static str,
    camera: String,
    settings: String,
    objects: String,
    lights: String,
}

impl Default for Parts {
    fn default() -> Self {
        Parts {
            unit_mm: "10.0",
            camera: "(eye: (0, 0, 5), target: (0, 0, 0))".into(),
            settings: String::new(),
            objects: r#"(name: "tri", mesh: "tri.obj", material: Preset(name: "potato"))"#.into(),
            lights: "Directional(direction: (0, 1, 0), irradiance: 1.0)".into(),
        }
    }
}

/// Runs `lucent` with a deadline of 60 s (see `common::run_lucent`).
fn lucent(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Outcome {
    common::run_lucent(args, Duration::from_secs(60))
}

/// Runs `lucent`, expects a failure and returns stderr.
fn fails(args: &[&dyn AsRef<std::ffi::OsStr>]) -> String {
    let o = lucent(args);
    assert!(
        !o.ok,
        "expected a failure, got success:\n{}\n{}",
        o.stdout, o.stderr
    );
    o.stderr
}

fn check_fails(scene: &Path) -> String {
    fails(&[&"check", &scene])
}

fn assert_has(text: &str, parts: &[&str]) {
    for p in parts {
        assert!(text.contains(p), "expected `{p}` in:\n{text}");
    }
}

/// A glTF triangle: three positions, then three indices of `index_type` (a glTF component type,
/// 5123 = u16, 5126 = f32) in one embedded buffer, with the node list `nodes`.
fn gltf(index_type: u32, nodes: &str) -> String {
    let (data, index_bytes) = match index_type {
        5126 => (FLOAT_INDICES, 12u32),
        _ => (SHORT_INDICES, 6),
    };
    let length = 36 + index_bytes.next_multiple_of(4);
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}], "nodes": {nodes}, "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}], "buffers": [{{"byteLength": {length}, "uri": "data:application/octet-stream;base64,{data}"}}], "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": {index_bytes}}}], "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}}, {{"bufferView": 1, "componentType": {index_type}, "count": 3, "type": "SCALAR"}}]}}"#
    )
}

const FLOAT_INDICES: &str = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAgD8AAABA";
const SHORT_INDICES: &str = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA=";

fn scene_with_mesh(f: &Folder, mesh: &str) -> PathBuf {
    f.scene(
        "s.ron",
        &Parts {
            objects: format!(r#"(name: "m", mesh: "{mesh}", material: Preset(name: "potato"))"#),
            ..Parts::default()
        },
    )
}

#[test]
fn gltf_float_indices_and_node_cycles_are_errors_not_crashes() {
    let f = Folder::new("gltf");
    let one = r#"[{"mesh": 0}]"#;
    f.write("good.gltf", gltf(5123, one));
    assert!(lucent(&[&"check", &scene_with_mesh(&f, "good.gltf")]).ok);
    f.write("float.gltf", gltf(5126, one));
    let e = check_fails(&scene_with_mesh(&f, "float.gltf"));
    assert_has(&e, &["float.gltf", "index accessor 1", "F32"]);
    // Node 0 is its own child; node 1 is a child of 0 and of itself.
    for (name, nodes) in [
        ("self.gltf", r#"[{"mesh": 0, "children": [0]}]"#),
        (
            "loop.gltf",
            r#"[{"mesh": 0, "children": [1]}, {"children": [0]}]"#,
        ),
    ] {
        f.write(name, gltf(5123, nodes));
        let e = check_fails(&scene_with_mesh(&f, name));
        assert_has(&e, &[name, "reached twice", "trees"]);
    }
    // A node matrix of 1e30 would put NaN normals into the image.
    let huge =
        r#"[{"mesh": 0, "matrix": [1e30, 0, 0, 0, 0, 1e30, 0, 0, 0, 0, 1e30, 0, 0, 0, 0, 1]}]"#;
    f.write("huge.gltf", gltf(5123, huge));
    let e = check_fails(&scene_with_mesh(&f, "huge.gltf"));
    assert_has(&e, &["huge.gltf", "not within 1e7"]);
    // An external buffer that is a device is never read, inside the folder or out of it.
    let dev = gltf(5123, one).replace(
        &format!("data:application/octet-stream;base64,{SHORT_INDICES}"),
        "../../../../../../../../dev/zero",
    );
    f.write("dev.gltf", dev);
    let e = check_fails(&scene_with_mesh(&f, "dev.gltf"));
    assert_has(&e, &["dev/zero", "leads out of the folder"]);
    std::os::unix::fs::symlink("/dev/zero", f.path("zero.bin")).unwrap();
    let dev = gltf(5123, one).replace(
        &format!("data:application/octet-stream;base64,{SHORT_INDICES}"),
        "zero.bin",
    );
    f.write("devlink.gltf", dev);
    let o = common::run_lucent_with(
        &[&"check", &scene_with_mesh(&f, "devlink.gltf")],
        &[("LUCENT_GLTF_ALLOW_OUTSIDE", "1")],
        Duration::from_secs(60),
    );
    assert!(!o.ok);
    assert_has(&o.stderr, &["zero.bin", "character device"]);
}

#[test]
fn obj_material_libraries_are_never_opened() {
    let f = Folder::new("mtllib");
    let mut libs = vec!["/dev/zero".to_string()];
    libs.extend(f.mkfifo("pipe.mtl").map(|p| p.display().to_string()));
    for lib in libs {
        f.write(
            "m.obj",
            format!("mtllib {lib}\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        );
        let o = lucent(&[&"check", &scene_with_mesh(&f, "m.obj")]);
        assert!(o.ok, "{lib}: {}", o.stderr);
    }
}

#[test]
fn mesh_paths_that_are_not_files_say_what_they_are() {
    let f = Folder::new("notfile");
    std::fs::create_dir(f.path("folder.obj")).unwrap();
    let e = check_fails(&scene_with_mesh(&f, "folder.obj"));
    assert_has(&e, &["`folder.obj` is a folder"]);
    let e = check_fails(&scene_with_mesh(&f, "/dev/zero"));
    assert_has(&e, &["`/dev/zero` is a character device"]);
    if f.mkfifo("fifo.obj").is_some() {
        let e = check_fails(&scene_with_mesh(&f, "fifo.obj"));
        assert_has(&e, &["`fifo.obj` is a FIFO"]);
    }
    let e = check_fails(&scene_with_mesh(&f, "nope.obj"));
    assert_has(&e, &["`nope.obj` does not exist"]);
}

#[test]
fn import_env_bounds_its_work() {
    let f = Folder::new("bounds");
    let map = f.path("map.exr");
    write_map(&map, 64, 32, |_, _| [1.0; 3]);
    let e = fails(&[
        &"import-env",
        &map,
        &"-o",
        &f.path("l.ron"),
        &"--relax",
        &"4294967295",
    ]);
    assert_has(&e, &["relaxation steps must be at most 64", "4294967295"]);
    let e = fails(&[
        &"import-env",
        &map,
        &"-o",
        &f.path("l.ron"),
        &"--count",
        &"100000",
    ]);
    assert_has(&e, &["light count must be between 1 and 256", "100000"]);
    assert!(!f.path("l.ron").exists());
}

fn write_map(path: &Path, w: usize, h: usize, value: impl Fn(usize, usize) -> [f32; 3]) {
    let mut img = lucent_formats::image::HdrImage::new(w, h);
    for y in 0..h {
        for x in 0..w {
            img.pixels[y * w + x] = value(x, y);
        }
    }
    lucent_formats::image::write_exr(path, &img).unwrap();
}

#[test]
fn non_finite_and_overflowing_scene_values_are_refused() {
    let f = Folder::new("floats");
    let cases: Vec<(Parts, &[&str])> = vec![
        (
            Parts {
                settings: "background: (NaN, 0, 0)".into(),
                ..Parts::default()
            },
            &["settings: background", "NaN"],
        ),
        (
            Parts {
                settings: "background: (1e39, 0, 0)".into(),
                ..Parts::default()
            },
            &["settings: background", "beyond the 3.4e38 range"],
        ),
        (
            Parts {
                lights: "Directional(direction: (1e30, 1e30, 0), irradiance: 1.0)".into(),
                ..Parts::default()
            },
            &["light 0", "not a direction"],
        ),
        (
            Parts {
                unit_mm: "1e30",
                ..Parts::default()
            },
            &["unit_mm", "1e-6 to 1e6"],
        ),
        (
            Parts {
                unit_mm: "1e39",
                ..Parts::default()
            },
            &["unit_mm = inf (a number beyond the 3.4e38 range"],
        ),
        (
            Parts {
                objects: r#"(name: "dense", mesh: "tri.obj", material: Preset(name: "potato", density: 1e30))"#.into(),
                ..Parts::default()
            },
            &["\"dense\"", "sigma_a x density x unit_mm", "1e6"],
        ),
        (
            Parts {
                objects: r#"(name: "c", mesh: "tri.obj", material: Coefficients(sigma_a: (1e30, 1, 1), sigma_s: (1, 1, 1), eta: 1.3))"#.into(),
                ..Parts::default()
            },
            &["\"c\"", "sigma_a x density x unit_mm"],
        ),
        (
            Parts {
                objects: r#"(name: "big", mesh: "tri.obj", transform: (scale: 1e9), material: Preset(name: "potato"))"#.into(),
                ..Parts::default()
            },
            &["\"big\"", "scale"],
        ),
        (
            Parts {
                lights: "Point(position: (0, 2, 0), intensity: 1e30)".into(),
                ..Parts::default()
            },
            &["light 0", "intensity x color", "1e12"],
        ),
    ];
    for (i, (parts, expected)) in cases.iter().enumerate() {
        let e = check_fails(&f.scene(&format!("s{i}.ron"), parts));
        assert_has(&e, expected);
        assert_has(&e, &[&format!("s{i}.ron")]);
    }
    f.write("far.obj", "v 1e19 0 0\nv 0 1e19 0\nv 0 0 1e19\nf 1 2 3\n");
    let e = check_fails(&scene_with_mesh(&f, "far.obj"));
    assert_has(&e, &["far.obj", "vertex 0", "not within 1e7"]);
    // Within the file's limit, but not once scaled.
    f.write("wide.obj", "v 1e6 0 0\nv 0 1e6 0\nv 0 0 1e6\nf 1 2 3\n");
    let s = f.scene(
        "wide.ron",
        &Parts {
            objects: r#"(name: "w", mesh: "wide.obj", transform: (scale: 100.0), material: Preset(name: "potato"))"#.into(),
            ..Parts::default()
        },
    );
    assert_has(&check_fails(&s), &["\"w\"", "after scale and translation"]);
}

#[test]
fn environment_backgrounds_and_light_lists_with_nan_or_huge_values_are_refused() {
    let f = Folder::new("envnan");
    let lights = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/envmaps/studio_lights.ron"),
    )
    .unwrap();
    f.write("lights.ron", &lights);
    write_map(&f.path("nan.exr"), 16, 8, |x, _| {
        if x == 3 { [f32::NAN; 3] } else { [0.5; 3] }
    });
    let env = |bg: &str, list: &str| Parts {
        lights: format!(r#"Environment(lights: "{list}", background: "{bg}")"#),
        ..Parts::default()
    };
    let e = check_fails(&f.scene("a.ron", &env("nan.exr", "lights.ron")));
    assert_has(&e, &["nan.exr", "pixel (3, 0)", "NaN"]);
    // The first light's red irradiance becomes 1e34, as in a bit-flipped import.
    let first = lights.find("irradiance: (").unwrap() + "irradiance: (".len();
    let comma = first + lights[first..].find(',').unwrap();
    let huge = format!("{}1e34{}", &lights[..first], &lights[comma..]);
    f.write("huge.ron", &huge);
    write_map(&f.path("ok.exr"), 16, 8, |_, _| [0.5; 3]);
    let e = check_fails(&f.scene("b.ron", &env("ok.exr", "huge.ron")));
    assert_has(&e, &["huge.ron", "light 0: irradiance", "1e12"]);
    let e = check_fails(&f.scene("c.ron", &env("ok.exr", "/dev/zero")));
    assert_has(&e, &["character device"]);
}

#[test]
fn damaged_and_over_bright_maps_are_not_imported() {
    let f = Folder::new("bright");
    for (name, v) in [("sun.exr", 1e34f32), ("max.exr", 3e38)] {
        let map = f.path(name);
        write_map(&map, 64, 32, |x, y| {
            if (x, y) == (5, 7) { [v; 3] } else { [1.0; 3] }
        });
        let e = fails(&[&"import-env", &map, &"-o", &f.path("l.ron")]);
        assert_has(&e, &[name, "pixel (5, 7)", "above the 1e10"]);
        assert!(!f.path("l.ron").exists());
    }
}

#[test]
fn negative_ringing_keeps_the_signed_energy_and_warns() {
    let f = Folder::new("ringing");
    let map = f.path("ring.exr");
    // Every eighth column rings below zero in red only.
    write_map(&map, 64, 32, |x, _| {
        if x % 8 == 0 {
            [-0.5, 1.0, 1.0]
        } else {
            [1.0; 3]
        }
    });
    let out = f.path("l.ron");
    let o = lucent(&[&"import-env", &map, &"-o", &out]);
    assert!(o.ok, "{}", o.stderr);
    // Clamping would raise red from 7/8 - 0.5/8 = 0.8125 to 7/8 = 0.875 of the grey map: +7.69 %.
    assert_has(
        &o.stderr,
        &[
            "warning",
            "ring.exr",
            "256 pixels have negative values",
            "+7.692 %",
        ],
    );
    let file = lucent_formats::envlights::load(&out).unwrap();
    let expected = 4.0 * std::f32::consts::PI * 0.8125;
    assert!(
        (file.total[0] - expected).abs() < 0.01 * expected,
        "red total {} vs the signed {expected}",
        file.total[0]
    );
    assert!((file.lights_total[0] - file.total[0]).abs() < 1e-3 * expected);
}

#[test]
fn no_command_writes_onto_its_inputs() {
    let f = Folder::new("inputs");
    let lights = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/envmaps/studio_lights.ron"),
    )
    .unwrap();
    f.write("lights.ron", &lights);
    write_map(&f.path("bg.exr"), 16, 8, |_, _| [0.5; 3]);
    let scene = f.scene(
        "env.ron",
        &Parts {
            lights: r#"Environment(lights: "lights.ron", background: "bg.exr")"#.into(),
            ..Parts::default()
        },
    );
    let bg = std::fs::read(f.path("bg.exr")).unwrap();
    let e = fails(&[&"render", &scene, &"-o", &f.path("bg.exr")]);
    assert_has(&e, &["bg.exr", "is an input of this command"]);
    assert_eq!(std::fs::read(f.path("bg.exr")).unwrap(), bg);
    let e = fails(&[&"render", &scene, &"-o", &f.path("lights.ron")]);
    assert_has(&e, &["lights.ron", "is an input of this command"]);
    let e = fails(&[&"render", &scene, &"-o", &f.path("out.ron")]);
    assert_has(&e, &["out.ron", "extension decides its format"]);
    let e = fails(&[&"reference", &scene, &"-o", &f.path("bg.exr")]);
    assert_has(&e, &["is an input of this command"]);
    // Mesh files are inputs too (through another spelling of the same path).
    let e = fails(&[&"render", &scene, &"-o", &f.dir.join(".").join("tri.obj")]);
    assert_has(&e, &["tri.obj"]);
    assert!(
        std::fs::read_to_string(f.path("tri.obj"))
            .unwrap()
            .starts_with("v 0 0 0")
    );

    let (a, b) = (f.path("a.png"), f.path("b.png"));
    write_png(&a, 100);
    write_png(&b, 160);
    let before = std::fs::read(&a).unwrap();
    let e = fails(&[&"diff", &a, &b, &"--out", &a]);
    assert_has(&e, &["a.png", "is an input of this command"]);
    assert_eq!(std::fs::read(&a).unwrap(), before);
    let e = fails(&[&"diff", &a, &b, &"--out", &f.path("heat.exr")]);
    assert_has(&e, &["heat.exr", ".png (a PNG image)"]);
    assert!(!f.path("heat.exr").exists());

    let e = fails(&[
        &"import-env",
        &f.path("bg.exr"),
        &"-o",
        &scene,
        &"--allow-aspect",
    ]);
    assert_has(&e, &["env.ron", "is a scene, not a light list"]);
    assert!(
        std::fs::read_to_string(&scene)
            .unwrap()
            .starts_with("Scene(")
    );
}

fn write_png(path: &Path, v: u8) {
    let img = lucent_formats::image::LdrImage {
        width: 8,
        height: 8,
        pixels: vec![[v; 3]; 64],
    };
    lucent_formats::image::write_png(path, &img).unwrap();
}

#[test]
fn outputs_that_are_links_pipes_devices_folders_or_read_only_are_refused_before_work() {
    use std::os::unix::fs::PermissionsExt;
    let f = Folder::new("outputs");
    let (a, b) = (f.path("a.png"), f.path("b.png"));
    write_png(&a, 100);
    write_png(&b, 160);
    let target = f.path("target.png");
    write_png(&target, 1);
    std::os::unix::fs::symlink(&target, f.path("link.png")).unwrap();
    let e = fails(&[&"diff", &a, &b, &"--out", &f.path("link.png")]);
    assert_has(&e, &["link.png", "symbolic link"]);
    if let Some(fifo) = f.mkfifo("pipe.png") {
        let e = fails(&[&"diff", &a, &b, &"--out", &fifo]);
        assert_has(&e, &["pipe.png", "FIFO"]);
    }
    std::fs::create_dir(f.path("dir.png")).unwrap();
    let e = fails(&[&"diff", &a, &b, &"--out", &f.path("dir.png")]);
    assert_has(&e, &["dir.png", "a folder"]);
    let ro = f.path("ro.png");
    write_png(&ro, 7);
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    let e = fails(&[&"diff", &a, &b, &"--out", &ro]);
    assert_has(&e, &["ro.png", "read-only"]);
    // A writable file keeps its permissions when replaced.
    let kept = f.path("kept.png");
    write_png(&kept, 7);
    std::fs::set_permissions(&kept, std::fs::Permissions::from_mode(0o640)).unwrap();
    assert!(lucent(&[&"diff", &a, &b, &"--out", &kept]).ok);
    let mode = std::fs::metadata(&kept).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
    // A read-only folder is named, not the temporary file inside it (root may write anyway).
    // SAFETY: geteuid has no preconditions and cannot fail.
    if unsafe { libc::geteuid() } != 0 {
        let locked = f.path("locked");
        std::fs::create_dir(&locked).unwrap();
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
        let e = fails(&[&"diff", &a, &b, &"--out", &locked.join("heat.png")]);
        assert_has(&e, &["cannot write into the output folder", "locked"]);
        assert!(!e.contains(".tmp"), "{e}");
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    // A render into a missing folder fails at once, before the GPU is touched.
    let scene = f.scene("s.ron", &Parts::default());
    let start = Instant::now();
    let e = fails(&[&"render", &scene, &"-o", &f.path("missing/x.png")]);
    assert_has(&e, &["missing", "does not exist"]);
    let e = fails(&[&"render", &scene, &"-o", &f.path("dir.png")]);
    assert_has(&e, &["dir.png", "a folder"]);
    assert!(start.elapsed() < Duration::from_secs(20));
}

#[test]
fn unclear_inputs_get_clear_messages() {
    let f = Folder::new("messages");
    let good = std::fs::read_to_string(f.scene("good.ron", &Parts::default())).unwrap();
    let mut bad = good.replacen("unit_mm", "unit_\u{e9}", 1).into_bytes();
    // Turn the two-byte é into a lone continuation byte on line 2.
    let at = bad.iter().position(|&b| b == 0xc3).unwrap();
    bad.remove(at);
    let p = f.write("utf8.ron", &bad);
    let e = check_fails(&p);
    assert_has(&e, &["utf8.ron:2:", "invalid UTF-8"]);
    let mut bom = "\u{feff}".as_bytes().to_vec();
    bom.extend(good.as_bytes());
    let p = f.write("bom.ron", &bom);
    assert!(lucent(&[&"check", &p]).ok);
    let e = check_fails(&f.path("tri.obj"));
    assert_has(&e, &["tri.obj", "is a mesh, not a scene"]);
    assert!(!e.contains("enable"), "{e}");
    let lights = "Directional(direction: (0, 1, 0), irradiance: 1.0), ".repeat(10_000);
    let p = f.scene(
        "many.ron",
        &Parts {
            lights,
            ..Parts::default()
        },
    );
    let e = check_fails(&p);
    assert_has(&e, &["10000 directional lights", "at most 256"]);
    assert!(
        !e.contains("point lights") && !e.contains("environment"),
        "{e}"
    );
    let (a, b) = (f.path("a.png"), f.path("b.png"));
    write_png(&a, 100);
    write_png(&b, 160);
    for flag in [["--exposure", "2"], ["--tone-map", "srgb"]] {
        let e = fails(&[&"diff", &a, &b, &flag[0], &flag[1]]);
        assert_has(&e, &["apply to EXR images only"]);
    }
}

#[test]
fn a_camera_looking_straight_down_with_the_default_up_still_sees_the_floor() {
    let f = Folder::new("down");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/meshes/plane.obj"),
        f.path("plane.obj"),
    )
    .unwrap();
    // The default up vector (+y) is parallel to this view; the floor fills the image.
    let scene = f.scene(
        "down.ron",
        &Parts {
            camera: "(eye: (0, 5, 0), target: (0, 0, 0), fov_y_deg: 20.0)".into(),
            objects:
                r#"(name: "floor", mesh: "plane.obj", material: Opaque(albedo: (0.5, 0.5, 0.5)))"#
                    .into(),
            ..Parts::default()
        },
    );
    let out = f.path("down.exr");
    let o = lucent(&[
        &"reference",
        &scene,
        &"-o",
        &out,
        &"--size",
        &"8x8",
        &"--spp",
        &"1",
    ]);
    assert!(o.ok, "{}", o.stderr);
    let img = lucent_formats::image::read_exr(&out).unwrap();
    assert!(img.pixels.iter().all(|p| p.iter().all(|c| c.is_finite())));
    // Lambert under a unit irradiance from straight above: albedo / pi in every pixel.
    let expected = 0.5 / std::f32::consts::PI;
    for p in &img.pixels {
        assert!(
            (p[0] - expected).abs() < 0.02 * expected,
            "{p:?} vs {expected}"
        );
    }
}
