"""SB3's Gaussian actor-critic policy, and TD3's policy, with per-dimension bounds (issue 37's H11, the open command's reach).

SB3's :class:`~stable_baselines3.common.policies.ActorCriticPolicy` draws actions from a Gaussian whose mean is
unbounded and clips the draw to the action box. A dimension that is pushed to one end of the box for long (the
gripper's close command while the cube is carried) drifts its mean past the bound, where the clip hides it: the
gripper's mean reached -1.9 with std 0.26 in the PPO-IK claim arm, so "open" (> 0) was a 7-sigma draw.

:class:`BoundedMeanPolicy` takes, through ``policy_kwargs`` (SB3's convention):

- ``tanh_mean_dims``: action dimensions whose mean is ``tanh`` of the network's output, so it stays in (-1, 1)
  and a draw across the box's middle stays within a few std of any mean the policy can reach; the others as SB3's.
  Near the bound tanh passes on little of the gradient (2 % at a mean of -0.99), which is where a policy that
  has learnt to hold its gripper closed keeps it;
- ``clip_mean_dims``: action dimensions whose mean is the network's output clipped to [-1, 1], with a one-sided
  gradient: inside the box it is the identity's (all of it), and outside it only the part that pulls the output
  back towards the box is passed on, so that the output does not drift past the bound where the clip would hide it,
  and a mean at the bound moves back at the full gradient's pace (issue 37's H11 (b)). The true gradient of a clip
  is zero outside; this is a projected parameterisation, not the clip's derivative;
- ``fixed_std``: one entry per action dimension, a std that is kept (not learnt) or ``None`` for SB3's learnt
  one (initialised from ``log_std_init`` as usual).

All three default to off, and then the policy is SB3's in every number: the same draws for the same seed. A config
names it by import path (``policy: "agents.bounded_policy:BoundedMeanPolicy"``); save and load round-trip the
options, as SB3 stores a policy's constructor arguments.

:class:`BoundedTD3Policy` is TD3's policy (also TD3's in every number when off) with ``clip_action_dims``: TD3's
actor ends in tanh, and its gripper output saturates as PPO's tanh-bounded mean did; on these dimensions the
final tanh is replaced by the same clip with a one-sided gradient.
"""

from __future__ import annotations

import math

import torch
from stable_baselines3.common.distributions import DiagGaussianDistribution
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.td3.policies import TD3Policy
from torch import nn


