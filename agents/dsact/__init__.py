"""DSAC-T, Distributional Soft Actor-Critic with Three Refinements (Duan et al., 2023), as a Stable-Baselines3 algorithm."""

from agents.dsact.dsact import DSACT
from agents.dsact.losses import clipped_target, dsact_critic_loss, gaussian_nll
from agents.dsact.policies import CnnPolicy, DSACTPolicy, MlpPolicy, MultiInputPolicy

__all__ = ["DSACT", "CnnPolicy", "DSACTPolicy", "MlpPolicy", "MultiInputPolicy", "clipped_target", "dsact_critic_loss", "gaussian_nll"]
