"""The rotation toolkit against scipy: stacks, random rotations, means,
align_vectors, Slerp, and posekit.lie's Jacobians against central differences taken through
the solver's update (exp(d) X on the left, X exp(d) on the right).

Tolerances: scipy and posekit both compute in f64 to a few ulp; the eigen and SVD problems
here are well conditioned (kappa < 10), so 1e-12 rad. Central differences with h = 1e-5 have
truncation h^2 ~ 1e-10 and rounding eps / h ~ 1e-11: 1e-8.
"""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as SR
from scipy.spatial.transform import Slerp as SSlerp
from scipy.stats import kstest

import posekit
from posekit import lie

EPS = np.finfo(float).eps


def angle(a, b):
    """Angles between rotations given as matrices (..., 3, 3), through scipy's log (the arccos of
    the trace would lose half the digits near 0)."""
    return SR.from_matrix(np.swapaxes(a, -1, -2) @ b).magnitude()


# --- stacks: the scipy semantics -----------------------------------------------------------


def test_stacks_behave_like_scipy():
    s = SR.random(7, random_state=1)
    r = posekit.Rotation.from_quat(s.as_quat())
    assert len(r) == 7 and not r.single
    assert np.allclose(r.as_matrix(), s.as_matrix(), atol=1e-15)
    assert np.allclose(posekit.Rotation.from_matrix(s.as_matrix()).as_rotvec(), s.as_rotvec(), atol=1e-12)
    assert np.allclose(posekit.Rotation.from_rotvec(s.as_rotvec()).as_matrix(), s.as_matrix(), atol=1e-14)
    assert np.allclose(posekit.Rotation.from_euler("ZYX", s.as_euler("ZYX")).as_matrix(), s.as_matrix(), atol=1e-14)
    assert np.allclose(r.as_euler("xyz"), s.as_euler("xyz"), atol=1e-12)
    assert np.allclose(r.magnitude(), s.magnitude(), atol=1e-14)
    v = np.random.default_rng(0).normal(size=(7, 3))
    assert np.allclose(r.apply(v), s.apply(v), atol=1e-14)  # row i by rotation i
    assert np.allclose(r.apply(v[0]), s.apply(v[0]), atol=1e-14)  # one vector by each
    assert np.allclose(r[2].apply(v), s[2].apply(v), atol=1e-14)  # one rotation, many vectors
    assert np.allclose((r * r[0]).as_matrix(), (s * s[0]).as_matrix(), atol=1e-14)
    assert np.allclose((r[0] * r).as_matrix(), (s[0] * s).as_matrix(), atol=1e-14)
    assert np.allclose((r * r.inv()).magnitude(), 0, atol=1e-7)
    assert np.allclose(r[1:5:2].as_matrix(), s[1:5:2].as_matrix(), atol=1e-15)
    assert np.allclose(r[-1].as_matrix(), s[-1].as_matrix(), atol=1e-15)
    assert r[0].single and r[0:1].as_quat().shape == (1, 4)
    assert pickle.loads(pickle.dumps(r)).approx_equal(r).all()
    assert r.approx_equal(r[3]).tolist() == [i == 3 for i in range(7)]


def test_stack_errors_name_the_problem():
    r = posekit.Rotation.random(3, seed=0)
    with pytest.raises(ValueError, match="single rotation"):
        r.as_euler_all("xyz")
    with pytest.raises(ValueError, match="stacks of 3 and 2"):
        r * r[:2]
    with pytest.raises(ValueError, match="Cannot broadcast 2 vectors against a stack of 3"):
        r.apply(np.zeros((2, 3)))
    with pytest.raises(IndexError):
        r[3]
    with pytest.raises(TypeError):
        len(r[0])
    with pytest.raises(ValueError, match=r"quat\[1\]"):
        posekit.Rotation.from_quat([[0, 0, 0, 1], [0, 0, 0, 2]])
    with pytest.raises(ValueError, match="empty stack"):
        posekit.Rotation.from_quat(np.zeros((0, 4)))
    with pytest.raises(ValueError, match="shape"):
        posekit.Rotation.from_matrix(np.eye(4))


# --- random rotations ----------------------------------------------------------------------


