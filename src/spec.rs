//! The scenario spec checked at load: every field of the file ([`crate::file`]) is read,
//! sized and range-checked when the scenario is loaded, and the controller's model is
//! built from the sections by one function, [`control_model`], that the Python
//! `Controller(...)` calls too (its arguments are the same sections). A fault names the
//! field by a [`Key`]; the file context (name, line) is attached once, at the boundary
//! (the private `locate::Source`).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};

use control::{ControlModel, Field, ObstaclePolicy, Part, TargetSpec};
use geometry::{Obstacle, ObstacleShape, Scene};
use kinematics::{Chain, Robot, TaskSpace};
use solver::{Method, Options};

use contact::ContactModel;
use simulation::Object;

use crate::file::{
    CommandSection, ContactSection, DampingSpec, MatrixSpec, ObstacleSection, PointSection,
    PolicySection, ScenarioFile, SimulationSection, SolverSection,
};

/// Largest `|R^T R - I|` and `|det R - 1|` of a rotation given as a matrix (rows written
/// with 6 significant digits are orthonormal to about 1e-6).
pub const ROTATION_TOLERANCE: f64 = 1e-5;

/// A section of the scenario (or the Python argument it corresponds to).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Section {
    /// `[robot]` (Python: the chain).
    Robot,
    /// `[state]`.
    State,
    /// `[task]` (Python: `space`, and `contact`'s orientation).
    Task,
    /// `[object]` (Python: `object_compliance`).
    Object,
    /// `[contact]` (Python: `contact`).
    Contact,
    /// The `index`-th `[[point]]`, named `name` (Python: `points`).
    Point {
        /// Its position among the points.
        index: usize,
        /// Its name.
        name: String,
    },
    /// The `index`-th `[[obstacle]]`, named `name` (Python: `obstacles`).
    Obstacle {
        /// Its position among the obstacles.
        index: usize,
        /// Its name (given or `obstacle<i>`).
        name: String,
    },
    /// `[obstacle_policy]` (Python: `policy`).
    ObstaclePolicy,
    /// `[solver]` (Python: `method`, `rank_tolerance`, `null_space_stiffness`).
    Solver,
    /// `[simulation]` (Python: `damping`, `gravity`).
    Simulation,
    /// The `index`-th `[[simulation.force]]`, at point `at`.
    Force {
        /// Its position among the forces.
        index: usize,
        /// The point it is at.
        at: String,
    },
    /// `[command]` (Python: `command`).
    Command,
}

/// A field of the scenario: a section and, unless the section as a whole is at fault,
/// a key of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    /// The section.
    pub section: Section,
    /// The key (`None`: the section).
    pub key: Option<String>,
}

impl Key {
    /// `key` of `section`.
    pub fn new(section: Section, key: &str) -> Key {
        Key {
            section,
            key: Some(key.to_owned()),
        }
    }

    /// The section as a whole.
    pub fn section(section: Section) -> Key {
        Key { section, key: None }
    }

    /// As the scenario file names it: `[task] space`, `[[point]] 'elbow' compliance`,
    /// `[[simulation.force]] #1 (contact) value`.
    pub fn toml(&self) -> String {
        let head = match &self.section {
            Section::Robot => "[robot]".to_owned(),
            Section::State => "[state]".to_owned(),
            Section::Task => "[task]".to_owned(),
            Section::Object => "[object]".to_owned(),
            Section::Contact => "[contact]".to_owned(),
            Section::Point { name, .. } => format!("[[point]] '{name}'"),
            Section::Obstacle { name, .. } => format!("[[obstacle]] '{name}'"),
            Section::ObstaclePolicy => "[obstacle_policy]".to_owned(),
            Section::Solver => "[solver]".to_owned(),
            Section::Simulation => "[simulation]".to_owned(),
            Section::Force { index, at } => format!("[[simulation.force]] #{} ({at})", index + 1),
            Section::Command => "[command]".to_owned(),
        };
        match &self.key {
            None => head,
            Some(k) => format!("{head} {k}"),
        }
    }

