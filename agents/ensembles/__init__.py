"""Ensemble learning of thesis chapter 6: the LP master problem of LPBoost/DDA (``master``).

Submodules are imported on demand so that solving a master problem does not pull in torch.
"""

from agents.ensembles.master import (
    DEFAULT_ACTIVE_TOL,
    MasterSolution,
    MasterSolveError,
    active_set,
    solve_master,
)

__all__ = ["DEFAULT_ACTIVE_TOL", "MasterSolution", "MasterSolveError", "active_set", "solve_master"]
