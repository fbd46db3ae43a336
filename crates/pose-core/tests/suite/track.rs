//! The tracker (issue 22) on scripted sequences, f32 and f64, through the firmware's
//! normalized frames and (feature `alloc`) from pixels: a slow rotation through the face-on view
//! of a marker does not flip where the per-frame best fit does, a real flip is followed, a
//! missing target is lost and recovered, an outlier corner on a board is reacquired by RANSAC,
//! and smoothing halves the jitter at rest without lagging a step by more than two frames, for a
//! noisy marker and a precise board alike.
//!
//! The scenes are generated in f64 and rounded, so that both types see the same numbers; the
//! thresholds are the (a flip: rotation error above 20 degrees) or ratios measured
//! against the same tracker unsmoothed.

use nalgebra::{Vector2, Vector3};
use pose_core::rng::Rng;
use pose_core::square::{square_marker, square_points};
use pose_core::track::{
    Branch, NormalizedFrame, Smoothing, TrackOutput, TrackStatus, Tracker, TrackerOptions,
};
use pose_core::{Error, Real, Rotation, Se3};

const FOCAL: f64 = 800.0;
const SIDE: f64 = 0.05;

/// The corners' normalized image points for `truth`, with `noise_px` of Gaussian noise.
fn observe(truth: &Se3<f64>, points: &[Vector3<f64>], noise_px: f64, rng: &mut Rng) -> Vec<Vector2<f64>> {
    points
        .iter()
        .map(|p| {
            let c = *truth * p;
            Vector2::new(c.x / c.z, c.y / c.z)
                + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * (noise_px / FOCAL)
        })
        .collect()
}

fn cast2<T: Real>(v: &[Vector2<f64>]) -> Vec<Vector2<T>> {
    v.iter().map(|p| Vector2::new(T::lit(p.x), T::lit(p.y))).collect()
}

fn cast3<T: Real>(v: &[Vector3<f64>]) -> Vec<Vector3<T>> {
    v.iter().map(|p| Vector3::new(T::lit(p.x), T::lit(p.y), T::lit(p.z))).collect()
}

fn rotation_error_deg<T: Real>(a: &Se3<T>, truth: &Se3<f64>) -> f64 {
    let r = a.rotation.matrix().map(|x| x.to_f64());
    let m = r * truth.rotation.matrix().transpose();
    (((m.trace() - 1.0) / 2.0).clamp(-1.0, 1.0)).acos().to_degrees()
}

/// One frame through the firmware path.
fn step<T: Real>(
    tracker: &mut Tracker<T>,
    points: &[Vector3<T>],
    m: &[Vector2<T>],
    options: &TrackerOptions<T>,
) -> Result<TrackOutput<T>, Error> {
    let mut scratch = vec![T::zero(); NormalizedFrame::<T>::scratch_len(points.len(), options)];
    let mut mask = vec![false; points.len()];
    let mut frame = NormalizedFrame::new(points, m, T::lit(FOCAL), options, &mut scratch, &mut mask);
    tracker.update(&mut frame)
}

/// The marker at half a metre, turning about its vertical axis from `-a` to `a` radians over
/// `frames` frames, slightly tilted about x: the face-on view sits mid-sequence.
fn sweep(k: usize, frames: usize, a: f64) -> Se3<f64> {
    let y = -a + 2.0 * a * k as f64 / (frames - 1) as f64;
    let r = Rotation::from_rotation_vector(&Vector3::new(0.05, y, 0.0)).unwrap();
    Se3::new(r, Vector3::new(0.01, -0.005, 0.5))
}

