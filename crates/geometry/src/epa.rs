//! EPA (the expanding polytope algorithm): the penetration depth and direction of two
//! overlapping convex cores, grown from the GJK simplex that holds the origin
//! ([`crate::gjk`]), allocation-free (fixed-size storage on the stack). It stops on a
//! certified gap between the nearest face's plane distance (a lower bound of the depth)
//! and the support value along its normal (an upper bound): [`EPA_TOLERANCE`].

use nalgebra::Vector3;

use crate::gjk::{
    DUPLICATE, Signed, Simplex, Support, Vertex, support_difference, triangle_weights,
};

type V = Vector3<f64>;

/// EPA's certified gap \[m\]: looser than GJK's, as EPA refines a curved surface by
/// splitting faces (the sagitta of a face of angle t on radius r is r t² / 8), so each
/// decade costs more vertices; still far under the crate's 1e-6 m.
pub(crate) const EPA_TOLERANCE: f64 = 1.0e-10;

/// EPA storage: polytope vertices and faces at most (an iteration adds one vertex and
/// at most `2 * (vertices - 2)` faces live on a closed triangulated polytope).
const EPA_VERTICES: usize = 68;
const EPA_FACES: usize = 2 * EPA_VERTICES;
/// Horizon edges at most in one EPA step.
const EPA_EDGES: usize = 3 * EPA_VERTICES;

/// A face of the EPA polytope: vertex indices (counter-clockwise seen from outside),
/// outward unit normal and distance of its plane from the origin.
#[derive(Debug, Clone, Copy)]
struct Face {
    i: [u16; 3],
    normal: V,
    dist: f64,
    live: bool,
}

/// Grows GJK's simplex `s` into `verts` up to a tetrahedron around the origin (new
/// vertices from supports along axes, then around the segment, then on the triangle's
/// side that sees the origin); returns the vertex count (below 4 when the Minkowski
/// difference is flat at the origin: touching).
fn tetrahedron(
    a: &Support<'_>,
    b: &Support<'_>,
    s: &Simplex,
    verts: &mut [Vertex; EPA_VERTICES],
) -> usize {
    let mut nv = s.n;
    verts[..nv].copy_from_slice(&s.v[..nv]);
    // Grow the simplex to a tetrahedron around the origin.
    let axes = [V::x(), V::y(), V::z(), -V::x(), -V::y(), -V::z()];
    let scale = verts[0].w.norm().max(1e-3);
    if nv == 1 {
        for u in &axes {
            let w = support_difference(a, b, u);
            if (w.w - verts[0].w).norm() > DUPLICATE * scale {
                verts[1] = w;
                nv = 2;
                break;
            }
        }
    }
    if nv == 2 {
        let d = verts[1].w - verts[0].w;
        let helper = if d.x.abs() < 0.6 * d.norm() {
            V::x()
        } else {
            V::y()
        };
        let e1 = d.cross(&helper).normalize();
        let e2 = d.cross(&e1).normalize();
        for k in 0..6 {
            let angle = std::f64::consts::PI * k as f64 / 3.0;
            let u = e1 * angle.cos() + e2 * angle.sin();
            let w = support_difference(a, b, &u);
            if (w.w - verts[0].w).cross(&d).norm() > DUPLICATE * scale * d.norm() {
                verts[2] = w;
                nv = 3;
                break;
            }
        }
    }
    if nv == 3 {
        let n = (verts[1].w - verts[0].w).cross(&(verts[2].w - verts[0].w));
        let up = support_difference(a, b, &n);
        let down = support_difference(a, b, &-n);
        let h_up = n.dot(&(up.w - verts[0].w));
        let h_down = -n.dot(&(down.w - verts[0].w));
        // The origin lies on the triangle's side toward the vertex that sees it: pick
        // the farther one (both bound a tetrahedron holding the origin when it is on
        // the triangle).
        let origin_side = -n.dot(&verts[0].w);
        verts[3] = if origin_side > 0.0 || (origin_side == 0.0 && h_up >= h_down) {
            up
        } else {
            down
        };
        nv = 4;
    }
    nv
}

