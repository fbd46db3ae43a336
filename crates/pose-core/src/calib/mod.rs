//! Zhang's planar camera calibration (thesis 1.4; Z. Zhang, "A Flexible New Technique for Camera
//! Calibration", TPAMI 2000), for any number of views (feature `alloc`).
//!
//! 1. A homography per view from the model plane (`Z = 0`) to the image: normalized DLT, then
//!    Gauss-Newton on the geometric error.
//! 2. The closed form: with `B = K^-T K^-1` written as `b = (B11, B12, B22, B13, B23, B33)`, each
//!    homography gives `v12^T b = 0` and `(v11 - v22)^T b = 0`; stacked, `V b = 0` is solved by
//!    SVD (with 2 views the zero-skew row `B12 = 0` is added, thesis 1.4), and `K` rebuilt from `b`
//!    (Zhang's appendix B) with its sign fixed.
//! 3. Extrinsics per view from `K^-1 H`, projected onto SO(3) (patent).
//! 4. Distortion: Zhang's linear least-squares estimate of `k1, k2` (section 3.3), configurable
//!    to `k3` and tangential `p1, p2`; or the thesis' radial polynomial (in pixels).
//! 5. Levenberg-Marquardt over every parameter (intrinsics, distortion, 6 per view), analytic
//!    Jacobian, the per-view blocks eliminated by the Schur complement so that each iteration
//!    costs one small dense solve whatever the number of views.
//! 6. Output: `K`, distortion, per-view poses, RMS and per-view RMS in pixels, and the standard
//!    deviations of the intrinsic parameters from the covariance `sigma^2 (J^T J)^-1` (the inverse
//!    Schur complement is exactly its intrinsic block), as OpenCV's `calibrateCameraExtended`.
//!
//! Object points are planar (`Z = 0`), in any unit; image points in pixels.

mod lm;
mod opencv_flags;

pub use opencv_flags::OpenCvFlags;

use crate::camera::{Camera, Distortion, DistortionModel, Intrinsics, RadialPolynomial};
use crate::linalg::{NullVector, StreamingQr};
use crate::planar::{homography, pose_from_homography};
use crate::{real::all_finite, Error, Real, Result, Se3};
use alloc::vec::Vec;
use nalgebra::{Matrix3, Vector2, Vector3};

/// The lens model to calibrate.
///
/// ```
/// use pose_core::calib::{CalibrationOptions, LensModel};
/// let mut o = CalibrationOptions::<f64>::default();
/// o.lens = LensModel::BrownConrady { radial: 3, tangential: true }; // OpenCV's five coefficients
/// o.lens = LensModel::opencv(true, false, false); // CALIB_RATIONAL_MODEL: eight
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LensModel {
    /// Brown-Conrady with `radial` coefficients `k1..k_radial` (0 to 3) and, when `tangential`,
    /// `p1, p2` (OpenCV's model; `radial = 2` without tangential is Zhang's).
    BrownConrady {
        /// Radial coefficients, 0 to 3.
        radial: usize,
        /// Estimate `p1`, `p2`.
        tangential: bool,
    },
    /// The thesis' `L(r) = 1 + k1 r + ... + kn r^n` in pixels, `n` coefficients (1 to 8).
    Polynomial {
        /// Coefficients.
        terms: usize,
    },
    /// OpenCV's full model ([`FullOpenCv`](crate::camera::FullOpenCv)): entry `i` of OpenCV's
    /// `distCoeffs` (`k1, k2, p1, p2, k3, k4, k5, k6, s1..s4, tau_x, tau_y`) is estimated where
    /// bit `i` of `free` is set, and held at the initial camera's value (zero without one)
    /// otherwise: OpenCV's `CALIB_FIX_K1` ... `CALIB_FIX_TAUX_TAUY` and `CALIB_ZERO_TANGENT_DIST`.
    OpenCv {
        /// Bit `i`: estimate `distCoeffs[i]` (14 bits).
        free: u16,
    },
    /// OpenCV's fisheye model ([`Fisheye`](crate::camera::Fisheye)): `k(i+1)` estimated where
    /// bit `i` of `free` is set (`cv::fisheye::CALIB_FIX_K1` ... `K4` clear them).
    Fisheye {
        /// Bit `i`: estimate `k(i+1)` (4 bits).
        free: u8,
    },
}

