//! P3P RANSAC from pixels (Python's `solve_pnp_ransac`, the CLI's `--ransac`): no panic; an
//! `Ok` is finite, its RMS is its inliers', and the mask has one flag per point.
#![no_main]

#[path = "common.rs"]
mod common;

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use pose_core::refine::Options;
use pose_core::solve::{ransac_options_px, solve_pnp_ransac_pixels};
use pose_core::Real;

fn run<T: Real>(u: &mut Unstructured) -> arbitrary::Result<()> {
    let Some(cam) = common::camera::<T>(u)? else { return Ok(()) };
    let (p, q) = common::pairs::<T>(u, 60)?;
    let Ok(mut o) = ransac_options_px(&cam, common::num(u)?) else { return Ok(()) };
    o.max_trials = u.int_in_range(1..=300)?;
    o.seed = u.arbitrary()?;
    if let Ok((e, mask)) = solve_pnp_ransac_pixels(&p, &q, &cam, &o, &Options::default()) {
        assert_eq!(mask.len(), p.len());
        let (pi, qi): (Vec<_>, Vec<_>) =
            p.iter().zip(&q).zip(&mask).filter(|(_, m)| **m).map(|((a, b), _)| (*a, *b)).unzip();
        // The sample and one verifying point at least: a consensus below the sample + 3 is
        // every point (4 or 5) or a significant one (OpenCV's minPoints and 19253).
        assert!(pi.len() >= 4, "a consensus of {} points", pi.len());
        common::check_estimate(&cam, &e, &pi, &qi);
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let _ = if data.first().is_some_and(|b| b & 1 == 1) { run::<f32>(&mut u) } else { run::<f64>(&mut u) };
});
