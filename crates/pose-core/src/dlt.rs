//! The Direct Linear Transform (thesis 1.6.1) and the patent's calibrated linear pose.
//!
//! - [`dlt_projection`]: the 3x4 projection `P` (11 degrees of freedom) from `N >= 6` pixel
//!   correspondences, each giving the two rows of the thesis' `A h = 0`; Hartley normalization
//!   of both point sets; `h` is the right singular vector of `A`'s smallest singular value,
//!   found without an allocator: in f64 by inverse iteration on the normal matrix `A^T A`,
//!   assembled from six 4x4 moment matrices of the points in one pass, in f32 (and where that
//!   does not settle) from a streaming QR of the `2N x 12` matrix and its SVD. `T1` below takes
//!   the normal equations in f32 too: it only starts the refinement.
//! - [`decompose_projection`]: `P = K [R | t]` by an RQ decomposition, `K` with positive
//!   diagonal and `K[2][2] = 1`, `det R = +1`. [`extrinsics_from_projection`] is the thesis'
//!   `E = K^-1 P` when `K` is known.
//! - [`linear_pose`]: the patent's initial estimate `T1` from normalized points `m_i = K^-1 p_i`:
//!   `m_i x L P_i = 0` (three rows per point, patent fig. 11) for `L = [A | b]`, normalized as
//!   the patent says (3D: mean 0, deviation `sqrt(3)`; 2D: mean 0, deviation `sqrt(2)`), `A`
//!   projected onto SO(3) by SVD with the determinant fix, the scale of `L` from `A`'s
//!   singular values and its sign from the points' depths (they must lie in front).
//!
//! Preconditions: at least 6 finite correspondences whose 3D points are neither collinear nor
//! coplanar (coplanar targets need [`crate::planar`]); otherwise an [`Error`].

use crate::camera::Intrinsics;
use crate::linalg::{Normalize2, Normalize3, NullVector, StreamingQr};
use crate::rotation::so3::Rotation;
use crate::{real::all_finite, Error, Real, Result, Se3};
use nalgebra::{Matrix3, Matrix3x4, Vector2, Vector3};

/// Minimum number of correspondences of the DLT (11 degrees of freedom, 2 equations each).
pub const DLT_MIN_POINTS: usize = 6;

/// Checks counts, lengths and finiteness, fits the 3D normalization and rejects collinear and
/// coplanar point sets; only every `step`-th point is used.
fn check_scene<T: Real, const D: usize>(
    points3d: &[Vector3<T>],
    points2d: &[nalgebra::SVector<T, D>],
    step: usize,
) -> Result<Normalize3<T>> {
    if points3d.len() != points2d.len() {
        return Err(Error::LengthMismatch { expected: points3d.len(), got: points2d.len() });
    }
    let used = points3d.len().div_ceil(step);
    if used < DLT_MIN_POINTS {
        return Err(Error::TooFewPoints { needed: DLT_MIN_POINTS, got: used });
    }
    if points2d.iter().step_by(step).any(|p| !all_finite(p.as_slice())) {
        return Err(Error::NonFinite { what: "image points" });
    }
    let (n3, [_, l2, l3]) = Normalize3::fit_with_spread(points3d.iter().step_by(step))?;
    if l2 <= T::degeneracy_tolerance() {
        return Err(Error::Degenerate { reason: "the 3D points are collinear" });
    }
    if l3 <= T::degeneracy_tolerance() {
        return Err(Error::Degenerate {
            reason: "the 3D points are coplanar: the DLT needs 3D structure; use the planar solver",
        });
    }
    Ok(n3)
}

/// The six 4x4 moment matrices of the normalized correspondences, `sum S`, `sum x S`,
/// `sum y S`, `sum x^2 S`, `sum y^2 S`, `sum x y S` with `S = X X^T` (`X = [X; 1]`): every
/// entry of the linear systems' normal equations is one of them (about 70 multiply-adds per
/// point, against about 500 for folding the rows into a QR factor).
#[derive(Clone, Copy)]
struct Moments<T> {
    m: [[[T; 4]; 4]; 6],
}

