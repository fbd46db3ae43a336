//! The `posekit` Python module: thin bindings over pose-core (docs/contracts.md, "The Python module").
//!
//! Nothing here computes a pose: arguments are converted (float32 or float64 numpy arrays of
//! any memory order, checked for shape), the core is called, and its result is wrapped. Every
//! core error becomes a `ValueError` naming the argument or the reason.
//!
//! `convert` (numpy in, the core's errors out), `camera`, `pose`, `solve`, `calibration`,
//! `rotation` (scipy's `Rotation`, `Slerp`, `RotationSpline`), `lie` (exp, log and the
//! Jacobians), `cv` (the helpers of `posekit.cv`), `bench` (the probes of
//! `benches/peers/compare.py`); this file registers them.

use nalgebra::{Matrix3, Matrix3x4, Matrix6, Vector2, Vector3};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods, ToPyArray,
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

mod bench;
mod calibration;
mod camera;
mod convert;
mod cv;
mod lie;
mod pose;
mod rigid;
mod rotation;
mod solve;
mod track;
use bench::*;
use calibration::*;
use camera::*;
use convert::*;
use cv::*;
use lie::{se3_exp, se3_log, so3_exp, so3_log};
use pose::*;
use rigid::RigidTransform;
use rotation::{Rotation, RotationSpline, Slerp};
use solve::*;
use track::{_square_side, solve_pnp_generic, solve_square_marker, TrackResult, Tracker};

pub(crate) type Arr1<'py> = Bound<'py, PyArray1<f64>>;
pub(crate) type Arr2<'py> = Bound<'py, PyArray2<f64>>;

pyo3::create_exception!(
    posekit,
    SolveError,
    PyValueError,
    "The input was well formed but no pose could be found: a degenerate scene, a singular system, \
     no convergence, no consensus, points behind the camera, or no pose that fits the points (an \
     RMS error above the acceptance limit). A subclass of ValueError."
);

#[pymodule]
fn _posekit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("SolveError", m.py().get_type::<SolveError>())?;
    m.add_class::<Camera>()?;
    m.add_class::<Pose>()?;
    m.add_class::<Rotation>()?;
    m.add_class::<RigidTransform>()?;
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
    m.add_function(wrap_pyfunction!(solve_pnp_generic, m)?)?;
    m.add_function(wrap_pyfunction!(solve_square_marker, m)?)?;
    m.add_function(wrap_pyfunction!(_square_side, m)?)?;
    m.add_class::<Tracker>()?;
    m.add_class::<TrackResult>()?;
    m.add_function(wrap_pyfunction!(softposit, m)?)?;
    m.add_function(wrap_pyfunction!(register_3d3d, m)?)?;
    m.add_function(wrap_pyfunction!(dlt_projection, m)?)?;
    m.add_function(wrap_pyfunction!(decompose_projection, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate_zhang, m)?)?;
    m.add_function(wrap_pyfunction!(_calibrate_opencv, m)?)?;
    m.add_function(wrap_pyfunction!(_solve_p3p, m)?)?;
    m.add_function(wrap_pyfunction!(_rodrigues, m)?)?;
    m.add_function(wrap_pyfunction!(_camera, m)?)?;
    m.add_function(wrap_pyfunction!(_project_points, m)?)?;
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
    m.add("_CALIB_FLAG_NAMES", pose_core::calib::OpenCvFlags::names().collect::<Vec<_>>())?;
    // The tracker's defaults, read from the core likewise.
    m.add("TRACKER_DEFAULTS", track::options_dict(m.py(), &pose_core::track::TrackerOptions::default())?)?;
    m.add("DISTORTION_MODELS", DistortionModel::ALL.iter().map(|m| m.name()).collect::<Vec<_>>())?;
    Ok(())
}
