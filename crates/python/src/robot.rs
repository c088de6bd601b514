//! `Robot` (a URDF model, `kinematics::Robot`) and `Chain` (`kinematics::Chain` with its
//! scratch: forward kinematics, Jacobians, and the dynamics crate's RNEA, CRBA, ABA).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{Matrix6xX, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};

use multipoint::dynamics;
use multipoint::kinematics::{
    self, Frame, LinkPoint, LoadOptions, fk, fk_link, frame_jacobian_into,
};

use crate::convert::{Floats, columns_out, frame_in, matrix_out, vector_out};
use crate::error::{guard, to_py};

/// Gravity of the dynamics calls unless one is given \[m/s^2, base frame\]: the CLI's
/// `dynamics --gravity` default, and Pinocchio's.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// A loaded robot with what it was loaded from: its URDF text, the name errors give it
/// and the load options (shared by the robot's chains and controllers, and pickled).
#[derive(Debug)]
pub struct Source {
    /// The model.
    pub robot: kinematics::Robot,
    /// The URDF text.
    pub text: String,
    /// The path or name the text came from.
    pub source: String,
    /// Package paths, environment lookup, the directory relative meshes resolve against.
    pub options: LoadOptions,
}

impl Source {
    /// Parses `text` read from `source`.
    ///
    /// # Errors
    /// The URDF reader's errors, naming `source` and the line.
    pub fn parse(text: String, source: String, options: LoadOptions) -> PyResult<Self> {
        let robot = kinematics::Robot::from_urdf_text(&text, &source, &options).map_err(to_py)?;
        Ok(Source {
            robot,
            text,
            source,
            options,
        })
    }

    /// Reads and parses a URDF file, as `kinematics::Robot::from_urdf_file` does (meshes
    /// relative to the file's directory).
    ///
    /// # Errors
    /// The file cannot be read, or the reader's errors naming it.
    pub fn read(path: &Path, mut options: LoadOptions) -> PyResult<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| {
            to_py(kinematics::Error::Io {
                path: path.to_owned(),
                source,
            })
        })?;
        options.base_dir = Some(
            path.parent()
                .map(Path::to_owned)
                .unwrap_or_else(|| PathBuf::from(".")),
        );
        Source::parse(text, path.display().to_string(), options)
    }

    /// What `_unpickle_robot` takes back.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        (
            &self.text,
            &self.source,
            self.options.package_paths.clone(),
            self.options.use_environment,
            self.options.base_dir.clone(),
        )
            .into_pyobject(py)
    }
}

/// A robot model loaded from URDF: links, joints, inertias, collision shapes, and the
/// warnings of loading (parts dropped as urdfdom drops them).
///
/// Immutable. Pickles by its URDF text and load options (meshes are looked up again
/// where it is unpickled).
#[pyclass(frozen, module = "multipoint")]
#[derive(Debug, Clone)]
pub struct Robot {
    pub(crate) inner: Arc<Source>,
}

#[pymethods]
impl Robot {
    /// Loads a URDF file. `package_paths` are the roots searched for `package://NAME/...`
    /// URIs (then `MULTIPOINT_PACKAGE_PATH` and `ROS_PACKAGE_PATH`); relative mesh paths
    /// resolve against the file's directory.
    ///
    /// Raises `multipoint.Error` naming the file, line and element of what is wrong.
    #[staticmethod]
    #[pyo3(signature = (path, package_paths = None))]
    fn from_urdf(path: PathBuf, package_paths: Option<Vec<PathBuf>>) -> PyResult<Self> {
        guard(|| {
            let options = LoadOptions::with_package_paths(package_paths.unwrap_or_default());
            Ok(Robot {
                inner: Arc::new(Source::read(&path, options)?),
            })
        })
    }

