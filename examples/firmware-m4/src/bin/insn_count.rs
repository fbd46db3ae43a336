//! Runs every kernel of `kernels` once between the markers, in f32 then in f64 (software
//! floating point on the M4), and prints what `scripts/arm_report.py` needs besides the trace:
//! the markers' addresses, each kernel's digest and RANSAC's trial counts.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::hprintln;
use panic_semihosting as _;
use posekit::Real;
use posekit_firmware_m4::kernels::{self, Bench, NAMES};

fn run<T: Real>() -> bool {
    let Ok(mut b) = Bench::<T>::new() else {
        hprintln!("{}: the scenes could not be built", T::NAME);
        return false;
    };
    let mut out = [T::zero(); NAMES.len()];
    if !kernels::measure_all(&mut b, &mut out) {
        hprintln!("{}: workspace too small", T::NAME);
        return false;
    }
    for (name, v) in NAMES.iter().zip(&out) {
        hprintln!("digest {} {} {:e}", T::NAME, name, v.to_f64());
    }
    hprintln!("ransac {} trials {} inliers {}", T::NAME, b.ransac_trials, b.ransac_inliers);
    true
}

#[entry]
fn main() -> ! {
    hprintln!("marker_begin {:#x}", kernels::posekit_marker_begin as *const () as usize);
    hprintln!("marker_end {:#x}", kernels::posekit_marker_end as *const () as usize);
    let ok = run::<f32>() && run::<f64>();
    posekit_firmware_m4::exit(ok)
}
