//! The pinhole camera (thesis 1.2, patent): intrinsics `K`, lens distortion, device presets.
//!
//! `K = [[fx, s, cx], [0, fy, cy], [0, 0, 1]]` maps normalized image coordinates
//! `m = (X/Z, Y/Z)` of a camera-frame point to pixels, `p = K m`; the patent's normalized
//! point is `m = K^-1 p`. Pixel coordinates follow OpenCV: (0, 0) is the centre of the
//! top-left pixel.
//!
//! With distortion the chain is: camera point -> normalized `m` -> (Brown-Conrady: distort `m`)
//! -> `K` -> (thesis polynomial: distort about the principal point, in pixels) -> pixel.

pub mod colmap;
pub mod distortion;
pub mod fisheye;
pub mod jacobian;
pub mod opencv;
pub mod presets;

pub use distortion::{BrownConrady, Coefficients, Distortion, DistortionModel, RadialPolynomial};
pub use fisheye::Fisheye;
pub use jacobian::{ProjectionJacobian, RvecPose};
pub use opencv::FullOpenCv;

use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};

/// Pinhole intrinsics `fx, fy, cx, cy, skew` in pixels.
///
/// ```
/// use pose_core::camera::Intrinsics;
/// use nalgebra::Vector2;
/// let k = Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap();
/// let p = k.normalized_to_pixel(&Vector2::new(0.1, -0.05));
/// assert_eq!(p, Vector2::new(400.0, 200.0));
/// assert_eq!(k.pixel_to_normalized(&p), Vector2::new(0.1, -0.05));
/// assert!(Intrinsics::new(0.0, 800.0, 320.0, 240.0).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics<T> {
    /// Horizontal focal length, pixels (`dx f` in the thesis).
    pub fx: T,
    /// Vertical focal length, pixels.
    pub fy: T,
    /// Principal point, x.
    pub cx: T,
    /// Principal point, y.
    pub cy: T,
    /// Skew `s` (zero for real sensors; thesis 1.2.2 note).
    pub skew: T,
}

impl<T: Real> Intrinsics<T> {
    /// Zero-skew intrinsics; see [`Intrinsics::with_skew`].
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// let k = Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap();
    /// assert_eq!(k.skew, 0.0);
    /// assert!(Intrinsics::new(0.0_f64, 800.0, 320.0, 240.0).is_err()); // zero focal length
    /// ```
    pub fn new(fx: T, fy: T, cx: T, cy: T) -> Result<Self> {
        Self::with_skew(fx, fy, cx, cy, T::zero())
    }

    /// Validates: every value finite, both focal lengths positive.
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// assert!(Intrinsics::with_skew(800.0, 790.0, 320.0, 240.0, 0.5).is_ok());
    /// assert!(Intrinsics::with_skew(800.0, -790.0, 320.0, 240.0, 0.0).is_err());
    /// assert!(Intrinsics::with_skew(f64::NAN, 790.0, 320.0, 240.0, 0.0).is_err());
    /// ```
    pub fn with_skew(fx: T, fy: T, cx: T, cy: T, skew: T) -> Result<Self> {
        if !all_finite(&[fx, fy, cx, cy, skew]) {
            return Err(Error::NonFinite { what: "camera intrinsics" });
        }
        if fx <= T::zero() || fy <= T::zero() {
            return Err(Error::InvalidArgument {
                what: "focal length",
                reason: "fx and fy must be positive",
            });
        }
        Ok(Self { fx, fy, cx, cy, skew })
    }

