#![doc = include_str!("../README.md")]

pub mod aba;
pub mod crba;
pub mod data;
pub mod energy;
pub mod error;
pub mod model;
pub mod rnea;
pub mod spatial;

pub use aba::{PIVOT_TOLERANCE, aba};
pub use crba::crba;
pub use data::Data;
pub use energy::{Energy, energy};
pub use error::{Error, Result};
pub use model::{Model, SegmentModel};
pub use rnea::{bias, gravity_torque, rnea};
