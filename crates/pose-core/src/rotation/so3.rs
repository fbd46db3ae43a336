//! SO(3): rotation matrices, the exponential and logarithm maps, their Jacobians and the
//! projection of an arbitrary 3x3 matrix onto the group.
//!
//! `exp(w) = I + sinc(theta) [w]x + B(theta) [w]x^2` (Rodrigues; patent, se(3) section) with
//! `theta = |w|`, `B = (1 - cos theta) / theta^2`. The logarithm goes through the quaternion
//! (Shepperd, then `2 atan2(|v|, w)`), which keeps full precision near 0 and near pi.
//!
//! Jacobians, with the perturbations they assume (`Jr(w) = Jl(-w) = Jl(w)^T`):
//! - left: `exp(w + d) = exp(Jl(w) d) exp(w)` to first order in `d`;
//! - right: `exp(w + d) = exp(w) exp(Jr(w) d)`.
//!
//! `Jl(w) = I + B [w]x + C [w]x^2` with `C = (theta - sin theta) / theta^3`: it is also the
//! `V` matrix that turns the translation part of se(3) into `t` (patent).

use super::quaternion::UnitQuaternion;
use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix3, Vector3};

/// Evaluates a Taylor polynomial `c0 + c1 x2 + c2 x2^2 + c3 x2^3 + c4 x2^4` in `x2 = theta^2`
/// (Horner). Written out rather than looped so that every `T::lit(c[k])` is a constant after
/// inlining: a loop at `opt-level = "s"` converted the f64 coefficients at run time, which on
/// an M4F is a software `__aeabi_d2f` call per coefficient.
#[inline(always)]
fn series<T: Real>(x2: T, c: [f64; 5]) -> T {
    let k = |i: usize| T::lit(c[i]);
    k(0) + x2 * (k(1) + x2 * (k(2) + x2 * (k(3) + x2 * k(4))))
}

/// `sin(x) / x`, exact at 0.
#[inline]
pub(crate) fn sinc<T: Real>(x: T) -> T {
    if x.abs() < T::taylor_threshold() {
        series(x * x, [1.0, -1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362880.0])
    } else {
        x.sin() / x
    }
}

/// `(1 - cos x) / x^2`, evaluated as `sinc(x/2)^2 / 2` (no cancellation at any x).
#[inline]
pub(crate) fn one_minus_cos_over_x2<T: Real>(x: T) -> T {
    let s = sinc(x * T::lit(0.5));
    s * s * T::lit(0.5)
}

/// `(x - sin x) / x^3`.
#[inline]
pub(crate) fn x_minus_sin_over_x3<T: Real>(x: T) -> T {
    if x.abs() < T::taylor_threshold() {
        series(x * x, [1.0 / 6.0, -1.0 / 120.0, 1.0 / 5040.0, -1.0 / 362880.0, 1.0 / 39916800.0])
    } else {
        (x - x.sin()) / (x * x * x)
    }
}

/// `(1 - (x/2) cot(x/2)) / x^2`, the coefficient of `[w]x^2` in `Jl(w)^-1`. Finite for
/// `|x| < 2 pi`; callers check that.
#[inline]
pub(crate) fn jinv_coefficient<T: Real>(x: T) -> T {
    if x.abs() < T::taylor_threshold() {
        series(x * x, [1.0 / 12.0, 1.0 / 720.0, 1.0 / 30240.0, 1.0 / 1209600.0, 1.0 / 47900160.0])
    } else {
        let h = x * T::lit(0.5);
        (T::one() - h * h.cos() / h.sin()) / (x * x)
    }
}

/// The skew-symmetric matrix `[w]x` with `[w]x p = w x p`.
///
/// ```
/// use pose_core::rotation::so3::hat;
/// use nalgebra::Vector3;
/// let (w, p) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(-1.0, 0.5, 2.0));
/// assert_eq!(hat(&w) * p, w.cross(&p));
/// ```
pub fn hat<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -w.z, w.y, w.z, z, -w.x, -w.y, w.x, z)
}

/// The vector of a skew-symmetric matrix (the antisymmetric part of any matrix).
///
/// ```
/// use pose_core::rotation::so3::{hat, vee};
/// use nalgebra::Vector3;
/// let w = Vector3::new(1.0, 2.0, 3.0);
/// assert_eq!(vee(&hat(&w)), w);
/// ```
pub fn vee<T: Real>(m: &Matrix3<T>) -> Vector3<T> {
    let h = T::lit(0.5);
    Vector3::new((m[(2, 1)] - m[(1, 2)]) * h, (m[(0, 2)] - m[(2, 0)]) * h, (m[(1, 0)] - m[(0, 1)]) * h)
}

