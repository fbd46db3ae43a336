//! Zhang's calibration on real data (../shared/data: Zhang's own corners, OpenCV's sample
//! chessboards, Bouguet's toolbox example) against the published and OpenCV results, and on
//! synthetic views with known truth.
//!
//! The real data are read from `$POSEKIT_DATA` or `../shared/data` beside the repository; where
//! they are absent the tests say so and pass, unless `CI=true`, where a wrong path must fail.
#![cfg(feature = "alloc")]
#![allow(clippy::type_complexity)] // test fixtures: tuples of point lists

use crate::common;
use common::*;

use nalgebra::{Vector2, Vector3};
use pose_core::calib::{calibrate, CalibrationOptions, LensModel, View};
use pose_core::camera::presets::preset;
use pose_core::camera::{Distortion, Intrinsics};
use pose_core::rng::Rng;
use pose_core::{Error, Rotation, Se3};
use std::path::PathBuf;

#[path = "../../../../tests/support/data.rs"]
mod data;
use data::{corner_views, dataset};

fn corners(path: PathBuf) -> Vec<(String, Vec<Vector2<f64>>, Vec<Vector2<f64>>)> {
    corner_views(&path).unwrap_or_else(|| panic!("cannot read {}", path.display()))
}

fn run(
    sets: &[(String, Vec<Vector2<f64>>, Vec<Vector2<f64>>)],
    opt: &CalibrationOptions<f64>,
) -> pose_core::calib::Calibration<f64> {
    let views: Vec<View<f64>> = sets.iter().map(|(_, o, i)| View { object: o, image: i }).collect();
    calibrate(&views, opt).unwrap()
}

fn sig4(a: f64, b: f64) -> bool {
    // Agreement to 4 significant digits: a relative difference below half a unit in the 4th.
    (a - b).abs() <= 5e-4 * b.abs().max(1e-12)
}

#[test]
fn zhang_reproduces_his_published_calibration() {
    let Some(dir) = dataset("zhang") else { return };
    let sets = corners(dir.join("corners.csv"));
    assert_eq!(sets.len(), 5);
    let mut o = CalibrationOptions::default();
    o.skew = true;
    let c = run(&sets, &o);
    let k = c.camera.intrinsics;
    let Distortion::BrownConrady(d) = c.camera.distortion else { panic!() };
    println!(
        "Zhang: alpha {:.4} beta {:.4} gamma {:.4} u0 {:.4} v0 {:.4} k1 {:.6} k2 {:.6} RMS {:.5} px, per view {:?}, {} iterations",
        k.fx, k.fy, k.skew, k.cx, k.cy, d.k1, d.k2, c.rms_px, c.per_view_rms_px.iter().map(|x| (x * 1e3).round() / 1e3).collect::<Vec<_>>(), c.iterations
    );
    // Published: alpha 832.5, beta 832.53, gamma 0.2045, u0 303.959, v0 206.585, k1 -0.2286,
    // k2 0.1904, RMS 0.3364 (the least-squares optimum, data README).
    for (got, want) in [
        (k.fx, 832.5),
        (k.fy, 832.53),
        (k.skew, 0.2045),
        (k.cx, 303.959),
        (k.cy, 206.585),
        (d.k1, -0.2286),
        (d.k2, 0.1904),
        (c.rms_px, 0.3364),
    ] {
        assert!(sig4(got, want), "{got} vs published {want}");
    }
    // The published per-view pose of image 1 (Calib_published.txt): t = (-3.84019, 3.65164, 12.791).
    let t = c.poses[0].translation;
    assert!((t - Vector3::new(-3.84019, 3.65164, 12.791)).norm() < 2e-3, "{t:?}");
    assert_eq!(c.std.len(), 7);
    assert!(c.std.iter().all(|s| s.is_finite() && *s > 0.0));
}

#[test]
fn opencv_and_bouguet_sets_match_opencv_with_its_flags() {
    let Some(dir) = dataset("opencv_left") else { return };
    // OpenCV's samples, default flags (k1, k2, p1, p2, k3, no skew): OpenCV 5.1 gives RMS 0.408774,
    // fx 536.0742, fy 536.0172, cx 342.3700, cy 235.5376 (data README).
    let sets = corners(dir.join("corners.csv"));
    let mut o = CalibrationOptions::default();
    o.lens = LensModel::BrownConrady { radial: 3, tangential: true };
    let c = run(&sets, &o);
    let k = c.camera.intrinsics;
    println!(
        "OpenCV left: fx {:.4} fy {:.4} cx {:.4} cy {:.4} RMS {:.6} (OpenCV 0.408774), std {:?}",
        k.fx, k.fy, k.cx, k.cy, c.rms_px, c.std
    );
    for (got, want) in [(k.fx, 536.0742), (k.fy, 536.0172), (k.cx, 342.37), (k.cy, 235.5376)] {
        assert!((got - want).abs() <= 1e-3 * want, "{got} vs OpenCV {want}");
    }
    assert!(c.rms_px <= 0.408774 + 1e-6);
    // Bouguet's toolbox corners, FIX_K3 (k1, k2, p1, p2): OpenCV RMS 0.178677, fx 657.395408,
    // fy 657.763161, cx 302.983750, cy 242.616279 (and Bouguet's own toolbox agrees to 1e-5).
    let Some(dir) = dataset("bouguet") else { return };
    let sets = corners(dir.join("corners_bouguet_toolbox.csv"));
    o.lens = LensModel::BrownConrady { radial: 2, tangential: true };
    let c = run(&sets, &o);
    let k = c.camera.intrinsics;
    println!(
        "Bouguet: fx {:.6} fy {:.6} cx {:.6} cy {:.6} RMS {:.6} (OpenCV 0.178677)",
        k.fx, k.fy, k.cx, k.cy, c.rms_px
    );
    for (got, want) in [(k.fx, 657.395408), (k.fy, 657.763161), (k.cx, 302.983750), (k.cy, 242.616279)] {
        assert!((got - want).abs() <= 1e-3 * want, "{got} vs OpenCV {want}");
    }
    assert!(c.rms_px <= 0.178677 + 1e-6);
}

