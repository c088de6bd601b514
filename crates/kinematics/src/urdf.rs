//! URDF → [`Robot`]: parsing with `urdf-rs`, plus a `roxmltree` pass that gives every
//! element its line, catches malformed XML with a position, and applies the URDF spec's
//! defaults that urdf-rs does not (a single-value mesh `scale`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, SymmetricEigen, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::model::{
    Geometry, Inertial, Joint, JointId, JointKind, Limit, Link, LinkId, MeshSource, Mimic, Robot,
    Shape, Warning,
};

/// Environment variable with extra package roots (`:`-separated), searched after
/// [`LoadOptions::package_paths`] and before `ROS_PACKAGE_PATH`.
pub const PACKAGE_PATH_ENV: &str = "MULTIPOINT_PACKAGE_PATH";

/// Relative slack for the inertia triangle inequality `I1 + I2 >= I3` [-]: principal
/// moments come from an eigen-decomposition and from printed decimals.
const TRIANGLE_SLACK: f64 = 1e-6;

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
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        let mut options = options.clone();
        options.base_dir = Some(
            path.parent()
                .map(Path::to_owned)
                .unwrap_or_else(|| PathBuf::from(".")),
        );
        parse(&text, &path.display().to_string(), &options)
    }

    /// Loads URDF text; errors name the file as `<string>`.
    ///
    /// # Errors
    /// Malformed XML ([`Error::Xml`]), content urdf-rs rejects ([`Error::Urdf`]),
    /// duplicate names, missing links, several roots, cycles, zero axes, non-finite
    /// numbers and bad mimic joints, each naming the element and its line.
    ///
    /// # Examples
    /// ```
    /// use kinematics::{LoadOptions, Robot};
    /// let robot = Robot::from_urdf_str(
    ///     r#"<robot name="r"><link name="a"/><link name="b"/>
    ///        <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
    ///        <axis xyz="0 0 2"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    ///        </robot>"#,
    ///     &LoadOptions::default(),
    /// )
    /// .unwrap();
    /// assert_eq!(robot.joints[0].axis.z, 1.0); // normalised
    /// ```
    pub fn from_urdf_str(text: &str, options: &LoadOptions) -> Result<Robot> {
        parse(text, "<string>", options)
    }
}

/// What the XML pass learns about one element.
#[derive(Default)]
struct ElementInfo {
    line: u32,
    has_limit: bool,
    has_inertial: bool,
}

struct XmlInfo {
    links: HashMap<String, ElementInfo>,
    joints: HashMap<String, ElementInfo>,
    /// The text with single-value mesh scales expanded to three values.
    text: String,
}

fn xml_pass(text: &str, file: &str) -> Result<XmlInfo> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        Error::Xml {
            file: file.to_owned(),
            line: pos.row,
            column: pos.col,
            message: e.to_string(),
        }
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(Error::Urdf {
            file: file.to_owned(),
            message: format!(
                "the root element is <{}>, not <robot>",
                root.tag_name().name()
            ),
        });
    }
    let mut links: HashMap<String, ElementInfo> = HashMap::new();
    let mut joints: HashMap<String, ElementInfo> = HashMap::new();
    // Lines are counted incrementally: `Document::text_pos_at` scans from the start of
    // the text on every call, which made loading quadratic in the number of elements.
    let mut lines = LineCounter::new(text);
    for node in root.children().filter(|n| n.is_element()) {
        let (map, element) = match node.tag_name().name() {
            "link" => (&mut links, "link"),
            "joint" => (&mut joints, "joint"),
            _ => continue,
        };
        let line = lines.line_at(node.range().start);
        let name = node.attribute("name").unwrap_or_default().to_owned();
        if let Some(first) = map.get(&name) {
            return Err(Error::DuplicateName {
                file: file.to_owned(),
                element,
                name,
                line,
                first_line: first.line,
            });
        }
        let has_child = |tag: &str| node.children().any(|c| c.has_tag_name(tag));
        map.insert(
            name,
            ElementInfo {
                line,
                has_limit: has_child("limit"),
                has_inertial: has_child("inertial"),
            },
        );
    }
    // URDF allows `scale="s"` for a uniform mesh scale; urdf-rs wants three numbers.
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    for node in doc.descendants().filter(|n| n.has_tag_name("mesh")) {
        if let Some(attr) = node.attribute_node("scale") {
            let parts: Vec<&str> = attr.value().split_whitespace().collect();
            if parts.len() == 1 {
                edits.push((attr.range_value(), format!("{0} {0} {0}", parts[0])));
            }
        }
    }
    let mut fixed = text.to_owned();
    edits.sort_by_key(|(r, _)| std::cmp::Reverse(r.start));
    for (range, value) in edits {
        fixed.replace_range(range, &value);
    }
    Ok(XmlInfo {
        links,
        joints,
        text: fixed,
    })
}

