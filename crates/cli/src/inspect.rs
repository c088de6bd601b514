//! `multipoint inspect`: the tree, the chains root → leaf, joints, masses, warnings.

use std::path::{Path, PathBuf};

use multipoint::kinematics::{LinkId, LoadOptions, Robot};

/// Tree depth past which `inspect` stops indenting and prints the depth as a number
/// instead \[levels\]: two spaces a level keeps 32 levels within 66 columns, and a width
/// grown with the depth overflows the formatter (100 000 levels is 200 002 columns).
pub const MAX_INDENT_DEPTH: usize = 32;

/// The indentation and depth marker of a tree line at `depth` (0 = the root).
fn tree_prefix(depth: usize) -> String {
    let indent = " ".repeat(2 * depth.min(MAX_INDENT_DEPTH) + 2);
    if depth > MAX_INDENT_DEPTH {
        format!("{indent}[depth {depth}] ")
    } else {
        indent
    }
}

pub fn run(urdf: &Path, package_paths: Vec<PathBuf>) -> Result<(), Box<dyn std::error::Error>> {
    let robot = Robot::from_urdf_file(urdf, &LoadOptions::with_package_paths(package_paths))?;
    print!("{}", describe(&robot));
    Ok(())
}

/// The text `inspect` prints (kept separate so it can be tested).
pub fn describe(robot: &Robot) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let movable = robot.joints.iter().filter(|j| j.kind.is_one_dof()).count();
    let _ = writeln!(
        s,
        "robot '{}' ({}): {} links, {} joints ({} movable), total mass {:.6} kg",
        robot.name,
        robot.source,
        robot.links.len(),
        robot.joints.len(),
        movable,
        robot.total_mass()
    );
    let _ = writeln!(s, "\ntree:");
    // Iterative depth-first walk: deep chains must not overflow the stack. Past
    // MAX_INDENT_DEPTH levels the lines keep one indentation and show their depth.
    let mut stack: Vec<(LinkId, usize)> = vec![(robot.root, 0)];
    while let Some((id, depth)) = stack.pop() {
        let link = robot.link(id);
        let via = link
            .parent_joint
            .map(|j| {
                let j = robot.joint(j);
                format!(" <- {} ({})", j.name, j.kind)
            })
            .unwrap_or_default();
        let mass = link
            .inertial
            .map(|i| format!(", {:.6} kg", i.mass))
            .unwrap_or_default();
        let _ = writeln!(s, "{}{}{}{}", tree_prefix(depth), link.name, via, mass);
        for &j in link.child_joints.iter().rev() {
            stack.push((robot.joint(j).child, depth + 1));
        }
    }
    let _ = writeln!(s, "\njoints:");
    for j in &robot.joints {
        let mut line = format!(
            "  {} {} {} -> {} axis [{:.4}, {:.4}, {:.4}]",
            j.name,
            j.kind,
            robot.link(j.parent).name,
            robot.link(j.child).name,
            j.axis.x,
            j.axis.y,
            j.axis.z
        );
        if let Some(l) = j.limit {
            let _ = write!(line, " limits [{}, {}]", l.lower, l.upper);
        }
        if let Some(m) = j.mimic {
            let _ = write!(
                line,
                " mimics {} (x{} {:+})",
                robot.joint(m.leader).name,
                m.multiplier,
                m.offset
            );
        }
        let _ = writeln!(s, "{line}");
    }
    let _ = writeln!(s, "\nchains (root -> leaf):");
    for (i, link) in robot.links.iter().enumerate() {
        if !link.child_joints.is_empty() {
            continue;
        }
        match robot.chain(&robot.link(robot.root).name, &link.name) {
            Ok(chain) => {
                let _ = writeln!(
                    s,
                    "  {} -> {}: {} joints [{}]",
                    robot.link(robot.root).name,
                    robot.links[i].name,
                    chain.nq(),
                    chain.joint_names().join(", ")
                );
            }
            Err(e) => {
                let _ = writeln!(s, "  {} -> {}: {e}", robot.link(robot.root).name, link.name);
            }
        }
    }
    if robot.warnings.is_empty() {
        let _ = writeln!(s, "\nwarnings: none");
    } else {
        let _ = writeln!(s, "\nwarnings:");
        for w in &robot.warnings {
            let _ = writeln!(s, "  warning: {w}");
        }
    }
    s
}
