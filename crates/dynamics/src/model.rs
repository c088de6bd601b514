//! The dynamics model of a chain: its segment tree with the inertia each segment carries.

use std::sync::Arc;

use kinematics::{Chain, Inertial, LinkPoint, Motion};
use nalgebra::{DVector, Isometry3, Matrix3, Rotation3, Unit, Vector3};

use crate::error::Result;
use crate::spatial::{RigidInertia, Transform};

/// One moving segment as the algorithms see it.
///
/// Its frame is the URDF joint frame turned (about its origin) so that the joint axis is
/// the frame's z axis: joint motions are then rotations about, or translations along, z,
/// which the algorithms exploit (as Pinocchio does for its axis-aligned joint types).
#[derive(Debug, Clone)]
pub struct SegmentModel {
    /// The joint name.
    pub name: String,
    /// Parent segment (`None`: the fixed base).
    pub parent: Option<usize>,
    /// The segment frame at zero joint position in the parent segment's frame. A rotation
    /// within 1e-14 of a signed permutation (quarter turns) is stored as that permutation,
    /// exactly.
    pub pose_parent_joint: Transform,
    /// `R_joint_segment`: the turn from the URDF joint frame to the segment frame
    /// (maps z to the URDF axis).
    pub align: Matrix3<f64>,
    /// Revolute or prismatic.
    pub motion: Motion,
    /// The chain variable that drives it.
    pub variable: usize,
    /// `q_joint = multiplier * q[variable] + offset`.
    pub multiplier: f64,
    /// See `multiplier` [rad or m].
    pub offset: f64,
    /// The inertia of everything riding on this segment, about the segment (joint) frame
    /// origin, in its axes.
    pub inertia: RigidInertia,
    /// Centre of mass of `inertia` \[m\] (zero without mass).
    pub(crate) com: Vector3<f64>,
    /// Rotational inertia of `inertia` about its centre of mass [kg m^2].
    pub(crate) inertia_com: Matrix3<f64>,
    /// A revolute segment whose zero pose has the parent's axes (`pose_parent_joint.rot`
    /// exactly the identity): its rotation in the parent is the turn `R_z(q)` alone, so
    /// composing its base-frame pose mixes only two columns of the parent's rotation
    /// (`data::compose_poses`).
    pub(crate) turns_about_z: bool,
    /// `pose_parent_joint.rot` as the signed permutation it is, when it is one (every
    /// joint of the sample arms: axes along the frames' axes, rpy in quarter turns).
    pub(crate) axes: Option<SignedPermutation>,
}

/// A rotation whose entries are 0 and ±1: column `j` is `sign[j]` times the unit
/// vector along axis `row[j]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SignedPermutation {
    pub(crate) row: [usize; 3],
    pub(crate) sign: [f64; 3],
}

impl SignedPermutation {
    /// Entries of a rotation within this of 0 or ±1 (dimensionless) are taken as exactly
    /// 0 or ±1: 1e-14, about 45 ulps of 1, the size of the rounding differences between two
    /// f64 implementations of the same kinematics (this crate and Pinocchio agree to
    /// 3.9e-15 on the corpus). So the frame is turned by at most about 1e-14 rad, and the
    /// model stays the file's to rounding. The axis alignment's quarter turns come out of
    /// `cos(π/2)` as 6e-17, and `rpy` printed to 14 digits (`1.5707963267949` in
    /// ur5.urdf) is 3.4e-15 off: both are taken. An angle printed to 11 digits
    /// (`1.57079632679` in pybullet's `kuka_iiwa/model.urdf`, 4.9e-12 off) is not: that
    /// turn is the file's, and such a robot takes CRBA's base-frame pass.
    const TOL: f64 = 1e-14;

    /// `r` as a signed permutation, if each column has one entry within [`Self::TOL`] of
    /// ±1 and the others within it of 0, on distinct rows.
    fn of(r: &Matrix3<f64>) -> Option<Self> {
        let mut row = [0usize; 3];
        let mut sign = [0.0; 3];
        for j in 0..3 {
            let col = r.column(j);
            let k = col.iamax();
            let others_zero = (0..3).all(|i| i == k || col[i].abs() <= Self::TOL);
            if !others_zero || (col[k].abs() - 1.0).abs() > Self::TOL {
                return None;
            }
            row[j] = k;
            sign[j] = col[k].signum();
        }
        let distinct = row[0] != row[1] && row[0] != row[2] && row[1] != row[2];
        distinct.then_some(SignedPermutation { row, sign })
    }

    /// The matrix, exactly.
    fn matrix(&self) -> Matrix3<f64> {
        let mut m = Matrix3::zeros();
        for j in 0..3 {
            m[(self.row[j], j)] = self.sign[j];
        }
        m
    }
}

