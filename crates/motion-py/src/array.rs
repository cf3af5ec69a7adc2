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
            let numpy = py.import("numpy")?;
            let bad = |e: String| at(what, format!("expected an array of numbers ({e})"));
            let any = numpy
                .call_method1("asarray", (obj,))
                .map_err(|e| bad(e.value(py).to_string()))?;
            let kind: String = any
                .getattr("dtype")
                .and_then(|d| d.getattr("kind"))
                .and_then(|k| k.extract())
                .map_err(|e| bad(e.value(py).to_string()))?;
            if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
                let dtype = any.getattr("dtype")?.str()?.to_string();
                return Err(bad(format!("got dtype {dtype}")));
            }
            any.call_method1("astype", ("float64",))
                .map_err(|e| bad(e.value(py).to_string()))?
                .cast_into::<PyArrayDyn<f64>>()
                .map_err(|_| bad("not float64 after conversion".into()))?
        }
    };
    array.try_readonly().map_err(|e| at(what, e))
}

/// `obj` as an array of shape `(n, tail...)`, `n` any, handed to `f` as its values in
/// row-major order and `n`: borrowed from a C-contiguous float64 array, copied once
/// otherwise.
pub fn with_rows<T>(
    obj: &Bound<'_, PyAny>,
    tail: &[usize],
    what: &str,
    f: impl FnOnce(&[f64], usize) -> PyResult<T>,
) -> PyResult<T> {
    let a = floats(obj, what)?;
    let shape = a.shape();
    if shape.len() != tail.len() + 1 || shape[1..] != *tail {
        let want: Vec<String> = tail.iter().map(usize::to_string).collect();
        return Err(at(
            what,
            format!(
                "expected an array of shape (N{}), got shape {}",
                if want.is_empty() {
                    ",".to_string()
                } else {
                    want.iter().map(|w| format!(", {w}")).collect::<String>()
                },
                shape_text(shape)
            ),
        ));
    }
    let n = shape[0];
    let view = a.as_array();
    match view.as_slice() {
        Some(values) => f(values, n),
        None => f(&view.iter().copied().collect::<Vec<_>>(), n),
    }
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
