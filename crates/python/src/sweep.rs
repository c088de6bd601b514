//! `multipoint.sweep`: a scenario at every sample of a grid (crates/sweep), in-process on
//! rayon with the GIL released, or in chunks through any `map`-like executor
//! (`concurrent.futures`, Ray's `ray.util.multiprocessing.Pool`, a Dask client's `map`):
//! each chunk ships the pickled scenario and the grid's text, runs `_sweep_chunk` where
//! the executor puts it, and comes back as columns. A chunk that fails is retried, one
//! at a time; one that still fails comes back as its samples with the failure
//! `chunk ... lost: ...`, never as a hole.

use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};

use ::sweep::{Column, Grid, Options, Record, Space, Sweep, Table};

use crate::convert::method_in;
use crate::error::{guard, to_py};
use crate::scenario::Scenario;

/// The grid spec: a string as `multipoint sweep --grid` takes it, or a dict
/// `{key: values}` whose values are a string (`"lo:hi:n"`, `"lo~hi"`) or a sequence of
/// numbers (written in their round-trip form, so the samples are exactly those numbers).
fn spec(grid: &Bound<'_, PyAny>) -> PyResult<String> {
    if grid.is_instance_of::<PyString>() {
        return grid.extract::<String>();
    }
    let Ok(d) = grid.cast::<PyDict>() else {
        return Err(PyTypeError::new_err(
            "grid must be a spec string or a dict {key: values}",
        ));
    };
    let mut items = Vec::new();
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        let values = if v.is_instance_of::<PyString>() {
            v.extract::<String>()?
        } else if let Ok(n) = v.extract::<i64>() {
            n.to_string()
        } else {
            let values: Vec<f64> = v.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "grid['{key}'] must be a string or a sequence of numbers"
                ))
            })?;
            values
                .iter()
                .map(|x| ::sweep::table::number(*x))
                .collect::<Vec<_>>()
                .join(",")
        };
        items.push(format!("{key}={values}"));
    }
    Ok(items.join("\n"))
}

/// The sweep of `scenario` over the grid `spec`.
fn build<'s>(
    scenario: &'s Scenario,
    spec: &str,
    method: Option<&str>,
    simulate: bool,
    duration: Option<f64>,
    threads: Option<usize>,
) -> PyResult<Sweep<'s>> {
    let inner = &scenario.inner;
    let grid = Grid::parse(spec, &Space::of(inner)).map_err(to_py)?;
    let options = Options {
        method: method_in(method)?,
        simulate,
        duration,
        threads,
    };
    Sweep::new(inner, scenario.toml_text(), grid, options).map_err(to_py)
}

/// A table's columns as numpy arrays (int64, float64, bool, str), in a dict by name.
fn columns<'py>(py: Python<'py>, table: &Table) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let np = py.import("numpy")?;
    for (name, column) in table.names.iter().zip(&table.columns) {
        let array: Bound<'py, PyAny> = match column {
            Column::Int(v) => PyArray1::from_slice(py, v).into_any(),
            Column::Float(v) => PyArray1::from_slice(py, v).into_any(),
            Column::Bool(v) => PyArray1::from_slice(py, v).into_any(),
            Column::Text(v) => np.call_method1("array", (PyList::new(py, v)?, "U"))?,
        };
        out.set_item(name, array)?;
    }
    Ok(out)
}

/// One chunk on a worker: `(scenario, spec, method, simulate, duration, threads, start,
/// end)` in, `(start, end, columns)` out.
#[pyfunction]
pub fn _sweep_chunk<'py>(
    py: Python<'py>,
    task: &Bound<'py, PyTuple>,
) -> PyResult<Bound<'py, PyTuple>> {
    guard(|| {
        type Task = (
            Py<Scenario>,
            String,
            Option<String>,
            bool,
            Option<f64>,
            Option<usize>,
            usize,
            usize,
        );
        let (scenario, spec, method, simulate, duration, threads, start, end): Task =
            task.extract()?;
        let scenario = scenario.get();
        let sweep = build(
            scenario,
            &spec,
            method.as_deref(),
            simulate,
            duration,
            threads,
        )?;
        if start > end || end > sweep.len() {
            return Err(crate::error::Error::new_err(format!(
                "chunk {start}..{end} is outside the sweep's {} samples",
                sweep.len()
            )));
        }
        let records = py.detach(|| sweep.run_range(start..end, &|_| {}));
        let cols = columns(py, &Table::new(&sweep, &records))?;
        (start, end, cols).into_pyobject(py)
    })
}

/// What an executor's `map` gave for one chunk: a result, or a future of one (Dask's
/// `client.map`) resolved here.
fn resolve<'py>(item: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if item.hasattr("result")? && !item.is_instance_of::<PyTuple>() {
        item.call_method0("result")
    } else {
        Ok(item)
    }
}

