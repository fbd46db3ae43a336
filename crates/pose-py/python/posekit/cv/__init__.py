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

from .. import _posekit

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


def _dist(distCoeffs):
    return None if distCoeffs is None or np.size(distCoeffs) == 0 else np.asarray(distCoeffs, float).ravel()


def _out(v, like):
    """(3, 1) in the dtype of ``like`` when it is a float array (OpenCV: "if not null, rvec and
    tvec are returned in the same precision"), float64 otherwise."""
    dtype = getattr(like, "dtype", None)
    dtype = dtype if dtype is not None and np.issubdtype(dtype, np.floating) else np.float64
    return np.asarray(v, dtype=dtype).reshape(3, 1)


def _pose(rvec, tvec, name):
    if rvec is None or tvec is None:
        raise ValueError(f"rvec, tvec: {name} needs both")
    R = _posekit.so3_exp(np.asarray(rvec, float).ravel())
    return _posekit.Pose(R, np.asarray(tvec, float).ravel())


def _max_iterations(criteria):
    # OpenCV's (type, maxCount, epsilon); posekit stops on its own tolerances (tighter than
    # OpenCV's default epsilon) and takes maxCount as its iteration limit.
    if criteria is None:
        return {}
    try:
        return {"max_iterations": int(criteria[1])}
    except (TypeError, IndexError, ValueError):
        raise ValueError(f"criteria: expected OpenCV's (type, maxCount, epsilon), got {criteria!r}") from None


def solvePnP(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec=None, tvec=None,
             useExtrinsicGuess=False, flags=SOLVEPNP_ITERATIVE):
    """``cv2.solvePnP``'s signature and result: ``(ok, rvec (3, 1), tvec (3, 1))``.

    ``distCoeffs`` is OpenCV's 4, 5, 8, 12 or 14 values (rational, thin-prism and tilted lenses
    too) or None. A bad argument raises
    ValueError (OpenCV raises cv2.error); points that admit no pose, or no pose that fits them
    (posekit's acceptance test: all points in front, an RMS error within the limits of
    ``posekit.ACCEPTANCE``), return ``ok=False`` with zero vectors, never a bad pose marked good. rvec
    and tvec come back in the dtype of the ``rvec``/``tvec`` given, float64 otherwise.
    """
    return _solve(objectPoints, imagePoints, _camera(cameraMatrix, distCoeffs), rvec, tvec, useExtrinsicGuess,
                  flags)


def _camera(cameraMatrix, distCoeffs, model=None):
    return _posekit._camera(cameraMatrix, _dist(distCoeffs), model)


def _solve(objectPoints, imagePoints, camera, rvec, tvec, useExtrinsicGuess, flags):
    if flags not in _METHODS:
        raise ValueError(f"flags: unknown SOLVEPNP flag {flags!r}")
    X = _points(objectPoints, 3, "objectPoints")
    x = _points(imagePoints, 2, "imagePoints")
    method = _METHODS[flags]
    try:
        if useExtrinsicGuess:
            start = _pose(rvec, tvec, "useExtrinsicGuess")
            pose = _posekit.solve_pnp(X, x, camera, method="auto", initial=start)
        elif method == "planar":
            pose = _posekit.solve_pnp_planar(X, x, camera)[0]
        else:
            pose = _posekit.solve_pnp(X, x, camera, method=method)
    except _posekit.SolveError:
        return False, _out(np.zeros(3), rvec), _out(np.zeros(3), tvec)
    return True, _out(pose.rvec, rvec), _out(pose.t, tvec)


