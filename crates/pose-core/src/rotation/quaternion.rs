//! Unit quaternions `q = (w, x, y, z)`, scalar first (the seeds' convention).
//!
//! A unit quaternion `q = (cos(theta/2), sin(theta/2) u)` turns a point by the sandwich
//! `q p q*` (paper eq. 10, thesis 1.7.3): a right-handed rotation by `theta` about `u`.
//! `q` and `-q` are the same rotation; conversions from matrices return the one with `w >= 0`.

use super::so3::{sinc, Rotation};
use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix3, Vector3};

/// A unit quaternion `(w, x, y, z)`: a rotation.
///
/// Constructors from raw numbers validate ([`UnitQuaternion::try_new`]); use
/// [`UnitQuaternion::normalize`] to accept any non-zero quaternion.
///
/// ```
/// use pose_core::UnitQuaternion;
/// let q = UnitQuaternion::try_new(1.0_f64, 0.0, 0.0, 0.0).unwrap();
/// assert_eq!(q, UnitQuaternion::identity());
/// assert!(UnitQuaternion::<f64>::try_new(0.0, 0.0, 0.0, 0.0).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitQuaternion<T> {
    w: T,
    x: T,
    y: T,
    z: T,
}

/// Hamilton product of raw quaternions `(w, x, y, z)`, paper eq. (8) (its `z3` line has a
/// sign typo, `-a1 z2`; this is the correct `+a1 z2`).
#[inline(always)]
pub(crate) fn qmul<T: Real>(a: [T; 4], b: [T; 4]) -> [T; 4] {
    let [a1, x1, y1, z1] = a;
    let [a2, x2, y2, z2] = b;
    [
        a1 * a2 - x1 * x2 - y1 * y2 - z1 * z2,
        a1 * x2 + x1 * a2 + y1 * z2 - z1 * y2,
        a1 * y2 - x1 * z2 + y1 * a2 + z1 * x2,
        a1 * z2 + x1 * y2 - y1 * x2 + z1 * a2,
    ]
}

impl<T: Real> UnitQuaternion<T> {
    /// The identity rotation `(1, 0, 0, 0)`.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// assert_eq!(UnitQuaternion::<f32>::identity().wxyz(), [1.0, 0.0, 0.0, 0.0]);
    /// ```
    pub fn identity() -> Self {
        Self { w: T::one(), x: T::zero(), y: T::zero(), z: T::zero() }
    }

    /// Builds from components `(w, x, y, z)` that must form a unit quaternion: a NaN or
    /// infinite component, a zero quaternion, or a norm further than
    /// [`Real::unit_tolerance`] from 1 is an error. The accepted value is renormalised.
    ///
    /// ```
    /// use pose_core::{UnitQuaternion, Error};
    /// let q = UnitQuaternion::try_new(0.5_f64, 0.5, 0.5, 0.5).unwrap();
    /// assert_eq!(q.w(), 0.5);
    /// assert!(matches!(UnitQuaternion::try_new(1.0_f64, 1.0, 0.0, 0.0), Err(Error::NotUnit { .. })));
    /// assert!(matches!(UnitQuaternion::try_new(f64::NAN, 1.0, 0.0, 0.0), Err(Error::NonFinite { .. })));
    /// ```
    pub fn try_new(w: T, x: T, y: T, z: T) -> Result<Self> {
        let q = Self::normalize(w, x, y, z)?;
        let n = (w * w + x * x + y * y + z * z).fsqrt();
        if (n - T::one()).abs() > T::unit_tolerance() {
            return Err(Error::NotUnit { what: "quaternion", norm: n.to_f64() });
        }
        Ok(q)
    }

    /// Builds from any non-zero finite quaternion `(w, x, y, z)` by dividing by its norm.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// let q = UnitQuaternion::normalize(2.0_f64, 0.0, 0.0, 0.0).unwrap();
    /// assert_eq!(q, UnitQuaternion::identity());
    /// ```
    pub fn normalize(w: T, x: T, y: T, z: T) -> Result<Self> {
        if !all_finite(&[w, x, y, z]) {
            return Err(Error::NonFinite { what: "quaternion" });
        }
        // Scale first so that the squares can neither overflow nor underflow.
        let m = w.abs().max(x.abs()).max(y.abs()).max(z.abs());
        if m == T::zero() {
            return Err(Error::Zero { what: "quaternion" });
        }
        let (w, x, y, z) = (w / m, x / m, y / m, z / m);
        let n = (w * w + x * x + y * y + z * z).fsqrt();
        Ok(Self { w: w / n, x: x / n, y: y / n, z: z / n })
    }

