//! The parametrization paper's experiment 1 (fig. 1): 5000 random rotations, each applied to
//! a random cloud of N points, for every formulation, N from 10 to 10000, f64 and f32.
//!
//! The rotations are drawn uniformly (Shoemake) and converted to each formulation's
//! parameters before timing, as the paper draws axis-angle parameters and translates them.
//! What is timed is what the paper times: for each of the 5000 parameter sets, the
//! formulation turns the whole cloud by its own formula (the matrix formulations build
//! their matrix once per rotation).
//!
//! `cargo bench --bench rotations` (add `-- --quick` for a fast pass);
//! `python3 scripts/bench_table.py rotations` prints BENCHMARKS.md's table.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use nalgebra::Vector3;
use posekit::rotation::{FormulationVisitor, Parametrization};
use posekit::{Formulation, Real, Rotation};
use std::hint::black_box;
use std::time::Duration;

const ROTATIONS: usize = 5000;
const SIZES: [usize; 4] = [10, 100, 1000, 10000];

/// A small deterministic generator for the bench inputs (splitmix64).
struct Mix(u64);
impl Mix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

struct Bench<'a, 'c, T: Real> {
    group: &'a mut criterion::BenchmarkGroup<'c, criterion::measurement::WallTime>,
    rotations: &'a [Rotation<T>],
    cloud: &'a [Vector3<T>],
    n: usize,
    name: String,
}

impl<T: Real> FormulationVisitor<T> for Bench<'_, '_, T> {
    type Output = ();
    fn visit<P: Parametrization<T>>(self) {
        let params: Vec<P> = self.rotations.iter().map(P::from_rotation).collect();
        let mut out = vec![Vector3::zeros(); self.cloud.len()];
        self.group.bench_with_input(BenchmarkId::new(self.name, self.n), &self.n, |b, _| {
            b.iter(|| {
                for f in &params {
                    f.rotate_cloud(black_box(self.cloud), &mut out).unwrap();
                    black_box(&out);
                }
            })
        });
    }
}

fn experiment1<T: Real>(c: &mut Criterion) {
    let mut rng = Mix(1);
    let rotations: Vec<Rotation<T>> = (0..ROTATIONS)
        .map(|_| Rotation::from_uniform(T::lit(rng.next()), T::lit(rng.next()), T::lit(rng.next())))
        .collect();
    for n in SIZES {
        let cloud: Vec<Vector3<T>> = (0..n)
            .map(|_| Vector3::new(rng.next(), rng.next(), rng.next()).map(|x| T::lit(2.0 * x - 1.0)))
            .collect();
        let mut group = c.benchmark_group(format!("paper_fig1_{}", T::NAME));
        group.throughput(Throughput::Elements((ROTATIONS * n) as u64));
        group.sample_size(10);
        group.warm_up_time(Duration::from_millis(300));
        group.measurement_time(Duration::from_secs(if n >= 1000 { 3 } else { 1 }));
        for f in Formulation::ALL {
            let name = format!("eq{}", f.equation());
            f.visit(Bench { group: &mut group, rotations: &rotations, cloud: &cloud, n, name });
        }
        group.finish();
    }
}

fn benches(c: &mut Criterion) {
    experiment1::<f64>(c);
    experiment1::<f32>(c);
}

criterion_group!(rotation_benches, benches);
criterion_main!(rotation_benches);
