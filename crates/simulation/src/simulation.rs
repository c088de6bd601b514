//! Fixed-step simulation of the arm, closed by the task object, under the stiffness
//! controller and external forces.

use std::sync::Arc;

use geometry::{Distances, Scene};
use kinematics::{Poses, TaskSpace, fk};
use nalgebra::{DVector, Vector3};

use dynamics::{Data, ExternalForce, Model, aba_at, check_vector, energy};

use crate::error::{Error, Result};
use crate::joint_force::JointForce;
use crate::law::ControlLaw;
use crate::object::Object;
use crate::system::{ForceScratch, System, TrackedPoint};
use crate::trace::Trace;

/// The fixed-step integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Classical 4th-order Runge–Kutta (four dynamics evaluations per step).
    Rk4,
    /// Semi-implicit (symplectic) Euler: `v += h a(q, v)`, then `q += h v`.
    SemiImplicitEuler,
}

/// Energies of the simulated system \[J\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SystemEnergy {
    /// `½ v^T M v` (object mass included).
    pub kinetic: f64,
    /// Gravity potential `-Σ m g · c`.
    pub gravity: f64,
    /// The object spring's `½ e^T K_o e`.
    pub spring: f64,
    /// The energy stored in the [`JointForce`]s (e.g. the obstacle contact springs).
    pub joint_forces: f64,
}

impl SystemEnergy {
    /// The sum \[J\]: conserved without damping, control, external forces and
    /// non-conservative joint forces.
    pub fn total(&self) -> f64 {
        self.kinetic + self.gravity + self.spring + self.joint_forces
    }
}

/// The forward passes of a run: one at each state the integrator steps from (shared by
/// the controller's sample, the first stage and the recording of that state), one at
/// each later stage.
#[derive(Debug)]
struct Work {
    /// At the state of the step (`q` of [`Simulation::run`]'s loop).
    state: kinematics::Data,
    /// At the stages after the first (and for [`Simulation::energy`] and
    /// [`Simulation::set_rest`]).
    stage: kinematics::Data,
    scratch: Scratch,
    /// Forward passes run so far ([`Simulation::forward_passes`]).
    passes: u64,
    /// The obstacles and the narrow phase at the state of the step, if any
    /// ([`Simulation::with_obstacles`]).
    near: Option<Near>,
}

/// The obstacles of a simulation and the distances at the state of the step.
#[derive(Debug)]
struct Near {
    scene: Arc<Scene>,
    distances: Distances,
}

impl Work {
    /// The forward pass at `q` into the state's data.
    fn state_at(&mut self, chain: &kinematics::Chain, q: &[f64]) -> Result<()> {
        self.passes += 1;
        let poses = fk(chain, &mut self.state, q)?;
        if let Some(near) = &mut self.near {
            geometry::distances(&near.scene, poses, &mut near.distances)?;
        }
        Ok(())
    }

    /// The forward pass at `q` into the stages' data.
    fn stage_at(&mut self, chain: &kinematics::Chain, q: &[f64]) -> Result<&Poses> {
        self.passes += 1;
        Ok(fk(chain, &mut self.stage, q)?)
    }
}

/// Scratch of one dynamics evaluation.
#[derive(Debug)]
struct Scratch {
    data: Data,
    tau: DVector<f64>,
    force: ForceScratch,
    /// l zeros: the force of a removed object.
    zero_force: DVector<f64>,
}

