//! `posekit.Rotation` (one rotation or a stack, scipy's names and semantics), `posekit.Slerp`
//! and `posekit.catmull_rom`. Every computation is the core's; this file converts shapes.

use super::{err, floats, pick, row_major, shape_error, vec1, verr, with_floats, Arr1, Pick};
use nalgebra::{Matrix3, Vector3};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use pose_core::register::{
    align_vectors as core_align_vectors, align_vectors_sensitivity as core_align_vectors_sensitivity,
};
use pose_core::rng::Rng;
use pose_core::rotation::euler::AxisSequence;
use pose_core::rotation::interp::{catmull_rom as core_catmull_rom, Keyframes};
use pose_core::rotation::mean::{chordal_mean, geodesic_mean};
use pose_core::rotation::spline::RotationSpline as CoreSpline;
use pose_core::{Rotation as CoreRotation, UnitQuaternion};
use pyo3::exceptions::{PyTypeError, PyUserWarning};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// An array of shape `inner` (one item) or `(N, *inner)` (a stack): the data and `Some(N)` for
/// a stack.
fn items(obj: &Bound<'_, PyAny>, name: &str, inner: &[usize]) -> PyResult<(Vec<f64>, Option<usize>)> {
    let (data, shape) = floats(obj, name)?;
    if shape == inner {
        return Ok((data, None));
    }
    if shape.len() == inner.len() + 1 && shape[1..] == *inner {
        return Ok((data, Some(shape[0])));
    }
    let dims: Vec<String> = inner.iter().map(|n| n.to_string()).collect();
    let (what, one) = match inner {
        [] => ("a float".to_string(), "()".to_string()),
        [k] => (format!("{k} values"), format!("({k},)")),
        _ => (format!("a {} array", dims.join("x")), format!("({})", dims.join(", "))),
    };
    let many = format!("(N, {})", dims.join(", "));
    Err(shape_error(name, &format!("{what}, shape {one} or {many}"), &shape))
}

/// A 1-D float array (scipy's weights, times): a ValueError naming `name` for any other shape.
fn vec1d(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let (data, shape) = floats(obj, name)?;
    if shape.len() != 1 {
        return Err(shape_error(name, "a 1-dimensional array (N,)", &shape));
    }
    Ok(data)
}

/// An uninitialised float64 array of `n` numbers from numpy.empty, for the caller to fill: a Vec
/// handed to numpy, or numpy.zeros, costs fresh zeroed pages and their faults (half the time of
/// `apply` at 100000 rows).
fn empty<'py>(py: Python<'py>, n: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
    py.import("numpy")?.call_method1("empty", (n,))?.cast_into().map_err(|e| verr(e.to_string()))
}

/// One rotation or a stack of rotations, with scipy.spatial.transform.Rotation's names and
/// semantics: constructors take one item (``(4,)``, ``(3, 3)``, ``(3,)``) or a stack (``(N, 4)``,
/// ``(N, 3, 3)``, ``(N, 3)``) and the ``as_*`` methods return the same layout. Quaternions are
/// (x, y, z, w) unless ``scalar_first=True``, as in scipy.
///
/// >>> import numpy as np, posekit
/// >>> r = posekit.Rotation.from_euler("ZYX", [90, 0, 0], degrees=True)
/// >>> np.round(r.as_quat(), 6).tolist()  # (x, y, z, w)
/// [0.0, 0.0, 0.707107, 0.707107]
/// >>> s = posekit.Rotation.random(100, seed=0)
/// >>> len(s), s.as_matrix().shape, s.mean().single
/// (100, (100, 3, 3), True)
#[pyclass(module = "posekit", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct Rotation {
    /// The quaternions as given or computed (sign kept, as scipy keeps it: `from_quat` then
    /// `as_quat` is exact); matrices are derived from them.
    pub(crate) q: Vec<UnitQuaternion<f64>>,
    single: bool,
}

