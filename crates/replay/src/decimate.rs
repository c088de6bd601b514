//! Mesh simplification for the page by vertex clustering (Rossignac and Borrel, 1993):
//! space is cut into cubes of side `h`; the vertices in one cube merge into one, at
//! their mean; a triangle whose corners fall in fewer than three cubes disappears, and
//! of triangles that become the same (same corners, same winding) one is kept.
//!
//! **Error bound.** The mean of points in a cube lies in the cube, so every vertex moves
//! by at most the cube's diagonal, `δ = √3 h`. A kept triangle is the image of an
//! original one under the map that moves each corner by at most `δ`; its point
//! `Σ λᵢ vᵢ'` (barycentric `λ`) is within `Σ λᵢ |vᵢ' − vᵢ| ≤ δ` of the original surface's
//! point `Σ λᵢ vᵢ`. So every drawn point is within `δ` of the mesh file's surface. The
//! converse does not hold for details thinner than a cube, which may vanish.
//!
//! Hand-rolled (about 60 lines) rather than `meshopt`'s simplifier: that crate builds
//! meshoptimizer's C++ with a C++ compiler in every Rust build, for a page that only
//! needs a bounded, fast reduction.

use std::collections::HashMap;
use std::collections::hash_map::Entry;

use nalgebra::Vector3;

/// The geometric error allowed when a mesh is drawn on a page \[m\]: every drawn point is
/// within this distance of the mesh file's surface. 1.5 mm is about one pixel when a 1 m
/// robot fills the page's 800 px view. On example-robot-data's Panda it removes little:
/// 136 588 triangles as read, 127 193 kept over its 19 meshes, visual and collision (its
/// `simulate` page's scene JSON, 2026-12-21): most of its triangles are larger than the
/// 0.87 mm cubes, so few vertices share one. Issue 18's frame budget on that page is not
/// met (`KNOWN_SLOW` in browser-tests/replay.test.mjs).
pub const MESH_TOLERANCE: f64 = 1.5e-3;

/// A mesh after [`cluster`].
#[derive(Debug, Clone, PartialEq)]
pub struct Clustered {
    /// The merged vertices (those that some kept triangle uses) \[m\].
    pub vertices: Vec<Vector3<f64>>,
    /// The kept triangles, in the input's winding.
    pub triangles: Vec<[u32; 3]>,
}

