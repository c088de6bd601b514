//! Forward kinematics of a chain.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use crate::chain::{Chain, FkLink, Motion};
use crate::data::{Data, Poses};
use crate::error::Result;

/// Forward kinematics: the pose of every segment and every carried link in the chain's
/// base frame at joint positions `q` (length [`Chain::nq`], [rad or m]).
///
/// `pose_base_segment = pose_base_parent * pose_parent_joint * motion(q_joint)`, with
/// `q_joint = multiplier * q[variable] + offset`; `pose_base_link = pose_base_segment *
/// pose_segment_link`. Writes into `data`, allocates nothing, and returns the poses that
/// [`crate::jacobian()`] needs.
///
/// # Errors
/// [`crate::Error::Dimension`] if `q` has the wrong length,
/// [`crate::Error::NonFiniteInput`] for a NaN or infinite entry,
/// [`crate::Error::Dimension`] (`what: "data"`) if `data` was made for another chain.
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
    for (s, (seg, c)) in chain.segments.iter().zip(&chain.fk_segments).enumerate() {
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
        poses.segment_q[s] = value;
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
