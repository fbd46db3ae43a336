//! Inputs the fuzzers (fuzz/) found, as tests named after the bug. Their inputs also stay in
//! fuzz/corpus, which the test command replays.

use nalgebra::{Matrix3, Vector3};
use pose_core::{Real, Rotation};

fn orthonormal<T: Real>(r: &Rotation<T>) -> bool {
    let m = r.matrix();
    m.iter().all(|x| x.finite()) && (m.transpose() * m - Matrix3::identity()).amax() <= T::lit(16.0) * T::EPS
}

/// `from_rotation_vector` returned a NaN matrix for finite components whose squares overflow
/// (`hat(w)^2` overflowed before it was multiplied by `(1 - cos)/theta^2`).
#[test]
fn huge_rotation_vector_gave_nan() {
    let r = Rotation::from_rotation_vector(&Vector3::new(1e200_f64, -3e199, 2e199)).unwrap();
    assert!(orthonormal(&r));
    let r = Rotation::from_rotation_vector(&Vector3::new(1e30_f32, -3e29, 2e29)).unwrap();
    assert!(orthonormal(&r));
    // Large but ordinary angles keep their meaning: 2 pi k + 0.5 about z.
    let r =
        Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, 0.5 + 2.0 * std::f64::consts::PI * 2000.0))
            .unwrap();
    assert!((r.angle() - 0.5).abs() < 1e-9);
}

/// `project` returned a non-orthonormal (and, in the fuzzer's build, NaN) matrix for entries
/// spanning seven orders of magnitude; it now returns a rotation or an error.
#[test]
fn badly_scaled_matrix_projection_was_not_a_rotation() {
    let m = Matrix3::new(232.5625_f64, 5.125, -2787510800.0, 7.75, 4.0, 7.75, 7.75, -321.26563, -433.26563);
    if let Ok(r) = Rotation::project(&m) {
        assert!(orthonormal(&r));
    }
    let m32 = m.map(|x| x as f32);
    if let Ok(r) = Rotation::project(&m32) {
        assert!(orthonormal(&r));
    }
}
