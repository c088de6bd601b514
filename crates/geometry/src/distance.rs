//! Signed distances, witness points and normals between every link and every obstacle.
//!
//! Per (link part, obstacle) pair, with parts convex (see [`crate::shape`]):
//! - convex obstacle: one `parry3d::query::contact` with a far prediction
//!   ([`FAR`]): GJK for the separated case, EPA for the penetrating one;
//! - mesh obstacle, round part (sphere, capsule, cylinder): a walk of the crate's own
//!   f64 hierarchy of the mesh (`bvh.rs`) with closed-form distances from the part's
//!   core point or segment (`closest.rs`), alternating projections for a cylinder
//!   whose rim is nearest a triangle. The walk starts from the triangle that was nearest at the
//!   previous call with the same [`Distances`] (temporal coherence: only a tighter
//!   start, the answer does not depend on it);
//! - mesh obstacle, other part (box, hull): a best-first walk of parry's BVH of the
//!   mesh with a `contact` per reached triangle;
//! - either mesh walk, when the shapes touch or overlap (gap under [`TOUCH`]): parry's
//!   composite `contact` with prediction [`TOUCH`] gives the deepest per-triangle
//!   penetration.
//!
//! Both are defined for every pair this crate builds (support map against support map or
//! against a triangle mesh), so no query returns `Unsupported`. The link's distance is
//! the smallest over its parts.
//!
//! A mesh obstacle is a surface: a link part wholly inside a closed mesh, touching no
//! triangle, is reported at its (positive) distance to the surface. Penetration depth
//! against a mesh is the deepest of the per-triangle depths (exact for shallow
//! penetration of one face).
//!
//! Allocation: none per call in the separated case once the candidate lists kept in
//! [`Distances`] have reached their working size (GJK and the BVH walks use stack
//! storage); parry's EPA allocates when a pair penetrates.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose, Real, Vector};
use parry3d::partitioning::{BvhLeafCost, BvhNode};
use parry3d::query;
use parry3d::shape::{Shape, TriMesh};

use kinematics::{LinkId, Poses};

use crate::bvh::{CoreKind, LIST_CAPACITY, MeshBvh, Query, Track};
use crate::convert;
use crate::error::{Error, Result};
use crate::obstacle::ObstacleEntry;
use crate::scene::Scene;
use crate::shape::{Core, Part};

/// Prediction distance of the convex queries \[m\]: larger than any scene (robots and
/// obstacles a few metres across), so every pair gets its witness points.
pub const FAR: f32 = 1.0e3;

/// Gap under which a mesh pair counts as touching \[m\]: below it a triangle may be
/// crossed, and the deepest penetration needs every overlapping triangle, not the first.
pub const TOUCH: f32 = 1.0e-5;

/// The distance between one link and one obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairDistance {
    /// The link.
    pub link: LinkId,
    /// Index of the obstacle in the scene.
    pub obstacle: usize,
    /// Signed distance \[m\]: positive when apart, negative when penetrating (minus the
    /// penetration depth).
    pub distance: f64,
    /// Witness point on the link, in the LINK frame \[m\].
    pub point_link: Point3<f64>,
    /// Witness point on the obstacle, in the base frame \[m\].
    pub point_obstacle: Point3<f64>,
    /// Unit normal from the link toward the obstacle, in the base frame: moving the link
    /// along it shrinks the distance (also when penetrating).
    pub normal: Vector3<f64>,
}

/// The distances of every (link, obstacle) pair of a scene, sized once by
/// [`Distances::new`] and overwritten by each [`distances`] call; also the mesh walks'
/// memory of the previous call (temporal coherence, see [`distances`]).
#[derive(Debug, Clone)]
pub struct Distances {
    pairs: Vec<PairDistance>,
    obstacles: usize,
    /// `pose_base_obstacle` of each obstacle, as [`distances`] uses them.
    obstacle_poses: Vec<Isometry3<f64>>,
    /// The obstacles' names (for errors).
    names: Vec<String>,
    /// Per (link part, obstacle), part-major: what the mesh walk keeps between calls
    /// (temporal coherence, see `bvh::Track`).
    tracks: Vec<Track>,
}

