//! The time series a simulation records, and its CSV form.

use std::io::Write;

use kinematics::TaskSpace;
use nalgebra::DVector;

/// Names of the task-space rows in CSV columns: planar `x, y, rz`; spatial
/// `x, y, z, rx, ry, rz`.
pub fn row_names(space: TaskSpace) -> &'static [&'static str] {
    match space {
        TaskSpace::Planar => &["x", "y", "rz"],
        TaskSpace::Spatial => &["x", "y", "z", "rx", "ry", "rz"],
    }
}

/// What [`crate::Simulation::run`] records, one entry per recorded step.
#[derive(Debug, Clone)]
pub struct Trace {
    /// The task space of the displacement and force rows.
    pub space: TaskSpace,
    /// Chain variable names (q columns).
    pub joint_names: Vec<String>,
    /// Tracked point names, in the order of `displacement[k]`.
    pub point_names: Vec<String>,
    /// Time of each sample \[s\].
    pub time: Vec<f64>,
    /// Joint positions [rad or m].
    pub q: Vec<DVector<f64>>,
    /// Joint velocities [rad/s or m/s].
    pub v: Vec<DVector<f64>>,
    /// Per sample, per tracked point: its displacement from its initial pose in its own
    /// frame, l rows (position change \[m\] rotated into the point frame, then the rotation
    /// error \[rad\]).
    pub displacement: Vec<Vec<DVector<f64>>>,
    /// Per sample: the object's force on the contact point in the task frame,
    /// `-K_o e - D ė` (l rows) [N, N m]; empty without an object.
    pub contact_force: Vec<DVector<f64>>,
    /// Names of the values the [`crate::JointForce`]s record (e.g. each obstacle's contact
    /// force and penetration), in the order of `channel_values[k]`.
    pub channels: Vec<String>,
    /// Per sample: the values of `channels` (empty without channels).
    pub channel_values: Vec<DVector<f64>>,
}

impl Trace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The CSV header: `t, q_<joint>..., d_<point>_<row>..., f_contact_<row>...`, then the
    /// joint forces' channels.
    pub fn csv_header(&self) -> Vec<String> {
        let rows = row_names(self.space);
        let mut h = vec!["t".to_owned()];
        h.extend(self.joint_names.iter().map(|j| format!("q_{j}")));
        for p in &self.point_names {
            h.extend(rows.iter().map(|r| format!("d_{p}_{r}")));
        }
        if !self.contact_force.is_empty() {
            h.extend(rows.iter().map(|r| format!("f_contact_{r}")));
        }
        h.extend(self.channels.iter().cloned());
        h
    }

    /// Writes the trace as CSV (header line, then one line per sample; floats in Rust's
    /// shortest round-trip form).
    ///
    /// # Errors
    /// The writer's I/O errors.
    ///
    /// # Examples
    /// ```
    /// use kinematics::TaskSpace;
    /// use nalgebra::dvector;
    /// let trace = simulation::Trace {
    ///     space: TaskSpace::Planar,
    ///     joint_names: vec!["j1".into()],
    ///     point_names: vec!["tip".into()],
    ///     time: vec![0.0],
    ///     q: vec![dvector![0.5]],
    ///     v: vec![dvector![0.0]],
    ///     displacement: vec![vec![dvector![0.0, 0.0, 0.0]]],
    ///     contact_force: vec![],
    ///     channels: vec![],
    ///     channel_values: vec![],
    /// };
    /// let mut out = Vec::new();
    /// trace.write_csv(&mut out).unwrap();
    /// assert_eq!(String::from_utf8(out).unwrap(), "t,q_j1,d_tip_x,d_tip_y,d_tip_rz\n0,0.5,0,0,0\n");
    /// ```
    pub fn write_csv(&self, mut w: impl Write) -> std::io::Result<()> {
        writeln!(w, "{}", self.csv_header().join(","))?;
        for k in 0..self.len() {
            write!(w, "{}", self.time[k])?;
            for x in self.q[k].iter() {
                write!(w, ",{x}")?;
            }
            for d in &self.displacement[k] {
                for x in d.iter() {
                    write!(w, ",{x}")?;
                }
            }
            if let Some(f) = self.contact_force.get(k) {
                for x in f.iter() {
                    write!(w, ",{x}")?;
                }
            }
            if let Some(c) = self.channel_values.get(k) {
                for x in c.iter() {
                    write!(w, ",{x}")?;
                }
            }
            writeln!(w)?;
        }
        Ok(())
    }
}
