//! The pairwise closed forms of the mesh walk ([`super`]): one link part (a core
//! segment `P Q` of radius `r`, a point when `P = Q`, or a box or hull) against one
//! triangle or one tree node. Lower bounds (a node's oriented box, a triangle's
//! separating-axis projection) that let the walk skip a subtree, and the exact distances:
//! round parts by [`crate::closest`]'s closed forms, a cylinder's side by its axis, the
//! face, cap, corner and edge forms each certified by the plane through the pair they
//! find, and the crate's f64 GJK ([`crate::gjk`]) for what none of them certifies.

use nalgebra::{Matrix3, Vector3};

use super::{CAP_TIE, CoreKind, Hit, MeshTriangle, Node, Query, TINY};
use crate::closest::{self, Triangle};
use crate::gjk::{self, Support};

type V = Vector3<f64>;

/// What [`Prepared::face_probe`] finds on one triangle.
pub(super) enum Probe {
    /// The part's lowest point toward the triangle's plane is over the triangle: the
    /// exact distance.
    Face(Hit),
    /// The foot lies beyond this edge (0: `ab`, 1: `bc`, 2: `ca`).
    Beyond(usize),
    /// The part reaches across the triangle's plane.
    Across,
}

/// Query data derived once per walk.
pub(super) struct Prepared<'a> {
    pub(super) core: Support<'a>,
    pub(super) p: V,
    pub(super) q: V,
    pub(super) d: V,
    pub(super) radius: f64,
    pub(super) kind: CoreKind,
    /// Unit axis (z if the core is a point), centre, half length.
    pub(super) axis: V,
    pub(super) centre: V,
    pub(super) half: f64,
}

