//! The patent's iterative solver (ES 2 399 636 T3 / EP 2382599, figs. 2-10, claims 1-11):
//! Gauss-Newton or Levenberg-Marquardt on the geometric error, with a Jacobian that is either
//! updated every iteration or computed once at the initial estimate `T1` and not updated.
//!
//! **Problem.** 2D-3D (claim 1): reference points `P_i*` and normalized image points
//! `m_i = K^-1 p_i`, error `e = [m_i - pi(T P_i*)]` (2N). 3D-3D (claim 2, a time-of-flight or
//! stereo camera): error `e = [P_i - T P_i*]` (3N). The cost is `sum_i w_i rho(|e_i|^2)`, with
//! optional per-point weights `w_i` (the patent cites covariance weighting) and robust losses
//! (Huber, Cauchy) applied by iterative reweighting.
//!
//! **Iteration.** With `J = d pi / d d` (the prediction's Jacobian with respect to the update
//! `d`), Gauss-Newton solves `J d = e` in the least-squares sense, `d = (J^T J)^-1 J^T e`, and
//! Levenberg-Marquardt `(J^T J + lambda I) d = J^T e` (claims 5-8), `lambda` divided by 10 when
//! the cost decreases and multiplied by 10 (the step retried) when it does not. The `I` is taken
//! in variables scaled by `diag(J^T J)` at `T1` (Marquardt's `lambda diag(J^T J)`), so that the
//! damping is independent of the units of the world: with the literal `lambda I`, translation
//! and rotation columns differ by the scene's depth squared.
//!
//! **Jacobian strategies** ([`JacobianStrategy`]):
//! - `Updated`: `J` at every iterate (the conventional figs. 2-5);
//! - `Fixed`: `J` and `Q = J^T J` at `T1` only (fig. 6 for Gauss-Newton, fig. 8 for LM); each
//!   iteration solves the 6x6 system by Cholesky;
//! - `FixedPseudoInverse`: additionally the pseudo-inverse `Jp = Q^-1 J^T` precomputed (fig. 7,
//!   claim 6), so a Gauss-Newton iteration is one pass `d = Jp e`; for LM, `Q` precomputed and
//!   the step by the generalized inverse (fig. 9, claim 8);
//! - `FixedEigen`: additionally `Q = V L V^T` precomputed (of the scaled `Q`), so
//!   `(Q + lambda I)^-1` is the diagonal scaling `V (L + lambda)^-1 V^T` (fig. 10).
//!
//! `J` fixed at `T1` is the patent's point: each iteration costs a residual pass and a
//! 6-vector product instead of a Jacobian and a 6x6 normal matrix. A fixed `J` converges
//! linearly, and near (not always at) the least-squares optimum; [`Options::polish`] ends
//! with Gauss-Newton steps on the updated Jacobian, which reach it.
//!
//! **Update parametrizations** ([`model`]): se(3) with the exponential map (the patent's
//! formula, compositional `T <- exp(d) T` or additive), Euler angles + R^3, and the 7-entry
//! quaternion with its constraint. Jacobians are analytic, or central differences through
//! the same update ([`Derivatives`]).
//!
//! **No allocator.** The fixed strategies keep `J` (or `Jp`) for every point: a workspace of
//! [`workspace_len`] numbers that the caller passes (`refine_in`); with the `alloc` feature
//! [`refine`] makes it.

pub mod model;
mod solver;

#[cfg(feature = "alloc")]
pub(crate) use solver::planar_subset;
#[cfg(feature = "alloc")]
pub use solver::refine;
#[cfg(feature = "alloc")]
pub(crate) use solver::Refined;
#[cfg(feature = "alloc")]
pub(crate) use solver::{fill_columns_finite, pixel_sq_columns, pnp_columns_len, refine_starts_columns};
pub use solver::{refine_in, workspace_len};
pub(crate) use solver::{refine_validated, subset_stride, Finish};

use crate::camera::Intrinsics;
use crate::dlt::linear_pose_of_stride;
use crate::real::all_finite_vectors;
use crate::register::register_3d3d;
use crate::{Error, Real, Result, Se3};
use nalgebra::{Matrix6, Vector2, Vector3};

/// Gauss-Newton or Levenberg-Marquardt (patent figs. 2 and 4).
///
/// ```
/// use pose_core::refine::{Algorithm, Options};
/// assert_eq!(Options::<f64>::method("lm").unwrap().algorithm, Algorithm::LevenbergMarquardt);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algorithm {
    /// Gauss-Newton: `J d = e`.
    GaussNewton,
    /// Levenberg-Marquardt: `(J^T J + lambda D) d = J^T e`, `D = diag(J^T J)` at `T1`.
    LevenbergMarquardt,
}

/// When the Jacobian is computed (see the module docs).
///
/// ```
/// use pose_core::refine::{JacobianStrategy, Options};
/// // The patent's fig. 10: J fixed at T1, Q = J^T J eigen-decomposed once.
/// assert_eq!(Options::<f64>::method("lm-fixed-eigen").unwrap().jacobian, JacobianStrategy::FixedEigen);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JacobianStrategy {
    /// Every iteration (figs. 2-5).
    Updated,
    /// Once, at `T1` (figs. 6 and 8).
    Fixed,
    /// Once, with the pseudo-inverse precomputed (fig. 7; fig. 9 for LM).
    FixedPseudoInverse,
    /// Once, with `Q`'s eigen-decomposition precomputed (fig. 10).
    FixedEigen,
}