/// Left Jacobian of SO(3): `exp(w + d) = exp(Jl(w) d) exp(w)` to first order. It is also
/// the patent's translation matrix `V` of the se(3) exponential.
///
/// ```
/// use pose_core::rotation::so3::left_jacobian;
/// use nalgebra::{Matrix3, Vector3};
/// assert_eq!(left_jacobian(&Vector3::<f64>::zeros()), Matrix3::identity());
/// ```
pub fn left_jacobian<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    let th = w.norm_squared().fsqrt();
    if !(th <= T::lit(LARGE_ANGLE)) {
        // In the unit axis: `k k` would overflow for |w| above 1e19 (f32) or 1e154 (f64).
        let (a, th) = unit_axis(w);
        let k = hat(&a);
        if !th.finite() {
            // |w| beyond the type's range (finite components): the limit I + [a]x^2 of the
            // terms in 1/theta (fuzzing found NaN from cos(inf)).
            return Matrix3::identity() + k * k;
        }
        return Matrix3::identity() + k * ((T::one() - th.cos()) / th) + k * k * (T::one() - th.sin() / th);
    }
    let k = hat(w);
    Matrix3::identity() + k * one_minus_cos_over_x2(th) + k * k * x_minus_sin_over_x3(th)
}

/// The derivatives of the nine entries of `exp(w)` with respect to `w`: row `k`, column
/// `3 i + j` is `d R_ij / d w_k` (OpenCV's `Rodrigues` Jacobian for a rotation vector, 3x9).
/// From `R = I + a [w]x + b [w]x^2` with `a = sin t / t`, `b = (1 - cos t) / t^2`:
/// `dR/dw_k = a [e_k]x + b ([e_k]x [w]x + [w]x [e_k]x) + w_k (c1 [w]x + c2 [w]x^2)`,
/// `c1 = (t cos t - sin t) / t^3`, `c2 = (t sin t - 2 (1 - cos t)) / t^4` (series below the
/// Taylor threshold, where both cancel). An error for a non-finite `w`.
///
/// ```
/// use pose_core::rotation::so3::{exp_matrix_jacobian, Rotation};
/// use nalgebra::Vector3;
/// let w = Vector3::new(0.3_f64, -0.2, 0.5);
/// let j = exp_matrix_jacobian(&w).unwrap();
/// // Central differences of R's entries.
/// let h = 1e-6;
/// for k in 0..3 {
///     let mut e = Vector3::zeros();
///     e[k] = h;
///     let d = (Rotation::from_rotation_vector(&(w + e)).unwrap().matrix() - Rotation::from_rotation_vector(&(w - e)).unwrap().matrix()) / (2.0 * h);
///     for i in 0..3 { for c in 0..3 { assert!((j[(k, 3 * i + c)] - d[(i, c)]).abs() < 1e-9); } }
/// }
/// ```
pub fn exp_matrix_jacobian<T: Real>(w: &Vector3<T>) -> Result<nalgebra::SMatrix<T, 3, 9>> {
    if !all_finite(w.as_slice()) {
        return Err(Error::NonFinite { what: "rotation vector" });
    }
    let t = w.norm_squared().fsqrt();
    let (a, b) = (sinc(t), one_minus_cos_over_x2(t));
    let (c1, c2) = if t < T::taylor_threshold() {
        let t2 = t * t;
        (
            -T::one() / T::lit(3.0)
                + t2 * (T::one() / T::lit(30.0) + t2 * (-T::one() / T::lit(840.0) + t2 / T::lit(45360.0))),
            -T::one() / T::lit(12.0)
                + t2 * (T::one() / T::lit(180.0) + t2 * (-T::one() / T::lit(6720.0) + t2 / T::lit(453600.0))),
        )
    } else {
        let (s, c) = t.sin_cos();
        ((t * c - s) / (t * t * t), (t * s - T::lit(2.0) * (T::one() - c)) / (t * t * t * t))
    };
    if !(t.finite() && c1.finite() && c2.finite()) {
        return Err(Error::NonFinite { what: "rotation vector (too large for the Jacobian)" });
    }
    let k = hat(w);
    let k2 = k * k;
    let mut out = nalgebra::SMatrix::<T, 3, 9>::zeros();
    for m in 0..3 {
        let mut e = Vector3::zeros();
        e[m] = T::one();
        let em = hat(&e);
        let d = em * a + (em * k + k * em) * b + (k * c1 + k2 * c2) * w[m];
        for i in 0..3 {
            for j in 0..3 {
                out[(m, 3 * i + j)] = d[(i, j)];
            }
        }
    }
    Ok(out)
}

