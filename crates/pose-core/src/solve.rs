//! One entry point for every pose method, from pixels and a camera (feature `alloc`): what the
//! Python and CLI faces call, so that neither reimplements any of the maths.
//!
//! The pixels are undistorted by the camera ([`Camera::unproject`]) to normalized points, then
//! the method runs ([`Method`], the registry of names). The iterative ones start from the patent's linear `T1` (or, for a
//! planar target, from the better of the two IPPE poses); `auto` is the default solver
//! ([`Options::default`]) on non-planar points and IPPE refined on planar ones.

use crate::camera::{Camera, Distortion};
use crate::dlt::linear_pose;
use crate::epnp::epnp;
use crate::p3p::p3p;
use crate::planar::{is_planar, planar_pose};
use crate::posit::{posit, posit_coplanar, PositOptions};
use crate::ransac::RansacOptions;
use crate::refine::{refine, Options, Problem, Refined, Solution};
use crate::track::{TrackStatus, Tracker, TrackerOptions};
use crate::{real::all_finite, Error, Real, Result, Se3};
use alloc::vec::Vec;
use nalgebra::{Matrix6, Vector2, Vector3};

pub use crate::method::Method;

/// A pose with what the faces report about it.
///
/// ```
/// use pose_core::solve::{solve_pnp_pixels, Method};
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::refine::Options;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts: Vec<Vector3<f64>> = (0..12).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let px: Vec<_> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
/// let e = solve_pnp_pixels(&pts, &px, &cam, Method::Auto, &Options::default()).unwrap();
/// assert!(e.rms_px < 1e-9 && e.covariance.is_some());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseEstimate<T> {
    /// `camera_from_world`.
    pub pose: Se3<T>,
    /// RMS reprojection error in pixels (through the camera's distortion).
    pub rms_px: T,
    /// Iterations of the iterative part (0 for the closed forms).
    pub iterations: usize,
    /// The 6x6 covariance of `[v; w]` (left perturbation) when the method computes one.
    pub covariance: Option<Matrix6<T>>,
    /// The method that produced it.
    pub method: &'static str,
}

/// RMS reprojection error in pixels through the camera (infinite when a point is behind).
///
/// ```
/// use pose_core::solve::rms_px;
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::Se3;
/// use nalgebra::{Vector2, Vector3};
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let pose = Se3::new(pose_core::Rotation::identity(), Vector3::new(0.0, 0.0, 4.0));
/// // The point projects to (320, 240); the observation is 3 px to the right.
/// let e: f64 = rms_px(&cam, &pose, &[Vector3::zeros()], &[Vector2::new(323.0, 240.0)]);
/// assert!((e - 3.0).abs() < 1e-12);
/// ```
pub fn rms_px<T: Real>(camera: &Camera<T>, pose: &Se3<T>, points: &[Vector3<T>], pixels: &[Vector2<T>]) -> T {
    // In lanes where every point projects (the planar target's second pose at N = 10,000: this
    // pass, point by point through `Camera::project`, was a quarter of `solve_planar_pixels`).
    if let Some((s, _)) =
        (points.len() == pixels.len()).then(|| lane_sums(camera, pose, points, pixels)).flatten()
    {
        return (s / T::from_count(points.len().max(1))).fsqrt();
    }
    let mut s = T::zero();
    for (i, (p, q)) in points.iter().zip(pixels).enumerate() {
        match camera.project(&pose.transform_point(p), i) {
            Ok(px) => s += (px - q).norm_squared(),
            Err(_) => return T::max_value().unwrap_or(T::one() / T::EPS),
        }
    }
    (s / T::from_count(points.len().max(1))).fsqrt()
}

/// Normalized image points `m = K^-1 p` with the distortion removed; an error naming the first
/// pixel that cannot be undistorted.
///
/// ```
/// use pose_core::solve::normalize_pixels;
/// use pose_core::camera::{Camera, Intrinsics};
/// use nalgebra::Vector2;
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// assert_eq!(normalize_pixels(&cam, &[Vector2::new(400.0, 240.0)]).unwrap()[0], Vector2::new(0.1, 0.0));
/// assert!(normalize_pixels(&cam, &[Vector2::new(f64::NAN, 0.0)]).is_err());
/// ```
pub fn normalize_pixels<T: Real>(camera: &Camera<T>, pixels: &[Vector2<T>]) -> Result<Vec<Vector2<T>>> {
    if matches!(camera.distortion, Distortion::None) {
        // The finite check alone (the moments cost 1.5 us more at N = 10,000).
        let d: Vec<Vector2<T>> = pixels.iter().map(|p| camera.intrinsics.pixel_to_normalized(p)).collect();
        if !crate::real::all_finite_vectors(&d) {
            return Err(Error::NonFinite { what: "image point" });
        }
        return Ok(d);
    }
    normalize_lens(camera, pixels)
}

/// [`normalize_pixels`] and the pixels' spread ([`pixel_spread`]), which the acceptance test
/// takes: without a lens from the normalized points' moments in the same pass.
fn normalize_with_spread<T: Real>(camera: &Camera<T>, pixels: &[Vector2<T>]) -> Result<(Vec<Vector2<T>>, T)> {
    if matches!(camera.distortion, Distortion::None) {
        return normalize_pinhole(&camera.intrinsics, pixels);
    }
    Ok((normalize_lens(camera, pixels)?, pixel_spread(pixels)))
}

/// `K^-1 p` in a map the compiler vectorises, then one pass over the result in lanes (the AVX2
/// copy where the CPU has it) for the moments about the first point: finite sums mean every
/// point is finite (a NaN or an infinity makes its sums so), and `K`'s linear part turns them
/// into the pixels' spread. Separately the finite check and the spread were 10 % of a solve
/// at N = 10,000. Sums that overflow with every point finite (coordinates near the type's
/// range) take the pixels' own spread.
fn normalize_pinhole<T: Real>(
    k: &crate::camera::Intrinsics<T>,
    pixels: &[Vector2<T>],
) -> Result<(Vec<Vector2<T>>, T)> {
    let d: Vec<Vector2<T>> = pixels.iter().map(|p| k.pixel_to_normalized(p)).collect();
    let Some(first) = d.first().copied() else { return Ok((d, T::zero())) };
    let m = crate::wide::run(
        #[inline(always)]
        || moments_about(&d, first),
    );
    if !crate::real::all_finite(&m) {
        if !crate::real::all_finite_vectors(&d) {
            return Err(Error::NonFinite { what: "image point" });
        }
        return Ok((d, pixel_spread(pixels)));
    }
    let n = T::from_count(d.len());
    let (mx, my) = (m[0] / n, m[1] / n);
    let (vxx, vyy, vxy) = (m[2] / n - mx * mx, m[3] / n - my * my, m[4] / n - mx * my);
    let var = k.fx * k.fx * vxx + T::lit(2.0) * k.fx * k.skew * vxy + (k.skew * k.skew + k.fy * k.fy) * vyy;
    Ok((d, var.max(T::zero()).fsqrt()))
}

/// `[sum dx, sum dy, sum dx^2, sum dy^2, sum dx dy]` of `d - origin`, in four lanes.
#[inline(always)]
fn moments_about<T: Real>(d: &[Vector2<T>], origin: Vector2<T>) -> [T; 5] {
    let mut acc = [[T::zero(); 4]; 5];
    let chunks = d.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        let dx: [T; 4] = core::array::from_fn(|l| c[l].x - origin.x);
        let dy: [T; 4] = core::array::from_fn(|l| c[l].y - origin.y);
        for l in 0..4 {
            acc[0][l] += dx[l];
            acc[1][l] += dy[l];
            acc[2][l] += dx[l] * dx[l];
            acc[3][l] += dy[l] * dy[l];
            acc[4][l] += dx[l] * dy[l];
        }
    }
    for q in tail {
        let (dx, dy) = (q.x - origin.x, q.y - origin.y);
        acc[0][0] += dx;
        acc[1][0] += dy;
        acc[2][0] += dx * dx;
        acc[3][0] += dy * dy;
        acc[4][0] += dx * dy;
    }
    core::array::from_fn(|k| (acc[k][0] + acc[k][1]) + (acc[k][2] + acc[k][3]))
}

/// [`normalize_pixels`] through a lens.
fn normalize_lens<T: Real>(camera: &Camera<T>, pixels: &[Vector2<T>]) -> Result<Vec<Vector2<T>>> {
    if matches!(camera.distortion, Distortion::Fisheye(_) | Distortion::Polynomial(_)) {
        // Into a Vec of the right size (collecting the Results grew it by reallocation: a
        // quarter of this function's instructions at N = 1000).
        let mut out = Vec::with_capacity(pixels.len());
        let mut bad = T::zero();
        for p in pixels {
            let q = camera.unproject(p)?;
            bad += T::zero() * q.x + T::zero() * q.y;
            out.push(q);
        }
        return if bad == T::zero() { Ok(out) } else { Err(Error::NonFinite { what: "image point" }) };
    }
    // K^-1 in a map the compiler vectorises; whether every result is finite afterwards, in four
    // independent sums (a flag summed inside the map was one chain of dependent adds: 3.2 against
    // 1.8 ns per point at N = 10,000). The solver relies on it (`solve_pnp_finite`).
    let k = camera.intrinsics;
    let d: Vec<Vector2<T>> = pixels.iter().map(|p| k.pixel_to_normalized(p)).collect();
    if !crate::real::all_finite_vectors(&d) {
        return Err(Error::NonFinite { what: "image point" });
    }
    // The lenses on the normalized plane in lanes, eight points at a time: the radius' Newton
    // for the radial lens (`undistort_radial_lanes`), 2D Newton for the others
    // (`FullOpenCv::undistort_lanes`).
    let tol = crate::camera::distortion::pixel_tolerance::<T>() / k.fx.max(k.fy);
    let full = match &camera.distortion {
        Distortion::BrownConrady(b) if b.p1 == T::zero() && b.p2 == T::zero() => {
            let mut out = alloc::vec![Vector2::zeros(); d.len()];
            b.undistort_radial_lanes(&d, tol, &mut out)?;
            return Ok(out);
        }
        Distortion::BrownConrady(b) => crate::camera::FullOpenCv::from(*b),
        Distortion::FullOpenCv(f) => *f,
        // No lens (the fisheye and the polynomial returned above).
        _ => return Ok(d),
    };
    let mut out = alloc::vec![Vector2::zeros(); d.len()];
    full.undistort_lanes(&d, tol, &mut out)?;
    Ok(out)
}

