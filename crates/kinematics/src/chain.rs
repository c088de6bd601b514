//! A [`Chain`]: the movable joints between a base link and a tip link, ordered base → tip,
//! with everything else below the base carried rigidly.
//!
//! Internally the chain is a tree of *segments* (one per moving joint, `parents[i] < i`):
//! the joints on the path base → tip, plus any mimic joint off the path whose leader is
//! a chain joint (its links really move with the chain). Each segment drives one chain
//! variable `q[k]` with `q_joint = multiplier * q[k] + offset`, so a mimic joint folds
//! into its leader's Jacobian column. Fixed joints, and movable joints off the path, are
//! folded into constant transforms at their locked values.

use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::model::{Inertial, Joint, JointId, JointKind, Limit, LinkId, Robot};

/// How a segment moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    /// Rotation about the axis (revolute and continuous joints).
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// One moving joint of the chain's tree.
#[derive(Debug, Clone)]
pub struct Segment {
    /// The URDF joint.
    pub joint: JointId,
    /// Its name.
    pub name: String,
    /// How it moves.
    pub motion: Motion,
    /// The parent segment (`None`: the base).
    pub parent: Option<usize>,
    /// `pose_parent_joint`: the joint frame at zero position in the parent segment's
    /// frame (or the base frame), with fixed and locked joints folded in.
    pub pose_parent_joint: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// The chain variable `q[variable]` that drives it.
    pub variable: usize,
    /// `q_joint = multiplier * q[variable] + offset` (1 and 0 for the variable's own joint).
    pub multiplier: f64,
    /// See `multiplier` [rad or m].
    pub offset: f64,
}

/// One chain variable: an independent movable joint on the path base → tip.
#[derive(Debug, Clone)]
pub struct Variable {
    /// The URDF joint.
    pub joint: JointId,
    /// Its name.
    pub name: String,
    /// Its type (revolute, continuous or prismatic).
    pub kind: JointKind,
    /// The segment of its own joint.
    pub segment: usize,
    /// URDF limits, if any.
    pub limit: Option<Limit>,
    /// URDF viscous damping [N m s/rad or N s/m].
    pub damping: f64,
}

/// A link carried by the chain.
#[derive(Debug, Clone)]
pub struct ChainLink {
    /// Its URDF name.
    pub name: String,
    /// The segment whose motion it follows (`None`: rigid with the base).
    pub segment: Option<usize>,
    /// `pose_segment_link`: the link frame in that segment's frame (or the base frame).
    pub pose_segment_link: Isometry3<f64>,
    /// Mass properties, if any.
    pub inertial: Option<Inertial>,
}

/// The movable joints between a base and a tip link. See the module docs.
#[derive(Debug, Clone)]
pub struct Chain {
    pub(crate) source: String,
    pub(crate) base: LinkId,
    pub(crate) tip: LinkId,
    pub(crate) link_names: Vec<String>,
    pub(crate) segments: Vec<Segment>,
    pub(crate) variables: Vec<Variable>,
    /// Indexed by `LinkId`; `None` for links the chain does not carry.
    pub(crate) links: Vec<Option<ChainLink>>,
    /// Carried links in topological order (parents first).
    pub(crate) carried: Vec<LinkId>,
    /// Links on the path base → tip.
    pub(crate) path: Vec<LinkId>,
    /// Per segment, the constants [`crate::fk()`] needs (same order as `segments`).
    pub(crate) fk_segments: Vec<FkSegment>,
    /// Per carried link (same order as `carried`), how [`crate::fk()`] places it.
    pub(crate) fk_links: Vec<FkLink>,
    /// The joints off the path locked at a value, as given (see [`Chain::locked`]).
    pub(crate) locked: Vec<(String, f64)>,
}

