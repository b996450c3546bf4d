"""One Levenberg-Marquardt update of the Panda IK (thesis eqs. (4.5)-(4.7)) and what it needs.

:func:`evaluate` gives the residual, its Jacobian and the pose errors at a batch of
configurations; :func:`lm_step` the next iterate, kept inside the joint limits;
:func:`check_options` validates the solver options once.  The solvers that loop over these
are in :mod:`envs.panda.ik`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

try:  # numpy's kernels behind np.einsum and np.linalg.solve, without their wrappers' per-call
    # dispatch and checks: an LM iteration on 8 starts costs numpy's per-call overhead, not arithmetic
    from numpy._core.multiarray import c_einsum as _einsum
    from numpy.linalg import _umath_linalg
except ImportError:  # another numpy layout: the public functions, the same numbers
    _einsum, _umath_linalg = np.einsum, None

from envs.panda.fk import (
    N_JOINTS,
    Q_MAX,
    Q_MIN,
    chain_frames,
    euler_from_rotation,
    geometric_jacobian_from_frames,
    is_int,
    pose_jacobian_from_frames,
    rotation_log,
    vee_and_cos,
    wrap_angle,
)

IK_METHODS = ("lm", "levenberg", "gauss-newton")
_METHOD_ALIASES = {
    "lm": "lm",
    "levenberg-marquardt": "lm",
    "levenberg": "levenberg",
    "gauss-newton": "gauss-newton",
    "gn": "gauss-newton",
}
_RESIDUALS = ("euler", "rotation")

class Targets:
    """Target poses with what every iteration needs precomputed."""

    def __init__(self, T: np.ndarray):
        self.T = T
        self.R = T[:, :3, :3]
        self.p = T[:, :3, 3]
        self.rpy = euler_from_rotation(self.R)

    def take(self, idx: np.ndarray) -> Targets:
        sub = Targets.__new__(Targets)
        sub.T, sub.R, sub.p, sub.rpy = self.T[idx], self.R[idx], self.p[idx], self.rpy[idx]
        return sub


def residuals(target: Targets, q: np.ndarray, residual: str):
    """The residual of one IK iteration at configurations ``q`` (N, 7), without its Jacobian.

    Returns the residual ``e = p* - p(theta)`` (N, 6), the squared residual norm, the
    position error [m], the geodesic orientation error [rad], the flange poses and the
    frames of the chain (for :func:`jacobian`).
    """
    frames = chain_frames(q)
    T = frames[:, -1]
    R = T[:, :3, :3]
    e = np.empty((q.shape[0], 6))
    e[:, :3] = target.p - T[:, :3, 3]
    R_err = target.R @ R.transpose(0, 2, 1)  # rotation still to go, in the base frame
    vee, c = vee_and_cos(R_err)
    angle = np.arctan2(0.5 * np.sqrt(_einsum("ni,ni->n", vee, vee)), c)
    if residual == "euler":
        # eq. (4.4) pose-vector difference, angles wrapped so that -pi and pi coincide
        e[:, 3:] = wrap_angle(target.rpy - euler_from_rotation(R))
    else:
        e[:, 3:] = rotation_log(R_err, vee, c, angle)
    cost = _einsum("ni,ni->n", e, e)
    pos_err = np.sqrt(_einsum("ni,ni->n", e[:, :3], e[:, :3]))
    return e, cost, pos_err, angle, T, frames


def jacobian(frames: np.ndarray, residual: str) -> np.ndarray:
    """The Jacobian J of ``p`` for :func:`residuals`' frames: ``e`` changes by about ``-J dtheta``.

    The analytic ``J_p`` of eq. (4.4) for the ``"euler"`` residual, the geometric one for ``"rotation"``.
    """
    return pose_jacobian_from_frames(frames) if residual == "euler" else geometric_jacobian_from_frames(frames)


def evaluate(target: Targets, q: np.ndarray, residual: str):
    """Everything one IK iteration needs at configurations ``q`` (N, 7).

    Returns the residual ``e = p* - p(theta)`` (N, 6), the Jacobian J of ``p``
    (so that e changes by about -J dtheta), the squared residual norm, the
    position error [m], the geodesic orientation error [rad] and the flange poses.
    """
    e, cost, pos_err, angle, T, frames = residuals(target, q, residual)
    return e, jacobian(frames, residual), cost, pos_err, angle, T


_DEFAULT_DAMPING = {"lm": 1e-3, "levenberg": 1e-3, "gauss-newton": 0.0}
# Marquardt's schedule keeps nu in [NU_MIN, NU_MAX]; reaching the ceiling means no
# damped step lowers the error any more, so the attempt has stalled.
NU_MIN, NU_MAX = 1e-12, 1e6


@dataclass(frozen=True)
class Options:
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


def check_options(
    method="lm",
    damping=None,
    adaptive=True,
    tolerance=1e-6,
    orientation_tolerance=1e-5,
    max_iterations=20,
    restarts=50,
    residual="euler",
    max_step=1.0,
) -> Options:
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
    if not is_int(max_iterations) or max_iterations < 1:
        raise ValueError(f"max_iterations must be an integer >= 1, got {max_iterations!r}")
    if not is_int(restarts) or restarts < 0:
        raise ValueError(f"restarts must be an integer >= 0, got {restarts!r}")
    if residual not in _RESIDUALS:
        raise ValueError(f"unknown residual {residual!r}; accepted: {', '.join(_RESIDUALS)}")
    if not isinstance(adaptive, (bool, np.bool_)):
        raise ValueError(f"adaptive must be True or False, got {adaptive!r}")
    return Options(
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


def _normal_equations(J: np.ndarray, e: np.ndarray, method: str, nu: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``A dtheta = g`` of eq. (4.7) (``A = J^T J + nu diag(J^T J)``) or eq. (4.6) (``J^T J + nu I``), ``g = J^T e``."""
    JT = J.transpose(0, 2, 1)
    A = JT @ J
    diagonal = A.reshape(-1, N_JOINTS * N_JOINTS)[:, :: N_JOINTS + 1]  # a view: faster than fancy indexing
    if method == "lm":
        diagonal *= 1.0 + nu[:, None]
    else:
        diagonal += nu[:, None]
    return A, JT @ e[:, :, None]


