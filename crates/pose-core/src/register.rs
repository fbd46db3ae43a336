//! 3D-3D registration in closed form (patent claim 2's initial estimate): the rotation that best
//! aligns two centred point sets, by the SVD of their cross-covariance with the reflection fix
//! (Kabsch 1976; Umeyama 1991; Horn 1987 gives the same optimum by quaternions), then the
//! translation between the weighted centroids: `target ~ R source + t`.
//!
//! [`align_vectors`] (Wahba's problem) shares the rotation step, without the centroids.
//!
//! Preconditions of [`register_3d3d`]: at least 3 finite pairs with non-negative finite weights, not all collinear
//! (a rotation about the common line would be free).

use crate::rotation::so3::Rotation;
use crate::{real::all_finite, Error, Real, Result, Se3};
use nalgebra::{Matrix3, Vector3};

/// The rigid motion `T` minimising `sum w_i |target_i - T source_i|^2`.
///
/// ```
/// use pose_core::register::register_3d3d;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 1.0)).unwrap(), Vector3::new(1.0, 2.0, 3.0));
/// let src = [Vector3::new(0.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 2.0, 0.0), Vector3::new(0.0, 0.0, 3.0)];
/// let dst: Vec<_> = src.iter().map(|p| truth * p).collect();
/// let t = register_3d3d(&src, &dst, None).unwrap();
/// assert!(t.rotation.angle_to(&truth.rotation) < 1e-14 && (t.translation - truth.translation).norm() < 1e-14);
/// ```
pub fn register_3d3d<T: Real>(
    source: &[Vector3<T>],
    target: &[Vector3<T>],
    weights: Option<&[T]>,
) -> Result<Se3<T>> {
    if source.len() != target.len() {
        return Err(Error::LengthMismatch { expected: source.len(), got: target.len() });
    }
    if source.len() < 3 {
        return Err(Error::TooFewPoints { needed: 3, got: source.len() });
    }
    if source.iter().chain(target).any(|p| !all_finite(p.as_slice())) {
        return Err(Error::NonFinite { what: "3D points" });
    }
    check_weights(weights, source.len())?;
    let w = |i: usize| weights.map_or(T::one(), |w| w[i]);
    register_pairs((0..source.len()).map(|i| (source[i], target[i], w(i))))
}

/// Weights (optional; all 1 when absent) for `n` items: as many, finite, `>= 0`, not all zero.
/// Returns the largest weight (1 when absent): the means and Wahba's problem divide by it, since
/// their answers do not change when every weight is scaled and products of weights near the
/// type's range would overflow or underflow.
pub(crate) fn check_weights<T: Real>(weights: Option<&[T]>, n: usize) -> Result<T> {
    let Some(w) = weights else { return Ok(T::one()) };
    if w.len() != n {
        return Err(Error::LengthMismatch { expected: n, got: w.len() });
    }
    if w.iter().any(|x| !x.finite() || *x < T::zero()) {
        return Err(Error::InvalidArgument { what: "weights", reason: "must be finite and >= 0" });
    }
    let largest = w.iter().fold(T::zero(), |m, x| m.max(*x));
    if !(largest > T::zero()) {
        return Err(Error::InvalidArgument { what: "weights", reason: "must not all be zero" });
    }
    Ok(largest)
}

