//! Lens distortion: the thesis' radial polynomial and Brown-Conrady as OpenCV and Zhang use it.
//!
//! Each model distorts (ideal to observed), undistorts by Newton's method with a step-halving
//! line search (converging to [`pixel_tolerance`], 1e-10 px in f64, or returning
//! [`Error::NotConverged`]; OpenCV's `undistortPoints` runs five fixed iterations and does not
//! say whether they sufficed), and gives its Jacobian. A distortion that folds the image (the
//! Jacobian's determinant reaches zero between the observed point and the solution) is
//! reported as [`Error::Degenerate`].

use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix2, Vector2};

/// Newton iterations allowed when undistorting.
pub const MAX_UNDISTORT_ITERATIONS: usize = 50;

/// Undistortion tolerance in pixels: 1e-10 in f64; in f32, where image coordinates up to 2048
/// have an ulp of 2.4e-4, four ulp of 2048 (9.8e-4 px).
///
/// ```
/// use pose_core::camera::distortion::pixel_tolerance;
/// assert_eq!(pixel_tolerance::<f64>(), 1e-10);
/// assert!((pixel_tolerance::<f32>() - 9.8e-4).abs() < 1e-5);
/// ```
pub fn pixel_tolerance<T: Real>() -> T {
    T::lit(1e-10).max(T::lit(4.0 * 2048.0) * T::EPS)
}

/// Points per batch of [`BrownConrady::undistort_radial_lanes`] (a multiple of the vector width
/// of every target: two f64 in SSE2 and NEON, four in AVX2).
pub const LANES: usize = 8;

/// Newton steps of every lane: from the first-order inverse the error squares each step, and
/// four reach 1e-10 px for the radial distortion of real lenses (`k1 = -0.25, k2 = 0.1` at the
/// image's corner takes three; a lane that needs more is solved again on its own).
pub const LANE_STEPS: usize = 4;

/// A lens model.
///
/// ```
/// use pose_core::camera::{BrownConrady, Distortion, RadialPolynomial};
/// let none = Distortion::<f64>::None;
/// let thesis = Distortion::Polynomial(RadialPolynomial::new(&[1e-4_f64, -2e-7]).unwrap());
/// let opencv = Distortion::BrownConrady(BrownConrady::new(-0.1_f64, 0.01, 0.0, 0.0, 0.0).unwrap());
/// assert!(none != thesis && thesis != opencv);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Distortion<T> {
    /// No distortion.
    None,
    /// The thesis' radial polynomial about the principal point, in pixels (thesis 1.3).
    Polynomial(RadialPolynomial<T>),
    /// Brown-Conrady in normalized coordinates (OpenCV, Zhang).
    BrownConrady(BrownConrady<T>),
    /// OpenCV's full model: rational, thin prism, tilted sensor (8, 12 or 14 coefficients).
    FullOpenCv(super::FullOpenCv<T>),
    /// OpenCV's fisheye model (Kannala-Brandt, `cv::fisheye`).
    Fisheye(super::Fisheye<T>),
}

/// The distortion models by name, as the faces take them with a coefficient vector
/// (`Camera(..., dist=..., model=...)` in Python, `--dist-model` and the calibration file's
/// `model` in the CLI).
///
/// ```
/// use pose_core::camera::DistortionModel;
/// assert_eq!(DistortionModel::parse("polynomial").unwrap(), DistortionModel::Polynomial);
/// assert_eq!(DistortionModel::default().name(), "brown");
/// assert_eq!(DistortionModel::parse("fisheye").unwrap(), DistortionModel::Fisheye);
/// assert!(DistortionModel::parse("rational").is_err());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum DistortionModel {
    /// Brown-Conrady, OpenCV's `distCoeffs` order `(k1, k2, p1, p2[, k3])`; the default.
    #[default]
    Brown,
    /// The thesis' radial polynomial `k1, k2, ...` of `L(r)`, in pixels (thesis 1.3).
    Polynomial,
    /// OpenCV's fisheye model, `cv::fisheye`'s `(k1, k2, k3, k4)`.
    Fisheye,
}

impl DistortionModel {
    /// Every model, in the contract's order.
    ///
    /// ```
    /// use pose_core::camera::DistortionModel;
    /// assert!(DistortionModel::ALL.iter().all(|m| DistortionModel::parse(m.name()) == Ok(*m)));
    /// ```
    pub const ALL: [DistortionModel; 3] =
        [DistortionModel::Brown, DistortionModel::Polynomial, DistortionModel::Fisheye];

