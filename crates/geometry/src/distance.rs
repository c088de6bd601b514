//! Signed distances, witness points and normals between every link and every obstacle,
//! in f64.
//!
//! Per (link part, obstacle) pair, with parts convex (see [`crate::shape`]):
//! - convex obstacle: closed forms where they are exact (a sphere's centre against a
//!   box; spheres and capsules against spheres and capsules: point and segment
//!   distances), else the crate's f64 GJK, and EPA when the cores overlap
//!   (`gjk.rs`). A sphere or capsule is its core (point, segment) plus a radius:
//!   `sd = sd(cores) - r1 - r2`;
//! - mesh obstacle: a walk of the crate's own f64 hierarchy of the mesh (`bvh.rs`)
//!   with closed-form or GJK distances per triangle. The walk starts from the triangle
//!   that was nearest at the previous call with the same [`Distances`] (temporal
//!   coherence: only a tighter start, the answer does not depend on it). On a solid
//!   (below) a part outside it is searched from that triangle and the normal then,
//!   with a certificate instead of the walk (the same answer; the walk when the
//!   certificate fails).
//!
//! A closed convex mesh (every edge shared by two triangles, consistently oriented,
//! one piece, convex at every edge) is a **solid**: a part inside it, or crossing its
//! surface, gets minus its penetration depth, the shortest translation that separates
//! it from the solid (EPA against the mesh's vertices, the same as for a primitive of
//! that shape). Any other mesh is a **surface**: a part crossing it gets the deepest of
//! its per-triangle depths, and a part wholly inside a closed non-convex mesh its
//! positive distance to the surface (the scene warns about such meshes).
//!
//! The link's distance is the smallest over its parts. Allocation: none per call once
//! [`Distances::new`] has sized everything (GJK, EPA and the walks use stack storage).

use nalgebra::{Isometry3, Point3, Vector3};

use kinematics::{LinkId, Poses};

use crate::bvh::{Hit, LIST_CAPACITY, MeshBvh, Placement, Query, Track};
use crate::closest;
use crate::error::{Error, Result};
use crate::gjk::{self, Support};
use crate::obstacle::{MeshObstacle, ObstacleGeometry};
use crate::scene::Scene;
use crate::shape::Convex;

type V = Vector3<f64>;

