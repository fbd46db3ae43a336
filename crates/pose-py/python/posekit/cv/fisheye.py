"""``cv2.fisheye``'s calls over posekit's fisheye model (Kannala-Brandt, ``D = (k1, k2, k3, k4)``
of ``theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)``).

>>> import numpy as np
>>> from posekit import cv
>>> K = np.array([[300.0, 0, 640], [0, 300, 400], [0, 0, 1]])
>>> D = np.array([-0.012, 0.021, -0.0043, 0.0011])
>>> X = np.random.default_rng(0).uniform(-1, 1, (20, 3)) + [0, 0, 1.5]
>>> px, _ = cv.fisheye.projectPoints(X, np.zeros(3), np.zeros(3), K, D)
>>> ok, rvec, tvec = cv.fisheye.solvePnP(X, px, K, D)
>>> ok, bool(np.allclose(tvec.ravel(), 0, atol=1e-9))
(True, True)

As OpenCV's fisheye calls, these take the skew as ``alpha`` (``projectPoints``' argument) and
ignore ``K[0, 1]``. A ray beyond the model's valid angle (where ``theta_d`` stops growing) is
an error, not a wrong ray.
"""

import numpy as np

from .. import _posekit
from . import _calib_table, _calibrate, _dist, _like, _points, _project, _rectify, _ransac, _solve, SOLVEPNP_ITERATIVE

try:
    import cv2 as _cv2

    _CALIB = _calib_table(_cv2.fisheye)
except ImportError:
    # OpenCV 5's numbers (its fisheye flags are the general ones).
    _CALIB = {n: v for n, v in _calib_table(None).items()
              if n in ("CALIB_USE_INTRINSIC_GUESS", "CALIB_RECOMPUTE_EXTRINSIC", "CALIB_CHECK_COND", "CALIB_FIX_SKEW",
                       "CALIB_FIX_K1", "CALIB_FIX_K2", "CALIB_FIX_K3", "CALIB_FIX_K4", "CALIB_FIX_INTRINSIC",
                       "CALIB_FIX_PRINCIPAL_POINT", "CALIB_ZERO_DISPARITY", "CALIB_FIX_FOCAL_LENGTH")}
globals().update(_CALIB)


def _camera(K, D, alpha=0.0):
    K = np.array(K, dtype=float)
    if K.shape != (3, 3):
        raise ValueError(f"K: expected a 3x3 matrix, got shape {K.shape}")
    K[0, 1] = float(alpha) * K[0, 0]
    return _posekit._camera(K, _dist(D), "fisheye")


def projectPoints(objectPoints, rvec, tvec, K, D, imagePoints=None, alpha=0.0, jacobian=None):
    """``cv2.fisheye.projectPoints``: ``(imagePoints (N, 1, 2), jacobian (2N, 15))``, the
    Jacobian's columns OpenCV's: ``fx, fy, cx, cy, k1..k4, rvec (3), tvec (3), alpha``.

    >>> import numpy as np
    >>> from posekit import cv
    >>> K = np.array([[300.0, 0, 640], [0, 300, 400], [0, 0, 1]])
    >>> px, J = cv.fisheye.projectPoints(np.array([[1.0, 0, 1]]), np.zeros(3), np.zeros(3), K, np.zeros(4))
    >>> round(float(px[0, 0, 0] - 640), 6), J.shape  # 45 degrees: r_d = pi / 4
    (235.619449, (2, 15))
    """
    return _project(objectPoints, rvec, tvec, _camera(K, D, alpha), 4)


def distortPoints(undistorted, K, D, distorted=None, alpha=0.0):
    """``cv2.fisheye.distortPoints``: pixels ``(N, 1, 2)`` of normalized points ``(x, y)``.

    >>> import numpy as np
    >>> from posekit import cv
    >>> K = np.array([[300.0, 0, 640], [0, 300, 400], [0, 0, 1]])
    >>> round(float(cv.fisheye.distortPoints(np.array([[1.0, 0]]), K, np.zeros(4))[0, 0, 0]), 6)
    875.619449
    """
    m = _points(undistorted, 2, "undistorted").astype(float)
    px = _camera(K, D, alpha).project(np.c_[m, np.ones(len(m))])
    return _like(px.reshape(-1, 1, 2), undistorted)


def undistortPoints(distorted, K, D, undistorted=None, R=None, P=None, criteria=None):
    """``cv2.fisheye.undistortPoints``: normalized ``(N, 1, 2)`` (or pixels of ``P`` after
    ``R``), ``theta`` found by Newton's method within the model's valid angle; a pixel beyond
    it raises ValueError.

    >>> import numpy as np
    >>> from posekit import cv
    >>> K = np.array([[300.0, 0, 640], [0, 300, 400], [0, 0, 1]])
    >>> m = cv.fisheye.undistortPoints(np.array([[640 + 75 * np.pi, 400.0]]), K, np.zeros(4))
    >>> round(float(m[0, 0, 0]), 12)  # theta = pi / 4
    1.0
    """
    x = _points(distorted, 2, "distorted").astype(float)
    m = _camera(K, D).unproject(x)
    return _like(_rectify(m, R, P).reshape(-1, 1, 2), distorted)


