//! Pose from a planar target (markers, checkerboards), which the non-planar DLT cannot handle.
//!
//! 1. The plane frame: the points' centroid and, unless every point already has `Z = 0`, the
//!    principal axes of their spread (the third is the plane's normal).
//! 2. The homography `H` from plane coordinates to normalized image points by the normalized
//!    DLT (`2N x 9`, streaming QR, Hartley normalization) — [`homography`].
//! 3. The two poses of the planar ambiguity by IPPE (Collins & Bartoli, "Infinitesimal Plane-
//!    based Pose Estimation", IJCV 2014): at the centroid, the image point `v` and the
//!    Jacobian `J` of `H` satisfy `J = (1/tau) [I | -v] R[:, 0..2]`; rotating the view ray of
//!    `v` onto the optical axis leaves a 2x2 block of a rotation, known up to the scale `tau`,
//!    whose completion to a rotation has exactly two solutions (the sign of the third row).
//!    Each rotation's translation is then the linear least-squares solution over all points.
//!    Both poses are exact on noise-free data; they are returned best first by reprojection
//!    error. [`pose_from_homography`] is the classic single decomposition `[r1 r2 t] ~ K^-1 H`
//!    with the SO(3) projection, used by calibration.
//!
//! Preconditions: at least 4 finite correspondences, coplanar 3D points (to
//! [`Real::unit_tolerance`] of their extent), not collinear, and a plane that is not seen
//! edge-on (the image points must not be collinear).

use crate::linalg::{symmetric_eigen, Normalize2, Normalize3, NullVector, StreamingQr};
use crate::rotation::so3::Rotation;
use crate::se3::{reprojection_rms_pairs, rms_or_last};
use crate::{real::all_finite, Error, Real, Result, Se3};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

/// Minimum number of correspondences of a homography.
pub const PLANAR_MIN_POINTS: usize = 4;

/// One candidate pose of the planar ambiguity.
///
/// ```
/// use pose_core::planar::planar_pose;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.1)).unwrap(), Vector3::new(0.1, -0.1, 4.0));
/// let pts: Vec<Vector3<f64>> = (0..9).map(|i| Vector3::new((i % 3) as f64 * 0.5, (i / 3) as f64 * 0.5, 0.0)).collect();
/// let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let c = planar_pose(&pts, &m).unwrap();
/// assert!(c[0].rms <= c[1].rms && c[0].pose.rotation.angle_to(&truth.rotation) < 1e-9);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarCandidate<T> {
    /// `camera_from_world`.
    pub pose: Se3<T>,
    /// RMS reprojection error in normalized image units (multiply by the focal length for
    /// pixels); the type's largest value when a point is behind the camera in this pose.
    pub rms: T,
}

/// The homography `H` (normalized so that `|H| = 1` and `H[2][2] >= 0`) with
/// `image ~ H [plane; 1]`, from at least 4 correspondences by the normalized DLT.
///
/// ```
/// use pose_core::planar::homography;
/// use nalgebra::{Matrix3, Vector2};
/// let h = Matrix3::new(1.0, 0.2, 0.1, -0.1, 0.9, 0.3, 0.01, 0.02, 1.0);
/// let plane = [Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0), Vector2::new(1.0, 1.0), Vector2::new(0.0, 1.0), Vector2::new(0.5, 0.3)];
/// let image: Vec<_> = plane.iter().map(|u| { let p = h * u.push(1.0); Vector2::new(p.x / p.z, p.y / p.z) }).collect();
/// let est = homography(&plane, &image).unwrap();
/// assert!((est / est[(2, 2)] - h).amax() < 1e-12);
/// ```
pub fn homography<T: Real>(plane: &[Vector2<T>], image: &[Vector2<T>]) -> Result<Matrix3<T>> {
    if plane.len() != image.len() {
        return Err(Error::LengthMismatch { expected: plane.len(), got: image.len() });
    }
    homography_unit(plane.iter().copied().zip(image.iter().copied()))
}