/// 1-based line numbers of increasing byte offsets, in one pass over the text.
struct LineCounter<'a> {
    text: &'a [u8],
    offset: usize,
    line: u32,
}

impl<'a> LineCounter<'a> {
    fn new(text: &'a str) -> Self {
        LineCounter {
            text: text.as_bytes(),
            offset: 0,
            line: 1,
        }
    }

    /// The line of byte `offset`; offsets must not decrease between calls.
    fn line_at(&mut self, offset: usize) -> u32 {
        debug_assert!(offset >= self.offset, "offsets must increase");
        let newlines = self.text[self.offset..offset]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        self.line += u32::try_from(newlines).unwrap_or(u32::MAX);
        self.offset = offset;
        self.line
    }
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Checks that every number is finite, else names the field.
struct FiniteCheck<'a> {
    file: &'a str,
    element: &'static str,
    name: &'a str,
    line: u32,
}

impl FiniteCheck<'_> {
    fn check(&self, field: &str, values: &[f64]) -> Result<()> {
        if all_finite(values) {
            Ok(())
        } else {
            Err(Error::NonFinite {
                file: self.file.to_owned(),
                element: self.element,
                name: self.name.to_owned(),
                field: field.to_owned(),
                line: self.line,
            })
        }
    }

    fn pose(&self, what: &str, p: &urdf_rs::Pose) -> Result<Isometry3<f64>> {
        self.check(&format!("{what} xyz"), &p.xyz[..])?;
        self.check(&format!("{what} rpy"), &p.rpy[..])?;
        Ok(pose(p))
    }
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

fn geometry(
    g: &urdf_rs::Geometry,
    origin: &urdf_rs::Pose,
    name: &Option<String>,
    what: &str,
    check: &FiniteCheck<'_>,
    options: &LoadOptions,
    warnings: &mut Vec<Warning>,
) -> Result<Geometry> {
    let origin = check.pose(&format!("{what} origin"), origin)?;
    let shape = match g {
        urdf_rs::Geometry::Box { size } => {
            check.check(&format!("{what} box size"), &size[..])?;
            Shape::Box {
                size: Vector3::new(size[0], size[1], size[2]),
            }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            check.check(&format!("{what} cylinder"), &[*radius, *length])?;
            Shape::Cylinder {
                radius: *radius,
                length: *length,
            }
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            check.check(&format!("{what} capsule"), &[*radius, *length])?;
            Shape::Capsule {
                radius: *radius,
                length: *length,
            }
        }
        urdf_rs::Geometry::Sphere { radius } => {
            check.check(&format!("{what} sphere radius"), &[*radius])?;
            Shape::Sphere { radius: *radius }
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map_or(Vector3::repeat(1.0), |s| Vector3::new(s[0], s[1], s[2]));
            check.check(&format!("{what} mesh scale"), scale.as_slice())?;
            let path = resolve_mesh(filename, options);
            if path.is_none() {
                warnings.push(Warning {
                    file: check.file.to_owned(),
                    line: check.line,
                    element: format!("link '{}'", check.name),
                    message: format!("no package path resolves mesh '{filename}'"),
                });
            }
            Shape::Mesh {
                source: MeshSource {
                    uri: filename.clone(),
                    path,
                },
                scale,
            }
        }
    };
    Ok(Geometry {
        name: name.clone(),
        origin,
        shape,
    })
}

