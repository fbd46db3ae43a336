//! The C2 rotation spline of scipy's `RotationSpline` (feature `alloc`): between keys `R_i` at
//! times `t_i`, `R(t) = R_i exp(r_i(t - t_i))` with each `r_i` a cubic in time, such that the
//! angular rate and the angular acceleration are continuous at every key (Kozlov,
//! "Smooth attitude interpolation", the reference of scipy's implementation; cubic-spline
//! interpolation carried to SO(3)). The key rates solve a block-tridiagonal system, the
//! acceleration's term quadratic in the rates by fixed-point iteration (at most 10, as scipy;
//! where it does not converge, `NotConverged`, where scipy returns the diverged rates).
//!
//! With `r` the rotation vector and `w` the angular rate (body frame): `r' = Jr(r)^-1 w` and
//! `w = Jr(r) r'`, `Jr` the right Jacobian of SO(3); `w' = Jr(r) r'' + n(r, r')` with the
//! nonlinear term `n` of scipy's `_angular_acceleration_nonlinear_term`.
//!
//! Preconditions: at least two keys, finite times strictly increasing. Outside the key times
//! the end segments' cubics are extrapolated, as scipy's `PPoly`.

use super::so3::{right_jacobian, right_jacobian_inverse, x_minus_sin_over_x3, Rotation};
use crate::{Error, Real, Result};
use alloc::vec::Vec;
use nalgebra::{Matrix3, Vector3};

/// A C2 spline through key rotations at increasing times (scipy's `RotationSpline`).
///
/// ```
/// use pose_core::rotation::spline::RotationSpline;
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// // A constant-rate rotation about z: the spline reproduces it, rate and all.
/// let keys: Vec<_> = (0..5).map(|i| Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, 0.3 * i as f64)).unwrap()).collect();
/// let s = RotationSpline::new(&[0.0, 1.0, 2.0, 3.0, 4.0], &keys).unwrap();
/// assert!((s.rotation(2.5).unwrap().log() - Vector3::new(0.0, 0.0, 0.75)).norm() < 1e-12);
/// assert!((s.angular_rate(1.7).unwrap() - Vector3::new(0.0, 0.0, 0.3)).norm() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct RotationSpline<T> {
    times: Vec<T>,
    keys: Vec<Rotation<T>>,
    /// Per segment, the cubic `r(s) = ((c0 s + c1) s + c2) s` in the local time `s`.
    coeff: Vec<[Vector3<T>; 3]>,
}

/// scipy's `MAX_ITER` for the rates' fixed point.
const MAX_ITERATIONS: usize = 10;

impl<T: Real> RotationSpline<T> {
    /// The spline through `keys` at `times`; an error for fewer than two keys, lengths that
    /// differ, non-finite or non-increasing times.
    ///
    /// ```
    /// use pose_core::rotation::spline::RotationSpline;
    /// use pose_core::Rotation;
    /// let keys = [Rotation::<f64>::identity(); 3];
    /// assert!(RotationSpline::new(&[0.0, 1.0, 1.0], &keys).is_err()); // not increasing
    /// assert!(RotationSpline::new(&[0.0], &keys[..1]).is_err()); // one key
    /// ```
    pub fn new(times: &[T], keys: &[Rotation<T>]) -> Result<Self> {
        let n = keys.len();
        if times.len() != n {
            return Err(Error::LengthMismatch { expected: n, got: times.len() });
        }
        if n < 2 {
            return Err(Error::TooFewPoints { needed: 2, got: n });
        }
        if times.iter().any(|t| !t.finite()) {
            return Err(Error::NonFinite { what: "times" });
        }
        let dt: Vec<T> = times.windows(2).map(|w| w[1] - w[0]).collect();
        if dt.iter().any(|d| !(*d > T::zero()) || !d.finite()) {
            return Err(Error::InvalidArgument { what: "times", reason: "must be strictly increasing" });
        }
        let rotvecs: Vec<Vector3<T>> = keys.windows(2).map(|k| (k[0].inverse() * k[1]).log()).collect();
        let mut rates: Vec<Vector3<T>> = rotvecs.iter().zip(&dt).map(|(r, d)| r / *d).collect();
        let (rates, rotvecs_dot) =
            if n == 2 { (rates.clone(), rates) } else { solve_rates(&dt, &mut rates, &rotvecs)? };
        let coeff = (0..n - 1)
            .map(|i| {
                let (r, w, d, h) = (rotvecs[i], rates[i], rotvecs_dot[i], dt[i]);
                let two = T::lit(2.0);
                [
                    (r * -two + w * h + d * h) / (h * h * h),
                    (r * T::lit(3.0) - w * (two * h) - d * h) / (h * h),
                    w,
                ]
            })
            .collect::<Vec<_>>();
        if coeff.iter().any(|c| c.iter().any(|v| !crate::real::all_finite(v.as_slice()))) {
            return Err(Error::NonFinite {
                what: "spline coefficients (times too close for the keys' rates)",
            });
        }
        Ok(Self { times: times.to_vec(), keys: keys.to_vec(), coeff })
    }

