//! Hartley's normalization (patent: 3D points to mean 0 and RMS distance `sqrt 3`, 2D points
//! to mean 0 and `sqrt 2`), which keeps the linear systems of the DLT, the homography and EPnP
//! well conditioned.

use super::symmetric::eigen_ratios;
use crate::{real::all_finite, Error, Real, Result};
use core::borrow::Borrow;
use nalgebra::{Matrix3, Matrix4, Vector2, Vector3};

/// Hartley normalization of 3D points (patent: mean 0, standard deviation `sqrt(3)`, i.e. an
/// RMS distance of `sqrt(3)` from the centroid): `T3` with `T3 [X; 1] = [s (X - c); 1]`.
///
/// ```
/// use pose_core::linalg::Normalize3;
/// use nalgebra::Vector3;
/// let pts = [Vector3::new(10.0, 0.0, 0.0), Vector3::new(12.0, 0.0, 0.0), Vector3::new(11.0, 1.0, 0.0), Vector3::new(11.0, -1.0, 1.0)];
/// let n = Normalize3::fit(&pts).unwrap();
/// let moved: Vec<_> = pts.iter().map(|p| n.apply(p)).collect();
/// assert!(moved.iter().sum::<Vector3<f64>>().norm() < 1e-12); // centred
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Normalize3<T> {
    /// Centroid.
    pub c: Vector3<T>,
    /// Scale.
    pub s: T,
}

impl<T: Real> Normalize3<T> {
    /// From the points; an error when they are not finite or all equal.
    ///
    /// ```
    /// use pose_core::linalg::Normalize3;
    /// use nalgebra::Vector3;
    /// assert!(Normalize3::fit(&[Vector3::new(1.0_f64, 2.0, 3.0); 4]).is_err()); // all equal
    /// ```
    pub fn fit(points: &[Vector3<T>]) -> Result<Self> {
        Self::fit_iter(points.iter())
    }

    /// [`Normalize3::fit`] over any (cloneable) sequence of points.
    ///
    /// ```
    /// use pose_core::linalg::Normalize3;
    /// use nalgebra::Vector3;
    /// let pts = [Vector3::new(0.0_f64, 0.0, 0.0), Vector3::new(2.0, 0.0, 0.0), Vector3::new(0.0, 2.0, 0.0), Vector3::new(0.0, 0.0, 2.0)];
    /// let (a, b) = (Normalize3::fit_iter(pts.iter()).unwrap(), Normalize3::fit(&pts).unwrap());
    /// assert_eq!((a.c, a.s), (b.c, b.s));
    /// ```
    pub fn fit_iter<'a, I: Iterator<Item = &'a Vector3<T>> + Clone>(points: I) -> Result<Self> {
        Ok(Self::fit_with_spread(points)?.0)
    }

    /// The normalization and the spread ratios `[1, l2/l1, l3/l1]` of the points' covariance
    /// (see [`eigen_ratios`]; coplanar points have `l3/l1 ~ 0`, collinear ones `l2/l1 ~ 0`), in two passes: the
    /// centroid, then the covariance (whose trace gives the scale). Coordinates so large that
    /// their squares overflow are scaled down first (a third pass).
    pub(crate) fn fit_with_spread<'a, I: Iterator<Item = &'a Vector3<T>> + Clone>(
        points: I,
    ) -> Result<(Self, [T; 3])> {
        let (norm, cov) = Self::fit_with_covariance(points)?;
        Ok((norm, eigen_ratios(&cov)))
    }

    /// The normalization and the points' covariance about their centroid, up to a positive
    /// scale (the sum of the outer products, or of the scaled deviations' for huge or tiny
    /// coordinates): what [`Normalize3::fit_with_spread`] takes its ratios from, for callers
    /// that need the axes too.
    pub(crate) fn fit_with_covariance<'a, I: Iterator<Item = &'a Vector3<T>> + Clone>(
        points: I,
    ) -> Result<(Self, Matrix3<T>)> {
        Self::fit_with_covariance_from(points.clone(), Self::one_pass(points))
    }

