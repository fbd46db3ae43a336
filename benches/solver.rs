//! criterion: the patent's solver, every variant, N = 6, 10, 100, 1000, 10000, f64 and f32,
//! on scenes with 1 px noise (fx = fy = 800, points in a unit box 4-8 units away).
//!
//! - `solve/<method>/<N>`: a whole solve, the linear T1 included, cycling through 16 scenes;
//!   `solve/auto-pixels/<N>` the default solve from the pixels (`solve_pnp_pixels`: the
//!   normalization, the planarity test and the acceptance test included);
//! - `iter/<method>/<k>/<N>`: a refinement from a start 3 degrees off with exactly k = 1 and
//!   k = 6 iterations (all tolerances 0); one iteration costs `(t6 - t1) / 5`;
//! - beside the times, `target/criterion/solver_accuracy.jsonl` receives each method's median
//!   rotation error against the truth, its failure count (final RMS more than 1 % above the
//!   updated-LM optimum) and the median ratio to that optimum, over the same 16 scenes.
//!
//! `cargo bench --bench solver`; `python3 scripts/bench_table.py solver` prints the tables.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::{Vector2, Vector3};
use posekit::camera::{Camera, Intrinsics};
use posekit::method::Method;
use posekit::refine::{refine_in, solve_pnp_in, workspace_len, Options, Polish, Problem};
use posekit::rng::Rng;
use posekit::solve::solve_pnp_pixels;
use posekit::{Real, Rotation, Se3};
use std::hint::black_box;
use std::io::Write;
use std::time::Duration;

const SIZES: [usize; 5] = [6, 10, 100, 1000, 10000];
const SCENES: usize = 16;

struct Scene<T> {
    truth: Se3<f64>,
    points: Vec<Vector3<T>>,
    normalized: Vec<Vector2<T>>,
    pixels: Vec<Vector2<T>>,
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
            let p = k.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z))
                + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>());
            k.pixel_to_normalized(&p)
        })
        .collect();
    Scene {
        truth,
        points: pts.iter().map(|p| p.map(T::lit)).collect(),
        normalized: m.iter().map(|p| p.map(T::lit)).collect(),
        pixels: m.iter().map(|p| k.normalized_to_pixel(p).map(T::lit)).collect(),
    }
}

