//! The solver's input: [`Method`], [`Options`], [`Problem`] and its validation.

use std::fmt;
use std::ops::Range;
use std::str::FromStr;

use nalgebra::{Cholesky, DMatrix, DVector};

use crate::{Axis, Error};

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
    /// `stable` tests. Default [`DEFAULT_RANK_TOLERANCE`].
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

/// One solver input: the virtual arms of all points (METHOD.md sec. 2), the targets and the
/// object. Build it with [`Problem::new`], which checks everything; the fields are public for
/// reading, and every solver entry checks them again, so editing them cannot cause a panic.
///
/// Sizes: `m` joints, `l` task dimension (3 planar, 6 spatial), `r` target rows over all
/// points (a point may target a subset of its `l` rows), points ordered as in the scenario
/// with the contact last.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// `J_0` (r x (m+l)): the stacked `J_Vh0` rows of eq. (13).
    pub j0: DMatrix<f64>,
    /// `J_1` (r x (m+l)): the stacked `J_Vh1` rows of eq. (13).
    pub j1: DMatrix<f64>,
    /// `A` (r x m): each point's Jacobian in its own frame, zero columns for the joints distal
    /// to it (METHOD.md sec. 5).
    pub a: DMatrix<f64>,
    /// `J_m` (l x m): the full contact Jacobian in the task frame (eq. 9).
    pub jm: DMatrix<f64>,
    /// `K_o = C_o^+` (l x l) [N/m, N m/rad], symmetric positive semidefinite;
    /// `None`: free end point (`K_o = 0`).
    pub object_stiffness: Option<DMatrix<f64>>,
    /// `C*` (r x r) [m/N, rad/(N m)]: block diagonal over points, symmetric positive definite.
    pub target_compliance: DMatrix<f64>,
    /// `W = diag(weights)` (r entries) [-], all nonzero: the points' priorities in eq. (26).
    pub weights: DVector<f64>,
    /// The contact's rows among the r target rows: the last block, `start..r`.
    pub contact_rows: Range<usize>,
    /// Which of the l task rows the contact targets, one per contact row.
    pub contact_task_rows: Vec<usize>,
    /// Numerical options.
    pub options: Options,
}

/// The validated problem with what every method needs: `K*` (blockwise inverse of `C*`) and
/// `K_o` (zero for a free end).
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    pub target_stiffness: DMatrix<f64>,
    /// `K_o`, l x l (zeros without an object).
    pub object_stiffness: DMatrix<f64>,
}

