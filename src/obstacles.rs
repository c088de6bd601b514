//! The scenario's obstacles (`[[obstacle]]`): the geometry scene, the chosen points as the
//! reports list them, and the warnings about links near or inside obstacles.

use control::ControlModel;
use geometry::{Distances, Obstacle};
use kinematics::{Chain, Robot, fk};

use crate::error::Result;
use crate::report::ChosenPoint as ChosenPointReport;
use crate::scenario::{Scenario, relative_to};

impl Scenario {
    /// The `[[obstacle]]`s as geometry obstacles (empty without any).
    ///
    /// # Errors
    /// Bad obstacle fields, naming the obstacle (they were checked at load).
    pub fn obstacle_list(&self) -> Result<Vec<Obstacle>> {
        self.file
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| crate::spec::obstacle(i, o, &|p| relative_to(&self.path, p)))
            .collect::<crate::spec::Checked<_>>()
            .map_err(|fault| self.fault(fault))
    }

    /// Warnings for links already penetrating an obstacle at the scenario's configuration.
    pub(crate) fn penetrations(&self) -> Vec<String> {
        let Some(scene) = &self.scene else {
            return Vec::new();
        };
        let mut data = kinematics::Data::new(&self.chain);
        let mut distances = Distances::new(scene);
        let Ok(poses) = fk(&self.chain, &mut data, &self.q) else {
            return Vec::new();
        };
        if geometry::distances(scene, poses, &mut distances).is_err() {
            return Vec::new();
        }
        distances
            .pairs()
            .iter()
            .filter(|p| p.distance < 0.0)
            .map(|p| {
                format!(
                    "link '{}' penetrates obstacle '{}' by {:.4} m",
                    self.chain.link_name(p.link),
                    scene.obstacle_name(p.obstacle),
                    -p.distance
                )
            })
            .collect()
    }
}

/// The chosen points as `solve --json` lists them.
pub(crate) fn chosen(
    model: &ControlModel,
    chain: &Chain,
    chosen: &[control::SelectedPoint],
) -> Vec<ChosenPointReport> {
    let Some(o) = model.obstacles() else {
        return Vec::new();
    };
    chosen
        .iter()
        .map(|p| ChosenPointReport {
            name: model.obstacle_point_name(p.obstacle).to_owned(),
            obstacle: o.scene.obstacle_name(p.obstacle).to_owned(),
            link: chain.link_name(p.link).to_owned(),
            point: [p.offset.x, p.offset.y, p.offset.z],
            distance: p.distance,
            normal: [p.normal.x, p.normal.y, p.normal.z],
        })
        .collect()
}

/// Warnings for points on links the chain carries beyond its joints: a point on a link
/// reached from the chain through movable joints that are not chain joints (beyond the
/// tip, or on a branch whose joints are locked) moves rigidly with its nearest chain link,
/// those joints locked at their scenario values. Named, with the locked joints.
pub(crate) fn beyond_tip(robot: &Robot, model: &ControlModel) -> Vec<String> {
    let chain = model.chain();
    let driven: Vec<kinematics::JointId> = chain.segments().iter().map(|s| s.joint).collect();
    let mut warnings = Vec::new();
    for p in model
        .points()
        .iter()
        .chain(std::iter::once(model.contact()))
    {
        let mut link = p.frame.point.link;
        let mut locked = Vec::new();
        while !chain.path().contains(&link) {
            let Some(j) = robot.link(link).parent_joint else {
                break;
            };
            if driven.contains(&j) {
                break;
            }
            let joint = robot.joint(j);
            if joint.kind.is_one_dof() {
                locked.push(format!("'{}'", joint.name));
            }
            link = joint.parent;
        }
        if !locked.is_empty() {
            locked.reverse();
            warnings.push(format!(
                "point '{}' is on link '{}', which the chain reaches only through the locked joint(s) {}: it moves rigidly with link '{}', and no joint stiffness acts beyond it",
                p.name,
                chain.link_name(p.frame.point.link),
                locked.join(", "),
                chain.link_name(link),
            ));
        }
    }
    warnings
}
