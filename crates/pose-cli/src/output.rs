//! Pose records (the contract's JSON fields, or CSV columns) and output files written whole or
//! not at all (a temporary file beside the target, renamed when complete).

use crate::error::CliError;
use pose_core::solve::PoseEstimate;
use pose_core::EulerSequence;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// One frame's result, as the contract's JSON object.
#[derive(Serialize, Debug, Clone)]
pub struct PoseRecord {
    pub frame: serde_json::Value,
    pub method: String,
    #[serde(rename = "R")]
    pub r: [[f64; 3]; 3],
    pub t: [f64; 3],
    pub quaternion_wxyz: [f64; 4],
    pub rvec: [f64; 3],
    pub euler_zyx_deg: [f64; 3],
    pub camera_center: [f64; 3],
    pub rms_px: f64,
    pub inliers: usize,
    pub iterations: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracking: Option<&'static str>,
    /// `pose track`: which branch of a planar target's ambiguity the frame took.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub branch: Option<&'static str>,
    /// `pose track`: whether the planar branches fitted equally well within the noise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ambiguous: Option<bool>,
}

/// A frame id as JSON: a number when it is an integer, else the string.
pub fn frame_value(id: &str) -> serde_json::Value {
    id.parse::<i64>().map(serde_json::Value::from).unwrap_or_else(|_| serde_json::Value::from(id))
}

impl PoseRecord {
    pub fn new(frame: &str, e: &PoseEstimate<f64>, inliers: usize) -> Self {
        let m = e.pose.rotation.matrix();
        let zyx = EulerSequence::parse("ZYX").expect("ZYX is a sequence");
        let eul = e.pose.rotation.to_euler(zyx).solutions[0].map(f64::to_degrees);
        let c = e.pose.camera_center();
        let w = e.pose.rotation.log();
        PoseRecord {
            frame: frame_value(frame),
            method: e.method.to_string(),
            r: core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)])),
            t: [e.pose.translation.x, e.pose.translation.y, e.pose.translation.z],
            quaternion_wxyz: e.pose.rotation.to_quaternion().wxyz(),
            rvec: [w.x, w.y, w.z],
            euler_zyx_deg: eul,
            camera_center: [c.x, c.y, c.z],
            rms_px: e.rms_px,
            inliers,
            iterations: e.iterations,
            tracking: None,
            branch: None,
            ambiguous: None,
        }
    }
}

pub const CSV_HEADER: &str = "frame,method,r11,r12,r13,r21,r22,r23,r31,r32,r33,tx,ty,tz,qw,qx,qy,qz,\
rvec_x,rvec_y,rvec_z,yaw_z_deg,pitch_y_deg,roll_x_deg,center_x,center_y,center_z,rms_px,inliers,iterations,tracking,branch,ambiguous,error";

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Json,
    Csv,
}

/// Where results go: standard output, or a file that appears only when complete.
pub struct Sink {
    out: Box<dyn Write>,
    tmp: Option<(PathBuf, PathBuf)>,
    format: Format,
    started: bool,
}

impl Sink {
    pub fn new(output: Option<&str>, format: Format) -> Result<Self, CliError> {
        let (out, tmp): (Box<dyn Write>, _) = match output {
            None | Some("-") => (Box::new(std::io::BufWriter::new(std::io::stdout().lock())), None),
            Some(p) => {
                let (f, tmp) = create_temp(Path::new(p))?;
                (Box::new(std::io::BufWriter::new(f)), Some((tmp, PathBuf::from(p))))
            }
        };
        Ok(Sink { out, tmp, format, started: false })
    }

    fn header(&mut self) -> Result<(), CliError> {
        if !self.started {
            self.started = true;
            if self.format == Format::Csv {
                writeln!(self.out, "{CSV_HEADER}").map_err(io_err)?;
            }
        }
        Ok(())
    }