def solvePnP(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec=None, tvec=None, useExtrinsicGuess=False,
             flags=SOLVEPNP_ITERATIVE, criteria=None):
    """``cv2.fisheye.solvePnP``: ``(ok, rvec (3, 1), tvec (3, 1))``, solved through the
    fisheye model directly (OpenCV undistorts the points and calls ``solvePnP``); ``flags`` and
    the result as ``posekit.cv.solvePnP``. ``criteria`` (OpenCV's undistortion's) is not needed.

    >>> import numpy as np
    >>> from posekit import cv
    >>> K = np.array([[300.0, 0, 640], [0, 300, 400], [0, 0, 1]])
    >>> X = np.random.default_rng(1).uniform(-1, 1, (8, 3)) + [0, 0, 2]
    >>> px, _ = cv.fisheye.projectPoints(X, np.array([0.1, 0, 0]), np.zeros(3), K, np.zeros(4))
    >>> ok, rvec, _ = cv.fisheye.solvePnP(X, px, K, np.zeros(4))
    >>> ok, round(float(rvec[0, 0]), 9)
    (True, 0.1)
    """
    return _solve(objectPoints, imagePoints, _camera(cameraMatrix, distCoeffs), rvec, tvec, useExtrinsicGuess,
                  flags)


def solvePnPRansac(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec=None, tvec=None,
                   useExtrinsicGuess=False, iterationsCount=100, reprojectionError=8.0, confidence=0.99,
                   inliers=None, flags=SOLVEPNP_ITERATIVE, criteria=None):
    """``cv2.fisheye.solvePnPRansac``: ``(ok, rvec, tvec, inliers (K, 1))``, the threshold in
    pixels of the fisheye image, as ``posekit.cv.solvePnPRansac``.

    >>> import numpy as np
    >>> from posekit import cv
    >>> K = np.array([[300.0, 0, 640], [0, 300, 400], [0, 0, 1]])
    >>> X = np.random.default_rng(2).uniform(-1, 1, (30, 3)) + [0, 0, 2]
    >>> px, _ = cv.fisheye.projectPoints(X, np.zeros(3), np.zeros(3), K, np.zeros(4))
    >>> px[:5] += 40  # five outliers
    >>> ok, rvec, tvec, inl = cv.fisheye.solvePnPRansac(X, px, K, np.zeros(4))
    >>> ok, len(inl)
    (True, 25)
    """
    return _ransac(objectPoints, imagePoints, _camera(cameraMatrix, distCoeffs), rvec, tvec, iterationsCount,
                   reprojectionError, confidence)


def calibrate(objectPoints, imagePoints, image_size, K, D, rvecs=None, tvecs=None, flags=0, criteria=None):
    """``cv2.fisheye.calibrate``: ``(rms, K (3, 3), D (4, 1), rvecs, tvecs)`` from planar target
    views, with ``cv2.fisheye``'s flags (``CALIB_USE_INTRINSIC_GUESS``, ``CALIB_FIX_SKEW``,
    ``CALIB_FIX_K1`` ... ``K4``, ``CALIB_FIX_PRINCIPAL_POINT``, ``CALIB_FIX_FOCAL_LENGTH``,
    ``CALIB_FIX_INTRINSIC``; ``CALIB_RECOMPUTE_EXTRINSIC`` and ``CALIB_CHECK_COND`` change
    nothing: the extrinsics are always refined with the intrinsics). Without a guess it starts
    as OpenCV does, from ``f = max(w, h) / pi`` at the image centre; the skew ``alpha`` is
    estimated unless ``CALIB_FIX_SKEW`` (``K[0, 1] = alpha fx``).

    >>> import numpy as np
    >>> from posekit import cv
    >>> g = np.mgrid[0:10, 0:7].T.reshape(-1, 2) * 0.025
    >>> obj = np.c_[g, np.zeros(len(g))]
    >>> K = np.array([[420.0, 0, 640], [0, 420, 400], [0, 0, 1]])
    >>> D = np.array([-0.012, 0.021, -0.0043, 0.0011])
    >>> rv = ([0.3, 0.1, 0], [-0.2, 0.3, 0.1], [0.1, -0.35, -0.1], [0.25, 0.25, 0.2], [0.5, -0.1, 0.0])
    >>> img = [cv.fisheye.projectPoints(obj, np.array(r), np.array([-0.11, -0.07, 0.3]), K, D)[0] for r in rv]
    >>> rms, K2, D2, _, _ = cv.fisheye.calibrate([obj] * 5, img, (1280, 800), None, None, flags=cv.fisheye.CALIB_FIX_SKEW)
    >>> bool(rms < 1e-6), np.round(K2[0], 6).tolist(), np.round(D2.ravel(), 6).tolist()
    (True, [420.0, 0.0, 640.0], [-0.012, 0.021, -0.0043, 0.0011])
    """
    rms, K, d, rv, tv = _calibrate(objectPoints, imagePoints, image_size, K, D, flags, criteria, True, _CALIB)
    return rms, K, d.reshape(4, 1), rv, tv
