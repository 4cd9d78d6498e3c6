//! The one mapping from the crates' errors to Python exceptions, and the guard that turns a Rust
//! panic into an exception instead of unwinding across the boundary.
//!
//! The message is the command line's (`bha-server` prints `error: {err:#}`): the whole context
//! chain, outermost first. The class: `FileNotFoundError` when a file is missing, `ValueError`
//! for any other bad input, `bha.BhaError` for a run that cannot go on and for a panic (a defect).

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    bha,
    BhaError,
    PyException,
    "An error of the bha engine that is not bad input: a run that cannot go on, or an internal \
     defect (a Rust panic, caught at the boundary)."
);
create_exception!(
    bha,
    InterruptedRun,
    BhaError,
    "A run or study stopped by Ctrl-C (SIGINT) after its last checkpoint; resume it with the \
     same call and resume=True."
);

/// The message the command line prints for `err`.
pub fn message(err: &anyhow::Error) -> String {
    format!("{err:#}")
}

/// Bad input: `FileNotFoundError` if a file in the chain is missing, else `ValueError`.
pub fn input_error(err: anyhow::Error) -> PyErr {
    let missing = err.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::NotFound)
    });
    if missing {
        PyFileNotFoundError::new_err(message(&err))
    } else {
        PyValueError::new_err(message(&err))
    }
}

/// A `ValueError` with `text`.
pub fn value_error(text: impl Into<String>) -> PyErr {
    PyValueError::new_err(text.into())
}

/// Runs `f`, turning a panic inside it into `bha.BhaError` with the panic's message.
pub fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let text = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_string());
            Err(BhaError::new_err(format!(
                "internal error (a panic in the engine): {text}"
            )))
        }
    }
}

/// Panics with `message` inside [`guarded`], with the GIL released as the engine's calls do:
/// the test suite's way to show that a panic reaches Python as `bha.BhaError`.
#[pyfunction]
pub fn _panic_for_test(py: Python<'_>, message: String) -> PyResult<()> {
    py.detach(|| guarded(|| -> PyResult<()> { panic!("{message}") }))
}
