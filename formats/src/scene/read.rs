//! Reading scene files: RON text (read as [`crate::files`] reads every RON file), and the
//! dispatch of `.gltf`/`.glb` files to [`super::from_gltf`]; serialising a scene back to RON.

use super::types::{Scene, SceneFile};
use super::validate::validate;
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

/// [`load`] posed by the scene's animations at `pose` (`None`: as [`load`]). Only glTF
/// scenes have animations; a RON scene with a pose is refused.
pub fn load_posed(path: &Path, pose: Option<crate::animation::Pose>) -> Result<SceneFile> {
    let Some(pose) = pose else {
        return load(path);
    };
    if is_gltf(path) {
        return super::from_gltf::load_posed(path, Some(pose));
    }
    Err(Error::invalid(
        path,
        "a RON scene has no animations to pose at a time (animations come from glTF and GLB files)",
    ))
}

fn is_gltf(path: &Path) -> bool {
    path.extension().is_some_and(|e| {
        matches!(
            e.to_string_lossy().to_ascii_lowercase().as_str(),
            "gltf" | "glb"
        )
    })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::types::{Directions, Light, Settings};

    const MINIMAL: &str = r#"
Scene(
    unit_mm: 10.0,
    camera: (eye: (0, 0, 5), target: (0, 0, 0)),
    objects: [
        (mesh: "sphere.obj", material: Preset(name: "potato")),
    ],
    lights: [
        Directional(direction: (0, 1, 0), irradiance: 1.0),
    ],
)"#;

    #[test]
    fn minimal_scene_takes_defaults() {
        let s = parse(MINIMAL, Path::new("m.ron")).unwrap();
        assert_eq!(s.settings, Settings::default());
        assert_eq!(s.objects[0].directions, Directions::Fibonacci(16));
        assert_eq!(s.camera.up, [0.0, 1.0, 0.0]);
    }

    #[test]
    fn round_trip_is_equal() {
        let mut s = parse(MINIMAL, Path::new("m.ron")).unwrap();
        s.objects[0].directions = Directions::Authored(vec![[1.0, 0.0, 0.0], [0.0, 0.5, 0.5]]);
        s.lights.push(Light::Environment {
            lights: "env.ron".into(),
            background: Some("env.exr".into()),
            scale: 2.0,
            enabled: false,
        });
        let text = to_ron(&s);
        let again = parse(&text, Path::new("again.ron")).unwrap();
        assert_eq!(s, again, "{text}");
    }

    #[test]
    fn syntax_error_names_line_and_column() {
        let text = "Scene(\n    unit_mm: 10.0,\n    camera: (eye: (0, 0, 5) target: (0, 0, 0)),\n";
        let err = parse(text, Path::new("broken.ron"))
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("broken.ron:3:"), "{err}");
    }

    #[test]
    fn misspelt_field_lists_valid_ones() {
        let text = MINIMAL.replace("unit_mm", "units_mm");
        let err = parse(&text, Path::new("s.ron")).unwrap_err().to_string();
        assert!(err.contains("units_mm"), "{err}");
        assert!(err.contains("unit_mm") && err.contains("camera"), "{err}");
    }

    #[test]
    fn missing_field_is_named() {
        let text = MINIMAL.replace("mesh: \"sphere.obj\", ", "");
        let err = parse(&text, Path::new("s.ron")).unwrap_err().to_string();
        assert!(err.contains("mesh"), "{err}");
    }
}
