//! Geometric Jacobians of points on links.

use nalgebra::{Matrix6xX, Point3, Rotation3, Vector3, Vector6};

use crate::chain::{Chain, Motion};
use crate::data::{Data, LinkPoint, Poses};
use crate::error::{Error, Result};

/// Reference point and basis of a Jacobian (rows `[linear; angular]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Frame {
    /// Velocity of the point, in the base frame's axes (Pinocchio's
    /// `LOCAL_WORLD_ALIGNED`).
    LocalWorldAligned,
    /// Velocity of the point, in the link frame's axes (`LOCAL`).
    Local,
    /// Velocity of the point, in the axes of a frame with this orientation relative to
    /// the base (`blockdiag(R^T, R^T) J`): a virtual end-point's or the task frame.
    Oriented(Rotation3<f64>),
    /// Spatial velocity at the base origin, base axes (`WORLD`): the linear rows are the
    /// velocity of the body point momentarily at the origin.
    World,
}

/// The contribution of one segment's unit motion to the twist of the world point `p`
/// (`x_j` of METHOD.md section 2): revolute `[a × (p − o); a]`, prismatic `[a; 0]`, with
/// `a` the joint axis and `o` the joint origin in the base frame. Mimic multipliers are
/// not applied.
///
/// # Panics
/// If `segment` is not below [`Chain::segments`]`().len()` (an index, not user input),
/// or `poses` come from another chain.
pub fn segment_twist(
    chain: &Chain,
    poses: &Poses,
    segment: usize,
    p: &Point3<f64>,
) -> Vector6<f64> {
    let pose = poses.segment(segment);
    let seg = &chain.segments[segment];
    let a = poses.axis(chain, segment);
    match seg.motion {
        Motion::Revolute => {
            let v = a.cross(&(p.coords - pose.translation.vector));
            Vector6::new(v.x, v.y, v.z, a.x, a.y, a.z)
        }
        Motion::Prismatic => Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0),
    }
}

/// The geometric Jacobian (6 × nq, rows `[linear; angular]`) of a point on a link of
/// the chain, in the given frame. Column k is the twist of the point per unit
/// `qdot[k]`; columns of joints that do not move the link (distal ones, or those on
/// other branches) are zero; a mimic joint adds `multiplier ×` its twist to its leader's
/// column.
///
/// Needs the [`Poses`] from [`crate::fk()`] at the same `q`.
///
/// # Errors
/// [`Error::LinkNotOnChain`] if the chain does not carry the point's link,
/// [`Error::Input`] if `poses` come from another chain.
///
/// # Examples
/// ```
/// use kinematics::{fk, jacobian, Data, Frame, LinkPoint, LoadOptions, Robot};
/// use nalgebra::Vector3;
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
/// let chain = robot.chain("base_link", "link3").unwrap();
/// let mut data = Data::new(&chain);
/// let poses = fk(&chain, &mut data, &[0.0, 0.0, 0.0]).unwrap();
/// let tip = LinkPoint::new(chain.tip(), Vector3::new(0.2, 0.0, 0.0));
/// let j = jacobian(&chain, poses, &tip, Frame::LocalWorldAligned).unwrap();
/// // Joint 1 turns the stretched arm (total length 0.75 m) about z: the tip moves in +y.
/// assert!((j[(1, 0)] - 0.75).abs() < 1e-12);
/// assert!((j[(5, 0)] - 1.0).abs() < 1e-12);
/// ```
pub fn jacobian(
    chain: &Chain,
    poses: &Poses,
    point: &LinkPoint,
    frame: Frame,
) -> Result<Matrix6xX<f64>> {
    let mut out = Matrix6xX::zeros(chain.nq());
    jacobian_into(chain, poses, point, frame, &mut out)?;
    Ok(out)
}

/// [`jacobian`] into a caller-owned 6 × nq matrix, without allocating.
///
/// # Errors
/// [`Error::LinkNotOnChain`], or [`Error::Input`] if `out` does not have nq columns
/// or `poses` come from another chain.
pub fn jacobian_into(
    chain: &Chain,
    poses: &Poses,
    point: &LinkPoint,
    frame: Frame,
    out: &mut Matrix6xX<f64>,
) -> Result<()> {
    if out.ncols() != chain.nq() {
        return Err(Error::Input(numeric::InputError::Dimension {
            what: "jacobian output columns",
            expected: chain.nq(),
            got: out.ncols(),
        }));
    }
    poses.check(chain, "poses")?;
    let link = chain.link(point.link)?;
    out.fill(0.0);
    let p = poses.point(point);
    let reference = match frame {
        Frame::World => Point3::origin(),
        _ => p,
    };
    // Column-major 6 × nq: column k is the slice [6k, 6k + 6). Each supporting segment
    // adds multiplier × its twist (`segment_twist`, written out to skip the 6-vector).
    let columns = out.as_mut_slice();
    let mut cur = link.segment;
    while let Some(s) = cur {
        let seg = &chain.segments[s];
        let pose = &poses.segments[s];
        let a = poses.axis(chain, s);
        let m = seg.multiplier;
        let col = &mut columns[6 * seg.variable..6 * seg.variable + 6];
        match seg.motion {
            Motion::Revolute => {
                let v = a.cross(&(reference.coords - pose.translation.vector));
                for (c, x) in col.iter_mut().zip([v.x, v.y, v.z, a.x, a.y, a.z]) {
                    *c += m * x;
                }
            }
            Motion::Prismatic => {
                for (c, x) in col.iter_mut().zip([a.x, a.y, a.z]) {
                    *c += m * x;
                }
            }
        }
        cur = seg.parent;
    }
    let rotation = match frame {
        Frame::LocalWorldAligned | Frame::World => return Ok(()),
        Frame::Local => poses.link(point.link).rotation.to_rotation_matrix(),
        Frame::Oriented(r) => r,
    };
    let rt = rotation.matrix().transpose();
    for mut col in out.column_iter_mut() {
        let lin: Vector3<f64> = rt * col.fixed_rows::<3>(0);
        let ang: Vector3<f64> = rt * col.fixed_rows::<3>(3);
        col.fixed_rows_mut::<3>(0).copy_from(&lin);
        col.fixed_rows_mut::<3>(3).copy_from(&ang);
    }
    Ok(())
}

/// The Jacobian of `point` at `q` from the forward pass on the point's support only
/// ([`crate::fk_link`]), as Pinocchio's `computeFrameJacobian`: [`jacobian_into`] without
/// placing the links the point does not need. Allocates nothing; `data`'s other poses are
/// left as they were.
///
/// # Errors
/// As [`crate::fk()`] for `q` and `data`, and as [`jacobian_into`].
pub fn frame_jacobian_into(
    chain: &Chain,
    data: &mut Data,
    q: &[f64],
    point: &LinkPoint,
    frame: Frame,
    out: &mut Matrix6xX<f64>,
) -> Result<()> {
    crate::fk::fk_link(chain, data, q, point.link)?;
    jacobian_into(chain, data.poses(), point, frame, out)
}