/// [`homography`] over the pairs marked in `mask` (RANSAC's consensus set), without copying.
pub(crate) fn homography_masked<T: Real>(
    plane: &[Vector2<T>],
    image: &[Vector2<T>],
    mask: &[bool],
) -> Result<Matrix3<T>> {
    homography_unit(
        plane.iter().copied().zip(image.iter().copied()).zip(mask).filter(|(_, m)| **m).map(|(p, _)| p),
    )
}

/// [`homography`] of (plane point, image point) pairs: at least four, scaled to `|H| = 1`
/// with `H[2][2] >= 0`.
fn homography_unit<T: Real, I: Iterator<Item = (Vector2<T>, Vector2<T>)> + Clone>(
    pairs: I,
) -> Result<Matrix3<T>> {
    let count = pairs.clone().count();
    if count < PLANAR_MIN_POINTS {
        return Err(Error::TooFewPoints { needed: PLANAR_MIN_POINTS, got: count });
    }
    if pairs.clone().any(|(u, _)| !all_finite(u.as_slice())) {
        return Err(Error::NonFinite { what: "plane points" });
    }
    let h = homography_from_pairs(pairs)?;
    let n = h.norm_squared().fsqrt();
    if !all_finite(h.as_slice()) || !(n > T::zero()) {
        return Err(Error::Degenerate { reason: "the homography is singular" });
    }
    Ok(if h[(2, 2)] < T::zero() { -h / n } else { h / n })
}

/// The classic decomposition of a homography from the plane `Z = 0` to normalized image
/// coordinates (i.e. `K^-1 H` for a pixel homography): `[r1 r2 t] = lambda H` with
/// `lambda = 2 / (|h1| + |h2|)`, the sign making `t_z > 0`, `r3 = r1 x r2`, and `[r1 r2 r3]`
/// projected onto SO(3) (patent). Returns `camera_from_plane`.
///
/// ```
/// use pose_core::planar::pose_from_homography;
/// use nalgebra::Matrix3;
/// // Camera 4 units in front of the plane, looking at it head on.
/// let h = Matrix3::new(1.0_f64, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 4.0) * -0.5;
/// let pose = pose_from_homography(&h).unwrap();
/// assert!((pose.translation.z - 4.0).abs() < 1e-12 && pose.rotation.angle() < 1e-12);
/// ```
pub fn pose_from_homography<T: Real>(h: &Matrix3<T>) -> Result<Se3<T>> {
    if !all_finite(h.as_slice()) {
        return Err(Error::NonFinite { what: "homography" });
    }
    let (h1, h2, h3) = (h.column(0).into_owned(), h.column(1).into_owned(), h.column(2).into_owned());
    let d = h1.norm_squared().fsqrt() + h2.norm_squared().fsqrt();
    if !(d > T::zero()) {
        return Err(Error::Degenerate { reason: "the homography is singular" });
    }
    let mut lambda = T::lit(2.0) / d;
    if h3.z < T::zero() {
        lambda = -lambda;
    }
    let (r1, r2) = (h1 * lambda, h2 * lambda);
    let r = Matrix3::from_columns(&[r1, r2, r1.cross(&r2)]);
    Ok(Se3::new(Rotation::project(&r)?, h3 * lambda))
}

/// The frame of the target's plane: `X_plane = F (X_world - c)`, `F` a rotation whose third
/// row is the plane normal.
struct PlaneFrame<T> {
    c: Vector3<T>,
    f: Matrix3<T>,
}

