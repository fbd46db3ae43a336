//! The patent's solver: every variant converges on noise-free data (f64 and f32), the
//! analytic Jacobians equal central differences through each update, the fixed-Jacobian
//! variants' accuracy against the updated-Jacobian optimum with 1 px noise (and the polish
//! mode that reaches it), robust losses, weights, the covariance, 3D-3D, tracking, and every
//! degenerate case.
//!
//! Tolerances: noise-free convergence to 1e-9 in f64 and 1e-4 in f32 (the numbers; the
//! measured errors are about 1e-14 and 1e-6). Jacobians: central differences with
//! `h = eps^(1/3)` are accurate to `O(eps^(2/3))`: `16 eps^(2/3)` relative to the entries.

use crate::common;
use common::*;

use nalgebra::{Vector2, Vector3};
use pose_core::refine::model::*;
use pose_core::refine::{
    refine_in, register_in, solve_pnp_in, track_in, workspace_len, Algorithm, Derivatives, JacobianStrategy,
    Loss, Options, Polish, PoseParametrization, Problem, Termination, Update,
};
use pose_core::rng::Rng;
use pose_core::{Error, Real, Se3};

fn all_variants<T: Real>() -> Vec<Options<T>> {
    let mut v = vec![];
    for algorithm in [Algorithm::GaussNewton, Algorithm::LevenbergMarquardt] {
        for jacobian in [
            JacobianStrategy::Updated,
            JacobianStrategy::Fixed,
            JacobianStrategy::FixedPseudoInverse,
            JacobianStrategy::FixedEigen,
        ] {
            for parametrization in
                [PoseParametrization::Se3, PoseParametrization::EulerR3, PoseParametrization::Quaternion]
            {
                for update in [Update::Compositional, Update::Additive] {
                    for derivatives in [Derivatives::Analytic, Derivatives::CentralDifferences] {
                        let mut o = Options::default();
                        o.algorithm = algorithm;
                        o.jacobian = jacobian;
                        o.parametrization = parametrization;
                        o.update = update;
                        o.derivatives = derivatives;
                        o.max_iterations = 100;
                        // The patent's iterations themselves, unpolished.
                        o.polish = Polish::Never;
                        v.push(o);
                    }
                }
            }
        }
    }
    v
}

fn name<T: Real>(o: &Options<T>) -> String {
    format!("{:?}/{:?}/{:?}/{:?}/{:?}", o.algorithm, o.jacobian, o.parametrization, o.update, o.derivatives)
}

/// Checks `dQ/dd` of a model against central differences of `pose(apply(s, d)) p`.
fn check_model<T: Real, const D: usize, U: UpdateModel<T, D>>(rng: &mut Rng) {
    let tol = T::lit(16.0) * T::EPS.powf(T::lit(2.0 / 3.0));
    for _ in 0..50 {
        let r = |rng: &mut Rng, a: f64, b: f64| T::lit(rng.range(a, b));
        let pose = Se3::new(
            rng.rotation::<T>(),
            Vector3::new(r(rng, -1.0, 1.0), r(rng, -1.0, 1.0), r(rng, 3.0, 6.0)),
        );
        let s = U::init(&pose);
        let p = Vector3::new(r(rng, -1.0, 1.0), r(rng, -1.0, 1.0), r(rng, -1.0, 1.0));
        let q = U::pose(&s).transform_point(&p);
        let j = U::point_jacobian(&s, &p, &q);
        let h = T::EPS.powf(T::lit(1.0 / 3.0));
        for k in 0..D {
            let mut d = [T::zero(); D];
            d[k] = h;
            let qp = U::pose(&U::apply(&s, &d)).transform_point(&p);
            d[k] = -h;
            let qm = U::pose(&U::apply(&s, &d)).transform_point(&p);
            let num = (qp - qm) / (h + h);
            for r in 0..3 {
                let scale = T::one() + j[r][k].abs();
                assert!(
                    (num[r] - j[r][k]).abs() <= tol * scale * T::lit(8.0),
                    "{} d{k} row {r}: {} vs {}",
                    core::any::type_name::<U>(),
                    num[r],
                    j[r][k]
                );
            }
        }
    }
}

