#![doc = include_str!("../README.md")]

pub mod error;
pub mod joint_force;
pub mod law;
pub mod object;
pub mod settle;
pub mod simulation;
pub mod system;
pub mod trace;

pub use error::{Error, Result};
pub use joint_force::JointForce;
pub use law::{ControlError, ControlLaw};
pub use object::{
    Object, log_jacobian_inverse, log_jacobian_inverse_derivative, pose_error, rotation_log,
};
pub use settle::{
    PointSettling, SETTLED_FLOOR, SETTLED_FRACTION, SETTLING_WINDOW, Settling, SettlingRates,
    settling,
};
pub use simulation::{Integrator, Simulation, SystemEnergy, check_duration, check_step};
pub use system::{ForceScratch, System, TrackedPoint, check_removal, frame_pose};
pub use trace::{Trace, row_names};
