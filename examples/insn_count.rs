//! The instruction-count kernels of the Cortex-M4 firmware (`examples/firmware-m4/src/kernels.rs`,
//! included here) on the host's instruction set, and the f32-against-f64 accuracy table.
//!
//! ```text
//! cargo run --release --example insn_count               every kernel between the markers, f32 then f64
//! cargo run --release --example insn_count -- only f32 K  kernel K alone (callgrind collects `timed`)
//! cargo run --release --example insn_count -- accuracy    f32 against f64 and the truth, 200 scenes each
//! ```
//! `scripts/arm_report.py` runs it under `qemu-aarch64` and valgrind's callgrind.

#[allow(dead_code)]
#[path = "firmware-m4/src/kernels.rs"]
mod kernels;

use kernels::{pose_error, ransac_frame, scene, solve_frame, Bench, Scene, NAMES};
use posekit::Real;
use std::process::ExitCode;

fn measure<T: Real>() -> Result<(), String> {
    let mut b = Bench::<T>::new().map_err(|e| e.to_string())?;
    let mut out = [T::zero(); NAMES.len()];
    if !kernels::measure_all(&mut b, &mut out) {
        return Err("workspace too small".into());
    }
    for (name, v) in NAMES.iter().zip(&out) {
        println!("digest {} {} {:e}", T::NAME, name, v.to_f64());
    }
    println!("ransac {} trials {} inliers {}", T::NAME, b.ransac_trials, b.ransac_inliers);
    Ok(())
}

fn only<T: Real>(k: usize) -> Result<(), String> {
    let mut b = Bench::<T>::new().map_err(|e| e.to_string())?;
    let v = kernels::timed(std::hint::black_box(k), &mut b);
    println!("digest {} {} {:e}", T::NAME, NAMES[k], v.to_f64());
    Ok(())
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

/// One row of the accuracy table: `SCENES` scenes of `N` points, solved in both types.
fn accuracy_row<const N: usize>(
    label: &str,
    outliers: usize,
    noise: f64,
    ransac: bool,
) -> Result<(), String> {
    const SCENES: u64 = 200;
    let (mut e64, mut e32, mut dr, mut dt) = (vec![], vec![], vec![], vec![]);
    let mut fail = [0usize; 2];
    for seed in 0..SCENES {
        let s64: Scene<f64, N> = scene(1000 + seed, outliers, noise).map_err(|e| e.to_string())?;
        let s32: Scene<f32, N> = scene(1000 + seed, outliers, noise).map_err(|e| e.to_string())?;
        let (mut m64, mut w64) = (vec![false; N], vec![0.0f64; 13 * N]);
        let (mut m32, mut w32) = (vec![false; N], vec![0.0f32; 13 * N]);
        let (p64, p32) = if ransac {
            (
                ransac_frame(&s64, &mut m64, &mut w64).map(|r| r.0),
                ransac_frame(&s32, &mut m32, &mut w32).map(|r| r.0),
            )
        } else {
            (solve_frame(&s64, &mut w64), solve_frame(&s32, &mut w32))
        };
        let (Some(p64), Some(p32)) = (p64, p32) else {
            fail[0] += p64.is_none() as usize;
            fail[1] += p32.is_none() as usize;
            continue;
        };
        e64.push(pose_error(&p64, &s64.truth).0);
        e32.push(pose_error(&p32, &s32.truth).0 as f64);
        let p32_64 = kernels::cast_pose::<f32, f64>(&p32).map_err(|e| e.to_string())?;
        let (r, t) = pose_error(&p32_64, &p64);
        dr.push(r);
        dt.push(t);
    }
    println!(
        "accuracy | {label} | {:.4} | {:.4} | {:.4} | {:.4} | {:.1e} | {:.1e} | {:.1e} | {}/{}",
        percentile(&mut e64, 0.5),
        percentile(&mut e32, 0.5),
        percentile(&mut e64, 0.95),
        percentile(&mut e32, 0.95),
        percentile(&mut dr, 0.5),
        percentile(&mut dr, 1.0),
        percentile(&mut dt, 1.0),
        fail[0],
        fail[1]
    );
    Ok(())
}

fn accuracy() -> Result<(), String> {
    accuracy_row::<20>("solve N = 20, 0.5 px", 0, 0.5, false)?;
    accuracy_row::<20>("solve N = 20, 2 px", 0, 2.0, false)?;
    accuracy_row::<100>("solve N = 100, 0.5 px", 0, 0.5, false)?;
    accuracy_row::<100>("solve N = 100, 2 px", 0, 2.0, false)?;
    accuracy_row::<100>("RANSAC N = 100, 30 % outliers, 0.5 px", 30, 0.5, true)?;
    accuracy_row::<100>("RANSAC N = 100, 30 % outliers, 2 px", 30, 2.0, true)?;
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let r = match args.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        [] => {
            println!("marker_begin {:#x}", kernels::posekit_marker_begin as *const () as usize);
            println!("marker_end {:#x}", kernels::posekit_marker_end as *const () as usize);
            measure::<f32>().and_then(|_| measure::<f64>())
        }
        ["accuracy"] => accuracy(),
        ["only", t, k] => match (t, k.parse::<usize>()) {
            (&"f32", Ok(k)) if k < NAMES.len() => only::<f32>(k),
            (&"f64", Ok(k)) if k < NAMES.len() => only::<f64>(k),
            _ => Err(format!("expected `only f32|f64 K` with K below {}", NAMES.len())),
        },
        _ => Err("usage: insn_count [accuracy | only f32|f64 K]".into()),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("insn_count: {e}");
            ExitCode::from(2)
        }
    }
}
