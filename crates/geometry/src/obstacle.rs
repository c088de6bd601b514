//! Obstacles: primitives or triangle meshes (possibly non-convex), each with a pose in
//! the chain's base frame.

use std::path::PathBuf;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d::shape::{Ball, Capsule, Cuboid, Cylinder, SharedShape, TriMesh};

use crate::bvh::MeshBvh;
use crate::convert;
use crate::error::{Error, Result};
use crate::mesh;
use crate::scene::Warning;
use crate::shape::{positive, y_to_z};

/// The shape of an obstacle, in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub enum ObstacleShape {
    /// A box with full side lengths \[m\], centred on the obstacle frame.
    Box {
        /// Side lengths x, y, z \[m\].
        size: Vector3<f64>,
    },
    /// A sphere centred on the obstacle frame.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// A cylinder along the obstacle frame's z axis, centred on it.
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
    },
    /// A capsule along the obstacle frame's z axis, centred on it.
    Capsule {
        /// Radius \[m\].
        radius: f64,
        /// Length of the cylindrical part \[m\].
        length: f64,
    },
    /// A mesh file (STL, OBJ, DAE), scaled per axis; need not be convex or closed.
    Mesh {
        /// The file.
        path: PathBuf,
        /// Scale per axis \[-\].
        scale: Vector3<f64>,
    },
    /// An in-memory triangle mesh; need not be convex or closed.
    Triangles {
        /// Vertices in the obstacle frame \[m\].
        vertices: Vec<Point3<f64>>,
        /// Vertex indices of each triangle.
        triangles: Vec<[u32; 3]>,
    },
}

impl ObstacleShape {
    /// A UV sphere mesh of `radius` \[m\] with `stacks` ≥ 2 latitude bands and `slices` ≥ 3
    /// longitude segments: `2 slices (stacks - 1)` triangles, outward-facing, every
    /// vertex on the sphere. Used for benchmarks and tests (a mesh whose exact distance
    /// is known to within its chord error `radius (1 - cos(pi / stacks))`).
    ///
    /// # Examples
    /// ```
    /// use geometry::ObstacleShape;
    /// let ObstacleShape::Triangles { vertices, triangles } = ObstacleShape::uv_sphere(0.5, 10, 20)
    /// else {
    ///     unreachable!()
    /// };
    /// assert_eq!(triangles.len(), 2 * 20 * 9);
    /// assert!(vertices.iter().all(|v| (v.coords.norm() - 0.5).abs() < 1e-12));
    /// ```
    pub fn uv_sphere(radius: f64, stacks: u32, slices: u32) -> ObstacleShape {
        let stacks = stacks.max(2);
        let slices = slices.max(3);
        let mut vertices = vec![Point3::new(0.0, 0.0, radius)];
        for i in 1..stacks {
            let theta = std::f64::consts::PI * f64::from(i) / f64::from(stacks);
            for j in 0..slices {
                let phi = std::f64::consts::TAU * f64::from(j) / f64::from(slices);
                vertices.push(Point3::new(
                    radius * theta.sin() * phi.cos(),
                    radius * theta.sin() * phi.sin(),
                    radius * theta.cos(),
                ));
            }
        }
        let south = u32::try_from(vertices.len()).expect("a sphere mesh fits u32 indices");
        vertices.push(Point3::new(0.0, 0.0, -radius));
        let ring = |i: u32, j: u32| 1 + (i - 1) * slices + j % slices;
        let mut triangles = Vec::new();
        for j in 0..slices {
            triangles.push([0, ring(1, j), ring(1, j + 1)]);
        }
        for i in 1..stacks - 1 {
            for j in 0..slices {
                let (a, b) = (ring(i, j), ring(i, j + 1));
                let (c, d) = (ring(i + 1, j), ring(i + 1, j + 1));
                triangles.push([a, c, d]);
                triangles.push([a, d, b]);
            }
        }
        for j in 0..slices {
            triangles.push([south, ring(stacks - 1, j + 1), ring(stacks - 1, j)]);
        }
        ObstacleShape::Triangles {
            vertices,
            triangles,
        }
    }
}

/// An obstacle: a named shape placed in the chain's base frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Its name (for errors and reports).
    pub name: String,
    /// Its shape.
    pub shape: ObstacleShape,
    /// Position of its frame in the base frame \[m\].
    pub xyz: Vector3<f64>,
    /// Orientation of its frame relative to the base, URDF roll-pitch-yaw
    /// (R = Rz(yaw) Ry(pitch) Rx(roll)) \[rad\].
    pub rpy: Vector3<f64>,
}

impl Obstacle {
    /// An obstacle at the base origin, unrotated.
    pub fn new(name: impl Into<String>, shape: ObstacleShape) -> Self {
        Obstacle {
            name: name.into(),
            shape,
            xyz: Vector3::zeros(),
            rpy: Vector3::zeros(),
        }
    }

    /// The same obstacle placed at `xyz` \[m\] with URDF `rpy` \[rad\].
    pub fn at(mut self, xyz: Vector3<f64>, rpy: Vector3<f64>) -> Self {
        self.xyz = xyz;
        self.rpy = rpy;
        self
    }

