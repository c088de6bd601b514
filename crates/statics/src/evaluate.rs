//! [`evaluate()`]: the force balance `r(q)`, its Jacobian and the potential, term by term.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};

use kinematics::{Frame, Poses, fk, hessian_into, jacobian_into};
use simulation::{
    frame_pose, log_jacobian_inverse, log_jacobian_inverse_derivative, pose_error, rotation_log,
};

use crate::data::{Evaluation, StaticsData};
use crate::error::Result;
use crate::model::{Gains, StaticsModel, check_q};

/// Central-difference step for the derivative of a re-solved `K_j(q)` [rad or m]
/// (STYLE.md's central h = 1e-6): truncation `O(h²)` ≈ 1e-12 relative, round-off
/// `eps |K_j| / h` ≈ 1e-10 relative, both far below what Newton needs (its steps only
/// have to shrink the residual, the residual itself is exact).
pub const KJ_STEP: f64 = 1e-6;

/// `K_j` counts as symmetric (and the held controller as a potential spring) when
/// `|K_j - K_j^T|_max <= KJ_SYMMETRY · |K_j|_max` [-]: the solver's own
/// [`solver::SYMMETRY_TOLERANCE`].
pub const KJ_SYMMETRY: f64 = solver::SYMMETRY_TOLERANCE;

/// `out[k][(r, c)]`-style access: column c of the 6-row matrix `m`, rows `[from, from+3)`.
fn col3(m: &nalgebra::Matrix6xX<f64>, from: usize, c: usize) -> Vector3<f64> {
    m.fixed_view::<3, 1>(from, c).into_owned()
}

