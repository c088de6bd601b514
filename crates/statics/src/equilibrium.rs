//! [`equilibrium()`]: the equilibria reached from `q_d` by Newton on the force balance
//! and by a relaxation (a descent of the potential, or pseudo-transient continuation),
//! and what the stiffness at each says about it ([`SingularDirection`]).

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use kinematics::{Frame, fk, jacobian_into};

use crate::data::StaticsData;
use crate::error::Result;
use crate::evaluate::evaluate;
use crate::model::StaticsModel;
use crate::stability::{Analysis, analyse};

/// Newton's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Most Newton iterations (default 100).
    pub max_iterations: usize,
    /// Converged when `|r|_∞ <= tolerance · scale` (default 1e-10) [-], the scale being
    /// the sum of the force terms' largest entries ([`crate::Evaluation::scale`]): ten
    /// thousand times the round-off of the sum (about `1e-16 · scale` per term), and
    /// small enough that the configuration error `S^-1 r` is far below the 0.1 %
    /// agreement the statics promise.
    pub tolerance: f64,
    /// The largest step of any joint in one iteration [rad or m] (default 0.2): far from
    /// the answer, or along a direction without stiffness, Newton's step is trusted only
    /// that far.
    pub max_step: f64,
    /// The one relative threshold for "without stiffness" [-]: a direction is without
    /// stiffness when its eigenvalue (or singular value) of S is at most this fraction of
    /// the largest in magnitude, and of negative stiffness when its eigenvalue is below
    /// minus this fraction. `None` (the default): the controller's solver
    /// `rank_tolerance` ([`solver::Options::rank_tolerance`], default
    /// [`solver::DEFAULT_RANK_TOLERANCE`] = 1e-9), the threshold of every rank decision of
    /// the solver (`K_theta^+`, `C_true`, `bounded`), so the statics and the solver call
    /// the same directions free.
    pub rank_tolerance: Option<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_iterations: 100,
            tolerance: 1e-10,
            max_step: 0.2,
            rank_tolerance: None,
        }
    }
}

impl Options {
    /// The relative threshold for "without stiffness" used on `model`
    /// ([`Options::rank_tolerance`]).
    pub fn without_stiffness(&self, model: &StaticsModel) -> f64 {
        self.rank_tolerance
            .unwrap_or_else(|| model.control.options().rank_tolerance)
    }
}

/// Two equilibria are the same when their configurations differ by at most this much
/// in every joint [rad or m]: a converged Newton iterate is within `|S^-1| r`, about
/// 1e-10 of the displacement, of the exact equilibrium, and distinct equilibria worth
/// telling apart are far more than a micro-radian apart.
pub const SAME_EQUILIBRIUM: f64 = 1e-6;

/// Armijo's sufficient-decrease constant [-] (the usual 1e-4).
const ARMIJO: f64 = 1e-4;
/// Step halvings tried by the line search before giving up (2^-40 ≈ 1e-12).
const HALVINGS: usize = 40;

/// A direction of joint space along which the stiffness S at an equilibrium vanishes
/// ([`Equilibrium::singular`]) or is negative ([`Equilibrium::negative`]).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SingularDirection {
    /// The unit joint-space direction n.
    #[cfg_attr(feature = "serde", serde(serialize_with = "numeric::ser::values"))]
    pub direction: DVector<f64>,
    /// Without stiffness: its eigenvalue (potential) or singular value (force balance) of
    /// S; negative: its eigenvalue of `sym(S)`, `n^T S n < 0` [N m/rad].
    pub stiffness: f64,
    /// `|A n|`: how fast the reported points move along it, A their stacked Jacobians
    /// in their frames [m/rad].
    pub point_motion: f64,
    /// `|A n| <= solver::BOUNDED_TOLERANCE · |A|_F`: the points stay put along it
    /// (a self-motion), so their displacements are determined although `q` is not.
    pub points_determined: bool,
    /// A sentence naming it (the joints it moves most and what it means).
    pub description: String,
}

