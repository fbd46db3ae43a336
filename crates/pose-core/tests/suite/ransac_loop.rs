//! RANSAC's own parts, each on its own, on the simplest estimator there is (a constant level,
//! one number per sample), so that every count can be worked out by hand: the adaptive trial
//! count (Fischler and Bolles' `ceil(log(1 - p) / log(1 - w^s))`), the thesis' consensus size
//! `T` (stop at the first hypothesis with `T` inliers, thesis 1.6.3), and the local
//! optimisation (the refit of a hypothesis on its inliers, which raises the inlier ratio that
//! the trial count is computed from), in f64 and f32.
#![cfg(feature = "alloc")]

use pose_core::ransac::{ransac, Estimator, RansacOptions, Scoring, MAX_MODELS};
use pose_core::Real;

/// A constant level: the model is a number, a point's residual its squared distance to it.
struct Level<'a, T>(&'a [T]);

impl<T: Real> Estimator<T> for Level<'_, T> {
    type Model = T;
    const SAMPLE_SIZE: usize = 1;
    fn len(&self) -> usize {
        self.0.len()
    }
    fn fit(&self, s: &[usize], out: &mut [Option<T>; MAX_MODELS]) -> usize {
        out[0] = Some(self.0[s[0]]);
        1
    }
    fn residual(&self, m: &T, i: usize) -> T {
        (self.0[i] - *m) * (self.0[i] - *m)
    }
    fn refit(&self, _m: &T, inliers: &[bool], _scratch: &mut [T]) -> Option<T> {
        let (mut s, mut k) = (T::zero(), 0);
        for (x, _) in self.0.iter().zip(inliers).filter(|(_, i)| **i) {
            s += *x;
            k += 1;
        }
        (k > 0).then(|| s / T::from_count(k))
    }
}

/// 70 inliers spread evenly over `1 +- spread`, then 30 outliers from 5 to 34.
fn data<T: Real>(spread: f64) -> Vec<T> {
    let inliers = (0..70).map(|i| 1.0 + spread * (2.0 * i as f64 / 69.0 - 1.0));
    let outliers = (0..30).map(|i| 5.0 + i as f64);
    inliers.chain(outliers).map(T::lit).collect()
}

fn options<T: Real>(threshold: f64, confidence: f64) -> RansacOptions<T> {
    let mut o = RansacOptions::new(T::lit(threshold));
    o.confidence = T::lit(confidence);
    o.scoring = Scoring::Ransac;
    o.seed = 3;
    o
}

/// `ceil(log(1 - p) / log(1 - w))` for a sample of one.
fn by_hand(confidence: f64, w: f64) -> usize {
    ((1.0 - confidence).ln() / (1.0 - w).ln()).ceil() as usize
}

macro_rules! suite {
    ($m:ident, $t:ty) => {
        mod $m {
            use super::*;
            type T = $t;

            #[test]
            fn adaptive_trial_count_is_fischler_and_bolles() {
                // Every inlier within the threshold of every other: the first inlier sample
                // finds all 70, w = 0.7, and the search stops at the count the formula gives
                // (6 at p = 0.999, 12 at p = 1 - 1e-6); seed 3 draws an inlier first.
                let d = data::<T>(0.02);
                for (p, want) in [(0.999, 6), (1.0 - 1e-6, 12)] {
                    let (r, mask) = ransac(&Level(&d), &options::<T>(0.1, p)).unwrap();
                    assert_eq!(by_hand(p, 0.7), want);
                    assert_eq!((r.trials, r.inliers), (want, 70), "confidence {p}");
                    assert!(mask[..70].iter().all(|m| *m) && !mask[70..].iter().any(|m| *m));
                }
            }

            #[test]
            fn consensus_size_t_stops_the_search_at_the_first_hypothesis_that_reaches_it() {
                let d = data::<T>(0.02);
                let adaptive = ransac(&Level(&d), &options::<T>(0.1, 1.0 - 1e-6)).unwrap().0.trials;
                // T = 50: the first inlier hypothesis (70 inliers) ends the search.
                let mut o = options::<T>(0.1, 1.0 - 1e-6);
                o.consensus = Some(50);
                let (r, _) = ransac(&Level(&d), &o).unwrap();
                assert_eq!((r.trials, r.inliers), (1, 70), "seed 3's first sample is an inlier");
                // T above what any hypothesis reaches: the adaptive count decides, as without T.
                o.consensus = Some(71);
                assert_eq!(ransac(&Level(&d), &o).unwrap().0.trials, adaptive);
                assert!(adaptive > 1);
            }

            #[test]
            fn local_optimisation_raises_the_inlier_ratio_and_cuts_the_trials() {
                // Inliers over 1 +- 0.095 with a threshold of 0.1: a sample off centre sees only
                // part of them (an edge sample half); its refit on them moves towards the
                // centre and sees more. With LO the trial count is computed from that larger
                // ratio, so over 50 seeds the searches with LO run fewer trials in all
                // (measured: 318 against 354, f64 and f32 alike).
                let d = data::<T>(0.095);
                let (mut with, mut without) = (0, 0);
                for seed in 0..50 {
                    let mut o = options::<T>(0.1, 0.999);
                    o.seed = seed;
                    o.local_optimization = true;
                    let (a, _) = ransac(&Level(&d), &o).unwrap();
                    o.local_optimization = false;
                    let (b, _) = ransac(&Level(&d), &o).unwrap();
                    // Both end on the same consensus: the final refit re-collects it either way.
                    assert_eq!((a.inliers, b.inliers), (70, 70), "seed {seed}");
                    assert!((a.model.to_f64() - 1.0).abs() < 1e-3);
                    with += a.trials;
                    without += b.trials;
                }
                println!("{}: trials over 50 searches, with LO {with}, without {without}", T::NAME);
                assert!(with < without, "LO {with} trials, without {without}");
            }
        }
    };
}

suite!(f64_suite, f64);
suite!(f32_suite, f32);
