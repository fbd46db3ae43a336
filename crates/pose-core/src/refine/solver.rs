//! The iteration loops of the patent's solver (see the parent module's docs).

use super::model::*;
use super::{
    Algorithm, Derivatives, JacobianStrategy, Loss, Observations, Options, PoseParametrization, Problem,
};
use super::{Polish, Solution, Termination, Update, POLISH_BELOW, SUBSET_FACTOR};
use crate::camera::Intrinsics;
use crate::linalg::{cholesky, cholesky_inverse, cholesky_solve, symmetric_eigen, Sym};
use crate::{real::all_finite, Error, Real, Result, Se3};
use nalgebra::{Matrix6, Vector2, Vector3};

/// What is observed of each point: the prediction `f(Q)` of the camera-frame point `Q` and its
/// Jacobian. `Copy` (a slice), so that the subset's views of a problem are the same type as the
/// problem and share one instance of the solver (as `&O` they doubled the firmware's `.text`).
trait Obs<T: Real, const R: usize>: Copy {
    fn observed(&self, i: usize) -> [T; R];
    /// Observations `start..start + L` (one bounds check for the chunk).
    #[inline(always)]
    fn observed_chunk<const L: usize>(&self, start: usize) -> [[T; R]; L] {
        core::array::from_fn(|l| self.observed(start + l))
    }
    /// `None` where the prediction is undefined (behind the camera).
    fn predict(q: &Vector3<T>) -> Option<[T; R]>;
    fn predict_jacobian(q: &Vector3<T>) -> [[T; 3]; R];
    /// Residual in pixels (for the report), given the residual `e`.
    fn pixel_sq(k: &Intrinsics<T>, e: &[T; R]) -> T;
}

#[derive(Clone, Copy)]
struct Image<'a, T>(&'a [Vector2<T>]);
impl<T: Real> Obs<T, 2> for Image<'_, T> {
    #[inline(always)]
    fn observed(&self, i: usize) -> [T; 2] {
        [self.0[i].x, self.0[i].y]
    }
    #[inline(always)]
    fn observed_chunk<const L: usize>(&self, start: usize) -> [[T; 2]; L] {
        let c = &self.0[start..start + L];
        core::array::from_fn(|l| [c[l].x, c[l].y])
    }
    #[inline(always)]
    fn predict(q: &Vector3<T>) -> Option<[T; 2]> {
        if !(q.z > T::zero()) {
            return None;
        }
        let iz = T::one() / q.z;
        Some([q.x * iz, q.y * iz])
    }
    #[inline(always)]
    fn predict_jacobian(q: &Vector3<T>) -> [[T; 3]; 2] {
        let iz = T::one() / q.z;
        let (x, y) = (q.x * iz, q.y * iz);
        [[iz, T::zero(), -x * iz], [T::zero(), iz, -y * iz]]
    }
    #[inline(always)]
    fn pixel_sq(k: &Intrinsics<T>, e: &[T; 2]) -> T {
        let u = k.fx * e[0] + k.skew * e[1];
        let v = k.fy * e[1];
        u * u + v * v
    }
}

#[derive(Clone, Copy)]
struct Points<'a, T>(&'a [Vector3<T>]);
impl<T: Real> Obs<T, 3> for Points<'_, T> {
    #[inline(always)]
    fn observed(&self, i: usize) -> [T; 3] {
        [self.0[i].x, self.0[i].y, self.0[i].z]
    }
    #[inline(always)]
    fn predict(q: &Vector3<T>) -> Option<[T; 3]> {
        Some([q.x, q.y, q.z])
    }
    #[inline(always)]
    fn predict_jacobian(_q: &Vector3<T>) -> [[T; 3]; 3] {
        let (z, o) = (T::zero(), T::one());
        [[o, z, z], [z, o, z], [z, z, o]]
    }
    fn pixel_sq(_k: &Intrinsics<T>, _e: &[T; 3]) -> T {
        T::zero()
    }
}

/// Unit rays: the chord residual `b - q / |q|` (see [`Observations::Bearings`]).
#[derive(Clone, Copy)]
struct Rays<'a, T>(&'a [Vector3<T>]);
impl<T: Real> Obs<T, 3> for Rays<'_, T> {
    #[inline(always)]
    fn observed(&self, i: usize) -> [T; 3] {
        [self.0[i].x, self.0[i].y, self.0[i].z]
    }
    #[inline(always)]
    fn predict(q: &Vector3<T>) -> Option<[T; 3]> {
        let n = q.norm_squared().fsqrt();
        if !(n > T::zero()) {
            return None;
        }
        Some([q.x / n, q.y / n, q.z / n])
    }
    #[inline(always)]
    fn predict_jacobian(q: &Vector3<T>) -> [[T; 3]; 3] {
        // d (q / |q|) / dq = (I - u u^T) / |q|.
        let n = q.norm_squared().fsqrt();
        let u = q / n;
        core::array::from_fn(|r| {
            core::array::from_fn(|c| ((if r == c { T::one() } else { T::zero() }) - u[r] * u[c]) / n)
        })
    }
    /// The angle in pixels at the image centre (the chord's length times the geometric mean
    /// focal length): for a fisheye lens, whose radius grows with the angle, the pixel error to
    /// first order.
    fn pixel_sq(k: &Intrinsics<T>, e: &[T; 3]) -> T {
        (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) * k.fx * k.fy
    }
}

/// Numbers of workspace [`refine_in`] needs for a problem: `N x rows x dof` for the fixed
/// strategies (the stored `J` or `Jp`), 0 for the updated one and where the iteration runs on
/// a subset ([`Options::subset_points`]: the subset iterates on the updated Jacobian, the
/// finish on the first pass's `J^T J`, and should the subset fail, every point is solved by
/// the updated LM; none of them stores a Jacobian). Where a subset's finish over every point
/// runs in SIMD lanes (2D-3D, se(3), not on 32-bit ARM), `3 N` more: the points' coordinates
/// as three columns, which its passes read without gathering each point's three numbers
/// (21 % of a pass at N = 10,000). A workspace without them is used as before.
///
/// ```
/// use pose_core::refine::{workspace_len, Options, Problem};
/// use nalgebra::{Vector2, Vector3};
/// let (p, m) = ([Vector3::<f64>::zeros(); 10], [Vector2::zeros(); 10]);
/// assert_eq!(workspace_len(&Problem::pnp(&p, &m), &Options::default()), 10 * 2 * 6);
/// assert_eq!(workspace_len(&Problem::pnp(&p, &m), &Options::method("lm").unwrap()), 0);
/// // 10,000 points: the subset of every 40th applies, and no Jacobian is stored.
/// let (p, m) = (vec![Vector3::<f64>::zeros(); 10_000], vec![Vector2::zeros(); 10_000]);
/// let columns = if cfg!(target_arch = "arm") { 0 } else { 3 * 10_000 };
/// assert_eq!(workspace_len(&Problem::pnp(&p, &m), &Options::default()), columns);
/// ```
pub fn workspace_len<T: Real>(problem: &Problem<'_, T>, options: &Options<T>) -> usize {
    if options.jacobian == JacobianStrategy::Updated
        || subset_stride(problem.len(), options).is_some()
        || whole_gauss_newton(problem.len(), options)
    {
        // No Jacobian is stored; the columns where a subset's finish reads them.
        return columns_len(problem, options);
    }
    let dof = if options.parametrization == PoseParametrization::Quaternion { 7 } else { 6 };
    problem.len() * problem.rows_per_point() * dof
}

/// The workspace of the columns ([`workspace_len`]) of a problem whose finish runs in lanes:
/// the closed-form pass's conditions ([`Passes::pass`]) on normalized image points.
fn columns_len<T: Real>(problem: &Problem<'_, T>, options: &Options<T>) -> usize {
    if matches!(problem.observations, Observations::Normalized(_)) {
        pnp_columns_len(problem.len(), options)
    } else {
        0
    }
}

/// [`columns_len`] of `n` normalized image points where the subset applies, else 0.
pub(crate) fn pnp_columns_len<T: Real>(n: usize, options: &Options<T>) -> usize {
    let lanes = LANES > 1
        && subset_stride(n, options).is_some()
        && matches!(options.parametrization, PoseParametrization::Se3 | PoseParametrization::EulerR3)
        && options.update == Update::Compositional
        && options.derivatives == Derivatives::Analytic
        && matches!(options.loss, Loss::Squared);
    if lanes {
        3 * n
    } else {
        0
    }
}

/// `points` as three columns `x.., y.., z..` into `out` (`3 N` long).
fn fill_columns<T: Real>(points: &[Vector3<T>], out: &mut [T]) {
    let n = points.len();
    let (xs, rest) = out.split_at_mut(n);
    let (ys, zs) = rest.split_at_mut(n);
    for (((p, x), y), z) in points.iter().zip(xs).zip(ys).zip(zs) {
        (*x, *y, *z) = (p.x, p.y, p.z);
    }
}

