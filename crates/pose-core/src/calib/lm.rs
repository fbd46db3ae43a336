//! The Levenberg-Marquardt refinement of a calibration, with the per-view blocks eliminated
//! by the Schur complement: for intrinsic parameters `a` (`p` of them) and poses `b_i`, the
//! normal equations `[[U, W], [W^T, V]]` have a block-diagonal `V` (one 6x6 per view), so
//! `(U - sum W_i V_i^-1 W_i^T) da = g_a - sum W_i V_i^-1 g_i` and then
//! `db_i = V_i^-1 (g_i - W_i^T da)`. Damping is Marquardt's, `lambda diag`, since the parameters'
//! scales differ by orders of magnitude (a focal length against a distortion coefficient).

use super::{camera_of, lift, Calibration, CalibrationOptions, LensModel, View};
use crate::camera::{project_normalized, Camera, Distortion, Intrinsics};
use crate::linalg::{cholesky, cholesky_inverse, Sym};
use crate::{Error, Real, Result, Se3};
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::{DMatrix, DVector, Vector2, Vector6};

/// The parameter names for a layout.
fn names(skew: bool, lens: LensModel) -> Vec<&'static str> {
    let mut v = vec!["fx", "fy", "cx", "cy"];
    if skew {
        v.push("skew");
    }
    match lens {
        LensModel::BrownConrady { radial, tangential } => {
            v.extend(["k1", "k2", "k3"].iter().take(radial));
            if tangential {
                v.extend(["p1", "p2"]);
            }
        }
        LensModel::Polynomial { terms } => {
            v.extend(["k1", "k2", "k3", "k4", "k5", "k6", "k7", "k8"].iter().take(terms));
        }
    }
    v
}

/// Residual `observed - projected` and the Jacobians of the projection with respect to the
/// parameters (`2 x p`, row-major in `ja`) and to the left se(3) perturbation of the pose.
#[allow(clippy::too_many_arguments)] // the per-point kernel: model, layout, pose and the point pair
fn point<T: Real>(
    cam: &Camera<T>,
    p: usize,
    skew: bool,
    lens: LensModel,
    pose: &Se3<T>,
    obj: &Vector2<T>,
    img: &Vector2<T>,
    ja: &mut [T],
) -> Option<(Vector2<T>, [[T; 6]; 2])> {
    let q = pose.transform_point(&lift(obj));
    let (x, jpi) = project_normalized(&q, 0).ok()?;
    let k = &cam.intrinsics;
    let kj = k.jacobian();
    let off = if skew { 5 } else { 4 };
    for v in ja.iter_mut().take(2 * p) {
        *v = T::zero();
    }
    let (px, dpx_dx) = match (&cam.distortion, lens) {
        (Distortion::BrownConrady(b), LensModel::BrownConrady { radial, tangential }) => {
            let xd = b.distort(&x);
            let px = k.normalized_to_pixel(&xd);
            ja[0] = xd.x;
            ja[p + 1] = xd.y;
            ja[2] = T::one();
            ja[p + 3] = T::one();
            if skew {
                ja[4] = xd.y;
            }
            let r2 = x.norm_squared();
            let mut rk = r2;
            for i in 0..radial {
                let (dx, dy) = (x.x * rk, x.y * rk);
                ja[off + i] = k.fx * dx + k.skew * dy;
                ja[p + off + i] = k.fy * dy;
                rk *= r2;
            }
            if tangential {
                let two = T::lit(2.0);
                let (xy2, ax, ay) = (two * x.x * x.y, r2 + two * x.x * x.x, r2 + two * x.y * x.y);
                // p1: dxd = 2xy, dyd = r^2 + 2y^2; p2: dxd = r^2 + 2x^2, dyd = 2xy.
                ja[off + radial] = k.fx * xy2 + k.skew * ay;
                ja[p + off + radial] = k.fy * ay;
                ja[off + radial + 1] = k.fx * ax + k.skew * xy2;
                ja[p + off + radial + 1] = k.fy * xy2;
            }
            (px, kj * b.jacobian(&x))
        }
        (Distortion::Polynomial(poly), LensModel::Polynomial { terms }) => {
            let uo = Vector2::new(k.fx * x.x + k.skew * x.y, k.fy * x.y);
            let jp = poly.jacobian(&uo);
            let px = poly.distort(&uo) + Vector2::new(k.cx, k.cy);
            let col = |v: Vector2<T>| jp * v;
            let c_fx = col(Vector2::new(x.x, T::zero()));
            let c_fy = col(Vector2::new(T::zero(), x.y));
            ja[0] = c_fx.x;
            ja[p] = c_fx.y;
            ja[1] = c_fy.x;
            ja[p + 1] = c_fy.y;
            ja[2] = T::one();
            ja[p + 3] = T::one();
            if skew {
                let c_s = col(Vector2::new(x.y, T::zero()));
                ja[4] = c_s.x;
                ja[p + 4] = c_s.y;
            }
            let r = uo.norm();
            let mut ri = r;
            for i in 0..terms {
                ja[off + i] = uo.x * ri;
                ja[p + off + i] = uo.y * ri;
                ri *= r;
            }
            (px, jp * kj)
        }
        _ => return None,
    };
    let e = img - px;
    // Pose: d px / dx . d pi / dQ . [I | -[Q]x].
    let jq = dpx_dx * jpi; // 2 x 3
    let mut jb = [[T::zero(); 6]; 2];
    for r in 0..2 {
        let (a, b, c) = (jq[(r, 0)], jq[(r, 1)], jq[(r, 2)]);
        jb[r] = [a, b, c, c * q.y - b * q.z, a * q.z - c * q.x, b * q.x - a * q.y];
    }
    Some((e, jb))
}

