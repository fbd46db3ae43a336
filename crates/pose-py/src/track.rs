//! AR tracking: every candidate pose (`solve_pnp_generic`), the square marker, and the stateful
//! `Tracker`. Each converts, calls `pose_core::track` / `pose_core::solve`, and wraps; the
//! tracker's defaults are read from the core (`TRACKER_DEFAULTS`).

use super::*;
use pose_core::solve::{solve_pnp_generic_pixels, solve_square_marker_pixels};
use pose_core::track::{
    Filter, Motion, Smoothing, TrackOutput, TrackState, Tracker as CoreTracker, TrackerOptions,
};

/// Every candidate pose a method produces, best first by RMS error (OpenCV's
/// ``solvePnPGeneric``): P3P's up to four (3 or 4 points, the first three solved), both planar
/// branches for ``"auto"`` on a planar target (each refined) and for ``"posit-coplanar"``, one
/// pose for the other methods. Returns a list of Pose.
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> g = np.mgrid[0:3, 0:3].reshape(2, -1).T * 0.1
/// >>> X = np.c_[g, np.zeros(len(g))]
/// >>> truth = posekit.Pose(posekit.Rotation.from_rotvec([0.3, -0.2, 0.1]).as_matrix(), [-0.1, 0, 1])
/// >>> poses = posekit.solve_pnp_generic(X, cam.project(truth.transform(X)), cam)
/// >>> len(poses), bool(np.allclose(poses[0].R, truth.R)), poses[0].rms_px < poses[1].rms_px
/// (2, True, True)
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None, method="auto"))]
pub(crate) fn solve_pnp_generic(
    py: Python<'_>,
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
    method: &str,
) -> PyResult<Vec<Pose>> {
    let (p3, p2) = crate::solve::correspondences(points3d, points2d)?;
    let cam = camera_arg(camera, dist)?;
    let m = Method::parse(method).map_err(|e| err("method", e))?;
    let r = py
        .detach(|| solve_pnp_generic_pixels(&p3, &p2, &cam, m, &Options::default()))
        .map_err(|e| err("solve_pnp_generic", e))?;
    Ok(r.iter().map(Pose::from_estimate).collect())
}

/// Both poses of a square marker (camera from marker), best first, from its four corners'
/// pixels (4, 2) in OpenCV's ``SOLVEPNP_IPPE_SQUARE`` order: top left ``(-s/2, s/2, 0)``, top
/// right, bottom right, bottom left ``(-s/2, -s/2, 0)`` for a side ``s``. The closed form (IPPE,
/// as OpenCV's); ``refine=True`` refines each pose with the default solver.
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> s = 0.05
/// >>> corners = np.array([[-s / 2, s / 2, 0], [s / 2, s / 2, 0], [s / 2, -s / 2, 0], [-s / 2, -s / 2, 0]])
/// >>> truth = posekit.Pose(posekit.Rotation.from_rotvec([0.4, 0.1, 0.0]).as_matrix(), [0.01, 0, 0.3])
/// >>> best, other = posekit.solve_square_marker(cam.project(truth.transform(corners)), s, cam)
/// >>> bool(np.allclose(best.R, truth.R)), best.rms_px < other.rms_px
/// (True, True)
#[pyfunction]
#[pyo3(signature = (corners, side, camera, dist=None, refine=false))]
pub(crate) fn solve_square_marker(
    py: Python<'_>,
    corners: &Bound<'_, PyAny>,
    side: f64,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
    refine: bool,
) -> PyResult<Vec<Pose>> {
    let px = vectors::<2>(corners, "corners")?;
    let cam = camera_arg(camera, dist)?;
    let o = Options::default();
    let r = py
        .detach(|| solve_square_marker_pixels(&px, side, &cam, refine.then_some(&o)))
        .map_err(|e| err("solve_square_marker", e))?;
    Ok(r.iter().map(Pose::from_estimate).collect())
}

