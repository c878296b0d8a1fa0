//! `cargo xtask`: the project's two commands, with the set-up they need on a fresh machine.
//!
//! - `cargo xtask run [ARGS]`: renders the default scene (the main job);
//! - `cargo xtask test [ARGS]`: runs every test of the workspace, the engine's examples too
//!   (`engine/tests/examples.rs` runs `headless` and, under Xvfb, `embed_winit`).
//!
//! Both first check for a Vulkan driver. On a machine without a GPU driver, Mesa's software
//! driver (lavapipe, Debian/Ubuntu package `mesa-vulkan-drivers`) is installed when running as
//! root with apt-get; otherwise the command stops and prints the exact command to run. `test`
//! also installs Xvfb the same way, for the real-window tests (the player, `embed_winit`);
//! without it (not root) those tests are skipped with a message.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

const DEFAULT_SCENE: &str = "content/scenes/bunny_potato.ron";
const DEFAULT_OUTPUT: &str = "out/bunny_potato.png";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (task, rest) = match args.split_first() {
        Some((t, r)) => (t.as_str(), r.to_vec()),
        None => ("help", Vec::new()),
    };
    let root = workspace_root();
    match task {
        "test" => {
            let window = match ensure_packages(true) {
                Ok(window) => window,
                Err(e) => {
                    eprintln!("xtask: {e}");
                    return ExitCode::FAILURE;
                }
            };
            let mut cmd = cargo(&root);
            cmd.arg("test");
            // `-p NAME` narrows the run to one package; otherwise every package is tested.
            if !rest.iter().any(|a| a == "-p" || a.starts_with("--package")) {
                cmd.arg("--workspace");
            }
            cmd.args(&rest);
            // The real-window tests (player, embed_winit) are ignored by default: they need Xvfb.
            if window {
                if !rest.iter().any(|a| a == "--") {
                    cmd.arg("--");
                }
                cmd.arg("--include-ignored");
            } else {
                eprintln!("xtask: Xvfb is not installed, so the real-window tests are skipped");
            }
            run(cmd)
        }
        "run" => {
            if let Err(e) = ensure_packages(false) {
                eprintln!("xtask: {e}");
                return ExitCode::FAILURE;
            }
            if let Err(e) = std::fs::create_dir_all(root.join("out")) {
                eprintln!("xtask: cannot create out/: {e}");
                return ExitCode::FAILURE;
            }
            // The main job builds in the test profile (dev, with dependencies fully optimised; see
            // Cargo.toml), so `cargo xtask test` afterwards reuses every artifact but the test
            // harnesses; the frame time is the GPU driver's either way.
            let mut cmd = cargo(&root);
            cmd.args([
                "run",
                "-p",
                "lucent-tools",
                "--bin",
                "lucent",
                "--",
                "render",
                DEFAULT_SCENE,
                "-o",
                DEFAULT_OUTPUT,
            ]);
            cmd.args(&rest);
            let status = run(cmd);
            if status == ExitCode::SUCCESS {
                println!("xtask: wrote {DEFAULT_OUTPUT}");
            }
            status
        }
        _ => {
            println!("usage: cargo xtask <task> [ARGS]\n");
            println!(
                "  run [ARGS]   render {DEFAULT_SCENE} to {DEFAULT_OUTPUT} (ARGS go to `lucent render`)"
            );
            println!("  test [ARGS]  run every test of the workspace (ARGS go to `cargo test`)");
            if task == "help" || task == "--help" || task == "-h" {
                ExitCode::SUCCESS
            } else {
                eprintln!("\nxtask: unknown task `{task}`");
                ExitCode::FAILURE
            }
        }
    }
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("tools/xtask sits two levels below the workspace root")
        .to_path_buf()
}

fn cargo(root: &Path) -> Command {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(root);
    // wgpu's Vulkan loader probes Wayland and warns when there is no runtime dir; give it a
    // private one so headless runs stay quiet.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let dir = std::env::temp_dir().join(format!("lucent-xdg-{}", std::process::id()));
        if std::fs::create_dir_all(&dir).is_ok() {
            cmd.env("XDG_RUNTIME_DIR", dir);
        }
    }
    cmd
}

fn run(mut cmd: Command) -> ExitCode {
    match cmd.status() {
        Ok(s) if s.success() => ExitCode::SUCCESS,
        Ok(s) => ExitCode::from(s.code().unwrap_or(1).clamp(1, 255) as u8),
        Err(e) => {
            eprintln!("xtask: could not start {:?}: {e}", cmd.get_program());
            ExitCode::FAILURE
        }
    }
}

/// Vulkan needs the loader (libvulkan.so.1) and at least one driver manifest (ICD).
fn vulkan_present() -> bool {
    let loader = [
        "/usr/lib/x86_64-linux-gnu/libvulkan.so.1",
        "/usr/lib/aarch64-linux-gnu/libvulkan.so.1",
        "/usr/lib/libvulkan.so.1",
        "/usr/lib64/libvulkan.so.1",
        "/usr/local/lib/libvulkan.so.1",
    ]
    .iter()
    .any(|p| Path::new(p).exists())
        || Command::new("sh")
            .args(["-c", "ldconfig -p 2>/dev/null | grep -q libvulkan.so.1"])
            .status()
            .is_ok_and(|s| s.success());
    let env_icd = ["VK_DRIVER_FILES", "VK_ICD_FILENAMES"]
        .iter()
        .any(|v| std::env::var_os(v).is_some());
    let icd = env_icd
        || [
            "/usr/share/vulkan/icd.d",
            "/etc/vulkan/icd.d",
            "/usr/local/share/vulkan/icd.d",
        ]
        .iter()
        .any(|d| {
            std::fs::read_dir(d).is_ok_and(|mut entries| {
                entries.any(|e| e.is_ok_and(|e| e.path().extension().is_some_and(|x| x == "json")))
            })
        });
    loader && icd
}

fn xvfb_present() -> bool {
    Command::new("sh")
        .args(["-c", "command -v Xvfb >/dev/null"])
        .status()
        .is_ok_and(|s| s.success())
}

/// Makes sure a Vulkan driver is present (required) and, when `want_window`, Xvfb for the
/// player's window test (optional). Installs what is missing with apt-get when running as root;
/// otherwise a missing driver is an error that prints the command. Returns whether Xvfb is there.
fn ensure_packages(want_window: bool) -> Result<bool, String> {
    let mut missing = Vec::new();
    if !vulkan_present() {
        missing.push("mesa-vulkan-drivers");
    }
    if want_window && !xvfb_present() {
        missing.push("xvfb");
    }
    if missing.is_empty() {
        return Ok(want_window);
    }
    let fix = format!("apt-get update && apt-get install -y {}", missing.join(" "));
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    let has_apt = Path::new("/usr/bin/apt-get").exists();
    if is_root && has_apt {
        eprintln!("xtask: installing {}: {fix}", missing.join(", "));
        let ok = Command::new("sh")
            .args(["-c", &fix])
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .is_ok_and(|s| s.success());
        if !ok {
            eprintln!("xtask: the install failed");
        }
    }
    if !vulkan_present() {
        return Err(format!(
            "no Vulkan driver found. Install one; on a machine without a GPU run (as root):\n    {fix}"
        ));
    }
    Ok(want_window && xvfb_present())
}
