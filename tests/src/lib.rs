//! Helpers shared by Lucent's integration tests: where the workspace and its content are.

use std::path::{Path, PathBuf};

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
