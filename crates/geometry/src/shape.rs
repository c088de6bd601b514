//! Collision shapes of links, from the URDF `<collision>` elements.
//!
//! Every part of a link is convex, so that each (part, obstacle) query is one parry
//! query that exists for any obstacle (support map against support map, or support map
//! against a triangle mesh): boxes, spheres, cylinders and capsules are used as
//! themselves; a mesh is replaced by the **convex hull** of its scaled vertices (a convex
//! proxy: distances to it are lower bounds of the true mesh's, exact where the mesh is
//! convex). Non-convex link meshes are therefore never queried against non-convex
//! obstacle meshes, a pair parry does not support for signed contacts.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d::math::Pose;
use parry3d::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Cylinder, SharedShape};

use kinematics::{Geometry, LinkId, Shape};

use crate::bvh::CoreKind;
use crate::convert;
use crate::error::{Error, Result};
use crate::mesh;
use crate::scene::Warning;

/// What a link part was made from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartKind {
    /// A URDF `<box>`.
    Box,
    /// A URDF `<sphere>`.
    Sphere,
    /// A URDF `<cylinder>`.
    Cylinder,
    /// A URDF `<capsule>`.
    Capsule,
    /// A URDF `<mesh>`, replaced by its convex hull.
    MeshHull,
}

/// One convex part of a link's collision geometry.
#[derive(Clone)]
pub(crate) struct Part {
    /// `pose_link_part` in parry's f32 form (the URDF origin, plus the turn that puts
    /// parry's y-axis cylinders on the URDF's z axis).
    pub pose_link_part: Pose,
    pub shape: SharedShape,
    pub kind: PartKind,
    /// The core of a round part (sphere, capsule, cylinder), for the mesh walk.
    pub core: Option<Core>,
}

/// The core of a round part: a segment (a point for a sphere) in the LINK frame, and a
/// radius. The part is the set of points within the radius of the segment (sphere,
/// capsule), or that set cut by the planes through the segment's ends normal to it
/// (cylinder).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Core {
    /// Segment start, link frame \[m\].
    pub a: Point3<f64>,
    /// Segment end, link frame \[m\] (equal to `a` for a sphere).
    pub b: Point3<f64>,
    /// Radius \[m\].
    pub radius: f64,
    pub kind: CoreKind,
}

impl std::fmt::Debug for Part {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Part")
            .field("kind", &self.kind)
            .field("pose_link_part", &self.pose_link_part)
            .finish_non_exhaustive()
    }
}

/// The collision shape of one link: its convex parts placed in the link frame.
#[derive(Debug, Clone)]
pub struct LinkShape {
    pub(crate) link: LinkId,
    pub(crate) name: String,
    pub(crate) moves: bool,
    pub(crate) parts: Vec<Part>,
}

impl LinkShape {
    /// The link.
    pub fn link(&self) -> LinkId {
        self.link
    }

    /// Its URDF name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Whether a chain joint moves it (`false`: rigid with the base, so never selected).
    pub fn moves(&self) -> bool {
        self.moves
    }

    /// What each part was made from, in URDF order.
    pub fn part_kinds(&self) -> impl Iterator<Item = PartKind> + '_ {
        self.parts.iter().map(|p| p.kind)
    }
}

/// Checks that a size is finite and positive.
pub(crate) fn positive(element: &str, what: &'static str, value: f64) -> Result<f32> {
    if value.is_finite() && value > 0.0 {
        Ok(convert::length_to_f32(value))
    } else {
        Err(Error::InvalidSize {
            element: element.to_owned(),
            what,
            value,
        })
    }
}

/// Parry cylinders run along their y axis, URDF ones along z: this turn (+90 deg about
/// x, taking y to z) goes between the shape frame and parry's.
pub(crate) fn y_to_z() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
    )
}

