"""Forward and inverse kinematics of the Franka Emika Panda (thesis Sections 4.1 and 4.2).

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
lie inside the URDF limits shipped with pybullet_data.  The IK solvers keep
every iterate inside them by projection: joints sitting at a limit whose update
points outwards are held while the step is recomputed with the other joints
(an active set), and what still overshoots is clipped.  Plain clipping alone
stalls the iteration at the limits (about half of the random-start attempts).

Inverse kinematics.  The update step is eq. (4.7) (Levenberg-Marquardt,
``nu * diag(J^T J)``), eq. (4.6) (Levenberg, ``nu * I``) or, with ``nu = 0``,
the (modified) Gauss-Newton step, for which the Moore-Penrose pseudo-inverse is
used (``J^T J`` is always singular for the 7-joint arm, so the thesis's
``(J^T J)^{-1} J^T`` formula is read as ``J^+``).  By default nu follows
Marquardt's schedule (shrink after an improving step, grow and refuse the step
otherwise); ``adaptive=False`` keeps it fixed.  The residual is the pose-vector
difference ``p* - p(theta)`` of eq. (4.4) (angles wrapped to (-pi, pi]) with
``J_p``; ``residual="rotation"`` uses the rotation-vector error with the
geometric Jacobian instead, which has no gimbal lock.  Convergence is judged on
the position error [m] and the geodesic orientation error [rad] separately,
since ``|p* - p|`` mixes metres and radians.  Global robustness comes from
several starts (the first one ``q0``, the others the configurations of a fixed
table whose flange poses lie nearest to the target, or uniform random ones),
run side by side and vectorised, each restarted from a random configuration
when its attempt stalls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterator

import numpy as np

__all__ = [
    "DH_MODIFIED",
    "DH_PARAMETERS",
    "FLANGE_OFFSET",
    "Q_MIN",
    "Q_MAX",
    "Q_NEUTRAL",
    "N_JOINTS",
    "IK_METHODS",
    "IKResult",
    "IKBatchResult",
    "IKIterate",
    "forward_kinematics",
    "joint_frames",
    "pose_vector",
    "pose_matrix",
    "geometric_jacobian",
    "pose_jacobian",
    "orientation_error",
    "position_error",
    "random_configurations",
    "solve_ik",
    "solve_ik_batch",
    "ik_iterates",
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

IK_METHODS = ("lm", "levenberg", "gauss-newton")
_METHOD_ALIASES = {
    "lm": "lm",
    "levenberg-marquardt": "lm",
    "levenberg": "levenberg",
    "gauss-newton": "gauss-newton",
    "gn": "gauss-newton",
}
_RESIDUALS = ("euler", "rotation")

_D = DH_PARAMETERS[:, 0]
_R = DH_PARAMETERS[:, 1]
_COS_ALPHA = np.cos(DH_PARAMETERS[:, 2])
_SIN_ALPHA = np.sin(DH_PARAMETERS[:, 2])
_COS_ALPHA[np.abs(_COS_ALPHA) < 1e-15] = 0.0  # exact zeros keep the tables sparse-exact


# --------------------------------------------------------------------------------------
# input checks
# --------------------------------------------------------------------------------------
def _as_joints(q, name: str = "q") -> tuple[np.ndarray, bool]:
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
    err = np.abs(R @ np.swapaxes(R, -1, -2) - np.eye(3)).max(axis=(-2, -1))
    # det R = row0 . (row1 x row2), spelled out because np.cross and np.linalg.det are slow on tiny arrays
    det = (
        R[:, 0, 0] * (R[:, 1, 1] * R[:, 2, 2] - R[:, 1, 2] * R[:, 2, 1])
        - R[:, 0, 1] * (R[:, 1, 0] * R[:, 2, 2] - R[:, 1, 2] * R[:, 2, 0])
        + R[:, 0, 2] * (R[:, 1, 0] * R[:, 2, 1] - R[:, 1, 1] * R[:, 2, 0])
    )
    bad = (err > 1e-6) | (np.abs(det - 1.0) > 1e-6)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ValueError(
            f"{name}: rotation part must be orthonormal with determinant +1 "
            f"(target {i}: max |R R^T - I| = {err.ravel()[i]:.3g}, det = {np.ravel(det)[i]:.6g})"
        )


def _as_targets(target, name: str = "target") -> tuple[np.ndarray, bool]:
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
def _link_transforms(theta: np.ndarray) -> np.ndarray:
    """Eq. (4.2) for every row of :data:`DH_PARAMETERS`; theta (N, 7) -> (N, 7, 4, 4)."""
    ct, st = np.cos(theta), np.sin(theta)
    T = np.zeros(theta.shape + (4, 4))
    T[..., 0, 0] = ct
    T[..., 0, 1] = -st * _COS_ALPHA
    T[..., 0, 2] = st * _SIN_ALPHA
    T[..., 0, 3] = _R * ct
    T[..., 1, 0] = st
    T[..., 1, 1] = ct * _COS_ALPHA
    T[..., 1, 2] = -ct * _SIN_ALPHA
    T[..., 1, 3] = _R * st
    T[..., 2, 1] = _SIN_ALPHA
    T[..., 2, 2] = _COS_ALPHA
    T[..., 2, 3] = _D
    T[..., 3, 3] = 1.0
    return T


def _frames(theta: np.ndarray) -> np.ndarray:
    """Cumulative products of eq. (4.2): (N, 8, 4, 4), frame 0 = base, frame 7 = flange."""
    links = _link_transforms(theta)
    n = theta.shape[0]
    frames = np.empty((n, N_JOINTS + 1, 4, 4))
    frames[:, 0] = np.eye(4)
    frames[:, 1] = links[:, 0]
    for k in range(1, N_JOINTS):
        frames[:, k + 1] = frames[:, k] @ links[:, k]
    return frames


def joint_frames(q) -> np.ndarray:
    """All frames of the chain of eq. (4.1) in the base frame.

    Returns shape (8, 4, 4) or (N, 8, 4, 4): entry 0 is the base, entry k-1 has
    its z-axis along joint k, entry 7 is the flange (eq. 4.3).
    """
    theta, single = _as_joints(q)
    frames = _frames(theta)
    return frames[0] if single else frames


def forward_kinematics(q) -> np.ndarray:
    """Flange pose ``f(theta)`` of eq. (4.3) in the robot base frame.

    ``q`` of shape (7,) gives a (4, 4) homogeneous matrix, (N, 7) gives (N, 4, 4).
    """
    theta, single = _as_joints(q)
    T = _frames(theta)[:, -1]
    return T[0] if single else T


# --------------------------------------------------------------------------------------
# pose vector, eq. (4.4)
# --------------------------------------------------------------------------------------
def _euler_from_rotation(R: np.ndarray) -> np.ndarray:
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
    return np.concatenate([T[..., :3, 3], _euler_from_rotation(T[..., :3, :3])], axis=-1)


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
def _geometric_jacobian_from_frames(frames: np.ndarray) -> np.ndarray:
    """(N, 8, 4, 4) frames -> (N, 6, 7) [linear; angular] flange velocity Jacobian."""
    z = frames[:, :N_JOINTS, :3, 2]  # joint k turns about z of frame k-1
    o = frames[:, :N_JOINTS, :3, 3]
    p_e = frames[:, -1:, :3, 3]
    d = p_e - o
    J = np.empty((frames.shape[0], 6, N_JOINTS))
    # z x (p_e - o) written out: np.cross costs more than the arithmetic for small N
    J[:, 0, :] = z[..., 1] * d[..., 2] - z[..., 2] * d[..., 1]
    J[:, 1, :] = z[..., 2] * d[..., 0] - z[..., 0] * d[..., 2]
    J[:, 2, :] = z[..., 0] * d[..., 1] - z[..., 1] * d[..., 0]
    J[:, 3:, :] = np.swapaxes(z, 1, 2)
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
    theta, single = _as_joints(q)
    J = _geometric_jacobian_from_frames(_frames(theta))
    return J[0] if single else J


def _pose_jacobian_from_frames(frames: np.ndarray) -> np.ndarray:
    J = _geometric_jacobian_from_frames(frames)
    J[:, 3:, :] = _euler_rate_inverse(frames[:, -1, :3, :3]) @ J[:, 3:, :]
    return J


def pose_jacobian(q) -> np.ndarray:
    """Analytic Jacobian ``J_p = dp/dtheta`` of the pose vector of eq. (4.4), (6, 7) or (N, 6, 7)."""
    theta, single = _as_joints(q)
    J = _pose_jacobian_from_frames(_frames(theta))
    return J[0] if single else J


# --------------------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------------------
def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def _vee_and_cos(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3, 3) -> 2 sin(a) u (the antisymmetric part) and cos(a) of the rotation by a about u."""
    vee = np.empty(R.shape[:-2] + (3,))
    vee[..., 0] = R[..., 2, 1] - R[..., 1, 2]
    vee[..., 1] = R[..., 0, 2] - R[..., 2, 0]
    vee[..., 2] = R[..., 1, 0] - R[..., 0, 1]
    c = 0.5 * (R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2] - 1.0)
    return vee, c


