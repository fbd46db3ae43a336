//! The kernels whose executed instructions BENCHMARKS.md reports, one source for
//! every instruction set: the M4 runs them in this crate's `insn-count` binary, aarch64 and
//! x86-64 in the workspace example `insn_count`, which includes this file by `#[path]`.
//!
//! Each kernel runs once between two calls, [`posekit_marker_begin`] and
//! [`posekit_marker_end`]; `scripts/arm_report.py` counts the instructions QEMU executes
//! between entering the first and entering the second (`-singlestep -d exec,nochain`), and
//! subtracts the `empty` kernel, which measures the markers and the dispatch. Under callgrind
//! the same dispatch is collected per kernel (`--toggle-collect` on [`timed`]). The scenes are
//! generated in f64 and rounded, so f32 and f64 solve the same numbers on every machine.

use core::hint::black_box;
use posekit::camera::{BrownConrady, Camera, Distortion, Intrinsics};
use posekit::dlt::{dlt_projection, linear_pose};
use posekit::nalgebra::{Vector2, Vector3};
use posekit::p3p::p3p;
use posekit::ransac::{ransac_options_px, solve_pnp_ransac_in, DEFAULT_RANSAC_THRESHOLD_PX};
use posekit::refine::{refine_in, solve_pnp_in, workspace_len, Options, Problem};
use posekit::rng::Rng;
use posekit::square::{square_marker, square_points};
use posekit::track::{NormalizedFrame, Tracker, TrackerOptions};
use posekit::{Real, Result, Rotation, Se3, UnitQuaternion};

/// The larger scene's size (projection, the N = 100 solve, RANSAC).
pub const N_BIG: usize = 100;
/// The smaller scene's size (DLT, the N = 20 solve).
pub const N_SMALL: usize = 20;
/// Fixed-Jacobian workspace: `N * 2 rows * 6` numbers at N = 100 ([`workspace_len`]).
pub const WORKSPACE: usize = N_BIG * 12;
/// RANSAC's scratch: one weight per point and the refit's workspace.
pub const SCRATCH: usize = N_BIG + WORKSPACE;
/// Share of outliers in the RANSAC scene.
pub const OUTLIER_PERCENT: usize = 30;
/// Pixel noise (standard deviation) of every scene.
pub const NOISE_PX: f64 = 0.5;

/// The kernels, in the order [`measure_all`] runs them.
pub const NAMES: [&str; 16] = [
    "empty",
    "rotation_compose",
    "quaternion_compose",
    "project_100",
    "dlt_20",
    "linear_t1_20",
    "solve_20",
    "solve_100",
    "gn_fixed_1_iteration_100",
    "gn_fixed_2_iterations_100",
    "lm_1_iteration_100",
    "lm_2_iterations_100",
    "p3p",
    "ransac_100_30pct",
    "square_marker",
    "track_marker_frame",
];

/// A camera looking at `N` points: pixels with noise, their normalized (undistorted) points.
#[derive(Clone, Copy, Debug)]
pub struct Scene<T: Real, const N: usize> {
    /// World points.
    pub world: [Vector3<T>; N],
    /// Observed pixels.
    pub pixels: [Vector2<T>; N],
    /// `K^-1` and undistortion of `pixels` (what the solvers take).
    pub normalized: [Vector2<T>; N],
    /// The true `camera_from_world`.
    pub truth: Se3<T>,
    /// The camera (640x480, fx = fy = 520, mild Brown-Conrady distortion).
    pub camera: Camera<T>,
}

/// A phone-like camera: 640x480, fx = fy = 520 px, k1 = -0.08, k2 = 0.02.
pub fn camera<T: Real>() -> Result<Camera<T>> {
    let k = Intrinsics::new(T::lit(520.0), T::lit(520.0), T::lit(320.0), T::lit(240.0))?;
    let d = BrownConrady::new(T::lit(-0.08), T::lit(0.02), T::lit(5e-4), T::lit(-3e-4), T::zero())?;
    Ok(Camera::new(k, Distortion::BrownConrady(d)))
}