/// [`fill_columns`], and whether every coordinate is finite (`0 x` summed in four lanes over the
/// columns, still in cache, is NaN for a NaN or an infinity, else 0): the pixel path's check of
/// the points and the finish's columns without a second read of the points.
#[cfg(feature = "alloc")]
pub(crate) fn fill_columns_finite<T: Real>(points: &[Vector3<T>], out: &mut [T]) -> bool {
    fill_columns(points, out);
    let z = T::zero();
    let mut acc = [z; 4];
    let cols = out[..3 * points.len()].chunks_exact(4);
    for x in cols.remainder() {
        acc[0] += z * *x;
    }
    for c in cols {
        for l in 0..4 {
            acc[l] += z * c[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) == z
}

/// `sum |K e|^2`, the squared error in pixels, of normalized image points `m` at `pose` from
/// the points' columns, in the pass's lanes without `Q` and `g` (the AVX2 copy where the CPU
/// has it): the RMS of the planar target's pose that is not finished ([`Refined::Subset`]),
/// 6.8 us at N = 10,000 where `rms_px` through the camera took 12.5. `None` when a point is
/// behind the camera.
#[cfg(feature = "alloc")]
pub(crate) fn pixel_sq_columns<T: Real>(
    points: &[Vector3<T>],
    columns: &[T],
    m: &[Vector2<T>],
    k: &Intrinsics<T>,
    pose: &Se3<T>,
) -> Option<T> {
    let ctx = Ctx {
        points,
        stride: 1,
        finish: true,
        statistical_stop: false,
        weights: None,
        intrinsics: Some(*k),
        opt: Options::default(),
        obs: Image(m),
        columns: Columns::new(Some(columns).filter(|c| c.len() == 3 * points.len())),
    };
    crate::wide::run(
        #[inline(always)]
        || ctx.lanes_pnp_se3::<6, false, false, 2, false>(pose),
    )
    .map(|e| e.px)
}

/// The stride of [`Options::subset_points`]' subset when it applies to `n` points. Weights are
/// fine (RANSAC's refits weigh its inliers 1 and the rest 0): the subset takes its share of
/// each.
pub(crate) fn subset_stride<T: Real>(n: usize, opt: &Options<T>) -> Option<usize> {
    let m = opt.subset_points;
    (m > 0 && n >= SUBSET_FACTOR * m && matches!(opt.loss, Loss::Squared)).then(|| n.div_ceil(m))
}

/// The statistical stop of the updated LM below [`POLISH_BELOW`] points (f64): a step of at most
/// a sixty-fourth of a standard error (squared: 1/4096). Measured over 300 scenes per N (1 px,
/// callgrind of `examples/start_study.rs`, the baseline copy), against the step tolerance's stop: N = 6 / 10 / 15 / 20 / 29
/// cost 5 / 8.5 / 10 / 10.5 / 12 % fewer instructions, the median rotation error the same to
/// 0.1 %; on the peer comparison's scenes each pose within 0.001 degrees of cv2 ITERATIVE's at
/// the median (0.01 with 1/256, which saved twice as much but moved the median error of the
/// planar N = 6 table by 6 %: a few poses moved 0.05 degrees and more). N = 4 and 5 (two and
/// four degrees of freedom left for sigma^2) keep the step tolerance.
const SMALL_STOP: f64 = 1.0 / 4096.0;

/// Whether [`solve_starts`] runs the subset phase's iteration (Gauss-Newton on the updated
/// Jacobian with the statistical stop, here at an eighth of a standard error; Levenberg-Marquardt
/// when its first step raises the cost) on every point, with no finish: from [`POLISH_BELOW`]
/// points up to where the subset applies, squared loss, [`Options::subset_points`] not 0 (the
/// named patent iterations set it to 0 and run as the patent writes them). Measured (300 scenes
/// per cell, 1 px, N = 30 / 100 / 300; the cost's excess over the optimum in standard errors):
/// the patent's fixed Jacobian stops 0.02 of them from the optimum at the median (its bias) and
/// up to 0.59, this iteration within its stop everywhere (test
/// `whole_gauss_newton_reaches_the_optimum`: 0.26 for the patent's, at most 0.15 asserted for
/// this one); callgrind, the whole solve from pixels: non-planar N = 100 / 300 147.0 -> 108.4 k
/// / 306.9 -> 189.9 k, planar 213.4 -> 155.2 k / 566.5 -> 387.6 k (ARCHITECTURE.md, "Large N").
///
/// f64 only: in f32 at 50 object sizes away (`examples/numerical_limits.rs`' AR working points,
/// 1 px) it stopped with a translation error 6 % above f64's, where the fixed Jacobian with its
/// polish stays within 1 % (that test); the firmware's f32 solve keeps the patent's iteration.
pub(crate) fn whole_gauss_newton<T: Real>(n: usize, opt: &Options<T>) -> bool {
    T::EPS < T::lit(1e-10)
        && opt.subset_points > 0
        && matches!(opt.loss, Loss::Squared)
        && n >= POLISH_BELOW
        && subset_stride(n, opt).is_none()
}

/// The options a planar target of `n` points is refined with: [`Options::subset_points`] `m`
/// grown, from [`SUBSET_GROWTH`] `m` points on, to `sqrt(n m / SUBSET_GROWTH)`.
///
/// The finish's first step from the subset's optimum has a Mahalanobis length `M ~ sqrt(6 n / k)`
/// over every point and a relative size `nu ~ 1 / sqrt(k)` (the subset's standard error), and
/// the step after it measured 2-9 `M nu` standard errors (BENCHMARKS.md, "The subset's size"):
/// with `k` fixed that grows as `sqrt(n)`, and `k ~ sqrt(n)` keeps it constant. A planar
/// target's pose is the worse conditioned (its `M nu` at N = 10,000, 1 px: up to 2.7, a
/// non-planar box's 0.18), so it took three and more finishing passes there; the non-planar
/// box's finish takes two either way, and a larger subset only costs it (+3.5 % at N = 10,000).
#[cfg(feature = "alloc")]
pub(crate) fn planar_subset<T: Real>(n: usize, options: &Options<T>) -> Options<T> {
    let m = options.subset_points;
    Options { subset_points: m.max((n.saturating_mul(m) / SUBSET_GROWTH).isqrt()), ..*options }
}

/// From this many times [`Options::subset_points`] a planar target's subset grows as `sqrt(N)`.
#[cfg(feature = "alloc")]
const SUBSET_GROWTH: usize = 20;

/// Refines `initial` (`camera_from_world`) with the patent's solver, using `workspace` (at
/// least [`workspace_len`] numbers) for the fixed Jacobian. See the module docs.
///
/// ```
/// use pose_core::refine::{refine_in, workspace_len, Options, Problem};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let start = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.15, 0.15, -0.05)).unwrap(), Vector3::new(0.0, 0.1, 5.2));
/// let problem = Problem::pnp(&pts, &m);
/// let options = Options::method("gn-fixed-pinv").unwrap();
/// let mut ws = vec![0.0; workspace_len(&problem, &options)];
/// let s = refine_in(&problem, &start, &options, &mut ws).unwrap();
/// assert!(s.pose.rotation.angle_to(&truth.rotation) < 1e-10 && s.rms < 1e-12);
/// ```
pub fn refine_in<T: Real>(
    problem: &Problem<'_, T>,
    initial: &Se3<T>,
    options: &Options<T>,
    workspace: &mut [T],
) -> Result<Solution<T>> {
    problem.validate()?;
    refine_validated(problem, initial, options, workspace, Finish::Every)
}

/// [`refine_in`] for a problem that passed `validate` (the callers that validated it already:
/// each check is a pass over every point). Inlined, as is the dispatch below, so that a caller
/// whose options are constants keeps one instance of the solver (the Cortex-M4's `.text`
/// grew by 118 KB when it was not: every parametrization's and update's `run`).
#[inline(always)]
pub(crate) fn refine_validated<T: Real>(
    problem: &Problem<'_, T>,
    initial: &Se3<T>,
    options: &Options<T>,
    workspace: &mut [T],
    finish: Finish,
) -> Result<Solution<T>> {
    refine_columns(problem, initial, options, None, workspace, finish)
}

/// [`refine_validated`] with the points' columns already filled (see [`refine_starts_columns`]).
#[inline(always)]
pub(crate) fn refine_columns<T: Real>(
    problem: &Problem<'_, T>,
    initial: &Se3<T>,
    options: &Options<T>,
    columns: Option<&[T]>,
    workspace: &mut [T],
    finish: Finish,
) -> Result<Solution<T>> {
    let mut out = [Refined::Failed(Error::Degenerate { reason: "no start was refined" })];
    refine_starts_columns(
        problem,
        core::slice::from_ref(initial),
        options,
        columns,
        workspace,
        &mut out,
        finish,
    )?;
    match out[0] {
        // A lone start has the lowest subset cost: it is always finished (solve_starts).
        Refined::Every(s) | Refined::Subset(s) => Ok(s),
        Refined::Failed(e) => Err(e),
    }
}

/// [`refine_validated`] from each of `starts` (both branches of a planar target), into `out`
/// (as long as `starts`): a start whose subset optimum is clearly worse than another's is left
/// there ([`Refined::Subset`]; see [`solve_starts`]). The error is the options' or the
/// workspace's; each start's own failure is in `out`.
/// `columns`, where given, are the points already filled as columns ([`fill_columns_finite`],
/// `3 N` numbers), which the passes over every point read; the workspace then needs none.
#[inline(always)]
pub(crate) fn refine_starts_columns<T: Real>(
    problem: &Problem<'_, T>,
    starts: &[Se3<T>],
    options: &Options<T>,
    columns: Option<&[T]>,
    workspace: &mut [T],
    out: &mut [Refined<T>],
    finish: Finish,
) -> Result<()> {
    check_options(options)?;
    let columns = columns.filter(|c| LANES > 1 && c.len() == 3 * problem.len());
    // The columns are optional: a workspace without them is used as before.
    let full = workspace_len(problem, options);
    let need = if LANES > 1 && subset_stride(problem.len(), options).is_some() { 0 } else { full };
    if workspace.len() < need {
        return Err(Error::InvalidArgument {
            what: "workspace",
            reason: "shorter than workspace_len(problem, options)",
        });
    }
    let len = full.min(workspace.len());
    let ws = &mut workspace[..len];
    // Polish::Auto below POLISH_BELOW points: T1 is too often poor for a fixed Jacobian, and its
    // iterations might leave T1's basin before failing; the updated LM from T1 is the polish
    // from the start (and at these sizes costs a few microseconds).
    let small = *options;
    let small_lm = options.polish == Polish::Auto
        && problem.len() < POLISH_BELOW
        && options.jacobian != JacobianStrategy::Updated;
    let options = if small_lm {
        &Options { algorithm: Algorithm::LevenbergMarquardt, jacobian: JacobianStrategy::Updated, ..small }
    } else {
        options
    };
    // That LM stops, in f64, within a sixty-fourth of a standard error of the optimum
    // ([`SMALL_STOP`]; `whole_gauss_newton` from 30 points stops at an eighth) rather than at the
    // step tolerance, whose last iterations moved nothing that matters.
    // Not in f32, whose solves keep the patent's stops (the firmware's digests).
    // One start only: between the two branches of a planar target, whose costs can be that
    // close, the lower cost must be the optimum's (with both refined so, the median rotation
    // error of 300 planar scenes at N = 6 moved by 6 %).
    let statistical_stop = small_lm
        && T::EPS < T::lit(1e-10)
        && options.subset_points > 0
        && problem.len() >= 6
        && starts.len() == 1;
    fn ctx<'a, T: Copy, O>(
        problem: &Problem<'a, T>,
        opt: &Options<T>,
        obs: O,
        statistical_stop: bool,
        columns: Columns<'a, T>,
    ) -> Ctx<'a, T, O> {
        Ctx {
            points: problem.points,
            stride: 1,
            finish: false,
            statistical_stop,
            weights: problem.weights,
            intrinsics: problem.intrinsics,
            opt: *opt,
            obs,
            columns,
        }
    }
    use PoseParametrization as P;
    use Update as U;
    match problem.observations {
        Observations::Normalized(m) => {
            let c = ctx(problem, options, Image(m), statistical_stop, Columns::new(columns));
            match (options.parametrization, options.update) {
                (P::Se3, U::Compositional) => {
                    solve_starts::<T, 2, 6, Se3Compositional, _>(&c, starts, ws, out, finish)
                }
                (P::Se3, U::Additive) => solve_starts::<T, 2, 6, Se3Additive, _>(&c, starts, ws, out, finish),
                (P::EulerR3, U::Compositional) => {
                    solve_starts::<T, 2, 6, EulerCompositional, _>(&c, starts, ws, out, finish)
                }
                (P::EulerR3, U::Additive) => {
                    solve_starts::<T, 2, 6, EulerAdditive, _>(&c, starts, ws, out, finish)
                }
                (P::Quaternion, U::Compositional) => {
                    solve_starts::<T, 2, 7, QuaternionCompositional, _>(&c, starts, ws, out, finish)
                }
                (P::Quaternion, U::Additive) => {
                    solve_starts::<T, 2, 7, QuaternionAdditive, _>(&c, starts, ws, out, finish)
                }
            }
        }
        // One parametrization for the rays (the default's): each instance of the solver is
        // kilobytes of the firmware's .text.
        Observations::Bearings(b) => match (options.parametrization, options.update) {
            (P::Se3, U::Compositional) => solve_starts::<T, 3, 6, Se3Compositional, _>(
                &ctx(problem, options, Rays(b), false, Columns::NONE),
                starts,
                ws,
                out,
                finish,
            ),
            _ => {
                return Err(Error::InvalidArgument {
                    what: "options",
                    reason: "bearing observations take the se(3) compositional update (the default)",
                })
            }
        },
        Observations::Points(q) => {
            let c = ctx(problem, options, Points(q), false, Columns::NONE);
            match (options.parametrization, options.update) {
                (P::Se3, U::Compositional) => {
                    solve_starts::<T, 3, 6, Se3Compositional, _>(&c, starts, ws, out, finish)
                }
                (P::Se3, U::Additive) => solve_starts::<T, 3, 6, Se3Additive, _>(&c, starts, ws, out, finish),
                (P::EulerR3, U::Compositional) => {
                    solve_starts::<T, 3, 6, EulerCompositional, _>(&c, starts, ws, out, finish)
                }
                (P::EulerR3, U::Additive) => {
                    solve_starts::<T, 3, 6, EulerAdditive, _>(&c, starts, ws, out, finish)
                }
                (P::Quaternion, U::Compositional) => {
                    solve_starts::<T, 3, 7, QuaternionCompositional, _>(&c, starts, ws, out, finish)
                }
                (P::Quaternion, U::Additive) => {
                    solve_starts::<T, 3, 7, QuaternionAdditive, _>(&c, starts, ws, out, finish)
                }
            }
        }
    }
    Ok(())
}

/// [`refine_in`] with a workspace it allocates (feature `alloc`).
#[cfg(feature = "alloc")]
pub fn refine<T: Real>(
    problem: &Problem<'_, T>,
    initial: &Se3<T>,
    options: &Options<T>,
) -> Result<Solution<T>> {
    T::with_scratch(workspace_len(problem, options), |ws| refine_in(problem, initial, options, ws))
}

fn check_options<T: Real>(o: &Options<T>) -> Result<()> {
    let bad = |what, reason| Err(Error::InvalidArgument { what, reason });
    let ok = |x: T| x.finite() && x >= T::zero();
    if !ok(o.step_tolerance) || !ok(o.cost_tolerance) {
        return bad("tolerance", "must be finite and >= 0");
    }
    if !(o.lambda_initial.finite() && o.lambda_initial > T::zero()) {
        return bad("lambda_initial", "must be finite and > 0");
    }
    match o.loss {
        Loss::Squared => {}
        Loss::Huber(k) | Loss::Cauchy(k) => {
            if !(k.finite() && k > T::zero()) {
                return bad("loss", "the robust scale must be finite and > 0");
            }
            if matches!(o.jacobian, JacobianStrategy::FixedPseudoInverse | JacobianStrategy::FixedEigen) {
                return bad(
                    "loss",
                    "robust losses reweight J^T J every iteration, which figs. 7, 9 and 10 precompute; \
                     use the Fixed or Updated strategy",
                );
            }
        }
    }
    Ok(())
}

struct Ctx<'a, T, O> {
    points: &'a [Vector3<T>],
    /// The points taken: every `stride`-th (the subset phase of [`refine_in`]); 1 for all.
    /// Workspace rows are numbered within the subset, observations and weights by the original
    /// index.
    stride: usize,
    /// The finishing phase after a subset: Gauss-Newton on the first pass's `Q` with the
    /// gradient updated.
    finish: bool,
    /// The iteration stops when the remaining step is within a quarter of a standard error
    /// (the finish, and the subset phase, whose iterate the finish refines anyway).
    statistical_stop: bool,
    weights: Option<&'a [T]>,
    intrinsics: Option<Intrinsics<T>>,
    opt: Options<T>,
    obs: O,
    /// The points as columns `x.., y.., z..` ([`workspace_len`]), for the lanes of a pass over
    /// every point; none reads `points`.
    columns: Columns<'a, T>,
}

/// [`Ctx::columns`]: the columns where there are lanes to read them; on 32-bit ARM, which has
/// none, nothing (the field's copies in every `Ctx` were 470 bytes of the firmware's `.text`).
#[derive(Clone, Copy)]
struct Columns<'a, T>(#[cfg(not(target_arch = "arm"))] Option<&'a [T]>, core::marker::PhantomData<&'a [T]>);

impl<'a, T> Columns<'a, T> {
    const NONE: Self = Self(
        #[cfg(not(target_arch = "arm"))]
        None,
        core::marker::PhantomData,
    );
    /// `c`, kept where there are lanes.
    #[cfg_attr(target_arch = "arm", allow(unused_variables))]
    fn new(c: Option<&'a [T]>) -> Self {
        Self(
            #[cfg(not(target_arch = "arm"))]
            c,
            core::marker::PhantomData,
        )
    }
    fn get(&self) -> Option<&'a [T]> {
        #[cfg(not(target_arch = "arm"))]
        return self.0;
        #[cfg(target_arch = "arm")]
        None
    }
}

/// The sums of one pass over the points.
#[derive(Clone, Copy)]
struct Eval<T, const D: usize> {
    /// `sum w rho(s)`.
    cost: T,
    /// `sum w s` (weighted squared residuals, for sigma^2).
    wsq: T,
    /// `sum s` (unweighted).
    sq: T,
    /// `sum |K e|^2` in pixels.
    px: T,
    /// `J^T W e` (or, for the pseudo-inverse pass, the step `d` itself).
    g: [T; D],
    /// `J^T W J` when the pass forms it.
    q: Sym<T, D>,
}

impl<T, O> Ctx<'_, T, O> {
    /// `(original index, point)` of every point taken.
    #[inline(always)]
    fn taken(&self) -> impl Iterator<Item = (usize, &Vector3<T>)> + '_ {
        // By index: `enumerate().step_by()` on the slice walked every point it skipped
        // (callgrind: a pass over 250 of 10,000 points cost as much as one over all).
        let stride = self.stride;
        (0..self.count()).map(move |k| (k * stride, &self.points[k * stride]))
    }
    /// How many points are taken.
    fn count(&self) -> usize {
        self.points.len().div_ceil(self.stride)
    }
}