impl Distances {
    /// Storage for `scene`'s pairs, with the obstacles at the scene's poses.
    pub fn new(scene: &Scene) -> Self {
        let obstacles = scene.obstacles.len();
        let mut pairs = Vec::with_capacity(scene.links.len() * obstacles);
        for link in &scene.links {
            for obstacle in 0..obstacles {
                pairs.push(PairDistance {
                    link: link.link,
                    obstacle,
                    distance: f64::INFINITY,
                    point_link: Point3::origin(),
                    point_obstacle: Point3::origin(),
                    normal: Vector3::x(),
                });
            }
        }
        let mut tracks = Vec::new();
        for link in &scene.links {
            for _ in &link.parts {
                for o in &scene.obstacles {
                    let capacity = if o.bvh.is_some() { LIST_CAPACITY } else { 0 };
                    tracks.push(Track::new(capacity));
                }
            }
        }
        Distances {
            pairs,
            obstacles,
            obstacle_poses: scene
                .obstacles
                .iter()
                .map(|o| o.pose_base_obstacle)
                .collect(),
            names: scene.obstacles.iter().map(|o| o.name.clone()).collect(),
            tracks,
        }
    }

    /// Moves obstacle `obstacle` to `pose_base_obstacle` (its frame in the chain's base
    /// frame, \[m\]) for the next [`distances`] calls: perception updates, every tick if
    /// need be (no allocation). What the mesh walks remember stays valid: it is kept in
    /// the obstacle's frame and checked against the relative motion.
    ///
    /// # Errors
    /// [`Error::ObstacleIndex`] for an index past the scene's obstacles,
    /// [`Error::NonFinitePose`] (naming the obstacle) for a NaN or infinite translation
    /// or rotation; the pose is then left unchanged.
    ///
    /// # Examples
    /// ```
    /// use geometry::{distances, Distances, Obstacle, ObstacleShape, Scene};
    /// use kinematics::{fk, Data, LoadOptions, Robot};
    /// use nalgebra::{Isometry3, Vector3};
    /// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar8.urdf");
    /// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default())?;
    /// let chain = robot.chain("base_link", "link8")?;
    /// let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.05 })
    ///     .at(Vector3::new(0.1, 0.2, 0.0), Vector3::zeros());
    /// let scene = Scene::new(&robot, &chain, &[ball])?;
    /// let mut data = Data::new(&chain);
    /// let poses = fk(&chain, &mut data, &[0.0; 8])?;
    /// let mut out = Distances::new(&scene);
    /// let ball = scene.obstacle_index("ball").unwrap();
    /// // 0.1 m nearer link1 (box half height 0.01 m): gap 0.1 - 0.01 - 0.05.
    /// out.set_obstacle_pose(ball, &Isometry3::translation(0.1, 0.1, 0.0))?;
    /// assert!((distances(&scene, poses, &mut out)?.pair(0, ball).distance - 0.04).abs() < 1e-6);
    /// assert!(out.set_obstacle_pose(1, &Isometry3::identity()).is_err()); // one obstacle
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn set_obstacle_pose(
        &mut self,
        obstacle: usize,
        pose_base_obstacle: &Isometry3<f64>,
    ) -> Result<()> {
        let count = self.obstacle_poses.len();
        let slot = self
            .obstacle_poses
            .get_mut(obstacle)
            .ok_or(Error::ObstacleIndex {
                index: obstacle,
                count,
            })?;
        let q = pose_base_obstacle.rotation.quaternion();
        let what = if !pose_base_obstacle
            .translation
            .vector
            .iter()
            .all(|x| x.is_finite())
        {
            Some("translation")
        } else if !q.coords.iter().all(|x| x.is_finite()) {
            Some("rotation")
        } else {
            None
        };
        if let Some(what) = what {
            return Err(Error::NonFinitePose {
                obstacle: self.names[obstacle].clone(),
                what,
            });
        }
        *slot = *pose_base_obstacle;
        Ok(())
    }

    /// `pose_base_obstacle` of obstacle `obstacle` as [`distances`] uses it: the scene's
    /// until [`Distances::set_obstacle_pose`] moves it.
    ///
    /// # Panics
    /// For an index past the scene's obstacles.
    pub fn obstacle_pose(&self, obstacle: usize) -> &Isometry3<f64> {
        &self.obstacle_poses[obstacle]
    }

    /// All pairs, link-major: link `i` of [`Scene::links`] with obstacle `o` is
    /// `pairs()[i * obstacle_count + o]`.
    pub fn pairs(&self) -> &[PairDistance] {
        &self.pairs
    }

