//! EPnP (V. Lepetit, F. Moreno-Noguer, P. Fua, "EPnP: An Accurate O(n) Solution to the PnP
//! Problem", IJCV 2009) for `N >= 4` points, non-planar and planar.
//!
//! Every world point is a barycentric combination `X_i = sum_j alpha_ij C_j` of four control
//! points (three for a planar set: the centroid and the principal axes scaled by the spread).
//! The camera-frame control points `c_j` then satisfy two linear equations per image point,
//! `M x = 0` with `x = [c_1; ...; c_4]` (12 unknowns; 9 for planar sets). `x` lies in the span
//! of `M`'s right singular vectors of smallest singular value, `x = sum_k beta_k v_k`, with the
//! `beta` fixed by the control points' known distances: linearized for 1, 2 and 3 null vectors
//! (the paper's cases), then refined by Gauss-Newton on the distance residuals. Each candidate
//! gives the camera-frame points, and the pose by the closed-form 3D-3D registration; the
//! candidate with the smallest reprojection error wins.
//!
//! Where OpenCV's implementation fails on planar point sets (it always takes four control
//! points, so `M` gains a spurious null space), the planar branch uses three, as the paper's
//! section 3.4 prescribes. In f64 `M`'s null space comes from `M^T M`, summed in one pass from
//! four moment matrices of the barycentric coordinates (`sum a a^T` weighted by 1, `u`, `v` and
//! `u^2 + v^2`) and eigen-decomposed; its condition squared costs about `cond^2 eps`, 1e-10 on
//! these well-scaled coordinates, where the QR of the `2N x 12` system cost 140 ns a row
//!. f32, and f64 when the eigen-decomposition fails, take the streaming QR and an
//! SVD of its 12x12 factor (docs/numerics.md: `M^T M` in f32 loses half the digits). The
//! pose of each candidate registers the world points with their camera-frame points through
//! the control points' moments (`sum_i alpha_ij` and `sum_i alpha_ij X_i`): the same
//! least-squares registration as over every point, in `O(1)` per candidate.
//!
//! Preconditions: `N >= 4` finite correspondences (normalized image points), 3D points not
//! collinear; otherwise an [`Error`].

use crate::linalg::{Normalize3, StreamingQr};
use crate::se3::reprojection_rms;
use crate::{real::all_finite, Error, Real, Result, Se3};
use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3, SVD};

/// Minimum number of points.
pub const EPNP_MIN_POINTS: usize = 4;

/// The control points and the barycentric map.
struct Controls<T> {
    /// `C_1` (centroid) and the axis points.
    c: [Vector3<T>; 4],
    /// `alpha = A (X - C_1)` gives the coordinates on the axes (`alpha_0 = 1 - sum`).
    a: Matrix3<T>,
    /// 4 or 3 control points.
    count: usize,
}

impl<T: Real> Controls<T> {
    fn alphas(&self, x: &Vector3<T>) -> [T; 4] {
        let w = self.a * (x - self.c[0]);
        if self.count == 4 {
            [T::one() - w.x - w.y - w.z, w.x, w.y, w.z]
        } else {
            [T::one() - w.x - w.y, w.x, w.y, T::zero()]
        }
    }
}

fn controls<T: Real>(points: &[Vector3<T>]) -> Result<Controls<T>> {
    let norm = Normalize3::fit(points)?;
    let c0 = norm.c;
    let mut cov = Matrix3::zeros();
    for p in points {
        let d = p - c0;
        cov += d * d.transpose();
    }
    cov /= T::from_count(points.len());
    let eig = nalgebra::SymmetricEigen::new(cov);
    let mut idx = [0usize, 1, 2];
    idx.sort_unstable_by(|a, b| {
        eig.eigenvalues[*b].partial_cmp(&eig.eigenvalues[*a]).unwrap_or(core::cmp::Ordering::Equal)
    });
    let l: [T; 3] = core::array::from_fn(|k| eig.eigenvalues[idx[k]].max(T::zero()));
    if l[1] <= T::degeneracy_tolerance() * l[0] {
        return Err(Error::Degenerate { reason: "the 3D points are collinear" });
    }
    let planar = l[2] <= T::degeneracy_tolerance() * l[0];
    let count = if planar { 3 } else { 4 };
    let mut c = [c0; 4];
    let mut axes = Matrix3::zeros();
    for k in 0..count - 1 {
        let v = eig.eigenvectors.column(idx[k]).into_owned() * l[k].fsqrt();
        c[k + 1] = c0 + v;
        axes.set_column(k, &v);
    }
    let a = if planar {
        // Least-squares coordinates on the two in-plane axes: (V^T V)^-1 V^T.
        let v2 = axes.fixed_view::<3, 2>(0, 0).into_owned();
        let g = (v2.transpose() * v2)
            .try_inverse()
            .ok_or(Error::Degenerate { reason: "the 3D points are collinear" })?;
        let p = g * v2.transpose();
        let mut a = Matrix3::zeros();
        a.fixed_view_mut::<2, 3>(0, 0).copy_from(&p);
        a
    } else {
        axes.try_inverse().ok_or(Error::Degenerate { reason: "the 3D points are coplanar" })?
    };
    Ok(Controls { c, a, count })
}

