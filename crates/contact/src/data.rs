//! [`ContactData`]: the contact's scratch and its last result, sized once.

use geometry::{BroadPhase, Distances};
use kinematics::LinkId;
use nalgebra::{Isometry3, Matrix6xX, Point3, Vector3};

use crate::error::Result;
use crate::model::ContactModel;

/// One (link, obstacle) pair's contact at the last [`crate::compute`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairContact {
    /// The link.
    pub link: LinkId,
    /// Index of the obstacle in the scene.
    pub obstacle: usize,
    /// Signed distance \[m\] (negative: penetrating); `f64::INFINITY` when the broad
    /// phase proved the pair apart without a query.
    pub distance: f64,
    /// Penetration `max(0, -distance)` \[m\].
    pub penetration: f64,
    /// The normal force `max(0, k p + c ṗ)` pushing the link away from the obstacle \[N\].
    pub force: f64,
    /// The witness point on the link, in the link frame \[m\].
    pub point_link: Point3<f64>,
    /// Unit normal from the link toward the obstacle, base frame (the force on the link
    /// is `-force * normal`).
    pub normal: Vector3<f64>,
}

/// The contact's mutable state for one [`ContactModel`]: the distances (with the mesh
/// walks' memory and the obstacles' poses), the broad phase's reference (the
/// configuration and distances of the last query), the pairs' contacts and a Jacobian
/// buffer. Made once by [`ContactData::new`]; [`crate::compute`] allocates nothing.
#[derive(Debug, Clone)]
pub struct ContactData {
    pub(crate) distances: Distances,
    pub(crate) pairs: Vec<PairContact>,
    /// The broad phase's references and the pairs the current call wants.
    pub(crate) broad: BroadPhase,
    pub(crate) jac: Matrix6xX<f64>,
    /// Whether the last [`crate::compute`] queried any distance.
    pub(crate) queried: bool,
    /// Calls that queried some pair, calls that queried none, and pairs queried, since
    /// [`ContactData::new`].
    pub(crate) counts: [u64; 3],
}

impl ContactData {
    /// Data for `model`.
    pub fn new(model: &ContactModel) -> Self {
        let distances = Distances::new(&model.scene);
        let pairs: Vec<PairContact> = distances
            .pairs()
            .iter()
            .map(|p| PairContact {
                link: p.link,
                obstacle: p.obstacle,
                distance: f64::INFINITY,
                penetration: 0.0,
                force: 0.0,
                point_link: Point3::origin(),
                normal: Vector3::x(),
            })
            .collect();
        ContactData {
            distances,
            pairs,
            broad: BroadPhase::new(&model.scene),
            jac: Matrix6xX::zeros(model.chain.nq()),
            queried: false,
            counts: [0, 0, 0],
        }
    }

    /// Every pair's contact at the last [`crate::compute`], link-major as
    /// [`geometry::Distances::pairs`].
    pub fn pairs(&self) -> &[PairContact] {
        &self.pairs
    }

    /// Whether the last [`crate::compute`] queried any distance (false: the broad phase
    /// proved every pair apart).
    pub fn queried(&self) -> bool {
        self.queried
    }

    /// The broad phase's record so far: `[calls that queried some pair, calls that
    /// queried none, pairs queried]` (a call that queries every pair adds the scene's
    /// pair count to the last).
    pub fn query_counts(&self) -> [u64; 3] {
        self.counts
    }

    /// The largest penetration at the last [`crate::compute`] \[m\] (0 without contact).
    pub fn max_penetration(&self) -> f64 {
        self.pairs.iter().fold(0.0, |m, p| m.max(p.penetration))
    }

    /// Moves obstacle `obstacle` to `pose_base_obstacle` (base frame) for the next
    /// [`crate::compute`] calls, and forgets the broad phase's reference.
    ///
    /// # Errors
    /// As [`geometry::Distances::set_obstacle_pose`].
    pub fn set_obstacle_pose(
        &mut self,
        obstacle: usize,
        pose_base_obstacle: &Isometry3<f64>,
    ) -> Result<()> {
        self.distances
            .set_obstacle_pose(obstacle, pose_base_obstacle)?;
        self.broad.forget();
        Ok(())
    }
}
