//! Both poses of a square marker from its four corners (IPPE for squares; OpenCV's
//! `SOLVEPNP_IPPE_SQUARE`).
//!
//! The corners, in the marker's frame and in this order (OpenCV's), are
//! `(-s/2, s/2, 0)`, `(s/2, s/2, 0)`, `(s/2, -s/2, 0)`, `(-s/2, -s/2, 0)` for a side `s`
//! ([`square_points`]). Four points fix the homography exactly, so it is written in closed form:
//! the unit square's projective map onto the four image points (Heckbert, "Fundamentals of
//! Texture Mapping and Image Warping", 1989, sec. 2.2.3) composed with the affine map of the
//! marker onto the unit square. From it the two rotations of the planar ambiguity follow as in
//! [`crate::planar`] (Collins & Bartoli, IJCV 2014, sec. 4), and each rotation's translation is
//! the least-squares one over the four corners. No decomposition, no iteration: about a tenth
//! of the general planar solve, and what an AR tracker calls on every frame.
//!
//! Preconditions: four finite normalized image points (`K^-1 p`, undistorted), no three of them
//! collinear (a marker seen edge-on), the marker's centre in front of the camera, and a finite
//! side `s > 0`. The poses are returned best first by reprojection error, unrefined (as
//! OpenCV's); refine them with [`crate::refine`] when the corners are noisy.

use crate::planar::{best_first, ippe_rotations, translation_for, PlanarCandidate};
use crate::rotation::so3::Rotation;
use crate::se3::{reprojection_rms_pairs, rms_or_last};
use crate::{real::all_finite, Error, Real, Result, Se3};
use nalgebra::{Matrix3, Vector2, Vector3};

/// The corners of a square marker of side `side` in its own frame, in OpenCV's
/// `SOLVEPNP_IPPE_SQUARE` order: top left, top right, bottom right, bottom left (y up).
///
/// ```
/// use pose_core::square::square_points;
/// let c = square_points(0.05_f64);
/// assert_eq!(c[0].x, -0.025);
/// assert_eq!(c[0].y, 0.025);
/// assert_eq!(c[2].x, 0.025);
/// assert_eq!(c[2].y, -0.025);
/// assert!(c.iter().all(|p| p.z == 0.0));
/// ```
pub fn square_points<T: Real>(side: T) -> [Vector3<T>; 4] {
    let h = side * T::lit(0.5);
    [
        Vector3::new(-h, h, T::zero()),
        Vector3::new(h, h, T::zero()),
        Vector3::new(h, -h, T::zero()),
        Vector3::new(-h, -h, T::zero()),
    ]
}

/// The side of a square marker when `points` are exactly [`square_points`] of it (OpenCV's
/// IPPE_SQUARE layout), so that the closed form applies; `None` for any other target.
///
/// ```
/// use pose_core::square::{square_points, square_side};
/// assert_eq!(square_side(&square_points(0.05_f64)), Some(0.05));
/// let mut p = square_points(0.05_f64);
/// p.swap(0, 1);
/// assert_eq!(square_side(&p), None);
/// ```
pub fn square_side<T: Real>(points: &[Vector3<T>]) -> Option<T> {
    if points.len() != 4 {
        return None;
    }
    let side = points[1].x - points[0].x;
    (side > T::zero() && side.finite() && points == square_points(side).as_slice()).then_some(side)
}

/// Both poses (`camera_from_marker`) of a square marker of side `side` from its four corners'
/// normalized image points, in [`square_points`]' order; best first, each with its RMS error
/// in normalized units. See the module docs.
///
/// ```
/// use pose_core::square::{square_marker, square_points};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.1)).unwrap(), Vector3::new(0.02, -0.01, 0.4));
/// let m = square_points(0.05).map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
/// let [best, other] = square_marker(&m, 0.05).unwrap();
/// assert!(best.pose.rotation.angle_to(&truth.rotation) < 1e-12 && best.rms < 1e-14);
/// assert!(other.rms > best.rms);
/// // Three corners on a line: the marker is seen edge-on.
/// let edge = [Vector2::new(0.0, 0.0), Vector2::new(0.1, 0.0), Vector2::new(0.2, 0.0), Vector2::new(0.0, 0.1)];
/// assert!(square_marker(&edge, 0.05).is_err());
/// ```
pub fn square_marker<T: Real>(normalized: &[Vector2<T>; 4], side: T) -> Result<[PlanarCandidate<T>; 2]> {
    if !(side.finite() && side > T::zero()) {
        return Err(Error::InvalidArgument {
            what: "side",
            reason: "the marker's side must be finite and positive",
        });
    }
    if normalized.iter().any(|m| !all_finite(m.as_slice())) {
        return Err(Error::NonFinite { what: "image points" });
    }
    let h = square_homography(normalized, side)?;
    let corners = square_points(side);
    let mut out = [PlanarCandidate { pose: Se3::identity(), rms: T::zero() }; 2];
    let mut in_front = [false; 2];
    for (k, r) in ippe_rotations(&h)?.iter().enumerate() {
        let t = translation_for(r, corners.iter().copied().zip(normalized.iter().copied()))?;
        let pose = Se3::new(Rotation::project(r)?, t);
        let rms = reprojection_rms_pairs(&pose, corners.iter().zip(normalized.iter()));
        in_front[k] = rms.is_some();
        out[k] = PlanarCandidate { pose, rms: rms_or_last(rms) };
    }
    best_first(out, in_front)
}

