#!/usr/bin/env python3
"""posekit against OpenCV and PoseLib, in one run, on identical seeded data.

Installs nothing: run it in the test command's venv (`source scripts/python_env.sh`), then

    python benches/peers/compare.py            # prints the tables
    python benches/peers/compare.py --write    # and replaces BENCHMARKS.md's comparison section

For every N in 6, 10, 100, 1000, 10000 (1 px noise; RANSAC with 30 % outliers): the median
time per solve, the median rotation (degrees) and relative translation errors, the failure
rate (an exception, ok=False, or a rotation error above 5 degrees), and the ratio of each
peer's time to posekit's (above 1: posekit is faster). Every library is called from Python the
way its users call it; posekit's own time per solve is also measured in a Rust loop
(`_time_core`), and the binding's per-call overhead (argument conversion and the result
object, `_overhead_probe`) is reported separately.
"""

import argparse
import datetime
import pathlib
import platform
import sys
import time

import cv2
import numpy as np
import poselib

import posekit
from posekit import _posekit

K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
POSELIB_CAMERA = {"model": "PINHOLE", "width": 640, "height": 480, "params": [800.0, 800.0, 320.0, 240.0]}
NS = [6, 10, 100, 1000, 10000]
FAIL_DEG = 5.0
# The distortion of the tables "with distortion" (OpenCV's order: k1, k2, p1, p2).
DIST = [-0.25, 0.1, 0.0, 0.0]
DIST_CAMERA = posekit.Camera(800.0, 800.0, 320.0, 240.0, dist=DIST)


# The lenses of the table "through OpenCV's other lenses" (issue 21): its rational model (8),
# the full model with thin prism and tilt (14), and its fisheye model; magnitudes of real
# calibrations.
FULL14 = [-0.28, 0.07, 0.0018, -0.0003, 0.05, 0.12, -0.02, 0.01, 0.002, -0.0004, -0.0015, 0.0003, 0.01, -0.015]
FISHEYE = [-0.012, 0.021, -0.0043, 0.0011]
LENSES = {
    "rational (8 coefficients)": (posekit.Camera(800.0, 800.0, 320.0, 240.0, dist=FULL14[:8]), FULL14[:8], False),
    "thin prism and tilt (14)": (posekit.Camera(800.0, 800.0, 320.0, 240.0, dist=FULL14), FULL14, False),
    "fisheye (cv2.fisheye)": (posekit.Camera(800.0, 800.0, 320.0, 240.0, dist=FISHEYE, model="fisheye"), FISHEYE, True),
}


def random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return posekit.Rotation.from_quat(q).as_matrix()


def scene(rng, n, planar=False, outliers=0.0, dist=False):
    """A cube (or the Z = 0 square) of side 2 at depth 6 from a random pose, in view, 1 px noise;
    through DIST_CAMERA's lens when `dist` is True, through that posekit.Camera when it is one."""
    while True:
        R = random_rotation(rng)
        if planar:  # facing the camera within 60 degrees
            R = posekit.Rotation.from_euler("ZYX", [rng.uniform(-3, 3), rng.uniform(-1, 1), rng.uniform(-1, 1)]).as_matrix()
        t = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 6.0])
        X = rng.uniform(-1, 1, (n, 3))
        if planar:
            X[:, 2] = 0
        Xc = X @ R.T + t
        if dist:
            px = (DIST_CAMERA if dist is True else dist).project(Xc)
        else:
            x = Xc @ K.T
            px = x[:, :2] / x[:, 2:]
        if (Xc[:, 2] > 0.5).all() and ((px > 0) & (px < [640, 480])).all():
            break
    px = px + rng.normal(0, 1.0, px.shape)
    if outliers:
        bad = rng.choice(n, int(round(outliers * n)), replace=False)
        px[bad] = rng.uniform([0, 0], [640, 480], (len(bad), 2))
    return X, px, R, t


