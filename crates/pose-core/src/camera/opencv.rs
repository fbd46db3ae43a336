//! OpenCV's full distortion model, as `cv::projectPoints` evaluates it (calib3d, "Detailed
//! description"): rational radial terms, tangential, thin prism, and a tilted sensor. With
//! `r^2 = x^2 + y^2` on the normalized plane,
//!
//! ```text
//! x'' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2) + s1 r^2 + s2 r^4
//! y'' = y (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y + s3 r^2 + s4 r^4
//! [x''', y''', 1] ~ T(tau_x, tau_y) [x'', y'', 1]
//! ```
//!
//! `T` is OpenCV's `computeTiltProjectionMatrix`: the sensor turned by `tau_x` about x, then
//! `tau_y` about y, and projected back along the optical axis. The coefficient vectors are
//! OpenCV's `distCoeffs` of 4, 5, 8, 12 or 14 values, `(k1, k2, p1, p2[, k3[, k4, k5, k6[, s1,
//! s2, s3, s4[, tau_x, tau_y]]]])`. Where only `k1, k2, p1, p2, k3` are nonzero
//! [`Distortion::from_coefficients`](super::Distortion::from_coefficients) keeps
//! [`BrownConrady`](super::BrownConrady), the same numbers on a shorter path.
//!
//! Undistortion removes the tilt exactly (the inverse homography), then solves the rest by
//! Newton's method with the analytic Jacobian and step halving, to the caller's tolerance or an
//! error ([`Error::NotConverged`]; a fold, where the Jacobian's determinant reaches zero, is
//! [`Error::Degenerate`]).

use super::distortion::{newton_2d, LANES};
use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

/// OpenCV's full model; see the module docs.
///
/// ```
/// use pose_core::camera::FullOpenCv;
/// use nalgebra::Vector2;
/// // A rational lens (8 coefficients, CALIB_RATIONAL_MODEL).
/// let d = FullOpenCv::from_opencv(&[0.1_f64, -0.05, 1e-3, -5e-4, 0.0, 0.4, -0.02, 0.01]).unwrap();
/// let m = Vector2::new(0.3, -0.2);
/// assert!((d.undistort(&d.distort(&m), 1e-14).unwrap() - m).amax() < 1e-13);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FullOpenCv<T> {
    /// Radial `k1..k6` (numerator `k1..k3`, denominator `k4..k6`).
    pub k: [T; 6],
    /// Tangential `p1, p2`.
    pub p: [T; 2],
    /// Thin prism `s1..s4`.
    pub s: [T; 4],
    /// Sensor tilt `tau_x, tau_y`, radians.
    pub tau: [T; 2],
    /// `T(tau_x, tau_y)` and its inverse (`None` without tilt).
    tilt: Option<(Matrix3<T>, Matrix3<T>)>,
}

/// The fold error of the full model's undistortion.
const FOLDS: Error =
    Error::Degenerate { reason: "the lens distortion folds the image here (its Jacobian is singular)" };

impl<T: Real> FullOpenCv<T> {
    /// The lengths of OpenCV's `distCoeffs` vectors.
    ///
    /// ```
    /// use pose_core::camera::FullOpenCv;
    /// assert_eq!(FullOpenCv::<f64>::LENGTHS, [4, 5, 8, 12, 14]);
    /// ```
    pub const LENGTHS: [usize; 5] = [4, 5, 8, 12, 14];

    /// From an OpenCV `distCoeffs` vector of 4, 5, 8, 12 or 14 values, all finite.
    ///
    /// ```
    /// use pose_core::camera::FullOpenCv;
    /// assert!(FullOpenCv::from_opencv(&[0.0_f64; 14]).is_ok());
    /// assert!(FullOpenCv::from_opencv(&[0.0_f64; 6]).is_err()); // no model has 6
    /// assert!(FullOpenCv::from_opencv(&[f64::NAN, 0.0, 0.0, 0.0]).is_err());
    /// ```
    pub fn from_opencv(c: &[T]) -> Result<Self> {
        if !Self::LENGTHS.contains(&c.len()) {
            return Err(Error::InvalidArgument {
                what: "distortion coefficients",
                reason: "expected 4, 5, 8, 12 or 14 values (OpenCV's distCoeffs: k1, k2, p1, p2, k3, \
                         k4, k5, k6, s1, s2, s3, s4, tau_x, tau_y)",
            });
        }
        if !all_finite(c) {
            return Err(Error::NonFinite { what: "distortion coefficients" });
        }
        let at = |i: usize| c.get(i).copied().unwrap_or_else(T::zero);
        let tau = [at(12), at(13)];
        let tilt = if tau[0] == T::zero() && tau[1] == T::zero() {
            None
        } else {
            let t = tilt_matrix(tau[0], tau[1]);
            let inv = t.try_inverse().ok_or(Error::InvalidArgument {
                what: "distortion coefficients",
                reason: "the sensor tilt (tau_x, tau_y) is singular",
            })?;
            Some((t, inv))
        };
        Ok(Self {
            k: [at(0), at(1), at(4), at(5), at(6), at(7)],
            p: [at(2), at(3)],
            s: [at(8), at(9), at(10), at(11)],
            tau,
            tilt,
        })
    }