/// OpenCV's `Rodrigues` Jacobian for a matrix (9x3): row `3 i + j`, column `k` is
/// `d r_k / d R_ij` of OpenCV's formula `r = theta / (2 sin theta) vee(R - R^T)`,
/// `theta = acos((trace R - 1) / 2)`, the nine entries taken as independent. At angles with
/// `sin theta < 1e-5` OpenCV's values: `vee` halved near the identity, zero near a half turn
/// (where the formula has no derivative). The matrix is trusted to be a rotation.
///
/// ```
/// use pose_core::rotation::so3::{log_matrix_jacobian, Rotation};
/// use nalgebra::Vector3;
/// let r = Rotation::from_rotation_vector(&Vector3::new(0.3_f64, -0.2, 0.5)).unwrap();
/// let j = log_matrix_jacobian(r.matrix());
/// // Near the identity: d r / d R_21 = 1/2 along x.
/// assert!((log_matrix_jacobian(Rotation::<f64>::identity().matrix())[(7, 0)] - 0.5).abs() < 1e-15);
/// assert!(j.iter().all(|x| x.is_finite()));
/// ```
pub fn log_matrix_jacobian<T: Real>(m: &Matrix3<T>) -> nalgebra::SMatrix<T, 9, 3> {
    let half = T::lit(0.5);
    let tr = ((m.trace() - T::one()) * half).max(-T::one()).min(T::one());
    let theta = tr.acos();
    let beta = theta.sin();
    let om = Vector3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]);
    let mut out = nalgebra::SMatrix::<T, 9, 3>::zeros();
    // d om_k / d R_ij: +1 and -1 at the antisymmetric pairs.
    let pairs = [((2, 1), (1, 2)), ((0, 2), (2, 0)), ((1, 0), (0, 1))];
    if beta >= T::lit(1e-5) {
        let f = theta / (T::lit(2.0) * beta);
        // d f / d theta = (1 - theta cot theta) / (2 sin theta); d theta / d R_ii = -1 / (2 sin theta).
        let df = (T::one() - theta * theta.cos() / beta) / (T::lit(2.0) * beta);
        let dtheta = -T::one() / (T::lit(2.0) * beta);
        for (k, ((i1, j1), (i2, j2))) in pairs.iter().enumerate() {
            out[(3 * i1 + j1, k)] += f;
            out[(3 * i2 + j2, k)] -= f;
            for d in 0..3 {
                out[(4 * d, k)] += om[k] * df * dtheta;
            }
        }
    } else if tr > T::zero() {
        for (k, ((i1, j1), (i2, j2))) in pairs.iter().enumerate() {
            out[(3 * i1 + j1, k)] = half;
            out[(3 * i2 + j2, k)] = -half;
        }
    }
    out
}

/// Above this angle (radians) exp and the left Jacobian work with the unit axis and the angle
/// reduced modulo 2 pi: the products of `hat(w)` overflow for huge `w` (fuzzing found
/// `from_rotation_vector` returning NaN for finite input). Far above any angle a solver meets.
const LARGE_ANGLE: f64 = 1e4;

/// The unit axis and the norm of a finite `w`, computed without overflow (scaled by its largest
/// component). The norm is infinite only when it exceeds the type's range.
fn unit_axis<T: Real>(w: &Vector3<T>) -> (Vector3<T>, T) {
    let s = w.amax();
    let u = w / s;
    let n = u.norm_squared().fsqrt();
    (u / n, s * n)
}

/// Right Jacobian of SO(3): `exp(w + d) = exp(w) exp(Jr(w) d)` to first order;
/// `Jr(w) = Jl(-w)`.
///
/// ```
/// use pose_core::rotation::so3::{left_jacobian, right_jacobian};
/// use nalgebra::Vector3;
/// let w = Vector3::new(0.1, -0.4, 0.7);
/// assert!((right_jacobian(&w) - left_jacobian(&-w)).norm() < 1e-15);
/// ```
pub fn right_jacobian<T: Real>(w: &Vector3<T>) -> Matrix3<T> {
    left_jacobian(&-w)
}

