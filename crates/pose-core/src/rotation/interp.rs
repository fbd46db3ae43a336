//! Interpolation of rotations and rigid motions.
//!
//! - slerp: `a exp(t log(a^-1 b))`, the constant-speed geodesic from `a` (`t = 0`) to `b`
//!   (`t = 1`) (Shoemake, "Animating rotation with quaternion curves", SIGGRAPH 1985). On
//!   rotations the logarithm's angle is in `[0, pi]`, so the path is the shorter of the two arcs;
//!   at exactly 180 degrees both are as short and the logarithm's choice is taken.
//! - nlerp: the normalised chord `(1 - t) q_a + t q_b` (with `q_b`'s sign flipped to the same
//!   hemisphere): the same path as slerp, not at constant speed (the angle error is at most
//!   0.0041 rad for rotations 1 rad apart, 0.016 at 90 degrees, 0.14 at 180 degrees; zero at
//!   the ends and the middle), and cheaper.
//! - SE(3): `A exp(t log(A^-1 B))`, the screw motion from `A` to `B` (rotation and translation
//!   together along one helix), the geodesic of SE(3)'s left-invariant structure.
//! - Keyframes: slerp between the neighbouring keys of strictly increasing times (scipy's `Slerp`).
//! - A spline through key rotations: the cumulative form of the Catmull-Rom spline on SO(3)
//!   (Kim, Kim & Shin, "A general construction scheme for unit quaternion curves with simple
//!   high order derivatives", SIGGRAPH 1995). It passes through every key, is C1, and reproduces
//!   a constant-rate rotation about one axis exactly. Keys are at uniform parameter spacing.

use super::quaternion::UnitQuaternion;
use super::so3::Rotation;
use crate::{Error, Real, Result, Se3};

impl<T: Real> Rotation<T> {
    /// Spherical linear interpolation from `self` (`t = 0`) to `other` (`t = 1`) along the
    /// shorter arc at constant angular speed (module docs). `t` outside `[0, 1]` extrapolates
    /// along the same geodesic.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let a = Rotation::<f64>::identity();
    /// let b = Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, 3.0)).unwrap();
    /// assert!((a.slerp(&b, 0.25).unwrap().log() - Vector3::new(0.0, 0.0, 0.75)).norm() < 1e-15);
    /// assert!(a.slerp(&b, f64::INFINITY).is_err());
    /// ```
    ///
    /// `NonFinite` for a non-finite `t` (or one so large that the angle overflows).
    pub fn slerp(&self, other: &Self, t: T) -> Result<Self> {
        if !t.finite() {
            return Err(Error::NonFinite { what: "interpolation parameter" });
        }
        Ok(*self * Self::from_rotation_vector(&((self.inverse() * *other).log() * t))?)
    }

    /// Normalised linear interpolation of the quaternions (module docs): the same path as
    /// [`Rotation::slerp`], not at constant speed.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let a = Rotation::<f64>::identity();
    /// let b = Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, 1.0)).unwrap();
    /// // The middle is exact; elsewhere nlerp runs ahead of or behind slerp.
    /// assert!((a.nlerp(&b, 0.5).unwrap().log().z - 0.5).abs() < 1e-15);
    /// assert!((a.nlerp(&b, 0.25).unwrap().log().z - 0.25).abs() < 4.1e-3);
    /// ```
    ///
    /// `NonFinite` for a non-finite `t`.
    pub fn nlerp(&self, other: &Self, t: T) -> Result<Self> {
        Ok(self.to_quaternion().nlerp(&other.to_quaternion(), t)?.into())
    }
}

