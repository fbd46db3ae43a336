//! Every candidate pose a method produces (OpenCV's `solvePnPGeneric`), `no_std` and without
//! allocation, from normalized image points; the pixel path is
//! [`crate::solve::solve_pnp_generic_pixels`] (feature `alloc`).
//!
//! P3P gives up to four poses of the first three points (OpenCV takes 3 or 4 points), each
//! judged over all of them; a planar target under `auto` both branches of its ambiguity, each
//! refined ([`crate::planar`], the square's closed form for a marker's four corners); coplanar
//! POSIT both of its branches; every other method one pose. Best first by RMS error
//! (normalized units: multiply by the focal length for pixels); poses that leave a point behind
//! the camera are left out.

use crate::dlt::linear_pose;
use crate::epnp::epnp;
use crate::method::Method;
use crate::planar::{is_planar, PlanarCandidate};
use crate::posit::{posit, posit_coplanar, PositOptions};
use crate::refine::{refine_in, solve_pnp_in, Options, Problem};
use crate::se3::reprojection_rms_pairs;
use crate::{Error, Real, Result, Se3};
use nalgebra::{Vector2, Vector3};

/// The most candidates a method produces (P3P's four).
pub const MAX_CANDIDATES: usize = 4;

/// Up to [`MAX_CANDIDATES`] poses, best first, each with its RMS error.
///
/// ```
/// use pose_core::generic::Candidates;
/// let c = Candidates::<f64>::default();
/// assert!(c.is_empty() && c.as_slice().is_empty());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidates<T> {
    items: [PlanarCandidate<T>; MAX_CANDIDATES],
    len: usize,
}

impl<T: Real> Default for Candidates<T> {
    fn default() -> Self {
        Self { items: [PlanarCandidate { pose: Se3::identity(), rms: T::zero() }; MAX_CANDIDATES], len: 0 }
    }
}

impl<T: Real> Candidates<T> {
    /// The candidates, best first.
    ///
    /// ```
    /// use pose_core::generic::Candidates;
    /// assert_eq!(Candidates::<f32>::default().as_slice().len(), 0);
    /// ```
    pub fn as_slice(&self) -> &[PlanarCandidate<T>] {
        &self.items[..self.len]
    }

    /// How many.
    ///
    /// ```
    /// use pose_core::generic::Candidates;
    /// assert_eq!(Candidates::<f64>::default().len(), 0);
    /// ```
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are none.
    ///
    /// ```
    /// use pose_core::generic::Candidates;
    /// assert!(Candidates::<f64>::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds `pose` with its RMS error over `pairs` (none when a point is behind the camera).
    fn push_judged<'a, I>(&mut self, pose: Se3<T>, pairs: I)
    where
        I: Iterator<Item = (&'a Vector3<T>, &'a Vector2<T>)>,
        T: 'a,
    {
        if let Some(rms) = reprojection_rms_pairs(&pose, pairs) {
            self.push(pose, rms);
        }
    }

    fn push(&mut self, pose: Se3<T>, rms: T) {
        if self.len < MAX_CANDIDATES && rms.finite() {
            self.items[self.len] = PlanarCandidate { pose, rms };
            self.len += 1;
        }
    }

    /// Best first (insertion sort: at most four).
    fn sort(mut self) -> Result<Self> {
        for i in 1..self.len {
            let mut j = i;
            while j > 0 && self.items[j].rms < self.items[j - 1].rms {
                self.items.swap(j, j - 1);
                j -= 1;
            }
        }
        if self.len == 0 {
            return Err(Error::Degenerate { reason: "no candidate pose in front of the camera" });
        }
        Ok(self)
    }
}

