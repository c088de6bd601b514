//! Extra joint-space forces the simulator adds at every stage: [`JointForce`] (a hook for
//! interactions this crate does not model itself, such as contact with obstacles, whose
//! geometry lives elsewhere).

use geometry::Distances;
use kinematics::Poses;

use crate::law::ControlError;

/// A generalised force [N m or N per joint] that depends on the state, added to the
/// joint torques at every integrator stage, next to the controller's, the object's and
/// the external wrenches'. The simulator shares its forward pass with it, asks for its
/// stored energy (if it is conservative) in [`crate::Simulation::energy`], and records
/// the values it names ([`JointForce::channels`]) in the [`crate::Trace`].
///
/// `multipoint-contact`'s `Contact` implements it: a stiff unilateral spring-damper
/// between link parts and obstacles.
pub trait JointForce: std::fmt::Debug {
    /// Adds the generalised force at time `t` \[s\], joint positions `q` [rad or m] and
    /// velocities `v` to `tau`; `poses` is the forward pass at `q`.
    ///
    /// # Errors
    /// Whatever the force reports; the simulation stops with
    /// [`crate::Error::JointForce`].
    fn add_torque(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        tau: &mut [f64],
    ) -> Result<(), ControlError>;

    /// [`JointForce::add_torque`] with `distances`, the narrow phase the simulator ran at
    /// this state (the first stage of a step: see [`crate::ControlLaw::sample_near`]).
    /// By default it forgets them; a force that queries the same scene overrides it.
    ///
    /// # Errors
    /// As [`JointForce::add_torque`].
    fn add_torque_near(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        distances: &Distances,
        tau: &mut [f64],
    ) -> Result<(), ControlError> {
        let _ = distances;
        self.add_torque(t, q, v, poses, tau)
    }

    /// The energy stored in the force's conservative part at `q` \[J\] (0 if it has
    /// none): the undamped system's `kinetic + gravity + spring + this` is conserved when
    /// the force is the negative gradient of it.
    ///
    /// # Errors
    /// As [`JointForce::add_torque`].
    fn potential(&mut self, q: &[f64], poses: &Poses) -> Result<f64, ControlError> {
        let _ = (q, poses);
        Ok(0.0)
    }

    /// Names of the values [`JointForce::record`] writes, one trace (and CSV) column each;
    /// none by default.
    fn channels(&self) -> Vec<String> {
        Vec::new()
    }

    /// Writes the values of [`JointForce::channels`] at a recorded state (as many as
    /// there are channels) into `out`.
    ///
    /// # Errors
    /// As [`JointForce::add_torque`].
    fn record(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        out: &mut [f64],
    ) -> Result<(), ControlError> {
        let _ = (t, q, v, poses, out);
        Ok(())
    }

    /// [`JointForce::record`] with the narrow phase the simulator ran at the recorded
    /// state. By default it forgets them.
    ///
    /// # Errors
    /// As [`JointForce::add_torque`].
    fn record_near(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        poses: &Poses,
        distances: &Distances,
        out: &mut [f64],
    ) -> Result<(), ControlError> {
        let _ = distances;
        self.record(t, q, v, poses, out)
    }
}