/// The entries `(a, b)`, `a <= b`, of `S = X X^T` that the moments keep.
const S_ENTRIES: [(usize, usize); 10] =
    [(0, 0), (0, 1), (0, 2), (0, 3), (1, 1), (1, 2), (1, 3), (2, 2), (2, 3), (3, 3)];

impl<T: Real> Moments<T> {
    fn accumulate<'a>(
        pts: impl Iterator<Item = (&'a Vector3<T>, &'a Vector2<T>)>,
        n3: &Normalize3<T>,
        n2: &Normalize2<T>,
    ) -> Self {
        // The 6 x 10 sums in one flat array, the ten entries of `S` contiguous: straight-line
        // code that the compiler pairs into vector operations (the 4 x 4 upper-triangle loops
        // did not: 27 k instructions at N = 100).
        let mut acc = [[T::zero(); 10]; 6];
        for (x3, x2) in pts {
            let h = homogeneous(&n3.apply(x3));
            let v = n2.apply(x2);
            let w = [T::one(), v.x, v.y, v.x * v.x, v.y * v.y, v.x * v.y];
            let sv: [T; 10] = core::array::from_fn(|j| h[S_ENTRIES[j].0] * h[S_ENTRIES[j].1]);
            for (ak, wk) in acc.iter_mut().zip(&w) {
                for (a, sj) in ak.iter_mut().zip(&sv) {
                    *a += *wk * *sj;
                }
            }
        }
        let mut m = [[[T::zero(); 4]; 4]; 6];
        for (mk, ak) in m.iter_mut().zip(&acc) {
            for (t, (a, b)) in ak.iter().zip(&S_ENTRIES) {
                mk[*a][*b] = *t;
                mk[*b][*a] = *t;
            }
        }
        Self { m }
    }

    /// The 12x12 normal matrix from its 4x4 blocks: `blocks[a][b]` lists `(moment, sign)`.
    fn normal_matrix(&self, blocks: &[[&[(usize, i8)]; 3]; 3]) -> crate::linalg::Sym<T, 12> {
        let mut out = [[T::zero(); 12]; 12];
        for (a, brow) in blocks.iter().enumerate() {
            for (b, terms) in brow.iter().enumerate() {
                for &(k, sign) in terms.iter() {
                    let sg = if sign < 0 { -T::one() } else { T::one() };
                    for c in 0..4 {
                        for d in 0..4 {
                            out[4 * a + c][4 * b + d] += sg * self.m[k][c][d];
                        }
                    }
                }
            }
        }
        out
    }
}

// Moment indices.
const S0: usize = 0;
const SX: usize = 1;
const SY: usize = 2;
const SXX: usize = 3;
const SYY: usize = 4;
const SXY: usize = 5;

/// The patent's three rows per point (fig. 11) as normal-matrix blocks.
const PATENT_BLOCKS: [[&[(usize, i8)]; 3]; 3] = [
    [&[(S0, 1), (SYY, 1)], &[(SXY, -1)], &[(SX, -1)]],
    [&[(SXY, -1)], &[(S0, 1), (SXX, 1)], &[(SY, -1)]],
    [&[(SX, -1)], &[(SY, -1)], &[(SXX, 1), (SYY, 1)]],
];
/// The thesis' two rows per point (1.6.1) as normal-matrix blocks.
const THESIS_BLOCKS: [[&[(usize, i8)]; 3]; 3] = [
    [&[(S0, 1)], &[], &[(SX, -1)]],
    [&[], &[(S0, 1)], &[(SY, -1)]],
    [&[(SX, -1)], &[(SY, -1)], &[(SXX, 1), (SYY, 1)]],
];

/// Whether this scalar type may use the normal equations of the planar homography and EPnP:
/// f64 only. After Hartley normalization `cond(A)` is about 1e2 on real scenes, so forming
/// `A^T A` costs at most `cond^2 eps`, about 1e-12, in f64; in f32 about 1e-3, so there f32
/// keeps its factorizations (docs/numerics.md). `T1` takes the normal equations in
/// every type (`solve_system`).
pub(crate) fn normal_equations_ok<T: Real>() -> bool {
    T::EPS < T::lit(1e-10)
}