/// The benchmarked variants: the contract's six methods, and two with the polish.
fn methods<T: Real>() -> Vec<(String, Options<T>)> {
    let mut v: Vec<(String, Options<T>)> = posekit::method::Method::ALL
        .iter()
        .filter(|m| m.is_iterative())
        .map(|m| {
            let mut base = Options::default();
            base.max_iterations = 50;
            let o = m.options(&base);
            (m.to_string(), o)
        })
        .collect();
    for base in ["gn-fixed-pinv", "lm-fixed"] {
        let mut o = Options::<T>::method(base).unwrap();
        o.polish = Polish::Always;
        v.push((format!("{base}+polish"), o));
    }
    v
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn rotation_error<T: Real>(est: &Se3<T>, truth: &Se3<f64>) -> f64 {
    Rotation::from_matrix_unchecked(est.rotation.matrix().map(|x| x.to_f64()))
        .angle_to(&truth.rotation)
        .to_degrees()
}

fn bench<T: Real>(c: &mut Criterion, accuracy: &mut std::fs::File) {
    let mut rng = Rng::new(9);
    for n in SIZES {
        let scenes: Vec<Scene<T>> = (0..SCENES).map(|_| scene(&mut rng, n)).collect();
        let problems: Vec<Problem<'_, T>> =
            scenes.iter().map(|s| Problem::pnp(&s.points, &s.normalized)).collect();
        let lm = Options::<T>::method("lm").unwrap();
        let optimum: Vec<f64> = problems
            .iter()
            .map(|p| solve_pnp_in(p, &lm, &mut []).map_or(f64::NAN, |s| s.rms.to_f64()))
            .collect();
        let mut group = c.benchmark_group(format!("solver_{}", T::NAME));
        group
            .warm_up_time(Duration::from_millis(200))
            .measurement_time(Duration::from_secs(1))
            .sample_size(20);
        for (name, o) in methods::<T>() {
            let len = problems.iter().map(|p| workspace_len(p, &o)).max().unwrap_or(0);
            let mut ws = vec![T::zero(); len];
            // Accuracy on the same scenes (not timed).
            let (mut errs, mut ratios, mut failures) = (vec![], vec![], 0);
            for ((p, s), best) in problems.iter().zip(&scenes).zip(&optimum) {
                match solve_pnp_in(p, &o, &mut ws) {
                    Ok(sol) => {
                        errs.push(rotation_error(&sol.pose, &s.truth));
                        let r = sol.rms.to_f64() / best;
                        ratios.push(r);
                        if r > 1.01 {
                            failures += 1;
                        }
                    }
                    Err(_) => failures += 1,
                }
            }
            writeln!(
                accuracy,
                "{{\"type\": \"{}\", \"method\": \"{name}\", \"n\": {n}, \"median_rotation_error_deg\": {}, \"failures\": {failures}, \"scenes\": {SCENES}, \"median_rms_ratio\": {}}}",
                T::NAME,
                median(errs),
                median(ratios)
            )
            .unwrap();
            let mut k = 0;
            group.bench_with_input(BenchmarkId::new(format!("solve/{name}"), n), &n, |b, _| {
                b.iter(|| {
                    k = (k + 1) % SCENES;
                    let _ = black_box(solve_pnp_in(black_box(&problems[k]), &o, &mut ws));
                })
            });
            if name.contains('+') || name == "auto" {
                continue;
            }
            // Exactly 1 and 6 iterations from 3 degrees off: the per-iteration cost.
            let s0 = &scenes[0];
            let start = Se3::new(
                Rotation::from_axis_angle(
                    &Vector3::new(T::lit(0.3), T::lit(-0.5), T::lit(0.8)),
                    T::lit(3f64.to_radians()),
                )
                .unwrap()
                    * Rotation::from_matrix_unchecked(s0.truth.rotation.matrix().map(T::lit)),
                s0.truth.translation.map(T::lit) * T::lit(1.03),
            );
            for iters in [1usize, 6] {
                let mut oi = o;
                oi.max_iterations = iters;
                oi.step_tolerance = T::zero();
                oi.cost_tolerance = T::zero();
                let check = refine_in(&problems[0], &start, &oi, &mut ws).unwrap();
                if check.iterations != iters {
                    eprintln!(
                        "{} {name} N = {n}: stopped after {} of {iters} iterations ({:?})",
                        T::NAME,
                        check.iterations,
                        check.termination
                    );
                }
                group.bench_with_input(BenchmarkId::new(format!("iter/{name}/{iters}"), n), &n, |b, _| {
                    b.iter(|| black_box(refine_in(black_box(&problems[0]), &start, &oi, &mut ws)))
                });
            }
        }
        // The default solve from pixels, as a user calls it.
        let cam = Camera::pinhole(
            Intrinsics::new(T::lit(800.0), T::lit(800.0), T::lit(320.0), T::lit(240.0)).unwrap(),
        );
        let o = Options::<T>::default();
        let errs: Vec<f64> = scenes
            .iter()
            .filter_map(|s| solve_pnp_pixels(&s.points, &s.pixels, &cam, Method::Auto, &o).ok())
            .zip(&scenes)
            .map(|(e, s)| rotation_error(&e.pose, &s.truth))
            .collect();
        let failures = SCENES - errs.len();
        writeln!(
            accuracy,
            "{{\"type\": \"{}\", \"method\": \"auto-pixels\", \"n\": {n}, \"median_rotation_error_deg\": {}, \"failures\": {failures}, \"scenes\": {SCENES}}}",
            T::NAME,
            median(errs)
        )
        .unwrap();
        let mut k = 0;
        group.bench_with_input(BenchmarkId::new("solve/auto-pixels", n), &n, |b, _| {
            b.iter(|| {
                k = (k + 1) % SCENES;
                let s = &scenes[k];
                let _ = black_box(solve_pnp_pixels(black_box(&s.points), &s.pixels, &cam, Method::Auto, &o));
            })
        });
        group.finish();
    }
}

fn benches(c: &mut Criterion) {
    std::fs::create_dir_all("target/criterion").unwrap();
    let mut accuracy = std::fs::File::create("target/criterion/solver_accuracy.jsonl").unwrap();
    bench::<f64>(c, &mut accuracy);
    bench::<f32>(c, &mut accuracy);
}

criterion_group!(solver_benches, benches);
criterion_main!(solver_benches);
