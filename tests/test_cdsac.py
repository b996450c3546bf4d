"""C-DSAC as a Stable-Baselines3 algorithm: learning, reproducibility, save/load, options and failures."""

from __future__ import annotations

import math
import re

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from scipy import special

from agents.cdsac import CDSAC, CDSACPolicy, DivergenceError
from agents.cdsac.losses import cramer_gaussian, cramer_gaussian_grid
from tests import sb3_checks as checks

th.set_num_threads(1)

SMALL = {"net_arch": {"pi": [32, 32], "qf": [32, 31]}}


def small_model(env="Pendulum-v1", **kwargs) -> CDSAC:
    kwargs.setdefault("policy_kwargs", SMALL)
    return checks.small(CDSAC, env, **kwargs)


def short_pendulum(n_steps: int = 50) -> gym.Env:
    return gym.make("Pendulum-v1", max_episode_steps=n_steps)


@pytest.mark.slow
def test_learns_pendulum_within_10k_steps():
    """The deterministic policy's mean return passes -400 within 10k steps (evaluated every 1000 from 4000).

    The thesis's networks and α = 0.2 (Tables 3.1/3.2); with seed 0 this passes at the first evaluation.
    """
    checks.assert_learns_pendulum(CDSAC("MlpPolicy", "Pendulum-v1", learning_starts=1000, ent_coef=0.2, seed=0), first=3000, budget=10_000)


def test_critic_returns_stacked_mean_and_bounded_std():
    model = small_model(sigma_min=0.05, sigma_max=3.0)
    obs = th.randn(7, 3)
    actions = th.rand(7, 1) * 2 - 1
    z = model.critic(obs, actions)
    assert z.shape == (7, 2, 2)
    # σ = min(σ_min + softplus(x), σ_max) of the raw output x, here in float64 NumPy
    raw = model.critic.z_net(th.cat([obs, actions], dim=1)).transpose(0, 1).detach().double().numpy()
    np.testing.assert_allclose(z[..., 0].detach().numpy(), raw[..., 0], rtol=1e-6)
    np.testing.assert_allclose(z[..., 1].detach().numpy(), np.minimum(0.05 + np.logaddexp(0.0, raw[..., 1]), 3.0), rtol=1e-6)
    # drive the raw std output far beyond both bounds
    last = model.critic.z_net[-1]
    with th.no_grad():
        for raw, bound in ((1e4, 3.0), (-1e4, 0.05)):
            last.bias[..., 1] = raw
            assert th.allclose(model.critic(obs, actions)[..., 1], th.tensor(bound))


def test_twin_critics_are_independent_networks():
    model = small_model()
    first = model.critic.z_net[0]
    assert first.weight.shape == (2, 4, 32)
    assert not th.allclose(first.weight[0], first.weight[1])
    # Normal Glorot: std sqrt(2 / (fan_in + fan_out)), zero biases
    hidden = CDSAC("MlpPolicy", "Pendulum-v1", seed=0).critic.z_net[2]
    assert hidden.weight.shape == (2, 256, 255)
    assert hidden.weight.std().item() == pytest.approx(math.sqrt(2 / (256 + 255)), rel=0.02)
    assert bool((hidden.bias == 0).all())


def test_same_seed_gives_identical_parameters():
    def parameters(seed):
        model = small_model(seed=seed)
        model.learn(250)
        return model.policy.state_dict()

    checks.assert_seed_fixes_parameters(parameters, differing="critic.z_net.0.weight")


@pytest.mark.parametrize(
    "options",
    [{}, {"cramer": "grid", "grid_points": 21, "grid_bound": 10.0}, {"distributional": False}, {"ent_coef": "auto_0.5"}],
    ids=["closed", "grid", "sac", "auto-entropy"],
)
def test_save_load_round_trip(tmp_path, options):
    model = small_model(sigma_min=0.02, sigma_max=500.0, **options)
    model.learn(150)
    loaded = checks.assert_round_trip(model, tmp_path / "model",
                               ("cramer", "distributional", "sigma_min", "sigma_max", "grid_points", "grid_bound", "ent_coef"))
    constructor = loaded.policy._get_constructor_parameters()
    assert (constructor["distributional"], constructor["sigma_min"], constructor["sigma_max"]) == (model.distributional, 0.02, 500.0)


