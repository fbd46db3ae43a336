//! `Camera` and `camera_preset`: the core's pinhole camera with its distortion.

use super::*;

/// A pinhole camera with lens distortion (pixels; OpenCV's pixel-centre convention).
///
/// ``dist`` is OpenCV's ``distCoeffs`` (4, 5, 8, 12 or 14 values: rational, thin-prism and
/// tilted lenses too) for ``model="brown"`` (the default), ``cv2.fisheye``'s ``(k1, k2, k3,
/// k4)`` for ``model="fisheye"``, or the thesis' ``k1, k2, ...`` of ``L(r) = 1 + k1 r + k2 r^2 +
/// ...`` (pixels) for ``model="polynomial"`` (``posekit.DISTORTION_MODELS``).
///
/// >>> import posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240, dist=[-0.2, 0.05, 0, 0])
/// >>> float(cam.K[0, 0]), cam.model
/// (800.0, 'brown')
#[pyclass(module = "posekit", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub(crate) struct Camera {
    pub(crate) inner: CoreCamera<f64>,
}

impl Camera {
    pub(crate) fn dist_vec(&self) -> Vec<f64> {
        self.inner.distortion.coefficients().to_vec()
    }
    pub(crate) fn model(&self) -> &'static str {
        self.inner.distortion.model().name()
    }
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn make_camera(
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
    Ok(CoreCamera { intrinsics: k, distortion: make_distortion(dist.as_deref(), model, "dist")?, size })
}

/// The distortion of a model name (the default when `None`) and its coefficients, errors
/// naming the argument `dist_name`.
pub(crate) fn make_distortion(
    dist: Option<&[f64]>,
    model: Option<&str>,
    dist_name: &str,
) -> PyResult<Distortion<f64>> {
    let model =
        model.map_or(Ok(DistortionModel::default()), DistortionModel::parse).map_err(|e| err("model", e))?;
    Distortion::from_coefficients(model, dist.unwrap_or(&[])).map_err(|e| err(dist_name, e))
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
    /// A camera from a COLMAP ``cameras.txt`` model: its name (``"OPENCV"``,
    /// ``"OPENCV_FISHEYE"``, ``"FULL_OPENCV"``, ``"SIMPLE_RADIAL"``, ...), image size and
    /// parameters; COLMAP's pixel centres (0.5) become OpenCV's (0).
    ///
    /// >>> import posekit
    /// >>> cam = posekit.Camera.from_colmap("SIMPLE_RADIAL", 640, 480, [500.0, 320.5, 240.5, -0.1])
    /// >>> cam.cx, cam.model, cam.dist[:2].tolist(), cam.width
    /// (320.0, 'brown', [-0.1, 0.0], 640)
    #[staticmethod]
    fn from_colmap(model: &str, width: u32, height: u32, params: &Bound<'_, PyAny>) -> PyResult<Self> {
        let p = vec1(params, "params", 0)?;
        Ok(Self {
            inner: CoreCamera::from_colmap(model, width, height, &p).map_err(|e| err("from_colmap", e))?,
        })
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
    pub(crate) fn dist<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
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
pub(crate) fn camera_preset(name: &str, width: Option<u32>, height: Option<u32>) -> PyResult<Camera> {
    let size = match (width, height) {
        (Some(w), Some(h)) => Some((w, h)),
        (None, None) => None,
        _ => return Err(verr("width and height: give both or neither".into())),
    };
    Ok(Camera { inner: preset(name, size).map_err(|e| err("name", e))? })
}

/// A camera from the `camera` argument: a Camera, or a 3x3 K with `dist`.
pub(crate) fn camera_arg(
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
) -> PyResult<CoreCamera<f64>> {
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
