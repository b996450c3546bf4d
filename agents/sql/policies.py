"""Sampling network, soft Q-function and policy of soft Q-learning (Haarnoja et al., 2017).

The policy is the amortised sampler a = f_φ(ξ; s), ξ ~ N(0, I_d): an MLP of the state features and
the noise with a tanh output, trained by :class:`agents.sql.SQL` to follow the Stein variational
gradient towards the energy-based policy π(a|s) ∝ exp(Q(s, a)/α) (eqs. 13-14). A deterministic action
is f_φ(0; s), the zero-noise sample, as in the SQL authors' policy (``deterministic`` sets ξ = 0).

Defaults from the authors' MuJoCo settings (haarnoja/softqlearning, examples/mujoco_all_sql.py):
two hidden layers of 128 units for Q and f_φ, ReLU as in their ``mlp`` helper.
"""

from __future__ import annotations

from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BaseModel, BasePolicy
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import (
    BaseFeaturesExtractor,
    CombinedExtractor,
    FlattenExtractor,
    NatureCNN,
    create_mlp,
)
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn


def _check_particles(name: str, features: th.Tensor, particles: th.Tensor) -> None:
    if particles.dim() != 3 or particles.shape[0] not in (1, features.shape[0]):
        raise ValueError(f"{name}: expected (batch, n_particles, dim) with batch {features.shape[0]} or 1, got {tuple(particles.shape)}")


class SamplingNetwork(BasePolicy):
    """The sampling network f_φ(ξ; s) of SQL, a ∈ [-1, 1]^d.

    :param observation_space: Observation space
    :param action_space: Action space
    :param net_arch: Hidden layer sizes
    :param features_extractor: Network to extract features
    :param features_dim: Number of features
    :param activation_fn: Activation function
    :param normalize_images: Whether to normalize images or not, dividing by 255.0 (True by default)
    """

    action_space: spaces.Box

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        net_arch: list[int],
        features_extractor: BaseFeaturesExtractor,
        features_dim: int,
        activation_fn: type[nn.Module] = nn.ReLU,
        normalize_images: bool = True,
    ):
        super().__init__(observation_space, action_space, features_extractor=features_extractor,
                         normalize_images=normalize_images, squash_output=True)
        self.net_arch = net_arch
        self.features_dim = features_dim
        self.activation_fn = activation_fn
        self.action_dim = get_action_dim(self.action_space)
        self.f_net = nn.Sequential(*create_mlp(features_dim + self.action_dim, self.action_dim, net_arch, activation_fn, squash_output=True))

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(net_arch=self.net_arch, features_dim=self.features_dim, activation_fn=self.activation_fn,
                    features_extractor=self.features_extractor)
        return data

    def actions_for(self, obs: PyTorchObs, n_particles: int) -> th.Tensor:
        """``n_particles`` samples f_φ(ξ_j; s) per state, shape (batch, n_particles, d)."""
        features = self.extract_features(obs, self.features_extractor)
        noise = th.randn(features.shape[0], n_particles, self.action_dim, device=features.device)
        return self.f_net(th.cat([features.unsqueeze(1).expand(-1, n_particles, -1), noise], dim=2))

    def forward(self, obs: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        features = self.extract_features(obs, self.features_extractor)
        shape = (features.shape[0], self.action_dim)
        noise = th.zeros(shape, device=features.device) if deterministic else th.randn(shape, device=features.device)
        return self.f_net(th.cat([features, noise], dim=1))

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self(observation, deterministic)


class SoftQNetwork(BaseModel):
    """The soft Q-function Q_θ(s, a) of SQL, evaluated at one or many actions per state.

    :param observation_space: Observation space
    :param action_space: Action space
    :param net_arch: Hidden layer sizes
    :param features_extractor: Network to extract features
    :param features_dim: Number of features
    :param activation_fn: Activation function
    :param normalize_images: Whether to normalize images or not, dividing by 255.0 (True by default)
    """

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        net_arch: list[int],
        features_extractor: BaseFeaturesExtractor,
        features_dim: int,
        activation_fn: type[nn.Module] = nn.ReLU,
        normalize_images: bool = True,
    ):
        super().__init__(observation_space, action_space, features_extractor=features_extractor, normalize_images=normalize_images)
        action_dim = get_action_dim(self.action_space)
        self.q_net = nn.Sequential(*create_mlp(features_dim + action_dim, 1, net_arch, activation_fn))

    def forward(self, obs: PyTorchObs, actions: th.Tensor) -> th.Tensor:
        """Q at (batch, d) actions -> (batch, 1), or at (batch, n_particles, d) actions -> (batch, n_particles);
        a (1, n_particles, d) set of actions is shared by every state."""
        features = self.extract_features(obs, self.features_extractor)
        if actions.dim() == 2:
            return self.q_net(th.cat([features, actions], dim=1))
        _check_particles("SoftQNetwork", features, actions)
        n_particles = actions.shape[1]
        inputs = th.cat([features.unsqueeze(1).expand(-1, n_particles, -1), actions.expand(features.shape[0], -1, -1)], dim=2)
        return self.q_net(inputs).squeeze(-1)


