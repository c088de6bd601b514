//! A [`Scene`]: the link shapes of a chain and the obstacles, built once.

use kinematics::{Chain, LinkId, Robot};

use crate::broad;
use crate::error::Result;
use crate::obstacle::{self, Obstacle, ObstacleEntry};
use crate::shape::{self, LinkShape};
use crate::warning::Warning;

/// The collision shapes of a chain's links and the obstacles around it: built once
/// (meshes loaded, hulls and BVHs computed), then queried every control step by
/// [`crate::distances`].
#[derive(Debug, Clone)]
pub struct Scene {
    pub(crate) links: Vec<LinkShape>,
    pub(crate) obstacles: Vec<ObstacleEntry>,
    pub(crate) skipped: Vec<LinkId>,
    pub(crate) warnings: Vec<Warning>,
    /// The chain's number of variables (the broad phase's configurations).
    pub(crate) nq: usize,
}

impl Scene {
    /// The scene of every link `chain` carries (the base included, in
    /// [`Chain::carried_links`] order, parents first) that has collision geometry, and
    /// the obstacles in the given order. Links without `<collision>` are skipped and
    /// listed in [`Scene::skipped_links`]. Links rigid with the base are kept (their
    /// distances are reported) but flagged ([`LinkShape::moves`]) so the selection
    /// never picks them: no joint can move them away from an obstacle.
    ///
    /// # Errors
    /// Mesh files that are missing, unreadable or empty ([`crate::Error::MeshRead`],
    /// [`crate::Error::EmptyMesh`]), unresolved link mesh URIs, flat link meshes
    /// ([`crate::Error::DegenerateHull`]), non-positive sizes
    /// ([`crate::Error::InvalidSize`]), NaN obstacle poses
    /// ([`crate::Error::NonFinitePose`]).
    ///
    /// # Examples
    /// ```
    /// use geometry::{Obstacle, ObstacleShape, Scene};
    /// use kinematics::{LoadOptions, Robot};
    /// use nalgebra::Vector3;
    /// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar8.urdf");
    /// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default())?;
    /// let chain = robot.chain("base_link", "link8")?;
    /// let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.05 })
    ///     .at(Vector3::new(0.5, 0.3, 0.0), Vector3::zeros());
    /// let scene = Scene::new(&robot, &chain, &[ball])?;
    /// assert_eq!(scene.links().len(), 8); // link1 .. link8
    /// assert_eq!(scene.skipped_links(), [robot.link_id("base_link")?]); // bare base
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(robot: &Robot, chain: &Chain, obstacles: &[Obstacle]) -> Result<Scene> {
        let mut warnings = Vec::new();
        let mut links = Vec::new();
        let mut skipped = Vec::new();
        for &id in chain.carried_links() {
            let chain_link = chain.link(id)?;
            let moves = chain_link.segment.is_some();
            let link = robot.link(id);
            match shape::link_shape(id, &link.name, moves, &link.collisions, &mut warnings)? {
                Some(mut s) => {
                    let arm = chain_link.pose_segment_link.translation.vector.norm();
                    s.reach = broad::link_reach(chain, chain_link.segment, arm, &s.parts);
                    links.push(s);
                }
                None => skipped.push(id),
            }
        }
        let obstacles = obstacles
            .iter()
            .map(|o| obstacle::build(o, &mut warnings))
            .collect::<Result<Vec<_>>>()?;
        Ok(Scene {
            links,
            obstacles,
            skipped,
            warnings,
            nq: chain.nq(),
        })
    }

    /// The links with collision shapes, in the order distances are reported.
    pub fn links(&self) -> &[LinkShape] {
        &self.links
    }

    /// Number of obstacles.
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }

    /// Index of the first obstacle named `name`, if any.
    pub fn obstacle_index(&self, name: &str) -> Option<usize> {
        self.obstacles.iter().position(|o| o.name == name)
    }

    /// Name of obstacle `i`.
    pub fn obstacle_name(&self, i: usize) -> &str {
        &self.obstacles[i].name
    }

    /// Number of triangles of obstacle `i` after cleaning (0 for a primitive).
    pub fn obstacle_triangles(&self, i: usize) -> usize {
        self.obstacles[i].triangles()
    }

    /// Carried links without collision geometry (no distances for them).
    pub fn skipped_links(&self) -> &[LinkId] {
        &self.skipped
    }

    /// Oddities met while building (dropped degenerate triangles, closed meshes that are
    /// not convex and so are treated as surfaces).
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }
}