def test_random_rotations_are_uniform_by_kolmogorov_smirnov():
    # Haar measure: the angle's CDF is (theta - sin theta) / pi. A fixed seed makes this
    # deterministic; p = 0.001 is the rejection level.
    a = posekit.Rotation.random(20000, seed=13).magnitude()
    p = kstest(a, lambda t: (t - np.sin(t)) / np.pi).pvalue
    assert p > 1e-3
    # The sampler the issue warns against fails the same test.
    rng = np.random.default_rng(13)
    axes = rng.normal(size=(20000, 3))
    bad = posekit.Rotation.from_rotvec(axes / np.linalg.norm(axes, axis=1, keepdims=True) * rng.uniform(0, np.pi, (20000, 1)))
    assert kstest(bad.magnitude(), lambda t: (t - np.sin(t)) / np.pi).pvalue < 1e-10


def test_random_is_seeded_and_shaped():
    assert posekit.Rotation.random(4, seed=5) == posekit.Rotation.random(4, seed=5)
    assert not (posekit.Rotation.random(4, seed=5) == posekit.Rotation.random(4, seed=6))
    assert posekit.Rotation.random(seed=1).single
    assert posekit.Rotation.random(3).as_quat().shape == (3, 4)  # unseeded: os.urandom
    # scipy's keyword names, for an integer seed
    assert posekit.Rotation.random(2, rng=5) == posekit.Rotation.random(2, random_state=5) == posekit.Rotation.random(2, seed=5)
    with pytest.raises(ValueError, match="integer"):
        posekit.Rotation.random(2, rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="one of"):
        posekit.Rotation.random(2, seed=1, rng=1)
    # a stack iterates like a sequence
    r = posekit.Rotation.random(3, seed=1)
    assert [x.single for x in r] == [True] * 3 and r[1] == list(r)[1]


# --- means ---------------------------------------------------------------------------------


@pytest.mark.parametrize("spread", [0.01, 0.3, 1.0, 2.5])
def test_mean_matches_scipy(spread):
    rng = np.random.default_rng(int(spread * 100))
    centre = SR.random(random_state=rng)
    s = centre * SR.from_rotvec(rng.normal(size=(40, 3)) * spread)
    w = rng.uniform(0.1, 2.0, 40)
    r = posekit.Rotation.from_quat(s.as_quat())
    assert angle(r.mean().as_matrix(), s.mean().as_matrix()) < 1e-12
    assert angle(r.mean(weights=w).as_matrix(), s.mean(weights=w).as_matrix()) < 1e-12


def test_geodesic_mean_is_stationary_and_differs_from_the_chordal_one():
    rng = np.random.default_rng(3)
    s = SR.from_rotvec([0.2, 0.1, 0.0]) * SR.from_rotvec(rng.normal(size=(30, 3)) * 0.8)
    r = posekit.Rotation.from_quat(s.as_quat())
    w = rng.uniform(0.5, 1.5, 30)
    g = r.mean(weights=w, method="geodesic")
    resid = (g.inv() * r).as_rotvec()
    assert np.linalg.norm((w[:, None] * resid).sum(0)) / w.sum() < 1e-13
    assert angle(g.as_matrix(), r.mean(weights=w).as_matrix()) > 1e-4
    with pytest.raises(ValueError, match="method"):
        r.mean(method="median")
    with pytest.raises(posekit.SolveError, match="not unique"):
        posekit.Rotation.from_rotvec([[0, 0, 0], [np.pi, 0, 0]]).mean()
    with pytest.raises(ValueError, match="weights"):
        r.mean(weights=-w)


# --- Wahba / align_vectors -----------------------------------------------------------------


@pytest.mark.parametrize("n,noise", [(2, 0.0), (3, 0.01), (20, 0.1)])
def test_align_vectors_matches_scipy(n, noise):
    rng = np.random.default_rng(n)
    truth = SR.random(random_state=rng)
    b = rng.normal(size=(n, 3))
    a = truth.apply(b) + rng.normal(size=(n, 3)) * noise
    w = rng.uniform(0.2, 2.0, n)
    for weights in [None, w]:
        ours, rssd = posekit.Rotation.align_vectors(a, b, weights=weights)
        theirs, trssd = SR.align_vectors(a, b, weights=weights)
        assert angle(ours.as_matrix(), theirs.as_matrix()) < 1e-12
        # scipy's rssd is sqrt(sum w (|a|^2 + |b|^2) - 2 trace), accurate to sqrt(eps) only;
        # ours is the root of the summed squared residuals, exact to rounding.
        ww = np.ones(n) if weights is None else weights
        direct = np.sqrt(np.sum(ww * np.sum((a - theirs.apply(b)) ** 2, axis=1)))
        assert abs(rssd - direct) <= 1e-12 * (1 + direct)
        assert abs(rssd - trssd) <= 8 * np.sqrt(EPS * np.sum(ww * np.sum(a**2, axis=1)))


