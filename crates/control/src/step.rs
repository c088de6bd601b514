//! One control tick: [`step`] (select, re-solve, eq. 32), [`step_at`] (the same on the
//! caller's forward pass), [`apply`] (eq. 32 with the gains held), [`solve`] (the full
//! solution at a configuration, for reports).

use kinematics::{Poses, fk};
use solver::{Arms, Solution};
use virtual_arm::{PointFrame, VirtualArms, compute_virtual_arms};

use crate::Command;
use crate::data::ControlData;
use crate::error::{Error, Result};
use crate::model::ControlModel;
use crate::robot::SelfMotion;
use crate::shaping::{limit, rate_band, transition};

/// Checks that `v` has one finite entry per joint.
pub(crate) fn check(what: &'static str, v: &[f64], m: usize) -> Result<()> {
    Ok(numeric::check_vector(what, v, m)?)
}

/// The tick up to the solve: forward kinematics at `q`, distances and the selection of
/// obstacle points (hysteresis against the last tick's), the point list (explicit points,
/// chosen points, the contact) and its virtual arms. Returns the number of chosen points.
fn prepare(model: &ControlModel, data: &mut ControlData, q: &[f64]) -> Result<usize> {
    let (kinematics, tick) = Tick::of(data);
    let poses = fk(model.chain(), kinematics, q)?;
    prepare_at(model, tick, poses, None)
}

/// The parts of [`ControlData`] a tick writes after its forward pass (borrowed apart from
/// the kinematics data that may hold the poses).
struct Tick<'a> {
    frames: &'a mut Vec<PointFrame>,
    command: &'a mut Command,
    distances: Option<&'a mut geometry::Distances>,
    selection: Option<&'a mut crate::Selection>,
    arms: &'a mut VirtualArms,
}

impl<'a> Tick<'a> {
    fn of(data: &'a mut ControlData) -> (&'a mut kinematics::Data, Tick<'a>) {
        (
            &mut data.kinematics,
            Tick {
                frames: &mut data.frames,
                command: &mut data.command,
                distances: data.distances.as_mut(),
                selection: data.selection.as_mut(),
                arms: &mut data.arms,
            },
        )
    }
}

/// Checks that `poses` come from a forward pass on the model's chain (its segment count).
pub(crate) fn check_poses(model: &ControlModel, poses: &Poses) -> Result<()> {
    let expected = model.chain().segments().len();
    if poses.segment_count() == expected {
        Ok(())
    } else {
        Err(Error::Input(numeric::InputError::Dimension {
            what: "poses (segments)",
            expected,
            got: poses.segment_count(),
        }))
    }
}

/// [`prepare`] at the configuration of `poses` (no forward pass of its own), with the
/// caller's narrow phase at that state if `given` (no query of its own).
fn prepare_at(
    model: &ControlModel,
    data: Tick<'_>,
    poses: &Poses,
    given: Option<&geometry::Distances>,
) -> Result<usize> {
    data.frames.clear();
    data.frames.extend(model.points().iter().map(|p| p.frame));
    data.command.chosen.clear();
    if let (Some(o), Some(distances), Some(selection)) =
        (model.obstacles(), data.distances, data.selection)
    {
        match given {
            // The caller's query holds for this data if it saw the obstacles where this
            // data has them; otherwise (an obstacle moved by `set_obstacle_pose`) query.
            Some(d) if distances.same_obstacle_poses(d) => distances.copy_pairs_from(d)?,
            _ => {
                geometry::distances(&o.scene, poses, distances)?;
            }
        }
        crate::select::select_into(&o.scene, distances, &o.policy, selection)?;
        for p in selection.points() {
            data.frames.push(PointFrame {
                point: p.link_point(),
                rotation: p.rotation,
                rows: o.rows,
            });
            data.command.chosen.push(*p);
        }
    }
    data.frames.push(model.contact().frame);
    compute_virtual_arms(model.chain(), poses, model.space(), data.frames, data.arms)?;
    Ok(data.command.chosen.len())
}

/// The solver's view of the virtual arms.
fn arms(arms: &VirtualArms) -> Arms<'_> {
    Arms {
        j0: &arms.j0,
        j1: &arms.j1,
        a: &arms.a,
        jm: &arms.jm,
    }
}

