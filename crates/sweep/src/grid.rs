//! [`Grid`]: what a sweep varies, parsed from a grid spec, and the [`Sample`] at each
//! index.
//!
//! A spec is a list of items `KEY=VALUES`, separated by spaces, `;` or new lines (`#`
//! starts a comment that runs to the end of the line):
//!
//! | `KEY` | varies | unit |
//! | --- | --- | --- |
//! | a joint of the chain | that joint's position (the others stay at the scenario's `q`) | rad or m |
//! | `object_scale` | the object's stiffness `K_o`, times the value (`C_o` divided by it) | - |
//! | `force_scale` | every `[[simulation.force]]`, times the value (`--simulate` only) | - |
//! | `obstacle.NAME.x` (`.y`, `.z`) | the obstacle's position, offset along a base axis | m |
//! | `configurations` | whole configurations: a CSV file, a header of joint names and one configuration per line | rad or m |
//! | `samples`, `seed` | Monte Carlo draws per grid point (default 1), and their seed (default 0) | - |
//!
//! `VALUES` is `lo:hi:n` (n values evenly spaced from lo to hi, both included), a list
//! `a,b,c`, or `lo~hi`: a uniform random draw per sample (then `samples` says how many).
//! The samples are the Cartesian product of the listed axes in the order given (the last
//! varies fastest), each repeated `samples` times with fresh draws. A draw depends only on
//! the seed and the sample's index, so any split of the indices into chunks, threads or
//! machines gives the same samples.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::error::{Error, Result};

/// The values an axis takes.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Listed values (from `a,b,c` or `lo:hi:n`).
    List(Vec<f64>),
    /// A uniform draw in `[lo, hi)` per sample.
    Uniform(f64, f64),
}

impl Values {
    /// Number of grid values (a random axis does not multiply the grid).
    fn len(&self) -> usize {
        match self {
            Values::List(v) => v.len(),
            Values::Uniform(..) => 1,
        }
    }
}

/// What an axis varies.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// The chain's joint at this index (in [`multipoint::kinematics::Chain::joint_names`] order).
    Joint(usize),
    /// The object stiffness scale.
    ObjectScale,
    /// The external forces' scale.
    ForceScale,
    /// An obstacle (index in the scene) offset along base axis 0, 1 or 2.
    Obstacle(usize, usize),
}

/// One axis of the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Its key as written (`iiwa_joint_1`, `object_scale`, `obstacle.post.y`).
    pub key: String,
    /// What it varies.
    pub target: Target,
    /// Its values.
    pub values: Values,
}

/// What a scenario offers a grid to vary: its joints (with their values at the
/// scenario's configuration) and its obstacles.
#[derive(Debug, Clone)]
pub struct Space {
    /// The chain's joint names, base to tip.
    pub joints: Vec<String>,
    /// The scenario's configuration \[rad or m\].
    pub q: Vec<f64>,
    /// The obstacles' names.
    pub obstacles: Vec<String>,
    /// Whether the scenario has an object (for `object_scale`).
    pub object: bool,
}

/// A parsed grid: the axes (grid and random), the configurations read from a file, the
/// Monte Carlo count and seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// The axes, in the order given.
    pub axes: Vec<Axis>,
    /// Configurations from a `configurations` file (full `q` each), or none.
    pub configurations: Option<Configurations>,
    /// Draws per grid point.
    pub samples: usize,
    /// The draws' seed.
    pub seed: u64,
    /// The spec's text, as given (it rebuilds the grid elsewhere, e.g. in a worker).
    pub spec: String,
    /// Where the spec came from (`--grid` or a file), for messages.
    pub origin: String,
}

/// Configurations read from a CSV file.
#[derive(Debug, Clone, PartialEq)]
pub struct Configurations {
    /// The file.
    pub path: PathBuf,
    /// Its position in the axis order (the product's).
    pub position: usize,
    /// Full configurations \[rad or m\], one per line of the file.
    pub rows: Vec<Vec<f64>>,
}

/// One sample: the configuration and the perturbations of the scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Its index in the sweep.
    pub index: usize,
    /// The configuration \[rad or m\].
    pub q: Vec<f64>,
    /// The object's stiffness scale \[-\].
    pub object_scale: f64,
    /// The forces' scale \[-\].
    pub force_scale: f64,
    /// Per obstacle, its offset from the scenario's position, base frame \[m\].
    pub offsets: Vec<Vector3<f64>>,
}

