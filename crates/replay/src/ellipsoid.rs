//! A compliance's ellipsoid at a point: the displacements `{C f : |f| = F}` of the
//! translational block, in base axes.

use nalgebra::{DMatrix, Matrix3, Rotation3, SymmetricEigen, UnitQuaternion};

/// The ellipsoid `{C_t f : |f| = force}` of the translational block `C_t` of a point's
/// compliance `c` (over the point's targeted `rows`, in its frame `R_h` = `rotation`,
/// with `axes[r]` the translation axis of row `r` or `None` for a rotation row): the
/// block is `R_h C_t R_h^T` in base axes, an untargeted axis contributes nothing (the
/// ellipsoid is flat along it). Returns the quaternion `[qx, qy, qz, qw]` of the
/// principal axes and the semi-axes `force · λ_i` \[m\], largest first (negative eigenvalues, which only
/// rounding gives a compliance, clamped to 0). `force` in \[N\], `c` in \[m/N\].
pub fn ellipsoid(
    c: &DMatrix<f64>,
    axes: &[Option<usize>],
    rotation: &Rotation3<f64>,
    force: f64,
) -> ([f64; 4], [f64; 3]) {
    let mut local = Matrix3::zeros();
    for (i, ai) in axes.iter().enumerate() {
        for (j, aj) in axes.iter().enumerate() {
            if let (Some(a), Some(b)) = (ai, aj) {
                local[(*a, *b)] = c[(i, j)];
            }
        }
    }
    let r = rotation.matrix();
    let world = r * local * r.transpose();
    let world = 0.5 * (world + world.transpose());
    let eig = SymmetricEigen::new(world);
    // One answer for one ellipsoid, whatever order and signs the decomposition gives:
    // semi-axes from largest to smallest, each of the first two axes with its largest
    // component positive, the third their cross product (a rotation).
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let axis = |k: usize| {
        let u = eig.eigenvectors.column(order[k]).into_owned();
        let big = u.iamax();
        if u[big] < 0.0 { -u } else { u }
    };
    let (u0, u1) = (axis(0), axis(1));
    let v = Matrix3::from_columns(&[u0, u1, u0.cross(&u1)]);
    let q = UnitQuaternion::from_matrix(&v);
    let s = order.map(|k| force * eig.eigenvalues[k].max(0.0));
    ([q.i, q.j, q.k, q.w], s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector3, dmatrix};

    /// The ellipsoid's semi-axes along its rotated axes reproduce `F R C R^T` applied to
    /// them: each principal direction `u_i` satisfies `F C_w u_i = s_i u_i`.
    #[test]
    fn principal_axes_are_eigenvectors_of_the_world_block() {
        let c = dmatrix![0.004, 0.001, 0.0; 0.001, 0.002, 0.0005; 0.0, 0.0005, 0.003];
        let rot = Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        let (q, s) = ellipsoid(&c, &[Some(0), Some(1), Some(2)], &rot, 10.0);
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]));
        let cm = Matrix3::from_fn(|i, j| c[(i, j)]);
        let cw = rot.matrix() * cm * rot.matrix().transpose() * 10.0;
        for (k, axis) in [Vector3::x(), Vector3::y(), Vector3::z()]
            .iter()
            .enumerate()
        {
            let u = q * axis;
            // Eigen-decomposition residual: rounding of a 3x3 at |C| ~ 0.05 (1e-15 relative).
            assert!((cw * u - s[k] * u).norm() < 1e-12, "axis {k}");
        }
        // The semi-axes sum to the trace (F tr C, invariant under rotation).
        assert!((s.iter().sum::<f64>() - 10.0 * 0.009).abs() < 1e-14);
    }

    /// A planar point (rows x, y, rz): the rotation row adds nothing, so the ellipsoid is
    /// flat along z.
    #[test]
    fn rotation_rows_and_missing_axes_are_flat() {
        let c = dmatrix![0.002, 0.0, 0.0; 0.0, 0.001, 0.0; 0.0, 0.0, 0.5];
        let (_, s) = ellipsoid(&c, &[Some(0), Some(1), None], &Rotation3::identity(), 1.0);
        let mut sorted = s;
        sorted.sort_by(f64::total_cmp);
        assert_eq!(sorted[0], 0.0);
        assert!((sorted[1] - 0.001).abs() < 1e-15 && (sorted[2] - 0.002).abs() < 1e-15);
    }
}
