//! [`System`]: the closed chain described once (arm, task object, loads, gravity, tracked
//! points), for the simulation, the statics and the modes alike.

use kinematics::{Data as KinematicsData, Frame, LinkPoint, Poses, TaskSpace, fk, jacobian_into};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix6xX, Point3, Rotation3, Translation3, Vector3, Vector6,
};

use dynamics::{ExternalForce, Model, check_vector};

use crate::error::{Error, Result};
use crate::object::{Object, SpringScratch, pose_error};

/// A point whose displacement the trace (and the statics' report) records.
#[derive(Debug, Clone)]
pub struct TrackedPoint {
    /// Its name (CSV columns `d_<name>_<row>`).
    pub name: String,
    /// Where it is.
    pub point: LinkPoint,
    /// Orientation of its frame relative to the base; displacements are in these axes.
    pub rotation: Rotation3<f64>,
}

/// The frame at a link point with the link's orientation, in the base frame: the contact
/// frame of the object, the frame a tracked point's displacement is measured in.
pub fn frame_pose(poses: &Poses, point: &LinkPoint) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(poses.point(point).coords),
        poses.link(point.link).rotation,
    )
}

/// The poses the system measures from, taken at one configuration ([`System::set_rest`]).
#[derive(Debug, Clone)]
struct Rest {
    /// The contact frame (the object spring's rest pose).
    object: Isometry3<f64>,
    /// Each tracked point's frame.
    tracked: Vec<Isometry3<f64>>,
    /// Each force's point [m, base frame] (a pure force's potential is measured from it).
    forces: Vec<Point3<f64>>,
}

/// The closed chain, described once: the rigid-body model of the arm (URDF joint damping,
/// the object's mass added to the contact link's body), the task space, gravity, the task
/// object ([`Object`]: spring, damper, rest pose), the external wrenches and the points
/// whose displacements are reported, with the poses they are measured from.
///
/// What it computes from one forward pass at `q` (the caller's [`kinematics::fk()`]): the
/// passive generalised force ([`System::add_passive_force`]: joint damping, object, wrenches),
/// the tracked points' displacements ([`System::displacement`]), and the passive damping of
/// the linearised chain ([`System::passive_damping`]). [`crate::Simulation`] adds the
/// controller, the joint forces and the integrator; the statics add their gains and Newton.
///
/// Built with [`System::new`] and the `with_*` methods; the rest poses are those of the
/// last [`System::set_rest`] (the identity before).
#[derive(Debug, Clone)]
pub struct System {
    model: Model,
    space: TaskSpace,
    gravity: Vector3<f64>,
    object: Option<Object>,
    forces: Vec<ExternalForce>,
    /// Each force as a base-frame `[f; m]`, computed once.
    wrenches: Vec<Vector6<f64>>,
    /// Per force: it acts through the object ([`System::with_object_force`]).
    on_object: Vec<bool>,
    /// The intervals `[from, until)` \[s\] during which the object is taken away
    /// ([`System::with_object_removed`]), in time order.
    removed: Vec<[f64; 2]>,
    tracked: Vec<TrackedPoint>,
    rest: Rest,
}

/// Scratch of [`System::add_passive_force`], sized once for a system.
#[derive(Debug, Clone)]
pub struct ForceScratch {
    jac: Matrix6xX<f64>,
    spring: SpringScratch,
    /// The object's generalised force alone ([`System::object_force`]).
    tau: DVector<f64>,
}

impl ForceScratch {
    /// Scratch for `system`.
    pub fn new(system: &System) -> Self {
        ForceScratch {
            jac: Matrix6xX::zeros(system.model.nv()),
            spring: SpringScratch::new(system.space.dim()),
            tau: DVector::zeros(system.model.nv()),
        }
    }

    /// The object's task-frame force `-K_o e - D ė` of the last
    /// [`System::add_passive_force`] (l rows) [N, N m].
    pub fn object_force(&self) -> &DVector<f64> {
        &self.spring.force
    }
}

impl System {
    /// The closed chain of `model` in the task space `space`: gravity 0, no object, forces
    /// or tracked points.
    pub fn new(model: Model, space: TaskSpace) -> Self {
        System {
            model,
            space,
            gravity: Vector3::zeros(),
            object: None,
            forces: Vec::new(),
            wrenches: Vec::new(),
            on_object: Vec::new(),
            removed: Vec::new(),
            tracked: Vec::new(),
            rest: Rest {
                object: Isometry3::identity(),
                tracked: Vec::new(),
                forces: Vec::new(),
            },
        }
    }