impl<T: Real, O> Ctx<'_, T, O> {
    /// The 2D-3D se(3) pass in [`FullSums`]' lanes: `J^T J` when `Q`, `J^T e` and the sums of
    /// `e e^T` always (without `Q`, the finish's gradient pass); weighted when `W`.
    // Inlined into the pass, so that the pass's AVX2 copy (`crate::wide`) vectorises it too.
    #[cfg_attr(not(target_arch = "arm"), inline(always))]
    fn lanes_pnp_se3<const D: usize, const Q: bool, const W: bool, const R: usize, const G: bool>(
        &self,
        pose: &Se3<T>,
    ) -> Option<Eval<T, D>>
    where
        O: Obs<T, R>,
    {
        let m = pose.rotation.matrix();
        let (r00, r01, r02) = (m[(0, 0)], m[(0, 1)], m[(0, 2)]);
        let (r10, r11, r12) = (m[(1, 0)], m[(1, 1)], m[(1, 2)]);
        let (r20, r21, r22) = (m[(2, 0)], m[(2, 1)], m[(2, 2)]);
        let (tx, ty, tz) = (pose.translation.x, pose.translation.y, pose.translation.z);
        let weight = |i: usize| if W { self.weights.map_or(T::one(), |w| w[i]) } else { T::one() };
        let mut acc = FullSums::<T, LANES>::zero();
        let mut tail = FullSums::<T, 1>::zero();
        let mut in_front = true;
        let cam = |p: &Vector3<T>| {
            (
                r00 * p.x + r01 * p.y + r02 * p.z + tx,
                r10 * p.x + r11 * p.y + r12 * p.z + ty,
                r20 * p.x + r21 * p.y + r22 * p.z + tz,
            )
        };
        // Lanes filled straight from the chunk (a lane array written point by point at a
        // run-time index went through the stack and stalled every load: 2.5x slower).
        let mut rest = 0;
        if let (true, 1, Some(cols)) = (LANES > 1, self.stride, self.columns.get()) {
            // The same lanes from the columns: four numbers a load, no gathering. (The three
            // branches' common tail in one inlined helper made the both-poses planar solve
            // 78 -> 94 us at N = 10,000, profile_pnp: it stays written out.)
            let n = self.points.len();
            let (xs, others) = cols.split_at(n);
            let (ys, zs) = others.split_at(n);
            rest = n - n % LANES;
            let chunks = xs.chunks_exact(LANES).zip(ys.chunks_exact(LANES)).zip(zs.chunks_exact(LANES));
            for (c, ((px, py), pz)) in chunks.enumerate() {
                // One coordinate an array (a closure returning all three was not inlined: a
                // call per point, scalar).
                let x3: [T; LANES] = core::array::from_fn(|l| r00 * px[l] + r01 * py[l] + r02 * pz[l] + tx);
                let y3: [T; LANES] = core::array::from_fn(|l| r10 * px[l] + r11 * py[l] + r12 * pz[l] + ty);
                let z3: [T; LANES] = core::array::from_fn(|l| r20 * px[l] + r21 * py[l] + r22 * pz[l] + tz);
                let o: [[T; R]; LANES] = self.obs.observed_chunk::<LANES>(c * LANES);
                let w: [T; LANES] = core::array::from_fn(|l| weight(c * LANES + l));
                for (z, w) in z3.iter().zip(&w) {
                    in_front &= *z > T::zero() || (W && *w == T::zero());
                }
                acc.add::<Q, W, G>(
                    x3,
                    y3,
                    z3,
                    core::array::from_fn(|l| o[l][0]),
                    core::array::from_fn(|l| o[l][1]),
                    w,
                );
            }
        } else if LANES > 1 && self.stride == 1 {
            let chunks = self.points.chunks_exact(LANES);
            rest = self.points.len() - chunks.remainder().len();
            for (c, chunk) in chunks.enumerate() {
                let q: [(T, T, T); LANES] = core::array::from_fn(|l| cam(&chunk[l]));
                let o: [[T; R]; LANES] = self.obs.observed_chunk::<LANES>(c * LANES);
                let w: [T; LANES] = core::array::from_fn(|l| weight(c * LANES + l));
                for ((_, _, z), w) in q.iter().zip(&w) {
                    in_front &= *z > T::zero() || (W && *w == T::zero());
                }
                acc.add::<Q, W, G>(
                    core::array::from_fn(|l| q[l].0),
                    core::array::from_fn(|l| q[l].1),
                    core::array::from_fn(|l| q[l].2),
                    core::array::from_fn(|l| o[l][0]),
                    core::array::from_fn(|l| o[l][1]),
                    w,
                );
            }
        } else if LANES > 1 {
            // A subset view: the same lanes over every `stride`-th point (one at a time they
            // cost twice as much, and at N = 1000 the subset phase is half the solve).
            let stride = self.stride;
            let chunks = self.count() / LANES;
            rest = chunks * LANES;
            for c in 0..chunks {
                let i: [usize; LANES] = core::array::from_fn(|l| (c * LANES + l) * stride);
                let q: [(T, T, T); LANES] = core::array::from_fn(|l| cam(&self.points[i[l]]));
                let o: [[T; R]; LANES] = core::array::from_fn(|l| self.obs.observed(i[l]));
                let w: [T; LANES] = core::array::from_fn(|l| weight(i[l]));
                for ((_, _, z), w) in q.iter().zip(&w) {
                    in_front &= *z > T::zero() || (W && *w == T::zero());
                }
                acc.add::<Q, W, G>(
                    core::array::from_fn(|l| q[l].0),
                    core::array::from_fn(|l| q[l].1),
                    core::array::from_fn(|l| q[l].2),
                    core::array::from_fn(|l| o[l][0]),
                    core::array::from_fn(|l| o[l][1]),
                    w,
                );
            }
        }
        // The points the lanes did not take (all of them for a subset view), one at a time.
        // By index from `rest` (`skip` on the mapped range visited every skipped point).
        let stride = self.stride;
        for (i, p) in (rest..self.count()).map(|k| (k * stride, &self.points[k * stride])) {
            let (x3, y3, z3) = cam(p);
            let w = weight(i);
            in_front &= z3 > T::zero() || (W && w == T::zero());
            let o = self.obs.observed(i);
            tail.add::<Q, W, G>([x3], [y3], [z3], [o[0]], [o[1]], [w]);
        }
        let mut ev = acc.eval::<D, W>(self.intrinsics.as_ref());
        let t = tail.eval::<D, W>(self.intrinsics.as_ref());
        ev.cost += t.cost;
        ev.wsq += t.wsq;
        ev.sq += t.sq;
        ev.px += t.px;
        for (a, b) in ev.g.iter_mut().zip(&t.g) {
            *a += *b;
        }
        for (ra, rb) in ev.q.iter_mut().zip(&t.q) {
            for (a, b) in ra.iter_mut().zip(rb) {
                *a += *b;
            }
        }
        if !in_front {
            return None;
        }
        Some(ev)
    }
}

impl<T: Real, const D: usize> Eval<T, D> {
    fn zero() -> Self {
        let z = T::zero();
        Self { cost: z, wsq: z, sq: z, px: z, g: [z; D], q: [[z; D]; D] }
    }
}

/// The closed-form 2D-3D pass ([`Passes::pass_pnp_se3`]), compiled twice on x86-64 with `std`:
/// for the baseline (SSE2: a lane of four f64 sums is two registers) and for AVX2 (one), the
/// copy chosen at run time by the CPU (`is_x86_feature_detected!`, which caches its answer).
/// The two give the same bits: Rust never contracts `a * b + c` into a fused multiply-add, so
/// only the registers' width differs (test `wide_pass_is_bitwise_the_baseline`). Measured
/// (ARCHITECTURE.md, "Large N"): non-planar N = 10,000, whole solve, 172.7 -> 136.5 us.
#[inline(never)]
fn pass_pnp_se3_dispatch<T: Real, O: Obs<T, R>, const R: usize, const D: usize>(
    ctx: &Ctx<'_, T, O>,
    pose: &Se3<T>,
    pass: Pass,
    ws: &mut [T],
) -> Option<Eval<T, D>> {
    // `pass_pnp_se3` is `#[inline(always)]`: the whole pass lands in the AVX2 copy.
    crate::wide::run(
        #[inline(always)]
        || ctx.pass_pnp_se3::<D>(pose, pass, ws),
    )
}

/// What a pass computes besides the cost.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pass {
    /// `g = J^T W e` with `J` from the workspace; `Q` too when reweighting.
    FixedGradient { with_q: bool },
    /// `d = sum Jp_i e_i` with `Jp` from the workspace.
    PseudoInverseStep,
    /// `J` at the state, `Q` and `g`; stored to the workspace when `store`.
    Full { store: bool },
    /// `g = J^T W e` with `J` at the state, no `Q` (the finish after a subset, which keeps
    /// the `Q` of its first pass).
    Gradient,
}

/// Per-point Jacobian rows and passes, generic over the observation's row count `R` (carried by
/// the `Obs` bound, so these are methods of a trait implemented for every `Ctx`).
trait Passes<T: Real, const R: usize> {
    fn rows<const D: usize, U: UpdateModel<T, D>>(
        &self,
        s: &U::State,
        p: &Vector3<T>,
        q: &Vector3<T>,
    ) -> Option<[[T; D]; R]>;
    fn pass<const D: usize, U: UpdateModel<T, D>>(
        &self,
        s: &U::State,
        pass: Pass,
        ws: &mut [T],
    ) -> Option<Eval<T, D>>;
    fn pass_pnp_se3<const D: usize>(&self, pose: &Se3<T>, pass: Pass, ws: &mut [T]) -> Option<Eval<T, D>>;
    fn unweighted_sq(&self, pose: &Se3<T>) -> T;
}