/// How an equilibrium was reached from `q_d` (serialised as its [`Search::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Search {
    /// Newton on the force balance `r(q) = 0` (the truncated pseudo-inverse step `S^+ r`,
    /// a line search on `½ |r|²`): the equilibrium on the branch that starts at `q_d`
    /// without load, stable or not (it converges to a saddle as well as to a minimum).
    Newton,
    /// A relaxation: a descent of the potential (Armijo on V, each eigen-component of the
    /// step divided by `max(|λ|, floor)`), or pseudo-transient continuation of the force
    /// balance through the damper: it goes downhill, away from a saddle, to where a
    /// damped motion would come to rest.
    Relaxation,
}

impl Search {
    /// `newton` or `relaxation`.
    pub fn name(self) -> &'static str {
        match self {
            Search::Newton => "newton",
            Search::Relaxation => "relaxation",
        }
    }
}

/// One equilibrium found from `q_d` ([`Equilibrium::equilibria`]).
///
/// With the `serde` feature it serialises as an entry of `statics --json`'s
/// `equilibria`: the fields in this order, `displacements` without the point names (the
/// report lists them once, in `points`).
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Found {
    /// The search that reached it.
    pub search: Search,
    /// The configuration [rad or m].
    #[cfg_attr(feature = "serde", serde(serialize_with = "numeric::ser::values"))]
    pub q: DVector<f64>,
    /// `|r|_∞` at `q` [N m].
    pub residual: f64,
    /// No motion about it grows ([`Equilibrium::stable`]).
    pub stable: bool,
    /// The smallest eigenvalue of `sym(S)` at `q` [N m/rad].
    pub min_stiffness: f64,
    /// Its directions of negative stiffness ([`Equilibrium::negative`]).
    pub negative: Vec<SingularDirection>,
    /// Its directions without stiffness.
    pub singular: Vec<SingularDirection>,
    /// Each reported point's displacement from its pose at `q_d` [m, rad].
    #[cfg_attr(feature = "serde", serde(serialize_with = "displacement_values"))]
    pub displacements: Vec<(String, DVector<f64>)>,
}

/// `serialize_with` for [`Found::displacements`]: the displacements alone, in order.
#[cfg(feature = "serde")]
fn displacement_values<S: serde::Serializer>(
    d: &[(String, DVector<f64>)],
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    s.collect_seq(d.iter().map(|(_, v)| numeric::ser::Values(v)))
}