/// The side of a square marker whose corners `points3d` are, in OpenCV's IPPE_SQUARE layout
/// (pose_core's ``square_side``); a ValueError for any other points. For ``cv.solvePnPGeneric``.
#[pyfunction]
pub(crate) fn _square_side(points3d: &Bound<'_, PyAny>) -> PyResult<f64> {
    let p = vectors::<3>(points3d, "objectPoints")?;
    pose_core::square::square_side(&p).ok_or_else(|| {
        verr("objectPoints: SOLVEPNP_IPPE_SQUARE takes the 4 corners (-s/2, s/2, 0), (s/2, s/2, 0), (s/2, -s/2, 0), (-s/2, -s/2, 0) in this order".into())
    })
}

fn pose_of(p: &Se3<f64>, rms_px: f64, method: &str) -> Pose {
    Pose { inner: *p, rms_px, iterations: 0, covariance: None, method: method.into() }
}

/// One frame's result of ``Tracker.update``.
///
/// ``pose`` (smoothed when smoothing is on), ``raw`` (the frame's own refined pose), ``rms_px``
/// (of ``raw``; ``inf`` for a lost frame), ``inliers`` (the correspondences ``raw`` rests on:
/// all of them, RANSAC's consensus for a frame it reacquired, 0 when lost), ``status`` (``"started"``, ``"tracked"``,
/// ``"reacquired"`` or ``"lost"``), ``branch`` (``"single"``, ``"continued"``, ``"switched"``),
/// ``ambiguous`` (the planar branches fit equally well within the noise) and ``alternative``
/// (the other planar branch's pose, or None).
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> X = np.array([[-1, 1, 0], [1, 1, 0], [1, -1, 0], [-1, -1, 0.0]]) * 0.025
/// >>> r = posekit.Tracker(cam).update(X, cam.project(X + [0, 0, 0.5]))
/// >>> r.status, r.branch, r.ambiguous, bool(np.allclose(r.pose.t, [0, 0, 0.5]))
/// ('started', 'single', True, True)
#[pyclass(module = "posekit", frozen, get_all)]
pub(crate) struct TrackResult {
    pose: Pose,
    raw: Pose,
    rms_px: f64,
    inliers: usize,
    status: &'static str,
    branch: &'static str,
    ambiguous: bool,
    alternative: Option<Pose>,
}

#[pymethods]
impl TrackResult {
    fn __repr__(&self) -> String {
        format!(
            "TrackResult(status={:?}, branch={:?}, ambiguous={}, rms_px={:.4}, t=[{:.6}, {:.6}, {:.6}])",
            self.status,
            self.branch,
            if self.ambiguous { "True" } else { "False" },
            self.rms_px,
            self.pose.inner.translation.x,
            self.pose.inner.translation.y,
            self.pose.inner.translation.z
        )
    }
}

impl TrackResult {
    fn new(o: &TrackOutput<f64>) -> Self {
        let lost = o.status == pose_core::track::TrackStatus::Lost;
        let rms = if lost { f64::INFINITY } else { o.rms_px };
        let method = if lost { "prediction" } else { "track" };
        Self {
            pose: pose_of(&o.pose, rms, method),
            raw: pose_of(&o.raw, rms, method),
            rms_px: rms,
            inliers: o.inliers,
            status: o.status.name(),
            branch: o.branch.name(),
            ambiguous: o.ambiguous,
            alternative: o.alternative.map(|(p, r)| pose_of(&p, r, "ippe")),
        }
    }
}