/// The RMS distance of the pixels from their centroid (the scale of
/// [`Acceptance::max_rms_fraction`](crate::refine::Acceptance)), in one pass about the first
/// pixel (no cancellation when the pixels sit far from the origin).
fn pixel_spread<T: Real>(pixels: &[Vector2<T>]) -> T {
    let Some(origin) = pixels.first() else { return T::zero() };
    // In four lanes: one chain of dependent adds per sum was latency-bound.
    let mut acc = [[T::zero(); 3]; 4];
    let add = |a: &mut [T; 3], q: &Vector2<T>| {
        let (dx, dy) = (q.x - origin.x, q.y - origin.y);
        a[0] += dx;
        a[1] += dy;
        a[2] += dx * dx + dy * dy;
    };
    let chunks = pixels.chunks_exact(4);
    for q in chunks.remainder() {
        add(&mut acc[0], q);
    }
    for c in chunks {
        for (a, q) in acc.iter_mut().zip(c) {
            add(a, q);
        }
    }
    let [sx, sy, s2]: [T; 3] = core::array::from_fn(|k| (acc[0][k] + acc[1][k]) + (acc[2][k] + acc[3][k]));
    let n = T::from_count(pixels.len());
    let (mx, my) = (sx / n, sy / n);
    (s2 / n - mx * mx - my * my).max(T::zero()).fsqrt()
}

/// [`accept`] for a solution of the solver over every point (squared loss, no weights) on a
/// camera without distortion: its last pass already holds the test's sums (every point in
/// front, `sum |e|^2` in normalized units, which is the angular statistic here, and
/// `sum |K e|^2`), so only the pixels' spread is left to compute. Otherwise [`accept`].
fn accept_solution<T: Real>(
    camera: &Camera<T>,
    s: &Solution<T>,
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    spread: T,
    options: &Options<T>,
) -> Result<T> {
    let fused =
        matches!(camera.distortion, Distortion::None) && matches!(options.loss, crate::refine::Loss::Squared);
    match s.rms_px {
        Some(rms) if fused && points.len() == pixels.len() && !points.is_empty() => {
            finite_pose(&s.pose)?;
            if !rms.finite() {
                return Err(Error::NonFinite {
                    what: "reprojection error (the input exceeds the scalar type's range)",
                });
            }
            let limit = acceptance_limit(&options.acceptance, rms, s.rms, spread);
            if !(rms <= limit) {
                return Err(Error::PoorFit { rms_px: rms.to_f64(), limit_px: limit.to_f64() });
            }
            Ok(rms)
        }
        _ => accept(camera, &s.pose, points, pixels, options),
    }
}

/// The RMS error in pixels of a solution from normalized points: the solver's own sum where
/// the camera has no distortion (exact: the pixel error is `K e`), else through the lens.
fn solution_rms_px<T: Real>(
    camera: &Camera<T>,
    s: &Solution<T>,
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
) -> T {
    match s.rms_px {
        Some(r) if matches!(camera.distortion, Distortion::None) => r,
        _ => rms_px(camera, &s.pose, points, pixels),
    }
}

/// Both IPPE poses as the start of the refinement: from an evenly spaced subset of
/// [`crate::refine::PLANAR_START_POINTS`] when the refinement iterates on one (the closed
/// form's pose only has to start the iteration in the right branch; at N = 10,000 its passes
/// over every point were a third of the planar solve), else, or when the subset is degenerate
/// or [`Options::linear_points`] is 0, from every point.
/// The candidates' RMS is over the points they came from: it only decides which branches to
/// refine ([`AMBIGUOUS_RATIO`]), and the refinement compares them again.
fn planar_start<T: Real>(
    points: &[Vector3<T>],
    m: &[Vector2<T>],
    options: &Options<T>,
) -> Result<[crate::planar::PlanarCandidate<T>; 2]> {
    if crate::refine::subset_stride(points.len(), options).is_some() && options.linear_points > 0 {
        let stride = points.len().div_ceil(crate::refine::PLANAR_START_POINTS);
        let sub3: Vec<Vector3<T>> = points.iter().step_by(stride).copied().collect();
        let sub2: Vec<Vector2<T>> = m.iter().step_by(stride).copied().collect();
        if let Ok(c) = planar_pose(&sub3, &sub2) {
            return Ok(c);
        }
    }
    planar_pose(points, m)
}

/// Each of `starts` (the poses of a planar target) refined under `options`, the subset grown
/// for the planar pose's conditioning ([`crate::refine::planar_subset`]) ([`Refined`]: over
/// every point, or left at the subset's optimum when another start's is clearly better).
fn refine_starts<T: Real, const S: usize>(
    problem: &Problem<'_, T>,
    starts: &[Se3<T>; S],
    count: usize,
    options: &Options<T>,
    columns: Option<&[T]>,
) -> Result<[Refined<T>; S]> {
    let options = &crate::refine::planar_subset(problem.len(), options);
    // Both callers have found the points finite (the planarity test, or the pass that fills
    // the columns) and `normalize_pixels` the observations: not again (two passes: 4 % of a
    // planar solve at N = 10,000).
    problem.validate_with(false)?;
    let mut out = [Refined::Failed(Error::Degenerate { reason: "the start was not refined" }); S];
    let k = count.min(S);
    // The columns given stand for the workspace's 3 N; the rest (none where the subset
    // applies) from the scratch, not a second buffer of 3 N.
    let have = columns.map_or(0, |c| c.len());
    let need = crate::refine::workspace_len(problem, options).saturating_sub(have);
    T::with_scratch(need, |ws| {
        crate::refine::refine_starts_columns(
            problem,
            &starts[..k],
            options,
            columns,
            ws,
            &mut out[..k],
            crate::refine::Finish::Every,
        )
    })?;
    Ok(out)
}

/// The limit in pixels of the acceptance test for a statistic of `stat_px` pixels, or
/// `stat_angle` radians through K's linear part: the angular limit in pixels (the same ratio
/// as the statistic's) or the fraction of the spread, whichever is smaller.
fn acceptance_limit<T: Real>(a: &crate::refine::Acceptance<T>, stat_px: T, stat_angle: T, spread: T) -> T {
    let angle_limit_px =
        if stat_angle > T::zero() { a.max_rms_angle * (stat_px / stat_angle) } else { T::one() / T::zero() };
    angle_limit_px.min(a.max_rms_fraction * spread)
}

/// The acceptance test of every pose from pixels ([`Acceptance`](crate::refine::Acceptance)): a finite pose, every point in
/// front of the camera, and an error statistic within the limits of `options.acceptance`.
/// Returns the pose's RMS reprojection error in pixels; otherwise the error that says which
/// condition failed ([`Error::BehindCamera`], [`Error::PoorFit`]).
///
/// ```
/// use pose_core::solve::accept;
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::refine::Options;
/// use pose_core::{Error, Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let pose = Se3::new(Rotation::identity(), Vector3::new(0.0, 0.0, 4.0));
/// let pts = [Vector3::new(-1.0, -1.0, 0.0), Vector3::new(1.0, -1.0, 0.0), Vector3::new(0.0, 1.0, 0.5), Vector3::new(0.0, 0.0, 1.0)];
/// let mut px: Vec<Vector2<f64>> = pts.iter().map(|p| cam.project(&(pose * p), 0).unwrap()).collect();
/// px[0].x += 1.0; // one pixel of noise: accepted
/// assert!((accept(&cam, &pose, &pts, &px, &Options::default()).unwrap() - 0.5).abs() < 1e-12);
/// px[1].x += 100.0; // 50 px RMS > 40 px (0.05 rad at f = 800): refused
/// assert!(matches!(accept(&cam, &pose, &pts, &px, &Options::default()), Err(Error::PoorFit { .. })));
/// ```
pub fn accept<T: Real>(
    camera: &Camera<T>,
    pose: &Se3<T>,
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    options: &Options<T>,
) -> Result<T> {
    finite_pose(pose)?;
    if points.is_empty() || points.len() != pixels.len() {
        return Err(Error::LengthMismatch { expected: points.len(), got: pixels.len() });
    }
    let robust = !matches!(options.loss, crate::refine::Loss::Squared);
    // Each residual in pixels and as an angle (the pixel error through K's linear part,
    // skew included: exact without distortion, its local value with it).
    let k = camera.intrinsics;
    let angle2 = |d: Vector2<T>| {
        let ey = d.y / k.fy;
        let ex = (d.x - k.skew * ey) / k.fx;
        ex * ex + ey * ey
    };
    let mut errors = Vec::with_capacity(if robust { points.len() } else { 0 });
    let (mut sum, mut sum_angle) = (T::zero(), T::zero());
    let lanes = if robust { None } else { lane_sums(camera, pose, points, pixels) };
    if let Some((s, sa)) = lanes {
        (sum, sum_angle) = (s, sa);
    }
    for (i, (p, q)) in
        points.iter().zip(pixels).enumerate().take(if lanes.is_some() { 0 } else { points.len() })
    {
        let c = pose.transform_point(p);
        if !(c.z > T::zero()) {
            return Err(Error::BehindCamera { index: i });
        }
        let d = camera.project(&c, i)? - q;
        let (e, ea) = (d.norm_squared(), angle2(d));
        sum += e;
        sum_angle += ea;
        if robust {
            errors.push((e, ea));
        }
    }
    let n = T::from_count(points.len());
    let rms = (sum / n).fsqrt();
    if !rms.finite() {
        return Err(Error::NonFinite {
            what: "reprojection error (the input exceeds the scalar type's range)",
        });
    }
    let a = options.acceptance;
    let (stat_px, stat_angle) = if robust {
        // The median of |e| for isotropic Gaussian noise is sigma sqrt(2 ln 2); the RMS of |e| is
        // sigma sqrt(2): the ratio 1.2011 makes the median an estimate of the inliers' RMS.
        let mid = errors.len() / 2;
        let order = |x: &(T, T), y: &(T, T)| x.0.partial_cmp(&y.0).unwrap_or(core::cmp::Ordering::Equal);
        let (_, m, _) = errors.select_nth_unstable_by(mid, order);
        let scale = T::lit(1.2011224087864498);
        (m.0.fsqrt() * scale, m.1.fsqrt() * scale)
    } else {
        (rms, (sum_angle / n).fsqrt())
    };
    let limit = acceptance_limit(&a, stat_px, stat_angle, pixel_spread(pixels));
    // `!(<=)`: a NaN statistic or limit refuses rather than accepts.
    if !(stat_px <= limit) {
        return Err(Error::PoorFit { rms_px: stat_px.to_f64(), limit_px: limit.to_f64() });
    }
    Ok(rms)
}

