#![no_std]
use pose_core::{nalgebra::Vector3, Rotation};
pub fn turn(p: Vector3<f32>) -> Vector3<f32> { Rotation::from_uniform(0.1, 0.2, 0.3) * p }