/// The entries `cv::calibrateCamera` estimates with its model flags: `k1, k2, p1, p2, k3`,
/// then `k4..k6`, `s1..s4`, `tau_x, tau_y`.
const fn opencv_free(rational: bool, thin_prism: bool, tilted: bool) -> u16 {
    let mut free = 0x1f;
    if rational {
        free |= 0xe0;
    }
    if thin_prism {
        free |= 0xf00;
    }
    if tilted {
        free |= 0x3000;
    }
    free
}

/// OpenCV's `distCoeffs` names, in its order.
const OPENCV_NAMES: [&str; 14] =
    ["k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6", "s1", "s2", "s3", "s4", "tau_x", "tau_y"];

impl LensModel {
    /// OpenCV's full model as `cv::calibrateCamera` estimates it with its model flags: `k1, k2,
    /// p1, p2, k3`, and `k4..k6` with `rational` (`CALIB_RATIONAL_MODEL`), `s1..s4` with
    /// `thin_prism` (`CALIB_THIN_PRISM_MODEL`), `tau_x, tau_y` with `tilted`
    /// (`CALIB_TILTED_MODEL`).
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// assert_eq!(LensModel::opencv(true, false, false), LensModel::OpenCv { free: 0xff });
    /// assert_eq!(LensModel::opencv(false, false, false).coefficient_count(), 5);
    /// assert_eq!(LensModel::opencv(false, false, true).coefficient_count(), 14);
    /// ```
    pub const fn opencv(rational: bool, thin_prism: bool, tilted: bool) -> Self {
        LensModel::OpenCv { free: opencv_free(rational, thin_prism, tilted) }
    }

    /// The lens to estimate, as the faces name it: a distortion model, its number of radial
    /// coefficients (the polynomial's terms, the fisheye model's `k`s) and, for Brown-Conrady,
    /// whether `p1, p2` are estimated; each part left `None` is the default lens's
    /// ([`CalibrationOptions::default`]: Zhang's `k1, k2`; the fisheye model's four). Checked
    /// as [`calibrate`] checks it.
    ///
    /// ```
    /// use pose_core::calib::{CalibrationOptions, LensModel};
    /// use pose_core::camera::DistortionModel;
    /// assert_eq!(LensModel::new(None, None, None).unwrap(), CalibrationOptions::<f64>::default().lens);
    /// assert_eq!(LensModel::new(Some(DistortionModel::Polynomial), Some(5), None).unwrap(), LensModel::Polynomial { terms: 5 });
    /// assert_eq!(LensModel::new(Some(DistortionModel::Fisheye), None, None).unwrap(), LensModel::Fisheye { free: 0xf });
    /// assert!(LensModel::new(None, Some(5), None).is_err()); // k1..k3 at most
    /// assert!(LensModel::new(Some(DistortionModel::Polynomial), None, Some(true)).is_err()); // no tangential terms
    /// ```
    pub fn new(
        model: Option<DistortionModel>,
        radial: Option<usize>,
        tangential: Option<bool>,
    ) -> Result<Self> {
        let default = CalibrationOptions::<f64>::default().lens;
        let no_tangential = |m: &'static str| Error::InvalidArgument { what: "lens", reason: m };
        let lens = match model.unwrap_or(default.model()) {
            DistortionModel::Brown => LensModel::BrownConrady {
                radial: radial.unwrap_or(default.radial()),
                tangential: tangential.unwrap_or(default.tangential()),
            },
            DistortionModel::Polynomial if tangential == Some(true) => {
                return Err(no_tangential("the radial polynomial has no tangential terms"))
            }
            DistortionModel::Polynomial => {
                LensModel::Polynomial { terms: radial.unwrap_or(default.radial()) }
            }
            DistortionModel::Fisheye if tangential == Some(true) => {
                return Err(no_tangential("the fisheye model has no tangential terms"))
            }
            DistortionModel::Fisheye => match radial.unwrap_or(4) {
                n @ 0..=4 => LensModel::Fisheye { free: ((1u16 << n) - 1) as u8 },
                _ => return Err(no_tangential("the fisheye model has 4 coefficients (k1..k4)")),
            },
        };
        lens.validate()?;
        Ok(lens)
    }

