//! `multipoint kinematics`: the pose and Jacobian of a point on the tip link.

use multipoint::kinematics::{Data, Frame, LinkPoint, fk, jacobian};
use nalgebra::Vector3;
use serde::Serialize;

use crate::chain_args::ChainArgs;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    chain: ChainArgs,
    /// The point in the tip link's frame, in m (default its origin): --point=x,y,z
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    point: Option<Vec<f64>>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Pose {
    translation: [f64; 3],
    rotation: [[f64; 3]; 3],
}

#[derive(Serialize)]
struct Output {
    joints: Vec<String>,
    pose: Pose,
    jacobian: Vec<Vec<f64>>,
}

pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let chain = args.chain.chain()?;
    let offset = match &args.point {
        None => Vector3::zeros(),
        Some(p) if p.len() == 3 => Vector3::new(p[0], p[1], p[2]),
        Some(p) => return Err(format!("--point needs 3 values x,y,z, got {}", p.len()).into()),
    };
    let mut data = Data::new(&chain);
    let poses = fk(&chain, &mut data, &args.chain.q)?;
    let point = LinkPoint::new(chain.tip(), offset);
    let j = jacobian(&chain, poses, &point, Frame::LocalWorldAligned)?;
    let p = poses.point(&point);
    let r = poses.link(chain.tip()).rotation.to_rotation_matrix();
    let out = Output {
        joints: chain.joint_names().iter().map(|s| s.to_string()).collect(),
        pose: Pose {
            translation: [p.x, p.y, p.z],
            rotation: std::array::from_fn(|i| std::array::from_fn(|k| r[(i, k)])),
        },
        jacobian: j
            .row_iter()
            .map(|row| row.iter().copied().collect())
            .collect(),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("joints: {}", out.joints.join(", "));
        println!("point (base frame): [{:.6}, {:.6}, {:.6}]", p.x, p.y, p.z);
        println!("tip rotation:{r:.6}");
        println!(
            "jacobian (6 x {}, [linear; angular], base-aligned at the point):{j:.6}",
            chain.nq()
        );
    }
    Ok(())
}
