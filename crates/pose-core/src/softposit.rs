//! SoftPOSIT: pose and correspondences together (P. David, D. DeMenthon, R. Duraiswami and
//! H. Samet, "SoftPOSIT: Simultaneous Pose and Correspondence Determination", IJCV 2004), for
//! points, and its line version ("Simultaneous pose and correspondence determination using
//! line features", CVPR 2003), which the thesis tried and could not make work (1.6.4).
//!
//! From `M` model points `P_k` and `K` unordered image points `p_j` (normalized, with
//! occlusions and clutter), deterministic annealing alternates
//! 1. the assignment: `m_jk = exp(-beta (d_jk^2 - alpha))` from the scaled-orthographic
//!    distances `d_jk` at the current pose, with a slack row and column (a model point may be
//!    hidden, an image point clutter), made doubly stochastic by Sinkhorn's alternate row and
//!    column normalisation;
//! 2. a POSIT step weighted by the assignment: `Q1 = L^-1 sum m_jk w_k x_j P_k`,
//!    `Q2 = L^-1 sum m_jk w_k y_j P_k` with `L = sum_k (sum_j m_jk) P_k P_k^T` (homogeneous `P_k`),
//!    the pose from `Q1`, `Q2` and new corrections `w_k = R3 . P_k / Tz + 1`;
//! 3. `beta <- beta * beta_update`, until `beta_final`.
//!
//! `alpha` is the squared distance beyond which a match costs more than the slack: the paper
//! takes `9.21 sigma^2` (the chi-square 99 % point of 2 degrees of freedom) for image noise
//! `sigma`. The assignment lives in a caller's workspace of `(K + 1)(M + 1)` numbers (no
//! allocator); several initial poses are tried when given, the result with most matches (then
//! the smallest error) kept, and the correspondences are read from the final assignment.
//!
//! Lines: each model segment's end points, projected, are matched to the nearest points of
//! each image line; the line assignment weights those virtual point pairs in the same POSIT
//! step, and line distances (the end points' distances to the infinite image line, plus their
//! distance outside the image segment) drive the annealing.

use crate::{real::all_finite, Error, Real, Result, Rotation, Se3};
use nalgebra::{Matrix3, Matrix4, Vector2, Vector3, Vector4};

/// SoftPOSIT's parameters, in normalized image units (pixel values divided by the focal
/// length). The defaults are the paper's for a focal length of 800 px.
///
/// ```
/// use pose_core::softposit::SoftPositOptions;
/// // The paper's settings are in pixels; the solver works on normalized points, so they are
/// // scaled by the focal length (the default is an 800 px camera's).
/// let o = SoftPositOptions::<f64>::for_focal(1600.0);
/// assert_eq!(o.noise * 2.0, SoftPositOptions::<f64>::default().noise);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct SoftPositOptions<T> {
    /// Image noise `sigma`; `alpha = 9.21 sigma^2`.
    pub noise: T,
    /// Initial annealing parameter (the paper's 0.0004 px^-2).
    pub beta0: T,
    /// Final annealing parameter (the paper's 0.5 px^-2).
    pub beta_final: T,
    /// Annealing rate (the paper's 1.05).
    pub beta_update: T,
    /// Sinkhorn iterations per annealing step at most.
    pub sinkhorn_iterations: usize,
    /// Sinkhorn stops when no row or column sum is further than this from 1 (the annealing
    /// needs an approximately doubly stochastic matrix, not an exact one).
    pub sinkhorn_tolerance: T,
    /// A model-image pair is a correspondence at the end when its assignment exceeds this and
    /// is the largest of its row and column.
    pub match_threshold: T,
}

impl<T: Real> SoftPositOptions<T> {
    /// The paper's settings, given in pixels (noise 1 px, `beta0 = 0.0004 px^-2`, final
    /// `0.5 px^-2`), converted to normalized image units for a camera of focal length
    /// `focal_px` (pixels).
    ///
    /// ```
    /// use pose_core::softposit::SoftPositOptions;
    /// let o = SoftPositOptions::<f64>::for_focal(500.0);
    /// assert_eq!(o.noise, 1.0 / 500.0);
    /// ```
    pub fn for_focal(focal_px: T) -> Self {
        let f2 = focal_px * focal_px;
        Self {
            noise: T::one() / focal_px,
            beta0: T::lit(0.0004) * f2,
            beta_final: T::lit(0.5) * f2,
            beta_update: T::lit(1.05),
            sinkhorn_iterations: 20,
            sinkhorn_tolerance: T::lit(1e-3),
            match_threshold: T::lit(0.5),
        }
    }
}

