//! The crate's own bounding volume hierarchy over a mesh obstacle's triangles (f64,
//! built once per scene), the nearest-triangle walk for every link part kind, and the
//! certified search from a guess on solids.
//!
//! Why not parry's BVH: its nodes' children are private, so a walk can only go through
//! `find_best`/`traverse`, which neither re-check a postponed node against the bound
//! found meanwhile nor let a leaf see its triangle's corners without a lookup.
//!
//! Each node keeps an oriented box (the principal axes of its triangles' corners),
//! which hugs a surface patch far closer than an axis-aligned box when the patch is
//! tilted (an axis-aligned box bound on top of it saved nothing: measured). The walk is
//! depth first, nearer child first, every postponed node re-checked against the best
//! distance found since. Its lower bounds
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
//! segment (the capsule's witness then lies on the cylinder's side). When it is an end
//! point (cap or rim nearest), and for boxes, closed forms each certified by the plane
//! through the pair they find (the part on one side, the triangle on the other):
//! - face: the part's lowest point toward the triangle's plane over the triangle;
//! - cap (cylinders) or box face: the triangle's lowest corner over it;
//! - corner: a corner of the triangle and its projection on the part;
//! - edge: an edge and the part (segment–box closed form, segment–cylinder by
//!   regula falsi on the convex squared distance), kept when the plane's lower bound
//!   is within `CERTIFIED_GAP` (1e-13 m) of the pair's distance.
//!
//! What none of these certifies (hulls; a part touching the triangle's plane) goes to
//! the crate's f64 GJK ([`crate::gjk`]) between the part and the triangle, stopped
//! early once its lower bound reaches the best distance found.
//!
//! Solids (closed convex meshes) are searched from a guess, the last call's nearest
//! triangle and normal ([`MeshBvh::nearest_on_solid`]): a descent from triangle to
//! triangle toward the one under the part's lowest point, then a certificate from the
//! plane of the best pair: any triangle with every corner above that plane is no
//! nearer, and the few with a corner under it (a vertex cap, [`crate::solid`]) get the
//! exact distance. The answer is the walk's (below), found without it.
//!
//! Penetration (a part within [`crate::TOUCH`] of the surface): for a surface (open
//! or non-convex mesh), the deepest of the per-triangle signed distances (EPA against
//! each triangle the part reaches, [`MeshBvh::deepest`]); for a closed convex mesh (a
//! solid) the caller runs EPA against the solid. Whether a part is inside a solid is
//! read from the angle-weighted pseudo-normal at the nearest surface point
//! (Bærentzen and Aanæs, *Signed distance computation using the angle weighted
//! pseudonormal*, 2005: exact for a closed, consistently oriented surface).

use std::collections::HashMap;

use nalgebra::{Matrix3, SymmetricEigen, UnitQuaternion, Vector3};

use crate::closest::Triangle;
use crate::gjk::Support;
use crate::solid::Solid;

mod pair;

use pair::{Prepared, Probe, barycentric, exact};

type V = Vector3<f64>;

/// Triangles per leaf at most.
const LEAF: usize = 4;

/// Depth of the walk's stack: median splits halve the triangle count per level, so no
/// mesh that fits in memory gets near it.
const STACK: usize = 64;

/// Candidate-list margin: this many times the last motion per call \[-\], so a list
/// serves several calls.
const MARGIN_STEPS: f64 = 8.0;

/// Smallest candidate-list margin \[m\].
const MIN_MARGIN: f64 = 1.0e-3;

/// Largest candidate-list margin \[m\]: a part moving more than `MAX_MARGIN /
/// MARGIN_STEPS` per call gets plain walks (no list).
const MAX_MARGIN: f64 = 0.02;

/// Steps at most of the descent toward a face contact in `MeshBvh::nearest_on_solid`
/// (from the last nearest triangle, a step per triangle crossed).
const DESCENT: usize = 8;

