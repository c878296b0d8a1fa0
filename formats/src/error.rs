//! The one error type of `lucent-formats`: every variant names the file it is about and says what
//! was expected, so a command line can print it as is.

use std::path::{Path, PathBuf};

/// A problem with a file a user gave Lucent (scene, mesh, image, light list).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be opened, read or written. The I/O error is part of the message
    /// rather than a separate cause, so a printed chain does not repeat it.
    #[error("{}: {cause}", path.display())]
    Io {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// RON syntax or structure error, with the 1-based position the parser reported.
    #[error("{}:{line}:{col}: {message}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        col: usize,
        message: String,
    },
    /// A file named by another file does not exist.
    #[error("{}: {what} `{written}` does not exist (resolved to {})", referrer.display(), resolved.display())]
    MissingFile {
        referrer: PathBuf,
        what: &'static str,
        written: String,
        resolved: PathBuf,
    },
    /// A file named by another file exists but is a folder, FIFO or device.
    #[error("{}: {what} `{written}` is {is}, not a regular file (resolved to {})", referrer.display(), resolved.display())]
    NotAFile {
        referrer: PathBuf,
        what: &'static str,
        written: String,
        resolved: PathBuf,
        is: &'static str,
    },
    /// The file parsed but a value in it is not acceptable.
    #[error("{}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
    /// A mesh file that is malformed or unusable.
    #[error("{}: mesh: {message}", path.display())]
    Mesh { path: PathBuf, message: String },
    /// An image file that is malformed or unusable.
    #[error("{}: image: {message}", path.display())]
    Image { path: PathBuf, message: String },
}

impl Error {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.to_path_buf(),
            cause: source,
        }
    }

    pub(crate) fn invalid(path: &Path, message: impl Into<String>) -> Self {
        Error::Invalid {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn mesh(path: &Path, message: impl Into<String>) -> Self {
        Error::Mesh {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn image(path: &Path, message: impl Into<String>) -> Self {
        Error::Image {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    /// Converts a RON error into one that names the file, line and column.
    pub(crate) fn ron(path: &Path, err: ron::error::SpannedError) -> Self {
        Error::Parse {
            path: path.to_path_buf(),
            line: err.span.start.line,
            col: err.span.start.col,
            message: err.code.to_string(),
        }
    }
}

pub type Result<T> = std::result::Result<T, Error>;
