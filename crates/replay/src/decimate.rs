//! Mesh simplification for the page by quadric-error edge collapse (Garland and
//! Heckbert, *Surface simplification using quadric error metrics*, SIGGRAPH 1997).
//!
//! Coincident vertices are first welded (equal coordinates, -0 and +0 alike: mesh files split
//! vertices by normal or texture coordinate). Each vertex then carries the quadric
//! `Q(x) = Σ (nᵢ·x + dᵢ)²` of the planes of its triangles (unit normals, not weighted,
//! so `Q(x)` is a sum of squared distances in m²), plus, on an open boundary, the plane
//! through each boundary edge perpendicular to its triangle (so that a boundary does not
//! slide along its surface). Edges are collapsed cheapest first, in passes ([`simplify`]):
//! the two ends merge at the
//! point that minimises the sum of their quadrics (or the best of the ends and the
//! midpoint when that point is ill-defined or leaves the edge's neighbourhood), and the
//! merged vertex keeps the sum, so it remembers the planes of every original triangle
//! that merged into it. A collapse is refused when it would turn a triangle over (its
//! normal rotating by more than 84°) or make the surface non-manifold (the link
//! condition: the ends share no neighbour but the third corners of their common
//! triangles).
//!
//! **Error bound.** A collapse is made only while `√Q(x) ≤ tolerance` at the merged
//! point. As `Q` is a sum of squares, every kept vertex is within `tolerance` of the
//! plane of every original triangle merged into it, its own triangles' planes first. That
//! is a bound on the distance to planes, not to the surface (a point can be near a plane
//! far from its triangle); the tests measure the distance to the surface, both ways, with
//! an independent point-triangle distance, on shapes whose curvature makes it differ from
//! the planes'.
//!
//! Hand-rolled (about 400 lines of code) rather than `meshopt`'s simplifier, which implements the
//! same method: that crate builds meshoptimizer's C++ with a C++ compiler in every Rust
//! build of the workspace (the Python wheel and the C API included), for a page that
//! needs one bounded, deterministic reduction.

use std::cmp::Ordering;

use geometry::weld::Welder;
use nalgebra::Vector3;

/// The geometric error allowed when a mesh is drawn on a page \[m\] (the bound of
/// [`simplify`]: every drawn vertex within it of the planes of the triangles it replaces).
///
/// 3 mm is about a pixel where it is seen: the page's camera (40° vertical field, at
/// 1.88 times the scene's diagonal `D` from its centre) shows `676 / (1.37 D)` px per
/// metre in its 800 x 676 view, 2.4 mm a pixel for a Panda (`D` = 1.2 m). It is what the
/// frame budget allows (issue 18: 30 frames/s in SwiftShader; on the Panda's page the
/// meshes are about 18 of its GPU process's 30 ms of CPU a frame, and a flat unlit
/// material instead of Lambert saves 3 of them, so it is rasterisation more than
/// shading): example-robot-data's Panda's visual meshes, 134 288
/// triangles as read, are drawn with 18 276 at 1.5 mm and 11 543 at 3 mm. Measured on
/// them at 3 mm (the ignored `measure::panda_visual_meshes`, brute-force point-to-triangle
/// distances): every kept vertex within 0.82 mm of the surface as read, and every vertex
/// as read within 1.50 mm of the drawn surface.
pub const MESH_TOLERANCE: f64 = 3e-3;

/// A mesh after [`simplify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Simplified {
    /// The kept vertices (those that some kept triangle uses), in order of first use \[m\].
    pub vertices: Vec<Vector3<f64>>,
    /// The kept triangles, in the input's winding.
    pub triangles: Vec<[u32; 3]>,
}

/// A symmetric 4x4 quadric `[a², ab, ac, ad, b², bc, bd, c², cd, d²]`: the sum of
/// `(n·x + d)²` over planes `(n, d)`.
#[derive(Debug, Clone, Copy, Default)]
struct Quadric([f64; 10]);

impl Quadric {
    /// The squared distance to the plane `n·x + d = 0` (`n` a unit vector).
    fn plane(n: Vector3<f64>, d: f64) -> Quadric {
        let (a, b, c) = (n.x, n.y, n.z);
        Quadric([
            a * a,
            a * b,
            a * c,
            a * d,
            b * b,
            b * c,
            b * d,
            c * c,
            c * d,
            d * d,
        ])
    }

    fn plus(&self, o: &Quadric) -> Quadric {
        Quadric(std::array::from_fn(|k| self.0[k] + o.0[k]))
    }