    /// As the Python `Controller(...)` arguments name it: `contact compliance`,
    /// `point 'elbow' link`, `policy within`, `damping`.
    pub fn python(&self) -> String {
        let key = self.key.as_deref();
        let with = |head: &str| match key {
            None => head.to_owned(),
            Some(k) => format!("{head} {k}"),
        };
        match (&self.section, key) {
            (Section::Robot, Some("tip_point")) => "contact offset".to_owned(),
            (Section::Task, Some("space")) => "space".to_owned(),
            (Section::Task, Some(k)) => format!("contact {k}"),
            (Section::Robot, _) => "chain".to_owned(),
            (Section::Contact, _) => with("contact"),
            (Section::Point { name, .. }, _) => with(&format!("point '{name}'")),
            (Section::Obstacle { name, .. }, _) => with(&format!("obstacle '{name}'")),
            (Section::ObstaclePolicy, _) => with("policy"),
            (Section::Object, _) => "object_compliance".to_owned(),
            (Section::Solver, Some("method")) => "method".to_owned(),
            (Section::Solver, Some(k)) => k.to_owned(),
            (Section::Solver, None) => "rank_tolerance / null_space_stiffness".to_owned(),
            (Section::Simulation, Some(k)) => k.to_owned(),
            (Section::Command, _) => with("command"),
            _ => self.toml(),
        }
    }
}

/// What went wrong reading a spec, before the file context is attached.
#[derive(Debug)]
pub enum Fault {
    /// A field has a bad value.
    Field(Key, String),
    /// The robot or chain could not be built (the error names the URDF and element), and
    /// the field that named what failed, when one did ([`kinematics_fault`]).
    Kinematics(Box<kinematics::Error>, Option<Key>),
    /// The obstacles or link shapes failed (the error names the mesh, link or obstacle),
    /// and the obstacle's field at fault for an obstacle's error ([`geometry_fault`]).
    Geometry(Box<geometry::Error>, Option<Key>),
    /// The controller's model failed otherwise.
    Control(control::Error),
}

impl Fault {
    /// A bad value of `key`.
    pub fn field(key: Key, message: impl Into<String>) -> Fault {
        Fault::Field(key, message.into())
    }
}

/// A result whose error is a [`Fault`].
pub type Checked<T> = std::result::Result<T, Fault>;

/// URDF `rpy` → rotation (R = Rz(yaw) Ry(pitch) Rx(roll)).
pub fn rpy(r: [f64; 3]) -> Rotation3<f64> {
    Rotation3::from_euler_angles(r[0], r[1], r[2])
}

/// A frame orientation given as `rpy` or as a rotation matrix (rows), not both (default
/// identity). A matrix must be finite and orthonormal with determinant +1 within
/// [`ROTATION_TOLERANCE`]; it is returned as the nearest rotation. Faults name `section`'s
/// `rpy` or `rotation`.
pub fn orientation(
    section: &Section,
    rpy_given: Option<[f64; 3]>,
    rotation: Option<[[f64; 3]; 3]>,
) -> Checked<Rotation3<f64>> {
    let key = |k: &str| Key::new(section.clone(), k);
    match (rpy_given, rotation) {
        (Some(_), Some(_)) => Err(Fault::field(
            key("rotation"),
            "give rpy or rotation, not both",
        )),
        (Some(r), None) => Ok(rpy(r)),
        (None, None) => Ok(Rotation3::identity()),
        (None, Some(rows)) => {
            let r = Matrix3::from_fn(|i, j| rows[i][j]);
            if r.iter().any(|x| !x.is_finite()) {
                return Err(Fault::field(key("rotation"), "has a non-finite entry"));
            }
            let deviation = (r.transpose() * r - Matrix3::identity()).amax();
            let det = r.determinant();
            if deviation > ROTATION_TOLERANCE || (det - 1.0).abs() > ROTATION_TOLERANCE {
                return Err(Fault::field(
                    key("rotation"),
                    format!("is not a rotation: |R^T R - I| = {deviation:.3e}, det = {det:.6}"),
                ));
            }
            Ok(Rotation3::from_matrix(&r))
        }
    }
}

/// A square `n × n` matrix from a scenario matrix: a number times the identity, a
/// diagonal of `n` values, or `n` rows of `n` values.
///
/// # Errors
/// The message when the size is not `n`.
pub fn square(spec: &MatrixSpec, n: usize) -> Result<DMatrix<f64>, String> {
    Ok(match spec {
        MatrixSpec::Scalar(x) => DMatrix::from_diagonal_element(n, n, *x),
        MatrixSpec::Diagonal(d) => {
            if d.len() != n {
                return Err(format!("has {} values, expected {n}", d.len()));
            }
            DMatrix::from_diagonal(&DVector::from_column_slice(d))
        }
        MatrixSpec::Full(rows) => {
            if rows.len() != n || rows.iter().any(|r| r.len() != n) {
                return Err(format!("must be {n} rows of {n} values"));
            }
            DMatrix::from_fn(n, n, |r, c| rows[r][c])
        }
    })
}

