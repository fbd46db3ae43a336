//! OpenCV's fisheye model (`cv::fisheye`, Kannala-Brandt): the distorted radius on the
//! normalized plane is a polynomial in the ray's angle from the optical axis,
//!
//! ```text
//! theta = atan(r),  r = |(x, y)|,  theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//! (x', y') = (theta_d / r) (x, y)
//! ```
//!
//! (`cv::fisheye::projectPoints`; its skew `alpha` is [`Intrinsics`](super::Intrinsics)'
//! `skew / fx`). The model is one-to-one only while `theta_d` grows with `theta`: from the
//! first angle where its derivative vanishes (or 90 degrees) on, a ray and its image no longer
//! determine each other, so projecting a ray beyond it and undistorting a point beyond its
//! image are errors ([`Error::Degenerate`]), not a wrong ray.

use super::distortion::MAX_UNDISTORT_ITERATIONS;
use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix2, Vector2};

/// The fisheye model; see the module docs.
///
/// ```
/// use pose_core::camera::Fisheye;
/// use nalgebra::Vector2;
/// let f = Fisheye::from_opencv(&[-0.01_f64, 0.02, -0.004, 0.001]).unwrap();
/// let m = Vector2::new(1.2, -0.7); // 54 degrees off axis
/// assert!((f.undistort(&f.distort(&m), 1e-14).unwrap() - m).amax() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fisheye<T> {
    /// `k1..k4` of `theta_d`.
    pub k: [T; 4],
    /// The largest angle (radians) the model is one-to-one up to.
    theta_max: T,
}

/// Below this radius on the normalized plane the model is the identity (as OpenCV's 1e-8).
fn tiny<T: Real>() -> T {
    T::lit(1e-8).max(T::EPS)
}

impl<T: Real> Fisheye<T> {
    /// From `cv::fisheye`'s four coefficients `(k1, k2, k3, k4)`, all finite.
    ///
    /// ```
    /// use pose_core::camera::Fisheye;
    /// assert!(Fisheye::from_opencv(&[0.0_f64; 4]).is_ok());
    /// assert!(Fisheye::from_opencv(&[0.0_f64; 5]).is_err());
    /// assert!(Fisheye::from_opencv(&[f64::INFINITY, 0.0, 0.0, 0.0]).is_err());
    /// ```
    pub fn from_opencv(c: &[T]) -> Result<Self> {
        if c.len() != 4 {
            return Err(Error::InvalidArgument {
                what: "distortion coefficients",
                reason: "the fisheye model takes 4 values (k1, k2, k3, k4)",
            });
        }
        if !all_finite(c) {
            return Err(Error::NonFinite { what: "distortion coefficients" });
        }
        let k = [c[0], c[1], c[2], c[3]];
        Ok(Self { k, theta_max: monotonic_limit(&k) })
    }

    /// `cv::fisheye`'s `(k1, k2, k3, k4)`.
    ///
    /// ```
    /// use pose_core::camera::Fisheye;
    /// assert_eq!(Fisheye::from_opencv(&[0.1_f64, 0.0, 0.0, 0.2]).unwrap().to_opencv(), [0.1, 0.0, 0.0, 0.2]);
    /// ```
    pub fn to_opencv(&self) -> [T; 4] {
        self.k
    }

    /// The largest angle from the optical axis (radians) that the model maps one-to-one: the
    /// first zero of `d theta_d / d theta`, or 90 degrees.
    ///
    /// ```
    /// use pose_core::camera::Fisheye;
    /// assert_eq!(Fisheye::from_opencv(&[0.0_f64; 4]).unwrap().max_angle(), std::f64::consts::FRAC_PI_2);
    /// // theta (1 - 0.3 theta^2) stops growing at theta = 1/sqrt(0.9).
    /// let f = Fisheye::from_opencv(&[-0.3_f64, 0.0, 0.0, 0.0]).unwrap();
    /// assert!((f.max_angle() - 1.0 / 0.9_f64.sqrt()).abs() < 1e-12);
    /// ```
    pub fn max_angle(&self) -> T {
        self.theta_max
    }