/// A target at rest (tilted, `distance` m away, `noise_px` of corner noise) for 60 frames, then
/// turned by 0.17 rad about its vertical axis, over 12 seeded trials: the mean frame-to-frame
/// rotation at rest (degrees) unsmoothed and smoothed, and the smoothed mean response to the
/// step (fraction of it) at the step's frame and the three after.
fn still_then_step<T: Real>(points: &[Vector3<f64>], noise_px: f64, distance: f64) -> ([f64; 2], [f64; 4]) {
    let pts = cast3::<T>(points);
    let step_rad = 0.17;
    let mut jitter = [0.0; 2];
    let mut progress = [0.0; 4];
    let trials = 12;
    for (s, smooth) in [false, true].into_iter().enumerate() {
        let mut o = TrackerOptions::<T>::default();
        if smooth {
            o.smoothing = Smoothing::one_euro();
        }
        let mut rng = Rng::new(3);
        let mut count = 0;
        for trial in 0..trials {
            let mut tracker = Tracker::new(T::lit(FOCAL), o).unwrap();
            let base = Rotation::from_rotation_vector(&Vector3::new(0.5, 0.2, 0.1 * trial as f64)).unwrap();
            let turn = Rotation::from_rotation_vector(&Vector3::new(0.0, step_rad, 0.0)).unwrap();
            let mut prev: Option<Rotation<f64>> = None;
            for k in 0..64 {
                let r = if k < 60 { base } else { turn * base };
                let truth = Se3::new(r, Vector3::new(0.01, -0.01, distance));
                let m = cast2::<T>(&observe(&truth, points, noise_px, &mut rng));
                let out = step(&mut tracker, &pts, &m, &o).unwrap();
                let rotation =
                    Rotation::try_from_matrix(&out.pose.rotation.matrix().map(|x| x.to_f64())).unwrap();
                if (20..60).contains(&k) {
                    if let Some(p) = prev {
                        jitter[s] += rotation.angle_to(&p).to_degrees();
                        count += 1;
                    }
                }
                if k >= 60 && smooth {
                    progress[k - 60] += (rotation * base.inverse()).log().y / step_rad / trials as f64;
                }
                prev = Some(rotation);
            }
        }
        jitter[s] /= count as f64;
    }
    (jitter, progress)
}

