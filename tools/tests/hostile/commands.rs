//! Hostile input to the newer subcommands and to glTF scenes: counts and sizes bounded before any
//! work, glTF buffers treated as inputs, outputs checked before the work, degenerate geometry
//! and unclear inputs named. The helpers are the parent's.

use super::*;

/// The triangle of [`gltf`] with its buffer in the file `buffer` beside it.
fn gltf_with_buffer(f: &Folder, name: &str, buffer: &str) -> PathBuf {
    let text = gltf(5123, r#"[{"mesh": 0}]"#).replace(
        &format!("data:application/octet-stream;base64,{SHORT_INDICES}"),
        buffer,
    );
    f.write(name, text)
}

/// The bytes of the triangle's buffer ([`SHORT_INDICES`] decoded).
fn triangle_buffer() -> Vec<u8> {
    let mut b: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    b.extend([0u16, 1, 2, 0].iter().flat_map(|v| v.to_le_bytes()));
    b
}

#[test]
fn gltf_buffers_are_inputs_that_no_command_replaces() {
    let f = Folder::new("buffers");
    for buffer in ["buf.ron", "buf.png"] {
        f.write(buffer, triangle_buffer());
    }
    let ron_buffer = gltf_with_buffer(&f, "in.gltf", "buf.ron");
    let png_buffer = gltf_with_buffer(&f, "png.gltf", "buf.png");
    assert!(lucent(&[&"check", &ron_buffer]).ok);
    let e = fails(&[&"import-gltf", &ron_buffer, &"-o", &f.path("buf.ron")]);
    assert_has(&e, &["buf.ron", "is an input of this command"]);
    let e = fails(&[&"render", &png_buffer, &"-o", &f.path("buf.png")]);
    assert_has(&e, &["buf.png", "is an input of this command"]);
    // Through a RON scene whose mesh is the glTF file.
    let scene = scene_with_mesh(&f, "png.gltf");
    let e = fails(&[&"render", &scene, &"-o", &f.path("buf.png")]);
    assert_has(&e, &["buf.png", "is an input of this command"]);
    let e = fails(&[
        &"reference",
        &scene,
        &"-o",
        &f.path("x.exr"),
        &"--png",
        &f.path("buf.png"),
    ]);
    assert_has(&e, &["buf.png", "is an input of this command"]);
    for buffer in ["buf.ron", "buf.png"] {
        assert_eq!(std::fs::read(f.path(buffer)).unwrap(), triangle_buffer());
    }
}

