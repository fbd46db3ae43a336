"""Shared fixtures: seeded synthetic scenes and the real data directory."""

import os
import pathlib

import numpy as np
import pytest


REPO = pathlib.Path(__file__).resolve().parents[3]


def dataset(name):
    """A real data set: the repository's copy (tests/data/NAME, where its licence allows one),
    else `$POSEKIT_DATA/NAME` or ../shared/data/NAME beside the repository; the test skips where
    it is absent, and fails on CI."""
    vendored = REPO / "tests" / "data" / name
    if vendored.is_dir():
        return vendored
    root = pathlib.Path(os.environ.get("POSEKIT_DATA", REPO.parent / "shared" / "data"))
    if (root / name).is_dir():
        return root / name
    if os.environ.get("CI") == "true":
        pytest.fail(f"real data set {name} not found at {root / name} (set POSEKIT_DATA)")
    pytest.skip(f"real data set {name} not found at {root / name} (set POSEKIT_DATA)")


class _Data:
    """`data / "name"` is `dataset("name")`."""

    def __truediv__(self, name):
        return dataset(name)


@pytest.fixture
def data():
    return _Data()


K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])


def random_rotation(rng):
    """Shoemake's uniform rotation, as a matrix."""
    u1, u2, u3 = rng.uniform(size=3)
    a, b = np.sqrt(1 - u1), np.sqrt(u1)
    x, y, z, w = a * np.sin(2 * np.pi * u2), a * np.cos(2 * np.pi * u2), b * np.sin(2 * np.pi * u3), b * np.cos(2 * np.pi * u3)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def scene(rng, n, noise_px=1.0, planar=False, depth=6.0):
    """Points in a unit cube (or the Z=0 square) seen from a random pose at `depth`, all in front
    of the camera and inside a 640x480 image; pixels with Gaussian noise."""
    while True:
        R = random_rotation(rng)
        t = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), depth])
        X = rng.uniform(-1, 1, (n, 3))
        if planar:
            X[:, 2] = 0.0
        Xc = X @ R.T + t
        if (Xc[:, 2] > 0.5).all():
            x = Xc @ K.T
            px = x[:, :2] / x[:, 2:]
            if ((px > 0) & (px < [640, 480])).all():
                return X, px + rng.normal(0, noise_px, px.shape), R, t


def rot_err_deg(Ra, Rb):
    """The angle of Ra^T Rb in degrees, from the chord (|Ra - Rb|_F = 2 sqrt 2 sin(angle / 2)),
    exact near zero where arccos((trace - 1) / 2) loses half the digits."""
    s = np.linalg.norm(np.asarray(Ra) - np.asarray(Rb)) / (2 * np.sqrt(2))
    return np.degrees(2 * np.arcsin(np.clip(s, 0, 1)))
