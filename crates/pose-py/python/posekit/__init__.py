"""posekit: camera pose estimation (PnP, the fixed-Jacobian solver, RANSAC, POSIT, SoftPOSIT,
Zhang calibration), a thin layer over the Rust core.

Conventions (the same as OpenCV's and scipy's):

* A pose maps world to camera: ``X_cam = R @ X_world + t``; the camera centre is ``-R.T @ t``.
* se(3) vectors are ``[v, w]``: translation part first, rotation part last.
* Quaternions are ``(x, y, z, w)``, scalar last, unless ``scalar_first=True`` (as in scipy).
* Euler sequences are scipy's: upper case intrinsic (``"ZYX"``), lower case extrinsic (``"xyz"``).
* Arrays are numpy, float32 or float64, in any memory order. A wrong argument raises
  ``ValueError`` naming it; points that admit no pose raise ``SolveError`` (a ``ValueError``).

>>> import numpy as np, posekit
>>> cam = posekit.camera_preset("iphone-4", 640, 480)
>>> X = np.random.default_rng(0).uniform(-1, 1, (12, 3))
>>> px = cam.project(X + [0.0, 0.0, 5.0])
>>> pose = posekit.solve_pnp(X, px, cam)
>>> bool(np.allclose(pose.t, [0, 0, 5])), pose.method
(True, 'auto')
"""

from ._posekit import (
    ACCEPTANCE,
    CALIBRATION_DEFAULTS,
    DISTORTION_MODELS,
    METHODS,
    TRACKER_DEFAULTS,
    Calibration,
    Camera,
    Pose,
    RigidTransform,
    Rotation,
    RotationSpline,
    Slerp,
    SolveError,
    TrackResult,
    Tracker,
    calibrate_zhang,
    catmull_rom,
    camera_preset,
    decompose_projection,
    dlt_projection,
    register_3d3d,
    se3_exp,
    se3_log,
    so3_exp,
    so3_log,
    softposit,
    solve_pnp,
    solve_pnp_batch,
    solve_pnp_generic,
    solve_pnp_planar,
    solve_pnp_ransac,
    solve_square_marker,
)

from . import lie  # noqa: E402  (after the extension module it wraps)


def __getattr__(name):
    # posekit.cv imports cv2 (when installed) for its flag numbers: only on first use.
    if name == "cv":
        import importlib

        return importlib.import_module(".cv", __name__)
    raise AttributeError(f"module 'posekit' has no attribute {name!r}")


__all__ = [
    "ACCEPTANCE",
    "CALIBRATION_DEFAULTS",
    "DISTORTION_MODELS",
    "METHODS",
    "TRACKER_DEFAULTS",
    "Calibration",
    "Camera",
    "Pose",
    "RigidTransform",
    "Rotation",
    "RotationSpline",
    "Slerp",
    "SolveError",
    "TrackResult",
    "Tracker",
    "calibrate_zhang",
    "camera_preset",
    "catmull_rom",
    "cv",
    "decompose_projection",
    "lie",
    "dlt_projection",
    "register_3d3d",
    "se3_exp",
    "se3_log",
    "so3_exp",
    "so3_log",
    "softposit",
    "solve_pnp",
    "solve_pnp_batch",
    "solve_pnp_generic",
    "solve_pnp_planar",
    "solve_pnp_ransac",
    "solve_square_marker",
]
__version__ = "0.1.0"