/// The homogeneous least-squares solution of the system whose rows `rows` writes, with the
/// normal-equation shortcut where the type allows it, or in any type for a `start` (a
/// solution that only starts a refinement); `Err` for degenerate systems.
fn solve_system<'a, T: Real>(
    pairs: impl Iterator<Item = (&'a Vector3<T>, &'a Vector2<T>)> + Clone,
    n3: &Normalize3<T>,
    n2: &Normalize2<T>,
    blocks: &[[&[(usize, i8)]; 3]; 3],
    start: bool,
    rows: impl Fn(&mut StreamingQr<T, 12>, [T; 4], Vector2<T>),
) -> Result<[T; 12]> {
    // A start takes the normal equations in f32 too: squaring `cond(A)` (about 1e2 after
    // Hartley normalization) costs f32 about 1e-3 of `h` (6.7e-4 of the noise-free DLT's `P`,
    // which is an answer and keeps the QR), far below the linear estimate's own error from the
    // pixel noise, and the refinement from it reaches the same optimum: the numerical-limits
    // scenes' f32 medians unchanged to three digits up to 30 extents (and the failures beyond,
    // where f32 runs out of digits either way), the f32-f64 accuracy table's medians to 1e-5
    // degrees. The streaming QR was two thirds of the M4's f32 solve at N = 20 (issue 23,
    // BENCHMARKS.md "ARM"). Where inverse iteration does not settle (near-degenerate systems)
    // the QR and its SVD decide, as before.
    if start || normal_equations_ok::<T>() {
        let m = Moments::accumulate(pairs.clone(), n3, n2).normal_matrix(blocks);
        if let Some(x) = crate::linalg::smallest_eigenvector(&m) {
            return Ok(x);
        }
    }
    let mut qr = StreamingQr::<T, 12>::new();
    for (x3, x2) in pairs {
        rows(&mut qr, homogeneous(&n3.apply(x3)), n2.apply(x2));
    }
    if !normal_equations_ok::<T>() {
        if let Some(x) = qr.null_vector_iterative() {
            return Ok(x);
        }
    }
    // Slow convergence means a near-degenerate system: the SVD decides.
    let (h, ratio) = qr.null_vector()?;
    check_rank(ratio)?;
    let mut out = [T::zero(); 12];
    out.copy_from_slice(h.as_slice());
    Ok(out)
}

fn homogeneous<T: Real>(p: &Vector3<T>) -> [T; 4] {
    [p.x, p.y, p.z, T::one()]
}

fn check_rank<T: Real>(ratio: T) -> Result<()> {
    if ratio <= T::degeneracy_tolerance() {
        return Err(Error::Degenerate { reason: "the correspondences do not determine the projection" });
    }
    Ok(())
}

/// The projection matrix `P` (pixels) with `p ~ P [X; 1]`, scaled so that the third row of
/// its left 3x3 block has unit norm and that block has positive determinant (so `P = K [R|t]`
/// with `K[2][2] = 1`). See the module docs.
///
/// ```
/// use pose_core::dlt::dlt_projection;
/// use nalgebra::{Matrix3x4, Vector2, Vector3};
/// let p_true = Matrix3x4::new(800.0, 0.0, 320.0, 100.0, 0.0, 800.0, 240.0, -50.0, 0.0, 0.0, 1.0, 5.0);
/// let pts: Vec<Vector3<f64>> = (0..8).map(|i| {
///     let f = i as f64;
///     Vector3::new((f * 1.3).sin(), (f * 0.7).cos(), (f * 2.1).sin() * 0.5)
/// }).collect();
/// let px: Vec<Vector2<f64>> = pts.iter().map(|x| {
///     let h = p_true * x.push(1.0);
///     Vector2::new(h.x / h.z, h.y / h.z)
/// }).collect();
/// let p = dlt_projection(&pts, &px).unwrap();
/// assert!((p - p_true).amax() < 1e-9);
/// ```
pub fn dlt_projection<T: Real>(points3d: &[Vector3<T>], points2d: &[Vector2<T>]) -> Result<Matrix3x4<T>> {
    let n3 = check_scene(points3d, points2d, 1)?;
    let n2 = Normalize2::fit(points2d)?;
    let z = T::zero();
    let h = solve_system(
        points3d.iter().zip(points2d),
        &n3,
        &n2,
        &THESIS_BLOCKS,
        false,
        |qr, [a, b, c, d], m| {
            // Thesis 1.6.1, the two rows of A per correspondence.
            qr.add_row(&[a, b, c, d, z, z, z, z, -m.x * a, -m.x * b, -m.x * c, -m.x * d]);
            qr.add_row(&[z, z, z, z, a, b, c, d, -m.y * a, -m.y * b, -m.y * c, -m.y * d]);
        },
    )?;
    let pn = Matrix3x4::from_row_slice(&h);
    let p = n2.inverse_matrix() * pn * n3.matrix();
    normalize_projection(&p)
}

