//! The scene of a simulated run: the recording subsampled to at most [`MAX_FPS`] frames
//! per second of simulated time; per frame the links' poses (our FK), the points the
//! controller chooses there with their `C_true` and `C*` ellipsoids (the controller's
//! [`control::solve`] at the recorded configuration: the simulation does not record
//! them), the object's contact point and force, the obstacles' contact forces
//! ([`contact::compute`] at the recorded state), and the panel's displacements.

use contact::{ContactData, ContactModel};
use control::{ControlData, ControlModel, Point};
use geometry::Obstacle;
use kinematics::{Data, LinkId, Poses, Robot, TaskSpace, fk};
use nalgebra::{DMatrix, DVector, Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::ellipsoid::ellipsoid;
use crate::encode::{f32s, u32s};
use crate::error::{Error, Result};
use crate::robot::{MeshTable, drawn_links, links};
use crate::scene::{
    Contacts, FORMAT, Frames, Object, PanelPoint, PointTrack, Scales, Scene, pose7,
};

/// At most this many frames per second of simulated time \[1/s\].
pub const MAX_FPS: f64 = 60.0;

/// Numbers per frame of a [`PointTrack`]: present, position (3), `C_true`'s ellipsoid
/// (4 + 3), `C*`'s (4 + 3).
const POINT_STRIDE: usize = 18;

/// The names of the six task rows (linear first).
const SIX_ROWS: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

/// What a simulation recorded, one entry per sample (the simulation's trace, borrowed).
#[derive(Debug, Clone, Copy)]
pub struct Recording<'a> {
    /// Time of each sample \[s\], increasing.
    pub time: &'a [f64],
    /// Joint positions [rad or m].
    pub q: &'a [DVector<f64>],
    /// Joint velocities [rad/s or m/s].
    pub v: &'a [DVector<f64>],
    /// Per sample, per tracked point ([`Run::tracked`]'s order): its displacement from
    /// its initial pose in its frame, l rows \[m, rad\].
    pub displacement: &'a [Vec<DVector<f64>>],
    /// Per sample, the object's force on the contact point in the task frame, l rows
    /// [N, N m] (empty without an object).
    pub contact_force: &'a [DVector<f64>],
}

/// A run to replay.
#[derive(Debug, Clone, Copy)]
pub struct Run<'a> {
    /// The page's title.
    pub title: &'a str,
    /// The robot (its visual and collision shapes).
    pub robot: &'a Robot,
    /// The controller's model the run used (chain, task space, points, obstacles).
    pub model: &'a ControlModel,
    /// The obstacles, posed.
    pub obstacles: &'a [Obstacle],
    /// The contact with the obstacles, when it was on.
    pub contact: Option<&'a ContactModel>,
    /// Whether the run had an object spring on the contact.
    pub object: bool,
    /// The tracked points, in the order of [`Recording::displacement`], with their
    /// targets.
    pub tracked: &'a [Point],
    /// The external forces: the point's name, the value in its frame (l rows) [N, N m],
    /// the start \[s\].
    pub forces: &'a [(String, Vec<f64>, f64)],
    /// The recording.
    pub recording: Recording<'a>,
}

/// The recorded samples kept: the first, then each one at least `1 / MAX_FPS` after the
/// last kept, and the last sample (so that the page ends where the run ends).
pub fn subsample(time: &[f64]) -> Vec<usize> {
    let mut kept: Vec<usize> = Vec::new();
    for (k, t) in time.iter().enumerate() {
        match kept.last() {
            None => kept.push(k),
            Some(&last) if t - time[last] >= 1.0 / MAX_FPS => kept.push(k),
            _ => {}
        }
    }
    if let (Some(&last), Some(end)) = (kept.last(), time.len().checked_sub(1))
        && last != end
    {
        // The end replaces the last kept frame when it would come less than a frame
        // period after it: the rate stays at most MAX_FPS.
        if time[end] - time[last] < 1.0 / MAX_FPS && kept.len() > 1 {
            kept.pop();
        }
        kept.push(end);
    }
    kept
}

