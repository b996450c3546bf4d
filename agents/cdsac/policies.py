"""Actor, twin Gaussian critics and policy of C-DSAC (thesis Section 3.3).

The actor is Stable-Baselines3's SAC actor (reparameterised tanh-Gaussian policy, eq. 3.11). The
critic models each return distribution as N(Q_i(s, a), σ_i(s, a)²) (a fixed-moment distribution,
Section 2.3.5.1); the ``n_critics`` critics (two: clipped double-Q, Section 2.1.5.1) are evaluated
as one batched network with stacked weights, so both cost one matrix product per layer.

Every layer starts from the Normal Glorot scheme w ~ N(0, 2/(n_in + n_out)) with zero biases
(Section 2.1.5.4).
"""

from __future__ import annotations

from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, CombinedExtractor, NatureCNN
from stable_baselines3.common.type_aliases import Schedule
from stable_baselines3.sac.policies import Actor, SACPolicy

from agents.gaussian_critic import (  # noqa: F401  (C-DSAC's names, as before the critic was shared)
    SIGMA_MAX,
    SIGMA_MIN,
    Critic,
    StackedLinear,
    check_sigma_bounds,
    glorot_normal_init,
)


class CDSACPolicy(SACPolicy):
    """Actor and twin Gaussian critics of C-DSAC: SB3's SAC policy with :class:`Critic` in place of
    SAC's scalar critics, Normal Glorot initialisation and the thesis's default layer sizes.

    Parameters as :class:`stable_baselines3.sac.policies.SACPolicy`, with these differences:

    :param net_arch: Default: actor (256, 256), critic (256, 255) (Table 3.1: one unit fewer in the
        last hidden layer pays for the σ output), or critic (256, 256) when ``distributional=False``.
    :param optimizer_kwargs: Keyword arguments of the optimiser, excluding the learning rate. ``None``
        selects the fused implementation of Adam (the same update in fewer kernel launches).
    :param distributional: Gaussian return-distribution critics (C-DSAC); ``False`` gives SAC's
        scalar critics from the same code (thesis Section 3.5.3)
    :param sigma_min: Lower bound σ_min of the critics' standard deviation (Table 3.1: 0.01)
    :param sigma_max: Upper bound σ_max of the critics' standard deviation (Table 3.1: 1000)
    """

    actor: Actor
    critic: Critic
    critic_target: Critic

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        *args: Any,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        distributional: bool = True,
        sigma_min: float = SIGMA_MIN,
        sigma_max: float = SIGMA_MAX,
        **kwargs: Any,
    ):
        check_sigma_bounds(sigma_min, sigma_max)
        # Read by make_critic, which SACPolicy.__init__ calls: set before it runs.
        self.distributional = bool(distributional)
        self.sigma_min = float(sigma_min)
        self.sigma_max = float(sigma_max)
        if optimizer_kwargs is None and optimizer_class is th.optim.Adam:
            optimizer_kwargs = {"fused": True}
        if net_arch is None:
            net_arch = {"pi": [256, 256], "qf": [256, 255] if distributional else [256, 256]}
        super().__init__(observation_space, action_space, lr_schedule, net_arch, *args,
                         optimizer_class=optimizer_class, optimizer_kwargs=optimizer_kwargs, **kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(distributional=self.distributional, sigma_min=self.sigma_min, sigma_max=self.sigma_max)
        return data

    def make_actor(self, features_extractor: BaseFeaturesExtractor | None = None) -> Actor:
        actor = super().make_actor(features_extractor)
        glorot_normal_init(actor)
        return actor

    def make_critic(self, features_extractor: BaseFeaturesExtractor | None = None) -> Critic:
        critic_kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        critic = Critic(**critic_kwargs, distributional=self.distributional, sigma_min=self.sigma_min, sigma_max=self.sigma_max)
        glorot_normal_init(critic)
        return critic.to(self.device)


MlpPolicy = CDSACPolicy


class MultiInputPolicy(CDSACPolicy):
    """C-DSAC's policy for dictionary observations: :class:`CDSACPolicy` with ``CombinedExtractor``."""

    def __init__(self, *args: Any, features_extractor_class: type[BaseFeaturesExtractor] = CombinedExtractor, **kwargs: Any):
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)


class CnnPolicy(CDSACPolicy):
    """C-DSAC's policy for image observations: :class:`CDSACPolicy` with SB3's ``NatureCNN`` (as SAC's ``CnnPolicy``)."""

    def __init__(self, *args: Any, features_extractor_class: type[BaseFeaturesExtractor] = NatureCNN, **kwargs: Any):
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)