macro_rules! suite {
    ($m:ident, $t:ty) => {
        mod $m {
            use super::*;
            type T = $t;
            use num_traits::{One, Zero};

            /// Through the face-on view the per-frame best fit jumps between the branches; the
            /// tracker keeps the one continuous with the motion.
            #[test]
            fn slow_rotation_through_face_on_does_not_flip() {
                let corners = square_points(SIDE);
                let (frames, noise) = (120, 0.5);
                let (mut flips, mut best_fit_flips) = (0, 0);
                for seed in 0..5 {
                    let mut rng = Rng::new(100 + seed);
                    let o = TrackerOptions::<T>::default();
                    let mut tracker = Tracker::new(T::lit(FOCAL), o).unwrap();
                    let pts = cast3::<T>(&corners);
                    for k in 0..frames {
                        let truth = sweep(k, frames, 0.4);
                        let m = cast2::<T>(&observe(&truth, &corners, noise, &mut rng));
                        let out = step(&mut tracker, &pts, &m, &o).unwrap();
                        assert_ne!(out.status, TrackStatus::Lost, "seed {seed} frame {k}");
                        flips += (rotation_error_deg(&out.pose, &truth) > 20.0) as usize;
                        let m4 = [m[0], m[1], m[2], m[3]];
                        let best = square_marker(&m4, T::lit(SIDE)).unwrap()[0];
                        best_fit_flips += (rotation_error_deg(&best.pose, &truth) > 20.0) as usize;
                    }
                }
                assert_eq!(flips, 0);
                // The scenes do hold the ambiguity (measured: 6 flips of the best fit in 600 frames).
                assert!(best_fit_flips >= 3, "{best_fit_flips}");
            }

            /// The target flips over (its tilt changes sign in one frame, well away from
            /// face-on): the better fit takes the tracker to the other branch within 3 frames.
            #[test]
            fn a_real_flip_is_followed_within_three_frames() {
                let corners = square_points(SIDE);
                let pts = cast3::<T>(&corners);
                let o = TrackerOptions::<T>::default();
                let mut tracker = Tracker::new(T::lit(FOCAL), o).unwrap();
                let mut rng = Rng::new(7);
                let pose = |y: f64| {
                    Se3::new(
                        Rotation::from_rotation_vector(&Vector3::new(0.1, y, 0.0)).unwrap(),
                        Vector3::new(0.0, 0.0, 0.4),
                    )
                };
                let mut followed = None;
                for k in 0..40 {
                    let truth = pose(if k < 20 { 0.7 } else { -0.7 });
                    let m = cast2::<T>(&observe(&truth, &corners, 0.3, &mut rng));
                    let out = step(&mut tracker, &pts, &m, &o).unwrap();
                    if k >= 20 && followed.is_none() && rotation_error_deg(&out.pose, &truth) < 5.0 {
                        followed = Some((k - 20, out.branch));
                    }
                }
                let (after, branch) = followed.expect("never followed");
                assert!(after <= 3, "{after}");
                assert_ne!(branch, Branch::Continued);
            }

            /// Frames without the target are lost (the prediction reported); the target's return
            /// is tracked; after `max_lost_frames` the track ends and the next frame starts one.
            #[test]
            fn a_missing_target_is_lost_and_recovered() {
                let corners = square_points(SIDE);
                let pts = cast3::<T>(&corners);
                let o = TrackerOptions::<T>::default();
                let mut tracker = Tracker::new(T::lit(FOCAL), o).unwrap();
                let mut rng = Rng::new(9);
                let truth = sweep(10, 40, 0.6);
                let m = cast2::<T>(&observe(&truth, &corners, 0.3, &mut rng));
                assert_eq!(step(&mut tracker, &pts, &m, &o).unwrap().status, TrackStatus::Started);
                let none: [Vector3<T>; 0] = [];
                for _ in 0..3 {
                    let out = step(&mut tracker, &none, &[], &o).unwrap();
                    assert_eq!(out.status, TrackStatus::Lost);
                    assert!(out.rms_px.finite());
                    assert!(rotation_error_deg(&out.pose, &truth) < 5.0);
                }
                let out = step(&mut tracker, &pts, &m, &o).unwrap();
                assert_eq!(out.status, TrackStatus::Tracked);
                assert!(rotation_error_deg(&out.pose, &truth) < 5.0);
                for _ in 0..=o.max_lost_frames {
                    step(&mut tracker, &none, &[], &o).unwrap();
                }
                assert!(tracker.pose().is_none());
                assert_eq!(step(&mut tracker, &pts, &m, &o).unwrap().status, TrackStatus::Started);
            }

            /// A non-planar target has one branch, and a step of the prediction's size is tracked.
            #[test]
            fn a_non_planar_target_is_tracked_with_one_branch() {
                let cloud: Vec<Vector3<f64>> = (0..12)
                    .map(|i| {
                        let f = i as f64;
                        Vector3::new(f.sin(), (1.3 * f).cos(), (0.7 * f).sin()) * 0.1
                    })
                    .collect();
                let pts = cast3::<T>(&cloud);
                let o = TrackerOptions::<T>::default();
                let mut tracker = Tracker::new(T::lit(FOCAL), o).unwrap();
                let mut rng = Rng::new(5);
                for k in 0..10 {
                    let truth = sweep(k, 10, 0.3);
                    let m = cast2::<T>(&observe(&truth, &cloud, 0.5, &mut rng));
                    let out = step(&mut tracker, &pts, &m, &o).unwrap();
                    assert_eq!(out.branch, Branch::Single);
                    assert!(out.alternative.is_none());
                    assert_eq!(out.status, if k == 0 { TrackStatus::Started } else { TrackStatus::Tracked });
                    assert!(rotation_error_deg(&out.pose, &truth) < 1.0);
                }
            }

            /// At rest the One-Euro filter halves the frame-to-frame rotation (the shake); after
            /// a 10-degree step its mean response is past half the step at the step's frame and
            /// past 90 % within two frames.
            #[test]
            fn smoothing_halves_the_jitter_and_follows_a_step() {
                let (jitter, progress) = still_then_step::<T>(&square_points(SIDE), 0.5, 0.5);
                assert!(jitter[1] <= 0.5 * jitter[0], "{jitter:?}");
                assert!(progress[0] >= 0.5 && progress[2] >= 0.9, "{progress:?}");
            }

            /// The filter's speed is in units of the noise, so the same defaults halve the
            /// shake of a marker with three times the noise (its poses shake 3 times as much)
            /// and follow a board's step within one frame. Measured in radians per frame (the
            /// first design) the marker's own noise opened the filter (ratio 0.56 on the
            /// benchmark) and the board's precise poses lagged (0.87 of the step after a frame).
            #[test]
            fn smoothing_speed_in_noise_units_serves_a_noisy_marker_and_a_precise_board() {
                let (jitter, _) = still_then_step::<T>(&square_points(SIDE), 1.5, 0.5);
                assert!(jitter[1] <= 0.5 * jitter[0], "marker at 1.5 px: {jitter:?}");
                let board: Vec<Vector3<f64>> = (0..54)
                    .map(|i| Vector3::new(0.025 * (i % 9) as f64 - 0.1, 0.025 * (i / 9) as f64 - 0.0625, 0.0))
                    .collect();
                let (jitter, progress) = still_then_step::<T>(&board, 0.3, 0.6);
                assert!(jitter[1] <= 0.5 * jitter[0], "board: {jitter:?}");
                assert!(progress[1] >= 0.9, "board: {progress:?}");
            }

            #[test]
            fn bad_options_are_the_core_error() {
                let o = TrackerOptions::<T>::default();
                assert!(matches!(
                    Tracker::new(T::zero(), o),
                    Err(Error::InvalidArgument { what: "focal", .. })
                ));
                assert!(Tracker::new(T::lit(f64::NAN), o).is_err());
                let mut bad = o;
                bad.lost_rms_px = -T::one();
                assert!(matches!(
                    Tracker::new(T::lit(FOCAL), bad),
                    Err(Error::InvalidArgument { what: "lost_rms_px", .. })
                ));
                let mut bad = o;
                bad.noise_px = T::lit(f64::NAN);
                assert!(Tracker::new(T::lit(FOCAL), bad).is_err());
                // An infinite threshold is named as itself (it was reported as noise_px).
                let mut bad = o;
                bad.ransac_threshold_px = T::lit(f64::INFINITY);
                assert!(matches!(
                    Tracker::new(T::lit(FOCAL), bad),
                    Err(Error::InvalidArgument { what: "ransac_threshold_px", .. })
                ));
                let mut bad = o;
                bad.smoothing = Smoothing::OneEuro {
                    min_cutoff: T::lit(0.7),
                    beta: T::one(),
                    derivative_cutoff: T::lit(0.1),
                };
                assert!(matches!(
                    Tracker::new(T::lit(FOCAL), bad),
                    Err(Error::InvalidArgument { what: "min_cutoff", .. })
                ));
                // Non-finite points are the user's error, not a lost frame.
                let mut tracker = Tracker::new(T::lit(FOCAL), o).unwrap();
                let mut pts = cast3::<T>(&square_points(SIDE));
                let m = cast2::<T>(&observe(&sweep(3, 10, 0.3), &square_points(SIDE), 0.0, &mut Rng::new(1)));
                pts[1].x = T::lit(f64::INFINITY);
                assert!(step(&mut tracker, &pts, &m, &o).is_err());
                // Collinear points too.
                let line: Vec<Vector3<T>> =
                    (0..5).map(|i| Vector3::new(T::lit(i as f64 * 0.01), T::zero(), T::zero())).collect();
                assert!(step(
                    &mut tracker,
                    &line,
                    &m[..4].iter().chain(&m[..1]).copied().collect::<Vec<_>>(),
                    &o
                )
                .is_err());
            }
        }
    };
}

