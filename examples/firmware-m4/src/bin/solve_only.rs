//! The smallest useful firmware: undistortion and the whole solve (`T1` and the fixed-Jacobian
//! refinement, f32) on the embedded scene's inliers, nothing else; no number formatting, so its
//! size is the solver's (BENCHMARKS.md's code-size table). Exits 0 when the pose is within
//! 0.5 degrees of the truth.
#![no_std]
#![no_main]

use core::hint::black_box;
use cortex_m_rt::entry;
use panic_semihosting as _;
use posekit::nalgebra::{Vector2, Vector3};
use posekit::refine::{solve_pnp_in, Options, Problem};
use posekit_firmware_m4 as fw;

const N: usize = fw::scene::WORLD.len() - fw::scene::OUTLIERS.len();

fn solve() -> posekit::Result<bool> {
    let camera = fw::camera()?;
    let (world, pixels) = (black_box(fw::world::<f32>()), black_box(fw::pixels::<f32>()));
    let mut w = [Vector3::zeros(); N];
    let mut m = [Vector2::zeros(); N];
    for (k, i) in (0..world.len()).filter(|&i| !fw::is_outlier(i)).enumerate() {
        w[k] = world[i];
        m[k] = camera.unproject(&pixels[i])?;
    }
    let mut workspace = [0.0f32; 12 * N];
    let s = solve_pnp_in(&Problem::pnp(&w, &m), &Options::default(), &mut workspace)?;
    Ok(s.pose.rotation.angle_to(&fw::truth()?.rotation) < 0.5f32.to_radians())
}

#[entry]
fn main() -> ! {
    fw::exit(solve().unwrap_or(false))
}
