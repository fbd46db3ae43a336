//! The scalar trait: `f32` and `f64`, with the tolerances that each type can honour.
//!
//! Every tolerance in pose-core is derived here from the type's machine epsilon, so that
//! f32 code never tests against an f64 number such as `1e-12`.

use core::fmt::{Debug, Display};
use nalgebra::RealField;

/// A floating-point scalar: implemented for `f32` and `f64` only.
///
/// ```
/// use pose_core::Real;
/// assert!(f32::EPS > f64::EPS as f32);
/// assert!(<f64 as Real>::taylor_threshold() < <f32 as Real>::taylor_threshold() as f64);
/// ```
pub trait Real: RealField + Copy + Default + Debug + Display + PartialOrd + 'static {
    /// Machine epsilon (the gap between 1 and the next representable number).
    const EPS: Self;
    /// `"f32"` or `"f64"`.
    const NAME: &'static str;

    /// Converts an `f64` constant (a literal, a coefficient) to this type.
    fn lit(x: f64) -> Self;
    /// Converts to `f64` (for reports and errors; never used inside the maths).
    fn to_f64(self) -> f64;
    /// `true` when the value is neither NaN nor infinite.
    fn finite(self) -> bool;

    /// Below this angle the trigonometric coefficients of exp, log and their Jacobians are
    /// evaluated by their Taylor series (kept to the `theta^8` term). `eps^(1/8)`: the first
    /// neglected term is then `O(eps^(5/4))`, far below one ulp, while the closed forms
    /// above it lose at most `eps / theta^2 = eps^(3/4)` relative to cancellation, on
    /// coefficients that are multiplied by `theta^2` (so an absolute error of about `eps`).
    fn taylor_threshold() -> Self {
        Self::EPS.powf(Self::lit(0.125))
    }

    /// How far a user's quaternion norm, axis norm or `R^T R` may be from unit/identity
    /// and still be accepted (then normalised): `eps^(1/3)`, 6e-6 in f64 and 5e-3 in f32.
    /// It accepts values printed with 6 significant digits; it rejects vectors that were
    /// never normalised.
    fn unit_tolerance() -> Self {
        Self::EPS.powf(Self::lit(1.0 / 3.0))
    }

    /// Relative size below which a singular value or a spread counts as zero when deciding
    /// that input is degenerate (coplanar, collinear, a rank-deficient linear system):
    /// `sqrt(eps)`, 1.5e-8 in f64 and 3.5e-4 in f32. A ratio of eigenvalues of a covariance
    /// below it means a thickness below `eps^(1/4)` of the extent.
    fn degeneracy_tolerance() -> Self {
        Self::EPS.sqrt()
    }

    /// Distance of the middle Euler angle from its singular value (+-pi/2 for Tait-Bryan
    /// sequences, 0 or pi for proper Euler sequences) under which a decomposition reports
    /// gimbal lock: scipy's 1e-7 rad in f64, and 16 ulp (1.9e-6) in f32, which cannot
    /// resolve 1e-7 rad near pi/2.
    fn gimbal_tolerance() -> Self;
}

impl Real for f64 {
    const EPS: Self = f64::EPSILON;
    const NAME: &'static str = "f64";
    #[inline(always)]
    fn lit(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn gimbal_tolerance() -> Self {
        1e-7
    }
}

impl Real for f32 {
    const EPS: Self = f32::EPSILON;
    const NAME: &'static str = "f32";
    #[inline(always)]
    fn lit(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn gimbal_tolerance() -> Self {
        16.0 * f32::EPSILON
    }
}

/// `true` when every entry of the slice is finite.
pub(crate) fn all_finite<T: Real>(xs: &[T]) -> bool {
    xs.iter().all(|x| x.finite())
}
