//! Sample models shared by the kinematics tests: URDF text builders (planar n-link arm,
//! long revolute chain, random trees for property tests), an independent reference
//! forward kinematics straight from the URDF spec, and central finite differences.
#![allow(dead_code)] // each test binary uses a different subset

use std::fmt::Write as _;

use kinematics::{Chain, Data, LinkId, LinkPoint, Robot, fk};
use nalgebra::{
    Isometry3, Matrix3, Matrix6xX, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use proptest::prelude::*;

/// Central finite-difference step [rad or m] (STYLE.md: central h = 1e-6, rel. tol. 1e-6).
pub const FD_STEP: f64 = 1e-6;
/// Relative tolerance of a central-difference derivative with `FD_STEP` [-]: truncation
/// O(h^2) ~ 1e-12 and round-off O(eps |p| / h) ~ 1e-9 for the metre-sized chains here.
pub const FD_TOL: f64 = 1e-6;

/// Repository root (for `robots/` and `tests/fixtures/`).
pub fn repo_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A planar n-link arm as URDF text: `base_link`, `link1..linkN`, revolute `joint1..jointN`
/// about z, joint i+1 at (length, 0, 0) in link i, each link a uniform rod of mass 1 kg
/// (inertia about its centre `m L^2 / 12` across, with a small `ixx` so the triangle
/// inequality holds).
pub fn planar_urdf(n: usize, length: f64) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<robot name=\"planar\">\n  <link name=\"base_link\"/>\n",
    );
    let i_across = length * length / 12.0;
    for i in 1..=n {
        let x = if i == 1 { 0.0 } else { length };
        let parent = if i == 1 {
            "base_link".to_owned()
        } else {
            format!("link{}", i - 1)
        };
        writeln!(
            s,
            "  <link name=\"link{i}\"><inertial><origin xyz=\"{h} 0 0\"/><mass value=\"1\"/>\
             <inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" iyy=\"{i_across}\" iyz=\"0\" izz=\"{i_across}\"/>\
             </inertial></link>\n  <joint name=\"joint{i}\" type=\"revolute\"><parent link=\"{parent}\"/>\
             <child link=\"link{i}\"/><origin xyz=\"{x} 0 0\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-3.1416\" upper=\"3.1416\" effort=\"100\" velocity=\"10\"/></joint>",
            h = length / 2.0
        )
        .unwrap();
    }
    s.push_str("</robot>\n");
    s
}

/// A serial chain of `n` revolute joints as compact URDF text (`l0` .. `lN`, `j1` .. `jN`),
/// alternating axes z, y, x and a 0.01 m offset, each link 1 kg; for the very long chain.
pub fn long_chain_urdf(n: usize) -> String {
    let mut s = String::with_capacity(330 * n + 100);
    s.push_str("<robot name=\"long\">\n<link name=\"l0\"/>\n");
    for i in 1..=n {
        let axis = ["0 0 1", "0 1 0", "1 0 0"][i % 3];
        writeln!(
            s,
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{p}\"/><child link=\"l{i}\"/><origin xyz=\"0.01 0 0\"/><axis xyz=\"{axis}\"/></joint>",
            p = i - 1
        )
        .unwrap();
    }
    s.push_str("</robot>\n");
    s
}

/// Joint types of the random trees.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `revolute` (with a limit).
    Revolute,
    /// `continuous`.
    Continuous,
    /// `prismatic` (with a limit).
    Prismatic,
    /// `fixed`.
    Fixed,
}

impl Kind {
    fn urdf(self) -> &'static str {
        match self {
            Kind::Revolute => "revolute",
            Kind::Continuous => "continuous",
            Kind::Prismatic => "prismatic",
            Kind::Fixed => "fixed",
        }
    }
    /// Whether the joint has one degree of freedom.
    pub fn moves(self) -> bool {
        self != Kind::Fixed
    }
}