/// The parametrization of the update `d` (patent, "La parametrizacion").
///
/// ```
/// use pose_core::refine::{solve_pnp_in, workspace_len, Options, PoseParametrization};
/// # use nalgebra::{Vector2, Vector3};
/// # use pose_core::{Rotation, Se3};
/// # let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// # let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// # let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let mut o = Options::method("gn").unwrap();
/// o.parametrization = PoseParametrization::Quaternion; // 7 entries and the unit-norm row
/// let p = pose_core::refine::Problem::pnp(&pts, &m);
/// let s = pose_core::refine::solve_pnp_in(&p, &o, &mut vec![0.0; pose_core::refine::workspace_len(&p, &o)]).unwrap();
/// assert!(s.pose.rotation.angle_to(&truth.rotation) < 1e-10);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PoseParametrization {
    /// se(3), the Lie algebra (claims 9-11).
    Se3,
    /// Euler angles (the patent's `Rz Ry Rx`) and R^3.
    EulerR3,
    /// Quaternion and R^3, 7 entries with the unit-norm constraint.
    Quaternion,
}

/// Compositional `T <- dT(d) T` or additive update of the parameters.
///
/// ```
/// use pose_core::refine::{solve_pnp_in, workspace_len, Options, Problem, Update};
/// # use nalgebra::{Vector2, Vector3};
/// # use pose_core::{Rotation, Se3};
/// # let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// # let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// # let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let mut o = Options::method("gn").unwrap();
/// o.update = Update::Additive;
/// assert!({ let (p, o) = (Problem::pnp(&pts, &m), o); solve_pnp_in(&p, &o, &mut vec![0.0; workspace_len(&p, &o)]) }.unwrap().pose.rotation.angle_to(&truth.rotation) < 1e-10);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Update {
    /// `T <- dT(d) T` (claim 4).
    Compositional,
    /// parameters `<-` parameters + `d`.
    Additive,
}

/// Analytic Jacobians, or central differences taken through the same update (for checking
/// and for models without an analytic Jacobian).
///
/// ```
/// use pose_core::refine::{solve_pnp_in, workspace_len, Derivatives, Options, Problem};
/// # use nalgebra::{Vector2, Vector3};
/// # use pose_core::{Rotation, Se3};
/// # let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// # let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// # let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let mut o = Options::method("lm").unwrap();
/// o.derivatives = Derivatives::CentralDifferences; // the analytic J's check
/// assert!({ let (p, o) = (Problem::pnp(&pts, &m), o); solve_pnp_in(&p, &o, &mut vec![0.0; workspace_len(&p, &o)]) }.unwrap().pose.rotation.angle_to(&truth.rotation) < 1e-9);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Derivatives {
    /// Closed form.
    Analytic,
    /// Central differences, step `eps^(1/3)`.
    CentralDifferences,
}

/// The loss `rho(s)` of a squared residual `s = |e_i|^2` (per point).
///
/// ```
/// use pose_core::refine::{solve_pnp_in, workspace_len, Loss, Options, Problem};
/// # use nalgebra::{Vector2, Vector3};
/// # use pose_core::{Rotation, Se3};
/// # let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// # let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// # let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let mut bad = m.clone();
/// bad[4] += Vector2::new(0.05, -0.03); // an outlier (40 px at f = 800)
/// let squared = { let (p, o) = (Problem::pnp(&pts, &bad), Options::method("gn").unwrap()); solve_pnp_in(&p, &o, &mut vec![0.0; workspace_len(&p, &o)]) }.unwrap();
/// let mut o = Options::method("gn").unwrap();
/// o.loss = Loss::Huber(2.0 / 800.0); // 2 px, in normalized units
/// let huber = { let (p, o) = (Problem::pnp(&pts, &bad), o); solve_pnp_in(&p, &o, &mut vec![0.0; workspace_len(&p, &o)]) }.unwrap();
/// let err = |s: &pose_core::refine::Solution<f64>| s.pose.rotation.angle_to(&truth.rotation);
/// assert!(err(&huber) < err(&squared) / 3.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Loss<T> {
    /// `rho(s) = s`.
    Squared,
    /// Huber with threshold `k` (in the residual's units): `s` below `k^2`, `2 k sqrt(s) - k^2` above.
    Huber(T),
    /// Cauchy with scale `k`: `k^2 ln(1 + s / k^2)`.
    Cauchy(T),
}

impl<T: Real> Loss<T> {
    /// `(rho(s), rho'(s))`.
    #[inline(always)]
    pub(crate) fn eval(&self, s: T) -> (T, T) {
        match *self {
            Loss::Squared => (s, T::one()),
            Loss::Huber(k) => {
                let k2 = k * k;
                if s <= k2 {
                    (s, T::one())
                } else {
                    let r = s.fsqrt();
                    (T::lit(2.0) * k * r - k2, k / r)
                }
            }
            Loss::Cauchy(k) => {
                let k2 = k * k;
                (k2 * (T::one() + s / k2).ln(), T::one() / (T::one() + s / k2))
            }
        }
    }
}

