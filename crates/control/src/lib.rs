#![doc = include_str!("../README.md")]

pub mod controller;
pub mod data;
pub mod error;
pub mod modal;
pub mod model;
pub mod robot;
pub mod select;
mod shaping;
pub mod step;

pub use controller::{CommandStats, ContactChange, Controller};
pub use data::{Command, ControlData};
pub use error::{Error, Field, Part, Result};
pub use modal::{Linearised, closed_chain_stiffness, linearise, modal_damping};
pub use model::{CONTACT, ControlModel, ControlModelBuilder, NEAR, Obstacles, Point, TargetSpec};
pub use robot::{ContactDetection, RobotOptions, SelfMotion, Tank, TorqueLimit, Transition};
pub use select::{
    DEFAULT_MARGIN, ObstaclePolicy, SelectedPoint, Selection, TIE_TOLERANCE, point_frame, select,
    select_into,
};
pub use step::{apply, joint_stiffness, solve, step, step_at, step_near};