    /// From a 3x3 matrix `K`: upper triangular (its zeros zero to rounding) with
    /// `K[2][2] > 0`; a `K` scaled by a constant is divided by `K[2][2]`.
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// use nalgebra::Matrix3;
    /// let k = Matrix3::new(800.0, 0.0, 320.0, 0.0, 810.0, 240.0, 0.0, 0.0, 1.0);
    /// assert_eq!(Intrinsics::from_matrix(&k).unwrap().matrix(), k);
    /// ```
    pub fn from_matrix(k: &Matrix3<T>) -> Result<Self> {
        if !all_finite(k.as_slice()) {
            return Err(Error::NonFinite { what: "camera matrix" });
        }
        let w = k[(2, 2)];
        // The zeros must be zeros (to rounding): K[2][0] = 0.005 would already change the
        // homogeneous scale by 0.5 % per normalized unit.
        let tol = T::lit(16.0) * T::EPS;
        let off_row = k[(2, 0)].abs().max(k[(2, 1)].abs());
        if w <= T::zero() || k[(1, 0)].abs() > tol * k.amax() || off_row > tol * w {
            return Err(Error::InvalidArgument {
                what: "camera matrix",
                reason: "K must be upper triangular [[fx, s, cx], [0, fy, cy], [0, 0, 1]]",
            });
        }
        Self::with_skew(k[(0, 0)] / w, k[(1, 1)] / w, k[(0, 2)] / w, k[(1, 2)] / w, k[(0, 1)] / w)
    }

    /// `K`.
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// let k = Intrinsics::new(800.0_f64, 700.0, 320.0, 240.0).unwrap().matrix();
    /// assert_eq!((k[(0, 0)], k[(1, 1)], k[(0, 2)], k[(2, 2)]), (800.0, 700.0, 320.0, 1.0));
    /// ```
    pub fn matrix(&self) -> Matrix3<T> {
        let (z, o) = (T::zero(), T::one());
        Matrix3::new(self.fx, self.skew, self.cx, z, self.fy, self.cy, z, z, o)
    }

    /// `K^-1`, in closed form.
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// let k = Intrinsics::with_skew(800.0_f64, 700.0, 320.0, 240.0, 2.0).unwrap();
    /// assert!((k.matrix() * k.inverse_matrix() - nalgebra::Matrix3::identity()).amax() < 1e-12);
    /// ```
    pub fn inverse_matrix(&self) -> Matrix3<T> {
        let (z, o) = (T::zero(), T::one());
        let (ifx, ify) = (o / self.fx, o / self.fy);
        let s = -self.skew * ifx * ify;
        Matrix3::new(ifx, s, -self.cx * ifx - self.cy * s, z, ify, -self.cy * ify, z, z, o)
    }

    /// `p = K m` for a normalized point `m`.
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// use nalgebra::Vector2;
    /// let k = Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap();
    /// assert_eq!(k.normalized_to_pixel(&Vector2::new(0.1, -0.05)), Vector2::new(400.0, 200.0));
    /// ```
    #[inline]
    pub fn normalized_to_pixel(&self, m: &Vector2<T>) -> Vector2<T> {
        Vector2::new(self.fx * m.x + self.skew * m.y + self.cx, self.fy * m.y + self.cy)
    }

    /// `m = K^-1 p` for a pixel `p`.
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// use nalgebra::Vector2;
    /// let k = Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap();
    /// assert_eq!(k.pixel_to_normalized(&Vector2::new(400.0, 200.0)), Vector2::new(0.1, -0.05));
    /// ```
    #[inline]
    pub fn pixel_to_normalized(&self, p: &Vector2<T>) -> Vector2<T> {
        // By the reciprocals (as OpenCV's undistortPoints), which a loop over many pixels
        // computes once: two divisions per pixel were half of `normalize_pixels` (1.8 against
        // 0.9 ns per pixel). Within an ulp of the quotients.
        let (ifx, ify) = (T::one() / self.fx, T::one() / self.fy);
        let y = (p.y - self.cy) * ify;
        Vector2::new((p.x - self.cx - self.skew * y) * ifx, y)
    }

