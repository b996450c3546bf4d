"""Latent Space Boosting, thesis chapter 7 (Algorithm 7.1).

``algorithm``: :class:`LatentSpaceBoosting` (the loop of Algorithm 7.1), the partition of T and the
misclassified set; ``config``: :class:`LSBConfig` and the checks every part shares; ``learners``: the
extractors, heads and combination MLP and how each is fitted ((7.2)-(7.4)).
"""

from agents.ensembles.lsb.algorithm import LatentSpaceBoosting, StepRecord, misclassified_indices, partition
from agents.ensembles.lsb.config import (
    DIVERSITY_NORMS,
    DIVERSITY_PARAMS,
    EXTRACTORS,
    PARTITIONS,
    ROLE_COMBINER,
    ROLE_DIVERSE,
    ROLE_INITIAL,
    ROLE_PARTITION,
    ROLE_SINGLE,
    LSBConfig,
    check_data,
    check_positive_int,
    derive_seed,
)
from agents.ensembles.lsb.learners import (
    LatentLearner,
    build_combiner,
    build_extractor,
    build_head,
    diversity_term,
    fit_combiner,
    fit_latent_learner,
    fit_single_learner,
    freeze,
    latent_features,
    mean_parameters,
    squared_distance,
)

__all__ = [
    "LatentSpaceBoosting", "StepRecord", "misclassified_indices", "partition",
    "DIVERSITY_NORMS", "DIVERSITY_PARAMS", "EXTRACTORS", "PARTITIONS", "ROLE_COMBINER", "ROLE_DIVERSE",
    "ROLE_INITIAL", "ROLE_PARTITION", "ROLE_SINGLE", "LSBConfig", "check_data", "check_positive_int", "derive_seed",
    "LatentLearner", "build_combiner", "build_extractor", "build_head", "diversity_term", "fit_combiner",
    "fit_latent_learner", "fit_single_learner", "freeze", "latent_features", "mean_parameters", "squared_distance",
]
