//! [`Contact`]: the contact as a force on the simulated arm ([`simulation::JointForce`]).

use geometry::Distances;
use kinematics::Poses;
use simulation::{ControlError, JointForce};

use crate::contact::{compute, compute_near, potential};
use crate::data::ContactData;
use crate::model::ContactModel;

/// A [`ContactModel`] with its [`ContactData`], for [`simulation::Simulation::with_joint_force`]:
/// at every integrator stage it adds the contact forces of [`crate::compute`] (the
/// forward pass shared with the simulator; at the state a step starts from, the
/// simulator's narrow phase too when it has the obstacles: [`crate::compute_near`]),
/// reports `Σ ½ k p²` as its energy, and records
/// two trace columns per obstacle: `force_<obstacle>`, the sum of the normal forces of the
/// links on it \[N\], and `pen_<obstacle>`, the deepest penetration \[m\].
#[derive(Debug, Clone)]
pub struct Contact {
    model: ContactModel,
    data: ContactData,
}

impl Contact {
    /// The contact of `model`.
    pub fn new(model: ContactModel) -> Self {
        let data = ContactData::new(&model);
        Contact { model, data }
    }

    /// The model.
    pub fn model(&self) -> &ContactModel {
        &self.model
    }

    /// The data (the last evaluation, the broad phase's counts).
    pub fn data(&self) -> &ContactData {
        &self.data
    }

    /// One evaluation at a state: with the simulator's narrow phase when it has one
    /// ([`compute_near`]), else with the contact's own broad phase and query ([`compute`]).
    fn evaluate(
        &mut self,
        poses: &Poses,
        distances: Option<&Distances>,
        q: &[f64],
        v: Option<&[f64]>,
        tau: Option<&mut [f64]>,
    ) -> Result<(), ControlError> {
        match distances {
            Some(d) => compute_near(&self.model, &mut self.data, poses, d, q, v, tau)?,
            None => compute(&self.model, &mut self.data, poses, q, v, tau)?,
        };
        Ok(())
    }

    /// The trace columns of the last evaluation: per obstacle, the links' normal forces'
    /// sum and the deepest penetration.
    fn channels_into(&self, out: &mut [f64]) {
        out.fill(0.0);
        for p in self.data.pairs() {
            out[2 * p.obstacle] += p.force;
            out[2 * p.obstacle + 1] = out[2 * p.obstacle + 1].max(p.penetration);
        }
    }
}

impl JointForce for Contact {
    fn add_torque(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        self.evaluate(poses, None, q, Some(v), Some(tau))
    }

    fn add_torque_near(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        distances: &Distances,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        self.evaluate(poses, Some(distances), q, Some(v), Some(tau))
    }

    fn potential(&mut self, q: &[f64], poses: &Poses) -> Result<f64, ControlError> {
        self.evaluate(poses, None, q, None, None)?;
        Ok(potential(&self.model, &self.data))
    }

    fn channels(&self) -> Vec<String> {
        let scene = &self.model.scene;
        (0..scene.obstacle_count())
            .flat_map(|o| {
                let name = scene.obstacle_name(o);
                [format!("force_{name}"), format!("pen_{name}")]
            })
            .collect()
    }

    fn record(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        out: &mut [f64],
    ) -> Result<(), ControlError> {
        self.evaluate(poses, None, q, Some(v), None)?;
        self.channels_into(out);
        Ok(())
    }

    fn record_near(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        distances: &Distances,
        out: &mut [f64],
    ) -> Result<(), ControlError> {
        self.evaluate(poses, Some(distances), q, Some(v), None)?;
        self.channels_into(out);
        Ok(())
    }
}
