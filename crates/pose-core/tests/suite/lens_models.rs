//! OpenCV's full distortion model (4, 5, 8, 12, 14 coefficients) and its fisheye model, in f64
//! and f32 (issue 21): round trips through undistortion, Jacobians against central differences,
//! the Brown-Conrady fast path giving the full model's numbers, a pose solved through each lens,
//! and the errors of bad coefficient vectors. Parity with cv2's own projectPoints is tested
//! against the live OpenCV from Python (crates/pose-py/tests/test_lens_models.py).
//!
//! Tolerances: the models are a few dozen roundings of normalized coordinates below 10, so
//! `256 eps` on the round trip (in normalized units); Jacobians with `h = eps^(1/3)` to
//! `64 eps^(2/3)` relative; poses from noiseless pixels to `1e4 eps` (the solve's conditioning).

use nalgebra::{Vector2, Vector3};
use pose_core::camera::{Camera, Distortion, DistortionModel, Fisheye, FullOpenCv, Intrinsics};
#[cfg(feature = "alloc")]
use pose_core::refine::Options;
#[cfg(feature = "alloc")]
use pose_core::solve::{solve_pnp_pixels, Method};
use pose_core::{Error, Real};

use crate::common::numeric_jacobian_2d as numeric_jacobian;
#[cfg(feature = "alloc")]
use pose_core::{Rotation, Se3};

const FULL: [f64; 14] =
    [-0.28, 0.07, 0.0018, -0.0003, 0.05, 0.12, -0.02, 0.01, 0.002, -0.0004, -0.0015, 0.0003, 0.01, -0.015];
const FISHEYE: [f64; 4] = [-0.012, 0.021, -0.0043, 0.0011];

/// `n` points spread in a 2 x 2 x 2 box about the origin, no three collinear.
#[cfg(feature = "alloc")]
fn cloud<T: Real>(n: usize) -> Vec<Vector3<T>> {
    (0..n)
        .map(|i| {
            let f = i as f64;
            Vector3::new(T::lit(f.sin()), T::lit((1.3 * f).cos()), T::lit((0.7 * f).sin()))
        })
        .collect()
}

/// A grid of normalized points within `extent` of the axis.
fn grid<T: Real>(extent: f64) -> Vec<Vector2<T>> {
    let mut out = vec![];
    for i in -4..=4 {
        for j in -4..=4 {
            out.push(Vector2::new(T::lit(extent * i as f64 / 4.0), T::lit(extent * j as f64 / 4.0)));
        }
    }
    out
}

