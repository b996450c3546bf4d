"""C-DSAC, Cramér-based Distributional Soft Actor-Critic (thesis Chapter 3), as a Stable-Baselines3 algorithm."""

from agents.cdsac.cdsac import CDSAC, DivergenceError
from agents.cdsac.losses import cramer_gaussian, cramer_gaussian_grid, cramer_gmm
from agents.cdsac.policies import CDSACPolicy, CnnPolicy, Critic, MlpPolicy, MultiInputPolicy

__all__ = [
    "CDSAC",
    "CDSACPolicy",
    "CnnPolicy",
    "Critic",
    "DivergenceError",
    "MlpPolicy",
    "MultiInputPolicy",
    "cramer_gaussian",
    "cramer_gaussian_grid",
    "cramer_gmm",
]