suite!(f64_suite, f64);
suite!(f32_suite, f32);

/// From pixels (feature `alloc`): an outlier corner on a 9 x 6 board puts the refined fit above
/// the lost threshold; RANSAC reacquires the frame with the outlier out.
#[cfg(feature = "alloc")]
#[test]
fn an_outlier_corner_on_a_board_is_reacquired_by_ransac() {
    use pose_core::camera::{Camera, Intrinsics};
    let cam = Camera::pinhole(Intrinsics::new(FOCAL, FOCAL, 320.0, 240.0).unwrap());
    let board: Vec<Vector3<f64>> = (0..54)
        .map(|i| Vector3::new((i % 9) as f64 * 0.025 - 0.1, (i / 9) as f64 * 0.025 - 0.06, 0.0))
        .collect();
    let mut tracker = Tracker::for_camera(&cam, TrackerOptions::default()).unwrap();
    let mut rng = Rng::new(4);
    for k in 0..6 {
        let truth = sweep(k, 6, 0.3);
        let mut px: Vec<Vector2<f64>> = board
            .iter()
            .map(|p| {
                cam.project(&(truth * p), 0).unwrap()
                    + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * 0.3
            })
            .collect();
        if k == 3 {
            px[17] += Vector2::new(60.0, -45.0);
        }
        let out = tracker.update_pixels(&board, &px, &cam).unwrap();
        let want = match k {
            0 => TrackStatus::Started,
            3 => TrackStatus::Reacquired,
            _ => TrackStatus::Tracked,
        };
        assert_eq!(out.status, want, "frame {k}");
        assert!(rotation_error_deg(&out.pose, &truth) < 0.5, "frame {k}");
        assert!(out.rms_px < 1.0, "frame {k}: {}", out.rms_px);
        // The pose rests on RANSAC's consensus, the outlier corner out of it (the count
        // reported was every correspondence's).
        assert_eq!(out.inliers, if k == 3 { 53 } else { 54 }, "frame {k}");
    }
}

