//! Reusable scratch and results of the dynamics algorithms, sized once from a model.

use kinematics::{Motion, Poses};
use nalgebra::{DMatrix, DVector, Vector3};

use crate::model::{Model, SegmentModel};
use crate::spatial::{BaseInertia, BlockInertia, Spatial, Transform};
use crate::trig::sin_cos;

/// Scratch and results for one [`Model`]: made once with [`Data::new`], reused by every
/// algorithm call without allocating. Outputs are read through the algorithms' return
/// values or the accessors below.
#[derive(Debug, Clone)]
pub struct Data {
    /// Pose of each segment frame in its parent segment's frame (after the joint motion).
    pub(crate) x: Vec<Transform>,
    /// Pose of each segment frame in the base frame.
    pub(crate) pose: Vec<Transform>,
    /// Spatial velocity of each segment, in its frame.
    pub(crate) v: Vec<Spatial>,
    /// Spatial acceleration (ABA: velocity-product bias `c`).
    pub(crate) a: Vec<Spatial>,
    /// Spatial force (ABA: bias force `pA`).
    pub(crate) f: Vec<Spatial>,
    /// Composite rigid-body inertias (CRBA; each body's own in ABA), in the base frame.
    pub(crate) composite: Vec<BaseInertia>,
    /// Articulated-body inertias (ABA).
    pub(crate) articulated: Vec<BlockInertia>,
    /// The motion subspace `S` of each segment in the base frame (CRBA, ABA).
    pub(crate) s: Vec<Spatial>,
    /// `U = IA S` (ABA).
    pub(crate) u: Vec<Spatial>,
    /// `1 / D` (ABA).
    pub(crate) d_inv: Vec<f64>,
    /// `u = tau - S^T pA` (ABA).
    pub(crate) u_scalar: Vec<f64>,
    /// Per segment `[sin q, cos q, q]` of its joint position (CRBA in local frames).
    pub(crate) joint: Vec<[f64; 3]>,
    /// Joint torques per variable (RNEA output) [N m or N].
    pub(crate) tau: DVector<f64>,
    /// Joint-space mass matrix (CRBA output).
    pub(crate) mass: DMatrix<f64>,
    /// Cholesky factor scratch.
    pub(crate) chol: DMatrix<f64>,
    /// Joint accelerations (ABA output) [rad/s^2 or m/s^2].
    pub(crate) ddq: DVector<f64>,
}

impl Data {
    /// Data sized for `model`.
    pub fn new(model: &Model) -> Self {
        let ns = model.segments.len();
        let nv = model.nv();
        Data {
            x: vec![Transform::identity(); ns],
            pose: vec![Transform::identity(); ns],
            v: vec![Spatial::zero(); ns],
            a: vec![Spatial::zero(); ns],
            f: vec![Spatial::zero(); ns],
            composite: vec![BaseInertia::zero(); ns],
            articulated: vec![BlockInertia::zero(); ns],
            s: vec![Spatial::zero(); ns],
            u: vec![Spatial::zero(); ns],
            d_inv: vec![0.0; ns],
            u_scalar: vec![0.0; ns],
            joint: vec![[0.0, 1.0, 0.0]; ns],
            tau: DVector::zeros(nv),
            mass: DMatrix::zeros(nv, nv),
            chol: DMatrix::zeros(nv, nv),
            ddq: DVector::zeros(nv),
        }
    }

    /// The torques of the last [`crate::rnea()`] (or `bias`, `gravity_torque`) call.
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }

    /// The mass matrix of the last [`crate::crba()`] call.
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// The accelerations of the last [`crate::aba()`] call.
    pub fn ddq(&self) -> &DVector<f64> {
        &self.ddq
    }

    pub(crate) fn check(&self, model: &Model) {
        debug_assert_eq!(
            self.x.len(),
            model.segments.len(),
            "dynamics::Data was made for another model"
        );
    }
}

/// The motion subspace `S` of a segment in its frame (axis z): `[0; z]` revolute,
/// `[z; 0]` prismatic.
#[inline]
pub(crate) fn subspace(seg: &SegmentModel) -> Spatial {
    match seg.motion {
        Motion::Revolute => Spatial::new(Vector3::zeros(), Vector3::z()),
        Motion::Prismatic => Spatial::new(Vector3::z(), Vector3::zeros()),
    }
}

/// `S · f`: the z component of the moment or of the force.
#[inline]
pub(crate) fn project(seg: &SegmentModel, f: &Spatial) -> f64 {
    match seg.motion {
        Motion::Revolute => f.ang.z,
        Motion::Prismatic => f.lin.z,
    }
}

/// The pose of segment `seg` in its parent frame at joint position `value` (with
/// `(sin, cos)` of it for a revolute joint): `X_parent_joint * Rz(value)` or `* Tz(value)`.
#[inline]
pub(crate) fn joint_transform(seg: &SegmentModel, value: f64, (s, c): (f64, f64)) -> Transform {
    let pj = &seg.pose_parent_joint;
    match seg.motion {
        Motion::Revolute => {
            let (c0, c1) = (pj.rot.column(0), pj.rot.column(1));
            let mut rot = pj.rot;
            rot.set_column(0, &(c0 * c + c1 * s));
            rot.set_column(1, &(c1 * c - c0 * s));
            Transform {
                rot,
                trans: pj.trans,
            }
        }
        Motion::Prismatic => Transform {
            rot: pj.rot,
            trans: pj.trans + pj.rot.column(2) * value,
        },
    }
}

