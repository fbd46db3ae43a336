//! DLT (thesis 1.6.1), the patent's calibrated linear pose, and planar pose (IPPE), against
//! ground truth on synthetic scenes, in f64 and f32.
//!
//! Tolerances: noise-free recovery to 1e-9 in f64 and 1e-4 (relative) in f32, the issue's
//! targets; the streaming QR keeps the error near `cond(A) eps`, and Hartley normalization keeps
//! `cond(A)` near 1e2 on these scenes, so f64 reaches about 1e-13 and f32 about 1e-5. With 1 px
//! noise the errors are measured, printed and bounded by several times their medians.

use crate::common;
use common::*;

use nalgebra::{Matrix3x4, Vector2, Vector3};
use pose_core::dlt::{decompose_projection, dlt_projection, extrinsics_from_projection, linear_pose};
use pose_core::planar::{homography, planar_pose, pose_from_homography};
use pose_core::rng::Rng;
use pose_core::{Error, Real, Se3};

/// `K [R | t]` scaled like `dlt_projection` scales (`|m3| = 1`, which it already is).
fn projection(s: &Scene) -> Matrix3x4<f64> {
    let mut rt = Matrix3x4::zeros();
    rt.fixed_view_mut::<3, 3>(0, 0).copy_from(s.pose.rotation.matrix());
    rt.set_column(3, &s.pose.translation);
    s.k.matrix() * rt
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

fn pose_errors<T: Real>(est: &Se3<T>, truth: &Se3<f64>) -> (f64, f64) {
    let r = pose_core::Rotation::from_matrix_unchecked(est.rotation.matrix().map(|x| x.to_f64()));
    let t = est.translation.map(|x| x.to_f64());
    (r.angle_to(&truth.rotation), (t - truth.translation).norm() / truth.translation.norm())
}

macro_rules! suite {
    ($m:ident, $t:ty, $tol:expr) => {
        mod $m {
            use super::*;
            type T = $t;
            const TOL: f64 = $tol;

            #[test]
            fn dlt_recovers_projection_and_its_decomposition_noise_free() {
                let mut rng = Rng::new(11);
                for n in [6, 7, 10, 100, 1000] {
                    for _ in 0..10 {
                        let s = scene(&mut rng, n, 0.0, false);
                        let pts = cast3::<T>(&s.points);
                        let px = cast2::<T>(&s.pixels);
                        let p = dlt_projection(&pts, &px).unwrap().map(|x| x.to_f64());
                        let want = projection(&s);
                        let e = (p - want).amax() / want.amax();
                        assert!(e < TOL, "N = {n}: relative error of P {e:e}");
                        let (k, pose) = decompose_projection(&p.map(T::lit)).unwrap();
                        for (a, b) in [(k.fx, 800.0), (k.fy, 800.0), (k.cx, 320.0), (k.cy, 240.0)] {
                            assert!(rel(a.to_f64(), b) < TOL * 10.0, "N = {n}: K entry {} vs {b}", a);
                        }
                        assert!(k.skew.to_f64().abs() < TOL * 800.0);
                        let (er, et) = pose_errors(&pose, &s.pose);
                        assert!(er < TOL * 10.0 && et < TOL * 10.0, "N = {n}: R {er:e} t {et:e}");
                        // E = K^-1 P with K known.
                        let pose =
                            extrinsics_from_projection(&p.map(T::lit), &intrinsics::<T>(&s.k)).unwrap();
                        let (er, et) = pose_errors(&pose, &s.pose);
                        assert!(er < TOL * 10.0 && et < TOL * 10.0, "N = {n}: E: R {er:e} t {et:e}");
                    }
                }
            }

            #[test]
            fn linear_pose_recovers_the_pose_noise_free() {
                let mut rng = Rng::new(12);
                for n in [6, 10, 100, 1000] {
                    for _ in 0..10 {
                        let s = scene(&mut rng, n, 0.0, false);
                        let t1 = linear_pose(&cast3::<T>(&s.points), &cast2::<T>(&s.normalized)).unwrap();
                        let (er, et) = pose_errors(&t1, &s.pose);
                        assert!(er < TOL && et < TOL, "N = {n}: R {er:e} rad, t {et:e}");
                    }
                }
            }

            #[test]
            fn linear_pose_and_dlt_with_one_pixel_noise() {
                let mut rng = Rng::new(13);
                let (mut rot, mut tr, mut rot_dlt) = (vec![], vec![], vec![]);
                for _ in 0..100 {
                    let s = scene(&mut rng, 100, 1.0, false);
                    let t1 = linear_pose(&cast3::<T>(&s.points), &cast2::<T>(&s.normalized)).unwrap();
                    let (er, et) = pose_errors(&t1, &s.pose);
                    rot.push(er.to_degrees());
                    tr.push(et);
                    let p = dlt_projection(&cast3::<T>(&s.points), &cast2::<T>(&s.pixels)).unwrap();
                    let (_, pose) = decompose_projection(&p).unwrap();
                    rot_dlt.push(pose_errors(&pose, &s.pose).0.to_degrees());
                }
                let (mr, mt, md) = (median(&rot), median(&tr), median(&rot_dlt));
                let xr = rot.iter().cloned().fold(0.0, f64::max);
                println!(
                    "{}: 100 scenes, N = 100, 1 px: linear pose median rotation error {mr:.3} deg \
                          (max {xr:.3}), median relative translation error {mt:.4}; uncalibrated DLT \
                          median rotation error {md:.3} deg",
                    T::NAME
                );
                // Measured (both types alike, seed 13): 1.17 deg median (4.3 max), 0.0096, and
                // 2.35 deg for the uncalibrated DLT, which also estimates K. A linear estimate
                // minimises an algebraic error, so it is several times worse than the
                // refined pose; the bounds leave a factor of about 1.7.
                assert!(mr < 2.0 && xr < 8.0 && mt < 0.02 && md < 4.0, "{mr} {xr} {mt} {md}");
            }

            #[test]
            fn planar_pose_recovers_the_pose_noise_free_and_ranks_candidates() {
                let mut rng = Rng::new(14);
                for n in [4, 5, 10, 100] {
                    for _ in 0..10 {
                        let s = scene(&mut rng, n, 0.0, true);
                        let [best, other] =
                            planar_pose(&cast3::<T>(&s.points), &cast2::<T>(&s.normalized)).unwrap();
                        let (er, et) = pose_errors(&best.pose, &s.pose);
                        assert!(er < TOL * 10.0 && et < TOL * 10.0, "N = {n}: R {er:e} t {et:e}");
                        assert!(best.rms <= other.rms);
                        assert!(best.rms.to_f64() < TOL);
                    }
                }
            }

            /// A small marker seen nearly face-on (nine points on a 0.1 m square at 1.5 m,
            /// tilted 5-15 degrees, 0.5 px noise) has two poses that fit almost equally well,
            /// mirror tilts of each other, and the noise decides which fits better: the AR
            /// "pose flip". The second IPPE candidate must then be the truth. Measured (f64 and
            /// f32 alike): in 63 of 300 views the second candidate is the closer to the truth,
            /// its median error 5.5 degrees (worst 11.2) against 3.7 for the first where the first is, its
            /// RMS within 1.0-1.3 times the first's, the first then 10-21 degrees off (the
            /// flip). Asserted: at least 30 such views, the second candidate's median error
            /// there at most twice the first's where it wins, and none of them above 15 degrees.
            #[test]
            fn planar_second_pose_is_the_truth_in_ambiguous_views() {
                let mut rng = Rng::new(15);
                let k = pose_core::camera::Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
                let grid: Vec<Vector3<f64>> =
                    (0..9).map(|i| Vector3::new((i % 3) as f64 * 0.05 - 0.05, (i / 3) as f64 * 0.05 - 0.05, 0.0)).collect();
                let (mut first, mut second) = (vec![], vec![]);
                for _ in 0..300 {
                    let tilt = rng.range(5.0f64, 15.0).to_radians();
                    let az: f64 = rng.range(-3.1, 3.1);
                    let axis = Vector3::new(az.cos(), az.sin(), 0.0);
                    let rot = pose_core::Rotation::from_rotation_vector(&(axis * tilt)).unwrap();
                    let truth = Se3::new(rot, Vector3::new(rng.range(-0.1, 0.1), rng.range(-0.1, 0.1), 1.5));
                    let m: Vec<Vector2<T>> = grid
                        .iter()
                        .map(|p| {
                            let c = truth.transform_point(p);
                            let px = Vector2::new(k.fx * c.x / c.z + k.cx + rng.normal::<f64>() * 0.5, k.fy * c.y / c.z + k.cy + rng.normal::<f64>() * 0.5);
                            k.pixel_to_normalized(&px).map(T::lit)
                        })
                        .collect();
                    let cands = planar_pose(&cast3::<T>(&grid), &m).unwrap();
                    assert!(cands[0].rms <= cands[1].rms);
                    let e = [pose_errors(&cands[0].pose, &truth).0, pose_errors(&cands[1].pose, &truth).0];
                    if e[0] <= e[1] {
                        first.push(e[0]);
                    } else {
                        second.push(e[1]);
                    }
                }
                let median = |v: &mut Vec<f64>| {
                    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
                    v[v.len() / 2].to_degrees()
                };
                let worst = second.iter().fold(0.0f64, |a, b| a.max(*b)).to_degrees();
                let n2 = second.len();
                let (m1, m2) = (median(&mut first), median(&mut second));
                println!("{}: the truth is the second IPPE pose in {n2}/300 ambiguous views, its median error there {m2:.2} deg (worst {worst:.2}); the first's where it wins {m1:.2}", T::NAME);
                assert!(n2 >= 30 && m2 <= 2.0 * m1 && worst <= 15.0, "{n2} {m2} {m1} {worst}");
            }

            #[test]
            fn planar_pose_in_any_plane_orientation() {
                // The same target, turned into an arbitrary plane: the solver finds the plane.
                let mut rng = Rng::new(15);
                for _ in 0..10 {
                    let s = scene(&mut rng, 30, 0.0, true);
                    let g = Se3::new(rng.rotation::<f64>(), Vector3::new(1.0, -2.0, 0.5));
                    let moved: Vec<Vector3<f64>> = s.points.iter().map(|p| g.transform_point(p)).collect();
                    let truth = s.pose * g.inverse();
                    let [best, _] = planar_pose(&cast3::<T>(&moved), &cast2::<T>(&s.normalized)).unwrap();
                    let (er, et) = pose_errors(&best.pose, &truth);
                    assert!(er < TOL * 100.0 && et < TOL * 100.0, "R {er:e} t {et:e}");
                }
            }

            #[test]
            fn homography_and_its_decomposition_noise_free() {
                let mut rng = Rng::new(16);
                for _ in 0..10 {
                    let s = scene(&mut rng, 20, 0.0, true);
                    let plane: Vec<Vector2<T>> = s.points.iter().map(|p| p.xy().map(T::lit)).collect();
                    let h = homography(&plane, &cast2::<T>(&s.normalized)).unwrap();
                    let pose = pose_from_homography(&h).unwrap();
                    let (er, et) = pose_errors(&pose, &s.pose);
                    assert!(er < TOL * 10.0 && et < TOL * 10.0, "R {er:e} t {et:e}");
                }
            }

            #[test]
            fn degenerate_input_is_an_error() {
                let mut rng = Rng::new(17);
                let s = scene(&mut rng, 20, 0.0, false);
                let pts = cast3::<T>(&s.points);
                let px = cast2::<T>(&s.pixels);
                let m = cast2::<T>(&s.normalized);
                // Too few points.
                assert!(matches!(
                    dlt_projection(&pts[..5], &px[..5]),
                    Err(Error::TooFewPoints { needed: 6, got: 5 })
                ));
                assert!(matches!(linear_pose(&pts[..5], &m[..5]), Err(Error::TooFewPoints { .. })));
                assert!(matches!(
                    planar_pose(&pts[..3], &m[..3]),
                    Err(Error::TooFewPoints { needed: 4, .. })
                ));
                assert!(matches!(linear_pose(&pts, &m[..19]), Err(Error::LengthMismatch { .. })));
                // Non-finite values.
                let mut bad = pts.clone();
                bad[3].y = T::lit(f64::NAN);
                assert!(matches!(dlt_projection(&bad, &px), Err(Error::NonFinite { .. })));
                let mut badm = m.clone();
                badm[0].x = T::lit(f64::INFINITY);
                assert!(matches!(linear_pose(&pts, &badm), Err(Error::NonFinite { .. })));
                assert!(matches!(planar_pose(&pts, &badm), Err(Error::NonFinite { .. })));
                // Coplanar points to the non-planar methods; a non-planar set to the planar one.
                let p = scene(&mut rng, 20, 0.0, true);
                let ppts = cast3::<T>(&p.points);
                let pm = cast2::<T>(&p.normalized);
                for r in [
                    dlt_projection(&ppts, &cast2::<T>(&p.pixels)).map(|_| ()),
                    linear_pose(&ppts, &pm).map(|_| ()),
                ] {
                    match r {
                        Err(Error::Degenerate { reason }) => assert!(reason.contains("coplanar"), "{reason}"),
                        other => panic!("expected coplanar error, got {other:?}"),
                    }
                }
                assert!(matches!(planar_pose(&pts, &m), Err(Error::Degenerate { .. })));
                // Collinear points.
                let line: Vec<Vector3<T>> = (0..10)
                    .map(|i| Vector3::new(T::lit(i as f64 * 0.1), T::lit(i as f64 * 0.2), T::lit(5.0)))
                    .collect();
                let lm: Vec<Vector2<T>> = line.iter().map(|p| Vector2::new(p.x / p.z, p.y / p.z)).collect();
                for r in [linear_pose(&line, &lm).map(|_| ()), planar_pose(&line, &lm).map(|_| ())] {
                    match r {
                        Err(Error::Degenerate { reason }) => {
                            assert!(reason.contains("collinear"), "{reason}")
                        }
                        other => panic!("expected collinear error, got {other:?}"),
                    }
                }
                // Repeated points, all image points equal.
                let same = vec![pts[0]; 10];
                assert!(matches!(linear_pose(&same, &m[..10]), Err(Error::Degenerate { .. })));
                let one = vec![m[0]; 20];
                assert!(matches!(linear_pose(&pts, &one), Err(Error::Degenerate { .. })));
                // A plane seen edge-on projects to a line.
                let edge: Vec<Vector3<T>> = (0..12)
                    .map(|i| Vector3::new(T::lit((i % 4) as f64), T::lit((i / 4) as f64), T::lit(0.0)))
                    .collect();
                let em: Vec<Vector2<T>> =
                    edge.iter().map(|p| Vector2::new(p.x / T::lit(5.0), T::lit(0.0))).collect();
                assert!(matches!(planar_pose(&edge, &em), Err(Error::Degenerate { .. })));
                // Points behind the camera: the depths decide the sign, so a scene split in front
                // of and behind the camera cannot be a pose.
                let mut split = s.pose;
                split.translation.z = 0.0;
                let sm: Vec<Vector2<T>> = s
                    .points
                    .iter()
                    .map(|x| {
                        let c = split.transform_point(x);
                        Vector2::new(T::lit(c.x / c.z), T::lit(c.y / c.z))
                    })
                    .collect();
                assert!(linear_pose(&pts, &sm).is_err());
                // A projection matrix with a singular block.
                assert!(decompose_projection(&Matrix3x4::<T>::zeros()).is_err());
            }
        }
    };
}

suite!(f64_suite, f64, 1e-9);
suite!(f32_suite, f32, 1e-4);