    /// The contract name: `"brown"` (OpenCV's `distCoeffs`, 4 to 14 values), `"polynomial"` or
    /// `"fisheye"`.
    ///
    /// ```
    /// use pose_core::camera::DistortionModel;
    /// assert_eq!(DistortionModel::Polynomial.name(), "polynomial");
    /// ```
    pub const fn name(self) -> &'static str {
        match self {
            DistortionModel::Brown => "brown",
            DistortionModel::Polynomial => "polynomial",
            DistortionModel::Fisheye => "fisheye",
        }
    }

    /// Parses a contract name; an unknown name is an error, never the default.
    ///
    /// ```
    /// use pose_core::camera::DistortionModel;
    /// assert!(DistortionModel::parse("Brown").is_err());
    /// ```
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL.iter().copied().find(|m| m.name() == name).ok_or(Error::InvalidArgument {
            what: "distortion model",
            reason: "expected \"brown\", \"polynomial\" or \"fisheye\"",
        })
    }
}

impl core::str::FromStr for DistortionModel {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        DistortionModel::parse(s)
    }
}

/// A distortion's coefficient vector, without an allocator (at most [`Coefficients::MAX`]
/// values); dereferences to a slice.
///
/// ```
/// use pose_core::camera::{Distortion, DistortionModel};
/// let d = Distortion::from_coefficients(DistortionModel::Brown, &[-0.2_f64, 0.05, 0.0, 0.0]).unwrap();
/// assert_eq!(&*d.coefficients(), &[-0.2, 0.05, 0.0, 0.0, 0.0]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients<T> {
    v: [T; COEFFICIENTS_MAX],
    n: usize,
}

/// The longest coefficient vector of any model (OpenCV's 14).
const COEFFICIENTS_MAX: usize = 14;

impl<T> Coefficients<T> {
    /// The longest coefficient vector of any model: OpenCV's 14.
    ///
    /// ```
    /// use pose_core::camera::Coefficients;
    /// assert_eq!(Coefficients::<f64>::MAX, 14);
    /// ```
    pub const MAX: usize = COEFFICIENTS_MAX;
}

impl<T> core::ops::Deref for Coefficients<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.v[..self.n]
    }
}

impl<T: Real> Distortion<T> {
    /// The distortion of a model and its coefficient vector (the faces' way in): for `brown`,
    /// OpenCV's `distCoeffs` of 4, 5, 8, 12 or 14 values, [`BrownConrady`] where only `k1, k2,
    /// p1, p2, k3` are nonzero and [`FullOpenCv`](super::FullOpenCv) otherwise; the polynomial
    /// from its `k1, k2, ...`; the fisheye model from `cv::fisheye`'s four (none: the
    /// equidistant lens). For `brown` and `polynomial` an empty or all-zero vector is no
    /// distortion.
    ///
    /// ```
    /// use pose_core::camera::{Distortion, DistortionModel};
    /// assert_eq!(Distortion::<f64>::from_coefficients(DistortionModel::Brown, &[]).unwrap(), Distortion::None);
    /// assert_eq!(Distortion::from_coefficients(DistortionModel::Polynomial, &[1e-4_f64, 0.0, 0.0, 0.0, 0.0]).unwrap().model(), DistortionModel::Polynomial);
    /// assert!(Distortion::from_coefficients(DistortionModel::Brown, &[0.1_f64, 0.0, 0.0]).is_err()); // 3 values
    /// assert!(Distortion::from_coefficients(DistortionModel::Polynomial, &[f64::NAN]).is_err());
    /// // CALIB_RATIONAL_MODEL's eight: the full model.
    /// let r = Distortion::from_coefficients(DistortionModel::Brown, &[0.1_f64, -0.05, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0]).unwrap();
    /// assert!(matches!(r, Distortion::FullOpenCv(_)) && r.coefficients().len() == 8);
    /// assert!(matches!(Distortion::<f64>::from_coefficients(DistortionModel::Fisheye, &[]).unwrap(), Distortion::Fisheye(_)));
    /// ```
    pub fn from_coefficients(model: DistortionModel, coefficients: &[T]) -> Result<Self> {
        let zeros = [T::zero(); 4];
        Ok(match model {
            // Zero coefficients are the equidistant lens, not a pinhole; none are the same.
            DistortionModel::Fisheye => {
                Distortion::Fisheye(super::Fisheye::from_opencv(if coefficients.is_empty() {
                    &zeros[..]
                } else {
                    coefficients
                })?)
            }
            _ if coefficients.iter().all(|c| *c == T::zero()) => Distortion::None,
            // The full model only where a term beyond Brown-Conrady's is nonzero: the same
            // numbers on a shorter path otherwise.
            DistortionModel::Brown => match BrownConrady::from_opencv(coefficients) {
                Ok(b) => Distortion::BrownConrady(b),
                Err(_) => Distortion::FullOpenCv(super::FullOpenCv::from_opencv(coefficients)?),
            },
            DistortionModel::Polynomial => Distortion::Polynomial(RadialPolynomial::new(coefficients)?),
        })
    }