/// Rounds at most of `MeshBvh::nearest_on_solid`: a guess whose plane has a vertex
/// more than [`DEEP`] under it is replaced by a triangle around that vertex.
const ROUNDS: usize = 3;

/// How far under the certificate's plane the lowest vertex must be for
/// `MeshBvh::nearest_on_solid` to start again from it rather than search the cap \[m\]:
/// caps of exact contacts are empty or tied (within [`CAP_TIE`]).
const DEEP: f64 = 1.0e-9;

/// Ties of the certified search on a solid (`MeshBvh::nearest_on_solid`) \[m\]: a
/// triangle whose corners all lie less than this under the certificate's plane (or
/// above it) is left out, so the answer is the walk's to within this plus round-off
/// (the heights' f64 round-off is ~1e-16 m at metre scale). Leaving out triangles that
/// merely touch the plane, as the neighbours of a face contact do, keeps the search
/// from opening every tied triangle.
pub(crate) const CAP_TIE: f64 = 5.0e-16;

/// Below this length \[m\] a direction is not normalised (its bound is skipped).
const TINY: f64 = 1.0e-12;

/// A barycentric weight under this \[-\] puts a surface point on the triangle's edge or
/// corner (which pseudo-normal decides inside from outside).
const FEATURE: f64 = 1.0e-9;

#[derive(Debug, Clone, Copy)]
struct Node {
    /// Oriented box: centre, rows = its unit axes (principal axes of the corners),
    /// half extents along them.
    centre: V,
    axes: Matrix3<f64>,
    half: V,
    /// Leaf: first triangle; internal: the second child (the first is the next node).
    index: u32,
    /// Triangles of a leaf; 0 for an internal node.
    count: u32,
}

/// A mesh triangle with its centroid, in the mesh frame \[m\].
#[derive(Debug, Clone, Copy)]
pub(crate) struct MeshTriangle {
    pub tri: Triangle,
    centre: V,
    /// Unit normal, `(b - a) x (c - a)` normalised.
    normal: V,
}

/// The outward pseudo-normals of a closed mesh's triangle: its face, its edges (ab, bc,
/// ca: the sum of the two faces' normals) and its corners (angle-weighted sums).
#[derive(Debug, Clone, Copy)]
struct PseudoNormals {
    face: V,
    edges: [V; 3],
    corners: [V; 3],
}

/// The hierarchy of one mesh obstacle, triangles stored in leaf order.
#[derive(Debug, Clone)]
pub(crate) struct MeshBvh {
    nodes: Vec<Node>,
    triangles: Vec<MeshTriangle>,
    /// For a closed, outward-oriented mesh: per triangle (leaf order), for inside tests.
    normals: Option<Vec<PseudoNormals>>,
    /// For a closed convex mesh: its vertex graph, for certified searches from a guess.
    solid: Option<Box<Solid>>,
    /// Unique per build (clones share it: same triangles), so a [`Track`] filled
    /// against another mesh is never trusted.
    id: u64,
}

/// Source of [`MeshBvh::id`].
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// How a part's core relates to the part, for the walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CoreKind {
    /// A sphere: centre plus radius (closed form).
    Ball,
    /// A capsule: segment plus radius (closed form).
    Capsule,
    /// A cylinder: axis segment plus radius on its side (closed form), GJK at its ends.
    Cylinder,
    /// A box or hull: GJK.
    Polytope,
}

/// Where a part is, in the mesh frame, as far as its motion between calls goes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Placement {
    /// Core segment ends \[m\] (a ball's centre twice; a polytope's frame origin twice).
    pub p: V,
    pub q: V,
    /// The part frame's orientation.
    pub rotation: UnitQuaternion<f64>,
    /// Radius of a round part, largest distance from the frame origin for a polytope
    /// \[m\].
    pub radius: f64,
    pub kind: CoreKind,
}

/// A part placed in the mesh frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Query<'a> {
    /// Its core (a cylinder is its own core, radius 0; a polytope too).
    pub core: Support<'a>,
    /// Rounding radius \[m\] (sphere, capsule; the cylinder's for its side closed form).
    pub radius: f64,
    pub place: Placement,
}

