//! [`Scenario`]: a scenario file resolved against its robot, ready to solve and simulate.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector, Rotation3, Vector3};

use kinematics::{Chain, Data, LoadOptions, Robot, TaskSpace, fk};
use solver::{Method, Options, Problem, Solution, Workspace};
use virtual_arm::{Points, VirtualArms, VirtualPoint, compute_virtual_arms};

use crate::error::{Error, Result};
use crate::file::{MatrixSpec, ScenarioFile};

/// A scenario file, loaded and checked: robot, chain, configuration, points, object,
/// solver options. Obstacles and the simulation settings stay in [`Scenario::file`] and
/// are resolved by [`crate::obstacles`] and [`crate::simulate`].
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scenario file's path.
    pub path: PathBuf,
    /// The parsed file.
    pub file: ScenarioFile,
    /// The robot.
    pub robot: Robot,
    /// The chain base → tip.
    pub chain: Chain,
    /// The configuration `q` of the chain \[rad or m\].
    pub q: Vec<f64>,
    /// The explicit virtual end-points and the contact.
    pub points: Points,
    /// `C_o` (l × l), if there is an object.
    pub object_compliance: Option<DMatrix<f64>>,
    /// `K_o = C_o^-1`, if there is an object.
    pub object_stiffness: Option<DMatrix<f64>>,
    /// The method from `[solver]` (default `paper`).
    pub method: Method,
    /// Solver options from `[solver]`.
    pub options: Options,
}

/// Resolves a path written in the scenario relative to the scenario's directory.
pub(crate) fn relative_to(scenario: &Path, path: &Path) -> PathBuf {
    if path.is_absolute() {
        path.to_owned()
    } else {
        scenario.parent().unwrap_or(Path::new(".")).join(path)
    }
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
    if m.iter().any(|v| !v.is_finite()) {
        return Err(bad("has a non-finite value".into()));
    }
    Ok(m)
}

/// Relative tolerance of the symmetry check on matrices read from a scenario \[-\].
const SYMMETRY_TOLERANCE: f64 = 1e-12;

/// Checks that a matrix read from a file is symmetric positive definite.
pub(crate) fn check_spd(m: &DMatrix<f64>, file: &str, field: &str) -> Result<()> {
    let scale = m.amax().max(f64::MIN_POSITIVE);
    let symmetric = (m - m.transpose()).amax() <= SYMMETRY_TOLERANCE * scale;
    if !symmetric || m.clone().cholesky().is_none() {
        return Err(Error::Field {
            file: file.to_owned(),
            field: field.to_owned(),
            message: "must be symmetric positive definite".into(),
        });
    }
    Ok(())
}