    /// The segment of `t` (the first or last beyond the ends) and the local time.
    fn segment(&self, t: T) -> Result<(usize, T)> {
        if !t.finite() {
            return Err(Error::NonFinite { what: "time" });
        }
        // The last key time <= t, clamped to a segment (scipy: searchsorted 'right' - 1).
        let i = self.times.partition_point(|x| *x <= t).saturating_sub(1).min(self.coeff.len() - 1);
        Ok((i, t - self.times[i]))
    }

    /// The rotation at time `t`.
    ///
    /// ```
    /// use pose_core::rotation::spline::RotationSpline;
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let keys = [Rotation::identity(), Rotation::from_rotation_vector(&Vector3::new(0.2, 0.0, 0.0)).unwrap()];
    /// let s = RotationSpline::new(&[0.0, 2.0], &keys).unwrap();
    /// assert!(s.rotation(2.0).unwrap().angle_to(&keys[1]) < 1e-15);
    /// ```
    pub fn rotation(&self, t: T) -> Result<Rotation<T>> {
        let (i, s) = self.segment(t)?;
        let c = &self.coeff[i];
        let r = ((c[0] * s + c[1]) * s + c[2]) * s;
        Ok(self.keys[i] * Rotation::from_rotation_vector(&r)?)
    }

    /// The angular rate at `t` (radians per unit time, in the rotating frame, as scipy's
    /// `order=1`).
    ///
    /// ```
    /// use pose_core::rotation::spline::RotationSpline;
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let keys = [Rotation::identity(), Rotation::from_rotation_vector(&Vector3::new(0.2, 0.0, 0.0)).unwrap()];
    /// let s = RotationSpline::new(&[0.0, 2.0], &keys).unwrap();
    /// assert!((s.angular_rate(0.5).unwrap() - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-15);
    /// ```
    pub fn angular_rate(&self, t: T) -> Result<Vector3<T>> {
        let (i, s) = self.segment(t)?;
        let c = &self.coeff[i];
        let r = ((c[0] * s + c[1]) * s + c[2]) * s;
        let rd = (c[0] * (T::lit(3.0) * s) + c[1] * T::lit(2.0)) * s + c[2];
        Ok(right_jacobian(&r) * rd)
    }

    /// The angular acceleration at `t` (scipy's `order=2`).
    ///
    /// ```
    /// use pose_core::rotation::spline::RotationSpline;
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let keys = [Rotation::identity(), Rotation::from_rotation_vector(&Vector3::new(0.2, 0.0, 0.0)).unwrap()];
    /// let s = RotationSpline::new(&[0.0, 2.0], &keys).unwrap();
    /// assert!(s.angular_acceleration(1.0).unwrap().norm() < 1e-15); // two keys: constant rate
    /// ```
    pub fn angular_acceleration(&self, t: T) -> Result<Vector3<T>> {
        let (i, s) = self.segment(t)?;
        let c = &self.coeff[i];
        let r = ((c[0] * s + c[1]) * s + c[2]) * s;
        let rd = (c[0] * (T::lit(3.0) * s) + c[1] * T::lit(2.0)) * s + c[2];
        let rdd = c[0] * (T::lit(6.0) * s) + c[1] * T::lit(2.0);
        Ok(right_jacobian(&r) * rdd + nonlinear(&r, &rd))
    }