/// One joint of a random tree; its child is link `index + 1`, link 0 is the root.
#[derive(Debug, Clone)]
pub struct JointSpec {
    /// Joint type.
    pub kind: Kind,
    /// Index of the parent link (< index + 1).
    pub parent: usize,
    /// Origin translation [m].
    pub xyz: [f64; 3],
    /// Origin roll, pitch, yaw [rad].
    pub rpy: [f64; 3],
    /// Axis as written (not normalised); `None`: no `<axis>` element (spec default x).
    pub axis: Option<[f64; 3]>,
    /// `(leader joint index, multiplier, offset)`; the leader has a smaller index.
    pub mimic: Option<(usize, f64, f64)>,
}

/// A random tree of links and joints, with the chain to test and points on it.
#[derive(Debug, Clone)]
pub struct TreeSpec {
    /// The joints; link `i + 1` is the child of joint `i`.
    pub joints: Vec<JointSpec>,
    /// Base link index (an ancestor of `tip`).
    pub base: usize,
    /// Tip link index.
    pub tip: usize,
    /// Points `(link index, offset)`; links not carried by the chain are skipped.
    pub points: Vec<(usize, [f64; 3])>,
    /// Chain joint positions, one per chain variable (extra entries unused) [rad or m].
    pub q: Vec<f64>,
}

fn fmt3(v: [f64; 3]) -> String {
    // `{:?}` prints the shortest string that parses back to the same f64.
    format!("{:?} {:?} {:?}", v[0], v[1], v[2])
}

impl TreeSpec {
    /// Link names: `link0` (root), `link1`, ...
    pub fn link_name(i: usize) -> String {
        format!("link{i}")
    }

    /// The tree as URDF text.
    pub fn urdf(&self) -> String {
        let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"random\">\n");
        for i in 0..=self.joints.len() {
            writeln!(
                s,
                "  <link name=\"link{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>"
            )
            .unwrap();
        }
        for (i, j) in self.joints.iter().enumerate() {
            writeln!(s, "  <joint name=\"joint{i}\" type=\"{}\">", j.kind.urdf()).unwrap();
            writeln!(
                s,
                "    <parent link=\"link{}\"/><child link=\"link{}\"/>",
                j.parent,
                i + 1
            )
            .unwrap();
            writeln!(
                s,
                "    <origin xyz=\"{}\" rpy=\"{}\"/>",
                fmt3(j.xyz),
                fmt3(j.rpy)
            )
            .unwrap();
            if let Some(a) = j.axis {
                writeln!(s, "    <axis xyz=\"{}\"/>", fmt3(a)).unwrap();
            }
            if matches!(j.kind, Kind::Revolute | Kind::Prismatic) {
                s.push_str("    <limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"1\"/>\n");
            }
            if let Some((leader, m, o)) = j.mimic {
                writeln!(
                    s,
                    "    <mimic joint=\"joint{leader}\" multiplier=\"{m:?}\" offset=\"{o:?}\"/>"
                )
                .unwrap();
            }
            s.push_str("  </joint>\n");
        }
        s.push_str("</robot>\n");
        s
    }

    /// Parent joint index of each link (None for the root).
    fn parent_joint(&self, link: usize) -> Option<usize> {
        link.checked_sub(1)
    }

    /// Links on the path base → tip.
    pub fn path(&self) -> Vec<usize> {
        let mut path = vec![self.tip];
        let mut cur = self.tip;
        while cur != self.base {
            cur = self.joints[cur - 1].parent;
            path.push(cur);
        }
        path.reverse();
        path
    }

    /// The chain variables (joint indices), base → tip: moving, non-mimic joints on the path.
    pub fn variables(&self) -> Vec<usize> {
        self.path()[1..]
            .iter()
            .map(|&l| l - 1)
            .filter(|&j| self.joints[j].kind.moves() && self.joints[j].mimic.is_none())
            .collect()
    }

    /// Each joint's position for chain variables `q`: variables take q, mimic joints follow
    /// their leader, all other joints are locked at 0.
    pub fn joint_values(&self, q: &[f64]) -> Vec<f64> {
        let vars = self.variables();
        let mut values = vec![0.0; self.joints.len()];
        for (i, j) in self.joints.iter().enumerate() {
            values[i] = match (j.mimic, vars.iter().position(|&v| v == i)) {
                (Some((leader, m, o)), _) => m * values[leader] + o,
                (None, Some(k)) => q[k],
                (None, None) => 0.0,
            };
        }
        values
    }

    /// Reference forward kinematics written straight from the URDF spec, independent of
    /// the crate: `T_parent_child = T(xyz) Rz(yaw) Ry(pitch) Rx(roll) motion(value)`, with
    /// the motion a rotation about, or translation along, the normalised axis
    /// (default x). Returns `pose_base_link` for every link.
    pub fn reference_poses(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        let values = self.joint_values(q);
        let mut world = vec![Isometry3::identity(); self.joints.len() + 1];
        for (i, j) in self.joints.iter().enumerate() {
            let r = Rotation3::from_axis_angle(&Vector3::z_axis(), j.rpy[2])
                * Rotation3::from_axis_angle(&Vector3::y_axis(), j.rpy[1])
                * Rotation3::from_axis_angle(&Vector3::x_axis(), j.rpy[0]);
            let origin = Isometry3::from_parts(
                Translation3::new(j.xyz[0], j.xyz[1], j.xyz[2]),
                UnitQuaternion::from_rotation_matrix(&r),
            );
            let a = j.axis.unwrap_or([1.0, 0.0, 0.0]);
            let a = Vector3::new(a[0], a[1], a[2]).normalize();
            let motion = match j.kind {
                Kind::Revolute | Kind::Continuous => Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_rotation_matrix(&rodrigues(&a, values[i])),
                ),
                Kind::Prismatic => Isometry3::from_parts(
                    Translation3::from(a * values[i]),
                    UnitQuaternion::identity(),
                ),
                Kind::Fixed => Isometry3::identity(),
            };
            world[i + 1] = world[j.parent] * origin * motion;
        }
        let base_inv = world[self.base].inverse();
        world.iter().map(|w| base_inv * w).collect()
    }
}

