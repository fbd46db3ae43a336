//! The projection's derivatives with respect to the point and to every camera parameter: what
//! a calibration estimates and what `cv::projectPoints` / `cv::fisheye::projectPoints` return
//! as their `jacobian`.
//!
//! For the models on the normalized plane (Brown-Conrady, OpenCV's full model, fisheye) the
//! pixel is `p = K d(m)`, `m = (X/Z, Y/Z)`, so `dp/dfx = (d_x, 0)`, `dp/dfy = (0, d_y)`,
//! `dp/dskew = (d_y, 0)`, `dp/dc = I` and `dp/dk_i = K_2x2 dd/dk_i`. The thesis' polynomial
//! distorts after `K`, about the principal point (thesis 1.3): `p = c + L(|u|) u`,
//! `u = K_2x2 m`, and the chain runs through `u`.

use super::{project_normalized, Camera, Distortion, FullOpenCv};
use crate::rotation::so3::exp_matrix_jacobian;
use crate::{real::all_finite, Error, Real, Result, Rotation};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, SMatrix, Vector2, Vector3};

/// A pixel and its derivatives; see [`Camera::project_jacobian`].
///
/// ```
/// use pose_core::camera::{Camera, Intrinsics};
/// use nalgebra::Vector3;
/// let cam = Camera::pinhole(Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap());
/// let j = cam.project_jacobian(&Vector3::new(0.5, 0.0, 2.0), 0, 0).unwrap();
/// assert_eq!((j.pixel.x, j.point[(0, 0)], j.intrinsics[0].x), (520.0, 400.0, 0.25)); // fx / Z, x / Z
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectionJacobian<T> {
    /// The pixel.
    pub pixel: Vector2<T>,
    /// `d pixel / d p_cam` (2 x 3).
    pub point: Matrix2x3<T>,
    /// `d pixel / d (fx, fy, cx, cy, skew)`, one column each (`skew` is `K`'s `(0, 1)` entry).
    pub intrinsics: [Vector2<T>; 5],
    /// `d pixel / d coefficient`, in the order of the model's coefficient vector (OpenCV's
    /// `distCoeffs` for the Brown-Conrady family, `k1..k4` for the fisheye model, `k1..` for
    /// the polynomial); the first [`ProjectionJacobian::coefficient_count`] are set.
    pub coefficients: [Vector2<T>; 14],
    /// How many coefficient columns are set.
    pub coefficient_count: usize,
}

/// The most coefficient columns of each model: OpenCV's 14 for the Brown-Conrady family (no
/// distortion included), 4 for the fisheye model, the polynomial's 8.
fn max_columns<T: Real>(d: &Distortion<T>) -> usize {
    match d {
        Distortion::Fisheye(_) => 4,
        Distortion::Polynomial(_) => super::RadialPolynomial::<T>::MAX,
        _ => 14,
    }
}

/// Brown-Conrady's coefficient columns: its own five directly (no division, the calibration's
/// hot loop), the full model's beyond.
#[inline]
fn brown_columns<T: Real>(b: &super::BrownConrady<T>, m: &Vector2<T>, out: &mut [Vector2<T>]) {
    if out.len() <= 5 {
        b.coefficient_jacobian(m, out);
    } else {
        FullOpenCv::from(*b).coefficient_jacobian(m, out);
    }
}

