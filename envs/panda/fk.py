"""Forward kinematics of the Franka Emika Panda (thesis Section 4.1): DH chain, pose vector, Jacobians.

Conventions
-----------
Geometry.  Franka documents the Panda with *modified* (Craig) Denavit-Hartenberg
parameters: the link transform is ``X(a_{i-1}, alpha_{i-1}) Z(d_i, theta_i)``
(rotate/translate about x first, then about z).  The thesis writes the *distal*
form, eq. (4.1): ``{k-1}T_k = Z(d_{k-1}, theta_{k-1}) X(r_{k-1,k}, alpha_{k-1,k})``.
Both describe the same chain: for the Panda ``a_0 = alpha_0 = 0``, so

    X(a_0, al_0) Z_1 X(a_1, al_1) Z_2 ... X(a_6, al_6) Z_7 X(0, 0) Z_flange
  = [Z_1 X(a_1, al_1)] [Z_2 X(a_2, al_2)] ... [Z_7 Z_flange],

i.e. regrouping pairs each joint's (d, theta) with the *next* row's (a, alpha),
and the flange offset (d = 0.107 m along z_7, no rotation) merges into the last
factor because translation and rotation about the same z-axis commute.  The
table :data:`DH_PARAMETERS` holds these regrouped rows, and eq. (4.2) is applied
to them literally.  The product equals the pose of URDF link ``panda_link8``
(the flange) in the frame of ``panda_link0`` (the robot base), which the tests
check against PyBullet.

Pose vector.  ``p = [x, y, z, roll eta, pitch xi, yaw psi]`` with the angles of
eq. (4.4), which are the angles of ``R = Rz(psi) Ry(xi) Rx(eta)``, i.e.
rotations about the *fixed* base axes x, then y, then z (equivalently
intrinsic z-y'-x'').  This is also PyBullet's ``getQuaternionFromEuler``
convention.  Eq. (4.4) prints ``atan2`` with a single argument for the pitch; the
two-argument form ``atan2(-T31, sqrt(T32^2 + T33^2))`` is used, which puts the
pitch in [-pi/2, pi/2].  The representation is singular (gimbal lock) at
pitch = +-pi/2.

Joint limits.  :data:`Q_MIN` / :data:`Q_MAX` are the Panda's joint position
limits from Franka's documentation ("Robot and interface specifications"); they
lie inside the URDF limits shipped with pybullet_data.

The inverse kinematics built on these functions is :mod:`envs.panda.ik`; both are
re-exported by :mod:`envs.panda.kinematics`.  Names without a leading underscore
that are not in ``__all__`` (``as_joints``, ``chain_frames``, ...) are the building
blocks the IK solver shares with this module.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

__all__ = [
    "DH_MODIFIED",
    "DH_PARAMETERS",
    "FLANGE_OFFSET",
    "Q_MIN",
    "Q_MAX",
    "Q_NEUTRAL",
    "N_JOINTS",
    "forward_kinematics",
    "joint_frames",
    "pose_vector",
    "pose_matrix",
    "geometric_jacobian",
    "pose_jacobian",
    "orientation_error",
    "position_error",
    "random_configurations",
]

N_JOINTS = 7

#: Franka's modified (Craig) DH table, one row per joint i = 1..7:
#: ``(a_{i-1} [m], d_i [m], alpha_{i-1} [rad])``; theta_i is the joint angle.
DH_MODIFIED = np.array(
    [
        [0.0, 0.333, 0.0],
        [0.0, 0.0, -math.pi / 2],
        [0.0, 0.316, math.pi / 2],
        [0.0825, 0.0, math.pi / 2],
        [-0.0825, 0.384, -math.pi / 2],
        [0.0, 0.0, math.pi / 2],
        [0.088, 0.0, math.pi / 2],
    ]
)
#: Flange row of Franka's table: a = 0, d = 0.107 m, alpha = 0, theta = 0.
FLANGE_OFFSET = 0.107


def _distal_table(modified: np.ndarray, flange_d: float) -> np.ndarray:
    """Regroup Craig rows into the rows of eq. (4.1): ``(d_{k-1}, r_{k-1,k}, alpha_{k-1,k})``."""
    d = modified[:, 1].copy()
    r = np.append(modified[1:, 0], 0.0)  # a of the next row; the flange has a = 0
    alpha = np.append(modified[1:, 2], 0.0)
    d[-1] += flange_d  # Z(0, theta_7) Z(0.107, 0) = Z(0.107, theta_7)
    return np.stack([d, r, alpha], axis=1)


#: Rows of eq. (4.1)/(4.2) for k = 1..7: ``(d_{k-1}, r_{k-1,k}, alpha_{k-1,k})``.
DH_PARAMETERS = _distal_table(DH_MODIFIED, FLANGE_OFFSET)

#: Joint position limits [rad] from Franka's documentation.
Q_MIN = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
Q_MAX = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
#: Franka's "ready" configuration, a convenient in-limit start far from singularities.
Q_NEUTRAL = np.array([0.0, -math.pi / 4, 0.0, -3 * math.pi / 4, 0.0, math.pi / 2, math.pi / 4])

_D = DH_PARAMETERS[:, 0]
_R = DH_PARAMETERS[:, 1]
_COS_ALPHA = np.cos(DH_PARAMETERS[:, 2])
_SIN_ALPHA = np.sin(DH_PARAMETERS[:, 2])
_COS_ALPHA[np.abs(_COS_ALPHA) < 1e-15] = 0.0  # exact zeros keep the tables sparse-exact
_IDENTITY = np.eye(4)
_NEXT, _AFTER_NEXT = np.array([1, 2, 0]), np.array([2, 0, 1])  # cyclic index shifts of a 3-vector


# --------------------------------------------------------------------------------------
# input checks
# --------------------------------------------------------------------------------------
def as_joints(q, name: str = "q") -> tuple[np.ndarray, bool]:
    """Return ``q`` as a float (N, 7) array and whether the input was a single vector."""
    arr = np.asarray(q, dtype=float) if not isinstance(q, np.ndarray) else q.astype(float, copy=False)
    if arr.ndim == 1 and arr.shape[0] == N_JOINTS:
        single = True
        arr = arr[None, :]
    elif arr.ndim == 2 and arr.shape[1] == N_JOINTS and arr.shape[0] >= 1:
        single = False
    else:
        raise ValueError(f"{name} must have shape (7,) or (N, 7) with N >= 1, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr if single else 'non-finite entries'}")
    return arr, single


def _check_rotation(R: np.ndarray, name: str) -> None:
    err = np.abs(R @ R.transpose(0, 2, 1) - _IDENTITY[:3, :3]).max(axis=(-2, -1))
    det = np.linalg.det(R)
    bad = (err > 1e-6) | (np.abs(det - 1.0) > 1e-6)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ValueError(
            f"{name}: rotation part must be orthonormal with determinant +1 "
            f"(target {i}: max |R R^T - I| = {err.ravel()[i]:.3g}, det = {np.ravel(det)[i]:.6g})"
        )


def as_targets(target, name: str = "target") -> tuple[np.ndarray, bool]:
    """Return targets as (N, 4, 4) homogeneous matrices and whether a single one was given.

    Accepted: a 4x4 matrix, a 6-vector ``[x, y, z, roll, pitch, yaw]`` (eq. 4.4
    convention), or stacks of either, (N, 4, 4) / (N, 6).
    """
    arr = np.asarray(target, dtype=float)
    if arr.shape == (4, 4) or arr.shape == (6,):
        single = True
        arr = arr[None]
    elif arr.ndim == 3 and arr.shape[1:] == (4, 4) and arr.shape[0] >= 1:
        single = False
    elif arr.ndim == 2 and arr.shape[1] == 6 and arr.shape[0] >= 1:
        single = False
    else:
        raise ValueError(
            f"{name} must be a 4x4 pose, a 6-vector [x, y, z, roll, pitch, yaw] "
            f"or a stack (N, 4, 4) / (N, 6), got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got non-finite entries")
    if arr.shape[-1] == 6:
        arr = pose_matrix(arr)
    else:
        if np.abs(arr[:, 3, :] - np.array([0.0, 0.0, 0.0, 1.0])).max() > 1e-9:
            raise ValueError(f"{name}: last row of a homogeneous pose must be [0, 0, 0, 1]")
        _check_rotation(arr[:, :3, :3], name)
    return arr, single


# --------------------------------------------------------------------------------------
# forward kinematics, eqs. (4.1)-(4.3)
# --------------------------------------------------------------------------------------
def _link_templates() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. (4.2) written as ``T_k = cos(theta_k) A_k + sin(theta_k) B_k + C_k``: the (7, 4, 4) A, B, C."""
    A, B, C = (np.zeros((N_JOINTS, 4, 4)) for _ in range(3))
    A[:, 0, 0], A[:, 0, 3], A[:, 1, 1], A[:, 1, 2] = 1.0, _R, _COS_ALPHA, -_SIN_ALPHA
    B[:, 0, 1], B[:, 0, 2], B[:, 1, 0], B[:, 1, 3] = -_COS_ALPHA, _SIN_ALPHA, 1.0, _R
    C[:, 2, 1], C[:, 2, 2], C[:, 2, 3], C[:, 3, 3] = _SIN_ALPHA, _COS_ALPHA, _D, 1.0
    return A, B, C