/// Rigid-body model of a [`Chain`]: built once with [`Model::new`], never changed by an
/// algorithm. A segment's body is the sum of the inertials of the links it carries, moved
/// into the segment frame; links rigid with the base carry no dynamics.
#[derive(Debug, Clone)]
pub struct Model {
    /// Shared with the other models of a run (control, contact): never copied.
    pub(crate) chain: Arc<Chain>,
    pub(crate) segments: Vec<SegmentModel>,
    /// `segments[i].parent`, compact for the O(n²) CRBA walk.
    pub(crate) parents: Vec<Option<usize>>,
    /// `segments[i].variable`, compact.
    pub(crate) variables: Vec<usize>,
    /// `segments[i].multiplier`, compact.
    pub(crate) multipliers: Vec<f64>,
    /// When segment i drives variable i alone (no mimic) and every subtree occupies a
    /// contiguous index range (a preorder numbering, as a serial chain has): one past the
    /// last segment of the subtree rooted at each segment.
    pub(crate) subtree_end: Option<Vec<usize>>,
    /// CRBA runs in the segments' own frames ([`crate::crba`]): `subtree_end` is known,
    /// every joint frame's rotation is a [`SignedPermutation`], and `nv` is at most
    /// `crba::LOCAL_MAX`.
    pub(crate) crba_local: bool,
    pub(crate) damping: DVector<f64>,
    /// Every variable drives exactly one segment (no mimic joints): ABA applies.
    pub(crate) one_segment_per_variable: bool,
    /// Sum of masses and inertia traces over segments: the scale of pivot tolerances.
    pub(crate) inertia_scale: f64,
}

fn isometry_to_transform(iso: &Isometry3<f64>) -> Transform {
    Transform {
        rot: *iso.rotation.to_rotation_matrix().matrix(),
        trans: iso.translation.vector,
    }
}

/// A rotation taking z to `axis` (unit).
fn align_z_to(axis: &Vector3<f64>) -> Matrix3<f64> {
    match Rotation3::rotation_between(&Vector3::z(), axis) {
        Some(r) => *r.matrix(),
        // Antiparallel: half a turn about x.
        None => {
            *Rotation3::from_axis_angle(&Unit::new_unchecked(Vector3::x()), std::f64::consts::PI)
                .matrix()
        }
    }
}

/// A link's inertial in the segment frame, given the link's pose in the URDF joint frame
/// and the segment frame's turn `align` from it.
fn inertial_in_segment(
    align: &Matrix3<f64>,
    pose_joint_link: &Isometry3<f64>,
    i: &Inertial,
) -> RigidInertia {
    let x = isometry_to_transform(pose_joint_link);
    let x = Transform {
        rot: align.tr_mul(&x.rot),
        trans: align.tr_mul(&x.trans),
    };
    RigidInertia::from_com(i.mass, &i.com, &i.inertia).to_parent(&x)
}

/// The subtree ranges `[i, end_i)` if the numbering is a preorder. Every segment lying
/// inside its parent's range (of the subtree's size) suffices: by induction it then lies
/// in every ancestor's, and a range of size n holding n descendants holds nothing else.
fn preorder_subtree_ends(segments: &[SegmentModel]) -> Option<Vec<usize>> {
    let n = segments.len();
    let mut size = vec![1usize; n];
    for i in (0..n).rev() {
        if let Some(p) = segments[i].parent {
            size[p] += size[i];
        }
    }
    let inside = segments
        .iter()
        .enumerate()
        .all(|(k, s)| s.parent.is_none_or(|p| p < k && k < p + size[p]));
    inside.then(|| (0..n).map(|i| i + size[i]).collect())
}

impl Model {
    /// The model of `chain`: segment inertias and per-variable URDF damping. `chain` is a
    /// `&Chain` (copied) or an `Arc<Chain>` to share with the other models of a run.
    ///
    /// # Examples
    /// ```
    /// use kinematics::{LoadOptions, Robot};
    /// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
    /// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
    /// let model = dynamics::Model::new(&robot.chain("base_link", "link3").unwrap());
    /// assert_eq!(model.nv(), 3);
    /// // link1 .. link3 weigh 1, 0.8 and 0.5 kg (robots/README.md).
    /// assert!((model.moving_mass() - 2.3).abs() < 1e-12);
    /// ```
    pub fn new(chain: impl Into<Arc<Chain>>) -> Self {
        Self::of_shared(chain.into())
    }

