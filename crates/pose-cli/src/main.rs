//! `pose`: camera poses from CSV files (docs/contracts.md, "The command line"). Every computation is the
//! core's (`pose_core::solve`, `pose_core::calib`); this crate reads, reports and writes.

mod args;
mod calibration_file;
mod camera;
mod convert;
mod error;
mod input;
mod output;
mod plot;

use args::{DistortionModelArg, MethodArg};
use camera::CameraArgs;
use clap::{Parser, Subcommand};
use error::CliError;
use input::{Frame, FrameReader};
use nalgebra::Vector2;
use output::{Format, PoseRecord, Sink};
use pose_core::camera::Camera;
use pose_core::refine::Options;
use pose_core::solve::{
    ransac_options_px, solve_pnp_pixels, solve_pnp_ransac_pixels, Method, PixelFrame, PoseEstimate,
    DEFAULT_RANSAC_THRESHOLD_PX,
};
use pose_core::Se3;
use rayon::prelude::*;
use std::io::IsTerminal;

const ABOUT: &str = "Camera poses from 2D-3D correspondences in CSV files.

A pose maps world to camera: X_cam = R X + t (OpenCV's convention; rvec/tvec are not the camera
position, camera_center = -R^T t is). Quaternions are printed as w, x, y, z.";

const EXAMPLES: &str = "Examples:
  pose demo
  pose solve points.csv --camera ipad-2@960x720
  pose solve points.csv --intrinsics 800,800,320,240 --dist -0.2,0.05,0,0 --format csv --output poses.csv
  pose solve noisy.csv --camera iphone-4 --ransac --threshold 3 --plot fit.svg
  pose track video.csv --camera-file calib.json
  pose calibrate corners.csv --radial 2 --output calib.json
  pose convert --from quat --to euler:ZYX 0.9239 0 0 0.3827
  pose presets";

#[derive(Parser, Debug)]
#[command(name = "pose", version, about = ABOUT, after_help = EXAMPLES, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Debug)]
struct SolveArgs {
    /// CSV with a header and the columns X,Y,Z,u,v (any order; optional `frame` and `id`; `#`
    /// comments); `-` reads standard input.
    file: String,
    #[command(flatten)]
    camera: CameraArgs,
    /// The pose method.
    #[arg(long, value_enum, default_value_t = MethodArg(Method::Auto))]
    method: MethodArg,
    /// JSON Lines (one object per frame) or CSV (one row per frame).
    #[arg(long, value_enum, default_value = "json")]
    format: Format,
    /// Write here instead of standard output (whole or not at all).
    #[arg(long, short)]
    output: Option<String>,
    /// An SVG of observed against reprojected points and the residuals, per frame.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<String>,
}

#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  pose solve points.csv --camera ipad-2
  pose solve frames.csv --camera iphone-4@352x288 --format csv -o poses.csv
  pose solve outliers.csv --intrinsics 800,800,320,240 --ransac --threshold 3 --seed 7
  cat points.csv | pose solve - --camera-file left_intrinsics.yml --plot fit.svg")]
struct SolveCmd {
    #[command(flatten)]
    common: SolveArgs,
    /// RANSAC (P3P samples, the solver on the inliers) for data with outliers.
    #[arg(long)]
    ransac: bool,
    /// RANSAC inlier threshold in pixels (default: the core's DEFAULT_RANSAC_THRESHOLD_PX).
    #[arg(long, value_name = "PX", requires = "ransac", allow_hyphen_values = true)]
    threshold: Option<f64>,
    /// RANSAC confidence in (0, 1) (default: the core's).
    #[arg(long, value_name = "C", requires = "ransac", allow_hyphen_values = true)]
    confidence: Option<f64>,
    /// RANSAC seed (runs are reproducible).
    #[arg(long, value_name = "S", requires = "ransac")]
    seed: Option<u64>,
}

#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  pose track video.csv --camera ipad-2@960x720
  pose track video.csv --camera-file calib.json --lost-rms 3 --format csv -o track.csv")]