macro_rules! suite {
    ($m:ident, $t:ty) => {
        mod $m {
            use super::*;
            type T = $t;
            fn l(x: f64) -> T {
                T::lit(x)
            }

            #[test]
            fn full_model_round_trips_and_jacobian_for_every_length() {
                for n in FullOpenCv::<T>::LENGTHS {
                    let c: Vec<T> = FULL[..n].iter().map(|x| l(*x)).collect();
                    let d = FullOpenCv::from_opencv(&c).unwrap();
                    assert_eq!(d.opencv_len(), n);
                    for m in grid::<T>(0.6) {
                        let back = d.undistort(&d.distort(&m), l(16.0) * T::EPS).unwrap();
                        assert!((back - m).amax() <= l(256.0) * T::EPS, "{n} {m:?} {back:?}");
                        let (ja, jn) = (d.jacobian(&m), numeric_jacobian(|x| d.distort(x), &m));
                        let tol = l(64.0) * T::EPS.powf(l(2.0 / 3.0)) * (l(1.0) + ja.amax());
                        assert!((ja - jn).amax() <= tol, "{n} {m:?}: {ja} vs {jn}");
                    }
                }
            }

            #[test]
            fn brown_conrady_fast_path_gives_the_full_models_numbers() {
                // Five coefficients: from_coefficients keeps Brown-Conrady; the full model with
                // the same five (and zeros after them) gives the same pixels.
                let c: Vec<T> = FULL[..5].iter().map(|x| l(*x)).collect();
                let fast = Distortion::from_coefficients(DistortionModel::Brown, &c).unwrap();
                assert!(matches!(fast, Distortion::BrownConrady(_)));
                let mut c14 = c.clone();
                c14.resize(14, l(0.0));
                assert!(matches!(
                    Distortion::from_coefficients(DistortionModel::Brown, &c14).unwrap(),
                    Distortion::BrownConrady(_)
                ));
                let full = FullOpenCv::from_opencv(&c14).unwrap();
                let Distortion::BrownConrady(b) = fast else { unreachable!() };
                for m in grid::<T>(0.6) {
                    assert!((b.distort(&m) - full.distort(&m)).amax() <= l(8.0) * T::EPS, "{m:?}");
                }
            }

            #[test]
            fn fisheye_round_trips_to_85_degrees_and_jacobian() {
                let f = Fisheye::from_opencv(&FISHEYE.map(l)).unwrap();
                assert!(f.max_angle() > l(1.5));
                for k in 0..=17 {
                    // Rays from the axis to 85 degrees, at a few azimuths.
                    let theta = l(85.0_f64.to_radians() * k as f64 / 17.0);
                    for az in [0.3, 2.0, 4.4] {
                        let r = theta.tan();
                        let m = Vector2::new(r * l(az).cos(), r * l(az).sin());
                        let back = f.undistort(&f.distort(&m), l(16.0) * T::EPS).unwrap();
                        // Relative to |m| (tan(85 deg) = 11.4) and the slope of tan there.
                        let tol = l(4096.0) * T::EPS * (l(1.0) + r * r);
                        assert!((back - m).amax() <= tol, "{theta} {m:?} {back:?}");
                        let (ja, jn) = (f.jacobian(&m), numeric_jacobian(|x| f.distort(x), &m));
                        let jt = l(64.0) * T::EPS.powf(l(2.0 / 3.0)) * (l(1.0) + ja.amax());
                        assert!((ja - jn).amax() <= jt, "{theta}: {ja} vs {jn}");
                    }
                }
            }

            #[test]
            fn fisheye_beyond_its_valid_angle_is_an_error() {
                // theta (1 - 0.3 theta^2): one-to-one up to 1/sqrt(0.9) rad.
                let f = Fisheye::from_opencv(&[l(-0.3), l(0.0), l(0.0), l(0.0)]).unwrap();
                assert!((f.max_angle() - l(1.0 / 0.9_f64.sqrt())).abs() <= l(64.0) * T::EPS);
                assert!(matches!(
                    f.undistort(&Vector2::new(l(0.8), l(0.0)), l(1e-6)),
                    Err(Error::Degenerate { .. })
                ));
                let cam = Camera::new(
                    Intrinsics::new(l(500.0), l(500.0), l(320.0), l(240.0)).unwrap(),
                    Distortion::Fisheye(f),
                );
                assert!(matches!(
                    cam.project(&Vector3::new(l(1.2).tan(), l(0.0), l(1.0)), 0),
                    Err(Error::Degenerate { .. })
                ));
                assert!(cam.project(&Vector3::new(l(0.9).tan(), l(0.0), l(1.0)), 0).is_ok());
            }

            #[test]
            fn bad_coefficient_vectors_are_the_cores_errors() {
                for n in [1usize, 2, 3, 6, 7, 9, 10, 11, 13, 15] {
                    let c = vec![l(0.01); n];
                    let e = Distortion::from_coefficients(DistortionModel::Brown, &c).unwrap_err();
                    assert!(
                        matches!(e, Error::InvalidArgument { what: "distortion coefficients", .. }),
                        "{n}: {e}"
                    );
                }
                let mut c: Vec<T> = FULL[..8].iter().map(|x| l(*x)).collect();
                c[6] = T::NAN;
                assert!(matches!(
                    Distortion::from_coefficients(DistortionModel::Brown, &c),
                    Err(Error::NonFinite { .. })
                ));
                assert!(matches!(
                    Distortion::from_coefficients(DistortionModel::Fisheye, &[l(0.0); 5]),
                    Err(Error::InvalidArgument { .. })
                ));
                assert!(matches!(
                    Distortion::from_coefficients(
                        DistortionModel::Fisheye,
                        &[l(0.0), T::INFINITY, l(0.0), l(0.0)]
                    ),
                    Err(Error::NonFinite { .. })
                ));
                // The coefficient vector round trips through the faces' pair (model, values).
                for n in [8usize, 12, 14] {
                    let c: Vec<T> = FULL[..n].iter().map(|x| l(*x)).collect();
                    let d = Distortion::from_coefficients(DistortionModel::Brown, &c).unwrap();
                    assert_eq!(&*d.coefficients(), &c[..]);
                    assert_eq!(Distortion::from_coefficients(d.model(), &d.coefficients()).unwrap(), d);
                }
                let f = Distortion::from_coefficients(DistortionModel::Fisheye, &FISHEYE.map(l)).unwrap();
                assert_eq!(f.model(), DistortionModel::Fisheye);
                assert_eq!(Distortion::from_coefficients(f.model(), &f.coefficients()).unwrap(), f);
            }

            #[test]
            fn full_model_lanes_give_the_scalar_undistortion() {
                for n in FullOpenCv::<T>::LENGTHS {
                    let c: Vec<T> = FULL[..n].iter().map(|x| l(*x)).collect();
                    let f = FullOpenCv::from_opencv(&c).unwrap();
                    let d: Vec<Vector2<T>> = grid::<T>(0.6).iter().map(|m| f.distort(m)).collect();
                    let tol = l(16.0) * T::EPS;
                    let mut out = vec![Vector2::zeros(); d.len()];
                    f.undistort_lanes(&d, tol, &mut out).unwrap();
                    for (x, y) in d.iter().zip(&out) {
                        let one = f.undistort(x, tol).unwrap();
                        assert!((one - y).amax() <= l(4.0) * tol, "{n} {x:?}: {one:?} vs {y:?}");
                    }
                    // A non-finite point is the scalar path's error, from whichever lane.
                    let mut bad = d.clone();
                    bad[13] = Vector2::new(l(f64::NAN), l(0.0));
                    assert!(f.undistort_lanes(&bad, tol, &mut out).is_err());
                }
            }

            #[test]
            fn radial_lanes_give_the_scalar_undistortion() {
                use pose_core::camera::BrownConrady;
                for k in [[-0.25, 0.1, 0.0], [-0.4, 0.2, -0.05], [0.1, 0.01, 0.0]] {
                    let b = BrownConrady::new(l(k[0]), l(k[1]), l(0.0), l(0.0), l(k[2])).unwrap();
                    // 81 points (ten lanes of eight and a remainder), the centre included.
                    let d: Vec<Vector2<T>> = grid::<T>(0.5).iter().map(|m| b.distort(m)).collect();
                    let tol = l(16.0) * T::EPS;
                    let mut out = vec![Vector2::zeros(); d.len()];
                    b.undistort_radial_lanes(&d, tol, &mut out).unwrap();
                    for (x, y) in d.iter().zip(&out) {
                        let one = b.undistort(x, tol).unwrap();
                        assert!((one - y).amax() <= l(4.0) * tol, "{k:?} {x:?}: {one:?} vs {y:?}");
                    }
                }
                // A point beyond the fold of k1 = -0.4 (rho L(rho^2) peaks at 0.58) is the
                // scalar path's error, from whichever lane it sits in.
                let b = BrownConrady::new(l(-0.4), l(0.0), l(0.0), l(0.0), l(0.0)).unwrap();
                let mut d = vec![Vector2::new(l(0.1), l(0.0)); 9];
                d[5] = Vector2::new(l(0.7), l(0.0));
                assert!(b.undistort_radial_lanes(&d, l(16.0) * T::EPS, &mut [Vector2::zeros(); 9]).is_err());
                d[5] = Vector2::new(l(f64::NAN), l(0.0));
                assert!(b.undistort_radial_lanes(&d, l(16.0) * T::EPS, &mut [Vector2::zeros(); 9]).is_err());
                let tangential = BrownConrady::new(l(-0.2), l(0.0), l(1e-3), l(0.0), l(0.0)).unwrap();
                assert!(tangential.undistort_radial_lanes(&d, l(1e-6), &mut [Vector2::zeros(); 9]).is_err());
            }

            /// One analytic derivative against the central difference of `f` at `x0`, with
            /// `h = eps^(1/3) (1 + |x0|)`: the difference's rounding is `eps |f| / h`, hence
            /// the pixel's size over the parameter's in the tolerance.
            fn check(what: &str, analytic: Vector2<T>, f: impl Fn(T) -> Vector2<T>, x0: T) {
                let h = T::EPS.powf(l(1.0 / 3.0)) * (l(1.0) + x0.abs());
                let fd = (f(x0 + h) - f(x0 - h)) / (l(2.0) * h);
                let scale = l(1.0) + analytic.amax() + f(x0).amax() / (l(1.0) + x0.abs());
                let tol = l(64.0) * T::EPS.powf(l(2.0 / 3.0)) * scale;
                assert!((analytic - fd).amax() <= tol, "{what}: {analytic:?} vs {fd:?}");
            }

            /// Every model's camera, with the coefficient vector its Jacobian's columns follow.
            fn cameras() -> Vec<(DistortionModel, Vec<T>)> {
                let full = |n: usize| FULL[..n].iter().map(|x| l(*x)).collect::<Vec<T>>();
                vec![
                    (DistortionModel::Brown, vec![l(0.0); 14]),
                    (DistortionModel::Brown, full(5)),
                    (DistortionModel::Brown, full(8)),
                    (DistortionModel::Brown, full(14)),
                    (DistortionModel::Fisheye, FISHEYE.map(l).to_vec()),
                    (DistortionModel::Polynomial, vec![l(2e-4), l(-3e-7), l(1e-10)]),
                ]
            }

            #[test]
            fn projection_jacobian_matches_central_differences_for_every_model() {
                let (fx, fy, cx, cy, s) = (l(536.0), l(530.0), l(342.0), l(235.0), l(0.7));
                let cam_of = |k: [T; 5], model: DistortionModel, c: &[T]| {
                    Camera::new(
                        Intrinsics::with_skew(k[0], k[1], k[2], k[3], k[4]).unwrap(),
                        Distortion::from_coefficients(model, c).unwrap(),
                    )
                };
                let k0 = [fx, fy, cx, cy, s];
                for (model, c) in cameras() {
                    let cam = cam_of(k0, model, &c);
                    for p in [Vector3::new(l(0.3), l(-0.2), l(1.5)), Vector3::new(l(-0.5), l(0.4), l(1.2))] {
                        let j = cam.project_jacobian(&p, 0, c.len()).unwrap();
                        assert_eq!(j.pixel, cam.project(&p, 0).unwrap());
                        assert_eq!(j.coefficient_count, c.len());
                        for a in 0..3 {
                            let f = |v: T| {
                                let mut q = p;
                                q[a] = v;
                                cam.project(&q, 0).unwrap()
                            };
                            check(&format!("{model:?} point {a}"), j.point.column(a).into_owned(), f, p[a]);
                        }
                        for a in 0..5 {
                            let f = |v: T| {
                                let mut k = k0;
                                k[a] = v;
                                cam_of(k, model, &c).project(&p, 0).unwrap()
                            };
                            check(&format!("{model:?} {c:?} intrinsic {a}"), j.intrinsics[a], f, k0[a]);
                        }
                        for a in 0..c.len() {
                            let f = |v: T| {
                                let mut cc = c.clone();
                                cc[a] = v;
                                cam_of(k0, model, &cc).project(&p, 0).unwrap()
                            };
                            check(&format!("{model:?} {c:?} coefficient {a}"), j.coefficients[a], f, c[a]);
                        }
                    }
                }
            }

            #[test]
            fn opencv_jacobian_rows_match_central_differences() {
                use pose_core::camera::RvecPose;
                let k = Intrinsics::with_skew(l(536.0), l(530.0), l(342.0), l(235.0), l(0.7)).unwrap();
                let (r0, t0) =
                    (Vector3::new(l(0.2), l(-0.3), l(0.1)), Vector3::new(l(0.1), l(-0.05), l(3.0)));
                let x = Vector3::new(l(0.4), l(-0.3), l(0.2));
                for (model, c) in cameras().into_iter().filter(|(m, _)| *m != DistortionModel::Polynomial) {
                    let cam = Camera::new(k, Distortion::from_coefficients(model, &c).unwrap());
                    let n = RvecPose::<T>::opencv_columns(&cam, c.len());
                    let mut rows = vec![l(0.0); 2 * n];
                    let pose = RvecPose::new(&r0, &t0).unwrap();
                    let px = pose.opencv_jacobian(&cam, &x, 0, c.len(), false, &mut rows).unwrap();
                    let (du, dv) = rows.split_at(n);
                    assert_eq!(px, cam.project(&pose.transform_point(&x), 0).unwrap());
                    let fisheye = model == DistortionModel::Fisheye;
                    let (rot, trans) = if fisheye { (8, 11) } else { (0, 3) };
                    for a in 0..3 {
                        let fr = |v: T| {
                            let mut r = r0;
                            r[a] = v;
                            let p = RvecPose::new(&r, &t0).unwrap();
                            cam.project(&p.transform_point(&x), 0).unwrap()
                        };
                        check(
                            &format!("{model:?} rvec {a}"),
                            Vector2::new(du[rot + a], dv[rot + a]),
                            fr,
                            r0[a],
                        );
                        let ft = |v: T| {
                            let mut t = t0;
                            t[a] = v;
                            let p = RvecPose::new(&r0, &t).unwrap();
                            cam.project(&p.transform_point(&x), 0).unwrap()
                        };
                        check(
                            &format!("{model:?} tvec {a}"),
                            Vector2::new(du[trans + a], dv[trans + a]),
                            ft,
                            t0[a],
                        );
                    }
                    if fisheye {
                        // OpenCV's alpha = skew / fx, held fixed when fx moves.
                        let alpha = k.skew / k.fx;
                        let with = |fx: T, alpha: T| {
                            let kk = Intrinsics::with_skew(fx, k.fy, k.cx, k.cy, alpha * fx).unwrap();
                            Camera::new(kk, cam.distortion).project(&pose.transform_point(&x), 0).unwrap()
                        };
                        check("fisheye fx", Vector2::new(du[0], dv[0]), |v| with(v, alpha), k.fx);
                        check("fisheye alpha", Vector2::new(du[14], dv[14]), |v| with(k.fx, v), alpha);
                    }
                }
                let cam = Camera::pinhole(k);
                assert!(RvecPose::new(&r0, &t0)
                    .unwrap()
                    .opencv_jacobian(&cam, &x, 0, 0, false, &mut [l(0.0); 19])
                    .is_err());
            }

            // The solve from pixels allocates (feature `alloc`); the models above do not.
            #[cfg(feature = "alloc")]
            #[test]
            fn pose_through_every_lens() {
                let k = Intrinsics::new(l(536.07), l(536.02), l(342.37), l(235.54)).unwrap();
                let truth = Se3::new(
                    Rotation::from_rotation_vector(&Vector3::new(l(0.2), l(-0.3), l(0.1))).unwrap(),
                    Vector3::new(l(0.1), l(-0.05), l(5.0)),
                );
                let pts: Vec<Vector3<T>> = (0..40)
                    .map(|i| {
                        let f = i as f64;
                        Vector3::new(l((1.3 * f).sin()), l((0.7 * f).cos()), l((2.1 * f).sin() * 0.8))
                    })
                    .collect();
                let mut lenses: Vec<Distortion<T>> = FullOpenCv::<T>::LENGTHS
                    .iter()
                    .map(|n| {
                        Distortion::FullOpenCv(
                            FullOpenCv::from_opencv(&FULL[..*n].iter().map(|x| l(*x)).collect::<Vec<_>>())
                                .unwrap(),
                        )
                    })
                    .collect();
                lenses.push(Distortion::Fisheye(Fisheye::from_opencv(&FISHEYE.map(l)).unwrap()));
                for d in lenses {
                    let cam = Camera::new(k, d);
                    let px: Vec<Vector2<T>> =
                        pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
                    let e = solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &Options::default()).unwrap();
                    let tol = l(1e4) * T::EPS;
                    assert!(e.pose.rotation.angle_to(&truth.rotation) <= tol, "{d:?}");
                    assert!((e.pose.translation - truth.translation).amax() <= tol * l(5.0), "{d:?}");
                }
            }
        }
    };
}