/// Zhang's linear estimate of the distortion (section 3.3) at the closed-form `K` and poses.
fn initial_distortion<T: Real>(
    views: &[View<'_, T>],
    k: &Intrinsics<T>,
    poses: &[Se3<T>],
    lens: LensModel,
) -> Vec<T> {
    let n = match lens {
        LensModel::BrownConrady { radial, tangential } => radial + if tangential { 2 } else { 0 },
        LensModel::Polynomial { terms } => terms,
    };
    let nr = match lens {
        LensModel::BrownConrady { radial, .. } => radial,
        LensModel::Polynomial { terms } => terms,
    };
    let mut out = vec![T::zero(); n];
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
            let r = match lens {
                LensModel::BrownConrady { .. } => x.norm_squared(),
                LensModel::Polynomial { .. } => d.norm(),
            };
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
            out[..nr].copy_from_slice(s.as_slice());
        }
    }
    out
}

/// Most intrinsic parameters: fx, fy, cx, cy, skew and 8 polynomial terms.
const PMAX: usize = 13;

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

fn pass<T: Real>(
    views: &[View<'_, T>],
    params: &[T],
    poses: &[Se3<T>],
    skew: bool,
    lens: LensModel,
    jac: bool,
) -> Option<Sums<T>> {
    let p = params.len();
    let cam = camera_of(params, skew, lens).ok()?;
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
            let (e, jb) = point(&cam, p, skew, lens, pose, o, im, &mut ja)?;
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
    poses0: &[Se3<T>],
    opt: &CalibrationOptions<T>,
) -> Result<Calibration<T>> {
    let lens = opt.lens;
    let skew = opt.skew;
    let mut params = vec![k.fx, k.fy, k.cx, k.cy];
    if skew {
        params.push(k.skew);
    }
    params.extend(initial_distortion(views, &k, poses0, lens));
    let p = params.len();
    let mut poses = poses0.to_vec();
    let fail = Error::Singular { what: "the calibration's normal equations" };
    let mut cur = pass(views, &params, &poses, skew, lens, true)
        .ok_or(Error::Degenerate { reason: "a target point is behind the camera at the initial estimate" })?;
    let mut lambda = T::lit(1e-3);
    let mut iterations = 0;
    while iterations < opt.max_iterations {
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
        let mut cand_params = params.clone();
        for a in 0..p {
            cand_params[a] += da[a];
        }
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
        match pass(views, &cand_params, &cand_poses, skew, lens, true) {
            Some(next) if next.cost < cur.cost => {
                let rel = (cur.cost - next.cost) / cur.cost;
                params = cand_params;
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
    let camera = camera_of(&params, skew, lens)?;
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
        parameter_names: names(skew, lens),
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{BrownConrady, RadialPolynomial};
    use crate::Rotation;
    use nalgebra::Vector3;

    /// The analytic Jacobians against central differences, for both lens models.
    #[test]
    fn point_jacobians_match_central_differences() {
        let pose: Se3<f64> = Se3::new(
            Rotation::from_rotation_vector(&Vector3::new(0.3, -0.2, 0.1)).unwrap(),
            Vector3::new(-0.5, 0.2, 3.0),
        );
        let obj = Vector2::new(0.7f64, -0.4);
        let img = Vector2::new(100.0f64, 200.0);
        let cases: [(bool, LensModel, Vec<f64>); 3] = [
            (
                true,
                LensModel::BrownConrady { radial: 3, tangential: true },
                vec![800.0, 790.0, 320.0, 240.0, 0.5, -0.2, 0.05, 0.01, 0.001, -0.002],
            ),
            (
                false,
                LensModel::BrownConrady { radial: 2, tangential: false },
                vec![800.0, 790.0, 320.0, 240.0, -0.2, 0.05],
            ),
            (true, LensModel::Polynomial { terms: 2 }, vec![800.0, 790.0, 320.0, 240.0, 0.5, 1e-4, -2e-8]),
        ];
        for (skew, lens, params) in cases {
            let p = params.len();
            let cam = camera_of(&params, skew, lens).unwrap();
            let mut ja = vec![0.0; 2 * p];
            let (e0, jb) = point(&cam, p, skew, lens, &pose, &obj, &img, &mut ja).unwrap();
            for a in 0..p {
                let h = 1e-6 * params[a].abs().max(1e-3);
                let mut pp = params.clone();
                pp[a] += h;
                let mut scratch = vec![0.0; 2 * p];
                let (ep, _) = point(
                    &camera_of(&pp, skew, lens).unwrap(),
                    p,
                    skew,
                    lens,
                    &pose,
                    &obj,
                    &img,
                    &mut scratch,
                )
                .unwrap();
                pp[a] -= 2.0 * h;
                let (em, _) = point(
                    &camera_of(&pp, skew, lens).unwrap(),
                    p,
                    skew,
                    lens,
                    &pose,
                    &obj,
                    &img,
                    &mut scratch,
                )
                .unwrap();
                // e = observed - projected, so d(projected) = -(de).
                let num = -(ep - em) / (2.0 * h);
                for r in 0..2 {
                    assert!(
                        (num[r] - ja[r * p + a]).abs() < 1e-5 * (1.0 + num[r].abs()),
                        "{lens:?} param {a} row {r}: {} vs {}",
                        num[r],
                        ja[r * p + a]
                    );
                }
            }
            for c in 0..6 {
                let h = 1e-7;
                let mut d = Vector6::<f64>::zeros();
                d[c] = h;
                let mut scratch = vec![0.0; 2 * p];
                let (ep, _) =
                    point(&cam, p, skew, lens, &(Se3::exp(&d).unwrap() * pose), &obj, &img, &mut scratch)
                        .unwrap();
                d[c] = -h;
                let (em, _) =
                    point(&cam, p, skew, lens, &(Se3::exp(&d).unwrap() * pose), &obj, &img, &mut scratch)
                        .unwrap();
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
            let _ =
                (e0, BrownConrady::<f64>::new(0.0, 0.0, 0.0, 0.0, 0.0), RadialPolynomial::<f64>::new(&[]));
        }
    }
}