/// Scales `P` so that `|m3| = 1` and `det M > 0` (`M` its left 3x3 block).
fn normalize_projection<T: Real>(p: &Matrix3x4<T>) -> Result<Matrix3x4<T>> {
    if !all_finite(p.as_slice()) {
        return Err(Error::NonFinite { what: "projection matrix" });
    }
    let m: Matrix3<T> = p.fixed_view::<3, 3>(0, 0).into_owned();
    let n3 = m.row(2).norm();
    let det = m.determinant();
    if !(n3 > T::zero()) || det == T::zero() {
        return Err(Error::Degenerate { reason: "the projection matrix has a singular 3x3 block" });
    }
    let s = if det > T::zero() { T::one() / n3 } else { -T::one() / n3 };
    Ok(p * s)
}

/// `P = K [R | t]`: `K` upper triangular with positive diagonal and `K[2][2] = 1`, `R` a
/// rotation, `t = K^-1 p4`. `P` may have any non-zero scale and sign. An error when `P` is not
/// finite or its left 3x3 block is singular (a camera at infinity).
///
/// ```
/// use pose_core::dlt::decompose_projection;
/// use nalgebra::Matrix3x4;
/// let p = Matrix3x4::new(800.0_f64, 0.0, 320.0, 100.0, 0.0, 800.0, 240.0, -50.0, 0.0, 0.0, 1.0, 5.0) * -2.0;
/// let (k, pose) = decompose_projection(&p).unwrap();
/// assert!((k.fx - 800.0).abs() < 1e-12 && (k.cy - 240.0).abs() < 1e-12);
/// assert!((pose.translation.z - 5.0).abs() < 1e-12);
/// ```
pub fn decompose_projection<T: Real>(p: &Matrix3x4<T>) -> Result<(Intrinsics<T>, Se3<T>)> {
    let p = normalize_projection(p)?;
    let m: Matrix3<T> = p.fixed_view::<3, 3>(0, 0).into_owned();
    let (k, r) = rq3(&m);
    // K[2][2] = |m3| = 1 up to rounding; divide it out exactly.
    let k = k / k[(2, 2)];
    let intr = Intrinsics::with_skew(k[(0, 0)], k[(1, 1)], k[(0, 2)], k[(1, 2)], k[(0, 1)])?;
    let t = intr.inverse_matrix() * p.column(3);
    Ok((intr, Se3::new(Rotation::try_from_matrix(&r)?, t)))
}