    /// With gravity [m/s^2, base frame].
    ///
    /// # Errors
    /// [`dynamics::Error::Input`].
    pub fn with_gravity(mut self, gravity: Vector3<f64>) -> Result<Self> {
        check_vector("gravity", gravity.as_slice(), 3)?;
        self.gravity = gravity;
        Ok(self)
    }

    /// With the task object; its mass (if any) is added to the contact link's body.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] if its task space is not the system's,
    /// [`Error::Kinematics`] if the chain does not carry the contact link.
    pub fn with_object(mut self, object: Object) -> Result<Self> {
        if object.space != self.space {
            return Err(Error::InvalidSetting {
                what: "object task space",
                reason: format!(
                    "the object is {} but the system is {}",
                    object.space.name(),
                    self.space.name()
                ),
            });
        }
        self.model.chain().link(object.contact.link)?;
        if let Some(body) = &object.mass {
            self.model.add_body(&object.contact, body)?;
        }
        self.object = Some(object);
        Ok(self)
    }

    /// With an external wrench.
    ///
    /// # Errors
    /// [`dynamics::Error::Input`] for its value
    /// or start, [`Error::Kinematics`] for a link the chain does not carry.
    pub fn with_force(mut self, force: ExternalForce) -> Result<Self> {
        check_vector(
            "external force value",
            force.value.as_slice(),
            self.space.dim(),
        )?;
        check_vector("external force start", &[force.start], 1)?;
        self.model.chain().link(force.point.link)?;
        self.wrenches.push(force.base_wrench(self.space));
        self.forces.push(force);
        self.on_object.push(false);
        self.rest.forces.push(Point3::origin());
        Ok(self)
    }

    /// With an external wrench that acts through the task object (a push on the object at
    /// the contact): as [`System::with_force`], but off while the object is removed
    /// ([`System::with_object_removed`]), since nothing is then there to push the arm.
    ///
    /// # Errors
    /// As [`System::with_force`].
    pub fn with_object_force(self, force: ExternalForce) -> Result<Self> {
        let mut s = self.with_force(force)?;
        if let Some(last) = s.on_object.last_mut() {
            *last = true;
        }
        Ok(s)
    }

    /// With the task object taken away during each interval `[from, until)` \[s\]
    /// (`until` may be `f64::INFINITY`: for the rest of the run): then its spring and
    /// damper exert no force ([`System::add_passive_force`]), nor do the wrenches that act
    /// through it ([`System::with_object_force`]); it comes back at `until` with its rest
    /// pose of the start. Replaces any intervals given before.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] (`object removal`) without an object, or for intervals
    /// [`check_removal`] refuses.
    pub fn with_object_removed(mut self, intervals: &[[f64; 2]]) -> Result<Self> {
        let bad = |reason: String| Error::InvalidSetting {
            what: "object removal",
            reason,
        };
        if self.object.is_none() && !intervals.is_empty() {
            return Err(bad("the system has no object to remove".into()));
        }
        check_removal(intervals).map_err(bad)?;
        self.removed = intervals.to_vec();
        Ok(self)
    }

    /// Whether the task object is there at time `t` \[s\]: the system has one and `t` is
    /// in none of the intervals of [`System::with_object_removed`].
    pub fn object_present(&self, t: f64) -> bool {
        self.object.is_some() && !self.removed.iter().any(|&[a, b]| a <= t && t < b)
    }

    /// The intervals `[from, until)` \[s\] during which the object is removed.
    pub fn object_removed(&self) -> &[[f64; 2]] {
        &self.removed
    }

    /// The same system without its external wrenches (the statics' unloaded chain).
    pub fn without_forces(mut self) -> Self {
        self.forces.clear();
        self.wrenches.clear();
        self.on_object.clear();
        self.rest.forces.clear();
        self
    }

    /// Tracks a point's displacement.
    ///
    /// # Errors
    /// [`Error::Kinematics`] for a link the chain does not carry.
    pub fn with_tracked(mut self, point: TrackedPoint) -> Result<Self> {
        self.model.chain().link(point.point.link)?;
        self.tracked.push(point);
        self.rest.tracked.push(Isometry3::identity());
        Ok(self)
    }

