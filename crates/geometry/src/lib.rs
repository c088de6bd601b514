#![doc = include_str!("../README.md")]

mod broad;
mod bvh;
mod closest;
mod convert;
pub mod distance;
mod epa;
pub mod error;
mod gjk;
mod mesh;
pub mod obstacle;
pub mod outline;
pub mod scene;
pub mod shape;
mod solid;
pub mod warning;
pub mod weld;

pub use broad::BroadPhase;
pub use distance::{Distances, PairDistance, TOUCH, distances, distances_where};
pub use error::{Error, Result};
pub use mesh::{DEGENERATE_TRIANGLE_RATIO, MeshTriangles, read_mesh};
pub use obstacle::{Obstacle, ObstacleShape};
pub use outline::obstacle_vertices;
pub use scene::Scene;
pub use shape::{LinkShape, PartKind};
pub use warning::Warning;
