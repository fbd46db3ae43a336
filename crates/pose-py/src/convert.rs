//! The numpy conversion layer: arrays (float32 or float64, any memory order, lists through
//! numpy) in, checked for shape and named in every error; the core's errors out as Python
//! exceptions.

use super::*;

/// A core error as a Python exception: `SolveError` (a ValueError) when the data admit no pose,
/// plain `ValueError` when an argument is wrong.
/// The core's error as a Python exception: SolveError where the data admit no pose
/// (`Error::is_solve_failure`), ValueError otherwise; `.kind` is the core's `Error::kind`.
pub(crate) fn err(what: &str, e: Error) -> PyErr {
    let msg = format!("{what}: {e}");
    let exc = if e.is_solve_failure() { SolveError::new_err(msg) } else { PyValueError::new_err(msg) };
    Python::attach(|py| {
        // Setting an attribute on a fresh exception object cannot fail short of memory
        // exhaustion; the message stands either way.
        let _ = exc.value(py).setattr("kind", e.kind());
    });
    exc
}

pub(crate) fn verr(msg: String) -> PyErr {
    PyValueError::new_err(msg)
}

/// A 3x3 matrix's entries in row-major order (numpy's), from nalgebra's column-major storage.
pub(crate) fn row_major(m: &Matrix3<f64>) -> [f64; 9] {
    core::array::from_fn(|k| m[(k / 3, k % 3)])
}

/// Every shape error of the wheel: `NAME: expected WANT, got shape GOT`.
pub(crate) fn shape_error(name: &str, want: &str, got: &[usize]) -> PyErr {
    verr(format!("{name}: expected {want}, got shape {got:?}"))
}

/// Every element-type error of the wheel: `NAME: expected a float32 or float64 array, got
/// dtype D` for an array, `NAME: expected numbers ..., got a TYPE that numpy cannot read as
/// floats` for anything else.
pub(crate) fn dtype_error(name: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    match obj.cast::<numpy::PyUntypedArray>() {
        Ok(a) => verr(format!("{name}: expected a float32 or float64 array, got dtype {}", a.dtype())),
        Err(_) => {
            let t = obj.get_type().name().map_or_else(|_| "value".into(), |n| n.to_string());
            verr(format!(
                "{name}: expected numbers (a float32 or float64 array, or a list of numbers), got a {t} that numpy cannot read as floats"
            ))
        }
    }
}

/// A float array as (flat row-major data, shape), from any array-like (float32 or float64,
/// any memory order, lists).
pub(crate) fn floats(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    with_floats(obj, name, |data, shape| Ok((data.to_vec(), shape.to_vec())))
}

/// `f` on the array's data as one row-major slice and its shape, without copying a C-ordered
/// float64 array.
pub(crate) fn with_floats<R>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    f: impl FnOnce(&[f64], &[usize]) -> PyResult<R>,
) -> PyResult<R> {
    let np = obj.py().import("numpy")?;
    // asarray keeps a scalar 0-d (ascontiguousarray would make it 1-d); then C order, so that
    // the data are one slice (an element-wise walk over a dynamic-rank array costs 3 ns per
    // number: it made apply() 4x slower than scipy's).
    let mut a = np.call_method1("asarray", (obj, "float64")).map_err(|_| dtype_error(name, obj))?;
    if a.getattr("ndim")?.extract::<usize>()? > 0 {
        a = np.call_method1("ascontiguousarray", (a,))?;
    }
    let a: PyReadonlyArrayDyn<'_, f64> = a.extract().map_err(|_| dtype_error(name, obj))?;
    let shape = a.shape().to_vec();
    match a.as_slice() {
        Ok(s) => f(s, &shape),
        Err(_) => f(&a.as_array().iter().copied().collect::<Vec<f64>>(), &shape),
    }
}

