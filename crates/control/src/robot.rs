//! [`RobotOptions`]: what makes the command of eq. (32) one a real robot's torque interface
//! accepts (issue 16): the stiffness transition and start ramp, the energy tank, the
//! torque and position limits, the contact state, the self-motion stiffness. Validated
//! once by [`ControlModelBuilder::build`](crate::ControlModelBuilder::build).

use kinematics::Chain;

use crate::error::{Error, Field, Result};

/// Default [`RobotOptions::period`]: a 1 kHz torque loop \[s\].
pub const DEFAULT_PERIOD: f64 = 1e-3;

/// Default [`Transition::stiffness_rate`] [N m/rad per s]: 2 N m/rad per 1 ms tick.
pub const DEFAULT_STIFFNESS_RATE: f64 = 2000.0;

/// Default [`Transition::torque_rate`] [N m/s]: 0.3 N m per 1 ms tick, so that with the
/// torque the motion itself changes (0.2 N m per tick on a 1 rad/s walk of the iiwa) a
/// tick stays under libfranka's 1 N m.
pub const DEFAULT_TRANSITION_TORQUE_RATE: f64 = 300.0;

/// How the applied stiffness follows the solved one.
///
/// Each tick moves the applied `K_a` along the segment toward the goal `K_g` (the solve's
/// `K_j`, or the free-arm stiffness while the contact is lost):
///
/// `K_a <- K_a + alpha (K_g - K_a)`, `alpha = min(1, alpha_K, alpha_tau, alpha_tank)` with
/// `alpha_K = kdot dt / max_ij |K_g - K_a|_ij` and
/// `alpha_tau = taudot dt / |(K_g - K_a) e|_inf` (`e = q - q_d`).
///
/// So from one tick to the next `max_ij |d K_a| <= stiffness_rate * dt` and the torque the
/// stiffness change makes, `|d K_a e|_inf <= torque_rate * dt`, whatever the solve does
/// (points entering, leaving, changing link or feature, a rank decision). A convex
/// combination of symmetric PSD matrices is symmetric PSD, so `K_a` stays within the
/// stiffnesses the solve produced. Where `K_g` moves slower than the bounds, `K_a = K_g`
/// exactly (nothing changes on smooth motion). The first tick has no earlier stiffness: it
/// starts from the gravity-compensation command (`K_a = 0`) and moves by `alpha_tau` only
/// (the torque bound, no entry bound); with `e = 0` there it takes `K_g` at once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// `kdot`: largest change of an entry of `K_a` per second [N m/rad per s].
    pub stiffness_rate: f64,
    /// `taudot`: largest change of the stiffness torque `K_a e` per second [N m/s].
    pub torque_rate: f64,
    /// Start from the gravity-compensation command (`K_a = 0` before the first tick);
    /// `false`: the first tick applies the solve's `K_j` (the law's value, as without a
    /// transition).
    pub ramp: bool,
}

impl Default for Transition {
    fn default() -> Self {
        Transition {
            stiffness_rate: DEFAULT_STIFFNESS_RATE,
            torque_rate: DEFAULT_TRANSITION_TORQUE_RATE,
            ramp: true,
        }
    }
}

/// The energy tank of Ferraguti et al. (ICRA 2013), in energy form.
///
/// A stiffness change `dK` at displacement `e` stores `1/2 e^T dK e` in the arm's spring
/// (positive when it injects energy). The tank pays for it: its level `T` \[J\] becomes
/// `T - 1/2 e^T dK e`, and a change that would take `T` below `min` is scaled down (the
/// rest waits: [`Command::held_back`](crate::Command::held_back)). The damping fills it:
/// `T += fill * qdot^T B_j qdot * dt` per tick, capped at `max`. Changes that release
/// energy return it (capped). So along any run
/// `H(t) <= H(0) + T(0) + W_ext` with `H` the kinetic energy plus `1/2 e^T K_a e`
/// (`fill <= 1` takes no more from the damping than it dissipates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tank {
    /// The level at the first tick \[J\], on top of what the start ramp draws (the tank
    /// starts with `initial + 1/2 e_0^T K_g e_0`, so the ramp is always paid for).
    pub initial: f64,
    /// The cap \[J\].
    pub max: f64,
    /// The level below which the tank pays nothing \[J\].
    pub min: f64,
    /// The share of the damping's dissipated power that fills the tank [-], in `[0, 1]`.
    pub fill: f64,
}