suite!(f64_suite, f64);
suite!(f32_suite, f32);

/// COLMAP's camera models against COLMAP's own projection equations (its `models.h`: the
/// distortion added to the normalized point, then `f (u + du) + c`, pixel centres at 0.5):
/// posekit's pixel plus half a pixel, to 1e-9 px.
#[test]
fn colmap_models_match_colmaps_equations() {
    let (f, fx, fy, cx, cy) = (500.0_f64, 510.0, 505.0, 320.5, 240.5);
    let fish = |k: [f64; 4], u: f64, v: f64| {
        let r = (u * u + v * v).sqrt();
        let t = r.atan();
        let t2 = t * t;
        let td = t * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
        (u * td / r - u, v * td / r - v)
    };
    let opencv = |k: [f64; 8], u: f64, v: f64| {
        let (u2, v2, uv) = (u * u, v * v, u * v);
        let r2 = u2 + v2;
        let radial =
            (1.0 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]))) / (1.0 + r2 * (k[5] + r2 * (k[6] + r2 * k[7])));
        (
            u * radial + 2.0 * k[2] * uv + k[3] * (r2 + 2.0 * u2) - u,
            v * radial + 2.0 * k[3] * uv + k[2] * (r2 + 2.0 * v2) - v,
        )
    };
    #[allow(clippy::type_complexity)]
    let cases: Vec<(&str, Vec<f64>, bool, Box<dyn Fn(f64, f64) -> (f64, f64)>)> = vec![
        ("SIMPLE_PINHOLE", vec![f, cx, cy], true, Box::new(|_, _| (0.0, 0.0))),
        ("PINHOLE", vec![fx, fy, cx, cy], false, Box::new(|_, _| (0.0, 0.0))),
        (
            "SIMPLE_RADIAL",
            vec![f, cx, cy, -0.1],
            true,
            Box::new(|u, v| {
                let r = -0.1 * (u * u + v * v);
                (u * r, v * r)
            }),
        ),
        (
            "RADIAL",
            vec![f, cx, cy, -0.1, 0.02],
            true,
            Box::new(|u, v| {
                let r2 = u * u + v * v;
                let r = -0.1 * r2 + 0.02 * r2 * r2;
                (u * r, v * r)
            }),
        ),
        (
            "OPENCV",
            vec![fx, fy, cx, cy, -0.1, 0.02, 0.001, -0.002],
            false,
            Box::new(move |u, v| opencv([-0.1, 0.02, 0.001, -0.002, 0.0, 0.0, 0.0, 0.0], u, v)),
        ),
        (
            "FULL_OPENCV",
            vec![fx, fy, cx, cy, 0.1, -0.05, 0.001, -0.002, 0.01, 0.3, -0.02, 0.01],
            false,
            Box::new(move |u, v| opencv([0.1, -0.05, 0.001, -0.002, 0.01, 0.3, -0.02, 0.01], u, v)),
        ),
        (
            "OPENCV_FISHEYE",
            vec![fx, fy, cx, cy, -0.01, 0.02, -0.004, 0.001],
            false,
            Box::new(move |u, v| fish([-0.01, 0.02, -0.004, 0.001], u, v)),
        ),
        (
            "SIMPLE_RADIAL_FISHEYE",
            vec![f, cx, cy, -0.01],
            true,
            Box::new(move |u, v| fish([-0.01, 0.0, 0.0, 0.0], u, v)),
        ),
        (
            "RADIAL_FISHEYE",
            vec![f, cx, cy, -0.01, 0.02],
            true,
            Box::new(move |u, v| fish([-0.01, 0.02, 0.0, 0.0], u, v)),
        ),
    ];
    for (model, params, simple, distortion) in cases {
        let cam = Camera::from_colmap(model, 640, 480, &params).unwrap();
        let (fu, fv) = if simple { (f, f) } else { (fx, fy) };
        for p in [Vector3::new(0.3, -0.2, 1.5), Vector3::new(-0.6, 0.4, 1.1), Vector3::new(0.05, 0.02, 2.0)] {
            let (u, v) = (p.x / p.z, p.y / p.z);
            let (du, dv) = distortion(u, v);
            let colmap = Vector2::new(fu * (u + du) + cx, fv * (v + dv) + cy);
            let ours = cam.project(&p, 0).unwrap() + Vector2::new(0.5, 0.5);
            assert!((ours - colmap).amax() < 1e-9, "{model}: {ours:?} vs {colmap:?}");
        }
    }
    for bad in ["FOV", "THIN_PRISM_FISHEYE", "opencv"] {
        assert!(
            Camera::<f64>::from_colmap(bad, 640, 480, &[500.0, 500.0, 320.0, 240.0, 0.5]).is_err(),
            "{bad}"
        );
    }
    assert!(Camera::<f64>::from_colmap("OPENCV", 640, 480, &[500.0; 7]).is_err());
    assert!(Camera::<f64>::from_colmap("PINHOLE", 640, 480, &[500.0, f64::NAN, 320.0, 240.0]).is_err());
}