/// SplitMix64 (Steele, Lea and Flood 2014): the draws of one sample, seeded by the grid's
/// seed and the sample's index alone.
#[derive(Debug, Clone)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1): the top 53 bits.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

impl Grid {
    /// Parses `spec` (inline, as `--grid` gives it) against the scenario's `space`.
    /// A `configurations` file is relative to the working directory.
    ///
    /// # Errors
    /// [`Error::Grid`] naming the item at fault: an unknown joint or obstacle, a key given
    /// twice, a value that is not a number, `n < 1`, a non-positive or non-finite scale,
    /// `samples` without a random axis; a configurations file that cannot be read or
    /// does not fit (naming its line).
    pub fn parse(spec: &str, space: &Space) -> Result<Grid> {
        Grid::parse_from(spec, "--grid", Path::new("."), space)
    }

    /// Reads a grid spec from a file (relative paths in it are relative to the file).
    ///
    /// # Errors
    /// As [`Grid::parse`], naming the file and line; [`Error::Io`].
    pub fn read(path: &Path, space: &Space) -> Result<Grid> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_owned(),
            source,
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Grid::parse_from(&text, &path.display().to_string(), dir, space)
    }

    /// `--grid SPEC`: the file at `SPEC` when there is one, else `SPEC` itself.
    ///
    /// # Errors
    /// As [`Grid::read`] and [`Grid::parse`].
    pub fn from_arg(spec: &str, space: &Space) -> Result<Grid> {
        let path = Path::new(spec);
        if !spec.contains('=') && path.is_file() {
            Grid::read(path, space)
        } else {
            Grid::parse(spec, space)
        }
    }

    /// Parses `text` from `origin`, with files relative to `dir`.
    pub(crate) fn parse_from(text: &str, origin: &str, dir: &Path, space: &Space) -> Result<Grid> {
        let mut grid = Grid {
            axes: Vec::new(),
            configurations: None,
            samples: 1,
            seed: 0,
            spec: text.to_owned(),
            origin: origin.to_owned(),
        };
        let mut seen: Vec<String> = Vec::new();
        let mut samples_given = false;
        for (number, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("");
            let bad = |item: &str, message: String| Error::Grid {
                origin: origin.to_owned(),
                line: (text.lines().count() > 1).then_some(number + 1),
                item: item.to_owned(),
                message,
            };
            for item in line
                .split(|c: char| c.is_whitespace() || c == ';')
                .filter(|s| !s.is_empty())
            {
                let Some((key, value)) = item.split_once('=') else {
                    return Err(bad(item, "is not KEY=VALUES".into()));
                };
                if seen.iter().any(|k| k == key) {
                    return Err(bad(item, format!("'{key}' is given twice")));
                }
                seen.push(key.to_owned());
                match key {
                    "samples" => {
                        grid.samples = value
                            .parse()
                            .ok()
                            .filter(|n| *n >= 1)
                            .ok_or_else(|| bad(item, "must be a whole number >= 1".into()))?;
                        samples_given = true;
                    }
                    "seed" => {
                        grid.seed = value
                            .parse()
                            .map_err(|_| bad(item, "must be a whole number >= 0".into()))?;
                    }
                    "configurations" => {
                        let path = dir.join(value);
                        let rows = read_configurations(&path, space)?;
                        grid.configurations = Some(Configurations {
                            path,
                            position: grid.axes.len(),
                            rows,
                        });
                    }
                    _ => {
                        let target = target(key, space).map_err(|m| bad(item, m))?;
                        let values = values(value).map_err(|m| bad(item, m))?;
                        let check = |v: f64| match target {
                            Target::ObjectScale if !(v.is_finite() && v > 0.0) => {
                                Err(format!("a stiffness scale must be positive, got {v}"))
                            }
                            _ => Ok(()),
                        };
                        match &values {
                            Values::List(v) => v.iter().try_for_each(|x| check(*x)),
                            Values::Uniform(lo, hi) => check(*lo).and(check(*hi)),
                        }
                        .map_err(|m| bad(item, m))?;
                        grid.axes.push(Axis {
                            key: key.to_owned(),
                            target,
                            values,
                        });
                    }
                }
            }
        }
        let random = grid
            .axes
            .iter()
            .any(|a| matches!(a.values, Values::Uniform(..)));
        let bad = |message: String| Error::Grid {
            origin: origin.to_owned(),
            line: None,
            item: "samples".into(),
            message,
        };
        if samples_given && !random && grid.samples > 1 {
            return Err(bad(
                "repeats identical samples: give a random axis (lo~hi) to draw from".into(),
            ));
        }
        if grid.configurations.is_some()
            && let Some(a) = grid
                .axes
                .iter()
                .find(|a| matches!(a.target, Target::Joint(_)))
        {
            return Err(bad(format!(
                "'{}' and configurations both set joints: give one of them",
                a.key
            )));
        }
        if grid.is_empty() {
            return Err(bad("the grid has no sample".into()));
        }
        Ok(grid)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        let rows = self.configurations.as_ref().map_or(1, |c| c.rows.len());
        self.axes.iter().map(|a| a.values.len()).product::<usize>() * rows * self.samples
    }

    /// Whether the grid has no sample (never, once parsed).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether some axis scales the forces (only a simulation feels them).
    pub fn scales_forces(&self) -> bool {
        self.axes.iter().any(|a| a.target == Target::ForceScale)
    }

    /// The grid axes of joints (listed values), in order: what a heatmap can span.
    pub fn joint_axes(&self) -> impl Iterator<Item = &Axis> {
        self.axes
            .iter()
            .filter(|a| matches!((&a.target, &a.values), (Target::Joint(_), Values::List(_))))
    }

    /// The sample at `index` (`< len()`), over the scenario's `space`.
    ///
    /// # Panics
    /// If `index >= len()`.
    pub fn sample(&self, index: usize, space: &Space) -> Sample {
        assert!(index < self.len(), "sample {index} of {}", self.len());
        let mut rest = index / self.samples;
        // Mixed radix, the last axis fastest; the configurations sit at their position.
        let mut radices: Vec<usize> = self.axes.iter().map(|a| a.values.len()).collect();
        if let Some(c) = &self.configurations {
            radices.insert(c.position, c.rows.len());
        }
        let mut digits = vec![0; radices.len()];
        for (d, r) in digits.iter_mut().zip(&radices).rev() {
            *d = rest % r;
            rest /= r;
        }
        let mut q = space.q.clone();
        if let Some(c) = &self.configurations {
            q.clone_from(&c.rows[digits.remove(c.position)]);
        }
        let mut rng = SplitMix64(self.seed ^ (index as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
        let mut sample = Sample {
            index,
            q,
            object_scale: 1.0,
            force_scale: 1.0,
            offsets: vec![Vector3::zeros(); space.obstacles.len()],
        };
        for (axis, digit) in self.axes.iter().zip(digits) {
            let v = match &axis.values {
                Values::List(v) => v[digit],
                Values::Uniform(lo, hi) => lo + (hi - lo) * rng.unit(),
            };
            match axis.target {
                Target::Joint(j) => sample.q[j] = v,
                Target::ObjectScale => sample.object_scale = v,
                Target::ForceScale => sample.force_scale = v,
                Target::Obstacle(o, k) => sample.offsets[o][k] = v,
            }
        }
        sample
    }
}

/// What `key` varies in `space`.
fn target(key: &str, space: &Space) -> std::result::Result<Target, String> {
    match key {
        "object_scale" if !space.object => Err("the scenario has no [object] to scale".into()),
        "object_scale" => Ok(Target::ObjectScale),
        "force_scale" => Ok(Target::ForceScale),
        _ => {
            if let Some(rest) = key.strip_prefix("obstacle.") {
                let (name, axis) = rest
                    .rsplit_once('.')
                    .ok_or("must be obstacle.NAME.x, .y or .z")?;
                let k = ["x", "y", "z"]
                    .iter()
                    .position(|a| *a == axis)
                    .ok_or("must be obstacle.NAME.x, .y or .z")?;
                let o = space
                    .obstacles
                    .iter()
                    .position(|n| n == name)
                    .ok_or_else(|| {
                        format!(
                            "no obstacle is named '{name}' (the scenario has: {})",
                            list(&space.obstacles)
                        )
                    })?;
                return Ok(Target::Obstacle(o, k));
            }
            space
                .joints
                .iter()
                .position(|j| j == key)
                .map(Target::Joint)
                .ok_or_else(|| {
                    format!(
                        "is not a joint of the chain ({}), object_scale, force_scale, \
                         obstacle.NAME.x|y|z, configurations, samples or seed",
                        list(&space.joints)
                    )
                })
        }
    }
}

fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// A number of an axis.
fn number(text: &str) -> std::result::Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("'{text}' is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("'{text}' is not finite"))
    }
}