    /// OpenCV's 14-value `distCoeffs`.
    ///
    /// ```
    /// use pose_core::camera::FullOpenCv;
    /// let c = [0.1_f64, -0.05, 1e-3, -5e-4, 0.01, 0.4, -0.02, 0.01, 1e-3, 2e-4, -1e-3, 3e-4, 0.01, -0.02];
    /// assert_eq!(FullOpenCv::from_opencv(&c).unwrap().to_opencv(), c);
    /// ```
    pub fn to_opencv(&self) -> [T; 14] {
        let (k, p, s, t) = (&self.k, &self.p, &self.s, &self.tau);
        [k[0], k[1], p[0], p[1], k[2], k[3], k[4], k[5], s[0], s[1], s[2], s[3], t[0], t[1]]
    }

    /// The shortest of OpenCV's lengths that holds every nonzero coefficient (4 at least).
    ///
    /// ```
    /// use pose_core::camera::FullOpenCv;
    /// let mut c = [0.0_f64; 14];
    /// c[5] = 0.3; // k4
    /// assert_eq!(FullOpenCv::from_opencv(&c).unwrap().opencv_len(), 8);
    /// ```
    pub fn opencv_len(&self) -> usize {
        let c = self.to_opencv();
        let last = c.iter().rposition(|x| *x != T::zero()).map_or(0, |i| i + 1);
        Self::LENGTHS.iter().copied().find(|n| *n >= last).unwrap_or(14)
    }

    /// The untilted part: `(x'', y'')`, the radial ratio `R`, its derivative in `r^2`, and `r^2`.
    #[inline]
    fn untilted(&self, m: &Vector2<T>) -> (Vector2<T>, T, T, T) {
        let (k, p, s) = (&self.k, &self.p, &self.s);
        let (x, y) = (m.x, m.y);
        let two = T::lit(2.0);
        let r2 = x * x + y * y;
        let r4 = r2 * r2;
        let num = T::one() + r2 * (k[0] + r2 * (k[1] + r2 * k[2]));
        let den = T::one() + r2 * (k[3] + r2 * (k[4] + r2 * k[5]));
        let dnum = k[0] + r2 * (two * k[1] + T::lit(3.0) * r2 * k[2]);
        let dden = k[3] + r2 * (two * k[4] + T::lit(3.0) * r2 * k[5]);
        let ratio = num / den;
        let dratio = (dnum * den - num * dden) / (den * den);
        let a1 = two * x * y;
        let out = Vector2::new(
            x * ratio + p[0] * a1 + p[1] * (r2 + two * x * x) + s[0] * r2 + s[1] * r4,
            y * ratio + p[0] * (r2 + two * y * y) + p[1] * a1 + s[2] * r2 + s[3] * r4,
        );
        (out, ratio, dratio, r2)
    }

    /// Jacobian of the untilted part at `m`, from [`FullOpenCv::untilted`]'s ratio and derivative.
    // Inlined into the lanes' AVX2 copy; not on the firmware, whose code size it would grow.
    #[cfg_attr(not(target_arch = "arm"), inline)]
    fn untilted_jacobian(&self, m: &Vector2<T>, ratio: T, dratio: T, r2: T) -> Matrix2<T> {
        let (p, s) = (&self.p, &self.s);
        let (x, y) = (m.x, m.y);
        let two = T::lit(2.0);
        let (sx, sy) = (s[0] + two * s[1] * r2, s[2] + two * s[3] * r2);
        let cross = two * x * y * dratio + two * p[0] * x + two * p[1] * y;
        Matrix2::new(
            ratio + two * x * x * dratio + two * p[0] * y + T::lit(6.0) * p[1] * x + two * x * sx,
            cross + two * y * sx,
            cross + two * x * sy,
            ratio + two * y * y * dratio + T::lit(6.0) * p[0] * y + two * p[1] * x + two * y * sy,
        )
    }

