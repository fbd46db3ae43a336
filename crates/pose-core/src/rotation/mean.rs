//! Weighted means of rotations: the chordal L2 mean and the geodesic (Karcher) mean.
//!
//! - Chordal: the rotation `M` minimising `sum w_i |M - R_i|_F^2`. Since
//!   `|R(q) - R(q_i)|_F^2 = 8 (1 - (q . q_i)^2)`, it is the unit quaternion maximising
//!   `q^T K q` with `K = sum w_i q_i q_i^T`: the eigenvector of `K`'s largest eigenvalue
//!   (Markley, Cheng, Crassidis & Oshman, "Averaging quaternions", JGCD 2007). The sign of each
//!   `q_i` does not matter. This is scipy's `Rotation.mean`.
//! - Geodesic: the rotation minimising `sum w_i |log(M^T R_i)|^2` (Karcher 1977; Hartley,
//!   Trumpf, Dai & Li, "Rotation averaging", IJCV 2013), by Newton steps on SO(3) with the
//!   right update `M <- M exp(d)` and the exact Hessian of the squared geodesic distance (the
//!   symmetric part of `Jl(r)^-1`; Manton, "A globally convergent numerical algorithm for
//!   computing the centre of mass on compact Lie groups", 2004), started from the chordal mean. Unique when the rotations lie
//!   in a geodesic ball of radius below pi/2; the two means agree to second order in the spread.
//!
//! Preconditions: at least one rotation; weights (default all 1) finite, non-negative, not all
//! zero. Rotations whose mean is not unique (two rotations 180 degrees apart, equal weights) are
//! refused with `Degenerate`.

use super::quaternion::UnitQuaternion;
use super::so3::{left_jacobian_inverse, Rotation};
use crate::linalg::{cholesky, cholesky_solve, symmetric_eigen};
use crate::real::check_weights;
use crate::{Error, Real, Result};
use nalgebra::{Matrix3, Vector3};

/// The chordal L2 mean (module docs): the top eigenvector of `sum w q q^T`.
///
/// ```
/// use pose_core::rotation::mean::chordal_mean;
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// // Rotations by 0.1, 0.2 and 0.3 rad about z: the mean is the rotation by 0.2 rad.
/// let r: Vec<Rotation<f64>> = [0.1, 0.2, 0.3].iter().map(|a| Rotation::from_rotation_vector(&Vector3::new(0.0, 0.0, *a)).unwrap()).collect();
/// let m = chordal_mean(&r, None).unwrap();
/// assert!((m.log() - Vector3::new(0.0, 0.0, 0.2)).norm() < 1e-15);
/// // Weighted: all the weight on the last one.
/// let m = chordal_mean(&r, Some(&[0.0, 0.0, 1.0])).unwrap();
/// assert!((m.log().z - 0.3).abs() < 1e-15);
/// ```
pub fn chordal_mean<T: Real>(rotations: &[Rotation<T>], weights: Option<&[T]>) -> Result<Rotation<T>> {
    chordal(rotations, weights, check_inputs(rotations, weights)?)
}

/// [`chordal_mean`] of checked input; `sw` is the largest weight, by which every weight is
/// divided (see `check_weights`).
fn chordal<T: Real>(rotations: &[Rotation<T>], weights: Option<&[T]>, sw: T) -> Result<Rotation<T>> {
    let mut k = [[T::zero(); 4]; 4];
    for (i, r) in rotations.iter().enumerate() {
        let w = weights.map_or(T::one(), |w| w[i] / sw);
        let q = r.to_quaternion().wxyz();
        for a in 0..4 {
            for b in a..4 {
                k[a][b] += w * q[a] * q[b];
            }
        }
    }
    for a in 0..4 {
        for b in 0..a {
            k[a][b] = k[b][a];
        }
    }
    let (vals, vecs) =
        symmetric_eigen(&k).ok_or(Error::Singular { what: "eigen-decomposition of sum w q q^T" })?;
    let (mut top, mut second) = (0, 1);
    if vals[1] > vals[0] {
        (top, second) = (1, 0);
    }
    for i in 2..4 {
        if vals[i] > vals[top] {
            second = top;
            top = i;
        } else if vals[i] > vals[second] {
            second = i;
        }
    }
    // Jacobi gives each eigenvalue to rounding of the largest: a gap below that is no gap.
    if vals[top] - vals[second] <= T::lit(64.0) * T::EPS * vals[top] {
        return Err(Error::Degenerate {
            reason: "the mean rotation is not unique (eigenvalue tie in sum w q q^T)",
        });
    }
    let q = UnitQuaternion::normalize(vecs[0][top], vecs[1][top], vecs[2][top], vecs[3][top])?;
    Ok(q.into())
}

