//! `pose convert`: a rotation from any representation to any other, through the core's
//! validated constructors (a matrix that is not a rotation, a quaternion far from unit norm, a
//! zero axis are errors, not silently "fixed").

use crate::camera::numbers;
use crate::error::CliError;
use nalgebra::{Matrix3, Vector3};
use pose_core::{EulerSequence, Rotation, UnitQuaternion};

/// A representation named on the command line.
#[derive(Clone, Debug, PartialEq)]
pub enum Repr {
    /// `quat` or `quat-wxyz`: scalar first, as the seeds and the Rust API.
    QuatWxyz,
    /// `quat-xyzw`: scalar last, as scipy and ROS.
    QuatXyzw,
    /// `matrix`: 9 numbers, row-major.
    Matrix,
    /// `rotvec`: the rotation vector (radians), OpenCV's rvec.
    Rotvec,
    /// `axis-angle`: unit axis x, y, z then the angle.
    AxisAngle,
    /// `euler:SEQ`: three angles in a scipy sequence ("ZYX" intrinsic, "xyz" extrinsic).
    Euler(String),
}

pub fn parse_repr(s: &str) -> Result<Repr, String> {
    Ok(match s {
        "quat" | "quat-wxyz" | "wxyz" => Repr::QuatWxyz,
        "quat-xyzw" | "xyzw" => Repr::QuatXyzw,
        "matrix" => Repr::Matrix,
        "rotvec" => Repr::Rotvec,
        "axis-angle" => Repr::AxisAngle,
        e if e.starts_with("euler:") => {
            let seq = &e[6..];
            EulerSequence::parse(seq)
                .map_err(|_| format!("{seq:?} is not an Euler sequence (e.g. ZYX, xyz, ZXZ)"))?;
            Repr::Euler(seq.to_string())
        }
        other => {
            return Err(format!(
                "{other:?}: expected quat (= quat-wxyz), quat-xyzw, matrix, rotvec, axis-angle or euler:SEQ"
            ))
        }
    })
}

fn count(r: &Repr) -> usize {
    match r {
        Repr::QuatWxyz | Repr::QuatXyzw | Repr::AxisAngle => 4,
        Repr::Matrix => 9,
        Repr::Rotvec | Repr::Euler(_) => 3,
    }
}

/// Converts `values` (numbers, separated by spaces or commas) from `from` to `to`; angles of
/// Euler and axis-angle in degrees unless `radians`. Returns the lines to print.
pub fn convert(
    from: &Repr,
    to: &Repr,
    values: &[String],
    radians: bool,
    all: bool,
) -> Result<Vec<String>, CliError> {
    let v = numbers(&values.join(" "), "VALUES")?;
    if v.len() != count(from) {
        return Err(CliError::Usage(format!(
            "VALUES: {from:?} takes {} numbers, got {}",
            count(from),
            v.len()
        )));
    }
    let ang = |x: f64| if radians { x } else { x.to_radians() };
    let bad = |e: pose_core::Error| CliError::Usage(format!("VALUES: {e}"));
    let r: Rotation<f64> = match from {
        Repr::QuatWxyz => UnitQuaternion::try_new(v[0], v[1], v[2], v[3]).map_err(bad)?.into(),
        Repr::QuatXyzw => UnitQuaternion::try_new(v[3], v[0], v[1], v[2]).map_err(bad)?.into(),
        Repr::Matrix => Rotation::try_from_matrix(&Matrix3::from_row_slice(&v)).map_err(bad)?,
        Repr::Rotvec => Rotation::from_rotation_vector(&Vector3::new(v[0], v[1], v[2])).map_err(bad)?,
        Repr::AxisAngle => {
            Rotation::from_axis_angle(&Vector3::new(v[0], v[1], v[2]), ang(v[3])).map_err(bad)?
        }
        Repr::Euler(seq) => {
            Rotation::from_euler(EulerSequence::parse(seq).map_err(bad)?, [ang(v[0]), ang(v[1]), ang(v[2])])
                .map_err(bad)?
        }
    };
    let out = |x: f64| if radians { x } else { x.to_degrees() };
    let join = |xs: &[f64]| xs.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(" ");
    Ok(match to {
        Repr::QuatWxyz => vec![join(&r.to_quaternion().wxyz())],
        Repr::QuatXyzw => vec![join(&r.to_quaternion().xyzw())],
        Repr::Matrix => {
            let m = r.matrix();
            (0..3).map(|i| join(&[m[(i, 0)], m[(i, 1)], m[(i, 2)]])).collect()
        }
        Repr::Rotvec => {
            let w = r.log();
            vec![join(&[w.x, w.y, w.z])]
        }
        Repr::AxisAngle => {
            let (a, th) = r.to_axis_angle();
            vec![join(&[a.x, a.y, a.z, out(th)])]
        }
        Repr::Euler(seq) => {
            let d = r.to_euler(EulerSequence::parse(seq).map_err(bad)?);
            let mut lines = vec![join(&d.solutions[0].map(out))];
            if d.gimbal_lock {
                eprintln!("pose convert: gimbal lock: the first and third angles are not separable (their sum or difference is what is fixed)");
            }
            if all {
                lines.push(join(&d.solutions[1].map(out)));
            }
            lines
        }
    })
}
