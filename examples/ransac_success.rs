//! How often RANSAC finds the true pose as the share of outliers grows: P3P RANSAC with the
//! fixed-Jacobian refits and the final solve (the firmware's pipeline, `kernels::ransac_frame`),
//! 200 scenes of N = 100 points with 0.5 px of noise per ratio, f64 and f32. A scene counts as
//! found when the estimate is within 1 degree of the truth and keeps no outlier.
//!
//! `cargo run --release --example ransac_success` prints BENCHMARKS.md's table and writes
//! `benches/figures/ransac_success.svg`.

#[allow(dead_code)]
#[path = "firmware-m4/src/kernels.rs"]
mod kernels;

use kernels::{pose_error, ransac_frame, scene, Scene, N_BIG};
use plotters::prelude::*;
use posekit::Real;

const SCENES: u64 = 200;
const RATIOS: [usize; 9] = [0, 10, 20, 30, 40, 50, 60, 70, 80];

/// (share found, median trials) at each ratio.
fn sweep<T: Real>() -> Vec<(f64, usize)> {
    RATIOS
        .iter()
        .map(|&pct| {
            let mut found = 0;
            let mut trials = vec![];
            for seed in 0..SCENES {
                let Ok(s) = scene::<T, N_BIG>(5000 + seed, pct, 0.5) else { continue };
                let s: Scene<T, N_BIG> = s;
                let mut mask = [false; N_BIG];
                let mut scratch = vec![T::zero(); 13 * N_BIG];
                if let Some((pose, t, _)) = ransac_frame(&s, &mut mask, &mut scratch) {
                    let outliers = N_BIG * pct / 100;
                    let clean = !mask[..outliers].iter().any(|m| *m);
                    if clean && pose_error(&pose, &s.truth).0 < T::one() {
                        found += 1;
                    }
                    trials.push(t);
                }
            }
            trials.sort_unstable();
            (found as f64 / SCENES as f64, trials.get(trials.len() / 2).copied().unwrap_or(0))
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (r64, r32) = (sweep::<f64>(), sweep::<f32>());
    println!("| outliers | found, f64 | found, f32 | median trials, f64 | median trials, f32 |");
    println!("|---:|---:|---:|---:|---:|");
    for (k, pct) in RATIOS.iter().enumerate() {
        println!(
            "| {pct} % | {:.1} % | {:.1} % | {} | {} |",
            r64[k].0 * 100.0,
            r32[k].0 * 100.0,
            r64[k].1,
            r32[k].1
        );
    }
    std::fs::create_dir_all("benches/figures")?;
    let root = SVGBackend::new("benches/figures/ransac_success.svg", (800, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "RANSAC: scenes found (of 200, N = 100, 0.5 px) against the outlier share",
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..80.0, 0.0..105.0)?;
    chart.configure_mesh().x_desc("outliers (%)").y_desc("found (%)").draw()?;
    for (k, (label, r)) in [("f64", &r64), ("f32", &r32)].into_iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let pts: Vec<(f64, f64)> =
            RATIOS.iter().zip(r.iter()).map(|(&p, &(f, _))| (p as f64, f * 100.0)).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))?;
    }
    chart.configure_series_labels().position(SeriesLabelPosition::LowerLeft).border_style(BLACK).draw()?;
    root.present()?;
    Ok(())
}
