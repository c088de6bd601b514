//! The scenario file's schema (TOML, DESIGN.md "A scenario file"): typed serde structs,
//! unknown keys rejected so a typo is an error, not a silent default. Words are enums
//! (`[task] space`, `[solver] method`, `[simulation] integrator`, `damping = "modal"`, the
//! `[command]` words), read by [`one_of`] so that a bad one says which words the key
//! takes; numbers, sizes and references are checked by [`crate::spec`] right after the
//! file is read. The same sections are the Python `Controller(...)` arguments
//! ([`ContactArguments`] beside them).

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Deserialize;
use serde::de::{Deserializer, Error as _};

use control::{SelfMotion, TorqueLimit};
use kinematics::TaskSpace;
use simulation::Integrator;
use solver::Method;

/// Reads one of `words` (the key's words and what they mean); any other word is an error
/// naming them: `must be "a", "b" or "c", got "x"`.
pub(crate) fn words<'de, D: Deserializer<'de>, T: Clone>(
    d: D,
    words: &[(&str, T)],
) -> Result<T, D::Error> {
    let s = String::deserialize(d)?;
    one_of(&s, words).map_err(D::Error::custom)
}

/// `s` as one of `words`, or the message naming them.
pub fn one_of<T: Clone>(s: &str, words: &[(&str, T)]) -> Result<T, String> {
    words
        .iter()
        .find(|(w, _)| *w == s)
        .map(|(_, t)| t.clone())
        .ok_or_else(|| {
            format!(
                "must be {}, got \"{s}\"",
                listing(words.iter().map(|(w, _)| *w))
            )
        })
}

/// `"a", "b" or "c"`.
fn listing<'a>(words: impl ExactSizeIterator<Item = &'a str>) -> String {
    let n = words.len();
    let mut out = String::new();
    for (i, w) in words.enumerate() {
        if i > 0 {
            out.push_str(if i + 1 == n { " or " } else { ", " });
        }
        out.push_str(&format!("\"{w}\""));
    }
    out
}

/// The words of `[task] space`.
pub const SPACES: [(&str, TaskSpace); 2] = [
    ("planar", TaskSpace::Planar),
    ("spatial", TaskSpace::Spatial),
];

/// `"planar"` or `"spatial"`.
fn space<'de, D: Deserializer<'de>>(d: D) -> Result<TaskSpace, D::Error> {
    words(d, &SPACES)
}

/// A method's name ([`Method`]'s own words and message).
fn method<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Method>, D::Error> {
    let s = String::deserialize(d)?;
    s.parse()
        .map(Some)
        .map_err(|e: solver::Error| D::Error::custom(e))
}

/// `"rk4"` or `"symplectic"`.
fn integrator<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Integrator>, D::Error> {
    words(
        d,
        &[
            ("rk4", Integrator::Rk4),
            ("symplectic", Integrator::SemiImplicitEuler),
        ],
    )
    .map(Some)
}

/// A matrix in a scenario: one number (times identity), a diagonal, or full rows.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(
    untagged,
    expecting = "a number, a list of numbers (a diagonal) or a list of rows"
)]
pub enum MatrixSpec {
    /// `x`: x times the identity.
    Scalar(f64),
    /// `[a, b, c]`: a diagonal.
    Diagonal(Vec<f64>),
    /// `[[..], [..]]`: rows of a full matrix.
    Full(Vec<Vec<f64>>),
}

/// `[simulation] damping`: a matrix, or the modal rule.
#[derive(Debug, Clone, PartialEq)]
pub enum DampingSpec {
    /// `"modal"`: every mode of the linearised closed chain damped with `damping_ratio`.
    Modal,
    /// A number (times identity), a diagonal or full rows \[N m s/rad\].
    Matrix(MatrixSpec),
}

