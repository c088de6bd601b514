//! Whether a run reached a steady state: [`settling`] of a [`Trace`] against the slowest
//! time constant of the linearised chain (`modes::decay`).

use crate::trace::Trace;

/// The remaining motion a settled run may still have, as a fraction of the motion it
/// made [-]: 1e-3, the 0.1 % to which a settled simulation and the static equilibrium are
/// meant to agree.
pub const SETTLED_FRACTION: f64 = 1e-3;

/// The motion below which a point or the joints count as not having moved \[m, rad\]:
/// 1 µm / 1 µrad, the geometry crate's distance precision and far below the 0.01 mm the
/// reports print. Without it a run with no load could never be called settled.
pub const SETTLED_FLOOR: f64 = 1e-6;

/// The share of the run, at its end, over which the rates are measured [-]: the last
/// tenth.
pub const SETTLING_WINDOW: f64 = 0.1;

/// One point's rates over the window and the thresholds they are held to (serialised as
/// it is into `summary.json` with the `serde` feature).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PointSettling {
    /// The point's name.
    pub name: String,
    /// Largest rate of change of its translation rows (the norm over them) \[m/s\].
    pub linear_rate: f64,
    /// The threshold of `linear_rate` \[m/s\].
    pub linear_threshold: f64,
    /// Largest rate of change of its rotation rows \[rad/s\] (0 without any).
    pub angular_rate: f64,
    /// The threshold of `angular_rate` \[rad/s\].
    pub angular_threshold: f64,
}

/// Whether a run settled, and the numbers that say so ([`settling`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Settling {
    /// Every rate is below its threshold.
    pub settled: bool,
    /// The time constant the thresholds use \[s\] (`None`: nothing decays, so only a run
    /// that does not move at all is settled).
    pub time_constant: Option<f64>,
    /// The run's duration \[s\].
    pub duration: f64,
    /// The rates over the window and their thresholds.
    pub rates: SettlingRates,
}

/// The rates over the last tenth of a run ([`SETTLING_WINDOW`]) and the thresholds they
/// are held to (serialised as it is into `summary.json`'s `settling` with the `serde`
/// feature).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SettlingRates {
    /// The window the rates are measured over, `[start, end]` \[s\].
    pub window: [f64; 2],
    /// Largest joint speed in the window, max over joints [rad/s or m/s].
    pub joint_speed: f64,
    /// Its threshold [rad/s or m/s].
    pub joint_speed_threshold: f64,
    /// Per tracked point, in the trace's order.
    pub points: Vec<PointSettling>,
}

