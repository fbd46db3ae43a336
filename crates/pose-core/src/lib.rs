//! # pose-core
//!
//! The `no_std`, allocation-free core of posekit: rotations in every parametrization of
//! Bergamini & Kamlofsky's comparison, SO(3) and SE(3), and (in later modules) the camera
//! model and the pose solvers.
//!
//! ## Conventions
//! - A pose maps world to camera: `X_cam = R X_world + t` (the seeds and OpenCV). The camera
//!   centre is `-R^T t`. Types and functions name their frames (`camera_from_world`).
//! - se(3) vectors are `[v; w]`: translation part first, rotation part last (the patent's
//!   `d1..d6`).
//! - Quaternions are `(w, x, y, z)`, scalar first, as in the seeds.
//! - Euler sequences are named as scipy names them: upper case intrinsic (`"ZYX"`), lower
//!   case extrinsic (`"xyz"`). The thesis' `R = Rz(phi) Ry(theta) Rx(psi)` is `"ZYX"`.
//! - Every algorithm is generic over [`Real`], implemented for `f32` and `f64`.
//! - Functions that can fail on user input return [`Error`]; nothing panics on input and no
//!   `Ok` value holds a NaN.
//!
//! ## Example
//! ```
//! use pose_core::{Rotation, UnitQuaternion, EulerSequence};
//! use nalgebra::Vector3;
//!
//! // 90 degrees about z, from a quaternion (w, x, y, z).
//! let h = core::f64::consts::FRAC_1_SQRT_2;
//! let q = UnitQuaternion::try_new(h, 0.0, 0.0, h).unwrap();
//! let r = Rotation::from(q);
//! let p = r * Vector3::new(1.0, 0.0, 0.0);
//! assert!((p - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
//!
//! // Both Euler solutions of the thesis' ZYX decomposition.
//! let seq = EulerSequence::parse("ZYX").unwrap();
//! let e = r.to_euler(seq);
//! assert!(!e.gimbal_lock);
//! assert!((e.solutions[0][0] - core::f64::consts::FRAC_PI_2).abs() < 1e-15);
//! ```
#![no_std]
// Two `unsafe` blocks exist: the hardware square root on 32-bit ARM FPUs (real.rs, `arm`), and
// the call of the refinement pass's AVX2 copy after the CPU check (refine/solver.rs, x86-64
// with `std`).
#![deny(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0)` is deliberate throughout: unlike `x <= 0` it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops in the numeric kernels mirror the formulas they implement (i, j, k).
#![allow(clippy::needless_range_loop)]

#[cfg(feature = "alloc")]
extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

#[cfg(feature = "alloc")]
pub mod calib;
pub mod camera;
pub mod dlt;
pub mod epnp;
pub mod error;
pub mod generic;
pub mod lie;
pub mod linalg;
pub mod method;
pub mod p3p;
pub mod planar;
pub mod posit;
pub mod ransac;
pub mod real;
pub mod refine;
pub mod register;
pub mod rng;
pub mod rotation;
pub mod se3;
pub mod softposit;
#[cfg(feature = "alloc")]
pub mod solve;
pub mod square;
pub mod track;
mod wide;

#[cfg(feature = "glam")]
mod glam_impl;

pub use error::{Error, Result};
pub use real::Real;
pub use rotation::euler::{Axis, EulerDecomposition, EulerSequence};
pub use rotation::quaternion::UnitQuaternion;
pub use rotation::so3::Rotation;
pub use rotation::{FeasibleSet, Formulation, Parametrization};
pub use se3::Se3;

/// nalgebra, re-exported so that users name the same vector and matrix types we do.
pub use nalgebra;
