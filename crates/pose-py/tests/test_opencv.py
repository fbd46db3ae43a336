"""posekit against OpenCV on the same seeded scenes (1 px noise): per method, the median rotation
error is no worse than OpenCV's counterpart by more than 1 %.

The scenes are seeded and both libraries are deterministic, so these medians are fixed numbers,
not samples that could flake. The counterparts: every iterative method (and "auto") against
SOLVEPNP_ITERATIVE, which converges to the same maximum-likelihood minimum; "epnp" against
SOLVEPNP_EPNP; "p3p" against SOLVEPNP_P3P on four points (OpenCV's P3P takes exactly four);
the planar solver against SOLVEPNP_IPPE. OpenCV has no DLT or POSIT to compare with; those are
held to ground truth in test_methods.py.
"""

import cv2
import numpy as np
import pytest

import posekit
from conftest import K, rot_err_deg, scene

ITERATIVE = ["gn", "lm", "gn-fixed", "gn-fixed-pinv", "lm-fixed", "lm-fixed-eigen", "auto"]


def medians(n, posekit_call, cv_flag, trials, planar=False, seed=7):
    rng = np.random.default_rng(seed)
    ours, theirs = [], []
    for _ in range(trials):
        X, px, R, _ = scene(rng, n, planar=planar)
        ok, rvec, _ = cv2.solvePnP(X, px, K, None, flags=cv_flag)
        theirs.append(rot_err_deg(cv2.Rodrigues(rvec)[0], R) if ok else np.inf)
        ours.append(rot_err_deg(posekit_call(X, px).R, R))
    return float(np.median(ours)), float(np.median(theirs))


@pytest.mark.parametrize("n", [10, 20, 100])
@pytest.mark.parametrize("method", ITERATIVE)
def test_iterative_methods_match_opencv_iterative(method, n):
    ours, theirs = medians(n, lambda X, x: posekit.solve_pnp(X, x, K, method=method), cv2.SOLVEPNP_ITERATIVE, 200)
    assert ours <= 1.01 * theirs, (ours, theirs)


@pytest.mark.parametrize("method", ["auto", "gn", "lm"])
def test_six_points(method):
    # The patent's fixed-Jacobian variants start from the linear T1, which is poor at N = 6
    # (BENCHMARKS.md, solver study); "auto" polishes there, and gn/lm update the Jacobian.
    ours, theirs = medians(6, lambda X, x: posekit.solve_pnp(X, x, K, method=method), cv2.SOLVEPNP_ITERATIVE, 200)
    assert ours <= 1.01 * theirs, (ours, theirs)


@pytest.mark.parametrize("n", [6, 10, 20, 100])
def test_epnp_matches_opencv_epnp(n):
    ours, theirs = medians(n, lambda X, x: posekit.solve_pnp(X, x, K, method="epnp"), cv2.SOLVEPNP_EPNP, 600)
    assert ours <= 1.01 * theirs, (ours, theirs)


def test_p3p_matches_opencv_p3p_on_four_points():
    ours, theirs = medians(4, lambda X, x: posekit.solve_pnp(X, x, K, method="p3p"), cv2.SOLVEPNP_P3P, 300)
    assert ours <= 1.01 * theirs, (ours, theirs)


@pytest.mark.parametrize("n", [6, 20, 100])
def test_planar_matches_opencv_ippe(n):
    ours, theirs = medians(n, lambda X, x: posekit.solve_pnp_planar(X, x, K)[0], cv2.SOLVEPNP_IPPE, 200, planar=True)
    assert ours <= 1.01 * theirs, (ours, theirs)
    # and "auto" on the same planar scenes
    ours, _ = medians(n, lambda X, x: posekit.solve_pnp(X, x, K), cv2.SOLVEPNP_IPPE, 200, planar=True)
    assert ours <= 1.01 * theirs, (ours, theirs)


def test_distortion_matches_opencv():
    # OpenCV minimises the pixel error through the distortion, posekit (the patent) the error
    # of the undistorted normalized points: different optima, equally accurate. Measured:
    # medians 0.2051 vs 0.2052 degrees over 400 scenes; the poses agree to about 0.01 degree.
    rng = np.random.default_rng(3)
    dist = np.array([-0.25, 0.08, 0.001, -0.0005, 0.01])
    ours, theirs = [], []
    for _ in range(200):
        X, _, R, t = scene(rng, 30, noise_px=0.0)
        px, _ = cv2.projectPoints(X, cv2.Rodrigues(R)[0], t, K, dist)
        px = px.reshape(-1, 2) + rng.normal(0, 1.0, (30, 2))
        ok, rvec, tvec = cv2.solvePnP(X, px, K, dist, flags=cv2.SOLVEPNP_ITERATIVE)
        p = posekit.solve_pnp(X, px, K, dist=dist)
        assert rot_err_deg(p.R, cv2.Rodrigues(rvec)[0]) < 0.03  # a tenth of the noise-induced error
        ours.append(rot_err_deg(p.R, R))
        theirs.append(rot_err_deg(cv2.Rodrigues(rvec)[0], R))
    assert np.median(ours) <= 1.01 * np.median(theirs), (np.median(ours), np.median(theirs))
    # Without noise both recover the truth.
    X, _, R, t = scene(rng, 30, noise_px=0.0)
    px, _ = cv2.projectPoints(X, cv2.Rodrigues(R)[0], t, K, dist)
    p = posekit.solve_pnp(X, px.reshape(-1, 2), K, dist=dist)
    assert rot_err_deg(p.R, R) < 1e-8 and np.allclose(p.t, t, atol=1e-9)