/// `exp([a]x theta)` by Rodrigues' formula, for a unit axis `a`.
pub fn rodrigues(a: &Vector3<f64>, theta: f64) -> Rotation3<f64> {
    let k = a.cross_matrix();
    Rotation3::from_matrix_unchecked(
        Matrix3::identity() + k * theta.sin() + k * k * (1.0 - theta.cos()),
    )
}

/// Raw draws for one joint, mapped into a [`JointSpec`] by [`tree_spec`].
type RawJoint = (
    u8,
    (bool, f64),
    [f64; 3],
    [f64; 3],
    (bool, [f64; 3]),
    (u8, f64, f64, f64),
);

fn raw_joint() -> impl Strategy<Value = RawJoint> {
    (
        0u8..4,
        (prop::bool::weighted(0.8), 0.0..1.0f64),
        prop::array::uniform3(-0.5..0.5f64),
        prop::array::uniform3(-3.2..3.2f64),
        (
            prop::bool::weighted(0.85),
            prop::array::uniform3(-2.0..2.0f64),
        ),
        (0u8..10, 0.0..1.0f64, -2.0..2.0f64, -0.5..0.5f64),
    )
}

/// Random trees of 1 to `max_joints` joints: revolute, continuous, prismatic or fixed
/// with equal odds, random origins (xyz within ±0.5 m, any rpy), random non-unit axes
/// (and sometimes none, for the spec default), mostly serial (each link hangs from the
/// previous one with odds 0.8, else from a random earlier link), and about one joint in
/// ten a mimic of an earlier moving joint. The chain runs from a random ancestor of a
/// random tip; points sit on random links.
pub fn tree_spec(max_joints: usize) -> impl Strategy<Value = TreeSpec> {
    (1..=max_joints)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(raw_joint(), n),
                0.0..1.0f64,
                0.0..1.0f64,
                prop::collection::vec((0.0..1.0f64, prop::array::uniform3(-0.3..0.3f64)), 1..4),
                prop::collection::vec(-3.0..3.0f64, n),
            )
        })
        .prop_map(|(raw, tip_pick, base_pick, point_picks, q)| {
            let mut joints: Vec<JointSpec> = Vec::with_capacity(raw.len());
            for (
                i,
                (
                    kind,
                    (serial, parent_pick),
                    xyz,
                    rpy,
                    (has_axis, axis),
                    (mimic_roll, leader_pick, m, o),
                ),
            ) in raw.into_iter().enumerate()
            {
                let kind = [
                    Kind::Revolute,
                    Kind::Continuous,
                    Kind::Prismatic,
                    Kind::Fixed,
                ][kind as usize];
                let parent = if serial { i } else { pick(parent_pick, i + 1) };
                let axis = if axis.iter().map(|c| c * c).sum::<f64>() < 0.01 {
                    [0.0, 0.0, 1.5]
                } else {
                    axis
                };
                let leaders: Vec<usize> = (0..i).filter(|&k| joints[k].kind.moves()).collect();
                let mimic = if kind.moves() && mimic_roll == 0 && !leaders.is_empty() {
                    Some((leaders[pick(leader_pick, leaders.len())], m, o))
                } else {
                    None
                };
                joints.push(JointSpec {
                    kind,
                    parent,
                    xyz,
                    rpy,
                    axis: has_axis.then_some(axis),
                    mimic,
                });
            }
            let tip = pick(tip_pick, joints.len() + 1);
            let mut ancestors = vec![tip];
            while let Some(&l) = ancestors.last().filter(|&&l| l != 0) {
                ancestors.push(joints[l - 1].parent);
            }
            let base = ancestors[pick(base_pick, ancestors.len())];
            let points = point_picks
                .into_iter()
                .map(|(p, off)| (pick(p, joints.len() + 1), off))
                .collect();
            TreeSpec {
                joints,
                base,
                tip,
                points,
                q,
            }
        })
}

