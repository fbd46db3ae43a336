//! The degenerate-scene catalogue: every method of `Method::ALL`, RANSAC and
//! the calibration, on every hostile scene, in f32 and f64. Each cell is either the error
//! variant we expect or, where the scene is still solvable, a pose within a tolerance of the
//! truth. README's reliability section prints this table (`cargo test -p pose-core --features
//! alloc --test suite -- --nocapture degenerate::catalogue` writes it).
#![cfg(feature = "alloc")]

use nalgebra::{Vector2, Vector3};
use pose_core::camera::{BrownConrady, Camera, Distortion, Intrinsics};
use pose_core::refine::Options;
use pose_core::solve::{solve_pnp_pixels, solve_pnp_ransac_pixels, Method};
use pose_core::{Error, Real, Rotation, Se3};

/// A scene: world points, their pixels, the camera, the truth.
struct Scene<T: Real> {
    points: Vec<Vector3<T>>,
    pixels: Vec<Vector2<T>>,
    camera: Camera<T>,
    truth: Se3<T>,
}

fn camera<T: Real>() -> Camera<T> {
    Camera::pinhole(Intrinsics::new(T::lit(800.0), T::lit(800.0), T::lit(320.0), T::lit(240.0)).unwrap())
}

fn truth<T: Real>() -> Se3<T> {
    Se3::new(
        Rotation::from_rotation_vector(&Vector3::new(T::lit(0.2), T::lit(-0.3), T::lit(0.1))).unwrap(),
        Vector3::new(T::lit(0.1), T::lit(-0.05), T::lit(5.0)),
    )
}

fn project<T: Real>(cam: &Camera<T>, pose: &Se3<T>, pts: &[Vector3<T>]) -> Vec<Vector2<T>> {
    pts.iter()
        .map(|p| {
            let c = pose.transform_point(p);
            // Points behind the camera still get a pixel (the pinhole formula), as a broken
            // detector would report.
            cam.intrinsics.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z))
        })
        .collect()
}

/// 20 points in a unit box, non-planar.
fn cloud<T: Real>(n: usize) -> Vec<Vector3<T>> {
    (0..n)
        .map(|i| {
            let f = i as f64;
            Vector3::new(T::lit(f.sin()), T::lit((1.7 * f).cos()), T::lit((0.3 * f + 0.5).sin()))
        })
        .collect()
}

fn scene_from<T: Real>(points: Vec<Vector3<T>>) -> Scene<T> {
    let (cam, t) = (camera(), truth());
    let pixels = project(&cam, &t, &points);
    Scene { points, pixels, camera: cam, truth: t }
}

