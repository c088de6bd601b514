//! Signed distance between two convex sets in f64: GJK for the distance when they are
//! apart, handing over to EPA ([`crate::epa`]) for the penetration depth when they
//! overlap, both on support maps and both allocation-free (fixed-size storage on the
//! stack).
//!
//! Why not parry's GJK: in parry3d 0.31, `VoronoiSimplex::add_point` refuses a new
//! support point as a duplicate when a squared length (in m², 1-simplex: a squared area
//! in m⁴) is under `10 * EPSILON` (1.2e-6 in f32): at robot scale (parts of 5-20 cm) a
//! point 1 mm from the last one, or a few degrees off the current segment's line, is
//! "already there", and GJK stops with its current upper bound, millimetres above the
//! distance (the issue-9 Panda hull cases, always on the far side). This GJK stops on
//! a certified gap between its upper bound (`|v|`, a real pair of points) and its lower
//! bound (`v·w / |v|`, a separating plane): [`TOLERANCE`].
//!
//! The sets are a core (point, segment, triangle, box, cylinder, convex hull) each; a
//! part with a radius (sphere, capsule) is its core's Minkowski sum with a ball, and the
//! caller subtracts the radii (signed distances of convex sets satisfy
//! `sd(A + B_r, B) = sd(A, B) - r`).

use nalgebra::{Matrix3, Vector3};

use crate::epa::penetration;

type V = Vector3<f64>;

/// Certified gap at which GJK stops \[m\]: the answer lies between a lower and an
/// upper bound this close (far under the 1e-6 m the crate promises, over f64 round-off
/// at metre scale, ~1e-16 m). On a curved surface of radius r the witness direction is
/// then good to about `sqrt(2 TOLERANCE / r)`: 4.5e-5 rad for r = 0.1 m.
pub(crate) const TOLERANCE: f64 = 1.0e-10;

/// GJK iterations at most: polytopes converge in a handful; a cylinder's curved side
/// converges linearly, and the slowest seen in the tests took 40.
const GJK_ROUNDS: usize = 128;

/// Below this sine of the angle between a direction and a cylinder's axis \[-\], the
/// direction counts as along the axis (f64 round-off of the projection is ~1e-16).
const PARALLEL: f64 = 1.0e-12;

/// A convex core in a common frame.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Support<'a> {
    /// A point \[m\].
    Point(V),
    /// A segment between two points \[m\].
    Segment(V, V),
    /// A triangle \[m\].
    Triangle(V, V, V),
    /// A box centred at the origin of the common frame, along its axes: half extents
    /// \[m\] (an obstacle box in its own frame).
    AlignedBox(V),
    /// A box: centre, rotation (columns = its axes), half extents \[m\].
    Box {
        centre: V,
        rotation: Matrix3<f64>,
        half: V,
    },
    /// A solid cylinder: centre, unit axis, half length and radius \[m\].
    Cylinder {
        centre: V,
        axis: V,
        half: f64,
        radius: f64,
    },
    /// The convex hull of `vertices` (given in their own frame), placed by rotation
    /// and translation.
    Hull {
        rotation: Matrix3<f64>,
        translation: V,
        vertices: &'a [V],
    },
}

