//! Solvers for small symmetric matrices (Cholesky, its solve and inverse, Jacobi's
//! eigen-decomposition, the smallest eigenvector) and the signed 3x3 SVD by one-sided Jacobi.

use crate::Real;
use nalgebra::Matrix3;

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
    // Each pivot's reciprocal once: six divisions for the solver's 6 x 6 instead of 21, off the
    // chain of dependent divisions and square roots that was, with `cholesky_solve`, a quarter
    // of a solve at N = 6 (`perf`).
    let mut l = [[T::zero(); D]; D];
    let mut inv = [T::zero(); D];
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
                inv[i] = T::one() / l[i][i];
            } else {
                l[i][j] = s * inv[j];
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
    // The pivots' reciprocals first, independent of each other: the substitutions then chain
    // multiplications, not 2 D dependent divisions.
    let r: [T; D] = core::array::from_fn(|i| T::one() / l[i][i]);
    let mut y = *b;
    for i in 0..D {
        let mut s = y[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s * r[i];
    }
    for i in (0..D).rev() {
        let mut s = y[i];
        for k in i + 1..D {
            s -= l[k][i] * y[k];
        }
        y[i] = s * r[i];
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
// Kept out of its callers: inlined into the linear pose (as it was once this module stood
// apart), it pushed `Se3::transform_point` out of line there, +2,600 instructions (+1.8 %) of a
// whole solve at N = 100 (callgrind, profile_pnp).
#[inline(never)]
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
        let scale = sign / n;
        for i in 0..D {
            let v = y[i] * scale;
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
