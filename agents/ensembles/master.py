"""LP master problem of LPBoost / DDA (thesis section 6.2.2, equations (6.5), (6.6), (6.9)).

Given the outputs ``H[j, i] = h_i(x_j)`` of the current base learners on the training set and
labels ``y_j`` in {-1, +1}, the master problem finds the soft-margin-optimal convex combination
of the learners (6.5)

    max_{alpha, xi, rho}  rho - lam * sum_j xi_j
    s.t.  y_j sum_i alpha_i H[j, i] + xi_j >= rho,   alpha in simplex,  xi >= 0,

and its LP dual (6.6)

    min_{u, beta}  beta
    s.t.  sum_j u_j y_j H[j, i] <= beta  for every learner i,   sum_j u_j = 1,   0 <= u_j <= lam,

with ``lam = 1 / (nu |T|)``. Sign conventions used throughout: ``alpha >= 0`` is the dual of the
learner rows of (6.6) and ``rho`` the dual of ``sum_j u_j = 1``; ``u >= 0`` is the dual of the
margin rows of (6.5) and ``beta`` the dual of ``sum_i alpha_i = 1``. At the optimum
``rho - lam * sum(xi) = beta`` (strong duality).

Both problems are modelled with cvxpy; for the default HiGHS solve of (6.6) the same LP is also
passed to highspy directly, which is faster (see ``solve_master(backend=...)``). HiGHS (dual
simplex, the default) returns a vertex, so u is sparse with entries 0 or lam apart from at most
``n_learners + 1`` fractional ones (section 6.2.3).
Clarabel (interior point) returns a point near the analytic centre of the optimal face, whose u is
dense: its multipliers of (6.5) give every point a small positive weight (on (6.6) cvxpy clips the
iterate to the bounds, which turns part of them into exact zeros and the rest stay ~1e-9 lam).
:func:`active_set` therefore uses a threshold relative to lam rather than ``u > 0``.

Speed: the LP has one column of (6.6) per training point, but only points whose margin is at most
rho can carry weight. :func:`solve_master` therefore solves the LP on a working set of the points
with the smallest margins and adds every outside point whose reduced cost ``margin_j - rho`` is
negative until there is none; the result is an exact optimum of the full LP (the omitted u_j sit
at their lower bound 0 with non-negative reduced cost).

Column generation (DDA, LPBoost) solves the master problem once per new learner on the same
points. :class:`MasterProblem` keeps one HiGHS model for that sequence and re-solves it from the
previous basis after each :meth:`MasterProblem.add_column`; :func:`solve_master` builds the LP
from scratch every call (a cold solve).
"""

from __future__ import annotations

import time

import numpy as np

from agents.ensembles.master_lp import (
    DEFAULT_ACTIVE_TOL,
    FORMULATIONS,
    HIGHS_ADD_TOL,
    HIGHS_OPTIONS,
    IPM_ADD_TOL,
    SOLVERS,
    MasterSolution,
    MasterSolveError,
    active_set,
    check_inputs,
    initial_working_set,
    make_solution,
    negative_reduced_cost_points,
    solve_dual_highspy,
    solve_dual_lp,
    solve_primal_lp,
)
from agents.ensembles.master_warm import MasterProblem

__all__ = [
    "MasterProblem",
    "MasterSolution",
    "MasterSolveError",
    "SOLVERS",
    "solve_master",
    "active_set",
    "DEFAULT_ACTIVE_TOL",
]