def solvePnPRansac(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec=None, tvec=None,
                   useExtrinsicGuess=False, iterationsCount=100, reprojectionError=8.0,
                   confidence=0.99, inliers=None, flags=SOLVEPNP_ITERATIVE):
    """``cv2.solvePnPRansac``'s signature and result: ``(ok, rvec, tvec, inliers (K, 1) int)``.

    posekit samples with P3P whatever ``flags`` say and refines on the inliers; the
    ``iterationsCount`` is an upper bound (the adaptive count usually stops earlier). Four or
    five points all consistent with one pose are a consensus (OpenCV's minimal kernels), as is
    a smaller one that chance cannot explain (OpenCV's issue-19253 test).
    """
    return _ransac(objectPoints, imagePoints, _camera(cameraMatrix, distCoeffs), rvec, tvec, iterationsCount,
                   reprojectionError, confidence)


def _ransac(objectPoints, imagePoints, camera, rvec, tvec, iterationsCount, reprojectionError, confidence):
    X = _points(objectPoints, 3, "objectPoints")
    x = _points(imagePoints, 2, "imagePoints")
    try:
        pose, mask = _posekit.solve_pnp_ransac(X, x, camera, threshold_px=float(reprojectionError),
                                               max_trials=int(iterationsCount), confidence=float(confidence))
    except _posekit.SolveError:
        return False, _out(np.zeros(3), rvec), _out(np.zeros(3), tvec), None
    return (True, _out(pose.rvec, rvec), _out(pose.t, tvec),
            np.flatnonzero(mask).reshape(-1, 1).astype(np.int32))


def solveP3P(objectPoints, imagePoints, cameraMatrix, distCoeffs, flags=None, rvecs=None, tvecs=None):
    """``cv2.solveP3P``: ``(n, rvecs, tvecs)``, every pose of the first three points (OpenCV
    takes 3 or 4 and solves the first three), as tuples of (3, 1) arrays, best fit first. The
    P3P and AP3P flags run the same solver (posekit's P3P); no pose gives ``(0, (), ())``."""
    if flags is not None and flags not in (_NUMBERS.get("P3P"), _NUMBERS.get("AP3P")):
        raise ValueError(f"flags: solveP3P takes SOLVEPNP_P3P or SOLVEPNP_AP3P, got {flags!r}")
    X = _points(objectPoints, 3, "objectPoints")
    x = _points(imagePoints, 2, "imagePoints")
    try:
        poses = _posekit._solve_p3p(X, x, cameraMatrix, _dist(distCoeffs))
    except _posekit.SolveError:
        return 0, (), ()
    return len(poses), tuple(p.rvec.reshape(3, 1) for p in poses), tuple(p.t.reshape(3, 1) for p in poses)


def solvePnPGeneric(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvecs=None, tvecs=None,
                    useExtrinsicGuess=False, flags=SOLVEPNP_ITERATIVE, rvec=None, tvec=None,
                    reprojectionError=None):
    """``cv2.solvePnPGeneric``'s signature and result: ``(n, rvecs, tvecs, reprojectionError)``,
    every candidate pose best first, as tuples of (3, 1) arrays and an (n, 1) array of RMS errors
    (OpenCV's: over the 2N coordinates, ``sqrt(sum |e|^2 / (2 N))``).

    P3P and AP3P: up to four poses of the first three points (3 or 4 points). IPPE: both planar
    poses, each refined (OpenCV leaves them unrefined). IPPE_SQUARE: both closed-form poses of the
    four marker corners in OpenCV's order, as OpenCV's. The other flags: one pose, as
    ``solvePnP``. No pose gives ``(0, (), (), None)``.

    >>> import numpy as np
    >>> from posekit import cv
    >>> s = 0.05
    >>> X = np.array([[-s / 2, s / 2, 0], [s / 2, s / 2, 0], [s / 2, -s / 2, 0], [-s / 2, -s / 2, 0]])
    >>> K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])
    >>> x = (X + [0, 0, 0.4]) @ K.T
    >>> n, rvecs, tvecs, err = cv.solvePnPGeneric(X, x[:, :2] / x[:, 2:], K, None, flags=cv.SOLVEPNP_IPPE_SQUARE)
    >>> n, np.round(tvecs[0].ravel(), 9).tolist(), err.shape
    (2, [0.0, 0.0, 0.4], (2, 1))
    """
    if flags not in _METHODS:
        raise ValueError(f"flags: unknown SOLVEPNP flag {flags!r}")
    X = _points(objectPoints, 3, "objectPoints")
    x = _points(imagePoints, 2, "imagePoints")
    camera = _camera(cameraMatrix, distCoeffs)
    method = _METHODS[flags]
    try:
        if useExtrinsicGuess:
            poses = [_posekit.solve_pnp(X, x, camera, method="auto", initial=_pose(rvec, tvec, "useExtrinsicGuess"))]
        elif flags == _NUMBERS.get("IPPE_SQUARE"):
            side = _posekit._square_side(X)
            poses = _posekit.solve_square_marker(x, side, camera)
        elif method == "planar":
            poses = _posekit.solve_pnp_planar(X, x, camera)
        else:
            poses = _posekit.solve_pnp_generic(X, x, camera, method=method)
    except _posekit.SolveError:
        return 0, (), (), None
    err = np.array([[p.rms_px / np.sqrt(2.0)] for p in poses])
    return (len(poses), tuple(_out(p.rvec, rvec) for p in poses), tuple(_out(p.t, tvec) for p in poses), err)