/// EPA from the GJK simplex that holds the origin: the depth and direction of the
/// smallest translation separating A and B.
pub(crate) fn penetration(a: &Support<'_>, b: &Support<'_>, s: &Simplex) -> Signed {
    let mut verts = [s.v[0]; EPA_VERTICES];
    let mut nv = tetrahedron(a, b, s, &mut verts);
    if nv < 4 {
        return touching(&verts[0]);
    }
    let mut faces = [Face {
        i: [0, 0, 0],
        normal: V::zeros(),
        dist: 0.0,
        live: false,
    }; EPA_FACES];
    let mut nf = 0;
    // Orient the tetrahedron's faces outward.
    let centroid = (verts[0].w + verts[1].w + verts[2].w + verts[3].w) / 4.0;
    for [i, j, k] in [[0u16, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]] {
        match make_face(&verts, [i, j, k], &centroid) {
            Some(f) => {
                faces[nf] = f;
                nf += 1;
            }
            None => return touching(&verts[0]),
        }
    }
    let mut edges = [(0u16, 0u16); EPA_EDGES];
    // The nearest face's distance is a lower bound of the depth that only grows as the
    // polytope grows; a drop means round-off broke the polytope (seen on cylinders once
    // faces are ~1e-4 m across): then the last sound face is the answer, with its gap.
    let mut sound: Option<(Face, f64)> = None;
    loop {
        let mut best = usize::MAX;
        for (f, face) in faces[..nf].iter().enumerate() {
            if face.live && (best == usize::MAX || face.dist < faces[best].dist) {
                best = f;
            }
        }
        if best == usize::MAX {
            return touching(&verts[0]);
        }
        let face = faces[best];
        if let Some((last, gap)) = sound
            && face.dist < last.dist - EPA_TOLERANCE
        {
            return on_face(&verts, &last, gap);
        }
        let w = support_difference(a, b, &face.normal);
        let upper = w.w.dot(&face.normal);
        let gap = upper - face.dist;
        if gap <= EPA_TOLERANCE || nv == EPA_VERTICES {
            return on_face(&verts, &face, gap);
        }
        sound = Some((face, gap));
        // Remove the faces that see w; the boundary of the hole is the horizon.
        let mut ne = 0;
        let mut overflow = false;
        for f in faces[..nf].iter_mut() {
            if !f.live || f.normal.dot(&(w.w - verts[f.i[0] as usize].w)) <= 0.0 {
                continue;
            }
            f.live = false;
            for e in [(f.i[0], f.i[1]), (f.i[1], f.i[2]), (f.i[2], f.i[0])] {
                // An edge shared by two removed faces appears once each way: cancel.
                if let Some(k) = edges[..ne].iter().position(|&x| x == (e.1, e.0)) {
                    edges[k] = edges[ne - 1];
                    ne -= 1;
                } else if ne < EPA_EDGES {
                    edges[ne] = e;
                    ne += 1;
                } else {
                    overflow = true;
                }
            }
        }
        if overflow {
            return on_face(&verts, &face, gap);
        }
        verts[nv] = w;
        let new = nv as u16;
        nv += 1;
        // Compact the face list, then add the new faces.
        let mut kept = 0;
        for f in 0..nf {
            if faces[f].live {
                faces[kept] = faces[f];
                kept += 1;
            }
        }
        nf = kept;
        if nf + ne > EPA_FACES {
            return on_face(&verts, &face, gap);
        }
        for &(i, j) in &edges[..ne] {
            // Outward: the horizon edge keeps its orientation from the removed face.
            match make_face_oriented(&verts, [i, j, new]) {
                Some(f) if f.dist >= face.dist - EPA_TOLERANCE => {
                    faces[nf] = f;
                    nf += 1;
                }
                // A sliver whose normal is round-off, or a face nearer than the one
                // split (the polytope is no longer convex): stop on the sound face.
                _ => return on_face(&verts, &face, gap),
            }
        }
    }
}

/// A face with its normal turned away from `inside`.
fn make_face(verts: &[Vertex], mut i: [u16; 3], inside: &V) -> Option<Face> {
    let (a, b, c) = (
        verts[i[0] as usize].w,
        verts[i[1] as usize].w,
        verts[i[2] as usize].w,
    );
    let n = (b - a).cross(&(c - a));
    if n.dot(&(a - inside)) < 0.0 {
        i.swap(1, 2);
    }
    make_face_oriented(verts, i)
}

/// A face whose vertex order already gives the outward normal.
fn make_face_oriented(verts: &[Vertex], i: [u16; 3]) -> Option<Face> {
    let (a, b, c) = (
        verts[i[0] as usize].w,
        verts[i[1] as usize].w,
        verts[i[2] as usize].w,
    );
    let n = (b - a).cross(&(c - a));
    let len = n.norm();
    if len <= 0.0 || len.is_nan() {
        return None;
    }
    let normal = n / len;
    Some(Face {
        i,
        normal,
        dist: normal.dot(&a),
        live: true,
    })
}

/// The answer on EPA's nearest face: the origin's projection onto it (inside the face,
/// which is the polytope's nearest), by the same Voronoi-region weights as GJK's.
fn on_face(verts: &[Vertex], face: &Face, gap: f64) -> Signed {
    let [x, y, z] = face.i.map(|k| verts[k as usize]);
    let (weights, _) = triangle_weights(&x.w, &y.w, &z.w);
    let on_a = x.a * weights[0] + y.a * weights[1] + z.a * weights[2];
    // B's witness is read along the face normal from A's, so that `on_b - on_a` is
    // exactly `normal * dist` (the faces' normals and the witnesses' direction differ by
    // the angle the gap leaves, `sqrt(2 gap / r)` on a curved part; B's point is then
    // `|dist|` times that angle off its surface, under 1e-6 m here).
    let on_b = on_a - face.normal * face.dist;
    Signed {
        dist: -face.dist,
        on_a,
        on_b,
        normal: face.normal,
        gap: gap.max(0.0),
    }
}

/// Cores that touch at one point with no room for a polytope (flat contact, depth 0).
fn touching(v: &Vertex) -> Signed {
    Signed {
        dist: 0.0,
        on_a: v.a,
        on_b: v.b,
        normal: V::x(),
        gap: 0.0,
    }
}
