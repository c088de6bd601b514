//! The solver's input: [`Method`], [`Options`], the validated [`Target`] of each point, the
//! [`Problem`] they make (validated once), and the [`Arms`] of one configuration
//! (borrowed, per call). Every validation rule of the solver lives in this file.

use std::fmt;
use std::ops::Range;
use std::str::FromStr;

use nalgebra::{DMatrix, DVector};

use crate::dense::{is_finite, tr_mul_into};
use crate::{Axis, Error};
use numeric::{cholesky_in_place, cholesky_solve_in_place, is_symmetric};

/// Asymmetry allowed in a matrix that must be symmetric, relative to its largest entry:
/// inputs typed or computed in f64 are symmetric to rounding (~1e-16), and anything above
/// this is a real mistake in the input.
pub const SYMMETRY_TOLERANCE: f64 = 1e-10;

/// Default [`Options::rank_tolerance`] (DESIGN.md `[solver] rank_tolerance`).
pub const DEFAULT_RANK_TOLERANCE: f64 = 1e-9;

/// How to choose the joint stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// The paper's weighted least squares, eq. (22)-(31).
    Paper,
    /// Salisbury's active stiffness baseline `K_j = J_m^T K*_c J_m` (ignores the object).
    ActiveStiffness,
    /// The paper's least squares without the object arm: `J_j = A^+`.
    FreeEnd,
    /// Fits the true closed-chain compliance `A K_theta^+ A^T` itself (METHOD.md sec. 5).
    Exact,
}

impl Method {
    /// Every method, in the order of the enum.
    pub const ALL: [Method; 4] = [
        Method::Paper,
        Method::ActiveStiffness,
        Method::FreeEnd,
        Method::Exact,
    ];

    /// The name used on the command line and in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::ActiveStiffness => "active-stiffness",
            Method::FreeEnd => "free-end",
            Method::Exact => "exact",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = Error;

    /// Parses `paper`, `active-stiffness`, `free-end` or `exact`.
    fn from_str(s: &str) -> Result<Self, Error> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| Error::UnknownMethod { name: s.to_owned() })
    }
}

/// Numerical options (DESIGN.md `[solver]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Relative tolerance [-]: a singular value `<= rank_tolerance * sigma_max` counts as
    /// zero in every pseudo-inverse, rank and full-rank factorisation; also the slack of the
    /// `stable` tests and of the object stiffness's semidefiniteness. Default
    /// [`DEFAULT_RANK_TOLERANCE`].
    pub rank_tolerance: f64,
    /// Stiffness put on the null space of `A` by [`Method::Exact`] [N/m or N m/rad, as the
    /// joints]. `None`: `mean(diag(A^T K* A))`.
    pub null_space_stiffness: Option<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            rank_tolerance: DEFAULT_RANK_TOLERANCE,
            null_space_stiffness: None,
        }
    }
}

impl Options {
    /// Checks the ranges: `0 <= rank_tolerance < 1`, `null_space_stiffness` finite and
    /// `>= 0`.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] naming the option.
    pub fn validate(&self) -> Result<(), Error> {
        let tol = self.rank_tolerance;
        if !(tol.is_finite() && (0.0..1.0).contains(&tol)) {
            return Err(Error::InvalidOption {
                what: "rank_tolerance",
                value: tol,
                expected: "0 <= rank_tolerance < 1",
            });
        }
        if let Some(k) = self.null_space_stiffness
            && !(k.is_finite() && k >= 0.0)
        {
            return Err(Error::InvalidOption {
                what: "null_space_stiffness",
                value: k,
                expected: "finite and >= 0",
            });
        }
        Ok(())
    }
}

