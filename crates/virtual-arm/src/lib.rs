#![doc = include_str!("../README.md")]

pub mod arms;
pub mod error;
pub mod point;

pub use arms::{VirtualArms, compute_virtual_arms};
pub use error::Error;
pub use point::{PointFrame, Rows, row_blocks, target_rows};