    /// Jacobian of [`Intrinsics::normalized_to_pixel`], `[[fx, s], [0, fy]]` (constant).
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// let j = Intrinsics::with_skew(800.0_f64, 700.0, 320.0, 240.0, 2.0).unwrap().jacobian();
    /// assert_eq!((j[(0, 0)], j[(0, 1)], j[(1, 0)], j[(1, 1)]), (800.0, 2.0, 0.0, 700.0));
    /// ```
    pub fn jacobian(&self) -> Matrix2<T> {
        Matrix2::new(self.fx, self.skew, T::zero(), self.fy)
    }

    /// Jacobian of [`Intrinsics::pixel_to_normalized`], the inverse of [`Intrinsics::jacobian`].
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// let k = Intrinsics::with_skew(800.0_f64, 700.0, 320.0, 240.0, 2.0).unwrap();
    /// assert!((k.jacobian() * k.inverse_jacobian() - nalgebra::Matrix2::identity()).amax() < 1e-12);
    /// ```
    pub fn inverse_jacobian(&self) -> Matrix2<T> {
        let (ifx, ify) = (T::one() / self.fx, T::one() / self.fy);
        Matrix2::new(ifx, -self.skew * ifx * ify, T::zero(), ify)
    }

    /// Intrinsics for images scaled by `sx` horizontally and `sy` vertically (thesis 1.5.3:
    /// the parameters "vary as the size varies"): every entry of the first row times `sx`,
    /// of the second times `sy`. This is the thesis' rule (its 480x360 iPad 2 calibration is
    /// the 960x720 one halved). With OpenCV's pixel-centre convention an exact resampling
    /// moves the principal point by `(s - 1)/2` pixels more; see [`Intrinsics::scaled_centers`].
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// let k = Intrinsics::new(1178.28066_f64, 1161.50785, 410.22957, 331.82398).unwrap();
    /// let h = k.scaled(0.5, 0.5).unwrap();
    /// assert!((h.fx - 589.14033).abs() < 1e-9 && (h.cy - 165.91199).abs() < 1e-9);
    /// ```
    pub fn scaled(&self, sx: T, sy: T) -> Result<Self> {
        check_scale(sx, sy)?;
        Self::with_skew(self.fx * sx, self.fy * sy, self.cx * sx, self.cy * sy, self.skew * sx)
    }

    /// Like [`Intrinsics::scaled`] for pixel centres at integer coordinates (OpenCV): the
    /// principal point maps as `c' = (c + 1/2) s - 1/2`.
    ///
    /// ```
    /// use pose_core::camera::Intrinsics;
    /// let k = Intrinsics::new(800.0, 800.0, 319.5, 239.5).unwrap();
    /// let h = k.scaled_centers(0.5, 0.5).unwrap();
    /// assert_eq!((h.cx, h.cy), (159.5, 119.5));
    /// ```
    pub fn scaled_centers(&self, sx: T, sy: T) -> Result<Self> {
        check_scale(sx, sy)?;
        let h = T::lit(0.5);
        Self::with_skew(
            self.fx * sx,
            self.fy * sy,
            (self.cx + h) * sx - h,
            (self.cy + h) * sy - h,
            self.skew * sx,
        )
    }
}

fn check_scale<T: Real>(sx: T, sy: T) -> Result<()> {
    if !(sx.finite() && sy.finite() && sx > T::zero() && sy > T::zero()) {
        return Err(Error::InvalidArgument { what: "scale", reason: "must be finite and positive" });
    }
    Ok(())
}

/// Normalized coordinates `(X/Z, Y/Z)` of a camera-frame point and their Jacobian
/// `[[1/Z, 0, -X/Z^2], [0, 1/Z, -Y/Z^2]]`; an error when `Z <= 0` (reported as point
/// `index`).
///
/// ```
/// use pose_core::camera::project_normalized;
/// use nalgebra::Vector3;
/// let (m, j) = project_normalized(&Vector3::new(1.0, 2.0, 4.0), 0).unwrap();
/// assert_eq!(m.x, 0.25);
/// assert_eq!(j[(0, 2)], -1.0 / 16.0);
/// assert!(project_normalized(&Vector3::new(1.0, 2.0, -4.0), 7).is_err());
/// ```
pub fn project_normalized<T: Real>(p: &Vector3<T>, index: usize) -> Result<(Vector2<T>, Matrix2x3<T>)> {
    if !(p.z > T::zero()) {
        return Err(Error::BehindCamera { index });
    }
    let iz = T::one() / p.z;
    let (x, y) = (p.x * iz, p.y * iz);
    let z = T::zero();
    Ok((Vector2::new(x, y), Matrix2x3::new(iz, z, -x * iz, z, iz, -y * iz)))
}

