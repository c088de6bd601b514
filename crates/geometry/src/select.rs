//! The rule that turns nearest points into virtual end-points: one per obstacle closer
//! than the policy's `within`, at the nearest point of the nearest moving link, with a
//! frame whose first axis points at the obstacle.

use nalgebra::{Matrix3, Rotation3, Vector3};

use kinematics::{LinkId, LinkPoint, TaskSpace};

use crate::distance::Distances;
use crate::error::{Error, Result};
use crate::scene::Scene;

/// Default hysteresis margin \[m\]: a link keeps its point until another link is nearer
/// by more than this, and a selected obstacle stays selected until it is farther than
/// `within + margin`. 5 mm is well above the f32 noise of distances (about 1e-6 m) and
/// well below the link sizes of the sample robots (2 cm and more).
pub const DEFAULT_MARGIN: f64 = 0.005;

/// Distances closer than this count as a tie \[m\] (the f32 resolution of parry's
/// distances at metre scale); ties go to the link listed first in [`Scene::links`]
/// (base to tip, parents first).
pub const TIE_TOLERANCE: f64 = 1e-6;

/// Shortest XY projection of a normal that still gives a planar first axis \[-\]; below
/// it (a normal along z) the planar frame keeps the previous step's rotation.
const PLANAR_MIN_PROJECTION: f64 = 1e-6;

/// How obstacles become virtual end-points (the scenario's `[obstacle_policy]`).
#[derive(Debug, Clone, PartialEq)]
pub struct ObstaclePolicy {
    /// A link closer than this to an obstacle gets a virtual end-point \[m\].
    pub within: f64,
    /// Hysteresis margin \[m\] (see [`DEFAULT_MARGIN`]).
    pub margin: f64,
    /// Target compliance of each point, per row of its frame (first axis toward the
    /// obstacle) \[m/N or rad/(N m)\].
    pub compliance: Vec<f64>,
    /// Weight of each row \[-\] (same length as `compliance`).
    pub weight: Vec<f64>,
    /// Planar frames rotate about z only; spatial frames are fully 3-D.
    pub space: TaskSpace,
}

impl ObstaclePolicy {
    /// A policy with [`DEFAULT_MARGIN`] and unit weights.
    pub fn new(within: f64, compliance: Vec<f64>, space: TaskSpace) -> Self {
        let weight = vec![1.0; compliance.len()];
        ObstaclePolicy {
            within,
            margin: DEFAULT_MARGIN,
            compliance,
            weight,
            space,
        }
    }

    /// Checks ranges and lengths.
    ///
    /// # Errors
    /// [`Error::InvalidPolicy`] for a negative or non-finite value,
    /// [`Error::Dimension`] if `weight` and `compliance` differ in length.
    pub fn check(&self) -> Result<()> {
        let scalars = [("within", self.within), ("margin", self.margin)];
        let lists = self
            .compliance
            .iter()
            .map(|c| ("compliance", *c))
            .chain(self.weight.iter().map(|w| ("weight", *w)));
        for (what, value) in scalars.into_iter().chain(lists) {
            if !value.is_finite() || value < 0.0 {
                return Err(Error::InvalidPolicy { what, value });
            }
        }
        if self.weight.len() != self.compliance.len() {
            return Err(Error::Dimension {
                what: "obstacle policy weight",
                expected: self.compliance.len(),
                got: self.weight.len(),
            });
        }
        Ok(())
    }
}

/// A virtual end-point picked by distance.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectedPoint {
    /// Index of the obstacle in the scene.
    pub obstacle: usize,
    /// The link it sits on.
    pub link: LinkId,
    /// The nearest link point, in the link frame \[m\].
    pub offset: Vector3<f64>,
    /// Signed distance to the obstacle \[m\] (negative when penetrating).
    pub distance: f64,
    /// Unit normal from the link toward the obstacle, base frame.
    pub normal: Vector3<f64>,
    /// The point frame's orientation relative to the base: first axis toward the
    /// obstacle (see [`point_frame`]).
    pub rotation: Rotation3<f64>,
    /// The policy's compliance, per row of the point frame \[m/N or rad/(N m)\].
    pub compliance: Vec<f64>,
    /// The policy's weights \[-\].
    pub weight: Vec<f64>,
}

impl SelectedPoint {
    /// The point as a [`LinkPoint`] (for [`kinematics::jacobian()`] with
    /// `Frame::Oriented(self.rotation)`: row 0 is the velocity toward the obstacle).
    pub fn link_point(&self) -> LinkPoint {
        LinkPoint::new(self.link, self.offset)
    }
}

/// The points picked at one control step, in obstacle order (at most one per obstacle).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Selection {
    /// The points.
    pub points: Vec<SelectedPoint>,
}

impl Selection {
    /// The point picked for obstacle `obstacle`, if any.
    pub fn for_obstacle(&self, obstacle: usize) -> Option<&SelectedPoint> {
        self.points.iter().find(|p| p.obstacle == obstacle)
    }
}

