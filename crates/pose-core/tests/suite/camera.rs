//! The camera model: intrinsics, Brown-Conrady (parity with OpenCV's projectPoints on stored
//! cases), the thesis' radial polynomial, their Jacobians and undistortion, and the presets,
//! in f64 and f32.
//!
//! Tolerances: a projection is a rotation, a division and a polynomial, about a dozen roundings
//! on pixel coordinates below 1000: `64 eps |p|` (1e-11 px in f64, 5e-3 px in f32). Jacobians
//! against central differences with `h = eps^(1/3)`: `16 eps^(2/3)` relative to the entries.

#[path = "opencv_cases.rs"]
mod opencv_cases;

use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use pose_core::camera::distortion::pixel_tolerance;
use pose_core::camera::presets::{preset, PRESETS};
use pose_core::camera::{project_normalized, BrownConrady, Camera, Distortion, Intrinsics, RadialPolynomial};
use pose_core::{Error, Real, Rotation};

use crate::common::numeric_jacobian_2d as numeric_jacobian;

macro_rules! suite {
    ($m:ident, $t:ty) => {
        mod $m {
            use super::*;
            use num_traits::{One, Zero};
            type T = $t;
            fn l(x: f64) -> T {
                T::lit(x)
            }
            fn fd_tol() -> T {
                T::lit(16.0) * T::EPS.powf(T::lit(2.0 / 3.0))
            }

            #[test]
            fn brown_conrady_matches_opencv_project_points() {
                let mut worst = 0.0f64;
                for (fx, fy, cx, cy, d, rvec, tvec, pts, px) in opencv_cases::CASES {
                    let cam = Camera::new(
                        Intrinsics::new(l(*fx), l(*fy), l(*cx), l(*cy)).unwrap(),
                        Distortion::BrownConrady(BrownConrady::from_opencv(&d.map(l)).unwrap()),
                    );
                    let r = Rotation::from_rotation_vector(&Vector3::from(*rvec).map(l)).unwrap();
                    let t = Vector3::from(*tvec).map(l);
                    for (p, want) in pts.iter().zip(px.iter()) {
                        let c = r * Vector3::from(*p).map(l) + t;
                        let got = cam.project(&c, 0).unwrap().map(|x| x.to_f64());
                        let want = Vector2::from(*want);
                        let e = (got - want).amax();
                        worst = worst.max(e);
                        assert!(e <= 64.0 * T::EPS.to_f64() * want.amax(), "{got:?} vs OpenCV {want:?}");
                    }
                }
                println!("{}: largest difference from OpenCV's projectPoints {worst:e} px", T::NAME);
            }

            #[test]
            fn brown_conrady_round_trips_and_jacobian() {
                let b = BrownConrady::new(
                    l(-0.265091),
                    l(-0.0467268),
                    l(0.00183322),
                    l(-0.000314666),
                    l(0.252264),
                )
                .unwrap();
                let cam = Camera::new(
                    Intrinsics::new(l(536.07), l(536.02), l(342.37), l(235.54)).unwrap(),
                    Distortion::BrownConrady(b),
                );
                // Every pixel of a 640x480 image on a 32-pixel grid, corners included.
                for u in (0..=640).step_by(32) {
                    for v in (0..=480).step_by(32) {
                        let p = Vector2::new(l(u as f64), l(v as f64));
                        let m = cam.unproject(&p).unwrap();
                        let back = cam.normalized_to_pixel(&m);
                        assert!((back - p).amax() <= pixel_tolerance::<T>() * l(2.0), "{p:?}: {back:?}");
                        let jn = numeric_jacobian(|x| b.distort(x), &m);
                        let ja = b.jacobian(&m);
                        assert!((jn - ja).amax() <= fd_tol() * (T::one() + ja.amax()), "{jn} vs {ja}");
                        let jc = cam.normalized_to_pixel_jacobian(&m);
                        let jcn = numeric_jacobian(|x| cam.normalized_to_pixel(x), &m);
                        assert!((jc - jcn).amax() <= fd_tol() * (T::one() + jc.amax()) * l(600.0));
                    }
                }
            }

            #[test]
            fn radial_polynomial_round_trips_and_jacobian() {
                // L(r) = 1 + k1 r + k2 r^2 + k3 r^3 in pixels (thesis 1.3).
                let poly = RadialPolynomial::new(&[l(2e-5), l(-3e-7), l(1e-10)]).unwrap();
                let cam = Camera::new(
                    Intrinsics::new(l(746.3617), l(745.43429), l(292.80331), l(217.56288)).unwrap(),
                    Distortion::Polynomial(poly),
                );
                for u in (0..=640).step_by(40) {
                    for v in (0..=480).step_by(40) {
                        let p = Vector2::new(l(u as f64), l(v as f64));
                        let m = cam.unproject(&p).unwrap();
                        let back = cam.normalized_to_pixel(&m);
                        assert!((back - p).amax() <= pixel_tolerance::<T>() * l(2.0), "{p:?}: {back:?}");
                        let off = p - Vector2::new(l(292.80331), l(217.56288));
                        let ja = poly.jacobian(&off);
                        let jn = numeric_jacobian(|x| poly.distort(x), &off);
                        assert!((jn - ja).amax() <= fd_tol() * l(300.0), "{jn} vs {ja}");
                    }
                }
                // At the principal point the model is the identity.
                assert_eq!(poly.jacobian(&Vector2::zeros()), Matrix2::identity());
                // Rescaling keeps the lens: the same physical point distorts to the scaled pixel.
                let half = cam.scaled(l(0.5), l(0.5)).unwrap();
                let m = Vector2::new(l(0.2), l(-0.1));
                let a = cam.normalized_to_pixel(&m);
                let b = half.normalized_to_pixel(&m);
                assert!((a * l(0.5) - b).amax() <= l(64.0) * T::EPS * l(600.0));
            }

            /// Without tangential terms the undistortion runs on the radius alone;
            /// it lands where the 2D iteration does (the same lens with a tangential term of
            /// 1e-30, which sends it there) and distorts back to the input, to the tolerance.
            #[test]
            fn radial_undistortion_equals_the_2d_iteration() {
                let tol = pixel_tolerance::<T>() / l(800.0);
                for (k1, k2, k3) in [(-0.25, 0.1, 0.0), (0.1, -0.05, 0.01), (-0.4, 0.2, -0.05)] {
                    let radial = BrownConrady::new(l(k1), l(k2), T::zero(), T::zero(), l(k3)).unwrap();
                    let twod = BrownConrady::new(l(k1), l(k2), l(1e-30), T::zero(), l(k3)).unwrap();
                    for i in -6..=6 {
                        for j in -4..=4 {
                            let d = Vector2::new(l(i as f64 * 0.08), l(j as f64 * 0.08));
                            let a = radial.undistort(&d, tol).unwrap();
                            let b = twod.undistort(&d, tol).unwrap();
                            assert!((a - b).amax() <= l(4.0) * tol, "{k1} {d:?}: {a:?} vs {b:?}");
                            assert!((radial.distort(&a) - d).amax() <= tol, "{k1} {d:?}");
                        }
                    }
                }
            }

            #[test]
            fn undistortion_reports_folds_and_bad_input() {
                // r (1 - 0.5 r^2) peaks at 0.544 (r = 0.816): a distorted radius of 0.6 has no
                // undistorted point.
                let b = BrownConrady::new(l(-0.5), T::zero(), T::zero(), T::zero(), T::zero()).unwrap();
                let r = b.undistort(&Vector2::new(l(0.6), T::zero()), l(1e-6));
                assert!(
                    matches!(r, Err(Error::Degenerate { .. }) | Err(Error::NotConverged { .. })),
                    "{r:?}"
                );
                // The thesis' polynomial folding the same way, in pixels.
                let poly = RadialPolynomial::new(&[T::zero(), l(-1e-6)]).unwrap();
                let r = poly.undistort(&Vector2::new(l(900.0), T::zero()), pixel_tolerance::<T>());
                assert!(
                    matches!(r, Err(Error::Degenerate { .. }) | Err(Error::NotConverged { .. })),
                    "{r:?}"
                );
                assert!(b.undistort(&Vector2::new(l(f64::NAN), T::zero()), l(1e-6)).is_err());
                assert!(BrownConrady::new(l(f64::NAN), T::zero(), T::zero(), T::zero(), T::zero()).is_err());
                assert!(RadialPolynomial::new(&[T::zero(); 9]).is_err());
                assert!(BrownConrady::<T>::from_opencv(&[T::zero(); 3]).is_err());
            }

            #[test]
            fn intrinsics_validate_and_invert() {
                for (fx, fy) in [(0.0, 800.0), (800.0, -1.0), (f64::NAN, 800.0), (800.0, f64::INFINITY)] {
                    assert!(Intrinsics::new(l(fx), l(fy), l(320.0), l(240.0)).is_err(), "{fx} {fy}");
                }
                let k = Intrinsics::with_skew(l(800.0), l(790.0), l(320.0), l(240.0), l(2.5)).unwrap();
                // The third column sums terms of size |c| ~ 320: 16 ulp of 1000.
                let p = k.matrix() * k.inverse_matrix();
                assert!((p - Matrix3::identity()).amax() <= l(16.0) * T::EPS * l(1000.0));
                assert!(
                    (k.jacobian() * k.inverse_jacobian() - Matrix2::identity()).amax() <= l(16.0) * T::EPS
                );
                let m = Vector2::new(l(0.1), l(-0.3));
                assert!((k.pixel_to_normalized(&k.normalized_to_pixel(&m)) - m).amax() <= l(16.0) * T::EPS);
                assert_eq!(Intrinsics::from_matrix(&k.matrix()).unwrap(), k);
                let mut bad = k.matrix();
                bad[(2, 0)] = l(0.5);
                assert!(Intrinsics::from_matrix(&bad).is_err());
                assert!(k.scaled(l(0.0), l(1.0)).is_err());
                // A point behind the camera or on its centre plane cannot be projected.
                assert!(matches!(
                    project_normalized(&Vector3::new(l(1.0), l(1.0), l(-2.0)), 4),
                    Err(Error::BehindCamera { index: 4 })
                ));
                assert!(project_normalized(&Vector3::new(l(1.0), l(1.0), T::zero()), 0).is_err());
                assert!(Camera::pinhole(k).unproject(&Vector2::new(l(f64::NAN), l(0.0))).is_err());
            }

            #[test]
            fn presets_are_the_thesis_numbers() {
                // Thesis 1.5.1-1.5.3, as printed.
                let printed: [(&str, u32, u32, [f64; 4]); 6] = [
                    ("ipod-touch-4", 640, 480, [746.36170, 745.43429, 292.80331, 217.56288]),
                    ("ipod-touch-4", 960, 720, [1154.46114, 1152.02675, 473.51550, 418.95929]),
                    ("iphone-4", 640, 480, [621.54488, 617.33033, 345.63801, 235.04564]),
                    ("iphone-4", 352, 288, [355.72881, 348.80501, 222.56769, 139.91097]),
                    ("ipad-2", 960, 720, [1178.28066, 1161.50785, 410.22957, 331.82398]),
                    ("ipad-2", 480, 360, [589.141, 580.754, 205.115, 165.912]),
                ];
                assert_eq!(PRESETS.len(), printed.len());
                for (name, w, h, k) in printed {
                    let c = preset::<T>(name, Some((w, h))).unwrap();
                    let i = c.intrinsics;
                    assert_eq!([i.fx, i.fy, i.cx, i.cy], k.map(l), "{name} {w}x{h}");
                    assert_eq!(i.skew, T::zero());
                    assert_eq!(c.size, Some((w, h)));
                    assert_eq!(c.distortion, Distortion::None);
                }
                // The thesis' halving of the iPad 2 calibration matches its printed 480x360
                // values to their printed precision, but for fx: 1178.28066 / 2 = 589.14033,
                // printed as 589.141 (a rounding slip of 6.7e-4 px in the thesis). The preset
                // keeps the printed value.
                let full = preset::<T>("ipad-2", Some((960, 720)))
                    .unwrap()
                    .intrinsics
                    .scaled(l(0.5), l(0.5))
                    .unwrap();
                let half = preset::<T>("ipad-2", Some((480, 360))).unwrap().intrinsics;
                for (a, b) in [(full.fx, half.fx), (full.fy, half.fy), (full.cx, half.cx), (full.cy, half.cy)]
                {
                    assert!((a - b).abs() <= l(7e-4) + T::EPS * l(2000.0), "{a} vs {b}");
                }
            }

            #[test]
            fn preset_lookup_scales_and_explains() {
                // Names ignore case, spaces and underscores; no size gives the first calibration.
                assert_eq!(preset::<T>("iPad 2", None).unwrap().size, Some((960, 720)));
                assert_eq!(preset::<T>("IPHONE_4", Some((352, 288))).unwrap().intrinsics.fx, l(355.72881));
                // 1280x960 is 4:3: scaled from the nearest 4:3 calibration (iPhone 4 at 640x480).
                let c = preset::<T>("iphone-4", Some((1280, 960))).unwrap();
                assert!((c.intrinsics.fx - l(1243.08976)).abs() <= l(1e-3));
                assert_eq!(c.size, Some((1280, 960)));
                // 704x576 is 11:9: from 352x288.
                let c = preset::<T>("iphone-4", Some((704, 576))).unwrap();
                assert!((c.intrinsics.cy - l(279.82194)).abs() <= l(1e-3));
                // An aspect ratio nobody calibrated, and an unknown device: the message lists all.
                for (name, size) in [("ipad-2", Some((1000, 1000))), ("galaxy-s3", None), ("", None)] {
                    let e = preset::<T>(name, size).unwrap_err();
                    assert!(matches!(e, Error::UnknownPreset { .. }));
                    let msg = e.to_string();
                    for p in PRESETS {
                        assert!(msg.contains(&format!("{}@{}x{}", p.name, p.width, p.height)), "{msg}");
                    }
                }
                assert!(preset::<T>("ipad-2", Some((0, 0))).is_err());
            }
        }
    };
}

suite!(f64_suite, f64);
suite!(f32_suite, f32);
