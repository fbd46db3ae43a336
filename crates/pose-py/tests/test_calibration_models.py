"""Calibration with OpenCV's full and fisheye models and its flags (issue 21), against the live
cv2.calibrateCamera / cv2.fisheye.calibrate on the same noisy synthetic corners: the same
minimum (RMS within 1e-4 px) and parameters within cv2's reported standard deviations.

OpenCV's own fisheye test data (opencv_extra's calib-3_stereo_from_JY corners) is not
available from a package here, so the fisheye set is synthesised to match it: 34 views of an
8 x 6 board seen by a 1280 x 800 fisheye camera, 0.3 px noise.
"""

import zlib

import cv2
import numpy as np
import pytest

from posekit import _posekit, cv


def boards(rng, K, dist, size, views, board=(10, 7), square=0.025, noise=0.2, fisheye=False, depth=(0.25, 0.45)):
    w, h = size
    g = np.mgrid[0:board[0], 0:board[1]].T.reshape(-1, 2) * square
    obj = np.c_[g, np.zeros(len(g))]
    centre = obj.mean(axis=0)
    objs, imgs = [], []
    while len(objs) < views:
        rvec = rng.normal(0, 0.35, 3)
        R = cv2.Rodrigues(rvec)[0]
        c = np.array([rng.uniform(-0.12, 0.12), rng.uniform(-0.08, 0.08), rng.uniform(*depth)])
        tvec = c - R @ centre
        if fisheye:
            px, _ = cv2.fisheye.projectPoints(obj.reshape(-1, 1, 3), rvec, tvec, K, dist)
        else:
            px, _ = cv2.projectPoints(obj, rvec, tvec, K, dist)
        px = px.reshape(-1, 2)
        if ((obj @ R.T + tvec)[:, 2] > 0).all() and (px > 0).all() and (px[:, 0] < w).all() and (px[:, 1] < h).all():
            objs.append(obj.astype(np.float32))
            imgs.append((px + rng.normal(0, noise, px.shape)).astype(np.float32))
    return objs, imgs


K0 = np.array([[520.0, 0, 322], [0, 515, 236], [0, 0, 1]])


@pytest.mark.parametrize("name, flags, dist", [
    ("default", 0, [-0.25, 0.08, 0.001, -0.0008, -0.01]),
    ("Zhang's k1 k2", cv2.CALIB_FIX_K3 | cv2.CALIB_ZERO_TANGENT_DIST, [-0.25, 0.08, 0, 0, 0]),
    ("rational", cv2.CALIB_RATIONAL_MODEL, [0.12, -0.05, 0.001, -0.0008, 0.01, 0.35, -0.06, 0.02]),
    ("thin prism", cv2.CALIB_RATIONAL_MODEL | cv2.CALIB_THIN_PRISM_MODEL,
     [0.12, -0.05, 0.001, -0.0008, 0.01, 0.35, -0.06, 0.02, 0.002, -0.0005, -0.0015, 0.0004]),
    ("tilted", cv2.CALIB_TILTED_MODEL, [-0.25, 0.08, 0.001, -0.0008, -0.01, 0, 0, 0, 0, 0, 0, 0, 0.008, -0.006]),
    ("fixed principal point and aspect", cv2.CALIB_FIX_PRINCIPAL_POINT | cv2.CALIB_FIX_ASPECT_RATIO,
     [-0.25, 0.08, 0.001, -0.0008, -0.01]),
])
def test_calibrate_camera_reaches_opencvs_minimum(name, flags, dist):
    rng = np.random.default_rng(zlib.crc32(name.encode()))  # str hash is salted per process
    dist = np.array(dist)
    objs, imgs = boards(rng, K0, dist, (640, 480), 15)
    guess = np.array([[500.0, 0, 319.5], [0, 500, 239.5], [0, 0, 1]])
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-15)
    rms_cv, K_cv, d_cv, rv_cv, tv_cv, std_cv, _, _ = cv2.calibrateCameraExtended(
        objs, imgs, (640, 480), guess.copy(), None, flags=flags, criteria=crit)
    rms, K, d, rvecs, tvecs = cv.calibrateCamera(objs, imgs, (640, 480), guess.copy(), None, flags=flags)
    assert len(rvecs) == len(objs) and rvecs[0].shape == (3, 1)
    assert rms <= rms_cv + 1e-4, (name, rms, rms_cv)
    assert abs(rms - rms_cv) < 1e-4, (name, rms, rms_cv)
    if flags & (cv2.CALIB_RATIONAL_MODEL | cv2.CALIB_THIN_PRISM_MODEL | cv2.CALIB_TILTED_MODEL):
        # These models are nearly degenerate on a board's views (the rational ratio can trade
        # fx against k1 / k4; a tilt against the principal point): cv2 and posekit reach the
        # same RMS at parameters that differ by more than cv2's sigmas, and the same lens. So
        # the comparison is of the images: every corner reprojected by both calibrations.
        diff = [cv.projectPoints(o, r, t, K, d)[0] - cv2.projectPoints(o, rc, tc, K_cv, d_cv)[0]
                for o, r, t, rc, tc in zip(objs, rvecs, tvecs, rv_cv, tv_cv)]
        assert np.sqrt(np.mean(np.concatenate(diff) ** 2)) < 0.02, name
        return
    std = std_cv.ravel()
    close = lambda a, b, s: abs(a - b) <= max(s, 1e-6 * abs(b) + 1e-9)
    for i, (a, b) in enumerate([(K[0, 0], K_cv[0, 0]), (K[1, 1], K_cv[1, 1]), (K[0, 2], K_cv[0, 2]), (K[1, 2], K_cv[1, 2])]):
        assert close(a, b, std[i]), (name, i, a, b, std[i])
    for i in range(min(d.size, d_cv.size)):
        assert close(d[0, i], d_cv.ravel()[i], std[4 + i]), (name, i, d[0, i], d_cv.ravel()[i], std[4 + i])
    if flags & cv2.CALIB_FIX_PRINCIPAL_POINT:
        assert (K[0, 2], K[1, 2]) == (319.5, 239.5)
    if flags & cv2.CALIB_FIX_ASPECT_RATIO:
        assert K[0, 0] == K[1, 1]


