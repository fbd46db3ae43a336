//! posekit on a Cortex-M4F: what the firmware binaries and the on-target tests share.
//!
//! - [`scene`]: the embedded scene (a phone-like camera, 60 points, 30 % outliers);
//! - [`kernels`]: the instruction-count kernels (also compiled for aarch64 and x86-64);
//! - [`exit`]: ends the program through semihosting with a status QEMU returns.
#![no_std]

pub mod kernels;
pub mod scene;

use cortex_m_semihosting::debug;
use posekit::nalgebra::{Vector2, Vector3};
use posekit::{Real, Rotation, Se3};

/// Ends the program: QEMU exits with status 0 when `ok`, 1 otherwise.
pub fn exit(ok: bool) -> ! {
    debug::exit(if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    // Only reached without a semihosting host (on hardware without a debugger).
    loop {
        cortex_m::asm::wfi();
    }
}

/// The embedded world points.
pub fn world<T: Real>() -> [Vector3<T>; scene::WORLD.len()] {
    scene::WORLD.map(|p| Vector3::new(T::lit(p[0] as f64), T::lit(p[1] as f64), T::lit(p[2] as f64)))
}

/// The embedded pixels.
pub fn pixels<T: Real>() -> [Vector2<T>; scene::PIXELS.len()] {
    scene::PIXELS.map(|p| Vector2::new(T::lit(p[0] as f64), T::lit(p[1] as f64)))
}

/// The embedded scene's true `camera_from_world`.
pub fn truth() -> posekit::Result<Se3<f32>> {
    let [x, y, z] = scene::TRUE_ROTATION_VECTOR;
    let [tx, ty, tz] = scene::TRUE_TRANSLATION;
    Ok(Se3::new(Rotation::from_rotation_vector(&Vector3::new(x, y, z))?, Vector3::new(tx, ty, tz)))
}

/// The embedded scene's camera.
pub fn camera() -> posekit::Result<posekit::camera::Camera<f32>> {
    use posekit::camera::{BrownConrady, Camera, Distortion, Intrinsics};
    let [fx, fy, cx, cy] = scene::INTRINSICS;
    let [k1, k2, p1, p2, k3] = scene::DISTORTION;
    Ok(Camera::new(
        Intrinsics::new(fx, fy, cx, cy)?,
        Distortion::BrownConrady(BrownConrady::new(k1, k2, p1, p2, k3)?),
    ))
}

/// Whether embedded point `i` is an outlier.
pub fn is_outlier(i: usize) -> bool {
    scene::OUTLIERS.contains(&i)
}
