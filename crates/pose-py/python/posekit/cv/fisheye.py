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
from . import _dist, _like, _points, _project, _rectify, _ransac, _solve, SOLVEPNP_ITERATIVE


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
