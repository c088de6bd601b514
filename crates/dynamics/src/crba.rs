//! The joint-space mass matrix: the composite rigid-body algorithm.

use kinematics::Motion;
use nalgebra::{DMatrix, Vector3};

use crate::data::{Configuration, Data, base_bodies, joint_position};
use crate::error::{Result, check_vector};
use crate::model::{Model, SignedPermutation};
use crate::spatial::{BaseInertia, Spatial};
use crate::trig::sin_cos;

/// The joint-space mass matrix `M(q)` (nv × nv, symmetric) [kg m^2, kg m or kg].
///
/// Featherstone's CRBA on the segment tree (*Rigid Body Dynamics Algorithms*, 2008,
/// ch. 6): composite inertias inwards, and for each segment its column `Ic_i S_i`
/// projected on every ancestor's motion subspace; in the segments' own frames when every
/// joint frame is a quarter-turn rotation (up to 16 segments, no mimic joints), in
/// base-frame coordinates otherwise. With mimic joints the segment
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

/// CRBA on checked input: [`crba_local`] where the model allows it, else [`crba_base`].
pub(crate) fn crba_unchecked(model: &Model, data: &mut Data, config: Configuration<'_>) {
    data.check(model);
    match &model.subtree_end {
        Some(ends) if model.crba_local => crba_local(model, data, config, ends),
        _ => crba_base(model, data, config),
    }
}

/// Up to this many segments CRBA runs in local frames when it can ([`Model`]'s
/// `crba_local`). Its per-segment part is far cheaper than the base-frame pass's (no base
/// poses, no inertia turned by a full rotation), its O(n²) part dearer (a force moved up a
/// joint per pair, about 28 instructions, against a 6-term dot product), so long chains
/// belong on the base-frame pass. The crossing point is not measured (no quarter-turn
/// model beyond 8 joints here); 16 keeps the 6- and 7-joint arms well inside.
pub(crate) const LOCAL_MAX: usize = 16;

/// CRBA in the segments' own frames (Featherstone's, and Pinocchio's), for a preorder
/// tree of at most [`LOCAL_MAX`] segments, one per variable, whose joint frames are
/// signed permutations `P` (checked by the caller through `model.crba_local`).
///
/// Backwards over the segments: `F_i = Ic_i S_i` in frame i (with `S = [0; z]` or
/// `[z; 0]`, a column of `Ic_i`, no products), then `M_ik = S_i · F_k` for every `k` in
/// i's subtree, all of whose `F_k` are in frame i by then (a z component); then those
/// forces and `Ic_i` move to the parent with `X = (P R_z(q), p)`. `R_z` mixes two
/// components, `P` only reorders and negates them, and the composite is kept as
/// mass, first moment and six rotational entries about the frame origin.
fn crba_local(model: &Model, data: &mut Data, config: Configuration<'_>, ends: &[usize]) {
    let segments = &model.segments;
    // The joints' sines and cosines first: independent of each other, where the backward
    // pass below is one chain of dependent updates.
    for ((seg, joint), i) in segments.iter().zip(data.joint.iter_mut()).zip(0..) {
        let (value, (s, c)) = joint_position(seg, i, config, sin_cos);
        *joint = [s, c, value];
    }
    for (seg, y) in segments.iter().zip(data.composite.iter_mut()) {
        *y = BaseInertia::of_rigid(&seg.inertia);
    }
    let nv = model.nv();
    let mass = data.mass.as_mut_slice(); // column-major: (r, c) at r + c nv
    for i in (0..segments.len()).rev() {
        let seg = &segments[i];
        let y = data.composite[i];
        let end = ends[i];
        data.f[i] = match seg.motion {
            // [-h × z; I z] and [m z; h × z].
            Motion::Revolute => Spatial::new(
                Vector3::new(-y.h.y, y.h.x, 0.0),
                Vector3::new(y.rot[4], y.rot[5], y.rot[2]),
            ),
            Motion::Prismatic => Spatial::new(
                Vector3::new(0.0, 0.0, y.mass),
                Vector3::new(y.h.y, -y.h.x, 0.0),
            ),
        };
        // Column i from the diagonal down and row i from it rightwards: the subtree's
        // entries, then zeros (segments outside i's subtree and after it are not its
        // descendants).
        let project = |f: &Spatial| match seg.motion {
            Motion::Revolute => f.ang.z,
            Motion::Prismatic => f.lin.z,
        };
        let forces = &data.f[..end];
        for (k, f) in forces.iter().enumerate().skip(i) {
            let value = project(f);
            mass[k + i * nv] = value;
            mass[i + k * nv] = value;
        }
        for k in end..nv {
            mass[k + i * nv] = 0.0;
            mass[i + k * nv] = 0.0;
        }
        let Some(p) = seg.parent else { continue };
        let axes = seg
            .axes
            .as_ref()
            .expect("crba_local: every joint frame is a signed permutation (Model::crba_local)");
        let [s, c, value] = data.joint[i];
        let pj = &seg.pose_parent_joint;
        let (s, c, t) = match seg.motion {
            Motion::Revolute => (s, c, pj.trans),
            Motion::Prismatic => (0.0, 1.0, pj.trans + pj.rot.column(2) * value),
        };
        let turn = Turn::new(axes, c, s, t);
        let forces = &mut data.f[i..end];
        // The permutation as constants, so that its reordering is register renaming.
        let moved = match axes.row {
            [0, 1, 2] => turn.move_up::<0, 1, 2>(forces, &y),
            [0, 2, 1] => turn.move_up::<0, 2, 1>(forces, &y),
            [1, 0, 2] => turn.move_up::<1, 0, 2>(forces, &y),
            [1, 2, 0] => turn.move_up::<1, 2, 0>(forces, &y),
            [2, 0, 1] => turn.move_up::<2, 0, 1>(forces, &y),
            [2, 1, 0] => turn.move_up::<2, 1, 0>(forces, &y),
            _ => unreachable!("SignedPermutation rows are a permutation of 0, 1, 2"),
        };
        let parent = &mut data.composite[p];
        *parent = parent.add(&moved);
    }
}

