//! POSIT (D. DeMenthon and L. Davis, "Model-Based Object Pose in 25 Lines of Code", IJCV 1995)
//! and coplanar POSIT (D. Oberkampf, D. DeMenthon and L. Davis, "Iterative Pose Estimation
//! Using Coplanar Feature Points", CVIU 1996), the thesis' choice for its AR application
//! (thesis 1.6.4).
//!
//! With a reference point `M0`, object vectors `A_i = M_i - M0` and normalized image points
//! `(x_i, y_i)`, the scaled orthographic projection with corrections `eps_i` gives the linear
//! systems `A_i . I = x_i (1 + eps_i) - x0`, `A_i . J = y_i (1 + eps_i) - y0`; `I` and `J` are
//! the first two rows of `R` scaled by `s = 1 / Z0`. Solved in least squares by the object
//! matrix's pseudo-inverse, kept as the 3x3 inverse of `A^T A` (so no `N`-sized storage: each
//! iteration accumulates `A^T x'` afresh). New corrections `eps_i = (A_i . k) / Z0` follow from the
//! pose, until they stop changing: the pose then satisfies the full perspective model.
//!
//! For coplanar points `A^T A` has rank 2: `I = I0 + lambda u`, `J = J0 + mu u` with `u` the
//! plane's normal, and `|I| = |J|`, `I . J = 0` give two solutions `+-(lambda, mu)`, mirror
//! poses. Both branches are followed (at every later iteration each branch keeps the better of
//! its two children, as the paper prunes the tree) and both poses are returned, best first by
//! reprojection error, with the ambiguity flagged when the two errors are within a factor 2.
//!
//! Preconditions: POSIT needs at least 4 non-coplanar points, coplanar POSIT 4 coplanar points
//! not collinear; all in front of the camera. Otherwise an [`Error`].

use crate::linalg::Normalize3;
use crate::se3::{reprojection_rms, rms_or_last};
use crate::{real::all_finite, Error, Real, Result, Rotation, Se3};
use nalgebra::{Matrix3, Vector2, Vector3};

/// Iteration limit and tolerance of POSIT.
///
/// ```
/// use pose_core::posit::PositOptions;
/// let mut o = PositOptions::<f64>::default();
/// assert_eq!(o.max_iterations, 200);
/// o.max_iterations = 50; // a tighter budget for a frame loop
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct PositOptions<T> {
    /// Iterations at most.
    pub max_iterations: usize,
    /// Stop when no correction `eps_i` changes by more than this.
    pub tolerance: T,
}

impl<T: Real> Default for PositOptions<T> {
    /// 200 iterations, tolerance `eps^(3/4)` (POSIT converges linearly, at a rate of about the
    /// object's depth over its distance; a planar target near its ambiguity converges slowest).
    fn default() -> Self {
        Self { max_iterations: 200, tolerance: T::EPS.powf(T::lit(0.75)) }
    }
}

/// A POSIT pose and how the iteration ended.
///
/// ```
/// use pose_core::posit::{posit, PositOptions};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.2, -0.1, 0.3)).unwrap(), Vector3::new(0.1, -0.2, 8.0));
/// let pts: Vec<Vector3<f64>> = (0..10).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.3 * f).cos(), (0.7 * f).sin()) }).collect();
/// let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let r = posit(&pts, &m, &PositOptions::default()).unwrap();
/// assert!(r.converged && r.iterations < 200 && r.rms < 1e-9);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PositResult<T> {
    /// `camera_from_world`.
    pub pose: Se3<T>,
    /// Iterations run.
    pub iterations: usize,
    /// `true` when the corrections settled within the tolerance; `false` when the iteration
    /// limit stopped it.
    pub converged: bool,
    /// RMS reprojection error (normalized units); the type's largest value when a point is
    /// behind the camera in this pose.
    pub rms: T,
}

