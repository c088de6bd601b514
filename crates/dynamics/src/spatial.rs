//! Spatial algebra with fixed-size nalgebra types, `[linear; angular]` order.
//!
//! A motion (twist) is the velocity of the body point at the frame origin plus the
//! angular velocity; a force (wrench) is the force plus the moment about the frame
//! origin. Transforms are rotation matrices and translations (no quaternions in the hot
//! loops). Derivations follow Featherstone, *Rigid Body Dynamics Algorithms* (2008),
//! ch. 2, rewritten for the `[linear; angular]` order.

use nalgebra::{Matrix3, Vector3, Vector6};

/// A spatial vector as two 3-vectors: `lin` first, then `ang`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spatial {
    /// Linear part (velocity of the origin point [m/s], or force \[N\]).
    pub lin: Vector3<f64>,
    /// Angular part (angular velocity [rad/s], or moment about the origin [N m]).
    pub ang: Vector3<f64>,
}

impl Spatial {
    /// The zero vector.
    pub fn zero() -> Self {
        Spatial {
            lin: Vector3::zeros(),
            ang: Vector3::zeros(),
        }
    }

    /// From parts.
    pub fn new(lin: Vector3<f64>, ang: Vector3<f64>) -> Self {
        Spatial { lin, ang }
    }

    /// As a `[linear; angular]` 6-vector.
    pub fn to_vector6(&self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }

    /// Scaled by `s`.
    #[inline]
    pub fn scale(&self, s: f64) -> Self {
        Spatial::new(self.lin * s, self.ang * s)
    }

    /// Sum.
    #[inline]
    pub fn add(&self, o: &Spatial) -> Self {
        Spatial::new(self.lin + o.lin, self.ang + o.ang)
    }

    /// Scalar product of a motion with a force (power \[W\]).
    #[inline]
    pub fn dot(&self, o: &Spatial) -> f64 {
        self.lin.dot(&o.lin) + self.ang.dot(&o.ang)
    }

    /// Motion cross product `self × m` (self and m motions): `[w × v2 + v × w2; w × w2]`.
    #[inline]
    pub fn cross_motion(&self, m: &Spatial) -> Spatial {
        Spatial::new(
            self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            self.ang.cross(&m.ang),
        )
    }

    /// Force cross product `self ×* f` (self a motion, f a force): `[w × f; w × n + v × f]`.
    #[inline]
    pub fn cross_force(&self, f: &Spatial) -> Spatial {
        Spatial::new(
            self.ang.cross(&f.lin),
            self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
        )
    }
}

/// `[v]×`, the matrix of `v × ·`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The rotation by `angle` about the unit `axis` (Rodrigues' formula).
#[inline]
pub fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// The pose of a child frame in its parent: `rot` = `R_parent_child`, `trans` = the
/// child origin in parent coordinates \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// `R_parent_child`.
    pub rot: Matrix3<f64>,
    /// Child origin in the parent frame \[m\].
    pub trans: Vector3<f64>,
}

impl Transform {
    /// The identity.
    pub fn identity() -> Self {
        Transform {
            rot: Matrix3::identity(),
            trans: Vector3::zeros(),
        }
    }

    /// Composition `self * o` (o's frame expressed through self's).
    #[inline]
    pub fn compose(&self, o: &Transform) -> Transform {
        Transform {
            rot: self.rot * o.rot,
            trans: self.trans + self.rot * o.trans,
        }
    }

    /// A parent-frame motion expressed in the child frame:
    /// `w_c = R^T w`, `v_c = R^T (v - p × w)`.
    #[inline]
    pub fn motion_to_child(&self, m: &Spatial) -> Spatial {
        Spatial::new(
            self.rot.tr_mul(&(m.lin - self.trans.cross(&m.ang))),
            self.rot.tr_mul(&m.ang),
        )
    }

    /// A child-frame force expressed in the parent frame: `f_p = R f`, `n_p = R n + p × f_p`.
    #[inline]
    pub fn force_to_parent(&self, f: &Spatial) -> Spatial {
        let lin = self.rot * f.lin;
        Spatial::new(lin, self.rot * f.ang + self.trans.cross(&lin))
    }
}

/// A rigid body's inertia about a frame origin: mass, first moment `h = m c` and the
/// rotational inertia about the origin, all in that frame's axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidInertia {
    /// Mass \[kg\].
    pub mass: f64,
    /// First moment of mass `m c` [kg m].
    pub h: Vector3<f64>,
    /// Rotational inertia about the frame origin [kg m^2].
    pub rot: Matrix3<f64>,
}

