//! `Controller` over `control::ControlModel` / `control::ControlData`, and the `Command`
//! a tick returns. The model is built from a scenario, or from the arguments by the same
//! code (`crate::arguments`: the scenario's sections); a tick is `control::step`.

use std::borrow::Cow;
use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::{DMatrix, Isometry3, Translation3, UnitQuaternion};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use multipoint::control::{self, ControlData, ControlModel, SelectedPoint};
use multipoint::solver::Evaluation;

use crate::convert::{
    Floats, array3, matrix_out, method_in, rotation_in, rotation_out, vector_in, vector_out,
    vector3,
};
use crate::error::{guard, to_py};
use crate::robot::{Chain, Source};
use crate::scenario::Scenario;

/// An obstacle pose as Python sees it: position and rotation matrix.
type PosePair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// A pickled controller's state beyond its origin: `q_d`, the evaluation switch, and each
/// obstacle's name, position and rotation rows.
type Runtime = (
    Option<Vec<f64>>,
    bool,
    Vec<(String, Vec<f64>, Vec<Vec<f64>>)>,
);

/// Names a command reports, looked up once per controller.
#[derive(Debug)]
struct Names {
    /// `near_<obstacle>` per obstacle.
    points: Vec<String>,
    /// The obstacles.
    obstacles: Vec<String>,
    /// Every robot link, by `LinkId`.
    links: Vec<String>,
}

impl Names {
    fn of(model: &ControlModel, robot: &Source) -> Self {
        let (points, obstacles) = match model.obstacles() {
            None => (Vec::new(), Vec::new()),
            Some(o) => (
                o.names.clone(),
                (0..o.scene.obstacle_count())
                    .map(|i| o.scene.obstacle_name(i).to_owned())
                    .collect(),
            ),
        };
        Names {
            points,
            obstacles,
            links: robot.robot.links.iter().map(|l| l.name.clone()).collect(),
        }
    }
}

/// What a controller was built from: how it pickles.
#[derive(Debug)]
enum Origin {
    /// A scenario file's text and path, and the method asked for.
    Scenario {
        text: String,
        path: PathBuf,
        method: Option<String>,
    },
    /// The chain's state and a deep copy of the keyword arguments.
    Arguments {
        chain: Py<PyTuple>,
        kwargs: Py<PyDict>,
    },
}

/// The multi-point compliance controller of eq. (32),
/// `tau = -K_j (q - q_d) - B_j qdot (+ g(q))`, with `K_j` re-solved at every `step` from
/// the current configuration (forward kinematics, distances to the obstacles and the
/// points they choose, the virtual arms, the method's solve): `control::ControlModel`
/// (validated once) and its `control::ControlData` (sized once; a tick allocates nothing
/// in Rust).
///
/// Build it from a scenario (`Controller.from_scenario`, `Scenario.controller`) or from
/// arguments:
///
/// ```text
/// Controller(chain, "spatial",
///            contact={"offset": [0, 0, 0], "rpy": [0, 0, 0], "compliance": [...6...]},
///            points=[{"name": "elbow", "link": "iiwa_link_4", "rpy": [0, 0, 1.5708],
///                     "compliance": [0.0005], "rows": [0]}],
///            object_compliance=[...6...],
///            obstacles=[{"name": "post", "sphere": 0.05, "xyz": [0.237, 0.17, 0.71]}],
///            policy={"within": 0.1, "compliance": [0.0005], "rows": [0]},
///            method="paper", damping=2.0, gravity=None, q_d=q0)
/// ```
///
/// The keys are the scenario file's (`offset`, `rpy` or a 3 x 3 `rotation`,
/// `compliance` as a number, a diagonal or a matrix, `rows`, `weight`; obstacles `box`,
/// `sphere`, `cylinder`, `capsule` or `mesh` with `scale`, at `xyz`, `rpy`; the policy's
/// `within`, `margin`). Errors name the argument and key at fault.
///
/// One controller serves one loop (its data is mutable). It pickles by what it was built
/// from (the scenario's text, or the chain's URDF text and the arguments), `q_d`, the
/// evaluation switch and the obstacles' current poses; the selection history is not kept,
/// so the first tick after unpickling chooses points without hysteresis.
#[pyclass(module = "multipoint")]
#[derive(Debug)]
pub struct Controller {
    model: ControlModel,
    data: ControlData,
    q_d: Option<Vec<f64>>,
    robot: Arc<Source>,
    origin: Origin,
    names: Arc<Names>,
    /// Whether `data` evaluates every tick (`ControlData::set_evaluation`).
    evaluate_flag: bool,
}