    /// Builds without any check. The caller guarantees a unit, finite quaternion.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// let q = UnitQuaternion::new_unchecked(0.0_f64, 1.0, 0.0, 0.0);
    /// assert_eq!(q.angle(), core::f64::consts::PI);
    /// ```
    pub fn new_unchecked(w: T, x: T, y: T, z: T) -> Self {
        Self { w, x, y, z }
    }

    /// The rotation by `angle` (radians, right-handed) about `axis`, which must be non-zero
    /// and finite; it is normalised here.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let q = UnitQuaternion::from_axis_angle(&Vector3::new(0.0, 0.0, 2.0), core::f64::consts::PI).unwrap();
    /// assert!((q.z() - 1.0).abs() < 1e-15 && q.w().abs() < 1e-15);
    /// ```
    pub fn from_axis_angle(axis: &Vector3<T>, angle: T) -> Result<Self> {
        if !all_finite(axis.as_slice()) || !angle.finite() {
            return Err(Error::NonFinite { what: "axis-angle" });
        }
        let m = axis.amax();
        if m == T::zero() {
            return Err(Error::Zero { what: "rotation axis" });
        }
        let u = (axis / m).normalize();
        let half = angle * T::lit(0.5);
        let s = half.sin();
        Ok(Self { w: half.cos(), x: u.x * s, y: u.y * s, z: u.z * s })
    }

    /// The exponential map: the rotation by `|v|` about `v` (a rotation vector, radians).
    /// Exact at and near `v = 0` (no division by `|v|`).
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let q = UnitQuaternion::from_rotation_vector(&Vector3::new(0.0_f64, 0.0, 0.0)).unwrap();
    /// assert_eq!(q, UnitQuaternion::identity());
    /// ```
    pub fn from_rotation_vector(v: &Vector3<T>) -> Result<Self> {
        if !all_finite(v.as_slice()) {
            return Err(Error::NonFinite { what: "rotation vector" });
        }
        Ok(Self::exp_unchecked(v))
    }

    /// exp without the finiteness check (callers inside the crate that already checked).
    pub(crate) fn exp_unchecked(v: &Vector3<T>) -> Self {
        let half = T::lit(0.5);
        let theta = v.norm();
        // sin(theta/2)/theta = sinc(theta/2)/2, accurate down to theta = 0.
        let k = sinc(theta * half) * half;
        Self { w: (theta * half).cos(), x: v.x * k, y: v.y * k, z: v.z * k }
    }

    /// The logarithm: the rotation vector `theta u` with `theta` in `[0, pi]`.
    /// `2 atan2(|v|, w)` with `w >= 0` keeps full precision near 0 and near pi, where
    /// `acos` of the trace does not (docs/numerics.md).
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let v = Vector3::new(0.3_f64, -0.2, 3.0);
    /// let q = UnitQuaternion::from_rotation_vector(&v).unwrap();
    /// assert!((q.to_rotation_vector() - v).norm() < 1e-14);
    /// ```
    pub fn to_rotation_vector(&self) -> Vector3<T> {
        let (w, v) = if self.w < T::zero() {
            (-self.w, Vector3::new(-self.x, -self.y, -self.z))
        } else {
            (self.w, Vector3::new(self.x, self.y, self.z))
        };
        let s = v.norm();
        // theta / s = 2 atan2(s, w) / s: atan2 and the division are accurate for every s > 0;
        // s = 0 is the identity (w = 1), where the limit is 2 / w.
        let k = if s == T::zero() { T::lit(2.0) / w } else { T::lit(2.0) * s.atan2(w) / s };
        v * k
    }

