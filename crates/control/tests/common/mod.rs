//! Helpers shared by the control crate's integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use kinematics::{Chain, Data, LoadOptions, Robot, fk};

/// Root of the repository.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A robot from `robots/`.
pub fn robot(name: &str) -> Robot {
    Robot::from_urdf_file(repo().join("robots").join(name), &LoadOptions::default()).unwrap()
}

/// FK at q, returning owned data.
pub fn poses_at(chain: &Chain, q: &[f64]) -> Data {
    let mut data = Data::new(chain);
    fk(chain, &mut data, q).unwrap();
    data
}
