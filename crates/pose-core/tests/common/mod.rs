//! Helpers shared by the integration tests.
#![allow(dead_code)]

use nalgebra::{Matrix3, Vector3};
use pose_core::{Real, Rotation};
use proptest::prelude::*;

/// Largest entry of `|a - b|`.
pub fn mat_err<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> T {
    (a - b).amax()
}

/// Largest entry of `|R_a - R_b|`.
pub fn rot_err<T: Real>(a: &Rotation<T>, b: &Rotation<T>) -> T {
    mat_err(a.matrix(), b.matrix())
}

/// A uniform rotation (Shoemake) from three proptest numbers.
pub fn uniform<T: Real>(u: [f64; 3]) -> Rotation<T> {
    Rotation::from_uniform(T::lit(u[0]), T::lit(u[1]), T::lit(u[2]))
}

/// A unit axis from two uniform numbers (uniform on the sphere).
pub fn unit_axis(u: f64, v: f64) -> Vector3<f64> {
    let z = 2.0 * u - 1.0;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let p = 2.0 * core::f64::consts::PI * v;
    Vector3::new(r * p.cos(), r * p.sin(), z)
}

/// Rotations the tests must survive: uniform ones, and angles near 0 and near pi.
pub fn hard_rotation_f64() -> impl Strategy<Value = (Vector3<f64>, f64)> {
    let angle = prop_oneof![
        0.0..core::f64::consts::PI,
        Just(0.0),
        Just(core::f64::consts::PI),
        (-14.0..-3.0f64).prop_map(|e| 10f64.powf(e)),
        (-14.0..-3.0f64).prop_map(|e| core::f64::consts::PI - 10f64.powf(e)),
    ];
    (0.0..1.0f64, 0.0..1.0f64, angle).prop_map(|(u, v, a)| (unit_axis(u, v), a))
}

/// The cloud of points the formulation tests turn.
pub fn cloud<T: Real>() -> [Vector3<T>; 5] {
    let v = |x: f64, y: f64, z: f64| Vector3::new(T::lit(x), T::lit(y), T::lit(z));
    [v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0), v(0.0, 0.0, 1.0), v(0.3, -2.0, 1.5), v(-4.0, 0.7, -0.1)]
}
