#![doc = include_str!("../README.md")]

pub mod aba;
pub mod controller;
pub mod crba;
pub mod data;
pub mod energy;
pub mod error;
pub mod force;
pub mod joint_force;
pub mod model;
pub mod modes;
pub mod object;
pub mod rnea;
pub mod settle;
pub mod simulation;
pub mod spatial;
pub mod trace;

pub use aba::{PIVOT_TOLERANCE, aba, aba_at};
pub use controller::{ControlError, ControlLaw};
pub use crba::crba;
pub use data::Data;
pub use energy::{Energy, energy};
pub use error::{Error, Result};
pub use force::ExternalForce;
pub use joint_force::JointForce;
pub use model::{Model, SegmentModel};
pub use modes::{
    DEFAULT_DAMPING_RATIO, Decay, FREE_MODE_TOLERANCE, ModalDamping, Modes,
    ZERO_EIGENVALUE_TOLERANCE, decay, modal_damping, modes,
};
pub use object::{
    Object, log_jacobian_inverse, log_jacobian_inverse_derivative, pose_error, rotation_log,
};
pub use rnea::{bias, gravity_torque, gravity_torque_at, rnea};
pub use settle::{
    PointSettling, SETTLED_FLOOR, SETTLED_FRACTION, SETTLING_WINDOW, Settling, settling,
};
pub use simulation::{Integrator, Simulation, SystemEnergy, TrackedPoint};
pub use trace::{Trace, row_names};