def test_align_vectors_one_pair_and_degenerate_input():
    r, _ = posekit.Rotation.align_vectors([0, 1.0, 0], [1.0, 0, 0])
    s, _ = SR.align_vectors([[0, 1.0, 0]], [[1.0, 0, 0]])
    assert angle(r.as_matrix(), s.as_matrix()) < 1e-15
    with pytest.raises(posekit.SolveError, match="parallel"):
        posekit.Rotation.align_vectors([[1.0, 0, 0], [2.0, 0, 0]], [[0, 1.0, 0], [0, 3.0, 0]])
    with pytest.raises(ValueError, match="NaN"):
        posekit.Rotation.align_vectors([[np.nan, 0, 0]], [[1.0, 0, 0]])
    with pytest.raises(ValueError, match="same shapes"):
        posekit.Rotation.align_vectors(np.eye(3), np.eye(3)[:2])


# --- interpolation -------------------------------------------------------------------------


def test_slerp_matches_scipy_on_keyframes():
    keys = SR.random(5, random_state=4)
    times = np.array([0.0, 0.5, 2.0, 2.1, 4.0])
    t = np.linspace(0, 4, 33)
    ours = posekit.Slerp(times, posekit.Rotation.from_quat(keys.as_quat()))(t)
    theirs = SSlerp(times, keys)(t)
    assert np.max(angle(ours.as_matrix(), theirs.as_matrix())) < 1e-12
    assert ours.single is False and posekit.Slerp(times, posekit.Rotation.from_quat(keys.as_quat()))(1.0).single
    with pytest.raises(ValueError, match="outside"):
        posekit.Slerp(times, posekit.Rotation.from_quat(keys.as_quat()))(4.5)
    with pytest.raises(ValueError, match="increasing"):
        posekit.Slerp([0, 2, 1, 3, 4], posekit.Rotation.from_quat(keys.as_quat()))


def test_slerp_and_nlerp_methods():
    a, b = posekit.Rotation.random(2, seed=9)
    s = SSlerp([0, 1], SR.from_quat(np.stack([a.as_quat(), b.as_quat()])))
    t = np.array([0.0, 0.3, 0.7, 1.0])
    assert np.max(angle(a.slerp(b, t).as_matrix(), s(t).as_matrix())) < 1e-12
    n = a.nlerp(b, t)
    total = angle(a.as_matrix(), b.as_matrix())
    legs = angle(a.as_matrix(), n.as_matrix()) + angle(n.as_matrix(), b.as_matrix())
    assert np.allclose(legs, total, atol=1e-14)  # on the geodesic


def test_catmull_rom_through_the_keys():
    keys = posekit.Rotation.random(6, seed=2)
    at = posekit.catmull_rom(keys, np.arange(6.0))
    assert np.max(angle(at.as_matrix(), keys.as_matrix())) < 1e-14
    with pytest.raises(ValueError, match="NaN"):
        posekit.catmull_rom(keys, np.nan)


# --- posekit.lie: central differences through the update -----------------------------------

H = 1e-5
TOL = 1e-8


def so3_perturb(R, d, side):
    E = posekit.so3_exp(d)
    return E @ R if side == "left" else R @ E


def so3_diff(R0, R1, side):
    return posekit.so3_log(R1 @ R0.T if side == "left" else R0.T @ R1)


def se3_perturb(T, d, side):
    E = posekit.se3_exp(d)
    return E @ T if side == "left" else T @ E


def se3_diff(T0, T1, side):
    return posekit.se3_log(T1 @ np.linalg.inv(T0) if side == "left" else np.linalg.inv(T0) @ T1)


def fd(f, n):
    return np.stack([(f(H * e) - f(-H * e)) / (2 * H) for e in np.eye(n)], axis=1)


