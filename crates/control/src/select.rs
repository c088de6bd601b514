//! The rule that turns nearest points into virtual end-points: one per obstacle closer
//! than the policy's `within`, at the nearest point of the nearest moving link, with a
//! frame whose first axis points at the obstacle.

use nalgebra::{Matrix3, Rotation3, Vector3};

use kinematics::{LinkId, LinkPoint, TaskSpace};

use geometry::{Distances, Scene};

use crate::error::{Error, Result};

/// Default hysteresis margin \[m\]: a link keeps its point until another link is nearer
/// by more than this, and a selected obstacle stays selected until it is farther than
/// `within + margin`. 5 mm is well above the precision of the distances (1e-6 m) and
/// well below the link sizes of the sample robots (2 cm and more).
pub const DEFAULT_MARGIN: f64 = 0.005;

/// Distances closer than this count as a tie \[m\] (the precision the crate states for
/// distances at metre scale); ties go to the link listed first in [`Scene::links`]
/// (base to tip, parents first).
pub const TIE_TOLERANCE: f64 = 1e-6;

/// Shortest XY projection of a normal that still gives a planar first axis \[-\]; below
/// it (a normal along z) the planar frame keeps the previous step's rotation.
const PLANAR_MIN_PROJECTION: f64 = 1e-6;

/// How obstacles become virtual end-points (the selection rule of the scenario's
/// `[obstacle_policy]`). What a chosen point should feel (its target compliance, weights
/// and targeted rows) belongs to the controller, not to this rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstaclePolicy {
    /// A link closer than this to an obstacle gets a virtual end-point \[m\].
    pub within: f64,
    /// Hysteresis margin \[m\] (see [`DEFAULT_MARGIN`]).
    pub margin: f64,
    /// Planar frames rotate about z only; spatial frames are fully 3-D.
    pub space: TaskSpace,
}

impl ObstaclePolicy {
    /// A policy selecting links closer than `within` \[m\], with [`DEFAULT_MARGIN`].
    pub fn new(within: f64, space: TaskSpace) -> Self {
        ObstaclePolicy {
            within,
            margin: DEFAULT_MARGIN,
            space,
        }
    }

    /// Checks ranges.
    ///
    /// # Errors
    /// [`Error::InvalidPolicy`] for a negative or non-finite `within` or `margin`.
    pub fn check(&self) -> Result<()> {
        for (what, value) in [("within", self.within), ("margin", self.margin)] {
            if !value.is_finite() || value < 0.0 {
                return Err(Error::InvalidPolicy { what, value });
            }
        }
        Ok(())
    }
}

/// A virtual end-point picked by distance.
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

impl SelectedPoint {
    /// The point as a [`LinkPoint`] (for [`kinematics::jacobian()`] with
    /// `Frame::Oriented(self.rotation)`: row 0 is the velocity toward the obstacle).
    pub fn link_point(&self) -> LinkPoint {
        LinkPoint::new(self.link, self.offset)
    }
}

/// The points picked at one control step: at most one per obstacle, one slot per
/// obstacle of the scene, sized once by [`Selection::new`] and overwritten in place by
/// [`select_into`] (no allocation per call).
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// Slot `o`: the point of obstacle `o`, if it has one.
    slots: Vec<Option<SelectedPoint>>,
}

impl Selection {
    /// An empty selection with one slot per obstacle of `scene`.
    pub fn new(scene: &Scene) -> Self {
        Selection {
            slots: vec![None; scene.obstacle_count()],
        }
    }

