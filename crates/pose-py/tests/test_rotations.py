"""posekit.Rotation and the Lie maps against scipy.spatial.transform.Rotation, for uniformly
random rotations (scipy's own sampler), near-identity and near-pi angles."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR

import posekit

SEQS = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"]
SEQS = SEQS + [s.upper() for s in SEQS]


def cases():
    r = list(SR.random(200, random_state=1))
    # near the identity and near pi, where the log map and the small-angle branches live
    for a in [1e-12, 1e-8, 1e-4, np.pi - 1e-4, np.pi - 1e-8, np.pi]:
        r.append(SR.from_rotvec(a * np.array([0.6, -0.8, 0.0])))
    return r


def qsign(q):
    return q if q[3] >= 0 else -q


def test_quaternion_both_orders_and_matrix():
    for s in cases():
        m = s.as_matrix()
        r = posekit.Rotation.from_matrix(m)
        assert np.allclose(qsign(r.as_quat()), qsign(s.as_quat()), atol=1e-12)
        assert np.allclose(r.as_quat(scalar_first=True), np.roll(r.as_quat(), 1), atol=0)
        q = s.as_quat()
        assert np.allclose(posekit.Rotation.from_quat(q).as_matrix(), m, atol=1e-12)
        assert np.allclose(posekit.Rotation.from_quat(np.roll(q, 1), scalar_first=True).as_matrix(), m, atol=1e-12)


def test_rotvec_and_lie_maps():
    for s in cases():
        v = s.as_rotvec()
        r = posekit.Rotation.from_rotvec(v)
        assert np.allclose(r.as_matrix(), s.as_matrix(), atol=1e-12)
        assert np.allclose(posekit.so3_exp(v), s.as_matrix(), atol=1e-12)
        w = posekit.so3_log(s.as_matrix())
        if np.linalg.norm(v) < np.pi - 1e-6:
            assert np.allclose(w, v, atol=1e-10)
        else:  # at pi, v and -v are the same rotation
            assert np.allclose(posekit.so3_exp(w), s.as_matrix(), atol=1e-10)
        assert np.allclose(r.as_rotvec(degrees=True), np.degrees(r.as_rotvec()))


@pytest.mark.parametrize("seq", SEQS)
def test_euler_against_scipy(seq):
    for s in cases()[:200]:
        a = s.as_euler(seq)
        r = posekit.Rotation.from_euler(seq, a)
        assert np.allclose(r.as_matrix(), s.as_matrix(), atol=1e-12)
        ours = r.as_euler(seq)
        assert np.allclose(posekit.Rotation.from_euler(seq, ours).as_matrix(), s.as_matrix(), atol=1e-10)
        assert np.allclose(ours, a, atol=1e-8), (seq, ours, a)  # scipy's solution
        a0, a1, lock = r.as_euler_all(seq)
        assert np.allclose(posekit.Rotation.from_euler(seq, a1).as_matrix(), s.as_matrix(), atol=1e-10)
        assert not lock
    # degrees, and the gimbal lock flag at the middle angle's singular value
    mid = 0.0 if seq[0].lower() == seq[2].lower() else 90.0
    r = posekit.Rotation.from_euler(seq, [10, mid, 20], degrees=True)
    assert r.as_euler_all(seq, degrees=True)[2]
    assert np.allclose(posekit.Rotation.from_euler(seq, r.as_euler(seq, degrees=True), degrees=True).as_matrix(), r.as_matrix(), atol=1e-9)


def test_apply_mul_inv_slerp_against_scipy():
    rng = np.random.default_rng(2)
    a, b = SR.random(2, random_state=3)
    A, B = posekit.Rotation.from_quat(a.as_quat()), posekit.Rotation.from_quat(b.as_quat())
    v = rng.normal(size=(10, 3))
    assert np.allclose(A.apply(v), a.apply(v), atol=1e-12)
    assert np.allclose(A.apply(v[0]), a.apply(v[0]), atol=1e-12)
    assert np.allclose((A * B).as_matrix(), (a * b).as_matrix(), atol=1e-12)
    assert np.allclose(A.inv().as_matrix(), a.inv().as_matrix(), atol=1e-12)
    assert np.isclose(A.magnitude(), a.magnitude())
    from scipy.spatial.transform import Slerp
    sl = Slerp([0, 1], SR.concatenate([a, b]))
    for t in [0.0, 0.25, 0.5, 0.9, 1.0]:
        assert np.allclose(A.slerp(B, t).as_matrix(), sl([t]).as_matrix()[0], atol=1e-12)


def test_axis_angle_and_spherical():
    for s in cases()[:50]:
        r = posekit.Rotation.from_matrix(s.as_matrix())
        axis, angle = r.as_axis_angle()
        assert np.isclose(angle, s.magnitude())
        assert np.allclose(posekit.Rotation.from_axis_angle(axis, angle).as_matrix(), s.as_matrix(), atol=1e-12)
        th, eta, phi = r.as_spherical()
        assert np.allclose(posekit.Rotation.from_spherical(th, eta, phi).as_matrix(), s.as_matrix(), atol=1e-10)


def test_se3_exp_log_round_trip_and_composition():
    rng = np.random.default_rng(4)
    for _ in range(100):
        xi = np.r_[rng.normal(size=3), SR.random(random_state=rng.integers(1 << 30)).as_rotvec() * 0.99]
        T = posekit.se3_exp(xi)
        assert np.allclose(T[:3, :3], posekit.so3_exp(xi[3:]), atol=1e-12)
        assert np.allclose(posekit.se3_log(T), xi, atol=1e-9)
    # pure translation: exp([v; 0]) = [I v]
    assert np.allclose(posekit.se3_exp([1, 2, 3, 0, 0, 0])[:3, 3], [1, 2, 3])