_LINK_COS, _LINK_SIN, _LINK_CONST = _link_templates()


def _link_transforms(theta: np.ndarray) -> np.ndarray:
    """Eq. (4.2) for every row of :data:`DH_PARAMETERS`; theta (N, 7) -> (N, 7, 4, 4).

    Three array operations instead of a dozen element assignments: the IK solver calls this every
    iteration, where the cost is numpy's per-call overhead, not the arithmetic.
    """
    return np.cos(theta)[..., None, None] * _LINK_COS + np.sin(theta)[..., None, None] * _LINK_SIN + _LINK_CONST


def chain_frames(theta: np.ndarray) -> np.ndarray:
    """Cumulative products of eq. (4.2): (N, 8, 4, 4), frame 0 = base, frame 7 = flange.

    Built frame-major, (8, N, 4, 4), so that every product writes a contiguous block in place;
    returned as an (N, 8, 4, 4) view.
    """
    links = _link_transforms(theta)
    frames = np.empty((N_JOINTS + 1, theta.shape[0], 4, 4))
    frames[0] = _IDENTITY
    frames[1] = links[:, 0]
    for k in range(1, N_JOINTS):
        np.matmul(frames[k], links[:, k], out=frames[k + 1])
    return frames.transpose(1, 0, 2, 3)


