//! [`equilibrium()`]: Newton with a line search on the force balance, and what the
//! stiffness at the answer says about it ([`SingularDirection`]).

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use kinematics::{Frame, fk, jacobian_into};

use crate::data::StaticsData;
use crate::error::Result;
use crate::evaluate::{displacement, evaluate};
use crate::model::StaticsModel;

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
    /// A direction is without stiffness when its eigenvalue (or singular value) of S is
    /// at most this fraction of the largest [-] (default 1e-9, the solver's
    /// `rank_tolerance`; at least [`DIFFERENCED`] where S holds central differences).
    pub rank_tolerance: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_iterations: 100,
            tolerance: 1e-10,
            max_step: 0.2,
            rank_tolerance: solver::DEFAULT_RANK_TOLERANCE,
        }
    }
}

/// The relative accuracy of a stiffness that holds central differences (STYLE.md's
/// central h = 1e-6 recipe, rel. tol. 1e-6) [-]: below it a direction counts as without
/// stiffness whatever `Options::rank_tolerance` says.
pub const DIFFERENCED: f64 = 1e-6;

/// Armijo's sufficient-decrease constant [-] (the usual 1e-4).
const ARMIJO: f64 = 1e-4;
/// Step halvings tried by the line search before giving up (2^-40 ≈ 1e-12).
const HALVINGS: usize = 40;