/// A segment's pose in its parent, `X = (P R_z(q), t)` with `P` the signed permutation
/// taking axis j to `sign_j` times axis `row_j`: row `row_0` of `P R_z` is
/// `sign_0 (c, -s, 0)`, row `row_1` is `sign_1 (s, c, 0)`, row `row_2` is `sign_2 (0, 0, 1)`.
struct Turn {
    /// `sign_0 c`, `-sign_0 s`.
    r0: (f64, f64),
    /// `sign_1 s`, `sign_1 c`.
    r1: (f64, f64),
    sign: [f64; 3],
    /// `cos q`, `sin q` (1, 0 for a prismatic joint).
    c: f64,
    s: f64,
    t: Vector3<f64>,
}

/// Index of entry (a, b) in `[xx, yy, zz, xy, xz, yz]`.
const fn sym(a: usize, b: usize) -> usize {
    if a == b { a } else { 2 + a + b }
}

impl Turn {
    fn new(axes: &SignedPermutation, c: f64, s: f64, t: Vector3<f64>) -> Self {
        let sign = axes.sign;
        Turn {
            r0: (sign[0] * c, -sign[0] * s),
            r1: (sign[1] * s, sign[1] * c),
            sign,
            c,
            s,
            t,
        }
    }

    /// `P R_z v`, the rows of `P` being `A`, `B`, `C`.
    #[inline(always)]
    fn rotate<const A: usize, const B: usize, const C: usize>(
        &self,
        v: &Vector3<f64>,
    ) -> Vector3<f64> {
        let mut out = [0.0; 3];
        out[A] = self.r0.0 * v.x + self.r0.1 * v.y;
        out[B] = self.r1.0 * v.x + self.r1.1 * v.y;
        out[C] = self.sign[2] * v.z;
        Vector3::from(out)
    }