/// The inverse of a matrix that must be symmetric positive definite (a target compliance
/// `C*_h`, an object compliance `C_o`): the one check every such input passes, symmetric
/// to [`SYMMETRY_TOLERANCE`] and with a Cholesky factorisation whose inverse is finite.
///
/// # Errors
/// [`Error::Empty`] for a 0 x 0 matrix, [`Error::Dimension`] for a non-square one,
/// [`Error::NonFinite`], and [`Error::NotSymmetricPositiveDefinite`] (rows `0..n`), each
/// naming `what`.
///
/// # Examples
/// ```
/// use nalgebra::DMatrix;
/// let c = DMatrix::from_row_slice(2, 2, &[0.002, 0.0, 0.0, 0.004]);
/// let k = solver::spd_inverse(&c, "object compliance").unwrap();
/// assert!((k[(0, 0)] - 500.0).abs() < 1e-9 && (k[(1, 1)] - 250.0).abs() < 1e-9);
/// assert!(solver::spd_inverse(&(-c), "object compliance").is_err());
/// ```
pub fn spd_inverse(m: &DMatrix<f64>, what: &'static str) -> Result<DMatrix<f64>, Error> {
    let n = m.nrows();
    if n == 0 {
        return Err(Error::Empty { what });
    }
    if m.ncols() != n {
        return Err(Error::Dimension {
            what,
            axis: Axis::Columns,
            expected: n,
            got: m.ncols(),
        });
    }
    if !is_finite(m) {
        return Err(Error::NonFinite { what });
    }
    let fail = || Error::NotSymmetricPositiveDefinite { what, rows: 0..n };
    if !is_symmetric(m, SYMMETRY_TOLERANCE) {
        return Err(fail());
    }
    let mut l = m.clone();
    if cholesky_in_place(&mut l, 0.0).is_err() {
        return Err(fail());
    }
    let mut inverse = DMatrix::identity(n, n);
    cholesky_solve_in_place(&l, inverse.as_mut_slice());
    // Cholesky of a nearly singular matrix can succeed yet overflow its inverse.
    if !is_finite(&inverse) {
        return Err(fail());
    }
    crate::dense::symmetrize(&mut inverse);
    Ok(inverse)
}

/// Positive semidefinite to the relative tolerance: `K + tol |K|_F I` has a Cholesky
/// factorisation, i.e. the smallest eigenvalue is above `-tol |K|_F` (`|K|_F` bounds the
/// largest |eigenvalue| within a factor sqrt(n); a Cholesky is much cheaper than an eigen
/// decomposition).
fn is_positive_semidefinite(k: &DMatrix<f64>, rank_tolerance: f64) -> bool {
    let n = k.nrows();
    // The test is scale invariant: normalise first so |K|_F cannot overflow.
    let scale = k.amax();
    if scale == 0.0 {
        return true;
    }
    let mut shifted = k / scale;
    // At least one ulp of the scale, so a rank-deficient K passes with tolerance 0.
    let shift = rank_tolerance.max(f64::EPSILON) * shifted.norm();
    for i in 0..n {
        shifted[(i, i)] += shift;
    }
    cholesky_in_place(&mut shifted, 0.0).is_ok()
}

/// One point's target: the compliance `C*_h` over the rows the point targets (k x k,
/// symmetric positive definite) [m/N, rad/(N m)], its stiffness `K*_h = (C*_h)^-1`, and the
/// weights of those rows (the point's part of `W`, all nonzero) [-]. Built validated by
/// [`Target::new`]; immutable.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    compliance: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    weights: DVector<f64>,
}

impl Target {
    /// Checks and stores a point's target.
    ///
    /// # Errors
    /// As [`spd_inverse`] for `compliance` (`what = "target_compliance"`);
    /// [`Error::Dimension`] when `weights` has not one entry per row, [`Error::NonFinite`]
    /// (`"weights"`) and [`Error::SingularWeight`] for a zero weight (`W` is nonsingular).
    ///
    /// # Examples
    /// ```
    /// use nalgebra::{DMatrix, DVector};
    /// let t = solver::Target::new(DMatrix::from_diagonal_element(3, 3, 0.01), DVector::from_element(3, 1.0)).unwrap();
    /// assert_eq!(t.rows(), 3);
    /// assert!((t.stiffness()[(1, 1)] - 100.0).abs() < 1e-12);
    /// let zero_weight = DVector::from_row_slice(&[1.0, 0.0, 1.0]);
    /// assert!(solver::Target::new(DMatrix::identity(3, 3), zero_weight).is_err());
    /// ```
    pub fn new(compliance: DMatrix<f64>, weights: DVector<f64>) -> Result<Target, Error> {
        let stiffness = spd_inverse(&compliance, "target_compliance")?;
        let k = compliance.nrows();
        if weights.len() != k {
            return Err(Error::Dimension {
                what: "weights",
                axis: Axis::Entries,
                expected: k,
                got: weights.len(),
            });
        }
        if weights.iter().any(|w| !w.is_finite()) {
            return Err(Error::NonFinite { what: "weights" });
        }
        // Only an exact zero is singular: W enters as W ... W^T and any nonzero scale is
        // a legitimate priority.
        if let Some(index) = weights.iter().position(|w| w.abs() < f64::MIN_POSITIVE) {
            return Err(Error::SingularWeight { index });
        }
        Ok(Target {
            compliance,
            stiffness,
            weights,
        })
    }

