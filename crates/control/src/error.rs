//! The control crate's error type: the builder's errors name the input at fault, a tick's
//! errors the stage that failed.

use std::fmt;

/// Which input of a [`ControlModel`](crate::ControlModel) an error is about.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Field {
    /// The chain.
    Chain,
    /// A part of the contact point.
    Contact(Part),
    /// A part of the explicit virtual end-point of this name.
    Point {
        /// The point's name.
        name: String,
        /// The part at fault.
        part: Part,
    },
    /// The object compliance `C_o`.
    Object,
    /// A part of the obstacle policy.
    ObstaclePolicy(Part),
    /// The joint damping `B_j`.
    Damping,
    /// The gravity of the gravity compensation.
    Gravity,
    /// The solver options.
    Options,
    /// The robot options ([`crate::RobotOptions`]).
    Robot,
}

/// A part of a point or policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Part {
    /// Its name.
    Name,
    /// The link it is on.
    Link,
    /// Its offset in the link frame.
    Offset,
    /// Its frame's orientation.
    Rotation,
    /// The targeted rows.
    Rows,
    /// The target compliance.
    Compliance,
    /// The weights.
    Weight,
    /// The selection distance (`within`).
    Within,
    /// The hysteresis margin.
    Margin,
}

impl Part {
    /// The part's name as a scenario key.
    pub fn name(self) -> &'static str {
        match self {
            Part::Name => "name",
            Part::Link => "link",
            Part::Offset => "offset",
            Part::Rotation => "rotation",
            Part::Rows => "rows",
            Part::Compliance => "compliance",
            Part::Weight => "weight",
            Part::Within => "within",
            Part::Margin => "margin",
        }
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Field::Chain => f.write_str("chain"),
            Field::Contact(part) => write!(f, "contact {}", part.name()),
            Field::Point { name, part } => write!(f, "point '{name}' {}", part.name()),
            Field::Object => f.write_str("object compliance"),
            Field::ObstaclePolicy(part) => write!(f, "obstacle policy {}", part.name()),
            Field::Damping => f.write_str("damping"),
            Field::Gravity => f.write_str("gravity"),
            Field::Options => f.write_str("solver options"),
            Field::Robot => f.write_str("robot options"),
        }
    }
}

/// What can go wrong building a controller or running a tick.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An input of the model is invalid.
    #[error("{field}: {message}")]
    Field {
        /// The input at fault.
        field: Field,
        /// What is wrong with it.
        message: String,
    },
    /// An input of the wrong size or with a NaN or infinite entry (the one input check,
    /// [`numeric::check_vector`], every stage shares).
    #[error(transparent)]
    Input(#[from] numeric::InputError),
    /// An obstacle policy value is out of range ([`crate::ObstaclePolicy::check`]).
    #[error("obstacle policy: {what} must be finite and non-negative, got {value}")]
    InvalidPolicy {
        /// The field (`within`, `margin`).
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// No obstacle of the model has this name.
    #[error("no obstacle is named '{name}'")]
    UnknownObstacle {
        /// The name asked for.
        name: String,
    },
    /// Forward kinematics or a Jacobian failed.
    #[error(transparent)]
    Kinematics(Box<kinematics::Error>),
    /// The virtual arms could not be built.
    #[error(transparent)]
    VirtualArm(Box<virtual_arm::Error>),
    /// The distances failed.
    #[error(transparent)]
    Geometry(Box<geometry::Error>),
    /// The solver failed (a decomposition that did not converge, a NaN).
    #[error(transparent)]
    Solver(solver::Error),
    /// The gravity torque failed.
    #[error(transparent)]
    Dynamics(Box<dynamics::Error>),
}

impl From<kinematics::Error> for Error {
    fn from(e: kinematics::Error) -> Self {
        Error::Kinematics(Box::new(e))
    }
}

impl From<virtual_arm::Error> for Error {
    fn from(e: virtual_arm::Error) -> Self {
        Error::VirtualArm(Box::new(e))
    }
}

impl From<geometry::Error> for Error {
    fn from(e: geometry::Error) -> Self {
        Error::Geometry(Box::new(e))
    }
}

impl From<solver::Error> for Error {
    fn from(e: solver::Error) -> Self {
        Error::Solver(e)
    }
}

impl From<dynamics::Error> for Error {
    fn from(e: dynamics::Error) -> Self {
        Error::Dynamics(Box::new(e))
    }
}

/// Shorthand for results of the control crate.
pub type Result<T> = std::result::Result<T, Error>;
