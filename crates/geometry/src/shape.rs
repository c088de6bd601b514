//! Convex shapes in f64, and the one builder that turns a primitive description (box,
//! sphere, cylinder, capsule) or a point cloud (a link mesh, replaced by its convex
//! hull) into one: link parts and convex obstacles are built here the same way.
//!
//! Every link part is convex, so each (part, obstacle) query is a convex pair (exact
//! GJK/EPA, `gjk.rs`, or a closed form) or a convex part against a triangle mesh (the
//! walk of `bvh.rs`). A link mesh becomes the **convex hull** of its scaled vertices (a
//! convex proxy: distances to it are lower bounds of the true mesh's, exact where the
//! mesh is convex, as collision meshes usually are).

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use kinematics::{Geometry, LinkId, Shape};

use crate::bvh::CoreKind;
use crate::convert;
use crate::error::{Error, Result};
use crate::gjk::Support;
use crate::mesh;
use crate::warning::Warning;

type V = Vector3<f64>;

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

/// A convex shape in its own frame (cylinders and capsules along z, as in URDF).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Convex {
    /// A ball of `radius` \[m\] at the origin.
    Ball { radius: f64 },
    /// The points within `radius` of the segment from `-half` to `half` on z \[m\].
    Capsule { half: f64, radius: f64 },
    /// A solid cylinder of `radius`, from `-half` to `half` on z \[m\].
    Cylinder { half: f64, radius: f64 },
    /// A box with half extents `half` \[m\], centred.
    Cuboid { half: V },
    /// The convex hull of `vertices` \[m\] (hull vertices only).
    Hull { vertices: Vec<V> },
}

/// A primitive as the URDF or an obstacle describes it: full sizes \[m\].
#[derive(Debug, Clone, Copy)]
pub(crate) enum Primitive<'a> {
    Box(&'a V),
    Sphere(f64),
    Cylinder { radius: f64, length: f64 },
    Capsule { radius: f64, length: f64 },
}

/// Checks that a size is finite and positive.
pub(crate) fn positive(element: &str, what: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidSize {
            element: element.to_owned(),
            what,
            value,
        })
    }
}

/// The one primitive builder, for link parts and obstacles alike.
///
/// # Errors
/// [`Error::InvalidSize`] naming `element` for a size that is not finite and positive.
pub(crate) fn primitive(element: &str, p: Primitive<'_>) -> Result<Convex> {
    Ok(match p {
        Primitive::Box(size) => {
            for (value, what) in size.iter().zip(["box size x", "box size y", "box size z"]) {
                positive(element, what, *value)?;
            }
            Convex::Cuboid { half: size * 0.5 }
        }
        Primitive::Sphere(radius) => Convex::Ball {
            radius: positive(element, "sphere radius", radius)?,
        },
        Primitive::Cylinder { radius, length } => Convex::Cylinder {
            radius: positive(element, "cylinder radius", radius)?,
            half: 0.5 * positive(element, "cylinder length", length)?,
        },
        Primitive::Capsule { radius, length } => Convex::Capsule {
            radius: positive(element, "capsule radius", radius)?,
            half: 0.5 * positive(element, "capsule length", length)?,
        },
    })
}

/// The convex hull of `points` (parry3d-f64's quickhull), or `None` if they span no
/// volume.
pub(crate) fn hull(points: &[V]) -> Option<Convex> {
    if points.len() < 4 {
        return None;
    }
    let glam: Vec<_> = points.iter().map(convert::to_glam).collect();
    let (vertices, triangles) = parry3d_f64::transformation::try_convex_hull(&glam).ok()?;
    // A hull with volume has at least four triangles and a non-zero enclosed volume.
    let volume: f64 = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| convert::from_glam(vertices[i as usize]));
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum();
    let size = points.iter().fold(0.0f64, |m, v| m.max(v.amax()));
    if triangles.len() < 4 || volume.abs() <= 1e-12 * size.powi(3) {
        return None;
    }
    Some(Convex::Hull {
        vertices: vertices.into_iter().map(convert::from_glam).collect(),
    })
}

impl Convex {
    /// The rounding radius \[m\]: the shape is its core plus a ball of this radius.
    pub(crate) fn radius(&self) -> f64 {
        match self {
            Convex::Ball { radius } | Convex::Capsule { radius, .. } => *radius,
            _ => 0.0,
        }
    }

