//! `lucent play` without a usable display must stop with a message that says so and points to
//! `lucent render`, and bad arguments must be named; none of this needs a window.

use std::process::Command;

fn scene() -> String {
    format!(
        "{}/../content/scenes/bunny_potato.ron",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn play(args: &[&str], env: &[(&str, &str)]) -> (bool, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_lucent"));
    cmd.arg("play")
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY");
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().expect("the lucent binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn no_display_points_to_render() {
    let (ok, err) = play(&[&scene()], &[]);
    assert!(!ok);
    assert!(err.contains("no display"), "{err}");
    assert!(err.contains("lucent render"), "{err}");
}

#[test]
fn unreachable_display_points_to_render() {
    // Display 1234 does not exist: opening it fails, and the message says which one was tried.
    let (ok, err) = play(&[&scene()], &[("DISPLAY", ":1234")]);
    assert!(!ok);
    assert!(err.contains("cannot open the display `:1234`"), "{err}");
    assert!(err.contains("lucent render"), "{err}");
}

#[test]
fn bad_arguments_are_named() {
    let (ok, err) = play(&["/no/such/scene.ron"], &[]);
    assert!(!ok);
    assert!(err.contains("/no/such/scene.ron"), "{err}");
    let (ok, err) = play(&[&scene(), "--size", "640by480"], &[]);
    assert!(!ok);
    assert!(err.contains("WIDTHxHEIGHT"), "{err}");
    let (ok, err) = play(&[&scene(), "--view", "radiance:x"], &[]);
    assert!(!ok);
    assert!(err.contains("not a layer number"), "{err}");
}