class _TanhOn(nn.Module):
    """``tanh`` on the chosen last-axis entries of a tensor, the identity on the rest."""

    def __init__(self, dims: list[int], size: int):
        super().__init__()
        mask = torch.zeros(size, dtype=torch.bool)
        mask[dims] = True
        self.register_buffer("mask", mask, persistent=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.where(self.mask, torch.tanh(x), x)


def _check_dims(name: str, dims: list[int], n: int) -> None:
    bad = [d for d in dims if not 0 <= d < n]
    if bad:
        raise ValueError(f"{name} {bad} outside the action's {n} dimensions (0 to {n - 1})")


class _ClipBack(torch.autograd.Function):
    """Clip to [-1, 1] where ``mask`` holds; backward passes the gradient inside the box and, outside it, only where
    a descent step moves the value back towards the box (``grad < 0`` below -1, ``grad > 0`` above 1)."""

    @staticmethod
    def forward(ctx, x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        ctx.save_for_backward(x, mask)
        return torch.where(mask, x.clamp(-1.0, 1.0), x)

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        x, mask = ctx.saved_tensors
        outward = mask & (((x < -1.0) & (grad > 0)) | ((x > 1.0) & (grad < 0)))
        return torch.where(outward, torch.zeros_like(grad), grad), None


class _ClipOn(_TanhOn):
    """:class:`_ClipBack` on the chosen last-axis entries of a tensor, the identity on the rest."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return _ClipBack.apply(x, self.mask.expand_as(x))


class BoundedMeanPolicy(ActorCriticPolicy):
    """:class:`ActorCriticPolicy` with ``tanh_mean_dims`` (the mean of those dimensions bounded by tanh) and
    ``clip_mean_dims`` (the mean clipped to the box, with a one-sided gradient) and ``fixed_std`` (one std per
    dimension kept fixed, ``None`` where learnt); see the module's docstring."""

    def __init__(self, *args, tanh_mean_dims: list[int] | None = None, clip_mean_dims: list[int] | None = None,
                 fixed_std: list[float | None] | None = None, **kwargs):
        self.tanh_mean_dims = [int(d) for d in (tanh_mean_dims or [])]
        self.clip_mean_dims = [int(d) for d in (clip_mean_dims or [])]
        self.fixed_std = None if fixed_std is None else [None if s is None else float(s) for s in fixed_std]
        super().__init__(*args, **kwargs)

    def _build(self, lr_schedule) -> None:
        super()._build(lr_schedule)
        # gSDE also has a log_std (one row per latent feature), so the distribution's class is what tells
        if not isinstance(self.action_dist, DiagGaussianDistribution):
            raise ValueError(f"BoundedMeanPolicy needs a Gaussian action distribution (a Box action space without "
                             f"gSDE), got {type(self.action_dist).__name__}")
        n = self.log_std.shape[0]
        _check_dims("tanh_mean_dims", self.tanh_mean_dims, n)
        _check_dims("clip_mean_dims", self.clip_mean_dims, n)
        both = sorted(set(self.tanh_mean_dims) & set(self.clip_mean_dims))
        if both:
            raise ValueError(f"dimensions {both} are in both tanh_mean_dims and clip_mean_dims: choose one bound each")
        if self.tanh_mean_dims:
            self.action_net = nn.Sequential(self.action_net, _TanhOn(self.tanh_mean_dims, n))
        if self.clip_mean_dims:
            self.action_net = nn.Sequential(self.action_net, _ClipOn(self.clip_mean_dims, n))
        if self.fixed_std is not None:
            if len(self.fixed_std) != n:
                raise ValueError(f"fixed_std has {len(self.fixed_std)} entries {self.fixed_std!r}, but the action has "
                                 f"{n} dimensions: give one per dimension (null where the std is learnt)")
            bad = [s for s in self.fixed_std if s is not None and not (math.isfinite(s) and s > 0)]
            if bad:
                raise ValueError(f"fixed_std entries must be finite numbers > 0 or null, got {bad!r}")
            keep = torch.tensor([s is None for s in self.fixed_std], dtype=torch.float32)
            with torch.no_grad():
                for d, s in enumerate(self.fixed_std):
                    if s is not None:
                        self.log_std[d] = math.log(s)
            self.log_std.register_hook(lambda grad: grad * keep)  # no gradient reaches a fixed entry

    def _get_constructor_parameters(self) -> dict:
        data = super()._get_constructor_parameters()
        data.update(tanh_mean_dims=self.tanh_mean_dims, clip_mean_dims=self.clip_mean_dims, fixed_std=self.fixed_std)
        return data


class _TanhOrClip(_TanhOn):
    """The clip with a one-sided gradient (:class:`_ClipBack`) on the chosen last-axis entries, tanh on the rest."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        mask = self.mask.expand_as(x)
        return torch.where(mask, _ClipBack.apply(x, mask), torch.tanh(x))


class BoundedTD3Policy(TD3Policy):
    """:class:`~stable_baselines3.td3.policies.TD3Policy` whose actor (and target actor) ends, on the dimensions of
    ``clip_action_dims``, in the clip with a one-sided gradient instead of tanh; see the module's docstring."""

    def __init__(self, *args, clip_action_dims: list[int] | None = None, **kwargs):
        self.clip_action_dims = [int(d) for d in (clip_action_dims or [])]
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor=None):
        actor = super().make_actor(features_extractor)
        if self.clip_action_dims:
            n = actor.action_space.shape[0]
            _check_dims("clip_action_dims", self.clip_action_dims, n)
            if not isinstance(actor.mu[-1], nn.Tanh):
                raise ValueError(f"BoundedTD3Policy needs TD3's actor to end in tanh, got {actor.mu[-1]!r}")
            actor.mu[-1] = _TanhOrClip(self.clip_action_dims, n)
        return actor

    def _get_constructor_parameters(self) -> dict:
        data = super()._get_constructor_parameters()
        data.update(clip_action_dims=self.clip_action_dims)
        return data
