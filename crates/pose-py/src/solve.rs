//! The solvers: `solve_pnp` and its batch, RANSAC, the planar poses, SoftPOSIT, 3D-3D
//! registration, the DLT. Each converts, calls `pose_core::solve`, and wraps.

use super::*;

/// (N, 3) points and their (N, 2) pixels.
type Correspondences = (Pooled<Vector3<f64>>, Pooled<Vector2<f64>>);

/// The 2D-3D correspondences of a call: (N, 3) points and (N, 2) pixels, the same N.
pub(crate) fn correspondences(
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
) -> PyResult<Correspondences> {
    let p3 = pooled_vectors::<3>(points3d, "points3d")?;
    let p2 = pooled_vectors::<2>(points2d, "points2d")?;
    if p3.len() != p2.len() {
        return Err(verr(format!("points2d: {} points for {} 3D points", p2.len(), p3.len())));
    }
    Ok((p3, p2))
}

pub(crate) fn options_from(
    kwargs: Option<&Bound<'_, pyo3::types::PyDict>>,
    cam: &CoreCamera<f64>,
) -> PyResult<Options<f64>> {
    use pose_core::refine::Loss;
    let mut o = Options::<f64>::default();
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            let bad = |_| verr(format!("{key}: expected a number"));
            match key.as_str() {
                "max_iterations" => {
                    o.max_iterations =
                        v.extract().map_err(|_| verr(format!("{key}: expected an int >= 0")))?
                }
                "huber_px" => {
                    o.loss = loss_px(cam, Loss::Huber(v.extract().map_err(bad)?)).map_err(|e| err(&key, e))?
                }
                "cauchy_px" => {
                    o.loss =
                        loss_px(cam, Loss::Cauchy(v.extract().map_err(bad)?)).map_err(|e| err(&key, e))?
                }
                "max_rms_angle" => {
                    o.acceptance = Acceptance::try_new(v.extract().map_err(bad)?, o.acceptance.max_rms_fraction)
                        .map_err(|e| err(&key, e))?
                }
                "max_rms_fraction" => {
                    o.acceptance = Acceptance::try_new(o.acceptance.max_rms_angle, v.extract().map_err(bad)?)
                        .map_err(|e| err(&key, e))?
                }
                other => {
                    return Err(verr(format!(
                        "{other}: unknown option (max_iterations, huber_px, cauchy_px, max_rms_angle, max_rms_fraction)"
                    )))
                }
            }
        }
    }
    Ok(o)
}

/// The pose of a camera from 3D points (N, 3) and their pixels (N, 2).
///
/// ``camera`` is a Camera or a 3x3 K (with ``dist``, OpenCV's coefficients). ``method`` is one of
/// "dlt", "posit", "posit-coplanar", "p3p", "epnp", "gn", "lm", "gn-fixed", "gn-fixed-pinv",
/// "lm-fixed", "lm-fixed-eigen" or "auto" (the default). ``initial`` (a Pose) is refined instead
/// of solving from scratch (OpenCV's ``useExtrinsicGuess``). ``options``: ``max_iterations``,
/// ``huber_px`` or ``cauchy_px`` (a robust loss and its scale in pixels), ``max_rms_angle`` and
/// ``max_rms_fraction`` (the acceptance test: a pose whose RMS error exceeds ``max_rms_angle``
/// times the focal length or ``max_rms_fraction`` of the pixels' spread is refused; defaults
/// in ``posekit.ACCEPTANCE``, the core's ``Acceptance``; ``float("inf")`` disables either). The
/// returned Pose maps world to camera: ``X_cam = R @ X_world + t``. Raises ValueError for a
/// bad argument and SolveError (a ValueError) when the points admit no pose, or no pose that
/// fits them.
///
/// >>> import numpy as np, posekit
/// >>> rng = np.random.default_rng(0)
/// >>> X = rng.uniform(-1, 1, (20, 3))
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> truth = posekit.Pose(posekit.Rotation.from_rotvec([0.1, 0.2, 0.0]).as_matrix(), [0, 0, 6])
/// >>> px = cam.project(truth.transform(X))
/// >>> p = posekit.solve_pnp(X, px, cam)
/// >>> bool(np.allclose(p.R, truth.R, atol=1e-9))
/// True
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None, method="auto", initial=None, **options))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_pnp(
    py: Python<'_>,
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
    method: &str,
    initial: Option<Pose>,
    options: Option<&Bound<'_, pyo3::types::PyDict>>,
) -> PyResult<Pose> {
    let (p3, p2) = correspondences(points3d, points2d)?;
    let cam = camera_arg(camera, dist)?;
    let m = Method::parse(method).map_err(|e| err("method", e))?;
    let o = options_from(options, &cam)?;
    let e = match initial {
        // An initial pose is refined by the named iterative method ("auto": the default one).
        Some(start) => {
            let o = m.refinement_options(&o).map_err(|e| err("initial", e))?;
            py.detach(|| refine_pnp_pixels(&p3, &p2, &cam, &start.inner, &o))
        }
        None => py.detach(|| solve_pnp_pixels(&p3, &p2, &cam, m, &o)),
    }
    .map_err(|e| err("solve_pnp", e))?;
    Ok(Pose::from_estimate(&e))
}

