//! The core's key checks, run on the emulated Cortex-M4F (`cargo test --release` in this
//! directory; README's test command runs it). A `harness = false` test: each check prints
//! `test NAME ... ok|FAILED (why)`, the last line is `N passed, N failed`, and the exit status
//! is 0 only when nothing failed. One macro writes the f32 and the f64 suites (f64 is software
//! floating point here: slower, and it must give the same answers as on the host).
//!
//! Tolerances are multiples of the type's epsilon, or of the noise where there is noise; each
//! check prints the error it measured next to its bound when it fails.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::hprintln;
use panic_semihosting as _;
use posekit::dlt::{decompose_projection, dlt_projection};
use posekit::nalgebra::{Vector2, Vector3};
use posekit::p3p::p3p;
use posekit::posit::{posit, PositOptions};
use posekit::refine::{solve_pnp_in, Options, Problem};
use posekit::rng::Rng;
use posekit::{Error, EulerSequence, Real, Rotation, UnitQuaternion};
use posekit_firmware_m4::kernels::{pose_error, ransac_frame, scene, solve_frame, Scene, N_BIG, N_SMALL};

type Check = core::result::Result<(), &'static str>;

fn within<T: Real>(what: &'static str, err: T, bound: T) -> Check {
    if err <= bound {
        Ok(())
    } else {
        hprintln!("    {}: {:e} > bound {:e}", what, err.to_f64(), bound.to_f64());
        Err(what)
    }
}

fn rad<T: Real>(deg: T) -> T {
    deg * T::pi() / T::lit(180.0)
}

/// A noise-free scene: `scene` with 0 px of noise and no outliers.
fn exact<T: Real, const N: usize>(seed: u64) -> core::result::Result<Scene<T, N>, &'static str> {
    scene(seed, 0, 0.0).map_err(|_| "scene")
}

/// Rotation vector -> matrix -> quaternion -> matrix -> rotation vector, and an Euler
/// sequence round trip, on 200 random rotations: within 32 eps (as on the host,
/// tests/suite/rotations.rs).
fn rotation_round_trips<T: Real>() -> Check {
    let mut rng = Rng::new(7);
    let mut worst = T::zero();
    let zyx = EulerSequence::parse("ZYX").map_err(|_| "sequence")?;
    for _ in 0..200 {
        // Angles up to 2.9 rad: the log returns the same vector only below pi.
        let v = Vector3::new(
            rng.range(-T::one(), T::one()),
            rng.range(-T::one(), T::one()),
            rng.range(-T::one(), T::one()),
        ) * T::lit(1.7);
        let r = Rotation::from_rotation_vector(&v).map_err(|_| "from_rotation_vector")?;
        let q: UnitQuaternion<T> = r.to_quaternion();
        let back = Rotation::from(q);
        worst = worst.max((back.log() - v).amax() / v.norm().max(T::one()));
        let e = r.to_euler(zyx);
        let again = Rotation::from_euler(zyx, e.solutions[0]).map_err(|_| "from_euler")?;
        worst = worst.max(r.angle_to(&again));
    }
    within("round trip", worst, T::lit(32.0) * T::EPS)
}

/// DLT of a noise-free scene at N = 20 recovers K (relative) and the pose.
fn dlt_recovers_the_camera<T: Real>() -> Check {
    // The DLT is a pinhole model: the scene's pixels without distortion.
    let s: Scene<T, N_SMALL> = pinhole(11)?;
    let p = dlt_projection(&s.world, &s.pixels).map_err(|_| "dlt")?;
    let (k, pose) = decompose_projection(&p).map_err(|_| "decompose")?;
    let bound = T::lit(1e4) * T::EPS;
    within("fx", (k.fx - s.camera.intrinsics.fx).abs() / s.camera.intrinsics.fx, bound)?;
    within("cx", (k.cx - s.camera.intrinsics.cx).abs() / s.camera.intrinsics.fx, bound)?;
    within("rotation", pose.rotation.angle_to(&s.truth.rotation), bound)
}

/// The scene with its pixels re-projected through the pinhole part of the camera only.
fn pinhole<T: Real, const N: usize>(seed: u64) -> core::result::Result<Scene<T, N>, &'static str> {
    let mut s: Scene<T, N> = exact(seed)?;
    let k = s.camera.intrinsics;
    for i in 0..N {
        let c = s.truth * s.world[i];
        s.normalized[i] = Vector2::new(c.x / c.z, c.y / c.z);
        s.pixels[i] = k.normalized_to_pixel(&s.normalized[i]);
    }
    Ok(s)
}

/// The whole solve (T1 + fixed-Jacobian refinement) on noise-free data recovers the pose to
/// rounding, and with 0.5 px of noise stays within 1 degree (the host's 95th percentile is
/// 0.49 degrees at N = 20: BENCHMARKS.md, f32 accuracy table).
fn solver_recovers_the_pose<T: Real>() -> Check {
    let mut ws = [T::zero(); 12 * N_BIG];
    let s: Scene<T, N_BIG> = exact(12)?;
    let p = solve_frame(&s, &mut ws).ok_or("solve")?;
    let (deg, rel) = pose_error(&p, &s.truth);
    within("rotation (rad)", rad(deg), T::lit(2e3) * T::EPS)?;
    within("translation", rel, T::lit(2e3) * T::EPS)?;
    let s: Scene<T, N_SMALL> = scene(13, 0, 0.5).map_err(|_| "scene")?;
    let p = solve_frame(&s, &mut ws).ok_or("solve")?;
    within("rotation with noise (deg)", pose_error(&p, &s.truth).0, T::one())
}