fn check_jinv_domain<T: Real>(w: &Vector3<T>) -> Result<T> {
    if !all_finite(w.as_slice()) {
        return Err(Error::NonFinite { what: "rotation vector" });
    }
    let th = w.norm_squared().fsqrt();
    // Jl is singular at theta = 2 pi k, k >= 1; refuse a neighbourhood of relative size
    // sqrt(eps) where the inverse would have entries beyond 1/sqrt(eps).
    if th >= T::two_pi() * (T::one() - T::EPS.fsqrt()) {
        return Err(Error::Singular { what: "SO(3) Jacobian at |w| >= 2 pi" });
    }
    Ok(th)
}

/// Inverse of the left Jacobian: `I - [w]x / 2 + D [w]x^2`. Defined for `|w| < 2 pi`; an
/// error beyond (where `Jl` is singular).
///
/// ```
/// use pose_core::rotation::so3::{left_jacobian, left_jacobian_inverse};
/// use nalgebra::{Matrix3, Vector3};
/// let w = Vector3::new(0.3, 2.0, -1.0);
/// let p = left_jacobian(&w) * left_jacobian_inverse(&w).unwrap();
/// assert!((p - Matrix3::identity()).norm() < 1e-14);
/// ```
pub fn left_jacobian_inverse<T: Real>(w: &Vector3<T>) -> Result<Matrix3<T>> {
    let th = check_jinv_domain(w)?;
    let k = hat(w);
    Ok(Matrix3::identity() - k * T::lit(0.5) + k * k * jinv_coefficient(th))
}

/// Inverse of the right Jacobian: `Jr(w)^-1 = Jl(-w)^-1`. Defined for `|w| < 2 pi`.
///
/// ```
/// use pose_core::rotation::so3::{right_jacobian, right_jacobian_inverse};
/// use nalgebra::{Matrix3, Vector3};
/// let w = Vector3::new(0.3, 2.0, -1.0);
/// let p = right_jacobian(&w) * right_jacobian_inverse(&w).unwrap();
/// assert!((p - Matrix3::identity()).norm() < 1e-14);
/// ```
pub fn right_jacobian_inverse<T: Real>(w: &Vector3<T>) -> Result<Matrix3<T>> {
    left_jacobian_inverse(&-w)
}

/// Largest entry of `|M^T M - I|`.
fn orthogonality_error<T: Real>(m: &Matrix3<T>) -> T {
    (m.transpose() * m - Matrix3::identity()).amax()
}

/// A rotation matrix: orthonormal with determinant +1.
///
/// Raw matrices are validated by [`Rotation::try_from_matrix`]; [`Rotation::project`]
/// takes the nearest rotation of any matrix.
///
/// ```
/// use pose_core::Rotation;
/// use nalgebra::{Matrix3, Vector3};
/// let r = Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, core::f64::consts::FRAC_PI_2)).unwrap();
/// let p = r * Vector3::new(1.0, 0.0, 0.0);
/// assert!((p - Vector3::y()).norm() < 1e-15);
/// assert!(Rotation::try_from_matrix(&(Matrix3::identity() * 2.0)).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotation<T> {
    m: Matrix3<T>,
}

impl<T: Real> Rotation<T> {
    /// The identity.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// assert_eq!(Rotation::<f32>::identity().angle(), 0.0);
    /// ```
    pub fn identity() -> Self {
        Self { m: Matrix3::identity() }
    }

    /// Accepts a matrix that is a rotation to within [`Real::unit_tolerance`]
    /// (`max |R^T R - I|`, determinant positive), and returns the nearest exact rotation.
    ///
    /// ```
    /// use pose_core::{Rotation, Error};
    /// use nalgebra::Matrix3;
    /// let flip = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, -1.0));
    /// assert!(matches!(Rotation::try_from_matrix(&flip), Err(Error::NotRotation { .. })));
    /// ```
    pub fn try_from_matrix(m: &Matrix3<T>) -> Result<Self> {
        if !all_finite(m.as_slice()) {
            return Err(Error::NonFinite { what: "rotation matrix" });
        }
        let err = orthogonality_error(m);
        let det = m.determinant();
        if err > T::unit_tolerance() || det <= T::zero() {
            return Err(Error::NotRotation { orthogonality_error: err.to_f64(), determinant: det.to_f64() });
        }
        if err <= T::lit(16.0) * T::EPS {
            Ok(Self { m: *m })
        } else {
            Self::project(m)
        }
    }

