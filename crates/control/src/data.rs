//! [`ControlData`]: a controller's scratch, sized once from its model, and the [`Command`]
//! of the last tick.

use nalgebra::{DMatrix, DVector, Isometry3};

use geometry::Distances;
use solver::{Evaluation, Workspace};
use virtual_arm::{PointFrame, VirtualArms};

use crate::error::{Error, Result};
use crate::model::ControlModel;
use crate::select::{SelectedPoint, Selection};
use crate::shaping::Shaping;

/// What a tick returns: the joint torques of eq. (32), the joint stiffness they came from,
/// the points chosen near obstacles, and what the solve says of itself.
#[derive(Debug, Clone)]
pub struct Command {
    pub(crate) tau: DVector<f64>,
    pub(crate) joint_stiffness: DMatrix<f64>,
    pub(crate) chosen: Vec<SelectedPoint>,
    pub(crate) rank: usize,
    pub(crate) realizable: bool,
    pub(crate) bounded: bool,
    pub(crate) evaluated: bool,
    pub(crate) evaluation: Evaluation,
    /// Storage of `C_true` while the evaluation reports it unbounded.
    pub(crate) spare_compliance: DMatrix<f64>,
    pub(crate) target_stiffness: DMatrix<f64>,
    pub(crate) tank: Option<f64>,
    pub(crate) held_back: bool,
    pub(crate) saturation: DVector<f64>,
    pub(crate) near_limit: Vec<bool>,
    pub(crate) in_contact: bool,
    pub(crate) self_motion_directions: usize,
}

impl Command {
    /// `tau = -K_j (q - q_d) - B_j qdot (+ g(q))`, eq. (32) [N m or N], one per joint.
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }

    /// `K_j` (m x m) [N m/rad or N/m] that `tau` applies: the solve's, or, with a
    /// [`Transition`](crate::Transition) or a [`Tank`](crate::Tank), the applied
    /// stiffness `K_a` on its way to [`Command::target_stiffness`].
    pub fn joint_stiffness(&self) -> &DMatrix<f64> {
        &self.joint_stiffness
    }

    /// `K_g` (m x m) [N m/rad or N/m], the stiffness the applied one moves toward: the
    /// solve's `K_j` in contact (with the self-motion stiffness if asked), the free-arm
    /// stiffness while the contact is lost ([`solver::free_arm_stiffness_with`]).
    pub fn target_stiffness(&self) -> &DMatrix<f64> {
        &self.target_stiffness
    }

    /// The energy tank's level after this tick \[J\] (`None` without a tank).
    pub fn tank_level(&self) -> Option<f64> {
        self.tank
    }

    /// The tank held a stiffness change back this tick (it would have injected more
    /// energy than the tank held).
    pub fn held_back(&self) -> bool {
        self.held_back
    }

    /// Per joint, how much the torque and torque-rate limits took off `tau`:
    /// `tau_law - tau` [N m or N] (zero where the joint did not saturate).
    pub fn saturation(&self) -> &DVector<f64> {
        &self.saturation
    }

    /// Some joint saturated this tick.
    pub fn saturated(&self) -> bool {
        self.saturation.iter().any(|x| *x != 0.0)
    }

    /// Per joint, whether it is within [`RobotOptions::position_margin`](crate::RobotOptions)
    /// of a URDF position limit.
    pub fn near_position_limit(&self) -> &[bool] {
        &self.near_limit
    }

    /// The contact state this tick used (see [`ContactDetection`](crate::ContactDetection)).
    pub fn in_contact(&self) -> bool {
        self.in_contact
    }

    /// The number of self-motion directions that got the self-motion stiffness
    /// ([`SelfMotion`](crate::SelfMotion); 0 when off).
    pub fn self_motion_directions(&self) -> usize {
        self.self_motion_directions
    }

    /// The points chosen near obstacles, in obstacle order (their names:
    /// [`ControlModel::obstacle_point_name`]).
    pub fn chosen_points(&self) -> &[SelectedPoint] {
        &self.chosen
    }

    /// The rank of what the method inverts ([`solver::Solution::rank`]).
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// The target is met exactly in the method's model ([`solver::Solution::realizable`]).
    pub fn realizable(&self) -> bool {
        self.realizable
    }

    /// Every point is restrained by the closed chain ([`solver::Evaluation::bounded`]):
    /// when false, a force at some point moves it without bound.
    pub fn bounded(&self) -> bool {
        self.bounded
    }

    /// The closed-chain evaluation of the last solve (`C_true`, stability), when
    /// [`ControlData::set_evaluation`] asked for it.
    pub fn evaluation(&self) -> Option<&Evaluation> {
        self.evaluated.then_some(&self.evaluation)
    }
}

