//! [`ControlModel`]: everything about the controller that does not change while it runs,
//! validated once by [`ControlModelBuilder::build`].

use nalgebra::{DMatrix, DVector, Rotation3, Vector3};

use std::sync::Arc;

use geometry::Scene;
use kinematics::{Chain, LinkPoint, TaskSpace};
use solver::{Method, Options, Problem, Target};
use virtual_arm::{PointFrame, Rows};

use crate::error::{Error, Field, Part, Result};
use crate::robot::RobotOptions;
use crate::select::ObstaclePolicy;

/// The name of the contact point (the last point, on the chain's tip).
pub const CONTACT: &str = "contact";

/// The prefix of the name of a point chosen near an obstacle: `near_<obstacle>`.
pub const NEAR: &str = "near_";

/// What a point should feel: a target compliance over the rows of its frame it targets,
/// and the weights of those rows (the inputs of [`solver::Target`], before validation).
#[derive(Debug, Clone, PartialEq)]
pub struct TargetSpec {
    /// `C*_h` over the targeted rows (k x k, symmetric positive definite)
    /// [m/N, rad/(N m)].
    pub compliance: DMatrix<f64>,
    /// The targeted rows of the point's frame, in order; `None`: all l rows.
    pub rows: Option<Vec<usize>>,
    /// One weight per targeted row (`W`, nonzero) [-]; `None`: all 1.
    pub weights: Option<DVector<f64>>,
}

impl TargetSpec {
    /// A target of this compliance over all rows, unit weights.
    pub fn new(compliance: DMatrix<f64>) -> Self {
        TargetSpec {
            compliance,
            rows: None,
            weights: None,
        }
    }

    /// A diagonal target compliance, one value per targeted row.
    pub fn diagonal(compliance: &[f64]) -> Self {
        TargetSpec::new(DMatrix::from_diagonal(&DVector::from_column_slice(
            compliance,
        )))
    }

    /// Targets only these rows of the point's frame.
    pub fn rows(mut self, rows: &[usize]) -> Self {
        self.rows = Some(rows.to_vec());
        self
    }

    /// With these weights.
    pub fn weights(mut self, weights: DVector<f64>) -> Self {
        self.weights = Some(weights);
        self
    }

    /// Checks the spec into the point's targeted rows and solver target; errors name
    /// `field(part)`.
    fn check(&self, space: TaskSpace, field: &dyn Fn(Part) -> Field) -> Result<(Rows, Target)> {
        let bad = |part: Part, message: String| Error::Field {
            field: field(part),
            message,
        };
        let rows = match &self.rows {
            Some(rows) => Rows::new(rows, space).map_err(|e| bad(Part::Rows, e.to_string()))?,
            None => Rows::all(space),
        };
        let k = rows.len();
        if self.compliance.shape() != (k, k) {
            return Err(bad(
                Part::Compliance,
                format!(
                    "is {} x {}, expected {k} x {k} (one row per targeted row)",
                    self.compliance.nrows(),
                    self.compliance.ncols()
                ),
            ));
        }
        let weights = self
            .weights
            .clone()
            .unwrap_or_else(|| DVector::from_element(k, 1.0));
        let target = Target::new(self.compliance.clone(), weights).map_err(|e| {
            let part = match e {
                solver::Error::SingularWeight { .. }
                | solver::Error::NonFinite { what: "weights" }
                | solver::Error::Dimension {
                    what: "weights", ..
                } => Part::Weight,
                _ => Part::Compliance,
            };
            bad(part, e.to_string())
        })?;
        Ok((rows, target))
    }
}

/// A point of the controller: its name, where it is, and what it should feel.
#[derive(Debug, Clone)]
pub struct Point {
    /// Its name (`contact` for the contact, `near_<obstacle>` for chosen points).
    pub name: String,
    /// Where it is and which rows of its frame are targeted.
    pub frame: PointFrame,
    /// Its validated target.
    pub target: Target,
}