def test_camera_projection_matches_opencv():
    rng = np.random.default_rng(4)
    dist = [-0.28, 0.07, 0.0018, -0.0003, 0.1]
    cam = posekit.Camera(536.07, 536.02, 342.37, 235.54, dist=dist)
    Xc = np.c_[rng.uniform(-0.5, 0.5, (100, 2)), rng.uniform(1, 3, 100)]
    ref, _ = cv2.projectPoints(Xc, np.zeros(3), np.zeros(3), cam.K, np.array(dist))
    assert np.abs(cam.project(Xc) - ref.reshape(-1, 2)).max() < 1e-9
    # unproject inverts it, as cv2.undistortPoints does
    und = cv2.undistortPoints(ref, cam.K, np.array(dist), criteria=(cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-14)).reshape(-1, 2)
    assert np.abs(cam.unproject(ref.reshape(-1, 2)) - Xc[:, :2] / Xc[:, 2:]).max() < 1e-10
    assert np.abs(cam.unproject(ref.reshape(-1, 2)) - und).max() < 1e-9


def test_ransac_against_opencv():
    rng = np.random.default_rng(5)
    ours, theirs = [], []
    for _ in range(40):
        X, px, R, _ = scene(rng, 200)
        bad = rng.choice(200, 60, replace=False)
        px[bad] = rng.uniform([0, 0], [640, 480], (60, 2))
        ok, rvec, _, _ = cv2.solvePnPRansac(X, px, K, None, reprojectionError=4.0, iterationsCount=1000, confidence=0.999)
        theirs.append(rot_err_deg(cv2.Rodrigues(rvec)[0], R))
        pose, mask = posekit.solve_pnp_ransac(X, px, K, threshold_px=4.0)
        ours.append(rot_err_deg(pose.R, R))
        assert not mask[bad].any() or mask[bad].sum() <= 3  # an outlier may land within 4 px
    assert np.median(ours) <= 1.01 * np.median(theirs), (np.median(ours), np.median(theirs))


def test_cv_module_is_a_drop_in():
    rng = np.random.default_rng(6)
    from posekit import cv
    for flag in [cv.SOLVEPNP_ITERATIVE, cv.SOLVEPNP_EPNP, cv.SOLVEPNP_SQPNP]:
        X, px, R, t = scene(rng, 20)
        # OpenCV's shapes: (N, 1, 3) and (N, 1, 2), float32
        ok, rvec, tvec = cv.solvePnP(X.reshape(-1, 1, 3).astype(np.float32), px.reshape(-1, 1, 2).astype(np.float32), K, None, flags=flag)
        ok2, rvec2, tvec2 = cv2.solvePnP(X, px, K, None, flags=flag)
        assert ok and rvec.shape == (3, 1) and tvec.shape == (3, 1)
        assert rot_err_deg(cv2.Rodrigues(rvec)[0], cv2.Rodrigues(rvec2)[0]) < 0.5
    X, px, R, t = scene(rng, 4)
    ok, rvec, tvec = cv.solvePnP(X, px, K, None, flags=cv.SOLVEPNP_P3P)
    assert ok and rot_err_deg(cv2.Rodrigues(rvec)[0], R) < 5
    Xp, pxp, R, t = scene(rng, 20, planar=True)
    ok, rvec, tvec = cv.solvePnP(Xp, pxp, K, np.zeros(5), flags=cv.SOLVEPNP_IPPE)
    ok2, rvec2, _ = cv2.solvePnP(Xp, pxp, K, np.zeros(5), flags=cv2.SOLVEPNP_IPPE)
    assert ok and rot_err_deg(cv2.Rodrigues(rvec)[0], cv2.Rodrigues(rvec2)[0]) < 0.5
    # useExtrinsicGuess refines from the given pose
    ok, rvec3, tvec3 = cv.solvePnP(Xp, pxp, K, None, rvec=rvec, tvec=tvec, useExtrinsicGuess=True)
    assert ok and rot_err_deg(cv2.Rodrigues(rvec3)[0], cv2.Rodrigues(rvec)[0]) < 0.5
    # a degenerate scene is ok=False, not a pose marked good
    ok, rvec, tvec = cv.solvePnP(np.zeros((6, 3)), np.tile(px[:1], (6, 1)), K, None)
    assert not ok and not rvec.any()
    R2, _ = cv.Rodrigues(np.array([0.1, 0.2, 0.3]))
    assert np.allclose(R2, cv2.Rodrigues(np.array([0.1, 0.2, 0.3]))[0], atol=1e-14)
    ok, rvec, tvec, inl = cv.solvePnPRansac(X.repeat(5, 0) + rng.normal(0, 1e-3, (20, 3)), px.repeat(5, 0), K, None)
    assert ok and inl.shape[1] == 1 and inl.dtype == np.int32