    /// The model's name for the faces (no distortion reports the default, `brown`, with no
    /// coefficients).
    ///
    /// ```
    /// use pose_core::camera::{Distortion, DistortionModel};
    /// assert_eq!(Distortion::<f32>::None.model(), DistortionModel::Brown);
    /// ```
    pub fn model(&self) -> DistortionModel {
        match self {
            Distortion::Polynomial(_) => DistortionModel::Polynomial,
            Distortion::Fisheye(_) => DistortionModel::Fisheye,
            Distortion::None | Distortion::BrownConrady(_) | Distortion::FullOpenCv(_) => {
                DistortionModel::Brown
            }
        }
    }

    /// The coefficient vector that [`Distortion::from_coefficients`] takes back with
    /// [`Distortion::model`]: OpenCV's five for Brown-Conrady, the polynomial's own, none for no
    /// distortion.
    ///
    /// ```
    /// use pose_core::camera::{Distortion, DistortionModel};
    /// let d = Distortion::from_coefficients(DistortionModel::Polynomial, &[1e-4_f64, -2e-7]).unwrap();
    /// assert_eq!(Distortion::from_coefficients(d.model(), &d.coefficients()).unwrap(), d);
    /// assert!(Distortion::<f64>::None.coefficients().is_empty());
    /// ```
    pub fn coefficients(&self) -> Coefficients<T> {
        let mut v = [T::zero(); COEFFICIENTS_MAX];
        let n = match self {
            Distortion::None => 0,
            Distortion::BrownConrady(b) => {
                v[..5].copy_from_slice(&b.to_opencv());
                5
            }
            Distortion::FullOpenCv(f) => {
                let n = f.opencv_len();
                v[..n].copy_from_slice(&f.to_opencv()[..n]);
                n
            }
            Distortion::Fisheye(f) => {
                v[..4].copy_from_slice(&f.to_opencv());
                4
            }
            Distortion::Polynomial(p) => {
                let k = p.coefficients();
                v[..k.len()].copy_from_slice(k);
                k.len()
            }
        };
        Coefficients { v, n }
    }
}

/// The thesis' model (1.3): `p_d = c + L(r) (p - c)` in pixels, `r = |p - c|`,
/// `L(r) = 1 + k1 r + k2 r^2 + ... + kn r^n`, `n <= MAX` coefficients.
///
/// ```
/// use pose_core::camera::RadialPolynomial;
/// use nalgebra::Vector2;
/// let l = RadialPolynomial::new(&[1e-4_f64, -2e-8]).unwrap();
/// let d = l.distort(&Vector2::new(100.0, 0.0)); // r = 100: L = 1 + 0.01 - 0.0002
/// assert!((d.x - 100.98).abs() < 1e-12);
/// assert!((l.undistort(&d, 1e-10).unwrap() - Vector2::new(100.0, 0.0)).norm() < 1e-10);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadialPolynomial<T> {
    k: [T; RadialPolynomial::<f64>::MAX],
    n: usize,
}

impl<T> RadialPolynomial<T> {
    /// Largest number of coefficients.
    pub const MAX: usize = 8;
}

impl<T: Real> RadialPolynomial<T> {
    /// From `k1, k2, ...` (at most [`RadialPolynomial::MAX`], all finite).
    ///
    /// ```
    /// use pose_core::camera::RadialPolynomial;
    /// assert_eq!(RadialPolynomial::new(&[1e-4_f64, -2e-7]).unwrap().coefficients(), &[1e-4, -2e-7]);
    /// assert!(RadialPolynomial::new(&[f64::NAN]).is_err());
    /// assert!(RadialPolynomial::new(&[0.0_f64; 9]).is_err()); // at most 8
    /// ```
    pub fn new(k: &[T]) -> Result<Self> {
        if k.len() > Self::MAX {
            return Err(Error::InvalidArgument {
                what: "radial polynomial",
                reason: "at most 8 coefficients",
            });
        }
        if !all_finite(k) {
            return Err(Error::NonFinite { what: "distortion coefficients" });
        }
        let mut c = [T::zero(); 8];
        c[..k.len()].copy_from_slice(k);
        Ok(Self { k: c, n: k.len() })
    }