/// A fixed-step simulation of a [`System`] (the chain's rigid-body dynamics with URDF
/// joint damping, the task object closing the chain at the contact point ([`Object`]),
/// external wrenches, the tracked points) under a controller ([`ControlLaw`]) and extra
/// joint forces ([`JointForce`]): the integrator and the recording. Built with
/// [`Simulation::new`] (or [`Simulation::of`]) and the `with_*` methods, then
/// [`Simulation::run`].
///
/// Per step: the controller is sampled once at the state the step starts from (it may
/// re-solve its gains there: zero-order hold), then the integrator evaluates
/// `a = ABA(q, v, tau_ctrl(q, v) - damping v + tau_object(q, v) + Σ J_p^T w_p)` at each
/// stage (a force acts from its `start` time on, judged at the stage time), with one
/// forward pass per state evaluated serving the controller (its sample at the step's
/// start: [`ControlLaw::sample_at`]), the joint forces, the Jacobians, ABA and the
/// recording: 4 per RK4 step, 1 per semi-implicit Euler step.
#[derive(Debug)]
pub struct Simulation {
    system: System,
    controller: Option<Box<dyn ControlLaw + Send>>,
    joint_forces: Vec<Box<dyn JointForce + Send>>,
    integrator: Integrator,
    record_every: usize,
    work: Work,
}

/// Checks a time step `dt` \[s\]: positive and finite. The one check of it, for
/// [`Simulation::run`] and for a loader that checks its settings when it reads them.
///
/// # Errors
/// [`Error::InvalidSetting`] (`time step`).
pub fn check_step(dt: f64) -> Result<()> {
    if dt > 0.0 && dt.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidSetting {
            what: "time step",
            reason: format!("dt = {dt} s must be positive and finite"),
        })
    }
}

/// Checks a run's duration \[s\]: non-negative and finite (see [`check_step`]).
///
/// # Errors
/// [`Error::InvalidSetting`] (`duration`).
pub fn check_duration(duration: f64) -> Result<()> {
    if duration >= 0.0 && duration.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidSetting {
            what: "duration",
            reason: format!("{duration} s must be non-negative and finite"),
        })
    }
}

impl Simulation {
    /// A simulation of `model` whose forces, displacements and object use the task space
    /// `space`; gravity 0, RK4, recording every step, no object, forces or controller.
    pub fn new(model: Model, space: TaskSpace) -> Self {
        Self::of(System::new(model, space))
    }

    /// A simulation of `system`: RK4, recording every step, no controller or joint
    /// forces. Its rest poses are set again at the start of each run.
    pub fn of(system: System) -> Self {
        let work = Work {
            state: kinematics::Data::with_axes(system.model().chain()),
            stage: kinematics::Data::with_axes(system.model().chain()),
            scratch: Scratch {
                data: Data::new(system.model()),
                tau: DVector::zeros(system.model().nv()),
                force: ForceScratch::new(&system),
                zero_force: DVector::zeros(system.space().dim()),
            },
            passes: 0,
            near: None,
        };
        Simulation {
            system,
            controller: None,
            joint_forces: Vec::new(),
            integrator: Integrator::Rk4,
            record_every: 1,
            work,
        }
    }

    /// Sizes the scratch for the system again (after a change).
    fn resized(mut self) -> Self {
        self.work.scratch = Scratch {
            data: Data::new(self.system.model()),
            tau: DVector::zeros(self.system.model().nv()),
            force: ForceScratch::new(&self.system),
            zero_force: DVector::zeros(self.system.space().dim()),
        };
        self
    }

    /// With gravity [m/s^2, base frame] ([`System::with_gravity`]).
    ///
    /// # Errors
    /// [`dynamics::Error::Input`].
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Result<Self> {
        self.system = self.system.with_gravity(gravity)?;
        Ok(self.resized())
    }

