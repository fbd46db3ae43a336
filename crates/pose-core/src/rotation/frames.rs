//! The two formulations built from the paper's basic matrices (6): (5) and (7).
//!
//! The paper's basic matrices are **frame** (passive) rotations: its
//! `R_x(a) = [[1, 0, 0], [0, cos a, sin a], [0, -sin a, cos a]]` is the transpose of the
//! thesis' active `R_x(a)` (1.7.2), i.e. `Rx_paper(a) = Rx_thesis(-a)`, and likewise for y and z.
//! Consequences, stated once here:
//! - eq. (5), `M = Rx(alpha) Ry(beta) Rz(gamma)` with the paper's matrices, equals
//!   `(Rz(gamma) Ry(beta) Rx(alpha))^T` with the thesis' matrices: the transpose (inverse) of the
//!   thesis' ZYX rotation, `"ZYX"` with angles `(gamma, beta, alpha)`. The paper calls
//!   `(alpha, beta, gamma)` "the Euler angles of the sequence ZYX" in exactly this sense.
//! - eq. (7) as printed, `Rz(phi) Ry(eta) Rz(theta) Ry(eta) Rz(phi)`, repeats `eta` and `phi`
//!   with the same sign on both sides and is not a rotation about `w` (a test shows it). The
//!   text derives it from `w = Rz(phi) Ry(eta) z` (active matrices, which reproduces eq. (4)),
//!   and the rotation about `w` is the conjugation `A Rz(theta) A^T` with `A = Rz(phi) Ry(eta)`:
//!   `Rz(phi) Ry(eta) Rz(theta) Ry(-eta) Rz(-phi)`. That is what [`ZyzyzComposition`] builds;
//!   it equals (3') for the same `(theta, eta, phi)`.

use super::euler::{axis_rotation, Axis, EulerSequence};
use super::so3::Rotation;
use super::{apply_matrix, axis_to_spherical, Formulation, Parametrization};
use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix3, Vector3};

/// The paper's basic frame rotation (6) about an axis: the transpose of the active one.
///
/// ```
/// use pose_core::rotation::euler::axis_rotation;
/// use pose_core::rotation::frames::frame_rotation;
/// use pose_core::Axis;
/// assert_eq!(frame_rotation(Axis::Y, 0.4_f64), axis_rotation(Axis::Y, 0.4_f64).transpose());
/// ```
pub fn frame_rotation<T: Real>(axis: Axis, angle: T) -> Matrix3<T> {
    axis_rotation(axis, -angle)
}

fn check<T: Real>(p: &[T]) -> Result<()> {
    if all_finite(p) {
        Ok(())
    } else {
        Err(Error::NonFinite { what: "rotation parameters" })
    }
}

/// Paper eq. (5): `M = Rx(alpha) Ry(beta) Rz(gamma)` with the paper's frame matrices (6);
/// see the module docs for how it relates to the thesis' ZYX. Gimbal lock at
/// `beta = +-pi/2`, where [`Parametrization::from_rotation`] returns scipy's canonical choice
/// of [`Rotation::to_euler`] (alpha = 0).
///
/// ```
/// use pose_core::rotation::{EulerZyxFrame, Parametrization};
/// use pose_core::{Rotation, EulerSequence};
/// let f = EulerZyxFrame::new(0.1_f64, 0.2, 0.3);
/// let zyx = Rotation::from_euler(EulerSequence::parse("ZYX").unwrap(), [0.3, 0.2, 0.1]).unwrap();
/// assert!((f.matrix() - zyx.matrix().transpose()).norm() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EulerZyxFrame<T> {
    /// Angle of the x factor.
    pub alpha: T,
    /// Angle of the y factor.
    pub beta: T,
    /// Angle of the z factor.
    pub gamma: T,
}

impl<T: Real> EulerZyxFrame<T> {
    /// Builds from `(alpha, beta, gamma)`.
    ///
    /// ```
    /// use pose_core::rotation::{EulerZyxFrame, Parametrization};
    /// let f = EulerZyxFrame::new(0.1_f64, 0.2, 0.3);
    /// assert_eq!(f.params(), [0.1, 0.2, 0.3]);
    /// ```
    pub fn new(alpha: T, beta: T, gamma: T) -> Self {
        Self { alpha, beta, gamma }
    }
}