    /// The coefficients `k1..kn`.
    ///
    /// ```
    /// use pose_core::camera::RadialPolynomial;
    /// assert_eq!(RadialPolynomial::new(&[0.5_f32]).unwrap().coefficients(), &[0.5]);
    /// ```
    pub fn coefficients(&self) -> &[T] {
        &self.k[..self.n]
    }

    /// `L(r)` and `L'(r)`.
    fn eval(&self, r: T) -> (T, T) {
        let (mut l, mut dl) = (T::zero(), T::zero());
        for i in (0..self.n).rev() {
            // Horner on L(r) - 1 = r (k1 + r (k2 + ...)).
            dl = dl * r + l;
            l = l * r + self.k[i];
        }
        // Now l = k1 + k2 r + ..., dl = d/dr of that.
        (T::one() + l * r, l + dl * r)
    }

    /// Distorts a pixel offset from the principal point.
    ///
    /// ```
    /// use pose_core::camera::RadialPolynomial;
    /// use nalgebra::Vector2;
    /// // L(r) = 1 + 1e-3 r: 100 px from the centre moves to 110 px.
    /// let l = RadialPolynomial::new(&[1e-3_f64]).unwrap();
    /// assert!((l.distort(&Vector2::new(60.0, 80.0)) - Vector2::new(66.0, 88.0)).amax() < 1e-12);
    /// ```
    pub fn distort(&self, u: &Vector2<T>) -> Vector2<T> {
        u * self.eval(u.norm()).0
    }

    /// Jacobian of [`RadialPolynomial::distort`]: `L(r) I + (L'(r)/r) u u^T` (the identity at
    /// `r = 0`).
    ///
    /// ```
    /// use pose_core::camera::RadialPolynomial;
    /// use nalgebra::Vector2;
    /// let l = RadialPolynomial::new(&[1e-3_f64, 1e-6]).unwrap();
    /// let (u, h) = (Vector2::new(60.0, 80.0), 1e-4);
    /// let fd = (l.distort(&(u + Vector2::new(0.0, h))) - l.distort(&(u - Vector2::new(0.0, h)))) / (2.0 * h);
    /// assert!((l.jacobian(&u).column(1) - fd).amax() < 1e-8);
    /// ```
    pub fn jacobian(&self, u: &Vector2<T>) -> Matrix2<T> {
        let r = u.norm();
        let (l, dl) = self.eval(r);
        if r == T::zero() {
            return Matrix2::identity();
        }
        Matrix2::identity() * l + u * u.transpose() * (dl / r)
    }

    /// Undistorts a pixel offset: the radius `rho` solving `rho L(rho) = |d|` by Newton's
    /// method (the direction is unchanged by a radial model).
    ///
    /// ```
    /// use pose_core::camera::RadialPolynomial;
    /// use nalgebra::Vector2;
    /// let l = RadialPolynomial::new(&[1e-3_f64]).unwrap();
    /// assert!((l.undistort(&Vector2::new(66.0, 88.0), 1e-10).unwrap() - Vector2::new(60.0, 80.0)).amax() < 1e-9);
    /// ```
    pub fn undistort(&self, d: &Vector2<T>, tol_px: T) -> Result<Vector2<T>> {
        if !all_finite(d.as_slice()) {
            return Err(Error::NonFinite { what: "image point" });
        }
        let rd = d.norm();
        if rd == T::zero() {
            return Ok(*d);
        }
        let mut rho = rd;
        for _ in 0..MAX_UNDISTORT_ITERATIONS {
            let (l, dl) = self.eval(rho);
            let f = rho * l - rd;
            if f.abs() <= tol_px {
                return Ok(d * (rho / rd));
            }
            let g = l + rho * dl;
            if !(g > T::zero()) {
                return Err(Error::Degenerate {
                    reason: "the radial distortion folds the image (r L(r) is not increasing)",
                });
            }
            let mut step = f / g;
            // Halve the step until the residual decreases and the radius stays positive.
            let mut accepted = false;
            for _ in 0..30 {
                let cand = rho - step;
                if cand > T::zero() && (cand * self.eval(cand).0 - rd).abs() < f.abs() {
                    rho = cand;
                    accepted = true;
                    break;
                }
                step *= T::lit(0.5);
            }
            if !accepted {
                break;
            }
        }
        Err(Error::NotConverged { what: "radial undistortion", iterations: MAX_UNDISTORT_ITERATIONS })
    }