def joint_frames(q) -> np.ndarray:
    """All frames of the chain of eq. (4.1) in the base frame.

    Returns shape (8, 4, 4) or (N, 8, 4, 4): entry 0 is the base, entry k-1 has
    its z-axis along joint k, entry 7 is the flange (eq. 4.3).
    """
    theta, single = as_joints(q)
    frames = chain_frames(theta)
    return frames[0] if single else frames


def forward_kinematics(q) -> np.ndarray:
    """Flange pose ``f(theta)`` of eq. (4.3) in the robot base frame.

    ``q`` of shape (7,) gives a (4, 4) homogeneous matrix, (N, 7) gives (N, 4, 4).
    """
    theta, single = as_joints(q)
    T = chain_frames(theta)[:, -1]
    return T[0] if single else T


# --------------------------------------------------------------------------------------
# pose vector, eq. (4.4)
# --------------------------------------------------------------------------------------
def euler_from_rotation(R: np.ndarray) -> np.ndarray:
    """Eq. (4.4): (..., 3, 3) -> (..., 3) as (roll eta, pitch xi, yaw psi)."""
    out = np.empty(R.shape[:-2] + (3,))
    out[..., 0] = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    out[..., 1] = np.arctan2(-R[..., 2, 0], np.hypot(R[..., 2, 1], R[..., 2, 2]))
    out[..., 2] = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return out


def pose_vector(T) -> np.ndarray:
    """``p = [x, y, z, roll, pitch, yaw]`` of a (…, 4, 4) pose, angles by eq. (4.4)."""
    T = np.asarray(T, dtype=float)
    if T.shape[-2:] != (4, 4):
        raise ValueError(f"pose_vector expects (..., 4, 4) poses, got shape {T.shape}")
    return np.concatenate([T[..., :3, 3], euler_from_rotation(T[..., :3, :3])], axis=-1)


