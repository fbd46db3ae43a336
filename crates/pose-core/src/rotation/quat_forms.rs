//! The quaternion formulations: paper eqs. (10.8), (10.9) and (11).
//!
//! All three hold `q = (a, x, y, z)`, feasible on `|q| = 1`. (10.8) and (10.9) evaluate the
//! sandwich `r = q p q*` (eq. 10) per point with two quaternion products, (10.8) with the
//! component product (8) and (10.9) with the scalar-vector product (9); (11) builds the
//! matrix (11) once. Off the feasible set the sandwich scales by `|q|^2` while (11), which
//! uses `a^2 + x^2 + y^2 + z^2 = 1` to simplify its diagonal, is not even a scaled rotation.
//! From a rotation they return the quaternion with `a >= 0`.

use super::quaternion::{qmul, UnitQuaternion};
use super::so3::Rotation;
use super::{apply_matrix, check_lengths, Formulation, Parametrization};
use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix3, Vector3};

/// Scalar-vector quaternion product, paper eq. (9):
/// `(a1 a2 - v1 . v2, a1 v2 + a2 v1 + v1 x v2)`.
#[inline(always)]
fn qmul_sv<T: Real>(a1: T, v1: &Vector3<T>, a2: T, v2: &Vector3<T>) -> (T, Vector3<T>) {
    (a1 * a2 - v1.dot(v2), v2 * a1 + v1 * a2 + v1.cross(v2))
}

macro_rules! quat_type {
    ($(#[$doc:meta])* $name:ident, $form:expr) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name<T> {
            /// `(a, x, y, z)`, scalar first.
            pub q: [T; 4],
        }

        impl<T: Real> $name<T> {
            /// Wraps a unit quaternion.
            ///
            #[doc = concat!("```\nuse pose_core::rotation::{", stringify!($name), ", Parametrization};\n",
                "use pose_core::UnitQuaternion;\n",
                "let f = ", stringify!($name), "::new(UnitQuaternion::try_new(0.5_f64, 0.5, 0.5, 0.5).unwrap());\n",
                "assert_eq!(f.params(), [0.5; 4]);\n```")]
            pub fn new(q: UnitQuaternion<T>) -> Self {
                Self { q: q.wxyz() }
            }
        }

        impl<T: Real> Parametrization<T> for $name<T> {
            type Params = [T; 4];
            const FORMULATION: Formulation = $form;
            fn from_params(p: [T; 4]) -> Self {
                Self { q: p }
            }
            fn params(&self) -> [T; 4] {
                self.q
            }
            fn constraint(&self) -> T {
                let [a, x, y, z] = self.q;
                a * a + x * x + y * y + z * z - T::one()
            }
            fn normalized(&self) -> Result<Self> {
                if !all_finite(&self.q) {
                    return Err(Error::NonFinite { what: "rotation parameters" });
                }
                let [a, x, y, z] = self.q;
                Ok(Self::new(UnitQuaternion::normalize(a, x, y, z)?))
            }
            fn matrix(&self) -> Matrix3<T> {
                Self::own_matrix(self)
            }
            fn rotate(&self, p: &Vector3<T>) -> Vector3<T> {
                Self::rotate_one(self, p)
            }
            fn rotate_cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
                Self::cloud(self, src, dst)
            }
            fn from_rotation(r: &Rotation<T>) -> Self {
                Self::new(r.to_quaternion())
            }
        }
    };
}

quat_type!(
    /// Paper eq. (10) by the component product (8) ("formulation 10.8"):
    /// `r = (q . p) . q*`, two general products per point.
    ///
    /// ```
    /// use pose_core::rotation::{QuatComponents, Parametrization};
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let h = core::f64::consts::FRAC_1_SQRT_2;
    /// let f = QuatComponents::new(UnitQuaternion::try_new(h, 0.0, 0.0, h).unwrap());
    /// assert!((f.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
    /// ```
    QuatComponents,
    Formulation::QuatComponents
);

quat_type!(
    /// Paper eq. (10) by the scalar-vector product (9) ("formulation 10.9").
    ///
    /// ```
    /// use pose_core::rotation::{QuatScalarVector, Parametrization};
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let h = core::f64::consts::FRAC_1_SQRT_2;
    /// let f = QuatScalarVector::new(UnitQuaternion::try_new(h, 0.0, 0.0, h).unwrap());
    /// assert!((f.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
    /// ```
    QuatScalarVector,
    Formulation::QuatScalarVector
);

quat_type!(
    /// Paper eq. (11): the quaternion written as a matrix, built once per rotation.
    ///
    /// ```
    /// use pose_core::rotation::{QuatMatrix, Parametrization};
    /// use pose_core::UnitQuaternion;
    /// use nalgebra::Vector3;
    /// let h = core::f64::consts::FRAC_1_SQRT_2;
    /// let f = QuatMatrix::new(UnitQuaternion::try_new(h, 0.0, 0.0, h).unwrap());
    /// assert!((f.rotate(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
    /// ```
    QuatMatrix,
    Formulation::QuatMatrix
);

/// The matrix of the sandwich `p -> q p q*` for any (not necessarily unit) `q`: the
/// columns are the images of the basis vectors.
fn sandwich_matrix<T: Real, P: Parametrization<T>>(f: &P) -> Matrix3<T> {
    Matrix3::from_columns(&[f.rotate(&Vector3::x()), f.rotate(&Vector3::y()), f.rotate(&Vector3::z())])
}

impl<T: Real> QuatComponents<T> {
    fn own_matrix(&self) -> Matrix3<T> {
        sandwich_matrix(self)
    }
    #[inline(always)]
    fn rotate_one(&self, p: &Vector3<T>) -> Vector3<T> {
        let [a, x, y, z] = self.q;
        let qp = qmul(self.q, [T::zero(), p.x, p.y, p.z]);
        let r = qmul(qp, [a, -x, -y, -z]);
        Vector3::new(r[1], r[2], r[3])
    }
    fn cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
        check_lengths(src, dst)?;
        for (d, p) in dst.iter_mut().zip(src) {
            *d = self.rotate_one(p);
        }
        Ok(())
    }
}

impl<T: Real> QuatScalarVector<T> {
    fn own_matrix(&self) -> Matrix3<T> {
        sandwich_matrix(self)
    }
    #[inline(always)]
    fn rotate_one(&self, p: &Vector3<T>) -> Vector3<T> {
        let a = self.q[0];
        let v = Vector3::new(self.q[1], self.q[2], self.q[3]);
        let (a1, v1) = qmul_sv(a, &v, T::zero(), p);
        let (_, r) = qmul_sv(a1, &v1, a, &-v);
        r
    }
    fn cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
        check_lengths(src, dst)?;
        for (d, p) in dst.iter_mut().zip(src) {
            *d = self.rotate_one(p);
        }
        Ok(())
    }
}

impl<T: Real> QuatMatrix<T> {
    fn own_matrix(&self) -> Matrix3<T> {
        // Eq. (11) evaluated on the raw parameters (UnitQuaternion::to_matrix is the same
        // expression).
        let [a, x, y, z] = self.q;
        UnitQuaternion::new_unchecked(a, x, y, z).to_matrix()
    }
    fn rotate_one(&self, p: &Vector3<T>) -> Vector3<T> {
        self.own_matrix() * p
    }
    fn cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
        apply_matrix(&self.own_matrix(), src, dst)
    }
}
