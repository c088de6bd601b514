//! `Simulation`: what `Scenario.simulate` returns. A read-only mapping of the run's arrays
//! (the keys of the dict it used to be), and the run's 3D page: `replay_html(path)`, shown
//! inline in Jupyter (`_repr_html_`).

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::exceptions::PyKeyError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::{guard, to_py};

/// A simulated run: `run["time"]`, `run["q"]`, ... as before (`keys()`, `items()`,
/// `get()`, `in`, `len`, iteration), and `run.replay_html(path)` writing the same page
/// as `multipoint simulate` (`replay.html`: the run in 3D, one file that opens offline).
/// In Jupyter the run displays as that page, inline.
#[pyclass(frozen, mapping, module = "multipoint")]
#[derive(Debug)]
pub struct Simulation {
    pub(crate) scenario: Arc<multipoint::Scenario>,
    pub(crate) outcome: multipoint::Outcome,
    pub(crate) values: Py<PyDict>,
}

impl Simulation {
    /// The page's HTML.
    fn html(&self, py: Python<'_>) -> PyResult<String> {
        let title = format!("{} ({})", self.scenario.title(), self.outcome.method.name());
        py.detach(|| self.scenario.replay_html(&self.outcome, &title))
            .map_err(to_py)
    }
}

#[pymethods]
impl Simulation {
    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        self.values
            .bind(py)
            .get_item(key)?
            .ok_or_else(|| PyKeyError::new_err(key.to_owned()))
    }

    fn __contains__(&self, py: Python<'_>, key: &str) -> PyResult<bool> {
        self.values.bind(py).contains(key)
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.values.bind(py).len()
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self
            .values
            .bind(py)
            .keys()
            .into_any()
            .try_iter()?
            .into_any())
    }

    /// The keys, as a dict's.
    fn keys<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyList> {
        self.values.bind(py).keys()
    }

    /// The values, as a dict's.
    fn values<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyList> {
        self.values.bind(py).values()
    }

    /// The (key, value) pairs, as a dict's.
    fn items<'py>(&self, py: Python<'py>) -> Bound<'py, pyo3::types::PyList> {
        self.values.bind(py).items()
    }

    /// `run[key]`, or `default` when there is no such key.
    #[pyo3(signature = (key, default = None))]
    fn get<'py>(
        &self,
        py: Python<'py>,
        key: &str,
        default: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        Ok(match self.values.bind(py).get_item(key)? {
            Some(v) => v,
            None => default.unwrap_or_else(|| py.None().into_bound(py)),
        })
    }

    /// A plain dict of the run's values (a copy).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.values.bind(py).copy()
    }

    /// Writes the run's 3D page (what `multipoint simulate --out DIR` writes as
    /// `replay.html`) to `path` and returns the path. Releases the GIL while it builds.
    fn replay_html(&self, py: Python<'_>, path: PathBuf) -> PyResult<PathBuf> {
        guard(|| {
            let html = self.html(py)?;
            std::fs::write(&path, html).map_err(|source| {
                to_py(multipoint::Error::Io {
                    path: path.clone(),
                    source,
                })
            })?;
            Ok(path)
        })
    }

    /// Jupyter's inline display: the page in an `<iframe srcdoc>` (its scripts run in the
    /// frame, apart from the notebook's).
    fn _repr_html_(&self, py: Python<'_>) -> PyResult<String> {
        guard(|| {
            let html = self.html(py)?;
            let escaped = html.replace('&', "&amp;").replace('"', "&quot;");
            Ok(format!(
                "<iframe srcdoc=\"{escaped}\" style=\"width: 100%; height: 640px; border: 0\" \
                 sandbox=\"allow-scripts\" title=\"replay\"></iframe>"
            ))
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "<multipoint.Simulation of {} ({}), {} samples>",
            self.scenario.name(),
            self.outcome.method.name(),
            self.outcome.trace.len()
        )
    }
}
