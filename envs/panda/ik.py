"""Inverse kinematics of the Franka Emika Panda (thesis Section 4.2): Levenberg-Marquardt, eqs. (4.5)-(4.7).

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

Joint limits.  The solvers keep every iterate inside [Q_MIN, Q_MAX] by
projection: joints sitting at a limit whose update points outwards are held
while the step is recomputed with the other joints (an active set), and what
still overshoots is clipped.  Plain clipping alone stalls the iteration at the
limits (about half of the random-start attempts).

The forward kinematics, pose vector and Jacobians it uses are in
:mod:`envs.panda.fk`.
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from envs.panda.fk import N_JOINTS, Q_MAX, Q_MIN, as_joints, as_targets, chain_frames, is_int, lazy_rng, random_configurations
from envs.panda.lm_step import (
    IK_METHODS,
    NU_MAX,
    NU_MIN,
    Options,
    Targets,
    check_options,
    evaluate,
    jacobian,
    lm_step,
    residuals,
)

__all__ = ["IK_METHODS", "IKResult", "IKBatchResult", "IKIterate", "solve_ik", "solve_ik_batch", "ik_iterates"]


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


SEED_TABLE_SIZE = 16384
# Pose distance of the seed search: position [m] plus orientation at 0.2 m per radian (a
# flange-to-fingertip lever of ~0.2 m).  The rotations enter as flattened matrices, whose
# Frobenius distance is 2 sqrt(2) sin(angle / 2) ~ sqrt(2) angle, so this weight on them makes the
# Euclidean distance of the embedding ~ sqrt(|dp|^2 + (0.2 angle)^2).
_SEED_ROTATION_WEIGHT = 0.2 / math.sqrt(2.0)


def _seed_embedding(T: np.ndarray) -> np.ndarray:
    """(N, 4, 4) poses -> (N, 12) points [position, weighted rotation matrix] of the seed search."""
    X = np.empty((T.shape[0], 12))
    X[:, :3] = T[:, :3, 3]
    X[:, 3:] = T[:, :3, :3].reshape(-1, 9)
    X[:, 3:] *= _SEED_ROTATION_WEIGHT
    return X


@functools.lru_cache(maxsize=1)
def _seed_table() -> tuple[np.ndarray, cKDTree]:
    """A fixed table of in-limit configurations and a k-d tree over their flange poses."""
    q_tab = np.random.default_rng(20250).uniform(Q_MIN, Q_MAX, size=(SEED_TABLE_SIZE, N_JOINTS))
    return q_tab, cKDTree(_seed_embedding(chain_frames(q_tab)[:, -1]))


def nearest_seeds(T_target: np.ndarray, k: int) -> np.ndarray:
    """The ``k`` configurations of the seed table whose flange poses lie closest to each target.

    A start whose pose is already near the target is mostly inside the basin of
    the wanted solution, so the iteration converges in a few steps instead of
    wandering from a uniform random start; a larger table puts the nearest seed
    nearer (16384 entries: a median of 4 iterations against 5 with 1024), and the
    k-d tree keeps the search as cheap as a brute-force one over 1024.  Nearest
    first; more starts than table entries go round the table again.  Returns (N, k, 7).
    """
    q_tab, tree = _seed_table()
    k_found = min(k, q_tab.shape[0])
    _, nearest = tree.query(_seed_embedding(T_target), k=k_found)
    nearest = np.asarray(nearest).reshape(T_target.shape[0], k_found)
    if k_found < k:
        nearest = nearest[:, np.arange(k) % k_found]
    return q_tab[nearest]


# --------------------------------------------------------------------------------------
# multi-start solver
# --------------------------------------------------------------------------------------
def _initial_starts(
    T_target: np.ndarray, q0, starts: int, seeding: str, gen: Callable[[], np.random.Generator]
) -> np.ndarray:
    """(N * starts, 7) start configurations; row i * starts + k is start k of target i.

    Start 0 is ``q0`` when given (projected onto the joint limits); the others are the
    nearest seeds of the table (``seeding="nearest"``, nearest first) or uniform random ones.
    """
    n = T_target.shape[0]
    q = np.empty((n, starts, N_JOINTS))
    first = 0
    if q0 is not None:
        q_start, single = as_joints(q0, "q0")
        if not single and q_start.shape[0] != n:
            raise ValueError(f"q0 must have shape (7,) or ({n}, 7) to match the targets, got {q_start.shape}")
        q[:, 0] = np.clip(q_start, Q_MIN, Q_MAX)  # a start outside the limits is projected
        first = 1
    if starts > first:
        if seeding == "nearest":
            q[:, first:] = nearest_seeds(T_target, starts - first)
        else:
            q[:, first:] = random_configurations(n * (starts - first), gen()).reshape(n, starts - first, N_JOINTS)
    return q.reshape(n * starts, N_JOINTS)


class _MultiStartLM:
    """N targets, ``starts`` attempts each, iterated side by side (Algorithm 4.1 with restarts).

    Problem p = i * starts + k solves target i from start k.  One :meth:`round`
    is one LM update of every live problem; an attempt that ran out of
    iterations or stalled is restarted from a random configuration until its
    restarts are spent; a target is done once any of its problems converged.
    """

    def __init__(
        self, T_target: np.ndarray, q: np.ndarray, starts: int, opt: Options, gen: Callable[[], np.random.Generator]
    ):
        self.n, self.starts, self.opt, self.gen = T_target.shape[0], starts, opt, gen
        m = q.shape[0]
        self.group = np.repeat(np.arange(self.n), starts)
        self.target = Targets(T_target[self.group] if starts > 1 else T_target)
        self.q = q
        self.e, self.J, self.cost, self.pos_err, self.ori_err, T = evaluate(self.target, q, opt.residual)
        self.T = T.copy()  # flange poses of the current iterates (evaluate returns a view of its frames)
        self.nu = np.full(m, opt.damping)
        self.attempt_iter = np.zeros(m, dtype=int)
        self.n_restarts = np.zeros(m, dtype=int)
        self.retired = np.zeros(m, dtype=bool)
        self.best_q, self.best_cost = q.copy(), np.full(m, np.inf)
        self.solved = np.zeros(self.n, dtype=bool)
        self.winner = np.zeros(self.n, dtype=int)
        self.iterations = np.zeros(self.n, dtype=int)
        self._problems = np.arange(m)
        self._record_converged(np.arange(m), self.pos_err, self.ori_err)

    def _record_converged(self, idx: np.ndarray, pos_err: np.ndarray, ori_err: np.ndarray) -> None:
        """Mark the targets of the problems ``idx`` (ascending) that meet both tolerances as solved."""
        idx = idx[(pos_err <= self.opt.tolerance) & (ori_err <= self.opt.orientation_tolerance)]
        if idx.size == 0:
            return
        # idx ascending, so the lowest start index (q0 first) wins a tie between starts
        g = self.group[idx]
        new = ~self.solved[g]
        if np.count_nonzero(new):
            g_new, first = np.unique(g[new], return_index=True)
            self.winner[g_new] = idx[new][first]
            self.solved[g_new] = True

    def live(self) -> np.ndarray:
        return ~self.retired & ~self.solved[self.group]

    def round(self, live: np.ndarray) -> None:
        """One update of eq. (4.5) for every live problem; Marquardt's schedule decides what is kept."""
        opt = self.opt
        if np.count_nonzero(live) == live.size:
            # every problem still runs: plain views avoid the cost of fancy indexing
            active, sub_target = slice(None), self.target
            self.iterations += 1
        else:
            active = live.nonzero()[0]
            sub_target = self.target.take(active)
            self.iterations[live.reshape(self.n, self.starts).any(axis=1)] += 1
        nu = self.nu[active]
        q_new = lm_step(self.q[active], self.J[active], self.e[active], opt, nu)
        e_new, cost_new, pe_new, oe_new, T_new, frames = residuals(sub_target, q_new, opt.residual)
        kept = active
        if opt.adaptive:
            # Marquardt's schedule: trust the Gauss-Newton model more after a step that lowered the error
            accept = cost_new < self.cost[active]
            self.nu[active] = np.where(accept, np.maximum(nu * 0.1, NU_MIN), np.minimum(nu * 10.0, NU_MAX))
            if np.count_nonzero(accept) < accept.size:
                kept = (self._problems if isinstance(active, slice) else active)[accept]
                q_new, e_new, cost_new, pe_new, oe_new, T_new, frames = (
                    q_new[accept], e_new[accept], cost_new[accept], pe_new[accept], oe_new[accept], T_new[accept],
                    frames[accept],
                )
        if isinstance(kept, slice):  # every problem ran and took its step: the new arrays replace the old
            self.q, self.e, self.T = q_new, e_new, T_new
            self.cost, self.pos_err, self.ori_err = cost_new, pe_new, oe_new
        else:
            self.q[kept], self.e[kept], self.T[kept] = q_new, e_new, T_new
            self.cost[kept], self.pos_err[kept], self.ori_err[kept] = cost_new, pe_new, oe_new
        self._record_converged(self._problems if isinstance(kept, slice) else kept, pe_new, oe_new)
        self.attempt_iter[active] += 1
        if not self.solved.all():  # the Jacobian of the taken steps, unless no problem will step again
            if isinstance(kept, slice):
                self.J = jacobian(frames, opt.residual)
            elif kept.size:
                self.J[kept] = jacobian(frames, opt.residual)

    def end_attempts(self, live: np.ndarray) -> None:
        """Attempts that ran out of iterations, or whose damping hit the ceiling, end here; restart or retire them."""
        if self.attempt_iter.max() < self.opt.max_iterations and self.nu.max() < NU_MAX:
            return  # no attempt has ended (the common case, checked in two reductions)
        ended = (live & ((self.attempt_iter >= self.opt.max_iterations) | (self.nu >= NU_MAX))).nonzero()[0]
        if ended.size:
            ended = ended[~self.solved[self.group[ended]]]
        if ended.size == 0:
            return
        better = ended[self.cost[ended] < self.best_cost[ended]]
        self.best_q[better], self.best_cost[better] = self.q[better], self.cost[better]
        more = self.n_restarts[ended] < self.opt.restarts
        self.retired[ended[~more]] = True
        again = ended[more]
        if again.size:
            self.q[again] = random_configurations(again.size, self.gen())
            e, J, cost, pos_err, ori_err, T = evaluate(self.target.take(again), self.q[again], self.opt.residual)
            self.e[again], self.J[again], self.cost[again], self.pos_err[again], self.ori_err[again], self.T[again] = (
                e, J, cost, pos_err, ori_err, T
            )
            self.nu[again] = self.opt.damping
            self.attempt_iter[again] = 0
            self.n_restarts[again] += 1
            self._record_converged(again, pos_err, ori_err)

    def run(self) -> None:
        while True:
            live = self.live()
            if not np.count_nonzero(live):
                return
            self.round(live)
            self.end_attempts(live)

    def result(self, T_target: np.ndarray) -> IKBatchResult:
        """Solved targets report the winning start; the others the best end point of any attempt."""
        n, starts, opt = self.n, self.starts, self.opt
        better = self.cost < self.best_cost
        self.best_q[better], self.best_cost[better] = self.q[better], self.cost[better]
        pick = np.where(self.solved, self.winner,
                        np.argmin(self.best_cost.reshape(n, starts), axis=1) + np.arange(n) * starts)
        if self.solved.all():
            # the state of the winning starts is current: no need to evaluate again
            q_out, cost_out, pos_out, ori_out = self.q[pick], self.cost[pick], self.pos_err[pick], self.ori_err[pick]
            T_out = self.T[pick]
        else:
            q_out = np.where(self.solved[:, None], self.q[pick], self.best_q[pick])
            _, _, cost_out, pos_out, ori_out, T_out = evaluate(Targets(T_target), q_out, opt.residual)
        return IKBatchResult(
            q=q_out,
            success=(pos_out <= opt.tolerance) & (ori_out <= opt.orientation_tolerance),
            iterations=self.iterations,
            error=np.sqrt(cost_out),
            position_error=pos_out,
            orientation_error=ori_out,
            restarts=self.n_restarts.reshape(n, starts).sum(axis=1),
            method=opt.method,
            pose=T_out,
        )