    /// [`Target::new`] with unit weights.
    ///
    /// # Errors
    /// As [`Target::new`].
    pub fn with_unit_weights(compliance: DMatrix<f64>) -> Result<Target, Error> {
        let k = compliance.nrows();
        Target::new(compliance, DVector::from_element(k, 1.0))
    }

    /// The number of targeted rows k.
    pub fn rows(&self) -> usize {
        self.compliance.nrows()
    }

    /// `C*_h` (k x k).
    pub fn compliance(&self) -> &DMatrix<f64> {
        &self.compliance
    }

    /// `K*_h = (C*_h)^-1` (k x k).
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.stiffness
    }

    /// The weights (k).
    pub fn weights(&self) -> &DVector<f64> {
        &self.weights
    }
}

/// What stays fixed while the configuration moves: the sizes, every point's target stacked
/// (block diagonal over points, the contact last), the object stiffness and the options.
/// Built and validated once by [`Problem::new`] (a control loop keeps it; the
/// configuration-dependent virtual arms come per call as [`Arms`]); immutable.
///
/// Sizes: `m` joints, `l` task dimension (3 planar, 6 spatial), `r` target rows over all
/// points (a point may target a subset of its `l` rows).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    dof: usize,
    task_dim: usize,
    target_compliance: DMatrix<f64>,
    target_stiffness: DMatrix<f64>,
    weights: DVector<f64>,
    blocks: Vec<Range<usize>>,
    contact_task_rows: Vec<usize>,
    object_stiffness: Option<DMatrix<f64>>,
    options: Options,
}

