//! The shortcuts of the subset iteration give the answers of the long way: the iteration on a subset finished
//! over every point ([`Options::subset_points`]) lands on the least-squares optimum of every
//! point; the acceptance test read from the solver's sums gives `accept`'s verdict and error;
//! and a subset that is degenerate where the whole is not falls back.
//!
//! Tolerances: the finish stops when its remaining Gauss-Newton step is within a quarter of a
//! standard error (Mahalanobis length under the covariance), so the pose is asserted within
//! 0.3 of the f64 updated LM's optimum over every point, beyond the distance of the same type's
//! LM (in f32 its rounding alone moves the optimum by up to half a standard error at
//! N = 10,000). RMS errors agree to `64 eps N` relative (the same sums, in another order).
#![cfg(feature = "alloc")]

use crate::common;
use common::*;

use nalgebra::{Vector2, Vector3};
use pose_core::camera::{Camera, Intrinsics};
use pose_core::refine::{solve_pnp, Acceptance, Options, Problem};
use pose_core::rng::Rng;
use pose_core::solve::{accept, solve_pnp_pixels, Method};
use pose_core::{Error, Real, Rotation, Se3};

/// `d^T C^-1 d` for the left perturbation `d = log(a b^-1)` and `b`'s covariance `C`.
fn mahalanobis<T: Real>(a: &Se3<T>, b: &Se3<T>, cov: &nalgebra::Matrix6<T>) -> f64 {
    let d = (*a * b.inverse()).log().unwrap().map(|x| x.to_f64());
    let c = cov.map(|x| x.to_f64());
    let ci = c.try_inverse().unwrap();
    (d.transpose() * ci * d)[(0, 0)].sqrt()
}

fn optimum_agrees<T: Real>() {
    let mut rng = Rng::new(19);
    let mut worst = 0.0f64;
    for (n, planar) in [(600, false), (2000, false), (10000, false), (2000, true), (10000, true)] {
        for _ in 0..6 {
            let s = scene(&mut rng, n, 1.0, planar);
            // The reference: the updated LM on every point (no subset) in f64, from the truth.
            let problem64 = Problem::pnp(&s.points, &s.normalized);
            let lm64 =
                pose_core::refine::refine(&problem64, &s.pose, &Options::method("lm").unwrap()).unwrap();
            let cov = lm64.covariance.unwrap();
            let pts = cast3::<T>(&s.points);
            let m = cast2::<T>(&s.normalized);
            let problem = Problem::pnp(&pts, &m);
            let start = cast_pose::<T>(&s.pose);
            let lm = pose_core::refine::refine(&problem, &start, &Options::method("lm").unwrap()).unwrap();
            let fast = if planar {
                pose_core::refine::refine(&problem, &start, &Options::default()).unwrap()
            } else {
                solve_pnp(&problem, &Options::default()).unwrap()
            };
            let as64 = |p: &Se3<T>| {
                Se3::new(
                    Rotation::project(&p.rotation.matrix().map(|x| x.to_f64())).unwrap(),
                    p.translation.map(|x| x.to_f64()),
                )
            };
            let d = mahalanobis(&as64(&fast.pose), &lm64.pose, &cov);
            // This type's own LM optimum is off by its rounding (f32 over 10,000 points:
            // about half a standard error); the finish may add its quarter to that.
            let own = mahalanobis(&as64(&lm.pose), &lm64.pose, &cov);
            worst = worst.max(d - own);
            assert!(
                d <= own + 0.3,
                "{} N = {n} planar {planar}: {d:.3} standard errors from the optimum ({own:.3} for LM)",
                T::NAME
            );
            let rel = (fast.rms - lm.rms).abs() / lm.rms;
            assert!(rel.to_f64() <= 1e-3, "{} N = {n}: rms {} vs {}", T::NAME, fast.rms, lm.rms);
        }
    }
    println!(
        "{}: the subset and finish at most {worst:.3} standard errors farther from the optimum than LM",
        T::NAME
    );
}

#[test]
fn subset_then_finish_is_the_optimum_f64() {
    optimum_agrees::<f64>();
}

