"""Writes the cross-face agreement cases (tests/agreement/*.csv and cases.json): the same scenes,
good and bad, that tests/test_agreement.py sends through the wheel and the CLI, and
crates/pose-cli/tests/agreement.rs through the core and the CLI.

    .venv/bin/python tests/agreement/make_cases.py

Each scene is one frame of `frame,X,Y,Z,u,v` rows, numbers written with repr() so that every
face reads the same doubles. The truth pose is recorded for the scenes that have one.
"""

import json
import pathlib

import numpy as np

HERE = pathlib.Path(__file__).parent
K = [800.0, 800.0, 320.0, 240.0]
DIST = [-0.25, 0.1, 0.0, 0.0]


def rodrigues(w):
    w = np.asarray(w, float)
    th = np.linalg.norm(w)
    if th == 0:
        return np.eye(3)
    k = w / th
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(th) * kx + (1 - np.cos(th)) * kx @ kx


def project(X, R, t, dist):
    c = X @ R.T + t
    x, y = c[:, 0] / c[:, 2], c[:, 1] / c[:, 2]
    if dist:
        k1, k2, p1, p2 = dist
        r2 = x * x + y * y
        rad = 1 + k1 * r2 + k2 * r2 * r2
        x, y = x * rad + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), y * rad + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y
    return np.c_[K[0] * x + K[2], K[1] * y + K[3]]


def main():
    rng = np.random.default_rng(20)
    R = rodrigues([0.2, -0.3, 0.1])
    t = np.array([0.1, -0.2, 6.0])
    cloud = rng.uniform(-1, 1, (20, 3))
    board = np.c_[np.mgrid[0:5, 0:4].reshape(2, -1).T * 0.5 - [1.0, 0.75], np.zeros(20)]
    noise = rng.normal(0, 0.5, (20, 2))
    cases = []

    def add(name, X, px, dist, truth, methods):
        rows = ["frame,X,Y,Z,u,v"] + [",".join(["1"] + [repr(float(v)) for v in (*p, *q)]) for p, q in zip(X, px)]
        (HERE / f"{name}.csv").write_text("\n".join(rows) + "\n")
        cases.append({
            "name": name,
            "csv": f"{name}.csv",
            "intrinsics": K,
            "dist": dist,
            "methods": methods,
            "truth": None if truth is None else {"R": truth[0].tolist(), "t": truth[1].tolist()},
        })

    every = ["dlt", "posit", "posit-coplanar", "p3p", "epnp", "gn", "lm", "gn-fixed", "gn-fixed-pinv",
             "lm-fixed", "lm-fixed-eigen", "auto"]
    add("cloud", cloud, project(cloud, R, t, None) + noise, [], (R, t), every)
    add("cloud_distorted", cloud, project(cloud, R, t, DIST) + noise, DIST, (R, t), every)
    add("board", board, project(board, R, t, None) + noise, [], (R, t), every)
    add("board_distorted", board, project(board, R, t, DIST) + noise, DIST, (R, t), every)
    add("too_few", cloud[:3], project(cloud[:3], R, t, None), [], None, ["epnp", "auto"])
    line = np.c_[np.linspace(-1, 1, 10), np.linspace(-0.5, 0.5, 10), np.linspace(0, 1, 10)]
    add("collinear", line, project(line, R, t, None), [], None, ["dlt", "epnp", "auto"])
    same = np.tile(cloud[:1], (8, 1))
    add("one_point_repeated", same, project(same, R, t, None), [], None, ["epnp", "auto"])
    # Pixels of points behind the camera: no pose in front explains them.
    behind = cloud - [0, 0, 8]
    add("behind_camera", cloud, project(behind, R, t, None), [], None, ["epnp", "auto", "lm"])
    flat = np.tile([[320.0, 240.0]], (20, 1))
    add("all_pixels_equal", cloud, flat, [], None, ["dlt", "auto"])
    (HERE / "cases.json").write_text(json.dumps(cases, indent=1) + "\n")


if __name__ == "__main__":
    main()
