//! RANSAC (thesis 1.6.3): robust estimation from data with outliers, generic over a small
//! [`Estimator`] trait, used by the P3P pose ([`PnpEstimator`]), the 3D-3D registration
//! ([`RegistrationEstimator`]) and homographies ([`HomographyEstimator`]).
//!
//! The thesis' algorithm: draw a minimal sample, fit, collect the points within the distance
//! threshold `t`; when the consensus reaches `T` points stop and refit on it; after `N` trials
//! refit on the largest consensus set found, or return no model. To it we add what every
//! modern implementation has: the number of trials adapted to the inlier ratio for a
//! confidence (Fischler & Bolles' `log(1 - p) / log(1 - w^s)`), MSAC scoring (Torr &
//! Zisserman 2000: truncated squared residuals instead of a count), local optimization of each
//! new best hypothesis (LO-RANSAC, Chum, Matas & Kittler 2003: refit on its inliers and rescore),
//! scoring that stops as soon as a hypothesis cannot beat the best, and a seeded generator of
//! our own ([`crate::rng::Rng`]) so the same input gives the same answer everywhere.
//! Degenerate samples (collinear or repeated points) are skipped, never returned.
//!
//! No allocator: the caller passes the inlier mask and the scratch the estimator's refit needs
//! ([`Estimator::scratch_len`]); with `alloc`, [`ransac`] and [`solve_pnp_ransac`] make them.

use crate::p3p::p3p;
use crate::planar::homography;
use crate::refine::{refine_validated, subset_stride, workspace_len, Finish, Options, Problem};
use crate::register::register_3d3d;
use crate::rng::Rng;
use crate::{real::all_finite, Error, Real, Result, Se3};
use nalgebra::{Matrix3, Vector2, Vector3};

/// The largest minimal sample of any estimator here.
pub const MAX_SAMPLE: usize = 8;
/// The most models one minimal sample may yield (P3P: 4).
pub const MAX_MODELS: usize = 4;