def _refine(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec, tvec, criteria, method, name):
    X = _points(objectPoints, 3, "objectPoints")
    x = _points(imagePoints, 2, "imagePoints")
    start = _pose(rvec, tvec, name)
    pose = _posekit.solve_pnp(X, x, cameraMatrix, _dist(distCoeffs), method=method, initial=start,
                              **_max_iterations(criteria))
    return _out(pose.rvec, rvec), _out(pose.t, tvec)


def solvePnPRefineLM(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec, tvec, criteria=None):
    """``cv2.solvePnPRefineLM``: ``(rvec, tvec)`` refined from the given ones by
    Levenberg-Marquardt (posekit's ``"lm"``, 3 points or more), in their dtype. Where OpenCV
    returns the start unchanged, a pose that cannot be refined (or does not fit) raises
    SolveError."""
    return _refine(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec, tvec, criteria, "lm",
                   "solvePnPRefineLM")


def solvePnPRefineVVS(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec, tvec, criteria=None,
                      VVSlambda=1.0):
    """``cv2.solvePnPRefineVVS``: ``(rvec, tvec)`` refined by virtual visual servoing, which is
    Gauss-Newton with a gain (posekit's ``"gn"``, the full step). ``VVSlambda`` only sets how
    fast OpenCV approaches the same optimum; posekit converges to it whatever the gain (a
    positive number). Errors as ``solvePnPRefineLM``."""
    if not (float(VVSlambda) > 0):
        raise ValueError(f"VVSlambda: must be positive, got {VVSlambda!r}")
    return _refine(objectPoints, imagePoints, cameraMatrix, distCoeffs, rvec, tvec, criteria, "gn",
                   "solvePnPRefineVVS")


def _like(a, *like):
    """float32 where the input points are (OpenCV keeps their depth), float64 otherwise."""
    f32 = any(getattr(np.asarray(x), "dtype", None) == np.float32 for x in like)
    return a.astype(np.float32) if f32 else a


def _project(objectPoints, rvec, tvec, camera, coefficients, fixed_aspect=False):
    X = _points(objectPoints, 3, "objectPoints")
    px, jac = _posekit._project_points(X.astype(float), np.asarray(rvec, float), np.asarray(tvec, float), camera,
                                       coefficients, fixed_aspect)
    return _like(px.reshape(-1, 1, 2), objectPoints), jac


