//! [`Scenario`]: a scenario file turned into a [`ControlModel`] (and the simulation
//! settings), ready to solve and simulate.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector, Rotation3, Vector3};

use control::{ControlData, ControlModel, Field, ObstaclePolicy, Part, TargetSpec};
use geometry::Scene;
use kinematics::{Chain, LoadOptions, Robot, TaskSpace};
use solver::{Method, Options};

use crate::error::{Error, Result};
use crate::file::{DampingSpec, MatrixSpec, ScenarioFile};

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
    /// The chain base → tip.
    pub chain: Chain,
    /// The configuration `q` of the chain \[rad or m\].
    pub q: Vec<f64>,
    /// The controller's model (with the file's `[solver]` method).
    pub model: ControlModel,
    /// The obstacles' scene, also when there is no `[obstacle_policy]` (distances are
    /// then reported, no point is chosen).
    pub scene: Option<Scene>,
    /// Load warnings worth a look (URDF, geometry, points beyond the tip).
    pub warnings: Vec<String>,
    /// How `B_j` was chosen.
    pub damping: Damping,
    /// With modal damping: `B_j` of each method (the modes depend on the method's
    /// `K_theta`), computed at load so that [`Scenario::model_for`] cannot fail.
    modal: Vec<(Method, DMatrix<f64>)>,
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

/// URDF `rpy` → rotation (R = Rz(yaw) Ry(pitch) Rx(roll)).
pub(crate) fn rpy(r: [f64; 3]) -> Rotation3<f64> {
    Rotation3::from_euler_angles(r[0], r[1], r[2])
}

/// Builds a square `n × n` matrix from a scenario matrix, naming the field on error.
pub(crate) fn square(spec: &MatrixSpec, n: usize, file: &str, field: &str) -> Result<DMatrix<f64>> {
    let bad = |message: String| Error::Field {
        file: file.to_owned(),
        field: field.to_owned(),
        message,
    };
    let m = match spec {
        MatrixSpec::Scalar(x) => DMatrix::from_diagonal_element(n, n, *x),
        MatrixSpec::Diagonal(d) => {
            if d.len() != n {
                return Err(bad(format!("has {} values, expected {n}", d.len())));
            }
            DMatrix::from_diagonal(&DVector::from_column_slice(d))
        }
        MatrixSpec::Full(rows) => {
            if rows.len() != n || rows.iter().any(|r| r.len() != n) {
                return Err(bad(format!("must be {n} rows of {n} values")));
            }
            DMatrix::from_fn(n, n, |r, c| rows[r][c])
        }
    };
    Ok(m)
}

/// A point's target from the file: the rows (the task dimension's when absent), the
/// compliance over them (its size follows from the rows), the weights.
fn target(
    rows: &Option<Vec<usize>>,
    compliance: &MatrixSpec,
    weight: &Option<Vec<f64>>,
    l: usize,
    file: &str,
    label: &str,
) -> Result<TargetSpec> {
    let n = rows.as_ref().map_or(l, Vec::len);
    Ok(TargetSpec {
        compliance: square(compliance, n, file, &format!("{label} compliance"))?,
        rows: rows.clone(),
        weights: weight.as_ref().map(|w| DVector::from_column_slice(w)),
    })
}