impl Default for Tank {
    fn default() -> Self {
        Tank {
            initial: 0.5,
            max: 2.0,
            min: 0.0,
            fill: 0.9,
        }
    }
}

/// Per-joint torque limits.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum TorqueLimit {
    /// No limit.
    #[default]
    Off,
    /// The URDF's `<limit effort>` of each joint (a joint without one is not limited).
    Urdf,
    /// These limits [N m or N], one per joint (positive; `inf`: not limited).
    Values(Vec<f64>),
}

/// How the tick learns whether the contact is made.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ContactDetection {
    /// The caller says so ([`ControlData::set_contact`](crate::ControlData::set_contact));
    /// in contact until told otherwise.
    #[default]
    Given,
    /// From the measured contact force ([`ControlData::set_measured_force`](crate::ControlData::set_measured_force)):
    /// contact made when `|f| >= make`, lost when `|f| <= lose` (hysteresis, `lose < make`)
    /// \[N\].
    Wrench {
        /// Force magnitude at which the contact counts as made \[N\].
        make: f64,
        /// Force magnitude at which it counts as lost \[N\].
        lose: f64,
    },
}

/// The stiffness added along the self-motion (directions that move no point and that
/// `K_j` leaves without stiffness): [`solver::self_motion_stiffness_with`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SelfMotion {
    /// None (the paper's `K_j`).
    #[default]
    Off,
    /// `tr(A^T K* A) / m`, the `exact` method's null-space default.
    Default,
    /// This stiffness [N m/rad].
    Stiffness(f64),
}

/// Everything a real robot needs of the command besides eq. (32) itself
/// ([`ControlModelBuilder::robot`](crate::ControlModelBuilder::robot)). The default keeps
/// the stiffness transition and the start ramp on (they change nothing on smooth motion
/// from rest at `q_d`) and everything else off; [`RobotOptions::off`] is the bare law.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotOptions {
    /// The tick period `dt` of [`crate::step()`] \[s\] ([`crate::Controller`] as a simulator's
    /// law measures it from the sample times instead).
    pub period: f64,
    /// The stiffness transition and start ramp; `None`: `K_a = K_g` at every tick.
    pub transition: Option<Transition>,
    /// The energy tank; `None`: stiffness changes are not checked for energy.
    pub tank: Option<Tank>,
    /// Per-joint torque limits; the command saturates inside them.
    pub torque_limit: TorqueLimit,
    /// Torque-rate limit [N m/s]: `|tau_k - tau_(k-1)| <= rate * dt` per joint.
    pub torque_rate_limit: Option<f64>,
    /// Margin to a URDF position limit within which a joint is reported
    /// ([`Command::near_position_limit`](crate::Command::near_position_limit)) [rad or m].
    pub position_margin: f64,
    /// Gain of a spring that pushes a joint back out of the margin [N m/rad]:
    /// `tau_i += k (lower_i + margin - q_i)` below, `-k (q_i - upper_i + margin)` above.
    pub position_repulsion: Option<f64>,
    /// Where the contact state comes from.
    pub contact: ContactDetection,
    /// The free arm's smallest eigenvalue of stiffness while the contact is lost
    /// [N m/rad] ([`solver::free_arm_stiffness_with`]'s `floor`; `None`: its default).
    pub free_arm_floor: Option<f64>,
    /// The self-motion stiffness.
    pub self_motion: SelfMotion,
}

impl Default for RobotOptions {
    fn default() -> Self {
        RobotOptions {
            period: DEFAULT_PERIOD,
            transition: Some(Transition::default()),
            tank: None,
            torque_limit: TorqueLimit::Off,
            torque_rate_limit: None,
            position_margin: 0.05,
            position_repulsion: None,
            contact: ContactDetection::Given,
            free_arm_floor: None,
            self_motion: SelfMotion::Off,
        }
    }
}

