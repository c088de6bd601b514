#![doc = include_str!("../README.md")]

pub mod aba;
pub mod crba;
pub mod data;
pub mod energy;
pub mod error;
pub mod force;
pub mod model;
pub mod rnea;
pub mod spatial;
mod trig;

pub use aba::{PIVOT_TOLERANCE, aba, aba_at};
pub use crba::crba;
pub use data::Data;
pub use energy::{Energy, energy};
pub use error::{Error, Result, check_vector};
pub use force::ExternalForce;
pub use model::{Model, SegmentModel};
pub use rnea::{bias, gravity_torque, gravity_torque_at, rnea};