fn plane_frame<'a, T: Real, I: Iterator<Item = &'a Vector3<T>> + Clone>(points: I) -> Result<PlaneFrame<T>> {
    // The covariance (up to scale) comes with the centroid: no third pass over the points.
    let (norm, cov) = Normalize3::fit_with_covariance(points.clone())?;
    let c = norm.c;
    // A clearly non-coplanar set is rejected without a decomposition (RANSAC asks this of
    // every consensus set): `l3 / l1 >= 2 det / tr^3` for the eigenvalues `l1 >= l2 >= l3 >= 0`
    // (`l1 <= tr`, `l2 <= tr / 2`), against twice the threshold below; the decomposition
    // decides the rest.
    // On the covariance scaled to a unit trace (huge and tiny coordinates alike).
    let tol = T::unit_tolerance();
    let k = cov / cov.trace();
    if T::lit(2.0) * k.determinant() > T::lit(4.0) * tol * tol {
        return Err(Error::Degenerate { reason: NOT_COPLANAR });
    }
    if points.clone().all(|p| p.z == T::zero()) {
        // The contract's Z = 0 targets: keep the world axes, so no rounding enters.
        if thin_spread(&cov.fixed_view::<2, 2>(0, 0).into_owned()) {
            return Err(Error::Degenerate { reason: "the 3D points are collinear" });
        }
        return Ok(PlaneFrame { c, f: Matrix3::identity() });
    }
    // Jacobi (linalg's, small in code: nalgebra's SymmetricEigen was 3 KB of the firmware).
    let rows = [
        [k[(0, 0)], k[(0, 1)], k[(0, 2)]],
        [k[(1, 0)], k[(1, 1)], k[(1, 2)]],
        [k[(2, 0)], k[(2, 1)], k[(2, 2)]],
    ];
    let (values, vectors) = symmetric_eigen(&rows)
        .ok_or(Error::Singular { what: "eigen-decomposition of the 3D points' spread" })?;
    let mut idx = [0usize, 1, 2];
    idx.sort_unstable_by(|a, b| values[*b].partial_cmp(&values[*a]).unwrap_or(core::cmp::Ordering::Equal));
    let l = [values[idx[0]], values[idx[1]], values[idx[2]]];
    if l[1] <= T::degeneracy_tolerance() * l[0] {
        return Err(Error::Degenerate { reason: "the 3D points are collinear" });
    }
    // Coplanar to unit_tolerance of the extent: RMS thickness over RMS extent.
    if l[2].abs().fsqrt() > tol * l[0].fsqrt() {
        return Err(Error::Degenerate { reason: NOT_COPLANAR });
    }
    let column = |k: usize| Vector3::new(vectors[0][k], vectors[1][k], vectors[2][k]);
    let (e1, e2) = (column(idx[0]), column(idx[1]));
    let n = e1.cross(&e2);
    Ok(PlaneFrame { c, f: Matrix3::from_rows(&[e1.transpose(), e2.transpose(), n.transpose()]) })
}

/// Whether a 2x2 spread (a symmetric positive semi-definite matrix) is thin: its smaller
/// eigenvalue at most [`Real::degeneracy_tolerance`] of its larger. In closed form (the smaller
/// as `det / larger`), accurate to about `eps` times the larger, as an iterative
/// decomposition is.
fn thin_spread<T: Real>(cov: &Matrix2<T>) -> bool {
    let (a, b, c) = (cov[(0, 0)], cov[(0, 1)], cov[(1, 1)]);
    let hi = T::lit(0.5) * (a + c + ((a - c) * (a - c) + T::lit(4.0) * b * b).fsqrt());
    let lo = (a * c - b * b) / hi;
    !(hi > T::zero()) || !(lo > T::degeneracy_tolerance() * hi)
}

/// Whether points that span at least a line lie on one plane (to
/// [`Real::degeneracy_tolerance`] of their spread), which decides between the planar and the
/// non-planar solvers; collinear or non-finite points are an error.
pub(crate) fn is_planar<T: Real>(points: &[Vector3<T>]) -> Result<bool> {
    planar_from(Normalize3::fit_with_spread(points.iter())?.1)
}