/// [`accept`]'s two sums for a squared loss, eight points at a time without branches (the
/// compiler runs the lanes side by side; the loop of `Camera::project` per point, with its
/// behind-the-camera branch and its `Result`, was 17 ns a point at N = 10,000), through every
/// lens on the normalized plane. `None` where a point is not in front of the camera, beyond a
/// fisheye's valid angle, or where a sum is not finite (the full model's denominator at zero),
/// and for the thesis' polynomial: the point-by-point loop then runs and names the point.
fn lane_sums<T: Real>(
    camera: &Camera<T>,
    pose: &Se3<T>,
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
) -> Option<(T, T)> {
    // In AVX2 where the CPU has it (the planar target's second pose at N = 10,000: its RMS
    // pass 37 -> 19 us).
    crate::wide::run(|| lane_sums_lenses(camera, pose, points, pixels))
}

#[cfg_attr(not(target_arch = "arm"), inline(always))]
pub(crate) fn lane_sums_lenses<T: Real>(
    camera: &Camera<T>,
    pose: &Se3<T>,
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
) -> Option<(T, T)> {
    match &camera.distortion {
        Distortion::None => lane_sums_with(camera, pose, points, pixels, |m| (*m, true)),
        Distortion::BrownConrady(b) => lane_sums_with(camera, pose, points, pixels, |m| (b.distort(m), true)),
        Distortion::FullOpenCv(f) => lane_sums_with(camera, pose, points, pixels, |m| (f.distort(m), true)),
        Distortion::Fisheye(f) => {
            lane_sums_with(camera, pose, points, pixels, |m| (f.distort(m), f.in_range(m)))
        }
        Distortion::Polynomial(_) => None,
    }
}

/// [`lane_sums`] through one lens: `distort` gives the distorted normalized point and whether
/// the lens takes it.
#[cfg_attr(not(target_arch = "arm"), inline(always))]
fn lane_sums_with<T: Real>(
    camera: &Camera<T>,
    pose: &Se3<T>,
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    distort: impl Fn(&Vector2<T>) -> (Vector2<T>, bool),
) -> Option<(T, T)> {
    const L: usize = 8;
    let k = camera.intrinsics;
    let r = pose.rotation.matrix();
    let t = pose.translation;
    let (mut s, mut sa) = ([T::zero(); L], [T::zero(); L]);
    let mut ok = true;
    // K's reciprocals once (within an ulp of the quotients: the test's statistic, not a result).
    let (ifx, ify) = (T::one() / k.fx, T::one() / k.fy);
    // A function, not a closure, so that it is inlined into the AVX2 copy whatever the lens.
    #[cfg_attr(not(target_arch = "arm"), inline(always))]
    #[allow(clippy::too_many_arguments)] // one lane's inputs and its three accumulators
    fn lane<T: Real>(
        r: &nalgebra::Matrix3<T>,
        t: &Vector3<T>,
        k: &crate::camera::Intrinsics<T>,
        (ifx, ify): (T, T),
        distort: &impl Fn(&Vector2<T>) -> (Vector2<T>, bool),
        p: &Vector3<T>,
        q: &Vector2<T>,
        (s, sa, ok): (&mut T, &mut T, &mut bool),
    ) {
        let c = r * p + t;
        let iz = T::one() / c.z;
        let (m, taken) = distort(&Vector2::new(c.x * iz, c.y * iz));
        *ok &= c.z > T::zero() && taken;
        let d = k.normalized_to_pixel(&m) - q;
        let ey = d.y * ify;
        let ex = (d.x - k.skew * ey) * ifx;
        *s += d.norm_squared();
        *sa += ex * ex + ey * ey;
    }
    let mut pc = points.chunks_exact(L);
    let mut qc = pixels.chunks_exact(L);
    for (p, q) in (&mut pc).zip(&mut qc) {
        for l in 0..L {
            lane(r, &t, &k, (ifx, ify), &distort, &p[l], &q[l], (&mut s[l], &mut sa[l], &mut ok));
        }
    }
    for (i, (p, q)) in pc.remainder().iter().zip(qc.remainder()).enumerate() {
        lane(r, &t, &k, (ifx, ify), &distort, p, q, (&mut s[i], &mut sa[i], &mut ok));
    }
    let (sum, sum_angle) =
        (s.iter().fold(T::zero(), |a, x| a + *x), sa.iter().fold(T::zero(), |a, x| a + *x));
    (ok && sum.finite() && sum_angle.finite()).then_some((sum, sum_angle))
}

/// A pose with an infinite or NaN entry (input at the edge of the type's range) is an error.
fn finite_pose<T: Real>(pose: &Se3<T>) -> Result<()> {
    if all_finite(pose.rotation.matrix().as_slice()) && all_finite(pose.translation.as_slice()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what: "pose (the input exceeds the scalar type's range)" })
    }
}

/// Where a fisheye camera's rays reach beyond 60 degrees off axis (`|m|^2 > tan^2 60 = 3` on
/// the normalized plane) the iterative methods solve on the unit sphere
/// ([`Observations::Bearings`](crate::refine::Observations::Bearings)): the normalized plane
/// stretches a fisheye's pixel by `1 / cos^2` radially (8x at 70 degrees, 130x at 85), so its
/// residual would weigh the outer points by almost nothing; on the sphere a fisheye's pixel
/// noise is close to the same angle everywhere. A pinhole's pixels are uniform on the plane,
/// whose residual is the right one for it at any angle.
pub(crate) const WIDE_TAN_SQ: f64 = 3.0;

/// The unit rays of the normalized points where [`WIDE_TAN_SQ`] applies, else `None`.
fn wide_rays<T: Real>(camera: &Camera<T>, m: &[Vector2<T>]) -> Option<Vec<Vector3<T>>> {
    let wide = T::lit(WIDE_TAN_SQ);
    if !matches!(camera.distortion, Distortion::Fisheye(_)) || !m.iter().any(|v| v.norm_squared() > wide) {
        return None;
    }
    Some(m.iter().map(|v| Vector3::new(v.x, v.y, T::one()).normalize()).collect())
}

/// The iterative solve of a wide fisheye view ([`WIDE_TAN_SQ`]): the start from the points
/// within 60 degrees (the linear `T1` or both IPPE poses; all points where fewer than the
/// start needs lie there), refined on every point's ray; the lower cost wins, then the
/// acceptance test in pixels. Returns the solution and its RMS error in pixels.
#[allow(clippy::too_many_arguments)] // the pixel path's inputs and both option sets
fn solve_wide<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    m: &[Vector2<T>],
    rays: &[Vector3<T>],
    camera: &Camera<T>,
    planar: bool,
    o: &Options<T>,
    options: &Options<T>,
) -> Result<(Solution<T>, T)> {
    let wide = T::lit(WIDE_TAN_SQ);
    let (sp, sm): (Vec<Vector3<T>>, Vec<Vector2<T>>) =
        points.iter().zip(m).filter(|(_, v)| v.norm_squared() <= wide).map(|(p, v)| (*p, *v)).unzip();
    let need = if planar { 4 } else { 6 };
    let (sp, sm) = if sp.len() >= need { (&sp[..], &sm[..]) } else { (points, m) };
    let starts: Vec<Se3<T>> = if planar {
        planar_pose(sp, sm)?.iter().map(|c| c.pose).collect()
    } else {
        let narrow = Problem::pnp(sp, sm);
        let s = crate::refine::solve_pnp_finite(&narrow, o, None).map(|s| s.pose);
        alloc::vec![s.or_else(|e| epnp(sp, sm).map_err(|_| e))?]
    };
    let problem = Problem::bearings(points, rays).with_intrinsics(camera.intrinsics);
    let mut best: Option<Solution<T>> = None;
    let mut first_err = None;
    for start in &starts {
        match refine(&problem, start, o) {
            Ok(s) if best.as_ref().is_none_or(|b| s.cost < b.cost) => best = Some(s),
            Ok(_) => {}
            Err(e) => first_err = first_err.or(Some(e)),
        }
    }
    let best = best
        .ok_or(first_err.unwrap_or(Error::Degenerate { reason: "no wide-angle start could be refined" }))?;
    let rms = accept(camera, &best.pose, points, pixels, options)?;
    Ok((best, rms))
}

fn from_solution<T: Real>(
    s: Solution<T>,
    method: &'static str,
) -> (Se3<T>, usize, Option<Matrix6<T>>, &'static str) {
    (s.pose, s.iterations, s.covariance, method)
}