impl Rotation {
    pub(crate) fn one(r: CoreRotation<f64>) -> Self {
        Self { q: vec![r.to_quaternion()], single: true }
    }
    fn one_q(q: UnitQuaternion<f64>) -> Self {
        Self { q: vec![q], single: true }
    }
    fn stack(rs: Vec<CoreRotation<f64>>) -> Self {
        Self { q: rs.iter().map(|r| r.to_quaternion()).collect(), single: false }
    }
    fn build(rs: Vec<CoreRotation<f64>>, single: bool) -> Self {
        Self { q: rs.iter().map(|r| r.to_quaternion()).collect(), single }
    }
    fn build_q(q: Vec<UnitQuaternion<f64>>, single: bool) -> Self {
        Self { q, single }
    }
    /// A posekit Rotation from the core's (one, or a stack).
    pub(crate) fn from_core(rs: Vec<CoreRotation<f64>>, single: bool) -> Self {
        Self::build(rs, single)
    }
    /// Whether it is one rotation rather than a stack.
    pub(crate) fn single_flag(&self) -> bool {
        self.single
    }
    /// The rotations as the core's (matrices).
    pub(crate) fn rotations(&self) -> Vec<CoreRotation<f64>> {
        self.q.iter().map(|q| CoreRotation::from(*q)).collect()
    }
    /// The rotation of a single-rotation object; a ValueError naming `what` for a stack.
    pub(crate) fn only(&self, what: &str) -> PyResult<CoreRotation<f64>> {
        if self.single {
            Ok(CoreRotation::from(self.q[0]))
        } else {
            Err(verr(format!(
                "{what} takes a single rotation; this is a stack of {} (index it first)",
                self.q.len()
            )))
        }
    }
    fn map_out<'py, const K: usize>(
        &self,
        py: Python<'py>,
        inner: &[usize],
        f: impl Fn(&UnitQuaternion<f64>) -> [f64; K],
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let out = empty(py, K * self.q.len())?;
        {
            let mut w = out.readwrite();
            let o = w.as_slice_mut().map_err(|e| verr(e.to_string()))?;
            for (r, o) in self.q.iter().zip(o.chunks_exact_mut(K)) {
                o.copy_from_slice(&f(r));
            }
        }
        let mut shape = if self.single { vec![] } else { vec![self.q.len()] };
        shape.extend_from_slice(inner);
        out.reshape(shape)
    }
    fn from_items_q(
        obj: &Bound<'_, PyAny>,
        name: &str,
        inner: &[usize],
        f: impl Fn(&[f64]) -> pose_core::Result<UnitQuaternion<f64>>,
    ) -> PyResult<Self> {
        let (data, n) = items(obj, name, inner)?;
        if n == Some(0) {
            return Err(verr(format!("{name}: an empty stack (at least one rotation is needed)")));
        }
        let k: usize = inner.iter().product();
        let q = data
            .chunks(k)
            .enumerate()
            .map(|(i, c)| {
                f(c).map_err(|e| err(&if n.is_some() { format!("{name}[{i}]") } else { name.to_string() }, e))
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(Self::build_q(q, n.is_none()))
    }
    fn from_items(
        obj: &Bound<'_, PyAny>,
        name: &str,
        inner: &[usize],
        f: impl Fn(&[f64]) -> pose_core::Result<CoreRotation<f64>>,
    ) -> PyResult<Self> {
        Self::from_items_q(obj, name, inner, |c| f(c).map(|r| r.to_quaternion()))
    }
}

fn mat(c: &[f64]) -> Matrix3<f64> {
    Matrix3::from_row_slice(c)
}

#[pymethods]
impl Rotation {
    /// From unit quaternions (x, y, z, w), or (w, x, y, z) with scalar_first=True: shape (4,) or
    /// (N, 4). The sign is kept (``as_quat`` returns it; ``canonical=True`` picks w >= 0). A norm
    /// far from 1 is a ValueError: posekit does not normalise silently, as scipy does (divide by
    /// the norm first; a norm within 6e-6 of 1 is accepted and made exact).
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_quat([0, 0, 0, 1]).magnitude()
    /// 0.0
    #[staticmethod]
    #[pyo3(signature = (quat, *, scalar_first=false))]
    fn from_quat(quat: &Bound<'_, PyAny>, scalar_first: bool) -> PyResult<Self> {
        Self::from_items_q(quat, "quat", &[4], |q| {
            let (w, x, y, z) = if scalar_first { (q[0], q[1], q[2], q[3]) } else { (q[3], q[0], q[1], q[2]) };
            UnitQuaternion::try_new(w, x, y, z)
        })
    }
    /// From rotation matrices (3, 3) or (N, 3, 3), validated (orthonormal to 6e-6, determinant
    /// +1); scipy instead takes the nearest rotation of any matrix, which posekit does in
    /// ``project_matrix``.
    ///
    /// >>> import numpy as np, posekit
    /// >>> posekit.Rotation.from_matrix(np.eye(3)).magnitude()
    /// 0.0
    #[staticmethod]
    fn from_matrix(matrix: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::from_items(matrix, "matrix", &[3, 3], |c| CoreRotation::try_from_matrix(&mat(c)))
    }
    /// The rotations nearest to 3x3 matrices (SVD with the determinant fix), (3, 3) or (N, 3, 3).
    ///
    /// >>> import numpy as np, posekit
    /// >>> posekit.Rotation.project_matrix(2.0 * np.eye(3)).magnitude()
    /// 0.0
    #[staticmethod]
    fn project_matrix(matrix: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::from_items(matrix, "matrix", &[3, 3], |c| CoreRotation::project(&mat(c)))
    }
    /// From rotation vectors (radians, or degrees), (3,) or (N, 3).
    ///
    /// >>> import posekit
    /// >>> round(posekit.Rotation.from_rotvec([0, 0, 90], degrees=True).magnitude(), 12)
    /// 1.570796326795
    #[staticmethod]
    #[pyo3(signature = (rotvec, degrees=false))]
    fn from_rotvec(rotvec: &Bound<'_, PyAny>, degrees: bool) -> PyResult<Self> {
        let k = if degrees { core::f64::consts::PI / 180.0 } else { 1.0 };
        Self::from_items_q(rotvec, "rotvec", &[3], |v| {
            UnitQuaternion::from_rotation_vector(&(Vector3::new(v[0], v[1], v[2]) * k))
        })
    }
    /// From modified Rodrigues parameters ``axis * tan(angle / 4)``, (3,) or (N, 3), as scipy's.
    ///
    /// >>> import numpy as np, posekit
    /// >>> round(posekit.Rotation.from_mrp([0, 0, np.tan(np.pi / 8)]).magnitude(), 12)
    /// 1.570796326795
    #[staticmethod]
    fn from_mrp(mrp: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::from_items_q(mrp, "mrp", &[3], |v| UnitQuaternion::from_mrp(&Vector3::new(v[0], v[1], v[2])))
    }
    /// From Euler angles: one to three axes, scipy's names ("ZYX" intrinsic, "xyz" extrinsic,
    /// "z", "XY"), angles (k,) or (N, k) for k axes (a float or (N, 1) for one axis).
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_euler("xyz", [[0, 0, 0], [0, 0, 10]], degrees=True).as_euler("xyz", degrees=True).round(9).tolist()
    /// [[0.0, 0.0, 0.0], [0.0, 0.0, 10.0]]
    /// >>> posekit.Rotation.from_euler("z", 90, degrees=True).as_rotvec().round(6).tolist()
    /// [0.0, 0.0, 1.570796]
    #[staticmethod]
    #[pyo3(signature = (seq, angles, degrees=false))]
    fn from_euler(seq: &str, angles: &Bound<'_, PyAny>, degrees: bool) -> PyResult<Self> {
        let s = AxisSequence::parse(seq).map_err(|e| err("seq", e))?;
        let k = s.axes().len();
        let (data, shape) = floats(angles, "angles")?;
        // scipy: one axis takes a float, (1,) or (N, 1); k axes (k,) or (N, k).
        let single = match (k, shape.as_slice()) {
            (1, [] | [1]) => true,
            (1, [_, 1]) => false,
            (_, [n]) if *n == k => true,
            (_, [_, n]) if *n == k => false,
            _ => {
                return Err(verr(format!(
                    "angles: expected {} for the {k}-axis sequence {seq:?}, got shape {shape:?}",
                    if k == 1 {
                        "a float, (N,) or (N, 1)".to_string()
                    } else {
                        format!("shape ({k},) or (N, {k})")
                    }
                )))
            }
        };
        let f = if degrees { core::f64::consts::PI / 180.0 } else { 1.0 };
        let rs = data
            .chunks(k)
            .map(|a| {
                let a: Vec<f64> = a.iter().map(|x| x * f).collect();
                CoreRotation::from_axis_sequence(s, &a).map_err(|e| err("angles", e))
            })
            .collect::<PyResult<Vec<_>>>()?;
        if rs.is_empty() {
            return Err(verr("angles: an empty stack (at least one rotation is needed)".into()));
        }
        Ok(Self::build(rs, single))
    }
    /// From a unit axis and an angle (radians): one rotation.
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_axis_angle([0, 0, 2], 0.5).magnitude()
    /// 0.5
    #[staticmethod]
    fn from_axis_angle(axis: &Bound<'_, PyAny>, angle: f64) -> PyResult<Self> {
        let v = vec1(axis, "axis", 3)?;
        Ok(Self::one(
            CoreRotation::from_axis_angle(&Vector3::new(v[0], v[1], v[2]), angle)
                .map_err(|e| err("axis", e))?,
        ))
    }
    /// From an angle and a spherical axis (theta, eta, phi), the paper's eq. (3'): one rotation.
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_spherical(0.5, 0.0, 0.0).magnitude()
    /// 0.5
    #[staticmethod]
    fn from_spherical(theta: f64, eta: f64, phi: f64) -> PyResult<Self> {
        use pose_core::rotation::{AxisAngleSpherical, Parametrization};
        Ok(Self::one(
            AxisAngleSpherical::new(theta, eta, phi).to_rotation().map_err(|e| err("spherical", e))?,
        ))
    }
    /// The identity, or a stack of ``num`` identities (``shape=(num,)`` also, as scipy).
    ///
    /// >>> import posekit
    /// >>> len(posekit.Rotation.identity(3)), posekit.Rotation.identity().single
    /// (3, True)
    #[staticmethod]
    #[pyo3(signature = (num=None, *, shape=None))]
    fn identity(num: Option<usize>, shape: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Ok(match stack_len(num, shape)? {
            None => Self::one_q(UnitQuaternion::identity()),
            Some(n) => Self::build_q(vec![UnitQuaternion::identity(); n], false),
        })
    }
    /// Uniformly distributed random rotations (Shoemake's method on posekit's seeded generator,
    /// xoshiro256**): one rotation, or a stack of ``num`` (or ``shape=(num,)``). The same ``seed``
    /// gives the same rotations on every platform; without one the seed is drawn from
    /// ``os.urandom``. (The stream differs from scipy's, which draws from numpy's generator.)
    /// scipy's keyword names ``rng`` and ``random_state`` are accepted for an integer seed.
    ///
    /// >>> import posekit
    /// >>> a, b = posekit.Rotation.random(5, seed=42), posekit.Rotation.random(5, rng=42)
    /// >>> a == b, len(a), len(posekit.Rotation.random(shape=(3,)))
    /// (True, 5, 3)
    #[staticmethod]
    #[pyo3(signature = (num=None, seed=None, *, rng=None, random_state=None, shape=None))]
    fn random(
        py: Python<'_>,
        num: Option<usize>,
        seed: Option<&Bound<'_, PyAny>>,
        rng: Option<&Bound<'_, PyAny>>,
        random_state: Option<&Bound<'_, PyAny>>,
        shape: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let given: Vec<&Bound<'_, PyAny>> = [seed, rng, random_state].into_iter().flatten().collect();
        if given.len() > 1 {
            return Err(verr("seed: give one of seed, rng, random_state".into()));
        }
        let seed = match given.first() {
            Some(s) => s.extract::<u64>().map_err(|_| {
                verr("seed: an integer in [0, 2**64) (numpy Generators are not accepted: posekit draws from its own generator)".into())
            })?,
            None => {
                let b: Vec<u8> = py.import("os")?.call_method1("urandom", (8,))?.extract()?;
                u64::from_le_bytes(b.try_into().map_err(|_| verr("os.urandom".into()))?)
            }
        };
        let mut rng = Rng::new(seed);
        Ok(match stack_len(num, shape)? {
            None => Self::one(rng.rotation()),
            Some(n) => Self::stack((0..n).map(|_| rng.rotation()).collect()),
        })
    }
    /// One stack of the rotations of several (single rotations or stacks), as scipy's
    /// ``concatenate``; one Rotation alone is copied as it is.
    ///
    /// >>> import posekit
    /// >>> len(posekit.Rotation.concatenate([posekit.Rotation.identity(), posekit.Rotation.identity(2)]))
    /// 3
    #[staticmethod]
    fn concatenate(rotations: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(r) = rotations.extract::<Rotation>() {
            return Ok(r);
        }
        let mut q = Vec::new();
        for item in rotations
            .try_iter()
            .map_err(|_| PyTypeError::new_err("input must contain Rotation objects only"))?
        {
            let r: Rotation = item?
                .extract()
                .map_err(|_| PyTypeError::new_err("input must contain Rotation objects only"))?;
            q.extend_from_slice(&r.q);
        }
        if q.is_empty() {
            return Err(verr("rotations: nothing to concatenate".into()));
        }
        Ok(Self::build_q(q, false))
    }
    /// Wahba's problem, as scipy's ``align_vectors``: the rotation ``R`` minimising
    /// ``sum w_i |a_i - R b_i|^2`` (so ``a ~ R.apply(b)``), and the root of that minimum (rssd).
    /// ``a`` and ``b`` are (3,) or (N, 3) of the same shape; ``weights`` (N,). One pair gives the
    /// shortest-arc rotation; one infinite weight marks scipy's primary vector, aligned exactly,
    /// the others then fix the rotation about it; pairs all parallel to one line raise
    /// SolveError (the rotation about it is free). With ``return_sensitivity=True`` the result
    /// is ``(R, rssd, sensitivity)``, scipy's 3x3 sensitivity matrix (undefined, a ValueError,
    /// for one pair or a primary vector).
    ///
    /// >>> import numpy as np, posekit
    /// >>> truth = posekit.Rotation.from_rotvec([0.1, 0.2, 0.3])
    /// >>> b = np.eye(3)
    /// >>> r, rssd = posekit.Rotation.align_vectors(truth.apply(b), b)
    /// >>> bool(r.approx_equal(truth)), rssd < 1e-12
    /// (True, True)
    #[staticmethod]
    #[pyo3(signature = (a, b, weights=None, return_sensitivity=false))]
    fn align_vectors<'py>(
        py: Python<'py>,
        a: &Bound<'py, PyAny>,
        b: &Bound<'py, PyAny>,
        weights: Option<&Bound<'py, PyAny>>,
        return_sensitivity: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let pts = |o: &Bound<'_, PyAny>, name: &str| -> PyResult<(Vec<Vector3<f64>>, Option<usize>)> {
            let (d, n) = items(o, name, &[3])?;
            Ok((d.chunks(3).map(|c| Vector3::new(c[0], c[1], c[2])).collect(), n))
        };
        let ((a, na), (b, nb)) = (pts(a, "a")?, pts(b, "b")?);
        if na != nb {
            return Err(verr(format!(
                "a, b: expected the same shapes, got {} and {}",
                na.map_or("(3,)".to_string(), |n| format!("({n}, 3)")),
                nb.map_or("(3,)".to_string(), |n| format!("({n}, 3)"))
            )));
        }
        let w = weights.map(|w| vec1d(w, "weights")).transpose()?;
        if let Some(w) = &w {
            if w.len() != a.len() {
                return Err(verr(format!("weights: {} values for {} vector pairs", w.len(), a.len())));
            }
        }
        if return_sensitivity {
            let (r, rssd, m) =
                core_align_vectors_sensitivity(&a, &b, w.as_deref()).map_err(|e| err("align_vectors", e))?;
            let m = super::mat_out(py, &m);
            return PyTuple::new(
                py,
                [
                    Self::one(r).into_pyobject(py)?.into_any(),
                    rssd.into_pyobject(py)?.into_any(),
                    m.into_any(),
                ],
            );
        }
        let (r, rssd) = core_align_vectors(&a, &b, w.as_deref()).map_err(|e| err("align_vectors", e))?;
        PyTuple::new(py, [Self::one(r).into_pyobject(py)?.into_any(), rssd.into_pyobject(py)?.into_any()])
    }

    /// True for one rotation, False for a stack (of any length, one included).
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.identity().single, posekit.Rotation.identity(1).single
    /// (True, False)
    #[getter]
    fn single(&self) -> bool {
        self.single
    }
    fn __len__(&self) -> PyResult<usize> {
        if self.single {
            return Err(PyTypeError::new_err("a single rotation has no len()"));
        }
        Ok(self.q.len())
    }
    fn __bool__(&self) -> bool {
        true
    }
    fn __iter__(slf: PyRef<'_, Self>) -> PyResult<RotationIter> {
        if slf.single {
            return Err(PyTypeError::new_err("a single rotation is not iterable"));
        }
        Ok(RotationIter { q: slf.q.clone(), next: 0 })
    }
    fn __getitem__(&self, index: &Bound<'_, PyAny>) -> PyResult<Self> {
        if self.single {
            return Err(PyTypeError::new_err("a single rotation is not subscriptable"));
        }
        Ok(match pick(index, self.q.len(), "rotations")? {
            Pick::One(i) => Self::one_q(self.q[i]),
            Pick::Many(v) => Self::build_q(v.iter().map(|&i| self.q[i]).collect(), false),
        })
    }

    /// The quaternions (x, y, z, w), or (w, x, y, z) with scalar_first=True, (4,) or (N, 4): as
    /// given or computed (``from_quat(q).as_quat()`` is ``q``); ``canonical=True`` picks the
    /// sign with w > 0 (for w = 0 the first non-zero component positive), as scipy.
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_quat([0, 0, 0, -1.0]).as_quat(canonical=True).tolist()
    /// [0.0, 0.0, 0.0, 1.0]
    #[pyo3(signature = (canonical=false, *, scalar_first=false))]
    fn as_quat<'py>(
        &self,
        py: Python<'py>,
        canonical: bool,
        scalar_first: bool,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.map_out(py, &[4], |q| {
            let q = if canonical { q.canonical() } else { *q };
            if scalar_first {
                q.wxyz()
            } else {
                q.xyzw()
            }
        })
    }
    /// The matrices, (3, 3) or (N, 3, 3).
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.identity(2).as_matrix().shape
    /// (2, 3, 3)
    fn as_matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.map_out(py, &[3, 3], |q| row_major(&q.to_matrix()))
    }
    /// The rotation vectors (radians, or degrees), (3,) or (N, 3).
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_rotvec([0, 0, 0.5]).as_rotvec().tolist()
    /// [0.0, 0.0, 0.5]
    #[pyo3(signature = (degrees=false))]
    fn as_rotvec<'py>(&self, py: Python<'py>, degrees: bool) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let k = if degrees { 180.0 / core::f64::consts::PI } else { 1.0 };
        self.map_out(py, &[3], |q| {
            let v = q.to_rotation_vector() * k;
            [v.x, v.y, v.z]
        })
    }
    /// The modified Rodrigues parameters of norm at most 1, (3,) or (N, 3), as scipy's.
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_quat([1.0, 0, 0, 0]).as_mrp().tolist()
    /// [1.0, 0.0, 0.0]
    fn as_mrp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.map_out(py, &[3], |q| {
            let v = q.to_mrp();
            [v.x, v.y, v.z]
        })
    }
    /// scipy's solution of the Euler decomposition, (3,) or (N, 3). In gimbal lock the third
    /// angle is set to zero and a UserWarning says so, as scipy does (``suppress_warnings=True``
    /// silences it; ``as_euler_all`` returns both solutions and the flag).
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_euler("ZYX", [30, 20, 45], degrees=True).as_euler("ZYX", degrees=True).round(9).tolist()
    /// [30.0, 20.0, 45.0]
    #[pyo3(signature = (seq, degrees=false, *, suppress_warnings=false))]
    fn as_euler<'py>(
        &self,
        py: Python<'py>,
        seq: &str,
        degrees: bool,
        suppress_warnings: bool,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let s = super::seq(seq)?;
        let locked = core::cell::Cell::new(false);
        let out = self.map_out(py, &[3], |q| {
            let d = CoreRotation::from(*q).to_euler(s);
            if d.gimbal_lock {
                locked.set(true);
            }
            let e = d.solutions[0];
            if degrees {
                e.map(f64::to_degrees)
            } else {
                e
            }
        })?;
        if locked.get() && !suppress_warnings {
            let w = py.import("warnings")?;
            let cat = py.get_type::<PyUserWarning>();
            w.call_method1(
                "warn",
                (
                    "Gimbal lock detected. Setting third angle to zero since it is not possible to uniquely determine all angles.",
                    cat,
                    2,
                ),
            )?;
        }
        Ok(out)
    }
    /// Both Euler solutions and the gimbal-lock flag of one rotation: (angles0, angles1, gimbal_lock).
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_euler("ZYX", [10, 90, 0], degrees=True).as_euler_all("ZYX")[2]
    /// True
    #[pyo3(signature = (seq, degrees=false))]
    fn as_euler_all<'py>(
        &self,
        py: Python<'py>,
        seq: &str,
        degrees: bool,
    ) -> PyResult<(Arr1<'py>, Arr1<'py>, bool)> {
        let d = self.only("as_euler_all")?.to_euler(super::seq(seq)?);
        let f = |e: [f64; 3]| if degrees { e.map(f64::to_degrees) } else { e };
        Ok((super::arr1(py, &f(d.solutions[0])), super::arr1(py, &f(d.solutions[1])), d.gimbal_lock))
    }
    /// (unit axis, angle in [0, pi]) of one rotation.
    ///
    /// >>> import posekit
    /// >>> axis, angle = posekit.Rotation.from_rotvec([0, 0, -0.5]).as_axis_angle()
    /// >>> axis.tolist(), angle
    /// ([0.0, 0.0, -1.0], 0.5)
    fn as_axis_angle<'py>(&self, py: Python<'py>) -> PyResult<(Arr1<'py>, f64)> {
        self.only("as_axis_angle")?;
        let (a, th) = self.q[0].to_axis_angle();
        Ok((super::arr1(py, a.as_slice()), th))
    }
    /// (theta, eta, phi) of one rotation: angle and spherical axis, the paper's eq. (3').
    ///
    /// >>> import posekit
    /// >>> round(posekit.Rotation.from_spherical(0.5, 0.2, 0.1).as_spherical()[0], 12)
    /// 0.5
    fn as_spherical(&self) -> PyResult<(f64, f64, f64)> {
        use pose_core::rotation::{AxisAngleSpherical, Parametrization};
        let s = AxisAngleSpherical::from_rotation(&self.only("as_spherical")?);
        Ok((s.theta, s.eta, s.phi))
    }
    /// The angles in radians: a float, or an array (N,) for a stack.
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_rotvec([[0, 0, 0.5], [0.25, 0, 0]]).magnitude().round(12).tolist()
    /// [0.5, 0.25]
    fn magnitude<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        if self.single {
            return Ok(self.q[0].angle().into_pyobject(py)?.into_any());
        }
        Ok(self.map_out(py, &[], |q| [q.angle()])?.into_any())
    }
    /// Turns vectors with numpy's broadcasting, as scipy: one rotation turns (3,) or every row
    /// of (..., 3); a stack of N turns one vector ((3,) or (1, 3)) by each, or row i of (N, 3)
    /// by rotation i; a stack of one turns every row. ``inverse=True`` applies the inverses.
    ///
    /// >>> import posekit
    /// >>> r = posekit.Rotation.from_rotvec([0, 0, 1.5707963267948966])
    /// >>> r.apply([1, 0, 0]).round(12).tolist(), r.apply([0, 1, 0], inverse=True).round(12).tolist()
    /// ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0])
    #[pyo3(signature = (vectors, inverse=false))]
    fn apply<'py>(
        &self,
        py: Python<'py>,
        vectors: &Bound<'py, PyAny>,
        inverse: bool,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let k = self.q.len();
        let single = self.single;
        let mats: Vec<Matrix3<f64>> =
            self.q.iter().map(|q| if inverse { q.to_matrix().transpose() } else { q.to_matrix() }).collect();
        with_floats(vectors, "vectors", |d, shape| {
            if shape.last() != Some(&3) || (!single && shape.len() > 2) {
                return Err(verr(format!(
                    "vectors: Expected input of shape (3,) or (N, 3){}, got {shape:?}",
                    if single { " or (..., 3)" } else { "" }
                )));
            }
            let n = d.len() / 3;
            // The broadcast batch shape of the rotations' (() or (k,)) and the vectors'.
            let vbatch = &shape[..shape.len() - 1];
            let out_shape: Vec<usize> = if single {
                vbatch.to_vec()
            } else {
                match vbatch {
                    [] => vec![k],
                    [m] if *m == k || *m == 1 => vec![k],
                    [m] if k == 1 => vec![*m],
                    [m] => {
                        return Err(verr(format!(
                            "vectors: Cannot broadcast {m} vectors against a stack of {k} rotations (expected {k} or one)"
                        )))
                    }
                    _ => unreachable!(),
                }
            };
            let m_out: usize =
                out_shape.iter().product::<usize>().max(if out_shape.is_empty() { 1 } else { 0 });
            let arr = empty(py, 3 * m_out)?;
            {
                let mut w = arr.readwrite();
                let out = w.as_slice_mut().map_err(|e| verr(e.to_string()))?;
                let turn = |m: &Matrix3<f64>, c: &[f64], o: &mut [f64]| {
                    let q = m * Vector3::new(c[0], c[1], c[2]);
                    o.copy_from_slice(q.as_slice());
                };
                if single || k == 1 {
                    // One rotation over many rows: a tight loop over exact chunks; on every
                    // core above 32768 rows (numpy's matmul, which scipy calls, is threaded too).
                    let r = &mats[0];
                    let block = |(c, o): (&[f64], &mut [f64])| {
                        for (c, o) in c.chunks_exact(3).zip(o.chunks_exact_mut(3)) {
                            turn(r, c, o);
                        }
                    };
                    if n >= 1 << 15 {
                        use rayon::prelude::*;
                        py.detach(|| {
                            d.par_chunks(3 * 4096).zip(out.par_chunks_mut(3 * 4096)).for_each(block)
                        });
                    } else if n == m_out {
                        block((d, out));
                    } else {
                        // A stack of one turning one vector (1, 3) or (3,): one row.
                        turn(r, &d[..3], &mut out[..3]);
                    }
                } else {
                    for (i, (m, o)) in mats.iter().zip(out.chunks_exact_mut(3)).enumerate() {
                        turn(m, &d[if n == 1 { 0 } else { 3 * i }..][..3], o);
                    }
                }
            }
            let mut shape = out_shape;
            shape.push(3);
            arr.reshape(shape)
        })
    }
    /// The inverse rotations (the conjugate quaternions, as scipy).
    ///
    /// >>> import posekit
    /// >>> r = posekit.Rotation.from_rotvec([0.1, 0.2, 0.3])
    /// >>> (r * r.inv()).magnitude() < 1e-15
    /// True
    fn inv(&self) -> Self {
        Self::build_q(self.q.iter().map(|q| q.conjugate()).collect(), self.single)
    }
    /// The ``n``-th power: the rotation scaled along its geodesic, ``exp(n log R)`` (``n = -1``
    /// the inverse, ``0`` the identity, 0.5 the half rotation), element-wise on a stack, as
    /// scipy's ``__pow__`` (``modulus`` must be None).
    ///
    /// >>> import posekit
    /// >>> (posekit.Rotation.from_rotvec([0, 0, 0.6]) ** 0.5).as_rotvec().round(12).tolist()
    /// [0.0, 0.0, 0.3]
    fn __pow__(&self, n: &Bound<'_, PyAny>, modulus: &Bound<'_, PyAny>) -> PyResult<Self> {
        if !modulus.is_none() {
            return Err(verr("modulus not supported".into()));
        }
        let (t, shape) = floats(n, "n")?;
        if !(shape.is_empty() || shape == [1]) {
            return Err(verr("n: Array exponent must be a scalar".into()));
        }
        let q = self.q.iter().map(|q| q.powf(t[0]).map_err(|e| err("n", e))).collect::<PyResult<Vec<_>>>()?;
        Ok(Self::build_q(q, self.single))
    }
    /// Spherical linear interpolation from this rotation (t = 0) to ``other`` (t = 1) along the
    /// shorter arc, at constant angular speed; ``t`` a float (one rotation) or an array (a stack).
    /// For scipy's keyframe form see ``posekit.Slerp``.
    ///
    /// >>> import posekit
    /// >>> a, b = posekit.Rotation.identity(), posekit.Rotation.from_rotvec([0, 0, 1.0])
    /// >>> a.slerp(b, 0.25).as_rotvec().round(12).tolist()
    /// [0.0, 0.0, 0.25]
    fn slerp(&self, other: &Rotation, t: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (a, b) = (self.only("slerp")?, other.only("slerp")?);
        let (ts, n) = items(t, "t", &[])?;
        let rs = ts.iter().map(|t| a.slerp(&b, *t).map_err(|e| err("t", e))).collect::<PyResult<Vec<_>>>()?;
        Ok(Self::build(rs, n.is_none()))
    }
    /// Normalised linear interpolation of the quaternions: the same path as slerp, not at
    /// constant speed (at most 0.0041 rad from slerp for rotations 1 rad apart), and cheaper.
    ///
    /// >>> import posekit
    /// >>> a, b = posekit.Rotation.identity(), posekit.Rotation.from_rotvec([0, 0, 1.0])
    /// >>> a.nlerp(b, 0.5).as_rotvec().round(12).tolist()
    /// [0.0, 0.0, 0.5]
    fn nlerp(&self, other: &Rotation, t: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (a, b) = (self.only("nlerp")?, other.only("nlerp")?);
        let (ts, n) = items(t, "t", &[])?;
        let rs = ts.iter().map(|t| a.nlerp(&b, *t).map_err(|e| err("t", e))).collect::<PyResult<Vec<_>>>()?;
        Ok(Self::build(rs, n.is_none()))
    }
    /// The weighted mean of a stack: ``method="chordal"`` (scipy's: the rotation minimising
    /// ``sum w_i |R - R_i|_F^2``, the top eigenvector of ``sum w q q^T``) or ``"geodesic"`` (the
    /// Karcher mean, minimising ``sum w_i angle(R, R_i)^2``, by Newton steps on SO(3)). Weights
    /// (N,) finite and >= 0. A mean that is not unique (two rotations 180 degrees apart)
    /// raises SolveError.
    ///
    /// >>> import posekit
    /// >>> r = posekit.Rotation.from_rotvec([[0, 0, 0.1], [0, 0, 0.2], [0, 0, 0.6]])
    /// >>> r.mean().as_rotvec().round(3).tolist(), r.mean(method="geodesic").as_rotvec().round(12).tolist()
    /// ([0.0, 0.0, 0.299], [0.0, 0.0, 0.3])
    #[pyo3(signature = (weights=None, method="chordal"))]
    fn mean(&self, weights: Option<&Bound<'_, PyAny>>, method: &str) -> PyResult<Self> {
        let w = weights.map(|w| vec1d(w, "weights")).transpose()?;
        let rs = self.rotations();
        let r = match method {
            "chordal" => chordal_mean(&rs, w.as_deref()),
            "geodesic" => geodesic_mean(&rs, w.as_deref()),
            _ => return Err(verr(format!("method: expected \"chordal\" or \"geodesic\", got {method:?}"))),
        };
        Ok(Self::one(r.map_err(|e| err("mean", e))?))
    }
    /// Whether two rotations (or stacks, element by element, or one against a stack) are within
    /// ``atol`` of each other: radians (default 1e-8, scipy's), or degrees with ``degrees=True``.
    ///
    /// >>> import posekit
    /// >>> posekit.Rotation.from_rotvec([0, 0, 1e-10]).approx_equal(posekit.Rotation.identity())
    /// True
    #[pyo3(signature = (other, atol=None, degrees=false))]
    fn approx_equal<'py>(
        &self,
        py: Python<'py>,
        other: &Rotation,
        atol: Option<f64>,
        degrees: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let tol = match atol {
            None => {
                if degrees {
                    let w = py.import("warnings")?;
                    w.call_method1(
                        "warn",
                        (
                            "atol must be set to use the degrees flag, defaulting to 1e-8 radians.",
                            py.get_type::<PyUserWarning>(),
                            2,
                        ),
                    )?;
                }
                1e-8
            }
            Some(a) if degrees => a.to_radians(),
            Some(a) => a,
        };
        let p = self.pairs(other, |a, b| a.angle_to(&b))?;
        if p.single {
            return Ok((p.values[0] <= tol).into_pyobject(py)?.to_owned().into_any());
        }
        let v: Vec<bool> = p.values.iter().map(|x| *x <= tol).collect();
        Ok(numpy::PyArray1::from_vec(py, v).into_any())
    }
    fn __mul__(&self, other: &Rotation) -> PyResult<Self> {
        // (The core's product keeps the norm at 1: scipy's test_multiplication_stability.)
        let p = self.pairs(other, |a, b| a * b)?;
        Ok(Self::build_q(p.values, p.single))
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.extract::<Rotation>().is_ok_and(|o| {
            o.single == self.single
                && o.q.len() == self.q.len()
                && o.q.iter().zip(&self.q).all(|(a, b)| a.canonical() == b.canonical())
        })
    }
    fn __repr__(&self) -> String {
        let q = |q: &UnitQuaternion<f64>| {
            let q = q.xyzw();
            format!("[{}, {}, {}, {}]", q[0], q[1], q[2], q[3])
        };
        if self.single {
            format!("Rotation.from_quat({})", q(&self.q[0]))
        } else {
            format!("Rotation.from_quat([{}])", self.q.iter().map(q).collect::<Vec<_>>().join(", "))
        }
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let f = py.import("posekit._posekit")?.getattr("Rotation")?.getattr("_from_raw_quat")?;
        Ok((
            f,
            PyTuple::new(
                py,
                [
                    self.as_quat(py, false, false)?.into_any(),
                    self.single.into_pyobject(py)?.to_owned().into_any(),
                ],
            )?,
        ))
    }
    /// Unpickling: the stored quaternions back bit for bit (no normalisation).
    #[staticmethod]
    fn _from_raw_quat(quat: &Bound<'_, PyAny>, single: bool) -> PyResult<Self> {
        let (d, n) = items(quat, "quat", &[4])?;
        let q: Vec<UnitQuaternion<f64>> =
            d.chunks(4).map(|c| UnitQuaternion::new_unchecked(c[3], c[0], c[1], c[2])).collect();
        if q.is_empty() || n.is_some() == single {
            return Err(verr("quat: not a pickled Rotation".into()));
        }
        Ok(Self::build_q(q, single))
    }
}