impl RigidInertia {
    /// No mass.
    pub fn zero() -> Self {
        RigidInertia {
            mass: 0.0,
            h: Vector3::zeros(),
            rot: Matrix3::zeros(),
        }
    }

    /// From URDF-style data: mass \[kg\], centre of mass \[m\] and inertia about it [kg m^2],
    /// all in this frame. Parallel axis theorem: `I_o = I_c + m ([c]×)^T [c]×`.
    pub fn from_com(mass: f64, com: &Vector3<f64>, inertia_com: &Matrix3<f64>) -> Self {
        let c = skew(com);
        RigidInertia {
            mass,
            h: com * mass,
            rot: inertia_com + c.tr_mul(&c) * mass,
        }
    }

    /// Sum of two bodies in the same frame.
    pub fn add(&self, o: &RigidInertia) -> Self {
        RigidInertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            rot: self.rot + o.rot,
        }
    }

    /// The body's inertia about the parent's origin in parent axes, given the pose of the
    /// body's frame in the parent: `h_p = R h + m p`,
    /// `I_p = R I R^T - ([R h]×[p]× + [p]×[R h]×) - m [p]×²`.
    #[inline]
    pub fn to_parent(&self, x: &Transform) -> RigidInertia {
        let hr = x.rot * self.h;
        let sh = skew(&hr);
        let sp = skew(&x.trans);
        let ss = sh * sp;
        RigidInertia {
            mass: self.mass,
            h: hr + x.trans * self.mass,
            rot: x.rot * self.rot * x.rot.transpose() - ss - ss.transpose() - sp * sp * self.mass,
        }
    }

    /// Momentum of a motion: `[m v - h × w; I w + h × v]`.
    #[inline]
    pub fn mul_motion(&self, m: &Spatial) -> Spatial {
        Spatial::new(
            m.lin * self.mass - self.h.cross(&m.ang),
            self.rot * m.ang + self.h.cross(&m.lin),
        )
    }
}

/// A rigid-body (or composite) inertia about a frame's origin in its axes (the base's,
/// or in CRBA's local pass the segment's), with the rotational inertia kept as its six
/// distinct entries: what CRBA sums and applies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BaseInertia {
    /// Mass \[kg\].
    pub(crate) mass: f64,
    /// First moment of mass `m c` [kg m].
    pub(crate) h: Vector3<f64>,
    /// Rotational inertia about the frame origin [kg m^2]: `[xx, yy, zz, xy, xz, yz]`.
    pub(crate) rot: [f64; 6],
}

impl BaseInertia {
    /// No mass.
    pub(crate) fn zero() -> Self {
        BaseInertia {
            mass: 0.0,
            h: Vector3::zeros(),
            rot: [0.0; 6],
        }
    }

    /// A body of mass `m` with inertia `ic` about its centre of mass in body axes, body
    /// rotation `r` and centre of mass `c` (base frame), about the base origin:
    /// `I = R I_c R^T + m (|c|² 1 - c c^T)` (`R I_c`, then one triangle of `(R I_c) R^T`).
    #[inline]
    pub(crate) fn of_body(m: f64, c: &Vector3<f64>, r: &Matrix3<f64>, ic: &Matrix3<f64>) -> Self {
        let ri = r * ic;
        let e = |i: usize, j: usize| {
            ri[(i, 0)] * r[(j, 0)] + ri[(i, 1)] * r[(j, 1)] + ri[(i, 2)] * r[(j, 2)]
                - m * c[i] * c[j]
        };
        let d = m * c.norm_squared();
        BaseInertia {
            mass: m,
            h: c * m,
            rot: [
                e(0, 0) + d,
                e(1, 1) + d,
                e(2, 2) + d,
                e(0, 1),
                e(0, 2),
                e(1, 2),
            ],
        }
    }

    /// The same inertia with its rotational part as six entries.
    #[inline]
    pub(crate) fn of_rigid(i: &RigidInertia) -> Self {
        let r = &i.rot;
        BaseInertia {
            mass: i.mass,
            h: i.h,
            rot: [
                r[(0, 0)],
                r[(1, 1)],
                r[(2, 2)],
                r[(0, 1)],
                r[(0, 2)],
                r[(1, 2)],
            ],
        }
    }