/// Solves a pose from 3D points and their pixels with a named method. See the module docs.
///
/// ```
/// use pose_core::solve::{solve_pnp_pixels, Method};
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let px: Vec<Vector2<f64>> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
/// for m in ["dlt", "epnp", "posit", "p3p", "lm", "auto"] {
///     let e = solve_pnp_pixels(&pts, &px, &cam, Method::parse(m).unwrap(), &Default::default()).unwrap();
///     assert!(e.pose.rotation.angle_to(&truth.rotation) < 1e-6, "{m}");
/// }
/// ```
pub fn solve_pnp_pixels<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    camera: &Camera<T>,
    method: Method,
    options: &Options<T>,
) -> Result<PoseEstimate<T>> {
    if points.len() != pixels.len() {
        return Err(Error::LengthMismatch { expected: points.len(), got: pixels.len() });
    }
    // The default method's finish over every point reads the points as columns, which the
    // planarity test's pass fills (from 512 points; none otherwise).
    let cols = if method == Method::Auto && points.len() >= 4 && plane_only(camera) {
        crate::refine::pnp_columns_len(points.len(), options)
    } else {
        0
    };
    T::with_scratch(cols, |columns| pnp_pixels_in(points, pixels, camera, method, options, columns))
}

/// Whether every solve of this camera is on the normalized plane, whose finish reads the
/// columns: not a fisheye, whose rays can reach beyond it ([`wide_rays`], solved on the unit
/// sphere).
fn plane_only<T: Real>(camera: &Camera<T>) -> bool {
    !matches!(camera.distortion, Distortion::Fisheye(_))
}

/// [`solve_pnp_pixels`] with `columns` of `3 N` (or none) for the planarity test to fill.
fn pnp_pixels_in<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    camera: &Camera<T>,
    method: Method,
    options: &Options<T>,
    columns: &mut [T],
) -> Result<PoseEstimate<T>> {
    // The iterative methods tell planar points from their spread, which finds a non-finite
    // point too: the separate check was a pass of its own (6 % of the solve at N = 10,000).
    let filled = !columns.is_empty();
    let planar = match method {
        m if m.is_iterative() && points.len() >= 4 && filled => {
            Some(crate::planar::is_planar_columns(points, columns)?)
        }
        m if m.is_iterative() && points.len() >= 4 => Some(is_planar(points)?),
        _ if !crate::real::all_finite_vectors(points) => return Err(Error::NonFinite { what: "3D points" }),
        _ => None,
    };
    let planar = || planar.map_or_else(|| is_planar(points), Ok);
    let columns = filled.then_some(&*columns);
    let (m, spread) = normalize_with_spread(camera, pixels)?;
    let problem = Problem::pnp(points, &m).with_intrinsics(camera.intrinsics);
    let mut accepted = None;
    let (pose, iterations, covariance, name) = match method {
        Method::Dlt => (linear_pose(points, &m)?, 0, None, "dlt"),
        Method::Posit => {
            let r = posit(points, &m, &PositOptions::default())?;
            if !r.converged {
                return Err(Error::NotConverged { what: "POSIT", iterations: r.iterations });
            }
            (r.pose, r.iterations, None, "posit")
        }
        Method::PositCoplanar => {
            let r = posit_coplanar(points, &m, &PositOptions::default())?;
            (r.solutions[0].pose, r.solutions[0].iterations, None, "posit-coplanar")
        }
        Method::P3p => {
            // Three points admit up to four poses that fit them exactly; a fourth picks one
            // (OpenCV's SOLVEPNP_P3P also takes four).
            if points.len() < method.min_points() {
                return Err(Error::TooFewPoints { needed: method.min_points(), got: points.len() });
            }
            let w = [points[0], points[1], points[2]];
            let rays = [m[0].push(T::one()), m[1].push(T::one()), m[2].push(T::one())];
            let sols = p3p(&w, &rays);
            let best = sols.as_slice().iter().map(|p| (rms_px(camera, p, points, pixels), *p)).fold(
                None,
                |b: Option<(T, Se3<T>)>, c| if b.is_none_or(|b| c.0 < b.0) { Some(c) } else { b },
            );
            let (_, pose) =
                best.ok_or(Error::Degenerate { reason: "P3P found no pose for the first three points" })?;
            (pose, 0, None, "p3p")
        }
        Method::Epnp => (epnp(points, &m)?, 0, None, "epnp"),
        Method::Gn
        | Method::Lm
        | Method::GnFixed
        | Method::GnFixedPinv
        | Method::LmFixed
        | Method::LmFixedEigen => {
            let (o, name) = (method.options(options), method.name());
            if let Some(rays) = wide_rays(camera, &m) {
                let (s, rms) = solve_wide(points, pixels, &m, &rays, camera, planar()?, &o, options)?;
                accepted = Some(rms);
                from_solution(s, name)
            } else if planar()? {
                let start = planar_pose(points, &m)?[0].pose;
                from_solution(refine(&problem, &start, &o)?, name)
            } else {
                let (s, rms) = nonplanar(&problem, points, pixels, (&m, spread, None), camera, &o, options)?;
                accepted = Some(rms);
                from_solution(s, name)
            }
        }
        Method::Auto => {
            if points.len() < method.min_points() {
                return Err(Error::TooFewPoints { needed: method.min_points(), got: points.len() });
            }
            if let Some(rays) = wide_rays(camera, &m) {
                let (s, rms) = solve_wide(points, pixels, &m, &rays, camera, planar()?, options, options)?;
                accepted = Some(rms);
                from_solution(s, "auto")
            } else if planar()? {
                // Both planar poses refined, the lower cost wins; the second only when its IPPE
                // error is within AMBIGUOUS_RATIO of the first's (each IPPE pose already sits
                // near the minimum of its branch, so a clearly worse one cannot win; at N = 1000
                // this halves the time, BENCHMARKS.md). From a subset, a branch is finished over
                // every point only when its subset optimum can win (solver::BRANCH_MARGIN).
                let cands = planar_start(points, &m, options)?;
                let (lo, hi) = if cands[0].rms <= cands[1].rms { (0, 1) } else { (1, 0) };
                let ambiguous = cands[hi].rms <= T::lit(AMBIGUOUS_RATIO) * cands[lo].rms;
                let starts = [cands[lo].pose, cands[hi].pose];
                let refined =
                    refine_starts(&problem, &starts, if ambiguous { 2 } else { 1 }, options, columns)?;
                let best = refined.iter().fold(None, |b: Option<Solution<T>>, r| match r {
                    Refined::Every(s) if b.as_ref().is_none_or(|b| s.cost < b.cost) => Some(*s),
                    _ => b,
                });
                let best = best.ok_or(Error::Degenerate { reason: "no planar pose could be refined" })?;
                accepted = Some(accept_solution(camera, &best, points, pixels, spread, options)?);
                from_solution(best, "auto")
            } else {
                let (s, rms) =
                    nonplanar(&problem, points, pixels, (&m, spread, columns), camera, options, options)?;
                accepted = Some(rms);
                from_solution(s, "auto")
            }
        }
    };
    let rms = match accepted {
        Some(rms) => rms,
        None => accept(camera, &pose, points, pixels, options)?,
    };
    Ok(PoseEstimate { pose, rms_px: rms, iterations, covariance, method: name })
}

/// The iterative solve of non-planar points with options `o`, accepted under `options`: the
/// patent's `T1` then the solver (N >= 6), or an EPnP start (N = 4, 5). When `T1` is degenerate
/// or singular, or its pose fails the acceptance test, the solver starts again from EPnP, then
/// from POSIT, and the first accepted pose wins: the 11-parameter projection of the DLT is not
/// determined by five coplanar points and one off their plane, though the pose is (the six
/// points of OpenCV issue 25094, where EPnP's pose lies in a wrong basin and POSIT's is exact).
/// Returns the solution and its RMS error in pixels.
fn nonplanar<T: Real>(
    problem: &Problem<'_, T>,
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    (m, spread, columns): (&[Vector2<T>], T, Option<&[T]>),
    camera: &Camera<T>,
    o: &Options<T>,
    options: &Options<T>,
) -> Result<(Solution<T>, T)> {
    let checked = |s: Result<Solution<T>>| -> Result<(Solution<T>, T)> {
        let s = s?;
        let rms = accept_solution(camera, &s, points, pixels, spread, options)?;
        Ok((s, rms))
    };
    let from = |start: Result<Se3<T>>| checked(start.and_then(|start| refine(problem, &start, o)));
    let from_posit = || from(posit(points, m, &PositOptions::default()).map(|r| r.pose));
    if points.len() < 6 {
        return from(epnp(points, m)).or_else(|e| from_posit().map_err(|_| e));
    }
    // The points were found finite by the planarity test, the normalized pixels by
    // `normalize_pixels`.
    match checked(crate::refine::solve_pnp_finite(problem, o, columns)) {
        Ok(r) => Ok(r),
        // When the other starts fail too, the first error is reported, unless another start
        // reached a pose whose fit was judged: a poor fit says more about the data than a
        // start that left a point behind the camera (30 % outliers: T1 from 32 of the points
        // put one behind, where the least-squares pose that EPnP starts is refused by the
        // acceptance test).
        Err(
            e @ (Error::Degenerate { .. }
            | Error::Singular { .. }
            | Error::PoorFit { .. }
            | Error::BehindCamera { .. }),
        ) => match from(epnp(points, m)) {
            Ok(r) => Ok(r),
            Err(e2) => from_posit().map_err(|e3| {
                [e, e2, e3].into_iter().find(|x| matches!(x, Error::PoorFit { .. })).unwrap_or(e)
            }),
        },
        Err(e) => Err(e),
    }
}

