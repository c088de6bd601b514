//! The task object as the paper's object arm: a spring (and optional damper and mass) at
//! the contact point that closes the chain.

use kinematics::{Inertial, LinkPoint, TaskSpace};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Matrix6xX, Rotation3, UnitQuaternion, Vector3, Vector6,
};

use dynamics::Error;
use dynamics::spatial::skew;

use crate::error::Result;

/// Below this rotation angle \[rad\] the logarithm and its Jacobian use their Taylor series
/// (the closed forms divide by the angle); the series' first dropped terms are
/// O(angle^4) relative, below 1e-16 there.
const SMALL_ANGLE: f64 = 1e-4;

/// The rotation vector `φ = θ u` of a unit quaternion (the SO(3) logarithm), with
/// `θ ∈ [0, π]`: `q` and `-q` (the same rotation) give the same vector, so the error is
/// continuous across the quaternion double cover and only flips direction where the
/// rotation itself passes through π.
///
/// # Examples
/// ```
/// use nalgebra::{UnitQuaternion, Vector3};
/// let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3);
/// let phi = simulation::rotation_log(&q);
/// assert!((phi - Vector3::new(0.0, 0.0, 0.3)).norm() < 1e-15);
/// // The same rotation written as -q.
/// let minus = UnitQuaternion::new_unchecked(-q.into_inner());
/// assert!((simulation::rotation_log(&minus) - phi).norm() < 1e-15);
/// ```
pub fn rotation_log(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s = v.norm();
    let theta = 2.0 * s.atan2(w);
    if theta < SMALL_ANGLE {
        // θ/s = 2 atan(s/w)/s with s = sin(θ/2), w = cos(θ/2): 2/w (1 - s²/(3w²)) + O(s⁴).
        v * (2.0 / w * (1.0 - s * s / (3.0 * w * w)))
    } else {
        v * (theta / s)
    }
}

/// The inverse left Jacobian of SO(3): `dφ/dt = J_l^-1(φ) ω` for `R = exp(φ)` with
/// spatial angular velocity ω (`Ṙ = [ω]× R`):
/// `J_l^-1 = 1 - ½[φ]× + (1/θ² - (1 + cos θ)/(2 θ sin θ)) [φ]×²`.
pub fn log_jacobian_inverse(phi: &Vector3<f64>) -> Matrix3<f64> {
    let theta = phi.norm();
    let coefficient = if theta < SMALL_ANGLE {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        1.0 / (theta * theta) - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    };
    let s = skew(phi);
    Matrix3::identity() - s * 0.5 + s * s * coefficient
}

/// Below this rotation angle \[rad\] the derivative of the [`log_jacobian_inverse`]
/// coefficient uses its series: the closed form subtracts terms of size `2/θ⁴` to get
/// about 1/360, losing `eps · 2/θ⁴ · 360` relative (1e-8 at 0.1 rad, the switch), while
/// the series' first dropped term is `θ⁶/5e6` (4e-13 there).
const SMALL_ANGLE_DERIVATIVE: f64 = 0.1;

/// The directional derivative of the inverse left Jacobian of SO(3)
/// ([`log_jacobian_inverse`]) at `φ` along `δ`:
/// `d/dε J_l^-1(φ + ε δ) = -½[δ]× + c(θ) ([δ]×[φ]× + [φ]×[δ]×) + (c'(θ)/θ) (φ·δ) [φ]×²`
/// with `c(θ) = 1/θ² - (1 + cos θ)/(2 θ sin θ)` and
/// `c'(θ) = -2/θ³ + 1/(4 θ sin²(θ/2)) + cot(θ/2)/(2 θ²)` (series
/// `c'/θ = 1/360 + θ²/7560 + θ⁴/201600` below 0.1 rad). For the second derivatives of
/// the object spring's rotation error (the statics' Hessian).
///
/// # Examples
/// ```
/// use nalgebra::Vector3;
/// let (phi, delta) = (Vector3::new(0.3, -0.2, 0.9), Vector3::new(0.1, 0.4, -0.2));
/// let h = 1e-6;
/// let fd = (simulation::log_jacobian_inverse(&(phi + delta * h))
///     - simulation::log_jacobian_inverse(&(phi - delta * h))) / (2.0 * h);
/// let d = simulation::log_jacobian_inverse_derivative(&phi, &delta);
/// assert!((d - fd).amax() < 1e-9);
/// ```
pub fn log_jacobian_inverse_derivative(phi: &Vector3<f64>, delta: &Vector3<f64>) -> Matrix3<f64> {
    let theta = phi.norm();
    let (coefficient, slope_over_theta) = if theta < SMALL_ANGLE_DERIVATIVE {
        coefficients_series(theta)
    } else {
        coefficients_closed(theta)
    };
    let (p, d) = (skew(phi), skew(delta));
    -d * 0.5 + (d * p + p * d) * coefficient + p * p * (slope_over_theta * phi.dot(delta))
}

