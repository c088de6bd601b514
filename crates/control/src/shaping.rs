//! The tick's state between the solve and the torque (issue 16): the contact state, the
//! applied stiffness and its transition toward the goal (with the energy tank), the start
//! ramp, and the limits of the torque ([`crate::RobotOptions`] says which are on).

use nalgebra::{DMatrix, DVector};

use crate::model::ControlModel;
use crate::robot::ContactDetection;

/// What the tick keeps from one call to the next for [`crate::RobotOptions`].
#[derive(Debug, Clone)]
pub(crate) struct Shaping {
    /// A tick has run since the start (or [`crate::ControlData::restart`]).
    pub started: bool,
    /// The period of the next tick \[s\].
    pub period: f64,
    /// The contact state the caller gave ([`ContactDetection::Given`]).
    pub contact_given: bool,
    /// The last measured force magnitude \[N\] ([`ContactDetection::Wrench`]).
    pub measured_force: f64,
    /// The contact state the tick uses.
    pub in_contact: bool,
    /// `K_g`, the stiffness the applied one moves toward.
    pub goal: DMatrix<f64>,
    /// `K_a`, the stiffness eq. (32) applies.
    pub applied: DMatrix<f64>,
    /// Scratch: `K_g - K_a` and `(K_g - K_a) e`.
    pub delta: DMatrix<f64>,
    pub delta_e: DVector<f64>,
    /// The tank level \[J\].
    pub tank: f64,
    /// The command of the last tick, for the torque-rate limit.
    pub tau_prev: DVector<f64>,
    /// The band the torque-rate limit allows this tick: `[low, high]` per joint.
    pub low: DVector<f64>,
    pub high: DVector<f64>,
}

impl Shaping {
    pub(crate) fn new(model: &ControlModel) -> Self {
        let m = model.dof();
        Shaping {
            started: false,
            period: model.robot().period,
            contact_given: true,
            measured_force: 0.0,
            in_contact: true,
            goal: DMatrix::zeros(m, m),
            applied: DMatrix::zeros(m, m),
            delta: DMatrix::zeros(m, m),
            delta_e: DVector::zeros(m),
            tank: 0.0,
            tau_prev: DVector::zeros(m),
            low: DVector::from_element(m, f64::NEG_INFINITY),
            high: DVector::from_element(m, f64::INFINITY),
        }
    }

    /// Decides the contact state of this tick (hysteresis for a measured force).
    pub(crate) fn update_contact(&mut self, detection: ContactDetection) {
        self.in_contact = match detection {
            ContactDetection::Given => self.contact_given,
            ContactDetection::Wrench { make, lose } => {
                if self.in_contact {
                    self.measured_force > lose
                } else {
                    self.measured_force >= make
                }
            }
        };
    }
}

/// What [`transition`] did.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Moved {
    /// The tank scaled the change down.
    pub held_back: bool,
}

