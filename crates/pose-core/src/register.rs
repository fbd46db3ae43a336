//! 3D-3D registration in closed form (patent claim 2's initial estimate): the rotation that best
//! aligns two centred point sets, by the SVD of their cross-covariance with the reflection fix
//! (Kabsch 1976; Umeyama 1991; Horn 1987 gives the same optimum by quaternions), then the
//! translation between the weighted centroids: `target ~ R source + t`.
//!
//! Preconditions: at least 3 finite pairs with non-negative finite weights, not all collinear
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
    if let Some(w) = weights {
        if w.len() != source.len() {
            return Err(Error::LengthMismatch { expected: source.len(), got: w.len() });
        }
        if w.iter().any(|x| !x.finite() || *x < T::zero()) {
            return Err(Error::InvalidArgument { what: "weights", reason: "must be finite and >= 0" });
        }
    }
    let w = |i: usize| weights.map_or(T::one(), |w| w[i]);
    register_pairs((0..source.len()).map(|i| (source[i], target[i], w(i))))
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
    // Cross-covariance sum w (t - ct)(s - cs)^T; the rotation nearest to it is the optimum.
    let mut h = Matrix3::zeros();
    for (s, t, w) in pairs {
        h += (t - ct) * (s - cs).transpose() * w;
    }
    let r = Rotation::project(&h).map_err(|e| match e {
        Error::Degenerate { .. } => {
            Error::Degenerate { reason: "the 3D points are collinear (or all equal)" }
        }
        other => other,
    })?;
    // A rank-2 covariance (coplanar points) is fine; rank 1 was refused by the projection.
    Ok(Se3::new(r, ct - r * cs))
}
