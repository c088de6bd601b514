//! The one error type of the virtual-arm crate.

/// What can go wrong while setting up points or building the virtual arms.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The kinematics failed (unknown link, link not on the chain, wrong q, ...).
    #[error("point '{point}': {source}")]
    Kinematics {
        /// The point whose setup failed.
        point: String,
        /// The kinematics error.
        source: Box<kinematics::Error>,
    },
    /// A targeted row index is not below the task dimension, or is repeated.
    #[error(
        "point '{point}': rows {rows:?} must be distinct indices below the task dimension {dim}"
    )]
    Rows {
        /// The point.
        point: String,
        /// The rows given.
        rows: Vec<usize>,
        /// The task dimension l.
        dim: usize,
    },
    /// A point targets no row at all.
    #[error("point '{point}': targets no rows")]
    NoRows {
        /// The point.
        point: String,
    },
    /// A planar point frame that does not only rotate about z.
    #[error("point '{point}': in a planar task space the frame may only rotate about z")]
    NotPlanarFrame {
        /// The point.
        point: String,
    },
    /// A compliance or weight of the wrong size for the point's rows.
    #[error("point '{point}': {what} has {got} entries, the point targets {expected} rows")]
    Dimension {
        /// The point.
        point: String,
        /// `compliance` or `weight`.
        what: &'static str,
        /// Rows targeted.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// Two points share a name.
    #[error("two points are named '{point}'")]
    DuplicateName {
        /// The name.
        point: String,
    },
}