/// Both coplanar POSIT poses, best first.
///
/// ```
/// use pose_core::posit::{posit_coplanar, PositOptions};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, -0.2, 0.1)).unwrap(), Vector3::new(0.1, -0.1, 6.0));
/// let pts: Vec<Vector3<f64>> = (0..12).map(|i| Vector3::new((i % 4) as f64 * 0.5, (i / 4) as f64 * 0.5, 0.0)).collect();
/// let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let r = posit_coplanar(&pts, &m, &PositOptions::default()).unwrap();
/// assert!(r.solutions[0].rms <= r.solutions[1].rms); // best first
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoplanarResult<T> {
    /// The two branches' results, best (lowest reprojection error) first.
    pub solutions: [PositResult<T>; 2],
    /// The two errors are within a factor 2: the image does not tell the poses apart.
    pub ambiguous: bool,
}

fn check<T: Real>(points: &[Vector3<T>], image: &[Vector2<T>]) -> Result<()> {
    if points.len() != image.len() {
        return Err(Error::LengthMismatch { expected: points.len(), got: image.len() });
    }
    if points.len() < 4 {
        return Err(Error::TooFewPoints { needed: 4, got: points.len() });
    }
    if image.iter().any(|m| !all_finite(m.as_slice())) {
        return Err(Error::NonFinite { what: "image points" });
    }
    Ok(())
}

/// `A^T A` and the spread ratios of the object vectors.
fn object_matrix<T: Real>(points: &[Vector3<T>]) -> Result<(Matrix3<T>, [T; 3])> {
    let (_, ratios) = Normalize3::fit_with_spread(points.iter())?;
    let m0 = points[0];
    let mut ata = Matrix3::zeros();
    for p in &points[1..] {
        let a = p - m0;
        ata += a * a.transpose();
    }
    Ok((ata, ratios))
}

/// `(A^T x', A^T y')` for the corrections `eps`, given as a function of the point index.
#[inline]
fn rhs<T: Real>(
    points: &[Vector3<T>],
    image: &[Vector2<T>],
    eps: impl Fn(usize) -> T,
) -> (Vector3<T>, Vector3<T>) {
    let (m0, p0) = (points[0], image[0]);
    let (mut bx, mut by) = (Vector3::zeros(), Vector3::zeros());
    for i in 1..points.len() {
        let a = points[i] - m0;
        let e = T::one() + eps(i);
        bx += a * (image[i].x * e - p0.x);
        by += a * (image[i].y * e - p0.y);
    }
    (bx, by)
}

/// The pose from `I`, `J` (rows of `R` scaled by `1/Z0`) and the reference point's image.
fn pose_from_ij<T: Real>(i: &Vector3<T>, j: &Vector3<T>, m0: &Vector3<T>, p0: &Vector2<T>) -> Option<Se3<T>> {
    let (ni, nj) = (i.norm(), j.norm());
    if !(ni > T::zero() && nj > T::zero()) {
        return None;
    }
    let s = (ni * nj).fsqrt();
    let (r1, r2) = (i / ni, j / nj);
    let r3 = r1.cross(&r2);
    // The nearest rotation to [r1; r2; r3] (r1 and r2 need not be exactly orthogonal).
    let r = Rotation::project(&Matrix3::from_rows(&[r1.transpose(), r2.transpose(), r3.transpose()])).ok()?;
    let z0 = T::one() / s;
    let t0 = Vector3::new(p0.x * z0, p0.y * z0, z0);
    Some(Se3::new(r, t0 - r * m0))
}

/// The RMS field of a result (normalized units; the type's largest value when a point is
/// behind the camera, so that such a pose ranks last).
fn rms<T: Real>(pose: &Se3<T>, points: &[Vector3<T>], image: &[Vector2<T>]) -> T {
    rms_or_last(reprojection_rms(pose, points, image))
}