/// [`square`], the fault naming `key`.
pub fn square_at(spec: &MatrixSpec, n: usize, key: Key) -> Checked<DMatrix<f64>> {
    square(spec, n).map_err(|m| Fault::field(key, m))
}

/// A target: the rows (all `l` when absent), the compliance over them (its size follows
/// from the rows), the weights. Faults name `section`'s keys.
fn target(
    section: &Section,
    rows: &Option<Vec<usize>>,
    compliance: &MatrixSpec,
    weight: &Option<Vec<f64>>,
    l: usize,
) -> Checked<TargetSpec> {
    let n = rows.as_ref().map_or(l, Vec::len);
    Ok(TargetSpec {
        compliance: square_at(compliance, n, Key::new(section.clone(), "compliance"))?,
        rows: rows.clone(),
        weights: weight.as_ref().map(|w| DVector::from_column_slice(w)),
    })
}

/// The obstacle `o`, the `index`-th: exactly one shape, at `xyz`, `rpy`; a mesh path is
/// resolved by `path`.
pub fn obstacle(
    index: usize,
    o: &ObstacleSection,
    path: &dyn Fn(&Path) -> PathBuf,
) -> Checked<Obstacle> {
    let name = obstacle_name(index, o);
    let section = Section::Obstacle {
        index,
        name: name.clone(),
    };
    let shapes = [
        o.mesh.is_some(),
        o.cuboid.is_some(),
        o.sphere.is_some(),
        o.cylinder.is_some(),
        o.capsule.is_some(),
    ];
    if shapes.iter().filter(|g| **g).count() != 1 {
        return Err(Fault::field(
            Key::section(section),
            "needs exactly one of mesh, box, sphere, cylinder, capsule",
        ));
    }
    if o.scale.is_some() && o.mesh.is_none() {
        return Err(Fault::field(
            Key::new(section, "scale"),
            "applies only to a mesh",
        ));
    }
    let shape = if let Some(mesh) = &o.mesh {
        ObstacleShape::Mesh {
            path: path(mesh),
            scale: Vector3::from(o.scale.unwrap_or([1.0; 3])),
        }
    } else if let Some(size) = o.cuboid {
        ObstacleShape::Box {
            size: Vector3::from(size),
        }
    } else if let Some(radius) = o.sphere {
        ObstacleShape::Sphere { radius }
    } else if let Some([radius, length]) = o.cylinder {
        ObstacleShape::Cylinder { radius, length }
    } else if let Some([radius, length]) = o.capsule {
        ObstacleShape::Capsule { radius, length }
    } else {
        unreachable!("exactly one shape was given")
    };
    Ok(Obstacle::new(name, shape).at(Vector3::from(o.xyz), Vector3::from(o.rpy)))
}

/// A kinematics error of loading the robot or building the chain, with the field that
/// named what failed: `[robot] urdf` for a URDF that cannot be read, `[robot] base` or
/// `tip` for an unknown link (or a base that is not above the tip), the joint's key of
/// `[state] q` for an unknown joint or one the chain cannot lock. Errors inside the URDF
/// name their own file and line, and get no key.
pub fn kinematics_fault(e: kinematics::Error, robot: &crate::file::RobotSection) -> Fault {
    use kinematics::Error as K;
    let key = match &e {
        K::Io { .. } => Some(Key::new(Section::Robot, "urdf")),
        K::UnknownLink { name, .. } if *name == robot.base => {
            Some(Key::new(Section::Robot, "base"))
        }
        K::UnknownLink { name, .. } if *name == robot.tip => Some(Key::new(Section::Robot, "tip")),
        K::NotAncestor { .. } => Some(Key::new(Section::Robot, "base")),
        K::UnknownJoint { name, .. } | K::CannotLock { joint: name, .. } => {
            Some(Key::new(Section::State, &format!("q.{name}")))
        }
        K::Input(_) => Some(Key::new(Section::State, "q")),
        _ => None,
    };
    Fault::Kinematics(Box::new(e), key)
}

