//! Forward dynamics: the articulated-body algorithm, or CRBA and a Cholesky solve.

use nalgebra::{DVector, Vector3};
use numeric::{cholesky_in_place, cholesky_solve_in_place};

use crate::crba::crba_unchecked;
use crate::data::{Configuration, Data, base_bodies};
use crate::error::{Error, Result, check_vector};
use crate::model::Model;
use crate::rnea::rnea_unchecked;
use crate::spatial::{BlockInertia, Spatial};

/// Smallest accepted pivot of the mass matrix (ABA's `D_i`, Cholesky's diagonal),
/// relative to the model's inertia scale (the sum over segments of mass plus inertia
/// trace, in mixed units [kg + kg m^2]): a pivot this small means a joint moves no mass,
/// and its acceleration is undefined.
pub const PIVOT_TOLERANCE: f64 = 1e-12;

/// Forward dynamics `a = M(q)^-1 (tau - C(q, v) v - g(q))` [rad/s^2 or m/s^2] for joint
/// torques `tau` [N m or N] at state (`q`, `v`) under `gravity` [m/s^2, base frame].
///
/// When every variable drives exactly one segment ([`Model::one_segment_per_variable`])
/// this is Featherstone's articulated-body algorithm, O(n); with mimic joints it is
/// [`crate::crba()`] plus the bias from [`crate::rnea()`] and an in-place Cholesky solve.
/// Joint damping is not included (as in Pinocchio). Allocates nothing.
///
/// # Errors
/// [`Error::Input`] for the inputs;
/// [`Error::SingularMassMatrix`] when a joint moves no mass (e.g. a massless chain).
///
/// # Examples
/// ```
/// use kinematics::{LoadOptions, Robot};
/// use nalgebra::Vector3;
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
/// let model = dynamics::Model::new(&robot.chain("base_link", "link3").unwrap());
/// let mut data = dynamics::Data::new(&model);
/// let q = [0.3, -0.2, 0.5];
/// let a = dynamics::aba(&model, &mut data, &q, &[0.0; 3], &[1.0, 0.0, 0.0], &Vector3::zeros())
///     .unwrap()
///     .clone();
/// // Consistent with the mass matrix: M a = tau.
/// let m = dynamics::crba(&model, &mut data, &q).unwrap();
/// let tau = m * a;
/// assert!((tau[0] - 1.0).abs() < 1e-12 && tau[1].abs() < 1e-12 && tau[2].abs() < 1e-12);
/// ```
pub fn aba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'d DVector<f64>> {
    let nv = model.nv();
    check_vector("q", q, nv)?;
    check_vector("v", v, nv)?;
    check_vector("tau", tau, nv)?;
    check_vector("gravity", gravity.as_slice(), 3)?;
    aba_unchecked(model, data, Configuration::Q(q), v, tau, gravity)?;
    Ok(&data.ddq)
}

/// [`aba`] at the configuration of `poses` (from [`kinematics::fk()`] on the model's chain at
/// `q`): reuses that forward pass's joint sines and cosines instead of a second one.
/// Allocates nothing.
///
/// # Errors
/// As [`aba`]; [`Error::Input`] when `poses` come from a chain with other segments.
pub fn aba_at<'d>(
    model: &Model,
    data: &'d mut Data,
    poses: &kinematics::Poses,
    v: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> Result<&'d DVector<f64>> {
    let nv = model.nv();
    crate::data::check_poses(model, poses)?;
    check_vector("v", v, nv)?;
    check_vector("tau", tau, nv)?;
    check_vector("gravity", gravity.as_slice(), 3)?;
    aba_unchecked(model, data, Configuration::Poses(poses), v, tau, gravity)?;
    Ok(&data.ddq)
}

