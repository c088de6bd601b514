//! The solver's output: [`Solution`] and its closed-chain [`Evaluation`].

use nalgebra::DMatrix;

use crate::Method;
use crate::dense::grow;

/// The joint stiffness a method chose, with the paper's model quantities at it.
///
/// With the `serde` feature it serialises as the body of `multipoint solve --json`: the
/// fields in this order, matrices as row-major rows, the [`Evaluation`] flattened in,
/// `method` left to the report (which names it first).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Solution {
    /// The method that produced this solution (as asked: [`Method::Paper`] stays `Paper`
    /// even when, without an object, it is computed as [`Method::FreeEnd`]).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub method: Method,
    /// `K_j` (m x m) [N m/rad for revolute joints, N/m for prismatic], symmetric.
    #[cfg_attr(feature = "serde", serde(serialize_with = "numeric::ser::rows"))]
    pub joint_stiffness: DMatrix<f64>,
    /// `C_j = K_j^+` (m x m), eq. (31).
    #[cfg_attr(feature = "serde", serde(serialize_with = "numeric::ser::rows"))]
    pub joint_compliance: DMatrix<f64>,
    /// `K* = (C*)^-1` blockwise (r x r), in each point's frame.
    #[cfg_attr(feature = "serde", serde(serialize_with = "numeric::ser::rows"))]
    pub target_stiffness: DMatrix<f64>,
    /// The model stiffness `K` (r x r) at `K_j`: eq. (25) with an object, `A^{+T} K_j A^+`
    /// without one (where `paper` is `free-end`).
    #[cfg_attr(feature = "serde", serde(serialize_with = "numeric::ser::rows"))]
    pub model_stiffness: DMatrix<f64>,
    /// `G = ||W (K* - K) W^T||_F`, eq. (26), with `K` = [`Solution::model_stiffness`].
    pub residual: f64,
    /// The rank `s` of what the method inverts: `J_j` (paper), `A^+` (free-end), the targeted
    /// rows of `J_m` (active-stiffness), `A` (exact).
    pub rank: usize,
    /// `rank` equals the number of target rows the method fits (the contact's rows for
    /// active-stiffness, r otherwise): the target is met exactly (in the method's own model).
    pub realizable: bool,
    /// What the closed chain really does with this `K_j`.
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub evaluation: Evaluation,
}

/// The true closed-chain behaviour of a joint stiffness (METHOD.md sec. 5).
///
/// With the `serde` feature it serialises as the keys `solve --json` has always had, in
/// this order (`true_compliance` null when unbounded): without `closed_chain_stiffness`
/// (m x m, an intermediate; `step --json` adds it) and `min_eigenvalue` (not computed in
/// a tick).
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Evaluation {
    /// `K_theta = K_j + J_m^T K_o J_m` (m x m): joint stiffness of arm and object together.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub closed_chain_stiffness: DMatrix<f64>,
    /// `C_true = A K_theta^+ A^T` (r x r), in each point's frame; `None` when unbounded.
    #[cfg_attr(feature = "serde", serde(serialize_with = "numeric::ser::option_rows"))]
    pub true_compliance: Option<DMatrix<f64>>,
    /// Every column of `A^T` lies in the range of `K_theta`:
    /// `||(I - K_theta K_theta^+) A^T||_F <= 1e-6 ||A||_F` ([`BOUNDED_TOLERANCE`](crate::BOUNDED_TOLERANCE)).
    pub bounded: bool,
    /// `sym(K_theta)` is positive semidefinite: smallest eigenvalue
    /// `>= -rank_tolerance * largest |eigenvalue|` (closed chain, object included).
    pub stable: bool,
    /// `||C_true - C*||_F / ||C*||_F`; `None` when unbounded.
    pub compliance_error: Option<f64>,
    /// The same test on `sym(K_j)` alone: the arm stays stable if the contact is lost.
    pub free_arm_stable: bool,
    /// The smallest eigenvalue of `sym(K_theta)` [N m/rad or N/m], when the test of
    /// [`Evaluation::stable`] computed the eigenvalues: `None` when a Cholesky factor
    /// certified `K_theta` positive definite (no eigenvalue is computed then), and in a
    /// controller's tick, which reads only the decisions. A thin (low-rank) `K_theta`
    /// counts its unlisted eigenvalues as the exact zeros they are.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub min_eigenvalue: Option<f64>,
}

impl Evaluation {
    /// Room for d x d matrices without allocating.
    pub(crate) fn reserve(&mut self, d: usize) {
        grow(&mut self.closed_chain_stiffness, d * d);
        let mut c = self.true_compliance.take().unwrap_or_default();
        grow(&mut c, d * d);
        self.true_compliance = Some(c);
    }
}
