//! `Scenario`: a scenario file through the facade (`multipoint::Scenario`): `solve` (the
//! report of `multipoint solve --json`), `simulate` (the closed-chain simulation) and
//! `statics` (its nonlinear equilibrium, the report of `multipoint statics --json`).

use std::path::PathBuf;
use std::sync::Arc;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::controller::Controller;
use crate::convert::{cube_out, json_matrix_out, json_out, method_in, rows_out, vector_out};
use crate::error::{guard, to_py};
use crate::robot::{Chain, Robot, Source};
use crate::simulation::Simulation;

/// Keys of the `solve` report that hold matrices (numpy arrays here, rows in the JSON).
pub const MATRIX_KEYS: [&str; 5] = [
    "joint_stiffness",
    "joint_compliance",
    "target_stiffness",
    "model_stiffness",
    "true_compliance",
];

/// A scenario file (TOML; DESIGN.md's schema): the robot, the chain and its
/// configuration, the points and their target compliances, the object, the obstacles,
/// the method and the simulation settings, loaded and checked.
///
/// Immutable. Pickles by its TOML text and path (the files it names, the URDF and any
/// meshes, are read again where it is unpickled).
#[pyclass(frozen, module = "multipoint")]
#[derive(Debug)]
pub struct Scenario {
    pub(crate) inner: Arc<multipoint::Scenario>,
    text: String,
    robot: Arc<Source>,
}

impl Scenario {
    fn new(text: String, path: PathBuf) -> PyResult<Self> {
        let inner = multipoint::Scenario::from_toml(&text, &path).map_err(to_py)?;
        let (urdf, mut options) = inner.robot_source();
        // The facade read this file a moment ago; its text is kept for pickling.
        let urdf_text = std::fs::read_to_string(&urdf).map_err(|source| {
            to_py(multipoint::kinematics::Error::Io {
                path: urdf.clone(),
                source,
            })
        })?;
        options.base_dir = urdf.parent().map(std::path::Path::to_owned);
        let robot = Arc::new(Source {
            robot: inner.robot.clone(),
            text: urdf_text,
            source: inner.robot.source.clone(),
            options,
        });
        Ok(Scenario {
            inner: Arc::new(inner),
            text,
            robot,
        })
    }

    /// The robot of the scenario with its URDF text.
    pub fn source(&self) -> &Arc<Source> {
        &self.robot
    }

    /// The scenario's TOML text.
    pub(crate) fn toml_text(&self) -> &str {
        &self.text
    }

    /// What `_unpickle_scenario` takes back.
    pub(crate) fn state(&self) -> (String, PathBuf) {
        (self.text.clone(), self.inner.path.clone())
    }

    /// Rebuilds a scenario from [`Scenario::state`].
    pub(crate) fn from_state(text: String, path: PathBuf) -> PyResult<Self> {
        Scenario::new(text, path)
    }
}

