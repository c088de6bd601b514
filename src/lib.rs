#![doc = include_str!("../README.md")]

pub use dynamics;
pub use geometry;
pub use kinematics;
pub use solver;
pub use virtual_arm;

pub mod error;
pub mod file;
pub mod obstacles;
pub mod report;
pub mod scenario;
pub mod simulate;

pub use error::{Error, Result};
pub use file::ScenarioFile;
pub use obstacles::{Obstacles, Policy};
pub use report::{ChosenPoint, SolveReport};
pub use scenario::{Scenario, Step, solve_points};
pub use simulate::{Outcome, PointSummary, Summary};
