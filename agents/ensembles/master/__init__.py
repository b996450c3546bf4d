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

from agents.ensembles.master.lp import (
    DEFAULT_ACTIVE_TOL,
    SOLVERS,
    MasterSolution,
    MasterSolveError,
    active_set,
)
from agents.ensembles.master.solve import solve_master
from agents.ensembles.master.warm import MasterProblem

__all__ = [
    "MasterProblem",
    "MasterSolution",
    "MasterSolveError",
    "SOLVERS",
    "solve_master",
    "active_set",
    "DEFAULT_ACTIVE_TOL",
]