fn inertial(
    i: &urdf_rs::Inertial,
    check: &FiniteCheck<'_>,
    warnings: &mut Vec<Warning>,
) -> Result<Inertial> {
    let origin = check.pose("inertial origin", &i.origin)?;
    let t = &i.inertia;
    check.check("inertial mass", &[i.mass.value])?;
    check.check("inertia", &[t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz])?;
    let local = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let r = origin.rotation.to_rotation_matrix();
    let inertia = r.matrix() * local * r.matrix().transpose();
    let mut warn = |message: String| {
        warnings.push(Warning {
            file: check.file.to_owned(),
            line: check.line,
            element: format!("link '{}'", check.name),
            message,
        })
    };
    if i.mass.value < 0.0 {
        warn(format!("negative mass {}", i.mass.value));
    }
    let mut moments: Vec<f64> = SymmetricEigen::new(local)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    moments.sort_by(f64::total_cmp);
    let scale = moments[2].abs().max(f64::MIN_POSITIVE);
    if moments[0] < -TRIANGLE_SLACK * scale {
        warn(format!(
            "inertia is not positive semidefinite (principal moments {:.3e}, {:.3e}, {:.3e})",
            moments[0], moments[1], moments[2]
        ));
    } else if moments[0] + moments[1] < moments[2] * (1.0 - TRIANGLE_SLACK) {
        warn(format!(
            "inertia breaks the triangle inequality: {:.3e} + {:.3e} < {:.3e}",
            moments[0], moments[1], moments[2]
        ));
    }
    Ok(Inertial {
        mass: i.mass.value,
        com: origin.translation.vector,
        inertia,
    })
}

fn joint_kind(t: &urdf_rs::JointType) -> JointKind {
    match t {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        urdf_rs::JointType::Floating => JointKind::Floating,
        urdf_rs::JointType::Planar => JointKind::Planar,
        urdf_rs::JointType::Spherical => JointKind::Spherical,
    }
}