struct TrackCmd {
    #[command(flatten)]
    common: SolveArgs,
    /// A frame whose refined RMS error exceeds this (pixels) is lost and solved again from
    /// scratch (default: the core's DEFAULT_LOST_RMS_PX).
    #[arg(long, value_name = "PX", allow_hyphen_values = true)]
    lost_rms: Option<f64>,
    /// The prediction of each frame: `constant` (the last pose) or `velocity` (the last motion
    /// once more) (default: the core's TrackerOptions).
    #[arg(long, value_name = "MODEL")]
    motion: Option<String>,
    /// Smooth the reported poses with the One-Euro filter (the core's defaults): less shake at
    /// rest, at most a frame of lag after a sudden motion (BENCHMARKS.md, "Tracking").
    #[arg(long)]
    smooth: bool,
    /// The corners' expected noise in pixels: planar branches whose fits differ by less than
    /// three of it are ambiguous, and the one continuing the motion is kept (default: the
    /// core's).
    #[arg(long, value_name = "PX", allow_hyphen_values = true)]
    noise_px: Option<f64>,
}

#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  pose calibrate corners.csv --output calib.json
  pose calibrate corners.csv --radial 3 --tangential --plot views.svg
  pose calibrate corners.csv --opencv-flags CALIB_RATIONAL_MODEL --image-size 640x480
  pose calibrate corners.csv --fisheye --image-size 1280x800
  pose solve points.csv --camera-file calib.json")]
struct CalibrateCmd {
    /// CSV with a header and the columns view,X,Y,u,v (a planar target) or view,X,Y,Z,u,v with Z = 0.
    file: String,
    /// Radial coefficients: Brown-Conrady k1..k3 (0-3), or the thesis' polynomial terms (1-8)
    /// (default: the core's, Zhang's k1, k2).
    #[arg(long)]
    radial: Option<usize>,
    /// Estimate the skew.
    #[arg(long)]
    skew: bool,
    /// Estimate tangential distortion p1, p2 (Brown-Conrady).
    #[arg(long)]
    tangential: bool,
    /// The distortion model (default: the core's, brown).
    #[arg(long, value_enum)]
    dist_model: Option<DistortionModelArg>,
    /// OpenCV's calibration flags by name, comma-separated (CALIB_RATIONAL_MODEL,
    /// CALIB_THIN_PRISM_MODEL, CALIB_TILTED_MODEL, CALIB_FIX_K1..K6, CALIB_ZERO_TANGENT_DIST,
    /// CALIB_FIX_PRINCIPAL_POINT, ...): OpenCV's model, k1, k2, p1, p2, k3 and the flags'
    /// terms, as cv2.calibrateCamera calibrates it. Needs --image-size.
    #[arg(long, value_name = "NAME,...", requires = "image_size", conflicts_with_all = ["radial", "tangential", "dist_model"])]
    opencv_flags: Option<String>,
    /// Calibrate cv2.fisheye's model (k1..k4; the skew with --skew), started as OpenCV does from
    /// the image size; --opencv-flags may add its flags (CALIB_FIX_K1..K4, ...).
    #[arg(long, requires = "image_size", conflicts_with_all = ["radial", "tangential", "dist_model"])]
    fisheye: bool,
    /// The image size, WIDTHxHEIGHT: where a held principal point sits, where the fisheye
    /// calibration starts, and the calibration file's width and height.
    #[arg(long, value_name = "WxH")]
    image_size: Option<String>,
    /// Write the calibration JSON here (whole or not at all) instead of standard output.
    #[arg(long, short)]
    output: Option<String>,
    /// An SVG of observed against reprojected corners and the residuals, per view.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<String>,
}

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Representations: quat (= quat-wxyz, scalar first), quat-xyzw (scalar last, as scipy),
matrix (9 numbers, row-major), rotvec (radians, OpenCV's rvec), axis-angle (x y z angle),
euler:SEQ (a scipy sequence: ZYX intrinsic, xyz extrinsic). Angles of euler and axis-angle are
in degrees unless --radians.

Examples:
  pose convert --from quat --to euler:ZYX 0.9239 0 0 0.3827
  pose convert --from euler:ZYX --to matrix 45 0 0
  pose convert --from rotvec --to quat-xyzw 0 0 0.785398
  pose convert --from matrix --to axis-angle 0,-1,0,1,0,0,0,0,1"
)]
struct ConvertCmd {
    #[arg(long, value_parser = convert::parse_repr)]
    from: convert::Repr,
    #[arg(long, value_parser = convert::parse_repr)]
    to: convert::Repr,
    /// Angles in radians (default degrees) for euler and axis-angle.
    #[arg(long)]
    radians: bool,
    /// For euler output, print the second solution too.
    #[arg(long)]
    all: bool,
    /// The numbers (spaces or commas).
    #[arg(required = true, allow_hyphen_values = true, num_args = 1..)]
    values: Vec<String>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Solve one pose per frame (frames in parallel, output in frame order).
    Solve(SolveCmd),
    /// Solve frames in order, each from the previous pose; report lost frames.
    Track(TrackCmd),
    /// Zhang's calibration from views of a planar target.
    Calibrate(CalibrateCmd),
    /// Convert a rotation between representations.
    Convert(ConvertCmd),
    /// List the built-in cameras (the thesis' devices).
    #[command(after_help = "Examples:\n  pose presets\n  pose solve points.csv --camera ipad-2@480x360")]
    Presets,
    /// Solve the bundled sample scene with the iPad 2 preset and print the pose.
    #[command(after_help = "Examples:\n  pose demo")]
    Demo,
}

