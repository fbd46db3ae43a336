//! criterion: the square marker's two poses (IPPE for squares) against the general planar solve
//! of its four corners, and one tracker frame on the marker (both branches, the refinement),
//! f64 and f32, 0.5 px noise; each run prints the rate of finding the true pose (the better
//! branch within 2 degrees of the truth over 200 seeded markers) next to the times.
//! `cargo bench --bench track`.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Vector2, Vector3};
use posekit::planar::planar_pose;
use posekit::rng::Rng;
use posekit::square::{square_marker, square_points};
use posekit::track::{NormalizedFrame, Tracker, TrackerOptions};
use posekit::{Real, Rotation, Se3};
use std::hint::black_box;
use std::time::Duration;

const F: f64 = 800.0;

/// A 5 cm marker 0.3-1 m away, tilted up to 0.6 rad: its truth and noisy normalized corners.
fn marker<T: Real>(rng: &mut Rng) -> (Se3<f64>, [Vector2<T>; 4]) {
    let r = Rotation::from_rotation_vector(&Vector3::new(
        rng.range(-0.6, 0.6),
        rng.range(-0.6, 0.6),
        rng.range(-3.0, 3.0),
    ))
    .unwrap();
    let truth =
        Se3::new(r, Vector3::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05), rng.range(0.3, 1.0)));
    let m = square_points(0.05_f64).map(|p| {
        let c = truth * p;
        (Vector2::new(c.x / c.z, c.y / c.z)
            + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * (0.5 / F))
            .map(T::lit)
    });
    (truth, m)
}

fn bench<T: Real>(c: &mut Criterion) {
    let mut rng = Rng::new(22);
    let corners = square_points(T::lit(0.05));
    let mut found = 0;
    for _ in 0..200 {
        let (truth, m) = marker::<T>(&mut rng);
        if let Ok(cands) = square_marker(&m, T::lit(0.05)) {
            let r = cands[0].pose.rotation.matrix().map(|x| x.to_f64());
            let e = Rotation::from_matrix_unchecked(r).angle_to(&truth.rotation);
            found += (e < 2f64.to_radians()) as usize;
        }
    }
    println!("square_marker_{}: the true pose (within 2 degrees) first in {found} of 200 markers", T::NAME);
    let (_, m) = marker::<T>(&mut rng);
    let mut g = c.benchmark_group(format!("track_{}", T::NAME));
    g.warm_up_time(Duration::from_millis(200)).measurement_time(Duration::from_secs(1)).sample_size(30);
    g.bench_function("square_marker", |b| b.iter(|| black_box(square_marker(black_box(&m), T::lit(0.05)))));
    g.bench_function("planar_pose_4", |b| b.iter(|| black_box(planar_pose(black_box(&corners), &m))));
    let o = TrackerOptions::<T>::default();
    let mut tracker = Tracker::new(T::lit(F), o).unwrap();
    let mut scratch = vec![T::zero(); NormalizedFrame::<T>::scratch_len(4, &o)];
    let mut mask = [false; 4];
    let _ = tracker.update(&mut NormalizedFrame::new(&corners, &m, T::lit(F), &o, &mut scratch, &mut mask));
    let state = tracker.state();
    g.bench_function("tracker_frame", |b| {
        b.iter(|| {
            let _ = tracker.set_state(state);
            let mut frame =
                NormalizedFrame::new(&corners, black_box(&m), T::lit(F), &o, &mut scratch, &mut mask);
            black_box(tracker.update(&mut frame))
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench::<f64>(c);
    bench::<f32>(c);
}

criterion_group!(track_benches, benches);
criterion_main!(track_benches);
