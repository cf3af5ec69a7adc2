//! numpy arrays in and out: any array-like of numbers in, float64 arrays out.

use motion_core::nalgebra::Matrix4;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyFloat;

use crate::error::{at, error};

/// `obj` as a readonly float64 array: float64 arrays as they are (no copy, any
/// strides), anything else through `numpy.asarray(obj, dtype=float64)`. Whatever
/// cannot become one is a `MotionError` naming `what`.
pub fn floats<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let py = obj.py();
    let array = match obj.cast::<PyArrayDyn<f64>>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let converted = py
                .import("numpy")?
                .call_method1("asarray", (obj, "float64"))
                .map_err(|e| {
                    at(
                        what,
                        format!("expected an array of numbers ({})", e.value(py)),
                    )
                })?;
            converted
                .cast_into::<PyArrayDyn<f64>>()
                .map_err(|_| at(what, "expected an array of numbers"))?
        }
    };
    array.try_readonly().map_err(|e| at(what, e))
}

/// `obj` as an array of shape `(n, tail...)`, `n` any: its values in row-major order
/// (one copy, only when the array is not C-contiguous) and `n`.
pub fn rows(obj: &Bound<'_, PyAny>, tail: &[usize], what: &str) -> PyResult<(Vec<f64>, usize)> {
    let a = floats(obj, what)?;
    let shape = a.shape();
    if shape.len() != tail.len() + 1 || shape[1..] != *tail {
        let want: Vec<String> = tail.iter().map(usize::to_string).collect();
        return Err(at(
            what,
            format!(
                "expected an array of shape (N, {}), got shape {}",
                want.join(", "),
                shape_text(shape)
            ),
        ));
    }
    let n = shape[0];
    let view = a.as_array();
    let values = match view.as_slice() {
        Some(s) => s.to_vec(),
        None => view.iter().copied().collect(),
    };
    Ok((values, n))
}

/// A 1-D array of numbers, or one number (as a single value, with `true`).
pub fn vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<f64>, bool)> {
    if obj.is_instance_of::<PyFloat>() || obj.extract::<i64>().is_ok() {
        let x: f64 = obj.extract().map_err(|e| at(what, e))?;
        return Ok((vec![x], true));
    }
    let a = floats(obj, what)?;
    if a.ndim() != 1 {
        return Err(at(
            what,
            format!(
                "expected a number or a 1-D array, got shape {}",
                shape_text(a.shape())
            ),
        ));
    }
    Ok((a.as_array().iter().copied().collect(), false))
}

/// `(1, 2)` for a shape.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// `values` (row-major) as an array of `shape`.
pub fn array<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_vec(py, values);
    Ok(flat.reshape(shape)?.into_any())
}

/// Matrices as a `(k, 4, 4)` array (row-major, translation in the last column).
pub fn matrices<'py>(py: Python<'py>, ms: &[Matrix4<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let mut values = Vec::with_capacity(16 * ms.len());
    for m in ms {
        // nalgebra stores columns: the transpose's storage is the rows
        values.extend_from_slice(m.transpose().as_slice());
    }
    array(py, values, &[ms.len(), 4, 4])
}

/// A fixed-width array: `rows` of `width` values each.
pub fn table<'py>(py: Python<'py>, values: Vec<f64>, width: usize) -> PyResult<Bound<'py, PyAny>> {
    if width == 0 || !values.len().is_multiple_of(width) {
        return Err(error(format!(
            "internal: {} values do not make rows of {width}",
            values.len()
        )));
    }
    let n = values.len() / width;
    array(py, values, &[n, width])
}
