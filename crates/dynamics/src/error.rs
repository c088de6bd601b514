//! The one error type of the dynamics crate.

/// Everything that can go wrong in the dynamics algorithms.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An input of the wrong size or with a NaN or infinite entry (the one input check,
    /// [`numeric::check_vector`], every stage shares).
    #[error(transparent)]
    Input(#[from] numeric::InputError),
    /// The joint-space mass matrix is singular (or not positive definite), e.g. a chain
    /// whose distal bodies carry no mass or inertia about the joint axis.
    #[error(
        "the mass matrix is singular at joint '{joint}': pivot {pivot:e} <= {tolerance:e} (massless bodies?)"
    )]
    SingularMassMatrix {
        /// The joint whose pivot vanished.
        joint: String,
        /// The pivot found [kg m^2 or kg].
        pivot: f64,
        /// The smallest pivot accepted [kg m^2 or kg].
        tolerance: f64,
    },
    /// An invalid setting (a damping ratio out of range, ...).
    #[error("invalid {what}: {reason}")]
    InvalidSetting {
        /// The setting.
        what: &'static str,
        /// Why it is refused.
        reason: String,
    },
    /// A kinematics failure (a point on a link the chain does not carry, ...).
    #[error(transparent)]
    Kinematics(#[from] kinematics::Error),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `x` has `expected` entries, all finite: [`Error::Input`] naming `what`
/// otherwise, or [`Error::Input`] with the first bad index.
///
/// # Errors
/// As above.
pub fn check_vector(what: &'static str, x: &[f64], expected: usize) -> Result<()> {
    Ok(numeric::check_vector(what, x, expected)?)
}
