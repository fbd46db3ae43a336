#!/usr/bin/env python3
"""AR tracking: posekit's Tracker against per-frame cv2, on seeded hand-held sequences.

Installs nothing: run it in the test command's venv (`source scripts/python_env.sh`), then

    python benches/peers/tracking.py            # prints the tables
    python benches/peers/tracking.py --write    # and replaces BENCHMARKS.md's tracking section
    python benches/peers/tracking.py --sweep    # the smoothing's trade-off over its knobs

The sequences (seeded): a 5 cm square marker and a 9 x 6 board (2.5 cm squares) seen by a
640 x 480 camera (f = 800 px) at 0.2-1.5 m, 30 frames per second; the hand's motion is a sum
of slow sinusoids whose tilt passes through the face-on view (where the planar ambiguity bites)
plus a tremor of 0.15 degrees at 9 and 11 Hz; corner noise 0.3, 0.6 and 1 px; 2 % of the frames
have one corner off by 20-50 px, 2 % have no target. The still sequences hold the target at
rest, then turn it by 10 degrees in one frame.

Per configuration: the flip rate (frames whose rotation error is above 20 degrees while the
better of the frame's two IPPE poses is within 5), the median rotation error (degrees) and
translation error (relative to the distance), the jitter at rest (RMS of the frame-to-frame
rotation, degrees), the lag after the step (frames until the mean response covers 90 % of it)
and the median time per frame. Peers: cv2 IPPE_SQUARE per frame (IPPE for the board), and cv2
ITERATIVE with useExtrinsicGuess from the previous frame's pose.
"""

import argparse
import datetime
import pathlib
import platform
import time

import cv2
import numpy as np

import posekit

