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

/// A scene whose maps cannot fit the map budget even at the coarsest density is refused before
/// any image is written, with the budget, what the maps need and the objects that take the most;
/// light maps beyond the budget by themselves are named as such.
#[test]
fn maps_beyond_the_budget_name_the_largest_objects_and_the_fix() {
    let content = Path::new(env!("CARGO_MANIFEST_DIR")).join("../content");
    let out_dir = std::env::temp_dir().join(format!("lucent-budget-{}", std::process::id()));
    std::fs::create_dir_all(&out_dir).unwrap();
    // 400 balls with K = 64: 400 x 65 maps of at least 8 x 8 texels, 12 bytes each, are 19 MiB.
    let mesh = content.join("meshes/sphere_1848.obj");
    let balls: String = (0..400)
        .map(|i| {
            format!(
                "(name: \"ball{i}\", mesh: {mesh:?}, material: Preset(name: \"potato\"), \
                 directions: Fibonacci(64), transform: (translation: ({}.0, 0.0, {}.0), scale: 0.04)),",
                i % 20,
                i / 20
            )
        })
        .collect();
    let many = out_dir.join("many.ron");
    std::fs::write(
        &many,
        format!(
            "Scene(unit_mm: 10.0, camera: (eye: (10.0, 30.0, 40.0), target: (10.0, 0.0, 10.0)), objects: [{balls}], \
             lights: [Directional(direction: (0.0, 1.0, 0.3), irradiance: 2.0)])"
        ),
    )
    .unwrap();
    let render = |scene: &Path, budget: &str, light_size: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_lucent"))
            .args([
                "render",
                "--size",
                "32x32",
                "--frames",
                "1",
                "--map-budget",
                budget,
            ])
            .args(["--light-size", light_size, "-o"])
            .arg(out_dir.join("x.png"))
            .arg(scene)
            .env("XDG_RUNTIME_DIR", &out_dir)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(!out.status.success(), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out_dir.join("x.png").exists(), "no output on failure");
        stderr
    };
    let stderr = render(&many, "4", "64");
    assert!(
        stderr.contains("the radiance maps of 400 translucent objects need at least")
            && stderr.contains("raise map_budget_mib")
            && stderr.contains("(largest: \"ball"),
        "{stderr}"
    );
    // Light maps of 2048 texels a side alone take 96 MiB.
    let stderr = render(&content.join("scenes/sphere_potato.ron"), "64", "2048");
    assert!(stderr.contains("the light maps alone take"), "{stderr}");
    std::fs::remove_dir_all(&out_dir).unwrap();
}
