//! The calibration file (`format: "posekit-calibration-1"`, docs/contracts.md): one serde
//! struct that `pose calibrate` writes and `--camera-file` reads, so that the two directions
//! cannot drift. A file holding only the `camera` object's fields is read too.

use pose_core::calib::Calibration;
use pose_core::camera::{Camera, Distortion, DistortionModel, Intrinsics};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The format tag of the files `pose calibrate` writes.
pub const FORMAT: &str = "posekit-calibration-1";

/// The whole file.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct CalibrationFile {
    /// [`FORMAT`].
    pub format: String,
    /// The camera.
    pub camera: CameraRecord,
    /// RMS reprojection error over every view (pixels).
    pub rms_px: f64,
    /// Levenberg-Marquardt iterations.
    pub iterations: usize,
    /// The standard error of each estimated parameter, by the core's parameter names.
    pub std: BTreeMap<String, f64>,
    /// Each view's pose (OpenCV's rvec, tvec) and RMS error.
    pub views: Vec<ViewRecord>,
}

/// The camera: intrinsics in pixels, the distortion model's name and its coefficients (the core's
/// [`Distortion::coefficients`]), the image size when known.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct CameraRecord {
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    #[serde(default)]
    pub skew: f64,
    /// `brown` (OpenCV's `k1, k2, p1, p2, k3`) or `polynomial`; absent means `brown`, an unknown
    /// name is an error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    #[serde(default)]
    pub dist: Vec<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<u32>,
}

/// One view of the calibration target.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct ViewRecord {
    /// The CSV's `view` value (a number when it reads as one).
    pub view: serde_json::Value,
    pub rvec: [f64; 3],
    pub tvec: [f64; 3],
    pub rms_px: f64,
}

impl CameraRecord {
    /// The record of a camera.
    pub fn new(camera: &Camera<f64>) -> Self {
        let k = camera.intrinsics;
        CameraRecord {
            fx: k.fx,
            fy: k.fy,
            cx: k.cx,
            cy: k.cy,
            skew: k.skew,
            model: Some(camera.distortion.model().name().to_string()),
            dist: camera.distortion.coefficients().to_vec(),
            width: camera.size.map(|s| s.0),
            height: camera.size.map(|s| s.1),
        }
    }

    /// The camera it describes; the core says what is wrong (`what` names the field).
    pub fn camera(&self) -> Result<Camera<f64>, (&'static str, pose_core::Error)> {
        let intrinsics = Intrinsics::with_skew(self.fx, self.fy, self.cx, self.cy, self.skew)
            .map_err(|e| ("camera", e))?;
        let model = match &self.model {
            Some(m) => DistortionModel::parse(m).map_err(|e| ("camera.model", e))?,
            None => DistortionModel::default(),
        };
        let distortion = Distortion::from_coefficients(model, &self.dist).map_err(|e| ("camera.dist", e))?;
        let size = self.width.zip(self.height);
        Ok(Camera { intrinsics, distortion, size })
    }
}

impl CalibrationFile {
    /// The file of a calibration, its views named by `ids`.
    pub fn new(cal: &Calibration<f64>, ids: &[&str]) -> Self {
        let views = ids
            .iter()
            .zip(&cal.poses)
            .zip(&cal.per_view_rms_px)
            .map(|((id, p), r)| {
                let w = p.rotation.log();
                let t = p.translation;
                ViewRecord {
                    view: crate::output::frame_value(id),
                    rvec: [w.x, w.y, w.z],
                    tvec: [t.x, t.y, t.z],
                    rms_px: *r,
                }
            })
            .collect();
        CalibrationFile {
            format: FORMAT.into(),
            camera: CameraRecord::new(&cal.camera),
            rms_px: cal.rms_px,
            iterations: cal.iterations,
            std: cal.parameter_names.iter().zip(&cal.std).map(|(n, s)| (n.to_string(), *s)).collect(),
            views,
        }
    }
}

/// The camera record of a JSON calibration file (whole, or the camera object alone). A syntax
/// error keeps its line; a missing or mistyped field is named (serde's untagged enums would
/// lose both).
pub fn parse_camera(text: &str) -> Result<CameraRecord, serde_json::Error> {
    let mut v: serde_json::Value = serde_json::from_str(text)?;
    let camera = match v.get_mut("camera") {
        Some(c) => c.take(),
        None => v,
    };
    serde_json::from_value(camera)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pose_core::camera::{BrownConrady, RadialPolynomial};

    fn round_trip(camera: Camera<f64>) {
        let text = serde_json::to_string(&CameraRecord::new(&camera)).unwrap();
        assert_eq!(parse_camera(&text).unwrap().camera().unwrap(), camera, "{text}");
        let whole = format!("{{\"format\": \"{FORMAT}\", \"camera\": {text}}}");
        assert_eq!(parse_camera(&whole).unwrap().camera().unwrap(), camera, "{whole}");
    }

    #[test]
    fn every_model_reads_back_as_written() {
        let k = Intrinsics::with_skew(800.0, 810.0, 320.0, 240.0, 0.5).unwrap();
        round_trip(Camera { intrinsics: k, distortion: Distortion::None, size: None });
        let b = BrownConrady::new(-0.25, 0.1, 1e-3, -2e-3, 0.01).unwrap();
        round_trip(Camera { intrinsics: k, distortion: Distortion::BrownConrady(b), size: Some((640, 480)) });
        let p = RadialPolynomial::new(&[1e-4, -2e-8, 3e-12]).unwrap();
        round_trip(Camera { intrinsics: k, distortion: Distortion::Polynomial(p), size: None });
        // OpenCV's full model (14 values) and the fisheye model keep their vectors and names.
        let c = [
            -0.28, 0.07, 0.0018, -0.0003, 0.05, 0.12, -0.02, 0.01, 0.002, -0.0004, -0.0015, 0.0003, 0.01,
            -0.015,
        ];
        let f = pose_core::camera::FullOpenCv::from_opencv(&c).unwrap();
        round_trip(Camera { intrinsics: k, distortion: Distortion::FullOpenCv(f), size: None });
        let f = pose_core::camera::Fisheye::from_opencv(&[-0.012, 0.021, -0.0043, 0.0011]).unwrap();
        round_trip(Camera { intrinsics: k, distortion: Distortion::Fisheye(f), size: None });
    }

    #[test]
    fn unknown_model_is_refused_not_taken_for_brown() {
        let r = parse_camera(
            r#"{"fx": 800, "fy": 800, "cx": 320, "cy": 240, "model": "kannala-brandt", "dist": [0.1, 0, 0, 0]}"#,
        )
        .unwrap();
        assert_eq!(r.camera().unwrap_err().0, "camera.model");
    }
}
