//! JSON reports with the keys DESIGN.md lists (an interface users script against).

use nalgebra::DMatrix;
use serde::Serialize;

use control::Point;
use kinematics::TaskSpace;
use solver::Solution;

/// A matrix as row-major rows.
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// A virtual end-point chosen from an obstacle distance (`solve --json` lists them).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ChosenPoint {
    /// The point's name (`near_<obstacle>`).
    pub name: String,
    /// The obstacle's name.
    pub obstacle: String,
    /// The link the point is on.
    pub link: String,
    /// The point in the link's frame \[m\].
    pub point: [f64; 3],
    /// Distance to the obstacle \[m\] (negative: penetration depth).
    pub distance: f64,
    /// Unit normal from the link toward the obstacle, base frame.
    pub normal: [f64; 3],
}

/// `multipoint solve --json`: the [`Solution`] as it serialises (its matrices as
/// row-major rows, its [`solver::Evaluation`] flattened in), between the report's own
/// keys: `method, dof, task_dim, points, rows`, the solution's, then `chosen_points,
/// warnings`.
#[derive(Debug, Clone, Serialize)]
pub struct SolveReport {
    /// The method's name.
    pub method: String,
    /// m, the number of joints.
    pub dof: usize,
    /// l, the task dimension.
    pub task_dim: usize,
    /// Point names in stacking order, the contact last.
    pub points: Vec<String>,
    /// Targeted rows per point, in the same order.
    pub rows: Vec<Vec<usize>>,
    /// The solution: `K_j`, `C_j`, `K*`, `K`, `G`, the rank, and what the closed chain
    /// does with it.
    #[serde(flatten)]
    pub solution: Solution,
    /// Points chosen from obstacle distances (empty without obstacles).
    pub chosen_points: Vec<ChosenPoint>,
    /// Warnings (URDF, geometry) worth a look.
    pub warnings: Vec<String>,
}

impl SolveReport {
    /// The report of a solution for `points` (in stacking order, the contact last).
    pub fn new(
        solution: Solution,
        points: &[Point],
        space: TaskSpace,
        chosen_points: Vec<ChosenPoint>,
        warnings: Vec<String>,
    ) -> Self {
        SolveReport {
            method: solution.method.name().to_owned(),
            dof: solution.joint_stiffness.nrows(),
            task_dim: space.dim(),
            points: points.iter().map(|p| p.name.clone()).collect(),
            rows: points.iter().map(|p| p.frame.rows.to_vec()).collect(),
            solution,
            chosen_points,
            warnings,
        }
    }
}

/// A matrix as fixed-precision text rows (for terminals and snapshots).
pub fn matrix_text(rows: &[Vec<f64>]) -> String {
    rows.iter()
        .map(|r| {
            r.iter()
                .map(|v| format!("{:>12.5e}", if v.abs() < 1e-300 { 0.0 } else { *v }))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

impl SolveReport {
    /// A human-readable summary.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "method {}: m = {}, l = {}, points {:?}\nrank {} realizable {} bounded {} stable {} free_arm_stable {}\nresidual G = {:.6e}\n",
            self.method,
            self.dof,
            self.task_dim,
            self.points,
            self.solution.rank,
            self.solution.realizable,
            self.solution.evaluation.bounded,
            self.solution.evaluation.stable,
            self.solution.evaluation.free_arm_stable,
            self.solution.residual
        );
        if let Some(e) = self.solution.evaluation.compliance_error {
            s += &format!("compliance error ||C_true - C*|| / ||C*|| = {e:.6e}\n");
        }
        s += &format!(
            "joint stiffness K_j:\n{}\n",
            matrix_text(&rows(&self.solution.joint_stiffness))
        );
        if let Some(c) = &self.solution.evaluation.true_compliance {
            s += &format!("true compliance C_true:\n{}\n", matrix_text(&rows(c)));
        }
        for p in &self.chosen_points {
            s += &format!(
                "chosen point {} on {} at [{:.4}, {:.4}, {:.4}], {:.4} m from {}\n",
                p.name, p.link, p.point[0], p.point[1], p.point[2], p.distance, p.obstacle
            );
        }
        for w in &self.warnings {
            s += &format!("warning: {w}\n");
        }
        s
    }
}