/// A segment's constants for forward kinematics, precomputed once so that each fk step
/// is one quaternion product and one rotated vector.
///
/// With `pose_parent_joint = (t, r)` and unit axis `a` (joint frame), the segment's pose
/// in its parent's frame is `(t, r ⊗ (cos(θ/2), sin(θ/2) a))` for a revolute joint, i.e.
/// the rotation `cos(θ/2) r + sin(θ/2) (r ⊗ (0, a))`; for a prismatic joint it is
/// `(t + θ r a, r)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FkSegment {
    /// Translation `t` of `pose_parent_joint` [m].
    pub(crate) translation: Vector3<f64>,
    /// Rotation `r` of `pose_parent_joint`.
    pub(crate) rotation: Quaternion<f64>,
    /// Revolute: `r ⊗ (0, a)`; prismatic: `(0, r a)`, the axis in the parent frame.
    pub(crate) axis_term: Quaternion<f64>,
}

/// How fk places a carried link.
#[derive(Debug, Clone, Copy)]
pub(crate) enum FkLink {
    /// The link frame is the segment's frame (the usual case: the joint's child link).
    Segment(LinkId, usize),
    /// `pose_base_segment * pose_segment_link`.
    Offset(LinkId, usize, Isometry3<f64>),
    /// Rigid with the base.
    Fixed(LinkId, Isometry3<f64>),
}

fn joint_motion(joint: &Joint, value: f64) -> Isometry3<f64> {
    match joint.kind {
        JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&joint.axis, value),
        ),
        JointKind::Prismatic => Isometry3::from_parts(
            Translation3::from(joint.axis.into_inner() * value),
            UnitQuaternion::identity(),
        ),
        JointKind::Fixed | JointKind::Floating | JointKind::Planar | JointKind::Spherical => {
            Isometry3::identity()
        }
    }
}

/// What drives a joint once the chain is chosen.
#[derive(Clone, Copy)]
enum Drive {
    /// `multiplier * q[variable] + offset`.
    Variable {
        variable: usize,
        multiplier: f64,
        offset: f64,
    },
    /// A constant value.
    Locked(f64),
}

/// What chain construction does with a locked value it cannot apply.
#[derive(Clone, Copy)]
enum Unlockable {
    /// [`Error::CannotLock`] (values the caller chose to lock).
    Refuse,
    /// Pass it over (a full joint state, which names every joint).
    Skip,
}

/// Locked joints with their values, as given (`Chain::locked`).
type Locks = Vec<(String, f64)>;

impl Robot {
    /// The chain from `base` to `tip`, with every joint off the path locked at 0.
    ///
    /// # Errors
    /// Unknown link names, a base that is not an ancestor of the tip
    /// ([`Error::NotAncestor`]), a floating, planar or spherical joint on the path
    /// ([`Error::UnsupportedJoint`]).
    ///
    /// # Examples
    /// ```
    /// use kinematics::{LoadOptions, Robot};
    /// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
    /// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
    /// let chain = robot.chain("base_link", "link3").unwrap();
    /// assert_eq!(chain.joint_names(), ["joint1", "joint2", "joint3"]);
    /// ```
    pub fn chain(&self, base: &str, tip: &str) -> Result<Chain> {
        self.chain_with_locked(base, tip, &[])
    }

    /// The chain from `base` to `tip`; joints off the chain take the values in `locked`
    /// (0 for those not named), as Pinocchio's `buildReducedModel` locks joints at a
    /// reference configuration.
    ///
    /// Only a one-dof joint below the base, off the path and not a mimic follower can be
    /// locked: the path's joints are `q`, a follower's value is set by its leader, and a
    /// joint above the base or in another branch moves nothing the chain carries.
    ///
    /// # Errors
    /// As [`Robot::chain`], and [`Error::UnknownJoint`] for a locked name the robot
    /// does not have, [`Error::Input`] for a NaN value, [`Error::CannotLock`] for
    /// a joint the chain cannot lock (see above) or a name given twice.
    pub fn chain_with_locked(
        &self,
        base: &str,
        tip: &str,
        locked: &[(String, f64)],
    ) -> Result<Chain> {
        self.build_chain(base, tip, locked, Unlockable::Refuse)
    }

