//! `lucent check` on bad input: every error names the file and what was expected, exits non-zero
//! and never panics. Each case writes a small scene (and mesh) into its own temporary folder.

use std::path::{Path, PathBuf};
use std::process::Command;

struct Case {
    dir: PathBuf,
}

impl Case {
    fn new(name: &str) -> Case {
        let dir = std::env::temp_dir().join(format!("lucent-check-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        Case { dir }
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    /// Runs `lucent check` and returns stderr, asserting a clean failure.
    fn fails(&self, scene: &Path) -> String {
        let out = Command::new(env!("CARGO_BIN_EXE_lucent"))
            .arg("check")
            .arg(scene)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(!out.status.success(), "check should fail:\n{stderr}");
        assert!(!stderr.contains("panicked"), "check panicked:\n{stderr}");
        assert!(!stderr.contains("stack backtrace"), "{stderr}");
        stderr
    }
}

impl Drop for Case {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn scene(objects: &str) -> String {
    format!(
        "Scene(\n    unit_mm: 10.0,\n    camera: (eye: (0, 0, 5), target: (0, 0, 0)),\n    objects: [\n{objects}\n    ],\n    lights: [Directional(direction: (0, 1, 0), irradiance: 1.0)],\n)\n"
    )
}

const GOOD_OBJECT: &str = "        (mesh: \"tri.obj\", material: Preset(name: \"potato\")),";

#[test]
fn good_scene_passes_and_prints_summary() {
    let c = Case::new("good");
    let p = c.write("s.ron", &scene(GOOD_OBJECT));
    let out = Command::new(env!("CARGO_BIN_EXE_lucent"))
        .arg("check")
        .arg(&p)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("1 triangles") && stdout.contains("sigma_tr"),
        "{stdout}"
    );
    // An open translucent mesh is allowed but warned about.
    assert!(stdout.contains("not closed"), "{stdout}");
}

#[test]
fn syntax_error_names_file_line_and_column() {
    let c = Case::new("syntax");
    let text = scene(GOOD_OBJECT).replace("target: (0, 0, 0)", "target: (0, 0 0)");
    let p = c.write("s.ron", &text);
    let e = c.fails(&p);
    assert!(e.contains("s.ron:3:"), "{e}");
    assert!(e.to_lowercase().contains("expected"), "{e}");
}

#[test]
fn misspelt_field_lists_valid_ones() {
    let c = Case::new("field");
    let p = c.write("s.ron", &scene(&GOOD_OBJECT.replace("mesh:", "msh:")));
    let e = c.fails(&p);
    assert!(
        e.contains("msh") && e.contains("mesh") && e.contains("material"),
        "{e}"
    );
}

#[test]
fn missing_field_is_named() {
    let c = Case::new("missing");
    let p = c.write("s.ron", &scene("        (mesh: \"tri.obj\"),"));
    let e = c.fails(&p);
    assert!(e.contains("material"), "{e}");
}

#[test]
fn missing_mesh_names_written_and_resolved_path() {
    let c = Case::new("nofile");
    let p = c.write(
        "s.ron",
        &scene(&GOOD_OBJECT.replace("tri.obj", "meshes/nope.obj")),
    );
    let e = c.fails(&p);
    assert!(e.contains("`meshes/nope.obj`"), "{e}");
    assert!(
        e.contains(&c.dir.join("meshes/nope.obj").display().to_string()),
        "{e}"
    );
}

#[test]
fn invalid_material_values_name_object_and_field() {
    let c = Case::new("material");
    let obj = "        (name: \"blob\", mesh: \"tri.obj\", material: Reduced(sigma_s_prime: (1, 1, 1), sigma_a: (0.1, -0.2, 0.1), eta: 1.3)),";
    let e = c.fails(&c.write("a.ron", &scene(obj)));
    assert!(e.contains("\"blob\"") && e.contains("sigma_a[1]"), "{e}");
    let obj = "        (name: \"blob\", mesh: \"tri.obj\", material: Reduced(sigma_s_prime: (1, 1, 1), sigma_a: (0.1, 0.1, 0.1), eta: 0.0)),";
    let e = c.fails(&c.write("b.ron", &scene(obj)));
    assert!(e.contains("\"blob\"") && e.contains("eta"), "{e}");
    let obj = "        (name: \"blob\", mesh: \"tri.obj\", material: Preset(name: \"potatoe\")),";
    let e = c.fails(&c.write("c.ron", &scene(obj)));
    assert!(
        e.contains("potatoe") && e.contains("ketchup") && e.contains("marble"),
        "{e}"
    );
    // NaN cannot be written in RON as a number, but a huge exponent overflows to infinity.
    let obj = "        (name: \"blob\", mesh: \"tri.obj\", material: Coefficients(sigma_a: (0.1, 0.1, 0.1), sigma_s: (1e60, 1, 1), eta: 1.3)),";
    let e = c.fails(&c.write("d.ron", &scene(obj)));
    assert!(e.contains("sigma_s[0]"), "{e}");
}

#[test]
fn bad_meshes_are_clear_errors() {
    let c = Case::new("mesh");
    for (name, obj, expected) in [
        (
            "nan.obj",
            "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
            "not finite",
        ),
        ("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "mesh"),
        ("empty.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no triangles"),
    ] {
        c.write(name, obj);
        let p = c.write("s.ron", &scene(&GOOD_OBJECT.replace("tri.obj", name)));
        let e = c.fails(&p);
        assert!(e.contains(name) && e.contains(expected), "{name}: {e}");
    }
}