#[test]
fn subset_then_finish_is_the_optimum_f32() {
    optimum_agrees::<f32>();
}

/// The largest distance, in standard errors, of the default solve from pixels from the optimum
/// (LM from the truth run to its step tolerance), over `per` scenes of each `(N, planar)`.
fn worst_from_optimum(seed: u64, cases: &[(usize, bool)], per: usize) -> f64 {
    let mut rng = Rng::new(seed);
    let mut worst = 0.0f64;
    for &(n, planar) in cases {
        for _ in 0..per {
            let s = scene(&mut rng, n, 1.0, planar);
            let problem = Problem::pnp(&s.points, &s.normalized);
            let lm = pose_core::refine::refine(&problem, &s.pose, &Options::method("lm").unwrap()).unwrap();
            let cam = Camera::pinhole(s.k);
            let e = solve_pnp_pixels(&s.points, &s.pixels, &cam, Method::Auto, &Options::default()).unwrap();
            worst = worst.max(mahalanobis(&e.pose, &lm.pose, &lm.covariance.unwrap()));
        }
    }
    worst
}

/// From 30 points up to the subset (f64), the default iterates Gauss-Newton on the updated
/// Jacobian on every point and stops within an eighth of a standard error of the optimum (the
/// f64 updated LM's from the truth): asserted within 0.15 of one, planar and not, N = 30, 100,
/// 300, against the patent's fixed Jacobian (`subset_points = 0`), whose bias leaves it up to
/// 0.6 away (measured). f32 keeps the patent's iteration: it stores a fixed Jacobian.
#[test]
fn whole_gauss_newton_reaches_the_optimum() {
    let cases = [(30, false), (100, false), (300, false), (30, true), (100, true), (300, true)];
    let worst = worst_from_optimum(23, &cases, 10);
    assert!(worst <= 0.15, "{worst:.3} standard errors from the optimum");
    let (p, m) = (vec![Vector3::<f64>::zeros(); 100], vec![Vector2::<f64>::zeros(); 100]);
    assert_eq!(pose_core::refine::workspace_len(&Problem::pnp(&p, &m), &Options::default()), 0);
    let (p, m) = (vec![Vector3::<f32>::zeros(); 100], vec![Vector2::<f32>::zeros(); 100]);
    assert_eq!(pose_core::refine::workspace_len(&Problem::pnp(&p, &m), &Options::default()), 100 * 12);
}

/// Below 30 points the updated LM from `T1` stops, in f64, once its undamped step is within a
/// sixty-fourth of a standard error (issue 19: 5-12 % fewer instructions at N = 6-29, callgrind
/// over 300 scenes): the pose is that close to the optimum, which LM from the truth run to its
/// step tolerance finds. 0.03 allowed (a sixty-fourth is 0.016; the stop measures the step in
/// the linearised model).
#[test]
fn small_lm_stops_within_a_sixty_fourth_of_a_standard_error() {
    let worst = worst_from_optimum(29, &[(6, false), (8, false), (10, false), (20, false), (29, false)], 20);
    assert!(worst <= 0.03, "{worst:.3} standard errors from the optimum");
}

/// Through the pixel entry point, planar and not: with and without the subset, the same pose
/// (within the finish's quarter of a standard error) and the same RMS, which the fused
/// acceptance test reports exactly as `accept` computes it. N = 10,000 planar: the subset
/// grown as sqrt(N) (`planar_subset`, 357 points).
#[test]
fn pixel_path_with_and_without_subset() {
    let mut rng = Rng::new(5);
    for (planar, n) in [(false, 3000), (true, 3000), (true, 10_000)] {
        for _ in 0..4 {
            let s = scene(&mut rng, n, 1.0, planar);
            let cam = Camera::pinhole(s.k);
            let with =
                solve_pnp_pixels(&s.points, &s.pixels, &cam, Method::Auto, &Options::default()).unwrap();
            let mut off = Options::default();
            off.subset_points = 0;
            let without = solve_pnp_pixels(&s.points, &s.pixels, &cam, Method::Auto, &off).unwrap();
            let d = mahalanobis(&with.pose, &without.pose, &without.covariance.unwrap());
            assert!(d <= 0.3, "planar {planar}: {d:.3}");
            let again = accept(&cam, &with.pose, &s.points, &s.pixels, &Options::default()).unwrap();
            assert!(
                (with.rms_px - again).abs() <= 64.0 * f64::EPSILON * n as f64 * again,
                "{} vs {again}",
                with.rms_px
            );
        }
    }
}