/// The rows a point targets, its compliance and its weights, checked.
pub(crate) fn targets(
    rows: &Option<Vec<usize>>,
    compliance: &MatrixSpec,
    weight: &Option<Vec<f64>>,
    l: usize,
    file: &str,
    field: &str,
) -> Result<(Vec<usize>, DMatrix<f64>, DVector<f64>)> {
    let rows = rows.clone().unwrap_or_else(|| (0..l).collect());
    let bad = |what: &str, message: String| Error::Field {
        file: file.to_owned(),
        field: format!("{field} {what}"),
        message,
    };
    if rows.is_empty()
        || rows.iter().any(|&r| r >= l)
        || rows.iter().enumerate().any(|(i, r)| rows[..i].contains(r))
    {
        return Err(bad(
            "rows",
            format!("must be distinct indices below the task dimension {l}, got {rows:?}"),
        ));
    }
    let c = square(compliance, rows.len(), file, &format!("{field} compliance"))?;
    check_spd(&c, file, &format!("{field} compliance"))?;
    let w = match weight {
        None => DVector::from_element(rows.len(), 1.0),
        Some(w) => {
            if w.len() != rows.len() {
                return Err(bad(
                    "weight",
                    format!(
                        "has {} values, the point targets {} rows",
                        w.len(),
                        rows.len()
                    ),
                ));
            }
            if w.iter()
                .any(|v| !v.is_finite() || v.abs() < f64::MIN_POSITIVE)
            {
                return Err(bad(
                    "weight",
                    "must be finite and nonzero (W is nonsingular)".into(),
                ));
            }
            DVector::from_column_slice(w)
        }
    };
    Ok((rows, c, w))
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
    /// it).
    ///
    /// # Errors
    /// As [`Scenario::load`].
    pub fn from_toml(text: &str, path: &Path) -> Result<Scenario> {
        let name = path.display().to_string();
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
        let urdf = relative_to(path, &file.robot.urdf);
        let package_paths = file
            .robot
            .package_paths
            .iter()
            .map(|p| relative_to(path, p))
            .collect();
        let robot = Robot::from_urdf_file(&urdf, &LoadOptions::with_package_paths(package_paths))
            .map_err(kin)?;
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
        let l = space.dim();
        let finite = |what: &str, values: &[f64]| {
            if values.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                Err(field(what, "has a non-finite value".into()))
            }
        };
        finite("[robot] tip_point", &file.robot.tip_point)?;
        finite("[task] rpy", &file.task.rpy)?;

        let arm_err = |source| Error::VirtualArm {
            file: name.clone(),
            source: Box::new(source),
        };
        let (rows, compliance, weight) = targets(
            &file.contact.rows,
            &file.contact.compliance,
            &file.contact.weight,
            l,
            &name,
            "[contact]",
        )?;
        let tip = chain.tip();
        let contact = VirtualPoint {
            name: "contact".into(),
            point: kinematics::LinkPoint::new(tip, Vector3::from(file.robot.tip_point)),
            rotation: rpy(file.task.rpy),
            rows,
            compliance,
            weight,
        };
        let mut virtual_points = Vec::new();
        for p in &file.points {
            let label = format!("[[point]] '{}'", p.name);
            finite(&format!("{label} offset"), &p.offset)?;
            finite(&format!("{label} rpy"), &p.rpy)?;
            let (rows, compliance, weight) =
                targets(&p.rows, &p.compliance, &p.weight, l, &name, &label)?;
            let link = chain.link_id(&p.link).map_err(|source| Error::Field {
                file: name.clone(),
                field: format!("{label} link"),
                message: source.to_string(),
            })?;
            virtual_points.push(VirtualPoint {
                name: p.name.clone(),
                point: kinematics::LinkPoint::new(link, Vector3::from(p.offset)),
                rotation: rpy(p.rpy),
                rows,
                compliance,
                weight,
            });
        }
        let points = Points {
            space,
            virtual_points,
            contact,
        };
        points.validate(&chain).map_err(arm_err)?;

        let (object_compliance, object_stiffness) = match &file.object {
            None => (None, None),
            Some(o) => {
                let c = square(&o.compliance, l, &name, "[object] compliance")?;
                check_spd(&c, &name, "[object] compliance")?;
                let k = c
                    .clone()
                    .try_inverse()
                    .ok_or_else(|| field("[object] compliance", "is singular".into()))?;
                (Some(c), Some(k))
            }
        };
        let method = match &file.solver.method {
            None => Method::Paper,
            Some(m) => m
                .parse()
                .map_err(|e: solver::Error| field("[solver] method", e.to_string()))?,
        };
        let mut options = Options::default();
        if let Some(t) = file.solver.rank_tolerance {
            if !(t.is_finite() && (0.0..1.0).contains(&t)) {
                return Err(field(
                    "[solver] rank_tolerance",
                    format!("must be in [0, 1), got {t}"),
                ));
            }
            options.rank_tolerance = t;
        }
        if let Some(k) = file.solver.null_space_stiffness {
            if !(k.is_finite() && k >= 0.0) {
                return Err(field(
                    "[solver] null_space_stiffness",
                    format!("must be finite and non-negative, got {k}"),
                ));
            }
            options.null_space_stiffness = Some(k);
        }
        Ok(Scenario {
            path: path.to_owned(),
            file,
            robot,
            chain,
            q,
            points,
            object_compliance,
            object_stiffness,
            method,
            options,
        })
    }

    /// The scenario file's name, for messages.
    pub fn name(&self) -> String {
        self.path.display().to_string()
    }

    /// The task space.
    pub fn space(&self) -> TaskSpace {
        self.points.space
    }
}