# --------------------------------------------------------------------------------------
# public solvers
# --------------------------------------------------------------------------------------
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
    T_target, _ = as_targets(targets, "targets")
    n = T_target.shape[0]
    opt = check_options(method, damping, adaptive, tolerance, orientation_tolerance, max_iterations, restarts, residual, max_step)
    if starts is None:
        # below ~8 problems a round costs the same however many there are, so spend it on starts
        starts = max(1, 8 // n)
    if not is_int(starts) or starts < 1:
        raise ValueError(f"starts must be an integer >= 1 or None, got {starts!r}")
    if seeding not in ("nearest", "random"):
        raise ValueError(f"unknown seeding {seeding!r}; accepted: nearest, random")
    gen = lazy_rng(rng, seed)  # made only if a random start is drawn
    solver = _MultiStartLM(T_target, _initial_starts(T_target, q0, starts, seeding, gen), starts, opt, gen)
    solver.run()
    return solver.result(T_target)


# the keyword options of solve_ik_batch, which solve_ik passes on
_SOLVER_OPTIONS = tuple(
    name for name, par in inspect.signature(solve_ik_batch).parameters.items() if par.kind is par.KEYWORD_ONLY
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
    unknown = sorted(set(options) - set(_SOLVER_OPTIONS))
    if unknown:
        raise ValueError(f"unknown IK option(s) {', '.join(unknown)}; accepted: {', '.join(_SOLVER_OPTIONS)}")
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
    T_target, single = as_targets(target)
    if not single:
        raise ValueError(f"ik_iterates takes one target, got {T_target.shape[0]}")
    opt = check_options(method, damping, adaptive, tolerance, orientation_tolerance, max_iterations, 0, residual, max_step)
    q, single_q = as_joints(q0, "q0")
    if not single_q:
        raise ValueError(f"q0 must have shape (7,), got {np.shape(q0)}")
    tgt = Targets(T_target)
    q = np.clip(q, Q_MIN, Q_MAX)
    e, J, cost, pe, oe, T = evaluate(tgt, q, opt.residual)
    converged = bool(pe[0] <= opt.tolerance and oe[0] <= opt.orientation_tolerance)
    yield IKIterate(0, q[0].copy(), T[0].copy(), math.sqrt(cost[0]), float(pe[0]), float(oe[0]), converged)
    nu = np.array([opt.damping])
    for it in range(1, opt.max_iterations + 1):
        if converged:
            return
        q_new = lm_step(q, J, e, opt, nu)
        e_new, cost_new, pe, oe, T, frames = residuals(tgt, q_new, opt.residual)
        if opt.adaptive:
            if cost_new[0] >= cost[0]:
                nu = np.minimum(nu * 10.0, NU_MAX)
                if nu[0] >= NU_MAX:
                    return  # stalled: no damping lowers the error from here
                continue
            nu = np.maximum(nu * 0.1, NU_MIN)
        q, e, cost = q_new, e_new, cost_new
        converged = bool(pe[0] <= opt.tolerance and oe[0] <= opt.orientation_tolerance)
        if not converged:  # the next step needs it; a refused step or the last one does not
            J = jacobian(frames, opt.residual)
        yield IKIterate(it, q[0].copy(), T[0].copy(), math.sqrt(cost[0]), float(pe[0]), float(oe[0]), converged)
