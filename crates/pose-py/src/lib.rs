//! The `posekit` Python module: thin bindings over pose-core (docs/contracts.md, "The Python module").
//!
//! Nothing here computes a pose: arguments are converted (float32 or float64 numpy arrays of
//! any memory order, checked for shape), the core is called, and its result is wrapped. Every
//! core error becomes a `ValueError` naming the argument or the reason.

use nalgebra::{Matrix3, Matrix3x4, Matrix4, Matrix6, Vector2, Vector3, Vector6};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods, ToPyArray,
};
use pose_core::calib::{calibrate, CalibrationOptions, LensModel, View};
use pose_core::camera::presets::preset;
use pose_core::camera::{Camera as CoreCamera, Distortion, DistortionModel, Intrinsics};
use pose_core::refine::{Acceptance, Options};
use pose_core::solve::{
    loss_px, normalize_pixels, p3p_pixels, ransac_options_px, refine_pnp_pixels, softposit_pixels,
    solve_planar_pixels, solve_pnp_pixels, solve_pnp_ransac_pixels, Method, PoseEstimate,
    DEFAULT_RANSAC_THRESHOLD_PX,
};
use pose_core::{Error, EulerSequence, Rotation as CoreRotation, Se3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;

mod lie;
mod rotation;
use rotation::{Rotation, RotationSpline, Slerp};

type Arr1<'py> = Bound<'py, PyArray1<f64>>;
type Arr2<'py> = Bound<'py, PyArray2<f64>>;

pyo3::create_exception!(
    posekit,
    SolveError,
    PyValueError,
    "The input was well formed but no pose could be found: a degenerate scene, a singular system, \
     no convergence, no consensus, points behind the camera, or no pose that fits the points (an \
     RMS error above the acceptance limit). A subclass of ValueError."
);

/// A core error as a Python exception: `SolveError` (a ValueError) when the data admit no pose,
/// plain `ValueError` when an argument is wrong.
/// The core's error as a Python exception: SolveError where the data admit no pose
/// (`Error::is_solve_failure`), ValueError otherwise; `.kind` is the core's `Error::kind`.
fn err(what: &str, e: Error) -> PyErr {
    let msg = format!("{what}: {e}");
    let exc = if e.is_solve_failure() { SolveError::new_err(msg) } else { PyValueError::new_err(msg) };
    Python::attach(|py| {
        // Setting an attribute on a fresh exception object cannot fail short of memory
        // exhaustion; the message stands either way.
        let _ = exc.value(py).setattr("kind", e.kind());
    });
    exc
}

fn verr(msg: String) -> PyErr {
    PyValueError::new_err(msg)
}

/// A float array of shape (N, C) as rows of f64, from float32 or float64 numpy arrays of any
/// memory order (lists too, through numpy).
fn rows<const C: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; C]>> {
    fn take<T: numpy::Element + Copy + Into<f64>, const C: usize>(
        a: &PyReadonlyArray2<'_, T>,
        name: &str,
    ) -> PyResult<Vec<[f64; C]>> {
        let v = a.as_array();
        if v.ncols() != C {
            return Err(verr(format!("{name}: expected shape (N, {C}), got {:?}", v.shape())));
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
            return Err(verr(format!("{name}: expected a 2-D array of shape (N, {C}), got shape {shape:?}")));
        }
        return Err(verr(format!("{name}: expected a float32 or float64 array, got dtype {}", arr.dtype())));
    }
    // Lists and other sequences: through numpy.asarray.
    let np = obj.py().import("numpy")?;
    let a = np
        .call_method1("asarray", (obj, "float64"))
        .map_err(|_| verr(format!("{name}: not convertible to a float array")))?;
    match a.extract::<PyReadonlyArray2<'_, f64>>() {
        Ok(a) => take(&a, name),
        Err(_) => Err(verr(format!("{name}: expected shape (N, {C})"))),
    }
}

fn vec1(obj: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<Vec<f64>> {
    let np = obj.py().import("numpy")?;
    let a = np
        .call_method1("asarray", (obj, "float64"))
        .map_err(|_| verr(format!("{name}: not a float array")))?;
    let a = a.call_method1("reshape", (-1,))?;
    let a: PyReadonlyArray1<'_, f64> = a.extract().map_err(|_| verr(format!("{name}: not a float array")))?;
    let v = a.as_array().to_vec();
    if len > 0 && v.len() != len {
        return Err(verr(format!("{name}: expected {len} values, got {}", v.len())));
    }
    Ok(v)
}

fn mat3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    let r = rows::<3>(obj, name)?;
    if r.len() != 3 {
        return Err(verr(format!("{name}: expected a 3x3 matrix")));
    }
    Ok(Matrix3::from_fn(|i, j| r[i][j]))
}

/// [`rows`] as nalgebra vectors (the same memory layout: the map reuses the buffer).
fn vectors<const C: usize>(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<nalgebra::SVector<f64, C>>> {
    Ok(rows::<C>(obj, name)?.into_iter().map(nalgebra::SVector::from).collect())
}

/// A nalgebra matrix as a numpy array of the same shape (nalgebra stores columns first, numpy
/// rows: the one place the order is turned).
fn mat_out<'py, R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    numpy::ndarray::Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn arr1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    v.to_pyarray(py)
}

fn seq(name: &str) -> PyResult<EulerSequence> {
    EulerSequence::parse(name).map_err(|e| err("seq", e))
}

// ---------------------------------------------------------------------------------------------
// Camera

/// A pinhole camera with lens distortion (pixels; OpenCV's pixel-centre convention).
///
/// ``dist`` is OpenCV's ``(k1, k2, p1, p2[, k3])`` for ``model="brown"`` (the default), or the
/// thesis' ``k1, k2, ...`` of ``L(r) = 1 + k1 r + k2 r^2 + ...`` (pixels) for
/// ``model="polynomial"`` (``posekit.DISTORTION_MODELS``).
///
/// >>> import posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240, dist=[-0.2, 0.05, 0, 0])
/// >>> float(cam.K[0, 0]), cam.model
/// (800.0, 'brown')
#[pyclass(module = "posekit", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
struct Camera {
    inner: CoreCamera<f64>,
}

impl Camera {
    fn dist_vec(&self) -> Vec<f64> {
        self.inner.distortion.coefficients().to_vec()
    }
    fn model(&self) -> &'static str {
        self.inner.distortion.model().name()
    }
}

#[allow(clippy::too_many_arguments)]
fn make_camera(
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    skew: f64,
    dist: Option<Vec<f64>>,
    model: Option<&str>,
    size: Option<(u32, u32)>,
) -> PyResult<CoreCamera<f64>> {
    let k = Intrinsics::with_skew(fx, fy, cx, cy, skew).map_err(|e| err("camera", e))?;
    let model =
        model.map_or(Ok(DistortionModel::default()), DistortionModel::parse).map_err(|e| err("model", e))?;
    let distortion =
        Distortion::from_coefficients(model, dist.as_deref().unwrap_or(&[])).map_err(|e| err("dist", e))?;
    Ok(CoreCamera { intrinsics: k, distortion, size })
}

