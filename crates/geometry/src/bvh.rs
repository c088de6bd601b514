//! The crate's own bounding volume hierarchy over a mesh obstacle's triangles (f64,
//! built once per scene), and the nearest-triangle walk for the round link parts
//! (spheres, capsules, cylinders: a core point or segment plus a radius).
//!
//! Why not parry's BVH: its nodes' children are private, so a walk can only go through
//! `find_best`/`traverse`, which neither re-check a postponed node against the bound
//! found meanwhile nor let a leaf see its triangle's corners without a lookup.
//!
//! Each node keeps an oriented box (the principal axes of its triangles' corners),
//! which hugs a surface patch far closer than an axis-aligned box when the patch is
//! tilted (an axis-aligned box bound on top of it saved nothing: measured). The walk is depth first, nearer child first, every
//! postponed node re-checked against the best distance found since. Its lower bounds
//! for a part (a core segment `P Q` of radius `r`, a point when `P = Q`):
//! - node, ball: the exact distance from the centre to the oriented box, minus `r`;
//! - node, capsule or cylinder: the gap along the unit direction `u` from the part's
//!   point nearest the oriented box's centre to that centre (a separating-axis
//!   projection: min over the oriented box of `u·x` minus the part's support value
//!   along `u`; for a cylinder `u` from its nearest point, not its axis', which
//!   measured 12% fewer instructions per step at 10k triangles);
//! - triangle: the same projection with the triangle's corners and its centroid. It
//!   is tight to second order in the triangle's size (`u` is the distance's gradient
//!   at the centroid), so only the few triangles that can beat the best get an exact
//!   distance.
//!
//! Exact distances: a sphere is its centre plus its radius, a capsule its segment plus
//! its radius ([`crate::closest`], closed forms). A cylinder's distance equals its
//! axis segment's minus the radius whenever the segment's closest point is inside the
//! segment (the capsule's witness then lies on the cylinder's side); when it is an end
//! point the triangle may face the flat cap (closed form if the triangle lies wholly
//! beyond the cap's plane with its lowest corner over the disc) or the rim:
//! alternating projections between the triangle and the solid cylinder, stopped when
//! the pair's distance (an upper bound) and the separating-axis gap along the pair's
//! direction (a lower bound) agree to [`RIM_TOLERANCE`]. parry's f32 GJK is not used
//! for cylinders: it was seen 3e-4 to 5e-4 m off against triangles and boxes.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::closest::{self, Triangle};

/// Triangles per leaf at most.
const LEAF: usize = 4;

/// Depth of the walk's stack: median splits halve the triangle count per level, so no
/// mesh that fits in memory gets near it.
const STACK: usize = 64;

/// Cylinder rims by alternating projections: stop when the certified gap between the
/// upper and lower bounds is below this \[m\] (far under the f32 mesh resolution; the
/// upper bound reported converges faster than the gap, typically to 1e-11 m by then).
const RIM_TOLERANCE: f64 = 1.0e-7;

/// Rounds of alternating projections at most (a rim nearly tangent to a triangle's
/// plane converges slowest; the one seen took 70 rounds to [`RIM_TOLERANCE`], its
/// upper bound already 4e-9 m from the limit after 40).
const RIM_ROUNDS: usize = 100;

/// Candidate-list margin: this many times the last motion per call \[-\], so a list
/// serves several calls.
const MARGIN_STEPS: f64 = 8.0;

/// Smallest candidate-list margin \[m\].
const MIN_MARGIN: f64 = 1.0e-3;

/// Largest candidate-list margin \[m\]: a part moving more than `MAX_MARGIN /
/// MARGIN_STEPS` per call gets plain walks (no list).
const MAX_MARGIN: f64 = 0.02;

/// Below this length \[m\] a direction is not normalised (its bound is skipped).
const TINY: f64 = 1.0e-12;

