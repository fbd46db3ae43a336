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

/// `track_step` reported the RMS error of a RANSAC reacquisition over its inliers (3.8 px) for
/// a frame whose pixels give 8435 px over every point (fuzz crash 894646c0, f32): a stateless
/// step no longer reacquires by RANSAC, and its estimate's error reproduces from the pixels.
#[cfg(feature = "alloc")]
#[test]
fn track_step_reported_the_inlier_rms_of_a_ransac_reacquisition() {
    use nalgebra::Vector2;
    use pose_core::camera::{Camera, Intrinsics};
    use pose_core::solve::{rms_px, track_step, Method};
    use pose_core::Se3;
    let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
    let truth = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(),
        Vector3::new(0.1, 0.0, 5.0),
    );
    let pts: Vec<Vector3<f64>> = (0..20)
        .map(|i| {
            let f = i as f64;
            Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin())
        })
        .collect();
    let mut px: Vec<Vector2<f64>> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
    for (k, q) in px.iter_mut().enumerate().take(6) {
        *q += Vector2::new(300.0 + 40.0 * k as f64, -250.0);
    }
    let far = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(1.5, 0.0, 0.0)).unwrap(),
        Vector3::new(0.0, 0.0, 5.0),
    );
    // The tracker reacquires the frame by RANSAC, its error over the inliers (what its lost
    // test judges) ...
    let mut tracker = pose_core::track::Tracker::for_camera(&cam, Default::default()).unwrap();
    tracker.resume(far);
    let out = tracker.update_pixels(&pts, &px, &cam).unwrap();
    assert_eq!(out.status, pose_core::track::TrackStatus::Reacquired);
    assert!(out.rms_px < 1e-6 && out.pose.rotation.angle_to(&truth.rotation) < 1e-9);
    // ... the stateless step does not: no pose fits every point, and it says so.
    for previous in [Some(far), Some(truth), None] {
        match track_step(&pts, &px, &cam, previous.as_ref(), Method::Auto, &Default::default(), 5.0) {
            Ok((e, _)) => {
                let again = rms_px(&cam, &e.pose, &pts, &px);
                assert!((again - e.rms_px).abs() <= 1e-9 * (1.0 + again), "{} {}", e.rms_px, again);
            }
            Err(e) => assert!(e.is_solve_failure(), "{e}"),
        }
    }
}