    /// The key times.
    ///
    /// ```
    /// use pose_core::rotation::spline::RotationSpline;
    /// use pose_core::Rotation;
    /// let s = RotationSpline::new(&[0.0, 1.0], &[Rotation::<f64>::identity(); 2]).unwrap();
    /// assert_eq!(s.times(), &[0.0, 1.0]);
    /// ```
    pub fn times(&self) -> &[T] {
        &self.times
    }
}

/// The rates at the interior keys (scipy's `_solve_for_angular_rates`): returns the rate at
/// each segment's start and the rotation vector's derivative at each segment's end.
#[allow(clippy::type_complexity)]
fn solve_rates<T: Real>(
    dt: &[T],
    rates: &mut [Vector3<T>],
    rotvecs: &[Vector3<T>],
) -> Result<(Vec<Vector3<T>>, Vec<Vector3<T>>)> {
    let m = dt.len(); // segments; the unknowns are the m - 1 interior rates
    let first = rates[0];
    let a: Vec<Matrix3<T>> = rotvecs.iter().map(right_jacobian_inverse).collect::<Result<_>>()?;
    let a_inv: Vec<Matrix3<T>> = rotvecs.iter().map(right_jacobian).collect();
    let k = m - 1;
    let two = T::lit(2.0);
    // Block row j (unknown rate at key j + 1): diag 4 (1/dt_j + 1/dt_{j+1}) I, upper
    // 2 A_{j+1} / dt_{j+1}, lower (row j + 1) 2 A_inv_{j+1} / dt_{j+1}.
    let diag: Vec<T> = (0..k).map(|j| T::lit(4.0) * (T::one() / dt[j] + T::one() / dt[j + 1])).collect();
    let upper: Vec<Matrix3<T>> = (0..k.saturating_sub(1)).map(|j| a[j + 1] * (two / dt[j + 1])).collect();
    let lower: Vec<Matrix3<T>> = (0..k.saturating_sub(1)).map(|j| a_inv[j + 1] * (two / dt[j + 1])).collect();
    let mut b0: Vec<Vector3<T>> = (0..k)
        .map(|j| (rotvecs[j] / (dt[j] * dt[j]) + rotvecs[j + 1] / (dt[j + 1] * dt[j + 1])) * T::lit(6.0))
        .collect();
    b0[0] -= a_inv[0] * first * (two / dt[0]);
    b0[k - 1] -= a[m - 1] * rates[m - 1] * (two / dt[m - 1]);
    let tol = T::lit(1e-9).max(T::lit(16.0) * T::EPS);
    let mut converged = false;
    // The largest change of the last two iterations: growing at the end is divergence.
    let (mut last, mut before) = (T::zero(), T::zero());
    for _ in 0..MAX_ITERATIONS {
        let b: Vec<Vector3<T>> = (0..k).map(|j| b0[j] - nonlinear(&rotvecs[j], &(a[j] * rates[j]))).collect();
        let x = block_tridiagonal(&diag, &upper, &lower, &b)?;
        converged = x
            .iter()
            .zip(rates.iter())
            .all(|(n, o)| (n - o).iter().zip(n.iter()).all(|(d, v)| d.abs() < tol * (T::one() + v.abs())));
        let change = x.iter().zip(rates.iter()).fold(T::zero(), |m, (n, o)| m.max((n - o).amax()));
        (before, last) = (last, change);
        rates[..k].copy_from_slice(&x);
        if converged {
            break;
        }
    }
    // Keys far apart in little time (turns near pi between keys a tenth of a second apart)
    // make the fixed point diverge: scipy returns the diverged rates (1e28 rad/s in one such
    // case); an error says so instead. A fixed point still contracting after 10 steps is kept,
    // as scipy keeps it.
    if !converged && !(last < before) {
        return Err(Error::NotConverged {
            what: "the rotation spline's angular rates",
            iterations: MAX_ITERATIONS,
        });
    }
    let rotvecs_dot: Vec<Vector3<T>> = (0..m).map(|j| a[j] * rates[j]).collect();
    let mut starts = Vec::with_capacity(m);
    starts.push(first);
    starts.extend_from_slice(&rates[..m - 1]);
    Ok((starts, rotvecs_dot))
}

