//! criterion: POSIT and coplanar POSIT at N = 10, 100, 1000 and SoftPOSIT at 30 x 30 (points,
//! 20 % occluded and 20 % clutter, one start within 20 degrees), f64 and f32, 1 px noise.
//! `cargo bench --bench posit`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::{Vector2, Vector3};
use posekit::posit::{posit, posit_coplanar, PositOptions};
use posekit::rng::Rng;
use posekit::softposit::{softposit, workspace_len, SoftPositOptions};
use posekit::{EulerSequence, Real, Rotation, Se3};
use std::hint::black_box;
use std::time::Duration;

fn scene<T: Real>(rng: &mut Rng, n: usize, planar: bool) -> (Vec<Vector3<T>>, Vec<Vector2<T>>) {
    let r = if planar {
        Rotation::from_euler(
            EulerSequence::parse("ZYX").unwrap(),
            [rng.range(-3.0, 3.0), rng.range(-0.8, 0.8), rng.range(-0.8, 0.8)],
        )
        .unwrap()
    } else {
        rng.rotation()
    };
    let truth = Se3::new(r, Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(4.0, 8.0)));
    let pts: Vec<Vector3<f64>> = (0..n)
        .map(|_| {
            Vector3::new(
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
                if planar { 0.0 } else { rng.range(-0.5, 0.5) },
            )
        })
        .collect();
    let m: Vec<Vector2<f64>> = pts
        .iter()
        .map(|x| {
            let c = truth.transform_point(x);
            Vector2::new(c.x / c.z, c.y / c.z)
                + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) / 800.0
        })
        .collect();
    (pts.iter().map(|p| p.map(T::lit)).collect(), m.iter().map(|p| p.map(T::lit)).collect())
}

fn bench<T: Real>(c: &mut Criterion) {
    let mut rng = Rng::new(3);
    let mut g = c.benchmark_group(format!("posit_{}", T::NAME));
    g.warm_up_time(Duration::from_millis(200)).measurement_time(Duration::from_secs(1)).sample_size(20);
    let o = PositOptions::<T>::default();
    for n in [10usize, 100, 1000] {
        let (p, m) = scene::<T>(&mut rng, n, false);
        g.bench_with_input(BenchmarkId::new("posit", n), &n, |b, _| {
            b.iter(|| black_box(posit(black_box(&p), &m, &o)))
        });
        let (p, m) = scene::<T>(&mut rng, n, true);
        g.bench_with_input(BenchmarkId::new("posit_coplanar", n), &n, |b, _| {
            b.iter(|| black_box(posit_coplanar(black_box(&p), &m, &o)))
        });
    }
    // SoftPOSIT, 30 model points, 6 occluded, 6 clutter points.
    let truth = Se3::new(rng.rotation::<f64>(), Vector3::new(0.1, -0.1, 6.0));
    let model: Vec<Vector3<f64>> = (0..30)
        .map(|_| Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)))
        .collect();
    let mut image: Vec<Vector2<f64>> = model[6..]
        .iter()
        .map(|p| {
            let q = truth.transform_point(p);
            Vector2::new(q.x / q.z, q.y / q.z)
        })
        .collect();
    for _ in 0..6 {
        image.push(Vector2::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2)));
    }
    let start = Se3::new(
        Rotation::from_axis_angle(&Vector3::new(0.0, 1.0, 0.0), 0.3).unwrap() * truth.rotation,
        truth.translation,
    );
    let (model, image): (Vec<Vector3<T>>, Vec<Vector2<T>>) =
        (model.iter().map(|p| p.map(T::lit)).collect(), image.iter().map(|p| p.map(T::lit)).collect());
    let start = Se3::new(
        Rotation::from_matrix_unchecked(start.rotation.matrix().map(T::lit)),
        start.translation.map(T::lit),
    );
    let so = SoftPositOptions::<T>::default();
    let mut ws = vec![T::zero(); workspace_len(30, 30)];
    g.bench_function("softposit_30x30", |b| {
        b.iter(|| black_box(softposit(&model, &image, &[start], &so, &mut ws)))
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench::<f64>(c);
    bench::<f32>(c);
}

criterion_group!(posit_benches, benches);
criterion_main!(posit_benches);