    /// The core, placed by `pose` (shape frame → the common frame).
    pub(crate) fn core(&self, pose: &Isometry3<f64>) -> Support<'_> {
        let t = pose.translation.vector;
        match self {
            Convex::Ball { .. } => Support::Point(t),
            Convex::Capsule { half, .. } => {
                let axis = pose.rotation * V::z() * *half;
                Support::Segment(t - axis, t + axis)
            }
            Convex::Cylinder { half, radius } => Support::Cylinder {
                centre: t,
                axis: pose.rotation * V::z(),
                half: *half,
                radius: *radius,
            },
            Convex::Cuboid { half }
                if pose.rotation == UnitQuaternion::identity() && t == V::zeros() =>
            {
                Support::AlignedBox(*half)
            }
            Convex::Cuboid { half } => Support::Box {
                centre: t,
                rotation: *pose.rotation.to_rotation_matrix().matrix(),
                half: *half,
            },
            Convex::Hull { vertices } => Support::Hull {
                rotation: *pose.rotation.to_rotation_matrix().matrix(),
                translation: t,
                vertices,
            },
        }
    }

    /// The largest distance from the shape frame's origin to a point of the shape \[m\].
    pub(crate) fn reach(&self) -> f64 {
        match self {
            Convex::Ball { radius } => *radius,
            Convex::Capsule { half, radius } => half + radius,
            Convex::Cylinder { half, radius } => half.hypot(*radius),
            Convex::Cuboid { half } => half.norm(),
            Convex::Hull { vertices } => vertices.iter().fold(0.0, |m, v| m.max(v.norm())),
        }
    }

    /// How the mesh walk treats it.
    pub(crate) fn core_kind(&self) -> CoreKind {
        match self {
            Convex::Ball { .. } => CoreKind::Ball,
            Convex::Capsule { .. } => CoreKind::Capsule,
            Convex::Cylinder { .. } => CoreKind::Cylinder,
            Convex::Cuboid { .. } | Convex::Hull { .. } => CoreKind::Polytope,
        }
    }
}

/// One convex part of a link's collision geometry.
#[derive(Debug, Clone)]
pub(crate) struct Part {
    /// `pose_link_part`: the URDF `<collision>` origin.
    pub pose_link_part: Isometry3<f64>,
    pub shape: Convex,
    pub kind: PartKind,
}

/// The collision shape of one link: its convex parts placed in the link frame.
#[derive(Debug, Clone)]
pub struct LinkShape {
    pub(crate) link: LinkId,
    pub(crate) name: String,
    pub(crate) moves: bool,
    pub(crate) parts: Vec<Part>,
    /// The broad phase's motion bound (see [`LinkShape::reach`]).
    pub(crate) reach: Option<Vec<f64>>,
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

    /// Per chain variable v, the most any point of the link's parts moves \[m\] per unit
    /// change of v [rad or m] (a revolute joint's arm to the farthest point, 1 for a
    /// prismatic one): the bound of the [`BroadPhase`](crate::BroadPhase). `None` when
    /// none is known (a prismatic joint between the link and a revolute one).
    pub fn reach(&self) -> Option<&[f64]> {
        self.reach.as_deref()
    }

    /// What each part was made from, in URDF order.
    pub fn part_kinds(&self) -> impl Iterator<Item = PartKind> + '_ {
        self.parts.iter().map(|p| p.kind)
    }
}

/// Builds the convex part of one `<collision>` element.
fn part(link_name: &str, geometry: &Geometry, warnings: &mut Vec<Warning>) -> Result<Part> {
    let element = format!("link '{link_name}'");
    let (shape, kind) = match &geometry.shape {
        Shape::Box { size } => (primitive(&element, Primitive::Box(size))?, PartKind::Box),
        Shape::Sphere { radius } => (
            primitive(&element, Primitive::Sphere(*radius))?,
            PartKind::Sphere,
        ),
        Shape::Cylinder { radius, length } => (
            primitive(
                &element,
                Primitive::Cylinder {
                    radius: *radius,
                    length: *length,
                },
            )?,
            PartKind::Cylinder,
        ),
        Shape::Capsule { radius, length } => (
            primitive(
                &element,
                Primitive::Capsule {
                    radius: *radius,
                    length: *length,
                },
            )?,
            PartKind::Capsule,
        ),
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
            let mut used = vec![false; soup.vertices.len()];
            for t in &soup.triangles {
                for &i in t {
                    used[i as usize] = true;
                }
            }
            let points: Vec<V> = soup
                .vertices
                .iter()
                .zip(&used)
                .filter_map(|(v, u)| u.then_some(*v))
                .collect();
            let shape = hull(&points).ok_or_else(|| Error::DegenerateHull {
                link: link_name.to_owned(),
                path: path.clone(),
            })?;
            (shape, PartKind::MeshHull)
        }
    };
    Ok(Part {
        pose_link_part: geometry.origin,
        shape,
        kind,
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
        reach: None,
    }))
}
