#!/usr/bin/env python3
"""Prints BENCHMARKS.md tables from criterion's results (target/criterion/**/new/estimates.json).

    python3 scripts/bench_table.py rotations     # the parametrization paper's experiment 1

Medians (criterion's median of the per-iteration time), never means.
"""
import json
import os
import platform
import subprocess
import sys

ROOT = os.path.join(os.path.dirname(__file__), "..", "target", "criterion")
EQS = ["3", "3'", "5", "7", "10.8", "10.9", "11", "12", "12'", "13"]


def median_ns(group, bench, param):
    # criterion writes "a/b" benchmark names as "a_b" directories.
    path = os.path.join(ROOT, group, bench.replace("/", "_"), str(param), "new", "estimates.json")
    with open(path) as f:
        return json.load(f)["median"]["point_estimate"]


def cpu():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def rustc():
    return subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()


def rotations():
    sizes = [10, 100, 1000, 10000]
    print(f"Machine: {cpu()}, {os.cpu_count()} cores; {rustc()}; `cargo bench --bench rotations`.")
    print()
    for t in ["f64", "f32"]:
        group = f"paper_fig1_{t}"
        print(f"**{t}**: median time of 5000 rotations of a cloud of N points, in ms "
              f"(in brackets: ns per point rotation)")
        print()
        print("| eq. | " + " | ".join(f"N = {n}" for n in sizes) + " |")
        print("|---|" + "---|" * len(sizes))
        for eq in EQS:
            cells = []
            for n in sizes:
                try:
                    ns = median_ns(group, f"eq{eq}", n)
                    cells.append(f"{ns / 1e6:.3f} ({ns / (5000 * n):.2f})")
                except OSError:
                    cells.append("-")
            print(f"| ({eq}) | " + " | ".join(cells) + " |")
        print()


def dlt():
    sizes = [6, 10, 100, 1000, 10000]
    print(f"Machine: {cpu()}, {os.cpu_count()} cores; {rustc()}; `cargo bench --bench dlt`.")
    print()
    print("Median time per call in microseconds (noise-free scenes; each run first checks that the "
          "true pose is found).")
    print()
    print("| method | type | " + " | ".join(f"N = {n}" for n in sizes) + " |")
    print("|---|---|" + "---|" * len(sizes))
    for bench, label in [("linear_pose", "calibrated (patent T1)"), ("dlt_projection", "uncalibrated P")]:
        for t in ["f64", "f32"]:
            cells = []
            for n in sizes:
                try:
                    cells.append(f"{median_ns(f'dlt_{t}', bench, n) / 1e3:.2f}")
                except OSError:
                    cells.append("-")
            print(f"| {label} | {t} | " + " | ".join(cells) + " |")
    print()


def solver():
    sizes = [6, 10, 100, 1000, 10000]
    methods = ["gn", "lm", "gn-fixed", "gn-fixed-pinv", "lm-fixed", "lm-fixed-eigen", "auto",
               "gn-fixed-pinv+polish", "lm-fixed+polish", "auto-pixels"]
    acc = {}
    try:
        with open(os.path.join(ROOT, "solver_accuracy.jsonl")) as f:
            for line in f:
                r = json.loads(line)
                if "requested" in r:
                    acc[(r["type"], r["method"], r["n"], r["requested"])] = r["iterations"]
                else:
                    acc[(r["type"], r["method"], r["n"])] = r
    except OSError:
        pass
    print(f"Machine: {cpu()}, {os.cpu_count()} cores; {rustc()}; `cargo bench --bench solver`.")
    print()
    for t in ["f64", "f32"]:
        g = f"solver_{t}"
        print(f"**{t}, whole solve** (linear T1 + refinement): median time in microseconds; in brackets the "
              "median rotation error against the truth in degrees and the failures (final RMS more than 1 % "
              "above the updated-LM optimum) out of 16 scenes.")
        print()
        print("| method | " + " | ".join(f"N = {n}" for n in sizes) + " |")
        print("|---|" + "---|" * len(sizes))
        for m in methods:
            cells = []
            for n in sizes:
                try:
                    us = median_ns(g, f"solve/{m}", n) / 1e3
                    a = acc.get((t, m, n))
                    extra = f" ({a['median_rotation_error_deg']:.4f}, {a['failures']})" if a else ""
                    cells.append(f"{us:.1f}{extra}")
                except OSError:
                    cells.append("-")
            print(f"| {m} | " + " | ".join(cells) + " |")
        print()
        print(f"**{t}, one iteration**: `(t(6 iterations) - t(1 iteration)) / 5` in microseconds, from a "
              "start 3 degrees off (divided by the iterations actually run where a method converged sooner).")
        print()
        print("| method | " + " | ".join(f"N = {n}" for n in sizes) + " |")
        print("|---|" + "---|" * len(sizes))
        per = {}
        for m in methods[:6]:
            cells = []
            for n in sizes:
                try:
                    k6 = acc.get((t, m, n, 6), 6)
                    k1 = acc.get((t, m, n, 1), 1)
                    d = (median_ns(g, f"iter/{m}/6", n) - median_ns(g, f"iter/{m}/1", n)) / max(k6 - k1, 1) / 1e3
                    per[(m, n)] = d
                    cells.append(f"{d:.2f}")
                except OSError:
                    cells.append("-")
            print(f"| {m} | " + " | ".join(cells) + " |")
        if ("gn-fixed-pinv", 1000) in per and ("lm", 1000) in per:
            print()
            print(f"At N = 1000 a fixed-pseudo-inverse Gauss-Newton iteration costs "
                  f"{per[('gn-fixed-pinv', 1000)] / per[('lm', 1000)]:.2f} of an updated-Jacobian LM iteration "
                  f"(gn-fixed: {per[('gn-fixed', 1000)] / per[('lm', 1000)]:.2f}).")
        print()


