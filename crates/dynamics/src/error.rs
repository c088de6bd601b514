//! The one error type of the dynamics crate.

/// Everything that can go wrong in the dynamics algorithms and the simulation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An input vector or matrix of the wrong size.
    #[error("{what}: expected size {expected}, got {got}")]
    Dimension {
        /// The input at fault (e.g. `q`, `tau`, `object stiffness rows`).
        what: &'static str,
        /// The size the model needs.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A NaN or infinite input value.
    #[error("{what}[{index}] is not finite")]
    NonFiniteInput {
        /// The input at fault.
        what: &'static str,
        /// The offending index.
        index: usize,
    },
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
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `x` has `expected` entries, all finite.
pub(crate) fn check_vector(what: &'static str, x: &[f64], expected: usize) -> Result<()> {
    if x.len() != expected {
        return Err(Error::Dimension {
            what,
            expected,
            got: x.len(),
        });
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFiniteInput { what, index }),
        None => Ok(()),
    }
}
