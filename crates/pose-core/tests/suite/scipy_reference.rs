//! Our conversions against scipy.spatial.transform.Rotation on fixed cases. The expected
//! numbers were generated once by `scripts/gen_scipy_reference.py` (scipy 1.17.1) into
//! `scipy_cases.rs`; this test needs no Python.
//!
//! Tolerance: scipy and we take different but equally short paths (scipy goes through the
//! quaternion for Euler angles, we through the matrix), each a few ulp: 16 eps on unit-size
//! numbers. f32 is checked against the same f64 numbers at 16 f32-eps. Angles are compared
//! modulo 2 pi.

#[path = "scipy_cases.rs"]
mod scipy_cases;

use nalgebra::{Matrix3, Vector3};
use pose_core::{EulerSequence, Real, Rotation, UnitQuaternion};

fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * core::f64::consts::PI);
    d.min(2.0 * core::f64::consts::PI - d)
}

fn check<T: Real>() {
    let tol = 16.0 * T::EPS.to_f64();
    for (n, c) in scipy_cases::CASES.iter().enumerate() {
        let [x, y, z, w] = c.quat_xyzw;
        let q = UnitQuaternion::try_new(T::lit(w), T::lit(x), T::lit(y), T::lit(z)).unwrap();
        let r = Rotation::from(q);
        let m = Matrix3::from_fn(|i, j| c.matrix[i][j]);
        assert!((r.matrix().map(|v| v.to_f64()) - m).amax() <= tol, "case {n}: matrix");
        // From the matrix back to the quaternion (scipy's canonical form has w >= 0).
        let qm = Rotation::try_from_matrix(&m.map(T::lit)).unwrap().to_quaternion();
        let got = qm.xyzw().map(|v| v.to_f64());
        let sign = if (c.quat_xyzw[3] == 0.0)
            && got.iter().zip(&c.quat_xyzw).map(|(a, b)| a * b).sum::<f64>() < 0.0
        {
            -1.0
        } else {
            1.0
        };
        for k in 0..4 {
            assert!(
                (sign * got[k] - c.quat_xyzw[k]).abs() <= tol,
                "case {n}: quat {got:?} vs {:?}",
                c.quat_xyzw
            );
        }
        let rv = r.log().map(|v| v.to_f64());
        let want = Vector3::from(c.rotvec);
        // At pi the rotation vector's sign is arbitrary.
        let err = (rv - want).amax().min(if want.norm() > core::f64::consts::PI - 1e-6 {
            (rv + want).amax()
        } else {
            f64::INFINITY
        });
        assert!(err <= tol * 4.0, "case {n}: rotvec {rv:?} vs {want:?}");
        for (name, angles) in c.euler {
            let seq = EulerSequence::parse(name).unwrap();
            let e = r.to_euler(seq);
            for k in 0..3 {
                let d = angle_diff(e.solutions[0][k].to_f64(), angles[k]);
                // The gimbal-free cases are unique; a case at pi (cases 7 and 8) may have its
                // first and last angle both off by pi, a second valid solution.
                let at_pi = n == 7 || n == 8;
                assert!(
                    d <= tol * 8.0 || (at_pi && (d - core::f64::consts::PI).abs() < 1e-6),
                    "case {n} {name}: {:?} vs {angles:?}",
                    e.solutions[0]
                );
            }
            // In gimbal lock (case 9, a 1e-9 rad rotation, for the proper sequences) scipy's
            // zero third angle moves the rotation by up to the band's width.
            let band = if e.gimbal_lock { 2.0 * T::gimbal_tolerance().to_f64() } else { 0.0 };
            let back = Rotation::from_euler(seq, angles.map(T::lit)).unwrap();
            assert!(
                (back.matrix().map(|v| v.to_f64()) - m).amax() <= tol * 2.0 + band,
                "case {n} {name}: from_euler"
            );
        }
    }
    for (name, given, want) in scipy_cases::GIMBAL {
        let seq = EulerSequence::parse(name).unwrap();
        let r = Rotation::from_euler(seq, given.map(T::lit)).unwrap();
        let e = r.to_euler(seq);
        assert!(e.gimbal_lock, "{name} {given:?}");
        for k in 0..3 {
            let d = angle_diff(e.solutions[0][k].to_f64(), want[k]);
            assert!(d <= tol * 8.0, "{name} {given:?}: {:?} vs scipy {want:?}", e.solutions[0]);
        }
    }
}

#[test]
fn matches_scipy_f64() {
    check::<f64>();
}

#[test]
fn matches_scipy_f32() {
    check::<f32>();
}