/// [`is_planar`], writing the points as the solver's columns into `out` (`3 N`) in its pass.
#[cfg(feature = "alloc")]
pub(crate) fn is_planar_columns<T: Real>(points: &[Vector3<T>], out: &mut [T]) -> Result<bool> {
    planar_from(Normalize3::fit_with_spread_columns(points, out)?.1)
}

#[inline(always)]
fn planar_from<T: Real>([_, l2, l3]: [T; 3]) -> Result<bool> {
    if l2 <= T::degeneracy_tolerance() {
        return Err(Error::Degenerate { reason: "the 3D points are collinear" });
    }
    Ok(l3 <= T::degeneracy_tolerance())
}

const NOT_COPLANAR: &str = "the 3D points are not coplanar: use a non-planar solver";

/// Least-squares translation for a known rotation: the two rows
/// `[1 0 -x; 0 1 -y] (R X + t) = 0` per point, as 3x3 normal equations.
pub(crate) fn translation_for<T: Real, I: Iterator<Item = (Vector3<T>, Vector2<T>)>>(
    r: &Matrix3<T>,
    pairs: I,
) -> Result<Vector3<T>> {
    let mut a = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for (x, m) in pairs {
        let (z, o) = (T::zero(), T::one());
        // C^T C for C = [[1, 0, -mx], [0, 1, -my]].
        let ctc = Matrix3::new(o, z, -m.x, z, o, -m.y, -m.x, -m.y, m.x * m.x + m.y * m.y);
        a += ctc;
        b -= ctc * (r * x);
    }
    a.cholesky().map(|c| c.solve(&b)).ok_or(Error::Singular { what: "translation of the planar pose" })
}

/// Both poses of the planar ambiguity (IPPE), best first, from coplanar 3D points and their
/// normalized image points `m = K^-1 p`. See the module docs.
///
/// No buffer is needed: plane coordinates are recomputed in each pass over the points.
///
/// ```
/// use pose_core::planar::planar_pose;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, -0.2, 0.1)).unwrap(),
///                      Vector3::new(0.1, 0.2, 3.0));
/// let pts: Vec<Vector3<f64>> = (0..12).map(|i| Vector3::new((i % 4) as f64 * 0.2, (i / 4) as f64 * 0.2, 0.0)).collect();
/// let m: Vec<Vector2<f64>> = pts.iter().map(|x| { let c = truth * x; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let [best, other] = planar_pose(&pts, &m).unwrap();
/// assert!(best.pose.rotation.angle_to(&truth.rotation) < 1e-10);
/// assert!(best.rms < 1e-12 && other.rms >= best.rms);
/// ```
pub fn planar_pose<T: Real>(
    points3d: &[Vector3<T>],
    normalized: &[Vector2<T>],
) -> Result<[PlanarCandidate<T>; 2]> {
    if points3d.len() != normalized.len() {
        return Err(Error::LengthMismatch { expected: points3d.len(), got: normalized.len() });
    }
    planar_pose_pairs(points3d.iter().zip(normalized))
}

/// [`planar_pose`] over the pairs marked in `mask` (RANSAC's consensus set), without copying.
pub(crate) fn planar_pose_masked<T: Real>(
    points3d: &[Vector3<T>],
    normalized: &[Vector2<T>],
    mask: &[bool],
) -> Result<[PlanarCandidate<T>; 2]> {
    planar_pose_pairs(points3d.iter().zip(normalized).zip(mask).filter(|(_, m)| **m).map(|(p, _)| p))
}