def _rotation_log(R: np.ndarray, vee: np.ndarray, c: np.ndarray, angle: np.ndarray) -> np.ndarray:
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
    vee, c = _vee_and_cos(np.swapaxes(A, -1, -2) @ B)
    # atan2 of sine and cosine stays accurate for small angles, unlike arccos of the trace
    return np.arctan2(0.5 * np.linalg.norm(vee, axis=-1), c)


def position_error(T_a, T_b) -> np.ndarray:
    """Euclidean distance [m] between the origins of two (…, 4, 4) poses."""
    A = np.asarray(T_a, dtype=float)
    B = np.asarray(T_b, dtype=float)
    return np.linalg.norm(A[..., :3, 3] - B[..., :3, 3], axis=-1)


class _Targets:
    """Target poses with what every iteration needs precomputed."""

    def __init__(self, T: np.ndarray):
        self.T = T
        self.R = T[:, :3, :3]
        self.p = T[:, :3, 3]
        self.rpy = _euler_from_rotation(self.R)

    def take(self, idx: np.ndarray) -> "_Targets":
        sub = _Targets.__new__(_Targets)
        sub.T, sub.R, sub.p, sub.rpy = self.T[idx], self.R[idx], self.p[idx], self.rpy[idx]
        return sub


def _evaluate(target: _Targets, q: np.ndarray, residual: str):
    """Everything one IK iteration needs at configurations ``q`` (N, 7).

    Returns the residual ``e = p* - p(theta)`` (N, 6), the Jacobian J of ``p``
    (so that e changes by about -J dtheta), the squared residual norm, the
    position error [m], the geodesic orientation error [rad] and the flange poses.
    """
    frames = _frames(q)
    T = frames[:, -1]
    R = T[:, :3, :3]
    e = np.empty((q.shape[0], 6))
    e[:, :3] = target.p - T[:, :3, 3]
    R_err = target.R @ np.swapaxes(R, 1, 2)  # rotation still to go, in the base frame
    vee, c = _vee_and_cos(R_err)
    angle = np.arctan2(0.5 * np.sqrt(np.einsum("ni,ni->n", vee, vee)), c)
    if residual == "euler":
        # eq. (4.4) pose-vector difference, angles wrapped so that -pi and pi coincide
        rpy = _euler_from_rotation(R)
        e[:, 3:] = _wrap(target.rpy - rpy)
        J = _pose_jacobian_from_frames(frames)
    else:
        e[:, 3:] = _rotation_log(R_err, vee, c, angle)
        J = _geometric_jacobian_from_frames(frames)
    cost = np.einsum("ni,ni->n", e, e)
    pos_err = np.sqrt(np.einsum("ni,ni->n", e[:, :3], e[:, :3]))
    return e, J, cost, pos_err, angle, T


