//! Round trips between every pair of rotation representations, and every formulation's own
//! point rotation against the matrix, in f64 and f32 (one macro, two suites).
//!
//! Tolerances: every conversion here is a short chain of correctly rounded operations
//! (a Shepperd square root and four divisions, an `atan2`, a sine and cosine, 3x3 products
//! with 3-term sums). Each step adds a few ulp of relative error on entries of size <= 1, so
//! a round trip through two representations and back to a matrix stays within a few dozen
//! ulp. We allow `32 eps` per entry (7e-15 in f64, 3.8e-6 in f32); the measured maximum over
//! 300 uniform rotations and all 38 x 38 pairs is 6.5 eps in both types. Points of the cloud have norm up to 4.3, so their tolerance is scaled by 8.
//! Near gimbal lock the Euler conversions force one angle `c` to zero inside a band of
//! half-width `delta = Real::gimbal_tolerance()` around the singular middle angle; that moves
//! the rotation by at most `2 sin(|c|/2) delta <= 2 delta`: there the tolerance is
//! `2 gimbal_tolerance + 32 eps`.

use crate::common;
use common::*;

use nalgebra::{Matrix3, Vector3};
use pose_core::rotation::euler::ALL_SEQUENCES;
use pose_core::rotation::{FormulationVisitor, Parametrization};
use pose_core::{EulerSequence, Formulation, Real, Rotation, UnitQuaternion};
use proptest::prelude::*;

/// One representation: to its numbers and back to a rotation.
#[derive(Clone, Copy, Debug)]
enum Repr {
    Matrix,
    Quaternion,
    RotationVector,
    AxisAngle,
    Euler(&'static str),
    Formulation(Formulation),
}

fn all_reprs() -> Vec<Repr> {
    let mut v = vec![Repr::Matrix, Repr::Quaternion, Repr::RotationVector, Repr::AxisAngle];
    v.extend(ALL_SEQUENCES.iter().map(|s| Repr::Euler(s)));
    v.extend(Formulation::ALL.iter().map(|f| Repr::Formulation(*f)));
    v
}

struct RoundTrip<T: Real>(Rotation<T>);
impl<T: Real> FormulationVisitor<T> for RoundTrip<T> {
    type Output = Rotation<T>;
    fn visit<P: Parametrization<T>>(self) -> Rotation<T> {
        let f = P::from_rotation(&self.0);
        // Through the raw parameters, as a user would store them.
        P::from_params(f.params()).to_rotation().expect("finite parameters")
    }
}

/// `r` converted to `repr` and back.
fn through<T: Real>(repr: Repr, r: &Rotation<T>) -> Rotation<T> {
    match repr {
        Repr::Matrix => Rotation::try_from_matrix(r.matrix()).unwrap(),
        Repr::Quaternion => {
            let [w, x, y, z] = r.to_quaternion().wxyz();
            UnitQuaternion::try_new(w, x, y, z).unwrap().into()
        }
        Repr::RotationVector => Rotation::from_rotation_vector(&r.log()).unwrap(),
        Repr::AxisAngle => {
            let (axis, angle) = r.to_axis_angle();
            Rotation::from_axis_angle(&axis, angle).unwrap()
        }
        Repr::Euler(s) => {
            let seq = EulerSequence::parse(s).unwrap();
            Rotation::from_euler(seq, r.to_euler(seq).solutions[0]).unwrap()
        }
        Repr::Formulation(f) => f.visit(RoundTrip(*r)),
    }
}

struct OwnRotate<'a, T: Real>(&'a Rotation<T>);
impl<T: Real> FormulationVisitor<T> for OwnRotate<'_, T> {
    /// Largest error of (rotate, rotate_cloud, matrix) against the rotation matrix.
    type Output = (T, T, T);
    fn visit<P: Parametrization<T>>(self) -> (T, T, T) {
        let f = P::from_rotation(self.0);
        let pts = cloud::<T>();
        let mut out = [Vector3::zeros(); 5];
        f.rotate_cloud(&pts, &mut out).unwrap();
        let mut e1 = T::zero();
        let mut e2 = T::zero();
        for (p, o) in pts.iter().zip(&out) {
            let want = self.0.rotate(p);
            e1 = e1.max((f.rotate(p) - want).amax());
            e2 = e2.max((o - want).amax());
        }
        (e1, e2, mat_err(&f.matrix(), self.0.matrix()))
    }
}