    /// Why the chain whose path joints are `on_path` and whose carried links are
    /// `carried` cannot lock joint `jid` (`None`: it can).
    fn lock_refusal(&self, jid: JointId, on_path: &[bool], carried: &[bool]) -> Option<String> {
        let joint = &self.joints[jid.0];
        Some(if joint.kind == JointKind::Fixed {
            "it is a fixed joint: it has no value to lock".to_owned()
        } else if !joint.kind.is_one_dof() {
            format!(
                "it is a {} joint, which one value cannot lock",
                joint.kind.name()
            )
        } else if let Some(m) = joint.mimic {
            let leader = &self.joints[m.leader.0].name;
            format!("it mimics '{leader}', which sets its value (lock '{leader}' instead)")
        } else if on_path[jid.0] {
            "it is a joint of the chain: its value is a variable of q".to_owned()
        } else if !carried[joint.parent.0] {
            "it is not below the base link, so it moves nothing the chain carries".to_owned()
        } else {
            return None;
        })
    }

    /// The path base → tip (link ids) and, per joint, whether it is on it.
    ///
    /// # Errors
    /// [`Error::NotAncestor`] if `base_id` is not above `tip_id`.
    fn path_between(
        &self,
        base_id: LinkId,
        tip_id: LinkId,
        base: &str,
        tip: &str,
    ) -> Result<(Vec<LinkId>, Vec<bool>)> {
        let mut path = vec![tip_id];
        let mut on_path = vec![false; self.joints.len()];
        let mut cur = tip_id;
        while cur != base_id {
            let Some(j) = self.links[cur.0].parent_joint else {
                return Err(Error::NotAncestor {
                    file: self.source.clone(),
                    base: base.to_owned(),
                    tip: tip.to_owned(),
                });
            };
            on_path[j.0] = true;
            cur = self.joints[j.0].parent;
            path.push(cur);
        }
        path.reverse();
        Ok((path, on_path))
    }

    /// The value of every joint off the path (0 unless locked) and the locks applied, as
    /// given: `locked`'s entries (their joints `ids`) that [`Robot::lock_refusal`] accepts
    /// and are not named twice; the others are passed over or refused by `unlockable`.
    ///
    /// # Errors
    /// [`Error::CannotLock`] for an entry refused with [`Unlockable::Refuse`].
    fn lock_values(
        &self,
        ids: &[JointId],
        locked: &[(String, f64)],
        on_path: &[bool],
        below: &[bool],
        unlockable: Unlockable,
        (base, tip): (&str, &str),
    ) -> Result<(Vec<f64>, Locks)> {
        let mut locked_values = vec![0.0; self.joints.len()];
        let mut applied = Vec::with_capacity(locked.len());
        let mut named = vec![None; self.joints.len()];
        for (index, (&jid, (_, value))) in ids.iter().zip(locked).enumerate() {
            let refusal = self.lock_refusal(jid, on_path, below).or_else(|| {
                named[jid.0]
                    .replace(index)
                    .map(|first| format!("it is named twice (entries {first} and {index})"))
            });
            match (refusal, unlockable) {
                (None, _) => {
                    locked_values[jid.0] = *value;
                    applied.push((self.joints[jid.0].name.clone(), *value));
                }
                (Some(_), Unlockable::Skip) => {}
                (Some(reason), Unlockable::Refuse) => {
                    let joint = &self.joints[jid.0];
                    return Err(Error::CannotLock {
                        file: self.source.clone(),
                        line: joint.line,
                        joint: joint.name.clone(),
                        chain: format!("{base} -> {tip}"),
                        reason,
                    });
                }
            }
        }
        Ok((locked_values, applied))
    }

    /// Per link, whether it is `base_id` or below it (the links a chain from it carries).
    fn below(&self, base_id: LinkId) -> Vec<bool> {
        let mut below = vec![false; self.links.len()];
        let mut stack = vec![base_id];
        while let Some(lid) = stack.pop() {
            below[lid.0] = true;
            stack.extend(
                self.links[lid.0]
                    .child_joints
                    .iter()
                    .map(|j| self.joints[j.0].child),
            );
        }
        below
    }