/// `(c(θ), c'(θ)/θ)` of [`log_jacobian_inverse_derivative`] by their series.
fn coefficients_series(theta: f64) -> (f64, f64) {
    let t2 = theta * theta;
    (
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0,
        1.0 / 360.0 + t2 / 7560.0 + t2 * t2 / 201_600.0,
    )
}

/// `(c(θ), c'(θ)/θ)` of [`log_jacobian_inverse_derivative`] in closed form.
fn coefficients_closed(theta: f64) -> (f64, f64) {
    let half = 0.5 * theta;
    let c = 1.0 / (theta * theta) - (1.0 + theta.cos()) / (2.0 * theta * theta.sin());
    let slope = -2.0 / theta.powi(3)
        + 1.0 / (4.0 * theta * half.sin().powi(2))
        + half.cos() / half.sin() / (2.0 * theta * theta);
    (c, slope / theta)
}

/// The full nonlinear pose error of frame `current` from frame `rest` (both in the base
/// frame), in task-frame axes: `[R_t^T (p - p_0); R_t^T log(R R_0^T)]` [m, rad]
/// (rows `[linear; angular]`, the rotation from [`rotation_log`]).
///
/// # Examples
/// ```
/// use nalgebra::{Isometry3, Rotation3, Vector3};
/// let rest = Isometry3::identity();
/// let moved = Isometry3::new(Vector3::new(0.01, 0.0, 0.0), Vector3::new(0.0, 0.0, 0.2));
/// // A task frame turned 90° about z sees the +x move along its -y axis.
/// let rt = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
/// let e = simulation::pose_error(&rest, &moved, &rt);
/// assert!((e[1] + 0.01).abs() < 1e-15 && (e[5] - 0.2).abs() < 1e-15);
/// ```
pub fn pose_error(
    rest: &Isometry3<f64>,
    current: &Isometry3<f64>,
    task_rotation: &Rotation3<f64>,
) -> Vector6<f64> {
    let phi = rotation_log(&(current.rotation * rest.rotation.inverse()));
    pose_error_with_log(rest, current, task_rotation, &phi)
}

/// [`pose_error`] given `phi`, the log of `current.rotation * rest.rotation^-1` (for a
/// caller that needs `phi` too: one log, the same bits).
fn pose_error_with_log(
    rest: &Isometry3<f64>,
    current: &Isometry3<f64>,
    task_rotation: &Rotation3<f64>,
    phi: &Vector3<f64>,
) -> Vector6<f64> {
    let lin = task_rotation
        .inverse_transform_vector(&(current.translation.vector - rest.translation.vector));
    let ang = task_rotation.inverse_transform_vector(phi);
    Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}

/// The task object at the contact point, as the paper's object arm (METHOD.md sec. 1):
/// a spring of stiffness `K_o = C_o^-1` on the contact frame's pose error from its rest
/// pose (the pose at the start of a simulation), with an optional damper and an optional
/// body rigidly attached at the contact point.
///
/// The spring acts on the full nonlinear error `e` of [`pose_error`] (task-frame rows of
/// the [`TaskSpace`]), with potential `V = ½ e^T K_o e` and generalised force
/// `tau = -(∂e/∂q)^T (K_o e + D ė)`, `∂e/∂q = blockdiag(R_t^T, R_t^T J_l^-1(φ)) J`
/// (J the contact Jacobian, `LocalWorldAligned`): exactly the gradient of V, so the
/// undamped closed chain conserves energy. For small errors this is the paper's
/// `f = -K_o dX` applied through `J^T`.
#[derive(Debug, Clone)]
pub struct Object {
    /// The contact point; the contact frame has the point's link orientation.
    pub contact: LinkPoint,
    /// Orientation of the task frame relative to the base.
    pub task_rotation: Rotation3<f64>,
    /// Planar (rows x, y, rot z) or spatial (all six).
    pub space: TaskSpace,
    /// `K_o` (l × l, task frame) [N/m, N/rad, N m/m, N m/rad]; symmetric for a
    /// conservative spring.
    pub stiffness: DMatrix<f64>,
    /// Viscous damping on `ė` (l × l, task frame) [N s/m, N m s/rad], if any.
    pub damping: Option<DMatrix<f64>>,
    /// A body rigidly attached to the contact link: mass \[kg\], centre of mass relative to
    /// the contact point in the link frame \[m\], inertia about it in link axes [kg m^2].
    pub mass: Option<Inertial>,
}