/// A controller's mutable state, made from its model by [`ControlData::new`] and sized
/// then: kinematics data, the gravity torque's dynamics data, distances and the current
/// selection (with the obstacles' current poses), the point list of the tick, the virtual
/// arms, the solver workspace and the last [`Command`]. A tick allocates nothing.
#[derive(Debug, Clone)]
pub struct ControlData {
    pub(crate) kinematics: kinematics::Data,
    pub(crate) dynamics: Option<dynamics::Data>,
    pub(crate) distances: Option<Distances>,
    pub(crate) selection: Option<Selection>,
    pub(crate) obstacle_names: Vec<String>,
    pub(crate) frames: Vec<PointFrame>,
    pub(crate) arms: VirtualArms,
    pub(crate) workspace: Workspace,
    pub(crate) command: Command,
    pub(crate) evaluate: bool,
    pub(crate) shaping: Shaping,
}

impl ControlData {
    /// Data for `model`, every buffer sized for the largest tick it can meet.
    pub fn new(model: &ControlModel) -> Self {
        let (m, l) = (model.dof(), model.space().dim());
        let rows = model.max_rows();
        let obstacles = model.obstacles();
        let n_obstacles = model.max_obstacle_points();
        let mut evaluation = Evaluation::default();
        // Room for the evaluation's matrices (m x m and r x r) before the first tick.
        let d = m.max(rows);
        evaluation.closed_chain_stiffness = DMatrix::from_vec(0, 0, Vec::with_capacity(d * d));
        evaluation.true_compliance = Some(DMatrix::from_vec(0, 0, Vec::with_capacity(d * d)));
        ControlData {
            kinematics: kinematics::Data::with_axes(model.chain()),
            dynamics: model
                .gravity
                .as_ref()
                .map(|(_, dm)| dynamics::Data::new(dm)),
            distances: obstacles.map(|o| Distances::new(&o.scene)),
            selection: obstacles.map(|o| Selection::new(&o.scene)),
            obstacle_names: obstacles.map_or_else(Vec::new, |o| {
                (0..o.scene.obstacle_count())
                    .map(|i| o.scene.obstacle_name(i).to_owned())
                    .collect()
            }),
            frames: Vec::with_capacity(model.points().len() + n_obstacles + 1),
            arms: VirtualArms::with_capacity(model.chain(), model.space(), rows),
            workspace: Workspace::with_capacity(m, l, rows),
            command: Command {
                tau: DVector::zeros(m),
                joint_stiffness: DMatrix::zeros(m, m),
                chosen: Vec::with_capacity(n_obstacles),
                rank: 0,
                realizable: false,
                bounded: false,
                evaluated: false,
                evaluation,
                spare_compliance: DMatrix::zeros(0, 0),
                target_stiffness: DMatrix::zeros(m, m),
                tank: None,
                held_back: false,
                saturation: DVector::zeros(m),
                near_limit: vec![false; m],
                in_contact: true,
                self_motion_directions: 0,
            },
            evaluate: false,
            shaping: Shaping::new(model),
        }
    }