/// A model that RANSAC can estimate.
///
/// ```
/// use pose_core::ransac::{ransac_in, Estimator, RansacOptions, MAX_MODELS};
/// /// A constant level, one number per sample (the simplest model there is).
/// struct Level<'a>(&'a [f64]);
/// impl Estimator<f64> for Level<'_> {
///     type Model = f64;
///     const SAMPLE_SIZE: usize = 1;
///     fn len(&self) -> usize { self.0.len() }
///     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
///     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
///     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
///         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
///         Some(v.iter().sum::<f64>() / v.len() as f64)
///     }
/// }
/// let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
/// let (r, mask) = { let e = Level(&data); let mut m = vec![false; e.len()]; let mut s = vec![0.0; e.scratch_len()]; (ransac_in(&e, &RansacOptions::new(0.1), &mut m, &mut s).unwrap(), m) };
/// assert_eq!((r.inliers, mask[3], mask[5]), (6, false, false));
/// assert!((r.model - 1.0).abs() < 0.01);
/// ```
pub trait Estimator<T: Real> {
    /// The model.
    type Model: Copy;
    /// Points in a minimal sample.
    const SAMPLE_SIZE: usize;
    /// Fewest inliers a model must gather to be returned: the minimal sample and three points
    /// that verify it. A sample fits itself exactly, so random data always reach the sample
    /// size (the degenerate-scene catalogue's "all pixels outliers" did: a P3P pose from three
    /// unrelated points, returned as a success); three more within 4 px in a 640x480 image
    /// happen by chance about once in 10^5 searches of 20 points. Two exceptions: a consensus
    /// of every point (N = 4 or 5 for PnP), and one that
    /// [`Estimator::chance_inlier_probability`] shows significant.
    const MIN_CONSENSUS: usize = Self::SAMPLE_SIZE + 3;
    /// Number of data points.
    ///
    /// ```
    /// # use pose_core::ransac::{Estimator, MAX_MODELS};
    /// # /// A constant level, one number per sample (the simplest model there is).
    /// # struct Level<'a>(&'a [f64]);
    /// # impl Estimator<f64> for Level<'_> {
    /// #     type Model = f64;
    /// #     const SAMPLE_SIZE: usize = 1;
    /// #     fn len(&self) -> usize { self.0.len() }
    /// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
    /// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
    /// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
    /// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    /// #         Some(v.iter().sum::<f64>() / v.len() as f64)
    /// #     }
    /// # }
    /// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
    /// assert_eq!(Level(&data).len(), 8);
    /// ```
    fn len(&self) -> usize;
    /// `true` when there are no data points.
    ///
    /// ```
    /// # use pose_core::ransac::{Estimator, MAX_MODELS};
    /// # /// A constant level, one number per sample (the simplest model there is).
    /// # struct Level<'a>(&'a [f64]);
    /// # impl Estimator<f64> for Level<'_> {
    /// #     type Model = f64;
    /// #     const SAMPLE_SIZE: usize = 1;
    /// #     fn len(&self) -> usize { self.0.len() }
    /// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
    /// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
    /// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
    /// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    /// #         Some(v.iter().sum::<f64>() / v.len() as f64)
    /// #     }
    /// # }
    /// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
    /// assert!(Level(&[]).is_empty() && !Level(&data).is_empty());
    /// ```
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// `true` when a sample cannot determine a model (collinear, repeated points).
    ///
    /// ```
    /// # use pose_core::ransac::{Estimator, MAX_MODELS};
    /// # /// A constant level, one number per sample (the simplest model there is).
    /// # struct Level<'a>(&'a [f64]);
    /// # impl Estimator<f64> for Level<'_> {
    /// #     type Model = f64;
    /// #     const SAMPLE_SIZE: usize = 1;
    /// #     fn len(&self) -> usize { self.0.len() }
    /// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
    /// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
    /// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
    /// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    /// #         Some(v.iter().sum::<f64>() / v.len() as f64)
    /// #     }
    /// # }
    /// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
    /// assert!(!Level(&data).is_degenerate(&[0])); // the default: no sample is degenerate
    /// ```
    fn is_degenerate(&self, _sample: &[usize]) -> bool {
        false
    }
    /// The models of a minimal sample, written to `out`; returns how many.
    ///
    /// ```
    /// # use pose_core::ransac::{Estimator, MAX_MODELS};
    /// # /// A constant level, one number per sample (the simplest model there is).
    /// # struct Level<'a>(&'a [f64]);
    /// # impl Estimator<f64> for Level<'_> {
    /// #     type Model = f64;
    /// #     const SAMPLE_SIZE: usize = 1;
    /// #     fn len(&self) -> usize { self.0.len() }
    /// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
    /// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
    /// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
    /// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    /// #         Some(v.iter().sum::<f64>() / v.len() as f64)
    /// #     }
    /// # }
    /// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
    /// let mut out = [None; MAX_MODELS];
    /// assert_eq!(Level(&data).fit(&[3], &mut out), 1);
    /// assert_eq!(out[0], Some(7.0));
    /// ```
    fn fit(&self, sample: &[usize], out: &mut [Option<Self::Model>; MAX_MODELS]) -> usize;
    /// The squared residual of point `i` (in the squared threshold's units).
    ///
    /// ```
    /// # use pose_core::ransac::{Estimator, MAX_MODELS};
    /// # /// A constant level, one number per sample (the simplest model there is).
    /// # struct Level<'a>(&'a [f64]);
    /// # impl Estimator<f64> for Level<'_> {
    /// #     type Model = f64;
    /// #     const SAMPLE_SIZE: usize = 1;
    /// #     fn len(&self) -> usize { self.0.len() }
    /// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
    /// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
    /// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
    /// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    /// #         Some(v.iter().sum::<f64>() / v.len() as f64)
    /// #     }
    /// # }
    /// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
    /// assert!((Level(&data).residual(&1.0, 3) - 36.0).abs() < 1e-12); // squared
    /// ```
    fn residual(&self, model: &Self::Model, i: usize) -> T;
    /// The squared residuals of the points from `start`, one per element of `out` (the
    /// scoring's blocks; an estimator can compute them in SIMD lanes). By default
    /// [`Estimator::residual`] one at a time.
    ///
    /// ```
    /// # use pose_core::ransac::{Estimator, MAX_MODELS};
    /// # /// A constant level, one number per sample (the simplest model there is).
    /// # struct Level<'a>(&'a [f64]);
    /// # impl Estimator<f64> for Level<'_> {
    /// #     type Model = f64;
    /// #     const SAMPLE_SIZE: usize = 1;
    /// #     fn len(&self) -> usize { self.0.len() }
    /// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
    /// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
    /// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
    /// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    /// #         Some(v.iter().sum::<f64>() / v.len() as f64)
    /// #     }
    /// # }
    /// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
    /// let mut r = [0.0; 3];
    /// Level(&data).residuals(&1.0, 3, &mut r);
    /// assert!((r[0] - 36.0).abs() < 1e-12 && (r[2] - 16.0).abs() < 1e-12);
    /// ```
    fn residuals(&self, model: &Self::Model, start: usize, out: &mut [T]) {
        for (k, r) in out.iter_mut().enumerate() {
            *r = self.residual(model, start + k);
        }
    }
    /// Numbers of scratch [`Estimator::refit`] needs.
    ///
    /// ```
    /// # use pose_core::ransac::{Estimator, MAX_MODELS};
    /// # /// A constant level, one number per sample (the simplest model there is).
    /// # struct Level<'a>(&'a [f64]);
    /// # impl Estimator<f64> for Level<'_> {
    /// #     type Model = f64;
    /// #     const SAMPLE_SIZE: usize = 1;
    /// #     fn len(&self) -> usize { self.0.len() }
    /// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
    /// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
    /// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
    /// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    /// #         Some(v.iter().sum::<f64>() / v.len() as f64)
    /// #     }
    /// # }
    /// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
    /// assert_eq!(Level(&data).scratch_len(), 0); // the default
    /// ```
    fn scratch_len(&self) -> usize {
        0
    }
    /// The probability that a point unrelated to a model lies within the squared threshold
    /// `threshold2` of it by chance, when the estimator can tell (image points: the
    /// threshold's disc over the area the observations cover). With it, a consensus smaller
    /// than [`Estimator::MIN_CONSENSUS`] is accepted when it is significant: fewer than one
    /// consensus as large is expected by chance over the trials made (the number of false
    /// alarms of Moisan & Stival 2004, "a contrario" RANSAC). `None`, the default, requires
    /// `MIN_CONSENSUS`.
    ///
    /// ```
    /// # use pose_core::ransac::{Estimator, MAX_MODELS};
    /// # /// A constant level, one number per sample (the simplest model there is).
    /// # struct Level<'a>(&'a [f64]);
    /// # impl Estimator<f64> for Level<'_> {
    /// #     type Model = f64;
    /// #     const SAMPLE_SIZE: usize = 1;
    /// #     fn len(&self) -> usize { self.0.len() }
    /// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
    /// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
    /// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
    /// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    /// #         Some(v.iter().sum::<f64>() / v.len() as f64)
    /// #     }
    /// # }
    /// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
    /// assert_eq!(Level(&data).chance_inlier_probability(0.01), None); // the default
    /// ```
    fn chance_inlier_probability(&self, _threshold2: T) -> Option<T> {
        None
    }
    /// The model refitted on the points marked in `inliers`, starting from `model`.
    ///
    /// ```
    /// # use pose_core::ransac::{Estimator, MAX_MODELS};
    /// # /// A constant level, one number per sample (the simplest model there is).
    /// # struct Level<'a>(&'a [f64]);
    /// # impl Estimator<f64> for Level<'_> {
    /// #     type Model = f64;
    /// #     const SAMPLE_SIZE: usize = 1;
    /// #     fn len(&self) -> usize { self.0.len() }
    /// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
    /// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
    /// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
    /// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    /// #         Some(v.iter().sum::<f64>() / v.len() as f64)
    /// #     }
    /// # }
    /// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
    /// let inl = [true, true, true, false, true, false, true, true];
    /// assert!((Level(&data).refit(&1.0, &inl, &mut []).unwrap() - 1.0).abs() < 1e-12);
    /// ```
    fn refit(&self, model: &Self::Model, inliers: &[bool], scratch: &mut [T]) -> Option<Self::Model>;
    /// The local optimization's refit (LO-RANSAC), which is only scored: it may stop short of
    /// the least-squares optimum (PnP: on an evenly spaced subset of a large consensus, the
    /// whole problem's standard errors away); the final refit is [`Estimator::refit`]. By
    /// default `refit`.
    ///
    /// ```
    /// # use pose_core::ransac::{Estimator, MAX_MODELS};
    /// # /// A constant level, one number per sample (the simplest model there is).
    /// # struct Level<'a>(&'a [f64]);
    /// # impl Estimator<f64> for Level<'_> {
    /// #     type Model = f64;
    /// #     const SAMPLE_SIZE: usize = 1;
    /// #     fn len(&self) -> usize { self.0.len() }
    /// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
    /// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
    /// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
    /// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
    /// #         Some(v.iter().sum::<f64>() / v.len() as f64)
    /// #     }
    /// # }
    /// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
    /// let inl = [true, true, true, false, true, false, true, true];
    /// let e = Level(&data);
    /// assert_eq!(e.refit_local(&1.0, &inl, &mut []), e.refit(&1.0, &inl, &mut [])); // the default
    /// ```
    fn refit_local(&self, model: &Self::Model, inliers: &[bool], scratch: &mut [T]) -> Option<Self::Model> {
        self.refit(model, inliers, scratch)
    }
    /// Whether [`Estimator::refit_local`] stops short of [`Estimator::refit`] on this data
    /// (then the final consensus gets a full refit too). By default `false`.
    ///
    /// ```
    /// use pose_core::ransac::{Estimator, PnpEstimator};
    /// use nalgebra::{Vector2, Vector3};
    /// let p: Vec<_> = (0..600).map(|i| Vector3::new((i as f64).sin(), (i as f64).cos(), 5.0)).collect();
    /// let m: Vec<_> = p.iter().map(|q| Vector2::new(q.x / q.z, q.y / q.z)).collect();
    /// // 600 points: the refinement iterates on a subset, which the local refit stops at.
    /// assert!(PnpEstimator::new(&p, &m).unwrap().refits_locally());
    /// assert!(!PnpEstimator::new(&p[..100], &m[..100]).unwrap().refits_locally());
    /// ```
    fn refits_locally(&self) -> bool {
        false
    }
}

/// How hypotheses are scored.
///
/// ```
/// use pose_core::ransac::{RansacOptions, Scoring};
/// let mut o = RansacOptions::<f64>::new(0.01);
/// assert_eq!(o.scoring, Scoring::Msac);
/// o.scoring = Scoring::Ransac; // count inliers only, as the thesis does
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scoring {
    /// The number of inliers (the thesis' consensus set).
    Ransac,
    /// `sum min(r^2, t^2)`, which also prefers tighter inliers.
    Msac,
}