    /// `Q(x)`, clamped at 0 (rounding can take a sum of squares a little below).
    fn at(&self, x: &Vector3<f64>) -> f64 {
        let [a2, ab, ac, ad, b2, bc, bd, c2, cd, d2] = self.0;
        let (x, y, z) = (x.x, x.y, x.z);
        let v = a2 * x * x
            + b2 * y * y
            + c2 * z * z
            + 2.0 * (ab * x * y + ac * x * z + bc * y * z + ad * x + bd * y + cd * z)
            + d2;
        v.max(0.0)
    }

    /// The point that minimises `Q`, when its 3x3 part `A` is invertible: `x = -A⁻¹ b`
    /// by the adjugate of the symmetric `A` (six cofactors), `None` when `det A` is 0 or
    /// the result is not finite.
    fn minimiser(&self) -> Option<Vector3<f64>> {
        let [a2, ab, ac, ad, b2, bc, bd, c2, cd, _] = self.0;
        // Cofactors of [[a2 ab ac] [ab b2 bc] [ac bc c2]].
        let (m00, m01, m02) = (b2 * c2 - bc * bc, ac * bc - ab * c2, ab * bc - ac * b2);
        let (m11, m12, m22) = (a2 * c2 - ac * ac, ab * ac - a2 * bc, a2 * b2 - ab * ab);
        let det = a2 * m00 + ab * m01 + ac * m02;
        if det == 0.0 {
            return None;
        }
        let s = -1.0 / det;
        let x = Vector3::new(
            s * (m00 * ad + m01 * bd + m02 * cd),
            s * (m01 * ad + m11 * bd + m12 * cd),
            s * (m02 * ad + m12 * bd + m22 * cd),
        );
        x.iter().all(|v| v.is_finite()).then_some(x)
    }
}

/// A collapse of edge `(keep, gone)` at cost `Q` at its point ([`Work::best`]), valid
/// while neither end has changed since (`stamps`).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    /// The bits of the cost, a non-negative `f64` made `+0.0` if zero: for those, the
    /// order of the bits is the order of the values.
    cost: u64,
    keep: u32,
    gone: u32,
    stamps: [u32; 2],
}

/// The mesh being simplified.
struct Work {
    pos: Vec<Vector3<f64>>,
    quadric: Vec<Quadric>,
    stamp: Vec<u32>,
    dead: Vec<bool>,
    tris: Vec<[u32; 3]>,
    alive: Vec<bool>,
    /// Per vertex, the triangles that use it (dead ones dropped lazily).
    around: Vec<Vec<u32>>,
    /// Per triangle, its unit normal as read.
    normals: Vec<Vector3<f64>>,
    /// Per vertex, the last pass (counted from 1) in which a collapse changed it.
    changed_in: Vec<u32>,
}

/// Per vertex, a scratch mark for finding distinct neighbours without sorting (apart from
/// [`Work`], so that the mesh is read through a shared borrow while they are written).
struct Marks {
    mark: Vec<u32>,
    /// The last mark handed out.
    last: u32,
}

impl Marks {
    /// A mark no vertex carries yet.
    fn fresh(&mut self) -> u32 {
        if self.last == u32::MAX {
            self.mark.fill(0);
            self.last = 0;
        }
        self.last += 1;
        self.last
    }
}

/// Smallest cosine between a triangle's normal before and after a collapse: 0.1, a
/// rotation of at most 84°. A turned-over triangle (cosine below 0) shows its back.
const MIN_COSINE: f64 = 0.1;

impl Work {
    /// The collapse of `(keep, gone)`, if its cost is within `limit`.
    fn candidate(&self, keep: u32, gone: u32, limit: f64) -> Option<Candidate> {
        let (cost, _) = self.best(keep, gone)?;
        (cost <= limit).then_some(Candidate {
            cost: (cost + 0.0).to_bits(),
            keep,
            gone,
            stamps: [self.stamp[keep as usize], self.stamp[gone as usize]],
        })
    }

