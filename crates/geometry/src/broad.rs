//! The broad phase: which (link, obstacle) pairs can be near at a configuration, from
//! each pair's last query and how far its link can have moved since, so that a caller
//! queries only those ([`crate::distances_where`]).

use kinematics::{Chain, Motion};

use crate::distance::Distances;
use crate::scene::Scene;
use crate::shape::Part;

/// Per chain variable, the largest motion \[m\] of any point of a link's collision parts
/// per unit change of that variable [rad or m]; `None` when no bound is known (a
/// prismatic joint between the link and a revolute one).
///
/// A point x of the link moves under segment s at most `|x - o_s|` per radian
/// (revolute) or 1 per metre (prismatic), and `|x - o_s| <= Σ |t_u| + |t_link| + ρ`:
/// the fixed offsets `t_u` of the segments between s and the link's segment (each
/// segment's origin sits at a fixed distance from its parent's, since a revolute joint
/// turns about its own origin), the link's offset in its segment, and the radius ρ of
/// its parts about the link origin (`|origin of the part| +` the part's farthest point
/// from its own origin: half-diagonal, sphere radius, a capsule's half length plus
/// radius, a mesh hull's farthest vertex). A prismatic segment below a revolute one
/// changes such distances: no bound then.
pub(crate) fn link_reach(
    chain: &Chain,
    segment: Option<usize>,
    arm: f64,
    parts: &[Part],
) -> Option<Vec<f64>> {
    let rho = parts.iter().fold(0.0f64, |m, p| {
        m.max(p.pose_link_part.translation.vector.norm() + p.shape.reach())
    });
    let mut reach = vec![0.0; chain.nq()];
    let Some(mut s) = segment else {
        return Some(reach); // rigid with the base: never moves
    };
    let segments = chain.segments();
    let mut arm = arm + rho;
    let mut prismatic_below = false;
    loop {
        let seg = &segments[s];
        match seg.motion {
            Motion::Revolute => {
                if prismatic_below {
                    return None;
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
    Some(reach)
}

/// What the broad phase keeps between calls for a [`Scene`] (a Data, made once): per
/// pair, the configuration and the signed distance of its last query, and which pairs
/// the current call wants.
///
/// A pair is **apart** at `q` when it has a reference and its distance there, less the
/// most its link can have moved since (`Σ_v reach[v] |q_v - q_ref,v|`,
/// [`LinkShape::reach`](crate::LinkShape::reach)), is still positive: it cannot touch, and
/// needs no query. Every other pair is wanted. Allocates nothing after [`BroadPhase::new`].
#[derive(Debug, Clone)]
pub struct BroadPhase {
    nq: usize,
    /// Per pair, the configuration of its last query (pair-major, nq each).
    reference_q: Vec<f64>,
    /// Per pair, whether it has a reference (queried since made or since [`BroadPhase::forget`]).
    has_reference: Vec<bool>,
    /// The signed distance of every pair at its reference configuration \[m\].
    reference_distance: Vec<f64>,
    /// Per pair, whether the current call queries it.
    wanted: Vec<bool>,
}

impl BroadPhase {
    /// A broad phase for `scene`'s pairs (link-major, as [`Distances::pairs`]), with no
    /// reference yet: every pair is wanted until it has been queried once.
    pub fn new(scene: &Scene) -> Self {
        let n = scene.links.len() * scene.obstacles.len();
        BroadPhase {
            nq: scene.nq,
            reference_q: vec![0.0; n * scene.nq],
            has_reference: vec![false; n],
            reference_distance: vec![f64::INFINITY; n],
            wanted: vec![true; n],
        }
    }

    /// Marks the pairs that are not provably apart at `q` (one entry per chain variable)
    /// [rad or m] and returns how many.
    pub fn mark(&mut self, scene: &Scene, q: &[f64]) -> usize {
        debug_assert_eq!(q.len(), self.nq, "broad phase: q of another chain");
        let obstacles = scene.obstacles.len();
        let nq = self.nq;
        let mut wanted = 0;
        for (i, link) in scene.links.iter().enumerate() {
            for o in 0..obstacles {
                let pair = i * obstacles + o;
                let apart = self.has_reference[pair]
                    && link.reach.as_ref().is_some_and(|reach| {
                        let reference = &self.reference_q[pair * nq..(pair + 1) * nq];
                        let bound: f64 = reach
                            .iter()
                            .zip(q.iter().zip(reference))
                            .map(|(r, (a, b))| r * (a - b).abs())
                            .sum();
                        // Written so that a NaN distance never counts as apart.
                        self.reference_distance[pair] - bound > 0.0
                    });
                self.wanted[pair] = !apart;
                wanted += usize::from(!apart);
            }
        }
        wanted
    }

    /// Marks every pair wanted (a caller handed the full narrow phase).
    pub fn want_all(&mut self) {
        self.wanted.fill(true);
    }

    /// Per pair, whether the current call wants it (after [`BroadPhase::mark`]).
    pub fn wanted(&self) -> &[bool] {
        &self.wanted
    }

    /// Makes the wanted pairs' distances in `distances` (queried at `q`) their new
    /// references.
    pub fn record(&mut self, distances: &Distances, q: &[f64]) {
        let nq = self.nq;
        for (i, d) in distances.pairs().iter().enumerate() {
            if self.wanted[i] {
                self.reference_distance[i] = d.distance;
                self.reference_q[i * nq..(i + 1) * nq].copy_from_slice(q);
                self.has_reference[i] = true;
            }
        }
    }

    /// Forgets every reference (the obstacles moved): every pair is wanted at the next
    /// [`BroadPhase::mark`].
    pub fn forget(&mut self) {
        self.has_reference.fill(false);
    }
}