/// The obstacles of a controller: the scene (link shapes and obstacles), the selection
/// rule, and what every point chosen near an obstacle should feel.
#[derive(Debug, Clone)]
pub struct Obstacles {
    /// The link shapes and obstacles (their poses at build time; a tick uses the poses
    /// set on the data), shared: a clone of the model, the contact and the simulator's
    /// narrow phase hold the same scene, BVHs included.
    pub scene: Arc<Scene>,
    /// Which links get a point (`within`, hysteresis, frame rule).
    pub policy: ObstaclePolicy,
    /// The targeted rows of a chosen point's frame (first axis toward the obstacle).
    pub rows: Rows,
    /// The target of a chosen point.
    pub target: Target,
    /// `near_<obstacle>`, per obstacle.
    pub names: Vec<String>,
}

/// The controller's model (Pinocchio-style: built once, immutable, shared by any number
/// of [`ControlData`](crate::ControlData)): the chain, the task space, the explicit
/// virtual end-points and the contact with their targets, the object, the obstacles and
/// their policy, the method and solver options, and the gains of eq. (32) (`B_j`, gravity
/// compensation). Also the solver [`Problem`] of every number of obstacle points a tick can
/// meet, validated once.
#[derive(Debug, Clone)]
pub struct ControlModel {
    /// Shared with the dynamics and contact models of a run: cloning the model copies no
    /// chain.
    pub(crate) chain: Arc<Chain>,
    pub(crate) space: TaskSpace,
    pub(crate) points: Vec<Point>,
    pub(crate) contact: Point,
    pub(crate) object_compliance: Option<DMatrix<f64>>,
    pub(crate) object_stiffness: Option<DMatrix<f64>>,
    pub(crate) obstacles: Option<Obstacles>,
    pub(crate) method: Method,
    pub(crate) options: Options,
    pub(crate) damping: DMatrix<f64>,
    pub(crate) gravity: Option<(Vector3<f64>, dynamics::Model)>,
    /// `problems[k]`: the explicit points, k obstacle points, the contact.
    pub(crate) problems: Vec<Problem>,
    /// What a real robot needs of the command (issue 16).
    pub(crate) robot: RobotOptions,
    /// Per joint: the torque limit (`inf`: none) [N m or N].
    pub(crate) torque_limits: Vec<f64>,
    /// Per joint: the URDF position limits `(lower, upper)` (`None`: continuous or none).
    pub(crate) position_limits: Vec<Option<(f64, f64)>>,
}

/// An explicit point as given to the builder, before [`ControlModelBuilder::build`] checks it.
#[derive(Debug, Clone)]
struct PointInput {
    name: String,
    link: String,
    offset: Vector3<f64>,
    rotation: Rotation3<f64>,
    target: TargetSpec,
}

/// Builds a [`ControlModel`]; [`ControlModelBuilder::build`] checks every input and names
/// the one at fault.
#[derive(Debug, Clone)]
pub struct ControlModelBuilder {
    chain: Arc<Chain>,
    space: TaskSpace,
    contact: Option<(Vector3<f64>, Rotation3<f64>, TargetSpec)>,
    points: Vec<PointInput>,
    object_compliance: Option<DMatrix<f64>>,
    obstacles: Option<(Arc<Scene>, ObstaclePolicy, TargetSpec)>,
    method: Method,
    options: Options,
    damping: Option<DMatrix<f64>>,
    gravity: Option<Vector3<f64>>,
    robot: RobotOptions,
}