/// The answer of [`equilibrium()`]: the reported equilibrium (the Newton branch from
/// `q_d` when it converged, else the relaxation's), every distinct equilibrium found,
/// and whether the equilibrium is unique.
///
/// With the `serde` feature it serialises as the body of `multipoint statics --json`:
/// the fields in this order, without the matrices (`stiffness`, `joint_stiffness`), the
/// `potential`, the `displacements` (the report's `points` carry them, with the linear
/// statics) and `loaded_free` (`uniqueness` says it in words).
#[derive(Debug, Clone)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Equilibrium {
    /// Whether `|r|_∞ <= tolerance · scale` was reached.
    pub converged: bool,
    /// Why not, when not.
    pub failure: Option<String>,
    /// A remark on how it converged, if worth one (a residual that stopped decreasing
    /// once the equilibrium was known to 1e-4 of the displacement).
    pub note: Option<String>,
    /// The last iterate (the equilibrium if converged) [rad or m].
    #[cfg_attr(feature = "serde", serde(serialize_with = "numeric::ser::values"))]
    pub q: DVector<f64>,
    /// Iterations of the search reported.
    pub iterations: usize,
    /// Force evaluations made by both searches and the uniqueness test (with the line
    /// search's, and a re-solved `K_j`'s finite-difference probes counted as one each).
    pub evaluations: usize,
    /// `|r|_∞` at `q` [N m].
    pub residual: f64,
    /// The threshold it was held to, `tolerance · scale` [N m].
    pub residual_tolerance: f64,
    /// Whether a potential was minimised (`K_j` held and symmetric, pure forces):
    /// otherwise the force balance `r(q) = 0` was solved.
    pub conservative: bool,
    /// The potential at `q` relative to the desired configuration's, when conservative
    /// \[J\].
    #[cfg_attr(feature = "serde", serde(skip))]
    pub potential: Option<f64>,
    /// Each reported point's displacement from its pose at `q_d`, in its frame (l rows)
    /// [m, rad], in the model's order.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub displacements: Vec<(String, DVector<f64>)>,
    /// S at `q` [N m/rad].
    #[cfg_attr(feature = "serde", serde(skip))]
    pub stiffness: DMatrix<f64>,
    /// No motion about the equilibrium grows: no eigenvalue of the linearised
    /// `M(q) q̈ + B q̇ + S q = 0` (B the controller's `B_j` plus the URDF joint damping) has
    /// a positive real part ([`modes::decay`]), and, with a potential, no direction of
    /// negative stiffness (a saddle is unstable). When conservative (S symmetric, B
    /// positive semidefinite) this is `sym(S)` positive semidefinite, a minimum of the
    /// potential; with a re-solved `K_j` (S not symmetric) it also rules out flutter.
    pub stable: bool,
    /// The smallest eigenvalue of `sym(S)` [N m/rad]: non-negative at a stable minimum.
    pub min_stiffness: f64,
    /// The directions without stiffness at `q`.
    pub singular: Vec<SingularDirection>,
    /// The directions of negative stiffness at `q`: eigenvectors of `sym(S)` with an
    /// eigenvalue below `-without_stiffness · max|λ|`, most negative first. Non-empty at
    /// a saddle (the chain buckles along them).
    pub negative: Vec<SingularDirection>,
    /// The `K_j` at `q` [N m/rad].
    #[cfg_attr(feature = "serde", serde(skip))]
    pub joint_stiffness: DMatrix<f64>,
    /// The search that reached the reported equilibrium (the relaxation's last iterate
    /// when neither converged).
    pub search: Search,
    /// Every distinct equilibrium the two searches reached (configurations more than
    /// [`SAME_EQUILIBRIUM`] apart), the reported one first.
    pub equilibria: Vec<Found>,
    /// Whether the equilibrium is unique: no direction without stiffness of the unloaded
    /// `K_theta` that the load acts along ([`crate::uniqueness()`]), and one equilibrium
    /// found.
    pub unique: bool,
    /// Why not, when not unique.
    pub uniqueness: Option<String>,
    /// The relative threshold for "without stiffness" used ([`Options::rank_tolerance`])
    /// [-].
    pub without_stiffness: f64,
    /// The unloaded `K_theta`'s directions without stiffness that the load acts along.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub loaded_free: Vec<crate::LoadedFreeDirection>,
}

/// The step of one iteration: Newton's, each eigen- (or singular) component divided by
/// its stiffness, floored at `floor` (so a direction without stiffness but with a force
/// along it is followed, at most `max_step`), then capped at `max_step`.
fn newton_step(
    s: &DMatrix<f64>,
    r: &DVector<f64>,
    conservative: bool,
    without_stiffness: f64,
    o: &Options,
) -> DVector<f64> {
    let mut d = if conservative {
        let eigen = SymmetricEigen::new((s + s.transpose()) * 0.5);
        let largest = eigen.eigenvalues.amax();
        let floor = (without_stiffness * largest).max(f64::MIN_POSITIVE);
        let mut d = DVector::zeros(r.len());
        for (i, l) in eigen.eigenvalues.iter().enumerate() {
            let v = eigen.eigenvectors.column(i);
            d += v * (v.dot(r) / l.abs().max(floor));
        }
        d
    } else {
        let svd = s.clone().svd(true, true);
        let largest = svd.singular_values.amax();
        let floor = without_stiffness * largest;
        let (u, vt) = (
            svd.u.as_ref().expect("asked for U"),
            svd.v_t.as_ref().expect("asked for V^T"),
        );
        let mut d = DVector::zeros(r.len());
        for (i, sv) in svd.singular_values.iter().enumerate() {
            if *sv > floor {
                d += vt.row(i).transpose() * (u.column(i).dot(r) / sv);
            }
        }
        d
    };
    let big = d.amax();
    if big > o.max_step {
        d *= o.max_step / big;
    }
    d
}

