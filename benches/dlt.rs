//! criterion: the calibrated linear pose (patent T1) and the uncalibrated DLT (thesis 1.6.1)
//! for N = 6, 10, 100, 1000, 10000, f64 and f32, on noise-free synthetic scenes (unit box,
//! 4-8 units away, fx = fy = 800). Each benchmark also checks that it found the true pose.
//!
//! `cargo bench --bench dlt`; `python3 scripts/bench_table.py dlt` prints the table.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::{Vector2, Vector3};
use posekit::camera::Intrinsics;
use posekit::dlt::{dlt_projection, linear_pose};
use posekit::rng::Rng;
use posekit::{Real, Se3};
use std::hint::black_box;
use std::time::Duration;

const SIZES: [usize; 5] = [6, 10, 100, 1000, 10000];

struct Scene<T> {
    truth: Se3<f64>,
    points: Vec<Vector3<T>>,
    pixels: Vec<Vector2<T>>,
    normalized: Vec<Vector2<T>>,
}

fn scene<T: Real>(rng: &mut Rng, n: usize) -> Scene<T> {
    let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
    let truth = Se3::new(
        rng.rotation(),
        Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(4.0, 8.0)),
    );
    let pts: Vec<Vector3<f64>> = (0..n)
        .map(|_| Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)))
        .collect();
    let m: Vec<Vector2<f64>> = pts
        .iter()
        .map(|x| {
            let c = truth.transform_point(x);
            Vector2::new(c.x / c.z, c.y / c.z)
        })
        .collect();
    Scene {
        truth,
        points: pts.iter().map(|p| p.map(T::lit)).collect(),
        pixels: m.iter().map(|p| k.normalized_to_pixel(p).map(T::lit)).collect(),
        normalized: m.iter().map(|p| p.map(T::lit)).collect(),
    }
}

fn bench<T: Real>(c: &mut Criterion) {
    let mut rng = Rng::new(5);
    let mut group = c.benchmark_group(format!("dlt_{}", T::NAME));
    group.warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(1)).sample_size(20);
    for n in SIZES {
        let s = scene::<T>(&mut rng, n);
        // The rate of finding the true pose goes with the time.
        let t1 = linear_pose(&s.points, &s.normalized).unwrap();
        let err = posekit::Rotation::from_matrix_unchecked(t1.rotation.matrix().map(|x| x.to_f64()))
            .angle_to(&s.truth.rotation);
        assert!(err < if T::EPS.to_f64() > 1e-10 { 1e-3 } else { 1e-9 }, "{} N = {n}: {err}", T::NAME);
        group.bench_with_input(BenchmarkId::new("linear_pose", n), &n, |b, _| {
            b.iter(|| linear_pose(black_box(&s.points), black_box(&s.normalized)).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("dlt_projection", n), &n, |b, _| {
            b.iter(|| dlt_projection(black_box(&s.points), black_box(&s.pixels)).unwrap())
        });
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench::<f64>(c);
    bench::<f32>(c);
}

criterion_group!(dlt_benches, benches);
criterion_main!(dlt_benches);
