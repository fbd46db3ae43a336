//! A tracker with memory for AR: the pose of a target frame after frame, without the flips of
//! the planar ambiguity and, optionally, without the shake of noisy corners.
//!
//! Each frame (patent: "tracking", start from the previous pose):
//! 1. **Predict** from the last pose by the motion model: the pose itself
//!    ([`Motion::ConstantPose`]) or the last frame-to-frame motion applied once more
//!    ([`Motion::ConstantVelocity`], `T_pred = exp(xi) T_k`, `xi = log(T_k T_{k-1}^-1)`).
//! 2. **Choose the branch** (planar targets): both IPPE poses of the frame are computed (closed
//!    form). The branch continuous with the prediction (the nearer rotation) is kept unless the
//!    evidence for the other — the log-likelihood ratio of their fits under Gaussian corner
//!    noise, accumulated over the frames as Page's CUSUM with a drift ([`SWITCH_DRIFT`]) —
//!    passes [`SWITCH_EVIDENCE`]: a clearly better fit in one frame, or a smaller one that
//!    persists, which is how a real flip of the target (or a wrong start) is followed. The noise
//!    is estimated from the fits, starting at [`TrackerOptions::noise_px`]. A view is reported
//!    *ambiguous* where the two fits differ by less than three standard deviations. Non-planar
//!    targets have one branch.
//! 3. **Refine** from that start with the solver ([`TrackerOptions::refine`]; the patent's
//!    fixed-Jacobian iteration by default).
//! 4. **Judge**: an RMS error above [`TrackerOptions::lost_rms_px`], or a motion from the
//!    prediction beyond [`TrackerOptions::max_rotation_step`] /
//!    [`TrackerOptions::max_translation_step`] (a branch switch forced by the fit is exempt
//!    from the rotation limit), and the frame is solved from scratch — RANSAC from
//!    [`RANSAC_MIN_POINTS`] correspondences — and reported [`TrackStatus::Reacquired`], or
//!    [`TrackStatus::Lost`] when that fails too. A frame with fewer than four
//!    correspondences (no target) is lost; after [`TrackerOptions::max_lost_frames`] lost
//!    frames in a row the track ends and the next frame starts a new one.
//! 5. **Smooth** (optional, [`Smoothing::OneEuro`]): the One-Euro filter (Casiez, Roussel and
//!    Vogel, CHI 2012) on SO(3) x R^3, the rotation by its log and the target's position in the
//!    camera frame linearly, with a cutoff that rises with the speed — strong smoothing at rest
//!    (jitter) and little at speed (lag). A new track, a reacquisition or a branch switch
//!    restarts the filter at the raw pose.
//!
//! The state is a fixed-size struct (no allocation); the per-frame solves come through
//! [`FrameSolver`]: [`NormalizedFrame`] here (normalized points and a caller's scratch, for
//! firmware) and the pixel path of [`crate::solve`] (feature `alloc`), through the camera.

use crate::planar::{is_planar, planar_pose, PlanarCandidate};
use crate::ransac::{solve_pnp_ransac_in, PnpEstimator, RansacOptions};
use crate::refine::{refine_in, solve_pnp_in, workspace_len, Options, Problem};
use crate::rotation::so3::Rotation;
use crate::se3::rms_or_last;
use crate::{Error, Real, Result, Se3};
use nalgebra::{Vector2, Vector3, Vector6};

/// The CUSUM of branch evidence (log-likelihood ratio) beyond which a tracker takes the other
/// planar branch: 4.5, the ratio of a three-sigma difference (`chi^2 = 9`) in one frame.
pub const SWITCH_EVIDENCE: f64 = 4.5;

/// The CUSUM's drift: the evidence (log-likelihood ratio) a frame must bring for the other
/// branch before it counts; two branches that fit alike then drift the sum to zero instead of
/// letting chance carry it over [`SWITCH_EVIDENCE`] (0.5: the reference value of a CUSUM tuned
/// to a shift of one unit per frame).
pub const SWITCH_DRIFT: f64 = 0.5;

/// Frames over which the tracker averages its estimate of the corners' noise.
pub const NOISE_FRAMES: f64 = 30.0;

/// From this many correspondences a lost frame is reacquired by RANSAC (P3P samples); below it
/// a marker's four corners leave nothing to vote, and the frame is solved from scratch.
pub const RANSAC_MIN_POINTS: usize = 6;

/// A tracked frame whose refined RMS error exceeds this (pixels) is taken as lost, and the frame
/// is solved again from scratch.
pub const DEFAULT_LOST_RMS_PX: f64 = 5.0;

/// How the next frame's pose is predicted.
///
/// ```
/// use pose_core::track::{Motion, TrackerOptions};
/// assert_eq!(TrackerOptions::<f64>::default().motion, Motion::ConstantVelocity);
/// assert_eq!("constant".parse::<Motion>().unwrap(), Motion::ConstantPose);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// The last pose (the patent's tracking).
    ConstantPose,
    /// The last frame-to-frame motion, applied once more.
    ConstantVelocity,
}

impl core::str::FromStr for Motion {
    type Err = Error;
    /// `"constant"` or `"velocity"` (the CLI's and Python's names).
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "constant" => Ok(Motion::ConstantPose),
            "velocity" => Ok(Motion::ConstantVelocity),
            _ => Err(Error::InvalidArgument {
                what: "motion",
                reason: "expected \"constant\" or \"velocity\"",
            }),
        }
    }
}

impl Motion {
    /// The name [`Motion::from_str`](core::str::FromStr) reads.
    ///
    /// ```
    /// assert_eq!(pose_core::track::Motion::ConstantVelocity.name(), "velocity");
    /// ```
    pub const fn name(self) -> &'static str {
        match self {
            Motion::ConstantPose => "constant",
            Motion::ConstantVelocity => "velocity",
        }
    }
}

