//! The parametrizations of the update `d` (patent, "La parametrizacion" and "La
//! actualizacion de la matriz de transformacion T").
//!
//! | model | `d` | pose update |
//! |---|---|---|
//! | [`Se3Compositional`] | `[v; w]` (6) | `T <- exp(d) T` (patent's preferred, claims 9-11) |
//! | [`Se3Additive`] | `[v; w]` (6) | `xi <- xi + d`, `T = exp(xi)` |
//! | [`EulerCompositional`] | `[t; a]` (6) | `T <- dT(d) T`, `dT = [Rz(d6) Ry(d5) Rx(d4) | d1..d3]` (patent's Euler `T`) |
//! | [`EulerAdditive`] | `[t; a]` (6) | `(t, a) <- (t, a) + d` |
//! | [`QuaternionCompositional`] | `[t; q]` (7) | `T <- [R(1 + d4, d5..d7) | d1..d3] T` |
//! | [`QuaternionAdditive`] | `[t; q]` (7) | `(t, q) <- (t, q) + d`, `q` renormalised |
//!
//! Each gives `dQ/dd` at `d = 0` for the camera-frame point `Q = T P` (the chain rule then
//! adds the projection's Jacobian). The quaternion models have one redundant direction (the
//! norm of `q`); they add the constraint row `kappa (|q|^2 - 1)` to the least-squares problem,
//! which removes it, and renormalise after each step.

use crate::rotation::euler::{axis_rotation, Axis};
use crate::rotation::so3::hat;
use crate::se3::left_jacobian as se3_left_jacobian;
use crate::{Real, Rotation, Se3, UnitQuaternion};
use nalgebra::{Matrix3, Vector3, Vector6};

/// How an update vector of `D` numbers changes the pose.
///
/// ```
/// use pose_core::refine::model::{Se3Compositional, UpdateModel};
/// use pose_core::Se3;
/// // The identity update leaves the pose alone.
/// let s = <Se3Compositional as UpdateModel<f64, 6>>::init(&Se3::identity());
/// let s = <Se3Compositional as UpdateModel<f64, 6>>::apply(&s, &[0.0; 6]);
/// assert_eq!(<Se3Compositional as UpdateModel<f64, 6>>::pose(&s), Se3::identity());
/// ```
pub trait UpdateModel<T: Real, const D: usize> {
    /// What the model keeps between iterations (the pose, and its parameters for additive
    /// models).
    type State: Copy + core::fmt::Debug;
    /// `true` when `dQ/dd` at `d = 0` is `[I | -[q]x]` (se(3) and Euler compositional): the
    /// solver then uses its closed-form 2D-3D kernels.
    const LEFT_SE3: bool = false;
    /// The state of a pose.
    ///
    /// ```
    /// use pose_core::refine::model::{EulerAdditive, UpdateModel};
    /// use pose_core::{Rotation, Se3};
    /// use nalgebra::Vector3;
    /// let pose = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, 0.3)).unwrap(), Vector3::new(1.0, 2.0, 3.0));
    /// let s = <EulerAdditive as UpdateModel<f64, 6>>::init(&pose);
    /// let back = <EulerAdditive as UpdateModel<f64, 6>>::pose(&s);
    /// assert!(back.rotation.angle_to(&pose.rotation) < 1e-15);
    /// ```
    fn init(pose: &Se3<T>) -> Self::State;
    /// The pose of a state.
    ///
    /// ```
    /// use pose_core::refine::model::{QuaternionAdditive, UpdateModel};
    /// use pose_core::Se3;
    /// let s = <QuaternionAdditive as UpdateModel<f64, 7>>::init(&Se3::identity());
    /// assert_eq!(<QuaternionAdditive as UpdateModel<f64, 7>>::pose(&s), Se3::identity());
    /// ```
    fn pose(s: &Self::State) -> Se3<T>;
    /// `dQ/dd` at `d = 0`, 3 rows of `D`, for the reference point `p` and `q = T p`.
    ///
    /// ```
    /// use pose_core::refine::model::{Se3Compositional, UpdateModel};
    /// use pose_core::Se3;
    /// use nalgebra::Vector3;
    /// // At the identity, a translation update moves the point by itself: the first 3 columns are I.
    /// let s = <Se3Compositional as UpdateModel<f64, 6>>::init(&Se3::identity());
    /// let p = Vector3::new(1.0, 2.0, 3.0);
    /// let j = <Se3Compositional as UpdateModel<f64, 6>>::point_jacobian(&s, &p, &p);
    /// assert_eq!((j[0][0], j[1][1], j[2][2], j[0][1]), (1.0, 1.0, 1.0, 0.0));
    /// ```
    fn point_jacobian(s: &Self::State, p: &Vector3<T>, q: &Vector3<T>) -> [[T; D]; 3];
    /// The state after the update `d`.
    ///
    /// ```
    /// use pose_core::refine::model::{Se3Compositional, UpdateModel};
    /// use pose_core::Se3;
    /// use nalgebra::Vector3;
    /// let s = <Se3Compositional as UpdateModel<f64, 6>>::init(&Se3::identity());
    /// let s = <Se3Compositional as UpdateModel<f64, 6>>::apply(&s, &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    /// assert_eq!(<Se3Compositional as UpdateModel<f64, 6>>::pose(&s).translation, Vector3::new(0.0, 0.0, 1.0));
    /// ```
    fn apply(s: &Self::State, d: &[T; D]) -> Self::State;
    /// The constraint row: its value and its gradient with respect to `d` at `d = 0`, for the
    /// models with a redundant parameter; scaled by the caller.
    ///
    /// ```
    /// use pose_core::refine::model::{QuaternionAdditive, Se3Compositional, UpdateModel};
    /// use pose_core::Se3;
    /// let q = <QuaternionAdditive as UpdateModel<f64, 7>>::init(&Se3::identity());
    /// assert!(<QuaternionAdditive as UpdateModel<f64, 7>>::constraint(&q).is_some()); // |q| = 1
    /// let s = <Se3Compositional as UpdateModel<f64, 6>>::init(&Se3::identity());
    /// assert!(<Se3Compositional as UpdateModel<f64, 6>>::constraint(&s).is_none());
    /// ```
    fn constraint(_s: &Self::State) -> Option<(T, [T; D])> {
        None
    }
}

