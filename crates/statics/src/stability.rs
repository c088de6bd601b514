//! What the stiffness S at an equilibrium says of it (`analyse`): whether it is stable,
//! and its directions with negative stiffness and without stiffness ([`SingularDirection`]).

use nalgebra::{DMatrix, DVector, Schur, SymmetricEigen};

use crate::data::{Evaluation, StaticsData};
use crate::equilibrium::{SingularDirection, point_displacements, point_jacobians};
use crate::error::Result;
use crate::model::StaticsModel;

/// The relative accuracy of a stiffness that holds central differences [-]: the
/// derivative of a re-solved `K_j(q)` ([`crate::KJ_STEP`]) and a penetrating contact's
/// stiffness are good to about 1e-13 of the largest entry where `K_j(q)` is smooth, but
/// near a singular configuration, where the solver's rank decisions make `K_j(q)` kink,
/// only to about 1e-6 (planar8_obstacle under the paper's re-solved `K_j`: a soft
/// direction of 4.6e-3 N m/rad, 1e-6 of the largest, along which the settled run rests
/// 1.4 % away). Not a second threshold: the error bar of the stiffness the one threshold
/// ([`crate::Options::rank_tolerance`]) is applied to, so a direction is without
/// stiffness there when `|λ| <= max(rank_tolerance, DIFFERENCED) · max|λ|`.
pub const DIFFERENCED: f64 = 1e-6;

/// An equilibrium's stability, directions and point displacements.
#[derive(Debug, Clone)]
pub(crate) struct Analysis {
    pub stable: bool,
    pub min_stiffness: f64,
    pub negative: Vec<SingularDirection>,
    pub singular: Vec<SingularDirection>,
    pub displacements: Vec<(String, DVector<f64>)>,
}

