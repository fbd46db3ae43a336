//! Euler angles: all 12 axis sequences, intrinsic and extrinsic, named as scipy names them
//! (thesis 1.7.2).
//!
//! - Intrinsic `"ABC"` (upper case), angles `(a, b, c)`: `R = R_A(a) R_B(b) R_C(c)`, rotations
//!   about the moving axes. The thesis' `R = Rz(phi) Ry(theta) Rx(psi)` is `"ZYX"` with angles
//!   `(phi, theta, psi)`.
//! - Extrinsic `"abc"` (lower case), angles `(a, b, c)`: `R = R_c(c) R_b(b) R_a(a)`, rotations
//!   about the fixed axes, first `a`. So `"xyz"` with `(a, b, c)` is `"ZYX"` with `(c, b, a)`.
//! - `R_X`, `R_Y`, `R_Z` are the active right-handed rotations of the thesis (1.7.2).
//!
//! Decomposition (thesis 1.7.2.2, eqs. 1.1-1.3) returns both solutions: for Tait-Bryan
//! sequences (three different axes) the middle angle is `b` in `[-pi/2, pi/2]` or `pi - b`;
//! for proper Euler sequences (first axis = last) it is `b` in `[0, pi]` or `-b`. The first
//! and last angles of the second solution are those of the first plus pi. Solution 0 is the
//! one scipy returns.
//!
//! Gimbal lock (thesis 1.7.2.3): when the middle angle is within [`Real::gimbal_tolerance`]
//! of its singular value (+-pi/2, or 0 and pi), only the sum or difference of the first and
//! last angle is defined. Then solution 0 sets the **third** angle of the sequence to zero
//! (scipy's choice) and solution 1 sets the **first** angle to zero (the thesis' choice in
//! 1.7.2.2, where `phi` is free and `psi = phi + atan2(R12, R13)`), and `gimbal_lock` is set.
//!
//! Precision: the middle angle comes from an `atan2` of matrix entries (never an `asin`,
//! which loses half the digits near +-pi/2); the first angle from an `atan2`; and the last
//! angle from the residual rotation `R_B(b)^T R_A(a)^T R`, so every solution rebuilds the
//! matrix to rounding error right up to the gimbal band, where the first angle alone is poorly
//! determined. Inside the band (middle angle `delta` from singular) forcing an angle `c` to zero
//! moves the rotation by at most `2 sin(|c|/2) delta <= 2 delta`.

use super::so3::Rotation;
use crate::{real::all_finite, Error, Real, Result};
use nalgebra::Matrix3;

/// A coordinate axis.
///
/// ```
/// use pose_core::rotation::euler::axis_rotation;
/// use pose_core::Axis;
/// let m = axis_rotation(Axis::Z, std::f64::consts::FRAC_PI_2);
/// assert!((m * nalgebra::Vector3::x() - nalgebra::Vector3::y()).norm() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// x.
    X = 0,
    /// y.
    Y = 1,
    /// z.
    Z = 2,
}

impl Axis {
    fn index(self) -> usize {
        self as usize
    }
}

/// An Euler axis sequence: three axes (no axis twice in a row) and intrinsic or extrinsic.
///
/// ```
/// use pose_core::{EulerSequence, Axis};
/// let s = EulerSequence::parse("ZYX").unwrap();
/// assert!(s.intrinsic && s.axes == [Axis::Z, Axis::Y, Axis::X]);
/// assert_eq!(s.name(), *b"ZYX");
/// assert!(EulerSequence::parse("zzx").is_err());
/// assert!(EulerSequence::parse("Zyx").is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct EulerSequence {
    /// The axes in the order the angles are given.
    pub axes: [Axis; 3],
    /// Intrinsic (moving axes, upper case) or extrinsic (fixed axes, lower case).
    pub intrinsic: bool,
}

/// The 24 sequences by name: 12 intrinsic then the same 12 extrinsic.
pub const ALL_SEQUENCES: [&str; 24] = [
    "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ", "xyz", "xzy", "yxz",
    "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz",
];

impl EulerSequence {
    /// Parses scipy's names: three letters from `xyz`, all upper case (intrinsic) or all lower
    /// case (extrinsic), no letter twice in a row.
    ///
    /// ```
    /// use pose_core::EulerSequence;
    /// assert!(EulerSequence::parse("ZYX").is_ok()); // intrinsic, scipy's upper case
    /// assert!(EulerSequence::parse("xyz").is_ok()); // extrinsic
    /// assert!(EulerSequence::parse("XYX").unwrap().is_proper());
    /// assert!(EulerSequence::parse("XXY").is_err() && EulerSequence::parse("Zyx").is_err());
    /// ```
    pub fn parse(name: &str) -> Result<Self> {
        let a = AxisSequence::parse(name)?;
        if a.len != 3 {
            return Err(Error::InvalidEulerSequence);
        }
        Ok(Self { axes: a.axes, intrinsic: a.intrinsic })
    }

