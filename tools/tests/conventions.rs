//! The conventions every subcommand shares (README, "The command line"): exit status 0 / 1 / 2,
//! `--json` summaries that parse, `-o`/`--out`/`--output` for the main output, `--quiet`, the
//! render settings flags, no windowing noise in headless runs, and a top-level help that lists
//! every subcommand the README documents.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lucent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(args)
        .current_dir(workspace_root())
        .output()
        .expect("the lucent binary runs")
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tools/ sits in the workspace root")
        .to_path_buf()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent-conv-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn grey_png(path: &Path, v: u8) {
    let image = lucent_formats::image::LdrImage {
        width: 16,
        height: 16,
        pixels: vec![[v; 3]; 256],
    };
    lucent_formats::image::write_png(path, &image).unwrap();
}

fn json_line(out: &Output) -> serde_json::Value {
    let stdout = text(&out.stdout);
    serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("not JSON ({e}):\n{stdout}"))
}

#[test]
fn diff_exits_0_when_within_1_when_over_a_threshold_and_2_when_broken() {
    let dir = temp_dir("diff");
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    grey_png(&a, 100);
    grey_png(&b, 160);
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());

    let same = lucent(&["diff", a, a, "--max-mean", "0.01"]);
    assert_eq!(same.status.code(), Some(0), "{}", text(&same.stderr));

    let over = lucent(&["diff", a, b, "--max-mean", "0.01", "--json"]);
    assert_eq!(over.status.code(), Some(1), "{}", text(&over.stderr));
    let report = json_line(&over);
    assert_eq!(report["passed"], false);
    let mean = report["flip_mean"].as_f64().expect("flip_mean is a number");
    assert!(mean > 0.01, "{report}");
    assert!(text(&over.stderr).contains("--max-mean"));

    let missing = dir.join("missing.png");
    let broken = lucent(&["diff", a, missing.to_str().unwrap(), "--max-mean", "0.5"]);
    assert_eq!(broken.status.code(), Some(2), "{}", text(&broken.stderr));
    assert!(text(&broken.stderr).contains("missing.png"));

    let usage = lucent(&["diff", a, b, "--max-mean", "lots"]);
    assert_eq!(usage.status.code(), Some(2));

    // The tone-map flags apply to EXR only; on PNGs they would be silently ignored.
    let ignored = lucent(&["diff", a, b, "--exposure", "2"]);
    assert_eq!(ignored.status.code(), Some(2));
    assert!(text(&ignored.stderr).contains("EXR images only"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn check_exits_1_for_a_bad_scene_2_for_a_missing_file_and_prints_json() {
    let good = lucent(&["check", "content/scenes/point_lit.ron", "--json"]);
    assert_eq!(good.status.code(), Some(0), "{}", text(&good.stderr));
    let summary = json_line(&good);
    assert_eq!(summary["ok"], true);
    assert!(
        !summary["objects"].as_array().unwrap().is_empty(),
        "{summary}"
    );
    assert!(summary["lights"][0]["kind"].as_str().is_some(), "{summary}");

    let dir = temp_dir("check");
    let bad = dir.join("bad.ron");
    std::fs::write(&bad, "Scene(objects: [(mesh: \"nowhere.obj\")])").unwrap();
    let found = lucent(&["check", bad.to_str().unwrap(), "--json"]);
    assert_eq!(found.status.code(), Some(1), "{}", text(&found.stderr));
    let record = json_line(&found);
    assert_eq!(record["ok"], false);
    assert!(
        record["error"].as_str().unwrap().contains("bad.ron"),
        "{record}"
    );

    let missing = dir.join("missing.ron");
    let broken = lucent(&["check", missing.to_str().unwrap()]);
    assert_eq!(broken.status.code(), Some(2), "{}", text(&broken.stderr));
    assert!(text(&broken.stderr).contains("missing.ron"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Small settings so the render takes a fraction of a second on lavapipe.
const SMALL: [&str; 8] = [
    "--size",
    "32x32",
    "--frames",
    "2",
    "--radiance-size",
    "32",
    "--light-size",
    "64",
];

fn render(scene: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["render", scene, "--out", out.to_str().unwrap()];
    args.extend(SMALL);
    args.extend(extra);
    let out = Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(&args)
        .current_dir(workspace_root())
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    out
}

fn mean_of(path: &Path) -> f64 {
    let image = lucent_formats::image::read_png(path).unwrap();
    let sum: f64 = image
        .pixels
        .iter()
        .flat_map(|p| p.iter().map(|&v| f64::from(v)))
        .sum();
    sum / (3 * image.pixels.len()) as f64
}

#[test]
fn render_is_quiet_headless_and_takes_the_player_settings() {
    let dir = temp_dir("render");
    let scene = "content/scenes/sphere_potato.ron";
    let plain = dir.join("plain.png");
    let out = render(scene, &plain, &["--json"]);
    let stderr = text(&out.stderr);
    assert!(
        !stderr.contains("XDG_RUNTIME_DIR") && !stderr.to_lowercase().contains("wayland"),
        "windowing noise in a headless render:\n{stderr}"
    );
    let summary = json_line(&out);
    assert_eq!(summary["frames"], 2);
    assert_eq!(summary["width"], 32);
    assert!(summary["ms_per_frame"].as_f64().unwrap() > 0.0);

    let quiet = render(scene, &dir.join("quiet.png"), &["--quiet"]);
    assert!(quiet.stderr.is_empty(), "{}", text(&quiet.stderr));
    let exr = dir.join("quiet.exr");
    let offline = lucent(&[
        "reference",
        scene,
        "-o",
        exr.to_str().unwrap(),
        "--size",
        "8x8",
        "--spp",
        "1",
        "-q",
    ]);
    assert!(offline.status.success(), "{}", text(&offline.stderr));
    assert!(
        offline.stdout.is_empty() && offline.stderr.is_empty(),
        "reference --quiet printed:\n{}{}",
        text(&offline.stdout),
        text(&offline.stderr)
    );

    // `--output` is the old spelling of `--out`; both are accepted.
    let bright = dir.join("bright.png");
    let args = [
        "render",
        scene,
        "--output",
        bright.to_str().unwrap(),
        "--exposure",
        "4",
    ];
    let out = Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(args.iter().chain(SMALL.iter()))
        .current_dir(workspace_root())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        mean_of(&bright) > 1.2 * mean_of(&plain),
        "--exposure 4 should brighten the image"
    );

    // The standard dipole is much darker than the directional one on potato (docs/QUALITY.md).
    let standard = dir.join("standard.png");
    render(scene, &standard, &["--model", "standard", "--quiet"]);
    assert!(
        mean_of(&standard) < 0.95 * mean_of(&plain),
        "--model standard should change the image"
    );

    // Every light off gives a black image; an index past the last light is refused by name.
    let dark = dir.join("dark.png");
    render(scene, &dark, &["--light-off", "0", "--quiet"]);
    assert_eq!(mean_of(&dark), 0.0, "sphere_potato has one light");
    let out = lucent(&[
        "render",
        scene,
        "-o",
        dark.to_str().unwrap(),
        "--light-off",
        "7",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("--light-off 7"),
        "{}",
        text(&out.stderr)
    );

    // RUST_LOG reaches the libraries' logs (wgpu_hal reports the Vulkan instance at debug level).
    let logged = Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(["render", scene, "-o", dark.to_str().unwrap(), "--quiet"])
        .args(SMALL)
        .env("RUST_LOG", "wgpu_hal=debug")
        .current_dir(workspace_root())
        .output()
        .unwrap();
    assert!(logged.status.success());
    assert!(
        text(&logged.stderr).contains("wgpu"),
        "RUST_LOG=wgpu_hal=debug printed nothing:\n{}",
        text(&logged.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--noise` stops the accumulation at the first checkpoint whose estimated noise is below it
/// (the first estimate comes at 8 frames, from the images at 4 and 8: those of the first 4
/// frames are read through the spatial filter, smoother than their running mean); 0 renders
/// every frame; a log (stderr not a terminal) gets a line per checkpoint.
#[test]
fn render_stops_when_the_noise_is_below_the_target() {
    let dir = temp_dir("noise");
    let scene = "content/scenes/sphere_potato.ron";
    let run = |noise: &str, name: &str| {
        let out_path = dir.join(name);
        let out = lucent(&[
            "render",
            scene,
            "-o",
            out_path.to_str().unwrap(),
            "--size",
            "32x32",
            "--radiance-size",
            "32",
            "--light-size",
            "64",
            "--frames",
            "10",
            "--noise",
            noise,
            "--json",
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        (json_line(&out), text(&out.stderr))
    };
    let (stopped, log) = run("100", "stopped.png");
    assert_eq!(stopped["frames"], 8, "{stopped}");
    assert_eq!(stopped["max_frames"], 10);
    let noise = stopped["noise_percent"].as_f64().expect("a noise estimate");
    assert!(noise > 0.0 && noise < 100.0, "{noise}");
    assert!(log.contains("frame 8/10") && log.contains("noise"), "{log}");
    let (every, _) = run("0", "every.png");
    assert_eq!(every["frames"], 10, "{every}");
    assert!(every["noise_percent"].is_null());
    let out = lucent(&["render", scene, "-o", "x.png", "--noise", "150"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("noise level"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn top_level_help_lists_every_subcommand_of_the_readme() {
    let help = lucent(&["--help"]);
    assert!(help.status.success());
    let help = text(&help.stdout);
    let readme = std::fs::read_to_string(workspace_root().join("README.md")).unwrap();
    let documented: Vec<&str> = readme
        .lines()
        .filter_map(|l| l.strip_prefix("| `lucent "))
        .filter_map(|l| l.split([' ', '`']).next())
        .collect();
    assert!(documented.len() >= 10, "README table: {documented:?}");
    for name in documented {
        assert!(
            help.lines()
                .any(|l| l.trim_start().starts_with(&format!("{name} "))),
            "`lucent {name}` is in the README but not in `lucent --help`:\n{help}"
        );
        let sub = lucent(&[name, "--help"]);
        assert!(sub.status.success(), "lucent {name} --help failed");
    }
}
