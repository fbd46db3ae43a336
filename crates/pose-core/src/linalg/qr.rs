//! The streaming QR: the triangular factor of a tall matrix built one row at a time (Givens
//! rotations, no storage of the rows), and the null vector of a homogeneous least-squares
//! problem from it (docs/numerics.md: never `A^T A` in f32).

use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{SMatrix, SVector, SVD};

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
