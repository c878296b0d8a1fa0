//! `lucent truth` on the command line: a small render writes an EXR with its metadata and, with
//! `--compare`, both dipoles' mean ratios; a smooth boundary under a delta light and bad options
//! fail with messages naming what is wrong.

use std::path::PathBuf;
use std::process::{Command, Output};

fn lucent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lucent"))
        .arg("truth")
        .args(args)
        .output()
        .expect("the lucent binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent-truth-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    dir
}

fn content(path: &str) -> String {
    format!("{}/../content/{path}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn small_render_writes_metadata_and_compares_both_dipoles() {
    let dir = scratch("render");
    let out = dir.join("t.exr");
    let result = lucent(&[
        &content("scenes/sphere_potato.ron"),
        "-o",
        out.to_str().expect("UTF-8 path"),
        "--size",
        "8x8",
        "--spp",
        "2",
        "--compare",
        "2",
    ]);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(
        stdout.contains("| directional |") && stdout.contains("| standard |"),
        "{stdout}"
    );
    let image = lucent_formats::image::read_exr(&out).expect("the EXR reads back");
    assert_eq!((image.width, image.height), (8, 8));
    assert_eq!(image.meta("lucent.renderer"), Some("cpu-truth"));
    assert_eq!(image.meta("lucent.spp"), Some("2"));
    assert!(
        image
            .meta("lucent.scene")
            .is_some_and(|s| s.ends_with("sphere_potato.ron"))
    );
    assert!(image.pixels.iter().any(|p| p[0] > 0.0), "the sphere is lit");
}

#[test]
fn a_smooth_boundary_and_bad_options_fail_clearly() {
    let dir = scratch("bad");
    let scene = std::fs::read_to_string(content("scenes/sphere_potato.ron"))
        .expect("the content scene reads")
        .replace(
            "Preset(name: \"potato\")",
            "Preset(name: \"potato\", roughness: 0.0)",
        )
        .replace("\"../meshes/", &format!("\"{}", content("meshes/")));
    let path = dir.join("smooth.ron");
    std::fs::write(&path, scene).expect("the scene writes");
    let out = dir.join("s.exr");
    let result = lucent(&[
        path.to_str().expect("UTF-8 path"),
        "-o",
        out.to_str().expect("UTF-8 path"),
        "--size",
        "4x4",
        "--spp",
        "1",
    ]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(!result.status.success());
    assert!(
        stderr.contains("object \"sphere\"") && stderr.contains("roughness 0"),
        "{stderr}"
    );
    let png = dir.join("s.png");
    let wrong = lucent(&[
        &content("scenes/sphere_potato.ron"),
        "-o",
        png.to_str().expect("UTF-8"),
    ]);
    assert!(!wrong.status.success());
    assert!(String::from_utf8_lossy(&wrong.stderr).contains(".exr"));
    let zero = lucent(&[
        &content("scenes/sphere_potato.ron"),
        "-o",
        out.to_str().expect("UTF-8"),
        "--compare",
        "0",
    ]);
    assert!(String::from_utf8_lossy(&zero.stderr).contains("--compare 0: expected 1 to"));
}
