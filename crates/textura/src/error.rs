//! The crate's one error type. Variants say whose fault it is, as image-rs does: the
//! file (I/O, decoding), the caller's parameters, the decoding limits, or the scene.

use std::path::PathBuf;

/// Everything that can go wrong in textura. Every variant that concerns a file names it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said. It is part of the message and deliberately not
        /// the error's `source()`, so a reporter that prints the chain says it once.
        reason: std::io::Error,
    },
    /// A file was read but its contents could not be decoded (truncated, corrupt, unknown format).
    #[error("{path}: cannot decode image: {reason}")]
    Decode {
        /// The file.
        path: PathBuf,
        /// What the decoder said.
        reason: String,
    },
    /// An image is larger than the decoding limits allow (see [`crate::texture::Limits`]).
    #[error("{path}: image of {width}x{height} exceeds the limits ({limit}); raise them with Limits (CLI: --max-image-size)")]
    Limits {
        /// The file.
        path: PathBuf,
        /// The image's width.
        width: u32,
        /// The image's height.
        height: u32,
        /// Which limit was exceeded.
        limit: String,
    },
    /// A parameter given by the caller is out of range or inconsistent.
    #[error("invalid {what}: {reason}")]
    Invalid {
        /// The parameter (a field name such as `levels[2]` or `width`).
        what: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A scene file is malformed; the message names the file, line, column and field.
    #[error("{0}")]
    Scene(String),
    /// A mesh file could not be loaded.
    #[error("{path}: {reason}")]
    Mesh {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(what: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Invalid {
            what: what.into(),
            reason: reason.into(),
        }
    }
}

/// `Result` with textura's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
