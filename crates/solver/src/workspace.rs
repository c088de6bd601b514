//! [`Workspace`]: caller-owned scratch for repeated solves.

use nalgebra::DMatrix;

use crate::dense::grow;
use crate::linalg::{Factors, Symmetric};
use crate::{Evaluation, Method};

/// Scratch and results reused across [`solve_with`](crate::solve_with),
/// [`joint_stiffness_with`](crate::joint_stiffness_with) and
/// [`evaluate_with`](crate::evaluate_with) calls (STYLE.md: solvers take caller-owned
/// scratch). Every buffer keeps its storage between calls, so once a workspace has served a
/// problem of a given size, later calls of that size or smaller allocate nothing;
/// [`Workspace::with_capacity`] sizes it up front for a control loop whose number of target
/// rows changes from tick to tick. Results never depend on what a workspace held before,
/// and one workspace may serve problems of any size.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    pub(crate) s: Scratch,
    /// `K_j` of the last [`joint_stiffness_with`](crate::joint_stiffness_with).
    pub(crate) joint_stiffness: DMatrix<f64>,
    /// What the last fit found besides `K_j`.
    pub(crate) fit: FitInfo,
    /// The last [`evaluate_with`](crate::evaluate_with).
    pub(crate) evaluation: Evaluation,
}

/// The rank and row count of the last fit (`realizable` = they agree).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FitInfo {
    pub method: Method,
    pub rank: usize,
    pub fitted_rows: usize,
    /// `K_j = P X P^T` with `P` = `Scratch::p` (m x k), `X` = `XFit::x` (k x k): lets the
    /// decompositions of `K_j` and `K_theta` work in k dimensions.
    pub low_rank: bool,
}

impl Default for FitInfo {
    fn default() -> Self {
        FitInfo {
            method: Method::Paper,
            rank: 0,
            fitted_rows: 0,
            low_rank: false,
        }
    }
}

/// The buffers the fits and the evaluation use.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    /// Factorisations: of `J_0` (nonzero columns), `J_1` (nonzero columns), `J_j`, `A`.
    pub f0: Factors,
    pub f1: Factors,
    pub fj: Factors,
    pub fa: Factors,
    pub nonzero: Vec<usize>,
    pub reduced: DMatrix<f64>,
    pub reduced_pinv: DMatrix<f64>,
    /// The structured `J_1^+`: B', S, B'^+, B'^+ S.
    pub b1: DMatrix<f64>,
    pub s1: DMatrix<f64>,
    pub b1_pinv: DMatrix<f64>,
    pub b1s: DMatrix<f64>,
    /// `J = J_0^+ + J_1^+` ((m+l) x r), `J_j`, `J_o`.
    pub j: DMatrix<f64>,
    pub jj: DMatrix<f64>,
    pub jo: DMatrix<f64>,
    /// `J_o^T K_o J_o` (r x r) and `D = K* - J_o^T K_o J_o`.
    pub object_term: DMatrix<f64>,
    pub d: DMatrix<f64>,
    /// The fit's `P` (m x s) and `V` (r x s); `X` is in `xfit`.
    pub p: DMatrix<f64>,
    pub v: DMatrix<f64>,
    pub xfit: XFit,
    pub tmp: DMatrix<f64>,
    pub tmp2: DMatrix<f64>,
    /// `K_theta` and the decompositions of `K_theta`, `K_j`, `X`.
    pub k_theta: DMatrix<f64>,
    pub object_joint: DMatrix<f64>,
    /// `C_theta^+` (exact).
    pub c_theta_pinv: DMatrix<f64>,
    pub sym: Symmetric,
    pub sym_j: Symmetric,
    /// The boundedness test's pivoted-Cholesky shortcut for a singular `K_theta`.
    pub split: crate::split::SemidefiniteSplit,
    /// Whether the last boundedness test alone found `K_theta` positive definite (then
    /// the next one tries the plain Cholesky certificate first).
    pub definite_last: bool,
    pub low_b: DMatrix<f64>,
    pub low_d: DMatrix<f64>,
    /// `A Q_s` and its scaled copy (evaluation).
    pub aq: DMatrix<f64>,
    pub aq_scaled: DMatrix<f64>,
    /// Storage of `C_true` while an evaluation reports it unbounded.
    pub spare_compliance: DMatrix<f64>,
    /// The self-motion and free-arm stiffness ([`crate::stiffen`]).
    pub stiffen: crate::stiffen::StiffenScratch,
}

/// The buffers of [`fit_x`](crate::fit::fit_x) and its result `X`.
#[derive(Debug, Clone, Default)]
pub(crate) struct XFit {
    pub x: DMatrix<f64>,
    pub wv: DMatrix<f64>,
    pub wdw: DMatrix<f64>,
    pub gram: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub tmp: DMatrix<f64>,
}

impl Workspace {
    /// An empty workspace (it grows on first use).
    pub fn new() -> Self {
        Self::default()
    }

    /// A workspace that serves problems of up to `dof` joints, task dimension `task_dim`
    /// and `rows` target rows without allocating: every buffer is given room for a
    /// d x d matrix, d = `task_dim + max(dof, rows)`, the largest any step of a solve or an
    /// evaluation forms (the stacked arms are r x (m + l); `K_theta`'s thin factor is
    /// m x (s + l) with s <= r).
    pub fn with_capacity(dof: usize, task_dim: usize, rows: usize) -> Self {
        let d = task_dim + dof.max(rows);
        let mut ws = Self::default();
        ws.reserve(d);
        ws
    }

    fn reserve(&mut self, d: usize) {
        let cap = d * d;
        let s = &mut self.s;
        for m in [
            &mut s.reduced,
            &mut s.reduced_pinv,
            &mut s.b1,
            &mut s.s1,
            &mut s.b1_pinv,
            &mut s.b1s,
            &mut s.j,
            &mut s.jj,
            &mut s.jo,
            &mut s.object_term,
            &mut s.d,
            &mut s.p,
            &mut s.v,
            &mut s.xfit.x,
            &mut s.xfit.wv,
            &mut s.xfit.wdw,
            &mut s.xfit.gram,
            &mut s.xfit.b,
            &mut s.xfit.tmp,
            &mut s.tmp,
            &mut s.tmp2,
            &mut s.k_theta,
            &mut s.object_joint,
            &mut s.c_theta_pinv,
            &mut s.low_b,
            &mut s.low_d,
            &mut s.aq,
            &mut s.aq_scaled,
            &mut s.spare_compliance,
            &mut self.joint_stiffness,
        ] {
            grow(m, cap);
        }
        s.nonzero.reserve(d);
        for f in [&mut s.f0, &mut s.f1, &mut s.fj, &mut s.fa] {
            f.reserve(d);
        }
        for y in [&mut s.sym, &mut s.sym_j] {
            y.reserve(d);
        }
        s.stiffen.reserve(d);
        s.split.reserve(d);
        self.evaluation.reserve(d);
    }
}