    /// [`Normalize3::fit_with_spread`] of a slice that writes the points as columns `x.., y..,
    /// z..` into `out` (`3 N`) in the same pass: the solver's finish reads them (a pass of its
    /// own was 7 us at N = 10,000, at the cache's bandwidth). The same sums in the same order,
    /// so the same bits as [`Normalize3::fit_with_spread`].
    #[cfg(feature = "alloc")]
    pub(crate) fn fit_with_spread_columns(points: &[Vector3<T>], out: &mut [T]) -> Result<(Self, [T; 3])> {
        let n = points.len();
        let (xs, rest) = out[..3 * n].split_at_mut(n);
        let (ys, zs) = rest.split_at_mut(n);
        let mut written = 0;
        let first = Self::one_pass(points.iter().inspect(|p| {
            (xs[written], ys[written], zs[written]) = (p.x, p.y, p.z);
            written += 1;
        }));
        // `one_pass` reads every point, or none (f32, which takes the two passes).
        for (i, p) in points.iter().enumerate().skip(written) {
            (xs[i], ys[i], zs[i]) = (p.x, p.y, p.z);
        }
        let (norm, cov) = Self::fit_with_covariance_from(points.iter(), first)?;
        Ok((norm, eigen_ratios(&cov)))
    }

    #[inline(always)]
    fn fit_with_covariance_from<'a, I: Iterator<Item = &'a Vector3<T>> + Clone>(
        points: I,
        first: Option<(Vector3<T>, T, [T; 6])>,
    ) -> Result<(Self, Matrix3<T>)> {
        let (c, n, [xx, xy, xz, yy, yz, zz]) = match first {
            Some(r) => r,
            None => Self::two_passes(points.clone())?,
        };
        let mut cov = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
        let mut tr = cov.trace();
        if !tr.finite() || !all_finite(cov.as_slice()) || (tr > T::zero() && tr < T::lit(1e-30)) {
            // Huge or tiny coordinates: scale by the largest deviation first.
            let m = points.clone().fold(T::zero(), |m, p| m.max((p - c).amax()));
            if !(m > T::zero()) {
                return Err(Error::Degenerate { reason: "all 3D points are equal" });
            }
            cov = Matrix3::zeros();
            for p in points {
                let d = (p - c) / m;
                cov += d * d.transpose();
            }
            let ms = cov.trace() / n;
            return Ok((Self { c, s: T::lit(3.0).fsqrt() / (ms.fsqrt() * m) }, cov));
        }
        if !(tr > T::zero()) {
            return Err(Error::Degenerate { reason: "all 3D points are equal" });
        }
        tr /= n;
        Ok((Self { c, s: T::lit(3.0).fsqrt() / tr.fsqrt() }, cov))
    }

    /// The centroid, the count and the moments about the centroid in one pass, where the type
    /// allows (f64): the offsets from the first point (in the cloud, so nothing far from it is
    /// squared) and their moments, moved to the centroid (`M - n d d^T`, `d` the mean
    /// offset). The subtraction's rounding is about `eps (n |d|^2 + trace)` per entry; where
    /// that could reach a thousandth of the planarity tolerance of the trace (`n |d|^2` is at
    /// most `n` traces: a first point far out among thousands), or a sum is not finite, `None`: the caller takes
    /// [`Normalize3::two_passes`]. In f32, whose tolerance is 3e3 eps, never: always two
    /// passes. The two passes were 13 % of a non-planar solve at N = 10,000.
    fn one_pass<'a, I: Iterator<Item = &'a Vector3<T>>>(mut points: I) -> Option<(Vector3<T>, T, [T; 6])> {
        if T::EPS >= T::lit(1e-10) {
            return None;
        }
        let p0 = *points.next()?;
        let z = T::zero();
        let (mut sx, mut sy, mut sz) = (z, z, z);
        let mut m = [z; 6];
        let mut count = 1usize;
        for p in points {
            let (dx, dy, dz) = (p.x - p0.x, p.y - p0.y, p.z - p0.z);
            sx += dx;
            sy += dy;
            sz += dz;
            add_outer(&mut m, dx, dy, dz);
            count += 1;
        }
        let n = T::from_count(count);
        let d = Vector3::new(sx / n, sy / n, sz / n);
        // `M - n d d^T`, with `n d` the offsets' sums.
        let m = [
            m[0] - sx * d.x,
            m[1] - sx * d.y,
            m[2] - sx * d.z,
            m[3] - sy * d.y,
            m[4] - sy * d.z,
            m[5] - sz * d.z,
        ];
        let trace = m[0] + m[3] + m[5];
        let shift = n * d.norm_squared();
        let exact = all_finite(&m)
            && shift.finite()
            && T::lit(64.0) * T::EPS * (shift + trace) <= T::lit(1e-3) * T::degeneracy_tolerance() * trace;
        exact.then_some((p0 + d, n, m))
    }