/// Distance under which a part counts as touching a mesh \[m\]: below it the walk's
/// per-triangle distances (unsigned where a core meets a triangle) are re-solved as
/// signed ones (EPA). Above f64 round-off at metre scale, far below the crate's
/// 1e-6 m precision; both sides of it give the same distance (continuous).
pub const TOUCH: f64 = 1.0e-9;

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
    /// Calls of [`distances_where`] (and [`distances`]) that queried some pair.
    queries: u64,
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
                    let capacity = match o.geometry {
                        ObstacleGeometry::Mesh(_) => LIST_CAPACITY,
                        ObstacleGeometry::Convex(_) => 0,
                    };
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
            queries: 0,
        }
    }

    /// The narrow-phase queries made into this buffer so far: calls of [`distances`] or
    /// [`distances_where`] that computed at least one pair (a simulator shares one per
    /// state; tests count them).
    pub fn queries(&self) -> u64 {
        self.queries
    }

    /// Whether `other` places every obstacle exactly where this buffer does (the same
    /// count, the same poses bit for bit): then its distances at a state are this
    /// buffer's too.
    pub fn same_obstacle_poses(&self, other: &Distances) -> bool {
        self.obstacle_poses == other.obstacle_poses
    }

    /// Copies the pairs' distances of `other`, made for the same scene (for a consumer
    /// handed another's query of the same state: the selection and the contact share
    /// one per state). The obstacle poses and the mesh walks' memory stay this buffer's.
    /// Allocates nothing.
    ///
    /// # Errors
    /// [`Error::Dimension`] if `other` has another pair layout (made for another scene).
    pub fn copy_pairs_from(&mut self, other: &Distances) -> Result<()> {
        let same = other.pairs.len() == self.pairs.len()
            && other.obstacles == self.obstacles
            && other
                .pairs
                .iter()
                .zip(&self.pairs)
                .all(|(a, b)| a.link == b.link && a.obstacle == b.obstacle);
        if !same {
            return Err(Error::Dimension {
                what: "distances to copy (made for another scene?)",
                expected: self.pairs.len(),
                got: other.pairs.len(),
            });
        }
        self.pairs.copy_from_slice(&other.pairs);
        Ok(())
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

/// Witness of one part and obstacle in the obstacle frame.
#[derive(Debug, Clone, Copy)]
struct Closest {
    dist: f64,
    /// On the part.
    point1: V,
    /// On the obstacle.
    point2: V,
    /// From the part toward the obstacle.
    normal: V,
}

impl Closest {
    /// From the cores' signed distance and the radii around them.
    fn from_cores(s: &gjk::Signed, r1: f64, r2: f64) -> Closest {
        Closest {
            dist: s.dist - r1 - r2,
            point1: s.on_a + s.normal * r1,
            point2: s.on_b - s.normal * r2,
            normal: s.normal,
        }
    }

    fn from_hit(h: Hit) -> Closest {
        Closest {
            dist: h.dist,
            point1: h.on_part,
            point2: h.on_mesh,
            normal: h.normal,
        }
    }
}

/// The part's placement in the mesh frame, as the walk's memory measures motion.
fn placement(shape: &Convex, pose: &Isometry3<f64>) -> Placement {
    let t = pose.translation.vector;
    let (p, q, radius) = match shape {
        Convex::Ball { radius } => (t, t, *radius),
        Convex::Capsule { half, radius } | Convex::Cylinder { half, radius } => {
            let axis = pose.rotation * V::z() * *half;
            (t - axis, t + axis, *radius)
        }
        Convex::Cuboid { .. } | Convex::Hull { .. } => (t, t, shape.reach()),
    };
    Placement {
        p,
        q,
        rotation: pose.rotation,
        radius,
        kind: shape.core_kind(),
    }
}

/// Point `p` against the axis-aligned box of half extents `half` centred at the
/// origin: the exact signed distance (inside: minus the distance to the nearest face).
fn point_box(p: &V, half: &V) -> gjk::Signed {
    let q = p.abs() - half;
    if q.max() > 0.0 {
        let on_b = p.zip_map(half, |x, h| x.clamp(-h, h));
        let v = on_b - p;
        let dist = v.norm();
        gjk::Signed {
            dist,
            on_a: *p,
            on_b,
            normal: v / dist,
            gap: 0.0,
        }
    } else {
        // Inside: the nearest face is along the axis of least depth (largest q).
        let k = q.imax();
        let mut normal = V::zeros();
        normal[k] = -(1.0f64).copysign(p[k]);
        let mut on_b = *p;
        on_b[k] = half[k].copysign(p[k]);
        gjk::Signed {
            dist: q[k],
            on_a: *p,
            on_b,
            normal,
            gap: 0.0,
        }
    }
}

/// A segment `p + t d` against the box `[-half, half]` (closed form, `closest.rs`):
/// `None` if it is provably not nearer than `bound` \[m\]; `Some(None)` when the closed
/// form is not the answer (the segment touches the box; with `interior`, also when its
/// nearest point is an end, where a cylinder's cap or rim decides).
fn segment_box(p: &V, d: &V, half: &V, bound: f64, interior: bool) -> Option<Option<gjk::Signed>> {
    let (t, d2) = closest::closest_segment_box(p, d, half);
    let dist = d2.sqrt();
    if dist >= bound {
        return None;
    }
    if dist <= TOUCH || (interior && !(t > 0.0 && t < 1.0)) {
        return Some(None);
    }
    let on_a = p + d * t;
    let on_b = on_a.zip_map(half, |x, h| x.clamp(-h, h));
    Some(Some(gjk::Signed {
        dist,
        on_a,
        on_b,
        normal: (on_b - on_a) / dist,
        gap: 0.0,
    }))
}

/// The cores' signed distance for a round pair (points and segments): closed form;
/// `None` when the cores touch (no direction there: GJK/EPA decides) or a core is not
/// a point or segment.
fn round_cores(a: &Support<'_>, b: &Support<'_>) -> Option<gjk::Signed> {
    let seg = |s: &Support<'_>| match *s {
        Support::Point(p) => Some((p, V::zeros())),
        Support::Segment(p, q) => Some((p, q - p)),
        _ => None,
    };
    let ((p1, d1), (p2, d2)) = (seg(a)?, seg(b)?);
    let (s, t) = closest::closest_segment_segment(&p1, &d1, &p2, &d2);
    let (x, y) = (p1 + d1 * s, p2 + d2 * t);
    let v = y - x;
    let dist = v.norm();
    (dist > TOUCH).then(|| gjk::Signed {
        dist,
        on_a: x,
        on_b: y,
        normal: v / dist,
        gap: 0.0,
    })
}