def projectPoints(objectPoints, rvec, tvec, cameraMatrix, distCoeffs, imagePoints=None, jacobian=None,
                  aspectRatio=0):
    """``cv2.projectPoints``: ``(imagePoints (N, 1, 2), jacobian (2N, 10 + n))`` for world points
    under ``(rvec, tvec)``, with any of OpenCV's 4, 5, 8, 12 or 14 ``distCoeffs`` (None: 5
    columns of zero coefficients, as OpenCV). The Jacobian's columns are OpenCV's: ``rvec``,
    ``tvec``, ``fx, fy, cx, cy``, then the coefficients in ``distCoeffs`` order; a nonzero
    ``aspectRatio`` sets ``fx = aspectRatio fy`` and folds ``fx``'s column into ``fy``'s. Unlike
    OpenCV, a skew in ``cameraMatrix[0, 1]`` is used (OpenCV ignores it). A point behind the
    camera (or beyond the lens model's domain) raises ValueError naming it.

    >>> import numpy as np
    >>> from posekit import cv
    >>> K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])
    >>> px, J = cv.projectPoints(np.array([[0.1, -0.2, 1.0]]), np.zeros(3), np.array([0, 0, 1.0]), K,
    ...                          [-0.2, 0.05, 0, 0, 0, 0.1, 0, 0])
    >>> px.shape, J.shape
    ((1, 1, 2), (2, 18))
    """
    dist = _dist(distCoeffs)
    n = 5 if dist is None else dist.size
    if aspectRatio:
        K = np.array(cameraMatrix, dtype=float)
        if K.shape != (3, 3):
            raise ValueError(f"cameraMatrix: expected a 3x3 matrix, got shape {K.shape}")
        K[0, 0] = float(aspectRatio) * K[1, 1]
        return _project(objectPoints, rvec, tvec, _camera(K, dist), n, True)
    return _project(objectPoints, rvec, tvec, _camera(cameraMatrix, dist), n)


def _rectify(m, R, P):
    """OpenCV's ``R`` (3x3 rectification) and ``P`` (3x3 or 3x4 new camera) on normalized points."""
    if R is None and P is None:
        return m
    h = np.c_[m, np.ones(len(m))]
    if R is not None:
        R = np.asarray(R, float)
        if R.size == 3:
            R = _posekit.so3_exp(R.ravel())
        if R.shape != (3, 3):
            raise ValueError(f"R: expected a 3x3 matrix or a rotation vector, got shape {R.shape}")
        h = h @ R.T
    if P is not None:
        P = np.asarray(P, float)
        if P.shape not in ((3, 3), (3, 4)):
            raise ValueError(f"P: expected a 3x3 or 3x4 matrix, got shape {P.shape}")
        h = h @ P[:, :3].T
    return h[:, :2] / h[:, 2:]


def _undistort(src, camera, R, P):
    x = _points(src, 2, "src")
    m = camera.unproject(x.astype(float))
    return _like(_rectify(m, R, P).reshape(-1, 1, 2), src)


def undistortPoints(src, cameraMatrix, distCoeffs, dst=None, R=None, P=None, criteria=None):
    """``cv2.undistortPoints``: normalized coordinates ``(N, 1, 2)`` of pixels, or pixels of
    the new camera ``P`` (after the rectification ``R``) when given. The distortion is removed
    by Newton's method to 1e-10 px (OpenCV iterates a fixed-point map a fixed number of times,
    which stops short for strong lenses); ``criteria`` is accepted and not needed. A pixel the
    lens model cannot undistort (a fold, beyond a fisheye's valid angle) raises ValueError.

    >>> import numpy as np
    >>> from posekit import cv
    >>> K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])
    >>> cv.undistortPoints(np.array([[400.0, 160.0]]), K, None).ravel().tolist()
    [0.1, -0.1]
    """
    return _undistort(src, _camera(cameraMatrix, distCoeffs), R, P)


def undistortPointsIter(src, cameraMatrix, distCoeffs, R, P, criteria):
    """``cv2.undistortPointsIter``: as ``undistortPoints`` (which already converges; the
    ``criteria`` are not needed).

    >>> import numpy as np
    >>> from posekit import cv
    >>> K = np.array([[800.0, 0, 320], [0, 800, 240], [0, 0, 1]])
    >>> cv.undistortPointsIter(np.array([[400.0, 160.0]]), K, None, None, K, None).ravel().tolist()
    [400.0, 160.0]
    """
    return _undistort(src, _camera(cameraMatrix, distCoeffs), R, P)


