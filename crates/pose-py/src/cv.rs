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
