//! Closed-chain simulation of a scenario: `multipoint-control`'s [`Controller`] (eq. 32,
//! `K_j` re-solved every control step) driving the dynamics, the object spring at the
//! contact, the scenario's external forces, the contact with the obstacles; and whether
//! the run settled.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector, Vector3};
use serde::Serialize;

use contact::{Contact, ContactModel};
use control::{ControlData, ControlModel, Controller, Point};
use dynamics::{ExternalForce, Model};
use geometry::Distances;
use kinematics::fk;
use modes::Decay;
use simulation::{Integrator, Object, Settling, Simulation, Trace, TrackedPoint};
use solver::{Method, Solution};

use crate::error::{Error, Result};
use crate::scenario::Scenario;

/// Default integration step \[s\] (DESIGN.md's scenario example).
pub const DEFAULT_DT: f64 = 1e-4;

/// One point's line in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct PointSummary {
    /// The point's name.
    pub name: String,
    /// Displacement at the end of the run, in the point's frame (l values) \[m, rad\].
    pub final_displacement: Vec<f64>,
    /// Largest approach toward the nearest obstacle over the run \[m\] (null without obstacles).
    pub max_toward_obstacle: Option<f64>,
    /// Smallest distance of the point's link to any obstacle over the run \[m\] (null without
    /// obstacles).
    pub min_distance: Option<f64>,
}

/// One point's rates over the last tenth of the run: [`simulation::PointSettling`],
/// serialised as it is.
pub type PointRates = simulation::PointSettling;

/// How `settled` was decided ([`simulation::settling`]): the rates over the last tenth of
/// the run against `0.001 max(motion made, 1e-6) / time_constant`
/// ([`simulation::SettlingRates`], serialised as it is), with the linearised chain's mode
/// counts.
#[derive(Debug, Clone, Serialize)]
pub struct SettlingSummary {
    /// The window, the largest joint speed and each point's rates, with their thresholds
    /// (points: the contact last).
    #[serde(flatten)]
    pub rates: simulation::SettlingRates,
    /// Directions of the linearised chain without stiffness (neutral eigenvalues of its
    /// state matrix): the chain comes to rest along them but is not brought back.
    pub neutral_modes: usize,
    /// Modes that oscillate without decaying (no damping on them).
    pub undamped_modes: usize,
    /// Modes that grow (an unstable linearised chain).
    pub unstable_modes: usize,
}

/// One obstacle's contact over the run.
#[derive(Debug, Clone, Serialize)]
pub struct ObstacleContact {
    /// The obstacle's name.
    pub obstacle: String,
    /// The largest sum of the links' normal forces on it over the recorded samples \[N\].
    pub peak_force: f64,
    /// The deepest penetration of a link into it over the recorded samples \[m\].
    pub peak_penetration: f64,
}

/// The contact with the obstacles in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct ContactSummary {
    /// Its stiffness \[N/m\].
    pub stiffness: f64,
    /// Its damping \[N s/m\].
    pub damping: f64,
    /// Per obstacle.
    pub obstacles: Vec<ObstacleContact>,
}

/// `summary.json` of `multipoint simulate`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The method.
    pub method: String,
    /// Each point, the contact last.
    pub points: Vec<PointSummary>,
    /// Whether any link touched an obstacle.
    pub collided: bool,
    /// Whether the run reached a steady state: over its last tenth every point's
    /// displacement and every joint changes slowly enough that, at the slowest time
    /// constant, less than 0.1 % of the motion made is still to come
    /// ([`simulation::settling`]).
    pub settled: bool,
    /// The slowest time constant of the closed chain linearised at the start (`M`,
    /// `B_j` plus passive damping, `K_theta` of the initial solve) \[s\]; null when
    /// nothing decays. An estimate: a loaded chain can be softer (slower) than at the
    /// start.
    pub time_constant: Option<f64>,
    /// The run's duration \[s\].
    pub duration: f64,
    /// The numbers behind `settled`.
    pub settling: SettlingSummary,
    /// The largest contact force on any obstacle over the run \[N\] (null without
    /// contact).
    pub peak_contact_force: Option<f64>,
    /// The deepest penetration into any obstacle over the run \[m\] (null without
    /// contact).
    pub peak_penetration: Option<f64>,
    /// The contact's settings and per-obstacle peaks (null without contact).
    pub contact: Option<ContactSummary>,
    /// What the controller commanded over the run: the peak per-sample `|d tau|`, the
    /// tank's minimum, the saturations (README "On a real robot").
    pub command: CommandSummary,
}

