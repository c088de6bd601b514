//! The scene the page draws, as the JSON embedded in it (`<script id="scene"
//! type="application/json">`). Every length is in metres, every force in newtons, every
//! pose `[x, y, z, qx, qy, qz, qw]` in the chain's base frame (z up) unless a field says
//! otherwise. Arrays of numbers per frame are `f32` in base64 ([`crate::encode`]).

use nalgebra::Isometry3;
use serde::Serialize;

use crate::encode::QuantisedMesh;

/// The format tag the page checks before drawing.
pub const FORMAT: &str = "multipoint-replay/1";

/// A pose as `[x, y, z, qx, qy, qz, qw]` (three.js's quaternion order).
pub fn pose7(p: &Isometry3<f64>) -> [f64; 7] {
    let t = p.translation.vector;
    let q = p.rotation.quaternion();
    [t.x, t.y, t.z, q.i, q.j, q.k, q.w]
}

/// The whole scene.
#[derive(Debug, Clone, Serialize)]
pub struct Scene {
    /// [`FORMAT`].
    pub format: &'static str,
    /// The page's title (scenario and method, or the URDF).
    pub title: String,
    /// `"planar"` (the plane z = 0, drawn as a grid, viewed from above) or `"spatial"`.
    pub space: &'static str,
    /// The triangle meshes, shared by the shapes that name them.
    pub meshes: Vec<QuantisedMesh>,
    /// The links drawn, in the order of [`Frames::poses`].
    pub links: Vec<Link>,
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The recorded frames.
    pub frames: Frames,
    /// The task object (`None` without one).
    pub object: Option<Object>,
    /// The chosen points with their ellipsoids, one track per point name.
    pub points: Vec<PointTrack>,
    /// The obstacles' contact forces on the links (`None` without contact).
    pub contacts: Option<Contacts>,
    /// The displacement panel (empty for a robot alone).
    pub panel: Vec<PanelPoint>,
    /// The joints' axes (for `multipoint view`; empty otherwise).
    pub joints: Vec<JointAxis>,
    /// How ellipsoids and arrows are scaled.
    pub scales: Scales,
    /// What could not be drawn (meshes that are missing or do not read), shown on the
    /// page.
    pub warnings: Vec<String>,
    /// A sweep's samples as point clouds ([`crate::cloud`]); absent from other pages.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cloud: Option<Cloud>,
}

/// A link's shapes, in its frame.
#[derive(Debug, Clone, Serialize)]
pub struct Link {
    /// Its URDF name.
    pub name: String,
    /// Its visual shapes (drawn with the "meshes" toggle; the collision shapes stand in
    /// when it has none, see `visual_from_collision`).
    pub visual: Vec<Shape>,
    /// Whether `visual` is the collision geometry, because the link has no visual.
    pub visual_from_collision: bool,
    /// Its collision shapes (the "collision" toggle).
    pub collision: Vec<Shape>,
}

/// A shape in its parent's frame (URDF conventions: cylinders and capsules along z,
/// sizes full lengths).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Shape {
    /// `box`, `sphere`, `cylinder`, `capsule` or `mesh`.
    pub kind: &'static str,
    /// The shape's frame in its parent's frame.
    pub origin: [f64; 7],
    /// A box's side lengths \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub size: Option<[f64; 3]>,
    /// A sphere's, cylinder's or capsule's radius \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// A cylinder's length, or a capsule's cylindrical part \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// A mesh: its index in [`Scene::meshes`] (already scaled).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mesh: Option<usize>,
}

/// An obstacle.
#[derive(Debug, Clone, Serialize)]
pub struct Obstacle {
    /// Its name.
    pub name: String,
    /// Its shape, posed in the base frame.
    pub shape: Shape,
}

/// The frames of the replay: times and every link's pose.
#[derive(Debug, Clone, Serialize)]
pub struct Frames {
    /// Number of frames.
    pub count: usize,
    /// Time of each frame \[s\] (`f32`, base64).
    pub time: String,
    /// Per frame, per link of [`Scene::links`]: its pose (7 `f32`, base64), from our FK.
    pub poses: String,
}

/// The task object: a spring on the contact frame.
#[derive(Debug, Clone, Serialize)]
pub struct Object {
    /// The spring's rest frame: the contact frame at the start.
    pub rest: [f64; 7],
    /// Per frame, the contact point \[m\] (3 `f32`, base64).
    pub contact: String,
    /// Per frame, the object's force on the contact point, translational part in base
    /// axes \[N\] (3 `f32`, base64).
    pub force: String,
}

