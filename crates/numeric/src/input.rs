//! The one error for an input of the wrong size or with a non-finite entry, and the
//! checks that return it.

use nalgebra::DMatrix;

/// An input vector or matrix handed to a public entry of any stage is of the wrong size or
/// holds a NaN or an infinity. Every crate's `Error::Input` wraps this one type, so the
/// check and its message are written once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// An input of the wrong size (a vector's length, or one side of a square matrix).
    #[error("{what}: expected size {expected}, got {got}")]
    Dimension {
        /// The input at fault (`q`, `tau`, `q_d`, `object stiffness`, ...).
        what: &'static str,
        /// The size the model needs.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A NaN or infinite entry.
    #[error("{what}[{index}] is not finite")]
    NonFinite {
        /// The input at fault.
        what: &'static str,
        /// The first offending entry (column-major for a matrix).
        index: usize,
    },
}

/// Checks that `x` has `expected` entries, all finite.
///
/// # Errors
/// [`InputError::Dimension`] naming `what`, else [`InputError::NonFinite`] with the first
/// bad index.
pub fn check_vector(what: &'static str, x: &[f64], expected: usize) -> Result<(), InputError> {
    if x.len() != expected {
        return Err(InputError::Dimension {
            what,
            expected,
            got: x.len(),
        });
    }
    check_finite(what, x)
}

/// Checks that every entry of `x` is finite (any length).
///
/// # Errors
/// [`InputError::NonFinite`] with the first bad index.
pub fn check_finite(what: &'static str, x: &[f64]) -> Result<(), InputError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(InputError::NonFinite { what, index }),
        None => Ok(()),
    }
}

/// Checks that `m` is `n × n` with finite entries.
///
/// # Errors
/// [`InputError::Dimension`] for the first wrong side (rows, then columns), else
/// [`InputError::NonFinite`] with the first bad entry in column-major order.
pub fn check_square(what: &'static str, m: &DMatrix<f64>, n: usize) -> Result<(), InputError> {
    for got in [m.nrows(), m.ncols()] {
        if got != n {
            return Err(InputError::Dimension {
                what,
                expected: n,
                got,
            });
        }
    }
    check_finite(what, m.as_slice())
}
