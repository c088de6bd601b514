//! Inverse dynamics: the recursive Newton–Euler algorithm.

use nalgebra::{DVector, Vector3};

use crate::data::{Configuration, Data, compute_transforms, project, subspace};
use crate::error::{Result, check_vector};
use crate::model::Model;
use crate::spatial::Spatial;

/// Inverse dynamics `tau = M(q) a + C(q, v) v + g(q)`: the joint torques [N m or N] that
/// give accelerations `a` at state (`q`, `v`) under `gravity` [m/s^2, base frame].
///
/// Featherstone's RNEA on the segment tree (velocities and accelerations outwards, with
/// gravity as a base acceleration `-g`; forces inwards), then projected onto the chain
/// variables: `tau[k] = Σ multiplier_s * tau_s` over the segments s that variable k
/// drives (so mimic joints load their leader). Joint damping is not included (as in
/// Pinocchio). All vectors have [`Model::nv`] entries. Allocates nothing.
///
/// # Errors
/// [`crate::Error::Input`] for a wrong length, [`crate::Error::Input`] for a
/// NaN or infinite entry (also in `gravity`).
///
/// # Examples
/// ```
/// use kinematics::{LoadOptions, Robot};
/// use nalgebra::Vector3;
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
/// let model = dynamics::Model::new(&robot.chain("base_link", "link3").unwrap());
/// let mut data = dynamics::Data::new(&model);
/// let g = Vector3::new(0.0, -9.81, 0.0);
/// let tau = dynamics::rnea(&model, &mut data, &[0.0; 3], &[0.0; 3], &[0.0; 3], &g).unwrap();
/// // Stretched along x: joint 1 holds every link's weight times its centre's distance,
/// // 9.81 (1 * 0.15 + 0.8 * (0.3 + 0.125) + 0.5 * (0.55 + 0.1)) = 8.0442 N m.
/// assert!((tau[0] - 9.81 * (0.15 + 0.8 * 0.425 + 0.5 * 0.65)).abs() < 1e-12);
/// ```
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'d DVector<f64>> {
    let nv = model.nv();
    check_vector("q", q, nv)?;
    check_vector("v", v, nv)?;
    check_vector("a", a, nv)?;
    check_vector("gravity", gravity.as_slice(), 3)?;
    rnea_unchecked(model, data, Configuration::Q(q), Some(v), Some(a), gravity);
    Ok(&data.tau)
}

/// The bias `C(q, v) v + g(q)` [N m or N]: [`rnea`] at `a = 0` (Pinocchio's
/// `nonLinearEffects`).
///
/// # Errors
/// As [`rnea`].
///
/// # Examples
/// ```
/// use kinematics::{LoadOptions, Robot};
/// use nalgebra::Vector3;
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
/// let model = dynamics::Model::new(&robot.chain("base_link", "link3").unwrap());
/// let mut data = dynamics::Data::new(&model);
/// // Joint 1 turning at 2 rad/s, links 2 and 3 pointing along y from (0.3, 0): joint 2
/// // holds them against the centrifugal pull, ω² x_joint2 Σ m y_com =
/// // 4 * 0.3 * (0.8 * 0.125 + 0.5 * 0.35) = 0.33 N m.
/// let q = [0.0, std::f64::consts::FRAC_PI_2, 0.0];
/// let tau = dynamics::bias(&model, &mut data, &q, &[2.0, 0.0, 0.0], &Vector3::zeros()).unwrap();
/// assert!((tau[1] - 0.33).abs() < 1e-12);
/// ```
pub fn bias<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'d DVector<f64>> {
    let nv = model.nv();
    check_vector("q", q, nv)?;
    check_vector("v", v, nv)?;
    check_vector("gravity", gravity.as_slice(), 3)?;
    rnea_unchecked(model, data, Configuration::Q(q), Some(v), None, gravity);
    Ok(&data.tau)
}

/// The gravity torque `g(q)` [N m or N]: [`rnea`] at `v = a = 0`. A controller adds it for
/// gravity compensation.
///
/// # Errors
/// As [`rnea`].
///
/// # Examples
/// ```
/// use kinematics::{LoadOptions, Robot};
/// use nalgebra::Vector3;
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
/// let model = dynamics::Model::new(&robot.chain("base_link", "link3").unwrap());
/// let mut data = dynamics::Data::new(&model);
/// // Joint 3 holds link3 alone: 0.5 kg at 0.1 m.
/// let g = dynamics::gravity_torque(&model, &mut data, &[0.0; 3], &Vector3::new(0.0, -9.81, 0.0)).unwrap();
/// assert!((g[2] - 0.5 * 9.81 * 0.1).abs() < 1e-12);
/// ```
pub fn gravity_torque<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'d DVector<f64>> {
    check_vector("q", q, model.nv())?;
    check_vector("gravity", gravity.as_slice(), 3)?;
    rnea_unchecked(model, data, Configuration::Q(q), None, None, gravity);
    Ok(&data.tau)
}

/// [`gravity_torque`] at the configuration of `poses` (from [`kinematics::fk()`] on the
/// model's chain at `q`): reuses that forward pass's joint sines and cosines instead of a
/// second one. Allocates nothing.
///
/// # Errors
/// [`crate::Error::Input`] when `poses` come from a chain with other segments,
/// [`crate::Error::Input`] for a non-finite `gravity`.
pub fn gravity_torque_at<'d>(
    model: &Model,
    data: &'d mut Data,
    poses: &kinematics::Poses,
    gravity: &Vector3<f64>,
) -> Result<&'d DVector<f64>> {
    crate::data::check_poses(model, poses)?;
    check_vector("gravity", gravity.as_slice(), 3)?;
    rnea_unchecked(
        model,
        data,
        Configuration::Poses(poses),
        None,
        None,
        gravity,
    );
    Ok(&data.tau)
}

/// RNEA with `None` meaning a zero vector; inputs already checked.
pub(crate) fn rnea_unchecked(
    model: &Model,
    data: &mut Data,
    config: Configuration<'_>,
    v: Option<&[f64]>,
    a: Option<&[f64]>,
    gravity: &Vector3<f64>,
) {
    data.check(model);
    compute_transforms(model, data, config);
    let base_acc = Spatial::new(-gravity, Vector3::zeros());
    for (i, seg) in model.segments.iter().enumerate() {
        let x = &data.x[i];
        let s = subspace(seg);
        let (vp, ap) = match seg.parent {
            Some(p) => (data.v[p], data.a[p]),
            None => (Spatial::zero(), base_acc),
        };
        let qd = v.map_or(0.0, |v| seg.multiplier * v[seg.variable]);
        let qdd = a.map_or(0.0, |a| seg.multiplier * a[seg.variable]);
        let vj = s.scale(qd);
        let vi = x.motion_to_child(&vp).add(&vj);
        let ai = x
            .motion_to_child(&ap)
            .add(&s.scale(qdd))
            .add(&vi.cross_motion(&vj));
        let inertia = &seg.inertia;
        data.f[i] = inertia
            .mul_motion(&ai)
            .add(&vi.cross_force(&inertia.mul_motion(&vi)));
        data.v[i] = vi;
        data.a[i] = ai;
    }
    data.tau.fill(0.0);
    for (i, seg) in model.segments.iter().enumerate().rev() {
        let fi = data.f[i];
        data.tau[seg.variable] += seg.multiplier * project(seg, &fi);
        if let Some(p) = seg.parent {
            let fp = data.x[i].force_to_parent(&fi);
            data.f[p] = data.f[p].add(&fp);
        }
    }
}