/// RANSAC's parameters. Every default lives here.
///
/// ```
/// use pose_core::ransac::RansacOptions;
/// let o = RansacOptions::<f64>::new(2.0 / 800.0);
/// assert_eq!(o.confidence, 0.999);
/// assert_eq!(o.max_trials, 10_000);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct RansacOptions<T> {
    /// The thesis' `t`: a point is an inlier when its residual is at most `t` (so its squared
    /// residual at most `t^2`). For the pose estimator, in normalized image units (pixels over
    /// the focal length).
    pub threshold: T,
    /// The thesis' `T`: stop as soon as a hypothesis has this many inliers (`None`: never).
    pub consensus: Option<usize>,
    /// The thesis' `N`: trials at most.
    pub max_trials: usize,
    /// Trials at least (before the adaptive count may stop the search).
    pub min_trials: usize,
    /// Probability of having drawn at least one all-inlier sample when the search stops.
    pub confidence: T,
    /// Counting or MSAC.
    pub scoring: Scoring,
    /// Local optimization of each new best hypothesis.
    pub local_optimization: bool,
    /// Fewer inliers than this at the end is no model (at least [`Estimator::MIN_CONSENSUS`]).
    pub min_inliers: usize,
    /// The generator's seed.
    pub seed: u64,
}

impl<T: Real> RansacOptions<T> {
    /// Defaults for a threshold: confidence 0.999, at most 10 000 trials, MSAC scoring, local
    /// optimization on, no early consensus, seed 0.
    ///
    /// ```
    /// use pose_core::ransac::RansacOptions;
    /// let o = RansacOptions::<f64>::new(4.0 / 800.0); // 4 px at f = 800, in normalized units
    /// assert!(o.confidence > 0.99 && o.local_optimization && o.max_trials >= o.min_trials);
    /// ```
    pub fn new(threshold: T) -> Self {
        Self {
            threshold,
            consensus: None,
            max_trials: 10_000,
            min_trials: 0,
            confidence: T::lit(0.999),
            scoring: Scoring::Msac,
            local_optimization: true,
            min_inliers: 0,
            seed: 0,
        }
    }

    /// Checks the options as [`ransac_in`] does before it starts, so that a face can report a
    /// bad option once rather than on every frame: a finite threshold `> 0`, a confidence in
    /// `(0, 1)`.
    ///
    /// ```
    /// use pose_core::ransac::RansacOptions;
    /// let mut o = RansacOptions::<f64>::new(0.005);
    /// assert!(o.validate().is_ok());
    /// o.confidence = 1.0;
    /// assert!(o.validate().is_err());
    /// ```
    pub fn validate(&self) -> crate::Result<()> {
        if !(self.threshold.finite() && self.threshold > T::zero()) {
            return Err(Error::InvalidArgument { what: "threshold", reason: "must be finite and > 0" });
        }
        if !(self.confidence > T::zero() && self.confidence < T::one()) {
            return Err(Error::InvalidArgument { what: "confidence", reason: "must be in (0, 1)" });
        }
        Ok(())
    }
}

/// The result of a RANSAC search.
///
/// ```
/// # use pose_core::ransac::{Estimator, MAX_MODELS};
/// # /// A constant level, one number per sample (the simplest model there is).
/// # struct Level<'a>(&'a [f64]);
/// # impl Estimator<f64> for Level<'_> {
/// #     type Model = f64;
/// #     const SAMPLE_SIZE: usize = 1;
/// #     fn len(&self) -> usize { self.0.len() }
/// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
/// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
/// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
/// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
/// #         Some(v.iter().sum::<f64>() / v.len() as f64)
/// #     }
/// # }
/// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
/// use pose_core::ransac::{ransac_in, Estimator as _, RansacOptions};
/// let (r, _) = { let e = Level(&data); let mut m = vec![false; e.len()]; let mut s = vec![0.0; e.scratch_len()]; (ransac_in(&e, &RansacOptions::new(0.1), &mut m, &mut s).unwrap(), m) };
/// assert!(r.trials >= 1 && r.inliers == 6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RansacResult<M> {
    /// The refitted best model.
    pub model: M,
    /// Its inliers (also marked in the caller's mask).
    pub inliers: usize,
    /// Trials run.
    pub trials: usize,
}

/// Trials needed for `confidence` with inlier ratio `w` and sample size `s`.
fn trials_needed<T: Real>(confidence: T, w: T, s: usize) -> usize {
    let ws = w.powi(s as i32);
    if !(ws > T::zero()) {
        return usize::MAX;
    }
    if ws >= T::one() {
        return 0;
    }
    let k = (T::one() - confidence).ln() / (T::one() - ws).ln();
    if !k.finite() || k > T::lit(1e9) {
        usize::MAX
    } else {
        k.ceil().to_count()
    }
}

/// A uniformly random sample of `k` distinct indices below `n` (rejection; `k` is small).
fn draw(rng: &mut Rng, n: usize, k: usize, out: &mut [usize; MAX_SAMPLE]) {
    let mut i = 0;
    while i < k {
        let c = rng.below(n);
        if !out[..i].contains(&c) {
            out[i] = c;
            i += 1;
        }
    }
}

/// Points of the pre-test ([`pretest_rejects`]), drawn with replacement.
const PRETEST: usize = 64;

/// The pre-test applies from this many points (at 300 the early exit of `score` came about
/// as soon, and the winners paid the pre-test on top: 1.59 -> 1.62 M instructions; at 1000 it
/// saved 13 %); not on 32-bit ARM, whose RANSAC runs on tens of points.
const PRETEST_FROM: usize = if cfg!(target_arch = "arm") { usize::MAX } else { 8 * PRETEST };

/// Whether a model's score on [`PRETEST`] points drawn at random shows that it cannot beat
/// `bound` over all `n`: each point scores in `[0, cap]` (`t2` for MSAC, 1 for RANSAC), so by
/// Hoeffding's inequality a model whose whole score is at most `bound` exceeds
/// `m (bound / n + 0.27 cap)` on `m` i.i.d. points with probability below `exp(-2 m 0.27^2)` =
/// 1e-4. A wrong hypothesis (most of them: a contaminated sample, or P3P's other roots) scores
/// near `cap` on nearly every point and is rejected after 64 residuals instead of a third of
/// the data (at N = 10,000, scoring was a third of RANSAC). The points are random, not the
/// first ones, so that the order of the data does not matter.
fn pretest_rejects<T: Real, E: Estimator<T>>(
    est: &E,
    m: &E::Model,
    t2: T,
    scoring: Scoring,
    bound: T,
    idx: &[usize; PRETEST],
) -> bool {
    let cap = match scoring {
        Scoring::Ransac => T::one(),
        Scoring::Msac => t2,
    };
    let k = T::from_count(PRETEST);
    let limit = k * (bound / T::from_count(est.len()) + T::lit(0.27) * cap);
    let s = idx.iter().fold(T::zero(), |s, &i| s + point_score(scoring, est.residual(m, i), t2));
    s > limit
}

/// One point's share of a model's score: RANSAC counts an outlier, MSAC adds the squared
/// residual capped at `t2`. A NaN residual scores as an outlier.
#[inline]
fn point_score<T: Real>(scoring: Scoring, r: T, t2: T) -> T {
    let inside = r <= t2;
    match (scoring, inside) {
        (Scoring::Ransac, true) => T::zero(),
        (Scoring::Ransac, false) => T::one(),
        (Scoring::Msac, true) => r,
        (Scoring::Msac, false) => t2,
    }
}

/// Score of a model (lower is better) and its inlier count; stops early (returning `None`)
/// once it cannot beat `bound`.
fn score<T: Real, E: Estimator<T>>(
    est: &E,
    m: &E::Model,
    t2: T,
    scoring: Scoring,
    bound: T,
) -> Option<(T, usize)> {
    let n = est.len();
    let mut s = T::zero();
    let mut inl = 0usize;
    let mut r = [T::zero(); BLOCK];
    for start in (0..n).step_by(BLOCK) {
        let r = &mut r[..BLOCK.min(n - start)];
        est.residuals(m, start, r);
        for r in r.iter() {
            inl += (*r <= t2) as usize; // NaN residuals count as outliers
            s += point_score(scoring, *r, t2);
        }
        // The early exit once a block: a hypothesis that cannot win stops within a block of
        // where it would one at a time, with the same verdict (the score only grows).
        if s > bound {
            return None;
        }
    }
    Some((s, inl))
}

