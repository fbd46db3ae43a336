//! criterion: P3P per call, EPnP for N = 10, 100, 1000, and P3P-RANSAC with 30 % outliers for
//! N = 100 and 1000 (4 px threshold, final refinement by the patent's solver included), f64
//! and f32, on the issues' scenes (fx = fy = 800, unit box 4-8 units away, 1 px noise).
//! Beside the times, `target/criterion/ransac_accuracy.jsonl` gets the success rate (rotation
//! error under 1 degree) and median rotation error over the same scenes.
//!
//! `cargo bench --bench ransac`; `python3 scripts/bench_table.py ransac` prints the table.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::{Vector2, Vector3};
use posekit::camera::Intrinsics;
use posekit::epnp::epnp;
use posekit::p3p::p3p;
use posekit::ransac::{solve_pnp_ransac, RansacOptions};
use posekit::refine::Options;
use posekit::rng::Rng;
use posekit::{Real, Rotation, Se3};
use std::hint::black_box;
use std::io::Write;
use std::time::Duration;

const SCENES: usize = 16;

struct Scene<T> {
    truth: Se3<f64>,
    points: Vec<Vector3<T>>,
    normalized: Vec<Vector2<T>>,
}

fn scene<T: Real>(rng: &mut Rng, n: usize, noise: f64, outliers: f64) -> Scene<T> {
    let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
    let truth = Se3::new(
        rng.rotation(),
        Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(4.0, 8.0)),
    );
    let pts: Vec<Vector3<f64>> = (0..n)
        .map(|_| Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)))
        .collect();
    let bad = (outliers * n as f64) as usize;
    let m: Vec<Vector2<f64>> = pts
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let p = if i < bad {
                Vector2::new(rng.range(0.0, 640.0), rng.range(0.0, 480.0))
            } else {
                let c = truth.transform_point(x);
                k.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z))
                    + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * noise
            };
            k.pixel_to_normalized(&p)
        })
        .collect();
    Scene {
        truth,
        points: pts.iter().map(|p| p.map(T::lit)).collect(),
        normalized: m.iter().map(|p| p.map(T::lit)).collect(),
    }
}

fn rot_err<T: Real>(p: &Se3<T>, truth: &Se3<f64>) -> f64 {
    Rotation::from_matrix_unchecked(p.rotation.matrix().map(|x| x.to_f64()))
        .angle_to(&truth.rotation)
        .to_degrees()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    if v.is_empty() {
        f64::NAN
    } else {
        v[v.len() / 2]
    }
}

fn bench<T: Real>(c: &mut Criterion, acc: &mut std::fs::File) {
    let mut rng = Rng::new(11);
    let mut group = c.benchmark_group(format!("ransac_{}", T::NAME));
    group.warm_up_time(Duration::from_millis(200)).measurement_time(Duration::from_secs(1)).sample_size(20);
    // P3P on noise-free triples.
    let triples: Vec<Scene<T>> = (0..SCENES).map(|_| scene(&mut rng, 3, 0.0, 0.0)).collect();
    let found = triples
        .iter()
        .filter(|s| {
            let w = [s.points[0], s.points[1], s.points[2]];
            let r = [
                s.normalized[0].push(T::one()),
                s.normalized[1].push(T::one()),
                s.normalized[2].push(T::one()),
            ];
            p3p(&w, &r).as_slice().iter().any(|p| rot_err(p, &s.truth) < 1e-2)
        })
        .count();
    writeln!(
        acc,
        "{{\"type\": \"{}\", \"bench\": \"p3p\", \"n\": 3, \"success\": {found}, \"scenes\": {SCENES}}}",
        T::NAME
    )
    .unwrap();
    let mut k = 0;
    group.bench_function("p3p", |b| {
        b.iter(|| {
            k = (k + 1) % SCENES;
            let s = &triples[k];
            let w = [s.points[0], s.points[1], s.points[2]];
            let r = [
                s.normalized[0].push(T::one()),
                s.normalized[1].push(T::one()),
                s.normalized[2].push(T::one()),
            ];
            black_box(p3p(black_box(&w), black_box(&r)))
        })
    });
    for n in [10usize, 100, 1000] {
        let scenes: Vec<Scene<T>> = (0..SCENES).map(|_| scene(&mut rng, n, 1.0, 0.0)).collect();
        let errs: Vec<f64> = scenes
            .iter()
            .filter_map(|s| epnp(&s.points, &s.normalized).ok().map(|p| rot_err(&p, &s.truth)))
            .collect();
        let ok = errs.iter().filter(|e| **e < 1.0).count();
        writeln!(acc, "{{\"type\": \"{}\", \"bench\": \"epnp\", \"n\": {n}, \"success\": {ok}, \"scenes\": {SCENES}, \"median_rotation_error_deg\": {}}}", T::NAME, median(errs)).unwrap();
        let mut k = 0;
        group.bench_with_input(BenchmarkId::new("epnp", n), &n, |b, _| {
            b.iter(|| {
                k = (k + 1) % SCENES;
                black_box(epnp(black_box(&scenes[k].points), &scenes[k].normalized))
            })
        });
    }
    for n in [100usize, 1000] {
        let scenes: Vec<Scene<T>> = (0..SCENES).map(|_| scene(&mut rng, n, 1.0, 0.3)).collect();
        let o = RansacOptions::new(T::lit(4.0 / 800.0));
        let r = Options::default();
        let errs: Vec<f64> = scenes
            .iter()
            .filter_map(|s| {
                solve_pnp_ransac(&s.points, &s.normalized, &o, &r)
                    .ok()
                    .map(|(sol, _)| rot_err(&sol.pose, &s.truth))
            })
            .collect();
        let ok = errs.iter().filter(|e| **e < 1.0).count();
        writeln!(acc, "{{\"type\": \"{}\", \"bench\": \"ransac30\", \"n\": {n}, \"success\": {ok}, \"scenes\": {SCENES}, \"median_rotation_error_deg\": {}}}", T::NAME, median(errs)).unwrap();
        let mut k = 0;
        group.bench_with_input(BenchmarkId::new("ransac30", n), &n, |b, _| {
            b.iter(|| {
                k = (k + 1) % SCENES;
                black_box(solve_pnp_ransac(black_box(&scenes[k].points), &scenes[k].normalized, &o, &r))
            })
        });
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    std::fs::create_dir_all("target/criterion").unwrap();
    let mut acc = std::fs::File::create("target/criterion/ransac_accuracy.jsonl").unwrap();
    bench::<f64>(c, &mut acc);
    bench::<f32>(c, &mut acc);
}

criterion_group!(ransac_benches, benches);
criterion_main!(ransac_benches);