/// The unit-sphere residual on a wide fisheye view (issue 21): rays up to 88 degrees off axis
/// through OpenCV's fisheye model, 1 px noise. The pose's mean squared rotation error is
/// compared with the Cramer-Rao bound of the pixels (`sigma^2 (J^T J)^-1`, J the pixels'
/// derivative in the pose through the lens): the solve on rays is as close to it as a narrow
/// pinhole view's solve (whose normalized-plane residual is the maximum-likelihood one), while
/// the normalized plane on the wide view is far from it. 200 trials: the ratio of a mean of
/// 3-dof squared errors has a relative deviation of sqrt(2 / 600) = 6 %.
#[cfg(feature = "alloc")]
#[test]
fn wide_fisheye_views_are_solved_on_the_sphere_as_well_as_narrow_ones() {
    use pose_core::refine::{refine, Problem};
    use pose_core::rng::Rng;
    let truth = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(0.2, -0.1, 0.3)).unwrap(),
        Vector3::new(0.1, -0.2, 0.3),
    );
    let scene = |cam: &Camera<f64>, max_angle: f64, seed: u64| -> Vec<Vector3<f64>> {
        let mut rng = Rng::new(seed);
        (0..60)
            .map(|i| {
                let theta = max_angle * ((i as f64 + 0.5) / 60.0).sqrt();
                let phi = rng.range(0.0, std::f64::consts::TAU);
                let d = Vector3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
                    * rng.range(1.0, 3.0);
                assert!(cam.project(&d, 0).is_ok());
                truth.inverse() * d
            })
            .collect()
    };
    // The Cramer-Rao bound of the rotation: trace of the rotation block of sigma^2 (J^T J)^-1.
    let bound = |cam: &Camera<f64>, pts: &[Vector3<f64>]| {
        let mut jtj = nalgebra::Matrix6::<f64>::zeros();
        for p in pts {
            let q = truth * p;
            let j = cam.project_jacobian(&q, 0, 0).unwrap().point;
            let mut row = nalgebra::Matrix2x6::<f64>::zeros();
            for r in 0..2 {
                let (a, b, c) = (j[(r, 0)], j[(r, 1)], j[(r, 2)]);
                row.row_mut(r).copy_from_slice(&[
                    a,
                    b,
                    c,
                    c * q.y - b * q.z,
                    a * q.z - c * q.x,
                    b * q.x - a * q.y,
                ]);
            }
            jtj += row.transpose() * row;
        }
        let cov = jtj.try_inverse().unwrap();
        cov[(3, 3)] + cov[(4, 4)] + cov[(5, 5)]
    };
    let efficiency = |cam: &Camera<f64>, pts: &[Vector3<f64>], plane: bool| {
        let mut rng = Rng::new(9);
        let clean: Vec<Vector2<f64>> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
        let mut sq = 0.0;
        let trials = 200;
        for _ in 0..trials {
            let px: Vec<Vector2<f64>> =
                clean.iter().map(|c| c + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>())).collect();
            let pose = if plane {
                // The normalized plane's residual from the truth: the best that plane can do.
                let m: Vec<Vector2<f64>> = px.iter().map(|p| cam.unproject(p).unwrap()).collect();
                refine(&Problem::pnp(pts, &m), &truth, &Options::default()).unwrap().pose
            } else {
                solve_pnp_pixels(pts, &px, cam, Method::Auto, &Options::default()).unwrap().pose
            };
            sq += pose.rotation.angle_to(&truth.rotation).powi(2);
        }
        sq / trials as f64 / bound(cam, pts)
    };
    let fish = Camera::new(
        Intrinsics::new(300.0, 300.0, 640.0, 400.0).unwrap(),
        Distortion::Fisheye(Fisheye::from_opencv(&FISHEYE).unwrap()),
    );
    let pinhole = Camera::pinhole(Intrinsics::new(300.0, 300.0, 640.0, 400.0).unwrap());
    let wide = scene(&fish, 88f64.to_radians(), 1);
    let narrow = scene(&pinhole, 30f64.to_radians(), 2);
    let (sphere, plane, reference) = (
        efficiency(&fish, &wide, false),
        efficiency(&fish, &wide, true),
        efficiency(&pinhole, &narrow, false),
    );
    println!("mean squared rotation error / Cramer-Rao bound: wide fisheye on the sphere {sphere:.3}, on the plane {plane:.3}; narrow pinhole {reference:.3}");
    assert!((reference - 1.0).abs() < 0.2, "{reference}");
    assert!(sphere < 1.2 * reference.max(1.0), "{sphere} vs {reference}");
    assert!(plane > 1.5 * sphere, "{plane} vs {sphere}");
}