def pose_matrix(p) -> np.ndarray:
    """Inverse of :func:`pose_vector`: (…, 6) -> (…, 4, 4) with ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    p = np.asarray(p, dtype=float)
    if p.shape[-1:] != (6,):
        raise ValueError(f"pose_matrix expects (..., 6) pose vectors, got shape {p.shape}")
    cr, sr = np.cos(p[..., 3]), np.sin(p[..., 3])
    cp, sp = np.cos(p[..., 4]), np.sin(p[..., 4])
    cy, sy = np.cos(p[..., 5]), np.sin(p[..., 5])
    T = np.zeros(p.shape[:-1] + (4, 4))
    T[..., 0, 0] = cy * cp
    T[..., 0, 1] = cy * sp * sr - sy * cr
    T[..., 0, 2] = cy * sp * cr + sy * sr
    T[..., 1, 0] = sy * cp
    T[..., 1, 1] = sy * sp * sr + cy * cr
    T[..., 1, 2] = sy * sp * cr - cy * sr
    T[..., 2, 0] = -sp
    T[..., 2, 1] = cp * sr
    T[..., 2, 2] = cp * cr
    T[..., :3, 3] = p[..., :3]
    T[..., 3, 3] = 1.0
    return T


# --------------------------------------------------------------------------------------
# Jacobians
# --------------------------------------------------------------------------------------
def geometric_jacobian_from_frames(frames: np.ndarray) -> np.ndarray:
    """(N, 8, 4, 4) frames -> (N, 6, 7) [linear; angular] flange velocity Jacobian."""
    z = frames[:, :N_JOINTS, :3, 2]  # joint k turns about z of frame k-1
    o = frames[:, :N_JOINTS, :3, 3]
    p_e = frames[:, -1:, :3, 3]
    d = p_e - o
    J = np.empty((frames.shape[0], 6, N_JOINTS))
    # z x (p_e - o) as (z_1 d_2 - z_2 d_1, z_2 d_0 - z_0 d_2, z_0 d_1 - z_1 d_0), all three components in
    # one pass: np.cross costs more than the arithmetic for small N
    J[:, :3, :] = (z[..., _NEXT] * d[..., _AFTER_NEXT] - z[..., _AFTER_NEXT] * d[..., _NEXT]).transpose(0, 2, 1)
    J[:, 3:, :] = z.transpose(0, 2, 1)
    return J


def _euler_rate_inverse(R: np.ndarray) -> np.ndarray:
    """Map angular velocity to (roll, pitch, yaw) rates at rotation R = Rz Ry Rx: (N, 3, 3) -> (N, 3, 3).

    omega = E d(rpy)/dt with E = [Rz Ry e_x, Rz e_y, e_z]; its inverse has
    1/cos(pitch), which is the gimbal-lock singularity of eq. (4.4).  The sines
    and cosines are read off R (R31 = -sin(pitch), R11 = cos(yaw) cos(pitch), ...).
    """
    cp = np.hypot(R[:, 2, 1], R[:, 2, 2])
    cp = np.maximum(cp, 1e-12)
    sp = -R[:, 2, 0]
    cy_cp, sy_cp = R[:, 0, 0] / cp, R[:, 1, 0] / cp  # cos(yaw), sin(yaw)
    Einv = np.zeros((R.shape[0], 3, 3))
    Einv[:, 0, 0] = cy_cp / cp
    Einv[:, 0, 1] = sy_cp / cp
    Einv[:, 1, 0] = -sy_cp
    Einv[:, 1, 1] = cy_cp
    Einv[:, 2, 0] = Einv[:, 0, 0] * sp
    Einv[:, 2, 1] = Einv[:, 0, 1] * sp
    Einv[:, 2, 2] = 1.0
    return Einv


def geometric_jacobian(q) -> np.ndarray:
    """Geometric Jacobian of the flange: rows (v_x, v_y, v_z, w_x, w_y, w_z) in the base frame.

    Shape (6, 7) or (N, 6, 7).
    """
    theta, single = as_joints(q)
    J = geometric_jacobian_from_frames(chain_frames(theta))
    return J[0] if single else J


def pose_jacobian_from_frames(frames: np.ndarray) -> np.ndarray:
    J = geometric_jacobian_from_frames(frames)
    J[:, 3:, :] = _euler_rate_inverse(frames[:, -1, :3, :3]) @ J[:, 3:, :]
    return J


def pose_jacobian(q) -> np.ndarray:
    """Analytic Jacobian ``J_p = dp/dtheta`` of the pose vector of eq. (4.4), (6, 7) or (N, 6, 7)."""
    theta, single = as_joints(q)
    J = pose_jacobian_from_frames(chain_frames(theta))
    return J[0] if single else J


# --------------------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------------------
def wrap_angle(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def vee_and_cos(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3, 3) -> 2 sin(a) u (the antisymmetric part) and cos(a) of the rotation by a about u."""
    vee = np.empty(R.shape[:-2] + (3,))
    vee[..., 0] = R[..., 2, 1] - R[..., 1, 2]
    vee[..., 1] = R[..., 0, 2] - R[..., 2, 0]
    vee[..., 2] = R[..., 1, 0] - R[..., 0, 1]
    c = 0.5 * (R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2] - 1.0)
    return vee, c


