//! The per-frame pipeline of an AR firmware, in f32 with no allocator, on the embedded scene:
//! pixels to normalized points (Brown-Conrady undistortion), then
//! 1. the inliers alone: the patent's linear `T1` and the fixed-Jacobian refinement
//!    (`solve_pnp_in`, the `auto` method);
//! 2. every point, 30 % of them outliers: P3P RANSAC with fixed-Jacobian refits, then the
//!    solver on the consensus set.
//!
//! Prints each pose and its error against the scene's ground truth over semihosting, and exits
//! with status 0 when both are within the bounds below, 1 otherwise.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::hprintln;
use panic_semihosting as _;
use posekit::nalgebra::Vector2;
use posekit::ransac::{ransac_options_px, solve_pnp_ransac_in, DEFAULT_RANSAC_THRESHOLD_PX};
use posekit::refine::{solve_pnp_in, Options, Problem};
use posekit::{Real, Se3};
use posekit_firmware_m4 as fw;
use posekit_firmware_m4::kernels::pose_error;

const N: usize = fw::scene::WORLD.len();
const INLIERS: usize = N - fw::scene::OUTLIERS.len();

/// Bounds for 0.5 px of noise: BENCHMARKS.md's f32 accuracy table (200 scenes like this one)
/// has a median rotation error of 0.25 degrees at N = 20 and 0.11 at N = 100, 95th percentiles
/// 0.49 and 0.20; this fixed scene (42 inliers) gives 0.14 degrees and 0.14 % of the distance.
/// The scene is fixed, so the bounds fail a broken pipeline, never an unlucky draw.
const MAX_ROTATION_DEG: f32 = 0.5;
const MAX_TRANSLATION_REL: f32 = 0.02;

fn report(label: &str, pose: &Se3<f32>, truth: &Se3<f32>) -> bool {
    let (deg, rel) = pose_error(pose, truth);
    let r = pose.rotation.log();
    let t = pose.translation;
    hprintln!(
        "{}: rotation vector [{:.5}, {:.5}, {:.5}] rad, translation [{:.4}, {:.4}, {:.4}] m",
        label,
        r.x,
        r.y,
        r.z,
        t.x,
        t.y,
        t.z
    );
    hprintln!("{}: error {:.4} deg, {:.3} % of the distance", label, deg, rel * 100.0);
    deg < MAX_ROTATION_DEG && rel < MAX_TRANSLATION_REL
}

fn run() -> posekit::Result<bool> {
    let camera = fw::camera()?;
    let truth = fw::truth()?;
    let world = fw::world::<f32>();
    let pixels = fw::pixels::<f32>();
    let mut normalized = [Vector2::zeros(); N];
    for (m, p) in normalized.iter_mut().zip(&pixels) {
        *m = camera.unproject(p)?;
    }
    let options = Options::<f32>::default();
    // Fixed-Jacobian workspace: 2 rows x 6 per point (refine::workspace_len).
    let mut workspace = [0.0f32; N * 12];

    // Frame 1: the inliers only.
    let mut w_in = [Default::default(); INLIERS];
    let mut m_in = [Vector2::zeros(); INLIERS];
    for (k, i) in (0..N).filter(|&i| !fw::is_outlier(i)).enumerate() {
        w_in[k] = world[i];
        m_in[k] = normalized[i];
    }
    let s = solve_pnp_in(
        &Problem::pnp(&w_in, &m_in).with_intrinsics(camera.intrinsics),
        &options,
        &mut workspace,
    )?;
    hprintln!(
        "solve ({} points): {} iterations, {:?}, RMS {:.3} px",
        INLIERS,
        s.iterations,
        s.termination,
        s.rms_px.unwrap_or(f32::NAN)
    );
    let ok1 = report("solve", &s.pose, &truth);

    // Frame 2: every point, with the outliers.
    let opt = ransac_options_px(&camera, DEFAULT_RANSAC_THRESHOLD_PX as f32)?;
    let mut mask = [false; N];
    let mut scratch = [0.0f32; N + N * 12];
    let (s2, r) = solve_pnp_ransac_in(&world, &normalized, &opt, &options, &mut mask, &mut scratch)?;
    let true_found = (0..N).filter(|&i| mask[i] && !fw::is_outlier(i)).count();
    let false_found = (0..N).filter(|&i| mask[i] && fw::is_outlier(i)).count();
    // RMS reprojection error over the inliers, in pixels (through the distortion).
    let (mut sq, mut n) = (0.0f32, 0usize);
    for i in (0..N).filter(|&i| mask[i]) {
        let px = camera.project(&(s2.pose * world[i]), i)?;
        sq += (px - pixels[i]).norm_squared();
        n += 1;
    }
    let rms_px = (sq / n.max(1) as f32).fsqrt();
    hprintln!(
        "ransac ({} points, {} outliers): {} trials, {} inliers ({} of the {} true ones, {} outliers accepted), RMS {:.3} px",
        N,
        N - INLIERS,
        r.trials,
        r.inliers,
        true_found,
        INLIERS,
        false_found,
        rms_px
    );
    let ok2 = report("ransac", &s2.pose, &truth) && false_found == 0 && true_found + 2 >= INLIERS;
    Ok(ok1 && ok2)
}

#[entry]
fn main() -> ! {
    let ok = match run() {
        Ok(ok) => ok,
        Err(e) => {
            hprintln!("error: {}", e);
            false
        }
    };
    hprintln!("{}", if ok { "firmware: PASS" } else { "firmware: FAIL" });
    fw::exit(ok)
}
