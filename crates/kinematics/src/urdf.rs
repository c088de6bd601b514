//! URDF → [`Robot`], read the way urdfdom 6 (the parser behind ROS and Pinocchio 4.1)
//! reads it: the XML as TinyXML2 reads it (`xml.rs`: no namespaces, prefixed names are
//! plain names), numbers as urdfdom's `strToDouble`, the first `<origin>`, `<axis>`,
//! `<limit>`, ... of an element counts, unknown elements and attributes are ignored, and
//! what urdfdom logs and loads anyway (an `<inertial>` it reads in part, a link whose
//! shapes it stops reading, a mimic that cannot be followed) loads here with a
//! [`Warning`] naming the part and its line. Everything urdfdom refuses is an [`Error`]
//! naming the file, the line and the element, in our own words. The rules, one per row
//! with its test, are the table in the crate's README.
//!
//! Where this reader differs from urdfdom on purpose (each stated at the place and in the
//! table): a zero axis, a nameless link and a link with two parents are errors; a
//! one-value mesh `scale` is a uniform scale; a `<capsule>` is read in URDF 1.0 too.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, SymmetricEigen, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::model::{
    Geometry, Inertial, Joint, JointId, JointKind, Limit, Link, LinkId, MeshSource, Mimic, Robot,
    Shape, Warning,
};
use crate::xml::{self, Node};

/// Environment variable with extra package roots (`:`-separated), searched after
/// [`LoadOptions::package_paths`] and before `ROS_PACKAGE_PATH`.
pub const PACKAGE_PATH_ENV: &str = "MULTIPOINT_PACKAGE_PATH";

/// Relative slack for the inertia triangle inequality `I1 + I2 >= I3` [-]: principal
/// moments come from an eigen-decomposition and from printed decimals.
const TRIANGLE_SLACK: f64 = 1e-6;

/// Longest attribute text quoted in an error or a warning [characters]: a hostile file
/// can hold megabytes in one attribute.
const QUOTE_LIMIT: usize = 60;

/// How to load a URDF.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Roots searched for `package://NAME/...` URIs: `ROOT/NAME/...`, or `ROOT/...` when
    /// ROOT itself is named NAME.
    pub package_paths: Vec<PathBuf>,
    /// Whether to also search [`PACKAGE_PATH_ENV`] and `ROS_PACKAGE_PATH`.
    pub use_environment: bool,
    /// Directory relative mesh URIs are resolved against when loading from a string
    /// (loading from a file uses the file's directory).
    pub base_dir: Option<PathBuf>,
}

impl LoadOptions {
    /// Options that search the environment's package paths as well as `paths`.
    pub fn with_package_paths(paths: Vec<PathBuf>) -> Self {
        LoadOptions {
            package_paths: paths,
            use_environment: true,
            base_dir: None,
        }
    }
}

impl Robot {
    /// Loads a URDF file.
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be read, and every error of
    /// [`Robot::from_urdf_str`], naming this file.
    pub fn from_urdf_file(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Robot> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        let file = path.display().to_string();
        let (text, latin1) = decode(bytes, &file)?;
        let mut options = options.clone();
        options.base_dir = Some(
            path.parent()
                .map(Path::to_owned)
                .unwrap_or_else(|| PathBuf::from(".")),
        );
        let mut robot = parse(&text, &file, &options)?;
        if latin1 {
            robot.warnings.insert(
                0,
                Warning {
                    file,
                    line: 1,
                    element: "robot".into(),
                    message: "the file is not UTF-8: its bytes are read as Latin-1 (TinyXML2 \
                              ignores encodings and passes bytes through)"
                        .into(),
                },
            );
        }
        Ok(robot)
    }

    /// Loads URDF text; errors name the file as `<string>`.
    ///
    /// What urdfdom tolerates loads, with a [`Warning`] for each part dropped: a second
    /// `<axis>` (or `<origin>`, `<limit>`, ...) in one element (the first counts), an
    /// `<inertial>` read in part (the link keeps what was read, as in urdfdom 6), a
    /// `<visual>` or `<collision>` that cannot be read (unknown geometry such as `plane`,
    /// a `<mesh>` without `filename`, a `scale` of four values: urdfdom stops reading the
    /// link's shapes there), a mimic on a joint that does not move, naming a joint that
    /// does not exist or does not move, or closing a circle (the joint then moves on its
    /// own, as in Pinocchio's default model), a DOCTYPE, text after a NUL byte, and
    /// left-over xacro elements.
    ///
    /// # Errors
    /// Malformed XML ([`Error::Xml`]); a root other than `<robot>`; missing required
    /// attributes or elements ([`Error::MissingAttribute`], [`Error::MissingElement`]);
    /// text that is not the numbers it must be ([`Error::BadValue`]); unknown joint types;
    /// duplicate names, missing links, several roots, cycles, zero axes, non-finite
    /// numbers and mimic circles; each names the element and its line.
    ///
    /// # Examples
    /// ```
    /// use kinematics::{LoadOptions, Robot};
    /// let robot = Robot::from_urdf_str(
    ///     r#"<robot name="r"><link name="a"/><link name="b"/>
    ///        <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
    ///        <axis xyz="0 0 2"/><axis xyz="1 0 0"/>
    ///        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    ///        </robot>"#,
    ///     &LoadOptions::default(),
    /// )
    /// .unwrap();
    /// assert_eq!(robot.joints[0].axis.z, 1.0); // the first axis, normalised
    /// assert!(robot.warnings[0].message.contains("second <axis>"));
    /// let e = Robot::from_urdf_str(
    ///     r#"<robot name="r"><link name="a"/><link name="b"/>
    ///        <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
    ///        <limit lower="-1" upper="1" effort="1"/></joint></robot>"#,
    ///     &LoadOptions::default(),
    /// )
    /// .unwrap_err();
    /// assert_eq!(
    ///     e.to_string(),
    ///     "<string>:3: joint 'j': <limit> needs the attribute velocity"
    /// );
    /// ```
    pub fn from_urdf_str(text: &str, options: &LoadOptions) -> Result<Robot> {
        parse(text, "<string>", options)
    }

    /// Loads URDF text that was read from `source` (a path, or any name): errors,
    /// warnings and [`Robot::source`] name it, as [`Robot::from_urdf_file`] names the
    /// file. For a caller that keeps the text (the Python bindings rebuild a pickled robot
    /// from it); relative mesh URIs resolve against [`LoadOptions::base_dir`].
    ///
    /// # Errors
    /// As [`Robot::from_urdf_str`], naming `source`.
    ///
    /// # Examples
    /// ```
    /// use kinematics::{LoadOptions, Robot};
    /// let e = Robot::from_urdf_text("<robot name='r'>\n<link/></robot>", "arm.urdf", &LoadOptions::default())
    ///     .unwrap_err();
    /// assert!(e.to_string().starts_with("arm.urdf:2: "), "{e}");
    /// ```
    pub fn from_urdf_text(text: &str, source: &str, options: &LoadOptions) -> Result<Robot> {
        parse(text, source, options)
    }
}