/// Every pose P3P finds for the first three points (OpenCV's `solveP3P`, which takes 3 or 4
/// points and solves the first three), each with its RMS error in pixels over all the points
/// given, best first. These are candidates, not one estimate: with three points each fits
/// exactly and only a fourth can tell them apart, so they are not put to the acceptance test;
/// none in front of the camera is `Degenerate`.
///
/// ```
/// use pose_core::solve::p3p_pixels;
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, 0.3)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts = [Vector3::zeros(), Vector3::x(), Vector3::y()];
/// let px: Vec<_> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
/// let all = p3p_pixels(&pts, &px, &cam).unwrap();
/// assert!(all.iter().any(|e| e.pose.rotation.angle_to(&truth.rotation) < 1e-9));
/// ```
pub fn p3p_pixels<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    camera: &Camera<T>,
) -> Result<Vec<PoseEstimate<T>>> {
    if points.len() != pixels.len() {
        return Err(Error::LengthMismatch { expected: points.len(), got: pixels.len() });
    }
    if !(3..=4).contains(&points.len()) {
        return Err(Error::InvalidArgument {
            what: "points",
            reason: "P3P takes 3 or 4 points (the first three are solved)",
        });
    }
    if points.iter().any(|p| !all_finite(p.as_slice())) {
        return Err(Error::NonFinite { what: "3D points" });
    }
    let m = normalize_pixels(camera, pixels)?;
    let w = [points[0], points[1], points[2]];
    let rays = [m[0].push(T::one()), m[1].push(T::one()), m[2].push(T::one())];
    let sols = p3p(&w, &rays);
    let mut out: Vec<PoseEstimate<T>> = sols
        .as_slice()
        .iter()
        .filter(|p| finite_pose(p).is_ok())
        .map(|p| PoseEstimate {
            pose: *p,
            rms_px: rms_px(camera, p, points, pixels),
            iterations: 0,
            covariance: None,
            method: "p3p",
        })
        .filter(|e| e.rms_px.finite() && e.rms_px < T::max_value().unwrap_or(T::one() / T::EPS))
        .collect();
    out.sort_by(|a, b| a.rms_px.partial_cmp(&b.rms_px).unwrap_or(core::cmp::Ordering::Equal));
    if out.is_empty() {
        return Err(Error::Degenerate {
            reason: "P3P found no pose in front of the camera for the first three points",
        });
    }
    Ok(out)
}

/// Within this ratio of RMS errors the two IPPE poses of a planar target are both refined by
/// the `auto` method.
pub const AMBIGUOUS_RATIO: f64 = 2.0;

/// Both poses of a planar target from pixels, best first, each refined by the default solver;
/// the best passes [`accept`], the other is reported with its error whatever it is. From 512
/// points ([`Options::subset_points`]) a branch whose optimum on the subset costs over 1.5
/// times the other's is left there, with its RMS over every point and no covariance: it cannot
/// be the better one, and its finish would be two more passes over every point.
///
/// ```
/// use pose_core::solve::solve_planar_pixels;
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::refine::Options;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.1)).unwrap(), Vector3::new(0.1, -0.1, 4.0));
/// let pts: Vec<Vector3<f64>> = (0..9).map(|i| Vector3::new((i % 3) as f64 * 0.5, (i / 3) as f64 * 0.5, 0.0)).collect();
/// let px: Vec<_> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
/// let [best, other] = solve_planar_pixels(&pts, &px, &cam, &Options::default()).unwrap();
/// assert!(best.rms_px <= other.rms_px && best.pose.rotation.angle_to(&truth.rotation) < 1e-9);
/// ```
pub fn solve_planar_pixels<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    camera: &Camera<T>,
    options: &Options<T>,
) -> Result<[PoseEstimate<T>; 2]> {
    if points.len() != pixels.len() {
        return Err(Error::LengthMismatch { expected: points.len(), got: pixels.len() });
    }
    // Where the finish reads the points as columns (from 512 points), they are filled here,
    // once, in the pass that checks them, and the pose that is not finished has its RMS from
    // them too.
    let cols =
        crate::refine::pnp_columns_len(points.len(), &crate::refine::planar_subset(points.len(), options));
    T::with_scratch(cols, |columns| planar_pixels_in(points, pixels, camera, options, columns))
}

/// [`solve_planar_pixels`] with `columns` of `3 N` (or none) to fill.
fn planar_pixels_in<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    camera: &Camera<T>,
    options: &Options<T>,
    columns: &mut [T],
) -> Result<[PoseEstimate<T>; 2]> {
    // The points checked once here and the pixels by `normalize_pixels`, not again by the
    // solver (its check of both was 8 % of this function at N = 10,000).
    let finite = if columns.is_empty() {
        crate::real::all_finite_vectors(points)
    } else {
        crate::refine::fill_columns_finite(points, columns)
    };
    if !finite {
        return Err(Error::NonFinite { what: "3D points" });
    }
    let columns = (!columns.is_empty()).then_some(&*columns);
    let (m, spread) = normalize_with_spread(camera, pixels)?;
    let problem = Problem::pnp(points, &m).with_intrinsics(camera.intrinsics);
    let cands = planar_start(points, &m, options)?;
    let refined = refine_starts(&problem, &[cands[0].pose, cands[1].pose], 2, options, columns)?;
    // The RMS of a pose over every point: without a lens from the columns in lanes, else
    // through the camera.
    let rms_of = |pose: &Se3<T>| match columns {
        Some(c) if matches!(camera.distortion, Distortion::None) => {
            crate::refine::pixel_sq_columns(points, c, &m, &camera.intrinsics, pose)
                .map_or(T::max_value().unwrap_or(T::one() / T::EPS), |s| {
                    (s / T::from_count(points.len())).fsqrt()
                })
        }
        _ => rms_px(camera, pose, points, pixels),
    };
    // Each estimate with the solution over every point it came from (whose sums the acceptance
    // test reuses).
    let est = |c: &crate::planar::PlanarCandidate<T>,
               r: &Refined<T>|
     -> (PoseEstimate<T>, Option<Solution<T>>) {
        let (pose, iterations) = match r {
            Refined::Every(s) => {
                let e = PoseEstimate {
                    pose: s.pose,
                    rms_px: solution_rms_px(camera, s, points, pixels),
                    iterations: s.iterations,
                    covariance: s.covariance,
                    method: "ippe",
                };
                return (e, Some(*s));
            }
            // The branch that cannot win, at its subset's optimum (its covariance would be
            // the subset's).
            Refined::Subset(s) => (s.pose, s.iterations),
            Refined::Failed(_) => (c.pose, 0),
        };
        let e = PoseEstimate { pose, rms_px: rms_of(&pose), iterations, covariance: None, method: "ippe" };
        (e, None)
    };
    let (a, b) = (est(&cands[0], &refined[0]), est(&cands[1], &refined[1]));
    let mut out = [a.0, b.0];
    let mut best = a.1;
    if out[1].rms_px < out[0].rms_px {
        out.swap(0, 1);
        best = b.1;
    }
    // The better pose passes the acceptance test like every other estimate; the other is the
    // alternative of the planar ambiguity, reported with its own error whatever it is.
    out[0].rms_px = match &best {
        Some(s) if s.pose == out[0].pose => accept_solution(camera, s, points, pixels, spread, options)?,
        _ => accept(camera, &out[0].pose, points, pixels, options)?,
    };
    finite_pose(&out[1].pose)?;
    if !out[1].rms_px.finite() {
        return Err(Error::NonFinite { what: "planar pose's reprojection error" });
    }
    Ok(out)
}

pub use crate::ransac::{ransac_options_px, DEFAULT_RANSAC_THRESHOLD_PX};

/// P3P RANSAC from pixels ([`crate::ransac::solve_pnp_ransac`] after undistortion), then the
/// solver on the inliers: the estimate (its `rms_px` over the inliers) and the inlier mask.
/// `options.threshold` is in normalized units; see [`ransac_options_px`].
///
/// ```
/// use pose_core::solve::{ransac_options_px, solve_pnp_ransac_pixels, DEFAULT_RANSAC_THRESHOLD_PX};
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::refine::Options;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts: Vec<Vector3<f64>> = (0..30).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let mut px: Vec<_> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
/// px[3] += Vector2::new(80.0, -50.0); // an outlier
/// let o = ransac_options_px(&cam, DEFAULT_RANSAC_THRESHOLD_PX).unwrap();
/// let (e, inliers) = solve_pnp_ransac_pixels(&pts, &px, &cam, &o, &Options::default()).unwrap();
/// assert!(!inliers[3] && inliers.iter().filter(|b| **b).count() == 29 && e.rms_px < 1e-9);
/// ```
pub fn solve_pnp_ransac_pixels<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    camera: &Camera<T>,
    options: &RansacOptions<T>,
    refine: &Options<T>,
) -> Result<(PoseEstimate<T>, Vec<bool>)> {
    if points.len() != pixels.len() {
        return Err(Error::LengthMismatch { expected: points.len(), got: pixels.len() });
    }
    let m = normalize_pixels(camera, pixels)?;
    let (sol, mask) = crate::ransac::solve_pnp_ransac(points, &m, options, refine)?;
    let (sol, mask) = match wide_rays(camera, &m) {
        Some(rays) => wide_consensus(points, pixels, &rays, camera, options, refine, sol, mask)?,
        None => (sol, mask),
    };
    // Sized first (unzipping a filter grew them by reallocation: 3 % of RANSAC at N = 10,000).
    let count = mask.iter().filter(|k| **k).count();
    let (mut inl3, mut inl2) = (Vec::with_capacity(count), Vec::with_capacity(count));
    for ((p, q), _) in points.iter().zip(pixels).zip(&mask).filter(|(_, k)| **k) {
        inl3.push(*p);
        inl2.push(*q);
    }
    // Checked like every other estimate (fuzzing: an infinite RMS over the inliers of a scene at
    // the edge of f32's range was returned as a success).
    let est = PoseEstimate {
        pose: sol.pose,
        rms_px: accept(camera, &sol.pose, &inl3, &inl2, refine)?,
        iterations: sol.iterations,
        covariance: sol.covariance,
        method: "p3p-ransac",
    };
    Ok((est, mask))
}

