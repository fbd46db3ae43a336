//! Small dense linear algebra that the linear solvers share: Hartley normalization and a
//! streaming QR whose null vector solves a homogeneous least-squares problem `A x = 0`,
//! `|x| = 1`, without forming `A^T A` (which would square the condition number and lose
//! f32's few digits; docs/numerics.md) and without an allocator.

use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix3, Matrix4, SMatrix, SVector, Vector2, Vector3, SVD};

/// The upper-triangular factor `R` of a tall matrix `A` (`A = Q R`), built one row at a time
/// by Givens rotations: `O(N^2)` per row, `N^2` numbers of storage whatever the row count.
/// `R^T R = A^T A`, so `A`'s singular values and right singular vectors are `R`'s. The
/// squares of the entries are formed, so they must neither overflow nor underflow: every
/// caller passes Hartley-normalized rows.
///
/// ```
/// use pose_core::linalg::StreamingQr;
/// // Least squares without storing A: rows are folded into R one at a time.
/// let mut qr = StreamingQr::<f64, 2>::new();
/// for row in [[1.0, 1.0], [1.0, -1.0], [2.0, 0.0]] { qr.add_row(&row); }
/// let r = qr.r();
/// // R^T R = A^T A = [[6, 0], [0, 2]].
/// assert!(((r.transpose() * r)[(0, 0)] - 6.0).abs() < 1e-12 && ((r.transpose() * r)[(1, 1)] - 2.0).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct StreamingQr<T, const N: usize> {
    r: SMatrix<T, N, N>,
    rows: usize,
}

impl<T: Real, const N: usize> StreamingQr<T, N> {
    /// An empty factorisation.
    ///
    /// ```
    /// use pose_core::linalg::StreamingQr;
    /// assert_eq!(StreamingQr::<f32, 12>::new().rows(), 0);
    /// ```
    pub fn new() -> Self {
        Self { r: SMatrix::zeros(), rows: 0 }
    }

    /// Folds one row of `A` into `R`.
    ///
    /// ```
    /// use pose_core::linalg::StreamingQr;
    /// let mut qr = StreamingQr::<f64, 3>::new();
    /// qr.add_row(&[3.0, 0.0, 4.0]);
    /// assert!((qr.r()[(0, 0)].abs() - 3.0).abs() < 1e-15 && qr.rows() == 1);
    /// ```
    #[inline]
    pub fn add_row(&mut self, row: &[T; N]) {
        let mut a = *row;
        for k in 0..N {
            let b = a[k];
            if b == T::zero() {
                continue;
            }
            let d = self.r[(k, k)];
            // sqrt rather than hypot (several times slower): the callers' rows are Hartley-
            // normalized, so neither square can overflow or underflow.
            let h = (d * d + b * b).fsqrt();
            let (c, s) = (d / h, b / h);
            self.r[(k, k)] = h;
            for (j, aj) in a.iter_mut().enumerate().skip(k + 1) {
                let rj = self.r[(k, j)];
                self.r[(k, j)] = c * rj + s * *aj;
                *aj = c * *aj - s * rj;
            }
        }
        self.rows += 1;
    }

    /// Rows folded in so far.
    ///
    /// ```
    /// use pose_core::linalg::StreamingQr;
    /// let mut qr = StreamingQr::<f64, 2>::new();
    /// qr.add_row(&[1.0, 2.0]);
    /// qr.add_row(&[3.0, 4.0]);
    /// assert_eq!(qr.rows(), 2);
    /// ```
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// `R`.
    ///
    /// ```
    /// use pose_core::linalg::StreamingQr;
    /// let mut qr = StreamingQr::<f64, 2>::new();
    /// qr.add_row(&[1.0, 2.0]);
    /// assert_eq!(qr.r()[(1, 0)], 0.0); // upper triangular
    /// ```
    pub fn r(&self) -> &SMatrix<T, N, N> {
        &self.r
    }

