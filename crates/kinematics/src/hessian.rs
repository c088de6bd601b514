//! Kinematic Hessians: the derivatives of a point's Jacobian with respect to the joint
//! positions, for Newton on potentials that involve point positions (the statics).

use nalgebra::{Matrix6xX, Vector3, Vector6};

use crate::chain::{Chain, Motion};
use crate::data::{LinkPoint, Poses};
use crate::error::{Error, Result};

/// Longest chain of supporting segments [`hessian_into`] handles without allocating
/// (deeper trees fall back to a heap buffer).
const STACK_SEGMENTS: usize = 64;

/// One supporting segment of the point: its twist at the point and how it enters.
#[derive(Debug, Clone, Copy)]
struct Support {
    /// `[a × (p − o); a]` (revolute) or `[a; 0]` (prismatic) at the point p.
    twist: Vector6<f64>,
    /// The chain variable that drives it.
    variable: usize,
    /// Its mimic multiplier (1 for an own joint).
    multiplier: f64,
}

/// The derivatives of a point's `LocalWorldAligned` Jacobian `J` (6 × nq, rows
/// `[linear; angular]`, see [`crate::jacobian()`]) with respect to each joint position:
/// `out[k] = ∂J/∂q_k` (6 × nq), so `J(q + δ) = J(q) + Σ_k δ_k out[k] + O(|δ|²)`.
///
/// With `ξ_s = [ω_s × (p − o_s); ω_s]` (revolute) or `[a_s; 0]` (prismatic) the twist
/// of supporting segment s at the point p (`ω_s` its axis in the base frame, 0 for a
/// prismatic one), column c of J is `Σ_{s drives c} μ_s ξ_s` (μ the mimic multiplier),
/// and moving segment t (unit rate) changes `ξ_s` by
///
/// - `[ω_t × lin ξ_s; ω_t × ang ξ_s]` when t is a proper ancestor of s (the whole
///   subtree, axis and point, turns with t);
/// - `[ang ξ_s × lin ξ_t; 0]` otherwise (t = s, or t between s and the point: only the
///   point moves, by `lin ξ_t`),
///
/// so `∂J[:, c]/∂q_k = Σ_{s drives c} Σ_{t drives k} μ_s μ_t ∂ξ_s/∂θ_t`. The linear rows
/// are second derivatives of the point's position, hence symmetric:
/// `∂J_lin[:, c]/∂q_k = ∂J_lin[:, k]/∂q_c`. O(d²) for a point d segments deep; no
/// allocation for d ≤ 64.
///
/// Needs the [`Poses`] from [`crate::fk()`] at the same `q`.
///
/// # Errors
/// [`Error::LinkNotOnChain`] if the chain does not carry the point's link,
/// [`Error::Input`] if `out` does not hold nq matrices of 6 × nq or `poses` come from
/// another chain.
///
/// # Examples
/// ```
/// use kinematics::{fk, hessian_into, Data, LinkPoint, LoadOptions, Robot};
/// use nalgebra::{Matrix6xX, Vector3};
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let chain = Robot::from_urdf_file(urdf, &LoadOptions::default())?.chain("base_link", "link3")?;
/// let mut data = Data::new(&chain);
/// let poses = fk(&chain, &mut data, &[0.0; 3])?;
/// let tip = LinkPoint::new(chain.tip(), Vector3::new(0.2, 0.0, 0.0));
/// let mut h = vec![Matrix6xX::zeros(3); 3];
/// hessian_into(&chain, poses, &tip, &mut h)?;
/// // The stretched arm (0.75 m) turning about joint 1: the tip's velocity per unit
/// // qdot_1 (0.75 m along +y) turns toward -x at 1 rad per rad: ∂J[x, 0]/∂q_0 = -0.75.
/// assert!((h[0][(0, 0)] + 0.75).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn hessian_into(
    chain: &Chain,
    poses: &Poses,
    point: &LinkPoint,
    out: &mut [Matrix6xX<f64>],
) -> Result<()> {
    let nq = chain.nq();
    if out.len() != nq {
        return Err(Error::Input(numeric::InputError::Dimension {
            what: "hessian output matrices",
            expected: nq,
            got: out.len(),
        }));
    }
    if let Some(bad) = out.iter().find(|m| m.ncols() != nq) {
        return Err(Error::Input(numeric::InputError::Dimension {
            what: "hessian output columns",
            expected: nq,
            got: bad.ncols(),
        }));
    }
    poses.check(chain, "poses")?;
    let link = chain.link(point.link)?;
    for m in out.iter_mut() {
        m.fill(0.0);
    }
    let p = poses.point(point).coords;
    // Supporting segments, from the point's segment toward the root (so a proper ancestor
    // of entry i sits at a larger index).
    let mut stack = [Support {
        twist: Vector6::zeros(),
        variable: 0,
        multiplier: 0.0,
    }; STACK_SEGMENTS];
    let mut heap = Vec::new();
    let mut depth = 0;
    let mut cur = link.segment;
    while let Some(s) = cur {
        let seg = &chain.segments[s];
        let pose = &poses.segments[s];
        let a = poses.axis(chain, s);
        let twist = match seg.motion {
            Motion::Revolute => {
                let v = a.cross(&(p - pose.translation.vector));
                Vector6::new(v.x, v.y, v.z, a.x, a.y, a.z)
            }
            Motion::Prismatic => Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0),
        };
        let entry = Support {
            twist,
            variable: seg.variable,
            multiplier: seg.multiplier,
        };
        if depth < STACK_SEGMENTS {
            stack[depth] = entry;
        } else {
            if heap.is_empty() {
                heap.extend_from_slice(&stack);
            }
            heap.push(entry);
        }
        depth += 1;
        cur = seg.parent;
    }
    let supports: &[Support] = if depth <= STACK_SEGMENTS {
        &stack[..depth]
    } else {
        &heap
    };
    for (i, s) in supports.iter().enumerate() {
        let lin_s: Vector3<f64> = s.twist.fixed_rows::<3>(0).into_owned();
        let ang_s: Vector3<f64> = s.twist.fixed_rows::<3>(3).into_owned();
        for (j, t) in supports.iter().enumerate() {
            let lin_t: Vector3<f64> = t.twist.fixed_rows::<3>(0).into_owned();
            let ang_t: Vector3<f64> = t.twist.fixed_rows::<3>(3).into_owned();
            let (dl, da) = if j > i {
                // t is a proper ancestor of s: s's twist turns with t.
                (ang_t.cross(&lin_s), ang_t.cross(&ang_s))
            } else {
                // t is s or lies between s and the point: only the point moves.
                (ang_s.cross(&lin_t), Vector3::zeros())
            };
            let m = s.multiplier * t.multiplier;
            let col = &mut out[t.variable].as_mut_slice()[6 * s.variable..6 * s.variable + 6];
            for (c, x) in col.iter_mut().zip([dl.x, dl.y, dl.z, da.x, da.y, da.z]) {
                *c += m * x;
            }
        }
    }
    Ok(())
}

/// [`hessian_into`], allocating the nq matrices.
///
/// # Errors
/// As [`hessian_into`].
pub fn hessian(chain: &Chain, poses: &Poses, point: &LinkPoint) -> Result<Vec<Matrix6xX<f64>>> {
    let mut out = vec![Matrix6xX::zeros(chain.nq()); chain.nq()];
    hessian_into(chain, poses, point, &mut out)?;
    Ok(out)
}