    /// Wraps a matrix without checking it. The caller guarantees a rotation.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Matrix3;
    /// // A quarter turn about z, known to be a rotation: no check, no projection.
    /// let r = Rotation::from_matrix_unchecked(Matrix3::new(0.0_f64, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0));
    /// assert!((r.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    /// ```
    pub fn from_matrix_unchecked(m: Matrix3<T>) -> Self {
        Self { m }
    }

    /// The rotation nearest to `m` in the Frobenius norm: `U diag(1, 1, det(U V^T)) V^T` from
    /// the SVD `m = U S V^T` (patent, initial estimate). The determinant fix means a
    /// reflection is turned into the nearest proper rotation. An error for non-finite input,
    /// or when `m` has rank below 2 (the nearest rotation is then not unique).
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Matrix3;
    /// let r = Rotation::project(&(Matrix3::<f64>::identity() * 3.0)).unwrap();
    /// assert_eq!(r, Rotation::identity());
    /// ```
    pub fn project(m: &Matrix3<T>) -> Result<Self> {
        Ok(Self::project_with_singular_values(m)?.0)
    }

    /// [`Rotation::project`] and the singular values of `m` (in no particular order), from
    /// one SVD.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Matrix3;
    /// // A scaled rotation: the nearest rotation is the identity, the singular values are the scales.
    /// let (r, sv) = Rotation::project_with_singular_values(&Matrix3::from_diagonal(&nalgebra::Vector3::new(2.0_f64, 3.0, 4.0))).unwrap();
    /// assert!(r.angle() < 1e-15);
    /// assert!((sv.sum() - 9.0).abs() < 1e-12);
    /// ```
    pub fn project_with_singular_values(m: &Matrix3<T>) -> Result<(Self, Vector3<T>)> {
        if !all_finite(m.as_slice()) {
            return Err(Error::NonFinite { what: "matrix" });
        }
        let scale = m.amax();
        if scale == T::zero() {
            return Err(Error::Degenerate { reason: "the zero matrix has no nearest rotation" });
        }
        let a = m / scale;
        // One-sided Jacobi (linalg::svd3_signed), not nalgebra's 3x3 SVD, which goes through
        // the eigenvectors of a^T a and loses the weak directions (regression
        // `align_vectors_weights_1e10`).
        let (u, s, v) = crate::linalg::svd3_signed(&a);
        let (smax, smid) = (s[0], s[1]);
        if !(smid > T::lit(8.0) * T::EPS * smax) {
            return Err(Error::Degenerate {
                reason: "matrix has rank below 2: its nearest rotation is not unique",
            });
        }
        // U and V are rotations and s[2] is signed: U V^T maximises trace(R^T a) over SO(3)
        // (the determinant fix is already in the sign).
        let mut r = u * v.transpose();
        let s = Vector3::new(s[0], s[1], s[2].abs());
        // The SVD's factors can come back non-finite on a matrix whose entries span many
        // orders of magnitude (fuzzing found a NaN "rotation" in the fuzzer's build): refuse
        // anything that is not a rotation rather than return it.
        let ortho = (r.transpose() * r - Matrix3::identity()).amax();
        if !all_finite(r.as_slice()) || !(ortho <= T::unit_tolerance()) {
            return Err(Error::Singular {
                what: "SVD of the 3x3 matrix (non-finite or non-orthogonal factors)",
            });
        }
        // An ill-conditioned SVD leaves its product up to 1e-4 from orthonormal in f32: the
        // quaternion round trip (Shepperd, normalised) makes it a rotation to rounding.
        if ortho > T::lit(16.0) * T::EPS {
            r = super::quaternion::UnitQuaternion::from_matrix_unchecked(&r).to_matrix();
        }
        Ok((Self { m: r }, s * scale))
    }

