//! The crate's one error type, and its warnings. Variants say whose fault it is, as image-rs
//! does: the file (I/O, decoding), the caller's parameters, the decoding limits, or the
//! scene; an error met while building a scene keeps its own class under the scene's location
//! ([`Error::InScene`], [`Error::root`]).

use std::fmt;
use std::path::PathBuf;

/// Everything that can go wrong in textura. Every variant that concerns a file names it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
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
    /// A scene file is malformed, or a value in it is wrong: located at the file, line,
    /// column and field.
    #[error("{at}: {reason}")]
    Scene {
        /// Where.
        at: Box<Location>,
        /// What is wrong, and what is allowed.
        reason: String,
    },
    /// Something a scene asked for failed (an image file, a mesh, a copied scene): the error
    /// underneath keeps its class and its own file, `at` says where the scene asked for it.
    /// (The inner error is part of the message and deliberately not the `source()`, so a
    /// reporter that prints the chain says it once; [`Error::root`] reaches it.)
    #[error("{at}: {inner}")]
    InScene {
        /// Where the scene asked for it.
        at: Box<Location>,
        /// What went wrong.
        inner: Box<Error>,
    },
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
    /// The error underneath any scene locations: for a missing image named by a scene, the
    /// [`Error::Io`] with the image's path.
    #[must_use]
    pub fn root(&self) -> &Error {
        match self {
            Error::InScene { inner, .. } => inner.root(),
            e => e,
        }
    }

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

/// A place in a scene file: `file:line:column: field`, as every scene message starts.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The scene file.
    pub file: PathBuf,
    /// Line and column (1-based) of the field, or of the nearest enclosing one in the file;
    /// `None` if it is not in the file (a default, a `--set` of a new key).
    pub line_column: Option<(usize, usize)>,
    /// The field's path (`object[1].unit[0].env`), if the problem has one.
    pub field: Option<String>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((l, c)) = self.line_column {
            write!(f, ":{l}:{c}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": {field}")?;
        }
        Ok(())
    }
}

/// Something a draw or a scene did that its user should know about, never fatal: what GL
/// would do silently, or a feature of a file that textura does not render.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// A texture unit's texture is incomplete for its sampler (section 8.17): GL samples it
    /// as (0,0,0,1) and fixed-function texturing is disabled on the unit.
    IncompleteTexture {
        /// The texture unit.
        unit: usize,
        /// What is missing, in words.
        reason: crate::texture::Incomplete,
    },
    /// A mesh file uses something textura does not render; it was ignored.
    Unsupported {
        /// The file.
        file: PathBuf,
        /// What, in words.
        what: String,
    },
    /// An object with a bump or normal map is lit per fragment, whatever its `shading` says.
    LitPerFragment {
        /// The shading the object asked for.
        shading: &'static str,
    },
    /// A warning about one object of a scene (`object[index]`).
    Object {
        /// The object's index in the scene.
        object: usize,
        /// The warning.
        warning: Box<Warning>,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Warning::IncompleteTexture { unit, reason } => {
                write!(f, "texture unit {unit}: {reason}")
            }
            Warning::Unsupported { file, what } => write!(f, "{}: {what}", file.display()),
            Warning::LitPerFragment { shading } => write!(
                f,
                "a bump or normal map perturbs the normal per fragment, so the object is lit per fragment (phong); shading = \"{shading}\" has no effect"
            ),
            Warning::Object { object, warning } => write!(f, "object[{object}]: {warning}"),
        }
    }
}