/// A geometry error of building the scene, with the obstacle's field at fault: its
/// shape's key for a size or mesh error (`scale` for a mesh's scale), `xyz` or `rpy` for
/// a non-finite pose. Errors of link shapes (from the URDF) get no key.
pub fn geometry_fault(e: geometry::Error, obstacles: &[ObstacleSection]) -> Fault {
    use geometry::Error as G;
    let at = |name: &str, key: &dyn Fn(&ObstacleSection) -> &'static str| {
        obstacles
            .iter()
            .enumerate()
            .find(|(i, o)| obstacle_name(*i, o) == name)
            .map(|(index, o)| {
                let section = Section::Obstacle {
                    index,
                    name: name.to_owned(),
                };
                Key::new(section, key(o))
            })
    };
    let obstacle = |element: &str| {
        element
            .strip_prefix("obstacle '")
            .and_then(|s| s.strip_suffix('\''))
            .map(str::to_owned)
    };
    let key = match &e {
        G::NonFinitePose { obstacle, what } => {
            let what: &'static str = what;
            at(obstacle, &|_| what)
        }
        G::InvalidSize { element, what, .. } => obstacle(element).and_then(|name| {
            let scale = what.contains("scale");
            at(&name, &|o| if scale { "scale" } else { shape_key(o) })
        }),
        G::MeshRead { element, .. }
        | G::EmptyMesh { element, .. }
        | G::NonFiniteVertex { element, .. }
        | G::BadTriangle { element, .. } => {
            obstacle(element).and_then(|name| at(&name, &|_| "mesh"))
        }
        _ => None,
    };
    Fault::Geometry(Box::new(e), key)
}

/// The key of an obstacle's shape as the file writes it.
fn shape_key(o: &ObstacleSection) -> &'static str {
    if o.mesh.is_some() {
        "mesh"
    } else if o.cuboid.is_some() {
        "box"
    } else if o.sphere.is_some() {
        "sphere"
    } else if o.cylinder.is_some() {
        "cylinder"
    } else {
        "capsule"
    }
}

/// An obstacle's name: given, or `obstacle<i>` (1-based).
pub fn obstacle_name(index: usize, o: &ObstacleSection) -> String {
    o.name
        .clone()
        .unwrap_or_else(|| format!("obstacle{}", index + 1))
}

/// The controller's inputs, as a scenario's sections (or the Python `Controller(...)`
/// arguments, which are the same sections) give them.
#[derive(Debug, Clone, Copy)]
pub struct ControllerSpec<'a> {
    /// The task space.
    pub space: TaskSpace,
    /// The contact point in the tip link's frame \[m\] (`[robot] tip_point`).
    pub tip_point: [f64; 3],
    /// The task frame's orientation as rpy (`[task] rpy`) \[rad\].
    pub rpy: Option<[f64; 3]>,
    /// ... or as a rotation matrix (`[task] rotation`).
    pub rotation: Option<[[f64; 3]; 3]>,
    /// `[contact]`.
    pub contact: &'a ContactSection,
    /// `[[point]]`s.
    pub points: &'a [PointSection],
    /// `[object] compliance`.
    pub object: Option<&'a MatrixSpec>,
    /// `[[obstacle]]`s.
    pub obstacles: &'a [ObstacleSection],
    /// `[obstacle_policy]`.
    pub policy: Option<&'a PolicySection>,
    /// `[solver]`.
    pub solver: &'a SolverSection,
    /// The controller's `B_j` when given as a matrix (`[simulation] damping`).
    pub damping: Option<&'a MatrixSpec>,
    /// Gravity for the controller's gravity compensation \[m/s^2\].
    pub gravity_compensation: Option<[f64; 3]>,
    /// `[command]`.
    pub command: &'a CommandSection,
    /// Whether obstacles without a policy are allowed (a scenario reports their distances;
    /// a Python controller needs a policy).
    pub obstacles_without_policy: bool,
}

/// What [`control_model`] builds.
#[derive(Debug, Clone)]
pub struct Built {
    /// The controller's model.
    pub model: ControlModel,
    /// The obstacles' scene (`None` without obstacles), shared with the controller's
    /// model (and the contact's): built once, never copied.
    pub scene: Option<Arc<Scene>>,
    /// Warnings (the scene's, points carried beyond locked joints).
    pub warnings: Vec<String>,
}

