//! Obstacles of a scenario: the parry3d scene, distances, and the virtual end-points the
//! `[obstacle_policy]` picks from them (issue: "obstacle distances pick the virtual
//! end-points").

use nalgebra::{DMatrix, DVector, Vector3};

use geometry::{
    Distances, Obstacle, ObstaclePolicy, ObstacleShape, Scene, Selection, distances, select_into,
};
use kinematics::{Chain, Poses};
use virtual_arm::{Points, VirtualPoint};

use crate::error::{Error, Result};
use crate::file::ObstacleSection;
use crate::report::ChosenPoint;
use crate::scenario::{Scenario, relative_to, targets};

/// The obstacles and the policy of a scenario, built once; [`Obstacles::update`] runs
/// the per-step part (distances, selection with hysteresis).
#[derive(Debug, Clone)]
pub struct Obstacles {
    /// The parry3d scene (link shapes + obstacles).
    pub scene: Scene,
    /// The distances of the last update.
    pub distances: Distances,
    /// The policy, if the scenario has one.
    pub policy: Option<Policy>,
    /// The selection of the last update (empty without a policy).
    pub selection: Selection,
}

/// `[obstacle_policy]`, resolved.
#[derive(Debug, Clone)]
pub struct Policy {
    /// The geometry crate's policy (threshold, hysteresis, frame rule).
    pub rule: ObstaclePolicy,
    /// Targeted rows of each chosen point's frame.
    pub rows: Vec<usize>,
    /// Target compliance over those rows.
    pub compliance: DMatrix<f64>,
    /// Weights over those rows.
    pub weight: DVector<f64>,
}

fn obstacle(
    file: &str,
    scenario: &std::path::Path,
    index: usize,
    o: &ObstacleSection,
) -> Result<Obstacle> {
    let name = o
        .name
        .clone()
        .unwrap_or_else(|| format!("obstacle{}", index + 1));
    let field = |message: String| Error::Field {
        file: file.to_owned(),
        field: format!("[[obstacle]] '{name}'"),
        message,
    };
    let given = [
        o.mesh.is_some(),
        o.cuboid.is_some(),
        o.sphere.is_some(),
        o.cylinder.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(field(
            "needs exactly one of mesh, box, sphere, cylinder".into(),
        ));
    }
    let shape = if let Some(mesh) = &o.mesh {
        ObstacleShape::Mesh {
            path: relative_to(scenario, mesh),
            scale: Vector3::from(o.scale.unwrap_or([1.0; 3])),
        }
    } else if let Some(size) = o.cuboid {
        ObstacleShape::Box {
            size: Vector3::from(size),
        }
    } else if let Some(radius) = o.sphere {
        ObstacleShape::Sphere { radius }
    } else {
        let [radius, length] = o.cylinder.expect("one shape is given");
        ObstacleShape::Cylinder { radius, length }
    };
    Ok(Obstacle::new(name, shape).at(Vector3::from(o.xyz), Vector3::from(o.rpy)))
}