/// One control tick at joint positions `q` [rad or m], velocities `qdot` and desired
/// positions `q_d`: forward kinematics; the distances to the obstacles (at the poses set
/// by [`ControlData::set_obstacle_pose`]) and the points they choose; the virtual arms of
/// every point (METHOD.md sec. 2); `K_j` re-solved by the model's method (eqs. 22-31 for
/// `paper`); whether the closed chain restrains every point (and, if
/// [`ControlData::set_evaluation`] asked, the whole evaluation); and the torque of eq. (32),
///
/// `tau = -K_j (q - q_d) - B_j qdot (+ g(q))`.
///
/// Allocates nothing: every buffer was sized by [`ControlData::new`], whichever points the
/// obstacles choose.
///
/// # Errors
/// [`Error::Input`] for the inputs; geometry and solver failures
/// (a decomposition that does not converge).
///
/// # Examples
/// ```
/// use control::{ControlData, ControlModel, TargetSpec};
/// use kinematics::{LoadOptions, Robot, TaskSpace};
/// use nalgebra::{DMatrix, Rotation3, Vector3};
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar8.urdf");
/// let chain = Robot::from_urdf_file(urdf, &LoadOptions::default())?.chain("base_link", "link8")?;
/// let model = ControlModel::builder(chain, TaskSpace::Planar)
///     .contact(Vector3::new(0.2, 0.0, 0.0), Rotation3::identity(), TargetSpec::diagonal(&[0.001, 0.005, 0.005]))
///     .object_compliance(DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[0.001, 0.005, 0.006])))
///     .damping(DMatrix::identity(8, 8) * 0.1)
///     .build()?;
/// let mut data = ControlData::new(&model);
/// let q = [1.0472, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491, -0.3491];
/// let q_d = q;
/// let command = control::step(&model, &mut data, &q, &[0.0; 8], &q_d)?;
/// // At the desired configuration and at rest, eq. (32) gives no torque.
/// assert!(command.tau().amax() < 1e-12);
/// assert!(command.realizable() && command.bounded());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn step<'d>(
    model: &ControlModel,
    data: &'d mut ControlData,
    q: &[f64],
    qdot: &[f64],
    q_d: &[f64],
) -> Result<&'d Command> {
    step_with(model, data, None, q, qdot, q_d)
}

/// [`step`] at the configuration of `poses`, the forward pass at `q` the caller already
/// ran ([`kinematics::fk()`] on the model's chain): the selection, the virtual arms and
/// the gravity compensation read those poses, so the tick runs no forward pass of its own
/// (a simulator shares one per state with the dynamics and the contact). Allocates
/// nothing.
///
/// # Errors
/// As [`step`]; [`Error::Input`] (`poses (segments)`) for poses of another chain.
/// Poses of this chain at another `q` cannot be told apart: they are the caller's to get
/// right.
pub fn step_at<'d>(
    model: &ControlModel,
    data: &'d mut ControlData,
    poses: &Poses,
    q: &[f64],
    qdot: &[f64],
    q_d: &[f64],
) -> Result<&'d Command> {
    check_poses(model, poses)?;
    step_with(model, data, Some((poses, None)), q, qdot, q_d)
}

/// [`step_at`] with `distances`, the narrow phase the caller ran at the same state on the
/// obstacles of the model's scene (a simulator shares one query per state between the
/// point selection and the contact): the selection reads them, so the tick runs no query
/// of its own, and [`ControlData::distances`] holds a copy. That holds when the caller
/// placed the obstacles where this data has them (the scene's poses, unless
/// [`ControlData::set_obstacle_pose`] moved one); otherwise the tick queries itself, as
/// [`step_at`]. Without obstacles in the model, `distances` is not read. Allocates
/// nothing.
///
/// # Errors
/// As [`step_at`]; a geometry [`Error`] for distances of another scene.
pub fn step_near<'d>(
    model: &ControlModel,
    data: &'d mut ControlData,
    poses: &Poses,
    distances: &geometry::Distances,
    q: &[f64],
    qdot: &[f64],
    q_d: &[f64],
) -> Result<&'d Command> {
    check_poses(model, poses)?;
    step_with(model, data, Some((poses, Some(distances))), q, qdot, q_d)
}

