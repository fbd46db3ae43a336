//! P3P (Lambda Twist), EPnP (planar and not) and RANSAC with outliers, in f64 and f32.
//!
//! Tolerances: noise-free minimal and linear solvers recover the pose to 1e-9 (f64) and 1e-4
//! (f32) as the other solvers; near-degenerate triples are allowed to lose accuracy (they are
//! ill-conditioned by nature) but never to return a NaN or a pose that does not reproduce the
//! triangle. RANSAC's success is a rotation error under 1 degree (the criterion).

#![cfg(feature = "alloc")] // solve_pnp_ransac allocates its mask; the no-feature run skips this file
#![allow(clippy::needless_range_loop)]

use crate::common;
use common::*;

use nalgebra::{Vector2, Vector3};
use pose_core::epnp::epnp;
use pose_core::p3p::p3p;
use pose_core::ransac::{
    ransac_in, solve_pnp_ransac, solve_pnp_ransac_in, Estimator, HomographyEstimator, PnpEstimator,
    RansacOptions, RegistrationEstimator, Scoring,
};
use pose_core::refine::Options;
use pose_core::rng::Rng;
use pose_core::{Error, Real, Rotation, Se3};

// P3P on near-degenerate triples (`p3p_near_degenerate_triples_never_return_nan`): the least
// share whose true pose is among the solutions, a fence below what was measured (f64: 76/150
// nearly collinear, 125/129 near the danger cylinder; f32, ten thousand times further from
// degenerate: 19/150 and 106/129).
const COLLINEAR_F64: f64 = 0.4;
const CYLINDER_F64: f64 = 0.9;
const COLLINEAR_F32: f64 = 0.08;
const CYLINDER_F32: f64 = 0.7;
/// A scene whose first `outliers` fraction of image points is replaced by uniform points in
/// the 640x480 image.
fn outlier_scene(rng: &mut Rng, n: usize, ratio: f64, planar: bool) -> (Scene, Vec<bool>) {
    let mut s = scene(rng, n, 1.0, planar);
    let mut truth = vec![true; n];
    let k = (ratio * n as f64).round() as usize;
    for i in 0..k {
        let p = Vector2::new(rng.range(0.0, 640.0), rng.range(0.0, 480.0));
        s.pixels[i] = p;
        s.normalized[i] = s.k.pixel_to_normalized(&p);
        truth[i] = false;
    }
    (s, truth)
}

