"""scipy's own Rotation tests (scipy/spatial/transform/tests/test_rotation.py, scipy 1.17),
ported to posekit.Rotation: each test is named after the upstream test it comes from and keeps
its tolerances; where possible it also runs the live scipy on the same input.

Deliberate differences, asserted here as posekit documents them (README, stubs):
* from_quat refuses quaternions whose norm is far from 1 and from_matrix matrices that are not
  rotations (silent normalisation hides bugs); the upstream cases are normalised first, or go
  through ``project_matrix``, which takes the nearest rotation as scipy's from_matrix does.
* Stacks are one-dimensional (N rotations); scipy's N-d batches are not ported.
* Empty stacks are refused (scipy allows zero rotations).
* ``random`` draws from posekit's seeded generator, not numpy's.
"""

import math
import pickle
import warnings
from itertools import permutations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_equal
from scipy.spatial.transform import Rotation as SR
from scipy.spatial.transform import Slerp as SSlerp

import posekit
from posekit import Rotation, Slerp


def unit(q):
    q = np.asarray(q, float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def test_generic_quat_matrix():
    # posekit: non-unit quaternions are refused; normalised, the same result.
    x = np.array([[3.0, 4, 0, 0], [5, 12, 0, 0]])
    with pytest.raises(ValueError, match="normalize"):
        Rotation.from_quat(x)
    assert_allclose(Rotation.from_quat(unit(x)).as_quat(), x / [[5.0], [13.0]])


def test_from_single_nd_quaternion():
    q = unit([0.0, 0, 1, 1])
    r = Rotation.from_quat(q)
    assert r.single and r.as_quat().shape == (4,)
    r = Rotation.from_quat(q[None])
    assert not r.single and r.as_quat().shape == (1, 4)


def test_from_quat_scalar_first():
    rng = np.random.RandomState(0)
    r = Rotation.from_quat([1, 0, 0, 0], scalar_first=True)
    assert_allclose(r.as_matrix(), np.eye(3), rtol=1e-15, atol=1e-16)
    r = Rotation.from_quat(np.tile([1, 0, 0, 0], (10, 1)), scalar_first=True)
    assert_allclose(r.as_matrix(), np.tile(np.eye(3), (10, 1, 1)), rtol=1e-15, atol=1e-16)
    q = rng.randn(100, 4)
    q /= np.linalg.norm(q, axis=1)[:, None]
    for qi in q:
        r = Rotation.from_quat(qi, scalar_first=True)
        assert_allclose(np.roll(r.as_quat(), 1), qi, rtol=1e-15)
    r = Rotation.from_quat(q, scalar_first=True)
    assert_allclose(np.roll(r.as_quat(), 1, axis=1), q, rtol=1e-15)


def test_from_quat_array_like():
    r_expected = Rotation.random(seed=123)
    r = Rotation.from_quat(r_expected.as_quat().tolist())
    assert r_expected.approx_equal(r, atol=1e-12)
    r_expected = Rotation.random(3, seed=123)
    r = Rotation.from_quat(r_expected.as_quat().tolist())
    assert np.all(r_expected.approx_equal(r, atol=1e-12))


def test_from_quat_int_dtype():
    r = Rotation.from_quat(np.array([1, 0, 0, 0]))
    assert r.as_quat().dtype == np.float64


def test_quat_canonical():
    for q in ([0.0, 0, 0, -1], [-1.0, 0, 0, 0], [0.0, -1, 0, 0], [0.0, 0, -1, 0]):
        q = np.array(q)
        assert_allclose(Rotation.from_quat(q).as_quat(canonical=True), -q)
        assert_allclose(Rotation.from_quat(q).as_quat(canonical=True), SR.from_quat(q).as_quat(canonical=True))
    for q in ([0.0, -0.1, 0, 0.9], [0.0, 0.0, -0.1, 0.9]):
        q = unit(q)
        assert_allclose(Rotation.from_quat(q).as_quat(canonical=True), q)


def test_as_quat_scalar_first():
    rng = np.random.RandomState(0)
    r = Rotation.from_euler("xyz", np.zeros(3))
    assert_allclose(r.as_quat(scalar_first=True), [1.0, 0, 0, 0], rtol=1e-15, atol=1e-16)
    r = Rotation.from_euler("xyz", np.zeros((10, 3)))
    assert_allclose(r.as_quat(scalar_first=True), np.tile([1.0, 0, 0, 0], (10, 1)), rtol=1e-15, atol=1e-16)
    q = rng.randn(100, 4)
    q /= np.linalg.norm(q, axis=1)[:, None]
    for qi in q:
        r = Rotation.from_quat(qi)
        assert_allclose(r.as_quat(scalar_first=True), np.roll(qi, 1), rtol=1e-15)
        assert_allclose(r.as_quat(canonical=True, scalar_first=True), np.roll(r.as_quat(canonical=True), 1),
                        rtol=1e-15)
    r = Rotation.from_quat(q)
    assert_allclose(r.as_quat(scalar_first=True), np.roll(q, 1, axis=1), rtol=1e-15)


def test_from_square_quat_matrix():
    x = np.array([[3.0, 0, 0, 4], [5, 0, 12, 0], [0, 0, 0, 1], [-1, -1, -1, 1], [0, 0, 0, -1], [-1, -1, -1, -1]])
    expected = x / np.array([[5.0], [13], [1], [2], [1], [2]])
    assert_allclose(Rotation.from_quat(unit(x)).as_quat(), expected)


def test_quat_double_to_canonical_single_cover():
    x = np.array([[-1.0, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0], [0, 0, 0, -1], [-1, -1, -1, -1]])
    expected = np.abs(x) / np.linalg.norm(x, axis=1)[:, None]
    assert_allclose(Rotation.from_quat(unit(x)).as_quat(canonical=True), expected)


def test_quat_double_cover():
    q = np.array([0.0, 0, 0, -1])
    r = Rotation.from_quat(q)
    assert_equal(q, r.as_quat(canonical=False))
    q = np.array([1.0, 0, 0, 1]) / math.sqrt(2)
    r = Rotation.from_quat(q)
    r3 = r * r * r
    assert_allclose(r.as_quat(canonical=False) * math.sqrt(2), [1.0, 0, 0, 1])
    assert_allclose(r.inv().as_quat(canonical=False) * math.sqrt(2), [-1.0, 0, 0, 1])
    assert_allclose(r3.as_quat(canonical=False) * math.sqrt(2), [1.0, 0, 0, -1])
    assert_allclose(r3.inv().as_quat(canonical=False) * math.sqrt(2), [-1.0, 0, 0, -1])
    assert_allclose((r * r.inv()).as_quat(canonical=False), [0.0, 0, 0, 1], atol=2e-16)
    assert_allclose((r3 * r3.inv()).as_quat(canonical=False), [0.0, 0, 0, 1], atol=2e-16)
    assert_allclose((r * r3).as_quat(canonical=False), [0.0, 0, 0, -1], atol=2e-16)
    assert_allclose((r.inv() * r3.inv()).as_quat(canonical=False), [0.0, 0, 0, -1], atol=2e-16)


def test_from_quat_wrong_shape():
    with pytest.raises(ValueError, match="quat: expected 4 values"):
        Rotation.from_quat(np.zeros(5))
    with pytest.raises(ValueError, match="quat: expected 4 values"):
        Rotation.from_quat(np.zeros((1, 5)))


def test_zero_norms_from_quat():
    with pytest.raises(ValueError):
        Rotation.from_quat(np.array([[3, 4, 0, 0], [0, 0, 0, 0], [5, 0, 12, 0]]) / 5.0)


def test_as_matrix_single_nd_quaternion():
    mat = Rotation.from_quat(unit([0, 0, 1, 1])).as_matrix()
    assert_allclose(mat, [[0.0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-16)
    assert_allclose(mat, SR.from_quat([0, 0, 1, 1]).as_matrix(), atol=1e-16)


def test_as_matrix_from_square_input():
    quats = unit([[0, 0, 1, 1], [0, 1, 0, 1], [0, 0, 0, 1], [0, 0, 0, -1]])
    mat = Rotation.from_quat(quats).as_matrix()
    assert_equal(mat.shape, (4, 3, 3))
    assert_allclose(mat[0], [[0.0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-16)
    assert_allclose(mat[1], [[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=1e-16)
    assert_allclose(mat[2], np.eye(3))
    assert_allclose(mat[3], np.eye(3))


def test_as_matrix_from_generic_input():
    quats = unit([[0, 0, 1, 1], [0, 1, 0, 1], [1, 2, 3, 4]])
    mat = Rotation.from_quat(quats).as_matrix()
    assert_equal(mat.shape, (3, 3, 3))
    assert_allclose(mat[0], [[0.0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-16)
    assert_allclose(mat[1], [[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=1e-16)
    assert_allclose(mat[2], np.array([[0.4, -2, 2.2], [2.8, 1, 0.4], [-1, 2, 2]]) / 3)


def test_from_single_nd_matrix():
    mat = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    assert_allclose(Rotation.from_matrix(mat).as_quat(), [0.5, 0.5, 0.5, 0.5])
    assert_allclose(Rotation.from_matrix(mat[None]).as_quat(), [[0.5, 0.5, 0.5, 0.5]])


def test_from_matrix_calculation():
    expected_quat = np.array([1.0, 1, 6, 1]) / math.sqrt(39)
    mat = np.array([[-0.8974359, -0.2564103, 0.3589744], [0.3589744, -0.8974359, 0.2564103],
                    [0.2564103, 0.3589744, 0.8974359]])
    # The matrix is printed to 7 digits: a rotation to 1e-7, within from_matrix's tolerance.
    assert_allclose(Rotation.from_matrix(mat).as_quat(), expected_quat, atol=1e-8)
    assert_allclose(Rotation.from_matrix(mat[None]).as_quat(), expected_quat[None], atol=1e-8)


def test_matrix_calculation_pipeline():
    from scipy.stats import special_ortho_group

    mat = special_ortho_group.rvs(3, size=10, random_state=0)
    assert_allclose(Rotation.from_matrix(mat).as_matrix(), mat)


def test_from_matrix_ortho_output():
    # scipy's from_matrix orthogonalises any matrix; posekit's project_matrix does.
    rnd = np.random.RandomState(0)
    mat = rnd.random_sample((100, 3, 3))
    mat[np.linalg.det(mat) < 0] *= -1
    with pytest.raises(ValueError, match="project"):
        Rotation.from_matrix(mat)
    ortho = Rotation.project_matrix(mat).as_matrix()
    assert_allclose(ortho @ np.transpose(ortho, (0, 2, 1)), np.tile(np.eye(3), (100, 1, 1)), atol=1e-12)
    assert_allclose(ortho, SR.from_matrix(mat).as_matrix(), atol=1e-12)


def test_from_matrix_normalize():
    mat = np.array([[1, 1, 0], [0, 1, 0], [0, 0, 1]])
    expected = [[0.894427, 0.447214, 0.0], [-0.447214, 0.894427, 0.0], [0.0, 0.0, 1.0]]
    assert_allclose(Rotation.project_matrix(mat).as_matrix(), expected, atol=1e-6)
    mat = np.array([[0, -0.5, 0], [0.5, 0, 0], [0, 0, 0.5]])
    expected = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    assert_allclose(Rotation.project_matrix(mat).as_matrix(), expected, atol=1e-6)
    mat = np.stack([mat, np.eye(3)])
    assert_allclose(Rotation.project_matrix(mat).as_matrix(), np.stack([expected, np.eye(3)]), atol=1e-6)


def test_from_matrix_non_positive_determinant():
    mat = np.eye(3)
    mat[0, 0] = 0
    with pytest.raises(ValueError):
        Rotation.from_matrix(mat)
    mat[0, 0] = -1
    with pytest.raises(ValueError, match="det = -1"):
        Rotation.from_matrix(mat)


def test_from_matrix_array_like():
    r_expected = Rotation.random(seed=123)
    r = Rotation.from_matrix(r_expected.as_matrix().tolist())
    assert r_expected.approx_equal(r, atol=1e-12)
    r_expected = Rotation.random(3, seed=123)
    r = Rotation.from_matrix(r_expected.as_matrix().tolist())
    assert np.all(r_expected.approx_equal(r, atol=1e-12))


def test_from_nd_single_rotvec():
    assert_allclose(Rotation.from_rotvec([1, 0, 0]).as_quat(), [0.4794255, 0, 0, 0.8775826], atol=1e-7)
    assert_allclose(Rotation.from_rotvec([[1, 0, 0]]).as_quat(), [[0.4794255, 0, 0, 0.8775826]], atol=1e-7)


def test_from_generic_rotvec():
    rotvec = np.array([[1, 2, 2], [1, -1, 0.5], [0, 0, 0]])
    expected = [[0.3324983, 0.6649967, 0.6649967, 0.0707372], [0.4544258, -0.4544258, 0.2272129, 0.7316889],
                [0, 0, 0, 1]]
    assert_allclose(Rotation.from_rotvec(rotvec).as_quat(), expected, atol=1e-7)


def test_from_rotvec_small_angle():
    rotvec = np.array([[5e-4 / math.sqrt(3), -5e-4 / math.sqrt(3), 5e-4 / math.sqrt(3)], [0.2, 0.3, 0.4], [0, 0, 0]])
    quat = Rotation.from_rotvec(rotvec).as_quat()
    assert_allclose(quat[0, 3], 1.0)
    assert_allclose(quat[0, :3], rotvec[0] * 0.5)
    assert_allclose(quat[1, 3], 0.9639685)
    assert_allclose(quat[1, :3], [0.09879603932153465, 0.14819405898230198, 0.19759207864306931])
    assert_equal(quat[2], [0.0, 0, 0, 1])


def test_degrees_from_rotvec():
    rotvec1 = np.array([1 / 3 ** (1 / 3)] * 3)
    assert_allclose(Rotation.from_rotvec(rotvec1, degrees=True).as_quat(),
                    Rotation.from_rotvec(rotvec1 / 180 * np.pi).as_quat())


def test_malformed_1d_from_rotvec():
    with pytest.raises(ValueError, match="rotvec: expected 3 values"):
        Rotation.from_rotvec([1, 2])


def test_as_generic_rotvec():
    quat = unit([[1, 2, -1, 0.5], [1, -1, 1, 0.0003], [0, 0, 0, 1]])
    rotvec = Rotation.from_quat(quat).as_rotvec()
    angle = np.linalg.norm(rotvec, axis=-1)
    assert_allclose(quat[:, 3], np.cos(angle / 2))
    assert_allclose(np.cross(rotvec, quat[:, :3]), np.zeros((3, 3)), atol=1e-15)


def test_as_rotvec_single_nd_input():
    actual = Rotation.from_quat(unit([1, 2, -3, 2])).as_rotvec()
    assert_allclose(actual, [0.5772381, 1.1544763, -1.7317144], rtol=1e-7)


def test_as_rotvec_degrees():
    rotvec = Rotation.from_matrix([[0, 0, 1], [1, 0, 0], [0, 1, 0]]).as_rotvec(degrees=True)
    assert_allclose(np.linalg.norm(rotvec), 120.0)
    assert_allclose(rotvec[0], rotvec[1])
    assert_allclose(rotvec[1], rotvec[2])


def test_rotvec_calc_pipeline():
    rotvec = np.array([[0, 0, 0], [1, -1, 2], [-3e-4, 3.5e-4, 7.5e-5]])
    assert_allclose(Rotation.from_rotvec(rotvec).as_rotvec(), rotvec)
    assert_allclose(Rotation.from_rotvec(rotvec, degrees=True).as_rotvec(degrees=True), rotvec)


def test_from_mrp_single_nd_input():
    assert_allclose(Rotation.from_mrp([0, 0, 1.0]).as_quat(), [0.0, 0, 1, 0], atol=1e-12)
    assert_allclose(Rotation.from_mrp([[0, 0, 1.0]]).as_quat(), [[0.0, 0, 1, 0]], atol=1e-12)


def test_from_mrp_array_like():
    r_expected = Rotation.random(seed=123)
    assert r_expected.approx_equal(Rotation.from_mrp(r_expected.as_mrp().tolist()), atol=1e-12)
    r_expected = Rotation.random(3, seed=123)
    assert np.all(r_expected.approx_equal(Rotation.from_mrp(r_expected.as_mrp().tolist()), atol=1e-12))


def test_from_generic_mrp():
    mrp = np.array([[1, 2, 2], [1, -1, 0.5], [0, 0, 0]])
    expected = [[0.2, 0.4, 0.4, -0.8], [0.61538462, -0.61538462, 0.30769231, -0.38461538], [0, 0, 0, 1]]
    assert_allclose(Rotation.from_mrp(mrp).as_quat(), expected)
    assert_allclose(Rotation.from_mrp(mrp).as_quat(), SR.from_mrp(mrp).as_quat(), atol=1e-15)


def test_malformed_nd_from_mrp():
    with pytest.raises(ValueError, match="mrp: expected 3 values"):
        Rotation.from_mrp(np.ones(2))


def test_as_generic_mrp():
    quat = unit([[1, 2, -1, 0.5], [1, -1, 1, 0.0003], [0, 0, 0, 1]])
    expected = [[0.33333333, 0.66666667, -0.33333333], [0.57725028, -0.57725028, 0.57725028], [0, 0, 0]]
    assert_allclose(Rotation.from_quat(quat).as_mrp(), expected)


def test_past_180_degree_rotation():
    assert_allclose(Rotation.from_euler("xyz", [270, 0, 0], degrees=True).as_mrp(), [-math.tan(np.pi / 2 / 4), 0.0, 0])


def test_as_mrp_single_nd_input():
    assert_allclose(Rotation.from_quat(unit([1, 2, -3, 2])).as_mrp(), [0.16018862, 0.32037724, -0.48056586])


def test_mrp_calc_pipeline():
    actual = np.array([[0, 0, 0], [1, -1, 2], [0.41421356, 0, 0], [0.1, 0.2, 0.1]])
    expected = [[0, 0, 0], [-0.16666667, 0.16666667, -0.33333333], [0.41421356, 0, 0], [0.1, 0.2, 0.1]]
    assert_allclose(Rotation.from_mrp(actual).as_mrp(), expected)


def test_from_euler_single_rotation():
    assert_allclose(Rotation.from_euler("z", 90, degrees=True).as_quat(), np.array([0.0, 0, 1, 1]) / math.sqrt(2))


def test_from_euler_input_validation():
    with pytest.raises(ValueError, match="angles: expected"):
        Rotation.from_euler("X", np.asarray([0, 90]))
    assert len(Rotation.from_euler("X", [[0], [90]])) == 2
    with pytest.raises(ValueError, match="angles: expected"):
        Rotation.from_euler("XYZ", [90])


def test_from_euler_nd_rotation():
    q = Rotation.from_euler("xyz", [[0, 0, 90]], degrees=True).as_quat()
    assert_allclose(q, [np.array([0.0, 0, 1, 1]) / math.sqrt(2)])


def test_single_intrinsic_extrinsic_rotation():
    assert_allclose(Rotation.from_euler("z", 90, degrees=True).as_matrix(),
                    Rotation.from_euler("Z", 90, degrees=True).as_matrix())


def test_from_euler_rotation_order():
    a = np.random.RandomState(0).randint(low=0, high=180, size=(6, 3))
    assert_allclose(Rotation.from_euler("xyz", a, degrees=True).as_quat(),
                    Rotation.from_euler("ZYX", a[:, ::-1], degrees=True).as_quat())


def test_from_euler_elementary_extrinsic_rotation():
    mat = Rotation.from_euler("zx", [90, 90], degrees=True).as_matrix()
    assert_allclose(mat, [[0.0, -1, 0], [0, 0, -1], [1, 0, 0]], atol=1e-12)


ANGLES = np.array([[30, 60, 45], [30, 60, 30], [45, 30, 60]])


@pytest.mark.parametrize("seq,atol", [("ZXY", 1e-7), ("ZXZ", 0), ("zxy", 0), ("zxz", 0)])
def test_from_euler_intrinsic_extrinsic_rotation_312_313(seq, atol):
    # Upstream test_from_euler_{intrinsic,extrinsic}_rotation_{312,313} hold printed 7-8 digit
    # matrices; the live scipy gives them to every digit.
    ours = Rotation.from_euler(seq, ANGLES, degrees=True).as_matrix()
    assert_allclose(ours, SR.from_euler(seq, ANGLES, degrees=True).as_matrix(), atol=1e-15)


def test_from_euler_array_like():
    r_expected = Rotation.random(seed=123)
    assert r_expected.approx_equal(Rotation.from_euler("xyz", r_expected.as_euler("xyz").tolist()), atol=1e-12)
    r_expected = Rotation.random(3, seed=123)
    assert np.all(r_expected.approx_equal(Rotation.from_euler("xyz", r_expected.as_euler("xyz").tolist()), atol=1e-12))


def test_from_euler_scalar():
    deg = np.random.default_rng(123).uniform(low=-180, high=180)
    assert Rotation.from_euler("x", deg, degrees=True).approx_equal(Rotation.from_euler("x", float(deg), degrees=True),
                                                                    atol=1e-12)


def _mean_rms(error):
    return np.abs(error.mean(axis=0)), np.hypot(error.mean(axis=0), error.std(axis=0))


@pytest.mark.parametrize("seq_tuple", list(permutations("xyz")))
@pytest.mark.parametrize("intrinsic", (False, True))
def test_as_euler_asymmetric_axes(seq_tuple, intrinsic):
    rnd = np.random.RandomState(0)
    n = 1000
    angles = np.empty((n, 3))
    angles[:, 0] = rnd.uniform(low=-np.pi, high=np.pi, size=(n,))
    angles[:, 1] = rnd.uniform(low=-np.pi / 2, high=np.pi / 2, size=(n,))
    angles[:, 2] = rnd.uniform(low=-np.pi, high=np.pi, size=(n,))
    seq = "".join(seq_tuple)
    if intrinsic:
        seq = seq.upper()
    rotation = Rotation.from_euler(seq, angles)
    angles_quat = rotation.as_euler(seq)
    mean, rms = _mean_rms(angles_quat - angles)
    assert np.all(mean < 1e-15) and np.all(rms < 1e-14)
    assert_allclose(angles_quat, SR.from_euler(seq, angles).as_euler(seq), atol=1e-13)


@pytest.mark.parametrize("seq_tuple", list(permutations("xyz")))
@pytest.mark.parametrize("intrinsic", (False, True))
def test_as_euler_symmetric_axes(seq_tuple, intrinsic):
    rnd = np.random.RandomState(0)
    n = 1000
    angles = np.empty((n, 3))
    angles[:, 0] = rnd.uniform(low=-np.pi, high=np.pi, size=(n,))
    angles[:, 1] = rnd.uniform(low=0, high=np.pi, size=(n,))
    angles[:, 2] = rnd.uniform(low=-np.pi, high=np.pi, size=(n,))
    seq = "".join([seq_tuple[0], seq_tuple[1], seq_tuple[0]])
    if intrinsic:
        seq = seq.upper()
    angles_quat = Rotation.from_euler(seq, angles).as_euler(seq)
    mean, rms = _mean_rms(angles_quat - angles)
    assert np.all(mean < 1e-16 * 100) and np.all(rms < 1e-14)


@pytest.mark.parametrize("seq_tuple", list(permutations("xyz")))
@pytest.mark.parametrize("intrinsic", (False, True))
@pytest.mark.parametrize("suppress_warnings", (False, True))
@pytest.mark.parametrize("symmetric", (False, True))
def test_as_euler_degenerate_asymmetric_symmetric_axes(seq_tuple, intrinsic, suppress_warnings, symmetric):
    # Upstream test_as_euler_degenerate_{asymmetric,symmetric}_axes: a UserWarning in gimbal
    # lock unless suppressed, and angles that rebuild the matrix.
    if symmetric:
        angles = np.array([[15, 0, 60], [35, 0, 75], [60, 180, 35], [15, -180, 25]])
        seq = "".join([seq_tuple[0], seq_tuple[1], seq_tuple[0]])
    else:
        angles = np.array([[45, 90, 35], [35, -90, 20], [35, 90, 25], [25, -90, 15]])
        seq = "".join(seq_tuple)
    if intrinsic:
        seq = seq.upper()
    rotation = Rotation.from_euler(seq, angles, degrees=True)
    if suppress_warnings:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            est = rotation.as_euler(seq, degrees=True, suppress_warnings=True)
    else:
        with pytest.warns(UserWarning, match="Gimbal lock"):
            est = rotation.as_euler(seq, degrees=True)
    assert_allclose(rotation.as_matrix(), Rotation.from_euler(seq, est, degrees=True).as_matrix(), atol=1e-12)


def test_as_euler_nd_rotation():
    mat = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    assert_allclose(Rotation.from_matrix(mat[None]).as_euler("xyz", degrees=True), [[0, 0, 90.0]], atol=1e-12)


def test_inv():
    p = Rotation.random(10, seed=0)
    pm, qm = p.as_matrix(), p.inv().as_matrix()
    assert_allclose(pm @ qm, np.tile(np.eye(3), (10, 1, 1)), atol=1e-12)
    assert_allclose(qm @ pm, np.tile(np.eye(3), (10, 1, 1)), atol=1e-12)


def test_inv_single_rotation():
    p = Rotation.random(seed=1)
    assert_allclose(p.as_matrix() @ p.inv().as_matrix(), np.eye(3), atol=1e-12)
    x = Rotation.random(1, seed=2)
    assert_allclose(x.as_matrix() @ x.inv().as_matrix(), np.eye(3)[None], atol=1e-12)


def test_identity_magnitude():
    r = Rotation.identity(10)
    assert_allclose(r.magnitude(), np.zeros(10))
    assert_allclose(r.inv().magnitude(), np.zeros(10))


def test_single_identity_magnitude():
    r = Rotation.identity()
    assert r.magnitude() == 0 and r.inv().magnitude() == 0


def test_identity_invariance():
    p = Rotation.random(10, seed=0)
    q = Rotation.identity(10)
    result = p * q
    assert_allclose(p.as_quat(), result.as_quat())
    assert_allclose((result * p.inv()).magnitude(), np.zeros(10), atol=1e-12)


def test_single_identity_invariance():
    p = Rotation.random(10, seed=0)
    q = Rotation.identity()
    assert_allclose(p.as_quat(), (p * q).as_quat())
    assert_allclose((p * q * p.inv()).magnitude(), np.zeros(10), atol=1e-12)


def test_identity_shape():
    assert Rotation.identity(shape=(3,)).as_quat().shape == (3, 4)
    assert Rotation.identity(shape=()).as_quat().shape == (4,)
    with pytest.raises(ValueError, match="one-dimensional"):
        Rotation.identity(shape=(2, 3))


def test_magnitude():
    r = Rotation.from_quat(np.eye(4))
    result = r.magnitude()
    assert_allclose(result, [np.pi, np.pi, np.pi, 0])
    r = Rotation.from_quat(-np.eye(4))
    assert_allclose(r.magnitude(), [np.pi, np.pi, np.pi, 0])


def test_magnitude_single_rotation():
    r = Rotation.from_quat(np.eye(4))
    assert_allclose(r[0].magnitude(), np.pi)
    assert_allclose(r[3].magnitude(), 0)


def test_approx_equal():
    p = Rotation.random(10, seed=0)
    q = Rotation.random(10, seed=1)
    r = p * q.inv()
    r_mag = r.magnitude()
    atol = np.median(r_mag)
    assert_equal(p.approx_equal(q, atol), r_mag < atol)
    ps, qs = SR.from_quat(p.as_quat()), SR.from_quat(q.as_quat())
    assert_equal(p.approx_equal(q, atol), ps.approx_equal(qs, atol))


def test_approx_equal_single_rotation():
    p = Rotation.from_rotvec([0, 0, 1e-9])
    q = Rotation.from_quat(np.eye(4))
    assert p.approx_equal(q[3])
    assert not p.approx_equal(q[0])
    assert not p.approx_equal(q[3], atol=1e-10)
    assert not p.approx_equal(q[3], atol=1e-8, degrees=True)
    with pytest.warns(UserWarning, match="atol must be set"):
        assert p.approx_equal(q[3], degrees=True)


def test_mean():
    axes = np.concatenate((-np.eye(3), np.eye(3)))
    thetas = np.linspace(0, np.pi / 2, 100)
    for t in thetas:
        r = Rotation.from_rotvec(t * axes)
        assert_allclose(r.mean().magnitude(), 0, atol=1e-10)


def test_weighted_mean():
    axes = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0]])
    thetas = np.linspace(0, np.pi / 2, 100)
    for t in thetas:
        rw = Rotation.from_rotvec(t * axes[:2])
        mw = rw.mean(weights=[1, 2])
        r = Rotation.from_rotvec(t * axes)
        m = r.mean()
        assert_allclose((m * mw.inv()).magnitude(), 0, atol=1e-10)


def test_mean_input_validation():
    r = Rotation.from_quat(unit(np.random.default_rng(0).normal(size=(2, 4))))
    with pytest.raises(ValueError, match="weights"):
        r.mean(weights=[[1, 2]])
    with pytest.raises(ValueError):
        r.mean(weights=[1, 2, 3])
    with pytest.raises(ValueError):
        r.mean(weights=[-1, 1])


def test_apply_single_rotation_single_point():
    mat = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    r_1d, r_2d = Rotation.from_matrix(mat), Rotation.from_matrix(mat[None])
    v_1d = np.array([1.0, 2, 3])
    v_2d = v_1d[None]
    assert_allclose(r_1d.apply(v_1d), [-2.0, 1, 3])
    assert_allclose(r_1d.apply(v_2d), [[-2.0, 1, 3]])
    assert_allclose(r_2d.apply(v_1d), [[-2.0, 1, 3]])
    assert_allclose(r_2d.apply(v_2d), [[-2.0, 1, 3]])
    assert_allclose(r_1d.apply(v_1d, inverse=True), [2.0, -1, 3])
    assert_allclose(r_1d.apply(v_2d, inverse=True), [[2.0, -1, 3]])
    assert_allclose(r_2d.apply(v_1d, inverse=True), [[2.0, -1, 3]])
    assert_allclose(r_2d.apply(v_2d, inverse=True), [[2.0, -1, 3]])


@pytest.mark.parametrize("ndim", range(1, 4))
def test_apply_single_rotation_multiple_points(ndim):
    mat = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    r1 = Rotation.from_matrix(mat)
    r2 = Rotation.from_matrix(mat[None])
    v = np.random.default_rng(0).normal(size=(ndim,) * (ndim - 1) + (2, 3))
    v_rotated = np.stack([-v[..., 1], v[..., 0], v[..., 2]], axis=-1)
    v_inverse = np.stack([v[..., 1], -v[..., 0], v[..., 2]], axis=-1)
    assert_allclose(r1.apply(v), v_rotated)
    assert_allclose(r1.apply(v, inverse=True), v_inverse)
    if ndim == 1:
        # posekit: a stack applies to (N, 3) only (1-D stacks).
        assert_allclose(r2.apply(v), v_rotated)
        assert_allclose(r2.apply(v, inverse=True), v_inverse)


def test_apply_multiple_rotations_single_point():
    mat = np.array([[[0, -1, 0], [1, 0, 0], [0, 0, 1]], [[1, 0, 0], [0, 0, -1], [0, 1, 0]]])
    r = Rotation.from_matrix(mat)
    for v in (np.array([1, 2, 3]), np.array([[1, 2, 3]])):
        assert_allclose(r.apply(v), [[-2.0, 1, 3], [1, -3, 2]])
        assert_allclose(r.apply(v, inverse=True), [[2.0, -1, 3], [1, 3, -2]])


def test_apply_multiple_rotations_multiple_points():
    mat = np.array([[[0, -1, 0], [1, 0, 0], [0, 0, 1]], [[1, 0, 0], [0, 0, -1], [0, 1, 0]]])
    r = Rotation.from_matrix(mat)
    v = np.array([[1, 2, 3], [4, 5, 6]])
    assert_allclose(r.apply(v), [[-2.0, 1, 3], [4, -6, 5]])
    assert_allclose(r.apply(v, inverse=True), [[2.0, -1, 3], [4, 6, -5]])


def test_apply_shapes():
    # The 1-D part of upstream's grid: rotation shapes (), (1,), (2,) against vector shapes
    # (), (1,), (2,), each against the live scipy.
    rng = np.random.default_rng(0)
    for q_shape in [(), (1,), (2,)]:
        for v_shape in [(), (1,), (2,)]:
            v = rng.normal(size=v_shape + (3,))
            q = unit(rng.normal(size=q_shape + (4,)))
            r, s = Rotation.from_quat(q), SR.from_quat(q)
            for inverse in (False, True):
                x = r.apply(v, inverse=inverse)
                assert x.shape == np.broadcast_shapes(q_shape, v_shape) + (3,)
                assert_allclose(x, s.apply(v, inverse=inverse), atol=1e-15)


def test_apply_array_like():
    rng = np.random.default_rng(123)
    r = Rotation.random(seed=5)
    t = rng.uniform(-100, 100, size=(3,))
    assert_allclose(r.apply(t.tolist()), r.apply(t), atol=1e-12)
    t = rng.uniform(-100, 100, size=(2, 3))
    assert_allclose(r.apply(t.tolist()), r.apply(t), atol=1e-12)


def test_apply_input_validation():
    r = Rotation.from_quat(unit(np.ones(4)))
    with pytest.raises(ValueError, match="Expected input of shape"):
        r.apply(np.ones(2))
    with pytest.raises(ValueError, match="Expected input of shape"):
        r.apply(np.ones((2, 2)))
    r = Rotation.from_quat(unit(np.ones((2, 4))))
    with pytest.raises(ValueError, match="Cannot broadcast"):
        r.apply(np.ones((3, 3)))


def test_getitem():
    mat = np.array([[[0, -1, 0], [1, 0, 0], [0, 0, 1]], [[1, 0, 0], [0, 0, -1], [0, 1, 0]]])
    r = Rotation.from_matrix(mat)
    assert_allclose(r[0].as_matrix(), mat[0], atol=1e-15)
    assert_allclose(r[1].as_matrix(), mat[1], atol=1e-15)
    assert_allclose(r[:-1].as_matrix(), mat[:1], atol=1e-15)


def test_getitem_single():
    with pytest.raises(TypeError, match="not subscriptable"):
        Rotation.identity()[0]


def test_getitem_array_like():
    mat = np.array([[[0.0, -1, 0], [1, 0, 0], [0, 0, 1]], [[1, 0, 0], [0, 0, -1], [0, 1, 0]]])
    r = Rotation.from_matrix(mat)
    assert_allclose(r[[0]].as_matrix(), mat[[0]], atol=1e-15)
    assert_allclose(r[[0, 1]].as_matrix(), mat[[0, 1]], atol=1e-15)


def test_boolean_indexes():
    r = Rotation.random(3, seed=0)
    assert len(r[[True, False, True]]) == 2
    assert_allclose(r[np.array([False, True, False])].as_quat(), r[1:2].as_quat())


def test_setitem_single():
    # posekit's rotations are immutable (frozen, hashable-free values): no __setitem__.
    r = Rotation.random(3, seed=0)
    with pytest.raises(TypeError):
        r[0] = Rotation.identity()


def test_n_rotations():
    mat = np.empty((2, 3, 3))
    mat[0] = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    mat[1] = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    r = Rotation.from_matrix(mat)
    assert_equal(len(r), 2)
    assert_equal(len(r[:-1]), 1)


def test_random_rotation():
    assert Rotation.random(seed=0).as_quat().shape == (4,)
    assert Rotation.random(3, seed=0).as_quat().shape == (3, 4)
    assert Rotation.random(shape=(3,), seed=0).as_quat().shape == (3, 4)
    # The same seed, the same rotations (posekit's own generator).
    assert_allclose(Rotation.random(10, seed=7).as_quat(), Rotation.random(10, rng=7).as_quat())


def test_align_vectors_no_rotation():
    x = np.array([[1, 2, 3], [4, 5, 6]])
    r, rssd = Rotation.align_vectors(x, x.copy())
    assert_allclose(r.as_matrix(), np.eye(3), atol=1e-12)
    assert_allclose(rssd, 0, atol=1e-6)


def test_align_vectors_no_noise():
    rng = np.random.default_rng(14697284569885399755764481408308808739)
    c = Rotation.from_quat(SR.random(rng=rng).as_quat())
    b = rng.normal(size=(5, 3))
    a = c.apply(b)
    est, rssd = Rotation.align_vectors(a, b)
    assert_allclose(c.as_quat(canonical=True), est.as_quat(canonical=True))
    assert_allclose(rssd, 0, atol=1e-7)
    # Two exact pairs (a regression: 1.6e-11 before the Jacobi SVD).
    ours = np.abs(Rotation.align_vectors(a[:2], b[:2])[0].as_matrix() - c.as_matrix()).max()
    theirs = np.abs(SR.align_vectors(a[:2], b[:2])[0].as_matrix() - c.as_matrix()).max()
    print(f"two exact pairs: posekit {ours:.1e}, scipy {theirs:.1e}")
    assert ours <= 16 * np.finfo(float).eps


def test_align_vectors_improper_rotation():
    x = np.array([[0.89299824, -0.44372674, 0.0752378], [0.60221789, -0.47564102, -0.6411702]])
    y = np.array([[0.02386536, -0.82176463, 0.5693271], [-0.27654929, -0.95191427, -0.1318321]])
    est, rssd = Rotation.align_vectors(x, y)
    assert_allclose(x, est.apply(y), atol=1e-6)
    assert_allclose(rssd, 0, atol=1e-7)


def test_align_vectors_rssd_sensitivity():
    a = [[0, 1, 0], [0, 1, 1], [0, 1, 1]]
    b = [[1, 0, 0], [1, 1.1, 0], [1, 0.9, 0]]
    rot, rssd, sens = Rotation.align_vectors(a, b, return_sensitivity=True)
    assert_allclose(rssd, 0.141421356237308, atol=1e-6)
    assert_allclose(sens, [[0.2, 0.0, 0.0], [0.0, 1.5, 1.0], [0.0, 1.0, 1.0]], atol=1e-6)


def test_align_vectors_scaled_weights():
    n = 10
    a = SR.random(n, rng=0).apply([1, 0, 0])
    b = SR.random(n, rng=1).apply([1, 0, 0])
    est1, rssd1, cov1 = Rotation.align_vectors(a, b, np.ones(n), True)
    est2, rssd2, cov2 = Rotation.align_vectors(a, b, 2 * np.ones(n), True)
    assert_allclose(est1.as_matrix(), est2.as_matrix())
    assert_allclose(math.sqrt(2) * rssd1, rssd2, atol=1e-6)
    assert_allclose(cov1, cov2)
    s1, srssd1, scov1 = SR.align_vectors(a, b, np.ones(n), True)
    assert_allclose(est1.as_matrix(), s1.as_matrix(), atol=1e-14)
    assert_allclose(cov1, scov1, rtol=1e-12)


def test_align_vectors_noise():
    rng = np.random.default_rng(146972845698875399755764481408308808739)
    rot = Rotation.from_quat(SR.random(rng=rng).as_quat())
    vectors = rng.normal(size=(100, 3))
    result = rot.apply(vectors)
    sigma = np.deg2rad(1)
    tolerance = 1.5 * sigma
    noise = Rotation.from_rotvec(rng.normal(size=(100, 3), scale=sigma))
    noisy_result = noise.apply(result)
    est, rssd, cov = Rotation.align_vectors(noisy_result, vectors, return_sensitivity=True)
    error_vector = (rot * est.inv()).as_rotvec()
    assert_allclose(error_vector, 0, atol=tolerance)
    cov = cov * sigma
    assert_allclose(np.diag(cov), 0, atol=tolerance)
    assert_allclose(rssd, np.sum((noisy_result - est.apply(vectors)) ** 2) ** 0.5)


def test_align_vectors_invalid_input():
    with pytest.raises(ValueError, match="a: expected 3 values"):
        Rotation.align_vectors([1, 2, 3, 4], [1, 2, 3])
    with pytest.raises(ValueError, match="b: expected 3 values"):
        Rotation.align_vectors([1, 2, 3], [1, 2, 3, 4])
    with pytest.raises(ValueError, match="same shapes"):
        Rotation.align_vectors([[1, 2, 3], [4, 5, 6]], [[1, 2, 3]])
    with pytest.raises(ValueError, match="1-dimensional"):
        Rotation.align_vectors([[1, 2, 3]], [[1, 2, 3]], [[1]])
    with pytest.raises(ValueError, match="weights: 3 values for 2"):
        Rotation.align_vectors([[1, 2, 3], [4, 5, 6]], [[1, 2, 3], [4, 5, 6]], [1, 2, 3])
    with pytest.raises(ValueError, match="weights"):
        Rotation.align_vectors([[1, 2, 3]], [[1, 2, 3]], [-1])
    with pytest.raises(ValueError, match="at most one may be infinite"):
        Rotation.align_vectors([[1, 2, 3], [4, 5, 6]], [[1, 2, 3], [4, 5, 6]], [np.inf, np.inf])
    with pytest.raises(ValueError, match="zero"):
        Rotation.align_vectors([[0, 0, 0]], [[1, 2, 3]])
    with pytest.raises(ValueError, match="sensitivity"):
        Rotation.align_vectors([[1, 2, 3], [4, 5, 6]], [[1, 2, 3], [4, 5, 6]], [np.inf, 1], return_sensitivity=True)
    with pytest.raises(ValueError, match="sensitivity"):
        Rotation.align_vectors([[1, 2, 3]], [[1, 2, 3]], return_sensitivity=True)
    with pytest.raises(ValueError, match="a: expected 3 values"):
        Rotation.align_vectors([[[1, 2, 3]]], [[[1, 2, 3]]])


def test_align_vectors_align_constrain():
    b = [[1, 0, 0], [1, 1, 0]]
    a = [[0.0, 1, 0], [0, 1, 1]]
    m_expected = np.array([[0.0, 0, 1], [1, 0, 0], [0, 1, 0]])
    R, rssd = Rotation.align_vectors(a, b, weights=[np.inf, 1])
    assert_allclose(R.as_matrix(), m_expected, atol=1e-12)
    assert_allclose(R.apply(b), a, atol=1e-12)
    assert_allclose(rssd, 0.0, atol=1e-12)
    b = [[1, 0, 0], [1, 2, 0]]
    R, rssd = Rotation.align_vectors(a, b, weights=[np.inf, 1])
    assert_allclose(R.as_matrix(), m_expected, atol=1e-12)
    assert_allclose(R.apply(b)[0], a[0], atol=1e-12)
    assert math.isclose(rssd, 1.0, abs_tol=1e-12)
    assert_allclose(R.apply(b), [[0.0, 1, 0], [0, 1, 2]], atol=1e-12)
    b = [[1, 2, 3], [-2, 3, -1]]
    a = [[-1.0, 3, 2], [1, -1, 2]]
    R, rssd = Rotation.align_vectors(a, b, weights=[np.inf, 1])
    assert_allclose(R.apply(b)[0], a[0], atol=1e-12)
    assert math.isclose(rssd, 1.3101595297515016, abs_tol=1e-12)


def test_align_vectors_near_inf():
    # A regression: weights 1e10 : 1 were 0.69 from scipy's answer.
    n = 100
    mats = [SR.random(n, rng=10 + i).as_matrix() for i in range(6)]
    ours, theirs = [], []
    for i in range(n):
        a = np.array([1 * mats[0][i][0], 2 * mats[1][i][0]])
        b = np.array([3 * mats[2][i][0], 4 * mats[3][i][0]])
        R, _ = Rotation.align_vectors(a, b, weights=[1e10, 1])
        R2, _ = Rotation.align_vectors(a, b, weights=[np.inf, 1])
        assert_allclose(R.as_matrix(), R2.as_matrix(), atol=1e-4)
        assert_allclose(R2.as_matrix(), SR.align_vectors(a, b, weights=[np.inf, 1])[0].as_matrix(), atol=1e-14)
        ours.append(np.abs(R.as_matrix() - R2.as_matrix()).max())
        theirs.append(np.abs(SR.align_vectors(a, b, weights=[1e10, 1])[0].as_matrix() - R2.as_matrix()).max())
    print(f"weights 1e10 : 1 against the infinite-weight limit, {n} pairs: posekit median {np.median(ours):.1e} "
          f"max {max(ours):.1e}; scipy median {np.median(theirs):.1e} max {max(theirs):.1e}")
    for i in range(n):
        a = np.array([1 * mats[0][i][0], 2 * mats[1][i][0], 3 * mats[2][i][0]])
        b = np.array([4 * mats[3][i][0], 5 * mats[4][i][0], 6 * mats[5][i][0]])
        R, _ = Rotation.align_vectors(a, b, weights=[1e10, 2, 1])
        R2, _ = Rotation.align_vectors(a, b, weights=[np.inf, 2, 1])
        assert_allclose(R.as_matrix(), R2.as_matrix(), atol=1e-4)


def test_align_vectors_parallel():
    a = np.array([[1.0, 0, 0], [0, 1, 0]])
    b = np.array([[0.0, 1, 0], [0, 1, 0]])
    m_expected = np.array([[0.0, 1, 0], [-1, 0, 0], [0, 0, 1]])
    R, _ = Rotation.align_vectors(a, b, weights=[np.inf, 1])
    assert_allclose(R.as_matrix(), m_expected, atol=1e-12)
    R, _ = Rotation.align_vectors(a[0], b[0])
    assert_allclose(R.as_matrix(), m_expected, atol=1e-12)
    assert_allclose(R.apply(b[0]), a[0], atol=1e-12)
    b = np.array([[1, 0, 0], [1, 0, 0]])
    R, _ = Rotation.align_vectors(a, b, weights=[np.inf, 1])
    assert_allclose(R.as_matrix(), np.eye(3), atol=1e-12)
    R, _ = Rotation.align_vectors(a[0], b[0])
    assert_allclose(R.as_matrix(), np.eye(3), atol=1e-12)


def test_align_vectors_antiparallel():
    as_to_test = np.array([[[1.0, 0, 0], [0, 1, 0]], [[0, 1, 0], [1, 0, 0]], [[0, 0, 1], [0, 1, 0]]])
    for a in as_to_test:
        b = np.array([-a[0], a[1]])
        R, _ = Rotation.align_vectors(a, b, weights=[np.inf, 1])
        assert_allclose(R.magnitude(), np.pi, atol=1e-12)
        assert_allclose(R.apply(b[0]), a[0], atol=1e-12)
    dRs = SR.from_rotvec(SR.random(100, rng=0).as_rotvec() * 1e-4)
    b = np.array([[-1, 0, 0], [0, 1, 0]])
    for dR in dRs:
        a = np.array([dR.apply([1, 0, 0]), [0, 1, 0]])
        R, _ = Rotation.align_vectors(a, b, weights=[np.inf, 1])
        R2, _ = Rotation.align_vectors(a, b, weights=[1e10, 1])
        assert_allclose(R.as_matrix(), R2.as_matrix(), atol=1e-12)


def test_align_vectors_primary_only():
    mats_a = SR.random(100, rng=0).as_matrix()
    mats_b = SR.random(100, rng=1).as_matrix()
    for mat_a, mat_b in zip(mats_a, mats_b):
        a, b = mat_a[0], mat_b[0]
        R, rssd = Rotation.align_vectors(a, b)
        assert_allclose(R.apply(b), a, atol=1e-12)
        assert_allclose(rssd, 0.0, atol=1e-12)


def test_align_vectors_array_like():
    rng = np.random.default_rng(123)
    c = Rotation.random(seed=4)
    b = rng.normal(size=(5, 3))
    a = c.apply(b)
    est_expected, rssd_expected = Rotation.align_vectors(a, b)
    est, rssd = Rotation.align_vectors(a.tolist(), b.tolist())
    assert_allclose(est_expected.as_quat(), est.as_quat())
    assert_allclose(rssd, rssd_expected)


def test_align_vectors_mixed_dtypes():
    rng = np.random.default_rng(123)
    c = Rotation.random(seed=4)
    b = rng.normal(size=(5, 3))
    a = c.apply(b).astype(np.float32)
    est, _ = Rotation.align_vectors(a, b)
    assert_allclose(est.as_quat(canonical=True), c.as_quat(canonical=True), atol=1e-6)


def test_repr_single_rotation():
    assert repr(Rotation.from_quat([0, 0, 0, 1])).startswith("Rotation.from_quat(")


def test_repr_rotation_sequence():
    # posekit's repr is its own (a from_quat call that evaluates back), not scipy's.
    r = Rotation.from_quat(unit([[0, 1, 0, 0], [0, 0, 1, 0.5]]))
    assert repr(r).startswith("Rotation.from_quat([[")
    assert eval(repr(r), {"Rotation": Rotation}) == r


def test_slerp():
    key_rots = Rotation.from_quat(SR.random(5, rng=0).as_quat())
    key_quats = key_rots.as_quat()
    key_times = [0, 1, 2, 3, 4]
    interpolator = Slerp(key_times, key_rots)
    times = [0, 0.5, 0.25, 1, 1.5, 2, 2.75, 3, 3.25, 3.60, 4]
    interp_rots = interpolator(times)
    interp_quats = interp_rots.as_quat()
    assert_allclose(interp_rots[[0, 3, 5, 7, 10]].as_quat(canonical=True),
                    Rotation.from_quat(key_quats).as_quat(canonical=True), atol=1e-15)
    theirs = SSlerp(key_times, SR.from_quat(key_quats))(times)
    assert_allclose(np.abs(np.sum(interp_quats * theirs.as_quat(), axis=1)), 1, atol=1e-14)


def test_slerp_rot_is_rotation():
    with pytest.raises(TypeError):
        Slerp([0, 1], [[0, 0, 0, 1], [0, 1, 0, 0]])


def test_slerp_single_rot():
    with pytest.raises(ValueError, match="a stack of key rotations"):
        Slerp([1], Rotation.from_quat([1, 0, 0, 0]))


def test_slerp_rot_len1():
    with pytest.raises(ValueError):
        Slerp([1], Rotation.from_quat([[1, 0, 0, 0]]))


def test_slerp_time_dim_mismatch():
    with pytest.raises(ValueError, match="times"):
        Slerp([[0, 1], [2, 3]], Rotation.random(2, seed=0))


def test_slerp_num_rotations_mismatch():
    with pytest.raises(ValueError):
        Slerp(np.arange(4), Rotation.random(5, seed=0))


def test_slerp_equal_times():
    with pytest.raises(ValueError):
        Slerp([0, 1, 1, 2, 3], Rotation.random(5, seed=0))


def test_slerp_decreasing_times():
    with pytest.raises(ValueError):
        Slerp([0, 1, 3, 2, 4], Rotation.random(5, seed=0))


def test_slerp_call_time_dim_mismatch():
    s = Slerp(np.arange(5), Rotation.random(5, seed=0))
    with pytest.raises(ValueError, match="times"):
        s(np.array([[1, 2], [3, 4]]))


def test_slerp_call_time_out_of_range():
    s = Slerp(np.arange(5) + 1, Rotation.random(5, seed=0))
    with pytest.raises(ValueError):
        s([0, 1, 2])
    with pytest.raises(ValueError):
        s([1, 2, 6])


def test_slerp_call_scalar_time():
    r = Rotation.from_euler("X", [[0], [80]], degrees=True)
    s = Slerp([0, 1], r)
    r_interpolated = s(0.25)
    r_expected = Rotation.from_euler("X", 20, degrees=True)
    assert r_interpolated.single
    assert (r_interpolated * r_expected.inv()).magnitude() < 1e-15


def test_multiplication():
    p = Rotation.random(10, seed=0)
    q = Rotation.random(10, seed=1)
    ps, qs = SR.from_quat(p.as_quat()), SR.from_quat(q.as_quat())
    assert_allclose((p * q).as_quat(), (ps * qs).as_quat(), atol=1e-15)
    assert_allclose((p[0] * q).as_quat(), (ps[0] * qs).as_quat(), atol=1e-15)
    assert_allclose((p * q[0]).as_quat(), (ps * qs[0]).as_quat(), atol=1e-15)


def test_multiplication_errors():
    with pytest.raises(ValueError, match="stacks of 2 and 3"):
        Rotation.random(2, seed=0) * Rotation.random(3, seed=1)


def test_multiplication_stability():
    qs = Rotation.random(50, seed=0)
    rs = Rotation.random(1000, seed=1)
    for q in qs:
        rs = rs * q * rs
        assert_allclose(np.linalg.norm(rs.as_quat(), axis=1), 1)


def test_pow():
    atol = 1e-14
    p = Rotation.random(10, seed=0)
    p_inv = p.inv()
    for n in [-5, -2, -1, 0, 1, 2, 5]:
        q = p ** n
        r = Rotation.identity(10)
        for _ in range(abs(n)):
            r = r * p if n > 0 else r * p_inv
        ang = (q * r.inv()).magnitude()
        assert np.all(ang < atol)
        x = p[0] ** n
        assert x.single
        assert_allclose(x.as_quat(), q[0].as_quat(), atol=atol)
    for n in [-1.5, -0.5, -0.0, 0.0, 0.5, 1.5]:
        q = p ** n
        r = Rotation.from_rotvec(n * p.as_rotvec())
        assert_allclose(q.as_quat(), r.as_quat(), atol=atol)
        assert_allclose((p ** n).as_quat(canonical=True),
                        (SR.from_quat(p.as_quat()) ** n).as_quat(canonical=True), atol=atol)
    r = Rotation.from_quat([0, 0, 0, 1])
    assert r.magnitude() == 0 and (r ** 1.5).magnitude() == 0


def test_pow_errors():
    p = Rotation.random(seed=0)
    with pytest.raises(ValueError, match="modulus not supported"):
        pow(p, 1, 1)


def test_rotation_within_numpy_array():
    single = Rotation.random(seed=0)
    multiple = Rotation.random(2, seed=1)
    array = np.array(single)
    assert_equal(array.shape, ())
    # posekit's Rotation is not a numpy sequence: np.array keeps a stack as one object
    # (scipy's gives shape (1, 2) here).
    array = np.array([multiple])
    assert_equal(array.shape, (1,))
    array = np.array([single, multiple], dtype=object)
    assert_equal(array.shape, (2,))


def test_pickling():
    r = Rotation.from_quat(unit([0, 0, math.sin(np.pi / 4), math.cos(np.pi / 4)]))
    unpickled = pickle.loads(pickle.dumps(r))
    assert_allclose(r.as_matrix(), unpickled.as_matrix(), atol=1e-15)
    assert_equal(r.as_quat(), unpickled.as_quat())


def test_deepcopy():
    import copy

    r = Rotation.from_quat(unit([0, 0, math.sin(np.pi / 4), math.cos(np.pi / 4)]))
    assert_allclose(r.as_matrix(), copy.deepcopy(r).as_matrix(), atol=1e-15)


def test_as_euler_contiguous():
    r = Rotation.from_quat([0, 0, 0, 1])
    e1 = r.as_euler("xyz")
    e2 = r.as_euler("XYZ")
    assert e1.flags["C_CONTIGUOUS"] and e2.flags["C_CONTIGUOUS"]
    assert np.all(e1 >= 0) and np.all(e2 >= 0)


def test_concatenate():
    rotation = Rotation.random(10, seed=0)
    sizes = [1, 2, 3, 1, 3]
    starts = [0] + list(np.cumsum(sizes))
    split = [rotation[i:i + n] for i, n in zip(starts, sizes)]
    result = Rotation.concatenate(split)
    assert_equal(rotation.as_quat(), result.as_quat())
    result = Rotation.concatenate(rotation)
    assert_equal(rotation.as_quat(), result.as_quat())
    assert Rotation.concatenate([rotation[0], rotation[1]]).as_quat().shape == (2, 4)


def test_concatenate_wrong_type():
    with pytest.raises(TypeError, match="Rotation objects only"):
        Rotation.concatenate([Rotation.identity(), 1, None])


def test_len_and_bool():
    rotation_multi_one = Rotation.random(1, seed=0)
    rotation_multi = Rotation.random(2, seed=0)
    rotation_single = Rotation.random(seed=0)
    assert len(rotation_multi_one) == 1 and len(rotation_multi) == 2
    with pytest.raises(TypeError, match="no len"):
        len(rotation_single)
    assert rotation_multi_one and rotation_multi and rotation_single


def test_zero_rotation_construction():
    # posekit refuses empty stacks (every call on one would be a special case).
    with pytest.raises(ValueError, match="empty"):
        Rotation.from_quat(np.zeros((0, 4)))


def test_rotation_iter():
    r = Rotation.random(3, seed=0)
    for i, ri in enumerate(r):
        assert ri.single
        assert_equal(ri.as_quat(), r[i].as_quat())
    with pytest.raises(TypeError, match="not iterable"):
        iter(Rotation.identity())