/// Is `r` in the gimbal band of some Euler sequence (then Euler round trips get the wider
/// tolerance)?
fn near_gimbal<T: Real>(r: &Rotation<T>) -> bool {
    ALL_SEQUENCES.iter().any(|s| r.to_euler(EulerSequence::parse(s).unwrap()).gimbal_lock)
}

fn check_pairs<T: Real>(r: &Rotation<T>) -> Result<(), TestCaseError> {
    let tol = T::lit(32.0) * T::EPS;
    let wide = tol + T::lit(2.0) * T::gimbal_tolerance();
    let reprs = all_reprs();
    let r_in_band = near_gimbal(r);
    for a in &reprs {
        let ra = through(*a, r);
        // The second leg decomposes `ra`, not `r`: a rotation just outside a band can come
        // back from the first leg just inside it, and then the band's bound is the one that
        // holds (regression: XZX with d = 2e-6 in f32, ZXY -> xyx, 3.85e-6 > 32 eps).
        let gimbal = r_in_band || near_gimbal(&ra);
        for b in &reprs {
            let rb = through(*b, &ra);
            let euler = matches!(a, Repr::Euler(_))
                || matches!(b, Repr::Euler(_))
                || matches!(a, Repr::Formulation(Formulation::EulerZyxFrame))
                || matches!(b, Repr::Formulation(Formulation::EulerZyxFrame));
            let t = if euler && gimbal { wide } else { tol };
            let e = rot_err(&rb, r);
            prop_assert!(e <= t, "{:?} -> {:?}: error {} > {} ({})", a, b, e, t, T::NAME);
        }
    }
    Ok(())
}

fn check_own_rotation<T: Real>(r: &Rotation<T>) -> Result<(), TestCaseError> {
    let tol = T::lit(32.0) * T::EPS;
    let wide = if near_gimbal(r) { tol + T::lit(2.0) * T::gimbal_tolerance() } else { tol };
    for f in Formulation::ALL {
        let (e1, e2, em) = f.visit(OwnRotate(r));
        let t = if f == Formulation::EulerZyxFrame { wide } else { tol };
        prop_assert!(e1 <= t * T::lit(8.0), "{:?} rotate: {} ({})", f, e1, T::NAME);
        prop_assert!(e2 <= t * T::lit(8.0), "{:?} rotate_cloud: {} ({})", f, e2, T::NAME);
        prop_assert!(em <= t, "{:?} matrix: {} ({})", f, em, T::NAME);
    }
    Ok(())
}