/// The nearest triangle found: distances of the part (not of its core), points and
/// normal in the mesh frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Hit {
    /// Signed distance \[m\] (values under the caller's touch tolerance are not depths).
    pub dist: f64,
    pub on_part: V,
    pub on_mesh: V,
    /// Unit, from the part toward the mesh.
    pub normal: V,
    /// Index of the triangle in [`MeshBvh`] order.
    pub triangle: u32,
}

impl MeshBvh {
    /// The hierarchy of `triangles` (vertex indices into `vertices`, all in range:
    /// the mesh was cleaned) by median splits along the longest axis of the centroids;
    /// with `solid`, the pseudo-normals for inside tests and the vertex graph for
    /// certified searches (the triangles must then form a closed convex surface turned
    /// outward, see `mesh::topology`).
    pub(crate) fn new(vertices: &[V], triangles: &[[u32; 3]], solid: bool) -> MeshBvh {
        let tris: Vec<MeshTriangle> = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                MeshTriangle {
                    tri: Triangle { a, b, c },
                    centre: (a + b + c) / 3.0,
                    // Cleaned meshes hold no degenerate triangles.
                    normal: (b - a).cross(&(c - a)).normalize(),
                }
            })
            .collect();
        let mut order: Vec<u32> = (0..tris.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * tris.len() / LEAF + 2);
        if !tris.is_empty() {
            let depth = build(&mut nodes, &tris, &mut order, 0);
            assert!(depth < STACK, "median splits keep the depth logarithmic");
        }
        let normals = solid.then(|| {
            let all = pseudo_normals(vertices, triangles);
            order.iter().map(|&i| all[i as usize]).collect()
        });
        let solid = solid.then(|| Box::new(Solid::new(vertices, triangles, &order)));
        let triangles = order.iter().map(|&i| tris[i as usize]).collect();
        let id = NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        MeshBvh {
            nodes,
            triangles,
            normals,
            solid,
            id,
        }
    }

    /// Whether the part of `hit` lies outside the closed surface (its nearest point's
    /// pseudo-normal faces it); `None` for a mesh without pseudo-normals.
    pub(crate) fn outside(&self, hit: &Hit) -> Option<bool> {
        let normals = self.normals.as_ref()?;
        let n = &normals[hit.triangle as usize];
        let t = &self.triangles[hit.triangle as usize].tri;
        let w = barycentric(&hit.on_mesh, t);
        let small = w.map(|x| x < FEATURE);
        let pseudo = match small {
            [false, false, false] => n.face,
            [false, false, true] => n.edges[0],
            [true, false, false] => n.edges[1],
            [false, true, false] => n.edges[2],
            [false, true, true] => n.corners[0],
            [true, false, true] => n.corners[1],
            [true, true, false] => n.corners[2],
            [true, true, true] => n.face,
        };
        // `normal` points from the part to the mesh: outside when it opposes the
        // surface's outward pseudo-normal.
        Some(hit.normal.dot(&pseudo) < 0.0)
    }

    /// The triangle nearest the part of `query` if nearer than `bound` \[m\] (closed
    /// forms for balls, capsules and cylinder sides, GJK otherwise), using and updating
    /// what `track` kept from the previous call for the same part (see [`Track`]; the
    /// answer does not depend on it).
    pub(crate) fn nearest(&self, query: &Query<'_>, bound: f64, track: &mut Track) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let prep = Prepared::new(query);
        let step = track.last.map(|last| motion(&last, &query.place));
        track.last = Some(query.place);
        if let Some(cache) = track.cache.as_ref().filter(|c| c.mesh == self.id) {
            let moved = motion(&cache.place, &query.place);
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
                        track.normal = Some((h.normal, u32::MAX));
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
                        place: query.place,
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
            track.normal = Some((h.normal, u32::MAX));
        }
        hit
    }

    /// The triangle nearest the part of `query` on a solid (a closed convex mesh), if
    /// nearer than `bound` \[m\], certified from a guess instead of a walk: the triangle
    /// that was nearest at the previous call and the normal then (kept in `track`).
    /// From the guess, a descent crosses to the neighbouring triangle the part's lowest
    /// point toward the triangle's plane lies beyond ([`Prepared::face_probe`]) until
    /// one holds it (a face contact, exact with the face's normal) or the way goes back
    /// (an edge or corner contact: that triangle's exact distance then).
    ///
    /// With `n` the best triangle's normal (or the last one), `d` its distance (or
    /// `bound`), and `h(n)` the part's support value along `n`, a triangle whose
    /// corners all have `n·c >= d + h(n)` is at least `d` from the part (its nearest
    /// point is at least that high along `n`, the part's at most `h(n)`). The triangles
    /// with a corner under that plane (the cap, [`Solid::cap`]) get the walk's exact
    /// distance (`consider`): the answer is the walk's, whatever the guess (to within
    /// [`CAP_TIE`]). The lowest vertex along `n` minus `h(n)` is a
    /// separating distance: when positive, the part is outside the solid.
    ///
    /// A lowest vertex more than [`DEEP`] under the plane means a poor guess: the search
    /// starts again from a triangle around that vertex (at most [`ROUNDS`] times).
    ///
    /// Returns `Some((hit, separation))` when certified (`hit` is `None` when no
    /// triangle is nearer than `bound`), `None` when the caller must walk: no guess
    /// yet, the part not certified outside (crossing, inside, or a poor guess), a cap
    /// too large, or a hit within [`crate::TOUCH`] of the surface (the caller
    /// re-solves it as a penetration).
    pub(crate) fn nearest_on_solid(
        &self,
        query: &Query<'_>,
        bound: f64,
        track: &mut Track,
    ) -> Option<(Option<Hit>, f64)> {
        let solid = self.solid.as_ref()?;
        let (last_normal, last_low) = track.normal?;
        if (track.seed as usize) >= self.triangles.len() {
            return None;
        }
        let prep = Prepared::new(query);
        track.last = Some(query.place);
        let mut best = bound;
        let mut hit: Option<Hit> = None;
        let mut seed = track.seed;
        let mut n = last_normal;
        let mut start = if (last_low as usize) < solid.vertex_count() {
            last_low
        } else {
            solid.corners(seed)[0]
        };
        for round in 0..ROUNDS {
            // From the guess toward the triangle under the part's lowest point (a face
            // contact, exact with the face's normal); stop at an edge or corner contact
            // (the foot goes back and forth) or a part across a plane.
            let mut path = [u32::MAX; DESCENT];
            let mut face = None;
            for step in 0..DESCENT {
                path[step] = seed;
                match prep.face_probe(&self.triangles[seed as usize], seed) {
                    Probe::Face(h) => {
                        face = Some(h);
                        break;
                    }
                    Probe::Beyond(k) => {
                        let next = solid.across(seed, k);
                        if path.contains(&next) {
                            break;
                        }
                        seed = next;
                    }
                    Probe::Across => break,
                }
            }
            match face {
                Some(h) if h.dist < best => {
                    best = h.dist;
                    hit = Some(h);
                }
                Some(_) => {}
                None => {
                    self.consider(&prep, seed, &mut best, &mut hit, false);
                }
            }
            if let Some(h) = hit {
                n = h.normal;
                start = solid.corners(h.triangle)[0];
            }
            let (low, height) = solid.lowest(&n, start)?;
            let support = prep.support(&n);
            let separation = height - support;
            if separation.is_nan() || separation <= 0.0 || !best.is_finite() {
                return None;
            }
            let threshold = best + support - CAP_TIE;
            if height < threshold {
                if height < threshold - DEEP && round + 1 < ROUNDS {
                    // The guess is poor: a vertex lies well under its plane. Start
                    // again from a triangle around that vertex.
                    seed = solid.fan_triangle(low);
                    start = low;
                    continue;
                }
                let seen = seed;
                let complete = solid.cap(&n, threshold, low, |t| {
                    if t != seen {
                        self.consider(&prep, t, &mut best, &mut hit, false);
                    }
                });
                if !complete {
                    return None;
                }
            }
            if hit.is_some_and(|h| h.dist <= crate::TOUCH) {
                return None;
            }
            if let Some(h) = hit {
                track.seed = h.triangle;
            }
            track.normal = Some((hit.map_or(n, |h| h.normal), low));
            return Some((hit, separation));
        }
        unreachable!("the last round certifies or gives up")
    }

    /// The deepest per-triangle signed distance among the triangles within `touch` \[m\]
    /// of the part (EPA on each triangle it overlaps): a part crossing a surface.
    pub(crate) fn deepest(&self, query: &Query<'_>, touch: f64) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let prep = Prepared::new(query);
        let mut best: Option<Hit> = None;
        let mut stack = [0u32; STACK];
        let mut len = 1;
        while len > 0 {
            len -= 1;
            let n = &self.nodes[stack[len] as usize];
            if prep.node_bound(n) > touch {
                continue;
            }
            if n.count > 0 {
                for i in n.index..n.index + n.count {
                    let t = &self.triangles[i as usize];
                    if !prep.is_point() && prep.triangle_bound(t) > touch {
                        continue;
                    }
                    if let Some(h) = prep.gjk_hit(t, i, touch, None)
                        && best.is_none_or(|b| h.dist < b.dist)
                    {
                        best = Some(h);
                    }
                }
            } else {
                let id = stack[len] as usize;
                stack[len] = (id + 1) as u32;
                stack[len + 1] = n.index;
                len += 2;
            }
        }
        best
    }

    /// Exact distance of triangle `i` if its lower bound is under `best` (or `exact_only`):
    /// updates `best` and `hit` when nearer. Returns the lower bound used (the exact
    /// distance for a ball).
    fn consider(
        &self,
        prep: &Prepared<'_>,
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
    /// With `collect`, nodes are pruned only `margin` \[m\] beyond the best so far and
    /// every triangle reached whose lower bound is under that goes into the list with
    /// its bound (a superset of those within `margin` of the answer).
    fn walk(
        &self,
        prep: &Prepared<'_>,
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

/// Pseudo-normals of every triangle of a closed, outward mesh (input order).
fn pseudo_normals(vertices: &[V], triangles: &[[u32; 3]]) -> Vec<PseudoNormals> {
    let face: Vec<V> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| vertices[i as usize]);
            (b - a).cross(&(c - a)).normalize()
        })
        .collect();
    let mut corner = vec![V::zeros(); vertices.len()];
    let mut by_edge: HashMap<(u32, u32), usize> = HashMap::with_capacity(3 * triangles.len());
    for (f, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (i, j, l) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let (a, b, c) = (
                vertices[i as usize],
                vertices[j as usize],
                vertices[l as usize],
            );
            let angle = (b - a).angle(&(c - a));
            corner[i as usize] += face[f] * angle;
            by_edge.insert((i, j), f);
        }
    }
    triangles
        .iter()
        .enumerate()
        .map(|(f, t)| {
            let edge = |k: usize| {
                let other = by_edge
                    .get(&(t[(k + 1) % 3], t[k]))
                    .map_or(face[f], |&g| face[g]);
                face[f] + other
            };
            PseudoNormals {
                face: face[f],
                edges: [edge(0), edge(1), edge(2)],
                corners: t.map(|i| corner[i as usize]),
            }
        })
        .collect()
}

