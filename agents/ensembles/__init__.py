"""Ensemble learning of thesis chapters 6 and 7, one package per method.

``dda``: DDA (Algorithm 6.1) and LPBoost, the column generation it builds on; ``master``: their LP
master problem (6.5)/(6.6) (re-exported here); ``lsb``: Latent Space Boosting (Algorithm 7.1).
Shared by both chapters: ``learners``, the VGG-style CNN base learners (Tables 6.9/6.10) whose building
blocks LSB's extractors reuse, and ``sizing``, which widens a learner to a parameter budget for the
"one big learner" baselines. The harness jobs that run them are the chapters' own
(``reproductions/ch6/task.py``, ``reproductions/ch7/task.py``).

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
