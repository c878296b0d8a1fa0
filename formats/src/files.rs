//! Reading the files a user hands Lucent, whatever their format: only regular files of at most
//! [`limits::MAX_FILE_BYTES`] are opened; RON files are UTF-8 text with an optional byte-order
//! mark, read and written in one RON dialect; and the leading identifier of RON text tells a
//! scene from a light list without parsing either.

use crate::error::{Error, Result};
use crate::limits;
use serde::de::DeserializeOwned;
use std::fs;
use std::path::Path;

/// Reads a whole file that must be a regular file: a folder, FIFO or device is refused before it
/// is opened (reading a FIFO would block, a device would never end).
pub(crate) fn read_regular(path: &Path) -> Result<Vec<u8>> {
    check_regular(path)?;
    fs::read(path).map_err(|e| Error::io(path, e))
}

/// Reads the bytes `range` of a file that must be a regular file (as [`read_regular`]), fewer
/// where the file ends first.
pub(crate) fn read_range(path: &Path, range: std::ops::Range<u64>) -> Result<Vec<u8>> {
    use std::io::{Read, Seek, SeekFrom};
    check_regular(path)?;
    let mut bytes = Vec::new();
    fs::File::open(path)
        .and_then(|mut f| {
            f.seek(SeekFrom::Start(range.start))?;
            f.take(range.end.saturating_sub(range.start))
                .read_to_end(&mut bytes)
        })
        .map_err(|e| Error::io(path, e))?;
    Ok(bytes)
}

/// Fails unless `path` is (or links to) an existing regular file of at most
/// [`limits::MAX_FILE_BYTES`], naming what it is instead.
fn check_regular(path: &Path) -> Result<()> {
    let meta = fs::metadata(path).map_err(|e| Error::io(path, e))?;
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
    Err(Error::invalid(
        path,
        format!("is {}, not a regular file", special_kind(&meta)),
    ))
}

/// Names what a file that is not a regular file (nor a symbolic link, which `meta` follows) is:
/// a folder, a FIFO, a device.
pub fn special_kind(meta: &fs::Metadata) -> &'static str {
    if meta.is_dir() {
        return "a folder";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let ft = meta.file_type();
        if ft.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if ft.is_char_device() {
            return "a character device";
        }
        if ft.is_block_device() {
            return "a block device";
        }
        if ft.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Reads a RON file as text: it must be a regular file ([`read_regular`]) and valid UTF-8
/// ([`decode_text`]).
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

/// RON options used for every Lucent file: `Some(..)` may be omitted around optional values.
pub(crate) fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Parses RON text with [`ron_options`]; `path` is only used in error messages. A leading UTF-8
/// byte-order mark is skipped (some editors write one).
pub(crate) fn from_ron<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T> {
    ron_options()
        .from_str::<T>(text.strip_prefix('\u{feff}').unwrap_or(text))
        .map_err(|e| Error::ron(path, e))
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
