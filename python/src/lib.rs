//! The Python binding of lieplan: a thin layer over the library. numpy arrays in and out
//! (float64, C order: the Python package `lieplan` converts its inputs before calling here),
//! the heavy loops run with the GIL released (and on rayon's threads for large batches), and
//! every refusal or panic of the library becomes `lieplan.Error`, never an abort.
//!
//! The public API, its docstrings and its type stub live in `python/lieplan/`; this module
//! is `lieplan._native`.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

mod columns;
mod planning;
mod rotations;
mod streaming;

// named lieplan.Error (the package re-exports it): tracebacks say `lieplan.Error: ...`
create_exception!(
    lieplan,
    Error,
    PyValueError,
    "A refusal of lieplan: the CLI's one-line message (a ValueError)."
);

/// The error of a call: the message `lieplan.Error` carries.
pub(crate) type Refusal = String;

/// Runs `work` with the GIL released and turns its refusal, or a panic inside it, into
/// `lieplan.Error`. A panic is a bug of lieplan; it is reported, never an abort.
pub(crate) fn detached<T: Send>(
    py: Python<'_>,
    work: impl FnOnce() -> Result<T, Refusal> + Send,
) -> PyResult<T> {
    match py.detach(|| catch_unwind(AssertUnwindSafe(work))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(message)) => Err(Error::new_err(message)),
        Err(payload) => Err(Error::new_err(panic_message(payload.as_ref()))),
    }
}

/// The message of a caught panic.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string());
    format!("internal error in lieplan (please report it): {what}")
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    rotations::register(m)?;
    planning::register(m)?;
    streaming::register(m)?;
    Ok(())
}