    /// Sets the rest poses (the object's contact frame, the tracked points' frames, the
    /// forces' points) from the forward pass `poses`.
    pub fn set_rest(&mut self, poses: &Poses) {
        if let Some(o) = &self.object {
            self.rest.object = frame_pose(poses, &o.contact);
        }
        for (rest, t) in self.rest.tracked.iter_mut().zip(&self.tracked) {
            *rest = frame_pose(poses, &t.point);
        }
        for (rest, f) in self.rest.forces.iter_mut().zip(&self.forces) {
            *rest = poses.point(&f.point);
        }
    }

    /// [`System::set_rest`] at `q` on a forward pass of its own.
    ///
    /// # Errors
    /// [`kinematics::Error`] for a `q` of the wrong size or not finite.
    pub fn set_rest_at(&mut self, q: &[f64]) -> Result<()> {
        let mut data = KinematicsData::new(self.model.chain());
        let poses = fk(self.model.chain(), &mut data, q)?;
        self.set_rest(poses);
        Ok(())
    }

    /// The rigid-body model (with the object's mass, if any).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The task space of the object, the forces and the displacements.
    pub fn space(&self) -> TaskSpace {
        self.space
    }

    /// Gravity [m/s^2, base frame].
    pub fn gravity(&self) -> &Vector3<f64> {
        &self.gravity
    }

    /// The task object, if any.
    pub fn object(&self) -> Option<&Object> {
        self.object.as_ref()
    }

    /// The object's rest pose (the contact frame at the last [`System::set_rest`]).
    pub fn object_rest(&self) -> &Isometry3<f64> {
        &self.rest.object
    }

    /// The external wrenches, in the order given.
    pub fn forces(&self) -> &[ExternalForce] {
        &self.forces
    }

    /// The external wrenches as base-frame `[f; m]` \[N, N m\], in the order given.
    pub fn wrenches(&self) -> &[Vector6<f64>] {
        &self.wrenches
    }

    /// Each force's point at the last [`System::set_rest`] [m, base frame].
    pub fn force_rest(&self) -> &[Point3<f64>] {
        &self.rest.forces
    }

    /// The tracked points, in the order given.
    pub fn tracked(&self) -> &[TrackedPoint] {
        &self.tracked
    }

    /// Tracked point `i`'s displacement from its rest pose, in its frame, on the forward
    /// pass `poses`: `[R^T (p - p_0); R^T log(R_link R_link,0^T)]` over the task space's
    /// rows [m, rad] ([`pose_error`]; `R` the point's `rotation`).
    ///
    /// # Panics
    /// If `i` is not a tracked point's index.
    pub fn displacement(&self, poses: &Poses, i: usize) -> DVector<f64> {
        let point = &self.tracked[i];
        let e = pose_error(
            &self.rest.tracked[i],
            &frame_pose(poses, &point.point),
            &point.rotation,
        );
        let rows = self.space.rows();
        DVector::from_iterator(rows.len(), rows.iter().map(|&r| e[r]))
    }

    /// Adds the passive generalised force at (`q`, `v`), `poses` the forward pass at `q`,
    /// to `tau` [N m or N]: the URDF joint damping `-d_j v_j`, the object's
    /// `-(∂e/∂q)^T (K_o e + D ė)` ([`Object`]) while it is there at time `t` \[s\]
    /// ([`System::object_present`]) and, for every wrench on at `t` (`t >= start`, and
    /// the object there for one that acts through it), `J_p^T w`. Leaves the object's
    /// task-frame force in `w.`[`object_force`](ForceScratch::object_force) (unchanged
    /// while the object is removed). Allocates nothing.
    ///
    /// # Errors
    /// [`Error::Kinematics`] from the Jacobians (poses of another chain).
    pub fn add_passive_force(
        &self,
        w: &mut ForceScratch,
        poses: &Poses,
        t: f64,
        v: &[f64],
        tau: &mut DVector<f64>,
    ) -> Result<()> {
        let chain = self.model.chain();
        for (k, d) in self.model.damping().iter().enumerate() {
            tau[k] -= d * v[k];
        }
        let present = self.object_present(t);
        if let Some(o) = self.object.as_ref().filter(|_| present) {
            jacobian_into(
                chain,
                poses,
                &o.contact,
                Frame::LocalWorldAligned,
                &mut w.jac,
            )?;
            o.add_torque(
                &self.rest.object,
                &frame_pose(poses, &o.contact),
                &w.jac,
                v,
                &mut w.spring,
                tau,
            );
        }
        for ((f, wrench), on_object) in self.forces.iter().zip(&self.wrenches).zip(&self.on_object)
        {
            if t >= f.start && (present || !on_object) {
                jacobian_into(chain, poses, &f.point, Frame::LocalWorldAligned, &mut w.jac)?;
                ExternalForce::add_torque(&w.jac, wrench, tau);
            }
        }
        Ok(())
    }

