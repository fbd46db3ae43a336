"""Every ValueError path: a wrong argument names itself; data without a pose raise SolveError
(a ValueError); nothing crashes or returns NaN."""

import numpy as np
import pytest

import posekit
from conftest import K, scene

rng = np.random.default_rng(0)
X, PX, R, T = scene(rng, 20)
XP, PXP, _, _ = scene(rng, 20, planar=True)
CAM = posekit.Camera(800, 800, 320, 240)
LINE = np.c_[np.linspace(-1, 1, 10), np.zeros(10), np.zeros(10)]
PX_LINE = CAM.project(LINE + [0, 0, 5])

CASES = {
    # argument conversion
    "points3d wrong width": (lambda: posekit.solve_pnp(X[:, :2], PX, K), ValueError, "points3d: expected shape (N, 3)"),
    "points3d 3-D": (lambda: posekit.solve_pnp(X[None], PX, K), ValueError, "points3d: expected shape (N, 3), got shape [1, 20, 3]"),
    "points2d int dtype": (lambda: posekit.solve_pnp(X, PX.astype(np.int64), K), ValueError, "points2d: expected a float32 or float64 array, got dtype int64"),
    "points3d strings": (lambda: posekit.solve_pnp([["a", "b", "c"]] * 6, PX[:6], K), ValueError, "points3d"),
    "length mismatch": (lambda: posekit.solve_pnp(X, PX[:-1], K), ValueError, "points2d: 19 points for 20 3D points"),
    "camera not a matrix": (lambda: posekit.solve_pnp(X, PX, "K"), ValueError, "camera: expected a posekit.Camera or a 3x3 matrix K"),
    "camera 2x2": (lambda: posekit.solve_pnp(X, PX, np.eye(2)), ValueError, "camera"),
    "K zero focal": (lambda: posekit.solve_pnp(X, PX, np.diag([0.0, 800, 1])), ValueError, "camera"),
    "dist with Camera": (lambda: posekit.solve_pnp(X, PX, CAM, dist=[0.1, 0, 0, 0]), ValueError, "dist: give it with a 3x3 K"),
    "dist wrong length": (lambda: posekit.solve_pnp(X, PX, K, dist=[0.1, 0.2, 0.3]), ValueError, "dist"),
    "unknown method": (lambda: posekit.solve_pnp(X, PX, K, method="sqpnp"), ValueError, "method"),
    "unknown option": (lambda: posekit.solve_pnp(X, PX, K, tolerance=1), ValueError, "tolerance: unknown option"),
    "bad option value": (lambda: posekit.solve_pnp(X, PX, K, huber_px=-1.0), ValueError, "huber_px"),
    "initial with closed form": (lambda: posekit.solve_pnp(X, PX, K, method="epnp", initial=posekit.Pose(np.eye(3), [0, 0, 5])), ValueError, "initial"),
    # data that admit no pose
    "too few points": (lambda: posekit.solve_pnp(X[:3], PX[:3], K), ValueError, "too few points"),
    "too few for dlt": (lambda: posekit.solve_pnp(X[:5], PX[:5], K, method="dlt"), ValueError, "needs at least 6"),
    "collinear": (lambda: posekit.solve_pnp(LINE, PX_LINE, K), posekit.SolveError, "collinear"),
    "coplanar for dlt": (lambda: posekit.solve_pnp(XP, PXP, K, method="dlt"), posekit.SolveError, "coplanar"),
    "coplanar for posit": (lambda: posekit.solve_pnp(XP, PXP, K, method="posit"), posekit.SolveError, "coplanar"),
    "duplicate points": (lambda: posekit.solve_pnp(np.repeat(X[:1], 8, 0), np.repeat(PX[:1], 8, 0), K), posekit.SolveError, ""),
    "nan point": (lambda: posekit.solve_pnp(np.r_[X[:-1], [[np.nan, 0, 0]]], PX, K), ValueError, "NaN or infinite"),
    "inf pixel": (lambda: posekit.solve_pnp(X, np.r_[PX[:-1], [[np.inf, 0]]], K), ValueError, "NaN or infinite"),
    "behind the camera": (lambda: posekit.solve_pnp(X, PX, K, initial=posekit.Pose(np.eye(3), [0, 0, -6.0]), max_iterations=0), posekit.SolveError, "behind"),
    # camera and presets
    "camera zero focal": (lambda: posekit.Camera(0, 800, 320, 240), ValueError, "camera"),
    "camera nan": (lambda: posekit.Camera(np.nan, 800, 320, 240), ValueError, "camera"),
    "camera width only": (lambda: posekit.Camera(800, 800, 320, 240, width=640), ValueError, "width and height"),
    "camera bad model": (lambda: posekit.Camera(800, 800, 320, 240, dist=[0.1], model="kannala"), ValueError, "model"),
    "fisheye one value": (lambda: posekit.Camera(800, 800, 320, 240, dist=[0.1], model="fisheye"), ValueError, "dist"),
    "dist six values": (lambda: posekit.Camera(800, 800, 320, 240, dist=[0.1] * 6), ValueError, "dist"),
    "unknown preset": (lambda: posekit.camera_preset("nokia"), ValueError, "name"),
    "preset width only": (lambda: posekit.camera_preset("ipad-2", 480), ValueError, "width and height"),
    "project behind": (lambda: CAM.project([[0, 0, -1.0]]), ValueError, "points_cam"),
    # Pose and Rotation
    "pose not a rotation": (lambda: posekit.Pose(np.ones((3, 3)), [0, 0, 1]), ValueError, "R"),
    "pose t length": (lambda: posekit.Pose(np.eye(3), [0, 0]), ValueError, "t: expected 3 values"),
    "pose covariance": (lambda: posekit.Pose(np.eye(3), [0, 0, 1], covariance=np.eye(5)), ValueError, "covariance: expected 36"),
    "quat not unit": (lambda: posekit.Rotation.from_quat([0, 0, 0, 2.0]), ValueError, "quat"),
    "quat zero": (lambda: posekit.Rotation.from_quat([0, 0, 0, 0.0]), ValueError, "quat"),
    "quat length": (lambda: posekit.Rotation.from_quat([0, 0, 1.0]), ValueError, "quat: expected 4"),
    "matrix not rotation": (lambda: posekit.Rotation.from_matrix(np.diag([1, 1, -1.0])), ValueError, "matrix"),
    "bad euler seq": (lambda: posekit.Rotation.from_euler("xxy", [0, 0, 0]), ValueError, "seq"),
    "mixed euler seq": (lambda: posekit.Rotation.from_euler("XyZ", [0, 0, 0]), ValueError, "seq"),
    "zero axis": (lambda: posekit.Rotation.from_axis_angle([0, 0, 0], 1.0), ValueError, "axis"),
    "nan rotvec": (lambda: posekit.Rotation.from_rotvec([np.nan, 0, 0]), ValueError, "rotvec"),
    "so3_log not rotation": (lambda: posekit.so3_log(np.eye(3) * 2), ValueError, "R"),
    "se3_exp length": (lambda: posekit.se3_exp([0, 0, 0]), ValueError, "xi: expected 6"),
    "se3_log shape": (lambda: posekit.se3_log(np.eye(3)), ValueError, "T"),
    "se3_log not rigid": (lambda: posekit.se3_log(np.diag([1, 1, 1, 2.0])), ValueError, "T"),
    # batch
    "batch frame count": (lambda: posekit.solve_pnp_batch([X, X], [PX], K), ValueError, "points2d: 1 frames for 2"),
    "batch errors arg": (lambda: posekit.solve_pnp_batch([X], [PX], K, errors="ignore"), ValueError, "errors"),
    "batch frame fails": (lambda: posekit.solve_pnp_batch([X, LINE], [PX, PX_LINE], K), posekit.SolveError, "frame 1"),
    "batch frame shape": (lambda: posekit.solve_pnp_batch([X, X[:, :2]], [PX, PX], K), ValueError, "points3d[1]"),
    # RANSAC
    "ransac method": (lambda: posekit.solve_pnp_ransac(X, PX, K, method="epnp"), ValueError, "method"),
    "ransac threshold": (lambda: posekit.solve_pnp_ransac(X, PX, K, threshold_px=0.0), ValueError, "threshold_px"),
    "ransac confidence": (lambda: posekit.solve_pnp_ransac(X, PX, K, confidence=1.5), ValueError, "confidence"),
    "ransac mismatch": (lambda: posekit.solve_pnp_ransac(X, PX[:5], K), ValueError, "points2d"),
    "ransac no consensus": (lambda: posekit.solve_pnp_ransac(X, rng.uniform(0, 640, (20, 2)), K, min_inliers=15), posekit.SolveError, ""),
    # other solvers
    "planar not planar": (lambda: posekit.solve_pnp_planar(X, PX, K), posekit.SolveError, "plan"),
    "softposit too few": (lambda: posekit.softposit(X[:3], PX[:3], K), ValueError, "too few"),
    "softposit initial": (lambda: posekit.softposit(X, PX, K, initial=3), ValueError, "initial"),
    "softposit coincident": (lambda: posekit.softposit(np.zeros((6, 3)), PX[:6], K), posekit.SolveError, "coincide"),
    "register mismatch": (lambda: posekit.register_3d3d(X, X[:5]), ValueError, "register_3d3d"),
    "register collinear": (lambda: posekit.register_3d3d(LINE, LINE), posekit.SolveError, "collinear"),
    "register weights length": (lambda: posekit.register_3d3d(X, X, weights=[1.0]), ValueError, "weights"),
    "register negative weights": (lambda: posekit.register_3d3d(X, X, weights=-np.ones(20)), ValueError, "weights"),
    "dlt too few": (lambda: posekit.dlt_projection(X[:5], PX[:5]), ValueError, "too few"),
    "decompose shape": (lambda: posekit.decompose_projection(np.eye(3)), ValueError, "P"),
    "decompose singular": (lambda: posekit.decompose_projection(np.zeros((3, 4))), ValueError, "P"),
    # calibration
    "calib view count": (lambda: posekit.calibrate_zhang([XP[:, :2]] * 3, [PXP] * 2), ValueError, "image_points: 2 views for 3"),
    "calib not planar": (lambda: posekit.calibrate_zhang([X] * 3, [PX] * 3), ValueError, "Z = 0"),
    "calib model": (lambda: posekit.calibrate_zhang([XP[:, :2]] * 3, [PXP] * 3, model="kb"), ValueError, "model"),
    "calib too few views": (lambda: posekit.calibrate_zhang([XP[:, :2]], [PXP]), ValueError, "calibrate_zhang"),
    "calib same view thrice": (lambda: posekit.calibrate_zhang([XP[:, :2]] * 3, [PXP] * 3), posekit.SolveError, ""),
}


