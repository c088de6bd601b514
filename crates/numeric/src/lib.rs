#![doc = include_str!("../README.md")]

mod cholesky;
mod input;
mod kernels;
#[cfg(feature = "serde")]
pub mod ser;
mod symmetric;

pub use cholesky::{cholesky_in_place, cholesky_solve_in_place};
pub use input::{InputError, check_finite, check_square, check_vector};
pub use kernels::{axpy, dot};
pub use symmetric::is_symmetric;
