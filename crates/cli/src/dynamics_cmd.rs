//! `multipoint dynamics`: mass matrix, bias torques and forward dynamics at one state.

use multipoint::dynamics::{Data, Model, aba, bias, crba};
use nalgebra::Vector3;
use serde::Serialize;

use crate::chain_args::ChainArgs;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    chain: ChainArgs,
    /// Joint velocities [rad/s or m/s] (default zero).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    v: Option<Vec<f64>>,
    /// Joint torques for the forward dynamics [N m or N] (default zero).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    tau: Option<Vec<f64>>,
    /// Gravity in the base frame [m/s^2].
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        default_value = "0,0,-9.81"
    )]
    gravity: Vec<f64>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Output {
    joints: Vec<String>,
    mass_matrix: Vec<Vec<f64>>,
    bias: Vec<f64>,
    acceleration: Vec<f64>,
}

pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let chain = args.chain.chain()?;
    let nv = chain.nv();
    if args.gravity.len() != 3 {
        return Err(format!("--gravity needs 3 values x,y,z, got {}", args.gravity.len()).into());
    }
    let g = Vector3::new(args.gravity[0], args.gravity[1], args.gravity[2]);
    let zeros = vec![0.0; nv];
    let v = args.v.as_deref().unwrap_or(&zeros);
    let tau = args.tau.as_deref().unwrap_or(&zeros);
    let model = Model::new(&chain);
    let mut data = Data::new(&model);
    let mass = crba(&model, &mut data, &args.chain.q)?.clone();
    let b = bias(&model, &mut data, &args.chain.q, v, &g)?.clone();
    let a = aba(&model, &mut data, &args.chain.q, v, tau, &g)?.clone();
    let out = Output {
        joints: chain.joint_names().iter().map(|s| s.to_string()).collect(),
        mass_matrix: mass
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
        bias: b.iter().copied().collect(),
        acceleration: a.iter().copied().collect(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("joints: {}", out.joints.join(", "));
        println!("mass matrix M(q):{mass:.6}");
        println!("bias RNEA(q, v, 0): {:.6}", b.transpose());
        println!("acceleration ABA(q, v, tau): {:.6}", a.transpose());
    }
    Ok(())
}