    /// The rotation scaled along its own geodesic, `exp(t log q)` (scipy's `Rotation.__pow__`):
    /// `t = 0` the identity, `1` itself, `-1` the inverse (exact, by the conjugate), otherwise
    /// the rotation vector of angle in `[0, pi]` scaled by `t`. An error for a non-finite `t`.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let q = UnitQuaternion::from_rotation_vector(&Vector3::new(0.0, 0.0, 0.6_f64)).unwrap();
    /// assert!((q.powf(0.5).unwrap().to_rotation_vector() - Vector3::new(0.0, 0.0, 0.3)).norm() < 1e-16);
    /// assert_eq!(q.powf(-1.0).unwrap(), q.conjugate());
    /// ```
    pub fn powf(&self, t: T) -> Result<Self> {
        if !t.finite() {
            return Err(Error::NonFinite { what: "exponent" });
        }
        if t == T::zero() {
            Ok(Self::identity())
        } else if t == T::one() {
            Ok(*self)
        } else if t == -T::one() {
            Ok(self.conjugate())
        } else {
            Self::from_rotation_vector(&(self.to_rotation_vector() * t))
        }
    }

    /// (unit axis, angle in `[0, pi]`), from the rotation vector (the z axis for the identity,
    /// as [`Rotation::to_axis_angle`]).
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let q = UnitQuaternion::from_rotation_vector(&Vector3::new(0.0, 0.0, -0.5_f64)).unwrap();
    /// assert_eq!(q.to_axis_angle(), (Vector3::new(0.0, 0.0, -1.0), 0.5));
    /// ```
    pub fn to_axis_angle(&self) -> (Vector3<T>, T) {
        let w = self.to_rotation_vector();
        let th = w.norm();
        if th == T::zero() {
            (Vector3::z(), th)
        } else {
            (w / th, th)
        }
    }

    /// Components `[w, x, y, z]`.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// assert_eq!(UnitQuaternion::try_new(0.5_f64, 0.5, 0.5, 0.5).unwrap().wxyz(), [0.5; 4]);
    /// ```
    pub fn wxyz(&self) -> [T; 4] {
        [self.w, self.x, self.y, self.z]
    }
    /// Components `[x, y, z, w]` (scipy's and glam's order).
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// let q = UnitQuaternion::new_unchecked(0.6_f64, 0.8, 0.0, 0.0);
    /// assert_eq!(q.xyzw(), [0.8, 0.0, 0.0, 0.6]); // scipy's as_quat() order
    /// ```
    pub fn xyzw(&self) -> [T; 4] {
        [self.x, self.y, self.z, self.w]
    }
    /// Scalar part.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// assert_eq!(UnitQuaternion::new_unchecked(0.6_f64, 0.8, 0.0, 0.0).w(), 0.6);
    /// ```
    pub fn w(&self) -> T {
        self.w
    }
    /// First vector component.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// assert_eq!(UnitQuaternion::new_unchecked(0.6_f64, 0.8, 0.0, 0.0).x(), 0.8);
    /// ```
    pub fn x(&self) -> T {
        self.x
    }
    /// Second vector component.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// assert_eq!(UnitQuaternion::new_unchecked(0.6_f64, 0.0, 0.8, 0.0).y(), 0.8);
    /// ```
    pub fn y(&self) -> T {
        self.y
    }
    /// Third vector component.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// assert_eq!(UnitQuaternion::new_unchecked(0.6_f64, 0.0, 0.0, 0.8).z(), 0.8);
    /// ```
    pub fn z(&self) -> T {
        self.z
    }
    /// Vector part `(x, y, z)`.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// assert_eq!(UnitQuaternion::new_unchecked(0.6_f64, 0.0, 0.0, 0.8).vector(), nalgebra::Vector3::new(0.0, 0.0, 0.8));
    /// ```
    pub fn vector(&self) -> Vector3<T> {
        Vector3::new(self.x, self.y, self.z)
    }

    /// The conjugate `(w, -x, -y, -z)`, which is the inverse rotation.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// assert_eq!(UnitQuaternion::new_unchecked(0.6_f64, 0.0, 0.0, 0.8).conjugate().wxyz(), [0.6, 0.0, 0.0, -0.8]);
    /// ```
    pub fn conjugate(&self) -> Self {
        Self { w: self.w, x: -self.x, y: -self.y, z: -self.z }
    }
    /// The inverse rotation (the conjugate).
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// let q = UnitQuaternion::new_unchecked(0.6_f64, 0.0, 0.0, 0.8);
    /// assert!((q * q.inverse()).angle() < 1e-15);
    /// ```
    pub fn inverse(&self) -> Self {
        self.conjugate()
    }