    /// The point where `(keep, gone)` merges, with its cost `Q(at)`, if both are finite:
    /// the minimiser of `Q`, unless it lies farther from the edge's midpoint than the edge
    /// is long (a nearly singular quadric: a flat or cylindrical neighbourhood) or does
    /// not exist; then the cheapest of the two ends and the midpoint.
    fn best(&self, keep: u32, gone: u32) -> Option<(f64, Vector3<f64>)> {
        let (k, g) = (keep as usize, gone as usize);
        let q = self.quadric[k].plus(&self.quadric[g]);
        let (pk, pg) = (self.pos[k], self.pos[g]);
        let mid = (pk + pg) / 2.0;
        let best = match q.minimiser() {
            // The minimiser's cost is the least (to rounding, which the bound is checked
            // at, as it is evaluated at the point kept).
            Some(p) if (p - mid).norm_squared() <= (pk - pg).norm_squared() => (q.at(&p), p),
            _ => {
                let mut best = (q.at(&pk), pk);
                for p in [pg, mid] {
                    let c = q.at(&p);
                    if c < best.0 {
                        best = (c, p);
                    }
                }
                best
            }
        };
        (best.0.is_finite() && best.1.iter().all(|x| x.is_finite())).then_some(best)
    }

    /// The other corners of the live triangles around `v`, without repeats, into `n` (a
    /// buffer reused between calls), in order of first appearance (deterministic).
    fn neighbours_into(&self, marks: &mut Marks, v: u32, n: &mut Vec<u32>) {
        n.clear();
        let seen = marks.fresh();
        for &t in &self.around[v as usize] {
            if !self.alive[t as usize] {
                continue;
            }
            for w in self.tris[t as usize] {
                if w != v && marks.mark[w as usize] != seen {
                    marks.mark[w as usize] = seen;
                    n.push(w);
                }
            }
        }
    }

    /// How many distinct vertices are corners of live triangles around both `a` and `b`
    /// (`a` and `b` themselves aside).
    fn common_neighbours(&self, marks: &mut Marks, a: u32, b: u32) -> usize {
        let (of_a, counted) = (marks.fresh(), marks.fresh());
        let live = |v: u32| {
            self.around[v as usize]
                .iter()
                .filter(|&&t| self.alive[t as usize])
                .flat_map(|&t| self.tris[t as usize])
        };
        for w in live(a) {
            if w != a && w != b {
                marks.mark[w as usize] = of_a;
            }
        }
        let mut common = 0;
        for w in live(b) {
            if marks.mark[w as usize] == of_a {
                marks.mark[w as usize] = counted;
                common += 1;
            }
        }
        common
    }

    /// Whether collapsing `c` to `at` keeps the surface manifold and no triangle turns over.
    fn allowed(&self, marks: &mut Marks, c: &Candidate, at: Vector3<f64>) -> bool {
        let (keep, gone) = (c.keep, c.gone);
        let shared = self.around[keep as usize]
            .iter()
            .filter(|&&t| self.alive[t as usize] && self.tris[t as usize].contains(&gone))
            .count();
        if shared == 0 {
            return false;
        }
        // The link condition: the common neighbours are the shared triangles' corners.
        if self.common_neighbours(marks, keep, gone) != shared {
            return false;
        }
        for &v in &[keep, gone] {
            for &t in &self.around[v as usize] {
                let tri = self.tris[t as usize];
                if !self.alive[t as usize] || (tri.contains(&keep) && tri.contains(&gone)) {
                    continue;
                }
                let [a, b, cc] = tri.map(|i| self.pos[i as usize]);
                let before = (b - a).cross(&(cc - a));
                let [a, b, cc] = tri.map(|i| {
                    if i == keep || i == gone {
                        at
                    } else {
                        self.pos[i as usize]
                    }
                });
                let after = (b - a).cross(&(cc - a));
                // Against the triangle's normal now and as read: a triangle does not turn
                // over in one collapse, nor by steps over many.
                let turned = |n: &Vector3<f64>| {
                    after
                        .dot(n)
                        .partial_cmp(&(MIN_COSINE * after.norm() * n.norm()))
                        != Some(Ordering::Greater)
                };
                if turned(&before) || turned(&self.normals[t as usize]) {
                    return false;
                }
            }
        }
        true
    }

    /// Makes the collapse `c` to `at`; returns the triangles it removed.
    fn collapse(&mut self, c: &Candidate, at: Vector3<f64>) -> usize {
        let (k, g) = (c.keep as usize, c.gone as usize);
        self.pos[k] = at;
        self.quadric[k] = self.quadric[k].plus(&self.quadric[g]);
        self.stamp[k] += 1;
        self.dead[g] = true;
        let mut removed = 0;
        for t in std::mem::take(&mut self.around[g]) {
            let tu = t as usize;
            if !self.alive[tu] {
                continue;
            }
            if self.tris[tu].contains(&c.keep) {
                self.alive[tu] = false;
                removed += 1;
            } else {
                for i in &mut self.tris[tu] {
                    if *i == c.gone {
                        *i = c.keep;
                    }
                }
                self.around[k].push(t);
            }
        }
        let alive = &self.alive;
        self.around[k].retain(|&t| alive[t as usize]);
        removed
    }
}