/// How many points `m` explains within the threshold.
fn consensus<T: Real, E: Estimator<T>>(est: &E, m: &E::Model, t2: T) -> usize {
    let n = est.len();
    let mut c = 0;
    let mut r = [T::zero(); BLOCK];
    for start in (0..n).step_by(BLOCK) {
        let r = &mut r[..BLOCK.min(n - start)];
        est.residuals(m, start, r);
        c += r.iter().filter(|r| **r <= t2).count();
    }
    c
}

/// Residuals are scored in blocks of this many points ([`Estimator::residuals`]). One on
/// 32-bit ARM: the Cortex-M FPU is scalar, and a block would only delay the early exit.
const BLOCK: usize = if cfg!(target_arch = "arm") { 1 } else { 64 };

fn mark<T: Real, E: Estimator<T>>(est: &E, m: &E::Model, t2: T, mask: &mut [bool]) -> usize {
    let mut c = 0;
    let mut r = [T::zero(); BLOCK];
    for (k, block) in mask.chunks_mut(BLOCK).enumerate() {
        let r = &mut r[..block.len()];
        est.residuals(m, k * BLOCK, r);
        for (b, r) in block.iter_mut().zip(r.iter()) {
            *b = *r <= t2;
            c += *b as usize;
        }
    }
    c
}

/// RANSAC with the caller's inlier mask (length `est.len()`) and scratch
/// (`est.scratch_len()`). See the module docs.
///
/// ```
/// use pose_core::ransac::{ransac_in, RansacOptions, RegistrationEstimator};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 1.0)).unwrap(), Vector3::new(1.0, 2.0, 3.0));
/// let src: Vec<Vector3<f64>> = (0..40).map(|i| { let f = i as f64; Vector3::new(f.sin(), (0.7 * f).cos(), 0.1 * f) }).collect();
/// let mut dst: Vec<Vector3<f64>> = src.iter().map(|p| truth * p).collect();
/// for i in (0..40).step_by(4) { dst[i] += Vector3::new(5.0, -3.0, 2.0); } // 25 % outliers
/// let est = RegistrationEstimator::new(&src, &dst).unwrap();
/// let mut mask = vec![false; 40];
/// let mut scratch = vec![0.0; 40 * 19];
/// let r = ransac_in(&est, &RansacOptions::new(1e-6), &mut mask, &mut scratch).unwrap();
/// assert_eq!(r.inliers, 30);
/// assert!(r.model.rotation.angle_to(&truth.rotation) < 1e-12);
/// ```
pub fn ransac_in<T: Real, E: Estimator<T>>(
    est: &E,
    opt: &RansacOptions<T>,
    mask: &mut [bool],
    scratch: &mut [T],
) -> Result<RansacResult<E::Model>> {
    let n = est.len();
    let s = E::SAMPLE_SIZE;
    if s > MAX_SAMPLE {
        return Err(Error::InvalidArgument { what: "estimator", reason: "sample size above MAX_SAMPLE" });
    }
    if n < s {
        return Err(Error::TooFewPoints { needed: s, got: n });
    }
    if mask.len() != n {
        return Err(Error::LengthMismatch { expected: n, got: mask.len() });
    }
    if scratch.len() < est.scratch_len() {
        return Err(Error::InvalidArgument {
            what: "scratch",
            reason: "shorter than the estimator's scratch_len()",
        });
    }
    opt.validate()?;
    let t2 = opt.threshold * opt.threshold;
    let mut rng = Rng::new(opt.seed);
    let mut best: Option<(T, usize, E::Model)> = None;
    let mut needed = opt.max_trials;
    let mut trials = 0;
    let mut sample = [0usize; MAX_SAMPLE];
    let mut models = [None; MAX_MODELS];
    // The pre-test's points, from a generator of their own: the samples drawn are the same
    // with and without it.
    let mut pretest = [0usize; PRETEST];
    if n >= PRETEST_FROM {
        let mut r = Rng::new(opt.seed ^ 0x9e37_79b9_7f4a_7c15);
        pretest.iter_mut().for_each(|i| *i = r.below(n));
    }
    // Degenerate samples do not count as trials, but a data set of nothing else must end.
    let mut draws = 0usize;
    let max_draws = opt.max_trials.saturating_mul(10).max(100);
    while trials < needed.max(opt.min_trials).min(opt.max_trials) && draws < max_draws {
        draws += 1;
        draw(&mut rng, n, s, &mut sample);
        if est.is_degenerate(&sample[..s]) {
            continue;
        }
        trials += 1;
        models.iter_mut().for_each(|m| *m = None);
        let k = est.fit(&sample[..s], &mut models);
        for m in models.iter().take(k).flatten() {
            let bound = best.map_or(T::max_value().unwrap_or(T::one() / T::EPS), |b| b.0);
            if best.is_some()
                && n >= PRETEST_FROM
                && pretest_rejects(est, m, t2, opt.scoring, bound, &pretest)
            {
                continue;
            }
            let Some((sc, inl)) = score(est, m, t2, opt.scoring, bound) else { continue };
            let mut cand = (sc, inl, *m);
            if opt.local_optimization && inl >= E::MIN_CONSENSUS.min(n) {
                // LO: refit on the hypothesis' inliers, keep it if it scores better. Not below
                // the consensus an answer needs (unless that is every point): the first
                // hypotheses of a search are often the sample alone, whose refit over 10,000
                // points with 4 of them weighted was 40 % of a RANSAC solve; the
                // final refit and the refinement still run on whatever wins.
                for _ in 0..2 {
                    mark(est, &cand.2, t2, mask);
                    let Some(r) = est.refit_local(&cand.2, mask, scratch) else { break };
                    match score(est, &r, t2, opt.scoring, cand.0) {
                        Some((s2, i2)) if s2 < cand.0 => cand = (s2, i2, r),
                        _ => break,
                    }
                }
            }
            if best.is_none_or(|b| cand.0 < b.0) {
                best = Some(cand);
                needed = trials_needed(opt.confidence, T::from_count(cand.1) / T::from_count(n), s);
            }
        }
        if let (Some(c), Some(b)) = (opt.consensus, best) {
            if b.1 >= c {
                break;
            }
        }
    }
    let Some((_, _, model)) = best else {
        return Err(Error::NoConsensus { best: 0, needed: opt.min_inliers.max(E::MIN_CONSENSUS) });
    };
    // The thesis' final step: refit on the largest consensus set, re-collecting it (up to
    // twice) with the local refit, which places the model to within its noise, then once
    // with the full refit on the set that no longer changes (at N = 10,000 two full refits
    // were a fifth of RANSAC). Each refit is kept only if its consensus is at least as large.
    let mut model = model;
    let mut count = mark(est, &model, t2, mask);
    for round in 0..3 {
        if count < s {
            break;
        }
        let last = round == 2;
        let refit =
            if last { est.refit(&model, mask, scratch) } else { est.refit_local(&model, mask, scratch) };
        let Some(r) = refit else { break };
        let mut tmp = count;
        if consensus(est, &r, t2) >= tmp {
            model = r;
            tmp = mark(est, &model, t2, mask);
        }
        if last {
            count = tmp;
            break;
        }
        if tmp == count {
            // Stable: the full refit on it, where the local one was not already that.
            if !est.refits_locally() {
                break;
            }
            if let Some(r) = est.refit(&model, mask, scratch) {
                if consensus(est, &r, t2) >= count {
                    model = r;
                    count = mark(est, &model, t2, mask);
                }
            }
            break;
        }
        count = tmp;
    }
    let needed_inliers = opt.min_inliers.max(E::MIN_CONSENSUS);
    // Below MIN_CONSENSUS: accepted when every point agrees (N = 4, 5: nothing to reject, and
    // the caller's acceptance test judges the fit, as OpenCV's minimal kernels on 4 or 5
    // points do) or when the consensus is significant.
    let all = count == n && n > s;
    if count < needed_inliers && !(count >= opt.min_inliers && (all || significant(est, count, trials, t2))) {
        return Err(Error::NoConsensus { best: count, needed: needed_inliers });
    }
    Ok(RansacResult { model, inliers: count, trials })
}