impl<T: Real> UnitQuaternion<T> {
    /// Normalised linear interpolation `(1 - t) self + t other`, `other`'s sign chosen so that
    /// the path is the shorter one (module docs).
    ///
    /// ```
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let a = UnitQuaternion::<f64>::identity();
    /// let b = UnitQuaternion::from_rotation_vector(&Vector3::new(1.0, 0.0, 0.0)).unwrap();
    /// assert!((a.nlerp(&b, 0.5).unwrap().to_rotation_vector().x - 0.5).abs() < 1e-15);
    /// ```
    ///
    /// `NonFinite` for a non-finite `t`; for `t` far outside `[0, 1]` the chord can pass through
    /// zero or overflow, an error too.
    pub fn nlerp(&self, other: &Self, t: T) -> Result<Self> {
        if !t.finite() {
            return Err(Error::NonFinite { what: "interpolation parameter" });
        }
        let (a, mut b) = (self.wxyz(), other.wxyz());
        if self.dot(other) < T::zero() {
            b = b.map(|x| -x);
        }
        let s = T::one() - t;
        let c = [s * a[0] + t * b[0], s * a[1] + t * b[1], s * a[2] + t * b[2], s * a[3] + t * b[3]];
        // Same hemisphere: for t in [0, 1] the chord's norm is at least 1/sqrt(2).
        Self::normalize(c[0], c[1], c[2], c[3])
    }
}

impl<T: Real> Se3<T> {
    /// The screw motion from `self` (`t = 0`) to `other` (`t = 1`): `A exp(t log(A^-1 B))`
    /// (module docs). An error only for a non-finite translation.
    ///
    /// ```
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// // A quarter turn about z while moving 1 along z: half way is an eighth turn, 0.5 up.
    /// let a = Se3::<f64>::identity();
    /// let b = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, core::f64::consts::FRAC_PI_2)).unwrap(), Vector3::new(0.0, 0.0, 1.0));
    /// let m = a.interpolate(&b, 0.5).unwrap();
    /// assert!((m.rotation.angle() - core::f64::consts::FRAC_PI_4).abs() < 1e-15);
    /// assert!((m.translation - Vector3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
    /// ```
    pub fn interpolate(&self, other: &Self, t: T) -> Result<Self> {
        if !t.finite() {
            return Err(Error::NonFinite { what: "interpolation parameter" });
        }
        let d = (self.inverse() * *other).log()?;
        let m = *self * Se3::exp(&(d * t))?;
        // Translations near the type's maximum can overflow in the products (fuzzing).
        if !crate::real::all_finite(m.translation.as_slice()) {
            return Err(Error::NonFinite { what: "interpolated translation exceeds the type's range" });
        }
        Ok(m)
    }
}

/// Key rotations at strictly increasing times, interpolated by slerp between neighbours (scipy's
/// `Slerp`). Borrowed, so that it needs no allocator; [`Keyframes::new`] checks the times once.
///
/// ```
/// use pose_core::rotation::interp::Keyframes;
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// let keys = [0.0_f64, 1.0, 0.0].map(|z| Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, z)).unwrap());
/// let k = Keyframes::new(&[0.0, 2.0, 3.0], &keys).unwrap();
/// assert!((k.slerp(0.5).unwrap().log().z - 0.25).abs() < 1e-15);
/// assert!(k.slerp(3.5).is_err()); // outside the key times
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Keyframes<'a, T> {
    times: &'a [T],
    keys: &'a [Rotation<T>],
}

impl<'a, T: Real> Keyframes<'a, T> {
    /// At least two keys, as many times, finite and strictly increasing.
    ///
    /// ```
    /// use pose_core::rotation::interp::Keyframes;
    /// use pose_core::Rotation;
    /// let keys = [Rotation::<f64>::identity(); 2];
    /// assert!(Keyframes::new(&[0.0, 1.0], &keys).is_ok());
    /// assert!(Keyframes::new(&[1.0, 1.0], &keys).is_err());
    /// ```
    pub fn new(times: &'a [T], keys: &'a [Rotation<T>]) -> Result<Self> {
        if keys.len() < 2 {
            return Err(Error::InvalidArgument {
                what: "keys",
                reason: "at least 2 key rotations are needed",
            });
        }
        if times.len() != keys.len() {
            return Err(Error::LengthMismatch { expected: keys.len(), got: times.len() });
        }
        // Finite first, so that the comparison is total.
        if !crate::real::all_finite(times) || times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::InvalidArgument {
                what: "times",
                reason: "must be finite and strictly increasing",
            });
        }
        Ok(Self { times, keys })
    }

    /// The rotation at time `t` in `[times[0], times[last]]`: slerp between the two keys around it.
    ///
    /// ```
    /// use pose_core::rotation::interp::Keyframes;
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let keys = [Rotation::identity(), Rotation::from_rotation_vector(&Vector3::new(0.0, 0.8, 0.0)).unwrap()];
    /// let k = Keyframes::new(&[1.0, 3.0], &keys).unwrap();
    /// assert!(k.slerp(3.0).unwrap().angle_to(&keys[1]) < 1e-15);
    /// ```
    pub fn slerp(&self, t: T) -> Result<Rotation<T>> {
        let (lo, hi) = (self.times[0], self.times[self.times.len() - 1]);
        if !(t >= lo && t <= hi) {
            return Err(Error::InvalidArgument { what: "time", reason: "outside the key times" });
        }
        let i = self.times.partition_point(|x| *x <= t).clamp(1, self.times.len() - 1) - 1;
        let u = (t - self.times[i]) / (self.times[i + 1] - self.times[i]);
        self.keys[i].slerp(&self.keys[i + 1], u)
    }
}