/// The text of a file's bytes, and whether they were not UTF-8. TinyXML2 reads bytes
/// and ignores any `encoding=`: UTF-8 (with or without a byte order mark) and ASCII read
/// as such; other bytes pass through into names and values, which here become the
/// Latin-1 characters of those bytes (one character per byte, so distinct names stay
/// distinct). UTF-16 text, which TinyXML2 cannot read (its NUL bytes end the text), is
/// refused with a message saying so.
fn decode(bytes: Vec<u8>, file: &str) -> Result<(String, bool)> {
    if bytes.starts_with(&[0xff, 0xfe]) || bytes.starts_with(&[0xfe, 0xff]) {
        return Err(Error::Xml {
            file: file.to_owned(),
            line: 1,
            column: 1,
            message: "UTF-16 text (TinyXML2, urdfdom's XML parser, reads UTF-8 only)".into(),
        });
    }
    match String::from_utf8(bytes) {
        Ok(text) => Ok((text, false)),
        Err(e) => Ok((
            e.into_bytes().iter().map(|&b| char::from(b)).collect(),
            true,
        )),
    }
}

/// 1-based line numbers of byte offsets (one pass over the text, then a binary search
/// per query, so that loading stays linear in the text).
struct LineIndex {
    newlines: Vec<usize>,
}

impl LineIndex {
    fn new(text: &str) -> Self {
        LineIndex {
            newlines: text
                .bytes()
                .enumerate()
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i)
                .collect(),
        }
    }

    fn line(&self, offset: usize) -> u32 {
        let line = self.newlines.partition_point(|&n| n < offset) + 1;
        u32::try_from(line).unwrap_or(u32::MAX)
    }

    /// Byte offset where 1-based `line` starts (the text's end past the last line).
    fn line_start(&self, line: u32, text_len: usize) -> usize {
        match line.checked_sub(2) {
            None => 0,
            Some(k) => self.newlines.get(k as usize).map_or(text_len, |&n| n + 1),
        }
    }
}

/// `value` for a message: cut after [`QUOTE_LIMIT`] characters, control characters
/// escaped.
fn quote(value: &str) -> String {
    let mut out: String = value
        .chars()
        .take(QUOTE_LIMIT)
        .flat_map(|c| {
            if c.is_control() {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect();
    if value.chars().count() > QUOTE_LIMIT {
        out.push_str("...");
    }
    out
}

/// A TinyXML2-level error located by line and column.
fn xml_error(text: &str, file: &str, e: &xml::XmlError) -> Error {
    let lines = LineIndex::new(text);
    let line = lines.line(e.offset);
    let start = lines.line_start(line, text.len());
    let column = text
        .get(start..e.offset.min(text.len()))
        .map_or(0, |s| s.chars().count());
    Error::Xml {
        file: file.to_owned(),
        line,
        column: u32::try_from(column + 1).unwrap_or(u32::MAX),
        message: e.message.clone(),
    }
}

fn parse(text: &str, file: &str, options: &LoadOptions) -> Result<Robot> {
    let doc = xml::parse(text).map_err(|e| xml_error(text, file, &e))?;
    let lines = LineIndex::new(text);
    let warnings = doc
        .notices
        .iter()
        .map(|notice| {
            let (offset, message) = match *notice {
                xml::Notice::CutAtNul(at) => (
                    at,
                    "text after a NUL character ignored (urdfdom reads up to the first NUL)",
                ),
                xml::Notice::Skipped(at) => (at, "DOCTYPE ignored (its entities are not expanded)"),
                xml::Notice::StrayClose(at) => (
                    at,
                    "text after a closing tag at the top level ignored (TinyXML2 stops there)",
                ),
            };
            Warning {
                file: file.to_owned(),
                line: lines.line(offset),
                element: "robot".into(),
                message: message.into(),
            }
        })
        .collect();
    Reader::new(text, file, options, warnings).robot(&doc)
}

/// The URDF version a file declares (`<robot version="x.y">`, 1.0 when absent); urdfdom
/// reads 1.0 to 1.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Version(u32, u32);

/// The link or joint an element belongs to, for messages: `link 'a'`, `joint 'j'`.
struct Owner<'a> {
    element: &'static str,
    name: &'a str,
}

impl fmt::Display for Owner<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} '{}'", self.element, self.name)
    }
}

/// A defect of one element, located, before the caller decides whether it is an
/// [`Error`] or a dropping [`Warning`]; [`Fault::describe`] and the matching `Error`
/// say the same words.
enum Fault {
    MissingAttribute {
        line: u32,
        tag: String,
        attribute: &'static str,
    },
    MissingElement {
        line: u32,
        tag: String,
        child: &'static str,
        why: &'static str,
    },
    BadValue {
        line: u32,
        tag: &'static str,
        attribute: &'static str,
        value: String,
        expected: &'static str,
    },
    NonFinite {
        line: u32,
        field: String,
    },
}

/// The tags numbers are read from, as `'static` names for [`Error::BadValue`].
const NUMERIC_TAGS: &[&str] = &[
    "origin",
    "axis",
    "limit",
    "mass",
    "inertia",
    "box",
    "cylinder",
    "capsule",
    "sphere",
    "mesh",
    "mimic",
    "dynamics",
    "safety_controller",
    "calibration",
];

/// `tag` as one of [`NUMERIC_TAGS`] (`element` for any other: none is read).
fn numeric_tag(tag: &str) -> &'static str {
    NUMERIC_TAGS
        .iter()
        .find(|t| **t == tag)
        .copied()
        .unwrap_or("element")
}

/// The hint a [`Fault::BadValue`] gets when its text looks like an unexpanded xacro
/// expression.
pub(crate) fn xacro_hint(value: &str) -> &'static str {
    if value.contains("${") || value.contains("$(") {
        " (an unexpanded xacro expression: run xacro on the file first)"
    } else {
        ""
    }
}

impl Fault {
    fn line(&self) -> u32 {
        match self {
            Fault::MissingAttribute { line, .. }
            | Fault::MissingElement { line, .. }
            | Fault::BadValue { line, .. }
            | Fault::NonFinite { line, .. } => *line,
        }
    }

    fn describe(&self) -> String {
        match self {
            Fault::MissingAttribute { tag, attribute, .. } => {
                format!("<{tag}> needs the attribute {attribute}")
            }
            Fault::MissingElement {
                tag, child, why, ..
            } => format!("<{tag}> needs a <{child}> element{why}"),
            Fault::BadValue {
                tag,
                attribute,
                value,
                expected,
                ..
            } => format!(
                "<{tag}> {attribute}=\"{value}\" is not {expected}{}",
                xacro_hint(value)
            ),
            Fault::NonFinite { field, .. } => format!("{field} is not finite"),
        }
    }

    fn error(self, file: &str, owner: &Owner<'_>) -> Error {
        let file = file.to_owned();
        match self {
            Fault::MissingAttribute {
                line,
                tag,
                attribute,
            } => Error::MissingAttribute {
                file,
                line,
                element: owner.to_string(),
                tag,
                attribute,
            },
            Fault::MissingElement {
                line,
                tag,
                child,
                why,
            } => Error::MissingElement {
                file,
                line,
                element: owner.to_string(),
                tag,
                child,
                why,
            },
            Fault::BadValue {
                line,
                tag,
                attribute,
                value,
                expected,
            } => Error::BadValue {
                file,
                line,
                element: owner.to_string(),
                tag,
                attribute,
                value: value.into_boxed_str(),
                expected,
            },
            Fault::NonFinite { line, field } => Error::NonFinite {
                file,
                element: owner.element,
                name: owner.name.to_owned(),
                field,
                line,
            },
        }
    }
}

/// A `<visual>` or `<collision>` that cannot be read: a [`Fault`], or a reason only
/// geometry has (an unknown or empty `<geometry>`).
enum ShapeFault {
    Fault(Fault),
    Unreadable { line: u32, reason: String },
}

impl From<Fault> for ShapeFault {
    fn from(f: Fault) -> Self {
        ShapeFault::Fault(f)
    }
}

