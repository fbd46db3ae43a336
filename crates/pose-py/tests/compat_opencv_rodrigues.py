"""OpenCV's Rodrigues accuracy test (CV_RodriguesTest in modules/calib3d/test/test_fundam.cpp),
ported to posekit.cv.Rodrigues: random rotation vectors (components uniform in [0, 2 pi), the
angle wrapped into (-pi, pi]), float32 or float64; the matrix, its Jacobian (3x9), the vector
back and its Jacobian (9x3) against OpenCV's, and J J1 = I. Upstream's error level is 1e-2
for all of them; against the live cv2 posekit is held far tighter, with the exceptions named."""

import cv2
import numpy as np
import pytest

from posekit import cv


def random_rvec(rng):
    r = rng.uniform(0, 2 * np.pi, 3)
    theta0 = np.linalg.norm(r)
    theta1 = np.fmod(theta0, 2 * np.pi)
    if theta1 > np.pi:
        theta1 = -(2 * np.pi - theta1)
    return r * (theta1 / (theta0 if theta0 else 1))


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_CV_RodriguesTest(dtype):
    rng = np.random.default_rng(5)
    worst = np.zeros(5)
    for _ in range(500):
        v = random_rvec(rng).astype(dtype)
        R, J = cv.Rodrigues(v)
        v2, J1 = cv.Rodrigues(R)
        R_cv, J_cv = cv2.Rodrigues(v)
        v2_cv, J1_cv = cv2.Rodrigues(R_cv)
        assert R.dtype == J.dtype == v2.dtype == dtype and J.shape == (3, 9) and J1.shape == (9, 3)
        err = [np.abs(R - R_cv).max(), np.abs(J - J_cv).max(), np.abs(v2 - v2_cv).max(), np.abs(J1 - J1_cv).max()]
        # The vector back is the input (the angle is already in (-pi, pi]).
        assert np.abs(v2.ravel() - v).max() <= (1e-12 if dtype == np.float64 else 1e-5)
        # J J1 = I (d R / d r composed with d r / d R), where J1 is not degenerate (upstream's
        # condition: FLT_EPSILON < |J1| < 1000).
        nrm = np.abs(J1).max()
        if np.finfo(np.float32).eps < nrm < 1000:
            err.append(np.abs(J.astype(float) @ J1.astype(float) - np.eye(3)).max())
        else:
            err.append(0.0)
        worst = np.maximum(worst, err)
        assert max(err) <= 1e-2  # upstream's level
    print(dtype.__name__, "worst |posekit - OpenCV|: R, J, v, J1; |J J1 - I|:", worst)
    tight = 1e-12 if dtype == np.float64 else 1e-5
    assert worst[0] <= tight and worst[2] <= tight * 10
    assert worst[1] <= tight * 100 and worst[4] <= (1e-9 if dtype == np.float64 else 1e-4)


def test_rodrigues_jacobians_match_opencv_away_from_the_formula_limits():
    # OpenCV evaluates both Jacobians by its own closed forms, which lose digits near 0 (its
    # 1/theta terms) and near pi (1/sin theta); posekit's exp Jacobian uses series below the
    # Taylor threshold. At ordinary angles they agree to rounding.
    rng = np.random.default_rng(6)
    for _ in range(300):
        r = rng.normal(size=3)
        r *= rng.uniform(0.05, 3.0) / np.linalg.norm(r)
        _, J = cv.Rodrigues(r)
        _, J_cv = cv2.Rodrigues(r)
        assert np.abs(J - J_cv).max() <= 1e-14
        R = cv2.Rodrigues(r)[0]
        assert np.abs(cv.Rodrigues(R)[1] - cv2.Rodrigues(R)[1]).max() <= 1e-9


def test_rodrigues_exp_jacobian_is_the_derivative():
    # Central differences of the matrix entries, at small, ordinary and large angles (where
    # OpenCV's own formula is 1e-9 off at 1e-7 rad).
    for r in ([1e-7, -2e-7, 5e-8], [0.3, -0.2, 0.5], [2.0, 1.0, -1.5]):
        r = np.array(r)
        _, J = cv.Rodrigues(r)
        h = 1e-6
        for k in range(3):
            e = np.zeros(3)
            e[k] = h
            d = (cv.Rodrigues(r + e)[0] - cv.Rodrigues(r - e)[0]) / (2 * h)
            assert np.abs(J[k] - d.ravel()).max() <= 1e-9