    /// The centroid (its sum also the finiteness check), the count, and the moments about the
    /// centroid: two passes without an early exit or a 3x3 product per point.
    fn two_passes<'a, I: Iterator<Item = &'a Vector3<T>> + Clone>(
        points: I,
    ) -> Result<(Vector3<T>, T, [T; 6])> {
        let mut c = Vector3::zeros();
        let mut count = 0usize;
        for p in points.clone() {
            c += p;
            count += 1;
        }
        let n = T::from_count(count);
        if !all_finite(c.as_slice()) {
            // A non-finite coordinate makes the sum non-finite; so do finite ones whose sum
            // overflows, which a second look tells apart (the common case pays nothing for the
            // check: the flag `0 x` summed per point was a quarter of this pass).
            if points.clone().any(|p| !all_finite(p.as_slice())) {
                return Err(Error::NonFinite { what: "3D points" });
            }
            c = points.clone().fold(Vector3::zeros(), |a, p| a + p / n);
        } else {
            c /= n;
        }
        let mut m = [T::zero(); 6];
        for p in points {
            add_outer(&mut m, p.x - c.x, p.y - c.y, p.z - c.z);
        }
        Ok((c, n, m))
    }

    /// `s (X - c)`.
    ///
    /// ```
    /// use pose_core::linalg::Normalize3;
    /// use nalgebra::Vector3;
    /// let n = Normalize3 { c: Vector3::new(1.0_f64, 1.0, 1.0), s: 2.0 };
    /// assert_eq!(n.apply(&Vector3::new(2.0, 1.0, 0.0)), Vector3::new(2.0, 0.0, -2.0));
    /// ```
    #[inline]
    pub fn apply(&self, p: &Vector3<T>) -> Vector3<T> {
        (p - self.c) * self.s
    }
    /// `T3` as a 4x4 matrix.
    ///
    /// ```
    /// use pose_core::linalg::Normalize3;
    /// use nalgebra::Vector3;
    /// let n = Normalize3 { c: Vector3::new(1.0_f64, 1.0, 1.0), s: 2.0 };
    /// let p = Vector3::new(2.0, 1.0, 0.0);
    /// assert_eq!((n.matrix() * p.push(1.0)).xyz(), n.apply(&p));
    /// ```
    pub fn matrix(&self) -> Matrix4<T> {
        let mut m = Matrix4::identity() * self.s;
        m[(3, 3)] = T::one();
        for i in 0..3 {
            m[(i, 3)] = -self.s * self.c[i];
        }
        m
    }
}

/// Hartley normalization of 2D points (patent: mean 0, standard deviation `sqrt(2)`).
///
/// ```
/// use pose_core::linalg::Normalize2;
/// use nalgebra::Vector2;
/// let px = [Vector2::new(300.0, 200.0), Vector2::new(340.0, 200.0), Vector2::new(320.0, 230.0)];
/// let n = Normalize2::fit(&px).unwrap();
/// let mean_dist = px.iter().map(|p| n.apply(p).norm()).sum::<f64>() / 3.0;
/// assert!(mean_dist > 0.5 && mean_dist < 2.0); // about sqrt(2), Hartley's normalization
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Normalize2<T> {
    /// Centroid.
    pub c: Vector2<T>,
    /// Scale.
    pub s: T,
}