fn main() {
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Solve(c) => solve(c),
        Command::Track(c) => track(c),
        Command::Calibrate(c) => calibrate(c),
        Command::Convert(c) => convert::convert(&c.from, &c.to, &c.values, c.radians, c.all).map(|lines| {
            for l in lines {
                println!("{l}");
            }
        }),
        Command::Presets => {
            presets();
            Ok(())
        }
        Command::Demo => demo(),
    };
    if let Err(e) = r {
        eprintln!("pose: {e}");
        std::process::exit(e.status());
    }
}

/// Frames are solved in parallel in chunks of this many, so that memory stays bounded by a
/// chunk whatever the input's size.
const CHUNK_FRAMES: usize = 256;
const CHUNK_POINTS: usize = 1 << 18;

fn progress(len: Option<u64>) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len.unwrap_or(0));
    pb.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {bytes}/{total_bytes} {wide_bar} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    pb.tick(); // drawn at once, however short the run
    pb
}

fn residual_panel(
    f: &Frame,
    cam: &Camera<f64>,
    pose: &Se3<f64>,
    rms: f64,
    inlier: Option<Vec<bool>>,
    title: String,
) -> plot::Panel {
    let reprojected =
        f.points.iter().enumerate().map(|(i, p)| cam.project(&pose.transform_point(p), i).ok()).collect();
    plot::Panel { title, observed: f.pixels.clone(), reprojected, inlier, rms_px: Some(rms) }
}

const MAX_PLOT: usize = 24;

/// A frame's estimate and, for RANSAC, its inlier mask.
type FrameResult = Result<(PoseEstimate<f64>, Option<Vec<bool>>), pose_core::Error>;

struct Report {
    file: String,
    failed: Vec<String>,
    total: usize,
}

impl Report {
    fn fail(&mut self, f: &Frame, reason: &str) {
        eprintln!("{}:{}: frame {}: {reason}", self.file, f.line, f.id);
        self.failed.push(f.id.clone());
    }
    fn finish(self, what: &str) -> Result<(), CliError> {
        if self.failed.is_empty() {
            return Ok(());
        }
        let list: Vec<&str> = self.failed.iter().take(10).map(String::as_str).collect();
        Err(CliError::Frames(format!(
            "{} of {} frames have no {what} ({}{})",
            self.failed.len(),
            self.total,
            list.join(", "),
            if self.failed.len() > 10 { ", ..." } else { "" }
        )))
    }
}

/// The end of `solve` and `track`: the progress bar cleared, an input without data rows
/// refused, the output moved into place (whole or not at all), the plot written.
fn finish_frames(
    pb: indicatif::ProgressBar,
    report: &Report,
    sink: Sink,
    plot_path: Option<&str>,
    panels: &[plot::Panel],
    size: Option<(u32, u32)>,
    what: &str,
) -> Result<(), CliError> {
    pb.finish_and_clear();
    if report.total == 0 {
        return Err(CliError::Input {
            file: report.file.clone(),
            line: 1,
            reason: "no data rows after the header".into(),
        });
    }
    sink.finish()?;
    if let Some(p) = plot_path {
        plot::write(p, panels, size, what)?;
    }
    Ok(())
}

