//! `lucent render` when the machine's graphics stack cannot run Lucent or the adapter asked for
//! does not exist: a clear message naming the fix, never a wgpu validation panic.

use std::path::Path;
use std::process::Command;

#[test]
fn no_vulkan_driver_names_the_fix_instead_of_panicking() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/scenes/sphere_potato.ron");
    let out_dir = std::env::temp_dir().join(format!("lucent-novk-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).unwrap();
    // Point the Vulkan loader at a driver list that does not exist: wgpu then falls back to the
    // other backends (on CPU-only machines OpenGL's llvmpipe, which lacks float render targets).
    let out = Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(["render", "--size", "16x16", "--frames", "1", "-o"])
        .arg(out_dir.join("x.png"))
        .arg(&scene)
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .env("XDG_RUNTIME_DIR", &out_dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    // A machine whose other backend can run the passes (a real GPU's OpenGL) may render.
    if !out.status.success() {
        assert!(stderr.contains("mesa-vulkan-drivers"), "{stderr}");
        assert!(!out_dir.join("x.png").exists(), "no output on failure");
    }
    std::fs::remove_dir_all(&out_dir).unwrap();
}

#[test]
fn an_adapter_name_that_matches_nothing_lists_the_adapters_instead_of_advising_a_driver() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../content/scenes/sphere_potato.ron");
    let out_dir = std::env::temp_dir().join(format!("lucent-noname-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(["render", "--size", "16x16", "--frames", "1", "-o"])
        .arg(out_dir.join("x.png"))
        .arg(&scene)
        .env("WGPU_ADAPTER_NAME", "no-such-adapter")
        .env("XDG_RUNTIME_DIR", &out_dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stderr.contains("WGPU_ADAPTER_NAME=no-such-adapter names none of the GPU adapters"),
        "{stderr}"
    );
    // The test machines have a Vulkan driver, so no other backend is tried (its errors would
    // show as log lines) and no installation is advised.
    assert!(
        !stderr.contains("ERROR") && !stderr.contains("mesa-vulkan-drivers"),
        "{stderr}"
    );
    assert!(!out_dir.join("x.png").exists());
    std::fs::remove_dir_all(&out_dir).unwrap();
}
