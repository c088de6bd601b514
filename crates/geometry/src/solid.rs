//! A closed convex mesh as a solid: its vertex graph, the lowest vertex along a
//! direction by hill climbing, and the cap of vertices under a plane. These certify the
//! nearest triangle of a convex part found from a guess (the mesh walk's
//! `MeshBvh::nearest_on_solid`, `bvh.rs`) without visiting the rest of the mesh.
//!
//! Descent: on a convex polyhedron, a vertex `v` none of whose neighbours is lower
//! along `n` is a lowest vertex of the whole mesh, with one exception: `v` inside a
//! flat face triangulated with interior vertices (a subdivided box face), where all
//! neighbours tie whichever way the face looks. The solid's tangent cone at `v` is the
//! intersection of the half-spaces of the faces through `v`; if `v` is a corner of the
//! polyhedron or inside one of its edges, that cone is spanned by the mesh edges from
//! `v`, which all go up, so nothing is lower; inside a flat face the cone is the half
//! space under the face, and nothing is lower exactly when the face looks down
//! (`normal·n < 0`). So [`Solid::lowest`] accepts a vertex with no lower neighbour
//! when a triangle around it looks down (necessary anyway: `-n` must lie in the cone
//! of the normals around the lowest vertex), and gives up otherwise (a descent stuck
//! on the top face).
//!
//! Caps: the vertices strictly under a plane, on a convex polyhedron, are connected in
//! the mesh's edge graph (the solid's part under the plane is convex, so its boundary
//! on the surface is one piece, and an edge of a triangle crossing the plane has a
//! corner under it), so a search from the lowest vertex finds all of them.
//!
//! Both arguments need convexity; the topology check (`mesh::topology`) accepts a mesh
//! whose edges are convex within `CONVEX_TOLERANCE` of its size (f32 file vertices), so
//! on such a mesh they hold within that tolerance.

use nalgebra::Vector3;

type V = Vector3<f64>;

/// Vertices a cap may hold before the search gives up (the caller then walks the
/// whole hierarchy): a cap under the tangent plane of a good guess holds a handful.
pub(crate) const CAP_VERTICES: usize = 16;

/// The vertex graph of a closed convex mesh, with its triangles in the hierarchy's
/// order.
#[derive(Debug, Clone)]
pub(crate) struct Solid {
    /// The mesh's vertices (mesh frame) \[m\].
    points: Vec<V>,
    /// Neighbours of vertex `i`: `neighbours[first_neighbour[i]..first_neighbour[i + 1]]`.
    first_neighbour: Vec<u32>,
    neighbours: Vec<u32>,
    /// Triangles around vertex `i` (hierarchy order): `fans[first_fan[i]..first_fan[i + 1]]`.
    first_fan: Vec<u32>,
    fans: Vec<u32>,
    /// The corners of each triangle (hierarchy order).
    corners: Vec<[u32; 3]>,
    /// The outward unit normal of each triangle (hierarchy order).
    normals: Vec<V>,
    /// The triangle across each edge (`ab`, `bc`, `ca`) of each triangle.
    across: Vec<[u32; 3]>,
}