/// Smoothing of the reported pose.
///
/// The One-Euro filter's cutoff is `min_cutoff + beta z` in cycles per frame (frame-rate free:
/// multiply by the frame rate for Hz). `z` is the target's speed in the image measured in units
/// of the corners' noise: `sqrt(sum_i |d_i|^2) / sigma`, `d_i` the pixels that point `i` moves
/// in one frame at the filter's rate (low-passed at `derivative_cutoff`, signed, so that noise
/// averages out), `sigma` the tracker's estimate of the noise. A pose that noise alone moves
/// shifts the image by about `sqrt(6) sigma` in all (six parameters), whatever the target, its
/// distance and the noise, so one `beta` serves a marker at 0.8 m and a board at 0.4 m, and a
/// motion opens the filter as soon as it stands out of the noise. Lower `min_cutoff`: less
/// jitter at rest, more lag when motion starts; higher `beta`: less lag, more jitter.
///
/// ```
/// use pose_core::track::Smoothing;
/// let s = Smoothing::<f64>::one_euro();
/// assert!(matches!(s, Smoothing::OneEuro { .. }));
/// assert!(Smoothing::<f64>::OneEuro { min_cutoff: 0.0, beta: 1.0, derivative_cutoff: 0.1 }.validate().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Smoothing<T> {
    /// The refined pose as it is.
    None,
    /// The One-Euro filter on SO(3) x R^3.
    OneEuro {
        /// Cutoff at rest, cycles per frame, in `(0, 0.5]`.
        min_cutoff: T,
        /// Cutoff gained per unit of image speed (in noise units per frame), `>= 0`.
        beta: T,
        /// Cutoff of the speed's own low-pass, cycles per frame, in `(0, 0.5]`.
        derivative_cutoff: T,
    },
}

impl<T: Real> Smoothing<T> {
    /// The One-Euro filter with the defaults measured on the AR sequences (BENCHMARKS.md,
    /// "Tracking"): `min_cutoff` 0.01, `beta` 0.1, `derivative_cutoff` 0.05.
    ///
    /// ```
    /// use pose_core::track::Smoothing;
    /// assert!(matches!(Smoothing::<f32>::one_euro(), Smoothing::OneEuro { .. }));
    /// ```
    pub fn one_euro() -> Self {
        Smoothing::OneEuro { min_cutoff: T::lit(0.01), beta: T::lit(0.1), derivative_cutoff: T::lit(0.05) }
    }

    /// Checks the cutoffs' ranges.
    ///
    /// ```
    /// use pose_core::track::Smoothing;
    /// assert!(Smoothing::<f64>::one_euro().validate().is_ok());
    /// assert!(Smoothing::<f64>::OneEuro { min_cutoff: 0.1, beta: -1.0, derivative_cutoff: 0.1 }.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<()> {
        if let Smoothing::OneEuro { min_cutoff, beta, derivative_cutoff } = *self {
            let half = T::lit(0.5);
            if !(min_cutoff > T::zero() && min_cutoff <= half) {
                return Err(Error::InvalidArgument {
                    what: "min_cutoff",
                    reason: "must be in (0, 0.5] cycles per frame",
                });
            }
            if !(derivative_cutoff > T::zero() && derivative_cutoff <= half) {
                return Err(Error::InvalidArgument {
                    what: "derivative_cutoff",
                    reason: "must be in (0, 0.5] cycles per frame",
                });
            }
            if !(beta >= T::zero() && beta.finite()) {
                return Err(Error::InvalidArgument { what: "beta", reason: "must be finite and >= 0" });
            }
        }
        Ok(())
    }
}

/// The tracker's settings; the defaults live here alone (Python and the CLI read them).
///
/// ```
/// use pose_core::track::{Motion, Smoothing, TrackerOptions};
/// let o = TrackerOptions::<f64>::default();
/// assert_eq!((o.lost_rms_px, o.noise_px, o.max_lost_frames), (5.0, 1.0, 10));
/// assert_eq!(o.smoothing, Smoothing::None);
/// let mut smooth = o;
/// smooth.smoothing = Smoothing::one_euro();
/// assert!(smooth.validate().is_ok());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct TrackerOptions<T> {
    /// The motion model of the prediction.
    pub motion: Motion,
    /// A refined frame whose RMS error exceeds this (pixels) is not tracked.
    pub lost_rms_px: T,
    /// The corners' noise (pixels, standard deviation) before the tracker has estimated it from
    /// the fits (over about [`NOISE_FRAMES`] frames, kept within a factor 10 of this): two
    /// branches whose fits differ by less than three standard deviations are ambiguous.
    pub noise_px: T,
    /// The most rotation (radians) a tracked frame may differ from its prediction.
    pub max_rotation_step: T,
    /// The most translation a tracked frame may differ from its prediction, as a fraction of
    /// the predicted distance of the target.
    pub max_translation_step: T,
    /// Lost frames in a row after which the track ends.
    pub max_lost_frames: u32,
    /// The inlier threshold (pixels) of the RANSAC that reacquires a lost frame.
    pub ransac_threshold_px: T,
    /// Smoothing of the reported pose.
    pub smoothing: Smoothing<T>,
    /// The refinement of every frame.
    pub refine: Options<T>,
}

impl<T: Real> Default for TrackerOptions<T> {
    fn default() -> Self {
        Self {
            motion: Motion::ConstantVelocity,
            lost_rms_px: T::lit(DEFAULT_LOST_RMS_PX),
            noise_px: T::one(),
            // 20 degrees and a quarter of the distance in one frame: faster than a hand moves a
            // phone at 30 frames per second (about 6 degrees per frame when it swings).
            max_rotation_step: T::lit(0.35),
            max_translation_step: T::lit(0.25),
            max_lost_frames: 10,
            ransac_threshold_px: T::lit(crate::ransac::DEFAULT_RANSAC_THRESHOLD_PX),
            smoothing: Smoothing::None,
            refine: Options::default(),
        }
    }
}

impl<T: Real> TrackerOptions<T> {
    /// Checks every setting: positive finite thresholds (the lost threshold may be infinite),
    /// the smoothing's cutoffs.
    ///
    /// ```
    /// use pose_core::track::TrackerOptions;
    /// let mut o = TrackerOptions::<f64>::default();
    /// assert!(o.validate().is_ok());
    /// o.noise_px = 0.0;
    /// assert!(o.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<()> {
        let positive = |x: T, what: &'static str| {
            if x > T::zero() {
                Ok(())
            } else {
                Err(Error::InvalidArgument { what, reason: "must be positive" })
            }
        };
        positive(self.lost_rms_px, "lost_rms_px")?;
        positive(self.noise_px, "noise_px")?;
        positive(self.max_rotation_step, "max_rotation_step")?;
        positive(self.max_translation_step, "max_translation_step")?;
        positive(self.ransac_threshold_px, "ransac_threshold_px")?;
        for (x, what) in [(self.noise_px, "noise_px"), (self.ransac_threshold_px, "ransac_threshold_px")] {
            if !x.finite() {
                return Err(Error::InvalidArgument { what, reason: "must be finite" });
            }
        }
        self.smoothing.validate()
    }
}

