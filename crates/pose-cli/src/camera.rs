//! The camera of a command: a preset (`ipad-2@480x360`), intrinsics and distortion given on the
//! command line, or a file: the JSON `pose calibrate` writes, or OpenCV's calibration YAML
//! (`camera_matrix`, `distortion_coefficients`, as `cv::FileStorage` writes them).

use crate::args::DistortionModelArg;
use crate::error::CliError;
use pose_core::camera::presets::preset;
use pose_core::camera::{Camera, Distortion, DistortionModel, Intrinsics};

/// The camera options shared by `solve` and `track`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct CameraArgs {
    /// A built-in camera, optionally at another resolution: `ipad-2`, `iphone-4@352x288` (see `pose presets`).
    #[arg(long, value_name = "PRESET[@WxH]", group = "cam")]
    pub camera: Option<String>,
    /// Intrinsics in pixels: `fx,fy,cx,cy[,skew]`.
    #[arg(long, value_name = "FX,FY,CX,CY[,SKEW]", group = "cam", allow_hyphen_values = true)]
    pub intrinsics: Option<String>,
    /// Distortion with --intrinsics: OpenCV's `k1,k2,p1,p2[,k3]` (or the thesis' polynomial with
    /// --dist-model polynomial).
    #[arg(long, value_name = "K1,K2,...", requires = "intrinsics", allow_hyphen_values = true)]
    pub dist: Option<String>,
    /// The distortion model of --dist (default: the core's, brown).
    #[arg(long, value_enum, requires = "dist")]
    pub dist_model: Option<DistortionModelArg>,
    /// A calibration file: the JSON of `pose calibrate`, or OpenCV's YAML (camera_matrix, distortion_coefficients).
    #[arg(long, value_name = "FILE", group = "cam")]
    pub camera_file: Option<String>,
}

pub fn numbers(s: &str, what: &str) -> Result<Vec<f64>, CliError> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|x| !x.is_empty())
        .map(|x| {
            let v: f64 = x.parse().map_err(|_| CliError::Usage(format!("{what}: {x:?} is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(CliError::Usage(format!("{what}: {x} is not finite")))
            }
        })
        .collect()
}

fn distortion(d: &[f64], model: DistortionModel, what: &str) -> Result<Distortion<f64>, CliError> {
    Distortion::from_coefficients(model, d).map_err(|e| CliError::Usage(format!("{what}: {e}")))
}

impl CameraArgs {
    /// The camera, or a usage error saying which option is missing or wrong.
    pub fn camera(&self) -> Result<Camera<f64>, CliError> {
        if let Some(p) = &self.camera {
            return parse_preset(p);
        }
        if let Some(k) = &self.intrinsics {
            let v = numbers(k, "--intrinsics")?;
            if v.len() != 4 && v.len() != 5 {
                return Err(CliError::Usage(format!(
                    "--intrinsics: expected fx,fy,cx,cy[,skew], got {} numbers",
                    v.len()
                )));
            }
            let intr = Intrinsics::with_skew(v[0], v[1], v[2], v[3], v.get(4).copied().unwrap_or(0.0))
                .map_err(|e| CliError::Usage(format!("--intrinsics: {e}")))?;
            let d = match &self.dist {
                Some(d) => distortion(
                    &numbers(d, "--dist")?,
                    self.dist_model.map(|m| m.0).unwrap_or_default(),
                    "--dist",
                )?,
                None => Distortion::None,
            };
            return Ok(Camera { intrinsics: intr, distortion: d, size: None });
        }
        if let Some(f) = &self.camera_file {
            return read_camera_file(f);
        }
        Err(CliError::Usage(
            "a camera is needed: --camera PRESET[@WxH], --intrinsics fx,fy,cx,cy or --camera-file FILE"
                .into(),
        ))
    }
}

pub fn parse_preset(p: &str) -> Result<Camera<f64>, CliError> {
    let (name, size) = match p.split_once('@') {
        Some((n, s)) => {
            let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| {
                CliError::Usage(format!("--camera: expected PRESET@WIDTHxHEIGHT, got {p:?}"))
            })?;
            let w: u32 = w.parse().map_err(|_| CliError::Usage(format!("--camera: bad width {w:?}")))?;
            let h: u32 = h.parse().map_err(|_| CliError::Usage(format!("--camera: bad height {h:?}")))?;
            (n, Some((w, h)))
        }
        None => (p, None),
    };
    preset(name, size).map_err(|e| CliError::Usage(format!("--camera {p}: {e} (see `pose presets`)")))
}

