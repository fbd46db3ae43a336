//! The camera of a command: a preset (`ipad-2@480x360`), intrinsics and distortion given on the
//! command line, or a file: the JSON `pose calibrate` writes, OpenCV's calibration YAML
//! (`camera_matrix`, `distortion_coefficients`, as `cv::FileStorage` writes them; the fisheye
//! model where the file says `fisheye_model: 1`, as OpenCV's calibration sample writes, or
//! `distortion_model: equidistant` / `fisheye`, as ROS' camera_info does), or COLMAP's
//! `cameras.txt` (the core's `Camera::from_colmap` maps its models).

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
    /// Distortion with --intrinsics: OpenCV's 4, 5, 8, 12 or 14 `distCoeffs` (`k1,k2,p1,p2[,k3[,k4,k5,k6[,s1..s4[,tau_x,tau_y]]]]`),
    /// cv2.fisheye's `k1,k2,k3,k4` with --fisheye, or the thesis' polynomial with --dist-model polynomial.
    #[arg(long, value_name = "K1,K2,...", requires = "intrinsics", allow_hyphen_values = true)]
    pub dist: Option<String>,
    /// The distortion model of --dist (default: the core's, brown).
    #[arg(long, value_enum, requires = "intrinsics")]
    pub dist_model: Option<DistortionModelArg>,
    /// The fisheye model (cv2.fisheye's): the same as --dist-model fisheye.
    #[arg(long, requires = "intrinsics", conflicts_with = "dist_model")]
    pub fisheye: bool,
    /// A calibration file: the JSON of `pose calibrate`, OpenCV's YAML (camera_matrix,
    /// distortion_coefficients; fisheye_model: 1 for cv2.fisheye's), or COLMAP's cameras.txt.
    #[arg(long, value_name = "FILE", group = "cam")]
    pub camera_file: Option<String>,
    /// The camera of a COLMAP cameras.txt holding several (its CAMERA_ID).
    #[arg(long, value_name = "ID", requires = "camera_file")]
    pub camera_id: Option<u64>,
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
            let model = if self.fisheye {
                DistortionModel::Fisheye
            } else {
                self.dist_model.map(|m| m.0).unwrap_or_default()
            };
            let d = match &self.dist {
                Some(d) => distortion(&numbers(d, "--dist")?, model, "--dist")?,
                // The fisheye model without coefficients is the equidistant lens.
                None => distortion(&[], model, "--dist-model")?,
            };
            return Ok(Camera { intrinsics: intr, distortion: d, size: None });
        }
        if let Some(f) = &self.camera_file {
            return read_camera_file(f, self.camera_id);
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

/// A camera from a calibration file (JSON of `pose calibrate`, OpenCV YAML, COLMAP cameras.txt;
/// `id` chooses the camera of a COLMAP file that has several).
pub fn read_camera_file(path: &str, id: Option<u64>) -> Result<Camera<f64>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| CliError::Io(format!("{path}: {e}")))?;
    if looks_like_colmap(&text) {
        return read_colmap(path, &text, id);
    }
    if id.is_some() {
        return Err(CliError::Usage(format!("--camera-id: {path} is not a COLMAP cameras.txt")));
    }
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
    // OpenCV's calibration sample writes `fisheye_model: 1`; ROS' camera_info names the model.
    let fisheye = yaml_scalar(text, "fisheye_model").is_some_and(|v| v != 0.0)
        || yaml_word(text, "distortion_model").is_some_and(|m| m == "fisheye" || m == "equidistant");
    let model = if fisheye { DistortionModel::Fisheye } else { DistortionModel::Brown };
    let d = match yaml_matrix(text, "distortion_coefficients") {
        Some((l, d)) => Distortion::from_coefficients(model, &d)
            .map_err(|e| bad(l as u64, format!("distortion_coefficients: {e}")))?,
        None if fisheye => Distortion::from_coefficients(model, &[])
            .map_err(|e| bad(1, format!("distortion_coefficients: {e}")))?,
        None => Distortion::None,
    };
    let size = match (yaml_scalar(text, "image_width"), yaml_scalar(text, "image_height")) {
        (Some(w), Some(h)) => Some((w as u32, h as u32)),
        _ => None,
    };
    Ok(Camera { intrinsics: intr, distortion: d, size })
}

/// A `key: word` line's word, quotes removed.
fn yaml_word<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    text.lines()
        .find_map(|l| l.trim_start().strip_prefix(key)?.trim_start().strip_prefix(':'))
        .map(|v| v.trim().trim_matches('"'))
}

/// COLMAP's `cameras.txt`: `#` comments, then `CAMERA_ID MODEL WIDTH HEIGHT PARAMS...` lines.
fn looks_like_colmap(text: &str) -> bool {
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')).peekable();
    lines.peek().is_some()
        && lines.all(|l| {
            let t: Vec<&str> = l.split_whitespace().collect();
            t.len() >= 5
                && t[0].parse::<u64>().is_ok()
                && t[1].chars().all(|c| c.is_ascii_uppercase() || c == '_')
                && t[2].parse::<u32>().is_ok()
        })
}

fn read_colmap(path: &str, text: &str, id: Option<u64>) -> Result<Camera<f64>, CliError> {
    let bad = |line: usize, reason: String| CliError::Input { file: path.into(), line: line as u64, reason };
    let mut cams = vec![];
    for (i, l) in text.lines().enumerate() {
        let l = l.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let t: Vec<&str> = l.split_whitespace().collect();
        let cam_id: u64 = t[0].parse().map_err(|_| bad(i + 1, format!("CAMERA_ID {:?}", t[0])))?;
        let w: u32 = t[2].parse().map_err(|_| bad(i + 1, format!("WIDTH {:?}", t[2])))?;
        let h: u32 = t[3].parse().map_err(|_| bad(i + 1, format!("HEIGHT {:?}", t[3])))?;
        let params: Vec<f64> = t[4..]
            .iter()
            .map(|x| x.parse::<f64>().map_err(|_| bad(i + 1, format!("parameter {x:?} is not a number"))))
            .collect::<Result<_, _>>()?;
        cams.push((i + 1, cam_id, t[1], w, h, params));
    }
    let chosen = match id {
        Some(id) => cams
            .iter()
            .find(|c| c.1 == id)
            .ok_or_else(|| CliError::Usage(format!("--camera-id {id}: no such camera in {path}")))?,
        None if cams.len() == 1 => &cams[0],
        None => {
            let ids: Vec<String> = cams.iter().map(|c| c.1.to_string()).collect();
            return Err(CliError::Usage(format!(
                "{path} holds {} cameras ({}): choose one with --camera-id",
                cams.len(),
                ids.join(", ")
            )));
        }
    };
    let (line, _, model, w, h, params) = chosen;
    Camera::from_colmap(model, *w, *h, params).map_err(|e| bad(*line, format!("{model}: {e}")))
}