/// The firmware's candidates (`generic::pnp_candidates`, normalized points) are the pixel
/// path's (`solve::solve_pnp_generic_pixels`) for a pinhole camera: the same poses and order,
/// RMS errors scaled by the focal length (P3P on four points, a planar board under `auto`, a
/// marker's four corners through the square's closed form). The refined branches agree to the
/// solver's stop, a sixty-fourth of a standard error below 30 points, measured in their RMS
/// error (1e-5 relative); along the flat valley of the worse branch that is up to 2.4e-4 rad
/// of rotation (the bound: 1e-3 rad).
#[cfg(feature = "alloc")]
#[test]
fn generic_candidates_are_the_pixel_paths() {
    use pose_core::camera::{Camera, Intrinsics};
    use pose_core::generic::pnp_candidates;
    use pose_core::method::Method;
    use pose_core::refine::Options;
    use pose_core::solve::solve_pnp_generic_pixels;
    let cam = Camera::pinhole(Intrinsics::new(FOCAL, FOCAL, 320.0, 240.0).unwrap());
    let mut rng = Rng::new(12);
    let board: Vec<Vector3<f64>> =
        (0..12).map(|i| Vector3::new((i % 4) as f64 * 0.05, (i / 4) as f64 * 0.05, 0.0)).collect();
    let cloud: Vec<Vector3<f64>> =
        (0..4).map(|i| Vector3::new((i as f64).sin(), (1.3 * i as f64).cos(), 0.2 * i as f64)).collect();
    let marker = square_points(SIDE).to_vec();
    for (pts, method) in [(&board, Method::Auto), (&cloud, Method::P3p), (&marker, Method::Auto)] {
        let truth = sweep(7, 10, 0.5);
        let truth = Se3::new(truth.rotation, truth.translation * 2.0);
        let m = observe(&truth, pts, 0.5, &mut rng);
        let px: Vec<Vector2<f64>> =
            m.iter().map(|v| Vector2::new(FOCAL * v.x + 320.0, FOCAL * v.y + 240.0)).collect();
        let mut ws = vec![0.0; pts.len() * 12];
        let a = pnp_candidates(pts, &m, method, &Options::default(), &mut ws).unwrap();
        let b = solve_pnp_generic_pixels(pts, &px, &cam, method, &Options::default()).unwrap();
        assert_eq!(a.len(), b.len(), "{method:?} {}", pts.len());
        for (x, y) in a.as_slice().iter().zip(&b) {
            assert!(
                x.pose.rotation.angle_to(&y.pose.rotation) < 1e-3,
                "{method:?} {} {:e}",
                pts.len(),
                x.pose.rotation.angle_to(&y.pose.rotation)
            );
            assert!(
                (x.rms * FOCAL - y.rms_px).abs() < 1e-5 * (1.0 + y.rms_px),
                "{} {}",
                x.rms * FOCAL,
                y.rms_px
            );
        }
    }
}