# --------------------------------------------------------------------------------------
# inverse kinematics, eqs. (4.5)-(4.7)
# --------------------------------------------------------------------------------------
@dataclass
class IKResult:
    """Outcome of :func:`solve_ik` for one target.

    ``error`` is the norm of the residual ``|p* - p|`` of the chosen residual
    (metres and radians mixed, as in the thesis's convergence test);
    ``success`` is judged on ``position_error`` [m] and ``orientation_error``
    [rad, geodesic angle between the flange and target rotations].  ``q`` always
    lies inside [Q_MIN, Q_MAX].  For a failure ``q`` is the best end point of
    all attempts.
    """

    q: np.ndarray
    success: bool
    iterations: int
    error: float
    position_error: float
    orientation_error: float
    restarts: int
    method: str
    pose: np.ndarray = field(repr=False)


@dataclass
class IKBatchResult:
    """Outcome of :func:`solve_ik_batch`; every array has a leading axis of length N."""

    q: np.ndarray
    success: np.ndarray
    iterations: np.ndarray
    error: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    restarts: np.ndarray
    method: str
    pose: np.ndarray = field(repr=False)

    def __len__(self) -> int:
        return self.q.shape[0]

    def __getitem__(self, i: int) -> IKResult:
        return IKResult(
            q=self.q[i].copy(),
            success=bool(self.success[i]),
            iterations=int(self.iterations[i]),
            error=float(self.error[i]),
            position_error=float(self.position_error[i]),
            orientation_error=float(self.orientation_error[i]),
            restarts=int(self.restarts[i]),
            method=self.method,
            pose=self.pose[i].copy(),
        )


