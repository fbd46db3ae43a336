//! `posekit.lie`: the Jacobians of pose_core::lie, for one element at a time. Rotations are a
//! `posekit.Rotation` (single) or a 3x3 matrix; rigid motions a `posekit.Pose` or a 4x4 matrix;
//! se(3) vectors `[v, w]`, translation first. `side` is "left" (`exp(d) X`, the solver's update)
//! or "right" (`X exp(d)`).

use super::{arr1, err, mat3, mat_out, rows, vec1, verr, Pose, Rotation};
use nalgebra::{Matrix4, Vector3, Vector6};
use numpy::PyArray1;
use numpy::PyArray2;
use pose_core::lie::{self, Side};
use pose_core::{Rotation as CoreRotation, Se3};
use pyo3::prelude::*;

type Mat<'py> = Bound<'py, PyArray2<f64>>;

fn side(s: &str) -> PyResult<Side> {
    match s {
        "left" => Ok(Side::Left),
        "right" => Ok(Side::Right),
        _ => Err(verr(format!("side: expected \"left\" or \"right\", got {s:?}"))),
    }
}

fn rotation(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<CoreRotation<f64>> {
    if let Ok(r) = obj.extract::<Rotation>() {
        return r.only(name);
    }
    CoreRotation::try_from_matrix(&super::mat3(obj, name)?).map_err(|e| err(name, e))
}

fn motion(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Se3<f64>> {
    if let Ok(p) = obj.extract::<Pose>() {
        return Ok(p.inner);
    }
    let r = rows::<4>(obj, name)?;
    if r.len() != 4 {
        return Err(verr(format!("{name}: expected a posekit.Pose or a 4x4 matrix")));
    }
    Se3::try_from_matrix(&Matrix4::from_fn(|i, j| r[i][j])).map_err(|e| err(name, e))
}

fn v3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    let v = vec1(obj, name, 3)?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// Jacobian (3, 3) of exp on SO(3) at a rotation vector: ``Jl(rotvec)`` (left) or ``Jr(rotvec)``
/// (right), so that ``exp(rotvec + d) = exp(J d) exp(rotvec)`` (left) or ``exp(rotvec) exp(J d)``.
///
/// >>> import numpy as np, posekit
/// >>> J = posekit.lie.so3_exp_jacobian([0, 0, 0.5], side="right")
/// >>> bool(np.allclose(J, posekit.lie.so3_exp_jacobian([0, 0, -0.5], side="left")))
/// True
#[pyfunction]
#[pyo3(signature = (rotvec, side="left"))]
fn so3_exp_jacobian<'py>(py: Python<'py>, rotvec: &Bound<'py, PyAny>, side: &str) -> PyResult<Mat<'py>> {
    Ok(mat_out(
        py,
        &lie::so3_exp_jacobian(&v3(rotvec, "rotvec")?, self::side(side)?).map_err(|e| err("rotvec", e))?,
    ))
}

/// Jacobian (3, 3) of log on SO(3): ``Jl(log R)^-1`` (left) or ``Jr(log R)^-1`` (right).
///
/// >>> import numpy as np, posekit
/// >>> r = posekit.Rotation.from_rotvec([0.3, -0.2, 1.0])
/// >>> J = posekit.lie.so3_log_jacobian(r) @ posekit.lie.so3_exp_jacobian(r.as_rotvec())
/// >>> bool(np.allclose(J, np.eye(3)))
/// True
#[pyfunction]
#[pyo3(signature = (rotation, side="left"))]
fn so3_log_jacobian<'py>(py: Python<'py>, rotation: &Bound<'py, PyAny>, side: &str) -> PyResult<Mat<'py>> {
    let r = self::rotation(rotation, "rotation")?;
    Ok(mat_out(py, &lie::so3_log_jacobian(&r, self::side(side)?).map_err(|e| err("rotation", e))?))
}

/// Jacobians (3, 3) of ``rotation.apply(vectors)`` for one vector: (with respect to the rotation,
/// with respect to the vector) = ``(-[R p]x, R)`` (left) or ``(-R [p]x, R)`` (right).
///
/// >>> import numpy as np, posekit
/// >>> J_rot, J_vec = posekit.lie.so3_act_jacobians(posekit.Rotation.identity(), [1.0, 0, 0])
/// >>> (J_rot @ [0, 0, 1]).tolist()  # turning x about z moves it along y
/// [0.0, 1.0, 0.0]
#[pyfunction]
#[pyo3(signature = (rotation, vectors, side="left"))]
fn so3_act_jacobians<'py>(
    py: Python<'py>,
    rotation: &Bound<'py, PyAny>,
    vectors: &Bound<'py, PyAny>,
    side: &str,
) -> PyResult<(Mat<'py>, Mat<'py>)> {
    let (jr, jp) = lie::so3_act_jacobians(
        &self::rotation(rotation, "rotation")?,
        &v3(vectors, "vectors")?,
        self::side(side)?,
    )
    .map_err(|e| err("vectors", e))?;
    Ok((mat_out(py, &jr), mat_out(py, &jp)))
}

/// Jacobians (3, 3) of the composition ``a * b`` with respect to a and to b: ``(I, R_a)``
/// (left) or ``(R_b^T, I)`` (right).
///
/// >>> import numpy as np, posekit
/// >>> a, b = posekit.Rotation.from_rotvec([0, 0, 1.0]), posekit.Rotation.from_rotvec([0.5, 0, 0])
/// >>> Ja, Jb = posekit.lie.so3_compose_jacobians(a, b, side="right")
/// >>> bool(np.allclose(Ja, b.as_matrix().T)), bool(np.allclose(Jb, np.eye(3)))
/// (True, True)
#[pyfunction]
#[pyo3(signature = (a, b, side="left"))]
fn so3_compose_jacobians<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    side: &str,
) -> PyResult<(Mat<'py>, Mat<'py>)> {
    let (ja, jb) = lie::so3_compose_jacobians(&rotation(a, "a")?, &rotation(b, "b")?, self::side(side)?);
    Ok((mat_out(py, &ja), mat_out(py, &jb)))
}