/// The pose by EPnP from points and normalized image points.
///
/// ```
/// use pose_core::epnp::epnp;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, 0.1, -0.2)).unwrap(), Vector3::new(0.2, 0.1, 6.0));
/// for planar in [false, true] {
///     let pts: Vec<Vector3<f64>> = (0..12).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.3 * f).cos(), if planar { 0.0 } else { (0.7 * f).sin() }) }).collect();
///     let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
///     let pose = epnp(&pts, &m).unwrap();
///     assert!(pose.rotation.angle_to(&truth.rotation) < 1e-9, "planar = {planar}");
/// }
/// ```
pub fn epnp<T: Real>(points3d: &[Vector3<T>], normalized: &[Vector2<T>]) -> Result<Se3<T>> {
    if points3d.len() != normalized.len() {
        return Err(Error::LengthMismatch { expected: points3d.len(), got: normalized.len() });
    }
    if points3d.len() < EPNP_MIN_POINTS {
        return Err(Error::TooFewPoints { needed: EPNP_MIN_POINTS, got: points3d.len() });
    }
    if normalized.iter().any(|m| !all_finite(m.as_slice())) {
        return Err(Error::NonFinite { what: "image points" });
    }
    let ctl = controls(points3d)?;
    let normal = crate::dlt::normal_equations_ok::<T>();
    let result = if ctl.count == 4 {
        solve::<T, 4, 12>(points3d, normalized, &ctl, normal)
    } else {
        solve::<T, 3, 9>(points3d, normalized, &ctl, normal)
    };
    if points3d.len() > 5 {
        return result;
    }
    // At 4 and 5 points the betas are barely determined (the paper's N = 4 approximation then
    // lands in a wrong minimum for about a third of random non-planar scenes here), so the P3P
    // solutions of the first non-degenerate triple compete, judged on every point.
    let mut best = result.ok().and_then(|p| reprojection_rms(&p, points3d, normalized).map(|e| (e, p)));
    for t in [[0usize, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]] {
        let w = t.map(|i| points3d[i]);
        let rays = t.map(|i| normalized[i].push(T::one()));
        let sols = crate::p3p::p3p(&w, &rays);
        for p in sols.as_slice() {
            let Some(e) = reprojection_rms(p, points3d, normalized) else { continue };
            if best.as_ref().is_none_or(|(b, _)| e < *b) {
                best = Some((e, *p));
            }
        }
        if sols.len > 0 {
            break;
        }
    }
    best.filter(|(e, _)| e.finite())
        .map(|(_, p)| p)
        .ok_or(Error::Degenerate { reason: "EPnP found no pose in front of the camera" })
}

/// The control points' moments over every point (`abar_j = sum_i alpha_ij`,
/// `ax_j = sum_i alpha_ij X_i`, `sum_i X_i`), which make a candidate's registration `O(1)`.
struct Moments<T> {
    abar: [T; 4],
    ax: [Vector3<T>; 4],
    sum: Vector3<T>,
    n: T,
}

fn moments<T: Real>(points3d: &[Vector3<T>], ctl: &Controls<T>) -> Moments<T> {
    let mut m =
        Moments { abar: [T::zero(); 4], ax: [Vector3::zeros(); 4], sum: Vector3::zeros(), n: T::zero() };
    for p in points3d {
        let al = ctl.alphas(p);
        for j in 0..4 {
            m.abar[j] += al[j];
            m.ax[j] += p * al[j];
        }
        m.sum += p;
    }
    m.n = T::from_count(points3d.len());
    m
}

