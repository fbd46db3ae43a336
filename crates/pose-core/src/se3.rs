//! SE(3): rigid motions `T = [R t; 0 1]`, with the exponential and logarithm of the patent.
//!
//! se(3) vectors are `xi = [v; w]`: translation part first, rotation part last (the patent's
//! update `d = [d1..d6]`). The exponential (patent, Lie algebra parametrization):
//! `R = exp(w)`, `t = V v` with `V = I + (1 - cos theta)/theta^2 [w]x + (theta - sin theta)/theta^3 [w]x^2`,
//! the patent's `(Id + (1 - cos theta)[u]x/theta + (1 - sin theta/theta)[u]x^2)` written for a
//! non-unit `w = theta u`; `V` is the left Jacobian of SO(3).
//!
//! As a camera pose an `Se3` maps world to camera: `X_cam = R X_world + t`
//! (`camera_from_world`); the camera centre in the world is `-R^T t`.

use crate::rotation::so3::{self, hat, left_jacobian_inverse, x_minus_sin_over_x3, Rotation};
use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3, Vector6};

/// A rigid motion: rotation then translation, `p -> R p + t`.
///
/// ```
/// use pose_core::{Se3, Rotation};
/// use nalgebra::Vector3;
/// // A camera 5 units behind the world origin, looking along +z.
/// let camera_from_world = Se3::new(Rotation::identity(), Vector3::new(0.0, 0.0, 5.0));
/// assert_eq!(camera_from_world.transform_point(&Vector3::zeros()), Vector3::new(0.0, 0.0, 5.0));
/// assert_eq!(camera_from_world.camera_center(), Vector3::new(0.0, 0.0, -5.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3<T> {
    /// `R`.
    pub rotation: Rotation<T>,
    /// `t`.
    pub translation: Vector3<T>,
}

impl<T: Real> Se3<T> {
    /// The identity.
    ///
    /// ```
    /// use pose_core::Se3;
    /// use nalgebra::Vector3;
    /// let p = Vector3::new(1.0_f64, 2.0, 3.0);
    /// assert_eq!(Se3::<f64>::identity() * p, p);
    /// ```
    pub fn identity() -> Self {
        Self { rotation: Rotation::identity(), translation: Vector3::zeros() }
    }

    /// From rotation and translation.
    ///
    /// ```
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// let t = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)).unwrap(), Vector3::new(1.0, 0.0, 0.0));
    /// assert!((t * Vector3::new(1.0, 0.0, 0.0) - Vector3::new(1.0, 1.0, 0.0)).norm() < 1e-15);
    /// ```
    pub fn new(rotation: Rotation<T>, translation: Vector3<T>) -> Self {
        Self { rotation, translation }
    }

    /// The exponential of `xi = [v; w]` (patent formula, module docs).
    ///
    /// ```
    /// use pose_core::Se3;
    /// use nalgebra::Vector6;
    /// let xi = Vector6::new(1.0, 2.0, 3.0, 0.1, -0.2, 0.3);
    /// let t = Se3::exp(&xi).unwrap();
    /// assert!((t.log().unwrap() - xi).norm() < 1e-14);
    /// ```
    pub fn exp(xi: &Vector6<T>) -> Result<Self> {
        if !all_finite(xi.as_slice()) {
            return Err(Error::NonFinite { what: "se(3) vector" });
        }
        let v = Vector3::new(xi[0], xi[1], xi[2]);
        let w = Vector3::new(xi[3], xi[4], xi[5]);
        let translation = so3::left_jacobian(&w) * v;
        // V v can overflow for |v| near the type's maximum (fuzzing).
        if !all_finite(translation.as_slice()) {
            return Err(Error::NonFinite { what: "se(3) exp: the translation exceeds the type's range" });
        }
        Ok(Self { rotation: Rotation::exp_unchecked(&w), translation })
    }