def test_calibrate_camera_with_an_intrinsic_guess_and_held_coefficients():
    rng = np.random.default_rng(3)
    dist = np.array([-0.25, 0.08, 0.001, -0.0008, -0.01])
    objs, imgs = boards(rng, K0, dist, (640, 480), 12)
    guess_d = np.array([-0.2, 0.05, 0, 0, 0.0])
    flags = cv2.CALIB_USE_INTRINSIC_GUESS | cv2.CALIB_FIX_K3 | cv2.CALIB_FIX_FOCAL_LENGTH
    guess = np.array([[521.0, 0, 321], [0, 516, 237], [0, 0, 1]])
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-15)
    rms_cv, K_cv, d_cv, _, _ = cv2.calibrateCamera(objs, imgs, (640, 480), guess.copy(), guess_d.copy(), flags=flags,
                                                   criteria=crit)
    rms, K, d, _, _ = cv.calibrateCamera(objs, imgs, (640, 480), guess, guess_d, flags=flags)
    assert (K[0, 0], K[1, 1]) == (521.0, 516.0) and d[0, 4] == 0.0
    assert abs(rms - rms_cv) < 1e-4
    assert np.abs(K - K_cv).max() < 1e-3 and np.abs(d - d_cv).max() < 1e-5


def test_fisheye_calibrate_reaches_opencvs_minimum():
    """An equivalent of OpenCV's fisheye test set (34 views, 8 x 6 board, 1280 x 800)."""
    rng = np.random.default_rng(11)
    K = np.array([[558.5, 0, 620.5], [0, 560.5, 381.9], [0, 0, 1]])
    D = np.array([-0.0015, -0.0033, 0.0061, -0.0037])
    objs, imgs = boards(rng, K, D, (1280, 800), 34, board=(8, 6), square=0.04, noise=0.3, fisheye=True,
                        depth=(0.2, 0.5))
    objs64 = [o.reshape(-1, 1, 3).astype(np.float64) for o in objs]
    imgs64 = [i.reshape(-1, 1, 2).astype(np.float64) for i in imgs]
    # cv2's fisheye LM converges here in 30 iterations (its minimum to 1e-15 px RMS at 30, 60
    # and 100) and takes 18 ms each (posekit's whole calibration: 3.4 ms).
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 1e-15)
    flags = cv2.fisheye.CALIB_FIX_SKEW | cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC
    rms_cv, K_cv, D_cv, _, _ = cv2.fisheye.calibrate(objs64, imgs64, (1280, 800), None, None, flags=flags,
                                                     criteria=crit)
    rms, K2, D2, rvecs, tvecs = cv.fisheye.calibrate(objs, imgs, (1280, 800), None, None, flags=flags)
    assert D2.shape == (4, 1) and len(rvecs) == 34
    # The same minimum: 0.3 px noise in each coordinate is an RMS of 0.42 px.
    assert abs(rms - rms_cv) < 1e-4 and 0.38 < rms < 0.46, (rms, rms_cv)
    assert np.abs(K2 - K_cv).max() < 1e-4 and np.abs(D2 - D_cv).max() < 1e-6, (K2, K_cv, D2.ravel(), D_cv.ravel())
    # Against the truth: within three of posekit's own standard deviations.
    c = _posekit._calibrate_opencv(objs, imgs, (1280, 800), None, None, ["CALIB_FIX_SKEW"], True)[0]
    truth = dict(fx=K[0, 0], fy=K[1, 1], cx=K[0, 2], cy=K[1, 2], k1=D[0], k2=D[1], k3=D[2], k4=D[3])
    got = dict(fx=K2[0, 0], fy=K2[1, 1], cx=K2[0, 2], cy=K2[1, 2], **{f"k{i + 1}": D2[i, 0] for i in range(4)})
    for n, s in zip(c.parameter_names, c.std):
        assert abs(got[n] - truth[n]) < 3 * s, (n, got[n], truth[n], s)
    # Without CALIB_RECOMPUTE_EXTRINSIC cv2 keeps the extrinsics of its start and stalls far
    # from the minimum; posekit always refines them (the flag changes nothing).
    rms_stuck = cv2.fisheye.calibrate(objs64, imgs64, (1280, 800), None, None, flags=cv2.fisheye.CALIB_FIX_SKEW,
                                      criteria=crit)[0]
    assert rms_stuck > 10 * rms
    assert cv.fisheye.calibrate(objs, imgs, (1280, 800), None, None, flags=cv2.fisheye.CALIB_FIX_SKEW)[0] == rms
    # The skew estimated (cv2.fisheye's default) and an intrinsic guess.
    rms_s, K_s, _, _, _ = cv.fisheye.calibrate(objs, imgs, (1280, 800), None, None)
    assert rms_s <= rms + 1e-9 and abs(K_s[0, 1]) < 1.0
    rms_g, K_g, _, _, _ = cv.fisheye.calibrate(objs, imgs, (1280, 800), K + [[5, 0, 3], [0, 5, -2], [0, 0, 0]], D * 0,
                                               flags=cv.fisheye.CALIB_USE_INTRINSIC_GUESS | cv.fisheye.CALIB_FIX_SKEW)
    assert abs(rms_g - rms) < 1e-6 and np.abs(K_g - K2).max() < 1e-3