/// Solves the block-tridiagonal system (3x3 blocks, diagonal `d_j I`) by block elimination; the
/// system is diagonally dominant (`4 (1/dt + 1/dt')` against `2 |A| / dt`), so no pivoting.
fn block_tridiagonal<T: Real>(
    diag: &[T],
    upper: &[Matrix3<T>],
    lower: &[Matrix3<T>],
    b: &[Vector3<T>],
) -> Result<Vec<Vector3<T>>> {
    let k = diag.len();
    let singular = Error::Singular { what: "the rotation spline's rate system" };
    let mut c: Vec<Matrix3<T>> = Vec::with_capacity(k);
    let mut y: Vec<Vector3<T>> = Vec::with_capacity(k);
    for j in 0..k {
        let mut m = Matrix3::identity() * diag[j];
        let mut r = b[j];
        if j > 0 {
            m -= lower[j - 1] * c[j - 1];
            r -= lower[j - 1] * y[j - 1];
        }
        let inv = m.try_inverse().ok_or(singular)?;
        c.push(if j + 1 < k { inv * upper[j] } else { Matrix3::zeros() });
        y.push(inv * r);
    }
    for j in (0..k.saturating_sub(1)).rev() {
        let next = y[j + 1];
        y[j] -= c[j] * next;
    }
    Ok(y)
}

/// The acceleration's term quadratic in `r'` (scipy's `_angular_acceleration_nonlinear_term`):
/// `(r.r') (k1 (r x r') + k2 r x (r x r')) + k3 r' x (r x r')`, `k1 = (2 (1 - cos t) - t sin t) / t^4`,
/// `k2 = (3 sin t - t cos t - 2 t) / t^5`, `k3 = (t - sin t) / t^3`. The first two cancel badly
/// for small `t` (eps / t^4): series below 0.3 (f64; about 1 in f32), four terms each (scipy's
/// series coefficient 1/12604 of `k2` is 1/1260).
fn nonlinear<T: Real>(r: &Vector3<T>, rd: &Vector3<T>) -> Vector3<T> {
    let t = r.norm();
    let thr = T::lit(0.3).max(T::EPS.powf(T::lit(0.125)) * T::lit(7.0));
    let (k1, k2) = if t < thr {
        let t2 = t * t;
        (
            T::one() / T::lit(12.0)
                + t2 * (-T::one() / T::lit(180.0) + t2 * (T::one() / T::lit(6720.0) - t2 / T::lit(453600.0))),
            -T::one() / T::lit(60.0)
                + t2 * (T::one() / T::lit(1260.0)
                    + t2 * (-T::one() / T::lit(60480.0) + t2 / T::lit(4989600.0))),
        )
    } else {
        let (s, c) = t.sin_cos();
        let t2 = t * t;
        (
            (T::lit(2.0) * (T::one() - c) - t * s) / (t2 * t2),
            (T::lit(3.0) * s - t * c - T::lit(2.0) * t) / (t2 * t2 * t),
        )
    };
    let k3 = x_minus_sin_over_x3(t);
    let dp = r.dot(rd);
    let cp = r.cross(rd);
    let ccp = r.cross(&cp);
    let dccp = rd.cross(&cp);
    (cp * k1 + ccp * k2) * dp + dccp * k3
}

#[cfg(test)]
mod tests {
    use super::*;

    /// scipy's `test_angular_rate_nonlinear_term`: zero when the rate is along the vector.
    #[test]
    fn nonlinear_term_vanishes_along_the_vector() {
        let r = Vector3::new(0.3_f64, 0.5, 0.7);
        assert!(nonlinear(&r, &r).norm() < 1e-16);
    }

    /// The series and the closed forms agree where they meet.
    #[test]
    fn nonlinear_series_meets_the_closed_form() {
        let rd = Vector3::new(0.2_f64, -0.1, 0.4);
        let dir = Vector3::new(1.0, 2.0, -0.5).normalize();
        let a = nonlinear(&(dir * (0.3 - 1e-12)), &rd);
        let b = nonlinear(&(dir * (0.3 + 1e-12)), &rd);
        assert!((a - b).norm() < 1e-12 * a.norm().max(1.0), "{a} vs {b}");
    }
}
