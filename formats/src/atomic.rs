//! The output rule: how every file Lucent writes gets onto the disk.
//!
//! 1. **The extension decides the format**: `.png`, `.exr`, `.ron` (light lists); a name that
//!    does not match what the command writes is refused, so PNG bytes never land in an `.exr`.
//! 2. **Never onto an input**: a command's output may not be any file it reads (scene, meshes,
//!    maps, light lists, images to compare); the same file under another name, through a
//!    symbolic link or a hard link, counts as the same.
//! 3. **Only a regular file of the same kind is replaced**: an existing symbolic link, folder,
//!    FIFO or device is refused, and so is a file whose contents are of another kind (a scene
//!    where a light list would go) or that is read-only; a replaced file keeps its permissions.
//! 4. **Atomic**: the data goes to a temporary file beside the destination, is flushed to the
//!    disk (`fsync`) and renamed into place, so an interrupted run leaves the old file or the new
//!    one, never half of one.
//! 5. **Checked before the work**: [`check_output`] applies rules 1 to 3 and makes sure the
//!    folder exists and is writable, so a long render never ends in "folder does not exist".

use crate::error::{Error, Result};
use crate::files::{leading_identifier, special_kind};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// What a file holds, as far as the output rule is concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// An 8-bit PNG image (`.png`).
    Png,
    /// An OpenEXR image (`.exr`).
    Exr,
    /// An environment light list, RON (`.ron`).
    LightList,
    /// A scene, RON (`.ron`).
    Scene,
    /// A text report (CSV, JSON, Markdown): any extension but the ones above.
    Text,
    /// The tabulated BSSRDF's table (`.sdtable`, starts with `LUCENTSD`).
    SdTable,
}

impl Kind {
    /// The file-name extension of this kind (`None` for text reports, which take any other).
    pub fn extension(self) -> Option<&'static str> {
        match self {
            Kind::Png => Some("png"),
            Kind::Exr => Some("exr"),
            Kind::LightList | Kind::Scene => Some("ron"),
            Kind::SdTable => Some("sdtable"),
            Kind::Text => None,
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Kind::Png => "a PNG image",
            Kind::Exr => "an EXR image",
            Kind::LightList => "a light list",
            Kind::Scene => "a scene",
            Kind::Text => "a text report",
            Kind::SdTable => "an S_d table",
        }
    }

    /// The kind a file name asks for, if it is one of `allowed`.
    fn from_name(path: &Path, allowed: &[Kind]) -> Option<Kind> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        let named: Vec<Kind> = [
            Kind::Png,
            Kind::Exr,
            Kind::LightList,
            Kind::Scene,
            Kind::SdTable,
        ]
        .into_iter()
        .filter(|k| k.extension() == ext.as_deref())
        .collect();
        if named.is_empty() {
            return allowed.contains(&Kind::Text).then_some(Kind::Text);
        }
        // `.ron` names a light list or a scene: the command's kind.
        named.into_iter().find(|k| allowed.contains(k))
    }
}

/// What an existing file's first bytes say it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Contents {
    Empty,
    Png,
    Exr,
    LightList,
    Scene,
    Text,
    SdTable,
    Binary,
}

impl Contents {
    fn describe(self) -> &'static str {
        match self {
            Contents::Empty => "empty",
            Contents::Png => "a PNG image",
            Contents::Exr => "an EXR image",
            Contents::LightList => "a light list",
            Contents::Scene => "a scene",
            Contents::Text => "a text file",
            Contents::SdTable => "an S_d table",
            Contents::Binary => "a binary file of unknown type",
        }
    }

    fn matches(self, kind: Kind) -> bool {
        matches!(
            (self, kind),
            (Contents::Empty, _)
                | (Contents::Png, Kind::Png)
                | (Contents::Exr, Kind::Exr)
                | (Contents::LightList, Kind::LightList)
                | (Contents::Scene, Kind::Scene)
                | (Contents::Text, Kind::Text)
                | (Contents::SdTable, Kind::SdTable)
        )
    }
}

/// How many leading bytes decide an existing file's kind.
const SNIFF_BYTES: u64 = 4096;

