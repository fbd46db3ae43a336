//! `Calibration` and `calibrate_zhang`.

use super::*;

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
pub(crate) struct Calibration {
    pub(crate) camera: CoreCamera<f64>,
    pub(crate) rms_px: f64,
    pub(crate) poses: Vec<Se3<f64>>,
    pub(crate) per_view: Vec<f64>,
    pub(crate) std: Vec<f64>,
    pub(crate) names: Vec<String>,
}

impl From<pose_core::calib::Calibration<f64>> for Calibration {
    fn from(c: pose_core::calib::Calibration<f64>) -> Self {
        Self {
            camera: c.camera,
            rms_px: c.rms_px,
            poses: c.poses,
            per_view: c.per_view_rms_px,
            std: c.std,
            names: c.parameter_names.iter().map(|s| s.to_string()).collect(),
        }
    }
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
                let t = p.translation;
                let mut row = [0.0; 12];
                row[..9].copy_from_slice(&row_major(p.rotation.matrix()));
                row[9..].copy_from_slice(&[t.x, t.y, t.z]);
                row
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
pub(crate) type CalibrationViews = Vec<(Vec<Vector2<f64>>, Vec<Vector2<f64>>)>;

pub(crate) fn calibration_views(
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
pub(crate) fn calibration_options(
    radial: Option<usize>,
    skew: Option<bool>,
    tangential: Option<bool>,
    model: Option<&str>,
    image_size: Option<(u32, u32)>,
) -> PyResult<CalibrationOptions<f64>> {
    let mut opt = CalibrationOptions::<f64>::default();
    opt.skew = skew.unwrap_or(opt.skew);
    opt.image_size = image_size;
    let model = model.map(DistortionModel::parse).transpose().map_err(|e| err("model", e))?;
    opt.lens = LensModel::new(model, radial, tangential).map_err(|e| err("calibrate_zhang", e))?;
    Ok(opt)
}

/// Zhang's calibration from planar views: ``object_points`` a list of (M_i, 2) or (M_i, 3) with
/// Z = 0, ``image_points`` a list of (M_i, 2) pixels. ``radial`` k-coefficients (0-3; or the
/// thesis' polynomial's terms, 1-8, with ``model="polynomial"``), ``skew``, ``tangential``
/// (p1, p2); each left None is the core's default (Zhang's k1, k2, no skew, no tangential
/// terms, ``posekit.CALIBRATION_DEFAULTS``). Needs three views or more in different orientations.
/// ``model="fisheye"`` calibrates cv2.fisheye's ``k1..k4`` (``radial`` of them), started from
/// ``image_size=(width, height)`` as OpenCV does; ``posekit.cv.calibrateCamera`` and
/// ``posekit.cv.fisheye.calibrate`` take OpenCV's flags.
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
#[pyo3(signature = (object_points, image_points, radial=None, skew=None, tangential=None, model=None, image_size=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn calibrate_zhang(
    py: Python<'_>,
    object_points: &Bound<'_, PyAny>,
    image_points: &Bound<'_, PyAny>,
    radial: Option<usize>,
    skew: Option<bool>,
    tangential: Option<bool>,
    model: Option<&str>,
    image_size: Option<(u32, u32)>,
) -> PyResult<Calibration> {
    let data = calibration_views(object_points, image_points)?;
    let opt = calibration_options(radial, skew, tangential, model, image_size)?;
    let views: Vec<View<'_, f64>> = data.iter().map(|(o, i)| View { object: o, image: i }).collect();
    let c = py.detach(|| calibrate(&views, &opt)).map_err(|e| err("calibrate_zhang", e))?;
    Ok(c.into())
}

/// ``posekit.cv.calibrateCamera`` and ``posekit.cv.fisheye.calibrate`` in one call: the views,
/// the image size, the given ``cameraMatrix`` and ``distCoeffs`` (either may be None), OpenCV's
/// flags by name (``posekit.cv`` maps the installed OpenCV's numbers to names), the fisheye
/// model or OpenCV's full one, and ``criteria``' iteration count. Returns the calibration and
/// the length of OpenCV's ``distCoeffs`` for the flags.
#[pyfunction]
#[pyo3(signature = (object_points, image_points, image_size, camera_matrix, dist, flags, fisheye, max_iterations=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn _calibrate_opencv(
    py: Python<'_>,
    object_points: &Bound<'_, PyAny>,
    image_points: &Bound<'_, PyAny>,
    image_size: (u32, u32),
    camera_matrix: Option<&Bound<'_, PyAny>>,
    dist: Option<&Bound<'_, PyAny>>,
    flags: Vec<String>,
    fisheye: bool,
    max_iterations: Option<usize>,
) -> PyResult<(Calibration, usize)> {
    use pose_core::calib::OpenCvFlags;
    let data = calibration_views(object_points, image_points)?;
    let mut f = OpenCvFlags::default();
    for n in &flags {
        f.set(n).map_err(|e| verr(format!("flags: {n}: {e}")))?;
    }
    let given = match camera_matrix {
        Some(k) if !k.is_none() => {
            let k = mat3(k, "cameraMatrix")?;
            let intr = Intrinsics::from_matrix(&k).map_err(|e| err("cameraMatrix", e))?;
            let d = match dist {
                Some(d) if !d.is_none() => vec1(d, "distCoeffs", 0)?,
                _ => vec![],
            };
            let model = if fisheye { "fisheye" } else { "brown" };
            Some(CoreCamera::new(intr, make_distortion(Some(&d), Some(model), "distCoeffs")?))
        }
        _ => None,
    };
    let mut opt = f.options(fisheye, given.as_ref(), image_size).map_err(|e| err("flags", e))?;
    if let Some(n) = max_iterations {
        opt.max_iterations = n;
    }
    let views: Vec<View<'_, f64>> = data.iter().map(|(o, i)| View { object: o, image: i }).collect();
    let name = if fisheye { "fisheye.calibrate" } else { "calibrateCamera" };
    let c = py.detach(|| calibrate(&views, &opt)).map_err(|e| err(name, e))?;
    let count = if fisheye { 4 } else { f.coefficient_count() };
    Ok((c.into(), count))
}