impl Support<'_> {
    /// A point of the set maximising `u·x`.
    pub(crate) fn support(&self, u: &V) -> V {
        match self {
            Support::Point(p) => *p,
            Support::Segment(a, b) => {
                if u.dot(a) >= u.dot(b) {
                    *a
                } else {
                    *b
                }
            }
            Support::Triangle(a, b, c) => {
                let (da, db, dc) = (u.dot(a), u.dot(b), u.dot(c));
                if da >= db && da >= dc {
                    *a
                } else if db >= dc {
                    *b
                } else {
                    *c
                }
            }
            Support::AlignedBox(half) => V::new(
                half.x.copysign(u.x),
                half.y.copysign(u.y),
                half.z.copysign(u.z),
            ),
            Support::Box {
                centre,
                rotation,
                half,
            } => {
                let local = rotation.tr_mul(u);
                let corner = V::new(
                    half.x.copysign(local.x),
                    half.y.copysign(local.y),
                    half.z.copysign(local.z),
                );
                centre + rotation * corner
            }
            Support::Cylinder {
                centre,
                axis,
                half,
                radius,
            } => {
                let ua = u.dot(axis);
                let radial = u - axis * ua;
                // Re-project: for u nearly along the axis, `radial` is round-off whose
                // own axial part is as large as it (then any cap point is a support
                // point, and the cap's centre is taken).
                let radial = radial - axis * radial.dot(axis);
                let len2 = radial.norm_squared();
                let rim = if len2 > PARALLEL * PARALLEL * u.norm_squared() {
                    radial * (*radius / len2.sqrt())
                } else {
                    V::zeros()
                };
                centre + axis * half.copysign(ua) + rim
            }
            Support::Hull {
                rotation,
                translation,
                vertices,
            } => {
                let local = rotation.tr_mul(u);
                let mut best = vertices[0];
                let mut value = best.dot(&local);
                for v in &vertices[1..] {
                    let d = v.dot(&local);
                    if d > value {
                        value = d;
                        best = *v;
                    }
                }
                translation + rotation * best
            }
        }
    }

    /// A point inside the set (for the first search direction).
    pub(crate) fn centre(&self) -> V {
        match self {
            Support::Point(p) => *p,
            Support::Segment(a, b) => 0.5 * (a + b),
            Support::Triangle(a, b, c) => (a + b + c) / 3.0,
            Support::AlignedBox(_) => V::zeros(),
            Support::Box { centre, .. } | Support::Cylinder { centre, .. } => *centre,
            Support::Hull {
                rotation,
                translation,
                vertices,
            } => translation + rotation * vertices[0],
        }
    }
}

/// A vertex of the Minkowski difference `A - B`, with the points of A and B it came from.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Vertex {
    pub(crate) w: V,
    pub(crate) a: V,
    pub(crate) b: V,
}

pub(crate) fn support_difference(a: &Support<'_>, b: &Support<'_>, u: &V) -> Vertex {
    let pa = a.support(u);
    let pb = b.support(&-u);
    Vertex {
        w: pa - pb,
        a: pa,
        b: pb,
    }
}

/// The signed distance of two convex cores with witness points, in their common frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Signed {
    /// Signed distance \[m\]: positive apart, negative overlapping (minus the depth).
    pub dist: f64,
    /// Witness on A and on B: `on_b - on_a = normal * dist`.
    pub on_a: V,
    pub on_b: V,
    /// Unit normal from A toward B: moving A along it decreases `dist`.
    pub normal: V,
    /// The certified gap between the bounds the answer was read between \[m\]
    /// (under [`TOLERANCE`] unless an iteration cap or EPA's round-off stop was hit).
    /// Only the unit tests read it: the crate reports distances, not bounds.
    #[cfg_attr(not(test), allow(dead_code))]
    pub gap: f64,
}

/// The simplex of GJK, with the barycentric weights of its point nearest the origin.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Simplex {
    pub(crate) v: [Vertex; 4],
    pub(crate) n: usize,
}

/// A tetrahedron face holding the closest point: squared distance, its vertices, their
/// weights and which carry weight.
type FaceChoice = (f64, [usize; 3], [f64; 3], [bool; 3]);

