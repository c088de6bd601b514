//! The solver's error type.

use std::fmt;
use std::ops::Range;

/// Which extent of a matrix or vector an [`Error::Dimension`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Axis {
    /// Number of rows of a matrix.
    Rows,
    /// Number of columns of a matrix.
    Columns,
    /// Number of entries of a vector or list.
    Entries,
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Axis::Rows => "rows",
            Axis::Columns => "columns",
            Axis::Entries => "entries",
        })
    }
}

/// Everything that can go wrong when building a [`Problem`](crate::Problem) or solving it.
///
/// `what` fields name the input at fault with the [`Problem`](crate::Problem) field name
/// (`"j0"`, `"target_compliance"`, `"weights"`, ...), so a scenario loader can map them to
/// its own file fields; `rows` fields give the offending rows of that input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An input has the wrong size.
    #[error("{what} has {got} {axis}, expected {expected}")]
    Dimension {
        /// The input at fault.
        what: &'static str,
        /// Which extent is wrong.
        axis: Axis,
        /// The size the other inputs imply.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A size that must be at least one is zero (no joints, no task rows, no target rows).
    #[error("{what} is empty")]
    Empty {
        /// The input at fault.
        what: &'static str,
    },
    /// An input holds a NaN or an infinity.
    #[error("{what} has a non-finite entry")]
    NonFinite {
        /// The input at fault.
        what: &'static str,
    },
    /// A matrix that must be symmetric positive definite (a target compliance block) is not.
    #[error("{what} rows {rows:?} are not symmetric positive definite")]
    NotSymmetricPositiveDefinite {
        /// The input at fault.
        what: &'static str,
        /// The diagonal block (rows and columns) that fails.
        rows: Range<usize>,
    },
    /// A matrix that must be symmetric positive semidefinite (the object stiffness) is not.
    #[error("{what} rows {rows:?} are not symmetric positive semidefinite")]
    NotSymmetricPositiveSemidefinite {
        /// The input at fault.
        what: &'static str,
        /// The diagonal block (rows and columns) that fails.
        rows: Range<usize>,
    },
    /// The target compliance couples the contact's rows with another point's rows.
    #[error(
        "{what} couples rows {rows:?} with the other rows: it must be block diagonal over points"
    )]
    NotBlockDiagonal {
        /// The input at fault.
        what: &'static str,
        /// The rows that must form their own diagonal block.
        rows: Range<usize>,
    },
    /// A weight is zero, so `W = diag(weights)` is singular.
    #[error("weight {index} is zero: weights must be nonzero (W is nonsingular)")]
    SingularWeight {
        /// Row of the zero weight.
        index: usize,
    },
    /// `contact_rows` is not the last block of rows.
    #[error(
        "contact_rows {rows:?} must be a nonempty range ending at the number of target rows {total}"
    )]
    ContactRows {
        /// The range given.
        rows: Range<usize>,
        /// Number of target rows (r).
        total: usize,
    },
    /// A row index is outside its matrix.
    #[error("{what} holds row {index}, but there are only {len} rows")]
    RowOutOfRange {
        /// The input at fault.
        what: &'static str,
        /// The offending index.
        index: usize,
        /// Number of rows available.
        len: usize,
    },
    /// A row index appears twice.
    #[error("{what} holds row {index} twice")]
    DuplicateRow {
        /// The input at fault.
        what: &'static str,
        /// The repeated index.
        index: usize,
    },
    /// A numerical option is out of its range.
    #[error("option {what} = {value} is out of range ({expected})")]
    InvalidOption {
        /// The option at fault.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The admissible range, in words.
        expected: &'static str,
    },
    /// A method name that is not one of `paper`, `active-stiffness`, `free-end`, `exact`.
    #[error("unknown method {name:?} (expected paper, active-stiffness, free-end or exact)")]
    UnknownMethod {
        /// The name given.
        name: String,
    },
    /// A factor passed to [`fit_factored`](crate::fit_factored) does not have full rank.
    #[error("{what} does not have full rank {expected}")]
    NotFullRank {
        /// The input at fault.
        what: &'static str,
        /// The rank it must have.
        expected: usize,
    },
    /// An iterative decomposition (SVD, symmetric eigen) did not converge.
    #[error("the {what} decomposition did not converge")]
    NoConvergence {
        /// The matrix being decomposed.
        what: &'static str,
    },
}