macro_rules! suite {
    ($m:ident, $t:ty, $tol:expr) => {
        mod $m {
            use super::*;
            use num_traits::{One, Zero};
            type T = $t;
            const TOL: f64 = $tol;

            #[test]
            fn p3p_recovers_random_triples() {
                let mut rng = Rng::new(31);
                let mut errs = vec![];
                for _ in 0..500 {
                    let s = scene(&mut rng, 3, 0.0, false);
                    let w: [Vector3<T>; 3] = core::array::from_fn(|i| s.points[i].map(T::lit));
                    let rays: [Vector3<T>; 3] = core::array::from_fn(|i| s.normalized[i].push(1.0).map(T::lit));
                    let sols = p3p(&w, &rays);
                    assert!(sols.len <= 4);
                    let best = sols.as_slice().iter().map(|p| errors(p, &s.pose).0.max(errors(p, &s.pose).1)).fold(f64::INFINITY, f64::min);
                    errs.push(best);
                    for p in sols.as_slice() {
                        // Every solution reproduces the three rays.
                        for i in 0..3 {
                            let c = p.transform_point(&w[i]);
                            assert!(c.z > T::zero());
                            let e = (Vector2::new(c.x / c.z, c.y / c.z) - rays[i].xy()).amax();
                            assert!(e.to_f64() < TOL * 100.0, "ray {i}: {e}");
                        }
                    }
                }
                errs.sort_by(|a, b| a.partial_cmp(b).unwrap());
                let (med, p99) = (errs[250], errs[495]);
                let missing = errs.iter().filter(|e| !e.is_finite()).count();
                println!("{}: P3P over 500 random triples, error of the best solution: median {med:e}, \
                          99th percentile {p99:e}, worst {:e}, {missing} without a solution", T::NAME, errs[499]);
                // The worst triples are close to a degenerate configuration, where P3P itself
                // is ill-conditioned (depth 4-8 times the triangle's size amplifies rounding by
                // 1e2-1e3): f64 at rounding level, f32 within 1e3 eps at the median.
                if T::EPS.to_f64() < 1e-10 {
                    assert!(med < 1e-12 && p99 < TOL && missing == 0);
                } else {
                    assert!(med < 1e3 * T::EPS.to_f64() && p99 < 1e-2 && missing <= 5, "{med} {p99} {missing}");
                }
            }

            #[test]
            fn p3p_near_degenerate_triples_never_return_nan() {
                let mut rng = Rng::new(32);
                // True pose among the solutions, per kind of triple: [nearly collinear, danger cylinder].
                let (mut found, mut tried) = ([0usize; 2], [0usize; 2]);
                let total = 300;
                // How far from degenerate: 1e-6 of the triangle's size in f64; in f32 that is
                // 8 ulp, collinear at its resolution (no triple of 150 solved), so 1e-2 there.
                let near = if T::EPS.to_f64() < 1e-10 { 1e-6 } else { 1e-2 };
                for k in 0..total {
                    let truth = Se3::new(rng.rotation::<f64>(), Vector3::new(0.0, 0.0, 5.0));
                    let a = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
                    let b = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
                    let kind = k % 2;
                    let c = if kind == 0 {
                        // Nearly collinear: c on the line ab, `near` of its length off it.
                        let off = (b - a).cross(&Vector3::new(0.3, 0.5, 0.7)).normalize() * ((b - a).norm() * near);
                        a + (b - a) * rng.range(0.2, 0.8) + off
                    } else {
                        // Near the danger cylinder (the cylinder through the three points whose
                        // axis is their plane's normal: a camera centre on it makes P3P's
                        // Jacobian singular). The plane through a and b along a random
                        // direction; P, the camera centre's foot on it; c on the circle through
                        // a, b and P, `near` of the radius outside it.
                        let d = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
                        let n = (b - a).cross(&d).normalize();
                        let centre = truth.camera_center();
                        let p = centre - n * (centre - a).dot(&n);
                        let (u, v) = (b - a, p - a);
                        let w = u.cross(&v);
                        let o = a + (v * u.norm_squared() - u * v.norm_squared()).cross(&w) / (2.0 * w.norm_squared());
                        let r = (a - o).norm();
                        let e1 = (a - o) / r;
                        let e2 = n.cross(&e1);
                        let th: f64 = rng.range(0.5, 1.5);
                        o + (e1 * th.cos() + e2 * th.sin()) * (r * (1.0 + near))
                    };
                    // Only triples in front of the camera and not too far (the circle can be huge).
                    let cam = [a, b, c].map(|p| truth.transform_point(&p));
                    if cam.iter().any(|q| q.z < 0.5 || q.norm() > 50.0) {
                        continue;
                    }
                    tried[kind] += 1;
                    let w = [a, b, c].map(|p| p.map(T::lit));
                    let rays = cam.map(|q| q.map(T::lit));
                    let sols = p3p(&w, &rays);
                    for p in sols.as_slice() {
                        assert!(p.rotation.matrix().iter().all(|x| x.is_finite()) && p.translation.iter().all(|x| x.is_finite()));
                    }
                    if sols.as_slice().iter().any(|p| errors(p, &truth).0 < 1e-3) {
                        found[kind] += 1;
                    }
                }
                println!("{}: true pose among the solutions: nearly collinear {}/{}, danger cylinder {}/{}",
                         T::NAME, found[0], tried[0], found[1], tried[1]);
                // Both kinds are ill-conditioned on purpose; what is asserted is that P3P keeps
                // finding the truth on most of them (measured: see the bounds) and never
                // returns a non-finite pose.
                assert!(tried[0] >= 100 && tried[1] >= 50, "{tried:?}");
                let rate = |i: usize| found[i] as f64 / tried[i] as f64;
                let (collinear, cylinder) = if T::EPS.to_f64() < 1e-10 { (COLLINEAR_F64, CYLINDER_F64) } else { (COLLINEAR_F32, CYLINDER_F32) };
                assert!(rate(0) >= collinear && rate(1) >= cylinder, "{found:?} of {tried:?}");
                // Exactly collinear points give no solution at all.
                let line = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 1.0, 1.0), Vector3::new(2.0, 2.0, 2.0)].map(|p| p.map(T::lit));
                let rays = line.map(|p| (p + Vector3::new(T::zero(), T::zero(), T::lit(5.0))));
                assert_eq!(p3p(&line, &rays).len, 0);
                // Repeated points likewise.
                let rep = [line[0], line[0], line[1]];
                assert_eq!(p3p(&rep, &rays).len, 0);
                // A non-finite ray of a well-posed triple (one that solves without it).
                let tri = [Vector3::new(-1.0, 0.0, 0.0), Vector3::new(1.0, 0.2, 0.1), Vector3::new(0.1, 1.0, -0.2)].map(|p| p.map(T::lit));
                let rays = tri.map(|p| p + Vector3::new(T::zero(), T::zero(), T::lit(5.0)));
                assert!(p3p(&tri, &rays).len >= 1);
                for bad_value in [f64::NAN, f64::INFINITY] {
                    let mut bad = rays;
                    bad[1].x = T::lit(bad_value);
                    assert_eq!(p3p(&tri, &bad).len, 0, "{bad_value}");
                    let mut bad_world = tri;
                    bad_world[2].z = T::lit(bad_value);
                    assert_eq!(p3p(&bad_world, &rays).len, 0, "{bad_value}");
                }
            }

            #[test]
            fn epnp_recovers_planar_and_non_planar_scenes() {
                let mut rng = Rng::new(33);
                let mut degenerate = 0;
                for planar in [false, true] {
                    for n in [4usize, 5, 10, 100] {
                        for _ in 0..20 {
                            let s = scene(&mut rng, n, 0.0, planar);
                            let pose = match epnp(&cast3::<T>(&s.points), &cast2::<T>(&s.normalized)) {
                                Ok(p) => p,
                                // Four random points can be collinear to within f32's
                                // degeneracy tolerance (a thickness of 2 % of their extent).
                                Err(Error::Degenerate { .. }) if n == 4 && T::EPS.to_f64() > 1e-10 => {
                                    degenerate += 1;
                                    continue;
                                }
                                Err(e) => panic!("planar {planar} N = {n}: {e} {:?}", s.points),
                            };
                            let (er, et) = errors(&pose, &s.pose);
                            // EPnP at the minimum (N = 4, non-planar) is less accurate in f32.
                            let tol = if n == 4 && T::EPS.to_f64() > 1e-10 { TOL * 10.0 } else { TOL };
                            assert!(er < tol && et < tol, "planar {planar} N = {n}: {er:e} {et:e}");
                        }
                    }
                }
                assert!(degenerate <= 2, "{degenerate}");
                // With 1 px noise, planar sets included: no failures (OpenCV's EPnP fails on
                // 50-60 % of planar sets).
                let (mut errs, mut fails) = (vec![], 0);
                for k in 0..200 {
                    let s = scene(&mut rng, 50, 1.0, k % 2 == 1);
                    match epnp(&cast3::<T>(&s.points), &cast2::<T>(&s.normalized)) {
                        Ok(p) => {
                            let e = errors(&p, &s.pose).0.to_degrees();
                            errs.push(e);
                            if e > 5.0 {
                                fails += 1;
                            }
                        }
                        Err(_) => fails += 1,
                    }
                }
                println!("{}: EPnP, 200 scenes (half planar), N = 50, 1 px: median rotation error {:.3} deg, {fails} above 5 deg", T::NAME, median(&errs));
                // Measured: 2 of the 100 planar scenes take the other pose of the planar
                // ambiguity, which the noise makes fit as well; none of the non-planar ones.
                assert!(fails <= 3, "{fails}");
                assert!(matches!(epnp(&cast3::<T>(&scene(&mut rng, 3, 0.0, false).points), &[Vector2::zeros(); 3]), Err(Error::TooFewPoints { .. })));
            }

            #[test]
            fn ransac_success_rate_with_outliers() {
                // 1 px noise, 4 px threshold; success: rotation error under 1 degree.
                let mut rng = Rng::new(34);
                for n in [100usize, 1000] {
                    for ratio in [0.0, 0.1, 0.3, 0.5, 0.7] {
                        let (mut ok, mut rot, mut tr) = (0, vec![], vec![]);
                        let scenes = 200;
                        for k in 0..scenes {
                            let (s, _) = outlier_scene(&mut rng, n, ratio, false);
                            let pts = cast3::<T>(&s.points);
                            let m = cast2::<T>(&s.normalized);
                            let mut o = RansacOptions::new(T::lit(4.0 / 800.0));
                            o.seed = k as u64;
                            let Ok((sol, _mask)) = solve_pnp_ransac(&pts, &m, &o, &Options::default()) else { continue };
                            let (er, et) = errors(&sol.pose, &s.pose);
                            rot.push(er.to_degrees());
                            tr.push(et);
                            if er.to_degrees() < 1.0 {
                                ok += 1;
                            }
                        }
                        let rate = ok as f64 / scenes as f64;
                        println!("{}: RANSAC N = {n}, {:>2.0} % outliers: success {:.1} %, median rotation error {:.4} deg, median relative translation error {:.5}",
                                 T::NAME, ratio * 100.0, rate * 100.0, median(&rot), median(&tr));
                        if ratio <= 0.5 {
                            assert!(rate >= 0.99, "N = {n}, {ratio}: {rate}");
                        }
                    }
                }
            }

            #[test]
            fn ransac_on_planar_scenes_finds_the_global_optimum() {
                // A planar target's pose is ill-conditioned and two-fold ambiguous: success is
                // ending at the least-squares optimum of the inliers (at most the cost of the
                // pose refined from the truth), whether or not noise puts that within 1 degree.
                let mut rng = Rng::new(37);
                let (mut ok, mut within, mut rot) = (0, 0, vec![]);
                let scenes = 100;
                for k in 0..scenes {
                    let (s, truth_mask) = outlier_scene(&mut rng, 100, 0.3, true);
                    let pts = cast3::<T>(&s.points);
                    let m = cast2::<T>(&s.normalized);
                    let mut o = RansacOptions::new(T::lit(4.0 / 800.0));
                    o.seed = k as u64;
                    // The firmware path (caller's buffers), which must reach the optimum on
                    // its own: the second IPPE pose is refined in solve_pnp_ransac_in.
                    let est = PnpEstimator::new(&pts, &m).unwrap();
                    let (mut mask, mut scratch) = (vec![false; pts.len()], vec![T::zero(); est.scratch_len()]);
                    let (sol, r) = solve_pnp_ransac_in(&pts, &m, &o, &Options::default(), &mut mask, &mut scratch).unwrap();
                    assert_eq!(r.inliers, mask.iter().filter(|b| **b).count());
                    let w: Vec<T> = mask.iter().map(|b| if *b { T::one() } else { T::zero() }).collect();
                    let lm = Options::<T>::method("lm").unwrap();
                    let from_truth = pose_core::refine::refine_in(&pose_core::refine::Problem::pnp(&pts, &m).with_weights(&w), &cast_pose::<T>(&s.pose), &lm, &mut []).unwrap();
                    let agree = mask.iter().zip(&truth_mask).filter(|(a, b)| a == b).count();
                    if sol.cost <= from_truth.cost * (T::one() + T::lit(1e-3)) && agree >= 95 {
                        ok += 1;
                    }
                    let e = errors(&sol.pose, &s.pose).0.to_degrees();
                    rot.push(e);
                    within += (e < 1.0) as usize;
                }
                println!("{}: planar RANSAC, N = 100, 30 % outliers: {ok}/{scenes} at the optimum, {within} within 1 degree, median error {:.3} deg", T::NAME, median(&rot));
                assert!(ok >= 99, "{ok}");
            }

            #[test]
            fn ransac_is_deterministic_skips_degenerate_samples_and_reports_no_model() {
                let mut rng = Rng::new(35);
                let (s, truth_mask) = outlier_scene(&mut rng, 200, 0.3, false);
                let pts = cast3::<T>(&s.points);
                let m = cast2::<T>(&s.normalized);
                let o = RansacOptions::new(T::lit(4.0 / 800.0));
                let a = solve_pnp_ransac(&pts, &m, &o, &Options::default()).unwrap();
                let b = solve_pnp_ransac(&pts, &m, &o, &Options::default()).unwrap();
                assert_eq!(a.0.pose, b.0.pose);
                assert_eq!(a.1, b.1);
                // The inlier mask finds the true inliers (1 px noise, 4 px threshold).
                let agree = a.1.iter().zip(&truth_mask).filter(|(x, y)| x == y).count();
                assert!(agree >= 195, "{agree}/200");
                // Collinear triples are degenerate samples, repeated points too.
                let est = PnpEstimator::new(&pts, &m).unwrap();
                let mut line = pts.clone();
                line[1] = (line[0] + line[2]) * T::lit(0.5);
                let est_line = PnpEstimator::new(&line, &m).unwrap();
                assert!(est_line.is_degenerate(&[0, 1, 2]));
                let mut rep = pts.clone();
                rep[1] = rep[0];
                assert!(PnpEstimator::new(&rep, &m).unwrap().is_degenerate(&[0, 1, 2]));
                assert!(!est.is_degenerate(&[3, 4, 5]));
                // All points outliers: no model.
                let junk: Vec<Vector2<T>> = (0..100).map(|_| Vector2::new(T::lit(rng.range(-0.4, 0.4)), T::lit(rng.range(-0.3, 0.3)))).collect();
                let mut o2 = o;
                o2.min_inliers = 30;
                o2.max_trials = 500;
                let r = solve_pnp_ransac(&pts[..100], &junk, &o2, &Options::default());
                assert!(matches!(r, Err(Error::NoConsensus { .. })), "{r:?}");
                // Bad arguments.
                let est = PnpEstimator::new(&pts, &m).unwrap();
                let mut mask = vec![false; 3];
                assert!(ransac_in(&est, &o, &mut mask, &mut []).is_err());
                let mut bad = o;
                bad.threshold = T::lit(f64::NAN);
                let mut mask = vec![false; pts.len()];
                let mut sc = vec![T::zero(); est.scratch_len()];
                assert!(ransac_in(&est, &bad, &mut mask, &mut sc).is_err());
                assert!(PnpEstimator::new(&pts[..5], &m).is_err());
            }

            #[test]
            fn registration_and_homography_ransac() {
                let mut rng = Rng::new(36);
                let truth = Se3::new(rng.rotation::<f64>(), Vector3::new(0.5, -1.0, 2.0));
                let src: Vec<Vector3<T>> = (0..200).map(|_| Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)).map(T::lit)).collect();
                let mut dst: Vec<Vector3<T>> = src.iter().map(|p| {
                    let q = truth.transform_point(&p.map(|x| x.to_f64()));
                    (q + Vector3::new(rng.normal::<f64>(), rng.normal::<f64>(), rng.normal::<f64>()) * 1e-3).map(T::lit)
                }).collect();
                for d in dst.iter_mut().take(80) {
                    *d = Vector3::new(rng.range(-3.0, 3.0), rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)).map(T::lit);
                }
                let est = RegistrationEstimator::new(&src, &dst).unwrap();
                let mut mask = vec![false; 200];
                let mut sc = vec![T::zero(); est.scratch_len()];
                let r = ransac_in(&est, &RansacOptions::new(T::lit(5e-3)), &mut mask, &mut sc).unwrap();
                assert!(r.inliers >= 115 && r.inliers <= 125, "{}", r.inliers);
                assert!(errors(&r.model, &truth).0 < 1e-3);
                // A homography with 40 % outliers.
                let h = nalgebra::Matrix3::new(1.0, 0.1, 0.2, -0.05, 0.9, 0.1, 0.02, -0.01, 1.0);
                let plane: Vec<Vector2<T>> = (0..100).map(|_| Vector2::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)).map(T::lit)).collect();
                let mut image: Vec<Vector2<T>> = plane.iter().map(|u| { let p = h * u.map(|x| x.to_f64()).push(1.0); Vector2::new(p.x / p.z, p.y / p.z).map(T::lit) }).collect();
                for im in image.iter_mut().take(40) {
                    *im = Vector2::new(rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)).map(T::lit);
                }
                let est = HomographyEstimator::new(&plane, &image).unwrap();
                let mut mask = vec![false; 100];
                let mut o = RansacOptions::new(T::lit(1e-3));
                o.scoring = Scoring::Ransac;
                let r = ransac_in(&est, &o, &mut mask, &mut []).unwrap();
                assert_eq!(r.inliers, 60);
                let hn = r.model / r.model[(2, 2)];
                assert!((hn.map(|x| x.to_f64()) - h).amax() < TOL * 1e3);
                let _ = Rotation::<T>::identity();
                let _ = T::one();
            }
        }
    };
}