    /// A body of mass `m`, first moment `h` and rotational inertia `rot` about a child
    /// frame's origin, all already in the parent's axes, about the parent's origin, the
    /// child origin being at `t`: `h_p = h + m t`, and with `u = h + m t / 2`,
    /// `I_p = I - (t u^T + u t^T) + 2 (t · u) 1` (the shift of [`RigidInertia::to_parent`],
    /// `-([h]×[t]× + [t]×[h]×) - m [t]×²`, with `[a]×[b]× = b a^T - (a · b) 1`).
    #[inline]
    pub(crate) fn shifted(m: f64, h: &Vector3<f64>, rot: &[f64; 6], t: &Vector3<f64>) -> Self {
        let u = h + t * (0.5 * m);
        let d = 2.0 * t.dot(&u);
        let e = |i: usize, j: usize| t[i] * u[j] + u[i] * t[j];
        BaseInertia {
            mass: m,
            h: h + t * m,
            rot: [
                rot[0] - e(0, 0) + d,
                rot[1] - e(1, 1) + d,
                rot[2] - e(2, 2) + d,
                rot[3] - e(0, 1),
                rot[4] - e(0, 2),
                rot[5] - e(1, 2),
            ],
        }
    }

    /// Sum of two inertias in the same frame.
    #[inline]
    pub(crate) fn add(&self, o: &BaseInertia) -> Self {
        let (a, b) = (&self.rot, &o.rot);
        BaseInertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            rot: [
                a[0] + b[0],
                a[1] + b[1],
                a[2] + b[2],
                a[3] + b[3],
                a[4] + b[4],
                a[5] + b[5],
            ],
        }
    }

    /// Momentum of a motion: `[m v - h × w; I w + h × v]`.
    #[inline]
    pub(crate) fn mul_motion(&self, m: &Spatial) -> Spatial {
        let [xx, yy, zz, xy, xz, yz] = self.rot;
        let w = &m.ang;
        let iw = Vector3::new(
            xx * w.x + xy * w.y + xz * w.z,
            xy * w.x + yy * w.y + yz * w.z,
            xz * w.x + yz * w.y + zz * w.z,
        );
        Spatial::new(
            m.lin * self.mass - self.h.cross(w),
            iw + self.h.cross(&m.lin),
        )
    }
}

/// A general symmetric spatial inertia (articulated-body inertia) in 3 × 3 blocks:
/// `f = A v + B w`, `n = B^T v + C w`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockInertia {
    /// Linear–linear block (symmetric) \[kg\].
    pub a: Matrix3<f64>,
    /// Linear–angular block [kg m].
    pub b: Matrix3<f64>,
    /// Angular–angular block (symmetric) [kg m^2].
    pub c: Matrix3<f64>,
}

impl BlockInertia {
    /// Zero.
    pub fn zero() -> Self {
        BlockInertia {
            a: Matrix3::zeros(),
            b: Matrix3::zeros(),
            c: Matrix3::zeros(),
        }
    }

    /// From a rigid body: `A = m 1`, `B = -[h]×`, `C = I`.
    #[inline]
    pub fn from_rigid(r: &RigidInertia) -> Self {
        BlockInertia {
            a: Matrix3::from_diagonal_element(r.mass),
            b: -skew(&r.h),
            c: r.rot,
        }
    }

    /// From a rigid body's inertia with six rotational entries: `A = m 1`, `B = -[h]×`,
    /// `C = I`.
    #[inline]
    pub(crate) fn from_base(r: &BaseInertia) -> Self {
        let [xx, yy, zz, xy, xz, yz] = r.rot;
        BlockInertia {
            a: Matrix3::from_diagonal_element(r.mass),
            b: -skew(&r.h),
            c: Matrix3::new(
                xx, xy, xz, //
                xy, yy, yz, //
                xz, yz, zz,
            ),
        }
    }

    /// Force for a motion.
    #[inline]
    pub fn mul_motion(&self, m: &Spatial) -> Spatial {
        Spatial::new(
            self.a * m.lin + self.b * m.ang,
            self.b.tr_mul(&m.lin) + self.c * m.ang,
        )
    }