#[pymethods]
impl Camera {
    #[new]
    #[pyo3(signature = (fx, fy, cx, cy, skew=0.0, dist=None, model=None, width=None, height=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        fx: f64,
        fy: f64,
        cx: f64,
        cy: f64,
        skew: f64,
        dist: Option<&Bound<'_, PyAny>>,
        model: Option<&str>,
        width: Option<u32>,
        height: Option<u32>,
    ) -> PyResult<Self> {
        let d = dist.map(|d| vec1(d, "dist", 0)).transpose()?;
        let size = match (width, height) {
            (Some(w), Some(h)) => Some((w, h)),
            (None, None) => None,
            _ => return Err(verr("width and height: give both or neither".into())),
        };
        Ok(Self { inner: make_camera(fx, fy, cx, cy, skew, d, model, size)? })
    }
    /// The 3x3 intrinsic matrix.
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_out(py, &self.inner.intrinsics.matrix())
    }
    #[getter]
    fn fx(&self) -> f64 {
        self.inner.intrinsics.fx
    }
    #[getter]
    fn fy(&self) -> f64 {
        self.inner.intrinsics.fy
    }
    #[getter]
    fn cx(&self) -> f64 {
        self.inner.intrinsics.cx
    }
    #[getter]
    fn cy(&self) -> f64 {
        self.inner.intrinsics.cy
    }
    #[getter]
    fn skew(&self) -> f64 {
        self.inner.intrinsics.skew
    }
    /// The distortion coefficients (OpenCV order for "brown").
    #[getter]
    fn dist<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.dist_vec())
    }
    #[getter(model)]
    fn model_name(&self) -> &'static str {
        self.model()
    }
    #[getter]
    fn width(&self) -> Option<u32> {
        self.inner.size.map(|s| s.0)
    }
    #[getter]
    fn height(&self) -> Option<u32> {
        self.inner.size.map(|s| s.1)
    }
    /// Pixels of camera-frame points (N, 3) -> (N, 2); ValueError for a point behind the camera.
    fn project<'py>(
        &self,
        py: Python<'py>,
        points_cam: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = rows::<3>(points_cam, "points_cam")?;
        let mut out = Vec::with_capacity(p.len());
        for (i, r) in p.iter().enumerate() {
            let q =
                self.inner.project(&Vector3::new(r[0], r[1], r[2]), i).map_err(|e| err("points_cam", e))?;
            out.push(vec![q.x, q.y]);
        }
        PyArray2::from_vec2(py, &out).map_err(|e| verr(e.to_string()))
    }
    /// Normalized coordinates (distortion removed) of pixels (N, 2) -> (N, 2).
    fn unproject<'py>(
        &self,
        py: Python<'py>,
        pixels: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = vectors::<2>(pixels, "pixels")?;
        let m = normalize_pixels(&self.inner, &p).map_err(|e| err("pixels", e))?;
        let out: Vec<Vec<f64>> = m.iter().map(|v| vec![v.x, v.y]).collect();
        PyArray2::from_vec2(py, &out).map_err(|e| verr(e.to_string()))
    }
    fn __repr__(&self) -> String {
        let k = &self.inner.intrinsics;
        let size = self.inner.size.map(|(w, h)| format!(", width={w}, height={h}")).unwrap_or_default();
        format!(
            "Camera(fx={}, fy={}, cx={}, cy={}, skew={}, dist={:?}, model={:?}{size})",
            k.fx,
            k.fy,
            k.cx,
            k.cy,
            k.skew,
            self.dist_vec(),
            self.model()
        )
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let k = &self.inner.intrinsics;
        let cls = py.import("posekit._posekit")?.getattr("Camera")?;
        let d = if self.dist_vec().is_empty() {
            py.None().into_bound(py)
        } else {
            arr1(py, &self.dist_vec()).into_any()
        };
        let args = PyTuple::new(
            py,
            [
                k.fx.into_pyobject(py)?.into_any(),
                k.fy.into_pyobject(py)?.into_any(),
                k.cx.into_pyobject(py)?.into_any(),
                k.cy.into_pyobject(py)?.into_any(),
                k.skew.into_pyobject(py)?.into_any(),
                d,
                self.model().into_pyobject(py)?.into_any(),
                self.width().into_pyobject(py)?.into_any(),
                self.height().into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((cls, args))
    }
}

/// A camera of the thesis' devices ("ipod-touch-4", "iphone-4", "ipad-2"); another resolution of
/// a calibrated aspect ratio is scaled from the nearest calibration.
///
/// >>> import posekit
/// >>> posekit.camera_preset("ipad-2", 480, 360).fx
/// 589.141
#[pyfunction]
#[pyo3(signature = (name, width=None, height=None))]
fn camera_preset(name: &str, width: Option<u32>, height: Option<u32>) -> PyResult<Camera> {
    let size = match (width, height) {
        (Some(w), Some(h)) => Some((w, h)),
        (None, None) => None,
        _ => return Err(verr("width and height: give both or neither".into())),
    };
    Ok(Camera { inner: preset(name, size).map_err(|e| err("name", e))? })
}

/// A camera from the `camera` argument: a Camera, or a 3x3 K with `dist`.
fn camera_arg(camera: &Bound<'_, PyAny>, dist: Option<&Bound<'_, PyAny>>) -> PyResult<CoreCamera<f64>> {
    if let Ok(c) = camera.extract::<Camera>() {
        if dist.is_some_and(|d| !d.is_none()) {
            return Err(verr("dist: give it with a 3x3 K, not with a Camera (which has its own)".into()));
        }
        return Ok(c.inner);
    }
    let k = mat3(camera, "camera")
        .map_err(|_| verr("camera: expected a posekit.Camera or a 3x3 matrix K".into()))?;
    let intr = Intrinsics::from_matrix(&k).map_err(|e| err("camera", e))?;
    let d = match dist {
        Some(d) if !d.is_none() => Some(vec1(d, "dist", 0)?),
        _ => None,
    };
    make_camera(intr.fx, intr.fy, intr.cx, intr.cy, intr.skew, d, None, None)
}

// ---------------------------------------------------------------------------------------------
// Pose

/// A camera pose, world to camera: ``X_cam = R @ X_world + t`` (OpenCV's convention; the camera
/// centre in the world is ``-R.T @ t``).
///
/// >>> import numpy as np, posekit
/// >>> p = posekit.Pose(np.eye(3), [0.0, 0.0, 5.0])
/// >>> p.camera_center.tolist()
/// [-0.0, -0.0, -5.0]
#[pyclass(module = "posekit", frozen, from_py_object)]
#[derive(Clone)]
struct Pose {
    inner: Se3<f64>,
    rms_px: f64,
    iterations: usize,
    covariance: Option<Matrix6<f64>>,
    method: String,
}

impl Pose {
    fn from_estimate(e: &PoseEstimate<f64>) -> Self {
        Self {
            inner: e.pose,
            rms_px: e.rms_px,
            iterations: e.iterations,
            covariance: e.covariance,
            method: e.method.to_string(),
        }
    }
}

#[pymethods]
impl Pose {
    #[new]
    #[pyo3(signature = (R, t, rms_px=f64::NAN, iterations=0, covariance=None, method="user"))]
    #[allow(non_snake_case)]
    fn new(
        R: &Bound<'_, PyAny>,
        t: &Bound<'_, PyAny>,
        rms_px: f64,
        iterations: usize,
        covariance: Option<&Bound<'_, PyAny>>,
        method: &str,
    ) -> PyResult<Self> {
        let r = CoreRotation::try_from_matrix(&mat3(R, "R")?).map_err(|e| err("R", e))?;
        let tv = vec1(t, "t", 3)?;
        let cov = match covariance {
            Some(c) if !c.is_none() => {
                let v = vec1(c, "covariance", 36)?;
                Some(Matrix6::from_row_slice(&v))
            }
            _ => None,
        };
        Ok(Self {
            inner: Se3::new(r, Vector3::new(tv[0], tv[1], tv[2])),
            rms_px,
            iterations,
            covariance: cov,
            method: method.into(),
        })
    }
    /// Rotation matrix (3, 3), world to camera.
    #[getter(R)]
    fn r<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_out(py, self.inner.rotation.matrix())
    }
    /// Translation (3,): the world origin in camera coordinates.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.translation.as_slice())
    }
    /// The 4x4 homogeneous matrix [R t; 0 1].
    #[getter]
    fn matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_out(py, &self.inner.to_matrix())
    }
    /// Rotation vector (3,), OpenCV's rvec.
    #[getter]
    fn rvec<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.rotation.log().as_slice())
    }
    /// Unit quaternion of R: (x, y, z, w) like scipy, or (w, x, y, z) with scalar_first=True.
    #[pyo3(signature = (scalar_first=false))]
    fn quat<'py>(&self, py: Python<'py>, scalar_first: bool) -> Bound<'py, PyArray1<f64>> {
        let q = self.inner.rotation.to_quaternion();
        arr1(py, &if scalar_first { q.wxyz() } else { q.xyzw() })
    }
    /// Euler angles of R in a scipy sequence ("ZYX" intrinsic, "xyz" extrinsic); the first of the
    /// two solutions (scipy's).
    #[pyo3(signature = (seq, degrees=false))]
    fn euler<'py>(&self, py: Python<'py>, seq: &str, degrees: bool) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let e = self.inner.rotation.to_euler(self::seq(seq)?).solutions[0];
        let e = if degrees { e.map(f64::to_degrees) } else { e };
        Ok(arr1(py, &e))
    }
    /// The camera centre in world coordinates, -R.T @ t.
    #[getter]
    fn camera_center<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, self.inner.camera_center().as_slice())
    }
    /// RMS reprojection error in pixels (NaN for a pose made by hand).
    #[getter]
    fn rms_px(&self) -> f64 {
        self.rms_px
    }
    #[getter]
    fn iterations(&self) -> usize {
        self.iterations
    }
    /// The 6x6 covariance of [v; w] (left perturbation, translation first), or None.
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.covariance.map(|c| mat_out(py, &c))
    }
    #[getter]
    fn method(&self) -> &str {
        &self.method
    }
    /// The inverse motion (camera to world).
    fn inv(&self) -> Pose {
        Pose {
            inner: self.inner.inverse(),
            rms_px: f64::NAN,
            iterations: 0,
            covariance: None,
            method: "inverse".into(),
        }
    }
    /// R @ p + t for points (N, 3).
    fn transform<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p = rows::<3>(points, "points")?;
        let out: Vec<Vec<f64>> = p
            .iter()
            .map(|r| {
                let q = self.inner.transform_point(&Vector3::new(r[0], r[1], r[2]));
                vec![q.x, q.y, q.z]
            })
            .collect();
        PyArray2::from_vec2(py, &out).map_err(|e| verr(e.to_string()))
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.extract::<Pose>().is_ok_and(|o| o.inner == self.inner)
    }
    fn __repr__(&self) -> String {
        let r = self.inner.rotation.matrix();
        let t = self.inner.translation;
        format!(
            "Pose(R=[[{:.9}, {:.9}, {:.9}], [{:.9}, {:.9}, {:.9}], [{:.9}, {:.9}, {:.9}]], t=[{:.9}, {:.9}, {:.9}], rms_px={:.6}, method={:?})",
            r[(0, 0)], r[(0, 1)], r[(0, 2)], r[(1, 0)], r[(1, 1)], r[(1, 2)], r[(2, 0)], r[(2, 1)], r[(2, 2)], t.x, t.y, t.z, self.rms_px, self.method
        )
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let cls = py.import("posekit._posekit")?.getattr("Pose")?;
        let cov = match self.covariance {
            Some(c) => arr1(py, &(0..36).map(|k| c[(k / 6, k % 6)]).collect::<Vec<_>>()).into_any(),
            None => py.None().into_bound(py),
        };
        let args = PyTuple::new(
            py,
            [
                self.r(py).into_any(),
                self.t(py).into_any(),
                self.rms_px.into_pyobject(py)?.into_any(),
                self.iterations.into_pyobject(py)?.into_any(),
                cov,
                self.method.as_str().into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((cls, args))
    }
}

// ---------------------------------------------------------------------------------------------
// Solvers

fn options_from(
    kwargs: Option<&Bound<'_, pyo3::types::PyDict>>,
    cam: &CoreCamera<f64>,
) -> PyResult<Options<f64>> {
    use pose_core::refine::Loss;
    let mut o = Options::<f64>::default();
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            let bad = |_| verr(format!("{key}: expected a number"));
            match key.as_str() {
                "max_iterations" => {
                    o.max_iterations =
                        v.extract().map_err(|_| verr(format!("{key}: expected an int >= 0")))?
                }
                "huber_px" => {
                    o.loss = loss_px(cam, Loss::Huber(v.extract().map_err(bad)?)).map_err(|e| err(&key, e))?
                }
                "cauchy_px" => {
                    o.loss =
                        loss_px(cam, Loss::Cauchy(v.extract().map_err(bad)?)).map_err(|e| err(&key, e))?
                }
                "max_rms_angle" => {
                    o.acceptance = Acceptance::try_new(v.extract().map_err(bad)?, o.acceptance.max_rms_fraction)
                        .map_err(|e| err(&key, e))?
                }
                "max_rms_fraction" => {
                    o.acceptance = Acceptance::try_new(o.acceptance.max_rms_angle, v.extract().map_err(bad)?)
                        .map_err(|e| err(&key, e))?
                }
                other => {
                    return Err(verr(format!(
                        "{other}: unknown option (max_iterations, huber_px, cauchy_px, max_rms_angle, max_rms_fraction)"
                    )))
                }
            }
        }
    }
    Ok(o)
}