def rot_err(Ra, Rb):
    s = np.linalg.norm(Ra - Rb) / (2 * np.sqrt(2))
    return np.degrees(2 * np.arcsin(min(1.0, s)))


def timed(call, repeats):
    """Median wall time of `call()` in microseconds, and its last result."""
    out, ts = None, []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        out = call()
        ts.append(time.perf_counter_ns() - t0)
    return np.median(ts) / 1e3, out


def cv_pose(flag, ransac=False, dist=False):
    d = np.array(DIST) if dist else None

    def solve(X, px):
        if ransac:
            ok, rvec, tvec, _ = cv2.solvePnPRansac(X, px, K, d, reprojectionError=4.0, iterationsCount=1000, confidence=0.999)
        else:
            ok, rvec, tvec = cv2.solvePnP(X, px, K, d, flags=flag)
        if not ok:
            return None
        return cv2.Rodrigues(rvec)[0], tvec.ravel()
    return solve


def cv_lens_pose(coefficients, fisheye):
    d = np.array(coefficients)

    def solve(X, px):
        if fisheye:
            ok, rvec, tvec = cv2.fisheye.solvePnP(X.reshape(-1, 1, 3), px.reshape(-1, 1, 2), K, d)
        else:
            ok, rvec, tvec = cv2.solvePnP(X, px, K, d, flags=cv2.SOLVEPNP_ITERATIVE)
        if not ok:
            return None
        return cv2.Rodrigues(rvec)[0], tvec.ravel()
    return solve


def posekit_lens_pose(cam):
    def solve(X, px):
        p = posekit.solve_pnp(X, px, cam)
        return p.R, p.t
    return solve


def lenses():
    out = []
    for name, (cam, coefficients, fisheye) in LENSES.items():
        peer = "cv2.fisheye.solvePnP" if fisheye else "cv2 ITERATIVE"
        out.append(format_table(f"PnP through OpenCV's {name}, non-planar, 1 px noise", run_table(f"lens {name}", [
            ("posekit solve_pnp(auto)", posekit_lens_pose(cam)),
            (peer, cv_lens_pose(coefficients, fisheye)),
        ], "auto", dist=cam), "Non-planar scenes as in the first table, the pixels through the lens; both solvers are given "
                              "the same coefficients (cv2.fisheye.solvePnP undistorts the points and calls solvePnP)."))
    return "\n".join(out)


def poselib_pose(X, px):
    p, _ = poselib.estimate_absolute_pose(px, X, POSELIB_CAMERA, {"max_reproj_error": 4.0}, {})
    return p.R, p.t


def posekit_pose(method, dist=False):
    cam = DIST_CAMERA if dist else K

    def solve(X, px):
        p = posekit.solve_pnp(X, px, cam, method=method)
        return p.R, p.t
    return solve


def posekit_planar(X, px):
    p = posekit.solve_pnp_planar(X, px, K)[0]
    return p.R, p.t


def posekit_ransac(X, px):
    p, _ = posekit.solve_pnp_ransac(X, px, K, threshold_px=4.0)
    return p.R, p.t


def scenes_for(n):
    return 60 if n <= 100 else (16 if n <= 1000 else 6)


def repeats_for(n):
    return 30 if n <= 100 else (8 if n <= 1000 else 3)


ROWS = {}