impl<T: Real> Default for SoftPositOptions<T> {
    /// [`SoftPositOptions::for_focal`] of an 800 px camera.
    fn default() -> Self {
        Self::for_focal(T::lit(800.0))
    }
}

/// A SoftPOSIT solution.
///
/// ```
/// use pose_core::softposit::{softposit, workspace_len, SoftPositOptions};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::identity(), Vector3::new(0.0, 0.0, 8.0));
/// let model: Vec<Vector3<f64>> = (0..8).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.3 * f).cos(), (0.7 * f).sin()) }).collect();
/// let image: Vec<Vector2<f64>> = model.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let mut ws = vec![0.0; workspace_len(8, 8)];
/// let r = softposit(&model, &image, &[truth], &SoftPositOptions::default(), &mut ws).unwrap();
/// assert_eq!((r.matches, r.start), (8, 0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoftPositResult<T> {
    /// `camera_from_world` (model frame to camera).
    pub pose: Se3<T>,
    /// Correspondences found (read them with [`correspondence`]).
    pub matches: usize,
    /// RMS image distance of the matched pairs (normalized units).
    pub rms: T,
    /// Which of the initial poses led to it.
    pub start: usize,
}

/// Numbers of workspace for `m` model and `k` image features: two `(k + 1) x (m + 1)`
/// assignments (the best run's, first, and the current run's).
///
/// ```
/// use pose_core::softposit::workspace_len;
/// assert_eq!(workspace_len(30, 20), 2 * 21 * 31); // two (K + 1) x (M + 1) assignments
/// ```
pub fn workspace_len(m: usize, k: usize) -> usize {
    2 * assignment_len(m, k)
}

fn assignment_len(m: usize, k: usize) -> usize {
    (k + 1) * (m + 1)
}

/// The model feature matched to image feature `j` in the final assignment (after
/// [`softposit`] or [`softposit_lines`] returned), or `None`.
///
/// ```
/// use pose_core::softposit::correspondence;
/// // A hand-made 2 x 2 assignment (rows: image features, columns: model features + slack).
/// let ws = [0.1_f64, 0.9, 0.0, 0.8, 0.1, 0.1, 0.0, 0.0, 0.0];
/// assert_eq!(correspondence(&ws, 2, 2, 0, 0.5), Some(1));
/// assert_eq!(correspondence(&ws, 2, 2, 1, 0.5), Some(0));
/// assert_eq!(correspondence(&ws, 2, 2, 1, 0.9), None); // below the threshold
/// ```
pub fn correspondence<T: Real>(workspace: &[T], m: usize, k: usize, j: usize, threshold: T) -> Option<usize> {
    let cols = m + 1;
    let row = &workspace[j * cols..j * cols + m];
    let (best, v) =
        row.iter().enumerate().fold((0, T::zero()), |b, (i, x)| if *x > b.1 { (i, *x) } else { b });
    if v <= threshold {
        return None;
    }
    // Also the largest of its column.
    for jj in 0..k {
        if jj != j && workspace[jj * cols + best] > v {
            return None;
        }
    }
    Some(best)
}

/// Sinkhorn: rows `0..k` and columns `0..m` normalised alternately (the slack row `k` and column
/// `m` take the rest), until the largest change is below `tol` or `iters` passes.
fn sinkhorn<T: Real>(a: &mut [T], m: usize, k: usize, iters: usize, tol: T) {
    let cols = m + 1;
    for _ in 0..iters {
        let mut change = T::zero();
        for j in 0..k {
            let row = &mut a[j * cols..(j + 1) * cols];
            let s: T = row.iter().fold(T::zero(), |s, x| s + *x);
            if s > T::zero() {
                for x in row.iter_mut() {
                    *x /= s;
                }
                change = change.max((s - T::one()).abs());
            }
        }
        for c in 0..m {
            let mut s = T::zero();
            for j in 0..=k {
                s += a[j * cols + c];
            }
            if s > T::zero() {
                for j in 0..=k {
                    a[j * cols + c] /= s;
                }
                change = change.max((s - T::one()).abs());
            }
        }
        if change <= tol {
            break;
        }
    }
}