/// The merit a line search decreases: the potential when there is one, `½ |r|²` else.
fn merit(potential: Option<f64>, r: &DVector<f64>) -> f64 {
    potential.unwrap_or_else(|| 0.5 * r.norm_squared())
}

/// Iterations without progress (a 10 % drop of the best residual, or a step of at least
/// [`WALK`] times [`Options::max_step`]) after which the iteration counts as stalled.
const STALL_ITERATIONS: usize = 12;

/// A step of at least this fraction of [`Options::max_step`] is progress even when the
/// residual does not fall [-]: along a direction without stiffness the iteration walks
/// toward whatever will balance the force (an obstacle), with the residual unchanged or
/// growing; 1e-3 (0.2 mrad by default) is a thousand times the steps of an iteration
/// stuck at a kink of the force balance.
const WALK: f64 = 1e-3;

/// A stalled iteration is accepted as converged when its Newton step moves the points by
/// at most this fraction of their displacement [-]: 1e-4, ten times finer than the 0.1 %
/// the statics promise, reached where the force balance is not smooth enough for Newton
/// to go on (a re-solved `K_j` near a singular configuration)...
const STALL_FRACTION: f64 = 1e-4;

/// ... and its residual is at most this fraction of the scale [-] (a millionth of the
/// load): a force balance that jumps (a discontinuous `K_j`) can make Newton's step tiny
/// while leaving a residual of the size of the jump, and is no equilibrium.
const STALL_RESIDUAL: f64 = 1e-6;

/// The stacked Jacobians of the reported points in their frames (task rows) at `q`.
pub(crate) fn point_jacobians(
    model: &StaticsModel,
    data: &mut StaticsData,
    q: &[f64],
) -> Result<DMatrix<f64>> {
    let chain = model.control.chain();
    let space = model.control.space();
    let poses = fk(chain, &mut data.kin, q)?;
    let rows = space.rows();
    let m = chain.nq();
    let points = model.system.tracked();
    let mut a = DMatrix::zeros(rows.len() * points.len(), m);
    for (i, p) in points.iter().enumerate() {
        jacobian_into(
            chain,
            poses,
            &p.point,
            Frame::Oriented(p.rotation),
            &mut data.jac,
        )?;
        for (k, &row) in rows.iter().enumerate() {
            for c in 0..m {
                a[(i * rows.len() + k, c)] = data.jac[(row, c)];
            }
        }
    }
    Ok(a)
}

/// Every tracked point's displacement from its rest pose at `q`, in its own frame.
pub(crate) fn point_displacements(
    model: &StaticsModel,
    data: &mut StaticsData,
    q: &[f64],
) -> Result<Vec<DVector<f64>>> {
    let poses = fk(model.control.chain(), &mut data.kin, q)?;
    Ok((0..model.system.tracked().len())
        .map(|i| model.system.displacement(poses, i))
        .collect())
}

/// When the iteration stalls at `q` with Newton step `d`: `Some(note)` if the step moves
/// the points by at most [`STALL_FRACTION`] of their displacement (or of 1 µm), so the
/// equilibrium is known that well although the residual cannot be pushed further.
fn settled_to_step(
    model: &StaticsModel,
    data: &mut StaticsData,
    e: &crate::Evaluation,
    d: &DVector<f64>,
) -> Result<Option<String>> {
    if model.system.tracked().is_empty() || e.force.amax() > STALL_RESIDUAL * e.scale {
        return Ok(None);
    }
    let q = &e.q;
    let moved = point_displacements(model, data, q.as_slice())?
        .iter()
        .map(DVector::amax)
        .fold(0.0f64, f64::max);
    let a = point_jacobians(model, data, q.as_slice())?;
    let remaining = (&a * d).amax();
    let bound = STALL_FRACTION * moved.max(simulation::SETTLED_FLOOR);
    Ok((remaining <= bound).then(|| {
        format!(
            "the residual stopped decreasing (the force balance is not smooth here, e.g. K_j \
             re-solved near a singular configuration), but Newton's next step would move the \
             points by only {remaining:.1e} (at most {STALL_FRACTION:.0e} of their {moved:.2e} \
             displacement): the equilibrium is known to that"
        )
    }))
}