/// [`planar_pose`] of (3D point, normalized image point) pairs given by an iterator.
fn planar_pose_pairs<'a, T: Real, I>(pairs: I) -> Result<[PlanarCandidate<T>; 2]>
where
    I: Iterator<Item = (&'a Vector3<T>, &'a Vector2<T>)> + Clone,
{
    let count = pairs.clone().count();
    if count < PLANAR_MIN_POINTS {
        return Err(Error::TooFewPoints { needed: PLANAR_MIN_POINTS, got: count });
    }
    let images = pairs.clone().map(|(_, m)| m);
    if images.clone().any(|m| !all_finite(m.as_slice())) {
        return Err(Error::NonFinite { what: "image points" });
    }
    let frame = plane_frame(pairs.clone().map(|(p, _)| p))?;
    // An edge-on plane projects to a line.
    {
        let nm = Normalize2::fit_iter(images.clone())?;
        let mut cov = Matrix2::zeros();
        for m in images {
            let q = nm.apply(m);
            cov += q * q.transpose();
        }
        if thin_spread(&cov) {
            return Err(Error::Degenerate {
                reason: "the image points are collinear (the plane is seen edge-on)",
            });
        }
    }
    let to_plane = |p: &Vector3<T>| frame.f * (p - frame.c);
    let h = homography_from_pairs(pairs.clone().map(|(p, m)| (to_plane(p).xy(), *m)))?;
    let rots = ippe_rotations(&h)?;
    let mut out = [PlanarCandidate { pose: Se3::identity(), rms: T::zero() }; 2];
    let mut in_front = [false; 2];
    for (k, r) in rots.iter().enumerate() {
        // Translation in the plane frame, with plane points [u; 0].
        let plane_pairs = pairs.clone().map(|(p, m)| {
            let x = to_plane(p);
            (Vector3::new(x.x, x.y, T::zero()), *m)
        });
        let t = translation_for(r, plane_pairs)?;
        // camera = R F (X - c) + t.
        let rw = r * frame.f;
        let pose = Se3::new(Rotation::project(&rw)?, t - rw * frame.c);
        let rms = reprojection_rms_pairs(&pose, pairs.clone());
        in_front[k] = rms.is_some();
        out[k] = PlanarCandidate { pose, rms: rms_or_last(rms) };
    }
    best_first(out, in_front)
}

/// The two poses of the ambiguity best first; an error when even the better one leaves a point
/// behind the camera (`in_front` says which do not).
pub(crate) fn best_first<T: Real>(
    mut out: [PlanarCandidate<T>; 2],
    mut in_front: [bool; 2],
) -> Result<[PlanarCandidate<T>; 2]> {
    if out[1].rms < out[0].rms {
        out.swap(0, 1);
        in_front.swap(0, 1);
    }
    if !in_front[0] {
        return Err(Error::BehindCamera { index: 0 });
    }
    Ok(out)
}

/// The homography of (plane point, image point) pairs given by an iterator (no buffer), up
/// to scale; the image points are checked for finiteness here.
fn homography_from_pairs<T: Real, I: Iterator<Item = (Vector2<T>, Vector2<T>)> + Clone>(
    pairs: I,
) -> Result<Matrix3<T>> {
    // Normalization of the plane coordinates, computed in one pass over the iterator.
    let mut c = Vector2::zeros();
    let mut count = 0usize;
    for (u, _) in pairs.clone() {
        c += u;
        count += 1;
    }
    let n = T::from_count(count);
    c /= n;
    let mut m = T::zero();
    for (u, _) in pairs.clone() {
        m = m.max((u - c).amax());
    }
    if !(m > T::zero()) {
        return Err(Error::Degenerate { reason: "all 3D points are equal" });
    }
    let mut ms = T::zero();
    for (u, _) in pairs.clone() {
        ms += ((u - c) / m).norm_squared();
    }
    let nu = Normalize2 { c, s: T::lit(2.0).fsqrt() / ((ms / n).fsqrt() * m) };
    let nm = Normalize2::fit_iter(pairs.clone().map(|(_, m)| m))?;
    // f64: the normal equations from four 3x3 moment sums (about 30 multiply-adds a point,
    // against about 1,600 instructions a point for folding the two rows into the 9x9 QR: 56 %
    // of the planar solve at N = 10,000), as the patent's T1 does (dlt.rs); the smallest
    // eigenvector by inverse iteration, and the QR below when it does not settle (a
    // near-degenerate system, whose rank the SVD then decides). f32 keeps the QR.
    let fast = if crate::dlt::normal_equations_ok::<T>() {
        crate::linalg::smallest_eigenvector(&homography_normal_matrix(pairs.clone(), &nu, &nm))
    } else {
        None
    };
    let h = match fast {
        Some(h) => h,
        None => homography_qr(pairs, &nu, &nm)?,
    };
    let h = nm.inverse_matrix() * Matrix3::from_row_slice(&h) * nu.matrix();
    if !all_finite(h.as_slice()) {
        return Err(Error::Degenerate { reason: "the homography is singular" });
    }
    Ok(h)
}