    /// The distortion model.
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// use pose_core::camera::DistortionModel;
    /// assert_eq!(LensModel::Polynomial { terms: 3 }.model(), DistortionModel::Polynomial);
    /// assert_eq!(LensModel::opencv(true, true, true).model(), DistortionModel::Brown);
    /// ```
    pub const fn model(&self) -> DistortionModel {
        match self {
            LensModel::BrownConrady { .. } | LensModel::OpenCv { .. } => DistortionModel::Brown,
            LensModel::Polynomial { .. } => DistortionModel::Polynomial,
            LensModel::Fisheye { .. } => DistortionModel::Fisheye,
        }
    }

    /// Bit `i` set: entry `i` of the model's coefficient vector is estimated (OpenCV's
    /// `distCoeffs` order for the Brown-Conrady family).
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// // k1, k2, p1, p2: entries 0 to 3; k3 is entry 4.
    /// assert_eq!(LensModel::BrownConrady { radial: 2, tangential: true }.free_coefficients(), 0b1111);
    /// assert_eq!(LensModel::BrownConrady { radial: 3, tangential: false }.free_coefficients(), 0b10011);
    /// ```
    pub const fn free_coefficients(&self) -> u16 {
        match *self {
            LensModel::BrownConrady { radial, tangential } => {
                let r = [0u16, 0b1, 0b11, 0b10011];
                let r = if radial < 4 { r[radial] } else { 0 };
                r | if tangential { 0b1100 } else { 0 }
            }
            LensModel::Polynomial { terms } => {
                if terms >= 16 {
                    u16::MAX
                } else {
                    (1u16 << terms) - 1
                }
            }
            LensModel::OpenCv { free } => free,
            LensModel::Fisheye { free } => free as u16,
        }
    }

    /// The length of the calibrated camera's coefficient vector: OpenCV's 5 for Brown-Conrady,
    /// the shortest of 5, 8, 12, 14 holding every estimated entry for the full model, 4 for the
    /// fisheye model, the polynomial's terms.
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// assert_eq!(LensModel::OpenCv { free: 0b1_0000_0011 }.coefficient_count(), 12); // k1, k2, s1
    /// ```
    pub const fn coefficient_count(&self) -> usize {
        match *self {
            LensModel::BrownConrady { .. } => 5,
            LensModel::Polynomial { terms } => terms,
            LensModel::Fisheye { .. } => 4,
            LensModel::OpenCv { free } => {
                let last = 16 - free.leading_zeros() as usize;
                if last <= 5 {
                    5
                } else if last <= 8 {
                    8
                } else if last <= 12 {
                    12
                } else {
                    14
                }
            }
        }
    }