    /// The object's task-frame force `-K_o e - D ė` at (`q`, `v`), `poses` the forward
    /// pass at `q` (l rows) [N, N m], as if it were there (whatever
    /// [`System::object_present`] says); `None` without an object. Allocates nothing.
    ///
    /// # Errors
    /// As [`System::add_passive_force`].
    pub fn object_force<'w>(
        &self,
        w: &'w mut ForceScratch,
        poses: &Poses,
        v: &[f64],
    ) -> Result<Option<&'w DVector<f64>>> {
        let Some(o) = &self.object else {
            return Ok(None);
        };
        jacobian_into(
            self.model.chain(),
            poses,
            &o.contact,
            Frame::LocalWorldAligned,
            &mut w.jac,
        )?;
        w.tau.fill(0.0);
        o.add_torque(
            &self.rest.object,
            &frame_pose(poses, &o.contact),
            &w.jac,
            v,
            &mut w.spring,
            &mut w.tau,
        );
        Ok(Some(&w.spring.force))
    }

    /// The damping the chain has besides the controller's, on the forward pass `poses`
    /// (m × m) [N m s/rad]: the URDF joint damping `diag(d_j)`, plus the object's damper
    /// `E^T D_o E`, `E` the contact frame's task-frame Jacobian rows (the object error's
    /// Jacobian at rest, where `log`'s Jacobian is the identity): with the controller's
    /// `B_j`, the damping of the chain linearised at rest (`modes::decay`).
    ///
    /// # Errors
    /// [`Error::Kinematics`] from the Jacobian.
    pub fn passive_damping(&self, poses: &Poses) -> Result<DMatrix<f64>> {
        let mut passive = DMatrix::from_diagonal(self.model.damping());
        if let Some(o) = &self.object
            && let Some(d) = &o.damping
        {
            let j = kinematics::jacobian(
                self.model.chain(),
                poses,
                &o.contact,
                Frame::Oriented(o.task_rotation),
            )?;
            let rows = self.space.rows();
            let e = DMatrix::from_fn(rows.len(), self.model.nv(), |r, c| j[(rows[r], c)]);
            passive += e.transpose() * d * e;
        }
        Ok(passive)
    }

    /// The object spring's potential `½ e^T K_o e` on the forward pass `poses` \[J\] (0
    /// without an object).
    pub fn spring_potential(&self, poses: &Poses) -> f64 {
        self.object.as_ref().map_or(0.0, |o| {
            o.potential(&self.rest.object, &frame_pose(poses, &o.contact))
        })
    }
}

/// The rule for the intervals `[from, until)` \[s\] a task object is removed during
/// ([`System::with_object_removed`], and the scenario's `[simulation] object_removed`):
/// each `from` finite and not negative (the run starts at 0), each `until` after its
/// `from` (`f64::INFINITY`: for the rest of the run), the intervals in time order and not
/// overlapping.
///
/// # Errors
/// The reason, naming the interval by its 1-based place (`#2`).
pub fn check_removal(intervals: &[[f64; 2]]) -> std::result::Result<(), String> {
    let mut end = 0.0;
    for (i, &[from, until]) in intervals.iter().enumerate() {
        let n = i + 1;
        if !(from.is_finite() && from >= 0.0) {
            return Err(format!("#{n}: from = {from} s must be finite and >= 0"));
        }
        if until.is_nan() || until <= from {
            return Err(format!(
                "#{n}: until = {until} s must be after from = {from} s"
            ));
        }
        if from < end {
            return Err(format!(
                "#{n}: from = {from} s is before #{i} puts the object back ({end} s): give the entries in time order, not overlapping"
            ));
        }
        end = until;
    }
    Ok(())
}