@pytest.mark.parametrize("side", ["left", "right"])
def test_so3_jacobians_against_central_differences(side):
    rng = np.random.default_rng(1)
    for w in [np.zeros(3), rng.normal(size=3) * 0.5, np.array([1.0, 2.0, -2.0])]:
        R = posekit.so3_exp(w)
        J = lie.so3_exp_jacobian(w, side=side)
        assert np.abs(J - fd(lambda d: so3_diff(R, posekit.so3_exp(w + d), side), 3)).max() < TOL
        J = lie.so3_log_jacobian(R, side=side)
        assert np.abs(J - fd(lambda d: posekit.so3_log(so3_perturb(R, d, side)), 3)).max() < TOL
        p = rng.normal(size=3)
        Jr, Jp = lie.so3_act_jacobians(posekit.Rotation.from_matrix(R), p, side=side)
        assert np.abs(Jr - fd(lambda d: so3_perturb(R, d, side) @ p, 3)).max() < TOL
        assert np.abs(Jp - fd(lambda d: R @ (p + d), 3)).max() < TOL
        B = posekit.so3_exp(rng.normal(size=3))
        Ja, Jb = lie.so3_compose_jacobians(R, B, side=side)
        assert np.abs(Ja - fd(lambda d: so3_diff(R @ B, so3_perturb(R, d, side) @ B, side), 3)).max() < TOL
        assert np.abs(Jb - fd(lambda d: so3_diff(R @ B, R @ so3_perturb(B, d, side), side), 3)).max() < TOL
        Ji = lie.so3_inverse_jacobian(R, side=side)
        assert np.abs(Ji - fd(lambda d: so3_diff(R.T, so3_perturb(R, d, side).T, side), 3)).max() < TOL


@pytest.mark.parametrize("side", ["left", "right"])
def test_se3_jacobians_against_central_differences(side):
    rng = np.random.default_rng(2)
    for xi in [np.zeros(6), np.r_[rng.normal(size=3), rng.normal(size=3) * 0.5], np.array([1.0, -2, 0.5, 1.0, 2.0, -2.0])]:
        T = posekit.se3_exp(xi)
        J = lie.se3_exp_jacobian(xi, side=side)
        assert np.abs(J - fd(lambda d: se3_diff(T, posekit.se3_exp(xi + d), side), 6)).max() < 10 * TOL
        J = lie.se3_log_jacobian(T, side=side)
        assert np.abs(J - fd(lambda d: posekit.se3_log(se3_perturb(T, d, side)), 6)).max() < 10 * TOL
        p = rng.normal(size=3)
        Jt, Jp = lie.se3_act_jacobians(T, p, side=side)
        hp = np.r_[p, 1.0]
        assert np.abs(Jt - fd(lambda d: (se3_perturb(T, d, side) @ hp)[:3], 6)).max() < TOL
        assert np.abs(Jp - T[:3, :3]).max() < 1e-15
        B = posekit.se3_exp(rng.normal(size=6))
        Ja, Jb = lie.se3_compose_jacobians(T, B, side=side)
        assert np.abs(Ja - fd(lambda d: se3_diff(T @ B, se3_perturb(T, d, side) @ B, side), 6)).max() < 10 * TOL
        assert np.abs(Jb - fd(lambda d: se3_diff(T @ B, T @ se3_perturb(B, d, side), side), 6)).max() < 10 * TOL
        Ji = lie.se3_inverse_jacobian(T, side=side)
        Ti = np.linalg.inv(T)
        assert np.abs(Ji - fd(lambda d: se3_diff(Ti, np.linalg.inv(se3_perturb(T, d, side)), side), 6)).max() < 10 * TOL


def test_lie_takes_poses_and_refuses_bad_arguments():
    pose = posekit.Pose(posekit.so3_exp([0.1, 0.2, 0.3]), [1.0, 2.0, 3.0])
    J1, _ = lie.se3_act_jacobians(pose, [1.0, 0, 0])
    J2, _ = lie.se3_act_jacobians(pose.matrix, [1.0, 0, 0])
    assert np.array_equal(J1, J2)
    with pytest.raises(ValueError, match="side"):
        lie.so3_exp_jacobian([0, 0, 0], side="up")
    with pytest.raises(ValueError, match="single rotation"):
        lie.so3_log_jacobian(posekit.Rotation.random(2, seed=0))
    with pytest.raises(ValueError, match="matrix"):
        lie.so3_log_jacobian(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="rotvec"):
        lie.so3_exp_jacobian([0, 0])
    with pytest.raises(ValueError, match="NaN"):
        lie.se3_exp_jacobian([np.nan] * 6)
    with pytest.raises(ValueError, match="NaN"):
        lie.so3_exp_jacobian([np.inf, 0, 0])
    with pytest.raises(ValueError, match="NaN"):
        lie.so3_act_jacobians(np.eye(3), [np.nan, 0, 0])