/// `M^T M` for `C` control points from one pass: block `(j, k)` is
/// `[[s, 0, -su], [0, s, -sv], [-su, -sv, sr]]` with `s = sum a_j a_k` and `su`, `sv`, `sr` the
/// same weighted by `u`, `v`, `u^2 + v^2`.
fn normal_matrix<T: Real, const C: usize, const U: usize>(
    points3d: &[Vector3<T>],
    normalized: &[Vector2<T>],
    ctl: &Controls<T>,
) -> SMatrix<T, U, U> {
    let mut acc = [[[T::zero(); 4]; C]; C];
    for (x, m) in points3d.iter().zip(normalized) {
        let al = ctl.alphas(x);
        let w = [T::one(), m.x, m.y, m.x * m.x + m.y * m.y];
        for j in 0..C {
            for k in j..C {
                let a = al[j] * al[k];
                for (e, wk) in acc[j][k].iter_mut().zip(w) {
                    *e += a * wk;
                }
            }
        }
    }
    let mut out = SMatrix::<T, U, U>::zeros();
    for j in 0..C {
        for k in 0..C {
            let [s, su, sv, sr] = if j <= k { acc[j][k] } else { acc[k][j] };
            let (r, c) = (3 * j, 3 * k);
            out[(r, c)] = s;
            out[(r + 1, c + 1)] = s;
            out[(r, c + 2)] = -su;
            out[(r + 1, c + 2)] = -sv;
            out[(r + 2, c)] = -su;
            out[(r + 2, c + 1)] = -sv;
            out[(r + 2, c + 2)] = sr;
        }
    }
    out
}

/// The four eigenvectors of smallest eigenvalue of the symmetric `M^T M` (smallest first);
/// `None` when the decomposition fails or the matrix is not finite (the QR then decides).
pub(crate) trait NormalNullSpace<T: Real, const U: usize> {
    fn normal_null_space(m: &SMatrix<T, U, U>) -> Option<[SVector<T, U>; 4]>;
}

macro_rules! normal_null_space_impl {
    ($u:literal) => {
        impl<T: Real> NormalNullSpace<T, $u> for StreamingQr<T, $u> {
            fn normal_null_space(m: &SMatrix<T, $u, $u>) -> Option<[SVector<T, $u>; 4]> {
                let scale = m.amax();
                if !(scale > T::zero()) || !scale.finite() {
                    return None;
                }
                let e = nalgebra::SymmetricEigen::try_new(m / scale, T::EPS, 64 * $u)?;
                let mut idx: [usize; $u] = core::array::from_fn(|i| i);
                idx.sort_unstable_by(|a, b| {
                    e.eigenvalues[*a].partial_cmp(&e.eigenvalues[*b]).unwrap_or(core::cmp::Ordering::Equal)
                });
                let v: [SVector<T, $u>; 4] =
                    core::array::from_fn(|k| e.eigenvectors.column(idx[k]).into_owned());
                v.iter().all(|x| all_finite(x.as_slice())).then_some(v)
            }
        }
    };
}
normal_null_space_impl!(9);
normal_null_space_impl!(12);