/// The fused test refuses what `accept` refuses, with the same limit.
#[test]
fn fused_acceptance_refuses_like_accept() {
    let mut rng = Rng::new(8);
    for planar in [false, true] {
        let s = scene(&mut rng, 1000, 1.0, planar);
        let cam = Camera::pinhole(s.k);
        // 1e-4 rad is 0.08 px at f = 800: a 1 px fit is refused.
        let strict = Options::default().with_acceptance(Acceptance::try_new(1e-4, 0.5).unwrap());
        let r = solve_pnp_pixels(&s.points, &s.pixels, &cam, Method::Auto, &strict);
        let pose =
            solve_pnp_pixels(&s.points, &s.pixels, &cam, Method::Auto, &Options::default()).unwrap().pose;
        let direct = accept(&cam, &pose, &s.points, &s.pixels, &strict);
        match (r, direct) {
            (
                Err(Error::PoorFit { rms_px: a, limit_px: la }),
                Err(Error::PoorFit { rms_px: b, limit_px: lb }),
            ) => {
                assert!((a - b).abs() <= 1e-9 * b && (la - lb).abs() <= 1e-9 * lb, "{a} {la} vs {b} {lb}");
            }
            other => panic!("planar {planar}: {other:?}"),
        }
    }
}

/// Regression: a grid whose row length equals the subset's stride gives a subset of
/// one column, collinear, though the grid is not: the IPPE start and the refinement fall back
/// to every point and find the pose.
#[test]
fn collinear_subset_falls_back() {
    let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
    let cam = Camera::pinhole(k);
    let truth = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(0.2, -0.1, 0.05)).unwrap(),
        Vector3::new(0.0, 0.0, 3.0),
    );
    // 4 columns x 250 rows: 1000 points, stride ceil(1000 / 256) = 4.
    let pts: Vec<Vector3<f64>> = (0..1000)
        .map(|i| Vector3::new((i % 4) as f64 * 0.25 - 0.375, (i / 4) as f64 * 0.004 - 0.5, 0.0))
        .collect();
    let mut rng = Rng::new(3);
    let px: Vec<Vector2<f64>> = pts
        .iter()
        .map(|p| {
            cam.project(&truth.transform_point(p), 0).unwrap()
                + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * 0.5
        })
        .collect();
    let e = solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &Options::default()).unwrap();
    let mut off = Options::default();
    off.subset_points = 0;
    let reference = solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &off).unwrap();
    assert!(
        e.pose.rotation.angle_to(&truth.rotation) < 0.01,
        "{}",
        e.pose.rotation.angle_to(&truth.rotation)
    );
    assert!(mahalanobis(&e.pose, &reference.pose, &reference.covariance.unwrap()) <= 0.3);
}

