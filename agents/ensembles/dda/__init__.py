"""DDA, the data-reduction ensemble learning algorithm of thesis chapter 6 (Algorithms 6.1-6.3), and
LPBoost, the column generation it builds on, with the same learners and master problem.

``algorithm``: Algorithm 6.1 (:func:`dda`), its configuration, records and building blocks (diversity
(6.12), error-based bootstrapping (Algorithm 6.2), the degenerate-learner check); ``lpboost``: LPBoost
as a configuration of the same loop. The CNN base learners are :mod:`agents.ensembles.learners`, the
LP master problem :mod:`agents.ensembles.master`.
"""

from agents.ensembles.dda.algorithm import (
    DEGENERATE_ACTIONS,
    DEGENERATE_CLASS_FRAC,
    DEGENERATE_STD,
    GENERATION_STOPS,
    REFINE_ON,
    VARIANTS,
    DDAConfig,
    DDAResult,
    DegenerateLearnerError,
    FitFn,
    IterationRecord,
    LearnerRecord,
    average_diversity,
    bootstrap_data,
    dda,
    diversity,
    ensemble_scores,
    learner_diagnostics,
    misclassified,
)
from agents.ensembles.dda.lpboost import lpboost, lpboost_config

__all__ = [
    "DEGENERATE_ACTIONS", "DEGENERATE_CLASS_FRAC", "DEGENERATE_STD", "GENERATION_STOPS", "REFINE_ON", "VARIANTS",
    "DDAConfig", "DDAResult", "DegenerateLearnerError", "FitFn", "IterationRecord", "LearnerRecord",
    "average_diversity", "bootstrap_data", "dda", "diversity", "ensemble_scores", "learner_diagnostics",
    "misclassified", "lpboost", "lpboost_config",
]