impl ControlModel {
    /// A builder for a controller of `chain` in the task space `space`: `chain` a
    /// [`Chain`] or an `Arc` of one to share (not copy) with the dynamics and the contact.
    pub fn builder(chain: impl Into<Arc<Chain>>, space: TaskSpace) -> ControlModelBuilder {
        ControlModelBuilder {
            chain: chain.into(),
            space,
            contact: None,
            points: Vec::new(),
            object_compliance: None,
            obstacles: None,
            method: Method::Paper,
            options: Options::default(),
            damping: None,
            gravity: None,
            robot: RobotOptions::default(),
        }
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The chain, shared (for the run's dynamics and contact models).
    pub fn shared_chain(&self) -> &Arc<Chain> {
        &self.chain
    }

    /// The task space (l = 3 planar, 6 spatial).
    pub fn space(&self) -> TaskSpace {
        self.space
    }

    /// Number of joints m.
    pub fn dof(&self) -> usize {
        self.chain.nq()
    }

    /// The explicit virtual end-points, in stacking order (chosen obstacle points follow
    /// them, then the contact).
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// The contact point.
    pub fn contact(&self) -> &Point {
        &self.contact
    }

    /// `C_o` (l x l), if there is an object.
    pub fn object_compliance(&self) -> Option<&DMatrix<f64>> {
        self.object_compliance.as_ref()
    }

    /// `K_o = C_o^-1` (l x l), if there is an object.
    pub fn object_stiffness(&self) -> Option<&DMatrix<f64>> {
        self.object_stiffness.as_ref()
    }

    /// The obstacles, if any.
    pub fn obstacles(&self) -> Option<&Obstacles> {
        self.obstacles.as_ref()
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The solver options.
    pub fn options(&self) -> Options {
        self.options
    }

    /// `B_j` (m x m) [N m s/rad or N s/m].
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.damping
    }

    /// The gravity compensated by the controller [m/s^2, base frame], if any.
    pub fn gravity(&self) -> Option<&Vector3<f64>> {
        self.gravity.as_ref().map(|(g, _)| g)
    }

    /// The solver problem with `obstacle_points` chosen points (the explicit points, those,
    /// the contact).
    ///
    /// # Panics
    /// If `obstacle_points` exceeds the number of obstacles (at most one point each).
    pub fn problem(&self, obstacle_points: usize) -> &Problem {
        &self.problems[obstacle_points]
    }

    /// The most obstacle points a tick can meet (one per obstacle).
    pub fn max_obstacle_points(&self) -> usize {
        self.problems.len() - 1
    }

    /// The most target rows a tick can meet.
    pub fn max_rows(&self) -> usize {
        self.problems.last().map_or(0, solver::Problem::target_rows)
    }

    /// The same model solved by another method (everything else, validated, unchanged).
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// The robot options (transition, tank, limits, contact, self-motion).
    pub fn robot(&self) -> &RobotOptions {
        &self.robot
    }

    /// Per joint, the torque limit the command saturates at (`inf`: none) [N m or N].
    pub fn torque_limits(&self) -> &[f64] {
        &self.torque_limits
    }

    /// The same model with other robot options.
    ///
    /// # Errors
    /// [`Error::Field`] on [`Field::Robot`] for options out of range.
    pub fn with_robot(mut self, robot: RobotOptions) -> Result<Self> {
        self.torque_limits = robot.check(&self.chain)?;
        self.robot = robot;
        Ok(self)
    }

    /// The same model with another joint damping `B_j` (m × m) [N m s/rad or N s/m], e.g.
    /// [`crate::modal_damping`]'s.
    ///
    /// # Errors
    /// [`Error::Field`] on [`Field::Damping`] for a matrix that is not m × m or not
    /// finite.
    pub fn with_damping(mut self, damping: DMatrix<f64>) -> Result<Self> {
        check_damping(&damping, self.dof())?;
        self.damping = damping;
        Ok(self)
    }

    /// The same model with another object compliance `C_o` (l × l) [m/N, rad/(N m)]: a
    /// stiffer or softer object in a design study. Everything else, validated, is kept;
    /// the solver problems are rebuilt with the new `K_o = C_o^-1`.
    ///
    /// # Errors
    /// [`Error::Field`] on [`Field::Object`] for a model without an object, or a
    /// compliance not l × l symmetric positive definite.
    pub fn with_object_compliance(mut self, compliance: DMatrix<f64>) -> Result<Self> {
        if self.object_compliance.is_none() {
            return Err(Error::Field {
                field: Field::Object,
                message: "is not given: the model has no object to change".into(),
            });
        }
        let (m, l) = (self.dof(), self.space.dim());
        let k = object_stiffness(&compliance, l)?;
        self.problems = problems(
            m,
            l,
            &self.points,
            &self.contact,
            self.obstacles.as_ref(),
            Some(&k),
            self.options,
        )?;
        self.object_compliance = Some(compliance);
        self.object_stiffness = Some(k);
        Ok(self)
    }

    /// The points of a tick that chose `chosen` near obstacles, in stacking order: the
    /// explicit points, the chosen ones (named [`ControlModel::obstacle_point_name`], with
    /// the policy's target), the contact. For reports; a tick itself does not allocate.
    pub fn points_at(&self, chosen: &[crate::SelectedPoint]) -> Vec<Point> {
        let mut points = self.points.clone();
        if let Some(o) = &self.obstacles {
            points.extend(chosen.iter().map(|c| Point {
                name: o.names[c.obstacle].clone(),
                frame: PointFrame {
                    point: LinkPoint::new(c.link, c.offset),
                    rotation: c.rotation,
                    rows: o.rows,
                },
                target: o.target.clone(),
            }));
        }
        points.push(self.contact.clone());
        points
    }

    /// The name of the point chosen near obstacle `obstacle`.
    ///
    /// # Panics
    /// For an obstacle index the model does not have.
    pub fn obstacle_point_name(&self, obstacle: usize) -> &str {
        let o = self.obstacles.as_ref().expect("the model has obstacles");
        &o.names[obstacle]
    }
}

impl ControlModelBuilder {
    /// The contact point on the chain's tip, at `offset` in the tip link's frame \[m\], with
    /// the task frame `rotation` (relative to the base), and its target.
    pub fn contact(
        mut self,
        offset: Vector3<f64>,
        rotation: Rotation3<f64>,
        target: TargetSpec,
    ) -> Self {
        self.contact = Some((offset, rotation, target));
        self
    }

    /// An explicit virtual end-point named `name` on link `link` at `offset` in the link's
    /// frame \[m\], its frame `rotation` relative to the base, and its target (points are
    /// stacked in the order they are added).
    pub fn point(
        mut self,
        name: impl Into<String>,
        link: impl Into<String>,
        offset: Vector3<f64>,
        rotation: Rotation3<f64>,
        target: TargetSpec,
    ) -> Self {
        self.points.push(PointInput {
            name: name.into(),
            link: link.into(),
            offset,
            rotation,
            target,
        });
        self
    }

    /// A compliant task object at the contact, `C_o` (l x l, symmetric positive definite,
    /// in the task frame) [m/N, rad/(N m)].
    pub fn object_compliance(mut self, compliance: DMatrix<f64>) -> Self {
        self.object_compliance = Some(compliance);
        self
    }

    /// Obstacles whose distances pick virtual end-points by `policy`, each chosen point
    /// with `target` (in its frame: first axis toward the obstacle). `scene` is a
    /// [`Scene`] or an `Arc` of one to share (not copy) with the contact and the simulator.
    pub fn obstacles(
        mut self,
        scene: impl Into<Arc<Scene>>,
        policy: ObstaclePolicy,
        target: TargetSpec,
    ) -> Self {
        self.obstacles = Some((scene.into(), policy, target));
        self
    }

    /// The method (default [`Method::Paper`]).
    pub fn method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// The solver options (default [`Options::default`]).
    pub fn options(mut self, options: Options) -> Self {
        self.options = options;
        self
    }

    /// The joint damping `B_j` of eq. (32) (m x m) [N m s/rad or N s/m]; default zero.
    pub fn damping(mut self, damping: DMatrix<f64>) -> Self {
        self.damping = Some(damping);
        self
    }

    /// What a real robot needs of the command: the stiffness transition and start ramp,
    /// the energy tank, torque and position limits, the contact state, the self-motion
    /// stiffness ([`RobotOptions`]; default [`RobotOptions::default`]).
    pub fn robot(mut self, robot: RobotOptions) -> Self {
        self.robot = robot;
        self
    }

    /// Adds the gravity torque `g(q)` for `gravity` [m/s^2, base frame] to eq. (32), from
    /// the chain's URDF inertias.
    pub fn gravity_compensation(mut self, gravity: Vector3<f64>) -> Self {
        self.gravity = Some(gravity);
        self
    }

    /// Checks every input and builds the model.
    ///
    /// # Errors
    /// [`Error::Field`] naming the input at fault: no contact or no joints, a point on a
    /// link the chain does not carry, a duplicate or reserved name, a non-finite offset,
    /// bad rows, a planar frame that does not rotate about z only, a target compliance of
    /// the wrong size or not symmetric positive definite, a zero weight, an object
    /// compliance not l x l symmetric positive definite, a bad obstacle policy, a damping
    /// not m x m or not finite, a non-finite gravity, bad solver options.
    pub fn build(self) -> Result<ControlModel> {
        let space = self.space;
        let (m, l) = (self.chain.nq(), space.dim());
        let bad = |field: Field, message: String| Error::Field { field, message };
        if m == 0 {
            return Err(bad(Field::Chain, "has no movable joint".into()));
        }
        self.options
            .validate()
            .map_err(|e| bad(Field::Options, e.to_string()))?;
        let Some((offset, rotation, spec)) = &self.contact else {
            return Err(bad(Field::Contact(Part::Offset), "is not given".into()));
        };
        let contact = point(
            &self.chain,
            space,
            CONTACT,
            self.chain.tip(),
            *offset,
            *rotation,
            spec,
            &|part| Field::Contact(part),
        )?;
        let names: Vec<String> = match &self.obstacles {
            Some((scene, ..)) => (0..scene.obstacle_count())
                .map(|i| format!("{NEAR}{}", scene.obstacle_name(i)))
                .collect(),
            None => Vec::new(),
        };
        let mut points: Vec<Point> = Vec::with_capacity(self.points.len());
        for PointInput {
            name,
            link,
            offset,
            rotation,
            target: spec,
        } in &self.points
        {
            let field = |part| Field::Point {
                name: name.clone(),
                part,
            };
            if name.is_empty() || name == CONTACT || names.contains(name) {
                return Err(bad(
                    field(Part::Name),
                    format!(
                        "'{name}' is empty or reserved (the contact and the points chosen near obstacles use it)"
                    ),
                ));
            }
            if points.iter().any(|p| &p.name == name) {
                return Err(bad(field(Part::Name), "two points have this name".into()));
            }
            let id = self
                .chain
                .link_id(link)
                .map_err(|e| bad(field(Part::Link), e.to_string()))?;
            points.push(point(
                &self.chain,
                space,
                name,
                id,
                *offset,
                *rotation,
                spec,
                &field,
            )?);
        }
        let (object_compliance, object_stiffness) = match self.object_compliance {
            None => (None, None),
            Some(c) => {
                let k = object_stiffness(&c, l)?;
                (Some(c), Some(k))
            }
        };
        let obstacles = match self.obstacles {
            None => None,
            Some((scene, policy, spec)) => {
                let field = |part| Field::ObstaclePolicy(part);
                policy.check().map_err(|e| {
                    let part = match e {
                        Error::InvalidPolicy { what: "margin", .. } => Part::Margin,
                        _ => Part::Within,
                    };
                    bad(field(part), e.to_string())
                })?;
                if policy.space != space {
                    return Err(bad(
                        field(Part::Rotation),
                        format!(
                            "frames are {} but the controller is {}",
                            policy.space.name(),
                            space.name()
                        ),
                    ));
                }
                let (rows, target) = spec.check(space, &field)?;
                Some(Obstacles {
                    scene,
                    policy,
                    rows,
                    target,
                    names,
                })
            }
        };
        let damping = self.damping.unwrap_or_else(|| DMatrix::zeros(m, m));
        check_damping(&damping, m)?;
        let gravity = match self.gravity {
            None => None,
            Some(g) if g.iter().all(|x| x.is_finite()) => {
                Some((g, dynamics::Model::new(Arc::clone(&self.chain))))
            }
            Some(_) => return Err(bad(Field::Gravity, "has a non-finite entry".into())),
        };
        let torque_limits = self.robot.check(&self.chain)?;
        let position_limits = position_limits(&self.chain);
        let problems = problems(
            m,
            l,
            &points,
            &contact,
            obstacles.as_ref(),
            object_stiffness.as_ref(),
            self.options,
        )?;
        Ok(ControlModel {
            chain: self.chain,
            space,
            points,
            contact,
            object_compliance,
            object_stiffness,
            obstacles,
            method: self.method,
            options: self.options,
            damping,
            gravity,
            problems,
            robot: self.robot,
            torque_limits,
            position_limits,
        })
    }
}

/// Per chain variable, its URDF position range `(lower, upper)` [rad or m], when it has a
/// proper one (none for a continuous joint, a missing limit or `lower >= upper`).
fn position_limits(chain: &Chain) -> Vec<Option<(f64, f64)>> {
    chain
        .variables()
        .iter()
        .map(|v| match (v.kind, v.limit) {
            (kinematics::JointKind::Continuous, _) | (_, None) => None,
            (_, Some(l)) if l.lower < l.upper => Some((l.lower, l.upper)),
            _ => None,
        })
        .collect()
}

/// `K_o = C_o^-1` of an object compliance that must be l x l symmetric positive definite.
fn object_stiffness(c: &DMatrix<f64>, l: usize) -> Result<DMatrix<f64>> {
    let bad = |message: String| Error::Field {
        field: Field::Object,
        message,
    };
    if c.shape() != (l, l) {
        return Err(bad(format!(
            "is {} x {}, expected {l} x {l}",
            c.nrows(),
            c.ncols()
        )));
    }
    solver::object_stiffness(c).map_err(|e| bad(e.to_string()))
}

/// The solver problem of every number of obstacle points a tick can meet: `problems[k]`
/// stacks the explicit points, k obstacle points and the contact.
#[allow(
    clippy::too_many_arguments,
    reason = "the parts of the model a problem stacks, each distinct"
)]
fn problems(
    m: usize,
    l: usize,
    points: &[Point],
    contact: &Point,
    obstacles: Option<&Obstacles>,
    object_stiffness: Option<&DMatrix<f64>>,
    options: Options,
) -> Result<Vec<Problem>> {
    let max_obstacle_points = obstacles.map_or(0, |o| o.scene.obstacle_count());
    let mut problems = Vec::with_capacity(max_obstacle_points + 1);
    for k in 0..=max_obstacle_points {
        let mut targets: Vec<Target> = points.iter().map(|p| p.target.clone()).collect();
        if let Some(o) = obstacles {
            targets.extend(std::iter::repeat_n(o.target.clone(), k));
        }
        targets.push(contact.target.clone());
        let contact_rows = contact.frame.rows.to_vec();
        let problem = Problem::new(m, l, &targets, &contact_rows, object_stiffness, options)
            .map_err(|e| Error::Field {
                field: Field::Object,
                message: e.to_string(),
            })?;
        problems.push(problem);
    }
    Ok(problems)
}

