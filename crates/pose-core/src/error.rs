//! The one error type of pose-core.

use core::fmt;

/// Result with the core's [`Error`].
pub type Result<T, E = Error> = core::result::Result<T, E>;

/// Everything that can go wrong in pose-core. Each variant says what is wrong with the input,
/// so that the Python and CLI faces can pass the message on unchanged.
///
/// ```
/// use pose_core::{Error, UnitQuaternion};
/// let err = UnitQuaternion::<f64>::try_new(2.0, 0.0, 0.0, 0.0).unwrap_err();
/// assert!(matches!(err, Error::NotUnit { .. }));
/// assert!(err.to_string().contains("quaternion"));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// An input value is NaN or infinite.
    NonFinite {
        /// Which argument.
        what: &'static str,
    },
    /// A quaternion or axis that must be unit is not (beyond [`crate::Real::unit_tolerance`]).
    NotUnit {
        /// Which argument.
        what: &'static str,
        /// Its norm.
        norm: f64,
    },
    /// A vector that must be non-zero (an axis, a quaternion) is zero.
    Zero {
        /// Which argument.
        what: &'static str,
    },
    /// A 3x3 matrix that must be a rotation is not orthonormal or has determinant -1.
    NotRotation {
        /// Largest entry of `|R^T R - I|`.
        orthogonality_error: f64,
        /// Its determinant.
        determinant: f64,
    },
    /// A string does not name an Euler sequence (scipy's names: `"ZYX"`, `"xyz"`, ...).
    InvalidEulerSequence,
    /// Two slices that must have the same length do not.
    LengthMismatch {
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// Fewer points than the method needs.
    TooFewPoints {
        /// Points the method needs.
        needed: usize,
        /// Points given.
        got: usize,
    },
    /// The input is degenerate for this method (collinear, coplanar, repeated points, ...).
    Degenerate {
        /// What is degenerate.
        reason: &'static str,
    },
    /// A linear system or a factorisation is singular (or did not converge).
    Singular {
        /// Which system.
        what: &'static str,
    },
    /// An iterative method stopped at its iteration limit without reaching its tolerance.
    NotConverged {
        /// Which method.
        what: &'static str,
        /// Iterations run.
        iterations: usize,
    },
    /// A point lies behind the camera (or on its centre plane) where it must be in front.
    BehindCamera {
        /// Index of the first such point.
        index: usize,
    },
    /// The pose a method found does not explain the data: its reprojection error is above the
    /// acceptance limit ([`crate::refine::Acceptance`]). Either the points admit no pose in
    /// front of the camera that fits them (points behind the camera at the true pose, wrong
    /// correspondences, outliers) or the method failed on them.
    PoorFit {
        /// The pose's error statistic in pixels: the RMS (the median error, scaled to estimate
        /// the RMS, under a robust loss).
        rms_px: f64,
        /// The limit it exceeded, in pixels.
        limit_px: f64,
    },
    /// RANSAC found no model with enough inliers (the thesis' "return no model").
    NoConsensus {
        /// Inliers of the best model found.
        best: usize,
        /// Inliers required.
        needed: usize,
    },
    /// One view of a calibration cannot be used.
    BadView {
        /// The view's index.
        view: usize,
        /// Why.
        reason: &'static str,
    },
    /// No built-in camera preset matches the name (and resolution). The message lists them.
    UnknownPreset {
        /// The presets there are (`camera::presets::NAMES`: the error module does not read
        /// the camera's tables).
        known: &'static str,
    },
    /// An argument is outside its valid range.
    InvalidArgument {
        /// Which argument.
        what: &'static str,
        /// Why it is invalid.
        reason: &'static str,
    },
}