/// Whether a consensus of `count` (below [`Estimator::MIN_CONSENSUS`]) is unlikely to be
/// chance: the expected number of consensus sets as large from unrelated points over `trials`
/// samples of [`MAX_MODELS`] models, `trials MAX_MODELS C(n - s, k) p^k` with `k = count - s`
/// verifying points, is below one. OpenCV's `minPoints` (4 and 5 exact points) and issue-19253
/// (5 inliers of 6) tests pass; 20 random pixels in a 640x480 image at 4 px do not
/// (`p = 1.6e-4`: one verifying point is expected by chance in 2.8 of 1000 trials' worth).
fn significant<T: Real, E: Estimator<T>>(est: &E, count: usize, trials: usize, t2: T) -> bool {
    let (n, s) = (est.len(), E::SAMPLE_SIZE);
    let Some(p) = est.chance_inlier_probability(t2) else { return false };
    if count <= s || !(p >= T::zero()) {
        return false;
    }
    let k = count - s;
    let mut nfa = T::from_count(trials.max(1) * MAX_MODELS);
    for j in 0..k {
        // C(n - s, k) p^k, one factor at a time: (n - s - j) / (j + 1) * p.
        nfa *= T::from_count(n - s - j) / T::from_count(j + 1) * p;
    }
    nfa < T::one()
}

/// [`ransac_in`] with the mask and scratch it allocates (feature `alloc`); returns the mask.
///
/// ```
/// # use pose_core::ransac::{Estimator, MAX_MODELS};
/// # /// A constant level, one number per sample (the simplest model there is).
/// # struct Level<'a>(&'a [f64]);
/// # impl Estimator<f64> for Level<'_> {
/// #     type Model = f64;
/// #     const SAMPLE_SIZE: usize = 1;
/// #     fn len(&self) -> usize { self.0.len() }
/// #     fn fit(&self, s: &[usize], out: &mut [Option<f64>; MAX_MODELS]) -> usize { out[0] = Some(self.0[s[0]]); 1 }
/// #     fn residual(&self, m: &f64, i: usize) -> f64 { (self.0[i] - m).powi(2) }
/// #     fn refit(&self, _m: &f64, inl: &[bool], _s: &mut [f64]) -> Option<f64> {
/// #         let v: Vec<f64> = self.0.iter().zip(inl).filter(|(_, k)| **k).map(|(x, _)| *x).collect();
/// #         Some(v.iter().sum::<f64>() / v.len() as f64)
/// #     }
/// # }
/// # let data = [1.0, 1.02, 0.98, 7.0, 1.01, -3.0, 0.99, 1.0];
/// use pose_core::ransac::{ransac, RansacOptions};
/// let (r, mask) = ransac(&Level(&data), &RansacOptions::new(0.1)).unwrap();
/// assert_eq!(mask.iter().filter(|m| **m).count(), r.inliers);
/// ```
#[cfg(feature = "alloc")]
pub fn ransac<T: Real, E: Estimator<T>>(
    est: &E,
    opt: &RansacOptions<T>,
) -> Result<(RansacResult<E::Model>, alloc::vec::Vec<bool>)> {
    let mut mask = alloc::vec![false; est.len()];
    let mut scratch = alloc::vec![T::zero(); est.scratch_len()];
    let r = ransac_in(est, opt, &mut mask, &mut scratch)?;
    Ok((r, mask))
}

fn check_pairs<T: Real, const A: usize, const B: usize>(
    a: &[nalgebra::SVector<T, A>],
    b: &[nalgebra::SVector<T, B>],
) -> Result<()> {
    if a.len() != b.len() {
        return Err(Error::LengthMismatch { expected: a.len(), got: b.len() });
    }
    if a.iter().any(|p| !all_finite(p.as_slice())) || b.iter().any(|p| !all_finite(p.as_slice())) {
        return Err(Error::NonFinite { what: "correspondences" });
    }
    Ok(())
}

/// `true` when three points are (nearly) collinear or repeated.
fn collinear<T: Real>(a: &Vector3<T>, b: &Vector3<T>, c: &Vector3<T>) -> bool {
    let (u, v) = (b - a, c - a);
    let cross = u.cross(&v).norm_squared();
    let tol = T::degeneracy_tolerance();
    !(cross > tol * tol * u.norm_squared() * v.norm_squared())
}

/// The P3P pose from 2D-3D correspondences (normalized image points), refitted with the
/// patent's solver (`Options`, by default the fixed-Jacobian Gauss-Newton) on the consensus
/// set; residuals are squared reprojection errors in normalized units.
///
/// ```
/// use pose_core::ransac::{ransac_in, Estimator as _, PnpEstimator, RansacOptions};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts: Vec<Vector3<f64>> = (0..30).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let mut m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// for i in (0..30).step_by(5) { m[i] += Vector2::new(0.05, -0.04); } // 6 outliers
/// let (r, mask) = { let e = PnpEstimator::new(&pts, &m).unwrap(); let mut m = vec![false; e.len()]; let mut s = vec![0.0; e.scratch_len()]; (ransac_in(&e, &RansacOptions::new(4.0 / 800.0), &mut m, &mut s).unwrap(), m) };
/// assert!(r.inliers == 24 && !mask[0] && r.model.rotation.angle_to(&truth.rotation) < 1e-9);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct PnpEstimator<'a, T> {
    points: &'a [Vector3<T>],
    normalized: &'a [Vector2<T>],
    refine: Options<T>,
}

impl<'a, T: Real> PnpEstimator<'a, T> {
    /// From points and normalized image points (checked for lengths and finiteness; at least
    /// four, since three fit up to four poses).
    ///
    /// ```
    /// use pose_core::ransac::PnpEstimator;
    /// use nalgebra::{Vector2, Vector3};
    /// assert!(PnpEstimator::new(&[Vector3::<f64>::zeros(); 3], &[Vector2::zeros(); 2]).is_err()); // lengths differ
    /// ```
    pub fn new(points: &'a [Vector3<T>], normalized: &'a [Vector2<T>]) -> Result<Self> {
        check_pairs(points, normalized)?;
        // A minimal sample of three fits up to four poses exactly: without a fourth point the
        // consensus cannot tell them apart (the degenerate-scene catalogue).
        if points.len() < 4 {
            return Err(Error::TooFewPoints { needed: 4, got: points.len() });
        }
        Ok(Self { points, normalized, refine: Options::default() })
    }
    /// With other solver options for the refits.
    ///
    /// ```
    /// use pose_core::ransac::PnpEstimator;
    /// use pose_core::refine::Options;
    /// use nalgebra::{Vector2, Vector3};
    /// let (p, m) = ([Vector3::<f64>::new(0.0, 0.0, 1.0); 4], [Vector2::zeros(); 4]);
    /// // Refit the consensus with the updated-Jacobian LM instead of the fixed-Jacobian default.
    /// let _est = PnpEstimator::new(&p, &m).unwrap().with_refine(Options::method("lm").unwrap());
    /// ```
    pub fn with_refine(mut self, o: Options<T>) -> Self {
        self.refine = o;
        self
    }
}