impl RobotOptions {
    /// The bare law of eq. (32): no transition, ramp, tank, limits or self-motion
    /// stiffness (position warnings stay, they change no torque).
    pub fn off() -> Self {
        RobotOptions {
            transition: None,
            ..RobotOptions::default()
        }
    }

    /// Everything on: the transition and ramp, the tank, the URDF's torque limits,
    /// libfranka's 1000 N m/s torque-rate limit, the self-motion stiffness.
    pub fn robot() -> Self {
        RobotOptions {
            tank: Some(Tank::default()),
            torque_limit: TorqueLimit::Urdf,
            torque_rate_limit: Some(1000.0),
            self_motion: SelfMotion::Default,
            ..RobotOptions::default()
        }
    }

    /// Checks the options for a chain and returns the per-joint torque limits.
    pub(crate) fn check(&self, chain: &Chain) -> Result<Vec<f64>> {
        let bad = |message: String| Error::Field {
            field: Field::Robot,
            message,
        };
        let positive = |what: &str, x: f64| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(bad(format!("{what} is {x}, expected a positive number")))
            }
        };
        positive("period", self.period)?;
        if let Some(t) = &self.transition {
            positive("transition stiffness_rate", t.stiffness_rate)?;
            positive("transition torque_rate", t.torque_rate)?;
        }
        if let Some(t) = &self.tank {
            for (what, x) in [("initial", t.initial), ("max", t.max), ("min", t.min)] {
                if !(x.is_finite() && x >= 0.0) {
                    return Err(bad(format!("tank {what} is {x}, expected >= 0 J")));
                }
            }
            if t.min > t.max || t.initial > t.max {
                return Err(bad(format!(
                    "tank min {} and initial {} must not exceed max {}",
                    t.min, t.initial, t.max
                )));
            }
            if !(0.0..=1.0).contains(&t.fill) {
                return Err(bad(format!("tank fill is {}, expected in [0, 1]", t.fill)));
            }
        }
        if let Some(r) = self.torque_rate_limit {
            positive("torque_rate_limit", r)?;
        }
        if !(self.position_margin.is_finite() && self.position_margin >= 0.0) {
            return Err(bad(format!(
                "position_margin is {}, expected >= 0",
                self.position_margin
            )));
        }
        if let Some(k) = self.position_repulsion {
            positive("position_repulsion", k)?;
        }
        if let ContactDetection::Wrench { make, lose } = self.contact {
            positive("contact make", make)?;
            if !(lose.is_finite() && lose >= 0.0 && lose < make) {
                return Err(bad(format!(
                    "contact lose is {lose}, expected in [0, make = {make})"
                )));
            }
        }
        if let Some(f) = self.free_arm_floor {
            positive("free_arm_floor", f)?;
        }
        if let SelfMotion::Stiffness(k) = self.self_motion {
            positive("self_motion stiffness", k)?;
        }
        let m = chain.nq();
        let urdf = || {
            chain
                .variables()
                .iter()
                .map(|v| v.limit.map_or(f64::INFINITY, |l| l.effort))
                .map(|e| if e > 0.0 { e } else { f64::INFINITY })
                .collect()
        };
        match &self.torque_limit {
            TorqueLimit::Off => Ok(vec![f64::INFINITY; m]),
            TorqueLimit::Urdf => Ok(urdf()),
            TorqueLimit::Values(v) => {
                if v.len() != m {
                    return Err(bad(format!(
                        "torque_limit has {} values, expected {m} (one per joint)",
                        v.len()
                    )));
                }
                if let Some(i) = v.iter().position(|x| x.is_nan() || *x <= 0.0) {
                    return Err(bad(format!(
                        "torque_limit[{i}] is {}, expected a positive number",
                        v[i]
                    )));
                }
                Ok(v.clone())
            }
        }
    }
}