impl<'de> Deserialize<'de> for DampingSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged, expecting = "a number, a diagonal, a matrix or \"modal\"")]
        enum Given {
            Word(String),
            Matrix(MatrixSpec),
        }
        match Given::deserialize(d)? {
            Given::Word(w) if w == "modal" => Ok(DampingSpec::Modal),
            Given::Word(w) => Err(D::Error::custom(format!(
                "must be a number, a diagonal, a matrix or \"modal\", got \"{w}\""
            ))),
            Given::Matrix(m) => Ok(DampingSpec::Matrix(m)),
        }
    }
}

/// A number or a word of a `[command]` key.
#[derive(Deserialize)]
#[serde(untagged)]
enum NumberOrWord {
    Word(String),
    Number(f64),
    List(Vec<f64>),
}

/// `[command] torque_limit`: `"urdf"`, `"none"` or one limit per joint.
fn torque_limit<'de, D: Deserializer<'de>>(d: D) -> Result<Option<TorqueLimit>, D::Error> {
    let bad = |got: String| {
        D::Error::custom(format!(
            "must be \"urdf\", \"none\" or one limit per joint, got {got}"
        ))
    };
    match NumberOrWord::deserialize(d).map_err(|_| bad("another type".into()))? {
        NumberOrWord::Word(w) => match w.as_str() {
            "urdf" => Ok(Some(TorqueLimit::Urdf)),
            "none" => Ok(Some(TorqueLimit::Off)),
            _ => Err(bad(format!("\"{w}\""))),
        },
        NumberOrWord::List(v) => Ok(Some(TorqueLimit::Values(v))),
        NumberOrWord::Number(x) => Err(bad(x.to_string())),
    }
}

/// `[command] self_motion_stiffness`: a number, `"default"` or `"none"`.
fn self_motion<'de, D: Deserializer<'de>>(d: D) -> Result<Option<SelfMotion>, D::Error> {
    let bad = |got: String| {
        D::Error::custom(format!(
            "must be a number, \"default\" or \"none\", got {got}"
        ))
    };
    match NumberOrWord::deserialize(d).map_err(|_| bad("another type".into()))? {
        NumberOrWord::Word(w) => match w.as_str() {
            "default" => Ok(Some(SelfMotion::Default)),
            "none" => Ok(Some(SelfMotion::Off)),
            _ => Err(bad(format!("\"{w}\""))),
        },
        NumberOrWord::Number(k) => Ok(Some(SelfMotion::Stiffness(k))),
        NumberOrWord::List(v) => Err(bad(format!("{} numbers", v.len()))),
    }
}

/// `[command] preset`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// `"default"`: [`control::RobotOptions::default`].
    Default,
    /// `"robot"`: [`control::RobotOptions::robot`].
    Robot,
    /// `"off"`: [`control::RobotOptions::off`].
    Off,
}

fn preset<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Preset>, D::Error> {
    words(
        d,
        &[
            ("default", Preset::Default),
            ("robot", Preset::Robot),
            ("off", Preset::Off),
        ],
    )
    .map(Some)
}

/// `[command] contact_detection`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detection {
    /// `"given"`: the caller says whether the contact is made.
    Given,
    /// `"wrench"`: from the measured force, with hysteresis.
    Wrench,
}

fn detection<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Detection>, D::Error> {
    words(
        d,
        &[("given", Detection::Given), ("wrench", Detection::Wrench)],
    )
    .map(Some)
}

/// `[robot]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// URDF path, relative to the scenario file.
    pub urdf: PathBuf,
    /// The chain's base link.
    pub base: String,
    /// The chain's tip link (the contact is on it).
    pub tip: String,
    /// Contact point in the tip link's frame \[m\].
    #[serde(default)]
    pub tip_point: [f64; 3],
    /// Roots for `package://` URIs, relative to the scenario file.
    #[serde(default)]
    pub package_paths: Vec<PathBuf>,
}

/// `[state]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateSection {
    /// Joint positions by name \[rad or m\]; chain joints not named are 0, joints off the
    /// chain lock at the value given.
    #[serde(default)]
    pub q: BTreeMap<String, f64>,
}

