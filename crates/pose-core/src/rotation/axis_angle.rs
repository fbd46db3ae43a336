//! The axis-angle family: paper eqs. (3), (3'), (12), (12') and (13).
//!
//! Canonical parameters from a rotation: `theta` in `[0, pi]` and the unit axis of
//! [`Rotation::to_axis_angle`]. Singular points (paper, section 2): at `theta = 0` the axis
//! is undefined and `z = (0, 0, 1)` is returned (spherical: `eta = phi = 0`); on the z axis
//! (`eta = 0` or `pi`) the spherical `phi` is undefined and 0 is returned. At `theta = pi`
//! the axis and its opposite are the same rotation; the one returned is the one the
//! quaternion conversion gives.

use super::so3::{hat, one_minus_cos_over_x2, sinc, Rotation};
use super::{apply_matrix, axis_to_spherical, check_lengths, spherical_axis, Formulation, Parametrization};
use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix3, Vector3};

/// Paper eq. (3) from angle and (unit) axis.
#[inline]
fn matrix3<T: Real>(theta: T, w: &Vector3<T>) -> Matrix3<T> {
    let (s, c) = theta.sin_cos();
    let k = T::one() - c;
    let (x, y, z) = (w.x, w.y, w.z);
    Matrix3::new(
        c + k * x * x,
        x * y * k - z * s,
        x * z * k + y * s,
        x * y * k + z * s,
        c + k * y * y,
        y * z * k - x * s,
        x * z * k - y * s,
        y * z * k + x * s,
        c + k * z * z,
    )
}

/// Rodrigues, paper eq. (12): `cos(theta) p + sin(theta) w x p + (1 - cos(theta)) (w . p) w`,
/// with the sine and cosine given.
#[inline(always)]
fn rodrigues<T: Real>(s: T, c: T, w: &Vector3<T>, p: &Vector3<T>) -> Vector3<T> {
    p * c + w.cross(p) * s + w * (w.dot(p) * (T::one() - c))
}

fn normalize_axis<T: Real>(w: &Vector3<T>) -> Result<Vector3<T>> {
    if !all_finite(w.as_slice()) {
        return Err(Error::NonFinite { what: "rotation axis" });
    }
    let m = w.amax();
    if m == T::zero() {
        return Err(Error::Zero { what: "rotation axis" });
    }
    Ok((w / m).normalize())
}

fn check_finite<T: Real>(p: &[T]) -> Result<()> {
    if all_finite(p) {
        Ok(())
    } else {
        Err(Error::NonFinite { what: "rotation parameters" })
    }
}

macro_rules! angle_axis_type {
    ($(#[$doc:meta])* $name:ident, $form:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name<T> {
            /// Angle in radians.
            pub theta: T,
            /// Axis, unit on the feasible set.
            pub axis: Vector3<T>,
        }

        impl<T: Real> $name<T> {
            /// Builds from angle and axis; the axis must be unit to within
            /// [`Real::unit_tolerance`] (and is renormalised).
            ///
            #[doc = concat!("```\nuse pose_core::rotation::", stringify!($name), ";\nuse nalgebra::Vector3;\n",
                "let f = ", stringify!($name), "::try_new(0.5_f64, Vector3::z()).unwrap();\n",
                "assert_eq!((f.theta, f.axis), (0.5, Vector3::z()));\n",
                "assert!(", stringify!($name), "::try_new(0.5_f64, Vector3::new(0.0, 0.0, 2.0)).is_err()); // not unit\n```")]
            pub fn try_new(theta: T, axis: Vector3<T>) -> Result<Self> {
                check_finite(&[theta, axis.x, axis.y, axis.z])?;
                let n = axis.norm();
                if (n - T::one()).abs() > T::unit_tolerance() {
                    return Err(Error::NotUnit { what: "rotation axis", norm: n.to_f64() });
                }
                Ok(Self { theta, axis: axis / n })
            }
        }

        impl<T: Real> Parametrization<T> for $name<T> {
            type Params = [T; 4];
            const FORMULATION: Formulation = $form;
            fn from_params(p: [T; 4]) -> Self {
                Self { theta: p[0], axis: Vector3::new(p[1], p[2], p[3]) }
            }
            fn params(&self) -> [T; 4] {
                [self.theta, self.axis.x, self.axis.y, self.axis.z]
            }
            fn constraint(&self) -> T {
                self.axis.norm_squared() - T::one()
            }
            fn normalized(&self) -> Result<Self> {
                check_finite(&[self.theta])?;
                Ok(Self { theta: self.theta, axis: normalize_axis(&self.axis)? })
            }
            fn matrix(&self) -> Matrix3<T> {
                matrix3(self.theta, &self.axis)
            }
            fn rotate(&self, p: &Vector3<T>) -> Vector3<T> {
                Self::rotate_one(self, p)
            }
            fn rotate_cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
                Self::cloud(self, src, dst)
            }
            fn from_rotation(r: &Rotation<T>) -> Self {
                let (axis, theta) = r.to_axis_angle();
                Self { theta, axis }
            }
        }
    };
}

