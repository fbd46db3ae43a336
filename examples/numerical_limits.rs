//! How accuracy degrades as the scene moves away and as the noise grows, in f64 and f32 (issue
//! 12): the `auto` solve of 50 points in a unit box, the distance from 1 to 10^4 box sizes, pixel
//! noise from 0 to 10 px, 100 scenes per cell. The lens zooms with the distance (focal length
//! 400 px per unit of distance), so the object always spans about 400 px: what degrades is the
//! perspective (the image tends to an orthographic one), not the resolution.
//!
//! `cargo run --release --example numerical_limits` prints BENCHMARKS.md's tables and writes
//! `benches/figures/numerical_limits.svg`; `-- fisheye` prints only the wide fisheye table (issue
//! 21): OpenCV's fisheye model at 300 px focal length, 60 points on rays up to 85 degrees off
//! axis, solved on the unit sphere.

use plotters::prelude::*;
use posekit::camera::{Camera, Distortion, Fisheye, Intrinsics};
use posekit::nalgebra::{Vector2, Vector3};
use posekit::refine::Options;
use posekit::rng::Rng;
use posekit::solve::{solve_pnp_pixels, Method};
use posekit::{Real, Rotation, Se3};

const RATIOS: [f64; 9] = [1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0, 10000.0];
const NOISES: [f64; 6] = [0.0, 0.5, 1.0, 2.0, 5.0, 10.0];
const SCENES: u64 = 100;
const POINTS: usize = 50;

/// Median rotation error (degrees), median relative translation error, failures.
fn cell<T: Real>(ratio: f64, noise: f64) -> (f64, f64, usize) {
    cell_with::<T>(ratio, noise, &Options::default())
}

/// [`cell`] under other solver options.
fn cell_with<T: Real>(ratio: f64, noise: f64, options: &Options<T>) -> (f64, f64, usize) {
    let (mut rot, mut tra, mut fail) = (vec![], vec![], 0);
    for seed in 0..SCENES {
        let mut rng = Rng::new(seed * 7919 + 1);
        let f = 400.0 * ratio;
        let cam64 = Camera::pinhole(Intrinsics::new(f, f, 320.0, 240.0).unwrap());
        let rv = Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
        let truth = Se3::new(Rotation::from_rotation_vector(&rv).unwrap(), Vector3::new(0.0, 0.0, ratio));
        // The camera at distance `ratio` from the box centre; the closest points stay in front.
        let points: Vec<Vector3<f64>> = (0..POINTS)
            .map(|_| Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5)))
            .collect();
        let pixels: Vec<Vector2<f64>> = points
            .iter()
            .map(|p| {
                let c = truth * p;
                cam64.intrinsics.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z))
                    + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * noise
            })
            .collect();
        let cam =
            Camera::pinhole(Intrinsics::new(T::lit(f), T::lit(f), T::lit(320.0), T::lit(240.0)).unwrap());
        let p: Vec<Vector3<T>> = points.iter().map(|v| v.map(T::lit)).collect();
        let q: Vec<Vector2<T>> = pixels.iter().map(|v| v.map(T::lit)).collect();
        match solve_pnp_pixels(&p, &q, &cam, Method::Auto, options) {
            Ok(e) => {
                let r = e.pose.rotation.matrix().map(|x| x.to_f64());
                let r = Rotation::from_matrix_unchecked(r);
                rot.push(r.angle_to(&truth.rotation).to_degrees());
                let t = e.pose.translation.map(|x| x.to_f64());
                tra.push((t - truth.translation).norm() / ratio);
            }
            Err(_) => fail += 1,
        }
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    (med(&mut rot), med(&mut tra), fail)
}