    /// The pair of the scene's `link_index`-th link and obstacle `obstacle`.
    pub fn pair(&self, link_index: usize, obstacle: usize) -> &PairDistance {
        &self.pairs[link_index * self.obstacles + obstacle]
    }

    /// The pairs of one obstacle, in link order.
    pub fn for_obstacle(&self, obstacle: usize) -> impl Iterator<Item = &PairDistance> + '_ {
        self.pairs
            .iter()
            .skip(obstacle)
            .step_by(self.obstacles.max(1))
    }

    /// The smallest signed distance of any pair \[m\] (`None` without pairs).
    pub fn min_distance(&self) -> Option<f64> {
        self.pairs.iter().map(|p| p.distance).reduce(f64::min)
    }
}

/// Witness of one shape pair, in world (base) coordinates, parry f32.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Witness {
    pub dist: Real,
    pub point1: Vector,
    pub point2: Vector,
    /// From shape 1 toward shape 2.
    pub normal: Vector,
}

/// Witness of one part and obstacle in the base frame, f64.
#[derive(Debug, Clone, Copy)]
struct Closest {
    dist: f64,
    /// On the part.
    point1: Point3<f64>,
    /// On the obstacle.
    point2: Point3<f64>,
    /// From the part toward the obstacle.
    normal: Vector3<f64>,
}

impl From<Witness> for Closest {
    fn from(w: Witness) -> Closest {
        Closest {
            dist: convert::length_from_f32(w.dist),
            point1: convert::point_from_glam(w.point1),
            point2: convert::point_from_glam(w.point2),
            normal: convert::vector_from_glam(w.normal),
        }
    }
}

fn from_contact(c: query::Contact) -> Witness {
    Witness {
        dist: c.dist,
        point1: c.point1,
        point2: c.point2,
        normal: c.normal1,
    }
}

/// Signed distance, witness points and normal between two shapes placed at `pos1`,
/// `pos2`. At least one must be convex (a support map); the other may be a triangle mesh.
/// `None` only if parry finds nothing, which the pairs this crate builds never give.
#[cfg(test)]
pub(crate) fn closest(pos1: &Pose, g1: &dyn Shape, pos2: &Pose, g2: &dyn Shape) -> Option<Witness> {
    closest_below(pos1, g1, pos2, g2, FAR)
}

/// [`closest`], allowed to return `None` for a mesh pair farther apart than `bound` \[m\]
/// (so a link's later parts skip the mesh walk when an earlier part is nearer).
fn closest_below(
    pos1: &Pose,
    g1: &dyn Shape,
    pos2: &Pose,
    g2: &dyn Shape,
    bound: Real,
) -> Option<Witness> {
    if let Some(mesh) = g2.as_shape::<TriMesh>() {
        return closest_convex_mesh(pos1, g1, pos2, mesh, bound);
    }
    if let Some(mesh) = g1.as_shape::<TriMesh>() {
        return closest_convex_mesh(pos2, g2, pos1, mesh, bound).map(|w| Witness {
            dist: w.dist,
            point1: w.point2,
            point2: w.point1,
            normal: -w.normal,
        });
    }
    query::contact(pos1, g1, pos2, g2, FAR)
        .ok()
        .flatten()
        .map(from_contact)
}

/// One triangle's contact, as a best-first search leaf (cost: signed distance).
struct Leaf(query::Contact);

impl BvhLeafCost for Leaf {
    fn cost(&self) -> Real {
        self.0.dist
    }
}