# OpenCV 5.1's calibration flag numbers (cv2's own where it is installed: OpenCV 4's fisheye
# flags had other numbers). posekit.cv and posekit.cv.fisheye export them as CALIB_*.
_CALIB_DEFAULT = {
    "CALIB_USE_INTRINSIC_GUESS": 1, "CALIB_FIX_ASPECT_RATIO": 2, "CALIB_FIX_PRINCIPAL_POINT": 4,
    "CALIB_ZERO_TANGENT_DIST": 8, "CALIB_FIX_FOCAL_LENGTH": 16, "CALIB_FIX_K1": 32, "CALIB_FIX_K2": 64,
    "CALIB_FIX_K3": 128, "CALIB_FIX_INTRINSIC": 256, "CALIB_SAME_FOCAL_LENGTH": 512, "CALIB_ZERO_DISPARITY": 1024,
    "CALIB_FIX_K4": 2048, "CALIB_FIX_K5": 4096, "CALIB_FIX_K6": 8192, "CALIB_RATIONAL_MODEL": 16384,
    "CALIB_THIN_PRISM_MODEL": 32768, "CALIB_FIX_S1_S2_S3_S4": 65536, "CALIB_USE_LU": 131072,
    "CALIB_TILTED_MODEL": 262144, "CALIB_FIX_TAUX_TAUY": 524288, "CALIB_USE_QR": 1048576,
    "CALIB_FIX_TANGENT_DIST": 2097152, "CALIB_USE_EXTRINSIC_GUESS": 4194304, "CALIB_RECOMPUTE_EXTRINSIC": 8388608,
    "CALIB_CHECK_COND": 16777216, "CALIB_FIX_SKEW": 33554432, "CALIB_DISABLE_SCHUR_COMPLEMENT": 134217728,
}


def _calib_table(namespace):
    if namespace is None:
        return dict(_CALIB_DEFAULT)
    return {n: getattr(namespace, n) for n in dir(namespace) if n.startswith("CALIB_") and not n.startswith("CALIB_CB_")
            and "HAND_EYE" not in n and not n.startswith("CALIB_MODEL_")}


try:
    _CALIB = _calib_table(_cv2)
except NameError:
    _CALIB = _calib_table(None)
globals().update(_CALIB)


def _flag_names(flags, table):
    """OpenCV's flag bits as names (posekit's core decides what each means)."""
    try:
        rest = int(flags)
    except (TypeError, ValueError):
        raise ValueError(f"flags: expected an int of CALIB_* flags, got {flags!r}") from None
    names = []
    for name, bit in sorted(table.items(), key=lambda kv: kv[1]):
        if bit and rest & bit == bit:
            names.append(name)
            rest &= ~bit
    if rest:
        raise ValueError(f"flags: unknown bits {rest:#x}")
    return names


def _calibrate(objectPoints, imagePoints, imageSize, cameraMatrix, distCoeffs, flags, criteria, fisheye, table):
    try:
        size = (int(imageSize[0]), int(imageSize[1]))
    except (TypeError, IndexError, ValueError):
        raise ValueError(f"imageSize: expected (width, height), got {imageSize!r}") from None
    objs = [_points(o, 3, f"objectPoints[{i}]") for i, o in enumerate(objectPoints)]
    imgs = [_points(x, 2, f"imagePoints[{i}]") for i, x in enumerate(imagePoints)]
    c, n = _posekit._calibrate_opencv(objs, imgs, size, cameraMatrix, _dist(distCoeffs), _flag_names(flags, table),
                                      fisheye, _max_iterations(criteria).get("max_iterations"))
    d = np.zeros(n)
    d[:min(n, c.dist.size)] = c.dist[:n]
    rvecs = tuple(r.reshape(3, 1) for r in c.rvecs)
    tvecs = tuple(t.reshape(3, 1) for t in c.tvecs)
    return c.rms_px, c.K, d, rvecs, tvecs