impl<'a> Prepared<'a> {
    pub(super) fn new(query: &Query<'a>) -> Prepared<'a> {
        let (p, q) = (query.place.p, query.place.q);
        let d = q - p;
        let len = d.norm();
        let axis = if len > TINY { d / len } else { V::z() };
        let centre = match query.core {
            Support::Box { centre, .. } => centre,
            Support::AlignedBox(_) => V::zeros(),
            Support::Hull {
                rotation,
                translation,
                vertices,
            } => {
                translation + rotation * (vertices.iter().sum::<V>() / vertices.len().max(1) as f64)
            }
            _ => 0.5 * (p + q),
        };
        Prepared {
            core: query.core,
            p,
            q,
            d,
            radius: query.radius,
            kind: query.place.kind,
            axis,
            centre,
            half: 0.5 * len,
        }
    }

    pub(super) fn is_point(&self) -> bool {
        self.kind == CoreKind::Ball
    }

    /// Unit direction from the part's point nearest `x` (its centre for a polytope) to
    /// `x`, or `None` if `x` is inside the part (a cylinder) or on its core.
    pub(super) fn direction_to(&self, x: &V) -> Option<V> {
        let u = match self.kind {
            CoreKind::Cylinder => {
                // Nearest point of the solid cylinder: axial coordinate clamped to the
                // caps, radial distance clamped to the radius.
                let rel = x - self.centre;
                let z = self.axis.dot(&rel);
                let radial = rel - self.axis * z;
                let rho = radial.norm();
                let out_z = z - z.clamp(-self.half, self.half);
                let out_r = (rho - self.radius).max(0.0);
                if out_r <= 0.0 {
                    self.axis * out_z
                } else {
                    radial * (out_r / rho) + self.axis * out_z
                }
            }
            CoreKind::Polytope => x - self.centre,
            _ => x - (self.p + self.d * closest::segment_parameter(&self.p, &self.d, x)),
        };
        let len = u.norm();
        (len > TINY).then(|| u / len)
    }

    /// Support value of the part along unit `u`: max over the part of `u·x`.
    pub(super) fn support(&self, u: &V) -> f64 {
        match self.kind {
            CoreKind::Cylinder => {
                let ua = u.dot(&self.axis);
                u.dot(&self.centre)
                    + self.half * ua.abs()
                    + self.radius * (1.0 - ua * ua).max(0.0).sqrt()
            }
            CoreKind::Polytope => u.dot(&self.core.support(u)),
            _ => u.dot(&self.p).max(u.dot(&self.q)) + self.radius,
        }
    }

    /// Lower bound of the part's distance to anything inside the node's box.
    pub(super) fn node_bound(&self, node: &Node) -> f64 {
        if self.is_point() {
            // Exact distance to the oriented box.
            let local = node.axes * (self.p - node.centre);
            let out = (local.abs() - node.half).sup(&V::zeros());
            return out.norm() - self.radius;
        }
        match self.direction_to(&node.centre) {
            Some(u) => {
                let lowest = u.dot(&node.centre) - (node.axes * u).abs().dot(&node.half);
                lowest - self.support(&u)
            }
            None => f64::NEG_INFINITY,
        }
    }

    /// Lower bound of the part's distance to one triangle (a segment core's).
    pub(super) fn triangle_bound(&self, t: &MeshTriangle) -> f64 {
        match self.direction_to(&t.centre) {
            Some(u) => {
                let lowest = u.dot(&t.tri.a).min(u.dot(&t.tri.b)).min(u.dot(&t.tri.c));
                lowest - self.support(&u)
            }
            None => f64::NEG_INFINITY,
        }
    }

    /// A round part's hit from its core's closest points `s` (core) and `x` (mesh).
    pub(super) fn round_hit(&self, s: &V, x: &V, triangle: u32) -> Hit {
        let v = x - s;
        let len = v.norm();
        // A core on the triangle: no direction (the caller re-solves the penetration).
        let normal = if len > TINY { v / len } else { self.axis };
        Hit {
            dist: len - self.radius,
            on_part: s + normal * self.radius,
            on_mesh: *x,
            normal,
            triangle,
        }
    }

    /// A cylinder whose axis is nearest the triangle at the end `e` (`sign` +1 at `q`,
    /// -1 at `p`): when the triangle lies wholly beyond that cap's plane with its lowest
    /// corner over the disc, that corner's height is the distance (every point of the
    /// triangle is at least that high, and the corner's foot is on the cap); else `None`.
    pub(super) fn cap_face(&self, e: &V, sign: f64, t: &MeshTriangle, index: u32) -> Option<Hit> {
        let out = self.axis * sign;
        let heights = [&t.tri.a, &t.tri.b, &t.tri.c].map(|v| (out.dot(&(v - e)), *v));
        let (h, v) = heights
            .into_iter()
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .expect("three corners");
        let foot = v - out * h;
        (h > 0.0 && (foot - e).norm() <= self.radius).then_some(Hit {
            dist: h,
            on_part: foot,
            on_mesh: v,
            normal: out,
            triangle: index,
        })
    }

    /// A point of the part maximising `u·x` (unit `u`).
    pub(super) fn support_point(&self, u: &V) -> V {
        self.core.support(u) + u * self.gjk_radius()
    }

    /// The part wholly on one side of the triangle's plane with its lowest point toward
    /// the plane over the triangle: that point's height is the distance (every point of
    /// the part is at least that high, the triangle lies in the plane, and the foot is
    /// on the triangle), with the triangle's normal, exactly: [`Probe::Face`]. When the
    /// foot misses the triangle, the edge it lies beyond ([`Probe::Beyond`]: 0 for
    /// `ab`, 1 for `bc`, 2 for `ca`; the way toward the triangle that holds it on a
    /// convex mesh).
    pub(super) fn face_probe(&self, t: &MeshTriangle, index: u32) -> Probe {
        let side = if t.normal.dot(&(self.centre - t.tri.a)) >= 0.0 {
            t.normal
        } else {
            -t.normal
        };
        let p = self.support_point(&-side);
        let h = side.dot(&(p - t.tri.a));
        if h.is_nan() || h <= 0.0 {
            return Probe::Across;
        }
        let foot = p - side * h;
        let w = barycentric(&foot, &t.tri);
        if w.iter().all(|&w| w >= 0.0) {
            return Probe::Face(Hit {
                dist: h,
                on_part: p,
                on_mesh: foot,
                normal: -side,
                triangle: index,
            });
        }
        // The corner of the most negative weight faces the edge the foot lies beyond.
        let k = (0..3)
            .min_by(|&i, &j| w[i].total_cmp(&w[j]))
            .expect("three");
        Probe::Beyond((k + 1) % 3)
    }

    /// [`Self::face_probe`]'s exact hit, if the foot is on the triangle.
    pub(super) fn face_hit(&self, t: &MeshTriangle, index: u32) -> Option<Hit> {
        match self.face_probe(t, index) {
            Probe::Face(hit) => Some(hit),
            _ => None,
        }
    }

    /// The point of the part nearest `x` (a cylinder or a box; `None` for other kinds),
    /// if `x` is outside it.
    pub(super) fn nearest_point(&self, x: &V) -> Option<V> {
        let y = match (self.kind, self.core) {
            (CoreKind::Cylinder, _) => self.cylinder().project(x),
            (
                CoreKind::Polytope,
                Support::Box {
                    centre,
                    rotation,
                    half,
                },
            ) => {
                let local = rotation.tr_mul(&(x - centre));
                centre + rotation * local.zip_map(&half, |v, h| v.clamp(-h, h))
            }
            (CoreKind::Polytope, Support::AlignedBox(half)) => {
                x.zip_map(&half, |v, h| v.clamp(-h, h))
            }
            _ => return None,
        };
        ((x - y).norm_squared() > 0.0).then_some(y)
    }

    /// The part as a [`closest::Cylinder`] (meaningful for a cylinder only).
    pub(super) fn cylinder(&self) -> closest::Cylinder {
        closest::Cylinder {
            centre: self.centre,
            axis: self.axis,
            half: self.half,
            radius: self.radius,
        }
    }

    /// The part's closest points to an edge of the triangle (a cylinder or a box),
    /// trying the edges from `first` (0: `ab`, 1: `bc`, 2: `ca`), accepted when the
    /// plane through the pair certifies them: the triangle's lowest corner along their
    /// join `n` minus the part's support value along `n` (a lower bound of the
    /// distance) is within [`closest::CERTIFIED_GAP`] of their distance; else `None`.
    pub(super) fn edge_hit(&self, t: &MeshTriangle, index: u32, first: usize) -> Option<Hit> {
        let corners = [t.tri.a, t.tri.b, t.tri.c];
        for j in 0..3 {
            let k = (first + j) % 3;
            let (e0, e1) = (corners[k], corners[(k + 1) % 3]);
            let d = e1 - e0;
            let (s, y) = match (self.kind, self.core) {
                (CoreKind::Cylinder, _) => {
                    closest::closest_segment_cylinder(&e0, &d, &self.cylinder())
                }
                (
                    CoreKind::Polytope,
                    Support::Box {
                        centre,
                        rotation,
                        half,
                    },
                ) => {
                    let (s, _) = closest::closest_segment_box(
                        &rotation.tr_mul(&(e0 - centre)),
                        &rotation.tr_mul(&d),
                        &half,
                    );
                    (s, self.nearest_point(&(e0 + d * s))?)
                }
                (CoreKind::Polytope, Support::AlignedBox(half)) => {
                    let (s, _) = closest::closest_segment_box(&e0, &d, &half);
                    (s, self.nearest_point(&(e0 + d * s))?)
                }
                _ => return None,
            };
            let x = e0 + d * s;
            let v = x - y;
            let dist = v.norm();
            if dist.is_nan() || dist <= 0.0 {
                return None;
            }
            let n = v / dist;
            let lowest = corners
                .iter()
                .map(|c| n.dot(c))
                .fold(f64::INFINITY, f64::min);
            if dist - (lowest - self.support(&n)) <= closest::CERTIFIED_GAP {
                return Some(Hit {
                    dist,
                    on_part: y,
                    on_mesh: x,
                    normal: n,
                    triangle: index,
                });
            }
        }
        None
    }

    /// A corner of the triangle whose nearest point on the part has the whole triangle
    /// beyond the plane through the corner normal to their join: that pair is the
    /// closest (the part lies under the plane: it is the corner's projection on a convex
    /// set), so its length is the distance; else `None`.
    pub(super) fn corner_hit(&self, t: &MeshTriangle, index: u32) -> Option<Hit> {
        let corners = [t.tri.a, t.tri.b, t.tri.c];
        for c in &corners {
            let Some(y) = self.nearest_point(c) else {
                continue;
            };
            let v = c - y;
            if corners.iter().all(|x| v.dot(&(x - c)) >= 0.0) {
                let dist = v.norm();
                return Some(Hit {
                    dist,
                    on_part: y,
                    on_mesh: *c,
                    normal: v / dist,
                    triangle: index,
                });
            }
        }
        None
    }

    /// A box part with the triangle wholly beyond one of its faces (the face of largest
    /// clearance) and a lowest corner of the triangle over that face: the corner's
    /// height is the distance (the box lies under the face's plane); else `None`.
    pub(super) fn box_face_hit(&self, t: &MeshTriangle, index: u32) -> Option<Hit> {
        let (centre, rotation, half) = match self.core {
            Support::Box {
                centre,
                rotation,
                half,
            } => (centre, rotation, half),
            Support::AlignedBox(half) => (V::zeros(), Matrix3::identity(), half),
            _ => return None,
        };
        let local = [t.tri.a, t.tri.b, t.tri.c].map(|v| rotation.tr_mul(&(v - centre)));
        let mut face = (0, 1.0, f64::NEG_INFINITY);
        for k in 0..3 {
            for sign in [1.0, -1.0] {
                let clearance = local
                    .iter()
                    .map(|x| sign * x[k] - half[k])
                    .fold(f64::INFINITY, f64::min);
                if clearance > face.2 {
                    face = (k, sign, clearance);
                }
            }
        }
        let (k, sign, h) = face;
        if h.is_nan() || h <= 0.0 {
            return None;
        }
        // The corners at the lowest height (within round-off: a triangle parallel to the
        // face) over the face; their centroid is on the triangle at that height, and
        // over the face too (convex), so a parallel contact reports a point inside the
        // triangle rather than one of its corners.
        let mut sum = V::zeros();
        let mut count = 0.0;
        for x in &local {
            if sign * x[k] - half[k] <= h + CAP_TIE {
                if !(0..3).all(|j| j == k || x[j].abs() <= half[j]) {
                    return None;
                }
                sum += x;
                count += 1.0;
            }
        }
        let x = sum / count;
        let mut foot = x;
        foot[k] = sign * half[k];
        let mut normal = V::zeros();
        normal[k] = sign;
        Some(Hit {
            dist: sign * x[k] - half[k],
            on_part: centre + rotation * foot,
            on_mesh: centre + rotation * x,
            normal: rotation * normal,
            triangle: index,
        })
    }

    /// The core that GJK sees (a cylinder is its own core: no radius to subtract).
    pub(super) fn gjk_radius(&self) -> f64 {
        match self.kind {
            CoreKind::Ball | CoreKind::Capsule => self.radius,
            CoreKind::Cylinder | CoreKind::Polytope => 0.0,
        }
    }

    /// The part's signed distance to triangle `t` by GJK/EPA, or `None` if GJK proves
    /// it is not under `best` \[m\].
    pub(super) fn gjk_hit(
        &self,
        t: &MeshTriangle,
        index: u32,
        best: f64,
        start: Option<V>,
    ) -> Option<Hit> {
        let r = self.gjk_radius();
        let tri = Support::Triangle(t.tri.a, t.tri.b, t.tri.c);
        let start = start.unwrap_or_else(|| self.centre - t.centre);
        let s = gjk::signed_distance_from(&self.core, &tri, best + r, &start)?;
        Some(Hit {
            dist: s.dist - r,
            on_part: s.on_a + s.normal * r,
            on_mesh: s.on_b,
            normal: s.normal,
            triangle: index,
        })
    }
}

/// The edge of `t` nearest its point `x` (0: `ab`, 1: `bc`, 2: `ca`): the one facing
/// the corner of least weight.
fn nearest_edge(x: &V, t: &Triangle) -> usize {
    let w = barycentric(x, t);
    let k = (0..3)
        .min_by(|&i, &j| w[i].total_cmp(&w[j]))
        .expect("three");
    (k + 1) % 3
}

/// Barycentric weights of `x` (a point on the triangle) \[-\].
pub(super) fn barycentric(x: &V, t: &Triangle) -> [f64; 3] {
    let (v0, v1, v2) = (t.b - t.a, t.c - t.a, x - t.a);
    let (d00, d01, d11) = (v0.dot(&v0), v0.dot(&v1), v1.dot(&v1));
    let (d20, d21) = (v2.dot(&v0), v2.dot(&v1));
    let denom = d00 * d11 - d01 * d01;
    let v = (d11 * d20 - d01 * d21) / denom;
    let w = (d00 * d21 - d01 * d20) / denom;
    [1.0 - v - w, v, w]
}

/// The part's exact distance to one triangle if it may be under `best` \[m\] (`None`:
/// it is not).
pub(super) fn exact(prep: &Prepared<'_>, t: &MeshTriangle, index: u32, best: f64) -> Option<Hit> {
    match prep.kind {
        CoreKind::Ball => {
            let x = closest::closest_point_triangle(&prep.p, &t.tri);
            Some(prep.round_hit(&prep.p, &x, index))
        }
        CoreKind::Polytope => prep
            .face_hit(t, index)
            .or_else(|| prep.box_face_hit(t, index))
            .or_else(|| prep.corner_hit(t, index))
            .or_else(|| prep.edge_hit(t, index, 0))
            .or_else(|| prep.gjk_hit(t, index, best, None)),
        CoreKind::Capsule | CoreKind::Cylinder => {
            let (s, on_core, on_mesh) = closest::closest_segment_triangle(&prep.p, &prep.d, &t.tri);
            let round = prep.round_hit(&on_core, &on_mesh, index);
            if prep.kind == CoreKind::Capsule || (s > 0.0 && s < 1.0) {
                // Capsule, or cylinder side (a distance under the touch tolerance is
                // re-solved by the caller as a penetration).
                return Some(round);
            }
            // A cylinder nearest at an end of its axis: the capsule's distance is a
            // lower bound of the cylinder's (the capsule's rounded end reaches past the
            // flat cap).
            if round.dist >= best {
                return None;
            }
            let (end, sign) = if s >= 1.0 {
                (prep.q, 1.0)
            } else {
                (prep.p, -1.0)
            };
            if let Some(hit) = prep
                .cap_face(&end, sign, t, index)
                .or_else(|| prep.face_hit(t, index))
                .or_else(|| prep.corner_hit(t, index))
                .or_else(|| prep.edge_hit(t, index, nearest_edge(&on_mesh, &t.tri)))
            {
                return Some(hit);
            }
            // GJK from the capsule's witness direction (mesh toward part): close already.
            prep.gjk_hit(t, index, best, Some(-round.normal))
        }
    }
}