/// A float array of shape (N, C) as rows of f64, from float32 or float64 numpy arrays of any
/// memory order (lists too, through numpy).
pub(crate) fn rows<const C: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; C]>> {
    fn take<T: numpy::Element + Copy + Into<f64>, const C: usize>(
        a: &PyReadonlyArray2<'_, T>,
        name: &str,
    ) -> PyResult<Vec<[f64; C]>> {
        let v = a.as_array();
        if v.ncols() != C {
            return Err(shape_error(name, &format!("shape (N, {C})"), v.shape()));
        }
        if let Some(flat) = v.as_slice() {
            // C order, the common case: one copy of the buffer, not an iteration by element
            // (at N = 10,000 the row loop was a fifth of solve_pnp's call).
            return Ok(flat.chunks_exact(C).map(|r| core::array::from_fn(|k| r[k].into())).collect());
        }
        let mut out = Vec::with_capacity(v.nrows());
        for r in v.rows() {
            let mut row = [0.0; C];
            for (k, x) in r.iter().enumerate() {
                row[k] = (*x).into();
            }
            out.push(row);
        }
        Ok(out)
    }
    if let Ok(a) = obj.extract::<PyReadonlyArray2<'_, f64>>() {
        return take(&a, name);
    }
    if let Ok(a) = obj.extract::<PyReadonlyArray2<'_, f32>>() {
        return take(&a, name);
    }
    if let Ok(arr) = obj.cast::<numpy::PyUntypedArray>() {
        let shape = arr.shape().to_vec();
        if shape.len() != 2 {
            return Err(shape_error(name, &format!("shape (N, {C})"), &shape));
        }
        return Err(dtype_error(name, obj));
    }
    // Lists and other sequences: through numpy.asarray.
    with_floats(obj, name, |data, shape| match shape {
        [_, c] if *c == C => Ok(data.chunks_exact(C).map(|r| core::array::from_fn(|k| r[k])).collect()),
        _ => Err(shape_error(name, &format!("shape (N, {C})"), shape)),
    })
}

/// Every value of an array-like, flattened; `len` of them when `len > 0`.
pub(crate) fn vec1(obj: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<Vec<f64>> {
    with_floats(obj, name, |data, shape| {
        if len > 0 && data.len() != len {
            return Err(shape_error(name, &format!("{len} values"), shape));
        }
        Ok(data.to_vec())
    })
}

pub(crate) fn mat3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    let r = rows::<3>(obj, name)?;
    if r.len() != 3 {
        return Err(shape_error(name, "a 3x3 matrix", &[r.len(), 3]));
    }
    Ok(Matrix3::from_fn(|i, j| r[i][j]))
}

/// The most rows a thread's pool keeps between calls (24 MB of 3-vectors).
const POOL_KEEP: usize = 1 << 20;

/// Rows of a kind that a thread keeps a buffer of ([`Pooled`]).
pub(crate) trait Pool: Sized + 'static {
    fn pool() -> &'static std::thread::LocalKey<std::cell::Cell<Vec<Self>>>;
}

macro_rules! pool {
    ($t:ty) => {
        impl Pool for $t {
            fn pool() -> &'static std::thread::LocalKey<std::cell::Cell<Vec<Self>>> {
                std::thread_local! {
                    static POOL: std::cell::Cell<Vec<$t>> = const { std::cell::Cell::new(Vec::new()) };
                }
                &POOL
            }
        }
    };
}
pool!(nalgebra::SVector<f64, 3>);
pool!(nalgebra::SVector<f64, 2>);

/// A call's converted points in a buffer the thread keeps, given back when dropped: two fresh
/// buffers of 240 and 160 KB per call at N = 10,000 could make glibc's heap shrink and grow again
/// every call (the conversion alone took 102 us instead of 12, page faults; the core's scratch
/// is kept for the same reason, `Real::with_scratch`).
pub(crate) struct Pooled<T: Pool>(Vec<T>);

impl<T: Pool> Pooled<T> {
    /// An empty buffer from the pool.
    pub(crate) fn take() -> Self {
        let mut v = T::pool().try_with(|c| c.take()).unwrap_or_default();
        v.clear();
        Self(v)
    }
}