/// A random scene: points in a 1 m box about 4 m in front of the camera, a random rotation of
/// up to 0.6 rad, `noise_px` of Gaussian noise, `outlier_percent` % of the pixels replaced by uniform
/// ones (the first ones: RANSAC's sampling does not care). Generated in f64, then rounded.
pub fn scene<T: Real, const N: usize>(
    seed: u64,
    outlier_percent: usize,
    noise_px: f64,
) -> Result<Scene<T, N>> {
    let mut rng = Rng::new(seed);
    let cam64 = camera::<f64>()?;
    let rv = Vector3::new(rng.range(-0.35, 0.35), rng.range(-0.35, 0.35), rng.range(-0.35, 0.35));
    let t = Vector3::new(rng.range(-0.2, 0.2), rng.range(-0.2, 0.2), rng.range(3.5, 4.5));
    let truth64 = Se3::new(Rotation::from_rotation_vector(&rv)?, t);
    let cam = camera::<T>()?;
    let mut s = Scene {
        world: [Vector3::zeros(); N],
        pixels: [Vector2::zeros(); N],
        normalized: [Vector2::zeros(); N],
        truth: cast_pose(&truth64)?,
        camera: cam,
    };
    let outliers = N * outlier_percent / 100;
    for i in 0..N {
        let p = Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
        let px = cam64.project(&(truth64 * p), i)?;
        let px = if i < outliers {
            Vector2::new(rng.range(0.0, 640.0), rng.range(0.0, 480.0))
        } else {
            px + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * noise_px
        };
        s.world[i] = p.map(T::lit);
        s.pixels[i] = px.map(T::lit);
        s.normalized[i] = cam.unproject(&s.pixels[i])?;
    }
    Ok(s)
}

/// A square marker's corners in its frame and their normalized image points.
pub type Marker<T> = ([Vector3<T>; 4], [Vector2<T>; 4]);

/// The marker of [`Bench::marker`]: fixed offsets of about [`NOISE_PX`] on its corners.
fn marker_scene<T: Real>() -> Result<Marker<T>> {
    let truth = Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(0.35, 0.0, 0.0))?,
        Vector3::new(0.01, -0.01, 0.5),
    );
    let offsets = [[0.3, -0.4], [-0.5, 0.2], [0.1, 0.5], [-0.2, -0.3]];
    let corners = square_points(0.05_f64);
    let mut m = [Vector2::zeros(); 4];
    for (k, p) in corners.iter().enumerate() {
        let c = truth * p;
        let px = Vector2::new(c.x / c.z, c.y / c.z)
            + Vector2::new(offsets[k][0], offsets[k][1]) * (NOISE_PX / 520.0);
        m[k] = px.map(T::lit);
    }
    Ok((corners.map(|p| p.map(T::lit)), m))
}

/// A pose in another scalar type (through f64).
pub fn cast_pose<A: Real, B: Real>(p: &Se3<A>) -> Result<Se3<B>> {
    let [w, x, y, z] = p.rotation.to_quaternion().wxyz().map(|c| B::lit(c.to_f64()));
    let q = UnitQuaternion::normalize(w, x, y, z)?;
    Ok(Se3::new(Rotation::from(q), p.translation.map(|x| B::lit(x.to_f64()))))
}

/// Everything the kernels read and write, prepared before any is measured.
pub struct Bench<T: Real> {
    /// N = 20, no outliers.
    pub small: Scene<T, N_SMALL>,
    /// N = 100, no outliers.
    pub big: Scene<T, N_BIG>,
    /// N = 100, [`OUTLIER_PERCENT`] % outliers.
    pub outliers: Scene<T, N_BIG>,
    /// Two rotations to compose.
    pub rotations: [Rotation<T>; 2],
    /// The same as quaternions.
    pub quaternions: [UnitQuaternion<T>; 2],
    /// The refinement kernels' start: the truth turned by 2 degrees and moved by 3 cm.
    pub start: Se3<T>,
    /// The fixed Jacobian.
    pub workspace: [T; WORKSPACE],
    /// RANSAC's scratch.
    pub scratch: [T; SCRATCH],
    /// RANSAC's inlier mask.
    pub mask: [bool; N_BIG],
    /// The last RANSAC's trial count (reported next to the counts).
    pub ransac_trials: usize,
    /// The last RANSAC's inlier count.
    pub ransac_inliers: usize,
    /// Projection output.
    pub projected: [Vector2<T>; N_BIG],
    /// A 5 cm square marker's corners (OpenCV's IPPE_SQUARE order) and their normalized image
    /// points, 0.5 m away, tilted by 0.35 rad, the scenes' noise.
    pub marker: Marker<T>,
    /// A tracker on the marker, resumed at a pose 1 degree off the truth.
    pub tracker: Tracker<T>,
}

