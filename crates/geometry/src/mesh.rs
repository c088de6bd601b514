//! Mesh files → cleaned, welded triangle lists in f64 (through `mesh-loader`: STL
//! binary/ASCII, OBJ, COLLADA), with degenerate triangles dropped and counted, and the
//! topology an obstacle needs to have an inside: whether the surface is closed (every
//! edge shared by exactly two triangles, in opposite directions), its orientation, and
//! whether the solid it bounds is convex.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::convert;
use crate::error::{Error, Result};
use crate::weld::Welder;

type V = Vector3<f64>;

/// A triangle is degenerate when twice its area is below this fraction of its longest
/// edge squared, i.e. its height is under a millionth of its longest edge \[-\]. Such
/// slivers carry no surface, and they give undefined normals.
pub const DEGENERATE_TRIANGLE_RATIO: f64 = 1e-6;

/// A closed mesh is convex when, across every edge, the far corner of the neighbouring
/// triangle is not above this triangle's plane by more than this fraction of the mesh's
/// size \[-\] (coplanar triangles, as on a subdivided box face, count as convex; the
/// vertices of an STL are f32, ~6e-8 relative).
const CONVEX_TOLERANCE: f64 = 1e-9;

/// Vertices and triangles, welded (equal coordinates share one vertex) and cleaned.
#[derive(Debug, Clone)]
pub(crate) struct TriangleSoup {
    pub vertices: Vec<V>,
    pub triangles: Vec<[u32; 3]>,
    /// Triangles dropped as degenerate.
    pub dropped: usize,
}

/// A mesh file's triangles as the distance queries read them: scaled, welded, degenerate
/// triangles dropped (for viewers, which must show the geometry the queries see).
#[derive(Debug, Clone)]
pub struct MeshTriangles {
    /// Distinct vertices, scaled, in the mesh file's frame \[m\].
    pub vertices: Vec<V>,
    /// Vertex indices of each kept triangle, in the file's winding.
    pub triangles: Vec<[u32; 3]>,
    /// Triangles dropped as degenerate ([`DEGENERATE_TRIANGLE_RATIO`]).
    pub dropped: usize,
}

/// Reads a mesh file (STL, OBJ, COLLADA) through `mesh-loader` with the same cleaning as
/// the link and obstacle shapes: scaled per axis by `scale` \[-\], welded, degenerate
/// triangles dropped. `element` names the URDF or scenario element for errors.
///
/// # Errors
/// [`Error::MeshRead`] (I/O or parse error naming the file), [`Error::NonFiniteVertex`],
/// [`Error::BadTriangle`], [`Error::EmptyMesh`].
pub fn read_mesh(path: &Path, scale: &V, element: &str) -> Result<MeshTriangles> {
    let soup = load(path, scale, element)?;
    Ok(MeshTriangles {
        vertices: soup.vertices,
        triangles: soup.triangles,
        dropped: soup.dropped,
    })
}

/// Reads a mesh file, scales it per axis and cleans it (see [`clean`]).
pub(crate) fn load(path: &Path, scale: &V, element: &str) -> Result<TriangleSoup> {
    let read_error = |source| Error::MeshRead {
        path: path.to_path_buf(),
        element: element.to_owned(),
        source,
    };
    // Read the bytes ourselves so a missing file is an io::Error naming the file, whatever
    // mesh-loader does with it.
    let bytes = std::fs::read(path).map_err(read_error)?;
    let scene = mesh_loader::Loader::default()
        .load_from_slice(&bytes, path)
        .map_err(read_error)?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for mesh in &scene.meshes {
        let base = u32::try_from(vertices.len()).map_err(|_| Error::EmptyMesh {
            path: path.to_path_buf(),
            element: element.to_owned(),
        })?;
        vertices.extend(
            mesh.vertices
                .iter()
                .map(|v| convert::mesh_vertex(*v, scale)),
        );
        triangles.extend(
            mesh.faces
                .iter()
                .map(|f| [f[0] + base, f[1] + base, f[2] + base]),
        );
    }
    clean(vertices, triangles, path, element)
}

