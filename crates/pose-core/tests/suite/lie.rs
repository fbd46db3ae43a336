//! SO(3) and SE(3): exp/log round trips (near 0 and near pi), the Jacobians against
//! reference values at 50 digits (mpmath, on both sides of the Taylor threshold) and
//! against central differences taken through the same update (`exp(d) exp(w)` for the left,
//! `exp(w) exp(d)` for the right Jacobian), in f64 and f32.
//!
//! Tolerances:
//! - reference values: entries are of size <= 1 and each comes from one closed form or one
//!   Horner series, a few ulp: `8 eps`;
//! - round trips: a conversion through the quaternion and back, `32 eps` (the rotation suite
//!   measured at most 6.5 eps); translations of size up to 10 scale it by 10;
//! - central differences with step `h = eps^(1/3)` have truncation error `O(h^2)` and
//!   rounding error `O(eps / h)`, both `eps^(2/3)`: `16 eps^(2/3)` (6e-10 in f64, 4e-4 in f32).

use crate::common;
#[path = "lie_cases.rs"]
mod lie_cases;
use common::*;

use nalgebra::{Matrix3, Vector3, Vector6};
use pose_core::rotation::so3::{
    left_jacobian, left_jacobian_inverse, right_jacobian, right_jacobian_inverse,
};
use pose_core::{Error, Real, Rotation, Se3};
use proptest::prelude::*;

fn row_major<T: Real>(m: &[f64; 9]) -> Matrix3<T> {
    Matrix3::from_row_slice(m).map(T::lit)
}

/// Central-difference Jacobian of `d -> log(exp(w + d) exp(w)^-1)` (left) or
/// `d -> log(exp(w)^-1 exp(w + d))` (right) at `d = 0`.
fn numeric_jacobian<T: Real>(w: &Vector3<T>, left: bool) -> Matrix3<T> {
    let h = T::EPS.powf(T::lit(1.0 / 3.0));
    let r0 = Rotation::from_rotation_vector(w).unwrap();
    let mut j = Matrix3::zeros();
    for i in 0..3 {
        let mut e = Vector3::zeros();
        e[i] = h;
        let rp = Rotation::from_rotation_vector(&(w + e)).unwrap();
        let rm = Rotation::from_rotation_vector(&(w - e)).unwrap();
        let (dp, dm) = if left {
            ((rp * r0.inverse()).log(), (rm * r0.inverse()).log())
        } else {
            ((r0.inverse() * rp).log(), (r0.inverse() * rm).log())
        };
        j.set_column(i, &((dp - dm) / (h * T::lit(2.0))));
    }
    j
}