impl<T: Real> Bench<T> {
    /// The scenes of seeds 1, 2 and 3 (the same on every machine and in both types).
    pub fn new() -> Result<Self> {
        let small = scene(1, 0, NOISE_PX)?;
        let big: Scene<T, N_BIG> = scene(2, 0, NOISE_PX)?;
        let r = |x: f64, y: f64, z: f64| {
            Rotation::from_rotation_vector(&Vector3::new(T::lit(x), T::lit(y), T::lit(z)))
        };
        let rotations = [r(0.3, -0.2, 0.1)?, r(-0.1, 0.5, 0.25)?];
        let quaternions = [rotations[0].to_quaternion(), rotations[1].to_quaternion()];
        let nudge = Se3::new(r(0.02, -0.02, 0.02)?, Vector3::new(T::lit(0.03), T::zero(), T::zero()));
        Ok(Self {
            small,
            big,
            outliers: scene(3, OUTLIER_PERCENT, NOISE_PX)?,
            rotations,
            quaternions,
            start: nudge * big.truth,
            workspace: [T::zero(); WORKSPACE],
            scratch: [T::zero(); SCRATCH],
            mask: [false; N_BIG],
            ransac_trials: 0,
            ransac_inliers: 0,
            projected: [Vector2::zeros(); N_BIG],
            marker: marker_scene()?,
            tracker: {
                let mut t = Tracker::new(T::lit(520.0), TrackerOptions::default())?;
                let near =
                    Se3::new(r(0.35, 0.0175, 0.0)?, Vector3::new(T::lit(0.01), T::lit(-0.01), T::lit(0.5)));
                t.resume(near);
                t
            },
        })
    }
}

/// Options for exactly `iterations` refinement iterations (no tolerance stops, no polish).
fn iterations<T: Real>(method: &str, iterations: usize) -> Options<T> {
    let mut o = Options::method(method).unwrap_or_default();
    o.max_iterations = iterations;
    o.step_tolerance = T::zero();
    o.cost_tolerance = T::zero();
    o
}

/// A value that depends on the whole pose, so that nothing is optimised away.
fn digest<T: Real>(p: &Se3<T>) -> T {
    let q = p.rotation.to_quaternion();
    q.wxyz().iter().fold(T::zero(), |a, x| a + *x) + p.translation.sum()
}

fn refine_kernel<T: Real>(b: &mut Bench<T>, method: &str, n: usize) -> T {
    let o = iterations(method, n);
    let p = Problem::pnp(&b.big.world, &b.big.normalized);
    refine_in(&p, &b.start, &o, &mut b.workspace).map_or(T::zero(), |s| digest(&s.pose))
}

/// Kernel `k` of [`NAMES`]; its result is a digest of what it computed (zero on an error).
#[inline(never)]
pub fn timed<T: Real>(k: usize, b: &mut Bench<T>) -> T {
    match k {
        0 => T::zero(),
        1 => digest(&Se3::new(b.rotations[0] * b.rotations[1], Vector3::zeros())),
        2 => (b.quaternions[0] * b.quaternions[1]).w(),
        3 => {
            let pose = b.big.truth;
            for (i, (w, out)) in b.big.world.iter().zip(b.projected.iter_mut()).enumerate() {
                *out = b.big.camera.project(&(pose * w), i).unwrap_or(Vector2::zeros());
            }
            b.projected[N_BIG - 1].x
        }
        4 => dlt_projection(&b.small.world, &b.small.pixels).map_or(T::zero(), |p| p[(2, 3)]),
        5 => linear_pose(&b.small.world, &b.small.normalized).map_or(T::zero(), |p| digest(&p)),
        6 => solve_frame(&b.small, &mut b.workspace).map_or(T::zero(), |p| digest(&p)),
        7 => solve_frame(&b.big, &mut b.workspace).map_or(T::zero(), |p| digest(&p)),
        8 => refine_kernel(b, "gn-fixed", 1),
        9 => refine_kernel(b, "gn-fixed", 2),
        10 => refine_kernel(b, "lm", 1),
        11 => refine_kernel(b, "lm", 2),
        12 => {
            let s = &b.big;
            let world = [s.world[0], s.world[40], s.world[80]];
            let rays = [
                s.normalized[0].push(T::one()),
                s.normalized[40].push(T::one()),
                s.normalized[80].push(T::one()),
            ];
            let sols = p3p(&world, &rays);
            sols.as_slice().iter().fold(T::zero(), |a, p| a + digest(p))
        }
        13 => ransac_kernel(b),
        14 => square_marker(&b.marker.1, T::lit(0.05))
            .map_or(T::zero(), |c| digest(&c[0].pose) + digest(&c[1].pose)),
        15 => {
            // One frame of tracking from the resumed state (the state restored first, so that
            // each run measures the same frame).
            let saved = b.tracker.state();
            let o = *b.tracker.options();
            let (pts, m) = (b.marker.0, b.marker.1);
            let mut frame = NormalizedFrame::new(&pts, &m, T::lit(520.0), &o, &mut b.workspace, &mut b.mask);
            let out = b.tracker.update(&mut frame).map_or(T::zero(), |o| digest(&o.pose));
            let _ = b.tracker.set_state(saved);
            out
        }
        _ => T::zero(),
    }
}

