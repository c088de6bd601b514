//! Python values ↔ the crates' types: numpy arrays (any float-convertible array or
//! sequence in; `float64` arrays, C order, out), rotations, frames, methods, task spaces,
//! and JSON reports as Python objects.

use std::borrow::Cow;
use std::ffi::c_int;

use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3};
use numpy::ndarray::{Array2, Array3};
use numpy::npyffi::{NpyTypes, get_type_object, npy_intp};
use numpy::{
    AllowTypeChange, PY_ARRAY_API, PyArray1, PyArray2, PyArray3, PyArrayDescr, PyArrayDescrMethods,
    PyArrayLike1, PyArrayLikeDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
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

/// numpy's `float64` descriptor, looked up once: `PyArray_DescrFromType`, which numpy's
/// own checks and constructors call each time, is a C call and a reference count.
fn float64(py: Python<'_>) -> &Bound<'_, PyArrayDescr> {
    static FLOAT64: PyOnceLock<Py<PyArrayDescr>> = PyOnceLock::new();
    FLOAT64
        .get_or_init(py, || PyArrayDescr::of::<f64>(py).unbind())
        .bind(py)
}

/// A 1-D float argument (joint vectors): a contiguous `float64` numpy array is copied
/// straight from its buffer (the per-call path of a control loop: no `numpy.asarray`, no
/// borrow bookkeeping, since nothing of it is kept); anything else goes through
/// `numpy.asarray` (lists, tuples, integer or strided arrays). Up to [`Floats::INLINE`]
/// entries are held inline, so a joint vector costs no allocation.
#[derive(Debug, Clone)]
pub struct Floats(FloatsRepr);

#[derive(Debug, Clone)]
enum FloatsRepr {
    Inline {
        len: usize,
        data: [f64; Floats::INLINE],
    },
    Heap(Vec<f64>),
}

impl Floats {
    /// Entries held without an allocation (more go on the heap).
    pub const INLINE: usize = 16;

    /// A copy of `v`.
    pub fn from_slice(v: &[f64]) -> Self {
        if v.len() <= Self::INLINE {
            let mut data = [0.0; Self::INLINE];
            data[..v.len()].copy_from_slice(v);
            Floats(FloatsRepr::Inline { len: v.len(), data })
        } else {
            Floats(FloatsRepr::Heap(v.to_vec()))
        }
    }

    /// The entries as a vector.
    pub fn into_vec(self) -> Vec<f64> {
        match self.0 {
            FloatsRepr::Inline { .. } => self.to_vec(),
            FloatsRepr::Heap(v) => v,
        }
    }
}

impl std::ops::Deref for Floats {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        match &self.0 {
            FloatsRepr::Inline { len, data } => &data[..*len],
            FloatsRepr::Heap(v) => v,
        }
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for Floats {
    type Error = PyErr;

    // `unsafe` is allowed here alone (the workspace denies `unsafe_code`): the safe calls
    // (`cast` to `PyArray1<f64>`, `to_vec`) look up the `float64` descriptor and allocate
    // the copy on every call.
    #[allow(unsafe_code)]
    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(array) = ob.cast::<PyUntypedArray>()
            && array.ndim() == 1
            && array.dtype().as_ptr() == float64(ob.py()).as_ptr()
        {
            // SAFETY: a numpy array, 1-D, of the `float64` descriptor itself: what
            // `cast::<PyArray1<f64>>` checks. Its entries are copied before anything else
            // runs (no Python code, so nothing can write or free them meanwhile).
            let array = unsafe { array.cast_unchecked::<PyArray1<f64>>() };
            if let Ok(v) = unsafe { array.as_slice() } {
                return Ok(Floats::from_slice(v));
            }
        }
        let v: Vector<'py> = ob.extract()?;
        Ok(Floats::from_slice(&slice(&v)))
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
/// `data` (nalgebra's layout), written in row order straight into the array's buffer.
///
/// `unsafe` is allowed here alone (the workspace denies `unsafe_code`): numpy's safe
/// constructors would copy through a row-major scratch and pass explicit strides, from
/// which numpy then re-derives the flags, and a bounds-checked or vectorised transpose of
/// a 6 x 7 Jacobian costs more than the rest of the copy (about 500 instructions of a
/// `jacobian` call in all, against about 150 here).
#[allow(unsafe_code)]
pub fn columns_out<'py>(
    py: Python<'py>,
    nrows: usize,
    ncols: usize,
    data: &[f64],
) -> Bound<'py, PyArray2<f64>> {
    assert_eq!(
        data.len(),
        nrows * ncols,
        "a matrix's storage has nrows * ncols entries"
    );
    // SAFETY: a new C-order array of `nrows x ncols` f64 (uninitialised) that nothing else
    // references yet; `write_rows` writes each of its `nrows * ncols` entries once, and
    // nothing reads it before.
    unsafe {
        let array = new_array::<2>(py, [nrows, ncols]).cast_into_unchecked::<PyArray2<f64>>();
        let out = array.data();
        match nrows {
            3 => write_rows::<3>(data, out),
            4 => write_rows::<4>(data, out),
            6 => write_rows::<6>(data, out),
            _ => {
                for (j, column) in data.chunks_exact(nrows.max(1)).enumerate() {
                    for (i, x) in column.iter().enumerate() {
                        out.add(i * ncols + j).write(*x);
                    }
                }
            }
        }
        array
    }
}

/// A new C-order `float64` array of shape `dims`, its entries uninitialised: numpy's
/// `PyArray_NewFromDescr` (as `PyArray::new`) with the cached descriptor.
///
/// # Safety
/// The caller writes every entry before the array reaches Python.
#[allow(unsafe_code)]
unsafe fn new_array<const D: usize>(py: Python<'_>, dims: [usize; D]) -> Bound<'_, PyAny> {
    let mut dims = dims.map(|d| d as npy_intp);
    // SAFETY: numpy's C API as `PyArray::new` calls it: the array type, a new reference
    // to the descriptor (which numpy takes), the dimensions, no strides (C order), no data
    // (numpy allocates it), no flags, no base object. A NULL result (numpy's
    // MemoryError) panics, as in `PyArray::new`.
    unsafe {
        let ptr = PY_ARRAY_API.PyArray_NewFromDescr(
            py,
            get_type_object(py, NpyTypes::PyArray_Type),
            float64(py).clone().into_dtype_ptr(),
            D as c_int,
            dims.as_mut_ptr(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            0,
            std::ptr::null_mut(),
        );
        Bound::from_owned_ptr(py, ptr)
    }
}

/// Writes the `N x ncols` matrix stored column-major in `data` to `out` in row order
/// (`N` known at compile time: each column is one unrolled pass).
///
/// # Safety
/// `out` is valid for writes of `data.len()` f64, and `data.len()` is a multiple of `N`.
#[allow(unsafe_code)]
unsafe fn write_rows<const N: usize>(data: &[f64], out: *mut f64) {
    let (columns, _) = data.as_chunks::<N>();
    let ncols = columns.len();
    for (j, column) in columns.iter().enumerate() {
        for (i, x) in column.iter().enumerate() {
            // SAFETY: i < N and j < ncols, so i * ncols + j < N * ncols = data.len().
            unsafe { out.add(i * ncols + j).write(*x) };
        }
    }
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