/// Checks that a damping matrix is m × m and finite.
fn check_damping(damping: &DMatrix<f64>, m: usize) -> Result<()> {
    let bad = |message: String| Error::Field {
        field: Field::Damping,
        message,
    };
    if damping.shape() != (m, m) {
        return Err(bad(format!(
            "is {} x {}, expected {m} x {m}",
            damping.nrows(),
            damping.ncols()
        )));
    }
    if damping.iter().any(|x| !x.is_finite()) {
        return Err(bad("has a non-finite entry".into()));
    }
    Ok(())
}

/// One point, checked; errors name `field(part)`.
#[allow(
    clippy::too_many_arguments,
    reason = "the parts of one point, each distinct"
)]
fn point(
    chain: &Chain,
    space: TaskSpace,
    name: &str,
    link: kinematics::LinkId,
    offset: Vector3<f64>,
    rotation: Rotation3<f64>,
    spec: &TargetSpec,
    field: &dyn Fn(Part) -> Field,
) -> Result<Point> {
    let bad = |part: Part, message: String| Error::Field {
        field: field(part),
        message,
    };
    if offset.iter().any(|x| !x.is_finite()) {
        return Err(bad(Part::Offset, "has a non-finite value".into()));
    }
    if rotation.matrix().iter().any(|x| !x.is_finite()) {
        return Err(bad(Part::Rotation, "has a non-finite value".into()));
    }
    let (rows, target) = spec.check(space, field)?;
    let frame = PointFrame {
        point: LinkPoint::new(link, offset),
        rotation,
        rows,
    };
    frame.validate(chain, space).map_err(|e| {
        let part = match e {
            virtual_arm::Error::NotPlanarFrame => Part::Rotation,
            virtual_arm::Error::Rows { .. } | virtual_arm::Error::NoRows => Part::Rows,
            _ => Part::Link,
        };
        bad(part, e.to_string())
    })?;
    Ok(Point {
        name: name.to_owned(),
        frame,
        target,
    })
}