/// Many frames at once, in parallel on every core (the GIL released): ``points3d`` and
/// ``points2d`` are lists of (N_i, 3) / (N_i, 2) arrays or (F, N, 3) / (F, N, 2) arrays. Returns
/// a list of Pose (world to camera); with ``errors="none"`` a failed frame is None instead of
/// raising.
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> X = np.random.default_rng(2).uniform(-1, 1, (4, 30, 3))
/// >>> px = np.stack([cam.project(f + [0, 0, 4 + i]) for i, f in enumerate(X)])
/// >>> [round(float(p.t[2]), 9) for p in posekit.solve_pnp_batch(X, px, cam)]
/// [4.0, 5.0, 6.0, 7.0]
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None, method="auto", errors="raise"))]
pub(crate) fn solve_pnp_batch(
    py: Python<'_>,
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
    method: &str,
    errors: &str,
) -> PyResult<Vec<Option<Pose>>> {
    let frames3: Vec<Bound<'_, PyAny>> = points3d.try_iter()?.collect::<PyResult<_>>()?;
    let frames2: Vec<Bound<'_, PyAny>> = points2d.try_iter()?.collect::<PyResult<_>>()?;
    if frames3.len() != frames2.len() {
        return Err(verr(format!(
            "points2d: {} frames for {} frames of 3D points",
            frames2.len(),
            frames3.len()
        )));
    }
    let mut data = Vec::with_capacity(frames3.len());
    for (i, (a, b)) in frames3.iter().zip(&frames2).enumerate() {
        data.push((vectors::<3>(a, &format!("points3d[{i}]"))?, vectors::<2>(b, &format!("points2d[{i}]"))?));
    }
    let cam = camera_arg(camera, dist)?;
    let m = Method::parse(method).map_err(|e| err("method", e))?;
    let raise = match errors {
        "raise" => true,
        "none" => false,
        e => return Err(verr(format!("errors: expected 'raise' or 'none', got {e:?}"))),
    };
    let o = Options::default();
    let results: Vec<Result<PoseEstimate<f64>, Error>> =
        py.detach(|| data.par_iter().map(|(a, b)| solve_pnp_pixels(a, b, &cam, m, &o)).collect());
    let mut out = Vec::with_capacity(results.len());
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok(e) => out.push(Some(Pose::from_estimate(&e))),
            Err(e) if raise => return Err(err(&format!("frame {i}"), e)),
            Err(_) => out.push(None),
        }
    }
    Ok(out)
}

/// P3P RANSAC on 2D-3D correspondences with outliers, then the patent's solver on the inliers.
/// Returns (Pose, inlier_mask (N,) bool). ``threshold_px`` is the inlier distance in pixels;
/// ``max_trials``, ``confidence`` and ``min_inliers`` default to the core's RansacOptions. The
/// pose maps world to camera.
///
/// >>> import numpy as np, posekit
/// >>> rng = np.random.default_rng(1)
/// >>> X = rng.uniform(-1, 1, (50, 3))
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> px = cam.project(X + [0, 0, 6])
/// >>> px[:10] += rng.uniform(50, 100, (10, 2))
/// >>> pose, inliers = posekit.solve_pnp_ransac(X, px, cam, seed=3)
/// >>> int(inliers.sum()), bool(np.allclose(pose.t, [0, 0, 6], atol=1e-6))
/// (40, True)
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None, threshold_px=None, max_trials=None, confidence=None, min_inliers=None, seed=0, method="p3p"))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_pnp_ransac<'py>(
    py: Python<'py>,
    points3d: &Bound<'py, PyAny>,
    points2d: &Bound<'py, PyAny>,
    camera: &Bound<'py, PyAny>,
    dist: Option<&Bound<'py, PyAny>>,
    threshold_px: Option<f64>,
    max_trials: Option<usize>,
    confidence: Option<f64>,
    min_inliers: Option<usize>,
    seed: u64,
    method: &str,
) -> PyResult<(Pose, Bound<'py, PyArray1<bool>>)> {
    Method::parse(method).and_then(Method::check_ransac).map_err(|e| err("method", e))?;
    let (p3, p2) = correspondences(points3d, points2d)?;
    let cam = camera_arg(camera, dist)?;
    let mut o = ransac_options_px(&cam, threshold_px.unwrap_or(DEFAULT_RANSAC_THRESHOLD_PX))
        .map_err(|e| err("threshold_px", e))?;
    if let Some(n) = max_trials {
        o.max_trials = n;
    }
    if let Some(c) = confidence {
        o.confidence = c;
    }
    if let Some(n) = min_inliers {
        o.min_inliers = n;
    }
    o.seed = seed;
    o.validate().map_err(|e| err("solve_pnp_ransac", e))?;
    let (e, mask) = py
        .detach(|| solve_pnp_ransac_pixels(&p3, &p2, &cam, &o, &Options::default()))
        .map_err(|e| err("solve_pnp_ransac", e))?;
    Ok((Pose::from_estimate(&e), mask.to_pyarray(py)))
}

