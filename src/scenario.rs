//! [`Scenario`]: a scenario file turned into a [`ControlModel`] (and the simulation
//! settings), ready to solve and simulate.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::DMatrix;

use contact::ContactModel;
use control::{ControlData, ControlModel};
use geometry::Scene;
use kinematics::{Chain, LoadOptions, Robot, TaskSpace};
use simulation::Object;
use solver::Method;

use crate::error::{Error, Result};
use crate::file::{DampingSpec, ScenarioFile, SimulationSection};
use crate::locate::Source;
use crate::spec::{self, Checked, Fault, Key, Section};

/// A scenario file, loaded and checked: the robot, the chain and its configuration, and
/// the controller's model (points, targets, object, obstacles, method, gains) built and
/// validated by `multipoint-control`. The simulation settings stay in
/// [`Scenario::file`] and are resolved by [`Scenario::simulate`].
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scenario file's path (absolute: every path in it is relative to the file).
    pub path: PathBuf,
    /// The parsed file.
    pub file: ScenarioFile,
    /// The robot.
    pub robot: Robot,
    /// The chain base → tip, shared (not copied) by the controller's model, the contact
    /// and every run's dynamics model.
    pub chain: Arc<Chain>,
    /// The configuration `q` of the chain \[rad or m\].
    pub q: Vec<f64>,
    /// The controller's model (with the file's `[solver]` method).
    pub model: ControlModel,
    /// The obstacles' scene, also when there is no `[obstacle_policy]` (distances are
    /// then reported, no point is chosen): one, shared by the controller's model and the
    /// contact (cloning the scenario, or [`Scenario::model_for`], copies no BVH).
    pub scene: Option<Arc<Scene>>,
    /// Load warnings worth a look (URDF, geometry, points beyond the tip).
    pub warnings: Vec<String>,
    /// How `B_j` was chosen.
    pub damping: Damping,
    /// With modal damping: `B_j` of each method (the modes depend on the method's
    /// `K_theta`), computed at load so that [`Scenario::model_for`] cannot fail.
    modal: Vec<(Method, DMatrix<f64>)>,
    /// The object spring and damper at the contact (checked at load).
    pub(crate) object: Option<Object>,
    /// The contact with the obstacles, as `[simulation]` sets it (checked at load; `None`
    /// without obstacles).
    pub(crate) contact: Option<ContactModel>,
    /// The file's text (for the lines of errors found after load).
    text: String,
}

/// How the controller's damping `B_j` was chosen (`[simulation] damping`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// Given in the file as a number, a diagonal or a matrix (or absent: zero).
    Given,
    /// `"modal"`: chosen per method so that every mode of the closed chain linearised at
    /// the scenario's `q` has the damping ratio `ratio` ([`control::modal_damping`]).
    Modal {
        /// The damping ratio of the modes with stiffness [-].
        ratio: f64,
        /// The rate at which a mode without stiffness stops [1/s] (`None`: the rule's
        /// default, `2 ratio ω_min`).
        free_rate: Option<f64>,
    },
}

/// Resolves a path written in the scenario relative to the scenario's directory.
pub(crate) fn relative_to(scenario: &Path, path: &Path) -> PathBuf {
    if path.is_absolute() {
        path.to_owned()
    } else {
        scenario.parent().unwrap_or(Path::new(".")).join(path)
    }
}

/// The URDF path and load options of a scenario file at `path`: paths relative to the file,
/// then the environment's package paths.
fn robot_source(path: &Path, file: &ScenarioFile) -> (PathBuf, LoadOptions) {
    let urdf = relative_to(path, &file.robot.urdf);
    let package_paths = file
        .robot
        .package_paths
        .iter()
        .map(|p| relative_to(path, p))
        .collect();
    (urdf, LoadOptions::with_package_paths(package_paths))
}