    /// Moves `forces` (child frame) to the parent frame in place, `f_p = R f`,
    /// `n_p = R n + t × f_p`, and returns the child-frame inertia `y` about the parent
    /// origin in parent axes.
    #[inline(always)]
    fn move_up<const A: usize, const B: usize, const C: usize>(
        &self,
        forces: &mut [Spatial],
        y: &BaseInertia,
    ) -> BaseInertia {
        for f in forces {
            let lin = self.rotate::<A, B, C>(&f.lin);
            *f = Spatial::new(lin, self.rotate::<A, B, C>(&f.ang) + self.t.cross(&lin));
        }
        // R I R^T = P (R_z I R_z^T) P^T: entry (row_a, row_b) of it is
        // sign_a sign_b (R_z I R_z^T)_ab.
        let z = rotate_symmetric_about_z(&y.rot, self.c, self.s);
        let sg = &self.sign;
        let mut rot = [0.0; 6];
        rot[A] = z[0];
        rot[B] = z[1];
        rot[C] = z[2];
        rot[sym(A, B)] = sg[0] * sg[1] * z[3];
        rot[sym(A, C)] = sg[0] * sg[2] * z[4];
        rot[sym(B, C)] = sg[1] * sg[2] * z[5];
        BaseInertia::shifted(y.mass, &self.rotate::<A, B, C>(&y.h), &rot, &self.t)
    }
}

/// `R_z S R_z^T` of a symmetric `S` given as `[xx, yy, zz, xy, xz, yz]`, `R_z` the turn
/// about z of cosine `c` and sine `s`: `T = R_z S` on rows x and y, then the entries of
/// `T R_z^T` that differ from T's.
#[inline]
fn rotate_symmetric_about_z(m: &[f64; 6], c: f64, s: f64) -> [f64; 6] {
    let [xx, yy, zz, xy, xz, yz] = *m;
    let (t00, t01) = (c * xx - s * xy, c * xy - s * yy);
    let (t10, t11) = (s * xx + c * xy, s * xy + c * yy);
    [
        c * t00 - s * t01,
        s * t10 + c * t11,
        zz,
        s * t00 + c * t01,
        c * xz - s * yz,
        s * xz + c * yz,
    ]
}