    /// The name as three ASCII bytes (`b"ZYX"`, `b"xyz"`).
    ///
    /// ```
    /// use pose_core::EulerSequence;
    /// assert_eq!(&EulerSequence::parse("zyx").unwrap().name(), b"zyx");
    /// ```
    pub fn name(&self) -> [u8; 3] {
        let c = |a: Axis| {
            let l = [b'x', b'y', b'z'][a.index()];
            if self.intrinsic {
                l.to_ascii_uppercase()
            } else {
                l
            }
        };
        [c(self.axes[0]), c(self.axes[1]), c(self.axes[2])]
    }

    /// `true` for proper Euler sequences (first axis = last axis, e.g. `"ZYZ"`).
    ///
    /// ```
    /// use pose_core::EulerSequence;
    /// assert!(EulerSequence::parse("ZXZ").unwrap().is_proper() && !EulerSequence::parse("ZYX").unwrap().is_proper());
    /// ```
    pub fn is_proper(&self) -> bool {
        self.axes[0] == self.axes[2]
    }
}

/// One to three elementary rotations, scipy's `from_euler` sequences of any length: `"x"`,
/// `"XY"`, `"zyx"` (upper case intrinsic, lower case extrinsic, no axis twice in a row). The
/// three-letter ones are [`EulerSequence`]s; one or two letters compose fewer rotations.
///
/// ```
/// use pose_core::rotation::euler::AxisSequence;
/// use pose_core::Axis;
/// let s = AxisSequence::parse("XY").unwrap();
/// assert_eq!((s.axes(), s.intrinsic), (&[Axis::X, Axis::Y][..], true));
/// assert!(AxisSequence::parse("").is_err() && AxisSequence::parse("xyzx").is_err() && AxisSequence::parse("xx").is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct AxisSequence {
    axes: [Axis; 3],
    len: usize,
    /// Intrinsic (moving axes, upper case) or extrinsic (fixed axes, lower case).
    pub intrinsic: bool,
}

impl AxisSequence {
    /// Parses one to three letters from `xyz` (or `XYZ`), no letter twice in a row.
    ///
    /// ```
    /// use pose_core::rotation::euler::AxisSequence;
    /// assert_eq!(AxisSequence::parse("z").unwrap().axes().len(), 1);
    /// assert!(AxisSequence::parse("Xy").is_err());
    /// ```
    pub fn parse(name: &str) -> Result<Self> {
        let b = name.as_bytes();
        if b.is_empty() || b.len() > 3 {
            return Err(Error::InvalidEulerSequence);
        }
        let upper = b.iter().all(|c| matches!(c, b'X' | b'Y' | b'Z'));
        let lower = b.iter().all(|c| matches!(c, b'x' | b'y' | b'z'));
        if !upper && !lower {
            return Err(Error::InvalidEulerSequence);
        }
        let mut axes = [Axis::X; 3];
        for (k, c) in b.iter().enumerate() {
            axes[k] = match c.to_ascii_lowercase() {
                b'x' => Axis::X,
                b'y' => Axis::Y,
                _ => Axis::Z,
            };
        }
        if (1..b.len()).any(|k| axes[k] == axes[k - 1]) {
            return Err(Error::InvalidEulerSequence);
        }
        Ok(Self { axes, len: b.len(), intrinsic: upper })
    }

    /// The axes, in the order the angles are given.
    ///
    /// ```
    /// use pose_core::rotation::euler::AxisSequence;
    /// use pose_core::Axis;
    /// assert_eq!(AxisSequence::parse("zx").unwrap().axes(), &[Axis::Z, Axis::X]);
    /// ```
    pub fn axes(&self) -> &[Axis] {
        &self.axes[..self.len]
    }
}

impl<T: Real> Rotation<T> {
    /// The composition of the sequence's elementary rotations by `angles` (radians, one per
    /// axis): intrinsic `R_1(a_1) R_2(a_2) ...`, extrinsic the reverse product. An error when
    /// the angles are not finite or not one per axis.
    ///
    /// ```
    /// use pose_core::rotation::euler::AxisSequence;
    /// use pose_core::{EulerSequence, Rotation};
    /// let two = Rotation::from_axis_sequence(AxisSequence::parse("XY").unwrap(), &[0.1_f64, 0.2]).unwrap();
    /// let three = Rotation::from_euler(EulerSequence::parse("XYZ").unwrap(), [0.1_f64, 0.2, 0.0]).unwrap();
    /// assert!(two.angle_to(&three) < 1e-16);
    /// ```
    pub fn from_axis_sequence(seq: AxisSequence, angles: &[T]) -> Result<Self> {
        if angles.len() != seq.len {
            return Err(Error::LengthMismatch { expected: seq.len, got: angles.len() });
        }
        if !all_finite(angles) {
            return Err(Error::NonFinite { what: "Euler angles" });
        }
        let mut m = Matrix3::identity();
        for (a, t) in seq.axes().iter().zip(angles) {
            let e = axis_rotation(*a, *t);
            m = if seq.intrinsic { m * e } else { e * m };
        }
        Ok(Rotation::from_matrix_unchecked(m))
    }
}