/// A point core (a sphere) against a solid cylinder core, either way round, apart by
/// more than [`TOUCH`]: the nearest point of the cylinder is the point's projection on
/// it ([`closest::Cylinder::project`], exact), so no GJK. `None` for other cores, or
/// when the point is inside or on the cylinder (GJK and EPA then find the depth).
fn point_cylinder(a: &Support<'_>, b: &Support<'_>) -> Option<gjk::Signed> {
    let cylinder = |s: &Support<'_>| match *s {
        Support::Cylinder {
            centre,
            axis,
            half,
            radius,
        } => Some(closest::Cylinder {
            centre,
            axis,
            half,
            radius,
        }),
        _ => None,
    };
    let (on_a, on_b) = match (a, b) {
        (Support::Point(p), other) => {
            let y = cylinder(other)?.project(p);
            (*p, y)
        }
        (other, Support::Point(p)) => (cylinder(other)?.project(p), *p),
        _ => return None,
    };
    let v = on_b - on_a;
    let dist = v.norm();
    (dist > TOUCH).then(|| gjk::Signed {
        dist,
        on_a,
        on_b,
        normal: v / dist,
        gap: 0.0,
    })
}

/// A part (placed by `pose`, obstacle frame) against a convex obstacle at the origin
/// of its frame, or `None` if it is provably not nearer than `bound` \[m\].
fn closest_convex(
    part: &Convex,
    pose: &Isometry3<f64>,
    obstacle: &Convex,
    bound: f64,
) -> Option<Closest> {
    let (r1, r2) = (part.radius(), obstacle.radius());
    let a = part.core(pose);
    let b = obstacle.core(&Isometry3::identity());
    let exact = match (&a, obstacle) {
        (Support::Point(p), Convex::Cuboid { half }) => Some(point_box(p, half)),
        (Support::Segment(p, q), Convex::Cuboid { half }) => {
            segment_box(p, &(q - p), half, bound + r1, false)?
        }
        (
            Support::Cylinder {
                centre,
                axis,
                half: h,
                radius,
            },
            Convex::Cuboid { half },
        ) => {
            // The capsule around the cylinder bounds it from below, and is exact where
            // its witness lies on the cylinder's side (a point inside the axis) while
            // the capsule is apart (overlapping, the flat caps may let the cylinder out
            // by less than the capsule's depth).
            let p = centre - axis * *h;
            let d = axis * (2.0 * h);
            let (t, d2) = closest::closest_segment_box(&p, &d, half);
            let dist = d2.sqrt();
            if dist - radius >= bound {
                return None;
            }
            let x = p + d * t;
            let y = x.zip_map(half, |x, h| x.clamp(-h, h));
            if t > 0.0 && t < 1.0 && dist > *radius {
                let normal = (y - x) / dist;
                Some(gjk::Signed {
                    dist: dist - radius,
                    on_a: x + normal * *radius,
                    on_b: y,
                    normal,
                    gap: 0.0,
                })
            } else if let Some((on_a, on_b)) = (dist > *radius)
                .then(|| {
                    let cylinder = closest::Cylinder {
                        centre: *centre,
                        axis: *axis,
                        half: *h,
                        radius: *radius,
                    };
                    closest::closest_cylinder_box(&cylinder, half, &((y - x) / dist))
                })
                .flatten()
            {
                // An end nearest, apart: closed forms on the box's features facing it.
                let v = on_b - on_a;
                let dist = v.norm();
                Some(gjk::Signed {
                    dist,
                    on_a,
                    on_b,
                    normal: v / dist,
                    gap: 0.0,
                })
            } else {
                // GJK from the axis' witness direction: near the answer already.
                let start = if dist > TOUCH { x - y } else { *centre };
                return gjk::signed_distance_from(&a, &b, bound + r1 + r2, &start)
                    .map(|s| Closest::from_cores(&s, r1, r2))
                    .filter(|c| c.dist < bound);
            }
        }
        _ => round_cores(&a, &b).or_else(|| point_cylinder(&a, &b)),
    };
    match exact {
        Some(s) => Some(Closest::from_cores(&s, r1, r2)).filter(|c| c.dist < bound),
        None => gjk::signed_distance_below(&a, &b, bound + r1 + r2)
            .map(|s| Closest::from_cores(&s, r1, r2))
            .filter(|c| c.dist < bound),
    }
}