/// A direction of joint space along which the stiffness S at the answer vanishes.
#[derive(Debug, Clone, PartialEq)]
pub struct SingularDirection {
    /// The unit joint-space direction n.
    pub direction: DVector<f64>,
    /// Its eigenvalue (potential) or singular value (force balance) of S [N m/rad].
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

/// The answer of [`equilibrium()`].
#[derive(Debug, Clone)]
pub struct Equilibrium {
    /// Whether `|r|_∞ <= tolerance · scale` was reached.
    pub converged: bool,
    /// Why not, when not.
    pub failure: Option<String>,
    /// A remark on how it converged, if worth one (a residual that stopped decreasing
    /// once the equilibrium was known to 1e-4 of the displacement).
    pub note: Option<String>,
    /// The last iterate (the equilibrium if converged) [rad or m].
    pub q: DVector<f64>,
    /// Newton iterations made.
    pub iterations: usize,
    /// Force evaluations made (with the line search's, and a re-solved `K_j`'s
    /// finite-difference probes counted as one each).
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
    pub potential: Option<f64>,
    /// Each reported point's displacement from its pose at `q_d`, in its frame (l rows)
    /// [m, rad], in the model's order.
    pub displacements: Vec<(String, DVector<f64>)>,
    /// S at `q` [N m/rad].
    pub stiffness: DMatrix<f64>,
    /// The smallest eigenvalue of `sym(S)` [N m/rad]: non-negative at a stable minimum.
    pub min_stiffness: f64,
    /// No motion about the equilibrium grows: no eigenvalue of the linearised
    /// `M(q) q̈ + B q̇ + S q = 0` (B the controller's `B_j` plus the URDF joint damping) has
    /// a positive real part ([`modes::decay`]). When conservative (S symmetric, B
    /// positive semidefinite) this is `sym(S)` positive semidefinite, a minimum of the
    /// potential; with a re-solved `K_j` (S not symmetric) it also rules out flutter.
    pub stable: bool,
    /// The directions without stiffness at `q`.
    pub singular: Vec<SingularDirection>,
    /// The `K_j` at `q` [N m/rad].
    pub joint_stiffness: DMatrix<f64>,
}

/// The step of one iteration: Newton's, each eigen- (or singular) component divided by
/// its stiffness, floored at `floor` (so a direction without stiffness but with a force
/// along it is followed, at most `max_step`), then capped at `max_step`.
fn newton_step(
    s: &DMatrix<f64>,
    r: &DVector<f64>,
    conservative: bool,
    o: &Options,
) -> DVector<f64> {
    let mut d = if conservative {
        let eigen = SymmetricEigen::new((s + s.transpose()) * 0.5);
        let largest = eigen.eigenvalues.amax();
        let floor = (o.rank_tolerance * largest).max(f64::MIN_POSITIVE);
        let mut d = DVector::zeros(r.len());
        for (i, l) in eigen.eigenvalues.iter().enumerate() {
            let v = eigen.eigenvectors.column(i);
            d += v * (v.dot(r) / l.abs().max(floor));
        }
        d
    } else {
        let svd = s.clone().svd(true, true);
        let largest = svd.singular_values.amax();
        let floor = o.rank_tolerance * largest;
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
fn point_jacobians(
    model: &StaticsModel,
    data: &mut StaticsData,
    q: &[f64],
) -> Result<DMatrix<f64>> {
    let chain = model.control.chain();
    let space = model.control.space();
    let poses = fk(chain, &mut data.kin, q)?;
    let rows = space.rows();
    let m = chain.nq();
    let mut a = DMatrix::zeros(rows.len() * model.points.len(), m);
    for (i, p) in model.points.iter().enumerate() {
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
fn point_displacements(
    model: &StaticsModel,
    data: &mut StaticsData,
    q: &[f64],
) -> Result<Vec<DVector<f64>>> {
    let space = model.control.space();
    let poses = fk(model.control.chain(), &mut data.kin, q)?;
    Ok(model
        .points
        .iter()
        .zip(&model.point_rest)
        .map(|(p, rest)| displacement(poses, &p.point, &p.rotation, rest, space))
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
    if model.points.is_empty() || e.force.amax() > STALL_RESIDUAL * e.scale {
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
    let d = newton_step(&e.stiffness, &e.force, true, options);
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
            _ => newton_step(&system, &e.force, false, options),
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

/// The static equilibrium of `model` (see [`crate::StaticsModel`]): Newton from the
/// desired configuration `q_d` on the force balance `r(q) = 0` ([`evaluate()`]), with the
/// exact force and its Jacobian S. When the system has a potential V
/// ([`Equilibrium::conservative`]) each step is `Σ_i (v_i · r) / max(|λ_i|, floor) v_i`
/// over the eigenpairs of S (so it always goes downhill in V, also where S is
/// indefinite or singular) and the line search asks V to decrease (Armijo); otherwise
/// the step is the truncated pseudo-inverse `S^+ r` and the merit `½ |r|²`. Steps are
/// capped at [`Options::max_step`]; a step that shrinks `|r|` by half is accepted even
/// when the merit's decrease is lost in round-off (close to the answer).
///
/// At the last iterate it reports each point's displacement, `sym(S)`'s smallest
/// eigenvalue, and the directions without stiffness ([`SingularDirection`]): a
/// self-motion (the points stay put: their displacements are still determined) or a
/// direction that moves a point with nothing to restore it (they are not).
///
/// No equilibrium found (`converged = false`, with the reason in
/// [`Equilibrium::failure`]) when the line search cannot decrease the merit, or after
/// [`Options::max_iterations`].
///
/// # Errors
/// The evaluation's failures ([`evaluate()`]).
pub fn equilibrium(
    model: &StaticsModel,
    data: &mut StaticsData,
    options: &Options,
) -> Result<Equilibrium> {
    let start_evaluations = data.evaluations;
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
            let d = newton_step(&e.stiffness, &e.force, e.potential.is_some(), options);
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
            let d = newton_step(&e.stiffness, &e.force, e.potential.is_some(), options);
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
    let residual = e.force.amax();
    let chain = model.control.chain();
    let displacements = model
        .points
        .iter()
        .map(|p| p.name.clone())
        .zip(point_displacements(model, data, q.as_slice())?)
        .collect();
    let a = point_jacobians(model, data, q.as_slice())?;
    let sym = (&e.stiffness + e.stiffness.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(sym);
    let largest = eigen.eigenvalues.amax();
    let min_stiffness = eigen.eigenvalues.min();
    let dm = dynamics::Model::new(chain);
    let mut dd = dynamics::Data::new(&dm);
    let mass = dynamics::crba(&dm, &mut dd, q.as_slice())
        .map_err(|e| crate::Error::Invalid {
            what: "mass matrix",
            reason: e.to_string(),
        })?
        .clone();
    let damping = model.control.damping() + DMatrix::from_diagonal(dm.damping());
    let stable = match modes::decay(&mass, &damping, &e.stiffness) {
        Ok(d) => d.unstable == 0,
        // No decomposition (a pathological S): fall back to the symmetric test.
        Err(_) => min_stiffness >= -options.rank_tolerance * largest,
    };
    let conservative = e.potential.is_some();
    // Where S holds central differences (a re-solved K_j's derivative, a contact's
    // stiffness) it is known to about 1e-6 of its largest entry, and nothing smaller can
    // be told from zero.
    let without_stiffness = if e.differenced {
        DIFFERENCED.max(options.rank_tolerance)
    } else {
        options.rank_tolerance
    };
    let mut directions: Vec<(f64, DVector<f64>)> = Vec::new();
    if conservative {
        for (i, l) in eigen.eigenvalues.iter().enumerate() {
            if l.abs() <= without_stiffness * largest {
                directions.push((*l, eigen.eigenvectors.column(i).into_owned()));
            }
        }
    } else {
        let svd = e.stiffness.clone().svd(false, true);
        let top = svd.singular_values.amax();
        let vt = svd.v_t.as_ref().expect("asked for V^T");
        for (i, sv) in svd.singular_values.iter().enumerate() {
            if *sv <= without_stiffness * top {
                directions.push((*sv, vt.row(i).transpose()));
            }
        }
    }
    let a_norm = a.norm();
    let names = chain.joint_names();
    let singular = directions
        .into_iter()
        .map(|(stiffness, direction)| {
            let point_motion = (&a * &direction).norm();
            let points_determined = point_motion <= solver::BOUNDED_TOLERANCE * a_norm;
            let description = describe(
                &direction,
                &names,
                stiffness,
                point_motion,
                points_determined,
            );
            SingularDirection {
                direction,
                stiffness,
                point_motion,
                points_determined,
                description,
            }
        })
        .collect();
    Ok(Equilibrium {
        converged,
        failure,
        note,
        q,
        iterations,
        evaluations: data.evaluations - start_evaluations,
        residual,
        residual_tolerance: options.tolerance * e.scale,
        conservative,
        potential: e.potential,
        displacements,
        stiffness: e.stiffness,
        min_stiffness,
        stable,
        singular,
        joint_stiffness: e.joint_stiffness,
    })
}

/// A sentence for a direction without stiffness: its largest joint components, and
/// whether the points move along it.
fn describe(
    n: &DVector<f64>,
    names: &[&str],
    stiffness: f64,
    point_motion: f64,
    determined: bool,
) -> String {
    let mut order: Vec<usize> = (0..n.len()).collect();
    order.sort_by(|&a, &b| n[b].abs().total_cmp(&n[a].abs()));
    // Flip the sign so the largest component reads positive.
    let sign = if n[order[0]] < 0.0 { -1.0 } else { 1.0 };
    let joints: Vec<String> = order
        .iter()
        .take(4)
        .filter(|&&i| n[i].abs() >= 0.05)
        .map(|&i| format!("{} {:+.2}", names[i], sign * n[i]))
        .collect();
    if determined {
        format!(
            "a self-motion without stiffness ({:.1e} N m/rad) moving {}: the points stay \
             put along it ({point_motion:.1e} m/rad), so their displacements are determined \
             but q is not (it rests wherever the motion stopped)",
            stiffness,
            joints.join(", ")
        )
    } else {
        format!(
            "a direction without stiffness ({:.1e} N m/rad) moving {} that moves the points \
             ({point_motion:.2e} m/rad): nothing restores them along it, so their \
             displacements are not determined",
            stiffness,
            joints.join(", ")
        )
    }
}