/// The homography's DLT null vector by the streaming QR (f32, and f64's fallback), the
/// reference the normal equations are tested against.
fn homography_qr<T: Real, I: Iterator<Item = (Vector2<T>, Vector2<T>)>>(
    pairs: I,
    nu: &Normalize2<T>,
    nm: &Normalize2<T>,
) -> Result<[T; 9]> {
    let mut qr = StreamingQr::<T, 9>::new();
    let (z, o) = (T::zero(), T::one());
    for (u, mm) in pairs {
        let u = nu.apply(&u);
        let mm = nm.apply(&mm);
        qr.add_row(&[u.x, u.y, o, z, z, z, -mm.x * u.x, -mm.x * u.y, -mm.x]);
        qr.add_row(&[z, z, z, u.x, u.y, o, -mm.y * u.x, -mm.y * u.y, -mm.y]);
    }
    let (h, ratio) = qr.null_vector()?;
    if ratio <= T::degeneracy_tolerance() {
        return Err(Error::Degenerate { reason: "the correspondences do not determine the homography" });
    }
    let mut out = [T::zero(); 9];
    out.copy_from_slice(h.as_slice());
    Ok(out)
}

/// `A^T A` of the homography's DLT rows `[u^T, 0, -x u^T]`, `[0, u^T, -y u^T]` (normalized
/// plane point `u = (X, Y, 1)`, image point `(x, y)`), from its 3x3 blocks: `S = sum u u^T` on
/// the first two diagonal blocks, `-sum x u u^T` and `-sum y u u^T` against the third, and
/// `sum (x^2 + y^2) u u^T` on it.
fn homography_normal_matrix<T: Real, I: Iterator<Item = (Vector2<T>, Vector2<T>)>>(
    pairs: I,
    nu: &Normalize2<T>,
    nm: &Normalize2<T>,
) -> crate::linalg::Sym<T, 9> {
    // The six distinct entries of u u^T, weighted by 1, x, y and x^2 + y^2.
    let mut acc = [[T::zero(); 6]; 4];
    for (u, mm) in pairs {
        let u = nu.apply(&u);
        let m = nm.apply(&mm);
        let uu = [u.x * u.x, u.x * u.y, u.x, u.y * u.y, u.y, T::one()];
        let w = [T::one(), m.x, m.y, m.x * m.x + m.y * m.y];
        for (a, wk) in acc.iter_mut().zip(w) {
            for (e, v) in a.iter_mut().zip(uu) {
                *e += wk * v;
            }
        }
    }
    let block = |k: usize| {
        let a = &acc[k];
        [[a[0], a[1], a[2]], [a[1], a[3], a[4]], [a[2], a[4], a[5]]]
    };
    let (s, sx, sy, sr) = (block(0), block(1), block(2), block(3));
    let mut out = [[T::zero(); 9]; 9];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = s[i][j];
            out[3 + i][3 + j] = s[i][j];
            out[i][6 + j] = -sx[i][j];
            out[6 + j][i] = -sx[i][j];
            out[3 + i][6 + j] = -sy[i][j];
            out[6 + j][3 + i] = -sy[i][j];
            out[6 + i][6 + j] = sr[i][j];
        }
    }
    out
}