/// A deep copy (pickling must not see later changes to the caller's lists and arrays).
fn deep_copy<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    obj.py().import("copy")?.getattr("deepcopy")?.call1((obj,))
}

impl Controller {
    fn new(
        model: ControlModel,
        robot: Arc<Source>,
        q_d: Option<Vec<f64>>,
        origin: Origin,
    ) -> PyResult<Self> {
        if let Some(q_d) = &q_d {
            check_desired(q_d, model.dof())?;
        }
        let data = ControlData::new(&model);
        let names = Arc::new(Names::of(&model, &robot));
        Ok(Controller {
            model,
            data,
            q_d,
            robot,
            origin,
            names,
            evaluate_flag: false,
        })
    }

    /// A controller of `scenario` with `method` (default: the file's), holding `q_d`
    /// (default: the scenario's `q`).
    pub fn of_scenario(
        scenario: &Scenario,
        method: Option<&str>,
        q_d: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let model = scenario.inner.model_for(method_in(method)?);
        let (text, path) = scenario.state();
        Controller::new(
            model,
            scenario.source().clone(),
            Some(q_d.unwrap_or_else(|| scenario.inner.q.clone())),
            Origin::Scenario {
                text,
                path,
                method: method.map(str::to_owned),
            },
        )
    }

    fn obstacle_index(&self, name: &str) -> PyResult<usize> {
        self.model
            .obstacles()
            .and_then(|o| o.scene.obstacle_index(name))
            .ok_or_else(|| {
                to_py(control::Error::UnknownObstacle {
                    name: name.to_owned(),
                })
            })
    }
}

/// The desired positions of a tick: the argument, else the controller's own.
fn desired<'a>(arg: &'a Option<Floats>, own: &'a Option<Vec<f64>>) -> PyResult<Cow<'a, [f64]>> {
    match (arg, own) {
        (Some(v), _) => Ok(Cow::Borrowed(v)),
        (None, Some(q)) => Ok(Cow::Borrowed(q)),
        (None, None) => Err(PyValueError::new_err(
            "q_d is needed: this controller was built without desired positions",
        )),
    }
}

/// Checks a controller's own `q_d` as `control::Controller::new` does.
fn check_desired(q_d: &[f64], m: usize) -> PyResult<()> {
    multipoint::numeric::check_vector("q_d", q_d, m).map_err(|e| to_py(control::Error::from(e)))
}