fn sniff(path: &Path) -> Result<Contents> {
    let mut head = Vec::new();
    use std::io::Read;
    fs::File::open(path)
        .and_then(|f| f.take(SNIFF_BYTES).read_to_end(&mut head))
        .map_err(|e| Error::io(path, e))?;
    if head.is_empty() {
        return Ok(Contents::Empty);
    }
    if head.starts_with(b"\x89PNG\r\n\x1a\n") {
        return Ok(Contents::Png);
    }
    if head.starts_with(&[0x76, 0x2f, 0x31, 0x01]) {
        return Ok(Contents::Exr);
    }
    if head.starts_with(b"LUCENTSD") {
        return Ok(Contents::SdTable);
    }
    // The head may end inside a multi-byte character: judge the valid prefix.
    let text = match std::str::from_utf8(&head) {
        Ok(t) => t,
        Err(e) if e.error_len().is_none() => std::str::from_utf8(&head[..e.valid_up_to()])
            .expect("the prefix up to valid_up_to is UTF-8"),
        Err(_) => return Ok(Contents::Binary),
    };
    Ok(match leading_identifier(text) {
        Some("EnvironmentLights") => Contents::LightList,
        Some("Scene") => Contents::Scene,
        _ => Contents::Text,
    })
}

/// Checks an output path before a command does any work and returns the kind its extension
/// names (one of `allowed`): rules 2, 1 and 3 of the module in that order (an input named as
/// the output is the mistake worth naming first), and an existing, writable folder.
/// `inputs` are every file the command reads.
pub fn check_output(path: &Path, allowed: &[Kind], inputs: &[PathBuf]) -> Result<Kind> {
    for input in inputs {
        if same_file(path, input) {
            return Err(Error::invalid(
                path,
                format!(
                    "output is an input of this command ({}); choose another name",
                    input.display()
                ),
            ));
        }
    }
    let kind = Kind::from_name(path, allowed).ok_or_else(|| {
        let names: Vec<String> = allowed
            .iter()
            .map(|k| match k.extension() {
                Some(e) => format!(".{e} ({})", k.describe()),
                None => k.describe().to_string(),
            })
            .collect();
        Error::invalid(
            path,
            format!(
                "the output's extension decides its format; expected {}",
                names.join(" or ")
            ),
        )
    })?;
    check_destination(path, kind)?;
    let probe = temporary(path)?;
    fs::File::create(&probe).map_err(|e| folder_error(path, e))?;
    // Best effort: the probe is empty and ours.
    let _ = fs::remove_file(&probe);
    Ok(kind)
}

/// Checks that several outputs of one command are different files.
pub fn check_distinct(outputs: &[&Path]) -> Result<()> {
    for (i, a) in outputs.iter().enumerate() {
        for b in &outputs[i + 1..] {
            if same_name(a, b) {
                return Err(Error::invalid(
                    b,
                    format!("is also the output {}; choose two names", a.display()),
                ));
            }
        }
    }
    Ok(())
}

/// Whether `a` and `b` are the same existing file (by device and inode on Unix, so a hard or
/// symbolic link to an input counts), or the same path once their folders are resolved.
pub fn same_file(a: &Path, b: &Path) -> bool {
    if let (Ok(x), Ok(y)) = (fs::metadata(a), fs::metadata(b)) {
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
        #[cfg(not(unix))]
        {
            let _ = (x, y);
        }
    }
    same_name(a, b)
}

