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
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

__all__ = [
    "MasterSolution",
    "MasterSolveError",
    "SOLVERS",
    "solve_master",
    "active_set",
    "DEFAULT_ACTIVE_TOL",
]

# cvxpy name, default formulation. Both solvers are fastest on (6.6) (n_learners + 1 rows instead
# of |T|; dual simplex on (6.5) is ~10x slower). With formulation="primal" the u returned by
# Clarabel are its conic multipliers, strictly positive for every point; on (6.6) cvxpy clips the
# interior-point iterate u to its bounds, so some tiny entries come back as exactly 0.
SOLVERS = {
    "highs": ("HIGHS", "dual"),
    "clarabel": ("CLARABEL", "dual"),
}
FORMULATIONS = ("dual", "primal")

# Presolve only costs time on this LP (it has no redundant rows to remove); dual simplex keeps
# the answer a vertex, which is what makes u sparse.
_HIGHS_OPTIONS = {"solver": "simplex", "presolve": "off", "output_flag": False}

# Relative threshold of the active-set rule (6.9): u_j > tol * lam. Vertex solutions have u_j in
# {0, lam} up to a few fractional entries; interior-point solutions put ~1e-10 * lam on inactive
# points. 1e-3 separates the two by orders of magnitude on both solvers.
DEFAULT_ACTIVE_TOL = 1e-3


class MasterSolveError(RuntimeError):
    """The LP solver did not report an optimal solution of the master problem."""


@dataclass(frozen=True)
class MasterSolution:
    """Primal/dual solution of master problem (6.5)/(6.6).

    Attributes:
        alpha: learner weights, shape (n_learners,), on the simplex.
        u: dual weight of every training point, shape (n_points,), in [0, lam] up to solver
            tolerance (raw solver values: see :func:`active_set`).
        rho: soft margin of (6.5).
        beta: optimal value of (6.6) as reported by the solver.
        objective: optimal value of the formulation that was solved.
        lam: penalty lam = 1 / (nu |T|).
        nu: data-reduction parameter.
        margins: y_j * sum_i alpha_i H[j, i], shape (n_points,).
        edges: sum_j u_j y_j H[j, i] per learner, shape (n_learners,); the left side of the
            learner rows of (6.6) and of the stopping test (6.13).
        solver, formulation, backend, status: what was solved, how, and what the solver said.
        solve_time: wall time of :func:`solve_master` in seconds (model building included).
        n_rounds: LPs solved by the working-set loop.
        working_set_size: points in the last LP.
    """

    alpha: np.ndarray
    u: np.ndarray
    rho: float
    beta: float
    objective: float
    lam: float
    nu: float
    margins: np.ndarray
    edges: np.ndarray
    solver: str
    formulation: str
    backend: str
    status: str
    solve_time: float
    n_rounds: int
    working_set_size: int

    @property
    def n_points(self) -> int:
        return int(self.u.shape[0])

    @property
    def xi(self) -> np.ndarray:
        """Margin slacks of (6.5) implied by (alpha, rho)."""
        return np.maximum(0.0, self.rho - self.margins)

    @property
    def primal_objective(self) -> float:
        """Value of (6.5) at the returned (alpha, rho, xi)."""
        return float(self.rho - self.lam * self.xi.sum())

    @property
    def dual_objective(self) -> float:
        """Value of (6.6) at the returned u: the smallest feasible beta, max_i edges_i."""
        return float(self.edges.max())

    @property
    def duality_gap(self) -> float:
        return abs(self.dual_objective - self.primal_objective)


# --------------------------------------------------------------------------------------------
# input checks