#[test]
fn every_count_and_size_flag_is_bounded_before_any_work() {
    let f = Folder::new("limits");
    let table = f.path("t.sdtable");
    let start = Instant::now();
    let huge = [
        "4294967295",
        "18446744073709551615",
        "99999999999999999999999",
        "-1",
        "1e30",
    ];
    let flags: [(&[&str], &str, &str); 9] = [
        (
            &["bssrdf", "--tabulate", "T", "--photons"],
            "--photons",
            "64 to 1000000 photons",
        ),
        (
            &["bssrdf", "potato", "--energy"],
            "--energy",
            "64 to 10000000 photons",
        ),
        (
            &["bssrdf", "--energy"],
            "--energy",
            "64 to 10000000 photons",
        ),
        (
            &["bssrdf", "potato", "--monte-carlo"],
            "--monte-carlo",
            "64 to 10000000 photons",
        ),
        (
            &["quality", "--converged-samples"],
            "--converged-samples",
            "1 to 4096",
        ),
        (&["quality", "--samples"], "--samples", "1 to 4096"),
        (
            &["quality", "--model-reference-spp"],
            "--model-reference-spp",
            "0 (no model references) or 1 to 1048576",
        ),
        (
            &["quality", "--radiance-size"],
            "--radiance-size",
            "8 to 4096 texels",
        ),
        (
            &["quality", "--light-size"],
            "--light-size",
            "8 to 8192 texels",
        ),
    ];
    for (args, flag, expected) in flags {
        for value in huge {
            let mut all: Vec<std::ffi::OsString> = args
                .iter()
                .map(|a| {
                    if *a == "T" {
                        table.clone().into_os_string()
                    } else {
                        a.into()
                    }
                })
                .collect();
            // `--flag=value`, so that `-1` is taken as the flag's value.
            let last = all.pop().unwrap();
            all.push(format!("{}={value}", last.to_string_lossy()).into());
            let all: Vec<&dyn AsRef<std::ffi::OsStr>> = all
                .iter()
                .map(|a| a as &dyn AsRef<std::ffi::OsStr>)
                .collect();
            let e = fails(&all);
            assert_has(&e, &[flag, value]);
            // A value that parses as a number is refused with the range it must lie in.
            if value.parse::<u64>().is_ok() {
                assert_has(&e, &[expected]);
            }
        }
    }
    // Zero is a count of nothing, never read as one.
    for (args, expected) in [
        (&["quality", "--scale", "0"][..], "1 to 8"),
        (&["quality", "--scale", "1000000"], "1 to 8"),
        (&["quality", "--radiance-size", "0"], "8 to 4096"),
        (&["quality", "--light-size", "0"], "8 to 8192"),
        (&["quality", "--samples", "10,5000"], "1 to 4096"),
        (&["quality", "--converged-samples", "0"], "1 to 4096"),
        (&["quality", "--converged-frames", "0"], "1..=1024"),
        (
            &["bssrdf", "potato", "--monte-carlo", "10"],
            "64 to 10000000",
        ),
    ] {
        let all: Vec<&dyn AsRef<std::ffi::OsStr>> = args
            .iter()
            .map(|a| a as &dyn AsRef<std::ffi::OsStr>)
            .collect();
        assert_has(&fails(&all), &[args[args.len() - 2], expected]);
    }
    assert!(!table.exists());
    assert!(
        start.elapsed() < Duration::from_secs(30),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn outputs_of_bench_quality_and_bssrdf_are_checked_before_the_work() {
    let f = Folder::new("lateout");
    let target = f.write("target.json", "{}");
    std::os::unix::fs::symlink(&target, f.path("link.json")).unwrap();
    let start = Instant::now();
    let e = fails(&[&"bench", &"--json", &f.path("link.json")]);
    assert_has(&e, &["--json", "link.json", "symbolic link"]);
    let e = fails(&[&"bench", &"--json", &f.path("missing/b.json")]);
    assert_has(&e, &["--json", "missing", "does not exist"]);
    let e = fails(&[&"bench", &"--csv", &f.path("missing/b.csv")]);
    assert_has(&e, &["--csv", "does not exist"]);
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "{}");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let quality = |extra: &[&dyn AsRef<std::ffi::OsStr>]| {
        let refs = root.join("tests/reference");
        let scenes = root.join("content/scenes");
        let truths = root.join("tests/truth");
        let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![
            &"quality",
            &"--references",
            &refs,
            &"--scenes",
            &scenes,
            &"--truths",
            &truths,
        ];
        args.extend_from_slice(extra);
        fails(&args)
    };
    let e = quality(&[&"--out", &f.path("missing/q.txt")]);
    assert_has(&e, &["--out", "missing", "does not exist"]);
    let mesh = root.join("content/meshes/bunny_3k.obj");
    let e = quality(&[&"--out", &mesh]);
    assert_has(
        &e,
        &["--out", "bunny_3k.obj", "is an input of this command"],
    );
    std::fs::create_dir_all(f.path("img/quality_sphere_potato.png")).unwrap();
    let e = quality(&[&"--out", &f.path("q.txt"), &"--images", &f.path("img")]);
    assert_has(&e, &["quality_sphere_potato.png", "a folder"]);
    assert!(!f.path("q.txt").exists());
    // The comparison's second figure is a folder: neither figure is written.
    std::fs::create_dir(f.path("mc_error.png")).unwrap();
    let e = fails(&[
        &"bssrdf",
        &"potato",
        &"--monte-carlo",
        &"1000",
        &"--plot",
        &f.path("mc.png"),
    ]);
    assert_has(&e, &["--plot", "mc_error.png", "a folder"]);
    assert!(!f.path("mc.png").exists());
    assert!(
        start.elapsed() < Duration::from_secs(30),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn zero_area_faces_are_warned_about() {
    let f = Folder::new("flat");
    // A one-vertex face and a face with a repeated vertex beside one real triangle.
    f.write(
        "deg.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1\nf 1 1 2\n",
    );
    let o = lucent(&[&"check", &scene_with_mesh(&f, "deg.obj")]);
    assert!(o.ok, "{}", o.stderr);
    assert_has(
        &o.stdout,
        &[
            "warning: object \"m\": 2 of the 3 triangles of mesh",
            "deg.obj",
            "zero area",
        ],
    );
    f.write("line.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    let o = lucent(&[&"check", &scene_with_mesh(&f, "line.obj")]);
    assert_has(
        &o.stdout,
        &[
            "object \"m\": all 1 triangles of mesh",
            "the object covers no pixel",
        ],
    );
    let o = lucent(&[&"check", &scene_with_mesh(&f, "tri.obj")]);
    assert!(!o.stdout.contains("zero area"), "{}", o.stdout);
}

#[test]
fn check_names_folders_and_clear_media() {
    let f = Folder::new("checkmsg");
    let e = check_fails(&f.dir);
    assert_has(&e, &["is a folder, not a scene file"]);
    assert!(!e.contains("no such"), "{e}");
    let clear_object = r#"(name: "clear", mesh: "tri.obj", material: Coefficients(sigma_a: (1, 1, 1), sigma_s: (0, 0, 0), eta: 1.3))"#;
    // Choosing no model, the scene gets the standard dipole, which returns no light from a
    // medium that does not scatter, and is told why not the tabulated model.
    let clear = f.scene(
        "clear.ron",
        &Parts {
            objects: clear_object.into(),
            ..Parts::default()
        },
    );
    let o = lucent(&[&"check", &clear]);
    assert!(o.ok, "{}", o.stderr);
    assert_has(
        &o.stdout,
        &[
            "model standard (the most faithful for its materials",
            "the medium does not scatter",
            "is rendered with the standard model",
        ],
    );
    assert!(!o.stdout.contains("inf"), "{}", o.stdout);
    // The directional dipole returns light from it, which the energy check names.
    let directional = f.scene(
        "clear_directional.ron",
        &Parts {
            settings: "model: Directional".into(),
            objects: clear_object.into(),
            ..Parts::default()
        },
    );
    let o = lucent(&[&"check", &directional]);
    assert!(o.ok, "{}", o.stderr);
    assert_has(
        &o.stdout,
        &[
            "object \"clear\": sigma_s = 0 in R, G, B",
            "does not scatter",
        ],
    );
    assert!(!o.stdout.contains("inf"), "{}", o.stdout);
}