angle_axis_type!(
    /// Paper eq. (3): angle `theta` and unit axis `(x, y, z)`, turning points by the matrix
    /// (3). Feasible set `|(x, y, z)| = 1`.
    ///
    /// ```
    /// use pose_core::rotation::{AxisAngle, Parametrization};
    /// use nalgebra::Vector3;
    /// let f = AxisAngle::try_new(core::f64::consts::FRAC_PI_2, Vector3::z()).unwrap();
    /// assert!((f.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
    /// ```
    AxisAngle,
    Formulation::AxisAngle
);

angle_axis_type!(
    /// Paper eq. (12): the Rodrigues formula
    /// `r = cos(theta) p + sin(theta) w x p + (1 - cos(theta)) (w . p) w`, evaluated per point
    /// (the sine and cosine once per rotation). Feasible set `|w| = 1`.
    ///
    /// ```
    /// use pose_core::rotation::{Rodrigues, Parametrization};
    /// use nalgebra::Vector3;
    /// let f = Rodrigues::try_new(core::f64::consts::FRAC_PI_2, Vector3::z()).unwrap();
    /// assert!((f.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
    /// ```
    Rodrigues,
    Formulation::Rodrigues
);

impl<T: Real> AxisAngle<T> {
    fn rotate_one(&self, p: &Vector3<T>) -> Vector3<T> {
        self.matrix() * p
    }
    fn cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
        apply_matrix(&self.matrix(), src, dst)
    }
}

impl<T: Real> Rodrigues<T> {
    fn rotate_one(&self, p: &Vector3<T>) -> Vector3<T> {
        let (s, c) = self.theta.sin_cos();
        rodrigues(s, c, &self.axis, p)
    }
    fn cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
        check_lengths(src, dst)?;
        let (s, c) = self.theta.sin_cos();
        for (d, p) in dst.iter_mut().zip(src) {
            *d = rodrigues(s, c, &self.axis, p);
        }
        Ok(())
    }
}

macro_rules! spherical_type {
    ($(#[$doc:meta])* $name:ident, $form:expr, $rotate:ident, $cloud:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name<T> {
            /// Angle in radians.
            pub theta: T,
            /// Polar angle of the axis from z, radians.
            pub eta: T,
            /// Azimuth of the axis from x, radians.
            pub phi: T,
        }

        impl<T: Real> $name<T> {
            /// Builds from `(theta, eta, phi)` (every triple is feasible).
            ///
            #[doc = concat!("```\nuse pose_core::rotation::{", stringify!($name), ", Parametrization};\n",
                "let f = ", stringify!($name), "::new(0.5_f64, 0.0, 0.0); // about z\n",
                "assert!((f.to_rotation().unwrap().angle() - 0.5).abs() < 1e-15);\n```")]
            pub fn new(theta: T, eta: T, phi: T) -> Self {
                Self { theta, eta, phi }
            }
            /// The unit axis, paper eq. (4).
            ///
            #[doc = concat!("```\nuse pose_core::rotation::", stringify!($name), ";\n",
                "let f = ", stringify!($name), "::new(0.5_f64, std::f64::consts::FRAC_PI_2, 0.0); // eta = 90 deg, phi = 0: x\n",
                "assert!((f.axis() - nalgebra::Vector3::x()).norm() < 1e-15);\n```")]
            pub fn axis(&self) -> Vector3<T> {
                spherical_axis(self.eta, self.phi)
            }
        }

        impl<T: Real> Parametrization<T> for $name<T> {
            type Params = [T; 3];
            const FORMULATION: Formulation = $form;
            fn from_params(p: [T; 3]) -> Self {
                Self { theta: p[0], eta: p[1], phi: p[2] }
            }
            fn params(&self) -> [T; 3] {
                [self.theta, self.eta, self.phi]
            }
            fn constraint(&self) -> T {
                T::zero()
            }
            fn normalized(&self) -> Result<Self> {
                check_finite(&self.params())?;
                Ok(*self)
            }
            fn matrix(&self) -> Matrix3<T> {
                matrix3(self.theta, &self.axis())
            }
            fn rotate(&self, p: &Vector3<T>) -> Vector3<T> {
                $rotate(self, p)
            }
            fn rotate_cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
                $cloud(self, src, dst)
            }
            fn from_rotation(r: &Rotation<T>) -> Self {
                let (axis, theta) = r.to_axis_angle();
                let (eta, phi) = axis_to_spherical(&axis);
                Self { theta, eta, phi }
            }
        }
    };
}

fn sph_matrix_rotate<T: Real, P: Parametrization<T>>(f: &P, p: &Vector3<T>) -> Vector3<T> {
    f.matrix() * p
}
fn sph_matrix_cloud<T: Real, P: Parametrization<T>>(
    f: &P,
    src: &[Vector3<T>],
    dst: &mut [Vector3<T>],
) -> Result<()> {
    apply_matrix(&f.matrix(), src, dst)
}
fn sph_rodrigues_rotate<T: Real>(f: &RodriguesSpherical<T>, p: &Vector3<T>) -> Vector3<T> {
    let (s, c) = f.theta.sin_cos();
    rodrigues(s, c, &f.axis(), p)
}
fn sph_rodrigues_cloud<T: Real>(
    f: &RodriguesSpherical<T>,
    src: &[Vector3<T>],
    dst: &mut [Vector3<T>],
) -> Result<()> {
    check_lengths(src, dst)?;
    let (s, c) = f.theta.sin_cos();
    let w = f.axis();
    for (d, p) in dst.iter_mut().zip(src) {
        *d = rodrigues(s, c, &w, p);
    }
    Ok(())
}