#[pymethods]
impl Controller {
    /// A controller of `chain` in `space` (`"planar"` or `"spatial"`) from arguments (see
    /// the class documentation); `q_d` [rad or m] is the default desired configuration of
    /// `step`.
    #[new]
    #[pyo3(signature = (chain, space, contact, *, points = None, object_compliance = None,
        obstacles = None, policy = None, method = None, damping = None, gravity = None,
        q_d = None, rank_tolerance = None, null_space_stiffness = None, command = None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the keyword arguments of the Python constructor"
    )]
    fn py_new<'py>(
        py: Python<'py>,
        chain: PyRef<'py, Chain>,
        space: &str,
        contact: &Bound<'py, PyAny>,
        points: Option<&Bound<'py, PyAny>>,
        object_compliance: Option<&Bound<'py, PyAny>>,
        obstacles: Option<&Bound<'py, PyAny>>,
        policy: Option<&Bound<'py, PyAny>>,
        method: Option<&str>,
        damping: Option<&Bound<'py, PyAny>>,
        gravity: Option<&Bound<'py, PyAny>>,
        q_d: Option<Floats>,
        rank_tolerance: Option<f64>,
        null_space_stiffness: Option<f64>,
        command: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        guard(|| {
            let kwargs = PyDict::new(py);
            kwargs.set_item("space", space)?;
            kwargs.set_item("contact", deep_copy(contact)?)?;
            for (key, value) in [
                ("points", points),
                ("object_compliance", object_compliance),
                ("obstacles", obstacles),
                ("policy", policy),
                ("damping", damping),
                ("gravity", gravity),
                ("command", command),
            ] {
                if let Some(v) = value {
                    kwargs.set_item(key, deep_copy(v)?)?;
                }
            }
            if let Some(m) = method {
                kwargs.set_item("method", m)?;
            }
            if let Some(t) = rank_tolerance {
                kwargs.set_item("rank_tolerance", t)?;
            }
            if let Some(k) = null_space_stiffness {
                kwargs.set_item("null_space_stiffness", k)?;
            }
            let model = crate::arguments::model(&chain, &kwargs)?;
            let q_d = q_d.map(Floats::into_vec);
            Controller::new(
                model,
                chain.source().clone(),
                q_d,
                Origin::Arguments {
                    chain: chain.state(py)?.unbind(),
                    kwargs: kwargs.unbind(),
                },
            )
        })
    }

    /// A controller of a scenario (`Scenario.controller` does the same).
    #[staticmethod]
    #[pyo3(signature = (scenario, method = None, q_d = None))]
    fn from_scenario(
        scenario: &Bound<'_, Scenario>,
        method: Option<&str>,
        q_d: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        guard(|| Controller::of_scenario(scenario.get(), method, q_d))
    }

    /// One control tick (`control::step`) at joint positions `q` [rad or m], velocities
    /// `qdot` and desired positions `q_d` (default: the controller's): forward
    /// kinematics, the obstacles' distances and chosen points (with hysteresis against
    /// the last tick), the virtual arms, `K_j` by the method, and
    /// `tau = -K_j (q - q_d) - B_j qdot (+ g(q))`, eq. (32). Returns the `Command`.
    #[pyo3(signature = (q, qdot, q_d = None))]
    fn step(&mut self, q: Floats, qdot: Floats, q_d: Option<Floats>) -> PyResult<Command> {
        guard(|| {
            let desired = desired(&q_d, &self.q_d)?;
            let command =
                control::step(&self.model, &mut self.data, &q, &qdot, &desired).map_err(to_py)?;
            Ok(Command::of(command, &self.names))
        })
    }

    /// Eq. (32) with the gains of the last `step` held (no selection, no re-solve;
    /// `control::apply`): the torques [N m or N], for a torque loop faster than the
    /// re-solve. Before any step `K_j` is zero.
    #[pyo3(signature = (q, qdot, q_d = None))]
    fn apply<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats,
        qdot: Floats,
        q_d: Option<Floats>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let desired = desired(&q_d, &self.q_d)?;
            let command =
                control::apply(&self.model, &mut self.data, &q, &qdot, &desired).map_err(to_py)?;
            Ok(vector_out(py, command.tau().as_slice()))
        })
    }

    /// `K_j` at `q` alone (`control::joint_stiffness`: no torque, no boundedness test).
    fn joint_stiffness<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let k = control::joint_stiffness(&self.model, &mut self.data, &q).map_err(to_py)?;
            Ok(matrix_out(py, k))
        })
    }

    /// Moves obstacle `name` to `position` [m] with `rotation` (3 x 3, relative to the
    /// base; default: its current rotation), for the next ticks: perception updates
    /// obstacles between ticks.
    #[pyo3(signature = (name, position, rotation = None))]
    fn set_obstacle_pose(
        &mut self,
        name: &str,
        position: &Bound<'_, PyAny>,
        rotation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        guard(|| {
            let index = self.obstacle_index(name)?;
            let translation = vector3(&vector_in(position, "position")?, "position")?;
            let rotation = match rotation {
                Some(r) => UnitQuaternion::from_rotation_matrix(&rotation_in(r, "rotation")?),
                None => self.current_pose(index).rotation,
            };
            let pose = Isometry3::from_parts(Translation3::from(translation), rotation);
            self.data.set_obstacle_pose(name, &pose).map_err(to_py)
        })
    }

    /// Tells the next ticks whether the contact is made (`[command] contact_detection =
    /// "given"`, the default): when lost, the stiffness moves to the free arm's.
    fn set_contact(&mut self, in_contact: bool) {
        self.data.set_contact(in_contact);
    }

    /// The measured contact force \[N\] for `contact_detection = "wrench"` (its norm is
    /// compared with `contact_make` / `contact_lose`).
    fn set_measured_force(&mut self, force: Floats) -> PyResult<()> {
        guard(|| self.data.set_measured_force(&force).map_err(to_py))
    }

    /// The period of the next ticks \[s\] (default `[command] period`, 1 ms).
    fn set_period(&mut self, dt: f64) -> PyResult<()> {
        guard(|| self.data.set_period(dt).map_err(to_py))
    }

    /// Starts again: the next tick ramps from gravity compensation and refills the tank.
    fn restart(&mut self) {
        self.data.restart();
    }

    /// The pose the next tick uses for obstacle `name`: `(position, rotation)`.
    fn obstacle_pose<'py>(&self, py: Python<'py>, name: &str) -> PyResult<PosePair<'py>> {
        guard(|| {
            let pose = self.current_pose(self.obstacle_index(name)?);
            Ok((
                vector_out(py, pose.translation.vector.as_slice()),
                rotation_out(py, &pose.rotation.to_rotation_matrix()),
            ))
        })
    }

    /// Measurement helper of `crates/python/bench/overhead.py`: the mean time \[s\] of
    /// `n` ticks (`control::step`) run in Rust with no Python in between, cycling over the
    /// rows of `qs` and `qdots` (states x m) toward `q_d`. What a Python `step` costs
    /// beyond this is overhead.
    fn _native_step_time(
        &mut self,
        qs: numpy::PyReadonlyArray2<'_, f64>,
        qdots: numpy::PyReadonlyArray2<'_, f64>,
        q_d: Floats,
        n: usize,
    ) -> PyResult<f64> {
        guard(|| {
            let rows = |a: &numpy::PyReadonlyArray2<'_, f64>| -> Vec<Vec<f64>> {
                a.as_array().outer_iter().map(|r| r.to_vec()).collect()
            };
            let (qs, qdots, q_d) = (rows(&qs), rows(&qdots), q_d.into_vec());
            if qs.is_empty() || qs.len() != qdots.len() {
                return Err(PyValueError::new_err(
                    "qs and qdots need the same number of rows, at least one",
                ));
            }
            let start = std::time::Instant::now();
            for i in 0..n {
                let k = i % qs.len();
                let command = control::step(&self.model, &mut self.data, &qs[k], &qdots[k], &q_d)
                    .map_err(to_py)?;
                std::hint::black_box(command);
            }
            Ok(start.elapsed().as_secs_f64() / n.max(1) as f64)
        })
    }

    /// Forgets the selection history: the next tick chooses points without hysteresis.
    fn reset_selection(&mut self) {
        self.data.reset_selection();
    }

    /// Whether each `step` also evaluates the closed chain (`Command.evaluation`: `C_true`,
    /// stability); off by default, a 1 kHz loop need not pay for it.
    #[getter]
    fn get_evaluate(&self) -> bool {
        self.data_evaluates()
    }

    /// Switches the per-step evaluation on or off.
    #[setter]
    fn set_evaluate(&mut self, on: bool) {
        self.data.set_evaluation(on);
        self.evaluate_flag = on;
    }

    /// The default desired positions of `step` [rad or m] (`None`: each call gives them).
    #[getter]
    fn get_q_d<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.q_d.as_ref().map(|q| vector_out(py, q))
    }

    /// Sets the default desired positions.
    #[setter]
    fn set_q_d(&mut self, q_d: Option<Floats>) -> PyResult<()> {
        let q_d = q_d.map(Floats::into_vec);
        if let Some(q) = &q_d {
            check_desired(q, self.model.dof())?;
        }
        self.q_d = q_d;
        Ok(())
    }

    /// Number of joints m.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// `"planar"` or `"spatial"`.
    #[getter]
    fn space(&self) -> &'static str {
        self.model.space().name()
    }

    /// The method's name.
    #[getter]
    fn method(&self) -> &'static str {
        self.model.method().name()
    }

    /// The explicit points' names, then `contact`.
    #[getter]
    fn points(&self) -> Vec<String> {
        self.model
            .points()
            .iter()
            .chain(std::iter::once(self.model.contact()))
            .map(|p| p.name.clone())
            .collect()
    }

    /// The obstacles' names.
    #[getter]
    fn obstacles(&self) -> Vec<String> {
        self.names.obstacles.clone()
    }

    /// The joint damping `B_j` (m x m) [N m s/rad or N s/m].
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_out(py, self.model.damping())
    }

    /// A new `Chain` of the controller's chain.
    #[getter]
    fn chain(&self) -> Chain {
        // The model's chain knows its base, tip and locked joints, whichever way the
        // controller was made (a scenario's `[state]` locks joints too).
        let c = self.model.chain();
        Chain::from_chain(
            self.robot.clone(),
            c.link_name(c.base()).to_owned(),
            c.link_name(c.tip()).to_owned(),
            c.clone(),
        )
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let f = py.import("multipoint")?.getattr("_unpickle_controller")?;
        let origin = match &self.origin {
            Origin::Scenario { text, path, method } => ("scenario", (text, path, method.clone()))
                .into_pyobject(py)?
                .into_any(),
            Origin::Arguments { chain, kwargs } => ("arguments", (chain.bind(py), kwargs.bind(py)))
                .into_pyobject(py)?
                .into_any(),
        };
        let poses = PyList::empty(py);
        for (i, name) in self.names.obstacles.iter().enumerate() {
            let pose = self.current_pose(i);
            let r = pose.rotation.to_rotation_matrix();
            let rows: Vec<Vec<f64>> = (0..3)
                .map(|i| (0..3).map(|j| r[(i, j)]).collect())
                .collect();
            poses.append((name, array3(&pose.translation.vector).to_vec(), rows))?;
        }
        let runtime = (self.q_d.clone(), self.data_evaluates(), poses);
        Ok((f, (origin, runtime).into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller(method={:?}, space={:?}, dof={}, points={:?}, obstacles={:?})",
            self.model.method().name(),
            self.model.space().name(),
            self.model.dof(),
            self.points(),
            self.names.obstacles
        )
    }
}