/// Every candidate pose of `method` for 3D points and their normalized image points (see the
/// module docs); `workspace` holds the refinement's ([`crate::refine::workspace_len`] of the
/// method's options; with less, the refined methods fail and nothing panics).
///
/// ```
/// use pose_core::generic::pnp_candidates;
/// use pose_core::method::Method;
/// use pose_core::refine::Options;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.1)).unwrap(), Vector3::new(0.1, -0.1, 4.0));
/// let pts: [Vector3<f64>; 9] = core::array::from_fn(|i| Vector3::new((i % 3) as f64 * 0.5, (i / 3) as f64 * 0.5, 0.0));
/// let m = pts.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
/// let mut ws = [0.0; 9 * 12];
/// let c = pnp_candidates(&pts, &m, Method::Auto, &Options::default(), &mut ws).unwrap();
/// assert_eq!(c.len(), 2);
/// assert!(c.as_slice()[0].pose.rotation.angle_to(&truth.rotation) < 1e-9);
/// // P3P on four points (the first three not on a line): every pose of the first three, the
/// // fourth decides the order.
/// let (p4, m4) = ([pts[0], pts[1], pts[4], pts[8]], [m[0], m[1], m[4], m[8]]);
/// let c = pnp_candidates(&p4, &m4, Method::P3p, &Options::default(), &mut ws).unwrap();
/// assert!(c.as_slice()[0].rms < 1e-12);
/// ```
pub fn pnp_candidates<T: Real>(
    points: &[Vector3<T>],
    normalized: &[Vector2<T>],
    method: Method,
    options: &Options<T>,
    workspace: &mut [T],
) -> Result<Candidates<T>> {
    if points.len() != normalized.len() {
        return Err(Error::LengthMismatch { expected: points.len(), got: normalized.len() });
    }
    if !crate::real::all_finite_vectors(points) || !crate::real::all_finite_vectors(normalized) {
        return Err(Error::NonFinite { what: "points" });
    }
    let pairs = || points.iter().zip(normalized.iter());
    let mut out = Candidates::default();
    match method {
        Method::P3p => {
            if !(3..=4).contains(&points.len()) {
                return Err(Error::InvalidArgument {
                    what: "points",
                    reason: "P3P takes 3 or 4 points (the first three are solved)",
                });
            }
            let w = [points[0], points[1], points[2]];
            let rays =
                [normalized[0].push(T::one()), normalized[1].push(T::one()), normalized[2].push(T::one())];
            for p in crate::p3p::p3p(&w, &rays).as_slice() {
                out.push_judged(*p, pairs());
            }
        }
        Method::PositCoplanar => {
            for s in posit_coplanar(points, normalized, &PositOptions::default())?.solutions {
                out.push_judged(s.pose, pairs());
            }
        }
        Method::Auto if points.len() >= 4 && is_planar(points)? => {
            let problem = Problem::pnp(points, normalized);
            for c in crate::track::planar_branches(points, normalized)? {
                match refine_in(&problem, &c.pose, options, workspace) {
                    Ok(s) => out.push_judged(s.pose, pairs()),
                    Err(_) => out.push(c.pose, c.rms),
                }
            }
        }
        Method::Dlt => out.push_judged(linear_pose(points, normalized)?, pairs()),
        Method::Epnp => out.push_judged(epnp(points, normalized)?, pairs()),
        Method::Posit => out.push_judged(posit(points, normalized, &PositOptions::default())?.pose, pairs()),
        _ => {
            let s = solve_pnp_in(&Problem::pnp(points, normalized), &method.options(options), workspace)?;
            out.push_judged(s.pose, pairs());
        }
    }
    out.sort()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rotation;

    #[test]
    fn candidates_are_sorted_and_bad_input_is_the_cores_error() {
        let truth = Se3::new(
            Rotation::from_rotation_vector(&Vector3::new(0.2, 0.3, -0.1)).unwrap(),
            Vector3::new(0.0, 0.1, 5.0),
        );
        let pts: [Vector3<f64>; 12] = core::array::from_fn(|i| {
            let f = i as f64;
            Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin())
        });
        let m = pts.map(|p| {
            let c = truth * p;
            Vector2::new(c.x / c.z, c.y / c.z)
        });
        let mut ws = [0.0; 12 * 12];
        for method in Method::ALL {
            if method == Method::PositCoplanar {
                continue;
            }
            let (p, q) = if method == Method::P3p { (&pts[..4], &m[..4]) } else { (&pts[..], &m[..]) };
            let c = pnp_candidates(p, q, method, &Options::default(), &mut ws).unwrap();
            let s = c.as_slice();
            assert!(s.windows(2).all(|w| w[0].rms <= w[1].rms), "{method:?}");
            assert!(s[0].pose.rotation.angle_to(&truth.rotation) < 1e-6, "{method:?}");
        }
        assert!(matches!(
            pnp_candidates(&pts, &m[..5], Method::Auto, &Options::default(), &mut ws),
            Err(Error::LengthMismatch { .. })
        ));
        let mut bad = m;
        bad[3].y = f64::NAN;
        assert!(matches!(
            pnp_candidates(&pts, &bad, Method::Auto, &Options::default(), &mut ws),
            Err(Error::NonFinite { .. })
        ));
        assert!(pnp_candidates(&pts, &m, Method::P3p, &Options::default(), &mut ws).is_err());
    }
}