    /// The unit vector minimising `|A x|` by inverse iteration with `R` itself (two triangular
    /// solves per step, so the accuracy is that of `R`, not of `R^T R`). Tiny pivots are
    /// raised to `eps max|R_ii|` (an exact fit has one zero pivot). `None` when it has not
    /// settled in 40 steps; the caller then takes the SVD.
    ///
    /// ```
    /// use pose_core::linalg::StreamingQr;
    /// // Rows orthogonal to (1, 1, 1) / sqrt(3): that is the null vector.
    /// let mut qr = StreamingQr::<f64, 3>::new();
    /// for row in [[1.0, -1.0, 0.0], [0.0, 1.0, -1.0], [2.0, -1.0, -1.0], [1.0, 0.0, -1.0]] { qr.add_row(&row); }
    /// let x = qr.null_vector_iterative().unwrap();
    /// assert!(x.iter().all(|v| (v.abs() - 1.0 / 3f64.sqrt()).abs() < 1e-12));
    /// ```
    pub fn null_vector_iterative(&self) -> Option<[T; N]> {
        let r = &self.r;
        let dmax = (0..N).fold(T::zero(), |a, i| a.max(r[(i, i)].abs()));
        if !(dmax > T::zero()) || !dmax.finite() {
            return None;
        }
        let floor = T::EPS * dmax;
        let piv = |i: usize| {
            let d = r[(i, i)];
            if d.abs() < floor {
                if d < T::zero() {
                    -floor
                } else {
                    floor
                }
            } else {
                d
            }
        };
        let mut x = [T::zero(); N];
        for (i, v) in x.iter_mut().enumerate() {
            *v = T::one() + T::lit(0.1) * T::from_count(i);
        }
        let tol = T::lit(16.0) * T::EPS;
        for _ in 0..40 {
            // R^T z = x (forward), then R y = z (back).
            let mut z = x;
            for i in 0..N {
                let mut s = z[i];
                for k in 0..i {
                    s -= r[(k, i)] * z[k];
                }
                z[i] = s / piv(i);
            }
            for i in (0..N).rev() {
                let mut s = z[i];
                for k in i + 1..N {
                    s -= r[(i, k)] * z[k];
                }
                z[i] = s / piv(i);
            }
            let m = z.iter().fold(T::zero(), |a, v| a.max(v.abs()));
            if !(m > T::zero()) || !m.finite() {
                return None;
            }
            let n = z.iter().fold(T::zero(), |a, v| a + (*v / m) * (*v / m)).fsqrt() * m;
            let sign = if z.iter().zip(&x).fold(T::zero(), |a, (p, q)| a + *p * *q) < T::zero() {
                -T::one()
            } else {
                T::one()
            };
            let mut diff = T::zero();
            for i in 0..N {
                let v = z[i] / n * sign;
                diff = diff.max((v - x[i]).abs());
                x[i] = v;
            }
            if diff <= tol {
                return Some(x);
            }
        }
        None
    }
}

impl<T: Real, const N: usize> Default for StreamingQr<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

/// The unit vector `x` minimising `|A x|`, and `sigma_{N-1} / sigma_1`, the ratio of `A`'s
/// second-smallest to largest singular value: near zero when the null space has more than
/// one dimension (the data do not determine `x`).
pub(crate) trait NullVector<T: Real, const N: usize> {
    fn null_vector(&self) -> Result<(SVector<T, N>, T)>;
}