macro_rules! suite {
    ($m:ident, $t:ty) => {
        mod $m {
            use super::*;
            #[allow(unused_imports)]
            use nalgebra::RealField;
            use num_traits::{One, Zero};
            type T = $t;

            fn fd_tol() -> T {
                T::lit(16.0) * T::EPS.powf(T::lit(2.0 / 3.0))
            }

            #[test]
            fn exp_and_jacobians_match_50_digit_reference() {
                let tol = T::lit(8.0) * T::EPS;
                for (w, e, jl, jli) in lie_cases::CASES {
                    let w = Vector3::new(w[0], w[1], w[2]).map(T::lit);
                    let r = Rotation::from_rotation_vector(&w).unwrap();
                    assert!(mat_err(r.matrix(), &row_major(e)) <= tol, "exp {w:?}");
                    assert!(mat_err(&left_jacobian(&w), &row_major(jl)) <= tol, "Jl {w:?}");
                    assert!(mat_err(&left_jacobian_inverse(&w).unwrap(), &row_major(jli)) <= tol, "Jl^-1 {w:?}");
                    // Jr(w) = Jl(w)^T.
                    assert!(mat_err(&right_jacobian(&w), &row_major::<T>(jl).transpose()) <= tol, "Jr {w:?}");
                    assert!(mat_err(&right_jacobian_inverse(&w).unwrap(), &row_major::<T>(jli).transpose()) <= tol);
                }
            }

            #[test]
            fn both_sides_of_this_types_taylor_threshold_agree_with_f64() {
                // The f64 evaluation is accurate to 1e-16, a trusted reference for f32; for f64
                // itself the 50-digit cases above cover its threshold.
                let thr = <T as Real>::taylor_threshold().to_f64();
                let dir = Vector3::new(2.0, -3.0, 6.0) / 7.0;
                for k in [0.999, 1.001, 0.5, 2.0] {
                    let w64 = dir * (thr * k);
                    let w = w64.map(T::lit);
                    let w64 = w.map(|x| x.to_f64());
                    let tol = T::lit(8.0) * T::EPS;
                    let e64 = Rotation::from_rotation_vector(&w64).unwrap();
                    let e = Rotation::from_rotation_vector(&w).unwrap();
                    assert!(mat_err(e.matrix(), &e64.matrix().map(T::lit)) <= tol, "exp at {k} thr");
                    assert!(mat_err(&left_jacobian(&w), &left_jacobian(&w64).map(T::lit)) <= tol);
                    assert!(mat_err(&left_jacobian_inverse(&w).unwrap(), &left_jacobian_inverse(&w64).unwrap().map(T::lit)) <= tol);
                }
            }

            #[test]
            fn jacobians_at_identity_are_identity_not_nan() {
                let z = Vector3::<T>::zeros();
                assert_eq!(left_jacobian(&z), Matrix3::identity());
                assert_eq!(right_jacobian(&z), Matrix3::identity());
                assert_eq!(left_jacobian_inverse(&z).unwrap(), Matrix3::identity());
                assert_eq!(Rotation::from_rotation_vector(&z).unwrap(), Rotation::identity());
                assert_eq!(Rotation::<T>::identity().log(), z);
            }

            #[test]
            fn jacobian_inverse_is_an_error_where_jl_is_singular() {
                let w = Vector3::new(T::two_pi(), T::zero(), T::zero());
                assert!(matches!(left_jacobian_inverse(&w), Err(Error::Singular { .. })));
                assert!(matches!(right_jacobian_inverse(&(w * T::lit(1.5))), Err(Error::Singular { .. })));
                assert!(left_jacobian_inverse(&Vector3::new(T::lit(f64::NAN), T::zero(), T::zero())).is_err());
                // Just inside: finite.
                let w = Vector3::new(T::two_pi() * T::lit(0.99), T::zero(), T::zero());
                assert!(left_jacobian_inverse(&w).unwrap().iter().all(|x| x.is_finite()));
            }

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(64))]

                #[test]
                fn jacobians_match_central_differences((axis, angle) in hard_rotation_f64()) {
                    // Stay a finite-difference step away from pi, where log jumps.
                    let angle = angle.min(core::f64::consts::PI - 1e-2);
                    let w = (axis * angle).map(T::lit);
                    for left in [true, false] {
                        let analytic = if left { left_jacobian(&w) } else { right_jacobian(&w) };
                        let numeric = numeric_jacobian(&w, left);
                        let e = mat_err(&analytic, &numeric);
                        prop_assert!(e <= fd_tol(), "left={} |w|={} err {}", left, angle, e);
                    }
                    let p = left_jacobian(&w) * left_jacobian_inverse(&w).unwrap();
                    prop_assert!(mat_err(&p, &Matrix3::identity()) <= T::lit(32.0) * T::EPS);
                }

                #[test]
                fn so3_exp_log_round_trips((axis, angle) in hard_rotation_f64()) {
                    let r = Rotation::<T>::from_axis_angle(&axis.map(T::lit), T::lit(angle)).unwrap();
                    let back = Rotation::from_rotation_vector(&r.log()).unwrap();
                    prop_assert!(rot_err(&back, &r) <= T::lit(32.0) * T::EPS);
                    // log(exp(w)) = w for |w| < pi (away from pi, where w and -w meet).
                    if angle < core::f64::consts::PI - 1e-3 {
                        let w = (axis * angle).map(T::lit);
                        let l = Rotation::from_rotation_vector(&w).unwrap().log();
                        prop_assert!((l - w).amax() <= T::lit(32.0) * T::EPS * (T::one() + T::lit(angle)));
                    }
                }

                #[test]
                fn se3_exp_log_round_trips((axis, angle) in hard_rotation_f64(),
                                           v in prop::array::uniform3(-10.0..10.0f64)) {
                    let w = (axis * angle).map(T::lit);
                    let xi = Vector6::new(T::lit(v[0]), T::lit(v[1]), T::lit(v[2]), w.x, w.y, w.z);
                    let t = Se3::exp(&xi).unwrap();
                    let back = Se3::exp(&t.log().unwrap()).unwrap();
                    let tol = T::lit(32.0) * T::EPS;
                    prop_assert!(rot_err(&back.rotation, &t.rotation) <= tol);
                    // Near pi, log's w may come out as the opposite axis; the translation
                    // still comes back (V^-1 is well conditioned up to pi).
                    let scale = T::one() + t.translation.amax();
                    prop_assert!((back.translation - t.translation).amax() <= tol * T::lit(10.0) * scale,
                        "{:?} vs {:?}", back.translation, t.translation);
                    if angle < core::f64::consts::PI - 1e-3 {
                        let l = t.log().unwrap();
                        prop_assert!((l - xi).amax() <= tol * T::lit(10.0) * scale);
                    }
                }

                #[test]
                fn se3_group_laws(a in prop::array::uniform3(0.0..1.0f64), b in prop::array::uniform3(0.0..1.0f64),
                                  ta in prop::array::uniform3(-5.0..5.0f64), p in prop::array::uniform3(-5.0..5.0f64)) {
                    let v = |x: [f64; 3]| Vector3::new(T::lit(x[0]), T::lit(x[1]), T::lit(x[2]));
                    let ta_ = Se3::new(uniform::<T>(a), v(ta));
                    let tb = Se3::new(uniform::<T>(b), v(p));
                    let x = v(p);
                    let tol = T::lit(64.0) * T::EPS * T::lit(10.0);
                    prop_assert!(((ta_ * tb).transform_point(&x) - ta_.transform_point(&tb.transform_point(&x))).amax() <= tol);
                    prop_assert!((ta_.inverse().transform_point(&ta_.transform_point(&x)) - x).amax() <= tol);
                    prop_assert!((ta_.to_matrix() * ta_.inverse().to_matrix() - nalgebra::Matrix4::identity()).amax() <= tol);
                    // The camera centre maps to the camera origin.
                    prop_assert!(ta_.transform_point(&ta_.camera_center()).amax() <= tol);
                    // Adjoint: T exp(xi) T^-1 = exp(Ad_T xi).
                    let xi = Vector6::new(T::lit(0.1), T::lit(-0.2), T::lit(0.3), T::lit(0.05), T::lit(0.2), T::lit(-0.1));
                    let lhs = ta_ * Se3::exp(&xi).unwrap() * ta_.inverse();
                    let rhs = Se3::exp(&(ta_.adjoint() * xi)).unwrap();
                    prop_assert!((lhs.to_matrix() - rhs.to_matrix()).amax() <= tol);
                }
            }

            #[test]
            fn se3_exp_is_the_patent_formula() {
                // Patent: t = (I + (1 - cos th) [u]x / th + (1 - sin th / th) [u]x^2) [d1 d2 d3].
                let u = Vector3::new(T::lit(2.0), T::lit(-3.0), T::lit(6.0)) / T::lit(7.0);
                let th = T::lit(1.3);
                let d = Vector3::new(T::lit(0.4), T::lit(1.0), T::lit(-2.0));
                let k = pose_core::rotation::so3::hat(&u);
                let v = Matrix3::identity() + k * ((T::one() - th.cos()) / th) + k * k * (T::one() - th.sin() / th);
                let w = u * th;
                let t = Se3::exp(&Vector6::new(d.x, d.y, d.z, w.x, w.y, w.z)).unwrap();
                assert!((t.translation - v * d).amax() <= T::lit(16.0) * T::EPS);
                // R by the patent's Rodrigues: Id + sin th [u]x + (1 - cos th) [u]x^2.
                let r = Matrix3::identity() + k * th.sin() + k * k * (T::one() - th.cos());
                assert!(mat_err(t.rotation.matrix(), &r) <= T::lit(16.0) * T::EPS);
            }

            #[test]
            fn se3_rejects_bad_input() {
                let nan = T::lit(f64::NAN);
                assert!(Se3::<T>::exp(&Vector6::new(nan, T::zero(), T::zero(), T::zero(), T::zero(), T::zero())).is_err());
                let mut m = nalgebra::Matrix4::<T>::identity();
                m[(3, 0)] = T::one();
                assert!(matches!(Se3::try_from_matrix(&m), Err(Error::InvalidArgument { .. })));
                let bad = Se3::new(Rotation::<T>::identity(), Vector3::new(nan, T::zero(), T::zero()));
                assert!(bad.log().is_err());
            }
        }
    };
}

suite!(f64_suite, f64);
suite!(f32_suite, f32);