    /// With the task object; its mass (if any) is added to the contact link's body
    /// ([`System::with_object`]).
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] if its task space is not the simulation's,
    /// [`Error::Kinematics`] if the chain does not carry the contact link.
    pub fn with_object(mut self, object: Object) -> Result<Self> {
        self.system = self.system.with_object(object)?;
        Ok(self.resized())
    }

    /// With an external wrench ([`System::with_force`]).
    ///
    /// # Errors
    /// [`dynamics::Error::Input`] for its value,
    /// [`Error::Kinematics`] for a link the chain does not carry.
    pub fn with_force(mut self, force: ExternalForce) -> Result<Self> {
        self.system = self.system.with_force(force)?;
        Ok(self.resized())
    }

    /// With an external wrench that acts through the task object
    /// ([`System::with_object_force`]): off while the object is removed.
    ///
    /// # Errors
    /// As [`Simulation::with_force`].
    pub fn with_object_force(mut self, force: ExternalForce) -> Result<Self> {
        self.system = self.system.with_object_force(force)?;
        Ok(self.resized())
    }

    /// With the task object taken away during each interval `[from, until)` \[s\]
    /// ([`System::with_object_removed`]): its spring, its damper and the wrenches that act
    /// through it exert nothing then, the recorded contact force is zero, and the
    /// controller is told ([`ControlLaw::contact`]).
    ///
    /// # Errors
    /// As [`System::with_object_removed`].
    pub fn with_object_removed(mut self, intervals: &[[f64; 2]]) -> Result<Self> {
        self.system = self.system.with_object_removed(intervals)?;
        Ok(self)
    }

    /// With obstacles: at every state a step starts from, the simulation runs the narrow
    /// phase of every link-obstacle pair of `scene` (the obstacles at their scene poses)
    /// on that state's forward pass, and hands it to the controller's sample
    /// ([`ControlLaw::sample_near`]), the joint forces of the first stage
    /// ([`JointForce::add_torque_near`]) and the recording ([`JointForce::record_near`]):
    /// one query per state for the point selection and the contact together. The scene is
    /// shared, not copied.
    ///
    /// # Errors
    /// [`Error::Kinematics`] if the scene has a link the chain does not carry (a scene of
    /// another chain).
    pub fn with_obstacles(mut self, scene: Arc<Scene>) -> Result<Self> {
        let chain = self.system.model().chain();
        for link in scene.links() {
            chain.link(link.link())?;
        }
        self.work.near = Some(Near {
            distances: Distances::new(&scene),
            scene,
        });
        Ok(self)
    }

    /// The narrow-phase queries the simulation ran itself ([`Simulation::with_obstacles`]):
    /// one per state a step starts from, plus one at the start of a run; 0 without
    /// obstacles.
    pub fn distance_queries(&self) -> u64 {
        self.work.near.as_ref().map_or(0, |n| n.distances.queries())
    }

    /// With a controller.
    pub fn with_controller(mut self, controller: Box<dyn ControlLaw + Send>) -> Self {
        self.controller = Some(controller);
        self
    }

    /// With an extra joint-space force, added at every stage after the controller's
    /// (several add up, in the order given).
    pub fn with_joint_force(mut self, force: Box<dyn JointForce + Send>) -> Self {
        self.joint_forces.push(force);
        self
    }

    /// The extra joint-space forces, in the order given.
    pub fn joint_forces(&self) -> &[Box<dyn JointForce + Send>] {
        &self.joint_forces
    }

    /// Tracks a point's displacement in the trace ([`System::with_tracked`]).
    ///
    /// # Errors
    /// [`Error::Kinematics`] for a link the chain does not carry.
    pub fn with_tracked(mut self, point: TrackedPoint) -> Result<Self> {
        self.system = self.system.with_tracked(point)?;
        Ok(self.resized())
    }

    /// With another integrator.
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        self.integrator = integrator;
        self
    }

    /// Records every `n`-th step only (n ≥ 1; the first and last states are always
    /// recorded).
    pub fn with_record_every(mut self, n: usize) -> Self {
        self.record_every = n.max(1);
        self
    }

    /// The model (with the object's mass, if any).
    pub fn model(&self) -> &Model {
        self.system.model()
    }

    /// The closed chain simulated.
    pub fn system(&self) -> &System {
        &self.system
    }

    /// The controller, if any.
    pub fn controller(&self) -> Option<&(dyn ControlLaw + Send)> {
        self.controller.as_deref()
    }

    /// Takes the controller back (to read its state after a run).
    pub fn take_controller(&mut self) -> Option<Box<dyn ControlLaw + Send>> {
        self.controller.take()
    }

    /// The forward passes ([`kinematics::fk()`]) the simulation ran so far: one per state
    /// its integrator evaluates (RK4: 4 per step, the step's start shared by the
    /// controller's sample, the first stage and the recording), plus one at the start of
    /// a run and one per [`Simulation::set_rest`] and [`Simulation::energy`].
    pub fn forward_passes(&self) -> u64 {
        self.work.passes
    }

    /// Sets the rest pose of the object and the initial poses of the tracked points from
    /// `q0` ([`Simulation::run`] does this itself).
    ///
    /// # Errors
    /// [`dynamics::Error::Input`].
    pub fn set_rest(&mut self, q0: &[f64]) -> Result<()> {
        let poses = self.work.stage_at(self.system.model().chain(), q0)?;
        self.system.set_rest(poses);
        Ok(())
    }

    /// Kinetic, gravity and spring energy at (`q`, `v`), the spring measured from the rest
    /// pose of the last [`Simulation::set_rest`] or [`Simulation::run`].
    ///
    /// # Errors
    /// [`dynamics::Error::Input`].
    pub fn energy(&mut self, q: &[f64], v: &[f64]) -> Result<SystemEnergy> {
        let s = &self.system;
        let e = energy(s.model(), &mut self.work.scratch.data, q, v, s.gravity())?;
        let poses = self.work.stage_at(s.model().chain(), q)?;
        let spring = s.spring_potential(poses);
        let mut joint_forces = 0.0;
        for f in &mut self.joint_forces {
            joint_forces += f.potential(q, poses).map_err(|source| Error::JointForce {
                time: f64::NAN,
                source,
            })?;
        }
        Ok(SystemEnergy {
            kinetic: e.kinetic,
            gravity: e.potential,
            spring,
            joint_forces,
        })
    }

    /// Runs from (`q0`, `v0`) for `duration` \[s\] in steps of `dt` \[s\] (the step count is
    /// `round(duration / dt)`), calling `progress` with the fraction done (about 100
    /// times). The object's rest pose and the tracked points' initial poses are taken at
    /// `q0`.
    ///
    /// # Errors
    /// [`dynamics::Error::Input`] for `q0`, `v0`;
    /// [`Error::InvalidSetting`] for a non-positive `dt` or negative `duration`;
    /// [`Error::Diverged`] if the state stops being finite; [`Error::Controller`] if the
    /// controller fails; [`dynamics::Error::SingularMassMatrix`].
    pub fn run(
        &mut self,
        q0: &[f64],
        v0: &[f64],
        duration: f64,
        dt: f64,
        mut progress: impl FnMut(f64),
    ) -> Result<Trace> {
        let nv = self.system.model().nv();
        check_vector("q0", q0, nv)?;
        check_vector("v0", v0, nv)?;
        check_step(dt)?;
        check_duration(duration)?;
        self.set_rest(q0)?;
        let steps = (duration / dt).round() as usize;
        let mut trace = Trace {
            space: self.system.space(),
            joint_names: self
                .system
                .model()
                .chain()
                .joint_names()
                .iter()
                .map(|s| (*s).to_owned())
                .collect(),
            point_names: self
                .system
                .tracked()
                .iter()
                .map(|t| t.name.clone())
                .collect(),
            time: Vec::new(),
            q: Vec::new(),
            v: Vec::new(),
            displacement: Vec::new(),
            contact_force: Vec::new(),
            channels: self
                .joint_forces
                .iter()
                .flat_map(|f| f.channels())
                .collect(),
            channel_values: Vec::new(),
        };
        let mut q = DVector::from_column_slice(q0);
        let mut v = DVector::from_column_slice(v0);
        let mut stages = Stages::new(nv);
        // Each joint force's number of channels, asked once (not at every record).
        let channel_counts: Vec<usize> = self
            .joint_forces
            .iter()
            .map(|f| f.channels().len())
            .collect();
        self.work.state_at(self.system.model().chain(), q0)?;
        self.record(0.0, &q, &v, &channel_counts, &mut trace)?;
        let report_every = (steps / 100).max(1);
        for step in 0..steps {
            let t = step as f64 * dt;
            if let Some(c) = &mut self.controller {
                let (q, v, poses) = (q.as_slice(), v.as_slice(), self.work.state.poses());
                if self.system.object().is_some() {
                    // The contact as the controller's sensors would see it at this state.
                    let present = self.system.object_present(t);
                    let force = if !c.wants_contact_force() {
                        &[][..]
                    } else if present {
                        let w = &mut self.work.scratch.force;
                        match self.system.object_force(w, poses, v)? {
                            Some(f) => f.as_slice(),
                            None => &[][..],
                        }
                    } else {
                        self.work.scratch.zero_force.as_slice()
                    };
                    c.contact(t, present, force)
                        .map_err(|source| Error::Controller { time: t, source })?;
                }
                match &self.work.near {
                    Some(near) => c.sample_near(t, q, v, poses, &near.distances),
                    None => c.sample_at(t, q, v, poses),
                }
                .map_err(|source| Error::Controller { time: t, source })?;
            }
            match self.integrator {
                Integrator::Rk4 => stages.rk4(
                    &self.system,
                    &mut self.controller,
                    &mut self.joint_forces,
                    &mut self.work,
                    t,
                    dt,
                    &mut q,
                    &mut v,
                )?,
                Integrator::SemiImplicitEuler => {
                    acceleration(
                        &self.system,
                        self.controller.as_deref_mut(),
                        &mut self.joint_forces,
                        &mut self.work.scratch,
                        self.work.state.poses(),
                        self.work.near.as_ref().map(|n| &n.distances),
                        t,
                        q.as_slice(),
                        v.as_slice(),
                    )?;
                    v.axpy(dt, self.work.scratch.data.ddq(), 1.0);
                    q.axpy(dt, &v, 1.0);
                }
            }
            if q.iter().chain(v.iter()).any(|x| !x.is_finite()) {
                return Err(Error::Diverged { time: t + dt });
            }
            // The next state's forward pass: its recording and the next step share it.
            self.work
                .state_at(self.system.model().chain(), q.as_slice())?;
            let done = step + 1;
            if done % self.record_every == 0 || done == steps {
                self.record(done as f64 * dt, &q, &v, &channel_counts, &mut trace)?;
            }
            if done % report_every == 0 || done == steps {
                progress(done as f64 / steps as f64);
            }
        }
        Ok(trace)
    }

    fn record(
        &mut self,
        t: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
        channel_counts: &[usize],
        trace: &mut Trace,
    ) -> Result<()> {
        let s = &self.system;
        let poses = self.work.state.poses();
        let disp = (0..s.tracked().len())
            .map(|i| s.displacement(poses, i))
            .collect();
        if let Some(force) = s.object_force(&mut self.work.scratch.force, poses, v.as_slice())? {
            // A removed object exerts nothing.
            if s.object_present(t) {
                trace.contact_force.push(force.clone());
            } else {
                trace.contact_force.push(DVector::zeros(force.len()));
            }
        }
        if !trace.channels.is_empty() {
            let mut values = DVector::zeros(trace.channels.len());
            let mut at = 0;
            let near = self.work.near.as_ref().map(|n| &n.distances);
            for (f, &n) in self.joint_forces.iter_mut().zip(channel_counts) {
                let (q, v, out) = (
                    q.as_slice(),
                    v.as_slice(),
                    &mut values.as_mut_slice()[at..at + n],
                );
                match near {
                    Some(d) => f.record_near(t, q, v, poses, d, out),
                    None => f.record(t, q, v, poses, out),
                }
                .map_err(|source| Error::JointForce { time: t, source })?;
                at += n;
            }
            trace.channel_values.push(values);
        }
        trace.time.push(t);
        trace.q.push(q.clone());
        trace.v.push(v.clone());
        trace.displacement.push(disp);
        Ok(())
    }
}

