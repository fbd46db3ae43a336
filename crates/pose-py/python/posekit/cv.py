"""OpenCV-compatible calls: code written for ``cv2.solvePnP`` switches with one import.

>>> import numpy as np
>>> from posekit import cv
>>> X = np.random.default_rng(0).uniform(-1, 1, (10, 3))
>>> K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])
>>> px = (X + [0, 0, 5]) @ K.T
>>> px = px[:, :2] / px[:, 2:]
>>> ok, rvec, tvec = cv.solvePnP(X, px, K, None)
>>> ok, rvec.shape, bool(np.allclose(tvec.ravel(), [0, 0, 5]))
(True, (3, 1), True)

As in OpenCV, ``rvec`` and ``tvec`` map world to camera (``X_cam = R X + t``); they are not the
camera position (that is ``-R.T @ tvec``).
"""

import numpy as np

from . import _posekit

# The flags' numbers changed between OpenCV 4 (DLS 3, UPNP 4, AP3P 5, IPPE 6, IPPE_SQUARE 7,
# SQPNP 8) and 5 (DLS and UPNP removed, AP3P 3, IPPE 4, IPPE_SQUARE 5, SQPNP 6). Where cv2 is
# installed its own numbers are used, so that cv2.SOLVEPNP_X means the same here; otherwise
# OpenCV 5's.
_BY_NAME = {
    # OpenCV flag -> posekit method. OpenCV 4 itself ran EPnP for DLS and UPNP; the iterative
    # and SQPnP flags get posekit's default solver, which handles planar targets through IPPE.
    "ITERATIVE": "auto",
    "EPNP": "epnp",
    "P3P": "p3p",
    "DLS": "epnp",
    "UPNP": "epnp",
    "AP3P": "p3p",
    "IPPE": "planar",
    "IPPE_SQUARE": "planar",
    "SQPNP": "auto",
}
_NUMBERS = {"ITERATIVE": 0, "EPNP": 1, "P3P": 2, "AP3P": 3, "IPPE": 4, "IPPE_SQUARE": 5, "SQPNP": 6}
try:
    import cv2 as _cv2

    _NUMBERS = {n: getattr(_cv2, "SOLVEPNP_" + n) for n in _BY_NAME if hasattr(_cv2, "SOLVEPNP_" + n)}
except ImportError:
    pass
globals().update({"SOLVEPNP_" + n: v for n, v in _NUMBERS.items()})
_METHODS = {v: _BY_NAME[n] for n, v in _NUMBERS.items()}
SOLVEPNP_ITERATIVE = _NUMBERS["ITERATIVE"]


def _points(a, width, name):
    # OpenCV accepts (N, C), (N, 1, C) and (1, N, C).
    a = np.asarray(a)
    if a.ndim == 3 and 1 in a.shape[:2] and a.shape[2] == width:
        a = a.reshape(-1, width)
    if a.ndim != 2 or a.shape[1] != width:
        raise ValueError(f"{name}: expected shape (N, {width}), (N, 1, {width}) or (1, N, {width}), got {a.shape}")
    return a


def solvePnP(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec=None, tvec=None,
             useExtrinsicGuess=False, flags=SOLVEPNP_ITERATIVE):
    """``cv2.solvePnP``'s signature and result: ``(ok, rvec (3, 1), tvec (3, 1))``.

    ``distCoeffs`` is OpenCV's ``(k1, k2, p1, p2[, k3])`` or None. A bad argument raises
    ValueError (OpenCV raises cv2.error); points that admit no pose return ``ok=False`` with
    zero vectors, never a bad pose marked good.
    """
    if flags not in _METHODS:
        raise ValueError(f"flags: unknown SOLVEPNP flag {flags!r}")
    X = _points(objectPoints, 3, "objectPoints")
    x = _points(imagePoints, 2, "imagePoints")
    dist = None if distCoeffs is None or np.size(distCoeffs) == 0 else np.asarray(distCoeffs, float).ravel()
    method = _METHODS[flags]
    try:
        if useExtrinsicGuess:
            if rvec is None or tvec is None:
                raise ValueError("rvec, tvec: useExtrinsicGuess needs both")
            R = _posekit.so3_exp(np.asarray(rvec, float).ravel())
            start = _posekit.Pose(R, np.asarray(tvec, float).ravel())
            pose = _posekit.solve_pnp(X, x, cameraMatrix, dist, method="auto", initial=start)
        elif method == "planar":
            pose = _posekit.solve_pnp_planar(X, x, cameraMatrix, dist)[0]
        else:
            pose = _posekit.solve_pnp(X, x, cameraMatrix, dist, method=method)
    except _posekit.SolveError:
        return False, np.zeros((3, 1)), np.zeros((3, 1))
    return True, pose.rvec.reshape(3, 1), pose.t.reshape(3, 1)


def solvePnPRansac(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec=None, tvec=None,
                   useExtrinsicGuess=False, iterationsCount=100, reprojectionError=8.0,
                   confidence=0.99, inliers=None, flags=SOLVEPNP_ITERATIVE):
    """``cv2.solvePnPRansac``'s signature and result: ``(ok, rvec, tvec, inliers (K, 1) int)``.

    posekit samples with P3P whatever ``flags`` say and refines on the inliers; the
    ``iterationsCount`` is an upper bound (the adaptive count usually stops earlier).
    """
    X = _points(objectPoints, 3, "objectPoints")
    x = _points(imagePoints, 2, "imagePoints")
    dist = None if distCoeffs is None or np.size(distCoeffs) == 0 else np.asarray(distCoeffs, float).ravel()
    try:
        pose, mask = _posekit.solve_pnp_ransac(X, x, cameraMatrix, dist, threshold_px=float(reprojectionError),
                                               max_trials=int(iterationsCount), confidence=float(confidence))
    except _posekit.SolveError:
        return False, np.zeros((3, 1)), np.zeros((3, 1)), None
    return True, pose.rvec.reshape(3, 1), pose.t.reshape(3, 1), np.flatnonzero(mask).reshape(-1, 1).astype(np.int32)


def Rodrigues(src):
    """``cv2.Rodrigues`` without the Jacobian: a rotation vector -> (R (3, 3), None), or a
    rotation matrix -> (rvec (3, 1), None)."""
    a = np.asarray(src, float)
    if a.size == 3:
        return _posekit.so3_exp(a.ravel()), None
    if a.shape == (3, 3):
        return _posekit.so3_log(a).reshape(3, 1), None
    raise ValueError(f"src: expected a rotation vector (3,) or a 3x3 matrix, got shape {a.shape}")
