"""agents.bounded_policy (issue 37's H11): the bounded mean, the fixed std, save/load, and SB3's numbers when off."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO, TD3

from agents.bounded_policy import BoundedMeanPolicy, BoundedTD3Policy
from harness.algorithms import check_hyperparams, policy_class
from harness.errors import ConfigError

PATH = "agents.bounded_policy:BoundedMeanPolicy"


def _model(seed=0, **policy_kwargs):
    return PPO(BoundedMeanPolicy if policy_kwargs is not None else "MlpPolicy", "Pendulum-v1", n_steps=64,
               batch_size=32, n_epochs=2, seed=seed, device="cpu", policy_kwargs=policy_kwargs)


def _mean(model, obs):
    with torch.no_grad():
        return model.policy.get_distribution(model.policy.obs_to_tensor(obs)[0]).distribution.mean.numpy()[0]


def test_off_it_is_sb3s_policy_in_every_number():
    a = PPO("MlpPolicy", "Pendulum-v1", n_steps=64, batch_size=32, n_epochs=2, seed=3, device="cpu")
    a.learn(128)  # each model learns right after it is built: seeding is global (torch's generator)
    b = _model(seed=3)
    b.learn(128)
    for pa, pb in zip(a.policy.parameters(), b.policy.parameters()):
        assert torch.equal(pa, pb)


def test_tanh_mean_dims_bound_the_mean_and_fixed_std_is_not_learnt(tmp_path):
    model = _model(tanh_mean_dims=[0], fixed_std=[0.6], log_std_init=-1.0)
    with torch.no_grad():  # push the raw output far past the bound
        last = model.policy.action_net[0]
        last.bias.fill_(5.0)
    obs = np.zeros(3, dtype=np.float32)
    raw = float(last(model.policy.mlp_extractor.forward_actor(torch.zeros(1, 3)))[0, 0])
    assert raw > 1 and _mean(model, obs)[0] == pytest.approx(np.tanh(raw), abs=1e-6)
    model.learn(256)
    assert torch.exp(model.policy.log_std).detach().numpy() == pytest.approx([0.6])
    model.save(tmp_path / "m.zip")
    loaded = PPO.load(tmp_path / "m.zip", env=model.get_env(), device="cpu")
    assert isinstance(loaded.policy, BoundedMeanPolicy)
    assert loaded.policy.tanh_mean_dims == [0] and loaded.policy.fixed_std == [0.6]
    assert _mean(loaded, obs) == pytest.approx(_mean(model, obs))
    loaded.learn(128)  # the fixed std survives the round trip
    assert torch.exp(loaded.policy.log_std).detach().numpy() == pytest.approx([0.6])


def test_clip_mean_dims_clip_the_mean_and_pass_only_the_gradient_back_towards_the_box(tmp_path):
    model = _model(clip_mean_dims=[0], fixed_std=[0.6])
    clip = model.policy.action_net[1]
    x = torch.tensor([[-3.0], [-0.5], [0.2], [2.0]], requires_grad=True)
    assert clip(x).detach().numpy().ravel() == pytest.approx([-1.0, -0.5, 0.2, 1.0])
    # d/dx of sum(w * clip(x)) with w = +1: a descent step lowers every entry; the entry below -1 must not go lower
    (clip(x) * torch.ones(4, 1)).sum().backward()
    assert x.grad.numpy().ravel() == pytest.approx([0.0, 1.0, 1.0, 1.0])
    x.grad = None  # w = -1: a descent step raises every entry; the entry above 1 must not go higher
    (clip(x) * -torch.ones(4, 1)).sum().backward()
    assert x.grad.numpy().ravel() == pytest.approx([-1.0, -1.0, -1.0, 0.0])
    with torch.no_grad():  # an output far below the bound: the mean sits at -1, and learning keeps it in the box
        model.policy.action_net[0].bias.fill_(-5.0)
    obs = np.zeros(3, dtype=np.float32)
    assert _mean(model, obs)[0] == pytest.approx(-1.0)
    model.learn(256)
    assert -1.0 <= _mean(model, obs)[0] <= 1.0
    model.save(tmp_path / "m.zip")
    loaded = PPO.load(tmp_path / "m.zip", env=model.get_env(), device="cpu")
    assert loaded.policy.clip_mean_dims == [0] and loaded.policy.tanh_mean_dims == []
    assert _mean(loaded, obs) == pytest.approx(_mean(model, obs))


def test_a_learnt_std_next_to_a_fixed_one_still_learns():
    model = PPO(BoundedMeanPolicy, "MountainCarContinuous-v0", n_steps=64, batch_size=32, n_epochs=2, seed=0,
                device="cpu", policy_kwargs={"fixed_std": [None]})
    before = model.policy.log_std.detach().clone()
    model.learn(256)
    assert not torch.equal(before, model.policy.log_std.detach())


@pytest.mark.parametrize("kwargs, match", [
    ({"tanh_mean_dims": [3]}, r"tanh_mean_dims \[3\] outside the action's 1 dimensions"),
    ({"clip_mean_dims": [1]}, r"clip_mean_dims \[1\] outside the action's 1 dimensions"),
    ({"tanh_mean_dims": [0], "clip_mean_dims": [0]}, r"dimensions \[0\] are in both"),
    ({"fixed_std": [0.5, 0.5]}, "fixed_std has 2 entries"),
    ({"fixed_std": [-1.0]}, "finite numbers > 0 or null"),
])
def test_bad_options_name_the_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        _model(**kwargs)


def test_gsde_is_refused_by_name():
    """gSDE's log_std is a matrix (latent features x action dimensions): the options would index the wrong axis."""
    with pytest.raises(ValueError, match="without gSDE.*StateDependentNoiseDistribution"):
        PPO(BoundedMeanPolicy, "Pendulum-v1", n_steps=64, batch_size=32, use_sde=True, device="cpu",
            policy_kwargs={"fixed_std": [0.5]})


