//! The joint-space mass matrix: the composite rigid-body algorithm.

use kinematics::Motion;
use nalgebra::{DMatrix, Vector3};

use crate::data::{Configuration, Data, joint_transform};
use crate::error::{Result, check_vector};
use crate::model::Model;
use crate::spatial::{BaseInertia, Spatial, Transform};
use crate::trig::sin_cos;

/// The joint-space mass matrix `M(q)` (nv × nv, symmetric) [kg m^2, kg m or kg].
///
/// Featherstone's CRBA on the segment tree: composite inertias inwards, and for each
/// segment its column `Ic_i S_i` projected on every ancestor's motion subspace (all in
/// base-frame coordinates). With mimic joints the segment
/// matrix is folded onto the variables, `M = G^T M_seg G` with `G[s, var(s)] =
/// multiplier_s`. Writes the full matrix (both triangles). Allocates nothing.
///
/// # Errors
/// [`crate::Error::Input`] for `q`.
///
/// # Examples
/// ```
/// use kinematics::{LoadOptions, Robot};
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar3.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default()).unwrap();
/// let model = dynamics::Model::new(&robot.chain("base_link", "link3").unwrap());
/// let mut data = dynamics::Data::new(&model);
/// let m = dynamics::crba(&model, &mut data, &[0.0; 3]).unwrap();
/// // M[2][2]: link3 about joint 3, izz + m d^2 = 0.0016833 + 0.5 * 0.1^2 (robots/README.md).
/// assert!((m[(2, 2)] - (0.00168333333333333 + 0.5 * 0.01)).abs() < 1e-12);
/// assert!((m[(0, 2)] - m[(2, 0)]).abs() < 1e-15); // symmetric by construction
/// ```
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>> {
    check_vector("q", q, model.nv())?;
    crba_unchecked(model, data, Configuration::Q(q));
    Ok(&data.mass)
}

/// CRBA on checked input, in base-frame coordinates: every body's inertia is moved to
/// the base origin once, so composites are plain sums and each entry
/// `M_ij = S_j · (Ic_i S_i)` is a dot product of base-frame spatial vectors (no
/// transform in the O(n²) loop).
pub(crate) fn crba_unchecked(model: &Model, data: &mut Data, config: Configuration<'_>) {
    data.check(model);
    crba_base(model, data, config);
}

/// CRBA in base-frame coordinates (any tree, mimic joints too).
fn crba_base(model: &Model, data: &mut Data, config: Configuration<'_>) {
    base_bodies(model, data, config);
    let nv = model.nv();
    let (parents, vars, mults) = (&model.parents, &model.variables, &model.multipliers);
    let n = parents.len();
    // Composites inwards (children have larger indices), then F_k = Ic_k S_k.
    for i in (0..n).rev() {
        if let Some(p) = parents[i] {
            let (inner, outer) = data.composite.split_at_mut(i);
            inner[p] = inner[p].add(&outer[0]);
        }
    }
    for k in 0..n {
        data.f[k] = data.composite[k].mul_motion(&data.u[k]);
    }
    let mass = data.mass.as_mut_slice(); // column-major: (r, c) at r + c nv
    match &model.subtree_end {
        // Segment i is variable i: M[k, i] = S_i · F_k for k in i's subtree, a contiguous
        // range below the diagonal of column i; the rest of the column below the diagonal
        // is zero, and the part above it is the mirror of row i.
        Some(ends) if nv <= SMALL => {
            // Small enough for L1: each entry written to both triangles at once.
            for (i, (si, &end)) in data.u.iter().zip(ends).enumerate() {
                for (k, f) in data.f.iter().enumerate().take(end).skip(i) {
                    let value = si.dot(f);
                    mass[k + i * nv] = value;
                    mass[i + k * nv] = value;
                }
                for k in end..nv {
                    mass[k + i * nv] = 0.0;
                    mass[i + k * nv] = 0.0;
                }
            }
        }
        Some(ends) => {
            for (i, (si, &end)) in data.u.iter().zip(ends).enumerate() {
                let column = &mut mass[i * nv..(i + 1) * nv];
                let (inside, outside) = column[i..].split_at_mut(end - i);
                for (m, f) in inside.iter_mut().zip(&data.f[i..end]) {
                    *m = si.dot(f);
                }
                outside.fill(0.0);
            }
            // Mirror tile by tile (strided writes in the loop above cost more than the
            // products at this size).
            mirror_lower_to_upper(mass, nv);
        }
        // Otherwise walk each segment's ancestors.
        None => {
            mass.fill(0.0);
            for i in 0..n {
                let (f, vi, mi) = (&data.f[i], vars[i], mults[i]);
                mass[vi + vi * nv] += mi * mi * data.u[i].dot(f);
                let mut j = i;
                while let Some(p) = parents[j] {
                    j = p;
                    let value = mi * mults[j] * data.u[j].dot(f);
                    let vj = vars[j];
                    mass[vi + vj * nv] += value;
                    mass[vj + vi * nv] += value;
                }
            }
        }
    }
}

