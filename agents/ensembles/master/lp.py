"""Building blocks of the LP master problem (6.5)/(6.6), shared by the cold solve
(:func:`agents.ensembles.master.solve.solve_master`) and the warm-started one
(:class:`agents.ensembles.master.warm.MasterProblem`): input checks, the solution record, the HiGHS
and cvxpy models of (6.6) and (6.5), and the working-set rules. The maths and sign conventions are
in :mod:`agents.ensembles.master`'s docstring.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import cvxpy as cp
import numpy as np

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
HIGHS_OPTIONS = {"solver": "simplex", "presolve": "off", "output_flag": False}

# MasterProblem only. Without HiGHS's scaling its re-solves take ~40 % fewer pivots at 10,000 x 40
# (the LP is already well scaled: entries in [-1, 1]). But unscaled, HiGHS's default 1e-7
# tolerances let a vertex 1e-11 short of the optimum pass on a CIFAR-10 DDA run (objective
# -2.6e-4): its fractional u differed from the cold solve's by 0.13 lam, enough to change what an
# LL learner is fitted with. At 1e-10 the warm u matched the cold u to 3e-13 lam, for ~10 % more
# pivots. solve_master keeps the options its committed results were computed with.
WARM_HIGHS_OPTIONS = {
    "simplex_scale_strategy": 0,
    "primal_feasibility_tolerance": 1e-10,
    "dual_feasibility_tolerance": 1e-10,
}

# Reduced-cost tolerance for adding points to the working set: simplex is exact to ~1e-12,
# interior point to ~1e-8.
HIGHS_ADD_TOL = 1e-9
IPM_ADD_TOL = 1e-7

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
        warm_start: True when :class:`MasterProblem` re-solved from the previous basis.
        simplex_iterations: simplex iterations of this solve where the route reports them
            (:class:`MasterProblem`), else None.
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
    warm_start: bool = False
    simplex_iterations: int | None = None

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


def check_nu(nu) -> float:
    try:
        nu_f = float(nu)
    except (TypeError, ValueError):
        raise ValueError(f"nu must be a number in (0, 1]; got {nu!r}") from None
    if not (0.0 < nu_f <= 1.0) or not math.isfinite(nu_f):
        raise ValueError(
            f"nu must lie in (0, 1] (lam = 1/(nu |T|) needs nu <= 1 for (6.6) to be feasible); "
            f"got nu={nu!r}"
        )
    return nu_f


def check_outputs(H: np.ndarray, name: str = "H") -> None:
    if not np.all(np.isfinite(H)):
        bad = np.argwhere(~np.isfinite(H))[0]
        where = ", ".join(str(int(b)) for b in bad)
        raise ValueError(f"{name} must be finite; {name}[{where}] = {float(H[tuple(bad)])}")
    if H.min() < -1.0 or H.max() > 1.0:
        raise ValueError(
            f"learner outputs {name} must lie in [-1, 1]; got values in [{H.min():g}, {H.max():g}]"
        )


def check_labels(y, n_points: int) -> np.ndarray:
    y = np.asarray(y)
    if y.ndim != 1 or y.shape[0] != n_points:
        raise ValueError(
            f"y must be a 1-D array with one label per row of H ({n_points}); "
            f"got shape {y.shape}"
        )
    try:
        y_f = y.astype(np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"labels y must be -1 or +1; got dtype {y.dtype}") from None
    if not np.all(np.isin(y_f, (-1.0, 1.0))):
        bad = np.unique(y_f[~np.isin(y_f, (-1.0, 1.0))])[:5]
        raise ValueError(f"labels y must be -1 or +1; got other values {bad.tolist()}")
    return y_f


def check_inputs(H, y, nu) -> tuple[np.ndarray, np.ndarray, float]:
    nu_f = check_nu(nu)
    H = np.asarray(H, dtype=np.float64)
    if H.ndim != 2:
        raise ValueError(
            f"H must be a 2-D array of shape (n_points, n_learners); got shape {H.shape}"
        )
    if H.shape[0] < 1 or H.shape[1] < 1:
        raise ValueError(
            f"H needs at least one point and one learner; got shape {H.shape}"
        )
    y_f = check_labels(y, H.shape[0])
    check_outputs(H)
    return H, y_f, nu_f


# --------------------------------------------------------------------------------------------
# restricted LPs (one per formulation), both modelled in cvxpy


def solve_dual_lp(A: np.ndarray, lam: float, cvx_solver: str, opts: dict):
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


def solve_primal_lp(A: np.ndarray, lam: float, cvx_solver: str, opts: dict):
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


def new_highs(opts: dict):
    import highspy

    h = highspy.Highs()
    for key, value in {**HIGHS_OPTIONS, **opts.get("highs_options", {})}.items():
        h.setOptionValue(key, value)
    return h


def dual_lp(A: np.ndarray, lam: float):
    """(6.6) on the rows of A as a HighsLp.

    Columns u_0..u_{k-1} in [0, lam], then beta (free); rows: n_learners rows
    sum_j A[j, i] u_j - beta <= 0, then sum_j u_j = 1.
    """
    import highspy

    k, n = A.shape
    inf = highspy.kHighsInf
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
    return lp


def highs_optimal(h) -> str | None:
    """None if HiGHS reports an optimum, else its model status in words."""
    import highspy

    status = h.getModelStatus()
    return None if status == highspy.HighsModelStatus.kOptimal else h.modelStatusToString(status)


def solve_dual_highspy(A: np.ndarray, lam: float, cvx_solver: str, opts: dict):
    """(6.6) passed to HiGHS directly, skipping cvxpy's canonicalisation (~0.1 s at 3,000 x 40)."""
    k, n = A.shape
    h = new_highs(opts)
    h.passModel(dual_lp(A, lam))
    h.run()
    failed = highs_optimal(h)
    if failed is not None:
        return None, None, None, None, None, failed
    sol = h.getSolution()
    row_dual = np.asarray(sol.row_dual, dtype=np.float64)
    col = np.asarray(sol.col_value, dtype=np.float64)
    obj = float(h.getInfo().objective_function_value)
    # HiGHS minimises: multipliers of "<=" rows are <= 0, so alpha = -row_dual
    return -row_dual[:n], col[:k], float(row_dual[n]), float(col[k]), obj, "optimal"