/// When a fixed-Jacobian solve is polished on the updated Jacobian ([`Options::polish`]).
///
/// ```
/// use pose_core::refine::{Options, Polish};
/// assert_eq!(Options::<f64>::default().polish, Polish::Auto);
/// assert_eq!(Options::<f64>::method("gn-fixed").unwrap().polish, Polish::Never); // the patent's iteration as is
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Polish {
    /// Never: the patent's iteration as it is.
    Never,
    /// When the fixed iteration did not converge (the cost rose, LM found no decrease, or the
    /// iteration limit was reached) or moved far from where `J` was computed (more than
    /// 5 degrees, or 10 % of the distance, where its bias starts to show); below [`POLISH_BELOW`] points, where the linear `T1` is
    /// often too poor for a fixed Jacobian (BENCHMARKS.md: 36 of 50 scenes at N = 6), the
    /// updated-Jacobian LM runs from `T1` instead of the fixed iteration.
    Auto,
    /// Always.
    Always,
}

/// Below this many points [`Polish::Auto`] always polishes.
pub const POLISH_BELOW: usize = 30;

/// [`Options::subset_points`] applies from this many times the subset's size.
pub const SUBSET_FACTOR: usize = 2;

/// The planar start (homography and IPPE) reads at most this many evenly spaced points where
/// the refinement iterates on a subset (all of them when [`Options::linear_points`] is 0), in
/// both types: 128, as before `T1` went to 32 in f64. From 32 it saved 8.6 % of the
/// instructions at N = 1000 but cost 1.5 % more at 10,000 (more iterations from a worse
/// start), and from 64 the median rotation error at 10,000 moved by 1.3 % (`callgrind`, 300
/// scenes). A constant rather than a field of [`Options`]: one more field grew the firmware's
/// solve by 120 bytes of copies.
pub const PLANAR_START_POINTS: usize = 128;

/// Why the iteration stopped.
///
/// ```
/// use pose_core::refine::{solve_pnp_in, workspace_len, Options, Problem, Termination};
/// # use nalgebra::{Vector2, Vector3};
/// # use pose_core::{Rotation, Se3};
/// # let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// # let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// # let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let s = { let (p, o) = (Problem::pnp(&pts, &m), Options::method("lm").unwrap()); solve_pnp_in(&p, &o, &mut vec![0.0; workspace_len(&p, &o)]) }.unwrap();
/// assert_ne!(s.termination, Termination::MaxIterations);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Termination {
    /// The step fell below [`Options::step_tolerance`].
    SmallStep,
    /// The relative cost decrease fell below [`Options::cost_tolerance`].
    SmallCostDecrease,
    /// The cost is zero (to rounding): an exact fit.
    ZeroCost,
    /// [`Options::max_iterations`] reached.
    MaxIterations,
    /// LM could not decrease the cost for any damping up to its limit.
    NoDecrease,
    /// Gauss-Newton increased the cost; the best iterate is returned.
    CostIncreased,
}

/// Solver configuration. Every default lives here (the Python and CLI faces read them).
///
/// ```
/// use pose_core::refine::{Options, JacobianStrategy, Algorithm};
/// let o = Options::<f64>::method("gn-fixed-pinv").unwrap();
/// assert_eq!(o.jacobian, JacobianStrategy::FixedPseudoInverse);
/// assert_eq!(o.algorithm, Algorithm::GaussNewton);
/// assert_eq!(Options::<f64>::method("auto").unwrap(), Options::default());
/// assert_eq!(Options::<f64>::default().max_iterations, 50);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Options<T> {
    /// Gauss-Newton or LM.
    pub algorithm: Algorithm,
    /// When `J` is computed.
    pub jacobian: JacobianStrategy,
    /// How `d` is parametrized.
    pub parametrization: PoseParametrization,
    /// Compositional or additive.
    pub update: Update,
    /// Analytic or numeric `J`.
    pub derivatives: Derivatives,
    /// The loss.
    pub loss: Loss<T>,
    /// Iteration limit (each LM retry with a larger `lambda` counts as an iteration).
    pub max_iterations: usize,
    /// Stop when `|d|` falls below this (radians and scene units).
    pub step_tolerance: T,
    /// Stop when the relative cost decrease falls below this.
    pub cost_tolerance: T,
    /// LM's initial `lambda`; the damping is `lambda diag(J^T J)` at the start (Marquardt's
    /// scaling, so that it does not depend on the world's units).
    pub lambda_initial: T,
    /// Whether a fixed-Jacobian solve ends with Levenberg-Marquardt steps on the updated
    /// Jacobian (at most [`Options::polish_steps`]), which reach the least-squares optimum: a
    /// Gauss-Newton step when the fixed iteration stopped near it, more when `T1` was too far
    /// for the fixed Jacobian to work.
    pub polish: Polish,
    /// How many polishing steps at most.
    pub polish_steps: usize,
    /// [`solve_pnp_in`] computes `T1` from at most this many correspondences, evenly spaced in
    /// the input order (0: all). The linear estimate costs about 250 instructions a point in
    /// f64 (its 60 moment sums), several of the refinement's passes; the refinement uses every
    /// point, and `T1` only has to start it. 32: over 300 scenes per N (1 px noise, the peer
    /// comparison's box; `callgrind` of `examples/start_study.rs`, the baseline copy), against 128 before, N = 50 / 100 /
    /// 300 / 1000 / 10,000 cost 10 / 21 / 9 / 5.8 / 1 % fewer instructions for 5-8 % more
    /// iterations, the median rotation error within 0.35 % (the same to four digits from
    /// 1000); 24 and 16 saved no more and took more iterations. In f32 128: its fixed
    /// Jacobian's fixed point moves with `T1` (from 32 points the median rotation error at 50
    /// object sizes and 2 px rose 7 %). The planar paths of [`crate::solve`] start both IPPE
    /// poses from [`PLANAR_START_POINTS`] where the refinement iterates on a subset.
    pub linear_points: usize,
    /// [`refine_in`] iterates on this many evenly spaced points (every `ceil(N / m)`-th)
    /// when there are at least [`SUBSET_FACTOR`] times as many, then finishes over every point
    /// from the subset's optimum with Gauss-Newton steps on `J^T J` of the first pass and the
    /// gradient updated, stopping when the remaining step is within a quarter of a standard
    /// error of the estimate (its Mahalanobis length under the covariance): usually two passes
    /// over all the points instead of five or six, and the same optimum (`tests/suite/subset.rs`).
    /// Only for the squared loss (weights are fine: RANSAC's refits weigh the outliers 0); 0
    /// turns it off, and the named patent iterations ([`Options::method`]) run as the patent
    /// writes them, on every point. The planar paths of [`crate::solve`] grow it as `sqrt(N)`
    /// beyond `20 m` points (a planar pose is worse conditioned: ARCHITECTURE.md, "Large N").
    /// Below the subset, from [`POLISH_BELOW`] points, f64 runs the subset's iteration on every
    /// point instead of the fixed Jacobian (to the optimum, and faster: ARCHITECTURE.md).
    pub subset_points: usize,
    /// When the entry points from pixels ([`crate::solve`]) accept the pose they found.
    pub acceptance: Acceptance<T>,
}