macro_rules! suite {
    ($m:ident, $t:ty, $tol:expr) => {
        mod $m {
            use super::*;
            use num_traits::{One, Zero};
            type T = $t;
            const TOL: f64 = $tol;

            #[test]
            fn analytic_jacobians_equal_central_differences_through_each_update() {
                let mut rng = Rng::new(21);
                check_model::<T, 6, Se3Compositional>(&mut rng);
                check_model::<T, 6, Se3Additive>(&mut rng);
                check_model::<T, 6, EulerCompositional>(&mut rng);
                check_model::<T, 6, EulerAdditive>(&mut rng);
                check_model::<T, 7, QuaternionCompositional>(&mut rng);
                check_model::<T, 7, QuaternionAdditive>(&mut rng);
            }

            /// Regression: LM damped with `lambda I` swamped the translation block of a scene in
            /// kilometres (or micrometres) and stopped at 2.4 px instead of 1.3 px; with
            /// Marquardt's scaling every variant finds the same pose at any unit.
            #[test]
            fn lm_in_kilometres() {
                let mut rng = Rng::new(31);
                let s = scene(&mut rng, 20, 1.0, false);
                // f32 spans 1e-3..1e3 before the coordinates themselves lose digits.
                let scales: &[f64] = if T::EPS > 1e-10 { &[1e-3, 1e3] } else { &[1e-9, 1e-6, 1e6, 1e9] };
                for o in all_variants::<T>() {
                    // Each variant against itself in metres (the fixed-Jacobian ones stop off
                    // the optimum by their bias, the same at every scale).
                    let reference = {
                        let pts = cast3::<T>(&s.points);
                        let m = cast2::<T>(&s.normalized);
                        let pr = Problem::pnp(&pts, &m);
                        let sol = solve_pnp_in(&pr, &o, &mut vec![T::zero(); workspace_len(&pr, &o)]).unwrap();
                        let r = pose_core::Rotation::from_matrix_unchecked(sol.pose.rotation.matrix().map(|x| x.to_f64()));
                        Se3::new(r, sol.pose.translation.map(|x| x.to_f64()))
                    };
                    for &k in scales {
                        let pts: Vec<Vector3<T>> = s.points.iter().map(|p| (p * k).map(T::lit)).collect();
                        let m = cast2::<T>(&s.normalized);
                        let problem = Problem::pnp(&pts, &m);
                        let mut ws = vec![T::zero(); workspace_len(&problem, &o)];
                        let sol = solve_pnp_in(&problem, &o, &mut ws).unwrap_or_else(|e| panic!("{} at x{k:e}: {e:?}", name(&o)));
                        let r = pose_core::Rotation::from_matrix_unchecked(sol.pose.rotation.matrix().map(|x| x.to_f64()));
                        let t = sol.pose.translation.map(|x| x.to_f64()) / k;
                        // The same minimum: far below the noise's own 0.1 degree error.
                        let tol = 1e3 * TOL;
                        assert!(r.angle_to(&reference.rotation) < tol, "{} at x{k:e}: {:e} rad after {} ({:?})", name(&o), r.angle_to(&reference.rotation), sol.iterations, sol.termination);
                        let et = (t - reference.translation).norm() / reference.translation.norm();
                        assert!(et < tol, "{} at x{k:e}: {et:e} after {} ({:?})", name(&o), sol.iterations, sol.termination);
                    }
                }
            }

            #[test]
            fn every_variant_converges_on_noise_free_data_2d3d_and_3d3d() {
                let mut rng = Rng::new(22);
                let scenes: Vec<Scene> = [6usize, 10, 50].iter().map(|&n| scene(&mut rng, n, 0.0, false)).collect();
                for o in all_variants::<T>() {
                    for s in &scenes {
                        let pts = cast3::<T>(&s.points);
                        let m = cast2::<T>(&s.normalized);
                        let problem = Problem::pnp(&pts, &m);
                        let mut ws = vec![T::zero(); workspace_len(&problem, &o)];
                        // From T1 (the patent's start) ...
                        let sol = solve_pnp_in(&problem, &o, &mut ws).unwrap();
                        let (er, et) = errors(&sol.pose, &s.pose);
                        assert!(er < TOL && et < TOL, "{} T1: {er:e} {et:e}", name(&o));
                        // ... and from 5 degrees and 5 % away, where it has to work.
                        let start = cast_pose::<T>(&perturb(&mut rng, &s.pose, 5f64.to_radians(), 0.05));
                        let sol = refine_in(&problem, &start, &o, &mut ws).unwrap();
                        let (er, et) = errors(&sol.pose, &s.pose);
                        assert!(er < TOL && et < TOL, "{} N = {}: {er:e} {et:e} after {} ({:?})", name(&o), s.points.len(), sol.iterations, sol.termination);
                        // 3D-3D with the same variant.
                        let cam: Vec<Vector3<T>> = s.points.iter().map(|p| s.pose.transform_point(p).map(T::lit)).collect();
                        let reg = Problem::registration(&pts, &cam);
                        let mut ws3 = vec![T::zero(); workspace_len(&reg, &o)];
                        let sol = refine_in(&reg, &start, &o, &mut ws3).unwrap();
                        let (er, et) = errors(&sol.pose, &s.pose);
                        assert!(er < TOL && et < TOL, "{} 3D-3D: {er:e} {et:e}", name(&o));
                        let sol = register_in(&reg, &o, &mut ws3).unwrap();
                        let (er, et) = errors(&sol.pose, &s.pose);
                        assert!(er < TOL && et < TOL, "{} 3D-3D from Kabsch: {er:e} {et:e}", name(&o));
                    }
                }
            }

            #[test]
            fn fixed_jacobian_against_the_updated_optimum_with_one_pixel_noise() {
                // The updated-Jacobian LM optimum is the least-squares pose; a fixed Jacobian
                // converges to where J(T1)^T e = 0 instead, slightly off it, and only from a T1
                // good enough for J(T1) to point downhill.
                let mut rng = Rng::new(23);
                let lm = Options::<T>::method("lm").unwrap();
                let scenes: Vec<(usize, Scene)> = [6usize, 10, 100, 1000]
                    .iter()
                    .flat_map(|&n| (0..20).map(move |_| n))
                    .map(|n| (n, scene(&mut rng, n, 1.0, false)))
                    .collect();
                for name in ["gn-fixed", "gn-fixed-pinv", "lm-fixed", "lm-fixed-eigen"] {
                    for n in [6usize, 10, 100, 1000] {
                        let (mut worst, mut worst_polished, mut failed, mut rescued) = (0.0f64, 0.0f64, 0, 0);
                        for (_, s) in scenes.iter().filter(|(k, _)| *k == n) {
                            let pts = cast3::<T>(&s.points);
                            let m = cast2::<T>(&s.normalized);
                            let problem = Problem::pnp(&pts, &m);
                            let best = solve_pnp_in(&problem, &lm, &mut []).unwrap();
                            let mut o = Options::<T>::method(name).unwrap();
                            let mut ws = vec![T::zero(); workspace_len(&problem, &o)];
                            let fixed = solve_pnp_in(&problem, &o, &mut ws).unwrap();
                            let ratio = (fixed.rms / best.rms).to_f64();
                            assert!(ratio >= 1.0 - 1e3 * T::EPS.to_f64(), "{name}: below the optimum? {ratio}");
                            o.polish = Polish::Always;
                            let polished = solve_pnp_in(&problem, &o, &mut ws).unwrap();
                            let rp = (polished.rms / best.rms).to_f64();
                            if ratio > 1.01 {
                                // T1 too far for the fixed Jacobian: reported, not hidden. The
                                // polish may or may not find the same minimum as LM from T1.
                                failed += 1;
                                if rp < 1.01 {
                                    rescued += 1;
                                }
                                continue;
                            }
                            worst = worst.max(ratio);
                            worst_polished = worst_polished.max(rp);
                        }
                        println!("{} {name} N = {n}: {failed}/20 stopped more than 1 % above the LM optimum \
                                  (the polish took {rescued} of them to it); the others' worst RMS ratio \
                                  {worst:.9}, polished {worst_polished:.12}", T::NAME);
                        // Measured: 13-15/20 at N = 6 and 1-3/20 at N = 10, where the linear T1 is
                        // poor; none from N = 100 on. Where the fixed iteration converged, it
                        // stopped within 1 % of the optimum (0.008 % at N = 100), and polishing
                        // (a Gauss-Newton step on the updated Jacobian, damped only if it fails)
                        // reaches it: measured within 2e-11 in f64 and 6e-6 in f32, bounded by
                        // the stopping rule's resolution sqrt(eps).
                        if n >= 100 {
                            assert_eq!(failed, 0, "{name} N = {n}");
                        }
                        assert!(worst < 1.01, "{name}: {worst}");
                        assert!(worst_polished <= 1.0 + T::EPS.to_f64().sqrt(), "{name}: polished {worst_polished}");
                    }
                }
            }

            #[test]
            fn convergence_basin_pins_the_study() {
                // BENCHMARKS.md's basin table in small: 20 scenes of 100 points, 1 px noise.
                let mut rng = Rng::new(28);
                let lm = Options::<T>::method("lm").unwrap();
                let scenes: Vec<Scene> = (0..20).map(|_| scene(&mut rng, 100, 1.0, false)).collect();
                for (name, angle, want_basin, want_exact) in
                    [("lm", 30.0, 20, 20), ("gn-fixed", 10.0, 20, 0), ("lm-fixed", 20.0, 20, 0), ("auto", 20.0, 20, 20)]
                {
                    let o = Options::<T>::method(name).unwrap();
                    let (mut basin, mut exact) = (0, 0);
                    for s in &scenes {
                        let pts = cast3::<T>(&s.points);
                        let m = cast2::<T>(&s.normalized);
                        let problem = Problem::pnp(&pts, &m);
                        let opt = refine_in(&problem, &cast_pose::<T>(&s.pose), &lm, &mut []).unwrap();
                        let start = cast_pose::<T>(&Se3::new(
                            pose_core::Rotation::from_axis_angle(&unit_axis(rng.uniform(), rng.uniform()), f64::to_radians(angle)).unwrap()
                                * s.pose.rotation,
                            s.pose.translation,
                        ));
                        let mut ws = vec![T::zero(); workspace_len(&problem, &o)];
                        let sol = refine_in(&problem, &start, &o, &mut ws).unwrap();
                        let e = sol.pose.rotation.angle_to(&opt.pose.rotation).to_f64().to_degrees();
                        basin += (e < 1.0) as usize;
                        exact += (e < 0.01) as usize;
                    }
                    println!("{} {name} from {angle} degrees: basin {basin}/20, optimum {exact}/20", T::NAME);
                    assert!(basin >= want_basin, "{name}: basin {basin}");
                    assert!(exact >= want_exact, "{name}: optimum {exact}");
                }
            }

            #[test]
            fn robust_losses_resist_outliers_and_weights_apply() {
                let mut rng = Rng::new(24);
                let mut plain = vec![];
                let mut huber = vec![];
                let mut cauchy = vec![];
                for _ in 0..20 {
                    let s = scene(&mut rng, 100, 1.0, false);
                    let pts = cast3::<T>(&s.points);
                    let mut m = cast2::<T>(&s.normalized);
                    // 10 % gross outliers (about 40 px).
                    for i in (0..100).step_by(10) {
                        m[i] += Vector2::new(T::lit(0.05), T::lit(-0.04));
                    }
                    let start = cast_pose::<T>(&perturb(&mut rng, &s.pose, 2f64.to_radians(), 0.02));
                    let problem = Problem::pnp(&pts, &m);
                    for (loss, out) in [(Loss::Squared, &mut plain), (Loss::Huber(T::lit(2.0 / 800.0)), &mut huber), (Loss::Cauchy(T::lit(2.0 / 800.0)), &mut cauchy)] {
                        let mut o = Options::<T>::method("lm").unwrap();
                        o.loss = loss;
                        let sol = refine_in(&problem, &start, &o, &mut []).unwrap();
                        out.push(errors(&sol.pose, &s.pose).0.to_degrees());
                    }
                    // Zero weights on the outliers remove them exactly like a clean solve.
                    let w: Vec<T> = (0..100).map(|i| if i % 10 == 0 { T::zero() } else { T::one() }).collect();
                    let o = Options::<T>::method("lm").unwrap();
                    let sol = refine_in(&problem.with_weights(&w), &start, &o, &mut []).unwrap();
                    let keep: Vec<usize> = (0..100).filter(|i| i % 10 != 0).collect();
                    let p2: Vec<_> = keep.iter().map(|&i| pts[i]).collect();
                    let m2: Vec<_> = keep.iter().map(|&i| m[i]).collect();
                    let clean = refine_in(&Problem::pnp(&p2, &m2), &start, &o, &mut []).unwrap();
                    assert!(sol.pose.rotation.angle_to(&clean.pose.rotation).to_f64() < 1e3 * T::EPS.to_f64().sqrt());
                }
                let (mp, mh, mc) = (median(&plain), median(&huber), median(&cauchy));
                println!("{}: 10 % outliers, median rotation error: squared {mp:.3} deg, Huber {mh:.3}, Cauchy {mc:.3}", T::NAME);
                assert!(mh < 0.5 * mp && mc < 0.5 * mp);
                // The robust losses are refused where the patent precomputes J^T J.
                let mut o = Options::<T>::method("gn-fixed-pinv").unwrap();
                o.loss = Loss::Huber(T::one());
                let s = scene(&mut rng, 10, 0.0, false);
                let (pts, m) = (cast3::<T>(&s.points), cast2::<T>(&s.normalized));
                let mut ws = vec![T::zero(); 200];
                assert!(matches!(solve_pnp_in(&Problem::pnp(&pts, &m), &o, &mut ws), Err(Error::InvalidArgument { .. })));
            }

            #[test]
            fn covariance_predicts_the_spread_of_the_estimate() {
                // One scene, 200 noise draws: the predicted standard deviation of the rotation
                // (from sigma^2 (J^T J)^-1) against the spread of the estimates.
                let mut rng = Rng::new(25);
                let base = scene(&mut rng, 50, 0.0, false);
                let pts = cast3::<T>(&base.points);
                let o = Options::<T>::method("lm").unwrap();
                let mut predicted = 0.0;
                let mut samples = vec![];
                for _ in 0..200 {
                    let m: Vec<Vector2<T>> = base.normalized.iter().map(|p| (p + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) / 800.0).map(T::lit)).collect();
                    let sol = solve_pnp_in(&Problem::pnp(&pts, &m), &o, &mut []).unwrap();
                    let c = sol.covariance.unwrap();
                    predicted += (c[(3, 3)] + c[(4, 4)] + c[(5, 5)]).to_f64();
                    let r = pose_core::Rotation::from_matrix_unchecked(sol.pose.rotation.matrix().map(|x| x.to_f64()));
                    samples.push((r * base.pose.rotation.inverse()).log());
                }
                let predicted = (predicted / 200.0).sqrt();
                let empirical = (samples.iter().map(|w| w.norm_squared()).sum::<f64>() / 200.0).sqrt();
                println!("{}: rotation std predicted {predicted:.3e}, empirical {empirical:.3e}", T::NAME);
                assert!(predicted / empirical > 0.8 && predicted / empirical < 1.25, "{predicted} {empirical}");
            }

            #[test]
            fn tracking_follows_a_moving_camera_and_recovers_when_lost() {
                let mut rng = Rng::new(26);
                let base = scene(&mut rng, 30, 0.0, false);
                let pts = cast3::<T>(&base.points);
                let truths: Vec<Se3<f64>> = (0..20)
                    .map(|k| {
                        let d = Se3::exp(&nalgebra::Vector6::new(0.01 * k as f64, 0.0, 0.02 * k as f64, 0.0, 0.01 * k as f64, 0.005 * k as f64)).unwrap();
                        d * base.pose
                    })
                    .collect();
                let mut frames: Vec<Vec<Vector2<T>>> = truths
                    .iter()
                    .map(|t| base.points.iter().map(|p| { let c = t.transform_point(p); Vector2::new(T::lit(c.x / c.z), T::lit(c.y / c.z)) }).collect())
                    .collect();
                frames[10][3].x = T::lit(f64::NAN); // a broken frame: lost, then re-initialised
                let o = Options::<T>::default();
                let mut ws = vec![T::zero(); 30 * 2 * 6];
                let mut results = vec![];
                track_in(frames.iter().map(|m| Problem::pnp(&pts, m)), None, &o, &mut ws, |k, r| results.push((k, r)));
                assert_eq!(results.len(), 20);
                for (k, r) in &results {
                    if *k == 10 {
                        assert!(matches!(r, Err(Error::NonFinite { .. })));
                    } else {
                        let (er, et) = errors(&r.as_ref().unwrap().pose, &truths[*k]);
                        assert!(er < TOL && et < TOL, "frame {k}: {er:e}");
                    }
                }
            }

            #[test]
            fn degenerate_input_is_an_error() {
                let mut rng = Rng::new(27);
                let s = scene(&mut rng, 20, 0.0, false);
                let pts = cast3::<T>(&s.points);
                let m = cast2::<T>(&s.normalized);
                let start = cast_pose::<T>(&s.pose);
                let o = Options::<T>::default();
                let mut ws = vec![T::zero(); 1000];
                // Fewer than 3 points (6 for T1).
                assert!(matches!(refine_in(&Problem::pnp(&pts[..2], &m[..2]), &start, &o, &mut ws), Err(Error::TooFewPoints { needed: 3, .. })));
                assert!(matches!(solve_pnp_in(&Problem::pnp(&pts[..5], &m[..5]), &o, &mut ws), Err(Error::TooFewPoints { needed: 6, .. })));
                assert!(matches!(refine_in(&Problem::pnp(&pts, &m[..19]), &start, &o, &mut ws), Err(Error::LengthMismatch { .. })));
                // Non-finite input and a non-finite start.
                let mut bad = m.clone();
                bad[4].y = T::lit(f64::INFINITY);
                assert!(matches!(refine_in(&Problem::pnp(&pts, &bad), &start, &o, &mut ws), Err(Error::NonFinite { .. })));
                let mut nstart = start;
                nstart.translation.x = T::lit(f64::NAN);
                assert!(matches!(refine_in(&Problem::pnp(&pts, &m), &nstart, &o, &mut ws), Err(Error::NonFinite { .. })));
                // Points behind the camera at the start.
                let mut behind = start;
                behind.translation.z = -behind.translation.z;
                assert!(matches!(refine_in(&Problem::pnp(&pts, &m), &behind, &o, &mut ws), Err(Error::BehindCamera { .. })));
                // All points on a line: the rotation about it is free, J^T J singular.
                let line: Vec<Vector3<T>> = (0..10).map(|i| Vector3::new(T::lit(0.1 * i as f64), T::lit(0.05 * i as f64), T::zero())).collect();
                let lm: Vec<Vector2<T>> = line.iter().map(|p| { let c = start.transform_point(p); Vector2::new(c.x / c.z, c.y / c.z) }).collect();
                for name in ["gn", "lm", "gn-fixed", "gn-fixed-pinv", "lm-fixed", "lm-fixed-eigen"] {
                    let o = Options::<T>::method(name).unwrap();
                    let r = refine_in(&Problem::pnp(&line, &lm), &start, &o, &mut ws);
                    assert!(matches!(r, Err(Error::Singular { .. })), "{name}: {r:?}");
                }
                // Too small a workspace, bad weights, bad options.
                assert!(matches!(refine_in(&Problem::pnp(&pts, &m), &start, &o, &mut ws[..10]), Err(Error::InvalidArgument { .. })));
                let w = vec![-T::one(); 20];
                assert!(refine_in(&Problem::pnp(&pts, &m).with_weights(&w), &start, &o, &mut ws).is_err());
                // Regression: all-zero weights passed the check (every weight finite and >= 0)
                // and left nothing to fit; they are refused as the means and Wahba's problem
                // refuse them.
                let w = vec![T::zero(); 20];
                let r = refine_in(&Problem::pnp(&pts, &m).with_weights(&w), &start, &o, &mut ws);
                assert!(matches!(r, Err(Error::InvalidArgument { what: "weights", .. })), "{r:?}");
                let mut bo = o;
                bo.step_tolerance = T::lit(f64::NAN);
                assert!(refine_in(&Problem::pnp(&pts, &m), &start, &bo, &mut ws).is_err());
                assert!(Options::<T>::method("newton").is_err());
                // An exact start stops at once, reporting a zero cost.
                let sol = refine_in(&Problem::pnp(&pts, &m), &start, &o, &mut ws).unwrap();
                assert!(matches!(sol.termination, Termination::ZeroCost | Termination::SmallStep | Termination::SmallCostDecrease), "{:?}", sol.termination);
            }
        }
    };
}