/// Bound on how far any point of the part moved between two placements \[m\] (a
/// Hausdorff distance bound): the core's end points' motion, plus for a cylinder the
/// rim's turn with its axis (a ball and a capsule are their core's Minkowski sum with
/// a fixed ball); for a polytope, its frame's translation plus its turn times its
/// reach (`|R1 x - R2 x| <= 2 sin(angle / 2) |x|`).
fn motion(a: &Placement, b: &Placement) -> f64 {
    if a.kind != b.kind || a.radius != b.radius {
        return f64::INFINITY;
    }
    let ends = (a.p - b.p).norm().max((a.q - b.q).norm());
    match a.kind {
        CoreKind::Cylinder => {
            let axis = |q: &Placement| (q.q - q.p).try_normalize(TINY).unwrap_or_else(V::z);
            ends + a.radius * (axis(a) - axis(b)).norm()
        }
        CoreKind::Polytope => {
            let angle = a.rotation.angle_to(&b.rotation);
            ends + 2.0 * (0.5 * angle).sin() * a.radius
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
/// For a solid (closed convex mesh) it also keeps which side of the surface the part
/// was on, with a certified lower bound of its distance to the surface then: while the
/// part has moved less than that, it cannot have crossed.
///
/// The list's storage is allocated once ([`Track::new`]) and never grows: a walk that
/// would need a longer list keeps no list (the next call walks again).
#[derive(Debug, Clone)]
pub(crate) struct Track {
    seed: u32,
    /// The last normal from the part toward the mesh (mesh frame) and the lowest vertex
    /// of a solid along it: where the next certified search starts.
    normal: Option<(V, u32)>,
    last: Option<Placement>,
    cache: Option<Cache>,
    /// The candidate list of `cache`: (triangle, lower bound then), sorted by bound.
    candidates: Vec<(u32, f64)>,
    /// Solid meshes: (placement, lower bound of |signed distance| then, inside).
    pub(crate) side: Option<(Placement, f64, bool)>,
}

/// Longest candidate list kept \[-\] (16 bytes each, so 16 KiB per part and mesh
/// obstacle): at 10k triangles the lists of the bench trajectory hold a few dozen.
pub(crate) const LIST_CAPACITY: usize = 1024;

impl Track {
    /// Nothing kept yet; room for a list of `capacity` triangles (0: never a list).
    pub(crate) fn new(capacity: usize) -> Track {
        Track {
            seed: u32::MAX,
            normal: None,
            last: None,
            cache: None,
            candidates: Vec::with_capacity(capacity),
            side: None,
        }
    }

    /// The side of a solid the part is known to be on at `place` (`inside`), with the
    /// certified distance to the surface left `(inside, remaining)`, if it has not
    /// moved enough since it was last certified to have crossed.
    pub(crate) fn known_side(&self, place: &Placement) -> Option<(bool, f64)> {
        let (then, lower, inside) = self.side?;
        let remaining = lower - motion(&then, place);
        (remaining > 0.0).then_some((inside, remaining))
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

/// A candidate list's validity: made at placement `place` (where the part's distance
/// was `d0`), holding the triangles whose lower bounds were under `d0 + margin`. A
/// triangle's distance now is at least its bound minus the motion since.
#[derive(Debug, Clone)]
struct Cache {
    /// [`MeshBvh::id`] of the mesh the list indexes.
    mesh: u64,
    place: Placement,
    d0: f64,
    margin: f64,
}

/// Builds the subtree of `order` (indices into `tris`) at `nodes.len()`; returns its
/// depth.
fn build(nodes: &mut Vec<Node>, tris: &[MeshTriangle], order: &mut [u32], first: u32) -> usize {
    let id = nodes.len();
    let mut cmin = V::repeat(f64::INFINITY);
    let mut cmax = V::repeat(f64::NEG_INFINITY);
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
    let mean = corners().sum::<V>() / (3.0 * order.len() as f64);
    let covariance: Matrix3<f64> = corners().map(|v| (v - mean) * (v - mean).transpose()).sum();
    let axes = SymmetricEigen::new(covariance).eigenvectors.transpose();
    let mut lo = V::repeat(f64::INFINITY);
    let mut hi = V::repeat(f64::NEG_INFINITY);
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