/// [`step`] on its own forward pass (`at` `None`) or the caller's (with the caller's
/// narrow phase, if any).
fn step_with<'d>(
    model: &ControlModel,
    data: &'d mut ControlData,
    at: Option<(&Poses, Option<&geometry::Distances>)>,
    q: &[f64],
    qdot: &[f64],
    q_d: &[f64],
) -> Result<&'d Command> {
    let m = model.dof();
    check("qdot", qdot, m)?;
    check("q_d", q_d, m)?;
    data.shaping.update_contact(model.robot().contact);
    let chosen = resolve(model, data, at, q)?;
    let poses = at.map(|(p, _)| p);
    let problem = model.problem(chosen);
    {
        let arms = arms(&data.arms);
        let command = &mut data.command;
        if data.evaluate {
            let e = solver::evaluate_with(
                problem,
                &arms,
                &command.joint_stiffness,
                &mut data.workspace,
            )?;
            command.bounded = e.bounded;
            command.store_evaluation(e);
        } else {
            command.bounded = solver::bounded_with(
                problem,
                &arms,
                &command.joint_stiffness,
                &mut data.workspace,
            )?;
        }
    }
    shape(model, data, chosen, q, qdot, q_d)?;
    law(model, data, poses, q, qdot, q_d)?;
    data.shaping.tau_prev.copy_from(&data.command.tau);
    Ok(&data.command)
}

/// From the solve's `K_j` to the stiffness eq. (32) applies ([`crate::RobotOptions`]): the
/// goal (the solve's `K_j` in contact, the free arm's when the contact is lost), the
/// torque-rate band of this tick, and the transition with the tank.
fn shape(
    model: &ControlModel,
    data: &mut ControlData,
    chosen: usize,
    q: &[f64],
    qdot: &[f64],
    q_d: &[f64],
) -> Result<()> {
    let s = &mut data.shaping;
    let command = &mut data.command;
    if s.in_contact {
        s.goal.copy_from(&command.joint_stiffness);
    } else {
        solver::free_arm_stiffness_with(
            model.problem(chosen),
            &arms(&data.arms),
            &command.joint_stiffness,
            model.robot().free_arm_floor,
            &mut s.goal,
            &mut data.workspace,
        )?;
    }
    rate_band(model, s);
    let moved = transition(model, s, q, qdot, q_d);
    command.target_stiffness.copy_from(&s.goal);
    command.joint_stiffness.copy_from(&s.applied);
    command.held_back = moved.held_back;
    command.tank = model.robot().tank.map(|_| s.tank);
    command.in_contact = s.in_contact;
    Ok(())
}

/// The re-solve of a tick without the torque: forward kinematics (unless `poses` are
/// given), the obstacle points, the virtual arms and `K_j` (what [`step`] does before its boundedness test and eq. (32)).
/// Returns the number of obstacle points chosen; `K_j`, its rank and realizability are in
/// [`ControlData::command`]. Allocates nothing.
fn resolve(
    model: &ControlModel,
    data: &mut ControlData,
    at: Option<(&Poses, Option<&geometry::Distances>)>,
    q: &[f64],
) -> Result<usize> {
    check("q", q, model.dof())?;
    let chosen = match at {
        Some((p, given)) => prepare_at(model, Tick::of(data).1, p, given)?,
        None => prepare(model, data, q)?,
    };
    let fit = solver::joint_stiffness_with(
        model.problem(chosen),
        &arms(&data.arms),
        model.method(),
        &mut data.workspace,
    )?;
    let command = &mut data.command;
    command.joint_stiffness.copy_from(fit.joint_stiffness);
    command.rank = fit.rank;
    command.realizable = fit.realizable;
    command.evaluated = false;
    let k_n = match model.robot().self_motion {
        SelfMotion::Off => {
            command.self_motion_directions = 0;
            return Ok(chosen);
        }
        SelfMotion::Default => None,
        SelfMotion::Stiffness(k) => Some(k),
    };
    command.self_motion_directions = solver::self_motion_stiffness_with(
        model.problem(chosen),
        &arms(&data.arms),
        &mut command.joint_stiffness,
        k_n,
        &mut data.workspace,
    )?;
    Ok(chosen)
}

/// `K_j` at `q` alone (no boundedness test, no torque): for a loop that applies eq. (32)
/// itself at another rate ([`apply`]), and the benchmarks' "K_j alone".
///
/// # Errors
/// As [`step`].
pub fn joint_stiffness<'d>(
    model: &ControlModel,
    data: &'d mut ControlData,
    q: &[f64],
) -> Result<&'d nalgebra::DMatrix<f64>> {
    resolve(model, data, None, q)?;
    Ok(&data.command.joint_stiffness)
}