/// The forward pass of [`crba_unchecked`]: each segment's base-frame pose (`data.pose`),
/// its body's inertia about the base origin in base axes (`data.composite`) and its
/// motion subspace there (`data.u`).
///
/// Three loops, so that only the pose composition is a chain of dependent steps: the
/// joint transforms (each with its own `sin_cos`) and the bodies are independent from
/// segment to segment and overlap in the processor.
fn base_bodies(model: &Model, data: &mut Data, config: Configuration<'_>) {
    for (i, seg) in model.segments.iter().enumerate() {
        data.x[i] = match config {
            Configuration::Q(q) => {
                let value = seg.multiplier * q[seg.variable] + seg.offset;
                let sc = match seg.motion {
                    Motion::Revolute => sin_cos(value),
                    Motion::Prismatic => (0.0, 1.0),
                };
                joint_transform(seg, value, sc)
            }
            Configuration::Poses(p) => {
                joint_transform(seg, p.segment_position(i), p.segment_sin_cos(i))
            }
        };
    }
    for (i, seg) in model.segments.iter().enumerate() {
        let x = &data.x[i];
        data.pose[i] = match seg.parent {
            // The turn alone (`pose_parent_joint.rot` the identity): only the first two
            // columns of the parent's rotation mix.
            Some(p) if seg.turns_about_z => {
                let parent = &data.pose[p];
                let (p0, p1) = (parent.rot.column(0), parent.rot.column(1));
                let mut rot = parent.rot;
                rot.set_column(0, &(p0 * x.rot[(0, 0)] + p1 * x.rot[(1, 0)]));
                rot.set_column(1, &(p0 * x.rot[(0, 1)] + p1 * x.rot[(1, 1)]));
                Transform {
                    rot,
                    trans: parent.trans + parent.rot * x.trans,
                }
            }
            Some(p) => data.pose[p].compose(x),
            None => *x,
        };
    }
    for (i, seg) in model.segments.iter().enumerate() {
        let pose = &data.pose[i];
        // Moved to the base origin about the centre of mass (cheaper than the general
        // shift), c the base-frame centre of mass.
        let c = pose.rot * seg.com + pose.trans;
        data.composite[i] = BaseInertia::of_body(seg.inertia.mass, &c, &pose.rot, &seg.inertia_com);
        // S in base coordinates at the base origin: revolute [o × a; a], prismatic [a; 0].
        let a: Vector3<f64> = pose.rot.column(2).into_owned();
        data.u[i] = match seg.motion {
            Motion::Revolute => Spatial::new(pose.trans.cross(&a), a),
            Motion::Prismatic => Spatial::new(a, Vector3::zeros()),
        };
    }
}

/// Up to this many variables the mass matrix (2 KiB) is written to both triangles in the
/// product loop; above it the lower triangle is written and mirrored in tiles.
const SMALL: usize = 16;

/// Copies the strict lower triangle of the column-major `nv × nv` matrix onto the upper
/// one, in square tiles.
fn mirror_lower_to_upper(m: &mut [f64], nv: usize) {
    const TILE: usize = 8;
    for c0 in (0..nv).step_by(TILE) {
        for r0 in (c0..nv).step_by(TILE) {
            for c in c0..(c0 + TILE).min(nv) {
                for r in r0.max(c + 1)..(r0 + TILE).min(nv) {
                    m[c + r * nv] = m[r + c * nv];
                }
            }
        }
    }
}
