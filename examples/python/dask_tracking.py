#!/usr/bin/env python3
"""Tracking many sequences at once on a dask.distributed cluster, with the posekit wheel.

Each sequence is tracked by its own ``posekit.Tracker`` (a tracker's state is one sequence's:
sequences are independent, so they are the unit of parallel work); the workers receive the
frames, return the poses as plain arrays, and the results are the single-process run's bit for
bit (the same code on the same numbers, in the same order within a sequence). A LocalCluster
stands in for a real one: point ``Client`` at a scheduler's address to scale out.

    python examples/python/dask_tracking.py              # 16 sequences on 2 local workers

Needs ``dask[distributed]`` (the test command's venv has it).
"""

import argparse

import numpy as np

import posekit

CAMERA = (800.0, 800.0, 320.0, 240.0)
SIDE = 0.05
H = SIDE / 2
MARKER = np.array([[-H, H, 0], [H, H, 0], [H, -H, 0], [-H, -H, 0]])


def make_sequence(seed, frames=120, noise_px=0.5):
    """A seeded hand-held view of the marker: the corners' pixels per frame."""
    rng = np.random.default_rng(seed)
    cam = posekit.Camera(*CAMERA)
    f = rng.uniform(0.1, 0.3, 2)
    out = []
    for k in range(frames):
        t = k / 30.0
        rv = [0.5 * np.sin(2 * np.pi * f[0] * t), 0.5 * np.cos(2 * np.pi * f[1] * t), 0.1]
        pose = posekit.Pose(posekit.Rotation.from_rotvec(rv).as_matrix(), [0.01, 0.0, 0.4 + 0.1 * np.sin(t)])
        out.append(cam.project(pose.transform(MARKER)) + rng.normal(size=(4, 2)) * noise_px)
    return np.stack(out)


def track_sequence(pixels, smoothing=False):
    """One sequence through its own tracker: (F, 4, 4) pose matrices (NaN where lost) and the
    statuses. Runs on a worker; everything it returns is plain numpy and strings."""
    tracker = posekit.Tracker(posekit.Camera(*CAMERA), smoothing=smoothing)
    poses, statuses = [], []
    for px in pixels:
        r = tracker.update(MARKER, px)
        poses.append(r.pose.matrix if r.status != "lost" else np.full((4, 4), np.nan))
        statuses.append(r.status)
    return np.stack(poses), statuses


def track_all(client, sequences, smoothing=False):
    """Every sequence on the cluster, results in the input order."""
    futures = client.map(track_sequence, sequences, smoothing=smoothing, pure=False)
    return client.gather(futures)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sequences", type=int, default=16)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    from dask.distributed import Client, LocalCluster

    sequences = [make_sequence(seed) for seed in range(args.sequences)]
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True) as cluster, Client(cluster) as client:
        remote = track_all(client, sequences)
    local = [track_sequence(s) for s in sequences]
    same = all(np.array_equal(a[0], b[0], equal_nan=True) and a[1] == b[1] for a, b in zip(remote, local))
    tracked = sum(s.count("tracked") for _, s in remote)
    print(f"{len(sequences)} sequences, {tracked} frames tracked; identical to the single-process run: {same}")


if __name__ == "__main__":
    main()