macro_rules! null_vector_impl {
    ($n:literal) => {
        impl<T: Real> NullVector<T, $n> for StreamingQr<T, $n> {
            fn null_vector(&self) -> Result<(SVector<T, $n>, T)> {
                if !all_finite(self.r.as_slice()) {
                    return Err(Error::NonFinite { what: "linear system" });
                }
                let scale = self.r.amax();
                if scale == T::zero() {
                    return Err(Error::Degenerate { reason: "the linear system is zero" });
                }
                let svd = SVD::try_new(self.r / scale, false, true, T::EPS, 64 * $n)
                    .ok_or(Error::Singular { what: "SVD of the linear system did not converge" })?;
                let vt = svd.v_t.ok_or(Error::Singular { what: "SVD of the linear system" })?;
                let s = svd.singular_values;
                // nalgebra sorts singular values in decreasing order.
                let (mut imin, mut imax) = (0, 0);
                for i in 0..$n {
                    if s[i] < s[imin] {
                        imin = i;
                    }
                    if s[i] > s[imax] {
                        imax = i;
                    }
                }
                let mut second = T::max_value().unwrap_or(T::one());
                for i in 0..$n {
                    if i != imin && s[i] < second {
                        second = s[i];
                    }
                }
                let x = vt.row(imin).transpose();
                Ok((x, second / s[imax]))
            }
        }
    };
}
null_vector_impl!(6);
null_vector_impl!(9);
null_vector_impl!(12);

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
        // Both passes without an early exit or a 3x3 product per point (they were 8 %
        // of a solve at N = 10,000): `0 x` is 0 for finite x and NaN otherwise. (One pass of
        // moments about the first point moved f32 knife edges of the degenerate catalogue,
        // a point at the camera centre, for 3 % of the time: rejected.)
        let mut c = Vector3::zeros();
        let mut count = 0usize;
        let mut bad = T::zero();
        for p in points.clone() {
            bad += T::zero() * p.x + T::zero() * p.y + T::zero() * p.z;
            c += p;
            count += 1;
        }
        if bad != T::zero() {
            return Err(Error::NonFinite { what: "3D points" });
        }
        let n = T::from_count(count);
        c /= n;
        let z = T::zero();
        let (mut xx, mut xy, mut xz, mut yy, mut yz, mut zz) = (z, z, z, z, z, z);
        for p in points.clone() {
            let (dx, dy, dz) = (p.x - c.x, p.y - c.y, p.z - c.z);
            xx += dx * dx;
            xy += dx * dy;
            xz += dx * dz;
            yy += dy * dy;
            yz += dy * dz;
            zz += dz * dz;
        }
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
            return Ok((Self { c, s: T::lit(3.0).fsqrt() / (ms.fsqrt() * m) }, eigen_ratios(&cov)));
        }
        if !(tr > T::zero()) {
            return Err(Error::Degenerate { reason: "all 3D points are equal" });
        }
        tr /= n;
        Ok((Self { c, s: T::lit(3.0).fsqrt() / tr.fsqrt() }, eigen_ratios(&cov)))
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

    /// [`Normalize2::fit`] over any (cloneable) sequence of points.
    ///
    /// ```
    /// use pose_core::linalg::Normalize2;
    /// use nalgebra::Vector2;
    /// let px = [Vector2::new(0.0_f64, 0.0), Vector2::new(4.0, 0.0), Vector2::new(0.0, 4.0)];
    /// let (a, b) = (Normalize2::fit_iter(px.iter().step_by(1)).unwrap(), Normalize2::fit(&px).unwrap());
    /// assert_eq!((a.c, a.s), (b.c, b.s));
    /// ```
    pub fn fit_iter<'a, I: Iterator<Item = &'a Vector2<T>> + Clone>(points: I) -> Result<Self> {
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

/// `[1, l2/l1, l3/l1]` for the eigenvalues `l1 >= l2 >= l3 >= 0` of a symmetric positive
/// semi-definite 3x3 matrix, in closed form (the trigonometric solution of the characteristic
/// cubic, Smith 1961). Each eigenvalue is accurate to about `eps l1`, which is all a threshold
/// test on the ratios needs.
pub(crate) fn eigen_ratios<T: Real>(a: &Matrix3<T>) -> [T; 3] {
    let scale = a.amax();
    if !(scale > T::zero()) {
        return [T::one(), T::zero(), T::zero()];
    }
    let a = a / scale;
    let p1 = a[(0, 1)] * a[(0, 1)] + a[(0, 2)] * a[(0, 2)] + a[(1, 2)] * a[(1, 2)];
    let q = a.trace() / T::lit(3.0);
    let (d0, d1, d2) = (a[(0, 0)] - q, a[(1, 1)] - q, a[(2, 2)] - q);
    let p2 = d0 * d0 + d1 * d1 + d2 * d2 + T::lit(2.0) * p1;
    if !(p2 > T::zero()) {
        // A multiple of the identity.
        return [T::one(), T::one(), T::one()];
    }
    let p = (p2 / T::lit(6.0)).fsqrt();
    let b = (a - Matrix3::identity() * q) / p;
    let r = (b.determinant() / T::lit(2.0)).max(-T::one()).min(T::one());
    let phi = r.acos() / T::lit(3.0);
    let l1 = q + T::lit(2.0) * p * phi.cos();
    let l3 = q + T::lit(2.0) * p * (phi + T::two_pi() / T::lit(3.0)).cos();
    let l2 = T::lit(3.0) * q - l1 - l3;
    let l1 = l1.max(T::zero());
    if !(l1 > T::zero()) {
        return [T::one(), T::zero(), T::zero()];
    }
    [T::one(), l2.max(T::zero()) / l1, l3.max(T::zero()) / l1]
}

/// A small dense symmetric matrix as rows, for the solver's `D x D` systems (`D` = 6 or 7).
pub type Sym<T, const D: usize> = [[T; D]; D];

/// Cholesky factor `L` (lower, row-major) of a symmetric positive definite matrix, or `None`
/// when a pivot is not positive (the matrix is singular or indefinite to rounding).
///
/// ```
/// use pose_core::linalg::cholesky;
/// let l = cholesky(&[[4.0_f64, 2.0], [2.0, 5.0]]).unwrap();
/// assert_eq!(l, [[2.0, 0.0], [1.0, 2.0]]); // a = L L^T
/// assert!(cholesky(&[[1.0_f64, 2.0], [2.0, 1.0]]).is_none()); // not positive definite
/// ```
pub fn cholesky<T: Real, const D: usize>(a: &Sym<T, D>) -> Option<Sym<T, D>> {
    let mut l = [[T::zero(); D]; D];
    for i in 0..D {
        for j in 0..=i {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            if i == j {
                if !(s > T::zero()) {
                    return None;
                }
                l[i][i] = s.fsqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    Some(l)
}

/// Solves `L L^T x = b` for a Cholesky factor `L`.
///
/// ```
/// use pose_core::linalg::{cholesky, cholesky_solve};
/// let l = cholesky(&[[4.0_f64, 2.0], [2.0, 5.0]]).unwrap();
/// assert_eq!(cholesky_solve(&l, &[6.0, 7.0]), [1.0, 1.0]);
/// ```
pub fn cholesky_solve<T: Real, const D: usize>(l: &Sym<T, D>, b: &[T; D]) -> [T; D] {
    let mut y = *b;
    for i in 0..D {
        let mut s = y[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    for i in (0..D).rev() {
        let mut s = y[i];
        for k in i + 1..D {
            s -= l[k][i] * y[k];
        }
        y[i] = s / l[i][i];
    }
    y
}

/// The inverse of a symmetric positive definite matrix from its Cholesky factor.
///
/// ```
/// use pose_core::linalg::{cholesky, cholesky_inverse};
/// let inv = cholesky_inverse(&cholesky(&[[4.0_f64, 2.0], [2.0, 5.0]]).unwrap());
/// // [[4, 2], [2, 5]]^-1 = [[5, -2], [-2, 4]] / 16.
/// assert!((inv[0][0] - 5.0 / 16.0).abs() < 1e-15 && (inv[0][1] + 2.0 / 16.0).abs() < 1e-15);
/// ```
pub fn cholesky_inverse<T: Real, const D: usize>(l: &Sym<T, D>) -> Sym<T, D> {
    let mut inv = [[T::zero(); D]; D];
    for j in 0..D {
        let mut e = [T::zero(); D];
        e[j] = T::one();
        let col = cholesky_solve(l, &e);
        for i in 0..D {
            inv[i][j] = col[i];
        }
    }
    inv
}

/// Eigen-decomposition of a symmetric matrix by cyclic Jacobi rotations: `(values, vectors)`
/// with `a = V diag(values) V^T`, `vectors[i][k]` the `i`-th entry of the `k`-th eigenvector.
/// Jacobi is accurate to rounding in every eigenvalue and small in code; at most 30 sweeps,
/// then `None`.
///
/// ```
/// use pose_core::linalg::symmetric_eigen;
/// let (mut values, _) = symmetric_eigen(&[[2.0_f64, 1.0], [1.0, 2.0]]).unwrap();
/// values.sort_by(f64::total_cmp);
/// assert!((values[0] - 1.0).abs() < 1e-14 && (values[1] - 3.0).abs() < 1e-14);
/// ```
pub fn symmetric_eigen<T: Real, const D: usize>(a: &Sym<T, D>) -> Option<([T; D], Sym<T, D>)> {
    let mut m = *a;
    let mut v = [[T::zero(); D]; D];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = T::one();
    }
    let scale = m.iter().flatten().fold(T::zero(), |s, x| s.max(x.abs()));
    if !scale.finite() {
        return None;
    }
    for _ in 0..30 {
        let mut off = T::zero();
        for (i, row) in m.iter().enumerate() {
            for x in &row[i + 1..] {
                off += *x * *x;
            }
        }
        if off.fsqrt() <= T::EPS * scale {
            let mut vals = [T::zero(); D];
            for i in 0..D {
                vals[i] = m[i][i];
            }
            return Some((vals, v));
        }
        for p in 0..D {
            for q in p + 1..D {
                let apq = m[p][q];
                if apq == T::zero() {
                    continue;
                }
                let theta = (m[q][q] - m[p][p]) / (T::lit(2.0) * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + T::one()).fsqrt());
                let t = if theta == T::zero() { T::one() } else { t };
                let c = T::one() / (t * t + T::one()).fsqrt();
                let s = t * c;
                for k in 0..D {
                    let (mkp, mkq) = (m[k][p], m[k][q]);
                    m[k][p] = c * mkp - s * mkq;
                    m[k][q] = s * mkp + c * mkq;
                }
                for k in 0..D {
                    let (mpk, mqk) = (m[p][k], m[q][k]);
                    m[p][k] = c * mpk - s * mqk;
                    m[q][k] = s * mpk + c * mqk;
                }
                for row in v.iter_mut() {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
    }
    None
}

/// The smallest eigenvector of a symmetric positive semi-definite `D x D` matrix by inverse
/// iteration on `M + delta I` (`delta = eps trace M`, which keeps the Cholesky factor defined
/// when `M` is singular, as it is for exact data). Converges at the rate
/// `lambda_1 / lambda_2` per step, fast for the well-posed linear pose problems; `None` when it
/// has not settled after 40 steps (near-degenerate input; the caller falls back to the SVD).
pub(crate) fn smallest_eigenvector<T: Real, const D: usize>(m: &Sym<T, D>) -> Option<[T; D]> {
    let tr = (0..D).fold(T::zero(), |a, i| a + m[i][i]);
    if !(tr > T::zero()) || !tr.finite() {
        return None;
    }
    let mut a = *m;
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += T::EPS * tr;
    }
    let l = cholesky(&a)?;
    // A fixed start with no special alignment to the problem's axes.
    let mut x = [T::zero(); D];
    for (i, v) in x.iter_mut().enumerate() {
        *v = T::one() + T::lit(0.1) * T::from_count(i);
    }
    let tol = T::lit(16.0) * T::EPS;
    for _ in 0..40 {
        let y = cholesky_solve(&l, &x);
        let n = y.iter().fold(T::zero(), |s, v| s + *v * *v).fsqrt();
        if !(n > T::zero()) || !n.finite() {
            return None;
        }
        let mut diff = T::zero();
        let sign = if y.iter().zip(&x).fold(T::zero(), |s, (a, b)| s + *a * *b) < T::zero() {
            -T::one()
        } else {
            T::one()
        };
        for i in 0..D {
            let v = y[i] / n * sign;
            diff = diff.max((v - x[i]).abs());
            x[i] = v;
        }
        if diff <= tol {
            return Some(x);
        }
    }
    None
}

/// The signed SVD of a 3x3 matrix by one-sided Jacobi rotations (Hestenes 1958; Demmel &
/// Veselic 1992): `a = U diag(s) V^T` with `V` a rotation, `s[0] >= s[1] >= |s[2]|`,
/// `U`'s first two columns the normalised `a v_0`, `a v_1` and its third their cross product (so
/// `U` is a rotation too and `s[2]` carries the sign of `det a`). Returns `(u, s, v)`, with
/// `u`'s third column zero (and `s[1] = 0`) when `a` has rank below 2.
///
/// Why not nalgebra's `SVD` for 3x3: it takes the eigenvectors of `a^T a` (McAdams et al.),
/// which squares the condition number; a rank-2 matrix lost half the digits of its nearest
/// rotation (two exact vector pairs aligned to 1.6e-11) and weights 1e10 : 1 lost the weak
/// direction entirely (0.69 from scipy's rotation). One-sided Jacobi works on `a`'s columns:
/// the error of `U`'s second column is about `eps s[0] / s[1]`, as for LAPACK's SVD.
/// `a` is scaled by the caller (entries of order 1).
pub(crate) fn svd3_signed<T: Real>(a: &Matrix3<T>) -> (Matrix3<T>, [T; 3], Matrix3<T>) {
    let mut b = *a;
    let mut v = Matrix3::<T>::identity();
    let tol = T::EPS;
    // Quadratic convergence: 4-6 sweeps in f64, 3-4 in f32; 30 bounds pathological input.
    for _ in 0..30 {
        let mut rotated = false;
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let alpha = b.column(p).norm_squared();
            let beta = b.column(q).norm_squared();
            let gamma = b.column(p).dot(&b.column(q));
            if !(gamma.abs() > tol * (alpha * beta).fsqrt()) {
                continue;
            }
            rotated = true;
            // The rotation that makes columns p and q orthogonal (Rutishauser's formulas).
            let zeta = (beta - alpha) / (T::lit(2.0) * gamma);
            let t = if zeta.abs() > T::one() / tol {
                T::one() / (T::lit(2.0) * zeta)
            } else {
                let r = (T::one() + zeta * zeta).fsqrt();
                if zeta >= T::zero() {
                    T::one() / (zeta + r)
                } else {
                    -T::one() / (-zeta + r)
                }
            };
            let c = T::one() / (T::one() + t * t).fsqrt();
            let s = c * t;
            for m in [&mut b, &mut v] {
                for i in 0..3 {
                    let (x, y) = (m[(i, p)], m[(i, q)]);
                    m[(i, p)] = c * x - s * y;
                    m[(i, q)] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    // Order the columns by norm, keeping det V = +1 (an odd permutation negates one column).
    let mut norms = [b.column(0).norm(), b.column(1).norm(), b.column(2).norm()];
    let mut flips = 0;
    for (i, j) in [(0usize, 1usize), (1, 2), (0, 1)] {
        if norms[i] < norms[j] {
            norms.swap(i, j);
            b.swap_columns(i, j);
            v.swap_columns(i, j);
            flips += 1;
        }
    }
    if flips % 2 == 1 {
        b.set_column(2, &(-b.column(2)));
        v.set_column(2, &(-v.column(2)));
    }
    let mut u = Matrix3::zeros();
    if norms[1] > T::zero() {
        let u0 = b.column(0) / norms[0];
        let u1 = b.column(1) / norms[1];
        let u2 = u0.cross(&u1);
        u.set_column(0, &u0);
        u.set_column(1, &u1);
        u.set_column(2, &u2);
        let s2 = b.column(2).dot(&u2);
        (u, [norms[0], norms[1], s2], v)
    } else {
        (u, [norms[0], T::zero(), T::zero()], v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn closed_form_eigen_ratios_match_jacobi() {
        let mut rng = Rng::new(1);
        for k in 0..200 {
            let b = Matrix3::<f64>::from_fn(|_, _| rng.range(-1.0, 1.0));
            // Rank 3, 2 and 1 matrices.
            let mut a = b * b.transpose();
            if k % 3 == 1 {
                let v = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
                    .normalize();
                a = (Matrix3::identity() - v * v.transpose()) * a * (Matrix3::identity() - v * v.transpose());
            }
            let sym: Sym<f64, 3> = core::array::from_fn(|i| core::array::from_fn(|j| a[(i, j)]));
            let (vals, _) = symmetric_eigen(&sym).unwrap();
            let mut v = vals;
            v.sort_by(|x, y| y.partial_cmp(x).unwrap());
            let want = [1.0, v[1].max(0.0) / v[0], v[2].max(0.0) / v[0]];
            let got = eigen_ratios(&a);
            for i in 0..3 {
                assert!((got[i] - want[i]).abs() < 1e-13, "{got:?} vs {want:?}");
            }
        }
    }

    fn check_svd3<T: Real>(rng: &mut Rng) {
        let eps = T::EPS.to_f64();
        for k in 0..300 {
            let mut a = Matrix3::<f64>::from_fn(|_, _| rng.range(-1.0, 1.0));
            if k % 3 == 1 {
                // Rank 2: the third singular value is zero, U's third column their cross product.
                let v = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
                    .normalize();
                a *= Matrix3::identity() - v * v.transpose();
            } else if k % 3 == 2 {
                // Singular values 1 : 1e-6 : 0 (weights far apart, as in Wahba's problem).
                let x = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
                let y = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
                a = x * y.transpose() + Matrix3::from_fn(|_, _| rng.range(-1e-6, 1e-6)) * (x * y.transpose());
            }
            let at = a.map(T::lit);
            let (u, sv, v) = svd3_signed(&at);
            let back = u * Matrix3::from_diagonal(&Vector3::new(sv[0], sv[1], sv[2])) * v.transpose();
            assert!((back - at).amax().to_f64() <= 16.0 * eps, "reconstruction {k}");
            assert!(sv[0] >= sv[1] && sv[1] >= sv[2].abs(), "order {k}: {sv:?}");
            assert!(
                (v.transpose() * v - Matrix3::identity()).amax().to_f64() <= 16.0 * eps
                    && v.determinant() > T::zero()
            );
            if sv[1] > T::zero() {
                assert!(
                    (u.transpose() * u - Matrix3::identity()).amax().to_f64() <= 16.0 * eps
                        && u.determinant() > T::zero()
                );
            }
        }
    }

    #[test]
    fn jacobi_svd3_reconstructs_and_orders() {
        let mut rng = Rng::new(3);
        check_svd3::<f64>(&mut rng);
        check_svd3::<f32>(&mut rng);
    }
}