/// The analysis of the evaluation `e` (with its stiffness) at an equilibrium, directions
/// judged against `without_stiffness` (relative to the largest eigenvalue or singular
/// value of S):
///
/// - a *negative-stiffness* direction is an eigenvector n of `sym(S)` with eigenvalue
///   `λ < -without_stiffness · max|λ|`: a push along it is amplified, not resisted
///   (`n^T S n < 0`, the net force does positive work along it);
/// - a direction *without stiffness* has `|λ| <= without_stiffness · max|λ|` (potential,
///   S symmetric) or singular value `σ <= without_stiffness · σ_max` (force balance);
/// - stable: no eigenvalue of the linearised `M(q) q̈ + B q̇ + S q = 0` (B the
///   controller's `B_j` plus the URDF joint damping) has a positive real part
///   ([`modes::decay`]), and, with a potential, no negative-stiffness direction (a
///   saddle or a maximum is unstable whatever the damping).
pub(crate) fn analyse(
    model: &StaticsModel,
    data: &mut StaticsData,
    e: &Evaluation,
    without_stiffness: f64,
) -> Result<Analysis> {
    // Where S holds central differences (a re-solved K_j's derivative, a penetrating
    // contact's stiffness) it is known only to DIFFERENCED of its largest entry: nothing
    // smaller can be told from zero, in either sign.
    let without_stiffness = if e.differenced {
        without_stiffness.max(DIFFERENCED)
    } else {
        without_stiffness
    };
    let chain = model.control.chain();
    let q = &e.q;
    let displacements = model
        .points()
        .iter()
        .map(|p| p.name.clone())
        .zip(point_displacements(model, data, q.as_slice())?)
        .collect();
    let a = point_jacobians(model, data, q.as_slice())?;
    let sym = (&e.stiffness + e.stiffness.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(sym);
    let largest = eigen.eigenvalues.amax();
    let min_stiffness = eigen.eigenvalues.min();
    let conservative = e.potential.is_some();
    let mut negative = Vec::new();
    let mut free: Vec<(f64, DVector<f64>)> = Vec::new();
    if conservative {
        for (i, l) in eigen.eigenvalues.iter().enumerate() {
            let n = eigen.eigenvectors.column(i).into_owned();
            if *l < -without_stiffness * largest {
                negative.push((*l, n));
            } else if l.abs() <= without_stiffness * largest {
                free.push((*l, n));
            }
        }
    } else {
        let svd = e.stiffness.clone().svd(false, true);
        let top = svd.singular_values.amax();
        let vt = svd.v_t.as_ref().expect("asked for V^T");
        for (i, sv) in svd.singular_values.iter().enumerate() {
            if *sv <= without_stiffness * top {
                free.push((*sv, vt.row(i).transpose()));
            }
        }
        negative = negative_real_eigenpairs(&e.stiffness, without_stiffness);
    }
    negative.sort_by(|x, y| x.0.total_cmp(&y.0));
    let dm = dynamics::Model::new(std::sync::Arc::clone(model.control.shared_chain()));
    let mut dd = dynamics::Data::new(&dm);
    let mass = dynamics::crba(&dm, &mut dd, q.as_slice())
        .map_err(|e| crate::Error::Invalid {
            what: "mass matrix",
            reason: e.to_string(),
        })?
        .clone();
    let damping = model.control.damping() + DMatrix::from_diagonal(dm.damping());
    let grows = match modes::decay(&mass, &damping, &e.stiffness) {
        Ok(d) => d.unstable > 0,
        // No decomposition (a pathological S): fall back to the symmetric test.
        Err(_) => !negative.is_empty(),
    };
    let stable = !grows && (!conservative || negative.is_empty());
    let names = chain.joint_names();
    let a_norm = a.norm();
    let direction = |(stiffness, direction): (f64, DVector<f64>), kind: Kind| {
        let point_motion = (&a * &direction).norm();
        let points_determined = point_motion <= solver::BOUNDED_TOLERANCE * a_norm;
        let description = describe(
            &direction,
            &names,
            stiffness,
            point_motion,
            points_determined,
            kind,
            stable,
        );
        SingularDirection {
            direction,
            stiffness,
            point_motion,
            points_determined,
            description,
        }
    };
    Ok(Analysis {
        stable,
        min_stiffness,
        negative: negative
            .into_iter()
            .map(|d| direction(d, Kind::Negative))
            .collect(),
        singular: free.into_iter().map(|d| direction(d, Kind::Free)).collect(),
        displacements,
    })
}

/// The real eigenvalues `μ < -without_stiffness · max|λ|` of a non-symmetric S, each
/// with its unit right eigenvector v (`S v = μ v`: a displacement along v is pushed on
/// along v, not back). An eigenvalue counts as real when its imaginary part is at most
/// `without_stiffness · max|λ|`; v is the right singular vector of `S - μ I` with the
/// smallest singular value.
fn negative_real_eigenpairs(s: &DMatrix<f64>, without_stiffness: f64) -> Vec<(f64, DVector<f64>)> {
    let m = s.nrows();
    let Some(schur) = Schur::try_new(s.clone(), f64::EPSILON, SCHUR_ITERATIONS) else {
        return Vec::new();
    };
    let values = schur.complex_eigenvalues();
    let largest = values.iter().map(|l| l.norm()).fold(0.0f64, f64::max);
    let bound = without_stiffness * largest;
    let mut out: Vec<(f64, DVector<f64>)> = Vec::new();
    for l in values.iter() {
        if l.im.abs() > bound || l.re >= -bound {
            continue;
        }
        let shifted = s - DMatrix::identity(m, m) * l.re;
        let svd = shifted.svd(false, true);
        let vt = svd.v_t.as_ref().expect("asked for V^T");
        let (i, _) = svd.singular_values.argmin();
        out.push((l.re, vt.row(i).transpose()));
    }
    out
}

/// Iterations allowed to the Schur decomposition behind [`negative_real_eigenpairs`].
const SCHUR_ITERATIONS: usize = 10_000;

/// Which kind of direction [`describe`] names.
#[derive(Clone, Copy)]
enum Kind {
    Negative,
    Free,
}

/// The joints a direction moves most, `name ±component`, its largest component positive.
pub(crate) fn joints_of(n: &DVector<f64>, names: &[&str]) -> String {
    let mut order: Vec<usize> = (0..n.len()).collect();
    order.sort_by(|&a, &b| n[b].abs().total_cmp(&n[a].abs()));
    // Flip the sign so the largest component reads positive.
    let sign = if n[order[0]] < 0.0 { -1.0 } else { 1.0 };
    order
        .iter()
        .take(4)
        .filter(|&&i| n[i].abs() >= 0.05)
        .map(|&i| format!("{} {:+.2}", names[i], sign * n[i]))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A sentence for a direction with negative stiffness or without stiffness: its largest
/// joint components, and whether the points move along it.
fn describe(
    n: &DVector<f64>,
    names: &[&str],
    stiffness: f64,
    point_motion: f64,
    determined: bool,
    kind: Kind,
    stable: bool,
) -> String {
    let joints = joints_of(n, names);
    match (kind, determined) {
        (Kind::Negative, determined) => format!(
            "a direction with negative stiffness ({stiffness:.3e} N m/rad) moving {joints}{}: \
             a displacement along it is pushed further instead of back{}",
            if determined {
                format!(", a self-motion (the points stay put along it, {point_motion:.1e} m/rad)")
            } else {
                format!(" and the points ({point_motion:.2e} m/rad)")
            },
            if stable {
                " (yet no motion about the equilibrium grows: the re-solved controller's \
                 non-symmetric stiffness holds it)"
            } else {
                ": the chain buckles along it, away from this equilibrium"
            }
        ),
        (Kind::Free, true) => format!(
            "a self-motion without stiffness ({stiffness:.1e} N m/rad) moving {joints}: the \
             points stay put along it ({point_motion:.1e} m/rad), so their displacements are \
             determined but q is not (it rests wherever the motion stopped)"
        ),
        (Kind::Free, false) => format!(
            "a direction without stiffness ({stiffness:.1e} N m/rad) moving {joints} that \
             moves the points ({point_motion:.2e} m/rad): nothing restores them along it, so \
             their displacements are not determined"
        ),
    }
}