/// `[I | -[q]x]`: `d(exp(d) q)/dd` at 0 for `d = [v; w]`.
#[inline(always)]
fn left_point_jacobian<T: Real, const D: usize>(q: &Vector3<T>) -> [[T; D]; 3] {
    let (z, o) = (T::zero(), T::one());
    let mut j = [[z; D]; 3];
    j[0][0] = o;
    j[1][1] = o;
    j[2][2] = o;
    // -[q]x = [[0, qz, -qy], [-qz, 0, qx], [qy, -qx, 0]].
    j[0][4] = q.z;
    j[0][5] = -q.y;
    j[1][3] = -q.z;
    j[1][5] = q.x;
    j[2][3] = q.y;
    j[2][4] = -q.x;
    j
}

/// se(3), compositional: `T <- exp(d) T`.
///
/// ```
/// use pose_core::refine::model::{UpdateModel, Se3Compositional};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// // point_jacobian against central differences taken through the model's own update.
/// let pose = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.5)).unwrap(), Vector3::new(0.1, 0.2, 3.0));
/// let s = <Se3Compositional as UpdateModel<f64, 6>>::init(&pose);
/// let p = Vector3::new(0.5, -0.4, 0.2);
/// let j = <Se3Compositional as UpdateModel<f64, 6>>::point_jacobian(&s, &p, &(pose * p));
/// let h = 1e-6;
/// for k in 0..6 {
///     let (mut dp, mut dm) = ([0.0; 6], [0.0; 6]);
///     dp[k] = h;
///     dm[k] = -h;
///     let qp = <Se3Compositional as UpdateModel<f64, 6>>::pose(&<Se3Compositional as UpdateModel<f64, 6>>::apply(&s, &dp)) * p;
///     let qm = <Se3Compositional as UpdateModel<f64, 6>>::pose(&<Se3Compositional as UpdateModel<f64, 6>>::apply(&s, &dm)) * p;
///     let fd = (qp - qm) / (2.0 * h);
///     assert!((0..3).all(|r| (j[r][k] - fd[r]).abs() < 1e-7));
/// }
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Se3Compositional;
impl<T: Real> UpdateModel<T, 6> for Se3Compositional {
    type State = Se3<T>;
    const LEFT_SE3: bool = true;
    fn init(pose: &Se3<T>) -> Se3<T> {
        *pose
    }
    fn pose(s: &Se3<T>) -> Se3<T> {
        *s
    }
    #[inline(always)]
    fn point_jacobian(_s: &Se3<T>, _p: &Vector3<T>, q: &Vector3<T>) -> [[T; 6]; 3] {
        left_point_jacobian(q)
    }
    fn apply(s: &Se3<T>, d: &[T; 6]) -> Se3<T> {
        // The left perturbation of the Jacobian toolkit, so its left Jacobians are this update's.
        // A non-finite step leaves the pose (the solver then stops on its non-finite cost).
        crate::lie::se3_perturb(s, &Vector6::from_row_slice(d), crate::lie::Side::Left).unwrap_or(*s)
    }
}

