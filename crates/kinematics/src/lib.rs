#![doc = include_str!("../README.md")]

pub mod chain;
pub mod data;
pub mod error;
pub mod fk;
pub mod hessian;
pub mod jacobian;
pub mod model;
pub mod task;
pub mod urdf;
mod xml;

pub use chain::{Chain, ChainLink, Motion, Segment, Variable};
pub use data::{Data, LinkPoint, Poses};
pub use error::{Error, Result};
pub use fk::{fk, fk_link};
pub use hessian::{hessian, hessian_into};
pub use jacobian::{Frame, frame_jacobian_into, jacobian, jacobian_into, segment_twist};
pub use model::{
    Geometry, Inertial, Joint, JointId, JointKind, Limit, Link, LinkId, MeshSource, Mimic, Robot,
    Shape, Warning,
};
pub use task::{PLANAR_ROWS, TaskSpace};
pub use urdf::{LoadOptions, PACKAGE_PATH_ENV};