def calibrateCamera(objectPoints, imagePoints, imageSize, cameraMatrix, distCoeffs, rvecs=None, tvecs=None,
                    flags=0, criteria=None):
    """``cv2.calibrateCamera``: ``(rms, cameraMatrix (3, 3), distCoeffs (1, n), rvecs, tvecs)``
    from planar target views (``objectPoints`` with Z = 0), with OpenCV's flags:
    ``CALIB_RATIONAL_MODEL`` (n = 8), ``CALIB_THIN_PRISM_MODEL`` (12), ``CALIB_TILTED_MODEL``
    (14), the ``CALIB_FIX_*`` family, ``CALIB_ZERO_TANGENT_DIST``, ``CALIB_FIX_TANGENT_DIST``,
    ``CALIB_USE_INTRINSIC_GUESS`` (``cameraMatrix`` and ``distCoeffs`` as the start), and
    ``CALIB_FIX_ASPECT_RATIO`` (the ratio of the ``cameraMatrix`` given). Without a guess a
    held principal point is the image centre and held coefficients are zero, as in OpenCV.
    ``criteria``' count bounds the iterations. Flags posekit does not implement
    (``CALIB_USE_EXTRINSIC_GUESS``, the stereo flags) raise ValueError; the solver choices
    (``CALIB_USE_LU``, ``CALIB_USE_QR``) change nothing.

    >>> import numpy as np
    >>> from posekit import cv
    >>> g = np.mgrid[0:8, 0:6].T.reshape(-1, 2) * 0.03
    >>> obj = np.c_[g, np.zeros(len(g))]
    >>> K = np.array([[600.0, 0, 320], [0, 610, 240], [0, 0, 1]])
    >>> rv = ([0.3, 0.1, 0], [-0.2, 0.3, 0.1], [0.1, -0.35, -0.1], [0.25, 0.25, 0.2])
    >>> img = [cv.projectPoints(obj, np.array(r), np.array([-0.1, -0.07, 0.5]), K, None)[0] for r in rv]
    >>> rms, K2, d, rvecs, tvecs = cv.calibrateCamera([obj] * 4, img, (640, 480), None, None)
    >>> bool(rms < 1e-6), np.round(K2, 6).tolist()[0], d.shape, rvecs[0].shape
    (True, [600.0, 0.0, 320.0], (1, 5), (3, 1))
    """
    rms, K, d, rv, tv = _calibrate(objectPoints, imagePoints, imageSize, cameraMatrix, distCoeffs, flags, criteria,
                                   False, _CALIB)
    return rms, K, d.reshape(1, -1), rv, tv


def Rodrigues(src, dst=None, jacobian=None):
    """``cv2.Rodrigues``: a rotation vector -> ``(R (3, 3), jacobian (3, 9))``, or a rotation
    matrix -> ``(rvec (3, 1), jacobian (9, 3))``, in the dtype of ``src`` (float32 or float64).
    The Jacobians are OpenCV's: ``d R_ij / d r_k`` at row k, column 3 i + j, and for a matrix
    the derivative of OpenCV's formula ``theta / (2 sin theta) vee(R - R^T)`` with the nine
    entries independent."""
    a = np.asarray(src)
    dtype = a.dtype if np.issubdtype(a.dtype, np.floating) else np.float64
    a = a.astype(float)
    if a.size == 3 or a.shape == (3, 3):
        dst, jacobian = _posekit._rodrigues(a.ravel())
        return dst.reshape((3, 3) if a.size == 3 else (3, 1)).astype(dtype), jacobian.astype(dtype)
    raise ValueError(f"src: expected a rotation vector (3,) or a 3x3 matrix, got shape {a.shape}")


from . import fisheye  # noqa: E402  (cv2.fisheye's calls; it imports this module's helpers)