/// se(3), additive: `xi <- xi + d`, `T = exp(xi)`.
///
/// ```
/// use pose_core::refine::model::{UpdateModel, Se3Additive};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// // point_jacobian against central differences taken through the model's own update.
/// let pose = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.5)).unwrap(), Vector3::new(0.1, 0.2, 3.0));
/// let s = <Se3Additive as UpdateModel<f64, 6>>::init(&pose);
/// let p = Vector3::new(0.5, -0.4, 0.2);
/// let j = <Se3Additive as UpdateModel<f64, 6>>::point_jacobian(&s, &p, &(pose * p));
/// let h = 1e-6;
/// for k in 0..6 {
///     let (mut dp, mut dm) = ([0.0; 6], [0.0; 6]);
///     dp[k] = h;
///     dm[k] = -h;
///     let qp = <Se3Additive as UpdateModel<f64, 6>>::pose(&<Se3Additive as UpdateModel<f64, 6>>::apply(&s, &dp)) * p;
///     let qm = <Se3Additive as UpdateModel<f64, 6>>::pose(&<Se3Additive as UpdateModel<f64, 6>>::apply(&s, &dm)) * p;
///     let fd = (qp - qm) / (2.0 * h);
///     assert!((0..3).all(|r| (j[r][k] - fd[r]).abs() < 1e-7));
/// }
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Se3Additive;
impl<T: Real> UpdateModel<T, 6> for Se3Additive {
    type State = (Vector6<T>, Se3<T>);
    fn init(pose: &Se3<T>) -> Self::State {
        (pose.log().unwrap_or(Vector6::zeros()), *pose)
    }
    fn pose(s: &Self::State) -> Se3<T> {
        s.1
    }
    fn point_jacobian(s: &Self::State, _p: &Vector3<T>, q: &Vector3<T>) -> [[T; 6]; 3] {
        // exp(xi + d) = exp(Jl(xi) d) exp(xi): chain [I | -[q]x] with Jl.
        let l = left_point_jacobian::<T, 6>(q);
        let jl = se3_left_jacobian(&s.0);
        let mut out = [[T::zero(); 6]; 3];
        for (r, row) in out.iter_mut().enumerate() {
            for (c, x) in row.iter_mut().enumerate() {
                let mut acc = T::zero();
                for (k, lk) in l[r].iter().enumerate() {
                    acc += *lk * jl[(k, c)];
                }
                *x = acc;
            }
        }
        out
    }
    fn apply(s: &Self::State, d: &[T; 6]) -> Self::State {
        let xi = s.0 + Vector6::from_row_slice(d);
        (xi, Se3::exp(&xi).unwrap_or(s.1))
    }
}

/// The patent's Euler matrix: `Rz(a6) Ry(a5) Rx(a4)`.
fn euler_matrix<T: Real>(a4: T, a5: T, a6: T) -> Matrix3<T> {
    axis_rotation(Axis::Z, a6) * axis_rotation(Axis::Y, a5) * axis_rotation(Axis::X, a4)
}

