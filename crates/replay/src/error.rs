//! The replay's errors.

/// What can go wrong building a page.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A mesh or an obstacle that the geometry crate rejects.
    #[error("geometry")]
    Geometry {
        /// The geometry crate's error (naming the file and element).
        #[source]
        source: Box<geometry::Error>,
    },
    /// Forward kinematics failed (a configuration of the wrong size, non-finite).
    #[error("kinematics")]
    Kinematics {
        /// The kinematics error.
        #[source]
        source: Box<kinematics::Error>,
    },
    /// The controller's solve at a recorded frame failed.
    #[error("the controller's solve at t = {time} s")]
    Control {
        /// The frame's time \[s\].
        time: f64,
        /// The control error.
        #[source]
        source: Box<control::Error>,
    },
    /// The contact forces at a recorded frame failed.
    #[error("the contact forces at t = {time} s")]
    Contact {
        /// The frame's time \[s\].
        time: f64,
        /// The contact error.
        #[source]
        source: Box<contact::Error>,
    },
    /// A recording whose series do not have one entry per sample.
    #[error("recording: {what} has {got} entries, expected {expected}")]
    Dimension {
        /// The series.
        what: &'static str,
        /// One per sample.
        expected: usize,
        /// What it has.
        got: usize,
    },
    /// A sweep's page given inconsistent input (metrics without one value per sample, a
    /// selected metric that is not there).
    #[error("sweep page: {0}")]
    Cloud(String),
    /// Forward kinematics failed at a sweep's sample.
    #[error("sweep page: sample {index}: forward kinematics")]
    Sample {
        /// The sample's index.
        index: usize,
        /// The kinematics error.
        #[source]
        source: Box<kinematics::Error>,
    },
    /// A run's page given a [`crate::run::Geometry`] of another chain or obstacles.
    #[error("{0}")]
    Mismatch(&'static str),
    /// The scene does not serialise (a broken internal invariant).
    #[error("scene JSON")]
    Json {
        /// serde_json's error.
        #[source]
        source: serde_json::Error,
    },
}

/// The replay's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
