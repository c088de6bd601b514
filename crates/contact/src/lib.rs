#![doc = include_str!("../README.md")]

pub mod contact;
pub mod data;
pub mod error;
pub mod law;
pub mod model;

pub use contact::{STIFFNESS_STEP, add_stiffness, compute, compute_near, potential};
pub use data::{ContactData, PairContact};
pub use error::{Error, Result};
pub use law::Contact;
pub use model::{ContactModel, DEFAULT_DAMPING, DEFAULT_STIFFNESS};
