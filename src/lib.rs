//! `multipoint`: multi-point compliance control of manipulators constrained by task
//! objects (Tsuji, Takahashi and Ito). This facade re-exports the crates
//! ([`kinematics`], [`virtual_arm`], [`solver`], [`dynamics`], [`modes`], [`simulation`],
//! [`geometry`], [`control`], [`contact`], [`statics`]) and runs
//! scenario files end to end: [`Scenario::load`], [`Scenario::solve`] (the `solve --json`
//! report), [`Scenario::simulate`] (the closed-chain simulation). See the repository's
//! README for the command line and the results.
//!
//! ```
//! use multipoint::{solver::Method, Scenario};
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/scenarios/planar8_contact.toml");
//! let scenario = Scenario::load(path)?;
//! let report = scenario.solve(Some(Method::Paper))?;
//! // One point: the true contact compliance is the target C* = diag(0.001, 0.005, 0.005).
//! let c = report.solution.evaluation.true_compliance.unwrap();
//! assert!((c[(0, 0)] - 0.001).abs() < 1e-12 && (c[(1, 1)] - 0.005).abs() < 1e-12);
//! # Ok::<(), multipoint::Error>(())
//! ```

pub use contact;
pub use control;
pub use dynamics;
pub use geometry;
pub use kinematics;
pub use modes;
pub use numeric;
pub use replay;
pub use simulation;
pub use solver;
pub use statics;
pub use virtual_arm;

pub mod command;
pub mod equilibrium;
pub mod error;
pub mod file;
mod locate;
pub mod obstacles;
mod page;
pub mod report;
pub mod scenario;
pub mod simulate;
pub mod spec;

pub use equilibrium::{EquilibriumReport, SingularReport, StaticsPoint, StaticsReport};
pub use error::{Error, Result};
pub use file::ScenarioFile;
pub use report::{ChosenPoint, SolveReport};
pub use scenario::{Damping, Scenario};
pub use simulate::{
    Clearance, ContactSummary, ObstacleContact, Outcome, PointRates, PointSummary, SettlingSummary,
    Summary,
};