    /// The chain variables: the independent movable joints on `path`, base → tip (their
    /// segments unset), and each joint's variable.
    ///
    /// # Errors
    /// [`Error::UnsupportedJoint`] for a floating, planar or spherical joint on the path.
    fn chain_variables(&self, path: &[LinkId]) -> Result<(Vec<Variable>, Vec<Option<usize>>)> {
        let mut variables = Vec::new();
        let mut variable_of = vec![None; self.joints.len()];
        for link in &path[1..] {
            let jid = self.links[link.0]
                .parent_joint
                .expect("path links below the base have a parent joint");
            let joint = &self.joints[jid.0];
            match joint.kind {
                JointKind::Floating | JointKind::Planar | JointKind::Spherical => {
                    return Err(Error::UnsupportedJoint {
                        file: self.source.clone(),
                        joint: joint.name.clone(),
                        kind: joint.kind.name(),
                        line: joint.line,
                    });
                }
                JointKind::Fixed => {}
                _ if joint.mimic.is_some() => {}
                _ => {
                    variable_of[jid.0] = Some(variables.len());
                    variables.push(Variable {
                        joint: jid,
                        name: joint.name.clone(),
                        kind: joint.kind,
                        segment: usize::MAX, // set below
                        limit: joint.limit,
                        damping: joint.damping,
                    });
                }
            }
        }
        Ok((variables, variable_of))
    }

    /// [`Robot::chain_with_locked`], with the joints it cannot lock refused or skipped.
    fn build_chain(
        &self,
        base: &str,
        tip: &str,
        locked: &[(String, f64)],
        unlockable: Unlockable,
    ) -> Result<Chain> {
        let base_id = self.link_id(base)?;
        let tip_id = self.link_id(tip)?;
        let mut ids = Vec::with_capacity(locked.len());
        for (index, (name, value)) in locked.iter().enumerate() {
            if !value.is_finite() {
                return Err(Error::Input(numeric::InputError::NonFinite {
                    what: "locked joint values",
                    index,
                }));
            }
            ids.push(self.joint_id(name)?);
        }

        let (path, on_path) = self.path_between(base_id, tip_id, base, tip)?;
        // The links below the base (those the chain carries), then the locked values.
        let below = self.below(base_id);
        let (locked_values, applied) =
            self.lock_values(&ids, locked, &on_path, &below, unlockable, (base, tip))?;

        let (mut variables, variable_of) = self.chain_variables(&path)?;

        // What drives each joint: a variable (through any mimic relations) or a constant.
        let drive = |jid: JointId| -> Drive {
            let (mut multiplier, mut offset, mut cur) = (1.0, 0.0, jid);
            // Mimic relations were checked acyclic at load; each step composes
            // q_cur = m q_leader + o into the accumulated affine map.
            while let Some(m) = self.joints[cur.0].mimic {
                offset += multiplier * m.offset;
                multiplier *= m.multiplier;
                cur = m.leader;
            }
            match variable_of[cur.0] {
                Some(variable) => Drive::Variable {
                    variable,
                    multiplier,
                    offset,
                },
                None => Drive::Locked(multiplier * locked_values[cur.0] + offset),
            }
        };

        let mut links: Vec<Option<ChainLink>> = vec![None; self.links.len()];
        let mut segments: Vec<Segment> = Vec::new();
        let mut carried = Vec::new();
        let mk_link = |id: LinkId, segment, pose| ChainLink {
            name: self.links[id.0].name.clone(),
            segment,
            pose_segment_link: pose,
            inertial: self.links[id.0].inertial,
        };
        links[base_id.0] = Some(mk_link(base_id, None, Isometry3::identity()));
        let mut stack = vec![base_id];
        while let Some(lid) = stack.pop() {
            carried.push(lid);
            let (parent_segment, pose_seg_parent) = {
                let l = links[lid.0].as_ref().expect("pushed links are filled");
                (l.segment, l.pose_segment_link)
            };
            for &jid in self.links[lid.0].child_joints.iter().rev() {
                let joint = &self.joints[jid.0];
                let moving = joint.kind.is_one_dof() && (on_path[jid.0] || joint.mimic.is_some());
                let entry = match drive(jid) {
                    Drive::Variable {
                        variable,
                        multiplier,
                        offset,
                    } if moving => {
                        let index = segments.len();
                        if variable_of[jid.0].is_some() {
                            variables[variable].segment = index;
                        }
                        segments.push(Segment {
                            joint: jid,
                            name: joint.name.clone(),
                            motion: if joint.kind == JointKind::Prismatic {
                                Motion::Prismatic
                            } else {
                                Motion::Revolute
                            },
                            parent: parent_segment,
                            pose_parent_joint: pose_seg_parent * joint.origin,
                            axis: joint.axis,
                            variable,
                            multiplier,
                            offset,
                        });
                        mk_link(joint.child, Some(index), Isometry3::identity())
                    }
                    Drive::Variable { .. } => {
                        unreachable!(
                            "only one-dof path joints and mimic joints are driven by variables"
                        )
                    }
                    Drive::Locked(value) => mk_link(
                        joint.child,
                        parent_segment,
                        pose_seg_parent * joint.origin * joint_motion(joint, value),
                    ),
                };
                links[joint.child.0] = Some(entry);
                stack.push(joint.child);
            }
        }
        debug_assert!(variables.iter().all(|v| v.segment != usize::MAX));
        let (fk_segments, fk_links) = fk_tables(&segments, &links, &carried);
        Ok(Chain {
            source: self.source.clone(),
            base: base_id,
            tip: tip_id,
            link_names: self.links.iter().map(|l| l.name.clone()).collect(),
            segments,
            variables,
            links,
            carried,
            path,
            fk_segments,
            fk_links,
            locked: applied,
        })
    }

