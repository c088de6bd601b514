//! The robot's and the obstacles' shapes for the page: URDF primitives as they are,
//! meshes read by the geometry crate's loader ([`geometry::read_mesh`]), simplified
//! within [`MESH_TOLERANCE`] ([`crate::decimate`]) and quantised, each file and scale
//! stored once.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use geometry::{Obstacle, ObstacleShape};
use kinematics::{Chain, Geometry, LinkId, Robot, Shape as UrdfShape};
use nalgebra::{Isometry3, Vector3};

use crate::decimate::{MESH_TOLERANCE, simplify};
use crate::encode::{QuantisedMesh, quantise};
use crate::error::{Error, Result};
use crate::scene::{self, Link, Shape, pose7};

/// The meshes of a scene, each (file, scale) read once.
#[derive(Debug, Default, Clone)]
pub(crate) struct MeshTable {
    meshes: Vec<QuantisedMesh>,
    index: HashMap<(PathBuf, [u64; 3]), usize>,
}

impl MeshTable {
    /// A table that starts with `meshes` (their indices kept), for a scene that adds to
    /// another's meshes.
    pub(crate) fn with_meshes(meshes: Vec<QuantisedMesh>) -> MeshTable {
        MeshTable {
            meshes,
            index: HashMap::new(),
        }
    }

    /// The index of the mesh file at `path` scaled by `scale`, reading it the first time.
    fn file(&mut self, path: &Path, scale: &Vector3<f64>, element: &str) -> Result<usize> {
        let key = (path.to_owned(), scale.map(f64::to_bits).into());
        if let Some(&i) = self.index.get(&key) {
            return Ok(i);
        }
        let mesh = geometry::read_mesh(path, scale, element).map_err(|source| Error::Geometry {
            source: Box::new(source),
        })?;
        let i = self.add(&mesh.vertices, &mesh.triangles);
        self.index.insert(key, i);
        Ok(i)
    }