/// RANSAC, tracking and SoftPOSIT through the new lenses: a wide fisheye view (rays to 85
/// degrees) with 30 % outliers, where the normalized plane's disc of a threshold would miss
/// the outer inliers; a tracking step from the previous pose on the sphere; SoftPOSIT's
/// unordered pixels through OpenCV's full model.
#[cfg(feature = "alloc")]
#[test]
fn ransac_tracking_and_softposit_through_every_lens() {
    use pose_core::ransac::ransac_options_px;
    use pose_core::rng::Rng;
    use pose_core::solve::{softposit_pixels, solve_pnp_ransac_pixels, track_step, TrackEvent};
    let mut rng = Rng::new(4);
    let truth = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(0.2, -0.1, 0.3)).unwrap(),
        Vector3::new(0.1, -0.2, 0.3),
    );
    let fish = Camera::new(
        Intrinsics::new(300.0, 300.0, 640.0, 400.0).unwrap(),
        Distortion::Fisheye(Fisheye::from_opencv(&FISHEYE).unwrap()),
    );
    let pts: Vec<Vector3<f64>> = (0..100)
        .map(|i| {
            let theta = 85f64.to_radians() * ((i as f64 + 0.5) / 100.0).sqrt();
            let phi = rng.range(0.0, std::f64::consts::TAU);
            truth.inverse()
                * (Vector3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
                    * rng.range(1.0, 3.0))
        })
        .collect();
    let mut px: Vec<Vector2<f64>> = pts
        .iter()
        .map(|p| {
            fish.project(&(truth * p), 0).unwrap()
                + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * 0.5
        })
        .collect();
    let outliers: Vec<usize> = (0..100).filter(|i| i % 10 < 3).collect();
    for &i in &outliers {
        px[i] += Vector2::new(rng.range(20.0, 60.0), rng.range(-60.0, -20.0));
    }
    let o = ransac_options_px(&fish, 3.0).unwrap();
    let (e, mask) = solve_pnp_ransac_pixels(&pts, &px, &fish, &o, &Options::default()).unwrap();
    let found: Vec<usize> = (0..100).filter(|i| !mask[*i]).collect();
    assert_eq!(found, outliers);
    assert!(e.pose.rotation.angle_to(&truth.rotation).to_degrees() < 0.05, "{:?}", e.pose);
    // Tracking: the next frame from the previous pose, refined on the rays.
    let inl: Vec<usize> = (0..100).filter(|i| mask[*i]).collect();
    let (p2, x2): (Vec<Vector3<f64>>, Vec<Vector2<f64>>) = inl.iter().map(|&i| (pts[i], px[i])).unzip();
    let start = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(0.21, -0.11, 0.31)).unwrap(),
        Vector3::new(0.11, -0.19, 0.31),
    );
    let (t, ev) = track_step(&p2, &x2, &fish, Some(&start), Method::Auto, &Options::default(), 2.0).unwrap();
    assert_eq!(ev, TrackEvent::Tracked);
    assert!(t.pose.rotation.angle_to(&truth.rotation).to_degrees() < 0.05, "{:?}", t.pose);
    // SoftPOSIT through the rational, thin-prism, tilted lens: the pixels unordered.
    let full = Camera::new(
        Intrinsics::new(536.0, 536.0, 342.0, 235.0).unwrap(),
        Distortion::FullOpenCv(FullOpenCv::from_opencv(&FULL).unwrap()),
    );
    let pose = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(0.2, -0.1, 0.1)).unwrap(),
        Vector3::new(0.0, 0.0, 8.0),
    );
    let model: Vec<Vector3<f64>> = cloud(12);
    let px: Vec<Vector2<f64>> = (0..12).rev().map(|i| full.project(&(pose * model[i]), i).unwrap()).collect();
    let start = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.0)).unwrap(),
        Vector3::new(0.0, 0.0, 8.5),
    );
    let (s, matched) = softposit_pixels(&model, &px, &full, &[start]).unwrap();
    assert_eq!(matched[0], Some(11));
    assert!(s.pose.rotation.angle_to(&pose.rotation) < 1e-3);
}