    /// The logarithm `[v; w]` with `|w|` in `[0, pi]`. An error only for a non-finite
    /// translation.
    ///
    /// ```
    /// use pose_core::Se3;
    /// use nalgebra::Vector6;
    /// let xi = Vector6::new(0.3, -1.0, 2.0, 0.4, 0.1, -0.5);
    /// assert!((Se3::exp(&xi).unwrap().log().unwrap() - xi).norm() < 1e-14);
    /// ```
    pub fn log(&self) -> Result<Vector6<T>> {
        if !all_finite(self.translation.as_slice()) {
            return Err(Error::NonFinite { what: "translation" });
        }
        let w = self.rotation.log();
        // |w| <= pi, so V is invertible.
        let v = left_jacobian_inverse(&w)? * self.translation;
        Ok(Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z))
    }

    /// The inverse motion `[R^T, -R^T t]`.
    ///
    /// ```
    /// use pose_core::Se3;
    /// use nalgebra::{Vector3, Vector6};
    /// let t = Se3::exp(&Vector6::new(0.3, -1.0, 2.0, 0.4, 0.1, -0.5)).unwrap();
    /// let p = Vector3::new(1.0, 2.0, 3.0);
    /// assert!((t.inverse() * (t * p) - p).norm() < 1e-14);
    /// ```
    pub fn inverse(&self) -> Self {
        let ri = self.rotation.inverse();
        Self { rotation: ri, translation: -(ri * self.translation) }
    }

    /// `R p + t`.
    ///
    /// ```
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// let t = Se3::new(Rotation::identity(), Vector3::new(0.0, 0.0, 5.0));
    /// assert_eq!(t.transform_point(&Vector3::new(1.0_f64, 0.0, 0.0)), Vector3::new(1.0, 0.0, 5.0));
    /// ```
    pub fn transform_point(&self, p: &Vector3<T>) -> Vector3<T> {
        self.rotation * *p + self.translation
    }

    /// For a camera pose (`camera_from_world`): the camera centre in world coordinates,
    /// `-R^T t`.
    ///
    /// ```
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// // A camera 5 units in front of the world origin, looking at it.
    /// let camera_from_world = Se3::new(Rotation::identity(), Vector3::new(0.0_f64, 0.0, 5.0));
    /// assert_eq!(camera_from_world.camera_center(), Vector3::new(0.0, 0.0, -5.0));
    /// ```
    pub fn camera_center(&self) -> Vector3<T> {
        -(self.rotation.inverse() * self.translation)
    }

    /// The adjoint for `[v; w]` ordering: `Ad_T = [[R, [t]x R], [0, R]]`, so that
    /// `T exp(xi) T^-1 = exp(Ad_T xi)`.
    ///
    /// ```
    /// use pose_core::Se3;
    /// use nalgebra::Vector6;
    /// let t = Se3::exp(&Vector6::new(0.3, -1.0, 2.0, 0.4, 0.1, -0.5)).unwrap();
    /// let xi = Vector6::new(0.1, 0.2, -0.1, 0.05, -0.02, 0.3);
    /// let lhs = t * Se3::exp(&xi).unwrap() * t.inverse();
    /// let rhs = Se3::exp(&(t.adjoint() * xi)).unwrap();
    /// assert!((lhs.to_matrix() - rhs.to_matrix()).norm() < 1e-14);
    /// ```
    pub fn adjoint(&self) -> Matrix6<T> {
        let r = *self.rotation.matrix();
        let tr = hat(&self.translation) * r;
        let mut a = Matrix6::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        a.fixed_view_mut::<3, 3>(0, 3).copy_from(&tr);
        a.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        a
    }

    /// The 4x4 homogeneous matrix.
    ///
    /// ```
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// let m = Se3::new(Rotation::identity(), Vector3::new(1.0_f64, 2.0, 3.0)).to_matrix();
    /// assert_eq!((m[(0, 3)], m[(1, 3)], m[(2, 3)], m[(3, 3)]), (1.0, 2.0, 3.0, 1.0));
    /// ```
    pub fn to_matrix(&self) -> Matrix4<T> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(self.rotation.matrix());
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        m
    }

    /// From a 4x4 homogeneous matrix: the last row must be `[0 0 0 1]` and the 3x3 block a
    /// rotation (see [`Rotation::try_from_matrix`]).
    ///
    /// ```
    /// use pose_core::Se3;
    /// use nalgebra::Matrix4;
    /// assert_eq!(Se3::<f64>::try_from_matrix(&Matrix4::identity()).unwrap(), Se3::identity());
    /// assert!(Se3::<f64>::try_from_matrix(&(Matrix4::identity() * 2.0)).is_err());
    /// ```
    pub fn try_from_matrix(m: &Matrix4<T>) -> Result<Self> {
        if !all_finite(m.as_slice()) {
            return Err(Error::NonFinite { what: "4x4 pose matrix" });
        }
        let row = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)] - T::one()];
        if row.iter().any(|x| x.abs() > T::unit_tolerance()) {
            return Err(Error::InvalidArgument {
                what: "4x4 pose matrix",
                reason: "last row must be [0 0 0 1]",
            });
        }
        let r: Matrix3<T> = m.fixed_view::<3, 3>(0, 0).into_owned();
        Ok(Self {
            rotation: Rotation::try_from_matrix(&r)?,
            translation: m.fixed_view::<3, 1>(0, 3).into_owned(),
        })
    }
}

/// `(theta^2 + 2 cos theta - 2) / (2 theta^4)`.
fn c3<T: Real>(th: T) -> T {
    if th.abs() < T::taylor_threshold() {
        let x2 = th * th;
        T::lit(1.0 / 24.0)
            - x2 * (T::lit(1.0 / 720.0) - x2 * (T::lit(1.0 / 40320.0) - x2 * T::lit(1.0 / 3628800.0)))
    } else {
        let x2 = th * th;
        (x2 + T::lit(2.0) * th.cos() - T::lit(2.0)) / (T::lit(2.0) * x2 * x2)
    }
}

/// `(2 theta - 3 sin theta + theta cos theta) / (2 theta^5)`.
fn c4<T: Real>(th: T) -> T {
    if th.abs() < T::taylor_threshold() {
        let x2 = th * th;
        T::lit(1.0 / 120.0)
            - x2 * (T::lit(1.0 / 2520.0) - x2 * (T::lit(1.0 / 120960.0) - x2 * T::lit(1.0 / 7983360.0)))
    } else {
        let x2 = th * th;
        (T::lit(2.0) * th - T::lit(3.0) * th.sin() + th * th.cos()) / (T::lit(2.0) * x2 * x2 * th)
    }
}