impl<T: Real, O: Obs<T, R>, const R: usize> Passes<T, R> for Ctx<'_, T, O> {
    /// `rows[r][k] = d f_r / d d_k` at the state.
    #[inline(always)]
    fn rows<const D: usize, U: UpdateModel<T, D>>(
        &self,
        s: &U::State,
        p: &Vector3<T>,
        q: &Vector3<T>,
    ) -> Option<[[T; D]; R]> {
        match self.opt.derivatives {
            Derivatives::Analytic => {
                let jf = O::predict_jacobian(q);
                let jq = U::point_jacobian(s, p, q);
                let mut out = [[T::zero(); D]; R];
                for r in 0..R {
                    for k in 0..D {
                        out[r][k] = jf[r][0] * jq[0][k] + jf[r][1] * jq[1][k] + jf[r][2] * jq[2][k];
                    }
                }
                Some(out)
            }
            Derivatives::CentralDifferences => {
                let h0 = T::EPS.powf(T::lit(1.0 / 3.0));
                let mut out = [[T::zero(); D]; R];
                for k in 0..D {
                    // Every model has its three translation-like parameters first; their step
                    // scales with the point's distance so that the difference is as well
                    // resolved in micrometres as in kilometres (regression `lm_in_kilometres`).
                    let h = if k < 3 { h0 * q.norm_squared().fsqrt() } else { h0 };
                    if !(h > T::zero()) {
                        return None;
                    }
                    let mut d = [T::zero(); D];
                    d[k] = h;
                    let fp = O::predict(&U::pose(&U::apply(s, &d)).transform_point(p))?;
                    d[k] = -h;
                    let fm = O::predict(&U::pose(&U::apply(s, &d)).transform_point(p))?;
                    for r in 0..R {
                        out[r][k] = (fp[r] - fm[r]) / (h + h);
                    }
                }
                Some(out)
            }
        }
    }

    /// The passes of the common case in closed form: 2D-3D, `dQ/dd = [I | -[q]x]`, analytic,
    /// squared loss. With `(x, y) = (X/Z, Y/Z)` the two rows of `J` are
    /// `[1/Z, 0, -x/Z, -x y, 1 + x^2, -y]` and `[0, 1/Z, -y/Z, -(1 + y^2), x y, x]`, and
    /// `J^T J` is summed over its 21 distinct entries. Only called with `R = 2`, `D = 6`, through
    /// [`pass_pnp_se3_dispatch`].
    #[inline(always)]
    fn pass_pnp_se3<const D: usize>(&self, pose: &Se3<T>, pass: Pass, ws: &mut [T]) -> Option<Eval<T, D>> {
        let m = pose.rotation.matrix();
        let (r00, r01, r02) = (m[(0, 0)], m[(0, 1)], m[(0, 2)]);
        let (r10, r11, r12) = (m[(1, 0)], m[(1, 1)], m[(1, 2)]);
        let (r20, r21, r22) = (m[(2, 0)], m[(2, 1)], m[(2, 2)]);
        let (tx, ty, tz) = (pose.translation.x, pose.translation.y, pose.translation.z);
        let one = T::one();
        let mut ev = Eval::<T, D>::zero();
        if matches!(pass, Pass::FixedGradient { .. } | Pass::PseudoInverseStep) && self.weights.is_none() {
            // The fixed strategies' iteration, the patent's hot loop: residual and J^T e (or
            // Jp e) with the stored rows, every sum in a register; the error in pixels from
            // the three sums of e e^T (|K e|^2 is linear in them).
            let z = T::zero();
            let (mut g0, mut g1, mut g2, mut g3, mut g4, mut g5) = (z, z, z, z, z, z);
            let (mut sxx, mut syy, mut sxy) = (z, z, z);
            let mut in_front = true;
            for ((i, p), j) in self.taken().zip(ws.chunks_exact(12)) {
                let x3 = r00 * p.x + r01 * p.y + r02 * p.z + tx;
                let y3 = r10 * p.x + r11 * p.y + r12 * p.z + ty;
                let z3 = r20 * p.x + r21 * p.y + r22 * p.z + tz;
                in_front &= z3 > z;
                let iz = one / z3;
                let o = self.obs.observed(i);
                let (ex, ey) = (o[0] - x3 * iz, o[1] - y3 * iz);
                sxx += ex * ex;
                syy += ey * ey;
                sxy += ex * ey;
                g0 += j[0] * ex + j[6] * ey;
                g1 += j[1] * ex + j[7] * ey;
                g2 += j[2] * ex + j[8] * ey;
                g3 += j[3] * ex + j[9] * ey;
                g4 += j[4] * ex + j[10] * ey;
                g5 += j[5] * ex + j[11] * ey;
            }
            if !in_front {
                return None;
            }
            let cost = sxx + syy;
            ev.cost = cost;
            ev.wsq = cost;
            ev.sq = cost;
            if let Some(k) = &self.intrinsics {
                ev.px = pixel_sum(k, sxx, syy, sxy);
            }
            ev.g[..6].copy_from_slice(&[g0, g1, g2, g3, g4, g5]);
            return Some(ev);
        }
        if matches!(pass, Pass::Full { store: false } | Pass::Gradient)
            && (self.weights.is_none() || LANES > 1)
        {
            // The updated strategies' pass (and the finish after a subset), unweighted: Q, g and
            // the sums of e e^T in one sweep with every sum in a local (the general loop below
            // reloads its arrays each point: 2.4x the instructions); the finish's gradient pass
            // (Gradient) is the same sweep without Q.
            // Weighted (RANSAC's refits) in lanes too, but not on 32-bit ARM, where the one lane
            // would only add code to the firmware's general loop.
            return match (pass == Pass::Gradient, self.weights.is_some()) {
                (true, false) => self.lanes_pnp_se3::<D, false, false, R, true>(pose),
                (false, false) => self.lanes_pnp_se3::<D, true, false, R, true>(pose),
                (true, true) => self.lanes_pnp_se3::<D, false, true, R, true>(pose),
                (false, true) => self.lanes_pnp_se3::<D, true, true, R, true>(pose),
            };
        }
        let mut q = [T::zero(); 21];
        let mut g = [T::zero(); 6];
        let (mut cost, mut px) = (T::zero(), T::zero());
        let mut in_front = true;
        let k = self.intrinsics;
        for (row, (i, p)) in self.taken().enumerate() {
            let w = self.weights.map_or(one, |w| w[i]);
            if w == T::zero() {
                // A zero weight removes the point entirely (RANSAC's outliers), even one behind
                // the camera.
                continue;
            }
            let x3 = r00 * p.x + r01 * p.y + r02 * p.z + tx;
            let y3 = r10 * p.x + r11 * p.y + r12 * p.z + ty;
            let z3 = r20 * p.x + r21 * p.y + r22 * p.z + tz;
            in_front &= z3 > T::zero();
            let iz = one / z3;
            let (x, y) = (x3 * iz, y3 * iz);
            let o = self.obs.observed(i);
            let (ex, ey) = (o[0] - x, o[1] - y);
            let s2 = ex * ex + ey * ey;
            cost += w * s2;
            if let Some(k) = &k {
                let (u, v) = (k.fx * ex + k.skew * ey, k.fy * ey);
                px += u * u + v * v;
            }
            let (wex, wey) = (w * ex, w * ey);
            match pass {
                Pass::Full { store } => {
                    // J^T W J entry by entry, its zeros and repeated terms folded (q01 = q25 =
                    // 0, q35 = -x, q45 = -y, ...): about 40 operations instead of 84.
                    let (xx, yy, xy) = (x * x, y * y, x * y);
                    let r2 = xx + yy;
                    let (wi, wi2) = (w * iz, w * iz * iz);
                    let (ox, oy) = (one + xx, one + yy);
                    q[0] += wi2; // (0,0)
                    q[2] -= wi2 * x; // (0,2)
                    q[3] -= wi * xy; // (0,3)
                    q[4] += wi * ox; // (0,4)
                    q[5] -= wi * y; // (0,5)
                    q[6] += wi2; // (1,1)
                    q[7] -= wi2 * y; // (1,2)
                    q[8] -= wi * oy; // (1,3)
                    q[9] += wi * xy; // (1,4)
                    q[10] += wi * x; // (1,5)
                    q[11] += wi2 * r2; // (2,2)
                    q[12] += wi * y * (one + r2); // (2,3)
                    q[13] -= wi * x * (one + r2); // (2,4)
                    q[15] += w * (xy * xy + oy * oy); // (3,3)
                    q[16] -= w * xy * (one + ox + yy); // (3,4)
                    q[17] -= w * x; // (3,5)
                    q[18] += w * (ox * ox + xy * xy); // (4,4)
                    q[19] -= w * y; // (4,5)
                    q[20] += w * r2; // (5,5)
                    let t = x * wex + y * wey;
                    g[0] += iz * wex;
                    g[1] += iz * wey;
                    g[2] -= iz * t;
                    g[3] -= xy * wex + oy * wey;
                    g[4] += ox * wex + xy * wey;
                    g[5] += x * wey - y * wex;
                    if store {
                        let dst = &mut ws[row * 12..row * 12 + 12];
                        dst.copy_from_slice(&[
                            iz,
                            T::zero(),
                            -x * iz,
                            -xy,
                            ox,
                            -y,
                            T::zero(),
                            iz,
                            -y * iz,
                            -oy,
                            xy,
                            x,
                        ]);
                    }
                }
                Pass::FixedGradient { .. } => {
                    let j = &ws[row * 12..row * 12 + 12];
                    for c in 0..6 {
                        g[c] += j[c] * wex + j[6 + c] * wey;
                    }
                }
                Pass::PseudoInverseStep => {
                    // Jp already carries the weight.
                    let j = &ws[row * 12..row * 12 + 12];
                    for c in 0..6 {
                        g[c] += j[c] * ex + j[6 + c] * ey;
                    }
                }
                Pass::Gradient => {
                    let (xy, t) = (x * y, x * wex + y * wey);
                    g[0] += iz * wex;
                    g[1] += iz * wey;
                    g[2] -= iz * t;
                    g[3] -= xy * wex + (one + y * y) * wey;
                    g[4] += (one + x * x) * wex + xy * wey;
                    g[5] += x * wey - y * wex;
                }
            }
        }
        if !in_front {
            return None;
        }
        ev.cost = cost;
        ev.wsq = cost;
        ev.sq = if self.weights.is_none() { cost } else { self.unweighted_sq(pose) };
        ev.px = px;
        ev.g[..6].copy_from_slice(&g);
        let mut idx = 0;
        for r in 0..6 {
            for c in r..6 {
                ev.q[r][c] = q[idx];
                idx += 1;
            }
        }
        Some(ev)
    }

    /// `sum |e_i|^2` without weights (for the RMS of a weighted problem).
    fn unweighted_sq(&self, pose: &Se3<T>) -> T {
        let mut s = T::zero();
        for (i, p) in self.taken() {
            if self.weights.is_some_and(|w| w[i] == T::zero()) {
                continue;
            }
            let q = pose.transform_point(p);
            if let Some(f) = O::predict(&q) {
                let o = self.obs.observed(i);
                for r in 0..R {
                    s += (o[r] - f[r]) * (o[r] - f[r]);
                }
            }
        }
        s
    }

    /// One pass over the points at state `s`. `None` when a point is behind the camera.
    fn pass<const D: usize, U: UpdateModel<T, D>>(
        &self,
        s: &U::State,
        pass: Pass,
        ws: &mut [T],
    ) -> Option<Eval<T, D>> {
        let pose = U::pose(s);
        if R == 2
            && D == 6
            && U::LEFT_SE3
            && self.opt.derivatives == Derivatives::Analytic
            && matches!(self.opt.loss, Loss::Squared)
        {
            return pass_pnp_se3_dispatch::<T, O, R, D>(self, &pose, pass, ws);
        }
        let m = *pose.rotation.matrix();
        let t = pose.translation;
        let mut ev = Eval::<T, D>::zero();
        let loss = self.opt.loss;
        let k = self.intrinsics;
        for (row, (i, p)) in self.taken().enumerate() {
            if self.weights.is_some_and(|w| w[i] == T::zero()) {
                continue;
            }
            let q = m * p + t;
            let f = O::predict(&q)?;
            let o = self.obs.observed(i);
            let mut e = [T::zero(); R];
            let mut s2 = T::zero();
            for r in 0..R {
                e[r] = o[r] - f[r];
                s2 += e[r] * e[r];
            }
            let w = self.weights.map_or(T::one(), |w| w[i]);
            let (rho, drho) = loss.eval(s2);
            ev.cost += w * rho;
            ev.wsq += w * s2;
            ev.sq += s2;
            if let Some(k) = &k {
                ev.px += O::pixel_sq(k, &e);
            }
            let omega = w * drho;
            let base = row * R * D;
            match pass {
                Pass::PseudoInverseStep => {
                    let jp = &ws[base..base + R * D];
                    for r in 0..R {
                        for kk in 0..D {
                            ev.g[kk] += jp[r * D + kk] * e[r];
                        }
                    }
                }
                Pass::FixedGradient { with_q } => {
                    let j = &ws[base..base + R * D];
                    accumulate::<T, R, D>(&mut ev, j, &e, omega, with_q);
                }
                Pass::Full { store } => {
                    let rows = self.rows::<D, U>(s, p, &q)?;
                    let mut flat = [[T::zero(); D]; R];
                    flat.copy_from_slice(&rows);
                    let jslice: &[T] = flat.as_flattened();
                    accumulate::<T, R, D>(&mut ev, jslice, &e, omega, true);
                    if store {
                        ws[base..base + R * D].copy_from_slice(jslice);
                    }
                }
                Pass::Gradient => {
                    let rows = self.rows::<D, U>(s, p, &q)?;
                    accumulate::<T, R, D>(&mut ev, rows.as_flattened(), &e, omega, false);
                }
            }
        }
        Some(ev)
    }
}

#[inline(always)]
fn accumulate<T: Real, const R: usize, const D: usize>(
    ev: &mut Eval<T, D>,
    j: &[T],
    e: &[T; R],
    omega: T,
    with_q: bool,
) {
    for r in 0..R {
        let row = &j[r * D..r * D + D];
        let we = omega * e[r];
        for a in 0..D {
            ev.g[a] += row[a] * we;
        }
        if with_q {
            for a in 0..D {
                let wa = omega * row[a];
                for b in a..D {
                    ev.q[a][b] += wa * row[b];
                }
            }
        }
    }
}

/// Mirrors the upper triangle of `q` and adds the constraint row and the damping
/// `lambda diag(scale)`.
fn finish_q<T: Real, const D: usize>(
    q: &Sym<T, D>,
    constraint: Option<(T, [T; D])>,
    kappa2: T,
    lambda: T,
    scale: &[T; D],
) -> Sym<T, D> {
    let mut out = *q;
    for a in 0..D {
        for b in 0..a {
            out[a][b] = out[b][a];
        }
    }
    if let Some((_, g)) = constraint {
        for a in 0..D {
            for b in 0..D {
                out[a][b] += kappa2 * g[a] * g[b];
            }
        }
    }
    for (a, row) in out.iter_mut().enumerate() {
        row[a] += lambda * scale[a];
    }
    out
}

/// `g` with the constraint row's contribution `-kappa^2 c grad c`.
fn finish_g<T: Real, const D: usize>(g: &[T; D], constraint: Option<(T, [T; D])>, kappa2: T) -> [T; D] {
    let mut out = *g;
    if let Some((c, grad)) = constraint {
        for a in 0..D {
            out[a] -= kappa2 * c * grad[a];
        }
    }
    out
}

/// The refinement of one start ([`solve_starts`]' result for it).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Refined<T> {
    /// The solution over every point.
    Every(Solution<T>),
    /// Left at the subset's optimum (its `cost` and `rms` are the subset's): its subset cost
    /// exceeded [`BRANCH_MARGIN`] times the lowest, so it cannot be the best over every point.
    Subset(Solution<T>),
    Failed(Error),
}

/// Whether [`solve_starts`] finishes over every point the starts it iterated on a subset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Finish {
    /// The optimum over every point (the starts that can win, [`BRANCH_MARGIN`]).
    Every,
    /// Each start left at its subset's optimum ([`Refined::Subset`], the subset's cost): a
    /// pose a few of the whole problem's standard errors from its optimum, for RANSAC's local
    /// optimization, which only scores it. Where the subset does not apply, every point.
    SubsetOnly,
}

/// A start whose subset optimum costs more than this times the lowest start's is not finished
/// over every point. The subset's costs estimate the whole's up to the subset's sampling: for
/// `k` = 256 points of Gaussian noise a relative standard error of `sqrt(1 / k)` = 6 %, and less
/// for the difference of two branches on the same points; a margin of 50 % is eight of them.
pub(crate) const BRANCH_MARGIN: f64 = 1.5;