/// Jacobian (3, 3) of the inverse: ``-R^T`` (left) or ``-R`` (right).
///
/// >>> import numpy as np, posekit
/// >>> r = posekit.Rotation.from_rotvec([0, 0, 1.0])
/// >>> bool(np.allclose(posekit.lie.so3_inverse_jacobian(r, side="right"), -r.as_matrix()))
/// True
#[pyfunction]
#[pyo3(signature = (rotation, side="left"))]
fn so3_inverse_jacobian<'py>(
    py: Python<'py>,
    rotation: &Bound<'py, PyAny>,
    side: &str,
) -> PyResult<Mat<'py>> {
    Ok(mat_out(py, &lie::so3_inverse_jacobian(&self::rotation(rotation, "rotation")?, self::side(side)?)))
}

/// Jacobian (6, 6) of exp on SE(3) at ``xi = [v, w]``: left or right (Barfoot's Q blocks).
///
/// >>> import numpy as np, posekit
/// >>> posekit.lie.se3_exp_jacobian(np.zeros(6)).tolist() == np.eye(6).tolist()
/// True
#[pyfunction]
#[pyo3(signature = (xi, side="left"))]
fn se3_exp_jacobian<'py>(py: Python<'py>, xi: &Bound<'py, PyAny>, side: &str) -> PyResult<Mat<'py>> {
    let x = Vector6::from_row_slice(&vec1(xi, "xi", 6)?);
    Ok(mat_out(py, &lie::se3_exp_jacobian(&x, self::side(side)?).map_err(|e| err("xi", e))?))
}

/// Jacobian (6, 6) of log on SE(3) at a 4x4 matrix or a Pose: the inverse of exp's at ``log T``.
///
/// >>> import numpy as np, posekit
/// >>> T = posekit.se3_exp([1, 2, 3, 0.1, 0.2, 0.3])
/// >>> J = posekit.lie.se3_log_jacobian(T, side="right") @ posekit.lie.se3_exp_jacobian([1, 2, 3, 0.1, 0.2, 0.3], side="right")
/// >>> bool(np.allclose(J, np.eye(6)))
/// True
#[pyfunction]
#[pyo3(signature = (transform, side="left"))]
fn se3_log_jacobian<'py>(py: Python<'py>, transform: &Bound<'py, PyAny>, side: &str) -> PyResult<Mat<'py>> {
    let t = motion(transform, "transform")?;
    Ok(mat_out(py, &lie::se3_log_jacobian(&t, self::side(side)?).map_err(|e| err("transform", e))?))
}