suite!(f64_suite, f64, 1e-9);
suite!(f32_suite, f32, 1e-4);

/// The PnP estimator's block residuals (the lanes the scoring uses) equal its one-point
/// residual for every point, behind the camera (the largest number) included, in both types:
/// the scoring and the inlier mask are the same as one point at a time.
fn block_residuals_equal_one_at_a_time<T: Real>() {
    let mut rng = Rng::new(41);
    let (s, _) = outlier_scene(&mut rng, 150, 0.3, false);
    let pts = cast3::<T>(&s.points);
    let m = cast2::<T>(&s.normalized);
    let est = PnpEstimator::new(&pts, &m).unwrap();
    // The true pose, and one that puts part of the scene behind the camera.
    let behind = Se3::new(cast_pose::<T>(&s.pose).rotation, Vector3::new(T::zero(), T::zero(), -T::one()));
    for pose in [cast_pose::<T>(&s.pose), behind] {
        for (start, len) in [(0, 150), (7, 64), (149, 1)] {
            let mut r = vec![T::zero(); len];
            est.residuals(&pose, start, &mut r);
            for (k, x) in r.iter().enumerate() {
                let one = est.residual(&pose, start + k);
                let tol = T::lit(4.0) * T::EPS * one.abs();
                assert!((*x - one).abs() <= tol, "{} point {}: {x} vs {one}", T::NAME, start + k);
            }
        }
    }
}

#[test]
fn block_residuals_equal_one_at_a_time_f64_and_f32() {
    block_residuals_equal_one_at_a_time::<f64>();
    block_residuals_equal_one_at_a_time::<f32>();
}