/// The pose of a camera from 3D points (N, 3) and their pixels (N, 2).
///
/// ``camera`` is a Camera or a 3x3 K (with ``dist``, OpenCV's coefficients). ``method`` is one of
/// "dlt", "posit", "posit-coplanar", "p3p", "epnp", "gn", "lm", "gn-fixed", "gn-fixed-pinv",
/// "lm-fixed", "lm-fixed-eigen" or "auto" (the default). ``initial`` (a Pose) is refined instead
/// of solving from scratch (OpenCV's ``useExtrinsicGuess``). ``options``: ``max_iterations``,
/// ``huber_px`` or ``cauchy_px`` (a robust loss and its scale in pixels), ``max_rms_angle`` and
/// ``max_rms_fraction`` (the acceptance test: a pose whose RMS error exceeds ``max_rms_angle``
/// times the focal length or ``max_rms_fraction`` of the pixels' spread is refused; defaults
/// in ``posekit.ACCEPTANCE``, the core's ``Acceptance``; ``float("inf")`` disables either). The
/// returned Pose maps world to camera: ``X_cam = R @ X_world + t``. Raises ValueError for a
/// bad argument and SolveError (a ValueError) when the points admit no pose, or no pose that
/// fits them.
///
/// >>> import numpy as np, posekit
/// >>> rng = np.random.default_rng(0)
/// >>> X = rng.uniform(-1, 1, (20, 3))
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> truth = posekit.Pose(posekit.Rotation.from_rotvec([0.1, 0.2, 0.0]).as_matrix(), [0, 0, 6])
/// >>> px = cam.project(truth.transform(X))
/// >>> p = posekit.solve_pnp(X, px, cam)
/// >>> bool(np.allclose(p.R, truth.R, atol=1e-9))
/// True
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None, method="auto", initial=None, **options))]
#[allow(clippy::too_many_arguments)]
fn solve_pnp(
    py: Python<'_>,
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
    method: &str,
    initial: Option<Pose>,
    options: Option<&Bound<'_, pyo3::types::PyDict>>,
) -> PyResult<Pose> {
    let p3 = vectors::<3>(points3d, "points3d")?;
    let p2 = vectors::<2>(points2d, "points2d")?;
    if p3.len() != p2.len() {
        return Err(verr(format!("points2d: {} points for {} 3D points", p2.len(), p3.len())));
    }
    let cam = camera_arg(camera, dist)?;
    let m = Method::parse(method).map_err(|e| err("method", e))?;
    let o = options_from(options, &cam)?;
    let e = match initial {
        // An initial pose is refined by the named iterative method ("auto": the default one).
        Some(start) => {
            let o = m.refinement_options(&o).map_err(|e| err("initial", e))?;
            py.detach(|| refine_pnp_pixels(&p3, &p2, &cam, &start.inner, &o))
        }
        None => py.detach(|| solve_pnp_pixels(&p3, &p2, &cam, m, &o)),
    }
    .map_err(|e| err("solve_pnp", e))?;
    Ok(Pose::from_estimate(&e))
}