/// `summary.json`'s `command`: the [`control::CommandStats`] of the run's control samples
/// (one per integration step), serialised as they are.
pub type CommandSummary = control::CommandStats;

/// What a simulation run returns.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The method.
    pub method: Method,
    /// The solution at the initial configuration.
    pub initial: Solution,
    /// The time series.
    pub trace: Trace,
    /// The summary.
    pub summary: Summary,
    /// The forces applied (point name, value, start).
    pub forces: Vec<(String, Vec<f64>, f64)>,
    /// The points simulated (with the obstacle points chosen at the start), contact last.
    pub points: Vec<Point>,
    /// Distances to the obstacles over the run (`None` without obstacles).
    pub clearance: Option<Clearance>,
    /// Whether and how the run settled.
    pub settling: Settling,
    /// The linearised closed chain's decay (eigenvalues, slowest time constant).
    pub decay: Decay,
    /// The controller's `B_j` used [N m s/rad].
    pub damping: DMatrix<f64>,
}

/// What a scenario puts on its chain, shared by [`Scenario::simulate`] and
/// [`Scenario::statics`].
#[derive(Debug, Clone)]
pub(crate) struct Setup {
    /// The controller's model (method, damping).
    pub model: ControlModel,
    /// The solution at the start and the points it chose.
    pub initial: Solution,
    /// The points, contact last.
    pub points: Vec<Point>,
    /// The object spring.
    pub object: Option<Object>,
    /// The forces (point name, force), scaled.
    pub forces: Vec<(String, ExternalForce)>,
    /// Gravity on the arm.
    pub gravity: Option<Vector3<f64>>,
    /// Contact with the obstacles (on unless the file or the caller says otherwise).
    pub contact: Option<ContactModel>,
    /// `K_j` re-solved every control step.
    pub resolve: bool,
    /// When the object is taken away: `[from, until)` \[s\] (`[simulation]
    /// object_removed`, checked at load).
    pub object_removed: Vec<[f64; 2]>,
}

/// Distances to the obstacles at every recorded time of a run.
#[derive(Debug, Clone)]
pub struct Clearance {
    /// Obstacle names.
    pub obstacles: Vec<String>,
    /// Per record, per obstacle: the smallest distance of any link \[m\].
    pub per_obstacle: Vec<Vec<f64>>,
    /// Per point: the smallest distance of its link to any obstacle over the run \[m\].
    pub min_point: Vec<f64>,
    /// Per point: how much its link approached its nearest obstacle (the one nearest at
    /// the start) at most \[m\].
    pub approach: Vec<f64>,
    /// Whether any link touched or entered an obstacle.
    pub collided: bool,
}

/// Time between trace records \[s\]: 1 ms, the paper's plots' resolution.
pub const RECORD_PERIOD: f64 = 1e-3;

impl Outcome {
    /// Each point's rows among the stacked target rows, in the order of
    /// [`Outcome::points`].
    pub fn row_blocks(&self) -> Vec<std::ops::Range<usize>> {
        let frames: Vec<_> = self.points.iter().map(|p| p.frame).collect();
        virtual_arm::row_blocks(&frames).collect()
    }

    /// The linear statics of the run: `C_true f` stacked over every targeted row of
    /// [`Outcome::points`], for the forces applied (`None` when some point is unbounded).
    pub fn statics(&self) -> Option<DVector<f64>> {
        let c = self.initial.evaluation.true_compliance.as_ref()?;
        Some(c * self.stacked_forces()?)
    }

    /// The forces applied, stacked over every targeted row of [`Outcome::points`] (in
    /// each point's frame) \[N, N m\]; `None` when a force is at a point the run does not
    /// have.
    pub fn stacked_forces(&self) -> Option<DVector<f64>> {
        let blocks = self.row_blocks();
        let mut f = DVector::zeros(blocks.last().map_or(0, |b| b.end));
        for (name, value, _) in &self.forces {
            let i = self.points.iter().position(|p| &p.name == name)?;
            for (k, row) in self.points[i].frame.rows.iter().enumerate() {
                f[blocks[i].start + k] += value[row];
            }
        }
        Some(f)
    }
}

