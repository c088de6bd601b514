//! Obstacle outlines for drawing: the obstacle's vertices in the base frame (mesh
//! vertices as loaded and scaled; primitives sampled on their surface). Plots project
//! them and draw their convex hull; no query uses them.

use nalgebra::Point3;

use crate::error::Result;
use crate::mesh;
use crate::obstacle::{Obstacle, ObstacleShape};

/// Samples around a circle of a sampled primitive \[-\].
const RING: usize = 32;

/// Points on the obstacle's surface in the base frame \[m\] (see the module docs).
///
/// # Errors
/// As [`Obstacle::pose`], and mesh loading errors naming the file.
///
/// # Examples
/// ```
/// use geometry::{obstacle_vertices, Obstacle, ObstacleShape};
/// use nalgebra::Vector3;
/// let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.1 })
///     .at(Vector3::new(1.0, 0.0, 0.0), Vector3::zeros());
/// let v = obstacle_vertices(&ball).unwrap();
/// assert!(v.iter().all(|p| ((p - nalgebra::Point3::new(1.0, 0.0, 0.0)).norm() - 0.1).abs() < 1e-12));
/// ```
pub fn obstacle_vertices(obstacle: &Obstacle) -> Result<Vec<Point3<f64>>> {
    let pose = obstacle.pose()?;
    let ring = |radius: f64, z: f64| {
        (0..RING).map(move |k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / RING as f64;
            Point3::new(radius * a.cos(), radius * a.sin(), z)
        })
    };
    let local: Vec<Point3<f64>> = match &obstacle.shape {
        ObstacleShape::Box { size } => {
            let h = size / 2.0;
            (0..8)
                .map(|i| {
                    let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
                    Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
                })
                .collect()
        }
        ObstacleShape::Sphere { radius } => {
            let mut v = Vec::new();
            for j in 1..8 {
                let polar = std::f64::consts::PI * j as f64 / 8.0;
                v.extend(ring(radius * polar.sin(), radius * polar.cos()));
            }
            v.push(Point3::new(0.0, 0.0, *radius));
            v.push(Point3::new(0.0, 0.0, -radius));
            // Put the equator first so a projection along z shows the full circle.
            v.extend(ring(*radius, 0.0));
            v
        }
        ObstacleShape::Cylinder { radius, length } | ObstacleShape::Capsule { radius, length } => {
            let h = length / 2.0;
            let mut v: Vec<Point3<f64>> = ring(*radius, -h).chain(ring(*radius, h)).collect();
            if matches!(obstacle.shape, ObstacleShape::Capsule { .. }) {
                v.push(Point3::new(0.0, 0.0, h + radius));
                v.push(Point3::new(0.0, 0.0, -h - radius));
            }
            v
        }
        ObstacleShape::Mesh { path, scale } => {
            mesh::load(path, scale, &format!("obstacle '{}'", obstacle.name))?
                .vertices
                .iter()
                .map(|v| Point3::from(*v))
                .collect()
        }
        ObstacleShape::Triangles { vertices, .. } => vertices.clone(),
    };
    Ok(local.into_iter().map(|p| pose * p).collect())
}