    /// The names of the coefficient vector's entries (OpenCV's for the Brown-Conrady family).
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// assert_eq!(LensModel::opencv(true, false, false).coefficient_name(5), "k4");
    /// assert_eq!(LensModel::Fisheye { free: 0xf }.coefficient_name(3), "k4");
    /// ```
    pub fn coefficient_name(&self, i: usize) -> &'static str {
        const K: [&str; 8] = ["k1", "k2", "k3", "k4", "k5", "k6", "k7", "k8"];
        match self {
            LensModel::BrownConrady { .. } | LensModel::OpenCv { .. } => OPENCV_NAMES.get(i).copied(),
            _ => K.get(i).copied(),
        }
        .unwrap_or("?")
    }

    /// The radial coefficients estimated (the polynomial's terms, the fisheye model's `k`s).
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// assert_eq!(LensModel::BrownConrady { radial: 3, tangential: true }.radial(), 3);
    /// assert_eq!(LensModel::opencv(true, false, false).radial(), 6);
    /// ```
    pub const fn radial(&self) -> usize {
        match *self {
            LensModel::BrownConrady { radial, .. } => radial,
            LensModel::Polynomial { terms } => terms,
            LensModel::OpenCv { free } => (free & 0b1111_0011).count_ones() as usize,
            LensModel::Fisheye { free } => free.count_ones() as usize,
        }
    }

    /// Whether `p1, p2` are estimated.
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// assert!(!LensModel::Polynomial { terms: 3 }.tangential());
    /// ```
    pub const fn tangential(&self) -> bool {
        match *self {
            LensModel::BrownConrady { tangential, .. } => tangential,
            LensModel::OpenCv { free } => free & 0b1100 != 0,
            _ => false,
        }
    }

    /// Brown-Conrady with at most three radial coefficients, the polynomial with 1 to
    /// [`RadialPolynomial::MAX`] terms, the full model within its 14 entries, the fisheye model
    /// within its 4.
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// assert!(LensModel::Polynomial { terms: 0 }.validate().is_err());
    /// assert!(LensModel::OpenCv { free: 1 << 14 }.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<()> {
        let bad = |reason| Err(Error::InvalidArgument { what: "lens", reason });
        match *self {
            LensModel::BrownConrady { radial, .. } if radial > 3 => bad("at most 3 radial coefficients"),
            LensModel::Polynomial { terms } if terms == 0 || terms > RadialPolynomial::<f64>::MAX => {
                bad("1 to 8 polynomial terms")
            }
            LensModel::OpenCv { free } if free >= 1 << 14 => bad("OpenCV's model has 14 coefficients"),
            LensModel::Fisheye { free } if free >= 1 << 4 => bad("the fisheye model has 4 coefficients"),
            _ => Ok(()),
        }
    }
}

/// Calibration options. Every default lives here.
///
/// ```
/// use pose_core::calib::{CalibrationOptions, LensModel};
/// let o = CalibrationOptions::<f64>::default();
/// assert_eq!(o.lens, LensModel::BrownConrady { radial: 2, tangential: false });
/// assert!(!o.skew && o.initial.is_none() && !o.fix_principal_point && o.fix_aspect_ratio.is_none());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct CalibrationOptions<T> {
    /// The distortion model.
    pub lens: LensModel,
    /// Estimate the skew `s` (Zhang's `gamma`); otherwise it is held (at 0, or at the initial
    /// camera's), as in OpenCV.
    pub skew: bool,
    /// LM iterations at most.
    pub max_iterations: usize,
    /// Stop when the relative decrease of the squared error falls below this.
    pub cost_tolerance: T,
    /// Start from this camera (OpenCV's `CALIB_USE_INTRINSIC_GUESS`): its intrinsics and
    /// distortion are the initial values, and the values of the parameters held. Its
    /// distortion model must be the lens's.
    pub initial: Option<Camera<T>>,
    /// The image size `(width, height)`: where no initial camera is given, a held principal
    /// point sits at its centre `((w - 1) / 2, (h - 1) / 2)`, and the fisheye model starts, as
    /// OpenCV's, from `f = max(w, h) / pi` at the centre. Also the calibrated camera's size.
    pub image_size: Option<(u32, u32)>,
    /// Hold `cx, cy` (`CALIB_FIX_PRINCIPAL_POINT`).
    pub fix_principal_point: bool,
    /// Hold `fx / fy` at this ratio, `fy` estimated (`CALIB_FIX_ASPECT_RATIO`).
    pub fix_aspect_ratio: Option<T>,
    /// Hold `fx, fy` at the initial camera's (`CALIB_FIX_FOCAL_LENGTH`; needs `initial`).
    pub fix_focal_length: bool,
}

impl<T: Real> Default for CalibrationOptions<T> {
    /// Zhang's model without skew: `k1, k2`, no tangential terms; 500 iterations at most,
    /// relative tolerance `eps^(3/4)`; Zhang's closed form as the start; nothing held but the
    /// skew. A well-posed calibration stops on the tolerance within a few dozen iterations; the
    /// bound is for the full model's nearly redundant rational terms, along whose valley LM
    /// creeps (on a 15-view board set 100 iterations end 1.2e-4 px RMS above cv2's default
    /// calibration, 500 within 5e-5).
    fn default() -> Self {
        Self {
            lens: LensModel::BrownConrady { radial: 2, tangential: false },
            skew: false,
            max_iterations: 500,
            cost_tolerance: T::EPS.powf(T::lit(0.75)),
            initial: None,
            image_size: None,
            fix_principal_point: false,
            fix_aspect_ratio: None,
            fix_focal_length: false,
        }
    }
}