/// Which scenario field a solver input row belongs to.
pub(crate) fn field_of_row(points: &Points, what: &str, row: Option<usize>) -> String {
    let owner = row.and_then(|r| {
        points
            .iter()
            .zip(points.row_blocks())
            .find(|(_, b)| b.contains(&r))
            .map(|(p, _)| p)
    });
    let label = |p: &VirtualPoint| {
        if p.name == "contact" {
            "[contact]".to_owned()
        } else {
            format!("[[point]] '{}'", p.name)
        }
    };
    match (what, owner) {
        ("target_compliance", Some(p)) => format!("{} compliance", label(p)),
        ("weights", Some(p)) => format!("{} weight", label(p)),
        ("object_stiffness", _) => "[object] compliance".into(),
        (other, Some(p)) => format!("{} ({other})", label(p)),
        (other, None) => other.to_owned(),
    }
}

/// Maps a solver error to the scenario field it came from.
pub(crate) fn solver_error(file: &str, points: &Points, e: solver::Error) -> Error {
    let (what, row) = match &e {
        solver::Error::NotSymmetricPositiveDefinite { what, rows }
        | solver::Error::NotSymmetricPositiveSemidefinite { what, rows } => {
            (*what, Some(rows.start))
        }
        solver::Error::SingularWeight { index } => ("weights", Some(*index)),
        _ => ("solver", None),
    };
    Error::Solver {
        file: file.to_owned(),
        field: field_of_row(points, what, row),
        source: e,
    }
}

/// Reusable state for solving a scenario's problem at changing configurations: the
/// kinematics data, the virtual arms and the solver's workspace (one control step).
#[derive(Debug, Clone)]
pub struct Step {
    /// Kinematics scratch.
    pub data: Data,
    /// The virtual arms of the last solve.
    pub arms: VirtualArms,
    /// Solver scratch.
    pub workspace: Workspace,
}

impl Step {
    /// State sized for `points` on `chain`.
    pub fn new(chain: &Chain, points: &Points) -> Self {
        Step {
            data: Data::new(chain),
            arms: VirtualArms::new(chain, points),
            workspace: Workspace::new(),
        }
    }
}

/// Builds the solver problem for `points` at `q`: kinematics, the virtual arms
/// (METHOD.md section 2), the stacked targets and the object.
///
/// # Errors
/// Kinematics errors (wrong q), point errors, and solver errors mapped to their fields.
pub fn problem_at(
    file: &str,
    chain: &Chain,
    points: &Points,
    object_stiffness: Option<&DMatrix<f64>>,
    options: Options,
    q: &[f64],
    step: &mut Step,
) -> Result<Problem> {
    let poses = fk(chain, &mut step.data, q).map_err(|source| Error::Kinematics {
        file: file.to_owned(),
        source: Box::new(source),
    })?;
    if step.arms.j0.nrows() != points.target_rows() {
        step.arms = VirtualArms::new(chain, points);
    }
    compute_virtual_arms(chain, poses, points, &mut step.arms).map_err(|source| {
        Error::VirtualArm {
            file: file.to_owned(),
            source: Box::new(source),
        }
    })?;
    let (c_star, w) = points.targets();
    let blocks = points.row_blocks();
    let contact_rows = blocks.last().cloned().unwrap_or(0..0);
    Problem::new(
        step.arms.j0.clone(),
        step.arms.j1.clone(),
        step.arms.a.clone(),
        step.arms.jm.clone(),
        object_stiffness.cloned(),
        c_star,
        w,
        contact_rows,
        points.contact.rows.clone(),
        options,
    )
    .map_err(|e| solver_error(file, points, e))
}