    /// Distorts a normalized point, in OpenCV's order of operations (the tilt last; where the
    /// tilted plane's third coordinate is zero OpenCV divides by one, and so does this).
    ///
    /// ```
    /// use pose_core::camera::FullOpenCv;
    /// use nalgebra::Vector2;
    /// // k4 alone: x / (1 + k4 r^2); r^2 = 0.25.
    /// let d = FullOpenCv::from_opencv(&[0.0_f64, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0]).unwrap();
    /// assert!((d.distort(&Vector2::new(0.5, 0.0)).x - 0.5 / 1.05).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn distort(&self, m: &Vector2<T>) -> Vector2<T> {
        let (u, _, _, _) = self.untilted(m);
        match &self.tilt {
            None => u,
            Some((t, _)) => dehomogenize(&(t * Vector3::new(u.x, u.y, T::one()))),
        }
    }

    /// Jacobian of [`FullOpenCv::distort`] with respect to the normalized point.
    ///
    /// ```
    /// use pose_core::camera::FullOpenCv;
    /// use nalgebra::Vector2;
    /// let c = [0.1_f64, -0.05, 1e-3, -5e-4, 0.01, 0.4, -0.02, 0.01, 1e-3, 2e-4, -1e-3, 3e-4, 0.01, -0.02];
    /// let d = FullOpenCv::from_opencv(&c).unwrap();
    /// let (m, h) = (Vector2::new(0.3, -0.2), 1e-6);
    /// for (k, e) in [Vector2::new(h, 0.0), Vector2::new(0.0, h)].iter().enumerate() {
    ///     let fd = (d.distort(&(m + e)) - d.distort(&(m - e))) / (2.0 * h);
    ///     assert!((d.jacobian(&m).column(k) - fd).amax() < 1e-8);
    /// }
    /// ```
    pub fn jacobian(&self, m: &Vector2<T>) -> Matrix2<T> {
        let (u, ratio, dratio, r2) = self.untilted(m);
        let j0 = self.untilted_jacobian(m, ratio, dratio, r2);
        match &self.tilt {
            None => j0,
            Some((t, _)) => tilt_jacobian(t, &u) * j0,
        }
    }

    /// The derivatives of [`FullOpenCv::distort`] at `m` with respect to the first
    /// `out.len()` (at most 14) coefficients in OpenCV's `distCoeffs` order (`k1, k2, p1, p2,
    /// k3, k4, k5, k6, s1..s4, tau_x, tau_y`), one column each; nonzero where a coefficient is
    /// zero too (what a calibration estimating it needs). `cv::projectPoints`' `dpddist`.
    ///
    /// ```
    /// use pose_core::camera::FullOpenCv;
    /// use nalgebra::Vector2;
    /// let c = [0.1_f64, -0.05, 1e-3, -5e-4, 0.01, 0.4, -0.02, 0.01, 1e-3, 2e-4, -1e-3, 3e-4, 0.01, -0.02];
    /// let m = Vector2::new(0.3, -0.2);
    /// let mut cols = [Vector2::zeros(); 14];
    /// FullOpenCv::from_opencv(&c).unwrap().coefficient_jacobian(&m, &mut cols);
    /// for i in 0..14 {
    ///     let (mut a, mut b, h) = (c, c, 1e-7);
    ///     a[i] += h;
    ///     b[i] -= h;
    ///     let fd = (FullOpenCv::from_opencv(&a).unwrap().distort(&m) - FullOpenCv::from_opencv(&b).unwrap().distort(&m)) / (2.0 * h);
    ///     assert!((cols[i] - fd).amax() < 1e-8, "coefficient {i}");
    /// }
    /// ```
    pub fn coefficient_jacobian(&self, m: &Vector2<T>, out: &mut [Vector2<T>]) {
        let (x, y) = (m.x, m.y);
        let two = T::lit(2.0);
        let k = &self.k;
        let n = out.len().min(14);
        let r2 = x * x + y * y;
        let r4 = r2 * r2;
        let r6 = r4 * r2;
        // d ratio / d k1..k3 = r^2k / den; d ratio / d k4..k6 = -ratio r^2k / den. The ratio
        // and the untilted point only where a column needs them (a calibration of k1, k2 asks
        // for two columns at every point of every iteration).
        let iden = T::one() / (T::one() + r2 * (k[3] + r2 * (k[4] + r2 * k[5])));
        let (n1, n2, n3) = (r2 * iden, r4 * iden, r6 * iden);
        let need_u = n > 5 || self.tilt.is_some();
        let (u, ratio) = if need_u {
            let (u, ratio, _, _) = self.untilted(m);
            (u, ratio)
        } else {
            (*m, T::zero())
        };
        let z = T::zero();
        let tj = self.tilt.map(|(t, _)| tilt_jacobian(&t, &u));
        for (i, o) in out.iter_mut().enumerate().take(n.min(12)) {
            let c = match i {
                0 => Vector2::new(x * n1, y * n1),
                1 => Vector2::new(x * n2, y * n2),
                2 => Vector2::new(two * x * y, r2 + two * y * y),
                3 => Vector2::new(r2 + two * x * x, two * x * y),
                4 => Vector2::new(x * n3, y * n3),
                5 => Vector2::new(x, y) * (-ratio * n1),
                6 => Vector2::new(x, y) * (-ratio * n2),
                7 => Vector2::new(x, y) * (-ratio * n3),
                8 => Vector2::new(r2, z),
                9 => Vector2::new(r4, z),
                10 => Vector2::new(z, r2),
                _ => Vector2::new(z, r4),
            };
            *o = match &tj {
                None => c,
                Some(j) => j * c,
            };
        }
        if n > 12 {
            // d dehomogenize(T(tau) [u; 1]) / d tau = D(v) (dT/dtau) [u; 1], v = T [u; 1].
            let (t, dtx, dty) = tilt_matrix_derivatives(self.tau[0], self.tau[1]);
            let uh = Vector3::new(u.x, u.y, T::one());
            let v = t * uh;
            let iz = if v.z != T::zero() { T::one() / v.z } else { T::one() };
            let d = |dv: Vector3<T>| {
                if v.z != T::zero() {
                    Vector2::new((dv.x - v.x * iz * dv.z) * iz, (dv.y - v.y * iz * dv.z) * iz)
                } else {
                    Vector2::new(dv.x, dv.y)
                }
            };
            out[12] = d(dtx * uh);
            if n > 13 {
                out[13] = d(dty * uh);
            }
        }
    }

    /// Undistorts a normalized point to `tol` (normalized units); see the module docs.
    ///
    /// ```
    /// use pose_core::camera::FullOpenCv;
    /// use nalgebra::Vector2;
    /// let c = [-0.3_f64, 0.1, 1e-3, -5e-4, 0.0, 0.0, 0.0, 0.0, 2e-3, 0.0, -1e-3, 0.0, 0.02, -0.01];
    /// let d = FullOpenCv::from_opencv(&c).unwrap();
    /// let m = Vector2::new(-0.4, 0.25);
    /// assert!((d.undistort(&d.distort(&m), 1e-14).unwrap() - m).amax() < 1e-12);
    /// assert!(d.undistort(&Vector2::new(f64::NAN, 0.0), 1e-14).is_err());
    /// ```
    pub fn undistort(&self, d: &Vector2<T>, tol: T) -> Result<Vector2<T>> {
        if !all_finite(d.as_slice()) {
            return Err(Error::NonFinite { what: "image point" });
        }
        let target = match &self.tilt {
            None => *d,
            Some((_, inv)) => {
                let v = inv * Vector3::new(d.x, d.y, T::one());
                if v.z == T::zero() {
                    return Err(FOLDS);
                }
                dehomogenize(&v)
            }
        };
        // The radial part's first-order inverse as the start.
        let (_, r0, _, _) = self.untilted(&target);
        let x0 = if r0 > T::zero() && r0.finite() { target / r0 } else { target };
        let f = |x: &Vector2<T>| {
            let (u, ratio, dratio, r2) = self.untilted(x);
            (u, (ratio, dratio, r2))
        };
        let jac = |x: &Vector2<T>, s: &(T, T, T)| self.untilted_jacobian(x, s.0, s.1, s.2);
        newton_2d(x0, &target, tol, f, jac, FOLDS, "OpenCV-model undistortion")
    }

    /// [`FullOpenCv::undistort`] of many points, [`LANES`] at a time, into `out` (`d.len()` of
    /// them): the tilt removed, then 2D Newton from the radial part's first-order inverse, a
    /// fixed [`LANE_STEPS_2D`] steps in every lane without branches, then each lane checked
    /// (residual within `tol`, the Jacobian's determinant positive, finite) and solved again by
    /// [`FullOpenCv::undistort`] where it fails, whose results and errors are the reference.
    /// What the pixel path runs for this model (`solve::normalize_pixels`).
    ///
    /// ```
    /// use pose_core::camera::FullOpenCv;
    /// use nalgebra::Vector2;
    /// let c = [-0.28_f64, 0.07, 0.0018, -0.0003, 0.05, 0.12, -0.02, 0.01, 0.002, -0.0004, -0.0015, 0.0003, 0.01, -0.015];
    /// let f = FullOpenCv::from_opencv(&c).unwrap();
    /// let m: Vec<_> = (0..11).map(|i| Vector2::new(0.08 * i as f64 - 0.4, 0.3 - 0.05 * i as f64)).collect();
    /// let d: Vec<_> = m.iter().map(|x| f.distort(x)).collect();
    /// let mut out = vec![Vector2::zeros(); 11];
    /// f.undistort_lanes(&d, 1e-14, &mut out).unwrap();
    /// assert!(m.iter().zip(&out).all(|(a, b)| (a - b).amax() < 1e-13));
    /// ```
    pub fn undistort_lanes(&self, d: &[Vector2<T>], tol: T, out: &mut [Vector2<T>]) -> Result<()> {
        // In AVX2 where the CPU has it (crate::wide; the same bits).
        crate::wide::run(|| self.lanes(d, tol, out))
    }

    #[cfg_attr(not(target_arch = "arm"), inline(always))]
    pub(crate) fn lanes(&self, d: &[Vector2<T>], tol: T, out: &mut [Vector2<T>]) -> Result<()> {
        if out.len() != d.len() {
            return Err(Error::InvalidArgument {
                what: "undistort_lanes",
                reason: "as many outputs as points",
            });
        }
        let mut chunks = d.chunks_exact(LANES);
        let mut outs = out.chunks_exact_mut(LANES);
        for (c, o) in (&mut chunks).zip(&mut outs) {
            let target: [Vector2<T>; LANES] = core::array::from_fn(|l| match &self.tilt {
                None => c[l],
                Some((_, inv)) => dehomogenize(&(inv * Vector3::new(c[l].x, c[l].y, T::one()))),
            });
            let mut x: [Vector2<T>; LANES] = core::array::from_fn(|l| {
                let (_, r0, _, _) = self.untilted(&target[l]);
                target[l] / r0
            });
            for _ in 0..LANE_STEPS_2D {
                for l in 0..LANES {
                    let (u, ratio, dratio, r2) = self.untilted(&x[l]);
                    let j = self.untilted_jacobian(&x[l], ratio, dratio, r2);
                    let res = u - target[l];
                    let det = j[(0, 0)] * j[(1, 1)] - j[(0, 1)] * j[(1, 0)];
                    x[l] -= Vector2::new(
                        j[(1, 1)] * res.x - j[(0, 1)] * res.y,
                        j[(0, 0)] * res.y - j[(1, 0)] * res.x,
                    ) / det;
                }
            }
            for l in 0..LANES {
                let (u, ratio, dratio, r2) = self.untilted(&x[l]);
                let j = self.untilted_jacobian(&x[l], ratio, dratio, r2);
                let ok =
                    (u - target[l]).amax() <= tol && j.determinant() > T::EPS && all_finite(x[l].as_slice());
                o[l] = if ok { x[l] } else { self.undistort(&c[l], tol)? };
            }
        }
        for (c, o) in chunks.remainder().iter().zip(outs.into_remainder()) {
            *o = self.undistort(c, tol)?;
        }
        Ok(())
    }
}

