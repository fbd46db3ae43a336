//! Rotations: SO(3), unit quaternions, Euler angles, and the ten formulations that
//! Bergamini & Kamlofsky compare ("Parametrizaciones de movimientos rigidos en 3D para
//! vision artificial", the seed `001_fde3c592847c96d9.txt`), each as its own type.
//!
//! | eq. | type | parameters | feasible set |
//! |---|---|---|---|
//! | (3) | [`AxisAngle`] | `(theta, x, y, z)` | `|(x, y, z)| = 1` |
//! | (3') | [`AxisAngleSpherical`] | `(theta, eta, phi)` | R^3 |
//! | (5) | [`EulerZyxFrame`] | `(alpha, beta, gamma)` | R^3 |
//! | (7) | [`ZyzyzComposition`] | `(theta, eta, phi)` | R^3 |
//! | (10.8) | [`QuatComponents`] | `(a, x, y, z)` | `|q| = 1` |
//! | (10.9) | [`QuatScalarVector`] | `(a, v)` | `|q| = 1` |
//! | (11) | [`QuatMatrix`] | `(a, x, y, z)` | `|q| = 1` |
//! | (12) | [`Rodrigues`] | `(theta, w)` | `|w| = 1` |
//! | (12') | [`RodriguesSpherical`] | `(theta, eta, phi)` | R^3 |
//! | (13) | [`RotationVector`] | `(X, Y, Z)` | R^3 |
//!
//! Each type turns points with its own formula, because the paper's experiment 1 measures
//! exactly the difference between formulas: the matrix formulations (3), (3'), (5), (7) and
//! (11) build their matrix once by their own expression and multiply; the others evaluate
//! their per-point expression ((10.8) and (10.9) two quaternion products each, (12), (12')
//! and (13) the Rodrigues formula). Spherical axes use paper eq. (4),
//! `w = (cos phi sin eta, sin phi sin eta, cos eta)`.
//!
//! `from_params` does not validate: optimisers (the paper's BFGS with penalties) evaluate the
//! formulas off the feasible set, where the constrained formulations are no rotation at all.
//! [`Parametrization::to_rotation`] projects onto the feasible set first.

pub mod axis_angle;
pub mod euler;
pub mod frames;
pub mod interp;
pub mod mean;
pub mod quat_forms;
pub mod quaternion;
pub mod so3;
#[cfg(feature = "alloc")]
pub mod spline;

pub use axis_angle::{AxisAngle, AxisAngleSpherical, Rodrigues, RodriguesSpherical, RotationVector};
pub use frames::{EulerZyxFrame, ZyzyzComposition};
pub use quat_forms::{QuatComponents, QuatMatrix, QuatScalarVector};

use crate::{real::all_finite, Error, Real, Result};
use nalgebra::{Matrix3, Vector3};
use so3::Rotation;

/// The feasible set `Lambda` of a formulation (paper table 1).
///
/// ```
/// use pose_core::rotation::FeasibleSet;
/// use pose_core::Formulation;
/// assert_eq!(Formulation::QuatMatrix.feasible_set(), FeasibleSet::UnitQuaternion);
/// assert_eq!(Formulation::RotationVector.feasible_set(), FeasibleSet::Free);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeasibleSet {
    /// All of R^3.
    Free,
    /// The axis part must have unit norm.
    UnitAxis,
    /// The quaternion must have unit norm.
    UnitQuaternion,
}

/// What every formulation offers, so that benchmarks, experiments and optimisers treat them
/// alike.
///
/// ```
/// use pose_core::rotation::{Parametrization, Rodrigues};
/// use pose_core::Rotation;
/// use nalgebra::Vector3;
/// let r = Rotation::from_rotation_vector(&Vector3::new(0.2_f64, -0.1, 0.4)).unwrap();
/// let f = Rodrigues::from_rotation(&r);
/// let p = Vector3::new(1.0, 2.0, 3.0);
/// assert!((f.rotate(&p) - r * p).norm() < 1e-14);
/// ```
pub trait Parametrization<T: Real>: Copy + core::fmt::Debug {
    /// The parameter vector (3 or 4 numbers, paper table 1).
    type Params: Copy + AsRef<[T]> + AsMut<[T]> + core::fmt::Debug;
    /// Which formulation of the paper this is.
    const FORMULATION: Formulation;