impl Solid {
    /// The graph of `triangles` (vertex indices into `vertices`, turned outward) listed
    /// in the order `order` (hierarchy position -> input triangle).
    pub(crate) fn new(vertices: &[V], triangles: &[[u32; 3]], order: &[u32]) -> Solid {
        let corners: Vec<[u32; 3]> = order.iter().map(|&i| triangles[i as usize]).collect();
        let n = vertices.len();
        // Every edge of a closed mesh is in two triangles, once each way: the edge
        // (a, b) of each triangle lists b as a's neighbour, and the reverse edge of the
        // other triangle lists a as b's.
        let mut degree = vec![0u32; n + 1];
        for t in &corners {
            for &c in t {
                degree[c as usize + 1] += 1;
            }
        }
        let mut first = degree;
        for i in 0..n {
            first[i + 1] += first[i];
        }
        let mut neighbours = vec![0u32; first[n] as usize];
        let mut fans = vec![0u32; first[n] as usize];
        let mut fill = first.clone();
        for (t, tri) in corners.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k] as usize, tri[(k + 1) % 3]);
                let slot = fill[a] as usize;
                neighbours[slot] = b;
                fans[slot] = t as u32;
                fill[a] += 1;
            }
        }
        let mut by_edge = std::collections::HashMap::with_capacity(3 * corners.len());
        for (t, tri) in corners.iter().enumerate() {
            for k in 0..3 {
                by_edge.insert((tri[k], tri[(k + 1) % 3]), t as u32);
            }
        }
        let across = corners
            .iter()
            .map(|tri| {
                [0, 1, 2].map(|k| {
                    *by_edge
                        .get(&(tri[(k + 1) % 3], tri[k]))
                        .expect("a closed mesh has every edge twice, once each way")
                })
            })
            .collect();
        let normals = corners
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| vertices[i as usize]);
                (b - a).cross(&(c - a)).normalize()
            })
            .collect();
        Solid {
            normals,
            points: vertices.to_vec(),
            first_neighbour: first.clone(),
            neighbours,
            first_fan: first,
            fans,
            corners,
            across,
        }
    }

    /// The corners of triangle `t` (hierarchy order).
    pub(crate) fn corners(&self, t: u32) -> [u32; 3] {
        self.corners[t as usize]
    }

    /// The triangle across edge `k` (0: `ab`, 1: `bc`, 2: `ca`) of triangle `t`.
    pub(crate) fn across(&self, t: u32, k: usize) -> u32 {
        self.across[t as usize][k]
    }

    /// A triangle with corner `v`.
    pub(crate) fn fan_triangle(&self, v: u32) -> u32 {
        self.fans[self.first_fan[v as usize] as usize]
    }

    /// Number of vertices.
    pub(crate) fn vertex_count(&self) -> usize {
        self.points.len()
    }

    fn neighbours(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.neighbours[self.first_neighbour[v] as usize..self.first_neighbour[v + 1] as usize]
    }

    fn fan(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.fans[self.first_fan[v] as usize..self.first_fan[v + 1] as usize]
    }

    /// A lowest vertex along `n` and its height `n·v` \[m for a unit `n`\], by descent
    /// from vertex `from` (near the answer, few steps); `None` if the descent stops at
    /// a vertex with no triangle around it looking down (see the module docs).
    pub(crate) fn lowest(&self, n: &V, from: u32) -> Option<(u32, f64)> {
        let mut v = from;
        let mut value = n.dot(&self.points[v as usize]);
        loop {
            let mut next = v;
            for &w in self.neighbours(v) {
                let x = n.dot(&self.points[w as usize]);
                if x < value {
                    value = x;
                    next = w;
                }
            }
            if next == v {
                let down = self
                    .fan(v)
                    .iter()
                    .any(|&t| self.normals[t as usize].dot(n) < 0.0);
                return down.then_some((v, value));
            }
            v = next;
        }
    }

    /// Calls `visit` once for every triangle with a corner `c` under the plane,
    /// `n·c < threshold`, searching from `from`, a lowest vertex along `n` (none if it
    /// is not under the plane). Returns `false`, having visited only part of them, if
    /// the cap holds more than [`CAP_VERTICES`] vertices.
    pub(crate) fn cap(&self, n: &V, threshold: f64, from: u32, mut visit: impl FnMut(u32)) -> bool {
        let under = |c: u32| n.dot(&self.points[c as usize]) < threshold;
        if !under(from) {
            return true;
        }
        let mut queue = [0u32; CAP_VERTICES];
        queue[0] = from;
        let mut len = 1;
        let mut head = 0;
        while head < len {
            let v = queue[head];
            head += 1;
            for &t in self.fan(v) {
                // Once per triangle: from its first corner (in corner order) under the
                // plane.
                let first = self.corners[t as usize]
                    .into_iter()
                    .find(|&c| under(c))
                    .expect("v is a corner under the plane");
                if first == v {
                    visit(t);
                }
            }
            for &w in self.neighbours(v) {
                if under(w) && !queue[..len].contains(&w) {
                    if len == CAP_VERTICES {
                        return false;
                    }
                    queue[len] = w;
                    len += 1;
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The octahedron with vertices at ±x, ±y, ±z (outward triangles).
    fn octahedron() -> Solid {
        let vertices = [V::x(), -V::x(), V::y(), -V::y(), V::z(), -V::z()];
        let (px, nx, py, ny, pz, nz) = (0, 1, 2, 3, 4, 5);
        let triangles = [
            [px, py, pz],
            [py, nx, pz],
            [nx, ny, pz],
            [ny, px, pz],
            [py, px, nz],
            [nx, py, nz],
            [ny, nx, nz],
            [px, ny, nz],
        ];
        let order: Vec<u32> = (0..8).rev().collect();
        Solid::new(&vertices, &triangles, &order)
    }

    /// Descent finds the lowest vertex from every start (each vertex has four
    /// neighbours; the opposite one is not among them).
    #[test]
    fn descent_reaches_the_lowest_vertex() {
        let solid = octahedron();
        let n = V::new(0.3, -0.5, 0.8).normalize();
        // The lowest of ±x, ±y, ±z along n: -z (n.z is the largest component).
        for from in 0..6 {
            let (v, value) = solid.lowest(&n, from).expect("a lowest vertex");
            assert_eq!(v, 5, "from {from}");
            assert_eq!(value, -n.z);
        }
    }

    /// The unit cube with each face split into four triangles around a centre vertex:
    /// from a top face centre, every neighbour ties along `z`, and the descent must not
    /// take that vertex for a lowest one (the top face looks up); from anywhere else it
    /// reaches the bottom, whose centre's triangles look down.
    #[test]
    fn descent_does_not_stop_on_a_top_face() {
        let mut vertices: Vec<V> = (0..8)
            .map(|i| V::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        // Faces as corner loops, counter-clockwise seen from outside.
        let faces = [
            [0, 2, 3, 1], // z = 0
            [4, 5, 7, 6], // z = 1
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ];
        let mut triangles = Vec::new();
        for f in faces {
            let centre = f.iter().map(|&i| vertices[i]).sum::<V>() / 4.0;
            let c = vertices.len() as u32;
            vertices.push(centre);
            for k in 0..4 {
                triangles.push([f[k] as u32, f[(k + 1) % 4] as u32, c]);
            }
        }
        let order: Vec<u32> = (0..triangles.len() as u32).collect();
        let solid = Solid::new(&vertices, &triangles, &order);
        let (bottom, top) = (8, 9);
        assert_eq!(solid.lowest(&V::z(), top), None);
        let (v, value) = solid.lowest(&V::z(), bottom).expect("the bottom centre");
        assert_eq!((v, value), (bottom, 0.0));
        for from in 0..8 {
            let (_, value) = solid.lowest(&V::z(), from).expect("a bottom vertex");
            assert_eq!(value, 0.0, "from {from}");
        }
    }

    /// A cap under a plane visits exactly the triangles with a corner under it, once
    /// each.
    #[test]
    fn cap_visits_each_triangle_with_a_corner_under_the_plane_once() {
        let solid = octahedron();
        let n = V::new(0.1, 0.2, 1.0).normalize();
        for threshold in [-0.99, -0.5, 0.0, 0.5] {
            let (low, _) = solid.lowest(&n, 0).expect("a lowest vertex");
            let mut seen = Vec::new();
            assert!(solid.cap(&n, threshold, low, |t| seen.push(t)));
            let mut expected: Vec<u32> = (0..8)
                .filter(|&t| {
                    solid
                        .corners(t)
                        .iter()
                        .any(|&c| n.dot(&solid.points[c as usize]) < threshold)
                })
                .collect();
            seen.sort_unstable();
            expected.sort_unstable();
            assert_eq!(seen, expected, "threshold {threshold}");
        }
    }
}
