//! [`Table`]: a sweep's records as named, typed columns, the one layout every output
//! shares (CSV, Parquet, Python's record array).

use crate::grid::Target;
use crate::run::{Record, Sweep};

/// A column's values.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Whole numbers.
    Int(Vec<i64>),
    /// Numbers; NaN where there is none (an unbounded sample's compliance error, a
    /// failed sample's metrics).
    Float(Vec<f64>),
    /// Yes/no (false where the sample failed before it was known).
    Bool(Vec<bool>),
    /// Text (empty where there is none).
    Text(Vec<String>),
}

/// Named columns, one row per record.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names: `index`, the chain's joints, `object_scale`, `force_scale`, an
    /// `obstacle.NAME.x|y|z` per obstacle axis of the grid, then `realizable`, `rank`,
    /// `compliance_error`, `bounded`, `stable`, `min_eigenvalue`, `chosen_points`,
    /// `failure`, and with `--simulate` `settled`, `peak_contact_force`,
    /// `displacement_error`.
    pub names: Vec<String>,
    /// The columns, in the same order.
    pub columns: Vec<Column>,
}

/// The metric columns, after the sample's.
pub const METRICS: [&str; 8] = [
    "realizable",
    "rank",
    "compliance_error",
    "bounded",
    "stable",
    "min_eigenvalue",
    "chosen_points",
    "failure",
];

/// The simulation's columns, last.
pub const SIMULATION: [&str; 3] = ["settled", "peak_contact_force", "displacement_error"];

/// `obstacle:link:distance` of each chosen point, `;`-separated.
fn chosen(r: &Record) -> String {
    r.metrics.as_ref().map_or_else(String::new, |m| {
        m.chosen
            .iter()
            .map(|c| format!("{}:{}:{}", c.obstacle, c.link, number(c.distance)))
            .collect::<Vec<_>>()
            .join(";")
    })
}

impl Table {
    /// The table of `records` from `sweep`.
    pub fn new(sweep: &Sweep<'_>, records: &[Record]) -> Table {
        let space = sweep.space();
        let mut names = vec!["index".to_owned()];
        let mut columns = vec![Column::Int(
            records.iter().map(|r| r.sample.index as i64).collect(),
        )];
        let mut float = |name: String, f: &dyn Fn(&Record) -> f64| {
            names.push(name);
            columns.push(Column::Float(records.iter().map(f).collect()));
        };
        for (j, joint) in space.joints.iter().enumerate() {
            float(joint.clone(), &|r| r.sample.q[j]);
        }
        float("object_scale".into(), &|r| r.sample.object_scale);
        float("force_scale".into(), &|r| r.sample.force_scale);
        let mut offsets: Vec<(usize, usize)> = Vec::new();
        for a in &sweep.grid().axes {
            if let Target::Obstacle(o, k) = a.target
                && !offsets.contains(&(o, k))
            {
                offsets.push((o, k));
            }
        }
        for (o, k) in offsets {
            float(
                format!("obstacle.{}.{}", space.obstacles[o], ["x", "y", "z"][k]),
                &|r| r.sample.offsets[o][k],
            );
        }
        let metric = |f: &dyn Fn(&crate::Metrics) -> f64| {
            records
                .iter()
                .map(|r| r.metrics.as_ref().map_or(f64::NAN, f))
                .collect()
        };
        let flag = |f: &dyn Fn(&crate::Metrics) -> bool| {
            records
                .iter()
                .map(|r| r.metrics.as_ref().is_some_and(f))
                .collect()
        };
        let mut push = |name: &str, column: Column| {
            names.push(name.to_owned());
            columns.push(column);
        };
        push("realizable", Column::Bool(flag(&|m| m.realizable)));
        push(
            "rank",
            Column::Int(
                records
                    .iter()
                    .map(|r| r.metrics.as_ref().map_or(-1, |m| m.rank as i64))
                    .collect(),
            ),
        );
        push(
            "compliance_error",
            Column::Float(metric(&|m| m.compliance_error.unwrap_or(f64::NAN))),
        );
        push("bounded", Column::Bool(flag(&|m| m.bounded)));
        push("stable", Column::Bool(flag(&|m| m.stable)));
        push(
            "min_eigenvalue",
            Column::Float(metric(&|m| m.min_eigenvalue)),
        );
        push(
            "chosen_points",
            Column::Text(records.iter().map(chosen).collect()),
        );
        push(
            "failure",
            Column::Text(
                records
                    .iter()
                    .map(|r| r.failure.clone().unwrap_or_default())
                    .collect(),
            ),
        );
        if sweep.options().simulate {
            push(
                "settled",
                Column::Bool(
                    records
                        .iter()
                        .map(|r| r.simulation.as_ref().is_some_and(|s| s.settled))
                        .collect(),
                ),
            );
            let sim = |f: &dyn Fn(&crate::Simulated) -> Option<f64>| {
                Column::Float(
                    records
                        .iter()
                        .map(|r| r.simulation.as_ref().and_then(f).unwrap_or(f64::NAN))
                        .collect(),
                )
            };
            push("peak_contact_force", sim(&|s| s.peak_contact_force));
            push("displacement_error", sim(&|s| s.displacement_error));
        }
        Table { names, columns }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        match self.columns.first() {
            Some(Column::Int(v)) => v.len(),
            Some(Column::Float(v)) => v.len(),
            Some(Column::Bool(v)) => v.len(),
            Some(Column::Text(v)) => v.len(),
            None => 0,
        }
    }

    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| &self.columns[i])
    }

    /// Cell `row` of column `c` as CSV text: numbers in Rust's shortest round-trip form
    /// (they read back to the same bits), NaN as an empty cell, text quoted when it holds
    /// a comma, a quote or a line break (RFC 4180).
    pub fn csv_cell(&self, c: usize, row: usize) -> String {
        match &self.columns[c] {
            Column::Int(v) => v[row].to_string(),
            Column::Float(v) if v[row].is_nan() => String::new(),
            Column::Float(v) => number(v[row]),
            Column::Bool(v) => v[row].to_string(),
            Column::Text(v) => quote(&v[row]),
        }
    }
}

/// A number in Rust's shortest round-trip form, in scientific notation when small or
/// large (`8.934371630783128e-16`, not 31 digits of zeros).
pub fn number(x: f64) -> String {
    if x != 0.0 && !(1e-4..1e15).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

/// RFC 4180 quoting.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_read_back_to_the_same_bits() {
        for x in [
            0.0,
            1.0,
            -0.215,
            8.934371630783128e-16,
            1e300,
            -7.3e-14,
            0.6000000000000001,
        ] {
            let text = super::number(x);
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{text}"
            );
        }
        assert_eq!(super::number(1e-20), "1e-20");
    }

    #[test]
    fn quoting_follows_rfc_4180() {
        assert_eq!(super::quote("plain;text"), "plain;text");
        assert_eq!(super::quote("a, b"), "\"a, b\"");
        assert_eq!(super::quote("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