/// The pose from the weighted POSIT solution `Q1`, `Q2` (homogeneous 4-vectors).
fn pose_from_q<T: Real>(q1: &Vector4<T>, q2: &Vector4<T>) -> Option<Se3<T>> {
    let (i, j) = (q1.xyz(), q2.xyz());
    let (ni, nj) = (i.norm(), j.norm());
    if !(ni > T::zero() && nj > T::zero()) {
        return None;
    }
    let s = (ni * nj).fsqrt();
    let (r1, r2) = (i / ni, j / nj);
    let r =
        Rotation::project(&Matrix3::from_rows(&[r1.transpose(), r2.transpose(), r1.cross(&r2).transpose()]))
            .ok()?;
    Some(Se3::new(r, Vector3::new(q1.w / s, q2.w / s, T::one() / s)))
}

/// The scaled-orthographic projection of a model point at a pose with correction `w`:
/// `(Q1 . P, Q2 . P)` and the scaled image point `w (x, y)`.
#[inline]
fn sop<T: Real>(pose: &Se3<T>, p: &Vector3<T>) -> (Vector2<T>, T) {
    let r = pose.rotation.matrix();
    let tz = pose.translation.z;
    let u = Vector2::new(
        (r.row(0).transpose().dot(p) + pose.translation.x) / tz,
        (r.row(1).transpose().dot(p) + pose.translation.y) / tz,
    );
    let w = r.row(2).transpose().dot(p) / tz + T::one();
    (u, w)
}

fn check_opts<T: Real>(o: &SoftPositOptions<T>) -> Result<()> {
    let ok = |x: T| x.finite() && x > T::zero();
    if !(ok(o.noise) && ok(o.beta0) && ok(o.beta_final) && o.beta_update > T::one() && o.beta_update.finite())
    {
        return Err(Error::InvalidArgument {
            what: "SoftPOSIT options",
            reason: "noise, beta0, beta_final must be positive and beta_update above 1",
        });
    }
    Ok(())
}

/// Pose and correspondences from model points and unordered normalized image points, from
/// each of `initial` poses (at least one); see the module docs. `workspace` holds
/// [`workspace_len`]`(M, K)` numbers and, on return, the winning run's assignment.
///
/// ```
/// use pose_core::softposit::{softposit, workspace_len, correspondence, SoftPositOptions};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.2, -0.1, 0.1)).unwrap(), Vector3::new(0.0, 0.0, 8.0));
/// let model: Vec<Vector3<f64>> = (0..12).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.3 * f).cos(), (0.7 * f).sin()) }).collect();
/// // The image points in another order.
/// let image: Vec<Vector2<f64>> = (0..12).rev().map(|i| { let c = truth * model[i]; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let start = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 8.5));
/// let mut ws = vec![0.0; workspace_len(12, 12)];
/// let r = softposit(&model, &image, &[start], &SoftPositOptions::default(), &mut ws).unwrap();
/// assert!(r.pose.rotation.angle_to(&truth.rotation) < 1e-3);
/// assert_eq!(correspondence(&ws, 12, 12, 0, 0.5), Some(11));
/// ```
pub fn softposit<T: Real>(
    model: &[Vector3<T>],
    image: &[Vector2<T>],
    initial: &[Se3<T>],
    opt: &SoftPositOptions<T>,
    workspace: &mut [T],
) -> Result<SoftPositResult<T>> {
    let (m, k) = (model.len(), image.len());
    if m < 4 || k < 4 {
        return Err(Error::TooFewPoints { needed: 4, got: m.min(k) });
    }
    if model.iter().any(|p| !all_finite(p.as_slice())) || image.iter().any(|p| !all_finite(p.as_slice())) {
        return Err(Error::NonFinite { what: "SoftPOSIT points" });
    }
    solve(&Points { model, image }, initial, opt, workspace)
}

/// What the annealing driver needs of a kind of feature (points, lines): the squared
/// distances that drive the assignment, the terms of the weighted POSIT step, and the error
/// of a final correspondence.
trait Features<T: Real> {
    /// Squared distances summed per model-image pair (`alpha` scales with it: 1 for a point,
    /// 4 for a segment's end points and feet).
    const DISTANCES: usize;
    /// Model features `M` and image features `K`.
    fn counts(&self) -> (usize, usize);
    /// `out(j, d2)` for every image feature `j`: model feature `c`'s squared distance to it at
    /// `pose`.
    fn distances<F: FnMut(usize, T)>(&self, pose: &Se3<T>, c: usize, out: F);
    /// Adds model feature `c`'s terms to the weighted POSIT step, `weight(j)` its assignment
    /// to image feature `j`.
    fn posit_terms<W: Fn(usize) -> T>(&self, pose: &Se3<T>, c: usize, weight: W, step: &mut PositStep<T>);
    /// The squared reprojection error of the correspondence `(c, j)` at `pose` and its number
    /// of terms; `None` when the model feature is behind the camera.
    fn match_error(&self, pose: &Se3<T>, c: usize, j: usize) -> Option<(T, usize)>;
}

