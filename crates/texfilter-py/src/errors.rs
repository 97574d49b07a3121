//! The library's errors as Python exceptions, and the guard that keeps panics out of
//! Python (a panic unwinding into the interpreter would abort it).

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use texfilter::Error;

/// `texfilter::Error` as the Python exception a user expects: bad input is a
/// `ValueError`; a file that does not exist a `FileNotFoundError`; one that exists but
/// cannot be read or decoded a `ValueError`; a failed write an `OSError`. The message is the
/// library's (the CLI prints the same).
pub fn to_py(e: Error) -> PyErr {
    match &e {
        Error::InvalidInput(_) => PyValueError::new_err(e.to_string()),
        Error::File { path, .. } if !path.exists() => PyFileNotFoundError::new_err(e.to_string()),
        Error::File { .. } => PyValueError::new_err(e.to_string()),
        Error::Io { .. } => PyOSError::new_err(e.to_string()),
    }
}

/// A `ValueError` with `message`.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// Runs `f`, turning a panic into a `RuntimeError` (a bug in texfilter, never the user's
/// fault: the message says so).
pub fn guard<T>(f: impl FnOnce() -> Result<T, PyErr>) -> Result<T, PyErr> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in texfilter (please report it): {what}"
            )))
        }
    }
}

/// [`guard`] for a call that returns the library's `Result`.
pub fn guard_lib<T>(f: impl FnOnce() -> texfilter::Result<T>) -> Result<T, PyErr> {
    guard(|| f().map_err(to_py))
}