fn parse(text: &str, file: &str, options: &LoadOptions) -> Result<Robot> {
    let info = xml_pass(text, file)?;
    let urdf = urdf_rs::read_from_string(&info.text).map_err(|e| Error::Urdf {
        file: file.to_owned(),
        message: e.to_string(),
    })?;
    if urdf.links.is_empty() {
        return Err(Error::NoLinks {
            file: file.to_owned(),
        });
    }
    let mut warnings = Vec::new();
    let link_line = |name: &str| info.links.get(name).map_or(0, |i| i.line);
    let joint_line = |name: &str| info.joints.get(name).map_or(0, |i| i.line);

    let mut links = Vec::with_capacity(urdf.links.len());
    let mut link_ids: HashMap<&str, LinkId> = HashMap::with_capacity(urdf.links.len());
    for (index, l) in urdf.links.iter().enumerate() {
        let line = link_line(&l.name);
        let check = FiniteCheck {
            file,
            element: "link",
            name: &l.name,
            line,
        };
        let has_inertial = info.links.get(&l.name).is_some_and(|i| i.has_inertial);
        let inertial = if has_inertial {
            Some(inertial(&l.inertial, &check, &mut warnings)?)
        } else {
            None
        };
        let mut collisions = Vec::with_capacity(l.collision.len());
        for c in &l.collision {
            collisions.push(geometry(
                &c.geometry,
                &c.origin,
                &c.name,
                "collision",
                &check,
                options,
                &mut warnings,
            )?);
        }
        let mut visuals = Vec::with_capacity(l.visual.len());
        for v in &l.visual {
            visuals.push(geometry(
                &v.geometry,
                &v.origin,
                &v.name,
                "visual",
                &check,
                options,
                &mut warnings,
            )?);
        }
        link_ids.insert(&l.name, LinkId(index));
        links.push(Link {
            name: l.name.clone(),
            parent_joint: None,
            child_joints: Vec::new(),
            inertial,
            collisions,
            visuals,
            line,
        });
    }

    let joint_ids: HashMap<&str, JointId> = urdf
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.as_str(), JointId(i)))
        .collect();
    let mut joints = Vec::with_capacity(urdf.joints.len());
    for (index, j) in urdf.joints.iter().enumerate() {
        let line = joint_line(&j.name);
        let check = FiniteCheck {
            file,
            element: "joint",
            name: &j.name,
            line,
        };
        let find = |name: &str, role: &'static str| {
            link_ids
                .get(name)
                .copied()
                .ok_or_else(|| Error::MissingLink {
                    file: file.to_owned(),
                    joint: j.name.clone(),
                    role,
                    link: name.to_owned(),
                    line,
                })
        };
        let parent = find(&j.parent.link, "parent")?;
        let child = find(&j.child.link, "child")?;
        let origin = check.pose("origin", &j.origin)?;
        check.check("axis xyz", &j.axis.xyz[..])?;
        let axis = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
        let kind = joint_kind(&j.joint_type);
        let axis = match Unit::try_new(axis, f64::MIN_POSITIVE.sqrt()) {
            Some(a) => a,
            // A fixed joint's axis is never used; the spec only needs a nonzero one where it moves.
            None if kind == JointKind::Fixed => Vector3::x_axis(),
            None => {
                return Err(Error::ZeroAxis {
                    file: file.to_owned(),
                    joint: j.name.clone(),
                    line,
                });
            }
        };
        let has_limit = info.joints.get(&j.name).is_some_and(|i| i.has_limit);
        let limit = if has_limit {
            let l = &j.limit;
            check.check("limit effort/velocity", &[l.effort, l.velocity])?;
            if l.lower.is_nan() || l.upper.is_nan() {
                return Err(Error::NonFinite {
                    file: file.to_owned(),
                    element: "joint",
                    name: j.name.clone(),
                    field: "limit lower/upper".into(),
                    line,
                });
            }
            if l.lower > l.upper {
                warnings.push(Warning {
                    file: file.to_owned(),
                    line,
                    element: format!("joint '{}'", j.name),
                    message: format!("limit lower {} > upper {}", l.lower, l.upper),
                });
            }
            // A continuous joint has no position limits, whatever <limit> says.
            let (lower, upper) = if kind == JointKind::Continuous {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (l.lower, l.upper)
            };
            Some(Limit {
                lower,
                upper,
                effort: l.effort,
                velocity: l.velocity,
            })
        } else {
            None
        };
        let (damping, friction) = j
            .dynamics
            .as_ref()
            .map_or((0.0, 0.0), |d| (d.damping, d.friction));
        check.check("dynamics", &[damping, friction])?;
        let mimic = match &j.mimic {
            None => None,
            Some(m) => {
                let leader = *joint_ids
                    .get(m.joint.as_str())
                    .ok_or_else(|| Error::BadMimic {
                        file: file.to_owned(),
                        joint: j.name.clone(),
                        leader: m.joint.clone(),
                        reason: "no joint has that name",
                        line,
                    })?;
                let multiplier = m.multiplier.unwrap_or(1.0);
                let offset = m.offset.unwrap_or(0.0);
                check.check("mimic", &[multiplier, offset])?;
                Some(Mimic {
                    leader,
                    multiplier,
                    offset,
                })
            }
        };
        if let Some(previous) = links[child.0].parent_joint {
            return Err(Error::MultipleParents {
                file: file.to_owned(),
                link: j.child.link.clone(),
                joint: j.name.clone(),
                other_joint: urdf.joints[previous.0].name.clone(),
                line,
            });
        }
        links[child.0].parent_joint = Some(JointId(index));
        links[parent.0].child_joints.push(JointId(index));
        joints.push(Joint {
            name: j.name.clone(),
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
        });
    }

    // Mimic leaders must move, and mimic relations must end at a joint that mimics none.
    for (index, joint) in joints.iter().enumerate() {
        let Some(mimic) = joint.mimic else { continue };
        let fail = |reason| Error::BadMimic {
            file: file.to_owned(),
            joint: joint.name.clone(),
            leader: joints[mimic.leader.0].name.clone(),
            reason,
            line: joint.line,
        };
        if !joints[mimic.leader.0].kind.is_one_dof() || !joint.kind.is_one_dof() {
            return Err(fail(
                "both joints must be revolute, continuous or prismatic",
            ));
        }
        let mut cur = mimic.leader;
        for _ in 0..=joints.len() {
            if cur.0 == index {
                return Err(fail("mimic joints follow each other in a circle"));
            }
            match joints[cur.0].mimic {
                Some(m) => cur = m.leader,
                None => break,
            }
        }
    }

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
    for joint in &joints {
        let link = &links[joint.child.0];
        if joint.kind != JointKind::Fixed && link.inertial.is_none_or(|i| i.mass <= 0.0) {
            warnings.push(Warning {
                file: file.to_owned(),
                line: link.line,
                element: format!("link '{}'", link.name),
                message: format!("moves with joint '{}' but has no mass", joint.name),
            });
        }
    }
    Ok(Robot {
        name: urdf.name,
        source: file.to_owned(),
        links,
        joints,
        root,
        warnings,
    })
}