/// One descent step on the potential: the eigen-floored Newton step, then Armijo on V
/// (or a halving of the residual). `None` if no step is found.
fn descend(
    model: &StaticsModel,
    data: &mut StaticsData,
    q: &DVector<f64>,
    e: &crate::Evaluation,
    options: &Options,
) -> Result<Option<DVector<f64>>> {
    let residual = e.force.amax();
    let d = newton_step(
        &e.stiffness,
        &e.force,
        true,
        options.without_stiffness(model),
        options,
    );
    let m0 = merit(e.potential, &e.force);
    // The potential's slope along d: ∇V = -r.
    let slope = -e.force.dot(&d);
    let mut alpha = 1.0;
    for _ in 0..=HALVINGS {
        let trial = q + &d * alpha;
        let t = evaluate(model, data, trial.as_slice(), false)?;
        let decrease = merit(t.potential, &t.force) <= m0 + ARMIJO * alpha * slope.min(0.0);
        let contracts = t.force.amax() <= 0.5 * residual;
        if (decrease && slope < 0.0) || contracts {
            return Ok(Some(trial));
        }
        alpha *= 0.5;
    }
    Ok(None)
}

/// One step of pseudo-transient continuation on the force balance (no potential): the
/// chain relaxes through its controller's damper `B_j` as if it had no inertia,
/// `B dq/dt = r(q)`, implicitly, `(S + B/Δt) d = r` (B the identity if `B_j` is not
/// positive definite). A direction without stiffness along which a force acts is then
/// followed (at `Δt B^-1 r` per step) until something balances it, as a damped motion
/// would, and where the equilibria form a family the iteration ends where an overdamped
/// motion would; as the residual falls Δt grows (switched evolution relaxation:
/// `Δt ← Δt |r_old| / |r_new|`) and the step becomes Newton's. A step that more than
/// doubles the residual is refused and Δt quartered. `None` if no step is accepted.
fn continuation(
    model: &StaticsModel,
    data: &mut StaticsData,
    q: &DVector<f64>,
    e: &crate::Evaluation,
    options: &Options,
    dt: &mut Option<f64>,
) -> Result<Option<DVector<f64>>> {
    let residual = e.force.amax();
    let m = q.len();
    let damping = model.control.damping();
    let metric = if damping.clone().cholesky().is_some() {
        damping.clone()
    } else {
        DMatrix::identity(m, m)
    };
    // First step: a pure relaxation step of at most max_step.
    let rate = metric
        .clone()
        .cholesky()
        .map_or_else(|| e.force.clone(), |c| c.solve(&e.force))
        .amax();
    let mut step = dt.unwrap_or(options.max_step / rate.max(f64::MIN_POSITIVE));
    for _ in 0..=HALVINGS {
        let system = &e.stiffness + &metric / step;
        let mut d = match system.clone().lu().solve(&e.force) {
            Some(d) if d.iter().all(|x| x.is_finite()) => d,
            _ => newton_step(
                &system,
                &e.force,
                false,
                options.without_stiffness(model),
                options,
            ),
        };
        let big = d.amax();
        if big > options.max_step {
            d *= options.max_step / big;
        }
        let trial = q + &d;
        let t = evaluate(model, data, trial.as_slice(), false)?;
        let new = t.force.amax();
        if new <= 2.0 * residual {
            // SER, but at least doubling Δt on any decrease: a slow slide (along a contact,
            // say) shrinks the residual by little per step, and plain SER would crawl.
            let ratio = residual / new.max(f64::MIN_POSITIVE);
            let growth = if ratio > 1.0 {
                ratio.clamp(2.0, 10.0)
            } else {
                ratio.max(0.1)
            };
            *dt = Some((step * growth).min(MAX_PSEUDO_STEP));
            return Ok(Some(trial));
        }
        step *= 0.25;
    }
    Ok(None)
}

