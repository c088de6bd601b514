//! The linearised closed chain of a controller at a configuration ([`linearise`]) and
//! the damping that gives each of its modes a stated damping ratio ([`modal_damping`]).

use nalgebra::DMatrix;

use crate::data::ControlData;
use crate::error::{Error, Field, Result};
use crate::model::ControlModel;
use crate::robot::SelfMotion;
use crate::step::{joint_stiffness, solve};

/// The closed chain of a controller linearised at a configuration `q0`:
/// `M(q0) q̈ + B q̇ + K_theta q = 0`.
#[derive(Debug, Clone)]
pub struct Linearised {
    /// The joint-space mass matrix `M(q0)` (m × m, the chain's URDF inertias) [kg m²].
    pub mass: DMatrix<f64>,
    /// `K_theta = K_j + J_m^T K_o J_m` at `q0` (m × m): the controller's stiffness, solved
    /// by the model's method (with the self-motion stiffness when
    /// [`RobotOptions::self_motion`](crate::RobotOptions) is on), and the object's [N m/rad].
    pub stiffness: DMatrix<f64>,
}

/// The controller's closed chain linearised at `q0` [rad or m]: `M(q0)` by CRBA, and
/// `K_theta` from the solve at `q0` ([`solve`]: the selection of obstacle points and
/// `K_j` a first tick would make).
///
/// # Errors
/// As [`solve`]; the mass matrix's input checks.
///
/// # Examples
/// ```
/// use control::{ControlModel, TargetSpec};
/// use kinematics::{LoadOptions, Robot, TaskSpace};
/// use nalgebra::{DMatrix, DVector, Rotation3, Vector3};
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let chain = Robot::from_urdf_file(urdf, &LoadOptions::default())?.chain("base_link", "link3")?;
/// let model = ControlModel::builder(chain, TaskSpace::Planar)
///     .contact(Vector3::new(0.2, 0.0, 0.0), Rotation3::identity(), TargetSpec::diagonal(&[0.01, 0.01, 0.1]))
///     .build()?;
/// let q0 = [0.6, -0.9, 0.7];
/// let lin = control::linearise(&model, &q0)?;
/// // One point, no object: K_theta = K_j = J^T K* J, positive definite on 3 joints.
/// assert!(lin.stiffness.clone().cholesky().is_some());
/// assert!(lin.mass.clone().cholesky().is_some());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn linearise(model: &ControlModel, q0: &[f64]) -> Result<Linearised> {
    let stiffness = closed_chain_stiffness(model, q0)?;
    let dm = dynamics::Model::new(std::sync::Arc::clone(model.shared_chain()));
    let mut dd = dynamics::Data::new(&dm);
    let mass = dynamics::crba(&dm, &mut dd, q0)?.clone();
    Ok(Linearised { mass, stiffness })
}

/// `K_theta = K_j + J_m^T K_o J_m` at `q0` [rad or m] (m × m) [N m/rad]: the closed
/// chain's stiffness with the `K_j` a first tick applies there, the solve's ([`solve`]:
/// the selection of obstacle points and the model's method) plus the self-motion
/// stiffness when [`RobotOptions::self_motion`](crate::RobotOptions) is on. The one rule
/// for what the controller's closed chain feels, used by [`linearise`] (so
/// [`modal_damping`]) and by a simulation's summary of its modes.
///
/// # Errors
/// As [`solve`].
pub fn closed_chain_stiffness(model: &ControlModel, q0: &[f64]) -> Result<DMatrix<f64>> {
    let mut data = ControlData::new(model);
    let solution = solve(model, &mut data, q0)?;
    let mut stiffness = solution.evaluation.closed_chain_stiffness;
    if model.robot().self_motion != SelfMotion::Off {
        // The tick's K_j adds the self-motion stiffness to the solve's (the same
        // selection at q0), and K_theta is linear in K_j: the closed chain feels it too.
        let with = joint_stiffness(model, &mut data, q0)?;
        stiffness += with - &solution.joint_stiffness;
    }
    Ok(stiffness)
}

/// The controller's damping `B_j` for which every mode of its closed chain linearised at
/// `q0` ([`linearise`]) has the damping ratio `ratio`, modes without stiffness damped at
/// `free_rate` [1/s] (default: `2 ζ ω_min`): the rule of [`modes::modal_damping`]
/// (simultaneous diagonalisation of `M` and `K_theta`, `B_j = M Φ diag(d_i) Φ^T M` with
/// `d_i = 2 ζ ω_i >= 0`). Returns `B_j` and the modal analysis behind it.
///
/// `B_j` is positive semidefinite by construction (a congruence of a non-negative
/// diagonal), and it is all the damping the controller counts on: the damping the chain
/// may have from elsewhere (the URDF's joint `<dynamics damping>`, an object's damper) is
/// not subtracted. A URDF's joint damping is a guess at friction that a real robot may not
/// have, and subtracting it could leave `B_j` indefinite (on pybullet's iiwa, 0.5 N m s/rad
/// per joint, the modal rule less that damping had a smallest eigenvalue of -0.25 to -0.31
/// N m s/rad for every method): a controller that injects energy. Where the chain does
/// have such damping `B_total = B_j + B_passive ⪰ B_j`, so it can only add to the decay,
/// never make a mode grow (with `K_theta` positive semidefinite).
///
/// The modes are those of `q0`: as the chain moves and `K_j` is re-solved they drift a
/// little, and so do their damping ratios.
///
/// # Errors
/// As [`linearise`]; [`Error::Field`] on [`Field::Damping`] for a ratio or rate that is not
/// positive and finite.
///
/// # Examples
/// ```
/// use control::{ControlModel, TargetSpec};
/// use kinematics::{LoadOptions, Robot, TaskSpace};
/// use nalgebra::{Rotation3, Vector3};
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let chain = Robot::from_urdf_file(urdf, &LoadOptions::default())?.chain("base_link", "link3")?;
/// let model = ControlModel::builder(chain, TaskSpace::Planar)
///     .contact(Vector3::new(0.2, 0.0, 0.0), Rotation3::identity(), TargetSpec::diagonal(&[0.01, 0.01, 0.1]))
///     .build()?;
/// let q0 = [0.6, -0.9, 0.7];
/// let (b, modal) = control::modal_damping(&model, &q0, 0.7, None)?;
/// // Every mode of M q'' + B q' + K q = 0 decays at ζ ω: the slowest at 0.7 ω_min.
/// let lin = control::linearise(&model, &q0)?;
/// let decay = modes::decay(&lin.mass, &b, &lin.stiffness)?;
/// let w_min = modal.modes.lowest_stiff_frequency().unwrap();
/// assert!((decay.slowest.unwrap() - 1.0 / (0.7 * w_min)).abs() < 1e-9 * decay.slowest.unwrap());
/// // Positive semidefinite.
/// assert!(b.symmetric_eigenvalues().min() >= -1e-12 * b.amax());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn modal_damping(
    model: &ControlModel,
    q0: &[f64],
    ratio: f64,
    free_rate: Option<f64>,
) -> Result<(DMatrix<f64>, modes::ModalDamping)> {
    let lin = linearise(model, q0)?;
    let modal =
        modes::modal_damping(&lin.mass, &lin.stiffness, ratio, free_rate).map_err(|e| match e {
            dynamics::Error::InvalidSetting { .. } => Error::Field {
                field: Field::Damping,
                message: e.to_string(),
            },
            other => Error::from(other),
        })?;
    Ok((modal.damping.clone(), modal))
}
