//! Python values ↔ the crates' types: numpy arrays (any float-convertible array or
//! sequence in; `float64` arrays, C order, out), rotations, frames, methods, task spaces,
//! and JSON reports as Python objects.

use std::borrow::Cow;

use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3};
use numpy::ndarray::{Array2, Array3, ArrayView2};
use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArray3, PyArrayLike1, PyArrayLikeDyn, PyArrayMethods,
    ToPyArray,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use multipoint::kinematics::Frame;
use multipoint::solver::Method;

use crate::error::to_py;

/// A 1-D float input: a numpy array (used in place when it is `float64` and contiguous)
/// or anything `numpy.asarray` turns into one.
pub type Vector<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;

/// Largest deviation from orthonormality accepted in a rotation matrix \[-\]: a matrix
/// written to six decimals (each entry within 5e-7) has `R^T R - I` up to about 3e-6;
/// anything further is not a rotation. An accepted matrix is replaced by the nearest
/// rotation. The scenario's own rule (`rotation` keys), so both read the same matrices.
pub const ROTATION_TOLERANCE: f64 = multipoint::spec::ROTATION_TOLERANCE;

/// A 1-D float argument (joint vectors): a contiguous `float64` numpy array is copied
/// straight from its buffer (the per-call path of a control loop: no `numpy.asarray`, no
/// borrow bookkeeping, since nothing of it is kept); anything else goes through
/// `numpy.asarray` (lists, tuples, integer or strided arrays).
#[derive(Debug, Clone)]
pub struct Floats(pub Vec<f64>);

impl std::ops::Deref for Floats {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.0
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for Floats {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(array) = ob.cast::<PyArray1<f64>>()
            && let Ok(v) = array.to_vec()
        {
            return Ok(Floats(v));
        }
        let v: Vector<'py> = ob.extract()?;
        Ok(Floats(slice(&v).into_owned()))
    }
}

/// The entries of a 1-D input, borrowed when contiguous.
pub fn slice<'a>(v: &'a Vector<'_>) -> Cow<'a, [f64]> {
    match v.as_slice() {
        Ok(s) => Cow::Borrowed(s),
        Err(_) => Cow::Owned(v.as_array().to_vec()),
    }
}

/// A 3-vector from a sequence of three numbers; `what` names it in the error.
pub fn vector3(v: &[f64], what: &str) -> PyResult<Vector3<f64>> {
    match v {
        [x, y, z] => Ok(Vector3::new(*x, *y, *z)),
        _ => Err(PyValueError::new_err(format!(
            "{what} needs 3 values, got {}",
            v.len()
        ))),
    }
}

/// A new 1-D `float64` array holding `v`.
pub fn vector_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A new C-order `float64` array of an `nrows x ncols` matrix stored column-major in
/// `data` (nalgebra's layout): transposed into row order, then copied into the array.
pub fn columns_out<'py>(
    py: Python<'py>,
    nrows: usize,
    ncols: usize,
    data: &[f64],
) -> Bound<'py, PyArray2<f64>> {
    columns_out_with(py, nrows, ncols, data, &mut Vec::new())
}

/// [`columns_out`] transposing in the caller's `scratch` (a hot path keeps one).
pub fn columns_out_with<'py>(
    py: Python<'py>,
    nrows: usize,
    ncols: usize,
    data: &[f64],
    scratch: &mut Vec<f64>,
) -> Bound<'py, PyArray2<f64>> {
    assert_eq!(
        data.len(),
        nrows * ncols,
        "a matrix's storage has nrows * ncols entries"
    );
    scratch.clear();
    scratch.resize(data.len(), 0.0);
    for (j, column) in data.chunks_exact(nrows.max(1)).enumerate() {
        for (i, x) in column.iter().enumerate() {
            scratch[i * ncols + j] = *x;
        }
    }
    ArrayView2::from_shape((nrows, ncols), scratch.as_slice())
        .expect("nrows * ncols entries")
        .to_pyarray(py)
}

/// A new C-order `float64` array of `m`.
pub fn matrix_out<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    columns_out(py, m.nrows(), m.ncols(), m.as_slice())
}

/// A `rows x cols` array from row-major `data`, moved into numpy without a copy.
pub fn rows_out(
    py: Python<'_>,
    rows: usize,
    cols: usize,
    data: Vec<f64>,
) -> Bound<'_, PyArray2<f64>> {
    let array = Array2::from_shape_vec((rows, cols), data).expect("rows * cols entries");
    PyArray2::from_owned_array(py, array)
}