/// How a frame's pose was obtained.
///
/// ```
/// use pose_core::track::TrackStatus;
/// assert_eq!(TrackStatus::Lost.name(), "lost");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrackStatus {
    /// The first frame of a track: solved from scratch.
    Started,
    /// Refined from the prediction.
    Tracked,
    /// The refinement failed or was judged lost; solved from scratch instead.
    Reacquired,
    /// No pose: too few correspondences, or no pose that fits them. The reported pose is the
    /// prediction.
    Lost,
}

impl TrackStatus {
    /// Lower-case name (the CLI's column, Python's `status`).
    ///
    /// ```
    /// assert_eq!(pose_core::track::TrackStatus::Reacquired.name(), "reacquired");
    /// ```
    pub const fn name(self) -> &'static str {
        match self {
            TrackStatus::Started => "started",
            TrackStatus::Tracked => "tracked",
            TrackStatus::Reacquired => "reacquired",
            TrackStatus::Lost => "lost",
        }
    }
}

/// Which branch of a planar target's ambiguity a frame took.
///
/// ```
/// use pose_core::track::Branch;
/// assert_eq!(Branch::Continued.name(), "continued");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Branch {
    /// Non-planar target, lost frame, or a new track: no choice was made.
    Single,
    /// The branch continuous with the prediction.
    Continued,
    /// The other branch, whose fit was clearly better (a real flip, or a wrong start corrected).
    Switched,
}

impl Branch {
    /// Lower-case name (the CLI's column, Python's `branch`).
    ///
    /// ```
    /// assert_eq!(pose_core::track::Branch::Switched.name(), "switched");
    /// ```
    pub const fn name(self) -> &'static str {
        match self {
            Branch::Single => "single",
            Branch::Continued => "continued",
            Branch::Switched => "switched",
        }
    }
}

/// One frame's result.
///
/// ```
/// use pose_core::square::square_points;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let corners = square_points(0.05_f64);
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
/// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
/// use pose_core::track::{NormalizedFrame, TrackStatus, Tracker, TrackerOptions};
/// let o = TrackerOptions::default();
/// let mut t = Tracker::new(800.0, o).unwrap();
/// let out = t.update(&mut NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [0.0; 64], &mut [false; 4])).unwrap();
/// assert_eq!(out.status, TrackStatus::Started);
/// assert!(out.alternative.is_some() && out.rms_px < 1e-9);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackOutput<T> {
    /// `camera_from_world`, smoothed when smoothing is on (else the raw pose).
    pub pose: Se3<T>,
    /// The frame's own refined pose (the prediction for a lost frame).
    pub raw: Se3<T>,
    /// RMS reprojection error of `raw`, pixels; the type's largest value for a lost frame.
    pub rms_px: T,
    /// The correspondences `raw` rests on: every one for a tracked frame, RANSAC's consensus
    /// for a frame reacquired by it, 0 for a lost frame.
    pub inliers: usize,
    /// How the pose was obtained.
    pub status: TrackStatus,
    /// Which planar branch was taken.
    pub branch: Branch,
    /// Whether the two planar branches fitted equally well within the noise.
    pub ambiguous: bool,
    /// The other planar branch (its IPPE pose) and its RMS error, pixels.
    pub alternative: Option<(Se3<T>, T)>,
    /// Iterations of the refinement.
    pub iterations: usize,
}