/// The solve from each of `starts` over every point of `ctx`, into `out` (as long as `starts`):
/// on an evenly spaced subset first when [`Options::subset_points`] applies, then the
/// fixed-`Q` Gauss-Newton finish over all points from the subset's optimum, for the starts
/// whose subset cost is within [`BRANCH_MARGIN`] of the lowest (the lowest always is); `run`
/// on all points when the subset does not apply or either phase fails (a subset can be
/// degenerate where the whole is not: a grid whose row length is a multiple of the stride
/// gives one column).
fn solve_starts<T: Real, const R: usize, const D: usize, U: UpdateModel<T, D>, O: Obs<T, R>>(
    ctx: &Ctx<'_, T, O>,
    starts: &[Se3<T>],
    ws: &mut [T],
    out: &mut [Refined<T>],
    finish: Finish,
) {
    let opt = ctx.opt;
    let n = ctx.count();
    // Only the runs are generic; the logic between them is compiled once per scalar type
    // (`starts_logic`): twelve copies of it were 10 KB of the Cortex-M4 firmware.
    let go = |phase: Phase, initial: &Se3<T>, ws: &mut [T]| -> Result<Solution<T>> {
        match phase {
            // The subset's optimum to within a quarter of its standard error, by Gauss-Newton
            // on the updated Jacobian whatever the configured strategy: from `T1` it converges in
            // two or three passes, where the fixed Jacobian took five or six and its bias cost
            // three more of polish (at N = 1000 the subset phase was 2.2 of the 4.2 passes per
            // point). From within a few of the whole problem's standard errors the finish's
            // Gauss-Newton step lands within a quarter of one. A start too far for Gauss-Newton
            // (its first step raises the cost) is run again with Levenberg-Marquardt.
            Phase::Subset(stride) => {
                let with = |algorithm| Ctx {
                    stride,
                    finish: false,
                    statistical_stop: true,
                    opt: Options {
                        algorithm,
                        jacobian: JacobianStrategy::Updated,
                        polish: Polish::Never,
                        ..opt
                    },
                    ..*ctx
                };
                match run::<T, R, D, U, O>(&with(Algorithm::GaussNewton), initial, ws) {
                    Ok(s) if s.termination == Termination::CostIncreased => {
                        run::<T, R, D, U, O>(&with(Algorithm::LevenbergMarquardt), initial, ws)
                    }
                    r => r,
                }
            }
            Phase::Finish(max_iterations) => {
                let finish = Options {
                    algorithm: Algorithm::GaussNewton,
                    jacobian: JacobianStrategy::Fixed,
                    polish: Polish::Never,
                    max_iterations,
                    ..opt
                };
                let c = Ctx { stride: 1, finish: true, statistical_stop: true, opt: finish, ..*ctx };
                // The finish stores no Jacobian: the workspace holds the columns its lanes read.
                let cols = 3 * ctx.points.len();
                if LANES > 1 && ctx.columns.get().is_none() && ws.len() >= cols {
                    let (head, rest) = ws.split_at_mut(cols);
                    fill_columns(ctx.points, head);
                    run::<T, R, D, U, O>(&Ctx { columns: Columns::new(Some(&*head)), ..c }, initial, rest)
                } else {
                    run::<T, R, D, U, O>(&c, initial, ws)
                }
            }
            Phase::Whole if opt.jacobian != JacobianStrategy::Updated && ws.len() < n * R * D => {
                // The workspace holds the subset's Jacobian only (workspace_len): every point
                // without a stored Jacobian, with the updated LM.
                let lm = Options {
                    algorithm: Algorithm::LevenbergMarquardt,
                    jacobian: JacobianStrategy::Updated,
                    polish: Polish::Never,
                    ..opt
                };
                run::<T, R, D, U, O>(&Ctx { stride: 1, finish: false, opt: lm, ..*ctx }, initial, ws)
            }
            Phase::Whole => run::<T, R, D, U, O>(ctx, initial, ws),
        }
    };
    // Stride 1: the subset phase on every point, which is then the answer.
    let stride = subset_stride(n, &opt).or_else(|| whole_gauss_newton(n, &opt).then_some(1));
    starts_logic(&go, stride, opt.max_iterations, starts, ws, out, finish);
}

/// A run of [`solve_starts`].
#[derive(Clone, Copy)]
enum Phase {
    /// The configured iteration on every `stride`-th point.
    Subset(usize),
    /// The fixed-`Q` Gauss-Newton finish over every point, with this many iterations at most.
    Finish(usize),
    /// The configured iteration over every point, without a subset.
    Whole,
}

/// One run of [`solve_starts`]: the phase, its start, the workspace.
type Runner<'a, T> = dyn Fn(Phase, &Se3<T>, &mut [T]) -> Result<Solution<T>> + 'a;

/// [`solve_starts`]' sequence of runs, through `go`.
#[allow(clippy::too_many_arguments)]
fn starts_logic<T: Real>(
    go: &Runner<'_, T>,
    stride: Option<usize>,
    max_iterations: usize,
    starts: &[Se3<T>],
    ws: &mut [T],
    out: &mut [Refined<T>],
    finish: Finish,
) {
    let whole = |initial: &Se3<T>, ws: &mut [T]| -> Refined<T> {
        go(Phase::Whole, initial, ws).map_or_else(Refined::Failed, Refined::Every)
    };
    let finite =
        |p: &Se3<T>| all_finite(p.rotation.matrix().as_slice()) && all_finite(p.translation.as_slice());
    let bad_start = Refined::Failed(Error::NonFinite { what: "initial pose" });
    let Some(stride) = stride else {
        for (o, s) in out.iter_mut().zip(starts) {
            *o = if finite(s) { whole(s, ws) } else { bad_start };
        }
        return;
    };
    let good = |f: &Solution<T>| {
        matches!(
            f.termination,
            Termination::SmallStep | Termination::SmallCostDecrease | Termination::ZeroCost
        )
    };
    if stride == 1 {
        // Every point: the subset phase's optimum is the whole problem's.
        for (o, s) in out.iter_mut().zip(starts) {
            *o = match finite(s).then(|| go(Phase::Subset(1), s, ws)) {
                None => bad_start,
                Some(Ok(f)) if good(&f) => Refined::Every(f),
                Some(_) => whole(s, ws),
            };
        }
        return;
    }
    for (o, s) in out.iter_mut().zip(starts) {
        *o = if finite(s) {
            go(Phase::Subset(stride), s, ws).map_or_else(Refined::Failed, Refined::Subset)
        } else {
            bad_start
        };
    }
    let lowest = out.iter().fold(None, |b: Option<T>, r| match r {
        Refined::Subset(s) if b.is_none_or(|b| s.cost < b) => Some(s.cost),
        _ => b,
    });
    for (o, start) in out.iter_mut().zip(starts) {
        match *o {
            Refined::Subset(s)
                if finish == Finish::Every && lowest.is_some_and(|b| s.cost <= T::lit(BRANCH_MARGIN) * b) =>
            {
                let f = go(Phase::Finish(max_iterations.saturating_sub(s.iterations)), &s.pose, ws);
                *o = match f {
                    Ok(f) if good(&f) => {
                        Refined::Every(Solution { iterations: s.iterations + f.iterations, ..f })
                    }
                    Ok(f) => whole(&f.pose, ws),
                    Err(_) => whole(start, ws),
                };
            }
            Refined::Failed(_) if finite(start) => *o = whole(start, ws),
            Refined::Subset(_) | Refined::Failed(_) | Refined::Every(_) => {}
        }
    }
}

/// The sums of an unweighted full pass of the 2D-3D se(3) problem: the 21 distinct entries of
/// `J^T J`, `J^T e`, and `sum e e^T` (whose linear image under `K` is the error in pixels), in
/// `L` independent lanes: `L` points at a time, each lane its own sums, so that the compiler
/// turns the lanes into SIMD registers (the sums are added up once at the end).
struct FullSums<T, const L: usize> {
    q: [[T; L]; 21],
    g: [[T; L]; 6],
    /// `sum e e^T` over the points of nonzero weight (unweighted: the pixel error and `sq`).
    s: [[T; L]; 3],
    /// `sum w |e|^2` (weighted passes only).
    w: [T; L],
}

/// Lanes of [`FullSums`]: four f64 fill two SSE2 registers (or one AVX one). One on 32-bit
/// ARM: the Cortex-M FPU is scalar, and the lanes' code would only add `.text` to the firmware.
const LANES: usize = if cfg!(target_arch = "arm") { 1 } else { 4 };

impl<T: Real, const L: usize> FullSums<T, L> {
    fn zero() -> Self {
        let z = [T::zero(); L];
        Self { q: [z; 21], g: [z; 6], s: [z; 3], w: z }
    }

    /// `L` points at camera coordinates `(x3, y3, z3)` observed at `(ox, oy)`. `J^T J` entry by
    /// entry, its zeros and repeated terms folded (q01 = q25 = 0, q11 = q00, q14 = -q03).
    #[inline(always)]
    /// With weights (`W`), each point's terms are scaled by its weight `w`; a point of zero weight
    /// adds nothing, wherever it is (behind the camera too), as in the general loop, which skips
    /// it.
    #[allow(clippy::too_many_arguments)]
    fn add<const Q: bool, const W: bool, const G: bool>(
        &mut self,
        x3: [T; L],
        y3: [T; L],
        z3: [T; L],
        ox: [T; L],
        oy: [T; L],
        w: [T; L],
    ) {
        let one = T::one();
        for l in 0..L {
            let (wl, ml) =
                if W { (w[l], if w[l] == T::zero() { T::zero() } else { one }) } else { (one, one) };
            // A point of zero weight as the camera's centre ray observed exactly: every term
            // finite and zero, whatever its coordinates.
            let off = W && w[l] == T::zero();
            let pick = |a: T, b: T| if off { b } else { a };
            let iz = one / pick(z3[l], one);
            let (x, y) = (pick(x3[l], T::zero()) * iz, pick(y3[l], T::zero()) * iz);
            let (ex, ey) = (pick(ox[l], T::zero()) - x, pick(oy[l], T::zero()) - y);
            let (xx, yy, xy) = (x * x, y * y, x * y);
            let r2 = xx + yy;
            let iz2 = iz * iz;
            let (opx, opy) = (one + xx, one + yy);
            if Q {
                let q = &mut self.q;
                q[0][l] += wl * (iz2);
                q[2][l] -= wl * (iz2 * x);
                q[3][l] -= wl * (iz * xy);
                q[4][l] += wl * (iz * opx);
                q[5][l] -= wl * (iz * y);
                q[7][l] -= wl * (iz2 * y);
                q[8][l] -= wl * (iz * opy);
                q[10][l] += wl * (iz * x);
                q[11][l] += wl * (iz2 * r2);
                q[12][l] += wl * (iz * y * (one + r2));
                q[13][l] -= wl * (iz * x * (one + r2));
                q[15][l] += wl * (xy * xy + opy * opy);
                q[16][l] -= wl * (xy * (one + opx + yy));
                q[17][l] -= wl * (x);
                q[18][l] += wl * (opx * opx + xy * xy);
                q[19][l] -= wl * (y);
                q[20][l] += wl * (r2);
            }
            // `G` false: the sums of `e e^T` alone (`pixel_sq_columns`).
            if G {
                let t = x * ex + y * ey;
                let g = &mut self.g;
                g[0][l] += wl * (iz * ex);
                g[1][l] += wl * (iz * ey);
                g[2][l] -= wl * (iz * t);
                g[3][l] -= wl * (xy * ex + opy * ey);
                g[4][l] += wl * (opx * ex + xy * ey);
                g[5][l] += wl * (x * ey - y * ex);
            }
            self.s[0][l] += ml * (ex * ex);
            self.s[1][l] += ml * (ey * ey);
            self.s[2][l] += ml * (ex * ey);
            if W {
                self.w[l] += wl * (ex * ex + ey * ey);
            }
        }
    }

    /// The pass's `Eval`: the lanes summed, the copied entries filled in.
    fn eval<const D: usize, const W: bool>(&self, k: Option<&Intrinsics<T>>) -> Eval<T, D> {
        let total = |a: &[T; L]| a.iter().fold(T::zero(), |s, x| s + *x);
        let mut q: [T; 21] = core::array::from_fn(|i| total(&self.q[i]));
        q[6] = q[0];
        q[9] = -q[3];
        let [sxx, syy, sxy] = [total(&self.s[0]), total(&self.s[1]), total(&self.s[2])];
        let mut ev = Eval::<T, D>::zero();
        let sq = sxx + syy;
        let cost = if W { total(&self.w) } else { sq };
        ev.cost = cost;
        ev.wsq = cost;
        ev.sq = sq;
        if let Some(k) = k {
            ev.px = pixel_sum(k, sxx, syy, sxy);
        }
        for (dst, src) in ev.g.iter_mut().zip(&self.g) {
            *dst = total(src);
        }
        let mut idx = 0;
        for r in 0..6 {
            for c in r..6 {
                ev.q[r][c] = q[idx];
                idx += 1;
            }
        }
        ev
    }
}

/// `sum |K e|^2` in pixels from the sums of `e e^T` (`|K e|^2` is linear in them).
#[inline]
fn pixel_sum<T: Real>(k: &Intrinsics<T>, sxx: T, syy: T, sxy: T) -> T {
    k.fx * k.fx * sxx + T::lit(2.0) * k.fx * k.skew * sxy + (k.skew * k.skew + k.fy * k.fy) * syy
}

/// The most points whose mean distance scales the step tolerance: a scale, not an estimate
/// (256 points, a transform and a square root each, every run, were 3.4 % of the solve at
/// N = 1000: callgrind 447 -> 432 k with 32, planar 517 -> 493 k).
const LENGTH_POINTS: usize = 32;

/// What the fixed strategies precompute at `T1`.
enum Fixed<T, const D: usize> {
    None,
    Cholesky(Sym<T, D>),
    Q(Sym<T, D>),
    Eigen([T; D], Sym<T, D>),
}

/// `J^T J` at the start is singular or too ill-conditioned to solve with.
const SINGULAR_AT_T1: Error =
    Error::Singular { what: "J^T J at the initial pose (the points do not constrain the pose)" };