impl<T: Real> Camera<T> {
    /// The pixel of a camera-frame point with its derivatives with respect to the point, the
    /// intrinsics and the first `coefficients` distortion coefficients (clipped to the model's
    /// count: 14, 4 for the fisheye model, 8 for the polynomial; the derivative with respect to
    /// a coefficient that is zero is set too, as a calibration estimating it needs). Errors as
    /// [`Camera::project`].
    ///
    /// ```
    /// use pose_core::camera::{Camera, Distortion, DistortionModel, Intrinsics};
    /// use nalgebra::Vector3;
    /// let d = Distortion::from_coefficients(DistortionModel::Brown, &[-0.2_f64, 0.05, 1e-3, 0.0, 0.0, 0.1, 0.0, 0.0]).unwrap();
    /// let cam = Camera::new(Intrinsics::new(800.0, 790.0, 320.0, 240.0).unwrap(), d);
    /// let p = Vector3::new(0.3, -0.2, 2.0);
    /// let j = cam.project_jacobian(&p, 0, 8).unwrap();
    /// assert_eq!(j.pixel, cam.project(&p, 0).unwrap());
    /// // d pixel / d Z by central differences.
    /// let h = 1e-6;
    /// let fd = (cam.project(&(p + Vector3::z() * h), 0).unwrap() - cam.project(&(p - Vector3::z() * h), 0).unwrap()) / (2.0 * h);
    /// assert!((j.point.column(2) - fd).amax() < 1e-6);
    /// assert_eq!(j.coefficient_count, 8);
    /// ```
    pub fn project_jacobian(
        &self,
        p_cam: &Vector3<T>,
        index: usize,
        coefficients: usize,
    ) -> Result<ProjectionJacobian<T>> {
        let n = coefficients.min(max_columns(&self.distortion));
        let mut out = [Vector2::zeros(); 5 + 14];
        let (pixel, point) = self.project_jacobian_into(p_cam, index, &mut out[..5 + n])?;
        let mut cols = [Vector2::zeros(); 14];
        cols[..n].copy_from_slice(&out[5..5 + n]);
        let intrinsics = [out[0], out[1], out[2], out[3], out[4]];
        Ok(ProjectionJacobian { pixel, point, intrinsics, coefficients: cols, coefficient_count: n })
    }

    /// [`Camera::project_jacobian`] with the parameters' columns written to `out`: the five
    /// intrinsics', then as many coefficients' as it holds beyond them (at most the model's
    /// count). The calibration's per-point kernel, inlined into its loop: one buffer that its
    /// parameter list indexes, no result to copy.
    #[inline(always)]
    pub(crate) fn project_jacobian_into(
        &self,
        p_cam: &Vector3<T>,
        index: usize,
        out: &mut [Vector2<T>],
    ) -> Result<(Vector2<T>, Matrix2x3<T>)> {
        let (m, jpi) = project_normalized(p_cam, index)?;
        let k = &self.intrinsics;
        let kj = k.jacobian();
        let (intr, cols) = out.split_at_mut(5);
        let n = cols.len().min(max_columns(&self.distortion));
        let cols = &mut cols[..n];
        let z = T::zero();
        let (e1, e2) = (Vector2::new(T::one(), z), Vector2::new(z, T::one()));
        // The models on the normalized plane: the distorted point and its Jacobian.
        let on_plane = match &self.distortion {
            Distortion::Polynomial(_) => None,
            Distortion::None => {
                brown_columns(&super::BrownConrady::new(z, z, z, z, z)?, &m, cols);
                Some((m, Matrix2::identity()))
            }
            Distortion::BrownConrady(b) => {
                brown_columns(b, &m, cols);
                Some((b.distort(&m), b.jacobian(&m)))
            }
            Distortion::FullOpenCv(f) => {
                f.coefficient_jacobian(&m, cols);
                Some((f.distort(&m), f.jacobian(&m)))
            }
            Distortion::Fisheye(f) => {
                if !f.in_range(&m) {
                    return Err(Error::Degenerate {
                        reason: "the point is beyond the fisheye model's valid angle",
                    });
                }
                cols.copy_from_slice(&f.coefficient_jacobian(&m)[..n]);
                Some((f.distort(&m), f.jacobian(&m)))
            }
        };
        let (pixel, dp_dm) = match (on_plane, &self.distortion) {
            (Some((d, jd)), _) => {
                for c in cols.iter_mut() {
                    *c = kj * *c;
                }
                intr.copy_from_slice(&[e1 * d.x, e2 * d.y, e1, e2, e1 * d.y]);
                (k.normalized_to_pixel(&d), kj * jd)
            }
            (None, Distortion::Polynomial(poly)) => {
                let uo = Vector2::new(k.fx * m.x + k.skew * m.y, k.fy * m.y);
                let jp = poly.jacobian(&uo);
                let r = uo.norm();
                let mut ri = r;
                for c in cols.iter_mut() {
                    *c = uo * ri;
                    ri *= r;
                }
                intr.copy_from_slice(&[jp * (e1 * m.x), jp * (e2 * m.y), e1, e2, jp * (e1 * m.y)]);
                // The pixel by Camera::project's own arithmetic (the same bits).
                (self.normalized_to_pixel(&m), jp * kj)
            }
            // Every model but the polynomial is on the plane.
            (None, _) => {
                intr.copy_from_slice(&[e1 * m.x, e2 * m.y, e1, e2, e1 * m.y]);
                (k.normalized_to_pixel(&m), kj)
            }
        };
        if !all_finite(pixel.as_slice()) {
            return Err(Error::Degenerate { reason: "the lens model is not defined at this point" });
        }
        Ok((pixel, dp_dm * jpi))
    }
}

