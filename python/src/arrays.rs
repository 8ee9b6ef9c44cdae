//! numpy arrays in and out: the checked reading of vertex and face arrays (any strides, C or
//! Fortran order, float32/float64 vertices, any integer dtype for faces), and `(n, k)` arrays
//! made from slices of fixed-size rows.

use glam::Vec3;
use numpy::ndarray::ArrayView2;
use numpy::{Element, PyArray2, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// `obj` as a numpy array: an ndarray as it is, anything else through `numpy.asarray`.
fn as_ndarray<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyUntypedArray>> {
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        return Ok(a.clone());
    }
    let np = obj.py().import("numpy")?;
    let a = np.call_method1("asarray", (obj,))?;
    Ok(a.cast_into::<PyUntypedArray>()?)
}

/// Checks that `a` is an `(n, 3)` array with `n > 0`; `what` names it in the error.
fn check_shape(a: &Bound<'_, PyUntypedArray>, what: &str) -> PyResult<usize> {
    let shape = a.shape();
    if shape.len() != 2 || shape[1] != 3 {
        let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
        let shown = if dims.len() == 1 {
            format!("({},)", dims[0])
        } else {
            format!("({})", dims.join(", "))
        };
        return Err(PyValueError::new_err(format!(
            "{what} must have shape (n, 3), got shape {shown}"
        )));
    }
    if shape[0] == 0 {
        return Err(PyValueError::new_err(format!(
            "{what} is empty (shape (0, 3))"
        )));
    }
    Ok(shape[0])
}

/// The dtype's name (`float32`, `int64`, `>f8`, ...) for error messages.
fn dtype_name(a: &Bound<'_, PyUntypedArray>) -> String {
    a.dtype()
        .str()
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// Reads every row of an `(n, 3)` array of `T` through its strides (so Fortran order and
/// sliced views read right), or `None` if the array's dtype is not `T`.
fn rows<T: Element + Copy, U>(
    a: &Bound<'_, PyUntypedArray>,
    f: impl Fn(T) -> U,
) -> Option<Vec<[U; 3]>> {
    let typed = a.cast::<PyArray2<T>>().ok()?;
    let ro = typed.readonly();
    let v: ArrayView2<'_, T> = ro.as_array();
    Some(
        v.rows()
            .into_iter()
            .map(|r| [f(r[0]), f(r[1]), f(r[2])])
            .collect(),
    )
}

/// Vertex positions from a float32 or float64 `(n, 3)` array (or anything `numpy.asarray`
/// makes one of). Errors: `TypeError` naming the dtype, `ValueError` naming the shape, or the
/// first vertex with a NaN or infinite coordinate (float64 values beyond float32's range
/// count as infinite).
pub(crate) fn read_vertices(obj: &Bound<'_, PyAny>) -> PyResult<Vec<Vec3>> {
    let a = as_ndarray(obj)?;
    check_shape(&a, "vertices")?;
    let rows = rows::<f32, f32>(&a, |x| x)
        .or_else(|| rows::<f64, f32>(&a, |x| x as f32))
        .ok_or_else(|| {
            PyTypeError::new_err(format!(
                "vertices must be float32 or float64, got dtype {}",
                dtype_name(&a)
            ))
        })?;
    for (i, r) in rows.iter().enumerate() {
        if !r.iter().all(|c| c.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "vertex {i} is not finite: ({}, {}, {})",
                r[0], r[1], r[2]
            )));
        }
    }
    Ok(rows.into_iter().map(Vec3::from_array).collect())
}

/// Triangles from an `(m, 3)` array of any integer dtype, each index checked against
/// `vertex_count`. Errors: `TypeError` naming the dtype, `ValueError` naming the shape, or the
/// first face with a negative or out-of-range index.
pub(crate) fn read_faces(obj: &Bound<'_, PyAny>, vertex_count: usize) -> PyResult<Vec<[u32; 3]>> {
    let a = as_ndarray(obj)?;
    check_shape(&a, "faces")?;
    macro_rules! try_int {
        ($($t:ty),*) => {
            None$(.or_else(|| rows::<$t, i128>(&a, |x| x as i128)))*
        };
    }
    let rows: Vec<[i128; 3]> = try_int!(i64, i32, u32, u64, i16, u16, i8, u8).ok_or_else(|| {
        PyTypeError::new_err(format!(
            "faces must have an integer dtype, got dtype {}",
            dtype_name(&a)
        ))
    })?;
    let n = vertex_count as i128;
    rows.into_iter()
        .enumerate()
        .map(|(j, r)| {
            if let Some(&bad) = r.iter().find(|&&v| v < 0 || v >= n) {
                return Err(PyValueError::new_err(format!(
                    "face {j} has vertex index {bad} out of range (0 to {})",
                    n - 1
                )));
            }
            Ok([r[0] as u32, r[1] as u32, r[2] as u32])
        })
        .collect()
}

/// An `(n, K)` array from `n` rows of `K` values.
pub(crate) fn rows_array<'py, T: Element + Copy, const K: usize>(
    py: Python<'py>,
    rows: &[[T; K]],
) -> Bound<'py, PyArray2<T>> {
    let flat: Vec<T> = rows.iter().flatten().copied().collect();
    numpy::PyArray1::from_vec(py, flat)
        .reshape([rows.len(), K])
        .expect("n * K values reshape to (n, K)")
}

/// An `(n, K)` float32 array from `K` columns of equal length `n`.
pub(crate) fn columns_array<'py, const K: usize>(
    py: Python<'py>,
    columns: &[Vec<f32>; K],
) -> Bound<'py, PyArray2<f32>> {
    let n = columns[0].len();
    let flat: Vec<f32> = (0..n)
        .flat_map(|i| columns.iter().map(move |c| c[i]))
        .collect();
    numpy::PyArray1::from_vec(py, flat)
        .reshape([n, K])
        .expect("n * K values reshape to (n, K)")
}

/// An `(n, 3)` float32 array from points.
pub(crate) fn vec3_array<'py>(py: Python<'py>, v: &[Vec3]) -> Bound<'py, PyArray2<f32>> {
    let rows: Vec<[f32; 3]> = v.iter().map(|p| p.to_array()).collect();
    rows_array(py, &rows)
}
