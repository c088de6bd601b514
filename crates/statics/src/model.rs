//! [`StaticsModel`]: what acts on the closed chain at rest, built once.

use nalgebra::{DVector, Isometry3, Point3, Translation3, Vector3, Vector6};

use contact::ContactModel;
use control::ControlModel;
use dynamics::ExternalForce;
use kinematics::{Data, LinkPoint, Poses, fk};
use simulation::{Object, TrackedPoint};

use crate::error::{Error, Result};

/// How the controller's joint stiffness `K_j` behaves while the chain moves to its
/// equilibrium (the scenario's `[simulation] resolve`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gains {
    /// `K_j` solved once, at the desired configuration `q_d`, and held: the controller
    /// is a linear joint spring, and the whole system has a potential.
    Held,
    /// `K_j(q)` re-solved at every configuration, as the controller does at every tick:
    /// the torque `-K_j(q) (q - q_d)` is not the gradient of any potential (its
    /// Jacobian `K_j + (∂K_j/∂q) (q - q_d)` is not symmetric), so the statics solve the
    /// force balance `tau(q) = 0` instead of minimising.
    Resolved,
}

/// A constant wrench at a link point, in the base frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Load {
    pub point: LinkPoint,
    /// `[f; m]` \[N, N m\].
    pub wrench: Vector6<f64>,
    /// The point at `q_d`, base frame \[m\] (the force's potential is measured from it).
    pub rest: Point3<f64>,
}

/// Everything that acts on the closed chain at rest (the scenario's setup, without time):
/// the controller of eq. (32) (its model, holding the joints at `q_d`, with `K_j` held or
/// re-solved: [`Gains`], and its gravity compensation), the task object's nonlinear
/// spring at the contact ([`simulation::Object`], rest pose the contact frame at `q_d`),
/// constant wrenches at link points (their start times do not matter at rest), a gravity
/// field on the links' masses (and the object's), the unilateral contact with obstacles
/// ([`contact::ContactModel`]), and the points whose displacements the equilibrium
/// reports (from their poses at `q_d`). Damping plays no part at rest.
///
/// Built by [`StaticsModel::new`] and the `with_*` methods; never changed by
/// [`crate::equilibrium()`].
#[derive(Debug, Clone)]
pub struct StaticsModel {
    pub(crate) control: ControlModel,
    pub(crate) q_d: DVector<f64>,
    pub(crate) gains: Gains,
    pub(crate) object: Option<Object>,
    pub(crate) object_rest: Isometry3<f64>,
    pub(crate) loads: Vec<Load>,
    /// The field acting on the bodies [m/s², base frame] (zero without gravity).
    pub(crate) gravity: Vector3<f64>,
    /// Every moving body: its centre of mass and mass \[kg\].
    pub(crate) bodies: Vec<(LinkPoint, f64)>,
    pub(crate) contact: Option<ContactModel>,
    pub(crate) points: Vec<TrackedPoint>,
    pub(crate) point_rest: Vec<Isometry3<f64>>,
}

/// A frame at a link point with the link's orientation, in the base frame.
pub(crate) fn frame_pose(poses: &Poses, point: &LinkPoint) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(poses.point(point).coords),
        poses.link(point.link).rotation,
    )
}

impl StaticsModel {
    /// The statics of `control` holding the joints at `q_d` [rad or m], with `K_j`
    /// [`Gains::Held`], no object, loads, gravity, contact or reported points.
    ///
    /// # Errors
    /// [`Error::Dimension`] / [`Error::NonFinite`] for `q_d`.
    pub fn new(control: ControlModel, q_d: &[f64]) -> Result<Self> {
        let chain = control.chain();
        check_q(q_d, chain.nq())?;
        let bodies = chain
            .carried_links()
            .iter()
            .filter_map(|&id| {
                let link = chain.link(id).ok()?;
                let inertial = link.inertial.as_ref()?;
                (link.segment.is_some() && inertial.mass > 0.0)
                    .then(|| (LinkPoint::new(id, inertial.com), inertial.mass))
            })
            .collect();
        Ok(StaticsModel {
            q_d: DVector::from_column_slice(q_d),
            gains: Gains::Held,
            object: None,
            object_rest: Isometry3::identity(),
            loads: Vec::new(),
            gravity: Vector3::zeros(),
            bodies,
            contact: None,
            points: Vec::new(),
            point_rest: Vec::new(),
            control,
        })
    }

    /// With `K_j` held or re-solved.
    pub fn with_gains(mut self, gains: Gains) -> Self {
        self.gains = gains;
        self
    }

