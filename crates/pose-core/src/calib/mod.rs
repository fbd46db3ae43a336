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

use crate::camera::{BrownConrady, Camera, Distortion, DistortionModel, Intrinsics, RadialPolynomial};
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
}

impl LensModel {
    /// The lens to estimate, as the faces name it: a distortion model, its number of radial
    /// coefficients (the polynomial's terms) and, for Brown-Conrady, whether `p1, p2` are
    /// estimated; each part left `None` is the default lens's ([`CalibrationOptions::default`]:
    /// Zhang's `k1, k2`). Checked as [`calibrate`] checks it.
    ///
    /// ```
    /// use pose_core::calib::{CalibrationOptions, LensModel};
    /// use pose_core::camera::DistortionModel;
    /// assert_eq!(LensModel::new(None, None, None).unwrap(), CalibrationOptions::<f64>::default().lens);
    /// assert_eq!(LensModel::new(Some(DistortionModel::Polynomial), Some(5), None).unwrap(), LensModel::Polynomial { terms: 5 });
    /// assert!(LensModel::new(None, Some(5), None).is_err()); // k1..k3 at most
    /// assert!(LensModel::new(Some(DistortionModel::Polynomial), None, Some(true)).is_err()); // no tangential terms
    /// ```
    pub fn new(
        model: Option<DistortionModel>,
        radial: Option<usize>,
        tangential: Option<bool>,
    ) -> Result<Self> {
        let default = CalibrationOptions::<f64>::default().lens;
        let radial = radial.unwrap_or(default.radial());
        let lens = match model.unwrap_or(default.model()) {
            DistortionModel::Brown => {
                LensModel::BrownConrady { radial, tangential: tangential.unwrap_or(default.tangential()) }
            }
            DistortionModel::Polynomial if tangential == Some(true) => {
                return Err(Error::InvalidArgument {
                    what: "lens",
                    reason: "the radial polynomial has no tangential terms",
                })
            }
            DistortionModel::Polynomial => LensModel::Polynomial { terms: radial },
            DistortionModel::Fisheye => {
                return Err(Error::InvalidArgument {
                    what: "lens",
                    reason: "calibrating the fisheye model is not implemented yet (brown or polynomial)",
                })
            }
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
    /// ```
    pub const fn model(&self) -> DistortionModel {
        match self {
            LensModel::BrownConrady { .. } => DistortionModel::Brown,
            LensModel::Polynomial { .. } => DistortionModel::Polynomial,
        }
    }

    /// The radial coefficients estimated (the polynomial's terms).
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// assert_eq!(LensModel::BrownConrady { radial: 3, tangential: true }.radial(), 3);
    /// ```
    pub const fn radial(&self) -> usize {
        match *self {
            LensModel::BrownConrady { radial, .. } => radial,
            LensModel::Polynomial { terms } => terms,
        }
    }

    /// Whether `p1, p2` are estimated.
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// assert!(!LensModel::Polynomial { terms: 3 }.tangential());
    /// ```
    pub const fn tangential(&self) -> bool {
        matches!(self, LensModel::BrownConrady { tangential: true, .. })
    }

    /// Brown-Conrady with at most three radial coefficients, the polynomial with 1 to
    /// [`RadialPolynomial::MAX`] terms.
    ///
    /// ```
    /// use pose_core::calib::LensModel;
    /// assert!(LensModel::Polynomial { terms: 0 }.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<()> {
        match *self {
            LensModel::BrownConrady { radial, .. } if radial > 3 => {
                Err(Error::InvalidArgument { what: "lens", reason: "at most 3 radial coefficients" })
            }
            LensModel::Polynomial { terms } if terms == 0 || terms > RadialPolynomial::<f64>::MAX => {
                Err(Error::InvalidArgument { what: "lens", reason: "1 to 8 polynomial terms" })
            }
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
/// assert!(!o.skew);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct CalibrationOptions<T> {
    /// The distortion model.
    pub lens: LensModel,
    /// Estimate the skew `s` (Zhang's `gamma`); otherwise it is 0, as in OpenCV.
    pub skew: bool,
    /// LM iterations at most.
    pub max_iterations: usize,
    /// Stop when the relative decrease of the squared error falls below this.
    pub cost_tolerance: T,
}

impl<T: Real> Default for CalibrationOptions<T> {
    /// Zhang's model without skew: `k1, k2`, no tangential terms; 100 iterations, relative
    /// tolerance `eps^(3/4)`.
    fn default() -> Self {
        Self {
            lens: LensModel::BrownConrady { radial: 2, tangential: false },
            skew: false,
            max_iterations: 100,
            cost_tolerance: T::EPS.powf(T::lit(0.75)),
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
    // 2. The closed form V b = 0, on homographies preconditioned by the pixel normalization N
    //    (centroid to 0, RMS distance to sqrt 2): in raw pixels B's entries span many orders
    //    of magnitude (1/f^2 to 1). N K is still upper triangular, so K = N^-1 (N K).
    let all = views.iter().flat_map(|v| v.image.iter());
    let norm = crate::linalg::Normalize2::fit_iter(all)?;
    let nmat = norm.matrix();
    let mut qr = StreamingQr::<T, 6>::new();
    for h in &hs {
        let hp = nmat * h;
        let hn = hp / hp.norm();
        let v12 = vij(&hn, 0, 1);
        let (v11, v22) = (vij(&hn, 0, 0), vij(&hn, 1, 1));
        qr.add_row(&v12);
        qr.add_row(&core::array::from_fn(|k| v11[k] - v22[k]));
    }
    if views.len() == 2 || !opt.skew {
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
    let kn = k_from_b(&core::array::from_fn(|i| b[i]), opt.skew)?;
    let k = Intrinsics::from_matrix(&(norm.inverse_matrix() * kn.matrix()))?;
    // 3. Extrinsics.
    let kinv = k.inverse_matrix();
    let mut poses = Vec::with_capacity(views.len());
    for (i, h) in hs.iter().enumerate() {
        let p = pose_from_homography(&(kinv * h))
            .map_err(|_| Error::BadView { view: i, reason: "no pose from its homography" })?;
        poses.push(p);
    }
    // 4. The distortion's linear initial estimate, 5. LM.
    lm::refine(views, k, &poses, opt)
}

/// The camera of a parameter vector (see `lm::layout`).
pub(crate) fn camera_of<T: Real>(p: &[T], skew: bool, lens: LensModel) -> Result<Camera<T>> {
    let s = if skew { p[4] } else { T::zero() };
    let k = Intrinsics::with_skew(p[0], p[1], p[2], p[3], s)?;
    let d = &p[if skew { 5 } else { 4 }..];
    let distortion = match lens {
        LensModel::BrownConrady { radial, tangential } => {
            let kr = |i: usize| if i < radial { d[i] } else { T::zero() };
            let (p1, p2) = if tangential { (d[radial], d[radial + 1]) } else { (T::zero(), T::zero()) };
            Distortion::BrownConrady(BrownConrady::new(kr(0), kr(1), p1, p2, kr(2))?)
        }
        LensModel::Polynomial { terms } => Distortion::Polynomial(RadialPolynomial::new(&d[..terms])?),
    };
    Ok(Camera::new(k, distortion))
}

/// Object points as 3D (on `Z = 0`).
pub(crate) fn lift<T: Real>(x: &Vector2<T>) -> Vector3<T> {
    Vector3::new(x.x, x.y, T::zero())
}
