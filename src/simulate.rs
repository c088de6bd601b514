//! Closed-chain simulation of a scenario: `multipoint-control`'s [`Controller`] (eq. 32,
//! `K_j` re-solved every control step) driving the dynamics, the object spring at the
//! contact, the scenario's external forces.

use nalgebra::{DVector, Vector3};
use serde::Serialize;

use control::{ControlData, Controller, Point};
use dynamics::{ExternalForce, Integrator, Model, Object, Simulation, Trace, TrackedPoint};
use geometry::Distances;
use kinematics::fk;
use solver::{Method, Solution};

use crate::error::{Error, Result};
use crate::scenario::{Scenario, square};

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

/// `summary.json` of `multipoint simulate`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The method.
    pub method: String,
    /// Each point, the contact last.
    pub points: Vec<PointSummary>,
    /// Whether any link touched an obstacle.
    pub collided: bool,
}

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
        let mut f = DVector::zeros(c.nrows());
        let blocks = self.row_blocks();
        for (name, value, _) in &self.forces {
            let i = self.points.iter().position(|p| &p.name == name)?;
            for (k, row) in self.points[i].frame.rows.iter().enumerate() {
                f[blocks[i].start + k] += value[row];
            }
        }
        Some(c * f)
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
        self.simulate_scaled(method, 1.0, progress)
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
        let name = self.name();
        let field = |field: &str, message: String| Error::Field {
            file: name.clone(),
            field: field.to_owned(),
            message,
        };
        let dyn_err = |source| Error::Dynamics {
            file: name.clone(),
            source: Box::new(source),
        };
        let sim = self
            .file
            .simulation
            .as_ref()
            .ok_or_else(|| field("[simulation]", "is missing: nothing to simulate".into()))?;
        let model = self.model_for(method);
        let l = self.space().dim();
        let dt = sim.dt.unwrap_or(DEFAULT_DT);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(field(
                "[simulation] dt",
                format!("must be positive, got {dt}"),
            ));
        }
        if !(sim.duration.is_finite() && sim.duration >= 0.0) {
            return Err(field(
                "[simulation] duration",
                format!("must be non-negative, got {}", sim.duration),
            ));
        }
        let integrator = match sim.integrator.as_deref() {
            None | Some("rk4") => Integrator::Rk4,
            Some("symplectic") => Integrator::SemiImplicitEuler,
            Some(other) => {
                return Err(field(
                    "[simulation] integrator",
                    format!("must be \"rk4\" or \"symplectic\", got \"{other}\""),
                ));
            }
        };
        // The solution at the start (what `solve` reports) and the points it chose.
        let mut data = ControlData::new(&model);
        let initial =
            control::solve(&model, &mut data, &self.q).map_err(|e| self.control_error(e))?;
        let points = model.points_at(data.command().chosen_points());

        let mut simulation =
            Simulation::new(Model::new(&self.chain), self.space()).with_integrator(integrator);
        if let Some(g) = sim.gravity {
            simulation = simulation.with_gravity(Vector3::from(g)).map_err(dyn_err)?;
        }
        if let Some(k_o) = model.object_stiffness() {
            let contact = model.contact();
            let mut object = Object::new(
                contact.frame.point,
                contact.frame.rotation,
                self.space(),
                k_o.clone(),
            )
            .map_err(dyn_err)?;
            if let Some(d) = self.file.object.as_ref().and_then(|o| o.damping.as_ref()) {
                object = object
                    .with_damping(square(d, l, &name, "[object] damping")?)
                    .map_err(dyn_err)?;
            }
            simulation = simulation.with_object(object).map_err(dyn_err)?;
        }
        let mut forces = Vec::new();
        for (i, f) in sim.forces.iter().enumerate() {
            let label = format!("[[simulation.force]] #{} ({})", i + 1, f.at);
            let point = points.iter().find(|p| p.name == f.at).ok_or_else(|| {
                field(
                    &format!("{label} at"),
                    format!("no point is named '{}'", f.at),
                )
            })?;
            if f.value.len() != l || f.value.iter().any(|v| !v.is_finite()) {
                return Err(field(
                    &format!("{label} value"),
                    format!("must be {l} finite values (the task dimension)"),
                ));
            }
            let value: Vec<f64> = f.value.iter().map(|v| v * scale).collect();
            simulation = simulation
                .with_force(ExternalForce {
                    point: point.frame.point,
                    rotation: point.frame.rotation,
                    value: DVector::from_column_slice(&value),
                    start: f.start,
                })
                .map_err(dyn_err)?;
            forces.push((f.at.clone(), value, f.start));
        }
        let controller = Controller::new(model, &self.q)
            .map_err(|e| self.control_error(e))?
            .with_held_gains(!sim.resolve.unwrap_or(true));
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
        let v0 = vec![0.0; self.chain.nq()];
        let trace = simulation
            .run(&self.q, &v0, sim.duration, dt, progress)
            .map_err(dyn_err)?;
        let clearance = self.clearance(&points, &trace)?;
        let summary = Summary {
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
                    max_toward_obstacle: clearance.as_ref().map(|c| c.approach[i]),
                    min_distance: clearance.as_ref().map(|c| c.min_point[i]),
                })
                .collect(),
            collided: clearance.as_ref().is_some_and(|c| c.collided),
        };
        Ok(Outcome {
            method: initial.method,
            initial,
            trace,
            summary,
            forces,
            points,
            clearance,
        })
    }
}