@dataclass
class IKIterate:
    """One iterate of eq. (4.5), as yielded by :func:`ik_iterates`."""

    iteration: int
    q: np.ndarray
    pose: np.ndarray
    error: float
    position_error: float
    orientation_error: float
    converged: bool


_DEFAULT_DAMPING = {"lm": 1e-3, "levenberg": 1e-3, "gauss-newton": 0.0}
# Marquardt's schedule keeps nu in [_NU_MIN, _NU_MAX]; reaching the ceiling means no
# damped step lowers the error any more, so the attempt has stalled.
_NU_MIN, _NU_MAX = 1e-12, 1e6


@dataclass(frozen=True)
class _Options:
    method: str
    damping: float
    adaptive: bool
    tolerance: float
    orientation_tolerance: float
    max_iterations: int
    restarts: int
    residual: str
    max_step: float


def _is_real(x) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def _is_int(x) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def _options(
    method="lm",
    damping=None,
    adaptive=True,
    tolerance=1e-6,
    orientation_tolerance=1e-5,
    max_iterations=20,
    restarts=50,
    residual="euler",
    max_step=1.0,
) -> _Options:
    key = method.lower() if isinstance(method, str) else None
    if key not in _METHOD_ALIASES:
        raise ValueError(f"unknown IK method {method!r}; accepted: {', '.join(IK_METHODS)}")
    method = _METHOD_ALIASES[key]
    if damping is None:
        damping = _DEFAULT_DAMPING[method]
    if not _is_real(damping) or not math.isfinite(damping) or damping < 0:
        raise ValueError(f"damping nu must be a finite number >= 0, got {damping!r}")
    if method == "gauss-newton" and damping != 0:
        raise ValueError(f"gauss-newton has no damping (nu = 0); got damping={damping!r}, use method='lm' or 'levenberg'")
    if method != "gauss-newton" and damping == 0 and adaptive:
        raise ValueError("adaptive damping needs an initial damping > 0; got damping=0")
    for name, value in (("tolerance", tolerance), ("orientation_tolerance", orientation_tolerance), ("max_step", max_step)):
        if not _is_real(value) or not math.isfinite(value) or value <= 0:
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    if not _is_int(max_iterations) or max_iterations < 1:
        raise ValueError(f"max_iterations must be an integer >= 1, got {max_iterations!r}")
    if not _is_int(restarts) or restarts < 0:
        raise ValueError(f"restarts must be an integer >= 0, got {restarts!r}")
    if residual not in _RESIDUALS:
        raise ValueError(f"unknown residual {residual!r}; accepted: {', '.join(_RESIDUALS)}")
    if not isinstance(adaptive, (bool, np.bool_)):
        raise ValueError(f"adaptive must be True or False, got {adaptive!r}")
    return _Options(
        method=method,
        damping=float(damping),
        adaptive=bool(adaptive) and method != "gauss-newton",
        tolerance=float(tolerance),
        orientation_tolerance=float(orientation_tolerance),
        max_iterations=int(max_iterations),
        restarts=int(restarts),
        residual=residual,
        max_step=float(max_step),
    )


def _as_rng(rng=None, seed=None) -> np.random.Generator:
    if rng is not None and seed is not None:
        raise ValueError("give either rng or seed, not both")
    if rng is None:
        if seed is not None and not _is_int(seed):
            raise ValueError(f"seed must be an integer, got {seed!r}")
        return np.random.default_rng(seed)
    if isinstance(rng, np.random.Generator):
        return rng
    if _is_int(rng):
        return np.random.default_rng(rng)
    raise ValueError(f"rng must be a numpy Generator or an integer seed, got {rng!r}")


def random_configurations(n: int, rng=None) -> np.ndarray:
    """``n`` joint configurations drawn uniformly inside [Q_MIN, Q_MAX], shape (n, 7)."""
    return _as_rng(rng).uniform(Q_MIN, Q_MAX, size=(n, N_JOINTS))


