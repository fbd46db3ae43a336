//! The core and the CLI give the same verdict on the same input: the cases of
//! `tests/agreement/` (the wheel's half is `tests/test_agreement.py`, against the same CLI), each
//! solved by `pose_core::solve::solve_pnp_pixels` on the CSV's numbers and by `pose solve` on the
//! file. A pose must agree to 1e-12 (the same code on the same doubles: any difference is a rule
//! that one face applies and the other does not); an error must carry the same message. Scenes
//! with a truth pose are also solved to it by `auto`, within 0.5 degrees: the least-squares
//! optimum sits 0.095 degrees off the truth for the clouds and 0.45 for the boards (0.5 px of
//! noise on 20 points at 6 m), where `cv2.solvePnP` (ITERATIVE) lands too.

use nalgebra::{Matrix3, Vector2, Vector3};
use pose_core::camera::{Camera, Distortion, DistortionModel, Intrinsics};
use pose_core::method::Method;
use pose_core::refine::Options;
use pose_core::solve::solve_pnp_pixels;
use pose_core::{Rotation, Se3};
use std::path::PathBuf;
use std::process::Command;

fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/agreement")
}

fn read_csv(path: &PathBuf) -> (Vec<Vector3<f64>>, Vec<Vector2<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let (mut p3, mut p2) = (vec![], vec![]);
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').skip(1).map(|x| x.parse().unwrap()).collect();
        p3.push(Vector3::new(v[0], v[1], v[2]));
        p2.push(Vector2::new(v[3], v[4]));
    }
    (p3, p2)
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn join(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",")
}

#[test]
fn core_and_cli_agree_on_every_case() {
    let cases: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(cases_dir().join("cases.json")).unwrap()).unwrap();
    let mut compared = 0;
    for case in cases.as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let csv = cases_dir().join(case["csv"].as_str().unwrap());
        let (p3, p2) = read_csv(&csv);
        let k = numbers(&case["intrinsics"]);
        let dist = numbers(&case["dist"]);
        let camera = Camera {
            intrinsics: Intrinsics::new(k[0], k[1], k[2], k[3]).unwrap(),
            distortion: Distortion::from_coefficients(DistortionModel::Brown, &dist).unwrap(),
            size: None,
        };
        for m in case["methods"].as_array().unwrap() {
            let m = m.as_str().unwrap();
            let core = solve_pnp_pixels(&p3, &p2, &camera, Method::parse(m).unwrap(), &Options::default());
            let mut args = vec!["solve".to_string(), csv.to_string_lossy().into_owned()];
            args.extend(["--intrinsics".into(), join(&k), "--method".into(), m.into()]);
            if !dist.is_empty() {
                args.extend(["--dist".into(), join(&dist)]);
            }
            let out = Command::new(env!("CARGO_BIN_EXE_pose")).args(&args).output().unwrap();
            let stdout = String::from_utf8_lossy(&out.stdout);
            let rec: serde_json::Value =
                serde_json::from_str(stdout.lines().next().unwrap_or("null")).unwrap();
            match &core {
                Ok(e) => {
                    assert!(out.status.success(), "{name} {m}: core solved it, the CLI did not: {stdout}");
                    let r = rec["R"].as_array().unwrap();
                    let t = numbers(&rec["t"]);
                    let m3 = e.pose.rotation.matrix();
                    for i in 0..3 {
                        let row = numbers(&r[i]);
                        for j in 0..3 {
                            assert!((row[j] - m3[(i, j)]).abs() <= 1e-12, "{name} {m}: R[{i}][{j}]");
                        }
                        assert!((t[i] - e.pose.translation[i]).abs() <= 1e-12, "{name} {m}: t[{i}]");
                    }
                    let rms = rec["rms_px"].as_f64().unwrap();
                    assert!((rms - e.rms_px).abs() <= 1e-12 * e.rms_px.max(1.0), "{name} {m}: rms");
                }
                Err(e) => {
                    assert!(!out.status.success(), "{name} {m}: the CLI solved what the core refused ({e})");
                    assert_eq!(rec["error"].as_str(), Some(e.to_string().as_str()), "{name} {m}");
                    assert_eq!(rec["kind"].as_str(), Some(e.kind()), "{name} {m}");
                }
            }
            compared += 1;
        }
        if case["truth"].is_object() {
            let r: Vec<Vec<f64>> = case["truth"]["R"].as_array().unwrap().iter().map(numbers).collect();
            let r = Matrix3::from_fn(|i, j| r[i][j]);
            let t = numbers(&case["truth"]["t"]);
            let truth = Se3::new(Rotation::try_from_matrix(&r).unwrap(), Vector3::new(t[0], t[1], t[2]));
            let e = solve_pnp_pixels(&p3, &p2, &camera, Method::Auto, &Options::default()).unwrap();
            let deg = e.pose.rotation.angle_to(&truth.rotation).to_degrees();
            eprintln!("{name}: auto {deg:.3} degrees off the truth");
            assert!(deg < 0.5, "{name}: auto is {deg} degrees off the truth");
        }
    }
    assert!(compared >= 50, "{compared} verdicts compared");
}