    /// Loads URDF text. Errors and warnings name it `source`; relative mesh paths resolve
    /// against `base_dir`; `package_paths` as in `from_urdf`.
    #[staticmethod]
    #[pyo3(signature = (text, package_paths = None, base_dir = None, source = "<string>".to_owned()))]
    fn from_urdf_string(
        text: String,
        package_paths: Option<Vec<PathBuf>>,
        base_dir: Option<PathBuf>,
        source: String,
    ) -> PyResult<Self> {
        guard(|| {
            let mut options = LoadOptions::with_package_paths(package_paths.unwrap_or_default());
            options.base_dir = base_dir;
            Ok(Robot {
                inner: Arc::new(Source::parse(text, source, options)?),
            })
        })
    }

    /// The URDF robot name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.robot.name
    }

    /// The file (or name) it was loaded from.
    #[getter]
    fn source(&self) -> &str {
        &self.inner.source
    }

    /// The URDF text.
    #[getter]
    fn urdf(&self) -> &str {
        &self.inner.text
    }

    /// The load warnings, each `file:line: element: message`.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner
            .robot
            .warnings
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    /// Link names in file order.
    #[getter]
    fn links(&self) -> Vec<String> {
        self.inner
            .robot
            .links
            .iter()
            .map(|l| l.name.clone())
            .collect()
    }

    /// Joint names in file order (fixed joints included).
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.inner
            .robot
            .joints
            .iter()
            .map(|j| j.name.clone())
            .collect()
    }

    /// The root link's name.
    #[getter]
    fn root(&self) -> &str {
        &self.inner.robot.links[self.inner.robot.root.0].name
    }

    /// Total mass of all links \[kg\].
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.robot.total_mass()
    }

    /// The chain from link `base` to link `tip` (`base` must be an ancestor of `tip`):
    /// its variables are the movable joints on the path, base to tip; joints off the path
    /// are locked at the values in `locked` (joint name → value, 0 for the others).
    #[pyo3(signature = (base, tip, locked = None))]
    fn chain(
        &self,
        base: String,
        tip: String,
        locked: Option<BTreeMap<String, f64>>,
    ) -> PyResult<Chain> {
        guard(|| {
            Chain::new(
                self.inner.clone(),
                base,
                tip,
                locked.unwrap_or_default().into_iter().collect(),
            )
        })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let f = py.import("multipoint")?.getattr("_unpickle_robot")?;
        Ok((f, self.inner.state(py)?))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, source={:?}, links={}, joints={})",
            self.inner.robot.name,
            self.inner.source,
            self.inner.robot.links.len(),
            self.inner.robot.joints.len()
        )
    }
}

/// Rebuilds a pickled `Robot` from its URDF text and load options.
#[pyfunction]
pub fn _unpickle_robot(
    text: String,
    source: String,
    package_paths: Vec<PathBuf>,
    use_environment: bool,
    base_dir: Option<PathBuf>,
) -> PyResult<Robot> {
    guard(|| {
        let options = LoadOptions {
            package_paths,
            use_environment,
            base_dir,
        };
        Ok(Robot {
            inner: Arc::new(Source::parse(text, source, options)?),
        })
    })
}

/// The base of `chain`, then the links it carries, each once (the kinematics crate's list
/// of carried links starts with the base).
fn link_ids(chain: &kinematics::Chain) -> impl Iterator<Item = kinematics::LinkId> + '_ {
    let base = chain.base();
    std::iter::once(base).chain(
        chain
            .carried_links()
            .iter()
            .copied()
            .filter(move |&l| l != base),
    )
}