    /// Wraps parameters without validating them (see the module docs).
    ///
    /// ```
    /// use pose_core::rotation::{Parametrization, QuatMatrix};
    /// // Off the feasible set on purpose (an optimiser's trial point): no check.
    /// let f = QuatMatrix::<f64>::from_params([2.0, 0.0, 0.0, 0.0]);
    /// assert_eq!(f.constraint(), 3.0);
    /// ```
    fn from_params(p: Self::Params) -> Self;
    /// The parameters.
    ///
    /// ```
    /// use pose_core::rotation::{Parametrization, RotationVector};
    /// use pose_core::Rotation;
    /// let r = Rotation::from_rotation_vector(&nalgebra::Vector3::new(0.1_f64, 0.2, 0.3)).unwrap();
    /// assert!((RotationVector::from_rotation(&r).params()[2] - 0.3).abs() < 1e-15);
    /// ```
    fn params(&self) -> Self::Params;
    /// The equality constraint `g = 0` of the feasible set: `|axis|^2 - 1`,
    /// `|q|^2 - 1`, or 0 for the free formulations. The paper's experiment 3 penalises it.
    ///
    /// ```
    /// use pose_core::rotation::{AxisAngle, Parametrization};
    /// assert_eq!(AxisAngle::<f64>::from_params([0.5, 0.0, 0.0, 2.0]).constraint(), 3.0); // |axis|^2 - 1
    /// ```
    fn constraint(&self) -> T;
    /// The same rotation with its parameters moved onto the feasible set (axis or quaternion
    /// normalised). An error when they are not finite or the axis/quaternion is zero.
    ///
    /// ```
    /// use pose_core::rotation::{Parametrization, QuatComponents};
    /// let f = QuatComponents::<f64>::from_params([2.0, 0.0, 0.0, 0.0]).normalized().unwrap();
    /// assert_eq!(f.params(), [1.0, 0.0, 0.0, 0.0]);
    /// ```
    fn normalized(&self) -> Result<Self>;
    /// The formulation's own matrix, as a raw evaluation of its expression (off the feasible
    /// set it need not be orthogonal).
    ///
    /// ```
    /// use pose_core::rotation::{EulerZyxFrame, Parametrization};
    /// use pose_core::Rotation;
    /// let r = Rotation::from_rotation_vector(&nalgebra::Vector3::new(0.1_f64, 0.2, 0.3)).unwrap();
    /// assert!((EulerZyxFrame::from_rotation(&r).matrix() - r.matrix()).amax() < 1e-15);
    /// ```
    fn matrix(&self) -> Matrix3<T>;
    /// Turns one point by the formulation's own formula.
    ///
    /// ```
    /// use pose_core::rotation::{Parametrization, QuatScalarVector};
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let r = Rotation::from_rotation_vector(&Vector3::new(0.1_f64, 0.2, 0.3)).unwrap();
    /// let p = Vector3::new(1.0, 2.0, 3.0);
    /// assert!((QuatScalarVector::from_rotation(&r).rotate(&p) - r * p).norm() < 1e-14);
    /// ```
    fn rotate(&self, p: &Vector3<T>) -> Vector3<T>;
    /// Turns a cloud, hoisting what depends only on the parameters (the matrix, the sines and
    /// cosines) out of the loop. `dst` must be as long as `src`.
    ///
    /// ```
    /// use pose_core::rotation::{Parametrization, Rodrigues};
    /// use pose_core::Rotation;
    /// use nalgebra::Vector3;
    /// let r = Rotation::from_rotation_vector(&Vector3::new(0.1_f64, 0.2, 0.3)).unwrap();
    /// let src = [Vector3::x(), Vector3::y()];
    /// let mut dst = [Vector3::zeros(); 2];
    /// Rodrigues::from_rotation(&r).rotate_cloud(&src, &mut dst).unwrap();
    /// assert!((dst[1] - r * Vector3::y()).norm() < 1e-15);
    /// assert!(Rodrigues::from_rotation(&r).rotate_cloud(&src, &mut dst[..1]).is_err()); // lengths differ
    /// ```
    fn rotate_cloud(&self, src: &[Vector3<T>], dst: &mut [Vector3<T>]) -> Result<()>;
    /// Canonical parameters of a rotation (angles in their principal ranges; at singular
    /// points the documented canonical choice).
    ///
    /// ```
    /// use pose_core::rotation::{AxisAngleSpherical, Parametrization};
    /// use pose_core::Rotation;
    /// // About z: the spherical axis has eta = 0 (the canonical phi is 0 there).
    /// let r = Rotation::from_rotation_vector(&nalgebra::Vector3::new(0.0_f64, 0.0, 0.5)).unwrap();
    /// let [theta, eta, _phi] = AxisAngleSpherical::from_rotation(&r).params();
    /// assert!((theta - 0.5).abs() < 1e-15 && eta.abs() < 1e-15);
    /// ```
    fn from_rotation(r: &Rotation<T>) -> Self;
    /// The rotation, after moving the parameters onto the feasible set.
    ///
    /// ```
    /// use pose_core::rotation::{Parametrization, QuatMatrix};
    /// // Projected onto the feasible set first: (2, 0, 0, 0) is the identity.
    /// let r = QuatMatrix::<f64>::from_params([2.0, 0.0, 0.0, 0.0]).to_rotation().unwrap();
    /// assert!(r.angle() < 1e-15);
    /// ```
    fn to_rotation(&self) -> Result<Rotation<T>> {
        let n = self.normalized()?;
        let m = n.matrix();
        if !all_finite(m.as_slice()) {
            return Err(Error::NonFinite { what: "rotation parameters" });
        }
        Ok(Rotation::from_matrix_unchecked(m))
    }
}