/// Wahba's problem (scipy's `Rotation.align_vectors`): the rotation `R` minimising
/// `sum w_i |a_i - R b_i|^2`, and the root of that minimum (scipy's `rssd`). The same
/// cross-covariance projection as [`register_3d3d`] without the centroids (Wahba 1965; the SVD
/// solution of Markley 1988). The vectors are used as given, not normalised: a longer vector
/// counts as a larger weight, as in scipy.
///
/// Preconditions: as many `a` as `b`, finite, weights finite and `>= 0`. One pair (or pairs all
/// parallel to one line, with one of them the only non-zero weight) gives the shortest-arc
/// rotation taking `b` to `a`'s direction (as scipy does for one pair); two or more pairs all
/// parallel leave the rotation about that line free: `Degenerate`.
///
/// ```
/// use pose_core::register::align_vectors;
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// let truth = Rotation::from_rotation_vector(&Vector3::new(0.2, -0.5, 0.9)).unwrap();
/// let b = [Vector3::x(), Vector3::y(), Vector3::new(1.0, 1.0, 1.0)];
/// let a: Vec<_> = b.iter().map(|v| truth * v).collect();
/// let (r, rssd) = align_vectors(&a, &b, None).unwrap();
/// assert!(r.angle_to(&truth) < 1e-14 && rssd < 1e-14);
/// // One pair: the shortest arc from x to y, a quarter turn about z.
/// let (r, _) = align_vectors(&[Vector3::y()], &[Vector3::x()], None).unwrap();
/// assert!((r.log() - Vector3::new(0.0, 0.0, core::f64::consts::FRAC_PI_2)).norm() < 1e-15);
/// ```
pub fn align_vectors<T: Real>(
    a: &[Vector3<T>],
    b: &[Vector3<T>],
    weights: Option<&[T]>,
) -> Result<(Rotation<T>, T)> {
    if a.len() != b.len() {
        return Err(Error::LengthMismatch { expected: a.len(), got: b.len() });
    }
    if a.is_empty() {
        return Err(Error::TooFewPoints { needed: 1, got: 0 });
    }
    if a.iter().chain(b).any(|p| !all_finite(p.as_slice())) {
        return Err(Error::NonFinite { what: "vectors" });
    }
    // The rotation does not change when a, b or the weights are scaled by positive numbers:
    // bring each to a largest entry of 1, so that the products below neither overflow nor
    // underflow for coordinates anywhere in the type's range.
    let sw = check_weights(weights, a.len())?;
    let largest = |v: &[Vector3<T>]| v.iter().fold(T::zero(), |m, p| m.max(p.amax()));
    let (sa, sb) = (largest(a), largest(b));
    if !(sa > T::zero()) || !(sb > T::zero()) {
        return Err(Error::Degenerate { reason: "the vectors are all zero: no direction to align" });
    }
    // Reciprocals once (a division per vector doubled the time of 100 pairs), except where the
    // reciprocal of a subnormal scale overflows.
    let scaled = |v: Vector3<T>, s: T, r: T| if r.finite() { v * r } else { v / s };
    let (ia, ib, iw) = (T::one() / sa, T::one() / sb, T::one() / sw);
    let w = |i: usize| weights.map_or(T::one(), |w| if iw.finite() { w[i] * iw } else { w[i] / sw });
    let (ua, ub) = (|i: usize| scaled(a[i], sa, ia), |i: usize| scaled(b[i], sb, ib));
    let used: usize = (0..a.len()).filter(|&i| w(i) > T::zero()).count();
    let r = if used == 1 {
        let i = (0..a.len()).find(|&i| w(i) > T::zero()).unwrap_or(0);
        shortest_arc(&ub(i), &ua(i))?
    } else {
        best_rotation((0..a.len()).map(|i| (ub(i), ua(i), w(i)))).map_err(|e| match e {
            Error::Degenerate { .. } => Error::Degenerate {
                reason: "the vectors are all parallel to one line (or zero): the rotation about it is free",
            },
            other => other,
        })?
    };
    // The residual in units of the larger scale, then scaled back.
    let s = sa.max(sb);
    let is = T::one() / s;
    let mut cost = T::zero();
    for i in 0..a.len() {
        cost += (scaled(a[i], s, is) - r * scaled(b[i], s, is)).norm_squared() * w(i);
    }
    let rssd = (cost * sw).fsqrt() * s;
    if !rssd.finite() {
        return Err(Error::NonFinite { what: "rssd (the residual exceeds the type's range)" });
    }
    Ok((r, rssd))
}