/// Synthetic views of a 9x6 board (unit squares) from the given camera.
fn synthetic(
    rng: &mut Rng,
    k: &Intrinsics<f64>,
    dist: Option<[f64; 2]>,
    views: usize,
    noise: f64,
    tilt: f64,
) -> (Vec<Vector2<f64>>, Vec<Vec<Vector2<f64>>>, Vec<Se3<f64>>) {
    let grid: Vec<Vector2<f64>> = (0..54).map(|i| Vector2::new((i % 9) as f64, (i / 9) as f64)).collect();
    let mut images = vec![];
    let mut poses = vec![];
    for _ in 0..views {
        let axis = unit_axis(rng.uniform(), rng.uniform());
        let r = Rotation::from_axis_angle(&Vector3::new(axis.x, axis.y, 0.2 * axis.z), rng.range(0.2, tilt))
            .unwrap();
        let t = Vector3::new(-4.0 + rng.range(-1.0, 1.0), -2.5 + rng.range(-1.0, 1.0), rng.range(14.0, 20.0));
        let pose = Se3::new(r, t - r * Vector3::zeros());
        let im = grid
            .iter()
            .map(|g| {
                let c = pose.transform_point(&Vector3::new(g.x, g.y, 0.0));
                let mut x = Vector2::new(c.x / c.z, c.y / c.z);
                if let Some([k1, k2]) = dist {
                    let r2 = x.norm_squared();
                    x *= 1.0 + k1 * r2 + k2 * r2 * r2;
                }
                k.normalized_to_pixel(&x) + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * noise
            })
            .collect();
        images.push(im);
        poses.push(pose);
    }
    (grid, images, poses)
}

#[test]
fn synthetic_exact_noisy_two_views_and_near_parallel() {
    let mut rng = Rng::new(71);
    let k = Intrinsics::with_skew(800.0, 790.0, 320.0, 240.0, 0.0).unwrap();
    // Noise-free with distortion: exact.
    let (grid, images, poses) = synthetic(&mut rng, &k, Some([-0.2, 0.05]), 6, 0.0, 0.6);
    let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
    let c = calibrate(&views, &CalibrationOptions::default()).unwrap();
    let ck = c.camera.intrinsics;
    assert!(
        (ck.fx - 800.0).abs() < 1e-6
            && (ck.fy - 790.0).abs() < 1e-6
            && (ck.cx - 320.0).abs() < 1e-6
            && (ck.cy - 240.0).abs() < 1e-6,
        "{ck:?}"
    );
    assert!(c.rms_px < 1e-8);
    assert!(c.poses[2].rotation.angle_to(&poses[2].rotation) < 1e-9);
    // 0.5 px noise, 10 views: errors reported and bounded.
    let (grid, images, _) = synthetic(&mut rng, &k, Some([-0.2, 0.05]), 10, 0.5, 0.6);
    let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
    let c = calibrate(&views, &CalibrationOptions::default()).unwrap();
    let ck = c.camera.intrinsics;
    let errs = [ck.fx - 800.0, ck.fy - 790.0, ck.cx - 320.0, ck.cy - 240.0];
    println!(
        "synthetic, 10 views, 0.5 px: errors fx fy cx cy {errs:?} px, std {:?}, RMS {:.4}",
        &c.std[..4],
        c.rms_px
    );
    for (e, s) in errs.iter().zip(&c.std) {
        // Within four standard deviations of the truth.
        assert!(e.abs() < 4.0 * s, "{e} vs std {s}");
    }
    // RMS of |e| (OpenCV's definition) for 0.5 px per axis: 0.5 sqrt(2) sqrt(1 - dof / 2M) = 0.69.
    assert!((c.rms_px - 0.69).abs() < 0.05, "{}", c.rms_px);
    // Two views with zero skew.
    let (grid, images, _) = synthetic(&mut rng, &k, None, 2, 0.0, 0.6);
    let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
    let mut o = CalibrationOptions::default();
    o.lens = LensModel::BrownConrady { radial: 0, tangential: false };
    let c = calibrate(&views, &o).unwrap();
    assert!((c.camera.intrinsics.fx - 800.0).abs() < 1e-5, "{:?}", c.camera.intrinsics);
    // One view nearly parallel to the image plane among others: still calibrates.
    let (grid, mut images, _) = synthetic(&mut rng, &k, None, 4, 0.0, 0.6);
    let (_, flat, _) = synthetic(&mut rng, &k, None, 1, 0.0, 0.21);
    images.push(flat[0].clone());
    let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
    let c = calibrate(&views, &o).unwrap();
    assert!((c.camera.intrinsics.fx - 800.0).abs() < 1e-5);
}

