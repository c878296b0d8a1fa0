//! Atomic output: every file Lucent writes goes to a temporary file beside its destination and is
//! renamed into place only once complete, so an interrupted run never leaves a half-written image
//! or light list, and an existing file is replaced whole or not at all.

use crate::error::{Error, Result};
use std::fs;
use std::path::{Path, PathBuf};

/// Writes `path` atomically: `write` receives a temporary path in the same folder (so the final
/// rename stays on one file system) and must create the whole file there.
pub fn write_with(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !parent.is_dir() {
        return Err(Error::invalid(
            path,
            format!("output folder {} does not exist", parent.display()),
        ));
    }
    let name = path
        .file_name()
        .ok_or_else(|| Error::invalid(path, "output path has no file name"))?;
    // Keep the extension last: some encoders choose the format from it.
    let tmp = parent.join(format!(
        ".{}.tmp{}-{}",
        std::process::id(),
        unique(),
        name.to_string_lossy()
    ));
    let result = write(&tmp).and_then(|()| fs::rename(&tmp, path).map_err(|e| Error::io(path, e)));
    if result.is_err() {
        // Best effort: the temporary file is ours and useless after a failure.
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Writes bytes atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    write_with(path, |tmp| {
        fs::write(tmp, bytes).map_err(|e| Error::io(tmp, e))
    })
}

fn unique() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_write_leaves_old_file_and_no_temporary() {
        let dir = std::env::temp_dir().join(format!("lucent-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.txt");
        write_bytes(&target, b"old").unwrap();
        let err = write_with(&target, |tmp| {
            fs::write(tmp, b"partial").unwrap();
            Err(Error::invalid(tmp, "simulated failure"))
        });
        assert!(err.is_err());
        assert_eq!(fs::read(&target).unwrap(), b"old");
        let leftovers: Vec<_> = fs::read_dir(&dir).unwrap().collect();
        assert_eq!(leftovers.len(), 1, "temporary file was not removed");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn missing_output_folder_is_an_error() {
        let err = write_bytes(Path::new("/nonexistent-lucent-dir/x.png"), b"x").unwrap_err();
        assert!(err.to_string().contains("does not exist"), "{err}");
    }
}
