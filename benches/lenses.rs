//! criterion: projection and undistortion per point for every lens model (issue 21), f64 and
//! f32: 1000 camera-frame points up to 45 degrees off axis projected, and their pixels
//! undistorted back to the normalized plane (Newton to 1e-10 px in f64). The time per element
//! is the time per point; `normalize` is the pixel path's batch (`solve::normalize_pixels`, the
//! lenses in lanes). `cargo bench --bench lenses --features alloc`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use posekit::camera::{Camera, Distortion, DistortionModel, Intrinsics};
use posekit::nalgebra::{Vector2, Vector3};
use posekit::Real;
use std::hint::black_box;

const FULL: [f64; 14] =
    [-0.28, 0.07, 0.0018, -0.0003, 0.05, 0.12, -0.02, 0.01, 0.002, -0.0004, -0.0015, 0.0003, 0.01, -0.015];

/// Every model with the coefficient magnitudes of real calibrations.
fn lenses<T: Real>() -> Vec<(&'static str, Distortion<T>)> {
    let d = |m: DistortionModel, c: &[f64]| {
        Distortion::from_coefficients(m, &c.iter().map(|x| T::lit(*x)).collect::<Vec<T>>()).unwrap()
    };
    vec![
        ("pinhole", Distortion::None),
        ("brown-5", d(DistortionModel::Brown, &FULL[..5])),
        ("rational-8", d(DistortionModel::Brown, &FULL[..8])),
        ("full-14", d(DistortionModel::Brown, &FULL)),
        ("fisheye", d(DistortionModel::Fisheye, &[-0.012, 0.021, -0.0043, 0.0011])),
        ("polynomial-3", d(DistortionModel::Polynomial, &[2e-4, -3e-7, 1e-10])),
    ]
}

fn bench<T: Real>(c: &mut Criterion, scalar: &str) {
    let k = Intrinsics::new(T::lit(536.0), T::lit(536.0), T::lit(342.0), T::lit(235.0)).unwrap();
    let points: Vec<Vector3<T>> = (0..1000)
        .map(|i| {
            let f = i as f64;
            let (a, r) = (f * 2.399963, 0.9 * (f / 1000.0).sqrt());
            Vector3::new(T::lit(r * a.cos()), T::lit(r * a.sin()), T::lit(1.0))
        })
        .collect();
    let mut g = c.benchmark_group(format!("lenses_{scalar}"));
    g.throughput(Throughput::Elements(points.len() as u64));
    for (name, d) in lenses::<T>() {
        let cam = Camera::new(k, d);
        let pixels: Vec<Vector2<T>> = points.iter().map(|p| cam.project(p, 0).unwrap()).collect();
        g.bench_with_input(BenchmarkId::new("project", name), &cam, |b, cam| {
            b.iter(|| {
                let mut s = T::zero();
                for p in black_box(&points) {
                    s += cam.project(p, 0).unwrap().x;
                }
                s
            })
        });
        g.bench_with_input(BenchmarkId::new("normalize", name), &cam, |b, cam| {
            b.iter(|| posekit::solve::normalize_pixels(cam, black_box(&pixels)).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("undistort", name), &cam, |b, cam| {
            b.iter(|| {
                let mut s = T::zero();
                for p in black_box(&pixels) {
                    s += cam.unproject(p).unwrap().x;
                }
                s
            })
        });
    }
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench::<f64>(c, "f64");
    bench::<f32>(c, "f32");
}

criterion_group!(lens_benches, benches);
criterion_main!(lens_benches);