/// What the tracker asks of one frame's correspondences: the pixel path of [`crate::solve`]
/// (feature `alloc`) and [`NormalizedFrame`] implement it. Errors from `planar` are the user's
/// (non-finite or collinear points) and end the update; the others make the frame lost.
///
/// ```
/// use pose_core::square::square_points;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let corners = square_points(0.05_f64);
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
/// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
/// use pose_core::track::{FrameSolver, NormalizedFrame, TrackerOptions};
/// let o = TrackerOptions::default();
/// let (mut scratch, mut mask) = ([0.0; 64], [false; 4]);
/// let mut f = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut scratch, &mut mask);
/// assert_eq!(f.len(), 4);
/// assert!(f.planar().unwrap());
/// let [best, _] = f.branches().unwrap();
/// assert!(best.pose.rotation.angle_to(&truth.rotation) < 1e-9);
/// ```
pub trait FrameSolver<T: Real> {
    /// The number of correspondences.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{FrameSolver, NormalizedFrame, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let (mut scratch, mut mask) = ([0.0; 64], [false; 4]);
    /// let mut f = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut scratch, &mut mask);
    /// assert_eq!(f.len(), 4);
    /// ```
    fn len(&self) -> usize;
    /// Whether there are none.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{FrameSolver, NormalizedFrame, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let (mut scratch, mut mask) = ([0.0; 64], [false; 4]);
    /// let mut f = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut scratch, &mut mask);
    /// assert!(!f.is_empty());
    /// ```
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The target's 3D points (the smoothing measures the image speed with them).
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{FrameSolver, NormalizedFrame, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let (mut scratch, mut mask) = ([0.0; 64], [false; 4]);
    /// let f = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut scratch, &mut mask);
    /// assert_eq!(f.points(), &corners[..]);
    /// ```
    fn points(&self) -> &[Vector3<T>];
    /// Whether the 3D points lie on one plane.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{FrameSolver, NormalizedFrame, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let (mut scratch, mut mask) = ([0.0; 64], [false; 4]);
    /// let mut f = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut scratch, &mut mask);
    /// assert!(f.planar().unwrap());
    /// ```
    fn planar(&mut self) -> Result<bool>;
    /// Both IPPE poses (planar points), best first, RMS in pixels.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{FrameSolver, NormalizedFrame, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let (mut scratch, mut mask) = ([0.0; 64], [false; 4]);
    /// let mut f = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut scratch, &mut mask);
    /// let [a, b] = f.branches().unwrap();
    /// assert!(a.rms <= b.rms);
    /// ```
    fn branches(&mut self) -> Result<[PlanarCandidate<T>; 2]>;
    /// The refinement from `start`: the pose, its RMS error in pixels, the iterations.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{FrameSolver, NormalizedFrame, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let (mut scratch, mut mask) = ([0.0; 64], [false; 4]);
    /// let mut f = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut scratch, &mut mask);
    /// let (pose, rms, _) = f.refine(&truth).unwrap();
    /// assert!(rms < 1e-9 && pose.rotation.angle_to(&truth.rotation) < 1e-9);
    /// ```
    fn refine(&mut self, start: &Se3<T>) -> Result<(Se3<T>, T, usize)>;
    /// A solve from scratch (RANSAC from [`RANSAC_MIN_POINTS`] correspondences): the pose and
    /// its RMS error in pixels (over the inliers).
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{FrameSolver, NormalizedFrame, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let (mut scratch, mut mask) = ([0.0; 64], [false; 4]);
    /// let mut f = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut scratch, &mut mask);
    /// let (pose, rms, inliers) = f.acquire(true).unwrap();
    /// assert!(rms < 1e-9 && pose.rotation.angle_to(&truth.rotation) < 1e-9 && inliers == 4);
    /// ```
    fn acquire(&mut self, planar: bool) -> Result<(Se3<T>, T, usize)>;
}

/// The One-Euro filter's state.
///
/// ```
/// use pose_core::square::square_points;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let corners = square_points(0.05_f64);
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
/// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
/// use pose_core::track::{NormalizedFrame, Smoothing, Tracker, TrackerOptions};
/// let mut o = TrackerOptions::default();
/// o.smoothing = Smoothing::one_euro();
/// let mut t = Tracker::new(800.0, o).unwrap();
/// t.update(&mut NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [0.0; 64], &mut [false; 4])).unwrap();
/// assert_eq!(t.state().unwrap().filter.unwrap().pose, t.pose().unwrap());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter<T> {
    /// The smoothed pose.
    pub pose: Se3<T>,
    /// The low-passed rate of change, signed (so that noise averages out and a motion does
    /// not): rotation (rad/frame), then translation over the distance (per frame).
    pub rate: Vector6<T>,
}

/// The tracker's memory between frames ([`Tracker::state`], [`Tracker::set_state`]: what
/// Python's pickle saves).
///
/// ```
/// use pose_core::square::square_points;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let corners = square_points(0.05_f64);
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
/// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
/// use pose_core::track::{NormalizedFrame, Tracker, TrackerOptions};
/// let o = TrackerOptions::default();
/// let mut t = Tracker::new(800.0, o).unwrap();
/// t.update(&mut NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [0.0; 64], &mut [false; 4])).unwrap();
/// let s = t.state().unwrap();
/// assert_eq!(s.pose, t.pose().unwrap());
/// assert_eq!(s.lost, 0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackState<T> {
    /// The last pose (raw).
    pub pose: Se3<T>,
    /// The low-passed frame-to-frame motion `[v; w]` (left, camera frame).
    pub velocity: Vector6<T>,
    /// The smoothing filter's state, when it runs.
    pub filter: Option<Filter<T>>,
    /// Lost frames in a row.
    pub lost: u32,
    /// The CUSUM of the evidence for the planar branch not taken.
    pub evidence: T,
    /// The corners' noise variance (pixels squared) estimated from the fits.
    pub noise_var: T,
}

/// A tracker (see the module docs): its options and a fixed-size state.
///
/// ```
/// use pose_core::track::{NormalizedFrame, TrackStatus, Tracker, TrackerOptions};
/// use pose_core::square::square_points;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let corners = square_points(0.05_f64);
/// let mut tracker = Tracker::new(800.0, TrackerOptions::default()).unwrap();
/// let (options, mut scratch, mut mask) = (TrackerOptions::default(), [0.0; 4 * 13], [false; 4]);
/// for k in 0..5 {
///     let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, 0.02 * k as f64, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
///     let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
///     let mut frame = NormalizedFrame::new(&corners, &m, 800.0, &options, &mut scratch, &mut mask);
///     let out = tracker.update(&mut frame).unwrap();
///     assert_eq!(out.status, if k == 0 { TrackStatus::Started } else { TrackStatus::Tracked });
///     assert!(out.pose.rotation.angle_to(&truth.rotation) < 1e-9);
/// }
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tracker<T> {
    options: TrackerOptions<T>,
    /// `sqrt(fx fy)`: converts the pixel thresholds for normalized residuals.
    focal: T,
    state: Option<TrackState<T>>,
}

impl<T: Real> Tracker<T> {
    /// A tracker for a camera of focal length `focal` (pixels; `sqrt(fx fy)`), checking the
    /// options.
    ///
    /// ```
    /// use pose_core::track::{Tracker, TrackerOptions};
    /// assert!(Tracker::<f64>::new(800.0, TrackerOptions::default()).is_ok());
    /// assert!(Tracker::<f64>::new(0.0, TrackerOptions::default()).is_err());
    /// ```
    pub fn new(focal: T, options: TrackerOptions<T>) -> Result<Self> {
        if !(focal > T::zero() && focal.finite()) {
            return Err(Error::InvalidArgument { what: "focal", reason: "must be finite and positive" });
        }
        options.validate()?;
        Ok(Self { options, focal, state: None })
    }

    /// Its options.
    ///
    /// ```
    /// use pose_core::track::{Tracker, TrackerOptions};
    /// let t = Tracker::<f64>::new(800.0, TrackerOptions::default()).unwrap();
    /// assert_eq!(*t.options(), TrackerOptions::default());
    /// ```
    pub fn options(&self) -> &TrackerOptions<T> {
        &self.options
    }

    /// The last pose of the track, when there is one.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{NormalizedFrame, Tracker, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let mut t = Tracker::new(800.0, o).unwrap();
    /// t.update(&mut NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [0.0; 64], &mut [false; 4])).unwrap();
    /// assert!(t.pose().unwrap().rotation.angle_to(&truth.rotation) < 1e-9);
    /// ```
    pub fn pose(&self) -> Option<Se3<T>> {
        self.state.map(|s| s.pose)
    }