/// Applies a matrix to a cloud (the inner loop of the matrix formulations).
#[inline]
pub(crate) fn apply_matrix<T: Real>(
    m: &Matrix3<T>,
    src: &[Vector3<T>],
    dst: &mut [Vector3<T>],
) -> Result<()> {
    check_lengths(src, dst)?;
    for (d, s) in dst.iter_mut().zip(src) {
        *d = m * s;
    }
    Ok(())
}

#[inline]
pub(crate) fn check_lengths<T>(src: &[T], dst: &[T]) -> Result<()> {
    if src.len() != dst.len() {
        return Err(Error::LengthMismatch { expected: src.len(), got: dst.len() });
    }
    Ok(())
}

/// The ten formulations by name, for code that picks one at run time.
///
/// ```
/// use pose_core::Formulation;
/// assert_eq!(Formulation::ALL.len(), 10);
/// assert_eq!(Formulation::QuatMatrix.equation(), "11");
/// assert_eq!(Formulation::from_equation("12'"), Some(Formulation::RodriguesSpherical));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Formulation {
    /// (3) angle and unit axis, matrix form.
    AxisAngle,
    /// (3') angle and spherical axis, matrix form.
    AxisAngleSpherical,
    /// (5) the paper's Euler ZYX from its frame-rotation matrices.
    EulerZyxFrame,
    /// (7) the `Rz Ry Rz Ry Rz` composition.
    ZyzyzComposition,
    /// (10.8) quaternion sandwich by the component product.
    QuatComponents,
    /// (10.9) quaternion sandwich by the scalar-vector product.
    QuatScalarVector,
    /// (11) quaternion as matrix.
    QuatMatrix,
    /// (12) Rodrigues formula.
    Rodrigues,
    /// (12') Rodrigues with spherical axis.
    RodriguesSpherical,
    /// (13) rotation vector.
    RotationVector,
}

