//! Arguments shared by the commands that work on one chain of a URDF.

use std::path::PathBuf;

use multipoint::kinematics::{Chain, LoadOptions, Robot};

/// `ROBOT.urdf --base B --tip T --q=... [--package-path P]`.
#[derive(Debug, clap::Args)]
pub struct ChainArgs {
    /// The URDF file.
    pub urdf: PathBuf,
    /// The chain's base link.
    #[arg(long)]
    pub base: String,
    /// The chain's tip link.
    #[arg(long)]
    pub tip: String,
    /// Joint positions, comma-separated, base to tip (rad or m): --q=-0.5,0.1,...
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub q: Vec<f64>,
    /// Roots for package:// URIs (repeatable).
    #[arg(long = "package-path")]
    pub package_paths: Vec<PathBuf>,
}

impl ChainArgs {
    /// Loads the URDF and extracts the chain.
    pub fn chain(&self) -> Result<Chain, Box<dyn std::error::Error>> {
        let robot = Robot::from_urdf_file(
            &self.urdf,
            &LoadOptions::with_package_paths(self.package_paths.clone()),
        )?;
        Ok(robot.chain(&self.base, &self.tip)?)
    }
}
