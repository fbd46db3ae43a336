//! Conversions to and from glam (feature `glam`).
//!
//! Ours to glam: `From`. glam to ours: `TryFrom`, because glam's types can hold non-unit
//! quaternions and non-rigid matrices, which our constructors refuse (see
//! [`UnitQuaternion::try_new`] and [`Rotation::try_from_matrix`]).

use crate::{Error, Rotation, Se3, UnitQuaternion};
use nalgebra::{Matrix3, Vector3};

macro_rules! glam_conversions {
    ($t:ty, $quat:ty, $mat3:ty, $vec3:ty, $affine:ty) => {
        impl From<UnitQuaternion<$t>> for $quat {
            fn from(q: UnitQuaternion<$t>) -> Self {
                <$quat>::from_xyzw(q.x(), q.y(), q.z(), q.w())
            }
        }
        impl TryFrom<$quat> for UnitQuaternion<$t> {
            type Error = Error;
            fn try_from(q: $quat) -> Result<Self, Error> {
                UnitQuaternion::try_new(q.w, q.x, q.y, q.z)
            }
        }
        impl From<Rotation<$t>> for $mat3 {
            fn from(r: Rotation<$t>) -> Self {
                let m = r.matrix();
                // glam is column-major like nalgebra.
                <$mat3>::from_cols_slice(m.as_slice())
            }
        }
        impl TryFrom<$mat3> for Rotation<$t> {
            type Error = Error;
            fn try_from(m: $mat3) -> Result<Self, Error> {
                Rotation::try_from_matrix(&Matrix3::from_column_slice(&m.to_cols_array()))
            }
        }
        impl From<Rotation<$t>> for $quat {
            fn from(r: Rotation<$t>) -> Self {
                r.to_quaternion().into()
            }
        }
        impl From<Se3<$t>> for $affine {
            fn from(t: Se3<$t>) -> Self {
                let m: $mat3 = t.rotation.into();
                let v = t.translation;
                <$affine>::from_mat3_translation(m.into(), <$vec3>::new(v.x, v.y, v.z))
            }
        }
        impl TryFrom<$affine> for Se3<$t> {
            type Error = Error;
            fn try_from(a: $affine) -> Result<Self, Error> {
                let m: $mat3 = a.matrix3.into();
                let t = a.translation;
                Ok(Se3::new(Rotation::try_from(m)?, Vector3::new(t.x, t.y, t.z)))
            }
        }
    };
}

glam_conversions!(f32, glam::Quat, glam::Mat3, glam::Vec3, glam::Affine3A);
glam_conversions!(f64, glam::DQuat, glam::DMat3, glam::DVec3, glam::DAffine3);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glam_round_trips_f32_and_f64() {
        let q = UnitQuaternion::normalize(0.3_f64, -0.4, 0.5, 0.6).unwrap();
        let dq: glam::DQuat = q.into();
        let v = glam::DVec3::new(0.2, -1.0, 3.0);
        let ours = Rotation::from(q) * Vector3::new(0.2, -1.0, 3.0);
        let theirs = dq * v;
        assert!((ours.x - theirs.x).abs() < 1e-14 && (ours.z - theirs.z).abs() < 1e-14);
        assert!(UnitQuaternion::try_from(dq).unwrap().angle_to(&q) < 1e-15);

        let t = Se3::new(Rotation::from(q), Vector3::new(1.0, 2.0, 3.0));
        let a: glam::DAffine3 = t.into();
        let p = a.transform_point3(v);
        let ours = t.transform_point(&Vector3::new(0.2, -1.0, 3.0));
        assert!((p.x - ours.x).abs() < 1e-13 && (p.y - ours.y).abs() < 1e-13);
        let back = Se3::try_from(a).unwrap();
        assert!(back.rotation.angle_to(&t.rotation) < 1e-14);

        let qf = UnitQuaternion::normalize(0.3_f32, -0.4, 0.5, 0.6).unwrap();
        let gq: glam::Quat = qf.into();
        let m: glam::Mat3 = Rotation::from(qf).into();
        let pv = glam::Vec3::new(1.0, 0.5, -2.0);
        assert!((gq * pv - m * pv).length() < 1e-6);
        let a: glam::Affine3A = Se3::new(Rotation::from(qf), Vector3::new(1.0, 0.0, 0.0)).into();
        assert!(Se3::try_from(a).is_ok());
        assert!(UnitQuaternion::try_from(glam::Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)).is_err());
    }
}