/// The cases: name and scene (or the error that building its camera gave).
fn cases<T: Real>() -> Vec<(&'static str, Result<Scene<T>, Error>)> {
    let mut out: Vec<(&'static str, Result<Scene<T>, Error>)> = vec![];
    out.push(("too few points (3)", Ok(scene_from(cloud(3)))));
    out.push(("one point repeated", Ok(scene_from(vec![cloud(1)[0]; 20]))));
    out.push((
        "collinear points",
        Ok(scene_from(
            (0..20).map(|i| Vector3::new(T::from_count(i) * T::lit(0.1), T::zero(), T::zero())).collect(),
        )),
    ));
    out.push((
        "coplanar points (Z = 0)",
        Ok(scene_from(
            (0..20)
                .map(|i| {
                    Vector3::new(
                        T::from_count(i % 5) * T::lit(0.3),
                        T::from_count(i / 5) * T::lit(0.3),
                        T::zero(),
                    )
                })
                .collect(),
        )),
    ));
    {
        // All at the same depth: a plane facing the camera.
        let t = truth::<T>();
        let pts: Vec<Vector3<T>> = (0..20)
            .map(|i| {
                let c = Vector3::new(
                    T::from_count(i % 5) * T::lit(0.3) - T::lit(0.6),
                    T::from_count(i / 5) * T::lit(0.3) - T::lit(0.45),
                    T::lit(5.0),
                );
                t.inverse() * c
            })
            .collect();
        out.push(("same depth", Ok(scene_from(pts))));
    }
    {
        let mut s = scene_from(cloud::<T>(20));
        s.truth = Se3::new(s.truth.rotation, Vector3::new(T::zero(), T::zero(), T::lit(-5.0)));
        s.pixels = project(&s.camera, &s.truth, &s.points);
        out.push(("behind the camera", Ok(s)));
    }
    {
        let mut s = scene_from(cloud::<T>(20));
        s.truth = Se3::new(s.truth.rotation, Vector3::new(T::zero(), T::zero(), T::lit(0.3)));
        s.pixels = project(&s.camera, &s.truth, &s.points);
        out.push(("camera inside the cloud", Ok(s)));
    }
    for (name, scale) in [("scene scale 1e-9", 1e-9), ("scene scale 1e9", 1e9)] {
        let t = truth::<T>();
        let pts: Vec<Vector3<T>> = cloud::<T>(20).iter().map(|p| p * T::lit(scale)).collect();
        let truth = Se3::new(t.rotation, t.translation * T::lit(scale));
        let cam = camera();
        let pixels = project(&cam, &truth, &pts);
        out.push((name, Ok(Scene { points: pts, pixels, camera: cam, truth })));
    }
    for (name, f) in
        [("focal length 0", 0.0), ("focal length negative", -800.0), ("focal length NaN", f64::NAN)]
    {
        out.push((
            name,
            Intrinsics::new(T::lit(f), T::lit(800.0), T::lit(320.0), T::lit(240.0))
                .map(|_| unreachable_scene()),
        ));
    }
    {
        let k =
            Intrinsics::with_skew(T::lit(800.0), T::lit(800.0), T::lit(320.0), T::lit(240.0), T::lit(1e6));
        out.push((
            "skew 1e6",
            k.map(|k| {
                let cam = Camera::pinhole(k);
                let (pts, t) = (cloud::<T>(20), truth::<T>());
                let pixels = project(&cam, &t, &pts);
                Scene { points: pts, pixels, camera: cam, truth: t }
            }),
        ));
    }
    {
        // k1 = -1: L(r) = 1 - r^2 folds at r^2 = 1/3, inside a wide image.
        let mut s = scene_from(cloud::<T>(20));
        s.camera = Camera::new(
            s.camera.intrinsics,
            Distortion::BrownConrady(
                BrownConrady::new(T::lit(-1.0), T::zero(), T::zero(), T::zero(), T::zero()).unwrap(),
            ),
        );
        s.pixels = s.pixels.iter().map(|p| p + Vector2::new(T::lit(400.0), T::zero())).collect();
        out.push(("distortion folds (k1 = -1)", Ok(s)));
    }
    {
        let mut s = scene_from(cloud::<T>(20));
        s.pixels = vec![Vector2::new(T::lit(300.0), T::lit(200.0)); 20];
        out.push(("all pixels equal", Ok(s)));
    }
    {
        let mut s = scene_from(cloud::<T>(20));
        s.pixels[3].x = T::lit(f64::NAN);
        out.push(("a NaN pixel", Ok(s)));
    }
    {
        // One world point at the camera centre (its depth is zero, its pixel anything).
        let mut s = scene_from(cloud::<T>(20));
        s.points[5] = s.truth.camera_center();
        s.pixels[5] = Vector2::new(T::lit(320.0), T::lit(240.0));
        out.push(("a point at the camera centre", Ok(s)));
    }
    {
        // Every pixel unrelated to its point: nothing to find.
        let mut s = scene_from(cloud::<T>(20));
        let mut rng = pose_core::rng::Rng::new(9);
        for p in s.pixels.iter_mut() {
            *p = Vector2::new(rng.range(T::zero(), T::lit(640.0)), rng.range(T::zero(), T::lit(480.0)));
        }
        out.push(("all pixels outliers", Ok(s)));
    }
    {
        // Edge-on plane: the plane contains the optical centre's line of sight.
        let pts: Vec<Vector3<T>> = (0..20)
            .map(|i| {
                Vector3::new(
                    T::from_count(i % 5) * T::lit(0.3),
                    T::zero(),
                    T::from_count(i / 5) * T::lit(0.3),
                )
            })
            .collect();
        let t = Se3::new(Rotation::identity(), Vector3::new(T::zero(), T::zero(), T::lit(5.0)));
        let cam = camera();
        let pixels = project(&cam, &t, &pts);
        out.push(("planar target edge-on", Ok(Scene { points: pts, pixels, camera: cam, truth: t })));
    }
    out
}

fn unreachable_scene<T: Real>() -> Scene<T> {
    scene_from(cloud(20))
}

/// What a call returned, as a table cell: the error's variant, or `ok (error deg)`.
/// Rotation error (degrees) under which a pose counts as found on these noise-free scenes:
/// f64 recovers them to 1e-9 degrees; f32 to about 1e-3, and to 0.05 with a skew of 1e6, whose
/// pixels (about 1e5) keep only 1e-2 px in single precision.
fn found_deg<T: Real>() -> f64 {
    if T::EPS.to_f64() < 1e-10 {
        1e-3
    } else {
        0.1
    }
}

/// Above this RMS (pixels) an estimate explains nothing: since the acceptance test
/// (`solve::accept`, regression `bad_pose_marked_good_*`) such a pose must be refused, never
/// returned.
const BAD_FIT_PX: f64 = 10.0;

fn cell<T: Real>(r: &Result<(Se3<T>, T), Error>, truth: &Se3<T>) -> String {
    match r {
        Ok((p, rms)) => {
            let deg = p.rotation.angle_to(&truth.rotation).to_f64().to_degrees();
            if deg < found_deg::<T>() {
                "pose".into()
            } else if rms.to_f64() > BAD_FIT_PX {
                format!("BAD POSE MARKED GOOD (rms {:.1e} px)", rms.to_f64())
            } else {
                format!("WRONG POSE ({deg:.2} deg, rms {:.1e} px)", rms.to_f64())
            }
        }
        Err(e) => format!("{e:?}").split([' ', '(', '{']).next().unwrap_or("?").to_string(),
    }
}

fn outcomes<T: Real>() -> Vec<(String, Vec<String>)> {
    let mut rows = vec![];
    for (name, scene) in cases::<T>() {
        let mut cells = vec![];
        for m in Method::ALL {
            let r = match &scene {
                Ok(s) => solve_pnp_pixels(&s.points, &s.pixels, &s.camera, m, &Options::default())
                    .map(|e| (e.pose, e.rms_px)),
                Err(e) => Err(*e),
            };
            let t = scene.as_ref().map(|s| s.truth).unwrap_or(truth());
            cells.push(cell(&r, &t));
        }
        let r = match &scene {
            Ok(s) => {
                let o = pose_core::solve::ransac_options_px(&s.camera, T::lit(4.0)).unwrap();
                solve_pnp_ransac_pixels(&s.points, &s.pixels, &s.camera, &o, &Options::default())
            }
            Err(e) => Err(*e),
        };
        let t = scene.as_ref().map(|s| s.truth).unwrap_or(truth());
        cells.push(match &r {
            // A consensus of fewer than half the points is reported as such: the caller has the
            // mask and decides.
            Ok((_, mask)) if mask.iter().filter(|m| **m).count() * 2 < mask.len() => {
                format!("partial consensus ({} of {})", mask.iter().filter(|m| **m).count(), mask.len())
            }
            _ => cell(&r.clone().map(|(e, _)| (e.pose, e.rms_px)), &t),
        });
        rows.push((name.to_string(), cells));
    }
    rows
}

/// The expected cell of `(case, column)` where it is not the row's default: `(case, columns, cell)`,
/// columns by name, `*` for every method column but RANSAC. Where f32 differs it says so.
fn expected(case: &str, column: &str, f32: bool) -> &'static str {
    let iterative = ["gn", "lm", "gn-fixed", "gn-fixed-pinv", "lm-fixed", "lm-fixed-eigen", "auto"];
    let is = |c: &[&str]| c.contains(&column);
    let ransac = column == "ransac";
    match case {
        "too few points (3)" => "TooFewPoints",
        "one point repeated" | "collinear points" | "all pixels equal" if ransac => "NoConsensus",
        "one point repeated" | "collinear points" | "all pixels equal" => "Degenerate",
        // DLT and POSIT need 3D structure; P3P's first three points are collinear here.
        "coplanar points (Z = 0)" if is(&["dlt", "posit", "p3p"]) => "Degenerate",
        "coplanar points (Z = 0)" => "pose",
        "same depth" if is(&["dlt", "posit", "p3p"]) => "Degenerate",
        // Coplanar POSIT's fixed point on a plane facing the camera: 4.6 degrees of tilt cost
        // 0.49 px (the tilt is second order in the image); IPPE + refinement is exact.
        "same depth" if column == "posit-coplanar" => "WRONG POSE (4.55 deg, rms 4.9e-1 px)",
        "same depth" => "pose",
        // Pixels of points behind the camera are no camera's image: the best pose with the
        // points in front explains them badly (RMS 40-240 px) and the acceptance test refuses
        // it (before it, the pose was returned with that RMS); RANSAC finds 6.
        "behind the camera" if column == "posit-coplanar" => "Degenerate",
        "behind the camera" if ransac => "partial consensus (6 of 20)",
        "behind the camera" => "PoorFit",
        "camera inside the cloud" if ransac => "pose",
        "camera inside the cloud" if column == "posit" => "NotConverged",
        "camera inside the cloud" if is(&["posit-coplanar", "epnp"]) => "Degenerate",
        "camera inside the cloud" => "BehindCamera",
        // Non-planar points for the coplanar method; f32 POSIT under- and overflows its object
        // matrix at these scales (use the scene's natural units).
        "scene scale 1e-9" | "scene scale 1e9" | "skew 1e6" if column == "posit-coplanar" => "Degenerate",
        "scene scale 1e-9" if f32 && column == "posit" => "Singular",
        "scene scale 1e9" if f32 && column == "posit" => "Degenerate",
        "scene scale 1e-9" | "scene scale 1e9" | "skew 1e6" => "pose",
        "focal length 0" | "focal length negative" => "InvalidArgument",
        "focal length NaN" | "a NaN pixel" => "NonFinite",
        "distortion folds (k1 = -1)" => "Degenerate",
        // The point at the centre has no pixel: the methods that check depths refuse the pose,
        // the others ignore the point (f32 rounding puts it a hair in front or behind).
        "a point at the camera centre" if ransac => "pose",
        "a point at the camera centre" if column == "posit-coplanar" => "Degenerate",
        "a point at the camera centre" if column == "p3p" => "PoorFit",
        // The closed forms: which side of the centre rounding puts the point decides, and the
        // pixels' rounding moves it (K^-1 by reciprocals moved EPnP from Degenerate to PoorFit
        // in f64, and to a pose in f32): a hair behind (BehindCamera, or Degenerate where every
        // candidate is refused), a hair in front with its pixel far from the observed one
        // (PoorFit), or in front projecting onto it (a pose the acceptance test verified).
        // Any of these; never a wrong pose, a panic or NaN.
        "a point at the camera centre" if is(&["dlt", "epnp", "posit"]) => {
            "pose|PoorFit|BehindCamera|Degenerate"
        }
        "a point at the camera centre" if is(&iterative) => {
            if f32 {
                "Singular"
            } else {
                "BehindCamera"
            }
        }
        "all pixels outliers" if ransac => "NoConsensus",
        "all pixels outliers" if column == "posit-coplanar" => "Degenerate",
        "all pixels outliers" => "PoorFit",
        "planar target edge-on" if ransac => "NoConsensus",
        "planar target edge-on" if is(&["posit-coplanar", "epnp"]) => "pose",
        "planar target edge-on" => "Degenerate",
        _ => "?",
    }
}

