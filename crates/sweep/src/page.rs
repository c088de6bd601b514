//! The sweep's 3D page, `sweep.html` ([`multipoint::replay::cloud`]): the robot at the
//! scenario's configuration with the obstacles at their poses in the file, and every
//! targeted point (the explicit points, then the contact) where it is at each sample's
//! configuration, coloured by one of the heatmaps' metrics ([`crate::heatmap::metrics`]);
//! the page's selector switches between them.

use std::path::Path;

use multipoint::replay::{self, cloud};

use crate::error::{Error, Result};
use crate::heatmap;
use crate::run::{Record, Sweep};
use crate::table::{Column, Table};

/// The metric a page shows first unless told otherwise.
pub const DEFAULT_METRIC: &str = "compliance_error";

/// The scene of `records` (of `sweep`, tabled as `table`), titled `title`, showing
/// `metric` first (one of [`heatmap::metrics`]; default [`DEFAULT_METRIC`]).
///
/// # Errors
/// [`Error::Options`] for a metric that is not one of the page's; the scenario's
/// obstacles failing to build ([`Error::Scenario`]); [`Error::Page`] when the page
/// cannot be built (an obstacle mesh that does not read).
pub fn scene(
    sweep: &Sweep<'_>,
    records: &[Record],
    table: &Table,
    title: &str,
    metric: Option<&str>,
) -> Result<replay::Scene> {
    let names = heatmap::metrics(sweep.options().simulate);
    let wanted = metric.unwrap_or(DEFAULT_METRIC);
    let selected = names.iter().position(|m| *m == wanted).ok_or_else(|| {
        Error::Options(format!(
            "the page's metric '{wanted}' is not one of {}",
            names.join(", ")
        ))
    })?;
    let columns: Vec<(bool, Vec<f64>)> = names
        .iter()
        .map(|name| match table.column(name) {
            Some(Column::Bool(v)) => (true, v.iter().map(|b| f64::from(u8::from(*b))).collect()),
            Some(Column::Float(v)) => (false, v.clone()),
            Some(Column::Int(v)) => (false, v.iter().map(|i| *i as f64).collect()),
            Some(Column::Text(_)) | None => unreachable!("the heatmap metrics are numeric columns"),
        })
        .collect();
    // A yes/no column is false where the sample failed before it was known: such a
    // sample has no value, as in the heatmaps' NaN cells.
    let columns: Vec<(bool, Vec<f64>)> = columns
        .into_iter()
        .map(|(flag, mut v)| {
            if flag {
                for (x, r) in v.iter_mut().zip(records) {
                    if r.metrics.is_none() {
                        *x = f64::NAN;
                    }
                }
            }
            (flag, v)
        })
        .collect();
    let metrics: Vec<cloud::Metric<'_>> = names
        .iter()
        .zip(&columns)
        .map(|(name, (flag, values))| cloud::Metric {
            name,
            flag: *flag,
            values,
        })
        .collect();
    let scenario = sweep.scenario();
    let model = &scenario.model;
    let points: Vec<(String, multipoint::kinematics::LinkPoint)> = model
        .points()
        .iter()
        .chain(std::iter::once(model.contact()))
        .map(|p| (p.name.clone(), p.frame.point))
        .collect();
    let samples: Vec<Vec<f64>> = records.iter().map(|r| r.sample.q.clone()).collect();
    let obstacles = scenario.obstacle_list()?;
    cloud::scene(&cloud::Sweep {
        title,
        robot: &scenario.robot,
        chain: &scenario.chain,
        space: model.space(),
        q: &scenario.q,
        obstacles: &obstacles,
        points: &points,
        samples: &samples,
        metrics: &metrics,
        selected,
    })
    .map_err(|source| Error::Page {
        source: Box::new(source),
    })
}

/// Writes the page of [`scene`] to `path`.
///
/// # Errors
/// As [`scene`]; [`Error::Io`].
pub fn write_page(
    sweep: &Sweep<'_>,
    records: &[Record],
    table: &Table,
    title: &str,
    metric: Option<&str>,
    path: &Path,
) -> Result<()> {
    let scene = scene(sweep, records, table, title, metric)?;
    let html = replay::html(&scene).map_err(|source| Error::Page {
        source: Box::new(source),
    })?;
    std::fs::write(path, html).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })
}