/// A chunk's columns if `item` is the chunk `range` (its index column `start..end`).
fn check<'py>(
    item: &Bound<'py, PyAny>,
    range: (usize, usize),
) -> Result<Bound<'py, PyDict>, String> {
    let (start, end, cols): (usize, usize, Bound<'py, PyDict>) = item
        .extract()
        .map_err(|e| format!("the executor returned {item}: {e}"))?;
    if (start, end) != range {
        return Err(format!(
            "the executor returned chunk {start}..{end} for {}..{}",
            range.0, range.1
        ));
    }
    let index: Vec<i64> = cols
        .get_item("index")
        .ok()
        .flatten()
        .and_then(|i| i.extract().ok())
        .ok_or("the chunk has no index column")?;
    if index.len() != end - start || index.iter().zip(start..end).any(|(a, b)| *a != b as i64) {
        return Err(format!(
            "chunk {start}..{end} came back with {} samples",
            index.len()
        ));
    }
    Ok(cols)
}

/// `numpy.rec.fromarrays` of the concatenated chunks, or a `pandas.DataFrame` of them.
fn assemble<'py>(
    py: Python<'py>,
    names: &[String],
    chunks: &[Bound<'py, PyDict>],
    frame: Option<bool>,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let mut arrays = Vec::with_capacity(names.len());
    for name in names {
        let parts = chunks
            .iter()
            .map(|c| {
                c.get_item(name)?.ok_or_else(|| {
                    crate::error::Error::new_err(format!("a chunk has no column '{name}'"))
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        arrays.push(np.call_method1("concatenate", (PyList::new(py, parts)?,))?);
    }
    let pandas = match frame {
        Some(false) => None,
        Some(true) => Some(py.import("pandas")?),
        None => py.import("pandas").ok(),
    };
    if let Some(pd) = pandas {
        let d = PyDict::new(py);
        for (n, a) in names.iter().zip(&arrays) {
            d.set_item(n, a)?;
        }
        return pd.call_method1("DataFrame", (d,));
    }
    let kwargs = PyDict::new(py);
    kwargs.set_item("names", PyList::new(py, names)?)?;
    np.getattr("rec")?
        .call_method("fromarrays", (PyList::new(py, arrays)?,), Some(&kwargs))
}

/// Runs `scenario` at every sample of `grid` and returns one row per sample: `index`,
/// each joint of the chain, `object_scale`, `force_scale`, the obstacle offsets the grid
/// varies (`obstacle.NAME.x`), `realizable`, `rank`, `compliance_error`, `bounded`,
/// `stable`, `min_eigenvalue` (of `sym(K_theta)`, N m/rad), `chosen_points`, `failure`,
/// and with `simulate` `settled`, `peak_contact_force`, `displacement_error` (the
/// columns of `multipoint sweep`'s samples.csv; NaN where there is no value).
///
/// `grid` is a spec string (as `--grid` takes it) or a dict `{key: values}`. Without
/// `map` it runs in this process on `threads` threads (default: one per core) with the
/// GIL released. With `map` (any `map(fn, iterable)`: `Executor.map`, Ray's
/// `Pool.map`, a Dask client's `map`, whose futures are resolved) the samples go out in
/// chunks of `chunk_size` samples (default: a sixteenth of them), each as the pickled
/// scenario and the grid's text, run by `multipoint._sweep_chunk` on one thread per task
/// (`threads` sets it); a chunk whose task fails or comes back wrong is
/// sent again alone up to `retries` times, then reported: its rows carry the failure
/// `chunk a..b lost: ...`. Rows are in index order either way, and equal bit for bit:
/// a sample depends on its index alone.
///
/// Returns a `pandas.DataFrame` when pandas imports (or `frame=True`), else a numpy
/// record array (`frame=False`).
#[pyfunction]
#[pyo3(signature = (scenario, grid, method = None, simulate = false, duration = None, threads = None, map = None, chunk_size = None, retries = 2, frame = None))]
#[allow(
    clippy::too_many_arguments,
    reason = "the keyword arguments of one Python function"
)]
pub fn sweep<'py>(
    py: Python<'py>,
    scenario: Bound<'py, Scenario>,
    grid: &Bound<'py, PyAny>,
    method: Option<&str>,
    simulate: bool,
    duration: Option<f64>,
    threads: Option<usize>,
    map: Option<Bound<'py, PyAny>>,
    chunk_size: Option<usize>,
    retries: usize,
    frame: Option<bool>,
) -> PyResult<Bound<'py, PyAny>> {
    guard(|| {
        let spec = spec(grid)?;
        let s = scenario.get();
        let sweep = build(s, &spec, method, simulate, duration, threads)?;
        let names = Table::new(&sweep, &[]).names;
        let Some(map) = map else {
            let records: Vec<Record> = py.detach(|| sweep.run(&|_| {}));
            let cols = columns(py, &Table::new(&sweep, &records))?;
            return assemble(py, &names, &[cols], frame);
        };
        let n = sweep.len();
        if chunk_size == Some(0) {
            return Err(crate::error::Error::new_err(
                "chunk_size must be at least 1",
            ));
        }
        // Default: 16 chunks, so a lost one costs a sixteenth and 2-16 workers stay busy.
        let size = chunk_size.unwrap_or_else(|| n.div_ceil(16)).max(1);
        let ranges: Vec<(usize, usize)> = (0..n)
            .step_by(size)
            .map(|a| (a, (a + size).min(n)))
            .collect();
        let task = |(a, b): (usize, usize)| -> PyResult<Bound<'py, PyTuple>> {
            (
                scenario.clone(),
                spec.clone(),
                method,
                simulate,
                duration,
                Some(threads.unwrap_or(1)),
                a,
                b,
            )
                .into_pyobject(py)
        };
        let chunk_fn = py.import("multipoint")?.getattr("_sweep_chunk")?;
        let mut results: Vec<Option<Bound<'py, PyDict>>> = vec![None; ranges.len()];
        let mut why: Vec<String> = vec![String::new(); ranges.len()];
        // Everything in one map first.
        let tasks = ranges
            .iter()
            .map(|r| task(*r))
            .collect::<PyResult<Vec<_>>>()?;
        match map.call1((&chunk_fn, PyList::new(py, tasks)?)) {
            Err(e) => why.fill(message_of(py, &e)),
            Ok(out) => match out.try_iter() {
                Err(e) => why.fill(message_of(py, &e)),
                Ok(iter) => {
                    for (k, item) in iter.enumerate() {
                        if k >= ranges.len() {
                            break;
                        }
                        match item.and_then(resolve) {
                            Err(e) => {
                                // An iterator that raised gives nothing after it.
                                why[k..].fill(message_of(py, &e));
                                break;
                            }
                            Ok(item) => {
                                // Placed by the chunk it says it is, not by its position:
                                // an executor that drops one result shifts the rest.
                                let at = item
                                    .extract::<(usize, usize, Bound<'py, PyAny>)>()
                                    .ok()
                                    .and_then(|(a, b, _)| ranges.iter().position(|r| *r == (a, b)))
                                    .unwrap_or(k);
                                match check(&item, ranges[at]) {
                                    Ok(cols) => results[at] = Some(cols),
                                    Err(m) => why[at] = m,
                                }
                            }
                        }
                    }
                }
            },
        }
        // Then each missing chunk alone, up to `retries` times.
        for k in 0..ranges.len() {
            for _ in 0..retries {
                if results[k].is_some() {
                    break;
                }
                if why[k].is_empty() {
                    why[k] = "the executor returned fewer results than chunks".into();
                }
                let once = PyList::new(py, [task(ranges[k])?])?;
                let item = map
                    .call1((&chunk_fn, once))
                    .and_then(|out| {
                        out.try_iter()?.next().unwrap_or_else(|| {
                            Err(crate::error::Error::new_err(
                                "the executor returned nothing",
                            ))
                        })
                    })
                    .and_then(resolve);
                match item {
                    Err(e) => why[k] = message_of(py, &e),
                    Ok(item) => match check(&item, ranges[k]) {
                        Ok(cols) => results[k] = Some(cols),
                        Err(m) => why[k] = m,
                    },
                }
            }
        }
        let mut chunks = Vec::with_capacity(ranges.len());
        let warnings = py.import("warnings")?;
        for (k, r) in results.into_iter().enumerate() {
            match r {
                Some(cols) => chunks.push(cols),
                None => {
                    let (a, b) = ranges[k];
                    let failure = format!("chunk {a}..{b} lost: {}", why[k]);
                    warnings.call_method1(
                        "warn",
                        (format!(
                            "multipoint.sweep: {failure} (after {retries} retries)"
                        ),),
                    )?;
                    let lost = sweep.lost(a..b, &failure);
                    chunks.push(columns(py, &Table::new(&sweep, &lost))?);
                }
            }
        }
        assemble(py, &names, &chunks, frame)
    })
}

/// A Python exception's type and message, on one line.
fn message_of(py: Python<'_>, e: &PyErr) -> String {
    let kind = e
        .get_type(py)
        .name()
        .map_or_else(|_| "Exception".into(), |n| n.to_string());
    let text = e.value(py).to_string();
    let first = text.lines().next().unwrap_or("").trim();
    format!("{kind}: {first}")
}
