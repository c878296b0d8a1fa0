//! Third-party decoders (tobj, gltf, exr, image) run on whatever bytes a user hands Lucent. A
//! panic inside one of them on malformed input is turned into an error naming the file, so a
//! hostile file can never crash a command; the panic's own report is kept off stderr.

use crate::error::{Error, Result};
use std::cell::Cell;
use std::path::Path;

thread_local! {
    /// Set while this thread runs a guarded decoder.
    static DECODING: Cell<bool> = const { Cell::new(false) };
}

/// Runs `decode` (which reads `path` as `format`), turning a panic into [`Error::Invalid`].
pub(crate) fn decode<T>(
    path: &Path,
    format: &str,
    decode: impl FnOnce() -> Result<T>,
) -> Result<T> {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !DECODING.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let outer = DECODING.with(|d| d.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(decode));
    DECODING.with(|d| d.set(outer));
    result.unwrap_or_else(|payload| {
        let why = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(Error::invalid(
            path,
            format!("malformed {format} file (the decoder gave up: {why})"),
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panicking_decoder_becomes_an_error_naming_the_file() {
        let e = decode::<()>(Path::new("bad.glb"), "glTF", || panic!("unreachable code"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.glb") && e.contains("malformed glTF"), "{e}");
        assert_eq!(decode(Path::new("x"), "OBJ", || Ok(3)).unwrap(), 3);
    }
}