#[test]
fn the_ipad_2_preset_is_recovered() {
    let mut rng = Rng::new(72);
    let cam = preset::<f64>("ipad-2", Some((960, 720))).unwrap();
    let (grid, images, _) = synthetic(&mut rng, &cam.intrinsics, None, 8, 0.3, 0.6);
    let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
    let mut o = CalibrationOptions::default();
    o.lens = LensModel::BrownConrady { radial: 0, tangential: false };
    let c = calibrate(&views, &o).unwrap();
    let (got, want) = (c.camera.intrinsics, cam.intrinsics);
    println!("iPad 2 recovered: {got:?}");
    for (g, w) in [(got.fx, want.fx), (got.fy, want.fy), (got.cx, want.cx), (got.cy, want.cy)] {
        assert!((g - w).abs() < 2.0, "{g} vs {w}");
    }
}

#[test]
fn degenerate_calibration_input_says_which_view() {
    let mut rng = Rng::new(73);
    let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
    let (grid, images, _) = synthetic(&mut rng, &k, None, 3, 0.0, 0.6);
    let o = CalibrationOptions::default();
    let one = [View { object: &grid[..], image: &images[0][..] }];
    assert!(matches!(calibrate(&one, &o), Err(Error::TooFewPoints { needed: 2, .. })));
    let short = [
        View { object: &grid[..], image: &images[0][..] },
        View { object: &grid[..3], image: &images[1][..3] },
    ];
    assert!(matches!(calibrate(&short, &o), Err(Error::BadView { view: 1, .. })));
    let mut bad = images[2].clone();
    bad[5].x = f64::NAN;
    let v = [
        View { object: &grid[..], image: &images[0][..] },
        View { object: &grid[..], image: &images[1][..] },
        View { object: &grid[..], image: &bad[..] },
    ];
    assert!(matches!(calibrate(&v, &o), Err(Error::BadView { view: 2, .. })));
    // All views parallel (the same orientation, shifted): the intrinsics are not determined.
    let pose = |x: f64| {
        Se3::new(
            Rotation::from_rotation_vector(&Vector3::new(0.3, 0.1, 0.0)).unwrap(),
            Vector3::new(x, -2.0, 15.0),
        )
    };
    let par: Vec<Vec<Vector2<f64>>> = [-5.0, -4.0, -3.0]
        .iter()
        .map(|x| {
            grid.iter()
                .map(|g| {
                    let c = pose(*x).transform_point(&Vector3::new(g.x, g.y, 0.0));
                    k.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z))
                })
                .collect()
        })
        .collect();
    let v: Vec<View<f64>> = par.iter().map(|im| View { object: &grid, image: im }).collect();
    let r = calibrate(&v, &o);
    assert!(matches!(r, Err(Error::Degenerate { .. })), "{r:?}");
    let mut lo = o;
    lo.lens = LensModel::Polynomial { terms: 9 };
    assert!(calibrate(&v, &lo).is_err());
}

#[test]
fn the_thesis_polynomial_lens_is_recovered() {
    // Views through L(r) = 1 + k1 r + k2 r^2 (pixels about the principal point, thesis 1.3).
    let mut rng = Rng::new(74);
    let k = Intrinsics::new(700.0, 705.0, 330.0, 250.0).unwrap();
    let poly = pose_core::camera::RadialPolynomial::new(&[1e-4, -3e-7]).unwrap();
    let cam = pose_core::camera::Camera::new(k, Distortion::Polynomial(poly));
    let (grid, _, poses) = synthetic(&mut rng, &k, None, 6, 0.0, 0.6);
    let images: Vec<Vec<Vector2<f64>>> = poses
        .iter()
        .map(|p| {
            grid.iter()
                .map(|g| cam.project(&p.transform_point(&Vector3::new(g.x, g.y, 0.0)), 0).unwrap())
                .collect()
        })
        .collect();
    let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
    let mut o = CalibrationOptions::default();
    o.lens = LensModel::Polynomial { terms: 2 };
    let c = calibrate(&views, &o).unwrap();
    let Distortion::Polynomial(got) = c.camera.distortion else { panic!() };
    println!("polynomial lens: {:?}, K {:?}, RMS {:e}", got.coefficients(), c.camera.intrinsics, c.rms_px);
    assert!((got.coefficients()[0] - 1e-4).abs() < 1e-9 && (got.coefficients()[1] + 3e-7).abs() < 1e-11);
    assert!((c.camera.intrinsics.fx - 700.0).abs() < 1e-6 && c.rms_px < 1e-8);
}
