//! The parametrization paper's three experiments (Bergamini & Kamlofsky, seed
//! `001_fde3c592847c96d9.txt`, section 4), rerun on posekit's ten formulations.
//!
//! ```text
//! cargo run --release --example reproduce_paper                 full run, tables on stdout
//! cargo run --release --example reproduce_paper -- --quick      CI's short run (same code, fewer repeats)
//! cargo run --release --example reproduce_paper -- --write      full run; BENCHMARKS.md and its figure updated
//! ```
//!
//! 1. Fig. 1: CPU time of 5000 random rotations, each turning a random cloud of N points, per
//!    formulation (`Parametrization::rotate_cloud`: the matrix formulations build their matrix
//!    once per rotation, the others apply their formula per point); median of repeats; SVG.
//! 2. Table 2: `p = f(p)` applied S times with the rotation by `2 pi / S` about a random axis
//!    (the identity in exact arithmetic); eq. (16)'s max-abs error against `p0`, averaged over S
//!    and N, in f64 and f32, relative to formulation (3) as the paper prints it.
//! 3. Tables 3 and 4: a rotation fitted to 20 homologous pairs with Gaussian noise by BFGS,
//!    the unit constraints of (3), (10.8), (10.9), (11) and (12) as a quadratic penalty, from a
//!    random starting angle and axis; CPU time (mean, standard deviation), iterations, time per
//!    iteration, objective evaluations per iteration; then the singular case (axis near z).
//!
//! The BFGS is ours (below, 60 lines): the experiment must count what Scilab's `optim` counts
//! (calls of the cost function, which returns the value and the gradient together) and stop
//! the way it stops; argmin's nalgebra backend would also bring a second nalgebra version.

use plotters::prelude::*;
use posekit::nalgebra::{DVector, Vector3};
use posekit::rng::Rng;
use posekit::rotation::{FeasibleSet, FormulationVisitor, Parametrization};
use posekit::{Formulation, Real, Rotation};
use std::fmt::Write as _;
use std::hint::black_box;
use std::time::Instant;

struct Config {
    rotations: usize,
    sizes: Vec<usize>,
    repeats: usize,
    drift_steps: Vec<usize>,
    drift_points: Vec<usize>,
    drift_axes: usize,
    fits: usize,
}

impl Config {
    fn new(quick: bool) -> Self {
        if quick {
            Self {
                rotations: 500,
                sizes: vec![10, 100, 1000],
                repeats: 1,
                drift_steps: vec![10, 100],
                drift_points: vec![10],
                drift_axes: 2,
                fits: 10,
            }
        } else {
            Self {
                rotations: 5000,
                sizes: vec![10, 30, 100, 300, 1000, 3000, 10000],
                repeats: 5,
                drift_steps: vec![10, 100, 1000, 10000],
                drift_points: vec![10, 100, 1000],
                drift_axes: 5,
                fits: 200,
            }
        }
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

// ---------------------------------------------------------------- experiment 1 (fig. 1)

struct Timing<'a> {
    rotations: &'a [Rotation<f64>],
    cloud: &'a [Vector3<f64>],
    repeats: usize,
}

impl FormulationVisitor<f64> for Timing<'_> {
    type Output = f64;
    /// Median seconds for all the rotations of one cloud.
    fn visit<P: Parametrization<f64>>(self) -> f64 {
        let params: Vec<P> = self.rotations.iter().map(P::from_rotation).collect();
        let mut out = vec![Vector3::zeros(); self.cloud.len()];
        let mut times: Vec<f64> = (0..self.repeats)
            .map(|_| {
                let t = Instant::now();
                for f in &params {
                    let _ = f.rotate_cloud(black_box(self.cloud), &mut out);
                    black_box(&out);
                }
                t.elapsed().as_secs_f64()
            })
            .collect();
        median(&mut times)
    }
}

/// Seconds per formulation (rows, `Formulation::ALL` order) and cloud size (columns).
fn experiment1(c: &Config) -> Vec<Vec<f64>> {
    let mut rng = Rng::new(1);
    let rotations: Vec<Rotation<f64>> = (0..c.rotations).map(|_| rng.rotation()).collect();
    Formulation::ALL
        .iter()
        .map(|f| {
            c.sizes
                .iter()
                .map(|&n| {
                    let cloud: Vec<Vector3<f64>> = (0..n)
                        .map(|_| {
                            Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
                        })
                        .collect();
                    f.visit(Timing { rotations: &rotations, cloud: &cloud, repeats: c.repeats })
                })
                .collect()
        })
        .collect()
}

