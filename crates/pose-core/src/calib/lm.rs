//! The Levenberg-Marquardt refinement of a calibration, with the per-view blocks eliminated
//! by the Schur complement: for intrinsic parameters `a` (`p` of them) and poses `b_i`, the
//! normal equations `[[U, W], [W^T, V]]` have a block-diagonal `V` (one 6x6 per view), so
//! `(U - sum W_i V_i^-1 W_i^T) da = g_a - sum W_i V_i^-1 g_i` and then
//! `db_i = V_i^-1 (g_i - W_i^T da)`. Damping is Marquardt's, `lambda diag`, since the parameters'
//! scales differ by orders of magnitude (a focal length against a distortion coefficient).

use super::{lift, Calibration, CalibrationOptions, LensModel, View};
use crate::camera::{project_normalized, Camera, Distortion, DistortionModel, Intrinsics, RadialPolynomial};
use crate::linalg::{cholesky, cholesky_inverse, Sym};
use crate::{Error, Real, Result, Se3};
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::{DMatrix, DVector, Vector2, Vector6};

/// The longest coefficient vector (OpenCV's 14).
pub(super) const COEFFICIENTS: usize = 14;
/// The full parameter vector: `fx, fy, cx, cy, skew`, then the coefficients.
const FULL: usize = 5 + COEFFICIENTS;
/// Most estimated parameters (every one of the full vector).
const PMAX: usize = FULL;

/// Which parameters are estimated, and the values of the others: the full vector `[fx, fy,
/// cx, cy, skew, c0, c1, ...]` holds every value; `free` lists the estimated entries. With a
/// held aspect ratio `fx` is not free but `ratio fy`, and `fy`'s Jacobian column carries both.
#[derive(Clone, Copy)]
struct Layout<T> {
    full: [T; FULL],
    free: [usize; PMAX],
    p: usize,
    aspect: Option<T>,
    lens: LensModel,
    /// Coefficient columns to ask the projection for (the last estimated entry + 1).
    columns: usize,
}

impl<T: Real> Layout<T> {
    fn new(k: &Intrinsics<T>, coefficients: [T; COEFFICIENTS], opt: &CalibrationOptions<T>) -> Self {
        let mut full = [T::zero(); FULL];
        full[..5].copy_from_slice(&[k.fx, k.fy, k.cx, k.cy, k.skew]);
        full[5..].copy_from_slice(&coefficients);
        let mut free = [0; PMAX];
        let mut p = 0;
        let mut push = |i: usize| {
            free[p] = i;
            p += 1;
        };
        if !opt.fix_focal_length {
            if opt.fix_aspect_ratio.is_none() {
                push(0);
            }
            push(1);
        }
        if !opt.fix_principal_point {
            push(2);
            push(3);
        }
        if opt.skew {
            push(4);
        }
        let mask = opt.lens.free_coefficients();
        let n = opt.lens.coefficient_count().min(COEFFICIENTS);
        let mut columns = 0;
        for i in 0..n {
            if mask & (1 << i) != 0 {
                push(5 + i);
                columns = i + 1;
            } else if matches!(opt.lens, LensModel::BrownConrady { .. }) {
                // Brown-Conrady's unestimated terms are zero, whatever the start.
                full[5 + i] = T::zero();
            }
        }
        for c in full[5 + n..].iter_mut() {
            *c = T::zero();
        }
        let aspect = if opt.fix_focal_length { None } else { opt.fix_aspect_ratio };
        if let Some(r) = aspect {
            full[0] = r * full[1];
        }
        Self { full, free, p, aspect, lens: opt.lens, columns }
    }

    /// The estimated parameters' current values.
    fn params(&self) -> Vec<T> {
        self.free[..self.p].iter().map(|&i| self.full[i]).collect()
    }

    /// The layout with the estimated parameters set to `params`.
    fn with(&self, params: &[T]) -> Self {
        let mut l = *self;
        for (&i, v) in self.free[..self.p].iter().zip(params) {
            l.full[i] = *v;
        }
        if let Some(r) = self.aspect {
            l.full[0] = r * l.full[1];
        }
        l
    }