impl Scenario {
    /// Distances to the obstacles along a trace.
    fn clearance(&self, points: &[Point], trace: &Trace) -> Result<Option<Clearance>> {
        let Some(scene) = &self.scene else {
            return Ok(None);
        };
        let name = self.name();
        let geo = |source| Error::Geometry {
            file: name.clone(),
            line: None,
            source: Box::new(source),
        };
        let mut data = kinematics::Data::new(&self.chain);
        let mut distances = Distances::new(scene);
        let n = scene.obstacle_count();
        let mut per_obstacle = Vec::with_capacity(trace.len());
        let mut min_point = vec![f64::INFINITY; points.len()];
        let mut approach = vec![0.0f64; points.len()];
        let mut start: Vec<Option<(usize, f64)>> = Vec::new();
        let mut collided = false;
        let nearest = |d: &Distances, link| {
            d.pairs()
                .iter()
                .filter(|p| p.link == link)
                .map(|p| (p.obstacle, p.distance))
                .min_by(|a, b| a.1.total_cmp(&b.1))
        };
        for q in &trace.q {
            let poses =
                fk(&self.chain, &mut data, q.as_slice()).map_err(|source| Error::Kinematics {
                    file: name.clone(),
                    line: None,
                    source: Box::new(source),
                })?;
            geometry::distances(scene, poses, &mut distances).map_err(geo)?;
            let mut row = vec![f64::INFINITY; n];
            for p in distances.pairs() {
                row[p.obstacle] = row[p.obstacle].min(p.distance);
                collided |= p.distance <= 0.0;
            }
            per_obstacle.push(row);
            if start.is_empty() {
                start = points
                    .iter()
                    .map(|p| nearest(&distances, p.frame.point.link))
                    .collect();
            }
            for (i, p) in points.iter().enumerate() {
                let link = p.frame.point.link;
                if let Some((_, d)) = nearest(&distances, link) {
                    min_point[i] = min_point[i].min(d);
                }
                if let Some((o, d0)) = start[i] {
                    let d = distances
                        .pairs()
                        .iter()
                        .find(|x| x.link == link && x.obstacle == o)
                        .map_or(d0, |x| x.distance);
                    approach[i] = approach[i].max(d0 - d);
                }
            }
        }
        Ok(Some(Clearance {
            obstacles: (0..n).map(|i| scene.obstacle_name(i).to_owned()).collect(),
            per_obstacle,
            min_point,
            approach,
            collided,
        }))
    }

    /// Simulates the scenario with `method` (default: the file's), calling `progress`
    /// with the fraction done.
    ///
    /// # Errors
    /// A missing `[simulation]`, bad simulation fields (naming them), solver and
    /// dynamics errors.
    pub fn simulate(&self, method: Option<Method>, progress: impl FnMut(f64)) -> Result<Outcome> {
        self.simulate_with(method, 1.0, None, progress)
    }

    /// As [`Scenario::simulate`], with every external force scaled by `scale` (the
    /// small-force checks of the linear statics).
    ///
    /// # Errors
    /// As [`Scenario::simulate`].
    pub fn simulate_scaled(
        &self,
        method: Option<Method>,
        scale: f64,
        progress: impl FnMut(f64),
    ) -> Result<Outcome> {
        self.simulate_with(method, scale, None, progress)
    }