/// CRBA in base-frame coordinates (any tree, mimic joints too): every body's inertia is
/// moved to the base origin once, so composites are plain sums and each entry
/// `M_ij = S_j · (Ic_i S_i)` is a dot product of base-frame spatial vectors (no
/// transform in the O(n²) loop).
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
        data.f[k] = data.composite[k].mul_motion(&data.s[k]);
    }
    let mass = data.mass.as_mut_slice(); // column-major: (r, c) at r + c nv
    match &model.subtree_end {
        // Segment i is variable i: M[k, i] = S_i · F_k for k in i's subtree, a contiguous
        // range below the diagonal of column i; the rest of the column below the diagonal
        // is zero, and the part above it is the mirror of row i.
        Some(ends) if nv <= SMALL => {
            // Small enough for L1: each entry written to both triangles at once.
            for (i, (si, &end)) in data.s.iter().zip(ends).enumerate() {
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
            for (i, (si, &end)) in data.s.iter().zip(ends).enumerate() {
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
                mass[vi + vi * nv] += mi * mi * data.s[i].dot(f);
                let mut j = i;
                while let Some(p) = parents[j] {
                    j = p;
                    let value = mi * mults[j] * data.s[j].dot(f);
                    let vj = vars[j];
                    mass[vi + vj * nv] += value;
                    mass[vj + vi * nv] += value;
                }
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::{LoadOptions, Robot};

    /// A serial arm with every joint kind the local pass handles: a revolute joint about
    /// z, a prismatic one along y and revolute ones about x and -z behind quarter-turn
    /// `rpy`, bodies with off-centre, off-axis inertias.
    const QUARTER_TURNS: &str = r#"<robot name="quarter_turns">
      <link name="base"/>
      <link name="a"><inertial><origin xyz="0.1 0.02 0.3" rpy="0.3 -0.2 0.5"/><mass value="2.5"/>
        <inertia ixx="0.05" ixy="0.004" ixz="-0.003" iyy="0.04" iyz="0.002" izz="0.03"/></inertial></link>
      <link name="b"><inertial><origin xyz="-0.05 0.2 0.01" rpy="1.0 0.1 -0.4"/><mass value="1.5"/>
        <inertia ixx="0.02" ixy="-0.002" ixz="0.001" iyy="0.03" iyz="0.003" izz="0.025"/></inertial></link>
      <link name="c"><inertial><origin xyz="0.0 0.1 0.25" rpy="-0.7 0.4 0.2"/><mass value="1.0"/>
        <inertia ixx="0.015" ixy="0.001" ixz="0.002" iyy="0.01" iyz="-0.001" izz="0.012"/></inertial></link>
      <link name="d"><inertial><origin xyz="0.03 -0.04 0.08" rpy="0.2 0.9 -1.1"/><mass value="0.6"/>
        <inertia ixx="0.004" ixy="0.0002" ixz="0.0001" iyy="0.005" iyz="0.0003" izz="0.003"/></inertial></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
        <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
        <origin xyz="0.1 0 0.4" rpy="1.5707963267949 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="j3" type="revolute"><parent link="b"/><child link="c"/>
        <origin xyz="0 0.3 0.05" rpy="0 0 -1.5707963267949"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
      <joint name="j4" type="revolute"><parent link="c"/><child link="d"/>
        <origin xyz="0.02 0 0.3" rpy="3.14159265358979 0 1.5707963267949"/><axis xyz="0 0 -1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    </robot>"#;

    fn model_of(robot: &Robot, base: &str, tip: &str) -> Model {
        Model::new(robot.chain(base, tip).unwrap())
    }

    fn file(name: &str) -> Robot {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../robots")
            .join(name);
        Robot::from_urdf_file(path, &LoadOptions::default()).unwrap()
    }

    #[test]
    fn local_pass_matches_the_base_frame_pass() {
        // The two passes evaluate M in different frames (the segments' own, moved up one
        // joint at a time, against the base's), so they agree to rounding only. Bound:
        // an entry M_jk is a sum over the bodies b beyond j and k of S_j^T I_b S_k, each
        // term at most (S_j^T I_b S_j + S_k^T I_b S_k) / 2 (I_b positive semidefinite),
        // so the terms' magnitudes sum to at most max_i M_ii; each term takes at most
        // about 8 roundings per joint between the body and the base (a turn, a
        // translation and an inertia shift of depth 2-4 each), 8 n in all, in either
        // pass, and the intermediate levers (body to base origin rather than to the
        // joint) at most double the magnitudes: |ΔM_jk| <= 2 * 2 * 8 n u max_i M_ii.
        let quarter = Robot::from_urdf_str(QUARTER_TURNS, &LoadOptions::default()).unwrap();
        let models = [
            model_of(&file("iiwa14.urdf"), "iiwa_link_0", "iiwa_link_ee"),
            model_of(&file("ur5.urdf"), "base_link", "tool0"),
            model_of(&file("planar8.urdf"), "base_link", "link8"),
            model_of(&quarter, "base", "d"),
        ];
        let mut rng = testkit::SplitMix64::new(14);
        for model in &models {
            assert!(
                model.crba_local,
                "{}: not on the local pass",
                model.segments[0].name
            );
            let nv = model.nv();
            let mut data = Data::new(model);
            for _ in 0..200 {
                let q: Vec<f64> = (0..nv).map(|_| rng.uniform(-3.0, 3.0)).collect();
                let ends = model.subtree_end.as_ref().unwrap();
                crba_local(model, &mut data, Configuration::Q(&q), ends);
                let local = data.mass.clone();
                crba_base(model, &mut data, Configuration::Q(&q));
                let base = &data.mass;
                let scale = (0..nv).map(|i| base[(i, i)]).fold(0.0, f64::max);
                let bound = 32.0 * nv as f64 * (f64::EPSILON / 2.0) * scale;
                for (l, b) in local.iter().zip(base.iter()) {
                    assert!(
                        (l - b).abs() <= bound,
                        "{l:e} vs {b:e} (bound {bound:e}) at q = {q:?}"
                    );
                }
                assert_eq!(local, local.transpose(), "written symmetric");
            }
        }
    }

    #[test]
    fn frames_off_a_quarter_turn_take_the_base_frame_pass() {
        // chain8's joints are turned by a few hundredths of a radian: no signed
        // permutation, so the local pass (which needs one) is not used.
        let model = model_of(&file("generated/chain8.urdf"), "base_link", "link8");
        assert!(!model.crba_local);
        assert!(model.segments.iter().skip(1).all(|s| s.axes.is_none()));
    }
}