/// Builds the solver problem for `points` at `q` ([`problem_at`]) and solves it with
/// `method` (eqs. 22-31 or the chosen method, and the evaluation).
///
/// # Errors
/// As [`problem_at`], and solver errors mapped to their fields.
#[allow(
    clippy::too_many_arguments,
    reason = "one control step's inputs, each distinct"
)]
pub fn solve_points(
    file: &str,
    chain: &Chain,
    points: &Points,
    object_stiffness: Option<&DMatrix<f64>>,
    options: Options,
    method: Method,
    q: &[f64],
    step: &mut Step,
) -> Result<Solution> {
    let problem = problem_at(file, chain, points, object_stiffness, options, q, step)?;
    solver::solve_with(&problem, method, &mut step.workspace)
        .map_err(|e| solver_error(file, points, e))
}

/// As [`solve_points`], but only `K_j` ([`solver::joint_stiffness_with`]: no evaluation,
/// no model quantities): the per-step re-solve of a control loop.
///
/// # Errors
/// As [`solve_points`].
#[allow(
    clippy::too_many_arguments,
    reason = "one control step's inputs, each distinct"
)]
pub fn joint_stiffness_at<'s>(
    file: &str,
    chain: &Chain,
    points: &Points,
    object_stiffness: Option<&DMatrix<f64>>,
    options: Options,
    method: Method,
    q: &[f64],
    step: &'s mut Step,
) -> Result<&'s DMatrix<f64>> {
    let problem = problem_at(file, chain, points, object_stiffness, options, q, step)?;
    solver::joint_stiffness_with(&problem, method, &mut step.workspace)
        .map_err(|e| solver_error(file, points, e))
}

impl Scenario {
    /// Solves the scenario at its configuration with `method` (default: the file's) and
    /// returns the `solve --json` report.
    ///
    /// # Errors
    /// As [`solve_points`].
    pub fn solve(&self, method: Option<Method>) -> Result<crate::SolveReport> {
        let method = method.unwrap_or(self.method);
        let mut warnings: Vec<String> = self
            .robot
            .warnings
            .iter()
            .map(ToString::to_string)
            .collect();
        let mut step = Step::new(&self.chain, &self.points);
        let obstacles = self.initial_selection(&mut step)?;
        let (points, chosen) = match &obstacles {
            None => (self.points.clone(), Vec::new()),
            Some(o) => {
                warnings.extend(o.warnings(&self.chain));
                (o.points(&self.points), o.chosen(&self.chain))
            }
        };
        let solution = self.solve_initial(&points, method, &mut step)?;
        Ok(crate::SolveReport::new(
            &solution, &points, chosen, warnings,
        ))
    }

    /// The obstacles with their distances and selection at the scenario's configuration
    /// (`None` without obstacles).
    ///
    /// # Errors
    /// As [`Scenario::obstacles`], and kinematics errors.
    pub fn initial_selection(&self, step: &mut Step) -> Result<Option<crate::Obstacles>> {
        let Some(mut obstacles) = self.obstacles()? else {
            return Ok(None);
        };
        let poses =
            fk(&self.chain, &mut step.data, &self.q).map_err(|source| Error::Kinematics {
                file: self.name(),
                source: Box::new(source),
            })?;
        obstacles.update(&self.name(), poses)?;
        Ok(Some(obstacles))
    }

    /// Solves `points` (the scenario's, plus any chosen from obstacles) at the scenario's
    /// configuration with `method`.
    ///
    /// # Errors
    /// As [`solve_points`].
    pub fn solve_initial(
        &self,
        points: &Points,
        method: Method,
        step: &mut Step,
    ) -> Result<Solution> {
        solve_points(
            &self.name(),
            &self.chain,
            points,
            self.object_stiffness.as_ref(),
            self.options,
            method,
            &self.q,
            step,
        )
    }
}