/// Both poses of a planar target (points with Z = 0, or any common plane), best first, each
/// refined (IPPE, then the solver). A pose maps world to camera.
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> g = np.mgrid[0:4, 0:3].reshape(2, -1).T * 0.1
/// >>> X = np.c_[g, np.zeros(len(g))]
/// >>> truth = posekit.Pose(posekit.Rotation.from_rotvec([0.3, -0.2, 0.1]).as_matrix(), [-0.1, 0, 1])
/// >>> best, other = posekit.solve_pnp_planar(X, cam.project(truth.transform(X)), cam)
/// >>> bool(np.allclose(best.R, truth.R, atol=1e-9)), best.rms_px < other.rms_px
/// (True, True)
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None))]
pub(crate) fn solve_pnp_planar(
    py: Python<'_>,
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<Pose>> {
    let (p3, p2) = correspondences(points3d, points2d)?;
    let cam = camera_arg(camera, dist)?;
    let r = py
        .detach(|| solve_planar_pixels(&p3, &p2, &cam, &Options::default()))
        .map_err(|e| err("solve_pnp_planar", e))?;
    Ok(r.iter().map(Pose::from_estimate).collect())
}

/// Pose and correspondences from model points (M, 3) and unordered pixels (K, 2), SoftPOSIT.
/// ``initial`` is a Pose or a list of Poses to start from (default: the model centred on the
/// optical axis, ten model radii away). Returns (Pose, assignment) where assignment[j] is the
/// model index of pixel j, or -1 when it matched nothing (clutter).
///
/// >>> import numpy as np, posekit
/// >>> cam = posekit.Camera(800, 800, 320, 240)
/// >>> X = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, 0, 1], [0, 1, 1], [1, 1, 1.0]]) - 0.5
/// >>> truth = posekit.Pose(posekit.Rotation.from_rotvec([0.2, 0.3, 0.1]).as_matrix(), [0.1, -0.1, 8])
/// >>> order = np.random.default_rng(0).permutation(8)
/// >>> pose, assignment = posekit.softposit(X, cam.project(truth.transform(X))[order], cam)
/// >>> bool((assignment == order).all()), bool(np.allclose(pose.t, truth.t, atol=1e-3))
/// (True, True)
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, initial=None, dist=None))]
pub(crate) fn softposit<'py>(
    py: Python<'py>,
    points3d: &Bound<'py, PyAny>,
    points2d: &Bound<'py, PyAny>,
    camera: &Bound<'py, PyAny>,
    initial: Option<&Bound<'py, PyAny>>,
    dist: Option<&Bound<'py, PyAny>>,
) -> PyResult<(Pose, Bound<'py, PyArray1<i64>>)> {
    let model = vectors::<3>(points3d, "points3d")?;
    let px = vectors::<2>(points2d, "points2d")?;
    let cam = camera_arg(camera, dist)?;
    let starts: Vec<Se3<f64>> = match initial {
        Some(i) if !i.is_none() => {
            if let Ok(p) = i.extract::<Pose>() {
                vec![p.inner]
            } else {
                let l =
                    i.try_iter().map_err(|_| verr("initial: expected a Pose or a list of Poses".into()))?;
                l.map(|x| {
                    x.and_then(|x| x.extract::<Pose>().map_err(Into::into))
                        .map(|p| p.inner)
                        .map_err(|_| verr("initial: expected Poses".into()))
                })
                .collect::<PyResult<_>>()?
            }
        }
        _ => vec![],
    };
    let (e, assign) =
        py.detach(|| softposit_pixels(&model, &px, &cam, &starts)).map_err(|e| err("softposit", e))?;
    let a: Vec<i64> = assign.iter().map(|c| c.map_or(-1, |c| c as i64)).collect();
    Ok((Pose::from_estimate(&e), a.to_pyarray(py)))
}