def test_the_config_names_it_by_import_path_and_checks_its_kwargs():
    assert policy_class("ppo", PATH) is BoundedMeanPolicy
    check_hyperparams("ppo", {"policy_kwargs": {"tanh_mean_dims": [6], "fixed_std": [None] * 6 + [0.6]}}, "t", policy=PATH)
    with pytest.raises(ConfigError, match="unknown policy_kwargs key"):
        check_hyperparams("ppo", {"policy_kwargs": {"tanh_dims": [6]}}, "t", policy=PATH)
    with pytest.raises(ConfigError, match="cannot import it"):
        policy_class("ppo", "agents.nowhere:Policy")
    with pytest.raises(ConfigError, match="must be a subclass of ActorCriticPolicy"):
        policy_class("ppo", "collections:OrderedDict")


def _td3(policy="MlpPolicy", seed=0, **policy_kwargs):
    return TD3(policy, "Pendulum-v1", learning_starts=64, batch_size=32, train_freq=8, gradient_steps=4, seed=seed,
               device="cpu", policy_kwargs=policy_kwargs or None)


def test_bounded_td3_is_td3_when_off_and_clips_with_a_one_sided_gradient_when_on(tmp_path):
    a = _td3(seed=5)
    a.learn(160)  # each model learns right after it is built: seeding is global (torch's generator)
    b = _td3(BoundedTD3Policy, seed=5)
    b.learn(160)
    for pa, pb in zip(a.policy.parameters(), b.policy.parameters()):
        assert torch.equal(pa, pb)
    model = _td3(BoundedTD3Policy, clip_action_dims=[0])
    for actor in (model.actor, model.actor_target):  # both actors end in the clip
        with torch.no_grad():
            actor.mu[-2].bias.fill_(5.0)  # the last linear layer: an output far above the bound
        assert float(actor(torch.zeros(1, 3))[0, 0]) == pytest.approx(1.0)
    x = torch.tensor([[2.0], [0.3]], requires_grad=True)
    model.actor.mu[-1](x).sum().backward()  # a descent step would lower both: the one above 1 may go lower
    assert x.grad.numpy().ravel() == pytest.approx([1.0, 1.0])
    model.learn(192)
    model.save(tmp_path / "td3.zip")
    loaded = TD3.load(tmp_path / "td3.zip", device="cpu")
    assert isinstance(loaded.policy, BoundedTD3Policy) and loaded.policy.clip_action_dims == [0]
    obs = np.zeros(3, dtype=np.float32)
    assert loaded.predict(obs, deterministic=True)[0] == pytest.approx(model.predict(obs, deterministic=True)[0])
    with pytest.raises(ValueError, match=r"clip_action_dims \[2\] outside the action's 1 dimensions"):
        _td3(BoundedTD3Policy, clip_action_dims=[2])
    assert policy_class("td3", "agents.bounded_policy:BoundedTD3Policy") is BoundedTD3Policy