    /// The chosen points, in obstacle order.
    pub fn points(&self) -> impl Iterator<Item = &SelectedPoint> + '_ {
        self.slots.iter().flatten()
    }

    /// Number of chosen points.
    pub fn len(&self) -> usize {
        self.points().count()
    }

    /// Whether no point is chosen.
    pub fn is_empty(&self) -> bool {
        self.slots.iter().all(Option::is_none)
    }

    /// The point picked for obstacle `obstacle`, if any (`None` also for an index out
    /// of range).
    pub fn for_obstacle(&self, obstacle: usize) -> Option<&SelectedPoint> {
        self.slots.get(obstacle).and_then(Option::as_ref)
    }

    /// Forgets every point (the next [`select_into`] has no history).
    pub fn clear(&mut self) {
        self.slots.fill(None);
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
/// use control::point_frame;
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

/// Picks the virtual end-points of one control step, reading `selection` as the
/// previous step's choice and overwriting it in place (no heap allocation).
///
/// For each obstacle: among the scene's links that a chain joint moves (links rigid with
/// the base are ignored: no joint stiffness can move them, so a point there adds
/// nothing the solver can act on), take the nearest, by [`geometry::PairDistance::distance`];
/// if it is closer than `policy.within`, place one point at its witness point, with
/// [`point_frame`] of the pair's normal.
///
/// Tie and stability rule (hysteresis): distances within [`TIE_TOLERANCE`] of the
/// minimum tie, and ties go to the link listed first (base to tip). If the previous
/// selection had a point for this obstacle on link L, L keeps it unless another link is
/// nearer by more than `policy.margin`, and the obstacle stays selected while L (or the
/// new nearest link) is closer than `within + margin`. So small motions never make the
/// point jump between links or flicker in and out. A fresh [`Selection::new`] (or one
/// after [`Selection::clear`]) has no history.
///
/// # Errors
/// [`ObstaclePolicy::check`]'s errors; [`Error::Input`] if `distances` or
/// `selection` was not made for `scene`. On error `selection` is left unchanged.
///
/// # Examples
/// ```
/// use control::{select_into, ObstaclePolicy, Selection};
/// use geometry::{distances, Distances, Obstacle, ObstacleShape, Scene};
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
/// let policy = ObstaclePolicy::new(0.15, TaskSpace::Planar);
/// let mut selection = Selection::new(&scene);
/// select_into(&scene, &out, &policy, &mut selection)?;
/// let p = selection.for_obstacle(0).unwrap();
/// assert_eq!(p.link, robot.link_id("link3")?);
/// assert!((p.distance - 0.1).abs() < 1e-6);
/// assert!((p.offset - Vector3::new(0.1, 0.01, 0.0)).norm() < 1e-5);
/// assert!((p.rotation * Vector3::x() - Vector3::y()).norm() < 1e-6); // toward the ball
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn select_into(
    scene: &Scene,
    distances: &Distances,
    policy: &ObstaclePolicy,
    selection: &mut Selection,
) -> Result<()> {
    policy.check()?;
    let expected = scene.links().len() * scene.obstacle_count();
    if distances.pairs().len() != expected {
        return Err(Error::Input(numeric::InputError::Dimension {
            what: "distances pairs (made for another scene?)",
            expected,
            got: distances.pairs().len(),
        }));
    }
    if selection.slots.len() != scene.obstacle_count() {
        return Err(Error::Input(numeric::InputError::Dimension {
            what: "selection slots (made for another scene?)",
            expected: scene.obstacle_count(),
            got: selection.slots.len(),
        }));
    }
    for (obstacle, slot) in selection.slots.iter_mut().enumerate() {
        let before = slot.take();
        let candidates = || {
            scene
                .links()
                .iter()
                .enumerate()
                .filter(|(_, l)| l.moves())
                .map(|(i, _)| distances.pair(i, obstacle))
                .filter(|p| p.distance.is_finite())
        };
        let Some(min) = candidates().map(|p| p.distance).reduce(f64::min) else {
            continue;
        };
        let nearest = candidates()
            .find(|p| p.distance <= min + TIE_TOLERANCE)
            .expect("the minimum is attained by some candidate");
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
        *slot = Some(SelectedPoint {
            obstacle,
            link: chosen.link,
            offset: chosen.point_link.coords,
            distance: chosen.distance,
            normal: chosen.normal,
            rotation,
        });
    }
    Ok(())
}

/// [`select_into`] on a new [`Selection`] (allocates it), with `previous` as the
/// history: a convenience for one-off calls; a control loop keeps one `Selection` and
/// calls [`select_into`].
///
/// # Errors
/// As [`select_into`] (also for a `previous` made for another scene).
///
/// # Examples
/// ```
/// use control::{select, ObstaclePolicy};
/// use geometry::{distances, Distances, Obstacle, ObstacleShape, Scene};
/// use kinematics::{fk, Data, LoadOptions, Robot, TaskSpace};
/// use nalgebra::Vector3;
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar8.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default())?;
/// let chain = robot.chain("base_link", "link8")?;
/// let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.05 })
///     .at(Vector3::new(0.5, 0.16, 0.0), Vector3::zeros());
/// let scene = Scene::new(&robot, &chain, &[ball])?;
/// let mut data = Data::new(&chain);
/// let mut out = Distances::new(&scene);
/// distances(&scene, fk(&chain, &mut data, &[0.0; 8])?, &mut out)?;
/// let first = select(&scene, &out, &ObstaclePolicy::new(0.15, TaskSpace::Planar), None)?;
/// assert_eq!(first.len(), 1);
/// // The same distances with that history: the same point.
/// let again = select(&scene, &out, &ObstaclePolicy::new(0.15, TaskSpace::Planar), Some(&first))?;
/// assert_eq!(again, first);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn select(
    scene: &Scene,
    distances: &Distances,
    policy: &ObstaclePolicy,
    previous: Option<&Selection>,
) -> Result<Selection> {
    let mut selection = match previous {
        Some(p) => p.clone(),
        None => Selection::new(scene),
    };
    select_into(scene, distances, policy, &mut selection)?;
    Ok(selection)
}