/// Moves `K_a` toward `K_g` ([`crate::robot::Transition`], [`crate::robot::Tank`]), at
/// `e = q - q_d` and `qdot`, for a tick of `s.period`. Allocates nothing.
pub(crate) fn transition(
    model: &ControlModel,
    s: &mut Shaping,
    q: &[f64],
    qdot: &[f64],
    q_d: &[f64],
) -> Moved {
    let options = model.robot();
    let m = model.dof();
    let dt = s.period;
    let first = !s.started;
    if first && options.transition.is_some_and(|t| t.ramp) {
        s.applied.fill(0.0);
    } else if first || options.transition.is_none() && options.tank.is_none() {
        s.applied.copy_from(&s.goal);
    }
    // D = K_g - K_a and D e.
    s.delta.copy_from(&s.goal);
    s.delta -= &s.applied;
    let (d, de) = (s.delta.as_slice(), s.delta_e.as_mut_slice());
    de.fill(0.0);
    for j in 0..m {
        let e = q[j] - q_d[j];
        for (x, dij) in de.iter_mut().zip(&d[j * m..(j + 1) * m]) {
            *x += dij * e;
        }
    }
    let mut alpha: f64 = 1.0;
    if let Some(t) = options.transition {
        let largest = d.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        if !first && largest > t.stiffness_rate * dt {
            alpha = alpha.min(t.stiffness_rate * dt / largest);
        }
        let torque = de.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        if torque > t.torque_rate * dt {
            alpha = alpha.min(t.torque_rate * dt / torque);
        }
    }
    let mut held_back = false;
    if let Some(t) = options.tank {
        // W = 1/2 e^T D e: what the whole change would store in the spring.
        let work: f64 = 0.5
            * de.iter()
                .zip(q.iter().zip(q_d))
                .map(|(x, (qi, di))| x * (qi - di))
                .sum::<f64>();
        if first {
            let ramp = if options.transition.is_some_and(|t| t.ramp) {
                work.max(0.0)
            } else {
                0.0
            };
            s.tank = t.initial + ramp;
        } else {
            // The damping's dissipated power fills it: qdot^T B qdot dt.
            let b = model.damping().as_slice();
            let mut p = 0.0;
            for j in 0..m {
                for i in 0..m {
                    p += qdot[i] * b[j * m + i] * qdot[j];
                }
            }
            s.tank = (s.tank + t.fill * p.max(0.0) * dt).min(t.max.max(s.tank));
        }
        if work > 0.0 && alpha * work > s.tank - t.min {
            alpha = ((s.tank - t.min).max(0.0) / work).min(alpha);
            held_back = true;
        }
        s.tank = (s.tank - alpha * work).min(t.max.max(s.tank));
    }
    if alpha >= 1.0 {
        s.applied.copy_from(&s.goal);
    } else if alpha > 0.0 {
        for (a, d) in s.applied.as_mut_slice().iter_mut().zip(s.delta.as_slice()) {
            *a += alpha * d;
        }
    }
    s.started = true;
    Moved { held_back }
}

/// The position-limit warnings and repulsion, then the torque and torque-rate limits, on
/// the law's `tau`: the repulsive spring of [`crate::RobotOptions::position_repulsion`]
/// inside the margin, then `tau_i` clamped into `[-limit_i, limit_i]` and into this
/// tick's band `[low_i, high_i]` (the torque-rate limit around the last tick's command).
/// `saturation_i = tau_i(before) - tau_i(after)` [N m or N]; `near_i` whether joint i is
/// within the margin of a limit.
pub(crate) fn limit(
    model: &ControlModel,
    s: &Shaping,
    q: &[f64],
    tau: &mut [f64],
    saturation: &mut [f64],
    near: &mut [bool],
) {
    let options = model.robot();
    let margin = options.position_margin;
    for (i, (lim, near)) in model
        .position_limits
        .iter()
        .zip(near.iter_mut())
        .enumerate()
    {
        *near = false;
        if let Some((lower, upper)) = *lim {
            let (below, above) = (lower + margin - q[i], q[i] - (upper - margin));
            *near = below >= 0.0 || above >= 0.0;
            if let Some(k) = options.position_repulsion {
                tau[i] += k * (below.max(0.0) - above.max(0.0));
            }
        }
    }
    for i in 0..tau.len() {
        let limit = model.torque_limits[i];
        let mut t = tau[i].clamp(-limit, limit);
        if options.torque_rate_limit.is_some() {
            t = t.clamp(s.low[i], s.high[i]);
        }
        saturation[i] = tau[i] - t;
        tau[i] = t;
    }
}

/// Sets the torque-rate limit's band for this tick from the last tick's command.
pub(crate) fn rate_band(model: &ControlModel, s: &mut Shaping) {
    match model.robot().torque_rate_limit {
        Some(r) if s.started => {
            let step = r * s.period;
            for ((lo, hi), t) in s
                .low
                .iter_mut()
                .zip(s.high.iter_mut())
                .zip(s.tau_prev.iter())
            {
                *lo = t - step;
                *hi = t + step;
            }
        }
        _ => {
            s.low.fill(f64::NEG_INFINITY);
            s.high.fill(f64::INFINITY);
        }
    }
}