class SQLPolicy(BasePolicy):
    """Sampling network, soft Q-function and its target: the networks of soft Q-learning.

    :param observation_space: Observation space
    :param action_space: Action space
    :param lr_schedule: Learning rate schedule (could be constant)
    :param net_arch: Hidden layers of both networks, or ``{"pi": [...], "qf": [...]}``; default (128, 128)
    :param activation_fn: Activation function (default ReLU)
    :param features_extractor_class: Features extractor to use.
    :param features_extractor_kwargs: Keyword arguments to pass to the features extractor.
    :param normalize_images: Whether to normalize images or not, dividing by 255.0 (True by default)
    :param optimizer_class: The optimizer to use, ``th.optim.Adam`` by default
    :param optimizer_kwargs: Additional keyword arguments, excluding the learning rate, to pass to the optimizer
    """

    actor: SamplingNetwork
    q_net: SoftQNetwork
    q_net_target: SoftQNetwork

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        features_extractor_class: type[BaseFeaturesExtractor] = FlattenExtractor,
        features_extractor_kwargs: dict[str, Any] | None = None,
        normalize_images: bool = True,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
    ):
        super().__init__(observation_space, action_space, features_extractor_class, features_extractor_kwargs,
                         optimizer_class=optimizer_class, optimizer_kwargs=optimizer_kwargs, squash_output=True,
                         normalize_images=normalize_images)
        if net_arch is None:
            net_arch = [128, 128]
        if isinstance(net_arch, dict):
            if set(net_arch) != {"pi", "qf"}:
                raise ValueError(f"net_arch as a dict needs exactly the keys 'pi' and 'qf', got {sorted(net_arch)}")
            pi_arch, qf_arch = list(net_arch["pi"]), list(net_arch["qf"])
        else:
            pi_arch = qf_arch = list(net_arch)
        self.net_arch = net_arch
        self.activation_fn = activation_fn
        self.net_args = {"observation_space": self.observation_space, "action_space": self.action_space,
                         "activation_fn": activation_fn, "normalize_images": normalize_images}
        self.pi_arch, self.qf_arch = pi_arch, qf_arch
        self._build(lr_schedule)

    def _build(self, lr_schedule: Schedule) -> None:
        self.actor = self.make_actor()
        self.actor.optimizer = self.optimizer_class(self.actor.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)  # type: ignore[call-arg]
        self.q_net = self.make_q_net()
        self.q_net_target = self.make_q_net()
        self.q_net_target.load_state_dict(self.q_net.state_dict())
        self.q_net_target.set_training_mode(False)
        self.q_net.optimizer = self.optimizer_class(self.q_net.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)  # type: ignore[call-arg]

    def _make_kwargs(self, net_arch: list[int]) -> dict[str, Any]:
        features_extractor = self.make_features_extractor()
        return {**self.net_args, "net_arch": net_arch, "features_extractor": features_extractor,
                "features_dim": features_extractor.features_dim}

    def make_actor(self) -> SamplingNetwork:
        return SamplingNetwork(**self._make_kwargs(self.pi_arch)).to(self.device)

    def make_q_net(self) -> SoftQNetwork:
        return SoftQNetwork(**self._make_kwargs(self.qf_arch)).to(self.device)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            lr_schedule=self._dummy_schedule,  # not needed for loading the policy alone
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
            features_extractor_class=self.features_extractor_class,
            features_extractor_kwargs=self.features_extractor_kwargs,
        )
        return data

    def forward(self, obs: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self._predict(obs, deterministic=deterministic)

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        return self.actor(observation, deterministic)

    def set_training_mode(self, mode: bool) -> None:
        self.actor.set_training_mode(mode)
        self.q_net.set_training_mode(mode)
        self.training = mode


MlpPolicy = SQLPolicy


class MultiInputPolicy(SQLPolicy):
    """SQL's policy for dictionary observations: :class:`SQLPolicy` with ``CombinedExtractor``."""

    def __init__(self, *args: Any, features_extractor_class: type[BaseFeaturesExtractor] = CombinedExtractor, **kwargs: Any):
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)


class CnnPolicy(SQLPolicy):
    """SQL's policy for image observations: :class:`SQLPolicy` with SB3's ``NatureCNN`` (as SAC's ``CnnPolicy``)."""

    def __init__(self, *args: Any, features_extractor_class: type[BaseFeaturesExtractor] = NatureCNN, **kwargs: Any):
        super().__init__(*args, features_extractor_class=features_extractor_class, **kwargs)
