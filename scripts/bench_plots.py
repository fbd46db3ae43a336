#!/usr/bin/env python3
"""Draws BENCHMARKS.md's plots (SVG, into benches/figures/) from criterion's results.

    cargo bench --bench dlt && cargo bench --bench solver    # fills target/criterion
    python3 scripts/bench_plots.py

- dlt_time.svg: DLT and the patent's linear T1, time against N (f64 and f32);
- solver_time.svg: the whole solve per method against N (f64);
- solver_iteration.svg: one iteration per Jacobian strategy against N, (t(6) - t(1)) / 5 (f64).
Medians (criterion's median), log-log axes. Standard library only: a line chart is 80 lines
of SVG, not worth a plotting dependency in the test environment.
"""
import json
import math
import os
import sys

ROOT = os.path.join(os.path.dirname(__file__), "..")
CRIT = os.path.join(ROOT, "target", "criterion")
OUT = os.path.join(ROOT, "benches", "figures")
SIZES = [6, 10, 100, 1000, 10000]
COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"]


def median_ns(group, bench, n):
    path = os.path.join(CRIT, group, bench, str(n), "new", "estimates.json")
    try:
        with open(path) as f:
            return json.load(f)["median"]["point_estimate"]
    except OSError:
        return None


def line_chart(path, title, ylabel, series, xlabel="N (correspondences)"):
    """series: [(label, [(x, y), ...])], drawn on log-log axes."""
    series = [(l, [(x, y) for x, y in pts if y]) for l, pts in series]
    series = [(l, pts) for l, pts in series if pts]
    if not series:
        print(f"{path}: no data (run the benches first)", file=sys.stderr)
        return False
    xs = [x for _, p in series for x, _ in p]
    ys = [y for _, p in series for _, y in p]
    x0, x1 = math.floor(math.log10(min(xs))), math.ceil(math.log10(max(xs)))
    y0, y1 = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
    w, h, left, right, top, bottom = 820, 520, 80, 200, 40, 60
    pw, ph = w - left - right, h - top - bottom

    def px(x):
        return left + (math.log10(x) - x0) / max(x1 - x0, 1) * pw

    def py(y):
        return top + ph - (math.log10(y) - y0) / max(y1 - y0, 1) * ph

    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
         f'<rect width="{w}" height="{h}" fill="white"/>',
         f'<text x="{left + pw / 2}" y="22" text-anchor="middle" font-size="15">{title}</text>']
    for e in range(x0, x1 + 1):
        x = px(10 ** e)
        s.append(f'<line x1="{x:.1f}" y1="{top}" x2="{x:.1f}" y2="{top + ph}" stroke="#ddd"/>')
        s.append(f'<text x="{x:.1f}" y="{top + ph + 18}" text-anchor="middle">1e{e}</text>')
    for e in range(y0, y1 + 1):
        y = py(10 ** e)
        s.append(f'<line x1="{left}" y1="{y:.1f}" x2="{left + pw}" y2="{y:.1f}" stroke="#ddd"/>')
        s.append(f'<text x="{left - 8}" y="{y + 4:.1f}" text-anchor="end">1e{e}</text>')
    s.append(f'<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="black"/>')
    s.append(f'<text x="{left + pw / 2}" y="{h - 18}" text-anchor="middle">{xlabel}</text>')
    s.append(f'<text transform="translate(20,{top + ph / 2}) rotate(-90)" text-anchor="middle">{ylabel}</text>')
    for k, (label, pts) in enumerate(series):
        c = COLORS[k % len(COLORS)]
        d = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in sorted(pts))
        s.append(f'<polyline points="{d}" fill="none" stroke="{c}" stroke-width="2"/>')
        s += [f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{c}"/>' for x, y in pts]
        ly = top + 10 + 18 * k
        s.append(f'<line x1="{left + pw + 15}" y1="{ly}" x2="{left + pw + 35}" y2="{ly}" stroke="{c}" stroke-width="2"/>')
        s.append(f'<text x="{left + pw + 40}" y="{ly + 4}">{label}</text>')
    s.append("</svg>")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write("\n".join(s) + "\n")
    print(f"wrote {os.path.relpath(path, ROOT)}", file=sys.stderr)
    return True


def main():
    us = lambda ns: ns / 1e3 if ns else None  # noqa: E731
    dlt = []
    for t in ("f64", "f32"):
        for bench, label in (("dlt_projection", "DLT of P"), ("linear_pose", "linear T1")):
            dlt.append((f"{label}, {t}", [(n, us(median_ns(f"dlt_{t}", bench, n))) for n in SIZES]))
    line_chart(os.path.join(OUT, "dlt_time.svg"), "DLT and the patent's linear pose (median)", "time (us)", dlt)
    methods = ["auto", "gn", "lm", "gn-fixed", "gn-fixed-pinv", "gn-fixed-pinv+polish", "lm-fixed", "lm-fixed-eigen"]
    solve = [(m, [(n, us(median_ns("solver_f64", f"solve_{m}", n))) for n in SIZES]) for m in methods]
    line_chart(os.path.join(OUT, "solver_time.svg"), "The whole solve per method, f64, 1 px noise (median)",
               "time (us)", solve)
    it = []
    for m in ["gn", "lm", "gn-fixed", "gn-fixed-pinv", "lm-fixed", "lm-fixed-eigen"]:
        pts = []
        for n in SIZES:
            a, b = median_ns("solver_f64", f"iter_{m}_1", n), median_ns("solver_f64", f"iter_{m}_6", n)
            pts.append((n, (b - a) / 5 / 1e3 if a and b and b > a else None))
        it.append((m, pts))
    line_chart(os.path.join(OUT, "solver_iteration.svg"),
               "One iteration per Jacobian strategy, f64: (t(6) - t(1)) / 5", "time (us)", it)


if __name__ == "__main__":
    main()