spherical_type!(
    /// Paper eq. (3'): the matrix (3) with the axis in spherical coordinates (4),
    /// `(theta, eta, phi)`, free of constraints. Singular on the z axis (`phi` undefined) and
    /// at `theta = 0`.
    ///
    /// ```
    /// use pose_core::rotation::{AxisAngleSpherical, Parametrization};
    /// use nalgebra::Vector3;
    /// let f = AxisAngleSpherical::new(core::f64::consts::FRAC_PI_2, 0.0, 0.0); // about z
    /// assert!((f.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
    /// ```
    AxisAngleSpherical,
    Formulation::AxisAngleSpherical,
    sph_matrix_rotate,
    sph_matrix_cloud
);

spherical_type!(
    /// Paper eq. (12'): the Rodrigues formula (12) with the axis in spherical coordinates
    /// (4). Singular on the z axis and at `theta = 0`.
    ///
    /// ```
    /// use pose_core::rotation::{RodriguesSpherical, Parametrization};
    /// use nalgebra::Vector3;
    /// let f = RodriguesSpherical::new(core::f64::consts::FRAC_PI_2, 0.0, 0.0);
    /// assert!((f.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
    /// ```
    RodriguesSpherical,
    Formulation::RodriguesSpherical,
    sph_rodrigues_rotate,
    sph_rodrigues_cloud
);

/// Paper eq. (13): the rotation vector `u = theta w`, free of constraints, turning points by
/// `cos|u| p + sin|u| (u/|u| x p) + (1 - cos|u|) (u/|u| . p) u/|u|`. At `u = 0` (where the
/// paper's expression divides by zero) the same formula is evaluated in the form
/// `cos|u| p + sinc|u| u x p + (1 - cos|u|)/|u|^2 (u . p) u`, exact at 0.
///
/// ```
/// use pose_core::rotation::{RotationVector, Parametrization};
/// use nalgebra::Vector3;
/// let f = RotationVector::new(Vector3::new(0.0, 0.0, core::f64::consts::FRAC_PI_2));
/// assert!((f.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
/// assert_eq!(RotationVector::new(Vector3::<f64>::zeros()).rotate(&Vector3::x()), Vector3::x());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotationVector<T> {
    /// `theta w`.
    pub u: Vector3<T>,
}

impl<T: Real> RotationVector<T> {
    /// Wraps a rotation vector.
    ///
    /// ```
    /// use pose_core::rotation::{Parametrization, RotationVector};
    /// let f = RotationVector::new(nalgebra::Vector3::new(0.0_f64, 0.3, 0.4));
    /// assert!((f.to_rotation().unwrap().angle() - 0.5).abs() < 1e-15);
    /// ```
    pub fn new(u: Vector3<T>) -> Self {
        Self { u }
    }
    /// `(cos|u|, sinc|u|, (1 - cos|u|)/|u|^2)`, the per-rotation coefficients.
    #[inline]
    fn coefficients(&self) -> (T, T, T) {
        let th = self.u.norm();
        (th.cos(), sinc(th), one_minus_cos_over_x2(th))
    }
}

impl<T: Real> Parametrization<T> for RotationVector<T> {
    type Params = [T; 3];
    const FORMULATION: Formulation = Formulation::RotationVector;
    fn from_params(p: [T; 3]) -> Self {
        Self { u: Vector3::new(p[0], p[1], p[2]) }
    }
    fn params(&self) -> [T; 3] {
        [self.u.x, self.u.y, self.u.z]
    }
    fn constraint(&self) -> T {
        T::zero()
    }
    fn normalized(&self) -> Result<Self> {
        check_finite(self.u.as_slice())?;
        Ok(*self)
    }
    fn matrix(&self) -> Matrix3<T> {
        let (c, a, b) = self.coefficients();
        let k = hat(&self.u);
        Matrix3::identity() * c + k * a + self.u * self.u.transpose() * b
    }
    fn rotate(&self, p: &Vector3<T>) -> Vector3<T> {
        let (c, a, b) = self.coefficients();
        p * c + self.u.cross(p) * a + self.u * (self.u.dot(p) * b)
    }
    fn rotate_cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
        check_lengths(src, dst)?;
        let (c, a, b) = self.coefficients();
        let u = self.u;
        for (d, p) in dst.iter_mut().zip(src) {
            *d = p * c + u.cross(p) * a + u * (u.dot(p) * b);
        }
        Ok(())
    }
    fn from_rotation(r: &Rotation<T>) -> Self {
        Self { u: r.log() }
    }
}