impl<T: Real> Estimator<T> for PnpEstimator<'_, T> {
    type Model = Se3<T>;
    const SAMPLE_SIZE: usize = 3;
    fn len(&self) -> usize {
        self.points.len()
    }
    fn is_degenerate(&self, s: &[usize]) -> bool {
        let (a, b, c) = (self.points[s[0]], self.points[s[1]], self.points[s[2]]);
        let (ma, mb, mc) = (self.normalized[s[0]], self.normalized[s[1]], self.normalized[s[2]]);
        collinear(&a, &b, &c) || collinear(&ma.push(T::one()), &mb.push(T::one()), &mc.push(T::one()))
    }
    fn fit(&self, s: &[usize], out: &mut [Option<Se3<T>>; MAX_MODELS]) -> usize {
        let world = [self.points[s[0]], self.points[s[1]], self.points[s[2]]];
        let rays = [
            self.normalized[s[0]].push(T::one()),
            self.normalized[s[1]].push(T::one()),
            self.normalized[s[2]].push(T::one()),
        ];
        let sols = p3p(&world, &rays);
        for (k, p) in sols.as_slice().iter().enumerate() {
            out[k] = Some(*p);
        }
        sols.len
    }
    #[inline]
    fn residual(&self, m: &Se3<T>, i: usize) -> T {
        let q = m.transform_point(&self.points[i]);
        if !(q.z > T::zero()) {
            return T::max_value().unwrap_or(T::one() / T::EPS);
        }
        let iz = T::one() / q.z;
        let (dx, dy) = (q.x * iz - self.normalized[i].x, q.y * iz - self.normalized[i].y);
        dx * dx + dy * dy
    }
    /// In lanes: the compiler vectorises this loop across points, where `residual` is one
    /// point at a time (scoring was a third of RANSAC at N = 10,000). The same residual as
    /// `residual` (the block test checks it); `residual` keeps its own form because
    /// delegating to a block of one cost 3 % of RANSAC at N = 1000.
    fn residuals(&self, m: &Se3<T>, start: usize, out: &mut [T]) {
        let r = m.rotation.matrix();
        let t = m.translation;
        let big = T::max_value().unwrap_or(T::one() / T::EPS);
        let pts = &self.points[start..start + out.len()];
        let obs = &self.normalized[start..start + out.len()];
        for ((o, p), q) in out.iter_mut().zip(pts).zip(obs) {
            let x = r[(0, 0)] * p.x + r[(0, 1)] * p.y + r[(0, 2)] * p.z + t.x;
            let y = r[(1, 0)] * p.x + r[(1, 1)] * p.y + r[(1, 2)] * p.z + t.y;
            let z = r[(2, 0)] * p.x + r[(2, 1)] * p.y + r[(2, 2)] * p.z + t.z;
            let iz = T::one() / z;
            let (dx, dy) = (x * iz - q.x, y * iz - q.y);
            let d = dx * dx + dy * dy;
            *o = if z > T::zero() { d } else { big };
        }
    }
    fn scratch_len(&self) -> usize {
        // The refits are weighted (by the inlier mask), which the subset of
        // `Options::subset_points` never takes: the stored Jacobian of every point.
        let p = Problem::pnp(self.points, self.normalized);
        self.len() + workspace_len(&p, &Options { subset_points: 0, ..self.refine })
    }
    /// The threshold's disc over the bounding box of the normalized image points (at most 1).
    fn chance_inlier_probability(&self, threshold2: T) -> Option<T> {
        let (mut lo, mut hi) = (self.normalized[0], self.normalized[0]);
        for m in self.normalized {
            lo = lo.inf(m);
            hi = hi.sup(m);
        }
        let area = (hi.x - lo.x) * (hi.y - lo.y);
        let p = T::pi() * threshold2 / area;
        Some(if p.finite() { p.min(T::one()) } else { T::one() })
    }
    fn refit(&self, m: &Se3<T>, inliers: &[bool], scratch: &mut [T]) -> Option<Se3<T>> {
        self.refit_with(m, inliers, scratch, Finish::Every)
    }
    /// On a large consensus, the refinement's subset phase alone (about 256 evenly spaced
    /// points, the inliers weighted 1): its pose is a few of the consensus' standard errors
    /// from the optimum, which changes which points score as inliers by less than the noise,
    /// and saves the finish's two passes over every point (at N = 10,000 each local refit was
    /// four of them).
    fn refit_local(&self, m: &Se3<T>, inliers: &[bool], scratch: &mut [T]) -> Option<Se3<T>> {
        self.refit_with(m, inliers, scratch, Finish::SubsetOnly)
    }
    fn refits_locally(&self) -> bool {
        subset_stride(self.len(), &self.refine).is_some()
    }
}

impl<T: Real> PnpEstimator<'_, T> {
    /// [`Estimator::refit`] and [`Estimator::refit_local`]: the points were checked by `new`
    /// and the weights are 0 or 1, so the refinement skips its validation (three passes over
    /// every point a refit).
    fn refit_with(&self, m: &Se3<T>, inliers: &[bool], scratch: &mut [T], finish: Finish) -> Option<Se3<T>> {
        let n = self.len();
        let count = inliers.iter().filter(|b| **b).count();
        if count <= SMALL_REFIT && count < n {
            // A small consensus (a search's first hypotheses): its points gathered, so that the
            // refinement's passes do not walk every point for a handful of weights (measured:
            // two 7-point refits over 10,000 were 40 % of a RANSAC solve).
            let mut p3 = [Vector3::zeros(); SMALL_REFIT];
            let mut p2 = [Vector2::zeros(); SMALL_REFIT];
            for (k, i) in (0..n).filter(|&i| inliers[i]).enumerate() {
                p3[k] = self.points[i];
                p2[k] = self.normalized[i];
            }
            let p = Problem::pnp(&p3[..count], &p2[..count]);
            return refine_validated(&p, m, &self.refine, &mut scratch[n..], finish).ok().map(|s| s.pose);
        }
        let (w, ws) = scratch.split_at_mut(n);
        for (x, b) in w.iter_mut().zip(inliers) {
            *x = if *b { T::one() } else { T::zero() };
        }
        let p = Problem::pnp(self.points, self.normalized).with_weights(w);
        refine_validated(&p, m, &self.refine, ws, finish).ok().map(|s| s.pose)
    }
}

/// Consensus sets up to this size are refitted from a gathered copy on the stack (24 bytes a
/// point in f32, 40 in f64).
const SMALL_REFIT: usize = 32;

/// 3D-3D registration `target ~ T source` from 3 pairs (Kabsch), refitted by the weighted
/// closed form and then the patent's solver on the consensus set; residuals are squared
/// distances.
///
/// ```
/// use pose_core::ransac::{ransac_in, Estimator as _, RansacOptions, RegistrationEstimator};
/// use pose_core::{Rotation, Se3};
/// use nalgebra::Vector3;
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 1.0)).unwrap(), Vector3::new(1.0, 2.0, 3.0));
/// let src: Vec<Vector3<f64>> = (0..20).map(|i| { let f = i as f64; Vector3::new(f.sin(), (0.7 * f).cos(), 0.1 * f) }).collect();
/// let mut dst: Vec<Vector3<f64>> = src.iter().map(|p| truth * p).collect();
/// dst[7] += Vector3::new(1.0, 0.0, 0.0);
/// let (r, mask) = { let e = RegistrationEstimator::new(&src, &dst).unwrap(); let mut m = vec![false; e.len()]; let mut s = vec![0.0; e.scratch_len()]; (ransac_in(&e, &RansacOptions::new(1e-6), &mut m, &mut s).unwrap(), m) };
/// assert!(!mask[7] && r.inliers == 19);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct RegistrationEstimator<'a, T> {
    source: &'a [Vector3<T>],
    target: &'a [Vector3<T>],
}