def _raise_singular(err, flag):
    raise np.linalg.LinAlgError("Singular matrix")


def _solve(A: np.ndarray, g: np.ndarray) -> np.ndarray:
    try:
        if _umath_linalg is None:
            return np.linalg.solve(A, g)[:, :, 0]
        # what np.linalg.solve does for float64 stacks, from its errstate on
        with np.errstate(call=_raise_singular, invalid="call", over="ignore", divide="ignore", under="ignore"):
            return _umath_linalg.solve(A, g, signature="dd->d")[:, :, 0]
    except np.linalg.LinAlgError:
        # nu = 0 with a rank-deficient J: fall back to the least-squares step
        return (np.linalg.pinv(A) @ g)[:, :, 0]


def _held(A: np.ndarray, g: np.ndarray, free: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The system with the joints ``free == False`` held: their columns of J removed, 1 * dtheta_j = 0 instead.

    Equal to rebuilding it from ``J * free`` (the products of free columns are the same numbers),
    without a second pass over J.
    """
    A = A * (free[:, :, None] & free[:, None, :])
    A.reshape(-1, N_JOINTS * N_JOINTS)[:, :: N_JOINTS + 1] += ~free
    return A, g * free[:, :, None]


def _pseudo_inverse_step(J: np.ndarray, e: np.ndarray, free: np.ndarray | None) -> np.ndarray:
    # J^T J is singular for a redundant arm; the Moore-Penrose J^+ is the intended inverse
    Jf = J if free is None else J * free[:, None, :]
    return (np.linalg.pinv(Jf) @ e[:, :, None])[:, :, 0]


def lm_step(q: np.ndarray, J: np.ndarray, e: np.ndarray, opt: Options, nu: np.ndarray) -> np.ndarray:
    """Next iterate of eq. (4.5), kept inside the joint limits.

    Clipping alone wastes the share of a step that pushes a joint further into
    its limit and stalls the iteration there; so joints at a limit whose step
    points outwards are held and the step is recomputed with the others (an
    active-set projection), and what overshoots is then clipped.
    """
    gauss_newton = opt.method == "gauss-newton"
    if gauss_newton:
        dq = _pseudo_inverse_step(J, e, None)
    else:
        A, g = _normal_equations(J, e, opt.method, nu)
        dq = _solve(A, g)
    # +1 at an upper limit, -1 at a lower one: a joint is blocked where its step has that sign
    outward = (q >= Q_MAX).astype(np.int8) - (q <= Q_MIN)
    free = None
    for _ in range(N_JOINTS):
        blocked = outward * dq > 0
        if free is not None:
            blocked &= free
        if not np.count_nonzero(blocked):
            break
        free = ~blocked if free is None else free & ~blocked
        rows = blocked.any(axis=1).nonzero()[0]
        if gauss_newton:
            dq[rows] = _pseudo_inverse_step(J[rows], e[rows], free[rows])
        else:
            dq[rows] = _solve(*_held(A[rows], g[rows], free[rows]))
    # a bounded joint-space step keeps undamped updates from leaping across the workspace
    norm = np.sqrt(_einsum("ni,ni->n", dq, dq))
    too_long = norm > opt.max_step
    if np.count_nonzero(too_long):
        dq[too_long] *= (opt.max_step / norm[too_long])[:, None]
    return np.minimum(np.maximum(q + dq, Q_MIN), Q_MAX)  # np.clip, without its wrapper's overhead