/// IPPE's two rotations (`camera_from_plane`) from the homography at the plane origin.
pub(crate) fn ippe_rotations<T: Real>(h: &Matrix3<T>) -> Result<[Matrix3<T>; 2]> {
    let h33 = h[(2, 2)];
    if !(h33.abs() > T::EPS * h.amax()) {
        return Err(Error::Degenerate { reason: "the plane's centroid is not in front of the camera" });
    }
    let v = Vector2::new(h[(0, 2)] / h33, h[(1, 2)] / h33);
    let j = Matrix2::new(
        (h[(0, 0)] - v.x * h[(2, 0)]) / h33,
        (h[(0, 1)] - v.x * h[(2, 1)]) / h33,
        (h[(1, 0)] - v.y * h[(2, 0)]) / h33,
        (h[(1, 1)] - v.y * h[(2, 1)]) / h33,
    );
    // Rv: the rotation taking z onto the view ray of v (about z x ray).
    let ray = Vector3::new(v.x, v.y, T::one()).normalize();
    let axis = Vector3::new(-ray.y, ray.x, T::zero());
    let s = axis.norm_squared().fsqrt();
    let rv =
        if s > T::zero() { Rotation::from_axis_angle(&axis, s.atan2(ray.z))? } else { Rotation::identity() };
    let rvm = rv.matrix();
    // B = ([I | -v] Rv)[:, 0..2].
    let b = Matrix2::new(
        rvm[(0, 0)] - v.x * rvm[(2, 0)],
        rvm[(0, 1)] - v.x * rvm[(2, 1)],
        rvm[(1, 0)] - v.y * rvm[(2, 0)],
        rvm[(1, 1)] - v.y * rvm[(2, 1)],
    );
    let a = b.try_inverse().ok_or(Error::Singular { what: "IPPE view-ray matrix" })? * j;
    // gamma = largest singular value of A.
    let ata = a.transpose() * a;
    let (p, q, r) = (ata[(0, 0)], ata[(0, 1)], ata[(1, 1)]);
    let gamma2 = T::lit(0.5) * (p + r + ((p - r) * (p - r) + T::lit(4.0) * q * q).fsqrt());
    if !(gamma2 > T::zero()) {
        return Err(Error::Degenerate { reason: "the homography's Jacobian is zero" });
    }
    let rt = a / gamma2.fsqrt();
    let b1 = (T::one() - rt[(0, 0)] * rt[(0, 0)] - rt[(1, 0)] * rt[(1, 0)]).max(T::zero()).fsqrt();
    let mut b2 = (T::one() - rt[(0, 1)] * rt[(0, 1)] - rt[(1, 1)] * rt[(1, 1)]).max(T::zero()).fsqrt();
    if rt[(0, 0)] * rt[(0, 1)] + rt[(1, 0)] * rt[(1, 1)] > T::zero() {
        b2 = -b2;
    }
    let mut out = [Matrix3::zeros(); 2];
    for (k, sign) in [T::one(), -T::one()].into_iter().enumerate() {
        let c1 = Vector3::new(rt[(0, 0)], rt[(1, 0)], sign * b1);
        let c2 = Vector3::new(rt[(0, 1)], rt[(1, 1)], sign * b2);
        let rp = Matrix3::from_columns(&[c1, c2, c1.cross(&c2)]);
        out[k] = rvm * rp;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::rng::Rng;
    use std::vec::Vec;

    /// The coplanarity test's threshold, `unit_tolerance` of RMS thickness over RMS extent, on
    /// both of its paths (the determinant's early rejection, from about four times the
    /// threshold here; the decomposition below that): a tilted 5 x 5 grid whose points
    /// alternate `+-h` off the plane.
    fn coplanarity_threshold<T: Real>() {
        let tol = T::unit_tolerance();
        let grid: Vec<Vector3<T>> = (0..25)
            .map(|i| {
                Vector3::new(
                    T::from_count(i % 5) - T::lit(2.0),
                    T::from_count(i / 5) - T::lit(2.0),
                    T::zero(),
                )
            })
            .collect();
        let sd = T::lit(2.0).fsqrt(); // RMS of -2..2 along each axis
        let tilt =
            Rotation::from_rotation_vector(&Vector3::new(T::lit(0.4), T::lit(-0.3), T::lit(0.2))).unwrap();
        let pose = Se3::new(
            Rotation::from_rotation_vector(&Vector3::new(T::lit(0.1), T::lit(0.2), T::zero())).unwrap(),
            Vector3::new(T::zero(), T::zero(), T::lit(12.0)),
        );
        for (ratio, coplanar) in [(0.5, true), (1.5, false), (3.0, false), (30.0, false)] {
            let h = T::lit(ratio) * tol * sd;
            let pts: Vec<Vector3<T>> = grid
                .iter()
                .enumerate()
                .map(|(i, g)| tilt * Vector3::new(g.x, g.y, if i % 2 == 0 { h } else { -h }))
                .collect();
            let m: Vec<Vector2<T>> = pts
                .iter()
                .map(|p| {
                    let c = pose * p;
                    Vector2::new(c.x / c.z, c.y / c.z)
                })
                .collect();
            let r = planar_pose(&pts, &m);
            match (coplanar, r) {
                (true, Ok(c)) => {
                    assert!(c[0].pose.rotation.angle_to(&pose.rotation) < T::lit(10.0) * tol, "{}", T::NAME)
                }
                (false, Err(Error::Degenerate { reason })) => assert_eq!(reason, NOT_COPLANAR, "{}", T::NAME),
                (_, r) => panic!("{} thickness {ratio} x tolerance: {r:?}", T::NAME),
            }
        }
    }

    #[test]
    fn coplanarity_threshold_f64_and_f32() {
        coplanarity_threshold::<f64>();
        coplanarity_threshold::<f32>();
    }

    /// The normal-equation homography (f64's fast path) against the QR reference on noisy
    /// scenes: the same null vector to the conditioning of the normal matrix.
    #[test]
    fn homography_normal_equations_match_the_qr() {
        let mut rng = Rng::new(11);
        let mut fast_used = 0;
        for n in [4usize, 5, 10, 100, 1000] {
            for _ in 0..20 {
                let plane: Vec<Vector2<f64>> =
                    (0..n).map(|_| Vector2::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))).collect();
                let h = Matrix3::<f64>::new(0.9, 0.1, 0.2, -0.1, 1.1, -0.3, 0.05, -0.02, 1.0);
                let image: Vec<Vector2<f64>> = plane
                    .iter()
                    .map(|p| {
                        let q = h * Vector3::new(p.x, p.y, 1.0);
                        Vector2::new(q.x / q.z + rng.range(-1e-3, 1e-3), q.y / q.z + rng.range(-1e-3, 1e-3))
                    })
                    .collect();
                let nu = Normalize2::fit(&plane).unwrap();
                let nm = Normalize2::fit(&image).unwrap();
                let pairs = plane.iter().copied().zip(image.iter().copied());
                let qr = homography_qr(pairs.clone(), &nu, &nm).unwrap();
                let Some(fast) =
                    crate::linalg::smallest_eigenvector(&homography_normal_matrix(pairs, &nu, &nm))
                else {
                    continue; // the caller falls back to the QR
                };
                fast_used += 1;
                let sign = if (0..9).map(|i| qr[i] * fast[i]).sum::<f64>() < 0.0 { -1.0 } else { 1.0 };
                let d = (0..9).map(|i| (qr[i] - sign * fast[i]).abs()).fold(0.0, f64::max);
                assert!(d < 1e-9, "N = {n}: {d}");
            }
        }
        assert!(fast_used >= 95, "the fast path settled in {fast_used} of 100 scenes");
    }
}