/// Closest point of the simplex to the origin: reduces the simplex to the smallest face
/// holding it and returns the barycentric weights of the remaining vertices; `None`
/// when the origin is inside the tetrahedron.
fn reduce(s: &mut Simplex) -> Option<[f64; 4]> {
    match s.n {
        1 => Some([1.0, 0.0, 0.0, 0.0]),
        2 => {
            let (a, b) = (s.v[0].w, s.v[1].w);
            let ab = b - a;
            let t = -a.dot(&ab) / ab.norm_squared();
            // `t` is NaN only for a zero-length segment, which `DUPLICATE` keeps out.
            if t <= 0.0 || t.is_nan() {
                s.n = 1;
                Some([1.0, 0.0, 0.0, 0.0])
            } else if t >= 1.0 {
                s.v[0] = s.v[1];
                s.n = 1;
                Some([1.0, 0.0, 0.0, 0.0])
            } else {
                Some([1.0 - t, t, 0.0, 0.0])
            }
        }
        3 => {
            let (weights, keep) = triangle_weights(&s.v[0].w, &s.v[1].w, &s.v[2].w);
            Some(compact(s, &weights, keep))
        }
        _ => {
            // Tetrahedron: the origin is inside unless a face's plane separates it from
            // the opposite vertex; then the answer is on the nearest such face.
            // A flat tetrahedron (volume at round-off level) holds nothing: then every
            // face is a candidate.
            let faces = [[0, 1, 2, 3], [0, 1, 3, 2], [0, 2, 3, 1], [1, 2, 3, 0]];
            let (a0, b0, c0, d0) = (s.v[0].w, s.v[1].w, s.v[2].w, s.v[3].w);
            let volume = (b0 - a0).cross(&(c0 - a0)).dot(&(d0 - a0));
            let size = (b0 - a0).norm().max((c0 - a0).norm()).max((d0 - a0).norm());
            let flat = volume.abs() <= FLAT * size * size * size;
            let mut best: Option<FaceChoice> = None;
            for [i, j, k, o] in faces {
                let (a, b, c, d) = (s.v[i].w, s.v[j].w, s.v[k].w, s.v[o].w);
                let n = (b - a).cross(&(c - a));
                let side_origin = -n.dot(&a);
                let side_other = n.dot(&(d - a));
                if flat || side_origin * side_other < 0.0 {
                    let (weights, keep) = triangle_weights(&a, &b, &c);
                    let p = a * weights[0] + b * weights[1] + c * weights[2];
                    let d2 = p.norm_squared();
                    if best.is_none_or(|b| d2 < b.0) {
                        best = Some((d2, [i, j, k], weights, keep));
                    }
                }
            }
            let (_, idx, weights, keep) = best?;
            let tri = [s.v[idx[0]], s.v[idx[1]], s.v[idx[2]]];
            s.v[..3].copy_from_slice(&tri);
            s.n = 3;
            Some(compact(s, &weights, keep))
        }
    }
}

/// Drops the vertices with zero weight (keeping the order of the rest).
fn compact(s: &mut Simplex, weights: &[f64; 3], keep: [bool; 3]) -> [f64; 4] {
    let mut out = [0.0; 4];
    let mut n = 0;
    for i in 0..3 {
        if keep[i] {
            s.v[n] = s.v[i];
            out[n] = weights[i];
            n += 1;
        }
    }
    s.n = n;
    out
}

/// Barycentric weights of the point of triangle (a, b, c) nearest the origin, and which
/// vertices carry weight (Voronoi regions, as for a point-triangle query).
pub(crate) fn triangle_weights(a: &V, b: &V, c: &V) -> ([f64; 3], [bool; 3]) {
    let ab = b - a;
    let ac = c - a;
    let ap = -a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return ([1.0, 0.0, 0.0], [true, false, false]);
    }
    let bp = -b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return ([0.0, 1.0, 0.0], [false, true, false]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return ([1.0 - t, t, 0.0], [true, true, false]);
    }
    let cp = -c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return ([0.0, 0.0, 1.0], [false, false, true]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return ([1.0 - t, 0.0, t], [true, false, true]);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return ([0.0, 1.0 - t, t], [false, true, true]);
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    ([1.0 - v - w, v, w], [true, true, true])
}