impl Controller {
    /// `pose_base_obstacle` of obstacle `index` as the next tick uses it.
    fn current_pose(&self, index: usize) -> Isometry3<f64> {
        *self
            .data
            .distances()
            .expect("a model with obstacles has distances")
            .obstacle_pose(index)
    }

    fn data_evaluates(&self) -> bool {
        self.evaluate_flag
    }
}

/// Rebuilds a pickled `Controller`.
#[pyfunction]
pub fn _unpickle_controller(
    origin: &Bound<'_, PyTuple>,
    runtime: &Bound<'_, PyTuple>,
) -> PyResult<Controller> {
    guard(|| {
        let kind: String = origin.get_item(0)?.extract()?;
        let payload = origin.get_item(1)?;
        let mut controller = match kind.as_str() {
            "scenario" => {
                let (text, path, method): (String, PathBuf, Option<String>) = payload.extract()?;
                let scenario = Scenario::from_state(text, path)?;
                Controller::of_scenario(&scenario, method.as_deref(), None)?
            }
            "arguments" => {
                let (chain, kwargs): (Bound<'_, PyTuple>, Bound<'_, PyDict>) = payload.extract()?;
                let chain = Chain::from_state(&chain)?;
                let model = crate::arguments::model(&chain, &kwargs)?;
                let py = origin.py();
                Controller::new(
                    model,
                    chain.source().clone(),
                    None,
                    Origin::Arguments {
                        chain: chain.state(py)?.unbind(),
                        kwargs: kwargs.clone().unbind(),
                    },
                )?
            }
            other => {
                return Err(PyValueError::new_err(format!(
                    "unknown controller origin '{other}'"
                )));
            }
        };
        let (q_d, evaluate, poses): Runtime = runtime.extract()?;
        if let Some(q) = &q_d {
            check_desired(q, controller.model.dof())?;
        }
        controller.q_d = q_d;
        controller.data.set_evaluation(evaluate);
        controller.evaluate_flag = evaluate;
        for (name, position, rows) in poses {
            let t = vector3(&position, "position")?;
            let r =
                Python::attach(|py| rotation_in(&rows.into_pyobject(py)?.into_any(), "rotation"))?;
            let pose = Isometry3::from_parts(
                Translation3::from(t),
                UnitQuaternion::from_rotation_matrix(&r),
            );
            controller
                .data
                .set_obstacle_pose(&name, &pose)
                .map_err(to_py)?;
        }
        Ok(controller)
    })
}