/// `(degrees, rms px)` of a "WRONG POSE (4.55 deg, rms 4.9e-1 px)" cell.
fn wrong_pose_numbers(cell: &str) -> Option<(f64, f64)> {
    let inner = cell.strip_prefix("WRONG POSE (")?.strip_suffix(" px)")?;
    let (deg, rms) = inner.split_once(" deg, rms ")?;
    Some((deg.parse().ok()?, rms.parse().ok()?))
}

/// A cell as expected: the same verdict and, for a wrong pose, its numbers (not their
/// formatting) within 0.05 degrees and 5 % of the RMS, about the difference between f32 and
/// f64 on that scene (the table prints two decimals and two digits).
/// `want` may list alternatives separated by `|` (a knife edge of rounding).
fn cell_matches(got: &str, want: &str) -> bool {
    want.split('|').any(|want| match (wrong_pose_numbers(got), wrong_pose_numbers(want)) {
        (Some((gd, gr)), Some((wd, wr))) => (gd - wd).abs() <= 0.05 && (gr - wr).abs() <= 0.05 * wr,
        _ => got == want,
    })
}

fn check_catalogue<T: Real>() {
    let columns: Vec<&str> = Method::ALL.iter().map(|m| m.name()).chain(["ransac"]).collect();
    let f32 = T::EPS.to_f64() > 1e-10;
    let mut bad = vec![];
    println!("\n{}\n| case | {} |\n|---|{}", T::NAME, columns.join(" | "), "---|".repeat(columns.len()));
    for (case, cells) in outcomes::<T>() {
        println!("| {case} | {} |", cells.join(" | "));
        for (col, got) in columns.iter().zip(&cells) {
            if !cell_matches(got, expected(&case, col, f32)) {
                bad.push(format!("{case} / {col}: got {got}, expected {}", expected(&case, col, f32)));
            }
        }
    }
    assert!(bad.is_empty(), "{}:\n{}", T::NAME, bad.join("\n"));
}