    fn of_shared(chain: Arc<Chain>) -> Self {
        let mut segments: Vec<SegmentModel> = chain
            .segments()
            .iter()
            .map(|s| {
                let align = align_z_to(&s.axis.into_inner());
                let x = isometry_to_transform(&s.pose_parent_joint);
                // The parent's segment frame is turned by its own `align`: fixed below.
                SegmentModel {
                    name: s.name.clone(),
                    parent: s.parent,
                    pose_parent_joint: Transform {
                        rot: x.rot * align,
                        trans: x.trans,
                    },
                    align,
                    motion: s.motion,
                    variable: s.variable,
                    multiplier: s.multiplier,
                    offset: s.offset,
                    inertia: RigidInertia::zero(),
                    com: Vector3::zeros(),
                    inertia_com: Matrix3::zeros(),
                    turns_about_z: false,
                    axes: None,
                }
            })
            .collect();
        for i in 0..segments.len() {
            if let Some(p) = segments[i].parent {
                let ap = segments[p].align;
                let x = &mut segments[i].pose_parent_joint;
                x.rot = ap.tr_mul(&x.rot);
                x.trans = ap.tr_mul(&x.trans);
            }
        }
        for seg in &mut segments {
            seg.axes = SignedPermutation::of(&seg.pose_parent_joint.rot);
            if let Some(axes) = &seg.axes {
                seg.pose_parent_joint.rot = axes.matrix();
            }
            seg.turns_about_z = matches!(seg.motion, Motion::Revolute)
                && seg.pose_parent_joint.rot == Matrix3::identity();
        }
        for &lid in chain.carried_links() {
            let Ok(link) = chain.link(lid) else { continue };
            if let (Some(s), Some(i)) = (link.segment, link.inertial.as_ref()) {
                let body = inertial_in_segment(&segments[s].align, &link.pose_segment_link, i);
                segments[s].inertia = segments[s].inertia.add(&body);
            }
        }
        let damping =
            DVector::from_iterator(chain.nv(), chain.variables().iter().map(|v| v.damping));
        let one_segment_per_variable = segments.len() == chain.nv()
            && chain
                .variables()
                .iter()
                .enumerate()
                .all(|(k, v)| segments[v.segment].variable == k);
        // As many segments as variables means no mimic segments, so every multiplier is
        // the own joint's 1.
        let identity = segments.len() == chain.nv()
            && segments.iter().enumerate().all(|(i, s)| s.variable == i);
        let subtree_end = preorder_subtree_ends(&segments).filter(|_| identity);
        let crba_local = subtree_end.is_some()
            && segments.len() <= crate::crba::LOCAL_MAX
            && segments.iter().all(|s| s.axes.is_some());
        let mut model = Model {
            chain,
            crba_local,
            subtree_end,
            parents: segments.iter().map(|s| s.parent).collect(),
            variables: segments.iter().map(|s| s.variable).collect(),
            multipliers: segments.iter().map(|s| s.multiplier).collect(),
            segments,
            damping,
            one_segment_per_variable,
            inertia_scale: 0.0,
        };
        model.update_scale();
        model
    }

    fn update_scale(&mut self) {
        for seg in &mut self.segments {
            let i = &seg.inertia;
            // Below this mass [kg] the centre of mass is undefined; the body is then
            // treated as a pure rotational inertia at the origin.
            const MIN_MASS: f64 = 1e-300;
            if i.mass > MIN_MASS {
                let c = i.h / i.mass;
                seg.com = c;
                seg.inertia_com =
                    i.rot - (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * i.mass;
            } else {
                seg.com = Vector3::zeros();
                seg.inertia_com = i.rot;
            }
        }
        self.inertia_scale = self
            .segments
            .iter()
            .map(|s| s.inertia.mass + s.inertia.rot.trace())
            .sum();
    }

    /// Adds a rigid body (mass, centre of mass and inertia in the link frame of
    /// `point.link`, centre of mass given relative to `point`) to the segment carrying the
    /// link: a payload or the paper's object mass at the contact point. A body on a link
    /// rigid with the base changes nothing.
    ///
    /// # Errors
    /// [`crate::Error::Kinematics`] if the chain does not carry the link.
    pub fn add_body(&mut self, point: &LinkPoint, body: &Inertial) -> Result<()> {
        let link = self.chain.link(point.link)?;
        if let Some(s) = link.segment {
            let shifted = Inertial {
                com: body.com + point.offset,
                ..*body
            };
            let b = inertial_in_segment(&self.segments[s].align, &link.pose_segment_link, &shifted);
            self.segments[s].inertia = self.segments[s].inertia.add(&b);
            self.update_scale();
        }
        Ok(())
    }

    /// The chain the model was built from.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The chain, shared (to build the other models of a run on it without a copy).
    pub fn shared_chain(&self) -> &Arc<Chain> {
        &self.chain
    }

    /// Number of velocity variables (the length of `v`, `a` and `tau`).
    pub fn nv(&self) -> usize {
        self.damping.len()
    }

    /// Number of configuration variables (the length of `q`; equal to [`Model::nv`]).
    pub fn nq(&self) -> usize {
        self.damping.len()
    }

    /// The segments, parents first.
    pub fn segments(&self) -> &[SegmentModel] {
        &self.segments
    }

    /// URDF viscous damping per variable [N m s/rad or N s/m]. The algorithms do not apply
    /// it (as in Pinocchio); the simulation adds `-damping * v` to the joint torques.
    pub fn damping(&self) -> &DVector<f64> {
        &self.damping
    }

    /// Whether every variable drives exactly one segment (no mimic joints), in which case
    /// [`crate::aba()`] runs the articulated-body algorithm; otherwise CRBA and Cholesky.
    pub fn one_segment_per_variable(&self) -> bool {
        self.one_segment_per_variable
    }

    /// Total mass of the moving bodies \[kg\].
    pub fn moving_mass(&self) -> f64 {
        self.segments.iter().map(|s| s.inertia.mass).sum()
    }
}