fn figure1(c: &Config, times: &[Vec<f64>], path: &str) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let (lo, hi) = times.iter().flatten().fold((f64::MAX, 0f64), |(a, b), &t| (a.min(t), b.max(t)));
    let n_max = *c.sizes.last().unwrap_or(&10) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{} random rotations of a cloud of N points (paper fig. 1)", c.rotations),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((c.sizes[0] as f64..n_max).log_scale(), (lo * 0.8..hi * 1.25).log_scale())?;
    chart.configure_mesh().x_desc("N (points)").y_desc("CPU time (s)").draw()?;
    for (k, (f, row)) in Formulation::ALL.iter().zip(times).enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let pts: Vec<(f64, f64)> = c.sizes.iter().zip(row).map(|(&n, &t)| (n as f64, t)).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?
            .label(format!("({})", f.equation()))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .border_style(BLACK)
        .background_style(WHITE)
        .draw()?;
    root.present()?;
    Ok(())
}

// ---------------------------------------------------------------- experiment 2 (table 2)

struct Drift<'a, T: Real> {
    axis: Vector3<f64>,
    steps: usize,
    cloud: &'a [Vector3<T>],
}

impl<T: Real> FormulationVisitor<T> for Drift<'_, T> {
    type Output = f64;
    /// Eq. (16): `max_i |(p0 - f^S(p0))_i|` with `f` the rotation by `2 pi / S`.
    fn visit<P: Parametrization<T>>(self) -> f64 {
        let angle = T::two_pi() / T::from_count(self.steps);
        let axis = self.axis.map(T::lit);
        let Ok(r) = Rotation::from_axis_angle(&axis, angle) else { return f64::NAN };
        let f = P::from_rotation(&r);
        let mut p = self.cloud.to_vec();
        let mut q = p.clone();
        for _ in 0..self.steps {
            let _ = f.rotate_cloud(&p, &mut q);
            std::mem::swap(&mut p, &mut q);
        }
        p.iter().zip(self.cloud).map(|(a, b)| (a - b).amax().to_f64()).fold(0.0, f64::max)
    }
}

/// Mean error per formulation over every (axis, S, N).
fn experiment2<T: Real>(c: &Config) -> Vec<f64> {
    let mut rng = Rng::new(2);
    let mut sums = vec![0.0; Formulation::ALL.len()];
    let mut count = 0;
    for _ in 0..c.drift_axes {
        let axis: Rotation<f64> = rng.rotation();
        let axis = axis * Vector3::z();
        for &n in &c.drift_points {
            let cloud: Vec<Vector3<T>> = (0..n)
                .map(|_| {
                    Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)).map(T::lit)
                })
                .collect();
            for &s in &c.drift_steps {
                for (k, f) in Formulation::ALL.iter().enumerate() {
                    sums[k] += f.visit(Drift { axis, steps: s, cloud: &cloud });
                }
                count += 1;
            }
        }
    }
    sums.iter().map(|s| s / count as f64).collect()
}

// ---------------------------------------------------------------- experiment 3 (tables 3, 4)

/// Penalty weights on the squared unit constraint: the paper does not give its value, and the
/// iteration counts of the constrained formulations depend on it (BENCHMARKS.md).
const PENALTIES: [f64; 2] = [10.0, 1e4];
/// Scilab's `nap` as the paper sets it: at most 2000 calls of the cost function.
const MAX_EVALS: usize = 2000;

#[derive(Default, Clone, Copy)]
struct FitStats {
    seconds: f64,
    iterations: usize,
    evaluations: usize,
    converged: bool,
    error_deg: f64,
}