    /// The same lens for images scaled by `s`: `k_i / s^i`.
    ///
    /// ```
    /// use pose_core::camera::RadialPolynomial;
    /// use nalgebra::Vector2;
    /// // The same lens on an image of half the size: offsets halve, k_i doubles per power.
    /// let l = RadialPolynomial::new(&[1e-3_f64, 1e-6]).unwrap();
    /// let half = l.rescaled(0.5);
    /// let u = Vector2::new(60.0, 80.0);
    /// assert!((half.distort(&(u * 0.5)) - l.distort(&u) * 0.5).amax() < 1e-12);
    /// ```
    pub fn rescaled(&self, s: T) -> Self {
        let mut out = *self;
        let mut p = T::one();
        for i in 0..self.n {
            p *= s;
            out.k[i] = self.k[i] / p;
        }
        out
    }
}

/// Brown-Conrady as OpenCV's `projectPoints` evaluates it, in normalized coordinates:
/// `x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2)`,
/// `y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y`.
///
/// ```
/// use pose_core::camera::BrownConrady;
/// use nalgebra::Vector2;
/// // OpenCV's order: k1, k2, p1, p2, k3.
/// let b = BrownConrady::new(-0.25, 0.1, 1e-3, -5e-4, 0.0).unwrap();
/// let x = Vector2::new(0.3, -0.2);
/// let back = b.undistort(&b.distort(&x), 1e-14).unwrap();
/// assert!((back - x).norm() < 1e-14);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrownConrady<T> {
    /// Radial `r^2` coefficient.
    pub k1: T,
    /// Radial `r^4` coefficient.
    pub k2: T,
    /// Radial `r^6` coefficient.
    pub k3: T,
    /// Tangential.
    pub p1: T,
    /// Tangential.
    pub p2: T,
}

impl<T: Real> BrownConrady<T> {
    /// From OpenCV's order `(k1, k2, p1, p2, k3)`; all finite.
    ///
    /// ```
    /// use pose_core::camera::BrownConrady;
    /// let b = BrownConrady::new(-0.1_f64, 0.01, 1e-3, -1e-3, 0.0).unwrap();
    /// assert_eq!(b.k1, -0.1);
    /// assert!(BrownConrady::new(f64::INFINITY, 0.0, 0.0, 0.0, 0.0).is_err());
    /// ```
    pub fn new(k1: T, k2: T, p1: T, p2: T, k3: T) -> Result<Self> {
        if !all_finite(&[k1, k2, p1, p2, k3]) {
            return Err(Error::NonFinite { what: "distortion coefficients" });
        }
        Ok(Self { k1, k2, k3, p1, p2 })
    }

    /// From an OpenCV `distCoeffs` vector of 4 or 5 entries `(k1, k2, p1, p2[, k3])`, or of
    /// 8, 12 or 14 whose extra entries (rational, thin-prism and tilt terms) are all zero.
    ///
    /// ```
    /// use pose_core::camera::BrownConrady;
    /// assert!(BrownConrady::from_opencv(&[-0.2, 0.1, 0.0, 0.0]).is_ok());
    /// assert!(BrownConrady::from_opencv(&[-0.2, 0.1, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0]).is_err());
    /// ```
    pub fn from_opencv(c: &[T]) -> Result<Self> {
        match c.len() {
            4 => Self::new(c[0], c[1], c[2], c[3], T::zero()),
            5 => Self::new(c[0], c[1], c[2], c[3], c[4]),
            8 | 12 | 14 if c[5..].iter().all(|x| *x == T::zero()) => Self::new(c[0], c[1], c[2], c[3], c[4]),
            8 | 12 | 14 => Err(Error::InvalidArgument {
                what: "distortion coefficients",
                reason: "rational (k4-k6), thin-prism and tilt terms are OpenCV's full model (FullOpenCv)",
            }),
            _ => Err(Error::InvalidArgument {
                what: "distortion coefficients",
                reason: "expected 4 or 5 values (k1, k2, p1, p2[, k3])",
            }),
        }
    }

    /// OpenCV's `(k1, k2, p1, p2, k3)`.
    ///
    /// ```
    /// use pose_core::camera::BrownConrady;
    /// let b = BrownConrady::new(-0.1_f64, 0.01, 1e-3, -1e-3, 0.002).unwrap();
    /// assert_eq!(b.to_opencv(), [-0.1, 0.01, 1e-3, -1e-3, 0.002]); // OpenCV's distCoeffs order
    /// ```
    pub fn to_opencv(&self) -> [T; 5] {
        [self.k1, self.k2, self.p1, self.p2, self.k3]
    }