    pub fn pose(&mut self, r: &PoseRecord) -> Result<(), CliError> {
        self.header()?;
        match self.format {
            Format::Json => {
                serde_json::to_writer(&mut self.out, r).map_err(|e| CliError::Io(e.to_string()))?;
                writeln!(self.out).map_err(io_err)
            }
            Format::Csv => {
                let f = |x: f64| format!("{x}");
                let mut cells = vec![csv_field(&frame_text(&r.frame)), r.method.clone()];
                cells.extend(r.r.iter().flatten().map(|x| f(*x)));
                cells.extend(
                    r.t.iter()
                        .chain(&r.quaternion_wxyz)
                        .chain(&r.rvec)
                        .chain(&r.euler_zyx_deg)
                        .chain(&r.camera_center)
                        .map(|x| f(*x)),
                );
                cells.push(f(r.rms_px));
                cells.push(r.inliers.to_string());
                cells.push(r.iterations.to_string());
                cells.push(r.tracking.unwrap_or("").to_string());
                cells.push(r.branch.unwrap_or("").to_string());
                cells.push(r.ambiguous.map_or(String::new(), |b| b.to_string()));
                cells.push(String::new());
                writeln!(self.out, "{}", cells.join(",")).map_err(io_err)
            }
        }
    }

    /// A frame without a pose: a JSON object with `error`, or a CSV row with only the frame and
    /// the error.
    /// A frame without a pose: the core's message and, in JSON, its kind (`Error::kind`).
    pub fn failure(&mut self, frame: &str, e: &pose_core::Error) -> Result<(), CliError> {
        self.header()?;
        let reason = e.to_string();
        match self.format {
            Format::Json => {
                let v = serde_json::json!({ "frame": frame_value(frame), "error": reason, "kind": e.kind() });
                writeln!(self.out, "{v}").map_err(io_err)
            }
            Format::Csv => {
                let empty = CSV_HEADER.split(',').count() - 3;
                writeln!(self.out, "{},,{}{}", csv_field(frame), ",".repeat(empty), csv_field(&reason))
                    .map_err(io_err)
            }
        }
    }

    /// Flushes, and moves the temporary file into place.
    pub fn finish(mut self) -> Result<(), CliError> {
        self.header()?;
        self.out.flush().map_err(io_err)?;
        drop(std::mem::replace(&mut self.out, Box::new(std::io::sink())));
        if let Some((tmp, dest)) = self.tmp.take() {
            std::fs::rename(&tmp, &dest).map_err(|e| CliError::Io(format!("{}: {e}", dest.display())))?;
        }
        Ok(())
    }
}

impl Drop for Sink {
    fn drop(&mut self) {
        // Not finished (an error, a panic): never leave half a file.
        if let Some((tmp, _)) = self.tmp.take() {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

fn frame_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn io_err(e: std::io::Error) -> CliError {
    CliError::Io(e.to_string())
}

/// A new temporary file beside `dest` (same directory, so the rename is atomic).
pub fn create_temp(dest: &Path) -> Result<(std::fs::File, PathBuf), CliError> {
    let dir = dest.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name =
        dest.file_name().ok_or_else(|| CliError::Usage(format!("{}: not a file name", dest.display())))?;
    let tmp = dir.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    let f = std::fs::File::create(&tmp).map_err(|e| CliError::Io(format!("{}: {e}", dest.display())))?;
    Ok((f, tmp))
}

/// Writes `text` to `dest` whole or not at all.
pub fn write_atomic(dest: &str, text: &str) -> Result<(), CliError> {
    let (mut f, tmp) = create_temp(Path::new(dest))?;
    let r = f.write_all(text.as_bytes()).and_then(|_| f.sync_all());
    drop(f);
    if let Err(e) = r {
        let _ = std::fs::remove_file(&tmp);
        return Err(CliError::Io(format!("{dest}: {e}")));
    }
    std::fs::rename(&tmp, dest).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        CliError::Io(format!("{dest}: {e}"))
    })
}