/// Clusters the vertices into cubes of side `tolerance / √3`, so that every point of the
/// result is within `tolerance` of the input's surface (see the module's error bound).
/// Cubes are aligned with the vertices' lower bounding-box corner. A `tolerance` that is
/// not positive and finite returns the mesh unchanged (less its unused vertices).
pub fn cluster(vertices: &[Vector3<f64>], triangles: &[[u32; 3]], tolerance: f64) -> Clustered {
    let h = tolerance / 3f64.sqrt();
    let mut min = Vector3::repeat(f64::INFINITY);
    for v in vertices {
        min = min.inf(v);
    }
    // The cube of each vertex (or the vertex itself when there is no clustering).
    let cube = |i: usize| -> [i64; 3] {
        if h > 0.0 && h.is_finite() {
            let c = (vertices[i] - min) / h;
            [c.x as i64, c.y as i64, c.z as i64]
        } else {
            [i as i64, 0, 0]
        }
    };
    // Cluster ids in order of first use by a kept triangle, with the sums for the means.
    let mut ids: HashMap<[i64; 3], u32> = HashMap::new();
    let mut sums: Vec<(Vector3<f64>, u32)> = Vec::new();
    let mut of_vertex: Vec<Option<u32>> = vec![None; vertices.len()];
    let mut id =
        |i: u32, ids: &mut HashMap<[i64; 3], u32>, sums: &mut Vec<(Vector3<f64>, u32)>| -> u32 {
            let i = i as usize;
            if let Some(k) = of_vertex[i] {
                return k;
            }
            let k = match ids.entry(cube(i)) {
                Entry::Occupied(e) => *e.get(),
                Entry::Vacant(e) => {
                    sums.push((Vector3::zeros(), 0));
                    *e.insert((sums.len() - 1) as u32)
                }
            };
            sums[k as usize].0 += vertices[i];
            sums[k as usize].1 += 1;
            of_vertex[i] = Some(k);
            k
        };
    let mut seen = std::collections::HashSet::new();
    let mut kept = Vec::with_capacity(triangles.len());
    for t in triangles {
        let c = t.map(|i| id(i, &mut ids, &mut sums));
        if c[0] == c[1] || c[1] == c[2] || c[0] == c[2] {
            continue;
        }
        // One key per oriented triangle: rotated so that its smallest corner comes first.
        let r = (0..3).min_by_key(|&k| c[k]).unwrap_or(0);
        let key = [c[r], c[(r + 1) % 3], c[(r + 2) % 3]];
        if seen.insert(key) {
            kept.push(c);
        }
    }
    // Keep only the clusters that a kept triangle uses, renumbered in order.
    let mut renumber = vec![u32::MAX; sums.len()];
    let mut out = Vec::new();
    for t in &mut kept {
        for k in t.iter_mut() {
            let slot = &mut renumber[*k as usize];
            if *slot == u32::MAX {
                let (sum, n) = sums[*k as usize];
                out.push(sum / f64::from(n));
                *slot = (out.len() - 1) as u32;
            }
            *k = *slot;
        }
    }
    Clustered {
        vertices: out,
        triangles: kept,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A UV sphere of radius `r`: `n` rings and `2n` segments.
    fn sphere(r: f64, n: u32) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
        let mut v = Vec::new();
        let seg = 2 * n;
        for i in 0..=n {
            let th = std::f64::consts::PI * f64::from(i) / f64::from(n);
            for j in 0..seg {
                let ph = std::f64::consts::TAU * f64::from(j) / f64::from(seg);
                v.push(r * Vector3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()));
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

    #[test]
    fn every_drawn_point_is_within_the_tolerance_of_the_original_surface() {
        let (v, t) = sphere(0.05, 60);
        let tol = 1e-2;
        let c = cluster(&v, &t, tol);
        assert!(
            c.triangles.len() < t.len() / 4,
            "{} of {}",
            c.triangles.len(),
            t.len()
        );
        assert!(c.triangles.len() > 50);
        // Sample each kept triangle at its corners, edge midpoints and centroid; the
        // distance to the nearest original triangle is at most the bound (module docs),
        // plus f64 rounding.
        let tri = |t: &[u32; 3], vs: &[Vector3<f64>]| t.map(|i| vs[i as usize]);
        let mut worst: f64 = 0.0;
        for k in &c.triangles {
            let [a, b, cc] = tri(k, &c.vertices);
            for p in [
                a,
                b,
                cc,
                (a + b) / 2.0,
                (b + cc) / 2.0,
                (a + cc) / 2.0,
                (a + b + cc) / 3.0,
            ] {
                let d = t
                    .iter()
                    .map(|o| {
                        let [x, y, z] = tri(o, &v);
                        to_triangle(p, x, y, z)
                    })
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(d);
            }
        }
        assert!(worst <= tol * (1.0 + 1e-9), "{worst}");
        // Not vacuous: the merged vertices left the surface (the means of points on a
        // sphere lie inside it; 0.33 mm here, the bound being the worst case).
        assert!(worst > 1e-5, "{worst}");
    }

    #[test]
    fn winding_is_kept_and_no_triangle_is_repeated() {
        let (v, t) = sphere(1.0, 30);
        let c = cluster(&v, &t, 0.2);
        // Outward normals stay outward: the winding of a kept triangle is its source's.
        let mut outward = 0;
        for k in &c.triangles {
            let [a, b, cc] = k.map(|i| c.vertices[i as usize]);
            if (b - a).cross(&(cc - a)).dot(&(a + b + cc)) > 0.0 {
                outward += 1;
            }
        }
        assert!(
            outward * 100 >= c.triangles.len() * 95,
            "{outward} of {}",
            c.triangles.len()
        );
        let mut keys: Vec<[u32; 3]> = c
            .triangles
            .iter()
            .map(|k| {
                let r = (0..3).min_by_key(|&i| k[i]).unwrap();
                [k[r], k[(r + 1) % 3], k[(r + 2) % 3]]
            })
            .collect();
        let n = keys.len();
        keys.sort_unstable();
        keys.dedup();
        assert_eq!(keys.len(), n);
        // Every vertex is used.
        let mut used = vec![false; c.vertices.len()];
        c.triangles
            .iter()
            .flatten()
            .for_each(|&i| used[i as usize] = true);
        assert!(used.iter().all(|&u| u));
    }

    #[test]
    fn a_mesh_coarser_than_the_cubes_is_unchanged() {
        // A unit cube's 8 corners are 1 m apart: with 1 mm cubes nothing merges.
        let v: Vec<Vector3<f64>> = (0..8)
            .map(|i| Vector3::new(f64::from(i & 1), f64::from((i >> 1) & 1), f64::from(i >> 2)))
            .collect();
        let t = vec![[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6]];
        let c = cluster(&v, &t, 1e-3);
        assert_eq!(c.triangles.len(), 4);
        for (k, o) in c.triangles.iter().zip(&t) {
            for j in 0..3 {
                assert_eq!(c.vertices[k[j] as usize], v[o[j] as usize]);
            }
        }
        // No tolerance: unchanged too.
        assert_eq!(cluster(&v, &t, 0.0).triangles.len(), 4);
    }
}