    fn camera(&self) -> Result<Camera<T>> {
        let f = &self.full;
        let k = Intrinsics::with_skew(f[0], f[1], f[2], f[3], f[4])?;
        let c = &f[5..5 + self.lens.coefficient_count().min(COEFFICIENTS)];
        let distortion = match self.lens.model() {
            // Built directly: zero coefficients are still the polynomial (its Jacobian columns
            // are in pixels, not those of no distortion).
            DistortionModel::Polynomial => Distortion::Polynomial(RadialPolynomial::new(c)?),
            m => Distortion::from_coefficients(m, c)?,
        };
        Ok(Camera::new(k, distortion))
    }

    fn names(&self) -> Vec<&'static str> {
        const K: [&str; 5] = ["fx", "fy", "cx", "cy", "skew"];
        self.free[..self.p]
            .iter()
            .map(|&i| if i < 5 { K[i] } else { self.lens.coefficient_name(i - 5) })
            .collect()
    }
}

/// Residual `observed - projected` and the Jacobians of the projection with respect to the
/// estimated parameters (`2 x p`, row-major in `ja`) and to the left se(3) perturbation of the
/// pose, from the camera's own [`Camera::project_jacobian`].
fn point<T: Real>(
    cam: &Camera<T>,
    layout: &Layout<T>,
    pose: &Se3<T>,
    obj: &Vector2<T>,
    img: &Vector2<T>,
    ja: &mut [T],
) -> Option<(Vector2<T>, [[T; 6]; 2])> {
    let q = pose.transform_point(&lift(obj));
    // The columns of the full parameter vector, which the estimated ones index.
    let mut cols = [Vector2::zeros(); FULL];
    let (pixel, jq) = cam.project_jacobian_into(&q, 0, &mut cols[..5 + layout.columns]).ok()?;
    if let Some(r) = layout.aspect {
        // fx = r fy.
        cols[1] += cols[0] * r;
    }
    let p = layout.p;
    for (a, &i) in layout.free[..p].iter().enumerate() {
        ja[a] = cols[i].x;
        ja[p + a] = cols[i].y;
    }
    let e = img - pixel;
    // Pose: d px / dQ . [I | -[Q]x].
    let mut jb = [[T::zero(); 6]; 2];
    for r in 0..2 {
        let (a, b, c) = (jq[(r, 0)], jq[(r, 1)], jq[(r, 2)]);
        jb[r] = [a, b, c, c * q.y - b * q.z, a * q.z - c * q.x, b * q.x - a * q.y];
    }
    Some((e, jb))
}