impl Scenario {
    /// The `[[obstacle]]`s as geometry obstacles (empty without any).
    ///
    /// # Errors
    /// Bad obstacle fields, naming the obstacle.
    pub fn obstacle_list(&self) -> Result<Vec<Obstacle>> {
        let name = self.name();
        self.file
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| obstacle(&name, &self.path, i, o))
            .collect()
    }

    /// The scenario's obstacles with its policy, or `None` without `[[obstacle]]`.
    ///
    /// # Errors
    /// Bad obstacle fields, mesh files that are missing, empty or malformed, NaN poses,
    /// a bad policy: each naming the file and the obstacle or field.
    pub fn obstacles(&self) -> Result<Option<Obstacles>> {
        if self.file.obstacles.is_empty() {
            if self.file.obstacle_policy.is_some() {
                return Err(Error::Field {
                    file: self.name(),
                    field: "[obstacle_policy]".into(),
                    message: "is given but there is no [[obstacle]]".into(),
                });
            }
            return Ok(None);
        }
        let name = self.name();
        let list = self.obstacle_list()?;
        let geo = |source| Error::Geometry {
            file: name.clone(),
            source: Box::new(source),
        };
        let scene = Scene::new(&self.robot, &self.chain, &list).map_err(geo)?;
        let policy = match &self.file.obstacle_policy {
            None => None,
            Some(p) => {
                let (rows, compliance, weight) = targets(
                    &p.rows,
                    &p.compliance,
                    &p.weight,
                    self.space().dim(),
                    &name,
                    "[obstacle_policy]",
                )?;
                if !(p.within.is_finite() && p.within > 0.0) {
                    return Err(Error::Field {
                        file: name.clone(),
                        field: "[obstacle_policy] within".into(),
                        message: format!("must be a positive distance, got {}", p.within),
                    });
                }
                // Negative weights were refused by the geometry policy when it carried
                // them; the check stays here, where the weights now live.
                if let Some(&value) = weight.iter().find(|w| **w < 0.0) {
                    return Err(geo(geometry::Error::InvalidPolicy {
                        what: "weight",
                        value,
                    }));
                }
                let rule = ObstaclePolicy::new(p.within, self.space());
                rule.check().map_err(geo)?;
                Some(Policy {
                    rule,
                    rows,
                    compliance,
                    weight,
                })
            }
        };
        let distances = Distances::new(&scene);
        let selection = Selection::new(&scene);
        Ok(Some(Obstacles {
            scene,
            distances,
            policy,
            selection,
        }))
    }
}

impl Obstacles {
    /// Distances at `poses` and, with a policy, the selection (hysteresis against the
    /// previous one).
    ///
    /// # Errors
    /// Geometry errors.
    pub fn update(&mut self, file: &str, poses: &Poses) -> Result<()> {
        let geo = |source| Error::Geometry {
            file: file.to_owned(),
            source: Box::new(source),
        };
        distances(&self.scene, poses, &mut self.distances).map_err(geo)?;
        if let Some(policy) = &self.policy {
            select_into(
                &self.scene,
                &self.distances,
                &policy.rule,
                &mut self.selection,
            )
            .map_err(geo)?;
        }
        Ok(())
    }

    /// `base` with a virtual end-point `near_<obstacle>` for each selected point,
    /// inserted after the explicit points and before the contact.
    pub fn points(&self, base: &Points) -> Points {
        let mut points = base.clone();
        if let Some(policy) = &self.policy {
            for p in self.selection.points() {
                points.virtual_points.push(VirtualPoint {
                    name: format!("near_{}", self.scene.obstacle_name(p.obstacle)),
                    point: p.link_point(),
                    rotation: p.rotation,
                    rows: policy.rows.clone(),
                    compliance: policy.compliance.clone(),
                    weight: policy.weight.clone(),
                });
            }
        }
        points
    }

    /// The chosen points for `solve --json`.
    pub fn chosen(&self, chain: &Chain) -> Vec<ChosenPoint> {
        self.selection
            .points()
            .map(|p| {
                let obstacle = self.scene.obstacle_name(p.obstacle).to_owned();
                ChosenPoint {
                    name: format!("near_{obstacle}"),
                    obstacle,
                    link: chain.link_name(p.link).to_owned(),
                    point: [p.offset.x, p.offset.y, p.offset.z],
                    distance: p.distance,
                    normal: [p.normal.x, p.normal.y, p.normal.z],
                }
            })
            .collect()
    }

    /// The smallest distance of `link` to any obstacle, with the obstacle's index.
    pub fn nearest(&self, link: kinematics::LinkId) -> Option<(usize, f64)> {
        self.distances
            .pairs()
            .iter()
            .filter(|p| p.link == link)
            .map(|p| (p.obstacle, p.distance))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Warnings for the report: skipped links, dropped triangles, links already
    /// penetrating an obstacle.
    pub fn warnings(&self, chain: &Chain) -> Vec<String> {
        let mut w: Vec<String> = self
            .scene
            .warnings()
            .iter()
            .map(|w| format!("{}: {}", w.element, w.message))
            .collect();
        for p in self.distances.pairs() {
            if p.distance < 0.0 {
                w.push(format!(
                    "link '{}' penetrates obstacle '{}' by {:.4} m",
                    chain.link_name(p.link),
                    self.scene.obstacle_name(p.obstacle),
                    -p.distance
                ));
            }
        }
        w
    }
}