/// Left Jacobian of SE(3) for `xi = [v; w]`: `exp(xi + d) = exp(Jl(xi) d) exp(xi)` to first
/// order; `[[Jl_so3(w), Q(v, w)], [0, Jl_so3(w)]]` with Barfoot's `Q` (State Estimation for
/// Robotics, eq. 7.86).
///
/// ```
/// use pose_core::se3::left_jacobian;
/// use nalgebra::{Matrix6, Vector6};
/// assert_eq!(left_jacobian(&Vector6::<f64>::zeros()), Matrix6::identity());
/// ```
pub fn left_jacobian<T: Real>(xi: &Vector6<T>) -> Matrix6<T> {
    let v = Vector3::new(xi[0], xi[1], xi[2]);
    let w = Vector3::new(xi[3], xi[4], xi[5]);
    let th = w.norm_squared().fsqrt();
    let (wx, vx) = (hat(&w), hat(&v));
    let wv = wx * vx;
    let vw = vx * wx;
    let wvw = wv * wx;
    let q = vx * T::lit(0.5)
        + (wv + vw + wvw) * x_minus_sin_over_x3(th)
        + (wx * wv + vw * wx - wvw * T::lit(3.0)) * c3(th)
        + (wvw * wx + wx * wvw) * c4(th);
    let jl = so3::left_jacobian(&w);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&jl);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&q);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&jl);
    m
}

/// Right Jacobian of SE(3): `exp(xi + d) = exp(xi) exp(Jr(xi) d)`; `Jr(xi) = Jl(-xi)`.
///
/// ```
/// use pose_core::se3::right_jacobian;
/// use pose_core::Se3;
/// use nalgebra::Vector6;
/// let xi = Vector6::new(0.3, -1.0, 2.0, 0.4, 0.1, -0.5);
/// let d = Vector6::new(1.0, -2.0, 0.5, 0.3, 0.2, -0.1) * 1e-7;
/// let lhs = Se3::exp(&(xi + d)).unwrap();
/// let rhs = Se3::exp(&xi).unwrap() * Se3::exp(&(right_jacobian(&xi) * d)).unwrap();
/// assert!((lhs.to_matrix() - rhs.to_matrix()).amax() < 1e-12);
/// ```
pub fn right_jacobian<T: Real>(xi: &Vector6<T>) -> Matrix6<T> {
    left_jacobian(&-xi)
}

impl<T: Real> core::ops::Mul for Se3<T> {
    type Output = Self;
    /// Composition: `(a * b) p = a (b p)`.
    fn mul(self, b: Self) -> Self {
        Self {
            rotation: self.rotation * b.rotation,
            translation: self.rotation * b.translation + self.translation,
        }
    }
}

impl<T: Real> core::ops::Mul<Vector3<T>> for Se3<T> {
    type Output = Vector3<T>;
    fn mul(self, p: Vector3<T>) -> Vector3<T> {
        self.transform_point(&p)
    }
}

impl<T: Real> core::ops::Mul<&Vector3<T>> for Se3<T> {
    type Output = Vector3<T>;
    fn mul(self, p: &Vector3<T>) -> Vector3<T> {
        self.transform_point(p)
    }
}

/// The RMS of `|m_i - pi(pose P_i)|` over the points, in normalized image units; `None` when a
/// point is behind the camera or the sum overflows. The one measure by which the closed forms
/// rank their candidate poses (EPnP's, POSIT's, IPPE's).
pub(crate) fn reprojection_rms<T: Real>(
    pose: &Se3<T>,
    points: &[nalgebra::Vector3<T>],
    normalized: &[nalgebra::Vector2<T>],
) -> Option<T> {
    reprojection_rms_pairs(pose, points.iter().zip(normalized))
}

/// [`reprojection_rms`] of (3D point, normalized image point) pairs given by an iterator.
pub(crate) fn reprojection_rms_pairs<'a, T: Real, I>(pose: &Se3<T>, pairs: I) -> Option<T>
where
    I: Iterator<Item = (&'a nalgebra::Vector3<T>, &'a nalgebra::Vector2<T>)>,
{
    let (mut s, mut count) = (T::zero(), 0usize);
    for (p, m) in pairs {
        let c = pose.transform_point(p);
        if !(c.z > T::zero()) {
            return None;
        }
        s += (nalgebra::Vector2::new(c.x / c.z, c.y / c.z) - m).norm_squared();
        count += 1;
    }
    let rms = (s / T::from_count(count.max(1))).fsqrt();
    rms.finite().then_some(rms)
}

/// What a candidate's public `rms` field holds when [`reprojection_rms`] has none (a point
/// behind the camera): the type's largest value, so that it ranks last and stays finite.
pub(crate) fn rms_or_last<T: Real>(rms: Option<T>) -> T {
    rms.unwrap_or(T::max_value().unwrap_or(T::one() / T::EPS))
}
