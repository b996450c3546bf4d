"""The Gaussian critic that C-DSAC and DSAC-T share: ``n_critics`` critics, each modelling the return
distribution as N(Q_i(s, a), σ_i(s, a)²) (a fixed-moment distribution, thesis Section 2.3.5.1),
evaluated as one batched network with stacked weights, so that the twins cost one matrix product per
layer; every layer starts from the Normal Glorot scheme w ~ N(0, 2/(n_in + n_out)) with zero biases
(Section 2.1.5.4).

It lives apart from both algorithms so that changing C-DSAC (the thesis's method) never silently
changes its peer: each algorithm's policy module imports it from here.
"""

from __future__ import annotations

import inspect

import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BaseModel
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.type_aliases import PyTorchObs
from torch import nn
from torch.nn import functional as F

from agents.onednn import stacked_linear

#: Default standard-deviation bounds [σ_min, σ_max] of the return distributions (Table 3.1).
SIGMA_MIN = 0.01
SIGMA_MAX = 1000.0


def check_sigma_bounds(sigma_min: float, sigma_max: float) -> None:
    """Raise ``ValueError`` unless 0 < sigma_min < sigma_max."""
    if not (sigma_min > 0 and sigma_max > 0):
        raise ValueError(f"sigma_min and sigma_max must be positive, got sigma_min={sigma_min!r}, sigma_max={sigma_max!r}")
    if not sigma_min < sigma_max:
        raise ValueError(
            f"sigma bounds reversed: need sigma_min < sigma_max, got sigma_min={sigma_min!r}, sigma_max={sigma_max!r}"
        )


def glorot_normal_init(module: nn.Module) -> None:
    """Normal Glorot weights and zero biases for every linear, convolutional and stacked layer."""
    for layer in module.modules():
        if isinstance(layer, nn.Linear | nn.Conv2d):
            nn.init.xavier_normal_(layer.weight)
            if layer.bias is not None:
                nn.init.zeros_(layer.bias)
        elif isinstance(layer, StackedLinear):
            layer.reset_parameters()


class StackedLinear(nn.Module):
    """``n_members`` independent linear layers applied as one batched matrix product.

    Input (n_members, batch, in_features) or, for an input shared by all members,
    (batch, in_features); output (n_members, batch, out_features).

    :param n_members: number of stacked layers (critics)
    :param in_features: input size of each layer
    :param out_features: output size of each layer
    """

    #: Multiply through oneDNN (:func:`agents.onednn.stacked_linear`) rather than ``th.baddbmm``.
    onednn = False

    def __init__(self, n_members: int, in_features: int, out_features: int):
        super().__init__()
        self.n_members = n_members
        self.in_features = in_features
        self.out_features = out_features
        self.weight = nn.Parameter(th.empty(n_members, in_features, out_features))
        self.bias = nn.Parameter(th.empty(n_members, 1, out_features))
        self.reset_parameters()

    def reset_parameters(self) -> None:
        # Each member gets its own Glorot draw; xavier_normal_ on the 3-d tensor would mistake the
        # member dimension for a fan.
        for weight in self.weight:
            nn.init.xavier_normal_(weight)
        nn.init.zeros_(self.bias)

    def forward(self, x: th.Tensor) -> th.Tensor:
        if x.dim() == 2:
            x = x.expand(self.n_members, *x.shape)
        if self.onednn:
            return stacked_linear(self.bias, x, self.weight)
        return th.baddbmm(self.bias, x, self.weight)

    def extra_repr(self) -> str:
        return f"n_members={self.n_members}, in_features={self.in_features}, out_features={self.out_features}"


class Critic(BaseModel):
    """Twin return-distribution critics Z_θi(s, a) = N(Q_i(s, a), σ_i(s, a)²) of C-DSAC.

    ``forward`` returns one tensor of shape (batch, n_critics, 2) holding the mean Q and the
    standard deviation σ; with ``distributional=False`` (SAC built from the same code) it is
    (batch, n_critics, 1) holding Q only.

    σ is kept in [sigma_min, sigma_max] by σ = min(sigma_min + softplus(x), sigma_max) on the raw
    output x: the lower bound is smooth, so σ never loses its gradient near sigma_min, where
    deterministic tasks drive it; the upper bound is a hard clamp, reached only when σ has grown to
    10³ (the loss widens σ while the mean is far from the target, so mean errors of that order).
    The thesis gives the bounds (Table 3.1) but not how they are enforced.

    :param observation_space: Observation space
    :param action_space: Action space
    :param net_arch: Hidden layer sizes of each critic
    :param features_extractor: Network to extract features
        (a CNN when using images, a nn.Flatten() layer otherwise)
    :param features_dim: Number of features
    :param activation_fn: Activation function
    :param normalize_images: Whether to normalize images or not,
         dividing by 255.0 (True by default)
    :param n_critics: Number of critics (2 for clipped double-Q)
    :param share_features_extractor: Whether the features extractor is shared or not
        between the actor and the critic (this saves computation time)
    :param distributional: Output (mean, std) per critic; ``False`` gives SAC's scalar critics
    :param sigma_min: Lower bound σ_min of the predicted standard deviation
    :param sigma_max: Upper bound σ_max of the predicted standard deviation
    """

    action_space: spaces.Box
    features_extractor: BaseFeaturesExtractor

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        net_arch: list[int],
        features_extractor: BaseFeaturesExtractor,
        features_dim: int,
        activation_fn: type[nn.Module] = nn.ReLU,
        normalize_images: bool = True,
        n_critics: int = 2,
        share_features_extractor: bool = False,
        distributional: bool = True,
        sigma_min: float = SIGMA_MIN,
        sigma_max: float = SIGMA_MAX,
    ):
        super().__init__(
            observation_space,
            action_space,
            features_extractor=features_extractor,
            normalize_images=normalize_images,
        )
        check_sigma_bounds(sigma_min, sigma_max)
        action_dim = get_action_dim(self.action_space)

        self.share_features_extractor = share_features_extractor
        self.n_critics = n_critics
        self.distributional = distributional
        self.sigma_min = float(sigma_min)
        self.sigma_max = float(sigma_max)
        self.n_outputs = 2 if distributional else 1

        # In place where the activation allows it: saves a copy of every hidden activation, and the
        # batched matrix product before it does not need its output for the backward pass.
        inplace = {"inplace": True} if "inplace" in inspect.signature(activation_fn).parameters else {}
        layers: list[nn.Module] = []
        sizes = [features_dim + action_dim, *net_arch]
        for in_features, out_features in zip(sizes[:-1], sizes[1:], strict=True):
            layers += [StackedLinear(n_critics, in_features, out_features), activation_fn(**inplace)]
        layers.append(StackedLinear(n_critics, sizes[-1], self.n_outputs))
        self.z_net = nn.Sequential(*layers)

    def forward(self, obs: PyTorchObs, action: th.Tensor) -> th.Tensor:
        # Learn the features extractor using the policy loss only
        # when the features_extractor is shared with the actor
        with th.set_grad_enabled(not self.share_features_extractor):
            features = self.extract_features(obs, self.features_extractor)
        z_input = th.cat([features, action], dim=1)
        # (n_critics, batch, n_outputs) -> (batch, n_critics, n_outputs)
        z = self.z_net(z_input).transpose(0, 1)
        if not self.distributional:
            return z
        mean, raw_sigma = z.unbind(dim=2)
        sigma = (self.sigma_min + F.softplus(raw_sigma)).clamp(max=self.sigma_max)
        return th.stack((mean, sigma), dim=2)
