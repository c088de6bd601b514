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

/// `multipoint solve --json`.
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
    /// `K_j` (m × m).
    pub joint_stiffness: Vec<Vec<f64>>,
    /// `C_j = K_j^+` (eq. 31).
    pub joint_compliance: Vec<Vec<f64>>,
    /// `K*` (r × r).
    pub target_stiffness: Vec<Vec<f64>>,
    /// `K` of eq. (25) at `K_j`.
    pub model_stiffness: Vec<Vec<f64>>,
    /// `G` of eq. (26).
    pub residual: f64,
    /// The rank s.
    pub rank: usize,
    /// Whether the target is met exactly in the method's model.
    pub realizable: bool,
    /// `C_true = A K_theta^+ A^T` (r × r), null when unbounded.
    pub true_compliance: Option<Vec<Vec<f64>>>,
    /// Every point is restrained.
    pub bounded: bool,
    /// sym(K_theta) is positive semidefinite (object included).
    pub stable: bool,
    /// `||C_true − C*||_F / ||C*||_F`, null when unbounded.
    pub compliance_error: Option<f64>,
    /// sym(K_j) alone is positive semidefinite: stable if the contact is lost.
    pub free_arm_stable: bool,
    /// Points chosen from obstacle distances (empty without obstacles).
    pub chosen_points: Vec<ChosenPoint>,
    /// Warnings (URDF, geometry) worth a look.
    pub warnings: Vec<String>,
}

impl SolveReport {
    /// The report of a solution for `points` (in stacking order, the contact last).
    pub fn new(
        solution: &Solution,
        points: &[Point],
        space: TaskSpace,
        chosen_points: Vec<ChosenPoint>,
        warnings: Vec<String>,
    ) -> Self {
        let e = &solution.evaluation;
        SolveReport {
            method: solution.method.name().to_owned(),
            dof: solution.joint_stiffness.nrows(),
            task_dim: space.dim(),
            points: points.iter().map(|p| p.name.clone()).collect(),
            rows: points.iter().map(|p| p.frame.rows.to_vec()).collect(),
            joint_stiffness: rows(&solution.joint_stiffness),
            joint_compliance: rows(&solution.joint_compliance),
            target_stiffness: rows(&solution.target_stiffness),
            model_stiffness: rows(&solution.model_stiffness),
            residual: solution.residual,
            rank: solution.rank,
            realizable: solution.realizable,
            true_compliance: e.true_compliance.as_ref().map(rows),
            bounded: e.bounded,
            stable: e.stable,
            compliance_error: e.compliance_error,
            free_arm_stable: e.free_arm_stable,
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
            self.rank,
            self.realizable,
            self.bounded,
            self.stable,
            self.free_arm_stable,
            self.residual
        );
        if let Some(e) = self.compliance_error {
            s += &format!("compliance error ||C_true - C*|| / ||C*|| = {e:.6e}\n");
        }
        s += &format!(
            "joint stiffness K_j:\n{}\n",
            matrix_text(&self.joint_stiffness)
        );
        if let Some(c) = &self.true_compliance {
            s += &format!("true compliance C_true:\n{}\n", matrix_text(c));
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