/// The controller's model of `spec` on `chain` of `robot` (a `&Chain`, copied, or an
/// `Arc` of one, shared), every input checked (sizes, ranges, names, the compliances'
/// definiteness by `multipoint-control`); mesh paths resolved by `path`.
///
/// # Errors
/// A [`Fault`] naming the field.
pub fn control_model(
    robot: &Robot,
    chain: impl Into<Arc<Chain>>,
    spec: &ControllerSpec<'_>,
    path: &dyn Fn(&Path) -> PathBuf,
) -> Checked<Built> {
    let chain: Arc<Chain> = chain.into();
    let (space, l) = (spec.space, spec.space.dim());
    let c = spec.contact;
    let mut builder = ControlModel::builder(Arc::clone(&chain), space).contact(
        Vector3::from(spec.tip_point),
        orientation(&Section::Task, spec.rpy, spec.rotation)?,
        target(&Section::Contact, &c.rows, &c.compliance, &c.weight, l)?,
    );
    for (index, p) in spec.points.iter().enumerate() {
        let section = Section::Point {
            index,
            name: p.name.clone(),
        };
        builder = builder.point(
            p.name.clone(),
            p.link.clone(),
            Vector3::from(p.offset),
            orientation(&section, p.rpy, p.rotation)?,
            target(&section, &p.rows, &p.compliance, &p.weight, l)?,
        );
    }
    if let Some(o) = spec.object {
        builder =
            builder.object_compliance(square_at(o, l, Key::new(Section::Object, "compliance"))?);
    }
    let mut warnings = Vec::new();
    let scene = if spec.obstacles.is_empty() {
        None
    } else {
        let list = spec
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, o)| obstacle(i, o, path))
            .collect::<Checked<Vec<_>>>()?;
        let scene =
            Scene::new(robot, &chain, &list).map_err(|e| geometry_fault(e, spec.obstacles))?;
        warnings.extend(
            scene
                .warnings()
                .iter()
                .map(|w| format!("{}: {}", w.element, w.message)),
        );
        Some(Arc::new(scene))
    };
    let policy_key = |k: &str| Key::new(Section::ObstaclePolicy, k);
    match (spec.policy, &scene) {
        (Some(_), None) => {
            return Err(Fault::field(
                Key::section(Section::ObstaclePolicy),
                "is given but there is no [[obstacle]]",
            ));
        }
        (None, Some(_)) if !spec.obstacles_without_policy => {
            return Err(Fault::field(
                Key::section(Section::ObstaclePolicy),
                "is missing: obstacles need a policy (within, compliance, ...) to choose points",
            ));
        }
        (Some(p), Some(scene)) => {
            let mut rule = ObstaclePolicy::new(p.within, space);
            if let Some(margin) = p.margin {
                rule.margin = margin;
            }
            rule.check().map_err(|e| match e {
                control::Error::InvalidPolicy { what, value } => Fault::field(
                    policy_key(what),
                    format!("must be finite and non-negative, got {value}"),
                ),
                other => Fault::Control(other),
            })?;
            let t = target(
                &Section::ObstaclePolicy,
                &p.rows,
                &p.compliance,
                &p.weight,
                l,
            )?;
            builder = builder.obstacles(Arc::clone(scene), rule, t);
        }
        (None, _) => {}
    }
    let mut options = Options::default();
    if let Some(t) = spec.solver.rank_tolerance {
        options.rank_tolerance = t;
    }
    options.null_space_stiffness = spec.solver.null_space_stiffness;
    builder = builder
        .method(spec.solver.method.unwrap_or(Method::Paper))
        .options(options);
    if let Some(d) = spec.damping {
        builder = builder.damping(square_at(
            d,
            chain.nq(),
            Key::new(Section::Simulation, "damping"),
        )?);
    }
    if let Some(g) = spec.gravity_compensation {
        builder = builder.gravity_compensation(Vector3::from(g));
    }
    let robot_options = crate::command::robot_options(spec.command)
        .map_err(|(key, message)| Fault::field(Key::new(Section::Command, &key), message))?;
    let model = builder.robot(robot_options).build().map_err(|e| match e {
        control::Error::Field { field, message } => Fault::Field(key_of(&field, spec), message),
        other => Fault::Control(other),
    })?;
    warnings.extend(crate::obstacles::beyond_tip(robot, &model));
    Ok(Built {
        model,
        scene,
        warnings,
    })
}

