//! The entry points: [`solve`], [`solve_with`], [`joint_stiffness_with`], [`evaluate`],
//! [`evaluate_with`], [`bounded_with`].

use nalgebra::DMatrix;

use crate::active_stiffness::fit_active_stiffness;
use crate::evaluate::evaluate_into;
use crate::exact::fit_exact;
use crate::free_end::fit_free_end;
use crate::paper::fit_paper;
use crate::workspace::FitInfo;
use crate::{
    Arms, Axis, Error, Evaluation, Method, Problem, Solution, Workspace, active_stiffness, exact,
    free_end, paper,
};

/// Solves `problem` at the virtual arms `arms` with `method` ([`paper`],
/// [`active_stiffness`], [`free_end`] or [`exact`]) and evaluates the result; makes a
/// fresh [`Workspace`] (use [`solve_with`] in a loop).
///
/// # Errors
///
/// As the method's function.
///
/// # Examples
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use solver::{Arms, Method, Options, Problem, Target};
/// let contact = Target::with_unit_weights(DMatrix::from_element(1, 1, 1.0 / 300.0))?;
/// let k_o = DMatrix::from_element(1, 1, 100.0);
/// let p = Problem::new(1, 1, &[contact], &[0], Some(&k_o), Options::default())?;
/// let (j0, j1) = (DMatrix::from_row_slice(1, 2, &[1.0, 0.0]), DMatrix::from_row_slice(1, 2, &[0.0, 1.0]));
/// let jm = DMatrix::from_element(1, 1, 1.0);
/// let s = solver::solve(&p, &Arms { j0: &j0, j1: &j1, a: &jm, jm: &jm }, "paper".parse()?)?;
/// assert_eq!(s.method, Method::Paper);
/// approx::assert_relative_eq!(s.joint_stiffness[(0, 0)], 200.0, epsilon = 1e-9);
/// # Ok::<(), solver::Error>(())
/// ```
pub fn solve(problem: &Problem, arms: &Arms<'_>, method: Method) -> Result<Solution, Error> {
    solve_with(problem, arms, method, &mut Workspace::new())
}

/// [`solve`] with caller-owned scratch.
///
/// # Errors
///
/// As the method's function.
pub fn solve_with(
    problem: &Problem,
    arms: &Arms<'_>,
    method: Method,
    ws: &mut Workspace,
) -> Result<Solution, Error> {
    match method {
        Method::Paper => paper(problem, arms, ws),
        Method::ActiveStiffness => active_stiffness(problem, arms, ws),
        Method::FreeEnd => free_end(problem, arms, ws),
        Method::Exact => exact(problem, arms, ws),
    }
}

/// The fit of `method`, its `K_j` left in `ws.joint_stiffness`.
fn fit(
    problem: &Problem,
    arms: &Arms<'_>,
    method: Method,
    ws: &mut Workspace,
) -> Result<FitInfo, Error> {
    arms.check(problem)?;
    let (s, k_j) = (&mut ws.s, &mut ws.joint_stiffness);
    let info = match method {
        Method::Paper => fit_paper(problem, arms, s, k_j),
        Method::ActiveStiffness => fit_active_stiffness(problem, arms, s, k_j),
        Method::FreeEnd => fit_free_end(problem, arms, s, k_j, Method::FreeEnd),
        Method::Exact => fit_exact(problem, arms, s, k_j),
    }?;
    ws.fit = info;
    Ok(info)
}

/// What a control tick needs of a solve: `K_j` and whether the target is realizable.
#[derive(Debug, Clone, Copy)]
pub struct Fit<'w> {
    /// `K_j` (m x m), borrowed from the workspace until its next use.
    pub joint_stiffness: &'w DMatrix<f64>,
    /// The rank of what the method inverts ([`Solution::rank`]).
    pub rank: usize,
    /// `rank` equals the number of rows the method fits ([`Solution::realizable`]).
    pub realizable: bool,
}

/// The joint stiffness `K_j` alone, for control loops: what
/// [`solve_with`]`(problem, arms, method, ws)?.joint_stiffness` returns (the same
/// arithmetic, so the same bits), with its rank and realizability, without `C_j`, the model
/// (25), the residual (26) and the closed-chain [`Evaluation`]. Allocates nothing once `ws`
/// has served a problem of this size ([`Workspace::with_capacity`]).
///
/// # Errors
///
/// As the method's function.
///
/// # Examples
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use solver::{Arms, Method, Options, Problem, Target, Workspace};
/// let contact = Target::with_unit_weights(DMatrix::from_element(1, 1, 1.0 / 300.0))?;
/// let k_o = DMatrix::from_element(1, 1, 100.0);
/// let p = Problem::new(1, 1, &[contact], &[0], Some(&k_o), Options::default())?;
/// let (mut j0, j1) = (DMatrix::from_row_slice(1, 2, &[1.0, 0.0]), DMatrix::from_row_slice(1, 2, &[0.0, 1.0]));
/// let mut jm = DMatrix::from_element(1, 1, 1.0);
/// let mut ws = Workspace::new();
/// for step in 0..3 {
///     // ... a control loop refills the arms from the new configuration ...
///     jm[(0, 0)] = 1.0 + 0.1 * step as f64;
///     j0[(0, 0)] = jm[(0, 0)];
///     let fit = solver::joint_stiffness_with(&p, &Arms { j0: &j0, j1: &j1, a: &jm, jm: &jm }, Method::Paper, &mut ws)?;
///     // K_j = J_m^T (K*_c - K_o) J_m for one point.
///     approx::assert_relative_eq!(fit.joint_stiffness[(0, 0)], 200.0 * jm[(0, 0)].powi(2), epsilon = 1e-9);
///     assert!(fit.realizable);
/// }
/// # Ok::<(), solver::Error>(())
/// ```
pub fn joint_stiffness_with<'w>(
    problem: &Problem,
    arms: &Arms<'_>,
    method: Method,
    ws: &'w mut Workspace,
) -> Result<Fit<'w>, Error> {
    let info = fit(problem, arms, method, ws)?;
    Ok(Fit {
        joint_stiffness: &ws.joint_stiffness,
        rank: info.rank,
        realizable: info.rank == info.fitted_rows,
    })
}