/// RANSAC's pose on a wide fisheye view ([`WIDE_TAN_SQ`]): the consensus found on the
/// normalized plane, where a threshold is a disc of one size, misses inliers far off axis (the
/// plane stretches their noise), so the consensus is taken again in pixels through the lens and
/// refit on its rays, until it no longer changes (three rounds at most).
#[allow(clippy::too_many_arguments)] // the pixel path's inputs, both option sets and RANSAC's result
fn wide_consensus<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    rays: &[Vector3<T>],
    camera: &Camera<T>,
    options: &RansacOptions<T>,
    refine_options: &Options<T>,
    mut sol: Solution<T>,
    mut mask: Vec<bool>,
) -> Result<(Solution<T>, Vec<bool>)> {
    let k = camera.intrinsics;
    let t_px = options.threshold * (k.fx * k.fy).fsqrt();
    let t2 = t_px * t_px;
    for _ in 0..3 {
        let next: Vec<bool> = points
            .iter()
            .zip(pixels)
            .enumerate()
            .map(|(i, (p, q))| {
                camera.project(&sol.pose.transform_point(p), i).is_ok_and(|px| (px - q).norm_squared() <= t2)
            })
            .collect();
        let w: Vec<T> = next.iter().map(|k| if *k { T::one() } else { T::zero() }).collect();
        if next.iter().filter(|k| **k).count() < 3 {
            break;
        }
        let problem = Problem::bearings(points, rays).with_weights(&w).with_intrinsics(k);
        let same = next == mask;
        sol = refine(&problem, &sol.pose, refine_options)?;
        mask = next;
        if same {
            break;
        }
    }
    Ok((sol, mask))
}

/// SoftPOSIT from pixels: pose and correspondences of model points and unordered pixels, with
/// the paper's pixel settings scaled to the camera ([`SoftPositOptions::for_focal`](crate::softposit::SoftPositOptions::for_focal)). With no
/// `initial` pose the model starts centred on the optical axis, ten model radii away. Returns
/// the estimate (`rms_px` over the matched pairs) and, per pixel, the matched model index.
///
/// ```
/// use pose_core::solve::softposit_pixels;
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.2, -0.1, 0.1)).unwrap(), Vector3::new(0.0, 0.0, 8.0));
/// let model: Vec<Vector3<f64>> = (0..12).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.3 * f).cos(), (0.7 * f).sin()) }).collect();
/// // The pixels in another order: SoftPOSIT finds which is which.
/// let px: Vec<_> = (0..12).rev().map(|i| cam.project(&(truth * model[i]), i).unwrap()).collect();
/// let start = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 8.5));
/// let (e, matched) = softposit_pixels(&model, &px, &cam, &[start]).unwrap();
/// assert_eq!(matched[0], Some(11));
/// assert!(e.pose.rotation.angle_to(&truth.rotation) < 1e-3);
/// ```
pub fn softposit_pixels<T: Real>(
    model: &[Vector3<T>],
    pixels: &[Vector2<T>],
    camera: &Camera<T>,
    initial: &[Se3<T>],
) -> Result<(PoseEstimate<T>, Vec<Option<usize>>)> {
    use crate::softposit::{correspondence, softposit, workspace_len, SoftPositOptions};
    if model.iter().any(|p| !all_finite(p.as_slice())) {
        return Err(Error::NonFinite { what: "model points" });
    }
    let m = normalize_pixels(camera, pixels)?;
    let k = camera.intrinsics;
    let o = SoftPositOptions::for_focal((k.fx * k.fy).fsqrt());
    let default_start;
    let starts = if initial.is_empty() {
        let n = T::from_count(model.len().max(1));
        let c = model.iter().fold(Vector3::zeros(), |a, p| a + p) / n;
        let r = model.iter().fold(T::zero(), |a, p| a.max((p - c).norm()));
        if !(r > T::zero()) {
            return Err(Error::Degenerate { reason: "the model points coincide" });
        }
        let start =
            Se3::new(crate::Rotation::identity(), Vector3::new(T::zero(), T::zero(), T::lit(10.0) * r) - c);
        if !all_finite(start.translation.as_slice()) {
            return Err(Error::NonFinite { what: "model points (too large for the default start)" });
        }
        default_start = [start];
        &default_start[..]
    } else {
        initial
    };
    let (mm, kk) = (model.len(), m.len());
    let mut ws = alloc::vec![T::zero(); workspace_len(mm, kk)];
    let r = softposit(model, &m, starts, &o, &mut ws)?;
    // Fuzzing: a model at the edge of f32's range annealed to an infinite translation.
    finite_pose(&r.pose)?;
    let assign: Vec<Option<usize>> =
        (0..kk).map(|j| correspondence(&ws, mm, kk, j, o.match_threshold)).collect();
    let (a3, a2): (Vec<Vector3<T>>, Vec<Vector2<T>>) =
        assign.iter().zip(pixels).filter_map(|(a, q)| a.map(|i| (model[i], *q))).unzip();
    let est = PoseEstimate {
        pose: r.pose,
        rms_px: accept(camera, &r.pose, &a3, &a2, &Options::default())?,
        iterations: 0,
        covariance: None,
        method: "softposit",
    };
    Ok((est, assign))
}

/// Refines a given pose (an extrinsic guess, the previous frame's pose) on pixels with the
/// solver of `options`, as OpenCV's `useExtrinsicGuess`.
///
/// ```
/// use pose_core::solve::refine_pnp_pixels;
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let px: Vec<Vector2<f64>> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
/// let guess = Se3::new(Rotation::identity(), Vector3::new(0.0, 0.0, 4.0));
/// let e = refine_pnp_pixels(&pts, &px, &cam, &guess, &Default::default()).unwrap();
/// assert!(e.pose.rotation.angle_to(&truth.rotation) < 1e-9);
/// ```
pub fn refine_pnp_pixels<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    camera: &Camera<T>,
    initial: &Se3<T>,
    options: &Options<T>,
) -> Result<PoseEstimate<T>> {
    if points.len() != pixels.len() {
        return Err(Error::LengthMismatch { expected: points.len(), got: pixels.len() });
    }
    let m = normalize_pixels(camera, pixels)?;
    // A wide fisheye view on the sphere (WIDE_TAN_SQ), as the solve from scratch.
    let rays = wide_rays(camera, &m);
    let problem = match &rays {
        Some(r) => Problem::bearings(points, r),
        None => Problem::pnp(points, &m),
    }
    .with_intrinsics(camera.intrinsics);
    let s = refine(&problem, initial, options)?;
    let rms = accept(camera, &s.pose, points, pixels, options)?;
    Ok(PoseEstimate {
        pose: s.pose,
        rms_px: rms,
        iterations: s.iterations,
        covariance: s.covariance,
        method: "refine",
    })
}

/// A robust loss whose scale is given in pixels, converted to the solver's normalized residuals
/// for `camera` (divided by the geometric mean focal length).
///
/// ```
/// use pose_core::solve::loss_px;
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::refine::Loss;
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// assert_eq!(loss_px(&cam, Loss::Huber(2.0)).unwrap(), Loss::Huber(2.0 / 800.0));
/// assert!(loss_px(&cam, Loss::Cauchy(-1.0)).is_err());
/// ```
pub fn loss_px<T: Real>(camera: &Camera<T>, loss: crate::refine::Loss<T>) -> Result<crate::refine::Loss<T>> {
    use crate::refine::Loss;
    let k = camera.intrinsics;
    let f = (k.fx * k.fy).fsqrt();
    let check = |s: T| {
        if s.finite() && s > T::zero() {
            Ok(s / f)
        } else {
            Err(Error::InvalidArgument { what: "loss scale", reason: "must be finite and positive (pixels)" })
        }
    };
    Ok(match loss {
        Loss::Huber(s) => Loss::Huber(check(s)?),
        Loss::Cauchy(s) => Loss::Cauchy(check(s)?),
        l => l,
    })
}

pub use crate::track::DEFAULT_LOST_RMS_PX;

/// How [`track_step`] got its pose.
///
/// ```
/// use pose_core::solve::TrackEvent;
/// // The first frame of a track has no previous pose.
/// let first = TrackEvent::Started;
/// assert_ne!(first, TrackEvent::Tracked);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrackEvent {
    /// Refined from the previous frame's pose (the patent's tracking setting).
    Tracked,
    /// No previous pose: solved from scratch.
    Started,
    /// Refining from the previous pose failed or ended above the lost threshold; solved from
    /// scratch instead.
    Reacquired,
}

/// One frame of tracking without memory beyond the previous pose: a [`Tracker`] resumed at
/// `previous` with the constant-pose model, refining with the method's solver options
/// ([`Method::options`] of `options`) and solving from scratch with `method` when there is no
/// previous pose or the frame is judged lost (RMS above `lost_rms_px`, or an implausible
/// motion). A frame that cannot be solved at all is the error of its solve from scratch.
///
/// ```
/// use pose_core::solve::{track_step, Method, TrackEvent, DEFAULT_LOST_RMS_PX};
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let pts: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let mut previous = None;
/// for k in 0..3 {
///     let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.0, 0.05 * k as f64, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 5.0));
///     let px: Vec<Vector2<f64>> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
///     let (e, event) = track_step(&pts, &px, &cam, previous.as_ref(), Method::Auto, &Default::default(), DEFAULT_LOST_RMS_PX).unwrap();
///     assert_eq!(event, if k == 0 { TrackEvent::Started } else { TrackEvent::Tracked });
///     assert!(e.pose.rotation.angle_to(&truth.rotation) < 1e-9);
///     previous = Some(e.pose);
/// }
/// ```
pub fn track_step<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    camera: &Camera<T>,
    previous: Option<&Se3<T>>,
    method: Method,
    options: &Options<T>,
    lost_rms_px: T,
) -> Result<(PoseEstimate<T>, TrackEvent)> {
    let o = TrackerOptions {
        motion: crate::track::Motion::ConstantPose,
        lost_rms_px,
        refine: method.options(options),
        ..TrackerOptions::default()
    };
    let mut tracker = Tracker::for_camera(camera, o)?;
    if let Some(p) = previous {
        tracker.resume(*p);
    }
    let mut frame = PixelFrame::new(points, pixels, camera, &o, method, options)?;
    // A stateless step reports an estimate over every point, as a solve does (a RANSAC
    // reacquisition's error over its inliers did not reproduce from the pixels: fuzz crash
    // 894646c0).
    frame.ransac = false;
    let out = tracker.update(&mut frame)?;
    let event = match out.status {
        TrackStatus::Tracked => TrackEvent::Tracked,
        TrackStatus::Started => TrackEvent::Started,
        TrackStatus::Reacquired => TrackEvent::Reacquired,
        TrackStatus::Lost => {
            // Fewer than four correspondences is the only lost frame without a solve's error.
            return Err(frame.error.unwrap_or(Error::TooFewPoints { needed: 4, got: points.len() }));
        }
    };
    let e = PoseEstimate {
        pose: out.raw,
        rms_px: out.rms_px,
        iterations: out.iterations,
        covariance: None,
        method: if event == TrackEvent::Tracked { "track" } else { frame.method },
    };
    Ok((e, event))
}