/// One dynamics evaluation at (`q`, `v`), `poses` the forward pass at `q`: leaves the
/// accelerations in `w.data.ddq`. The one forward pass serves the controller, the joint
/// forces, the object's and the forces' Jacobians and ABA.
#[allow(clippy::too_many_arguments)]
fn acceleration(
    s: &System,
    controller: Option<&mut (dyn ControlLaw + Send + 'static)>,
    joint_forces: &mut [Box<dyn JointForce + Send>],
    w: &mut Scratch,
    poses: &Poses,
    distances: Option<&Distances>,
    t: f64,
    q: &[f64],
    v: &[f64],
) -> Result<()> {
    w.tau.fill(0.0);
    if let Some(c) = controller {
        c.torque(t, q, v, poses, w.tau.as_mut_slice())
            .map_err(|source| Error::Controller { time: t, source })?;
    }
    for f in joint_forces.iter_mut() {
        let tau = w.tau.as_mut_slice();
        match distances {
            Some(d) => f.add_torque_near(t, q, v, poses, d, tau),
            None => f.add_torque(t, q, v, poses, tau),
        }
        .map_err(|source| Error::JointForce { time: t, source })?;
    }
    s.add_passive_force(&mut w.force, poses, t, v, &mut w.tau)?;
    aba_at(
        s.model(),
        &mut w.data,
        poses,
        v,
        w.tau.as_slice(),
        s.gravity(),
    )?;
    Ok(())
}

/// RK4 stage storage, sized once per run.
struct Stages {
    q: DVector<f64>,
    v: DVector<f64>,
    kq: [DVector<f64>; 4],
    kv: [DVector<f64>; 4],
}

impl Stages {
    fn new(nv: usize) -> Self {
        let z = DVector::zeros(nv);
        Stages {
            q: z.clone(),
            v: z.clone(),
            kq: [z.clone(), z.clone(), z.clone(), z.clone()],
            kv: [z.clone(), z.clone(), z.clone(), z],
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn rk4(
        &mut self,
        s: &System,
        ctrl: &mut Option<Box<dyn ControlLaw + Send>>,
        joint_forces: &mut [Box<dyn JointForce + Send>],
        w: &mut Work,
        t: f64,
        h: f64,
        q: &mut DVector<f64>,
        v: &mut DVector<f64>,
    ) -> Result<()> {
        const NODES: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
        for (stage, node) in NODES.iter().enumerate() {
            if stage == 0 {
                self.q.copy_from(q);
                self.v.copy_from(v);
            } else {
                let c = node * h;
                self.q.copy_from(q);
                self.q.axpy(c, &self.kq[stage - 1], 1.0);
                self.v.copy_from(v);
                self.v.axpy(c, &self.kv[stage - 1], 1.0);
            }
            // The first stage is the step's state, whose forward pass is made.
            let (poses, distances) = if stage == 0 {
                (w.state.poses(), w.near.as_ref().map(|n| &n.distances))
            } else {
                w.passes += 1;
                (
                    fk(s.model().chain(), &mut w.stage, self.q.as_slice())?,
                    None,
                )
            };
            acceleration(
                s,
                ctrl.as_deref_mut(),
                joint_forces,
                &mut w.scratch,
                poses,
                distances,
                t + node * h,
                self.q.as_slice(),
                self.v.as_slice(),
            )?;
            self.kq[stage].copy_from(&self.v);
            self.kv[stage].copy_from(w.scratch.data.ddq());
        }
        for (x, k) in [(q, &self.kq), (v, &self.kv)] {
            x.axpy(h / 6.0, &k[0], 1.0);
            x.axpy(h / 3.0, &k[1], 1.0);
            x.axpy(h / 3.0, &k[2], 1.0);
            x.axpy(h / 6.0, &k[3], 1.0);
        }
        Ok(())
    }
}