/// Newton steps of every lane of [`FullOpenCv::undistort_lanes`]: from the first-order inverse
/// the 2D iteration's error squares each step; five leave a margin over the lenses of real
/// calibrations (a lane that needs more is solved again on its own).
pub const LANE_STEPS_2D: usize = 5;

impl<T: Real> From<super::BrownConrady<T>> for FullOpenCv<T> {
    /// The same lens as the full model (the terms beyond Brown-Conrady's zero).
    ///
    /// ```
    /// use pose_core::camera::{BrownConrady, FullOpenCv};
    /// use nalgebra::Vector2;
    /// let b = BrownConrady::new(-0.2_f64, 0.05, 1e-3, -2e-3, 0.01).unwrap();
    /// let m = Vector2::new(0.3, -0.2);
    /// assert!((FullOpenCv::from(b).distort(&m) - b.distort(&m)).amax() < 1e-16);
    /// ```
    fn from(b: super::BrownConrady<T>) -> Self {
        let z = T::zero();
        Self { k: [b.k1, b.k2, b.k3, z, z, z], p: [b.p1, b.p2], s: [z; 4], tau: [z; 2], tilt: None }
    }
}

/// `[v.x, v.y] / v.z`, or `[v.x, v.y]` where `v.z` is zero (OpenCV's `invProj`).
#[inline]
fn dehomogenize<T: Real>(v: &Vector3<T>) -> Vector2<T> {
    let inv = if v.z != T::zero() { T::one() / v.z } else { T::one() };
    Vector2::new(v.x * inv, v.y * inv)
}

