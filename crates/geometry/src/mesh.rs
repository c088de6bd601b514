//! Mesh files → cleaned triangle lists (through `mesh-loader`: STL binary/ASCII, OBJ,
//! COLLADA), with degenerate triangles dropped and counted.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use parry3d::math::Vector;

use crate::convert;
use crate::error::{Error, Result};

/// A triangle is degenerate when twice its area is below this fraction of its longest
/// edge squared, i.e. its height is under a millionth of its longest edge \[-\]. Such
/// slivers carry no surface f32 can resolve, and they give undefined normals.
pub const DEGENERATE_TRIANGLE_RATIO: f32 = 1e-6;

/// Vertices and triangles ready for parry, plus what was dropped.
#[derive(Debug, Clone)]
pub(crate) struct TriangleSoup {
    pub vertices: Vec<Vector>,
    pub triangles: Vec<[u32; 3]>,
    /// Triangles dropped as degenerate.
    pub dropped: usize,
}

/// Reads a mesh file, scales it per axis and cleans it (see [`clean`]).
pub(crate) fn load(path: &Path, scale: &Vector3<f64>, element: &str) -> Result<TriangleSoup> {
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
                .map(|v| convert::mesh_vertex_to_glam(*v, scale)),
        );
        triangles.extend(
            mesh.faces
                .iter()
                .map(|f| [f[0] + base, f[1] + base, f[2] + base]),
        );
    }
    clean(vertices, triangles, path, element)
}

/// Checks vertices (finite) and indices (in range) and drops degenerate triangles
/// ([`DEGENERATE_TRIANGLE_RATIO`]).
///
/// # Errors
/// [`Error::NonFiniteVertex`], [`Error::BadTriangle`], or [`Error::EmptyMesh`] when no
/// triangle is left.
pub(crate) fn clean(
    vertices: Vec<Vector>,
    triangles: Vec<[u32; 3]>,
    path: &Path,
    element: &str,
) -> Result<TriangleSoup> {
    if let Some(index) = vertices.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFiniteVertex {
            path: path.to_path_buf(),
            element: element.to_owned(),
            index,
        });
    }
    let mut kept = Vec::with_capacity(triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        if tri.iter().any(|&i| i as usize >= vertices.len()) {
            return Err(Error::BadTriangle {
                path: path.to_path_buf(),
                element: element.to_owned(),
                triangle: t,
            });
        }
        let [a, b, c] = tri.map(|i| vertices[i as usize]);
        let longest = (b - a)
            .length_squared()
            .max((c - b).length_squared())
            .max((a - c).length_squared());
        let twice_area = (b - a).cross(c - a).length();
        if longest > 0.0 && twice_area > DEGENERATE_TRIANGLE_RATIO * longest {
            kept.push(*tri);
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
        vertices,
        triangles: kept,
        dropped,
    })
}

/// The placeholder path of in-memory meshes in errors.
pub(crate) fn in_memory_path() -> PathBuf {
    PathBuf::from("<triangles>")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32, y: f32, z: f32) -> Vector {
        Vector::new(x, y, z)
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
        let err = clean(vec![v(f32::NAN, 0.0, 0.0)], vec![], Path::new("m.stl"), "o");
        assert!(matches!(err, Err(Error::NonFiniteVertex { index: 0, .. })));
        let err = clean(
            vec![v(0.0, 0.0, 0.0)],
            vec![[0, 0, 0]],
            Path::new("m.stl"),
            "o",
        );
        assert!(matches!(err, Err(Error::EmptyMesh { .. })));
    }
}
