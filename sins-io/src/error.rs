//! The one error type of the file formats.

/// What went wrong reading or writing a file. The `Display` form names the file, and for a
/// format error the line and the field (the wrapped errors of the other crates keep theirs).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file or its format (the workspace's readers: file, line, column, key).
    #[error(transparent)]
    Format(#[from] sins_model::Error),
    /// A calibration refused what the file describes.
    #[error(transparent)]
    Calibration(#[from] sins_calib::Error),
    /// A node table refused by the temperature compensation (spacing, count, validity).
    #[error(transparent)]
    NodeTable(#[from] sins_tempcomp::Error),
    /// An error about a whole file that does not name it itself (a schema version, what its
    /// values describe), with the file.
    #[error("{path}: {source}")]
    InFile {
        /// The file.
        path: String,
        /// What is wrong with it.
        source: Box<Error>,
    },
}

impl Error {
    /// The error with the file named, unless it names the file already (a read or format error
    /// of the workspace's readers does).
    pub(crate) fn in_file(self, path: &std::path::Path) -> Self {
        match self {
            e @ (Error::Format(sins_model::Error::Io { .. })
            | Error::Format(sins_model::Error::Parse { .. })
            | Error::InFile { .. }) => e,
            other => Error::InFile {
                path: path.display().to_string(),
                source: Box::new(other),
            },
        }
    }
}

/// A result with [`Error`].
pub type Result<T> = core::result::Result<T, Error>;