/// Generic code to run for one formulation type, chosen at run time by
/// [`Formulation::visit`].
///
/// ```
/// use pose_core::rotation::{FormulationVisitor, Parametrization};
/// use pose_core::Formulation;
/// struct Count;
/// impl FormulationVisitor<f64> for Count {
///     type Output = usize;
///     fn visit<P: Parametrization<f64>>(self) -> usize { P::FORMULATION.parameter_count() }
/// }
/// assert_eq!(Formulation::Rodrigues.visit(Count), 4);
/// ```
pub trait FormulationVisitor<T: Real> {
    /// What the visit returns.
    type Output;
    /// Runs with the formulation's type.
    ///
    /// ```
    /// use pose_core::rotation::{FormulationVisitor, Parametrization};
    /// use pose_core::Formulation;
    /// struct Name;
    /// impl FormulationVisitor<f32> for Name {
    ///     type Output = &'static str;
    ///     fn visit<P: Parametrization<f32>>(self) -> &'static str { P::FORMULATION.equation() }
    /// }
    /// assert_eq!(Formulation::QuatMatrix.visit(Name), "11");
    /// ```
    fn visit<P: Parametrization<T>>(self) -> Self::Output;
}

impl Formulation {
    /// All ten, in the paper's order.
    pub const ALL: [Formulation; 10] = [
        Formulation::AxisAngle,
        Formulation::AxisAngleSpherical,
        Formulation::EulerZyxFrame,
        Formulation::ZyzyzComposition,
        Formulation::QuatComponents,
        Formulation::QuatScalarVector,
        Formulation::QuatMatrix,
        Formulation::Rodrigues,
        Formulation::RodriguesSpherical,
        Formulation::RotationVector,
    ];