/// Jacobian of `dehomogenize(T [u; 1])` with respect to `u`.
fn tilt_jacobian<T: Real>(t: &Matrix3<T>, u: &Vector2<T>) -> Matrix2<T> {
    let v = t * Vector3::new(u.x, u.y, T::one());
    if v.z == T::zero() {
        return Matrix2::new(t[(0, 0)], t[(0, 1)], t[(1, 0)], t[(1, 1)]);
    }
    let iz = T::one() / v.z;
    let iz2 = iz * iz;
    Matrix2::new(
        (t[(0, 0)] * v.z - v.x * t[(2, 0)]) * iz2,
        (t[(0, 1)] * v.z - v.x * t[(2, 1)]) * iz2,
        (t[(1, 0)] * v.z - v.y * t[(2, 0)]) * iz2,
        (t[(1, 1)] * v.z - v.y * t[(2, 1)]) * iz2,
    )
}

/// OpenCV's `computeTiltProjectionMatrix(tau_x, tau_y)` and its derivatives in `tau_x` and
/// `tau_y` (its `dMatTiltdTauX`, `dMatTiltdTauY`).
fn tilt_matrix_derivatives<T: Real>(tau_x: T, tau_y: T) -> (Matrix3<T>, Matrix3<T>, Matrix3<T>) {
    let (z, o) = (T::zero(), T::one());
    let (cx, sx) = (tau_x.cos(), tau_x.sin());
    let (cy, sy) = (tau_y.cos(), tau_y.sin());
    let rot_x = Matrix3::new(o, z, z, z, cx, sx, z, -sx, cx);
    let rot_y = Matrix3::new(cy, z, -sy, z, o, z, sy, z, cy);
    let d_rot_x = Matrix3::new(z, z, z, z, -sx, cx, z, -cx, -sx);
    let d_rot_y = Matrix3::new(-sy, z, -cy, z, z, z, cy, z, -sy);
    let rot_xy = rot_y * rot_x;
    let proj =
        |r: &Matrix3<T>, one: T| Matrix3::new(r[(2, 2)], z, -r[(0, 2)], z, r[(2, 2)], -r[(1, 2)], z, z, one);
    let proj_z = proj(&rot_xy, o);
    let (drx, dry) = (rot_y * d_rot_x, d_rot_y * rot_x);
    (proj_z * rot_xy, proj(&drx, z) * rot_xy + proj_z * drx, proj(&dry, z) * rot_xy + proj_z * dry)
}

/// OpenCV's `computeTiltProjectionMatrix(tau_x, tau_y)`.
fn tilt_matrix<T: Real>(tau_x: T, tau_y: T) -> Matrix3<T> {
    let (z, o) = (T::zero(), T::one());
    let (cx, sx) = (tau_x.cos(), tau_x.sin());
    let (cy, sy) = (tau_y.cos(), tau_y.sin());
    let rot_x = Matrix3::new(o, z, z, z, cx, sx, z, -sx, cx);
    let rot_y = Matrix3::new(cy, z, -sy, z, o, z, sy, z, cy);
    let rot_xy = rot_y * rot_x;
    let proj_z =
        Matrix3::new(rot_xy[(2, 2)], z, -rot_xy[(0, 2)], z, rot_xy[(2, 2)], -rot_xy[(1, 2)], z, z, o);
    proj_z * rot_xy
}