    /// `theta_d(theta)` and its derivative.
    #[inline]
    fn theta_d(&self, theta: T) -> (T, T) {
        let k = &self.k;
        let t2 = theta * theta;
        let poly = T::one() + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])));
        let dpoly = T::one()
            + t2 * (T::lit(3.0) * k[0]
                + t2 * (T::lit(5.0) * k[1] + t2 * (T::lit(7.0) * k[2] + t2 * T::lit(9.0) * k[3])));
        (theta * poly, dpoly)
    }

    /// Whether the ray through the normalized point `m` is within [`Fisheye::max_angle`].
    ///
    /// ```
    /// use pose_core::camera::Fisheye;
    /// use nalgebra::Vector2;
    /// let f = Fisheye::from_opencv(&[-0.3_f64, 0.0, 0.0, 0.0]).unwrap(); // valid to 1.054 rad
    /// assert!(f.in_range(&Vector2::new(1.0_f64.tan(), 0.0)) && !f.in_range(&Vector2::new(1.1_f64.tan(), 0.0)));
    /// ```
    pub fn in_range(&self, m: &Vector2<T>) -> bool {
        m.norm().atan() < self.theta_max
    }

    /// Distorts a normalized point (`cv::fisheye::projectPoints` without `K`).
    ///
    /// ```
    /// use pose_core::camera::Fisheye;
    /// use nalgebra::Vector2;
    /// // Without coefficients theta_d = theta: the equidistant projection.
    /// let f = Fisheye::from_opencv(&[0.0_f64; 4]).unwrap();
    /// let d = f.distort(&Vector2::new(1.0, 0.0));
    /// assert!((d.x - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn distort(&self, m: &Vector2<T>) -> Vector2<T> {
        let r = m.norm();
        if r < tiny::<T>() {
            return *m;
        }
        let (td, _) = self.theta_d(r.atan());
        m * (td / r)
    }

    /// Jacobian of [`Fisheye::distort`] with respect to the normalized point.
    ///
    /// ```
    /// use pose_core::camera::Fisheye;
    /// use nalgebra::Vector2;
    /// let f = Fisheye::from_opencv(&[-0.01_f64, 0.02, -0.004, 0.001]).unwrap();
    /// let (m, h) = (Vector2::new(0.9, -0.6), 1e-6);
    /// for (k, e) in [Vector2::new(h, 0.0), Vector2::new(0.0, h)].iter().enumerate() {
    ///     let fd = (f.distort(&(m + e)) - f.distort(&(m - e))) / (2.0 * h);
    ///     assert!((f.jacobian(&m).column(k) - fd).amax() < 1e-8);
    /// }
    /// ```
    pub fn jacobian(&self, m: &Vector2<T>) -> Matrix2<T> {
        let r = m.norm();
        if r < tiny::<T>() {
            return Matrix2::identity();
        }
        let theta = r.atan();
        let (td, dtd) = self.theta_d(theta);
        // s(r) = theta_d / r; ds/dr = (theta_d' / (1 + r^2) - s) / r.
        let s = td / r;
        let ds = (dtd / (T::one() + r * r) - s) / r;
        let (ux, uy) = (m.x / r, m.y / r);
        Matrix2::new(s + m.x * ds * ux, m.x * ds * uy, m.y * ds * ux, s + m.y * ds * uy)
    }

    /// The derivatives of [`Fisheye::distort`] at `m` with respect to `k1..k4`:
    /// `theta^(2i+1) / r (x, y)` (`cv::fisheye::projectPoints`' `dpdk` before `K`).
    ///
    /// ```
    /// use pose_core::camera::Fisheye;
    /// use nalgebra::Vector2;
    /// let c = [-0.01_f64, 0.02, -0.004, 0.001];
    /// let m = Vector2::new(0.9, -0.6);
    /// let cols = Fisheye::from_opencv(&c).unwrap().coefficient_jacobian(&m);
    /// for i in 0..4 {
    ///     let (mut a, mut b, h) = (c, c, 1e-6);
    ///     a[i] += h;
    ///     b[i] -= h;
    ///     let fd = (Fisheye::from_opencv(&a).unwrap().distort(&m) - Fisheye::from_opencv(&b).unwrap().distort(&m)) / (2.0 * h);
    ///     assert!((cols[i] - fd).amax() < 1e-9);
    /// }
    /// ```
    pub fn coefficient_jacobian(&self, m: &Vector2<T>) -> [Vector2<T>; 4] {
        let r = m.norm();
        if r < tiny::<T>() {
            return [Vector2::zeros(); 4];
        }
        let theta = r.atan();
        let t2 = theta * theta;
        let mut tk = theta * t2 / r;
        core::array::from_fn(|_| {
            let c = m * tk;
            tk *= t2;
            c
        })
    }

    /// Undistorts a point to `tol` (normalized units): `theta` from `theta_d = |d|` by Newton's
    /// method within `[0, max_angle)`, then `r = tan(theta)`. A point beyond the image of
    /// [`Fisheye::max_angle`] is [`Error::Degenerate`].
    ///
    /// ```
    /// use pose_core::camera::Fisheye;
    /// use nalgebra::Vector2;
    /// let f = Fisheye::from_opencv(&[-0.3_f64, 0.0, 0.0, 0.0]).unwrap();
    /// // theta_d peaks at 0.7027 (theta = 1.054): a point at radius 0.8 has no ray.
    /// assert!(f.undistort(&Vector2::new(0.8, 0.0), 1e-14).is_err());
    /// assert!(f.undistort(&Vector2::new(0.6, 0.0), 1e-14).is_ok());
    /// ```
    pub fn undistort(&self, d: &Vector2<T>, tol: T) -> Result<Vector2<T>> {
        if !all_finite(d.as_slice()) {
            return Err(Error::NonFinite { what: "image point" });
        }
        let beyond = Error::Degenerate { reason: "the point is beyond the fisheye model's valid angle" };
        let rd = d.norm();
        if rd < tiny::<T>() {
            return Ok(*d);
        }
        let (td_max, _) = self.theta_d(self.theta_max);
        if !(rd < td_max) {
            return Err(beyond);
        }
        // theta_d is increasing on [0, theta_max): Newton from the equidistant guess, kept
        // inside by bisection where a step leaves it.
        let (mut lo, mut hi) = (T::zero(), self.theta_max);
        let mut theta = rd.min(self.theta_max * T::lit(0.5));
        for _ in 0..MAX_UNDISTORT_ITERATIONS {
            let (td, dtd) = self.theta_d(theta);
            let f = td - rd;
            if f.abs() <= tol {
                let r = theta.tan();
                return Ok(d * (r / rd));
            }
            if f > T::zero() {
                hi = theta;
            } else {
                lo = theta;
            }
            let next = theta - f / dtd;
            theta = if dtd > T::zero() && next > lo && next < hi { next } else { (lo + hi) * T::lit(0.5) };
        }
        Err(Error::NotConverged { what: "fisheye undistortion", iterations: MAX_UNDISTORT_ITERATIONS })
    }
}

/// The first zero of `d theta_d / d theta = 1 + 3 k1 t^2 + 5 k2 t^4 + 7 k3 t^6 + 9 k4 t^8` in
/// `(0, pi/2)`, or `pi/2`: sampled in 256 steps of `theta`, the sign change bisected.
fn monotonic_limit<T: Real>(k: &[T; 4]) -> T {
    let half_pi = T::frac_pi_2();
    let deriv = |t: T| {
        let t2 = t * t;
        T::one()
            + t2 * (T::lit(3.0) * k[0]
                + t2 * (T::lit(5.0) * k[1] + t2 * (T::lit(7.0) * k[2] + t2 * T::lit(9.0) * k[3])))
    };
    let steps = 256usize;
    let mut prev = T::zero();
    for i in 1..=steps {
        let t = half_pi * T::from_count(i) / T::from_count(steps);
        if !(deriv(t) > T::zero()) {
            let (mut a, mut b) = (prev, t);
            for _ in 0..64 {
                let m = (a + b) * T::lit(0.5);
                if deriv(m) > T::zero() {
                    a = m;
                } else {
                    b = m;
                }
            }
            return a;
        }
        prev = t;
    }
    half_pi
}