    /// The chain from `base` to `tip` at a full named joint state (as ROS publishes it):
    /// names of chain joints give `q` (missing ones are 0), the names of joints the chain
    /// can lock (see [`Robot::chain_with_locked`]) lock them at the given value, and the
    /// rest (mimic followers, joints above the base) are not needed and are passed over.
    /// Returns the chain and `q`.
    ///
    /// # Errors
    /// As [`Robot::chain`]; a name the URDF does not have is [`Error::UnknownJoint`], a
    /// NaN value [`Error::Input`].
    pub fn chain_at(
        &self,
        base: &str,
        tip: &str,
        state: &[(String, f64)],
    ) -> Result<(Chain, Vec<f64>)> {
        let chain = self.build_chain(base, tip, state, Unlockable::Skip)?;
        let mut q = vec![0.0; chain.nq()];
        for (name, value) in state {
            if let Some(k) = chain.variables.iter().position(|v| &v.name == name) {
                q[k] = *value;
            }
        }
        Ok((chain, q))
    }
}

/// The forward pass's tables: per segment its fixed pose split for the pass (translation,
/// rotation, the axis term of the joint's motion), and per carried link how its pose
/// follows (a segment's own frame, an offset in a segment, or fixed in the base).
fn fk_tables(
    segments: &[Segment],
    links: &[Option<ChainLink>],
    carried: &[LinkId],
) -> (Vec<FkSegment>, Vec<FkLink>) {
    let fk_segments = segments
        .iter()
        .map(|seg| {
            let r = *seg.pose_parent_joint.rotation.quaternion();
            let a = seg.axis.into_inner();
            let axis_term = match seg.motion {
                Motion::Revolute => r * Quaternion::from_imag(a),
                Motion::Prismatic => Quaternion::from_imag(seg.pose_parent_joint.rotation * a),
            };
            FkSegment {
                translation: seg.pose_parent_joint.translation.vector,
                rotation: r,
                axis_term,
            }
        })
        .collect();
    let fk_links = carried
        .iter()
        .map(|&lid: &LinkId| {
            let link = links[lid.0]
                .as_ref()
                .expect("carried links are on the chain");
            // Exact comparison on purpose: a segment's own child link gets exactly
            // `Isometry3::identity()` in `build_chain`; anything else takes the general
            // product.
            let identity = link.pose_segment_link == Isometry3::identity();
            match link.segment {
                Some(s) if identity => FkLink::Segment(lid, s),
                Some(s) => FkLink::Offset(lid, s, link.pose_segment_link),
                None => FkLink::Fixed(lid, link.pose_segment_link),
            }
        })
        .collect();
    (fk_segments, fk_links)
}

/// A copy of the chain to share: so that the models built on a chain (dynamics, control,
/// contact) take `impl Into<Arc<Chain>>` and a caller holding a `&Chain` still passes it.
/// Pass an `Arc<Chain>` (`Arc::clone`) instead to share one chain without copying it.
///
/// ```
/// use std::sync::Arc;
/// use kinematics::{Chain, LoadOptions, Robot};
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
/// let chain = robot.chain("base_link", "link3").unwrap();
/// let copy: Arc<Chain> = (&chain).into();
/// assert_eq!(copy.joint_names(), chain.joint_names());
/// ```
impl From<&Chain> for std::sync::Arc<Chain> {
    fn from(chain: &Chain) -> Self {
        std::sync::Arc::new(chain.clone())
    }
}