/// Many frames at once, in parallel on every core (the GIL released): ``points3d`` and
/// ``points2d`` are lists of (N_i, 3) / (N_i, 2) arrays or (F, N, 3) / (F, N, 2) arrays. Returns
/// a list of Pose (world to camera); with ``errors="none"`` a failed frame is None instead of
/// raising.
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> X = np.random.default_rng(2).uniform(-1, 1, (4, 30, 3))
/// >>> px = np.stack([cam.project(f + [0, 0, 4 + i]) for i, f in enumerate(X)])
/// >>> [round(float(p.t[2]), 9) for p in posekit.solve_pnp_batch(X, px, cam)]
/// [4.0, 5.0, 6.0, 7.0]
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None, method="auto", errors="raise"))]
fn solve_pnp_batch(
    py: Python<'_>,
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
    method: &str,
    errors: &str,
) -> PyResult<Vec<Option<Pose>>> {
    let frames3: Vec<Bound<'_, PyAny>> = points3d.try_iter()?.collect::<PyResult<_>>()?;
    let frames2: Vec<Bound<'_, PyAny>> = points2d.try_iter()?.collect::<PyResult<_>>()?;
    if frames3.len() != frames2.len() {
        return Err(verr(format!(
            "points2d: {} frames for {} frames of 3D points",
            frames2.len(),
            frames3.len()
        )));
    }
    let mut data = Vec::with_capacity(frames3.len());
    for (i, (a, b)) in frames3.iter().zip(&frames2).enumerate() {
        data.push((vectors::<3>(a, &format!("points3d[{i}]"))?, vectors::<2>(b, &format!("points2d[{i}]"))?));
    }
    let cam = camera_arg(camera, dist)?;
    let m = Method::parse(method).map_err(|e| err("method", e))?;
    let raise = match errors {
        "raise" => true,
        "none" => false,
        e => return Err(verr(format!("errors: expected 'raise' or 'none', got {e:?}"))),
    };
    let o = Options::default();
    let results: Vec<Result<PoseEstimate<f64>, Error>> =
        py.detach(|| data.par_iter().map(|(a, b)| solve_pnp_pixels(a, b, &cam, m, &o)).collect());
    let mut out = Vec::with_capacity(results.len());
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok(e) => out.push(Some(Pose::from_estimate(&e))),
            Err(e) if raise => return Err(err(&format!("frame {i}"), e)),
            Err(_) => out.push(None),
        }
    }
    Ok(out)
}

/// P3P RANSAC on 2D-3D correspondences with outliers, then the patent's solver on the inliers.
/// Returns (Pose, inlier_mask (N,) bool). ``threshold_px`` is the inlier distance in pixels;
/// ``max_trials``, ``confidence`` and ``min_inliers`` default to the core's RansacOptions. The
/// pose maps world to camera.
///
/// >>> import numpy as np, posekit
/// >>> rng = np.random.default_rng(1)
/// >>> X = rng.uniform(-1, 1, (50, 3))
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> px = cam.project(X + [0, 0, 6])
/// >>> px[:10] += rng.uniform(50, 100, (10, 2))
/// >>> pose, inliers = posekit.solve_pnp_ransac(X, px, cam, seed=3)
/// >>> int(inliers.sum()), bool(np.allclose(pose.t, [0, 0, 6], atol=1e-6))
/// (40, True)
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None, threshold_px=None, max_trials=None, confidence=None, min_inliers=None, seed=0, method="p3p"))]
#[allow(clippy::too_many_arguments)]
fn solve_pnp_ransac<'py>(
    py: Python<'py>,
    points3d: &Bound<'py, PyAny>,
    points2d: &Bound<'py, PyAny>,
    camera: &Bound<'py, PyAny>,
    dist: Option<&Bound<'py, PyAny>>,
    threshold_px: Option<f64>,
    max_trials: Option<usize>,
    confidence: Option<f64>,
    min_inliers: Option<usize>,
    seed: u64,
    method: &str,
) -> PyResult<(Pose, Bound<'py, PyArray1<bool>>)> {
    if method != "p3p" {
        return Err(verr(format!("method: RANSAC samples with 'p3p', got {method:?}")));
    }
    let p3 = vectors::<3>(points3d, "points3d")?;
    let p2 = vectors::<2>(points2d, "points2d")?;
    if p3.len() != p2.len() {
        return Err(verr(format!("points2d: {} points for {} 3D points", p2.len(), p3.len())));
    }
    let cam = camera_arg(camera, dist)?;
    let mut o = ransac_options_px(&cam, threshold_px.unwrap_or(DEFAULT_RANSAC_THRESHOLD_PX))
        .map_err(|e| err("threshold_px", e))?;
    if let Some(n) = max_trials {
        o.max_trials = n;
    }
    if let Some(c) = confidence {
        o.confidence = c;
    }
    if let Some(n) = min_inliers {
        o.min_inliers = n;
    }
    o.seed = seed;
    o.validate().map_err(|e| err("solve_pnp_ransac", e))?;
    let (e, mask) = py
        .detach(|| solve_pnp_ransac_pixels(&p3, &p2, &cam, &o, &Options::default()))
        .map_err(|e| err("solve_pnp_ransac", e))?;
    Ok((Pose::from_estimate(&e), mask.to_pyarray(py)))
}

