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

use nalgebra::Vector2;
use pose_core::camera::Intrinsics;
use pose_core::rng::Rng;
use pose_core::{EulerSequence, Se3};

/// A synthetic scene in f64: the issues' setting (K with fx = fy = 800 at 640x480, points in
/// a unit box or a unit square, the camera 4 to 8 units away), with Gaussian pixel noise.
#[derive(Clone, Debug)]
pub struct Scene {
    pub pose: Se3<f64>,
    pub k: Intrinsics<f64>,
    pub points: Vec<Vector3<f64>>,
    /// Noisy pixels.
    pub pixels: Vec<Vector2<f64>>,
    /// `K^-1` of the noisy pixels.
    pub normalized: Vec<Vector2<f64>>,
}

pub fn scene(rng: &mut Rng, n: usize, noise_px: f64, planar: bool) -> Scene {
    let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
    let rotation = if planar {
        // Keep the target facing the camera within 50 degrees so it is not seen edge-on.
        let yaw = rng.range(-3.1, 3.1);
        let pitch = rng.range(-0.9, 0.9);
        let roll = rng.range(-0.9, 0.9);
        Rotation::from_euler(EulerSequence::parse("ZYX").unwrap(), [yaw, pitch, roll]).unwrap()
    } else {
        rng.rotation()
    };
    let t = Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(4.0, 8.0));
    let pose = Se3::new(rotation, t);
    let points: Vec<Vector3<f64>> = (0..n)
        .map(|_| {
            let z = if planar { 0.0 } else { rng.range(-0.5, 0.5) };
            Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), z)
        })
        .collect();
    let pixels: Vec<Vector2<f64>> = points
        .iter()
        .map(|x| {
            let c = pose.transform_point(x);
            let p = k.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z));
            p + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * noise_px
        })
        .collect();
    let normalized = pixels.iter().map(|p| k.pixel_to_normalized(p)).collect();
    Scene { pose, k, points, pixels, normalized }
}

/// Median of a slice (sorted copy).
pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// Converts a vector of f64 vectors to T.
pub fn cast3<T: Real>(v: &[Vector3<f64>]) -> Vec<Vector3<T>> {
    v.iter().map(|p| p.map(T::lit)).collect()
}
pub fn cast2<T: Real>(v: &[Vector2<f64>]) -> Vec<Vector2<T>> {
    v.iter().map(|p| p.map(T::lit)).collect()
}

pub fn intrinsics<T: Real>(k: &Intrinsics<f64>) -> Intrinsics<T> {
    Intrinsics::with_skew(T::lit(k.fx), T::lit(k.fy), T::lit(k.cx), T::lit(k.cy), T::lit(k.skew)).unwrap()
}

/// `pose` turned by `angle` radians about a random axis and moved by `shift` (relative to its
/// distance) in a random direction: a start for the iterative solvers.
pub fn perturb(rng: &mut Rng, pose: &Se3<f64>, angle: f64, shift: f64) -> Se3<f64> {
    let axis = unit_axis(rng.uniform(), rng.uniform());
    let dr = Rotation::from_axis_angle(&axis, angle).unwrap();
    let dir = unit_axis(rng.uniform(), rng.uniform());
    Se3::new(dr * pose.rotation, pose.translation + dir * (shift * pose.translation.norm()))
}

/// Rotation error (radians) and relative translation error of an estimate in any type.
pub fn errors<T: Real>(est: &Se3<T>, truth: &Se3<f64>) -> (f64, f64) {
    let r = Rotation::from_matrix_unchecked(est.rotation.matrix().map(|x| x.to_f64()));
    let t = est.translation.map(|x| x.to_f64());
    (r.angle_to(&truth.rotation), (t - truth.translation).norm() / truth.translation.norm())
}

pub fn cast_pose<T: Real>(p: &Se3<f64>) -> Se3<T> {
    Se3::new(Rotation::from_matrix_unchecked(p.rotation.matrix().map(T::lit)), p.translation.map(T::lit))
}

/// The central-difference Jacobian of a map of the plane, `h = eps^(1/3) (1 + |x|)`: the lens
/// models' reference (their analytic Jacobians are held to it to `~eps^(2/3)`).
pub fn numeric_jacobian_2d<T: Real>(
    f: impl Fn(&Vector2<T>) -> Vector2<T>,
    x: &Vector2<T>,
) -> nalgebra::Matrix2<T> {
    let h = T::EPS.powf(T::lit(1.0 / 3.0)) * (T::lit(1.0) + x.amax());
    let mut j = nalgebra::Matrix2::zeros();
    for i in 0..2 {
        let mut e = Vector2::zeros();
        e[i] = h;
        j.set_column(i, &((f(&(x + e)) - f(&(x - e))) / (h * T::lit(2.0))));
    }
    j
}
