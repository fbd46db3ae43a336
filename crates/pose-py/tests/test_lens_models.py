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
            # The angle from the rotation vector: arccos of the trace cannot resolve below
            # sqrt(2 eps) = 1.2e-6 degrees.
            assert np.degrees(np.linalg.norm(cv2.Rodrigues(p.R.T @ R)[0])) < 1e-7
            assert np.allclose(p.t, t, atol=1e-8)
        noisy = px + rng.normal(0, 1.0, px.shape)
        ok, rvec, _ = cv2.solvePnP(X, noisy, K, dist, flags=cv2.SOLVEPNP_ITERATIVE)
        p = posekit.solve_pnp(X, noisy, K, dist=dist)
        err = lambda Ra: np.degrees(np.arccos(np.clip((np.trace(Ra.T @ R) - 1) / 2, -1, 1)))
        ours.append(err(p.R))
        theirs.append(err(cv2.Rodrigues(rvec)[0]))
    assert np.median(ours) <= 1.01 * np.median(theirs), (np.median(ours), np.median(theirs))


# posekit.cv's projection and undistortion calls against cv2's own, argument for argument.

from posekit import cv  # noqa: E402


def _scene(rng, n=50):
    rvec = rng.normal(0, 0.3, 3)
    tvec = np.array([0.1, -0.05, 3.0])
    return rng.uniform(-1, 1, (n, 3)), rvec, tvec


def _jacobian_tol(J):
    # Both are analytic in double; they differ by the rounding of sums of terms of size |J|.
    return 1e-9 * (1 + np.abs(J).max())


@pytest.mark.parametrize("n", [None, 4, 5, 8, 12, 14])
def test_cv_project_points_and_jacobian_match_opencv(n):
    rng = np.random.default_rng(40 + (n or 0))
    X, rvec, tvec = _scene(rng)
    dist = None if n is None else np.array(DISTS[n])
    ref, ref_j = cv2.projectPoints(X, rvec, tvec, K, dist)
    px, J = cv.projectPoints(X, rvec, tvec, K, dist)
    assert px.shape == ref.shape and J.shape == ref_j.shape
    assert np.abs(px - ref).max() < 1e-9
    assert np.abs(J - ref_j).max() < _jacobian_tol(ref_j)


@pytest.mark.parametrize("n", [5, 14])
def test_cv_project_points_jacobian_matches_central_differences(n):
    """Each of cv.projectPoints' Jacobian columns against central differences of its own
    pixels, perturbing rvec, tvec, K and distCoeffs in turn (h = 1e-6 relative: the error is
    the rounding of pixels of size 1e3 over h, ~1e-7 px per unit)."""
    rng = np.random.default_rng(60 + n)
    X, rvec, tvec = _scene(rng, 10)
    dist = np.array(DISTS[n])
    params = np.r_[rvec, tvec, FX, FY, CX, CY, dist]

    def project(p):
        k = np.array([[p[6], 0, p[8]], [0, p[7], p[9]], [0, 0, 1.0]])
        return cv.projectPoints(X, p[:3], p[3:6], k, p[10:])[0].ravel()

    _, J = cv.projectPoints(X, rvec, tvec, K, dist)
    for c in range(len(params)):
        h = 1e-6 * max(1.0, abs(params[c]))
        a, b = params.copy(), params.copy()
        a[c] += h
        b[c] -= h
        fd = (project(a) - project(b)) / (2 * h)
        assert np.abs(fd - J[:, c]).max() < 1e-4 * (1 + np.abs(J[:, c]).max()), c


def test_cv_project_points_aspect_ratio_matches_opencv():
    rng = np.random.default_rng(70)
    X, rvec, tvec = _scene(rng)
    dist = np.array(DISTS[8])
    ref, ref_j = cv2.projectPoints(X, rvec, tvec, K, dist, aspectRatio=1.02)
    px, J = cv.projectPoints(X, rvec, tvec, K, dist, aspectRatio=1.02)
    assert np.abs(px - ref).max() < 1e-9
    assert np.abs(J - ref_j).max() < _jacobian_tol(ref_j)