impl Problem {
    /// Builds and validates a problem; the arguments are the fields of the same names.
    ///
    /// # Errors
    ///
    /// - [`Error::Empty`] when there are no joints (`jm` has no columns), no task rows (`jm`
    ///   has no rows) or no target rows (`target_compliance` is 0 x 0);
    /// - [`Error::Dimension`] when a size disagrees with `m = jm.ncols()`, `l = jm.nrows()`,
    ///   `r = target_compliance.nrows()`;
    /// - [`Error::ContactRows`], [`Error::RowOutOfRange`], [`Error::DuplicateRow`] for the
    ///   contact's rows;
    /// - [`Error::NonFinite`] for a NaN or infinity anywhere;
    /// - [`Error::SingularWeight`] for a zero weight;
    /// - [`Error::InvalidOption`] for a negative, non-finite or `>= 1` rank tolerance or a
    ///   negative or non-finite null-space stiffness;
    /// - [`Error::NotSymmetricPositiveSemidefinite`] for the object stiffness;
    /// - [`Error::NotBlockDiagonal`] when `C*` couples the contact with the other points, and
    ///   [`Error::NotSymmetricPositiveDefinite`] naming the first diagonal block of `C*` that
    ///   is not symmetric positive definite.
    ///
    /// # Examples
    ///
    /// ```
    /// use nalgebra::{DMatrix, DVector};
    /// use solver::{Error, Options, Problem};
    /// // One joint, a 1-dimensional task, the contact only: J_0 = [J_m | 0], J_1 = [0 | I].
    /// let build = |c: f64| Problem::new(
    ///     DMatrix::from_row_slice(1, 2, &[2.0, 0.0]), DMatrix::from_row_slice(1, 2, &[0.0, 1.0]),
    ///     DMatrix::from_element(1, 1, 2.0), DMatrix::from_element(1, 1, 2.0), None,
    ///     DMatrix::from_element(1, 1, c), DVector::from_element(1, 1.0), 0..1, vec![0],
    ///     Options::default(),
    /// );
    /// assert!(build(0.01).is_ok());
    /// assert_eq!(
    ///     build(-0.01).unwrap_err(),
    ///     Error::NotSymmetricPositiveDefinite { what: "target_compliance", rows: 0..1 },
    /// );
    /// ```
    #[allow(
        clippy::too_many_arguments,
        reason = "one argument per field, named as the fields"
    )]
    pub fn new(
        j0: DMatrix<f64>,
        j1: DMatrix<f64>,
        a: DMatrix<f64>,
        jm: DMatrix<f64>,
        object_stiffness: Option<DMatrix<f64>>,
        target_compliance: DMatrix<f64>,
        weights: DVector<f64>,
        contact_rows: Range<usize>,
        contact_task_rows: Vec<usize>,
        options: Options,
    ) -> Result<Self, Error> {
        let problem = Self {
            j0,
            j1,
            a,
            jm,
            object_stiffness,
            target_compliance,
            weights,
            contact_rows,
            contact_task_rows,
            options,
        };
        problem.validate()?;
        Ok(problem)
    }

    /// Number of joints `m`.
    pub fn dof(&self) -> usize {
        self.jm.ncols()
    }

    /// Task-space dimension `l`.
    pub fn task_dim(&self) -> usize {
        self.jm.nrows()
    }

    /// Number of target rows `r` over all points.
    pub fn target_rows(&self) -> usize {
        self.target_compliance.nrows()
    }

    /// Checks every rule listed under [`Problem::new`].
    ///
    /// # Errors
    ///
    /// As [`Problem::new`].
    pub fn validate(&self) -> Result<(), Error> {
        self.prepare().map(|_| ())
    }

    /// Validates and computes `K*` and `K_o`.
    pub(crate) fn prepare(&self) -> Result<Prepared, Error> {
        self.check_cheap()?;
        self.prepare_checked()
    }

    /// The rules of [`Problem::validate`] that cost O(size) comparisons: sizes, contact
    /// rows, finiteness, weights, options.
    pub(crate) fn check_cheap(&self) -> Result<(), Error> {
        self.check_sizes()?;
        self.check_values()
    }

    /// The rest of [`Problem::prepare`] after [`Problem::check_cheap`] passed: `K_o`
    /// symmetric positive semidefinite, `C*` block diagonal with symmetric positive definite
    /// blocks, and `K*`.
    pub(crate) fn prepare_checked(&self) -> Result<Prepared, Error> {
        let l = self.task_dim();
        let object_stiffness = match &self.object_stiffness {
            Some(k_o) => {
                if !is_symmetric(k_o) || !is_positive_semidefinite(k_o, self.options.rank_tolerance)
                {
                    return Err(Error::NotSymmetricPositiveSemidefinite {
                        what: "object_stiffness",
                        rows: 0..l,
                    });
                }
                k_o.clone()
            }
            None => DMatrix::zeros(l, l),
        };
        let target_stiffness = self.target_stiffness()?;
        Ok(Prepared {
            target_stiffness,
            object_stiffness,
        })
    }

    fn check_sizes(&self) -> Result<(), Error> {
        let (l, m, r) = (self.task_dim(), self.dof(), self.target_rows());
        if m == 0 {
            return Err(Error::Empty { what: "jm" });
        }
        if l == 0 {
            return Err(Error::Empty { what: "jm" });
        }
        if r == 0 {
            return Err(Error::Empty {
                what: "target_compliance",
            });
        }
        check_shape("target_compliance", &self.target_compliance, r, r)?;
        check_shape("j0", &self.j0, r, m + l)?;
        check_shape("j1", &self.j1, r, m + l)?;
        check_shape("a", &self.a, r, m)?;
        if let Some(k_o) = &self.object_stiffness {
            check_shape("object_stiffness", k_o, l, l)?;
        }
        if self.weights.len() != r {
            return Err(Error::Dimension {
                what: "weights",
                axis: Axis::Entries,
                expected: r,
                got: self.weights.len(),
            });
        }
        let rows = &self.contact_rows;
        if rows.end != r || rows.start >= rows.end {
            return Err(Error::ContactRows {
                rows: rows.clone(),
                total: r,
            });
        }
        if self.contact_task_rows.len() != rows.len() {
            return Err(Error::Dimension {
                what: "contact_task_rows",
                axis: Axis::Entries,
                expected: rows.len(),
                got: self.contact_task_rows.len(),
            });
        }
        for (i, &row) in self.contact_task_rows.iter().enumerate() {
            if row >= l {
                return Err(Error::RowOutOfRange {
                    what: "contact_task_rows",
                    index: row,
                    len: l,
                });
            }
            if self.contact_task_rows[..i].contains(&row) {
                return Err(Error::DuplicateRow {
                    what: "contact_task_rows",
                    index: row,
                });
            }
        }
        Ok(())
    }

    fn check_values(&self) -> Result<(), Error> {
        check_finite("j0", &self.j0)?;
        check_finite("j1", &self.j1)?;
        check_finite("a", &self.a)?;
        check_finite("jm", &self.jm)?;
        if let Some(k_o) = &self.object_stiffness {
            check_finite("object_stiffness", k_o)?;
        }
        check_finite("target_compliance", &self.target_compliance)?;
        if self.weights.iter().any(|w| !w.is_finite()) {
            return Err(Error::NonFinite { what: "weights" });
        }
        // Only an exact zero is singular: W enters as W ... W^T and any nonzero scale is
        // a legitimate priority.
        if let Some(index) = self
            .weights
            .iter()
            .position(|w| w.abs() < f64::MIN_POSITIVE)
        {
            return Err(Error::SingularWeight { index });
        }
        let tol = self.options.rank_tolerance;
        if !(tol.is_finite() && (0.0..1.0).contains(&tol)) {
            return Err(Error::InvalidOption {
                what: "rank_tolerance",
                value: tol,
                expected: "0 <= rank_tolerance < 1",
            });
        }
        if let Some(k) = self.options.null_space_stiffness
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

    /// `K* = (C*)^-1` blockwise, the blocks being the finest block-diagonal partition of `C*`
    /// (entries that are exactly zero in the input separate blocks); also checks the
    /// contact's rows form their own blocks and each block is symmetric positive definite.
    fn target_stiffness(&self) -> Result<DMatrix<f64>, Error> {
        let c = &self.target_compliance;
        let what = "target_compliance";
        let r = c.nrows();
        let blocks = diagonal_blocks(c);
        let contact_start = self.contact_rows.start;
        if !blocks.iter().any(|b| b.start == contact_start) {
            return Err(Error::NotBlockDiagonal {
                what,
                rows: self.contact_rows.clone(),
            });
        }
        let mut k = DMatrix::zeros(r, r);
        for block in blocks {
            let n = block.len();
            let sub = c.view((block.start, block.start), (n, n)).into_owned();
            let fail = || Error::NotSymmetricPositiveDefinite {
                what,
                rows: block.clone(),
            };
            if !is_symmetric(&sub) {
                return Err(fail());
            }
            let chol = Cholesky::new(sub).ok_or_else(fail)?;
            let inv = chol.inverse();
            // Cholesky of a nearly singular block can succeed yet overflow its inverse.
            if inv.as_slice().iter().any(|x| !x.is_finite()) {
                return Err(fail());
            }
            k.view_mut((block.start, block.start), (n, n))
                .copy_from(&inv.symmetrize());
        }
        Ok(k)
    }
}