/// Where the joints are: the positions `q`, or the forward pass [`kinematics::fk()`] made at
/// them (whose sines and cosines the dynamics reuse: one forward pass serves both).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Configuration<'a> {
    /// Joint positions [rad or m] (checked by the caller).
    Q(&'a [f64]),
    /// Poses of the model's chain (checked by the caller to have its segments).
    Poses(&'a Poses),
}

/// Checks that `poses` were computed for a chain with `model`'s segments.
pub(crate) fn check_poses(model: &Model, poses: &Poses) -> crate::Result<()> {
    if poses.segment_count() == model.segments.len() {
        Ok(())
    } else {
        Err(crate::Error::Input(numeric::InputError::Dimension {
            what: "poses (segments)",
            expected: model.segments.len(),
            got: poses.segment_count(),
        }))
    }
}

/// Segment `i`'s joint position [rad or m] and, for a revolute joint, its sine and cosine
/// by `sin_cos` (`(0, 1)` for a prismatic joint, whose transform does not read them).
#[inline]
pub(crate) fn joint_position(
    seg: &SegmentModel,
    i: usize,
    config: Configuration<'_>,
    sin_cos: impl Fn(f64) -> (f64, f64),
) -> (f64, (f64, f64)) {
    match config {
        Configuration::Q(q) => {
            let value = seg.multiplier * q[seg.variable] + seg.offset;
            let sc = match seg.motion {
                Motion::Revolute => sin_cos(value),
                Motion::Prismatic => (0.0, 1.0),
            };
            (value, sc)
        }
        Configuration::Poses(p) => (p.segment_position(i), p.segment_sin_cos(i)),
    }
}

/// Fills `data.x` (each segment's pose in its parent's frame).
pub(crate) fn compute_transforms(model: &Model, data: &mut Data, config: Configuration<'_>) {
    compute_transforms_with(model, data, config, f64::sin_cos);
}

/// [`compute_transforms`] with the joints' sines and cosines from `sin_cos`.
pub(crate) fn compute_transforms_with(
    model: &Model,
    data: &mut Data,
    config: Configuration<'_>,
    sin_cos: impl Fn(f64) -> (f64, f64) + Copy,
) {
    for (i, seg) in model.segments.iter().enumerate() {
        let (value, sc) = joint_position(seg, i, config, sin_cos);
        data.x[i] = joint_transform(seg, value, sc);
    }
}

/// Fills `data.x` and `data.pose` (base-frame poses).
pub(crate) fn compute_poses(model: &Model, data: &mut Data, config: Configuration<'_>) {
    compute_transforms(model, data, config);
    compose_poses(model, data);
}

/// `data.pose` from `data.x`: each segment's pose in the base frame, its parent's composed
/// with its own.
fn compose_poses(model: &Model, data: &mut Data) {
    for (i, seg) in model.segments.iter().enumerate() {
        let x = &data.x[i];
        data.pose[i] = match seg.parent {
            // The turn alone (`pose_parent_joint.rot` the identity): only the first two
            // columns of the parent's rotation mix.
            Some(p) if seg.turns_about_z => {
                let parent = &data.pose[p];
                let (p0, p1) = (parent.rot.column(0), parent.rot.column(1));
                let mut rot = parent.rot;
                rot.set_column(0, &(p0 * x.rot[(0, 0)] + p1 * x.rot[(1, 0)]));
                rot.set_column(1, &(p0 * x.rot[(0, 1)] + p1 * x.rot[(1, 1)]));
                Transform {
                    rot,
                    trans: parent.trans + parent.rot * x.trans,
                }
            }
            Some(p) => data.pose[p].compose(x),
            None => *x,
        };
    }
}

/// The forward pass of CRBA and ABA in the base frame: each segment's base-frame pose
/// (`data.pose`), its body's inertia about the base origin in base axes
/// (`data.composite`) and its motion subspace there (`data.s`).
///
/// Three loops, so that only the pose composition is a chain of dependent steps: the
/// joint transforms (each with its own `sin_cos`) and the bodies are independent from
/// segment to segment and overlap in the processor.
pub(crate) fn base_bodies(model: &Model, data: &mut Data, config: Configuration<'_>) {
    compute_transforms_with(model, data, config, sin_cos);
    compose_poses(model, data);
    for (i, seg) in model.segments.iter().enumerate() {
        let pose = &data.pose[i];
        // Moved to the base origin about the centre of mass (cheaper than the general
        // shift), c the base-frame centre of mass.
        let c = pose.rot * seg.com + pose.trans;
        data.composite[i] = BaseInertia::of_body(seg.inertia.mass, &c, &pose.rot, &seg.inertia_com);
        // S in base coordinates at the base origin: revolute [o × a; a], prismatic [a; 0].
        let a: Vector3<f64> = pose.rot.column(2).into_owned();
        data.s[i] = match seg.motion {
            Motion::Revolute => Spatial::new(pose.trans.cross(&a), a),
            Motion::Prismatic => Spatial::new(a, Vector3::zeros()),
        };
    }
}