@pytest.mark.parametrize("alpha", [0.0, 0.003])
def test_cv_fisheye_project_points_and_jacobian_match_opencv(alpha):
    rng = np.random.default_rng(80)
    # Rays up to ~75 degrees off axis.
    X = np.c_[rng.uniform(-3, 3, (60, 2)), rng.uniform(0.8, 2, 60)]
    rvec, tvec = np.array([0.05, -0.1, 0.2]), np.array([0.02, 0.01, 0.0])
    D = np.array(FISHEYE)
    ref, ref_j = cv2.fisheye.projectPoints(X.reshape(-1, 1, 3), rvec, tvec, K, D, alpha=alpha)
    px, J = cv.fisheye.projectPoints(X, rvec, tvec, K, D, alpha=alpha)
    assert px.shape == ref.shape and J.shape == ref_j.shape == (120, 15)
    assert np.abs(px - ref).max() < 1e-9
    assert np.abs(J - ref_j).max() < _jacobian_tol(ref_j)
    back = cv.fisheye.distortPoints(cv.fisheye.undistortPoints(px, K, D), K, D)
    assert np.abs(back - px).max() < 1e-9


@pytest.mark.parametrize("n", [5, 8, 14])
def test_cv_undistort_points_matches_opencv_with_rectification(n):
    rng = np.random.default_rng(90 + n)
    dist = np.array(DISTS[n])
    Xc = points_in_front(rng, 100, spread=0.4)
    px = posekit.Camera(FX, FY, CX, CY, dist=dist).project(Xc)
    R = cv2.Rodrigues(np.array([0.01, -0.02, 0.005]))[0]
    P = np.array([[500.0, 0, 320, 0], [0, 500, 240, 0], [0, 0, 1, 0]])
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-15)
    for r, p in [(None, None), (R, None), (R, P), (None, P[:, :3])]:
        ref = cv2.undistortPoints(px.reshape(-1, 1, 2), K, dist, R=r, P=p, criteria=crit)
        ours = cv.undistortPoints(px, K, dist, R=r, P=p)
        scale = 1.0 if p is not None else FX  # compare in pixels
        assert ours.shape == ref.shape
        assert np.abs(ours - ref).max() * scale < 1e-7
    m = cv.undistortPoints(px, K, dist).reshape(-1, 2)
    assert np.abs(m - Xc[:, :2] / Xc[:, 2:]).max() * FX < 1e-9


def test_cv_undistort_points_converges_where_opencv_does_not():
    """A strong rational lens near the image border: cv2.undistortPoints' default (a fixed
    number of fixed-point iterations) stops short by most of a pixel; posekit's Newton reaches
    1e-9 px."""
    dist = np.array([-0.45, 0.25, 0.0, 0.0, -0.08, 0.0, 0.0, 0.0])
    cam = posekit.Camera(FX, FY, CX, CY, dist=dist)
    m = np.c_[np.linspace(-0.7, 0.7, 15), np.linspace(0.5, -0.5, 15)]
    px = cam.project(np.c_[m, np.ones(len(m))])
    theirs = cv2.undistortPoints(px.reshape(-1, 1, 2), K, dist).reshape(-1, 2)
    ours = cv.undistortPoints(px, K, dist).reshape(-1, 2)
    assert np.abs(ours - m).max() * FX < 1e-9
    assert np.abs(theirs - m).max() * FX > 0.5


def test_cv_fisheye_undistort_points_matches_opencv():
    rng = np.random.default_rng(100)
    D = np.array(FISHEYE)
    Xc = np.c_[rng.uniform(-2, 2, (80, 2)), np.ones(80)]
    ref_px, _ = cv2.fisheye.projectPoints(Xc.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, D)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 100, 1e-15)
    P = np.array([[300.0, 0, 320], [0, 300, 240], [0, 0, 1]])
    for p in (None, P):
        ref = cv2.fisheye.undistortPoints(ref_px, K, D, P=p, criteria=crit)
        ours = cv.fisheye.undistortPoints(ref_px, K, D, P=p)
        assert ours.shape == ref.shape and ours.dtype == ref.dtype
        assert np.abs(ours - ref).max() < 1e-7
    with pytest.raises(ValueError, match="valid angle"):
        cv.fisheye.undistortPoints(np.array([[CX + 0.8 * FX, CY]]), K, np.array([-0.3, 0, 0, 0]))