/// A camera: intrinsics, distortion and (optionally) the image size they were calibrated at.
///
/// ```
/// use pose_core::camera::{Camera, Intrinsics, Distortion, BrownConrady};
/// use nalgebra::{Vector2, Vector3};
/// let cam = Camera::new(
///     Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap(),
///     Distortion::BrownConrady(BrownConrady::new(-0.2, 0.05, 0.0, 0.001, -0.0005).unwrap()),
/// );
/// let px = cam.project(&Vector3::new(0.3, -0.2, 2.0), 0).unwrap();
/// let m = cam.unproject(&px).unwrap();
/// assert!((m - Vector2::new(0.15, -0.1)).norm() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera<T> {
    /// `K`.
    pub intrinsics: Intrinsics<T>,
    /// Lens distortion.
    pub distortion: Distortion<T>,
    /// Image width and height in pixels, when known.
    pub size: Option<(u32, u32)>,
}

impl<T: Real> Camera<T> {
    /// A camera with unknown image size.
    ///
    /// ```
    /// use pose_core::camera::{BrownConrady, Camera, Distortion, Intrinsics};
    /// let k = Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap();
    /// let cam = Camera::new(k, Distortion::BrownConrady(BrownConrady::new(-0.1, 0.01, 0.0, 0.0, 0.0).unwrap()));
    /// assert_eq!(cam.size, None);
    /// ```
    pub fn new(intrinsics: Intrinsics<T>, distortion: Distortion<T>) -> Self {
        Self { intrinsics, distortion, size: None }
    }

    /// A distortion-free camera.
    ///
    /// ```
    /// use pose_core::camera::{Camera, Distortion, Intrinsics};
    /// let cam = Camera::pinhole(Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap());
    /// assert!(matches!(cam.distortion, Distortion::None));
    /// ```
    pub fn pinhole(intrinsics: Intrinsics<T>) -> Self {
        Self::new(intrinsics, Distortion::None)
    }

    /// Pixel of a normalized point (distortion applied).
    ///
    /// ```
    /// use pose_core::camera::{BrownConrady, Camera, Distortion, Intrinsics};
    /// use nalgebra::Vector2;
    /// let k = Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap();
    /// let cam = Camera::new(k, Distortion::BrownConrady(BrownConrady::new(-0.1, 0.0, 0.0, 0.0, 0.0).unwrap()));
    /// // r^2 = 0.01: the point moves in by 0.1 %.
    /// assert!((cam.normalized_to_pixel(&Vector2::new(0.1, 0.0)).x - (320.0 + 80.0 * 0.999)).abs() < 1e-12);
    /// ```
    pub fn normalized_to_pixel(&self, m: &Vector2<T>) -> Vector2<T> {
        let k = &self.intrinsics;
        match &self.distortion {
            Distortion::None => k.normalized_to_pixel(m),
            Distortion::BrownConrady(b) => k.normalized_to_pixel(&b.distort(m)),
            Distortion::FullOpenCv(f) => k.normalized_to_pixel(&f.distort(m)),
            Distortion::Fisheye(f) => k.normalized_to_pixel(&f.distort(m)),
            Distortion::Polynomial(p) => {
                let c = Vector2::new(k.cx, k.cy);
                p.distort(&(k.normalized_to_pixel(m) - c)) + c
            }
        }
    }