#[derive(Debug, Clone, Copy)]
struct Node {
    /// Oriented box: centre, rows = its unit axes (principal axes of the corners),
    /// half extents along them.
    centre: Vector3<f64>,
    axes: Matrix3<f64>,
    half: Vector3<f64>,
    /// Leaf: first triangle; internal: the second child (the first is the next node).
    index: u32,
    /// Triangles of a leaf; 0 for an internal node.
    count: u32,
}

/// A mesh triangle with its centroid, in the mesh frame \[m\].
#[derive(Debug, Clone, Copy)]
pub(crate) struct MeshTriangle {
    pub tri: Triangle,
    centre: Vector3<f64>,
}

/// The hierarchy of one mesh obstacle, triangles stored in leaf order.
#[derive(Debug, Clone)]
pub(crate) struct MeshBvh {
    nodes: Vec<Node>,
    triangles: Vec<MeshTriangle>,
    /// Unique per build (clones share it: same triangles), so a [`Track`] filled
    /// against another mesh is never trusted.
    id: u64,
}

/// Source of [`MeshBvh::id`].
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// How a core's distance relates to its part's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CoreKind {
    /// A sphere: centre plus radius (exact).
    Ball,
    /// A capsule: segment plus radius (exact).
    Capsule,
    /// A cylinder: axis segment plus radius, with flat caps at the segment's ends.
    Cylinder,
}

/// A round part placed in the mesh frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Query {
    /// Core segment start \[m\].
    pub p: Vector3<f64>,
    /// Core segment end \[m\] (equal to `p` for a ball).
    pub q: Vector3<f64>,
    /// Radius \[m\].
    pub radius: f64,
    pub kind: CoreKind,
}

/// The nearest triangle found: distances of the part (not of its core), points and
/// normal in the mesh frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Hit {
    /// Signed distance \[m\] (values under the caller's touch tolerance are not depths).
    pub dist: f64,
    pub on_part: Vector3<f64>,
    pub on_mesh: Vector3<f64>,
    /// Unit, from the part toward the mesh.
    pub normal: Vector3<f64>,
    /// Index of the triangle in [`MeshBvh`] order.
    pub triangle: u32,
}

/// Query data derived once per walk.
struct Prepared {
    p: Vector3<f64>,
    q: Vector3<f64>,
    d: Vector3<f64>,
    radius: f64,
    kind: CoreKind,
    /// Unit axis (z if the core is a point), centre, half length.
    axis: Vector3<f64>,
    centre: Vector3<f64>,
    half: f64,
}

impl Prepared {
    fn new(query: &Query) -> Prepared {
        let d = query.q - query.p;
        let len = d.norm();
        let axis = if len > TINY { d / len } else { Vector3::z() };
        Prepared {
            p: query.p,
            q: query.q,
            d,
            radius: query.radius,
            kind: query.kind,
            axis,
            centre: 0.5 * (query.p + query.q),
            half: 0.5 * len,
        }
    }

    fn is_point(&self) -> bool {
        self.kind == CoreKind::Ball
    }

    /// Unit direction from the part's point nearest `x` to `x`, or `None` if `x` is
    /// inside the part (a cylinder) or on its core (a capsule).
    fn direction_to(&self, x: &Vector3<f64>) -> Option<Vector3<f64>> {
        let u = if self.kind == CoreKind::Cylinder {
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
        } else {
            x - (self.p + self.d * closest::segment_parameter(&self.p, &self.d, x))
        };
        let len = u.norm();
        (len > TINY).then(|| u / len)
    }

    /// Support value of the part along unit `u`: max over the part of `u·x`.
    fn support(&self, u: &Vector3<f64>) -> f64 {
        match self.kind {
            CoreKind::Cylinder => {
                let ua = u.dot(&self.axis);
                u.dot(&self.centre)
                    + self.half * ua.abs()
                    + self.radius * (1.0 - ua * ua).max(0.0).sqrt()
            }
            _ => u.dot(&self.p).max(u.dot(&self.q)) + self.radius,
        }
    }