fn solve(c: SolveCmd) -> Result<(), CliError> {
    let a = &c.common;
    let cam = a.camera.camera()?;
    let method = a.method.0;
    if c.ransac {
        method.check_ransac().map_err(|e| CliError::Usage(format!("--method with --ransac: {e}")))?;
    }
    let mut ro = ransac_options_px(&cam, c.threshold.unwrap_or(DEFAULT_RANSAC_THRESHOLD_PX))
        .map_err(|e| CliError::Usage(format!("--threshold: {e}")))?;
    if let Some(conf) = c.confidence {
        ro.confidence = conf;
        ro.validate().map_err(|e| CliError::Usage(format!("--confidence {conf}: {e}")))?;
    }
    if let Some(s) = c.seed {
        ro.seed = s;
    }
    let (mut reader, len) = FrameReader::new(&a.file, "frame", false, true)?;
    let mut sink = Sink::new(a.output.as_deref(), a.format)?;
    let pb = progress(len);
    let options = Options::default();
    let mut report = Report { file: a.file.clone(), failed: vec![], total: 0 };
    let mut panels = vec![];
    let mut chunk: Vec<Frame> = Vec::with_capacity(CHUNK_FRAMES);
    let mut end = false;
    while !end {
        chunk.clear();
        let mut points = 0;
        while chunk.len() < CHUNK_FRAMES && points < CHUNK_POINTS {
            match reader.next_frame()? {
                Some(f) => {
                    points += f.points.len();
                    chunk.push(f);
                }
                None => {
                    end = true;
                    break;
                }
            }
        }
        let results: Vec<FrameResult> = chunk
            .par_iter()
            .map(|f| {
                if c.ransac {
                    solve_pnp_ransac_pixels(&f.points, &f.pixels, &cam, &ro, &options)
                        .map(|(e, m)| (e, Some(m)))
                } else {
                    solve_pnp_pixels(&f.points, &f.pixels, &cam, method, &options).map(|e| (e, None))
                }
            })
            .collect();
        for (f, r) in chunk.iter().zip(results) {
            report.total += 1;
            match r {
                Ok((e, mask)) => {
                    let inliers = mask.as_ref().map_or(f.points.len(), |m| m.iter().filter(|x| **x).count());
                    sink.pose(&PoseRecord::new(&f.id, &e, inliers))?;
                    if a.plot.is_some() && panels.len() < MAX_PLOT {
                        panels.push(residual_panel(
                            f,
                            &cam,
                            &e.pose,
                            e.rms_px,
                            mask,
                            format!("frame {}", f.id),
                        ));
                    }
                }
                Err(e) => {
                    report.fail(f, &e.to_string());
                    sink.failure(&f.id, &e)?;
                }
            }
        }
        pb.set_position(reader.position);
    }
    finish_frames(pb, &report, sink, a.plot.as_deref(), &panels, cam.size, "solve")?;
    report.finish("pose")
}

fn track(c: TrackCmd) -> Result<(), CliError> {
    use pose_core::track::{Motion, Smoothing, TrackStatus, Tracker, TrackerOptions};
    let a = &c.common;
    let cam = a.camera.camera()?;
    let method = a.method.0;
    let mut o = TrackerOptions::<f64>::default();
    if let Some(lost) = c.lost_rms {
        o.lost_rms_px = lost;
    }
    if let Some(m) = &c.motion {
        o.motion = m.parse::<Motion>().map_err(|e| CliError::Usage(format!("--motion: {e}")))?;
    }
    if let Some(n) = c.noise_px {
        o.noise_px = n;
    }
    if c.smooth {
        o.smoothing = Smoothing::one_euro();
    }
    // The solve from scratch with the method's options, as `pose solve`; the refinement of
    // each frame with its solver (a named patent iteration, or the default).
    let options = Options::default();
    o.refine = method.options(&options);
    let lost = o.lost_rms_px;
    // The options' ranges are the core's (TrackerOptions::validate names the option).
    let mut tracker =
        Tracker::for_camera(&cam, o).map_err(|e| CliError::Usage(format!("pose track: {e}")))?;
    let (mut reader, len) = FrameReader::new(&a.file, "frame", false, true)?;
    let mut sink = Sink::new(a.output.as_deref(), a.format)?;
    let pb = progress(len);
    let mut report = Report { file: a.file.clone(), failed: vec![], total: 0 };
    let (mut reacquired, mut panels) = (0usize, vec![]);
    while let Some(f) = reader.next_frame()? {
        report.total += 1;
        let step = PixelFrame::new(&f.points, &f.pixels, &cam, &o, method, &options).and_then(|mut frame| {
            let out = tracker.update(&mut frame)?;
            Ok((out, frame.error, frame.method))
        });
        match step {
            Ok((out, _, solved_by)) if out.status != TrackStatus::Lost => {
                let e = PoseEstimate {
                    pose: out.pose,
                    rms_px: out.rms_px,
                    iterations: out.iterations,
                    covariance: None,
                    method: if out.status == TrackStatus::Tracked { "track" } else { solved_by },
                };
                let mut rec = PoseRecord::new(&f.id, &e, out.inliers);
                rec.tracking = Some(out.status.name());
                rec.branch = Some(out.branch.name());
                rec.ambiguous = Some(out.ambiguous);
                if out.status == TrackStatus::Reacquired {
                    reacquired += 1;
                    eprintln!("{}:{}: frame {}: track lost (refining from the prediction failed, ended above {lost} px or moved implausibly); solved again", a.file, f.line, f.id);
                }
                sink.pose(&rec)?;
                if a.plot.is_some() && panels.len() < MAX_PLOT {
                    panels.push(residual_panel(
                        &f,
                        &cam,
                        &out.raw,
                        out.rms_px,
                        None,
                        format!("frame {}", f.id),
                    ));
                }
            }
            Ok((_, error, _)) => {
                let e = error.unwrap_or(pose_core::Error::TooFewPoints { needed: 4, got: f.points.len() });
                report.fail(&f, &format!("lost: {e}"));
                sink.failure(&f.id, &e)?;
            }
            Err(e) => {
                report.fail(&f, &format!("lost: {e}"));
                sink.failure(&f.id, &e)?;
            }
        }
        pb.set_position(reader.position);
    }
    finish_frames(pb, &report, sink, a.plot.as_deref(), &panels, cam.size, "track")?;
    if reacquired > 0 {
        eprintln!("pose track: {} frames, {reacquired} reacquired after the track was lost", report.total);
    }
    report.finish("pose")
}