/// A convex shape against a triangle mesh.
///
/// Separated: a best-first walk of the mesh's BVH (nodes ordered by the distance between
/// their box and the shape's box), each reached triangle queried with `contact` (GJK on
/// triangle and shape). parry's own `closest_points` is not used here: for a cuboid
/// against a triangle it answers from separating-axis bounds, which are centimetres off
/// the Euclidean distance at some orientations (found by this crate's tests).
/// Touching or overlapping (best gap under [`TOUCH`]): parry's composite `contact` over
/// the triangles whose boxes overlap, which keeps the deepest per-triangle penetration.
fn closest_convex_mesh(
    pos1: &Pose,
    g1: &dyn Shape,
    pos_mesh: &Pose,
    mesh: &TriMesh,
    bound: Real,
) -> Option<Witness> {
    // Everything below in the mesh frame.
    let pos1_mesh = pos_mesh.inv_mul(pos1);
    let aabb = g1.compute_aabb(&pos1_mesh);
    let shift = -aabb.center();
    let half = aabb.half_extents();
    let support = g1.as_support_map();
    let centre = pos1_mesh.translation;
    // Lower bounds of the distance from the shape to a set (a BVH box, a triangle): the
    // gap between their boxes, and the gap along the unit direction u from the shape's
    // centre to the set's (a separating-axis projection: min over the set of u.x minus
    // the shape's support value along u). The second is much tighter when the shape's
    // box is large against the triangles (a 0.2 m link beside 1 cm triangles), which is
    // what keeps the walk to a few dozen triangles.
    let gap_along = |u: Vector, set_min: Real| match support {
        Some(sm) => set_min - u.dot(sm.support_point(&pos1_mesh, u)),
        None => 0.0,
    };
    // Under TOUCH the deepest penetration is wanted, which the walk does not find.
    let bound = if bound > TOUCH { bound } else { FAR };
    let best = mesh.bvh().find_best(
        bound,
        |node: &BvhNode, _| {
            let (mins, maxs) = (node.mins(), node.maxs());
            let boxes = Aabb::new(mins + shift - half, maxs + shift + half).distance_to_origin();
            let c = 0.5 * (mins + maxs);
            match (c - centre).try_normalize() {
                Some(u) => boxes.max(gap_along(u, u.dot(c) - u.abs().dot(0.5 * (maxs - mins)))),
                None => boxes,
            }
        },
        |triangle, best_cost| {
            let tri = mesh.triangle(triangle);
            if let Some(u) = (tri.center() - centre).try_normalize() {
                let set_min = u.dot(tri.a).min(u.dot(tri.b)).min(u.dot(tri.c));
                if gap_along(u, set_min) >= best_cost {
                    return None;
                }
            }
            query::contact(&pos1_mesh, g1, &Pose::IDENTITY, &tri, FAR)
                .ok()
                .flatten()
                .map(Leaf)
        },
    );
    let to_world = |c: query::Contact| Witness {
        dist: c.dist,
        point1: pos_mesh * c.point1,
        point2: pos_mesh * c.point2,
        normal: pos_mesh.rotation * c.normal1,
    };
    match best {
        Some((_, Leaf(c))) if c.dist > TOUCH => Some(to_world(c)),
        None if bound < FAR => None,
        best => match query::contact(pos1, g1, pos_mesh, mesh, TOUCH) {
            Ok(Some(c)) => Some(from_contact(c)),
            // EPA found no face although a triangle touches: keep that triangle's answer.
            _ => best.map(|(_, Leaf(c))| to_world(c)),
        },
    }
}

/// A round part (its `core`) against a mesh obstacle, through the crate's own f64
/// hierarchy (`bvh.rs`); the penetrating case (best gap under [`TOUCH`]) goes to
/// parry's walk and composite contact. `pose_obstacle_link` places the link in the
/// mesh frame, `pos1` the part in the base frame (f32, for parry); `track` is this
/// part's and obstacle's memory of earlier calls. `None` if the part is farther than `bound` \[m\].
#[allow(clippy::too_many_arguments)]
fn closest_round_mesh(
    part: &Part,
    core: &Core,
    pose_obstacle_link: &Isometry3<f64>,
    pos1: &Pose,
    obstacle: &ObstacleEntry,
    pose_base_obstacle: &Isometry3<f64>,
    bvh: &MeshBvh,
    bound: f64,
    track: &mut Track,
) -> Option<Closest> {
    let query = Query {
        p: (pose_obstacle_link * core.a).coords,
        q: (pose_obstacle_link * core.b).coords,
        radius: core.radius,
        kind: core.kind,
    };
    let touch = convert::length_from_f32(TOUCH);
    let hit = bvh.nearest(&query, bound.max(touch), track)?;
    if hit.dist > touch {
        let pose = pose_base_obstacle;
        return Some(Closest {
            dist: hit.dist,
            point1: pose * Point3::from(hit.on_part),
            point2: pose * Point3::from(hit.on_mesh),
            normal: pose * hit.normal,
        });
    }
    closest_below(
        pos1,
        part.shape.as_ref(),
        &convert::pose_to_glam(&(pose_base_obstacle * obstacle.pose_obstacle_shape)),
        obstacle.shape.as_ref(),
        convert::length_to_f32(bound),
    )
    .map(Closest::from)
}

