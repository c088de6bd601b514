//! [`StaticsData`]: the scratch of the statics, and the [`Evaluation`] it holds.

use nalgebra::{DMatrix, DVector, Matrix6xX};

use contact::ContactData;
use control::ControlData;

use crate::model::StaticsModel;

/// The force balance at one configuration ([`crate::evaluate()`]).
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// The configuration [rad or m].
    pub q: DVector<f64>,
    /// The net generalised force on the chain at rest, `r(q)` [N m or N]: the
    /// controller's `-K_j (q - q_d)` (plus its gravity compensation), the object's
    /// `-E^T K_o e`, the wrenches' `Σ J_p^T w`, gravity's `Σ m J_c^T g` and the contact's
    /// `Σ -f J_w^T n`. Zero at an equilibrium. With a potential V, `r = -∇V`.
    pub force: DVector<f64>,
    /// `S = -∂r/∂q` (m × m) [N m/rad]: the Hessian of V when there is one (symmetric),
    /// else the Jacobian of the force balance. Empty unless asked for.
    pub stiffness: DMatrix<f64>,
    /// The potential energy `V(q)` relative to `q_d` \[J\], when the system has one
    /// (`K_j` held and symmetric, no constant moments).
    pub potential: Option<f64>,
    /// The sum of the terms' largest entries `Σ_terms |r_term|_∞` [N m]: the scale the
    /// residual is judged against.
    pub scale: f64,
    /// The `K_j` used [N m/rad] (held, or re-solved at `q`).
    pub joint_stiffness: DMatrix<f64>,
    /// Whether `stiffness` holds central differences (the derivative of a re-solved
    /// `K_j`, a penetrating contact's stiffness): then it is good to about 1e-6 of its
    /// largest entry, not to round-off.
    pub differenced: bool,
}

/// The statics' mutable state for one [`StaticsModel`]: kinematics data, the
/// controller's data (its selection history follows the iterates, as along a
/// trajectory), a second controller data for the finite differences of a re-solved
/// `K_j`, the contact's data, Jacobian and Hessian buffers, the held `K_j`, and the last
/// [`Evaluation`].
#[derive(Debug, Clone)]
pub struct StaticsData {
    pub(crate) kin: kinematics::Data,
    pub(crate) control: ControlData,
    pub(crate) probe: ControlData,
    pub(crate) contact: Option<ContactData>,
    pub(crate) jac: Matrix6xX<f64>,
    pub(crate) hess: Vec<Matrix6xX<f64>>,
    /// `K_j(q_d)`, once solved (held gains).
    pub(crate) held: Option<DMatrix<f64>>,
    pub(crate) evaluation: Evaluation,
    /// Evaluations made since [`StaticsData::new`].
    pub(crate) evaluations: usize,
}

impl StaticsData {
    /// Data for `model`.
    pub fn new(model: &StaticsModel) -> Self {
        let m = model.control.dof();
        let control = ControlData::new(&model.control);
        StaticsData {
            kin: kinematics::Data::new(model.control.chain()),
            probe: control.clone(),
            control,
            contact: model.contact.as_ref().map(ContactData::new),
            jac: Matrix6xX::zeros(m),
            hess: vec![Matrix6xX::zeros(m); m],
            held: None,
            evaluation: Evaluation {
                q: DVector::zeros(m),
                force: DVector::zeros(m),
                stiffness: DMatrix::zeros(0, 0),
                potential: None,
                scale: 0.0,
                joint_stiffness: DMatrix::zeros(m, m),
                differenced: false,
            },
            evaluations: 0,
        }
    }

    /// The last evaluation.
    pub fn evaluation(&self) -> &Evaluation {
        &self.evaluation
    }

    /// The contact's data at the last evaluation (`None` without contact).
    pub fn contact(&self) -> Option<&ContactData> {
        self.contact.as_ref()
    }

    /// The number of evaluations made so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations
    }
}