impl Object {
    /// A massless, undamped object of stiffness `stiffness` (`K_o`, l × l).
    ///
    /// # Errors
    /// [`Error::Input`] if `stiffness` is not l × l or has a NaN entry.
    pub fn new(
        contact: LinkPoint,
        task_rotation: Rotation3<f64>,
        space: TaskSpace,
        stiffness: DMatrix<f64>,
    ) -> Result<Self> {
        check_square("object stiffness", &stiffness, space.dim())?;
        Ok(Object {
            contact,
            task_rotation,
            space,
            stiffness,
            damping: None,
            mass: None,
        })
    }

    /// With a damper `D` (l × l).
    ///
    /// # Errors
    /// As [`Object::new`] for `damping`.
    pub fn with_damping(mut self, damping: DMatrix<f64>) -> Result<Self> {
        check_square("object damping", &damping, self.space.dim())?;
        self.damping = Some(damping);
        Ok(self)
    }

    /// With a rigid body at the contact point (see [`Object::mass`]).
    pub fn with_mass(mut self, body: Inertial) -> Self {
        self.mass = Some(body);
        self
    }

    /// The task error `e` (l rows) of the contact frame `current` from `rest`.
    pub fn error(&self, rest: &Isometry3<f64>, current: &Isometry3<f64>) -> DVector<f64> {
        let e = pose_error(rest, current, &self.task_rotation);
        DVector::from_iterator(self.space.dim(), self.space.rows().iter().map(|&r| e[r]))
    }

    /// The static spring force `-K_o e` (task frame, l rows) [N, N m].
    ///
    /// # Examples
    /// ```
    /// use kinematics::{LinkId, LinkPoint, TaskSpace};
    /// use nalgebra::{DMatrix, Isometry3, Rotation3, Vector3};
    /// let k = DMatrix::from_diagonal(&nalgebra::dvector![1000.0, 200.0, 50.0]);
    /// let object = simulation::Object::new(
    ///     LinkPoint::new(LinkId(3), Vector3::zeros()), Rotation3::identity(), TaskSpace::Planar, k,
    /// ).unwrap();
    /// let moved = Isometry3::translation(0.01, -0.02, 0.0);
    /// let f = object.force(&Isometry3::identity(), &moved);
    /// assert!((f[0] + 10.0).abs() < 1e-12 && (f[1] - 4.0).abs() < 1e-12);
    /// ```
    pub fn force(&self, rest: &Isometry3<f64>, current: &Isometry3<f64>) -> DVector<f64> {
        -(&self.stiffness * self.error(rest, current))
    }

    /// The spring's potential energy `½ e^T K_o e` \[J\].
    pub fn potential(&self, rest: &Isometry3<f64>, current: &Isometry3<f64>) -> f64 {
        let e = self.error(rest, current);
        0.5 * e.dot(&(&self.stiffness * &e))
    }
}

fn check_square(what: &'static str, m: &DMatrix<f64>, l: usize) -> Result<()> {
    numeric::check_square(what, m, l).map_err(|e| Error::from(e).into())
}

/// Scratch for the object's generalised force, sized once.
#[derive(Debug, Clone)]
pub(crate) struct SpringScratch {
    /// e, then the force `-K e - D ė` (l).
    pub e: DVector<f64>,
    pub force: DVector<f64>,
    pub e_dot: DVector<f64>,
}

impl SpringScratch {
    pub fn new(l: usize) -> Self {
        SpringScratch {
            e: DVector::zeros(l),
            force: DVector::zeros(l),
            e_dot: DVector::zeros(l),
        }
    }
}

