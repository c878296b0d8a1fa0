//! The engine's examples run as a user would run them: `headless` writes a PNG that must be a
//! real picture (not empty, not one colour), `motion` moves a scene and says what each frame
//! redid, and `embed_winit` draws a few frames into a window
//! on a virtual display, Lucent's scene under the host's own geometry, and exits by itself (it
//! needs Xvfb, so it is ignored by default and `cargo xtask test` includes it where Xvfb is
//! installed).
//!
//! `cargo test` builds the examples of the packages it tests before it runs any test, so the
//! binaries are found beside the test's own (`target/<profile>/examples/`).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The example binary `name`, built by `cargo test` beside this test's folder.
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("the test knows its own path");
    let profile = exe
        .parent()
        .and_then(Path::parent)
        .expect("tests run from target/<profile>/deps");
    let path = profile.join("examples").join(name);
    assert!(
        path.is_file(),
        "{} is missing: `cargo test -p lucent-engine` builds the examples (a `--test` filter does not; then run `cargo build -p lucent-engine --examples`)",
        path.display()
    );
    path
}

/// A fresh temporary folder for one test.
fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent-examples-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("the temp dir is writable");
    dir
}

/// Runs `cmd` to the end, killing it after `limit` (an example that hangs fails the test).
fn run(mut cmd: Command, limit: Duration) -> Output {
    let mut child: Child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the example starts");
    let start = Instant::now();
    while child
        .try_wait()
        .expect("the example can be waited for")
        .is_none()
    {
        if start.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().expect("the example is reaped");
            panic!(
                "the example ran past {limit:?}:\n{}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    child.wait_with_output().expect("the example's output")
}

/// Runs the example to the end (see [`run`]) and fails unless it succeeded.
fn run_ok(cmd: Command) {
    let out = run(cmd, Duration::from_secs(300));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The image is a picture: pixels of clearly different brightness, and some of them lit.
fn assert_is_a_picture(png: &Path) {
    let image = lucent_formats::image::read_png(png).expect("the example wrote a PNG");
    assert!(image.width > 0 && image.height > 0, "an empty image");
    let luma: Vec<u32> = image
        .pixels
        .iter()
        .map(|p| p.iter().map(|&c| u32::from(c)).sum())
        .collect();
    let (lo, hi) = (luma.iter().min().unwrap(), luma.iter().max().unwrap());
    assert!(hi - lo > 90, "a uniform image: luma sums {lo} to {hi}");
    let lit = luma.iter().filter(|&&l| l > 60).count();
    assert!(lit > luma.len() / 20, "only {lit} lit pixels");
}

#[test]
fn headless_writes_a_picture() {
    let dir = folder("headless");
    let png = dir.join("headless.png");
    let mut cmd = Command::new(example("headless"));
    cmd.arg(&png).env("XDG_RUNTIME_DIR", &dir);
    run_ok(cmd);
    assert_is_a_picture(&png);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `motion` moves the demo's sphere, turns its light and spawns a second ball halfway through,
/// through the host's own components: every frame renders the light maps (the light turns), and
/// only the moving objects' radiance maps (the sphere, then the sphere and the ball), and the
/// last frame is a picture.
#[test]
fn motion_renders_only_what_moves() {
    let dir = folder("motion");
    let png = dir.join("motion.png");
    let mut cmd = Command::new(example("motion"));
    cmd.arg(&png).env("XDG_RUNTIME_DIR", &dir);
    let out = run(cmd, Duration::from_secs(300));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    let frames: Vec<&str> = stdout.lines().filter(|l| l.starts_with("frame")).collect();
    assert_eq!(frames.len(), 12, "{stdout}");
    assert!(
        frames.iter().all(|l| l.contains("light maps rendered")),
        "{stdout}"
    );
    assert!(frames[1].contains("objects [0] "), "{stdout}");
    assert!(frames[11].contains("objects [0, 2] "), "{stdout}");
    assert_is_a_picture(&png);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Kills the virtual display when the test ends, however it ends.
struct Display(Child);

impl Drop for Display {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
#[ignore = "needs Xvfb; run with --ignored"]
fn embed_winit_draws_into_the_host_window_and_exits() {
    let display = ":94";
    let _x = Display(
        Command::new("Xvfb")
            .args([display, "-screen", "0", "640x480x24"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb is installed (apt-get install xvfb)"),
    );
    std::thread::sleep(Duration::from_secs(1));
    let dir = folder("embed");
    let png = dir.join("frame.png");
    let mut cmd = Command::new(example("embed_winit"));
    cmd.args(["--frames", "4", "--screenshot"])
        .arg(&png)
        .env("DISPLAY", display)
        .env_remove("WAYLAND_DISPLAY")
        .env("XDG_RUNTIME_DIR", &dir);
    run_ok(cmd);
    // What the window showed: Lucent's scene, lit, and the host's own ring drawn over it.
    assert_is_a_picture(&png);
    assert_ring_behind_sphere_is_hidden(&png);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The host's orange ring is drawn after Lucent with depth testing against the depth Lucent
/// left: the image's middle column crosses the ring once (its near side, over the sphere), not
/// twice, because the sphere hides the far side. Drawn without Lucent's depth, the far side
/// would show over the sphere as a second crossing; not drawn, there would be none.
fn assert_ring_behind_sphere_is_hidden(png: &Path) {
    let image = lucent_formats::image::read_png(png).expect("the example wrote a PNG");
    // The ring's colour (1.2, 0.45, 0.1) is far redder than the grey floor and white marble.
    let orange = |p: [u8; 3]| i32::from(p[0]) - i32::from(p[2]) > 80;
    let x = image.width / 2;
    let column: Vec<bool> = (0..image.height)
        .map(|y| orange(image.pixels[y * image.width + x]))
        .collect();
    let crossings = column.windows(2).filter(|w| !w[0] && w[1]).count();
    assert_eq!(
        crossings, 1,
        "the middle column should cross the host's ring once (near side only)"
    );
}