/// POSIT for at least 4 non-coplanar points and their normalized image points
/// (`m = K^-1 p`). The first point is the reference `M0`.
///
/// ```
/// use pose_core::posit::{posit, PositOptions};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.2, -0.1, 0.3)).unwrap(), Vector3::new(0.1, -0.2, 8.0));
/// let pts: Vec<Vector3<f64>> = (0..10).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.3 * f).cos(), (0.7 * f).sin()) }).collect();
/// let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let r = posit(&pts, &m, &PositOptions::default()).unwrap();
/// assert!(r.converged && r.pose.rotation.angle_to(&truth.rotation) < 1e-9);
/// ```
pub fn posit<T: Real>(
    points: &[Vector3<T>],
    image: &[Vector2<T>],
    opt: &PositOptions<T>,
) -> Result<PositResult<T>> {
    check(points, image)?;
    let (ata, [_, l2, l3]) = object_matrix(points)?;
    if l2 <= T::degeneracy_tolerance() {
        return Err(Error::Degenerate { reason: "the 3D points are collinear" });
    }
    if l3 <= T::degeneracy_tolerance() {
        return Err(Error::Degenerate { reason: "the 3D points are coplanar: use coplanar POSIT" });
    }
    // The object matrix's pseudo-inverse, (A^T A)^-1 A^T, precomputed as the 3x3 inverse.
    let ainv = ata.try_inverse().ok_or(Error::Singular { what: "POSIT object matrix" })?;
    let (m0, p0) = (points[0], image[0]);
    let mut k = Vector3::zeros();
    let mut z0 = T::one();
    let mut pose = Se3::identity();
    for it in 1..=opt.max_iterations {
        let eps = |i: usize| if it == 1 { T::zero() } else { (points[i] - m0).dot(&k) / z0 };
        let (bx, by) = rhs(points, image, eps);
        let (i_v, j_v) = (ainv * bx, ainv * by);
        let Some(p) = pose_from_ij(&i_v, &j_v, &m0, &p0) else {
            return Err(Error::Degenerate { reason: "POSIT's scaled rows vanished" });
        };
        let k_new = p.rotation.matrix().row(2).transpose();
        let z_new = (p.rotation * m0 + p.translation).z;
        if !(z_new > T::zero()) || !z_new.finite() {
            return Err(Error::Degenerate {
                reason: "POSIT diverged (the points are too close to coplanar for the non-coplanar method)",
            });
        }
        // The largest change of a correction.
        let mut change = T::zero();
        if it > 1 {
            for i in 1..points.len() {
                let a = points[i] - m0;
                change = change.max((a.dot(&k_new) / z_new - a.dot(&k) / z0).abs());
            }
        }
        pose = p;
        k = k_new;
        z0 = z_new;
        if it > 1 && change <= opt.tolerance {
            return Ok(PositResult { pose, iterations: it, converged: true, rms: rms(&pose, points, image) });
        }
    }
    Ok(PositResult { pose, iterations: opt.max_iterations, converged: false, rms: rms(&pose, points, image) })
}

