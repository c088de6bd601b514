//! Python bindings of `multipoint` (PyO3, numpy): the Python module `multipoint`.
//!
//! Each class wraps a Rust type and calls its crate; nothing of the method is implemented
//! here. [`robot`]: `Robot` (a URDF model) and `Chain` (forward kinematics, Jacobians,
//! RNEA, CRBA, ABA); [`scenario`]: `Scenario` (a scenario file: `solve`, `simulate`, `statics`);
//! [`arguments`]: the `Controller(...)` arguments read as the scenario's sections;
//! [`controller`]: `Controller` over `control::ControlModel` / `ControlData`, and the
//! `Command` of a tick; [`sweep`]: `multipoint.sweep` over crates/sweep, in-process or through
//! any `map`-like executor. [`convert`] turns numpy arrays, sequences and strings into the
//! crates' types and back; [`error`] turns Rust errors and panics into Python exceptions.
//! The package's README (`crates/python/README.md`) has the tour, the install command
//! and the speed figures.

pub mod arguments;
pub mod controller;
pub mod convert;
pub mod error;
pub mod robot;
pub mod scenario;
pub mod simulation;
pub mod sweep;

use pyo3::prelude::*;

/// The `multipoint` Python module: multi-point compliance control of manipulators
/// constrained by task objects (Tsuji, Takahashi and Ito).
#[pymodule]
#[pyo3(name = "multipoint")]
fn multipoint_python(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("Error", py.get_type::<error::Error>())?;
    m.add("InternalError", py.get_type::<error::InternalError>())?;
    m.add(
        "METHODS",
        multipoint::solver::Method::ALL
            .iter()
            .map(|m| m.name())
            .collect::<Vec<_>>(),
    )?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<robot::Chain>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_class::<controller::Controller>()?;
    m.add_class::<controller::Command>()?;
    m.add_function(wrap_pyfunction!(robot::_unpickle_robot, m)?)?;
    m.add_function(wrap_pyfunction!(robot::_unpickle_chain, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::_unpickle_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(controller::_unpickle_controller, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_chunk, m)?)?;
    m.add_function(wrap_pyfunction!(error::_panic_for_test, m)?)?;
    Ok(())
}