/// The scenario key a controller input came from.
fn key(field: &Field) -> String {
    let part = |p: Part| match p {
        Part::Rotation => "rpy",
        Part::Weight => "weight",
        other => other.name(),
    };
    match field {
        Field::Contact(Part::Offset) => "[robot] tip_point".into(),
        Field::Contact(Part::Rotation) => "[task] rpy".into(),
        Field::Contact(Part::Link) => "[robot] tip".into(),
        Field::Contact(p) => format!("[contact] {}", part(*p)),
        Field::Point { name, part: p } => format!("[[point]] '{name}' {}", part(*p)),
        Field::Object => "[object] compliance".into(),
        Field::ObstaclePolicy(p) => format!("[obstacle_policy] {}", part(*p)),
        Field::Damping => "[simulation] damping".into(),
        Field::Gravity => "[simulation] gravity".into(),
        Field::Options => "[solver]".into(),
        Field::Chain => "[robot]".into(),
        Field::Robot => "[command]".into(),
        other => other.to_string(),
    }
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
        let file: ScenarioFile = toml::from_str(text).map_err(|e| Error::Toml {
            file: name.clone(),
            message: e.to_string(),
        })?;
        let field = |field: &str, message: String| Error::Field {
            file: name.clone(),
            field: field.to_owned(),
            message,
        };
        let kin = |source| Error::Kinematics {
            file: name.clone(),
            source: Box::new(source),
        };
        let (urdf, options) = robot_source(&path, &file);
        let robot = Robot::from_urdf_file(&urdf, &options).map_err(kin)?;
        let state: Vec<(String, f64)> = file.state.q.iter().map(|(k, v)| (k.clone(), *v)).collect();
        let (chain, q) = robot
            .chain_at(&file.robot.base, &file.robot.tip, &state)
            .map_err(kin)?;
        let space = match file.task.space.as_str() {
            "planar" => TaskSpace::Planar,
            "spatial" => TaskSpace::Spatial,
            other => {
                return Err(field(
                    "[task] space",
                    format!("must be \"planar\" or \"spatial\", got \"{other}\""),
                ));
            }
        };
        let (l, m) = (space.dim(), chain.nq());
        let mut builder = ControlModel::builder(chain.clone(), space).contact(
            Vector3::from(file.robot.tip_point),
            rpy(file.task.rpy),
            target(
                &file.contact.rows,
                &file.contact.compliance,
                &file.contact.weight,
                l,
                &name,
                "[contact]",
            )?,
        );
        for p in &file.points {
            let label = format!("[[point]] '{}'", p.name);
            builder = builder.point(
                p.name.clone(),
                p.link.clone(),
                Vector3::from(p.offset),
                rpy(p.rpy),
                target(&p.rows, &p.compliance, &p.weight, l, &name, &label)?,
            );
        }
        if let Some(o) = &file.object {
            builder =
                builder.object_compliance(square(&o.compliance, l, &name, "[object] compliance")?);
        }
        let mut warnings: Vec<String> = robot.warnings.iter().map(ToString::to_string).collect();
        let scene = Self::scene(&file, &path, &name, &robot, &chain)?;
        if let Some(scene) = &scene {
            warnings.extend(
                scene
                    .warnings()
                    .iter()
                    .map(|w| format!("{}: {}", w.element, w.message)),
            );
        }
        match (&file.obstacle_policy, &scene) {
            (Some(_), None) => {
                return Err(field(
                    "[obstacle_policy]",
                    "is given but there is no [[obstacle]]".into(),
                ));
            }
            (Some(p), Some(scene)) => {
                let policy = ObstaclePolicy::new(p.within, space);
                let spec = target(
                    &p.rows,
                    &p.compliance,
                    &p.weight,
                    l,
                    &name,
                    "[obstacle_policy]",
                )?;
                builder = builder.obstacles(scene.clone(), policy, spec);
            }
            (None, _) => {}
        }
        let method = match &file.solver.method {
            None => Method::Paper,
            Some(m) => m
                .parse()
                .map_err(|e: solver::Error| field("[solver] method", e.to_string()))?,
        };
        let mut options = Options::default();
        if let Some(t) = file.solver.rank_tolerance {
            options.rank_tolerance = t;
        }
        options.null_space_stiffness = file.solver.null_space_stiffness;
        builder = builder.method(method).options(options);
        let mut damping = Damping::Given;
        if let Some(sim) = &file.simulation {
            match &sim.damping {
                Some(DampingSpec::Matrix(d)) => {
                    builder = builder.damping(square(d, m, &name, "[simulation] damping")?);
                }
                Some(DampingSpec::Rule(rule)) if rule == "modal" => {
                    damping = Damping::Modal {
                        ratio: sim.damping_ratio.unwrap_or(modes::DEFAULT_DAMPING_RATIO),
                        free_rate: sim.free_mode_rate,
                    };
                }
                Some(DampingSpec::Rule(other)) => {
                    return Err(field(
                        "[simulation] damping",
                        format!(
                            "must be a number, a diagonal, a matrix or \"modal\", got \"{other}\""
                        ),
                    ));
                }
                None => {}
            }
            if damping == Damping::Given {
                for (key, given) in [
                    ("damping_ratio", sim.damping_ratio.is_some()),
                    ("free_mode_rate", sim.free_mode_rate.is_some()),
                ] {
                    if given {
                        return Err(field(
                            &format!("[simulation] {key}"),
                            "applies only with damping = \"modal\"".into(),
                        ));
                    }
                }
            }
            if let (true, Some(g)) = (sim.gravity_compensation, sim.gravity) {
                builder = builder.gravity_compensation(Vector3::from(g));
            }
        }
        let robot_options = crate::command::robot_options(&file.command)
            .map_err(|(key, message)| field(&key, message))?;
        let model = builder.robot(robot_options).build().map_err(|e| match e {
            control::Error::Field { field, message } => Error::Field {
                file: name.clone(),
                field: key(&field),
                message,
            },
            other => Error::Control {
                file: name.clone(),
                source: Box::new(other),
            },
        })?;
        warnings.extend(crate::obstacles::beyond_tip(&robot, &model));
        let mut modal = Vec::new();
        let mut model = model;
        if let Damping::Modal { ratio, free_rate } = damping {
            // B_j alone gives every mode its ratio: the URDF's joint damping and the
            // object's damper are not counted on (control::modal_damping's rule).
            for method in Method::ALL {
                let (b, _) = control::modal_damping(
                    &model.clone().with_method(method),
                    &q,
                    ratio,
                    free_rate,
                )
                .map_err(|e| match e {
                    control::Error::Field { message, .. } => field("[simulation] damping", message),
                    other => Error::Control {
                        file: name.clone(),
                        source: Box::new(other),
                    },
                })?;
                modal.push((method, b));
            }
            let own = model.method();
            let b = modal
                .iter()
                .find(|(m, _)| *m == own)
                .map(|(_, b)| b.clone())
                .expect("every method was computed");
            model = model
                .with_damping(b)
                .map_err(|e| field("[simulation] damping", e.to_string()))?;
        }
        Ok(Scenario {
            path,
            file,
            robot,
            chain,
            q,
            model,
            scene,
            warnings,
            damping,
            modal,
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
            field: field.to_owned(),
            message,
        }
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
            &solution,
            &points,
            model.space(),
            crate::obstacles::chosen(&model, &self.chain, chosen),
            warnings,
        ))
    }
}