/// A camera from a calibration file (JSON of `pose calibrate`, or OpenCV YAML).
pub fn read_camera_file(path: &str) -> Result<Camera<f64>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| CliError::Io(format!("{path}: {e}")))?;
    let bad = |reason: String| CliError::Input { file: path.into(), line: 1, reason };
    if text.trim_start().starts_with('{') {
        let record = crate::calibration_file::parse_camera(&text).map_err(|e| CliError::Input {
            file: path.into(),
            line: e.line() as u64,
            reason: e.to_string(),
        })?;
        return record.camera().map_err(|(what, e)| bad(format!("{what}: {e}")));
    }
    read_opencv_yaml(path, &text)
}

/// The `data: [...]` of an `!!opencv-matrix` node called `key`.
fn yaml_matrix(text: &str, key: &str) -> Option<(usize, Vec<f64>)> {
    let start = text.lines().position(|l| l.trim_start().starts_with(&format!("{key}:")))?;
    let rest: Vec<&str> = text.lines().skip(start).collect();
    let mut line = start + 1;
    let mut body = String::new();
    let mut in_data = false;
    for l in rest.iter().skip(1) {
        line += 1;
        let t = l.trim();
        if !in_data {
            if let Some(d) = t.strip_prefix("data:") {
                in_data = true;
                body.push_str(d);
                if d.contains(']') {
                    break;
                }
            } else if !l.starts_with(' ') && !l.starts_with('\t') {
                return None; // the next top-level key: no data here
            }
        } else {
            body.push(' ');
            body.push_str(t);
            if t.contains(']') {
                break;
            }
        }
    }
    let inner = body.trim().trim_start_matches('[').trim_end_matches(']');
    let v: Result<Vec<f64>, _> =
        inner.split(',').filter(|s| !s.trim().is_empty()).map(|s| s.trim().parse::<f64>()).collect();
    v.ok().map(|v| (line, v))
}

fn yaml_scalar(text: &str, key: &str) -> Option<f64> {
    text.lines()
        .find_map(|l| l.trim_start().strip_prefix(&format!("{key}:")).and_then(|v| v.trim().parse().ok()))
}

fn read_opencv_yaml(path: &str, text: &str) -> Result<Camera<f64>, CliError> {
    let bad = |line: u64, reason: String| CliError::Input { file: path.into(), line, reason };
    if !text.contains("camera_matrix") {
        return Err(bad(1, "neither posekit JSON nor OpenCV YAML with camera_matrix".into()));
    }
    let (line, k) =
        yaml_matrix(text, "camera_matrix").ok_or_else(|| bad(1, "camera_matrix: no data".into()))?;
    if k.len() != 9 {
        return Err(bad(line as u64, format!("camera_matrix: expected 9 numbers, got {}", k.len())));
    }
    let intr = Intrinsics::with_skew(k[0], k[4], k[2], k[5], k[1])
        .map_err(|e| bad(line as u64, format!("camera_matrix: {e}")))?;
    let d = match yaml_matrix(text, "distortion_coefficients") {
        Some((l, d)) => Distortion::from_coefficients(DistortionModel::Brown, &d)
            .map_err(|e| bad(l as u64, format!("distortion_coefficients: {e}")))?,
        None => Distortion::None,
    };
    let size = match (yaml_scalar(text, "image_width"), yaml_scalar(text, "image_height")) {
        (Some(w), Some(h)) => Some((w as u32, h as u32)),
        _ => None,
    };
    Ok(Camera { intrinsics: intr, distortion: d, size })
}
