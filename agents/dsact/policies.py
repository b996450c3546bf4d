"""Actor, target actor and twin Gaussian critics of DSAC-T (Duan et al., 2023, arXiv 2310.05858).

The actor is Stable-Baselines3's SAC actor (tanh-Gaussian, reparameterised). DSAC-T also keeps a
Polyak-averaged *target actor* π_φ̄, from which the next action a' of the target is drawn. The
critics are the batched Gaussian critics C-DSAC uses too (:class:`agents.gaussian_critic.Critic`), which output
(batch, n_critics, 2) = (Q, σ) with σ = σ_min + softplus(x) clamped at σ_max; DSAC-T's own critic
uses σ = softplus(x) (repository Jingliang-Duan/DSAC-v2, networks/mlp.py), so σ_min here is only a
floor that keeps σ > 0.

Defaults from the DSAC-T repository's MuJoCo example (example_train/dsacv2_mlp_hopper_offserial.py):
three hidden layers of 256 units with GELU for actor and critics; σ kept in [e⁻⁸, e⁸], its
``value_min_log_std``/``value_max_log_std``.
"""

from __future__ import annotations

import math
from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, CombinedExtractor, NatureCNN
from stable_baselines3.common.type_aliases import Schedule
from stable_baselines3.sac.policies import Actor, SACPolicy
from torch import nn

from agents.gaussian_critic import Critic, check_sigma_bounds

#: Bounds of the critics' standard deviation: the DSAC-T repository's log-std bounds ±8.
SIGMA_MIN = math.exp(-8.0)
SIGMA_MAX = math.exp(8.0)


class DSACTPolicy(SACPolicy):
    """Actor, target actor and twin Gaussian critics of DSAC-T.

    Parameters as :class:`stable_baselines3.sac.policies.SACPolicy`, with these differences:

    :param net_arch: Default (256, 256, 256) for actor and critics (the DSAC-T repository's MuJoCo example)
    :param activation_fn: Default GELU (the DSAC-T repository's MuJoCo example)
    :param optimizer_kwargs: Keyword arguments of the optimiser, excluding the learning rate. ``None``
        selects the fused implementation of Adam (the same update in fewer kernel launches).
    :param sigma_min: Lower bound of the critics' standard deviation (default e⁻⁸)
    :param sigma_max: Upper bound of the critics' standard deviation (default e⁸)
    """

    actor: Actor
    actor_target: Actor
    critic: Critic
    critic_target: Critic

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        activation_fn: type[nn.Module] = nn.GELU,
        *args: Any,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        sigma_min: float = SIGMA_MIN,
        sigma_max: float = SIGMA_MAX,
        **kwargs: Any,
    ):
        check_sigma_bounds(sigma_min, sigma_max)
        # Read by make_critic, which SACPolicy.__init__ calls: set before it runs.
        self.sigma_min = float(sigma_min)
        self.sigma_max = float(sigma_max)
        if optimizer_kwargs is None and optimizer_class is th.optim.Adam:
            optimizer_kwargs = {"fused": True}
        if net_arch is None:
            net_arch = [256, 256, 256]
        super().__init__(observation_space, action_space, lr_schedule, net_arch, activation_fn, *args,
                         optimizer_class=optimizer_class, optimizer_kwargs=optimizer_kwargs, **kwargs)

    def _build(self, lr_schedule: Schedule) -> None:
        super()._build(lr_schedule)
        # π_φ̄: never optimised, only Polyak-averaged towards the actor
        self.actor_target = self.make_actor(features_extractor=None)
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.actor_target.set_training_mode(False)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(sigma_min=self.sigma_min, sigma_max=self.sigma_max)
        return data

    def make_critic(self, features_extractor: BaseFeaturesExtractor | None = None) -> Critic:
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        return Critic(**critic_kwargs, distributional=True, sigma_min=self.sigma_min, sigma_max=self.sigma_max).to(self.device)


MlpPolicy = DSACTPolicy


class MultiInputPolicy(DSACTPolicy):
    """DSAC-T's policy for dictionary observations: :class:`DSACTPolicy` with ``CombinedExtractor``."""

    def __init__(self, *args: Any, features_extractor_class: type[BaseFeaturesExtractor] = CombinedExtractor, **kwargs: Any):
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)


class CnnPolicy(DSACTPolicy):
    """DSAC-T's policy for image observations: :class:`DSACTPolicy` with SB3's ``NatureCNN`` (as SAC's ``CnnPolicy``)."""

    def __init__(self, *args: Any, features_extractor_class: type[BaseFeaturesExtractor] = NatureCNN, **kwargs: Any):
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)