    /// In-place sum.
    #[inline]
    pub fn add_assign(&mut self, o: &BlockInertia) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }

    /// `self - u u^T / d` for the force `u` (the articulated-body update). The symmetric
    /// blocks are updated on one triangle and mirrored, so they stay exactly symmetric
    /// (what [`BlockInertia::to_parent`] relies on).
    #[inline]
    pub fn sub_outer(&self, u: &Spatial, d_inv: f64) -> BlockInertia {
        let ul = u.lin * d_inv;
        let ua = u.ang * d_inv;
        BlockInertia {
            a: sub_sym_outer(&self.a, &ul, &u.lin),
            b: self.b - ul * u.ang.transpose(),
            c: sub_sym_outer(&self.c, &ua, &u.ang),
        }
    }

    /// `X^T I X`: this child-frame inertia about the parent origin in parent axes, for
    /// symmetric `A` and `C` (read on their upper triangle). Rotated `A' = R A R^T` (same
    /// for B, C), then shifted by p: `B_p = B' - A' [p]×`,
    /// `C_p = C' + [p]× B' + ([p]× B')^T - [p]× A' [p]×`.
    ///
    /// The symmetric blocks are rotated as `(R S)` and then only the six distinct
    /// entries `(R S)_i · R_j`; the products with `[p]×` are cross products (no
    /// multiplications by its zero diagonal), and `[p]× A' [p]×`, symmetric, on one
    /// triangle: 192 multiplications against 243 for the nine 3 × 3 products (the
    /// `to_parent_plain` of the tests, which it matches to rounding).
    #[inline]
    pub fn to_parent(&self, x: &Transform) -> BlockInertia {
        let r = &x.rot;
        shifted(
            &rotate_symmetric(&self.a, r),
            &(r * self.b * r.transpose()),
            &rotate_symmetric(&self.c, r),
            &x.trans,
        )
    }

    /// [`BlockInertia::to_parent`] for a pose whose rotation is the turn about z by the
    /// angle of cosine `c` and sine `s` (`R = [c -s 0; s c 0; 0 0 1]`), translation `p`:
    /// the rotation mixes only the x and y rows and columns (20 multiplications for each
    /// symmetric block and 24 for B, not 45 and 54). Matches `to_parent` to rounding.
    #[inline]
    pub fn to_parent_about_z(&self, c: f64, s: f64, p: &Vector3<f64>) -> BlockInertia {
        shifted(
            &rotate_symmetric_about_z(&self.a, c, s),
            &rotate_about_z(&self.b, c, s),
            &rotate_symmetric_about_z(&self.c, c, s),
            p,
        )
    }
}

/// The shift of [`BlockInertia::to_parent`] on the rotated blocks `A'`, `B'`, `C'` (A', C'
/// symmetric): `B_p = B' - A' [p]×`, `C_p = C' + [p]× B' + ([p]× B')^T - [p]× A' [p]×`.
#[inline]
fn shifted(a: &Matrix3<f64>, b: &Matrix3<f64>, c: &Matrix3<f64>, p: &Vector3<f64>) -> BlockInertia {
    // M = A' [p]×: row i is (row i of A') × p; A' symmetric, so row i = column i.
    let m0 = a.column(0).cross(p);
    let m1 = a.column(1).cross(p);
    let m2 = a.column(2).cross(p);
    let m = Matrix3::new(
        m0.x, m0.y, m0.z, //
        m1.x, m1.y, m1.z, //
        m2.x, m2.y, m2.z,
    );
    // N = [p]× B': column j is p × (column j of B').
    let n0 = p.cross(&b.column(0));
    let n1 = p.cross(&b.column(1));
    let n2 = p.cross(&b.column(2));
    // S = [p]× M (symmetric): S_ij = (p × column j of M)_i, for i <= j.
    let s0 = p.cross(&m.column(0));
    let s1 = p.cross(&m.column(1));
    let s2 = p.cross(&m.column(2));
    let c00 = c[(0, 0)] + 2.0 * n0.x - s0.x;
    let c11 = c[(1, 1)] + 2.0 * n1.y - s1.y;
    let c22 = c[(2, 2)] + 2.0 * n2.z - s2.z;
    let c01 = c[(0, 1)] + n1.x + n0.y - s1.x;
    let c02 = c[(0, 2)] + n2.x + n0.z - s2.x;
    let c12 = c[(1, 2)] + n2.y + n1.z - s2.y;
    BlockInertia {
        a: *a,
        b: b - m,
        c: Matrix3::new(
            c00, c01, c02, //
            c01, c11, c12, //
            c02, c12, c22,
        ),
    }
}