    /// Resumes a track at `pose` (no velocity), as if the last frame had given it.
    ///
    /// ```
    /// use pose_core::track::{Tracker, TrackerOptions};
    /// use pose_core::Se3;
    /// let mut t = Tracker::<f64>::new(800.0, TrackerOptions::default()).unwrap();
    /// t.resume(Se3::identity());
    /// assert_eq!(t.predict(), Some(Se3::identity()));
    /// ```
    pub fn resume(&mut self, pose: Se3<T>) {
        self.state = Some(TrackState {
            pose,
            velocity: Vector6::zeros(),
            filter: None,
            lost: 0,
            evidence: T::zero(),
            noise_var: self.options.noise_px * self.options.noise_px,
        });
    }

    /// The tracker's memory (`None` before the first frame and after the track ended).
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{NormalizedFrame, Tracker, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let mut t = Tracker::new(800.0, o).unwrap();
    /// t.update(&mut NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [0.0; 64], &mut [false; 4])).unwrap();
    /// assert!(t.state().is_some());
    /// t.reset();
    /// assert!(t.state().is_none());
    /// ```
    pub fn state(&self) -> Option<TrackState<T>> {
        self.state
    }

    /// Restores a memory saved by [`Tracker::state`]; a state with a non-finite number is refused.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{NormalizedFrame, Tracker, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let mut t = Tracker::new(800.0, o).unwrap();
    /// t.update(&mut NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [0.0; 64], &mut [false; 4])).unwrap();
    /// let saved = t.state();
    /// t.reset();
    /// t.set_state(saved).unwrap();
    /// assert_eq!(t.state(), saved);
    /// let mut bad = saved.unwrap();
    /// bad.evidence = f64::NAN;
    /// assert!(t.set_state(Some(bad)).is_err());
    /// ```
    pub fn set_state(&mut self, state: Option<TrackState<T>>) -> Result<()> {
        if let Some(s) = &state {
            let mut finite = crate::real::all_finite(s.pose.rotation.matrix().as_slice())
                && crate::real::all_finite(s.pose.translation.as_slice())
                && crate::real::all_finite(s.velocity.as_slice())
                && s.evidence.finite()
                && s.noise_var.finite()
                && s.noise_var > T::zero();
            if let Some(f) = &s.filter {
                finite &= crate::real::all_finite(f.pose.translation.as_slice())
                    && crate::real::all_finite(f.rate.as_slice());
            }
            if !finite {
                return Err(Error::NonFinite { what: "tracker state" });
            }
        }
        self.state = state;
        Ok(())
    }

    /// Ends the track: the next frame starts a new one.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{NormalizedFrame, Tracker, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let mut t = Tracker::new(800.0, o).unwrap();
    /// t.update(&mut NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [0.0; 64], &mut [false; 4])).unwrap();
    /// t.reset();
    /// assert!(t.pose().is_none());
    /// ```
    pub fn reset(&mut self) {
        self.state = None;
    }

    /// The prediction for the next frame.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{NormalizedFrame, Tracker, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let mut t = Tracker::new(800.0, o).unwrap();
    /// t.update(&mut NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [0.0; 64], &mut [false; 4])).unwrap();
    /// // One frame: no motion yet, the prediction is the pose.
    /// assert_eq!(t.predict(), t.pose());
    /// ```
    pub fn predict(&self) -> Option<Se3<T>> {
        let s = self.state?;
        Some(match self.options.motion {
            Motion::ConstantPose => s.pose,
            Motion::ConstantVelocity => Se3::exp(&s.velocity).map_or(s.pose, |d| d * s.pose),
        })
    }

    /// One frame. See the module docs.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{NormalizedFrame, Tracker, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let mut t = Tracker::new(800.0, o).unwrap();
    /// t.update(&mut NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [0.0; 64], &mut [false; 4])).unwrap();
    /// use pose_core::track::TrackStatus;
    /// let out = t.update(&mut NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [0.0; 64], &mut [false; 4])).unwrap();
    /// assert_eq!(out.status, TrackStatus::Tracked);
    /// // No target: a lost frame, not an error.
    /// let none: [Vector3<f64>; 0] = [];
    /// let lost = t.update(&mut NormalizedFrame::new(&none, &[], 800.0, &o, &mut [], &mut [])).unwrap();
    /// assert_eq!(lost.status, TrackStatus::Lost);
    /// ```
    pub fn update<F: FrameSolver<T>>(&mut self, frame: &mut F) -> Result<TrackOutput<T>> {
        if frame.len() < crate::planar::PLANAR_MIN_POINTS {
            return Ok(self.lost(None));
        }
        let planar = frame.planar()?;
        let Some(pred) = self.predict() else {
            return Ok(match frame.acquire(planar) {
                Ok((pose, rms, inliers)) if self.fits(rms) => {
                    self.start(pose, TrackStatus::Started, rms, inliers, planar, frame)
                }
                _ => self.lost(None),
            });
        };
        let mut out = TrackOutput {
            pose: pred,
            raw: pred,
            rms_px: rms_or_last::<T>(None),
            inliers: 0,
            status: TrackStatus::Tracked,
            branch: Branch::Single,
            ambiguous: false,
            alternative: None,
            iterations: 0,
        };
        let mut start = pred;
        let mut evidence = T::zero();
        let mut branch_starts = None;
        let mut branch_var = None;
        if planar {
            if let Ok([a, b]) = frame.branches() {
                // Each frame's evidence for the other branch: the log-likelihood ratio
                // `N (rms_c^2 - rms_o^2) / (2 sigma^2)` of Gaussian corner noise, summed over
                // the frames as Page's CUSUM, less a drift of SWITCH_DRIFT a frame and kept at 0
                // or above; the other branch is taken when the sum passes SWITCH_EVIDENCE (a
                // 3-sigma difference within one frame, or a smaller one that persists: a wrong
                // branch taken in the ambiguous stretch is left within a few frames, while two
                // branches that fit alike drift the sum to zero). `sigma` is the noise
                // estimated from the fits (`noise_var`).
                let n = T::from_count(frame.len());
                let var = self.state.map_or(self.options.noise_px * self.options.noise_px, |s| s.noise_var);
                let two_var = T::lit(2.0) * var;
                out.ambiguous = ambiguous(n, a.rms, b.rms, var);
                branch_var = Some(residual_var(n, a.rms));
                // The branch continuous with the prediction: the nearer rotation.
                let a_continues =
                    a.pose.rotation.angle_to(&pred.rotation) <= b.pose.rotation.angle_to(&pred.rotation);
                let (cont, other) = if a_continues { (a, b) } else { (b, a) };
                let prior = self.state.map_or(T::zero(), |s| s.evidence);
                evidence = (prior + n * (cont.rms * cont.rms - other.rms * other.rms) / two_var
                    - T::lit(SWITCH_DRIFT))
                .max(T::zero());
                let switch = evidence > T::lit(SWITCH_EVIDENCE);
                let (taken, other) = if switch { (other, cont) } else { (cont, other) };
                out.branch = if switch { Branch::Switched } else { Branch::Continued };
                out.alternative = Some((other.pose, other.rms));
                start = taken.pose;
                branch_starts = Some((taken, other));
                if switch {
                    evidence = T::zero();
                }
            }
        }
        // From the branch's IPPE pose, else from the prediction (in f32 four corners near the
        // face-on view can leave `J^T J` singular at one of them), else the IPPE pose itself.
        let refined = frame
            .refine(&start)
            .or_else(|e| if start == pred { Err(e) } else { frame.refine(&pred) })
            .or_else(|e| branch_starts.map(|(taken, _)| (taken.pose, taken.rms, 0)).ok_or(e));
        if let Ok((mut pose, mut rms, mut iterations)) = refined {
            // Where noise has merged the two minima, the refinement from the taken branch's
            // IPPE pose can slide into the other: that branch's closed-form pose is kept.
            if let Some((taken, other)) = branch_starts {
                if pose.rotation.angle_to(&other.pose.rotation) < pose.rotation.angle_to(&taken.pose.rotation)
                {
                    (pose, rms, iterations) = (taken.pose, taken.rms, 0);
                }
            }
            let switched = out.branch == Branch::Switched;
            if self.fits(rms) && self.plausible(&pose, &pred, switched) {
                out.pose = pose;
                out.raw = pose;
                out.rms_px = rms;
                out.inliers = frame.len();
                out.iterations = iterations;
                self.advance(pose, switched, frame.points(), &mut out);
                // The frame's share of the noise estimate: the better branch's residual
                // variance for a planar target (the CUSUM's evidence was measured with it; the
                // refined fit's, smaller, doubled the marker's flips), the refined fit's else.
                let v = branch_var.unwrap_or_else(|| residual_var(T::from_count(frame.len()), rms));
                if let Some(s) = self.state.as_mut() {
                    s.evidence = evidence;
                    if v.finite() && v > T::zero() {
                        // Averaged over about NOISE_FRAMES tracked frames, each frame's share
                        // at most four times the estimate (an outlier corner must not inflate
                        // it), within a factor 10 of the prior's deviation (a run of noise-free
                        // frames must not make every later difference decisive).
                        s.noise_var +=
                            (v.min(T::lit(4.0) * s.noise_var) - s.noise_var) / T::lit(NOISE_FRAMES);
                        let prior = self.options.noise_px * self.options.noise_px;
                        s.noise_var = s.noise_var.max(prior / T::lit(100.0)).min(prior * T::lit(100.0));
                    }
                }
                return Ok(out);
            }
        }
        Ok(match frame.acquire(planar) {
            Ok((pose, rms, inliers)) if self.fits(rms) => {
                self.start(pose, TrackStatus::Reacquired, rms, inliers, planar, frame)
            }
            _ => self.lost(Some(pred)),
        })
    }

    /// Whether a frame's RMS error keeps it tracked: finite (a squared residual beyond the
    /// scalar's range reads as an infinite RMS, which `lost_rms_px = inf` would let through:
    /// fuzz crash d2fa2cbd) and within `lost_rms_px`.
    fn fits(&self, rms: T) -> bool {
        rms.finite() && rms <= self.options.lost_rms_px
    }

    /// Whether `pose` is a motion from the prediction a hand could make in one frame.
    fn plausible(&self, pose: &Se3<T>, pred: &Se3<T>, switched: bool) -> bool {
        let dt = (pose.translation - pred.translation).norm_squared().fsqrt();
        let far = pred.translation.norm_squared().fsqrt();
        (switched || pose.rotation.angle_to(&pred.rotation) <= self.options.max_rotation_step)
            && dt <= self.options.max_translation_step * far
    }

    /// A new track or a reacquisition at `pose`: the velocity and the filter restart.
    fn start<F: FrameSolver<T>>(
        &mut self,
        pose: Se3<T>,
        status: TrackStatus,
        rms: T,
        inliers: usize,
        planar: bool,
        frame: &mut F,
    ) -> TrackOutput<T> {
        let alternative = if planar {
            frame.branches().ok().map(|[a, b]| {
                // The branch not taken: the IPPE pose farther from the solution.
                let far =
                    if a.pose.rotation.angle_to(&pose.rotation) > b.pose.rotation.angle_to(&pose.rotation) {
                        a
                    } else {
                        b
                    };
                (far.pose, far.rms)
            })
        } else {
            None
        };
        let n = T::from_count(frame.len());
        // A reacquisition keeps the track's estimate of the noise.
        let noise_var = self.state.map_or(self.options.noise_px * self.options.noise_px, |s| s.noise_var);
        let ambiguous = alternative.is_some_and(|(_, r)| ambiguous(n, rms, r, noise_var));
        self.state = Some(TrackState {
            pose,
            velocity: Vector6::zeros(),
            filter: None,
            lost: 0,
            evidence: T::zero(),
            noise_var,
        });
        let mut out = TrackOutput {
            pose,
            raw: pose,
            rms_px: rms,
            inliers,
            status,
            branch: Branch::Single,
            ambiguous,
            alternative,
            iterations: 0,
        };
        self.smooth(&mut out, true, frame.points());
        out
    }

    /// A tracked frame: the velocity from the last pose, then the smoothing.
    fn advance(&mut self, pose: Se3<T>, switched: bool, points: &[Vector3<T>], out: &mut TrackOutput<T>) {
        let Some(s) = self.state.as_mut() else { return };
        // The frame-to-frame motion averaged with the last one (a first-order low-pass): two
        // poses of a small marker differ by their noise as much as by the motion, and the
        // branch choice compares the branches with the prediction.
        s.velocity = if switched {
            Vector6::zeros()
        } else {
            let v = (pose * s.pose.inverse()).log().unwrap_or(Vector6::zeros());
            (s.velocity + v) * T::lit(0.5)
        };
        s.pose = pose;
        s.lost = 0;
        self.smooth(out, switched, points);
    }

    /// A lost frame: the prediction is reported (and carried: the velocity stays), the track
    /// ends after `max_lost_frames`.
    fn lost(&mut self, pred: Option<Se3<T>>) -> TrackOutput<T> {
        let pred = pred.or_else(|| self.predict());
        let pose = match self.state.as_mut() {
            Some(s) => {
                s.lost += 1;
                if let Some(p) = pred {
                    s.pose = p;
                }
                let smoothed = s.filter.map_or(s.pose, |f| f.pose);
                if s.lost > self.options.max_lost_frames {
                    self.state = None;
                }
                smoothed
            }
            None => Se3::identity(),
        };
        TrackOutput {
            pose,
            raw: pred.unwrap_or(pose),
            rms_px: rms_or_last::<T>(None),
            inliers: 0,
            status: TrackStatus::Lost,
            branch: Branch::Single,
            ambiguous: false,
            alternative: None,
            iterations: 0,
        }
    }

    /// The One-Euro filter's step (or its restart at the raw pose); `points` are the frame's
    /// (the image speed is theirs).
    fn smooth(&mut self, out: &mut TrackOutput<T>, restart: bool, points: &[Vector3<T>]) {
        let Smoothing::OneEuro { min_cutoff, beta, derivative_cutoff } = self.options.smoothing else {
            return;
        };
        let focal = self.focal;
        let Some(s) = self.state.as_mut() else { return };
        let raw = out.raw;
        let f = match s.filter {
            Some(f) if !restart => f,
            _ => {
                s.filter = Some(Filter { pose: raw, rate: Vector6::zeros() });
                out.pose = raw;
                return;
            }
        };
        // alpha = 1 / (1 + tau / Te), tau = 1 / (2 pi fc), Te = one frame.
        let alpha = |fc: T| T::one() / (T::one() + T::one() / (T::lit(2.0 * core::f64::consts::PI) * fc));
        let ad = alpha(derivative_cutoff);
        let dr = (raw.rotation * f.pose.rotation.inverse()).log();
        let dt = raw.translation - f.pose.translation;
        let far = f.pose.translation.norm_squared().fsqrt().max(T::EPS);
        let mut next = f;
        let rate = Vector6::new(dr.x, dr.y, dr.z, dt.x / far, dt.y / far, dt.z / far);
        next.rate = f.rate + (rate - f.rate) * ad;
        // The speed in noise units: the pixels the points move in one frame at the filtered
        // rate over the noise's deviation. In radians per frame and relative translation (the
        // first design, with a fixed weight between the two) the marker's noise opened the
        // filter at rest and the board's precise poses lagged the hand (BENCHMARKS.md and
        // ARCHITECTURE.md, "Tracking").
        let ahead = Se3::new(
            Rotation::from_rotation_vector(&next.rate.fixed_rows::<3>(0).into_owned())
                .unwrap_or(Rotation::identity())
                * f.pose.rotation,
            f.pose.translation + next.rate.fixed_rows::<3>(3) * far,
        );
        let moved = image_motion_sq(&f.pose, &ahead, points) * focal * focal;
        let z = (moved / s.noise_var.max(T::EPS)).fsqrt();
        let a = alpha(min_cutoff + beta * if z.finite() { z } else { T::zero() });
        let step = Rotation::from_rotation_vector(&(dr * a)).unwrap_or(Rotation::identity());
        next.pose = Se3::new(step * f.pose.rotation, f.pose.translation + dt * a);
        s.filter = Some(next);
        out.pose = next.pose;
    }
}

/// The residual variance of a fit of `n` points with RMS `rms`: `n rms^2 / (2n - 6)` (six
/// parameters fitted).
fn residual_var<T: Real>(n: T, rms: T) -> T {
    n * rms * rms / (T::lit(2.0) * n - T::lit(6.0))
}

/// `sum_i |pi(b X_i) - pi(a X_i)|^2` over the points in front of both poses, `pi` the
/// normalized projection: how far two poses move the image apart.
fn image_motion_sq<T: Real>(a: &Se3<T>, b: &Se3<T>, points: &[Vector3<T>]) -> T {
    points.iter().fold(T::zero(), |acc, p| {
        let (u, v) = (*a * p, *b * p);
        if u.z > T::EPS && v.z > T::EPS {
            let d = Vector2::new(v.x / v.z - u.x / u.z, v.y / v.z - u.y / u.z);
            acc + d.norm_squared()
        } else {
            acc
        }
    })
}

/// Whether two planar branches fit `n` points alike within the noise (variance `var`, pixels
/// squared): their log-likelihood ratio at most [`SWITCH_EVIDENCE`] (three standard deviations).
fn ambiguous<T: Real>(n: T, rms_best: T, rms_other: T, var: T) -> bool {
    n * (rms_other * rms_other - rms_best * rms_best) <= T::lit(2.0 * SWITCH_EVIDENCE) * var
}

/// Both IPPE poses of a planar target, by the square's closed form when the points are a square
/// marker's corners in OpenCV's layout ([`crate::square::square_side`]; the same poses to
/// rounding, a tenth of the instructions), else by the general planar solve.
pub(crate) fn planar_branches<T: Real>(
    points: &[Vector3<T>],
    normalized: &[Vector2<T>],
) -> Result<[PlanarCandidate<T>; 2]> {
    match (crate::square::square_side(points), normalized) {
        (Some(side), [a, b, c, d]) => crate::square::square_marker(&[*a, *b, *c, *d], side),
        _ => planar_pose(points, normalized),
    }
}

/// The frames of firmware: normalized points (`K^-1 p`, undistorted) and a scratch buffer of
/// the caller's ([`NormalizedFrame::scratch_len`]); RMS errors in pixels are those of the
/// normalized residuals times the focal length (exact for a pinhole camera).
///
/// ```
/// use pose_core::square::square_points;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let corners = square_points(0.05_f64);
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
/// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
/// use pose_core::track::{FrameSolver, NormalizedFrame, TrackerOptions};
/// let o = TrackerOptions::default();
/// let (mut scratch, mut mask) = ([0.0; 64], [false; 4]);
/// let mut f = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut scratch, &mut mask);
/// assert_eq!(NormalizedFrame::<f64>::scratch_len(4, &o), 52);
/// ```
pub struct NormalizedFrame<'a, T> {
    points: &'a [Vector3<T>],
    normalized: &'a [Vector2<T>],
    focal: T,
    options: &'a TrackerOptions<T>,
    scratch: &'a mut [T],
    mask: &'a mut [bool],
}