/// The length of a stack from scipy's ``num`` or ``shape`` (an int or a 1-tuple; posekit's
/// stacks are one-dimensional): None for a single rotation.
fn stack_len(num: Option<usize>, shape: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    match (num, shape) {
        (Some(_), Some(_)) => Err(verr("num, shape: give one of them".into())),
        (n, None) => Ok(n),
        (None, Some(s)) => {
            if let Ok(n) = s.extract::<usize>() {
                return Ok(Some(n));
            }
            let t: Vec<usize> = s.extract().map_err(|_| verr("shape: an int or a tuple of ints".into()))?;
            match t.as_slice() {
                [] => Ok(None),
                [n] => Ok(Some(*n)),
                _ => Err(verr(format!(
                    "shape: posekit's rotation stacks are one-dimensional, got {t:?} (reshape the result of as_quat/as_matrix instead)"
                ))),
            }
        }
    }
}

/// Iterating over a stack gives its rotations one at a time.
#[pyclass(module = "posekit")]
pub(crate) struct RotationIter {
    q: Vec<UnitQuaternion<f64>>,
    next: usize,
}

#[pymethods]
impl RotationIter {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }
    fn __next__(&mut self) -> Option<Rotation> {
        let q = self.q.get(self.next).copied()?;
        self.next += 1;
        Some(Rotation::one_q(q))
    }
}