/// Maps a draw in [0, 1) to an index below `n`.
fn pick(u: f64, n: usize) -> usize {
    ((u * n as f64) as usize).min(n - 1)
}

/// `q + dq`: the configuration update for revolute, continuous and prismatic joints (all
/// have one position variable on the real line), i.e. `integrate(q, dq)`.
pub fn integrate(q: &[f64], dq: &[f64]) -> Vec<f64> {
    q.iter().zip(dq).map(|(a, b)| a + b).collect()
}

/// `(position, rotation)` of a link point in the chain's base frame at `q`.
pub fn point_pose(chain: &Chain, q: &[f64], point: &LinkPoint) -> (Point3<f64>, Rotation3<f64>) {
    let mut data = Data::new(chain);
    let poses = fk(chain, &mut data, q).expect("fk at a finite q of the right length");
    (
        poses.point(point),
        poses.link(point.link).rotation.to_rotation_matrix(),
    )
}

/// Central finite-difference Jacobian (6 × nq, rows `[linear; angular]`, base axes, at the
/// point) of a link point: linear rows from the point's positions at `integrate(q, ±h e_k)`,
/// angular rows from `log(R(q + h e_k) R(q - h e_k)^T) / 2h`.
pub fn fd_jacobian(chain: &Chain, q: &[f64], point: &LinkPoint) -> Matrix6xX<f64> {
    let n = chain.nq();
    let mut j = Matrix6xX::zeros(n);
    for k in 0..n {
        let mut dq = vec![0.0; n];
        dq[k] = FD_STEP;
        let (p_plus, r_plus) = point_pose(chain, &integrate(q, &dq), point);
        dq[k] = -FD_STEP;
        let (p_minus, r_minus) = point_pose(chain, &integrate(q, &dq), point);
        let lin = (p_plus - p_minus) / (2.0 * FD_STEP);
        let ang = rotation_log(&(r_plus * r_minus.inverse())) / (2.0 * FD_STEP);
        j.fixed_view_mut::<3, 1>(0, k).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, k).copy_from(&ang);
    }
    j
}

/// The link ids of a robot, by name.
pub fn link(robot: &Robot, name: &str) -> LinkId {
    robot.link_id(name).expect("the sample robot has this link")
}

/// `log(R)` as a rotation vector [rad], accurate for small angles too (nalgebra's
/// `scaled_axis` goes through `acos` of the trace, which loses half the digits near the
/// identity): `v = vee(R - R^T) / 2 = sin(theta) n`, `theta = atan2(|v|, (tr R - 1) / 2)`.
pub fn rotation_log(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let v = Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) / 2.0;
    let s = v.norm();
    let c = (m.trace() - 1.0) / 2.0;
    let theta = s.atan2(c);
    if s < 1e-300 { v } else { v * (theta / s) }
}