/// RQ decomposition of a 3x3 matrix with positive determinant by three Givens rotations
/// (Hartley & Zisserman, A4.1.1): `M = K R`, `K` upper triangular with positive diagonal.
fn rq3<T: Real>(m: &Matrix3<T>) -> (Matrix3<T>, Matrix3<T>) {
    let mut k = *m;
    let mut q = Matrix3::<T>::identity();
    // Zero (2,1) with a rotation about x, then (2,0) about y, then (1,0) about z.
    let givens = |a: T, b: T| {
        let h = a.hypot(b);
        if h == T::zero() {
            (T::one(), T::zero())
        } else {
            (a / h, b / h)
        }
    };
    let (o, z) = (T::one(), T::zero());
    let (c, s) = givens(k[(2, 2)], -k[(2, 1)]);
    let qx = Matrix3::new(o, z, z, z, c, -s, z, s, c);
    k *= qx;
    q *= qx;
    let (c, s) = givens(k[(2, 2)], k[(2, 0)]);
    let qy = Matrix3::new(c, z, s, z, o, z, -s, z, c);
    k *= qy;
    q *= qy;
    let (c, s) = givens(k[(1, 1)], -k[(1, 0)]);
    let qz = Matrix3::new(c, -s, z, s, c, z, z, z, o);
    k *= qz;
    q *= qz;
    // M = K Q^T. Make K's diagonal positive: K D, D R with D = diag(+-1).
    let mut r = q.transpose();
    for i in 0..3 {
        if k[(i, i)] < T::zero() {
            for row in 0..3 {
                k[(row, i)] = -k[(row, i)];
            }
            for col in 0..3 {
                r[(i, col)] = -r[(i, col)];
            }
        }
    }
    // Exact zeros below the diagonal.
    k[(1, 0)] = z;
    k[(2, 0)] = z;
    k[(2, 1)] = z;
    (k, r)
}

/// The thesis' `E = K^-1 P` (1.6.1) made rigid: the 3x3 block of `K^-1 P`, divided by the mean
/// of its singular values, projected onto SO(3) (patent, determinant fix), and the translation
/// scaled alike; the sign of `P` is chosen so that the block has positive determinant.
///
/// ```
/// use pose_core::dlt::extrinsics_from_projection;
/// use pose_core::camera::Intrinsics;
/// use nalgebra::Matrix3x4;
/// let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
/// let p = Matrix3x4::new(800.0, 0.0, 320.0, 100.0, 0.0, 800.0, 240.0, -50.0, 0.0, 0.0, 1.0, 5.0) * 3.0;
/// let pose = extrinsics_from_projection(&p, &k).unwrap();
/// assert!((pose.translation - nalgebra::Vector3::new(-1.875, -1.5625, 5.0)).norm() < 1e-12);
/// assert!(pose.rotation.angle() < 1e-12);
/// ```
pub fn extrinsics_from_projection<T: Real>(p: &Matrix3x4<T>, k: &Intrinsics<T>) -> Result<Se3<T>> {
    let e = k.inverse_matrix() * normalize_projection(p)?;
    rigid_from_linear(&e)
}

/// `[A | b] ~ lambda [R | t]` with `lambda > 0` (det A > 0): `R` the rotation nearest `A`,
/// `lambda` the mean singular value of `A`, `t = b / lambda`.
fn rigid_from_linear<T: Real>(l: &Matrix3x4<T>) -> Result<Se3<T>> {
    let a: Matrix3<T> = l.fixed_view::<3, 3>(0, 0).into_owned();
    // One SVD gives both the nearest rotation and the scale.
    let (r, sv) = Rotation::project_with_singular_values(&a)?;
    let lambda = sv.sum() / T::lit(3.0);
    if !(lambda > T::zero()) {
        return Err(Error::Degenerate { reason: "the linear pose has a zero rotation block" });
    }
    Ok(Se3::new(r, l.column(3) / lambda))
}

/// The patent's linear initial pose `T1` (`camera_from_world`) from 3D points and their
/// normalized image points `m_i = K^-1 p_i` (undistorted). See the module docs. An error when
/// any point would lie behind the camera at the estimate.
///
/// ```
/// use pose_core::dlt::linear_pose;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, -0.2, 0.3)).unwrap(),
///                      Vector3::new(0.2, -0.1, 6.0));
/// let pts: Vec<Vector3<f64>> = (0..10).map(|i| {
///     let f = i as f64;
///     Vector3::new((f * 1.3).sin(), (f * 0.7).cos(), (f * 2.1).sin())
/// }).collect();
/// let m: Vec<Vector2<f64>> = pts.iter().map(|x| { let c = truth * x; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let t1 = linear_pose(&pts, &m).unwrap();
/// assert!(t1.rotation.angle_to(&truth.rotation) < 1e-12);
/// assert!((t1.translation - truth.translation).norm() < 1e-11);
/// ```
pub fn linear_pose<T: Real>(points3d: &[Vector3<T>], normalized: &[Vector2<T>]) -> Result<Se3<T>> {
    linear_pose_strided(points3d, normalized, 1)
}