impl<T: Pool> Drop for Pooled<T> {
    fn drop(&mut self) {
        let v = core::mem::take(&mut self.0);
        if v.capacity() <= POOL_KEEP {
            let _ = T::pool().try_with(|c| c.set(v));
        }
    }
}

impl<T: Pool> core::ops::Deref for Pooled<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.0
    }
}

/// [`vectors`] into a [`Pooled`] buffer.
pub(crate) fn pooled_vectors<const C: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<Pooled<nalgebra::SVector<f64, C>>>
where
    nalgebra::SVector<f64, C>: Pool,
{
    let mut out = Pooled::take();
    if let Ok(a) = obj.extract::<PyReadonlyArray2<'_, f64>>() {
        let v = a.as_array();
        if let (true, Some(flat)) = (v.ncols() == C, v.as_slice()) {
            // C order, the common case: one copy of the buffer.
            out.0.extend(flat.chunks_exact(C).map(|r| nalgebra::SVector::<f64, C>::from_fn(|k, _| r[k])));
            return Ok(out);
        }
    }
    out.0.extend(rows::<C>(obj, name)?.into_iter().map(nalgebra::SVector::from));
    Ok(out)
}

/// [`rows`] as nalgebra vectors (the same memory layout: the map reuses the buffer).
pub(crate) fn vectors<const C: usize>(
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<Vec<nalgebra::SVector<f64, C>>> {
    Ok(rows::<C>(obj, name)?.into_iter().map(nalgebra::SVector::from).collect())
}

/// A nalgebra matrix as a numpy array of the same shape (nalgebra stores columns first, numpy
/// rows: the one place the order is turned).
pub(crate) fn mat_out<'py, R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    numpy::ndarray::Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

pub(crate) fn arr1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    v.to_pyarray(py)
}

pub(crate) fn seq(name: &str) -> PyResult<EulerSequence> {
    EulerSequence::parse(name).map_err(|e| err("seq", e))
}

/// What an index into a stack picks: one element (an int), or several (a slice, an integer
/// array, a boolean mask; numpy's rules, scipy's test_getitem_array_like).
pub(crate) enum Pick {
    One(usize),
    Many(Vec<usize>),
}

/// The elements `index` picks from a stack of `n` (`what` names them in errors).
pub(crate) fn pick(index: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Pick> {
    use pyo3::exceptions::{PyIndexError, PyTypeError};
    let len = n as isize;
    let bound = |i: isize| {
        let j = if i < 0 { i + len } else { i };
        if j < 0 || j >= len {
            Err(PyIndexError::new_err(format!("index {i} is out of range for {n} {what}")))
        } else {
            Ok(j as usize)
        }
    };
    if let Ok(slice) = index.cast::<pyo3::types::PySlice>() {
        let s = slice.indices(len)?;
        let mut out = Vec::new();
        let mut i = s.start;
        while (s.step > 0 && i < s.stop) || (s.step < 0 && i > s.stop) {
            out.push(i as usize);
            i += s.step;
        }
        return Ok(Pick::Many(out));
    }
    if let Ok(i) = index.extract::<isize>() {
        return Ok(Pick::One(bound(i)?));
    }
    let np = index.py().import("numpy")?;
    let a = np.call_method1("asarray", (index,))?;
    let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
    let ndim: usize = a.getattr("ndim")?.extract()?;
    if ndim != 1 || !(kind == "b" || kind == "i" || kind == "u") {
        return Err(PyTypeError::new_err("index with an int, a slice, an integer array or a boolean mask"));
    }
    if kind == "b" {
        let m: Vec<bool> = a.extract()?;
        if m.len() != n {
            return Err(PyIndexError::new_err(format!("boolean index of length {} for {n} {what}", m.len())));
        }
        return Ok(Pick::Many(m.iter().enumerate().filter(|(_, b)| **b).map(|(i, _)| i).collect()));
    }
    let v: Vec<isize> = a.extract()?;
    Ok(Pick::Many(v.into_iter().map(bound).collect::<PyResult<_>>()?))
}
