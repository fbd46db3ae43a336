//! The helpers of `posekit.cv` that need the core in one call (`solveP3P`, `Rodrigues`).

use super::*;

/// Every P3P pose of the first three points (``posekit.cv.solveP3P``): a list of Pose, best
/// fit first (over the 3 or 4 points given).
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None))]
pub(crate) fn _solve_p3p(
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
pub(crate) fn _rodrigues<'py>(
    py: Python<'py>,
    src: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Arr2<'py>)> {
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

/// The camera of OpenCV's ``(cameraMatrix, distCoeffs)`` for a distortion model
/// (``"brown"``: 4-14 ``distCoeffs``; ``"fisheye"``: ``cv2.fisheye``'s four, whose skew is
/// ``K[0, 1]``): the core checks both.
#[pyfunction]
#[pyo3(signature = (camera_matrix, dist=None, model=None))]
pub(crate) fn _camera(
    camera_matrix: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
    model: Option<&str>,
) -> PyResult<Camera> {
    let k = mat3(camera_matrix, "cameraMatrix")?;
    let intr = Intrinsics::from_matrix(&k).map_err(|e| err("cameraMatrix", e))?;
    let d = match dist {
        Some(d) if !d.is_none() => Some(vec1(d, "distCoeffs", 0)?),
        _ => None,
    };
    let distortion = make_distortion(d.as_deref(), model, "distCoeffs")?;
    Ok(Camera { inner: CoreCamera::new(intr, distortion) })
}

/// ``cv.projectPoints`` / ``cv.fisheye.projectPoints`` in one pass: pixels (N, 2) of world
/// points under ``(rvec, tvec)`` and OpenCV's Jacobian (2N, columns) in the layout of
/// ``RvecPose::opencv_jacobian`` (``coefficients`` distortion columns; fisheye: 15).
#[pyfunction]
#[pyo3(signature = (points3d, rvec, tvec, camera, coefficients, fixed_aspect=false))]
pub(crate) fn _project_points<'py>(
    py: Python<'py>,
    points3d: &Bound<'py, PyAny>,
    rvec: &Bound<'py, PyAny>,
    tvec: &Bound<'py, PyAny>,
    camera: Camera,
    coefficients: usize,
    fixed_aspect: bool,
) -> PyResult<(Arr2<'py>, Arr2<'py>)> {
    use pose_core::camera::RvecPose;
    let p = vectors::<3>(points3d, "objectPoints")?;
    let r = vec1(rvec, "rvec", 3)?;
    let t = vec1(tvec, "tvec", 3)?;
    let pose = RvecPose::new(&Vector3::new(r[0], r[1], r[2]), &Vector3::new(t[0], t[1], t[2]))
        .map_err(|e| err("rvec, tvec", e))?;
    let cam = &camera.inner;
    let cols = RvecPose::<f64>::opencv_columns(cam, coefficients);
    let mut px = numpy::ndarray::Array2::<f64>::zeros((p.len(), 2));
    let mut jac = numpy::ndarray::Array2::<f64>::zeros((2 * p.len(), cols));
    let rows = jac.as_slice_mut().ok_or_else(|| verr("jacobian: not contiguous".into()))?;
    for (i, (x, r)) in p.iter().zip(rows.chunks_exact_mut(2 * cols)).enumerate() {
        let q = pose
            .opencv_jacobian(cam, x, i, coefficients, fixed_aspect, r)
            .map_err(|e| err("objectPoints", e))?;
        px[[i, 0]] = q.x;
        px[[i, 1]] = q.y;
    }
    Ok((px.into_pyarray(py), jac.into_pyarray(py)))
}