/// The orientation of a point frame whose first axis is `normal` (base frame).
///
/// Spatial: x = normal; y = normalise(a × x) with a = base z (or base x when the normal is
/// within 26 deg of z, |n_z| ≥ 0.9), z = x × y; a normal along +x gives the identity.
/// Planar: a rotation about z only, by `atan2(n_y, n_x)` (the normal projected into the
/// XY plane); `None` when that projection is shorter than 1e-6 (a normal along z).
///
/// # Examples
/// ```
/// use geometry::point_frame;
/// use kinematics::TaskSpace;
/// use nalgebra::Vector3;
/// let r = point_frame(&Vector3::new(0.0, 1.0, 0.0), TaskSpace::Planar).unwrap();
/// assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-12); // first axis = normal
/// let n = Vector3::new(0.3, -0.4, 0.866).normalize();
/// let r = point_frame(&n, TaskSpace::Spatial).unwrap();
/// assert!((r * Vector3::x() - n).norm() < 1e-12);
/// assert!((r.matrix().determinant() - 1.0).abs() < 1e-12);
/// ```
pub fn point_frame(normal: &Vector3<f64>, space: TaskSpace) -> Option<Rotation3<f64>> {
    match space {
        TaskSpace::Planar => {
            let projection = normal.xy();
            (projection.norm() >= PLANAR_MIN_PROJECTION).then(|| {
                Rotation3::from_axis_angle(&Vector3::z_axis(), projection.y.atan2(projection.x))
            })
        }
        TaskSpace::Spatial => {
            let x = normal.try_normalize(f64::MIN_POSITIVE)?;
            let helper = if x.z.abs() < 0.9 {
                Vector3::z()
            } else {
                Vector3::x()
            };
            let y = helper.cross(&x).normalize();
            let z = x.cross(&y);
            Some(Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
                x, y, z,
            ])))
        }
    }
}

/// Picks the virtual end-points of one control step.
///
/// For each obstacle: among the scene's links that a chain joint moves (links rigid with
/// the base are ignored: no joint stiffness can move them, so a point there adds
/// nothing the solver can act on), take the nearest, by [`crate::PairDistance::distance`];
/// if it is closer than `policy.within`, place one point at its witness point, with
/// [`point_frame`] of the pair's normal and the policy's compliance and weights.
///
/// Tie and stability rule (hysteresis): distances within [`TIE_TOLERANCE`] of the
/// minimum tie, and ties go to the link listed first (base to tip). If `previous` had a
/// point for this obstacle on link L, L keeps it unless another link is nearer by more
/// than `policy.margin`, and the obstacle stays selected while L (or the new nearest
/// link) is closer than `within + margin`. So small motions never make the point jump
/// between links or flicker in and out.
///
/// # Errors
/// [`ObstaclePolicy::check`]'s errors; [`Error::Dimension`] if `distances` was not made
/// for `scene`.
///
/// # Examples
/// ```
/// use geometry::{distances, select, Distances, Obstacle, ObstaclePolicy, ObstacleShape, Scene};
/// use kinematics::{fk, Data, LoadOptions, Robot, TaskSpace};
/// use nalgebra::Vector3;
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar8.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default())?;
/// let chain = robot.chain("base_link", "link8")?;
/// // A ball beside link3's middle (x = 0.5 on the stretched arm), 0.1 m off the box face.
/// let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.05 })
///     .at(Vector3::new(0.5, 0.16, 0.0), Vector3::zeros());
/// let scene = Scene::new(&robot, &chain, &[ball])?;
/// let mut data = Data::new(&chain);
/// let poses = fk(&chain, &mut data, &[0.0; 8])?;
/// let mut out = Distances::new(&scene);
/// distances(&scene, poses, &mut out)?;
/// let policy = ObstaclePolicy::new(0.15, vec![0.001, 0.005, 0.001], TaskSpace::Planar);
/// let selection = select(&scene, &out, &policy, None)?;
/// let p = &selection.points[0];
/// assert_eq!(p.link, robot.link_id("link3")?);
/// assert!((p.distance - 0.1).abs() < 1e-6);
/// assert!((p.offset - Vector3::new(0.1, 0.01, 0.0)).norm() < 1e-5);
/// assert!((p.rotation * Vector3::x() - Vector3::y()).norm() < 1e-6); // toward the ball
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn select(
    scene: &Scene,
    distances: &Distances,
    policy: &ObstaclePolicy,
    previous: Option<&Selection>,
) -> Result<Selection> {
    policy.check()?;
    let expected = scene.links.len() * scene.obstacles.len();
    if distances.pairs().len() != expected {
        return Err(Error::Dimension {
            what: "distances pairs (made for another scene?)",
            expected,
            got: distances.pairs().len(),
        });
    }
    let mut points = Vec::new();
    for obstacle in 0..scene.obstacles.len() {
        let candidates = || {
            scene
                .links
                .iter()
                .enumerate()
                .filter(|(_, l)| l.moves)
                .map(|(i, _)| distances.pair(i, obstacle))
                .filter(|p| p.distance.is_finite())
        };
        let Some(min) = candidates().map(|p| p.distance).reduce(f64::min) else {
            continue;
        };
        let nearest = candidates()
            .find(|p| p.distance <= min + TIE_TOLERANCE)
            .expect("the minimum is attained by some candidate");
        let before = previous.and_then(|s| s.for_obstacle(obstacle));
        let kept = before.and_then(|b| {
            candidates().find(|p| p.link == b.link && p.distance <= min + policy.margin)
        });
        let chosen = kept.unwrap_or(nearest);
        let threshold = if before.is_some() {
            policy.within + policy.margin
        } else {
            policy.within
        };
        if chosen.distance >= threshold {
            continue;
        }
        let rotation = point_frame(&chosen.normal, policy.space)
            .or_else(|| before.map(|b| b.rotation))
            .unwrap_or_else(Rotation3::identity);
        points.push(SelectedPoint {
            obstacle,
            link: chosen.link,
            offset: chosen.point_link.coords,
            distance: chosen.distance,
            normal: chosen.normal,
            rotation,
            compliance: policy.compliance.clone(),
            weight: policy.weight.clone(),
        });
    }
    Ok(Selection { points })
}
