//! The dynamics model of a chain: its segment tree with the inertia each segment carries.

use kinematics::{Chain, Inertial, LinkPoint, Motion};
use nalgebra::{DVector, Isometry3, Vector3};

use crate::error::Result;
use crate::spatial::{RigidInertia, Transform};

/// One moving segment as the algorithms see it.
#[derive(Debug, Clone)]
pub struct SegmentModel {
    /// The joint name.
    pub name: String,
    /// Parent segment (`None`: the fixed base).
    pub parent: Option<usize>,
    /// The joint frame at zero position in the parent segment's frame.
    pub pose_parent_joint: Transform,
    /// Unit joint axis in the joint frame.
    pub axis: Vector3<f64>,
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
}

/// Rigid-body model of a [`Chain`]: built once with [`Model::new`], never changed by an
/// algorithm. A segment's body is the sum of the inertials of the links it carries, moved
/// into the segment frame; links rigid with the base carry no dynamics.
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) chain: Chain,
    pub(crate) segments: Vec<SegmentModel>,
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

fn inertial_in_segment(pose_segment_link: &Isometry3<f64>, i: &Inertial) -> RigidInertia {
    let x = isometry_to_transform(pose_segment_link);
    RigidInertia::from_com(i.mass, &i.com, &i.inertia).to_parent(&x)
}

impl Model {
    /// The model of `chain`: segment inertias and per-variable URDF damping.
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
    pub fn new(chain: &Chain) -> Self {
        let mut segments: Vec<SegmentModel> = chain
            .segments()
            .iter()
            .map(|s| SegmentModel {
                name: s.name.clone(),
                parent: s.parent,
                pose_parent_joint: isometry_to_transform(&s.pose_parent_joint),
                axis: s.axis.into_inner(),
                motion: s.motion,
                variable: s.variable,
                multiplier: s.multiplier,
                offset: s.offset,
                inertia: RigidInertia::zero(),
            })
            .collect();
        for &lid in chain.carried_links() {
            let Ok(link) = chain.link(lid) else { continue };
            if let (Some(s), Some(i)) = (link.segment, link.inertial.as_ref()) {
                let body = inertial_in_segment(&link.pose_segment_link, i);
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
        let mut model = Model {
            chain: chain.clone(),
            segments,
            damping,
            one_segment_per_variable,
            inertia_scale: 0.0,
        };
        model.update_scale();
        model
    }

    fn update_scale(&mut self) {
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
            let b = inertial_in_segment(&link.pose_segment_link, &shifted);
            self.segments[s].inertia = self.segments[s].inertia.add(&b);
            self.update_scale();
        }
        Ok(())
    }

    /// The chain the model was built from.
    pub fn chain(&self) -> &Chain {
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
    /// [`crate::aba`] runs the articulated-body algorithm; otherwise CRBA and Cholesky.
    pub fn one_segment_per_variable(&self) -> bool {
        self.one_segment_per_variable
    }

    /// Total mass of the moving bodies [kg].
    pub fn moving_mass(&self) -> f64 {
        self.segments.iter().map(|s| s.inertia.mass).sum()
    }
}
