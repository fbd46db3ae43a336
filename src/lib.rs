//! # posekit
//!
//! Camera pose estimation that is correct, fast and small enough for AR firmware. This
//! facade re-exports [`pose_core`], the `no_std` core; see its documentation.
//!
//! ```
//! use posekit::{Rotation, Se3};
//! use posekit::nalgebra::Vector3;
//! let camera_from_world = Se3::new(Rotation::<f64>::identity(), Vector3::new(0.0, 0.0, 4.0));
//! assert_eq!(camera_from_world.camera_center().z, -4.0);
//! ```
#![no_std]
#![forbid(unsafe_code)]

pub use pose_core::*;

/// README's Rust examples, compiled and run as doc tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