/// Coplanar POSIT for at least 4 coplanar (not collinear) points: both poses, best first. See
/// the module docs.
///
/// ```
/// use pose_core::posit::{posit_coplanar, PositOptions};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.5, -0.2, 0.3)).unwrap(), Vector3::new(0.1, -0.2, 6.0));
/// let pts: Vec<Vector3<f64>> = (0..9).map(|i| Vector3::new((i % 3) as f64 - 1.0, (i / 3) as f64 - 1.0, 0.0)).collect();
/// let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let r = posit_coplanar(&pts, &m, &PositOptions::default()).unwrap();
/// assert!(r.solutions[0].pose.rotation.angle_to(&truth.rotation) < 1e-9);
/// ```
pub fn posit_coplanar<T: Real>(
    points: &[Vector3<T>],
    image: &[Vector2<T>],
    opt: &PositOptions<T>,
) -> Result<CoplanarResult<T>> {
    check(points, image)?;
    let (ata, [_, l2, l3]) = object_matrix(points)?;
    if l2 <= T::degeneracy_tolerance() {
        return Err(Error::Degenerate { reason: "the 3D points are collinear" });
    }
    if l3 > T::unit_tolerance() * T::unit_tolerance() {
        return Err(Error::Degenerate { reason: "the 3D points are not coplanar: use POSIT" });
    }
    // The pseudo-inverse on the plane and its normal u, from A^T A's eigen-decomposition.
    let eig = nalgebra::SymmetricEigen::new(ata);
    let mut idx = [0usize, 1, 2];
    idx.sort_unstable_by(|a, b| {
        eig.eigenvalues[*b].partial_cmp(&eig.eigenvalues[*a]).unwrap_or(core::cmp::Ordering::Equal)
    });
    let v = |k: usize| eig.eigenvectors.column(idx[k]).into_owned();
    let pinv =
        v(0) * v(0).transpose() / eig.eigenvalues[idx[0]] + v(1) * v(1).transpose() / eig.eigenvalues[idx[1]];
    let u = v(2);
    let (m0, p0) = (points[0], image[0]);
    // The two candidate (I, J) of a given right-hand side.
    let split = |bx: Vector3<T>, by: Vector3<T>| -> [(Vector3<T>, Vector3<T>); 2] {
        let (i0, j0) = (pinv * bx, pinv * by);
        // lambda^2 - mu^2 = |J0|^2 - |I0|^2, lambda mu = -I0 . J0: (lambda + i mu)^2 = a + i b.
        let a = j0.norm_squared() - i0.norm_squared();
        let b = T::lit(-2.0) * i0.dot(&j0);
        let rho = (a * a + b * b).fsqrt().fsqrt();
        let th = T::lit(0.5) * b.atan2(a);
        let (lam, mu) = (rho * th.cos(), rho * th.sin());
        [(i0 + u * lam, j0 + u * mu), (i0 - u * lam, j0 - u * mu)]
    };
    let (bx, by) = rhs(points, image, |_| T::zero());
    let mut out = [PositResult { pose: Se3::identity(), iterations: 0, converged: false, rms: T::zero() }; 2];
    for (branch, (i_v, j_v)) in split(bx, by).into_iter().enumerate() {
        let Some(mut pose) = pose_from_ij(&i_v, &j_v, &m0, &p0) else {
            return Err(Error::Degenerate { reason: "coplanar POSIT's scaled rows vanished" });
        };
        let mut converged = false;
        let mut its = 1;
        for it in 2..=opt.max_iterations {
            its = it;
            let k = pose.rotation.matrix().row(2).transpose();
            let z0 = (pose.rotation * m0 + pose.translation).z;
            if !(z0 > T::zero()) {
                break;
            }
            let (bx, by) = rhs(points, image, |i| (points[i] - m0).dot(&k) / z0);
            // Each branch keeps the better of its two children.
            let mut next: Option<(T, Se3<T>)> = None;
            for (ci, cj) in split(bx, by) {
                if let Some(p) = pose_from_ij(&ci, &cj, &m0, &p0) {
                    let e = rms(&p, points, image);
                    if next.as_ref().is_none_or(|(b, _)| e < *b) {
                        next = Some((e, p));
                    }
                }
            }
            let Some((_, p)) = next else { break };
            let (k2, z2) = (p.rotation.matrix().row(2).transpose(), (p.rotation * m0 + p.translation).z);
            let mut change = T::zero();
            for pt in &points[1..] {
                let a = pt - m0;
                change = change.max((a.dot(&k2) / z2 - a.dot(&k) / z0).abs());
            }
            pose = p;
            if change <= opt.tolerance {
                converged = true;
                break;
            }
        }
        out[branch] = PositResult { pose, iterations: its, converged, rms: rms(&pose, points, image) };
    }
    if out[1].rms < out[0].rms {
        out.swap(0, 1);
    }
    if reprojection_rms(&out[0].pose, points, image).is_none() {
        return Err(Error::BehindCamera { index: 0 });
    }
    let ambiguous = out[1].rms <= T::lit(2.0) * out[0].rms;
    Ok(CoplanarResult { solutions: out, ambiguous })
}