/// Element-wise results of a binary operation with scipy's broadcasting.
struct Pairs<V> {
    values: Vec<V>,
    single: bool,
}

impl Rotation {
    fn pairs<V>(
        &self,
        other: &Rotation,
        f: impl Fn(UnitQuaternion<f64>, UnitQuaternion<f64>) -> V,
    ) -> PyResult<Pairs<V>> {
        let (n, m) = (self.q.len(), other.q.len());
        // numpy's broadcasting of the stacks' shapes: () and (k,) with anything, (1,) with (k,).
        let broadcast = self.single || other.single || n == m || n == 1 || m == 1;
        if !broadcast {
            return Err(verr(format!(
                "stacks of {n} and {m} rotations: expected equal lengths, a single rotation or a stack of one"
            )));
        }
        let at = |r: &Rotation, i: usize| r.q[if r.single || r.q.len() == 1 { 0 } else { i }];
        let k = if self.single {
            m
        } else if other.single {
            n
        } else {
            n.max(m)
        };
        let values = (0..k).map(|i| f(at(self, i), at(other, i))).collect();
        Ok(Pairs { values, single: self.single && other.single })
    }
}

/// scipy's ``Slerp``: spherical linear interpolation between key rotations at increasing
/// ``times``; calling it with times in ``[times[0], times[-1]]`` returns the interpolated
/// rotations (one for a float, a stack for an array).
///
/// >>> import posekit
/// >>> keys = posekit.Rotation.from_rotvec([[0, 0, 0], [0, 0, 1.0], [0, 1.0, 1.0]])
/// >>> s = posekit.Slerp([0.0, 1.0, 3.0], keys)
/// >>> s(0.5).as_rotvec().round(12).tolist(), len(s([0.0, 2.0, 3.0]))
/// ([0.0, 0.0, 0.5], 3)
#[pyclass(module = "posekit", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct Slerp {
    times: Vec<f64>,
    keys: Vec<CoreRotation<f64>>,
}