/// For every (link, obstacle) pair of `scene`, at the link poses of `poses` (from
/// [`kinematics::fk()`] on the chain the scene was built for) and the obstacle poses
/// held by `out` ([`Distances::set_obstacle_pose`]; the scene's until moved): the signed distance
/// (negative when penetrating, minus the depth), the witness points (on the link in the
/// link frame, on the obstacle in the base frame) and the unit normal from link toward
/// obstacle in the base frame. Writes into `out` (made by [`Distances::new`] for this
/// scene) and returns it. Round parts (spheres, capsules, cylinders) against mesh
/// obstacles are solved in f64 by closed forms (cylinder rims: within 1e-7 m above the
/// exact distance, certified); every other pair runs in f32 (parry3d): distances are
/// typically good to 1e-5 m at metre scale, and to 1.1e-3 relative for nearly parallel
/// faces (parry's f32 GJK stops at its sqrt(10 f32::EPSILON) relative tolerance), worse
/// for some cylinder and capsule pairs (see the crate README); witness points on
/// curved parts move by about sqrt(2 r e) for a distance error e.
///
/// `out` also keeps, per link part and mesh obstacle, what the walk learnt at the
/// previous call (the nearest triangle; a candidate list while the part moves a few
/// millimetres per call): reusing one `Distances` along a trajectory, as a control loop
/// does, makes later calls cheaper and changes no answer. No heap allocation once the
/// candidate lists have grown to their working size, unless a pair penetrates
/// (parry's EPA).
///
/// # Errors
/// [`Error::Dimension`] if `out` was made for another scene.
///
/// # Examples
/// ```
/// use geometry::{distances, Distances, Obstacle, ObstacleShape, Scene};
/// use kinematics::{fk, Data, LoadOptions, Robot};
/// use nalgebra::Vector3;
/// let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/planar8.urdf");
/// let robot = Robot::from_urdf_file(urdf, &LoadOptions::default())?;
/// let chain = robot.chain("base_link", "link8")?;
/// // A ball 0.2 m above link1's middle (link boxes are 0.2 x 0.02 x 0.02, along x).
/// let ball = Obstacle::new("ball", ObstacleShape::Sphere { radius: 0.05 })
///     .at(Vector3::new(0.1, 0.2, 0.0), Vector3::zeros());
/// let scene = Scene::new(&robot, &chain, &[ball])?;
/// let mut data = Data::new(&chain);
/// let poses = fk(&chain, &mut data, &[0.0; 8])?;
/// let mut out = Distances::new(&scene);
/// let d = distances(&scene, poses, &mut out)?.pair(0, 0);
/// // Gap = 0.2 - 0.01 (half the box) - 0.05 (radius).
/// assert!((d.distance - 0.14).abs() < 1e-6);
/// assert!((d.normal.y - 1.0).abs() < 1e-6);
/// assert!((d.point_link.y - 0.01).abs() < 1e-6); // on link1's top face, link frame
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn distances<'d>(
    scene: &Scene,
    poses: &Poses,
    out: &'d mut Distances,
) -> Result<&'d Distances> {
    let expected = scene.links.len() * scene.obstacles.len();
    if out.pairs.len() != expected || out.obstacles != scene.obstacles.len() {
        return Err(Error::Dimension {
            what: "distances buffer pairs (made for another scene?)",
            expected,
            got: out.pairs.len(),
        });
    }
    let parts: usize = scene.links.iter().map(|l| l.parts.len()).sum();
    if out.tracks.len() != parts * scene.obstacles.len() {
        return Err(Error::Dimension {
            what: "distances buffer part slots (made for another scene?)",
            expected: parts * scene.obstacles.len(),
            got: out.tracks.len(),
        });
    }
    let nobs = scene.obstacles.len();
    let mut first_part = 0;
    for (i, link) in scene.links.iter().enumerate() {
        let pose_base_link = poses.link(link.link);
        let pose_link = convert::pose_to_glam(pose_base_link);
        for (o, obstacle) in scene.obstacles.iter().enumerate() {
            let pose_base_obstacle = out.obstacle_poses[o];
            let pose_obstacle_link = pose_base_obstacle.inv_mul(pose_base_link);
            let pose_shape =
                convert::pose_to_glam(&(pose_base_obstacle * obstacle.pose_obstacle_shape));
            let mut best: Option<Closest> = None;
            // Spheres first: cheapest, and their distance bounds the other parts' walks.
            let is_ball = |p: &Part| p.core.is_some_and(|c| c.kind == CoreKind::Ball);
            let order = (link.parts.iter().enumerate().filter(|(_, p)| is_ball(p)))
                .chain(link.parts.iter().enumerate().filter(|(_, p)| !is_ball(p)));
            for (k, part) in order {
                let pos1 = pose_link * part.pose_link_part;
                let bound = best.map_or(convert::length_from_f32(FAR), |b| b.dist);
                let w = match (&part.core, &obstacle.bvh) {
                    (Some(core), Some(bvh)) => closest_round_mesh(
                        part,
                        core,
                        &pose_obstacle_link,
                        &pos1,
                        obstacle,
                        &pose_base_obstacle,
                        bvh,
                        bound,
                        &mut out.tracks[(first_part + k) * nobs + o],
                    ),
                    _ => closest_below(
                        &pos1,
                        part.shape.as_ref(),
                        &pose_shape,
                        obstacle.shape.as_ref(),
                        convert::length_to_f32(bound),
                    )
                    .map(Closest::from),
                };
                if let Some(w) = w
                    && best.is_none_or(|b| w.dist < b.dist)
                {
                    best = Some(w);
                }
            }
            let pair = &mut out.pairs[i * nobs + o];
            debug_assert_eq!(pair.link, link.link, "Distances made for this scene");
            match best {
                Some(w) => {
                    pair.distance = w.dist;
                    pair.point_link = pose_base_link.inverse_transform_point(&w.point1);
                    pair.point_obstacle = w.point2;
                    pair.normal = w
                        .normal
                        .try_normalize(f64::MIN_POSITIVE)
                        .unwrap_or_else(Vector3::x);
                }
                None => {
                    // Unreachable for the shapes this crate builds; keep the pair far
                    // away so it is never selected rather than inventing a distance.
                    pair.distance = f64::INFINITY;
                }
            }
        }
        first_part += link.parts.len();
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use parry3d::shape::{Ball, Capsule, Cuboid, TriMesh};

    /// Tolerance on f32 distances at metre scale \[m\]: parry's GJK stops when an iteration
    /// gains less than about 100 f32 epsilons relative to the distance, i.e. ~1e-5 m at 0.1 m.
    const EPS: f32 = 1e-5;

    fn check_symmetric(pos1: Pose, g1: &dyn Shape, pos2: Pose, g2: &dyn Shape) -> Witness {
        let a = closest(&pos1, g1, &pos2, g2).unwrap();
        let b = closest(&pos2, g2, &pos1, g1).unwrap();
        assert_relative_eq!(a.dist, b.dist, epsilon = EPS);
        assert_relative_eq!(a.point1, b.point2, epsilon = EPS);
        assert_relative_eq!(a.point2, b.point1, epsilon = EPS);
        assert_relative_eq!(a.normal, -b.normal, epsilon = 1e-4);
        a
    }

    /// d(a, b) = d(b, a), with swapped witnesses and opposite normals, for convex pairs
    /// and mesh pairs, apart and penetrating.
    #[test]
    fn symmetry() {
        let cuboid = Cuboid::new(Vector::new(0.1, 0.2, 0.3));
        let ball = Ball::new(0.1);
        let capsule = Capsule::new_z(0.2, 0.05);
        let rot = parry3d::math::Rotation::from_euler(glam::EulerRot::ZYX, 0.3, -0.2, 0.5);
        let near = Pose::from_parts(Vector::new(0.35, 0.1, -0.05), rot);
        let deep = Pose::from_parts(Vector::new(0.12, 0.05, 0.0), rot);
        for pos2 in [near, deep] {
            check_symmetric(Pose::IDENTITY, &cuboid, pos2, &ball);
            check_symmetric(Pose::IDENTITY, &cuboid, pos2, &capsule);
        }
        let w = check_symmetric(Pose::IDENTITY, &cuboid, deep, &ball);
        assert!(w.dist < 0.0, "deep pose penetrates: {}", w.dist);

        // A mesh of the same cuboid against a capsule beside it.
        let (v, i) = cuboid.to_trimesh();
        let mesh = TriMesh::new(v, i).unwrap();
        let w = check_symmetric(Pose::IDENTITY, &mesh, near, &capsule);
        let exact = closest(&Pose::IDENTITY, &cuboid, &near, &capsule).unwrap();
        assert_relative_eq!(w.dist, exact.dist, epsilon = EPS);
    }
}
