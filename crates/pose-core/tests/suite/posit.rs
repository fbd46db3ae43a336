//! POSIT, coplanar POSIT and SoftPOSIT (points and lines), in f64 and f32 (SoftPOSIT's
//! success rates in f64, the annealing being identical in f32 and four times slower to test).
//!
//! Tolerances: converged POSIT satisfies the full perspective model, so noise-free recovery is
//! to 1e-9 (f64) and 1e-4 (f32) like the other solvers; with noise, bounds a few times the
//! measured medians.

use crate::common;
use common::*;

use nalgebra::{Vector2, Vector3};
use pose_core::posit::{posit, posit_coplanar, PositOptions};
use pose_core::rng::Rng;
use pose_core::softposit::{correspondence, softposit, softposit_lines, workspace_len, SoftPositOptions};
use pose_core::{Error, Real, Rotation, Se3};

fn start_near(rng: &mut Rng, truth: &Se3<f64>, max_deg: f64) -> Se3<f64> {
    let axis = unit_axis(rng.uniform(), rng.uniform());
    Se3::new(
        Rotation::from_axis_angle(&axis, rng.range(0.0, max_deg.to_radians())).unwrap() * truth.rotation,
        truth.translation * rng.range(0.9, 1.1),
    )
}

macro_rules! suite {
    ($m:ident, $t:ty, $tol:expr) => {
        mod $m {
            use super::*;
            type T = $t;
            const TOL: f64 = $tol;

            #[test]
            fn posit_recovers_the_pose_and_reports_convergence() {
                let mut rng = Rng::new(41);
                // Four points: a well-shaped tetrahedron (four random points in a box are often
                // nearly coplanar, where POSIT is ill-conditioned).
                let tet = [
                    Vector3::new(0.0, 0.0, 0.0),
                    Vector3::new(1.0, 0.0, 0.0),
                    Vector3::new(0.0, 1.0, 0.0),
                    Vector3::new(0.0, 0.0, 1.0),
                ];
                let truth = Se3::new(
                    Rotation::from_rotation_vector(&Vector3::new(0.3, 0.2, -0.4)).unwrap(),
                    Vector3::new(0.1, 0.2, 7.0),
                );
                let tm: Vec<Vector2<f64>> = tet
                    .iter()
                    .map(|p| {
                        let c = truth * p;
                        Vector2::new(c.x / c.z, c.y / c.z)
                    })
                    .collect();
                let r = posit(&cast3::<T>(&tet), &cast2::<T>(&tm), &PositOptions::default()).unwrap();
                let (er, et) = errors(&r.pose, &truth);
                assert!(r.converged && er < TOL && et < TOL, "tetrahedron: {er:e} {et:e}");
                let mut failed = 0;
                for n in [5usize, 10, 100] {
                    for _ in 0..20 {
                        let s = scene(&mut rng, n, 0.0, false);
                        match posit(
                            &cast3::<T>(&s.points),
                            &cast2::<T>(&s.normalized),
                            &PositOptions::default(),
                        ) {
                            Ok(r) if r.converged => {
                                let (er, et) = errors(&r.pose, &s.pose);
                                assert!(
                                    er < TOL && et < TOL,
                                    "N = {n}: {er:e} {et:e} after {}",
                                    r.iterations
                                );
                            }
                            // A few random sets of 5 are nearly coplanar, where POSIT's iteration
                            // does not settle (or diverges): reported, never a silent wrong pose.
                            Ok(_) | Err(Error::Degenerate { .. }) => failed += 1,
                            Err(e) => panic!("{e}"),
                        }
                    }
                }
                println!(
                    "{}: POSIT, 60 noise-free scenes (N = 5, 10, 100): {failed} reported not converged",
                    T::NAME
                );
                assert!(failed <= 3);
                // 1 px noise: bounded errors.
                let mut errs = vec![];
                for _ in 0..50 {
                    let s = scene(&mut rng, 50, 1.0, false);
                    let r =
                        posit(&cast3::<T>(&s.points), &cast2::<T>(&s.normalized), &PositOptions::default())
                            .unwrap();
                    errs.push(errors(&r.pose, &s.pose).0.to_degrees());
                }
                println!("{}: POSIT, N = 50, 1 px: median rotation error {:.3} deg", T::NAME, median(&errs));
                assert!(median(&errs) < 1.0);
                // An iteration limit that cannot be met is reported.
                let s = scene(&mut rng, 20, 0.0, false);
                let mut o = PositOptions::default();
                o.max_iterations = 2;
                let r = posit(&cast3::<T>(&s.points), &cast2::<T>(&s.normalized), &o).unwrap();
                assert!(!r.converged && r.iterations == 2);
            }

            #[test]
            fn coplanar_posit_returns_both_poses() {
                let mut rng = Rng::new(42);
                let mut slow = 0;
                for n in [4usize, 9, 50] {
                    for _ in 0..20 {
                        let s = scene(&mut rng, n, 0.0, true);
                        let r = posit_coplanar(
                            &cast3::<T>(&s.points),
                            &cast2::<T>(&s.normalized),
                            &PositOptions::default(),
                        )
                        .unwrap();
                        assert!(r.solutions[0].rms <= r.solutions[1].rms);
                        if !r.solutions[0].converged {
                            // Reported, not hidden: near its ambiguity a planar pose converges slowly.
                            slow += 1;
                            continue;
                        }
                        let (er, et) = errors(&r.solutions[0].pose, &s.pose);
                        assert!(er < TOL * 10.0 && et < TOL * 10.0, "N = {n}: {er:e} {et:e}");
                    }
                }
                println!(
                    "{}: coplanar POSIT, 60 noise-free scenes: {slow} not converged in 200 iterations",
                    T::NAME
                );
                assert!(slow <= 3);
                // An ambiguous view (a small target far away, seen nearly head-on, with noise):
                // both poses rebuild the image to within the noise, and the flag says so.
                let truth = Se3::new(
                    Rotation::from_rotation_vector(&Vector3::new(0.15, -0.1, 0.3)).unwrap(),
                    Vector3::new(0.0, 0.0, 20.0),
                );
                let pts: Vec<Vector3<f64>> =
                    (0..16).map(|i| Vector3::new((i % 4) as f64 * 0.3, (i / 4) as f64 * 0.3, 0.0)).collect();
                let m: Vec<Vector2<f64>> = pts
                    .iter()
                    .map(|p| {
                        let c = truth * p;
                        Vector2::new(c.x / c.z, c.y / c.z)
                            + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * 0.5 / 800.0
                    })
                    .collect();
                let r = posit_coplanar(&cast3::<T>(&pts), &cast2::<T>(&m), &PositOptions::default()).unwrap();
                let px = |x: T| x.to_f64() * 800.0;
                println!(
                    "{}: ambiguous planar view: RMS {:.3} px and {:.3} px, ambiguous = {}",
                    T::NAME,
                    px(r.solutions[0].rms),
                    px(r.solutions[1].rms),
                    r.ambiguous
                );
                assert!(r.ambiguous && px(r.solutions[1].rms) < 1.5);
            }

            #[test]
            fn degenerate_input_is_an_error() {
                let mut rng = Rng::new(43);
                let s = scene(&mut rng, 10, 0.0, false);
                let (pts, m) = (cast3::<T>(&s.points), cast2::<T>(&s.normalized));
                let o = PositOptions::default();
                assert!(matches!(posit(&pts[..3], &m[..3], &o), Err(Error::TooFewPoints { .. })));
                assert!(matches!(posit_coplanar(&pts[..3], &m[..3], &o), Err(Error::TooFewPoints { .. })));
                // Coplanar points, and points all at one depth (a plane facing the camera), to
                // the non-coplanar POSIT.
                let p = scene(&mut rng, 10, 0.0, true);
                assert!(matches!(
                    posit(&cast3::<T>(&p.points), &cast2::<T>(&p.normalized), &o),
                    Err(Error::Degenerate { .. })
                ));
                let flat: Vec<Vector3<T>> = (0..10)
                    .map(|i| {
                        Vector3::new(T::lit(i as f64 * 0.1), T::lit((i * i % 7) as f64 * 0.1), T::lit(5.0))
                    })
                    .collect();
                let fm: Vec<Vector2<T>> = flat.iter().map(|p| Vector2::new(p.x / p.z, p.y / p.z)).collect();
                assert!(matches!(posit(&flat, &fm, &o), Err(Error::Degenerate { .. })));
                // Non-coplanar points to coplanar POSIT, collinear points to both.
                assert!(matches!(posit_coplanar(&pts, &m, &o), Err(Error::Degenerate { .. })));
                let line: Vec<Vector3<T>> = (0..6)
                    .map(|i| Vector3::new(T::lit(i as f64), T::lit(2.0 * i as f64), T::lit(0.0)))
                    .collect();
                assert!(posit(&line, &m[..6], &o).is_err() && posit_coplanar(&line, &m[..6], &o).is_err());
                let mut bad = m.clone();
                bad[2].x = T::lit(f64::NAN);
                assert!(matches!(posit(&pts, &bad, &o), Err(Error::NonFinite { .. })));
                // SoftPOSIT: too few points, no start, a short workspace, bad options.
                let so = SoftPositOptions::<T>::default();
                let mut ws = vec![T::lit(0.0); workspace_len(10, 10)];
                let start = cast_pose::<T>(&s.pose);
                assert!(softposit(&pts[..3], &m, &[start], &so, &mut ws).is_err());
                assert!(softposit(&pts, &m, &[], &so, &mut ws).is_err());
                assert!(softposit(&pts, &m, &[start], &so, &mut ws[..10]).is_err());
                let mut bo = so;
                bo.beta_update = T::lit(0.9);
                assert!(softposit(&pts, &m, &[start], &bo, &mut ws).is_err());
            }
        }
    };
}