/// Zhang's linear estimate of the radial distortion (section 3.3) at the closed-form `K` and
/// poses, as the start of the coefficient vector: Brown-Conrady's and the full model's `k1..k3`
/// (entries 0, 1, 4) up to the last one estimated, the polynomial's terms; zeros elsewhere.
pub(super) fn initial_distortion<T: Real>(
    views: &[View<'_, T>],
    k: &Intrinsics<T>,
    poses: &[Se3<T>],
    lens: LensModel,
) -> [T; COEFFICIENTS] {
    let mut out = [T::zero(); COEFFICIENTS];
    let mask = lens.free_coefficients();
    // Where each radial power's coefficient sits in the vector.
    let (slots, polynomial): (&[usize], bool) = match lens {
        LensModel::BrownConrady { .. } | LensModel::OpenCv { .. } => (&[0, 1, 4], false),
        LensModel::Polynomial { .. } => (&[0, 1, 2, 3, 4, 5, 6, 7], true),
        LensModel::Fisheye { .. } => return out,
    };
    let nr = slots.iter().rposition(|&i| mask & (1 << i) != 0).map_or(0, |i| i + 1);
    if nr == 0 {
        return out;
    }
    let mut a = DMatrix::<T>::zeros(nr, nr);
    let mut b = DVector::<T>::zeros(nr);
    for (v, pose) in views.iter().zip(poses) {
        for (o, im) in v.object.iter().zip(v.image) {
            let Ok((x, _)) = project_normalized(&pose.transform_point(&lift(o)), 0) else { continue };
            let ideal = k.normalized_to_pixel(&x);
            let d = ideal - Vector2::new(k.cx, k.cy);
            let r = if polynomial { d.norm() } else { x.norm_squared() };
            let res = im - ideal;
            for comp in 0..2 {
                let mut row = [T::zero(); 8];
                let mut ri = r;
                for v in row.iter_mut().take(nr) {
                    *v = d[comp] * ri;
                    ri *= r;
                }
                for i in 0..nr {
                    b[i] += row[i] * res[comp];
                    for j in 0..nr {
                        a[(i, j)] += row[i] * row[j];
                    }
                }
            }
        }
    }
    if let Some(c) = a.cholesky() {
        let s = c.solve(&b);
        if s.iter().all(|x| x.finite()) {
            for (i, &slot) in slots.iter().take(nr).enumerate() {
                if mask & (1 << slot) != 0 {
                    out[slot] = s[i];
                }
            }
        }
    }
    out
}

/// The sums of one pass (fixed-size arrays: the hot loop runs without bounds checks on heap
/// matrices).
struct Sums<T: Real> {
    cost: T,
    per_view: Vec<T>,
    u: [[T; PMAX]; PMAX],
    ga: [T; PMAX],
    w: Vec<[[T; 6]; PMAX]>,
    v: Vec<Sym<T, 6>>,
    gb: Vec<[T; 6]>,
    p: usize,
}

fn pass<T: Real>(views: &[View<'_, T>], layout: &Layout<T>, poses: &[Se3<T>], jac: bool) -> Option<Sums<T>> {
    let p = layout.p;
    let cam = layout.camera().ok()?;
    let z = T::zero();
    let mut s = Sums {
        cost: z,
        per_view: vec![z; views.len()],
        u: [[z; PMAX]; PMAX],
        ga: [z; PMAX],
        w: vec![[[z; 6]; PMAX]; views.len()],
        v: vec![[[z; 6]; 6]; views.len()],
        gb: vec![[z; 6]; views.len()],
        p,
    };
    let mut ja = [z; 2 * PMAX];
    for (vi, (v, pose)) in views.iter().zip(poses).enumerate() {
        let (w, vv, gb) = (&mut s.w[vi], &mut s.v[vi], &mut s.gb[vi]);
        for (o, im) in v.object.iter().zip(v.image) {
            let (e, jb) = point(&cam, layout, pose, o, im, &mut ja)?;
            let e2 = e.norm_squared();
            s.cost += e2;
            s.per_view[vi] += e2;
            if !jac {
                continue;
            }
            for r in 0..2 {
                let row = &ja[r * p..(r + 1) * p];
                let jbr = &jb[r];
                for a in 0..p {
                    let ra = row[a];
                    s.ga[a] += ra * e[r];
                    for b in a..p {
                        s.u[a][b] += ra * row[b];
                    }
                    for c in 0..6 {
                        w[a][c] += ra * jbr[c];
                    }
                }
                for c in 0..6 {
                    gb[c] += jbr[c] * e[r];
                    for d in c..6 {
                        vv[c][d] += jbr[c] * jbr[d];
                    }
                }
            }
        }
    }
    for a in 0..p {
        for b in 0..a {
            s.u[a][b] = s.u[b][a];
        }
    }
    for vv in s.v.iter_mut() {
        for c in 0..6 {
            for d in 0..c {
                vv[c][d] = vv[d][c];
            }
        }
    }
    (s.cost.finite()).then_some(s)
}

/// The Schur complement `S = U* - sum W_i V_i*^-1 W_i^T` (damped by `lambda diag`) and the
/// reduced right-hand side; also the `V_i*^-1`.
#[allow(clippy::type_complexity)]
fn schur<T: Real>(s: &Sums<T>, lambda: T) -> Option<(DMatrix<T>, DVector<T>, Vec<Sym<T, 6>>)> {
    let p = s.p;
    let mut sm = DMatrix::from_fn(p, p, |a, b| s.u[a][b]);
    for a in 0..p {
        sm[(a, a)] += lambda * s.u[a][a].max(T::EPS);
    }
    let mut rhs = DVector::from_fn(p, |a, _| s.ga[a]);
    let mut vinv = Vec::with_capacity(s.v.len());
    for (i, v) in s.v.iter().enumerate() {
        let mut vd = *v;
        for c in 0..6 {
            vd[c][c] += lambda * v[c][c].max(T::EPS);
        }
        let inv = cholesky_inverse(&cholesky(&vd)?);
        // W V^-1 (p x 6), then S -= (W V^-1) W^T and rhs -= (W V^-1) g.
        let wi = &s.w[i];
        let mut wv = [[T::zero(); 6]; PMAX];
        for a in 0..p {
            for c in 0..6 {
                wv[a][c] = (0..6).fold(T::zero(), |acc, d| acc + wi[a][d] * inv[d][c]);
            }
        }
        for a in 0..p {
            for b in 0..p {
                sm[(a, b)] -= (0..6).fold(T::zero(), |acc, c| acc + wv[a][c] * wi[b][c]);
            }
            rhs[a] -= (0..6).fold(T::zero(), |acc, c| acc + wv[a][c] * s.gb[i][c]);
        }
        vinv.push(inv);
    }
    Some((sm, rhs, vinv))
}

pub(super) fn refine<T: Real>(
    views: &[View<'_, T>],
    k: Intrinsics<T>,
    coefficients: [T; COEFFICIENTS],
    poses0: &[Se3<T>],
    opt: &CalibrationOptions<T>,
) -> Result<Calibration<T>> {
    let mut layout = Layout::new(&k, coefficients, opt);
    let p = layout.p;
    let mut poses = poses0.to_vec();
    let fail = Error::Singular { what: "the calibration's normal equations" };
    let mut cur = pass(views, &layout, &poses, true)
        .ok_or(Error::Degenerate { reason: "a target point is behind the camera at the initial estimate" })?;
    let mut lambda = T::lit(1e-3);
    let mut iterations = 0;
    while iterations < opt.max_iterations && p > 0 {
        iterations += 1;
        let Some((sm, rhs, vinv)) = schur(&cur, lambda) else {
            lambda *= T::lit(10.0);
            continue;
        };
        let Some(ch) = sm.clone().cholesky() else {
            lambda *= T::lit(10.0);
            if lambda > T::lit(1e12) {
                return Err(fail);
            }
            continue;
        };
        let da = ch.solve(&rhs);
        let cand_params: Vec<T> = layout.params().iter().zip(da.iter()).map(|(a, d)| *a + *d).collect();
        let cand = layout.with(&cand_params);
        let mut cand_poses = poses.clone();
        for (i, pose) in cand_poses.iter_mut().enumerate() {
            // db_i = V_i^-1 (g_i - W_i^T da).
            let wt: [T; 6] =
                core::array::from_fn(|c| (0..p).fold(T::zero(), |acc, a| acc + cur.w[i][a][c] * da[a]));
            let g: [T; 6] = core::array::from_fn(|c| cur.gb[i][c] - wt[c]);
            let mut db = [T::zero(); 6];
            for c in 0..6 {
                for d in 0..6 {
                    db[c] += vinv[i][c][d] * g[d];
                }
            }
            let dt = Se3::exp(&Vector6::from_row_slice(&db)).unwrap_or(Se3::identity());
            *pose = dt * *pose;
        }
        match pass(views, &cand, &cand_poses, true) {
            Some(next) if next.cost < cur.cost => {
                let rel = (cur.cost - next.cost) / cur.cost;
                layout = cand;
                poses = cand_poses;
                cur = next;
                lambda = (lambda / T::lit(10.0)).max(T::lit(1e-12));
                if rel <= opt.cost_tolerance {
                    break;
                }
            }
            _ => {
                lambda *= T::lit(10.0);
                if lambda > T::lit(1e12) {
                    break;
                }
            }
        }
    }
    let total: usize = views.iter().map(|v| v.object.len()).sum();
    let mut camera = layout.camera()?;
    camera.size = opt.initial.and_then(|c| c.size).or(opt.image_size);
    // Standard deviations: sigma^2 S^-1 with the undamped Schur complement (the intrinsic block
    // of (J^T J)^-1), sigma^2 = SSE / (2 M - parameters).
    let dof = 2 * total as isize - (p + 6 * views.len()) as isize;
    let sigma2 = if dof > 0 { cur.cost / T::from_count(dof as usize) } else { T::zero() };
    let std = schur(&cur, T::zero())
        .and_then(|(sm, _, _)| sm.try_inverse())
        .map(|inv| (0..p).map(|a| (inv[(a, a)] * sigma2).max(T::zero()).fsqrt()).collect())
        .unwrap_or_else(|| vec![T::zero(); p]);
    let per_view_rms_px =
        views.iter().zip(&cur.per_view).map(|(v, e)| (*e / T::from_count(v.object.len())).fsqrt()).collect();
    Ok(Calibration {
        camera,
        poses,
        rms_px: (cur.cost / T::from_count(total)).fsqrt(),
        per_view_rms_px,
        std,
        parameter_names: layout.names(),
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rotation;
    use nalgebra::Vector3;

    /// The analytic Jacobians against central differences taken through the layout's own
    /// update, for every lens model, a held aspect ratio and the skew.
    #[test]
    fn point_jacobians_match_central_differences() {
        let pose: Se3<f64> = Se3::new(
            Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.1)).unwrap(),
            Vector3::new(-0.5, 0.2, 3.0),
        );
        let obj = Vector2::new(0.7f64, -0.4);
        let img = Vector2::new(100.0f64, 200.0);
        let k = Intrinsics::with_skew(800.0, 790.0, 320.0, 240.0, 0.5).unwrap();
        let mut full = [0.0; COEFFICIENTS];
        full.copy_from_slice(&[
            -0.2, 0.05, 0.01, 0.001, -0.002, 0.1, -0.02, 0.01, 0.002, -0.0004, -0.0015, 0.0003, 0.01, -0.015,
        ]);
        let mut poly = [0.0; COEFFICIENTS];
        poly[..2].copy_from_slice(&[1e-4, -2e-8]);
        let mut fish = [0.0; COEFFICIENTS];
        fish[..4].copy_from_slice(&[-0.012, 0.021, -0.0043, 0.0011]);
        let cases: [(bool, Option<f64>, LensModel, [f64; COEFFICIENTS]); 5] = [
            (true, None, LensModel::BrownConrady { radial: 3, tangential: true }, full),
            (false, Some(1.01), LensModel::BrownConrady { radial: 2, tangential: false }, full),
            (true, None, LensModel::opencv(true, true, true), full),
            (true, None, LensModel::Polynomial { terms: 2 }, poly),
            (true, Some(0.99), LensModel::Fisheye { free: 0xf }, fish),
        ];
        for (skew, aspect, lens, coefficients) in cases {
            let opt =
                CalibrationOptions::<f64> { skew, lens, fix_aspect_ratio: aspect, ..Default::default() };
            let layout = Layout::new(&k, coefficients, &opt);
            let p = layout.p;
            let params = layout.params();
            let err_at = |pp: &[f64], pose: &Se3<f64>| {
                let l = layout.with(pp);
                let mut scratch = vec![0.0; 2 * PMAX];
                point(&l.camera().unwrap(), &l, pose, &obj, &img, &mut scratch).unwrap().0
            };
            let mut ja = vec![0.0; 2 * PMAX];
            let (_, jb) = point(&layout.camera().unwrap(), &layout, &pose, &obj, &img, &mut ja).unwrap();
            for a in 0..p {
                let h = 1e-6 * params[a].abs().max(1.0);
                let mut pp = params.clone();
                pp[a] += h;
                let ep = err_at(&pp, &pose);
                pp[a] -= 2.0 * h;
                let em = err_at(&pp, &pose);
                // e = observed - projected, so d(projected) = -(de).
                let num = -(ep - em) / (2.0 * h);
                for r in 0..2 {
                    assert!(
                        (num[r] - ja[r * p + a]).abs() < 1e-5 * (1.0 + num[r].abs()),
                        "{lens:?} {} row {r}: {} vs {}",
                        layout.names()[a],
                        num[r],
                        ja[r * p + a]
                    );
                }
            }
            for c in 0..6 {
                let h = 1e-7;
                let mut d = Vector6::<f64>::zeros();
                d[c] = h;
                let ep = err_at(&params, &(Se3::exp(&d).unwrap() * pose));
                d[c] = -h;
                let em = err_at(&params, &(Se3::exp(&d).unwrap() * pose));
                let num = -(ep - em) / (2.0 * h);
                for r in 0..2 {
                    assert!(
                        (num[r] - jb[r][c]).abs() < 1e-4 * (1.0 + num[r].abs()),
                        "{lens:?} pose {c} row {r}: {} vs {}",
                        num[r],
                        jb[r][c]
                    );
                }
            }
        }
    }
}