/// The wide fisheye view: median rotation error (degrees), median translation error relative
/// to the scene's depth (2 units), failures, over [`SCENES`] scenes.
fn fisheye_cell<T: Real>(noise: f64) -> (f64, f64, usize) {
    let (mut rot, mut tra, mut fail) = (vec![], vec![], 0);
    let lens = |k: [f64; 4]| {
        Camera::new(
            Intrinsics::new(T::lit(300.0), T::lit(300.0), T::lit(640.0), T::lit(400.0)).unwrap(),
            Distortion::Fisheye(Fisheye::from_opencv(&k.map(T::lit)).unwrap()),
        )
    };
    let k = [-0.012, 0.021, -0.0043, 0.0011];
    let cam64 = Camera::new(
        Intrinsics::new(300.0, 300.0, 640.0, 400.0).unwrap(),
        Distortion::Fisheye(Fisheye::from_opencv(&k).unwrap()),
    );
    let cam = lens(k);
    for seed in 0..SCENES {
        let mut rng = Rng::new(seed * 7919 + 3);
        let rv = Vector3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
        let truth = Se3::new(Rotation::from_rotation_vector(&rv).unwrap(), Vector3::new(0.1, -0.1, 0.2));
        let points: Vec<Vector3<f64>> = (0..60)
            .map(|i| {
                let theta = 85f64.to_radians() * ((i as f64 + 0.5) / 60.0).sqrt();
                let phi = rng.range(0.0, std::f64::consts::TAU);
                let d = Vector3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
                truth.inverse() * (d * rng.range(1.0, 3.0))
            })
            .collect();
        let pixels: Vec<Vector2<f64>> = points
            .iter()
            .map(|p| {
                cam64.project(&(truth * p), 0).unwrap()
                    + Vector2::new(rng.normal::<f64>(), rng.normal::<f64>()) * noise
            })
            .collect();
        let p: Vec<Vector3<T>> = points.iter().map(|v| v.map(T::lit)).collect();
        let q: Vec<Vector2<T>> = pixels.iter().map(|v| v.map(T::lit)).collect();
        match solve_pnp_pixels(&p, &q, &cam, Method::Auto, &Options::default()) {
            Ok(e) => {
                let r = Rotation::from_matrix_unchecked(e.pose.rotation.matrix().map(|x| x.to_f64()));
                rot.push(r.angle_to(&truth.rotation).to_degrees());
                tra.push((e.pose.translation.map(|x| x.to_f64()) - truth.translation).norm() / 2.0);
            }
            Err(_) => fail += 1,
        }
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    (med(&mut rot), med(&mut tra), fail)
}

fn print_fisheye() {
    println!("\nWide fisheye (rays to 85 degrees, f = 300 px): median rotation error in degrees (median translation error relative to the depth; failures of {SCENES} if any)\n");
    print!("| scalar |");
    for n in NOISES {
        print!(" {n} px |");
    }
    println!("\n|---|{}", "---:|".repeat(NOISES.len()));
    for (name, cells) in [
        ("f64", NOISES.iter().map(|&n| fisheye_cell::<f64>(n)).collect::<Vec<_>>()),
        ("f32", NOISES.iter().map(|&n| fisheye_cell::<f32>(n)).collect::<Vec<_>>()),
    ] {
        print!("| {name} |");
        for (rot, tra, fail) in cells {
            let f = if fail > 0 { format!(", {fail} failed") } else { String::new() };
            print!(" {rot:.2e} ({tra:.1e}{f}) |");
        }
        println!();
    }
}

fn table<T: Real>() -> Vec<Vec<(f64, f64, usize)>> {
    RATIOS.iter().map(|&r| NOISES.iter().map(|&n| cell::<T>(r, n)).collect()).collect()
}

fn print(name: &str, t: &[Vec<(f64, f64, usize)>]) {
    println!("\n{name}: median rotation error in degrees (median translation error relative to the distance; failures of {SCENES} if any)\n");
    print!("| distance / extent |");
    for n in NOISES {
        print!(" {n} px |");
    }
    println!("\n|---:|{}", "---:|".repeat(NOISES.len()));
    for (r, row) in RATIOS.iter().zip(t) {
        print!("| {r} |");
        for (rot, tra, fail) in row {
            let f = if *fail > 0 { format!(", {fail} failed") } else { String::new() };
            print!(" {rot:.2e} ({tra:.1e}{f}) |");
        }
        println!();
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    if std::env::args().any(|a| a == "fisheye") {
        print_fisheye();
        return Ok(());
    }
    let (t64, t32) = (table::<f64>(), table::<f32>());
    print("f64", &t64);
    print("f32", &t32);
    print_fisheye();
    std::fs::create_dir_all("benches/figures")?;
    let root = SVGBackend::new("benches/figures/numerical_limits.svg", (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let all: Vec<f64> = t64.iter().chain(&t32).flatten().map(|c| c.0).filter(|x| *x > 0.0).collect();
    let (lo, hi) = all.iter().fold((f64::MAX, 0f64), |(a, b), &x| (a.min(x), b.max(x)));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Median rotation error against distance / extent (solid f64, dashed f32)",
            ("sans-serif", 18),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((1.0..10000.0).log_scale(), (lo * 0.5..hi * 2.0).log_scale())?;
    chart.configure_mesh().x_desc("distance / extent").y_desc("rotation error (deg)").draw()?;
    for (k, n) in NOISES.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        for (t, dashed) in [(&t64, false), (&t32, true)] {
            let pts: Vec<(f64, f64)> =
                RATIOS.iter().zip(t.iter()).map(|(&r, row)| (r, row[k].0)).filter(|p| p.1 > 0.0).collect();
            if dashed {
                chart.draw_series(DashedLineSeries::new(pts, 6, 4, color.stroke_width(2)))?;
            } else {
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
                    .label(format!("{n} px"))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            }
        }
    }
    chart.configure_series_labels().position(SeriesLabelPosition::UpperLeft).border_style(BLACK).draw()?;
    root.present()?;
    Ok(())
}

/// The working points of an AR phone (distance up to 50 times the object, noise up to 2 px):
/// f32 must do what f64 does there. Run by `cargo test` (the example has `test = true`).
#[cfg(test)]
mod tests {
    use super::{cell, cell_with, fisheye_cell};
    use posekit::refine::Options;

    /// The wide fisheye view in f32 as in f64 (issue 21): no failure, within 1 % at 0.5 to 2 px.
    #[test]
    fn f32_matches_f64_on_a_wide_fisheye_view() {
        for noise in [0.5, 1.0, 2.0] {
            let (r64, t64, f64_failed) = fisheye_cell::<f64>(noise);
            let (r32, t32, f32_failed) = fisheye_cell::<f32>(noise);
            assert_eq!((f64_failed, f32_failed), (0, 0), "noise {noise}");
            assert!(r32 <= r64 * 1.01 + 1e-4, "noise {noise}: f32 {r32} deg, f64 {r64} deg");
            assert!(t32 <= t64 * 1.01 + 1e-6, "noise {noise}: f32 {t32}, f64 {t64}");
        }
    }

    #[test]
    fn f32_matches_f64_at_ar_working_points() {
        // f64's default iterates Gauss-Newton on the updated Jacobian from 30 points (to the
        // optimum); f32's keeps the patent's fixed Jacobian with its polish: f32 is held to
        // f64 under the same iteration (`subset_points = 0`), and f64's default to that.
        let mut patent = Options::<f64>::default();
        patent.subset_points = 0;
        patent.linear_points = Options::<f32>::default().linear_points;
        // The patent as it writes itself, `T1` from every point too: the reference for f64's
        // default (the fixed Jacobian's fixed point moves with `T1`; from 32 of the 50 points
        // its median translation error at ratio 20, 1 px fell 1.2 % below the optimum's).
        let mut written = patent;
        written.linear_points = 0;
        for ratio in [1.0, 5.0, 20.0, 50.0] {
            for noise in [0.5, 1.0, 2.0] {
                let (r64, t64, f64_failed) = cell_with::<f64>(ratio, noise, &patent);
                let (r32, t32, f32_failed) = cell::<f32>(ratio, noise);
                let (g64, h64, default_failed) = cell::<f64>(ratio, noise);
                let (w64, x64, _) = cell_with::<f64>(ratio, noise, &written);
                assert_eq!(
                    (f64_failed, f32_failed, default_failed),
                    (0, 0, 0),
                    "ratio {ratio}, noise {noise}"
                );
                // The noise sets the error (0.05 degrees per 0.5 px here); f32 may add 1 %.
                assert!(
                    r32 <= r64 * 1.01 + 1e-4,
                    "ratio {ratio}, noise {noise}: f32 {r32} deg, f64 {r64} deg"
                );
                assert!(t32 <= t64 * 1.01 + 1e-6, "ratio {ratio}, noise {noise}: f32 {t32}, f64 {t64}");
                // f64's default (at the optimum) is no worse than the patent's iteration.
                assert!(
                    g64 <= w64 * 1.01 + 1e-4 && h64 <= x64 * 1.01 + 1e-6,
                    "ratio {ratio}, noise {noise}: default {g64} {h64}, patent {w64} {x64}"
                );
                // And the physics: 0.11 degrees per pixel of noise at these distances (the table).
                assert!(r64 < 0.12 * noise + 1e-3, "ratio {ratio}, noise {noise}: {r64} deg");
            }
        }
    }
}
