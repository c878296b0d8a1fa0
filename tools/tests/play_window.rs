//! `lucent play` in a real window on a virtual display: it starts, renders, writes a screenshot
//! that is not blank, reloads an edited scene, reports a bad edit and keeps running.
//!
//! Needs Xvfb (Debian: `apt-get install xvfb`), so it is ignored by default:
//! `cargo test -p lucent-tools --test play_window -- --ignored`.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Kills the virtual display when the test ends, however it ends.
struct Display(Child);

impl Drop for Display {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn wait_for(what: &str, timeout: Duration, mut ok: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ok() {
        assert!(start.elapsed() < timeout, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

#[test]
#[ignore = "needs Xvfb; run with --ignored"]
fn plays_in_a_virtual_window() {
    let display = ":93";
    let _x = Display(
        Command::new("Xvfb")
            .args([display, "-screen", "0", "640x480x24"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb is installed (apt-get install xvfb)"),
    );
    std::thread::sleep(Duration::from_secs(1));

    let dir = std::env::temp_dir().join(format!("lucent-play-window-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("scenes")).expect("temp dir");
    let content = Path::new(env!("CARGO_MANIFEST_DIR")).join("../content");
    let scene_text = std::fs::read_to_string(content.join("scenes/sphere_potato.ron"))
        .expect("the sphere scene exists")
        .replace(
            "../meshes/",
            &format!("{}/", content.join("meshes").display()),
        );
    let scene = dir.join("scenes/sphere.ron");
    std::fs::write(&scene, &scene_text).expect("write scene");
    let log = dir.join("log.txt");

    let mut child = Command::new(env!("CARGO_BIN_EXE_lucent"))
        .arg("play")
        .arg(&scene)
        .args(["--size", "96x96", "--samples", "2", "--radiance-size", "64"])
        .args([
            "--directions",
            "4",
            "--screenshot-at",
            "3",
            "--exit-after",
            "60",
        ])
        .arg("--screenshot-dir")
        .arg(&dir)
        .env("DISPLAY", display)
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", &dir)
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&log).expect("log file"))
        .spawn()
        .expect("the lucent binary runs");

    let shot = dir.join("sphere-0001.png");
    wait_for("the screenshot", Duration::from_secs(120), || shot.exists());
    let png = lucent_formats::image::read_png(&shot).expect("the screenshot is a PNG");
    assert_eq!((png.width, png.height), (96, 96));
    assert!(
        png.pixels.iter().any(|p| p.iter().any(|&c| c > 30)),
        "the screenshot is blank"
    );

    let read_log = || std::fs::read_to_string(&log).unwrap_or_default();
    std::fs::write(&scene, "Scene(unit_mm: 10.0, camera: oops").expect("bad edit");
    wait_for("the reload error", Duration::from_secs(60), || {
        read_log().contains("reload failed, keeping the last good scene")
    });
    std::fs::write(
        &scene,
        scene_text.replace("irradiance: 5.0", "irradiance: 7.0"),
    )
    .expect("good edit");
    wait_for("the reload", Duration::from_secs(60), || {
        read_log().contains("reloaded")
    });

    let status = child.wait().expect("the player exits after --exit-after");
    assert!(status.success(), "player failed:\n{}", read_log());
    assert!(
        read_log().contains("60 frames in the window"),
        "{}",
        read_log()
    );
    std::fs::remove_dir_all(&dir).ok();
}