/// Checks a caller's `K_j` against the problem: m x m and finite.
fn check_joint_stiffness(problem: &Problem, k_j: &DMatrix<f64>) -> Result<(), Error> {
    let m = problem.dof();
    for (axis, got) in [(Axis::Rows, k_j.nrows()), (Axis::Columns, k_j.ncols())] {
        if got != m {
            return Err(Error::Dimension {
                what: "joint_stiffness",
                axis,
                expected: m,
                got,
            });
        }
    }
    if !crate::dense::is_finite(k_j) {
        return Err(Error::NonFinite {
            what: "joint_stiffness",
        });
    }
    Ok(())
}

/// Whether the low-rank form the last fit left in `ws` is exactly `k_j`.
fn fitted(ws: &Workspace, k_j: &DMatrix<f64>) -> bool {
    ws.fit.low_rank
        && ws.joint_stiffness.shape() == k_j.shape()
        && ws
            .joint_stiffness
            .iter()
            .zip(k_j.iter())
            .all(|(a, b)| a.to_bits() == b.to_bits())
}

/// Evaluates a joint stiffness `K_j` (m x m) on the true closed chain: the closed-chain
/// stiffness `K_theta = K_j + J_m^T K_o J_m`, the true point compliance
/// `C_true = A K_theta^+ A^T` (r x r, each point in its own frame) when it is bounded, its
/// relative error against `C*`, and the stability of the closed chain and of the free arm
/// (see [`Evaluation`] for the exact tests). `K_j` need not be symmetric; stability looks
/// at its symmetric part.
///
/// # Errors
///
/// [`Arms::check`]'s errors; [`Error::Dimension`] / [`Error::NonFinite`] for a
/// `joint_stiffness` of the wrong size or with a NaN.
///
/// # Examples
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use solver::{Arms, Options, Problem, Target};
/// // Two unit joints in series along one task axis; contact at the tip, no object.
/// let contact = Target::with_unit_weights(DMatrix::from_element(1, 1, 0.5))?;
/// let p = Problem::new(2, 1, &[contact], &[0], None, Options::default())?;
/// let jm = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
/// let (j0, j1) = (DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]), DMatrix::from_row_slice(1, 3, &[0.0, 0.0, 1.0]));
/// let arms = Arms { j0: &j0, j1: &j1, a: &jm, jm: &jm };
/// // Two springs of 1 N/m in series: compliance 2 m/N.
/// let e = solver::evaluate(&p, &arms, &DMatrix::identity(2, 2))?;
/// assert!(e.bounded && e.stable && e.free_arm_stable);
/// approx::assert_relative_eq!(e.true_compliance.unwrap()[(0, 0)], 2.0, epsilon = 1e-12);
/// approx::assert_relative_eq!(e.compliance_error.unwrap(), 3.0, epsilon = 1e-12);
/// # Ok::<(), solver::Error>(())
/// ```
pub fn evaluate(
    problem: &Problem,
    arms: &Arms<'_>,
    joint_stiffness: &DMatrix<f64>,
) -> Result<Evaluation, Error> {
    evaluate_with(problem, arms, joint_stiffness, &mut Workspace::new()).cloned()
}

/// [`evaluate`] with caller-owned scratch: allocates nothing once `ws` has served a
/// problem of this size. When `joint_stiffness` is the `K_j` the last
/// [`joint_stiffness_with`] left in `ws` (bit for bit), its low-rank form is reused.
///
/// # Errors
///
/// As [`evaluate`].
pub fn evaluate_with<'w>(
    problem: &Problem,
    arms: &Arms<'_>,
    joint_stiffness: &DMatrix<f64>,
    ws: &'w mut Workspace,
) -> Result<&'w Evaluation, Error> {
    assess(problem, arms, joint_stiffness, true, ws)?;
    Ok(&ws.evaluation)
}

/// Whether every point is restrained by `joint_stiffness` on the closed chain
/// ([`Evaluation::bounded`]), without the rest of the evaluation: the one test a control
/// tick always runs. Allocates nothing once `ws` has served a problem of this size.
///
/// # Errors
///
/// As [`evaluate`].
pub fn bounded_with(
    problem: &Problem,
    arms: &Arms<'_>,
    joint_stiffness: &DMatrix<f64>,
    ws: &mut Workspace,
) -> Result<bool, Error> {
    assess(problem, arms, joint_stiffness, false, ws)?;
    Ok(ws.evaluation.bounded)
}

fn assess(
    problem: &Problem,
    arms: &Arms<'_>,
    joint_stiffness: &DMatrix<f64>,
    full: bool,
    ws: &mut Workspace,
) -> Result<(), Error> {
    arms.check(problem)?;
    check_joint_stiffness(problem, joint_stiffness)?;
    let low_rank = fitted(ws, joint_stiffness);
    evaluate_into(
        problem,
        arms,
        joint_stiffness,
        low_rank,
        full,
        &mut ws.s,
        &mut ws.evaluation,
    )
}
