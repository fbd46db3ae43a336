"""AR tracking against the live cv2 (issue 22): the square marker's two poses against
SOLVEPNP_IPPE_SQUARE's, solvePnPGeneric against cv2's, and the stateful Tracker (statuses,
pickling, options read from the core, errors).

Tolerances: noise-free corners give both libraries the same exact homography (four points fix
it), so the two IPPE poses agree to rounding; 1e-6 rad is the issue's bound. cv2's reprojection
errors are RMS over the 2N coordinates, ours over the N points: a factor sqrt(2), checked.
"""

import pickle

import cv2
import numpy as np
import pytest

import posekit
from posekit import cv
from conftest import K

SIDE = 0.05
CORNERS = np.array([[-SIDE / 2, SIDE / 2, 0], [SIDE / 2, SIDE / 2, 0], [SIDE / 2, -SIDE / 2, 0], [-SIDE / 2, -SIDE / 2, 0]])


def rot_angle(Ra, Rb):
    # The rotation vector's norm: arccos of the trace loses half the digits near zero.
    return float(np.linalg.norm(cv2.Rodrigues(np.asarray(Ra) @ np.asarray(Rb).T)[0]))


def marker_scenes(rng, count, noise_px=0.0):
    for _ in range(count):
        rvec = rng.normal(size=3) * 0.5
        tvec = np.array([rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(0.2, 1.0)])
        px, _ = cv2.projectPoints(CORNERS, rvec, tvec, K, None)
        px = px.reshape(-1, 2) + rng.normal(size=(4, 2)) * noise_px
        yield px, rvec, tvec


@pytest.mark.parametrize("noise_px", [0.0, 0.5])
def test_square_marker_gives_ippe_squares_two_poses(noise_px):
    """Both poses of each of 100 seeded markers equal cv2 IPPE_SQUARE's two (the same set, best
    first), within 1e-6 rad and 1e-6 of the distance; noisy corners too (the same exact
    homography through four points)."""
    rng = np.random.default_rng(22)
    for px, _, _ in marker_scenes(rng, 100, noise_px):
        n, rvecs, tvecs, errs = cv2.solvePnPGeneric(CORNERS, px, K, None, flags=cv2.SOLVEPNP_IPPE_SQUARE)
        assert n == 2
        ours = posekit.solve_square_marker(px, SIDE, K)
        for p, rv, tv, e in zip(ours, rvecs, tvecs, errs.ravel()):
            assert rot_angle(p.R, cv2.Rodrigues(rv)[0]) < 1e-6
            assert np.linalg.norm(p.t - tv.ravel()) < 1e-6 * np.linalg.norm(tv)
            assert abs(p.rms_px / np.sqrt(2) - e) < 1e-6 + 1e-6 * e


def test_square_marker_refined_is_the_least_squares_pose():
    """refine=True: each pose moves to its branch's minimum, whose error is no larger."""
    rng = np.random.default_rng(5)
    for px, _, _ in marker_scenes(rng, 20, 0.5):
        raw = posekit.solve_square_marker(px, SIDE, K)
        ref = posekit.solve_square_marker(px, SIDE, K, refine=True)
        assert ref[0].rms_px <= raw[0].rms_px + 1e-12