fn combine(s: &Simplex, weights: &[f64; 4]) -> (V, V, V) {
    let mut w = V::zeros();
    let mut a = V::zeros();
    let mut b = V::zeros();
    for (v, weight) in s.v[..s.n].iter().zip(weights) {
        w += v.w * *weight;
        a += v.a * *weight;
        b += v.b * *weight;
    }
    (w, a, b)
}

/// A tetrahedron is flat when its volume (six times, as a triple product) is under this
/// fraction of its longest edge cubed \[-\] (round-off of the triple product is
/// ~1e-16 relative).
const FLAT: f64 = 1.0e-12;

/// How far apart two points must be, relative to the scene scale, to count as distinct
/// simplex vertices \[-\] (f64 round-off of the support points is ~1e-16 relative).
pub(crate) const DUPLICATE: f64 = 1.0e-14;

/// The signed distance of `a` and `b` (cores, no radius).
pub(crate) fn signed_distance(a: &Support<'_>, b: &Support<'_>) -> Signed {
    signed_distance_below(a, b, f64::INFINITY).expect("no bound to exceed")
}

/// [`signed_distance`], or `None` as soon as GJK's lower bound proves the distance is
/// at least `bound` \[m\] (a walk's best so far: the pair cannot beat it).
pub(crate) fn signed_distance_below(
    a: &Support<'_>,
    b: &Support<'_>,
    bound: f64,
) -> Option<Signed> {
    signed_distance_from(a, b, bound, &(a.centre() - b.centre()))
}

/// [`signed_distance_below`], starting from the direction `start` (from B toward A; a
/// good guess, such as a bounding core's witness direction, saves most rounds).
pub(crate) fn signed_distance_from(
    a: &Support<'_>,
    b: &Support<'_>,
    bound: f64,
    start: &V,
) -> Option<Signed> {
    let mut u = *start;
    if u.norm_squared() == 0.0 {
        u = V::x();
    }
    let first = support_difference(a, b, &-u);
    let mut s = Simplex {
        v: [first; 4],
        n: 1,
    };
    let mut v = first.w;
    // The witnesses of `v`, kept so that a stalled round can answer without a copy.
    let (mut wa, mut wb) = (first.a, first.b);
    let scale = first
        .w
        .norm()
        .max(first.a.norm())
        .max(first.b.norm())
        .max(1.0);
    let duplicate2 = (DUPLICATE * scale).powi(2);
    let mut lower = f64::NEG_INFINITY;
    for _ in 0..GJK_ROUNDS {
        let vn = v.norm();
        if vn <= DUPLICATE * scale {
            // The origin is on the simplex: touching or overlapping.
            return Some(penetration(a, b, &s));
        }
        let w = support_difference(a, b, &-v);
        lower = lower.max(v.dot(&w.w) / vn);
        if lower >= bound {
            return None;
        }
        if vn - lower <= TOLERANCE {
            return Some(separated(vn, wa, wb, &v, vn - lower));
        }
        if s.v[..s.n]
            .iter()
            .any(|x| (x.w - w.w).norm_squared() <= duplicate2)
        {
            // No new direction: the bounds cannot move further.
            return Some(stalled(a, b, &s, vn, wa, wb, &v, lower));
        }
        s.v[s.n] = w;
        s.n += 1;
        match reduce(&mut s) {
            None => return Some(penetration(a, b, &s)),
            Some(wts) => {
                let (nv, na, nb) = combine(&s, &wts);
                if nv.norm_squared() >= vn * vn {
                    // Round-off: no progress; the previous answer stands.
                    return Some(stalled(a, b, &s, vn, wa, wb, &v, lower));
                }
                v = nv;
                wa = na;
                wb = nb;
            }
        }
    }
    let vn = v.norm();
    Some(stalled(a, b, &s, vn, wa, wb, &v, lower))
}

