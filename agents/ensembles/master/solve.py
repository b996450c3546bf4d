"""The cold solve of the master problem (6.5)/(6.6): :func:`solve_master` builds the LP from scratch on a
working set of points and adds violators until it is optimal (the maths and the speed argument are in
:mod:`agents.ensembles.master`'s docstring)."""

from __future__ import annotations

import time

import numpy as np

from agents.ensembles.master.lp import (
    FORMULATIONS,
    HIGHS_ADD_TOL,
    HIGHS_OPTIONS,
    IPM_ADD_TOL,
    SOLVERS,
    MasterSolution,
    MasterSolveError,
    check_inputs,
    initial_working_set,
    make_solution,
    negative_reduced_cost_points,
    solve_dual_highspy,
    solve_dual_lp,
    solve_primal_lp,
)

__all__ = ["solve_master"]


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
    key, form, backend = _check_options(solver, formulation, backend, working_set_factor)
    cvx_solver = SOLVERS[key][0]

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

    def solve_on(W: np.ndarray) -> tuple:
        alpha, u_W, rho, beta, obj, status = lp(A[W], lam, cvx_solver, opts)
        if alpha is None:
            raise MasterSolveError(
                f"{key} returned status {status!r} on the master problem "
                f"({W.size} points x {n} learners, nu={nu})"
            )
        return alpha, u_W, rho, beta, obj, status

    (alpha, u_W, rho, beta, obj, status), W, n_rounds = _grow_working_set(solve_on, A, W, add_tol, max_rounds)
    u = np.zeros(m)
    u[W] = u_W
    return make_solution(A, alpha, u, rho, beta, obj, lam, nu, solver=key, formulation=form, backend=backend,
                     status=str(status), t_start=t_start, n_rounds=n_rounds, working_set_size=int(W.size))


def _check_options(solver: str, formulation: str | None, backend: str, working_set_factor: float) -> tuple[str, str, str]:
    """:func:`solve_master`'s choices checked and resolved: (solver key, formulation, backend)."""
    key = str(solver).lower()
    if key not in SOLVERS:
        raise ValueError(f"solver must be one of {sorted(SOLVERS)}; got {solver!r}")
    form = SOLVERS[key][1] if formulation is None else formulation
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
    return key, form, backend


def _grow_working_set(solve_on, A: np.ndarray, W: np.ndarray, add_tol: float, max_rounds: int) -> tuple:
    """Solve on the working set W, add every outside point of negative reduced cost, repeat until there is
    none (all of T after ``max_rounds``). Returns (the last solve's result, the final W, the rounds)."""
    m = A.shape[0]
    n_rounds = 0
    while True:
        n_rounds += 1
        solved = solve_on(W)
        if W.size == m:
            break
        alpha, rho = solved[0], solved[2]
        outside = np.ones(m, dtype=bool)
        outside[W] = False
        violators = negative_reduced_cost_points(A, alpha, rho, outside, add_tol)
        if violators.size == 0:
            break
        if n_rounds >= max_rounds:
            W = np.arange(m)
        else:
            W = np.union1d(W, violators)
    return solved, W, n_rounds