/// Euler angles and R^3, compositional: `T <- dT(d) T` with the patent's Euler `dT`.
///
/// ```
/// use pose_core::refine::model::{UpdateModel, EulerCompositional};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// // point_jacobian against central differences taken through the model's own update.
/// let pose = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.5)).unwrap(), Vector3::new(0.1, 0.2, 3.0));
/// let s = <EulerCompositional as UpdateModel<f64, 6>>::init(&pose);
/// let p = Vector3::new(0.5, -0.4, 0.2);
/// let j = <EulerCompositional as UpdateModel<f64, 6>>::point_jacobian(&s, &p, &(pose * p));
/// let h = 1e-6;
/// for k in 0..6 {
///     let (mut dp, mut dm) = ([0.0; 6], [0.0; 6]);
///     dp[k] = h;
///     dm[k] = -h;
///     let qp = <EulerCompositional as UpdateModel<f64, 6>>::pose(&<EulerCompositional as UpdateModel<f64, 6>>::apply(&s, &dp)) * p;
///     let qm = <EulerCompositional as UpdateModel<f64, 6>>::pose(&<EulerCompositional as UpdateModel<f64, 6>>::apply(&s, &dm)) * p;
///     let fd = (qp - qm) / (2.0 * h);
///     assert!((0..3).all(|r| (j[r][k] - fd[r]).abs() < 1e-7));
/// }
/// ```
#[derive(Clone, Copy, Debug)]
pub struct EulerCompositional;
impl<T: Real> UpdateModel<T, 6> for EulerCompositional {
    type State = Se3<T>;
    const LEFT_SE3: bool = true;
    fn init(pose: &Se3<T>) -> Se3<T> {
        *pose
    }
    fn pose(s: &Se3<T>) -> Se3<T> {
        *s
    }
    #[inline(always)]
    fn point_jacobian(_s: &Se3<T>, _p: &Vector3<T>, q: &Vector3<T>) -> [[T; 6]; 3] {
        // Rz(c) Ry(b) Rx(a) = I + [(a, b, c)]x to first order: the same as se(3) at d = 0.
        left_point_jacobian(q)
    }
    fn apply(s: &Se3<T>, d: &[T; 6]) -> Se3<T> {
        let r = Rotation::from_matrix_unchecked(euler_matrix(d[3], d[4], d[5]));
        Se3::new(r, Vector3::new(d[0], d[1], d[2])) * *s
    }
}

/// Euler angles and R^3, additive: `(t, a) <- (t, a) + d`. Singular at `a5 = +-pi/2`.
///
/// ```
/// use pose_core::refine::model::{UpdateModel, EulerAdditive};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// // point_jacobian against central differences taken through the model's own update.
/// let pose = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.5)).unwrap(), Vector3::new(0.1, 0.2, 3.0));
/// let s = <EulerAdditive as UpdateModel<f64, 6>>::init(&pose);
/// let p = Vector3::new(0.5, -0.4, 0.2);
/// let j = <EulerAdditive as UpdateModel<f64, 6>>::point_jacobian(&s, &p, &(pose * p));
/// let h = 1e-6;
/// for k in 0..6 {
///     let (mut dp, mut dm) = ([0.0; 6], [0.0; 6]);
///     dp[k] = h;
///     dm[k] = -h;
///     let qp = <EulerAdditive as UpdateModel<f64, 6>>::pose(&<EulerAdditive as UpdateModel<f64, 6>>::apply(&s, &dp)) * p;
///     let qm = <EulerAdditive as UpdateModel<f64, 6>>::pose(&<EulerAdditive as UpdateModel<f64, 6>>::apply(&s, &dm)) * p;
///     let fd = (qp - qm) / (2.0 * h);
///     assert!((0..3).all(|r| (j[r][k] - fd[r]).abs() < 1e-7));
/// }
/// ```
#[derive(Clone, Copy, Debug)]
pub struct EulerAdditive;
impl<T: Real> UpdateModel<T, 6> for EulerAdditive {
    /// `(t, (a4, a5, a6))`.
    type State = (Vector3<T>, [T; 3]);
    fn init(pose: &Se3<T>) -> Self::State {
        let zyx = crate::EulerSequence { axes: [Axis::Z, Axis::Y, Axis::X], intrinsic: true };
        let [a6, a5, a4] = pose.rotation.to_euler(zyx).solutions[0];
        (pose.translation, [a4, a5, a6])
    }
    fn pose(s: &Self::State) -> Se3<T> {
        let [a4, a5, a6] = s.1;
        Se3::new(Rotation::from_matrix_unchecked(euler_matrix(a4, a5, a6)), s.0)
    }
    fn point_jacobian(s: &Self::State, p: &Vector3<T>, _q: &Vector3<T>) -> [[T; 6]; 3] {
        let [a, b, c] = s.1;
        let (rx, ry, rz) = (axis_rotation(Axis::X, a), axis_rotation(Axis::Y, b), axis_rotation(Axis::Z, c));
        // dR_k(x)/dx = [e_k]x R_k(x).
        let (ex, ey, ez) = (hat(&Vector3::<T>::x()), hat(&Vector3::<T>::y()), hat(&Vector3::<T>::z()));
        let da: Vector3<T> = rz * ry * ex * rx * p;
        let db: Vector3<T> = rz * ey * ry * rx * p;
        let dc: Vector3<T> = ez * rz * ry * rx * p;
        let mut j = [[T::zero(); 6]; 3];
        for r in 0..3 {
            j[r][r] = T::one();
            j[r][3] = da[r];
            j[r][4] = db[r];
            j[r][5] = dc[r];
        }
        j
    }
    fn apply(s: &Self::State, d: &[T; 6]) -> Self::State {
        (s.0 + Vector3::new(d[0], d[1], d[2]), [s.1[0] + d[3], s.1[1] + d[4], s.1[2] + d[5]])
    }
}