def ransac():
    acc = {}
    try:
        with open(os.path.join(ROOT, "ransac_accuracy.jsonl")) as f:
            for line in f:
                r = json.loads(line)
                acc[(r["type"], r["bench"], r["n"])] = r
    except OSError:
        pass
    print(f"Machine: {cpu()}, {os.cpu_count()} cores; {rustc()}; `cargo bench --bench ransac --features alloc`.")
    print()
    print("Median time per call in microseconds; in brackets the scenes (of 16) where the rotation error is "
          "under 1 degree and, for EPnP and RANSAC, the median rotation error in degrees.")
    print()
    rows = [("P3P (noise-free triple; success: within 0.01 degrees)", "p3p", [None]), ("EPnP, 1 px", "epnp", [10, 100, 1000]),
            ("P3P-RANSAC + refinement, 30 % outliers, 1 px, 4 px threshold", "ransac30", [100, 1000])]
    print("| what | N | f64 | f32 |")
    print("|---|---|---|---|")
    for label, bench, ns in rows:
        for n in ns:
            cells = []
            for t in ["f64", "f32"]:
                try:
                    ns_ = median_ns(f"ransac_{t}", bench, n) if n else median_ns(f"ransac_{t}", bench, "")
                except OSError:
                    try:
                        path = os.path.join(ROOT, f"ransac_{t}", bench, "new", "estimates.json")
                        with open(path) as f:
                            ns_ = json.load(f)["median"]["point_estimate"]
                    except OSError:
                        cells.append("-")
                        continue
                a = acc.get((t, bench, n if n else 3))
                extra = ""
                if a:
                    extra = f" ({a['success']}/{a['scenes']}"
                    if "median_rotation_error_deg" in a:
                        extra += f", {a['median_rotation_error_deg']:.3f}"
                    extra += ")"
                cells.append(f"{ns_ / 1e3:.2f}{extra}")
            print(f"| {label} | {n if n else 3} | " + " | ".join(cells) + " |")
    print()


def toolkit():
    benches = [("random_rotation", "one uniform random rotation (Shoemake)"),
               ("chordal_mean_1000", "chordal mean of 1000 (weighted)"),
               ("geodesic_mean_1000", "geodesic (Karcher) mean of 1000 (weighted)"),
               ("so3_exp_jacobian", "SO(3) exp Jacobian"), ("so3_log_jacobian", "SO(3) log Jacobian"),
               ("so3_act_jacobians", "SO(3) action Jacobians (rotation, point)"),
               ("so3_compose_jacobians", "SO(3) composition Jacobians"), ("so3_inverse_jacobian", "SO(3) inverse Jacobian"),
               ("se3_exp_jacobian", "SE(3) exp Jacobian"), ("se3_log_jacobian", "SE(3) log Jacobian"),
               ("se3_act_jacobians", "SE(3) action Jacobians (motion, point)"),
               ("se3_compose_jacobians", "SE(3) composition Jacobians"), ("se3_inverse_jacobian", "SE(3) inverse Jacobian"),
               ("align_vectors_100", "align_vectors, 100 pairs"), ("slerp", "slerp"), ("nlerp", "nlerp"),
               ("catmull_rom", "Catmull-Rom spline, one evaluation")]
    print(f"Machine: {cpu()}, {os.cpu_count()} cores; {rustc()}; `cargo bench --bench toolkit`.")
    print()
    print("Median time per call in nanoseconds (left convention; the right ones are the same expressions).")
    print()
    print("| what | f64 | f32 |")
    print("|---|---|---|")
    for bench, label in benches:
        cells = []
        for t in ["f64", "f32"]:
            try:
                path = os.path.join(ROOT, f"toolkit_{t}", bench, "new", "estimates.json")
                with open(path) as f:
                    ns = json.load(f)["median"]["point_estimate"]
                cells.append(f"{ns:,.0f}" if ns >= 100 else f"{ns:.1f}")
            except OSError:
                cells.append("-")
        print(f"| {label} | " + " | ".join(cells) + " |")
    print()


if __name__ == "__main__":
    {"rotations": rotations, "dlt": dlt, "solver": solver, "ransac": ransac, "toolkit": toolkit}[sys.argv[1] if len(sys.argv) > 1 else "rotations"]()