impl<T: Real> Tracker<T> {
    /// A tracker for `camera` (its focal length converts the normalized residuals). A marker
    /// turning slowly, seen at an angle (face-on, which of the two poses comes first is a coin
    /// toss that the following frames settle: the module docs of [`crate::track`]):
    ///
    /// ```
    /// use pose_core::track::{Tracker, TrackerOptions, TrackStatus};
    /// use pose_core::solve::PixelFrame;
    /// use pose_core::camera::{Camera, Intrinsics};
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
    /// let corners = square_points(0.05);
    /// let mut tracker = Tracker::for_camera(&cam, TrackerOptions::default()).unwrap();
    /// for k in 0..4 {
    ///     let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.0, 0.4 + 0.01 * k as f64, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    ///     let px: Vec<_> = corners.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
    ///     let out = tracker.update_pixels(&corners, &px, &cam).unwrap();
    ///     assert!(out.pose.rotation.angle_to(&truth.rotation) < 1e-9 && out.status != TrackStatus::Lost);
    /// }
    /// ```
    pub fn for_camera(camera: &Camera<T>, options: TrackerOptions<T>) -> Result<Self> {
        let k = camera.intrinsics;
        Tracker::new((k.fx * k.fy).fsqrt(), options)
    }

    /// One frame from pixels through `camera` ([`PixelFrame`], the default solver from scratch).
    ///
    /// ```
    /// use pose_core::track::{Tracker, TrackerOptions, TrackStatus};
    /// use pose_core::solve::{Method, PixelFrame};
    /// use pose_core::camera::{Camera, Intrinsics};
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
    /// let corners = square_points(0.05);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let px: Vec<_> = corners.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
    /// let mut t = Tracker::for_camera(&cam, TrackerOptions::default()).unwrap();
    /// assert_eq!(t.update_pixels(&corners, &px, &cam).unwrap().status, TrackStatus::Started);
    /// ```
    pub fn update_pixels(
        &mut self,
        points: &[Vector3<T>],
        pixels: &[Vector2<T>],
        camera: &Camera<T>,
    ) -> Result<crate::track::TrackOutput<T>> {
        let o = *self.options();
        let mut frame = PixelFrame::new(points, pixels, camera, &o, Method::Auto, &o.refine)?;
        self.update(&mut frame)
    }
}

/// A tracker's frame from pixels through a camera: undistorted once, the wide fisheye views on
/// the unit sphere as in [`solve_pnp_pixels`], every RMS error in pixels through the lens; from
/// scratch `method`, then RANSAC from [`crate::track::RANSAC_MIN_POINTS`] points when that does
/// not fit.
///
/// ```
/// use pose_core::track::{Tracker, TrackerOptions, TrackStatus};
/// use pose_core::solve::{Method, PixelFrame};
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::square::square_points;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let corners = square_points(0.05);
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
/// let px: Vec<_> = corners.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
/// let o = TrackerOptions::default();
/// let mut t = Tracker::for_camera(&cam, o).unwrap();
/// let solve = pose_core::refine::Options::default();
/// let mut f = PixelFrame::new(&corners, &px, &cam, &o, Method::Auto, &solve).unwrap();
/// let out = t.update(&mut f).unwrap();
/// assert!(out.pose.rotation.angle_to(&truth.rotation) < 1e-9 && f.method == "auto");
/// ```
pub struct PixelFrame<'a, T> {
    points: &'a [Vector3<T>],
    pixels: &'a [Vector2<T>],
    camera: &'a Camera<T>,
    m: Vec<Vector2<T>>,
    rays: Option<Vec<Vector3<T>>>,
    options: &'a TrackerOptions<T>,
    acquire: Method,
    solve: &'a Options<T>,
    /// The last error of a solve from scratch (what a lost frame reports).
    pub error: Option<Error>,
    /// The name of the method that solved the frame from scratch.
    pub method: &'static str,
    /// Whether a frame the method does not fit is tried again by RANSAC (from
    /// [`crate::track::RANSAC_MIN_POINTS`] points; its RMS error is then over the inliers).
    /// [`track_step`] turns it off: its estimate's error is over every point, as a solve's.
    pub ransac: bool,
}

impl<'a, T: Real> PixelFrame<'a, T> {
    /// A frame: `acquire` with `solve`'s options solves it from scratch.
    ///
    /// ```
    /// use pose_core::track::{Tracker, TrackerOptions, TrackStatus};
    /// use pose_core::solve::{Method, PixelFrame};
    /// use pose_core::camera::{Camera, Intrinsics};
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
    /// let corners = square_points(0.05);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let px: Vec<_> = corners.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
    /// let o = TrackerOptions::default();
    /// // Pixels and points of different lengths: the core's error.
    /// assert!(PixelFrame::new(&corners, &px[..3], &cam, &o, Method::Auto, &Default::default()).is_err());
    /// ```
    pub fn new(
        points: &'a [Vector3<T>],
        pixels: &'a [Vector2<T>],
        camera: &'a Camera<T>,
        options: &'a TrackerOptions<T>,
        acquire: Method,
        solve: &'a Options<T>,
    ) -> Result<Self> {
        if points.len() != pixels.len() {
            return Err(Error::LengthMismatch { expected: points.len(), got: pixels.len() });
        }
        if !crate::real::all_finite_vectors(points) {
            return Err(Error::NonFinite { what: "3D points" });
        }
        let m = normalize_pixels(camera, pixels)?;
        let rays = wide_rays(camera, &m);
        Ok(Self {
            points,
            pixels,
            camera,
            m,
            rays,
            options,
            acquire,
            solve,
            error: None,
            method: acquire.name(),
            ransac: true,
        })
    }
}

impl<T: Real> crate::track::FrameSolver<T> for PixelFrame<'_, T> {
    fn len(&self) -> usize {
        self.points.len()
    }
    fn points(&self) -> &[Vector3<T>] {
        self.points
    }
    fn planar(&mut self) -> Result<bool> {
        is_planar(self.points)
    }
    fn branches(&mut self) -> Result<[crate::planar::PlanarCandidate<T>; 2]> {
        let c = crate::track::planar_branches(self.points, &self.m)?;
        Ok(c.map(|c| crate::planar::PlanarCandidate {
            pose: c.pose,
            rms: rms_px(self.camera, &c.pose, self.points, self.pixels),
        }))
    }
    fn refine(&mut self, start: &Se3<T>) -> Result<(Se3<T>, T, usize)> {
        let problem = match &self.rays {
            Some(r) => Problem::bearings(self.points, r),
            None => Problem::pnp(self.points, &self.m),
        }
        .with_intrinsics(self.camera.intrinsics);
        let s = refine(&problem, start, &self.options.refine)?;
        finite_pose(&s.pose)?;
        // The error through the camera, not the solver's fused one: that one is in normalized
        // units mapped through K, and for coordinates near the scalar's range it read 0 px for
        // a pose the pixels put at 8e107 px (fuzz crash 05cd2041).
        Ok((s.pose, rms_px(self.camera, &s.pose, self.points, self.pixels), s.iterations))
    }
    fn acquire(&mut self, _planar: bool) -> Result<(Se3<T>, T, usize)> {
        let direct = solve_pnp_pixels(self.points, self.pixels, self.camera, self.acquire, self.solve);
        match direct {
            Ok(e) if e.rms_px <= self.options.lost_rms_px => {
                self.method = e.method;
                return Ok((e.pose, e.rms_px, self.points.len()));
            }
            Ok(e) => {
                self.error = Some(Error::PoorFit {
                    rms_px: e.rms_px.to_f64(),
                    limit_px: self.options.lost_rms_px.to_f64(),
                })
            }
            Err(e) => self.error = Some(e),
        }
        if !self.ransac || self.points.len() < crate::track::RANSAC_MIN_POINTS {
            return Err(self.error.unwrap_or(Error::Degenerate { reason: "no pose fits the frame" }));
        }
        let r = ransac_options_px(self.camera, self.options.ransac_threshold_px)?;
        let (e, mask) = solve_pnp_ransac_pixels(self.points, self.pixels, self.camera, &r, self.solve)
            .inspect_err(|e| {
                self.error.get_or_insert(*e);
            })?;
        self.method = "ransac";
        Ok((e.pose, e.rms_px, mask.iter().filter(|b| **b).count()))
    }
}

/// Both poses of a square marker from its four corners' pixels (OpenCV's `SOLVEPNP_IPPE_SQUARE`
/// corner order, [`crate::square::square_points`]), best first, through the camera; each
/// refined by `refine` when given (else the closed form's, as OpenCV's), with its RMS error in
/// pixels. The better one passes [`accept`].
///
/// ```
/// use pose_core::solve::solve_square_marker_pixels;
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::square::square_points;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.1)).unwrap(), Vector3::new(0.02, 0.0, 0.4));
/// let px: Vec<_> = square_points(0.05).iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
/// let [best, other] = solve_square_marker_pixels(&px, 0.05, &cam, None).unwrap();
/// assert!(best.pose.rotation.angle_to(&truth.rotation) < 1e-10 && best.rms_px <= other.rms_px);
/// ```
pub fn solve_square_marker_pixels<T: Real>(
    pixels: &[Vector2<T>],
    side: T,
    camera: &Camera<T>,
    refine_with: Option<&Options<T>>,
) -> Result<[PoseEstimate<T>; 2]> {
    if pixels.len() != 4 {
        return Err(Error::InvalidArgument {
            what: "corners",
            reason: "a square marker has exactly 4 corners",
        });
    }
    let m = normalize_pixels(camera, pixels)?;
    let m4 = [m[0], m[1], m[2], m[3]];
    let corners = crate::square::square_points(side);
    let cands = crate::square::square_marker(&m4, side)?;
    let mut out = cands.map(|c| PoseEstimate {
        pose: c.pose,
        rms_px: rms_px(camera, &c.pose, &corners, pixels),
        iterations: 0,
        covariance: None,
        method: "ippe-square",
    });
    if let Some(o) = refine_with {
        let problem = Problem::pnp(&corners, &m).with_intrinsics(camera.intrinsics);
        for e in out.iter_mut() {
            if let Ok(s) = refine(&problem, &e.pose, o) {
                *e = PoseEstimate {
                    pose: s.pose,
                    rms_px: rms_px(camera, &s.pose, &corners, pixels),
                    iterations: s.iterations,
                    covariance: s.covariance,
                    method: "ippe-square",
                };
            }
        }
        if out[1].rms_px < out[0].rms_px {
            out.swap(0, 1);
        }
    }
    out[0].rms_px =
        accept(camera, &out[0].pose, &corners, pixels, refine_with.unwrap_or(&Options::default()))?;
    finite_pose(&out[1].pose)?;
    Ok(out)
}