impl Object {
    /// Adds the object's generalised force to `tau` given the contact frame's rest and
    /// current poses and its `LocalWorldAligned` Jacobian `jac`; leaves the task-frame
    /// force `-K e - D ė` in `s.force`. Allocates nothing.
    pub(crate) fn add_torque(
        &self,
        rest: &Isometry3<f64>,
        current: &Isometry3<f64>,
        jac: &Matrix6xX<f64>,
        v: &[f64],
        s: &mut SpringScratch,
        tau: &mut DVector<f64>,
    ) {
        let phi = rotation_log(&(current.rotation * rest.rotation.inverse()));
        let e6 = pose_error_with_log(rest, current, &self.task_rotation, &phi);
        let rt = self.task_rotation.matrix().transpose();
        let ang_map = rt * log_jacobian_inverse(&phi);
        let rows = self.space.rows();
        for (k, &r) in rows.iter().enumerate() {
            s.e[k] = e6[r];
        }
        s.force.gemv(-1.0, &self.stiffness, &s.e, 0.0);
        if let Some(d) = &self.damping {
            // ė = ∂e/∂q v: the rows of [R_t^T (J v)_lin; R_t^T J_l^-1 (J v)_ang].
            let mut jv = Vector6::zeros();
            for (col, vc) in jac.column_iter().zip(v) {
                jv += col * *vc;
            }
            let lin = rt * jv.fixed_rows::<3>(0);
            let ang = ang_map * jv.fixed_rows::<3>(3);
            for (k, &r) in rows.iter().enumerate() {
                s.e_dot[k] = if r < 3 { lin[r] } else { ang[r - 3] };
            }
            s.force.gemv(-1.0, d, &s.e_dot, 1.0);
        }
        // tau += (∂e/∂q)^T f = J^T [R_t f_lin; (R_t^T J_l^-1)^T f_ang], f's rows placed in
        // the full six (zeros for the rows the task space leaves out).
        let (mut f_lin, mut f_ang) = (Vector3::zeros(), Vector3::zeros());
        for (k, &r) in rows.iter().enumerate() {
            if r < 3 {
                f_lin[r] = s.force[k];
            } else {
                f_ang[r - 3] = s.force[k];
            }
        }
        let w_lin = rt.tr_mul(&f_lin);
        let w_ang = ang_map.tr_mul(&f_ang);
        for (t, col) in tau.iter_mut().zip(jac.column_iter()) {
            *t += col.fixed_rows::<3>(0).dot(&w_lin) + col.fixed_rows::<3>(3).dot(&w_ang);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn log_jacobian_inverse_maps_angular_velocity_to_log_rate() {
        // Central differences of log(exp(h ω) R) at h = ±1e-6 (rel. tol. 1e-6).
        let r = UnitQuaternion::from_scaled_axis(Vector3::new(0.4, -1.1, 2.0));
        let w = Vector3::new(0.3, 0.7, -0.2);
        let h = 1e-6;
        let plus = rotation_log(&(UnitQuaternion::from_scaled_axis(w * h) * r));
        let minus = rotation_log(&(UnitQuaternion::from_scaled_axis(-w * h) * r));
        let fd = (plus - minus) / (2.0 * h);
        let analytic = log_jacobian_inverse(&rotation_log(&r)) * w;
        assert_relative_eq!(fd, analytic, epsilon = 1e-6, max_relative = 1e-6);
    }

    #[test]
    fn log_jacobian_inverse_derivative_matches_finite_differences() {
        // Central differences, h = 1e-6, rel. tol. 1e-6, on both sides of the series
        // switch and at large angles.
        let delta = Vector3::new(0.7, -0.3, 0.5);
        let axis = Vector3::new(1.0, 2.0, -0.5).normalize();
        for theta in [1e-3, 0.05, 0.099, 0.101, 0.5, 2.0, 3.0] {
            let phi = axis * theta;
            let h = 1e-6;
            let fd = (log_jacobian_inverse(&(phi + delta * h))
                - log_jacobian_inverse(&(phi - delta * h)))
                / (2.0 * h);
            let d = log_jacobian_inverse_derivative(&phi, &delta);
            assert_relative_eq!(d, fd, epsilon = 1e-6, max_relative = 1e-6);
        }
        // The series and the closed form agree at the switch, to the closed form's
        // round-off there: c subtracts two terms of 1/θ² = 100 (1e-11 relative of its
        // 0.083), c'/θ two of 2/θ⁴ (SMALL_ANGLE_DERIVATIVE: 1e-8).
        let (series, closed) = (
            coefficients_series(SMALL_ANGLE_DERIVATIVE),
            coefficients_closed(SMALL_ANGLE_DERIVATIVE),
        );
        assert_relative_eq!(series.0, closed.0, max_relative = 1e-10);
        assert_relative_eq!(series.1, closed.1, max_relative = 1e-8);
    }

    #[test]
    fn small_angle_branch_is_continuous() {
        let axis = Vector3::new(1.0, 2.0, -0.5).normalize();
        for theta in [0.5 * SMALL_ANGLE, 2.0 * SMALL_ANGLE] {
            let q = UnitQuaternion::from_scaled_axis(axis * theta);
            assert_relative_eq!(rotation_log(&q), axis * theta, max_relative = 1e-14);
        }
        let below = log_jacobian_inverse(&(axis * 0.999 * SMALL_ANGLE));
        let above = log_jacobian_inverse(&(axis * 1.001 * SMALL_ANGLE));
        assert_relative_eq!(below, above, epsilon = 1e-6);
    }
}
