"""The master problem (6.6) kept in one HiGHS model across column generation (DDA, LPBoost):
each new learner is added to the model and the LP re-solved from the previous basis
(:class:`MasterProblem`). The cold, from-scratch solve is :func:`agents.ensembles.master.solve.solve_master`;
both give the same optimum (see the class docstring for what is and is not guaranteed about duals).
"""

from __future__ import annotations

import time

import numpy as np

from agents.ensembles.master.lp import (
    HIGHS_ADD_TOL,
    WARM_HIGHS_OPTIONS,
    MasterSolution,
    MasterSolveError,
    check_labels,
    check_nu,
    check_outputs,
    dual_lp,
    highs_optimal,
    initial_working_set,
    make_solution,
    negative_reduced_cost_points,
    new_highs,
)

__all__ = ["MasterProblem"]


class MasterProblem:
    """Master problem (6.5)/(6.6) kept in one HiGHS model while learners are added.

    Column generation (LPBoost, DDA's Algorithms 6.1-6.3) solves the master problem once per new
    learner, on the same points. A learner is a column of (6.5) and a row of (6.6); the model held
    here is (6.6), as in :func:`solve_master` (n_learners + 1 rows instead of |T|), so
    :meth:`add_column` appends one row (``addRow``) and points joining the working set are columns
    (``addCols``). HiGHS keeps its basis through both changes, and :meth:`solve` restarts the dual
    simplex from the previous optimum instead of from a slack basis: the old basis stays dual
    feasible when a row is added. Before each re-solve the working set is re-formed around the
    points a cold solve would start from (see :meth:`_rerank_working_set`), so the model stays
    as small as a cold solve's and rarely needs a second round.

    What is guaranteed: every :meth:`solve` returns an optimal vertex of the full LP on every
    learner added so far, so ``objective``, ``beta`` and ``rho - lam * sum(xi)`` equal those of a
    cold :func:`solve_master` on the same columns (to the simplex's ~1e-12). Where the optimum is
    unique (no two points tie at margin rho and no degenerate learner weights; the generic case
    for real-valued learner outputs) alpha, u and therefore the active set R (6.9) are the same
    as a cold solve's up to round-off. What is not: when the optimal face has several vertices
    (many tied margins, e.g. saturated +-1 learners), the duals u of (6.5) are not unique (nor
    alpha, where learner rows are degenerate), and the warm start may end at a different optimal
    vertex than a cold solve -- as a cold solve may itself, from another working set. R then
    still holds every point with margin below rho (u_j = lam) and no point above it (u_j = 0),
    but may differ on the tied points, by many of them; since DDA fits its next learner on R
    (and LL weights it by u), such a difference changes what that learner is trained on.

    Args:
        y: labels in {-1, +1}, shape (n_points,).
        nu: data-reduction parameter in (0, 1]; lam = 1 / (nu * n_points).
        working_set: keep only the points that can carry weight in the model (see
            :func:`solve_master`); False puts every point in the model at once.
        working_set_factor: the working set starts each solve from ceil(factor * nu |T|) +
            n_learners + 1 points: at the first solve those with the smallest mean margin over
            the learners added so far, then those with the smallest margins under the last
            weights.
        max_rounds: working-set rounds of one solve before every remaining point is added.
        highs_options: HiGHS options on top of the defaults (dual simplex, no presolve, no
            scaling, feasibility tolerances 1e-10).

    Example::

        master = MasterProblem(y, nu=0.2)
        master.add_column(h1_train)
        first = master.solve()
        master.add_column(h2_train)
        second = master.solve()      # from first's basis
        u = master.duals()           # second.u
    """

    def __init__(self, y, nu: float, *, working_set: bool = True, working_set_factor: float = 1.5,
                 max_rounds: int = 50, highs_options: dict | None = None):
        self.nu = check_nu(nu)
        y = np.asarray(y)
        if y.ndim != 1 or y.shape[0] < 1:
            raise ValueError(f"y must be a non-empty 1-D array of labels; got shape {y.shape}")
        self.y = check_labels(y, y.shape[0])
        if not working_set_factor >= 1.0:
            raise ValueError(f"working_set_factor must be >= 1; got {working_set_factor!r}")
        if int(max_rounds) < 1:
            raise ValueError(f"max_rounds must be >= 1; got {max_rounds!r}")
        self.working_set = bool(working_set)
        self.working_set_factor = float(working_set_factor)
        self.max_rounds = int(max_rounds)
        self._opts = {"highs_options": {**WARM_HIGHS_OPTIONS, **(highs_options or {})}}
        self.lam = 1.0 / (self.nu * self.n_points)
        self._A = np.empty((self.n_points, 0))  # A[j, i] = y_j h_i(x_j), one column per learner
        self._highs = None  # built by the first solve
        self._col_point = np.empty(0, dtype=np.int64)  # point of each model column; -1 for beta
        self._learner_row = np.empty(0, dtype=np.int32)  # model row of each learner's row of (6.6)
        self._sum_row = -1
        self._last: MasterSolution | None = None

    @property
    def n_points(self) -> int:
        return int(self.y.shape[0])

    @property
    def n_learners(self) -> int:
        return int(self._A.shape[1])

    @property
    def working_set_size(self) -> int:
        return int(np.count_nonzero(self._col_point >= 0))

    def add_column(self, h) -> None:
        """Add learner outputs h_i(x_j) on every training point, shape (n_points,), in [-1, 1]."""
        h = np.asarray(h, dtype=np.float64)
        if h.shape != (self.n_points,):
            raise ValueError(
                f"a learner column must hold one output per training point, shape ({self.n_points},); "
                f"got shape {h.shape}"
            )
        check_outputs(h, "h")
        a = self.y * h
        self._A = np.column_stack([self._A, a])
        if self._highs is None:
            return
        import highspy

        # sum_j a_j u_j - beta <= 0 over the model's columns (6.6)
        u_cols = np.flatnonzero(self._col_point >= 0)
        beta_col = np.flatnonzero(self._col_point < 0)
        index = np.r_[u_cols, beta_col].astype(np.int32)
        value = np.r_[a[self._col_point[u_cols]], -1.0]
        self._highs.addRow(-highspy.kHighsInf, 0.0, index.size, index, value)
        self._learner_row = np.r_[self._learner_row, self._highs.getNumRow() - 1].astype(np.int32)

    def solve(self) -> MasterSolution:
        """Optimal (6.5)/(6.6) on every learner added so far, from the previous basis if any."""
        t_start = time.perf_counter()
        m, n = self._A.shape
        if n == 0:
            raise ValueError("MasterProblem.solve needs at least one learner column; call add_column first")
        warm = self._highs is not None
        if not warm:
            self._build()
        elif self.working_set and self._last is not None:
            self._rerank_working_set(self._last.alpha)
        outside = np.ones(m, dtype=bool)
        outside[self._col_point[self._col_point >= 0]] = False
        n_rounds = iterations = 0
        while True:
            n_rounds += 1
            self._highs.run()
            iterations += int(self._highs.getInfo().simplex_iteration_count)
            failed = highs_optimal(self._highs)
            if failed is not None and warm:
                # a hot start HiGHS could not finish: once more without the old basis
                self._highs.clearSolver()
                self._highs.run()
                iterations += int(self._highs.getInfo().simplex_iteration_count)
                failed = highs_optimal(self._highs)
            if failed is not None:
                raise MasterSolveError(
                    f"highs returned status {failed!r} on the master problem "
                    f"({self.working_set_size} points x {n} learners, nu={self.nu}, warm start={warm})"
                )
            sol = self._highs.getSolution()
            row_dual = np.asarray(sol.row_dual, dtype=np.float64)
            # HiGHS minimises: multipliers of "<=" rows are <= 0, so alpha = -row_dual
            alpha = -row_dual[self._learner_row]
            rho = float(row_dual[self._sum_row])
            if not outside.any():
                break
            violators = negative_reduced_cost_points(self._A, alpha, rho, outside, HIGHS_ADD_TOL)
            if violators.size == 0:
                break
            if n_rounds >= self.max_rounds:
                violators = np.flatnonzero(outside)
            self._add_points(violators)
            outside[violators] = False
        col = np.asarray(sol.col_value, dtype=np.float64)
        u = np.zeros(m)
        points = self._col_point >= 0
        u[self._col_point[points]] = col[points]
        beta = float(col[~points][0])
        obj = float(self._highs.getInfo().objective_function_value)
        self._last = make_solution(self._A, alpha, u, rho, beta, obj, self.lam, self.nu, solver="highs",
                               formulation="dual", backend="highspy", status="optimal", t_start=t_start,
                               n_rounds=n_rounds, working_set_size=self.working_set_size, warm_start=warm,
                               simplex_iterations=iterations)
        return self._last

    def duals(self) -> np.ndarray:
        """u of the last solve: the dual weights of (6.5), one per training point (see the class
        docstring on when they are unique)."""
        if self._last is None:
            raise ValueError("MasterProblem.duals needs a solve() first")
        return self._last.u

    def _build(self) -> None:
        m, n = self._A.shape
        if self.working_set:
            W = initial_working_set(self._A, np.full(n, 1.0 / n), self.nu, self.working_set_factor)
        else:
            W = np.arange(m)
        self._highs = new_highs(self._opts)
        self._highs.passModel(dual_lp(self._A[W], self.lam))
        # dual_lp's layout: u columns of W then beta; learner rows then the row sum u = 1
        self._col_point = np.r_[W, -1].astype(np.int64)
        self._learner_row = np.arange(n, dtype=np.int32)
        self._sum_row = n

    def _rerank_working_set(self, alpha_prev: np.ndarray) -> None:
        """Hold the points a cold solve would start from, keeping the basis.

        The points are ranked as :func:`solve_master` ranks them, by their margins under the
        previous weights, but with each new learner given an equal share 1/n_learners (with
        weight 0 the points the new learner gets wrong rank too late and come back as violators,
        one more round). Points outside that set leave the model only while their u sits at
        its lower bound 0 and is nonbasic, so the basis stays a basis of the smaller model.
        Exactness does not depend on the ranking: violators are still added in :meth:`solve`.
        """
        import highspy

        m, n = self._A.shape
        n_new = n - alpha_prev.size
        a0 = np.r_[alpha_prev * (1.0 - n_new / n), np.full(n_new, 1.0 / n)]
        wanted = np.zeros(m, dtype=bool)
        wanted[initial_working_set(self._A, a0, self.nu, self.working_set_factor)] = True
        is_point = self._col_point >= 0
        status = self._highs.getBasis().col_status
        at_zero = np.fromiter((s == highspy.HighsBasisStatus.kLower for s in status), dtype=bool,
                              count=len(status))
        drop = np.flatnonzero(is_point & at_zero & ~wanted[self._col_point])
        if drop.size:
            self._highs.deleteCols(drop.size, drop.astype(np.int32))
            self._col_point = np.delete(self._col_point, drop)
        wanted[self._col_point[self._col_point >= 0]] = False
        missing = np.flatnonzero(wanted)
        if missing.size:
            self._add_points(missing)

    def _add_points(self, points: np.ndarray) -> None:
        k, n = points.size, self.n_learners
        rows = np.r_[self._learner_row, self._sum_row].astype(np.int32)
        values = np.empty((k, n + 1))
        values[:, :n] = self._A[points]
        values[:, n] = 1.0
        self._highs.addCols(k, np.zeros(k), np.zeros(k), np.full(k, self.lam), k * (n + 1),
                            (np.arange(k) * (n + 1)).astype(np.int32), np.tile(rows, k), values.ravel())
        self._col_point = np.r_[self._col_point, points].astype(np.int64)


