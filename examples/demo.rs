//! Reads the bundled sample pose and prints it in every representation posekit has.
//!
//! `cargo run --release --example demo [FILE]` (default `examples/data/sample_pose.txt`).

use posekit::nalgebra::Vector3;
use posekit::rotation::euler::to_degrees;
use posekit::rotation::{FormulationVisitor, Parametrization};
use posekit::{EulerSequence, Formulation, Rotation, Se3, UnitQuaternion};
use std::process::ExitCode;

struct Show<'a>(&'a Rotation<f64>);
impl FormulationVisitor<f64> for Show<'_> {
    type Output = String;
    fn visit<P: Parametrization<f64>>(self) -> String {
        format!("{:?}", P::from_rotation(self.0).params().as_ref())
    }
}

fn main() -> ExitCode {
    let path = std::env::args().nth(1).unwrap_or_else(|| "examples/data/sample_pose.txt".into());
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{path}: {e}");
            return ExitCode::from(2);
        }
    };
    let nums: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|l| l.split_whitespace().filter_map(|x| x.parse().ok()).collect())
        .collect();
    if nums.len() != 2 || nums[0].len() != 4 || nums[1].len() != 3 {
        eprintln!("{path}: expected a line 'w x y z' and a line 'tx ty tz'");
        return ExitCode::from(2);
    }
    let q = match UnitQuaternion::try_new(nums[0][0], nums[0][1], nums[0][2], nums[0][3]) {
        Ok(q) => q,
        Err(e) => {
            eprintln!("{path}: {e}");
            return ExitCode::from(2);
        }
    };
    let pose = Se3::new(Rotation::from(q), Vector3::new(nums[1][0], nums[1][1], nums[1][2]));
    let r = pose.rotation;
    println!("camera_from_world (X_cam = R X_world + t), from {path}");
    println!("R =");
    for i in 0..3 {
        let m = r.matrix();
        println!("  [{:+.9} {:+.9} {:+.9}]", m[(i, 0)], m[(i, 1)], m[(i, 2)]);
    }
    let t = pose.translation;
    println!("t = [{:+.6} {:+.6} {:+.6}]", t.x, t.y, t.z);
    let c = pose.camera_center();
    println!("camera centre -R^T t = [{:+.6} {:+.6} {:+.6}]", c.x, c.y, c.z);
    println!("quaternion (w, x, y, z) = {:?}", r.to_quaternion().wxyz());
    let w = r.log();
    println!("rotation vector = [{:+.9} {:+.9} {:+.9}] ({:.6} deg)", w.x, w.y, w.z, w.norm().to_degrees());
    let e = r.to_euler(EulerSequence::parse("ZYX").unwrap());
    for (k, s) in e.solutions.iter().enumerate() {
        let d = to_degrees(*s);
        println!("Euler ZYX (phi, theta, psi) solution {k}: [{:+.6} {:+.6} {:+.6}] deg", d[0], d[1], d[2]);
    }
    println!("gimbal lock: {}", e.gimbal_lock);
    println!("se(3) log [v; w] = {:?}", pose.log().map(|x| x.as_slice().to_vec()).unwrap_or_default());
    println!("the paper's ten formulations:");
    for f in Formulation::ALL {
        println!("  ({:>4}) {:<48} {}", f.equation(), f.description(), f.visit(Show(&r)));
    }
    ExitCode::SUCCESS
}
