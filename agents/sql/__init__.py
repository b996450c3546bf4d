"""Soft Q-learning (Haarnoja et al., 2017) with its amortised Stein variational sampler, as a Stable-Baselines3 algorithm."""

from agents.sql.losses import adaptive_rbf_kernel, soft_value, svgd_direction
from agents.sql.policies import CnnPolicy, MlpPolicy, MultiInputPolicy, SamplingNetwork, SoftQNetwork, SQLPolicy
from agents.sql.sql import SQL

__all__ = ["SQL", "CnnPolicy", "MlpPolicy", "MultiInputPolicy", "SQLPolicy", "SamplingNetwork", "SoftQNetwork", "adaptive_rbf_kernel",
           "soft_value", "svgd_direction"]
