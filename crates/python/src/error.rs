//! Rust errors and panics as Python exceptions.
//!
//! Every error a crate returns becomes `multipoint.Error` whose message is the error's
//! text, followed by the causes it does not already quote (the CLI prints the same chain):
//! the file, line, element or field the crate names. A panic (a broken internal
//! invariant: a bug) becomes `multipoint.InternalError`, a subclass of `multipoint.Error`
//! and so of `Exception`. PyO3 alone would raise `pyo3_runtime.PanicException`, which
//! derives from `BaseException` like `SystemExit`: `except Exception` misses it, and a
//! `multiprocessing` pool worker dies on it instead of returning the error.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    multipoint,
    Error,
    PyException,
    "An error from multipoint's Rust crates; the message names the file, line, element or field at fault."
);

create_exception!(
    multipoint,
    InternalError,
    Error,
    "A panic inside multipoint (a broken internal invariant, a bug): the message is the panic's. The object that raised it may hold half-updated scratch: build a new one."
);

/// The error's text and every cause whose text it does not already contain (the
/// facade's one rule).
pub use multipoint::error::message;

/// `multipoint.Error` carrying [`message`] of `e`.
pub fn to_py(e: impl std::error::Error + 'static) -> PyErr {
    Error::new_err(message(&e))
}

/// Runs `f`, turning a panic into `multipoint.InternalError` with the panic's message.
/// Every method that calls into the crates runs inside it.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_owned());
            Err(InternalError::new_err(format!(
                "internal error in multipoint (a bug, please report it): {what}"
            )))
        }
    }
}

/// Panics inside [`guard`]: for the tests, which check that a panic reaches Python as
/// `multipoint.InternalError` and the interpreter goes on.
#[pyfunction]
pub fn _panic_for_test() -> PyResult<()> {
    guard(|| panic!("a panic raised on purpose by multipoint._panic_for_test"))
}
