"""scipy's RotationSpline tests (scipy/spatial/transform/tests/test_rotation_spline.py, scipy
1.17), ported to posekit.RotationSpline with the upstream tolerances, the live scipy alongside.
The tests of scipy's private helpers (_angular_rate_to_rotvec_dot_matrix, the banded matrix)
have their counterparts in pose-core (rotation::spline's unit tests, right_jacobian's)."""

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation as SR
from scipy.spatial.transform import RotationSpline as SSpline

from posekit import Rotation, RotationSpline


def test_spline_2_rotations():
    times = [0, 10]
    rotations = Rotation.from_euler("xyz", [[0, 0, 0], [10, -20, 30]], degrees=True)
    spline = RotationSpline(times, rotations)
    rv = (rotations[0].inv() * rotations[1]).as_rotvec()
    rate = rv / (times[1] - times[0])
    times_check = np.array([-1, 5, 12])
    dt = times_check - times[0]
    rv_ref = rate * dt[:, None]
    assert_allclose(spline(times_check).as_rotvec(), rv_ref)
    assert_allclose(spline(times_check, 1), np.resize(rate, (3, 3)))
    assert_allclose(spline(times_check, 2), 0, atol=1e-16)


def test_constant_attitude():
    times = np.arange(10)
    rotations = Rotation.from_rotvec(np.ones((10, 3)))
    spline = RotationSpline(times, rotations)
    times_check = np.linspace(-1, 11)
    assert_allclose(spline(times_check).as_rotvec(), 1, rtol=1e-15)
    assert_allclose(spline(times_check, 1), 0, atol=1e-17)
    assert_allclose(spline(times_check, 2), 0, atol=1e-17)
    assert_allclose(spline(5.5).as_rotvec(), 1, rtol=1e-15)
    assert_allclose(spline(5.5, 1), 0, atol=1e-17)
    assert_allclose(spline(5.5, 2), 0, atol=1e-17)


def test_spline_properties():
    times = np.array([0, 5, 15, 27])
    angles = [[-5, 10, 27], [3, 5, 38], [-12, 10, 25], [-15, 20, 11]]
    rotations = Rotation.from_euler("xyz", angles, degrees=True)
    spline = RotationSpline(times, rotations)
    assert_allclose(spline(times).as_euler("xyz", degrees=True), angles)
    assert_allclose(spline(0).as_euler("xyz", degrees=True), angles[0])
    h = 1e-8
    rv0 = spline(times).as_rotvec()
    rvm = spline(times - h).as_rotvec()
    rvp = spline(times + h).as_rotvec()
    assert_allclose(rv0, 0.5 * (rvp + rvm), rtol=1.5e-15)
    r0 = spline(times, 1)
    rm = spline(times - h, 1)
    rp = spline(times + h, 1)
    assert_allclose(r0, 0.5 * (rm + rp), rtol=1e-14)
    a0 = spline(times, 2)
    am = spline(times - h, 2)
    ap = spline(times + h, 2)
    assert_allclose(a0, am, rtol=1e-7)
    assert_allclose(a0, ap, rtol=1e-7)


def test_error_handling():
    with pytest.raises(ValueError):
        RotationSpline([1.0], Rotation.random(seed=0))
    r = Rotation.random(10, seed=0)
    t = np.arange(10).reshape(5, 2)
    with pytest.raises(ValueError):
        RotationSpline(t, r)
    t = np.arange(9)
    with pytest.raises(ValueError):
        RotationSpline(t, r)
    t = np.arange(10)
    t[5] = 0
    with pytest.raises(ValueError):
        RotationSpline(t, r)
    t = np.arange(10)
    s = RotationSpline(t, r)
    with pytest.raises(ValueError):
        s(10, -1)
    with pytest.raises(ValueError):
        s(np.arange(10).reshape(5, 2))


@pytest.mark.parametrize("n", [2, 3, 7, 20])
def test_matches_scipy_on_random_keys(n):
    # Not upstream: the same spline as scipy's, at and between non-uniform keys and beyond them
    # (keys a random walk, steps of about 0.7 rad).
    rng = np.random.default_rng(n)
    times = np.cumsum(rng.uniform(0.1, 2.0, n))
    steps = SR.from_rotvec(rng.normal(size=(n, 3)) * 0.4).as_matrix()
    mats = [steps[0]]
    for s in steps[1:]:
        mats.append(mats[-1] @ s)
    keys = SR.from_matrix(np.array(mats))
    ours = RotationSpline(times, Rotation.from_quat(keys.as_quat()))
    theirs = SSpline(times, keys)
    t = np.linspace(times[0] - 1, times[-1] + 1, 301)
    assert_allclose(ours(t).as_matrix(), theirs(t).as_matrix(), atol=1e-12)
    assert_allclose(ours(t, 1), theirs(t, 1), atol=1e-10)
    assert_allclose(ours(t, 2), theirs(t, 2), atol=1e-9)


def test_diverging_rates_raise():
    # Deliberate difference: keys nearly half a turn apart 0.11 s apart make the rates' fixed
    # point diverge; scipy returns rates of about 1e28 rad/s, posekit raises SolveError.
    import posekit

    k = SR.random(20, rng=20)[13:19]
    times = np.cumsum(np.random.default_rng(20).uniform(0.1, 2.0, 20))[13:19]
    assert np.abs(SSpline(times, k)(times, 1)).max() > 1e10
    with pytest.raises(posekit.SolveError, match="did not converge"):
        RotationSpline(times, Rotation.from_quat(k.as_quat()))
