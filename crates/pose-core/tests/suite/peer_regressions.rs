//! Bugs that the peers' own test suites found (scipy's `test_rotation.py`, OpenCV's
//! `test_solvepnp_ransac.cpp`), as tests named after the bug, in f32 and f64. The Python
//! compatibility suites (`crates/pose-py/tests/compat_*.py`) run the peers' cases themselves.
//! The entry points from pixels need the `alloc` feature.
#![cfg(feature = "alloc")]

use nalgebra::{Matrix3, Vector2, Vector3};
use pose_core::camera::{Camera, Intrinsics};
use pose_core::refine::{Acceptance, Options};
use pose_core::register::{align_vectors, align_vectors_sensitivity};
use pose_core::solve::{ransac_options_px, solve_pnp_pixels, solve_pnp_ransac_pixels, Method};
use pose_core::{Error, Real, Rotation, Se3};

macro_rules! suite {
    ($m:ident, $t:ty) => {
        mod $m {
            use super::*;
            use num_traits::{One, Zero};
            type T = $t;

            fn eps() -> f64 {
                <T as Real>::EPS.to_f64()
            }
            fn v(x: f64, y: f64, z: f64) -> Vector3<T> {
                Vector3::new(x, y, z).map(T::lit)
            }

            /// OpenCV issue 25094 (`Calib3d_SolvePnP.solvePnP_Iterative_InvalidPoseShouldReturnFalse`):
            /// EPnP returned a pose reprojecting at 115 px as a success. It is refused now; `auto`
            /// finds the exact pose (the DLT's T1 is degenerate on five coplanar points and one
            /// off the plane; POSIT's start is exact), as OpenCV's SQPnP does.
            #[test]
            fn bad_pose_marked_good_opencv_25094() {
                let cam = Camera::pinhole(
                    Intrinsics::new(T::lit(1000.0), T::lit(1000.0), T::lit(500.0), T::lit(500.0)).unwrap(),
                );
                let pts = [
                    v(0., 0., 0.),
                    v(1., 0., 0.),
                    v(0., 0., 1.),
                    v(-1., 0., 0.),
                    v(0., 0., -1.),
                    v(0., 2., 0.),
                ];
                let px: Vec<Vector2<T>> =
                    [[500., 500.], [600., 500.], [500., 400.], [400., 500.], [500., 600.], [500., 500.]]
                        .iter()
                        .map(|p| Vector2::new(p[0], p[1]).map(T::lit))
                        .collect();
                let e = solve_pnp_pixels(&pts, &px, &cam, Method::Epnp, &Options::default()).unwrap_err();
                match e {
                    // The limit: half the pixels' spread (40.8 px), below 0.05 rad (50 px).
                    Error::PoorFit { rms_px, limit_px } => {
                        assert!(rms_px > 100.0 && (limit_px - 40.82).abs() < 0.01, "{e}")
                    }
                    e => panic!("expected PoorFit, got {e}"),
                }
                let p = solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &Options::default()).unwrap();
                // The camera at (0, -10, 0) looking along +Y, +Z up: t = (0, 0, 10).
                assert!(
                    (p.pose.translation - v(0.0, 0.0, 10.0)).amax().to_f64() <= 1e4 * eps(),
                    "{}",
                    p.pose.translation
                );
                assert!(p.rms_px.to_f64() <= 1e6 * eps());
                // The acceptance test can be relaxed: EPnP's pose is then returned with its RMS.
                let any = Options::default().with_acceptance(Acceptance::any());
                let p = solve_pnp_pixels(&pts, &px, &cam, Method::Epnp, &any).unwrap();
                assert!(p.rms_px.to_f64() > 100.0);
            }

            /// OpenCV's accuracy tests keep a pose with points behind the camera after ten
            /// trials (`generatePose`); their pixels are no camera's image. Every method returned
            /// a pose in front with an RMS of 37-5171 px, marked good. Every estimate must now be
            /// refused, or pass the acceptance test.
            #[test]
            fn bad_pose_marked_good_points_behind_the_camera() {
                let cam = Camera::pinhole(
                    Intrinsics::new(T::lit(80.0), T::lit(70.0), T::lit(40.0), T::lit(30.0)).unwrap(),
                );
                let truth =
                    Se3::new(Rotation::from_rotation_vector(&v(1.5, 0.0, 0.0)).unwrap(), v(0.1, -0.2, 0.3));
                let pts: Vec<Vector3<T>> = (0..40)
                    .map(|i| {
                        let f = i as f64;
                        v((1.3 * f).sin(), (0.7 * f).cos(), 5.0 + 2.5 * (1.0 + (0.37 * f).sin()))
                    })
                    .collect();
                let behind = pts.iter().filter(|p| (truth * *p).z <= T::zero()).count();
                assert!(behind > 0 && behind < pts.len(), "{behind} points behind");
                // Pinhole projection of every point, in front or not (OpenCV's projectPoints).
                let k = cam.intrinsics;
                let px: Vec<Vector2<T>> = pts
                    .iter()
                    .map(|p| {
                        let c = truth * p;
                        Vector2::new(k.fx * c.x / c.z + k.cx, k.fy * c.y / c.z + k.cy)
                    })
                    .collect();
                for name in Method::ALL {
                    match solve_pnp_pixels(&pts, &px, &cam, name, &Options::default()) {
                        Ok(e) => panic!("{name}: a pose with RMS {} px marked good", e.rms_px),
                        Err(
                            Error::PoorFit { .. } | Error::BehindCamera { .. } | Error::Degenerate { .. },
                        ) => {}
                        Err(e) => panic!("{name}: {e}"),
                    }
                }
            }

            /// OpenCV's `Calib3d_SolvePnPRansac.minPoints` (issue 14423): RANSAC on 4 and 5 exact
            /// points, `K = I`, the default 8 (here normalized) units of threshold. RANSAC asked
            /// for the sample and three verifying points (6) and refused; a consensus of every
            /// point is accepted now.
            #[test]
            fn ransac_refused_four_and_five_points_opencv_min_points() {
                let cam = Camera::pinhole(Intrinsics::new(T::one(), T::one(), T::zero(), T::zero()).unwrap());
                let truth = Se3::new(
                    Rotation::from_rotation_vector(&v(
                        0.9072420896651262,
                        0.09226497171882152,
                        0.8880772883671504,
                    ))
                    .unwrap(),
                    v(7.376333362427632, 8.434449036856979, 13.79801619778456),
                );
                let pts = [
                    v(12.00604, -2.8654366, 18.472504),
                    v(7.6863389, 4.9355154, 11.146358),
                    v(14.260933, 2.8320458, 12.582781),
                    v(3.4562225, 8.2668982, 11.300434),
                    v(15.316854, 3.7486348, 12.491116),
                ];
                let px: Vec<Vector2<T>> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
                for n in [4, 5] {
                    let o = ransac_options_px(&cam, T::lit(8.0)).unwrap();
                    let (e, mask) =
                        solve_pnp_ransac_pixels(&pts[..n], &px[..n], &cam, &o, &Options::default()).unwrap();
                    assert!(mask.iter().all(|m| *m), "{n} points");
                    // OpenCV's tolerance: 1e-4 on rvec and tvec (f32: the input's own rounding).
                    let tol = if eps() < 1e-10 { 1e-4 } else { 2e-2 };
                    assert!(
                        (e.pose.rotation.log() - truth.rotation.log()).amax().to_f64() <= tol,
                        "{n} points"
                    );
                    assert!((e.pose.translation - truth.translation).amax().to_f64() <= tol, "{n} points");
                }
            }

            /// OpenCV's `Calib3d_SolvePnPRansac.bad_input_points_19253`: six points, five of them
            /// consistent at 4/460 normalized units. The consensus of five (one verifying point
            /// short of MIN_CONSENSUS) is significant (`chance_inlier_probability`: about 6e-3
            /// false alarms per trial) and accepted; random pixels still are not (the catalogue's
            /// "all pixels outliers").
            #[test]
            fn ransac_refused_five_inliers_of_six_opencv_19253() {
                let cam = Camera::pinhole(Intrinsics::new(T::one(), T::one(), T::zero(), T::zero()).unwrap());
                let px: Vec<Vector2<T>> = [
                    [-5.38358629e-01, -5.09638414e-02],
                    [-5.07192254e-01, -2.20743284e-01],
                    [-5.43107152e-01, -4.90474701e-02],
                    [-5.54325163e-01, -1.86715424e-01],
                    [-5.59334219e-01, -4.01909500e-02],
                    [-5.43504596e-01, -4.61776406e-02],
                ]
                .iter()
                .map(|p| Vector2::new(T::lit(p[0]), T::lit(p[1])))
                .collect();
                let pts = [
                    v(-3.01153604e-02, -1.55665115e-01, 4.50000018e-01),
                    v(4.27827090e-01, 4.28645730e-01, 1.08600008e+00),
                    v(-3.14165242e-02, -1.52656138e-01, 4.50000018e-01),
                    v(-1.46217480e-01, 5.57961613e-02, 7.17000008e-01),
                    v(-4.89348806e-02, -1.38795510e-01, 4.47000027e-01),
                    v(-3.13065052e-02, -1.52636901e-01, 4.51000035e-01),
                ];
                let mut o = ransac_options_px(&cam, T::lit(4.0 / 460.0)).unwrap();
                o.max_trials = 100;
                let (_, mask) = solve_pnp_ransac_pixels(&pts, &px, &cam, &o, &Options::default()).unwrap();
                assert_eq!(mask.iter().filter(|m| **m).count(), 5);
            }

            /// scipy's `test_align_vectors_near_inf`: weights 1e10 : 1 left the primary vector
            /// aligned but the rotation about it wrong (0.69 from scipy's answer): nalgebra's 3x3
            /// SVD goes through the eigenvectors of `B^T B` and lost the weak direction. In f32
            /// the same holds at 1e4 : 1 (the weak direction is then at 1e-4, above f32's eps).
            #[test]
            fn align_vectors_weights_1e10() {
                let ratio = if eps() < 1e-10 { 1e10 } else { 1e4 };
                let mut worst = 0.0f64;
                for k in 0..50 {
                    let f = k as f64;
                    let a = [
                        v(f.sin(), (1.3 * f).cos(), 0.4),
                        v((0.7 * f).cos(), 0.3, (2.1 * f).sin()) * T::lit(2.0),
                    ];
                    let b = [
                        v(0.5, (1.9 * f).sin(), (0.2 * f).cos()) * T::lit(3.0),
                        v((1.1 * f).sin(), (0.9 * f).cos(), -0.6),
                    ];
                    let (r, _) = align_vectors(&a, &b, Some(&[T::lit(ratio), T::one()])).unwrap();
                    let (limit, _) = align_vectors(&a, &b, Some(&[T::lit(f64::INFINITY), T::one()])).unwrap();
                    worst = worst.max((r.matrix() - limit.matrix()).amax().to_f64());
                }
                // The optimum itself moves by about 1 / ratio from the limit; the rest is the
                // SVD's eps * ratio: 1e-6 in f64 (scipy: 6e-7 median, 3e-5 worst on random pairs).
                let tol = if eps() < 1e-10 { 1e-4 } else { 1e-2 };
                assert!(worst <= tol, "{worst}");
            }

            /// Two exact pairs: aligned to 1.6e-11 (the eigenvectors of `B^T B` again; scipy:
            /// 1.3e-14). A rank-2 cross-covariance now keeps every digit.
            #[test]
            fn align_vectors_two_exact_pairs() {
                let truth = Rotation::from_rotation_vector(&v(0.3, -1.2, 2.0)).unwrap();
                let b = [v(0.3, -0.8, 1.1), v(-1.5, 0.2, 0.4)];
                let a: Vec<_> = b.iter().map(|x| truth * x).collect();
                let (r, rssd) = align_vectors(&a, &b, None).unwrap();
                assert!(r.angle_to(&truth).to_f64() <= 16.0 * eps(), "{}", r.angle_to(&truth));
                assert!(rssd.to_f64() <= 16.0 * eps());
                // The projection of a rank-2 matrix onto SO(3) is as accurate.
                let h = a[0] * b[0].transpose() + a[1] * b[1].transpose();
                assert!(Rotation::project(&h).unwrap().angle_to(&truth).to_f64() <= 16.0 * eps());
            }

            /// scipy's `test_align_vectors_align_constrain`: the primary vector (infinite weight)
            /// is aligned exactly, the secondary fixes the rotation about it.
            #[test]
            fn align_vectors_primary_vector() {
                let inf = T::lit(f64::INFINITY);
                let b = [v(1., 0., 0.), v(1., 1., 0.)];
                let a = [v(0., 1., 0.), v(0., 1., 1.)];
                let expected = Matrix3::new(0., 0., 1., 1., 0., 0., 0., 1., 0.).map(T::lit);
                let (r, rssd) = align_vectors(&a, &b, Some(&[inf, T::one()])).unwrap();
                assert!(
                    (r.matrix() - expected).amax().to_f64() <= 16.0 * eps() && rssd.to_f64() <= 16.0 * eps()
                );
                let b = [v(1., 0., 0.), v(1., 2., 0.)];
                let (r, rssd) = align_vectors(&a, &b, Some(&[inf, T::one()])).unwrap();
                assert!((r.matrix() - expected).amax().to_f64() <= 16.0 * eps());
                assert!((rssd.to_f64() - 1.0).abs() <= 16.0 * eps());
                // scipy's random case: rssd 1.3101595297515016.
                let b = [v(1., 2., 3.), v(-2., 3., -1.)];
                let a = [v(-1., 3., 2.), v(1., -1., 2.)];
                let (r, rssd) = align_vectors(&a, &b, Some(&[inf, T::one()])).unwrap();
                assert!((r * b[0] - a[0]).amax().to_f64() <= 32.0 * eps());
                assert!((rssd.to_f64() - 1.3101595297515016).abs() <= 64.0 * eps());
                // Two infinite weights, or a sensitivity with one: scipy's ValueErrors.
                assert!(matches!(
                    align_vectors(&a, &b, Some(&[inf, inf])),
                    Err(Error::InvalidArgument { .. })
                ));
                assert!(matches!(
                    align_vectors_sensitivity(&a, &b, Some(&[inf, T::one()])),
                    Err(Error::InvalidArgument { .. })
                ));
                assert!(matches!(
                    align_vectors_sensitivity(&a[..1], &b[..1], None),
                    Err(Error::InvalidArgument { .. })
                ));
                // scipy's test_align_vectors_parallel: a secondary parallel to the primary
                // leaves the shortest arc.
                let a = [v(1., 0., 0.), v(0., 1., 0.)];
                let b = [v(0., 1., 0.), v(0., 1., 0.)];
                let (r, _) = align_vectors(&a, &b, Some(&[inf, T::one()])).unwrap();
                let expected = Matrix3::new(0., 1., 0., -1., 0., 0., 0., 0., 1.).map(T::lit);
                assert!((r.matrix() - expected).amax().to_f64() <= 16.0 * eps());
            }
        }
    };
}

suite!(f64_suite, f64);
suite!(f32_suite, f32);