/// Both poses of a planar target (points with Z = 0, or any common plane), best first, each
/// refined (IPPE, then the solver). A pose maps world to camera.
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> g = np.mgrid[0:4, 0:3].reshape(2, -1).T * 0.1
/// >>> X = np.c_[g, np.zeros(len(g))]
/// >>> truth = posekit.Pose(posekit.Rotation.from_rotvec([0.3, -0.2, 0.1]).as_matrix(), [-0.1, 0, 1])
/// >>> best, other = posekit.solve_pnp_planar(X, cam.project(truth.transform(X)), cam)
/// >>> bool(np.allclose(best.R, truth.R, atol=1e-9)), best.rms_px < other.rms_px
/// (True, True)
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None))]
fn solve_pnp_planar(
    py: Python<'_>,
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<Pose>> {
    let p3 = vectors::<3>(points3d, "points3d")?;
    let p2 = vectors::<2>(points2d, "points2d")?;
    let cam = camera_arg(camera, dist)?;
    let r = py
        .detach(|| solve_planar_pixels(&p3, &p2, &cam, &Options::default()))
        .map_err(|e| err("solve_pnp_planar", e))?;
    Ok(r.iter().map(Pose::from_estimate).collect())
}

/// Pose and correspondences from model points (M, 3) and unordered pixels (K, 2), SoftPOSIT.
/// ``initial`` is a Pose or a list of Poses to start from (default: the model centred on the
/// optical axis, ten model radii away). Returns (Pose, assignment) where assignment[j] is the
/// model index of pixel j, or -1 when it matched nothing (clutter).
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> X = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 0, 1], [0, 1, 1], [1, 1, 1.0]]) - 0.5
/// >>> truth = posekit.Pose(posekit.Rotation.from_rotvec([0.2, 0.3, 0.1]).as_matrix(), [0.1, -0.1, 8])
/// >>> order = np.random.default_rng(0).permutation(8)
/// >>> pose, assignment = posekit.softposit(X, cam.project(truth.transform(X))[order], cam)
/// >>> bool((assignment == order).all()), bool(np.allclose(pose.t, truth.t, atol=1e-3))
/// (True, True)
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, initial=None, dist=None))]
fn softposit<'py>(
    py: Python<'py>,
    points3d: &Bound<'py, PyAny>,
    points2d: &Bound<'py, PyAny>,
    camera: &Bound<'py, PyAny>,
    initial: Option<&Bound<'py, PyAny>>,
    dist: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Pose, Bound<'py, PyArray1<i64>>)> {
    let model = vectors::<3>(points3d, "points3d")?;
    let px = vectors::<2>(points2d, "points2d")?;
    let cam = camera_arg(camera, dist)?;
    let starts: Vec<Se3<f64>> = match initial {
        Some(i) if !i.is_none() => {
            if let Ok(p) = i.extract::<Pose>() {
                vec![p.inner]
            } else {
                let l =
                    i.try_iter().map_err(|_| verr("initial: expected a Pose or a list of Poses".into()))?;
                l.map(|x| {
                    x.and_then(|x| x.extract::<Pose>().map_err(Into::into))
                        .map(|p| p.inner)
                        .map_err(|_| verr("initial: expected Poses".into()))
                })
                .collect::<PyResult<_>>()?
            }
        }
        _ => vec![],
    };
    let (e, assign) =
        py.detach(|| softposit_pixels(&model, &px, &cam, &starts)).map_err(|e| err("softposit", e))?;
    let a: Vec<i64> = assign.iter().map(|c| c.map_or(-1, |c| c as i64)).collect();
    Ok((Pose::from_estimate(&e), a.to_pyarray(py)))
}

/// The rigid motion with target ≈ R @ source + t (Kabsch-Umeyama, weighted least squares): the
/// patent's 3D-3D case (claim 2), for a depth or stereo camera. ``rms_px`` holds the RMS
/// distance in the points' units.
///
/// >>> import numpy as np, posekit
/// >>> A = np.random.default_rng(3).normal(size=(10, 3))
/// >>> R = posekit.Rotation.from_rotvec([0, 0, np.pi / 2]).as_matrix()
/// >>> p = posekit.register_3d3d(A, A @ R.T + [1, 2, 3])
/// >>> bool(np.allclose(p.R, R)), np.round(p.t, 9).tolist()
/// (True, [1.0, 2.0, 3.0])
#[pyfunction]
#[pyo3(signature = (source, target, weights=None))]
fn register_3d3d(
    source: &Bound<'_, PyAny>,
    target: &Bound<'_, PyAny>,
    weights: Option<&Bound<'_, PyAny>>,
) -> PyResult<Pose> {
    let a = vectors::<3>(source, "source")?;
    let b = vectors::<3>(target, "target")?;
    let w = weights.filter(|w| !w.is_none()).map(|w| vec1(w, "weights", a.len())).transpose()?;
    let t = pose_core::register::register_3d3d(&a, &b, w.as_deref()).map_err(|e| err("register_3d3d", e))?;
    let rms = (a.iter().zip(&b).map(|(p, q)| (t.transform_point(p) - q).norm_squared()).sum::<f64>()
        / a.len() as f64)
        .sqrt();
    Ok(Pose { inner: t, rms_px: rms, iterations: 0, covariance: None, method: "kabsch".into() })
}

/// The 3x4 projection matrix P (pixels) from >= 6 correspondences in general position (thesis
/// 1.6.1, Hartley-normalized), scaled so that the last row's rotation part has unit norm.
///
/// >>> import numpy as np, posekit
/// >>> X = np.random.default_rng(4).uniform(-1, 1, (8, 3))
/// >>> K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])
/// >>> x = (X + [0, 0, 5]) @ K.T
/// >>> P = posekit.dlt_projection(X, x[:, :2] / x[:, 2:])
/// >>> K2, R, t = posekit.decompose_projection(P)
/// >>> bool(np.allclose(K2, K)), bool(np.allclose(R, np.eye(3))), np.round(t, 9).tolist()
/// (True, True, [0.0, 0.0, 5.0])
#[pyfunction]
fn dlt_projection<'py>(
    py: Python<'py>,
    points3d: &Bound<'py, PyAny>,
    points2d: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p3 = vectors::<3>(points3d, "points3d")?;
    let p2 = vectors::<2>(points2d, "points2d")?;
    let p = pose_core::dlt::dlt_projection(&p3, &p2).map_err(|e| err("dlt_projection", e))?;
    let rows: Vec<Vec<f64>> = (0..3).map(|i| (0..4).map(|j| p[(i, j)]).collect()).collect();
    PyArray2::from_vec2(py, &rows).map_err(|e| verr(e.to_string()))
}

/// Splits P = K [R | t] (RQ decomposition, positive focal lengths): returns (K, R, t) with the
/// pose world to camera.
///
/// >>> import numpy as np, posekit
/// >>> K = np.array([[800.0, 0, 320], [0, 790, 240], [0, 0, 1]])
/// >>> P = 2.0 * K @ np.c_[posekit.so3_exp([0.1, 0.2, 0.3]), [0.5, 0, 4]]
/// >>> K2, R, t = posekit.decompose_projection(P)
/// >>> bool(np.allclose(K2, K)), np.round(t, 12).tolist()
/// (True, [0.5, 0.0, 4.0])
#[pyfunction]
#[allow(non_snake_case)]
fn decompose_projection<'py>(
    py: Python<'py>,
    P: &Bound<'py, PyAny>,
) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr1<'py>)> {
    let r = rows::<4>(P, "P")?;
    if r.len() != 3 {
        return Err(verr("P: expected a 3x4 matrix".into()));
    }
    let p = Matrix3x4::from_fn(|i, j| r[i][j]);
    let (k, pose) = pose_core::dlt::decompose_projection(&p).map_err(|e| err("P", e))?;
    Ok((mat_out(py, &k.matrix()), mat_out(py, pose.rotation.matrix()), arr1(py, pose.translation.as_slice())))
}

// ---------------------------------------------------------------------------------------------
// Calibration

