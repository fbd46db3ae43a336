//! The solver study of BENCHMARKS.md: the fixed-Jacobian variants' final RMS against
//! the updated-Jacobian LM optimum, and the convergence basin of every variant.
//!
//! `cargo run --release --example solver_study --features alloc` prints both tables.
//! Scenes: fx = fy = 800, points in a unit box 4-8 units away, 1 px Gaussian noise.

use posekit::camera::Intrinsics;
use posekit::nalgebra::{Vector2, Vector3};
use posekit::refine::{refine, solve_pnp, Options, Polish, PoseParametrization, Problem, Update};
use posekit::rng::Rng;
use posekit::{Rotation, Se3};

struct Scene {
    truth: Se3<f64>,
    points: Vec<Vector3<f64>>,
    obs: Vec<Vector2<f64>>,
}

fn scene(rng: &mut Rng, n: usize) -> Scene {
    let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
    let truth = Se3::new(
        rng.rotation(),
        Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(4.0, 8.0)),
    );
    let points: Vec<Vector3<f64>> = (0..n)
        .map(|_| Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)))
        .collect();
    let obs = points
        .iter()
        .map(|x| {
            let c = truth * x;
            let p = k.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z))
                + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>());
            k.pixel_to_normalized(&p)
        })
        .collect();
    Scene { truth, points, obs }
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let mut rng = Rng::new(2026);
    let lm = Options::<f64>::method("lm").unwrap();

    println!("### Fixed Jacobian against the updated-Jacobian LM optimum (1 px noise, 50 scenes per N)\n");
    println!("Each cell: median and worst final RMS / LM optimum over the scenes where the fixed iteration");
    println!("converged (within 1 %), then how many of the 50 it did not converge on.\n");
    let fixed = ["gn-fixed", "gn-fixed-pinv", "lm-fixed", "lm-fixed-eigen"];
    print!("| N |");
    for m in fixed {
        print!(" {m} |");
    }
    println!(" polished (all four) |");
    println!("|---|{}---|", "---|".repeat(fixed.len()));
    for n in [6usize, 10, 100, 1000, 10000] {
        let scenes: Vec<Scene> = (0..50).map(|_| scene(&mut rng, n)).collect();
        let best: Vec<f64> =
            scenes.iter().map(|s| solve_pnp(&Problem::pnp(&s.points, &s.obs), &lm).unwrap().rms).collect();
        print!("| {n} |");
        let mut worst_polished: f64 = 0.0;
        for m in fixed {
            let o = Options::<f64>::method(m).unwrap();
            let mut ratios = vec![];
            let mut failed = 0;
            for (s, b) in scenes.iter().zip(&best) {
                let r = solve_pnp(&Problem::pnp(&s.points, &s.obs), &o).map_or(f64::INFINITY, |x| x.rms / b);
                if r > 1.01 {
                    failed += 1;
                } else {
                    ratios.push(r);
                    let mut op = o;
                    op.polish = Polish::Always;
                    let rp = solve_pnp(&Problem::pnp(&s.points, &s.obs), &op).unwrap().rms / b;
                    worst_polished = worst_polished.max(rp);
                }
            }
            let worst = ratios.iter().cloned().fold(0.0, f64::max);
            print!(" {:.6} / {:.6}, {failed} failed |", median(ratios), worst);
        }
        println!(" {:.1e} |", worst_polished - 1.0);
    }

    println!("\n### Convergence basin (N = 100, 1 px noise, 100 scenes per cell)\n");
    println!("Start: the true pose turned by the given angle about a random axis, translation unchanged.");
    println!(
        "Each cell: how often the final rotation is within 1 degree of the LM optimum started from the truth"
    );
    println!("(the right basin), then within 0.01 degrees (the optimum itself).\n");
    let angles = [5.0f64, 10.0, 20.0, 30.0, 45.0, 60.0];
    let mut variants: Vec<(String, Options<f64>)> = posekit::method::Method::ALL
        .iter()
        .filter(|m| m.is_iterative())
        .map(|m| (m.to_string(), m.options(&Options::<f64>::default())))
        .collect();
    for (label, p, u) in [
        ("lm, Euler additive", PoseParametrization::EulerR3, Update::Additive),
        ("lm, quaternion additive", PoseParametrization::Quaternion, Update::Additive),
        ("lm, se(3) additive", PoseParametrization::Se3, Update::Additive),
        ("lm-fixed, quaternion compositional", PoseParametrization::Quaternion, Update::Compositional),
    ] {
        let mut o =
            Options::<f64>::method(if label.starts_with("lm-fixed") { "lm-fixed" } else { "lm" }).unwrap();
        o.parametrization = p;
        o.update = u;
        variants.push((label.to_string(), o));
    }
    for m in ["gn-fixed", "lm-fixed"] {
        let mut o = Options::<f64>::method(m).unwrap();
        o.polish = Polish::Always;
        variants.push((format!("{m} + polish"), o));
    }
    print!("| variant |");
    for a in angles {
        print!(" {a} deg |");
    }
    println!();
    println!("|---|{}", "---|".repeat(angles.len()));
    let scenes: Vec<Scene> = (0..100).map(|_| scene(&mut rng, 100)).collect();
    let optima: Vec<Se3<f64>> = scenes
        .iter()
        .map(|s| refine(&Problem::pnp(&s.points, &s.obs), &s.truth, &lm).unwrap().pose)
        .collect();
    let starts: Vec<Vec<Se3<f64>>> = angles
        .iter()
        .map(|a| {
            scenes
                .iter()
                .map(|s| {
                    let z = 2.0 * rng.uniform::<f64>() - 1.0;
                    let r = (1.0 - z * z).sqrt();
                    let ph = 2.0 * std::f64::consts::PI * rng.uniform::<f64>();
                    let axis = Vector3::new(r * ph.cos(), r * ph.sin(), z);
                    Se3::new(
                        Rotation::from_axis_angle(&axis, a.to_radians()).unwrap() * s.truth.rotation,
                        s.truth.translation,
                    )
                })
                .collect()
        })
        .collect();
    for (label, o) in &variants {
        print!("| {label} |");
        for st in &starts {
            let (mut basin, mut exact) = (0, 0);
            for ((s, start), opt) in scenes.iter().zip(st).zip(&optima) {
                if let Ok(sol) = refine(&Problem::pnp(&s.points, &s.obs), start, o) {
                    let e = sol.pose.rotation.angle_to(&opt.rotation).to_degrees();
                    basin += (e < 1.0) as usize;
                    exact += (e < 0.01) as usize;
                }
            }
            print!(" {basin} / {exact} % |");
        }
        println!();
    }
}
