//! Jacobians on SO(3) and SE(3), in the left and the right convention, for users who build
//! their own estimators (the manif / Sophus toolkit; Sola, Deray & Atchuthan, "A micro Lie
//! theory for state estimation in robotics", 2018, whose right-convention formulas these are,
//! with their left counterparts).
//!
//! A perturbation `d` of a group element `X` is [`Side::Left`]: `exp(d) X` (the update of the
//! patent's solver, `T <- exp(d) T`: [`crate::refine::model::Se3Compositional`] calls
//! [`se3_perturb`]), or [`Side::Right`]: `X exp(d)`. The Jacobian `J` of a map `f` says, to
//! first order in `d`:
//! - group to group: `f(perturb(X, d)) = perturb(f(X), J d)` (both sides in the same convention);
//! - vector to group (exp): `exp(w + d) = perturb(exp(w), J d)`;
//! - group to vector (log, action): `f(perturb(X, d)) = f(X) + J d`.
//!
//! | map | left | right |
//! |---|---|---|
//! | `exp(w)` | `Jl(w)` | `Jr(w) = Jl(-w)` |
//! | `log(X)` | `Jl(log X)^-1` | `Jr(log X)^-1` |
//! | `R p` wrt `R` | `-[R p]x` | `-R [p]x` |
//! | `T p` wrt `T` | `[I, -[T p]x]` | `R [I, -[p]x]` |
//! | `X p` wrt `p` | `R` | `R` |
//! | `X Y` wrt `X`, `Y` | `I`, `Ad_X` | `Ad_Y^-1`, `I` |
//! | `X^-1` | `-Ad_X^-1` | `-Ad_X` |
//!
//! `Ad_R = R` on SO(3); on SE(3) with `[v; w]` ordering [`Se3::adjoint`]. se(3) vectors are
//! `[v; w]`, translation first (the crate convention). Every function that takes a vector (or an
//! `Se3`, whose fields are public) returns `NonFinite` for NaN or infinite input instead of a NaN
//! Jacobian.

use crate::rotation::so3::{self, hat, Rotation};
use crate::se3;
use crate::{real::all_finite, Error, Real, Result, Se3};
use nalgebra::{Matrix3, Matrix3x6, Matrix6, Vector3, Vector6};

fn finite<T: Real>(x: &[T], what: &'static str) -> Result<()> {
    if all_finite(x) {
        Ok(())
    } else {
        Err(Error::NonFinite { what })
    }
}

/// A Jacobian whose entries overflowed (finite inputs near the type's maximum: `[v]x [w]x` in
/// SE(3), `R p + t`) is an error, not a matrix of infinities and NaNs (fuzzing found one).
fn checked<T: Real, M: AsRef<[T]>>(m: M) -> Result<M> {
    finite(m.as_ref(), "Jacobian (an entry exceeds the type's range)")?;
    Ok(m)
}

/// Which side a perturbation composes on (module docs).
///
/// ```
/// use pose_core::lie::{so3_perturb, Side};
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// let r = Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, 1.0)).unwrap();
/// let d = Vector3::new(0.1, 0.0, 0.0);
/// let left = so3_perturb(&r, &d, Side::Left).unwrap();   // exp(d) R
/// let right = so3_perturb(&r, &d, Side::Right).unwrap(); // R exp(d)
/// assert!(left.angle_to(&right) > 0.05);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// `exp(d) X`: perturbation in the outer (world, for `camera_from_world`: camera) frame.
    Left,
    /// `X exp(d)`: perturbation in the inner (body) frame.
    Right,
}

/// `exp(d) R` or `R exp(d)`; `NonFinite` for a non-finite `d`.
///
/// ```
/// use pose_core::lie::{so3_perturb, Side};
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// let r = Rotation::<f64>::identity();
/// let d = Vector3::new(0.0, 0.2, 0.0);
/// assert!((so3_perturb(&r, &d, Side::Left).unwrap().log() - d).norm() < 1e-15);
/// ```
pub fn so3_perturb<T: Real>(r: &Rotation<T>, d: &Vector3<T>, side: Side) -> Result<Rotation<T>> {
    let e = Rotation::from_rotation_vector(d)?;
    Ok(match side {
        Side::Left => e * *r,
        Side::Right => *r * e,
    })
}