/// The acceptance test every pose from pixels passes before it is returned
/// ([`crate::solve::accept`]): every point in front of the camera, and a reprojection error
/// consistent with the data. Consistent means at most `max_rms_angle` times the focal length
/// (an angle: resolution-independent, and meaningful for normalized coordinates with `K = I`)
/// and at most `max_rms_fraction` of the pixels' own RMS spread about their centroid (for long
/// focal lengths, where an angle allows many pixels). The statistic is the RMS error; under a
/// robust loss, which declares that outliers exist, it is the median error scaled to estimate
/// the RMS of the inliers (`x 1.2011`, exact for Gaussian noise), so that up to half the points
/// may be outliers.
///
/// Why: a closed form returns *some* pose even for points that admit none (OpenCV's accuracy
/// scenes with points behind the camera, the six points of OpenCV issue 25094); an RMS of
/// 37-5171 px was returned as a success before this test existed. The defaults (0.05 rad,
/// 40 px at f = 800 px; half the spread) are lenient on purpose: they refuse every such pose
/// measured (0.092 rad and up, but for exact fits) while the closed forms' honest poses on
/// noisy data pass (1 px noise, f = 800: P3P on 4 points reaches 0.024 rad at its 99th
/// percentile); only the linear DLT's worst poses at N = 6, which miss by more than half the
/// image, are refused (BENCHMARKS.md, "The acceptance test").
///
/// ```
/// use pose_core::refine::{Acceptance, Options};
/// let a = Acceptance::<f64>::default();
/// assert_eq!((a.max_rms_angle, a.max_rms_fraction), (0.05, 0.5)); // 40 px at f = 800 px
/// // Accept anything in front of the camera:
/// let o = Options::<f64>::default().with_acceptance(Acceptance::any());
/// assert!(o.acceptance.max_rms_angle.is_infinite());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Acceptance<T> {
    /// Largest error statistic as an angle, radians: each residual through `K`'s linear part
    /// (`max_rms_angle` times the focal length in pixels when `fx = fy`; default 0.05).
    pub max_rms_angle: T,
    /// Largest error statistic over the pixels' RMS distance from their centroid (default 0.5).
    pub max_rms_fraction: T,
}

impl<T: Real> Default for Acceptance<T> {
    fn default() -> Self {
        Self { max_rms_angle: T::lit(0.05), max_rms_fraction: T::lit(0.5) }
    }
}

impl<T: Real> Acceptance<T> {
    /// The test with the given limits; an error unless both are positive (infinity allowed).
    ///
    /// ```
    /// use pose_core::refine::Acceptance;
    /// assert!(Acceptance::try_new(0.02_f64, 0.5).is_ok());
    /// assert!(Acceptance::try_new(0.0_f64, 0.5).is_err() && Acceptance::try_new(f64::NAN, 0.5).is_err());
    /// ```
    pub fn try_new(max_rms_angle: T, max_rms_fraction: T) -> Result<Self> {
        for (v, what) in [(max_rms_angle, "max_rms_angle"), (max_rms_fraction, "max_rms_fraction")] {
            if !(v > T::zero()) {
                return Err(Error::InvalidArgument {
                    what,
                    reason: "must be positive (infinity accepts any error)",
                });
            }
        }
        Ok(Self { max_rms_angle, max_rms_fraction })
    }