/// The net generalised force `r(q)` on the chain at rest at `q` [rad or m] (see
/// [`Evaluation::force`]), its scale, the potential `V(q)` when the system has one, and,
/// if `with_stiffness`, `S = -∂r/∂q`. Term by term (`dq = q - q_d`, `J_x` the
/// `LocalWorldAligned` Jacobian of point x, `∂J_x/∂q_k` its [`kinematics::hessian()`]):
///
/// - controller (eq. 32 at rest): `r = -K_j dq`, `S = K_j`, `V = ½ dq^T K_j dq`; with
///   `K_j(q)` re-solved ([`Gains::Resolved`]) `S = K_j + [∂K_j/∂q_k dq]_k`, the
///   derivative by central differences ([`KJ_STEP`]), and no V;
/// - gravity `g` on the bodies, less the controller's compensation `g_c`:
///   `r = Σ m J_c^T (g - g_c)`, `S = -Σ m [(g - g_c) · ∂J_c[:, c]/∂q_k]`,
///   `V = -Σ m (g - g_c) · c`;
/// - the object (METHOD.md sec. 1; `e = [R_t^T (p - p_0); R_t^T φ]`, `φ = log(R R_0^T)`,
///   `E = ∂e/∂q = blockdiag(R_t^T, R_t^T J_l^-1(φ)) J`): `r = -E^T K_o e`,
///   `S = E^T K_o E + Σ_i (K_o e)_i ∂²e_i/∂q²` with
///   `∂²e_ang/∂q_k∂q_c = R_t^T (D J_l^-1(φ)[J_l^-1 J_ang,k] J_ang,c + J_l^-1 ∂J_ang,c/∂q_k)`,
///   `V = ½ e^T K_o e`;
/// - each constant wrench `w` (base frame) at point p: `r = J_p^T w`,
///   `S = -[w · ∂J_p[:, c]/∂q_k]`, `V = -f · (p - p(q_d))` (pure forces only);
/// - the contact: [`contact::compute`], [`contact::add_stiffness`] (by central
///   differences of the exact force), [`contact::potential`].
///
/// `V` is given when `K_j` is held and symmetric and every wrench is a pure force; then
/// `r = -∇V` and S is its Hessian (symmetric), as `tests/potential.rs` checks by finite
/// differences.
///
/// # Errors
/// [`crate::Error::Input`] for `q`; the controller's,
/// kinematics' and contact's failures.
pub fn evaluate<'d>(
    model: &StaticsModel,
    data: &'d mut StaticsData,
    q: &[f64],
    with_stiffness: bool,
) -> Result<&'d Evaluation> {
    let chain = model.control.chain();
    let m = chain.nq();
    check_q(q, m)?;
    data.evaluations += 1;
    let q_vec = DVector::from_column_slice(q);
    let dq = &q_vec - &model.q_d;
    let k_j = match model.gains {
        Gains::Held => {
            if data.held.is_none() {
                let k = control::joint_stiffness(
                    &model.control,
                    &mut data.control,
                    model.q_d.as_slice(),
                )?;
                data.held = Some(k.clone());
            }
            data.held.clone().expect("set above")
        }
        Gains::Resolved => control::joint_stiffness(&model.control, &mut data.control, q)?.clone(),
    };
    let mut conservative = model.conservative_loads() && numeric::is_symmetric(&k_j, KJ_SYMMETRY);
    let spring = &k_j * &dq;
    let mut scale = spring.amax();
    let mut r = -&spring;
    let mut potential = 0.5 * dq.dot(&spring);
    let mut s = if with_stiffness {
        k_j.clone()
    } else {
        DMatrix::zeros(0, 0)
    };
    let mut differenced = with_stiffness && model.gains == Gains::Resolved;
    if with_stiffness && model.gains == Gains::Resolved {
        add_gain_derivative(model, data, q, &dq, &mut s)?;
        conservative = false;
    }

    let poses: &Poses = fk(chain, &mut data.kin, q)?;
    let mut term = DVector::zeros(m);

    // Gravity on the bodies, less the controller's compensation.
    let g = model.system.gravity()
        - model
            .control
            .gravity()
            .copied()
            .unwrap_or_else(Vector3::zeros);
    // Exactly zero when there is no field or the compensation cancels it (the same
    // numbers subtracted): the bodies then need no Jacobians.
    if g.iter().any(|x| *x != 0.0) {
        let scratch = (&mut data.jac, &mut data.hess[..]);
        gravity_terms(
            model,
            poses,
            &g,
            scratch,
            &mut term,
            &mut s,
            &mut potential,
            with_stiffness,
        )?;
        scale += term.amax();
        r += &term;
    }

    // The object spring.
    if let Some(o) = model.system.object() {
        let v = object_terms(
            model,
            o,
            poses,
            &mut data.jac,
            &mut data.hess,
            &mut term,
            &mut s,
            with_stiffness,
        )?;
        scale += term.amax();
        r += &term;
        potential += v;
    }

    // Constant wrenches.
    let system = &model.system;
    for ((force, wrench), rest) in system
        .forces()
        .iter()
        .zip(system.wrenches())
        .zip(system.force_rest())
    {
        jacobian_into(
            chain,
            poses,
            &force.point,
            Frame::LocalWorldAligned,
            &mut data.jac,
        )?;
        term.fill(0.0);
        for c in 0..m {
            term[c] = data.jac.column(c).dot(wrench);
        }
        scale += term.amax();
        r += &term;
        let f: Vector3<f64> = wrench.fixed_rows::<3>(0).into_owned();
        potential -= f.dot(&(poses.point(&force.point) - rest));
        if with_stiffness {
            hessian_into(chain, poses, &force.point, &mut data.hess)?;
            for (k, h) in data.hess.iter().enumerate() {
                for c in 0..m {
                    let dj: Vector6<f64> = h.column(c).into_owned();
                    s[(c, k)] -= dj.dot(wrench);
                }
            }
        }
    }

    // Contact with obstacles.
    if let (Some(cm), Some(cd)) = (&model.contact, data.contact.as_mut()) {
        term.fill(0.0);
        contact::compute(cm, cd, poses, q, None, Some(term.as_mut_slice()))?;
        scale += term.amax();
        r += &term;
        potential += contact::potential(cm, cd);
        if with_stiffness {
            contact::add_stiffness(cm, cd, q, &mut s)?;
            differenced |= cd.pairs().iter().any(|p| p.penetration > 0.0);
        }
    }

    let evaluation = &mut data.evaluation;
    evaluation.q = q_vec;
    evaluation.force = r;
    evaluation.stiffness = s;
    evaluation.potential = conservative.then_some(potential);
    evaluation.scale = scale;
    evaluation.joint_stiffness = k_j;
    evaluation.differenced = differenced;
    Ok(evaluation)
}