/// A joint as read, before links and mimic leaders are resolved.
struct RawJoint {
    name: String,
    kind: JointKind,
    parent: String,
    child: String,
    origin: Isometry3<f64>,
    axis: Vector3<f64>,
    limit: Option<Limit>,
    /// Leader name, multiplier, offset, line of `<mimic>`.
    mimic: Option<(String, f64, f64, u32)>,
    damping: f64,
    friction: f64,
    line: u32,
}

struct Reader<'t> {
    file: &'t str,
    lines: LineIndex,
    options: &'t LoadOptions,
    warnings: Vec<Warning>,
    version: Version,
}

/// A number as urdfdom's `strToDouble` reads it (a C++ stream in the classic locale
/// that must reach the end of the text): leading whitespace (C `isspace`) skipped, then
/// `[+-]` digits with an optional `.` and fraction (or `.` and digits), an optional
/// exponent, and nothing after; `inf`, `nan`, hexadecimal and out-of-range values
/// (`1e400`) are not numbers. `None` when the text is not one.
pub(crate) fn urdf_number(text: &str) -> Option<f64> {
    let s = text.trim_start_matches([' ', '\t', '\n', '\u{b}', '\u{c}', '\r']);
    let b = s.as_bytes();
    let mut i = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    let digits = |from: usize| b[from..].iter().take_while(|c| c.is_ascii_digit()).count();
    let whole = digits(i);
    i += whole;
    let mut fraction = 0;
    if b.get(i) == Some(&b'.') {
        fraction = digits(i + 1);
        i += 1 + fraction;
    }
    if whole + fraction == 0 {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(b.get(i + 1), Some(b'+' | b'-')));
        let exponent = digits(i + 1 + sign);
        if exponent == 0 {
            return None;
        }
        i += 1 + sign + exponent;
    }
    if i != b.len() {
        return None;
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The numbers of a vector attribute as urdfdom reads them: pieces between single
/// spaces (empty pieces skipped; a tab or line end does not separate), each one
/// [`urdf_number`]; `None` if any piece is not a number. At most `limit` pieces are read
/// (a hostile attribute may hold millions).
fn parse_numbers(text: &str, limit: usize) -> Option<Vec<f64>> {
    text.split(' ')
        .filter(|p| !p.is_empty())
        .take(limit)
        .map(urdf_number)
        .collect()
}

impl<'t> Reader<'t> {
    fn new(text: &'t str, file: &'t str, options: &'t LoadOptions, warnings: Vec<Warning>) -> Self {
        Reader {
            file,
            lines: LineIndex::new(text),
            options,
            warnings,
            version: Version(1, 0),
        }
    }

    fn line(&self, node: Node<'_, '_>) -> u32 {
        self.lines.line(node.offset())
    }

    fn warn(&mut self, line: u32, element: String, message: String) {
        self.warnings.push(Warning {
            file: self.file.to_owned(),
            line,
            element,
            message,
        });
    }

    /// The element's name as written, prefix included (`xacro:include`): TinyXML2, and so
    /// urdfdom, has no namespaces.
    fn tag<'n>(&self, node: Node<'_, 'n>) -> &'n str {
        node.tag()
    }

    fn is(&self, node: Node<'_, '_>, tag: &str) -> bool {
        node.tag() == tag
    }

    fn children<'a, 'i>(
        &self,
        node: Node<'a, 'i>,
        tag: &'static str,
    ) -> impl Iterator<Item = Node<'a, 'i>> + use<'a, 'i, '_> {
        node.children().filter(move |c| self.is(*c, tag))
    }

    /// The first `<tag>` child (urdfdom reads only the first); each further one is
    /// ignored with a warning.
    fn single<'a, 'i>(
        &mut self,
        node: Node<'a, 'i>,
        tag: &'static str,
        owner: &Owner<'_>,
    ) -> Option<Node<'a, 'i>> {
        let mut found = self.children(node, tag);
        let first = found.next()?;
        let extra: Vec<u32> = found.map(|n| self.line(n)).collect();
        let first_line = self.line(first);
        for line in extra {
            self.warn(
                line,
                owner.to_string(),
                format!("second <{tag}> ignored: the first one (line {first_line}) is used"),
            );
        }
        Some(first)
    }

    fn required<'a>(
        &self,
        node: Node<'a, '_>,
        attribute: &'static str,
    ) -> std::result::Result<&'a str, Fault> {
        node.attribute(attribute)
            .ok_or_else(|| Fault::MissingAttribute {
                line: self.line(node),
                tag: self.tag(node).to_owned(),
                attribute,
            })
    }

    /// `count` numbers from an optional attribute (any count when `count` is 0).
    fn numbers(
        &self,
        node: Node<'_, '_>,
        attribute: &'static str,
        count: usize,
        expected: &'static str,
    ) -> std::result::Result<Option<Vec<f64>>, Fault> {
        let Some(text) = node.attribute(attribute) else {
            return Ok(None);
        };
        match parse_numbers(text, count + 1) {
            Some(v) if v.len() == count => Ok(Some(v)),
            _ => Err(Fault::BadValue {
                line: self.line(node),
                tag: numeric_tag(self.tag(node)),
                attribute,
                value: quote(text),
                expected,
            }),
        }
    }

    fn number(
        &self,
        node: Node<'_, '_>,
        attribute: &'static str,
    ) -> std::result::Result<Option<f64>, Fault> {
        let Some(text) = node.attribute(attribute) else {
            return Ok(None);
        };
        match urdf_number(text) {
            Some(v) => Ok(Some(v)),
            None => Err(Fault::BadValue {
                line: self.line(node),
                tag: numeric_tag(self.tag(node)),
                attribute,
                value: quote(text),
                expected: "a number",
            }),
        }
    }

    fn required_number(
        &self,
        node: Node<'_, '_>,
        attribute: &'static str,
    ) -> std::result::Result<f64, Fault> {
        self.required(node, attribute)?;
        Ok(self.number(node, attribute)?.unwrap_or_default())
    }

    fn vector3(
        &self,
        node: Node<'_, '_>,
        attribute: &'static str,
    ) -> std::result::Result<Option<Vector3<f64>>, Fault> {
        Ok(self
            .numbers(node, attribute, 3, "3 numbers")?
            .map(|v| Vector3::new(v[0], v[1], v[2])))
    }

    fn finite(
        &self,
        node: Node<'_, '_>,
        field: &str,
        values: &[f64],
    ) -> std::result::Result<(), Fault> {
        if values.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(Fault::NonFinite {
                line: self.line(node),
                field: field.to_owned(),
            })
        }
    }

    /// An `<origin>` (identity when absent): `xyz`, and `rpy` (R = Rz(yaw) Ry(pitch)
    /// Rx(roll)) or, from URDF 1.1 on, `quat_xyzw`. `what` prefixes the field names
    /// (`origin`, `visual origin`, ...).
    fn pose(
        &mut self,
        origin: Option<Node<'_, '_>>,
        what: &str,
        owner: &Owner<'_>,
    ) -> std::result::Result<Isometry3<f64>, Fault> {
        let Some(node) = origin else {
            return Ok(Isometry3::identity());
        };
        let xyz = self.vector3(node, "xyz")?.unwrap_or_else(Vector3::zeros);
        self.finite(node, &format!("{what} xyz"), xyz.as_slice())?;
        let rpy = self.vector3(node, "rpy")?;
        let mut rotation = match rpy {
            Some(r) => {
                self.finite(node, &format!("{what} rpy"), r.as_slice())?;
                UnitQuaternion::from_euler_angles(r.x, r.y, r.z)
            }
            None => UnitQuaternion::identity(),
        };
        if node.attribute("quat_xyzw").is_some() {
            if self.version < Version(1, 1) {
                self.warn(
                    self.line(node),
                    owner.to_string(),
                    format!("{what} quat_xyzw ignored: it needs URDF version 1.1"),
                );
            } else if rpy.is_some() {
                return Err(Fault::BadValue {
                    line: self.line(node),
                    tag: "origin",
                    attribute: "quat_xyzw",
                    value: quote(node.attribute("quat_xyzw").unwrap_or_default()),
                    expected: "allowed together with rpy",
                });
            } else {
                let q = self
                    .numbers(node, "quat_xyzw", 4, "4 numbers")?
                    .unwrap_or_default();
                self.finite(node, &format!("{what} quat_xyzw"), &q)?;
                let q = nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]);
                rotation =
                    UnitQuaternion::try_new(q, f64::MIN_POSITIVE.sqrt()).ok_or_else(|| {
                        Fault::BadValue {
                            line: self.line(node),
                            tag: "origin",
                            attribute: "quat_xyzw",
                            value: quote(node.attribute("quat_xyzw").unwrap_or_default()),
                            expected: "a nonzero quaternion",
                        }
                    })?;
            }
        }
        Ok(Isometry3::from_parts(Translation3::from(xyz), rotation))
    }

    /// The `<robot version>` (1.0 to 1.2, as urdfdom reads them), kept in `self.version`.
    ///
    /// # Errors
    /// [`Error::UnsupportedVersion`].
    fn read_version(&mut self, root: Node<'_, '_>, root_line: u32) -> Result<()> {
        let file = self.file;
        if let Some(v) = root.attribute("version") {
            let parsed = v
                .trim()
                .split_once('.')
                .and_then(|(major, minor)| Some(Version(major.parse().ok()?, minor.parse().ok()?)));
            match parsed {
                Some(version) if (Version(1, 0)..=Version(1, 2)).contains(&version) => {
                    self.version = version;
                }
                _ => {
                    return Err(Error::UnsupportedVersion {
                        file: file.to_owned(),
                        line: root_line,
                        version: quote(v),
                    });
                }
            }
        }
        Ok(())
    }

    /// Top-level materials must have unique names (urdfdom refuses the file otherwise).
    ///
    /// # Errors
    /// [`Error::DuplicateName`].
    fn unique_materials(&self, root: Node<'_, '_>) -> Result<()> {
        let file = self.file;
        let mut materials: HashMap<&str, u32> = HashMap::new();
        for m in self.children(root, "material") {
            let Some(name) = m.attribute("name") else {
                continue;
            };
            let line = self.line(m);
            if let Some(&first_line) = materials.get(name) {
                return Err(Error::DuplicateName {
                    file: file.to_owned(),
                    element: "material",
                    name: name.to_owned(),
                    line,
                    first_line,
                });
            }
            materials.insert(name, line);
        }
        Ok(())
    }

    /// Resolves the joints' `<mimic>` elements (`raw`, in the order of `joints`) into
    /// [`Joint::mimic`], dropping with a warning those that cannot be followed.
    fn mimics(
        &mut self,
        raw: &[RawJoint],
        joint_ids: &HashMap<String, JointId>,
        joints: &mut [Joint],
    ) {
        // Mimic relations that cannot be followed are dropped, as urdfdom and Pinocchio
        // (whose default model ignores mimics) do: the joint then moves on its own.
        for (index, j) in raw.iter().enumerate() {
            let Some((leader, multiplier, offset, line)) = &j.mimic else {
                continue;
            };
            let owner = format!("joint '{}'", j.name);
            if !j.kind.is_one_dof() {
                self.warn(
                    *line,
                    owner,
                    format!(
                        "<mimic> of '{leader}' dropped: a {} joint does not move",
                        j.kind
                    ),
                );
                continue;
            }
            let why = match joint_ids.get(leader.as_str()) {
                None => "no joint has that name".to_owned(),
                Some(l) if !joints[l.0].kind.is_one_dof() => {
                    format!("'{leader}' is a {} joint", joints[l.0].kind)
                }
                Some(&l) => {
                    joints[index].mimic = Some(Mimic {
                        leader: l,
                        multiplier: *multiplier,
                        offset: *offset,
                    });
                    continue;
                }
            };
            self.warn(
                *line,
                owner,
                format!("<mimic> of '{leader}' dropped: {why}; the joint moves on its own"),
            );
        }
        // Mimic relations must end at a joint that mimics none: the first joint found on
        // a circle (a joint mimicking itself included) loses its mimic, with a warning,
        // and moves on its own, as in Pinocchio's default model (urdfdom does not check).
        for index in 0..joints.len() {
            let Some(mimic) = joints[index].mimic else {
                continue;
            };
            let mut cur = mimic.leader;
            for _ in 0..=joints.len() {
                if cur.0 == index {
                    joints[index].mimic = None;
                    let leader = &joints[mimic.leader.0].name;
                    let line = raw[index]
                        .mimic
                        .as_ref()
                        .map_or(joints[index].line, |m| m.3);
                    let owner = format!("joint '{}'", joints[index].name);
                    self.warn(
                        line,
                        owner,
                        format!(
                            "<mimic> of '{leader}' dropped: mimic joints follow each other in a circle; the joint moves on its own"
                        ),
                    );
                    break;
                }
                match joints[cur.0].mimic {
                    Some(m) => cur = m.leader,
                    None => break,
                }
            }
        }
    }

    fn robot(mut self, doc: &xml::Document<'_>) -> Result<Robot> {
        // urdfdom reads the first top-level <robot> element, whatever comes before it.
        let root = doc
            .top_level()
            .find(|e| self.is(*e, "robot"))
            .unwrap_or_else(|| doc.top_level().next().expect("a document has an element"));
        let file = self.file;
        let root_line = self.line(root);
        if !self.is(root, "robot") {
            return Err(Error::NotRobot {
                file: file.to_owned(),
                line: root_line,
                tag: self.tag(root).to_owned(),
            });
        }
        let name = root
            .attribute("name")
            .ok_or_else(|| Error::MissingAttribute {
                file: file.to_owned(),
                line: root_line,
                element: "robot".into(),
                tag: "robot".into(),
                attribute: "name",
            })?;
        self.read_version(root, root_line)?;
        self.xacro_leftovers(root);
        self.unread_attributes(root);

        self.unique_materials(root)?;

        let mut links: Vec<Link> = Vec::new();
        let mut link_ids: HashMap<String, LinkId> = HashMap::new();
        let link_nodes: Vec<_> = self.children(root, "link").collect();
        for (index, node) in link_nodes.into_iter().enumerate() {
            let link = self.link(node, index + 1)?;
            if let Some(first) = link_ids.get(&link.name) {
                return Err(Error::DuplicateName {
                    file: file.to_owned(),
                    element: "link",
                    name: link.name,
                    line: self.line(node),
                    first_line: links[first.0].line,
                });
            }
            link_ids.insert(link.name.clone(), LinkId(links.len()));
            links.push(link);
        }
        if links.is_empty() {
            return Err(Error::NoLinks {
                file: file.to_owned(),
                line: root_line,
            });
        }

        let mut raw: Vec<RawJoint> = Vec::new();
        let mut joint_ids: HashMap<String, JointId> = HashMap::new();
        let joint_nodes: Vec<_> = self.children(root, "joint").collect();
        for (index, node) in joint_nodes.into_iter().enumerate() {
            let joint = self.joint(node, index + 1)?;
            if let Some(first) = joint_ids.get(&joint.name) {
                return Err(Error::DuplicateName {
                    file: file.to_owned(),
                    element: "joint",
                    name: joint.name,
                    line: joint.line,
                    first_line: raw[first.0].line,
                });
            }
            joint_ids.insert(joint.name.clone(), JointId(raw.len()));
            raw.push(joint);
        }

        let mut joints: Vec<Joint> = Vec::with_capacity(raw.len());
        for (index, j) in raw.iter().enumerate() {
            let find = |name: &str, role: &'static str| {
                link_ids
                    .get(name)
                    .copied()
                    .ok_or_else(|| Error::MissingLink {
                        file: file.to_owned(),
                        joint: j.name.clone(),
                        role,
                        link: name.to_owned(),
                        line: j.line,
                    })
            };
            let parent = find(&j.parent, "parent")?;
            let child = find(&j.child, "child")?;
            let axis = match Unit::try_new(j.axis, f64::MIN_POSITIVE.sqrt()) {
                Some(a) => a,
                None if !j.kind.is_one_dof() && j.kind != JointKind::Planar => Vector3::x_axis(),
                None => {
                    return Err(Error::ZeroAxis {
                        file: file.to_owned(),
                        joint: j.name.clone(),
                        line: j.line,
                    });
                }
            };
            if let Some(previous) = links[child.0].parent_joint {
                return Err(Error::MultipleParents {
                    file: file.to_owned(),
                    link: j.child.clone(),
                    joint: j.name.clone(),
                    other_joint: raw[previous.0].name.clone(),
                    line: j.line,
                });
            }
            links[child.0].parent_joint = Some(JointId(index));
            links[parent.0].child_joints.push(JointId(index));
            joints.push(Joint {
                name: j.name.clone(),
                kind: j.kind,
                parent,
                child,
                origin: j.origin,
                axis,
                limit: j.limit,
                mimic: None, // resolved below, once every joint is known
                damping: j.damping,
                friction: j.friction,
                line: j.line,
            });
        }

        self.mimics(&raw, &joint_ids, &mut joints);

        let root_link = tree_root(file, &links, &joints)?;
        for joint in &joints {
            let link = &links[joint.child.0];
            if joint.kind != JointKind::Fixed && link.inertial.is_none_or(|i| i.mass <= 0.0) {
                let (line, element) = (link.line, format!("link '{}'", link.name));
                let message = format!("moves with joint '{}' but has no mass", joint.name);
                self.warn(line, element, message);
            }
        }
        Ok(Robot {
            name: name.to_owned(),
            source: file.to_owned(),
            links,
            joints,
            root: root_link,
            warnings: self.warnings,
        })
    }

    /// A warning for each attribute without a namespace prefix that urdfdom does not read,
    /// on the URDF elements it reads (`<limit lowr="-1">` is a typo whose limit silently
    /// stays 0). Prefixed names (`drake:acceleration`, `xmlns:xacro`) are extensions on
    /// purpose and pass silently, as do the contents of `<gazebo>`, `<transmission>` and
    /// any other element urdfdom does not read.
    #[allow(clippy::type_complexity)] // the `check` closure passed to `material`
    fn unread_attributes(&mut self, root: Node<'_, '_>) {
        let mut found: Vec<(u32, String, String, String)> = Vec::new();
        let mut check = |this: &Self, owner: &str, node: Node<'_, '_>, known: &[&str]| {
            for name in node.attribute_names() {
                if !name.contains(':') && !known.contains(&name) {
                    found.push((
                        this.line(node),
                        owner.to_owned(),
                        node.tag().to_owned(),
                        name.to_owned(),
                    ));
                }
            }
        };
        let shape = |tag: &str| -> Option<&'static [&'static str]> {
            Some(match tag {
                "box" => &["size"],
                "cylinder" | "capsule" => &["radius", "length"],
                "sphere" => &["radius"],
                "mesh" => &["filename", "scale"],
                _ => return None,
            })
        };
        let material =
            |this: &Self,
             owner: &str,
             m: Node<'_, '_>,
             check: &mut dyn FnMut(&Self, &str, Node<'_, '_>, &[&str])| {
                check(this, owner, m, &["name"]);
                for c in m.children() {
                    match c.tag() {
                        "color" => check(this, owner, c, &["rgba"]),
                        "texture" => check(this, owner, c, &["filename"]),
                        _ => {}
                    }
                }
            };
        check(self, "robot", root, &["name", "version"]);
        for top in root.children() {
            match top.tag() {
                "material" => material(self, "robot", top, &mut check),
                "link" => {
                    let owner = format!("link '{}'", top.attribute("name").unwrap_or("?"));
                    let owner = owner.as_str();
                    check(self, owner, top, &["name"]);
                    for part in top.children() {
                        match part.tag() {
                            "inertial" => {
                                check(self, owner, part, &[]);
                                for c in part.children() {
                                    match c.tag() {
                                        "origin" => {
                                            check(self, owner, c, &["xyz", "rpy", "quat_xyzw"])
                                        }
                                        "mass" => check(self, owner, c, &["value"]),
                                        "inertia" => check(
                                            self,
                                            owner,
                                            c,
                                            &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
                                        ),
                                        _ => {}
                                    }
                                }
                            }
                            "visual" | "collision" => {
                                check(self, owner, part, &["name"]);
                                for c in part.children() {
                                    match c.tag() {
                                        "origin" => {
                                            check(self, owner, c, &["xyz", "rpy", "quat_xyzw"])
                                        }
                                        "material" if part.tag() == "visual" => {
                                            material(self, owner, c, &mut check);
                                        }
                                        "geometry" => {
                                            check(self, owner, c, &[]);
                                            for g in c.children() {
                                                if let Some(known) = shape(g.tag()) {
                                                    check(self, owner, g, known);
                                                }
                                            }
                                        }
                                        _ => {}
                                    }
                                }
                            }
                            _ => {}
                        }
                    }
                }
                "joint" => {
                    let owner = format!("joint '{}'", top.attribute("name").unwrap_or("?"));
                    let owner = owner.as_str();
                    check(self, owner, top, &["name", "type"]);
                    for c in top.children() {
                        let known: &[&str] = match c.tag() {
                            "parent" | "child" => &["link"],
                            "origin" => &["xyz", "rpy", "quat_xyzw"],
                            "axis" => &["xyz"],
                            "limit" => &[
                                "lower",
                                "upper",
                                "effort",
                                "velocity",
                                "acceleration",
                                "deceleration",
                                "jerk",
                            ],
                            "dynamics" => &["damping", "friction"],
                            "safety_controller" => &[
                                "soft_lower_limit",
                                "soft_upper_limit",
                                "k_position",
                                "k_velocity",
                            ],
                            "calibration" => &["rising", "falling"],
                            "mimic" => &["joint", "multiplier", "offset"],
                            _ => continue,
                        };
                        check(self, owner, c, known);
                    }
                }
                _ => {}
            }
        }
        for (line, owner, tag, name) in found {
            self.warn(
                line,
                owner,
                format!(
                    "attribute '{}' of <{tag}> ignored: urdfdom does not read it",
                    quote(&name)
                ),
            );
        }
    }

    /// One warning for xacro elements (`<xacro:include>`, or any prefix the root binds to
    /// a xacro namespace with `xmlns:P="..."`): the file was not run through xacro, so
    /// parts of it may be missing. Names are plain text, as in TinyXML2: the prefix is
    /// matched as written.
    fn xacro_leftovers(&mut self, root: Node<'_, '_>) {
        let mut prefixes = vec!["xacro:".to_owned()];
        for name in root.attribute_names() {
            if let Some(prefix) = name.strip_prefix("xmlns:")
                && root
                    .attribute(name)
                    .is_some_and(|uri| uri.contains("xacro"))
            {
                prefixes.push(format!("{prefix}:"));
            }
        }
        let mut found = root
            .descendants()
            .filter(|n| prefixes.iter().any(|p| n.tag().starts_with(p.as_str())));
        let Some(first) = found.next() else { return };
        let more = found.count();
        let (line, tag) = (self.line(first), self.tag(first));
        let also = if more > 0 {
            format!(" (and {more} more)")
        } else {
            String::new()
        };
        self.warn(
            line,
            "robot".into(),
            format!("xacro element <{tag}>{also} ignored: the file has not been through xacro"),
        );
    }

    /// The `Owner` of the `index`-th `<tag>` element (a link or a joint): its `name`
    /// attribute, which it must have.
    fn owner<'n>(
        &self,
        node: Node<'n, '_>,
        tag: &'static str,
        index: usize,
        line: u32,
    ) -> Result<Owner<'n>> {
        let name = node
            .attribute("name")
            .ok_or_else(|| Error::MissingAttribute {
                file: self.file.to_owned(),
                line,
                element: format!("{tag} #{index}"),
                tag: tag.into(),
                attribute: "name",
            })?;
        Ok(Owner { element: tag, name })
    }

    fn link(&mut self, node: Node<'_, '_>, index: usize) -> Result<Link> {
        let line = self.line(node);
        let owner = self.owner(node, "link", index, line)?;
        let name = owner.name;
        // urdfdom 6 reads the inertial, then every visual, then every collision (whatever
        // their order in the text), and stops reading the link at the first defect: the
        // inertial keeps what it had read, and the visuals (or collisions) of the group
        // hit are dropped together with every later group; the file still loads.
        let mut visuals = Vec::new();
        let mut collisions = Vec::new();
        let (inertial, mut stopped) = match self.single(node, "inertial", &owner) {
            Some(i) => {
                let (inertial, complete) = self.inertial(i, &owner);
                (Some(inertial), !complete)
            }
            None => (None, false),
        };
        for (kind, out) in [("visual", &mut visuals), ("collision", &mut collisions)] {
            let elements: Vec<_> = self.children(node, kind).collect();
            if stopped {
                if let Some(first) = elements.first() {
                    let line = self.line(*first);
                    self.warn(
                        line,
                        owner.to_string(),
                        format!(
                            "{} <{kind}> element(s) dropped: urdfdom stops reading the link at its first defect",
                            elements.len()
                        ),
                    );
                }
                continue;
            }
            for (k, e) in elements.iter().enumerate() {
                if let Some(g) = self.shape_element(*e, kind, &owner)? {
                    out.push(g);
                    continue;
                }
                let (earlier, later) = (out.len(), elements.len() - k - 1);
                out.clear();
                if earlier + later > 0 {
                    let line = self.line(*e);
                    self.warn(
                        line,
                        owner.to_string(),
                        format!(
                            "{} other <{kind}> element(s) of the link dropped with it ({earlier} before, {later} after), as urdfdom does",
                            earlier + later
                        ),
                    );
                }
                stopped = true;
                break;
            }
        }
        Ok(Link {
            name: name.to_owned(),
            parent_joint: None,
            child_joints: Vec::new(),
            inertial,
            collisions,
            visuals,
            line,
        })
    }

    /// An `<inertial>` as urdfdom 6 reads it: origin, then `<mass value>`, then the six
    /// `<inertia>` moments; at the first defect it stops with a logged error and the link
    /// keeps what was read so far (the file still loads, and Pinocchio builds that
    /// model). So a `<mass>` without `<inertia>` keeps its mass with zero rotational
    /// inertia, and a bad origin or mass leaves zero mass. Each such stop is a warning
    /// here naming the defect and what was kept.
    /// Returns the inertial and whether it was read whole.
    fn inertial(&mut self, node: Node<'_, '_>, owner: &Owner<'_>) -> (Inertial, bool) {
        let mut read = Inertial {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        };
        let result = self.read_inertial(node, owner, &mut read);
        if let Err(fault) = &result {
            let kept = format!(
                "the link keeps mass {} kg with zero rotational inertia, as in urdfdom",
                read.mass
            );
            let at = self.line(node);
            let also = if fault.line() == at {
                String::new()
            } else {
                format!(" (line {})", fault.line())
            };
            self.warn(
                at,
                owner.to_string(),
                format!(
                    "<inertial> read in part: {}{also}; {kept}",
                    fault.describe()
                ),
            );
        }
        (read, result.is_ok())
    }

    /// Reads `node` into `out` in urdfdom's order, stopping at the first [`Fault`].
    fn read_inertial(
        &mut self,
        node: Node<'_, '_>,
        owner: &Owner<'_>,
        out: &mut Inertial,
    ) -> std::result::Result<(), Fault> {
        let origin_node = self.single(node, "origin", owner);
        // urdfdom reads xyz before rpy: a bad rpy still leaves the position read.
        if let Some(Ok(Some(xyz))) = origin_node.map(|o| self.vector3(o, "xyz")) {
            out.com = xyz;
        }
        let origin = self.pose(origin_node, "inertial origin", owner)?;
        out.com = origin.translation.vector;
        let line = self.line(node);
        let missing = |child| Fault::MissingElement {
            line,
            tag: "inertial".into(),
            child,
            why: "",
        };
        let mass_node = self
            .single(node, "mass", owner)
            .ok_or_else(|| missing("mass"))?;
        let mass = self.required_number(mass_node, "value")?;
        self.finite(mass_node, "inertial mass", &[mass])?;
        out.mass = mass;
        let tensor = self
            .single(node, "inertia", owner)
            .ok_or_else(|| missing("inertia"))?;
        let mut t = [0.0; 6];
        for (value, attribute) in t.iter_mut().zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]) {
            *value = self.required_number(tensor, attribute)?;
        }
        self.finite(tensor, "inertia", &t)?;
        let [ixx, ixy, ixz, iyy, iyz, izz] = t;
        let local = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        let r = origin.rotation.to_rotation_matrix();
        out.inertia = r.matrix() * local * r.matrix().transpose();
        let element = owner.to_string();
        if mass < 0.0 {
            self.warn(line, element.clone(), format!("negative mass {mass}"));
        }
        let mut moments: Vec<f64> = SymmetricEigen::new(local)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        moments.sort_by(f64::total_cmp);
        let scale = moments[2].abs().max(f64::MIN_POSITIVE);
        if moments[0] < -TRIANGLE_SLACK * scale {
            self.warn(
                line,
                element,
                format!(
                    "inertia is not positive semidefinite (principal moments {:.3e}, {:.3e}, {:.3e})",
                    moments[0], moments[1], moments[2]
                ),
            );
        } else if moments[0] + moments[1] < moments[2] * (1.0 - TRIANGLE_SLACK) {
            self.warn(
                line,
                element,
                format!(
                    "inertia breaks the triangle inequality: {:.3e} + {:.3e} < {:.3e}",
                    moments[0], moments[1], moments[2]
                ),
            );
        }
        Ok(())
    }

    /// A `<visual>` or `<collision>`; `None`, with a warning, for one that cannot be read
    /// (urdfdom logs it and loads the file), except for non-finite numbers, which are
    /// errors.
    fn shape_element(
        &mut self,
        node: Node<'_, '_>,
        kind: &'static str,
        owner: &Owner<'_>,
    ) -> Result<Option<Geometry>> {
        let (line, reason) = match self.read_shape(node, kind, owner) {
            Ok(g) => return Ok(Some(g)),
            Err(ShapeFault::Fault(f @ Fault::NonFinite { .. })) => {
                return Err(f.error(self.file, owner));
            }
            Err(ShapeFault::Fault(f)) => (f.line(), f.describe()),
            Err(ShapeFault::Unreadable { line, reason }) => (line, reason),
        };
        let own_line = self.line(node);
        let at = if line == own_line {
            String::new()
        } else {
            format!(" (line {line})")
        };
        self.warn(
            own_line,
            owner.to_string(),
            format!("<{kind}> dropped: {reason}{at}"),
        );
        Ok(None)
    }

    fn read_shape(
        &mut self,
        node: Node<'_, '_>,
        kind: &'static str,
        owner: &Owner<'_>,
    ) -> std::result::Result<Geometry, ShapeFault> {
        let origin_node = self.single(node, "origin", owner);
        let origin = self.pose(origin_node, &format!("{kind} origin"), owner)?;
        let geometry =
            self.single(node, "geometry", owner)
                .ok_or_else(|| Fault::MissingElement {
                    line: self.line(node),
                    tag: kind.into(),
                    child: "geometry",
                    why: "",
                })?;
        // urdfdom takes the first child element, whatever its name.
        let shape_node = geometry
            .children()
            .next()
            .ok_or_else(|| ShapeFault::Unreadable {
                line: self.line(geometry),
                reason: "<geometry> is empty".into(),
            })?;
        let field = |what: &str| format!("{kind} {what}");
        let shape = match self.tag(shape_node) {
            "box" => {
                let size = self.vector3(shape_node, "size")?;
                let size = size.ok_or_else(|| Fault::MissingAttribute {
                    line: self.line(shape_node),
                    tag: "box".into(),
                    attribute: "size",
                })?;
                self.finite(shape_node, &field("box size"), size.as_slice())?;
                self.positive(shape_node, "box size", size.as_slice())?;
                Shape::Box { size }
            }
            tag @ ("cylinder" | "capsule") => {
                // urdfdom reads a capsule from URDF 1.1 on and drops it (and the link's
                // other shapes) in 1.0; it is read in every version here, on purpose: the
                // collision models of this workspace use capsule links in 1.0 files.
                let radius = self.required_number(shape_node, "radius")?;
                let length = self.required_number(shape_node, "length")?;
                self.finite(shape_node, &field(tag), &[radius, length])?;
                let what = if tag == "cylinder" {
                    "cylinder radius and length"
                } else {
                    "capsule radius and length"
                };
                self.positive(shape_node, what, &[radius, length])?;
                if tag == "cylinder" {
                    Shape::Cylinder { radius, length }
                } else {
                    Shape::Capsule { radius, length }
                }
            }
            "sphere" => {
                let radius = self.required_number(shape_node, "radius")?;
                self.finite(shape_node, &field("sphere radius"), &[radius])?;
                self.positive(shape_node, "sphere radius", &[radius])?;
                Shape::Sphere { radius }
            }
            "mesh" => {
                let filename = self.required(shape_node, "filename")?;
                // One value is a uniform scale (urdfdom wants three, and drops the shape).
                let scale = match shape_node.attribute("scale") {
                    None => Vector3::repeat(1.0),
                    Some(text) => match parse_numbers(text, 4).as_deref() {
                        Some(&[s]) => Vector3::repeat(s),
                        Some(&[x, y, z]) => Vector3::new(x, y, z),
                        _ => {
                            return Err(Fault::BadValue {
                                line: self.line(shape_node),
                                tag: "mesh",
                                attribute: "scale",
                                value: quote(text),
                                expected: "1 or 3 numbers",
                            }
                            .into());
                        }
                    },
                };
                self.finite(shape_node, &field("mesh scale"), scale.as_slice())?;
                let path = resolve_mesh(filename, self.options);
                if path.is_none() {
                    self.warn(
                        self.line(shape_node),
                        owner.to_string(),
                        format!("no package path resolves mesh '{}'", quote(filename)),
                    );
                }
                Shape::Mesh {
                    source: MeshSource {
                        uri: filename.to_owned(),
                        path,
                    },
                    scale,
                }
            }
            other => {
                return Err(ShapeFault::Unreadable {
                    line: self.line(shape_node),
                    reason: format!("unknown geometry <{}>", quote(other)),
                });
            }
        };
        // A visual's first <material> must be named (urdfdom drops the visual otherwise).
        if kind == "visual"
            && let Some(material) = self.children(node, "material").next()
            && material.attribute("name").is_none()
        {
            return Err(Fault::MissingAttribute {
                line: self.line(material),
                tag: "material".into(),
                attribute: "name",
            }
            .into());
        }
        Ok(Geometry {
            name: node.attribute("name").map(str::to_owned),
            origin,
            shape,
        })
    }

    /// From URDF 1.2 on urdfdom drops a shape whose sizes are not all positive.
    fn positive(
        &self,
        node: Node<'_, '_>,
        what: &str,
        values: &[f64],
    ) -> std::result::Result<(), ShapeFault> {
        if self.version >= Version(1, 2) && values.iter().any(|&v| v <= 0.0) {
            return Err(ShapeFault::Unreadable {
                line: self.line(node),
                reason: format!("the {what} must be positive (URDF 1.2)"),
            });
        }
        Ok(())
    }

    fn joint(&mut self, node: Node<'_, '_>, index: usize) -> Result<RawJoint> {
        let file = self.file;
        let line = self.line(node);
        let owner = self.owner(node, "joint", index, line)?;
        let name = owner.name;
        self.read_joint(node, name, line, &owner)
            .map_err(|f| f.error(file, &owner))?
            .ok_or_else(|| {
                let kind = node.attribute("type").unwrap_or_default();
                Error::UnknownJointType {
                    file: file.to_owned(),
                    line,
                    joint: name.to_owned(),
                    kind: quote(kind),
                }
            })
    }

    /// A joint; `Ok(None)` for an unknown type.
    fn read_joint(
        &mut self,
        node: Node<'_, '_>,
        name: &str,
        line: u32,
        owner: &Owner<'_>,
    ) -> std::result::Result<Option<RawJoint>, Fault> {
        let origin_node = self.single(node, "origin", owner);
        let origin = self.pose(origin_node, "origin", owner)?;
        let link_of = |this: &mut Self, role: &'static str| {
            let element = this
                .single(node, role, owner)
                .ok_or(Fault::MissingElement {
                    line,
                    tag: "joint".into(),
                    child: role,
                    why: "",
                })?;
            this.required(element, "link").map(str::to_owned)
        };
        let parent = link_of(self, "parent")?;
        let child = link_of(self, "child")?;
        let kind = match self.required(node, "type")? {
            "revolute" => JointKind::Revolute,
            "continuous" => JointKind::Continuous,
            "prismatic" => JointKind::Prismatic,
            "fixed" => JointKind::Fixed,
            "floating" => JointKind::Floating,
            "planar" => JointKind::Planar,
            // urdfdom knows no `spherical` joint and refuses the file, so do we.
            _ => return Ok(None),
        };
        // urdfdom reads no axis for fixed and floating joints; `<axis>` without `xyz` is
        // the zero vector for the others.
        let axis = if kind.is_one_dof() || kind == JointKind::Planar {
            match self.single(node, "axis", owner) {
                None => Vector3::x(),
                Some(a) => {
                    let axis = self.vector3(a, "xyz")?.unwrap_or_else(Vector3::zeros);
                    self.finite(a, "axis xyz", axis.as_slice())?;
                    axis
                }
            }
        } else {
            Vector3::x()
        };
        let limit = match self.single(node, "limit", owner) {
            Some(l) => Some(self.limit(l, kind)?),
            None if matches!(kind, JointKind::Revolute | JointKind::Prismatic) => {
                return Err(Fault::MissingElement {
                    line,
                    tag: "joint".into(),
                    child: "limit",
                    why: " (revolute and prismatic joints need one)",
                });
            }
            None => None,
        };
        if let Some(s) = self.single(node, "safety_controller", owner) {
            for attribute in ["soft_lower_limit", "soft_upper_limit", "k_position"] {
                self.number(s, attribute)?;
            }
            self.required_number(s, "k_velocity")?;
        }
        if let Some(c) = self.single(node, "calibration", owner) {
            for attribute in ["rising", "falling"] {
                self.number(c, attribute)?;
            }
        }
        let mimic = match self.single(node, "mimic", owner) {
            None => None,
            Some(m) => {
                let leader = self.required(m, "joint")?.to_owned();
                let multiplier = self.number(m, "multiplier")?.unwrap_or(1.0);
                let offset = self.number(m, "offset")?.unwrap_or(0.0);
                self.finite(m, "mimic", &[multiplier, offset])?;
                Some((leader, multiplier, offset, self.line(m)))
            }
        };
        let (damping, friction) = match self.single(node, "dynamics", owner) {
            None => (0.0, 0.0),
            Some(d) => {
                let damping = self.number(d, "damping")?;
                let friction = self.number(d, "friction")?;
                if damping.is_none() && friction.is_none() {
                    return Err(Fault::MissingAttribute {
                        line: self.line(d),
                        tag: "dynamics".into(),
                        attribute: "damping or friction",
                    });
                }
                let values = (damping.unwrap_or(0.0), friction.unwrap_or(0.0));
                self.finite(d, "dynamics", &[values.0, values.1])?;
                values
            }
        };
        Ok(Some(RawJoint {
            name: name.to_owned(),
            kind,
            parent,
            child,
            origin,
            axis,
            limit,
            mimic,
            damping,
            friction,
            line,
        }))
    }

    /// A `<limit>`: `lower`/`upper` default to 0 (required from URDF 1.2 on for revolute
    /// and prismatic joints); `effort`/`velocity` are required (default to infinity from
    /// 1.2 on) and must not be negative (Pinocchio refuses negative ones).
    fn limit(&mut self, node: Node<'_, '_>, kind: JointKind) -> std::result::Result<Limit, Fault> {
        let v12 = self.version >= Version(1, 2);
        let bounded = matches!(kind, JointKind::Revolute | JointKind::Prismatic);
        let position = |this: &mut Self, attribute| {
            if v12 && bounded {
                this.required(node, attribute)?;
            }
            Ok::<_, Fault>(this.number(node, attribute)?.unwrap_or(0.0))
        };
        let lower = position(self, "lower")?;
        let upper = position(self, "upper")?;
        if lower.is_nan() || upper.is_nan() {
            return Err(Fault::NonFinite {
                line: self.line(node),
                field: "limit lower/upper".into(),
            });
        }
        let rate = |this: &mut Self, attribute| {
            let value = if v12 {
                this.number(node, attribute)?.unwrap_or(f64::INFINITY)
            } else {
                this.required_number(node, attribute)?
            };
            if value < 0.0 {
                return Err(Fault::BadValue {
                    line: this.line(node),
                    tag: "limit",
                    attribute,
                    value: quote(node.attribute(attribute).unwrap_or_default()),
                    expected: "a number >= 0",
                });
            }
            Ok(value)
        };
        let effort = rate(self, "effort")?;
        let velocity = rate(self, "velocity")?;
        if !v12 {
            self.finite(node, "limit effort/velocity", &[effort, velocity])?;
        }
        if v12 {
            for attribute in ["acceleration", "deceleration", "jerk"] {
                rate(self, attribute)?;
            }
        }
        if lower > upper {
            if v12 {
                return Err(Fault::BadValue {
                    line: self.line(node),
                    tag: "limit",
                    attribute: "upper",
                    value: quote(node.attribute("upper").unwrap_or_default()),
                    expected: "at least lower (URDF 1.2)",
                });
            }
            let owner_line = self.line(node);
            let element = node
                .parent()
                .and_then(|j| j.attribute("name"))
                .map_or_else(|| "joint".to_owned(), |n| format!("joint '{n}'"));
            self.warn(
                owner_line,
                element,
                format!("limit lower {lower} > upper {upper}"),
            );
        }
        // A continuous joint has no position limits, whatever <limit> says.
        let (lower, upper) = if kind == JointKind::Continuous {
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            (lower, upper)
        };
        Ok(Limit {
            lower,
            upper,
            effort,
            velocity,
        })
    }
}