impl Chain {
    /// Number of chain variables (the length of `q`).
    pub fn nq(&self) -> usize {
        self.variables.len()
    }

    /// Number of velocity variables; equal to [`Chain::nq`] (every chain joint has one).
    pub fn nv(&self) -> usize {
        self.variables.len()
    }

    /// The chain variables, base → tip.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The joints off the path this chain locked, with their values [rad or m], in the
    /// order they were given: every entry of [`Robot::chain_with_locked`]'s `locked`, and
    /// of [`Robot::chain_at`]'s state the entries it could lock (not the chain's own
    /// joints, mimic followers or joints above the base, which it passes over). Joints
    /// off the path not listed are locked at 0. Handing this list to
    /// [`Robot::chain_with_locked`] rebuilds the same chain.
    pub fn locked(&self) -> &[(String, f64)] {
        &self.locked
    }

    /// Names of the chain variables, base → tip.
    pub fn joint_names(&self) -> Vec<&str> {
        self.variables.iter().map(|v| v.name.as_str()).collect()
    }

    /// The moving segments in topological order (`parent < index`).
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The base link.
    pub fn base(&self) -> LinkId {
        self.base
    }

    /// The tip link.
    pub fn tip(&self) -> LinkId {
        self.tip
    }

    /// Name of a link of the robot the chain was made from.
    pub fn link_name(&self, link: LinkId) -> &str {
        &self.link_names[link.0]
    }

    /// The source file of the robot.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Links on the path base → tip.
    pub fn path(&self) -> &[LinkId] {
        &self.path
    }

    /// Every link the chain carries (below the base), parents first.
    pub fn carried_links(&self) -> &[LinkId] {
        &self.carried
    }

    /// The chain's view of a link.
    ///
    /// # Errors
    /// [`Error::LinkNotOnChain`] for a link not below the base.
    pub fn link(&self, link: LinkId) -> Result<&ChainLink> {
        self.links
            .get(link.0)
            .and_then(Option::as_ref)
            .ok_or_else(|| Error::LinkNotOnChain {
                link: self
                    .link_names
                    .get(link.0)
                    .cloned()
                    .unwrap_or_else(|| format!("#{}", link.0)),
                base: self.link_names[self.base.0].clone(),
                tip: self.link_names[self.tip.0].clone(),
            })
    }

    /// The link with this name, if the chain carries it.
    ///
    /// # Errors
    /// [`Error::UnknownLink`] or [`Error::LinkNotOnChain`].
    pub fn link_id(&self, name: &str) -> Result<LinkId> {
        let id = self
            .link_names
            .iter()
            .position(|n| n == name)
            .map(LinkId)
            .ok_or_else(|| Error::UnknownLink {
                file: self.source.clone(),
                name: name.to_owned(),
            })?;
        self.link(id)?;
        Ok(id)
    }

    /// Whether segment `ancestor` moves segment `segment` (a segment moves itself).
    pub fn segment_supports(&self, ancestor: usize, segment: usize) -> bool {
        let mut cur = Some(segment);
        while let Some(s) = cur {
            if s == ancestor {
                return true;
            }
            if s < ancestor {
                return false; // parents have smaller indices
            }
            cur = self.segments[s].parent;
        }
        false
    }

    /// Whether segment `segment` moves link `link`.
    ///
    /// # Errors
    /// [`Error::LinkNotOnChain`].
    pub fn moves_link(&self, segment: usize, link: LinkId) -> Result<bool> {
        Ok(self
            .link(link)?
            .segment
            .is_some_and(|s| self.segment_supports(segment, s)))
    }

    /// Checks that `q` has the chain's length and finite entries.
    ///
    /// # Errors
    /// [`Error::Input`] naming `what`.
    pub fn check_vector(&self, what: &'static str, q: &[f64]) -> Result<()> {
        Ok(numeric::check_vector(what, q, self.nq())?)
    }
}