/// RANSAC (P3P, fixed-Jacobian refits, the thesis' final refit), then the solver on the
/// inliers: what a frame with outliers costs. `mask` holds `N` flags, `scratch` `N + 12 N`
/// numbers. Returns the pose, RANSAC's trials and its inlier count.
pub fn ransac_frame<T: Real, const N: usize>(
    s: &Scene<T, N>,
    mask: &mut [bool],
    scratch: &mut [T],
) -> Option<(Se3<T>, usize, usize)> {
    // The faces' default threshold in pixels, read from the core (docs/conventions.md, "Defaults").
    let opt = ransac_options_px(&s.camera, T::lit(DEFAULT_RANSAC_THRESHOLD_PX)).ok()?;
    let (sol, r) =
        solve_pnp_ransac_in(&s.world, &s.normalized, &opt, &Options::default(), mask, scratch).ok()?;
    Some((sol.pose, r.trials, r.inliers))
}

fn ransac_kernel<T: Real>(b: &mut Bench<T>) -> T {
    match ransac_frame(&b.outliers, &mut b.mask, &mut b.scratch) {
        Some((pose, trials, inliers)) => {
            b.ransac_trials = trials;
            b.ransac_inliers = inliers;
            digest(&pose)
        }
        None => T::zero(),
    }
}

/// The whole solve (`T1` and the `auto` refinement) of a scene; `workspace` holds `12 N`.
pub fn solve_frame<T: Real, const N: usize>(s: &Scene<T, N>, workspace: &mut [T]) -> Option<Se3<T>> {
    let p = Problem::pnp(&s.world, &s.normalized);
    solve_pnp_in(&p, &Options::default(), workspace).ok().map(|s| s.pose)
}

/// Marks the start of a measured kernel (the counting script looks for its address).
#[inline(never)]
#[no_mangle]
pub extern "C" fn posekit_marker_begin(k: usize) {
    // black_box keeps the call (an opaque side effect); `!k` in the other marker keeps the
    // two from being merged into one function.
    black_box(k);
}

/// Marks the end of a measured kernel.
#[inline(never)]
#[no_mangle]
pub extern "C" fn posekit_marker_end(k: usize) {
    black_box(!k);
}

/// Runs every kernel once between the markers, in [`NAMES`]' order; `out[k]` gets kernel
/// `k`'s digest. Returns false when the workspace is too small for the scenes (a bug here).
pub fn measure_all<T: Real>(b: &mut Bench<T>, out: &mut [T; NAMES.len()]) -> bool {
    let p = Problem::pnp(&b.big.world, &b.big.normalized);
    if workspace_len(&p, &Options::<T>::default()) > WORKSPACE {
        return false;
    }
    for (k, o) in out.iter_mut().enumerate() {
        posekit_marker_begin(k);
        *o = black_box(timed(black_box(k), b));
        posekit_marker_end(k);
    }
    true
}

/// Rotation error (degrees) and relative translation error of `estimate` against `truth`.
pub fn pose_error<T: Real>(estimate: &Se3<T>, truth: &Se3<T>) -> (T, T) {
    let deg = estimate.rotation.angle_to(&truth.rotation) * T::lit(180.0) / T::pi();
    let rel = (estimate.translation - truth.translation).norm() / truth.translation.norm();
    (deg, rel)
}
