//! Decoding fuzz bytes into scenes: every number is either raw bits (NaN, infinities,
//! subnormals, anything) or a "plausible" value, chosen by a byte, so that the fuzzer reaches
//! both the input checks and the solvers behind them.
#![allow(dead_code)]

use arbitrary::{Result, Unstructured};
use nalgebra::{Vector2, Vector3};
use pose_core::Real;

pub fn num<T: Real>(u: &mut Unstructured) -> Result<T> {
    Ok(match u.arbitrary::<u8>()? % 4 {
        0 => T::lit(f64::from_bits(u.arbitrary()?)),
        1 => T::lit(f32::from_bits(u.arbitrary()?) as f64),
        // Small values on a grid: duplicates, zeros, collinear and coplanar sets come often.
        2 => T::lit(u.arbitrary::<i8>()? as f64 / 8.0),
        _ => T::lit(u.arbitrary::<i16>()? as f64 / 64.0),
    })
}

pub fn v3<T: Real>(u: &mut Unstructured) -> Result<Vector3<T>> {
    Ok(Vector3::new(num(u)?, num(u)?, num(u)?))
}

pub fn v2<T: Real>(u: &mut Unstructured) -> Result<Vector2<T>> {
    Ok(Vector2::new(num(u)?, num(u)?))
}

/// Up to `max` correspondences.
pub fn pairs<T: Real>(u: &mut Unstructured, max: usize) -> Result<(Vec<Vector3<T>>, Vec<Vector2<T>>)> {
    let n = u.int_in_range(0..=max)?;
    let (mut p, mut q) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        p.push(v3(u)?);
        q.push(v2(u)?);
    }
    // Sometimes one more pixel than points: a length mismatch.
    if u.arbitrary::<u8>()? == 0 {
        q.push(v2(u)?);
    }
    Ok((p, q))
}

/// A camera: intrinsics from fuzz numbers (so zero, negative and NaN focal lengths come up),
/// sometimes with Brown-Conrady distortion.
pub fn camera<T: Real>(u: &mut Unstructured) -> Result<Option<pose_core::camera::Camera<T>>> {
    use pose_core::camera::{BrownConrady, Camera, Distortion, Intrinsics};
    let k = if u.arbitrary()? {
        Intrinsics::new(num(u)?, num(u)?, num(u)?, num(u)?)
    } else {
        Intrinsics::with_skew(num(u)?, num(u)?, num(u)?, num(u)?, num(u)?)
    };
    let Ok(k) = k else { return Ok(None) };
    if u.arbitrary()? {
        let Ok(b) = BrownConrady::new(num(u)?, num(u)?, num(u)?, num(u)?, num(u)?) else { return Ok(None) };
        return Ok(Some(Camera::new(k, Distortion::BrownConrady(b))));
    }
    Ok(Some(Camera::pinhole(k)))
}

/// An `Ok` estimate's checks: a finite pose, a finite RMS that the pixels reproduce.
pub fn check_estimate<T: Real>(
    camera: &pose_core::camera::Camera<T>,
    e: &pose_core::solve::PoseEstimate<T>,
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
) {
    let m = e.pose.to_matrix();
    assert!(m.iter().all(|x| x.finite()), "{}: non-finite pose {m}", e.method);
    assert!(e.rms_px.finite() && e.rms_px >= T::zero(), "rms {}", e.rms_px);
    let again = pose_core::solve::rms_px(camera, &e.pose, points, pixels);
    // The same quantity, but the solver's RMS comes from its residuals in normalized
    // coordinates mapped through K (the acceptance test reads the solver's sums), and
    // a pixel may be re-projected through Newton undistortion: agree to a few ulp of the larger
    // error or of the pixels' own coordinates (the normalized residual's rounding is relative
    // to them: 4.6e-5 of a 0.08 px RMS in f32, regression crash-63db77ae), or to 1e-9 px.
    let scale = pixels.iter().fold(T::zero(), |m, q| m.max(q.x.abs()).max(q.y.abs()));
    let tol = T::lit(64.0) * T::EPS * (again.max(e.rms_px) + scale) + T::lit(1e-9);
    assert!((again - e.rms_px).abs() <= tol, "reported rms {} but the pixels give {}", e.rms_px, again);
    if let Some(c) = e.covariance {
        assert!(c.iter().all(|x| x.finite()), "{}: non-finite covariance {c}", e.method);
    }
}