/// The sums in lanes (`solve::accept` and `solve::rms_px`, through every lens) give the RMS of
/// the residuals taken point by point through `Camera::project` (this test's reference loop)
/// to rounding: the lanes divide once by `z` and add in eight orders, a few `eps` relative
/// (`64 eps` allowed). A point behind the camera is still named by its index, and
/// `rms_px` is infinite (the type's largest value) for it, as the loop was.
#[cfg(feature = "alloc")]
fn acceptance_lanes_for<T: Real>() {
    use pose_core::solve::{accept, rms_px};
    let l = |x: f64| T::lit(x);
    let pose = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(l(0.1), l(-0.2), l(0.05))).unwrap(),
        Vector3::new(l(0.1), l(0.0), l(5.0)),
    );
    // 21 and 40 points: a lane remainder, and none.
    for n in [21usize, 40] {
        let pts: Vec<Vector3<T>> = cloud(n);
        let lit = |c: &[f64]| c.iter().map(|x| l(*x)).collect::<Vec<T>>();
        for d in [
            Distortion::None,
            Distortion::from_coefficients(DistortionModel::Brown, &lit(&[-0.25, 0.1, 0.0, 0.0])).unwrap(),
            Distortion::from_coefficients(DistortionModel::Brown, &lit(&[-0.25, 0.1, 1e-3, -2e-3])).unwrap(),
            Distortion::from_coefficients(DistortionModel::Brown, &lit(&FULL)).unwrap(),
            Distortion::from_coefficients(DistortionModel::Fisheye, &lit(&FISHEYE)).unwrap(),
        ] {
            let k = Intrinsics::with_skew(l(800.0), l(790.0), l(320.0), l(240.0), l(0.3)).unwrap();
            let cam = Camera::new(k, d);
            let px: Vec<Vector2<T>> = pts
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let f = i as f64;
                    cam.project(&(pose * p), 0).unwrap() + Vector2::new(l(f.sin()), l(f.cos())) * l(0.5)
                })
                .collect();
            let sum = pts
                .iter()
                .zip(&px)
                .fold(T::zero(), |s, (p, q)| s + (cam.project(&(pose * p), 0).unwrap() - q).norm_squared());
            let reference = (sum / T::from_count(n)).fsqrt();
            let tol = l(64.0) * T::EPS * reference;
            let a = accept(&cam, &pose, &pts, &px, &Options::default()).unwrap();
            let b = rms_px(&cam, &pose, &pts, &px);
            assert!((a - reference).abs() <= tol, "{d:?}, N = {n}: accept {a:?} vs {reference:?}");
            assert!((b - reference).abs() <= tol, "{d:?}, N = {n}: rms_px {b:?} vs {reference:?}");
            let mut behind = pts.clone();
            behind[17] = pose.inverse() * Vector3::new(l(0.0), l(0.0), l(-1.0));
            assert!(matches!(
                accept(&cam, &pose, &behind, &px, &Options::default()),
                Err(Error::BehindCamera { index: 17 })
            ));
            assert!(rms_px(&cam, &pose, &behind, &px) >= T::max_value().unwrap());
        }
    }
}

