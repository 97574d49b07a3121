//! The one error type of the library: every fallible call returns [`Result`].

use std::path::PathBuf;

/// What went wrong, with enough context (file, index, limit) to act on it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Input that breaks a documented rule: wrong sizes, indices out of range, unknown names.
    #[error("{0}")]
    InvalidInput(String),
    /// A file that could not be read or decoded.
    #[error("{}: {message}", path.display())]
    File {
        /// The file in question.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// An I/O failure while writing output.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying error.
        cause: std::io::Error,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::InvalidInput(message.into())
    }

    /// Shorthand for [`Error::File`].
    pub fn file(path: impl Into<PathBuf>, message: impl std::fmt::Display) -> Self {
        Error::File {
            path: path.into(),
            message: message.to_string(),
        }
    }
}

/// `Result` with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
