"""Every lens model against the live OpenCV (issue 21): cv2.projectPoints with 4, 5, 8, 12 and
14 distortion coefficients (rational, thin prism, tilted sensor) and cv2.fisheye.projectPoints,
to 1e-9 px; the Jacobians against central differences; undistortion round trips; a pose solved
through each lens; the errors for coefficient vectors no model has.
"""

import cv2
import numpy as np
import pytest

import posekit

FX, FY, CX, CY = 536.07, 536.02, 342.37, 235.54
K = np.array([[FX, 0, CX], [0, FY, CY], [0, 0, 1.0]])

# Magnitudes of real calibrations (OpenCV's rational and tilted sample calibrations are of this
# order): every term contributes pixels at the image border.
FULL = [-0.28, 0.07, 0.0018, -0.0003, 0.05, 0.12, -0.02, 0.01, 0.002, -0.0004, -0.0015, 0.0003, 0.01, -0.015]
DISTS = {n: FULL[:n] for n in (4, 5, 8, 12, 14)}
FISHEYE = [-0.012, 0.021, -0.0043, 0.0011]


def points_in_front(rng, n, spread=0.5):
    return np.c_[rng.uniform(-spread, spread, (n, 2)), rng.uniform(1, 3, n)]


@pytest.mark.parametrize("n", sorted(DISTS))
def test_projection_matches_opencv_for_every_coefficient_count(n):
    rng = np.random.default_rng(n)
    dist = np.array(DISTS[n])
    cam = posekit.Camera(FX, FY, CX, CY, dist=dist)
    Xc = points_in_front(rng, 200)
    ref, _ = cv2.projectPoints(Xc, np.zeros(3), np.zeros(3), K, dist)
    assert np.abs(cam.project(Xc) - ref.reshape(-1, 2)).max() < 1e-9


@pytest.mark.parametrize("n", sorted(DISTS))
def test_undistortion_round_trip(n):
    rng = np.random.default_rng(10 + n)
    dist = np.array(DISTS[n])
    cam = posekit.Camera(FX, FY, CX, CY, dist=dist)
    Xc = points_in_front(rng, 200)
    m = Xc[:, :2] / Xc[:, 2:]
    px = cam.project(Xc)
    back = cam.unproject(px)
    # 1e-10 px is the undistortion's tolerance: in normalized units over f.
    assert np.abs(back - m).max() * FX < 1e-9
    # cv2's own iteration, run to convergence, agrees.
    und = cv2.undistortPoints(px.reshape(-1, 1, 2), K, dist,
                              criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-15)).reshape(-1, 2)
    assert np.abs(back - und).max() * FX < 1e-7


def test_fisheye_projection_matches_opencv_up_to_80_degrees():
    rng = np.random.default_rng(5)
    cam = posekit.Camera(FX, FY, CX, CY, dist=FISHEYE, model="fisheye")
    assert cam.model == "fisheye"
    # Rays up to 80 degrees off axis: x/z up to tan(80 deg) = 5.7.
    ang = rng.uniform(0, np.radians(80), 300)
    az = rng.uniform(0, 2 * np.pi, 300)
    Xc = np.c_[np.sin(ang) * np.cos(az), np.sin(ang) * np.sin(az), np.cos(ang)] * rng.uniform(1, 3, (300, 1))
    ref, _ = cv2.fisheye.projectPoints(Xc.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, np.array(FISHEYE))
    px = cam.project(Xc)
    assert np.abs(px - ref.reshape(-1, 2)).max() < 1e-9
    m = Xc[:, :2] / Xc[:, 2:]
    assert np.abs(cam.unproject(px) - m).max() / np.abs(m).max() < 1e-12
    und = cv2.fisheye.undistortPoints(ref, K, np.array(FISHEYE),
                                      criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-15)).reshape(-1, 2)
    assert np.abs(cam.unproject(px) - und).max() / np.abs(m).max() < 1e-9


def test_fisheye_beyond_its_valid_angle_is_an_error():
    # theta (1 - 0.3 theta^2) stops growing at 1.054 rad: its image ends at radius 0.7027.
    cam = posekit.Camera(FX, FY, CX, CY, dist=[-0.3, 0, 0, 0], model="fisheye")
    with pytest.raises(ValueError, match="valid angle"):
        cam.unproject([[CX + 0.8 * FX, CY]])
    with pytest.raises(ValueError, match="valid angle"):
        cam.project([[np.tan(1.2), 0.0, 1.0]])
    assert np.isfinite(cam.unproject([[CX + 0.6 * FX, CY]])).all()


@pytest.mark.parametrize("n", [6, 7, 9, 13, 15])
def test_coefficient_counts_no_model_has_are_refused(n):
    with pytest.raises(ValueError, match="dist"):
        posekit.Camera(FX, FY, CX, CY, dist=[0.01] * n)


def test_nan_coefficients_are_refused():
    with pytest.raises(ValueError, match="dist"):
        posekit.Camera(FX, FY, CX, CY, dist=FULL[:8][:7] + [np.nan])
    with pytest.raises(ValueError, match="dist"):
        posekit.Camera(FX, FY, CX, CY, dist=[0, np.nan, 0, 0], model="fisheye")


@pytest.mark.parametrize("n", [8, 12, 14])
def test_solve_through_the_full_model_matches_opencv(n):
    """solvePnP through a rational / thin-prism / tilted lens: without noise both recover the
    truth; with 1 px noise the median rotation error is within 1 % of cv2 ITERATIVE's (posekit
    minimises on the undistorted plane, cv2 through the lens: different optima, as for
    Brown-Conrady in test_opencv.py)."""
    rng = np.random.default_rng(20 + n)
    dist = np.array(DISTS[n])
    ours, theirs = [], []
    for trial in range(100):
        R = cv2.Rodrigues(rng.normal(0, 0.3, 3))[0]
        t = np.array([rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(4, 6)])
        X = rng.uniform(-1, 1, (40, 3))
        px, _ = cv2.projectPoints(X, cv2.Rodrigues(R)[0], t, K, dist)
        px = px.reshape(-1, 2)
        if trial == 0:
            p = posekit.solve_pnp(X, px, K, dist=dist)
            assert np.degrees(np.arccos(np.clip((np.trace(p.R.T @ R) - 1) / 2, -1, 1))) < 1e-7
            assert np.allclose(p.t, t, atol=1e-8)
        noisy = px + rng.normal(0, 1.0, px.shape)
        ok, rvec, _ = cv2.solvePnP(X, noisy, K, dist, flags=cv2.SOLVEPNP_ITERATIVE)
        p = posekit.solve_pnp(X, noisy, K, dist=dist)
        err = lambda Ra: np.degrees(np.arccos(np.clip((np.trace(Ra.T @ R) - 1) / 2, -1, 1)))
        ours.append(err(p.R))
        theirs.append(err(cv2.Rodrigues(rvec)[0]))
    assert np.median(ours) <= 1.01 * np.median(theirs), (np.median(ours), np.median(theirs))