suite!(f64_suite, f64, 1e-9);
suite!(f32_suite, f32, 1e-4);

#[test]
fn softposit_points_with_occlusion_and_clutter() {
    // 100 random scenes: 50 model points, 10 of them occluded, 10 clutter points, 1 px noise,
    // one start within 30 degrees (and 10 % in distance) of the truth.
    let mut rng = Rng::new(44);
    let opt = SoftPositOptions::<f64>::default();
    let (mut ok, mut right) = (0, 0);
    let total = 100;
    for _ in 0..total {
        let truth = Se3::new(
            rng.rotation::<f64>(),
            Vector3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), rng.range(4.0, 8.0)),
        );
        let model: Vec<Vector3<f64>> = (0..50)
            .map(|_| Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)))
            .collect();
        let mut image: Vec<(Vector2<f64>, Option<usize>)> = (10..50)
            .map(|i| {
                let c = truth * model[i];
                (
                    Vector2::new(c.x / c.z, c.y / c.z)
                        + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) / 800.0,
                    Some(i),
                )
            })
            .collect();
        let (lo, hi) =
            image.iter().fold((Vector2::repeat(f64::MAX), Vector2::repeat(f64::MIN)), |(a, b), (p, _)| {
                (a.inf(p), b.sup(p))
            });
        for _ in 0..10 {
            image.push((Vector2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y)), None));
        }
        for i in (1..image.len()).rev() {
            let j = rng.below(i + 1);
            image.swap(i, j);
        }
        let pts: Vec<Vector2<f64>> = image.iter().map(|(p, _)| *p).collect();
        let start = start_near(&mut rng, &truth, 30.0);
        let mut ws = vec![0.0; workspace_len(50, 50)];
        if let Ok(r) = softposit(&model, &pts, &[start], &opt, &mut ws) {
            if r.pose.rotation.angle_to(&truth.rotation).to_degrees() < 2.0 {
                ok += 1;
                // Correspondences: how many of the 40 visible points got their model point.
                let good = (0..50)
                    .filter(|&j| image[j].1.is_some() && correspondence(&ws, 50, 50, j, 0.5) == image[j].1)
                    .count();
                if good >= 36 {
                    right += 1;
                }
            }
        }
    }
    println!("SoftPOSIT points: {ok}/{total} poses within 2 degrees, {right} with at least 90 % of the visible matches");
    assert!(ok >= 90 && right >= 90);
}