/// `[task]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskSection {
    /// `planar` or `spatial` (no default).
    #[serde(deserialize_with = "space")]
    pub space: TaskSpace,
    /// Task frame orientation at the contact point, relative to the base (URDF rpy) \[rad\]
    /// (default zero).
    pub rpy: Option<[f64; 3]>,
    /// The same orientation as a rotation matrix (rows), instead of `rpy`.
    pub rotation: Option<[[f64; 3]; 3]>,
}

/// `[object]`: the compliant task object at the contact.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSection {
    /// `C_o` in the task frame (l × l) \[m/N, rad/(N m)\].
    pub compliance: MatrixSpec,
    /// Optional viscous damping of the object (l × l) \[N s/m, N m s/rad\].
    pub damping: Option<MatrixSpec>,
}

/// `[contact]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSection {
    /// Target compliance `C*_c` over the targeted rows.
    pub compliance: MatrixSpec,
    /// Weights per targeted row (default 1).
    pub weight: Option<Vec<f64>>,
    /// Targeted rows of the task frame (default all).
    pub rows: Option<Vec<usize>>,
}

/// `[[point]]`: an explicit virtual end-point.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSection {
    /// Its name.
    pub name: String,
    /// The link it is on.
    pub link: String,
    /// Position in the link's frame \[m\].
    #[serde(default)]
    pub offset: [f64; 3],
    /// Frame orientation relative to the base (URDF rpy) \[rad\] (default zero).
    pub rpy: Option<[f64; 3]>,
    /// The same orientation as a rotation matrix (rows), instead of `rpy`.
    pub rotation: Option<[[f64; 3]; 3]>,
    /// Target compliance over the targeted rows.
    pub compliance: MatrixSpec,
    /// Weights per targeted row (default 1).
    pub weight: Option<Vec<f64>>,
    /// Targeted rows of the point frame (default all).
    pub rows: Option<Vec<usize>>,
}

/// `[[obstacle]]`: a mesh file or one primitive, with a pose.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSection {
    /// Optional name (default `obstacle<i>`).
    pub name: Option<String>,
    /// A mesh file (STL, OBJ, DAE), relative to the scenario file.
    pub mesh: Option<PathBuf>,
    /// Mesh scale (default 1).
    pub scale: Option<[f64; 3]>,
    /// A box: full side lengths \[m\].
    #[serde(rename = "box")]
    pub cuboid: Option<[f64; 3]>,
    /// A sphere: radius \[m\].
    pub sphere: Option<f64>,
    /// A cylinder along its z: \[radius, height\] \[m\].
    pub cylinder: Option<[f64; 2]>,
    /// A capsule along its z: \[radius, length of the segment between the caps' centres\]
    /// \[m\].
    pub capsule: Option<[f64; 2]>,
    /// Position \[m\].
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Orientation (URDF rpy) \[rad\].
    #[serde(default)]
    pub rpy: [f64; 3],
}

/// `[obstacle_policy]`: how obstacles turn into virtual end-points.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicySection {
    /// A link closer than this to an obstacle gets a virtual end-point \[m\].
    pub within: f64,
    /// Hysteresis: a chosen point is kept until its link is farther than `within +
    /// margin` \[m\] (default [`control::DEFAULT_MARGIN`]).
    pub margin: Option<f64>,
    /// Target compliance in the point's frame (first axis toward the obstacle), over the
    /// targeted rows.
    pub compliance: MatrixSpec,
    /// Weights per targeted row (default 1).
    pub weight: Option<Vec<f64>>,
    /// Targeted rows (default all).
    pub rows: Option<Vec<usize>>,
}

/// `[solver]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    /// `paper` (default), `active-stiffness`, `free-end` or `exact`.
    #[serde(default, deserialize_with = "method")]
    pub method: Option<Method>,
    /// Relative rank tolerance (default 1e-9).
    pub rank_tolerance: Option<f64>,
    /// Stiffness on the null space of A for `exact`.
    pub null_space_stiffness: Option<f64>,
}