def test_cv_fisheye_solve_pnp_matches_opencv():
    """cv.fisheye.solvePnP against cv2.fisheye.solvePnP on seeded scenes through a wide
    fisheye (rays to ~75 degrees; beyond 90 a point is behind the normalized plane, which
    posekit refuses and cv2 gets wrong), 1 px noise: the median rotation error within 1 % of cv2's;
    RANSAC with 25 % outliers finds every inlier."""
    rng = np.random.default_rng(110)
    D = np.array(FISHEYE)
    Kf = np.array([[300.0, 0, 640], [0, 300, 400], [0, 0, 1]])
    ours, theirs = [], []
    err = lambda Ra, R: np.degrees(np.arccos(np.clip((np.trace(Ra.T @ R) - 1) / 2, -1, 1)))
    for trial in range(60):
        rvec = rng.normal(0, 0.3, 3)
        tvec = np.array([rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(1.5, 2.5)])
        X = rng.uniform(-1.2, 1.2, (40, 3))
        px, _ = cv2.fisheye.projectPoints(X.reshape(-1, 1, 3), rvec, tvec, Kf, D)
        px = px.reshape(-1, 2)
        R = cv2.Rodrigues(rvec)[0]
        if trial == 0:
            ok, r0, t0 = cv.fisheye.solvePnP(X, px, Kf, D)
            assert ok and err(cv2.Rodrigues(r0)[0], R) < 1e-7 and np.allclose(t0.ravel(), tvec, atol=1e-8)
            bad = px.copy()
            bad[:10] += rng.uniform(30, 60, (10, 2))
            ok, r0, t0, inl = cv.fisheye.solvePnPRansac(X, bad, Kf, D, reprojectionError=2.0)
            assert ok and set(inl.ravel()) == set(range(10, 40)) and err(cv2.Rodrigues(r0)[0], R) < 1e-6
        noisy = px + rng.normal(0, 1.0, px.shape)
        ok, r1, _ = cv2.fisheye.solvePnP(X.reshape(-1, 1, 3), noisy.reshape(-1, 1, 2), Kf, D)
        ok2, r2, _ = cv.fisheye.solvePnP(X, noisy, Kf, D)
        assert ok and ok2
        theirs.append(err(cv2.Rodrigues(r1)[0], R))
        ours.append(err(cv2.Rodrigues(r2)[0], R))
    assert np.median(ours) <= 1.01 * np.median(theirs), (np.median(ours), np.median(theirs))


def test_cv_calls_name_bad_coefficient_vectors():
    X = np.array([[0.0, 0, 1]])
    with pytest.raises(ValueError, match="distCoeffs"):
        cv.projectPoints(X, np.zeros(3), np.zeros(3), K, [0.1] * 6)
    with pytest.raises(ValueError, match="distCoeffs"):
        cv.undistortPoints(np.array([[1.0, 2.0]]), K, [0.1, np.nan, 0, 0])
    with pytest.raises(ValueError, match="distCoeffs"):
        cv.fisheye.projectPoints(X, np.zeros(3), np.zeros(3), K, [0.1] * 5)
    with pytest.raises(ValueError, match="objectPoints"):
        cv.projectPoints(np.array([[0.0, 0, -1]]), np.zeros(3), np.zeros(3), K, None)


def test_camera_from_colmap():
    """COLMAP's models through Camera.from_colmap: the same pixels as the OpenCV camera they
    name (COLMAP's pixel centres are half a pixel off OpenCV's)."""
    X = points_in_front(np.random.default_rng(120), 50)
    cases = [
        ("OPENCV", [FX, FY, CX + 0.5, CY + 0.5] + FULL[:4], K, np.array(FULL[:4]), cv2.projectPoints),
        ("FULL_OPENCV", [FX, FY, CX + 0.5, CY + 0.5] + FULL[:8], K, np.array(FULL[:8]), cv2.projectPoints),
        ("OPENCV_FISHEYE", [FX, FY, CX + 0.5, CY + 0.5] + FISHEYE, K, np.array(FISHEYE), cv2.fisheye.projectPoints),
    ]
    for model, params, k, d, project in cases:
        cam = posekit.Camera.from_colmap(model, 640, 480, params)
        ref, _ = project(X.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), k, d)
        assert np.abs(cam.project(X) - ref.reshape(-1, 2)).max() < 1e-9, model
        assert (cam.width, cam.height) == (640, 480)
    with pytest.raises(ValueError, match="COLMAP"):
        posekit.Camera.from_colmap("FOV", 640, 480, [500, 500, 320, 240, 0.9])
    with pytest.raises(ValueError, match="COLMAP"):
        posekit.Camera.from_colmap("OPENCV", 640, 480, [500, 500, 320, 240])