def _check_inputs(H, y, nu) -> tuple[np.ndarray, np.ndarray, float]:
    try:
        nu_f = float(nu)
    except (TypeError, ValueError):
        raise ValueError(f"nu must be a number in (0, 1]; got {nu!r}") from None
    if not (0.0 < nu_f <= 1.0) or not math.isfinite(nu_f):
        raise ValueError(
            f"nu must lie in (0, 1] (lam = 1/(nu |T|) needs nu <= 1 for (6.6) to be feasible); "
            f"got nu={nu!r}"
        )
    H = np.asarray(H, dtype=np.float64)
    y = np.asarray(y)
    if H.ndim != 2:
        raise ValueError(
            f"H must be a 2-D array of shape (n_points, n_learners); got shape {H.shape}"
        )
    if H.shape[0] < 1 or H.shape[1] < 1:
        raise ValueError(
            f"H needs at least one point and one learner; got shape {H.shape}"
        )
    if y.ndim != 1 or y.shape[0] != H.shape[0]:
        raise ValueError(
            f"y must be a 1-D array with one label per row of H ({H.shape[0]}); "
            f"got shape {y.shape}"
        )
    if not np.all(np.isfinite(H)):
        bad = np.argwhere(~np.isfinite(H))[0]
        raise ValueError(
            f"H must be finite; H[{bad[0]}, {bad[1]}] = {float(H[bad[0], bad[1]])}"
        )
    if H.min() < -1.0 or H.max() > 1.0:
        raise ValueError(
            f"learner outputs H must lie in [-1, 1]; got values in [{H.min():g}, {H.max():g}]"
        )
    try:
        y_f = y.astype(np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"labels y must be -1 or +1; got dtype {y.dtype}") from None
    if not np.all(np.isin(y_f, (-1.0, 1.0))):
        bad = np.unique(y_f[~np.isin(y_f, (-1.0, 1.0))])[:5]
        raise ValueError(f"labels y must be -1 or +1; got other values {bad.tolist()}")
    return H, y_f, nu_f


# --------------------------------------------------------------------------------------------
# restricted LPs (one per formulation), both modelled in cvxpy


def _solve_dual_lp(A: np.ndarray, lam: float, cvx_solver: str, opts: dict):
    """(6.6) on the rows of A = y * H; returns alpha, u, rho, beta, objective, status."""
    k = A.shape[0]
    # Bounds (not constraints) so HiGHS receives them as column bounds instead of 2k extra rows.
    u = cp.Variable(k, bounds=[0.0, lam])
    beta = cp.Variable()
    learner_rows = A.T @ u <= beta  # (6.6), one row per base learner
    total = cp.sum(u) == 1
    prob = cp.Problem(cp.Minimize(beta), [learner_rows, total])
    prob.solve(solver=cvx_solver, **opts)
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return None, None, None, None, None, prob.status
    alpha = np.asarray(learner_rows.dual_value, dtype=np.float64).ravel()
    # cvxpy's multiplier of `sum(u) == 1` enters its Lagrangian with the opposite sign of rho.
    rho = -float(np.asarray(total.dual_value))
    return alpha, np.asarray(u.value, dtype=np.float64), rho, float(beta.value), float(prob.value), prob.status


def _solve_primal_lp(A: np.ndarray, lam: float, cvx_solver: str, opts: dict):
    """(6.5) on the rows of A = y * H; returns alpha, u, rho, beta, objective, status."""
    k, n = A.shape
    alpha = cp.Variable(n, nonneg=True)
    xi = cp.Variable(k, nonneg=True)
    rho = cp.Variable()
    margin_rows = A @ alpha + xi >= rho  # (6.5)
    simplex = cp.sum(alpha) == 1
    prob = cp.Problem(cp.Maximize(rho - lam * cp.sum(xi)), [margin_rows, simplex])
    prob.solve(solver=cvx_solver, **opts)
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        return None, None, None, None, None, prob.status
    u = np.asarray(margin_rows.dual_value, dtype=np.float64).ravel()
    beta = float(np.asarray(simplex.dual_value))
    return np.asarray(alpha.value, dtype=np.float64), u, float(rho.value), beta, float(prob.value), prob.status


def _solve_dual_highspy(A: np.ndarray, lam: float, cvx_solver: str, opts: dict):
    """(6.6) passed to HiGHS directly, skipping cvxpy's canonicalisation (~0.1 s at 3,000 x 40).

    Columns u_0..u_{k-1} in [0, lam] and beta free; rows: n_learners rows
    sum_j A[j, i] u_j - beta <= 0, then sum_j u_j = 1.
    """
    import highspy

    k, n = A.shape
    inf = highspy.kHighsInf
    h = highspy.Highs()
    for key, value in {**_HIGHS_OPTIONS, **opts.get("highs_options", {})}.items():
        h.setOptionValue(key, value)
    lp = highspy.HighsLp()
    lp.num_col_ = k + 1
    lp.num_row_ = n + 1
    lp.col_cost_ = np.r_[np.zeros(k), 1.0]
    lp.col_lower_ = np.r_[np.zeros(k), -inf]
    lp.col_upper_ = np.r_[np.full(k, lam), inf]
    lp.row_lower_ = np.r_[np.full(n, -inf), 1.0]
    lp.row_upper_ = np.r_[np.zeros(n), 1.0]
    values = np.empty((k, n + 1))
    values[:, :n] = A
    values[:, n] = 1.0
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    # k columns of n + 1 entries, then beta's n entries; start_ has num_col + 1 offsets
    lp.a_matrix_.start_ = np.r_[np.arange(k + 1) * (n + 1), k * (n + 1) + n].astype(np.int32)
    lp.a_matrix_.index_ = np.r_[np.tile(np.arange(n + 1, dtype=np.int32), k), np.arange(n, dtype=np.int32)]
    lp.a_matrix_.value_ = np.r_[values.ravel(), -np.ones(n)]
    h.passModel(lp)
    h.run()
    status = h.getModelStatus()
    if status != highspy.HighsModelStatus.kOptimal:
        return None, None, None, None, None, h.modelStatusToString(status)
    sol = h.getSolution()
    row_dual = np.asarray(sol.row_dual, dtype=np.float64)
    col = np.asarray(sol.col_value, dtype=np.float64)
    obj = float(h.getInfo().objective_function_value)
    # HiGHS minimises: multipliers of "<=" rows are <= 0, so alpha = -row_dual
    return -row_dual[:n], col[:k], float(row_dual[n]), float(col[k]), obj, "optimal"