impl<T: Real> Parametrization<T> for EulerZyxFrame<T> {
    type Params = [T; 3];
    const FORMULATION: Formulation = Formulation::EulerZyxFrame;
    fn from_params(p: [T; 3]) -> Self {
        Self { alpha: p[0], beta: p[1], gamma: p[2] }
    }
    fn params(&self) -> [T; 3] {
        [self.alpha, self.beta, self.gamma]
    }
    fn constraint(&self) -> T {
        T::zero()
    }
    fn normalized(&self) -> Result<Self> {
        check(&self.params())?;
        Ok(*self)
    }
    fn matrix(&self) -> Matrix3<T> {
        frame_rotation(Axis::X, self.alpha)
            * frame_rotation(Axis::Y, self.beta)
            * frame_rotation(Axis::Z, self.gamma)
    }
    fn rotate(&self, p: &Vector3<T>) -> Vector3<T> {
        self.matrix() * p
    }
    fn rotate_cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
        apply_matrix(&self.matrix(), src, dst)
    }
    fn from_rotation(r: &Rotation<T>) -> Self {
        // M5(alpha, beta, gamma) = ZYX(gamma, beta, alpha)^T.
        let zyx = EulerSequence { axes: [Axis::Z, Axis::Y, Axis::X], intrinsic: true };
        let [g, b, a] = r.inverse().to_euler(zyx).solutions[0];
        Self { alpha: a, beta: b, gamma: g }
    }
}

/// Paper eq. (7), corrected (module docs): `Rz(phi) Ry(eta) Rz(theta) Ry(-eta) Rz(-phi)`
/// with active basic matrices, the rotation by `theta` about the spherical axis
/// `(eta, phi)` of eq. (4), built as a product of five basic rotations. Singular on the z
/// axis and at `theta = 0`, like (3').
///
/// ```
/// use pose_core::rotation::{ZyzyzComposition, AxisAngleSpherical, Parametrization};
/// let (t, e, p) = (0.7_f64, 1.1, -2.0);
/// let a = ZyzyzComposition::new(t, e, p).matrix();
/// let b = AxisAngleSpherical::new(t, e, p).matrix();
/// assert!((a - b).norm() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZyzyzComposition<T> {
    /// Angle in radians.
    pub theta: T,
    /// Polar angle of the axis from z.
    pub eta: T,
    /// Azimuth of the axis from x.
    pub phi: T,
}

impl<T: Real> ZyzyzComposition<T> {
    /// Builds from `(theta, eta, phi)`.
    ///
    /// ```
    /// use pose_core::rotation::{Parametrization, ZyzyzComposition};
    /// // theta about the axis with spherical angles (eta, phi); about z, eta = 0.
    /// let f = ZyzyzComposition::new(0.5_f64, 0.0, 0.0);
    /// assert!((f.to_rotation().unwrap().angle() - 0.5).abs() < 1e-15);
    /// ```
    pub fn new(theta: T, eta: T, phi: T) -> Self {
        Self { theta, eta, phi }
    }
}

impl<T: Real> Parametrization<T> for ZyzyzComposition<T> {
    type Params = [T; 3];
    const FORMULATION: Formulation = Formulation::ZyzyzComposition;
    fn from_params(p: [T; 3]) -> Self {
        Self { theta: p[0], eta: p[1], phi: p[2] }
    }
    fn params(&self) -> [T; 3] {
        [self.theta, self.eta, self.phi]
    }
    fn constraint(&self) -> T {
        T::zero()
    }
    fn normalized(&self) -> Result<Self> {
        check(&self.params())?;
        Ok(*self)
    }
    fn matrix(&self) -> Matrix3<T> {
        axis_rotation(Axis::Z, self.phi)
            * axis_rotation(Axis::Y, self.eta)
            * axis_rotation(Axis::Z, self.theta)
            * axis_rotation(Axis::Y, -self.eta)
            * axis_rotation(Axis::Z, -self.phi)
    }
    fn rotate(&self, p: &Vector3<T>) -> Vector3<T> {
        self.matrix() * p
    }
    fn rotate_cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()> {
        apply_matrix(&self.matrix(), src, dst)
    }
    fn from_rotation(r: &Rotation<T>) -> Self {
        let (axis, theta) = r.to_axis_angle();
        let (eta, phi) = axis_to_spherical(&axis);
        Self { theta, eta, phi }
    }
}

/// Eq. (7) exactly as printed, `Rz(phi) Ry(eta) Rz(theta) Ry(eta) Rz(phi)` with the paper's
/// frame matrices. Kept to document (and test) that it is not the rotation the text means.
///
/// ```
/// use pose_core::rotation::frames::eq7_as_printed;
/// use pose_core::rotation::{Parametrization, ZyzyzComposition};
/// // The printed product is a rotation, but not by theta about the axis (eta, phi).
/// let printed = eq7_as_printed(0.5_f64, 0.7, 0.2);
/// let meant = ZyzyzComposition::new(0.5_f64, 0.7, 0.2).matrix();
/// assert!((printed * printed.transpose() - nalgebra::Matrix3::identity()).amax() < 1e-14);
/// assert!((printed - meant).amax() > 0.1);
/// ```
pub fn eq7_as_printed<T: Real>(theta: T, eta: T, phi: T) -> Matrix3<T> {
    frame_rotation(Axis::Z, phi)
        * frame_rotation(Axis::Y, eta)
        * frame_rotation(Axis::Z, theta)
        * frame_rotation(Axis::Y, eta)
        * frame_rotation(Axis::Z, phi)
}