    /// Lower bound of the part's distance to anything inside the node's box.
    fn node_bound(&self, node: &Node) -> f64 {
        if self.is_point() {
            // Exact distance to the oriented box.
            let local = node.axes * (self.p - node.centre);
            let out = (local.abs() - node.half).sup(&Vector3::zeros());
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
    fn triangle_bound(&self, t: &MeshTriangle) -> f64 {
        match self.direction_to(&t.centre) {
            Some(u) => {
                let lowest = u.dot(&t.tri.a).min(u.dot(&t.tri.b)).min(u.dot(&t.tri.c));
                lowest - self.support(&u)
            }
            None => f64::NEG_INFINITY,
        }
    }

    /// A round part's hit from its core's closest points `s` (core) and `x` (mesh).
    fn round_hit(&self, s: &Vector3<f64>, x: &Vector3<f64>, triangle: u32) -> Hit {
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

    /// Nearest point of the solid cylinder to `x` (`x` itself if inside).
    fn closest_on_cylinder(&self, x: &Vector3<f64>) -> Vector3<f64> {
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

    /// Cylinder–triangle distance by alternating projections from the triangle point
    /// `x`: each round projects onto the cylinder, then back onto the triangle. Every
    /// round gives an upper bound (the distance of the current pair) and a lower bound
    /// (the separating-axis gap along the pair's direction); they meet at the answer.
    /// Returns the pair when the bounds agree to [`RIM_TOLERANCE`] or after
    /// [`RIM_ROUNDS`] rounds (the upper bound, a true distance between points of the
    /// two sets), `None` once the lower bound reaches `best`.
    fn alternate(
        &self,
        t: &MeshTriangle,
        mut x: Vector3<f64>,
        index: u32,
        best: f64,
    ) -> Option<Hit> {
        let mut pair = None;
        for _ in 0..RIM_ROUNDS {
            let y = self.closest_on_cylinder(&x);
            let v = x - y;
            let upper = v.norm();
            if upper <= TINY {
                // Touching: the caller re-solves it as a penetration.
                return Some(Hit {
                    dist: 0.0,
                    on_part: y,
                    on_mesh: x,
                    normal: self.axis,
                    triangle: index,
                });
            }
            let u = v / upper;
            let lowest = u.dot(&t.tri.a).min(u.dot(&t.tri.b)).min(u.dot(&t.tri.c));
            let lower = lowest - self.support(&u);
            if lower >= best {
                return None;
            }
            pair = Some(Hit {
                dist: upper,
                on_part: y,
                on_mesh: x,
                normal: u,
                triangle: index,
            });
            if upper - lower <= RIM_TOLERANCE {
                break;
            }
            x = closest::closest_point_triangle(&y, &t.tri);
        }
        pair
    }

    /// A cylinder whose axis is nearest the triangle at the end `e` (`sign` +1 at `q`,
    /// -1 at `p`): the closed form when the triangle lies wholly beyond that cap's plane
    /// with its lowest corner over the disc, else `None`.
    fn cap_face(&self, e: &Vector3<f64>, sign: f64, t: &MeshTriangle, index: u32) -> Option<Hit> {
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
}

impl MeshBvh {
    /// The hierarchy of `triangles` (vertex indices into `vertices`, all in range:
    /// the mesh was cleaned) by median splits along the longest axis of the centroids.
    pub(crate) fn new(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> MeshBvh {
        let tris: Vec<MeshTriangle> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                MeshTriangle {
                    tri: Triangle { a, b, c },
                    centre: (a + b + c) / 3.0,
                }
            })
            .collect();
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * tris.len() / LEAF + 2);
        let depth = build(&mut nodes, &tris, &mut order, 0);
        assert!(depth < STACK, "median splits keep the depth logarithmic");
        let triangles = order.iter().map(|&i| tris[i as usize]).collect();
        let id = NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        MeshBvh {
            nodes,
            triangles,
            id,
        }
    }

    /// The triangle nearest the part of `query` if nearer than `bound` \[m\] (closed
    /// forms for balls, capsules and cylinder sides and caps, alternating projections
    /// for cylinder rims), using and updating what `track` kept from the previous call
    /// for the same part (see [`Track`]; the answer does not depend on it).
    pub(crate) fn nearest(&self, query: &Query, bound: f64, track: &mut Track) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let prep = Prepared::new(query);
        let step = track.last.map(|last| motion(&last, query));
        track.last = Some(*query);
        if let Some(cache) = track.cache.as_ref().filter(|c| c.mesh == self.id) {
            let moved = motion(&cache.query, query);
            if moved < cache.margin {
                // Every triangle off the list was at least `d0 + margin` away when the
                // list was made, so it is at least `floor` away now.
                let floor = cache.d0 + cache.margin - moved;
                let mut best = bound;
                let mut hit = None;
                // Sorted by their bound then: the rest can only be farther.
                for &(i, lower) in &track.candidates {
                    if lower - moved >= best {
                        break;
                    }
                    self.consider(&prep, i, &mut best, &mut hit, false);
                }
                if best <= floor {
                    if let Some(h) = hit {
                        track.seed = h.triangle;
                    }
                    return hit;
                }
            }
        }
        track.cache = None;
        let seed = Some(track.seed).filter(|&s| (s as usize) < self.triangles.len());
        let hit = match step {
            Some(step) if step <= MAX_MARGIN / MARGIN_STEPS => {
                let margin = (MARGIN_STEPS * step).max(MIN_MARGIN);
                track.candidates.clear();
                let mut list = List {
                    margin,
                    items: &mut track.candidates,
                    overflow: false,
                };
                let own = self.walk(&prep, f64::INFINITY, seed, Some(&mut list));
                let overflow = list.overflow;
                let d0 = own.map_or(f64::INFINITY, |h| h.dist);
                track.candidates.retain(|&(_, lb)| lb < d0 + margin);
                track
                    .candidates
                    .sort_unstable_by(|a, b| a.1.total_cmp(&b.1));
                if d0.is_finite() && !overflow {
                    track.cache = Some(Cache {
                        mesh: self.id,
                        query: *query,
                        d0,
                        margin,
                    });
                }
                own.filter(|h| h.dist < bound)
            }
            _ => self.walk(&prep, bound, seed, None),
        };
        if let Some(h) = hit {
            track.seed = h.triangle;
        }
        hit
    }

    /// Exact distance of triangle `i` if its lower bound is under `best` (or `exact_only`):
    /// updates `best` and `hit` when nearer. Returns the lower bound used (the exact
    /// distance for a ball).
    fn consider(
        &self,
        prep: &Prepared,
        i: u32,
        best: &mut f64,
        hit: &mut Option<Hit>,
        exact_only: bool,
    ) -> f64 {
        let t = &self.triangles[i as usize];
        let lower = if exact_only || prep.is_point() {
            f64::NEG_INFINITY
        } else {
            prep.triangle_bound(t)
        };
        if lower >= *best {
            return lower;
        }
        match exact(prep, t, i, *best) {
            Some(h) => {
                if h.dist < *best {
                    *best = h.dist;
                    *hit = Some(h);
                }
                if lower.is_finite() { lower } else { h.dist }
            }
            None => lower,
        }
    }

    /// The depth-first walk: the nearest triangle under `bound`, trying `seed` first.
    /// With `collect = (margin, list)`, nodes are pruned only `margin` \[m\] beyond the
    /// best so far and every triangle reached whose lower bound is under that goes
    /// into the list with its bound (a superset of those within `margin` of the
    /// answer).
    fn walk(
        &self,
        prep: &Prepared,
        bound: f64,
        seed: Option<u32>,
        mut collect: Option<&mut List<'_>>,
    ) -> Option<Hit> {
        let margin = collect.as_ref().map_or(0.0, |c| c.margin);
        let mut best = bound;
        let mut hit: Option<Hit> = None;
        let mut visit = |i: u32, best: &mut f64, hit: &mut Option<Hit>, exact_only: bool| {
            let lower = self.consider(prep, i, best, hit, exact_only);
            if let Some(list) = collect.as_mut()
                && lower < *best + margin
            {
                list.push(i, lower);
            }
        };
        if let Some(s) = seed {
            visit(s, &mut best, &mut hit, true);
        }
        if prep.node_bound(&self.nodes[0]) >= best + margin {
            return hit;
        }
        let mut stack = [(0u32, 0.0f64); STACK];
        let mut len = 0;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            let mut next = None;
            if n.count > 0 {
                for i in n.index..n.index + n.count {
                    if Some(i) != seed {
                        visit(i, &mut best, &mut hit, false);
                    }
                }
            } else {
                let cut = best + margin;
                let (left, right) = (node + 1, n.index as usize);
                let bl = prep.node_bound(&self.nodes[left]);
                let br = prep.node_bound(&self.nodes[right]);
                let ((near, bn), (far, bf)) = if bl <= br {
                    ((left, bl), (right, br))
                } else {
                    ((right, br), (left, bl))
                };
                if bn < cut {
                    if bf < cut {
                        stack[len] = (far as u32, bf);
                        len += 1;
                    }
                    next = Some(near);
                }
            }
            if next.is_none() {
                while len > 0 {
                    len -= 1;
                    let (id, b) = stack[len];
                    if b < best + margin {
                        next = Some(id as usize);
                        break;
                    }
                }
            }
            match next {
                Some(id) => node = id,
                None => return hit,
            }
        }
    }
}

/// Bound on how far any point of the part moved between two placements \[m\] (a
/// Hausdorff distance bound): the core's end points' motion, plus for a cylinder the
/// rim's turn with its axis (a ball and a capsule are their core's Minkowski sum with
/// a fixed ball).
fn motion(a: &Query, b: &Query) -> f64 {
    let ends = (a.p - b.p).norm().max((a.q - b.q).norm());
    if a.kind != b.kind || a.radius != b.radius {
        return f64::INFINITY;
    }
    match a.kind {
        CoreKind::Cylinder => {
            let axis = |q: &Query| (q.q - q.p).try_normalize(TINY).unwrap_or_else(Vector3::z);
            ends + a.radius * (axis(a) - axis(b)).norm()
        }
        _ => ends,
    }
}

/// What a mesh walk keeps for the same part's next call (one per part and mesh
/// obstacle, in [`crate::Distances`]): the last nearest triangle (tried first), the
/// last placement (to measure the motion per call), and, when the part moved little
/// per call, a candidate list: every triangle within a margin of the distance at the
/// time. While the part has since moved (Hausdorff bound) less than the margin, the
/// nearest triangle is among the list's if the list's best is under the distance then
/// plus the margin minus the motion: then only the list is searched, else the full
/// walk runs again. Temporal coherence in a control loop; correct for any motion.
/// Placements are in the mesh's frame, so the motion includes the obstacle's.
///
/// The list's storage is allocated once ([`Track::new`]) and never grows: a walk that
/// would need a longer list keeps no list (the next call walks again).
#[derive(Debug, Clone)]
pub(crate) struct Track {
    seed: u32,
    last: Option<Query>,
    cache: Option<Cache>,
    /// The candidate list of `cache`: (triangle, lower bound then), sorted by bound.
    candidates: Vec<(u32, f64)>,
}

/// Longest candidate list kept \[-\] (16 bytes each, so 16 KiB per part and mesh
/// obstacle): at 10k triangles the lists of the bench trajectory hold a few dozen.
pub(crate) const LIST_CAPACITY: usize = 1024;

impl Track {
    /// Nothing kept yet; room for a list of `capacity` triangles (0: never a list).
    pub(crate) fn new(capacity: usize) -> Track {
        Track {
            seed: u32::MAX,
            last: None,
            cache: None,
            candidates: Vec::with_capacity(capacity),
        }
    }
}

/// A candidate list being filled, bounded by its preallocated capacity.
struct List<'a> {
    margin: f64,
    items: &'a mut Vec<(u32, f64)>,
    /// Set when a triangle did not fit: the list is incomplete, so it is not kept.
    overflow: bool,
}