/// Checks vertices (finite) and indices (in range), welds vertices with equal
/// coordinates (STL files repeat each corner per triangle) and drops degenerate
/// triangles ([`DEGENERATE_TRIANGLE_RATIO`]).
///
/// # Errors
/// [`Error::NonFiniteVertex`], [`Error::BadTriangle`], or [`Error::EmptyMesh`] when no
/// triangle is left.
pub(crate) fn clean(
    vertices: Vec<V>,
    triangles: Vec<[u32; 3]>,
    path: &Path,
    element: &str,
) -> Result<TriangleSoup> {
    if let Some(index) = vertices
        .iter()
        .position(|v| !v.iter().all(|x| x.is_finite()))
    {
        return Err(Error::NonFiniteVertex {
            path: path.to_path_buf(),
            element: element.to_owned(),
            index,
        });
    }
    // Weld: one index per distinct coordinate triple (-0.0 and 0.0 are one point).
    let mut weld = Welder::with_capacity(vertices.len());
    let index: Vec<u32> = vertices.iter().map(|v| weld.index(v)).collect();
    let welded = weld.into_vertices();
    let mut kept = Vec::with_capacity(triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        if tri.iter().any(|&i| i as usize >= vertices.len()) {
            return Err(Error::BadTriangle {
                path: path.to_path_buf(),
                element: element.to_owned(),
                triangle: t,
            });
        }
        let tri = tri.map(|i| index[i as usize]);
        let [a, b, c] = tri.map(|i| welded[i as usize]);
        let longest = (b - a)
            .norm_squared()
            .max((c - b).norm_squared())
            .max((a - c).norm_squared());
        let twice_area = (b - a).cross(&(c - a)).norm();
        if longest > 0.0 && twice_area > DEGENERATE_TRIANGLE_RATIO * longest {
            kept.push(tri);
        }
    }
    if kept.is_empty() {
        return Err(Error::EmptyMesh {
            path: path.to_path_buf(),
            element: element.to_owned(),
        });
    }
    let dropped = triangles.len() - kept.len();
    Ok(TriangleSoup {
        vertices: welded,
        triangles: kept,
        dropped,
    })
}

/// What a mesh's topology allows.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Topology {
    /// Not a closed oriented surface: only a surface, no inside.
    Open,
    /// Closed and consistently oriented, but the solid is not convex.
    ClosedNonConvex,
    /// Closed, consistently oriented, one piece, and convex: a convex solid. The
    /// triangles were turned outward if they were not.
    ClosedConvex,
}

/// The topology of a welded soup; turns the triangles outward (positive enclosed
/// volume) when the surface is closed.
pub(crate) fn topology(soup: &mut TriangleSoup) -> Topology {
    // Directed edges: each must have its reverse exactly once.
    let mut directed: HashMap<(u32, u32), u32> = HashMap::with_capacity(3 * soup.triangles.len());
    for (t, tri) in soup.triangles.iter().enumerate() {
        for k in 0..3 {
            let e = (tri[k], tri[(k + 1) % 3]);
            if directed.insert(e, t as u32).is_some() {
                return Topology::Open; // an edge used twice the same way
            }
        }
    }
    if directed
        .keys()
        .any(|&(a, b)| !directed.contains_key(&(b, a)))
    {
        return Topology::Open;
    }
    // Orientation: the enclosed volume (divergence theorem) must be positive.
    let volume: f64 = soup
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| soup.vertices[i as usize]);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    let size = soup
        .vertices
        .iter()
        .fold(0.0f64, |m, v| m.max(v.amax()))
        .max(f64::MIN_POSITIVE);
    if volume.abs() <= CONVEX_TOLERANCE * size * size * size {
        // Closed but enclosing nothing (two faces back to back): only a surface.
        return Topology::Open;
    }
    if volume < 0.0 {
        for t in &mut soup.triangles {
            t.swap(1, 2);
        }
        directed = directed
            .into_iter()
            .map(|((a, b), t)| ((b, a), t))
            .collect();
    }
    // One piece: every triangle reached from the first across shared edges.
    let n = soup.triangles.len();
    let mut reached = vec![false; n];
    let mut stack = vec![0usize];
    reached[0] = true;
    while let Some(t) = stack.pop() {
        let tri = soup.triangles[t];
        for k in 0..3 {
            let other = directed[&(tri[(k + 1) % 3], tri[k])] as usize;
            if !reached[other] {
                reached[other] = true;
                stack.push(other);
            }
        }
    }
    if reached.iter().any(|r| !r) {
        return Topology::ClosedNonConvex;
    }
    // Local convexity at every edge (a closed connected surface convex at every edge
    // bounds a convex solid).
    for tri in &soup.triangles {
        let [a, b, c] = tri.map(|i| soup.vertices[i as usize]);
        let normal = (b - a).cross(&(c - a)).normalize();
        for k in 0..3 {
            let other = soup.triangles[directed[&(tri[(k + 1) % 3], tri[k])] as usize];
            let far = other
                .iter()
                .find(|&&i| i != tri[k] && i != tri[(k + 1) % 3])
                .expect("a non-degenerate neighbour has a third corner");
            if normal.dot(&(soup.vertices[*far as usize] - a)) > CONVEX_TOLERANCE * size {
                return Topology::ClosedNonConvex;
            }
        }
    }
    Topology::ClosedConvex
}