def solve_master(
    H,
    y,
    nu: float,
    solver: str = "highs",
    *,
    formulation: str | None = None,
    working_set: bool = True,
    working_set_factor: float = 1.5,
    alpha0=None,
    solver_options: dict | None = None,
    max_rounds: int = 50,
    backend: str = "auto",
) -> MasterSolution:
    """Solve master problem (6.5)/(6.6) for learner outputs H and labels y.

    Args:
        H: learner outputs, shape (n_points, n_learners), entries in [-1, 1].
        y: labels in {-1, +1}, shape (n_points,).
        nu: data-reduction parameter in (0, 1]; lam = 1 / (nu * n_points) (section 6.2.3).
        solver: "highs" (dual simplex, sparse vertex duals) or "clarabel" (interior point).
        formulation: "dual" solves (6.6) and reads alpha, rho from its multipliers; "primal"
            solves (6.5) and reads u, beta from its multipliers. Default "dual" for both solvers.
        working_set: solve on the points with the smallest margins and add violators until
            optimal (exact; see module docstring). False solves the full LP in one go.
        working_set_factor: initial working set holds ceil(factor * nu |T|) + n_learners + 1
            points.
        alpha0: learner weights ranking the points for the initial working set (for DDA, the
            previous alpha padded with 0); default uniform.
        solver_options: extra keyword arguments for ``cvxpy.Problem.solve``; HiGHS options go
            in ``{"highs_options": {...}}`` (also honoured by the highspy backend).
        max_rounds: working-set rounds before falling back to the full LP.
        backend: "cvxpy" (the modelling route, any solver and formulation), "highspy" (builds
            (6.6) for HiGHS directly: solver="highs", formulation="dual" only) or "auto"
            (highspy where it applies, else cvxpy). Both routes give the same vertex; the direct
            one skips cvxpy's canonicalisation, which costs ~0.1-0.15 s of the 0.5 s budget at
            10,000 x 40 and pushed the cvxpy route past it on a loaded machine.

    Returns:
        MasterSolution.

    Raises:
        ValueError: on invalid inputs.
        MasterSolveError: if the solver does not report an optimum.
    """
    t_start = time.perf_counter()
    H, y, nu = check_inputs(H, y, nu)
    key = str(solver).lower()
    if key not in SOLVERS:
        raise ValueError(f"solver must be one of {sorted(SOLVERS)}; got {solver!r}")
    cvx_solver, default_form = SOLVERS[key]
    form = default_form if formulation is None else formulation
    if form not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {FORMULATIONS}; got {formulation!r}")
    if backend not in ("auto", "cvxpy", "highspy"):
        raise ValueError(f"backend must be 'auto', 'cvxpy' or 'highspy'; got {backend!r}")
    if backend == "auto":
        backend = "highspy" if (key, form) == ("highs", "dual") else "cvxpy"
    if backend == "highspy" and (key != "highs" or form != "dual"):
        raise ValueError(f"backend='highspy' solves (6.6) with HiGHS only; got solver={solver!r}, "
                         f"formulation={form!r}")
    if not working_set_factor >= 1.0:
        raise ValueError(f"working_set_factor must be >= 1; got {working_set_factor!r}")

    m, n = H.shape
    lam = 1.0 / (nu * m)
    A = y[:, None] * H  # A[j, i] = y_j h_i(x_j): margin contribution of learner i at point j

    opts = {}
    if cvx_solver == "HIGHS":
        opts["highs_options"] = dict(HIGHS_OPTIONS)
    if solver_options:
        opts.update(solver_options)
    if backend == "highspy":
        lp = solve_dual_highspy
    else:
        lp = solve_dual_lp if form == "dual" else solve_primal_lp
    add_tol = HIGHS_ADD_TOL if cvx_solver == "HIGHS" else IPM_ADD_TOL

    if not working_set:
        W = np.arange(m)
    else:
        if alpha0 is None:
            a0 = np.full(n, 1.0 / n)
        else:
            a0 = np.asarray(alpha0, dtype=np.float64).ravel()
            if a0.shape != (n,) or not np.all(np.isfinite(a0)):
                raise ValueError(
                    f"alpha0 must be a finite vector of length n_learners={n}; got shape {a0.shape}"
                )
        W = initial_working_set(A, a0, nu, working_set_factor)

    n_rounds = 0
    while True:
        n_rounds += 1
        alpha, u_W, rho, beta, obj, status = lp(A[W], lam, cvx_solver, opts)
        if alpha is None:
            raise MasterSolveError(
                f"{key} returned status {status!r} on the master problem "
                f"({W.size} points x {n} learners, nu={nu})"
            )
        if W.size == m:
            break
        outside = np.ones(m, dtype=bool)
        outside[W] = False
        violators = negative_reduced_cost_points(A, alpha, rho, outside, add_tol)
        if violators.size == 0:
            break
        if n_rounds >= max_rounds:
            W = np.arange(m)
        else:
            W = np.union1d(W, violators)

    u = np.zeros(m)
    u[W] = u_W
    return make_solution(A, alpha, u, rho, beta, obj, lam, nu, solver=key, formulation=form, backend=backend,
                     status=str(status), t_start=t_start, n_rounds=n_rounds, working_set_size=int(W.size))