suite!(f64_suite, f64, 1e-9);
suite!(f32_suite, f32, 1e-4);

/// Regression: a fixed-Jacobian step from `T1` that raised the cost by a hair was taken for the
/// fixed point's oscillation ("converged", so no polish), and the f32 solve returned `T1` at 20
/// times the optimum's cost (translation 36 times worse) on this scene of the numerical-limits
/// table (50 object sizes away, 1 px noise, seed 71); whether it happened turned on an ulp of the
/// normalized pixels. Now the rule also asks that the step promised little (`d . g`), and the
/// polish takes over: the solve reaches LM's optimum from it, in f32 and f64.
#[cfg(feature = "alloc")]
#[test]
fn first_step_overshoot_is_not_convergence() {
    use pose_core::camera::{Camera, Intrinsics};
    use pose_core::solve::normalize_pixels;
    use pose_core::Rotation;
    fn check<T: Real>() {
        let (ratio, noise, seed) = (50.0, 1.0, 71u64);
        let mut rng = Rng::new(seed * 7919 + 1);
        let f = 400.0 * ratio;
        let k64 = Intrinsics::new(f, f, 320.0, 240.0).unwrap();
        let rv = Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
        let truth = Se3::new(Rotation::from_rotation_vector(&rv).unwrap(), Vector3::new(0.0, 0.0, ratio));
        let points: Vec<Vector3<f64>> = (0..50)
            .map(|_| Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)))
            .collect();
        let pixels: Vec<Vector2<f64>> = points
            .iter()
            .map(|p| {
                let c = truth * p;
                k64.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z))
                    + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * noise
            })
            .collect();
        let cam =
            Camera::pinhole(Intrinsics::new(T::lit(f), T::lit(f), T::lit(320.0), T::lit(240.0)).unwrap());
        let p: Vec<Vector3<T>> = points.iter().map(|v| v.map(T::lit)).collect();
        let q: Vec<Vector2<T>> = pixels.iter().map(|v| v.map(T::lit)).collect();
        let m = normalize_pixels(&cam, &q).unwrap();
        let problem = Problem::pnp(&p, &m);
        let s = pose_core::refine::solve_pnp(&problem, &Options::default()).unwrap();
        let lm = pose_core::refine::refine(&problem, &s.pose, &Options::method("lm").unwrap()).unwrap();
        // At the optimum for every statistical purpose: LM from the answer lowers the cost by
        // less than a sixteenth of sigma^2 (a quarter of a standard error; sigma^2 = cost /
        // (2N - 6)). Before the fix f32's excess was 19 times the cost itself.
        let sigma2 = lm.cost / T::lit(94.0);
        assert!(s.cost - lm.cost <= sigma2 / T::lit(16.0), "{}: {} vs {}", T::NAME, s.cost, lm.cost);
    }
    check::<f32>();
    check::<f64>();
}
