//! The rotation toolkit: uniform random rotations, the means of 1000 rotations, one
//! Jacobian of each kind (SO(3) and SE(3), left convention; the right ones are the same
//! expressions transposed or conjugated), Wahba's problem, slerp and the spline. f64 and f32.
//!
//! `cargo bench --bench toolkit` (add `-- --quick` for a fast pass);
//! `python3 scripts/bench_table.py toolkit` prints BENCHMARKS.md's table. scipy is measured
//! against the Python wheel by `benches/peers/toolkit.py`.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Vector3, Vector6};
use posekit::lie::{self, Side};
use posekit::register::align_vectors;
use posekit::rng::Rng;
use posekit::rotation::interp::catmull_rom;
use posekit::rotation::mean::{chordal_mean, geodesic_mean};
use posekit::{Real, Rotation, Se3};
use std::hint::black_box;
use std::time::Duration;

fn toolkit<T: Real>(c: &mut Criterion) {
    let name = T::NAME;
    let mut g = c.benchmark_group(format!("toolkit_{name}"));
    g.warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2));

    let mut rng = Rng::new(1);
    g.bench_function("random_rotation", |b| b.iter(|| black_box(rng.rotation::<T>())));

    // 1000 rotations within about 30 degrees of a centre (a tracker's pose samples).
    let mut rng = Rng::new(2);
    let centre: Rotation<T> = rng.rotation();
    let spread = T::lit(0.3);
    let rs: Vec<Rotation<T>> = (0..1000)
        .map(|_| {
            let w = Vector3::new(rng.normal::<T>(), rng.normal(), rng.normal()) * spread;
            centre * Rotation::from_rotation_vector(&w).unwrap()
        })
        .collect();
    let weights: Vec<T> = (0..1000).map(|_| rng.range(T::lit(0.5), T::lit(1.5))).collect();
    g.bench_function("chordal_mean_1000", |b| {
        b.iter(|| chordal_mean(black_box(&rs), Some(&weights)).unwrap())
    });
    g.bench_function("geodesic_mean_1000", |b| {
        b.iter(|| geodesic_mean(black_box(&rs), Some(&weights)).unwrap())
    });

    let w = Vector3::new(0.3, -0.7, 1.1).map(T::lit);
    let r = Rotation::from_rotation_vector(&w).unwrap();
    let r2 = Rotation::from_rotation_vector(&Vector3::new(-0.2, 0.4, 0.1).map(T::lit)).unwrap();
    let p = Vector3::new(0.5, -1.0, 2.0).map(T::lit);
    let xi = Vector6::new(0.5, -1.0, 2.0, 0.3, -0.7, 1.1).map(T::lit);
    let t = Se3::exp(&xi).unwrap();
    let t2 = Se3::new(r2, Vector3::new(1.0, 2.0, 3.0).map(T::lit));
    let l = Side::Left;
    g.bench_function("so3_exp_jacobian", |b| b.iter(|| lie::so3_exp_jacobian(black_box(&w), l).unwrap()));
    g.bench_function("so3_log_jacobian", |b| b.iter(|| lie::so3_log_jacobian(black_box(&r), l).unwrap()));
    g.bench_function("so3_act_jacobians", |b| {
        b.iter(|| lie::so3_act_jacobians(black_box(&r), &p, l).unwrap())
    });
    g.bench_function("so3_compose_jacobians", |b| {
        b.iter(|| lie::so3_compose_jacobians(black_box(&r), &r2, l))
    });
    g.bench_function("so3_inverse_jacobian", |b| b.iter(|| lie::so3_inverse_jacobian(black_box(&r), l)));
    g.bench_function("se3_exp_jacobian", |b| b.iter(|| lie::se3_exp_jacobian(black_box(&xi), l).unwrap()));
    g.bench_function("se3_log_jacobian", |b| b.iter(|| lie::se3_log_jacobian(black_box(&t), l).unwrap()));
    g.bench_function("se3_act_jacobians", |b| {
        b.iter(|| lie::se3_act_jacobians(black_box(&t), &p, l).unwrap())
    });
    g.bench_function("se3_compose_jacobians", |b| {
        b.iter(|| lie::se3_compose_jacobians(black_box(&t), &t2, l).unwrap())
    });
    g.bench_function("se3_inverse_jacobian", |b| {
        b.iter(|| lie::se3_inverse_jacobian(black_box(&t), l).unwrap())
    });

    // Wahba with 100 direction pairs; slerp, nlerp and the spline for one evaluation.
    let mut rng = Rng::new(3);
    let bs: Vec<Vector3<T>> =
        (0..100).map(|_| Vector3::new(rng.normal::<T>(), rng.normal(), rng.normal())).collect();
    let as_: Vec<Vector3<T>> = bs.iter().map(|v| centre * v).collect();
    g.bench_function("align_vectors_100", |b| b.iter(|| align_vectors(black_box(&as_), &bs, None).unwrap()));
    let half = T::lit(0.37);
    g.bench_function("slerp", |b| b.iter(|| black_box(&r).slerp(&r2, half).unwrap()));
    g.bench_function("nlerp", |b| b.iter(|| black_box(&r).nlerp(&r2, half).unwrap()));
    let keys = &rs[..8];
    g.bench_function("catmull_rom", |b| b.iter(|| catmull_rom(black_box(keys), T::lit(3.37)).unwrap()));
    g.finish();
}

fn benches(c: &mut Criterion) {
    toolkit::<f64>(c);
    toolkit::<f32>(c);
}

criterion_group!(toolkit_benches, benches);
criterion_main!(toolkit_benches);