@pytest.mark.parametrize("name", list(CASES))
def test_error(name):
    call, kind, text = CASES[name]
    with pytest.raises(kind) as e:
        call()
    assert issubclass(e.type, ValueError)
    assert text.lower() in str(e.value).lower(), str(e.value)


def test_solve_error_is_a_value_error():
    assert issubclass(posekit.SolveError, ValueError)


def test_batch_errors_none_gives_none_for_the_failed_frame():
    out = posekit.solve_pnp_batch([X, LINE, X], [PX, PX_LINE, PX], K, errors="none")
    assert out[1] is None and out[0] == out[2]


@pytest.mark.parametrize("scale", [1e-6, 1e6])
def test_huge_and_tiny_coordinates(scale):
    # A scene in micrometres or in kilometres: the same pose, translation scaled.
    p = posekit.solve_pnp(X * scale, PX, K)
    q = posekit.solve_pnp(X, PX, K)
    assert np.allclose(p.R, q.R, atol=1e-7)
    assert np.allclose(p.t / scale, q.t, rtol=1e-6)
    assert np.isfinite(p.rms_px)


def test_converted_points_buffers_are_reused_without_leaking_between_calls():
    """The binding keeps its converted points per thread (a large call, then a small one and a
    mismatched one): each call sees its own points only, and threads do not share them."""
    import threading

    rng = np.random.default_rng(4)
    cam = posekit.Camera(800, 800, 320, 240)
    truth = posekit.Pose(posekit.Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix(), [0.1, 0, 6])
    X = rng.uniform(-1, 1, (3000, 3))
    px = cam.project(truth.transform(X)) + rng.normal(0, 0.5, (3000, 2))
    big = posekit.solve_pnp(X, px, cam)
    small = posekit.solve_pnp(X[:12], px[:12], cam)
    fresh = posekit.solve_pnp(X[:12].copy(), px[:12].copy(), cam)
    assert np.array_equal(small.R, fresh.R) and np.array_equal(small.t, fresh.t)
    assert np.allclose(big.R, truth.R, atol=2e-3)
    with pytest.raises(ValueError, match="points2d: 11 points for 12 3D points"):
        posekit.solve_pnp(X[:12], px[:11], cam)
    out = {}

    def solve(k):
        out[k] = posekit.solve_pnp(X[: 100 * (k + 1)], px[: 100 * (k + 1)], cam)

    threads = [threading.Thread(target=solve, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(4):
        alone = posekit.solve_pnp(X[: 100 * (k + 1)], px[: 100 * (k + 1)], cam)
        assert np.array_equal(out[k].R, alone.R) and np.array_equal(out[k].t, alone.t)