/// `lo:hi:n`, `a,b,c` or `lo~hi`.
fn values(text: &str) -> std::result::Result<Values, String> {
    if let Some((lo, hi)) = text.split_once('~') {
        let (lo, hi) = (number(lo)?, number(hi)?);
        if lo > hi {
            return Err(format!("the draw's range {lo}~{hi} is empty"));
        }
        return Ok(Values::Uniform(lo, hi));
    }
    let parts: Vec<&str> = text.split(':').collect();
    match parts[..] {
        [lo, hi, n] => {
            let (lo, hi) = (number(lo)?, number(hi)?);
            let n: usize = n
                .trim()
                .parse()
                .ok()
                .filter(|n| *n >= 1)
                .ok_or_else(|| format!("the count '{n}' must be a whole number >= 1"))?;
            // (lo (n - 1 - k) + hi k) / (n - 1): both ends exact, and a value the user
            // would write comes out as written more often than from lo + k (hi - lo) / (n - 1)
            // (0.2:1:3 gives 0.6, not 0.6000000000000001).
            Ok(Values::List(
                (0..n)
                    .map(|k| {
                        if n == 1 {
                            lo
                        } else {
                            let (a, b) = ((n - 1 - k) as f64, k as f64);
                            (lo * a + hi * b) / (n - 1) as f64
                        }
                    })
                    .collect(),
            ))
        }
        [list] => Ok(Values::List(
            list.split(',')
                .map(number)
                .collect::<std::result::Result<_, _>>()?,
        )),
        _ => Err("must be lo:hi:n, a,b,c or lo~hi".into()),
    }
}

