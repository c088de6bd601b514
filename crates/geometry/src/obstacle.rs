//! Obstacles: primitives or triangle meshes (possibly non-convex), each with a pose in
//! the chain's base frame.

use std::path::PathBuf;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::bvh::MeshBvh;
use crate::error::{Error, Result};
use crate::mesh::{self, Topology};
use crate::shape::{self, Convex, Primitive};
use crate::warning::Warning;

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
    /// A mesh file (STL, OBJ, DAE), scaled per axis; need not be convex or closed. A
    /// closed convex mesh is a solid (a link inside it penetrates); any other mesh is a
    /// surface.
    Mesh {
        /// The file.
        path: PathBuf,
        /// Scale per axis \[-\].
        scale: Vector3<f64>,
    },
    /// An in-memory triangle mesh; need not be convex or closed (as for `Mesh`).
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

/// The query geometry of an obstacle.
#[derive(Debug, Clone)]
pub(crate) enum ObstacleGeometry {
    /// A convex primitive (box, sphere, cylinder, capsule).
    Convex(Convex),
    /// A triangle mesh.
    Mesh(MeshObstacle),
}

/// A mesh obstacle ready for queries.
#[derive(Debug, Clone)]
pub(crate) struct MeshObstacle {
    /// The crate's own hierarchy of its triangles (f64, mesh frame).
    pub bvh: MeshBvh,
    /// Number of triangles after cleaning.
    pub triangles: usize,
    /// A closed convex mesh is a solid: its vertices, for the penetration depth (EPA on
    /// their hull); `None` for a surface (open, or closed but not convex).
    pub solid: Option<Vec<Vector3<f64>>>,
}

/// An obstacle ready for queries.
#[derive(Debug, Clone)]
pub(crate) struct ObstacleEntry {
    pub name: String,
    /// `pose_base_obstacle` (f64, as given): where [`crate::Distances::new`] starts.
    pub pose_base_obstacle: Isometry3<f64>,
    pub geometry: ObstacleGeometry,
}

impl ObstacleEntry {
    /// Number of triangles (0 for a primitive).
    pub(crate) fn triangles(&self) -> usize {
        match &self.geometry {
            ObstacleGeometry::Mesh(m) => m.triangles,
            ObstacleGeometry::Convex(_) => 0,
        }
    }
}

/// A mesh obstacle from a cleaned soup: its topology decides whether it has an inside.
fn mesh_obstacle(
    mut soup: mesh::TriangleSoup,
    path: &std::path::Path,
    element: &str,
    warnings: &mut Vec<Warning>,
) -> MeshObstacle {
    if soup.dropped > 0 {
        warnings.push(Warning {
            element: element.to_owned(),
            message: format!(
                "{}: dropped {} degenerate triangle(s)",
                path.display(),
                soup.dropped
            ),
        });
    }
    let topology = mesh::topology(&mut soup);
    if topology == Topology::ClosedNonConvex {
        warnings.push(Warning {
            element: element.to_owned(),
            message: format!(
                "{}: closed but not one convex solid: treated as a surface (a link \
                 wholly inside it reports its positive distance to the surface); split \
                 it into convex meshes to model its inside",
                path.display()
            ),
        });
    }
    let bvh = MeshBvh::new(
        &soup.vertices,
        &soup.triangles,
        topology == Topology::ClosedConvex,
    );
    let solid = (topology == Topology::ClosedConvex).then(|| {
        let mut used = vec![false; soup.vertices.len()];
        for t in &soup.triangles {
            for &i in t {
                used[i as usize] = true;
            }
        }
        soup.vertices
            .iter()
            .zip(&used)
            .filter_map(|(v, u)| u.then_some(*v))
            .collect()
    });
    MeshObstacle {
        bvh,
        triangles: soup.triangles.len(),
        solid,
    }
}

/// Builds an obstacle's query geometry (primitives through [`shape::primitive`], the
/// builder link parts use too).
pub(crate) fn build(obstacle: &Obstacle, warnings: &mut Vec<Warning>) -> Result<ObstacleEntry> {
    let element = format!("obstacle '{}'", obstacle.name);
    let pose_base_obstacle = obstacle.pose()?;
    let geometry = match &obstacle.shape {
        ObstacleShape::Box { size } => {
            ObstacleGeometry::Convex(shape::primitive(&element, Primitive::Box(size))?)
        }
        ObstacleShape::Sphere { radius } => {
            ObstacleGeometry::Convex(shape::primitive(&element, Primitive::Sphere(*radius))?)
        }
        ObstacleShape::Cylinder { radius, length } => ObstacleGeometry::Convex(shape::primitive(
            &element,
            Primitive::Cylinder {
                radius: *radius,
                length: *length,
            },
        )?),
        ObstacleShape::Capsule { radius, length } => ObstacleGeometry::Convex(shape::primitive(
            &element,
            Primitive::Capsule {
                radius: *radius,
                length: *length,
            },
        )?),
        ObstacleShape::Mesh { path, scale } => {
            for value in scale.iter() {
                shape::positive(&element, "mesh scale", value.abs())?;
            }
            let soup = mesh::load(path, scale, &element)?;
            ObstacleGeometry::Mesh(mesh_obstacle(soup, path, &element, warnings))
        }
        ObstacleShape::Triangles {
            vertices,
            triangles,
        } => {
            let path = mesh::in_memory_path();
            let vertices = vertices.iter().map(|p| p.coords).collect();
            let soup = mesh::clean(vertices, triangles.clone(), &path, &element)?;
            ObstacleGeometry::Mesh(mesh_obstacle(soup, &path, &element, warnings))
        }
    };
    Ok(ObstacleEntry {
        name: obstacle.name.clone(),
        pose_base_obstacle,
        geometry,
    })
}
