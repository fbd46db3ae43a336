#!/usr/bin/env python3
"""Writes a large correspondence CSV for the CLI's streaming benchmark (BENCHMARKS.md):
`python3 scripts/gen_big_csv.py OUT.csv [FRAMES] [POINTS]` (default 10000 x 100), numpy only."""
import sys

import numpy as np

out = sys.argv[1] if len(sys.argv) > 1 else "big.csv"
frames = int(sys.argv[2]) if len(sys.argv) > 2 else 10000
n = int(sys.argv[3]) if len(sys.argv) > 3 else 100
rng = np.random.default_rng(0)
K = np.array([[800, 0, 320], [0, 800, 240], [0, 0, 1.0]])
with open(out, "w") as f:
    f.write("frame,X,Y,Z,u,v\n")
    for fr in range(frames):
        X = rng.uniform(-1, 1, (n, 3))
        a = rng.uniform(-0.3, 0.3, 3)
        th = np.linalg.norm(a)
        k = a / th
        Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        R = np.eye(3) + np.sin(th) * Kx + (1 - np.cos(th)) * Kx @ Kx
        x = (X @ R.T + [0, 0, 6.0]) @ K.T
        px = x[:, :2] / x[:, 2:] + rng.normal(0, 1, (n, 2))
        f.write("".join(f"{fr},{p[0]:.6f},{p[1]:.6f},{p[2]:.6f},{q[0]:.4f},{q[1]:.4f}\n" for p, q in zip(X, px)))
