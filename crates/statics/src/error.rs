//! The one error type of the statics crate.

/// What can go wrong while building or evaluating the statics (not finding an
/// equilibrium is no error: [`crate::Equilibrium::converged`] says so, with the reason).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An input of the wrong size or with a NaN or infinite entry (the one input check,
    /// [`numeric::check_vector`], every stage shares).
    #[error(transparent)]
    Input(#[from] numeric::InputError),
    /// Inputs that do not fit together.
    #[error("invalid {what}: {reason}")]
    Invalid {
        /// The input.
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// The controller's solve failed.
    #[error(transparent)]
    Control(Box<control::Error>),
    /// The contact failed.
    #[error(transparent)]
    Contact(Box<contact::Error>),
    /// Forward kinematics or a Jacobian failed.
    #[error(transparent)]
    Kinematics(Box<kinematics::Error>),
    /// The closed chain refused a part ([`simulation::System`]: an object of another task
    /// space, a wrench of the wrong size or not finite, a link the chain does not carry).
    #[error(transparent)]
    System(Box<simulation::Error>),
}

impl From<simulation::Error> for Error {
    fn from(e: simulation::Error) -> Self {
        Error::System(Box::new(e))
    }
}

impl From<control::Error> for Error {
    fn from(e: control::Error) -> Self {
        Error::Control(Box::new(e))
    }
}

impl From<contact::Error> for Error {
    fn from(e: contact::Error) -> Self {
        Error::Contact(Box::new(e))
    }
}

impl From<kinematics::Error> for Error {
    fn from(e: kinematics::Error) -> Self {
        Error::Kinematics(Box::new(e))
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
