//! Reading scene files: RON text (read as [`crate::files`] reads every RON file), and the
//! dispatch of `.gltf`/`.glb` files to [`super::from_gltf`]; serialising a scene back to RON.

use super::{Scene, SceneFile, validate};
use crate::error::{Error, Result};
use crate::files::{self, leading_identifier, read_text, ron_options};
use std::path::Path;

/// Parses scene text; `path` is only used in error messages. A leading UTF-8 byte-order mark
/// is skipped (some editors write one).
pub fn parse(text: &str, path: &Path) -> Result<Scene> {
    files::from_ron(text, path)
}

/// Serialises a scene to pretty RON that [`parse`] reads back to an equal scene.
pub fn to_ron(scene: &Scene) -> String {
    let pretty = ron::ser::PrettyConfig::new()
        .struct_names(true)
        .depth_limit(4);
    ron_options()
        .to_string_pretty(scene, pretty)
        .expect("a Scene always serialises: it has no maps with non-string keys")
}

/// Reads, parses and validates a scene file: values are checked, presets are looked up, and
/// every file the scene references must exist (environment light lists are loaded too). A
/// `.gltf` or `.glb` file is a scene too, converted by [`super::from_gltf`].
pub fn load(path: &Path) -> Result<SceneFile> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if matches!(ext.as_str(), "gltf" | "glb") {
        return super::from_gltf::load(path);
    }
    if let Some(what) = match ext.as_str() {
        "obj" => Some("a mesh"),
        "exr" | "png" => Some("an image"),
        _ => None,
    } {
        return Err(Error::invalid(
            path,
            format!(
                "this is {what}, not a scene (a scene is a .ron file whose objects name meshes, or a .gltf or .glb file)"
            ),
        ));
    }
    let text = read_text(path)?;
    if leading_identifier(&text) == Some("EnvironmentLights") {
        return Err(Error::invalid(
            path,
            "this is a light list written by `lucent import-env`, not a scene (an Environment light of a scene reads it)",
        ));
    }
    let scene = parse(&text, path)?;
    validate(path, scene)
}