/// A 3-D array from row-major `data`, moved into numpy without a copy.
pub fn cube_out(
    py: Python<'_>,
    shape: (usize, usize, usize),
    data: Vec<f64>,
) -> Bound<'_, PyArray3<f64>> {
    let array = Array3::from_shape_vec(shape, data).expect("the product of the shape's entries");
    PyArray3::from_owned_array(py, array)
}

/// A 2-D float input as a matrix.
pub fn matrix_in(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<DMatrix<f64>> {
    let a: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj
        .extract()
        .map_err(|e| PyTypeError::new_err(format!("{what}: {e}")))?;
    let view = a.as_array();
    if view.ndim() != 2 {
        return Err(PyValueError::new_err(format!(
            "{what} must be a matrix (2-D), got {} dimension(s)",
            view.ndim()
        )));
    }
    let (r, c) = (view.shape()[0], view.shape()[1]);
    Ok(DMatrix::from_fn(r, c, |i, j| view[[i, j]]))
}

/// A 1-D float input as a vector (lists, tuples and arrays).
pub fn vector_in(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let v: Vector<'_> = obj
        .extract()
        .map_err(|e| PyTypeError::new_err(format!("{what}: {e}")))?;
    Ok(slice(&v).into_owned())
}

/// A rotation matrix: 3 x 3, finite, orthonormal within [`ROTATION_TOLERANCE`] with
/// determinant +1; returned as the nearest rotation.
pub fn rotation_in(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Rotation3<f64>> {
    let m = matrix_in(obj, what)?;
    if m.shape() != (3, 3) {
        return Err(PyValueError::new_err(format!(
            "{what} must be 3 x 3, got {} x {}",
            m.nrows(),
            m.ncols()
        )));
    }
    if m.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{what} has a non-finite entry"
        )));
    }
    let r = Matrix3::from_fn(|i, j| m[(i, j)]);
    let deviation = (r.transpose() * r - Matrix3::identity()).amax();
    let det = r.determinant();
    if deviation > ROTATION_TOLERANCE || (det - 1.0).abs() > ROTATION_TOLERANCE {
        return Err(PyValueError::new_err(format!(
            "{what} is not a rotation: |R^T R - I| = {deviation:.3e}, det = {det:.6}"
        )));
    }
    Ok(Rotation3::from_matrix(&r))
}

/// URDF `rpy` \[rad\] → rotation (R = Rz(yaw) Ry(pitch) Rx(roll)), as scenario files read it.
pub fn rpy(r: Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_euler_angles(r.x, r.y, r.z)
}

/// A Jacobian frame: `"local_world_aligned"`, `"local"`, `"world"`, or a 3 x 3 rotation
/// (the axes of a frame with that orientation relative to the base).
pub fn frame_in(obj: &Bound<'_, PyAny>) -> PyResult<Frame> {
    if let Ok(name) = obj.cast::<PyString>() {
        return match name.to_cow()?.as_ref() {
            "local_world_aligned" => Ok(Frame::LocalWorldAligned),
            "local" => Ok(Frame::Local),
            "world" => Ok(Frame::World),
            other => Err(PyValueError::new_err(format!(
                "frame must be \"local_world_aligned\", \"local\", \"world\" or a 3 x 3 rotation, got \"{other}\""
            ))),
        };
    }
    Ok(Frame::Oriented(rotation_in(obj, "frame")?))
}

/// A method name (`paper`, `active-stiffness`, `free-end`, `exact`), or `None`.
pub fn method_in(name: Option<&str>) -> PyResult<Option<Method>> {
    name.map(|n| n.parse::<Method>().map_err(to_py)).transpose()
}

/// A JSON value as the Python object `json.loads` would give (integers stay `int`).
pub fn json_out<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_out(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, json_out(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// A JSON matrix (rows of numbers; `null` entries, JSON's non-finite numbers, as NaN) as a
/// 2-D array, `null` as `None`.
pub fn json_matrix_out<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let Some(rows) = v.as_array() else {
        return json_out(py, v);
    };
    let ncols = rows.first().and_then(|r| r.as_array()).map_or(0, Vec::len);
    let mut data = Vec::with_capacity(rows.len() * ncols);
    for row in rows {
        let row = row
            .as_array()
            .filter(|r| r.len() == ncols)
            .ok_or_else(|| PyValueError::new_err("a report matrix has ragged rows"))?;
        data.extend(row.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)));
    }
    Ok(rows_out(py, rows.len(), ncols, data).into_any())
}

/// The `[x, y, z]` of a vector.
pub fn array3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The rows of a rotation matrix, for `rotation_in` to read back.
pub fn rotation_out<'py>(py: Python<'py>, r: &Rotation3<f64>) -> Bound<'py, PyArray2<f64>> {
    columns_out(py, 3, 3, r.matrix().as_slice())
}