/// Builds the convex part of one `<collision>` element.
fn part(link_name: &str, geometry: &Geometry, warnings: &mut Vec<Warning>) -> Result<Part> {
    let element = format!("link '{link_name}'");
    let mut origin = geometry.origin;
    let segment = |half: f64| {
        (
            geometry.origin * Point3::new(0.0, 0.0, -half),
            geometry.origin * Point3::new(0.0, 0.0, half),
        )
    };
    let mut core = None;
    let (shape, kind) = match &geometry.shape {
        Shape::Box { size } => {
            let half = convert::vector_to_glam(&(size * 0.5));
            for (value, what) in size.iter().zip(["box size x", "box size y", "box size z"]) {
                positive(&element, what, *value)?;
            }
            (SharedShape::new(Cuboid::new(half)), PartKind::Box)
        }
        Shape::Sphere { radius } => {
            let r = positive(&element, "sphere radius", *radius)?;
            let (a, b) = segment(0.0);
            core = Some(Core {
                a,
                b,
                radius: *radius,
                kind: CoreKind::Ball,
            });
            (SharedShape::new(Ball::new(r)), PartKind::Sphere)
        }
        Shape::Cylinder { radius, length } => {
            let r = positive(&element, "cylinder radius", *radius)?;
            let l = positive(&element, "cylinder length", *length)?;
            origin *= y_to_z();
            let (a, b) = segment(0.5 * length);
            core = Some(Core {
                a,
                b,
                radius: *radius,
                kind: CoreKind::Cylinder,
            });
            (
                SharedShape::new(Cylinder::new(0.5 * l, r)),
                PartKind::Cylinder,
            )
        }
        Shape::Capsule { radius, length } => {
            let r = positive(&element, "capsule radius", *radius)?;
            let l = positive(&element, "capsule length", *length)?;
            let (a, b) = segment(0.5 * length);
            core = Some(Core {
                a,
                b,
                radius: *radius,
                kind: CoreKind::Capsule,
            });
            (
                SharedShape::new(Capsule::new_z(0.5 * l, r)),
                PartKind::Capsule,
            )
        }
        Shape::Mesh { source, scale } => {
            for value in scale.iter() {
                if !value.is_finite() || *value == 0.0 {
                    return Err(Error::InvalidSize {
                        element,
                        what: "mesh scale",
                        value: *value,
                    });
                }
            }
            let path = source.path.as_ref().ok_or_else(|| Error::UnresolvedMesh {
                link: link_name.to_owned(),
                uri: source.uri.clone(),
            })?;
            let soup = mesh::load(path, scale, &element)?;
            if soup.dropped > 0 {
                warnings.push(Warning {
                    element: element.clone(),
                    message: format!(
                        "{}: dropped {} degenerate triangle(s)",
                        path.display(),
                        soup.dropped
                    ),
                });
            }
            // Only the vertices of kept triangles shape the hull.
            let points: Vec<_> = soup
                .triangles
                .iter()
                .flatten()
                .map(|&i| soup.vertices[i as usize])
                .collect();
            let hull = ConvexPolyhedron::from_convex_hull(&points).ok_or_else(|| {
                Error::DegenerateHull {
                    link: link_name.to_owned(),
                    path: path.clone(),
                }
            })?;
            (SharedShape::new(hull), PartKind::MeshHull)
        }
    };
    Ok(Part {
        pose_link_part: convert::pose_to_glam(&origin),
        shape,
        kind,
        core,
    })
}

/// The shape of a link, or `None` if it has no `<collision>`.
pub(crate) fn link_shape(
    link: LinkId,
    name: &str,
    moves: bool,
    collisions: &[Geometry],
    warnings: &mut Vec<Warning>,
) -> Result<Option<LinkShape>> {
    if collisions.is_empty() {
        return Ok(None);
    }
    let parts = collisions
        .iter()
        .map(|g| part(name, g, warnings))
        .collect::<Result<Vec<_>>>()?;
    Ok(Some(LinkShape {
        link,
        name: name.to_owned(),
        moves,
        parts,
    }))
}