/// The largest pseudo-time step [s]: past it `I/Δt` is below round-off of any stiffness
/// here, the step is Newton's.
const MAX_PSEUDO_STEP: f64 = 1e15;

/// The static equilibrium of `model` (see [`crate::StaticsModel`]), sought from the
/// desired configuration `q_d` on the force balance `r(q) = 0` ([`evaluate()`], with the
/// exact force and its Jacobian S) by two searches ([`Search`]):
///
/// - Newton: the truncated pseudo-inverse step `S^+ r` with a line search on `½ |r|²`,
///   which follows the branch of equilibria that starts at `q_d` under no load, stable
///   or not;
/// - a relaxation: when the system has a potential V ([`Equilibrium::conservative`]) each
///   step is `Σ_i (v_i · r) / max(|λ_i|, floor) v_i` over the eigenpairs of S (so it
///   always goes downhill in V, also where S is indefinite or singular) and the line
///   search asks V to decrease (Armijo); otherwise pseudo-transient continuation through
///   the damper. It goes downhill, away from a saddle, to where a damped motion rests.
///
/// Steps are capped at [`Options::max_step`]; a step that shrinks `|r|` by half is
/// accepted even when the merit's decrease is lost in round-off (close to the answer).
///
/// The equilibrium reported is Newton's when it converged (the one the linear statics
/// `C_true f` approximates), else the relaxation's; [`Equilibrium::equilibria`] lists
/// both when they differ. At each it reports the points' displacements, `sym(S)`'s
/// smallest eigenvalue, whether it is stable, its directions of negative stiffness and
/// without stiffness ([`SingularDirection`]: a self-motion, along which the points stay
/// put, or a direction that moves a point). Whether the equilibrium is unique is decided
/// at `q_d` ([`crate::uniqueness()`]) and by the searches finding two.
///
/// No equilibrium found (`converged = false`, with the reason in
/// [`Equilibrium::failure`]) when neither search converges: the line search cannot
/// decrease the merit, or [`Options::max_iterations`] are spent.
///
/// # Errors
/// The evaluation's failures ([`evaluate()`]).
pub fn equilibrium(
    model: &StaticsModel,
    data: &mut StaticsData,
    options: &Options,
) -> Result<Equilibrium> {
    let start_evaluations = data.evaluations;
    let without_stiffness = options.without_stiffness(model);
    let mut newton_data = StaticsData::new(model);
    let newton = newton(model, &mut newton_data, options)?;
    let relaxed = relax(model, data, options)?;
    let uniqueness = crate::uniqueness(
        model,
        without_stiffness,
        options.tolerance * relaxed.evaluation.scale,
    )?;
    // The uniqueness test's evaluations: one unloaded and one loaded at q_d.
    let evaluations =
        data.evaluations - start_evaluations + newton_data.evaluations + UNIQUENESS_EVALUATIONS;
    let mut found: Vec<(Outcome, Analysis)> = Vec::new();
    for (outcome, d) in [(newton, &mut newton_data), (relaxed, &mut *data)] {
        if !outcome.converged
            || found
                .iter()
                .any(|(o, _)| (&o.q - &outcome.q).amax() <= SAME_EQUILIBRIUM)
        {
            // Keep a failed relaxation as the last iterate to report when nothing converged.
            if found.is_empty() && !outcome.converged && outcome.search == Search::Relaxation {
                let analysis = analyse(model, d, &outcome.evaluation, without_stiffness)?;
                return Ok(report(
                    model,
                    options,
                    outcome,
                    analysis,
                    Vec::new(),
                    &uniqueness,
                    without_stiffness,
                    evaluations,
                ));
            }
            continue;
        }
        let analysis = analyse(model, d, &outcome.evaluation, without_stiffness)?;
        found.push((outcome, analysis));
    }
    let equilibria: Vec<Found> = found
        .iter()
        .map(|(o, a)| Found {
            search: o.search,
            q: o.q.clone(),
            residual: o.evaluation.force.amax(),
            stable: a.stable,
            min_stiffness: a.min_stiffness,
            negative: a.negative.clone(),
            singular: a.singular.clone(),
            displacements: a.displacements.clone(),
        })
        .collect();
    let (outcome, analysis) = found.swap_remove(0);
    Ok(report(
        model,
        options,
        outcome,
        analysis,
        equilibria,
        &uniqueness,
        without_stiffness,
        evaluations,
    ))
}

