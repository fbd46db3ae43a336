//! 3D-3D registration in closed form (patent claim 2's initial estimate): the rotation that best
//! aligns two centred point sets, by the SVD of their cross-covariance with the reflection fix
//! (Kabsch 1976; Umeyama 1991; Horn 1987 gives the same optimum by quaternions), then the
//! translation between the weighted centroids: `target ~ R source + t`.
//!
//! [`align_vectors`] (Wahba's problem) shares the rotation step, without the centroids.
//!
//! Preconditions of [`register_3d3d`]: at least 3 finite pairs with non-negative finite weights, not all collinear
//! (a rotation about the common line would be free).

use crate::real::{check_weights, largest_weight};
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

/// Wahba's problem (scipy's `Rotation.align_vectors`): the rotation `R` minimising
/// `sum w_i |a_i - R b_i|^2`, and the root of that minimum (scipy's `rssd`). The same
/// cross-covariance projection as [`register_3d3d`] without the centroids (Wahba 1965; the SVD
/// solution of Markley 1988, here by one-sided Jacobi so that weights 1e10 : 1 keep the weak
/// direction). The vectors are used as given, not normalised: a longer vector counts as a
/// larger weight, as in scipy.
///
/// One weight may be `+inf` (scipy's primary vector): that pair is aligned exactly (the shortest
/// arc), then the rotation about `a`'s primary direction that best aligns the other pairs is
/// applied, and the primary pair is left out of `rssd`. When the others give no information about
/// that rotation (all parallel to the primary vector, or zero weights) none is applied, as scipy
/// does.
///
/// Preconditions: as many `a` as `b`, finite, weights `>= 0` and finite but for at most one
/// `+inf`. One pair (or pairs all parallel to one line, with one of them the only non-zero
/// weight) gives the shortest-arc rotation taking `b` to `a`'s direction (as scipy does for one
/// pair); two or more pairs all parallel leave the rotation about that line free: `Degenerate`.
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
/// // A primary vector: x goes exactly to y, then the turn about y that best takes z to x.
/// let (r, _) = align_vectors(&[Vector3::y(), Vector3::x()], &[Vector3::x(), Vector3::z()], Some(&[f64::INFINITY, 1.0])).unwrap();
/// assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15 && (r * Vector3::z() - Vector3::x()).norm() < 1e-15);
/// ```
pub fn align_vectors<T: Real>(
    a: &[Vector3<T>],
    b: &[Vector3<T>],
    weights: Option<&[T]>,
) -> Result<(Rotation<T>, T)> {
    let w = Wahba::new(a, b, weights)?;
    let r = w.solve()?;
    Ok((r, w.rssd(&r)?))
}

/// [`align_vectors`] and scipy's sensitivity matrix (`return_sensitivity=True`): the
/// covariance of the rotation error (a rotation vector applied on the left, `R_true =
/// exp(e) R`) per unit variance of the vectors' errors, `mean(w) / zeta (kappa I + B B^T)` with
/// `B = sum w a b^T`, its signed singular values `s`, `zeta = (s0 + s1)(s1 + s2)(s2 + s0)` and
/// `kappa = s0 s1 + s1 s2 + s2 s0` (Markley 1988; scipy's Notes). Needs at least two pairs
/// with finite weights: one pair or a primary vector leave it undefined (`InvalidArgument`,
/// scipy's ValueError).
///
/// ```
/// use pose_core::register::align_vectors_sensitivity;
/// use nalgebra::{Matrix3, Vector3};
/// // scipy's test_align_vectors_rssd_sensitivity.
/// let a = [Vector3::new(0.0, 1.0, 0.0), Vector3::new(0.0, 1.0, 1.0), Vector3::new(0.0, 1.0, 1.0)];
/// let b = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(1.0, 1.1, 0.0), Vector3::new(1.0, 0.9, 0.0)];
/// let (_, rssd, s): (_, f64, _) = align_vectors_sensitivity(&a, &b, None).unwrap();
/// let expected = Matrix3::new(0.2, 0.0, 0.0, 0.0, 1.5, 1.0, 0.0, 1.0, 1.0);
/// assert!((rssd - 0.141421356237308).abs() < 1e-12 && (s - expected).amax() < 1e-12);
/// ```
pub fn align_vectors_sensitivity<T: Real>(
    a: &[Vector3<T>],
    b: &[Vector3<T>],
    weights: Option<&[T]>,
) -> Result<(Rotation<T>, T, Matrix3<T>)> {
    let w = Wahba::new(a, b, weights)?;
    if w.primary.is_some() || a.len() < 2 {
        return Err(Error::InvalidArgument {
            what: "sensitivity",
            reason: "undefined with an infinite weight or one vector pair",
        });
    }
    let r = w.solve()?;
    let rssd = w.rssd(&r)?;
    // In the scaled vectors and weights; B scales by sa sb sw, so the sensitivity by 1 / (sa sb).
    let bm = w.covariance();
    let scale = bm.amax();
    if !(scale > T::zero()) {
        return Err(Error::Degenerate { reason: "the vectors are all zero: no direction to align" });
    }
    let (_, s, _) = crate::linalg::svd3_signed(&(bm / scale));
    let s = s.map(|x| x * scale);
    let zeta = (s[0] + s[1]) * (s[1] + s[2]) * (s[2] + s[0]);
    let kappa = s[0] * s[1] + s[1] * s[2] + s[2] * s[0];
    let mean_w = (0..a.len()).fold(T::zero(), |acc, i| acc + w.w(i)) / T::from_count(a.len());
    let m = (Matrix3::identity() * kappa + bm * bm.transpose()) * (mean_w / zeta) / w.sa / w.sb;
    if !(zeta > T::zero()) || !all_finite(m.as_slice()) {
        return Err(Error::Singular {
            what: "Wahba's problem: the rotation is not determined (unbounded sensitivity)",
        });
    }
    Ok((r, rssd, m))
}