/// The smallest rotation turning direction `from` into direction `to` (both non-zero): about
/// `from x to` by the angle between them. For opposite directions any perpendicular axis is
/// optimal; one is chosen.
fn shortest_arc<T: Real>(from: &Vector3<T>, to: &Vector3<T>) -> Result<Rotation<T>> {
    let (nf, nt) = (from.norm(), to.norm());
    if !(nf > T::zero()) || !(nt > T::zero()) || !nf.finite() || !nt.finite() {
        return Err(Error::Degenerate { reason: "a zero vector has no direction to align" });
    }
    let (f, t) = (from / nf, to / nt);
    if f.dot(&t) >= T::zero() {
        return half_angle(&f, &t);
    }
    // Beyond a right angle `1 + cos` cancels. Write the rotation as a half turn about the same
    // axis `n` (it takes f to -f) followed by the short arc from -f to t, which is accurate.
    let n = f.cross(&t);
    let p = if n.norm() > T::EPS.fsqrt() {
        n.normalize()
    } else {
        // (Nearly) opposite: any axis perpendicular to f; take it from the least aligned basis vector.
        let e = if f.x.abs() <= f.y.abs() && f.x.abs() <= f.z.abs() {
            Vector3::x()
        } else if f.y.abs() <= f.z.abs() {
            Vector3::y()
        } else {
            Vector3::z()
        };
        f.cross(&e).normalize()
    };
    let half: Rotation<T> = crate::UnitQuaternion::new_unchecked(T::zero(), p.x, p.y, p.z).into();
    Ok(half_angle(&(half * f), &t)? * half)
}

/// The shortest arc between unit vectors at most a right angle apart: the quaternion
/// `(1 + f.t, f x t)`, normalised (its first entry is at least 1: no cancellation).
fn half_angle<T: Real>(f: &Vector3<T>, t: &Vector3<T>) -> Result<Rotation<T>> {
    let axis = f.cross(t);
    Ok(crate::UnitQuaternion::normalize(T::one() + f.dot(t), axis.x, axis.y, axis.z)?.into())
}

/// [`register_3d3d`] over `(source, target, weight)` triples produced on the fly (two passes over
/// a cloneable iterator; nothing stored), for callers whose targets are computed (EPnP's
/// camera-frame points). The inputs are not checked for finiteness here.
pub(crate) fn register_pairs<T: Real, I>(pairs: I) -> Result<Se3<T>>
where
    I: Iterator<Item = (Vector3<T>, Vector3<T>, T)> + Clone,
{
    let mut total = T::zero();
    let (mut cs, mut ct) = (Vector3::zeros(), Vector3::zeros());
    for (s, t, w) in pairs.clone() {
        total += w;
        cs += s * w;
        ct += t * w;
    }
    if !(total > T::zero()) {
        return Err(Error::InvalidArgument { what: "weights", reason: "must not all be zero" });
    }
    cs /= total;
    ct /= total;
    let r = best_rotation(pairs.map(|(s, t, w)| (s - cs, t - ct, w))).map_err(|e| match e {
        Error::Degenerate { .. } => {
            Error::Degenerate { reason: "the 3D points are collinear (or all equal)" }
        }
        other => other,
    })?;
    Ok(Se3::new(r, ct - r * cs))
}

/// The rotation `R` maximising `sum w t^T R s` (so minimising `sum w |t - R s|^2`) over
/// `(s, t, w)`: the rotation nearest the cross-covariance `sum w t s^T` (Kabsch; Umeyama's
/// determinant fix). Shared by the 3D-3D registration (on centred points) and Wahba's problem.
/// A rank-2 covariance (coplanar points, two directions) is fine; rank 1 is `Degenerate`.
fn best_rotation<T: Real, I: Iterator<Item = (Vector3<T>, Vector3<T>, T)>>(pairs: I) -> Result<Rotation<T>> {
    let mut h = Matrix3::zeros();
    for (s, t, w) in pairs {
        h += t * s.transpose() * w;
    }
    Rotation::project(&h)
}