    /// With the task object; its rest pose is the contact frame at `q_d`, and its mass
    /// (if any) joins the bodies gravity acts on.
    ///
    /// # Errors
    /// [`Error::Invalid`] if its task space is not the controller's; kinematics errors
    /// for a link the chain does not carry.
    pub fn with_object(mut self, object: Object) -> Result<Self> {
        if object.space != self.control.space() {
            return Err(Error::Invalid {
                what: "object task space",
                reason: format!(
                    "the object is {} but the controller is {}",
                    object.space.name(),
                    self.control.space().name()
                ),
            });
        }
        let chain = self.control.chain();
        let mut kin = Data::new(chain);
        let poses = fk(chain, &mut kin, self.q_d.as_slice())?;
        chain.link(object.contact.link)?;
        self.object_rest = frame_pose(poses, &object.contact);
        if let Some(body) = &object.mass
            && body.mass > 0.0
            && chain.link(object.contact.link)?.segment.is_some()
        {
            self.bodies.push((
                LinkPoint::new(object.contact.link, object.contact.offset + body.com),
                body.mass,
            ));
        }
        self.object = Some(object);
        Ok(self)
    }

    /// With a constant wrench (its `start` does not matter at rest).
    ///
    /// # Errors
    /// [`Error::Dimension`] / [`Error::NonFinite`] for its value; kinematics errors for a
    /// link the chain does not carry.
    pub fn with_force(mut self, force: &ExternalForce) -> Result<Self> {
        let space = self.control.space();
        if force.value.len() != space.dim() {
            return Err(Error::Dimension {
                what: "external force value",
                expected: space.dim(),
                got: force.value.len(),
            });
        }
        if let Some(index) = force.value.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                what: "external force value",
                index,
            });
        }
        let chain = self.control.chain();
        chain.link(force.point.link)?;
        let mut kin = Data::new(chain);
        let rest = fk(chain, &mut kin, self.q_d.as_slice())?.point(&force.point);
        self.loads.push(Load {
            point: force.point,
            wrench: force.base_wrench(space),
            rest,
        });
        Ok(self)
    }

    /// With gravity [m/s², base frame] acting on every moving body (the controller
    /// compensates it only if its model says so).
    ///
    /// # Errors
    /// [`Error::NonFinite`].
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Result<Self> {
        if let Some(index) = gravity.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                what: "gravity",
                index,
            });
        }
        self.gravity = gravity;
        Ok(self)
    }

    /// With the unilateral contact with obstacles (built for the controller's chain;
    /// its damping plays no part at rest).
    pub fn with_contact(mut self, contact: ContactModel) -> Self {
        self.contact = Some(contact);
        self
    }

    /// Reports this point's displacement from its pose at `q_d`, in its frame.
    ///
    /// # Errors
    /// Kinematics errors for a link the chain does not carry.
    pub fn with_point(mut self, point: TrackedPoint) -> Result<Self> {
        let chain = self.control.chain();
        chain.link(point.point.link)?;
        let mut kin = Data::new(chain);
        let poses = fk(chain, &mut kin, self.q_d.as_slice())?;
        self.point_rest.push(frame_pose(poses, &point.point));
        self.points.push(point);
        Ok(self)
    }

    /// The controller's model.
    pub fn control(&self) -> &ControlModel {
        &self.control
    }

    /// `q_d` [rad or m].
    pub fn desired(&self) -> &DVector<f64> {
        &self.q_d
    }

    /// Held or re-solved gains.
    pub fn gains(&self) -> Gains {
        self.gains
    }

    /// The reported points.
    pub fn points(&self) -> &[TrackedPoint] {
        &self.points
    }

    /// Whether the loads have a potential: with `K_j` held, every constant wrench a pure
    /// force (a constant moment on a body that turns about several axes does work that
    /// depends on the path). The controller's `K_j` must then also be symmetric, which
    /// [`crate::evaluate()`] checks.
    pub(crate) fn conservative_loads(&self) -> bool {
        // An exact zero test on purpose: a moment the user wrote as 0 stays exactly 0
        // through `base_wrench`'s rotation, and any other moment is non-conservative.
        self.gains == Gains::Held
            && self
                .loads
                .iter()
                .all(|l| l.wrench.fixed_rows::<3>(3).iter().all(|x| *x == 0.0))
    }
}

pub(crate) fn check_q(q: &[f64], m: usize) -> Result<()> {
    if q.len() != m {
        return Err(Error::Dimension {
            what: "q",
            expected: m,
            got: q.len(),
        });
    }
    match q.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(Error::NonFinite { what: "q", index }),
        None => Ok(()),
    }
}