/// `exp(d) T` (the solver's update) or `T exp(d)`, `d = [v; w]`; `NonFinite` for a non-finite
/// `d` (the solver keeps its pose then).
///
/// ```
/// use pose_core::lie::{se3_perturb, Side};
/// use pose_core::Se3;
/// use nalgebra::{Vector3, Vector6};
/// let t = se3_perturb(&Se3::<f64>::identity(), &Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0), Side::Right).unwrap();
/// assert_eq!(t.translation, Vector3::new(1.0, 0.0, 0.0));
/// ```
pub fn se3_perturb<T: Real>(t: &Se3<T>, d: &Vector6<T>, side: Side) -> Result<Se3<T>> {
    let e = Se3::exp(d)?;
    Ok(match side {
        Side::Left => e * *t,
        Side::Right => *t * e,
    })
}

/// The tangent vector taking `from` to `to` on `side`: `log(to from^-1)` (left) or
/// `log(from^-1 to)` (right), the inverse of [`so3_perturb`].
///
/// ```
/// use pose_core::lie::{so3_difference, so3_perturb, Side};
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// let r = Rotation::from_rotation_vector(&Vector3::new(0.3, 0.1, 0.0)).unwrap();
/// let d = Vector3::new(0.0, 0.2, -0.1);
/// assert!((so3_difference(&r, &so3_perturb(&r, &d, Side::Right).unwrap(), Side::Right) - d).norm() < 1e-15);
/// ```
pub fn so3_difference<T: Real>(from: &Rotation<T>, to: &Rotation<T>, side: Side) -> Vector3<T> {
    match side {
        Side::Left => (*to * from.inverse()).log(),
        Side::Right => (from.inverse() * *to).log(),
    }
}

/// The se(3) vector taking `from` to `to` on `side`, the inverse of [`se3_perturb`]. An error
/// only for non-finite translations.
///
/// ```
/// use pose_core::lie::{se3_difference, se3_perturb, Side};
/// use pose_core::Se3;
/// use nalgebra::Vector6;
/// let t = Se3::exp(&Vector6::new(1.0, 2.0, 3.0, 0.3, 0.1, 0.0)).unwrap();
/// let d = Vector6::new(0.1, 0.0, -0.2, 0.0, 0.2, -0.1);
/// assert!((se3_difference(&t, &se3_perturb(&t, &d, Side::Left).unwrap(), Side::Left).unwrap() - d).norm() < 1e-14);
/// ```
pub fn se3_difference<T: Real>(from: &Se3<T>, to: &Se3<T>, side: Side) -> Result<Vector6<T>> {
    match side {
        Side::Left => (*to * from.inverse()).log(),
        Side::Right => (from.inverse() * *to).log(),
    }
}

/// Jacobian of `exp` on SO(3): `Jl(w)` or `Jr(w)` (module table); `NonFinite` for a
/// non-finite `w`.
///
/// ```
/// use pose_core::lie::{so3_exp_jacobian, Side};
/// use nalgebra::{Matrix3, Vector3};
/// assert_eq!(so3_exp_jacobian(&Vector3::<f64>::zeros(), Side::Right).unwrap(), Matrix3::identity());
/// ```
pub fn so3_exp_jacobian<T: Real>(w: &Vector3<T>, side: Side) -> Result<Matrix3<T>> {
    finite(w.as_slice(), "rotation vector")?;
    Ok(match side {
        Side::Left => so3::left_jacobian(w),
        Side::Right => so3::right_jacobian(w),
    })
}

/// Jacobian of `log` on SO(3) at `r`: `Jl(log r)^-1` or `Jr(log r)^-1`. Defined for every
/// rotation (`|log r| <= pi`); at exactly 180 degrees `log` itself jumps, and this is the
/// Jacobian of the branch `log` returns.
///
/// ```
/// use pose_core::lie::{so3_log_jacobian, so3_exp_jacobian, Side};
/// use pose_core::Rotation;
/// use nalgebra::{Matrix3, Vector3};
/// let w = Vector3::new(0.4, -1.0, 0.3);
/// let r = Rotation::from_rotation_vector(&w).unwrap();
/// let p = so3_log_jacobian(&r, Side::Left).unwrap() * so3_exp_jacobian(&w, Side::Left).unwrap();
/// assert!((p - Matrix3::identity()).norm() < 1e-14);
/// ```
pub fn so3_log_jacobian<T: Real>(r: &Rotation<T>, side: Side) -> Result<Matrix3<T>> {
    let w = r.log();
    match side {
        Side::Left => so3::left_jacobian_inverse(&w),
        Side::Right => so3::right_jacobian_inverse(&w),
    }
}

