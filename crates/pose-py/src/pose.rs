//! `Pose`: a camera_from_world pose with what the solver reports about it.

use super::*;

/// A camera pose, world to camera: ``X_cam = R @ X_world + t`` (OpenCV's convention; the camera
/// centre in the world is ``-R.T @ t``).
///
/// >>> import numpy as np, posekit
/// >>> p = posekit.Pose(np.eye(3), [0.0, 0.0, 5.0])
/// >>> p.camera_center.tolist()
/// [-0.0, -0.0, -5.0]
#[pyclass(module = "posekit", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct Pose {
    pub(crate) inner: Se3<f64>,
    pub(crate) rms_px: f64,
    pub(crate) iterations: usize,
    pub(crate) covariance: Option<Matrix6<f64>>,
    pub(crate) method: String,
}

impl Pose {
    pub(crate) fn from_estimate(e: &PoseEstimate<f64>) -> Self {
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