/// The null-space candidates for `C` control points (`U = 3 C` unknowns).
fn solve<T: Real, const C: usize, const U: usize>(
    points3d: &[Vector3<T>],
    normalized: &[Vector2<T>],
    ctl: &Controls<T>,
    normal: bool,
) -> Result<Se3<T>>
where
    StreamingQr<T, U>: NullSpace<T, U> + NormalNullSpace<T, U>,
{
    // (`normal_equations_ok` folds to false for f32, which drops the eigen-decomposition from
    // f32-only firmware.)
    let fast = if normal && crate::dlt::normal_equations_ok::<T>() {
        StreamingQr::<T, U>::normal_null_space(&normal_matrix::<T, C, U>(points3d, normalized, ctl))
    } else {
        None
    };
    // v[k]: the k-th smallest right singular vector of M.
    let v = match fast {
        Some(v) => v,
        None => {
            let mut qr = StreamingQr::<T, U>::new();
            for (x, m) in points3d.iter().zip(normalized) {
                let al = ctl.alphas(x);
                let mut r1 = [T::zero(); U];
                let mut r2 = [T::zero(); U];
                for j in 0..C {
                    r1[3 * j] = al[j];
                    r1[3 * j + 2] = -al[j] * m.x;
                    r2[3 * j + 1] = al[j];
                    r2[3 * j + 2] = -al[j] * m.y;
                }
                qr.add_row(&r1);
                qr.add_row(&r2);
            }
            qr.null_space()?
        }
    };
    let mom = moments(points3d, ctl);
    // Control-point pairs and their squared world distances.
    let mut pairs = [(0usize, 0usize); 6];
    let mut np = 0;
    for i in 0..C {
        for j in i + 1..C {
            pairs[np] = (i, j);
            np += 1;
        }
    }
    let dist2: [T; 6] = core::array::from_fn(|k| {
        if k < np {
            (ctl.c[pairs[k].0] - ctl.c[pairs[k].1]).norm_squared()
        } else {
            T::zero()
        }
    });
    // Differences of the null vectors' control points: dv[k][p] = v_k(i) - v_k(j).
    let diff = |vk: &SVector<T, U>, p: (usize, usize)| {
        Vector3::new(
            vk[3 * p.0] - vk[3 * p.1],
            vk[3 * p.0 + 1] - vk[3 * p.1 + 1],
            vk[3 * p.0 + 2] - vk[3 * p.1 + 2],
        )
    };
    let mut best: Option<(T, Se3<T>)> = None;
    let consider = |betas: &[T], nk: usize, best: &mut Option<(T, Se3<T>)>| {
        // As in the paper's implementation, every approximation is refined over all the betas
        // (four, or three for planar sets), the missing ones starting at zero.
        let all = U / 3;
        let mut b = [T::zero(); 4];
        b[..nk].copy_from_slice(&betas[..nk]);
        refine_betas::<T, U>(&mut b, all, &v, &pairs[..np], &dist2[..np], &diff);
        if let Some((err, pose)) = pose_from_betas::<T, C, U>(&b[..all], &v, &mom, points3d, normalized) {
            if best.as_ref().is_none_or(|(e, _)| err < *e) {
                *best = Some((err, pose));
            }
        }
    };
    // N = 1: beta^2 from the distances in least squares.
    {
        let (mut num, mut den) = (T::zero(), T::zero());
        for k in 0..np {
            let d = diff(&v[0], pairs[k]).norm_squared();
            num += d * dist2[k];
            den += d * d;
        }
        if den > T::zero() {
            consider(&[(num / den).fsqrt()], 1, &mut best);
        }
    }
    // N = 2 and N = 3: the linearized systems in the products beta_a beta_b.
    for nk in 2..=3usize.min(U / 3) {
        let mut l = SMatrix::<T, 6, 6>::zeros();
        let mut rho = SVector::<T, 6>::zeros();
        for k in 0..np {
            let mut col = 0;
            for a in 0..nk {
                for bb in a..nk {
                    let da = diff(&v[a], pairs[k]);
                    let db = diff(&v[bb], pairs[k]);
                    l[(k, col)] = if a == bb { da.dot(&da) } else { T::lit(2.0) * da.dot(&db) };
                    col += 1;
                }
            }
            rho[k] = dist2[k];
        }
        // Least squares (minimum norm when underdetermined) by SVD; the unused rows and
        // columns of the fixed 6x6 are zero, so their singular values are dropped.
        let svd = SVD::new(l, true, true);
        let tol = T::EPS * T::lit(1e3) * l.amax();
        let Ok(sol) = svd.solve(&rho, tol) else { continue };
        // Recover the betas from the products beta_aa (and signs from beta_0a).
        let b00 = sol[0];
        if !(b00 > T::zero()) {
            continue;
        }
        let b0 = b00.fsqrt();
        let mut betas = [T::zero(); 3];
        betas[0] = b0;
        // Products beta_0 beta_a sit at columns 1..nk.
        for a in 1..nk {
            betas[a] = sol[a] / b0;
        }
        consider(&betas, nk, &mut best);
    }
    // N = 4 (non-planar only): the paper's approximation with the products beta_0 beta_k.
    if U == 12 {
        let mut l = SMatrix::<T, 6, 6>::zeros();
        let mut rho = SVector::<T, 6>::zeros();
        for k in 0..np {
            let d0 = diff(&v[0], pairs[k]);
            for a in 0..4 {
                let da = diff(&v[a], pairs[k]);
                l[(k, a)] = if a == 0 { d0.dot(&d0) } else { T::lit(2.0) * d0.dot(&da) };
            }
            rho[k] = dist2[k];
        }
        let svd = SVD::new(l, true, true);
        let tol = T::EPS * T::lit(1e3) * l.amax();
        if let Ok(sol) = svd.solve(&rho, tol) {
            if sol[0] > T::zero() {
                let b0 = sol[0].fsqrt();
                let betas = [b0, sol[1] / b0, sol[2] / b0, sol[3] / b0];
                consider(&betas, 4, &mut best);
            }
        }
    }
    best.map(|(_, p)| p).ok_or(Error::Degenerate { reason: "EPnP found no pose in front of the camera" })
}