/// P3P on three points of a noise-free scene: one of its solutions is the truth.
fn p3p_finds_the_truth<T: Real>() -> Check {
    let s: Scene<T, N_SMALL> = pinhole(14)?;
    let world = [s.world[0], s.world[7], s.world[13]];
    let rays = [0, 7, 13].map(|i| s.normalized[i].push(T::one()));
    let sols = p3p(&world, &rays);
    let best = sols
        .as_slice()
        .iter()
        .map(|p| pose_error(p, &s.truth).0)
        .fold(T::max_value().unwrap_or(T::one()), |a, b| a.min(b));
    // P3P loses accuracy with the condition of the triple: 1e4 eps (f32: 1.2e-3 rad).
    within("rotation (rad)", rad(best), T::lit(1e4) * T::EPS)
}

/// POSIT on a noise-free non-coplanar scene converges to the truth.
fn posit_converges<T: Real>() -> Check {
    let s: Scene<T, N_SMALL> = pinhole(15)?;
    let r = posit(&s.world, &s.normalized, &PositOptions::default()).map_err(|_| "posit")?;
    if !r.converged {
        return Err("did not converge");
    }
    within("rotation (rad)", rad(pose_error(&r.pose, &s.truth).0), T::lit(1e4) * T::EPS)
}

/// RANSAC on 30 % outliers keeps exactly the true inliers (the outliers are the first 30).
fn ransac_rejects_the_outliers<T: Real>() -> Check {
    let s: Scene<T, N_BIG> = scene(16, 30, 0.5).map_err(|_| "scene")?;
    let mut mask = [false; N_BIG];
    let mut scratch = [T::zero(); 13 * N_BIG];
    let (pose, _, inliers) = ransac_frame(&s, &mut mask, &mut scratch).ok_or("ransac")?;
    if mask[..30].iter().any(|m| *m) || inliers < 68 {
        hprintln!("    inliers {} (of 70)", inliers);
        return Err("inlier set");
    }
    within("rotation (deg)", pose_error(&pose, &s.truth).0, T::one())
}

/// Bad input gives the core's errors on the target too (no panic, no NaN).
fn bad_input_is_an_error<T: Real>() -> Check {
    let s: Scene<T, N_SMALL> = exact(17)?;
    let mut ws = [T::zero(); 12 * N_SMALL];
    let few = Problem::pnp(&s.world[..3], &s.normalized[..3]);
    if !matches!(solve_pnp_in(&few, &Options::default(), &mut ws), Err(Error::TooFewPoints { .. })) {
        return Err("3 points accepted");
    }
    let mut m = s.normalized;
    m[4].x = T::lit(f64::NAN);
    if !matches!(
        solve_pnp_in(&Problem::pnp(&s.world, &m), &Options::default(), &mut ws),
        Err(Error::NonFinite { .. })
    ) {
        return Err("NaN accepted");
    }
    let line: [Vector3<T>; 8] =
        core::array::from_fn(|i| Vector3::new(T::from_count(i), T::zero(), T::zero()));
    if posit(&line, &s.normalized[..8], &PositOptions::default()).is_ok() {
        return Err("collinear points accepted by POSIT");
    }
    if solve_pnp_in(&Problem::pnp(&s.world, &s.normalized), &Options::default(), &mut ws[..5]).is_ok() {
        return Err("short workspace accepted");
    }
    Ok(())
}

/// `Real::fsqrt` (the `vsqrt.f32` instruction here) is bit-identical to libm's correctly rounded
/// `sqrt` over 20,000 values spread across the exponent range, zero, infinity and NaN.
fn fsqrt_is_sqrt<T: Real>() -> Check {
    let mut rng = Rng::new(9);
    for i in 0..20_000 {
        let x: T = rng.uniform::<T>() * T::lit(2.0).powi((i % 200) - 100);
        if x.fsqrt() != x.sqrt() {
            hprintln!("    sqrt({:e}): {:e} against {:e}", x.to_f64(), x.fsqrt().to_f64(), x.sqrt().to_f64());
            return Err("differs");
        }
    }
    let special = [T::zero(), T::lit(f64::INFINITY), T::lit(f64::MIN_POSITIVE), T::lit(-1.0)];
    for x in special {
        let (a, b) = (x.fsqrt(), x.sqrt());
        if !(a == b || (a.to_f64().is_nan() && b.to_f64().is_nan())) {
            return Err("differs on a special value");
        }
    }
    Ok(())
}

macro_rules! suite {
    ($t:ty) => {
        [
            ("fsqrt_is_sqrt", fsqrt_is_sqrt::<$t> as fn() -> Check),
            ("rotation_round_trips", rotation_round_trips::<$t>),
            ("dlt_recovers_the_camera", dlt_recovers_the_camera::<$t>),
            ("solver_recovers_the_pose", solver_recovers_the_pose::<$t>),
            ("p3p_finds_the_truth", p3p_finds_the_truth::<$t>),
            ("posit_converges", posit_converges::<$t>),
            ("ransac_rejects_the_outliers", ransac_rejects_the_outliers::<$t>),
            ("bad_input_is_an_error", bad_input_is_an_error::<$t>),
        ]
    };
}

#[entry]
fn main() -> ! {
    let (mut passed, mut failed) = (0, 0);
    for (scalar, tests) in [("f32", suite!(f32)), ("f64", suite!(f64))] {
        for (name, f) in tests {
            match f() {
                Ok(()) => {
                    passed += 1;
                    hprintln!("test {}::{} ... ok", scalar, name);
                }
                Err(why) => {
                    failed += 1;
                    hprintln!("test {}::{} ... FAILED ({})", scalar, name, why);
                }
            }
        }
    }
    hprintln!("{} passed, {} failed", passed, failed);
    posekit_firmware_m4::exit(failed == 0)
}