/// Jacobians of ``T p = R p + t`` for one point: with respect to the motion (3, 6) and to the
/// point (3, 3): ``([I, -[T p]x], R)`` (left: the solver's point Jacobian) or ``([R, -R [p]x], R)``.
///
/// >>> import numpy as np, posekit
/// >>> J_T, J_p = posekit.lie.se3_act_jacobians(np.eye(4), [1.0, 0, 0])
/// >>> J_T.shape, (J_T @ [0, 1, 0, 0, 0, 0]).tolist()
/// ((3, 6), [0.0, 1.0, 0.0])
#[pyfunction]
#[pyo3(signature = (transform, point, side="left"))]
fn se3_act_jacobians<'py>(
    py: Python<'py>,
    transform: &Bound<'py, PyAny>,
    point: &Bound<'py, PyAny>,
    side: &str,
) -> PyResult<(Mat<'py>, Mat<'py>)> {
    let (jt, jp) =
        lie::se3_act_jacobians(&motion(transform, "transform")?, &v3(point, "point")?, self::side(side)?)
            .map_err(|e| err("point", e))?;
    Ok((mat_out(py, &jt), mat_out(py, &jp)))
}

/// Jacobians (6, 6) of the composition ``a @ b``: ``(I, Ad_a)`` (left) or ``(Ad_b^-1, I)`` (right).
///
/// >>> import numpy as np, posekit
/// >>> a = posekit.se3_exp([1, 0, 0, 0, 0, 0.5])
/// >>> Ja, Jb = posekit.lie.se3_compose_jacobians(a, np.eye(4))
/// >>> bool(np.allclose(Ja, np.eye(6))), Jb.shape
/// (True, (6, 6))
#[pyfunction]
#[pyo3(signature = (a, b, side="left"))]
fn se3_compose_jacobians<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    side: &str,
) -> PyResult<(Mat<'py>, Mat<'py>)> {
    let (ja, jb) = lie::se3_compose_jacobians(&motion(a, "a")?, &motion(b, "b")?, self::side(side)?)
        .map_err(|e| err("transform", e))?;
    Ok((mat_out(py, &ja), mat_out(py, &jb)))
}

/// Jacobian (6, 6) of the inverse: ``-Ad_T^-1`` (left) or ``-Ad_T`` (right).
///
/// >>> import numpy as np, posekit
/// >>> posekit.lie.se3_inverse_jacobian(np.eye(4)).tolist() == (-np.eye(6)).tolist()
/// True
#[pyfunction]
#[pyo3(signature = (transform, side="left"))]
fn se3_inverse_jacobian<'py>(
    py: Python<'py>,
    transform: &Bound<'py, PyAny>,
    side: &str,
) -> PyResult<Mat<'py>> {
    let j = lie::se3_inverse_jacobian(&motion(transform, "transform")?, self::side(side)?)
        .map_err(|e| err("transform", e))?;
    Ok(mat_out(py, &j))
}

/// Adds the `lie` submodule to `_posekit`.
pub(crate) fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
    let m = PyModule::new(parent.py(), "lie")?;
    m.add_function(wrap_pyfunction!(so3_exp_jacobian, &m)?)?;
    m.add_function(wrap_pyfunction!(so3_log_jacobian, &m)?)?;
    m.add_function(wrap_pyfunction!(so3_act_jacobians, &m)?)?;
    m.add_function(wrap_pyfunction!(so3_compose_jacobians, &m)?)?;
    m.add_function(wrap_pyfunction!(so3_inverse_jacobian, &m)?)?;
    m.add_function(wrap_pyfunction!(se3_exp_jacobian, &m)?)?;
    m.add_function(wrap_pyfunction!(se3_log_jacobian, &m)?)?;
    m.add_function(wrap_pyfunction!(se3_act_jacobians, &m)?)?;
    m.add_function(wrap_pyfunction!(se3_compose_jacobians, &m)?)?;
    m.add_function(wrap_pyfunction!(se3_inverse_jacobian, &m)?)?;
    parent.add_submodule(&m)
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
pub(crate) fn so3_exp<'py>(py: Python<'py>, w: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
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
pub(crate) fn so3_log<'py>(py: Python<'py>, R: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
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
pub(crate) fn se3_exp<'py>(py: Python<'py>, xi: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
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
pub(crate) fn se3_log<'py>(py: Python<'py>, T: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let r = rows::<4>(T, "T")?;
    if r.len() != 4 {
        return Err(verr("T: expected a 4x4 matrix".into()));
    }
    let m = Matrix4::from_fn(|i, j| r[i][j]);
    let t = Se3::try_from_matrix(&m).map_err(|e| err("T", e))?;
    Ok(arr1(py, t.log().map_err(|e| err("T", e))?.as_slice()))
}