impl Error {
    /// The variant's name (`"PoorFit"`, `"TooFewPoints"`, ...): the machine-readable kind that
    /// the faces report next to the message (the CLI's `kind` field, Python's `.kind`).
    ///
    /// ```
    /// use pose_core::Error;
    /// assert_eq!(Error::TooFewPoints { needed: 4, got: 3 }.kind(), "TooFewPoints");
    /// ```
    pub const fn kind(&self) -> &'static str {
        match self {
            Error::NonFinite { .. } => "NonFinite",
            Error::NotUnit { .. } => "NotUnit",
            Error::Zero { .. } => "Zero",
            Error::NotRotation { .. } => "NotRotation",
            Error::InvalidEulerSequence => "InvalidEulerSequence",
            Error::LengthMismatch { .. } => "LengthMismatch",
            Error::TooFewPoints { .. } => "TooFewPoints",
            Error::Degenerate { .. } => "Degenerate",
            Error::Singular { .. } => "Singular",
            Error::NotConverged { .. } => "NotConverged",
            Error::BehindCamera { .. } => "BehindCamera",
            Error::PoorFit { .. } => "PoorFit",
            Error::NoConsensus { .. } => "NoConsensus",
            Error::BadView { .. } => "BadView",
            Error::UnknownPreset { .. } => "UnknownPreset",
            Error::InvalidArgument { .. } => "InvalidArgument",
        }
    }

    /// Whether the error is about the data (they admit no pose, or none that fits: degenerate,
    /// singular, not converged, behind the camera, a poor fit, no consensus) rather than about
    /// an argument (Python raises `SolveError` for these, `ValueError` for the rest).
    ///
    /// ```
    /// use pose_core::Error;
    /// assert!(Error::PoorFit { rms_px: 9.0, limit_px: 4.0 }.is_solve_failure());
    /// assert!(!Error::TooFewPoints { needed: 4, got: 3 }.is_solve_failure());
    /// ```
    pub const fn is_solve_failure(&self) -> bool {
        matches!(
            self,
            Error::Degenerate { .. }
                | Error::Singular { .. }
                | Error::NotConverged { .. }
                | Error::BehindCamera { .. }
                | Error::PoorFit { .. }
                | Error::NoConsensus { .. }
        )
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite { what } => write!(f, "{what} contains NaN or infinite values"),
            Error::NotUnit { what, norm } => {
                write!(f, "{what} must have unit norm, but its norm is {norm}; normalize it first")
            }
            Error::Zero { what } => write!(f, "{what} must be non-zero"),
            Error::NotRotation { orthogonality_error, determinant } => write!(
                f,
                "matrix is not a rotation (max |R^T R - I| = {orthogonality_error:e}, det = \
                 {determinant}); use Rotation::project to take the nearest rotation"
            ),
            Error::InvalidEulerSequence => f.write_str(
                "invalid Euler sequence: three axes from x, y, z, all upper case (intrinsic, \
                 \"ZYX\") or all lower case (extrinsic, \"xyz\"), no axis twice in a row",
            ),
            Error::LengthMismatch { expected, got } => {
                write!(f, "length mismatch: expected {expected} elements, got {got}")
            }
            Error::TooFewPoints { needed, got } => {
                write!(f, "too few points: the method needs at least {needed}, got {got}")
            }
            Error::Degenerate { reason } => write!(f, "degenerate input: {reason}"),
            Error::Singular { what } => write!(f, "singular system: {what}"),
            Error::NotConverged { what, iterations } => {
                write!(f, "{what} did not converge in {iterations} iterations")
            }
            Error::BehindCamera { index } => {
                write!(f, "point {index} is behind the camera (its depth Z <= 0)")
            }
            Error::PoorFit { rms_px, limit_px } => write!(
                f,
                "the pose found reprojects with an RMS error of {rms_px:.3e} px, above the acceptance \
                 limit of {limit_px:.3e} px: it does not fit the points (points that admit no pose \
                 in front of the camera, wrong correspondences or outliers? try RANSAC, a robust \
                 loss or another method)"
            ),
            Error::NoConsensus { best, needed } => {
                write!(f, "no model found with enough inliers: the best had {best}, {needed} are required")
            }
            Error::BadView { view, reason } => write!(f, "view {view}: {reason}"),
            Error::UnknownPreset { known } => write!(
                f,
                "no such camera preset; the presets are: {known} (other resolutions of the same \
                 aspect ratio are scaled)"
            ),
            Error::InvalidArgument { what, reason } => write!(f, "invalid {what}: {reason}"),
        }
    }
}

impl core::error::Error for Error {}
