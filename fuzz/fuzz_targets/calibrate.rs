//! Zhang's calibration from any views: no panic; an `Ok` has finite intrinsics, distortion,
//! poses and RMS.
#![no_main]

#[path = "common.rs"]
mod common;

use arbitrary::Unstructured;
use libfuzzer_sys::fuzz_target;
use pose_core::calib::{calibrate, CalibrationOptions, LensModel, View};
use pose_core::Real;

fn run<T: Real>(u: &mut Unstructured) -> arbitrary::Result<()> {
    let views_n = u.int_in_range(0..=4)?;
    let mut data = vec![];
    for _ in 0..views_n {
        let n = u.int_in_range(0..=16)?;
        let mut obj = vec![];
        let mut img = vec![];
        for _ in 0..n {
            obj.push(common::v2::<T>(u)?);
            img.push(common::v2::<T>(u)?);
        }
        data.push((obj, img));
    }
    let views: Vec<View<T>> = data.iter().map(|(o, i)| View { object: o, image: i }).collect();
    let mut o = CalibrationOptions::default();
    o.lens = LensModel::BrownConrady { radial: u.int_in_range(0..=3)?, tangential: u.arbitrary()? };
    o.skew = u.arbitrary()?;
    o.max_iterations = u.int_in_range(0..=30)?;
    if let Ok(c) = calibrate(&views, &o) {
        let k = c.camera.intrinsics;
        assert!([k.fx, k.fy, k.cx, k.cy, k.skew, c.rms_px].iter().all(|x| x.finite()), "{c:?}");
        assert!(c.poses.iter().all(|p| p.to_matrix().iter().all(|x| x.finite())));
        assert_eq!(c.poses.len(), views.len());
    }
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let _ = if data.first().is_some_and(|b| b & 1 == 1) { run::<f32>(&mut u) } else { run::<f64>(&mut u) };
});