    /// Distorts a normalized point, in OpenCV's order of operations.
    ///
    /// ```
    /// use pose_core::camera::BrownConrady;
    /// use nalgebra::Vector2;
    /// // Radial only, r^2 = 0.25: x (1 + k1 r^2) = 0.5 (1 - 0.025).
    /// let b = BrownConrady::new(-0.1_f64, 0.0, 0.0, 0.0, 0.0).unwrap();
    /// assert!((b.distort(&Vector2::new(0.5, 0.0)) - Vector2::new(0.4875, 0.0)).amax() < 1e-15);
    /// ```
    #[inline]
    pub fn distort(&self, m: &Vector2<T>) -> Vector2<T> {
        let (x, y) = (m.x, m.y);
        let two = T::lit(2.0);
        let r2 = x * x + y * y;
        let r4 = r2 * r2;
        let r6 = r4 * r2;
        let a1 = two * x * y;
        let a2 = r2 + two * x * x;
        let a3 = r2 + two * y * y;
        let cdist = T::one() + self.k1 * r2 + self.k2 * r4 + self.k3 * r6;
        Vector2::new(x * cdist + self.p1 * a1 + self.p2 * a2, y * cdist + self.p1 * a3 + self.p2 * a1)
    }

    /// Jacobian of [`BrownConrady::distort`] with respect to the normalized point.
    ///
    /// ```
    /// use pose_core::camera::BrownConrady;
    /// use nalgebra::Vector2;
    /// let b = BrownConrady::new(-0.1_f64, 0.01, 1e-3, -1e-3, 0.0).unwrap();
    /// let (m, h) = (Vector2::new(0.3, -0.2), 1e-6);
    /// let fd = (b.distort(&(m + Vector2::new(h, 0.0))) - b.distort(&(m - Vector2::new(h, 0.0)))) / (2.0 * h);
    /// assert!((b.jacobian(&m).column(0) - fd).amax() < 1e-9);
    /// ```
    pub fn jacobian(&self, m: &Vector2<T>) -> Matrix2<T> {
        let (x, y) = (m.x, m.y);
        let two = T::lit(2.0);
        let r2 = x * x + y * y;
        let radial = T::one() + r2 * (self.k1 + r2 * (self.k2 + r2 * self.k3));
        let dr = self.k1 + r2 * (two * self.k2 + T::lit(3.0) * r2 * self.k3);
        let xy = two * x * y * dr + two * self.p1 * x + two * self.p2 * y;
        Matrix2::new(
            radial + two * x * x * dr + two * self.p1 * y + T::lit(6.0) * self.p2 * x,
            xy,
            xy,
            radial + two * y * y * dr + T::lit(6.0) * self.p1 * y + two * self.p2 * x,
        )
    }

    /// The derivatives of [`BrownConrady::distort`] at `m` with respect to the first
    /// `out.len()` (at most 5) of OpenCV's `(k1, k2, p1, p2, k3)`; they do not depend on the
    /// coefficients. Beyond five, [`FullOpenCv::coefficient_jacobian`](super::FullOpenCv::coefficient_jacobian)
    /// of the same lens.
    ///
    /// ```
    /// use pose_core::camera::BrownConrady;
    /// use nalgebra::Vector2;
    /// let b = BrownConrady::new(-0.2_f64, 0.05, 1e-3, -2e-3, 0.01).unwrap();
    /// let mut cols = [Vector2::zeros(); 5];
    /// b.coefficient_jacobian(&Vector2::new(0.5, 0.0), &mut cols);
    /// assert_eq!(cols[0], Vector2::new(0.125, 0.0)); // x r^2
    /// assert_eq!(cols[3], Vector2::new(0.75, 0.0)); // r^2 + 2 x^2
    /// ```
    #[inline]
    pub fn coefficient_jacobian(&self, m: &Vector2<T>, out: &mut [Vector2<T>]) {
        let (x, y) = (m.x, m.y);
        let two = T::lit(2.0);
        let r2 = x * x + y * y;
        let mut rk = r2;
        let xy2 = two * x * y;
        for (i, o) in out.iter_mut().enumerate().take(5) {
            *o = match i {
                2 => Vector2::new(xy2, r2 + two * y * y),
                3 => Vector2::new(r2 + two * x * x, xy2),
                _ => {
                    let c = Vector2::new(x * rk, y * rk);
                    rk *= r2;
                    c
                }
            };
        }
    }