/// Sorts `items` by their cost's bits, stably (equal costs keep their order): a
/// least-significant-digit radix sort, 11 bits a digit, six digits, each a counting pass
/// into `buffer` and back, skipping a digit that all the items share; a short slice by
/// the standard library's stable sort. For the
/// non-negative costs here the bits' order is the values' (see [`Candidate::cost`]).
/// Against the standard library's comparison sort alone, a tenth of the instructions of
/// `simplify` on the Panda's meshes (3.01 G -> 2.71 G, the lists' sizing aside).
fn radix_sort_by_cost(items: &mut Vec<Candidate>, buffer: &mut Vec<Candidate>) {
    const BITS: u32 = 11;
    const DIGITS: usize = 64usize.div_ceil(BITS as usize);
    const BUCKETS: usize = 1 << BITS;
    // Below this many, the standard library's stable sort (the counts cost more).
    const SMALL: usize = 1024;
    if items.len() < SMALL {
        items.sort_by_key(|c| c.cost);
        return;
    }
    let digit =
        |c: &Candidate, d: usize| ((c.cost >> (BITS as usize * d)) as usize) & (BUCKETS - 1);
    let mut counts = vec![[0u32; BUCKETS]; DIGITS];
    // The scatter target; every slot is written in each pass, and the two vectors swap
    // roles after it, so both keep the items' length.
    buffer.clear();
    buffer.resize(
        items.len(),
        Candidate {
            cost: 0,
            keep: 0,
            gone: 0,
            stamps: [0; 2],
        },
    );
    for c in items.iter() {
        for (d, count) in counts.iter_mut().enumerate() {
            count[digit(c, d)] += 1;
        }
    }
    for (d, count) in counts.iter_mut().enumerate() {
        if count.iter().any(|&k| k as usize == items.len()) {
            continue;
        }
        let mut start = 0;
        for k in count.iter_mut() {
            let n = *k;
            *k = start;
            start += n;
        }
        for c in items.iter() {
            let slot = &mut count[digit(c, d)];
            buffer[*slot as usize] = *c;
            *slot += 1;
        }
        std::mem::swap(items, buffer);
    }
}

