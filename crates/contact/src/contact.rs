//! The contact algorithms: [`compute`] (broad phase, distances, forces, generalised
//! force), [`potential`] and [`add_stiffness`] (for the statics' Newton).

use kinematics::{Frame, LinkPoint, Poses, fk, jacobian_into};
use nalgebra::{DMatrix, Vector3};

use crate::data::ContactData;
use crate::error::{Error, Result};
use crate::model::ContactModel;

/// The contact forces at joint positions `q` [rad or m] (with `poses` from
/// [`kinematics::fk()`] at `q`) and, if given, velocities `v` (for the damper; `None`:
/// at rest), added as generalised forces `Σ_pairs -f J_w^T n` [N m or N] to `tau` if
/// given. See [`ContactModel`] for the law.
///
/// Broad phase: a pair whose distance at its last query, less the most its link can have
/// moved since, is still positive cannot touch: it is not queried and has no force.
/// The others are queried ([`geometry::distances_where`]), and their distances and the
/// configuration become their new reference. Allocates nothing.
///
/// # Errors
/// [`Error::Input`] for `q`, `v` or `tau` of the wrong length; geometry and
/// kinematics failures.
///
/// # Examples
/// ```
/// use contact::{ContactData, ContactModel};
/// use geometry::{Obstacle, ObstacleShape, Scene};
/// use kinematics::{fk, Data, LoadOptions, Robot};
/// use nalgebra::Vector3;
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default())?;
/// let chain = robot.chain("base_link", "link3")?;
/// // A ball reaching 1 mm into the top of link 1's box (0.3 x 0.02 x 0.02 m, along x).
/// let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.05 })
///     .at(Vector3::new(0.15, 0.059, 0.0), Vector3::zeros());
/// let scene = Scene::new(&robot, &chain, &[ball])?;
/// let model = ContactModel::new(&chain, scene, 1e5, 0.0)?;
/// let mut data = ContactData::new(&model);
/// let mut kin = Data::new(&chain);
/// let q = [0.0; 3];
/// let mut tau = [0.0; 3];
/// let pairs = contact::compute(&model, &mut data, fk(&chain, &mut kin, &q)?, &q, None, Some(&mut tau))?;
/// let p = pairs.iter().find(|p| p.penetration > 0.0).unwrap();
/// assert!((p.penetration - 0.001).abs() < 1e-9 && (p.force - 100.0).abs() < 1e-4);
/// // 100 N down (-y) at x = 0.15 m: -15 N m about joint 1.
/// assert!((tau[0] + 15.0).abs() < 1e-4);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn compute<'d>(
    model: &ContactModel,
    data: &'d mut ContactData,
    poses: &Poses,
    q: &[f64],
    v: Option<&[f64]>,
    tau: Option<&mut [f64]>,
) -> Result<&'d [crate::PairContact]> {
    check_lengths(model, q, v, tau.as_deref())?;
    let wanted = data.broad.mark(&model.scene, q);
    data.queried = wanted > 0;
    if wanted == 0 {
        data.counts[1] += 1;
    } else {
        data.counts[0] += 1;
        data.counts[2] += wanted as u64;
        let flags = data.broad.wanted();
        geometry::distances_where(&model.scene, poses, &mut data.distances, |i| flags[i])?;
        data.broad.record(&data.distances, q);
    }
    forces(model, data, poses, v, tau)
}

/// [`compute`] with `distances`, the narrow phase the caller ran at the same state on
/// the scene's obstacles (every pair; a simulator shares one query per state between the
/// point selection and the contact): no broad phase and no query of its own, every pair
/// becomes its own reference. That holds when the caller placed the obstacles where this
/// data has them; otherwise (an obstacle moved by [`ContactData::set_obstacle_pose`]) it
/// is [`compute`]. Allocates nothing.
///
/// # Errors
/// As [`compute`]; [`Error::Geometry`] for distances of another scene.
pub fn compute_near<'d>(
    model: &ContactModel,
    data: &'d mut ContactData,
    poses: &Poses,
    distances: &geometry::Distances,
    q: &[f64],
    v: Option<&[f64]>,
    tau: Option<&mut [f64]>,
) -> Result<&'d [crate::PairContact]> {
    if !data.distances.same_obstacle_poses(distances) {
        // The caller saw the obstacles elsewhere (this data moved one): query.
        return compute(model, data, poses, q, v, tau);
    }
    check_lengths(model, q, v, tau.as_deref())?;
    data.distances.copy_pairs_from(distances)?;
    data.broad.want_all();
    data.broad.record(&data.distances, q);
    data.queried = false;
    forces(model, data, poses, v, tau)
}

/// Checks `q`, `v` and `tau` have one entry per chain variable.
fn check_lengths(
    model: &ContactModel,
    q: &[f64],
    v: Option<&[f64]>,
    tau: Option<&[f64]>,
) -> Result<()> {
    let nq = model.chain.nq();
    for (what, got) in [
        ("q", Some(q.len())),
        ("v", v.map(<[f64]>::len)),
        ("tau", tau.map(<[f64]>::len)),
    ] {
        if let Some(got) = got
            && got != nq
        {
            return Err(Error::Input(numeric::InputError::Dimension {
                what,
                expected: nq,
                got,
            }));
        }
    }
    Ok(())
}