/// The translation axis of each of a point's rows (`None` for a rotation row).
fn axes(space: TaskSpace, rows: impl Iterator<Item = usize>) -> Vec<Option<usize>> {
    rows.map(|r| Some(space.rows()[r]).filter(|&a| a < 3))
        .collect()
}

/// The link's pose in the base frame with the frame's rotation (as the object's rest
/// frame).
fn frame_pose(position: Vector3<f64>, rotation: &Rotation3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(position),
        UnitQuaternion::from_rotation_matrix(rotation),
    )
}

/// The ellipsoid's force scale \[N\]: the largest external force's magnitude (its
/// translational part), or 10 N when there is none.
fn ellipsoid_force(forces: &[(String, Vec<f64>, f64)], space: TaskSpace) -> f64 {
    let largest = forces
        .iter()
        .map(|(_, v, _)| {
            v.iter()
                .enumerate()
                .filter(|(r, _)| space.rows()[*r] < 3)
                .map(|(_, x)| x * x)
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0f64, f64::max);
    if largest > 0.0 { largest } else { 10.0 }
}

/// What a run's page draws that does not depend on the run: the robot's links with
/// their shapes, the obstacles, the meshes (read, simplified, quantised) and the warnings
/// about shapes that could not be drawn. Reading the meshes is most of a page's cost for a
/// robot with large mesh files, and needs nothing from the run: [`Geometry::new`] can run
/// before or beside the simulation, and [`scene_with`] adds the run's frames.
#[derive(Debug, Clone)]
pub struct Geometry {
    ids: Vec<LinkId>,
    links: Vec<crate::scene::Link>,
    obstacles: Vec<crate::scene::Obstacle>,
    meshes: MeshTable,
    warnings: Vec<String>,
}

impl Geometry {
    /// The geometry of `chain` (of `robot`) and of `obstacles` (posed).
    ///
    /// # Errors
    /// An obstacle mesh that does not read, or an obstacle pose that is not finite. A
    /// robot mesh that does not read is a warning on the page, not an error.
    pub fn new(
        robot: &Robot,
        chain: &kinematics::Chain,
        obstacles: &[Obstacle],
    ) -> Result<Geometry> {
        let mut warnings = Vec::new();
        let mut meshes = MeshTable::default();
        let (ids, link_list) = links(robot, chain, &mut meshes, &mut warnings);
        let obstacle_list = crate::robot::obstacles(obstacles, &mut meshes)?;
        Ok(Geometry {
            ids,
            links: link_list,
            obstacles: obstacle_list,
            meshes,
            warnings,
        })
    }

    /// Whether this is the geometry of `run`'s chain and obstacles: the links the chain
    /// draws ([`drawn_links`]), named as in the run's robot, and the run's obstacles by
    /// name at their poses. The poses compare to the bit: both are `pose7` of the same
    /// [`Obstacle::pose`], so any difference is another pose, not rounding.
    fn is_of(&self, run: &Run<'_>) -> bool {
        let same_links = drawn_links(run.model.chain()) == self.ids
            && self.links.len() == self.ids.len()
            && self
                .links
                .iter()
                .zip(&self.ids)
                .all(|(l, id)| run.robot.links.get(id.0).is_some_and(|r| r.name == l.name));
        let same_obstacles = self.obstacles.len() == run.obstacles.len()
            && self.obstacles.iter().zip(run.obstacles).all(|(g, o)| {
                g.name == o.name
                    && o.pose().is_ok_and(|p| {
                        pose7(&p).map(f64::to_bits) == g.shape.origin.map(f64::to_bits)
                    })
            });
        same_links && same_obstacles
    }
}

/// The scene of a run.
///
/// # Errors
/// [`Error::Dimension`] for a recording whose series differ in length; forward
/// kinematics, the controller's solve or the contact at a frame failing; obstacle meshes
/// that do not read. A robot mesh that does not read is a warning on the page, not an
/// error.
pub fn scene(run: &Run<'_>) -> Result<(Scene, Vec<String>)> {
    let geometry = Geometry::new(run.robot, run.model.chain(), run.obstacles)?;
    scene_with(geometry, run)
}

/// The scene of a run whose [`Geometry`] was built apart (of the run's robot, chain and
/// obstacles).
///
/// # Errors
/// As [`scene`] (the meshes are already read); [`Error::Mismatch`] when `geometry` is not
/// of the run's chain and obstacles.
pub fn scene_with(geometry: Geometry, run: &Run<'_>) -> Result<(Scene, Vec<String>)> {
    check_lengths(&run.recording, run.object)?;
    if !geometry.is_of(run) {
        return Err(Error::Mismatch(
            "the page's geometry was built for another chain or other obstacles",
        ));
    }
    let rec = &run.recording;
    let model = run.model;
    let chain = model.chain();
    let space = model.space();
    let kept = subsample(rec.time);
    let force_scale = ellipsoid_force(run.forces, space);
    let mut kdata = Data::new(chain);
    let mut cdata = ControlData::new(model);
    let mut contact_data = run.contact.map(ContactData::new);
    let mut g = Gathered {
        poses7: Vec::with_capacity(kept.len() * geometry.ids.len() * 7),
        offsets: vec![0],
        ..Gathered::default()
    };
    for (f, &k) in kept.iter().enumerate() {
        let t = rec.time[k];
        let q = rec.q[k].as_slice();
        let poses = fk(chain, &mut kdata, q).map_err(|source| Error::Kinematics {
            source: Box::new(source),
        })?;
        g.link_poses(poses, &geometry.ids);
        if run.object {
            g.object(model, poses, &rec.contact_force[k]);
        }
        if let (Some(cm), Some(cd)) = (run.contact, contact_data.as_mut()) {
            let pairs = contact::compute(cm, cd, poses, q, Some(rec.v[k].as_slice()), None)
                .map_err(|source| Error::Contact {
                    time: t,
                    source: Box::new(source),
                })?;
            g.contacts(poses, pairs);
        }
        // The points the controller chooses here, and the closed chain's compliance.
        let solution = control::solve(model, &mut cdata, q).map_err(|source| Error::Control {
            time: t,
            source: Box::new(source),
        })?;
        let points = model.points_at(cdata.command().chosen_points());
        let c_true = solution.evaluation.true_compliance.as_ref();
        g.points(f, space, poses, &points, c_true, force_scale);
    }
    for o in run.obstacles {
        g.extent = g.extent.max(o.xyz.norm());
    }
    let frames = Frames {
        count: kept.len(),
        time: f32s(kept.iter().map(|&k| rec.time[k])),
        poses: f32s(g.poses7),
    };
    let object = g.rest.map(|rest| Object {
        rest: pose7(&rest),
        contact: f32s(g.object_contact),
        force: f32s(g.object_force),
    });
    let Geometry {
        links: link_list,
        obstacles: obstacle_list,
        meshes,
        warnings,
        ..
    } = geometry;
    let scene = Scene {
        format: FORMAT,
        title: run.title.to_owned(),
        space: space.name(),
        meshes: meshes.into_meshes(),
        links: link_list,
        obstacles: obstacle_list,
        frames,
        object,
        points: g
            .tracks
            .into_iter()
            .map(|(name, data)| PointTrack {
                name,
                frames: f32s(data),
            })
            .collect(),
        contacts: run.contact.map(|_| Contacts {
            offsets: u32s(g.offsets),
            arrows: f32s(g.arrows),
        }),
        panel: panel(run, &kept),
        joints: Vec::new(),
        scales: Scales {
            ellipsoid_force: force_scale,
            arrow_per_newton: arrow_scale(g.largest_force, g.extent),
            extent: g.extent.max(0.1),
        },
        warnings: warnings.clone(),
        cloud: None,
    };
    Ok((scene, warnings))
}

/// [`Error::Dimension`] unless every series of `rec` has one entry per sample
/// (`contact_force` too when the run had an `object`).
fn check_lengths(rec: &Recording<'_>, object: bool) -> Result<()> {
    let n = rec.time.len();
    let mut series = vec![
        ("q", rec.q.len()),
        ("v", rec.v.len()),
        ("displacement", rec.displacement.len()),
    ];
    if object {
        series.push(("contact_force", rec.contact_force.len()));
    }
    match series.into_iter().find(|&(_, got)| got != n) {
        Some((what, got)) => Err(Error::Dimension {
            what,
            expected: n,
            got,
        }),
        None => Ok(()),
    }
}

/// The per-frame numbers of a run's page as [`scene_with`] gathers them, frame by frame.
#[derive(Debug, Default)]
struct Gathered {
    /// Every link's pose per frame, 7 numbers each ([`pose7`]), in the drawn links' order.
    poses7: Vec<f64>,
    /// The object's contact point per frame (base frame) \[m\].
    object_contact: Vec<f64>,
    /// The object's force on it per frame (base frame, translational part) \[N\].
    object_force: Vec<f64>,
    /// The object's rest frame: the contact frame at the first frame.
    rest: Option<Isometry3<f64>>,
    /// Where each frame's obstacle contact arrows start in `arrows` (one more than the
    /// frames).
    offsets: Vec<u32>,
    /// The obstacle contact arrows: point \[m\] and force \[N\], 6 numbers each.
    arrows: Vec<f64>,
    /// Point tracks by name (a name chosen twice in one frame gets a second track),
    /// [`POINT_STRIDE`] numbers per frame.
    tracks: Vec<(String, Vec<f64>)>,
    /// The largest force drawn as an arrow \[N\].
    largest_force: f64,
    /// The largest distance of a link or obstacle from the base \[m\].
    extent: f64,
}

impl Gathered {
    /// The frame's link poses, in `ids`' order.
    fn link_poses(&mut self, poses: &Poses, ids: &[LinkId]) {
        for id in ids {
            let p = poses.link(*id);
            self.extent = self.extent.max(p.translation.vector.norm());
            self.poses7.extend(pose7(p));
        }
    }

    /// The frame's object contact point and force (`force`: the object's force in the
    /// task frame, the model's task rows).
    fn object(&mut self, model: &ControlModel, poses: &Poses, force: &DVector<f64>) {
        let contact_frame = model.contact().frame;
        let c = poses.point(&contact_frame.point).coords;
        if self.rest.is_none() {
            self.rest = Some(frame_pose(c, &contact_frame.rotation));
        }
        let mut lin = Vector3::zeros();
        for (r, &six) in model.space().rows().iter().enumerate() {
            if six < 3 {
                lin[six] = force[r];
            }
        }
        let w = contact_frame.rotation * lin;
        self.largest_force = self.largest_force.max(w.norm());
        self.object_contact.extend(c.iter().copied());
        self.object_force.extend(w.iter().copied());
    }

    /// The frame's obstacle contact forces on the links, one arrow per pair in contact.
    fn contacts(&mut self, poses: &Poses, pairs: &[contact::PairContact]) {
        for p in pairs.iter().filter(|p| p.force > 0.0) {
            let at = poses.link(p.link) * p.point_link;
            let force = -p.force * p.normal;
            self.largest_force = self.largest_force.max(p.force);
            self.arrows
                .extend(at.coords.iter().chain(force.iter()).copied());
        }
        self.offsets.push((self.arrows.len() / 6) as u32);
    }

    /// Frame `f`'s chosen `points`: position, `C_true`'s ellipsoid (its block of
    /// `c_true`, NaN when unbounded) and the target's, each in its track; a track whose
    /// point is not chosen here gets a row of zeros (absent).
    fn points(
        &mut self,
        f: usize,
        space: TaskSpace,
        poses: &Poses,
        points: &[Point],
        c_true: Option<&DMatrix<f64>>,
        force_scale: f64,
    ) {
        let tracks = &mut self.tracks;
        let mut start = 0;
        let mut used = vec![false; tracks.len()];
        for p in points {
            let r = p.frame.rows.len();
            let block = start..start + r;
            start += r;
            let ax = axes(space, p.frame.rows.iter());
            let mut row = vec![0.0; POINT_STRIDE];
            row[0] = 1.0;
            let at = poses.point(&p.frame.point).coords;
            row[1..4].copy_from_slice(at.as_slice());
            match c_true {
                Some(c) => {
                    let b = c.view((block.start, block.start), (r, r)).into_owned();
                    let (quat, semi) = ellipsoid(&b, &ax, &p.frame.rotation, force_scale);
                    row[4..8].copy_from_slice(&quat);
                    row[8..11].copy_from_slice(&semi);
                }
                None => row[4..11].fill(f64::NAN),
            }
            let (quat, semi) =
                ellipsoid(p.target.compliance(), &ax, &p.frame.rotation, force_scale);
            row[11..15].copy_from_slice(&quat);
            row[15..18].copy_from_slice(&semi);
            let slot = match (0..tracks.len()).find(|&i| !used[i] && tracks[i].0 == p.name) {
                Some(i) => i,
                None => {
                    tracks.push((p.name.clone(), vec![0.0; f * POINT_STRIDE]));
                    used.push(false);
                    tracks.len() - 1
                }
            };
            used[slot] = true;
            tracks[slot].1.extend(row);
        }
        for (i, (_, data)) in tracks.iter_mut().enumerate() {
            if !used[i] {
                data.extend([0.0; POINT_STRIDE]);
            }
        }
    }
}

/// Arrows' length per newton \[m/N\]: the largest force drawn a fifth of the scene's
/// size long (1 cm per newton when there is no force).
fn arrow_scale(largest: f64, extent: f64) -> f64 {
    if largest > 0.0 {
        0.2 * extent.max(0.1) / largest
    } else {
        0.01
    }
}

/// The panel: each tracked point's displacement on its targeted rows, and `C* f` with
/// `f` the external forces at the point that have started by the frame's time.
fn panel(run: &Run<'_>, kept: &[usize]) -> Vec<PanelPoint> {
    let space = run.model.space();
    let rec = &run.recording;
    run.tracked
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let rows: Vec<usize> = p.frame.rows.iter().collect();
            let c = p.target.compliance();
            let mut displacement = Vec::with_capacity(kept.len() * rows.len());
            let mut target = Vec::with_capacity(kept.len() * rows.len());
            for &k in kept {
                let t = rec.time[k];
                let d = &rec.displacement[k][i];
                displacement.extend(rows.iter().map(|&r| d[r]));
                let mut f = DVector::zeros(rows.len());
                for (_, value, _) in run
                    .forces
                    .iter()
                    .filter(|(name, _, start)| *name == p.name && *start <= t)
                {
                    for (j, &r) in rows.iter().enumerate() {
                        f[j] += value[r];
                    }
                }
                target.extend((c * f).iter().copied());
            }
            PanelPoint {
                name: p.name.clone(),
                rows: rows
                    .iter()
                    .map(|&r| SIX_ROWS[space.rows()[r]].to_owned())
                    .collect(),
                displacement: f32s(displacement),
                target: f32s(target),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whatever the recording period, consecutive frames are at least a frame period
    /// apart (at most 60 per second) and the first and last samples are kept.
    #[test]
    fn subsampling_keeps_at_most_max_fps() {
        for (dt, n) in [(1e-3, 10_001), (0.05, 41), (0.0167, 7), (0.004, 30)] {
            let time: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
            let kept = subsample(&time);
            assert_eq!(kept[0], 0);
            assert_eq!(*kept.last().unwrap(), n - 1);
            for w in kept.windows(2) {
                // f64 rounding of k dt: a few ulps of the times.
                assert!(time[w[1]] - time[w[0]] >= 1.0 / MAX_FPS - 1e-12, "dt {dt}");
            }
            let span = time[n - 1];
            assert!(kept.len() as f64 <= span * MAX_FPS + 1.0 + 1e-9, "dt {dt}");
        }
        // A run shorter than a frame period still shows where it starts and ends.
        assert_eq!(subsample(&[0.0, 1e-4, 2e-4]), [0, 2]);
        assert_eq!(subsample(&[0.0]), [0]);
        assert!(subsample(&[]).is_empty());
    }
}
