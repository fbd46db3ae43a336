//! Benchmark support for `benches/peers/compare.py`: the core timed in a Rust loop, and the
//! binding's own overhead.

use super::*;

/// The binding's own cost: converts the arguments like solve_pnp and returns a Pose without
/// solving (for measuring the per-call overhead).
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, dist=None))]
pub(crate) fn _overhead_probe(
    points3d: &Bound<'_, PyAny>,
    points2d: &Bound<'_, PyAny>,
    camera: &Bound<'_, PyAny>,
    dist: Option<&Bound<'_, PyAny>>,
) -> PyResult<Pose> {
    let (p3, p2) = crate::solve::correspondences(points3d, points2d)?;
    let _cam = camera_arg(camera, dist)?;
    let _ = (p3.len(), p2.len());
    Ok(Pose { inner: Se3::identity(), rms_px: 0.0, iterations: 0, covariance: None, method: "probe".into() })
}

/// Benchmark support (benches/peers): the core's own time per solve in nanoseconds, measured in
/// a Rust loop (arguments converted once), so that the binding's overhead is not in it.
/// ``kind`` is a method name, ``"planar"`` or ``"ransac"`` (threshold 4 px, seed 0).
#[pyfunction]
#[pyo3(signature = (points3d, points2d, camera, kind, repeats, dist=None))]
pub(crate) fn _time_core<'py>(
    py: Python<'py>,
    points3d: &Bound<'py, PyAny>,
    points2d: &Bound<'py, PyAny>,
    camera: &Bound<'py, PyAny>,
    kind: &str,
    repeats: usize,
    dist: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p3 = vectors::<3>(points3d, "points3d")?;
    let p2 = vectors::<2>(points2d, "points2d")?;
    let cam = camera_arg(camera, dist)?;
    let o = Options::default();
    let ro = ransac_options_px(&cam, DEFAULT_RANSAC_THRESHOLD_PX).map_err(|e| err("threshold", e))?;
    let method = if kind == "planar" || kind == "ransac" {
        None
    } else {
        Some(Method::parse(kind).map_err(|e| err("kind", e))?)
    };
    let times = py.detach(|| {
        let mut t = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            let start = std::time::Instant::now();
            let ok = match method {
                Some(m) => solve_pnp_pixels(&p3, &p2, &cam, m, &o).map(|e| e.pose).is_ok(),
                None if kind == "planar" => solve_planar_pixels(&p3, &p2, &cam, &o).is_ok(),
                None => solve_pnp_ransac_pixels(&p3, &p2, &cam, &ro, &o).is_ok(),
            };
            t.push(start.elapsed().as_nanos() as f64);
            std::hint::black_box(ok);
        }
        t
    });
    Ok(times.to_pyarray(py))
}

/// Benchmark support (benches/peers): `calibrate` with `calibrate_zhang`'s default options and
/// ``radial`` coefficients, in a Rust loop over views converted once; nanoseconds per call.
#[pyfunction]
pub(crate) fn _time_calibrate<'py>(
    py: Python<'py>,
    object_points: &Bound<'py, PyAny>,
    image_points: &Bound<'py, PyAny>,
    radial: usize,
    repeats: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let data = calibration_views(object_points, image_points)?;
    let opt = calibration_options(Some(radial), None, None, None, None)?;
    let views: Vec<View<'_, f64>> = data.iter().map(|(o, i)| View { object: o, image: i }).collect();
    let times = py.detach(|| {
        (0..repeats)
            .map(|_| {
                let start = std::time::Instant::now();
                std::hint::black_box(calibrate(&views, &opt).is_ok());
                start.elapsed().as_nanos() as f64
            })
            .collect::<Vec<_>>()
    });
    Ok(times.to_pyarray(py))
}
