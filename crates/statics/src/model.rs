//! [`StaticsModel`]: what acts on the closed chain at rest, built once.

use nalgebra::{DVector, Vector3};

use contact::ContactModel;
use control::ControlModel;
use dynamics::{ExternalForce, Model};
use kinematics::LinkPoint;
use simulation::{Object, System, TrackedPoint};

use crate::error::Result;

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

/// Everything that acts on the closed chain at rest (the scenario's setup, without time):
/// the controller of eq. (32) (its model, holding the joints at `q_d`, with `K_j` held or
/// re-solved: [`Gains`], and its gravity compensation), the closed chain itself
/// ([`simulation::System`], as the simulation has it, its rest poses taken at `q_d`: the
/// task object's nonlinear spring at the contact, constant wrenches at link points (their
/// start times do not matter at rest), a gravity field on the links' masses (and the
/// object's), the points whose displacements the equilibrium reports), and the
/// unilateral contact with obstacles ([`contact::ContactModel`]). Damping plays no part
/// at rest.
///
/// Built by [`StaticsModel::new`] and the `with_*` methods; never changed by
/// [`crate::equilibrium()`].
#[derive(Debug, Clone)]
pub struct StaticsModel {
    pub(crate) control: ControlModel,
    pub(crate) q_d: DVector<f64>,
    pub(crate) gains: Gains,
    /// The object, the wrenches, gravity and the reported points, at rest at `q_d`.
    pub(crate) system: System,
    /// Every moving body: its centre of mass and mass \[kg\].
    pub(crate) bodies: Vec<(LinkPoint, f64)>,
    pub(crate) contact: Option<ContactModel>,
}

impl StaticsModel {
    /// The statics of `control` holding the joints at `q_d` [rad or m], with `K_j`
    /// [`Gains::Held`], no object, loads, gravity, contact or reported points.
    ///
    /// # Errors
    /// [`crate::Error::Input`] for `q_d`.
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
            system: System::new(
                Model::new(std::sync::Arc::clone(control.shared_chain())),
                control.space(),
            ),
            bodies,
            contact: None,
            control,
        })
    }

    /// With `K_j` held or re-solved.
    pub fn with_gains(mut self, gains: Gains) -> Self {
        self.gains = gains;
        self
    }

    /// Takes the closed chain's rest poses at `q_d` again (after a change).
    fn at_rest(mut self) -> Result<Self> {
        self.system.set_rest_at(self.q_d.as_slice())?;
        Ok(self)
    }

    /// With the task object; its rest pose is the contact frame at `q_d`, and its mass
    /// (if any) joins the bodies gravity acts on.
    ///
    /// # Errors
    /// [`crate::Error::System`] if its task space is not the controller's or the chain does not
    /// carry its link.
    pub fn with_object(self, object: Object) -> Result<Self> {
        let contact = object.contact;
        let body = object.mass.filter(|b| b.mass > 0.0);
        let mut model = self;
        model.system = model.system.with_object(object)?;
        let mut model = model.at_rest()?;
        if let Some(body) = body
            && model.control.chain().link(contact.link)?.segment.is_some()
        {
            model.bodies.push((
                LinkPoint::new(contact.link, contact.offset + body.com),
                body.mass,
            ));
        }
        Ok(model)
    }

    /// With a constant wrench (its `start` does not matter at rest).
    ///
    /// # Errors
    /// [`crate::Error::System`] for a value of the wrong size or not finite, or a link the chain
    /// does not carry.
    pub fn with_force(mut self, force: &ExternalForce) -> Result<Self> {
        self.system = self.system.with_force(force.clone())?;
        self.at_rest()
    }

    /// With gravity [m/s², base frame] acting on every moving body (the controller
    /// compensates it only if its model says so).
    ///
    /// # Errors
    /// [`crate::Error::System`] for a value not finite.
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Result<Self> {
        self.system = self.system.with_gravity(gravity)?;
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
    /// [`crate::Error::System`] for a link the chain does not carry.
    pub fn with_point(mut self, point: TrackedPoint) -> Result<Self> {
        self.system = self.system.with_tracked(point)?;
        self.at_rest()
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
        self.system.tracked()
    }

    /// The closed chain (object, wrenches, gravity, reported points) at rest at `q_d`.
    pub fn system(&self) -> &System {
        &self.system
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
                .system
                .wrenches()
                .iter()
                .all(|w| w.fixed_rows::<3>(3).iter().all(|x| *x == 0.0))
    }
}

pub(crate) fn check_q(q: &[f64], m: usize) -> Result<()> {
    Ok(numeric::check_vector("q", q, m)?)
}