impl<T: Real> Normalize2<T> {
    /// From the points; an error when they are not finite or all equal.
    ///
    /// ```
    /// use pose_core::linalg::Normalize2;
    /// use nalgebra::Vector2;
    /// assert!(Normalize2::fit(&[Vector2::new(f64::NAN, 0.0), Vector2::new(1.0, 1.0)]).is_err());
    /// ```
    pub fn fit(points: &[Vector2<T>]) -> Result<Self> {
        Self::fit_iter(points.iter())
    }

    /// [`Normalize2::fit`] over any (cloneable) sequence of points or references to them.
    ///
    /// ```
    /// use pose_core::linalg::Normalize2;
    /// use nalgebra::Vector2;
    /// let px = [Vector2::new(0.0_f64, 0.0), Vector2::new(4.0, 0.0), Vector2::new(0.0, 4.0)];
    /// let (a, b) = (Normalize2::fit_iter(px.iter().step_by(1)).unwrap(), Normalize2::fit(&px).unwrap());
    /// assert_eq!((a.c, a.s), (b.c, b.s));
    /// ```
    pub fn fit_iter<B: Borrow<Vector2<T>>, I: Iterator<Item = B> + Clone>(points: I) -> Result<Self> {
        let points = points.map(|p| *p.borrow());
        let mut c = Vector2::zeros();
        let mut count = 0usize;
        for p in points.clone() {
            if !all_finite(p.as_slice()) {
                return Err(Error::NonFinite { what: "image points" });
            }
            c += p;
            count += 1;
        }
        let n = T::from_count(count);
        c /= n;
        let m = points.clone().fold(T::zero(), |m, p| m.max((p - c).amax()));
        if !(m > T::zero()) {
            return Err(Error::Degenerate { reason: "all image points are equal" });
        }
        let ms = points.fold(T::zero(), |a, p| a + ((p - c) / m).norm_squared()) / n;
        Ok(Self { c, s: T::lit(2.0).fsqrt() / (ms.fsqrt() * m) })
    }
    /// `s (x - c)`.
    ///
    /// ```
    /// use pose_core::linalg::Normalize2;
    /// use nalgebra::Vector2;
    /// let n = Normalize2 { c: Vector2::new(320.0_f64, 240.0), s: 0.01 };
    /// assert_eq!(n.apply(&Vector2::new(420.0, 240.0)), Vector2::new(1.0, 0.0));
    /// ```
    #[inline]
    pub fn apply(&self, p: &Vector2<T>) -> Vector2<T> {
        (p - self.c) * self.s
    }
    /// `T2` as a 3x3 matrix.
    ///
    /// ```
    /// use pose_core::linalg::Normalize2;
    /// use nalgebra::Vector2;
    /// let n = Normalize2 { c: Vector2::new(320.0_f64, 240.0), s: 0.01 };
    /// let p = Vector2::new(420.0, 250.0);
    /// assert!(((n.matrix() * p.push(1.0)).xy() - n.apply(&p)).norm() < 1e-15);
    /// ```
    pub fn matrix(&self) -> Matrix3<T> {
        let z = T::zero();
        Matrix3::new(self.s, z, -self.s * self.c.x, z, self.s, -self.s * self.c.y, z, z, T::one())
    }
    /// `T2^-1`.
    ///
    /// ```
    /// use pose_core::linalg::Normalize2;
    /// use nalgebra::Vector2;
    /// let n = Normalize2 { c: Vector2::new(320.0_f64, 240.0), s: 0.01 };
    /// assert!((n.matrix() * n.inverse_matrix() - nalgebra::Matrix3::identity()).amax() < 1e-15);
    /// ```
    pub fn inverse_matrix(&self) -> Matrix3<T> {
        let (z, is) = (T::zero(), T::one() / self.s);
        Matrix3::new(is, z, self.c.x, z, is, self.c.y, z, z, T::one())
    }
}

