//! `multipoint view`: a page of a robot at one configuration, with its link frames, its
//! joints' axes and its collision shapes (for finding a broken URDF at a glance).

use std::path::PathBuf;

use multipoint::kinematics::{JointKind, LinkId, LoadOptions, Robot, TaskSpace};
use multipoint::replay;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The URDF file.
    urdf: PathBuf,
    /// The chain's base link (default: the root, so that the whole robot is drawn).
    #[arg(long)]
    base: Option<String>,
    /// The chain's tip link (default: the leaf below the base with the most movable
    /// joints on its path, the first in file order on a tie).
    #[arg(long)]
    tip: Option<String>,
    /// Joint positions, comma-separated, base to tip (rad or m; default all 0): --q=-0.5,0.1,...
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    q: Option<Vec<f64>>,
    /// Roots for package:// URIs (repeatable).
    #[arg(long = "package-path")]
    package_paths: Vec<PathBuf>,
    /// Draw the plane z = 0 as the view's plane (a planar robot), viewed from above.
    #[arg(long)]
    planar: bool,
    /// The page to write (HTML).
    #[arg(long)]
    out: PathBuf,
}

/// The leaf below `base` with the most movable joints between them.
fn deepest_leaf(robot: &Robot, base: LinkId) -> LinkId {
    let mut best = (base, 0usize);
    let mut stack = vec![(base, 0usize)];
    while let Some((link, depth)) = stack.pop() {
        let children = &robot.links[link.0].child_joints;
        if children.is_empty() && depth > best.1 {
            best = (link, depth);
        }
        // Reversed so that the first child in file order is visited first.
        for j in children.iter().rev() {
            let joint = &robot.joints[j.0];
            let moves = usize::from(joint.kind != JointKind::Fixed);
            stack.push((joint.child, depth + moves));
        }
    }
    best.0
}

pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let robot = Robot::from_urdf_file(
        &args.urdf,
        &LoadOptions::with_package_paths(args.package_paths.clone()),
    )?;
    let base = match &args.base {
        Some(b) => b.clone(),
        None => robot.links[robot.root.0].name.clone(),
    };
    let tip = match &args.tip {
        Some(t) => t.clone(),
        None => robot.links[deepest_leaf(&robot, robot.link_id(&base)?).0]
            .name
            .clone(),
    };
    let chain = robot.chain(&base, &tip)?;
    let q = args.q.clone().unwrap_or_else(|| vec![0.0; chain.nq()]);
    let space = if args.planar {
        TaskSpace::Planar
    } else {
        TaskSpace::Spatial
    };
    let title = format!("{} ({base} → {tip})", args.urdf.display());
    let scene = replay::view::scene(&robot, &chain, &q, space, &title)?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    std::fs::write(&args.out, replay::html(&scene)?)
        .map_err(|e| format!("{}: {e}", args.out.display()))?;
    println!(
        "wrote {} (chain {base} → {tip}, {} joints, q = {q:?})",
        args.out.display(),
        chain.nq()
    );
    Ok(())
}
