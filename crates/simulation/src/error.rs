//! The one error type of the simulation crate.

/// Everything that can go wrong building or running a simulation of the closed chain.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A dynamics algorithm refused its input (a wrong size, a NaN, a singular mass
    /// matrix).
    #[error(transparent)]
    Dynamics(#[from] dynamics::Error),
    /// An invalid simulation setting (non-positive time step, a task space mismatch, ...).
    #[error("invalid {what}: {reason}")]
    InvalidSetting {
        /// The setting.
        what: &'static str,
        /// Why it is refused.
        reason: String,
    },
    /// The state became NaN or infinite during a simulation (unstable gains or a step too
    /// large for them).
    #[error("the simulation diverged at t = {time} s (state not finite)")]
    Diverged {
        /// Simulated time of the failed step \[s\].
        time: f64,
    },
    /// The controller failed (its solve, its inputs).
    #[error("the controller failed at t = {time} s")]
    Controller {
        /// Simulated time of the failure \[s\].
        time: f64,
        /// The controller's own error.
        source: crate::ControlError,
    },
    /// An extra joint force ([`crate::JointForce`]) failed.
    #[error("a joint force failed at t = {time} s")]
    JointForce {
        /// Simulated time of the failure \[s\] (NaN outside a run, e.g. in an energy
        /// evaluation).
        time: f64,
        /// The force's own error.
        source: crate::ControlError,
    },
    /// A kinematics failure (a point on a link the chain does not carry, ...).
    #[error(transparent)]
    Kinematics(#[from] kinematics::Error),
    /// The narrow phase of [`crate::Simulation::with_obstacles`] failed.
    #[error(transparent)]
    Geometry(Box<geometry::Error>),
}

impl From<geometry::Error> for Error {
    fn from(e: geometry::Error) -> Self {
        Error::Geometry(Box::new(e))
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