def project_simplex_roundoff(alpha: np.ndarray) -> np.ndarray:
    # Interior-point weights can be -1e-12 or sum to 1 +- 1e-9; clip and renormalise so that
    # callers always get a convex combination. Changes are at solver tolerance.
    alpha = np.clip(alpha, 0.0, None)
    s = alpha.sum()
    return alpha / s if s > 0 else np.full_like(alpha, 1.0 / alpha.size)


def initial_working_set(A: np.ndarray, a0: np.ndarray, nu: float, factor: float) -> np.ndarray:
    """The ceil(factor nu |T|) + n_learners + 1 points with the smallest margins under a0, sorted."""
    m, n = A.shape
    # (6.6) needs at least 1/lam = nu|T| points to satisfy sum u = 1 with u <= lam.
    n_needed = min(m, math.ceil(nu * m - 1e-9))
    k0 = min(m, math.ceil(factor * n_needed) + n + 1)
    if k0 >= m:
        return np.arange(m)
    return np.sort(np.argpartition(A @ a0, k0 - 1)[:k0])


def negative_reduced_cost_points(A: np.ndarray, alpha: np.ndarray, rho: float, outside: np.ndarray, tol: float) -> np.ndarray:
    """Points outside the working set whose u_j has negative reduced cost margin_j - rho."""
    return np.flatnonzero(outside & (A @ alpha < rho - tol))


def make_solution(A, alpha, u, rho, beta, obj, lam, nu, *, t_start: float, **info) -> MasterSolution:
    alpha = project_simplex_roundoff(alpha)
    return MasterSolution(
        alpha=alpha,
        u=u,
        rho=float(rho),
        beta=float(beta),
        objective=float(obj),
        lam=lam,
        nu=nu,
        margins=A @ alpha,
        edges=u @ A,
        solve_time=time.perf_counter() - t_start,
        **info,
    )


# --------------------------------------------------------------------------------------------
# public API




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

