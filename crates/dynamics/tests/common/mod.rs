//! Shared loaders for the dynamics tests: robots from `robots/`, Pinocchio fixtures from
//! `tests/fixtures/pinocchio/` (see its README for the keys).
#![allow(dead_code)]

use std::path::PathBuf;

use kinematics::{Chain, LoadOptions, Robot};
use nalgebra::{DMatrix, DVector, Vector3};
use serde_json::Value;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// (base, tip) of each sample robot's chain.
pub fn ends(robot: &str) -> (&'static str, &'static str) {
    match robot {
        "planar8" => ("base_link", "link8"),
        "planar3" => ("base_link", "link3"),
        "iiwa14" => ("iiwa_link_0", "iiwa_link_ee"),
        "ur5" => ("base_link", "tool0"),
        "chain8" => ("base_link", "link8"),
        "chain32" => ("base_link", "link32"),
        "chain64" => ("base_link", "link64"),
        "chain128" => ("base_link", "link128"),
        other => panic!("no chain ends known for test robot {other}"),
    }
}

pub fn urdf_path(robot: &str) -> PathBuf {
    match robot {
        r if r.starts_with("chain") => root().join(format!("robots/generated/{r}.urdf")),
        r => root().join(format!("robots/{r}.urdf")),
    }
}

pub fn chain(robot: &str) -> Chain {
    let r = Robot::from_urdf_file(urdf_path(robot), &LoadOptions::default())
        .unwrap_or_else(|e| panic!("loading {robot}: {e}"));
    let (base, tip) = ends(robot);
    r.chain(base, tip).unwrap()
}

pub struct Sample {
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    pub tau: Vec<f64>,
    pub rnea: DVector<f64>,
    pub nle: DVector<f64>,
    pub gravity_torque: DVector<f64>,
    pub mass_matrix: DMatrix<f64>,
    pub aba: DVector<f64>,
}

pub struct Fixture {
    pub joint_names: Vec<String>,
    pub gravity: Vector3<f64>,
    pub samples: Vec<Sample>,
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

pub fn fixture(robot: &str) -> Fixture {
    let path = root().join(format!("tests/fixtures/pinocchio/{robot}.json"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let json: Value = serde_json::from_str(&text).unwrap();
    let g = vec_of(&json["gravity"]);
    let samples = json["samples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let rows: Vec<Vec<f64>> = s["mass_matrix"]
                .as_array()
                .unwrap()
                .iter()
                .map(vec_of)
                .collect();
            let n = rows.len();
            Sample {
                q: vec_of(&s["q"]),
                v: vec_of(&s["v"]),
                a: vec_of(&s["a"]),
                tau: vec_of(&s["tau"]),
                rnea: DVector::from_vec(vec_of(&s["rnea"])),
                nle: DVector::from_vec(vec_of(&s["nle"])),
                gravity_torque: DVector::from_vec(vec_of(&s["gravity_torque"])),
                mass_matrix: DMatrix::from_fn(n, n, |r, c| rows[r][c]),
                aba: DVector::from_vec(vec_of(&s["aba"])),
            }
        })
        .collect();
    Fixture {
        joint_names: json["joint_names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap().to_owned())
            .collect(),
        gravity: Vector3::new(g[0], g[1], g[2]),
        samples,
    }
}

/// The robots with Pinocchio fixtures.
pub const FIXTURE_ROBOTS: [&str; 5] = ["planar8", "planar3", "iiwa14", "ur5", "chain8"];

/// Fixture tolerance: both sides are double-precision evaluations of the same
/// model, so they agree to rounding; 1e-9 relative (absolute near zero) is the brief's bar.
pub const FIXTURE_TOL: f64 = 1e-9;

/// A small deterministic generator (`testkit::SplitMix64`) for test inputs.
pub struct Rng(testkit::SplitMix64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(testkit::SplitMix64::new(seed))
    }

    /// Uniform in [-1, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0.uniform(-1.0, 1.0)
    }

    pub fn vector(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next_f64()).collect()
    }
}