/// What a `Controller.step` returns: the torques of eq. (32), the joint stiffness they
/// came from, the points chosen near obstacles, and what the solve says of itself.
/// Arrays are made on each access.
#[pyclass(frozen, module = "multipoint")]
#[derive(Debug)]
pub struct Command {
    tau: Vec<f64>,
    joint_stiffness: DMatrix<f64>,
    chosen: Vec<SelectedPoint>,
    rank: usize,
    realizable: bool,
    bounded: bool,
    evaluation: Option<Evaluation>,
    names: Arc<Names>,
    target_stiffness: DMatrix<f64>,
    tank_level: Option<f64>,
    held_back: bool,
    saturation: Vec<f64>,
    near_position_limit: Vec<bool>,
    in_contact: bool,
    self_motion_directions: usize,
}

impl Command {
    fn of(command: &control::Command, names: &Arc<Names>) -> Self {
        Command {
            tau: command.tau().as_slice().to_vec(),
            joint_stiffness: command.joint_stiffness().clone(),
            chosen: command.chosen_points().to_vec(),
            rank: command.rank(),
            realizable: command.realizable(),
            bounded: command.bounded(),
            evaluation: command.evaluation().cloned(),
            names: names.clone(),
            target_stiffness: command.target_stiffness().clone(),
            tank_level: command.tank_level(),
            held_back: command.held_back(),
            saturation: command.saturation().as_slice().to_vec(),
            near_position_limit: command.near_position_limit().to_vec(),
            in_contact: command.in_contact(),
            self_motion_directions: command.self_motion_directions(),
        }
    }
}

