//! Reading scene files: RON text (UTF-8, an optional byte-order mark), regular files only, and
//! the dispatch of `.gltf`/`.glb` files to [`crate::gltf_scene`]; serialising a scene back to RON.

use super::{Scene, SceneFile, validate};
use crate::error::{Error, Result};
use crate::limits;
use std::path::Path;

/// RON options used for every Lucent file: `Some(..)` may be omitted around optional values.
pub(crate) fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Parses scene text; `path` is only used in error messages. A leading UTF-8 byte-order mark
/// is skipped (some editors write one).
pub fn parse(text: &str, path: &Path) -> Result<Scene> {
    ron_options()
        .from_str::<Scene>(text.strip_prefix('\u{feff}').unwrap_or(text))
        .map_err(|e| Error::ron(path, e))
}

/// Reads a RON file as text: it must be a regular file (not a folder, FIFO or device) and valid
/// UTF-8 ([`decode_text`]).
pub(crate) fn read_text(path: &Path) -> Result<String> {
    decode_text(read_regular(path)?, path)
}

/// Turns a RON file's bytes into text: invalid UTF-8 is reported with the line and column of
/// the first bad byte; `path` is only used in messages.
pub fn decode_text(bytes: Vec<u8>, path: &Path) -> Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let good = std::str::from_utf8(good).expect("the prefix up to valid_up_to is UTF-8");
        let line = good.matches('\n').count() + 1;
        let col = good.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Error::Parse {
            path: path.to_path_buf(),
            line,
            col,
            message: format!(
                "invalid UTF-8 (byte 0x{:02x}); Lucent's RON files are UTF-8 text",
                e.as_bytes()[good.len()]
            ),
        }
    })
}

/// Reads a whole file that must be a regular file: a folder, FIFO or device is refused before it
/// is opened (reading a FIFO would block, a device would never end).
pub(crate) fn read_regular(path: &Path) -> Result<Vec<u8>> {
    check_regular(path)?;
    std::fs::read(path).map_err(|e| Error::io(path, e))
}

/// Fails unless `path` is (or links to) an existing regular file of at most
/// [`limits::MAX_FILE_BYTES`], naming what it is instead.
fn check_regular(path: &Path) -> Result<()> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if meta.is_file() {
        if meta.len() > limits::MAX_FILE_BYTES {
            return Err(Error::invalid(
                path,
                format!(
                    "{} bytes is larger than Lucent reads ({} bytes)",
                    meta.len(),
                    limits::MAX_FILE_BYTES
                ),
            ));
        }
        return Ok(());
    }
    let what = if meta.is_dir() {
        "a folder"
    } else {
        crate::atomic::special_kind(&meta)
    };
    Err(Error::invalid(
        path,
        format!("is {what}, not a regular file"),
    ))
}

/// The first identifier of RON text after a byte-order mark, white space, comments and
/// `#![enable(...)]` attributes (`Scene`, `EnvironmentLights`), if there is one.
pub(crate) fn leading_identifier(text: &str) -> Option<&str> {
    let mut rest = text.strip_prefix('\u{feff}').unwrap_or(text);
    loop {
        rest = rest.trim_start();
        if let Some(r) = rest.strip_prefix("//") {
            rest = r.split_once('\n').map_or("", |(_, after)| after);
        } else if let Some(r) = rest.strip_prefix("/*") {
            rest = r.split_once("*/").map_or("", |(_, after)| after);
        } else if let Some(r) = rest.strip_prefix("#!") {
            rest = r.split_once(']').map_or("", |(_, after)| after);
        } else {
            break;
        }
    }
    let end = rest
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    (end > 0).then(|| &rest[..end])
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
/// `.gltf` or `.glb` file is a scene too, converted by [`crate::gltf_scene`].
pub fn load(path: &Path) -> Result<SceneFile> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if matches!(ext.as_str(), "gltf" | "glb") {
        return crate::gltf_scene::load(path);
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