/// The scenario key a controller input came from.
fn key_of(field: &Field, spec: &ControllerSpec<'_>) -> Key {
    let part = |p: &Part| match p {
        Part::Rotation => "rpy",
        other => other.name(),
    };
    let rotation = |given: bool| if given { "rotation" } else { "rpy" };
    match field {
        Field::Contact(Part::Offset) => Key::new(Section::Robot, "tip_point"),
        Field::Contact(Part::Rotation) => {
            Key::new(Section::Task, rotation(spec.rotation.is_some()))
        }
        Field::Contact(Part::Link) => Key::new(Section::Robot, "tip"),
        Field::Contact(p) => Key::new(Section::Contact, part(p)),
        Field::Point { name, part: p } => {
            let index = spec.points.iter().position(|q| &q.name == name);
            let section = Section::Point {
                index: index.unwrap_or(0),
                name: name.clone(),
            };
            let given = index.is_some_and(|i| spec.points[i].rotation.is_some());
            match p {
                Part::Rotation => Key::new(section, rotation(given)),
                Part::Name => Key::new(section, "name"),
                p => Key::new(section, part(p)),
            }
        }
        Field::Object => Key::new(Section::Object, "compliance"),
        Field::ObstaclePolicy(p) => Key::new(Section::ObstaclePolicy, part(p)),
        Field::Damping => Key::new(Section::Simulation, "damping"),
        Field::Gravity => Key::new(Section::Simulation, "gravity"),
        Field::Options => Key::section(Section::Solver),
        Field::Chain => Key::section(Section::Robot),
        Field::Robot => Key::section(Section::Command),
        _ => Key::section(Section::Robot),
    }
}

/// `[simulation]`'s own settings, checked at load: `dt` and `duration`, the keys that
/// apply only with modal damping, gravity.
///
/// # Errors
/// A [`Fault`] naming the key.
pub fn check_simulation(sim: &SimulationSection) -> Checked<()> {
    let key = |k: &str| Key::new(Section::Simulation, k);
    // The simulation's own checks, run when the file is read.
    let dt = sim.dt.unwrap_or(crate::simulate::DEFAULT_DT);
    simulation::check_step(dt).map_err(|e| Fault::field(key("dt"), e.to_string()))?;
    simulation::check_duration(sim.duration)
        .map_err(|e| Fault::field(key("duration"), e.to_string()))?;
    if !matches!(sim.damping, Some(crate::file::DampingSpec::Modal)) {
        for (k, given) in [
            ("damping_ratio", sim.damping_ratio.is_some()),
            ("free_mode_rate", sim.free_mode_rate.is_some()),
        ] {
            if given {
                return Err(Fault::field(
                    key(k),
                    "applies only with damping = \"modal\"",
                ));
            }
        }
    }
    if let Some(g) = sim.gravity
        && g.iter().any(|x| !x.is_finite())
    {
        return Err(Fault::field(key("gravity"), "must be 3 finite values"));
    }
    Ok(())
}

/// `[simulation] object_removed`, checked at load: only with an `[object]` (`object`);
/// each entry's `from` finite and not negative, its `until` after it; the entries in time
/// order, not overlapping.
///
/// # Errors
/// A [`Fault`] naming `[simulation] object_removed` and the entry (`#2`, 1-based).
pub fn check_object_removed(sim: &SimulationSection, object: bool) -> Checked<()> {
    check_removal(&sim.object_removed, object)
        .map_err(|message| Fault::field(Key::new(Section::Simulation, "object_removed"), message))
}

/// [`check_object_removed`]'s rule: an object to remove, then the simulation's
/// [`simulation::check_removal`].
fn check_removal(removed: &[crate::file::RemovalSection], object: bool) -> Result<(), String> {
    if !removed.is_empty() && !object {
        return Err("applies only with an [object] (there is nothing to remove)".into());
    }
    let intervals: Vec<[f64; 2]> = removed.iter().map(|r| r.interval()).collect();
    simulation::check_removal(&intervals)
}