/// With a subset, a planar branch is finished over every point only when its subset optimum
/// is within `BRANCH_MARGIN` of the other's: on views from face-on (where both branches fit
/// almost equally, the planar ambiguity) to 50 degrees off, the branch `auto` returns is the
/// one it returns without the subset, and `solve_planar_pixels` orders its two poses alike.
#[test]
fn planar_branch_choice_as_without_subset() {
    let mut rng = Rng::new(22);
    let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
    let cam = Camera::pinhole(k);
    let mut off = Options::default();
    off.subset_points = 0;
    let (mut left, mut both) = (0, 0);
    for i in 0..120 {
        let tilt = if i % 2 == 0 { 0.15 } else { 0.9 };
        let r = Rotation::from_euler(
            pose_core::EulerSequence::parse("ZYX").unwrap(),
            [rng.range(-3.1, 3.1), rng.range(-tilt, tilt), rng.range(-tilt, tilt)],
        )
        .unwrap();
        let truth =
            Se3::new(r, Vector3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), rng.range(5.0, 8.0)));
        let n: usize = [600, 1500, 4000][i % 3];
        let pts: Vec<Vector3<f64>> =
            (0..n).map(|_| Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), 0.0)).collect();
        let px: Vec<Vector2<f64>> = pts
            .iter()
            .map(|p| {
                cam.project(&truth.transform_point(p), 0).unwrap()
                    + Vector2::new(rng.normal(), rng.normal()) * 2.0
            })
            .collect();
        let a = solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &Options::default()).unwrap();
        let b = solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &off).unwrap();
        // The same branch within the finish's quarter of a standard error (a wrong branch is
        // 10 % to 60 % worse in RMS). Where the cost is a long flat valley between the two
        // branches (face-on views, most often), the updated LM's stop on a small
        // relative decrease can leave either path short of the valley's minimum (scene 26:
        // 3.513352e-3 with the subset, 3.511004e-3 without, which LM run to exhaustion reaches
        // from the former; scene 12 the other way round): there the RMS agrees within 0.1 %
        // (0.07 % seen) and the poses are within 2 degrees.
        let same = mahalanobis(&a.pose, &b.pose, &b.covariance.unwrap()) <= 0.3;
        let close = (a.rms_px - b.rms_px).abs() <= 1e-3 * b.rms_px;
        assert!(same || close, "scene {i}: {} px against {} px", a.rms_px, b.rms_px);
        let [best, other] =
            pose_core::solve::solve_planar_pixels(&pts, &px, &cam, &Options::default()).unwrap();
        let [best0, other0] = pose_core::solve::solve_planar_pixels(&pts, &px, &cam, &off).unwrap();
        let same = mahalanobis(&best.pose, &best0.pose, &best0.covariance.unwrap()) <= 0.3;
        let close = (best.rms_px - best0.rms_px).abs() <= 1e-3 * best0.rms_px;
        assert!(same || close, "scene {i}");
        assert!(best.rms_px <= other.rms_px && (best.rms_px - a.rms_px).abs() <= 1e-9 * a.rms_px);
        // The branch left at the subset's optimum is near its own optimum over every point: its
        // RMS over every point within 5 % of the finished one's (measured: up to 2.3 %; the
        // wrong branch's residuals are its model error, which a subset samples less well
        // than noise).
        // The branch left at the subset's optimum is near its own optimum over every point: its
        // RMS over every point within 5 % of the finished one's (measured: up to 2.3 %; the
        // wrong branch's residuals are its model error, which a subset samples less well
        // than noise). (Where the views are nearly
        // face-on the second start's iteration can slide into the first branch, with the subset
        // or without: then both poses are one.)
        let distinct = |x: &Se3<f64>, y: &Se3<f64>| x.rotation.angle_to(&y.rotation) > 1e-3;
        if distinct(&other.pose, &best.pose) && distinct(&other0.pose, &best0.pose) {
            assert!(
                (other.rms_px - other0.rms_px).abs() <= 0.05 * other0.rms_px,
                "scene {i}: {} vs {}",
                other.rms_px,
                other0.rms_px
            );
        }
        if other.covariance.is_none() {
            left += 1;
        } else {
            both += 1;
        }
    }
    // Both kinds of view occurred.
    assert!(left >= 10 && both >= 5, "left at the subset {left}, finished {both}");
}