def run_table(title, solvers, core_kind, planar=False, outliers=0.0, seed=1, dist=False):
    """solvers: list of (name, callable(X, px) -> (R, t) or None). The first is posekit's."""
    rows = ROWS.setdefault(title, [])
    for n in NS:
        if n < 10 and outliers:
            continue
        rng = np.random.default_rng(seed * 1000 + n)
        data = [scene(rng, n, planar=planar, outliers=outliers, dist=dist) for _ in range(scenes_for(n))]
        # The solvers take turns scene by scene (each one's calls on a scene back to back, warm,
        # as a benchmark loop runs them), so that a burst of the machine's noise (bursts of
        # +50 % lasting seconds) falls on every solver alike and the ratios hold. Call by call
        # would measure cold caches instead: posekit at N = 10 took 9.3 us alone and 15.8 us
        # right after cv2's ITERATIVE.
        stats = {name: ([], [], [], 0) for name, _ in solvers}
        for X, px, R, t in data:
            for name, solve in solvers:
                times, rerr, terr, fails = stats[name]
                try:
                    us, out = timed(lambda: solve(X, px), repeats_for(n))
                except (ValueError, cv2.error, RuntimeError):
                    out, us = None, np.nan
                times.append(us)
                if out is None:
                    stats[name] = (times, rerr, terr, fails + 1)
                    continue
                e = rot_err(out[0], R)
                rerr.append(e)
                terr.append(np.linalg.norm(out[1] - t) / np.linalg.norm(t))
                stats[name] = (times, rerr, terr, fails + (e > FAIL_DEG))
        res = {}
        for name, (times, rerr, terr, fails) in stats.items():
            res[name] = (np.nanmedian(times), np.median(rerr) if rerr else np.nan, np.median(terr) if terr else np.nan, fails / len(data))
        cam = (DIST_CAMERA if dist is True else dist) if dist else K
        core = np.median([np.median(_posekit._time_core(X, px, cam, core_kind, repeats_for(n))) / 1e3 for X, px, _, _ in data])
        rows.append((n, res, core))
        print(f"  {title}: N = {n} done", file=sys.stderr)
    return rows


def format_table(title, rows, note=""):
    names = list(rows[0][1])
    ours = names[0]
    out = [f"### {title}", ""]
    if note:
        out += [note, ""]
    out.append("| N | solver | median time (us) | rotation error (deg) | translation error (rel.) | failures | peer time / posekit |")
    out.append("|---:|---|---:|---:|---:|---:|---:|")
    for n, res, core in rows:
        t0 = res[ours][0]
        for name in names:
            t, r, tr, f = res[name]
            ratio = "" if name == ours else f"{t / t0:.2f}"
            out.append(f"| {n} | {name} | {t:.1f} | {r:.4f} | {tr:.2e} | {100 * f:.0f} % | {ratio} |")
        out.append(f"| {n} | posekit, core alone (Rust loop) | {core:.1f} | | | | |")
    return "\n".join(out) + "\n"


def overhead():
    """The binding's own cost per call: `_overhead_probe` converts the arguments like solve_pnp
    and returns a Pose without solving."""
    lines = ["### The binding's overhead per call", "",
             "`_overhead_probe` converts the arguments exactly as `solve_pnp` does and builds the result Pose, "
             "without solving (median of 20000 calls, microseconds):", "",
             "| N | float64 C-order | float32 | float64 Fortran order | solve_pnp(auto) from Python | core alone (Rust loop) | difference |",
             "|---:|---:|---:|---:|---:|---:|---:|"]
    rng = np.random.default_rng(5)
    for n in [10, 100, 1000]:
        X, px, _, _ = scene(rng, n)
        cam = posekit.Camera(800, 800, 320, 240)
        res = []
        for a, b in [(X, px), (X.astype(np.float32), px.astype(np.float32)), (np.asfortranarray(X), np.asfortranarray(px))]:
            res.append(timed(lambda: _posekit._overhead_probe(a, b, cam), 20000)[0])
        py = timed(lambda: posekit.solve_pnp(X, px, cam), 2000)[0]
        core = np.median(_posekit._time_core(X, px, cam, "auto", 2000)) / 1e3
        lines.append(f"| {n} | {res[0]:.2f} | {res[1]:.2f} | {res[2]:.2f} | {py:.2f} | {core:.2f} | {py - core:.2f} |")
    return "\n".join(lines) + "\n"