    /// Jacobian of [`Camera::normalized_to_pixel`] with respect to the normalized point.
    ///
    /// ```
    /// use pose_core::camera::{BrownConrady, Camera, Distortion, Intrinsics};
    /// use nalgebra::Vector2;
    /// let k = Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap();
    /// let cam = Camera::new(k, Distortion::BrownConrady(BrownConrady::new(-0.1, 0.02, 1e-3, 0.0, 0.0).unwrap()));
    /// let (m, h) = (Vector2::new(0.2, -0.1), 1e-6);
    /// let fd = (cam.normalized_to_pixel(&(m + Vector2::new(h, 0.0))) - cam.normalized_to_pixel(&(m - Vector2::new(h, 0.0)))) / (2.0 * h);
    /// assert!((cam.normalized_to_pixel_jacobian(&m).column(0) - fd).amax() < 1e-6);
    /// ```
    pub fn normalized_to_pixel_jacobian(&self, m: &Vector2<T>) -> Matrix2<T> {
        let k = &self.intrinsics;
        match &self.distortion {
            Distortion::None => k.jacobian(),
            Distortion::BrownConrady(b) => k.jacobian() * b.jacobian(m),
            Distortion::FullOpenCv(f) => k.jacobian() * f.jacobian(m),
            Distortion::Fisheye(f) => k.jacobian() * f.jacobian(m),
            Distortion::Polynomial(p) => {
                let c = Vector2::new(k.cx, k.cy);
                p.jacobian(&(k.normalized_to_pixel(m) - c)) * k.jacobian()
            }
        }
    }

    /// Pixel of a camera-frame point; an error when it is behind the camera.
    ///
    /// ```
    /// use pose_core::camera::{Camera, Intrinsics};
    /// use nalgebra::{Vector2, Vector3};
    /// let cam = Camera::pinhole(Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap());
    /// assert_eq!(cam.project(&Vector3::new(0.5, -0.25, 5.0), 0).unwrap(), Vector2::new(400.0, 200.0));
    /// assert!(cam.project(&Vector3::new(0.0, 0.0, -1.0), 7).is_err()); // behind the camera
    /// ```
    pub fn project(&self, p_cam: &Vector3<T>, index: usize) -> Result<Vector2<T>> {
        let (m, _) = project_normalized(p_cam, index)?;
        let k = &self.intrinsics;
        // One match (the projection of RANSAC's scoring and the acceptance test).
        match &self.distortion {
            Distortion::None => Ok(k.normalized_to_pixel(&m)),
            Distortion::BrownConrady(b) => Ok(k.normalized_to_pixel(&b.distort(&m))),
            Distortion::Fisheye(f) if !f.in_range(&m) => {
                Err(Error::Degenerate { reason: "the point is beyond the fisheye model's valid angle" })
            }
            Distortion::Fisheye(f) => Ok(k.normalized_to_pixel(&f.distort(&m))),
            // The rational denominator can vanish far from the centre.
            Distortion::FullOpenCv(f) => {
                let px = k.normalized_to_pixel(&f.distort(&m));
                if all_finite(px.as_slice()) {
                    Ok(px)
                } else {
                    Err(Error::Degenerate { reason: "the lens model is not defined at this point" })
                }
            }
            Distortion::Polynomial(_) => Ok(self.normalized_to_pixel(&m)),
        }
    }

