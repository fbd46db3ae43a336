//! The study behind `Options::linear_points` and the small-N statistical stop (issue 19): 300
//! scenes of N points (the peer comparison's box, 1 px noise), solved from pixels with `T1`
//! from at most `LP` points; prints the iterations summed over the scenes, the median rotation
//! and translation errors and the failures. The instruction counts quoted in the docs are
//! callgrind's over this run:
//!
//! ```text
//! cargo run --release --example start_study -- 100 32            non-planar, N = 100, LP = 32
//! cargo run --release --example start_study -- 1000 128 planar   a planar target
//! POSEKIT_NO_AVX2=1 valgrind --tool=callgrind --toggle-collect='*solve_pnp_pixels*' \
//!     target/release/examples/start_study 100 32
//! ```

use posekit::camera::{Camera, Intrinsics};
use posekit::nalgebra::{Vector2, Vector3};
use posekit::refine::Options;
use posekit::rng::Rng;
use posekit::solve::{solve_pnp_pixels, Method};
use posekit::Se3;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().and_then(|a| a.parse().ok()).unwrap_or(100);
    let mut options = Options::default();
    if let Some(lp) = args.get(1).and_then(|a| a.parse().ok()) {
        options.linear_points = lp;
    }
    let planar = args.get(2).is_some_and(|a| a == "planar");
    let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
    let mut rng = Rng::new(7);
    let (mut iterations, mut rot, mut tra, mut fails) = (0, vec![], vec![], 0);
    for _ in 0..300 {
        let truth = Se3::new(
            rng.rotation(),
            Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(4.0, 8.0)),
        );
        let pts: Vec<Vector3<f64>> = (0..n)
            .map(|_| {
                let z = if planar { 0.0 } else { rng.range(-0.5, 0.5) };
                Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), z)
            })
            .collect();
        let px: Vec<Vector2<f64>> = pts
            .iter()
            .map(|p| {
                cam.project(&truth.transform_point(p), 0).unwrap() + Vector2::new(rng.normal(), rng.normal())
            })
            .collect();
        match solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &options) {
            Ok(e) => {
                iterations += e.iterations;
                rot.push(e.pose.rotation.angle_to(&truth.rotation).to_degrees());
                tra.push((e.pose.translation - truth.translation).norm() / truth.translation.norm());
            }
            Err(_) => fails += 1,
        }
    }
    println!(
        "N = {n}, linear_points = {}{}: iterations {iterations}, median rotation {:.6} deg, translation {:.4e}, failures {fails}",
        options.linear_points,
        if planar { ", planar" } else { "" },
        median(rot),
        median(tra)
    );
}