/// `m += d d^T` for `d = (dx, dy, dz)`, its six distinct entries `[xx, xy, xz, yy, yz, zz]`.
#[inline(always)]
fn add_outer<T: Real>(m: &mut [T; 6], dx: T, dy: T, dz: T) {
    m[0] += dx * dx;
    m[1] += dx * dy;
    m[2] += dx * dz;
    m[3] += dy * dy;
    m[4] += dy * dz;
    m[5] += dz * dz;
}

#[cfg(all(test, feature = "alloc"))]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use alloc::vec::Vec;

    /// The scalar reference: the centroid, then the moments about it (two passes).
    fn two_pass<T: Real>(points: &[Vector3<T>]) -> (Vector3<T>, Matrix3<T>) {
        let c = points.iter().fold(Vector3::zeros(), |a, p| a + p) / T::from_count(points.len());
        let cov = points.iter().fold(Matrix3::zeros(), |a, p| a + (p - c) * (p - c).transpose());
        (c, cov)
    }

    fn cloud<T: Real>(rng: &mut Rng, n: usize, offset: f64, first: Option<f64>) -> Vec<Vector3<T>> {
        (0..n)
            .map(|i| {
                let far = if i == 0 { first.unwrap_or(0.0) } else { 0.0 };
                Vector3::new(
                    T::lit(offset + far + rng.range(-1.0, 1.0)),
                    T::lit(offset + rng.range(-1.0, 1.0)),
                    T::lit(offset + 0.3 * rng.range(-1.0, 1.0)),
                )
            })
            .collect()
    }

    /// The one-pass moments about the first point equal the two-pass reference to within the
    /// rounding that the guard allows (a thousandth of the planarity tolerance of the trace),
    /// near and far from the origin and with the first point 1e4 spreads away from the rest,
    /// where the guard takes the second pass; f32 always takes it, with the reference's bits.
    #[test]
    fn one_pass_moments_match_two_passes() {
        let mut rng = Rng::new(5);
        for (offset, first) in [(0.0, None), (1e6, None), (0.0, Some(1e4)), (1e3, Some(-3e4))] {
            for n in [4usize, 7, 100, 1000] {
                let pts = cloud::<f64>(&mut rng, n, offset, first);
                // The reference about the offset, subtracted exactly (Sterbenz): its own rounding
                // is then that of the spread, not of the offset.
                let o = Vector3::repeat(offset);
                let shifted: Vec<Vector3<f64>> = pts.iter().map(|p| p - o).collect();
                let (norm, cov) = Normalize3::fit_with_covariance(pts.iter()).unwrap();
                let (c, reference) = two_pass(&shifted);
                let tr = reference.trace();
                let extent = 1.0 + offset + first.map_or(0.0, f64::abs);
                // Recursive summation's bound: (n - 1) eps of the mean magnitude, both sums.
                let bound = 2.0 * f64::EPSILON * extent * n as f64;
                assert!((norm.c - o - c).amax() <= bound, "{offset} {first:?} {n}");
                let err = (cov - reference).amax() / tr;
                assert!(err <= 1e-3 * f64::degeneracy_tolerance(), "{offset} {first:?} {n}: {err:e}");
                let pts32: Vec<Vector3<f32>> = pts.iter().map(|p| p.cast::<f32>()).collect();
                let ((n32, cov32), (c32, ref32)) =
                    (Normalize3::fit_with_covariance(pts32.iter()).unwrap(), two_pass(&pts32));
                assert_eq!((n32.c, cov32), (c32, ref32), "f32 {offset} {first:?} {n}");
                assert!(
                    Normalize3::<f64>::one_pass(pts.iter()).is_some()
                        && Normalize3::<f32>::one_pass(pts32.iter()).is_none()
                );
            }
        }
        // The shift's weight against the trace is at most n (the first point's own deviation
        // is in the trace): 10,000 points with the first one 1e4 spreads out take two passes.
        let pts = cloud::<f64>(&mut rng, 10_000, 0.0, Some(1e4));
        assert!(Normalize3::<f64>::one_pass(pts.iter()).is_none());
        let (norm, cov) = Normalize3::fit_with_covariance(pts.iter()).unwrap();
        assert_eq!((norm.c, cov), two_pass(&pts));
    }
}