/// `R_z S R_z^T` for a symmetric `S` (upper triangle read), `R_z` the turn about z of
/// cosine `c` and sine `s`: `T = R_z S` on rows x and y, then columns x and y of
/// `T R_z^T`, on one triangle.
#[inline]
fn rotate_symmetric_about_z(s_: &Matrix3<f64>, c: f64, s: f64) -> Matrix3<f64> {
    let (s00, s01, s02, s11, s12) = (s_[(0, 0)], s_[(0, 1)], s_[(0, 2)], s_[(1, 1)], s_[(1, 2)]);
    let (t00, t01, t02) = (c * s00 - s * s01, c * s01 - s * s11, c * s02 - s * s12);
    let (t10, t11, t12) = (s * s00 + c * s01, s * s01 + c * s11, s * s02 + c * s12);
    let x00 = c * t00 - s * t01;
    let x01 = s * t00 + c * t01;
    let x11 = s * t10 + c * t11;
    Matrix3::new(
        x00,
        x01,
        t02, //
        x01,
        x11,
        t12, //
        t02,
        t12,
        s_[(2, 2)],
    )
}

/// `R_z B R_z^T` for a general `B` (as [`rotate_symmetric_about_z`]).
#[inline]
fn rotate_about_z(b: &Matrix3<f64>, c: f64, s: f64) -> Matrix3<f64> {
    let t = |j: usize| {
        (
            c * b[(0, j)] - s * b[(1, j)],
            s * b[(0, j)] + c * b[(1, j)],
            b[(2, j)],
        )
    };
    let (t0, t1, t2) = (t(0), t(1), t(2));
    // Row i of T R_z^T: (c T_i0 - s T_i1, s T_i0 + c T_i1, T_i2).
    Matrix3::new(
        c * t0.0 - s * t1.0,
        s * t0.0 + c * t1.0,
        t2.0,
        c * t0.1 - s * t1.1,
        s * t0.1 + c * t1.1,
        t2.1,
        c * t0.2 - s * t1.2,
        s * t0.2 + c * t1.2,
        t2.2,
    )
}

/// `R S R^T` for a symmetric `S` (its upper triangle read), exactly symmetric: `T = R S`,
/// then `T_i · R_j` for the six `i <= j` (45 multiplications, not 54).
#[inline]
fn rotate_symmetric(s: &Matrix3<f64>, r: &Matrix3<f64>) -> Matrix3<f64> {
    let sym = Matrix3::new(
        s[(0, 0)],
        s[(0, 1)],
        s[(0, 2)],
        s[(0, 1)],
        s[(1, 1)],
        s[(1, 2)],
        s[(0, 2)],
        s[(1, 2)],
        s[(2, 2)],
    );
    let t = r * sym;
    let e =
        |i: usize, j: usize| t[(i, 0)] * r[(j, 0)] + t[(i, 1)] * r[(j, 1)] + t[(i, 2)] * r[(j, 2)];
    let (x00, x11, x22, x01, x02, x12) = (e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2));
    Matrix3::new(
        x00, x01, x02, //
        x01, x11, x12, //
        x02, x12, x22,
    )
}