    /// No limit on the error: only points behind the camera (and non-finite poses) are refused.
    ///
    /// ```
    /// use pose_core::refine::Acceptance;
    /// assert!(Acceptance::<f32>::any().max_rms_fraction.is_infinite());
    /// ```
    pub fn any() -> Self {
        let inf = T::one() / T::zero();
        Self { max_rms_angle: inf, max_rms_fraction: inf }
    }
}

impl<T: Real> Default for Options<T> {
    /// Gauss-Newton with the Jacobian fixed at `T1` (fig. 6), polished when needed
    /// ([`Polish::Auto`]), se(3) compositional, analytic, squared loss, 50 iterations,
    /// tolerances `eps^(3/4)` on the step and `eps^(1/2)` on the relative cost decrease. This is
    /// the `"auto"` method: the fastest variant whose accuracy equals the updated-Jacobian
    /// optimum's (BENCHMARKS.md).
    fn default() -> Self {
        Self {
            algorithm: Algorithm::GaussNewton,
            jacobian: JacobianStrategy::Fixed,
            parametrization: PoseParametrization::Se3,
            update: Update::Compositional,
            derivatives: Derivatives::Analytic,
            loss: Loss::Squared,
            max_iterations: 50,
            step_tolerance: T::EPS.powf(T::lit(0.75)),
            cost_tolerance: T::EPS.fsqrt(),
            lambda_initial: T::lit(1e-3),
            polish: Polish::Auto,
            polish_steps: 10,
            // f64's iteration reaches the optimum whatever the start; f32's fixed Jacobian does
            // not (its fixed point moves with `T1`: from 32 points the median rotation error at
            // 50 object sizes, 2 px, rose 7 %, examples/numerical_limits.rs' test).
            linear_points: if T::EPS < T::lit(1e-10) { 32 } else { 128 },
            subset_points: 256,
            acceptance: Acceptance::default(),
        }
    }
}

impl<T: Real> Options<T> {
    /// These options with another acceptance test.
    ///
    /// ```
    /// use pose_core::refine::{Acceptance, Options};
    /// let o = Options::<f64>::default().with_acceptance(Acceptance::try_new(0.02, 0.25).unwrap());
    /// assert_eq!(o.acceptance.max_rms_angle, 0.02);
    /// ```
    pub fn with_acceptance(self, acceptance: Acceptance<T>) -> Self {
        Self { acceptance, ..self }
    }

    /// The options of an iterative method by name, [`Method::options`](crate::method::Method::options)
    /// from the defaults: `"gn"`, `"lm"` (updated Jacobian), `"gn-fixed"` (fig. 6),
    /// `"gn-fixed-pinv"` (fig. 7), `"lm-fixed"` (fig. 8), `"lm-fixed-eigen"` (fig. 10), all se(3)
    /// compositional and, being the patent's iterations, never polished; `"auto"` is
    /// [`Options::default`]. A closed form's name is an error: it has no solver options.
    ///
    /// ```
    /// use pose_core::refine::{Algorithm, JacobianStrategy, Options};
    /// let o = Options::<f32>::method("gn-fixed").unwrap();
    /// assert_eq!((o.algorithm, o.jacobian), (Algorithm::GaussNewton, JacobianStrategy::Fixed));
    /// assert!(Options::<f32>::method("newton").is_err());
    /// assert!(Options::<f32>::method("epnp").is_err());
    /// ```
    pub fn method(name: &str) -> Result<Self> {
        crate::method::Method::parse(name)?.refinement_options(&Self::default())
    }
}

