//! [`Heatmap`]: a metric over two joint axes of the grid, each cell the mean over the
//! samples at that pair of values (the other axes and the draws).

use crate::error::{Error, Result};
use crate::grid::{Target, Values};
use crate::run::{Record, Sweep};
use crate::table::{Column, Table};

/// One metric over a grid of two joints.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// The metric's column name.
    pub metric: String,
    /// The joint along x, and its values \[rad or m\].
    pub x: (String, Vec<f64>),
    /// The joint along y, and its values \[rad or m\].
    pub y: (String, Vec<f64>),
    /// `cells[iy][ix]`: the mean of the metric over the samples there (a yes/no metric
    /// as the fraction of yes), NaN where none has a value.
    pub cells: Vec<Vec<f64>>,
}

/// The metrics a heatmap shows.
pub fn metrics(simulate: bool) -> Vec<&'static str> {
    let mut m = vec![
        "realizable",
        "compliance_error",
        "bounded",
        "stable",
        "min_eigenvalue",
    ];
    if simulate {
        m.extend(["settled", "peak_contact_force", "displacement_error"]);
    }
    m
}

/// A joint axis of a heatmap: the joint's index in the chain and its listed values [rad or m].
pub type JointAxis = (usize, Vec<f64>);

/// The two joint axes a heatmap spans: `pair` if given (joint names), else the grid's
/// first two joint axes of listed values; `None` when the grid has fewer than two.
///
/// # Errors
/// [`Error::Options`] for a named joint that is not a listed axis of the grid.
pub fn axes(sweep: &Sweep<'_>, pair: Option<(&str, &str)>) -> Result<Option<[JointAxis; 2]>> {
    let axis = |name: &str| {
        sweep
            .grid()
            .joint_axes()
            .find(|a| a.key == name)
            .map(|a| match (&a.target, &a.values) {
                (Target::Joint(j), Values::List(v)) => (*j, v.clone()),
                _ => unreachable!("joint_axes yields listed joint axes"),
            })
            .ok_or_else(|| {
                Error::Options(format!(
                    "--heatmap: '{name}' is not a joint the grid lists values of"
                ))
            })
    };
    match pair {
        Some((x, y)) => Ok(Some([axis(x)?, axis(y)?])),
        None => {
            let keys: Vec<&str> = sweep.grid().joint_axes().map(|a| a.key.as_str()).collect();
            match keys[..] {
                [x, y, ..] => Ok(Some([axis(x)?, axis(y)?])),
                _ => Ok(None),
            }
        }
    }
}

impl Heatmap {
    /// `metric` of `table` (of `records`) over the joints `x` and `y` (joint index and
    /// values).
    pub fn new(
        sweep: &Sweep<'_>,
        records: &[Record],
        table: &Table,
        metric: &str,
        x: &(usize, Vec<f64>),
        y: &(usize, Vec<f64>),
    ) -> Option<Heatmap> {
        let values: Vec<f64> = match table.column(metric)? {
            Column::Float(v) => v.clone(),
            Column::Bool(v) => v.iter().map(|b| f64::from(u8::from(*b))).collect(),
            Column::Int(v) => v.iter().map(|i| *i as f64).collect(),
            Column::Text(_) => return None,
        };
        let (nx, ny) = (x.1.len(), y.1.len());
        let mut sum = vec![vec![0.0; nx]; ny];
        let mut count = vec![vec![0usize; nx]; ny];
        let find = |values: &[f64], v: f64| values.iter().position(|a| a.to_bits() == v.to_bits());
        for (r, v) in records.iter().zip(values) {
            let (Some(ix), Some(iy)) = (find(&x.1, r.sample.q[x.0]), find(&y.1, r.sample.q[y.0]))
            else {
                continue;
            };
            if v.is_finite() {
                sum[iy][ix] += v;
                count[iy][ix] += 1;
            }
        }
        let joints = &sweep.space().joints;
        Some(Heatmap {
            metric: metric.to_owned(),
            x: (joints[x.0].clone(), x.1.clone()),
            y: (joints[y.0].clone(), y.1.clone()),
            cells: sum
                .iter()
                .zip(&count)
                .map(|(s, c)| {
                    s.iter()
                        .zip(c)
                        .map(|(s, c)| if *c == 0 { f64::NAN } else { s / *c as f64 })
                        .collect()
                })
                .collect(),
        })
    }
}