/// The homography from the marker's plane (`X, Y`) to the image points, exact through the four
/// corners: Heckbert's unit-square map `S` (corners `(0,0), (1,0), (1,1), (0,1)`) times the
/// affine map `u = X / s + 1/2`, `v = 1/2 - Y / s` of the marker onto the unit square.
fn square_homography<T: Real>(m: &[Vector2<T>; 4], side: T) -> Result<Matrix3<T>> {
    // No three corners on a line: each corner's triangle with its neighbours must have an area
    // (relative to the quadrilateral's extent, so that tiny and huge coordinates alike pass).
    let extent = m.iter().fold(T::zero(), |a, p| a.max((p - m[0]).norm_squared()));
    for i in 0..4 {
        let (a, b, c) = (m[(i + 3) % 4], m[i], m[(i + 1) % 4]);
        let area = (b - a).perp(&(c - b)).abs();
        if !(area > T::degeneracy_tolerance() * extent) {
            return Err(Error::Degenerate {
                reason: "three of the marker's corners are collinear (seen edge-on)",
            });
        }
    }
    let (x, y) = ([m[0].x, m[1].x, m[2].x, m[3].x], [m[0].y, m[1].y, m[2].y, m[3].y]);
    let sx = x[0] - x[1] + x[2] - x[3];
    let sy = y[0] - y[1] + y[2] - y[3];
    let (dx1, dx2, dy1, dy2) = (x[1] - x[2], x[3] - x[2], y[1] - y[2], y[3] - y[2]);
    let den = dx1 * dy2 - dx2 * dy1;
    let g = (sx * dy2 - dx2 * sy) / den;
    let h = (dx1 * sy - sx * dy1) / den;
    let s = Matrix3::new(
        x[1] - x[0] + g * x[1],
        x[3] - x[0] + h * x[3],
        x[0],
        y[1] - y[0] + g * y[1],
        y[3] - y[0] + h * y[3],
        y[0],
        g,
        h,
        T::one(),
    );
    let half = T::lit(0.5);
    let a = Matrix3::new(
        T::one() / side,
        T::zero(),
        half,
        T::zero(),
        -T::one() / side,
        half,
        T::zero(),
        T::zero(),
        T::one(),
    );
    let out = s * a;
    if !all_finite(out.as_slice()) {
        return Err(Error::Degenerate { reason: "the marker's homography is singular" });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planar::planar_pose;

    /// The closed-form homography maps every corner onto its image point.
    #[test]
    fn square_homography_passes_through_the_corners() {
        let m = [
            Vector2::new(0.1, 0.2),
            Vector2::new(0.35, 0.18),
            Vector2::new(0.31, -0.05),
            Vector2::new(0.08, -0.02),
        ];
        let h = square_homography(&m, 0.07).unwrap();
        for (p, q) in square_points(0.07).iter().zip(&m) {
            let r = h * Vector3::new(p.x, p.y, 1.0);
            assert!((Vector2::new(r.x / r.z, r.y / r.z) - q).norm() < 1e-15);
        }
    }

    /// The square solver and the general planar one agree (both are IPPE; four points fix the
    /// homography) on noisy corners, to rounding.
    #[test]
    fn square_marker_is_the_general_planar_solve_of_four_corners() {
        let truth = Se3::new(
            Rotation::from_rotation_vector(&Vector3::new(0.05, 0.08, 0.3)).unwrap(),
            Vector3::new(0.01, 0.02, 0.6),
        );
        let side = 0.05_f64;
        let noise = [0.002, -0.001, 0.0015, 0.0005, -0.002, 0.001, 0.0, -0.0012];
        let corners = square_points(side);
        let mut m = corners.map(|p| {
            let c = truth * p;
            Vector2::new(c.x / c.z, c.y / c.z)
        });
        for (k, v) in m.iter_mut().enumerate() {
            *v += Vector2::new(noise[2 * k], noise[2 * k + 1]) * 1e-2;
        }
        let a = square_marker(&m, side).unwrap();
        let b = planar_pose(&corners, &m).unwrap();
        for k in 0..2 {
            assert!(a[k].pose.rotation.angle_to(&b[k].pose.rotation) < 1e-12, "{k}");
            assert!((a[k].pose.translation - b[k].pose.translation).norm() < 1e-12 * 0.6, "{k}");
            assert!((a[k].rms - b[k].rms).abs() < 1e-12, "{k}");
        }
    }

    #[test]
    fn square_marker_refuses_bad_input() {
        let m = [
            Vector2::new(0.1, 0.2),
            Vector2::new(0.35, 0.18),
            Vector2::new(0.31, -0.05),
            Vector2::new(0.08, -0.02),
        ];
        assert!(matches!(square_marker(&m, 0.0), Err(Error::InvalidArgument { what: "side", .. })));
        assert!(matches!(square_marker(&m, f64::NAN), Err(Error::InvalidArgument { what: "side", .. })));
        let mut bad = m;
        bad[2].x = f64::INFINITY;
        assert!(matches!(square_marker(&bad, 0.05), Err(Error::NonFinite { .. })));
        // Two corners at one place.
        let mut dup = m;
        dup[1] = dup[0];
        assert!(matches!(square_marker(&dup, 0.05), Err(Error::Degenerate { .. })));
        // Tiny and huge coordinates: the collinearity test is relative.
        for s in [1e-9, 1e6] {
            let scaled = m.map(|v| v * s);
            assert!(square_marker(&scaled, 0.05).is_ok(), "{s}");
        }
    }
}