/// `[command]`: what a real robot needs of the command (issue 16; README "On a real
/// robot"). Every key is optional; absent keys keep `control::RobotOptions::default()`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandSection {
    /// `"default"` (transition and ramp on, the rest off), `"robot"` (everything on:
    /// tank, URDF torque limits, 1000 N m/s rate limit, self-motion stiffness) or `"off"`
    /// (the bare law of eq. 32); the other keys then change single options.
    #[serde(default, deserialize_with = "preset")]
    pub preset: Option<Preset>,
    /// The tick period of `multipoint step --states` \[s\] (default 1e-3).
    pub period: Option<f64>,
    /// The stiffness transition (default true).
    pub transition: Option<bool>,
    /// Largest change of an entry of the applied `K_j` \[N m/rad per s\] (default 2000).
    pub stiffness_rate: Option<f64>,
    /// Largest change of the torque the stiffness change makes \[N m/s\] (default 300).
    pub transition_torque_rate: Option<f64>,
    /// Start from the gravity-compensation command (default true).
    pub ramp: Option<bool>,
    /// The energy tank (default false).
    pub tank: Option<bool>,
    /// Tank level at start, on top of what the ramp draws \[J\] (default 0.5).
    pub tank_initial: Option<f64>,
    /// Tank cap \[J\] (default 2).
    pub tank_max: Option<f64>,
    /// Tank level below which it pays nothing \[J\] (default 0).
    pub tank_min: Option<f64>,
    /// Share of the damping's dissipation that fills the tank \[-\] (default 0.9).
    pub tank_fill: Option<f64>,
    /// `"urdf"` (the joints' `<limit effort>`) or one limit per joint \[N m or N\]
    /// (default none).
    #[serde(default, deserialize_with = "torque_limit")]
    pub torque_limit: Option<TorqueLimit>,
    /// Torque-rate limit \[N m/s\] (default none).
    pub torque_rate_limit: Option<f64>,
    /// Margin to a URDF position limit that is reported \[rad or m\] (default 0.05).
    pub position_margin: Option<f64>,
    /// Gain of the spring pushing a joint out of that margin \[N m/rad\] (default none).
    pub position_repulsion: Option<f64>,
    /// `"given"` (default: in contact; `multipoint step` states may say `"contact"`) or
    /// `"wrench"` (from a measured force with hysteresis).
    #[serde(default, deserialize_with = "detection")]
    pub contact_detection: Option<Detection>,
    /// With `"wrench"`: force at which the contact counts as made \[N\].
    pub contact_make: Option<f64>,
    /// With `"wrench"`: force at which it counts as lost \[N\] (below `contact_make`).
    pub contact_lose: Option<f64>,
    /// The free arm's smallest stiffness eigenvalue \[N m/rad\] (default a tenth of the
    /// targets' mean joint stiffness).
    pub free_arm_floor: Option<f64>,
    /// The self-motion stiffness `P^T K_n P`: a number \[N m/rad\] or `"default"` (the
    /// targets' mean joint stiffness); default none.
    #[serde(default, deserialize_with = "self_motion")]
    pub self_motion_stiffness: Option<SelfMotion>,
}

/// `[[simulation.force]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceSection {
    /// `contact` or a point's name.
    pub at: String,
    /// Force (and moment) in the point's frame, l values \[N, N m\].
    pub value: Vec<f64>,
    /// Start time \[s\].
    #[serde(default)]
    pub start: f64,
}

/// One entry of `[simulation] object_removed`: the task object is taken away at `from`
/// and put back at `until`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RemovalSection {
    /// When it is taken away \[s\].
    pub from: f64,
    /// When it is put back, with its rest pose of the start \[s\] (default: never, it
    /// stays away for the rest of the run).
    pub until: Option<f64>,
}

impl RemovalSection {
    /// `[from, until)` \[s\], `until` infinite when not given.
    pub fn interval(&self) -> [f64; 2] {
        [self.from, self.until.unwrap_or(f64::INFINITY)]
    }
}