/// What the camera observed.
///
/// ```
/// use pose_core::refine::{Observations, Problem};
/// use nalgebra::{Vector2, Vector3};
/// let (p, m) = ([Vector3::<f64>::zeros(); 3], [Vector2::zeros(); 3]);
/// assert!(matches!(Problem::pnp(&p, &m).observations, Observations::Normalized(_)));
/// assert!(matches!(Problem::registration(&p, &p).observations, Observations::Points(_)));
/// ```
#[derive(Clone, Copy, Debug)]
pub enum Observations<'a, T> {
    /// Normalized image points `m_i = K^-1 p_i` (undistorted): 2D-3D.
    Normalized(&'a [Vector2<T>]),
    /// 3D points in the camera frame (time-of-flight or stereo): 3D-3D.
    Points(&'a [Vector3<T>]),
    /// Unit bearing vectors (rays) in the camera frame: 2D-3D for wide-angle and fisheye
    /// lenses, whose rays far off axis the normalized plane stretches (a pixel at 80 degrees is
    /// 33 times longer there than on the axis). The residual is the chord `b_i - Q/|Q|` (3
    /// rows; its length is `2 sin(angle / 2)`, the angle to first order), defined for any
    /// direction of `Q`.
    Bearings(&'a [Vector3<T>]),
}

/// A pose problem: reference points, observations, optional weights, optional intrinsics (only
/// to report the RMS in pixels).
///
/// ```
/// use pose_core::refine::Problem;
/// use nalgebra::{Vector2, Vector3};
/// let pts = [Vector3::new(0.0, 0.0, 0.0)];
/// let obs = [Vector2::new(0.0, 0.0)];
/// let p = Problem::pnp(&pts, &obs);
/// assert_eq!(p.len(), 1);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a, T> {
    /// The reference points `P_i*` (world or object frame).
    pub points: &'a [Vector3<T>],
    /// What the camera saw of them.
    pub observations: Observations<'a, T>,
    /// Per-point weights `w_i >= 0` (for example `1 / sigma_i^2`).
    pub weights: Option<&'a [T]>,
    /// The camera's intrinsics, to report the RMS in pixels.
    pub intrinsics: Option<Intrinsics<T>>,
}

impl<'a, T: Real> Problem<'a, T> {
    /// 2D-3D: points and their normalized image points.
    ///
    /// ```
    /// use pose_core::refine::Problem;
    /// use nalgebra::{Vector2, Vector3};
    /// let (p, m) = ([Vector3::<f64>::zeros(); 6], [Vector2::zeros(); 6]);
    /// assert_eq!((Problem::pnp(&p, &m).len(), Problem::pnp(&p, &m).rows_per_point()), (6, 2));
    /// ```
    pub fn pnp(points: &'a [Vector3<T>], normalized: &'a [Vector2<T>]) -> Self {
        Self { points, observations: Observations::Normalized(normalized), weights: None, intrinsics: None }
    }
    /// 2D-3D on the unit sphere: points and the unit rays they were seen along
    /// ([`Observations::Bearings`]).
    ///
    /// ```
    /// use pose_core::refine::{refine, Options, Problem};
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 0.5));
    /// // Points all around the camera, up to 100 degrees off its axis.
    /// let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(2.0 * f.sin(), 2.0 * (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
    /// let rays: Vec<Vector3<f64>> = pts.iter().map(|p| (truth * p).normalize()).collect();
    /// let start = Se3::new(Rotation::identity(), Vector3::new(0.0, 0.0, 0.4));
    /// let s = refine(&Problem::bearings(&pts, &rays), &start, &Options::default()).unwrap();
    /// assert!(s.pose.rotation.angle_to(&truth.rotation) < 1e-10);
    /// ```
    pub fn bearings(points: &'a [Vector3<T>], rays: &'a [Vector3<T>]) -> Self {
        Self { points, observations: Observations::Bearings(rays), weights: None, intrinsics: None }
    }
    /// 3D-3D: `target ~ T source`.
    ///
    /// ```
    /// use pose_core::refine::Problem;
    /// use nalgebra::Vector3;
    /// let p = [Vector3::<f64>::zeros(); 4];
    /// assert_eq!(Problem::registration(&p, &p).rows_per_point(), 3);
    /// ```
    pub fn registration(source: &'a [Vector3<T>], target: &'a [Vector3<T>]) -> Self {
        Self { points: source, observations: Observations::Points(target), weights: None, intrinsics: None }
    }
    /// With per-point weights.
    ///
    /// ```
    /// use pose_core::refine::{solve_pnp_in, workspace_len, Options, Problem};
    /// # use nalgebra::{Vector2, Vector3};
    /// # use pose_core::{Rotation, Se3};
    /// # let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
    /// # let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
    /// # let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
    /// let mut bad = m.clone();
    /// bad[4] += Vector2::new(0.05, -0.03);
    /// let mut w = vec![1.0; 20];
    /// w[4] = 0.0; // the outlier does not count
    /// let s = { let (p, o) = (Problem::pnp(&pts, &bad).with_weights(&w), Options::default()); solve_pnp_in(&p, &o, &mut vec![0.0; workspace_len(&p, &o)]) }.unwrap();
    /// assert!(s.pose.rotation.angle_to(&truth.rotation) < 1e-10);
    /// ```
    pub fn with_weights(mut self, w: &'a [T]) -> Self {
        self.weights = Some(w);
        self
    }
    /// With intrinsics (for the RMS in pixels).
    ///
    /// ```
    /// use pose_core::refine::{solve_pnp_in, workspace_len, Options, Problem};
    /// use pose_core::camera::Intrinsics;
    /// # use nalgebra::{Vector2, Vector3};
    /// # use pose_core::{Rotation, Se3};
    /// # let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
    /// # let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
    /// # let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
    /// let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
    /// let s = { let (p, o) = (Problem::pnp(&pts, &m).with_intrinsics(k), Options::default()); solve_pnp_in(&p, &o, &mut vec![0.0; workspace_len(&p, &o)]) }.unwrap();
    /// assert!(s.rms_px.unwrap() < 1e-9); // reported in pixels too
    /// ```
    pub fn with_intrinsics(mut self, k: Intrinsics<T>) -> Self {
        self.intrinsics = Some(k);
        self
    }
    /// Number of correspondences.
    ///
    /// ```
    /// use pose_core::refine::Problem;
    /// use nalgebra::{Vector2, Vector3};
    /// assert_eq!(Problem::pnp(&[Vector3::<f32>::zeros(); 7], &[Vector2::zeros(); 7]).len(), 7);
    /// ```
    pub fn len(&self) -> usize {
        self.points.len()
    }
    /// `true` without correspondences.
    ///
    /// ```
    /// use pose_core::refine::Problem;
    /// use nalgebra::{Vector2, Vector3};
    /// assert!(Problem::<f64>::pnp(&[], &[] as &[Vector2<f64>]).is_empty());
    /// assert!(!Problem::pnp(&[Vector3::<f64>::zeros()], &[Vector2::zeros()]).is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Residual rows per point: 2 (image) or 3 (3D).
    ///
    /// ```
    /// use pose_core::refine::Problem;
    /// use nalgebra::{Vector2, Vector3};
    /// let p = [Vector3::<f64>::zeros(); 2];
    /// assert_eq!(Problem::pnp(&p, &[Vector2::zeros(); 2]).rows_per_point(), 2); // u and v
    /// assert_eq!(Problem::registration(&p, &p).rows_per_point(), 3); // x, y and z
    /// ```
    pub fn rows_per_point(&self) -> usize {
        match self.observations {
            Observations::Normalized(_) => 2,
            Observations::Points(_) | Observations::Bearings(_) => 3,
        }
    }

    /// Checks lengths, finiteness, weights and the minimum of 3 points.
    pub(crate) fn validate(&self) -> Result<()> {
        self.validate_with(true)
    }

    /// [`Problem::validate`], the finiteness of points and observations only when `finite`
    /// (not where the caller has checked them: the pixel path, whose planarity test and
    /// normalisation do).
    pub(crate) fn validate_with(&self, finite: bool) -> Result<()> {
        let n = self.points.len();
        let m = match self.observations {
            Observations::Normalized(o) => {
                if finite && !all_finite_vectors(o) {
                    return Err(Error::NonFinite { what: "image points" });
                }
                o.len()
            }
            Observations::Points(o) => {
                if finite && !all_finite_vectors(o) {
                    return Err(Error::NonFinite { what: "observed 3D points" });
                }
                o.len()
            }
            Observations::Bearings(o) => {
                if finite && !all_finite_vectors(o) {
                    return Err(Error::NonFinite { what: "bearing vectors" });
                }
                o.len()
            }
        };
        if m != n {
            return Err(Error::LengthMismatch { expected: n, got: m });
        }
        if n < 3 {
            return Err(Error::TooFewPoints { needed: 3, got: n });
        }
        if finite && !all_finite_vectors(self.points) {
            return Err(Error::NonFinite { what: "3D points" });
        }
        // As many as the points, finite, >= 0, not all zero (all zero left nothing to fit).
        crate::real::check_weights(self.weights, n)?;
        Ok(())
    }
}