/// One point name's frames: where it is and its ellipsoids. A point chosen near an
/// obstacle is present only in the frames whose selection chose it.
#[derive(Debug, Clone, Serialize)]
pub struct PointTrack {
    /// The point's name (`contact`, an explicit point's, `near_<obstacle>`).
    pub name: String,
    /// Per frame, 21 `f32` (base64): present (1) or not (0); position \[m\]; the
    /// ellipsoid of `C_true` (quaternion of its axes, then its three semi-axes \[m\]; all
    /// NaN when the closed chain does not restrain the point); the target's ellipsoid
    /// (the same seven numbers for `C*`).
    pub frames: String,
}

/// Per frame, the contact forces of the obstacles on the links.
#[derive(Debug, Clone, Serialize)]
pub struct Contacts {
    /// Per frame, the index of its first arrow in `arrows`, then the total (`count + 1`
    /// `u32`, base64).
    pub offsets: String,
    /// Per arrow: the witness point on the link \[m\], then the force on the link \[N\]
    /// (6 `f32`, base64).
    pub arrows: String,
}

/// One tracked point in the panel.
#[derive(Debug, Clone, Serialize)]
pub struct PanelPoint {
    /// Its name.
    pub name: String,
    /// The names of its targeted rows in its frame (`x`, `y`, `z`, `rx`, `ry`, `rz`).
    pub rows: Vec<String>,
    /// Per frame, its displacement from its initial pose on those rows, in its frame
    /// \[m, rad\] (`f32`, base64).
    pub displacement: String,
    /// Per frame, the target displacement `C* f` on those rows, with `f` the external
    /// forces applied at the point by then \[m, rad\] (`f32`, base64).
    pub target: String,
}

/// A joint's axis at the page's configuration.
#[derive(Debug, Clone, Serialize)]
pub struct JointAxis {
    /// The joint's name.
    pub name: String,
    /// `revolute` or `prismatic`.
    pub motion: &'static str,
    /// The joint frame's origin \[m\].
    pub origin: [f64; 3],
    /// The unit axis, base axes.
    pub axis: [f64; 3],
}

/// The scales of what is drawn to scale.
#[derive(Debug, Clone, Serialize)]
pub struct Scales {
    /// The ellipsoids are `{C f : |f| = F}` for this `F` \[N\]: their semi-axes are `F`
    /// times the eigenvalues of the translational block of the compliance \[m\].
    pub ellipsoid_force: f64,
    /// Force arrows are this long per newton \[m/N\].
    pub arrow_per_newton: f64,
    /// The scene's size \[m\] (the camera's distance and the grid follow from it).
    pub extent: f64,
}

/// A sweep's samples: per targeted point, where it is at every shown sample's
/// configuration, and per metric the colour of every shown sample.
#[derive(Debug, Clone, Serialize)]
pub struct Cloud {
    /// Samples in the sweep.
    pub samples: usize,
    /// The samples shown: every `stride`-th, from the first (`stride` is 1 unless the
    /// sweep has more than [`crate::cloud::MAX_POINTS`] samples).
    pub shown: usize,
    /// See `shown`.
    pub stride: usize,
    /// One cloud per targeted point.
    pub tracks: Vec<CloudTrack>,
    /// The metrics the page can colour by, in its selector's order.
    pub metrics: Vec<CloudMetric>,
    /// The index in `metrics` shown first.
    pub selected: usize,
    /// The colour map's stops, sRGB, from the lowest value to the highest
    /// ([`crate::colormap::VIRIDIS`]), for the legend's bar.
    pub colormap: Vec<[u8; 3]>,
    /// The colour of a sample without a value, sRGB.
    pub no_value: [u8; 3],
    /// Where the robot is drawn: `the scenario's q` (the samples move it elsewhere).
    pub robot_at: String,
}

/// A targeted point's positions over the shown samples.
#[derive(Debug, Clone, Serialize)]
pub struct CloudTrack {
    /// The point's name (`contact` or an explicit point's).
    pub name: String,
    /// Per shown sample, the point in the base frame at the sample's configuration
    /// (forward kinematics) \[m\] (3 `f32`, base64).
    pub positions: String,
}

/// One metric's colours.
#[derive(Debug, Clone, Serialize)]
pub struct CloudMetric {
    /// Its column name in `samples.csv`.
    pub name: String,
    /// A yes/no metric: no is the colour map's low end, yes its high end (as a
    /// heatmap's fraction 0 and 1).
    pub flag: bool,
    /// The smallest and largest finite values over all samples (`None` when no sample
    /// has one); the colours run linearly between them.
    pub range: Option<[f64; 2]>,
    /// Shown samples without a value (grey).
    pub missing: usize,
    /// Per shown sample, its colour (3 `u8`, sRGB, base64).
    pub colors: String,
}