    /// Normalized coordinates `m` of a pixel (the patent's `m = K^-1 p`, with the distortion
    /// removed iteratively; see [`Distortion`]). An error when the iteration does not reach
    /// [`distortion::pixel_tolerance`] (1e-10 px in f64).
    ///
    /// ```
    /// use pose_core::camera::{BrownConrady, Camera, Distortion, Intrinsics};
    /// use nalgebra::Vector2;
    /// let k = Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap();
    /// let cam = Camera::new(k, Distortion::BrownConrady(BrownConrady::new(-0.1, 0.01, 0.0, 0.0, 0.0).unwrap()));
    /// let m = Vector2::new(0.2, -0.1);
    /// assert!((cam.unproject(&cam.normalized_to_pixel(&m)).unwrap() - m).amax() < 1e-12);
    /// ```
    #[inline]
    pub fn unproject(&self, p: &Vector2<T>) -> Result<Vector2<T>> {
        if !all_finite(p.as_slice()) {
            return Err(Error::NonFinite { what: "image point" });
        }
        let k = &self.intrinsics;
        let tol_px = distortion::pixel_tolerance::<T>();
        match &self.distortion {
            Distortion::None => Ok(k.pixel_to_normalized(p)),
            // Tolerance in normalized units: the pixel tolerance over the larger focal length.
            Distortion::BrownConrady(b) => b.undistort(&k.pixel_to_normalized(p), tol_px / k.fx.max(k.fy)),
            Distortion::FullOpenCv(f) => f.undistort(&k.pixel_to_normalized(p), tol_px / k.fx.max(k.fy)),
            Distortion::Fisheye(f) => f.undistort(&k.pixel_to_normalized(p), tol_px / k.fx.max(k.fy)),
            Distortion::Polynomial(poly) => {
                let c = Vector2::new(k.cx, k.cy);
                Ok(k.pixel_to_normalized(&(poly.undistort(&(p - c), tol_px)? + c)))
            }
        }
    }

    /// Normalized coordinates of a pixel and the Jacobian of [`Camera::unproject`] there: the
    /// inverse of [`Camera::normalized_to_pixel_jacobian`] at the undistorted point. An error
    /// where the lens model folds (singular Jacobian).
    ///
    /// ```
    /// use pose_core::camera::{Camera, Intrinsics};
    /// use nalgebra::Vector2;
    /// let cam = Camera::pinhole(Intrinsics::new(800.0, 400.0, 320.0, 240.0).unwrap());
    /// let (m, j) = cam.unproject_with_jacobian(&Vector2::new(400.0, 200.0)).unwrap();
    /// assert_eq!(m, Vector2::new(0.1, -0.1));
    /// assert_eq!(j[(0, 0)], 1.0 / 800.0);
    /// ```
    pub fn unproject_with_jacobian(&self, p: &Vector2<T>) -> Result<(Vector2<T>, Matrix2<T>)> {
        let m = self.unproject(p)?;
        let j = self
            .normalized_to_pixel_jacobian(&m)
            .try_inverse()
            .ok_or(Error::Degenerate { reason: "the lens model folds the image at this pixel" })?;
        Ok((m, j))
    }

    /// The camera for images scaled by `(sx, sy)` (thesis 1.5.3): intrinsics by
    /// [`Intrinsics::scaled`], the pixel-space polynomial's coefficients rescaled so the lens
    /// is the same, Brown-Conrady unchanged (it works in normalized coordinates).
    ///
    /// ```
    /// use pose_core::camera::{Camera, Intrinsics};
    /// let mut cam = Camera::pinhole(Intrinsics::new(800.0_f64, 800.0, 319.5, 239.5).unwrap());
    /// cam.size = Some((640, 480));
    /// let half = cam.scaled(0.5, 0.5).unwrap();
    /// assert_eq!((half.intrinsics.fx, half.size), (400.0, Some((320, 240))));
    /// ```
    pub fn scaled(&self, sx: T, sy: T) -> Result<Self> {
        let distortion = match &self.distortion {
            Distortion::Polynomial(p) => {
                if (sx - sy).abs() > T::unit_tolerance() * sx {
                    return Err(Error::InvalidArgument {
                        what: "scale",
                        reason: "the radial polynomial needs the same scale on both axes",
                    });
                }
                Distortion::Polynomial(p.rescaled(sx))
            }
            d => *d,
        };
        let size = self.size.map(|(w, h)| {
            ((T::lit(w as f64) * sx).round().to_f64() as u32, (T::lit(h as f64) * sy).round().to_f64() as u32)
        });
        Ok(Self { intrinsics: self.intrinsics.scaled(sx, sy)?, distortion, size })
    }
}
