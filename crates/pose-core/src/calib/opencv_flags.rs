//! OpenCV's calibration flags (`cv::calibrateCamera`'s and `cv::fisheye::calibrate`'s
//! `CALIB_*`) by name, and the [`CalibrationOptions`] they mean. The flags' numbers differ
//! between OpenCV versions (OpenCV 5 gave the fisheye calls the general numbers), so the faces
//! map a number to its name with the installed OpenCV's table and hand the names here: what
//! each flag does is decided in this one place.

use super::{CalibrationOptions, LensModel};
use crate::camera::{Camera, Distortion, DistortionModel};
use crate::{Error, Real, Result};

/// A set of OpenCV calibration flags; see the module docs.
///
/// ```
/// use pose_core::calib::OpenCvFlags;
/// let mut f = OpenCvFlags::default();
/// f.set("CALIB_RATIONAL_MODEL").unwrap();
/// f.set("CALIB_FIX_K3").unwrap();
/// assert!(f.set("CALIB_FIX_K9").is_err());
/// assert_eq!(f.coefficient_count(), 8);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpenCvFlags {
    bits: u32,
}

/// The flags understood, in bit order of [`OpenCvFlags`] (not OpenCV's numbers).
const NAMES: [&str; 22] = [
    "CALIB_USE_INTRINSIC_GUESS",
    "CALIB_FIX_ASPECT_RATIO",
    "CALIB_FIX_PRINCIPAL_POINT",
    "CALIB_ZERO_TANGENT_DIST",
    "CALIB_FIX_FOCAL_LENGTH",
    "CALIB_FIX_K1",
    "CALIB_FIX_K2",
    "CALIB_FIX_K3",
    "CALIB_FIX_K4",
    "CALIB_FIX_K5",
    "CALIB_FIX_K6",
    "CALIB_RATIONAL_MODEL",
    "CALIB_THIN_PRISM_MODEL",
    "CALIB_FIX_S1_S2_S3_S4",
    "CALIB_TILTED_MODEL",
    "CALIB_FIX_TAUX_TAUY",
    "CALIB_FIX_TANGENT_DIST",
    "CALIB_FIX_SKEW",
    "CALIB_FIX_INTRINSIC",
    // Accepted, without effect: posekit always refines the extrinsics with the intrinsics, by
    // its own Schur-complement LM, and reports the conditioning through the sigmas.
    "CALIB_RECOMPUTE_EXTRINSIC",
    "CALIB_CHECK_COND",
    "CALIB_USE_LU",
];

/// Solver choices of OpenCV's that change nothing here.
const NO_EFFECT: [&str; 2] = ["CALIB_USE_QR", "CALIB_DISABLE_SCHUR_COMPLEMENT"];