/// The sums of one weighted POSIT step: `L = sum m P P^T`, `b1 = sum m w x P`, `b2 = sum m w y P`.
struct PositStep<T: Real> {
    l: Matrix4<T>,
    b1: Vector4<T>,
    b2: Vector4<T>,
}

impl<T: Real> PositStep<T> {
    /// A model point `p` with correction `w`, matched to image point `(sx, sy) / total` with
    /// total weight `total` (the weighted sums of the image coordinates given).
    #[inline]
    fn add(&mut self, p: &Vector3<T>, w: T, total: T, sx: T, sy: T) {
        let ph = p.push(T::one());
        self.l += ph * ph.transpose() * total;
        self.b1 += ph * (w * sx);
        self.b2 += ph * (w * sy);
    }
}

struct Points<'a, T> {
    model: &'a [Vector3<T>],
    image: &'a [Vector2<T>],
}

impl<T: Real> Features<T> for Points<'_, T> {
    const DISTANCES: usize = 1;
    fn counts(&self) -> (usize, usize) {
        (self.model.len(), self.image.len())
    }
    fn distances<F: FnMut(usize, T)>(&self, pose: &Se3<T>, c: usize, mut out: F) {
        let (u, w) = sop(pose, &self.model[c]);
        for (j, x) in self.image.iter().enumerate() {
            out(j, (u - x * w).norm_squared());
        }
    }
    fn posit_terms<W: Fn(usize) -> T>(&self, pose: &Se3<T>, c: usize, weight: W, step: &mut PositStep<T>) {
        let p = &self.model[c];
        let (_, w) = sop(pose, p);
        let (mut total, mut sx, mut sy) = (T::zero(), T::zero(), T::zero());
        for (j, x) in self.image.iter().enumerate() {
            let mjk = weight(j);
            total += mjk;
            sx += mjk * x.x;
            sy += mjk * x.y;
        }
        step.add(p, w, total, sx, sy);
    }
    fn match_error(&self, pose: &Se3<T>, c: usize, j: usize) -> Option<(T, usize)> {
        let q = pose.transform_point(&self.model[c]);
        (q.z > T::zero()).then(|| ((Vector2::new(q.x / q.z, q.y / q.z) - self.image[j]).norm_squared(), 1))
    }
}

/// The checks and the multi-start loop both variants share: every start annealed, the run
/// with the most correspondences (then the smallest error) kept, its assignment left at the
/// front of the workspace. A start whose run matches nothing yields no result.
fn solve<T: Real, F: Features<T>>(
    f: &F,
    initial: &[Se3<T>],
    opt: &SoftPositOptions<T>,
    workspace: &mut [T],
) -> Result<SoftPositResult<T>> {
    check_opts(opt)?;
    let (m, k) = f.counts();
    if workspace.len() < workspace_len(m, k) {
        return Err(Error::InvalidArgument { what: "workspace", reason: "needs 2 (K + 1)(M + 1) numbers" });
    }
    if initial.is_empty() {
        return Err(Error::InvalidArgument { what: "initial", reason: "at least one initial pose" });
    }
    let n = assignment_len(m, k);
    let (best_ws, run_ws) = workspace.split_at_mut(n);
    let mut best: Option<SoftPositResult<T>> = None;
    for (si, start) in initial.iter().enumerate() {
        let Some(pose) = anneal(f, start, opt, run_ws) else { continue };
        let Some((matches, rms)) = score(f, &pose, run_ws, opt.match_threshold) else { continue };
        if best.as_ref().is_none_or(|b| matches > b.matches || (matches == b.matches && rms < b.rms)) {
            best_ws.copy_from_slice(&run_ws[..n]);
            best = Some(SoftPositResult { pose, matches, rms, start: si });
        }
    }
    best.ok_or(Error::Degenerate { reason: "SoftPOSIT found no pose with a correspondence from any start" })
}

