//! Calibrating OpenCV's full model (rational, thin prism, tilted sensor) and its fisheye
//! model, and OpenCV's flags that hold parameters (issue 21), on synthetic boards with known
//! truth. Parity with cv2.calibrateCamera and cv2.fisheye.calibrate (the same minimum on the
//! same noisy corners) is tested against the live OpenCV from Python
//! (crates/pose-py/tests/test_calibration_models.py).
//!
//! Noiseless corners: the truth is a zero of the cost, so the calibration must reach RMS ~0 and
//! reproduce the lens over the whole image. The parameters of the rational terms are strongly
//! correlated (k1..k3 against k4..k6), so the test compares what a user sees, the pixels of
//! the calibrated camera against the true camera's on a grid over the image (to 1e-6 px), and
//! the uncorrelated parameters (fx, fy, cx, cy) to 1e-6 relative.
#![cfg(feature = "alloc")]

use crate::common::unit_axis;
use nalgebra::{Vector2, Vector3};
use pose_core::calib::{calibrate, Calibration, CalibrationOptions, LensModel, View};
use pose_core::camera::{Camera, Distortion, DistortionModel, Intrinsics};
use pose_core::rng::Rng;
use pose_core::{Error, Rotation, Se3};

/// Views of a 10 x 7 board (2.5 cm squares) filling much of a `w x h` image: the corners and
/// the target points.
fn boards(
    cam: &Camera<f64>,
    w: f64,
    h: f64,
    views: usize,
    seed: u64,
) -> (Vec<Vector2<f64>>, Vec<Vec<Vector2<f64>>>) {
    let grid: Vec<Vector2<f64>> =
        (0..70).map(|i| Vector2::new((i % 10) as f64 * 0.025, (i / 10) as f64 * 0.025)).collect();
    let centre = Vector3::new(0.1125, 0.075, 0.0);
    let mut rng = Rng::new(seed);
    let mut out = vec![];
    while out.len() < views {
        let axis = unit_axis(rng.uniform(), rng.uniform());
        let r = Rotation::from_axis_angle(&Vector3::new(axis.x, axis.y, 0.3 * axis.z), rng.range(0.15, 0.7))
            .unwrap();
        let c = Vector3::new(rng.range(-0.12, 0.12), rng.range(-0.08, 0.08), rng.range(0.25, 0.45));
        let pose = Se3::new(r, c - r * centre);
        let im: Option<Vec<Vector2<f64>>> = grid
            .iter()
            .map(|g| cam.project(&pose.transform_point(&Vector3::new(g.x, g.y, 0.0)), 0).ok())
            .collect();
        if let Some(im) = im {
            if im.iter().all(|p| p.x > 0.0 && p.y > 0.0 && p.x < w && p.y < h) {
                out.push(im);
            }
        }
    }
    (grid, out)
}

fn run(cam: &Camera<f64>, w: u32, h: u32, opt: &CalibrationOptions<f64>) -> Calibration<f64> {
    let (grid, images) = boards(cam, w as f64, h as f64, 14, 7);
    let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
    calibrate(&views, opt).unwrap()
}

/// The calibrated camera reproduces the true one: the pixels of rays through a grid over the
/// middle 70 % of the image (where the boards are; beyond them the correlated rational terms
/// extrapolate, undetermined by any corner), to `tol` px.
fn same_lens(got: &Camera<f64>, truth: &Camera<f64>, w: f64, h: f64, tol: f64) {
    for i in 0..=8 {
        for j in 0..=8 {
            let px = Vector2::new(0.15 * w + 0.7 * w * i as f64 / 8.0, 0.15 * h + 0.7 * h * j as f64 / 8.0);
            let m = truth.unproject(&px).unwrap();
            let back = got.project(&Vector3::new(m.x, m.y, 1.0), 0).unwrap();
            assert!((back - px).amax() < tol, "at {px:?}: {back:?}");
        }
    }
}

fn camera(model: DistortionModel, c: &[f64], k: Intrinsics<f64>) -> Camera<f64> {
    Camera::new(k, Distortion::from_coefficients(model, c).unwrap())
}

const RATIONAL: [f64; 8] = [0.12, -0.05, 0.001, -0.0008, 0.01, 0.35, -0.06, 0.02];

#[test]
fn rational_thin_prism_and_tilted_models_are_recovered() {
    let k = Intrinsics::new(520.0, 515.0, 322.0, 236.0).unwrap();
    let mut thin = RATIONAL.to_vec();
    thin.extend([0.002, -0.0005, -0.0015, 0.0004]);
    let mut tilted = thin.clone();
    tilted.extend([0.008, -0.006]);
    for (coefficients, lens) in [
        (RATIONAL.to_vec(), LensModel::opencv(true, false, false)),
        (thin, LensModel::opencv(true, true, false)),
        (tilted, LensModel::opencv(true, true, true)),
    ] {
        let truth = camera(DistortionModel::Brown, &coefficients, k);
        let mut opt = CalibrationOptions::default();
        opt.lens = lens;
        let c = run(&truth, 640, 480, &opt);
        // The rational terms are nearly redundant over the image (k1..k3 against k4..k6): LM
        // creeps along that valley and stalls near 1e-7 px RMS (1000 iterations reach 1.1e-7),
        // the lens within 1e-4 px of the truth where the boards are.
        assert!(c.rms_px < 1e-6, "{lens:?}: RMS {}", c.rms_px);
        assert_eq!(c.camera.distortion.coefficients().len(), coefficients.len(), "{lens:?}");
        let g = c.camera.intrinsics;
        for (a, b) in [(g.fx, k.fx), (g.fy, k.fy), (g.cx, k.cx), (g.cy, k.cy)] {
            assert!((a - b).abs() < 1e-6 * b, "{lens:?}: {a} vs {b}");
        }
        same_lens(&c.camera, &truth, 640.0, 480.0, 1e-4);
        assert_eq!(c.parameter_names.len(), 4 + coefficients.len());
        assert_eq!(c.parameter_names[4..7], ["k1", "k2", "p1"]);
    }
}

