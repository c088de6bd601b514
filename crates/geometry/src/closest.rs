//! Closest points between points, segments and triangles, in f64, by Voronoi regions.
//!
//! These are the exact distances of the round link parts (a sphere is a point plus a
//! radius, a capsule a segment plus a radius) to one mesh triangle, so the mesh walk
//! in [`crate::bvh`] needs no iterative (GJK) query for them. Formulas after Ericson,
//! *Real-Time Collision Detection* (2005), sections 5.1.5 (point–triangle) and 5.1.9
//! (segment–segment); the segment–triangle case is the minimum over the five feature
//! pairs that can hold the closest points of a segment and a triangle that do not
//! cross (both end points against the triangle, the segment against each edge).

use nalgebra::Vector3;

/// Below this squared length [m²] a segment counts as a point, and two segments as
/// parallel when the squared sine of their angle times their squared lengths is below
/// it: far under the resolution of f32 mesh files (1e-7 m at metre scale), far above
/// f64 round-off.
const DEGENERATE: f64 = 1.0e-24;

/// A triangle with its corners \[m\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Triangle {
    pub a: Vector3<f64>,
    pub b: Vector3<f64>,
    pub c: Vector3<f64>,
}

/// Closest point of triangle `t` to point `p`.
pub(crate) fn closest_point_triangle(p: &Vector3<f64>, t: &Triangle) -> Vector3<f64> {
    let (a, b, c) = (&t.a, &t.b, &t.c);
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Parameter in [0, 1] of the point of segment `p + t d` closest to `x`.
pub(crate) fn segment_parameter(p: &Vector3<f64>, d: &Vector3<f64>, x: &Vector3<f64>) -> f64 {
    let dd = d.norm_squared();
    if dd <= DEGENERATE {
        0.0
    } else {
        ((x - p).dot(d) / dd).clamp(0.0, 1.0)
    }
}

/// Closest points of segments `p1 + s d1` and `p2 + t d2` (s, t in [0, 1]): `(s, t)`.
/// Parallel segments get one of their closest pairs.
pub(crate) fn closest_segment_segment(
    p1: &Vector3<f64>,
    d1: &Vector3<f64>,
    p2: &Vector3<f64>,
    d2: &Vector3<f64>,
) -> (f64, f64) {
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    if a <= DEGENERATE && e <= DEGENERATE {
        return (0.0, 0.0);
    }
    if a <= DEGENERATE {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = d1.dot(&r);
    if e <= DEGENERATE {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = d1.dot(d2);
    let denom = a * e - b * b;
    let mut s = if denom > DEGENERATE * (a + e) {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, t)
}

/// Closest points of the segment `p + s d` (s in [0, 1]) and triangle `tri`:
/// `(s, point on the segment, point on the triangle)`. A segment crossing the triangle
/// gets its crossing point twice (distance 0).
pub(crate) fn closest_segment_triangle(
    p: &Vector3<f64>,
    d: &Vector3<f64>,
    tri: &Triangle,
) -> (f64, Vector3<f64>, Vector3<f64>) {
    let q = p + d;
    let normal = (tri.b - tri.a).cross(&(tri.c - tri.a));
    let hp = normal.dot(&(p - tri.a));
    let hq = normal.dot(&(q - tri.a));
    if (hp <= 0.0 && hq >= 0.0) || (hp >= 0.0 && hq <= 0.0) {
        // Through the triangle's plane: a crossing inside the triangle is the answer.
        let dh = hp - hq;
        if dh != 0.0 {
            let s = hp / dh;
            let x = p + d * s;
            let on = closest_point_triangle(&x, tri);
            if (on - x).norm_squared() <= DEGENERATE {
                return (s, x, x);
            }
        }
    }
    let on_p = closest_point_triangle(p, tri);
    let mut best = (0.0, *p, on_p, (on_p - p).norm_squared());
    let on_q = closest_point_triangle(&q, tri);
    let dq = (on_q - q).norm_squared();
    if dq < best.3 {
        best = (1.0, q, on_q, dq);
    }
    for (e0, e1) in [(&tri.a, &tri.b), (&tri.b, &tri.c), (&tri.c, &tri.a)] {
        let de = e1 - e0;
        let (s, t) = closest_segment_segment(p, d, e0, &de);
        let x = p + d * s;
        let y = e0 + de * t;
        let dd = (y - x).norm_squared();
        if dd < best.3 {
            best = (s, x, y, dd);
        }
    }
    (best.0, best.1, best.2)
}

/// Closest points of the segment `p + t d` (t in [0, 1]) and the axis-aligned box
/// `[-half, half]`: `(t, squared distance)`. The squared distance from the segment's
/// point to the box, `f(t) = sum_i max(|p_i + t d_i| - h_i, 0)^2`, is convex and
/// piecewise quadratic, with breaks where a coordinate crosses a face plane; its slope
/// is piecewise linear and non-decreasing, so the minimum is where the slope changes
/// sign: found on the sorted breaks, then solved on its piece (exact, no iteration).
pub(crate) fn closest_segment_box(
    p: &Vector3<f64>,
    d: &Vector3<f64>,
    half: &Vector3<f64>,
) -> (f64, f64) {
    let slope = |t: f64| -> f64 {
        (0..3)
            .map(|i| {
                let x = p[i] + t * d[i];
                2.0 * d[i] * (x - x.clamp(-half[i], half[i]))
            })
            .sum()
    };
    let value = |t: f64| -> f64 {
        (0..3)
            .map(|i| {
                let x = p[i] + t * d[i];
                let out = x.abs() - half[i];
                if out > 0.0 { out * out } else { 0.0 }
            })
            .sum()
    };
    let t = if slope(0.0) >= 0.0 {
        0.0
    } else if slope(1.0) <= 0.0 {
        1.0
    } else {
        let mut breaks = [1.0f64; 8];
        let mut n = 0;
        for i in 0..3 {
            if d[i] != 0.0 {
                for h in [-half[i], half[i]] {
                    let t = (h - p[i]) / d[i];
                    if t > 0.0 && t < 1.0 {
                        breaks[n] = t;
                        n += 1;
                    }
                }
            }
        }
        breaks[n] = 1.0;
        let breaks = &mut breaks[..=n];
        breaks.sort_unstable_by(f64::total_cmp);
        // The first break with a non-negative slope ends the piece holding the root.
        let mut lo = 0.0;
        let mut hi = 1.0;
        for &b in breaks.iter() {
            if slope(b) >= 0.0 {
                hi = b;
                break;
            }
            lo = b;
        }
        // Linear on [lo, hi]: slope(t) = s0 + (t - lo) (s1 - s0) / (hi - lo).
        let (s0, s1) = (slope(lo), slope(hi));
        if s1 > s0 {
            (lo - s0 * (hi - lo) / (s1 - s0)).clamp(lo, hi)
        } else {
            lo
        }
    };
    (t, value(t))
}

/// A solid cylinder: centre, unit axis, half length and radius \[m\].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cylinder {
    pub centre: Vector3<f64>,
    pub axis: Vector3<f64>,
    pub half: f64,
    pub radius: f64,
}

impl Cylinder {
    /// A point of the cylinder maximising `u·x` (unit `u`; along the axis, the cap's
    /// centre).
    pub(crate) fn support_point(&self, u: &Vector3<f64>) -> Vector3<f64> {
        let ua = u.dot(&self.axis);
        let radial = u - self.axis * ua;
        let len = radial.norm();
        let rim = if len > 0.0 {
            radial * (self.radius / len)
        } else {
            Vector3::zeros()
        };
        self.centre + self.axis * self.half.copysign(ua) + rim
    }

    /// The support value `max u·x` over the cylinder (unit `u`).
    pub(crate) fn support_value(&self, u: &Vector3<f64>) -> f64 {
        let ua = u.dot(&self.axis);
        u.dot(&self.centre) + self.half * ua.abs() + self.radius * (1.0 - ua * ua).max(0.0).sqrt()
    }

    /// The point of the solid cylinder nearest `x` (`x` itself inside).
    pub(crate) fn project(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let rel = x - self.centre;
        let z = self.axis.dot(&rel);
        let radial = rel - self.axis * z;
        let rho = radial.norm();
        let radial = if rho > self.radius {
            radial * (self.radius / rho)
        } else {
            radial
        };
        self.centre + self.axis * z.clamp(-self.half, self.half) + radial
    }
}

/// Largest gap between a pair's distance and the lower bound from the plane through it
/// for the pair to count as the closest (`closest_cylinder_box`, and the mesh walk's
/// edge contacts) \[m\]: a certified pair is exact to this; the closed forms come to
/// f64 round-off (~1e-16 m at metre scale), far under the crate's GJK gap (1e-10 m).
pub(crate) const CERTIFIED_GAP: f64 = 1.0e-13;

/// Closest points of a solid cylinder and the box `[-half, half]` when apart, from a
/// guess `toward` (unit, from the cylinder toward the box: the direction between their
/// nearest points, roughly), by closed forms on the box's features facing that way:
/// the face (the cylinder's lowest point toward its plane, over it), the corner (its
/// projection on the cylinder), the corner's three edges (segment–cylinder). A pair is
/// the answer when the plane through it, normal to their join, certifies it: the box's
/// lowest value along the join minus the cylinder's highest is within
/// [`CERTIFIED_GAP`] of their distance (both sets then lie on their sides of slabs
/// that thin). `(point on the cylinder, point on the box)`, or `None` if no candidate
/// certifies (the caller solves it iteratively).
pub(crate) fn closest_cylinder_box(
    cylinder: &Cylinder,
    half: &Vector3<f64>,
    toward: &Vector3<f64>,
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let certified = |p: &Vector3<f64>, q: &Vector3<f64>| {
        let v = q - p;
        let d = v.norm();
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let n = v / d;
        let lowest = -half.dot(&n.abs());
        d - (lowest - cylinder.support_value(&n)) <= CERTIFIED_GAP
    };
    // The face whose outward normal points back at the cylinder the most.
    let k = toward.iamax();
    let mut m = Vector3::zeros();
    m[k] = -1.0f64.copysign(toward[k]);
    let p = cylinder.support_point(&-m);
    let h = m.dot(&p) - half[k];
    if h > 0.0 {
        let q = p - m * h;
        if (0..3).all(|j| j == k || q[j].abs() <= half[j]) {
            return Some((p, q));
        }
    }
    // The corner facing the cylinder, then its edges.
    let corner = half.zip_map(toward, |h, t| -h.copysign(t));
    let p = cylinder.project(&corner);
    if certified(&p, &corner) {
        return Some((p, corner));
    }
    // An edge contact's edge is normal to the join: the edges most across `toward`
    // first.
    let mut axes = [0, 1, 2];
    axes.sort_unstable_by(|&i, &j| toward[i].abs().total_cmp(&toward[j].abs()));
    for j in axes {
        let mut d = Vector3::zeros();
        d[j] = -2.0 * corner[j];
        let (t, p) = closest_segment_cylinder(&corner, &d, cylinder);
        let q = corner + d * t;
        if certified(&p, &q) {
            return Some((p, q));
        }
    }
    None
}

/// Regula-falsi steps at most of [`closest_segment_cylinder`]: the Illinois variant
/// gains digits superlinearly on a smooth piece of the slope, so the bracket ends the
/// search long before.
const CYLINDER_STEPS: usize = 64;

/// Closest points of the segment `p + t d` (t in [0, 1]) and a solid cylinder:
/// `(t, point on the cylinder)`. The squared distance from the segment's point to the
/// cylinder is convex in t (the squared distance to a convex set), with slope
/// `2 d·(x - project(x))`, continuous and non-decreasing: its root is bracketed and
/// narrowed by the Illinois variant of regula falsi until the bracket is a few ulps
/// wide (or the slope is exactly zero). Then `t` is within that bracket of a minimiser,
/// so the distance is within `|slope| * width` of the minimum (f64 round-off).
pub(crate) fn closest_segment_cylinder(
    p: &Vector3<f64>,
    d: &Vector3<f64>,
    cylinder: &Cylinder,
) -> (f64, Vector3<f64>) {
    let slope = |t: f64| {
        let x = p + d * t;
        d.dot(&(x - cylinder.project(&x)))
    };
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let (mut f_lo, mut f_hi) = (slope(lo), slope(hi));
    let t = if f_lo >= 0.0 {
        0.0
    } else if f_hi <= 0.0 {
        1.0
    } else {
        // Which end the last step replaced (-1 lo, +1 hi): twice the same end halves the
        // other end's value (Illinois), so the bracket shrinks from both sides.
        let mut last = 0i8;
        let mut t = 0.5;
        for _ in 0..CYLINDER_STEPS {
            t = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
            if !(t > lo && t < hi) {
                t = 0.5 * (lo + hi);
            }
            if t <= lo || t >= hi {
                // No representable point strictly inside: the bracket is one ulp.
                break;
            }
            let f = slope(t);
            if f == 0.0 {
                break;
            }
            if f < 0.0 {
                lo = t;
                f_lo = f;
                if last == -1 {
                    f_hi *= 0.5;
                }
                last = -1;
            } else {
                hi = t;
                f_hi = f;
                if last == 1 {
                    f_lo *= 0.5;
                }
                last = 1;
            }
            if hi - lo <= 4.0 * f64::EPSILON {
                break;
            }
        }
        t
    };
    (t, cylinder.project(&(p + d * t)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A small deterministic generator (64-bit LCG, Knuth's MMIX constants).
    struct Lcg(u64);

    impl Lcg {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }

        fn vector(&mut self, half: f64) -> Vector3<f64> {
            Vector3::new(
                self.uniform(-half, half),
                self.uniform(-half, half),
                self.uniform(-half, half),
            )
        }
    }

    /// Sample grid resolution of the brute-force minimum (per parameter).
    const GRID: usize = 60;

    /// Brute force: minimum distance over a barycentric grid of the triangle and a grid
    /// of the segment, refined around the best sample by the closed-form point–triangle
    /// distance of segment samples (an upper bound of the true distance).
    fn brute_segment_triangle(p: &Vector3<f64>, d: &Vector3<f64>, t: &Triangle) -> f64 {
        let mut best = f64::INFINITY;
        for i in 0..=GRID * 20 {
            let x = p + d * (i as f64 / (GRID * 20) as f64);
            best = best.min((closest_point_triangle(&x, t) - x).norm());
        }
        best
    }

    /// Point–triangle: the closed form is no farther than any of a grid of triangle
    /// points (it is the minimum), and equal to the minimum over a fine grid up to the
    /// grid's spacing.
    #[test]
    fn point_triangle_is_the_minimum() {
        let mut rng = Lcg(11);
        for _ in 0..200 {
            let t = Triangle {
                a: rng.vector(1.0),
                b: rng.vector(1.0),
                c: rng.vector(1.0),
            };
            let p = rng.vector(2.0);
            let x = closest_point_triangle(&p, &t);
            let dist = (x - p).norm();
            let mut grid_best = f64::INFINITY;
            for i in 0..=GRID {
                for j in 0..=GRID - i {
                    let (u, v) = (i as f64 / GRID as f64, j as f64 / GRID as f64);
                    let y = t.a + (t.b - t.a) * u + (t.c - t.a) * v;
                    grid_best = grid_best.min((y - p).norm());
                }
            }
            assert!(dist <= grid_best + 1e-12, "{dist} > {grid_best}");
            // Grid spacing: longest edge / GRID.
            let h = [(t.b - t.a).norm(), (t.c - t.b).norm(), (t.a - t.c).norm()]
                .into_iter()
                .fold(0.0, f64::max)
                / GRID as f64;
            assert!(grid_best - dist <= h, "{grid_best} vs {dist}, h {h}");
        }
    }

    /// Segment–triangle against a dense sampling of the segment (each sample's exact
    /// point–triangle distance): never farther than the samples, and within the
    /// sampling step of their minimum; the points returned are `distance` apart and on
    /// their features. Includes crossing segments (distance 0) and segments parallel to
    /// the triangle's plane and to an edge.
    #[test]
    fn segment_triangle_matches_brute_force() {
        let mut rng = Lcg(5);
        let mut cases = Vec::new();
        for _ in 0..300 {
            let t = Triangle {
                a: rng.vector(1.0),
                b: rng.vector(1.0),
                c: rng.vector(1.0),
            };
            cases.push((rng.vector(1.5), rng.vector(1.0), t));
        }
        // Parallel to the plane z = 0.3 above a triangle in z = 0, and along an edge.
        let flat = Triangle {
            a: Vector3::new(0.0, 0.0, 0.0),
            b: Vector3::new(1.0, 0.0, 0.0),
            c: Vector3::new(0.0, 1.0, 0.0),
        };
        cases.push((
            Vector3::new(-0.5, 0.2, 0.3),
            Vector3::new(2.0, 0.0, 0.0),
            flat,
        ));
        cases.push((
            Vector3::new(-0.5, -0.2, 0.1),
            Vector3::new(2.0, 0.0, 0.0),
            flat,
        ));
        // Through the triangle.
        cases.push((
            Vector3::new(0.2, 0.2, -0.5),
            Vector3::new(0.1, 0.0, 1.0),
            flat,
        ));
        for (p, d, t) in cases {
            let (s, x, y) = closest_segment_triangle(&p, &d, &t);
            assert!((0.0..=1.0).contains(&s));
            assert_relative_eq!(x, p + d * s, epsilon = 1e-12);
            let dist = (y - x).norm();
            // y lies on the triangle: its own closest point.
            assert_relative_eq!(closest_point_triangle(&y, &t), y, epsilon = 1e-9);
            let brute = brute_segment_triangle(&p, &d, &t);
            assert!(dist <= brute + 1e-12, "{dist} > {brute}");
            // Sampling step along the segment bounds the brute force's excess.
            let step = d.norm() / (GRID * 20) as f64;
            assert!(brute - dist <= step, "{brute} vs {dist}");
        }
    }

    /// Segment–box: the closed form is the minimum over a dense sampling of the segment
    /// (each sample's exact point-box distance), within the sampling step, at random
    /// segments around a box, and exact for one parallel to a face (distance = offset).
    #[test]
    fn segment_box_is_the_minimum() {
        let mut rng = Lcg(23);
        let half = Vector3::new(0.2, 0.1, 0.3);
        let point_box = |x: &Vector3<f64>| (x.abs() - half).sup(&Vector3::zeros()).norm();
        for _ in 0..300 {
            let p = rng.vector(0.8);
            let d = rng.vector(0.8);
            let (t, d2) = closest_segment_box(&p, &d, &half);
            assert!((0.0..=1.0).contains(&t));
            let dist = d2.sqrt();
            assert_relative_eq!(dist, point_box(&(p + d * t)), epsilon = 1e-12);
            let samples = (0..=4000).map(|k| point_box(&(p + d * (k as f64 / 4000.0))));
            let brute = samples.fold(f64::INFINITY, f64::min);
            assert!(dist <= brute + 1e-12, "{dist} > {brute}");
            assert!(brute - dist <= d.norm() / 4000.0, "{brute} vs {dist}");
        }
        let (_, d2) = closest_segment_box(
            &Vector3::new(-0.5, 0.15, 0.0),
            &Vector3::new(1.0, 0.0, 0.0),
            &half,
        );
        assert_relative_eq!(d2.sqrt(), 0.05, epsilon = 1e-15);
    }

    /// Segment–cylinder: never farther than a dense sampling of the segment (each
    /// sample's exact point–cylinder distance) and within the sampling step of their
    /// minimum, at random segments around a tilted cylinder (rim, cap, side and corner
    /// regions, some crossing it); the point returned is on the cylinder.
    #[test]
    fn segment_cylinder_is_the_minimum() {
        let mut rng = Lcg(41);
        let cylinder = Cylinder {
            centre: Vector3::new(0.1, -0.2, 0.05),
            axis: Vector3::new(0.3, -0.4, 0.8).normalize(),
            half: 0.15,
            radius: 0.07,
        };
        let dist = |x: &Vector3<f64>| (cylinder.project(x) - x).norm();
        for _ in 0..300 {
            let p = cylinder.centre + rng.vector(0.5);
            let d = rng.vector(0.6);
            let (t, y) = closest_segment_cylinder(&p, &d, &cylinder);
            assert!((0.0..=1.0).contains(&t));
            let x = p + d * t;
            assert_relative_eq!(cylinder.project(&y), y, epsilon = 1e-15);
            let found = (x - y).norm();
            assert_relative_eq!(found, dist(&x), epsilon = 1e-15);
            let samples = (0..=4000).map(|k| dist(&(p + d * (k as f64 / 4000.0))));
            let brute = samples.fold(f64::INFINITY, f64::min);
            assert!(found <= brute + 1e-12, "{found} > {brute}");
            assert!(brute - found <= d.norm() / 4000.0, "{brute} vs {found}");
        }
    }

    /// Cylinder–box: where the closed forms certify a pair, the pair is on both sets,
    /// no farther apart than the nearest of a dense sampling of the cylinder's surface
    /// (each sample's exact point–box distance) and within the sampling's resolution of
    /// it, at random poses beside the box; most poses certify (else the caller's GJK
    /// runs), including face, corner and edge contacts.
    #[test]
    fn cylinder_box_is_the_minimum() {
        let mut rng = Lcg(43);
        let half = Vector3::new(0.15, 0.1, 0.2);
        let point_box = |x: &Vector3<f64>| (x.abs() - half).sup(&Vector3::zeros()).norm();
        let (mut certified, mut tried) = (0, 0);
        let mut kinds = [0; 4];
        while tried < 300 {
            let cylinder = Cylinder {
                centre: rng.vector(0.6),
                axis: rng.vector(1.0).normalize(),
                half: rng.uniform(0.005, 0.12),
                radius: rng.uniform(0.01, 0.08),
            };
            // Apart from the box by more than the cylinder's size.
            let reach = cylinder.half.hypot(cylinder.radius);
            if point_box(&cylinder.centre) <= reach + 0.01 {
                continue;
            }
            tried += 1;
            let toward = (cylinder.centre.zip_map(&half, |x, h| x.clamp(-h, h)) - cylinder.centre)
                .normalize();
            let Some((p, q)) = closest_cylinder_box(&cylinder, &half, &toward) else {
                continue;
            };
            certified += 1;
            assert_relative_eq!(cylinder.project(&p), p, epsilon = 1e-15);
            assert_relative_eq!(q.zip_map(&half, |x, h| x.clamp(-h, h)), q, epsilon = 1e-15);
            let found = (q - p).norm();
            kinds[(0..3).filter(|&k| q[k].abs() >= half[k] - 1e-15).count()] += 1;
            // Samples: the two caps (rings every `step`) and the side (lines every
            // `step` around); points of a surface grid with spacing `step` lie within
            // `step` of every point of it.
            let (u, w) = {
                let u = cylinder.axis.cross(&Vector3::x());
                let u = if u.norm() < 0.1 {
                    cylinder.axis.cross(&Vector3::y())
                } else {
                    u
                };
                let u = u.normalize();
                (u, cylinder.axis.cross(&u))
            };
            let step = 1e-3;
            let turns = (std::f64::consts::TAU * cylinder.radius / step).ceil() as usize;
            let mut brute = f64::INFINITY;
            for i in 0..turns {
                let angle = std::f64::consts::TAU * i as f64 / turns as f64;
                let radial = u * angle.cos() + w * angle.sin();
                let rings = (cylinder.radius / step).ceil() as usize;
                for r in 0..=rings {
                    let rho = cylinder.radius * r as f64 / rings as f64;
                    for sign in [-1.0, 1.0] {
                        let x =
                            cylinder.centre + cylinder.axis * (sign * cylinder.half) + radial * rho;
                        brute = brute.min(point_box(&x));
                    }
                }
                let lines = (2.0 * cylinder.half / step).ceil() as usize;
                for l in 0..=lines {
                    let z = -cylinder.half + 2.0 * cylinder.half * l as f64 / lines as f64;
                    let x = cylinder.centre + cylinder.axis * z + radial * cylinder.radius;
                    brute = brute.min(point_box(&x));
                }
            }
            assert!(found <= brute + 1e-12, "{found} > {brute}");
            assert!(brute - found <= step, "{brute} vs {found}");
        }
        assert!(
            certified >= 250,
            "closed forms certify most poses: {certified} of {tried}"
        );
        // Contacts on a face (1 coordinate on the box's surface), an edge (2), a corner (3).
        assert!(kinds[1] > 0 && kinds[2] > 0 && kinds[3] > 0, "{kinds:?}");
    }

    /// Segment–segment: closed form on crossing perpendicular segments (distance = the
    /// offset between them) and parallel overlapping ones (distance = the gap).
    #[test]
    fn segment_segment_closed_forms() {
        let p1 = Vector3::new(-1.0, 0.0, 0.0);
        let d1 = Vector3::new(2.0, 0.0, 0.0);
        let p2 = Vector3::new(0.3, -1.0, 0.25);
        let d2 = Vector3::new(0.0, 2.0, 0.0);
        let (s, t) = closest_segment_segment(&p1, &d1, &p2, &d2);
        assert_relative_eq!(s, 0.65, epsilon = 1e-12);
        assert_relative_eq!(t, 0.5, epsilon = 1e-12);
        let p3 = Vector3::new(0.5, 0.4, 0.0);
        let (s, t) = closest_segment_segment(&p1, &d1, &p3, &d1);
        let gap = ((p1 + d1 * s) - (p3 + d1 * t)).norm();
        assert_relative_eq!(gap, 0.4, epsilon = 1e-12);
    }
}