/// A pose tracker for AR with memory (pose_core's ``Tracker``): predicts each frame from the
/// last ones (``motion="velocity"`` or ``"constant"``), keeps the branch of a planar target's
/// ambiguity that continues the motion unless the fit clearly says otherwise, refines, declares
/// a frame lost (RMS above ``lost_rms_px`` or an implausible jump) and reacquires it (RANSAC
/// from 6 points), and optionally smooths (``smoothing=True`` for the One-Euro filter with the
/// core's defaults, or a dict with ``min_cutoff`` and ``derivative_cutoff`` in cycles per frame
/// and ``beta``, the cutoff gained per unit of image speed, the pixels the target moves in a
/// frame over the corners' noise). Every option defaults to the core's
/// (``posekit.TRACKER_DEFAULTS``).
/// ``update(points3d, points2d)`` takes one frame (``None`` or empty arrays when the target was
/// not seen) and returns a TrackResult. Picklable.
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> s = 0.05
/// >>> X = np.array([[-s / 2, s / 2, 0], [s / 2, s / 2, 0], [s / 2, -s / 2, 0], [-s / 2, -s / 2, 0]])
/// >>> tracker = posekit.Tracker(cam)
/// >>> for k in range(3):
/// ...     truth = posekit.Pose(posekit.Rotation.from_rotvec([0.4, 0.01 * k, 0]).as_matrix(), [0, 0, 0.5])
/// ...     r = tracker.update(X, cam.project(truth.transform(X)))
/// ...     print(r.status, bool(np.allclose(r.pose.R, truth.R, atol=1e-9)))
/// started True
/// tracked True
/// tracked True
/// >>> tracker.update(None, None).status
/// 'lost'
#[pyclass(module = "posekit")]
pub(crate) struct Tracker {
    inner: CoreTracker<f64>,
    camera: Camera,
}

fn smoothing_arg(s: Option<&Bound<'_, PyAny>>) -> PyResult<Smoothing<f64>> {
    let Some(s) = s.filter(|s| !s.is_none()) else { return Ok(Smoothing::None) };
    if let Ok(b) = s.extract::<bool>() {
        return Ok(if b { Smoothing::one_euro() } else { Smoothing::None });
    }
    if let Ok(name) = s.extract::<String>() {
        return match name.as_str() {
            "one-euro" => Ok(Smoothing::one_euro()),
            "none" => Ok(Smoothing::None),
            n => {
                Err(verr(format!("smoothing: expected True, False, 'one-euro', 'none' or a dict, got {n:?}")))
            }
        };
    }
    let d = s
        .cast::<pyo3::types::PyDict>()
        .map_err(|_| verr("smoothing: expected True, False, 'one-euro', 'none' or a dict".into()))?;
    let Smoothing::OneEuro { mut min_cutoff, mut beta, mut derivative_cutoff } = Smoothing::<f64>::one_euro()
    else {
        unreachable!("one_euro is the One-Euro filter")
    };
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        let x: f64 = v.extract().map_err(|_| verr(format!("smoothing[{key:?}]: expected a number")))?;
        match key.as_str() {
            "min_cutoff" => min_cutoff = x,
            "beta" => beta = x,
            "derivative_cutoff" => derivative_cutoff = x,
            other => {
                return Err(verr(format!(
                    "smoothing: unknown key {other:?} (min_cutoff, beta, derivative_cutoff)"
                )))
            }
        }
    }
    Ok(Smoothing::OneEuro { min_cutoff, beta, derivative_cutoff })
}

