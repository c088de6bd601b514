//! The one error type of the virtual-arm crate (a caller adds which point it was about).

/// What can go wrong while checking points or building the virtual arms.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The kinematics failed (link not on the chain, poses of another chain, ...).
    #[error(transparent)]
    Kinematics {
        /// The kinematics error.
        source: Box<kinematics::Error>,
    },
    /// A targeted row index is not below the task dimension, or is repeated.
    #[error("rows {rows:?} must be distinct indices below the task dimension {dim}")]
    Rows {
        /// The rows given.
        rows: Vec<usize>,
        /// The task dimension l.
        dim: usize,
    },
    /// A point targets no row at all.
    #[error("targets no rows")]
    NoRows,
    /// A planar point frame that does not only rotate about z.
    #[error("in a planar task space the frame may only rotate about z")]
    NotPlanarFrame,
    /// No points (there must be at least the contact).
    #[error("no points: the contact comes last")]
    NoPoints,
}