/// `[simulation]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// Simulated time \[s\].
    pub duration: f64,
    /// Integration step \[s\] (default 1e-4).
    pub dt: Option<f64>,
    /// Joint damping `B_j`: a scalar (times identity), diagonal or matrix \[N m s/rad\],
    /// or `"modal"`.
    pub damping: Option<DampingSpec>,
    /// With `damping = "modal"`: the damping ratio of every mode with stiffness
    /// (default 0.7) \[-\].
    pub damping_ratio: Option<f64>,
    /// With `damping = "modal"`: the rate at which a mode without stiffness stops
    /// \[1/s\] (default `2 damping_ratio ω_min`, ω_min the softest stiff mode's frequency).
    pub free_mode_rate: Option<f64>,
    /// Contact between the links and the `[[obstacle]]`s (default true).
    pub contact: Option<bool>,
    /// The contact's stiffness \[N/m\] (default 1e5).
    pub contact_stiffness: Option<f64>,
    /// The contact's damping \[N s/m\] (default 100).
    pub contact_damping: Option<f64>,
    /// Gravity in the base frame \[m/s^2\] (default none).
    pub gravity: Option<[f64; 3]>,
    /// Add gravity compensation to the controller (default false).
    #[serde(default)]
    pub gravity_compensation: bool,
    /// `rk4` (default) or `symplectic`.
    #[serde(default, deserialize_with = "integrator")]
    pub integrator: Option<Integrator>,
    /// Re-solve K_j every control step from the current state (default true).
    pub resolve: Option<bool>,
    /// External forces.
    #[serde(default, rename = "force")]
    pub forces: Vec<ForceSection>,
    /// When the task object is taken away (and put back): `[{ from = 1.0, until = 2.0 }]`
    /// \[s\], in time order (default never). Meanwhile the object's spring and damper and
    /// the `[[simulation.force]]`s at the contact exert nothing, and the controller learns
    /// it as `[command] contact_detection` says: told (`"given"`) or from the object's
    /// force at the contact (`"wrench"`).
    #[serde(default)]
    pub object_removed: Vec<RemovalSection>,
}

/// The whole file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// `[robot]`.
    pub robot: RobotSection,
    /// `[state]`.
    #[serde(default)]
    pub state: StateSection,
    /// `[task]`.
    pub task: TaskSection,
    /// `[object]` (omit for a free end point).
    pub object: Option<ObjectSection>,
    /// `[contact]`.
    pub contact: ContactSection,
    /// `[[point]]`s.
    #[serde(default, rename = "point")]
    pub points: Vec<PointSection>,
    /// `[[obstacle]]`s.
    #[serde(default, rename = "obstacle")]
    pub obstacles: Vec<ObstacleSection>,
    /// `[obstacle_policy]`.
    pub obstacle_policy: Option<PolicySection>,
    /// `[solver]`.
    #[serde(default)]
    pub solver: SolverSection,
    /// `[simulation]`.
    pub simulation: Option<SimulationSection>,
    /// `[command]`.
    #[serde(default)]
    pub command: CommandSection,
}

/// The Python `Controller(contact={...})` argument: the contact point and its frame's
/// orientation (a scenario's `[robot] tip_point` and `[task] rpy` or `rotation`) with its
/// target (`[contact]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactArguments {
    /// The contact point in the tip link's frame \[m\] (`[robot] tip_point`).
    #[serde(default)]
    pub offset: [f64; 3],
    /// The task frame's orientation (URDF rpy) \[rad\] (`[task] rpy`).
    pub rpy: Option<[f64; 3]>,
    /// ... or as a rotation matrix (`[task] rotation`).
    pub rotation: Option<[[f64; 3]; 3]>,
    /// Target compliance `C*_c` over the targeted rows.
    pub compliance: MatrixSpec,
    /// Weights per targeted row (default 1).
    pub weight: Option<Vec<f64>>,
    /// Targeted rows of the task frame (default all).
    pub rows: Option<Vec<usize>>,
}

impl ContactArguments {
    /// The `[contact]` section of these arguments.
    pub fn target(&self) -> ContactSection {
        ContactSection {
            compliance: self.compliance.clone(),
            weight: self.weight.clone(),
            rows: self.rows.clone(),
        }
    }
}