#[pymethods]
impl Scenario {
    /// Loads a scenario file (paths in it are relative to it).
    ///
    /// Raises `multipoint.Error` naming the file and the key, line or element at fault.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        guard(|| {
            let text = std::fs::read_to_string(&path).map_err(|source| {
                to_py(multipoint::Error::Io {
                    path: path.clone(),
                    source,
                })
            })?;
            Scenario::new(text, path)
        })
    }

    /// Parses scenario text as if it were the file at `path` (paths in it resolve
    /// relative to `path`'s directory).
    #[staticmethod]
    fn from_toml(text: String, path: PathBuf) -> PyResult<Self> {
        guard(|| Scenario::new(text, path))
    }

    /// The scenario file's absolute path.
    #[getter]
    fn path(&self) -> PathBuf {
        self.inner.path.clone()
    }

    /// The scenario's TOML text.
    #[getter]
    fn text(&self) -> &str {
        &self.text
    }

    /// The configuration `q` of the chain [rad or m].
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.inner.q)
    }

    /// The file's method (`[solver] method`, default `paper`).
    #[getter]
    fn method(&self) -> &'static str {
        self.inner.method().name()
    }

    /// `"planar"` or `"spatial"`.
    #[getter]
    fn space(&self) -> &'static str {
        self.inner.space().name()
    }

    /// Number of joints m.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.chain.nq()
    }

    /// The chain's joint names, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner
            .chain
            .joint_names()
            .into_iter()
            .map(str::to_owned)
            .collect()
    }

    /// The explicit points' names, then `contact` (points chosen near obstacles come
    /// between them in a solve: see its `points`).
    #[getter]
    fn points(&self) -> Vec<String> {
        let model = &self.inner.model;
        model
            .points()
            .iter()
            .chain(std::iter::once(model.contact()))
            .map(|p| p.name.clone())
            .collect()
    }

    /// The obstacles' names.
    #[getter]
    fn obstacles(&self) -> Vec<String> {
        self.inner.scene.as_ref().map_or_else(Vec::new, |s| {
            (0..s.obstacle_count())
                .map(|i| s.obstacle_name(i).to_owned())
                .collect()
        })
    }

    /// Load warnings (URDF, geometry, points beyond the tip).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }

    /// The robot.
    #[getter]
    fn robot(&self) -> Robot {
        Robot {
            inner: self.robot.clone(),
        }
    }

    /// A new `Chain` (own scratch) of the scenario's chain, joints off it locked as the
    /// file's `[state]` says.
    #[getter]
    fn chain(&self) -> Chain {
        Chain::from_chain(
            self.robot.clone(),
            self.inner.file.robot.base.clone(),
            self.inner.file.robot.tip.clone(),
            Arc::clone(&self.inner.chain),
        )
    }

    /// Solves the joint stiffness at the scenario's configuration with `method` (default:
    /// the file's): a dict with the keys of `multipoint solve --json` (`method`, `dof`,
    /// `task_dim`, `points`, `rows`, `joint_stiffness`, `joint_compliance`,
    /// `target_stiffness`, `model_stiffness`, `residual`, `rank`, `realizable`,
    /// `true_compliance`, `bounded`, `stable`, `compliance_error`, `free_arm_stable`,
    /// `chosen_points`, `warnings`), matrices as 2-D numpy arrays, `None` for JSON's null.
    #[pyo3(signature = (method = None))]
    fn solve<'py>(&self, py: Python<'py>, method: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let method = method_in(method)?;
            let inner = &self.inner;
            let report = py.detach(|| inner.solve(method)).map_err(to_py)?;
            let value = serde_json::to_value(&report).map_err(to_py)?;
            let out = PyDict::new(py);
            for (k, v) in value.as_object().expect("a report serializes to an object") {
                let item = if MATRIX_KEYS.contains(&k.as_str()) {
                    json_matrix_out(py, v)?
                } else {
                    json_out(py, v)?
                };
                out.set_item(k, item)?;
            }
            Ok(out)
        })
    }

    /// Simulates the closed chain (the controller of eq. 32 re-solving `K_j` every step,
    /// the object spring at the contact, the file's forces scaled by `scale`) with
    /// `method` (default: the file's). Returns the keys `method`, `joint_names`, `points`
    /// (contact last), `time` (N), `q` and `v` (N x m), `displacement` (N x points x l, in
    /// each point's frame), `contact_force` (N x l, `None` without an object), `summary`
    /// (the `summary.json` of `multipoint simulate`), `statics` (`C_true f` over the
    /// targeted rows, `None` when unbounded), `forces` (name, value, start), `clearance`
    /// (distances to the obstacles over the run, `None` without obstacles), in a
    /// [`Simulation`]: a mapping of those keys with `replay_html(path)` (the run's 3D
    /// page), shown inline in Jupyter. Releases the GIL while it runs.
    #[pyo3(signature = (method = None, scale = 1.0))]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        method: Option<&str>,
        scale: f64,
    ) -> PyResult<Bound<'py, Simulation>> {
        guard(|| {
            let method = method_in(method)?;
            let inner = &self.inner;
            let outcome = py
                .detach(|| inner.simulate_scaled(method, scale, |_| {}))
                .map_err(to_py)?;
            let trace = &outcome.trace;
            let (n, m, l) = (trace.len(), inner.chain.nq(), inner.space().dim());
            let points = trace.point_names.len();
            let flat = |rows: &[nalgebra::DVector<f64>]| -> Vec<f64> {
                rows.iter().flat_map(|r| r.iter().copied()).collect()
            };
            let out = PyDict::new(py);
            out.set_item("method", outcome.method.name())?;
            out.set_item("joint_names", &trace.joint_names)?;
            out.set_item("points", &trace.point_names)?;
            out.set_item("time", vector_out(py, &trace.time))?;
            out.set_item("q", rows_out(py, n, m, flat(&trace.q)))?;
            out.set_item("v", rows_out(py, n, m, flat(&trace.v)))?;
            let displacement: Vec<f64> = trace
                .displacement
                .iter()
                .flat_map(|sample| sample.iter().flat_map(|d| d.iter().copied()))
                .collect();
            out.set_item("displacement", cube_out(py, (n, points, l), displacement))?;
            if trace.contact_force.is_empty() {
                out.set_item("contact_force", py.None())?;
            } else {
                out.set_item(
                    "contact_force",
                    rows_out(py, n, l, flat(&trace.contact_force)),
                )?;
            }
            let summary = serde_json::to_value(&outcome.summary).map_err(to_py)?;
            out.set_item("summary", json_out(py, &summary)?)?;
            match outcome.statics() {
                Some(s) => out.set_item("statics", vector_out(py, s.as_slice()))?,
                None => out.set_item("statics", py.None())?,
            }
            out.set_item("forces", outcome.forces.clone())?;
            match &outcome.clearance {
                None => out.set_item("clearance", py.None())?,
                Some(c) => {
                    let d = PyDict::new(py);
                    let k = c.obstacles.len();
                    d.set_item("obstacles", &c.obstacles)?;
                    d.set_item(
                        "per_obstacle",
                        rows_out(py, c.per_obstacle.len(), k, c.per_obstacle.concat()),
                    )?;
                    d.set_item("min_point", vector_out(py, &c.min_point))?;
                    d.set_item("approach", vector_out(py, &c.approach))?;
                    d.set_item("collided", c.collided)?;
                    out.set_item("clearance", d)?;
                }
            }
            Bound::new(
                py,
                Simulation {
                    scenario: self.inner.clone(),
                    outcome,
                    values: out.unbind(),
                },
            )
        })
    }

    /// The closed chain's nonlinear static equilibrium (`multipoint statics`) with
    /// `method` (default: the file's), the file's forces scaled by `scale`, and the
    /// contact with the obstacles on or off (`contact`; default: the file's, on): a dict
    /// with the keys of `multipoint statics --json` (`method`, `gains`, `joints`, `points`
    /// (each with its `displacement` and `linear` statics in its frame), `converged`,
    /// `failure`, `note`, `q`, `iterations`, `evaluations`, `residual`,
    /// `residual_tolerance`, `conservative`, `stable`, `min_stiffness`, `singular`,
    /// `negative`, `search`, `equilibria`, `unique`, `uniqueness`, `without_stiffness`,
    /// `contact`, `scale`, `seconds`), `None` for JSON's null. Not finding an equilibrium
    /// is no exception: `converged` is false and `failure` says why. Releases the GIL.
    #[pyo3(signature = (method = None, scale = 1.0, contact = None))]
    fn statics<'py>(
        &self,
        py: Python<'py>,
        method: Option<&str>,
        scale: f64,
        contact: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            let method = method_in(method)?;
            if !scale.is_finite() {
                return Err(crate::error::Error::new_err(format!(
                    "scale must be finite, got {scale}"
                )));
            }
            let inner = &self.inner;
            let report = py
                .detach(|| inner.statics(method, scale, contact))
                .map_err(to_py)?;
            json_out(py, &serde_json::to_value(&report).map_err(to_py)?)
        })
    }

    /// A `Controller` of this scenario with `method` (default: the file's), holding the
    /// joints at the scenario's `q` unless `q_d` says otherwise.
    #[pyo3(signature = (method = None, q_d = None))]
    fn controller(
        slf: &Bound<'_, Self>,
        method: Option<&str>,
        q_d: Option<Vec<f64>>,
    ) -> PyResult<Controller> {
        guard(|| Controller::of_scenario(slf.get(), method, q_d))
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let f = py.import("multipoint")?.getattr("_unpickle_scenario")?;
        Ok((f, self.state().into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(path={:?}, method={:?}, dof={})",
            self.inner.path.display().to_string(),
            self.inner.method().name(),
            self.inner.chain.nq()
        )
    }
}

/// Rebuilds a pickled `Scenario`.
#[pyfunction]
pub fn _unpickle_scenario(text: String, path: PathBuf) -> PyResult<Scenario> {
    guard(|| Scenario::from_state(text, path))
}
