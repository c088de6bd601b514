//! [`Controller`]: a model, its data and the desired configuration in one value, for a
//! loop of your own or for [`simulation::Simulation`].

use std::sync::{Arc, Mutex};

use nalgebra::DVector;

use kinematics::Poses;
use simulation::{ControlError, ControlLaw};

use crate::data::{Command, ControlData};
use crate::error::Result;
use crate::model::ControlModel;
use crate::step::{apply_at, step, step_at, step_near};

/// What a [`Controller`] saw of its commands over a run (its samples as a simulator's
/// law): for `summary.json` (its `command`, serialised as it is with the `serde`
/// feature) and for tests of a real robot's limits.
#[derive(Debug, Clone, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CommandStats {
    /// Samples taken.
    pub ticks: usize,
    /// The largest `max_i |tau_i(k) - tau_i(k-1)|` between consecutive samples [N m or N].
    pub peak_tau_step: f64,
    /// The largest `peak_tau_step / dt` of a sample [N m/s or N/s].
    pub peak_torque_rate: f64,
    /// The largest entry of `|K_a(k) - K_a(k-1)|` between samples [N m/rad or N/m].
    pub peak_stiffness_step: f64,
    /// The tank's lowest level \[J\] (`None` without a tank).
    pub tank_min: Option<f64>,
    /// Samples at which the tank held a stiffness change back.
    pub held_back: usize,
    /// Per joint, samples at which it saturated.
    pub saturated: Vec<usize>,
    /// Per joint, the largest `|saturation|` [N m or N].
    pub peak_saturation: Vec<f64>,
    /// Samples without contact.
    pub free: usize,
    /// Each change of the contact state the controller used ([`Command::in_contact`]),
    /// in time order: when it saw the contact lost or made again.
    pub contact_changes: Vec<ContactChange>,
}

/// A change of the contact state a [`Controller`] used ([`CommandStats::contact_changes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ContactChange {
    /// The sample time at which the controller first used the new state \[s\].
    pub time: f64,
    /// The new state: `true` made, `false` lost.
    pub in_contact: bool,
}

/// Room for contact changes kept without allocating during a run (a contact lost and made
/// again a few times; more allocate, once per doubling).
const CONTACT_CHANGES: usize = 16;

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
    last_sample: Option<f64>,
    stats: Arc<Mutex<CommandStats>>,
    last_stiffness: nalgebra::DMatrix<f64>,
    last_tau: DVector<f64>,
}