/// BFGS on `f` from `x0` with the gradient by central differences; one "evaluation" is one
/// call that returns the value and the gradient, as Scilab's `optim` counts them. Stops when the
/// gradient's max-norm falls below `1e-9 (1 + |f|)` or a step no longer lowers the cost.
fn bfgs(f: &dyn Fn(&[f64]) -> f64, x0: &[f64]) -> (Vec<f64>, usize, usize, bool) {
    let n = x0.len();
    let eval = |x: &DVector<f64>| -> (f64, DVector<f64>) {
        let fx = f(x.as_slice());
        let mut g = DVector::zeros(n);
        let mut y = x.clone();
        for i in 0..n {
            let h = 6e-6 * (1.0 + x[i].abs()); // ~ eps^(1/3): central differences
            y[i] = x[i] + h;
            let fp = f(y.as_slice());
            y[i] = x[i] - h;
            let fm = f(y.as_slice());
            y[i] = x[i];
            g[i] = (fp - fm) / (2.0 * h);
        }
        (fx, g)
    };
    let mut x = DVector::from_column_slice(x0);
    let (mut fx, mut g) = eval(&x);
    let mut evals = 1;
    let mut h = posekit::nalgebra::DMatrix::<f64>::identity(n, n);
    let mut iterations = 0;
    while evals < MAX_EVALS {
        if g.amax() < 1e-9 * (1.0 + fx.abs()) {
            return (x.as_slice().to_vec(), iterations, evals, true);
        }
        let mut d = -(&h * &g);
        if d.dot(&g) >= 0.0 {
            h = posekit::nalgebra::DMatrix::identity(n, n);
            d = -g.clone();
        }
        // Backtracking line search (Armijo), the first trial the quasi-Newton step.
        let mut t = 1.0;
        let (mut x1, mut f1, mut g1);
        loop {
            x1 = &x + &d * t;
            (f1, g1) = eval(&x1);
            evals += 1;
            if f1 <= fx + 1e-4 * t * d.dot(&g) || evals >= MAX_EVALS {
                break;
            }
            t *= 0.5;
            if t < 1e-12 {
                return (x.as_slice().to_vec(), iterations, evals, true);
            }
        }
        iterations += 1;
        let s = &x1 - &x;
        let y = &g1 - &g;
        let sy = s.dot(&y);
        if sy > 1e-16 * s.norm() * y.norm() {
            let rho = 1.0 / sy;
            let i = posekit::nalgebra::DMatrix::<f64>::identity(n, n);
            h = (&i - &s * y.transpose() * rho) * &h * (&i - &y * s.transpose() * rho)
                + &s * s.transpose() * rho;
        }
        let small = (fx - f1).abs() <= 1e-15 * fx.abs().max(1e-300);
        x = x1;
        fx = f1;
        g = g1;
        if small {
            return (x.as_slice().to_vec(), iterations, evals, true);
        }
    }
    (x.as_slice().to_vec(), iterations, evals, false)
}

struct Fit<'a> {
    p: &'a [Vector3<f64>],
    r: &'a [Vector3<f64>],
    start: Rotation<f64>,
    truth: Rotation<f64>,
    penalty: f64,
}

impl FormulationVisitor<f64> for Fit<'_> {
    type Output = FitStats;
    fn visit<P: Parametrization<f64>>(self) -> FitStats {
        let penalised = P::FORMULATION.feasible_set() != FeasibleSet::Free;
        let cost = |x: &[f64]| -> f64 {
            let mut params = P::from_rotation(&self.start).params();
            params.as_mut().copy_from_slice(x);
            let f = P::from_params(params);
            // The cloud at once, as the paper's vectorised Scilab does: the matrix
            // formulations evaluate their sines and cosines once per cost, not per point.
            let mut turned = [Vector3::zeros(); 20];
            let _ = f.rotate_cloud(self.p, &mut turned[..self.p.len()]);
            let e: f64 = turned.iter().zip(self.r).map(|(q, r)| (r - q).norm_squared()).sum();
            if penalised {
                e + self.penalty * f.constraint().powi(2)
            } else {
                e
            }
        };
        let x0 = P::from_rotation(&self.start).params();
        let t = Instant::now();
        let (x, iterations, evaluations, converged) = bfgs(&cost, x0.as_ref());
        let seconds = t.elapsed().as_secs_f64();
        let mut params = x0;
        params.as_mut().copy_from_slice(&x);
        let error_deg =
            P::from_params(params).to_rotation().map_or(f64::NAN, |r| r.angle_to(&self.truth).to_degrees());
        FitStats { seconds, iterations, evaluations, converged, error_deg }
    }
}