/// The result of a solve.
///
/// ```
/// use pose_core::refine::{solve_pnp_in, workspace_len, Options, Problem};
/// # use nalgebra::{Vector2, Vector3};
/// # use pose_core::{Rotation, Se3};
/// # let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// # let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// # let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let s = { let (p, o) = (Problem::pnp(&pts, &m), Options::method("lm").unwrap()); solve_pnp_in(&p, &o, &mut vec![0.0; workspace_len(&p, &o)]) }.unwrap();
/// assert!(s.cost <= s.initial_cost && s.rms < 1e-12 && s.iterations > 0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solution<T> {
    /// `camera_from_world`.
    pub pose: Se3<T>,
    /// Iterations run (LM retries included), polishing steps included.
    pub iterations: usize,
    /// Cost `sum w_i rho(|e_i|^2)` at the initial pose.
    pub initial_cost: T,
    /// Cost at the returned pose.
    pub cost: T,
    /// RMS of `|e_i|` (unweighted): normalized image units, or scene units for 3D-3D.
    pub rms: T,
    /// RMS in pixels, when the problem has intrinsics (2D-3D only).
    pub rms_px: Option<T>,
    /// Why it stopped.
    pub termination: Termination,
    /// `sigma^2 (J^T J)^-1` for the left perturbation `T <- exp([v; w]) T`, `sigma^2` the
    /// residual variance `cost / (rows - 6)`. For the fixed strategies it is the precomputed `Q`
    /// at `T1` (free, as the patent notes); otherwise `J` at the last iterate. `None` when
    /// `J^T J` is singular or there are no spare degrees of freedom.
    pub covariance: Option<Matrix6<T>>,
}

/// 2D-3D from scratch: the patent's linear `T1` (from at most [`Options::linear_points`]
/// points), then [`refine_in`]. Needs 6 points for `T1`; an error when any point is behind the
/// camera at `T1` (or, where the iteration runs on a subset, at the subset's optimum).
///
/// ```
/// use pose_core::refine::{solve_pnp_in, workspace_len, Options, Problem};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let options = Options::default();
/// let mut ws = vec![0.0; workspace_len(&Problem::pnp(&pts, &m), &options)];
/// let s = solve_pnp_in(&Problem::pnp(&pts, &m), &options, &mut ws).unwrap();
/// assert!(s.pose.rotation.angle_to(&truth.rotation) < 1e-12);
/// ```
pub fn solve_pnp_in<T: Real>(
    problem: &Problem<'_, T>,
    options: &Options<T>,
    workspace: &mut [T],
) -> Result<Solution<T>> {
    solve_pnp_with(problem, options, workspace, true)
}

/// [`solve_pnp`] for a caller that has found its points and observations finite (at N =
/// 10,000 the two checks were 4 % of a solve from pixels).
#[cfg(feature = "alloc")]
/// `columns`, where given, hold the points as the finish's columns (3 N, filled by the
/// planarity test's pass); the workspace is then the rest.
pub(crate) fn solve_pnp_finite<T: Real>(
    problem: &Problem<'_, T>,
    options: &Options<T>,
    columns: Option<&[T]>,
) -> Result<Solution<T>> {
    let need = workspace_len(problem, options).saturating_sub(columns.map_or(0, |c| c.len()));
    T::with_scratch(need, |ws| solve_pnp_columns(problem, options, ws, false, columns))
}