/// The fixed strategies' set-up from `Q(T1)` (`q0`) and the scaling `sinv = diag(Q)^(-1/2)`:
/// its Cholesky factor (patent fig. 6), `Q` itself for LM (figs. 8, 9), the pseudo-inverse rows
/// stored in `J`'s place in `ws` (fig. 7), or its eigen-decomposition (fig. 10); nothing for the
/// updated Jacobian. The iteration of [`run`] then reads what this returns. Inlined: one call
/// per solve, whose `Result` otherwise copies the up to 42 numbers of `Fixed` (callgrind: +0.1 %
/// of a solve at N = 100 without, +0.04 % with).
#[inline(always)]
fn fixed_strategy<T: Real, const R: usize, const D: usize, O: Obs<T, R>>(
    ctx: &Ctx<'_, T, O>,
    q0: &Sym<T, D>,
    sinv: &[T; D],
    ws: &mut [T],
) -> Result<Fixed<T, D>> {
    use Algorithm::{GaussNewton as Gn, LevenbergMarquardt as Lm};
    use JacobianStrategy as J;
    let singular = SINGULAR_AT_T1;
    Ok(match (ctx.opt.jacobian, ctx.opt.algorithm) {
        (J::Updated, _) => Fixed::None,
        (J::Fixed, Gn) => Fixed::Cholesky(cholesky(&scale_sym(q0, sinv)).ok_or(singular)?),
        // LM with Q precomputed (fig. 8), and with the generalized inverse (fig. 9): Q is kept
        // and (Q + lambda I) solved per lambda.
        (J::Fixed, Lm) | (J::FixedPseudoInverse, Lm) => {
            cholesky(&scale_sym(q0, sinv)).ok_or(singular)?;
            Fixed::Q(*q0)
        }
        (J::FixedPseudoInverse, Gn) => {
            let l = cholesky(&scale_sym(q0, sinv)).ok_or(singular)?;
            // Jp_i = Q^-1 J_i^T w_i, stored in J's place (fig. 7); Q^-1 = S^-1 (S^-1 Q S^-1)^-1 S^-1.
            let qi = scale_sym(&cholesky_inverse(&l), sinv);
            for (k, (i, _)) in ctx.taken().enumerate() {
                let w = ctx.weights.map_or(T::one(), |w| w[i]);
                let base = k * R * D;
                for r in 0..R {
                    let mut row = [T::zero(); D];
                    row.copy_from_slice(&ws[base + r * D..base + r * D + D]);
                    for a in 0..D {
                        let mut acc = T::zero();
                        for b in 0..D {
                            acc += qi[a][b] * row[b];
                        }
                        ws[base + r * D + a] = acc * w;
                    }
                }
            }
            Fixed::Cholesky(l)
        }
        (J::FixedEigen, _) => {
            // The eigen-decomposition of the scaled S^-1 Q S^-1 (see the damping above).
            let mut qs = *q0;
            for a in 0..D {
                for b in 0..D {
                    qs[a][b] = q0[a][b] * sinv[a] * sinv[b];
                }
            }
            let (vals, vecs) =
                symmetric_eigen(&qs).ok_or(Error::Singular { what: "eigen-decomposition of J^T J" })?;
            let vmax = vals.iter().fold(T::zero(), |a, v| a.max(*v));
            if vals.iter().any(|v| !(*v > T::EPS * vmax)) {
                return Err(singular);
            }
            Fixed::Eigen(vals, vecs)
        }
    })
}

fn run<T: Real, const R: usize, const D: usize, U: UpdateModel<T, D>, O: Obs<T, R>>(
    ctx: &Ctx<'_, T, O>,
    initial: &Se3<T>,
    ws: &mut [T],
) -> Result<Solution<T>> {
    let opt = ctx.opt;
    let n = ctx.count();
    let mut state = U::init(initial);
    let robust = !matches!(opt.loss, Loss::Squared);
    let strategy = opt.jacobian;
    let behind = || {
        let pose = U::pose(&state);
        let idx = ctx.taken().find(|(_, p)| !(pose.transform_point(p).z > T::zero())).map_or(0, |(i, _)| i);
        Error::BehindCamera { index: idx }
    };

    // The first pass: J at T1 (stored for the fixed strategies), Q, g, cost.
    let store = strategy != JacobianStrategy::Updated && !ctx.finish;
    let mut cur = ctx.pass::<D, U>(&state, Pass::Full { store }, ws).ok_or_else(behind)?;
    let initial_cost = cur.cost;
    // The constraint row's weight: the mean diagonal of the data's J^T W J over the rotation
    // parameters (all but the three translation-like ones first), which the constraint acts
    // on, so that it is commensurate with them whatever the units of the translation
    // (regression `lm_in_kilometres`; the mean over all of them mixed in 1/Z^2).
    let kappa2 = (3..D).fold(T::zero(), |a, k| a + cur.q[k][k]) / T::from_count(D - 3);
    let ones = [T::one(); D];
    let q0 = finish_q(&cur.q, U::constraint(&state), kappa2, T::zero(), &ones);
    let singular = SINGULAR_AT_T1;
    match conditioning(&q0) {
        Some(p) if p >= T::lit(1e4) => {}
        // Near the rounding floor (ten exactly collinear points leave 108 eps in f32; points
        // at one depth, which are well posed, 100-1000 eps in f32): collinear points, whose
        // rotation about their line is free, are told apart by their spread, not by rounding.
        Some(p) if p >= T::lit(100.0) && !collinear(ctx.points.iter().step_by(ctx.stride)) => {}
        _ => return Err(singular),
    }
    // Levenberg-Marquardt damps with `lambda diag(Q(T1))` (Marquardt 1963) rather than the
    // patent's `lambda I`: in the scaled variables `S d` with `S = diag(Q(T1))^(1/2)` that is
    // `lambda I` again, but the damping no longer depends on the world's units. With
    // `lambda I` a scene in kilometres had its translation block (~1/Z^2) swamped and LM
    // stopped at 2.4 px instead of 1.3 px (regression test `lm_in_kilometres`).
    let dscale: [T; D] = core::array::from_fn(|k| q0[k][k]);
    let sinv: [T; D] = core::array::from_fn(|k| T::one() / dscale[k].fsqrt());
    let fixed = fixed_strategy::<T, R, D, O>(ctx, &q0, &sinv, ws)?;
    if strategy == JacobianStrategy::FixedPseudoInverse && opt.algorithm == Algorithm::GaussNewton {
        // The step of the first iteration from the Jp just stored.
        cur = ctx.pass::<D, U>(&state, Pass::PseudoInverseStep, ws).ok_or_else(behind)?;
    }
    let pass_kind = match strategy {
        // The finish keeps its first pass's Q (a few standard errors from the optimum it is
        // exact for every purpose) and updates the gradient: the optimum of every point,
        // without the fixed Jacobian's bias, in passes a third the cost of a full one.
        _ if ctx.finish => Pass::Gradient,
        JacobianStrategy::Updated => Pass::Full { store: false },
        JacobianStrategy::FixedPseudoInverse if opt.algorithm == Algorithm::GaussNewton => {
            Pass::PseudoInverseStep
        }
        _ => Pass::FixedGradient { with_q: robust },
    };

    // The step for the current sums and damping.
    let step = |ev: &Eval<T, D>, st: &U::State, lambda: T| -> Option<[T; D]> {
        let cons = U::constraint(st);
        match &fixed {
            Fixed::None => {
                let q = finish_q(&ev.q, cons, kappa2, lambda, &dscale);
                scaled_solve(&q, &finish_g(&ev.g, cons, kappa2), &sinv)
            }
            Fixed::Cholesky(l) => {
                if pass_kind == Pass::PseudoInverseStep {
                    Some(ev.g)
                } else if robust {
                    let q = finish_q(&ev.q, cons, kappa2, lambda, &dscale);
                    scaled_solve(&q, &finish_g(&ev.g, cons, kappa2), &sinv)
                } else {
                    let g = finish_g(&ev.g, cons, kappa2);
                    let y = cholesky_solve(l, &core::array::from_fn(|k| g[k] * sinv[k]));
                    Some(core::array::from_fn(|k| y[k] * sinv[k]))
                }
            }
            Fixed::Q(q0) => {
                let q = if robust {
                    finish_q(&ev.q, cons, kappa2, lambda, &dscale)
                } else {
                    add_diag(q0, lambda, &dscale)
                };
                scaled_solve(&q, &finish_g(&ev.g, cons, kappa2), &sinv)
            }
            Fixed::Eigen(vals, v) => {
                // d = S^-1 V (L + lambda)^-1 V^T S^-1 g (fig. 10, in the scaled variables).
                let mut g = finish_g(&ev.g, cons, kappa2);
                for (gk, sk) in g.iter_mut().zip(&sinv) {
                    *gk *= *sk;
                }
                let mut y = [T::zero(); D];
                for k in 0..D {
                    let mut acc = T::zero();
                    for i in 0..D {
                        acc += v[i][k] * g[i];
                    }
                    y[k] = acc / (vals[k] + lambda);
                }
                let mut d = [T::zero(); D];
                for i in 0..D {
                    for k in 0..D {
                        d[i] += v[i][k] * y[k];
                    }
                    d[i] *= sinv[i];
                }
                Some(d)
            }
        }
    };

    // A step is small when its rotation part is below the tolerance (radians) and its
    // translation-like part (the first three parameters of every model) below the tolerance
    // times the points' mean distance from the camera: free of the world's units (with
    // `1 + |t|` as the scale a scene in micrometres stopped at 3e-4 relative error). A scale,
    // so at most LENGTH_POINTS evenly spaced points make the mean (at N = 10,000 the mean over
    // all was a pass of its own, 5 % of the solve).
    let length = {
        let p0 = U::pose(&state);
        let every = n.div_ceil(LENGTH_POINTS) * ctx.stride;
        let (sum, count) =
            ctx.points.iter().step_by(every).fold((T::zero(), 0usize), |(a, c), p| {
                (a + p0.transform_point(p).norm_squared().fsqrt(), c + 1)
            });
        sum / T::from_count(count.max(1))
    };
    let small_step = |d: &[T; D]| {
        let (mut st, mut sr) = (T::zero(), T::zero());
        for (k, x) in d.iter().enumerate() {
            if k < 3 {
                st += *x * *x;
            } else {
                sr += *x * *x;
            }
        }
        sr.fsqrt() <= opt.step_tolerance && st.fsqrt() <= opt.step_tolerance * length
    };
    // lambda is relative to diag(Q(T1)), so dimensionless.
    let mut lambda = opt.lambda_initial;
    // The residual's degrees of freedom, for sigma^2 = cost / (rows - 6).
    // Points with zero weight (RANSAC's outliers) do not count.
    let used = ctx.weights.map_or(n, |w| w.iter().step_by(ctx.stride).filter(|x| **x > T::zero()).count());
    let sigma2_rows = T::from_count((used * R).saturating_sub(6));
    let lambda_max = T::one() / T::EPS;
    let tiny = T::EPS * T::EPS * initial_cost;
    let mut termination = Termination::MaxIterations;
    let mut iterations = 0;
    if !(cur.cost > tiny) {
        termination = Termination::ZeroCost;
    } else {
        while iterations < opt.max_iterations {
            iterations += 1;
            let lam = if opt.algorithm == Algorithm::LevenbergMarquardt { lambda } else { T::zero() };
            let Some(d) = step(&cur, &state, lam) else {
                if opt.algorithm == Algorithm::LevenbergMarquardt && lambda < lambda_max {
                    lambda *= T::lit(10.0);
                    continue;
                }
                return Err(Error::Singular { what: "J^T J during the iteration" });
            };
            if !all_finite(&d) {
                return Err(Error::Singular { what: "J^T J during the iteration" });
            }
            // Levenberg-Marquardt's step is damped: only a step no more damped than at the
            // start (`lam <= lambda_initial`, under 0.1 % of the scaled diagonal) measures the
            // distance to the optimum; a step shortened by growing damping does not.
            if ctx.statistical_stop && sigma2_rows > T::zero() && lam <= opt.lambda_initial {
                // d^T Q d / sigma^2: the step's squared Mahalanobis length under the covariance.
                // Within a quarter of a standard error the iterate is the optimum for every
                // statistical purpose (the estimate's expected squared error in these units is
                // 6, the dimension: sqrt(6 + 1/16) / sqrt(6) adds at most 0.5 %), and the pass
                // that would confirm the step is saved.
                // The finish's Q is the first pass's J^T J (q0, constraint row included); the
                // updated iteration's is the current one.
                let qc;
                let q = if ctx.finish {
                    &q0
                } else {
                    qc = finish_q(&cur.q, U::constraint(&state), kappa2, T::zero(), &ones);
                    &qc
                };
                let mut dqd = T::zero();
                for a in 0..D {
                    for b in 0..D {
                        dqd += d[a] * q[a][b] * d[b];
                    }
                }
                // On every point with no finish after it (`whole_gauss_newton`), an eighth of a
                // standard error: a quarter left f64's median translation error 1.3 % above
                // the fixed Jacobian's at 5 object sizes (examples/numerical_limits.rs' test).
                // Below 30 points (the updated LM from a `T1` that is often poor), sigma^2 from
                // the cost the step predicts, not the current one: far from the optimum the
                // current cost overstates the noise (a stop of one standard error so measured
                // left poses 200 of them from the optimum, test
                // `small_lm_stops_within_a_sixty_fourth_of_a_standard_error`).
                let (stop, wsq) = if n < POLISH_BELOW {
                    (SMALL_STOP, (cur.wsq - dqd).max(T::zero()))
                } else if ctx.stride == 1 && !ctx.finish {
                    (1.0 / 64.0, cur.wsq)
                } else {
                    (1.0 / 16.0, cur.wsq)
                };
                if dqd <= T::lit(stop) * wsq / sigma2_rows {
                    termination = Termination::SmallStep;
                    break;
                }
            }
            let small = small_step(&d);
            let cand = U::apply(&state, &d);
            let ev = ctx.pass::<D, U>(&cand, pass_kind, ws);
            match ev {
                Some(ev) if ev.cost < cur.cost || (ev.cost <= cur.cost && small) => {
                    let rel = (cur.cost - ev.cost) / cur.cost;
                    state = cand;
                    cur = ev;
                    if opt.algorithm == Algorithm::LevenbergMarquardt {
                        lambda = (lambda / T::lit(10.0)).max(T::EPS);
                    }
                    if !(cur.cost > tiny) {
                        termination = Termination::ZeroCost;
                        break;
                    }
                    if small {
                        termination = Termination::SmallStep;
                        break;
                    }
                    if rel <= opt.cost_tolerance {
                        termination = Termination::SmallCostDecrease;
                        break;
                    }
                }
                _ => {
                    if small {
                        termination = Termination::SmallStep;
                        break;
                    }
                    // A step that raises the cost by less than sqrt(cost_tolerance) has
                    // converged: the fixed Jacobian's fixed point (where J(T1)^T e = 0) is not a
                    // minimum of the cost, so near it the steps oscillate by about the bias
                    // (BENCHMARKS.md: 1e-6 of the RMS at N = 100). Only where the step also
                    // promised no more than that (`d . g`, the model's decrease; the
                    // pseudo-inverse pass carries the step, not the gradient): far from the
                    // fixed point a step that overshoots by a hair is no convergence, and the
                    // polish takes over (regression `first_step_overshoot_is_not_convergence`:
                    // an f32 solve at 50 object sizes stopped at T1, at 20 times the optimum's
                    // cost).
                    let tol = opt.cost_tolerance.fsqrt();
                    let promised_little = pass_kind == Pass::PseudoInverseStep || {
                        let g = finish_g(&cur.g, U::constraint(&state), kappa2);
                        d.iter().zip(&g).fold(T::zero(), |a, (x, y)| a + *x * *y) <= tol * cur.cost
                    };
                    if let Some(ev) = ev {
                        if promised_little && ev.cost <= cur.cost * (T::one() + tol) {
                            termination = Termination::SmallCostDecrease;
                            break;
                        }
                    }
                    if opt.algorithm == Algorithm::GaussNewton {
                        termination = Termination::CostIncreased;
                        break;
                    }
                    lambda *= T::lit(10.0);
                    if lambda > lambda_max {
                        termination = Termination::NoDecrease;
                        break;
                    }
                }
            }
        }
    }

    // Polish: Levenberg-Marquardt on the updated Jacobian (a damped Gauss-Newton step, so it
    // also recovers from a T1 too far for the fixed J), until the cost stops decreasing.
    let mut last_full: Option<Eval<T, D>> = None;
    let converged = matches!(
        termination,
        Termination::SmallStep | Termination::SmallCostDecrease | Termination::ZeroCost
    );
    let polish = match opt.polish {
        Polish::Never => false,
        Polish::Always => true,
        Polish::Auto => {
            // The fixed Jacobian's bias: to first order the fixed point is off the optimum by
            // Q^-1 dJ^T e, about the distance moved from T1 (in radians) times the estimate's
            // own standard error. Up to 5 degrees that adds under 0.4 % to the error in
            // quadrature; beyond it (or 10 % of the distance), polish. (BENCHMARKS.md: from
            // 5 degrees 30 % of the fixed solves stop more than 0.01 degrees off the optimum,
            // whose own error is 0.24 degrees.)
            let end = U::pose(&state);
            let moved = initial.rotation.angle_to(&end.rotation) > T::lit(5f64.to_radians())
                || (end.translation - initial.translation).norm_squared().fsqrt()
                    > T::lit(0.1) * initial.translation.norm_squared().fsqrt();
            n < POLISH_BELOW || !converged || moved
        }
    };
    if polish && strategy != JacobianStrategy::Updated && cur.cost > tiny {
        let mut full = ctx.pass::<D, U>(&state, Pass::Full { store: false }, ws);
        // A Gauss-Newton step first (the issue's "one updated step"); damping only if it fails.
        let mut lam = T::zero();
        let mut steps = 0;
        while let Some(f) = full {
            last_full = Some(f);
            if steps == opt.polish_steps || !(f.cost > tiny) {
                break;
            }
            steps += 1;
            iterations += 1;
            let cons = U::constraint(&state);
            let q = finish_q(&f.q, cons, kappa2, lam, &dscale);
            let Some(d) = scaled_solve(&q, &finish_g(&f.g, cons, kappa2), &sinv) else { break };
            let cand = U::apply(&state, &d);
            match ctx.pass::<D, U>(&cand, Pass::Full { store: false }, ws) {
                Some(ev) if ev.cost < f.cost => {
                    let rel = (f.cost - ev.cost) / f.cost;
                    state = cand;
                    cur = ev;
                    full = Some(ev);
                    lam /= T::lit(10.0);
                    if rel <= opt.cost_tolerance {
                        last_full = Some(ev);
                        break;
                    }
                }
                _ => {
                    lam = (lam * T::lit(10.0)).max(opt.lambda_initial);
                    if lam > lambda_max {
                        break;
                    }
                }
            }
        }
    }

    let pose = U::pose(&state);
    // The covariance in left se(3) coordinates: the solver's Q where it is one (se(3) and
    // Euler compositional share [I | -[q]x] at d = 0), else one more pass.
    // Points with zero weight (RANSAC's outliers) do not count.
    let rows = T::from_count(used * R);
    let sigma2 = if used * R > 6 { cur.wsq / (rows - T::lit(6.0)) } else { T::zero() };
    let se3_like = D == 6
        && matches!(opt.parametrization, PoseParametrization::Se3 | PoseParametrization::EulerR3)
        && opt.update == Update::Compositional
        && opt.derivatives == Derivatives::Analytic;
    let q_cov: Option<Sym<T, 6>> = if used * R <= 6 {
        None
    } else if se3_like && !robust {
        let src = match (&fixed, last_full) {
            (_, Some(f)) => f.q,
            (Fixed::None, None) => cur.q,
            _ => q0,
        };
        let mut out = [[T::zero(); 6]; 6];
        let full = finish_q(&src, None, T::zero(), T::zero(), &ones);
        for a in 0..6 {
            for b in 0..6 {
                out[a][b] = full[a][b];
            }
        }
        Some(out)
    } else {
        let c6 = Ctx {
            points: ctx.points,
            stride: ctx.stride,
            finish: false,
            statistical_stop: false,
            weights: ctx.weights,
            intrinsics: None,
            opt: Options { loss: Loss::Squared, derivatives: Derivatives::Analytic, ..opt },
            obs: ctx.obs,
            columns: ctx.columns,
        };
        c6.pass::<6, Se3Compositional>(&pose, Pass::Full { store: false }, &mut [])
            .map(|e| finish_q(&e.q, None, T::zero(), T::zero(), &[T::one(); 6]))
    };
    // None rather than a matrix of infinities (a huge cost over a tiny pivot: fuzzing).
    let covariance = q_cov
        .and_then(|q| cholesky(&q))
        .map(|l| {
            let inv = cholesky_inverse(&l);
            Matrix6::from_fn(|a, b| inv[a][b] * sigma2)
        })
        .filter(|c| c.iter().all(|x| x.finite()));
    let nn = T::from_count(used.max(1));
    Ok(Solution {
        pose,
        iterations,
        initial_cost,
        cost: cur.cost,
        rms: (cur.sq / nn).fsqrt(),
        rms_px: ctx.intrinsics.filter(|_| R == 2).map(|_| (cur.px / nn).fsqrt()),
        termination,
        covariance,
    })
}