/// Whether `trace` ends in a steady state, given the slowest time constant `tau` \[s\] of
/// the linearised chain (`modes::Decay::slowest`).
///
/// A motion that dies out as `exp(-t/τ)` still has `τ |ẋ(t)|` to go at time t, and the
/// slowest τ bounds that for every decaying mode (an oscillating one, `τ = 1/(ζ ω)`, has
/// an amplitude of at most `|ẋ|/ω <= τ |ẋ|`). So the run is settled when, over the
/// last tenth of it ([`SETTLING_WINDOW`]),
///
/// - every point's displacement changes at most at `ε max(D, floor) / τ`, D the largest
///   displacement of any point at the end (the norm over the translation rows and over
///   the rotation rows separately, each against its own D; rates by differences between
///   records), and
/// - every joint moves at most at `ε max(|q(T) - q(0)|_∞, floor) / τ`,
///
/// with `ε` = [`SETTLED_FRACTION`] and floor = [`SETTLED_FLOOR`]: whatever motion is
/// left is below 0.1 % of the motion made. A run of fewer than two records, or with no
/// decaying mode (`tau = None`) and any motion, is not settled.
///
/// # Examples
/// ```
/// use kinematics::TaskSpace;
/// use nalgebra::dvector;
/// // One joint relaxing as 0.01 (1 - exp(-t / tau)) over 2 s, a tracked point with it.
/// let relaxing = |tau: f64| {
///     let time: Vec<f64> = (0..=2000).map(|k| k as f64 * 1e-3).collect();
///     let x = |t: f64| 0.01 * (1.0 - (-t / tau).exp());
///     let v = |t: f64| 0.01 / tau * (-t / tau).exp();
///     simulation::Trace {
///         space: TaskSpace::Planar,
///         joint_names: vec!["j".into()],
///         point_names: vec!["p".into()],
///         q: time.iter().map(|&t| dvector![x(t)]).collect(),
///         v: time.iter().map(|&t| dvector![v(t)]).collect(),
///         displacement: time.iter().map(|&t| vec![dvector![x(t), 0.0, 0.0]]).collect(),
///         contact_force: vec![],
///         channels: vec![],
///         channel_values: vec![],
///         time,
///     }
/// };
/// // 20 time constants of 0.1 s have passed: settled.
/// assert!(simulation::settling(&relaxing(0.1), Some(0.1)).settled);
/// // Two of 1 s have not: 13 % of the motion is still to come.
/// let slow = simulation::settling(&relaxing(1.0), Some(1.0));
/// let p = &slow.rates.points[0];
/// assert!(!slow.settled && p.linear_rate > p.linear_threshold);
/// ```
pub fn settling(trace: &Trace, tau: Option<f64>) -> Settling {
    let n = trace.len();
    let duration = trace.time.last().copied().unwrap_or(0.0);
    let start_time = trace.time.first().copied().unwrap_or(0.0);
    let from_time = duration - SETTLING_WINDOW * (duration - start_time);
    // The window's first record: the last one at or before `from_time`, so that at least
    // one difference is taken.
    let first = trace
        .time
        .iter()
        .rposition(|&t| t <= from_time)
        .unwrap_or(0)
        .min(n.saturating_sub(2));
    let rate_limit = |moved: f64| match tau {
        Some(tau) => SETTLED_FRACTION * moved.max(SETTLED_FLOOR) / tau,
        None => 0.0,
    };
    let rows = trace.space.rows();
    let linear: Vec<usize> = (0..rows.len()).filter(|&k| rows[k] < 3).collect();
    let angular: Vec<usize> = (0..rows.len()).filter(|&k| rows[k] >= 3).collect();
    let norm = |d: &nalgebra::DVector<f64>, which: &[usize]| {
        which.iter().map(|&k| d[k] * d[k]).sum::<f64>().sqrt()
    };
    let mut settled = n >= 2;
    // The motion made, per unit: the largest displacement of any point at the end.
    let (mut lin_moved, mut ang_moved) = (0.0f64, 0.0f64);
    if let Some(last) = trace.displacement.last() {
        for d in last {
            lin_moved = lin_moved.max(norm(d, &linear));
            ang_moved = ang_moved.max(norm(d, &angular));
        }
    }
    let mut points = Vec::with_capacity(trace.point_names.len());
    for (p, name) in trace.point_names.iter().enumerate() {
        let (mut lin_rate, mut ang_rate) = (0.0f64, 0.0f64);
        for k in first..n.saturating_sub(1) {
            let dt = trace.time[k + 1] - trace.time[k];
            if dt <= 0.0 {
                continue;
            }
            let change = &trace.displacement[k + 1][p] - &trace.displacement[k][p];
            lin_rate = lin_rate.max(norm(&change, &linear) / dt);
            ang_rate = ang_rate.max(norm(&change, &angular) / dt);
        }
        let point = PointSettling {
            name: name.clone(),
            linear_rate: lin_rate,
            linear_threshold: rate_limit(lin_moved),
            angular_rate: ang_rate,
            angular_threshold: rate_limit(ang_moved),
        };
        settled &= point.linear_rate <= point.linear_threshold
            && point.angular_rate <= point.angular_threshold;
        points.push(point);
    }
    let joint_speed = trace.v[first.min(n)..]
        .iter()
        .map(|v| v.amax())
        .fold(0.0f64, f64::max);
    let moved = match (trace.q.first(), trace.q.last()) {
        (Some(a), Some(b)) => (b - a).amax(),
        _ => 0.0,
    };
    let joint_speed_threshold = rate_limit(moved);
    settled &= joint_speed <= joint_speed_threshold;
    Settling {
        settled,
        time_constant: tau,
        duration,
        rates: SettlingRates {
            window: [trace.time.get(first).copied().unwrap_or(0.0), duration],
            joint_speed,
            joint_speed_threshold,
            points,
        },
    }
}
