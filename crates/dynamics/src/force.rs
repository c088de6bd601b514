//! External wrenches at points on the links.

use kinematics::{LinkPoint, TaskSpace};
use nalgebra::{DVector, Matrix6xX, Rotation3, Vector6};

/// A constant wrench at a link point, switched on at time `start` (a step) and applied as
/// `tau += J_p^T [R f; R m]` with `J_p` the point's `LocalWorldAligned` Jacobian (the
/// paper's external force at a virtual end-point, Figs. 4–7).
#[derive(Debug, Clone)]
pub struct ExternalForce {
    /// Where it acts.
    pub point: LinkPoint,
    /// Orientation of the frame `value` is written in, relative to the base (the point's
    /// frame); fixed in time.
    pub rotation: Rotation3<f64>,
    /// The wrench, l entries in the simulation's task space rows (planar: fx, fy, mz;
    /// spatial: fx, fy, fz, mx, my, mz) [N, N m].
    pub value: DVector<f64>,
    /// When it switches on \[s\].
    pub start: f64,
}

impl ExternalForce {
    /// The wrench as a base-frame `[f; m]` 6-vector.
    pub fn base_wrench(&self, space: TaskSpace) -> Vector6<f64> {
        let mut local = Vector6::zeros();
        for (k, &r) in space.rows().iter().enumerate() {
            local[r] = self.value[k];
        }
        let f = self.rotation * local.fixed_rows::<3>(0).into_owned();
        let m = self.rotation * local.fixed_rows::<3>(3).into_owned();
        Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }

    /// Adds `J^T w` to `tau` for the base-frame wrench `w` and Jacobian `jac`.
    pub fn add_torque(jac: &Matrix6xX<f64>, w: &Vector6<f64>, tau: &mut DVector<f64>) {
        for (c, col) in jac.column_iter().enumerate() {
            tau[c] += col.dot(w);
        }
    }
}
