//! What the simulator asks of a controller: [`ControlLaw`].

use geometry::Distances;
use kinematics::Poses;

/// A controller's error, as the simulator passes it on ([`crate::Error::Controller`]).
pub type ControlError = Box<dyn std::error::Error + Send + Sync>;

/// The joint torques a controller applies to the simulated arm. The simulator samples the
/// controller once per integration step, at the state the step starts from (where a
/// controller may re-solve its gains: they are then held over the step), and asks for its
/// torque at every stage of the integrator. `multipoint-control`'s `Controller` implements
/// it with eq. (32); a controller of your own can too.
pub trait ControlLaw: std::fmt::Debug {
    /// The state at the start of a step: time `t` \[s\], joint positions `q` [rad or m] and
    /// velocities `v`.
    ///
    /// # Errors
    /// Whatever the controller reports; the simulation stops with
    /// [`crate::Error::Controller`].
    fn sample(&mut self, t: f64, q: &[f64], v: &[f64]) -> Result<(), ControlError>;

    /// [`ControlLaw::sample`] with `poses`, the forward pass at `q` the simulator made
    /// for the state (shared with the dynamics, the joint forces and the recording): what
    /// the simulator calls. By default it forgets the poses and calls `sample`; a
    /// controller that runs its own forward pass overrides it to reuse them.
    ///
    /// # Errors
    /// As [`ControlLaw::sample`].
    fn sample_at(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
    ) -> Result<(), ControlError> {
        let _ = poses;
        self.sample(t, q, v)
    }

    /// [`ControlLaw::sample_at`] with `distances`, the narrow phase the simulator ran at
    /// the state (every link-obstacle pair of the scene given to
    /// [`crate::Simulation::with_obstacles`], the obstacles at their scene poses), shared
    /// with the joint forces and the recording: what the simulator calls when it has
    /// obstacles. By default it forgets them and calls `sample_at`; a controller that
    /// queries the same scene overrides it to reuse them.
    ///
    /// # Errors
    /// As [`ControlLaw::sample`].
    fn sample_near(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        distances: &Distances,
    ) -> Result<(), ControlError> {
        let _ = distances;
        self.sample_at(t, q, v, poses)
    }

    /// Whether [`ControlLaw::contact`] reads the object's force (the simulator computes it
    /// for the law only then). By default `false`.
    fn wants_contact_force(&self) -> bool {
        false
    }

    /// The task object's contact at the state a step starts from, told just before that
    /// step's sample, at its time `t` \[s\]: `present`, whether the object is there
    /// ([`crate::System::object_present`]; the simulator's truth, for a controller told
    /// the contact state), and, if [`ControlLaw::wants_contact_force`], `force`, the
    /// task-frame force the object exerts on the contact (`-K_o e - D ė`, l rows, zero
    /// while it is removed) [N, N m], what a force sensor at the contact would measure
    /// (empty otherwise). Called only when the simulation has an object. By default
    /// ignored.
    ///
    /// # Errors
    /// As [`ControlLaw::sample`].
    fn contact(&mut self, t: f64, present: bool, force: &[f64]) -> Result<(), ControlError> {
        let _ = (t, present, force);
        Ok(())
    }

    /// Adds the controller's joint torques [N m or N] at a state within the step to `tau`;
    /// `poses` is the forward pass at `q` (shared with the dynamics).
    ///
    /// # Errors
    /// As [`ControlLaw::sample`].
    fn torque(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        tau: &mut [f64],
    ) -> Result<(), ControlError>;
}