impl Problem {
    /// Stacks the points' targets (in stacking order, the contact last) and checks the rest.
    ///
    /// `contact_task_rows` are the rows of the task frame the contact targets, one per row
    /// of its target; `object_stiffness` is `K_o` (l x l, symmetric positive semidefinite)
    /// [N/m, N m/rad], `None` for a free end point.
    ///
    /// # Errors
    /// - [`Error::Empty`] for no joints, no task rows or no points;
    /// - [`Error::Dimension`] when `contact_task_rows` does not match the contact's target
    ///   rows, or `object_stiffness` is not l x l;
    /// - [`Error::RowOutOfRange`], [`Error::DuplicateRow`] for `contact_task_rows`;
    /// - [`Error::NonFinite`], [`Error::NotSymmetricPositiveSemidefinite`] for the object
    ///   stiffness;
    /// - [`Error::InvalidOption`] ([`Options::validate`]).
    ///
    /// # Examples
    /// ```
    /// use nalgebra::{DMatrix, DVector};
    /// use solver::{Options, Problem, Target};
    /// // A 3-joint planar arm, the contact targeting x and y only, on a 100 N/m object.
    /// let contact = Target::with_unit_weights(DMatrix::from_diagonal_element(2, 2, 0.01))?;
    /// let k_o = DMatrix::from_diagonal_element(3, 3, 100.0);
    /// let p = Problem::new(3, 3, &[contact], &[0, 1], Some(&k_o), Options::default())?;
    /// assert_eq!((p.dof(), p.task_dim(), p.target_rows()), (3, 3, 2));
    /// assert_eq!(p.contact_rows(), 0..2);
    /// # Ok::<(), solver::Error>(())
    /// ```
    pub fn new(
        dof: usize,
        task_dim: usize,
        points: &[Target],
        contact_task_rows: &[usize],
        object_stiffness: Option<&DMatrix<f64>>,
        options: Options,
    ) -> Result<Problem, Error> {
        if dof == 0 {
            return Err(Error::Empty { what: "joints" });
        }
        if task_dim == 0 {
            return Err(Error::Empty { what: "task rows" });
        }
        let Some(contact) = points.last() else {
            return Err(Error::Empty { what: "points" });
        };
        options.validate()?;
        if contact_task_rows.len() != contact.rows() {
            return Err(Error::Dimension {
                what: "contact_task_rows",
                axis: Axis::Entries,
                expected: contact.rows(),
                got: contact_task_rows.len(),
            });
        }
        for (i, &row) in contact_task_rows.iter().enumerate() {
            if row >= task_dim {
                return Err(Error::RowOutOfRange {
                    what: "contact_task_rows",
                    index: row,
                    len: task_dim,
                });
            }
            if contact_task_rows[..i].contains(&row) {
                return Err(Error::DuplicateRow {
                    what: "contact_task_rows",
                    index: row,
                });
            }
        }
        if let Some(k_o) = object_stiffness {
            for (axis, got) in [(Axis::Rows, k_o.nrows()), (Axis::Columns, k_o.ncols())] {
                if got != task_dim {
                    return Err(Error::Dimension {
                        what: "object_stiffness",
                        axis,
                        expected: task_dim,
                        got,
                    });
                }
            }
            if !is_finite(k_o) {
                return Err(Error::NonFinite {
                    what: "object_stiffness",
                });
            }
            if !is_symmetric(k_o, SYMMETRY_TOLERANCE)
                || !is_positive_semidefinite(k_o, options.rank_tolerance)
            {
                return Err(Error::NotSymmetricPositiveSemidefinite {
                    what: "object_stiffness",
                    rows: 0..task_dim,
                });
            }
        }
        let r: usize = points.iter().map(Target::rows).sum();
        let mut target_compliance = DMatrix::zeros(r, r);
        let mut target_stiffness = DMatrix::zeros(r, r);
        let mut weights = DVector::zeros(r);
        let mut blocks = Vec::with_capacity(points.len());
        let mut start = 0;
        for t in points {
            let k = t.rows();
            target_compliance
                .view_mut((start, start), (k, k))
                .copy_from(&t.compliance);
            target_stiffness
                .view_mut((start, start), (k, k))
                .copy_from(&t.stiffness);
            weights.rows_mut(start, k).copy_from(&t.weights);
            blocks.push(start..start + k);
            start += k;
        }
        Ok(Problem {
            dof,
            task_dim,
            target_compliance,
            target_stiffness,
            weights,
            blocks,
            contact_task_rows: contact_task_rows.to_vec(),
            object_stiffness: object_stiffness.cloned(),
            options,
        })
    }

    /// Number of joints `m`.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Task-space dimension `l`.
    pub fn task_dim(&self) -> usize {
        self.task_dim
    }

    /// Number of target rows `r` over all points.
    pub fn target_rows(&self) -> usize {
        self.weights.len()
    }

    /// `C*` (r x r), block diagonal over points [m/N, rad/(N m)].
    pub fn target_compliance(&self) -> &DMatrix<f64> {
        &self.target_compliance
    }

    /// `K* = (C*)^-1` blockwise (r x r) [N/m, N m/rad].
    pub fn target_stiffness(&self) -> &DMatrix<f64> {
        &self.target_stiffness
    }

    /// The diagonal of `W` (r) [-].
    pub fn weights(&self) -> &DVector<f64> {
        &self.weights
    }

    /// Each point's rows among the r target rows, in stacking order (the contact last).
    pub fn blocks(&self) -> &[Range<usize>] {
        &self.blocks
    }

    /// The contact's rows among the r target rows: the last block.
    pub fn contact_rows(&self) -> Range<usize> {
        self.blocks.last().cloned().unwrap_or(0..0)
    }

    /// Which of the l task rows the contact targets, one per contact row.
    pub fn contact_task_rows(&self) -> &[usize] {
        &self.contact_task_rows
    }

    /// `K_o` (l x l), `None` for a free end point.
    pub fn object_stiffness(&self) -> Option<&DMatrix<f64>> {
        self.object_stiffness.as_ref()
    }

    /// The numerical options.
    pub fn options(&self) -> Options {
        self.options
    }

    /// `out = J_m^T K_o J_m` (m x m), the object's stiffness seen at the joints (zero
    /// without an object); `tmp` is scratch.
    pub(crate) fn object_joint_stiffness_into(
        &self,
        jm: &DMatrix<f64>,
        out: &mut DMatrix<f64>,
        tmp: &mut DMatrix<f64>,
    ) {
        match &self.object_stiffness {
            Some(k_o) => crate::dense::tr_congruence_into(out, jm, k_o, tmp),
            None => crate::dense::reshape_zeros(out, self.dof, self.dof),
        }
    }
}