impl OpenCvFlags {
    /// Every flag name understood (those with no effect here included).
    ///
    /// ```
    /// use pose_core::calib::OpenCvFlags;
    /// assert!(OpenCvFlags::names().any(|n| n == "CALIB_TILTED_MODEL"));
    /// ```
    pub fn names() -> impl Iterator<Item = &'static str> {
        NAMES.iter().chain(NO_EFFECT.iter()).copied()
    }

    /// Sets a flag by its OpenCV name (`"CALIB_FIX_K1"`); an unknown name, or a flag posekit
    /// does not implement (`CALIB_USE_EXTRINSIC_GUESS`, the stereo flags), is an error naming it.
    ///
    /// ```
    /// use pose_core::calib::OpenCvFlags;
    /// let mut f = OpenCvFlags::default();
    /// assert!(f.set("CALIB_ZERO_TANGENT_DIST").is_ok() && f.has("CALIB_ZERO_TANGENT_DIST"));
    /// assert!(f.set("CALIB_USE_EXTRINSIC_GUESS").is_err());
    /// ```
    pub fn set(&mut self, name: &str) -> Result<()> {
        if NO_EFFECT.contains(&name) {
            return Ok(());
        }
        match NAMES.iter().position(|n| *n == name) {
            Some(i) => {
                self.bits |= 1 << i;
                Ok(())
            }
            None => Err(Error::InvalidArgument {
                what: "flags",
                reason: "a calibration flag posekit does not implement (CALIB_USE_EXTRINSIC_GUESS and the \
                         stereo flags are not; see OpenCvFlags::names)",
            }),
        }
    }

    /// Whether a flag is set.
    ///
    /// ```
    /// use pose_core::calib::OpenCvFlags;
    /// assert!(!OpenCvFlags::default().has("CALIB_FIX_K1"));
    /// ```
    pub fn has(&self, name: &str) -> bool {
        NAMES.iter().position(|n| *n == name).is_some_and(|i| self.bits & (1 << i) != 0)
    }

    /// The length of `cv::calibrateCamera`'s `distCoeffs` for these flags: 14 with the tilted
    /// model, 12 with thin prism, 8 rational, 5 otherwise.
    ///
    /// ```
    /// use pose_core::calib::OpenCvFlags;
    /// assert_eq!(OpenCvFlags::default().coefficient_count(), 5);
    /// ```
    pub fn coefficient_count(&self) -> usize {
        if self.has("CALIB_TILTED_MODEL") {
            14
        } else if self.has("CALIB_THIN_PRISM_MODEL") {
            12
        } else if self.has("CALIB_RATIONAL_MODEL") {
            8
        } else {
            5
        }
    }

    /// The options these flags mean, for `cv::calibrateCamera` (`fisheye = false`: OpenCV's
    /// full model, `k1, k2, p1, p2, k3` and the model flags' terms, no skew) or
    /// `cv::fisheye::calibrate` (`k1..k4` and the skew `alpha`). `given` is the call's
    /// `cameraMatrix` and `distCoeffs`: the start with `CALIB_USE_INTRINSIC_GUESS` (and the
    /// values of the held parameters), the ratio with `CALIB_FIX_ASPECT_RATIO` in any case.
    /// Held coefficients are zero without a guess; `CALIB_ZERO_TANGENT_DIST` holds `p1, p2`
    /// at zero whatever the guess.
    ///
    /// ```
    /// use pose_core::calib::{LensModel, OpenCvFlags};
    /// let mut f = OpenCvFlags::default();
    /// f.set("CALIB_FIX_K3").unwrap();
    /// f.set("CALIB_ZERO_TANGENT_DIST").unwrap();
    /// let o = f.options::<f64>(false, None, (640, 480)).unwrap();
    /// assert_eq!(o.lens, LensModel::OpenCv { free: 0b11 }); // Zhang's k1, k2
    /// assert!(f.options::<f64>(true, None, (640, 480)).is_err()); // the fisheye model has no p1, p2
    /// ```
    pub fn options<T: Real>(
        &self,
        fisheye: bool,
        given: Option<&Camera<T>>,
        image_size: (u32, u32),
    ) -> Result<CalibrationOptions<T>> {
        let mut o = CalibrationOptions::<T> { image_size: Some(image_size), ..Default::default() };
        let need =
            |what: &'static str| Error::InvalidArgument { what, reason: "needs the cameraMatrix given" };
        let intrinsic = self.has("CALIB_FIX_INTRINSIC");
        const FIX_K: [&str; 6] =
            ["CALIB_FIX_K1", "CALIB_FIX_K2", "CALIB_FIX_K3", "CALIB_FIX_K4", "CALIB_FIX_K5", "CALIB_FIX_K6"];
        let k_bit = |i: usize| u16::from(!self.has(FIX_K[i]));
        let tangential = self.has("CALIB_ZERO_TANGENT_DIST") || self.has("CALIB_FIX_TANGENT_DIST");
        if fisheye {
            for n in [
                "CALIB_ZERO_TANGENT_DIST",
                "CALIB_FIX_TANGENT_DIST",
                "CALIB_RATIONAL_MODEL",
                "CALIB_THIN_PRISM_MODEL",
                "CALIB_TILTED_MODEL",
                "CALIB_FIX_ASPECT_RATIO",
                "CALIB_FIX_K5",
                "CALIB_FIX_K6",
                "CALIB_FIX_S1_S2_S3_S4",
                "CALIB_FIX_TAUX_TAUY",
            ] {
                if self.has(n) {
                    return Err(Error::InvalidArgument {
                        what: "flags",
                        reason: "a flag of cv::calibrateCamera's models, not of the fisheye model's",
                    });
                }
            }
            let free = (0..4).fold(0u8, |m, i| m | ((k_bit(i) as u8) << i));
            o.lens = LensModel::Fisheye { free: if intrinsic { 0 } else { free } };
            o.skew = !(intrinsic || self.has("CALIB_FIX_SKEW"));
        } else {
            let mut free = super::opencv_free(
                self.has("CALIB_RATIONAL_MODEL"),
                self.has("CALIB_THIN_PRISM_MODEL"),
                self.has("CALIB_TILTED_MODEL"),
            );
            for (i, bit) in [0, 1, 4, 5, 6, 7].into_iter().enumerate() {
                if k_bit(i) == 0 {
                    free &= !(1 << bit);
                }
            }
            if tangential {
                free &= !0b1100;
            }
            if self.has("CALIB_FIX_S1_S2_S3_S4") {
                free &= !0xf00;
            }
            if self.has("CALIB_FIX_TAUX_TAUY") {
                free &= !0x3000;
            }
            o.lens = LensModel::OpenCv { free: if intrinsic { 0 } else { free } };
        }
        o.fix_principal_point = intrinsic || self.has("CALIB_FIX_PRINCIPAL_POINT");
        o.fix_focal_length = intrinsic || self.has("CALIB_FIX_FOCAL_LENGTH");
        if self.has("CALIB_FIX_ASPECT_RATIO") {
            let k = given.ok_or(need("CALIB_FIX_ASPECT_RATIO"))?.intrinsics;
            o.fix_aspect_ratio = Some(k.fx / k.fy);
        }
        if self.has("CALIB_USE_INTRINSIC_GUESS") || intrinsic {
            let mut cam = *given.ok_or(need("CALIB_USE_INTRINSIC_GUESS"))?;
            let model = if fisheye { DistortionModel::Fisheye } else { DistortionModel::Brown };
            if cam.distortion == Distortion::None || cam.distortion.model() != model {
                if cam.distortion != Distortion::None {
                    return Err(Error::InvalidArgument {
                        what: "distCoeffs",
                        reason: "the guess's coefficients are not of the model being calibrated",
                    });
                }
                cam.distortion = Distortion::from_coefficients(model, &[])?;
            }
            if !fisheye && self.has("CALIB_ZERO_TANGENT_DIST") {
                let mut c = [T::zero(); 14];
                let given = cam.distortion.coefficients();
                c[..given.len()].copy_from_slice(&given);
                c[2] = T::zero();
                c[3] = T::zero();
                cam.distortion = Distortion::from_coefficients(model, &c)?;
            }
            o.initial = Some(cam);
        } else if o.fix_focal_length {
            return Err(need("CALIB_FIX_FOCAL_LENGTH (with CALIB_USE_INTRINSIC_GUESS)"));
        }
        Ok(o)
    }
}