    /// The scenario's setup: the model for `method`, the solution at `q` and the points
    /// it chose, the object, the forces scaled by `scale`, gravity, the contact (on when
    /// there are obstacles, unless `[simulation] contact = false` or `contact` says
    /// otherwise), whether `K_j` is re-solved.
    pub(crate) fn setup(
        &self,
        method: Option<Method>,
        scale: f64,
        contact: Option<bool>,
    ) -> Result<Setup> {
        let field = |field: &str, message: String| self.field_error(field, message);
        let sim = self.file.simulation.as_ref();
        let model = self.model_for(method);
        let mut data = ControlData::new(&model);
        let initial =
            control::solve(&model, &mut data, &self.q).map_err(|e| self.control_error(e))?;
        let points = model.points_at(data.command().chosen_points());
        // The forces' values and points were checked at load; an obstacle's point must also
        // be chosen at the start.
        let mut forces = Vec::new();
        for (i, f) in sim.map_or(&[][..], |s| &s.forces[..]).iter().enumerate() {
            let point = points.iter().find(|p| p.name == f.at).ok_or_else(|| {
                field(
                    &format!("[[simulation.force]] #{} ({}) at", i + 1, f.at),
                    format!("point '{}' is not chosen at the start", f.at),
                )
            })?;
            forces.push((
                f.at.clone(),
                ExternalForce {
                    point: point.frame.point,
                    rotation: point.frame.rotation,
                    value: DVector::from_iterator(f.value.len(), f.value.iter().map(|v| v * scale)),
                    start: f.start,
                },
            ));
        }
        let contact_on = contact
            .or_else(|| sim.and_then(|s| s.contact))
            .unwrap_or(true);
        let contact = self.contact.clone().filter(|_| contact_on);
        Ok(Setup {
            model,
            initial,
            points,
            object: self.object.clone(),
            forces,
            gravity: sim.and_then(|s| s.gravity).map(Vector3::from),
            contact,
            resolve: sim.and_then(|s| s.resolve).unwrap_or(true),
            object_removed: sim.map_or_else(Vec::new, |s| {
                s.object_removed.iter().map(|r| r.interval()).collect()
            }),
        })
    }

    /// [`Scenario::simulate`] with the forces scaled by `scale` and the contact with the
    /// obstacles switched by `contact` (`None`: the file's `[simulation] contact`,
    /// default on).
    ///
    /// # Errors
    /// As [`Scenario::simulate`].
    pub fn simulate_with(
        &self,
        method: Option<Method>,
        scale: f64,
        contact: Option<bool>,
        progress: impl FnMut(f64),
    ) -> Result<Outcome> {
        // dt, duration and the integrator were checked at load.
        let sim = self.file.simulation.as_ref().ok_or_else(|| {
            self.field_error("[simulation]", "is missing: nothing to simulate".into())
        })?;
        let dt = sim.dt.unwrap_or(DEFAULT_DT);
        let setup = self.setup(method, scale, contact)?;
        let Run {
            mut simulation,
            initial,
            points,
            forces,
            contact,
            decay,
            damping,
            stats,
        } = self.run_for(setup, sim.integrator.unwrap_or(Integrator::Rk4), dt)?;
        let v0 = vec![0.0; self.chain.nq()];
        let trace = simulation
            .run(&self.q, &v0, sim.duration, dt, progress)
            .map_err(|e| self.dynamics_error(e))?;
        let clearance = self.clearance(&points, &trace)?;
        let settling = simulation::settling(&trace, decay.slowest);
        let contact =
            contact.map(|(stiffness, damping)| self.contact_summary(&trace, stiffness, damping));
        let stats = stats.lock().expect("the run is over").clone();
        let summary = Summary::new(
            &initial,
            &points,
            &trace,
            clearance.as_ref(),
            &settling,
            &decay,
            contact,
            stats,
        );
        Ok(Outcome {
            method: initial.method,
            initial,
            trace,
            summary,
            forces,
            points,
            clearance,
            settling,
            decay,
            damping,
        })
    }

