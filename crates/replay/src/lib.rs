#![doc = include_str!("../README.md")]

pub mod cloud;
pub mod colormap;
pub mod decimate;
mod ellipsoid;
pub mod encode;
pub mod error;
mod page;
mod robot;
pub mod run;
pub mod scene;
pub mod view;

pub use ellipsoid::ellipsoid;
pub use error::{Error, Result};
pub use page::{html, scene_json};
pub use run::{MAX_FPS, Recording, Run};
pub use scene::Scene;