/// A part against a mesh obstacle (both in the mesh frame): see the module docs for
/// surfaces and solids. `None` if not nearer than `bound` \[m\].
fn closest_mesh(
    part: &Convex,
    pose: &Isometry3<f64>,
    mesh: &MeshObstacle,
    bound: f64,
    track: &mut Track,
) -> Option<Closest> {
    let bvh: &MeshBvh = &mesh.bvh;
    let place = placement(part, pose);
    let query = Query {
        core: part.core(pose),
        radius: place.radius,
        place,
    };
    let Some(vertices) = &mesh.solid else {
        let hit = bvh.nearest(&query, bound.max(TOUCH), track)?;
        let c = if hit.dist > TOUCH {
            Closest::from_hit(hit)
        } else {
            Closest::from_hit(bvh.deepest(&query, TOUCH)?)
        };
        return Some(c).filter(|c| c.dist < bound);
    };
    // The penetration of a part inside or across the solid: EPA on the mesh's vertices.
    let solid = |track: &mut Track| {
        let hull = Support::Hull {
            rotation: nalgebra::Matrix3::identity(),
            translation: V::zeros(),
            vertices,
        };
        let s = gjk::signed_distance(&query.core, &hull);
        let c = Closest::from_cores(&s, part.radius(), 0.0);
        if c.dist > TOUCH {
            // Apart after all (round-off at the surface): certified outside.
            track.side = Some((place, c.dist, false));
        }
        Some(c).filter(|c| c.dist < bound)
    };
    let known = track.known_side(&place);
    if let Some((true, _)) = known {
        return solid(track);
    }
    // Certified from the last call's nearest triangle and normal, when they still hold.
    if let Some((hit, separation)) = bvh.nearest_on_solid(&query, bound, track) {
        if known.is_none_or(|(_, remaining)| remaining < separation) {
            track.side = Some((place, separation, false));
        }
        return hit.map(Closest::from_hit).filter(|c| c.dist < bound);
    }
    // An unknown side needs the nearest surface point, whatever the bound.
    let walk_bound = if known.is_some() {
        bound
    } else {
        f64::INFINITY
    };
    let Some(hit) = bvh.nearest(&query, walk_bound.max(TOUCH), track) else {
        // Known to be outside, and at least the bound from the surface: keep whichever
        // certificate lasts longer.
        if known.is_none_or(|(_, remaining)| remaining < bound) {
            track.side = Some((place, bound, false));
        }
        return None;
    };
    if hit.dist > TOUCH {
        let outside = bvh
            .outside(&hit)
            .expect("a solid's hierarchy has pseudo-normals");
        track.side = Some((place, hit.dist, !outside));
        if outside {
            return Some(Closest::from_hit(hit)).filter(|c| c.dist < bound);
        }
    } else {
        track.side = None;
    }
    solid(track)
}