/// Evaluations [`crate::uniqueness()`] makes (the unloaded and the loaded chain at `q_d`).
const UNIQUENESS_EVALUATIONS: usize = 2;

/// The answer from the reported search's outcome and analysis.
#[allow(clippy::too_many_arguments)]
fn report(
    model: &StaticsModel,
    options: &Options,
    outcome: Outcome,
    analysis: Analysis,
    equilibria: Vec<Found>,
    uniqueness: &crate::Uniqueness,
    without_stiffness: f64,
    evaluations: usize,
) -> Equilibrium {
    let names = model.control.chain().joint_names();
    let several = equilibria.len() > 1;
    let unique = uniqueness.unique() && !several;
    let why = uniqueness.describe(&names).or_else(|| {
        several.then(|| {
            format!(
                "the equilibrium is not unique: the searches from q_d reached {} distinct \
                 equilibria (listed in `equilibria`)",
                equilibria.len()
            )
        })
    });
    let e = outcome.evaluation;
    Equilibrium {
        converged: outcome.converged,
        failure: outcome.failure,
        note: outcome.note,
        search: outcome.search,
        q: outcome.q,
        iterations: outcome.iterations,
        evaluations,
        residual: e.force.amax(),
        residual_tolerance: options.tolerance * e.scale,
        conservative: e.potential.is_some(),
        potential: e.potential,
        displacements: analysis.displacements,
        stiffness: e.stiffness,
        min_stiffness: analysis.min_stiffness,
        stable: analysis.stable,
        negative: analysis.negative,
        singular: analysis.singular,
        joint_stiffness: e.joint_stiffness,
        without_stiffness,
        equilibria,
        unique,
        uniqueness: why,
        loaded_free: uniqueness.directions.clone(),
    }
}

/// Where one search ended.
#[derive(Debug, Clone)]
struct Outcome {
    search: Search,
    converged: bool,
    failure: Option<String>,
    note: Option<String>,
    q: DVector<f64>,
    iterations: usize,
    /// The evaluation at `q`, with its stiffness.
    evaluation: crate::Evaluation,
}

/// Newton on the force balance from `q_d` ([`Search::Newton`]): `d = S^+ r` (singular
/// values under [`Options::without_stiffness`] of the largest dropped), capped at
/// [`Options::max_step`], halved until `|r|²` falls by Armijo's fraction (`d` is a
/// descent direction of `½ |r|²` wherever `S S^+ r` has a component along r). Stops,
/// unconverged, when no halving decreases `|r|`, or after [`Options::max_iterations`].
fn newton(model: &StaticsModel, data: &mut StaticsData, options: &Options) -> Result<Outcome> {
    let without_stiffness = options.without_stiffness(model);
    let mut q = model.q_d.clone();
    let mut e = evaluate(model, data, q.as_slice(), true)?.clone();
    let mut iterations = 0;
    let mut failure = None;
    let mut converged = false;
    loop {
        let residual = e.force.amax();
        if residual <= options.tolerance * e.scale {
            converged = true;
            break;
        }
        if iterations >= options.max_iterations {
            failure = Some(format!(
                "Newton from q_d: |r| = {residual:.3e} N m after {iterations} iterations"
            ));
            break;
        }
        iterations += 1;
        let d = newton_step(&e.stiffness, &e.force, false, without_stiffness, options);
        let m0 = e.force.norm_squared();
        let mut alpha = 1.0;
        let mut next = None;
        for _ in 0..=HALVINGS {
            let trial = &q + &d * alpha;
            let t = evaluate(model, data, trial.as_slice(), false)?;
            if t.force.norm_squared() <= (1.0 - 2.0 * ARMIJO * alpha) * m0 {
                next = Some(trial);
                break;
            }
            alpha *= 0.5;
        }
        let Some(next) = next else {
            failure = Some(format!(
                "Newton from q_d: no step decreases |r| = {residual:.3e} N m"
            ));
            break;
        };
        q = next;
        e = evaluate(model, data, q.as_slice(), true)?.clone();
    }
    Ok(Outcome {
        search: Search::Newton,
        converged,
        failure,
        note: None,
        q,
        iterations,
        evaluation: e,
    })
}