def test_policy_alone_round_trips(tmp_path):
    model = small_model(sigma_min=0.1)
    model.policy.save(tmp_path / "policy.pth")
    policy = CDSACPolicy.load(tmp_path / "policy.pth")
    assert policy.critic.sigma_min == 0.1 and policy.critic.distributional
    obs = th.randn(4, 3)
    th.testing.assert_close(policy.critic(obs, th.zeros(4, 1)), model.critic(obs, th.zeros(4, 1)))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"sigma_min": 10.0, "sigma_max": 1.0}, "sigma bounds reversed"),
        ({"sigma_min": 1.0, "sigma_max": 1.0}, "sigma bounds reversed"),
        ({"sigma_min": 0.0}, "must be positive"),
        ({"sigma_min": -1.0, "sigma_max": -0.5}, "must be positive"),
        ({"cramer": "quantile"}, "Unknown cramer mode 'quantile'; accepted: 'closed', 'grid'"),
        ({"grid_points": 1}, "grid_points"),
        ({"grid_bound": -15.0}, "grid_bound"),
        ({"policy_kwargs": {"sigma_min": 0.5}}, "Pass sigma_min to CDSAC"),
        ({"ent_coef": "fixed"}, "ent_coef must be a number, 'auto' or 'auto_<initial value>', got 'fixed'"),
        ({"ent_coef": "auto_-0.1"}, "The initial value of ent_coef must be a number greater than 0, got 'auto_-0.1'"),
        ({"ent_coef": "auto_x"}, "The initial value of ent_coef must be a number greater than 0, got 'auto_x'"),
    ],
)
def test_bad_arguments_raise_clear_errors(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        CDSAC("MlpPolicy", "Pendulum-v1", **kwargs)


def test_vec_env_callbacks_and_tensorboard(tmp_path):
    checks.assert_vec_env_callbacks_and_tensorboard(
        small_model, tmp_path, "cdsac", ("train/critic_std", "train/psi_abs", "train/critic_loss", "train/actor_loss", "train/ent_coef"))


def test_logs_and_keeps_sigma_psi_samples():
    model = small_model(psi_sample_size=100)
    model.learn(120)
    logged = model.logger.name_to_value
    assert logged["train/critic_std"] >= model.sigma_min
    assert 0.0 <= logged["train/psi_abs"] <= 1.0
    samples = model.psi_samples
    assert samples.shape == (100, 4)
    sigma, psi, td_error, target_sigma = samples.T
    assert bool((sigma >= model.sigma_min).all()) and bool((target_sigma >= 0).all())
    assert np.abs(psi).max() > 0.0
    # each kept Ψ is the analytic 2Φ(m/s) - 1 of its own (σ, Q - Q', σ'): the columns belong together
    analytic = special.erf(td_error / np.sqrt(2 * (sigma.astype(np.float64) ** 2 + target_sigma**2)))
    np.testing.assert_allclose(psi, analytic, atol=1e-4)


def test_psi_is_the_per_sample_gradient_of_the_loss():
    """The autograd route used in train() gives ∂d_e/∂Q of each sample, i.e. 2Φ(m/s) - 1."""
    q = th.randn(5, 2, requires_grad=True)
    sigma, target_q, target_sigma = th.rand(5, 2) + 0.1, th.randn(5, 1), th.rand(5, 1)
    cramer_gaussian(q, sigma, target_q, target_sigma).mean().backward()
    psi = q.grad * q.numel()
    closed = th.erf((q - target_q) / th.sqrt(2 * (sigma**2 + target_sigma**2)))
    th.testing.assert_close(psi, closed.detach())


def test_sac_switch_builds_scalar_critics_and_trains(tmp_path):
    """Its update is SB3's SAC's: tests/test_cdsac_train.py::test_sac_mode_is_sb3_sac."""
    model = CDSAC("MlpPolicy", "Pendulum-v1", distributional=False, learning_starts=50, batch_size=32, seed=0)
    z = model.critic(th.randn(3, 3), th.zeros(3, 1))
    assert z.shape == (3, 2, 1)
    assert model.critic.z_net[2].weight.shape == (2, 256, 256)  # SAC's (256, 256), not (256, 255)
    model.learn(80)
    assert "train/critic_std" not in model.logger.name_to_value and len(model.psi_samples) == 0
    assert model.logger.name_to_value["train/n_updates"] == 30
    model.save(tmp_path / "sac")
    assert not CDSAC.load(tmp_path / "sac").critic.distributional


def test_grid_mode_trains_on_the_grid_loss():
    model = small_model(cramer="grid", grid_points=21, grid_bound=10.0)
    seen = []
    loss = model.cramer_loss

    def spy(*args):
        value = loss(*args)
        seen.append((tuple(a.detach().clone() for a in args), value.detach().clone()))
        return value

    model.cramer_loss = spy
    model.learn(100)
    assert model.logger.name_to_value["train/n_updates"] == len(seen) == 50
    args, value = seen[-1]
    th.testing.assert_close(value, cramer_gaussian_grid(*args, n_points=21, bound=10.0))
    assert not th.allclose(value, cramer_gaussian(*args))  # the grid's value, not the closed form's
    assert model.logger.name_to_value["train/critic_loss"] == pytest.approx(value.mean().item(), rel=1e-6)


def test_multi_input_policy_trains():
    class DictObservation(gym.ObservationWrapper):
        def __init__(self, env):
            super().__init__(env)
            self.observation_space = gym.spaces.Dict({"state": env.observation_space})

        def observation(self, observation):
            return {"state": observation}

    model = CDSAC("MultiInputPolicy", DictObservation(short_pendulum()), learning_starts=30, batch_size=16, seed=0,
                  policy_kwargs=SMALL)
    model.learn(60)
    assert model.logger.name_to_value["train/n_updates"] == 30
    # CombinedExtractor flattens the one Box entry: the critic sees (state, action) as the MLP policy's does
    state, action = th.randn(4, 3), th.rand(4, 1) * 2 - 1
    z = model.critic({"state": state}, action)
    raw = model.critic.z_net(th.cat([state, action], dim=1)).transpose(0, 1)
    th.testing.assert_close(z[..., 0], raw[..., 0])


class NaNRewardAfter(gym.Wrapper):
    def __init__(self, env, after: int):
        super().__init__(env)
        self.after, self.steps = after, 0

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        return obs, (math.nan if self.steps > self.after else reward), terminated, truncated, info


def test_non_finite_loss_raises_divergence_error_naming_the_step():
    model = small_model(NaNRewardAfter(gym.make("Pendulum-v1"), after=60), learning_starts=40, batch_size=64)
    with pytest.raises(DivergenceError, match=r"^C-DSAC diverged at step (\d+): critic loss is nan") as error:
        model.learn(200)
    step = int(re.match(r"C-DSAC diverged at step (\d+)", str(error.value)).group(1))
    assert 60 < step <= 200
    # the optimiser never stepped on the non-finite loss
    assert all(bool(th.isfinite(p).all()) for p in model.policy.parameters())


def test_psi_eval_hook_keeps_samples_and_replaces_rows_of_a_resumed_step(tmp_path):
    from harness.records import read_csv
    from reproductions.ch3 import psi

    model = small_model(psi_sample_size=300)
    model.learn(120)
    out = psi.eval_hook(model, {"step": 100, "seed": 0, "record": tmp_path})
    assert 0.0 < out["psi_abs_mean"] <= 1.0 and out["sigma_mean"] >= model.sigma_min
    psi.eval_hook(model, {"step": 200, "seed": 1, "record": tmp_path})
    rows = read_csv(tmp_path / psi.FILE)
    assert [r["step"] for r in rows] == [100] * psi.ROWS_PER_CALL + [200] * psi.ROWS_PER_CALL
    # a run resumed from step 150 evaluates at 200 again: the old rows of 200 go, none are doubled
    psi.eval_hook(model, {"step": 200, "seed": 2, "record": tmp_path})
    assert len(read_csv(tmp_path / psi.FILE)) == 2 * psi.ROWS_PER_CALL
    # algorithms without samples are left alone
    assert psi.eval_hook(object(), {"step": 300, "seed": 0, "record": tmp_path}) == {}