    /// Rotation angle in `[0, pi]`.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// // w = cos(angle / 2).
    /// assert!((UnitQuaternion::try_new(0.5_f64, 0.5, 0.5, 0.5).unwrap().angle() - 2.0 * std::f64::consts::PI / 3.0).abs() < 1e-15);
    /// ```
    pub fn angle(&self) -> T {
        T::lit(2.0) * self.vector().norm().atan2(self.w.abs())
    }

    /// Angle in `[0, pi]` of the rotation `self^-1 other`.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let a = UnitQuaternion::from_rotation_vector(&Vector3::new(0.0_f64, 0.0, 0.1)).unwrap();
    /// let b = UnitQuaternion::from_rotation_vector(&Vector3::new(0.0_f64, 0.0, 0.4)).unwrap();
    /// assert!((a.angle_to(&b) - 0.3).abs() < 1e-15);
    /// ```
    pub fn angle_to(&self, other: &Self) -> T {
        (self.conjugate() * *other).angle()
    }

    /// The sign of `q` with `w > 0`, or for `w = 0` the first non-zero of `x, y, z` positive
    /// (scipy's `as_quat(canonical=True)`): the same rotation, one representative of `q` and
    /// `-q`. Flipped components are `0 - c`, so no negative zero appears.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// let q = UnitQuaternion::new_unchecked(-0.6_f64, 0.0, 0.0, 0.8);
    /// assert_eq!(q.canonical().wxyz(), [0.6, 0.0, 0.0, -0.8]);
    /// assert!(q.canonical().wxyz()[1].is_sign_positive());
    /// // A half turn: the first non-zero vector component decides.
    /// assert_eq!(UnitQuaternion::new_unchecked(0.0_f64, 0.0, -1.0, 0.0).canonical().wxyz(), [0.0, 0.0, 1.0, 0.0]);
    /// ```
    pub fn canonical(&self) -> Self {
        let z = T::zero();
        let flip = if self.w != z {
            self.w < z
        } else if self.x != z {
            self.x < z
        } else if self.y != z {
            self.y < z
        } else {
            self.z < z
        };
        if flip {
            Self { w: z - self.w, x: z - self.x, y: z - self.y, z: z - self.z }
        } else {
            *self
        }
    }