impl List<'_> {
    fn push(&mut self, triangle: u32, lower: f64) {
        if self.items.len() < self.items.capacity() {
            self.items.push((triangle, lower));
        } else {
            self.overflow = true;
        }
    }
}

/// A candidate list's validity: made at placement `query` (where the part's distance was
/// `d0`), holding the triangles whose lower bounds were under `d0 + margin`. A triangle's
/// distance now is at least its bound minus the motion since.
#[derive(Debug, Clone)]
struct Cache {
    /// [`MeshBvh::id`] of the mesh the list indexes.
    mesh: u64,
    query: Query,
    d0: f64,
    margin: f64,
}

/// The part's exact distance to one triangle if it may be under `best` \[m\] (`None`:
/// it is not).
fn exact(prep: &Prepared, t: &MeshTriangle, index: u32, best: f64) -> Option<Hit> {
    if prep.is_point() {
        let x = closest::closest_point_triangle(&prep.p, &t.tri);
        return Some(prep.round_hit(&prep.p, &x, index));
    }
    let (s, on_core, on_mesh) = closest::closest_segment_triangle(&prep.p, &prep.d, &t.tri);
    let round = prep.round_hit(&on_core, &on_mesh, index);
    if prep.kind == CoreKind::Capsule || (s > 0.0 && s < 1.0) {
        // Capsule, or cylinder side (a distance under the touch tolerance is re-solved
        // by the caller as a penetration).
        return Some(round);
    }
    // A cylinder nearest at an end of its axis: the capsule's distance is a lower
    // bound of the cylinder's (the capsule's rounded end reaches past the flat cap,
    // so it may overlap a triangle the cylinder does not).
    if round.dist >= best {
        return None;
    }
    let (end, sign) = if s >= 1.0 {
        (prep.q, 1.0)
    } else {
        (prep.p, -1.0)
    };
    if let Some(hit) = prep.cap_face(&end, sign, t, index) {
        return Some(hit);
    }
    prep.alternate(t, on_mesh, index, best)
}