def _project_simplex_roundoff(alpha: np.ndarray) -> np.ndarray:
    # Interior-point weights can be -1e-12 or sum to 1 +- 1e-9; clip and renormalise so that
    # callers always get a convex combination. Changes are at solver tolerance.
    alpha = np.clip(alpha, 0.0, None)
    s = alpha.sum()
    return alpha / s if s > 0 else np.full_like(alpha, 1.0 / alpha.size)


# --------------------------------------------------------------------------------------------
# public API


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
    H, y, nu = _check_inputs(H, y, nu)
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
        opts["highs_options"] = dict(_HIGHS_OPTIONS)
    if solver_options:
        opts.update(solver_options)
    if backend == "highspy":
        lp = _solve_dual_highspy
    else:
        lp = _solve_dual_lp if form == "dual" else _solve_primal_lp
    # Reduced-cost tolerance for adding points: simplex is exact to ~1e-12, interior point to ~1e-8.
    add_tol = 1e-9 if cvx_solver == "HIGHS" else 1e-7

    # (6.6) needs at least 1/lam = nu|T| points to satisfy sum u = 1 with u <= lam.
    n_needed = min(m, math.ceil(nu * m - 1e-9))
    k0 = min(m, math.ceil(working_set_factor * n_needed) + n + 1)
    if not working_set or k0 >= m:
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
        W = np.sort(np.argpartition(A @ a0, k0 - 1)[:k0])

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
        margins = A @ alpha
        outside = np.ones(m, dtype=bool)
        outside[W] = False
        violators = np.flatnonzero(outside & (margins < rho - add_tol))
        if violators.size == 0:
            break
        if n_rounds >= max_rounds:
            W = np.arange(m)
        else:
            W = np.union1d(W, violators)

    u = np.zeros(m)
    u[W] = u_W
    alpha = _project_simplex_roundoff(alpha)
    margins = A @ alpha
    edges = u @ A
    return MasterSolution(
        alpha=alpha,
        u=u,
        rho=float(rho),
        beta=float(beta),
        objective=float(obj),
        lam=lam,
        nu=nu,
        margins=margins,
        edges=edges,
        solver=key,
        formulation=form,
        backend=backend,
        status=str(status),
        solve_time=time.perf_counter() - t_start,
        n_rounds=n_rounds,
        working_set_size=int(W.size),
    )


def active_set(result: MasterSolution, tol: float = DEFAULT_ACTIVE_TOL) -> np.ndarray:
    """Indices of the active data points R of (6.9), robust to the solver.

    (6.9) defines R = {j : u_j > 0}. That is exact for a simplex (vertex) solution, where u_j is
    0 or lam except for at most n_learners + 1 fractional entries, but an interior-point solution
    gives every point a tiny positive u_j and would make almost all of T "active". The rule used
    is therefore

        R = {j : u_j > tol * lam},

    with tol = 1e-3 by default; tol = 0 reproduces the thesis's threshold phi = 0 (Table 6.8) and
    is only meaningful for simplex solutions. When several points tie at margin rho the optimal u
    is not unique: a simplex answer puts weight on some of them, an interior-point answer spreads
    it over all of them, so the two sets can then differ by the tied points.

    Args:
        result: output of :func:`solve_master`.
        tol: threshold relative to lam, in [0, 1).

    Returns:
        Sorted int64 indices into the training set.
    """
    tol_f = float(tol)
    if not (0.0 <= tol_f < 1.0):
        raise ValueError(f"tol must lie in [0, 1) (a fraction of lam); got {tol!r}")
    return np.flatnonzero(result.u > tol_f * result.lam).astype(np.int64)