/// Reads a configurations CSV: a header of joint names (a subset of the chain's; the
/// others stay at the scenario's values), then one configuration per line.
fn read_configurations(path: &Path, space: &Space) -> Result<Vec<Vec<f64>>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    let origin = path.display().to_string();
    let bad = |line: usize, item: &str, message: String| Error::Grid {
        origin: origin.clone(),
        line: Some(line),
        item: item.to_owned(),
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((n, header)) = lines.next() else {
        return Err(bad(
            1,
            "",
            "is empty: it needs a header of joint names".into(),
        ));
    };
    let mut columns = Vec::new();
    for name in header.split(',').map(str::trim) {
        let j = space.joints.iter().position(|j| j == name).ok_or_else(|| {
            bad(
                n,
                name,
                format!("is not a joint of the chain ({})", list(&space.joints)),
            )
        })?;
        if columns.contains(&j) {
            return Err(bad(n, name, "is given twice".into()));
        }
        columns.push(j);
    }
    let mut rows = Vec::new();
    for (n, line) in lines {
        let values: Vec<&str> = line.split(',').collect();
        if values.len() != columns.len() {
            return Err(bad(
                n,
                line,
                format!("has {} values, the header {}", values.len(), columns.len()),
            ));
        }
        let mut q = space.q.clone();
        for (&j, v) in columns.iter().zip(values) {
            q[j] = number(v).map_err(|m| bad(n, v, m))?;
        }
        rows.push(q);
    }
    if rows.is_empty() {
        return Err(bad(
            n,
            header,
            "has no configuration below the header".into(),
        ));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space() -> Space {
        Space {
            joints: vec!["j1".into(), "j2".into(), "j3".into()],
            q: vec![0.1, 0.2, 0.3],
            obstacles: vec!["post".into()],
            object: true,
        }
    }

    #[test]
    fn product_order_last_axis_fastest() {
        let s = space();
        let g = Grid::parse("j1=0:1:3 j3=5,6", &s).unwrap();
        assert_eq!(g.len(), 6);
        let qs: Vec<Vec<f64>> = (0..6).map(|i| g.sample(i, &s).q).collect();
        assert_eq!(qs[0], vec![0.0, 0.2, 5.0]);
        assert_eq!(qs[1], vec![0.0, 0.2, 6.0]);
        assert_eq!(qs[2], vec![0.5, 0.2, 5.0]);
        assert_eq!(qs[5], vec![1.0, 0.2, 6.0]);
    }

    #[test]
    fn draws_depend_on_the_index_alone() {
        let s = space();
        let g = Grid::parse(
            "j2=0:1:2; object_scale=0.5~2 obstacle.post.y=-0.1~0.1 samples=50 seed=3",
            &s,
        )
        .unwrap();
        assert_eq!(g.len(), 100);
        // The same index gives the same sample whatever was drawn before it.
        let forward: Vec<Sample> = (0..100).map(|i| g.sample(i, &s)).collect();
        for i in (0..100).rev() {
            assert_eq!(g.sample(i, &s), forward[i]);
        }
        // Draws are in range and differ between samples (50 uniform draws on [0.5, 2)
        // all equal has probability 0).
        assert!(forward.iter().all(|x| (0.5..2.0).contains(&x.object_scale)));
        assert!(
            forward
                .iter()
                .all(|x| x.offsets[0].y.abs() <= 0.1 && x.offsets[0].x == 0.0)
        );
        assert!(
            forward
                .windows(2)
                .any(|w| w[0].object_scale != w[1].object_scale)
        );
        // The first 50 samples sit at j2 = 0, the next 50 at j2 = 1.
        assert!(forward[..50].iter().all(|x| x.q[1] == 0.0));
        assert!(forward[50..].iter().all(|x| x.q[1] == 1.0));
    }

    #[test]
    fn bad_items_are_named() {
        let s = space();
        for (spec, expected) in [
            ("j9=0:1:2", "not a joint"),
            ("j1=0:1:0", "count"),
            ("j1=a,b", "not a number"),
            ("j1=1 j1=2", "twice"),
            ("object_scale=0,1", "positive"),
            ("obstacle.wall.x=0,1", "no obstacle is named 'wall'"),
            ("obstacle.post.w=0,1", "obstacle.NAME.x"),
            ("samples=5", "random axis"),
            ("j1", "KEY=VALUES"),
            ("j1=2~1", "empty"),
            ("j1=nan", "not finite"),
        ] {
            let e = Grid::parse(spec, &s).unwrap_err().to_string();
            assert!(e.contains(expected), "{spec}: {e}");
        }
        let no_object = Space {
            object: false,
            ..space()
        };
        let e = Grid::parse("object_scale=1,2", &no_object)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no [object]"), "{e}");
    }

    #[test]
    fn a_file_names_its_lines_and_configurations_read() {
        let dir = std::env::temp_dir().join(format!("sweep-grid-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("q.csv"), "j3, j1\n1, 2\n# a comment\n3,4\n").unwrap();
        std::fs::write(
            dir.join("grid.txt"),
            "# the sweep\nconfigurations=q.csv\nobject_scale=1,2\n",
        )
        .unwrap();
        let s = space();
        let g = Grid::read(&dir.join("grid.txt"), &s).unwrap();
        assert_eq!(g.len(), 4);
        assert_eq!(g.sample(0, &s).q, vec![2.0, 0.2, 1.0]);
        assert_eq!(g.sample(3, &s).q, vec![4.0, 0.2, 3.0]);
        assert_eq!(g.sample(3, &s).object_scale, 2.0);
        std::fs::write(dir.join("bad.txt"), "j1=0,1\n\nj2=x\n").unwrap();
        let e = Grid::read(&dir.join("bad.txt"), &s)
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.txt:3") && e.contains("j2=x"), "{e}");
        std::fs::write(dir.join("q.csv"), "j1,j2\n1\n").unwrap();
        let e = Grid::read(&dir.join("grid.txt"), &s)
            .unwrap_err()
            .to_string();
        assert!(e.contains("q.csv:2") && e.contains("1 values"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