/// A kinematic chain of a robot, base → tip, with its own scratch: forward kinematics,
/// point Jacobians, and the rigid-body dynamics (RNEA, CRBA, ABA) of its joints.
///
/// Joint vectors have one entry per chain variable (`joint_names`, base to tip) [rad or
/// m]; everything is in the base link's frame; spatial rows are `[linear; angular]`.
/// Methods write into the chain's scratch, so one chain serves one thread at a time
/// (PyO3 raises if two threads use it at once). Pickles by its robot's URDF text, the
/// base, the tip and the locked joints.
#[pyclass(module = "multipoint")]
#[derive(Debug)]
pub struct Chain {
    robot: Arc<Source>,
    base: String,
    tip: String,
    /// Shared with its dynamics model (and a scenario's, for `Scenario.chain`).
    pub(crate) chain: Arc<kinematics::Chain>,
    kinematics: kinematics::Data,
    dynamics_model: dynamics::Model,
    dynamics: dynamics::Data,
    jacobian: Matrix6xX<f64>,
    /// Link name (a Python `str`) → link index, made on first use: a dict lookup uses the
    /// string's cached hash, where `&str` would encode it to UTF-8 on every call.
    link_index: Option<Py<PyDict>>,
    /// The `str` object of the last link looked up, and its link: a loop passing the same
    /// name object (a constant, a variable) finds it by identity, before the dict. Held
    /// (a strong reference), so no other object can reuse its address meanwhile.
    last_link: Option<(Py<PyString>, kinematics::LinkId)>,
}

impl Chain {
    /// The chain base → tip of a robot, joints off it locked at `locked`.
    ///
    /// # Errors
    /// The kinematics crate's: unknown links or joints, a base that is not an ancestor of
    /// the tip, an unsupported joint on the path, a non-finite locked value.
    pub fn new(
        robot: Arc<Source>,
        base: String,
        tip: String,
        locked: Vec<(String, f64)>,
    ) -> PyResult<Self> {
        let chain = robot
            .robot
            .chain_with_locked(&base, &tip, &locked)
            .map_err(to_py)?;
        Ok(Self::from_chain(robot, base, tip, chain))
    }

    /// Wraps a chain already made from `robot` (its locked joints are
    /// [`kinematics::Chain::locked`]): a chain, or an `Arc` of one to share (this
    /// wrapper's scratch is its own either way).
    pub fn from_chain(
        robot: Arc<Source>,
        base: String,
        tip: String,
        chain: impl Into<Arc<kinematics::Chain>>,
    ) -> Self {
        let chain = chain.into();
        let dynamics_model = dynamics::Model::new(Arc::clone(&chain));
        Chain {
            kinematics: kinematics::Data::new(&chain),
            dynamics: dynamics::Data::new(&dynamics_model),
            jacobian: Matrix6xX::zeros(chain.nq()),
            link_index: None,
            last_link: None,
            dynamics_model,
            robot,
            base,
            tip,
            chain,
        }
    }

    /// The robot it was made from.
    pub fn source(&self) -> &Arc<Source> {
        &self.robot
    }

    /// What `_unpickle_chain` takes back.
    pub(crate) fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        (
            self.robot.state(py)?,
            &self.base,
            &self.tip,
            self.chain.locked().to_vec(),
        )
            .into_pyobject(py)
    }

    /// Rebuilds a chain from [`Chain::state`].
    pub(crate) fn from_state(state: &Bound<'_, PyTuple>) -> PyResult<Self> {
        let (robot, base, tip, locked): (Bound<'_, PyTuple>, String, String, Vec<(String, f64)>) =
            state.extract()?;
        let robot: (String, String, Vec<PathBuf>, bool, Option<PathBuf>) = robot.extract()?;
        let robot = _unpickle_robot(robot.0, robot.1, robot.2, robot.3, robot.4)?;
        Chain::new(robot.inner, base, tip, locked)
    }

    fn link_id(&self, link: &str) -> PyResult<kinematics::LinkId> {
        self.chain.link_id(link).map_err(to_py)
    }

    /// [`Chain::link_id`] of a Python string: the last one looked up if `link` is the same
    /// object, else through the cached name → index dict.
    fn link_id_of(&mut self, link: &Bound<'_, PyString>) -> PyResult<kinematics::LinkId> {
        if let Some((last, id)) = &self.last_link
            && last.as_ptr() == link.as_ptr()
        {
            return Ok(*id);
        }
        let id = self.link_id_in_dict(link)?;
        // Only an exact `str` is kept: it refers to nothing, so holding it can make no
        // reference cycle through the chain (a `str` subclass's instance could).
        if link.is_exact_instance_of::<PyString>() {
            self.last_link = Some((link.clone().unbind(), id));
        }
        Ok(id)
    }

    /// [`Chain::link_id`] of a Python string, through the cached name → index dict.
    fn link_id_in_dict(&mut self, link: &Bound<'_, PyString>) -> PyResult<kinematics::LinkId> {
        let py = link.py();
        if self.link_index.is_none() {
            let index = PyDict::new(py);
            for l in link_ids(&self.chain) {
                index.set_item(self.chain.link_name(l), l.0)?;
            }
            self.link_index = Some(index.unbind());
        }
        let index = self.link_index.as_ref().expect("made above").bind(py);
        match index.get_item(link)? {
            Some(i) => Ok(kinematics::LinkId(i.extract()?)),
            None => self.link_id(&link.to_cow()?),
        }
    }
}

