"""How the acceptance test's limits were chosen (BENCHMARKS.md, "The acceptance test").

For each method, the error of the pose it returns with the test disabled, as an angle (the RMS
of the residuals each through fx and fy, as solve::accept computes it) and as a fraction of the
pixels' RMS spread, on two kinds of scene:
* valid: points in the unit cube (or the Z = 0 square) at 6 units, f = 800 px, 1 px noise
  (the Python tests' scenes), N = 4 .. 30;
* invalid: OpenCV's accuracy-test scenes (test_solvepnp_ransac.cpp: focal lengths 1e-3..100 px,
  rvec in [1e-3, 1]^3, tz in [0.01, 1]) with one trial of generatePose, kept when some points
  lie behind the camera: their pixels are no camera's image.
Then, for a grid of limits, the share of invalid poses refused and of valid ones refused.

    .venv/bin/python scripts/acceptance_study.py
"""

import sys
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "crates" / "pose-py" / "tests"))
import posekit  # noqa: E402
from conftest import K, scene  # noqa: E402

INF = float("inf")


def stats(X, px, Kc, m):
    try:
        p = posekit.solve_pnp(X, px, Kc, method=m, max_rms_angle=INF, max_rms_fraction=INF)
    except ValueError:
        return None
    # The two statistics of solve::accept (squared loss): the RMS of the residuals as angles,
    # each through K's linear part (here without skew), and the RMS in pixels over the pixels'
    # RMS spread about their centroid.
    d = cv2.projectPoints(X, p.rvec, p.t, Kc, None)[0].reshape(-1, 2) - px
    angle = np.sqrt(np.mean((d[:, 0] / Kc[0, 0]) ** 2 + (d[:, 1] / Kc[1, 1]) ** 2))
    spread = np.sqrt(np.mean(np.sum((px - px.mean(0)) ** 2, 1)))
    return angle, p.rms_px / spread


def valid_scenes(trials=500):
    rng = np.random.default_rng(7)
    out = {}
    for n, ms in [(4, ["p3p", "epnp", "auto"]), (6, ["auto", "epnp", "dlt", "posit"]),
                  (10, ["dlt", "posit", "auto", "epnp"]), (30, ["dlt", "auto", "epnp", "posit"])]:
        for m in ms:
            out[(n, m)] = np.array([s for s in (stats(*scene(rng, n)[:2], K, m) for _ in range(trials)) if s])
    for n in [4, 6, 30]:
        for m in ["auto", "epnp", "posit-coplanar", "dlt"]:
            v = [stats(*scene(rng, n, planar=True)[:2], K, m) for _ in range(trials)]
            out[(f"planar {n}", m)] = np.array([s for s in v if s])
    return out


def invalid_scenes(trials=600):
    rng = np.random.default_rng(2)
    rows = []
    for kind, n in [("nonplanar", 500), ("planar", 30), ("tag", 4)]:
        for _ in range(trials):
            if kind == "planar":
                r0, t0 = rng.uniform(1e-3, 1, 3), np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(1e-2, 1)])
                X = np.c_[rng.uniform(-1, 1, (n, 2)), np.zeros(n)] @ cv2.Rodrigues(r0)[0].T + t0
            elif kind == "tag":
                s = rng.uniform(0.01, 1) / 2
                X = np.array([[-s, s, 0], [s, s, 0], [s, -s, 0], [-s, -s, 0]])
            else:
                X = np.c_[rng.uniform(-1, 1, (n, 2)), rng.uniform(5, 10, n)]
            Kc = np.eye(3)
            Kc[0, 0], Kc[1, 1], Kc[0, 2], Kc[1, 2] = rng.uniform(1e-3, 100, 4)
            r = rng.uniform(1e-3, 1, 3)
            t = np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(1e-2, 1)])
            for m in ["auto", "epnp", "p3p", "dlt"]:
                Xs = X[:4] if m == "p3p" else X
                if ((Xs @ cv2.Rodrigues(r)[0].T + t)[:, 2] > 0).all():
                    continue
                px = cv2.projectPoints(Xs, r, t, Kc, None)[0].reshape(-1, 2)
                s = stats(Xs, px, Kc, m)
                if s:
                    rows.append(s)
    return np.array(rows)


def main():
    valid, invalid = valid_scenes(), invalid_scenes()
    exact = np.sum(invalid[:, 0] < 1e-9)
    print(f"{len(invalid)} poses returned on invalid scenes, {exact} of them exact fits (every point behind a "
          "planar target: the mirrored pose in front explains the pixels exactly)")
    print("| limit (angle, fraction) | invalid refused | valid refused (method at N: share) |")
    print("|---|---:|---|")
    for ang in [0.01, 0.02, 0.05, 0.1]:
        for frac in [0.25, 0.5, 1.0]:
            refused = np.mean((invalid[:, 0] > ang) | (invalid[:, 1] > frac))
            worst = [f"{m} {n}: {np.mean((v[:, 0] > ang) | (v[:, 1] > frac)):.1%}" for (n, m), v in valid.items()
                     if len(v) and np.mean((v[:, 0] > ang) | (v[:, 1] > frac)) > 0]
            print(f"| {ang} rad, {frac} | {refused:.1%} | {', '.join(worst) or 'none'} |")
    q = np.quantile(valid[(4, "p3p")][:, 0], 0.99)
    print(f"P3P on 4 points, 1 px noise: 99th percentile {q:.4f} rad")
    print(f"smallest angle among inexact invalid poses: {invalid[invalid[:, 0] >= 1e-9][:, 0].min():.4f} rad")


if __name__ == "__main__":
    main()
