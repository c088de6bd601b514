//! The robot model: a tree of links and joints, as read from a URDF.
//!
//! A [`Robot`] is built once (see [`crate::urdf`]) and never changed by an algorithm.
//! Links and joints are addressed by the newtypes [`LinkId`] and [`JointId`], indices into
//! [`Robot::links`] and [`Robot::joints`] in file order.

use std::fmt;
use std::path::PathBuf;

use nalgebra::{Isometry3, Matrix3, Unit, Vector3};

use crate::error::{Error, Result};

/// Index of a link in [`Robot::links`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub usize);

/// Index of a joint in [`Robot::joints`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub usize);

/// The type of a joint, as in the URDF `type` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, with limits.
    Revolute,
    /// Rotation about the axis, unlimited; one angle, like a revolute joint.
    Continuous,
    /// Translation along the axis.
    Prismatic,
    /// No motion.
    Fixed,
    /// Six degrees of freedom; not supported on a chain.
    Floating,
    /// Motion in the plane normal to the axis; not supported on a chain.
    Planar,
    /// Three rotations; not supported on a chain.
    Spherical,
}

impl JointKind {
    /// The URDF spelling.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
            JointKind::Floating => "floating",
            JointKind::Planar => "planar",
            JointKind::Spherical => "spherical",
        }
    }

    /// Whether the joint has exactly one degree of freedom (revolute, continuous, prismatic).
    pub fn is_one_dof(self) -> bool {
        matches!(
            self,
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
        )
    }
}

impl fmt::Display for JointKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Joint limits, present when the URDF has a `<limit>` element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Lower position limit [rad or m].
    pub lower: f64,
    /// Upper position limit [rad or m].
    pub upper: f64,
    /// Maximum effort [N m or N].
    pub effort: f64,
    /// Maximum velocity [rad/s or m/s].
    pub velocity: f64,
}

/// A joint whose position follows another's: `q = multiplier * q_leader + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    /// The joint followed.
    pub leader: JointId,
    /// Gain [-].
    pub multiplier: f64,
    /// Offset [rad or m].
    pub offset: f64,
}

/// A joint of the tree.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Its URDF name.
    pub name: String,
    /// Its type.
    pub kind: JointKind,
    /// The parent link.
    pub parent: LinkId,
    /// The child link.
    pub child: LinkId,
    /// `pose_parent_joint`: the joint frame in the parent link's frame (URDF `<origin>`).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame (URDF `<axis>`, default (1, 0, 0), normalised).
    pub axis: Unit<Vector3<f64>>,
    /// Position, effort and velocity limits, if the URDF gives them.
    pub limit: Option<Limit>,
    /// Mimic relation, if any.
    pub mimic: Option<Mimic>,
    /// Viscous damping from `<dynamics damping>` [N m s/rad or N s/m] (0 when absent).
    pub damping: f64,
    /// Coulomb friction from `<dynamics friction>` [N m or N] (0 when absent).
    pub friction: f64,
    /// Line of the `<joint>` element in the source (0 when unknown).
    pub line: u32,
}

/// Mass properties of a link, in the link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the link frame \[m\].
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, in link-frame axes [kg m^2] (the
    /// URDF tensor rotated by the inertial origin's `rpy`).
    pub inertia: Matrix3<f64>,
}

/// Where a mesh file lives.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshSource {
    /// The URI as written in the URDF.
    pub uri: String,
    /// The resolved file path, or `None` when no package path resolved it.
    pub path: Option<PathBuf>,
}

/// A collision or visual shape, as the URDF describes it (the geometry crate turns these
/// into collision shapes).
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A box with full side lengths \[m\], centred on its origin.
    Box {
        /// Side lengths x, y, z \[m\].
        size: Vector3<f64>,
    },
    /// A cylinder along the origin's z axis, centred on its origin.
    Cylinder {
        /// Radius \[m\].
        radius: f64,
        /// Length \[m\].
        length: f64,
    },
    /// A capsule along the origin's z axis (URDF extension some files use).
    Capsule {
        /// Radius \[m\].
        radius: f64,
        /// Length of the cylindrical part \[m\].
        length: f64,
    },
    /// A sphere centred on its origin.
    Sphere {
        /// Radius \[m\].
        radius: f64,
    },
    /// A mesh file with a per-axis scale.
    Mesh {
        /// Where the file is.
        source: MeshSource,
        /// Scale per axis [-] (a single URDF value applies to all three).
        scale: Vector3<f64>,
    },
}

/// A shape placed in a link's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// The element's optional name.
    pub name: Option<String>,
    /// `pose_link_shape`: the shape's frame in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub shape: Shape,
}

/// A link of the tree.
#[derive(Debug, Clone)]
pub struct Link {
    /// Its URDF name.
    pub name: String,
    /// The joint whose child it is (`None` for the root).
    pub parent_joint: Option<JointId>,
    /// The joints whose parent it is, in file order.
    pub child_joints: Vec<JointId>,
    /// Mass properties, if the URDF gives an `<inertial>`.
    pub inertial: Option<Inertial>,
    /// Collision shapes.
    pub collisions: Vec<Geometry>,
    /// Visual shapes.
    pub visuals: Vec<Geometry>,
    /// Line of the `<link>` element in the source (0 when unknown).
    pub line: u32,
}

/// Something suspicious in a URDF that still loads (an implausible inertia, a massless
/// moving link, a limit with lower > upper, a mesh no package path resolves).
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// The source file.
    pub file: String,
    /// Line of the element (0 when unknown).
    pub line: u32,
    /// `link 'x'` or `joint 'y'`.
    pub element: String,
    /// What is odd.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}: {}: {}",
            self.file, self.line, self.element, self.message
        )
    }
}

/// A robot: a tree of links connected by joints.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The URDF robot name.
    pub name: String,
    /// Where it was read from (a path, or `<string>`).
    pub source: String,
    /// Links in file order.
    pub links: Vec<Link>,
    /// Joints in file order.
    pub joints: Vec<Joint>,
    /// The one link without a parent joint.
    pub root: LinkId,
    /// Loadable but suspicious content.
    pub warnings: Vec<Warning>,
}

impl Robot {
    /// The link with this name.
    ///
    /// # Errors
    /// [`Error::UnknownLink`] if there is none.
    pub fn link_id(&self, name: &str) -> Result<LinkId> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .map(LinkId)
            .ok_or_else(|| Error::UnknownLink {
                file: self.source.clone(),
                name: name.to_owned(),
            })
    }

    /// The joint with this name.
    ///
    /// # Errors
    /// [`Error::UnknownJoint`] if there is none.
    pub fn joint_id(&self, name: &str) -> Result<JointId> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .map(JointId)
            .ok_or_else(|| Error::UnknownJoint {
                file: self.source.clone(),
                name: name.to_owned(),
            })
    }

    /// The link behind an id.
    pub fn link(&self, id: LinkId) -> &Link {
        &self.links[id.0]
    }

    /// The joint behind an id.
    pub fn joint(&self, id: JointId) -> &Joint {
        &self.joints[id.0]
    }

    /// Whether `ancestor` lies on the path from the root to `link` (a link is its own
    /// ancestor).
    pub fn is_ancestor(&self, ancestor: LinkId, link: LinkId) -> bool {
        let mut cur = link;
        loop {
            if cur == ancestor {
                return true;
            }
            match self.links[cur.0].parent_joint {
                Some(j) => cur = self.joints[j.0].parent,
                None => return false,
            }
        }
    }

    /// Total mass of all links \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.links
            .iter()
            .filter_map(|l| l.inertial.map(|i| i.mass))
            .sum()
    }
}