#[pymethods]
impl Tracker {
    #[new]
    #[pyo3(signature = (camera, dist=None, motion="velocity", smoothing=None, lost_rms_px=None, noise_px=None, max_rotation_step=None, max_translation_step=None, max_lost_frames=None, ransac_threshold_px=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        camera: &Bound<'_, PyAny>,
        dist: Option<&Bound<'_, PyAny>>,
        motion: &str,
        smoothing: Option<&Bound<'_, PyAny>>,
        lost_rms_px: Option<f64>,
        noise_px: Option<f64>,
        max_rotation_step: Option<f64>,
        max_translation_step: Option<f64>,
        max_lost_frames: Option<u32>,
        ransac_threshold_px: Option<f64>,
    ) -> PyResult<Self> {
        let cam = camera_arg(camera, dist)?;
        let mut o = TrackerOptions::<f64>::default();
        o.motion = motion.parse::<Motion>().map_err(|e| err("motion", e))?;
        o.smoothing = smoothing_arg(smoothing)?;
        o.lost_rms_px = lost_rms_px.unwrap_or(o.lost_rms_px);
        o.noise_px = noise_px.unwrap_or(o.noise_px);
        o.max_rotation_step = max_rotation_step.unwrap_or(o.max_rotation_step);
        o.max_translation_step = max_translation_step.unwrap_or(o.max_translation_step);
        o.max_lost_frames = max_lost_frames.unwrap_or(o.max_lost_frames);
        o.ransac_threshold_px = ransac_threshold_px.unwrap_or(o.ransac_threshold_px);
        let inner = CoreTracker::for_camera(&cam, o).map_err(|e| err("Tracker", e))?;
        Ok(Self { inner, camera: Camera { inner: cam } })
    }

    /// One frame: 3D points (N, 3) and their pixels (N, 2), or None / empty when the target was
    /// not seen. Returns a TrackResult.
    #[pyo3(signature = (points3d, points2d))]
    fn update(
        &mut self,
        py: Python<'_>,
        points3d: Option<&Bound<'_, PyAny>>,
        points2d: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<TrackResult> {
        let (p3, p2) = match (points3d.filter(|a| !a.is_none()), points2d.filter(|a| !a.is_none())) {
            (Some(a), Some(b)) => crate::solve::correspondences(a, b)?,
            (None, None) => (Pooled::take(), Pooled::take()),
            _ => return Err(verr("points3d, points2d: give both or neither".into())),
        };
        let cam = self.camera.inner;
        let tracker = &mut self.inner;
        let out = py.detach(|| tracker.update_pixels(&p3, &p2, &cam)).map_err(|e| err("update", e))?;
        Ok(TrackResult::new(&out))
    }

    /// The prediction for the next frame (a Pose), or None before the first frame.
    fn predict(&self) -> Option<Pose> {
        self.inner.predict().map(|p| pose_of(&p, f64::NAN, "prediction"))
    }

    /// The last pose of the track (raw), or None.
    #[getter]
    fn pose(&self) -> Option<Pose> {
        self.inner.pose().map(|p| pose_of(&p, f64::NAN, "track"))
    }

    /// Ends the track: the next frame starts a new one.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The options in force, as a dict (the names of the constructor's arguments).
    #[getter]
    fn options<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        options_dict(py, self.inner.options())
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let o = self.inner.options();
        let cls = py.import("posekit._posekit")?.getattr("Tracker")?;
        let smoothing: Bound<'py, PyAny> = match o.smoothing {
            Smoothing::None => false.into_pyobject(py)?.to_owned().into_any(),
            Smoothing::OneEuro { min_cutoff, beta, derivative_cutoff } => {
                let d = pyo3::types::PyDict::new(py);
                d.set_item("min_cutoff", min_cutoff)?;
                d.set_item("beta", beta)?;
                d.set_item("derivative_cutoff", derivative_cutoff)?;
                d.into_any()
            }
        };
        let args = PyTuple::new(
            py,
            [
                Bound::new(py, self.camera.clone())?.into_any(),
                py.None().into_bound(py),
                o.motion.name().into_pyobject(py)?.into_any(),
                smoothing,
                o.lost_rms_px.into_pyobject(py)?.into_any(),
                o.noise_px.into_pyobject(py)?.into_any(),
                o.max_rotation_step.into_pyobject(py)?.into_any(),
                o.max_translation_step.into_pyobject(py)?.into_any(),
                o.max_lost_frames.into_pyobject(py)?.into_any(),
                o.ransac_threshold_px.into_pyobject(py)?.into_any(),
            ],
        )?;
        let state: Bound<'py, PyAny> = match self.inner.state() {
            None => py.None().into_bound(py),
            Some(s) => {
                let mut v: Vec<f64> = Vec::with_capacity(32);
                let se3 = |v: &mut Vec<f64>, p: &Se3<f64>| {
                    v.extend(row_major(p.rotation.matrix()));
                    v.extend(p.translation.iter());
                };
                se3(&mut v, &s.pose);
                v.extend(s.velocity.iter());
                v.push(s.lost as f64);
                v.push(s.evidence);
                v.push(s.noise_var);
                if let Some(f) = &s.filter {
                    se3(&mut v, &f.pose);
                    v.extend(f.rate.iter());
                }
                arr1(py, &v).into_any()
            }
        };
        PyTuple::new(py, [cls, args.into_any(), state])
    }

    fn __setstate__(&mut self, state: &Bound<'_, PyAny>) -> PyResult<()> {
        if state.is_none() {
            self.inner.reset();
            return Ok(());
        }
        let v: Vec<f64> =
            state.extract().map_err(|_| verr("state: expected the numbers of Tracker.__reduce__".into()))?;
        if v.len() != 21 && v.len() != 39 {
            return Err(verr(format!("state: expected 21 or 39 numbers, got {}", v.len())));
        }
        let se3 = |w: &[f64]| -> PyResult<Se3<f64>> {
            let r = CoreRotation::try_from_matrix(&Matrix3::from_row_slice(&w[..9]))
                .map_err(|e| err("state", e))?;
            Ok(Se3::new(r, Vector3::new(w[9], w[10], w[11])))
        };
        let filter = if v.len() == 39 {
            Some(Filter { pose: se3(&v[21..33])?, rate: nalgebra::Vector6::from_column_slice(&v[33..39]) })
        } else {
            None
        };
        let s = TrackState {
            pose: se3(&v[..12])?,
            velocity: nalgebra::Vector6::from_column_slice(&v[12..18]),
            filter,
            lost: v[18] as u32,
            evidence: v[19],
            noise_var: v[20],
        };
        self.inner.set_state(Some(s)).map_err(|e| err("state", e))
    }

    fn __repr__(&self) -> String {
        let o = self.inner.options();
        format!(
            "Tracker(motion={:?}, smoothing={}, tracking={})",
            o.motion.name(),
            if matches!(o.smoothing, Smoothing::None) { "False" } else { "True" },
            if self.inner.pose().is_some() { "True" } else { "False" }
        )
    }
}