/// Whether two paths name the same file, the last component of each possibly not existing yet.
fn same_name(a: &Path, b: &Path) -> bool {
    let canon = |p: &Path| -> Option<PathBuf> {
        if let Ok(c) = p.canonicalize() {
            return Some(c);
        }
        Some(folder_of(p).canonicalize().ok()?.join(p.file_name()?))
    };
    match (canon(a), canon(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Rules 1 and 3 for one destination: its extension names `kind`, and whatever is there now may
/// be replaced by a file of that kind.
fn check_destination(path: &Path, kind: Kind) -> Result<()> {
    if Kind::from_name(path, &[kind]).is_none() {
        return Err(Error::invalid(
            path,
            match kind.extension() {
                Some(e) => format!(
                    "{} must have a .{e} name (the extension decides the format)",
                    kind.describe()
                ),
                None => format!(
                    "{} may not have an image or light-list extension",
                    kind.describe()
                ),
            },
        ));
    }
    let folder = folder_of(path);
    if !folder.is_dir() {
        return Err(Error::invalid(
            path,
            format!("output folder {} does not exist", folder.display()),
        ));
    }
    let meta = match fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(Error::io(path, e)),
    };
    let refuse = |what: &str| {
        Err(Error::invalid(
            path,
            format!("output exists and is {what}; Lucent only replaces regular files"),
        ))
    };
    let ft = meta.file_type();
    if ft.is_symlink() {
        return refuse("a symbolic link");
    }
    if !ft.is_file() {
        return refuse(special_kind(&meta));
    }
    if meta.permissions().readonly() {
        return Err(Error::invalid(
            path,
            "output exists and is read-only; Lucent does not replace read-only files",
        ));
    }
    let contents = sniff(path)?;
    if !contents.matches(kind) {
        return Err(Error::invalid(
            path,
            format!(
                "output exists and is {}, not {}; Lucent only replaces a file of the kind it writes (remove it or choose another name)",
                contents.describe(),
                kind.describe()
            ),
        ));
    }
    Ok(())
}

fn folder_error(path: &Path, e: std::io::Error) -> Error {
    Error::invalid(
        path,
        format!(
            "cannot write into the output folder {}: {e}",
            folder_of(path).display()
        ),
    )
}

/// A fresh temporary name beside `path`; the extension stays last because some encoders choose
/// the format from it.
fn temporary(path: &Path) -> Result<PathBuf> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .ok_or_else(|| Error::invalid(path, "output path has no file name"))?;
    Ok(folder_of(path).join(format!(
        ".{}.tmp{}-{}",
        std::process::id(),
        NEXT.fetch_add(1, Ordering::Relaxed),
        name.to_string_lossy()
    )))
}

/// Writes `path` (of `kind`) by the output rule: `write` receives a temporary path in the same
/// folder (so the final rename stays on one file system) and must create the whole file there.
pub fn write_with(path: &Path, kind: Kind, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    check_destination(path, kind)?;
    let previous = fs::metadata(path).ok().map(|m| m.permissions());
    let tmp = temporary(path)?;
    fs::File::create(&tmp).map_err(|e| folder_error(path, e))?;
    let result = write(&tmp).and_then(|()| {
        let file = fs::File::open(&tmp).map_err(|e| Error::io(path, e))?;
        file.sync_all().map_err(|e| Error::io(path, e))?;
        if let Some(p) = previous {
            fs::set_permissions(&tmp, p).map_err(|e| Error::io(path, e))?;
        }
        fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
    });
    if result.is_err() {
        // Best effort: the temporary file is ours and useless after a failure.
        let _ = fs::remove_file(&tmp);
        return result;
    }
    // The rename is durable once the folder's entry is; not every file system can sync a folder.
    if let Ok(dir) = fs::File::open(folder_of(path)) {
        let _ = dir.sync_all();
    }
    Ok(())
}

/// Writes bytes of `kind` by the output rule.
pub fn write_bytes(path: &Path, kind: Kind, bytes: &[u8]) -> Result<()> {
    write_with(path, kind, |tmp| {
        let mut f = fs::File::create(tmp).map_err(|e| Error::io(path, e))?;
        f.write_all(bytes).map_err(|e| Error::io(path, e))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lucent-atomic-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn failed_write_leaves_old_file_and_no_temporary() {
        let dir = scratch("fail");
        let target = dir.join("out.txt");
        write_bytes(&target, Kind::Text, b"old").unwrap();
        let err = write_with(&target, Kind::Text, |tmp| {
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
        let err =
            write_bytes(Path::new("/nonexistent-lucent-dir/x.csv"), Kind::Text, b"x").unwrap_err();
        assert!(err.to_string().contains("does not exist"), "{err}");
        let err = check_output(
            Path::new("/nonexistent-lucent-dir/x.png"),
            &[Kind::Png],
            &[],
        )
        .unwrap_err();
        assert!(err.to_string().contains("does not exist"), "{err}");
    }

    #[test]
    fn extension_decides_the_format() {
        let dir = scratch("ext");
        let e = check_output(&dir.join("x.exr"), &[Kind::Png], &[]).unwrap_err();
        assert!(e.to_string().contains(".png (a PNG image)"), "{e}");
        let e = write_bytes(&dir.join("x.exr"), Kind::Png, b"\x89PNG\r\n\x1a\n").unwrap_err();
        assert!(e.to_string().contains("must have a .png name"), "{e}");
        assert_eq!(
            check_output(&dir.join("x.EXR"), &[Kind::Png, Kind::Exr], &[]).unwrap(),
            Kind::Exr
        );
        assert!(check_output(&dir.join("x.png"), &[Kind::Text], &[]).is_err());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn another_kind_is_never_replaced_and_the_same_kind_is() {
        let dir = scratch("kind");
        let scene = dir.join("scene.ron");
        fs::write(&scene, "// a scene\nScene(unit_mm: 1.0)").unwrap();
        let e = check_output(&scene, &[Kind::LightList], &[]).unwrap_err();
        assert!(
            e.to_string().contains("is a scene, not a light list"),
            "{e}"
        );
        let png = dir.join("a.png");
        fs::write(&png, [0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0]).unwrap();
        let e = write_bytes(&png, Kind::Png, b"\x89PNG\r\n\x1a\nnew").unwrap_err();
        assert!(e.to_string().contains("is an EXR image"), "{e}");
        let lights = dir.join("l.ron");
        fs::write(&lights, "#![enable(implicit_some)]\nEnvironmentLights(").unwrap();
        write_bytes(&lights, Kind::LightList, b"EnvironmentLights()").unwrap();
        assert_eq!(fs::read(&lights).unwrap(), b"EnvironmentLights()");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn inputs_are_never_outputs_even_through_links() {
        let dir = scratch("inputs");
        let input = dir.join("in.png");
        fs::write(&input, b"\x89PNG\r\n\x1a\n").unwrap();
        let e = check_output(&input, &[Kind::Png], std::slice::from_ref(&input)).unwrap_err();
        assert!(e.to_string().contains("is an input"), "{e}");
        let dotted = dir.join(".").join("in.png");
        assert!(check_output(&dotted, &[Kind::Png], std::slice::from_ref(&input)).is_err());
        let hard = dir.join("hard.png");
        fs::hard_link(&input, &hard).unwrap();
        let e = check_output(&hard, &[Kind::Png], std::slice::from_ref(&input)).unwrap_err();
        assert!(e.to_string().contains("is an input"), "{e}");
        assert!(check_output(&dir.join("new.png"), &[Kind::Png], &[input]).is_ok());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn links_fifos_devices_and_read_only_files_are_refused() {
        use std::os::unix::fs::PermissionsExt;
        let dir = scratch("special");
        let real = dir.join("real.png");
        fs::write(&real, b"").unwrap();
        let link = dir.join("link.png");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        let e = check_output(&link, &[Kind::Png], &[]).unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{e}");
        let e = check_output(Path::new("/dev/null"), &[Kind::Text], &[]).unwrap_err();
        assert!(e.to_string().contains("character device"), "{e}");
        let fifo = dir.join("pipe.png");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = check_output(&fifo, &[Kind::Png], &[]).unwrap_err();
            assert!(e.to_string().contains("FIFO"), "{e}");
        }
        fs::set_permissions(&real, fs::Permissions::from_mode(0o444)).unwrap();
        let e = write_bytes(&real, Kind::Png, b"x").unwrap_err();
        assert!(e.to_string().contains("read-only"), "{e}");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_replaced_file_keeps_its_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = scratch("perm");
        let p = dir.join("r.csv");
        fs::write(&p, "old").unwrap();
        fs::set_permissions(&p, fs::Permissions::from_mode(0o600)).unwrap();
        write_bytes(&p, Kind::Text, b"new").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new");
        assert_eq!(
            fs::metadata(&p).unwrap().permissions().mode() & 0o777,
            0o600
        );
        fs::remove_dir_all(&dir).unwrap();
    }
}
