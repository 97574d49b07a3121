//! numpy in and out: inputs of any array-like (lists, float64 arrays, views) are converted
//! once to contiguous float32 and checked for shape and finiteness, with errors that name
//! the argument; outputs are new numpy arrays that own their data.

use glam::Vec2;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::value_error;

/// `obj` as a contiguous float32 numpy array (numpy's own conversion: lists, other dtypes).
pub fn f32_array<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    let np = py.import("numpy")?;
    let converted = np
        .call_method1("ascontiguousarray", (obj, "float32"))
        .map_err(|e| value_error(format!("{name}: cannot be read as float32 numbers ({e})")))?;
    converted
        .cast_into::<PyArrayDyn<f32>>()
        .map_err(|_| value_error(format!("{name}: not a numeric array")))
}

/// Copies the array's values out (it is contiguous: [`f32_array`] made it so).
pub fn values(a: &Bound<'_, PyArrayDyn<f32>>) -> PyResult<Vec<f32>> {
    Ok(a.readonly()
        .as_slice()
        .map_err(|e| value_error(format!("array is not contiguous: {e}")))?
        .to_vec())
}

/// An (N, 2) array of finite numbers as N points; `name` is the argument's name.
pub fn points(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Vec2>> {
    let a = f32_array(py, obj, name)?;
    let shape = a.shape().to_vec();
    if shape.len() != 2 || shape[1] != 2 {
        return Err(value_error(format!(
            "{name} must have shape (N, 2), got {}",
            shape_text(&shape)
        )));
    }
    // Read in place (one copy, into the points), not through `values`.
    let ro = a.readonly();
    let v = ro
        .as_slice()
        .map_err(|e| value_error(format!("{name}: array is not contiguous: {e}")))?;
    check_finite(v, name, 2)?;
    Ok(v.chunks_exact(2).map(|p| Vec2::new(p[0], p[1])).collect())
}

/// An (N,) array of finite numbers; `name` is the argument's name.
pub fn scalars(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f32>> {
    let a = f32_array(py, obj, name)?;
    let shape = a.shape().to_vec();
    if shape.len() != 1 {
        return Err(value_error(format!(
            "{name} must have shape (N,), got {}",
            shape_text(&shape)
        )));
    }
    let v = values(&a)?;
    check_finite(&v, name, 1)?;
    Ok(v)
}

/// Every value finite, or an error naming the first bad row.
fn check_finite(v: &[f32], name: &str, per_row: usize) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(value_error(format!(
            "{name}: row {} holds {} (every value must be finite)",
            i / per_row,
            v[i]
        ))),
    }
}

/// A shape as numpy prints it: `(3, 2)`, `(5,)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A new numpy array of `shape` holding `data` (row-major).
pub fn new_array<'py, T: numpy::Element>(
    py: Python<'py>,
    data: Vec<T>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    PyArray1::from_vec(py, data).reshape(shape.to_vec())
}