/// Quaternion (7 entries), compositional: `T <- [R(q_d) | t_d] T` with
/// `q_d = (1 + d4, d5, d6, d7)` normalised. The constraint row removes `d4`'s freedom.
///
/// ```
/// use pose_core::refine::model::{UpdateModel, QuaternionCompositional};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// // point_jacobian against central differences taken through the model's own update.
/// let pose = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.5)).unwrap(), Vector3::new(0.1, 0.2, 3.0));
/// let s = <QuaternionCompositional as UpdateModel<f64, 7>>::init(&pose);
/// let p = Vector3::new(0.5, -0.4, 0.2);
/// let j = <QuaternionCompositional as UpdateModel<f64, 7>>::point_jacobian(&s, &p, &(pose * p));
/// let h = 1e-6;
/// for k in 0..7 {
///     let (mut dp, mut dm) = ([0.0; 7], [0.0; 7]);
///     dp[k] = h;
///     dm[k] = -h;
///     let qp = <QuaternionCompositional as UpdateModel<f64, 7>>::pose(&<QuaternionCompositional as UpdateModel<f64, 7>>::apply(&s, &dp)) * p;
///     let qm = <QuaternionCompositional as UpdateModel<f64, 7>>::pose(&<QuaternionCompositional as UpdateModel<f64, 7>>::apply(&s, &dm)) * p;
///     let fd = (qp - qm) / (2.0 * h);
///     assert!((0..3).all(|r| (j[r][k] - fd[r]).abs() < 1e-7));
/// }
/// ```
#[derive(Clone, Copy, Debug)]
pub struct QuaternionCompositional;
impl<T: Real> UpdateModel<T, 7> for QuaternionCompositional {
    type State = Se3<T>;
    fn init(pose: &Se3<T>) -> Se3<T> {
        *pose
    }
    fn pose(s: &Se3<T>) -> Se3<T> {
        *s
    }
    fn point_jacobian(_s: &Se3<T>, _p: &Vector3<T>, q: &Vector3<T>) -> [[T; 7]; 3] {
        // R(q_d) q = q + 2 v x q to first order at the identity: -2 [q]x for the vector part.
        let l = left_point_jacobian::<T, 6>(q);
        let mut j = [[T::zero(); 7]; 3];
        for r in 0..3 {
            j[r][..3].copy_from_slice(&l[r][..3]);
            for k in 0..3 {
                j[r][4 + k] = l[r][3 + k] * T::lit(2.0);
            }
        }
        j
    }
    fn apply(s: &Se3<T>, d: &[T; 7]) -> Se3<T> {
        let q = UnitQuaternion::normalize(T::one() + d[3], d[4], d[5], d[6])
            .unwrap_or(UnitQuaternion::identity());
        Se3::new(Rotation::from(q), Vector3::new(d[0], d[1], d[2])) * *s
    }
    fn constraint(_s: &Se3<T>) -> Option<(T, [T; 7])> {
        // |q_d|^2 - 1 at d = 0 is 0; its gradient is 2 in d4.
        let mut g = [T::zero(); 7];
        g[3] = T::lit(2.0);
        Some((T::zero(), g))
    }
}