/// Per formulation: the statistics of `fits` problems; `near_z` puts the true axis within 1
/// degree of z (the singular case of (3'), (7) and (12')).
fn experiment3(c: &Config, near_z: bool, penalty: f64) -> Vec<Vec<FitStats>> {
    let mut rng = Rng::new(if near_z { 4 } else { 3 });
    let mut out = vec![Vec::new(); Formulation::ALL.len()];
    for _ in 0..c.fits {
        let truth = if near_z {
            let tilt = rng.range(0.0, 1f64.to_radians());
            let az = rng.range(0.0, std::f64::consts::TAU);
            let axis = Vector3::new(tilt.sin() * az.cos(), tilt.sin() * az.sin(), tilt.cos());
            Rotation::from_axis_angle(&axis, rng.range(0.3, 2.5)).unwrap_or(Rotation::identity())
        } else {
            rng.rotation()
        };
        let p: Vec<Vector3<f64>> = (0..20)
            .map(|_| Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)))
            .collect();
        let r: Vec<Vector3<f64>> = p
            .iter()
            .map(|x| truth * x + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.01)
            .collect();
        // The paper's start: a random angle and a random axis, translated to each formulation.
        let axis: Rotation<f64> = rng.rotation();
        let start = Rotation::from_axis_angle(&(axis * Vector3::z()), rng.range(0.1, 3.0))
            .unwrap_or(Rotation::identity());
        for (k, f) in Formulation::ALL.iter().enumerate() {
            out[k].push(f.visit(Fit { p: &p, r: &r, start, truth, penalty }));
        }
    }
    out
}

// ---------------------------------------------------------------- the report

/// The paper's numbers: table 2 (relative error), table 3 (s, s, iterations), table 4 (ms per
/// iteration, evaluations per iteration), by formulation.
fn paper(eq: &str) -> (Option<f64>, (f64, f64, f64), (f64, f64)) {
    match eq {
        "3" => (Some(1.0), (0.252, 0.089, 43.0), (5.84, 4.0)),
        "3'" => (None, (0.064, 0.016, 13.0), (4.75, 3.6)),
        "5" => (Some(2.4), (0.063, 0.019, 14.0), (4.70, 3.7)),
        "7" => (Some(1.8), (0.068, 0.020, 14.0), (4.90, 3.6)),
        "10.8" => (Some(0.6), (0.083, 0.014, 21.0), (3.99, 2.4)),
        "10.9" => (Some(0.5), (0.083, 0.017, 21.0), (4.03, 2.4)),
        "11" => (Some(1.3), (0.082, 0.020, 22.0), (3.80, 2.6)),
        "12" => (Some(1.4), (0.214, 0.057, 41.0), (5.22, 3.5)),
        "12'" => (None, (0.067, 0.021, 13.0), (4.80, 3.5)),
        _ => (None, (0.070, 0.024, 14.0), (5.21, 4.0)), // "13"
    }
}

