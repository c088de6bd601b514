//! A sample's variant of the scenario file: the file's TOML with the sample's
//! configuration in `[state] q`, the object's compliance divided by the stiffness scale,
//! the obstacles moved and (optionally) another `[simulation] duration`. Loaded like any
//! scenario, it is what a `--simulate` sample runs: `multipoint simulate` of that text
//! gives the same run.

use toml::{Table, Value};

use multipoint::Scenario;

use crate::error::Result;
use crate::grid::{Sample, Space};

/// One entry of a compliance divided by the stiffness scale `s`: `C_o / s` is the
/// compliance of the object of stiffness `s K_o`. The one place both paths (the solve's
/// rebuilt model, the simulation's variant file) scale the object.
pub fn scaled_compliance(c: f64, s: f64) -> f64 {
    c / s
}

/// Divides every number of a scenario matrix (a number, a diagonal or rows) by `s`.
fn scale(value: &mut Value, s: f64) {
    match value {
        Value::Float(x) => *x = scaled_compliance(*x, s),
        Value::Integer(i) => *value = Value::Float(scaled_compliance(*i as f64, s)),
        Value::Array(items) => items.iter_mut().for_each(|v| scale(v, s)),
        _ => {}
    }
}

/// The table at `key` in `table`, made when absent.
fn section<'t>(table: &'t mut Table, key: &str) -> &'t mut Table {
    let entry = table
        .entry(key)
        .or_insert_with(|| Value::Table(Table::new()));
    if !entry.is_table() {
        *entry = Value::Table(Table::new());
    }
    entry.as_table_mut().expect("made a table above")
}

/// The variant's TOML text.
///
/// # Errors
/// [`multipoint::Error::Toml`] if `text` is not TOML (it loaded, so it is).
pub fn text(
    scenario: &Scenario,
    text: &str,
    space: &Space,
    sample: &Sample,
    duration: Option<f64>,
) -> Result<String> {
    let toml_error = |message: String| multipoint::Error::Toml {
        file: scenario.name(),
        message,
    };
    let mut table: Table = text
        .parse()
        .map_err(|e: toml::de::Error| toml_error(e.to_string()))?;
    let q = section(section(&mut table, "state"), "q");
    for (name, v) in space.joints.iter().zip(&sample.q) {
        q.insert(name.clone(), Value::Float(*v));
    }
    if sample.object_scale.to_bits() != 1.0f64.to_bits()
        && let Some(c) = table
            .get_mut("object")
            .and_then(Value::as_table_mut)
            .and_then(|o| o.get_mut("compliance"))
    {
        scale(c, sample.object_scale);
    }
    if let Some(Value::Array(obstacles)) = table.get_mut("obstacle") {
        for (o, offset) in obstacles.iter_mut().zip(&sample.offsets) {
            let Some(o) = o.as_table_mut() else { continue };
            if offset.iter().all(|d| d.to_bits() == 0.0f64.to_bits()) {
                continue;
            }
            let xyz: Vec<f64> = match o.get("xyz").and_then(Value::as_array) {
                Some(a) => a
                    .iter()
                    .map(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                    .collect::<Option<_>>()
                    .unwrap_or_else(|| vec![0.0; 3]),
                None => vec![0.0; 3],
            };
            let moved =
                (0..3).map(|k| Value::Float(xyz.get(k).copied().unwrap_or(0.0) + offset[k]));
            o.insert("xyz".into(), Value::Array(moved.collect()));
        }
    }
    if let Some(d) = duration {
        section(&mut table, "simulation").insert("duration".into(), Value::Float(d));
    }
    toml::to_string(&table).map_err(|e| toml_error(e.to_string()).into())
}

/// The variant, loaded (as if it were the scenario's own file, so relative paths resolve
/// alike).
///
/// # Errors
/// As [`Scenario::from_toml`].
pub fn scenario(
    scenario: &Scenario,
    text_of_file: &str,
    space: &Space,
    sample: &Sample,
    duration: Option<f64>,
) -> Result<Scenario> {
    let text = text(scenario, text_of_file, space, sample, duration)?;
    Ok(Scenario::from_toml(&text, &scenario.path)?)
}