/// Jacobians of the action `R p`: `(d/dR, d/dp)` = `(-[R p]x, R)` (left) or `(-R [p]x, R)`
/// (right); `NonFinite` for a non-finite point.
///
/// ```
/// use pose_core::lie::{so3_act_jacobians, Side};
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// let r = Rotation::<f64>::identity();
/// let (jr, jp) = so3_act_jacobians(&r, &Vector3::x(), Side::Left).unwrap();
/// // Turning x about z moves it along y.
/// assert_eq!(jr * Vector3::z(), Vector3::y());
/// assert_eq!(jp, *r.matrix());
/// ```
pub fn so3_act_jacobians<T: Real>(
    r: &Rotation<T>,
    p: &Vector3<T>,
    side: Side,
) -> Result<(Matrix3<T>, Matrix3<T>)> {
    finite(p.as_slice(), "point")?;
    let m = *r.matrix();
    let jr = match side {
        Side::Left => -hat(&(m * p)),
        Side::Right => -(m * hat(p)),
    };
    Ok((checked(jr)?, m))
}

/// Jacobians of the composition `a b` with respect to `a` and to `b`: `(I, R_a)` (left) or
/// `(R_b^T, I)` (right).
///
/// ```
/// use pose_core::lie::{so3_compose_jacobians, Side};
/// use pose_core::Rotation;
/// use nalgebra::{Matrix3, Vector3};
/// let a = Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, 1.0)).unwrap();
/// let b = Rotation::from_rotation_vector(&Vector3::new(0.5, 0.0, 0.0)).unwrap();
/// let (ja, jb) = so3_compose_jacobians(&a, &b, Side::Left);
/// assert_eq!((ja, jb), (Matrix3::identity(), *a.matrix()));
/// ```
pub fn so3_compose_jacobians<T: Real>(
    a: &Rotation<T>,
    b: &Rotation<T>,
    side: Side,
) -> (Matrix3<T>, Matrix3<T>) {
    match side {
        Side::Left => (Matrix3::identity(), *a.matrix()),
        Side::Right => (b.matrix().transpose(), Matrix3::identity()),
    }
}

/// Jacobian of the inverse `r^-1`: `-R^T` (left) or `-R` (right).
///
/// ```
/// use pose_core::lie::{so3_inverse_jacobian, Side};
/// use pose_core::Rotation;
/// use nalgebra::Matrix3;
/// assert_eq!(so3_inverse_jacobian(&Rotation::<f64>::identity(), Side::Right), -Matrix3::identity());
/// ```
pub fn so3_inverse_jacobian<T: Real>(r: &Rotation<T>, side: Side) -> Matrix3<T> {
    match side {
        Side::Left => -r.matrix().transpose(),
        Side::Right => -*r.matrix(),
    }
}

/// Jacobian of `exp` on SE(3) at `xi = [v; w]`: [`se3::left_jacobian`] or
/// [`se3::right_jacobian`]; `NonFinite` for a non-finite `xi`.
///
/// ```
/// use pose_core::lie::{se3_exp_jacobian, Side};
/// use nalgebra::{Matrix6, Vector6};
/// assert_eq!(se3_exp_jacobian(&Vector6::<f64>::zeros(), Side::Left).unwrap(), Matrix6::identity());
/// ```
pub fn se3_exp_jacobian<T: Real>(xi: &Vector6<T>, side: Side) -> Result<Matrix6<T>> {
    finite(xi.as_slice(), "se(3) vector")?;
    checked(match side {
        Side::Left => se3::left_jacobian(xi),
        Side::Right => se3::right_jacobian(xi),
    })
}

/// Inverse of the SE(3) left Jacobian, `[[A^-1, -A^-1 Q A^-1], [0, A^-1]]` for
/// `Jl = [[A, Q], [0, A]]`, `A = Jl_so3(w)`. Defined for `|w| < 2 pi`.
///
/// ```
/// use pose_core::lie::se3_left_jacobian_inverse;
/// use pose_core::se3::left_jacobian;
/// use nalgebra::{Matrix6, Vector6};
/// let xi = Vector6::new(1.0, -2.0, 0.5, 0.3, 0.9, -0.4);
/// assert!((left_jacobian(&xi) * se3_left_jacobian_inverse(&xi).unwrap() - Matrix6::identity()).norm() < 1e-13);
/// ```
pub fn se3_left_jacobian_inverse<T: Real>(xi: &Vector6<T>) -> Result<Matrix6<T>> {
    finite(xi.as_slice(), "se(3) vector")?;
    let w = Vector3::new(xi[3], xi[4], xi[5]);
    let ai = so3::left_jacobian_inverse(&w)?;
    let q: Matrix3<T> = se3::left_jacobian(xi).fixed_view::<3, 3>(0, 3).into_owned();
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&ai);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-(ai * q * ai)));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&ai);
    checked(m)
}