impl Controller {
    /// A controller of `model` holding the joints at `q_d` [rad or m].
    ///
    /// # Errors
    /// [`crate::Error::Input`] for `q_d`.
    pub fn new(model: ControlModel, q_d: &[f64]) -> Result<Self> {
        let m = model.dof();
        numeric::check_vector("q_d", q_d, m)?;
        let data = ControlData::new(&model);
        let stats = CommandStats {
            saturated: vec![0; m],
            peak_saturation: vec![0.0; m],
            contact_changes: Vec::with_capacity(CONTACT_CHANGES),
            ..CommandStats::default()
        };
        Ok(Controller {
            model,
            data,
            q_d: DVector::from_column_slice(q_d),
            hold_gains: false,
            started: false,
            last_sample: None,
            stats: Arc::new(Mutex::new(stats)),
            last_stiffness: nalgebra::DMatrix::zeros(m, m),
            last_tau: DVector::zeros(m),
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

    /// A handle on the statistics of this controller's samples, updated at every sample
    /// (readable after the simulator that owns the controller has run).
    pub fn stats(&self) -> Arc<Mutex<CommandStats>> {
        self.stats.clone()
    }

    /// The desired joint positions.
    pub fn desired(&self) -> &DVector<f64> {
        &self.q_d
    }
}

impl Controller {
    /// A sample as a simulator's law at time `t`: a full tick ([`step`], or [`step_at`]
    /// on the caller's `poses`, [`step_near`] with the caller's distances too), or eq.
    /// (32) alone with the gains held; the tick period
    /// (the rates of [`crate::RobotOptions`]) is the time since the last sample; the
    /// statistics are updated.
    fn sample_with(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        at: Option<(&Poses, Option<&geometry::Distances>)>,
    ) -> Result<()> {
        if let Some(last) = self.last_sample
            && t > last
        {
            self.data.shaping.period = t - last;
        }
        self.last_sample = Some(t);
        self.last_tau.copy_from(&self.data.command.tau);
        self.last_stiffness
            .copy_from(&self.data.command.joint_stiffness);
        let first = !self.started;
        let was_in_contact = self.data.command.in_contact;
        let q_d = self.q_d.as_slice();
        match (self.hold_gains && self.started, at) {
            (false, None) => {
                self.step(q, v)?;
            }
            (false, Some((p, None))) => {
                self.started = true;
                step_at(&self.model, &mut self.data, p, q, v, q_d)?;
            }
            (false, Some((p, Some(d)))) => {
                self.started = true;
                step_near(&self.model, &mut self.data, p, d, q, v, q_d)?;
            }
            (true, None) => {
                crate::step::apply(&self.model, &mut self.data, q, v, q_d)?;
            }
            (true, Some((p, _))) => {
                let m = self.model.dof();
                crate::step::check("q", q, m)?;
                crate::step::check("qdot", v, m)?;
                crate::step::check_poses(&self.model, p)?;
                apply_at(&self.model, &mut self.data, p, q, v, q_d)?;
            }
        }
        let c = &self.data.command;
        let mut stats = self
            .stats
            .lock()
            .expect("only this controller writes its stats");
        stats.ticks += 1;
        if !first {
            let step = c
                .tau
                .iter()
                .zip(self.last_tau.iter())
                .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
            stats.peak_tau_step = stats.peak_tau_step.max(step);
            stats.peak_torque_rate = stats.peak_torque_rate.max(step / self.data.shaping.period);
            stats.peak_stiffness_step = stats.peak_stiffness_step.max(
                c.joint_stiffness
                    .iter()
                    .zip(self.last_stiffness.iter())
                    .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs())),
            );
        }
        if let Some(t) = c.tank {
            stats.tank_min = Some(stats.tank_min.map_or(t, |m| m.min(t)));
        }
        stats.held_back += usize::from(c.held_back);
        stats.free += usize::from(!c.in_contact);
        if c.in_contact != was_in_contact {
            stats.contact_changes.push(ContactChange {
                time: t,
                in_contact: c.in_contact,
            });
        }
        for (i, s) in c.saturation.iter().enumerate() {
            if *s != 0.0 {
                stats.saturated[i] += 1;
                stats.peak_saturation[i] = stats.peak_saturation[i].max(s.abs());
            }
        }
        Ok(())
    }
}

impl ControlLaw for Controller {
    /// A full tick at the sample time `t`; the tick period (the rates of
    /// [`crate::RobotOptions`]) is the time since the last sample.
    fn sample(&mut self, t: f64, q: &[f64], v: &[f64]) -> std::result::Result<(), ControlError> {
        Ok(self.sample_with(t, q, v, None)?)
    }

    /// [`ControlLaw::sample`] on the simulator's forward pass ([`step_at`]): no forward
    /// pass of its own.
    fn sample_at(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
    ) -> std::result::Result<(), ControlError> {
        Ok(self.sample_with(t, q, v, Some((poses, None)))?)
    }

    /// [`ControlLaw::sample_at`] with the simulator's narrow phase ([`step_near`]): no
    /// distance query of its own.
    fn sample_near(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        distances: &geometry::Distances,
    ) -> std::result::Result<(), ControlError> {
        Ok(self.sample_with(t, q, v, Some((poses, Some(distances))))?)
    }

    /// `true` with [`ContactDetection::Wrench`](crate::ContactDetection): the contact is
    /// decided from the measured force.
    fn wants_contact_force(&self) -> bool {
        matches!(
            self.model.robot().contact,
            crate::ContactDetection::Wrench { .. }
        )
    }

    /// The simulator's contact, as this controller's options take it: with
    /// [`ContactDetection::Given`](crate::ContactDetection) the object's presence
    /// ([`ControlData::set_contact`]), with `Wrench` the norm of the force rows of the
    /// object's force ([`ControlData::set_measured_force`]; the moment rows, N m, are
    /// left out of a force threshold in N).
    fn contact(
        &mut self,
        _t: f64,
        present: bool,
        force: &[f64],
    ) -> std::result::Result<(), ControlError> {
        match self.model.robot().contact {
            crate::ContactDetection::Given => self.data.set_contact(present),
            crate::ContactDetection::Wrench { .. } => {
                let linear = self.model.space().rows().iter().filter(|r| **r < 3).count();
                self.data
                    .set_measured_force(&force[..linear.min(force.len())])?;
            }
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
