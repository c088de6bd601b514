//! The scene of a sweep (`multipoint sweep --out DIR` writes it as `sweep.html`): the
//! robot at the scenario's configuration and the obstacles at their poses in the file,
//! as on [`crate::view`]'s page, and the samples as point clouds: every targeted point
//! where it is at each sample's configuration (our forward kinematics), coloured by a
//! metric of that sample. The page's selector switches the metric; its legend gives the
//! colour bar with the metric's range.
//!
//! Colours: a number `v` of a metric whose finite values span `[lo, hi]` is
//! `viridis((v - lo) / (hi - lo))` ([`crate::colormap`], the heatmaps' map); a yes/no
//! metric is the map's low end for no and its high end for yes; a sample without a value
//! is grey ([`crate::colormap::NO_VALUE`]). At most [`MAX_POINTS`] samples are drawn:
//! beyond that every k-th, and the page says so.

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use geometry::Obstacle;
use kinematics::{Chain, Data, LinkPoint, Robot, TaskSpace, fk};

use crate::colormap::{NO_VALUE, VIRIDIS, unit, viridis};
use crate::encode::f32s;
use crate::error::{Error, Result};
use crate::robot::{MeshTable, obstacles};
use crate::scene::{self, CloudMetric, CloudTrack, Scene};

/// The most samples a page draws per point: a larger sweep is shown every k-th sample
/// (about 2 MB of positions and colours, and a few ms per frame in software rendering).
pub const MAX_POINTS: usize = 32_768;

/// One metric of every sample.
#[derive(Debug, Clone, Copy)]
pub struct Metric<'a> {
    /// Its name (the sweep's column name).
    pub name: &'a str,
    /// Yes/no (values 0 and 1) rather than a number.
    pub flag: bool,
    /// One value per sample, NaN where the sample has none.
    pub values: &'a [f64],
}

/// A sweep to draw.
#[derive(Debug, Clone, Copy)]
pub struct Sweep<'a> {
    /// The page's title.
    pub title: &'a str,
    /// The robot (its visual and collision shapes).
    pub robot: &'a Robot,
    /// The chain the samples configure.
    pub chain: &'a Chain,
    /// The task space (a planar scenario's plane is drawn as a grid, seen from above).
    pub space: TaskSpace,
    /// The configuration the robot is drawn at [rad or m].
    pub q: &'a [f64],
    /// The obstacles, posed.
    pub obstacles: &'a [Obstacle],
    /// The targeted points: name and link point.
    pub points: &'a [(String, LinkPoint)],
    /// Each sample's configuration [rad or m].
    pub samples: &'a [Vec<f64>],
    /// The metrics, each with one value per sample.
    pub metrics: &'a [Metric<'a>],
    /// The metric shown first (an index in `metrics`).
    pub selected: usize,
}

/// The indices of the samples drawn: all when there are at most [`MAX_POINTS`], else
/// every `stride`-th from the first, `stride = ceil(n / MAX_POINTS)`.
pub fn shown(n: usize) -> (usize, Vec<usize>) {
    let stride = n.div_ceil(MAX_POINTS).max(1);
    (stride, (0..n).step_by(stride).collect())
}

/// A metric's colours at the `shown` samples, with its finite range over all samples and
/// the count of shown samples without a value.
pub fn colors(metric: &Metric<'_>, shown: &[usize]) -> (Vec<[u8; 3]>, Option<[f64; 2]>, usize) {
    let (lo, hi) = metric
        .values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let range = (lo <= hi).then_some([lo, hi]);
    let mut missing = 0;
    let out = shown
        .iter()
        .map(|&i| {
            let v = metric.values[i];
            if !v.is_finite() {
                missing += 1;
                NO_VALUE
            } else if metric.flag {
                viridis(if v > 0.5 { 1.0 } else { 0.0 })
            } else {
                viridis(unit(v, lo, hi))
            }
        })
        .collect();
    (out, range, missing)
}

