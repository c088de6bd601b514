//! Reusable state for the kinematics algorithms, sized once from a chain.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::chain::Chain;
use crate::error::{Error, Result};
use crate::model::LinkId;

/// A point fixed on a link: model data, not a loose vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkPoint {
    /// The link.
    pub link: LinkId,
    /// The point in the link's frame \[m\].
    pub offset: Vector3<f64>,
}

impl LinkPoint {
    /// A point on `link` at `offset` in its frame \[m\].
    pub fn new(link: LinkId, offset: Vector3<f64>) -> Self {
        LinkPoint { link, offset }
    }
}

/// Poses of every segment and carried link in the chain's base frame, as written by
/// [`crate::fk()`]. Algorithms that need forward kinematics take `&Poses`.
#[derive(Debug, Clone)]
pub struct Poses {
    /// `pose_base_segment` after the joint's motion, per segment.
    pub(crate) segments: Vec<Isometry3<f64>>,
    /// `pose_base_link` per robot link (identity for links the chain does not carry).
    pub(crate) links: Vec<Isometry3<f64>>,
    /// Joint positions of each segment [rad or m].
    pub(crate) segment_q: Vec<f64>,
    /// `(sin, cos)` of each segment's joint position (revolute; `(0, 1)` for prismatic).
    pub(crate) segment_sin_cos: Vec<(f64, f64)>,
    /// Each segment's joint axis in the base frame, `R_base_segment a` (unit), when the
    /// data was made by [`Data::with_axes`] (empty otherwise): computed once per forward
    /// pass for the Jacobians, which each read every axis of their support.
    pub(crate) axes: Vec<Vector3<f64>>,
}

impl Poses {
    /// `pose_base_segment`: frame of segment `s` (its joint frame, after the motion).
    pub fn segment(&self, s: usize) -> &Isometry3<f64> {
        &self.segments[s]
    }

    /// `pose_base_link`: the link's frame in the base frame.
    pub fn link(&self, link: LinkId) -> &Isometry3<f64> {
        &self.links[link.0]
    }

    /// Segment `s`'s joint axis in the base frame, `R_base_segment a` (unit): stored by
    /// the forward pass of a [`Data::with_axes`], else computed here.
    #[inline]
    pub(crate) fn axis(&self, chain: &Chain, s: usize) -> Vector3<f64> {
        self.axes
            .get(s)
            .copied()
            .unwrap_or_else(|| self.segments[s].rotation * chain.segments[s].axis.into_inner())
    }

    /// A link point in the base frame \[m\].
    pub fn point(&self, point: &LinkPoint) -> Point3<f64> {
        self.links[point.link.0] * Point3::from(point.offset)
    }

    /// Checks that the poses were sized for a chain of this shape (same segments, same
    /// robot links), so a mix-up of chains is an error instead of an index panic.
    pub(crate) fn check(&self, chain: &Chain, what: &'static str) -> Result<()> {
        let (expected, got) = if self.segments.len() != chain.segments.len() {
            (chain.segments.len(), self.segments.len())
        } else {
            (chain.links.len(), self.links.len())
        };
        if expected == got {
            Ok(())
        } else {
            Err(Error::Input(numeric::InputError::Dimension {
                what,
                expected,
                got,
            }))
        }
    }

    /// Joint position of segment `s` [rad or m] (mimic relations applied).
    pub fn segment_position(&self, s: usize) -> f64 {
        self.segment_q[s]
    }

    /// `(sin θ, cos θ)` of segment `s`'s joint angle θ (revolute joints; `(0, 1)` for a
    /// prismatic one): the forward pass computes them anyway, and the dynamics reuse them
    /// instead of a second pass.
    pub fn segment_sin_cos(&self, s: usize) -> (f64, f64) {
        self.segment_sin_cos[s]
    }

    /// Number of segments the poses hold.
    pub fn segment_count(&self) -> usize {
        self.segments.len()
    }
}

/// Scratch and results of the kinematics algorithms for one chain: made once with
/// [`Data::new`], reused for every call without allocating.
#[derive(Debug, Clone)]
pub struct Data {
    pub(crate) poses: Poses,
    /// Scratch of [`crate::fk::fk_link`]: a link's supporting segments (capacity: all).
    pub(crate) support: Vec<usize>,
}

impl Data {
    /// Data sized for `chain`.
    pub fn new(chain: &Chain) -> Self {
        Data {
            poses: Poses {
                segments: vec![Isometry3::identity(); chain.segments.len()],
                links: vec![Isometry3::identity(); chain.links.len()],
                segment_q: vec![0.0; chain.segments.len()],
                segment_sin_cos: vec![(0.0, 1.0); chain.segments.len()],
                axes: Vec::new(),
            },
            support: Vec::with_capacity(chain.segments.len()),
        }
    }

    /// Data sized for `chain` whose forward passes also store each joint's axis in the
    /// base frame, which [`crate::jacobian_into`] (and the twists and Hessians) then read
    /// instead of rotating each axis per call: for a caller that takes several Jacobians
    /// of one pass (a control tick's virtual arms, a simulation stage's forces). The same
    /// expression either way, so the same numbers to the bit; a forward pass costs
    /// about 45 more instructions per segment, and each Jacobian as many fewer.
    pub fn with_axes(chain: &Chain) -> Self {
        let mut data = Self::new(chain);
        data.poses.axes = chain.segments.iter().map(|s| s.axis.into_inner()).collect();
        data
    }

    /// Checks that the data was made for a chain of this shape.
    pub(crate) fn check(&self, chain: &Chain) -> Result<()> {
        self.poses.check(chain, "data")
    }

    /// The poses of the last [`crate::fk()`] call.
    pub fn poses(&self) -> &Poses {
        &self.poses
    }
}