    /// Adds an in-memory mesh, simplified within [`MESH_TOLERANCE`] ([`simplify`]).
    fn add(&mut self, vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> usize {
        let c = simplify(vertices, triangles, MESH_TOLERANCE, 0);
        let mut mesh = quantise(&c.vertices, &c.triangles);
        mesh.source_triangles = triangles.len();
        mesh.simplified_within = MESH_TOLERANCE;
        self.meshes.push(mesh);
        self.meshes.len() - 1
    }

    /// The meshes, in index order.
    pub(crate) fn into_meshes(self) -> Vec<QuantisedMesh> {
        self.meshes
    }
}

/// A primitive shape.
fn primitive(kind: &'static str, origin: &Isometry3<f64>) -> Shape {
    Shape {
        kind,
        origin: pose7(origin),
        size: None,
        radius: None,
        length: None,
        mesh: None,
    }
}

/// A URDF shape for the page; a mesh no package path resolved, or one that does not
/// read, is left out with a warning naming the link and the file (the page shows the
/// warnings: it is also for finding a broken URDF).
fn urdf_shape(
    g: &Geometry,
    element: &str,
    meshes: &mut MeshTable,
    warnings: &mut Vec<String>,
) -> Option<Shape> {
    let o = &g.origin;
    Some(match &g.shape {
        UrdfShape::Box { size } => Shape {
            size: Some(size.as_slice().try_into().expect("3 sides")),
            ..primitive("box", o)
        },
        UrdfShape::Sphere { radius } => Shape {
            radius: Some(*radius),
            ..primitive("sphere", o)
        },
        UrdfShape::Cylinder { radius, length } => Shape {
            radius: Some(*radius),
            length: Some(*length),
            ..primitive("cylinder", o)
        },
        UrdfShape::Capsule { radius, length } => Shape {
            radius: Some(*radius),
            length: Some(*length),
            ..primitive("capsule", o)
        },
        UrdfShape::Mesh { source, scale } => {
            let Some(path) = &source.path else {
                warnings.push(format!(
                    "{element}: mesh '{}' is not resolved by any package path: not drawn",
                    source.uri
                ));
                return None;
            };
            match meshes.file(path, scale, element) {
                Ok(i) => Shape {
                    mesh: Some(i),
                    ..primitive("mesh", o)
                },
                Err(e) => {
                    warnings.push(format!("{element}: {e}: not drawn"));
                    return None;
                }
            }
        }
    })
}

/// The links a page of `chain` draws, in the order of its frames' poses: the base, then
/// every link the chain carries.
pub(crate) fn drawn_links(chain: &Chain) -> Vec<LinkId> {
    let mut ids = vec![chain.base()];
    ids.extend(
        chain
            .carried_links()
            .iter()
            .copied()
            .filter(|l| *l != chain.base()),
    );
    ids
}

/// The links the page draws: the chain's base and every link it carries, in that order,
/// each with its visual shapes (its collision shapes where it has no visual) and its
/// collision shapes.
pub(crate) fn links(
    robot: &Robot,
    chain: &Chain,
    meshes: &mut MeshTable,
    warnings: &mut Vec<String>,
) -> (Vec<LinkId>, Vec<Link>) {
    let ids = drawn_links(chain);
    let links = ids
        .iter()
        .map(|id| {
            let link = &robot.links[id.0];
            let mut shapes = |list: &[Geometry], what: &str| -> Vec<Shape> {
                list.iter()
                    .enumerate()
                    .filter_map(|(k, g)| {
                        let element = format!("link '{}' {what} #{}", link.name, k + 1);
                        urdf_shape(g, &element, meshes, warnings)
                    })
                    .collect()
            };
            let collision = shapes(&link.collisions, "collision");
            let from_collision = link.visuals.is_empty();
            let visual = if from_collision {
                collision.clone()
            } else {
                shapes(&link.visuals, "visual")
            };
            Link {
                name: link.name.clone(),
                visual,
                visual_from_collision: from_collision,
                collision,
            }
        })
        .collect();
    (ids, links)
}

/// The obstacles, posed in the base frame.
///
/// # Errors
/// A non-finite pose, or a mesh that does not read (naming the obstacle and file).
pub(crate) fn obstacles(list: &[Obstacle], meshes: &mut MeshTable) -> Result<Vec<scene::Obstacle>> {
    let geo = |source| Error::Geometry {
        source: Box::new(source),
    };
    list.iter()
        .map(|o| {
            let pose = o.pose().map_err(geo)?;
            let element = format!("obstacle '{}'", o.name);
            let shape = match &o.shape {
                ObstacleShape::Box { size } => Shape {
                    size: Some(size.as_slice().try_into().expect("3 sides")),
                    ..primitive("box", &pose)
                },
                ObstacleShape::Sphere { radius } => Shape {
                    radius: Some(*radius),
                    ..primitive("sphere", &pose)
                },
                ObstacleShape::Cylinder { radius, length } => Shape {
                    radius: Some(*radius),
                    length: Some(*length),
                    ..primitive("cylinder", &pose)
                },
                ObstacleShape::Capsule { radius, length } => Shape {
                    radius: Some(*radius),
                    length: Some(*length),
                    ..primitive("capsule", &pose)
                },
                ObstacleShape::Mesh { path, scale } => Shape {
                    mesh: Some(meshes.file(path, scale, &element)?),
                    ..primitive("mesh", &pose)
                },
                ObstacleShape::Triangles {
                    vertices,
                    triangles,
                } => {
                    let v: Vec<Vector3<f64>> = vertices.iter().map(|p| p.coords).collect();
                    Shape {
                        mesh: Some(meshes.add(&v, triangles)),
                        ..primitive("mesh", &pose)
                    }
                }
            };
            Ok(scene::Obstacle {
                name: o.name.clone(),
                shape,
            })
        })
        .collect()
}