    /// The exponential map: rotation by `|w|` radians about `w`.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let w = Vector3::new(0.1_f64, 0.2, -0.3);
    /// let r = Rotation::from_rotation_vector(&w).unwrap();
    /// assert!((r.log() - w).norm() < 1e-15);
    /// ```
    pub fn from_rotation_vector(w: &Vector3<T>) -> Result<Self> {
        // The scaled norm only when the plain one overflows (it costs a division and a sqrt).
        if !all_finite(w.as_slice()) || (!w.norm_squared().fsqrt().finite() && !unit_axis(w).1.finite()) {
            return Err(Error::NonFinite { what: "rotation vector" });
        }
        Ok(Self::exp_unchecked(w))
    }

    /// exp for finite `w` (unchecked).
    pub(crate) fn exp_unchecked(w: &Vector3<T>) -> Self {
        // `fsqrt`: nalgebra's `norm` is libm's software `sqrtf` on a Cortex-M.
        let th = w.norm_squared().fsqrt();
        if !(th <= T::lit(LARGE_ANGLE)) {
            let (a, th) = unit_axis(w);
            let th = if th.finite() { th % T::two_pi() } else { T::zero() };
            return Self::exp_unchecked(&(a * th));
        }
        let k = hat(w);
        // (One sin_cos of the half angle for both coefficients was 10 % faster but moved
        // results by an ulp, enough to move coplanar POSIT's documented non-least-squares fixed
        // point on a frontal plane from 4.55 to 5.17 degrees: kept as it is.)
        Self { m: Matrix3::identity() + k * sinc(th) + k * k * one_minus_cos_over_x2(th) }
    }

    /// The logarithm: the rotation vector with angle in `[0, pi]`, through the quaternion
    /// (full precision near 0 and near pi).
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let w = Vector3::new(0.3_f64, -0.2, 1.1);
    /// assert!((Rotation::from_rotation_vector(&w).unwrap().log() - w).norm() < 1e-15);
    /// ```
    pub fn log(&self) -> Vector3<T> {
        UnitQuaternion::from_matrix_unchecked(&self.m).to_rotation_vector()
    }

    /// Rotation by `angle` radians about `axis` (non-zero, normalised here).
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let r = Rotation::from_axis_angle(&Vector3::new(0.0, 0.0, 5.0), 0.5_f64).unwrap();
    /// assert!((r.angle() - 0.5).abs() < 1e-15);
    /// ```
    pub fn from_axis_angle(axis: &Vector3<T>, angle: T) -> Result<Self> {
        Ok(UnitQuaternion::from_axis_angle(axis, angle)?.into())
    }

    /// Unit axis and angle in `[0, pi]`. At angle 0 the axis is undefined and `z` is returned.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let (axis, angle) = Rotation::from_rotation_vector(&Vector3::new(0.0_f64, 0.0, -0.5)).unwrap().to_axis_angle();
    /// assert!((axis - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15 && (angle - 0.5).abs() < 1e-15);
    /// ```
    pub fn to_axis_angle(&self) -> (Vector3<T>, T) {
        self.to_quaternion().to_axis_angle()
    }

    /// The matrix.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// assert_eq!(Rotation::<f64>::identity().matrix(), &nalgebra::Matrix3::identity());
    /// ```
    pub fn matrix(&self) -> &Matrix3<T> {
        &self.m
    }

    /// The inverse rotation (the transpose).
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let r = Rotation::from_rotation_vector(&Vector3::new(0.3_f64, -0.2, 1.1)).unwrap();
    /// assert!((r * r.inverse()).angle() < 1e-15);
    /// ```
    pub fn inverse(&self) -> Self {
        Self { m: self.m.transpose() }
    }

    /// Rotation angle in `[0, pi]`.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// assert!((Rotation::from_rotation_vector(&Vector3::new(0.0_f64, 3.0, 4.0)).unwrap().angle() - (5.0 - 2.0 * std::f64::consts::PI).abs()).abs() < 1e-14);
    /// ```
    pub fn angle(&self) -> T {
        // 2 atan2(|v|, w) of the quaternion (w >= 0): what log().norm() gives, without scaling
        // the vector and taking its norm again.
        let q = UnitQuaternion::from_matrix_unchecked(&self.m);
        T::lit(2.0) * q.vector().norm_squared().fsqrt().atan2(q.w())
    }

    /// Angle in `[0, pi]` of `self^-1 other` (the geodesic distance).
    ///
    /// ```
    /// use pose_core::Rotation;
    /// let a = Rotation::<f64>::identity();
    /// assert_eq!(a.angle_to(&a), 0.0);
    /// ```
    pub fn angle_to(&self, other: &Self) -> T {
        (self.inverse() * *other).angle()
    }