impl<'a, T: Real> RegistrationEstimator<'a, T> {
    /// From the two point sets (checked for lengths and finiteness).
    ///
    /// ```
    /// use pose_core::ransac::RegistrationEstimator;
    /// use nalgebra::Vector3;
    /// assert!(RegistrationEstimator::new(&[Vector3::new(f64::NAN, 0.0, 0.0)], &[Vector3::zeros()]).is_err());
    /// ```
    pub fn new(source: &'a [Vector3<T>], target: &'a [Vector3<T>]) -> Result<Self> {
        check_pairs(source, target)?;
        Ok(Self { source, target })
    }
}

impl<T: Real> Estimator<T> for RegistrationEstimator<'_, T> {
    type Model = Se3<T>;
    const SAMPLE_SIZE: usize = 3;
    fn len(&self) -> usize {
        self.source.len()
    }
    fn is_degenerate(&self, s: &[usize]) -> bool {
        collinear(&self.source[s[0]], &self.source[s[1]], &self.source[s[2]])
            || collinear(&self.target[s[0]], &self.target[s[1]], &self.target[s[2]])
    }
    fn fit(&self, s: &[usize], out: &mut [Option<Se3<T>>; MAX_MODELS]) -> usize {
        let a = [self.source[s[0]], self.source[s[1]], self.source[s[2]]];
        let b = [self.target[s[0]], self.target[s[1]], self.target[s[2]]];
        match register_3d3d(&a, &b, None) {
            Ok(t) => {
                out[0] = Some(t);
                1
            }
            Err(_) => 0,
        }
    }
    #[inline]
    fn residual(&self, m: &Se3<T>, i: usize) -> T {
        (m.transform_point(&self.source[i]) - self.target[i]).norm_squared()
    }
    fn scratch_len(&self) -> usize {
        self.len()
    }
    fn refit(&self, _m: &Se3<T>, inliers: &[bool], scratch: &mut [T]) -> Option<Se3<T>> {
        let w = &mut scratch[..self.len()];
        for (x, b) in w.iter_mut().zip(inliers) {
            *x = if *b { T::one() } else { T::zero() };
        }
        // The weighted closed form is the least-squares optimum of the 3D-3D problem.
        register_3d3d(self.source, self.target, Some(w)).ok()
    }
}

/// A homography `image ~ H plane` from 4 pairs; residuals are squared transfer errors in the
/// image; the refit is the normalized DLT on the consensus set.
///
/// ```
/// use pose_core::ransac::{ransac_in, Estimator as _, HomographyEstimator, RansacOptions};
/// use nalgebra::{Matrix3, Vector2};
/// let h = Matrix3::new(1.1, 0.1, 0.2, -0.05, 0.9, 0.1, 0.01, 0.02, 1.0);
/// let plane: Vec<Vector2<f64>> = (0..16).map(|i| Vector2::new((i % 4) as f64, (i / 4) as f64)).collect();
/// let mut image: Vec<Vector2<f64>> = plane.iter().map(|p| { let q = h * p.push(1.0); Vector2::new(q.x / q.z, q.y / q.z) }).collect();
/// image[5] += Vector2::new(0.5, 0.5);
/// let (r, mask) = { let e = HomographyEstimator::new(&plane, &image).unwrap(); let mut m = vec![false; e.len()]; let mut s = vec![0.0; e.scratch_len()]; (ransac_in(&e, &RansacOptions::new(1e-6), &mut m, &mut s).unwrap(), m) };
/// assert!(!mask[5] && r.inliers == 15);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct HomographyEstimator<'a, T> {
    plane: &'a [Vector2<T>],
    image: &'a [Vector2<T>],
}

impl<'a, T: Real> HomographyEstimator<'a, T> {
    /// From plane and image points (checked for lengths and finiteness).
    ///
    /// ```
    /// use pose_core::ransac::HomographyEstimator;
    /// use nalgebra::Vector2;
    /// assert!(HomographyEstimator::new(&[Vector2::<f64>::zeros(); 4], &[Vector2::zeros(); 5]).is_err());
    /// ```
    pub fn new(plane: &'a [Vector2<T>], image: &'a [Vector2<T>]) -> Result<Self> {
        check_pairs(plane, image)?;
        Ok(Self { plane, image })
    }
}

impl<T: Real> Estimator<T> for HomographyEstimator<'_, T> {
    type Model = Matrix3<T>;
    const SAMPLE_SIZE: usize = 4;
    fn len(&self) -> usize {
        self.plane.len()
    }
    fn is_degenerate(&self, s: &[usize]) -> bool {
        // Any three of the four collinear, in the plane or in the image.
        let h = |v: &Vector2<T>| v.push(T::one());
        for skip in 0..4 {
            let idx: [usize; 3] = core::array::from_fn(|k| s[if k >= skip { k + 1 } else { k }]);
            if collinear(&h(&self.plane[idx[0]]), &h(&self.plane[idx[1]]), &h(&self.plane[idx[2]]))
                || collinear(&h(&self.image[idx[0]]), &h(&self.image[idx[1]]), &h(&self.image[idx[2]]))
            {
                return true;
            }
        }
        false
    }
    fn fit(&self, s: &[usize], out: &mut [Option<Matrix3<T>>; MAX_MODELS]) -> usize {
        let p: [Vector2<T>; 4] = core::array::from_fn(|k| self.plane[s[k]]);
        let q: [Vector2<T>; 4] = core::array::from_fn(|k| self.image[s[k]]);
        match homography(&p, &q) {
            Ok(h) => {
                out[0] = Some(h);
                1
            }
            Err(_) => 0,
        }
    }
    #[inline]
    fn residual(&self, h: &Matrix3<T>, i: usize) -> T {
        let p = h * self.plane[i].push(T::one());
        if !(p.z.abs() > T::zero()) {
            return T::max_value().unwrap_or(T::one() / T::EPS);
        }
        (Vector2::new(p.x / p.z, p.y / p.z) - self.image[i]).norm_squared()
    }
    fn refit(&self, h: &Matrix3<T>, inliers: &[bool], _scratch: &mut [T]) -> Option<Matrix3<T>> {
        // The normalized DLT over the inliers, without a buffer: zero rows for the others are
        // not possible in a homogeneous system, so the inliers are streamed instead.
        crate::planar::homography_masked(self.plane, self.image, inliers).ok().or(Some(*h))
    }
}

/// The default RANSAC inlier threshold of the faces, in pixels (a few times the 1 px noise of a
/// corner detector; the thesis leaves `t` to the user).
pub const DEFAULT_RANSAC_THRESHOLD_PX: f64 = 4.0;

/// RANSAC options with the threshold given in pixels, converted for `camera` (divided by the
/// geometric mean focal length); the other fields keep [`RansacOptions::new`]'s defaults.
///
/// ```
/// use pose_core::ransac::{ransac_options_px, DEFAULT_RANSAC_THRESHOLD_PX};
/// use pose_core::camera::{Camera, Intrinsics};
/// let cam = Camera::pinhole(Intrinsics::new(800.0, 800.0, 320.0, 240.0).unwrap());
/// assert_eq!(ransac_options_px(&cam, DEFAULT_RANSAC_THRESHOLD_PX).unwrap().threshold, 4.0 / 800.0);
/// assert!(ransac_options_px(&cam, 0.0).is_err());
/// ```
pub fn ransac_options_px<T: Real>(
    camera: &crate::camera::Camera<T>,
    threshold_px: T,
) -> Result<RansacOptions<T>> {
    if !(threshold_px.finite() && threshold_px > T::zero()) {
        return Err(Error::InvalidArgument { what: "threshold_px", reason: "must be finite and positive" });
    }
    let k = camera.intrinsics;
    Ok(RansacOptions::new(threshold_px / (k.fx * k.fy).fsqrt()))
}

