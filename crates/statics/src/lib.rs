#![doc = include_str!("../README.md")]

pub mod data;
pub mod equilibrium;
pub mod error;
pub mod evaluate;
pub mod model;
pub mod stability;
pub mod uniqueness;

pub use data::{Evaluation, StaticsData};
pub use equilibrium::{
    Equilibrium, Found, Options, SAME_EQUILIBRIUM, Search, SingularDirection, equilibrium,
};
pub use error::{Error, Result};
pub use evaluate::{KJ_STEP, KJ_SYMMETRY, evaluate};
pub use model::{Gains, StaticsModel};
pub use stability::DIFFERENCED;
pub use uniqueness::{LoadedFreeDirection, Uniqueness, uniqueness};