/// Eq. (32) with the gains of the last [`step`] held (no selection, no re-solve):
/// `tau = -K_j (q - q_d) - B_j qdot (+ g(q))`. For a torque loop faster than the re-solve,
/// and for the intermediate stages of an integrator. Before any step `K_j` is zero.
///
/// # Errors
/// As [`step`]'s input checks; the gravity torque's errors.
pub fn apply<'d>(
    model: &ControlModel,
    data: &'d mut ControlData,
    q: &[f64],
    qdot: &[f64],
    q_d: &[f64],
) -> Result<&'d Command> {
    let m = model.dof();
    check("q", q, m)?;
    check("qdot", qdot, m)?;
    check("q_d", q_d, m)?;
    law(model, data, None, q, qdot, q_d)?;
    Ok(&data.command)
}

/// [`apply`] at the configuration of `poses` (from [`kinematics::fk()`] at `q`, on the model's
/// chain): a simulator that has run the forward pass of a stage shares it with the gravity
/// torque. Inputs are not checked again.
pub(crate) fn apply_at(
    model: &ControlModel,
    data: &mut ControlData,
    poses: &Poses,
    q: &[f64],
    qdot: &[f64],
    q_d: &[f64],
) -> Result<()> {
    law(model, data, Some(poses), q, qdot, q_d)
}

/// The one implementation of eq. (32): `tau = -K_j (q - q_d) - B_j qdot`, plus `g(q)` when
/// the model compensates gravity, into `data.command.tau`.
fn law(
    model: &ControlModel,
    data: &mut ControlData,
    poses: Option<&Poses>,
    q: &[f64],
    qdot: &[f64],
    q_d: &[f64],
) -> Result<()> {
    let m = model.dof();
    let command = &mut data.command;
    // The gains are the stiffness applied at the last step (the shaping's `K_a`), not
    // whatever a query since (`joint_stiffness`, `solve`) left in the command.
    command.joint_stiffness.copy_from(&data.shaping.applied);
    let (k, b) = (
        command.joint_stiffness.as_slice(),
        model.damping().as_slice(),
    );
    let tau = command.tau.as_mut_slice();
    tau.fill(0.0);
    // Column-major: column j of K_j times (q_j - q_d,j), column j of B_j times qdot_j.
    for j in 0..m {
        let (dq, v) = (q[j] - q_d[j], qdot[j]);
        for (t, (kij, bij)) in tau
            .iter_mut()
            .zip(k[j * m..(j + 1) * m].iter().zip(&b[j * m..(j + 1) * m]))
        {
            *t -= kij * dq + bij * v;
        }
    }
    if let (Some((g, dynamics_model)), Some(dynamics_data)) =
        (&model.gravity, data.dynamics.as_mut())
    {
        let g_q = match poses {
            Some(p) => dynamics::gravity_torque_at(dynamics_model, dynamics_data, p, g)?,
            None => dynamics::gravity_torque(dynamics_model, dynamics_data, q, g)?,
        };
        for (t, gi) in tau.iter_mut().zip(g_q.iter()) {
            *t += gi;
        }
    }
    limit(
        model,
        &data.shaping,
        q,
        tau,
        command.saturation.as_mut_slice(),
        &mut command.near_limit,
    );
    Ok(())
}

/// The whole solution at `q` (the `solve --json` report): the selection and virtual arms
/// as a [`step`] makes them, then [`solver::solve_with`] (`C_j`, the model stiffness (25),
/// the residual (26), the closed-chain evaluation). Leaves the chosen points in
/// `data.command()`. Allocates its [`Solution`].
///
/// # Errors
/// As [`step`].
pub fn solve(model: &ControlModel, data: &mut ControlData, q: &[f64]) -> Result<Solution> {
    check("q", q, model.dof())?;
    let chosen = prepare(model, data, q)?;
    let solution = solver::solve_with(
        model.problem(chosen),
        &arms(&data.arms),
        model.method(),
        &mut data.workspace,
    )?;
    let command = &mut data.command;
    command.joint_stiffness.copy_from(&solution.joint_stiffness);
    command.rank = solution.rank;
    command.realizable = solution.realizable;
    command.bounded = solution.evaluation.bounded;
    command.store_evaluation(&solution.evaluation);
    Ok(solution)
}