def calibration():
    """Zhang's calibration against cv2.calibrateCamera: 12 synthetic views of a 9x6 board."""
    rng = np.random.default_rng(9)
    cam = posekit.Camera(536.0, 536.5, 342.0, 235.5, dist=[-0.27, 0.07, 0.0, 0.0])
    g = np.mgrid[0:9, 0:6].reshape(2, -1).T.astype(float)
    obj = np.c_[g - [4, 2.5], np.zeros(len(g))]
    objs, imgs = [], []
    while len(objs) < 12:
        R = posekit.Rotation.from_euler("ZYX", [rng.uniform(-0.5, 0.5), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6)]).as_matrix()
        Xc = obj @ R.T + [rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(11, 16)]
        px = cam.project(Xc)
        if ((px > 0) & (px < [640, 480])).all():
            objs.append(g.copy())
            imgs.append(px + rng.normal(0, 0.5, px.shape))
    rows = ["### Zhang calibration against cv2.calibrateCamera", "",
            "12 synthetic views of a 9x6 board, 0.5 px noise, k1 = -0.27; radial k1, k2, no tangential, no skew "
            "(OpenCV: FIX_K3 | ZERO_TANGENT_DIST). Median of 10 runs.", "",
            "| solver | median time (ms) | fx error (px) | cx error (px) | k1 error | RMS (px) | peer time / posekit |",
            "|---|---:|---:|---:|---:|---:|---:|"]
    t_ours, c = timed(lambda: posekit.calibrate_zhang(objs, imgs, radial=2), 10)
    obj3 = [np.c_[o, np.zeros(len(o))].astype(np.float32) for o in objs]
    im32 = [i.astype(np.float32) for i in imgs]
    flags = cv2.CALIB_FIX_K3 | cv2.CALIB_ZERO_TANGENT_DIST
    t_cv, out = timed(lambda: cv2.calibrateCamera(obj3, im32, (640, 480), None, None, flags=flags), 10)
    rms, Kcv, dcv, _, _ = out
    rows.append(f"| posekit.calibrate_zhang | {t_ours / 1e3:.2f} | {abs(c.K[0, 0] - 536.0):.3f} | {abs(c.K[0, 2] - 342.0):.3f} | {abs(c.dist[0] + 0.27):.4f} | {c.rms_px:.4f} | |")
    rows.append(f"| cv2.calibrateCamera | {t_cv / 1e3:.2f} | {abs(Kcv[0, 0] - 536.0):.3f} | {abs(Kcv[0, 2] - 342.0):.3f} | {abs(dcv.ravel()[0] + 0.27):.4f} | {rms:.4f} | {t_cv / t_ours:.2f} |")
    return "\n".join(rows) + "\n"