fn mean_std(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = v.clone().count().max(1) as f64;
    let m = v.clone().sum::<f64>() / n;
    (m, (v.map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt())
}

fn fit_table(out: &mut String, stats: &[Vec<FitStats>]) {
    let _ = writeln!(
        out,
        "| eq. | time (us) | std (us) | iterations | time/iter (us) | evals/iter | converged | median error (deg) | paper: time (s), std, iters | paper: ms/iter, evals/iter |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|---:|---:|---|---|");
    for (f, s) in Formulation::ALL.iter().zip(stats) {
        let (t, sd) = mean_std(s.iter().map(|x| x.seconds * 1e6));
        let it = s.iter().map(|x| x.iterations as f64).sum::<f64>() / s.len().max(1) as f64;
        let ev = s.iter().map(|x| x.evaluations as f64).sum::<f64>() / s.len().max(1) as f64;
        let conv = s.iter().filter(|x| x.converged && x.error_deg < 1.0).count();
        let mut err: Vec<f64> = s.iter().map(|x| x.error_deg).collect();
        let (_, (pt, psd, pit), (pti, pev)) = paper(f.equation());
        let _ = writeln!(
            out,
            "| ({}) | {:.1} | {:.1} | {:.1} | {:.2} | {:.2} | {}/{} | {:.4} | {:.3}, {:.3}, {:.0} | {:.2}, {:.1} |",
            f.equation(),
            t,
            sd,
            it,
            t / it.max(1.0),
            ev / it.max(1.0),
            conv,
            s.len(),
            median(&mut err),
            pt,
            psd,
            pit,
            pti,
            pev
        );
    }
}

/// The paper's results that this reproduction matches, checked on every run (`--quick` in CI
/// included); a failure is one line saying which claim and what was measured. Experiment 1's
/// ordering is timing, left to the report (a timed assertion on a shared machine flakes), and
/// experiment 2 does not reproduce the paper's ranking (BENCHMARKS.md says so).
///
/// Experiment 3 (tables 3 and 4), from the iterations of each formulation:
/// - the formulations without a constraint, or whose constraint the parametrization removes
///   ((3') and (12') with spherical axes, (5) and (7) with angles), converge in 10-20
///   iterations at either penalty (paper: 13-14);
/// - under the stiff penalty (`mu = 1e4`) the unit-axis forms (3) and (12) need at least twice
///   as many as the slowest of those (paper: 43 and 41 against 13-14; measured 46.8 and 47.0
///   against 14.4 over 200 problems, 36 against 15 over the 10 of `--quick`);
/// - every formulation converges within a degree of the truth on at least 90 % of the problems.
fn paper_claims(stats: &[(f64, Vec<Vec<FitStats>>)]) -> Vec<String> {
    let mut failed = vec![];
    let iterations =
        |s: &[FitStats]| s.iter().map(|x| x.iterations as f64).sum::<f64>() / s.len().max(1) as f64;
    let index = |eq: &str| Formulation::ALL.iter().position(|f| f.equation() == eq).unwrap_or(0);
    for (mu, st) in stats {
        let free: Vec<f64> = ["3'", "12'", "5", "7"].iter().map(|e| iterations(&st[index(e)])).collect();
        for (eq, it) in ["3'", "12'", "5", "7"].iter().zip(&free) {
            if !(10.0..=20.0).contains(it) {
                failed.push(format!("experiment 3, mu = {mu}: ({eq}) took {it:.1} iterations, not 10-20"));
            }
        }
        let most_free = free.iter().cloned().fold(0.0, f64::max);
        if *mu >= 1e4 {
            for eq in ["3", "12"] {
                let it = iterations(&st[index(eq)]);
                if it < 2.0 * most_free {
                    failed.push(format!(
                        "experiment 3, mu = {mu}: ({eq}) took {it:.1} iterations, under twice the free forms' {most_free:.1}"
                    ));
                }
            }
        }
        for (f, s) in Formulation::ALL.iter().zip(st) {
            let conv = s.iter().filter(|x| x.converged && x.error_deg < 1.0).count();
            if conv * 10 < s.len() * 9 {
                failed.push(format!(
                    "experiment 3, mu = {mu}: ({}) converged on {conv}/{}",
                    f.equation(),
                    s.len()
                ));
            }
        }
    }
    failed
}

fn report(c: &Config, quick: bool, svg: &str) -> (String, Vec<String>) {
    let mut out = String::new();
    let t1 = experiment1(c);
    let fig = figure1(c, &t1, svg);
    let _ = writeln!(
        out,
        "Regenerate: `cargo run --release --example reproduce_paper -- --write` (this machine: 2 cores, f64{}).\n",
        if quick { ", --quick" } else { "" }
    );
    let _ = writeln!(out, "### Experiment 1 (fig. 1): {} rotations of a cloud of N points\n", c.rotations);
    let _ = writeln!(
        out,
        "Median CPU time in milliseconds. The figure: `{svg}`{}.\n",
        if fig.is_err() { " (failed)" } else { "" }
    );
    let _ = write!(out, "| eq. |");
    for n in &c.sizes {
        let _ = write!(out, " N = {n} |");
    }
    let _ = writeln!(out, " ns per point at N = {} |", c.sizes.last().unwrap_or(&0));
    let _ = writeln!(out, "|---|{}---:|", "---:|".repeat(c.sizes.len()));
    let n_last = *c.sizes.last().unwrap_or(&1) as f64;
    for (f, row) in Formulation::ALL.iter().zip(&t1) {
        let _ = write!(out, "| ({}) |", f.equation());
        for t in row {
            let _ = write!(out, " {:.3} |", t * 1e3);
        }
        let _ = writeln!(out, " {:.2} |", row.last().unwrap_or(&0.0) * 1e9 / (n_last * c.rotations as f64));
    }

    let e64 = experiment2::<f64>(c);
    let e32 = experiment2::<f32>(c);
    let _ = writeln!(
        out,
        "\n### Experiment 2 (table 2): accumulated error after S rotations that compose to the identity\n\n\
         Eq. (16) averaged over {} axes, S in {:?}, N in {:?}; relative to (3) as the paper prints it, and in units of the type's epsilon.\n",
        c.drift_axes, c.drift_steps, c.drift_points
    );
    let _ = writeln!(
        out,
        "| eq. | f64, relative to (3) | f32, relative to (3) | f64 / eps | f32 / eps | paper (f64) |"
    );
    let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|");
    for (k, f) in Formulation::ALL.iter().enumerate() {
        let (p, _, _) = paper(f.equation());
        let _ = writeln!(
            out,
            "| ({}) | {:.2} | {:.2} | {:.0} | {:.0} | {} |",
            f.equation(),
            e64[k] / e64[0],
            e32[k] / e32[0],
            e64[k] / f64::EPSILON,
            e32[k] / f32::EPSILON as f64,
            p.map_or("-".into(), |v| format!("{v:.1}"))
        );
    }

    let _ = writeln!(
        out,
        "\n### Experiment 3 (tables 3 and 4): a rotation fitted to 20 noisy pairs by BFGS\n\n\
         {} problems, noise 0.01 on unit-cube points, random starting angle (0.1..3 rad) and axis; at most \
         {MAX_EVALS} evaluations; the constrained formulations add `mu g^2`. Ours in microseconds, the paper's \
         (Scilab on an i5) in seconds and milliseconds; \"converged\" counts runs that stopped by the criterion \
         within 1 degree of the truth.\n",
        c.fits
    );
    let mut fits = vec![];
    for mu in PENALTIES {
        let _ = writeln!(out, "Penalty `mu = {mu}`:\n");
        let st = experiment3(c, false, mu);
        fit_table(&mut out, &st);
        let _ = writeln!(out);
        fits.push((mu, st));
    }
    let _ =
        writeln!(out, "The singular case: the true axis within 1 degree of z (`mu = {}`).\n", PENALTIES[0]);
    fit_table(&mut out, &experiment3(c, true, PENALTIES[0]));
    (out, paper_claims(&fits))
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let write = args.iter().any(|a| a == "--write");
    if let Some(a) = args.iter().find(|a| !["--quick", "--write"].contains(&a.as_str())) {
        eprintln!("reproduce_paper: unknown argument {a}; expected --quick and/or --write");
        return std::process::ExitCode::from(2);
    }
    let svg = if write {
        "benches/figures/paper_fig1.svg".to_string()
    } else {
        "target/paper_fig1.svg".to_string()
    };
    if let Some(dir) = std::path::Path::new(&svg).parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    let (text, failed) = report(&Config::new(quick), quick, &svg);
    print!("{text}");
    if !failed.is_empty() {
        eprintln!("reproduce_paper: the paper's results that this reproduction matches no longer hold:");
        failed.iter().for_each(|f| eprintln!("  {f}"));
        return std::process::ExitCode::from(1);
    }
    if write {
        let path = "BENCHMARKS.md";
        let Ok(s) = std::fs::read_to_string(path) else {
            eprintln!("reproduce_paper: run --write from the repository root");
            return std::process::ExitCode::from(2);
        };
        let (b, e) = ("<!-- paper:begin -->", "<!-- paper:end -->");
        let s = if s.contains(b) {
            s
        } else {
            format!("{s}\n## The parametrization paper's experiments\n\n{b}\n{e}\n")
        };
        let (head, rest) = s.split_once(b).unwrap_or((&s, ""));
        let tail = rest.split_once(e).map_or("", |x| x.1);
        if std::fs::write(path, format!("{head}{b}\n{text}{e}{tail}")).is_err() {
            eprintln!("reproduce_paper: cannot write {path}");
            return std::process::ExitCode::from(1);
        }
    }
    std::process::ExitCode::SUCCESS
}