/// Gauss-Newton on `|sum_k beta_k (v_k(i) - v_k(j))|^2 = d_ij^2`.
fn refine_betas<T: Real, const U: usize>(
    b: &mut [T; 4],
    nk: usize,
    v: &[SVector<T, U>; 4],
    pairs: &[(usize, usize)],
    dist2: &[T],
    diff: &impl Fn(&SVector<T, U>, (usize, usize)) -> Vector3<T>,
) {
    for _ in 0..10 {
        let mut jtj = [[T::zero(); 4]; 4];
        let mut jtr = [T::zero(); 4];
        for (p, d2) in pairs.iter().zip(dist2) {
            let dv: [Vector3<T>; 4] =
                core::array::from_fn(|k| if k < nk { diff(&v[k], *p) } else { Vector3::zeros() });
            let mut e = Vector3::zeros();
            for k in 0..nk {
                e += dv[k] * b[k];
            }
            let r = e.norm_squared() - *d2;
            let g: [T; 4] = core::array::from_fn(|k| T::lit(2.0) * e.dot(&dv[k]));
            for a in 0..nk {
                jtr[a] += g[a] * r;
                for c in 0..nk {
                    jtj[a][c] += g[a] * g[c];
                }
            }
        }
        // Solve the nk x nk system by Gaussian elimination with partial pivoting.
        let Some(step) = solve_small(&mut jtj, &mut jtr, nk) else { return };
        for k in 0..nk {
            b[k] -= step[k];
        }
    }
}

fn solve_small<T: Real>(a: &mut [[T; 4]; 4], r: &mut [T; 4], n: usize) -> Option<[T; 4]> {
    for col in 0..n {
        let mut piv = col;
        for row in col + 1..n {
            if a[row][col].abs() > a[piv][col].abs() {
                piv = row;
            }
        }
        if !(a[piv][col].abs() > T::EPS) {
            return None;
        }
        a.swap(col, piv);
        r.swap(col, piv);
        for row in col + 1..n {
            let f = a[row][col] / a[col][col];
            for k in col..n {
                a[row][k] -= f * a[col][k];
            }
            r[row] -= f * r[col];
        }
    }
    let mut x = [T::zero(); 4];
    for i in (0..n).rev() {
        let mut s = r[i];
        for k in i + 1..n {
            s -= a[i][k] * x[k];
        }
        x[i] = s / a[i][i];
    }
    all_finite(&x[..n]).then_some(x)
}

/// The pose and its RMS reprojection error for one set of betas.
fn pose_from_betas<T: Real, const C: usize, const U: usize>(
    betas: &[T],
    v: &[SVector<T, U>; 4],
    mom: &Moments<T>,
    points3d: &[Vector3<T>],
    normalized: &[Vector2<T>],
) -> Option<(T, Se3<T>)> {
    let mut x = SVector::<T, U>::zeros();
    for (k, b) in betas.iter().enumerate() {
        x += v[k] * *b;
    }
    let cam = |j: usize| Vector3::new(x[3 * j], x[3 * j + 1], x[3 * j + 2]);
    // The sign: points in front of the camera (the mean depth, sum_i sum_j alpha_ij z_j,
    // positive).
    let depth = (0..C).fold(T::zero(), |z, j| z + mom.abar[j] * x[3 * j + 2]);
    let sign = if depth < T::zero() { -T::one() } else { T::one() };
    // The pose registers every world point X_i with its camera-frame point
    // q_i = sum_j alpha_ij c_j (as the paper's implementation does), not the control points
    // alone: with noise the c_j are not a rigid copy of the C_j, and the points weigh where the
    // data are. Its sums are linear in the c_j: the centroid of the q_i is
    // sum_j abar_j c_j / N, and their cross-covariance with the X_i is
    // sum_j c_j (ax_j - abar_j Xbar)^T.
    let cs = mom.sum / mom.n;
    let ct = (0..C).fold(Vector3::zeros(), |a, j| a + cam(j) * (mom.abar[j] * sign)) / mom.n;
    let r = crate::register::best_rotation(
        (0..C).map(|j| (mom.ax[j] - cs * mom.abar[j], cam(j) * sign, T::one())),
    )
    .ok()?;
    let pose = Se3::new(r, ct - r * cs);
    reprojection_rms(&pose, points3d, normalized).map(|e| (e, pose))
}