def _damped_step(J: np.ndarray, e: np.ndarray, method: str, nu: np.ndarray, free: np.ndarray | None) -> np.ndarray:
    """Joint update of eq. (4.6)/(4.7), or the pseudo-inverse step for Gauss-Newton.

    Joints with ``free == False`` are held: their Jacobian columns are removed,
    so that the remaining joints take over their share of the motion.
    """
    Jf = J if free is None else J * free[:, None, :]
    if method == "gauss-newton":
        # J^T J is singular for a redundant arm; the Moore-Penrose J^+ is the intended inverse
        return (np.linalg.pinv(Jf) @ e[:, :, None])[:, :, 0]
    JT = np.swapaxes(Jf, 1, 2)
    A = JT @ Jf
    idx = np.arange(N_JOINTS)
    if method == "lm":
        A[:, idx, idx] *= 1.0 + nu[:, None]  # eq. (4.7): J^T J + nu diag(J^T J)
    else:
        A[:, idx, idx] += nu[:, None]  # eq. (4.6): J^T J + nu I
    if free is not None:
        A[:, idx, idx] += ~free  # a held joint gets the equation 1 * dtheta_j = 0
    g = JT @ e[:, :, None]
    try:
        return np.linalg.solve(A, g)[:, :, 0]
    except np.linalg.LinAlgError:
        # nu = 0 with a rank-deficient J: fall back to the least-squares step
        return (np.linalg.pinv(A) @ g)[:, :, 0]


def _step(q: np.ndarray, J: np.ndarray, e: np.ndarray, opt: _Options, nu: np.ndarray) -> np.ndarray:
    """Next iterate of eq. (4.5), kept inside the joint limits.

    Clipping alone wastes the share of a step that pushes a joint further into
    its limit and stalls the iteration there; so joints at a limit whose step
    points outwards are held and the step is recomputed with the others (an
    active-set projection), and what overshoots is then clipped.
    """
    dq = _damped_step(J, e, opt.method, nu, None)
    at_min = q <= Q_MIN
    at_max = q >= Q_MAX
    free = None
    for _ in range(N_JOINTS):
        blocked = (at_min & (dq < 0)) | (at_max & (dq > 0))
        if free is not None:
            blocked &= free
        if not blocked.any():
            break
        free = ~blocked if free is None else free & ~blocked
        rows = np.flatnonzero(blocked.any(axis=1))
        dq[rows] = _damped_step(J[rows], e[rows], opt.method, nu[rows], free[rows])
    # a bounded joint-space step keeps undamped updates from leaping across the workspace
    norm = np.sqrt(np.einsum("ni,ni->n", dq, dq))
    too_long = norm > opt.max_step
    if too_long.any():
        dq[too_long] *= (opt.max_step / norm[too_long])[:, None]
    return np.clip(q + dq, Q_MIN, Q_MAX)


_SEED_TABLE_SIZE = 1024
_seed_table: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None


def _nearest_seeds(T_target: np.ndarray, k: int) -> np.ndarray:
    """The ``k`` configurations of a fixed table whose flange poses lie closest to each target.

    A start whose pose is already near the target is mostly inside the basin of
    the wanted solution, so the iteration converges in a few steps instead of
    wandering from a uniform random start.  Distance: position [m] plus 0.2 m per
    radian of orientation difference (a flange-to-fingertip lever of ~0.2 m).
    Returns (N, k, 7).
    """
    global _seed_table
    if _seed_table is None:
        q_tab = np.random.default_rng(20250).uniform(Q_MIN, Q_MAX, size=(_SEED_TABLE_SIZE, N_JOINTS))
        T_tab = _frames(q_tab)[:, -1]
        _seed_table = (q_tab, T_tab[:, :3, 3].copy(), T_tab[:, :3, :3].reshape(-1, 9).copy())
    q_tab, p_tab, R_tab = _seed_table
    out = np.empty((T_target.shape[0], k, N_JOINTS))
    for lo in range(0, T_target.shape[0], 256):  # chunks bound the (chunk, table) distance matrix
        Tc = T_target[lo : lo + 256]
        d_pos = np.sqrt(np.maximum(
            np.einsum("ni,ni->n", Tc[:, :3, 3], Tc[:, :3, 3])[:, None]
            - 2.0 * Tc[:, :3, 3] @ p_tab.T
            + np.einsum("si,si->s", p_tab, p_tab)[None, :],
            0.0,
        ))
        cos_angle = np.clip(0.5 * (Tc[:, :3, :3].reshape(-1, 9) @ R_tab.T - 1.0), -1.0, 1.0)
        dist = d_pos + 0.2 * np.arccos(cos_angle)
        if k < dist.shape[1]:
            nearest = np.argpartition(dist, k - 1, axis=1)[:, :k]
            nearest = np.take_along_axis(nearest, np.take_along_axis(dist, nearest, axis=1).argsort(axis=1), axis=1)
        else:  # more starts than table entries: go round the table again
            nearest = np.argsort(dist, axis=1)[:, np.arange(k) % dist.shape[1]]
        out[lo : lo + 256] = q_tab[nearest]
    return out