/// `WIDTHxHEIGHT`.
fn parse_size(s: &str) -> Result<(u32, u32), CliError> {
    let bad = || CliError::Usage(format!("--image-size: expected WIDTHxHEIGHT, got {s:?}"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    match (w.trim().parse::<u32>(), h.trim().parse::<u32>()) {
        (Ok(w), Ok(h)) if w > 0 && h > 0 => Ok((w, h)),
        _ => Err(bad()),
    }
}

fn calibrate(c: CalibrateCmd) -> Result<(), CliError> {
    use pose_core::calib::{calibrate, CalibrationOptions, LensModel, View};
    let (mut reader, _) = FrameReader::new(&c.file, "view", true, false)?;
    reader.require_zero_z = true;
    let mut views: Vec<Frame> = vec![];
    while let Some(f) = reader.next_frame()? {
        views.push(f);
    }
    let size = c.image_size.as_deref().map(parse_size).transpose()?;
    let mut opt = if c.fisheye || c.opencv_flags.is_some() {
        let mut f = pose_core::calib::OpenCvFlags::default();
        for n in c.opencv_flags.iter().flat_map(|s| s.split(',')).map(str::trim).filter(|n| !n.is_empty()) {
            f.set(n).map_err(|e| CliError::Usage(format!("--opencv-flags: {n}: {e}")))?;
        }
        if c.fisheye && !c.skew {
            f.set("CALIB_FIX_SKEW").map_err(|e| CliError::Usage(e.to_string()))?;
        }
        // Both options require --image-size (clap checks it).
        let mut o = f
            .options::<f64>(c.fisheye, None, size.unwrap_or_default())
            .map_err(|e| CliError::Usage(format!("--opencv-flags: {e}")))?;
        o.skew |= c.skew;
        o
    } else {
        let mut o = CalibrationOptions::<f64>::default();
        o.skew |= c.skew;
        o.lens = LensModel::new(c.dist_model.map(|m| m.0), c.radial, c.tangential.then_some(true))
            .map_err(|e| CliError::Usage(format!("--radial, --tangential, --dist-model: {e}")))?;
        o.image_size = size;
        o
    };
    opt.image_size = opt.image_size.or(size);
    let objects: Vec<Vec<Vector2<f64>>> =
        views.iter().map(|v| v.points.iter().map(|p| p.xy()).collect()).collect();
    let vs: Vec<View<'_, f64>> =
        views.iter().zip(&objects).map(|(v, o)| View { object: o, image: &v.pixels }).collect();
    let cal =
        calibrate(&vs, &opt).map_err(|e| CliError::Frames(format!("{}: calibration failed: {e}", c.file)))?;
    let k = cal.camera.intrinsics;
    let ids: Vec<&str> = views.iter().map(|v| v.id.as_str()).collect();
    let doc = calibration_file::CalibrationFile::new(&cal, &ids);
    let text = serde_json::to_string_pretty(&doc).map_err(|e| CliError::Io(e.to_string()))? + "\n";
    match &c.output {
        Some(p) => {
            output::write_atomic(p, &text)?;
            eprintln!(
                "pose calibrate: {} views, RMS {:.4} px, fx {:.3} fy {:.3} cx {:.3} cy {:.3}; wrote {p}",
                views.len(),
                cal.rms_px,
                k.fx,
                k.fy,
                k.cx,
                k.cy
            );
        }
        None => print!("{text}"),
    }
    if let Some(p) = &c.plot {
        let panels: Vec<plot::Panel> = views
            .iter()
            .zip(&cal.poses)
            .zip(&cal.per_view_rms_px)
            .take(MAX_PLOT)
            .map(|((v, pose), r)| residual_panel(v, &cal.camera, pose, *r, None, format!("view {}", v.id)))
            .collect();
        plot::write(p, &panels, None, "calibrate")?;
    }
    Ok(())
}

fn presets() {
    println!(
        "{:<14} {:<28} {:>9} {:>11} {:>11} {:>11} {:>11}  source",
        "name", "device", "size", "fx", "fy", "cx", "cy"
    );
    for p in pose_core::camera::presets::PRESETS {
        println!(
            "{:<14} {:<28} {:>9} {:>11.5} {:>11.5} {:>11.5} {:>11.5}  {}",
            p.name,
            p.device,
            format!("{}x{}", p.width, p.height),
            p.k[0],
            p.k[1],
            p.k[2],
            p.k[3],
            p.source
        );
    }
    println!("\nAnother resolution of a calibrated aspect ratio is scaled from the nearest one: --camera NAME@WxH.");
}

/// The bundled sample: a 3D target seen by an iPad 2 at 960x720, 0.5 px noise (see data/demo.csv).
const DEMO: &str = include_str!("../data/demo.csv");

fn demo() -> Result<(), CliError> {
    let cam = camera::parse_preset("ipad-2@960x720")?;
    let mut reader =
        FrameReader::from_reader("data/demo.csv", Box::new(DEMO.as_bytes()), "frame", false, true)?;
    let truth: Vec<Vec<f64>> = DEMO
        .lines()
        .filter_map(|l| l.strip_prefix("# truth "))
        .map(|l| l.split_whitespace().skip(1).filter_map(|x| x.parse().ok()).collect())
        .collect();
    println!("pose demo: the bundled sample (data/demo.csv) with the iPad 2 preset at 960x720");
    println!(
        "(fx {:.3}, fy {:.3}, cx {:.3}, cy {:.3}); world to camera, X_cam = R X + t\n",
        cam.intrinsics.fx, cam.intrinsics.fy, cam.intrinsics.cx, cam.intrinsics.cy
    );
    let mut k = 0;
    while let Some(f) = reader.next_frame()? {
        let e = solve_pnp_pixels(&f.points, &f.pixels, &cam, Method::Auto, &Options::default())?;
        let r = PoseRecord::new(&f.id, &e, f.points.len());
        println!(
            "frame {}: {} points, method {}, {} iterations, RMS {:.3} px",
            f.id,
            f.points.len(),
            r.method,
            r.iterations,
            r.rms_px
        );
        for row in &r.r {
            println!("  R  [{:>10.6} {:>10.6} {:>10.6}]", row[0], row[1], row[2]);
        }
        println!("  t  [{:>10.6} {:>10.6} {:>10.6}]", r.t[0], r.t[1], r.t[2]);
        println!(
            "  quaternion wxyz {:.6} {:.6} {:.6} {:.6}",
            r.quaternion_wxyz[0], r.quaternion_wxyz[1], r.quaternion_wxyz[2], r.quaternion_wxyz[3]
        );
        println!(
            "  euler ZYX (deg) {:.4} {:.4} {:.4}",
            r.euler_zyx_deg[0], r.euler_zyx_deg[1], r.euler_zyx_deg[2]
        );
        println!(
            "  camera centre   {:.6} {:.6} {:.6}",
            r.camera_center[0], r.camera_center[1], r.camera_center[2]
        );
        if let Some(t) = truth.get(k).filter(|t| t.len() == 6) {
            let tr = pose_core::Rotation::from_rotation_vector(&nalgebra::Vector3::new(t[0], t[1], t[2]))?;
            let dt = (e.pose.translation - nalgebra::Vector3::new(t[3], t[4], t[5])).norm();
            println!(
                "  against the truth: rotation {:.4} deg, translation {:.5}\n",
                e.pose.rotation.angle_to(&tr).to_degrees(),
                dt
            );
        }
        k += 1;
    }
    Ok(())
}
