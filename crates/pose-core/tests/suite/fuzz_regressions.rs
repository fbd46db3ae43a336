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

/// `track_step` with `lost_rms_px = inf` reported a tracked frame whose RMS error was infinite:
/// a pixel at -8.3e32 squares beyond f32's range, and `inf <= inf` passed the lost test (fuzz
/// crash d2fa2cbd, f32). A non-finite RMS now loses the frame, whatever the threshold, and the
/// step returns the solve's error.
#[cfg(feature = "alloc")]
#[test]
fn track_step_accepted_an_infinite_rms_under_an_infinite_lost_threshold() {
    use nalgebra::{Matrix3, Vector2};
    use pose_core::camera::{Camera, Intrinsics};
    use pose_core::solve::{track_step, Method};
    use pose_core::Se3;
    let cam = Camera::pinhole(Intrinsics::new(4.375_f32, 4.375, 5.75, 5.25).unwrap());
    let pts = [
        Vector3::new(15.75_f32, 10.75, -0.125),
        Vector3::new(6.75, 0.375, -0.015625),
        Vector3::new(12.046875, -0.015625, 10.75),
        Vector3::new(2.7170538e-6, 6.75, 6.75),
        Vector3::new(187.84375, 5.25, 5.75),
    ];
    let px = [
        Vector2::new(0.0_f32, 216.84375),
        Vector2::new(-3.953125, 0.03125),
        Vector2::new(345.34375, 10.75),
        Vector2::new(-39.40625, -8.301158e32),
        Vector2::new(15.75, 10.75),
    ];
    let r = Matrix3::new(
        0.9998781_f32,
        0.00097527175,
        -0.015583707,
        0.00097527175,
        0.9921978,
        0.124669656,
        0.015583707,
        -0.124669656,
        0.9920759,
    );
    let previous =
        Se3::new(Rotation::try_from_matrix(&r).unwrap(), Vector3::new(-0.015625, 12.046875, 8.046875));
    let mut o = pose_core::refine::Options::default();
    o.max_iterations = 11;
    match track_step(&pts, &px, &cam, Some(&previous), Method::LmFixed, &o, f32::INFINITY) {
        Ok((e, _)) => assert!(e.rms_px.is_finite(), "{e:?}"),
        Err(e) => assert!(e.is_solve_failure() || matches!(e, pose_core::Error::NonFinite { .. }), "{e}"),
    }
}