fn solve_pnp_with<T: Real>(
    problem: &Problem<'_, T>,
    options: &Options<T>,
    workspace: &mut [T],
    check_finite: bool,
) -> Result<Solution<T>> {
    solve_pnp_columns(problem, options, workspace, check_finite, None)
}

/// [`solve_pnp_with`] with the points' columns filled (`solve_pnp_finite`); inlined, so that
/// the firmware's copy, which never has them, is the code it was.
#[inline(always)]
fn solve_pnp_columns<T: Real>(
    problem: &Problem<'_, T>,
    options: &Options<T>,
    workspace: &mut [T],
    check_finite: bool,
    columns: Option<&[T]>,
) -> Result<Solution<T>> {
    let Observations::Normalized(m) = problem.observations else {
        return Err(Error::InvalidArgument { what: "problem", reason: "solve_pnp needs image observations" });
    };
    problem.validate_with(check_finite)?;
    let n = problem.len();
    let step = if options.linear_points == 0 || n <= options.linear_points {
        1
    } else {
        n.div_ceil(options.linear_points)
    };
    // The depth of every point is checked by the refinement's passes over all of them.
    let t1 = linear_pose_of_stride(problem.points, m, step)?;
    solver::refine_columns(problem, &t1, options, columns, workspace, solver::Finish::Every)
}

/// 3D-3D from scratch (claim 2): the closed-form registration (Kabsch-Umeyama with the
/// reflection fix) as `T1`, then [`refine_in`]. `target ~ T source`.
///
/// ```
/// use pose_core::refine::{register_in, Options, Problem};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 1.0)).unwrap(), Vector3::new(1.0, 2.0, 3.0));
/// let src: Vec<Vector3<f64>> = (0..10).map(|i| { let f = i as f64; Vector3::new(f.sin(), f.cos(), 0.1 * f) }).collect();
/// let dst: Vec<_> = src.iter().map(|p| truth * p).collect();
/// let s = register_in(&Problem::registration(&src, &dst), &Options::method("lm").unwrap(), &mut []).unwrap();
/// assert!(s.pose.rotation.angle_to(&truth.rotation) < 1e-12);
/// ```
pub fn register_in<T: Real>(
    problem: &Problem<'_, T>,
    options: &Options<T>,
    workspace: &mut [T],
) -> Result<Solution<T>> {
    let Observations::Points(target) = problem.observations else {
        return Err(Error::InvalidArgument { what: "problem", reason: "register needs 3D observations" });
    };
    problem.validate()?;
    let t1 = register_3d3d(problem.points, target, problem.weights)?;
    refine_in(problem, &t1, options, workspace)
}

/// [`solve_pnp_in`] with a workspace it allocates (feature `alloc`).
///
/// ```
/// use pose_core::refine::{solve_pnp, Options, Problem};
/// # use nalgebra::{Vector2, Vector3};
/// # use pose_core::{Rotation, Se3};
/// # let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// # let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// # let m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// let s = solve_pnp(&Problem::pnp(&pts, &m), &Options::default()).unwrap();
/// assert!(s.pose.rotation.angle_to(&truth.rotation) < 1e-12);
/// ```
#[cfg(feature = "alloc")]
pub fn solve_pnp<T: Real>(problem: &Problem<'_, T>, options: &Options<T>) -> Result<Solution<T>> {
    T::with_scratch(workspace_len(problem, options), |ws| solve_pnp_in(problem, options, ws))
}

/// The patent's tracking setting: frames solved in order, each starting from the previous
/// frame's pose (the first from `initial`, or from `T1` when `None`). A frame that fails is
/// reported through `out` and the next frame starts again from its own `T1` (the track was
/// lost). `workspace` must hold [`workspace_len`] numbers for the largest frame.
///
/// ```
/// use pose_core::refine::{track_in, Options, Problem};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let pts: Vec<Vector3<f64>> = (0..12).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let frames: Vec<Vec<Vector2<f64>>> = (0..5).map(|k| {
///     let pose = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.0, 0.02 * k as f64, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 5.0));
///     pts.iter().map(|p| { let c = pose * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect()
/// }).collect();
/// let mut ws = vec![0.0; 12 * 2 * 6];
/// let mut poses = vec![];
/// track_in(frames.iter().map(|m| Problem::pnp(&pts, m)), None, &Options::default(), &mut ws,
///          |_, r| poses.push(r.unwrap().pose));
/// assert!((poses[4].rotation.log().y - 0.08).abs() < 1e-12);
/// ```
pub fn track_in<'a, T: Real + 'a, I: IntoIterator<Item = Problem<'a, T>>>(
    frames: I,
    initial: Option<Se3<T>>,
    options: &Options<T>,
    workspace: &mut [T],
    mut out: impl FnMut(usize, Result<Solution<T>>),
) {
    let mut previous = initial;
    for (k, problem) in frames.into_iter().enumerate() {
        let result = match previous {
            Some(start) => refine_in(&problem, &start, options, workspace),
            None => solve_pnp_in(&problem, options, workspace),
        };
        previous = result.as_ref().ok().map(|s| s.pose);
        out(k, result);
    }
}