/// Segments of a model seen by `truth`, with 20 % occluded and 20 % clutter, shuffled;
/// the start within 30 degrees.
fn line_scene(
    rng: &mut Rng,
    model: &[(Vector3<f64>, Vector3<f64>)],
    truth: &Se3<f64>,
) -> Vec<(Vector2<f64>, Vector2<f64>)> {
    let proj = |p: &Vector3<f64>| {
        let q = truth.transform_point(p);
        Vector2::new(q.x / q.z, q.y / q.z)
    };
    let noise = |rng: &mut Rng| Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) / 800.0;
    let hidden = model.len() / 5;
    let mut image: Vec<(Vector2<f64>, Vector2<f64>)> =
        model[hidden..].iter().map(|(a, b)| (proj(a) + noise(rng), proj(b) + noise(rng))).collect();
    let (lo, hi) =
        image.iter().fold((Vector2::repeat(f64::MAX), Vector2::repeat(f64::MIN)), |(l, h), (a, b)| {
            (l.inf(a).inf(b), h.sup(a).sup(b))
        });
    for _ in 0..model.len() / 5 {
        let a = Vector2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y));
        let d = Vector2::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)) * 0.05;
        image.push((a, a + d));
    }
    for i in (1..image.len()).rev() {
        let j = rng.below(i + 1);
        image.swap(i, j);
    }
    image
}