    /// `pose_base_obstacle`.
    ///
    /// # Errors
    /// [`Error::NonFinitePose`] naming the obstacle for a NaN or infinite `xyz`/`rpy`.
    pub fn pose(&self) -> Result<Isometry3<f64>> {
        for (v, what) in [(&self.xyz, "xyz"), (&self.rpy, "rpy")] {
            if v.iter().any(|x| !x.is_finite()) {
                return Err(Error::NonFinitePose {
                    obstacle: self.name.clone(),
                    what,
                });
            }
        }
        Ok(Isometry3::from_parts(
            Translation3::from(self.xyz),
            // nalgebra applies roll, then pitch, then yaw: Rz(yaw) Ry(pitch) Rx(roll).
            UnitQuaternion::from_euler_angles(self.rpy.x, self.rpy.y, self.rpy.z),
        ))
    }
}

/// An obstacle ready for queries.
#[derive(Clone)]
pub(crate) struct ObstacleEntry {
    pub name: String,
    /// `pose_base_obstacle` (f64, as given): where [`crate::Distances::new`] starts.
    pub pose_base_obstacle: Isometry3<f64>,
    /// `pose_obstacle_shape`: the turn from the obstacle frame to parry's shape frame
    /// (parry's cylinders run along y), identity for the other shapes.
    pub pose_obstacle_shape: Isometry3<f64>,
    pub shape: SharedShape,
    /// Triangles of a mesh obstacle (0 for primitives).
    pub triangles: usize,
    /// The crate's own hierarchy of a mesh obstacle's triangles (f64, mesh frame).
    pub bvh: Option<MeshBvh>,
}

impl std::fmt::Debug for ObstacleEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObstacleEntry")
            .field("name", &self.name)
            .field("pose_base_obstacle", &self.pose_base_obstacle)
            .field("triangles", &self.triangles)
            .finish_non_exhaustive()
    }
}

fn trimesh(
    soup: mesh::TriangleSoup,
    path: PathBuf,
    element: &str,
) -> Result<(SharedShape, MeshBvh)> {
    let vertices: Vec<_> = soup
        .vertices
        .iter()
        .map(|&v| convert::vector_from_glam(v))
        .collect();
    let bvh = MeshBvh::new(&vertices, &soup.triangles);
    // `TriMesh::new` builds parry's BVH once; it only fails on an empty index list,
    // which `mesh::clean` already turned into `EmptyMesh`.
    let shape = TriMesh::new(soup.vertices, soup.triangles)
        .map(SharedShape::new)
        .map_err(|_| Error::EmptyMesh {
            path,
            element: element.to_owned(),
        })?;
    Ok((shape, bvh))
}

/// Builds the parry shape of an obstacle.
pub(crate) fn build(obstacle: &Obstacle, warnings: &mut Vec<Warning>) -> Result<ObstacleEntry> {
    let element = format!("obstacle '{}'", obstacle.name);
    let pose_base_obstacle = obstacle.pose()?;
    let mut pose_obstacle_shape = Isometry3::identity();
    let mut triangles = 0;
    let mut bvh = None;
    let mut note_dropped = |path: &std::path::Path, dropped: usize| {
        if dropped > 0 {
            warnings.push(Warning {
                element: element.clone(),
                message: format!(
                    "{}: dropped {dropped} degenerate triangle(s)",
                    path.display()
                ),
            });
        }
    };
    let shape = match &obstacle.shape {
        ObstacleShape::Box { size } => {
            for (value, what) in size.iter().zip(["box size x", "box size y", "box size z"]) {
                positive(&element, what, *value)?;
            }
            SharedShape::new(Cuboid::new(convert::vector_to_glam(&(size * 0.5))))
        }
        ObstacleShape::Sphere { radius } => {
            SharedShape::new(Ball::new(positive(&element, "sphere radius", *radius)?))
        }
        ObstacleShape::Cylinder { radius, length } => {
            let r = positive(&element, "cylinder radius", *radius)?;
            let l = positive(&element, "cylinder length", *length)?;
            pose_obstacle_shape = y_to_z();
            SharedShape::new(Cylinder::new(0.5 * l, r))
        }
        ObstacleShape::Capsule { radius, length } => {
            let r = positive(&element, "capsule radius", *radius)?;
            let l = positive(&element, "capsule length", *length)?;
            SharedShape::new(Capsule::new_z(0.5 * l, r))
        }
        ObstacleShape::Mesh { path, scale } => {
            for value in scale.iter() {
                positive(&element, "mesh scale", value.abs())?;
            }
            let soup = mesh::load(path, scale, &element)?;
            note_dropped(path, soup.dropped);
            triangles = soup.triangles.len();
            let (shape, tree) = trimesh(soup, path.clone(), &element)?;
            bvh = Some(tree);
            shape
        }
        ObstacleShape::Triangles {
            vertices,
            triangles: tris,
        } => {
            let path = mesh::in_memory_path();
            let vertices = vertices.iter().map(convert::point_to_glam).collect();
            let soup = mesh::clean(vertices, tris.clone(), &path, &element)?;
            note_dropped(&path, soup.dropped);
            triangles = soup.triangles.len();
            let (shape, tree) = trimesh(soup, path, &element)?;
            bvh = Some(tree);
            shape
        }
    };
    Ok(ObstacleEntry {
        name: obstacle.name.clone(),
        pose_base_obstacle,
        pose_obstacle_shape,
        shape,
        triangles,
        bvh,
    })
}