/// Forward dynamics on checked input.
pub(crate) fn aba_unchecked(
    model: &Model,
    data: &mut Data,
    config: Configuration<'_>,
    v: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> Result<()> {
    if model.one_segment_per_variable {
        articulated_body_world(model, data, config, v, tau, gravity)
    } else {
        crba_cholesky(model, data, config, v, tau, gravity)
    }
}

/// Featherstone's articulated-body algorithm with every quantity in the base frame about
/// its origin (as Pinocchio 3 does): the inertias are moved to the base once, in pass 1,
/// from each body's centre of mass, and no articulated inertia is transformed between
/// frames in pass 2 (the step that costs most in local frames, 192 multiplications a
/// segment). The motion subspace of segment i is `S_i = [p_i × z_i; z_i]` (revolute, axis
/// `z_i` through the origin `p_i` of its frame) or `[z_i; 0]` (prismatic), and its rate
/// `Ṡ_i = v_i × S_i`, so `c_i = v_i × S_i q̇_i` as in local frames.
fn articulated_body_world(
    model: &Model,
    data: &mut Data,
    config: Configuration<'_>,
    v: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> Result<()> {
    data.check(model);
    base_bodies(model, data, config);
    let segs = &model.segments;
    // Pass 1, outwards: velocities, c_i, the rigid inertias and pA_i = v ×* I v.
    for (i, seg) in segs.iter().enumerate() {
        let vj = data.s[i].scale(v[seg.variable]);
        let vi = match seg.parent {
            Some(p) => data.v[p].add(&vj),
            None => vj,
        };
        let inertia = &data.composite[i];
        data.v[i] = vi;
        data.a[i] = vi.cross_motion(&vj);
        data.f[i] = vi.cross_force(&inertia.mul_motion(&vi));
        data.articulated[i] = BlockInertia::from_base(inertia);
    }
    // Pass 2, inwards: articulated inertias IA_i and bias forces pA_i, added to the
    // parent's as they are (one frame).
    let tolerance = PIVOT_TOLERANCE * model.inertia_scale;
    for i in (0..segs.len()).rev() {
        let seg = &segs[i];
        let s = data.s[i];
        let u = data.articulated[i].mul_motion(&s);
        let d = s.dot(&u);
        if d.partial_cmp(&tolerance) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::SingularMassMatrix {
                joint: seg.name.clone(),
                pivot: d,
                tolerance,
            });
        }
        let d_inv = 1.0 / d;
        let us = tau[seg.variable] - s.dot(&data.f[i]);
        data.u[i] = u;
        data.d_inv[i] = d_inv;
        data.u_scalar[i] = us;
        if let Some(p) = seg.parent {
            // With Ia = IA - U U^T / D: pa = pA + Ia c + U u / D = pA + IA c + U (u - U.c) / D,
            // and the parent gains Ia and pa (the same frame).
            let c = &data.a[i];
            let pa = data.f[i]
                .add(&data.articulated[i].mul_motion(c))
                .add(&u.scale((us - u.dot(c)) * d_inv));
            data.f[p] = data.f[p].add(&pa);
            let ia_a = data.articulated[i].sub_outer(&u, d_inv);
            data.articulated[p].add_assign(&ia_a);
        }
    }
    // Pass 3, outwards: accelerations (gravity enters as the base acceleration -g).
    let base_acc = Spatial::new(-gravity, Vector3::zeros());
    for (i, seg) in segs.iter().enumerate() {
        let ap = match seg.parent {
            Some(p) => data.a[p],
            None => base_acc,
        };
        let a_prime = ap.add(&data.a[i]);
        let qdd = (data.u_scalar[i] - data.u[i].dot(&a_prime)) * data.d_inv[i];
        data.ddq[seg.variable] = qdd;
        data.a[i] = a_prime.add(&data.s[i].scale(qdd));
    }
    Ok(())
}

fn crba_cholesky(
    model: &Model,
    data: &mut Data,
    config: Configuration<'_>,
    v: &[f64],
    tau: &[f64],
    gravity: &Vector3<f64>,
) -> Result<()> {
    rnea_unchecked(model, data, config, Some(v), None, gravity);
    for ((out, t), b) in data.ddq.iter_mut().zip(tau).zip(data.tau.iter()) {
        *out = t - b;
    }
    crba_unchecked(model, data, config);
    data.chol.copy_from(&data.mass);
    let tolerance = PIVOT_TOLERANCE * model.inertia_scale;
    if let Err(k) = cholesky_in_place(&mut data.chol, tolerance) {
        let segment = model.chain.variables()[k].segment;
        return Err(Error::SingularMassMatrix {
            joint: model.segments[segment].name.clone(),
            pivot: data.chol[(k, k)],
            tolerance,
        });
    }
    cholesky_solve_in_place(&data.chol, data.ddq.as_mut_slice());
    Ok(())
}