    /// [`BrownConrady::undistort`] of normalized points without tangential terms, [`LANES`]
    /// at a time, into `out` (`d.len()` of them): Newton on the radius (`rho L(rho^2) = |d|`)
    /// from the first-order inverse, a fixed [`LANE_STEPS`] steps in every lane without
    /// branches (the compiler runs the lanes side by side), then each lane checked: residual
    /// within `tol`, on the increasing branch of `rho L` (no fold), finite. A lane that fails
    /// any of it is solved again by [`BrownConrady::undistort`], whose step halving and errors
    /// are the reference; so the results are its to within `tol`. Used by the pixel path where
    /// `p1 = p2 = 0` (`solve::normalize_pixels`).
    ///
    /// ```
    /// use pose_core::camera::BrownConrady;
    /// use nalgebra::Vector2;
    /// let b = BrownConrady::new(-0.25_f64, 0.1, 0.0, 0.0, 0.0).unwrap();
    /// let m: Vec<_> = (0..9).map(|i| Vector2::new(0.1 * i as f64 - 0.4, 0.05 * i as f64)).collect();
    /// let d: Vec<_> = m.iter().map(|x| b.distort(x)).collect();
    /// let mut out = vec![Vector2::zeros(); 9];
    /// b.undistort_radial_lanes(&d, 1e-14, &mut out).unwrap();
    /// assert!(m.iter().zip(&out).all(|(a, c)| (a - c).amax() < 1e-13));
    /// ```
    pub fn undistort_radial_lanes(&self, d: &[Vector2<T>], tol: T, out: &mut [Vector2<T>]) -> Result<()> {
        // In AVX2 where the CPU has it (crate::wide; the same bits).
        crate::wide::run(|| self.radial_lanes(d, tol, out))
    }

    #[cfg_attr(not(target_arch = "arm"), inline(always))]
    pub(crate) fn radial_lanes(&self, d: &[Vector2<T>], tol: T, out: &mut [Vector2<T>]) -> Result<()> {
        if out.len() != d.len() || self.p1 != T::zero() || self.p2 != T::zero() {
            return Err(Error::InvalidArgument {
                what: "undistort_radial_lanes",
                reason: "as many outputs as points, and no tangential terms",
            });
        }
        let (two, three) = (T::lit(2.0), T::lit(3.0));
        let (k1, k2, k3) = (self.k1, self.k2, self.k3);
        let mut chunks = d.chunks_exact(LANES);
        let mut outs = out.chunks_exact_mut(LANES);
        for (c, o) in (&mut chunks).zip(&mut outs) {
            let rd: [T; LANES] = core::array::from_fn(|l| c[l].norm());
            let mut rho: [T; LANES] = core::array::from_fn(|l| {
                let u = rd[l] * rd[l];
                rd[l] / (T::one() + u * (k1 + u * (k2 + u * k3)))
            });
            for _ in 0..LANE_STEPS {
                for l in 0..LANES {
                    let u = rho[l] * rho[l];
                    let lv = T::one() + u * (k1 + u * (k2 + u * k3));
                    let dl = k1 + u * (two * k2 + three * u * k3);
                    rho[l] -= (rho[l] * lv - rd[l]) / (lv + two * u * dl);
                }
            }
            for l in 0..LANES {
                let u = rho[l] * rho[l];
                let lv = T::one() + u * (k1 + u * (k2 + u * k3));
                let g = lv + two * u * (k1 + u * (two * k2 + three * u * k3));
                let res = rho[l] * lv - rd[l];
                o[l] = if rd[l] == T::zero() {
                    c[l]
                } else if res.abs() <= tol
                    && lv > T::zero()
                    && g > T::EPS
                    && rho[l] > T::zero()
                    && rho[l].finite()
                {
                    c[l] * (rho[l] / rd[l])
                } else {
                    self.undistort(&c[l], tol)?
                };
            }
        }
        for (c, o) in chunks.remainder().iter().zip(outs.into_remainder()) {
            *o = self.undistort(c, tol)?;
        }
        Ok(())
    }

    /// `1 + k1 r^2 + k2 r^4 + k3 r^6` at `r^2 = u`, and its derivative in `u`.
    #[inline]
    fn radial(&self, u: T) -> (T, T) {
        let l = T::one() + u * (self.k1 + u * (self.k2 + u * self.k3));
        let dl = self.k1 + u * (T::lit(2.0) * self.k2 + T::lit(3.0) * u * self.k3);
        (l, dl)
    }

