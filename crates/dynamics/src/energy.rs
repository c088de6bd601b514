//! Kinetic and gravitational potential energy of the chain.

use nalgebra::Vector3;

use crate::data::{Configuration, Data, compute_poses, subspace};
use crate::error::{Result, check_vector};
use crate::model::Model;

/// Mechanical energy of the chain's bodies \[J\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// `½ v^T M(q) v` \[J\].
    pub kinetic: f64,
    /// `-Σ m_i g · c_i` \[J\], zero with every centre of mass at the base origin.
    pub potential: f64,
}

impl Energy {
    /// Kinetic plus potential \[J\].
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential
    }
}

/// The kinetic energy `½ v^T M(q) v` and the gravity potential `-Σ m_i g · c_i` (centres
/// of mass in the base frame) at state (`q`, `v`) under `gravity` [m/s^2, base frame].
/// Their sum is conserved by the unforced, undamped dynamics of [`crate::aba()`].
///
/// # Errors
/// [`crate::Error::Input`].
///
/// # Examples
/// ```
/// use kinematics::{LoadOptions, Robot};
/// use nalgebra::Vector3;
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
/// let model = dynamics::Model::new(&robot.chain("base_link", "link3").unwrap());
/// let mut data = dynamics::Data::new(&model);
/// // Arm pointing straight up (+y), against gravity -y, at rest: Σ m g y_com.
/// let q = [std::f64::consts::FRAC_PI_2, 0.0, 0.0];
/// let e = dynamics::energy(&model, &mut data, &q, &[0.0; 3], &Vector3::new(0.0, -9.81, 0.0)).unwrap();
/// assert!((e.potential - 9.81 * (0.15 + 0.8 * 0.425 + 0.5 * 0.65)).abs() < 1e-12);
/// assert!(e.kinetic.abs() < 1e-15);
/// ```
pub fn energy(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    gravity: &Vector3<f64>,
) -> Result<Energy> {
    let nv = model.nv();
    check_vector("q", q, nv)?;
    check_vector("v", v, nv)?;
    check_vector("gravity", gravity.as_slice(), 3)?;
    data.check(model);
    compute_poses(model, data, Configuration::Q(q));
    let (mut kinetic, mut first_moment) = (0.0, Vector3::zeros());
    for (i, seg) in model.segments.iter().enumerate() {
        let vj = subspace(seg).scale(seg.multiplier * v[seg.variable]);
        let vi = match seg.parent {
            Some(p) => data.x[i].motion_to_child(&data.v[p]).add(&vj),
            None => vj,
        };
        data.v[i] = vi;
        kinetic += 0.5 * vi.dot(&seg.inertia.mul_motion(&vi));
        let pose = &data.pose[i];
        first_moment += pose.rot * seg.inertia.h + pose.trans * seg.inertia.mass;
    }
    Ok(Energy {
        kinetic,
        potential: -gravity.dot(&first_moment),
    })
}