/// The virtual arms of one configuration (METHOD.md sec. 2), borrowed: a control loop
/// refills its matrices every tick and lends them here, without copying.
///
/// Sizes (r target rows, m joints, l task dimension, as the [`Problem`]): `j0`, `j1`
/// r x (m + l) (eq. 13), `a` r x m (each point's Jacobian in its own frame, zero columns
/// for the joints distal to it, METHOD.md sec. 5), `jm` l x m (the full contact Jacobian in
/// the task frame, eq. 9).
#[derive(Debug, Clone, Copy)]
pub struct Arms<'a> {
    /// `J_0` (r x (m+l)): the stacked `J_Vh0` rows of eq. (13).
    pub j0: &'a DMatrix<f64>,
    /// `J_1` (r x (m+l)): the stacked `J_Vh1` rows of eq. (13).
    pub j1: &'a DMatrix<f64>,
    /// `A` (r x m).
    pub a: &'a DMatrix<f64>,
    /// `J_m` (l x m).
    pub jm: &'a DMatrix<f64>,
}

impl Arms<'_> {
    /// Checks the sizes against `problem` and that every entry is finite (O(size); every
    /// solver entry point runs it, so a NaN in a Jacobian is an error, never a number).
    ///
    /// # Errors
    /// [`Error::Dimension`] naming the matrix and axis, [`Error::NonFinite`].
    pub fn check(&self, problem: &Problem) -> Result<(), Error> {
        let (m, l, r) = (problem.dof(), problem.task_dim(), problem.target_rows());
        let shapes = [
            ("j0", self.j0, r, m + l),
            ("j1", self.j1, r, m + l),
            ("a", self.a, r, m),
            ("jm", self.jm, l, m),
        ];
        for (what, matrix, rows, cols) in shapes {
            if matrix.nrows() != rows {
                return Err(Error::Dimension {
                    what,
                    axis: Axis::Rows,
                    expected: rows,
                    got: matrix.nrows(),
                });
            }
            if matrix.ncols() != cols {
                return Err(Error::Dimension {
                    what,
                    axis: Axis::Columns,
                    expected: cols,
                    got: matrix.ncols(),
                });
            }
            if !is_finite(matrix) {
                return Err(Error::NonFinite { what });
            }
        }
        Ok(())
    }
}

/// `K_o` of a compliant object from its compliance `C_o` (l x l, symmetric positive
/// definite) [m/N, rad/(N m)]: [`spd_inverse`] with `what = "object_compliance"`.
///
/// # Errors
/// As [`spd_inverse`].
pub fn object_stiffness(compliance: &DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    spd_inverse(compliance, "object_compliance")
}

/// `tr(A^T K* A) / m`, the default stiffness of [`Method::Exact`] on the null space of `A`
/// (`tmp`, `out` are scratch).
pub(crate) fn mean_target_joint_stiffness(
    problem: &Problem,
    a: &DMatrix<f64>,
    tmp: &mut DMatrix<f64>,
    out: &mut DMatrix<f64>,
) -> f64 {
    crate::dense::mul_into(tmp, problem.target_stiffness(), a);
    tr_mul_into(out, a, tmp);
    out.trace() / problem.dof() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_names_round_trip() {
        for m in Method::ALL {
            assert_eq!(m.to_string().parse::<Method>(), Ok(m));
        }
        assert_eq!(
            "salisbury".parse::<Method>(),
            Err(Error::UnknownMethod {
                name: "salisbury".into()
            })
        );
    }

    #[test]
    fn semidefinite_test_has_the_stated_slack() {
        // Eigenvalues 1 and -1e-12: within 1e-9 of |K|; -1e-6 is not.
        let k = |e: f64| DMatrix::from_diagonal(&DVector::from_row_slice(&[1.0, e]));
        assert!(is_positive_semidefinite(&k(-1e-12), 1e-9));
        assert!(is_positive_semidefinite(&k(0.0), 0.0));
        assert!(!is_positive_semidefinite(&k(-1e-6), 1e-9));
    }
}