impl Scenario {
    /// Loads a scenario file and everything it names.
    ///
    /// # Errors
    /// I/O, TOML syntax and schema errors (with line and key), unknown links or joints,
    /// bad compliances (not symmetric positive definite, wrong size, NaN), bad weights
    /// and rows, unknown methods: each naming the file and the field.
    pub fn load(path: impl AsRef<Path>) -> Result<Scenario> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        Scenario::from_toml(&text, path)
    }

    /// Parses scenario text as if it were the file at `path` (paths resolve relative to
    /// it, whether `path` is absolute or relative to the working directory).
    ///
    /// # Errors
    /// As [`Scenario::load`].
    pub fn from_toml(text: &str, path: &Path) -> Result<Scenario> {
        let name = path.display().to_string();
        // Every relative path in the file is relative to the file, however it was named.
        let path = std::path::absolute(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        let source = Source { name: &name, text };
        let file: ScenarioFile = source.parse()?;
        Scenario::build(path, file, text).map_err(|fault| source.error(fault))
    }

    /// The scenario of a file read at `path`, every field checked: the robot and chain,
    /// the `[simulation]` settings, the controller's model ([`spec::control_model`]), the
    /// forces' points, the object, the contact, the modal damping.
    fn build(path: PathBuf, file: ScenarioFile, text: &str) -> Checked<Scenario> {
        let (urdf, options) = robot_source(&path, &file);
        let robot = Robot::from_urdf_file(&urdf, &options)
            .map_err(|e| spec::kinematics_fault(e, &file.robot))?;
        let state: Vec<(String, f64)> = file.state.q.iter().map(|(k, v)| (k.clone(), *v)).collect();
        let (chain, q) = robot
            .chain_at(&file.robot.base, &file.robot.tip, &state)
            .map_err(|e| spec::kinematics_fault(e, &file.robot))?;
        let chain = Arc::new(chain);
        if let Some(sim) = &file.simulation {
            spec::check_simulation(sim)?;
            spec::check_object_removed(sim, file.object.is_some())?;
        }
        let built = spec::control_model(&robot, Arc::clone(&chain), &spec::of_file(&file), &|p| {
            relative_to(&path, p)
        })?;
        if let Some(sim) = &file.simulation {
            spec::check_forces(sim, &built.model)?;
        }
        let mut warnings: Vec<String> = robot.warnings.iter().map(ToString::to_string).collect();
        warnings.extend(built.warnings);
        let object = spec::object(&built.model, &file)?;
        let contact = spec::contact(
            Arc::clone(&chain),
            built.scene.as_ref(),
            file.simulation.as_ref(),
        )?;
        let (model, damping, modal) = modal_damping(built.model, &q, file.simulation.as_ref())?;
        Ok(Scenario {
            path,
            file,
            robot,
            chain,
            q,
            model,
            scene: built.scene,
            warnings,
            damping,
            modal,
            object,
            contact,
            text: text.to_owned(),
        })
    }

    /// The URDF file the robot was read from and the options it was read with (package
    /// paths resolved against the scenario's directory, then the environment's): what
    /// the Python bindings need to rebuild the robot elsewhere.
    pub fn robot_source(&self) -> (PathBuf, LoadOptions) {
        robot_source(&self.path, &self.file)
    }

    /// The scenario file's name, for messages.
    pub fn name(&self) -> String {
        self.path.display().to_string()
    }

    /// The scenario's title on pages and plots: the file's stem (`iiwa14_obstacle` for
    /// `.../iiwa14_obstacle.toml`), so that a page does not show where the file was on
    /// the machine that wrote it. Messages keep the whole path ([`Scenario::name`]).
    pub fn title(&self) -> String {
        self.path
            .file_stem()
            .map_or_else(|| self.name(), |s| s.to_string_lossy().into_owned())
    }

    /// The task space.
    pub fn space(&self) -> TaskSpace {
        self.model.space()
    }

    /// The file's method (`[solver] method`, default `paper`).
    pub fn method(&self) -> Method {
        self.model.method()
    }

    /// The model for `method` (default: the file's), with that method's modal damping
    /// when the file asks for it.
    pub fn model_for(&self, method: Option<Method>) -> ControlModel {
        let model = match method {
            Some(m) if m != self.model.method() => self.model.clone().with_method(m),
            _ => self.model.clone(),
        };
        match self.modal.iter().find(|(m, _)| *m == model.method()) {
            Some((_, b)) => model
                .with_damping(b.clone())
                .expect("modal damping was checked m x m and finite at load"),
            None => model,
        }
    }

    /// An error in the scenario's `field` (as `"[section] key"`).
    pub(crate) fn field_error(&self, field: &str, message: String) -> Error {
        Error::Field {
            file: self.name(),
            line: None,
            field: field.to_owned(),
            message,
        }
    }

    /// `fault` with the file's context (its name, the field's line).
    pub(crate) fn fault(&self, fault: Fault) -> Error {
        let name = self.name();
        Source {
            name: &name,
            text: &self.text,
        }
        .error(fault)
    }

    /// Maps a dynamics or simulation error of a simulation to the scenario.
    pub(crate) fn dynamics_error(&self, source: impl Into<simulation::Error>) -> Error {
        Error::Dynamics {
            file: self.name(),
            source: Box::new(source.into()),
        }
    }

    /// Maps a controller error of a solve or tick to the scenario.
    pub(crate) fn control_error(&self, source: control::Error) -> Error {
        Error::Control {
            file: self.name(),
            source: Box::new(source),
        }
    }

    /// Solves the scenario at its configuration with `method` (default: the file's) and
    /// returns the `solve --json` report.
    ///
    /// # Errors
    /// Solver failures (a decomposition that does not converge), naming the file.
    pub fn solve(&self, method: Option<Method>) -> Result<crate::SolveReport> {
        let model = self.model_for(method);
        let mut data = ControlData::new(&model);
        let solution =
            control::solve(&model, &mut data, &self.q).map_err(|e| self.control_error(e))?;
        let chosen = data.command().chosen_points();
        let points = model.points_at(chosen);
        let mut warnings = self.warnings.clone();
        warnings.extend(self.penetrations());
        Ok(crate::SolveReport::new(
            solution,
            &points,
            model.space(),
            crate::obstacles::chosen(&model, &self.chain, chosen),
            warnings,
        ))
    }
}