impl<'a, T: Real> NormalizedFrame<'a, T> {
    /// A frame; `scratch` should hold [`NormalizedFrame::scratch_len`] numbers and `mask` one
    /// flag per point (RANSAC's inliers); with less the solves that need them fail (the
    /// frame is lost), nothing panics.
    ///
    /// ```
    /// use pose_core::square::square_points;
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::{Vector2, Vector3};
    /// let corners = square_points(0.05_f64);
    /// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.4, 0.1, 0.0)).unwrap(), Vector3::new(0.0, 0.0, 0.5));
    /// let m = corners.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
    /// use pose_core::track::{FrameSolver, NormalizedFrame, TrackerOptions};
    /// let o = TrackerOptions::default();
    /// let (mut scratch, mut mask) = ([0.0; 64], [false; 4]);
    /// let mut f = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut scratch, &mut mask);
    /// // A scratch too short: the refinement fails (an error, no panic).
    /// let mut f2 = NormalizedFrame::new(&corners, &m, 800.0, &o, &mut [], &mut []);
    /// assert!(f2.refine(&truth).is_err());
    /// ```
    pub fn new(
        points: &'a [Vector3<T>],
        normalized: &'a [Vector2<T>],
        focal: T,
        options: &'a TrackerOptions<T>,
        scratch: &'a mut [T],
        mask: &'a mut [bool],
    ) -> Self {
        Self { points, normalized, focal, options, scratch, mask }
    }