/// Every candidate pose a method produces, best first by RMS error in pixels (OpenCV's
/// `solvePnPGeneric`): P3P's up to four (3 or 4 points, [`p3p_pixels`]), both planar
/// branches for `auto` on planar points (each refined, [`solve_planar_pixels`]) and for
/// coplanar POSIT, one pose for the others ([`solve_pnp_pixels`]). The best passes the
/// acceptance test (but for P3P's, which are candidates by nature); the others are reported
/// with their own errors.
///
/// ```
/// use pose_core::solve::{solve_pnp_generic_pixels, Method};
/// use pose_core::camera::{Camera, Intrinsics};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.1)).unwrap(), Vector3::new(0.1, -0.1, 4.0));
/// let pts: Vec<Vector3<f64>> = (0..9).map(|i| Vector3::new((i % 3) as f64 * 0.5, (i / 3) as f64 * 0.5, 0.0)).collect();
/// let px: Vec<_> = pts.iter().map(|p| cam.project(&(truth * p), 0).unwrap()).collect();
/// let all = solve_pnp_generic_pixels(&pts, &px, &cam, Method::Auto, &Default::default()).unwrap();
/// assert_eq!(all.len(), 2);
/// assert!(all[0].rms_px < 1e-9 && all[1].rms_px > all[0].rms_px);
/// ```
pub fn solve_pnp_generic_pixels<T: Real>(
    points: &[Vector3<T>],
    pixels: &[Vector2<T>],
    camera: &Camera<T>,
    method: Method,
    options: &Options<T>,
) -> Result<Vec<PoseEstimate<T>>> {
    if points.len() != pixels.len() {
        return Err(Error::LengthMismatch { expected: points.len(), got: pixels.len() });
    }
    match method {
        Method::P3p => p3p_pixels(points, pixels, camera),
        Method::Auto
            if points.len() >= 4 && crate::real::all_finite_vectors(points) && is_planar(points)? =>
        {
            Ok(solve_planar_pixels(points, pixels, camera, options)?.to_vec())
        }
        Method::PositCoplanar => {
            let best = solve_pnp_pixels(points, pixels, camera, method, options)?;
            let m = normalize_pixels(camera, pixels)?;
            let r = posit_coplanar(points, &m, &PositOptions::default())?;
            let other = r.solutions[1];
            let mut out = alloc::vec![best];
            if finite_pose(&other.pose).is_ok() {
                let rms = rms_px(camera, &other.pose, points, pixels);
                if rms.finite() && rms < T::max_value().unwrap_or(T::one() / T::EPS) {
                    out.push(PoseEstimate {
                        pose: other.pose,
                        rms_px: rms,
                        iterations: other.iterations,
                        covariance: None,
                        method: best.method,
                    });
                }
            }
            out.sort_by(|a, b| a.rms_px.partial_cmp(&b.rms_px).unwrap_or(core::cmp::Ordering::Equal));
            Ok(out)
        }
        _ => Ok(alloc::vec![solve_pnp_pixels(points, pixels, camera, method, options)?]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Intrinsics;
    use crate::rng::Rng;

    /// The spread from the normalized points' moments (the fused pass of `normalize_pinhole`)
    /// is the pixels' own (`pixel_spread`), skew included, to the rounding of either type; a
    /// non-finite pixel is an error, and finite pixels whose moments overflow take the pixels'
    /// spread.
    fn fused_spread_is_the_pixels_for<T: Real>() {
        let mut rng = Rng::new(3);
        let l = |x: f64| T::lit(x);
        let k = Intrinsics::with_skew(l(810.0), l(790.0), l(320.0), l(240.0), l(2.5)).unwrap();
        for n in [1usize, 2, 5, 8, 37, 1000] {
            let px: Vec<Vector2<T>> = (0..n)
                .map(|_| Vector2::new(rng.range(l(0.0), l(640.0)), rng.range(l(0.0), l(480.0))))
                .collect();
            let (m, spread) = normalize_pinhole(&k, &px).unwrap();
            assert_eq!(m, normalize_pixels(&Camera::pinhole(k), &px).unwrap());
            let want = pixel_spread(&px);
            // Each sum's rounding, about eps per point and per operation, over spreads of ~200 px.
            let tol = l(64.0) * T::EPS * T::from_count(n) * (T::one() + want);
            assert!((spread - want).abs() <= tol, "{} n {n}: {spread} vs {want}", T::NAME);
        }
        let mut px = alloc::vec![Vector2::new(l(10.0), l(20.0)); 9];
        px[4].x = T::zero() / T::zero();
        assert!(matches!(normalize_pinhole(&k, &px), Err(Error::NonFinite { .. })));
        // Squares beyond the type's range, every coordinate finite.
        let huge = T::max_value().unwrap() / l(4.0);
        let px = [Vector2::new(huge, l(0.0)), Vector2::new(-huge, l(0.0)), Vector2::new(l(0.0), l(1.0))];
        let (_, spread) =
            normalize_pinhole(&Intrinsics::new(l(1.0), l(1.0), l(0.0), l(0.0)).unwrap(), &px).unwrap();
        assert_eq!(spread, pixel_spread(&px));
    }

    /// Both poses of a planar target large enough for the finish's columns: each reported RMS
    /// is the pixels' own at that pose (the one not finished is summed from the columns), and
    /// a non-finite point is found by the pass that fills them.
    #[test]
    fn planar_poses_from_columns_report_their_pixel_rms() {
        let mut rng = Rng::new(8);
        let cam = Camera::pinhole(Intrinsics::new(800.0, 790.0, 320.0, 240.0).unwrap());
        let truth = Se3::new(
            crate::Rotation::from_rotation_vector(&Vector3::new(0.05, 0.6, 0.0)).unwrap(),
            Vector3::new(0.1, -0.1, 6.0),
        );
        let mut pts: Vec<Vector3<f64>> =
            (0..2001).map(|_| Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0)).collect();
        let px: Vec<Vector2<f64>> = pts
            .iter()
            .map(|p| {
                cam.project(&truth.transform_point(p), 0).unwrap() + Vector2::new(rng.normal(), rng.normal())
            })
            .collect();
        let out = solve_planar_pixels(&pts, &px, &cam, &Options::default()).unwrap();
        assert!(out[0].pose.rotation.angle_to(&truth.rotation) < 0.5f64.to_radians());
        for e in &out {
            let want = rms_px(&cam, &e.pose, &pts, &px);
            assert!((e.rms_px - want).abs() <= 1e-12 * want, "{} vs {want}", e.rms_px);
        }
        assert!(out[1].rms_px > out[0].rms_px);
        // The second was left at its subset's optimum (no covariance): its RMS came from the
        // columns.
        assert!(
            out[0].covariance.is_some() && out[1].covariance.is_none(),
            "{:?}",
            out.iter().map(|e| (e.covariance.is_some(), e.iterations, e.rms_px)).collect::<Vec<_>>()
        );
        pts[1500].z = f64::INFINITY;
        assert!(matches!(
            solve_planar_pixels(&pts, &px, &cam, &Options::default()),
            Err(Error::NonFinite { what: "3D points" })
        ));
    }

    /// The planarity test that fills the finish's columns decides as the plain test does, and
    /// leaves the points' coordinates as columns, in both types; a non-finite point is the same
    /// error.
    fn planarity_pass_fills_the_columns_for<T: Real>() {
        let mut rng = Rng::new(12);
        let l = |x: f64| T::lit(x);
        for (n, flat) in [(5usize, false), (600, false), (600, true), (1001, true)] {
            let mut pts: Vec<Vector3<T>> = (0..n)
                .map(|_| {
                    let z = if flat { l(2.0) } else { rng.range(l(-1.0), l(1.0)) };
                    Vector3::new(rng.range(l(-1.0), l(1.0)) + l(100.0), rng.range(l(-1.0), l(1.0)), z)
                })
                .collect();
            let mut cols = alloc::vec![T::zero(); 3 * n];
            let a = crate::planar::is_planar_columns(&pts, &mut cols).unwrap();
            assert_eq!(a, is_planar(&pts).unwrap());
            assert_eq!(a, flat, "{} n {n}", T::NAME);
            for (i, p) in pts.iter().enumerate() {
                assert_eq!([cols[i], cols[n + i], cols[2 * n + i]], [p.x, p.y, p.z]);
            }
            pts[n / 2].y = T::zero() / T::zero();
            assert!(matches!(
                crate::planar::is_planar_columns(&pts, &mut cols),
                Err(Error::NonFinite { .. })
            ));
        }
    }

    #[test]
    fn planarity_pass_fills_the_columns() {
        planarity_pass_fills_the_columns_for::<f64>();
        planarity_pass_fills_the_columns_for::<f32>();
    }

    #[test]
    fn fused_spread_is_the_pixels() {
        fused_spread_is_the_pixels_for::<f64>();
        fused_spread_is_the_pixels_for::<f32>();
    }
}