    /// Moves the obstacle named `name` to `pose_base_obstacle` (its frame in the chain's
    /// base frame): perception updates obstacles between ticks.
    ///
    /// # Errors
    /// [`Error::UnknownObstacle`]; [`Error::Geometry`] ([`geometry::Error::NonFinitePose`]) for a NaN or infinite pose.
    pub fn set_obstacle_pose(
        &mut self,
        name: &str,
        pose_base_obstacle: &Isometry3<f64>,
    ) -> Result<()> {
        let index = self
            .obstacle_names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| Error::UnknownObstacle {
                name: name.to_owned(),
            })?;
        let distances = self
            .distances
            .as_mut()
            .expect("a model with obstacles has distances");
        distances.set_obstacle_pose(index, pose_base_obstacle)?;
        Ok(())
    }

    /// Whether each [`step`](crate::step()) also evaluates the closed chain (`C_true`,
    /// stability: [`Command::evaluation`]); off by default, since a 1 kHz loop should not
    /// pay for it.
    pub fn set_evaluation(&mut self, on: bool) {
        self.evaluate = on;
    }

    /// The last tick's command.
    pub fn command(&self) -> &Command {
        &self.command
    }

    /// The distances of the last tick (`None` without obstacles).
    pub fn distances(&self) -> Option<&Distances> {
        self.distances.as_ref()
    }

    /// Tells the tick whether the contact is made ([`ContactDetection::Given`](crate::ContactDetection));
    /// in contact until told otherwise. When it is lost the stiffness moves to the free
    /// arm's, continuously and through the tank; when it is made again, back.
    pub fn set_contact(&mut self, in_contact: bool) {
        self.shaping.contact_given = in_contact;
    }

    /// The measured contact force \[N\] ([`ContactDetection::Wrench`](crate::ContactDetection)):
    /// its Euclidean norm is compared with the hysteresis thresholds at the next tick.
    ///
    /// # Errors
    /// [`Error::Input`] for a NaN or infinite entry.
    pub fn set_measured_force(&mut self, force: &[f64]) -> Result<()> {
        numeric::check_finite("measured force", force)?;
        self.shaping.measured_force = force.iter().map(|x| x * x).sum::<f64>().sqrt();
        Ok(())
    }

    /// The period of the next ticks \[s\] (default [`RobotOptions::period`](crate::RobotOptions)):
    /// the rates of the transition, the tank's filling and the torque-rate limit are per
    /// second.
    ///
    /// # Errors
    /// [`Error::Input`] (`NonFinite`) unless `dt` is finite and positive.
    pub fn set_period(&mut self, dt: f64) -> Result<()> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::Input(numeric::InputError::NonFinite {
                what: "period",
                index: 0,
            }));
        }
        self.shaping.period = dt;
        Ok(())
    }

    /// Starts again: the next tick is a first tick (start ramp, tank refilled to its
    /// initial level, no torque-rate band), as after [`ControlData::new`].
    pub fn restart(&mut self) {
        self.shaping.started = false;
    }

    /// Forgets the selection history: the next tick chooses points without hysteresis.
    pub fn reset_selection(&mut self) {
        if let Some(s) = &mut self.selection {
            s.clear();
        }
    }
}

impl Command {
    /// Keeps a copy of `e` (the solver workspace's), reusing this command's storage.
    pub(crate) fn store_evaluation(&mut self, e: &Evaluation) {
        let dst = &mut self.evaluation;
        copy_matrix(&mut dst.closed_chain_stiffness, &e.closed_chain_stiffness);
        let mut c = dst
            .true_compliance
            .take()
            .unwrap_or_else(|| std::mem::take(&mut self.spare_compliance));
        match &e.true_compliance {
            Some(src) => {
                copy_matrix(&mut c, src);
                dst.true_compliance = Some(c);
            }
            None => self.spare_compliance = c,
        }
        dst.bounded = e.bounded;
        dst.stable = e.stable;
        dst.free_arm_stable = e.free_arm_stable;
        dst.compliance_error = e.compliance_error;
        self.evaluated = true;
    }
}

/// `dst = src`, reusing `dst`'s storage.
pub(crate) fn copy_matrix(dst: &mut DMatrix<f64>, src: &DMatrix<f64>) {
    if dst.shape() != src.shape() {
        let mut storage: Vec<f64> = std::mem::take(dst).data.into();
        storage.resize(src.len(), 0.0);
        *dst = DMatrix::from_vec(src.nrows(), src.ncols(), storage);
    }
    dst.copy_from(src);
}
