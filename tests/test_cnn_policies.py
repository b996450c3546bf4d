"""``CnnPolicy`` of C-DSAC, DSAC-T and SQL, as SAC's: image observations through SB3's ``NatureCNN``, on SB3's
``FakeImageEnv`` (random 40 x 40 images, continuous actions): learn, predict, save and load."""

from __future__ import annotations

import pytest
import torch as th
from stable_baselines3.common.envs import FakeImageEnv
from stable_baselines3.common.torch_layers import NatureCNN

from agents.cdsac import CDSAC
from agents.dsact import DSACT
from agents.sql import SQL
from tests import sb3_checks as checks

ALGORITHMS = {
    CDSAC: {"policy_kwargs": {"net_arch": {"pi": [32, 32], "qf": [32, 31]}}},
    DSACT: {"policy_kwargs": {"net_arch": [32, 32]}},
    SQL: {"policy_kwargs": {"net_arch": [32, 32]}},
}


def image_env() -> FakeImageEnv:
    return FakeImageEnv(screen_height=40, screen_width=40, n_channels=1, discrete=False)


def networks(model) -> list[th.nn.Module]:
    """The networks that read observations: actor and critics (SQL: sampler and soft Q-network)."""
    policy = model.policy
    return [policy.actor, policy.q_net] if isinstance(model, SQL) else [policy.actor, policy.critic]


@pytest.mark.parametrize("algorithm", list(ALGORITHMS), ids=lambda a: a.__name__)
def test_cnn_policy_learns_predicts_saves_and_loads(algorithm, tmp_path):
    options = ALGORITHMS[algorithm]
    options["policy_kwargs"] = {**options["policy_kwargs"], "features_extractor_kwargs": {"features_dim": 32}}
    model = algorithm("CnnPolicy", image_env(), buffer_size=500, learning_starts=30, batch_size=16, seed=0, device="cpu",
                      **options)
    for network in networks(model):
        assert isinstance(network.features_extractor, NatureCNN)
    first = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(60)
    assert model._n_updates > 0
    # the convolutions learn: the features extractors' weights moved
    conv = [name for name, _ in model.policy.named_parameters()]
    moved = [name for name, p, p0 in zip(conv, model.policy.parameters(), first, strict=True) if "features_extractor.cnn" in name
             and not th.equal(p, p0)]
    assert moved, "no features extractor weight moved"
    obs = model.get_env().reset()
    actions, _ = model.predict(obs, deterministic=True)
    assert actions.shape == (1, *model.action_space.shape) and model.action_space.contains(actions[0])
    loaded = checks.assert_round_trip(model, tmp_path / "model", attributes=("gamma", "batch_size"), env=image_env)
    for network in networks(loaded):
        assert isinstance(network.features_extractor, NatureCNN)
