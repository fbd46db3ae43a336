#!/usr/bin/env python3
"""posekit's rotation toolkit against scipy.spatial.transform, in one run, on identical data.

Installs nothing: run it in the test command's venv (`source scripts/python_env.sh`), then

    python benches/peers/toolkit.py            # prints the table
    python benches/peers/toolkit.py --write    # and replaces BENCHMARKS.md's toolkit comparison

Each row: the median time per call of each library called from Python the way its users call
it, the ratio scipy / posekit (above 1: posekit is faster), and the largest angle between the
two libraries' answers (radians; for random sampling, which draws from different generators,
the Kolmogorov-Smirnov p-value of posekit's angles against the Haar distribution instead).
"""

import argparse
import datetime
import pathlib
import platform
import sys
import time

import numpy as np
import scipy
from scipy.spatial.transform import Rotation as SR
from scipy.spatial.transform import Slerp as SSlerp
from scipy.stats import kstest

import posekit

REPEATS = 200


def timed(call, repeats=REPEATS):
    call()  # warm up
    t = []
    for _ in range(repeats):
        s = time.perf_counter()
        call()
        t.append(time.perf_counter() - s)
    return float(np.median(t))


def angle(a, b):
    return float(np.max(SR.from_matrix(np.swapaxes(a, -1, -2) @ b).magnitude()))


def rows():
    rng = np.random.default_rng(1)
    q = SR.random(1000, random_state=rng).as_quat()
    s, p = SR.from_quat(q), posekit.Rotation.from_quat(q)
    w = rng.uniform(0.5, 1.5, 1000)
    centre = SR.random(random_state=rng)
    near = centre * SR.from_rotvec(rng.normal(size=(1000, 3)) * 0.3)
    sn, pn = near, posekit.Rotation.from_quat(near.as_quat())
    b = rng.normal(size=(100, 3))
    a = centre.apply(b) + rng.normal(size=(100, 3)) * 0.01
    v = rng.normal(size=(10000, 3))
    keys = SR.random(10, random_state=rng)
    times = np.arange(10.0)
    t = np.linspace(0, 9, 1000)
    pkeys = posekit.Rotation.from_quat(keys.as_quat())
    out = []

    ours = posekit.Rotation.random(20000, seed=7).magnitude()
    pval = kstest(ours, lambda x: (x - np.sin(x)) / np.pi).pvalue
    out.append(("random(1000)", timed(lambda: SR.random(1000, random_state=rng)),
                timed(lambda: posekit.Rotation.random(1000, seed=3)), f"KS p = {pval:.2f}"))
    out.append(("from_quat(1000) + as_matrix", timed(lambda: SR.from_quat(q).as_matrix()),
                timed(lambda: posekit.Rotation.from_quat(q).as_matrix()),
                f"{angle(s.as_matrix(), p.as_matrix()):.1e}"))
    out.append(("mean of 1000, weighted (chordal)", timed(lambda: sn.mean(weights=w)),
                timed(lambda: pn.mean(weights=w)),
                f"{angle(sn.mean(weights=w).as_matrix(), pn.mean(weights=w).as_matrix()):.1e}"))
    out.append(("align_vectors, 100 pairs", timed(lambda: SR.align_vectors(a, b)),
                timed(lambda: posekit.Rotation.align_vectors(a, b)),
                f"{angle(SR.align_vectors(a, b)[0].as_matrix(), posekit.Rotation.align_vectors(a, b)[0].as_matrix()):.1e}"))
    ss, ps = SSlerp(times, keys), posekit.Slerp(times, pkeys)
    out.append(("Slerp, 10 keys, 1000 times", timed(lambda: ss(t)), timed(lambda: ps(t)),
                f"{angle(ss(t).as_matrix(), ps(t).as_matrix()):.1e}"))
    one_s, one_p = s[0], p[0]
    out.append(("apply, one rotation to 10000 vectors", timed(lambda: one_s.apply(v)), timed(lambda: one_p.apply(v)),
                f"{float(np.max(np.abs(one_s.apply(v) - one_p.apply(v)))):.1e}"))
    # Conversions of 1000 rotations (the stack's other methods), for the whole picture.
    rvs = s.as_rotvec()
    out.append(("from_rotvec(1000)", timed(lambda: SR.from_rotvec(rvs)), timed(lambda: posekit.Rotation.from_rotvec(rvs)),
                f"{angle(SR.from_rotvec(rvs).as_matrix(), posekit.Rotation.from_rotvec(rvs).as_matrix()):.1e}"))
    out.append(("as_quat, 1000", timed(lambda: s.as_quat()), timed(lambda: p.as_quat()),
                f"{float(np.max(np.abs(np.abs(s.as_quat()) - np.abs(p.as_quat())))):.1e}"))
    out.append(("as_rotvec, 1000", timed(lambda: s.as_rotvec()), timed(lambda: p.as_rotvec()),
                f"{float(np.max(np.abs(s.as_rotvec() - p.as_rotvec()))):.1e}"))
    out.append(("magnitude, 1000", timed(lambda: s.magnitude()), timed(lambda: p.magnitude()),
                f"{float(np.max(np.abs(s.magnitude() - p.magnitude()))):.1e}"))
    out.append(("as_euler('ZYX'), 1000", timed(lambda: s.as_euler("ZYX")), timed(lambda: p.as_euler("ZYX")),
                f"{float(np.max(np.abs(s.as_euler('ZYX') - p.as_euler('ZYX')))):.1e}"))
    out.append(("product of two stacks of 1000", timed(lambda: s * s), timed(lambda: p * p),
                f"{angle((s * s).as_matrix(), (p * p).as_matrix()):.1e}"))
    rv = [0.1, 0.2, 0.3]
    out.append(("from_rotvec, one rotation (per-call cost)", timed(lambda: SR.from_rotvec(rv), 2000),
                timed(lambda: posekit.Rotation.from_rotvec(rv), 2000),
                f"{angle(SR.from_rotvec(rv).as_matrix(), posekit.Rotation.from_rotvec(rv).as_matrix()):.1e}"))
    return out


def table(out):
    lines = [
        f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}, "
        f"scipy {scipy.__version__}, numpy {np.__version__}, posekit {posekit.__version__}; "
        f"{datetime.date.today().isoformat()}; `python benches/peers/toolkit.py`.",
        "",
        "| operation | scipy (us) | posekit (us) | scipy / posekit | agreement |",
        "|---|---|---|---|---|",
    ]
    for name, ts, tp, agree in out:
        lines.append(f"| {name} | {ts * 1e6:.1f} | {tp * 1e6:.1f} | {ts / tp:.2f} | {agree} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="replace BENCHMARKS.md's toolkit comparison")
    args = ap.parse_args()
    text = table(rows())
    print(text)
    if args.write:
        path = pathlib.Path(__file__).resolve().parents[2] / "BENCHMARKS.md"
        doc = path.read_text()
        start, end = "<!-- toolkit-peers:start -->", "<!-- toolkit-peers:end -->"
        if start not in doc:
            sys.exit(f"{path}: no {start} marker")
        head, rest = doc.split(start, 1)
        _, tail = rest.split(end, 1)
        path.write_text(head + start + "\n" + text + end + tail)


if __name__ == "__main__":
    main()