/// One view: model points on the plane `Z = 0` and their image points in pixels.
///
/// ```
/// use pose_core::calib::View;
/// use nalgebra::Vector2;
/// let object = [Vector2::new(0.0, 0.0), Vector2::new(0.1, 0.0), Vector2::new(0.0, 0.1), Vector2::new(0.1, 0.1)];
/// let image = [Vector2::new(300.0, 200.0), Vector2::new(380.0, 201.0), Vector2::new(299.0, 281.0), Vector2::new(381.0, 282.0)];
/// let v: View<f64> = View { object: &object, image: &image };
/// assert_eq!(v.object.len(), v.image.len());
/// ```
#[derive(Clone, Copy, Debug)]
pub struct View<'a, T> {
    /// `(X, Y)` on the target.
    pub object: &'a [Vector2<T>],
    /// Pixels.
    pub image: &'a [Vector2<T>],
}

/// The result of a calibration.
///
/// ```
/// use pose_core::calib::{calibrate, CalibrationOptions, View};
/// use pose_core::camera::Intrinsics;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let k = Intrinsics::new(800.0, 780.0, 320.0, 240.0).unwrap();
/// let grid: Vec<Vector2<f64>> = (0..54).map(|i| Vector2::new((i % 9) as f64 * 0.1, (i / 9) as f64 * 0.1)).collect();
/// let poses = [(0.3, 0.1), (-0.2, 0.3), (0.1, -0.35), (-0.3, -0.2)].map(|(a, b)|
///     Se3::new(Rotation::from_rotation_vector(&Vector3::new(a, b, 0.1)).unwrap(), Vector3::new(-0.4, -0.25, 2.0)));
/// let images: Vec<Vec<Vector2<f64>>> = poses.iter().map(|t| grid.iter().map(|g| {
///     let c = t.transform_point(&Vector3::new(g.x, g.y, 0.0));
///     k.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z))
/// }).collect()).collect();
/// let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
/// let c = calibrate(&views, &CalibrationOptions::default()).unwrap();
/// assert_eq!(c.poses.len(), 4); // camera_from_target per view
/// assert!(c.poses[2].rotation.angle_to(&poses[2].rotation) < 1e-8);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration<T> {
    /// The camera (intrinsics and distortion).
    pub camera: Camera<T>,
    /// Per view: `camera_from_target`.
    pub poses: Vec<Se3<T>>,
    /// RMS reprojection error over all points, pixels (OpenCV's definition).
    pub rms_px: T,
    /// Per view, pixels.
    pub per_view_rms_px: Vec<T>,
    /// Standard deviations of `[fx, fy, cx, cy, (skew), k...]` in the order of
    /// [`Calibration::parameter_names`].
    pub std: Vec<T>,
    /// The names of the calibrated parameters.
    pub parameter_names: Vec<&'static str>,
    /// LM iterations.
    pub iterations: usize,
}

/// `v_ij` of Zhang's closed form for homography columns `i`, `j`.
fn vij<T: Real>(h: &Matrix3<T>, i: usize, j: usize) -> [T; 6] {
    let (hi, hj) = (h.column(i), h.column(j));
    [
        hi[0] * hj[0],
        hi[0] * hj[1] + hi[1] * hj[0],
        hi[1] * hj[1],
        hi[2] * hj[0] + hi[0] * hj[2],
        hi[2] * hj[1] + hi[1] * hj[2],
        hi[2] * hj[2],
    ]
}