/// The relaxation from `q_d` ([`Search::Relaxation`]): [`descend`] on the potential, or
/// [`continuation`] on the force balance, with the stall rules ([`STALL_ITERATIONS`],
/// [`WALK`], [`settled_to_step`]).
fn relax(model: &StaticsModel, data: &mut StaticsData, options: &Options) -> Result<Outcome> {
    let without_stiffness = options.without_stiffness(model);
    let mut q = model.q_d.clone();
    let mut iterations = 0;
    let mut failure = None;
    let mut note = None;
    let mut e = evaluate(model, data, q.as_slice(), true)?.clone();
    let mut converged = false;
    // The pseudo-time step of the force-balance iteration [s per unit of the identity
    // metric], and the best residual so far with the iteration it was reached at.
    let mut dt: Option<f64> = None;
    let mut best = (f64::INFINITY, 0usize);
    let mut walked = false;
    loop {
        let residual = e.force.amax();
        if residual <= options.tolerance * e.scale {
            converged = true;
            break;
        }
        // Progress: the residual fell by 10 %, or the last step walked ([`WALK`]).
        if residual < 0.9 * best.0 || walked {
            best = (residual.min(best.0), iterations);
        }
        let stalled = iterations >= best.1 + STALL_ITERATIONS;
        if iterations >= options.max_iterations || stalled {
            let d = newton_step(
                &e.stiffness,
                &e.force,
                e.potential.is_some(),
                without_stiffness,
                options,
            );
            if let Some(n) = settled_to_step(model, data, &e, &d)? {
                converged = true;
                note = Some(n);
            } else {
                failure = Some(format!(
                    "no equilibrium found in {iterations} iterations: |r| = {residual:.3e} N m \
                     is still above {:.3e} N m{}",
                    options.tolerance * e.scale,
                    if stalled {
                        " and has stopped decreasing (a force with nothing to balance it, or a \
                         force balance that jumps: K_j(q) discontinuous)"
                    } else {
                        ""
                    }
                ));
            }
            break;
        }
        iterations += 1;
        let next = if e.potential.is_some() {
            descend(model, data, &q, &e, options)?
        } else {
            continuation(model, data, &q, &e, options, &mut dt)?
        };
        let Some(next) = next else {
            let d = newton_step(
                &e.stiffness,
                &e.force,
                e.potential.is_some(),
                without_stiffness,
                options,
            );
            if let Some(n) = settled_to_step(model, data, &e, &d)? {
                converged = true;
                note = Some(n);
            } else {
                failure = Some(format!(
                    "no equilibrium found: no step decreases the {} from |r| = {residual:.3e} \
                     N m (a force with nothing to balance it, or a stiffness the step cannot \
                     follow)",
                    if e.potential.is_some() {
                        "potential"
                    } else {
                        "residual"
                    }
                ));
            }
            break;
        };
        walked = (&next - &q).amax() >= WALK * options.max_step;
        q = next;
        e = evaluate(model, data, q.as_slice(), true)?.clone();
    }
    Ok(Outcome {
        search: Search::Relaxation,
        converged,
        failure,
        note,
        q,
        iterations,
        evaluation: e,
    })
}