def test_calibration_flags_posekit_does_not_implement_are_refused():
    rng = np.random.default_rng(5)
    objs, imgs = boards(rng, K0, None, (640, 480), 4)
    with pytest.raises(ValueError, match="CALIB_USE_EXTRINSIC_GUESS"):
        cv.calibrateCamera(objs, imgs, (640, 480), None, None, flags=cv2.CALIB_USE_EXTRINSIC_GUESS)
    with pytest.raises(ValueError, match="cameraMatrix"):
        cv.calibrateCamera(objs, imgs, (640, 480), None, None, flags=cv2.CALIB_USE_INTRINSIC_GUESS)
    with pytest.raises(ValueError, match="flags"):
        cv.fisheye.calibrate(objs, imgs, (640, 480), None, None, flags=cv2.CALIB_RATIONAL_MODEL)
    with pytest.raises(ValueError, match="imageSize"):
        cv.calibrateCamera(objs, imgs, None, None, None)


def test_fisheye_start_with_image_corners_beyond_90_degrees():
    """Regression (found by compare.py's calibration row): OpenCV's fisheye start, f = max(w, h)
    / pi at the image centre, puts a 1280 x 800 image's corners beyond 90 degrees; a view with a
    corner there failed ("a point the initial camera cannot undistort"), and with the outer
    points in its homography the start put target points behind the camera. The start now uses
    each view's points within 60 degrees."""
    rng = np.random.default_rng(7)
    boards(rng, K0, np.array([0.12, -0.05, 0.001, -0.0008, 0.01, 0.35, -0.06, 0.02]), (640, 480), 15)
    K = np.array([[558.5, 0, 620.5], [0, 560.5, 381.9], [0, 0, 1]])
    D = np.array([-0.0015, -0.0033, 0.0061, -0.0037])
    objs, imgs = boards(rng, K, D, (1280, 800), 34, board=(8, 6), square=0.04, noise=0.3, fisheye=True,
                        depth=(0.2, 0.5))
    start_f = 1280 / np.pi
    far = max(np.hypot(*(i - [639.5, 399.5]).T).max() for i in imgs)
    assert far > start_f * np.pi / 2  # a corner beyond the start's 90 degrees
    flags = cv2.fisheye.CALIB_FIX_SKEW | cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC
    rms, K2, D2, _, _ = cv.fisheye.calibrate(objs, imgs, (1280, 800), None, None, flags=flags)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 1e-15)
    rms_cv = cv2.fisheye.calibrate([o.reshape(-1, 1, 3).astype(float) for o in objs],
                                   [i.reshape(-1, 1, 2).astype(float) for i in imgs], (1280, 800), None, None,
                                   flags=flags, criteria=crit)[0]
    assert abs(rms - rms_cv) < 1e-4 and rms < 0.46


def test_calibrate_zhang_takes_the_fisheye_model_with_the_image_size():
    import posekit
    rng = np.random.default_rng(12)
    K = np.array([[420.0, 0, 640], [0, 419, 399], [0, 0, 1]])
    D = np.array([-0.012, 0.021, -0.0043, 0.0011])
    objs, imgs = boards(rng, K, D, (1280, 800), 12, noise=0.0, fisheye=True)
    with pytest.raises(ValueError, match="image size"):
        posekit.calibrate_zhang([o[:, :2] for o in objs], imgs, model="fisheye")
    c = posekit.calibrate_zhang([o[:, :2] for o in objs], imgs, model="fisheye", image_size=(1280, 800))
    assert c.camera.model == "fisheye" and c.rms_px < 1e-4
    # The corners are float32 (boards' dtype, as cv2 takes them): 6e-5 px of rounding at 1000 px.
    assert np.abs(c.K - K).max() < 1e-3 and np.abs(c.dist - D).max() < 1e-4
    assert c.parameter_names == ["fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"]
