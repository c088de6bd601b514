#![doc = include_str!("../README.md")]

pub mod arms;
pub mod error;
pub mod point;

pub use arms::{compute_virtual_arms, VirtualArms};
pub use error::Error;
pub use point::{Points, VirtualPoint};