/// Builds the subtree of `order` (indices into `tris`) at `nodes.len()`; returns its
/// depth.
fn build(nodes: &mut Vec<Node>, tris: &[MeshTriangle], order: &mut [u32], first: u32) -> usize {
    let id = nodes.len();
    let mut cmin = Vector3::repeat(f64::INFINITY);
    let mut cmax = Vector3::repeat(f64::NEG_INFINITY);
    for &i in order.iter() {
        let t = &tris[i as usize];
        cmin = cmin.inf(&t.centre);
        cmax = cmax.sup(&t.centre);
    }
    let count = order.len() as u32;
    let corners = || {
        order.iter().flat_map(|&i| {
            let t = &tris[i as usize].tri;
            [t.a, t.b, t.c]
        })
    };
    let mean = corners().sum::<Vector3<f64>>() / (3.0 * order.len() as f64);
    let covariance: Matrix3<f64> = corners().map(|v| (v - mean) * (v - mean).transpose()).sum();
    let axes = SymmetricEigen::new(covariance).eigenvectors.transpose();
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for v in corners() {
        let local = axes * (v - mean);
        lo = lo.inf(&local);
        hi = hi.sup(&local);
    }
    nodes.push(Node {
        centre: mean + axes.transpose() * (0.5 * (lo + hi)),
        axes,
        half: 0.5 * (hi - lo),
        index: first,
        count,
    });
    if order.len() <= LEAF {
        return 1;
    }
    let axis = (cmax - cmin).imax();
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&i, &j| {
        tris[i as usize].centre[axis].total_cmp(&tris[j as usize].centre[axis])
    });
    let (left, right) = order.split_at_mut(mid);
    let dl = build(nodes, tris, left, first);
    let right_id = nodes.len() as u32;
    let dr = build(nodes, tris, right, first + mid as u32);
    nodes[id].index = right_id;
    nodes[id].count = 0;
    1 + dl.max(dr)
}