/// `(m + m^T) / 2`, used where the exact result is symmetric and only rounding is not.
trait Symmetrize {
    fn symmetrize(self) -> Self;
}

impl Symmetrize for DMatrix<f64> {
    fn symmetrize(self) -> Self {
        let t = self.transpose();
        (self + t) * 0.5
    }
}

pub(crate) fn symmetrized(m: DMatrix<f64>) -> DMatrix<f64> {
    m.symmetrize()
}

/// Positive semidefinite to the relative tolerance: `K + tol |K|_F I` has a Cholesky
/// factorisation, i.e. the smallest eigenvalue is above `-tol |K|_F` (`|K|_F` bounds the
/// largest |eigenvalue| within a factor sqrt(l); a Cholesky is much cheaper than an eigen
/// decomposition and this check runs on every solve).
fn is_positive_semidefinite(k: &DMatrix<f64>, rank_tolerance: f64) -> bool {
    let n = k.nrows();
    // The test is scale invariant: normalise first so |K|_F cannot overflow.
    let scale = k.amax();
    if scale == 0.0 {
        return true;
    }
    let k = k / scale;
    // At least one ulp of the scale, so a rank-deficient K passes with tolerance 0.
    let shift = rank_tolerance.max(f64::EPSILON) * k.norm();
    Cholesky::new(k + DMatrix::identity(n, n) * shift).is_some()
}