    /// Four-dimensional dot product.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// let q = UnitQuaternion::new_unchecked(0.6_f64, 0.0, 0.0, 0.8);
    /// assert!((q.dot(&q) - 1.0).abs() < 1e-15);
    /// ```
    pub fn dot(&self, o: &Self) -> T {
        self.w * o.w + self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Spherical linear interpolation from `self` (`t = 0`) to `other` (`t = 1`) along the
    /// shortest arc (the sign of `other` is flipped when the two are more than 180 degrees
    /// apart in the 4D sense, so the path never takes the long way round).
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let a = UnitQuaternion::<f64>::identity();
    /// let b = UnitQuaternion::from_rotation_vector(&Vector3::new(0.0, 0.0, 1.0)).unwrap();
    /// let m = a.slerp(&b, 0.5).unwrap();
    /// assert!((m.to_rotation_vector().z - 0.5).abs() < 1e-15);
    /// assert!(a.slerp(&b, f64::NAN).is_err());
    /// ```
    ///
    /// `NonFinite` for a non-finite `t` (or one so large that the angle overflows).
    pub fn slerp(&self, other: &Self, t: T) -> Result<Self> {
        if !t.finite() {
            return Err(Error::NonFinite { what: "interpolation parameter" });
        }
        let mut o = *other;
        if self.dot(&o) < T::zero() {
            o = Self { w: -o.w, x: -o.x, y: -o.y, z: -o.z };
        }
        // self * exp(t log(self^-1 o)): exact for all t, no division by sin(angle).
        let d = (self.conjugate() * o).to_rotation_vector();
        Ok(*self * Self::from_rotation_vector(&(d * t))?)
    }

    /// Turns a point: `q p q*`, evaluated as `p + 2w (v x p) + 2 v x (v x p)` (15 multiplies).
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// // A quarter turn about z: (cos 45, 0, 0, sin 45).
    /// let h = 0.5_f64.sqrt();
    /// let q = UnitQuaternion::try_new(h, 0.0, 0.0, h).unwrap();
    /// assert!((q.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
    /// ```
    pub fn rotate(&self, p: &Vector3<T>) -> Vector3<T> {
        let v = self.vector();
        let t = v.cross(p) * T::lit(2.0);
        p + t * self.w + v.cross(&t)
    }

    /// The rotation matrix, paper eq. (11), with the diagonal in its symmetric form
    /// `w^2 + x^2 - y^2 - z^2` (scipy's): exact zeros for quarter turns, where `2 (w^2 + x^2) - 1`
    /// left 2.2e-16 (scipy's `as_matrix` tests ask 1e-16).
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let q = UnitQuaternion::try_new(0.5_f64, 0.5, 0.5, 0.5).unwrap();
    /// let p = Vector3::new(1.0, 2.0, 3.0);
    /// assert!((q.to_matrix() * p - q.rotate(&p)).norm() < 1e-14);
    /// // A quarter turn about z is exact.
    /// let h = core::f64::consts::FRAC_1_SQRT_2;
    /// assert_eq!(UnitQuaternion::try_new(h, 0.0, 0.0, h).unwrap().to_matrix()[(0, 0)], 0.0);
    /// ```
    pub fn to_matrix(&self) -> Matrix3<T> {
        let (a, x, y, z) = (self.w, self.x, self.y, self.z);
        let two = T::lit(2.0);
        let (aa, xx, yy, zz) = (a * a, x * x, y * y, z * z);
        Matrix3::new(
            aa + xx - yy - zz,
            two * (x * y - a * z),
            two * (a * y + x * z),
            two * (x * y + a * z),
            aa - xx + yy - zz,
            two * (y * z - a * x),
            two * (x * z - a * y),
            two * (a * x + y * z),
            aa - xx - yy + zz,
        )
    }

    /// From modified Rodrigues parameters `p = axis tan(angle / 4)` (scipy's `from_mrp`):
    /// `q = (1 - |p|^2, 2 p) / (1 + |p|^2)`. Every finite `p` is a rotation (`|p| > 1` is the
    /// shadow set of an angle above pi); beyond `1 / sqrt(eps)` the shadow `-p / |p|^2` is used,
    /// where `|p|^2` would swamp the 1.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// // tan(pi / 8) about z: a quarter turn.
    /// let q = UnitQuaternion::from_mrp(&Vector3::new(0.0, 0.0, (core::f64::consts::PI / 8.0).tan())).unwrap();
    /// assert!((q.angle() - core::f64::consts::FRAC_PI_2).abs() < 1e-15);
    /// assert!((q.to_mrp() - Vector3::new(0.0, 0.0, (core::f64::consts::PI / 8.0).tan())).norm() < 1e-16);
    /// ```
    pub fn from_mrp(p: &Vector3<T>) -> Result<Self> {
        if !all_finite(p.as_slice()) {
            return Err(Error::NonFinite { what: "MRP" });
        }
        let big = T::one() / T::EPS.fsqrt();
        let p = if p.amax() > big {
            // The shadow set, computed without squaring the large entries.
            let m = p.amax();
            let u = p / m;
            -u / (u.norm_squared() * m)
        } else {
            *p
        };
        let n2 = p.norm_squared();
        let d = T::one() / (T::one() + n2);
        let two = T::lit(2.0);
        Self::normalize((T::one() - n2) * d, two * p.x * d, two * p.y * d, two * p.z * d)
    }

    /// The modified Rodrigues parameters of norm at most 1 (angle in `[0, pi]`), scipy's
    /// `as_mrp`: `v / (1 + w)` with the sign of `w` made positive.
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// // A half turn about x: |p| = 1.
    /// assert_eq!(UnitQuaternion::try_new(0.0_f64, 1.0, 0.0, 0.0).unwrap().to_mrp(), Vector3::new(1.0, 0.0, 0.0));
    /// ```
    pub fn to_mrp(&self) -> Vector3<T> {
        let s = if self.w < T::zero() { -T::one() } else { T::one() };
        self.vector() * (s / (T::one() + s * self.w))
    }

    /// Shepperd's conversion from a rotation matrix: the largest of `w, x, y, z` is found
    /// from the trace and the diagonal and the others are computed from it, so no square
    /// root of a small difference is ever taken (stable for every rotation). Returns
    /// `w >= 0`. The matrix is trusted to be a rotation; see [`Rotation::try_from_matrix`].
    ///
    /// ```
    /// use pose_core::{Rotation, UnitQuaternion};
    /// use nalgebra::Vector3;
    /// let r = Rotation::from_rotation_vector(&Vector3::new(0.3_f64, -0.2, 3.0)).unwrap();
    /// let q = UnitQuaternion::from_matrix_unchecked(r.matrix());
    /// assert!((q.to_matrix() - r.matrix()).amax() < 1e-15);
    /// ```
    pub fn from_matrix_unchecked(m: &Matrix3<T>) -> Self {
        let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
        let tr = m00 + m11 + m22;
        let one = T::one();
        let quarter = T::lit(0.25);
        let q = if tr >= m00 && tr >= m11 && tr >= m22 {
            let s = (one + tr).fsqrt() * T::lit(2.0); // 4w
            let r = one / s;
            [
                quarter * s,
                (m[(2, 1)] - m[(1, 2)]) * r,
                (m[(0, 2)] - m[(2, 0)]) * r,
                (m[(1, 0)] - m[(0, 1)]) * r,
            ]
        } else if m00 >= m11 && m00 >= m22 {
            let s = (one + m00 - m11 - m22).fsqrt() * T::lit(2.0); // 4x
            let r = one / s;
            [
                (m[(2, 1)] - m[(1, 2)]) * r,
                quarter * s,
                (m[(0, 1)] + m[(1, 0)]) * r,
                (m[(0, 2)] + m[(2, 0)]) * r,
            ]
        } else if m11 >= m22 {
            let s = (one + m11 - m00 - m22).fsqrt() * T::lit(2.0); // 4y
            let r = one / s;
            [
                (m[(0, 2)] - m[(2, 0)]) * r,
                (m[(0, 1)] + m[(1, 0)]) * r,
                quarter * s,
                (m[(1, 2)] + m[(2, 1)]) * r,
            ]
        } else {
            let s = (one + m22 - m00 - m11).fsqrt() * T::lit(2.0); // 4z
            let r = one / s;
            [
                (m[(1, 0)] - m[(0, 1)]) * r,
                (m[(0, 2)] + m[(2, 0)]) * r,
                (m[(1, 2)] + m[(2, 1)]) * r,
                quarter * s,
            ]
        };
        // Renormalise: the matrix is orthonormal only to rounding. One division, then products
        // (seven divisions cost more than the rest of the conversion; on an M4 vdiv is 14 cycles).
        let n = one / (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).fsqrt();
        Self { w: q[0] * n, x: q[1] * n, y: q[2] * n, z: q[3] * n }.canonical()
    }
}

impl<T: Real> core::ops::Mul for UnitQuaternion<T> {
    type Output = Self;
    /// Hamilton product: `(a * b)` turns by `b` first, then by `a`. The product is brought
    /// back towards unit norm by one Newton step of `1 / sqrt(n^2)`, `(3 - n^2) / 2` (no
    /// division): without it 9000 products drifted to a norm of 1.00015 in f32 (Sophus'
    /// `testUnity`, regression `test_unity`); with it the error stays at rounding.
    fn mul(self, b: Self) -> Self {
        let [w, x, y, z] = qmul(self.wxyz(), b.wxyz());
        let n2 = w * w + x * x + y * y + z * z;
        let k = (T::lit(3.0) - n2) * T::lit(0.5);
        Self { w: w * k, x: x * k, y: y * k, z: z * k }
    }
}

impl<T: Real> core::ops::Mul<Vector3<T>> for UnitQuaternion<T> {
    type Output = Vector3<T>;
    fn mul(self, p: Vector3<T>) -> Vector3<T> {
        self.rotate(&p)
    }
}

impl<T: Real> From<Rotation<T>> for UnitQuaternion<T> {
    fn from(r: Rotation<T>) -> Self {
        Self::from_matrix_unchecked(r.matrix())
    }
}
