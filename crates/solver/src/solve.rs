//! [`solve`] and [`solve_with`]: pick a method by name.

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
