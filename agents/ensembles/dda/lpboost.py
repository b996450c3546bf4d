"""LPBoost (Demiriz, Bennett and Shawe-Taylor 2002) with chapter 6's learners and master problem.

Column generation on the soft-margin LP (6.5)/(6.6), the algorithm DDA builds on (thesis section
6.2.2): start from u uniform (1 / |T|), fit a learner that maximises the edge sum_j u_j y_j h(x_j)
over all of T, add it as a column, re-solve the master for (alpha, u), and repeat until no new
learner has an edge above beta + eps (6.13) or ``refinement_iters`` learners were added.

It is :func:`agents.ensembles.dda.dda` with

* no generation phase;
* the first learner fitted with the linear loss (6.18) and uniform weights: the pricing problem
  at u = 1 / |T|, where DDA fits its initial learner with the cross-entropy (6.17);
  ``linear_warmup_epochs`` of cross-entropy precede the linear loss in every learner, as in DDA LL;
* every later learner fitted on all of T with the linear loss weighted by the master's duals u
  (``variant="LL"``, ``refine_on="all"``), not on the active set R alone.

So a DDA run and an LPBoost run of the same learners differ exactly by DDA's data reduction (R
instead of T), its nonlinear loss (NL) and its generation phase. The degenerate-learner guard
of :mod:`agents.ensembles.dda` applies to both.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from agents.ensembles.dda.algorithm import DDAConfig, DDAResult, FitFn, dda
from agents.ensembles.learners import fit_base_learner


def lpboost_config(config: DDAConfig) -> DDAConfig:
    """``config`` turned into LPBoost's (see the module docstring); ``nu``, the learners'
    architecture and training settings, ``refinement_iters``, ``stop_eps``, the solver and the
    guard are kept."""
    pricing = replace(config.refinement, loss="linear", warmup_epochs=config.linear_warmup_epochs)
    return replace(config, variant="LL", use_generation_phase=False, refine_on="all",
                   initial=pricing, refinement=pricing)


def lpboost(x_train: np.ndarray, y_train: np.ndarray, config: DDAConfig = DDAConfig(),
            x_val: np.ndarray | None = None, y_val: np.ndarray | None = None, *,
            fit: FitFn = fit_base_learner, log=None) -> DDAResult:
    """Run LPBoost with the learners and master settings of ``config`` (:func:`lpboost_config`).

    The result's history has the initial learner (phase "initial") and one "refinement" row per
    column generated, as DDA's."""
    return dda(x_train, y_train, lpboost_config(config), x_val, y_val, fit=fit, log=log)
