//! Small dense linear algebra that the linear solvers share, without an allocator:
//! - `qr.rs`: a streaming QR whose null vector solves a homogeneous least-squares problem
//!   `A x = 0`, `|x| = 1`, without forming `A^T A` (which would square the condition number
//!   and lose f32's few digits; docs/numerics.md);
//! - `normalize.rs`: Hartley's normalization of 3D and 2D points;
//! - `symmetric.rs`: Cholesky, the symmetric eigen-decomposition and the signed 3x3 SVD, on small
//!   fixed-size matrices.

mod normalize;
mod qr;
mod symmetric;

pub use normalize::{Normalize2, Normalize3};
pub(crate) use qr::NullVector;
pub use qr::StreamingQr;
pub use symmetric::{cholesky, cholesky_inverse, cholesky_solve, symmetric_eigen, Sym};
pub(crate) use symmetric::{smallest_eigenvector, svd3_signed};

#[cfg(test)]
mod tests {
    use super::symmetric::eigen_ratios;
    use super::*;
    use crate::rng::Rng;
    use crate::Real;
    use nalgebra::{Matrix3, Vector3};

    /// The centroid's sum is the finiteness check: a NaN or an infinity anywhere is
    /// `NonFinite`, while finite coordinates whose sum overflows (1e308 each) still normalise
    /// (the centroid from the scaled sum), in both types.
    fn normalisation_tells_overflow_from_non_finite<T: Real>() {
        let big = T::max_value().unwrap() * T::lit(0.75);
        let pts: [Vector3<T>; 4] = core::array::from_fn(|i| {
            let f = T::from_count(i);
            Vector3::new(big, big * (T::one() - T::lit(0.1) * f), big * (T::lit(0.5) + T::lit(0.1) * f))
        });
        let n = Normalize3::fit(&pts).unwrap();
        assert!(n.c.iter().all(|x| x.finite()) && n.s > T::zero() && n.s.finite(), "{}", T::NAME);
        assert!((n.c.x - big).abs() <= T::lit(4.0) * T::EPS * big, "{}", T::NAME);
        for bad in [T::lit(f64::NAN), T::lit(f64::INFINITY), T::lit(f64::NEG_INFINITY)] {
            let mut q = pts;
            q[2].y = bad;
            assert!(
                matches!(Normalize3::fit(&q), Err(crate::Error::NonFinite { .. })),
                "{} {bad:?}",
                T::NAME
            );
        }
    }

    #[test]
    fn normalisation_tells_overflow_from_non_finite_f64_and_f32() {
        normalisation_tells_overflow_from_non_finite::<f64>();
        normalisation_tells_overflow_from_non_finite::<f32>();
    }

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