#[pymethods]
impl Command {
    /// `tau = -K_j (q - q_d) - B_j qdot (+ g(q))`, eq. (32) [N m or N], one per joint.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.tau)
    }

    /// `K_j` (m x m) [N m/rad or N/m] that `tau` applies: the solve's, or with the
    /// stiffness transition (on by default) the applied one on its way to
    /// `target_stiffness`.
    #[getter]
    fn joint_stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_out(py, &self.joint_stiffness)
    }

    /// The stiffness the applied one moves toward (m x m): the solve's `K_j` in contact,
    /// the free arm's while the contact is lost.
    #[getter]
    fn target_stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_out(py, &self.target_stiffness)
    }

    /// The energy tank's level \[J\] (`None` without a tank).
    #[getter]
    fn tank_level(&self) -> Option<f64> {
        self.tank_level
    }

    /// Whether the tank held a stiffness change back this tick.
    #[getter]
    fn held_back(&self) -> bool {
        self.held_back
    }

    /// Per joint, what the torque and torque-rate limits took off `tau` [N m or N].
    #[getter]
    fn saturation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.saturation)
    }

    /// Whether some joint saturated.
    #[getter]
    fn saturated(&self) -> bool {
        self.saturation.iter().any(|x| *x != 0.0)
    }

    /// Per joint, whether it is within `position_margin` of a URDF position limit.
    #[getter]
    fn near_position_limit(&self) -> Vec<bool> {
        self.near_position_limit.clone()
    }

    /// The contact state this tick used.
    #[getter]
    fn in_contact(&self) -> bool {
        self.in_contact
    }

    /// The self-motion directions that got the self-motion stiffness.
    #[getter]
    fn self_motion_directions(&self) -> usize {
        self.self_motion_directions
    }

    /// The points chosen near obstacles, in obstacle order: dicts with `name`
    /// (`near_<obstacle>`), `obstacle`, `link`, `point` (in the link's frame) [m],
    /// `distance` (signed: negative is penetration) [m], `normal` (unit, from the link
    /// toward the obstacle, base frame) and `rotation` (the point frame, first axis along
    /// the normal).
    #[getter]
    fn chosen_points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for c in &self.chosen {
            let d = PyDict::new(py);
            d.set_item("name", &self.names.points[c.obstacle])?;
            d.set_item("obstacle", &self.names.obstacles[c.obstacle])?;
            d.set_item("link", &self.names.links[c.link.0])?;
            d.set_item("point", vector_out(py, c.offset.as_slice()))?;
            d.set_item("distance", c.distance)?;
            d.set_item("normal", vector_out(py, c.normal.as_slice()))?;
            d.set_item("rotation", rotation_out(py, &c.rotation))?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The rank of what the method inverts.
    #[getter]
    fn rank(&self) -> usize {
        self.rank
    }

    /// Whether the target is met exactly in the method's model.
    #[getter]
    fn realizable(&self) -> bool {
        self.realizable
    }

    /// Whether the closed chain restrains every point (false: a force at some point moves
    /// it without bound).
    #[getter]
    fn bounded(&self) -> bool {
        self.bounded
    }

    /// The closed-chain evaluation when the controller's `evaluate` is on: a dict with
    /// `closed_chain_stiffness` (`K_theta`), `true_compliance` (`C_true`, `None` when
    /// unbounded), `bounded`, `stable`, `free_arm_stable`, `compliance_error`; else `None`.
    #[getter]
    fn evaluation<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(e) = &self.evaluation else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item(
            "closed_chain_stiffness",
            matrix_out(py, &e.closed_chain_stiffness),
        )?;
        d.set_item(
            "true_compliance",
            e.true_compliance.as_ref().map(|c| matrix_out(py, c)),
        )?;
        d.set_item("bounded", e.bounded)?;
        d.set_item("stable", e.stable)?;
        d.set_item("free_arm_stable", e.free_arm_stable)?;
        d.set_item("compliance_error", e.compliance_error)?;
        Ok(Some(d))
    }

    fn __repr__(&self) -> String {
        format!(
            "Command(tau={:?}, rank={}, realizable={}, bounded={}, chosen_points={})",
            self.tau,
            self.rank,
            self.realizable,
            self.bounded,
            self.chosen.len()
        )
    }
}
