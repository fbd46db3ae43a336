//! Where the time of a whole solve from pixels goes ("profile first").
//!
//! ```text
//! cargo run --release --example profile_pnp -- nonplanar 10000      median time per call, per stage
//! cargo run --release --example profile_pnp -- planar-dist 100       the same through compare.py's lens
//! cargo run --release --example profile_pnp -- planar 1000 loop 5   only the whole solve, for 5 s (perf record)
//! cargo run --release --example profile_pnp -- planar 1000 once      one solve (callgrind, below)
//! cargo run --release --example profile_pnp -- both 1000 once        both poses of a planar target
//! POSEKIT_NO_AVX2=1 valgrind --tool=callgrind --toggle-collect='*solve_pnp_pixels*' target/release/examples/profile_pnp planar 1000 once
//! ```
//! The machine is noisy; callgrind's instruction counts are not, and tell before and after apart.
//! Under valgrind the refinement pass's AVX2 copy goes uncounted (its instructions are missing
//! from every total), so counts are taken on the baseline copy (`POSEKIT_NO_AVX2=1`; the same
//! bits).
//! The scenes are the peer comparison's (`benches/peers/compare.py`): fx = fy = 800, a unit box
//! (or the square Z = 0) 4-8 units away, 1 px Gaussian noise.

use nalgebra::{Vector2, Vector3};
use posekit::camera::{Camera, Intrinsics};
use posekit::refine::{Options, Problem};
use posekit::rng::Rng;
use posekit::solve::{normalize_pixels, solve_pnp_pixels, Method};
use posekit::Se3;
use std::hint::black_box;
use std::time::{Duration, Instant};

fn scene(
    rng: &mut Rng,
    n: usize,
    planar: bool,
    dist: bool,
) -> (Vec<Vector3<f64>>, Vec<Vector2<f64>>, Camera<f64>) {
    let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
    let cam = if dist {
        // The peer comparison's lens (compare.py DIST).
        let bc = posekit::camera::BrownConrady::new(-0.25, 0.1, 0.0, 0.0, 0.0).unwrap();
        Camera::new(k, posekit::camera::Distortion::BrownConrady(bc))
    } else {
        Camera::pinhole(k)
    };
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
    let px = pts
        .iter()
        .map(|p| {
            cam.project(&truth.transform_point(p), 0).unwrap() + Vector2::new(rng.normal(), rng.normal())
        })
        .collect();
    (pts, px, cam)
}

