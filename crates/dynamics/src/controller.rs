//! The joint stiffness controller of the paper, eq. (32), and its gain schedule.

use nalgebra::{DMatrix, DVector};

/// Re-solves the joint stiffness `K_j` from the current state once per control step (the
/// simulation holds it constant over the step: zero-order hold across RK4 stages).
pub trait StiffnessSchedule: std::fmt::Debug {
    /// Writes `K_j` (m × m) for time `t` \[s\] and joint positions `q` [rad or m] into
    /// `k_j`, which holds the previous value.
    ///
    /// # Errors
    /// Whatever the schedule's solver reports; the simulation stops with
    /// [`crate::Error::Schedule`].
    fn update(
        &mut self,
        t: f64,
        q: &[f64],
        k_j: &mut DMatrix<f64>,
    ) -> std::result::Result<(), Box<dyn std::error::Error + Send + Sync>>;
}

/// A schedule that keeps `K_j` at a fixed value.
#[derive(Debug, Clone)]
pub struct FixedStiffness {
    /// `K_j` (m × m) [N m/rad or N/m].
    pub k_j: DMatrix<f64>,
}

impl StiffnessSchedule for FixedStiffness {
    fn update(
        &mut self,
        _t: f64,
        _q: &[f64],
        k_j: &mut DMatrix<f64>,
    ) -> std::result::Result<(), Box<dyn std::error::Error + Send + Sync>> {
        k_j.copy_from(&self.k_j);
        Ok(())
    }
}

/// The stiffness controller (32): `tau = -K_j (q - q_d) - B_j q̇`, plus the gravity
/// torque `g(q)` when `gravity_compensation` is set.
#[derive(Debug)]
pub struct Controller {
    /// Joint stiffness `K_j` (m × m) [N m/rad or N/m]; rewritten by `schedule` every step.
    pub k_j: DMatrix<f64>,
    /// Joint damping `B_j` (m × m) [N m s/rad or N s/m].
    pub b_j: DMatrix<f64>,
    /// Desired joint positions `q_d` [rad or m].
    pub q_d: DVector<f64>,
    /// Add `g(q)` to the torque.
    pub gravity_compensation: bool,
    /// Updates `K_j` once per step; `None` keeps `k_j` as it is.
    pub schedule: Option<Box<dyn StiffnessSchedule + Send>>,
}

impl Controller {
    /// A controller with fixed gains and no gravity compensation.
    pub fn new(k_j: DMatrix<f64>, b_j: DMatrix<f64>, q_d: DVector<f64>) -> Self {
        Controller {
            k_j,
            b_j,
            q_d,
            gravity_compensation: false,
            schedule: None,
        }
    }

    /// With gravity compensation `g(q)` switched on or off.
    pub fn with_gravity_compensation(mut self, on: bool) -> Self {
        self.gravity_compensation = on;
        self
    }

    /// With a schedule that re-solves `K_j` every step.
    pub fn with_schedule(mut self, schedule: Box<dyn StiffnessSchedule + Send>) -> Self {
        self.schedule = Some(schedule);
        self
    }

    /// Adds `-K_j (q - q_d) - B_j v` to `tau`, using `dq` as scratch (nv).
    pub(crate) fn add_torque(
        &self,
        q: &[f64],
        v: &[f64],
        dq: &mut DVector<f64>,
        tau: &mut DVector<f64>,
    ) {
        for (k, d) in dq.iter_mut().enumerate() {
            *d = q[k] - self.q_d[k];
        }
        tau.gemv(-1.0, &self.k_j, dq, 1.0);
        for (k, d) in dq.iter_mut().enumerate() {
            *d = v[k];
        }
        tau.gemv(-1.0, &self.b_j, dq, 1.0);
    }
}