    /// The scratch a frame of `n` points needs: the refinement's workspace and RANSAC's.
    ///
    /// ```
    /// use pose_core::track::{NormalizedFrame, TrackerOptions};
    /// assert_eq!(NormalizedFrame::<f64>::scratch_len(4, &TrackerOptions::default()), 4 * 13);
    /// ```
    pub fn scratch_len(n: usize, options: &TrackerOptions<T>) -> usize {
        let (p, m) = ([Vector3::zeros(); 1], [Vector2::zeros(); 1]);
        let per_point = workspace_len(&Problem::pnp(&p, &m), &Options { subset_points: 0, ..options.refine });
        n * (1 + per_point)
    }

    fn problem(&self) -> Problem<'a, T> {
        Problem::pnp(self.points, self.normalized)
    }

    fn workspace(&mut self) -> Result<&mut [T]> {
        let need = workspace_len(&self.problem(), &self.options.refine);
        self.scratch.get_mut(..need).ok_or(Error::InvalidArgument {
            what: "scratch",
            reason: "shorter than NormalizedFrame::scratch_len",
        })
    }
}

impl<T: Real> FrameSolver<T> for NormalizedFrame<'_, T> {
    fn len(&self) -> usize {
        self.points.len().min(self.normalized.len())
    }
    fn points(&self) -> &[Vector3<T>] {
        &self.points[..self.len()]
    }
    fn planar(&mut self) -> Result<bool> {
        if self.points.len() != self.normalized.len() {
            return Err(Error::LengthMismatch { expected: self.points.len(), got: self.normalized.len() });
        }
        is_planar(self.points)
    }
    fn branches(&mut self) -> Result<[PlanarCandidate<T>; 2]> {
        let f = self.focal;
        Ok(planar_branches(self.points, self.normalized)?
            .map(|c| PlanarCandidate { pose: c.pose, rms: c.rms * f }))
    }
    fn refine(&mut self, start: &Se3<T>) -> Result<(Se3<T>, T, usize)> {
        let (p, o, f) = (self.problem(), self.options.refine, self.focal);
        let s = refine_in(&p, start, &o, self.workspace()?)?;
        Ok((s.pose, s.rms * f, s.iterations))
    }
    fn acquire(&mut self, planar: bool) -> Result<(Se3<T>, T, usize)> {
        let (o, f, n) = (self.options.refine, self.focal, self.len());
        if n >= RANSAC_MIN_POINTS && self.mask.len() >= n {
            let r = RansacOptions::new(self.options.ransac_threshold_px / f);
            let est = PnpEstimator::new(self.points, self.normalized)?.with_refine(o);
            use crate::ransac::Estimator;
            if self.scratch.len() >= est.scratch_len() {
                let (s, _) = solve_pnp_ransac_in(
                    self.points,
                    self.normalized,
                    &r,
                    &o,
                    &mut self.mask[..n],
                    self.scratch,
                )?;
                // The RMS over the inliers (the refit's own is over every point, outliers too).
                let rms = crate::se3::reprojection_rms_pairs(
                    &s.pose,
                    self.points
                        .iter()
                        .zip(self.normalized)
                        .zip(self.mask.iter())
                        .filter(|(_, b)| **b)
                        .map(|(p, _)| p),
                );
                let inliers = self.mask[..n].iter().filter(|b| **b).count();
                return Ok((s.pose, rms.map_or(rms_or_last(None), |r| r * f), inliers));
            }
        }
        let p = self.problem();
        let s = if planar {
            let start = planar_branches(self.points, self.normalized)?[0].pose;
            refine_in(&p, &start, &o, self.workspace()?)?
        } else {
            solve_pnp_in(&p, &o, self.workspace()?)?
        };
        Ok((s.pose, s.rms * f, n))
    }
}