/// The deterministic annealing from `start` (the module docs' steps 1-3), the assignment in
/// `a`. `None` when the start is behind the camera.
fn anneal<T: Real, F: Features<T>>(
    f: &F,
    start: &Se3<T>,
    opt: &SoftPositOptions<T>,
    a: &mut [T],
) -> Option<Se3<T>> {
    let (m, k) = f.counts();
    let cols = m + 1;
    let alpha = T::lit(9.21 * F::DISTANCES as f64) * opt.noise * opt.noise;
    let mut pose = *start;
    if !(pose.translation.z > T::zero()) {
        return None;
    }
    let mut beta = opt.beta0;
    // The slack's prior weight (the paper initialises it to a constant; a small one keeps the
    // true matches dominant from the start).
    let slack = T::one() / T::from_count(m.max(k) + 1);
    // exp() of a large negative distance is 0; of a large positive one it is capped so that
    // Sinkhorn's sums stay finite.
    let cap = T::max_value().unwrap_or(T::one() / T::EPS);
    while beta <= opt.beta_final {
        // 1. The assignment at the current pose.
        for c in 0..m {
            f.distances(&pose, c, |j, d2| a[j * cols + c] = (-beta * (d2 - alpha)).exp().min(cap));
        }
        for j in 0..k {
            a[j * cols + m] = slack;
        }
        for c in 0..=m {
            a[k * cols + c] = slack;
        }
        sinkhorn(a, m, k, opt.sinkhorn_iterations, opt.sinkhorn_tolerance);
        if !all_finite(&a[..(k + 1) * cols]) {
            // The annealing broke down: the last pose stands (the score judges it).
            break;
        }
        // 2. The weighted POSIT step.
        let mut step = PositStep { l: Matrix4::zeros(), b1: Vector4::zeros(), b2: Vector4::zeros() };
        for c in 0..m {
            f.posit_terms(&pose, c, |j| a[j * cols + c], &mut step);
        }
        let next = step.l.try_inverse().and_then(|li| pose_from_q(&(li * step.b1), &(li * step.b2)));
        let Some(next) = next.filter(|p| all_finite(p.translation.as_slice()) && p.translation.z > T::zero())
        else {
            break;
        };
        pose = next;
        // 3. Anneal.
        beta *= opt.beta_update;
    }
    Some(pose)
}

/// The correspondences read from the final assignment and their RMS reprojection error;
/// `None` when there are none (in front of the camera).
fn score<T: Real, F: Features<T>>(f: &F, pose: &Se3<T>, a: &[T], thr: T) -> Option<(usize, T)> {
    let (m, k) = f.counts();
    let (mut n, mut terms, mut e) = (0usize, 0usize, T::zero());
    for j in 0..k {
        if let Some((err, t)) = correspondence(a, m, k, j, thr).and_then(|c| f.match_error(pose, c, j)) {
            n += 1;
            terms += t;
            e += err;
        }
    }
    (n > 0).then(|| (n, (e / T::from_count(terms)).fsqrt()))
}

/// A 3D model segment.
pub type ModelLine<T> = (Vector3<T>, Vector3<T>);
/// A 2D image segment (normalized coordinates), as a line detector such as LSD gives it.
pub type ImageLine<T> = (Vector2<T>, Vector2<T>);

/// The point of image segment `l` (extended to a line) nearest `q`, and the squared distance of
/// `q` to the segment itself (so a match far along the line costs more).
#[inline]
fn line_foot<T: Real>(l: &ImageLine<T>, q: &Vector2<T>) -> (Vector2<T>, T) {
    let d = l.1 - l.0;
    let len2 = d.norm_squared();
    let t = if len2 > T::zero() { (q - l.0).dot(&d) / len2 } else { T::zero() };
    let foot = l.0 + d * t;
    let tc = t.max(T::zero()).min(T::one());
    (foot, (q - (l.0 + d * tc)).norm_squared())
}

/// Squared distance of `q` to the infinite line through segment `l`.
#[inline]
fn line_dist2<T: Real>(l: &ImageLine<T>, q: &Vector2<T>) -> T {
    (q - line_foot(l, q).0).norm_squared()
}

