//! COLMAP's camera models (`cameras.txt`: `CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]`; COLMAP's
//! `src/colmap/sensor/models.h` gives each model's parameters) as posekit cameras:
//!
//! | COLMAP model | parameters | posekit |
//! |---|---|---|
//! | `SIMPLE_PINHOLE` | `f, cx, cy` | no distortion |
//! | `PINHOLE` | `fx, fy, cx, cy` | no distortion |
//! | `SIMPLE_RADIAL` | `f, cx, cy, k` | Brown-Conrady `k1` |
//! | `RADIAL` | `f, cx, cy, k1, k2` | Brown-Conrady `k1, k2` |
//! | `OPENCV` | `fx, fy, cx, cy, k1, k2, p1, p2` | Brown-Conrady |
//! | `FULL_OPENCV` | `fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6` | OpenCV's full model (8) |
//! | `OPENCV_FISHEYE` | `fx, fy, cx, cy, k1, k2, k3, k4` | fisheye |
//! | `SIMPLE_RADIAL_FISHEYE` | `f, cx, cy, k` | fisheye `k1` |
//! | `RADIAL_FISHEYE` | `f, cx, cy, k1, k2` | fisheye `k1, k2` |
//!
//! COLMAP puts the centre of the top-left pixel at `(0.5, 0.5)`, OpenCV (and posekit) at
//! `(0, 0)`: the principal point moves by half a pixel. `FOV`, `THIN_PRISM_FISHEYE` and
//! `RAD_TAN_THIN_PRISM_FISHEYE` have no posekit model and are refused by name.

use super::{Camera, Distortion, DistortionModel, Intrinsics};
use crate::{real::all_finite, Error, Real, Result};

/// The COLMAP models [`Camera::from_colmap`] takes, with their parameter counts.
///
/// ```
/// use pose_core::camera::colmap::MODELS;
/// assert!(MODELS.contains(&("OPENCV_FISHEYE", 8)));
/// ```
pub const MODELS: [(&str, usize); 9] = [
    ("SIMPLE_PINHOLE", 3),
    ("PINHOLE", 4),
    ("SIMPLE_RADIAL", 4),
    ("RADIAL", 5),
    ("OPENCV", 8),
    ("FULL_OPENCV", 12),
    ("OPENCV_FISHEYE", 8),
    ("SIMPLE_RADIAL_FISHEYE", 4),
    ("RADIAL_FISHEYE", 5),
];

impl<T: Real> Camera<T> {
    /// A camera from a COLMAP model name, its image size and its parameters (see the module
    /// docs); an unknown or unsupported model, a wrong parameter count, or non-finite values are
    /// [`Error::InvalidArgument`] / [`Error::NonFinite`].
    ///
    /// ```
    /// use pose_core::camera::{Camera, DistortionModel};
    /// // A cameras.txt line: 1 OPENCV_FISHEYE 1280 800 420 419 640.5 400.5 -0.01 0.02 -0.004 0.001
    /// let cam = Camera::from_colmap("OPENCV_FISHEYE", 1280, 800, &[420.0_f64, 419.0, 640.5, 400.5, -0.01, 0.02, -0.004, 0.001]).unwrap();
    /// assert_eq!((cam.intrinsics.cx, cam.intrinsics.cy), (640.0, 400.0)); // COLMAP's pixel centres
    /// assert_eq!(cam.distortion.model(), DistortionModel::Fisheye);
    /// assert_eq!(cam.size, Some((1280, 800)));
    /// assert!(Camera::<f64>::from_colmap("FOV", 640, 480, &[500.0, 500.0, 320.0, 240.0, 0.9]).is_err());
    /// assert!(Camera::<f64>::from_colmap("PINHOLE", 640, 480, &[500.0, 320.0, 240.0]).is_err());
    /// ```
    pub fn from_colmap(model: &str, width: u32, height: u32, params: &[T]) -> Result<Self> {
        let Some(&(_, n)) = MODELS.iter().find(|(m, _)| *m == model) else {
            return Err(Error::InvalidArgument {
                what: "COLMAP camera model",
                reason: "expected SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV, \
                         OPENCV_FISHEYE, SIMPLE_RADIAL_FISHEYE or RADIAL_FISHEYE (FOV and the thin-prism \
                         fisheye models have no posekit model)",
            });
        };
        if params.len() != n {
            return Err(Error::InvalidArgument {
                what: "COLMAP camera parameters",
                reason: "not the model's number of parameters (see pose_core::camera::colmap::MODELS)",
            });
        }
        if !all_finite(params) {
            return Err(Error::NonFinite { what: "COLMAP camera parameters" });
        }
        let half = T::lit(0.5);
        // (fx, fy, cx, cy) and the distortion parameters after them.
        let (f, rest) = if matches!(
            model,
            "SIMPLE_PINHOLE" | "SIMPLE_RADIAL" | "RADIAL" | "SIMPLE_RADIAL_FISHEYE" | "RADIAL_FISHEYE"
        ) {
            ([params[0], params[0], params[1], params[2]], &params[3..])
        } else {
            ([params[0], params[1], params[2], params[3]], &params[4..])
        };
        let k = Intrinsics::new(f[0], f[1], f[2] - half, f[3] - half)?;
        let z = T::zero();
        let distortion = match model {
            "SIMPLE_PINHOLE" | "PINHOLE" => Distortion::None,
            "SIMPLE_RADIAL" => Distortion::from_coefficients(DistortionModel::Brown, &[rest[0], z, z, z])?,
            "RADIAL" => Distortion::from_coefficients(DistortionModel::Brown, &[rest[0], rest[1], z, z])?,
            "OPENCV" => Distortion::from_coefficients(DistortionModel::Brown, rest)?,
            "FULL_OPENCV" => Distortion::from_coefficients(DistortionModel::Brown, rest)?,
            "OPENCV_FISHEYE" => Distortion::from_coefficients(DistortionModel::Fisheye, rest)?,
            "SIMPLE_RADIAL_FISHEYE" => {
                Distortion::from_coefficients(DistortionModel::Fisheye, &[rest[0], z, z, z])?
            }
            _ => Distortion::from_coefficients(DistortionModel::Fisheye, &[rest[0], rest[1], z, z])?,
        };
        Ok(Camera { intrinsics: k, distortion, size: Some((width, height)) })
    }
}