/// Whether points lie on one line (their covariance's second eigenvalue at the degeneracy
/// tolerance of the first).
fn collinear<'a, T: Real + 'a, I: Iterator<Item = &'a Vector3<T>> + Clone>(points: I) -> bool {
    crate::linalg::Normalize3::fit_with_spread(points)
        .map_or(true, |(_, [_, l2, _])| l2 <= T::degeneracy_tolerance())
}

/// The smallest squared Cholesky pivot of `q` scaled to a unit diagonal (so that scene units
/// do not matter), in units of `eps`; `None` when it has none. Under `100 eps` a `J^T J`, whose
/// condition then exceeds about `1 / (100 eps)` (collinear points, too few of them), gives
/// steps of no accuracy in this type and is refused rather than solved; the rounding floor of
/// an exactly singular one is about there too (regression `degenerate_input_is_an_error`, f32
/// "gn": 108 eps once the full pass summed in lanes), so below `1e4 eps` the points'
/// collinearity decides. The well-posed scenes of the refine suite have 164,000 eps and more.
fn conditioning<T: Real, const D: usize>(q: &Sym<T, D>) -> Option<T> {
    let mut d = [T::zero(); D];
    for i in 0..D {
        if !(q[i][i] > T::zero()) || !q[i][i].finite() {
            return None;
        }
        d[i] = q[i][i].fsqrt();
    }
    let mut scaled = *q;
    for i in 0..D {
        for j in 0..D {
            scaled[i][j] = q[i][j] / (d[i] * d[j]);
        }
    }
    cholesky(&scaled).map(|l| (0..D).fold(T::one() / T::zero(), |a, i| a.min(l[i][i] * l[i][i] / T::EPS)))
}

/// `S q S` for the diagonal `S = diag(s)`.
fn scale_sym<T: Real, const D: usize>(q: &Sym<T, D>, s: &[T; D]) -> Sym<T, D> {
    core::array::from_fn(|a| core::array::from_fn(|b| q[a][b] * s[a] * s[b]))
}

/// `q d = g` by Cholesky in the variables scaled by `s` (`s_k = Q(T1)_kk^(-1/2)`): the
/// factorisation sees a unit diagonal whatever the units of the world (in micrometres the
/// translation block is 1e16 times the rotation block, beyond a plain f64 Cholesky).
fn scaled_solve<T: Real, const D: usize>(q: &Sym<T, D>, g: &[T; D], s: &[T; D]) -> Option<[T; D]> {
    let l = cholesky(&scale_sym(q, s))?;
    let y = cholesky_solve(&l, &core::array::from_fn(|k| g[k] * s[k]));
    Some(core::array::from_fn(|k| y[k] * s[k]))
}