#[cfg(feature = "alloc")]
#[test]
fn acceptance_lanes_give_the_point_by_point_rms() {
    use pose_core::solve::{accept, rms_px};
    acceptance_lanes_for::<f64>();
    acceptance_lanes_for::<f32>();
    let pose = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(0.1, -0.2, 0.05)).unwrap(),
        Vector3::new(0.1, 0.0, 5.0),
    );
    let pts: Vec<Vector3<f64>> = cloud(21);
    // A fisheye ray beyond the model's valid angle: the point loop's error, as before the lanes.
    let narrow = Camera::new(
        Intrinsics::new(800.0, 790.0, 320.0, 240.0).unwrap(),
        Distortion::from_coefficients(DistortionModel::Fisheye, &[-0.3, 0.0, 0.0, 0.0]).unwrap(),
    );
    let px: Vec<Vector2<f64>> = pts.iter().map(|p| narrow.project(&(pose * p), 0).unwrap()).collect();
    let mut wide = pts.clone();
    wide[9] = pose.inverse() * Vector3::new(3.0, 0.0, 1.0); // 71.6 degrees, beyond 60.4
    assert!(matches!(accept(&narrow, &pose, &wide, &px, &Options::default()), Err(Error::Degenerate { .. })));
    assert_eq!(rms_px(&narrow, &pose, &wide, &px), f64::MAX);
}