/// Both solutions of an Euler decomposition, in radians, and the gimbal-lock flag.
///
/// ```
/// use pose_core::{Rotation, EulerSequence};
/// let seq = EulerSequence::parse("ZYX").unwrap();
/// let r = Rotation::from_euler(seq, [0.3_f64, 0.2, 0.1]).unwrap();
/// let e = r.to_euler(seq);
/// for s in e.solutions {
///     assert!(Rotation::from_euler(seq, s).unwrap().angle_to(&r) < 1e-15);
/// }
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EulerDecomposition<T> {
    /// Two angle triples that both rebuild the matrix; `solutions[0]` is scipy's.
    pub solutions: [[T; 3]; 2],
    /// The middle angle is at its singular value: only a sum or difference of the other two
    /// is determined, and the solutions fix one of them to zero (see the module docs).
    pub gimbal_lock: bool,
}

/// Active right-handed rotation about an axis.
///
/// ```
/// use pose_core::rotation::euler::axis_rotation;
/// use pose_core::Axis;
/// let m = axis_rotation(Axis::X, 0.3_f64);
/// assert!((m[(1, 1)] - 0.3_f64.cos()).abs() < 1e-15 && (m[(2, 1)] - 0.3_f64.sin()).abs() < 1e-15);
/// ```
pub fn axis_rotation<T: Real>(axis: Axis, angle: T) -> Matrix3<T> {
    let (s, c) = angle.sin_cos();
    let (o, z) = (T::one(), T::zero());
    match axis {
        Axis::X => Matrix3::new(o, z, z, z, c, -s, z, s, c),
        Axis::Y => Matrix3::new(c, z, s, z, o, z, -s, z, c),
        Axis::Z => Matrix3::new(c, -s, z, s, c, z, z, z, o),
    }
}

/// Angle of a matrix that is (to rounding) a rotation about coordinate axis `k`.
fn angle_about<T: Real>(n: &Matrix3<T>, k: usize) -> T {
    let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
    (n[(k2, k1)] - n[(k1, k2)]).atan2(n[(k1, k1)] + n[(k2, k2)])
}

/// Wraps an angle into `[-pi, pi]`.
fn wrap<T: Real>(a: T) -> T {
    if a > T::pi() {
        a - T::two_pi()
    } else if a < -T::pi() {
        a + T::two_pi()
    } else {
        a
    }
}

/// Intrinsic decomposition `R = R_i(a) R_j(b) R_k(c)`. In gimbal lock the first angle is
/// set to zero when `zero_first`, else the third.
fn decompose_intrinsic<T: Real>(r: &Matrix3<T>, ax: [Axis; 3], zero_first: bool) -> ([[T; 3]; 2], bool) {
    let (i, j, k) = (ax[0].index(), ax[1].index(), ax[2].index());
    let tol = T::gimbal_tolerance();
    let proper = i == k;
    // m: the axis not used by i and j; s: +1 when (i, j, m) is a cyclic permutation.
    let m = 3 - i - j;
    let s = if (j + 3 - i) % 3 == 1 { T::one() } else { -T::one() };
    let (b, gimbal) = if proper {
        let b = (r[(i, j)].hypot(r[(i, m)])).atan2(r[(i, i)]);
        (b, b <= tol || T::pi() - b <= tol)
    } else {
        let b = (s * r[(i, k)]).atan2(r[(i, i)].hypot(r[(i, j)]));
        (b, T::frac_pi_2() - b.abs() <= tol)
    };
    let ri = |a: T| axis_rotation(ax[0], a);
    let rj = |b: T| axis_rotation(ax[1], b);
    let rk = |c: T| axis_rotation(ax[2], c);
    // Last angle from the residual R_j(b)^T R_i(a)^T R = R_k(c).
    let last = |a: T, b: T| angle_about(&(rj(b).transpose() * ri(a).transpose() * r), k);
    // First angle from R R_k(c)^T R_j(b)^T = R_i(a).
    let first = |b: T, c: T| angle_about(&(r * rk(c).transpose() * rj(b).transpose()), i);
    if gimbal {
        let sol = if zero_first {
            let c = last(T::zero(), b);
            [T::zero(), b, c]
        } else {
            [first(b, T::zero()), b, T::zero()]
        };
        let alt = if zero_first {
            [first(b, T::zero()), b, T::zero()]
        } else {
            let c = last(T::zero(), b);
            [T::zero(), b, c]
        };
        return ([sol, alt], true);
    }
    let a = if proper { r[(j, i)].atan2(-s * r[(m, i)]) } else { (-s * r[(j, k)]).atan2(r[(k, k)]) };
    let c = last(a, b);
    let b2 = if proper {
        -b
    } else if b >= T::zero() {
        T::pi() - b
    } else {
        -T::pi() - b
    };
    let a2 = wrap(a + T::pi());
    let c2 = last(a2, b2);
    ([[a, b, c], [a2, b2, c2]], false)
}

