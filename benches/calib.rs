//! criterion: Zhang calibration (k1, k2, no skew) on synthetic boards, 10 views x 54 points and
//! 40 views x 100 points, and on the real corner sets of ../shared/data (Zhang 5 x 256, OpenCV's
//! 13 x 54, Bouguet's 20 x 156) when present ($POSEKIT_DATA overrides the path).
//! `cargo bench --bench calib --features alloc`.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Vector2, Vector3};
use posekit::calib::{calibrate, CalibrationOptions, View};
use posekit::camera::Intrinsics;
use posekit::rng::Rng;
use posekit::{Rotation, Se3};
use std::hint::black_box;
use std::time::Duration;

type Pair = (Vec<Vector2<f64>>, Vec<Vector2<f64>>);
type Set = Vec<Pair>;

fn synthetic(rng: &mut Rng, views: usize, cols: usize, rows: usize) -> Set {
    let k = Intrinsics::new(800.0, 790.0, 320.0, 240.0).unwrap();
    let grid: Vec<Vector2<f64>> =
        (0..cols * rows).map(|i| Vector2::new((i % cols) as f64, (i / cols) as f64)).collect();
    (0..views)
        .map(|_| {
            let axis = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-0.2, 0.2));
            let r = Rotation::from_axis_angle(&axis, rng.range(0.2, 0.6)).unwrap();
            let t = Vector3::new(-(cols as f64) / 2.0, -(rows as f64) / 2.0, 2.0 * cols as f64);
            let pose = Se3::new(r, t);
            let im = grid
                .iter()
                .map(|g| {
                    let c = pose.transform_point(&Vector3::new(g.x, g.y, 0.0));
                    let mut x = Vector2::new(c.x / c.z, c.y / c.z);
                    let r2 = x.norm_squared();
                    x *= 1.0 - 0.2 * r2 + 0.05 * r2 * r2;
                    k.normalized_to_pixel(&x) + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * 0.3
                })
                .collect();
            (grid.clone(), im)
        })
        .collect()
}

#[path = "../tests/support/data.rs"]
mod data;

/// A real corner set (absent: `None`, the benchmark skips it).
fn real(file: &str) -> Option<Set> {
    let (name, csv) = file.split_once('/')?;
    let views = data::corner_views(&data::dataset_path(name).join(csv))?;
    Some(views.into_iter().map(|(_, o, i)| (o, i)).collect())
}

fn bench(c: &mut Criterion) {
    let mut rng = Rng::new(5);
    let mut g = c.benchmark_group("calib_f64");
    g.warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2)).sample_size(20);
    let o = CalibrationOptions::default();
    let mut sets: Vec<(String, Set)> = vec![
        ("synthetic_10x54".into(), synthetic(&mut rng, 10, 9, 6)),
        ("synthetic_40x100".into(), synthetic(&mut rng, 40, 10, 10)),
    ];
    for (name, file) in [
        ("zhang_5x256", "zhang/corners.csv"),
        ("opencv_13x54", "opencv_left/corners.csv"),
        ("bouguet_20x156", "bouguet/corners_opencv_sb.csv"),
    ] {
        match real(file) {
            Some(s) => sets.push((name.into(), s)),
            None => eprintln!("{name}: data not found, skipped"),
        }
    }
    for (name, set) in &sets {
        let views: Vec<View<f64>> = set.iter().map(|(o, i)| View { object: o, image: i }).collect();
        let r = calibrate(&views, &o).unwrap();
        eprintln!(
            "{name}: RMS {:.6} px, fx {:.4}, {} iterations",
            r.rms_px, r.camera.intrinsics.fx, r.iterations
        );
        g.bench_function(name.as_str(), |b| b.iter(|| black_box(calibrate(black_box(&views), &o))));
    }
    g.finish();
}

criterion_group!(calib_benches, bench);
criterion_main!(calib_benches);