/// Wahba's problem with its inputs checked and scaled: each of `a`, `b` and the finite weights
/// brought to a largest entry of 1, so that the products neither overflow nor underflow for
/// coordinates anywhere in the type's range (the rotation does not change).
struct Wahba<'a, T> {
    a: &'a [Vector3<T>],
    b: &'a [Vector3<T>],
    weights: Option<&'a [T]>,
    /// The scales and their reciprocals (a reciprocal of a subnormal scale overflows: then
    /// the division is used).
    sa: T,
    sb: T,
    sw: T,
    inv: [T; 3],
    /// The index of the infinite weight.
    primary: Option<usize>,
    /// Pairs with a non-zero finite weight.
    used: usize,
}

impl<'a, T: Real> Wahba<'a, T> {
    fn new(a: &'a [Vector3<T>], b: &'a [Vector3<T>], weights: Option<&'a [T]>) -> Result<Self> {
        if a.len() != b.len() {
            return Err(Error::LengthMismatch { expected: a.len(), got: b.len() });
        }
        if a.is_empty() {
            return Err(Error::TooFewPoints { needed: 1, got: 0 });
        }
        if a.iter().chain(b).any(|p| !all_finite(p.as_slice())) {
            return Err(Error::NonFinite { what: "vectors" });
        }
        let mut primary = None;
        let mut sw = T::one();
        if let Some(w) = weights {
            if w.len() != a.len() {
                return Err(Error::LengthMismatch { expected: a.len(), got: w.len() });
            }
            let inf = |x: &T| *x > T::zero() && !x.finite();
            match w.iter().filter(|x| inf(x)).count() {
                0 => sw = check_weights(weights, a.len())?,
                1 => {
                    primary = w.iter().position(inf);
                    // The others may all be zero: the primary pair alone fixes the rotation.
                    let largest = largest_weight(w.iter().copied().filter(|x| !inf(x)))?;
                    sw = if largest > T::zero() { largest } else { T::one() };
                }
                _ => {
                    return Err(Error::InvalidArgument {
                        what: "weights",
                        reason: "at most one may be infinite (the primary vector)",
                    })
                }
            }
        }
        let largest = |v: &[Vector3<T>]| v.iter().fold(T::zero(), |m, p| m.max(p.amax()));
        let (sa, sb) = (largest(a), largest(b));
        if !(sa > T::zero()) || !(sb > T::zero()) {
            return Err(Error::Degenerate { reason: "the vectors are all zero: no direction to align" });
        }
        let inv = [T::one() / sa, T::one() / sb, T::one() / sw];
        let mut s = Self { a, b, weights, sa, sb, sw, inv, primary, used: 0 };
        s.used = (0..a.len()).filter(|&i| Some(i) != primary && s.w(i) > T::zero()).count();
        Ok(s)
    }
    fn scaled(v: Vector3<T>, s: T, r: T) -> Vector3<T> {
        if r.finite() {
            v * r
        } else {
            v / s
        }
    }
    fn ua(&self, i: usize) -> Vector3<T> {
        Self::scaled(self.a[i], self.sa, self.inv[0])
    }
    fn ub(&self, i: usize) -> Vector3<T> {
        Self::scaled(self.b[i], self.sb, self.inv[1])
    }
    /// The scaled weight; 0 for the primary pair (which is aligned exactly).
    fn w(&self, i: usize) -> T {
        if Some(i) == self.primary {
            return T::zero();
        }
        self.weights
            .map_or(T::one(), |w| if self.inv[2].finite() { w[i] * self.inv[2] } else { w[i] / self.sw })
    }
    /// `B = sum w a b^T` of the scaled vectors.
    fn covariance(&self) -> Matrix3<T> {
        (0..self.a.len()).fold(Matrix3::zeros(), |h, i| h + self.ua(i) * self.ub(i).transpose() * self.w(i))
    }
    /// The optimal rotation: the primary vector's solution, the shortest arc when one pair
    /// carries weight, the cross-covariance projection otherwise.
    fn solve(&self) -> Result<Rotation<T>> {
        if let Some(i) = self.primary {
            return self.with_primary(i);
        }
        if self.used == 1 {
            let i = (0..self.a.len()).find(|&i| self.w(i) > T::zero()).unwrap_or(0);
            return shortest_arc(&self.ub(i), &self.ua(i));
        }
        self.rotation()
    }
    fn rotation(&self) -> Result<Rotation<T>> {
        best_rotation((0..self.a.len()).map(|i| (self.ub(i), self.ua(i), self.w(i)))).map_err(|e| match e {
            Error::Degenerate { .. } => Error::Degenerate {
                reason: "the vectors are all parallel to one line (or zero): the rotation about it is free",
            },
            other => other,
        })
    }
    /// scipy's primary-vector solution: the shortest arc for pair `i`, then the turn about
    /// `a_i` maximising `sum w (R b)^T a` over the others, `atan2(sum w (c x a).p, sum w
    /// (c.a - (c.p)(a.p)))` with `c` the turned `b` and `p` the unit `a_i`.
    fn with_primary(&self, i: usize) -> Result<Rotation<T>> {
        let (ap, bp) = (self.ua(i), self.ub(i));
        if !(ap.amax() > T::zero()) || !(bp.amax() > T::zero()) {
            return Err(Error::Degenerate { reason: "the primary vector is zero: no direction to align" });
        }
        let first = shortest_arc(&bp, &ap)?;
        let p = ap.normalize();
        let (mut sin, mut cos, mut size) = (T::zero(), T::zero(), T::zero());
        for j in (0..self.a.len()).filter(|&j| j != i) {
            let (c, aj, wj) = (first * self.ub(j), self.ua(j), self.w(j));
            sin += wj * c.cross(&aj).dot(&p);
            cos += wj * (c.dot(&aj) - c.dot(&p) * aj.dot(&p));
            size += wj * c.norm() * aj.norm();
        }
        // Secondaries parallel to the primary vector leave only rounding in both sums, whose
        // atan2 would be an arbitrary angle (scipy's exact zeros give none).
        if !(sin.abs().max(cos.abs()) > T::lit(16.0) * T::EPS * size) {
            return Ok(first);
        }
        Ok(Rotation::from_axis_angle(&p, sin.atan2(cos))? * first)
    }
    /// The root of `sum w |a - R b|^2` (the primary pair excluded), in units of the larger
    /// vector scale, then scaled back.
    fn rssd(&self, r: &Rotation<T>) -> Result<T> {
        let s = self.sa.max(self.sb);
        let is = T::one() / s;
        let mut cost = T::zero();
        for i in 0..self.a.len() {
            let w = self.w(i);
            if w > T::zero() {
                cost +=
                    (Self::scaled(self.a[i], s, is) - *r * Self::scaled(self.b[i], s, is)).norm_squared() * w;
            }
        }
        let rssd = (cost * self.sw).fsqrt() * s;
        if !rssd.finite() {
            return Err(Error::NonFinite { what: "rssd (the residual exceeds the type's range)" });
        }
        Ok(rssd)
    }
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
pub(crate) fn best_rotation<T: Real, I: Iterator<Item = (Vector3<T>, Vector3<T>, T)>>(
    pairs: I,
) -> Result<Rotation<T>> {
    let mut h = Matrix3::zeros();
    for (s, t, w) in pairs {
        h += t * s.transpose() * w;
    }
    Rotation::project(&h)
}