/// A camera calibration (Zhang's method): the camera, the per-view poses (camera_from_target,
/// as OpenCV's rvecs and tvecs), RMS errors in pixels and the parameters' standard deviations.
///
/// >>> import numpy as np, posekit
/// >>> g = np.mgrid[0:7, 0:5].reshape(2, -1).T * 0.04
/// >>> cam = posekit.Camera(600, 600, 320, 240)
/// >>> views = [posekit.Pose(posekit.Rotation.from_rotvec(r).as_matrix(), [-0.12, -0.08, 0.6])
/// ...          for r in ([0.3, 0.1, 0], [-0.2, 0.3, 0.1], [0.1, -0.35, -0.1])]
/// >>> c = posekit.calibrate_zhang([g] * 3, [cam.project(v.transform(np.c_[g, 0 * g[:, 0]])) for v in views], radial=0)
/// >>> round(c.camera.fx, 6), c.rvecs.shape, c.parameter_names[:2]
/// (600.0, (3, 3), ['fx', 'fy'])
#[pyclass(module = "posekit", frozen, from_py_object)]
#[derive(Clone)]
struct Calibration {
    camera: CoreCamera<f64>,
    rms_px: f64,
    poses: Vec<Se3<f64>>,
    per_view: Vec<f64>,
    std: Vec<f64>,
    names: Vec<String>,
}

#[pymethods]
impl Calibration {
    #[new]
    #[pyo3(signature = (camera, rms_px, rvecs, tvecs, per_view_rms, std, parameter_names))]
    fn new(
        camera: Camera,
        rms_px: f64,
        rvecs: &Bound<'_, PyAny>,
        tvecs: &Bound<'_, PyAny>,
        per_view_rms: Vec<f64>,
        std: Vec<f64>,
        parameter_names: Vec<String>,
    ) -> PyResult<Self> {
        let r = rows::<3>(rvecs, "rvecs")?;
        let t = rows::<3>(tvecs, "tvecs")?;
        let poses = r
            .iter()
            .zip(&t)
            .map(|(a, b)| {
                Ok(Se3::new(
                    CoreRotation::from_rotation_vector(&Vector3::new(a[0], a[1], a[2]))
                        .map_err(|e| err("rvecs", e))?,
                    Vector3::new(b[0], b[1], b[2]),
                ))
            })
            .collect::<PyResult<_>>()?;
        Ok(Self { camera: camera.inner, rms_px, poses, per_view: per_view_rms, std, names: parameter_names })
    }
    /// The calibrated camera.
    #[getter]
    fn camera(&self) -> Camera {
        Camera { inner: self.camera }
    }
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        mat_out(py, &self.camera.intrinsics.matrix())
    }
    #[getter]
    fn dist<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Camera { inner: self.camera }.dist(py)
    }
    #[getter]
    fn rms_px(&self) -> f64 {
        self.rms_px
    }
    /// Per view, rotation vectors (V, 3) of camera_from_target.
    #[getter]
    fn rvecs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<Vec<f64>> = self.poses.iter().map(|p| p.rotation.log().as_slice().to_vec()).collect();
        PyArray2::from_vec2(py, &v).map_err(|e| verr(e.to_string()))
    }
    #[getter]
    fn tvecs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<Vec<f64>> = self.poses.iter().map(|p| p.translation.as_slice().to_vec()).collect();
        PyArray2::from_vec2(py, &v).map_err(|e| verr(e.to_string()))
    }
    #[getter]
    fn per_view_rms<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.per_view)
    }
    /// Standard deviations of the parameters named in parameter_names.
    #[getter]
    fn std<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr1(py, &self.std)
    }
    #[getter]
    fn parameter_names(&self) -> Vec<String> {
        self.names.clone()
    }
    fn __repr__(&self) -> String {
        let k = &self.camera.intrinsics;
        format!("Calibration(fx={:.4}, fy={:.4}, cx={:.4}, cy={:.4}, skew={:.4}, dist={:?}, rms_px={:.6}, views={})", k.fx, k.fy, k.cx, k.cy, k.skew, Camera { inner: self.camera }.dist_vec(), self.rms_px, self.poses.len())
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .extract::<Calibration>()
            .is_ok_and(|o| o.camera == self.camera && o.poses == self.poses && o.rms_px == self.rms_px)
    }
    /// Unpickling: the poses as 12 numbers each (R row-major, then t), exactly.
    #[staticmethod]
    fn _from_state(
        camera: Camera,
        rms_px: f64,
        poses: Vec<f64>,
        per_view_rms: Vec<f64>,
        std: Vec<f64>,
        parameter_names: Vec<String>,
    ) -> PyResult<Self> {
        if poses.len() % 12 != 0 {
            return Err(verr("poses: expected 12 numbers per view".into()));
        }
        let poses = poses
            .chunks(12)
            .map(|c| {
                let r = CoreRotation::try_from_matrix(&Matrix3::from_row_slice(&c[..9]))
                    .map_err(|e| err("poses", e))?;
                Ok(Se3::new(r, Vector3::new(c[9], c[10], c[11])))
            })
            .collect::<PyResult<_>>()?;
        Ok(Self { camera: camera.inner, rms_px, poses, per_view: per_view_rms, std, names: parameter_names })
    }
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let cls = py.import("posekit._posekit")?.getattr("Calibration")?.getattr("_from_state")?;
        let flat: Vec<f64> = self
            .poses
            .iter()
            .flat_map(|p| {
                let m = p.rotation.matrix();
                let t = p.translation;
                [
                    m[(0, 0)],
                    m[(0, 1)],
                    m[(0, 2)],
                    m[(1, 0)],
                    m[(1, 1)],
                    m[(1, 2)],
                    m[(2, 0)],
                    m[(2, 1)],
                    m[(2, 2)],
                    t.x,
                    t.y,
                    t.z,
                ]
            })
            .collect();
        let args = PyTuple::new(
            py,
            [
                Camera { inner: self.camera }.into_pyobject(py)?.into_any(),
                self.rms_px.into_pyobject(py)?.into_any(),
                flat.into_pyobject(py)?.into_any(),
                self.per_view.clone().into_pyobject(py)?.into_any(),
                self.std.clone().into_pyobject(py)?.into_any(),
                self.names.clone().into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((cls, args))
    }
}

/// The views of a calibration: each view's target points ((N, 2), or (N, 3) with Z = 0) and
/// its pixels (N, 2).
type CalibrationViews = Vec<(Vec<Vector2<f64>>, Vec<Vector2<f64>>)>;

fn calibration_views(
    object_points: &Bound<'_, PyAny>,
    image_points: &Bound<'_, PyAny>,
) -> PyResult<CalibrationViews> {
    let objs: Vec<Bound<'_, PyAny>> = object_points.try_iter()?.collect::<PyResult<_>>()?;
    let imgs: Vec<Bound<'_, PyAny>> = image_points.try_iter()?.collect::<PyResult<_>>()?;
    if objs.len() != imgs.len() {
        return Err(verr(format!("image_points: {} views for {} object views", imgs.len(), objs.len())));
    }
    let mut data = vec![];
    for (i, (o, im)) in objs.iter().zip(&imgs).enumerate() {
        let name = format!("object_points[{i}]");
        let o2: Vec<Vector2<f64>> = match vectors::<2>(o, &name) {
            Ok(r) => r,
            Err(_) => {
                let r3 = rows::<3>(o, &name)?;
                if r3.iter().any(|r| r[2] != 0.0) {
                    return Err(verr(format!("{name}: a planar target needs Z = 0")));
                }
                r3.iter().map(|r| Vector2::new(r[0], r[1])).collect()
            }
        };
        data.push((o2, vectors::<2>(im, &format!("image_points[{i}]"))?));
    }
    Ok(data)
}