/// The placeholder path of in-memory meshes in errors.
pub(crate) fn in_memory_path() -> PathBuf {
    PathBuf::from("<triangles>")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> V {
        V::new(x, y, z)
    }

    /// A zero-area and a repeated-vertex triangle are dropped, a proper one kept.
    #[test]
    fn drops_degenerate_triangles() {
        let vertices = vec![
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(0.0, 1.0, 0.0),
            v(2.0, 0.0, 0.0),
        ];
        let soup = clean(
            vertices,
            vec![[0, 1, 2], [0, 1, 3], [1, 1, 2]],
            Path::new("x"),
            "obstacle 'o'",
        )
        .unwrap();
        assert_eq!(soup.triangles, vec![[0, 1, 2]]);
        assert_eq!(soup.dropped, 2);
    }

    /// Out-of-range indices and NaN vertices are typed errors.
    #[test]
    fn rejects_bad_input() {
        let err = clean(
            vec![v(0.0, 0.0, 0.0)],
            vec![[0, 1, 2]],
            Path::new("m.stl"),
            "o",
        );
        assert!(matches!(err, Err(Error::BadTriangle { triangle: 0, .. })));
        let err = clean(vec![v(f64::NAN, 0.0, 0.0)], vec![], Path::new("m.stl"), "o");
        assert!(matches!(err, Err(Error::NonFiniteVertex { index: 0, .. })));
        let err = clean(
            vec![v(0.0, 0.0, 0.0)],
            vec![[0, 0, 0]],
            Path::new("m.stl"),
            "o",
        );
        assert!(matches!(err, Err(Error::EmptyMesh { .. })));
    }

    fn tetrahedron(apex: V) -> TriangleSoup {
        // Unwelded on purpose: each triangle has its own copies of its corners.
        let p = [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0), apex];
        let faces = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
        let vertices: Vec<V> = faces.iter().flat_map(|f| f.map(|i| p[i])).collect();
        let triangles = (0..4u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        clean(vertices, triangles, Path::new("t"), "o").unwrap()
    }

    /// A tetrahedron is closed and convex (welding joins its 12 corners into 4); turned
    /// inside out it is turned back; without a face it is open; two tetrahedra (two
    /// pieces) are closed but not one convex solid; a box with a dent is not convex.
    #[test]
    fn closed_convex_and_not() {
        let mut t = tetrahedron(v(0.0, 0.0, 1.0));
        assert_eq!(t.vertices.len(), 4);
        assert_eq!(topology(&mut t), Topology::ClosedConvex);
        let mut inverted = t.clone();
        for tri in &mut inverted.triangles {
            tri.swap(1, 2);
        }
        assert_eq!(topology(&mut inverted), Topology::ClosedConvex);
        assert_eq!(inverted.triangles, t.triangles);
        let mut open = t.clone();
        open.triangles.pop();
        assert_eq!(topology(&mut open), Topology::Open);
        let mut two = t.clone();
        let shift = two.vertices.len() as u32;
        two.vertices
            .extend(t.vertices.iter().map(|p| p + v(5.0, 0.0, 0.0)));
        two.triangles
            .extend(t.triangles.iter().map(|f| f.map(|i| i + shift)));
        assert_eq!(topology(&mut two), Topology::ClosedNonConvex);
        // An octahedron is convex; with its top apex pushed below the equator (a dent)
        // it is still closed but not convex.
        let octahedron = |top: f64| {
            let p = [
                v(1.0, 0.0, 0.0),
                v(0.0, 1.0, 0.0),
                v(-1.0, 0.0, 0.0),
                v(0.0, -1.0, 0.0),
                v(0.0, 0.0, top),
                v(0.0, 0.0, -1.0),
            ];
            let mut triangles = Vec::new();
            for k in 0..4u32 {
                triangles.push([k, (k + 1) % 4, 4]);
                triangles.push([(k + 1) % 4, k, 5]);
            }
            clean(p.to_vec(), triangles, Path::new("o"), "o").unwrap()
        };
        assert_eq!(topology(&mut octahedron(1.0)), Topology::ClosedConvex);
        // A triangle and its reverse: closed, but no volume: a surface.
        let mut sheet = clean(
            vec![v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)],
            vec![[0, 1, 2], [0, 2, 1]],
            Path::new("s"),
            "o",
        )
        .unwrap();
        assert_eq!(topology(&mut sheet), Topology::Open);
        assert_eq!(topology(&mut octahedron(-0.2)), Topology::ClosedNonConvex);
    }
}
