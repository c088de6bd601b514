//! [`Controller`]: a model, its data and the desired configuration in one value, for a
//! loop of your own or for [`simulation::Simulation`].

use nalgebra::DVector;

use kinematics::Poses;
use simulation::{ControlError, ControlLaw};

use crate::data::{Command, ControlData};
use crate::error::{Error, Result};
use crate::model::ControlModel;
use crate::step::{apply_at, step, step_at};

/// The controller of eq. (32) with everything it needs: its [`ControlModel`], its
/// [`ControlData`] and the desired joint positions `q_d`. As a [`ControlLaw`] it is sampled
/// by the simulator at the start of every step (a full [`step`]: selection and re-solve,
/// unless the gains are held) and applies eq. (32) at every integrator stage with the
/// gains of that sample.
#[derive(Debug, Clone)]
pub struct Controller {
    model: ControlModel,
    data: ControlData,
    q_d: DVector<f64>,
    hold_gains: bool,
    started: bool,
}

impl Controller {
    /// A controller of `model` holding the joints at `q_d` [rad or m].
    ///
    /// # Errors
    /// [`Error::Dimension`] / [`Error::NonFinite`] for `q_d`.
    pub fn new(model: ControlModel, q_d: &[f64]) -> Result<Self> {
        let m = model.dof();
        if q_d.len() != m {
            return Err(Error::Dimension {
                what: "q_d",
                expected: m,
                got: q_d.len(),
            });
        }
        if let Some(index) = q_d.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite { what: "q_d", index });
        }
        let data = ControlData::new(&model);
        Ok(Controller {
            model,
            data,
            q_d: DVector::from_column_slice(q_d),
            hold_gains: false,
            started: false,
        })
    }

    /// Keeps the gains (and the obstacle points) of the first sample instead of
    /// re-solving at every one (a scenario's `resolve = false`).
    pub fn with_held_gains(mut self, hold: bool) -> Self {
        self.hold_gains = hold;
        self
    }

    /// One tick ([`step`]) at `q`, `qdot`, toward this controller's `q_d`.
    ///
    /// # Errors
    /// As [`step`].
    pub fn step(&mut self, q: &[f64], qdot: &[f64]) -> Result<&Command> {
        self.started = true;
        step(&self.model, &mut self.data, q, qdot, self.q_d.as_slice())
    }

    /// The model.
    pub fn model(&self) -> &ControlModel {
        &self.model
    }

    /// The data (the last command, the distances).
    pub fn data(&self) -> &ControlData {
        &self.data
    }

    /// The data, to move obstacles ([`ControlData::set_obstacle_pose`]) or switch the
    /// per-tick evaluation on.
    pub fn data_mut(&mut self) -> &mut ControlData {
        &mut self.data
    }

    /// The desired joint positions.
    pub fn desired(&self) -> &DVector<f64> {
        &self.q_d
    }
}

impl ControlLaw for Controller {
    fn sample(&mut self, _t: f64, q: &[f64], v: &[f64]) -> std::result::Result<(), ControlError> {
        if !(self.hold_gains && self.started) {
            self.step(q, v)?;
        }
        Ok(())
    }

    /// The tick on the simulator's forward pass ([`step_at`]): no forward pass of its own.
    fn sample_at(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
    ) -> std::result::Result<(), ControlError> {
        if !(self.hold_gains && self.started) {
            self.started = true;
            step_at(
                &self.model,
                &mut self.data,
                poses,
                q,
                v,
                self.q_d.as_slice(),
            )?;
        }
        Ok(())
    }

    fn torque(
        &mut self,
        _t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        tau: &mut [f64],
    ) -> std::result::Result<(), ControlError> {
        apply_at(
            &self.model,
            &mut self.data,
            poses,
            q,
            v,
            self.q_d.as_slice(),
        )?;
        for (t, c) in tau.iter_mut().zip(self.data.command.tau.iter()) {
            *t += c;
        }
        Ok(())
    }
}