/// Gauss-Newton on the geometric error of a homography (h33 fixed at 1).
fn refine_homography<T: Real>(h: &Matrix3<T>, obj: &[Vector2<T>], img: &[Vector2<T>]) -> Matrix3<T> {
    if !(h[(2, 2)].abs() > T::EPS) {
        return *h;
    }
    let mut h = h / h[(2, 2)];
    for _ in 0..5 {
        let mut jtj = [[T::zero(); 8]; 8];
        let mut jtr = [T::zero(); 8];
        for (x, p) in obj.iter().zip(img) {
            let w = h[(2, 0)] * x.x + h[(2, 1)] * x.y + T::one();
            if !(w.abs() > T::EPS) {
                return h;
            }
            let u = (h[(0, 0)] * x.x + h[(0, 1)] * x.y + h[(0, 2)]) / w;
            let v = (h[(1, 0)] * x.x + h[(1, 1)] * x.y + h[(1, 2)]) / w;
            let (ex, ey) = (p.x - u, p.y - v);
            let z = T::zero();
            let ju = [x.x / w, x.y / w, T::one() / w, z, z, z, -u * x.x / w, -u * x.y / w];
            let jv = [z, z, z, x.x / w, x.y / w, T::one() / w, -v * x.x / w, -v * x.y / w];
            for a in 0..8 {
                jtr[a] += ju[a] * ex + jv[a] * ey;
                for b in 0..8 {
                    jtj[a][b] += ju[a] * ju[b] + jv[a] * jv[b];
                }
            }
        }
        let Some(l) = crate::linalg::cholesky(&jtj) else { return h };
        let d = crate::linalg::cholesky_solve(&l, &jtr);
        if !all_finite(&d) {
            return h;
        }
        for k in 0..8 {
            h[(k / 3, k % 3)] += d[k];
        }
        // The DLT start is close: stop once the step is at rounding level of the entries.
        if d.iter().zip(h.iter()).all(|(dk, hk)| dk.abs() <= T::EPS.fsqrt() * (T::one() + hk.abs())) {
            return h;
        }
    }
    h
}

/// `K` from `b` (Zhang's appendix B), `b` up to sign.
fn k_from_b<T: Real>(b: &[T; 6], skew: bool) -> Result<Intrinsics<T>> {
    let mut b = *b;
    if b[0] < T::zero() {
        for x in b.iter_mut() {
            *x = -*x;
        }
    }
    let [b11, b12, b22, b13, b23, b33] = b;
    let d = b11 * b22 - b12 * b12;
    let bad =
        Error::Degenerate { reason: "the views do not determine the intrinsics (too few, or all parallel)" };
    if !(d > T::zero() && b11 > T::zero()) {
        return Err(bad);
    }
    let v0 = (b12 * b13 - b11 * b23) / d;
    let lambda = b33 - (b13 * b13 + v0 * (b12 * b13 - b11 * b23)) / b11;
    if !(lambda / b11 > T::zero()) {
        return Err(bad);
    }
    let alpha = (lambda / b11).fsqrt();
    let beta = (lambda * b11 / d).fsqrt();
    let gamma = -b12 * alpha * alpha * beta / lambda;
    let u0 = gamma * v0 / beta - b13 * alpha * alpha / lambda;
    Intrinsics::with_skew(alpha, beta, u0, v0, if skew { gamma } else { T::zero() })
}

