//! [`uniqueness`]: whether the load decides the equilibrium along a direction in which
//! the unloaded closed chain has no stiffness.

use nalgebra::{DVector, SymmetricEigen, Vector3};

use crate::data::StaticsData;
use crate::error::Result;
use crate::evaluate::evaluate;
use crate::model::StaticsModel;
use crate::stability::joints_of;

/// A direction without stiffness of the unloaded closed chain at `q_d` along which the
/// load acts.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedFreeDirection {
    /// The unit joint-space direction n, an eigenvector of the unloaded `K_theta`.
    pub direction: DVector<f64>,
    /// Its eigenvalue of the unloaded `K_theta` [N m/rad] (at most the threshold times
    /// the largest).
    pub unloaded_stiffness: f64,
    /// The load's generalised force along it at `q_d`, `n · r(q_d)` [N m].
    pub load_force: f64,
    /// The load's own stiffness along it at `q_d`, `n^T (S(q_d) - K_theta) n` [N m/rad]
    /// (the geometric stiffness of the wrenches, gravity and contact): negative, the
    /// load softens the chain along n and can make it buckle.
    pub load_stiffness: f64,
}

/// The verdict of [`uniqueness`].
#[derive(Debug, Clone, PartialEq)]
pub struct Uniqueness {
    /// The directions without stiffness of the unloaded `K_theta` along which the load
    /// acts; empty when the equilibrium is decided by the chain's own stiffness.
    pub directions: Vec<LoadedFreeDirection>,
    /// The number of directions without stiffness of the unloaded `K_theta`, acted on or
    /// not.
    pub free: usize,
}

impl Uniqueness {
    /// Whether the chain's own stiffness decides the equilibrium: no direction without
    /// stiffness that the load acts along.
    pub fn unique(&self) -> bool {
        self.directions.is_empty()
    }

    /// A sentence for the report, when not unique.
    pub fn describe(&self, names: &[&str]) -> Option<String> {
        if self.unique() {
            return None;
        }
        let each: Vec<String> = self
            .directions
            .iter()
            .map(|d| {
                format!(
                    "{} (unloaded stiffness {:.1e} N m/rad; the load's force {:+.2e} N m and \
                     stiffness {:+.3e} N m/rad along it)",
                    joints_of(&d.direction, names),
                    d.unloaded_stiffness,
                    d.load_force,
                    d.load_stiffness
                )
            })
            .collect();
        Some(format!(
            "the equilibrium is not unique: the unloaded closed chain (K_theta = K_j + the \
             object's stiffness, at q_d) has no stiffness along {}, and the load acts along \
             it, so only the load's own geometry decides where the chain rests along it: \
             a self-motion is a closed loop, on which the load's work has a least and a \
             greatest value, so there are several equilibria (a stable one and an unstable \
             one at least), and a simulation may rest at any stable one",
            each.join("; ")
        ))
    }
}

/// Whether the equilibrium of `model` is unique: the unloaded closed chain's stiffness
/// `K_theta = K_j(q_d) + E^T K_o E` at `q_d` (the controller and the object spring, what
/// holds the chain at `q_d` with nothing else acting), its directions without stiffness
/// (`|λ| <= without_stiffness · max|λ|`, the same relative threshold as the solver's
/// rank decisions), and along each the load's action at `q_d`: its force `n · r(q_d)`
/// (the load is everything else: the wrenches, gravity less its compensation, the
/// contact) and its stiffness `n^T (S(q_d) - K_theta) n`. The load acts along n when
/// its force there exceeds `force_tolerance` [N m] (the residual an equilibrium is held
/// to) or its stiffness `without_stiffness · max|λ|`. Then nothing of the chain's own
/// fixes the configuration along n, and the load's geometry decides it: the equilibrium
/// is not unique (a self-motion is a closed loop in joint space, and the load's work
/// along it has at least a least and a greatest value, each an equilibrium).
///
/// # Errors
/// The evaluation's failures ([`evaluate()`]).
pub fn uniqueness(
    model: &StaticsModel,
    without_stiffness: f64,
    force_tolerance: f64,
) -> Result<Uniqueness> {
    let q_d = model.q_d.clone();
    let mut unloaded = model.clone();
    unloaded.contact = None;
    // The field less the controller's compensation is then exactly zero.
    let compensated = model
        .control
        .gravity()
        .copied()
        .unwrap_or_else(Vector3::zeros);
    unloaded.system = unloaded.system.without_forces().with_gravity(compensated)?;
    let mut data = StaticsData::new(&unloaded);
    let k_theta = evaluate(&unloaded, &mut data, q_d.as_slice(), true)?
        .stiffness
        .clone();
    let mut loaded_data = StaticsData::new(model);
    let loaded = evaluate(model, &mut loaded_data, q_d.as_slice(), true)?;
    let load_stiffness = &loaded.stiffness - &k_theta;
    let eigen = SymmetricEigen::new((&k_theta + k_theta.transpose()) * 0.5);
    let largest = eigen.eigenvalues.amax();
    let mut free = 0;
    let mut directions = Vec::new();
    for (i, l) in eigen.eigenvalues.iter().enumerate() {
        if l.abs() > without_stiffness * largest {
            continue;
        }
        free += 1;
        let n = eigen.eigenvectors.column(i).into_owned();
        let force = n.dot(&loaded.force);
        let stiffness = n.dot(&(&load_stiffness * &n));
        if force.abs() > force_tolerance || stiffness.abs() > without_stiffness * largest {
            directions.push(LoadedFreeDirection {
                direction: n,
                unloaded_stiffness: *l,
                load_force: force,
                load_stiffness: stiffness,
            });
        }
    }
    Ok(Uniqueness { directions, free })
}