/// Symmetric to [`SYMMETRY_TOLERANCE`] relative to the largest entry.
pub(crate) fn is_symmetric(m: &DMatrix<f64>) -> bool {
    if !m.is_square() {
        return false;
    }
    let scale = m.amax();
    let n = m.nrows();
    (0..n).all(|i| (0..i).all(|j| (m[(i, j)] - m[(j, i)]).abs() <= SYMMETRY_TOLERANCE * scale))
}

/// Finest partition of `0..n` into consecutive blocks such that every entry outside the
/// diagonal blocks is exactly zero.
fn diagonal_blocks(c: &DMatrix<f64>) -> Vec<Range<usize>> {
    let n = c.nrows();
    let mut blocks = Vec::new();
    let mut start = 0;
    // reach = last row/column coupled (nonzero entry) to any row of the current block.
    let mut reach = 0;
    let data = c.as_slice();
    for i in 0..n {
        // Column i (contiguous) and row i (stride n); `rposition` finds the farthest nonzero.
        let col = data[i * n..(i + 1) * n].iter().rposition(|x| *x != 0.0);
        let row = (0..n).rev().find(|&j| data[j * n + i] != 0.0);
        reach = reach.max(col.unwrap_or(0)).max(row.unwrap_or(0));
        if reach <= i {
            blocks.push(start..i + 1);
            start = i + 1;
            reach = i + 1;
        }
    }
    blocks
}

fn check_shape(
    what: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), Error> {
    if m.nrows() != rows {
        return Err(Error::Dimension {
            what,
            axis: Axis::Rows,
            expected: rows,
            got: m.nrows(),
        });
    }
    if m.ncols() != cols {
        return Err(Error::Dimension {
            what,
            axis: Axis::Columns,
            expected: cols,
            got: m.ncols(),
        });
    }
    Ok(())
}

fn check_finite(what: &'static str, m: &DMatrix<f64>) -> Result<(), Error> {
    if m.as_slice().iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_follow_the_zero_pattern() {
        let c = DMatrix::from_row_slice(
            4,
            4,
            &[
                1.0, 0.0, 0.0, 0.0, //
                0.0, 1.0, 0.5, 0.0, //
                0.0, 0.5, 1.0, 0.0, //
                0.0, 0.0, 0.0, 1.0,
            ],
        );
        assert_eq!(diagonal_blocks(&c), vec![0..1, 1..3, 3..4]);
    }

    #[test]
    fn a_far_coupling_merges_everything_between() {
        let mut c = DMatrix::identity(4, 4);
        c[(0, 3)] = 0.1;
        c[(3, 0)] = 0.1;
        assert_eq!(diagonal_blocks(&c), vec![0..4]);
    }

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
}