    /// Undistorts a normalized point to `tol` (normalized units) by Newton's method with step
    /// halving, started at `d / L(|d|^2)`, the radial part's first-order inverse. Without
    /// tangential terms the distortion only scales the radius, and Newton runs on the radius
    /// alone (`rho L(rho^2) = |d|`). At N = 1000 the 2D iteration from `d` was a third
    /// of a solve through the lens (465 instructions a point, callgrind).
    ///
    /// ```
    /// use pose_core::camera::BrownConrady;
    /// use nalgebra::Vector2;
    /// let b = BrownConrady::new(-0.1_f64, 0.01, 1e-3, -1e-3, 0.0).unwrap();
    /// let m = Vector2::new(0.3, -0.2);
    /// assert!((b.undistort(&b.distort(&m), 1e-12).unwrap() - m).amax() < 1e-11);
    /// let radial = BrownConrady::new(-0.25_f64, 0.1, 0.0, 0.0, 0.0).unwrap();
    /// assert!((radial.undistort(&radial.distort(&m), 1e-14).unwrap() - m).amax() < 1e-14);
    /// ```
    pub fn undistort(&self, d: &Vector2<T>, tol: T) -> Result<Vector2<T>> {
        if !all_finite(d.as_slice()) {
            return Err(Error::NonFinite { what: "image point" });
        }
        let folds = Error::Degenerate {
            reason: "the lens distortion folds the image here (its Jacobian is singular)",
        };
        let (l0, _) = self.radial(d.norm_squared());
        let first = if l0 > T::zero() && l0.finite() { T::one() / l0 } else { T::one() };
        if self.p1 == T::zero() && self.p2 == T::zero() {
            let rd = d.norm();
            if rd == T::zero() {
                return Ok(*d);
            }
            // Each candidate's L and L' in one evaluation: the accepted one's derivative is the
            // next step's (evaluating it again was half of the undistortion).
            let mut rho = rd * first;
            let (mut l, mut dl) = self.radial(rho * rho);
            let mut res = rho * l - rd;
            for _ in 0..MAX_UNDISTORT_ITERATIONS {
                if res.abs() <= tol {
                    return Ok(d * (rho / rd));
                }
                // d(rho L)/d rho; the 2D Jacobian's determinant is L times it.
                let g = l + T::lit(2.0) * (rho * rho) * dl;
                if !(l * g > T::EPS) {
                    return Err(folds);
                }
                let mut step = res / g;
                let mut accepted = false;
                for _ in 0..30 {
                    let cand = rho - step;
                    if cand > T::zero() {
                        let (lc, dlc) = self.radial(cand * cand);
                        let r = cand * lc - rd;
                        if r.abs() < res.abs() {
                            (rho, res, l, dl) = (cand, r, lc, dlc);
                            accepted = true;
                            break;
                        }
                    }
                    step *= T::lit(0.5);
                }
                if !accepted {
                    break;
                }
            }
            if res.abs() <= tol {
                return Ok(d * (rho / rd));
            }
            return Err(Error::NotConverged {
                what: "Brown-Conrady undistortion",
                iterations: MAX_UNDISTORT_ITERATIONS,
            });
        }
        newton_2d(
            d * first,
            d,
            tol,
            |x| (self.distort(x), ()),
            |x, _| self.jacobian(x),
            folds,
            "Brown-Conrady undistortion",
        )
    }
}

/// Solves `f(x) = target` to `tol` (the largest residual coordinate) by Newton's method with the
/// Jacobian `jac` and step halving from `x0`: the 2D undistortion of every lens model that has
/// tangential or prism terms. `folds` where the Jacobian's determinant is not positive or the
/// residual is not finite; [`Error::NotConverged`] naming `what` otherwise.
pub(crate) fn newton_2d<T: Real, S: Copy>(
    x0: Vector2<T>,
    target: &Vector2<T>,
    tol: T,
    f: impl Fn(&Vector2<T>) -> (Vector2<T>, S),
    jac: impl Fn(&Vector2<T>, &S) -> Matrix2<T>,
    folds: Error,
    what: &'static str,
) -> Result<Vector2<T>> {
    let mut x = x0;
    // `f` also returns what the Jacobian at the same point reuses (the full model's radial
    // ratio and its derivative: evaluating them again per iteration was a third of its
    // undistortion).
    let (v, mut state) = f(&x);
    let mut res = v - target;
    for _ in 0..MAX_UNDISTORT_ITERATIONS {
        if !all_finite(res.as_slice()) {
            return Err(folds);
        }
        if res.amax() <= tol {
            return Ok(x);
        }
        let j = jac(&x, &state);
        let det = j.determinant();
        if !(det > T::EPS) {
            return Err(folds);
        }
        let mut step = Matrix2::new(j[(1, 1)], -j[(0, 1)], -j[(1, 0)], j[(0, 0)]) * res / det;
        let n0 = res.norm_squared();
        let mut accepted = false;
        for _ in 0..30 {
            let cand = x - step;
            let (v, s) = f(&cand);
            let r = v - target;
            if r.norm_squared() < n0 {
                x = cand;
                res = r;
                state = s;
                accepted = true;
                break;
            }
            step *= T::lit(0.5);
        }
        if !accepted {
            // No decrease is possible in floating point: converged as far as it can be.
            break;
        }
    }
    if res.amax() <= tol {
        return Ok(x);
    }
    Err(Error::NotConverged { what, iterations: MAX_UNDISTORT_ITERATIONS })
}