def rotation_log(R: np.ndarray, vee: np.ndarray, c: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of (N, 3, 3) rotations."""
    s = 0.5 * np.sqrt(np.einsum("ni,ni->n", vee, vee))
    scale = np.where(s > 1e-9, angle / np.maximum(2 * s, 1e-300), 0.5 + angle**2 / 12.0)
    w = vee * scale[:, None]
    # near pi the antisymmetric part vanishes; take the axis from the symmetric part instead
    near_pi = c < -0.99
    if np.any(near_pi):
        Rn = R[near_pi]
        # (R + R^T)/2 = cos(a) I + (1 - cos(a)) u u^T
        B = 0.5 * (Rn + np.swapaxes(Rn, 1, 2))
        uu = (B - c[near_pi][:, None, None] * np.eye(3)) / (1 - c[near_pi])[:, None, None]
        idx = np.argmax(np.diagonal(uu, axis1=1, axis2=2), axis=1)
        u = uu[np.arange(len(idx)), idx] / np.sqrt(np.maximum(uu[np.arange(len(idx)), idx, idx], 1e-300))[:, None]
        # fix the sign of the axis with the antisymmetric part (sin(a) u)
        sign = np.sign(np.sum(u * vee[near_pi], axis=-1))
        sign[sign == 0] = 1.0
        w[near_pi] = u * (sign * angle[near_pi])[:, None]
    return w


def orientation_error(T_a, T_b) -> np.ndarray:
    """Geodesic angle [rad] between the rotations of two (…, 4, 4) poses (or (…, 3, 3) rotations)."""
    A = np.asarray(T_a, dtype=float)[..., :3, :3]
    B = np.asarray(T_b, dtype=float)[..., :3, :3]
    vee, c = vee_and_cos(np.swapaxes(A, -1, -2) @ B)
    # atan2 of sine and cosine stays accurate for small angles, unlike arccos of the trace
    return np.arctan2(0.5 * np.linalg.norm(vee, axis=-1), c)


def position_error(T_a, T_b) -> np.ndarray:
    """Euclidean distance [m] between the origins of two (…, 4, 4) poses."""
    A = np.asarray(T_a, dtype=float)
    B = np.asarray(T_b, dtype=float)
    return np.linalg.norm(A[..., :3, 3] - B[..., :3, 3], axis=-1)



# --------------------------------------------------------------------------------------
# random configurations
# --------------------------------------------------------------------------------------
def is_int(x) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def _check_rng_arguments(rng, seed) -> None:
    if rng is not None and seed is not None:
        raise ValueError("give either rng or seed, not both")
    if rng is None:
        if seed is not None and not is_int(seed):
            raise ValueError(f"seed must be an integer, got {seed!r}")
    elif not (isinstance(rng, np.random.Generator) or is_int(rng)):
        raise ValueError(f"rng must be a numpy Generator or an integer seed, got {rng!r}")


def as_rng(rng=None, seed=None) -> np.random.Generator:
    """A numpy Generator from a Generator (itself), an integer seed given as ``rng`` or ``seed``, or nothing."""
    _check_rng_arguments(rng, seed)
    if isinstance(rng, np.random.Generator):
        return rng
    return np.random.default_rng(seed if rng is None else rng)


def lazy_rng(rng=None, seed=None) -> Callable[[], np.random.Generator]:
    """:func:`as_rng`'s arguments checked now, its generator made at the first call (the same one after).

    Constructing a Generator costs about as much as an IK iteration, and a solve that
    converges from its first starts draws no random number at all.
    """
    _check_rng_arguments(rng, seed)
    return functools.cache(lambda: as_rng(rng, seed))


def random_configurations(n: int, rng=None) -> np.ndarray:
    """``n`` joint configurations drawn uniformly inside [Q_MIN, Q_MAX], shape (n, 7)."""
    return as_rng(rng).uniform(Q_MIN, Q_MAX, size=(n, N_JOINTS))
