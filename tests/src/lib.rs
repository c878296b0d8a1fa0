//! Helpers shared by Lucent's integration tests: where the workspace and its content are, and
//! the one GPU device of a test binary.

use lucent_engine::gpu::context::GpuContext;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The test binary's one device (lavapipe on CPU-only machines), made on first use: creating a
/// device costs a second or two, and every GPU test of a binary shares it.
pub fn gpu() -> &'static GpuContext {
    static CTX: OnceLock<GpuContext> = OnceLock::new();
    CTX.get_or_init(|| {
        GpuContext::new_headless().expect("the test machine has a Vulkan driver (lavapipe)")
    })
}

/// The workspace root (the folder holding `content/` and `tests/`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits in the workspace root")
        .to_path_buf()
}

/// Every scene file in `content/scenes/`, sorted by name.
pub fn content_scenes() -> Vec<PathBuf> {
    let dir = workspace_root().join("content/scenes");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("readable directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    scenes.sort();
    scenes
}