impl<T: Real> Rotation<T> {
    /// Builds a rotation from Euler angles (radians) in the given sequence. Non-finite
    /// angles are an error.
    ///
    /// ```
    /// use pose_core::{Rotation, EulerSequence};
    /// // Extrinsic xyz (a, b, c) is intrinsic ZYX (c, b, a).
    /// let e = Rotation::from_euler(EulerSequence::parse("xyz").unwrap(), [0.1_f64, 0.2, 0.3]).unwrap();
    /// let i = Rotation::from_euler(EulerSequence::parse("ZYX").unwrap(), [0.3_f64, 0.2, 0.1]).unwrap();
    /// assert!(e.angle_to(&i) < 1e-15);
    /// ```
    pub fn from_euler(seq: EulerSequence, angles: [T; 3]) -> Result<Self> {
        if !all_finite(&angles) {
            return Err(Error::NonFinite { what: "Euler angles" });
        }
        let [a, b, c] = angles;
        let [x, y, z] = seq.axes;
        let m = if seq.intrinsic {
            axis_rotation(x, a) * axis_rotation(y, b) * axis_rotation(z, c)
        } else {
            axis_rotation(z, c) * axis_rotation(y, b) * axis_rotation(x, a)
        };
        Ok(Rotation::from_matrix_unchecked(m))
    }

    /// Both Euler decompositions in the given sequence and the gimbal-lock flag (see the
    /// module docs for the ranges and the choice made in gimbal lock).
    ///
    /// ```
    /// use pose_core::{Rotation, EulerSequence};
    /// use core::f64::consts::FRAC_PI_2;
    /// let seq = EulerSequence::parse("ZYX").unwrap();
    /// let r = Rotation::from_euler(seq, [0.5, FRAC_PI_2, 0.2]).unwrap();
    /// let e = r.to_euler(seq);
    /// assert!(e.gimbal_lock);
    /// assert_eq!(e.solutions[0][2], 0.0); // scipy's choice: third angle zero
    /// assert_eq!(e.solutions[1][0], 0.0); // the other: first angle zero
    /// ```
    pub fn to_euler(&self, seq: EulerSequence) -> EulerDecomposition<T> {
        let m = self.matrix();
        if seq.intrinsic {
            let (s, g) = decompose_intrinsic(m, seq.axes, false);
            EulerDecomposition { solutions: s, gimbal_lock: g }
        } else {
            // Extrinsic "abc" (a, b, c) = intrinsic "CBA" (c, b, a). scipy's zero third angle
            // is the intrinsic form's first.
            let rev = [seq.axes[2], seq.axes[1], seq.axes[0]];
            let (s, g) = decompose_intrinsic(m, rev, true);
            let flip = |t: [T; 3]| [t[2], t[1], t[0]];
            EulerDecomposition { solutions: [flip(s[0]), flip(s[1])], gimbal_lock: g }
        }
    }
}

/// Degrees to radians, for angle triples.
///
/// ```
/// let r = pose_core::rotation::euler::to_radians([180.0_f64, 90.0, 0.0]);
/// assert_eq!(r, [core::f64::consts::PI, core::f64::consts::FRAC_PI_2, 0.0]);
/// ```
pub fn to_radians<T: Real>(deg: [T; 3]) -> [T; 3] {
    let k = T::pi() / T::lit(180.0);
    [deg[0] * k, deg[1] * k, deg[2] * k]
}

/// Radians to degrees, for angle triples.
///
/// ```
/// let d = pose_core::rotation::euler::to_degrees([core::f64::consts::PI, 0.0, 0.0]);
/// assert_eq!(d, [180.0, 0.0, 0.0]);
/// ```
pub fn to_degrees<T: Real>(rad: [T; 3]) -> [T; 3] {
    let k = T::lit(180.0) / T::pi();
    [rad[0] * k, rad[1] * k, rad[2] * k]
}