macro_rules! suite {
    ($m:ident, $t:ty) => {
        mod $m {
            use super::*;
            #[allow(unused_imports)]
            use nalgebra::RealField;
            use num_traits::{One, Zero};
            type T = $t;

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(48))]

                #[test]
                fn every_pair_round_trips_uniform(u in prop::array::uniform3(0.0..1.0f64)) {
                    check_pairs(&uniform::<T>(u))?;
                }

                #[test]
                fn every_pair_round_trips_near_zero_and_pi((axis, angle) in hard_rotation_f64()) {
                    let axis = axis.map(T::lit);
                    let r = Rotation::from_axis_angle(&axis, T::lit(angle)).unwrap();
                    check_pairs(&r)?;
                }

                #[test]
                fn every_pair_round_trips_in_gimbal_band(
                    a in -3.0..3.0f64, c in -3.0..3.0f64,
                    d in prop_oneof![Just(0.0), (-12.0..-2.0f64).prop_map(|e| 10f64.powf(e))],
                    sign in prop::bool::ANY, seq in 0..24usize,
                ) {
                    let s = EulerSequence::parse(ALL_SEQUENCES[seq]).unwrap();
                    let singular = if s.is_proper() { if sign { 0.0 } else { core::f64::consts::PI } }
                        else if sign { core::f64::consts::FRAC_PI_2 } else { -core::f64::consts::FRAC_PI_2 };
                    let mid = if s.is_proper() && !sign { singular - d } else if s.is_proper() { singular + d }
                        else { singular - d * singular.signum() };
                    let r = Rotation::from_euler(s, [T::lit(a), T::lit(mid), T::lit(c)]).unwrap();
                    check_pairs(&r)?;
                    // Both solutions rebuild the matrix, in and out of the band.
                    let e = r.to_euler(s);
                    let tol = T::lit(32.0) * T::EPS + if e.gimbal_lock { T::lit(2.0) * T::gimbal_tolerance() } else { T::zero() };
                    for sol in e.solutions {
                        let back = Rotation::from_euler(s, sol).unwrap();
                        prop_assert!(rot_err(&back, &r) <= tol, "{} {:?}: {}", ALL_SEQUENCES[seq], sol, rot_err(&back, &r));
                    }
                    // The flag is set inside the band and clear well outside it.
                    if T::lit(d) <= T::gimbal_tolerance() * T::lit(0.5) {
                        prop_assert!(e.gimbal_lock, "{} d = {}", ALL_SEQUENCES[seq], d);
                    }
                    if T::lit(d) >= T::gimbal_tolerance() * T::lit(2.0) {
                        prop_assert!(!e.gimbal_lock, "{} d = {}", ALL_SEQUENCES[seq], d);
                    }
                }

                #[test]
                fn own_rotation_equals_matrix_rotation(u in prop::array::uniform3(0.0..1.0f64)) {
                    check_own_rotation(&uniform::<T>(u))?;
                }

                #[test]
                fn own_rotation_equals_matrix_near_zero_and_pi((axis, angle) in hard_rotation_f64()) {
                    let r = Rotation::from_axis_angle(&axis.map(T::lit), T::lit(angle)).unwrap();
                    check_own_rotation(&r)?;
                }
            }

            #[test]
            fn both_euler_solutions_rebuild_the_matrix() {
                for s in ALL_SEQUENCES {
                    let seq = EulerSequence::parse(s).unwrap();
                    let r = Rotation::<T>::from_euler(seq, [T::lit(0.4), T::lit(0.9), T::lit(-2.1)]).unwrap();
                    let e = r.to_euler(seq);
                    assert!(!e.gimbal_lock);
                    for sol in e.solutions {
                        let back = Rotation::from_euler(seq, sol).unwrap();
                        assert!(rot_err(&back, &r) < T::lit(16.0) * T::EPS, "{s}");
                    }
                    // The two solutions differ (thesis eq. 1.1: theta2 = pi - theta1).
                    assert!((e.solutions[0][1] - e.solutions[1][1]).abs() > T::lit(0.1), "{s}");
                }
            }

            #[test]
            fn thesis_fig_1_6_same_pose() {
                // Fig. 1.6: after 90 degrees about y, 60 degrees about x and -60 degrees about z
                // give the same pose. With R = Rz(phi) Ry(theta) Rx(psi) ("ZYX", angles
                // (phi, theta, psi)) at theta = 90: (0, 90, 60) and (-60, 90, 0).
                let seq = EulerSequence::parse("ZYX").unwrap();
                let d = pose_core::rotation::euler::to_radians::<T>;
                let a = Rotation::from_euler(seq, d([T::lit(0.0), T::lit(90.0), T::lit(60.0)])).unwrap();
                let b = Rotation::from_euler(seq, d([T::lit(-60.0), T::lit(90.0), T::lit(0.0)])).unwrap();
                assert!(rot_err(&a, &b) < T::lit(8.0) * T::EPS);
                // ... a rotation about (0, 0, -1) by psi - phi (thesis 1.7.2.3) after the y turn,
                // and the decomposition reports gimbal lock.
                let e = a.to_euler(seq);
                assert!(e.gimbal_lock);
                let m = a.matrix();
                assert!((m[(2, 0)] + T::one()).abs() < T::lit(4.0) * T::EPS);
                let sixty = T::pi() / T::lit(3.0);
                assert!((m[(0, 1)] - sixty.sin()).abs() < T::lit(8.0) * T::EPS);
                assert!((m[(0, 2)] - sixty.cos()).abs() < T::lit(8.0) * T::EPS);
            }

            #[test]
            fn paper_euler_5_is_transpose_of_thesis_zyx() {
                use pose_core::rotation::EulerZyxFrame;
                let (a, b, c) = (T::lit(0.3), T::lit(-1.2), T::lit(2.5));
                let m5 = EulerZyxFrame::new(a, b, c).matrix();
                let zyx = Rotation::from_euler(EulerSequence::parse("ZYX").unwrap(), [c, b, a]).unwrap();
                assert!(mat_err(&m5, &zyx.matrix().transpose()) < T::lit(8.0) * T::EPS);
            }

            #[test]
            fn paper_eq7_as_printed_is_not_the_rotation_about_w() {
                use pose_core::rotation::frames::eq7_as_printed;
                use pose_core::rotation::{AxisAngleSpherical, ZyzyzComposition};
                let (t, e, p) = (T::lit(0.8), T::lit(1.0), T::lit(0.6));
                let meant = AxisAngleSpherical::new(t, e, p).matrix();
                assert!(mat_err(&ZyzyzComposition::new(t, e, p).matrix(), &meant) < T::lit(16.0) * T::EPS);
                assert!(mat_err(&eq7_as_printed(t, e, p), &meant) > T::lit(0.1));
            }

            #[test]
            fn singular_parameters_are_canonical() {
                use pose_core::rotation::{AxisAngle, AxisAngleSpherical, EulerZyxFrame, RotationVector};
                let id = Rotation::<T>::identity();
                let aa = AxisAngle::from_rotation(&id);
                assert_eq!((aa.theta, aa.axis), (T::zero(), Vector3::z()));
                let sp = AxisAngleSpherical::from_rotation(&id);
                assert_eq!(sp.params(), [T::zero(); 3]);
                assert_eq!(RotationVector::from_rotation(&id).params(), [T::zero(); 3]);
                // Axis along z: phi undefined, 0 returned.
                let rz = Rotation::from_axis_angle(&Vector3::z(), T::lit(0.5)).unwrap();
                let sp = AxisAngleSpherical::from_rotation(&rz);
                assert_eq!((sp.eta, sp.phi), (T::zero(), T::zero()));
                assert!((sp.theta - T::lit(0.5)).abs() < T::lit(4.0) * T::EPS);
                // Gimbal lock of (5): beta = pi/2; scipy's choice puts alpha at 0.
                let g = EulerZyxFrame::new(T::lit(0.3), T::frac_pi_2(), T::lit(0.2));
                let back = EulerZyxFrame::from_rotation(&g.to_rotation().unwrap());
                assert_eq!(back.alpha, T::zero());
                assert!(mat_err(&back.matrix(), &g.matrix()) < T::lit(16.0) * T::EPS);
            }

            #[test]
            #[allow(clippy::approx_constant)] // 0.707107: a quaternion printed to 6 digits
            fn invalid_raw_input_is_an_error() {
                use pose_core::Error;
                use pose_core::rotation::{AxisAngle, QuatComponents};
                let nan = T::lit(f64::NAN);
                assert!(matches!(UnitQuaternion::<T>::try_new(nan, T::one(), T::zero(), T::zero()), Err(Error::NonFinite { .. })));
                assert!(matches!(UnitQuaternion::<T>::try_new(T::zero(), T::zero(), T::zero(), T::zero()), Err(Error::Zero { .. })));
                assert!(matches!(UnitQuaternion::<T>::try_new(T::lit(1.1), T::zero(), T::zero(), T::zero()), Err(Error::NotUnit { .. })));
                // A quaternion printed to 6 digits is accepted (and renormalised).
                let q = UnitQuaternion::<T>::try_new(T::lit(0.707107), T::lit(0.707107), T::zero(), T::zero()).unwrap();
                let n = (q.w() * q.w() + q.x() * q.x()).sqrt();
                assert!((n - T::one()).abs() <= T::lit(2.0) * T::EPS);
                // Huge and tiny components normalise without overflow.
                let big = T::max_value().unwrap() / T::lit(2.0);
                assert!(UnitQuaternion::normalize(big, big, T::zero(), T::zero()).unwrap().w() > T::lit(0.7));
                let tiny = T::lit(1e-37);
                assert!(UnitQuaternion::normalize(T::zero(), tiny, T::zero(), T::zero()).unwrap().x() == T::one());
                assert!(Rotation::<T>::from_rotation_vector(&Vector3::new(nan, T::zero(), T::zero())).is_err());
                assert!(Rotation::<T>::from_euler(EulerSequence::parse("XYZ").unwrap(), [T::lit(f64::INFINITY), T::zero(), T::zero()]).is_err());
                assert!(Rotation::<T>::from_axis_angle(&Vector3::zeros(), T::one()).is_err());
                assert!(matches!(Rotation::try_from_matrix(&(Matrix3::<T>::identity() * T::lit(1.01))), Err(Error::NotRotation { .. })));
                let mut refl = Matrix3::<T>::identity();
                refl[(0, 0)] = -T::one();
                assert!(matches!(Rotation::try_from_matrix(&refl), Err(Error::NotRotation { .. })));
                assert!(AxisAngle::<T>::try_new(T::one(), Vector3::new(T::one(), T::one(), T::zero())).is_err());
                assert!(AxisAngle::<T>::from_params([T::one(), T::zero(), T::zero(), T::zero()]).to_rotation().is_err());
                assert!(QuatComponents::<T>::from_params([nan, T::zero(), T::zero(), T::zero()]).to_rotation().is_err());
                let mut out = [Vector3::<T>::zeros(); 2];
                let f = QuatComponents::<T>::from_params([T::one(), T::zero(), T::zero(), T::zero()]);
                assert!(matches!(f.rotate_cloud(&cloud::<T>(), &mut out), Err(Error::LengthMismatch { .. })));
                for bad in ["", "XY", "XYZX", "XXY", "XYY", "Xyz", "abc", "xYz"] {
                    assert!(EulerSequence::parse(bad).is_err(), "{bad}");
                }
            }

            #[test]
            fn project_takes_nearest_rotation_with_det_fix() {
                use pose_core::Error;
                // A noisy rotation: the projection is within the noise and exactly orthonormal.
                let r = Rotation::<T>::from_rotation_vector(&Vector3::new(T::lit(0.4), T::lit(-1.0), T::lit(2.0))).unwrap();
                let noisy = r.matrix() + Matrix3::from_fn(|i, j| T::lit(1e-3 * ((i * 3 + j) as f64 - 4.0)));
                let p = Rotation::project(&noisy).unwrap();
                let m = p.matrix();
                assert!(mat_err(&(m.transpose() * m), &Matrix3::identity()) < T::lit(16.0) * T::EPS);
                assert!((m.determinant() - T::one()).abs() < T::lit(16.0) * T::EPS);
                assert!(rot_err(&p, &r) < T::lit(1e-2));
                // A reflection becomes the nearest proper rotation: diag(1, 1, -1) -> identity.
                let mut refl = Matrix3::<T>::identity();
                refl[(2, 2)] = -T::one();
                let p = Rotation::project(&(refl * T::lit(3.0))).unwrap();
                assert!((p.matrix().determinant() - T::one()).abs() < T::lit(4.0) * T::EPS);
                // Rank 1 and zero have no unique nearest rotation.
                let rank1 = Vector3::new(T::one(), T::lit(2.0), T::lit(3.0)) * Vector3::new(T::one(), T::zero(), T::one()).transpose();
                assert!(matches!(Rotation::project(&rank1), Err(Error::Degenerate { .. })));
                assert!(Rotation::project(&Matrix3::<T>::zeros()).is_err());
                assert!(Rotation::project(&Matrix3::<T>::from_element(T::lit(f64::NAN))).is_err());
                // Huge and tiny scales project the same way.
                let big = Rotation::project(&(r.matrix() * T::lit(1e30))).unwrap();
                assert!(rot_err(&big, &r) < T::lit(16.0) * T::EPS);
                let small = Rotation::project(&(r.matrix() * T::lit(1e-30))).unwrap();
                assert!(rot_err(&small, &r) < T::lit(16.0) * T::EPS);
            }

            #[test]
            fn slerp_takes_the_shortest_arc() {
                let a = UnitQuaternion::<T>::from_rotation_vector(&Vector3::new(T::zero(), T::zero(), T::lit(0.2))).unwrap();
                let b = UnitQuaternion::<T>::from_rotation_vector(&Vector3::new(T::zero(), T::zero(), T::lit(1.0))).unwrap();
                // -b is the same rotation; the interpolation must not go the long way.
                let nb = UnitQuaternion::new_unchecked(-b.w(), -b.x(), -b.y(), -b.z());
                for t in [0.0, 0.25, 0.5, 1.0] {
                    let m = a.slerp(&nb, T::lit(t)).unwrap();
                    let want = 0.2 + 0.8 * t;
                    assert!((m.to_rotation_vector().z - T::lit(want)).abs() < T::lit(16.0) * T::EPS);
                }
            }
        }
    };
}

suite!(f64_suite, f64);
suite!(f32_suite, f32);
