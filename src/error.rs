//! The facade's error type: every failure names the scenario file and the field.

use std::path::PathBuf;

/// What can go wrong while loading or running a scenario.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The reason.
        source: std::io::Error,
    },
    /// The scenario is not valid TOML or does not fit the schema (the message gives the
    /// line, column and key).
    #[error("{file}: {message}")]
    Toml {
        /// The scenario file.
        file: String,
        /// The TOML parser's message.
        message: String,
    },
    /// A field has a bad value: `file:line: field: message` (the line of the field's
    /// value, or of its section when the key is not written).
    #[error("{file}{}: {field}: {message}", line_suffix(.line))]
    Field {
        /// The scenario file.
        file: String,
        /// The line of the field in the file (1-based), when known.
        line: Option<usize>,
        /// The field, e.g. `[[point]] 'elbow' compliance`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// The robot or chain could not be built: `file:line: <the kinematics error>`, the
    /// line of the field that named what failed (`[robot] urdf`, `base`, `tip`, a joint
    /// of `[state] q`) when there is one.
    #[error("{file}{}: {source}", line_suffix(.line))]
    Kinematics {
        /// The scenario file.
        file: String,
        /// The line of the field at fault (1-based), when known.
        line: Option<usize>,
        /// The kinematics error (it names the URDF and element).
        source: Box<kinematics::Error>,
    },
    /// The controller failed while solving or running (a decomposition that did not
    /// converge, a NaN state).
    #[error("{file}: {source}")]
    Control {
        /// The scenario file.
        file: String,
        /// The controller's error.
        source: Box<control::Error>,
    },
    /// Obstacles or link shapes failed: `file:line: <the geometry error>`, the line of
    /// the obstacle's field at fault (its shape, `scale`, `xyz`, `rpy`) for an
    /// obstacle's error.
    #[error("{file}{}: {source}", line_suffix(.line))]
    Geometry {
        /// The scenario file.
        file: String,
        /// The line of the field at fault (1-based), when known.
        line: Option<usize>,
        /// The geometry error (it names the mesh file, link or obstacle).
        source: Box<geometry::Error>,
    },
    /// The static equilibrium could not be evaluated.
    #[error("{file}: {source}")]
    Statics {
        /// The scenario file.
        file: String,
        /// The statics' error.
        source: Box<statics::Error>,
    },
    /// The dynamics simulation failed.
    #[error("{file}: {source}")]
    Dynamics {
        /// The scenario file.
        file: String,
        /// The simulation's error (the dynamics' passed on).
        source: Box<simulation::Error>,
    },
    /// The replay page could not be built.
    #[error("{file}: replay page: {source}")]
    Replay {
        /// The scenario file.
        file: String,
        /// The replay's error.
        source: Box<replay::Error>,
    },
}

/// The causes of `e` (its `source()` chain, nearest first) whose text the error and the
/// causes before them do not already quote: a facade error such as `file: <source>`
/// quotes its source, so printing every source would repeat it. The CLI prints these as
/// its `caused by:` lines.
pub fn causes(e: &(dyn std::error::Error + 'static)) -> Vec<String> {
    let mut text = e.to_string();
    let mut out = Vec::new();
    let mut source = e.source();
    while let Some(s) = source {
        let cause = s.to_string();
        if !text.contains(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
            out.push(cause);
        }
        source = s.source();
    }
    out
}

/// The error's text followed by its [`causes`], joined by `": "`: the one message of an
/// error (what the Python bindings raise and the C API's `mp_last_error` gives; it names
/// the file, line, element or field that the crates name).
pub fn message(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    for cause in causes(e) {
        text.push_str(": ");
        text.push_str(&cause);
    }
    text
}

/// `:line`, or nothing.
fn line_suffix(line: &Option<usize>) -> String {
    line.map_or_else(String::new, |l| format!(":{l}"))
}

/// Shorthand for results of the facade.
pub type Result<T> = std::result::Result<T, Error>;