/// The object spring's terms (see [`evaluate`]): its generalised force `-E^T K_o e` into
/// `term`, when `with_stiffness` its stiffness added to `s`; returns its potential
/// `½ e^T K_o e` \[J\]. `jac`, `hess`: scratch.
#[allow(
    clippy::too_many_arguments,
    reason = "the evaluation's parts, each named"
)]
fn object_terms(
    model: &StaticsModel,
    o: &simulation::Object,
    poses: &Poses,
    jac: &mut nalgebra::Matrix6xX<f64>,
    hess: &mut [nalgebra::Matrix6xX<f64>],
    term: &mut DVector<f64>,
    s: &mut DMatrix<f64>,
    with_stiffness: bool,
) -> Result<f64> {
    let chain = model.control.chain();
    let m = chain.nq();
    let rest = model.system.object_rest();
    let k_o = &o.stiffness;
    let current = frame_pose(poses, &o.contact);
    let e6 = pose_error(rest, &current, &o.task_rotation);
    let phi = rotation_log(&(current.rotation * rest.rotation.inverse()));
    let rt: Matrix3<f64> = o.task_rotation.matrix().transpose();
    let l_inv = log_jacobian_inverse(&phi);
    jacobian_into(chain, poses, &o.contact, Frame::LocalWorldAligned, jac)?;
    let rows = o.space.rows();
    let n = rows.len();
    let mut e_dq = DMatrix::zeros(n, m);
    for c in 0..m {
        let lin = rt * col3(jac, 0, c);
        let ang = rt * l_inv * col3(jac, 3, c);
        for (i, &row) in rows.iter().enumerate() {
            e_dq[(i, c)] = if row < 3 { lin[row] } else { ang[row - 3] };
        }
    }
    let e = DVector::from_iterator(n, rows.iter().map(|&row| e6[row]));
    let f = k_o * &e;
    term.fill(0.0);
    term.gemv_tr(-1.0, &e_dq, &f, 0.0);
    if with_stiffness {
        *s += e_dq.transpose() * k_o * &e_dq;
        hessian_into(chain, poses, &o.contact, hess)?;
        for k in 0..m {
            let rate_k = l_inv * col3(jac, 3, k);
            let dl = log_jacobian_inverse_derivative(&phi, &rate_k);
            let h = &hess[k];
            for c in 0..m {
                let lin = rt * col3(h, 0, c);
                let ang = rt * (dl * col3(jac, 3, c) + l_inv * col3(h, 3, c));
                let mut sum = 0.0;
                for (i, &row) in rows.iter().enumerate() {
                    sum += f[i] * if row < 3 { lin[row] } else { ang[row - 3] };
                }
                s[(c, k)] += sum;
            }
        }
    }
    Ok(0.5 * e.dot(&f))
}

/// Gravity `g` (less the compensation) on the bodies (see [`evaluate`]): its generalised
/// force into `term`, its potential subtracted from `potential`, when `with_stiffness` its
/// stiffness added to `s`. `scratch`: a Jacobian and a Hessian.
#[allow(
    clippy::too_many_arguments,
    reason = "the evaluation's parts, each named"
)]
fn gravity_terms(
    model: &StaticsModel,
    poses: &Poses,
    g: &Vector3<f64>,
    (jac, hess): (
        &mut nalgebra::Matrix6xX<f64>,
        &mut [nalgebra::Matrix6xX<f64>],
    ),
    term: &mut DVector<f64>,
    s: &mut DMatrix<f64>,
    potential: &mut f64,
    with_stiffness: bool,
) -> Result<()> {
    let chain = model.control.chain();
    let m = chain.nq();
    term.fill(0.0);
    for (body, mass) in &model.bodies {
        jacobian_into(chain, poses, body, Frame::LocalWorldAligned, jac)?;
        for c in 0..m {
            term[c] += mass * g.dot(&col3(jac, 0, c));
        }
        *potential -= mass * g.dot(&poses.point(body).coords);
        if with_stiffness {
            hessian_into(chain, poses, body, hess)?;
            for (k, h) in hess.iter().enumerate() {
                for c in 0..m {
                    s[(c, k)] -= mass * g.dot(&col3(h, 0, c));
                }
            }
        }
    }
    Ok(())
}

/// With `K_j(q)` re-solved: adds `[∂K_j/∂q_k dq]_k` to `s`, by central differences of
/// step [`KJ_STEP`] (see [`evaluate`]).
fn add_gain_derivative(
    model: &StaticsModel,
    data: &mut StaticsData,
    q: &[f64],
    dq: &DVector<f64>,
    s: &mut DMatrix<f64>,
) -> Result<()> {
    // The probe starts from the controller's selection history, so its points are
    // those of the iterate.
    data.probe.clone_from(&data.control);
    let mut shifted = q.to_vec();
    for k in 0..q.len() {
        shifted[k] = q[k] + KJ_STEP;
        let plus = control::joint_stiffness(&model.control, &mut data.probe, &shifted)?.clone();
        shifted[k] = q[k] - KJ_STEP;
        let minus = control::joint_stiffness(&model.control, &mut data.probe, &shifted)?;
        shifted[k] = q[k];
        let column = (plus - minus) * dq / (2.0 * KJ_STEP);
        let mut target = s.column_mut(k);
        target += column;
    }
    Ok(())
}