_BATCH_OPTIONS = (
    "method",
    "damping",
    "adaptive",
    "tolerance",
    "orientation_tolerance",
    "max_iterations",
    "restarts",
    "starts",
    "seeding",
    "residual",
    "max_step",
    "rng",
    "seed",
)


def solve_ik_batch(
    targets,
    q0=None,
    *,
    method: str = "lm",
    damping: float | None = None,
    adaptive: bool = True,
    tolerance: float = 1e-6,
    orientation_tolerance: float = 1e-5,
    max_iterations: int = 20,
    restarts: int = 50,
    starts: int | None = None,
    seeding: str = "nearest",
    residual: str = "euler",
    max_step: float = 1.0,
    rng=None,
    seed=None,
) -> IKBatchResult:
    """Solve N IK problems at once, vectorised over targets and starts.

    ``targets``: (N, 4, 4) or (N, 6); ``q0``: (7,), (N, 7) or None.  The options
    are those of :func:`solve_ik`; ``iterations`` counts vectorised rounds (one
    forward-kinematics and Jacobian evaluation per live start each).
    """
    T_target, _ = _as_targets(targets, "targets")
    n = T_target.shape[0]
    opt = _options(method, damping, adaptive, tolerance, orientation_tolerance, max_iterations, restarts, residual, max_step)
    if starts is None:
        # below ~8 problems a round costs the same however many there are, so spend it on starts
        starts = max(1, 8 // n)
    if not _is_int(starts) or starts < 1:
        raise ValueError(f"starts must be an integer >= 1 or None, got {starts!r}")
    if seeding not in ("nearest", "random"):
        raise ValueError(f"unknown seeding {seeding!r}; accepted: nearest, random")
    gen = _as_rng(rng, seed)

    # problem p = i * starts + k solves target i from start k; start 0 is q0 when given
    m = n * starts
    group = np.repeat(np.arange(n), starts)
    q = random_configurations(m, gen)
    if seeding == "nearest":
        q[:] = _nearest_seeds(T_target, starts).reshape(m, N_JOINTS)
    if q0 is not None:
        q_start, single = _as_joints(q0, "q0")
        if single:
            q_start = np.repeat(q_start, n, axis=0)
        elif q_start.shape[0] != n:
            raise ValueError(f"q0 must have shape (7,) or ({n}, 7) to match the targets, got {q_start.shape}")
        q[::starts] = np.clip(q_start, Q_MIN, Q_MAX)  # a start outside the limits is projected
    target = _Targets(T_target[group] if starts > 1 else T_target)
    tol, otol = opt.tolerance, opt.orientation_tolerance

    e, J, cost, pos_err, ori_err, _ = _evaluate(target, q, opt.residual)
    nu = np.full(m, opt.damping)
    attempt_iter = np.zeros(m, dtype=int)
    n_restarts = np.zeros(m, dtype=int)
    retired = np.zeros(m, dtype=bool)
    best_q, best_cost = q.copy(), np.full(m, np.inf)
    solved = np.zeros(n, dtype=bool)
    winner = np.zeros(n, dtype=int)
    iterations = np.zeros(n, dtype=int)

    def record(idx: np.ndarray) -> None:
        # idx ascending, so the lowest start index (q0 first) wins a tie between starts
        g = group[idx]
        new = ~solved[g]
        if new.any():
            g_new, first = np.unique(g[new], return_index=True)
            winner[g_new] = idx[new][first]
            solved[g_new] = True

    record(np.flatnonzero((pos_err <= tol) & (ori_err <= otol)))

    while True:
        live = ~retired & ~solved[group]
        if live.all():
            # every problem still runs: plain views avoid the cost of fancy indexing
            active, sub_target = slice(None), target
            iterations += 1
        else:
            active = np.flatnonzero(live)
            if active.size == 0:
                break
            sub_target = target.take(active)
            iterations[live.reshape(n, starts).any(axis=1)] += 1
        q_new = _step(q[active], J[active], e[active], opt, nu[active])
        e_new, J_new, cost_new, pe_new, oe_new, _ = _evaluate(sub_target, q_new, opt.residual)
        if opt.adaptive:
            # Marquardt's schedule: trust the Gauss-Newton model more after a step that lowered the error
            accept = cost_new < cost[active]
            nu[active] = np.where(accept, np.maximum(nu[active] * 0.1, _NU_MIN), np.minimum(nu[active] * 10.0, _NU_MAX))
            if not accept.all():
                active_acc = (np.arange(m) if isinstance(active, slice) else active)[accept]
                q_new, e_new, J_new, cost_new, pe_new, oe_new = (
                    q_new[accept], e_new[accept], J_new[accept], cost_new[accept], pe_new[accept], oe_new[accept]
                )
            else:
                active_acc = active
        else:
            active_acc = active
        q[active_acc], e[active_acc], J[active_acc] = q_new, e_new, J_new
        cost[active_acc], pos_err[active_acc], ori_err[active_acc] = cost_new, pe_new, oe_new
        converged = (pe_new <= tol) & (oe_new <= otol)
        if converged.any():
            record((np.arange(m) if isinstance(active_acc, slice) else active_acc)[converged])
        attempt_iter[active] += 1

        # attempts that ran out of iterations, or whose damping hit the ceiling, end here
        ended = np.flatnonzero(live & ((attempt_iter >= opt.max_iterations) | (nu >= _NU_MAX)))
        ended = ended[~solved[group[ended]]]
        if ended.size:
            better = cost[ended] < best_cost[ended]
            best_q[ended[better]], best_cost[ended[better]] = q[ended[better]], cost[ended[better]]
            more = n_restarts[ended] < opt.restarts
            retired[ended[~more]] = True
            again = ended[more]
            if again.size:
                q[again] = random_configurations(again.size, gen)
                e[again], J[again], cost[again], pos_err[again], ori_err[again], _ = _evaluate(
                    target.take(again), q[again], opt.residual
                )
                nu[again] = opt.damping
                attempt_iter[again] = 0
                n_restarts[again] += 1
                record(again[(pos_err[again] <= tol) & (ori_err[again] <= otol)])

    # solved targets report the winning start; the others the best end point of any attempt
    better = cost < best_cost
    best_q[better], best_cost[better] = q[better], cost[better]
    pick = np.where(solved, winner, np.argmin(best_cost.reshape(n, starts), axis=1) + np.arange(n) * starts)
    if solved.all():
        # the state of the winning starts is current: no need to evaluate again
        q_out, cost_out, pos_out, ori_out = q[pick], cost[pick], pos_err[pick], ori_err[pick]
        T_out = _frames(q_out)[:, -1]
    else:
        q_out = np.where(solved[:, None], q[pick], best_q[pick])
        _, _, cost_out, pos_out, ori_out, T_out = _evaluate(_Targets(T_target), q_out, opt.residual)
    return IKBatchResult(
        q=q_out,
        success=(pos_out <= tol) & (ori_out <= otol),
        iterations=iterations,
        error=np.sqrt(cost_out),
        position_error=pos_out,
        orientation_error=ori_out,
        restarts=n_restarts.reshape(n, starts).sum(axis=1),
        method=opt.method,
        pose=T_out,
    )


def solve_ik(target, q0=None, **options) -> IKResult:
    """Joint configuration whose flange pose reaches ``target`` (thesis Section 4.2).

    Parameters
    ----------
    target:
        4x4 homogeneous flange pose in the base frame, or the pose vector
        ``[x, y, z, roll, pitch, yaw]`` of eq. (4.4).
    q0:
        Start configuration (7,), projected onto the joint limits; ``None``
        draws a random in-limit start.
    method:
        ``"lm"`` (eq. 4.7, default), ``"levenberg"`` (eq. 4.6) or
        ``"gauss-newton"`` (nu = 0, Moore-Penrose step).
    damping:
        Damping factor nu (its initial value when ``adaptive``); default 1e-3 for
        the damped methods; Gauss-Newton takes none.
    adaptive:
        Marquardt's schedule (default True): a step that lowers ``|p* - p|^2`` is
        taken and nu shrinks tenfold, otherwise it is refused and nu grows
        tenfold; reaching nu = 1e6 ends the attempt as stalled.  ``False`` keeps
        nu fixed and takes every step, the literal reading of eqs. (4.6)/(4.7).
        Gauss-Newton always takes every step.
    tolerance, orientation_tolerance:
        Convergence thresholds on the position error [m] (default 1e-6) and the
        geodesic orientation error [rad] (default 1e-5).
    max_iterations:
        Iterations per attempt (default 20); converging attempts mostly need
        about ten, so a short attempt and a fresh start beat a long one.
    restarts:
        Further attempts from uniformly random in-limit configurations per start
        after an attempt fails (default 50).
    starts:
        Attempts run side by side, vectorised; ``None`` (default) picks 8 for a
        single target.  The first start is ``q0`` when given; of several
        converged starts the earliest (then the lowest-numbered) wins.
    residual:
        ``"euler"`` (default): the pose-vector difference of eq. (4.4) with the
        analytic Jacobian ``J_p``; ``"rotation"``: the rotation-vector
        orientation error with the geometric Jacobian (no gimbal lock).
    max_step:
        Bound on the joint-space norm of one update [rad] (default 1).
    rng, seed:
        Source of the random starts (numpy Generator or integer seed).
    """
    unknown = sorted(set(options) - set(_BATCH_OPTIONS))
    if unknown:
        raise ValueError(f"unknown IK option(s) {', '.join(unknown)}; accepted: {', '.join(_BATCH_OPTIONS)}")
    if np.shape(target) not in ((4, 4), (6,)):
        raise ValueError(
            f"target must be a 4x4 pose or a 6-vector [x, y, z, roll, pitch, yaw], got shape {np.shape(target)}"
        )
    if q0 is not None and np.shape(q0) != (N_JOINTS,):
        raise ValueError(f"q0 must have shape (7,) or be None, got shape {np.shape(q0)}")
    return solve_ik_batch(target, q0, **options)[0]


def ik_iterates(
    target,
    q0,
    *,
    method: str = "lm",
    damping: float | None = None,
    adaptive: bool = True,
    tolerance: float = 1e-6,
    orientation_tolerance: float = 1e-5,
    max_iterations: int = 100,
    residual: str = "euler",
    max_step: float = 1.0,
) -> Iterator[IKIterate]:
    """Yield the iterates of eq. (4.5) from ``q0`` towards ``target`` (Algorithm 4.1, lines 8-14).

    The start comes first (iteration 0), then every taken update, until the
    tolerances are met, ``max_iterations`` updates were tried or the damping
    reached its ceiling.  There are no restarts: the iterates are meant to be
    driven through a simulator, where a jump to a random configuration is no
    motion.  The caller breaks off the loop on a constraint violation.
    """
    T_target, single = _as_targets(target)
    if not single:
        raise ValueError(f"ik_iterates takes one target, got {T_target.shape[0]}")
    opt = _options(method, damping, adaptive, tolerance, orientation_tolerance, max_iterations, 0, residual, max_step)
    q, single_q = _as_joints(q0, "q0")
    if not single_q:
        raise ValueError(f"q0 must have shape (7,), got {np.shape(q0)}")
    tgt = _Targets(T_target)
    q = np.clip(q, Q_MIN, Q_MAX)
    e, J, cost, pe, oe, T = _evaluate(tgt, q, opt.residual)
    converged = bool(pe[0] <= opt.tolerance and oe[0] <= opt.orientation_tolerance)
    yield IKIterate(0, q[0].copy(), T[0].copy(), math.sqrt(cost[0]), float(pe[0]), float(oe[0]), converged)
    nu = np.array([opt.damping])
    for it in range(1, opt.max_iterations + 1):
        if converged:
            return
        q_new = _step(q, J, e, opt, nu)
        e_new, J_new, cost_new, pe, oe, T = _evaluate(tgt, q_new, opt.residual)
        if opt.adaptive:
            if cost_new[0] >= cost[0]:
                nu = np.minimum(nu * 10.0, _NU_MAX)
                if nu[0] >= _NU_MAX:
                    return  # stalled: no damping lowers the error from here
                continue
            nu = np.maximum(nu * 0.1, _NU_MIN)
        q, e, J, cost = q_new, e_new, J_new, cost_new
        converged = bool(pe[0] <= opt.tolerance and oe[0] <= opt.orientation_tolerance)
        yield IKIterate(it, q[0].copy(), T[0].copy(), math.sqrt(cost[0]), float(pe[0]), float(oe[0]), converged)
