#![doc = include_str!("../README.md")]

pub mod aba;
pub mod controller;
pub mod crba;
pub mod data;
pub mod energy;
pub mod error;
pub mod force;
pub mod model;
pub mod object;
pub mod rnea;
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
pub use model::{Model, SegmentModel};
pub use object::{Object, log_jacobian_inverse, pose_error, rotation_log};
pub use rnea::{bias, gravity_torque, gravity_torque_at, rnea};
pub use simulation::{Integrator, Simulation, SystemEnergy, TrackedPoint};
pub use trace::{Trace, row_names};