/// [`linear_pose`] from every `step`-th correspondence (the solver's subset for large N); the
/// depth check still covers every point.
///
/// ```
/// use pose_core::dlt::linear_pose_strided;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts: Vec<Vector3<f64>> = (0..40).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// // Every 4th correspondence: 10 of the 40.
/// let t1 = linear_pose_strided(&pts, &m, 4).unwrap();
/// assert!(t1.rotation.angle_to(&truth.rotation) < 1e-9);
/// ```
pub fn linear_pose_strided<T: Real>(
    points3d: &[Vector3<T>],
    normalized: &[Vector2<T>],
    step: usize,
) -> Result<Se3<T>> {
    let pose = linear_pose_of_stride(points3d, normalized, step)?;
    if step > 1 {
        // The stride's points are checked; the others too.
        in_front(&pose, points3d.iter())?;
    }
    Ok(pose)
}

/// Every point in front of the camera at `pose`, or the index of the first that is not.
fn in_front<'a, T: Real>(pose: &Se3<T>, points: impl Iterator<Item = &'a Vector3<T>>) -> Result<()> {
    for (i, x3) in points.enumerate() {
        if !(pose.transform_point(x3).z > T::zero()) {
            return Err(Error::BehindCamera { index: i });
        }
    }
    Ok(())
}

/// [`linear_pose_strided`] whose depth check covers only the points it is fitted from: for the
/// solver, whose passes over every point make that check themselves (at `T1` itself, or at the
/// subset's optimum when the iteration runs on a subset). At N = 10,000 the check over every
/// point was 5 % of a solve.
pub(crate) fn linear_pose_of_stride<T: Real>(
    points3d: &[Vector3<T>],
    normalized: &[Vector2<T>],
    step: usize,
) -> Result<Se3<T>> {
    let step = step.max(1);
    let n3 = check_scene(points3d, normalized, step)?;
    let n2 = Normalize2::fit_iter(normalized.iter().step_by(step))?;
    let z = T::zero();
    let pairs = points3d.iter().step_by(step).zip(normalized.iter().step_by(step));
    let h = solve_system(pairs, &n3, &n2, &PATENT_BLOCKS, true, |qr, [a, b, c, d], m| {
        let (x, y) = (m.x, m.y);
        // Patent fig. 11, the three rows of C_i for l = [a1 a2 a3 b1 a4 a5 a6 b2 a7 a8 a9 b3].
        qr.add_row(&[z, z, z, z, -a, -b, -c, -d, y * a, y * b, y * c, y * d]);
        qr.add_row(&[a, b, c, d, z, z, z, z, -x * a, -x * b, -x * c, -x * d]);
        qr.add_row(&[-y * a, -y * b, -y * c, -y * d, x * a, x * b, x * c, x * d, z, z, z, z]);
    })?;
    let ln = Matrix3x4::from_row_slice(&h);
    let mut l = n2.inverse_matrix() * ln * n3.matrix();
    // Sign from the depths: the third row of L gives lambda * Z_i.
    let mut votes = 0i64;
    for x3 in points3d.iter().step_by(step) {
        let w = l.row(2).transpose().dot(&x3.push(T::one()));
        votes += if w > T::zero() { 1 } else { -1 };
    }
    if votes < 0 {
        l = -l;
    }
    let pose = rigid_from_linear(&l)?;
    // Indices of the whole slice: the stride's k-th point is point k * step.
    in_front(&pose, points3d.iter().step_by(step)).map_err(|e| match e {
        Error::BehindCamera { index } => Error::BehindCamera { index: index * step },
        e => e,
    })?;
    Ok(pose)
}
