"""Jacobians on SO(3) and SE(3), left and right conventions (pose_core::lie).

A perturbation ``d`` of a group element ``X`` is ``side="left"``: ``exp(d) X`` (the update of
posekit's solver, ``T <- exp(d) T``) or ``side="right"``: ``X exp(d)``. A Jacobian ``J`` says,
to first order in ``d``:

* group to group: ``f(perturb(X, d)) = perturb(f(X), J d)`` (both in the same convention);
* vector to group (exp): ``exp(w + d) = perturb(exp(w), J d)``;
* group to vector (log, action): ``f(perturb(X, d)) = f(X) + J d``.

Rotations are a single ``posekit.Rotation`` or a 3x3 matrix; rigid motions a ``posekit.Pose``
or a 4x4 matrix; se(3) vectors are ``[v, w]``, translation first. Every Jacobian is checked
against central differences taken through the solver's own update (pose-core's
``tests/suite/toolkit.rs``, and ``tests/test_toolkit.py`` here).

>>> import numpy as np, posekit
>>> r = posekit.Rotation.from_rotvec([0.1, 0.2, 0.3])
>>> J_rot, J_vec = posekit.lie.so3_act_jacobians(r, [1.0, 2.0, 3.0], side="right")
>>> J_rot.shape, bool(np.allclose(J_vec, r.as_matrix()))
((3, 3), True)
"""

from ._posekit import lie as _native

so3_exp_jacobian = _native.so3_exp_jacobian
so3_log_jacobian = _native.so3_log_jacobian
so3_act_jacobians = _native.so3_act_jacobians
so3_compose_jacobians = _native.so3_compose_jacobians
so3_inverse_jacobian = _native.so3_inverse_jacobian
se3_exp_jacobian = _native.se3_exp_jacobian
se3_log_jacobian = _native.se3_log_jacobian
se3_act_jacobians = _native.se3_act_jacobians
se3_compose_jacobians = _native.se3_compose_jacobians
se3_inverse_jacobian = _native.se3_inverse_jacobian

__all__ = [
    "se3_act_jacobians",
    "se3_compose_jacobians",
    "se3_exp_jacobian",
    "se3_inverse_jacobian",
    "se3_log_jacobian",
    "so3_act_jacobians",
    "so3_compose_jacobians",
    "so3_exp_jacobian",
    "so3_inverse_jacobian",
    "so3_log_jacobian",
]