/// The median over `reps` calls of `f`, in microseconds.
fn median_us(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..reps)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // "planar", "nonplanar", "ransac" or "both" (a planar target, both poses:
    // solve_planar_pixels); "-dist" after it puts the lens of compare.py on the camera.
    let kind = args.first().map_or("nonplanar", |a| a.as_str());
    let dist = kind.ends_with("-dist");
    let both = kind.starts_with("both");
    let planar = kind.starts_with("planar") || both;
    let ransac = kind.starts_with("ransac");
    let n: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(1000);
    let mut rng = Rng::new(7);
    let (pts, mut px, cam) = scene(&mut rng, n, planar, dist);
    let options = Options::default();
    if ransac {
        // 30 % outliers anywhere in the image, RANSAC with a 4 px threshold.
        for q in px.iter_mut().take(n * 3 / 10) {
            *q = Vector2::new(rng.range(0.0, 640.0), rng.range(0.0, 480.0));
        }
        let ro = posekit::ransac::RansacOptions::new(4.0 / 800.0);
        let call = || posekit::solve::solve_pnp_ransac_pixels(&pts, &px, &cam, &ro, &options).unwrap();
        if args.get(2).is_some_and(|a| a == "once") {
            black_box(call());
            return;
        }
        if args.get(2).is_some_and(|a| a == "loop") {
            let end = Instant::now() + Duration::from_secs(4);
            while Instant::now() < end {
                black_box(call());
            }
            return;
        }
        let reps = (20_000 / n).clamp(20, 2_000);
        let t = median_us(reps, || {
            black_box(call());
        });
        println!("RANSAC N = {n}: {t:.1} us");
        return;
    }
    if args.get(2).is_some_and(|a| a == "passes") {
        // The time of a pass: "gn" (updated: a full pass per iteration) and "gn-fixed" with 1 and
        // 3 iterations from 3 degrees off the optimum (every step is accepted).
        let m = normalize_pixels(&cam, &px).unwrap();
        let problem = Problem::pnp(&pts, &m);
        let opt = posekit::refine::refine(
            &problem,
            &solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &options).unwrap().pose,
            &Options::method("lm").unwrap(),
        )
        .unwrap()
        .pose;
        let off = posekit::Rotation::from_rotation_vector(&Vector3::new(0.03, -0.03, 0.02)).unwrap();
        let opt = Se3::new(off * opt.rotation, opt.translation);
        for name in ["gn", "gn-fixed"] {
            let mut o = Options::method(name).unwrap();
            o.cost_tolerance = 0.0;
            o.step_tolerance = 0.0;
            let mut t = [0.0; 2];
            for (k, it) in [1usize, 3].iter().enumerate() {
                o.max_iterations = *it;
                t[k] = median_us(200, || {
                    black_box(posekit::refine::refine(&problem, black_box(&opt), &o).ok());
                });
            }
            let it = posekit::refine::refine(&problem, &opt, &o).unwrap().iterations;
            println!(
                "{name}: {:.2} us per iteration at N = {n} ({:.2} ns per point; {it} iterations)",
                (t[1] - t[0]) / 2.0,
                (t[1] - t[0]) / 2.0 / n as f64 * 1e3
            );
        }
        return;
    }
    if both {
        let call = || posekit::solve::solve_planar_pixels(&pts, &px, &cam, &options).unwrap();
        if args.get(2).is_some_and(|a| a == "once") {
            black_box(call());
            return;
        }
        let reps = (200_000 / n).clamp(50, 20_000);
        let t = median_us(reps, || {
            black_box(call());
        });
        println!("both planar poses, N = {n}: {t:.1} us");
        return;
    }
    if args.get(2).is_some_and(|a| a == "once") {
        let e = solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &options).unwrap();
        println!("iterations {}, rms {:.4} px", e.iterations, e.rms_px);
        return;
    }
    if args.get(2).is_some_and(|a| a == "loop") {
        let secs: u64 = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(5);
        let end = Instant::now() + Duration::from_secs(secs);
        let mut calls = 0u64;
        while Instant::now() < end {
            black_box(solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &options).unwrap());
            calls += 1;
        }
        println!("{calls} calls");
        return;
    }
    let reps = (200_000 / n).clamp(50, 20_000);
    let whole = median_us(reps, || {
        black_box(solve_pnp_pixels(black_box(&pts), &px, &cam, Method::Auto, &options).unwrap());
    });
    let m = normalize_pixels(&cam, &px).unwrap();
    let norm = median_us(reps, || {
        black_box(normalize_pixels(&cam, black_box(&px)).unwrap());
    });
    let e = solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &options).unwrap();
    let accept = median_us(reps, || {
        black_box(posekit::solve::accept(&cam, &e.pose, black_box(&pts), &px, &options).unwrap());
    });
    let rms = median_us(reps, || {
        black_box(posekit::solve::rms_px(&cam, &e.pose, black_box(&pts), &px));
    });
    let problem = Problem::pnp(&pts, &m).with_intrinsics(cam.intrinsics);
    let solver = if planar {
        let cands = posekit::planar::planar_pose(&pts, &m).unwrap();
        let ippe = median_us(reps, || {
            black_box(posekit::planar::planar_pose(black_box(&pts), &m).unwrap());
        });
        println!("planar_pose (homography + IPPE, both errors): {ippe:.1} us");
        median_us(reps, || {
            black_box(posekit::refine::refine(&problem, &cands[0].pose, &options).unwrap());
        })
    } else {
        let t1 = median_us(reps, || {
            black_box(posekit::dlt::linear_pose(black_box(&pts), &m).unwrap());
        });
        println!("linear T1: {t1:.1} us");
        median_us(reps, || {
            black_box(posekit::refine::solve_pnp(&problem, &options).unwrap());
        })
    };
    println!("{} N = {n}: whole {whole:.1} us; normalize_pixels {norm:.1}; accept {accept:.1} (rms_px {rms:.1}); solver {solver:.1} (iterations {})",
        if planar { "planar" } else { "non-planar" }, e.iterations);
}