/// Largest Newton step count of [`geodesic_mean`]; it converges in 2 to 5 steps for
/// rotations spread over up to 2 rad (quadratically: the Hessian is exact).
const KARCHER_MAX_STEPS: usize = 50;

/// The geodesic (Karcher) mean (module docs): Newton on `sum w |log(M^T R_i)|^2 / 2` from the
/// chordal mean. Each step solves `(sum w H_i) d = sum w r_i` with `r_i = log(M^T R_i)` and
/// `H_i = (Jl(r_i)^-1 + Jl(r_i)^-T) / 2`, the exact Hessian of the i-th term, then `M <- M exp(d)`.
/// `NotConverged` if the step has not fallen to rounding after 50 steps (rotations spread
/// over more than a hemisphere, where the mean need not be unique).
///
/// ```
/// use pose_core::rotation::mean::geodesic_mean;
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// // About one axis the geodesic mean is the weighted mean angle: (1 * 0.2 + 3 * 1.0) / 4.
/// let r: Vec<Rotation<f64>> = [0.2, 1.0].iter().map(|a| Rotation::from_rotation_vector(&Vector3::new(*a, 0.0, 0.0)).unwrap()).collect();
/// let m = geodesic_mean(&r, Some(&[1.0, 3.0])).unwrap();
/// assert!((m.log().x - 0.8).abs() < 1e-14);
/// ```
pub fn geodesic_mean<T: Real>(rotations: &[Rotation<T>], weights: Option<&[T]>) -> Result<Rotation<T>> {
    let sw = check_inputs(rotations, weights)?;
    let mut m = chordal(rotations, weights, sw)?;
    let mut previous = T::lit(f64::INFINITY);
    for _ in 0..KARCHER_MAX_STEPS {
        let mut h = Matrix3::<T>::zeros();
        let mut g = Vector3::<T>::zeros();
        let mi = m.inverse();
        for (i, r) in rotations.iter().enumerate() {
            let w = weights.map_or(T::one(), |w| w[i] / sw);
            if w == T::zero() {
                continue;
            }
            let res = (mi * *r).log();
            // The Hessian of |log(M^T R_i)|^2 / 2 under M <- M exp(d) is the symmetric part of
            // Jl(r)^-1: 1 along r, (theta/2) cot(theta/2) across it (Manton 2004). |r| <= pi < 2 pi:
            // the inverse exists. The gradient is -Jr(r)^-1 r = -r, since [r]x r = 0.
            let j = left_jacobian_inverse(&res)?;
            h += (j + j.transpose()) * (w * T::lit(0.5));
            g += res * w;
        }
        let hs = [
            [h[(0, 0)], h[(0, 1)], h[(0, 2)]],
            [h[(1, 0)], h[(1, 1)], h[(1, 2)]],
            [h[(2, 0)], h[(2, 1)], h[(2, 2)]],
        ];
        let l = cholesky(&hs)
            .ok_or(Error::Singular { what: "Karcher mean Hessian (rotations spread beyond a hemisphere)" })?;
        let d = Vector3::from(cholesky_solve(&l, &[g.x, g.y, g.z]));
        let step = d.norm();
        if !step.finite() {
            return Err(Error::Singular { what: "Karcher mean step" });
        }
        m = m * Rotation::exp_unchecked(&d);
        // Converged when the step is at rounding (relative to one radian), or has stopped
        // shrinking once below sqrt(eps): further steps only move the result by rounding.
        if step <= T::lit(16.0) * T::EPS || (step >= previous && step <= T::EPS.fsqrt()) {
            return Ok(m);
        }
        previous = step;
    }
    Err(Error::NotConverged { what: "Karcher mean", iterations: KARCHER_MAX_STEPS })
}

/// The preconditions (module docs); the largest weight.
fn check_inputs<T: Real>(rotations: &[Rotation<T>], weights: Option<&[T]>) -> Result<T> {
    if rotations.is_empty() {
        return Err(Error::InvalidArgument { what: "rotations", reason: "at least one rotation is needed" });
    }
    if rotations.iter().any(|r| !crate::real::all_finite(r.matrix().as_slice())) {
        return Err(Error::NonFinite { what: "rotations" });
    }
    check_weights(weights, rotations.len())
}
