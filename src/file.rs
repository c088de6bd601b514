//! The scenario file's schema (TOML, DESIGN.md "A scenario file"): plain serde structs,
//! unknown keys rejected so a typo is an error, not a silent default.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Deserialize;

/// A matrix in a scenario: one number (times identity), a diagonal, or full rows.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum MatrixSpec {
    /// `x`: x times the identity.
    Scalar(f64),
    /// `[a, b, c]`: a diagonal.
    Diagonal(Vec<f64>),
    /// `[[..], [..]]`: rows of a full matrix.
    Full(Vec<Vec<f64>>),
}

/// `[simulation] damping`: a matrix, or the name of a rule.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum DampingSpec {
    /// `"modal"`: every mode of the linearised closed chain damped with `damping_ratio`.
    Rule(String),
    /// A number (times identity), a diagonal or full rows \[N m s/rad\].
    Matrix(MatrixSpec),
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
    pub space: String,
    /// Task frame orientation at the contact point, relative to the base (URDF rpy) \[rad\].
    #[serde(default)]
    pub rpy: [f64; 3],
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
    /// Frame orientation relative to the base (URDF rpy) \[rad\].
    #[serde(default)]
    pub rpy: [f64; 3],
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
    pub method: Option<String>,
    /// Relative rank tolerance (default 1e-9).
    pub rank_tolerance: Option<f64>,
    /// Stiffness on the null space of A for `exact`.
    pub null_space_stiffness: Option<f64>,
}

/// A number or a word (`[command] torque_limit = "urdf"` or a list,
/// `self_motion_stiffness = "default"` or a number).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum ValueOrWord {
    /// A word.
    Word(String),
    /// One number.
    Number(f64),
    /// One number per joint.
    List(Vec<f64>),
}

/// `[command]`: what a real robot needs of the command (issue 16; README "On a real
/// robot"). Every key is optional; absent keys keep `control::RobotOptions::default()`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandSection {
    /// `"default"` (transition and ramp on, the rest off), `"robot"` (everything on:
    /// tank, URDF torque limits, 1000 N m/s rate limit, self-motion stiffness) or `"off"`
    /// (the bare law of eq. 32); the other keys then change single options.
    pub preset: Option<String>,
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
    pub torque_limit: Option<ValueOrWord>,
    /// Torque-rate limit \[N m/s\] (default none).
    pub torque_rate_limit: Option<f64>,
    /// Margin to a URDF position limit that is reported \[rad or m\] (default 0.05).
    pub position_margin: Option<f64>,
    /// Gain of the spring pushing a joint out of that margin \[N m/rad\] (default none).
    pub position_repulsion: Option<f64>,
    /// `"given"` (default: in contact; `multipoint step` states may say `"contact"`) or
    /// `"wrench"` (from a measured force with hysteresis).
    pub contact_detection: Option<String>,
    /// With `"wrench"`: force at which the contact counts as made \[N\].
    pub contact_make: Option<f64>,
    /// With `"wrench"`: force at which it counts as lost \[N\] (below `contact_make`).
    pub contact_lose: Option<f64>,
    /// The free arm's smallest stiffness eigenvalue \[N m/rad\] (default a tenth of the
    /// targets' mean joint stiffness).
    pub free_arm_floor: Option<f64>,
    /// The self-motion stiffness `P^T K_n P`: a number \[N m/rad\] or `"default"` (the
    /// targets' mean joint stiffness); default none.
    pub self_motion_stiffness: Option<ValueOrWord>,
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
    pub integrator: Option<String>,
    /// Re-solve K_j every control step from the current state (default true).
    pub resolve: Option<bool>,
    /// External forces.
    #[serde(default, rename = "force")]
    pub forces: Vec<ForceSection>,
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