/// SoftPOSIT with line features: model segments and unordered image segments. See the module
/// docs; the workspace and the result are as for [`softposit`], with lines in place of points.
///
/// ```
/// use pose_core::softposit::{softposit_lines, workspace_len, SoftPositOptions};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// // The 12 edges of a unit cube.
/// let c = |i: usize| Vector3::new((i & 1) as f64 - 0.5, ((i >> 1) & 1) as f64 - 0.5, ((i >> 2) & 1) as f64 - 0.5);
/// let edges: Vec<(Vector3<f64>, Vector3<f64>)> = (0..8).flat_map(|a| (0..3).map(move |b| (a, a ^ (1 << b))))
///     .filter(|(a, b)| a < b).map(|(a, b)| (c(a), c(b))).collect();
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.3, 0.2)).unwrap(), Vector3::new(0.0, 0.0, 6.0));
/// let proj = |p: Vector3<f64>| { let q = truth * p; Vector2::new(q.x / q.z, q.y / q.z) };
/// let image: Vec<_> = edges.iter().rev().map(|(a, b)| (proj(*a), proj(*b))).collect();
/// let start = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.5, 0.2, 0.3)).unwrap(), Vector3::new(0.0, 0.0, 6.5));
/// let mut ws = vec![0.0; workspace_len(12, 12)];
/// let r = softposit_lines(&edges, &image, &[start], &SoftPositOptions::default(), &mut ws).unwrap();
/// assert!(r.pose.rotation.angle_to(&truth.rotation) < 1e-2);
/// ```
pub fn softposit_lines<T: Real>(
    model: &[ModelLine<T>],
    image: &[ImageLine<T>],
    initial: &[Se3<T>],
    opt: &SoftPositOptions<T>,
    workspace: &mut [T],
) -> Result<SoftPositResult<T>> {
    let (m, k) = (model.len(), image.len());
    if m < 3 || k < 3 {
        return Err(Error::TooFewPoints { needed: 3, got: m.min(k) });
    }
    if model.iter().any(|(a, b)| !all_finite(a.as_slice()) || !all_finite(b.as_slice()))
        || image.iter().any(|(a, b)| !all_finite(a.as_slice()) || !all_finite(b.as_slice()))
    {
        return Err(Error::NonFinite { what: "SoftPOSIT lines" });
    }
    solve(&Lines { model, image }, initial, opt, workspace)
}

struct Lines<'a, T> {
    model: &'a [ModelLine<T>],
    image: &'a [ImageLine<T>],
}

impl<T: Real> Features<T> for Lines<'_, T> {
    const DISTANCES: usize = 4;
    fn counts(&self) -> (usize, usize) {
        (self.model.len(), self.image.len())
    }
    fn distances<F: FnMut(usize, T)>(&self, pose: &Se3<T>, c: usize, mut out: F) {
        let (pa, pb) = &self.model[c];
        let (ua, wa) = sop(pose, pa);
        let (ub, wb) = sop(pose, pb);
        let proj = (ua / wa, ub / wb);
        for (j, l) in self.image.iter().enumerate() {
            // The projected model end points' distances to the image line, and the image end
            // points' distances to the projected model segment: both vanish only for the
            // right pair, and an image segment shortened by occlusion still matches.
            out(
                j,
                line_dist2(l, &proj.0)
                    + line_dist2(l, &proj.1)
                    + line_foot(&proj, &l.0).1
                    + line_foot(&proj, &l.1).1,
            );
        }
    }
    fn posit_terms<W: Fn(usize) -> T>(&self, pose: &Se3<T>, c: usize, weight: W, step: &mut PositStep<T>) {
        // The virtual point pairs: each end point and its foot on each image line.
        let (pa, pb) = &self.model[c];
        for p in [pa, pb] {
            let (u, w) = sop(pose, p);
            let q = u / w;
            let (mut total, mut sx, mut sy) = (T::zero(), T::zero(), T::zero());
            for (j, l) in self.image.iter().enumerate() {
                let mjk = weight(j);
                if mjk == T::zero() {
                    continue;
                }
                let (foot, _) = line_foot(l, &q);
                total += mjk;
                sx += mjk * foot.x;
                sy += mjk * foot.y;
            }
            step.add(p, w, total, sx, sy);
        }
    }
    fn match_error(&self, pose: &Se3<T>, c: usize, j: usize) -> Option<(T, usize)> {
        let (pa, pb) = self.model[c];
        let (qa, qb) = (pose.transform_point(&pa), pose.transform_point(&pb));
        (qa.z > T::zero() && qb.z > T::zero()).then(|| {
            let l = &self.image[j];
            (
                line_foot(l, &Vector2::new(qa.x / qa.z, qa.y / qa.z)).1
                    + line_foot(l, &Vector2::new(qb.x / qb.z, qb.y / qb.z)).1,
                2,
            )
        })
    }
}
