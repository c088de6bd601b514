//! The sweep's error type.

use std::path::PathBuf;

/// What can go wrong before or after the samples run (a sample's own failure is no error:
/// it is reported in its [`crate::Record::failure`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An item of the grid spec is bad.
    #[error("{origin}{}: '{item}' {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
    Grid {
        /// `--grid` or the file the spec (or a configurations table) came from.
        origin: String,
        /// The line, in a file.
        line: Option<usize>,
        /// The item at fault.
        item: String,
        /// What is wrong.
        message: String,
    },
    /// The sweep's options do not fit the scenario or the grid.
    #[error("{0}")]
    Options(String),
    /// The scenario (or a sample's variant of it) failed to load or set up.
    #[error(transparent)]
    Scenario(#[from] multipoint::Error),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The reason.
        source: std::io::Error,
    },
    /// The sweep's page could not be built.
    #[error("sweep.html")]
    Page {
        /// The replay crate's error.
        #[source]
        source: Box<multipoint::replay::Error>,
    },
    /// A result file could not be written in its format.
    #[error("{path}: {message}")]
    Output {
        /// The path.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

/// Shorthand for results of the sweep.
pub type Result<T> = std::result::Result<T, Error>;
