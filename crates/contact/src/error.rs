//! The one error type of the contact crate.

/// What can go wrong building or evaluating the contact.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A setting out of range (a non-positive stiffness, a negative damping).
    #[error("invalid {what}: {reason}")]
    InvalidSetting {
        /// The setting.
        what: &'static str,
        /// Why it is refused.
        reason: String,
    },
    /// An input of the wrong size or with a NaN or infinite entry (the one input check,
    /// [`numeric::check_vector`], every stage shares).
    #[error(transparent)]
    Input(#[from] numeric::InputError),
    /// A distance query failed.
    #[error(transparent)]
    Geometry(Box<geometry::Error>),
    /// A kinematics failure (a scene built for another chain).
    #[error(transparent)]
    Kinematics(Box<kinematics::Error>),
}

impl From<geometry::Error> for Error {
    fn from(e: geometry::Error) -> Self {
        Error::Geometry(Box::new(e))
    }
}

impl From<kinematics::Error> for Error {
    fn from(e: kinematics::Error) -> Self {
        Error::Kinematics(Box::new(e))
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