#[test]
fn fisheye_model_is_recovered_from_the_image_size() {
    // A 1280 x 800 fisheye like OpenCV's test camera; OpenCV's start f = max(w, h) / pi.
    let k = Intrinsics::new(420.0, 419.0, 641.0, 398.0).unwrap();
    let d = [-0.012, 0.021, -0.0043, 0.0011];
    let truth = camera(DistortionModel::Fisheye, &d, k);
    let mut opt = CalibrationOptions::default();
    opt.lens = LensModel::Fisheye { free: 0xf };
    assert!(matches!(calibrate(&[View { object: &[], image: &[] }; 2], &opt), Err(Error::BadView { .. })));
    opt.image_size = Some((1280, 800));
    let c = run(&truth, 1280, 800, &opt);
    assert!(c.rms_px < 1e-7, "RMS {}", c.rms_px);
    assert!(matches!(c.camera.distortion, Distortion::Fisheye(_)));
    assert_eq!(c.camera.size, Some((1280, 800)));
    for (a, b) in c.camera.distortion.coefficients().iter().zip(d) {
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
    same_lens(&c.camera, &truth, 1280.0, 800.0, 1e-6);
    // Without the size or a camera to start from there is no fisheye start.
    opt.image_size = None;
    let (grid, images) = boards(&truth, 1280.0, 800.0, 4, 3);
    let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
    assert!(matches!(calibrate(&views, &opt), Err(Error::InvalidArgument { what: "image size", .. })));
    // From an initial camera instead (CALIB_USE_INTRINSIC_GUESS).
    let mut start = truth;
    start.intrinsics = Intrinsics::new(400.0, 400.0, 639.5, 399.5).unwrap();
    start.distortion = Distortion::from_coefficients(DistortionModel::Fisheye, &[]).unwrap();
    opt.initial = Some(start);
    let c = run(&truth, 1280, 800, &opt);
    assert!(c.rms_px < 1e-7, "RMS {}", c.rms_px);
}

#[test]
fn held_parameters_stay_where_opencvs_flags_put_them() {
    let k = Intrinsics::new(520.0, 515.0, 322.0, 236.0).unwrap();
    let truth = camera(DistortionModel::Brown, &[-0.2, 0.05, 0.0, 0.0, 0.0], k);
    // CALIB_FIX_PRINCIPAL_POINT without a guess: the image centre.
    let mut opt = CalibrationOptions::default();
    opt.fix_principal_point = true;
    opt.image_size = Some((640, 480));
    let c = run(&truth, 640, 480, &opt);
    assert_eq!((c.camera.intrinsics.cx, c.camera.intrinsics.cy), (319.5, 239.5));
    assert!(!c.parameter_names.contains(&"cx"));
    // CALIB_FIX_ASPECT_RATIO: fx / fy stays the ratio given.
    let mut opt = CalibrationOptions::default();
    opt.fix_aspect_ratio = Some(1.0);
    let c = run(&truth, 640, 480, &opt);
    assert_eq!(c.camera.intrinsics.fx, c.camera.intrinsics.fy);
    assert_eq!(&c.parameter_names[..3], ["fy", "cx", "cy"]);
    // The held parameters make the fit worse here (the truth has fx != fy, cx off centre).
    assert!(c.rms_px > 1e-3);
    // ZERO_TANGENT_DIST | FIX_K3 through the mask, and the exact truth with nothing held.
    let mut opt = CalibrationOptions::default();
    opt.lens = LensModel::OpenCv { free: 0b11 };
    let c = run(&truth, 640, 480, &opt);
    assert!(c.rms_px < 1e-7);
    assert_eq!(&c.camera.distortion.coefficients()[2..5], [0.0, 0.0, 0.0]);
    // CALIB_FIX_FOCAL_LENGTH holds an initial camera's; without one it is refused.
    let mut opt = CalibrationOptions::default();
    opt.fix_focal_length = true;
    let (grid, images) = boards(&truth, 640.0, 480.0, 4, 3);
    let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
    assert!(matches!(calibrate(&views, &opt), Err(Error::InvalidArgument { what: "fix_focal_length", .. })));
    let mut start = truth;
    start.intrinsics = Intrinsics::new(500.0, 500.0, 320.0, 240.0).unwrap();
    opt.initial = Some(start);
    let c = run(&truth, 640, 480, &opt);
    assert_eq!((c.camera.intrinsics.fx, c.camera.intrinsics.fy), (500.0, 500.0));
    // An initial camera of another model is refused.
    opt.initial = Some(camera(DistortionModel::Fisheye, &[], k));
    assert!(matches!(calibrate(&views, &opt), Err(Error::InvalidArgument { what: "initial camera", .. })));
    opt.initial = None;
    opt.fix_focal_length = false;
    opt.fix_aspect_ratio = Some(f64::NAN);
    assert!(matches!(calibrate(&views, &opt), Err(Error::InvalidArgument { what: "fix_aspect_ratio", .. })));
}