/// `calibrate_zhang`'s options (and `_time_calibrate`'s): the core's defaults (a `None` keeps
/// the core's choice) with these.
fn calibration_options(
    radial: Option<usize>,
    skew: Option<bool>,
    tangential: Option<bool>,
    model: Option<&str>,
) -> PyResult<CalibrationOptions<f64>> {
    let mut opt = CalibrationOptions::<f64>::default();
    opt.skew = skew.unwrap_or(opt.skew);
    let model = model.map(DistortionModel::parse).transpose().map_err(|e| err("model", e))?;
    opt.lens = LensModel::new(model, radial, tangential).map_err(|e| err("calibrate_zhang", e))?;
    Ok(opt)
}

/// Zhang's calibration from planar views: ``object_points`` a list of (M_i, 2) or (M_i, 3) with
/// Z = 0, ``image_points`` a list of (M_i, 2) pixels. ``radial`` k-coefficients (0-3; or the
/// thesis' polynomial's terms, 1-8, with ``model="polynomial"``), ``skew``, ``tangential``
/// (p1, p2); each left None is the core's default (Zhang's k1, k2, no skew, no tangential
/// terms, ``posekit.CALIBRATION_DEFAULTS``). Needs three views or more in different orientations.
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(700, 710, 330, 250, dist=[-0.1, 0.02, 0, 0])
/// >>> g = np.mgrid[0:8, 0:6].reshape(2, -1).T * 0.03
/// >>> obj = np.c_[g, np.zeros(len(g))]
/// >>> views = [posekit.Pose(posekit.Rotation.from_rotvec(r).as_matrix(), [-0.1, -0.07, 0.5])
/// ...          for r in ([0.3, 0.1, 0], [-0.2, 0.3, 0.1], [0.1, -0.35, -0.1], [0.25, 0.25, 0.2])]
/// >>> img = [cam.project(v.transform(obj)) for v in views]
/// >>> c = posekit.calibrate_zhang([g] * 4, img)
/// >>> np.round(c.K, 6).tolist(), c.rms_px < 1e-6
/// ([[700.0, 0.0, 330.0], [0.0, 710.0, 250.0], [0.0, 0.0, 1.0]], True)
#[pyfunction]
#[pyo3(signature = (object_points, image_points, radial=None, skew=None, tangential=None, model=None))]
fn calibrate_zhang(
    py: Python<'_>,
    object_points: &Bound<'_, PyAny>,
    image_points: &Bound<'_, PyAny>,
    radial: Option<usize>,
    skew: Option<bool>,
    tangential: Option<bool>,
    model: Option<&str>,
) -> PyResult<Calibration> {
    let data = calibration_views(object_points, image_points)?;
    let opt = calibration_options(radial, skew, tangential, model)?;
    let views: Vec<View<'_, f64>> = data.iter().map(|(o, i)| View { object: o, image: i }).collect();
    let c = py.detach(|| calibrate(&views, &opt)).map_err(|e| err("calibrate_zhang", e))?;
    Ok(Calibration {
        camera: c.camera,
        rms_px: c.rms_px,
        poses: c.poses,
        per_view: c.per_view_rms_px,
        std: c.std,
        names: c.parameter_names.iter().map(|s| s.to_string()).collect(),
    })
}

// ---------------------------------------------------------------------------------------------
// Lie groups

/// Every P3P pose of the first three points (``posekit.cv.solveP3P``): a list of Pose, best
/// fit first (over the 3 or 4 points given).
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None))]
fn _solve_p3p(
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<Pose>> {
    let p3 = vectors::<3>(points3d, "objectPoints")?;
    let p2 = vectors::<2>(points2d, "imagePoints")?;
    let cam = camera_arg(camera, dist)?;
    let r = p3p_pixels(&p3, &p2, &cam).map_err(|e| err("solveP3P", e))?;
    Ok(r.iter().map(Pose::from_estimate).collect())
}

/// ``posekit.cv.Rodrigues`` in one pass over the input: a rotation vector (3 values) gives
/// its matrix (3, 3) and OpenCV's Jacobian of it (3, 9); a 3x3 matrix its rotation vector (3,)
/// and the Jacobian of that (9, 3).
#[pyfunction]
fn _rodrigues<'py>(py: Python<'py>, src: &Bound<'py, PyAny>) -> PyResult<(Bound<'py, PyAny>, Arr2<'py>)> {
    use pose_core::rotation::so3::{exp_matrix_jacobian, log_matrix_jacobian};
    let v = vec1(src, "src", 0)?;
    match v.len() {
        3 => {
            let w = Vector3::new(v[0], v[1], v[2]);
            let r = CoreRotation::from_rotation_vector(&w).map_err(|e| err("src", e))?;
            let j = exp_matrix_jacobian(&w).map_err(|e| err("src", e))?;
            Ok((mat_out(py, r.matrix()).into_any(), mat_out(py, &j)))
        }
        9 => {
            let r = CoreRotation::try_from_matrix(&Matrix3::from_row_slice(&v)).map_err(|e| err("src", e))?;
            Ok((arr1(py, r.log().as_slice()).into_any(), mat_out(py, &log_matrix_jacobian(r.matrix()))))
        }
        n => Err(verr(format!("src: expected a rotation vector (3 values) or a 3x3 matrix, got {n} values"))),
    }
}

/// exp of so(3): rotation vector (3,) -> rotation matrix (3, 3) (Rodrigues).
///
/// >>> import numpy as np, posekit
/// >>> R = posekit.so3_exp([0, 0, np.pi / 2])
/// >>> np.round(R @ [1, 0, 0], 12).tolist()
/// [0.0, 1.0, 0.0]
/// >>> bool(np.allclose(posekit.so3_log(R), [0, 0, np.pi / 2]))
/// True
#[pyfunction]
fn so3_exp<'py>(py: Python<'py>, w: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v = vec1(w, "w", 3)?;
    let r = CoreRotation::from_rotation_vector(&Vector3::new(v[0], v[1], v[2])).map_err(|e| err("w", e))?;
    Ok(mat_out(py, r.matrix()))
}

/// log of SO(3): rotation matrix -> rotation vector with angle in [0, pi] (through the
/// quaternion, accurate near pi).
///
/// >>> import numpy as np, posekit
/// >>> np.round(posekit.so3_log(np.diag([1.0, -1.0, -1.0])), 12).tolist()
/// [3.14159265359, 0.0, 0.0]
#[pyfunction]
#[allow(non_snake_case)]
fn so3_log<'py>(py: Python<'py>, R: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let r = CoreRotation::try_from_matrix(&mat3(R, "R")?).map_err(|e| err("R", e))?;
    Ok(arr1(py, r.log().as_slice()))
}

/// exp of se(3): [v; w] (translation part first, the patent's d1..d6) -> 4x4 matrix.
///
/// >>> import numpy as np, posekit
/// >>> T = posekit.se3_exp([1, 0, 0, 0, 0, np.pi / 2])
/// >>> T.shape, bool(np.allclose(posekit.se3_log(T), [1, 0, 0, 0, 0, np.pi / 2]))
/// ((4, 4), True)
#[pyfunction]
fn se3_exp<'py>(py: Python<'py>, xi: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v = vec1(xi, "xi", 6)?;
    let t = Se3::exp(&Vector6::from_row_slice(&v)).map_err(|e| err("xi", e))?;
    Ok(mat_out(py, &t.to_matrix()))
}

