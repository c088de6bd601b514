//! [`ContactModel`]: the scene, the spring-damper constants and the motion bounds of
//! the broad phase, built once.

use std::sync::Arc;

use geometry::Scene;
use kinematics::{Chain, Motion, Robot, Shape};

use crate::error::{Error, Result};

/// Default contact stiffness \[N/m\]: 1e5, so the paper's 10 N pushes a link 0.1 mm into
/// an obstacle (below the 0.01 cm the reports print) while the stiffest contact mode of
/// the shipped arms (about 1.2e3 rad/s for the 8-link arm's 0.07 kg effective mass at
/// link 4) keeps `ω dt = 0.12` at the default 1e-4 s step, far inside RK4's stability
/// limit of 2.8.
pub const DEFAULT_STIFFNESS: f64 = 1e5;

/// Default contact damping \[N s/m\]: 100, a contact time constant `c / k` of 1 ms; a
/// damping ratio `c / (2 sqrt(k m))` of about 0.6 for the 8-link arm's links (0.07 kg
/// effective mass) and about 0.1 for the iiwa's elbow (a few kg), with `c dt / m`
/// below 0.15 (explicit integration stays stable).
pub const DEFAULT_DAMPING: f64 = 100.0;

/// The unilateral contact between a chain's link parts and the obstacles of a
/// [`Scene`]: per (link, obstacle) pair with signed distance `d` (negative: penetrating,
/// [`geometry::distances`]), the penetration `p = max(0, -d)` pushes the link back along
/// the distance normal `n` (from link toward obstacle) with the normal force
///
/// `f = max(0, k p + c ṗ)` \[N\], applied as `-f n` at the link's witness point,
///
/// `ṗ = n · v_w` (the witness point's velocity). Without damping the force is the
/// negative gradient of `V = ½ k p²` (the witness point is where the distance is
/// attained, so `∂p/∂q = n^T J_w`), and the closed chain with contact conserves energy.
/// The damper only pushes (`f >= 0`): the contact never pulls the link in.
///
/// Built once (like a Pinocchio model); the broad phase's motion bounds come from the
/// chain and the URDF collision shapes: per scene link and chain variable, how far any
/// point of the link can move per unit change of that variable.
#[derive(Debug, Clone)]
pub struct ContactModel {
    pub(crate) chain: Chain,
    pub(crate) scene: Arc<Scene>,
    pub(crate) stiffness: f64,
    pub(crate) damping: f64,
    /// Per scene link: `reach[v]` bounds the motion \[m\] of any point of the link per
    /// unit change of variable v [rad or m] (a revolute joint's arm to the farthest
    /// point, 1 for a prismatic one); `None` when no bound is known (a mesh part, a
    /// prismatic joint between the link and a revolute one): always queried.
    pub(crate) reach: Vec<Option<Vec<f64>>>,
}

/// The distance from its origin to the farthest point of a URDF collision shape \[m\],
/// if it is a primitive.
fn shape_radius(shape: &Shape) -> Option<f64> {
    match shape {
        Shape::Box { size } => Some(0.5 * size.norm()),
        Shape::Cylinder { radius, length } => Some(radius.hypot(0.5 * length)),
        Shape::Capsule { radius, length } => Some(radius + 0.5 * length),
        Shape::Sphere { radius } => Some(*radius),
        Shape::Mesh { .. } => None,
    }
}

impl ContactModel {
    /// The contact of `scene`'s links (built for `chain` of `robot`) with its obstacles
    /// (`scene` a [`Scene`] or an `Arc` of one to share), with stiffness `stiffness` \[N/m\] and damping `damping` \[N s/m\] (defaults:
    /// [`DEFAULT_STIFFNESS`], [`DEFAULT_DAMPING`]).
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] for a stiffness that is not positive and finite or a
    /// damping that is negative or not finite; [`Error::Kinematics`] if the scene names a
    /// link the chain does not carry (a scene built for another chain).
    pub fn new(
        robot: &Robot,
        chain: &Chain,
        scene: impl Into<Arc<Scene>>,
        stiffness: f64,
        damping: f64,
    ) -> Result<Self> {
        if !(stiffness.is_finite() && stiffness > 0.0) {
            return Err(Error::InvalidSetting {
                what: "contact stiffness",
                reason: format!("{stiffness} N/m must be positive and finite"),
            });
        }
        if !(damping.is_finite() && damping >= 0.0) {
            return Err(Error::InvalidSetting {
                what: "contact damping",
                reason: format!("{damping} N s/m must be non-negative and finite"),
            });
        }
        let scene = scene.into();
        let mut reach = Vec::with_capacity(scene.links().len());
        for shape in scene.links() {
            reach.push(link_reach(robot, chain, shape.link())?);
        }
        Ok(ContactModel {
            chain: chain.clone(),
            scene,
            stiffness,
            damping,
            reach,
        })
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene, shared (for the simulator's narrow phase:
    /// `simulation::Simulation::with_obstacles`).
    pub fn shared_scene(&self) -> &Arc<Scene> {
        &self.scene
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// `k` \[N/m\].
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    /// `c` \[N s/m\].
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// The same contact without damping (energy tests, the statics).
    pub fn without_damping(mut self) -> Self {
        self.damping = 0.0;
        self
    }
}

/// The broad phase's bound for one link: per chain variable, the largest motion of any
/// point of the link per unit change of it. A point x of the link moves under segment s
/// at most `|x - o_s|` per radian (revolute) or 1 per metre (prismatic), and
/// `|x - o_s| <= Σ |t_u| + |t_link| + ρ`: the fixed offsets `t_u` of the segments
/// between s and the link's segment (each segment's origin sits at a fixed distance from
/// its parent's, since a revolute joint turns about its own origin), the link's offset
/// in its segment, and the radius ρ of its collision shapes about its origin. A
/// prismatic segment below a revolute one changes such distances, and a mesh has no
/// radius here: no bound then.
fn link_reach(robot: &Robot, chain: &Chain, link: kinematics::LinkId) -> Result<Option<Vec<f64>>> {
    let chain_link = chain.link(link)?;
    let mut rho = 0.0f64;
    for g in &robot.link(link).collisions {
        match shape_radius(&g.shape) {
            Some(r) => rho = rho.max(g.origin.translation.vector.norm() + r),
            None => return Ok(None),
        }
    }
    let mut reach = vec![0.0; chain.nq()];
    let Some(mut s) = chain_link.segment else {
        return Ok(Some(reach)); // rigid with the base: never moves
    };
    let segments = chain.segments();
    let mut arm = chain_link.pose_segment_link.translation.vector.norm() + rho;
    let mut prismatic_below = false;
    loop {
        let seg = &segments[s];
        match seg.motion {
            Motion::Revolute => {
                if prismatic_below {
                    return Ok(None);
                }
                reach[seg.variable] += seg.multiplier.abs() * arm;
            }
            Motion::Prismatic => {
                prismatic_below = true;
                reach[seg.variable] += seg.multiplier.abs();
            }
        }
        arm += seg.pose_parent_joint.translation.vector.norm();
        match seg.parent {
            Some(p) => s = p,
            None => break,
        }
    }
    Ok(Some(reach))
}
