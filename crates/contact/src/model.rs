//! [`ContactModel`]: the scene, the spring-damper constants and the motion bounds of
//! the broad phase, built once.

use std::sync::Arc;

use geometry::Scene;
use kinematics::Chain;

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
/// Built once (like a Pinocchio model). The broad phase is geometry's
/// ([`geometry::BroadPhase`], with the motion bounds the scene computed per link:
/// [`geometry::LinkShape::reach`]).
#[derive(Debug, Clone)]
pub struct ContactModel {
    pub(crate) chain: Arc<Chain>,
    pub(crate) scene: Arc<Scene>,
    pub(crate) stiffness: f64,
    pub(crate) damping: f64,
}

impl ContactModel {
    /// The contact of `scene`'s links (built for `chain`, a `&Chain` or an `Arc` of one
    /// to share) with its obstacles (`scene` a [`Scene`] or an `Arc` of one to share), with stiffness `stiffness` \[N/m\] and damping `damping` \[N s/m\] (defaults:
    /// [`DEFAULT_STIFFNESS`], [`DEFAULT_DAMPING`]).
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] for a stiffness that is not positive and finite or a
    /// damping that is negative or not finite; [`Error::Kinematics`] if the scene names a
    /// link the chain does not carry (a scene built for another chain).
    pub fn new(
        chain: impl Into<Arc<Chain>>,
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
        let (chain, scene) = (chain.into(), scene.into());
        for shape in scene.links() {
            chain.link(shape.link())?;
        }
        Ok(ContactModel {
            chain,
            scene,
            stiffness,
            damping,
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

    /// The chain, shared.
    pub fn shared_chain(&self) -> &Arc<Chain> {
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