/// The controller's damping as `[simulation] damping` chooses it: given (a matrix, already
/// in `model`, or none), or modal: per method, computed at `q` so that
/// [`Scenario::model_for`] cannot fail.
#[allow(clippy::type_complexity)]
fn modal_damping(
    model: ControlModel,
    q: &[f64],
    sim: Option<&SimulationSection>,
) -> Checked<(ControlModel, Damping, Vec<(Method, DMatrix<f64>)>)> {
    let Some(sim) = sim.filter(|s| s.damping == Some(DampingSpec::Modal)) else {
        return Ok((model, Damping::Given, Vec::new()));
    };
    let (ratio, free_rate) = (
        sim.damping_ratio.unwrap_or(modes::DEFAULT_DAMPING_RATIO),
        sim.free_mode_rate,
    );
    let key = || Key::new(Section::Simulation, "damping");
    let mut modal = Vec::new();
    // B_j alone gives every mode its ratio: the URDF's joint damping and the object's
    // damper are not counted on (control::modal_damping's rule).
    for method in Method::ALL {
        let (b, _) =
            control::modal_damping(&model.clone().with_method(method), q, ratio, free_rate)
                .map_err(|e| match e {
                    control::Error::Field { message, .. } => Fault::field(key(), message),
                    other => Fault::Control(other),
                })?;
        modal.push((method, b));
    }
    let own = model.method();
    let b = modal
        .iter()
        .find(|(m, _)| *m == own)
        .map(|(_, b)| b.clone())
        .expect("every method was computed");
    let model = model
        .with_damping(b)
        .map_err(|e| Fault::field(key(), e.to_string()))?;
    Ok((model, Damping::Modal { ratio, free_rate }, modal))
}