#[test]
fn wrong_pose_cells_compare_by_their_numbers() {
    let want = "WRONG POSE (4.55 deg, rms 4.9e-1 px)";
    assert!(cell_matches("WRONG POSE (4.58 deg, rms 4.8e-1 px)", want));
    assert!(!cell_matches("WRONG POSE (4.70 deg, rms 4.9e-1 px)", want));
    assert!(!cell_matches("WRONG POSE (4.55 deg, rms 6.0e-1 px)", want));
    assert!(!cell_matches("pose", want));
    assert!(cell_matches("PoorFit", "pose|PoorFit") && !cell_matches("Degenerate", "pose|PoorFit"));
}

#[test]
fn catalogue_f64() {
    check_catalogue::<f64>();
}

#[test]
fn catalogue_f32() {
    check_catalogue::<f32>();
}

/// Zhang's closed form needs views of the target at different orientations: parallel views
/// (the same rotation, different distances) leave `B` undetermined, and the calibration says
/// which error it is instead of returning intrinsics.
fn parallel_views_are_refused<T: Real>() {
    use pose_core::calib::{calibrate, CalibrationOptions, View};
    let k = Intrinsics::new(T::lit(800.0), T::lit(780.0), T::lit(320.0), T::lit(240.0)).unwrap();
    let grid: Vec<Vector2<T>> = (0..54)
        .map(|i| Vector2::new(T::from_count(i % 9) * T::lit(0.1), T::from_count(i / 9) * T::lit(0.1)))
        .collect();
    let r = Rotation::from_rotation_vector(&Vector3::new(T::lit(0.2), T::lit(0.1), T::zero())).unwrap();
    let images: Vec<Vec<Vector2<T>>> = [2.0, 2.5, 3.0, 3.5]
        .iter()
        .map(|d| {
            let t = Se3::new(r, Vector3::new(T::lit(-0.4), T::lit(-0.25), T::lit(*d)));
            grid.iter()
                .map(|g| {
                    let c = t.transform_point(&Vector3::new(g.x, g.y, T::zero()));
                    k.normalized_to_pixel(&Vector2::new(c.x / c.z, c.y / c.z))
                })
                .collect()
        })
        .collect();
    let views: Vec<View<T>> = images.iter().map(|im| View { object: &grid, image: im }).collect();
    let e = calibrate(&views, &CalibrationOptions::default());
    assert!(matches!(e, Err(Error::Degenerate { .. })), "{}: {e:?}", T::NAME);
}

#[test]
fn calibration_parallel_views_f64() {
    parallel_views_are_refused::<f64>();
}

#[test]
fn calibration_parallel_views_f32() {
    parallel_views_are_refused::<f32>();
}