    /// The simulation of `setup` (integrator, gravity, object, forces, the shared narrow
    /// phase, the contact, the controller, the recording, the tracked points), ready to
    /// run, and the decay of the closed chain linearised at the start.
    fn run_for(&self, setup: Setup, integrator: Integrator, dt: f64) -> Result<Run> {
        let dyn_err = |source: simulation::Error| self.dynamics_error(source);
        let Setup {
            model,
            initial,
            points,
            object,
            forces: setup_forces,
            gravity,
            contact,
            resolve,
            object_removed,
        } = setup;
        let mut simulation = Simulation::new(Model::new(Arc::clone(&self.chain)), self.space())
            .with_integrator(integrator);
        if let Some(g) = gravity {
            simulation = simulation.with_gravity(g).map_err(dyn_err)?;
        }
        if let Some(object) = object {
            simulation = simulation.with_object(object).map_err(dyn_err)?;
        }
        let mut forces = Vec::new();
        for (at, f) in setup_forces {
            forces.push((at.clone(), f.value.iter().copied().collect(), f.start));
            // A force at the contact pushes on the object there: it goes with the object
            // while that is removed (`[simulation] object_removed`).
            simulation = if at == model.contact().name && simulation.system().object().is_some() {
                simulation.with_object_force(f)
            } else {
                simulation.with_force(f)
            }
            .map_err(dyn_err)?;
        }
        // One narrow phase per state for the point selection and the contact, when the
        // controller selects points (its selection needs every pair at every sample).
        // Without that, the contact alone is cheaper on its own broad phase, which skips
        // the pairs it can prove apart (callgrind: a full query per state made
        // planar8_two_point 15 % dearer).
        if let Some(scene) = model.obstacles().map(|o| o.scene.clone()) {
            simulation = simulation.with_obstacles(scene).map_err(dyn_err)?;
        }
        let contact_settings = contact.as_ref().map(|c| (c.stiffness(), c.damping()));
        if let Some(c) = contact {
            simulation = simulation.with_joint_force(Box::new(Contact::new(c)));
        }
        if !object_removed.is_empty() {
            simulation = simulation
                .with_object_removed(&object_removed)
                .map_err(dyn_err)?;
        }
        let damping = model.damping().clone();
        let decay = self.decay(&simulation, &model, &damping)?;
        let controller = Controller::new(model, &self.q)
            .map_err(|e| self.control_error(e))?
            .with_held_gains(!resolve);
        let stats = controller.stats();
        simulation = simulation.with_controller(Box::new(controller));
        simulation = simulation.with_record_every(((RECORD_PERIOD / dt).round() as usize).max(1));
        for p in &points {
            simulation = simulation
                .with_tracked(TrackedPoint {
                    name: p.name.clone(),
                    point: p.frame.point,
                    rotation: p.frame.rotation,
                })
                .map_err(dyn_err)?;
        }
        Ok(Run {
            simulation,
            initial,
            points,
            forces,
            contact: contact_settings,
            decay,
            damping,
            stats,
        })
    }

    /// The decay of the closed chain linearised at the start: the simulated masses (the
    /// object's included), the controller's damping `damping` and the passive one, and
    /// `K_theta` with the stiffness `model`'s first tick applies
    /// ([`control::closed_chain_stiffness`]: the self-motion stiffness included).
    fn decay(
        &self,
        simulation: &Simulation,
        model: &ControlModel,
        damping: &DMatrix<f64>,
    ) -> Result<Decay> {
        let stiffness =
            control::closed_chain_stiffness(model, &self.q).map_err(|e| self.control_error(e))?;
        let mut kin = kinematics::Data::new(&self.chain);
        let poses = fk(&self.chain, &mut kin, &self.q).map_err(|e| self.dynamics_error(e))?;
        let passive = simulation
            .system()
            .passive_damping(poses)
            .map_err(|e| self.dynamics_error(e))?;
        let mut dd = dynamics::Data::new(simulation.model());
        let mass = dynamics::crba(simulation.model(), &mut dd, &self.q)
            .map_err(|e| self.dynamics_error(e))?
            .clone();
        modes::decay(&mass, &(damping + &passive), &stiffness).map_err(|e| self.dynamics_error(e))
    }

    /// `summary.json`'s `contact`: the contact's constants and, per obstacle, the peaks
    /// of its force and penetration channels in `trace`.
    fn contact_summary(&self, trace: &Trace, stiffness: f64, damping: f64) -> ContactSummary {
        let scene = self.scene.as_ref().expect("contact needs obstacles");
        let column = |name: &str| trace.channels.iter().position(|c| c == name);
        let peak = |k: Option<usize>| {
            k.map_or(0.0, |k| {
                trace.channel_values.iter().fold(0.0f64, |m, v| m.max(v[k]))
            })
        };
        ContactSummary {
            stiffness,
            damping,
            obstacles: (0..scene.obstacle_count())
                .map(|o| {
                    let name = scene.obstacle_name(o).to_owned();
                    ObstacleContact {
                        peak_force: peak(column(&format!("force_{name}"))),
                        peak_penetration: peak(column(&format!("pen_{name}"))),
                        obstacle: name,
                    }
                })
                .collect(),
        }
    }
}