/// The tracker's options as a dict; `TRACKER_DEFAULTS` is this of the core's defaults.
pub(crate) fn options_dict<'py>(
    py: Python<'py>,
    o: &TrackerOptions<f64>,
) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
    let d = pyo3::types::PyDict::new(py);
    d.set_item("motion", o.motion.name())?;
    d.set_item("lost_rms_px", o.lost_rms_px)?;
    d.set_item("noise_px", o.noise_px)?;
    d.set_item("max_rotation_step", o.max_rotation_step)?;
    d.set_item("max_translation_step", o.max_translation_step)?;
    d.set_item("max_lost_frames", o.max_lost_frames)?;
    d.set_item("ransac_threshold_px", o.ransac_threshold_px)?;
    let s = pyo3::types::PyDict::new(py);
    if let Smoothing::OneEuro { min_cutoff, beta, derivative_cutoff } = Smoothing::<f64>::one_euro() {
        s.set_item("min_cutoff", min_cutoff)?;
        s.set_item("beta", beta)?;
        s.set_item("derivative_cutoff", derivative_cutoff)?;
    }
    match o.smoothing {
        Smoothing::None => d.set_item("smoothing", py.None())?,
        Smoothing::OneEuro { min_cutoff, beta, derivative_cutoff } => {
            let c = pyo3::types::PyDict::new(py);
            c.set_item("min_cutoff", min_cutoff)?;
            c.set_item("beta", beta)?;
            c.set_item("derivative_cutoff", derivative_cutoff)?;
            d.set_item("smoothing", c)?;
        }
    }
    d.set_item("one_euro", s)?;
    Ok(d)
}