/// The rigid motion with target ≈ R @ source + t (Kabsch-Umeyama, weighted least squares): the
/// patent's 3D-3D case (claim 2), for a depth or stereo camera. ``rms_px`` holds the RMS
/// distance in the points' units.
///
/// >>> import numpy as np, posekit
/// >>> A = np.random.default_rng(3).normal(size=(10, 3))
/// >>> R = posekit.Rotation.from_rotvec([0, 0, np.pi / 2]).as_matrix()
/// >>> p = posekit.register_3d3d(A, A @ R.T + [1, 2, 3])
/// >>> bool(np.allclose(p.R, R)), np.round(p.t, 9).tolist()
/// (True, [1.0, 2.0, 3.0])
#[pyfunction]
#[pyo3(signature = (source, target, weights=None))]
pub(crate) fn register_3d3d(
    source: &Bound<'_, PyAny>,
    target: &Bound<'_, PyAny>,
    weights: Option<&Bound<'_, PyAny>>,
) -> PyResult<Pose> {
    let a = vectors::<3>(source, "source")?;
    let b = vectors::<3>(target, "target")?;
    let w = weights.filter(|w| !w.is_none()).map(|w| vec1(w, "weights", a.len())).transpose()?;
    let t = pose_core::register::register_3d3d(&a, &b, w.as_deref()).map_err(|e| err("register_3d3d", e))?;
    let rms = (a.iter().zip(&b).map(|(p, q)| (t.transform_point(p) - q).norm_squared()).sum::<f64>()
        / a.len() as f64)
        .sqrt();
    Ok(Pose { inner: t, rms_px: rms, iterations: 0, covariance: None, method: "kabsch".into() })
}

/// The 3x4 projection matrix P (pixels) from >= 6 correspondences in general position (thesis
/// 1.6.1, Hartley-normalized), scaled so that the last row's rotation part has unit norm.
///
/// >>> import numpy as np, posekit
/// >>> X = np.random.default_rng(4).uniform(-1, 1, (8, 3))
/// >>> K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])
/// >>> x = (X + [0, 0, 5]) @ K.T
/// >>> P = posekit.dlt_projection(X, x[:, :2] / x[:, 2:])
/// >>> K2, R, t = posekit.decompose_projection(P)
/// >>> bool(np.allclose(K2, K)), bool(np.allclose(R, np.eye(3))), np.round(t, 9).tolist()
/// (True, True, [0.0, 0.0, 5.0])
#[pyfunction]
pub(crate) fn dlt_projection<'py>(
    py: Python<'py>,
    points3d: &Bound<'py, PyAny>,
    points2d: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p3 = vectors::<3>(points3d, "points3d")?;
    let p2 = vectors::<2>(points2d, "points2d")?;
    let p = pose_core::dlt::dlt_projection(&p3, &p2).map_err(|e| err("dlt_projection", e))?;
    let rows: Vec<Vec<f64>> = (0..3).map(|i| (0..4).map(|j| p[(i, j)]).collect()).collect();
    PyArray2::from_vec2(py, &rows).map_err(|e| verr(e.to_string()))
}

/// Splits P = K [R | t] (RQ decomposition, positive focal lengths): returns (K, R, t) with the
/// pose world to camera.
///
/// >>> import numpy as np, posekit
/// >>> K = np.array([[800.0, 0, 320], [0, 790, 240], [0, 0, 1]])
/// >>> P = 2.0 * K @ np.c_[posekit.so3_exp([0.1, 0.2, 0.3]), [0.5, 0, 4]]
/// >>> K2, R, t = posekit.decompose_projection(P)
/// >>> bool(np.allclose(K2, K)), np.round(t, 12).tolist()
/// (True, [0.5, 0.0, 4.0])
#[pyfunction]
#[allow(non_snake_case)]
pub(crate) fn decompose_projection<'py>(
    py: Python<'py>,
    P: &Bound<'py, PyAny>,
) -> PyResult<(Arr2<'py>, Arr2<'py>, Arr1<'py>)> {
    let r = rows::<4>(P, "P")?;
    if r.len() != 3 {
        return Err(verr("P: expected a 3x4 matrix".into()));
    }
    let p = Matrix3x4::from_fn(|i, j| r[i][j]);
    let (k, pose) = pose_core::dlt::decompose_projection(&p).map_err(|e| err("P", e))?;
    Ok((mat_out(py, &k.matrix()), mat_out(py, pose.rotation.matrix()), arr1(py, pose.translation.as_slice())))
}