/// P3P RANSAC on 2D-3D correspondences, then the patent's solver on the consensus set (0/1
/// weights), in the caller's buffers: `mask` holds one flag per point, `scratch`
/// [`Estimator::scratch_len`] of a [`PnpEstimator`] (the weights, then the fixed Jacobian;
/// nothing in it is meant to be read afterwards). What a firmware runs per frame, and what
/// [`solve_pnp_ransac`] runs after allocating the two buffers: both return the same pose.
///
/// A planar target has two poses that both explain its image (IPPE): when the consensus is
/// coplanar, both IPPE poses of the inliers are refined too and the lowest cost wins; `mask`
/// and the result's `inliers` are then rescored against the returned pose. Otherwise `mask`
/// is RANSAC's consensus set.
///
/// ```
/// use pose_core::ransac::{solve_pnp_ransac_in, RansacOptions};
/// use pose_core::refine::Options;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts: [Vector3<f64>; 30] = core::array::from_fn(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) });
/// let mut m = pts.map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) });
/// m[2] += Vector2::new(0.05, -0.04);
/// let (mut mask, mut scratch) = ([false; 30], [0.0; 30 * 13]);
/// let (s, r) = solve_pnp_ransac_in(&pts, &m, &RansacOptions::new(4.0 / 800.0), &Options::default(), &mut mask, &mut scratch).unwrap();
/// assert!(!mask[2] && r.inliers == 29 && s.pose.rotation.angle_to(&truth.rotation) < 1e-10);
/// ```
pub fn solve_pnp_ransac_in<T: Real>(
    points: &[Vector3<T>],
    normalized: &[Vector2<T>],
    options: &RansacOptions<T>,
    refine: &Options<T>,
    mask: &mut [bool],
    scratch: &mut [T],
) -> Result<(crate::refine::Solution<T>, RansacResult<Se3<T>>)> {
    let est = PnpEstimator::new(points, normalized)?.with_refine(*refine);
    let mut r = ransac_in(&est, options, mask, scratch)?;
    let (w, ws) = scratch.split_at_mut(points.len());
    for (x, m) in w.iter_mut().zip(mask.iter()) {
        *x = if *m { T::one() } else { T::zero() };
    }
    let p = Problem::pnp(points, normalized).with_weights(w);
    // The points passed PnpEstimator::new's checks and the weights are 0 or 1: no validation
    // (three passes over every point).
    let mut sol = refine_validated(&p, &r.model, refine, ws, Finish::Every)?;
    if let Ok(cands) = crate::planar::planar_pose_masked(points, normalized, mask) {
        for c in cands {
            if let Ok(alt) = refine_validated(&p, &c.pose, refine, ws, Finish::Every) {
                if alt.cost < sol.cost * (T::one() - T::EPS.fsqrt()) {
                    sol = alt;
                }
            }
        }
        let t2 = options.threshold * options.threshold;
        let mut count = 0;
        for (i, m) in mask.iter_mut().enumerate() {
            *m = est.residual(&sol.pose, i) <= t2;
            count += *m as usize;
        }
        r.inliers = count;
    }
    Ok((sol, r))
}

/// P3P RANSAC on 2D-3D correspondences then the patent's solver on the inliers (feature
/// `alloc`): [`solve_pnp_ransac_in`] with buffers it allocates. Returns the refined solution
/// and the inlier mask.
///
/// ```
/// use pose_core::ransac::{solve_pnp_ransac, RansacOptions};
/// use pose_core::refine::Options;
/// use pose_core::{Rotation, Se3};
/// use nalgebra::{Vector2, Vector3};
/// let truth = Se3::new(Rotation::from_rotation_vector(&Vector3::new(0.1, 0.2, -0.1)).unwrap(), Vector3::new(0.1, 0.0, 5.0));
/// let pts: Vec<Vector3<f64>> = (0..30).map(|i| { let f = i as f64; Vector3::new(f.sin(), (1.7 * f).cos(), (0.3 * f).sin()) }).collect();
/// let mut m: Vec<Vector2<f64>> = pts.iter().map(|p| { let c = truth * p; Vector2::new(c.x / c.z, c.y / c.z) }).collect();
/// m[2] += Vector2::new(0.05, -0.04);
/// let (s, mask) = solve_pnp_ransac(&pts, &m, &RansacOptions::new(4.0 / 800.0), &Options::default()).unwrap();
/// assert!(!mask[2] && s.pose.rotation.angle_to(&truth.rotation) < 1e-10);
/// ```
#[cfg(feature = "alloc")]
pub fn solve_pnp_ransac<T: Real>(
    points: &[Vector3<T>],
    normalized: &[Vector2<T>],
    options: &RansacOptions<T>,
    refine: &Options<T>,
) -> Result<(crate::refine::Solution<T>, alloc::vec::Vec<bool>)> {
    let est = PnpEstimator::new(points, normalized)?.with_refine(*refine);
    let mut mask = alloc::vec![false; points.len()];
    let mut scratch = alloc::vec![T::zero(); est.scratch_len()];
    let (sol, _) = solve_pnp_ransac_in(points, normalized, options, refine, &mut mask, &mut scratch)?;
    Ok((sol, mask))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rotation;

    /// The pre-test keeps a model that can win and rejects wrong ones: over 2000 draws of its
    /// points, the true pose of a scene with 30 % outliers is never rejected against a bound
    /// of its own full score (Hoeffding allows one in 10,000), and a pose 10 degrees off (its points 20 px and more from theirs) is
    /// rejected against the true pose's score every time. The outliers are the first 30 % of
    /// the points, so a test on the first points would reject the true pose.
    #[test]
    fn pretest_keeps_the_winner_and_rejects_the_wrong() {
        let mut rng = Rng::new(5);
        let truth = Se3::new(rng.rotation::<f64>(), Vector3::new(0.1, -0.2, 6.0));
        let n = 2000;
        let pts: [Vector3<f64>; 2000] = core::array::from_fn(|_| {
            Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
        });
        let m: [Vector2<f64>; 2000] = core::array::from_fn(|i| {
            if i < 600 {
                Vector2::new(rng.range(-0.4, 0.4), rng.range(-0.3, 0.3))
            } else {
                let c = truth.transform_point(&pts[i]);
                Vector2::new(c.x / c.z + rng.normal::<f64>() / 800.0, c.y / c.z + rng.normal::<f64>() / 800.0)
            }
        });
        let est = PnpEstimator::new(&pts, &m).unwrap();
        let t2 = (4.0f64 / 800.0).powi(2);
        let off = Se3::new(
            Rotation::from_rotation_vector(&Vector3::new(0.0, 10f64.to_radians(), 0.0)).unwrap()
                * truth.rotation,
            truth.translation,
        );
        for scoring in [Scoring::Msac, Scoring::Ransac] {
            let (bound, _) = score(&est, &truth, t2, scoring, f64::MAX).unwrap();
            let (mut kept, mut rejected) = (0, 0);
            for seed in 0..2000 {
                let mut r = Rng::new(seed);
                let idx: [usize; PRETEST] = core::array::from_fn(|_| r.below(n));
                kept += !pretest_rejects(&est, &truth, t2, scoring, bound, &idx) as usize;
                rejected += pretest_rejects(&est, &off, t2, scoring, bound, &idx) as usize;
            }
            assert_eq!((kept, rejected), (2000, 2000), "{scoring:?}");
        }
    }
}