/// A pose given as OpenCV's `(rvec, tvec)` (`X_cam = R(rvec) X + tvec`) with the derivative of
/// `R` in `rvec`, for the Jacobians of [`RvecPose::opencv_jacobian`].
///
/// ```
/// use pose_core::camera::RvecPose;
/// use nalgebra::Vector3;
/// let p = RvecPose::new(&Vector3::new(0.1_f64, -0.2, 0.3), &Vector3::new(0.0, 0.0, 4.0)).unwrap();
/// assert!((p.transform_point(&Vector3::zeros()) - Vector3::new(0.0, 0.0, 4.0)).norm() < 1e-15);
/// assert!(RvecPose::new(&Vector3::new(f64::NAN, 0.0, 0.0), &Vector3::zeros()).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RvecPose<T> {
    rotation: Matrix3<T>,
    d_rotation: SMatrix<T, 3, 9>,
    translation: Vector3<T>,
}

impl<T: Real> RvecPose<T> {
    /// From a rotation vector and a translation, both finite.
    ///
    /// ```
    /// use pose_core::camera::RvecPose;
    /// use nalgebra::Vector3;
    /// assert!(RvecPose::new(&Vector3::new(0.0_f64, 0.0, 0.0), &Vector3::new(0.0, 0.0, f64::INFINITY)).is_err());
    /// ```
    pub fn new(rvec: &Vector3<T>, tvec: &Vector3<T>) -> Result<Self> {
        if !all_finite(tvec.as_slice()) {
            return Err(Error::NonFinite { what: "tvec" });
        }
        let rotation = *Rotation::from_rotation_vector(rvec)?.matrix();
        Ok(Self { rotation, d_rotation: exp_matrix_jacobian(rvec)?, translation: *tvec })
    }

    /// `R X + t`.
    ///
    /// ```
    /// use pose_core::camera::RvecPose;
    /// use nalgebra::Vector3;
    /// let p = RvecPose::new(&Vector3::new(0.0_f64, 0.0, std::f64::consts::FRAC_PI_2), &Vector3::zeros()).unwrap();
    /// assert!((p.transform_point(&Vector3::x()) - Vector3::y()).norm() < 1e-15);
    /// ```
    pub fn transform_point(&self, x: &Vector3<T>) -> Vector3<T> {
        self.rotation * x + self.translation
    }

    /// The number of Jacobian columns of [`RvecPose::opencv_jacobian`]: `10 + coefficients` for
    /// `cv::projectPoints`, 15 for the fisheye model (`cv::fisheye::projectPoints`).
    ///
    /// ```
    /// use pose_core::camera::{Camera, Distortion, DistortionModel, Intrinsics, RvecPose};
    /// let k = Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap();
    /// assert_eq!(RvecPose::<f64>::opencv_columns(&Camera::pinhole(k), 5), 15);
    /// let fish = Camera::new(k, Distortion::from_coefficients(DistortionModel::Fisheye, &[]).unwrap());
    /// assert_eq!(RvecPose::<f64>::opencv_columns(&fish, 4), 15);
    /// ```
    pub fn opencv_columns(camera: &Camera<T>, coefficients: usize) -> usize {
        match camera.distortion {
            Distortion::Fisheye(_) => 15,
            _ => 10 + coefficients,
        }
    }

