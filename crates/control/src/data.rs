//! [`ControlData`]: a controller's scratch, sized once from its model, and the [`Command`]
//! of the last tick.

use nalgebra::{DMatrix, DVector, Isometry3};

use geometry::Distances;
use solver::{Evaluation, Workspace};
use virtual_arm::{PointFrame, VirtualArms};

use crate::error::{Error, Result};
use crate::model::ControlModel;
use crate::select::{SelectedPoint, Selection};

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
}

impl Command {
    /// `tau = -K_j (q - q_d) - B_j qdot (+ g(q))`, eq. (32) [N m or N], one per joint.
    pub fn tau(&self) -> &DVector<f64> {
        &self.tau
    }

    /// `K_j` (m x m) [N m/rad or N/m] of the last solve.
    pub fn joint_stiffness(&self) -> &DMatrix<f64> {
        &self.joint_stiffness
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
            kinematics: kinematics::Data::new(model.chain()),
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
            },
            evaluate: false,
        }
    }

    /// Moves the obstacle named `name` to `pose_base_obstacle` (its frame in the chain's
    /// base frame): perception updates obstacles between ticks.
    ///
    /// # Errors
    /// [`Error::UnknownObstacle`]; [`Error::NonFinite`] for a NaN or infinite pose.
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
