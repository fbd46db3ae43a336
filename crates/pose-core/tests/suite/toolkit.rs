//! The rotation toolkit: uniform random rotations, means, interpolation, the
//! Jacobians of `posekit::lie`, and Wahba's problem. f32 and f64 from one macro.
//!
//! Tolerances:
//! - Kolmogorov-Smirnov: for n = 20000 draws the statistic exceeds 1.95 / sqrt(n) = 0.0138 with
//!   probability 0.001 under the null (the asymptotic critical value at alpha = 0.001); the seed
//!   is fixed, so the test is deterministic, and the same test rejects the "uniform axis,
//!   uniform angle" sampler (statistic 0.32), so it can fail.
//! - scipy's means and Wahba solutions are eigen/SVD problems: an input rounding of `eps`
//!   moves the answer by `eps` times the problem's condition `lambda_1 / (lambda_1 - lambda_2)`
//!   (computed here in f64 by nalgebra's own eigen-solver, an independent code path); `64 eps
//!   kappa` covers the rounding of both solvers.
//! - central differences with step `h = eps^(1/3)`: truncation `O(h^2)` and rounding
//!   `O(eps / h)`, both `eps^(2/3)`: `16 eps^(2/3)` times the size of the function's value
//!   (translations and points of size up to 3 scale it).

#[path = "scipy_toolkit_cases.rs"]
mod cases;
use crate::common;
use common::*;

use nalgebra::{Matrix3, Matrix3x6, Matrix4, Matrix6, Vector3, Vector6};
use pose_core::lie::{self, Side};
use pose_core::refine::model::{Se3Compositional, UpdateModel};
use pose_core::register::align_vectors;
use pose_core::rng::Rng;
use pose_core::rotation::interp::{catmull_rom, Keyframes};
use pose_core::rotation::mean::{chordal_mean, geodesic_mean};
use pose_core::{Error, Real, Rotation, Se3, UnitQuaternion};

fn quat<T: Real>(q: &[f64; 4]) -> Rotation<T> {
    UnitQuaternion::normalize(T::lit(q[3]), T::lit(q[0]), T::lit(q[1]), T::lit(q[2])).unwrap().into()
}

/// Kolmogorov-Smirnov statistic of a sample against a continuous CDF.
fn ks(mut xs: Vec<f64>, cdf: impl Fn(f64) -> f64) -> f64 {
    xs.sort_by(f64::total_cmp);
    let n = xs.len() as f64;
    xs.iter().enumerate().fold(0.0, |d, (i, x)| {
        let f = cdf(*x);
        d.max((f - i as f64 / n).abs()).max(((i + 1) as f64 / n - f).abs())
    })
}

/// The rotation angle's CDF for uniform rotations (Haar measure): `(theta - sin theta) / pi`.
fn haar_angle_cdf(th: f64) -> f64 {
    (th - th.sin()) / std::f64::consts::PI
}

/// `lambda_1 / (lambda_1 - lambda_2)` of `sum w q q^T`, by nalgebra (f64).
fn mean_condition(rs: &[Rotation<f64>], w: Option<&[f64]>) -> f64 {
    let mut k = Matrix4::zeros();
    for (i, r) in rs.iter().enumerate() {
        let q = nalgebra::Vector4::from(r.to_quaternion().wxyz());
        k += q * q.transpose() * w.map_or(1.0, |w| w[i]);
    }
    let mut e: Vec<f64> = k.symmetric_eigenvalues().iter().copied().collect();
    e.sort_by(|a, b| b.total_cmp(a));
    e[0] / (e[0] - e[1])
}

/// Condition of Wahba's problem: `s_1 / (s_2 + s_3)` of the cross-covariance, the inverse of
/// the smallest gap that sets the SVD's sensitivity (Markley 1988).
fn wahba_condition(a: &[Vector3<f64>], b: &[Vector3<f64>], w: Option<&[f64]>) -> f64 {
    let mut h = Matrix3::zeros();
    for i in 0..a.len() {
        h += a[i] * b[i].transpose() * w.map_or(1.0, |w| w[i]);
    }
    let mut s: Vec<f64> = h.singular_values().iter().copied().collect();
    s.sort_by(|x, y| y.total_cmp(x));
    s[0] / (s[1] + s[2])
}