#[pymethods]
impl Slerp {
    #[new]
    fn new(times: &Bound<'_, PyAny>, rotations: &Rotation) -> PyResult<Self> {
        let t = vec1d(times, "times")?;
        if rotations.single {
            return Err(verr("rotations: a stack of key rotations is needed, not a single one".into()));
        }
        Keyframes::new(&t, &rotations.rotations()).map_err(|e| err("Slerp", e))?;
        Ok(Self { times: t, keys: rotations.rotations() })
    }
    fn __call__(&self, times: &Bound<'_, PyAny>) -> PyResult<Rotation> {
        let (ts, n) = items(times, "times", &[])?;
        let k = Keyframes::new(&self.times, &self.keys).map_err(|e| err("Slerp", e))?;
        let out = ts
            .iter()
            .map(|t| {
                k.slerp(*t).map_err(|e| {
                    err(
                        &format!(
                            "times ({t}; keys {} .. {})",
                            self.times[0],
                            self.times[self.times.len() - 1]
                        ),
                        e,
                    )
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(Rotation::build(out, n.is_none()))
    }
}

/// The Catmull-Rom spline on SO(3) through key rotations at uniform spacing (the cumulative form
/// of Kim, Kim & Shin 1995), at parameters ``s`` in ``[0, len(keys) - 1]`` (``s = i`` is key i;
/// outside is clamped): C1, through every key, exact for a constant-rate rotation. A float
/// gives one rotation, an array a stack.
///
/// >>> import numpy as np, posekit
/// >>> keys = posekit.Rotation.from_rotvec([[0, 0, 0], [0, 0, 0.4], [0, 0, 0.8], [0, 0, 1.2]])
/// >>> posekit.catmull_rom(keys, 1.5).as_rotvec().round(12).tolist()
/// [0.0, 0.0, 0.6]
#[pyfunction]
pub(crate) fn catmull_rom(keys: &Rotation, s: &Bound<'_, PyAny>) -> PyResult<Rotation> {
    let (ss, n) = items(s, "s", &[])?;
    let ks = keys.rotations();
    let out = ss
        .iter()
        .map(|s| core_catmull_rom(&ks, *s).map_err(|e| err("catmull_rom", e)))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(Rotation::build(out, n.is_none()))
}

/// scipy's ``RotationSpline``: rotations at increasing ``times`` interpolated with continuous
/// angular rate and acceleration (a cubic in the rotation vector on each segment, the core's
/// ``rotation::spline``). Calling it with times returns the rotations (``order=0``), the angular
/// rates (``order=1``, (3,) or (N, 3)) or the angular accelerations (``order=2``); beyond the
/// key times the end segments are extrapolated, as scipy's.
///
/// >>> import posekit
/// >>> keys = posekit.Rotation.from_rotvec([[0, 0, 0], [0, 0, 0.3], [0, 0, 0.6], [0, 0, 0.9]])
/// >>> s = posekit.RotationSpline([0.0, 1.0, 2.0, 3.0], keys)
/// >>> s(1.5).as_rotvec().round(12).tolist(), s(1.5, 1).round(12).tolist()
/// ([0.0, 0.0, 0.45], [0.0, 0.0, 0.3])
#[pyclass(module = "posekit", frozen)]
pub(crate) struct RotationSpline {
    inner: CoreSpline<f64>,
}

#[pymethods]
impl RotationSpline {
    #[new]
    fn new(times: &Bound<'_, PyAny>, rotations: &Rotation) -> PyResult<Self> {
        if rotations.single {
            return Err(verr("rotations: a stack of key rotations is needed, not a single one".into()));
        }
        let t = vec1d(times, "times")?;
        if t.len() != rotations.q.len() {
            return Err(verr(format!(
                "times: {} times for {} rotations (expected as many)",
                t.len(),
                rotations.q.len()
            )));
        }
        Ok(Self { inner: CoreSpline::new(&t, &rotations.rotations()).map_err(|e| err("RotationSpline", e))? })
    }
    #[pyo3(signature = (times, order=0))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        times: &Bound<'py, PyAny>,
        order: i64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (ts, n) = items(times, "times", &[])?;
        match order {
            0 => {
                let rs = ts
                    .iter()
                    .map(|t| self.inner.rotation(*t).map_err(|e| err("times", e)))
                    .collect::<PyResult<Vec<_>>>()?;
                Ok(Rotation::build(rs, n.is_none()).into_pyobject(py)?.into_any())
            }
            1 | 2 => {
                let out = empty(py, 3 * ts.len())?;
                {
                    let mut w = out.readwrite();
                    let o = w.as_slice_mut().map_err(|e| verr(e.to_string()))?;
                    for (t, o) in ts.iter().zip(o.chunks_exact_mut(3)) {
                        let v = if order == 1 {
                            self.inner.angular_rate(*t)
                        } else {
                            self.inner.angular_acceleration(*t)
                        }
                        .map_err(|e| err("times", e))?;
                        o.copy_from_slice(v.as_slice());
                    }
                }
                let shape = if n.is_none() { vec![3] } else { vec![ts.len(), 3] };
                Ok(out.reshape(shape)?.into_any())
            }
            _ => Err(verr(format!("order: must be 0, 1 or 2, got {order}"))),
        }
    }
}