def calibration_models():
    """OpenCV's rational model and its fisheye model calibrated from the same noisy synthetic
    boards by posekit.cv and cv2 with the same flags (issue 21)."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "crates" / "pose-py" / "tests"))
    from test_calibration_models import K0, boards
    from posekit import cv
    rows = ["### Calibrating OpenCV's rational and fisheye models", "",
            "Synthetic boards as in crates/pose-py/tests/test_calibration_models.py (0.2 px noise on 15 views of a 10 x 7 "
            "board, 640 x 480, CALIB_RATIONAL_MODEL; 0.3 px on 34 views of an 8 x 6 board, 1280 x 800 fisheye, "
            "CALIB_FIX_SKEW | CALIB_RECOMPUTE_EXTRINSIC), each library's default criteria. Median of 5 runs.", "",
            "| model | posekit.cv (ms) | cv2 (ms) | RMS posekit / cv2 (px) | peer time / posekit |", "|---|---:|---:|---:|---:|"]
    rng = np.random.default_rng(7)
    objs, imgs = boards(rng, K0, np.array(FULL14[:8]), (640, 480), 15)
    flags = cv2.CALIB_RATIONAL_MODEL
    t_ours, a = timed(lambda: cv.calibrateCamera(objs, imgs, (640, 480), None, None, flags=flags), 5)
    t_cv, b = timed(lambda: cv2.calibrateCamera(objs, imgs, (640, 480), None, None, flags=flags), 5)
    rows.append(f"| rational (8) | {t_ours / 1e3:.2f} | {t_cv / 1e3:.2f} | {a[0]:.6f} / {b[0]:.6f} | {t_cv / t_ours:.1f} |")
    K = np.array([[558.5, 0, 620.5], [0, 560.5, 381.9], [0, 0, 1]])
    objs, imgs = boards(rng, K, np.array([-0.0015, -0.0033, 0.0061, -0.0037]), (1280, 800), 34, board=(8, 6),
                        square=0.04, noise=0.3, fisheye=True, depth=(0.2, 0.5))
    o64 = [o.reshape(-1, 1, 3).astype(np.float64) for o in objs]
    i64 = [i.reshape(-1, 1, 2).astype(np.float64) for i in imgs]
    flags = cv2.fisheye.CALIB_FIX_SKEW | cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC
    t_ours, a = timed(lambda: cv.fisheye.calibrate(objs, imgs, (1280, 800), None, None, flags=flags), 5)
    t_cv, b = timed(lambda: cv2.fisheye.calibrate(o64, i64, (1280, 800), None, None, flags=flags), 5)
    rows.append(f"| fisheye | {t_ours / 1e3:.2f} | {t_cv / 1e3:.2f} | {a[0]:.6f} / {b[0]:.6f} | {t_cv / t_ours:.1f} |")
    return "\n".join(rows) + "\n"


REAL_SETS = [("Zhang", "zhang/corners.csv"), ("OpenCV left", "opencv_left/corners.csv"),
             ("Bouguet (SB corners)", "bouguet/corners_opencv_sb.csv")]


def calibration_real():
    """The real corner sets (tests/data, else ../shared/data or $POSEKIT_DATA), k1 and k2 as above."""
    import csv
    import os
    repo = pathlib.Path(__file__).resolve().parents[2]
    root = pathlib.Path(os.environ.get("POSEKIT_DATA", repo.parent / "shared" / "data"))
    rows = ["### Zhang calibration on the real corner sets", "",
            f"The corner files of `../shared/data` (its README gives their sources); radial k1, k2, no skew "
            "(OpenCV: FIX_K3 | ZERO_TANGENT_DIST), 640 x 480 images. Median of 10 runs; the core alone is "
            "`calibrate` in a Rust loop (`_time_calibrate`), the same options.", "",
            "| set | views x points | posekit.calibrate_zhang (ms) | core alone (ms) | cv2.calibrateCamera (ms) | RMS posekit / cv2 (px) | peer time / posekit |",
            "|---|---|---:|---:|---:|---:|---:|"]
    for name, rel in REAL_SETS:
        # The repository's copy first (tests/data, where the licence allows one).
        path = repo / "tests" / "data" / rel if (repo / "tests" / "data" / rel).exists() else root / rel
        if not path.exists():
            if os.environ.get("CI") == "true":
                raise SystemExit(f"real data not found at {path} (set POSEKIT_DATA)")
            print(f"skipping {name}: {path} not found (set POSEKIT_DATA)", file=sys.stderr)
            continue
        views = {}
        with open(path) as f:
            for r in csv.DictReader(f):
                views.setdefault(r["image_id"], []).append([float(r[k]) for k in ("u", "v", "X", "Y", "Z")])
        arrs = [np.array(v) for v in views.values()]
        objs = [a[:, 2:4].copy() for a in arrs]
        imgs = [a[:, 0:2].copy() for a in arrs]
        t_ours, c = timed(lambda: posekit.calibrate_zhang(objs, imgs, radial=2), 10)
        core = np.median(_posekit._time_calibrate(objs, imgs, 2, 10)) / 1e3
        obj3 = [a[:, 2:5].astype(np.float32) for a in arrs]
        im32 = [i.astype(np.float32) for i in imgs]
        flags = cv2.CALIB_FIX_K3 | cv2.CALIB_ZERO_TANGENT_DIST
        t_cv, out = timed(lambda: cv2.calibrateCamera(obj3, im32, (640, 480), None, None, flags=flags), 10)
        rows.append(f"| {name} | {len(arrs)} x {len(arrs[0])} | {t_ours / 1e3:.2f} | {core / 1e3:.2f} | {t_cv / 1e3:.2f} | "
                    f"{c.rms_px:.6f} / {out[0]:.6f} | {t_cv / t_ours:.2f} |")
    return "\n".join(rows) + "\n"


def header():
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import os
    return (f"Measured {datetime.date.today().isoformat()} on {cpu} ({os.cpu_count()} cores), Python {platform.python_version()}, "
            f"posekit {posekit.__version__}, OpenCV {cv2.__version__}, PoseLib {getattr(poselib, '__version__', '2.0.5')}, numpy {np.__version__}; "
            f"one process, one thread per solve. Command: `python benches/peers/compare.py --write` in the test command's venv.\n")


def plot():
    """benches/figures/peers_time.svg: time per solve against N, log-log, from this run."""
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "scripts"))
    from bench_plots import line_chart

    def series(table, name, label):
        return (label, [(n, res[name][0]) for n, res, _ in ROWS.get(table, []) if name in res])

    out = pathlib.Path(__file__).resolve().parents[2] / "benches" / "figures" / "peers_time.svg"
    np_, pl = "2D-3D, non-planar", "planar"
    line_chart(str(out), "Time per solve from Python, 1 px noise (one run)", "median time (us)", [
        series(np_, "posekit solve_pnp(auto)", "posekit auto, non-planar"),
        series(pl, "posekit solve_pnp(auto)", "posekit auto, planar"),
        series(pl, "posekit solve_pnp_planar", "posekit solve_pnp_planar"),
        series(np_, "posekit solve_pnp(epnp)", "posekit epnp, non-planar"),
        series(np_, "cv2 SQPNP", "cv2 SQPNP, non-planar"),
        series(pl, "cv2 SQPNP", "cv2 SQPNP, planar"),
        series(pl, "cv2 IPPE", "cv2 IPPE, planar"),
        series(np_, "cv2 ITERATIVE", "cv2 ITERATIVE, non-planar"),
        series(np_, "cv2 EPNP", "cv2 EPNP, non-planar"),
    ])
    return "Time per solve against N, log-log: [benches/figures/peers_time.svg](benches/figures/peers_time.svg).\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="replace the comparison section of BENCHMARKS.md")
    ap.add_argument("--ns", help="comma-separated N to run instead of 6,10,100,1000,10000 (not with --write)")
    ap.add_argument("--tables", help="comma-separated subset of nonplanar,planar,distorted,lenses,ransac,overhead,calibration (not with --write)")
    args = ap.parse_args()
    if (args.ns or args.tables) and args.write:
        ap.error("--write regenerates every table: no --ns or --tables with it")
    if args.ns:
        NS[:] = [int(x) for x in args.ns.split(",")]
    want = set(args.tables.split(",")) if args.tables else {"nonplanar", "planar", "distorted", "lenses", "ransac", "overhead",
                                                            "calibration"}
    cv2.setNumThreads(1)
    parts = [header()]
    tables = {
        "nonplanar": lambda: format_table("PnP, non-planar points, 1 px noise", run_table("2D-3D, non-planar", [
            ("posekit solve_pnp(auto)", posekit_pose("auto")),
            ("posekit solve_pnp(epnp)", posekit_pose("epnp")),
            ("cv2 ITERATIVE", cv_pose(cv2.SOLVEPNP_ITERATIVE)),
            ("cv2 EPNP", cv_pose(cv2.SOLVEPNP_EPNP)),
            ("cv2 SQPNP", cv_pose(cv2.SOLVEPNP_SQPNP)),
            ("poselib estimate_absolute_pose", poselib_pose),
        ], "auto"), "PoseLib's entry point is its RANSAC with refinement (default options, 4 px threshold), "
                    "which it runs even without outliers."),
        "planar": lambda: format_table("PnP, planar target (Z = 0), 1 px noise", run_table("planar", [
            ("posekit solve_pnp_planar", posekit_planar),
            ("posekit solve_pnp(auto)", posekit_pose("auto")),
            ("cv2 IPPE", cv_pose(cv2.SOLVEPNP_IPPE)),
            ("cv2 ITERATIVE", cv_pose(cv2.SOLVEPNP_ITERATIVE)),
            ("cv2 SQPNP", cv_pose(cv2.SOLVEPNP_SQPNP)),
        ], "planar", planar=True)),
        # The pixel path (undistortion, the RMS through the lens) must not eat the gain.
        "distorted": lambda: format_table("PnP with distortion (k1 = -0.25, k2 = 0.1), 1 px noise", run_table("distorted", [
            ("posekit solve_pnp(auto)", posekit_pose("auto", dist=True)),
            ("cv2 ITERATIVE", cv_pose(cv2.SOLVEPNP_ITERATIVE, dist=True)),
            ("cv2 SQPNP", cv_pose(cv2.SOLVEPNP_SQPNP, dist=True)),
        ], "auto", dist=True), "Non-planar scenes as in the first table, the pixels through the lens; every solver is given "
                               "the same coefficients. posekit undistorts the pixels and minimises the error on the normalized "
                               "plane (ARCHITECTURE.md), OpenCV's ITERATIVE the pixel error through the lens.") + "\n" +
        format_table("Planar target with distortion (k1 = -0.25, k2 = 0.1), 1 px noise", run_table("distorted planar", [
            ("posekit solve_pnp(auto)", posekit_pose("auto", dist=True)),
            ("cv2 IPPE", cv_pose(cv2.SOLVEPNP_IPPE, dist=True)),
            ("cv2 SQPNP", cv_pose(cv2.SOLVEPNP_SQPNP, dist=True)),
        ], "auto", planar=True, dist=True)),
        "lenses": lenses,
        "ransac": lambda: format_table("RANSAC, 30 % outliers, 1 px noise, 4 px threshold", run_table("ransac", [
            ("posekit solve_pnp_ransac", posekit_ransac),
            ("cv2 solvePnPRansac", cv_pose(None, ransac=True)),
            ("poselib estimate_absolute_pose", poselib_pose),
        ], "ransac", outliers=0.3), "OpenCV with 1000 iterations at most and confidence 0.999 (posekit's defaults), "
                                    "PoseLib with its defaults."),
        "overhead": overhead,
        "calibration": lambda: calibration() + "\n" + calibration_real() + "\n" + calibration_models(),
    }
    unknown = want - set(tables)
    if unknown:
        ap.error(f"unknown tables: {', '.join(sorted(unknown))}")
    parts += [make() for name, make in tables.items() if name in want]
    if args.write:
        parts.append(plot())
    text = "\n".join(parts)
    print(text)
    if args.write:
        path = pathlib.Path(__file__).resolve().parents[2] / "BENCHMARKS.md"
        doc = path.read_text()
        begin, end = "<!-- peers:begin -->", "<!-- peers:end -->"
        block = f"{begin}\n{text}\n{end}"
        if begin in doc:
            doc = doc[: doc.index(begin)] + block + doc[doc.index(end) + len(end):]
        else:
            doc = doc.rstrip() + "\n\n## Against OpenCV and PoseLib (benches/peers/compare.py)\n\n" + block + "\n"
        path.write_text(doc)
        print(f"wrote {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