#[test]
fn softposit_lines_on_a_box_and_on_random_lines() {
    let mut rng = Rng::new(45);
    let opt = SoftPositOptions::<f64>::default();
    // A box 1.6 x 1.0 x 0.6 (its 12 edges) and a random set of 25 segments.
    let c = |i: usize| {
        Vector3::new(
            ((i & 1) as f64 - 0.5) * 1.6,
            ((i >> 1) & 1) as f64 - 0.5,
            (((i >> 2) & 1) as f64 - 0.5) * 0.6,
        )
    };
    let boxl: Vec<(Vector3<f64>, Vector3<f64>)> = (0..8)
        .flat_map(|a| (0..3).map(move |b| (a, a ^ (1 << b))))
        .filter(|(a, b)| a < b)
        .map(|(a, b)| (c(a), c(b)))
        .collect();
    let mut results = vec![];
    for (name, make) in [("box", 0), ("random lines", 1)] {
        let (mut ok, total) = (0, 50);
        for _ in 0..total {
            let model: Vec<(Vector3<f64>, Vector3<f64>)> = if make == 0 {
                boxl.clone()
            } else {
                (0..25)
                    .map(|_| {
                        let a =
                            Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
                        (a, a + unit_axis(rng.uniform(), rng.uniform()) * rng.range(0.3, 0.8))
                    })
                    .collect()
            };
            let truth = Se3::new(
                rng.rotation::<f64>(),
                Vector3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), rng.range(5.0, 8.0)),
            );
            let image = line_scene(&mut rng, &model, &truth);
            let starts: Vec<Se3<f64>> = (0..4).map(|_| start_near(&mut rng, &truth, 30.0)).collect();
            let mut ws = vec![0.0; workspace_len(model.len(), image.len())];
            if let Ok(r) = softposit_lines(&model, &image, &starts, &opt, &mut ws) {
                if r.pose.rotation.angle_to(&truth.rotation).to_degrees() < 2.0 {
                    ok += 1;
                }
            }
        }
        println!("SoftPOSIT lines, {name}: {ok}/{total} poses within 2 degrees (4 starts within 30 degrees)");
        results.push(ok);
    }
    // Measured 44/50 on the box (its symmetries leave some starts between equivalent edges)
    // and 49/50 on random lines.
    assert!(results[0] >= 40 && results[1] >= 45, "{results:?}");
    {}
}
