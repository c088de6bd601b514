//! Forward kinematics of a chain.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use crate::chain::{Chain, FkLink, Motion};
use crate::data::{Data, Poses};
use crate::error::Result;
use crate::model::LinkId;

/// Forward kinematics: the pose of every segment and every carried link in the chain's
/// base frame at joint positions `q` (length [`Chain::nq`], [rad or m]).
///
/// `pose_base_segment = pose_base_parent * pose_parent_joint * motion(q_joint)`, with
/// `q_joint = multiplier * q[variable] + offset`; `pose_base_link = pose_base_segment *
/// pose_segment_link`. Writes into `data`, allocates nothing, and returns the poses that
/// [`crate::jacobian()`] needs.
///
/// # Errors
/// [`crate::Error::Input`] if `q` has the wrong length,
/// [`crate::Error::Input`] for a NaN or infinite entry,
/// [`crate::Error::Input`] (`what: "data"`) if `data` was made for another chain.
///
/// # Examples
/// ```
/// use kinematics::{fk, Data, LoadOptions, Robot};
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
/// let chain = robot.chain("base_link", "link3").unwrap();
/// let mut data = Data::new(&chain);
/// let poses = fk(&chain, &mut data, &[0.0, 0.0, 0.0]).unwrap();
/// // Stretched out along x: link3's frame sits at the sum of the first two lengths.
/// let tip = poses.link(chain.tip()).translation.vector;
/// assert!((tip.x - 0.55).abs() < 1e-12 && tip.y.abs() < 1e-12);
/// ```
pub fn fk<'d>(chain: &Chain, data: &'d mut Data, q: &[f64]) -> Result<&'d Poses> {
    chain.check_vector("q", q)?;
    data.check(chain)?;
    let poses = &mut data.poses;
    for s in 0..chain.segments.len() {
        place_segment(chain, poses, q, s);
    }
    for link in &chain.fk_links {
        match *link {
            FkLink::Segment(lid, s) => poses.links[lid.0] = poses.segments[s],
            FkLink::Offset(lid, s, pose) => poses.links[lid.0] = poses.segments[s] * pose,
            FkLink::Fixed(lid, pose) => poses.links[lid.0] = pose,
        }
    }
    Ok(&data.poses)
}

/// Forward kinematics of what places `link` only: the segments that support it (base →
/// link) and the link, as Pinocchio's `computeFrameJacobian` runs the forward pass on the
/// frame's support. The same numbers as [`fk()`] for those; the other segments' and
/// links' poses in `data` are left as they were. Allocates nothing. Returns the link's
/// pose in the base frame.
///
/// A chain with branches (fingers, a camera mount) carries links a point's Jacobian does
/// not need: on the Panda 13 links and 9 segments against the 8 and 7 up to the hand.
///
/// # Errors
/// As [`fk()`], and [`crate::Error::LinkNotOnChain`] if the chain does not carry `link`.
pub fn fk_link<'d>(
    chain: &Chain,
    data: &'d mut Data,
    q: &[f64],
    link: LinkId,
) -> Result<&'d Isometry3<f64>> {
    chain.check_vector("q", q)?;
    data.check(chain)?;
    let placed = chain.link(link)?;
    // The support, link → base, then placed base → link.
    data.support.clear();
    let mut cur = placed.segment;
    while let Some(s) = cur {
        data.support.push(s);
        cur = chain.segments[s].parent;
    }
    let poses = &mut data.poses;
    for &s in data.support.iter().rev() {
        place_segment(chain, poses, q, s);
    }
    // Exactly as fk's `FkLink` cases (a segment's own child link is a copy).
    poses.links[link.0] = match placed.segment {
        Some(s) if placed.pose_segment_link == Isometry3::identity() => poses.segments[s],
        Some(s) => poses.segments[s] * placed.pose_segment_link,
        None => placed.pose_segment_link,
    };
    Ok(&data.poses.links[link.0])
}

/// Writes segment `s`'s pose (its parent's must be placed), joint position, `(sin, cos)`
/// and (for [`Data::with_axes`]) axis in the base frame into `poses`.
#[inline]
fn place_segment(chain: &Chain, poses: &mut Poses, q: &[f64], s: usize) {
    let (seg, c) = (&chain.segments[s], &chain.fk_segments[s]);
    let value = seg.multiplier * q[seg.variable] + seg.offset;
    // pose_parent_segment from the precomputed constants (see `FkSegment`).
    let (rotation, translation) = match seg.motion {
        Motion::Revolute => {
            let (sin, cos) = (0.5 * value).sin_cos();
            // The full angle's, for the dynamics (double-angle formulas).
            poses.segment_sin_cos[s] = (2.0 * sin * cos, (cos - sin) * (cos + sin));
            (c.rotation * cos + c.axis_term * sin, c.translation)
        }
        Motion::Prismatic => (c.rotation, c.translation + c.axis_term.imag() * value),
    };
    let rotation = UnitQuaternion::new_unchecked(rotation);
    poses.segments[s] = match seg.parent {
        Some(p) => {
            let parent = &poses.segments[p];
            Isometry3::from_parts(
                Translation3::from(parent.translation.vector + parent.rotation * translation),
                parent.rotation * rotation,
            )
        }
        None => Isometry3::from_parts(Translation3::from(translation), rotation),
    };
    if let Some(axis) = poses.axes.get_mut(s) {
        *axis = poses.segments[s].rotation * seg.axis.into_inner();
    }
    poses.segment_q[s] = value;
}