    /// Turns a point.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let r = Rotation::from_rotation_vector(&Vector3::new(0.0_f64, 0.0, std::f64::consts::FRAC_PI_2)).unwrap();
    /// assert!((r.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
    /// ```
    pub fn rotate(&self, p: &Vector3<T>) -> Vector3<T> {
        self.m * p
    }

    /// The unit quaternion (w >= 0).
    ///
    /// ```
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let q = Rotation::from_rotation_vector(&Vector3::new(0.0_f64, 0.0, std::f64::consts::PI / 3.0)).unwrap().to_quaternion();
    /// assert!((q.w() - 0.75_f64.sqrt()).abs() < 1e-15 && (q.z() - 0.5).abs() < 1e-15);
    /// ```
    pub fn to_quaternion(&self) -> UnitQuaternion<T> {
        UnitQuaternion::from_matrix_unchecked(&self.m)
    }

    /// A uniformly distributed rotation from three independent uniform numbers in `[0, 1)`
    /// (Shoemake, "Uniform random rotations", Graphics Gems III, 1992). Inputs outside
    /// `[0, 1]` are clamped. A uniform axis with a uniform angle is *not* uniform.
    ///
    /// ```
    /// use pose_core::Rotation;
    /// let r = Rotation::<f64>::from_uniform(0.25, 0.5, 0.75);
    /// assert!((r.matrix().determinant() - 1.0).abs() < 1e-15);
    /// ```
    pub fn from_uniform(u1: T, u2: T, u3: T) -> Self {
        let c = |u: T| if u.finite() { u.max(T::zero()).min(T::one()) } else { T::zero() };
        let (u1, u2, u3) = (c(u1), c(u2), c(u3));
        let a = (T::one() - u1).fsqrt();
        let b = u1.fsqrt();
        let (t2, t3) = (T::two_pi() * u2, T::two_pi() * u3);
        UnitQuaternion::new_unchecked(b * t3.cos(), a * t2.sin(), a * t2.cos(), b * t3.sin()).into()
    }
}

impl<T: Real> From<UnitQuaternion<T>> for Rotation<T> {
    fn from(q: UnitQuaternion<T>) -> Self {
        Self { m: q.to_matrix() }
    }
}

impl<T: Real> core::ops::Mul for Rotation<T> {
    type Output = Self;
    /// Composition: `(a * b) p = a (b p)`.
    fn mul(self, b: Self) -> Self {
        Self { m: self.m * b.m }
    }
}

impl<T: Real> core::ops::Mul<Vector3<T>> for Rotation<T> {
    type Output = Vector3<T>;
    fn mul(self, p: Vector3<T>) -> Vector3<T> {
        self.apply(&p)
    }
}

impl<T: Real> core::ops::Mul<&Vector3<T>> for Rotation<T> {
    type Output = Vector3<T>;
    fn mul(self, p: &Vector3<T>) -> Vector3<T> {
        self.apply(p)
    }
}

impl<T: Real> Rotation<T> {
    /// `R p`; on 32-bit ARM written out, nine products in the order of nalgebra's product (the
    /// same bits), in one function out of line: at the firmware's opt-level "s" nalgebra's
    /// product was a generic out-of-line loop of about 108 instructions per point on the
    /// Cortex-M4 (RANSAC 1,047,299 -> 936,363 instructions written out, issue 23; inlined at
    /// every call it added 6.3 KB to the firmware's `.text`). Elsewhere nalgebra's, which
    /// x86-64 vectorises.
    #[inline(always)]
    fn apply(&self, p: &Vector3<T>) -> Vector3<T> {
        if cfg!(target_arch = "arm") {
            rotate(&self.m, p)
        } else {
            self.m * p
        }
    }
}

/// `m p`, written out (see [`Rotation::apply`]).
#[inline(never)]
fn rotate<T: Real>(m: &Matrix3<T>, p: &Vector3<T>) -> Vector3<T> {
    Vector3::new(
        m[(0, 0)] * p.x + m[(0, 1)] * p.y + m[(0, 2)] * p.z,
        m[(1, 0)] * p.x + m[(1, 1)] * p.y + m[(1, 2)] * p.z,
        m[(2, 0)] * p.x + m[(2, 1)] * p.y + m[(2, 2)] * p.z,
    )
}