fn add_diag<T: Real, const D: usize>(q: &Sym<T, D>, lambda: T, scale: &[T; D]) -> Sym<T, D> {
    let mut out = *q;
    for (a, row) in out.iter_mut().enumerate() {
        row[a] += lambda * scale[a];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// `n` points in a cube 5 units in front of a random pose, observed with 1e-3 of noise.
    #[cfg(feature = "alloc")]
    #[allow(clippy::type_complexity)]
    fn lane_scene<T: Real>(
        rng: &mut Rng,
        n: usize,
    ) -> (Se3<T>, alloc::vec::Vec<Vector3<T>>, alloc::vec::Vec<Vector2<T>>) {
        let pose = Se3::new(rng.rotation::<T>(), Vector3::new(T::lit(0.1), T::lit(-0.2), T::lit(5.0)));
        let pts: alloc::vec::Vec<Vector3<T>> = (0..n)
            .map(|_| {
                Vector3::new(
                    T::lit(rng.range(-1.0, 1.0)),
                    T::lit(rng.range(-1.0, 1.0)),
                    T::lit(rng.range(-1.0, 1.0)),
                )
            })
            .collect();
        let obs = pts
            .iter()
            .map(|p| {
                let c = pose.transform_point(p);
                Vector2::new(
                    c.x / c.z + T::lit(1e-3) * rng.normal::<T>(),
                    c.y / c.z + T::lit(1e-3) * rng.normal::<T>(),
                )
            })
            .collect();
        (pose, pts, obs)
    }

    /// The unweighted full and gradient passes in lanes (FullSums) and the fixed-gradient pass
    /// with the pixel sums equal the generic loop (the scalar reference: a Huber loss that no residual
    /// reaches sends the pass there), for every tail length of the lanes, with a skewed K, in
    /// both types; tolerances from the type's epsilon over the sums' magnitude.
    #[cfg(feature = "alloc")]
    fn lanes_equal_generic<T: Real>() {
        let mut rng = Rng::new(11);
        let k =
            Intrinsics::with_skew(T::lit(810.0), T::lit(790.0), T::lit(320.0), T::lit(240.0), T::lit(2.5))
                .unwrap();
        for n in [1usize, 2, 3, 4, 5, 7, 8, 9, 33] {
            let (pose, pts, obs) = lane_scene::<T>(&mut rng, n);
            let fast_opt = Options::<T>::default();
            let slow_opt = Options { loss: Loss::Huber(T::lit(1e6)), ..fast_opt };
            let mk = |opt| Ctx {
                points: &pts,
                stride: 1,
                finish: false,
                statistical_stop: false,
                weights: None,
                intrinsics: Some(k),
                opt,
                obs: Image(&obs),
                columns: Columns::NONE,
            };
            let (fast, slow) = (mk(fast_opt), mk(slow_opt));
            let mut ws = alloc::vec![T::zero(); 12 * n];
            let a = fast.pass::<6, Se3Compositional>(&pose, Pass::Full { store: false }, &mut []).unwrap();
            let b = slow.pass::<6, Se3Compositional>(&pose, Pass::Full { store: true }, &mut ws).unwrap();
            let tol = |x: T| T::lit(64.0) * T::EPS * T::from_count(n) * (T::one() + x.abs());
            for r in 0..6 {
                assert!((a.g[r] - b.g[r]).abs() <= tol(b.g[r]), "{} n {n} g{r}", T::NAME);
                for c in r..6 {
                    assert!((a.q[r][c] - b.q[r][c]).abs() <= tol(b.q[r][c]), "{} n {n} q{r}{c}", T::NAME);
                }
            }
            assert!((a.cost - b.cost).abs() <= tol(b.cost) * b.cost, "{} n {n} cost", T::NAME);
            assert!((a.px - b.px).abs() <= tol(b.px) * b.px, "{} n {n} px {} {}", T::NAME, a.px, b.px);
            // The finish's gradient pass: the same sweep without Q.
            let fa = fast.pass::<6, Se3Compositional>(&pose, Pass::Gradient, &mut []).unwrap();
            let fb = slow.pass::<6, Se3Compositional>(&pose, Pass::Gradient, &mut []).unwrap();
            assert!((fa.cost - fb.cost).abs() <= tol(fb.cost) * fb.cost, "{} n {n} gradient cost", T::NAME);
            assert!((fa.px - fb.px).abs() <= tol(fb.px) * fb.px, "{} n {n} gradient px", T::NAME);
            for r in 0..6 {
                assert!((fa.g[r] - fb.g[r]).abs() <= tol(fb.g[r]), "{} n {n} gradient g{r}", T::NAME);
            }
            // The fixed-gradient kernel's pixel sums, from the stored rows.
            let ga = fast
                .pass::<6, Se3Compositional>(&pose, Pass::FixedGradient { with_q: false }, &mut ws)
                .unwrap();
            let gb = slow
                .pass::<6, Se3Compositional>(&pose, Pass::FixedGradient { with_q: false }, &mut ws)
                .unwrap();
            assert!((ga.px - gb.px).abs() <= tol(gb.px) * gb.px, "{} n {n} fixed px", T::NAME);
            for r in 0..6 {
                assert!((ga.g[r] - gb.g[r]).abs() <= tol(gb.g[r]), "{} n {n} fixed g{r}", T::NAME);
            }
        }
    }

    /// A pass's sums as bits, for the tests that compare two kernels bit for bit.
    #[cfg(feature = "alloc")]
    fn eval_bits<T: Real>(e: &Option<Eval<T, 6>>) -> Option<alloc::vec::Vec<u64>> {
        e.map(|e| {
            let mut v = alloc::vec![e.cost, e.wsq, e.sq, e.px];
            v.extend_from_slice(&e.g);
            v.extend(e.q.iter().flatten().copied());
            v.iter().map(|x| x.to_f64().to_bits()).collect()
        })
    }

    /// The bitwise tests' scene of `n` points: intrinsics with skew, the lane scene, weights
    /// 0, 1, 2 in turn, and the points' columns.
    #[cfg(feature = "alloc")]
    #[allow(clippy::type_complexity)]
    fn column_scene<T: Real>(
        rng: &mut Rng,
        n: usize,
    ) -> (
        Intrinsics<T>,
        Se3<T>,
        alloc::vec::Vec<Vector3<T>>,
        alloc::vec::Vec<Vector2<T>>,
        alloc::vec::Vec<T>,
        alloc::vec::Vec<T>,
    ) {
        let k =
            Intrinsics::with_skew(T::lit(810.0), T::lit(790.0), T::lit(320.0), T::lit(240.0), T::lit(2.5))
                .unwrap();
        let (pose, pts, obs) = lane_scene::<T>(rng, n);
        let w = (0..n).map(|i| T::from_count(i % 3)).collect();
        let mut cols = alloc::vec![T::zero(); 3 * n];
        fill_columns(&pts, &mut cols);
        (k, pose, pts, obs, w, cols)
    }

    /// The AVX2 copy of the closed-form pass gives the baseline's bits, for every pass kind, a
    /// subset view, weights, every lane tail, in both types (where the CPU has AVX2; else the
    /// test says so and checks nothing).
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    fn wide_pass_is_bitwise_the_baseline_for<T: Real>() {
        if !std::is_x86_feature_detected!("avx2") {
            std::eprintln!("skipping: no AVX2 on this CPU");
            return;
        }
        let mut rng = Rng::new(13);
        for n in [1usize, 3, 4, 5, 9, 33, 130] {
            let (k, pose, pts, obs, w, cols) = column_scene::<T>(&mut rng, n);
            let configs = [
                (1, None, false, None),
                (2, None, false, None),
                (1, Some(&w[..]), false, None),
                (1, None, true, None),
                (1, None, true, Some(&cols[..])),
                (1, Some(&w[..]), false, Some(&cols[..])),
            ];
            for (stride, weights, finish, columns) in configs {
                let ctx = Ctx {
                    points: &pts,
                    stride,
                    finish,
                    statistical_stop: false,
                    weights,
                    intrinsics: Some(k),
                    opt: Options::<T>::default(),
                    obs: Image(&obs),
                    columns: Columns::new(columns),
                };
                let mut ws = alloc::vec![T::zero(); 12 * n];
                let _ = ctx.pass_pnp_se3::<6>(&pose, Pass::Full { store: true }, &mut ws);
                for pass in
                    [Pass::Full { store: false }, Pass::Gradient, Pass::FixedGradient { with_q: false }]
                {
                    let base = ctx.pass_pnp_se3::<6>(&pose, pass, &mut ws);
                    // SAFETY: AVX2 checked above.
                    #[allow(unsafe_code)]
                    let wide = unsafe {
                        crate::wide::run_avx2(
                            #[inline(always)]
                            || ctx.pass_pnp_se3::<6>(&pose, pass, &mut ws),
                        )
                    };
                    assert_eq!(
                        eval_bits(&base),
                        eval_bits(&wide),
                        "{} n {n} stride {stride} {pass:?}",
                        T::NAME
                    );
                }
            }
        }
    }

    /// The lanes read from the columns ([`workspace_len`]) give the bits of the lanes that
    /// gather each point, for every pass kind with and without weights and every lane tail.
    #[cfg(feature = "alloc")]
    fn columns_are_bitwise_the_points_for<T: Real>() {
        let mut rng = Rng::new(17);
        for n in [1usize, 3, 4, 5, 9, 33, 130] {
            let (k, pose, pts, obs, w, cols) = column_scene::<T>(&mut rng, n);
            for weights in [None, Some(&w[..])] {
                let mk = |columns| Ctx {
                    points: &pts,
                    stride: 1,
                    finish: true,
                    statistical_stop: false,
                    weights,
                    intrinsics: Some(k),
                    opt: Options::<T>::default(),
                    obs: Image(&obs),
                    columns: Columns::new(columns),
                };
                let (a, b) = (mk(None), mk(Some(&cols[..])));
                for pass in [Pass::Full { store: false }, Pass::Gradient] {
                    let (ea, eb) = (
                        a.pass_pnp_se3::<6>(&pose, pass, &mut []),
                        b.pass_pnp_se3::<6>(&pose, pass, &mut []),
                    );
                    assert!(ea.is_some(), "{} n {n} {pass:?}", T::NAME);
                    assert_eq!(
                        eval_bits(&ea),
                        eval_bits(&eb),
                        "{} n {n} {pass:?} weights {}",
                        T::NAME,
                        weights.is_some()
                    );
                }
            }
        }
    }

    #[test]
    #[cfg(feature = "alloc")]
    fn columns_are_bitwise_the_points() {
        columns_are_bitwise_the_points_for::<f64>();
        columns_are_bitwise_the_points_for::<f32>();
    }

    /// A subset's finish reads the columns where the workspace has room for them, and gives
    /// the pose of a workspace without them, to the bit.
    #[test]
    #[cfg(feature = "alloc")]
    fn finish_with_columns_is_the_finish_without() {
        let mut rng = Rng::new(5);
        let truth = Se3::new(
            crate::Rotation::from_rotation_vector(&Vector3::new(0.2, -0.1, 0.3)).unwrap(),
            Vector3::new(0.1, -0.2, 6.0),
        );
        let pts: alloc::vec::Vec<Vector3<f64>> = (0..3001)
            .map(|_| Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)))
            .collect();
        let m: alloc::vec::Vec<Vector2<f64>> = pts
            .iter()
            .map(|p| {
                let c = truth.transform_point(p);
                Vector2::new(c.x / c.z + 1e-3 * rng.normal::<f64>(), c.y / c.z + 1e-3 * rng.normal::<f64>())
            })
            .collect();
        let problem = crate::refine::Problem::pnp(&pts, &m);
        let o = Options::default();
        let need = workspace_len(&problem, &o);
        assert_eq!(need, if LANES > 1 { 3 * pts.len() } else { 0 });
        let start = Se3::new(
            crate::Rotation::from_rotation_vector(&Vector3::new(0.25, -0.05, 0.3)).unwrap(),
            Vector3::new(0.0, -0.1, 6.2),
        );
        let a = refine_in(&problem, &start, &o, &mut alloc::vec![0.0f64; need]).unwrap();
        let b = refine_in(&problem, &start, &o, &mut []).unwrap();
        assert_eq!(a.pose, b.pose);
        assert_eq!(a.cost.to_bits(), b.cost.to_bits());
        assert!(a.pose.rotation.angle_to(&truth.rotation) < 1e-3);
    }

    #[test]
    #[cfg(all(feature = "std", target_arch = "x86_64"))]
    fn wide_pass_is_bitwise_the_baseline() {
        wide_pass_is_bitwise_the_baseline_for::<f64>();
        wide_pass_is_bitwise_the_baseline_for::<f32>();
    }

    /// Weighted (RANSAC's refits: 0/1, and any other weight), the lane passes equal the generic
    /// loop, and a point of zero weight adds nothing wherever it is: here one behind the camera
    /// (the generic loop skips it) and one at 1e200 (no overflow into the sums).
    #[cfg(feature = "alloc")]
    fn weighted_lanes_equal_generic<T: Real>() {
        let mut rng = Rng::new(12);
        let k = Intrinsics::new(T::lit(800.0), T::lit(780.0), T::lit(320.0), T::lit(240.0)).unwrap();
        for n in [2usize, 5, 8, 9, 31] {
            let (pose, mut pts, obs) = lane_scene::<T>(&mut rng, n);
            let mut w: alloc::vec::Vec<T> = (0..n).map(|i| T::lit([1.0, 0.0, 0.5, 2.0][i % 4])).collect();
            // Zero weight: behind the camera, and far beyond the scene.
            pts[0] = pose.inverse().transform_point(&Vector3::new(T::zero(), T::zero(), -T::one()));
            w[0] = T::zero();
            if n > 4 {
                pts[n - 1] = Vector3::new(
                    T::lit(1e200f64.min(T::max_value().unwrap().to_f64() / 4.0)),
                    T::one(),
                    T::one(),
                );
                w[n - 1] = T::zero();
            }
            let fast_opt = Options::<T>::default();
            let slow_opt = Options { loss: Loss::Huber(T::lit(1e6)), ..fast_opt };
            let mk = |opt| Ctx {
                points: &pts,
                stride: 1,
                finish: false,
                statistical_stop: false,
                weights: Some(&w),
                intrinsics: Some(k),
                opt,
                obs: Image(&obs),
                columns: Columns::NONE,
            };
            let (fast, slow) = (mk(fast_opt), mk(slow_opt));
            let tol = |x: T| T::lit(64.0) * T::EPS * T::from_count(n) * (T::one() + x.abs());
            for pass in [Pass::Full { store: false }, Pass::Gradient] {
                let a = fast.pass::<6, Se3Compositional>(&pose, pass, &mut []).unwrap();
                let b = slow.pass::<6, Se3Compositional>(&pose, pass, &mut []).unwrap();
                for (x, y, what) in
                    [(a.cost, b.cost, "cost"), (a.wsq, b.wsq, "wsq"), (a.sq, b.sq, "sq"), (a.px, b.px, "px")]
                {
                    assert!((x - y).abs() <= tol(y) * y, "{} n {n} {pass:?} {what}: {x} vs {y}", T::NAME);
                }
                for r in 0..6 {
                    assert!((a.g[r] - b.g[r]).abs() <= tol(b.g[r]), "{} n {n} {pass:?} g{r}", T::NAME);
                    if pass != Pass::Gradient {
                        for c in r..6 {
                            assert!(
                                (a.q[r][c] - b.q[r][c]).abs() <= tol(b.q[r][c]),
                                "{} n {n} q{r}{c}",
                                T::NAME
                            );
                        }
                    }
                }
            }
        }
    }

    #[cfg(feature = "alloc")]
    #[test]
    fn weighted_lane_kernels_equal_generic_pass() {
        weighted_lanes_equal_generic::<f64>();
        weighted_lanes_equal_generic::<f32>();
    }

    #[cfg(feature = "alloc")]
    #[test]
    fn lane_kernels_equal_generic_pass_f64() {
        lanes_equal_generic::<f64>();
    }

    #[cfg(feature = "alloc")]
    #[test]
    fn lane_kernels_equal_generic_pass_f32() {
        lanes_equal_generic::<f32>();
    }

    /// The closed-form kernel's sums equal the generic path's (forced by a Huber loss whose
    /// threshold no residual reaches, so the loss is the squared one).
    #[test]
    fn closed_form_kernel_equals_generic_pass() {
        let mut rng = Rng::new(3);
        let pose = Se3::new(rng.rotation::<f64>(), Vector3::new(0.1, -0.2, 5.0));
        let pts: [Vector3<f64>; 20] = core::array::from_fn(|_| {
            Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
        });
        let obs: [Vector2<f64>; 20] = core::array::from_fn(|i| {
            let c = pose.transform_point(&pts[i]);
            Vector2::new(c.x / c.z + 1e-3 * rng.normal::<f64>(), c.y / c.z + 1e-3 * rng.normal::<f64>())
        });
        let w: [f64; 20] = core::array::from_fn(|i| 0.5 + i as f64 * 0.1);
        let mut fast_opt = Options::<f64>::default();
        let mut slow_opt = fast_opt;
        slow_opt.loss = Loss::Huber(1e6);
        fast_opt.loss = Loss::Squared;
        let mk = |opt| Ctx {
            points: &pts,
            stride: 1,
            finish: false,
            statistical_stop: false,
            weights: Some(&w[..]),
            intrinsics: None,
            opt,
            obs: Image(&obs),
            columns: Columns::NONE,
        };
        let (fast, slow) = (mk(fast_opt), mk(slow_opt));
        let mut ws1 = [0.0; 240];
        let mut ws2 = [0.0; 240];
        let a = fast.pass::<6, Se3Compositional>(&pose, Pass::Full { store: true }, &mut ws1).unwrap();
        let b = slow.pass::<6, Se3Compositional>(&pose, Pass::Full { store: true }, &mut ws2).unwrap();
        for r in 0..6 {
            assert!((a.g[r] - b.g[r]).abs() < 1e-12 * (1.0 + b.g[r].abs()));
            for c in r..6 {
                assert!(
                    (a.q[r][c] - b.q[r][c]).abs() < 1e-12 * (1.0 + b.q[r][c].abs()),
                    "q{r}{c}: {} {}",
                    a.q[r][c],
                    b.q[r][c]
                );
            }
        }
        for (x, y) in ws1.iter().zip(&ws2) {
            assert!((x - y).abs() < 1e-12 * (1.0 + y.abs()));
        }
        assert!((a.cost - b.cost).abs() < 1e-15);
        let ga =
            fast.pass::<6, Se3Compositional>(&pose, Pass::FixedGradient { with_q: false }, &mut ws1).unwrap();
        let gb =
            slow.pass::<6, Se3Compositional>(&pose, Pass::FixedGradient { with_q: false }, &mut ws2).unwrap();
        for r in 0..6 {
            assert!((ga.g[r] - gb.g[r]).abs() < 1e-12 * (1.0 + gb.g[r].abs()));
        }
    }
}