/// Jacobian of `log` on SE(3) at `t`: `Jl(log T)^-1` or `Jr(log T)^-1`. An error for a
/// non-finite translation.
///
/// ```
/// use pose_core::lie::{se3_log_jacobian, se3_exp_jacobian, Side};
/// use pose_core::Se3;
/// use nalgebra::{Matrix6, Vector6};
/// let xi = Vector6::new(1.0, -2.0, 0.5, 0.3, 0.9, -0.4);
/// let t = Se3::exp(&xi).unwrap();
/// let p = se3_log_jacobian(&t, Side::Right).unwrap() * se3_exp_jacobian(&xi, Side::Right).unwrap();
/// assert!((p - Matrix6::identity()).norm() < 1e-13);
/// ```
pub fn se3_log_jacobian<T: Real>(t: &Se3<T>, side: Side) -> Result<Matrix6<T>> {
    let xi = t.log()?;
    match side {
        Side::Left => se3_left_jacobian_inverse(&xi),
        Side::Right => se3_left_jacobian_inverse(&-xi),
    }
}

/// Jacobians of the action `T p = R p + t`: `(d/dT, d/dp)` = `([I, -[T p]x], R)` (left, the
/// solver's point Jacobian) or `([R, -R [p]x], R)` (right); `NonFinite` for a non-finite point
/// or translation.
///
/// ```
/// use pose_core::lie::{se3_act_jacobians, Side};
/// use pose_core::Se3;
/// use nalgebra::{Vector3, Vector6};
/// let (jt, _) = se3_act_jacobians(&Se3::<f64>::identity(), &Vector3::x(), Side::Left).unwrap();
/// // A unit translation update along y moves the point by it.
/// assert_eq!(jt * Vector6::new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0), Vector3::y());
/// ```
pub fn se3_act_jacobians<T: Real>(
    t: &Se3<T>,
    p: &Vector3<T>,
    side: Side,
) -> Result<(Matrix3x6<T>, Matrix3<T>)> {
    finite(p.as_slice(), "point")?;
    finite(t.translation.as_slice(), "translation")?;
    let r = *t.rotation.matrix();
    let mut j = Matrix3x6::zeros();
    match side {
        Side::Left => {
            j.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
            j.fixed_view_mut::<3, 3>(0, 3).copy_from(&-hat(&t.transform_point(p)));
        }
        Side::Right => {
            j.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
            j.fixed_view_mut::<3, 3>(0, 3).copy_from(&-(r * hat(p)));
        }
    }
    Ok((checked(j)?, r))
}

/// Jacobians of the composition `a b` with respect to `a` and to `b`: `(I, Ad_a)` (left) or
/// `(Ad_b^-1, I)` (right); `NonFinite` for a non-finite translation.
///
/// ```
/// use pose_core::lie::{se3_compose_jacobians, Side};
/// use pose_core::Se3;
/// use nalgebra::{Matrix6, Vector6};
/// let a = Se3::exp(&Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.5)).unwrap();
/// let b = Se3::exp(&Vector6::new(0.0, 2.0, 0.0, 0.3, 0.0, 0.0)).unwrap();
/// let (ja, jb) = se3_compose_jacobians(&a, &b, Side::Right).unwrap();
/// assert_eq!((ja, jb), (b.inverse().adjoint(), Matrix6::identity()));
/// ```
pub fn se3_compose_jacobians<T: Real>(
    a: &Se3<T>,
    b: &Se3<T>,
    side: Side,
) -> Result<(Matrix6<T>, Matrix6<T>)> {
    finite(a.translation.as_slice(), "translation")?;
    finite(b.translation.as_slice(), "translation")?;
    Ok(match side {
        Side::Left => (Matrix6::identity(), checked(a.adjoint())?),
        Side::Right => (checked(b.inverse().adjoint())?, Matrix6::identity()),
    })
}

/// Jacobian of the inverse `t^-1`: `-Ad_t^-1` (left) or `-Ad_t` (right); `NonFinite` for a
/// non-finite translation.
///
/// ```
/// use pose_core::lie::{se3_inverse_jacobian, Side};
/// use pose_core::Se3;
/// use nalgebra::Vector6;
/// let t = Se3::exp(&Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.5)).unwrap();
/// assert_eq!(se3_inverse_jacobian(&t, Side::Right).unwrap(), -t.adjoint());
/// ```
pub fn se3_inverse_jacobian<T: Real>(t: &Se3<T>, side: Side) -> Result<Matrix6<T>> {
    finite(t.translation.as_slice(), "translation")?;
    checked(match side {
        Side::Left => -t.inverse().adjoint(),
        Side::Right => -t.adjoint(),
    })
}
