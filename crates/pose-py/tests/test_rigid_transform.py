"""posekit.RigidTransform against scipy's (issue 22) on seeded random stacks: every constructor
and conversion, apply, inv, composition, powers (the screw motion), indexing, pickling, and the
errors. Tolerances: 1e-12 on matrices and vectors of unit scale (a few roundings of one
composition or one exp/log), the same bound scipy's own suite uses for these round trips.
"""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import RigidTransform as SciRT
from scipy.spatial.transform import Rotation as SciRot

import posekit

TOL = 1e-12


def stack(rng, n):
    rv = rng.normal(size=(n, 3))
    rv *= (rng.uniform(0, 3.0, n) / np.linalg.norm(rv, axis=1))[:, None]
    t = rng.normal(size=(n, 3)) * 2
    return rv, t


def both(rng, n):
    rv, t = stack(rng, n)
    ours = posekit.RigidTransform.from_components(t, posekit.Rotation.from_rotvec(rv))
    theirs = SciRT.from_components(t, SciRot.from_rotvec(rv))
    return ours, theirs


def test_constructors_and_conversions_match_scipy():
    rng = np.random.default_rng(1)
    ours, theirs = both(rng, 20)
    assert np.allclose(ours.as_matrix(), theirs.as_matrix(), atol=TOL)
    m = theirs.as_matrix()
    assert np.allclose(posekit.RigidTransform.from_matrix(m).as_matrix(), m, atol=TOL)
    e = theirs.as_exp_coords()
    assert np.allclose(ours.as_exp_coords(), e, atol=1e-10)
    assert np.allclose(posekit.RigidTransform.from_exp_coords(e).as_matrix(), SciRT.from_exp_coords(e).as_matrix(), atol=1e-10)
    t, r = ours.as_components()
    t2, r2 = theirs.as_components()
    assert np.allclose(t, t2, atol=TOL) and np.allclose(r.as_matrix(), r2.as_matrix(), atol=TOL)
    assert np.allclose(ours.translation, theirs.translation, atol=TOL)
    assert np.allclose(ours.rotation.as_matrix(), theirs.rotation.as_matrix(), atol=TOL)
    # A scipy Rotation is taken too.
    a = posekit.RigidTransform.from_rotation(SciRot.from_rotvec([0.1, 0.2, 0.3]))
    assert a.single and np.allclose(a.as_matrix(), SciRT.from_rotation(SciRot.from_rotvec([0.1, 0.2, 0.3])).as_matrix())
    assert np.allclose(posekit.RigidTransform.identity(3).as_matrix(), SciRT.identity(3).as_matrix())
    assert posekit.RigidTransform.identity().single and not posekit.RigidTransform.identity(1).single


def test_from_matrix_orthonormalizes_as_scipy():
    rng = np.random.default_rng(2)
    _, theirs = both(rng, 5)
    m = theirs.as_matrix()
    m[:, :3, :3] += rng.normal(size=(5, 3, 3)) * 1e-3
    assert np.allclose(posekit.RigidTransform.from_matrix(m).as_matrix(), SciRT.from_matrix(m).as_matrix(), atol=1e-9)


def test_apply_inv_mul_pow_match_scipy():
    rng = np.random.default_rng(3)
    a, sa = both(rng, 10)
    b, sb = both(rng, 10)
    v = rng.normal(size=(10, 3))
    assert np.allclose(a.apply(v), sa.apply(v), atol=TOL)
    assert np.allclose(a.apply(v, inverse=True), sa.apply(v, inverse=True), atol=1e-11)
    assert np.allclose(a[3].apply(v), sa[3].apply(v), atol=TOL)
    assert np.allclose(a.apply(v[0]), sa.apply(v[0]), atol=TOL)
    assert np.allclose(a.inv().as_matrix(), sa.inv().as_matrix(), atol=1e-11)
    assert np.allclose((a * b).as_matrix(), (sa * sb).as_matrix(), atol=TOL)
    assert np.allclose((a[0] * b).as_matrix(), (sa[0] * sb).as_matrix(), atol=TOL)
    for p in [0.0, 0.5, 1.0, -1.0, 2.0, 0.25]:
        assert np.allclose((a ** p).as_matrix(), (sa ** p).as_matrix(), atol=1e-10), p


def test_screw_interpolation_between_two_poses():
    """(b a^-1)^s a runs from a (s = 0) to b (s = 1) along the screw motion; halfway twice is b."""
    rng = np.random.default_rng(4)
    a, _ = both(rng, 1)
    b, _ = both(rng, 1)
    a, b = a[0], b[0]
    d = b * a.inv()
    assert np.allclose(((d ** 0.0) * a).as_matrix(), a.as_matrix(), atol=TOL)
    assert np.allclose(((d ** 1.0) * a).as_matrix(), b.as_matrix(), atol=1e-10)
    half = d ** 0.5
    assert np.allclose((half * half * a).as_matrix(), b.as_matrix(), atol=1e-10)


def test_indexing_len_concatenate_pickle():
    rng = np.random.default_rng(5)
    a, sa = both(rng, 6)
    assert len(a) == 6 and a[1:4].as_matrix().shape == (3, 4, 4)
    assert np.allclose(a[::-2].as_matrix(), sa[::-2].as_matrix(), atol=TOL)
    assert np.allclose(a[[0, 5]].as_matrix(), sa[[0, 5]].as_matrix(), atol=TOL)
    assert a[-1].single
    c = posekit.RigidTransform.concatenate([a[0], a[1:]])
    assert np.allclose(c.as_matrix(), a.as_matrix())
    assert np.array_equal(pickle.loads(pickle.dumps(a)).as_matrix(), a.as_matrix())
    with pytest.raises(IndexError):
        a[6]
    with pytest.raises(TypeError):
        len(a[0])
    with pytest.raises(TypeError):
        a[0][0]


def test_a_pose_converts():
    p = posekit.Pose(posekit.Rotation.from_rotvec([0.1, 0.2, 0.3]).as_matrix(), [1, 2, 3])
    T = posekit.RigidTransform.from_pose(p)
    assert np.allclose(T.as_matrix(), p.matrix)
    X = np.random.default_rng(6).normal(size=(5, 3))
    assert np.allclose(T.apply(X), p.transform(X))


@pytest.mark.parametrize("call, match", [
    (lambda: posekit.RigidTransform.from_matrix(np.ones((4, 4))), "last row"),
    (lambda: posekit.RigidTransform.from_matrix(np.eye(3)), "matrix"),
    (lambda: posekit.RigidTransform.from_translation([1, 2]), "translation"),
    (lambda: posekit.RigidTransform.from_exp_coords([0, 0, 0, 1, 2, np.nan]), "NaN"),
    (lambda: posekit.RigidTransform.identity(3).apply(np.zeros((2, 3))), "vector"),
    (lambda: posekit.RigidTransform.identity(3) * posekit.RigidTransform.identity(2), "equal numbers"),
    (lambda: posekit.RigidTransform.identity() ** float("inf"), "finite"),
    (lambda: posekit.RigidTransform.from_rotation(5), "rotation"),
])
def test_errors(call, match):
    with pytest.raises(ValueError, match=match):
        call()