    /// The paper's equation number (its legend): `"3"`, `"3'"`, ..., `"13"`.
    ///
    /// ```
    /// use pose_core::Formulation;
    /// assert_eq!(Formulation::AxisAngleSpherical.equation(), "3'");
    /// ```
    pub fn equation(self) -> &'static str {
        match self {
            Formulation::AxisAngle => "3",
            Formulation::AxisAngleSpherical => "3'",
            Formulation::EulerZyxFrame => "5",
            Formulation::ZyzyzComposition => "7",
            Formulation::QuatComponents => "10.8",
            Formulation::QuatScalarVector => "10.9",
            Formulation::QuatMatrix => "11",
            Formulation::Rodrigues => "12",
            Formulation::RodriguesSpherical => "12'",
            Formulation::RotationVector => "13",
        }
    }

    /// Looks a formulation up by its equation number.
    ///
    /// ```
    /// use pose_core::Formulation;
    /// assert_eq!(Formulation::from_equation("10.8"), Some(Formulation::QuatComponents));
    /// assert_eq!(Formulation::from_equation("4"), None);
    /// ```
    pub fn from_equation(eq: &str) -> Option<Formulation> {
        Self::ALL.into_iter().find(|f| f.equation() == eq)
    }

    /// A short description.
    ///
    /// ```
    /// use pose_core::Formulation;
    /// assert_eq!(Formulation::RotationVector.description(), "rotation vector");
    /// ```
    pub fn description(self) -> &'static str {
        match self {
            Formulation::AxisAngle => "angle + unit axis, matrix (3)",
            Formulation::AxisAngleSpherical => "angle + spherical axis, matrix (3)",
            Formulation::EulerZyxFrame => "Euler ZYX, Rx Ry Rz of frame matrices",
            Formulation::ZyzyzComposition => "Rz Ry Rz Ry Rz composition",
            Formulation::QuatComponents => "quaternion sandwich, component product (8)",
            Formulation::QuatScalarVector => "quaternion sandwich, scalar-vector product (9)",
            Formulation::QuatMatrix => "quaternion as matrix",
            Formulation::Rodrigues => "Rodrigues formula, unit axis",
            Formulation::RodriguesSpherical => "Rodrigues formula, spherical axis",
            Formulation::RotationVector => "rotation vector",
        }
    }

    /// Number of parameters (3 or 4).
    ///
    /// ```
    /// use pose_core::Formulation;
    /// assert_eq!((Formulation::EulerZyxFrame.parameter_count(), Formulation::AxisAngle.parameter_count()), (3, 4));
    /// ```
    pub fn parameter_count(self) -> usize {
        match self.feasible_set() {
            FeasibleSet::Free => 3,
            _ => 4,
        }
    }

    /// The feasible set of the parameters (paper table 1).
    ///
    /// ```
    /// use pose_core::{rotation::FeasibleSet, Formulation};
    /// assert_eq!(Formulation::Rodrigues.feasible_set(), FeasibleSet::UnitAxis);
    /// ```
    pub fn feasible_set(self) -> FeasibleSet {
        match self {
            Formulation::AxisAngle | Formulation::Rodrigues => FeasibleSet::UnitAxis,
            Formulation::QuatComponents | Formulation::QuatScalarVector | Formulation::QuatMatrix => {
                FeasibleSet::UnitQuaternion
            }
            _ => FeasibleSet::Free,
        }
    }

    /// Runs generic code with this formulation's type.
    ///
    /// ```
    /// use pose_core::rotation::{FormulationVisitor, Parametrization};
    /// use pose_core::{Formulation, Rotation};
    /// use nalgebra::Vector3;
    /// // Every formulation turns a point the same way.
    /// struct Turn(Rotation<f64>);
    /// impl FormulationVisitor<f64> for Turn {
    ///     type Output = Vector3<f64>;
    ///     fn visit<P: Parametrization<f64>>(self) -> Vector3<f64> { P::from_rotation(&self.0).rotate(&Vector3::x()) }
    /// }
    /// let r = Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, 0.3)).unwrap();
    /// assert!(Formulation::ALL.iter().all(|f| (f.visit(Turn(r)) - r * Vector3::x()).norm() < 1e-14));
    /// ```
    pub fn visit<T: Real, V: FormulationVisitor<T>>(self, v: V) -> V::Output {
        match self {
            Formulation::AxisAngle => v.visit::<AxisAngle<T>>(),
            Formulation::AxisAngleSpherical => v.visit::<AxisAngleSpherical<T>>(),
            Formulation::EulerZyxFrame => v.visit::<EulerZyxFrame<T>>(),
            Formulation::ZyzyzComposition => v.visit::<ZyzyzComposition<T>>(),
            Formulation::QuatComponents => v.visit::<QuatComponents<T>>(),
            Formulation::QuatScalarVector => v.visit::<QuatScalarVector<T>>(),
            Formulation::QuatMatrix => v.visit::<QuatMatrix<T>>(),
            Formulation::Rodrigues => v.visit::<Rodrigues<T>>(),
            Formulation::RodriguesSpherical => v.visit::<RodriguesSpherical<T>>(),
            Formulation::RotationVector => v.visit::<RotationVector<T>>(),
        }
    }
}

/// Unit axis from spherical angles, paper eq. (4).
#[inline]
pub(crate) fn spherical_axis<T: Real>(eta: T, phi: T) -> Vector3<T> {
    let (se, ce) = eta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    Vector3::new(cp * se, sp * se, ce)
}

/// Spherical angles `(eta, phi)` of a unit axis, `eta` in `[0, pi]`, `phi` in `(-pi, pi]`.
/// On the z axis `phi` is undefined and 0 is returned.
#[inline]
pub(crate) fn axis_to_spherical<T: Real>(w: &Vector3<T>) -> (T, T) {
    let rho = w.x.hypot(w.y);
    let phi = if rho == T::zero() { T::zero() } else { w.y.atan2(w.x) };
    (rho.atan2(w.z), phi)
}
