//! [`Workspace`]: caller-owned scratch for repeated solves.

use nalgebra::DMatrix;

use crate::problem::Prepared;
use crate::{Error, Problem};

/// Scratch reused across [`solve_with`](crate::solve_with) and
/// [`joint_stiffness_with`](crate::joint_stiffness_with) calls (STYLE.md: solvers take
/// caller-owned scratch). It may be shared between problems of any size; results never
/// depend on what a workspace held before.
///
/// It holds:
/// - the validated target and object stiffness (`K* = (C*)^-1` blockwise, the checked
///   `K_o`) with a copy of the inputs they came from (`C*`, `K_o`, `rank_tolerance`, the
///   contact rows). A later problem with bit-identical inputs (the usual control loop: the
///   Jacobians change, the targets do not) skips the symmetric / definite checks and the
///   block inverses; every other rule of [`Problem::validate`] (sizes, finiteness,
///   weights, options) is still checked on every call, so an edited field is always caught;
/// - the joint stiffness returned by [`joint_stiffness_with`](crate::joint_stiffness_with).
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    /// The inputs of the last successful validation.
    key: Option<Key>,
    /// Its result, taken out by [`Workspace::prepare`] and put back by
    /// [`Workspace::restore`] (`None` after a solve that failed half way).
    prepared: Option<Prepared>,
    /// `K_j` of the last [`joint_stiffness_with`](crate::joint_stiffness_with).
    pub(crate) joint_stiffness: DMatrix<f64>,
}

/// The exact inputs a [`Prepared`] was computed from.
#[derive(Debug, Clone)]
struct Key {
    target_compliance: DMatrix<f64>,
    object_stiffness: Option<DMatrix<f64>>,
    rank_tolerance: f64,
    contact_start: usize,
}

impl Key {
    fn of(problem: &Problem) -> Self {
        Self {
            target_compliance: problem.target_compliance.clone(),
            object_stiffness: problem.object_stiffness.clone(),
            rank_tolerance: problem.options.rank_tolerance,
            contact_start: problem.contact_rows.start,
        }
    }

    /// The inputs of the expensive checks are bit-identical.
    fn matches(&self, problem: &Problem) -> bool {
        same_bits(&self.target_compliance, &problem.target_compliance)
            && match (&self.object_stiffness, &problem.object_stiffness) {
                (None, None) => true,
                (Some(a), Some(b)) => same_bits(a, b),
                _ => false,
            }
            && self.rank_tolerance.to_bits() == problem.options.rank_tolerance.to_bits()
            && self.contact_start == problem.contact_rows.start
    }
}

/// Same shape and the same bits in every entry (so `-0.0 != 0.0`, as the zero-pattern block
/// detection only treats exact zeros as zero, and NaN never matches a stored value: stored
/// values passed the finiteness check).
fn same_bits(a: &DMatrix<f64>, b: &DMatrix<f64>) -> bool {
    a.shape() == b.shape()
        && a.as_slice()
            .iter()
            .zip(b.as_slice())
            .all(|(x, y)| x.to_bits() == y.to_bits())
}

impl Workspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }

    /// Validates `problem` (every rule of [`Problem::validate`]) and returns its
    /// [`Prepared`], from the cache when `C*`, `K_o`, the tolerance and the contact rows are
    /// bit-identical to the last successful call's. Hand it back with [`Workspace::restore`].
    pub(crate) fn prepare(&mut self, problem: &Problem) -> Result<Prepared, Error> {
        problem.check_cheap()?;
        if self.key.as_ref().is_some_and(|k| k.matches(problem))
            && let Some(prepared) = self.prepared.take()
        {
            return Ok(prepared);
        }
        self.key = None;
        self.prepared = None;
        let prepared = problem.prepare_checked()?;
        self.key = Some(Key::of(problem));
        Ok(prepared)
    }

    /// Keeps `prepared` (from [`Workspace::prepare`] of the same problem) for the next call.
    pub(crate) fn restore(&mut self, prepared: Prepared) {
        self.prepared = Some(prepared);
    }
}