/// Zhang's calibration from planar views. See the module docs.
///
/// ```
/// use pose_core::calib::{calibrate, CalibrationOptions, View};
/// use pose_core::camera::Intrinsics;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let k = Intrinsics::new(800.0, 780.0, 320.0, 240.0).unwrap();
/// let grid: Vec<Vector2<f64>> = (0..54).map(|i| Vector2::new((i % 9) as f64 * 0.1, (i / 9) as f64 * 0.1)).collect();
/// let poses = [(0.3, 0.1), (-0.2, 0.3), (0.1, -0.35), (-0.3, -0.2)].map(|(a, b)|
///     Se3::new(Rotation::from_rotation_vector(&Vector3::new(a, b, 0.1)).unwrap(), Vector3::new(-0.4, -0.25, 2.0)));
/// let images: Vec<Vec<Vector2<f64>>> = poses.iter().map(|t| grid.iter().map(|g| {
///     let c = t.transform_point(&Vector3::new(g.x, g.y, 0.0));
///     k.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z))
/// }).collect()).collect();
/// let views: Vec<View<f64>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
/// let c = calibrate(&views, &CalibrationOptions::default()).unwrap();
/// assert!((c.camera.intrinsics.fx - 800.0).abs() < 1e-6 && c.rms_px < 1e-8);
/// ```
pub fn calibrate<T: Real>(views: &[View<'_, T>], opt: &CalibrationOptions<T>) -> Result<Calibration<T>> {
    if views.len() < 2 {
        return Err(Error::TooFewPoints { needed: 2, got: views.len() });
    }
    opt.lens.validate()?;
    if opt.fix_focal_length && opt.initial.is_none() {
        return Err(Error::InvalidArgument {
            what: "fix_focal_length",
            reason: "holds the initial camera's focal lengths: give an initial camera",
        });
    }
    if opt.fix_aspect_ratio.is_some_and(|r| !(r > T::zero() && r.finite())) {
        return Err(Error::InvalidArgument {
            what: "fix_aspect_ratio",
            reason: "must be finite and positive",
        });
    }
    // 1. Homographies.
    let mut hs = Vec::with_capacity(views.len());
    for (i, v) in views.iter().enumerate() {
        if v.object.len() != v.image.len() {
            return Err(Error::BadView { view: i, reason: "object and image points differ in number" });
        }
        if v.object.len() < 4 {
            return Err(Error::BadView { view: i, reason: "fewer than 4 points" });
        }
        if v.object.iter().chain(v.image).any(|p| !all_finite(p.as_slice())) {
            return Err(Error::BadView { view: i, reason: "non-finite coordinates" });
        }
        let h = homography(v.object, v.image).map_err(|_| Error::BadView {
            view: i,
            reason: "no homography (collinear or repeated points)",
        })?;
        hs.push(refine_homography(&h, v.object, v.image));
    }
    // 2-3. The initial intrinsics and poses: from the initial camera, OpenCV's fisheye start,
    //      or Zhang's closed form.
    let (k, coefficients, poses) = match (opt.initial, opt.lens) {
        (Some(cam), lens) => {
            if cam.distortion.model() != lens.model() {
                return Err(Error::InvalidArgument {
                    what: "initial camera",
                    reason: "its distortion model is not the lens model to calibrate",
                });
            }
            let poses = poses_through(views, &cam)?;
            let mut c = [T::zero(); lm::COEFFICIENTS];
            let given = cam.distortion.coefficients();
            let n = given.len().min(c.len());
            c[..n].copy_from_slice(&given[..n]);
            (cam.intrinsics, c, poses)
        }
        (None, LensModel::Fisheye { .. }) => {
            let (w, h) = opt.image_size.ok_or(Error::InvalidArgument {
                what: "image size",
                reason: "the fisheye calibration starts from the image size (or an initial camera)",
            })?;
            let (w, h) = (T::from_count(w as usize), T::from_count(h as usize));
            let f = w.max(h) / T::pi();
            let half = T::lit(0.5);
            let k = Intrinsics::new(f, f, w * half - half, h * half - half)?;
            let cam =
                Camera::new(k, Distortion::Fisheye(crate::camera::Fisheye::from_opencv(&[T::zero(); 4])?));
            (k, [T::zero(); lm::COEFFICIENTS], poses_through(views, &cam)?)
        }
        (None, _) => {
            let mut k = closed_form(views, &hs, opt.skew)?;
            if opt.fix_principal_point {
                let (w, h) = opt.image_size.ok_or(Error::InvalidArgument {
                    what: "image size",
                    reason: "a held principal point sits at the image centre: give the image size (or an initial camera)",
                })?;
                let half = T::lit(0.5);
                k.cx = (T::from_count(w as usize) - T::one()) * half;
                k.cy = (T::from_count(h as usize) - T::one()) * half;
            }
            if let Some(r) = opt.fix_aspect_ratio {
                k.fx = r * k.fy;
            }
            // 3. Extrinsics.
            let kinv = k.inverse_matrix();
            let mut poses = Vec::with_capacity(views.len());
            for (i, h) in hs.iter().enumerate() {
                let p = pose_from_homography(&(kinv * h))
                    .map_err(|_| Error::BadView { view: i, reason: "no pose from its homography" })?;
                poses.push(p);
            }
            // 4. The distortion's linear initial estimate.
            let c = lm::initial_distortion(views, &k, &poses, opt.lens);
            (k, c, poses)
        }
    };
    // 5. LM.
    lm::refine(views, k, coefficients, &poses, opt)
}

/// Zhang's closed form `V b = 0` for `K`. The homographies are preconditioned by the pixel
/// normalization N (centroid to 0, RMS distance to sqrt 2): in raw pixels B's entries span many
/// orders of magnitude (1/f^2 to 1). N K is still upper triangular, so K = N^-1 (N K).
fn closed_form<T: Real>(views: &[View<'_, T>], hs: &[Matrix3<T>], skew: bool) -> Result<Intrinsics<T>> {
    let all = views.iter().flat_map(|v| v.image.iter());
    let norm = crate::linalg::Normalize2::fit_iter(all)?;
    let nmat = norm.matrix();
    let mut qr = StreamingQr::<T, 6>::new();
    for h in hs {
        let hp = nmat * h;
        let hn = hp / hp.norm();
        let v12 = vij(&hn, 0, 1);
        let (v11, v22) = (vij(&hn, 0, 0), vij(&hn, 1, 1));
        qr.add_row(&v12);
        qr.add_row(&core::array::from_fn(|k| v11[k] - v22[k]));
    }
    if views.len() == 2 || !skew {
        // Zero skew (thesis 1.4 for two views): B12 = 0, weighted like the other rows.
        let mut z = [T::zero(); 6];
        z[1] = T::one();
        qr.add_row(&z);
    }
    let (b, ratio) = qr.null_vector()?;
    if ratio <= T::degeneracy_tolerance() {
        return Err(Error::Degenerate {
            reason: "the views are (nearly) parallel: they do not determine the intrinsics",
        });
    }
    let kn = k_from_b(&core::array::from_fn(|i| b[i]), skew)?;
    Intrinsics::from_matrix(&(norm.inverse_matrix() * kn.matrix()))
}

/// Each view's pose through a known camera: the image points undistorted to the normalized
/// plane, the homography from the target to it, the pose from that (`K = I`). Points the start
/// cannot undistort are left out of the homography (the fisheye start `f = max(w, h) / pi`
/// puts an image's corners beyond 90 degrees); four are needed.
fn poses_through<T: Real>(views: &[View<'_, T>], cam: &Camera<T>) -> Result<Vec<Se3<T>>> {
    let mut poses = Vec::with_capacity(views.len());
    for (i, v) in views.iter().enumerate() {
        let pairs: Vec<(Vector2<T>, Vector2<T>)> = v
            .object
            .iter()
            .zip(v.image)
            .filter_map(|(o, p)| cam.unproject(p).ok().map(|x| (*o, x)))
            .collect();
        // Far off axis the plane stretches the start's error (1 / cos^2): where a view has four
        // points within 60 degrees, its homography is theirs alone.
        let near = |x: &Vector2<T>| x.norm_squared() <= T::lit(crate::solve::WIDE_TAN_SQ);
        let pairs: Vec<_> = if pairs.iter().filter(|(_, x)| near(x)).count() >= 4 {
            pairs.into_iter().filter(|(_, x)| near(x)).collect()
        } else {
            pairs
        };
        let (obj, m): (Vec<Vector2<T>>, Vec<Vector2<T>>) = pairs.into_iter().unzip();
        if m.len() < 4 {
            return Err(Error::BadView {
                view: i,
                reason: "fewer than 4 points the initial camera can undistort",
            });
        }
        let h = homography(&obj, &m).map_err(|_| Error::BadView {
            view: i,
            reason: "no homography (collinear or repeated points)",
        })?;
        poses.push(
            pose_from_homography(&h)
                .map_err(|_| Error::BadView { view: i, reason: "no pose from its homography" })?,
        );
    }
    Ok(poses)
}

/// Object points as 3D (on `Z = 0`).
pub(crate) fn lift<T: Real>(x: &Vector2<T>) -> Vector3<T> {
    Vector3::new(x.x, x.y, T::zero())
}