/// The scene of a sweep.
///
/// # Errors
/// [`Error::Cloud`] for a metric without one value per sample or a `selected` past the
/// metrics; [`Error::Sample`] for a configuration of the wrong size or not finite;
/// [`Error::Kinematics`] for the drawn `q`; obstacle meshes that do not read. Robot meshes that are missing or do not read
/// are warnings on the page.
pub fn scene(sweep: &Sweep<'_>) -> Result<Scene> {
    let n = sweep.samples.len();
    for m in sweep.metrics {
        if m.values.len() != n {
            return Err(Error::Cloud(format!(
                "metric '{}' has {} values for {n} samples",
                m.name,
                m.values.len()
            )));
        }
    }
    if !sweep.metrics.is_empty() && sweep.selected >= sweep.metrics.len() {
        return Err(Error::Cloud(format!(
            "metric {} selected of {}",
            sweep.selected,
            sweep.metrics.len()
        )));
    }
    let mut page = crate::view::scene(sweep.robot, sweep.chain, sweep.q, sweep.space, sweep.title)?;
    // The frames toggle shows the links' frames; joint axes belong to `multipoint view`.
    page.joints.clear();
    // The obstacles' meshes join the robot's in one table (the view's indices stay).
    let mut meshes = MeshTable::with_meshes(std::mem::take(&mut page.meshes));
    page.obstacles = obstacles(sweep.obstacles, &mut meshes)?;
    page.meshes = meshes.into_meshes();

    let (stride, shown) = shown(n);
    let mut data = Data::new(sweep.chain);
    let mut positions = vec![Vec::with_capacity(shown.len() * 3); sweep.points.len()];
    let mut extent = page.scales.extent;
    for &i in &shown {
        let poses =
            fk(sweep.chain, &mut data, &sweep.samples[i]).map_err(|source| Error::Sample {
                index: i,
                source: Box::new(source),
            })?;
        for ((_, point), out) in sweep.points.iter().zip(&mut positions) {
            let p = poses.point(point).coords;
            extent = extent.max(p.norm());
            out.extend(p.iter().copied());
        }
    }
    for o in sweep.obstacles {
        extent = extent.max(o.xyz.norm());
    }
    page.scales.extent = extent;
    let metrics = sweep
        .metrics
        .iter()
        .map(|m| {
            let (c, range, missing) = colors(m, &shown);
            CloudMetric {
                name: m.name.to_owned(),
                flag: m.flag,
                range,
                missing,
                colors: STANDARD.encode(c.concat()),
            }
        })
        .collect();
    page.cloud = Some(scene::Cloud {
        samples: n,
        shown: shown.len(),
        stride,
        tracks: sweep
            .points
            .iter()
            .zip(positions)
            .map(|((name, _), p)| CloudTrack {
                name: name.clone(),
                positions: f32s(p),
            })
            .collect(),
        metrics,
        selected: sweep.selected,
        colormap: VIRIDIS.to_vec(),
        no_value: NO_VALUE,
        robot_at: "the scenario's q".to_owned(),
    });
    Ok(page)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Up to MAX_POINTS every sample is drawn; beyond, every stride-th, so that at most
    /// MAX_POINTS are and the stride is the smallest that achieves it.
    #[test]
    fn at_most_max_points_are_shown() {
        for n in [
            0,
            1,
            5,
            MAX_POINTS,
            MAX_POINTS + 1,
            3 * MAX_POINTS + 7,
            1_000_000,
        ] {
            let (stride, s) = shown(n);
            assert!(s.len() <= MAX_POINTS, "{n}");
            assert_eq!(s.first().copied(), (n > 0).then_some(0));
            assert!(s.windows(2).all(|w| w[1] - w[0] == stride));
            assert!(
                s.last().is_none_or(|&l| l + stride >= n),
                "{n}: the tail is reached"
            );
            if stride > 1 {
                // A stride one smaller would draw too many.
                assert!(n.div_ceil(stride - 1) > MAX_POINTS, "{n}");
            } else {
                assert_eq!(s.len(), n);
            }
        }
    }

    /// A number's colour follows its place in the finite range (the lowest value gets
    /// the map's first stop, the highest its last), a flag's its yes/no, a NaN or
    /// infinite value is grey and counted missing.
    #[test]
    fn colours_follow_the_values() {
        let values = [2.0, f64::NAN, 4.0, 3.0, f64::INFINITY];
        let m = Metric {
            name: "x",
            flag: false,
            values: &values,
        };
        let (c, range, missing) = colors(&m, &[0, 1, 2, 3, 4]);
        assert_eq!(range, Some([2.0, 4.0]));
        assert_eq!(missing, 2);
        assert_eq!(c, [VIRIDIS[0], NO_VALUE, VIRIDIS[8], VIRIDIS[4], NO_VALUE]);
        let flags = [1.0, 0.0, f64::NAN];
        let f = Metric {
            name: "ok",
            flag: true,
            values: &flags,
        };
        let (c, _, missing) = colors(&f, &[0, 1, 2]);
        assert_eq!((c, missing), (vec![VIRIDIS[8], VIRIDIS[0], NO_VALUE], 1));
        let none = [f64::NAN; 2];
        let (_, range, _) = colors(
            &Metric {
                name: "none",
                flag: false,
                values: &none,
            },
            &[0, 1],
        );
        assert_eq!(range, None);
    }
}