/// GJK could not move its bounds further: apart (the upper bound, with its gap) if a
/// separating plane was found (`lower > 0`), else overlapping or touching (EPA).
#[allow(clippy::too_many_arguments)]
fn stalled(
    a: &Support<'_>,
    b: &Support<'_>,
    s: &Simplex,
    vn: f64,
    on_a: V,
    on_b: V,
    v: &V,
    lower: f64,
) -> Signed {
    if lower > 0.0 {
        separated(vn, on_a, on_b, v, vn - lower)
    } else {
        penetration(a, b, s)
    }
}

fn separated(dist: f64, on_a: V, on_b: V, v: &V, gap: f64) -> Signed {
    Signed {
        dist,
        on_a,
        on_b,
        normal: -v / dist,
        gap: gap.max(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::epa::EPA_TOLERANCE;
    use approx::assert_abs_diff_eq;

    fn unit_box(centre: V) -> Support<'static> {
        Support::Box {
            centre,
            rotation: Matrix3::identity(),
            half: V::repeat(0.5),
        }
    }

    /// Two axis-aligned unit boxes: apart along x by 0.3 (closed form: the gap), and
    /// overlapping by 0.2 along x (depth 0.2, the smallest of the per-axis overlaps
    /// 0.2, 1.0 - 0.1, 1.0).
    #[test]
    fn boxes_apart_and_overlapping() {
        let a = unit_box(V::zeros());
        let s = signed_distance(&a, &unit_box(V::new(1.3, 0.2, -0.4)));
        assert_abs_diff_eq!(s.dist, 0.3, epsilon = TOLERANCE);
        assert!(s.gap <= TOLERANCE);
        assert_abs_diff_eq!(s.normal, V::x(), epsilon = 1e-9);
        assert_abs_diff_eq!(s.on_b - s.on_a, s.normal * s.dist, epsilon = 1e-9);
        let s = signed_distance(&a, &unit_box(V::new(0.8, 0.1, 0.0)));
        assert_abs_diff_eq!(s.dist, -0.2, epsilon = TOLERANCE);
        assert_abs_diff_eq!(s.normal, V::x(), epsilon = 1e-9);
        assert_abs_diff_eq!(s.on_b - s.on_a, s.normal * s.dist, epsilon = 1e-9);
    }

    /// A point against a cylinder (closed form: radial, axial, rim regions, and inside:
    /// minus the distance to the nearest of side and caps), and the symmetry
    /// sd(a, b) = sd(b, a) with swapped witnesses.
    #[test]
    fn point_cylinder_closed_form() {
        let cyl = Support::Cylinder {
            centre: V::zeros(),
            axis: V::z(),
            half: 0.2,
            radius: 0.1,
        };
        for (p, expected) in [
            (V::new(0.3, 0.0, 0.05), 0.2),
            (V::new(0.0, 0.05, 0.5), 0.3),
            (V::new(0.4, 0.0, 0.6), (0.3f64).hypot(0.4)),
            (V::new(0.07, 0.0, 0.1), -0.03),
            (V::new(0.0, 0.01, 0.15), -0.05),
        ] {
            let s = signed_distance(&Support::Point(p), &cyl);
            assert_abs_diff_eq!(s.dist, expected, epsilon = 1e-9);
            let t = signed_distance(&cyl, &Support::Point(p));
            assert_abs_diff_eq!(t.dist, s.dist, epsilon = 1e-9);
            // Directions on the curved side: sqrt(2 gap / r) each (see TOLERANCE), with
            // gaps of 1e-10 m (GJK and EPA) 4.5e-5 rad at r = 0.1 m.
            let angle = (2.0 * EPA_TOLERANCE.max(TOLERANCE) / 0.1_f64).sqrt();
            assert_abs_diff_eq!(t.normal, -s.normal, epsilon = 2.0 * angle);
            assert_abs_diff_eq!(s.on_b - s.on_a, s.normal * s.dist, epsilon = 1e-9);
        }
    }
}
