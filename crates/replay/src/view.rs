//! The scene of a robot at one configuration (`multipoint view`): its shapes, its link
//! frames, its joints' axes, and what could not be drawn.

use kinematics::{Chain, Data, Motion, Robot, TaskSpace, fk};

use crate::encode::f32s;
use crate::error::{Error, Result};
use crate::robot::{MeshTable, links};
use crate::scene::{FORMAT, Frames, JointAxis, Scales, Scene, pose7};

/// The scene of `chain` (of `robot`) at `q` [rad or m], drawn as `space`.
///
/// # Errors
/// [`Error::Kinematics`] for a `q` of the wrong size or not finite. Meshes that are
/// missing or do not read are left out and listed in [`Scene::warnings`].
pub fn scene(
    robot: &Robot,
    chain: &Chain,
    q: &[f64],
    space: TaskSpace,
    title: &str,
) -> Result<Scene> {
    let mut data = Data::new(chain);
    let poses = fk(chain, &mut data, q).map_err(|source| Error::Kinematics {
        source: Box::new(source),
    })?;
    let mut meshes = MeshTable::default();
    let mut warnings: Vec<String> = robot.warnings.iter().map(ToString::to_string).collect();
    let (ids, link_list) = links(robot, chain, &mut meshes, &mut warnings);
    let mut extent = 0.0f64;
    let mut all = Vec::with_capacity(ids.len() * 7);
    for id in &ids {
        let p = poses.link(*id);
        extent = extent.max(p.translation.vector.norm());
        all.extend(pose7(p));
    }
    let joints = chain
        .segments()
        .iter()
        .enumerate()
        .map(|(s, seg)| {
            let frame = poses.segment(s);
            let axis = frame.rotation * seg.axis.into_inner();
            let o = frame.translation.vector;
            JointAxis {
                name: seg.name.clone(),
                motion: match seg.motion {
                    Motion::Revolute => "revolute",
                    Motion::Prismatic => "prismatic",
                },
                origin: [o.x, o.y, o.z],
                axis: [axis.x, axis.y, axis.z],
            }
        })
        .collect();
    Ok(Scene {
        format: FORMAT,
        title: title.to_owned(),
        space: space.name(),
        meshes: meshes.into_meshes(),
        links: link_list,
        obstacles: Vec::new(),
        frames: Frames {
            count: 1,
            time: f32s([0.0]),
            poses: f32s(all),
        },
        object: None,
        points: Vec::new(),
        contacts: None,
        panel: Vec::new(),
        joints,
        scales: Scales {
            ellipsoid_force: 0.0,
            arrow_per_newton: 0.0,
            extent: extent.max(0.1),
        },
        warnings,
        cloud: None,
    })
}
