//! Small dense linear algebra that the linear solvers share: Hartley normalization and a
//! streaming QR whose null vector solves a homogeneous least-squares problem `A x = 0`,
//! `|x| = 1`, without forming `A^T A` (which would square the condition number and lose
//! f32's few digits; design.md, pitfalls) and without an allocator.

use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix3, Matrix4, SMatrix, SVector, Vector2, Vector3, SVD};

/// The upper-triangular factor `R` of a tall matrix `A` (`A = Q R`), built one row at a time
/// by Givens rotations: `O(N^2)` per row, `N^2` numbers of storage whatever the row count.
/// `R^T R = A^T A`, so `A`'s singular values and right singular vectors are `R`'s. The
/// squares of the entries are formed, so they must neither overflow nor underflow: every
/// caller passes Hartley-normalized rows.
#[derive(Clone, Copy, Debug)]
pub struct StreamingQr<T, const N: usize> {
    r: SMatrix<T, N, N>,
    rows: usize,
}

impl<T: Real, const N: usize> StreamingQr<T, N> {
    /// An empty factorisation.
    pub fn new() -> Self {
        Self { r: SMatrix::zeros(), rows: 0 }
    }

    /// Folds one row of `A` into `R`.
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
            let h = (d * d + b * b).sqrt();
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
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// `R`.
    pub fn r(&self) -> &SMatrix<T, N, N> {
        &self.r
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
null_vector_impl!(9);
null_vector_impl!(12);

/// Hartley normalization of 3D points (patent: mean 0, standard deviation `sqrt(3)`, i.e. an
/// RMS distance of `sqrt(3)` from the centroid): `T3` with `T3 [X; 1] = [s (X - c); 1]`.
#[derive(Clone, Copy, Debug)]
pub struct Normalize3<T> {
    /// Centroid.
    pub c: Vector3<T>,
    /// Scale.
    pub s: T,
}

impl<T: Real> Normalize3<T> {
    /// From the points; an error when they are not finite or all equal.
    pub fn fit(points: &[Vector3<T>]) -> Result<Self> {
        let n = T::lit(points.len() as f64);
        let mut c = Vector3::zeros();
        for p in points {
            if !all_finite(p.as_slice()) {
                return Err(Error::NonFinite { what: "3D points" });
            }
            c += p;
        }
        c /= n;
        // Scale by the largest coordinate first so that huge and tiny scenes neither overflow
        // nor underflow when squared.
        let m = points.iter().fold(T::zero(), |m, p| m.max((p - c).amax()));
        if !(m > T::zero()) {
            return Err(Error::Degenerate { reason: "all 3D points are equal" });
        }
        let ms = points.iter().fold(T::zero(), |a, p| a + ((p - c) / m).norm_squared()) / n;
        Ok(Self { c, s: T::lit(3.0).sqrt() / (ms.sqrt() * m) })
    }
    /// `s (X - c)`.
    #[inline]
    pub fn apply(&self, p: &Vector3<T>) -> Vector3<T> {
        (p - self.c) * self.s
    }
    /// `T3` as a 4x4 matrix.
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
#[derive(Clone, Copy, Debug)]
pub struct Normalize2<T> {
    /// Centroid.
    pub c: Vector2<T>,
    /// Scale.
    pub s: T,
}

impl<T: Real> Normalize2<T> {
    /// From the points; an error when they are not finite or all equal.
    pub fn fit(points: &[Vector2<T>]) -> Result<Self> {
        let n = T::lit(points.len() as f64);
        let mut c = Vector2::zeros();
        for p in points {
            if !all_finite(p.as_slice()) {
                return Err(Error::NonFinite { what: "image points" });
            }
            c += p;
        }
        c /= n;
        let m = points.iter().fold(T::zero(), |m, p| m.max((p - c).amax()));
        if !(m > T::zero()) {
            return Err(Error::Degenerate { reason: "all image points are equal" });
        }
        let ms = points.iter().fold(T::zero(), |a, p| a + ((p - c) / m).norm_squared()) / n;
        Ok(Self { c, s: T::lit(2.0).sqrt() / (ms.sqrt() * m) })
    }
    /// `s (x - c)`.
    #[inline]
    pub fn apply(&self, p: &Vector2<T>) -> Vector2<T> {
        (p - self.c) * self.s
    }
    /// `T2` as a 3x3 matrix.
    pub fn matrix(&self) -> Matrix3<T> {
        let z = T::zero();
        Matrix3::new(self.s, z, -self.s * self.c.x, z, self.s, -self.s * self.c.y, z, z, T::one())
    }
    /// `T2^-1`.
    pub fn inverse_matrix(&self) -> Matrix3<T> {
        let (z, is) = (T::zero(), T::one() / self.s);
        Matrix3::new(is, z, self.c.x, z, is, self.c.y, z, z, T::one())
    }
}

/// Eigenvalues of the covariance of 3D points relative to the largest, sorted decreasing:
/// `[1, l2/l1, l3/l1]`. Coplanar points have `l3/l1 ~ 0`, collinear ones `l2/l1 ~ 0`.
pub(crate) fn spread_ratios<T: Real>(points: &[Vector3<T>], norm: &Normalize3<T>) -> [T; 3] {
    let mut cov = Matrix3::zeros();
    for p in points {
        let q = norm.apply(p);
        cov += q * q.transpose();
    }
    let e = nalgebra::SymmetricEigen::new(cov).eigenvalues;
    let mut v = [e[0].abs(), e[1].abs(), e[2].abs()];
    // Sort decreasing.
    if v[0] < v[1] {
        v.swap(0, 1);
    }
    if v[1] < v[2] {
        v.swap(1, 2);
    }
    if v[0] < v[1] {
        v.swap(0, 1);
    }
    [T::one(), v[1] / v[0], v[2] / v[0]]
}