/// The `[[simulation.force]]`s, checked at load: each at a point the controller has
/// (`contact`, a `[[point]]`, or an obstacle's `near_<name>`), with `l` finite values and a
/// finite start.
///
/// # Errors
/// A [`Fault`] naming the force and key.
pub fn check_forces(sim: &SimulationSection, model: &ControlModel) -> Checked<()> {
    let l = model.space().dim();
    for (index, f) in sim.forces.iter().enumerate() {
        let key = |k: &str| {
            Key::new(
                Section::Force {
                    index,
                    at: f.at.clone(),
                },
                k,
            )
        };
        let known = model.contact().name == f.at
            || model.points().iter().any(|p| p.name == f.at)
            || model.obstacles().is_some_and(|o| o.names.contains(&f.at));
        if !known {
            return Err(Fault::field(
                key("at"),
                format!("no point is named '{}'", f.at),
            ));
        }
        if f.value.len() != l || f.value.iter().any(|v| !v.is_finite()) {
            return Err(Fault::field(
                key("value"),
                format!("must be {l} finite values (the task dimension)"),
            ));
        }
        if !f.start.is_finite() {
            return Err(Fault::field(
                key("start"),
                format!("must be finite, got {}", f.start),
            ));
        }
    }
    Ok(())
}

/// The controller's inputs of a scenario file: `[robot] tip_point`, `[task]`, `[contact]`,
/// `[[point]]`, `[object] compliance`, `[[obstacle]]`, `[obstacle_policy]`, `[solver]`,
/// `[simulation] damping` (a matrix) and gravity compensation, `[command]`.
pub fn of_file(file: &ScenarioFile) -> ControllerSpec<'_> {
    let sim = file.simulation.as_ref();
    ControllerSpec {
        space: file.task.space,
        tip_point: file.robot.tip_point,
        rpy: file.task.rpy,
        rotation: file.task.rotation,
        contact: &file.contact,
        points: &file.points,
        object: file.object.as_ref().map(|o| &o.compliance),
        obstacles: &file.obstacles,
        policy: file.obstacle_policy.as_ref(),
        solver: &file.solver,
        damping: sim.and_then(|s| match &s.damping {
            Some(DampingSpec::Matrix(m)) => Some(m),
            _ => None,
        }),
        gravity_compensation: sim.and_then(|s| s.gravity.filter(|_| s.gravity_compensation)),
        command: &file.command,
        obstacles_without_policy: true,
    }
}

/// The object spring of `model` at its contact frame, with the file's damper
/// (`[object] damping`, l × l); `None` without an object.
///
/// # Errors
/// A [`Fault`] naming `[object] compliance` or `[object] damping`.
pub fn object(model: &ControlModel, file: &ScenarioFile) -> Checked<Option<Object>> {
    let Some(k_o) = model.object_stiffness() else {
        return Ok(None);
    };
    let key = |k: &str| Key::new(Section::Object, k);
    let c = model.contact();
    let mut object = Object::new(c.frame.point, c.frame.rotation, model.space(), k_o.clone())
        .map_err(|e| Fault::field(key("compliance"), e.to_string()))?;
    if let Some(d) = file.object.as_ref().and_then(|o| o.damping.as_ref()) {
        let d = square_at(d, model.space().dim(), key("damping"))?;
        object = object
            .with_damping(d)
            .map_err(|e| Fault::field(key("damping"), e.to_string()))?;
    }
    Ok(Some(object))
}

/// The contact between the links and the obstacles of `scene`, with `[simulation]`'s
/// `contact_stiffness` and `contact_damping` (built also when `contact = false`, so the
/// settings are checked and a caller may switch it on); `None` without obstacles. `chain`
/// a `&Chain` (copied) or an `Arc` of one (shared).
///
/// # Errors
/// A [`Fault`] naming the setting out of range.
pub fn contact(
    chain: impl Into<Arc<Chain>>,
    scene: Option<&Arc<Scene>>,
    sim: Option<&SimulationSection>,
) -> Checked<Option<ContactModel>> {
    let Some(scene) = scene else {
        return Ok(None);
    };
    let stiffness = sim
        .and_then(|s| s.contact_stiffness)
        .unwrap_or(contact::DEFAULT_STIFFNESS);
    let damping = sim
        .and_then(|s| s.contact_damping)
        .unwrap_or(contact::DEFAULT_DAMPING);
    ContactModel::new(chain, Arc::clone(scene), stiffness, damping)
        .map(Some)
        .map_err(|e| {
            let key = match &e {
                contact::Error::InvalidSetting { what, .. } if what.contains("stiffness") => {
                    "contact_stiffness"
                }
                contact::Error::InvalidSetting { .. } => "contact_damping",
                _ => return Fault::field(Key::section(Section::Simulation), e.to_string()),
            };
            Fault::field(Key::new(Section::Simulation, key), e.to_string())
        })
}
