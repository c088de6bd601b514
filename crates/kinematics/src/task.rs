//! Task spaces: planar (x, y, rot z of the base XY plane) or spatial (all six rows).

use nalgebra::{DMatrix, Matrix6xX};

/// The task space of a problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskSpace {
    /// Rows (x, y, rot z) of the base XY plane: l = 3.
    Planar,
    /// All six rows `[dx, dy, dz, rot x, rot y, rot z]`: l = 6.
    Spatial,
}

/// Rows of a 6-row Jacobian kept by the planar task space.
pub const PLANAR_ROWS: [usize; 3] = [0, 1, 5];

impl TaskSpace {
    /// The task dimension l.
    pub fn dim(self) -> usize {
        match self {
            TaskSpace::Planar => 3,
            TaskSpace::Spatial => 6,
        }
    }

    /// Which rows of a `[linear; angular]` 6-vector the space keeps.
    pub fn rows(self) -> &'static [usize] {
        match self {
            TaskSpace::Planar => &PLANAR_ROWS,
            TaskSpace::Spatial => &[0, 1, 2, 3, 4, 5],
        }
    }

    /// The name used in scenario files (`planar`, `spatial`).
    pub fn name(self) -> &'static str {
        match self {
            TaskSpace::Planar => "planar",
            TaskSpace::Spatial => "spatial",
        }
    }

    /// Projects a 6 × n Jacobian to the task space's l × n rows.
    ///
    /// # Examples
    /// ```
    /// use kinematics::TaskSpace;
    /// use nalgebra::Matrix6xX;
    /// let j = Matrix6xX::from_fn(2, |r, c| (10 * r + c) as f64);
    /// let p = TaskSpace::Planar.project(&j);
    /// assert_eq!(p.nrows(), 3);
    /// assert_eq!(p[(2, 1)], 51.0); // rot z row of column 1
    /// ```
    pub fn project(self, j: &Matrix6xX<f64>) -> DMatrix<f64> {
        let rows = self.rows();
        DMatrix::from_fn(rows.len(), j.ncols(), |r, c| j[(rows[r], c)])
    }
}
