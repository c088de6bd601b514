//! [`solve`] and [`solve_with`]: pick a method by name.

use nalgebra::DMatrix;

use crate::active_stiffness::fit_active_stiffness;
use crate::exact::fit_exact;
use crate::free_end::fit_free_end;
use crate::paper::fit_paper;
use crate::{
    Error, Method, Problem, Solution, Workspace, active_stiffness, exact, free_end, paper,
};

/// Solves `problem` with `method` ([`paper`], [`active_stiffness`], [`free_end`] or
/// [`exact`]) and evaluates the result; makes a fresh [`Workspace`] (use [`solve_with`] in
/// a loop).
///
/// # Errors
///
/// As the method's function.
///
/// # Examples
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use solver::{Method, Options, Problem};
/// let jm = DMatrix::from_element(1, 1, 1.0);
/// let p = Problem::new(
///     DMatrix::from_row_slice(1, 2, &[1.0, 0.0]), DMatrix::from_row_slice(1, 2, &[0.0, 1.0]),
///     jm.clone(), jm, Some(DMatrix::from_element(1, 1, 100.0)),
///     DMatrix::from_element(1, 1, 1.0 / 300.0), DVector::from_element(1, 1.0),
///     0..1, vec![0], Options::default(),
/// ).unwrap();
/// let s = solver::solve(&p, "paper".parse().unwrap()).unwrap();
/// assert_eq!(s.method, Method::Paper);
/// approx::assert_relative_eq!(s.joint_stiffness[(0, 0)], 200.0, epsilon = 1e-9);
/// ```
pub fn solve(problem: &Problem, method: Method) -> Result<Solution, Error> {
    solve_with(problem, method, &mut Workspace::new())
}

/// [`solve`] with caller-owned scratch.
///
/// # Errors
///
/// As the method's function.
pub fn solve_with(
    problem: &Problem,
    method: Method,
    ws: &mut Workspace,
) -> Result<Solution, Error> {
    match method {
        Method::Paper => paper(problem, ws),
        Method::ActiveStiffness => active_stiffness(problem, ws),
        Method::FreeEnd => free_end(problem, ws),
        Method::Exact => exact(problem, ws),
    }
}

/// The joint stiffness `K_j` alone, for control loops: what
/// [`solve_with`]`(problem, method, ws)?.joint_stiffness` returns (the same arithmetic, so
/// the same bits), without `C_j`, the model (25), the residual (26) and the closed-chain
/// [`Evaluation`](crate::Evaluation). The result lives in `ws` until its next use; clone it
/// to keep it.
///
/// The problem is validated as by every solver (an edited field gives its error, never a
/// panic); with a reused `ws` and unchanged `C*`, `K_o` and options (only the Jacobians
/// change between control steps) the definite checks and `K* = (C*)^-1` are not redone
/// (see [`Workspace`]).
///
/// # Errors
///
/// As the method's function.
///
/// # Examples
///
/// ```
/// use nalgebra::{DMatrix, DVector};
/// use solver::{Method, Options, Problem, Workspace};
/// let jm = DMatrix::from_element(1, 1, 1.0);
/// let p = Problem::new(
///     DMatrix::from_row_slice(1, 2, &[1.0, 0.0]), DMatrix::from_row_slice(1, 2, &[0.0, 1.0]),
///     jm.clone(), jm, Some(DMatrix::from_element(1, 1, 100.0)),
///     DMatrix::from_element(1, 1, 1.0 / 300.0), DVector::from_element(1, 1.0),
///     0..1, vec![0], Options::default(),
/// ).unwrap();
/// let mut ws = Workspace::new();
/// let full = solver::solve_with(&p, Method::Paper, &mut ws).unwrap();
/// let kj = solver::joint_stiffness_with(&p, Method::Paper, &mut ws).unwrap();
/// assert_eq!(kj, &full.joint_stiffness);
/// approx::assert_relative_eq!(kj[(0, 0)], 200.0, epsilon = 1e-9);
/// ```
pub fn joint_stiffness_with<'w>(
    problem: &Problem,
    method: Method,
    ws: &'w mut Workspace,
) -> Result<&'w DMatrix<f64>, Error> {
    let prepared = ws.prepare(problem)?;
    let fitted = match method {
        Method::Paper => fit_paper(problem, &prepared, ws).map(|(f, _)| f),
        Method::ActiveStiffness => fit_active_stiffness(problem, &prepared),
        Method::FreeEnd => fit_free_end(problem, &prepared, Method::FreeEnd, ws).map(|(f, _)| f),
        Method::Exact => fit_exact(problem, &prepared).map(|(f, _)| f),
    };
    ws.restore(prepared);
    ws.joint_stiffness = fitted?.joint_stiffness;
    Ok(&ws.joint_stiffness)
}