/// Simplifies a mesh by edge collapse (see the module) while it has more than
/// `max_triangles` triangles and a collapse within `tolerance` \[m\] is left. Triangles
/// with a repeated corner (after welding) are dropped. `max_triangles = 0` simplifies as
/// far as the tolerance allows; a `tolerance` of 0 (or one not finite and positive)
/// only welds.
///
/// Collapses are made in passes, not from one priority queue: each pass sorts its
/// candidates cheapest first and makes them in that order, skipping a candidate whose end
/// an earlier collapse of the same pass has changed; the next pass's candidates are the
/// edges around the vertices that changed. So each collapse is made at its current cost
/// (the bound holds as with a queue), and a candidate refused by the checks waits, as
/// with a queue, for one of its ends to change. What differs is the order: a collapse
/// that becomes cheap waits for the next pass, where a queue would make it before the
/// costlier ones left. On example-robot-data's Panda at 3 mm that leaves 11 543
/// triangles where the queue left 11 240 (+2.7 %), in 0.44 of the instructions
/// (callgrind over `simplify`, the Panda's meshes at four tolerances: 6.15 G with the
/// queue, 2.69 G now; by `perf`, the queue's pops, which read memory at random, were over
/// a third of its time). Each of the Panda's meshes takes 3 to 8 passes.
pub fn simplify(
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
    tolerance: f64,
    max_triangles: usize,
) -> Simplified {
    // Weld coincident vertices.
    let mut weld = Welder::with_capacity(vertices.len());
    let welded: Vec<u32> = vertices.iter().map(|v| weld.index(v)).collect();
    let pos = weld.into_vertices();
    let tris: Vec<[u32; 3]> = triangles
        .iter()
        .map(|t| t.map(|i| welded[i as usize]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    let n = pos.len();
    let mut w = Work {
        quadric: vec![Quadric::default(); n],
        stamp: vec![0; n],
        changed_in: vec![0; n],
        dead: vec![false; n],
        alive: vec![true; tris.len()],
        around: {
            // Each list sized once (growing them one push at a time was a tenth of the
            // instructions).
            let mut uses = vec![0usize; n];
            tris.iter().flatten().for_each(|&i| uses[i as usize] += 1);
            uses.into_iter().map(Vec::with_capacity).collect()
        },
        normals: Vec::with_capacity(tris.len()),
        pos,
        tris,
    };
    for (t, tri) in w.tris.iter().enumerate() {
        let [a, b, c] = tri.map(|i| w.pos[i as usize]);
        let normal = (b - a).cross(&(c - a));
        let len = normal.norm();
        let unit = if len > 0.0 {
            normal / len
        } else {
            Vector3::zeros()
        };
        w.normals.push(unit);
        let plane = Quadric::plane(unit, -unit.dot(&a));
        for &i in tri {
            w.around[i as usize].push(t as u32);
            w.quadric[i as usize] = w.quadric[i as usize].plus(&plane);
        }
    }
    // Every edge once, `(a, b)` with `a < b` in vertex order (deterministic); an edge of
    // one triangle is on a boundary: the plane through it perpendicular to its triangle
    // joins both ends' quadrics.
    let mut marks = Marks {
        mark: vec![0; n],
        last: 0,
    };
    let mut nk = Vec::new();
    let mut edges: Vec<(u32, u32)> = Vec::with_capacity(3 * w.tris.len() / 2 + 16);
    for a in 0..n as u32 {
        w.neighbours_into(&mut marks, a, &mut nk);
        for &b in nk.iter().filter(|&&b| b > a) {
            edges.push((a, b));
            let mut using = w.around[a as usize]
                .iter()
                .filter(|&&t| w.tris[t as usize].contains(&b));
            if let (Some(&t), None) = (using.next(), using.next()) {
                let (pa, pb) = (w.pos[a as usize], w.pos[b as usize]);
                let m = (pb - pa).cross(&w.normals[t as usize]);
                let len = m.norm();
                if len > 0.0 {
                    let m = m / len;
                    let plane = Quadric::plane(m, -m.dot(&pa));
                    for v in [a, b] {
                        w.quadric[v as usize] = w.quadric[v as usize].plus(&plane);
                    }
                }
            }
        }
    }
    let limit = if tolerance > 0.0 && tolerance.is_finite() {
        tolerance * tolerance
    } else {
        -1.0
    };
    let mut live = w.tris.len();
    let mut pass: Vec<Candidate> = Vec::new();
    if limit >= 0.0 {
        pass.extend(edges.iter().filter_map(|&(a, b)| w.candidate(a, b, limit)));
    }
    let mut changed: Vec<u32> = Vec::new();
    let mut sorted: Vec<Candidate> = Vec::new();
    let mut passes = 0u32;
    'passes: while !pass.is_empty() {
        passes += 1;
        // By cost alone: equal costs keep the order the candidates were made in, which is
        // deterministic.
        radix_sort_by_cost(&mut pass, &mut sorted);
        changed.clear();
        for c in &pass {
            if live <= max_triangles {
                break 'passes;
            }
            let (k, g) = (c.keep as usize, c.gone as usize);
            if w.dead[k] || w.dead[g] || c.stamps != [w.stamp[k], w.stamp[g]] {
                continue;
            }
            // Current: the same point and cost as when it was made.
            let Some((_, at)) = w.best(c.keep, c.gone) else {
                continue;
            };
            if !w.allowed(&mut marks, c, at) {
                continue;
            }
            live -= w.collapse(c, at);
            changed.push(c.keep);
            w.changed_in[k] = passes;
        }
        pass.clear();
        for &k in &changed {
            w.neighbours_into(&mut marks, k, &mut nk);
            // An edge between two changed vertices is made once, from its first end.
            pass.extend(
                nk.iter()
                    .filter(|&&v| v > k || w.changed_in[v as usize] != passes)
                    .filter_map(|&v| w.candidate(k.min(v), k.max(v), limit)),
            );
        }
    }
    // The live triangles, their vertices renumbered in order of first use.
    let mut renumber = vec![u32::MAX; w.pos.len()];
    let mut vertices = Vec::new();
    let mut kept = Vec::with_capacity(live);
    for (t, tri) in w.tris.iter().enumerate() {
        if !w.alive[t] {
            continue;
        }
        kept.push(tri.map(|i| {
            let slot = &mut renumber[i as usize];
            if *slot == u32::MAX {
                vertices.push(w.pos[i as usize]);
                *slot = (vertices.len() - 1) as u32;
            }
            *slot
        }));
    }
    Simplified {
        vertices,
        triangles: kept,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A UV sphere of radius `r`: `n` rings and `2n` segments (each pole's ring of `2n`
    /// coincident vertices welds into one).
    fn sphere(r: f64, n: u32) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
        let mut v = Vec::new();
        let seg = 2 * n;
        for i in 0..=n {
            let th = std::f64::consts::PI * f64::from(i) / f64::from(n);
            // Exactly 0 at the poles (sin π is 1.2e-16), so that each pole's ring welds
            // into one vertex and the sphere is closed.
            let st = if i == 0 || i == n { 0.0 } else { th.sin() };
            for j in 0..seg {
                let ph = std::f64::consts::TAU * f64::from(j) / f64::from(seg);
                v.push(r * Vector3::new(st * ph.cos(), st * ph.sin(), th.cos()));
            }
        }
        let at = |i: u32, j: u32| i * seg + j % seg;
        let mut t = Vec::new();
        for i in 0..n {
            for j in 0..seg {
                t.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                t.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        (v, t)
    }

    /// Distance from `p` to the triangle `abc` (closest point by region, Ericson 5.1.5).
    fn to_triangle(p: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>, c: Vector3<f64>) -> f64 {
        let (ab, ac, ap) = (b - a, c - a, p - a);
        let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
        if d1 <= 0.0 && d2 <= 0.0 {
            return ap.norm();
        }
        let bp = p - b;
        let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
        if d3 >= 0.0 && d4 <= d3 {
            return bp.norm();
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            return (p - (a + ab * (d1 / (d1 - d3)))).norm();
        }
        let cp = p - c;
        let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
        if d6 >= 0.0 && d5 <= d6 {
            return cp.norm();
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            return (p - (a + ac * (d2 / (d2 - d6)))).norm();
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
            return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
        }
        let denom = 1.0 / (va + vb + vc);
        (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm()
    }

    /// The distance from `p` to the surface of triangles `t` over vertices `v`.
    pub(super) fn to_surface(p: Vector3<f64>, v: &[Vector3<f64>], t: &[[u32; 3]]) -> f64 {
        t.iter()
            .map(|o| {
                let [x, y, z] = o.map(|i| v[i as usize]);
                to_triangle(p, x, y, z)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Points of each triangle of `t`: its corners, edge midpoints and centroid.
    fn samples(v: &[Vector3<f64>], t: &[[u32; 3]]) -> Vec<Vector3<f64>> {
        t.iter()
            .flat_map(|k| {
                let [a, b, c] = k.map(|i| v[i as usize]);
                [
                    a,
                    b,
                    c,
                    (a + b) / 2.0,
                    (b + c) / 2.0,
                    (a + c) / 2.0,
                    (a + b + c) / 3.0,
                ]
            })
            .collect()
    }

    /// The largest distance from `from` to the surface `(v, t)`.
    fn farthest(from: &[Vector3<f64>], v: &[Vector3<f64>], t: &[[u32; 3]]) -> f64 {
        from.iter()
            .map(|&p| to_surface(p, v, t))
            .fold(0.0, f64::max)
    }

    /// A closed box of side `s` whose faces are `n` x `n` grids (flat: the planes are the
    /// surface, so every bound is exact), the corners at 0 and `s`.
    fn grid_box(s: f64, n: u32) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
        let mut v = Vec::new();
        let mut t = Vec::new();
        // Each face: an axis, a side, and its two in-plane axes in right-handed order.
        for (axis, side) in [(0, 0.0), (0, 1.0), (1, 0.0), (1, 1.0), (2, 0.0), (2, 1.0)] {
            let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = v.len() as u32;
            for i in 0..=n {
                for j in 0..=n {
                    let mut p = Vector3::zeros();
                    p[axis] = side * s;
                    p[u] = s * f64::from(i) / f64::from(n);
                    p[w] = s * f64::from(j) / f64::from(n);
                    v.push(p);
                }
            }
            let at = |i: u32, j: u32| base + i * (n + 1) + j;
            for i in 0..n {
                for j in 0..n {
                    let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
                    // Outward: +axis for side 1 (u x w = axis), reversed for side 0.
                    if side > 0.5 {
                        t.push([a, b, c]);
                        t.push([a, c, d]);
                    } else {
                        t.push([a, c, b]);
                        t.push([a, d, c]);
                    }
                }
            }
        }
        (v, t)
    }

    #[test]
    fn every_kept_vertex_is_within_the_tolerance_of_the_original_surface() {
        let (v, t) = sphere(0.05, 40);
        let tol = 1e-3;
        let s = simplify(&v, &t, tol, 0);
        assert!(
            s.triangles.len() < t.len() / 4,
            "{} of {}",
            s.triangles.len(),
            t.len()
        );
        assert!(s.triangles.len() > 50, "{}", s.triangles.len());
        // Each kept vertex is within the tolerance of the planes of the triangles merged
        // into it (module docs); of the surface, measured here, plus f64 rounding.
        let worst = farthest(&s.vertices, &v, &t);
        assert!(worst <= tol * (1.0 + 1e-9), "{worst}");
        // Not vacuous: the vertices left the surface (the minimisers of planes' quadrics
        // on a sphere lie outside it).
        assert!(worst > tol / 20.0, "{worst}");
        // Both ways, sampled: the kept triangles' points to the original surface, and the
        // original's points to the kept surface (a chord's sag is not in the vertex bound).
        let there = farthest(&samples(&s.vertices, &s.triangles), &v, &t);
        let back = farthest(&samples(&v, &t), &s.vertices, &s.triangles);
        eprintln!(
            "sphere: {} -> {} triangles; vertices {worst:.2e}, sampled {there:.2e} and back {back:.2e} m",
            t.len(),
            s.triangles.len()
        );
        assert!(
            there <= tol * (1.0 + 1e-9) && back <= tol * (1.0 + 1e-9),
            "{there} {back}"
        );
    }

    #[test]
    fn flat_faces_collapse_and_corners_stay() {
        let (v, t) = grid_box(0.1, 8);
        let tol = 1e-4;
        let s = simplify(&v, &t, tol, 0);
        // The welded box has 6 * 81 - 12 * 7 - 8 * 2 = 386 vertices and 768 triangles;
        // flat faces need only their corners: far fewer triangles are left.
        assert!(s.triangles.len() <= 768 / 8, "{}", s.triangles.len());
        // Every point each way is on the other surface (to rounding): flat faces.
        let there = farthest(&samples(&s.vertices, &s.triangles), &v, &t);
        let back = farthest(&samples(&v, &t), &s.vertices, &s.triangles);
        assert!(there <= 1e-12 && back <= 1e-12, "{there} {back}");
        // All 8 corners are kept vertices.
        for i in 0..8 {
            let c =
                0.1 * Vector3::new(f64::from(i & 1), f64::from((i >> 1) & 1), f64::from(i >> 2));
            assert!(
                s.vertices.iter().any(|p| (p - c).norm() < 1e-12),
                "corner {c}"
            );
        }
    }

    #[test]
    fn an_open_boundary_stays_where_it_was() {
        // One face of the box alone: an open square, 8 x 8 cells.
        let (v, t) = grid_box(0.1, 8);
        let t: Vec<[u32; 3]> = t[..128].to_vec();
        let tol = 1e-4;
        let s = simplify(&v, &t, tol, 0);
        assert!(s.triangles.len() < 32, "{}", s.triangles.len());
        // The square's every original point lies on the result (its boundary did not
        // move inward), and the result on the square (nor outward).
        let there = farthest(&samples(&s.vertices, &s.triangles), &v, &t);
        let back = farthest(&samples(&v, &t), &s.vertices, &s.triangles);
        assert!(there <= 1e-12 && back <= tol, "{there} {back}");
    }

    #[test]
    fn a_budget_stops_at_it_and_the_tolerance_before_it() {
        let (v, t) = sphere(0.05, 40);
        let s = simplify(&v, &t, 1.0, 1000);
        assert!(
            (990..=1000).contains(&s.triangles.len()),
            "{}",
            s.triangles.len()
        );
        let loose = simplify(&v, &t, 1e-3, 0).triangles.len();
        let tight = simplify(&v, &t, 1e-4, 0).triangles.len();
        assert!(tight > loose, "{tight} {loose}");
        // Deterministic: the same input gives the same output.
        assert_eq!(simplify(&v, &t, 1e-3, 0), simplify(&v, &t, 1e-3, 0));
    }

    #[test]
    fn winding_is_kept_and_no_triangle_is_repeated() {
        let (v, t) = sphere(1.0, 30);
        let c = simplify(&v, &t, 0.05, 0);
        assert!(c.triangles.len() < t.len() / 4, "{}", c.triangles.len());
        // Outward normals stay outward: no collapse turns a triangle over.
        for k in &c.triangles {
            let [a, b, cc] = k.map(|i| c.vertices[i as usize]);
            let n = (b - a).cross(&(cc - a));
            assert!(
                n.dot(&(a + b + cc)) > 0.0,
                "{k:?} {a} {b} {cc} {}",
                c.triangles.len()
            );
        }
        // Closed and manifold: every edge is used twice, once each way.
        let mut edges: Vec<(u32, u32)> = c
            .triangles
            .iter()
            .flat_map(|k| (0..3).map(move |j| (k[j], k[(j + 1) % 3])))
            .collect();
        edges.sort_unstable();
        let n = edges.len();
        edges.dedup();
        assert_eq!(edges.len(), n, "a directed edge is repeated");
        for &(a, b) in &edges {
            assert!(edges.binary_search(&(b, a)).is_ok(), "edge {a}-{b} is open");
        }
        // Every vertex is used.
        let mut used = vec![false; c.vertices.len()];
        c.triangles
            .iter()
            .flatten()
            .for_each(|&i| used[i as usize] = true);
        assert!(used.iter().all(|&u| u));
    }

    #[test]
    fn a_mesh_coarser_than_the_tolerance_is_unchanged() {
        // A unit cube's 12 triangles: any collapse moves a corner 1 m off a face's plane.
        let (v, t) = grid_box(1.0, 1);
        let c = simplify(&v, &t, 1e-3, 0);
        assert_eq!(c.triangles.len(), 12);
        assert_eq!(c.vertices.len(), 8);
        // No tolerance: only welded (24 vertices as built, 8 after).
        assert_eq!(simplify(&v, &t, 0.0, 0), c);
    }
}

/// A measurement, not a check (`#[ignore]`): each mesh file in the folder
/// `$PANDA_MESHES` (example-robot-data's `panda_description/meshes/visual`), simplified
/// at several tolerances: triangles and time, and at [`MESH_TOLERANCE`] the largest
/// distance, measured, from a kept vertex to the surface as read and from a vertex as
/// read to the kept surface. `PANDA_MESHES=... cargo test --release -p
/// multipoint-replay --lib panda_visual_meshes -- --ignored --nocapture`; with
/// `PANDA_TIMING_ONLY=1` it stops after the timings (for callgrind:
/// `--toggle-collect='replay::decimate::simplify*'`).
#[cfg(test)]
mod measure {
    use super::tests::to_surface;
    use super::{MESH_TOLERANCE, simplify};

    #[test]
    #[ignore]
    fn panda_visual_meshes() {
        let Ok(dir) = std::env::var("PANDA_MESHES") else {
            return;
        };
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        let meshes: Vec<_> = files
            .iter()
            .map(|p| geometry::read_mesh(p, &nalgebra::Vector3::repeat(1.0), "mesh").unwrap())
            .collect();
        let read: usize = meshes.iter().map(|m| m.triangles.len()).sum();
        for tol in [1.5e-3, 2e-3, MESH_TOLERANCE, 4e-3] {
            let t0 = std::time::Instant::now();
            let n: usize = meshes
                .iter()
                .map(|m| simplify(&m.vertices, &m.triangles, tol, 0).triangles.len())
                .sum();
            let s = t0.elapsed().as_secs_f64();
            eprintln!("tolerance {tol} m: {read} -> {n} triangles in {s:.3} s");
        }
        if std::env::var_os("PANDA_TIMING_ONLY").is_some() {
            return;
        }
        let (mut there, mut back) = (0.0f64, 0.0f64);
        for (m, f) in meshes.iter().zip(&files) {
            let s = simplify(&m.vertices, &m.triangles, MESH_TOLERANCE, 0);
            let a = s
                .vertices
                .iter()
                .map(|&p| to_surface(p, &m.vertices, &m.triangles))
                .fold(0.0, f64::max);
            let b = m
                .vertices
                .iter()
                .map(|&p| to_surface(p, &s.vertices, &s.triangles))
                .fold(0.0, f64::max);
            eprintln!(
                "{}: {} -> {} triangles, kept vertices to the surface as read <= {a:.2e} m, vertices as read to the kept surface <= {b:.2e} m",
                f.display(),
                m.triangles.len(),
                s.triangles.len()
            );
            there = there.max(a);
            back = back.max(b);
        }
        eprintln!("at {MESH_TOLERANCE} m: {there:.2e} m and back {back:.2e} m");
    }
}