/// The forces of the wanted pairs from the distances in `data` (see [`compute`]).
fn forces<'d>(
    model: &ContactModel,
    data: &'d mut ContactData,
    poses: &Poses,
    v: Option<&[f64]>,
    tau: Option<&mut [f64]>,
) -> Result<&'d [crate::PairContact]> {
    let mut tau = tau;
    let wanted = data.broad.wanted();
    for (i, d) in data.distances.pairs().iter().enumerate() {
        let pair = &mut data.pairs[i];
        pair.penetration = 0.0;
        pair.force = 0.0;
        if !wanted[i] {
            pair.distance = f64::INFINITY;
            continue;
        }
        pair.distance = d.distance;
        pair.point_link = d.point_link;
        pair.normal = d.normal;
        // A NaN distance makes no force.
        if d.distance.is_nan() || d.distance >= 0.0 {
            continue;
        }
        let penetration = -d.distance;
        let point = LinkPoint::new(d.link, d.point_link.coords);
        jacobian_into(
            &model.chain,
            poses,
            &point,
            Frame::LocalWorldAligned,
            &mut data.jac,
        )?;
        let rate = match v {
            Some(v) => {
                let mut velocity = Vector3::zeros();
                for (c, vc) in v.iter().enumerate() {
                    velocity += data.jac.fixed_view::<3, 1>(0, c) * *vc;
                }
                d.normal.dot(&velocity)
            }
            None => 0.0,
        };
        let force = (model.stiffness * penetration + model.damping * rate).max(0.0);
        pair.penetration = penetration;
        pair.force = force;
        if let Some(t) = tau.as_deref_mut() {
            for (c, tc) in t.iter_mut().enumerate() {
                *tc -= force * d.normal.dot(&data.jac.fixed_view::<3, 1>(0, c));
            }
        }
    }
    Ok(&data.pairs)
}

/// The springs' energy `Σ ½ k p²` at the last [`compute`] \[J\].
pub fn potential(model: &ContactModel, data: &ContactData) -> f64 {
    data.pairs
        .iter()
        .map(|p| 0.5 * model.stiffness * p.penetration * p.penetration)
        .sum()
}

/// Central-difference step for [`add_stiffness`] [rad or m] (STYLE.md's central
/// h = 1e-6): the distances are exact to 1e-12 m where the force changes by about
/// `k · 1e-6 · lever` per step, and witness points on curved parts to about
/// `sqrt(2 r 1e-12)` (2e-7 m on a 2 cm radius), a relative error near 1e-3 in the
/// curvature part: plenty for Newton.
pub const STIFFNESS_STEP: f64 = 1e-6;

/// Adds the stiffness of the contact springs at `q` to `out` (nq × nq) [N m/rad]: minus
/// the derivative of [`compute`]'s generalised force (at rest), by central differences
/// ([`STIFFNESS_STEP`]), then restores the contact's state at `q`. Where a link vertex or
/// edge rests on a flat face (witness fixed on the link, normal fixed) this is, per
/// penetrating pair, with `g = J_w^T n`,
///
/// `k g g^T + k p [n · ∂J_w[:, c]/∂q_k]_{c k}`;
///
/// where a witness slides over a curved surface (a link face on a cylinder) the normal
/// turns and the surfaces' curvatures add a term of relative size about `p / r`
/// (penetration over radius of curvature) times the preload: it makes the tangential
/// stiffness of a sliding contact, and the geometry crate gives no curvatures, hence the
/// differences. Nothing is added when no pair penetrates.
///
/// # Errors
/// [`Error::Input`] if `out` is not nq × nq or `q` not nq long; kinematics and
/// geometry failures.
pub fn add_stiffness(
    model: &ContactModel,
    data: &mut ContactData,
    q: &[f64],
    out: &mut DMatrix<f64>,
) -> Result<()> {
    let nq = model.chain.nq();
    if out.shape() != (nq, nq) {
        return Err(Error::Input(numeric::InputError::Dimension {
            what: "contact stiffness output",
            expected: nq,
            got: out.nrows(),
        }));
    }
    let mut kin = kinematics::Data::new(&model.chain);
    let poses = fk(&model.chain, &mut kin, q)?;
    compute(model, data, poses, q, None, None)?;
    if data.pairs.iter().all(|p| p.penetration <= 0.0) {
        return Ok(());
    }
    let mut shifted = q.to_vec();
    let (mut plus, mut minus) = (vec![0.0; nq], vec![0.0; nq]);
    for k in 0..nq {
        for (sign, tau) in [(1.0, &mut plus), (-1.0, &mut minus)] {
            shifted[k] = q[k] + sign * STIFFNESS_STEP;
            tau.fill(0.0);
            let poses = fk(&model.chain, &mut kin, &shifted)?;
            compute(model, data, poses, &shifted, None, Some(tau))?;
        }
        shifted[k] = q[k];
        for c in 0..nq {
            out[(c, k)] -= (plus[c] - minus[c]) / (2.0 * STIFFNESS_STEP);
        }
    }
    let poses = fk(&model.chain, &mut kin, q)?;
    compute(model, data, poses, q, None, None)?;
    Ok(())
}
