//! The one error type of the kinematics crate.

use std::path::PathBuf;

/// Everything that can go wrong while loading a robot, extracting a chain or evaluating
/// kinematics. Every variant names the file (`file`: a path, or `<string>` for URDF text
/// given directly) and the element at fault, with its line where the XML gives one.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF file could not be read.
    #[error("cannot read URDF file {path}: {source}")]
    Io {
        /// The path that failed.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The text is not well-formed XML.
    #[error("{file}:{line}:{column}: malformed XML: {message}")]
    Xml {
        /// The file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column \[characters\].
        column: u32,
        /// What is wrong, in our words (not the XML parser's).
        message: String,
    },
    /// The document's root element is not `<robot>`.
    #[error("{file}:{line}: the root element is <{tag}>, not <robot>")]
    NotRobot {
        /// The file.
        file: String,
        /// Line of the root element.
        line: u32,
        /// Its tag.
        tag: String,
    },
    /// `<robot version="...">` names a URDF version urdfdom does not read (it reads 1.0 to
    /// 1.2).
    #[error(
        "{file}:{line}: robot: URDF version '{version}' is not supported (versions 1.0 to 1.2 are)"
    )]
    UnsupportedVersion {
        /// The file.
        file: String,
        /// Line of `<robot>`.
        line: u32,
        /// The version as written.
        version: String,
    },
    /// A required attribute is absent (a joint's `type`, a limit's `velocity`, a mass's
    /// `value`, ...).
    #[error("{file}:{line}: {element}: <{tag}> needs the attribute {attribute}")]
    MissingAttribute {
        /// The file.
        file: String,
        /// Line of the element that lacks it.
        line: u32,
        /// The link or joint it belongs to, e.g. `joint 'elbow'` (`joint #3` when the
        /// joint itself has no name).
        element: String,
        /// The element's tag, e.g. `limit`.
        tag: String,
        /// The attribute(s) wanted, e.g. `velocity`.
        attribute: &'static str,
    },
    /// A required child element is absent (a revolute joint's `<limit>`, an inertial's
    /// `<mass>`, a joint's `<parent>`, ...).
    #[error("{file}:{line}: {element}: <{tag}> needs a <{child}> element{why}")]
    MissingElement {
        /// The file.
        file: String,
        /// Line of the element that lacks it.
        line: u32,
        /// The link or joint it belongs to, e.g. `joint 'elbow'`.
        element: String,
        /// The element's tag, e.g. `joint`.
        tag: String,
        /// The child wanted, e.g. `limit`.
        child: &'static str,
        /// Why, starting with a space, or empty.
        why: &'static str,
    },
    /// An attribute whose text is not the number(s) it must be (`xyz="0.07, 0, -0.69"`,
    /// `lower="-1.57."`, four values where three belong, an unexpanded xacro expression).
    #[error(
        "{file}:{line}: {element}: <{tag}> {attribute}=\"{value}\" is not {expected}{}",
        crate::urdf::xacro_hint(value)
    )]
    BadValue {
        /// The file.
        file: String,
        /// Line of the element.
        line: u32,
        /// The link or joint it belongs to, e.g. `joint 'elbow'`.
        element: String,
        /// The element's tag, e.g. `origin`.
        tag: &'static str,
        /// The attribute, e.g. `xyz`.
        attribute: &'static str,
        /// The text as written (cut after 60 characters); the message adds a hint when it
        /// looks like an unexpanded xacro expression (`${...}`, `$(...)`).
        value: Box<str>,
        /// What it must be, e.g. `3 numbers`.
        expected: &'static str,
    },
    /// A joint `type` that is none of URDF's.
    #[error(
        "{file}:{line}: joint '{joint}': unknown type '{kind}' (expected revolute, continuous, prismatic, fixed, floating or planar)"
    )]
    UnknownJointType {
        /// The file.
        file: String,
        /// Line of the joint.
        line: u32,
        /// The joint.
        joint: String,
        /// The type as written.
        kind: String,
    },
    /// The robot has no `<link>`.
    #[error("{file}:{line}: robot: <robot> has no <link> element")]
    NoLinks {
        /// The file.
        file: String,
        /// Line of `<robot>`.
        line: u32,
    },
    /// Two links, two joints or two top-level materials share a name.
    #[error("{file}:{line}: duplicate {element} name '{name}' (first at line {first_line})")]
    DuplicateName {
        /// The file.
        file: String,
        /// `link`, `joint` or `material`.
        element: &'static str,
        /// The repeated name.
        name: String,
        /// Line of the second occurrence.
        line: u32,
        /// Line of the first occurrence.
        first_line: u32,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("{file}:{line}: joint '{joint}' names {role} link '{link}', which does not exist")]
    MissingLink {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link's name.
        link: String,
        /// Line of the joint.
        line: u32,
    },
    /// A link is the child of more than one joint.
    #[error(
        "{file}:{line}: link '{link}' is the child of joint '{joint}' and of joint '{other_joint}'"
    )]
    MultipleParents {
        /// The file.
        file: String,
        /// The link.
        link: String,
        /// The later joint.
        joint: String,
        /// The earlier joint.
        other_joint: String,
        /// Line of the later joint.
        line: u32,
    },
    /// More than one link has no parent joint: the links do not form one tree.
    #[error("{file}:{line}: the robot has several root links: {roots:?}")]
    MultipleRoots {
        /// The file.
        file: String,
        /// Line of the second root link.
        line: u32,
        /// The parentless links.
        roots: Vec<String>,
    },
    /// The joints form a cycle (a closed kinematic loop), which a URDF tree cannot hold.
    #[error("{file}:{line}: link '{link}' lies on a cycle of joints (URDF must be a tree)")]
    Cycle {
        /// The file.
        file: String,
        /// A link on the cycle.
        link: String,
        /// Line of that link.
        line: u32,
    },
    /// A joint axis of zero length.
    #[error("{file}:{line}: joint '{joint}' has a zero axis")]
    ZeroAxis {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// Line of the joint.
        line: u32,
    },
    /// A number that is NaN or infinite where a finite one is required.
    #[error("{file}:{line}: {element} '{name}': {field} is not finite")]
    NonFinite {
        /// The file.
        file: String,
        /// `link` or `joint`.
        element: &'static str,
        /// Its name.
        name: String,
        /// The attribute, e.g. `origin xyz`, `inertia ixx`, `limit lower`.
        field: String,
        /// Line of the element.
        line: u32,
    },
    /// Mimic joints that follow each other in a circle (a mimic whose leader is missing
    /// or does not move is dropped with a [`crate::Warning`] instead).
    #[error("{file}:{line}: joint '{joint}' mimics '{leader}': {reason}")]
    BadMimic {
        /// The file.
        file: String,
        /// The mimic joint.
        joint: String,
        /// The joint it names.
        leader: String,
        /// What is wrong.
        reason: &'static str,
        /// Line of the mimic joint.
        line: u32,
    },
    /// A link name the robot does not have.
    #[error("{file}: unknown link '{name}'")]
    UnknownLink {
        /// The file.
        file: String,
        /// The name asked for.
        name: String,
    },
    /// A joint name the robot does not have.
    #[error("{file}: unknown joint '{name}'")]
    UnknownJoint {
        /// The file.
        file: String,
        /// The name asked for.
        name: String,
    },
    /// The requested base link is not an ancestor of the requested tip link.
    #[error(
        "{file}: link '{base}' is not an ancestor of link '{tip}', so there is no chain from it to the tip"
    )]
    NotAncestor {
        /// The file.
        file: String,
        /// The base asked for.
        base: String,
        /// The tip asked for.
        tip: String,
    },
    /// A joint type the chain cannot move through (floating, planar, spherical).
    #[error(
        "{file}:{line}: joint '{joint}' on the chain is {kind}: only revolute, continuous, prismatic and fixed joints are supported on a chain"
    )]
    UnsupportedJoint {
        /// The file.
        file: String,
        /// The joint.
        joint: String,
        /// Its type.
        kind: &'static str,
        /// Line of the joint.
        line: u32,
    },
    /// A joint named among a chain's locked values that the chain cannot lock: a joint of
    /// the chain itself (its value is `q`), a mimic follower (its leader sets it), a joint
    /// with no single value (fixed, floating, planar, spherical), a joint not below the
    /// base (it moves nothing the chain carries), or a name given twice.
    #[error("{file}:{line}: joint '{joint}' cannot be locked on the chain {chain}: {reason}")]
    CannotLock {
        /// The file.
        file: String,
        /// Line of the joint.
        line: u32,
        /// The joint.
        joint: String,
        /// The chain, `base -> tip` (one string: the variant stays within clippy's
        /// error-size bound).
        chain: String,
        /// Why, e.g. `it mimics 'j1' (lock 'j1' instead)`.
        reason: String,
    },
    /// A link that the chain does not carry (not below the base).
    #[error("link '{link}' is not carried by the chain {base} -> {tip}")]
    LinkNotOnChain {
        /// The link.
        link: String,
        /// The chain's base.
        base: String,
        /// The chain's tip.
        tip: String,
    },
    /// An input of the wrong size or with a NaN or infinite entry (the one input check,
    /// [`numeric::check_vector`], every stage shares).
    #[error(transparent)]
    Input(#[from] numeric::InputError),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