/// For every (link, obstacle) pair of `scene`, at the link poses of `poses` (from
/// [`kinematics::fk()`] on the chain the scene was built for) and the obstacle poses
/// held by `out` ([`Distances::set_obstacle_pose`]; the scene's until moved): the signed
/// distance (negative when penetrating, minus the depth), the witness points (on the
/// link in the link frame, on the obstacle in the base frame) and the unit normal from
/// link toward obstacle in the base frame. Writes into `out` (made by
/// [`Distances::new`] for this scene) and returns it.
///
/// Everything is f64 and exact to 1e-6 m for every pair (measured: see the crate
/// README): closed forms where they exist, else GJK/EPA stopped at a certified gap of
/// 1e-10 m (EPA with a cylinder: up to about 1e-6 m, see the README). Witness points on
/// curved parts are good to about `sqrt(2 r e)` for a distance gap `e` (under 5e-6 m).
///
/// `out` also keeps, per link part and mesh obstacle, what the walk learnt at the
/// previous call (the nearest triangle; a candidate list while the part moves a few
/// millimetres per call; for a solid, which side the part is on): reusing one
/// `Distances` along a trajectory, as a control loop does, makes later calls cheaper
/// and changes no answer. No heap allocation.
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
/// assert!((d.distance - 0.14).abs() < 1e-12);
/// assert!((d.normal.y - 1.0).abs() < 1e-12);
/// assert!((d.point_link.y - 0.01).abs() < 1e-12); // on link1's top face, link frame
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn distances<'d>(
    scene: &Scene,
    poses: &Poses,
    out: &'d mut Distances,
) -> Result<&'d Distances> {
    distances_where(scene, poses, out, |_| true)
}

/// [`distances`] for the pairs `wanted` accepts only (by their index in
/// [`Distances::pairs`], link-major); the other pairs keep what the last call that
/// computed them wrote. For a caller that can tell a pair is far without a query (the
/// contact's broad phase). No heap allocation.
///
/// # Errors
/// As [`distances`].
pub fn distances_where<'d>(
    scene: &Scene,
    poses: &Poses,
    out: &'d mut Distances,
    mut wanted: impl FnMut(usize) -> bool,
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
    let mut queried = false;
    for (i, link) in scene.links.iter().enumerate() {
        let pose_base_link = poses.link(link.link);
        for (o, obstacle) in scene.obstacles.iter().enumerate() {
            if !wanted(i * nobs + o) {
                continue;
            }
            queried = true;
            let pose_base_obstacle = out.obstacle_poses[o];
            let pose_obstacle_link = pose_base_obstacle.inv_mul(pose_base_link);
            let mut best: Option<Closest> = None;
            // Spheres first: cheapest, and their distance bounds the other parts'.
            let is_ball = |p: &&crate::shape::Part| matches!(p.shape, Convex::Ball { .. });
            let order = (link.parts.iter().enumerate().filter(|(_, p)| is_ball(p)))
                .chain(link.parts.iter().enumerate().filter(|(_, p)| !is_ball(p)));
            for (k, part) in order {
                let pose = pose_obstacle_link * part.pose_link_part;
                let bound = best.map_or(f64::INFINITY, |b| b.dist);
                let w = match &obstacle.geometry {
                    ObstacleGeometry::Convex(shape) => {
                        closest_convex(&part.shape, &pose, shape, bound)
                    }
                    ObstacleGeometry::Mesh(mesh) => closest_mesh(
                        &part.shape,
                        &pose,
                        mesh,
                        bound,
                        &mut out.tracks[(first_part + k) * nobs + o],
                    ),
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
                    pair.point_link =
                        pose_obstacle_link.inverse_transform_point(&Point3::from(w.point1));
                    pair.point_obstacle = pose_base_obstacle * Point3::from(w.point2);
                    pair.normal = pose_base_obstacle.rotation
                        * w.normal
                            .try_normalize(f64::MIN_POSITIVE)
                            .unwrap_or_else(V::x);
                }
                None => {
                    // A link with no part (never built) or an empty mesh: far away, so
                    // it is never selected, rather than an invented distance.
                    pair.distance = f64::INFINITY;
                }
            }
        }
        first_part += link.parts.len();
    }
    out.queries += u64::from(queried);
    Ok(out)
}