/// The four right singular vectors of smallest singular value of the QR's matrix (smallest
/// first).
pub(crate) trait NullSpace<T: Real, const U: usize> {
    fn null_space(&self) -> Result<[SVector<T, U>; 4]>;
}

macro_rules! null_space_impl {
    ($u:literal) => {
        impl<T: Real> NullSpace<T, $u> for StreamingQr<T, $u> {
            fn null_space(&self) -> Result<[SVector<T, $u>; 4]> {
                let r = self.r();
                if !all_finite(r.as_slice()) {
                    return Err(Error::NonFinite { what: "EPnP system" });
                }
                let scale = r.amax();
                if !(scale > T::zero()) {
                    return Err(Error::Degenerate { reason: "the EPnP system is zero" });
                }
                let svd = SVD::try_new(r / scale, false, true, T::EPS, 64 * $u)
                    .ok_or(Error::Singular { what: "SVD of the EPnP system did not converge" })?;
                let vt = svd.v_t.ok_or(Error::Singular { what: "SVD of the EPnP system" })?;
                let s = svd.singular_values;
                let mut idx: [usize; $u] = core::array::from_fn(|i| i);
                idx.sort_unstable_by(|a, b| s[*a].partial_cmp(&s[*b]).unwrap_or(core::cmp::Ordering::Equal));
                Ok(core::array::from_fn(|k| vt.row(idx[k]).transpose()))
            }
        }
    };
}
null_space_impl!(9);
null_space_impl!(12);

#[cfg(all(test, feature = "alloc"))]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// The null space from `M^T M` (f64's path) gives the poses of the streaming QR's (the
    /// reference, f32's path) on noisy scenes, non-planar and planar, N = 6..2000: the same
    /// least-squares problem, so the same pose to the normal equations' rounding
    /// (`cond^2 eps`; measured at most 2.1e-13 rad over these 160 scenes, asserted below 1e-7).
    #[test]
    fn normal_equations_match_the_qr() {
        let mut rng = Rng::new(21);
        let mut worst = 0.0f64;
        for &n in &[6usize, 10, 100, 2000] {
            for planar in [false, true] {
                for _ in 0..20 {
                    let truth = Se3::new(
                        rng.rotation::<f64>(),
                        Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(4.0, 8.0)),
                    );
                    let pts: alloc::vec::Vec<Vector3<f64>> = (0..n)
                        .map(|_| {
                            let z = if planar { 0.0 } else { rng.range(-0.5, 0.5) };
                            Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), z)
                        })
                        .collect();
                    let m: alloc::vec::Vec<Vector2<f64>> = pts
                        .iter()
                        .map(|p| {
                            let c = truth.transform_point(p);
                            Vector2::new(
                                c.x / c.z + rng.normal::<f64>() / 800.0,
                                c.y / c.z + rng.normal::<f64>() / 800.0,
                            )
                        })
                        .collect();
                    let ctl = controls(&pts).unwrap();
                    let (a, b) = if ctl.count == 4 {
                        (
                            solve::<f64, 4, 12>(&pts, &m, &ctl, true),
                            solve::<f64, 4, 12>(&pts, &m, &ctl, false),
                        )
                    } else {
                        (solve::<f64, 3, 9>(&pts, &m, &ctl, true), solve::<f64, 3, 9>(&pts, &m, &ctl, false))
                    };
                    let (a, b) = (a.unwrap(), b.unwrap());
                    let d = a.rotation.angle_to(&b.rotation);
                    worst = worst.max(d);
                    assert!(d < 1e-7, "N = {n} planar {planar}: {d:e} rad");
                    assert!((a.translation - b.translation).norm() < 1e-7 * b.translation.norm());
                }
            }
        }
        assert!(worst < 1e-7);
    }
}