/// Quaternion (7 entries), additive: `(t, q) <- (t, q) + d`, `q` renormalised after the step.
///
/// ```
/// use pose_core::refine::model::{UpdateModel, QuaternionAdditive};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// // point_jacobian against central differences taken through the model's own update.
/// let pose = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.5)).unwrap(), Vector3::new(0.1, 0.2, 3.0));
/// let s = <QuaternionAdditive as UpdateModel<f64, 7>>::init(&pose);
/// let p = Vector3::new(0.5, -0.4, 0.2);
/// let j = <QuaternionAdditive as UpdateModel<f64, 7>>::point_jacobian(&s, &p, &(pose * p));
/// let h = 1e-6;
/// for k in 0..7 {
///     let (mut dp, mut dm) = ([0.0; 7], [0.0; 7]);
///     dp[k] = h;
///     dm[k] = -h;
///     let qp = <QuaternionAdditive as UpdateModel<f64, 7>>::pose(&<QuaternionAdditive as UpdateModel<f64, 7>>::apply(&s, &dp)) * p;
///     let qm = <QuaternionAdditive as UpdateModel<f64, 7>>::pose(&<QuaternionAdditive as UpdateModel<f64, 7>>::apply(&s, &dm)) * p;
///     let fd = (qp - qm) / (2.0 * h);
///     assert!((0..3).all(|r| (j[r][k] - fd[r]).abs() < 1e-7));
/// }
/// ```
#[derive(Clone, Copy, Debug)]
pub struct QuaternionAdditive;
impl<T: Real> UpdateModel<T, 7> for QuaternionAdditive {
    type State = (Vector3<T>, UnitQuaternion<T>);
    fn init(pose: &Se3<T>) -> Self::State {
        (pose.translation, pose.rotation.to_quaternion())
    }
    fn pose(s: &Self::State) -> Se3<T> {
        Se3::new(Rotation::from(s.1), s.0)
    }
    fn point_jacobian(s: &Self::State, p: &Vector3<T>, _q: &Vector3<T>) -> [[T; 7]; 3] {
        // R(q) p = (w^2 - v.v) p + 2 (v.p) v + 2 w (v x p) for unit q; the model normalises
        // q, so the derivative is taken through q / |q| (projector I - q q^T at |q| = 1).
        let (w, v) = (s.1.w(), s.1.vector());
        let two = T::lit(2.0);
        let dw = p * (two * w) + v.cross(p) * two;
        let dv = (Matrix3::identity() * v.dot(p) + v * p.transpose() - p * v.transpose()) * two
            - hat(p) * (two * w);
        let raw = [dw, dv.column(0).into_owned(), dv.column(1).into_owned(), dv.column(2).into_owned()];
        let qv = s.1.wxyz();
        let mut j = [[T::zero(); 7]; 3];
        for r in 0..3 {
            j[r][r] = T::one();
            // Projected: raw (I - q q^T).
            let dotq = (0..4).fold(T::zero(), |a, k| a + raw[k][r] * qv[k]);
            for k in 0..4 {
                j[r][3 + k] = raw[k][r] - dotq * qv[k];
            }
        }
        j
    }
    fn apply(s: &Self::State, d: &[T; 7]) -> Self::State {
        let [w, x, y, z] = s.1.wxyz();
        let q = UnitQuaternion::normalize(w + d[3], x + d[4], y + d[5], z + d[6]).unwrap_or(s.1);
        (s.0 + Vector3::new(d[0], d[1], d[2]), q)
    }
    fn constraint(s: &Self::State) -> Option<(T, [T; 7])> {
        // |q|^2 - 1, 0 after each renormalisation; gradient 2 q.
        let mut g = [T::zero(); 7];
        for (k, c) in s.1.wxyz().iter().enumerate() {
            g[3 + k] = T::lit(2.0) * *c;
        }
        Some((T::zero(), g))
    }
}