#[pymethods]
impl Chain {
    /// Number of chain variables m (the length of `q`).
    #[getter]
    fn nq(&self) -> usize {
        self.chain.nq()
    }

    /// The chain variables' joint names, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain
            .joint_names()
            .into_iter()
            .map(str::to_owned)
            .collect()
    }

    /// The base link's name.
    #[getter]
    fn base(&self) -> &str {
        &self.base
    }

    /// The tip link's name.
    #[getter]
    fn tip(&self) -> &str {
        &self.tip
    }

    /// The base link and every link the chain carries, parents first.
    #[getter]
    fn links(&self) -> Vec<String> {
        link_ids(&self.chain)
            .map(|l| self.chain.link_name(l).to_owned())
            .collect()
    }

    /// The locked joints off the chain and their values (joint name → value).
    #[getter]
    fn locked(&self) -> BTreeMap<String, f64> {
        self.chain.locked().iter().cloned().collect()
    }

    /// The robot the chain belongs to.
    #[getter]
    fn robot(&self) -> Robot {
        Robot {
            inner: self.robot.clone(),
        }
    }

    /// Forward kinematics at `q`: the pose of `link` in the base frame as a 4 x 4
    /// homogeneous matrix, or, without `link`, a dict of every link's (`links`).
    #[pyo3(signature = (q, link = None))]
    fn fk<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats,
        link: Option<&Bound<'py, PyString>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            if let Some(link) = link {
                // One link: the forward pass on its support only.
                let id = self.link_id_of(link)?;
                let h = fk_link(&self.chain, &mut self.kinematics, &q, id)
                    .map_err(to_py)?
                    .to_homogeneous();
                return Ok(columns_out(py, 4, 4, h.as_slice()).into_any());
            }
            let poses = fk(&self.chain, &mut self.kinematics, &q).map_err(to_py)?;
            let pose = |l| {
                let h = poses.link(l).to_homogeneous();
                columns_out(py, 4, 4, h.as_slice())
            };
            let out = PyDict::new(py);
            for l in link_ids(&self.chain) {
                out.set_item(self.chain.link_name(l), pose(l))?;
            }
            Ok(out.into_any())
        })
    }

    /// The geometric Jacobian (6 x m, rows `[linear; angular]`) at `q` of the point
    /// `point` (in the frame of `link`) [m]: column k is the point's twist per unit
    /// `qdot[k]`. `frame`: `"local_world_aligned"` (the point's velocity in base axes,
    /// Pinocchio's `LOCAL_WORLD_ALIGNED`), `"local"` (in the link's axes), `"world"` (the
    /// spatial velocity at the base origin), or a 3 x 3 rotation relative to the base
    /// (the axes of that frame at the point: a virtual end-point's).
    #[pyo3(signature = (q, link, point = [0.0, 0.0, 0.0], frame = None))]
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats,
        link: &Bound<'py, PyString>,
        point: [f64; 3],
        frame: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let frame = match frame {
                None => Frame::LocalWorldAligned,
                Some(f) => frame_in(f)?,
            };
            let point = LinkPoint::new(self.link_id_of(link)?, Vector3::from(point));
            // The forward pass on the point's support only (Pinocchio's
            // computeFrameJacobian does the same), not every carried link.
            frame_jacobian_into(
                &self.chain,
                &mut self.kinematics,
                &q,
                &point,
                frame,
                &mut self.jacobian,
            )
            .map_err(to_py)?;
            Ok(columns_out(
                py,
                6,
                self.chain.nq(),
                self.jacobian.as_slice(),
            ))
        })
    }

    /// Inverse dynamics (recursive Newton-Euler): the joint torques [N m or N] that give
    /// accelerations `a` at `q`, `v` under `gravity` [m/s^2, base frame]. Joint damping
    /// is not applied (as in Pinocchio).
    #[pyo3(signature = (q, v, a, gravity = DEFAULT_GRAVITY))]
    fn rnea<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats,
        v: Floats,
        a: Floats,
        gravity: [f64; 3],
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let tau = dynamics::rnea(
                &self.dynamics_model,
                &mut self.dynamics,
                &q,
                &v,
                &a,
                &Vector3::from(gravity),
            )
            .map_err(to_py)?;
            Ok(vector_out(py, tau.as_slice()))
        })
    }

    /// The joint-space mass matrix at `q` (m x m, symmetric, composite rigid body
    /// algorithm) [kg m^2, kg m, kg].
    fn crba<'py>(&mut self, py: Python<'py>, q: Floats) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| {
            let m = dynamics::crba(&self.dynamics_model, &mut self.dynamics, &q).map_err(to_py)?;
            Ok(matrix_out(py, m))
        })
    }

    /// Forward dynamics (articulated-body algorithm): the joint accelerations under
    /// torques `tau` at `q`, `v`, with `gravity` [m/s^2, base frame].
    #[pyo3(signature = (q, v, tau, gravity = DEFAULT_GRAVITY))]
    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: Floats,
        v: Floats,
        tau: Floats,
        gravity: [f64; 3],
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let a = dynamics::aba(
                &self.dynamics_model,
                &mut self.dynamics,
                &q,
                &v,
                &tau,
                &Vector3::from(gravity),
            )
            .map_err(to_py)?;
            Ok(vector_out(py, a.as_slice()))
        })
    }

    /// Measurement helper of `crates/python/bench/overhead.py`: the mean time \[s\] of
    /// `n` calls of the work `jacobian` does (forward kinematics, then the Jacobian into
    /// the chain's scratch), run in Rust with no Python in between, cycling over the rows
    /// of `qs` (configurations x m). What a Python call costs beyond this is overhead.
    fn _native_jacobian_time(
        &mut self,
        qs: numpy::PyReadonlyArray2<'_, f64>,
        link: &str,
        point: [f64; 3],
        n: usize,
    ) -> PyResult<f64> {
        guard(|| {
            let rows: Vec<Vec<f64>> = qs.as_array().outer_iter().map(|r| r.to_vec()).collect();
            if rows.is_empty() {
                return Err(pyo3::exceptions::PyValueError::new_err("qs has no rows"));
            }
            let point = LinkPoint::new(self.link_id(link)?, Vector3::from(point));
            let start = std::time::Instant::now();
            for i in 0..n {
                frame_jacobian_into(
                    &self.chain,
                    &mut self.kinematics,
                    &rows[i % rows.len()],
                    &point,
                    Frame::LocalWorldAligned,
                    &mut self.jacobian,
                )
                .map_err(to_py)?;
                std::hint::black_box(&self.jacobian);
            }
            Ok(start.elapsed().as_secs_f64() / n.max(1) as f64)
        })
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let f = py.import("multipoint")?.getattr("_unpickle_chain")?;
        Ok((f, PyTuple::new(py, [self.state(py)?])?))
    }

    fn __repr__(&self) -> String {
        format!(
            "Chain(robot={:?}, base={:?}, tip={:?}, nq={})",
            self.robot.robot.name,
            self.base,
            self.tip,
            self.chain.nq()
        )
    }
}

/// Rebuilds a pickled `Chain`.
#[pyfunction]
pub fn _unpickle_chain(state: &Bound<'_, PyTuple>) -> PyResult<Chain> {
    guard(|| Chain::from_state(state))
}
