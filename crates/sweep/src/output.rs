//! The sweep's files: `samples.csv` (one line per sample, [`Table`]'s columns),
//! `summary.json` ([`Summary`]).

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::run::{Record, Sweep};
use crate::table::Table;

/// The smallest, largest and mean of a metric over the samples that have it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Range {
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
    /// Mean.
    pub mean: f64,
    /// Over how many samples.
    pub count: usize,
}

impl Range {
    /// Of the finite values of `values` (`None` when there is none).
    pub fn of(values: impl Iterator<Item = f64>) -> Option<Range> {
        let (mut min, mut max, mut sum, mut count) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0);
        for v in values.filter(|v| v.is_finite()) {
            min = min.min(v);
            max = max.max(v);
            sum += v;
            count += 1;
        }
        (count > 0).then(|| Range {
            min,
            max,
            mean: sum / count as f64,
            count,
        })
    }
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// The scenario file.
    pub scenario: String,
    /// The method.
    pub method: String,
    /// The grid spec, as given.
    pub grid: String,
    /// Whether each sample was simulated.
    pub simulate: bool,
    /// Number of samples.
    pub samples: usize,
    /// Samples whose solve or simulation failed with an error.
    pub errors: usize,
    /// Samples realizable in the method's model.
    pub realizable: usize,
    /// Samples where every point is restrained.
    pub bounded: usize,
    /// Samples where `sym(K_theta)` is positive semidefinite.
    pub stable: usize,
    /// With `simulate`: the samples whose run settled.
    pub settled: Option<usize>,
    /// `||C_true - C*||_F / ||C*||_F` over the bounded samples.
    pub compliance_error: Option<Range>,
    /// The smallest eigenvalue of `sym(K_theta)` \[N m/rad\].
    pub min_eigenvalue: Option<Range>,
    /// With `simulate`: the peak contact force \[N\].
    pub peak_contact_force: Option<Range>,
    /// With `simulate`: `||x(T) - C* f|| / ||C* f||`.
    pub displacement_error: Option<Range>,
    /// The failure reasons and how many samples gave each (an error's message counts
    /// by its text up to the first `:` after the file name).
    pub failures: Vec<(String, usize)>,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the samples \[s\].
    pub seconds: f64,
    /// The columns of `samples.csv`.
    pub columns: Vec<String>,
}

impl Summary {
    /// The summary of `records` from `sweep`, run on `threads` in `seconds`.
    pub fn new(sweep: &Sweep<'_>, records: &[Record], threads: usize, seconds: f64) -> Summary {
        let count = |f: &dyn Fn(&Record) -> bool| records.iter().filter(|r| f(r)).count();
        let metric = |f: &dyn Fn(&crate::Metrics) -> Option<f64>| {
            Range::of(
                records
                    .iter()
                    .filter_map(|r| r.metrics.as_ref().and_then(f)),
            )
        };
        let sim = |f: &dyn Fn(&crate::Simulated) -> Option<f64>| {
            Range::of(
                records
                    .iter()
                    .filter_map(|r| r.simulation.as_ref().and_then(f)),
            )
        };
        let simulate = sweep.options().simulate;
        let mut failures: Vec<(String, usize)> = Vec::new();
        for r in records {
            if let Some(f) = &r.failure {
                // "not realizable: rank 6 of 7 target rows" counts apart from rank 5's.
                match failures.iter_mut().find(|(k, _)| k == f) {
                    Some((_, n)) => *n += 1,
                    None => failures.push((f.clone(), 1)),
                }
            }
        }
        failures.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        Summary {
            scenario: sweep.scenario().name(),
            method: sweep.method().to_owned(),
            grid: sweep.grid().spec.trim().to_owned(),
            simulate,
            samples: records.len(),
            errors: count(&|r| r.metrics.is_none() || (simulate && r.simulation.is_none())),
            realizable: count(&|r| r.metrics.as_ref().is_some_and(|m| m.realizable)),
            bounded: count(&|r| r.metrics.as_ref().is_some_and(|m| m.bounded)),
            stable: count(&|r| r.metrics.as_ref().is_some_and(|m| m.stable)),
            settled: simulate.then(|| count(&|r| r.simulation.as_ref().is_some_and(|s| s.settled))),
            compliance_error: metric(&|m| m.compliance_error),
            min_eigenvalue: metric(&|m| Some(m.min_eigenvalue)),
            peak_contact_force: sim(&|s| s.peak_contact_force),
            displacement_error: sim(&|s| s.displacement_error),
            failures,
            threads,
            seconds,
            columns: Table::new(sweep, &[]).names,
        }
    }
}

/// Writes `table` as CSV (a header line of column names).
///
/// # Errors
/// [`Error::Io`].
pub fn write_csv(table: &Table, path: &Path) -> Result<()> {
    let mut text = table.names.join(",");
    text.push('\n');
    for row in 0..table.rows() {
        for c in 0..table.columns.len() {
            if c > 0 {
                text.push(',');
            }
            let _ = write!(text, "{}", table.csv_cell(c, row));
        }
        text.push('\n');
    }
    std::fs::write(path, text).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })
}

/// Writes `summary` as pretty JSON.
///
/// # Errors
/// [`Error::Io`].
pub fn write_summary(summary: &Summary, path: &Path) -> Result<()> {
    let text = serde_json::to_string_pretty(summary).map_err(|e| Error::Output {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    std::fs::write(path, text + "\n").map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })
}