/// A start too far for the subset's Gauss-Newton (up to 60 degrees and half the distance off)
/// still reaches the optimum of every point: the subset phase runs again with
/// Levenberg-Marquardt, and the finish falls back to every point when it cannot converge.
#[test]
fn far_start_with_subset_reaches_the_optimum() {
    let mut rng = Rng::new(23);
    for deg in [10.0f64, 30.0, 60.0] {
        for _ in 0..4 {
            let s = scene(&mut rng, 3000, 1.0, false);
            let problem = Problem::pnp(&s.points, &s.normalized);
            let lm = pose_core::refine::refine(&problem, &s.pose, &Options::method("lm").unwrap()).unwrap();
            let axis = Vector3::new(rng.normal::<f64>(), rng.normal(), rng.normal()).normalize();
            let off = Rotation::from_rotation_vector(&(axis * deg.to_radians())).unwrap();
            let start = Se3::new(off * s.pose.rotation, s.pose.translation * 1.5);
            let fast = pose_core::refine::refine(&problem, &start, &Options::default()).unwrap();
            let d = mahalanobis(&fast.pose, &lm.pose, &lm.covariance.unwrap());
            assert!(d <= 0.3, "{deg} degrees off: {d:.3} standard errors from the optimum");
        }
    }
}

/// `T1` checks the depth of the points it is fitted from only; the refinement's passes over
/// every point check the rest: a point outside the subset that is behind the camera
/// is still reported, by its index, from the first full pass.
#[test]
fn behind_camera_outside_the_subset_is_reported() {
    let mut rng = Rng::new(23);
    let s = scene(&mut rng, 2000, 0.5, false);
    // Stride 8 (2000 points, 256 in the subset): point 1001 is not in it, nor among T1's 128.
    let idx = 1001;
    let mut pts = s.points.clone();
    // On the camera's optical axis, 1 m behind it, in world coordinates.
    pts[idx] = s.pose.inverse().transform_point(&Vector3::new(0.0, 0.0, -1.0));
    let problem = Problem::pnp(&pts, &s.normalized);
    match solve_pnp(&problem, &Options::default()) {
        Err(Error::BehindCamera { index }) => assert_eq!(index, idx),
        r => panic!("expected BehindCamera at {idx}, got {r:?}"),
    }
    // Without the subset the pass at T1 finds it, with the same index.
    let mut off = Options::default();
    off.subset_points = 0;
    match solve_pnp(&problem, &off) {
        Err(Error::BehindCamera { index }) => assert_eq!(index, idx),
        r => panic!("expected BehindCamera at {idx}, got {r:?}"),
    }
}

/// The pixel path checks finiteness once (the planarity test for the points, the
/// normalisation for the pixels) and the solver not again: a non-finite value anywhere, in or
/// out of the subset, in f64 and f32, is still `NonFinite`, and a pixel so large that `K^-1`
/// overflows is too.
#[test]
fn non_finite_anywhere_is_reported_from_pixels() {
    fn check<T: Real>() {
        let mut rng = Rng::new(29);
        for planar in [false, true] {
            let s = scene(&mut rng, 2000, 0.5, planar);
            let cam = Camera::pinhole(
                Intrinsics::new(T::lit(800.0), T::lit(800.0), T::lit(320.0), T::lit(240.0)).unwrap(),
            );
            let (pts, px) = (cast3::<T>(&s.points), cast2::<T>(&s.pixels));
            for idx in [0, 1001, 1999] {
                for bad in [T::zero() / T::zero(), T::one() / T::zero()] {
                    let mut p = pts.clone();
                    p[idx].y = bad;
                    let r = solve_pnp_pixels(&p, &px, &cam, Method::Auto, &Options::default());
                    assert!(matches!(r, Err(Error::NonFinite { .. })), "point {idx}: {r:?}");
                    let mut q = px.clone();
                    q[idx].x = bad;
                    let r = solve_pnp_pixels(&pts, &q, &cam, Method::Auto, &Options::default());
                    assert!(matches!(r, Err(Error::NonFinite { .. })), "pixel {idx}: {r:?}");
                }
            }
            // Finite, but (u - cx) overflows: K^-1 of it is not finite.
            let tiny =
                Camera::pinhole(Intrinsics::new(T::lit(1e-30), T::lit(1e-30), T::zero(), T::zero()).unwrap());
            let mut q = px.clone();
            q[1001].x = T::max_value().unwrap();
            let r = solve_pnp_pixels(&pts, &q, &tiny, Method::Auto, &Options::default());
            assert!(matches!(r, Err(Error::NonFinite { .. })), "overflowing pixel: {r:?}");
        }
    }
    check::<f64>();
    check::<f32>();
}
