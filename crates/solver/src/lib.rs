#![doc = include_str!("../README.md")]

mod active_stiffness;
mod band;
mod dense;
mod error;
mod evaluate;
mod exact;
mod fit;
mod free_end;
mod gauss_jordan;
mod linalg;
mod model;
mod paper;
mod problem;
mod solution;
mod solve;
mod split;
mod stiffen;
mod workspace;

pub use active_stiffness::active_stiffness;
pub use band::{RANK_BAND, band_top, rank_weight};
pub use error::{Axis, Error};
pub use evaluate::{BOUNDED_TOLERANCE, compliance};
pub use exact::exact;
pub use fit::{fit_factored, fit_realizable};
pub use free_end::free_end;
pub use linalg::{full_rank_factorization, pseudo_inverse};
pub use paper::paper;
pub use problem::{
    Arms, DEFAULT_RANK_TOLERANCE, Method, Options, Problem, SYMMETRY_TOLERANCE, Target,
    object_stiffness, spd_inverse,
};
pub use solution::{Evaluation, Solution};
pub use solve::{
    Fit, bounded_with, evaluate, evaluate_with, joint_stiffness_with, solve, solve_with,
};
pub use stiffen::{free_arm_stiffness_with, self_motion_stiffness_with};
pub use workspace::Workspace;