/// A simulation built by `Scenario::run_for`, and what the summary needs from its build.
struct Run {
    simulation: Simulation,
    /// The solution at the start.
    initial: Solution,
    /// The points simulated, contact last.
    points: Vec<Point>,
    /// The forces applied (point name, value, start).
    forces: Vec<(String, Vec<f64>, f64)>,
    /// The contact's stiffness and damping, when it is on.
    contact: Option<(f64, f64)>,
    decay: Decay,
    /// The controller's `B_j`.
    damping: DMatrix<f64>,
    stats: std::sync::Arc<std::sync::Mutex<control::CommandStats>>,
}

impl Summary {
    /// The summary of a run: `initial`'s method, the `points`' last displacements and
    /// clearances, the settling with the decay's mode counts, the contact's peaks, the
    /// controller's `stats`.
    #[allow(
        clippy::too_many_arguments,
        reason = "the parts of one run, each named"
    )]
    fn new(
        initial: &Solution,
        points: &[Point],
        trace: &Trace,
        clearance: Option<&Clearance>,
        settling: &Settling,
        decay: &Decay,
        contact: Option<ContactSummary>,
        stats: control::CommandStats,
    ) -> Summary {
        Summary {
            method: initial.method.name().to_owned(),
            points: points
                .iter()
                .enumerate()
                .map(|(i, p)| PointSummary {
                    name: p.name.clone(),
                    final_displacement: trace
                        .displacement
                        .last()
                        .map(|d| d[i].iter().copied().collect())
                        .unwrap_or_default(),
                    max_toward_obstacle: clearance.map(|c| c.approach[i]),
                    min_distance: clearance.map(|c| c.min_point[i]),
                })
                .collect(),
            collided: clearance.is_some_and(|c| c.collided),
            settled: settling.settled,
            time_constant: decay.slowest,
            duration: settling.duration,
            settling: SettlingSummary::new(settling, decay),
            peak_contact_force: contact
                .as_ref()
                .map(|c| c.obstacles.iter().fold(0.0f64, |m, o| m.max(o.peak_force))),
            peak_penetration: contact.as_ref().map(|c| {
                c.obstacles
                    .iter()
                    .fold(0.0f64, |m, o| m.max(o.peak_penetration))
            }),
            contact,
            command: stats,
        }
    }
}

impl SettlingSummary {
    /// `settling`'s rates and thresholds, with `decay`'s mode counts.
    fn new(settling: &Settling, decay: &Decay) -> Self {
        SettlingSummary {
            rates: settling.rates.clone(),
            neutral_modes: decay.neutral,
            undamped_modes: decay.undamped,
            unstable_modes: decay.unstable,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 14: a run shares the scenario's one chain instead of deep-copying it into
    /// each model. The controller's model and the contact hold the scenario's `Arc` from
    /// load on, and a run adds one reference per model it builds on the chain: the
    /// simulation's dynamics model, the controller's model and the contact (each would
    /// hold a chain of its own, and add none, if one of them copied it again).
    #[test]
    fn a_simulate_run_shares_the_scenarios_chain() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("robots/scenarios/iiwa14_obstacle.toml");
        let s = Scenario::load(path).unwrap();
        assert!(Arc::ptr_eq(s.model.shared_chain(), &s.chain));
        let contact = s.contact.as_ref().expect("iiwa14_obstacle has obstacles");
        assert!(Arc::ptr_eq(contact.shared_chain(), &s.chain));
        let before = Arc::strong_count(&s.chain);
        let setup = s.setup(None, 1.0, None).unwrap();
        assert!(setup.contact.is_some(), "contact is on by default");
        let run = s.run_for(setup, Integrator::Rk4, DEFAULT_DT).unwrap();
        assert!(Arc::ptr_eq(
            run.simulation.system().model().shared_chain(),
            &s.chain
        ));
        let added = Arc::strong_count(&s.chain) - before;
        assert!(added >= 3, "the run's models hold {added} references");
    }
}