/// `S - w u^T` on the upper triangle of the symmetric `S`, mirrored (`w = u / d`).
#[inline]
fn sub_sym_outer(s: &Matrix3<f64>, w: &Vector3<f64>, u: &Vector3<f64>) -> Matrix3<f64> {
    let e = |i: usize, j: usize| s[(i, j)] - w[i] * u[j];
    let (x00, x11, x22, x01, x02, x12) = (e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2));
    Matrix3::new(
        x00, x01, x02, //
        x01, x11, x12, //
        x02, x12, x22,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Matrix6, Rotation3};

    fn motion_matrix(x: &Transform) -> Matrix6<f64> {
        // Columns: images of the unit motions.
        Matrix6::from_fn(|r, c| {
            let mut e = Vector6::zeros();
            e[c] = 1.0;
            let m = x.motion_to_child(&Spatial::new(
                e.fixed_rows::<3>(0).into(),
                e.fixed_rows::<3>(3).into(),
            ));
            m.to_vector6()[r]
        })
    }

    fn sample() -> (Transform, RigidInertia) {
        let x = Transform {
            rot: *Rotation3::from_euler_angles(0.3, -0.7, 1.1).matrix(),
            trans: Vector3::new(0.2, -0.4, 0.9),
        };
        let i = RigidInertia::from_com(
            2.5,
            &Vector3::new(0.1, 0.05, -0.2),
            &Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, 0.03, 0.02, 0.03, 0.25),
        );
        (x, i)
    }

    #[test]
    fn inertia_transforms_agree_with_the_6x6_product() {
        // X^T I X with X the 6x6 motion transform parent -> child (Featherstone eq. 2.66).
        let (x, i) = sample();
        let xm = motion_matrix(&x);
        let b = BlockInertia::from_rigid(&i);
        let i6 = Matrix6::from_fn(|r, c| {
            let mut e = Vector6::zeros();
            e[c] = 1.0;
            b.mul_motion(&Spatial::new(
                e.fixed_rows::<3>(0).into(),
                e.fixed_rows::<3>(3).into(),
            ))
            .to_vector6()[r]
        });
        let expected = xm.transpose() * i6 * xm;
        let rigid = BlockInertia::from_rigid(&i.to_parent(&x));
        let block = b.to_parent(&x);
        for (got, name) in [(rigid, "rigid"), (block, "block")] {
            let m = Matrix6::from_fn(|r, c| {
                let mut e = Vector6::zeros();
                e[c] = 1.0;
                got.mul_motion(&Spatial::new(
                    e.fixed_rows::<3>(0).into(),
                    e.fixed_rows::<3>(3).into(),
                ))
                .to_vector6()[r]
            });
            assert_relative_eq!(m, expected, epsilon = 1e-12, max_relative = 1e-12);
            let _ = name;
        }
    }

    /// The plain `X^T I X`: nine 3 × 3 products (the implementation before the
    /// structured one; the reference it is checked against).
    fn to_parent_plain(i: &BlockInertia, x: &Transform) -> BlockInertia {
        let r = &x.rot;
        let rt = r.transpose();
        let a = r * i.a * rt;
        let b = r * i.b * rt;
        let c = r * i.c * rt;
        let sp = skew(&x.trans);
        let asp = a * sp;
        let psb = sp * b;
        BlockInertia {
            a,
            b: b - asp,
            c: c + psb + psb.transpose() - sp * asp,
        }
    }

    /// Deterministic uniform draws in [-1, 1) (`testkit::SplitMix64`).
    struct Draws(testkit::SplitMix64);

    impl Draws {
        fn next(&mut self) -> f64 {
            self.0.uniform(-1.0, 1.0)
        }

        fn symmetric(&mut self, scale: f64) -> Matrix3<f64> {
            let m = Matrix3::from_fn(|_, _| self.next() * scale);
            m + m.transpose()
        }

        /// An articulated inertia of entries up to `scale` (symmetric `A` and `C`).
        fn inertia(&mut self, scale: f64) -> BlockInertia {
            BlockInertia {
                a: self.symmetric(scale),
                b: Matrix3::from_fn(|_, _| self.next() * scale),
                c: self.symmetric(scale),
            }
        }
    }

    /// `X^T I X` evaluated on absolute values (|R|, |p|, |A|, |B|, |C|, every sign +): per
    /// entry the sum of the magnitudes of its terms, which bounds the entry's rounding.
    fn magnitudes(i: &BlockInertia, x: &Transform) -> BlockInertia {
        let sp = skew(&x.trans).abs();
        let (r, rt) = (x.rot.abs(), x.rot.transpose().abs());
        let a = r * i.a.abs() * rt;
        let b = r * i.b.abs() * rt;
        let c = r * i.c.abs() * rt;
        let asp = a * sp;
        let psb = sp * b;
        BlockInertia {
            a,
            b: b + asp,
            c: c + psb + psb.transpose() + sp * asp,
        }
    }

    /// Every entry of `got` within `bound` times its magnitude of `expected`, and `got`'s
    /// symmetric blocks exactly symmetric.
    fn assert_within(
        got: &BlockInertia,
        expected: &BlockInertia,
        magnitudes: &BlockInertia,
        bound: f64,
        case: usize,
    ) {
        for (g, p, m, block) in [
            (&got.a, &expected.a, &magnitudes.a, "A"),
            (&got.b, &expected.b, &magnitudes.b, "B"),
            (&got.c, &expected.c, &magnitudes.c, "C"),
        ] {
            for k in 0..9 {
                let gap = (g[k] - p[k]).abs();
                assert!(
                    gap <= bound * m[k],
                    "case {case}, block {block}[{k}]: {} vs {}, gap {gap:e} > {:e}",
                    g[k],
                    p[k],
                    bound * m[k]
                );
            }
        }
        assert_eq!(got.a, got.a.transpose(), "case {case}");
        assert_eq!(got.c, got.c.transpose(), "case {case}");
    }

    #[test]
    fn structured_inertia_transform_matches_the_plain_products() {
        // Both evaluate the same polynomial in (R, p, A, B, C). Along any path from the
        // inputs to an output entry the plain products round at most 15 times (R S R^T:
        // two 3-term dot products, 6; a product with [p]x, 3 more; [p]x A' [p]x, 6; the
        // three additions of C_p, 3) and the structured ones at most 12 (6; a cross
        // product, 2; the second cross product of [p]x A' [p]x, 2; two additions, 2). So
        // each differs from the exact entry by at most gamma_15 resp. gamma_12 times the
        // same entry evaluated on absolute values (|R|, |p|, |A|, |B|, |C|, every sign
        // +: the sum of the magnitudes of the terms; Higham, Accuracy and Stability of
        // Numerical Algorithms, 2nd ed., sec. 3.1 and 3.5), and from each other by at
        // most (15 + 12) u (1 + O(u)) times it: 32 u is the bound used.
        let bound = 32.0 * f64::EPSILON / 2.0;
        let mut draws = Draws(testkit::SplitMix64::new(14));
        for case in 0..2000 {
            // Magnitudes from 1e-3 to 1e3 (a light link to a heavy articulated body).
            let scale = 10f64.powf(3.0 * draws.next());
            let rot = *Rotation3::from_euler_angles(
                std::f64::consts::PI * draws.next(),
                std::f64::consts::PI * draws.next(),
                std::f64::consts::PI * draws.next(),
            )
            .matrix();
            let x = Transform {
                rot,
                trans: Vector3::new(draws.next(), draws.next(), draws.next()) * 2.0,
            };
            let inertia = draws.inertia(scale);
            let got = inertia.to_parent(&x);
            let plain = to_parent_plain(&inertia, &x);
            assert_within(&got, &plain, &magnitudes(&inertia, &x), bound, case);
        }
    }

    #[test]
    fn inertia_transform_about_z_matches_the_general_one() {
        // to_parent_about_z and to_parent evaluate the same polynomial when R is the
        // turn about z (to_parent's extra terms are products with R's exact zeros and
        // ones). Each rounds at most 12 times along a path (see the test above; the
        // turn's products are as deep as the general ones'), so they differ by at most
        // (12 + 12) u (1 + O(u)) times the absolute-value evaluation: 32 u is used.
        let bound = 32.0 * f64::EPSILON / 2.0;
        let mut draws = Draws(testkit::SplitMix64::new(16));
        for case in 0..2000 {
            let scale = 10f64.powf(3.0 * draws.next());
            let angle = std::f64::consts::PI * draws.next();
            let (s, c) = angle.sin_cos();
            let rot = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
            let trans = Vector3::new(draws.next(), draws.next(), draws.next()) * 2.0;
            let inertia = draws.inertia(scale);
            let got = inertia.to_parent_about_z(c, s, &trans);
            let x = Transform { rot, trans };
            let general = inertia.to_parent(&x);
            assert_within(&got, &general, &magnitudes(&inertia, &x), bound, case);
        }
    }

    #[test]
    fn force_transform_is_the_dual_of_the_motion_transform() {
        // Power is frame-independent: f_p · m_p = f_c · (X m_p) for f_p = X^T f_c.
        let (x, _) = sample();
        let m = Spatial::new(Vector3::new(0.3, -1.0, 0.2), Vector3::new(0.5, 0.1, -0.7));
        let f = Spatial::new(Vector3::new(2.0, 0.4, -1.0), Vector3::new(-0.3, 0.8, 0.6));
        let lhs = x.force_to_parent(&f).dot(&m);
        let rhs = f.dot(&x.motion_to_child(&m));
        assert_relative_eq!(lhs, rhs, epsilon = 1e-12);
    }

    #[test]
    fn rodrigues_matches_nalgebra() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        let r = axis_angle(&axis, 0.77);
        let expected = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 0.77);
        assert_relative_eq!(r, *expected.matrix(), epsilon = 1e-14);
    }
}