macro_rules! suite {
    ($m:ident, $t:ty) => {
        mod $m {
            use super::*;
            type T = $t;
            #[allow(unused_imports)]
            use nalgebra::RealField;
            use num_traits::{One, Zero};

            fn eps() -> f64 {
                <T as Real>::EPS.to_f64()
            }
            fn fd_h() -> T {
                T::EPS.powf(T::lit(1.0 / 3.0))
            }
            fn fd_tol(size: f64) -> f64 {
                16.0 * eps().powf(2.0 / 3.0) * (1.0 + size)
            }
            fn v3(rng: &mut Rng, s: f64) -> Vector3<T> {
                Vector3::new(rng.range(-s, s), rng.range(-s, s), rng.range(-s, s)).map(T::lit)
            }
            fn unit(i: usize) -> Vector3<T> {
                let mut e = Vector3::zeros();
                e[i] = T::one();
                e
            }
            fn unit6(i: usize) -> Vector6<T> {
                let mut e = Vector6::zeros();
                e[i] = T::one();
                e
            }
            /// Rotation vectors for the Jacobian checks: below this type's Taylor threshold, at
            /// ordinary angles, and near pi (3.0 rad, away from log's jump at pi).
            fn rotvecs(rng: &mut Rng) -> Vec<Vector3<T>> {
                let thr = <T as Real>::taylor_threshold().to_f64();
                let mut v = vec![
                    Vector3::zeros(),
                    Vector3::new(0.3, -0.2, 0.1).map(T::lit).normalize() * T::lit(thr * 0.5),
                ];
                for s in [0.5, 1.0, 1.7] {
                    v.push(v3(rng, s));
                }
                v.push(Vector3::new(1.0, 2.0, -2.0).map(T::lit) * T::lit(1.0));
                v
            }
            fn max_abs<const R: usize, const C: usize>(
                a: &nalgebra::SMatrix<T, R, C>,
                b: &nalgebra::SMatrix<T, R, C>,
            ) -> f64 {
                (a - b).amax().to_f64()
            }

            // --- uniform random rotations -----------------------------------------------------

            #[test]
            fn shoemake_rotations_have_the_haar_angle_distribution() {
                let n = 20000;
                let mut rng = Rng::new(13);
                let angles: Vec<f64> = (0..n).map(|_| rng.rotation::<T>().angle().to_f64()).collect();
                let d = ks(angles, haar_angle_cdf);
                let crit = 1.95 / (n as f64).sqrt();
                eprintln!(
                    "{}: KS statistic of Shoemake's angles {d:.4} (critical value {crit:.4})",
                    <T as Real>::NAME
                );
                assert!(d < crit, "KS statistic {d} >= {crit}");
                // The mean matrix of uniform rotations is zero; each entry has variance 1/3,
                // so 4 standard errors of the mean are 4 / sqrt(3 n).
                let mut rng = Rng::new(14);
                let mut m = Matrix3::<f64>::zeros();
                for _ in 0..n {
                    m += rng.rotation::<T>().matrix().map(|x| x.to_f64());
                }
                assert!((m / n as f64).amax() < 4.0 / (3.0 * n as f64).sqrt());
            }

            #[test]
            fn uniform_axis_and_uniform_angle_fails_the_same_ks_test() {
                // The sampler the issue warns against: the test must reject it.
                let n = 20000;
                let mut rng = Rng::new(13);
                let angles: Vec<f64> = (0..n)
                    .map(|_| {
                        let axis = loop {
                            let v = v3(&mut rng, 1.0);
                            if v.norm() > T::lit(0.1) && v.norm() <= T::one() {
                                break v;
                            }
                        };
                        let th: T = rng.range(T::zero(), T::pi());
                        Rotation::from_axis_angle(&axis, th).unwrap().angle().to_f64()
                    })
                    .collect();
                let d = ks(angles, haar_angle_cdf);
                eprintln!("{}: KS statistic of uniform axis + uniform angle {d:.3}", <T as Real>::NAME);
                assert!(d > 0.1);
            }

            #[test]
            fn random_rotations_are_rotations_and_reproducible() {
                let (mut a, mut b) = (Rng::new(3), Rng::new(3));
                for _ in 0..1000 {
                    let (r, s) = (a.rotation::<T>(), b.rotation::<T>());
                    assert_eq!(r, s);
                    let m = r.matrix();
                    assert!((m.transpose() * m - Matrix3::identity()).amax().to_f64() <= 8.0 * eps());
                    assert!((m.determinant().to_f64() - 1.0).abs() <= 8.0 * eps());
                }
            }

            // --- means ------------------------------------------------------------------------

            #[test]
            fn chordal_mean_matches_scipy() {
                for (k, c) in cases::MEANS.iter().enumerate() {
                    let rs: Vec<Rotation<T>> = c.quats_xyzw.iter().map(quat).collect();
                    let w: Option<Vec<T>> = c.weights.map(|w| w.iter().map(|x| T::lit(*x)).collect());
                    let m = chordal_mean(&rs, w.as_deref()).unwrap();
                    let rs64: Vec<Rotation<f64>> = c.quats_xyzw.iter().map(quat).collect();
                    let kappa = mean_condition(&rs64, c.weights);
                    let err = rot_err(&m, &quat::<T>(&c.mean_xyzw)).to_f64();
                    eprintln!(
                        "{} mean case {k}: {:.2} eps from scipy (kappa {kappa:.2})",
                        <T as Real>::NAME,
                        err / eps()
                    );
                    assert!(err <= 64.0 * eps() * kappa, "case {k}: {err} rad, kappa {kappa}");
                }
            }

            #[test]
            fn geodesic_mean_is_a_stationary_point_and_beats_the_chordal_mean() {
                // Cases with a spread of up to 1.5 rad (n = 50): the Karcher mean is unique there.
                for (k, c) in cases::MEANS.iter().enumerate().filter(|(_, c)| c.quats_xyzw.len() != 7) {
                    let rs: Vec<Rotation<T>> = c.quats_xyzw.iter().map(quat).collect();
                    let w: Vec<T> = c
                        .weights
                        .map_or(vec![T::one(); rs.len()], |w| w.iter().map(|x| T::lit(*x)).collect());
                    let g = geodesic_mean(&rs, Some(&w)).unwrap();
                    let cost = |m: &Rotation<T>| -> f64 {
                        rs.iter()
                            .zip(&w)
                            .map(|(r, w)| w.to_f64() * (m.inverse() * *r).angle().to_f64().powi(2))
                            .sum()
                    };
                    // First-order optimality: sum w log(M^T R_i) = 0, to rounding of the sum.
                    let mut grad = Vector3::<f64>::zeros();
                    let total: f64 = w.iter().map(|x| x.to_f64()).sum();
                    for (r, wi) in rs.iter().zip(&w) {
                        grad += (g.inverse() * *r).log().map(|x| x.to_f64()) * wi.to_f64();
                    }
                    // Each log is accurate to a few eps of its angle (<= pi): 64 eps for the weighted average.
                    assert!(
                        grad.norm() / total <= 64.0 * eps(),
                        "case {k}: gradient {}",
                        grad.norm() / total
                    );
                    let chord = chordal_mean(&rs, Some(&w)).unwrap();
                    assert!(cost(&g) <= cost(&chord) * (1.0 + 16.0 * eps()), "case {k}");
                }
            }

            #[test]
            fn geodesic_mean_about_one_axis_is_the_weighted_mean_angle() {
                let angles = [-0.4, 0.1, 0.9, 1.3];
                let w = [2.0, 1.0, 0.5, 3.0].map(T::lit);
                let axis = Vector3::new(1.0, -2.0, 2.0).map(T::lit) / T::lit(3.0);
                let rs: Vec<Rotation<T>> =
                    angles.iter().map(|a| Rotation::from_axis_angle(&axis, T::lit(*a)).unwrap()).collect();
                let truth = angles.iter().zip(&w).map(|(a, w)| a * w.to_f64()).sum::<f64>() / 6.5;
                let g = geodesic_mean(&rs, Some(&w)).unwrap();
                assert!((g.log() - axis * T::lit(truth)).amax().to_f64() <= 16.0 * eps());
                // The chordal mean is not the mean angle for spread data: it is pulled (0.6 rad
                // of spread gives a difference of about 1e-3 rad), so the two are distinct.
                let c = chordal_mean(&rs, Some(&w)).unwrap();
                assert!(rot_err(&c, &g).to_f64() > 1e-4);
            }

            #[test]
            fn means_of_one_rotation_and_of_identical_rotations_are_that_rotation() {
                let r = Rotation::from_rotation_vector(&Vector3::new(0.3, -2.0, 1.0).map(T::lit)).unwrap();
                for m in [chordal_mean(&[r], None), geodesic_mean(&[r, r, r], None)] {
                    assert!(rot_err(&m.unwrap(), &r).to_f64() <= 16.0 * eps());
                }
            }

            #[test]
            fn means_refuse_bad_input() {
                let r = Rotation::<T>::identity();
                let half =
                    Rotation::from_rotation_vector(&Vector3::new(T::pi(), T::zero(), T::zero())).unwrap();
                assert!(matches!(chordal_mean::<T>(&[], None), Err(Error::InvalidArgument { .. })));
                assert!(matches!(
                    geodesic_mean(&[r, r], Some(&[T::zero(), T::zero()])),
                    Err(Error::InvalidArgument { .. })
                ));
                assert!(matches!(
                    chordal_mean(&[r, r], Some(&[T::one(), -T::one()])),
                    Err(Error::InvalidArgument { .. })
                ));
                assert!(matches!(
                    chordal_mean(&[r, r], Some(&[T::one(), T::lit(f64::NAN)])),
                    Err(Error::InvalidArgument { .. })
                ));
                assert!(matches!(
                    chordal_mean(&[r, r], Some(&[T::one()])),
                    Err(Error::LengthMismatch { .. })
                ));
                // Two rotations 180 degrees apart with equal weights: every rotation on the
                // geodesic between them is as good.
                assert!(matches!(chordal_mean(&[r, half], None), Err(Error::Degenerate { .. })));
                assert!(matches!(geodesic_mean(&[r, half], None), Err(Error::Degenerate { .. })));
                // Unequal weights make it unique again.
                let m = chordal_mean(&[r, half], Some(&[T::one(), T::lit(2.0)])).unwrap();
                assert!(rot_err(&m, &half).to_f64() <= 16.0 * eps());
                let nan = Rotation::from_matrix_unchecked(Matrix3::from_element(T::lit(f64::NAN)));
                assert!(matches!(chordal_mean(&[r, nan], None), Err(Error::NonFinite { .. })));
            }

            // --- interpolation ----------------------------------------------------------------

            #[test]
            fn slerp_matches_scipy() {
                for (k, c) in cases::SLERPS.iter().enumerate() {
                    let (a, b) = (quat::<T>(&c.a_xyzw), quat::<T>(&c.b_xyzw));
                    let s = a.slerp(&b, T::lit(c.t)).unwrap();
                    let err = rot_err(&s, &quat::<T>(&c.quat_xyzw)).to_f64();
                    // A log, a scaling and an exp of inputs rounded to this type.
                    assert!(err <= 64.0 * eps(), "case {k}: {err}");
                    // The quaternion slerp is the same path.
                    let q = a.to_quaternion().slerp(&b.to_quaternion(), T::lit(c.t)).unwrap();
                    assert!(rot_err(&Rotation::from(q), &s).to_f64() <= 64.0 * eps());
                }
            }

            #[test]
            fn slerp_takes_the_short_way_and_nlerp_stays_on_its_path() {
                let mut rng = Rng::new(7);
                for _ in 0..50 {
                    let (a, b) = (rng.rotation::<T>(), rng.rotation::<T>());
                    let total = a.angle_to(&b).to_f64();
                    assert!(total <= std::f64::consts::PI + 8.0 * eps());
                    for t in [0.0, 0.2, 0.5, 0.9, 1.0] {
                        let s = a.slerp(&b, T::lit(t)).unwrap();
                        assert!(
                            (a.angle_to(&s).to_f64() - t * total).abs() <= 64.0 * eps(),
                            "constant speed"
                        );
                        let n = a.nlerp(&b, T::lit(t)).unwrap();
                        // On the geodesic: the two legs add up to the whole.
                        let legs = a.angle_to(&n).to_f64() + n.angle_to(&b).to_f64();
                        assert!(
                            (legs - total).abs() <= 64.0 * eps().sqrt(),
                            "nlerp off the path by {}",
                            legs - total
                        );
                        // Behind or ahead of slerp by at most 0.143 rad (180 degrees apart, module docs).
                        assert!(rot_err(&n, &s).to_f64() <= 0.143);
                    }
                    let half = (a.nlerp(&b, T::lit(0.5)).unwrap(), a.slerp(&b, T::lit(0.5)).unwrap());
                    assert!(rot_err(&half.0, &half.1).to_f64() <= 64.0 * eps());
                    assert!(matches!(a.slerp(&b, T::lit(f64::NAN)), Err(Error::NonFinite { .. })));
                    assert!(matches!(a.nlerp(&b, T::lit(f64::INFINITY)), Err(Error::NonFinite { .. })));
                }
            }

            #[test]
            fn se3_interpolation_is_the_screw_motion() {
                let mut rng = Rng::new(8);
                for _ in 0..30 {
                    let a = Se3::new(rng.rotation::<T>(), v3(&mut rng, 3.0));
                    let b = Se3::new(rng.rotation::<T>(), v3(&mut rng, 3.0));
                    let tol = 256.0 * eps() * 10.0;
                    let close = |x: &Se3<T>, y: &Se3<T>| (x.to_matrix() - y.to_matrix()).amax().to_f64();
                    assert!(close(&a.interpolate(&b, T::zero()).unwrap(), &a) <= tol);
                    assert!(close(&a.interpolate(&b, T::one()).unwrap(), &b) <= tol);
                    // One half step taken twice is the whole step: a^-1 m a^-1 m = a^-1 b.
                    let m = a.interpolate(&b, T::lit(0.5)).unwrap();
                    let h = a.inverse() * m;
                    assert!(close(&(h * h), &(a.inverse() * b)) <= tol);
                }
                // Without rotation it is linear in the translation.
                let a = Se3::new(Rotation::identity(), Vector3::new(1.0, 2.0, 3.0).map(T::lit));
                let b = Se3::new(Rotation::identity(), Vector3::new(-1.0, 0.0, 7.0).map(T::lit));
                let m = a.interpolate(&b, T::lit(0.25)).unwrap();
                assert!(
                    (m.translation - Vector3::new(0.5, 1.5, 4.0).map(T::lit)).amax().to_f64() <= 16.0 * eps()
                );
            }

            #[test]
            fn catmull_rom_spline_passes_through_keys_and_is_c1() {
                let mut rng = Rng::new(9);
                let mut keys = vec![rng.rotation::<T>()];
                for _ in 0..5 {
                    let last = *keys.last().unwrap();
                    keys.push(last * Rotation::from_rotation_vector(&v3(&mut rng, 0.8)).unwrap());
                }
                for (i, k) in keys.iter().enumerate() {
                    let r = catmull_rom(&keys, T::from_count(i)).unwrap();
                    assert!(rot_err(&r, k).to_f64() <= 64.0 * eps(), "key {i}");
                }
                // C1: the angular velocity just before and just after an inner key agree to O(h).
                let h = 1e-3;
                for i in 1..keys.len() - 1 {
                    let s = i as f64;
                    let at = |x: f64| catmull_rom(&keys, T::lit(x)).unwrap();
                    let before = lie::so3_difference(&at(s - h), &at(s), Side::Left).map(|x| x.to_f64()) / h;
                    let after = lie::so3_difference(&at(s), &at(s + h), Side::Left).map(|x| x.to_f64()) / h;
                    // The difference of the two one-sided slopes is the second derivative times h
                    // (a few rad per unit^2 here), plus rounding eps / h.
                    assert!(
                        (before - after).norm() <= 20.0 * h + 100.0 * eps() / h,
                        "knot {i}: {}",
                        (before - after).norm()
                    );
                }
                // Clamped outside [0, n - 1].
                assert_eq!(catmull_rom(&keys, T::lit(-3.0)).unwrap(), catmull_rom(&keys, T::zero()).unwrap());
            }

            #[test]
            fn catmull_rom_reproduces_a_constant_rate_rotation() {
                let axis = Vector3::new(2.0, 3.0, 6.0).map(T::lit) / T::lit(7.0);
                let keys: Vec<Rotation<T>> = (0..5)
                    .map(|i| Rotation::from_axis_angle(&axis, T::lit(0.4 * i as f64)).unwrap())
                    .collect();
                for s in [0.0, 0.3, 1.5, 2.25, 3.9, 4.0] {
                    let r = catmull_rom(&keys, T::lit(s)).unwrap();
                    let truth = Rotation::from_axis_angle(&axis, T::lit(0.4 * s)).unwrap();
                    assert!(rot_err(&r, &truth).to_f64() <= 64.0 * eps(), "s = {s}");
                }
            }

            #[test]
            fn keyframes_slerp_between_neighbours() {
                let mut rng = Rng::new(17);
                let keys: Vec<Rotation<T>> = (0..5).map(|_| rng.rotation()).collect();
                let times = [0.0, 0.5, 2.0, 2.1, 4.0].map(T::lit);
                let k = Keyframes::new(&times, &keys).unwrap();
                for (t, key) in times.iter().zip(&keys) {
                    assert!(rot_err(&k.slerp(*t).unwrap(), key).to_f64() <= 64.0 * eps());
                }
                // Inside a segment it is that segment's slerp at the local parameter.
                let want = keys[2].slerp(&keys[3], T::lit(0.25)).unwrap();
                assert!(rot_err(&k.slerp(T::lit(2.025)).unwrap(), &want).to_f64() <= 1e3 * eps());
                assert!(matches!(k.slerp(T::lit(4.5)), Err(Error::InvalidArgument { .. })));
                assert!(matches!(k.slerp(T::lit(f64::NAN)), Err(Error::InvalidArgument { .. })));
                assert!(matches!(Keyframes::new(&times[..4], &keys), Err(Error::LengthMismatch { .. })));
                assert!(matches!(
                    Keyframes::new(&times[..1], &keys[..1]),
                    Err(Error::InvalidArgument { .. })
                ));
                let back = [0.0, 2.0, 1.0, 3.0, 4.0].map(T::lit);
                assert!(matches!(Keyframes::new(&back, &keys), Err(Error::InvalidArgument { .. })));
                let nan = [0.0, 1.0, f64::NAN, 3.0, 4.0].map(T::lit);
                assert!(matches!(Keyframes::new(&nan, &keys), Err(Error::InvalidArgument { .. })));
            }

            #[test]
            fn catmull_rom_refuses_bad_input() {
                assert!(matches!(catmull_rom::<T>(&[], T::zero()), Err(Error::InvalidArgument { .. })));
                let k = [Rotation::<T>::identity(); 3];
                assert!(matches!(catmull_rom(&k, T::lit(f64::NAN)), Err(Error::NonFinite { .. })));
                assert_eq!(catmull_rom(&k[..1], T::lit(0.7)).unwrap(), k[0]);
            }

            // --- Jacobians against central differences through the solver's update ------------

            #[test]
            fn the_solvers_update_is_the_left_perturbation() {
                let mut rng = Rng::new(10);
                let pose = Se3::new(rng.rotation::<T>(), v3(&mut rng, 3.0));
                let d = [0.1, -0.2, 0.3, 0.02, 0.05, -0.04].map(T::lit);
                let s = <Se3Compositional as UpdateModel<T, 6>>::apply(&pose, &d);
                assert_eq!(s, lie::se3_perturb(&pose, &Vector6::from_row_slice(&d), Side::Left).unwrap());
            }

            /// Central differences through `perturb`, the step and the reading-off both on `side`.
            fn fd_so3<F: Fn(&Rotation<T>) -> Rotation<T>>(x: &Rotation<T>, side: Side, f: F) -> Matrix3<T> {
                let (h, fx) = (fd_h(), f(x));
                let mut j = Matrix3::zeros();
                for i in 0..3 {
                    let p = f(&lie::so3_perturb(x, &(unit(i) * h), side).unwrap());
                    let m = f(&lie::so3_perturb(x, &(unit(i) * -h), side).unwrap());
                    let col = (lie::so3_difference(&fx, &p, side) - lie::so3_difference(&fx, &m, side))
                        / (h * T::lit(2.0));
                    j.set_column(i, &col);
                }
                j
            }
            fn fd_se3<F: Fn(&Se3<T>) -> Se3<T>>(x: &Se3<T>, side: Side, f: F) -> Matrix6<T> {
                let (h, fx) = (fd_h(), f(x));
                let mut j = Matrix6::zeros();
                for i in 0..6 {
                    let p = f(&lie::se3_perturb(x, &(unit6(i) * h), side).unwrap());
                    let m = f(&lie::se3_perturb(x, &(unit6(i) * -h), side).unwrap());
                    let dp = lie::se3_difference(&fx, &p, side).unwrap();
                    let dm = lie::se3_difference(&fx, &m, side).unwrap();
                    j.set_column(i, &((dp - dm) / (h * T::lit(2.0))));
                }
                j
            }

            #[test]
            fn so3_jacobians_match_central_differences() {
                let mut rng = Rng::new(11);
                for side in [Side::Left, Side::Right] {
                    for w in rotvecs(&mut rng) {
                        let r = Rotation::from_rotation_vector(&w).unwrap();
                        let h = fd_h();
                        // exp: exp(w + d) = perturb(exp(w), J d).
                        let mut fd = Matrix3::zeros();
                        for i in 0..3 {
                            let p = Rotation::from_rotation_vector(&(w + unit(i) * h)).unwrap();
                            let m = Rotation::from_rotation_vector(&(w - unit(i) * h)).unwrap();
                            fd.set_column(
                                i,
                                &((lie::so3_difference(&r, &p, side) - lie::so3_difference(&r, &m, side))
                                    / (h * T::lit(2.0))),
                            );
                        }
                        assert!(
                            max_abs(&lie::so3_exp_jacobian(&w, side).unwrap(), &fd) <= fd_tol(1.0),
                            "exp {side:?} {w:?}"
                        );
                        // log: log(perturb(R, d)) = log R + J d.
                        let mut fd = Matrix3::zeros();
                        for i in 0..3 {
                            let p = lie::so3_perturb(&r, &(unit(i) * h), side).unwrap().log();
                            let m = lie::so3_perturb(&r, &(unit(i) * -h), side).unwrap().log();
                            fd.set_column(i, &((p - m) / (h * T::lit(2.0))));
                        }
                        let jlog = lie::so3_log_jacobian(&r, side).unwrap();
                        assert!(max_abs(&jlog, &fd) <= fd_tol(jlog.amax().to_f64()), "log {side:?} {w:?}");
                        // action on a point, wrt the rotation and wrt the point.
                        let pt = v3(&mut rng, 3.0);
                        let (jr, jp) = lie::so3_act_jacobians(&r, &pt, side).unwrap();
                        let (mut fr, mut fp) = (Matrix3::zeros(), Matrix3::zeros());
                        for i in 0..3 {
                            let a = lie::so3_perturb(&r, &(unit(i) * h), side).unwrap() * pt;
                            let b = lie::so3_perturb(&r, &(unit(i) * -h), side).unwrap() * pt;
                            fr.set_column(i, &((a - b) / (h * T::lit(2.0))));
                            fp.set_column(
                                i,
                                &((r * (pt + unit(i) * h) - r * (pt - unit(i) * h)) / (h * T::lit(2.0))),
                            );
                        }
                        assert!(max_abs(&jr, &fr) <= fd_tol(3.0), "act {side:?}");
                        assert!(max_abs(&jp, &fp) <= fd_tol(3.0), "act point {side:?}");
                        // composition and inverse.
                        let b = Rotation::from_rotation_vector(&v3(&mut rng, 1.5)).unwrap();
                        let (ja, jb) = lie::so3_compose_jacobians(&r, &b, side);
                        assert!(
                            max_abs(&ja, &fd_so3(&r, side, |x| *x * b)) <= fd_tol(1.0),
                            "compose a {side:?}"
                        );
                        assert!(
                            max_abs(&jb, &fd_so3(&b, side, |x| r * *x)) <= fd_tol(1.0),
                            "compose b {side:?}"
                        );
                        let ji = lie::so3_inverse_jacobian(&r, side);
                        assert!(
                            max_abs(&ji, &fd_so3(&r, side, |x| x.inverse())) <= fd_tol(1.0),
                            "inverse {side:?}"
                        );
                    }
                }
            }

            #[test]
            fn se3_jacobians_match_central_differences() {
                let mut rng = Rng::new(12);
                for side in [Side::Left, Side::Right] {
                    for w in rotvecs(&mut rng) {
                        let v = v3(&mut rng, 2.0);
                        let xi = Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
                        let t = Se3::exp(&xi).unwrap();
                        let size = 3.0 + t.translation.amax().to_f64();
                        let h = fd_h();
                        let mut fd = Matrix6::zeros();
                        for i in 0..6 {
                            let p = Se3::exp(&(xi + unit6(i) * h)).unwrap();
                            let m = Se3::exp(&(xi - unit6(i) * h)).unwrap();
                            let col = (lie::se3_difference(&t, &p, side).unwrap()
                                - lie::se3_difference(&t, &m, side).unwrap())
                                / (h * T::lit(2.0));
                            fd.set_column(i, &col);
                        }
                        assert!(
                            max_abs(&lie::se3_exp_jacobian(&xi, side).unwrap(), &fd) <= fd_tol(size),
                            "exp {side:?} {xi:?}"
                        );
                        let mut fd = Matrix6::zeros();
                        for i in 0..6 {
                            let p = lie::se3_perturb(&t, &(unit6(i) * h), side).unwrap().log().unwrap();
                            let m = lie::se3_perturb(&t, &(unit6(i) * -h), side).unwrap().log().unwrap();
                            fd.set_column(i, &((p - m) / (h * T::lit(2.0))));
                        }
                        let jlog = lie::se3_log_jacobian(&t, side).unwrap();
                        assert!(
                            max_abs(&jlog, &fd) <= fd_tol(size * (1.0 + jlog.amax().to_f64())),
                            "log {side:?} {xi:?}"
                        );
                        let pt = v3(&mut rng, 3.0);
                        let (jt, jp) = lie::se3_act_jacobians(&t, &pt, side).unwrap();
                        let (mut ft, mut fp) = (Matrix3x6::zeros(), Matrix3::zeros());
                        for i in 0..6 {
                            let a = lie::se3_perturb(&t, &(unit6(i) * h), side).unwrap() * pt;
                            let b = lie::se3_perturb(&t, &(unit6(i) * -h), side).unwrap() * pt;
                            ft.set_column(i, &((a - b) / (h * T::lit(2.0))));
                        }
                        for i in 0..3 {
                            fp.set_column(
                                i,
                                &((t * (pt + unit(i) * h) - t * (pt - unit(i) * h)) / (h * T::lit(2.0))),
                            );
                        }
                        assert!(max_abs(&jt, &ft) <= fd_tol(size), "act {side:?}");
                        assert!(max_abs(&jp, &fp) <= fd_tol(size), "act point {side:?}");
                        let b = Se3::new(
                            Rotation::from_rotation_vector(&v3(&mut rng, 1.5)).unwrap(),
                            v3(&mut rng, 2.0),
                        );
                        let (ja, jb) = lie::se3_compose_jacobians(&t, &b, side).unwrap();
                        assert!(
                            max_abs(&ja, &fd_se3(&t, side, |x| *x * b)) <= fd_tol(2.0 * size),
                            "compose a {side:?}"
                        );
                        assert!(
                            max_abs(&jb, &fd_se3(&b, side, |x| t * *x)) <= fd_tol(2.0 * size),
                            "compose b {side:?}"
                        );
                        let ji = lie::se3_inverse_jacobian(&t, side).unwrap();
                        assert!(
                            max_abs(&ji, &fd_se3(&t, side, |x| x.inverse())) <= fd_tol(2.0 * size),
                            "inverse {side:?}"
                        );
                    }
                }
            }

            #[test]
            fn the_left_point_jacobian_is_the_solvers() {
                let mut rng = Rng::new(15);
                let pose = Se3::new(rng.rotation::<T>(), v3(&mut rng, 3.0));
                let p = v3(&mut rng, 2.0);
                let q = pose * p;
                let j = <Se3Compositional as UpdateModel<T, 6>>::point_jacobian(&pose, &p, &q);
                let (jt, _) = lie::se3_act_jacobians(&pose, &p, Side::Left).unwrap();
                for r in 0..3 {
                    for c in 0..6 {
                        assert!((j[r][c] - jt[(r, c)]).abs().to_f64() <= 8.0 * eps() * 3.0);
                    }
                }
            }

            #[test]
            fn jacobians_refuse_non_finite_input() {
                let nan = T::lit(f64::NAN);
                let r = Rotation::<T>::identity();
                let bad = Vector3::new(nan, T::zero(), T::zero());
                assert!(matches!(lie::so3_exp_jacobian(&bad, Side::Left), Err(Error::NonFinite { .. })));
                assert!(matches!(
                    lie::so3_act_jacobians(&r, &bad, Side::Right),
                    Err(Error::NonFinite { .. })
                ));
                assert!(matches!(lie::so3_perturb(&r, &bad, Side::Left), Err(Error::NonFinite { .. })));
                let mut xi = Vector6::zeros();
                xi[4] = T::lit(f64::INFINITY);
                assert!(matches!(lie::se3_exp_jacobian(&xi, Side::Left), Err(Error::NonFinite { .. })));
                assert!(matches!(lie::se3_left_jacobian_inverse(&xi), Err(Error::NonFinite { .. })));
                assert!(matches!(
                    lie::se3_perturb(&Se3::identity(), &xi, Side::Right),
                    Err(Error::NonFinite { .. })
                ));
                let t = Se3::new(r, bad);
                assert!(matches!(
                    lie::se3_act_jacobians(&t, &Vector3::zeros(), Side::Left),
                    Err(Error::NonFinite { .. })
                ));
                assert!(matches!(
                    lie::se3_compose_jacobians(&Se3::identity(), &t, Side::Right),
                    Err(Error::NonFinite { .. })
                ));
                assert!(matches!(lie::se3_inverse_jacobian(&t, Side::Left), Err(Error::NonFinite { .. })));
                assert!(matches!(lie::se3_log_jacobian(&t, Side::Left), Err(Error::NonFinite { .. })));
                // Regression (fuzzing): finite input whose Jacobian overflows, [v]x [w]x with
                // |v| near the type's maximum, was a matrix of NaNs; now an error.
                let big = T::lit(if <T as Real>::NAME == "f32" { 3e38 } else { 1.7e308 });
                let xi = Vector6::new(big, -big, big, T::lit(2.0), T::one(), T::lit(-3.0));
                assert!(matches!(lie::se3_exp_jacobian(&xi, Side::Left), Err(Error::NonFinite { .. })));
                // |w| itself beyond the range: Jl's limit I + [a]x^2, not NaN.
                let j = lie::so3_exp_jacobian(&Vector3::new(big, big, big), Side::Left).unwrap();
                let a = Vector3::new(T::one(), T::one(), T::one()).normalize();
                let k = pose_core::rotation::so3::hat(&a);
                assert!((j - (Matrix3::identity() + k * k)).amax().to_f64() <= 8.0 * eps());
                assert!(lie::so3_act_jacobians(&r, &Vector3::new(big, big, big), Side::Left).is_ok());
                let far = Se3::new(
                    Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, 0.7).map(T::lit)).unwrap(),
                    Vector3::new(big, big, T::zero()),
                );
                assert!(matches!(
                    lie::se3_act_jacobians(&far, &Vector3::new(big, big, T::zero()), Side::Left),
                    Err(Error::NonFinite { .. })
                ));
                // The solver's update keeps its pose on a non-finite step.
                let pose = Se3::new(r, Vector3::new(T::one(), T::zero(), T::zero()));
                let d = [nan, T::zero(), T::zero(), T::zero(), T::zero(), T::zero()];
                assert_eq!(<Se3Compositional as UpdateModel<T, 6>>::apply(&pose, &d), pose);
            }

            // --- Wahba ------------------------------------------------------------------------

            #[test]
            fn align_vectors_matches_scipy() {
                for (k, c) in cases::ALIGNS.iter().enumerate() {
                    let a: Vec<Vector3<T>> = c.a.iter().map(|v| Vector3::from(*v).map(T::lit)).collect();
                    let b: Vec<Vector3<T>> = c.b.iter().map(|v| Vector3::from(*v).map(T::lit)).collect();
                    let w: Option<Vec<T>> = c.weights.map(|w| w.iter().map(|x| T::lit(*x)).collect());
                    let (r, rssd) = align_vectors(&a, &b, w.as_deref()).unwrap();
                    let kappa = if a.len() > 1 {
                        let a64: Vec<Vector3<f64>> = c.a.iter().map(|v| Vector3::from(*v)).collect();
                        let b64: Vec<Vector3<f64>> = c.b.iter().map(|v| Vector3::from(*v)).collect();
                        wahba_condition(&a64, &b64, c.weights).max(1.0)
                    } else {
                        1.0
                    };
                    let err = rot_err(&r, &quat::<T>(&c.quat_xyzw)).to_f64();
                    eprintln!(
                        "{} align case {k}: {:.2} eps from scipy (kappa {kappa:.2})",
                        <T as Real>::NAME,
                        err / eps()
                    );
                    assert!(err <= 64.0 * eps() * kappa, "case {k}: {err} rad, kappa {kappa}");
                    let scale: f64 = c.a.iter().map(|v| Vector3::from(*v).norm()).sum::<f64>() + 1.0;
                    assert!(
                        (rssd.to_f64() - c.rssd).abs() <= 64.0 * eps() * kappa * scale,
                        "case {k}: rssd {rssd} vs {}",
                        c.rssd
                    );
                }
            }

            #[test]
            fn align_vectors_one_pair_and_opposite_directions() {
                let x = Vector3::<T>::x();
                // Opposite: a half turn about some axis perpendicular to x.
                let (r, _) = align_vectors(&[-x * T::lit(2.0)], &[x], None).unwrap();
                assert!((r * x + x).amax().to_f64() <= 8.0 * eps());
                assert!((r.angle().to_f64() - std::f64::consts::PI).abs() <= 8.0 * eps());
                // Nearly opposite: still the shortest arc (angle = the angle between them).
                let b = Vector3::new(-1.0, 1e-3, 0.0).map(T::lit);
                let (r, _) = align_vectors(&[x], &[b], None).unwrap();
                let between = b.normalize().dot(&x).to_f64().acos();
                assert!((r.angle().to_f64() - between).abs() <= 64.0 * eps() * 1e3);
                assert!((r * b.normalize() - x).amax().to_f64() <= 64.0 * eps() * 1e3);
                // Zero weights leave one pair.
                let (r, _) =
                    align_vectors(&[Vector3::y(), Vector3::z()], &[x, x], Some(&[T::one(), T::zero()]))
                        .unwrap();
                assert!((r * x - Vector3::y()).amax().to_f64() <= 8.0 * eps());
            }

            #[test]
            fn align_vectors_refuses_bad_input() {
                let x = Vector3::<T>::x();
                assert!(matches!(align_vectors::<T>(&[], &[], None), Err(Error::TooFewPoints { .. })));
                assert!(matches!(align_vectors(&[x], &[x, x], None), Err(Error::LengthMismatch { .. })));
                assert!(matches!(
                    align_vectors(&[x, x * T::lit(2.0)], &[x, -x], None),
                    Err(Error::Degenerate { .. })
                ));
                assert!(matches!(
                    align_vectors(&[Vector3::zeros()], &[x], None),
                    Err(Error::Degenerate { .. })
                ));
                assert!(matches!(
                    align_vectors(&[x * T::lit(f64::NAN)], &[x], None),
                    Err(Error::NonFinite { .. })
                ));
                assert!(matches!(
                    align_vectors(&[x, -x], &[x, x], Some(&[T::zero(); 2])),
                    Err(Error::InvalidArgument { .. })
                ));
            }

            #[test]
            fn align_vectors_and_means_at_the_ends_of_the_types_range() {
                // Regression: products of coordinates near 1e30 (f32) or 1e200 (f64) overflowed,
                // tiny ones underflowed to a "zero" covariance. Each set and the weights are
                // scaled to a largest entry of 1 first.
                let truth =
                    Rotation::from_rotation_vector(&Vector3::new(0.2, -0.5, 0.9).map(T::lit)).unwrap();
                let b0 = [Vector3::x(), Vector3::y(), Vector3::new(1.0, 1.0, 1.0).map(T::lit)];
                // (1e-40 and 1e-310 are subnormal: their reciprocals overflow.)
                let exps: &[i32] =
                    if <T as Real>::NAME == "f32" { &[-40, -30, 30] } else { &[-310, -250, 250] };
                for &e in exps {
                    // (10^e in two factors: 10f64.powi(-310) is 1 / inf = 0.)
                    let (ka, kb) =
                        (T::lit(10f64.powi(e / 2) * 10f64.powi(e - e / 2)), T::lit(10f64.powi(-e / 2)));
                    let a: Vec<_> = b0.iter().map(|v| truth * v * ka).collect();
                    let b: Vec<_> = b0.iter().map(|v| v * kb).collect();
                    // Weights scaled too; the true rssd (about 10^(1.1 e)) stays inside the range.
                    let w = [T::lit(10f64.powi(e / 5)); 3];
                    let (r, rssd) = align_vectors(&a, &b, Some(&w)).unwrap();
                    // Subnormal coordinates carry fewer bits: the input's own precision is
                    // the smallest subnormal over the coordinate's size.
                    let tiny = if <T as Real>::NAME == "f32" { 1.4e-45 } else { 4.9e-324 };
                    let input_eps = eps().max(tiny / (10f64.powi(e / 2) * 10f64.powi(e - e / 2)));
                    assert!(rot_err(&r, &truth).to_f64() <= 64.0 * input_eps, "rotation 1e{e}");
                    assert!(rssd.finite());
                    let (r1, _) = align_vectors(&a[..1], &b[..1], None).unwrap();
                    // (Normalised after unscaling: the test's own norm of 1e-30 would underflow in f32.)
                    assert!(
                        (r1 * (b[0] / kb).normalize() - (a[0] / ka).normalize()).amax().to_f64()
                            <= 16.0 * eps(),
                        "one pair 1e{e}"
                    );
                    let rs = [truth, Rotation::identity()];
                    let m = chordal_mean(&rs, Some(&[w[0], w[0] * T::lit(3.0)])).unwrap();
                    let g = geodesic_mean(&rs, Some(&[w[0], w[0] * T::lit(3.0)])).unwrap();
                    let unit = [T::one(), T::lit(3.0)];
                    assert!(
                        m.angle_to(&chordal_mean(&rs, Some(&unit)).unwrap()).to_f64() <= 16.0 * eps(),
                        "chordal 1e{e}"
                    );
                    assert!(
                        g.angle_to(&geodesic_mean(&rs, Some(&unit)).unwrap()).to_f64() <= 16.0 * eps(),
                        "geodesic 1e{e}"
                    );
                }
                // A residual beyond the type's range is an error, not an infinite Ok.
                let big = T::lit(if <T as Real>::NAME == "f32" { 3e38 } else { 1.7e308 });
                // b = (x, x, y, z) against a = (x, -x, y, z): the best rotation is the identity and
                // leaves |-x - x| = 2 big, beyond the range.
                let a = [Vector3::x() * big, -Vector3::x() * big, Vector3::y() * big, Vector3::z() * big];
                let b = [Vector3::x() * big, Vector3::x() * big, Vector3::y() * big, Vector3::z() * big];
                assert!(matches!(align_vectors(&a, &b, None), Err(Error::NonFinite { .. })));
            }

            #[test]
            fn align_vectors_is_the_rotation_of_the_3d_registration() {
                // The shared code: on centred points the two problems coincide.
                let mut rng = Rng::new(16);
                let truth = Se3::new(rng.rotation::<T>(), v3(&mut rng, 2.0));
                let src: Vec<Vector3<T>> = (0..10).map(|_| v3(&mut rng, 1.0)).collect();
                let dst: Vec<Vector3<T>> = src.iter().map(|p| truth * p + v3(&mut rng, 0.05)).collect();
                let n = T::from_count(src.len());
                let (cs, ct) = (src.iter().sum::<Vector3<T>>() / n, dst.iter().sum::<Vector3<T>>() / n);
                let a: Vec<_> = dst.iter().map(|p| p - ct).collect();
                let b: Vec<_> = src.iter().map(|p| p - cs).collect();
                let (r, _) = align_vectors(&a, &b, None).unwrap();
                let t = pose_core::register::register_3d3d(&src, &dst, None).unwrap();
                assert!(rot_err(&r, &t.rotation).to_f64() <= 64.0 * eps());
            }
        }
    };
}

suite!(f64_suite, f64);
suite!(f32_suite, f32);