def test_square_marker_bad_input():
    px, _, _ = next(marker_scenes(np.random.default_rng(1), 1))
    with pytest.raises(ValueError, match="4 corners"):
        posekit.solve_square_marker(px[:3], SIDE, K)
    with pytest.raises(ValueError, match="side"):
        posekit.solve_square_marker(px, 0.0, K)
    bad = px.copy()
    bad[1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        posekit.solve_square_marker(bad, SIDE, K)
    edge = np.array([[0.0, 0], [10, 0], [20, 0], [0, 10]]) + 300
    with pytest.raises(posekit.SolveError, match="collinear"):
        posekit.solve_square_marker(edge, SIDE, K)


def test_solve_pnp_generic_ippe_square_is_cv2s():
    rng = np.random.default_rng(3)
    for px, _, _ in marker_scenes(rng, 20, 0.3):
        a = cv2.solvePnPGeneric(CORNERS, px, K, None, flags=cv2.SOLVEPNP_IPPE_SQUARE)
        b = cv.solvePnPGeneric(CORNERS, px, K, None, flags=cv.SOLVEPNP_IPPE_SQUARE)
        assert a[0] == b[0] == 2 and b[3].shape == (2, 1)
        for k in range(2):
            assert rot_angle(cv2.Rodrigues(a[1][k])[0], cv2.Rodrigues(b[1][k])[0]) < 1e-6
            assert np.allclose(a[2][k], b[2][k], atol=1e-7)
        assert np.allclose(a[3], b[3], atol=1e-6)
    with pytest.raises(ValueError, match="corners"):
        cv.solvePnPGeneric(CORNERS[[1, 0, 2, 3]], px, K, None, flags=cv.SOLVEPNP_IPPE_SQUARE)


def test_solve_pnp_generic_p3p_finds_cv2s_solutions():
    """Four points: every pose cv2's P3P finds for the first three is among ours, with the same
    reprojection error over all four (cv2 5 takes no fewer than four here)."""
    rng = np.random.default_rng(8)
    for _ in range(30):
        X = rng.uniform(-1, 1, (4, 3))
        rvec, tvec = rng.normal(size=3) * 0.3, np.array([0, 0, 6.0])
        px, _ = cv2.projectPoints(X, rvec, tvec, K, None)
        px = px.reshape(-1, 2)
        n, rv, tv, e = cv2.solvePnPGeneric(X, px, K, None, flags=cv2.SOLVEPNP_P3P)
        m, rv2, tv2, err = cv.solvePnPGeneric(X, px, K, None, flags=cv.SOLVEPNP_P3P)
        assert m >= 1 and err.shape == (m, 1) and np.all(np.diff(err.ravel()) >= 0)
        for r, t, ei in zip(rv, tv, e.ravel()):
            assert any(rot_angle(cv2.Rodrigues(r)[0], cv2.Rodrigues(r2)[0]) < 1e-6 and np.allclose(t, t2, atol=1e-6)
                       and abs(ei - e2) < 1e-6 * (1 + ei) for r2, t2, e2 in zip(rv2, tv2, err.ravel())), (n, m)


def test_solve_pnp_generic_single_and_planar():
    rng = np.random.default_rng(9)
    X = rng.uniform(-1, 1, (20, 3))
    R = posekit.Rotation.from_rotvec([0.1, 0.2, 0.3]).as_matrix()
    px = posekit.Camera(800, 800, 320, 240).project(X @ R.T + [0, 0, 6])
    a = cv2.solvePnPGeneric(X, px, K, None, flags=cv2.SOLVEPNP_ITERATIVE)
    b = cv.solvePnPGeneric(X, px, K, None)
    assert a[0] == b[0] == 1
    assert rot_angle(cv2.Rodrigues(b[1][0])[0], R) < 1e-9 and b[3][0, 0] < 1e-9
    # A planar target: both branches, best first, refined (cv2's IPPE returns them unrefined).
    g = np.mgrid[0:4, 0:3].reshape(2, -1).T * 0.1
    P = np.c_[g, np.zeros(len(g))]
    px = posekit.Camera(800, 800, 320, 240).project(P @ R.T + [0, 0, 1.5])
    n, rv, tv, err = cv.solvePnPGeneric(P, px, K, None, flags=cv.SOLVEPNP_IPPE)
    c = cv2.solvePnPGeneric(P, px, K, None, flags=cv2.SOLVEPNP_IPPE)
    assert n == c[0] == 2 and err[0, 0] <= err[1, 0]
    assert rot_angle(cv2.Rodrigues(rv[0])[0], cv2.Rodrigues(c[1][0])[0]) < 1e-6
    poses = posekit.solve_pnp_generic(P, px, K)
    assert len(poses) == 2 and rot_angle(poses[0].R, R) < 1e-9
    # No pose: zero candidates, as cv2.
    assert cv.solvePnPGeneric(np.zeros((6, 3)), np.zeros((6, 2)), K, None)[0] == 0


def sweep(k, frames=40, a=0.4):
    y = -a + 2 * a * k / (frames - 1)
    return posekit.Pose(posekit.Rotation.from_rotvec([0.3, y, 0.0]).as_matrix(), [0.01, -0.005, 0.5])


def test_tracker_follows_a_marker_and_reports_each_frame():
    cam = posekit.Camera(800, 800, 320, 240)
    tracker = posekit.Tracker(cam)
    rng = np.random.default_rng(4)
    statuses = []
    for k in range(40):
        truth = sweep(k)
        r = tracker.update(CORNERS, cam.project(truth.transform(CORNERS)) + rng.normal(size=(4, 2)) * 0.3)
        statuses.append(r.status)
        assert rot_angle(r.pose.R, truth.R) < np.radians(10)
        assert r.branch in ("single", "continued", "switched") and isinstance(r.ambiguous, bool)
        assert r.alternative is None or isinstance(r.alternative, posekit.Pose)
        assert r.rms_px < 2
    assert statuses[0] == "started" and set(statuses[1:]) == {"tracked"}
    lost = tracker.update(None, None)
    assert lost.status == "lost" and lost.rms_px == np.inf and lost.alternative is None
    assert lost.inliers == 0
    assert tracker.update(np.zeros((0, 3)), np.zeros((0, 2))).status == "lost"
    assert tracker.predict() is not None and tracker.pose is not None
    tracker.reset()
    assert tracker.pose is None and tracker.predict() is None


def test_tracker_reports_ransacs_consensus_for_a_reacquired_frame():
    """A board's frame with one corner 75 px off is reacquired by RANSAC: its pose rests on the
    53 other corners, and `inliers` says so (every correspondence for the tracked frames)."""
    cam = posekit.Camera(800, 800, 320, 240)
    board = np.array([[0.025 * (i % 9) - 0.1, 0.025 * (i // 9) - 0.06, 0.0] for i in range(54)])
    tracker = posekit.Tracker(cam)
    rng = np.random.default_rng(5)
    for k in range(6):
        truth = sweep(k)
        px = cam.project(truth.transform(board)) + rng.normal(size=(54, 2)) * 0.3
        if k == 3:
            px[17] += [60.0, -45.0]
        r = tracker.update(board, px)
        assert r.status == ("started" if k == 0 else "reacquired" if k == 3 else "tracked"), k
        assert r.inliers == (53 if k == 3 else 54), k
        assert rot_angle(r.pose.R, truth.R) < np.radians(0.5)


def test_tracker_pickles_mid_track():
    """A tracker pickled mid-track (velocity, smoothing filter, branch evidence) continues
    exactly as the original."""
    cam = posekit.Camera(800, 800, 320, 240)
    a = posekit.Tracker(cam, smoothing=True)
    rng = np.random.default_rng(6)
    frames = [cam.project(sweep(k).transform(CORNERS)) + rng.normal(size=(4, 2)) * 0.5 for k in range(20)]
    for px in frames[:10]:
        a.update(CORNERS, px)
    b = pickle.loads(pickle.dumps(a))
    assert b.options == a.options
    for px in frames[10:]:
        ra, rb = a.update(CORNERS, px), b.update(CORNERS, px)
        assert np.array_equal(ra.pose.matrix, rb.pose.matrix) and ra.status == rb.status
    fresh = pickle.loads(pickle.dumps(posekit.Tracker(cam)))
    assert fresh.pose is None


def test_tracker_options_come_from_the_core():
    cam = posekit.Camera(800, 800, 320, 240)
    d = posekit.TRACKER_DEFAULTS
    assert posekit.Tracker(cam).options == d
    assert d["motion"] == "velocity" and d["smoothing"] is None and d["lost_rms_px"] > 0
    t = posekit.Tracker(cam, motion="constant", smoothing={"beta": 1.0}, lost_rms_px=3.0)
    o = t.options
    assert o["motion"] == "constant" and o["lost_rms_px"] == 3.0
    assert o["smoothing"] == {**d["one_euro"], "beta": 1.0}
    assert posekit.Tracker(cam, smoothing="one-euro").options["smoothing"] == d["one_euro"]


@pytest.mark.parametrize("kwargs, match", [
    ({"motion": "fast"}, "motion"),
    ({"smoothing": "kalman"}, "smoothing"),
    ({"smoothing": {"gamma": 1.0}}, "gamma"),
    ({"smoothing": {"min_cutoff": 0.9}}, "min_cutoff"),
    ({"lost_rms_px": -1.0}, "lost_rms_px"),
    ({"noise_px": float("nan")}, "noise_px"),
])
def test_tracker_bad_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        posekit.Tracker(posekit.Camera(800, 800, 320, 240), **kwargs)


def test_tracker_bad_frames():
    cam = posekit.Camera(800, 800, 320, 240)
    t = posekit.Tracker(cam)
    with pytest.raises(ValueError, match="both or neither"):
        t.update(CORNERS, None)
    with pytest.raises(ValueError, match="points2d"):
        t.update(CORNERS, np.zeros((3, 2)))
    bad = cam.project(sweep(3).transform(CORNERS))
    bad[0, 0] = np.inf
    with pytest.raises(ValueError, match="NaN or infinite"):
        t.update(CORNERS, bad)