    /// The pixel of a world point `x` and its two Jacobian rows in OpenCV's layout, written to
    /// `rows` (`u`'s row, then `v`'s; [`RvecPose::opencv_columns`] values each):
    ///
    /// - `cv::projectPoints` (every model but the fisheye): `rvec (3), tvec (3), fx, fy, cx,
    ///   cy`, then the first `coefficients` of `distCoeffs` (the skew, which OpenCV does not
    ///   model, held fixed);
    /// - `cv::fisheye::projectPoints`: `fx, fy, cx, cy, k1..k4, rvec (3), tvec (3), alpha`,
    ///   with OpenCV's skew `alpha = skew / fx` held fixed for `fx`.
    ///
    /// With `fixed_aspect` (`cv::projectPoints`' nonzero `aspectRatio`, for which the camera's
    /// `fx` is `aspectRatio fy`) `fx` follows `fy`: its column is zero and `fy`'s holds the
    /// whole derivative.
    ///
    /// An error as [`Camera::project`], or [`Error::InvalidArgument`] for `rows` of the wrong
    /// length.
    ///
    /// ```
    /// use pose_core::camera::{Camera, Intrinsics, RvecPose};
    /// use nalgebra::Vector3;
    /// let cam = Camera::pinhole(Intrinsics::new(800.0_f64, 800.0, 320.0, 240.0).unwrap());
    /// let pose = RvecPose::new(&Vector3::zeros(), &Vector3::new(0.0, 0.0, 2.0)).unwrap();
    /// let mut rows = [0.0; 20];
    /// let px = pose.opencv_jacobian(&cam, &Vector3::new(0.2, 0.0, 0.0), 0, 0, false, &mut rows).unwrap();
    /// assert_eq!((px.x, rows[3], rows[6], rows[8]), (400.0, 400.0, 0.1, 1.0)); // du/dtx = fx/Z, du/dfx = x, du/dcx = 1
    /// ```
    pub fn opencv_jacobian(
        &self,
        camera: &Camera<T>,
        x: &Vector3<T>,
        index: usize,
        coefficients: usize,
        fixed_aspect: bool,
        rows: &mut [T],
    ) -> Result<Vector2<T>> {
        let fisheye = matches!(camera.distortion, Distortion::Fisheye(_));
        let cols = Self::opencv_columns(camera, coefficients);
        if rows.len() != 2 * cols {
            return Err(Error::InvalidArgument {
                what: "jacobian",
                reason: "two rows of 10 + coefficients values (15 for the fisheye model)",
            });
        }
        let (du, dv) = rows.split_at_mut(cols);
        if !all_finite(x.as_slice()) {
            return Err(Error::NonFinite { what: "object point" });
        }
        let j = camera.project_jacobian(&self.transform_point(x), index, coefficients)?;
        // d p_cam / d rvec_k = (dR / d rvec_k) X: row k of the 3 x 9 holds dR_ij at 3 i + j.
        let dr = &self.d_rotation;
        let dq: [Vector3<T>; 3] = core::array::from_fn(|kk| {
            Vector3::from_fn(|i, _| (0..3).fold(T::zero(), |a, c| a + dr[(kk, 3 * i + c)] * x[c]))
        });
        let mut put = |col: usize, v: Vector2<T>| {
            du[col] = v.x;
            dv[col] = v.y;
        };
        let (rot, trans, intr, coef) = if fisheye { (8, 11, 0, 4) } else { (0, 3, 6, 10) };
        for kk in 0..3 {
            put(rot + kk, j.point * dq[kk]);
            put(trans + kk, j.point.column(kk).into_owned());
        }
        let ic = &j.intrinsics;
        if fisheye {
            let k = &camera.intrinsics;
            let alpha = k.skew / k.fx;
            // u = fx (x_d + alpha y_d) + cx: at fixed alpha, fx also scales alpha y_d.
            put(intr, ic[0] + ic[4] * alpha);
            put(14, ic[4] * k.fx);
            put(intr + 1, ic[1]);
        } else if fixed_aspect {
            let k = &camera.intrinsics;
            put(intr, Vector2::zeros());
            put(intr + 1, ic[1] + ic[0] * (k.fx / k.fy));
        } else {
            put(intr, ic[0]);
            put(intr + 1, ic[1]);
        }
        put(intr + 2, ic[2]);
        put(intr + 3, ic[3]);
        let nc = if fisheye { 4 } else { coefficients };
        for i in 0..nc {
            put(coef + i, if i < j.coefficient_count { j.coefficients[i] } else { Vector2::zeros() });
        }
        Ok(j.pixel)
    }
}