/// The cumulative Catmull-Rom basis `(B1, B2, B3)` at `u` in `[0, 1]` (Kim, Kim & Shin 1995):
/// `R(u) = R0 exp(B1 log(R0^-1 R1)) exp(B2 log(R1^-1 R2)) exp(B3 log(R2^-1 R3))`.
fn catmull_rom_cumulative<T: Real>(u: T) -> [T; 3] {
    let (u2, h) = (u * u, T::lit(0.5));
    let u3 = u2 * u;
    [T::one() + (u - T::lit(2.0) * u2 + u3) * h, (u + T::lit(3.0) * u2 - T::lit(2.0) * u3) * h, (u3 - u2) * h]
}

/// The Catmull-Rom spline through `keys` at uniform spacing, evaluated at `s` in
/// `[0, keys.len() - 1]` (`s = i` is `keys[i]`; `s` outside is clamped): C1, through every
/// key (module docs). The first and last segments use a key mirrored from their neighbour
/// (`R_-1 = R_0 (R_0^-1 R_1)^-1`), so the curve starts and ends at the rate of its end segments.
/// Neighbouring keys should be less than 180 degrees apart (each segment takes the shorter arc).
///
/// ```
/// use pose_core::rotation::interp::catmull_rom;
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// let keys: Vec<_> = [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.5, 0.5, 0.0], [0.0, 0.5, 0.5]]
///     .iter().map(|w| Rotation::from_rotation_vector(&Vector3::from(*w)).unwrap()).collect();
/// // Through the keys.
/// assert!(catmull_rom(&keys, 2.0).unwrap().angle_to(&keys[2]) < 1e-15);
/// let between = catmull_rom(&keys, 1.5).unwrap();
/// assert!(between.angle_to(&keys[1]) < 0.5 && between.angle_to(&keys[2]) < 0.5);
/// ```
pub fn catmull_rom<T: Real>(keys: &[Rotation<T>], s: T) -> Result<Rotation<T>> {
    let n = keys.len();
    if n == 0 {
        return Err(Error::InvalidArgument { what: "keys", reason: "at least one key rotation is needed" });
    }
    if !s.finite() {
        return Err(Error::NonFinite { what: "spline parameter" });
    }
    if n == 1 {
        return Ok(keys[0]);
    }
    let last = T::from_count(n - 1);
    let s = s.max(T::zero()).min(last);
    let i = s.floor().to_count().min(n - 2);
    // (The max guards rounding of huge counts in f32: stay inside the segment.)
    let u = (s - T::from_count(i)).max(T::zero());
    // Segment i runs from keys[i] to keys[i + 1]; its control rotations are keys[i - 1 ..= i + 2].
    let d1 = (keys[i].inverse() * keys[i + 1]).log();
    let d0 = if i == 0 { d1 } else { (keys[i - 1].inverse() * keys[i]).log() };
    let d2 = if i + 2 < n { (keys[i + 1].inverse() * keys[i + 2]).log() } else { d1 };
    let r0 = if i == 0 { keys[0] * Rotation::exp_unchecked(&-d1) } else { keys[i - 1] };
    let b = catmull_rom_cumulative(u);
    Ok(r0
        * Rotation::exp_unchecked(&(d0 * b[0]))
        * Rotation::exp_unchecked(&(d1 * b[1]))
        * Rotation::exp_unchecked(&(d2 * b[2])))
}