/// log of SE(3): 4x4 matrix -> [v; w] (translation part first).
///
/// >>> import numpy as np, posekit
/// >>> T = np.eye(4); T[:3, 3] = [1, 2, 3]
/// >>> posekit.se3_log(T).tolist()
/// [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]
#[pyfunction]
#[allow(non_snake_case)]
fn se3_log<'py>(py: Python<'py>, T: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let r = rows::<4>(T, "T")?;
    if r.len() != 4 {
        return Err(verr("T: expected a 4x4 matrix".into()));
    }
    let m = Matrix4::from_fn(|i, j| r[i][j]);
    let t = Se3::try_from_matrix(&m).map_err(|e| err("T", e))?;
    Ok(arr1(py, t.log().map_err(|e| err("T", e))?.as_slice()))
}

/// The binding's own cost: converts the arguments like solve_pnp and returns a Pose without
/// solving (for measuring the per-call overhead).
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None))]
fn _overhead_probe(
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
) -> PyResult<Pose> {
    let p3 = vectors::<3>(points3d, "points3d")?;
    let p2 = vectors::<2>(points2d, "points2d")?;
    let _cam = camera_arg(camera, dist)?;
    let _ = (p3.len(), p2.len());
    Ok(Pose { inner: Se3::identity(), rms_px: 0.0, iterations: 0, covariance: None, method: "probe".into() })
}

/// Benchmark support (benches/peers): the core's own time per solve in nanoseconds, measured in
/// a Rust loop (arguments converted once), so that the binding's overhead is not in it.
/// ``kind`` is a method name, ``"planar"`` or ``"ransac"`` (threshold 4 px, seed 0).
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, kind, repeats, dist=None))]
fn _time_core<'py>(
    py: Python<'py>,
    points3d: &Bound<'py, PyAny>,
    points2d: &Bound<'py, PyAny>,
    camera: &Bound<'py, PyAny>,
    kind: &str,
    repeats: usize,
    dist: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p3 = vectors::<3>(points3d, "points3d")?;
    let p2 = vectors::<2>(points2d, "points2d")?;
    let cam = camera_arg(camera, dist)?;
    let o = Options::default();
    let ro = ransac_options_px(&cam, DEFAULT_RANSAC_THRESHOLD_PX).map_err(|e| err("threshold", e))?;
    let method = if kind == "planar" || kind == "ransac" {
        None
    } else {
        Some(Method::parse(kind).map_err(|e| err("kind", e))?)
    };
    let times = py.detach(|| {
        let mut t = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            let start = std::time::Instant::now();
            let ok = match method {
                Some(m) => solve_pnp_pixels(&p3, &p2, &cam, m, &o).map(|e| e.pose).is_ok(),
                None if kind == "planar" => solve_planar_pixels(&p3, &p2, &cam, &o).is_ok(),
                None => solve_pnp_ransac_pixels(&p3, &p2, &cam, &ro, &o).is_ok(),
            };
            t.push(start.elapsed().as_nanos() as f64);
            std::hint::black_box(ok);
        }
        t
    });
    Ok(times.to_pyarray(py))
}

/// Benchmark support (benches/peers): `calibrate` with `calibrate_zhang`'s default options and
/// ``radial`` coefficients, in a Rust loop over views converted once; nanoseconds per call.
#[pyfunction]
fn _time_calibrate<'py>(
    py: Python<'py>,
    object_points: &Bound<'py, PyAny>,
    image_points: &Bound<'py, PyAny>,
    radial: usize,
    repeats: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let data = calibration_views(object_points, image_points)?;
    let opt = calibration_options(Some(radial), None, None, None)?;
    let views: Vec<View<'_, f64>> = data.iter().map(|(o, i)| View { object: o, image: i }).collect();
    let times = py.detach(|| {
        (0..repeats)
            .map(|_| {
                let start = std::time::Instant::now();
                std::hint::black_box(calibrate(&views, &opt).is_ok());
                start.elapsed().as_nanos() as f64
            })
            .collect::<Vec<_>>()
    });
    Ok(times.to_pyarray(py))
}

#[pymodule]
fn _posekit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SolveError", m.py().get_type::<SolveError>())?;
    m.add_class::<Camera>()?;
    m.add_class::<Pose>()?;
    m.add_class::<Rotation>()?;
    m.add_class::<RotationSpline>()?;
    m.add_class::<Slerp>()?;
    m.add_function(wrap_pyfunction!(rotation::catmull_rom, m)?)?;
    lie::register(m)?;
    m.add_class::<Calibration>()?;
    m.add_function(wrap_pyfunction!(camera_preset, m)?)?;
    m.add_function(wrap_pyfunction!(solve_pnp, m)?)?;
    m.add_function(wrap_pyfunction!(solve_pnp_batch, m)?)?;
    m.add_function(wrap_pyfunction!(solve_pnp_ransac, m)?)?;
    m.add_function(wrap_pyfunction!(solve_pnp_planar, m)?)?;
    m.add_function(wrap_pyfunction!(softposit, m)?)?;
    m.add_function(wrap_pyfunction!(register_3d3d, m)?)?;
    m.add_function(wrap_pyfunction!(dlt_projection, m)?)?;
    m.add_function(wrap_pyfunction!(decompose_projection, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate_zhang, m)?)?;
    m.add_function(wrap_pyfunction!(_solve_p3p, m)?)?;
    m.add_function(wrap_pyfunction!(_rodrigues, m)?)?;
    m.add_function(wrap_pyfunction!(so3_exp, m)?)?;
    m.add_function(wrap_pyfunction!(so3_log, m)?)?;
    m.add_function(wrap_pyfunction!(se3_exp, m)?)?;
    m.add_function(wrap_pyfunction!(se3_log, m)?)?;
    m.add_function(wrap_pyfunction!(_overhead_probe, m)?)?;
    m.add_function(wrap_pyfunction!(_time_core, m)?)?;
    m.add_function(wrap_pyfunction!(_time_calibrate, m)?)?;
    m.add("METHODS", Method::ALL.iter().map(|m| m.name()).collect::<Vec<_>>())?;
    // The acceptance test's defaults, read from the core (the docs point here, not at numbers).
    let a = Acceptance::<f64>::default();
    let acceptance = pyo3::types::PyDict::new(m.py());
    acceptance.set_item("max_rms_angle", a.max_rms_angle)?;
    acceptance.set_item("max_rms_fraction", a.max_rms_fraction)?;
    m.add("ACCEPTANCE", acceptance)?;
    // calibrate_zhang's defaults, read from the core likewise.
    let c = CalibrationOptions::<f64>::default();
    let calibration = pyo3::types::PyDict::new(m.py());
    calibration.set_item("model", c.lens.model().name())?;
    calibration.set_item("radial", c.lens.radial())?;
    calibration.set_item("tangential", c.lens.tangential())?;
    calibration.set_item("skew", c.skew)?;
    m.add("CALIBRATION_DEFAULTS", calibration)?;
    m.add("DISTORTION_MODELS", DistortionModel::ALL.iter().map(|m| m.name()).collect::<Vec<_>>())?;
    Ok(())
}