/// The one link without a parent joint, after checking that every link hangs below it.
fn tree_root(file: &str, links: &[Link], joints: &[Joint]) -> Result<LinkId> {
    let roots: Vec<LinkId> = (0..links.len())
        .filter(|&i| links[i].parent_joint.is_none())
        .map(LinkId)
        .collect();
    let root = match roots.as_slice() {
        [root] => *root,
        [] => {
            // Every link has exactly one parent, so walking up from any link must come
            // back to a link already seen, and that one lies on a cycle (the first link
            // may only hang below one).
            let mut seen = vec![false; links.len()];
            let mut cur = 0;
            while !seen[cur] {
                seen[cur] = true;
                let parent = links[cur].parent_joint.expect("no link is a root here");
                cur = joints[parent.0].parent.0;
            }
            return Err(Error::Cycle {
                file: file.to_owned(),
                link: links[cur].name.clone(),
                line: links[cur].line,
            });
        }
        _ => {
            return Err(Error::MultipleRoots {
                file: file.to_owned(),
                line: links[roots[1].0].line,
                roots: roots.iter().map(|r| links[r.0].name.clone()).collect(),
            });
        }
    };
    // Every link must hang below the root; one that does not sits on a cycle.
    let mut reached = vec![false; links.len()];
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        reached[l.0] = true;
        stack.extend(links[l.0].child_joints.iter().map(|j| joints[j.0].child));
    }
    if let Some(i) = reached.iter().position(|r| !r) {
        return Err(Error::Cycle {
            file: file.to_owned(),
            link: links[i].name.clone(),
            line: links[i].line,
        });
    }
    Ok(root)
}

fn resolve_mesh(uri: &str, options: &LoadOptions) -> Option<PathBuf> {
    if let Some(rest) = uri.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let mut roots: Vec<PathBuf> = options.package_paths.clone();
        if options.use_environment {
            for var in [PACKAGE_PATH_ENV, "ROS_PACKAGE_PATH"] {
                if let Ok(value) = std::env::var(var) {
                    roots.extend(std::env::split_paths(&value));
                }
            }
        }
        for root in roots {
            let root = match (&options.base_dir, root.is_relative()) {
                (Some(base), true) => base.join(root),
                _ => root,
            };
            let candidate = root.join(package).join(inner);
            if candidate.exists() {
                return Some(candidate);
            }
            if root.file_name().is_some_and(|n| n == package) && root.join(inner).exists() {
                return Some(root.join(inner));
            }
        }
        None
    } else if let Some(abs) = uri.strip_prefix("file://") {
        Some(PathBuf::from(abs))
    } else {
        let base = options
            .base_dir
            .clone()
            .unwrap_or_else(|| PathBuf::from("."));
        Some(base.join(uri))
    }
}