K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
CAM = posekit.Camera(800.0, 800.0, 320.0, 240.0)
FPS = 30.0
FRAMES = 300
SIDE = 0.05
H = SIDE / 2
MARKER = np.array([[-H, H, 0], [H, H, 0], [H, -H, 0], [-H, -H, 0]])
BOARD = np.array([[0.025 * (i % 9) - 0.1, 0.025 * (i // 9) - 0.0625, 0.0] for i in range(54)])
TARGETS = {"5 cm marker": (MARKER, (0.2, 0.8)), "9 x 6 board": (BOARD, (0.4, 1.5))}
NOISES = [0.3, 0.6, 1.0]
SEQUENCES = 4
FLIP_DEG, BETTER_DEG = 20.0, 5.0


def rot(rv):
    return cv2.Rodrigues(np.asarray(rv, float))[0]


def angle_deg(Ra, Rb):
    return float(np.degrees(np.linalg.norm(cv2.Rodrigues(Ra @ Rb.T)[0])))


def hand_sequence(rng, depth):
    """Truth poses (R, t) of a hand-held view: slow tilts through face-on, a tremor, a drifting
    distance within `depth`."""
    t = np.arange(FRAMES) / FPS
    f = rng.uniform(0.08, 0.3, 3)
    ph = rng.uniform(0, 2 * np.pi, 6)
    tilt = np.radians(35)
    ax = tilt * np.sin(2 * np.pi * f[0] * t + ph[0])
    ay = tilt * np.sin(2 * np.pi * f[1] * t + ph[1])
    az = np.radians(20) * np.sin(2 * np.pi * f[2] * t + ph[2])
    trem = np.radians(0.15) * (np.sin(2 * np.pi * 9 * t + ph[3]) + np.sin(2 * np.pi * 11 * t + ph[4]))
    lo, hi = depth
    d = lo + (hi - lo) * 0.5 * (1 + np.sin(2 * np.pi * 0.05 * t + ph[5]))
    out = []
    for k in range(FRAMES):
        R = rot([ax[k] + trem[k], ay[k] - trem[k], az[k]])
        tv = np.array([0.1 * d[k] * np.sin(0.3 * t[k]), 0.08 * d[k] * np.cos(0.2 * t[k]), d[k]])
        out.append((R, tv))
    return out


def still_sequence(rng, depth):
    """At rest for 60 frames (a random tilt of 10-35 degrees), then turned by 10 degrees about the
    vertical axis in one frame and held for 30."""
    tilt = rng.uniform(np.radians(10), np.radians(35))
    R0 = rot([tilt * rng.choice([-1, 1]), rng.uniform(-0.2, 0.2), rng.uniform(-0.3, 0.3)])
    tv = np.array([0.02, -0.01, float(np.mean(depth))])
    step = rot([0.0, np.radians(10), 0.0])
    return [(R0, tv)] * 60 + [(step @ R0, tv)] * 30


def observe(rng, X, seq, noise, events):
    """Pixels per frame (None for a missing target), with noise and the outlier corners."""
    frames = []
    for R, tv in seq:
        c = X @ R.T + tv
        px = c[:, :2] / c[:, 2:] * 800.0 + [320.0, 240.0]
        px = px + rng.normal(size=px.shape) * noise
        if events:
            u = rng.uniform()
            if u < 0.02:
                frames.append(None)
                continue
            if u < 0.04:
                i = rng.integers(len(px))
                a = rng.uniform(0, 2 * np.pi)
                px[i] += rng.uniform(20, 50) * np.array([np.cos(a), np.sin(a)])
        frames.append(px)
    return frames


class PosekitTracker:
    def __init__(self, X, **kw):
        self.X, self.t = X, posekit.Tracker(CAM, **kw)

    def __call__(self, px):
        r = self.t.update(None, None) if px is None else self.t.update(self.X, px)
        return None if r.status == "lost" else (r.pose.R, r.pose.t)


class Cv2PerFrame:
    def __init__(self, X):
        self.X = X
        self.flag = cv2.SOLVEPNP_IPPE_SQUARE if len(X) == 4 else cv2.SOLVEPNP_IPPE

    def __call__(self, px):
        if px is None:
            return None
        ok, rv, tv = cv2.solvePnP(self.X, px, K, None, flags=self.flag)
        return (rot(rv), tv.ravel()) if ok else None


class Cv2Iterative:
    """ITERATIVE with useExtrinsicGuess from the previous frame's pose (IPPE to start)."""

    def __init__(self, X):
        self.X, self.first, self.last = X, Cv2PerFrame(X), None

    def __call__(self, px):
        if px is None:
            return None
        if self.last is None:
            p = self.first(px)
            if p is not None:
                self.last = (cv2.Rodrigues(p[0])[0], p[1].reshape(3, 1))
            return p
        ok, rv, tv = cv2.solvePnP(self.X, px, K, None, self.last[0].copy(), self.last[1].copy(), True,
                                  cv2.SOLVEPNP_ITERATIVE)
        if not ok:
            return None
        self.last = (rv, tv)
        return rot(rv), tv.ravel()


CONFIGS = {
    "posekit Tracker, velocity": lambda X: PosekitTracker(X),
    "posekit Tracker, constant": lambda X: PosekitTracker(X, motion="constant"),
    "posekit Tracker, velocity, smoothed": lambda X: PosekitTracker(X, smoothing=True),
    "cv2 IPPE per frame": Cv2PerFrame,
    "cv2 ITERATIVE from the previous pose": Cv2Iterative,
}


def better_branch_deg(X, px, R):
    """The rotation error of the better of the frame's two IPPE poses."""
    flag = cv2.SOLVEPNP_IPPE_SQUARE if len(X) == 4 else cv2.SOLVEPNP_IPPE
    n, rvs, _, _ = cv2.solvePnPGeneric(X, px, K, None, flags=flag)
    return min(angle_deg(rot(r), R) for r in rvs) if n else np.inf


def run_hand(name, X, depth, configs=None):
    configs = configs or CONFIGS
    rows = {c: {"flips": 0, "eligible": 0, "rot": [], "trans": [], "time": []} for c in configs}
    for noise in NOISES:
        for s in range(SEQUENCES):
            seed = 1000 * NOISES.index(noise) + s + (0 if len(X) == 4 else 50000)
            rng = np.random.default_rng(seed)
            seq = hand_sequence(rng, depth)
            frames = observe(rng, X, seq, noise, events=True)
            better = [better_branch_deg(X, px, R) if px is not None else np.inf for px, (R, _) in zip(frames, seq)]
            for c, make in configs.items():
                solver = make(X)
                r = rows[c]
                for px, (R, tv), b in zip(frames, seq, better):
                    a = time.perf_counter()
                    p = solver(px)
                    r["time"].append(time.perf_counter() - a)
                    if p is None:
                        continue
                    e = angle_deg(p[0], R)
                    r["rot"].append(e)
                    r["trans"].append(np.linalg.norm(p[1] - tv) / np.linalg.norm(tv))
                    if b <= BETTER_DEG:
                        r["eligible"] += 1
                        r["flips"] += e > FLIP_DEG
    return rows


def run_still(X, depth, configs=None):
    out = {}
    for c, make in (configs or CONFIGS).items():
        jitter, progress, times = [], np.zeros(6), []
        count = 0
        for noise in NOISES:
            for s in range(SEQUENCES):
                rng = np.random.default_rng(7000 + 100 * NOISES.index(noise) + s + (0 if len(X) == 4 else 50000))
                seq = still_sequence(rng, depth)
                frames = observe(rng, X, seq, noise, events=False)
                solver = make(X)
                prev = None
                R0 = seq[0][0]
                for k, (px, (R, _)) in enumerate(zip(frames, seq)):
                    a = time.perf_counter()
                    p = solver(px)
                    times.append(time.perf_counter() - a)
                    if p is None:
                        prev = None
                        continue
                    if 20 <= k < 60 and prev is not None:
                        jitter.append(angle_deg(p[0], prev))
                    if 60 <= k < 66:
                        w = cv2.Rodrigues(p[0] @ R0.T)[0].ravel()
                        progress[k - 60] += w[1] / np.radians(10)
                    prev = p[0]
                count += 1
        progress /= count
        lag = next((k for k, v in enumerate(progress) if v >= 0.9), len(progress))
        out[c] = {"jitter": float(np.sqrt(np.mean(np.square(jitter)))), "lag": lag, "progress": progress}
    return out


def table(name, X, depth):
    hand = run_hand(name, X, depth)
    still = run_still(X, depth)
    ref = "cv2 IPPE per frame"
    lines = [
        f"### {name} at {depth[0]}-{depth[1]} m",
        "",
        "| configuration | flip rate | flips / frames | rotation error (deg) | translation error (rel.) | jitter at rest (deg) | lag after a step (frames) | time per frame (us) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for c in CONFIGS:
        h, s = hand[c], still[c]
        rate = h["flips"] / max(h["eligible"], 1)
        lines.append(
            f"| {c} | {100 * rate:.2f} % | {h['flips']} / {h['eligible']} | {np.median(h['rot']):.3f} | "
            f"{np.median(h['trans']):.2e} | {s['jitter']:.3f} | {s['lag']} | {1e6 * np.median(h['time']):.1f} |"
        )
    t_ref = np.median(hand[ref]["time"])
    f_ref = hand[ref]["flips"] / max(hand[ref]["eligible"], 1)
    ours = hand["posekit Tracker, velocity"]
    f_ours = ours["flips"] / max(ours["eligible"], 1)
    smooth, raw = still["posekit Tracker, velocity, smoothed"], still["posekit Tracker, velocity"]
    lines += [
        "",
        (f"Flip rate against cv2 per frame: {f_ours / f_ref:.3f} (target <= 0.1)" if f_ref else
         f"Flips: {ours['flips']} (posekit) and 0 (cv2 per frame): this target is not ambiguous at these distances")
        + f"; smoothed jitter over unsmoothed: {smooth['jitter'] / raw['jitter']:.2f} (target <= 0.5) "
        f"with a lag of {smooth['lag']} frames (<= 2; mean response {', '.join(f'{v:.2f}' for v in smooth['progress'][:3])} "
        f"at the step's frame and the two after); time per frame over one cv2 call: "
        f"{np.median(ours['time']) / t_ref:.2f} (target <= 1).",
        "",
    ]
    return lines


def sweep():
    """The smoothing's trade-off over a grid of its three knobs, through the Tracker itself:
    per target the jitter ratio, the lag and the hand's median rotation error smoothed over raw
    (how the defaults were chosen: ARCHITECTURE.md, "Tracking")."""
    raw = {}
    for name, (X, depth) in TARGETS.items():
        configs = {"raw": lambda X: PosekitTracker(X)}
        raw[name] = (run_still(X, depth, configs)["raw"], np.median(run_hand(name, X, depth, configs)["raw"]["rot"]))
    for mc in (0.005, 0.01, 0.02, 0.05):
        for beta in (0.02, 0.05, 0.1, 0.12):
            for dc in (0.03, 0.05, 0.1):
                knobs = {"min_cutoff": mc, "beta": beta, "derivative_cutoff": dc}
                configs = {"s": lambda X: PosekitTracker(X, smoothing=knobs)}
                row = [f"min_cutoff {mc} beta {beta} derivative_cutoff {dc}"]
                for name, (X, depth) in TARGETS.items():
                    st = run_still(X, depth, configs)["s"]
                    rot = np.median(run_hand(name, X, depth, configs)["s"]["rot"])
                    row.append(f"{name}: jitter {st['jitter'] / raw[name][0]['jitter']:.2f} lag {st['lag']} "
                               f"rotation error {rot / raw[name][1]:.2f}")
                print(" | ".join(row), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help="replace BENCHMARKS.md's tracking section")
    ap.add_argument("--sweep", action="store_true", help="print the smoothing's trade-off over a grid of its knobs")
    args = ap.parse_args()
    if args.sweep:
        sweep()
        return
    lines = [
        f"Measured {datetime.date.today()} on {platform.processor() or platform.machine()}, Python "
        f"{platform.python_version()}, posekit {posekit.__version__}, OpenCV {cv2.__version__}; "
        f"{len(NOISES)} noise levels x {SEQUENCES} sequences x {FRAMES} frames per target, and as many still "
        "sequences. Command: `python benches/peers/tracking.py --write`.",
        "",
    ]
    for name, (X, depth) in TARGETS.items():
        lines += table(name, X, depth)
    text = "\n".join(lines)
    print(text)
    if args.write:
        path = pathlib.Path(__file__).resolve().parents[2] / "BENCHMARKS.md"
        doc = path.read_text()
        begin, end = "<!-- tracking:begin -->", "<!-- tracking:end -->"
        if begin not in doc:
            doc = doc.rstrip("\n") + f"\n\n## Tracking (benches/peers/tracking.py)\n\n{begin}\n{end}\n"
        a, b = doc.index(begin) + len(begin), doc.index(end)
        path.write_text(doc[:a] + "\n" + text + "\n" + doc[b:])


if __name__ == "__main__":
    main()
