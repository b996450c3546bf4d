"""Soft Q-learning as a Stable-Baselines3 algorithm: soft value, Stein variational direction, learning,
reproducibility, save/load and errors."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import torch as th
from scipy import integrate

from agents.sql import SQL, SQLPolicy
from agents.sql.losses import adaptive_rbf_kernel, soft_value, svgd_direction
from tests import sb3_checks as checks

th.set_num_threads(1)

SMALL = {"net_arch": [32, 32]}


def small_model(env="Pendulum-v1", **kwargs) -> SQL:
    kwargs.setdefault("policy_kwargs", SMALL)
    return checks.small(SQL, env, **kwargs)


def q_1d(a):
    return 3.0 * np.sin(2.0 * a) + a**2


def q_2d(a, b):
    return 2.0 * np.cos(a + 0.5 * b) - 1.5 * (a - 0.3) ** 2 * b


@pytest.mark.parametrize("alpha", [1.0, 0.3])
def test_soft_value_is_the_log_integral_of_exp_q(alpha):
    """V = α log ∫_{[-1,1]} exp(Q(a)/α) da, integrated by scipy's adaptive quadrature, against the
    estimator at uniform samples (Monte Carlo) and at the midpoints of a regular grid (the midpoint rule)."""
    exact = alpha * math.log(integrate.quad(lambda a: math.exp(q_1d(a) / alpha), -1, 1, epsabs=1e-13)[0])
    midpoints = (np.arange(20_000) + 0.5) / 20_000 * 2 - 1
    grid_value = soft_value(th.tensor(q_1d(midpoints), dtype=th.float64)[None], action_dim=1, alpha=alpha).item()
    assert grid_value == pytest.approx(exact, abs=1e-7)
    uniform = np.random.default_rng(0).uniform(-1, 1, size=(4, 200_000))
    mc = soft_value(th.tensor(q_1d(uniform)), action_dim=1, alpha=alpha)
    assert mc.shape == (4, 1)
    np.testing.assert_allclose(mc.numpy(), exact, atol=0.02 * alpha)


def test_soft_value_in_two_dimensions():
    exact = math.log(integrate.dblquad(lambda b, a: math.exp(q_2d(a, b)), -1, 1, -1, 1, epsabs=1e-12)[0])
    n = 400
    centres = (np.arange(n) + 0.5) / n * 2 - 1
    a, b = np.meshgrid(centres, centres, indexing="ij")
    grid_value = soft_value(th.tensor(q_2d(a, b).reshape(1, -1)), action_dim=2).item()
    assert grid_value == pytest.approx(exact, abs=1e-4)
    # a constant Q is its own soft value plus the log-volume of the box, 2 log 2
    assert soft_value(th.full((3, 5), 1.5), action_dim=2).flatten().tolist() == pytest.approx([1.5 + 2 * math.log(2)] * 3)


def test_kernel_and_its_gradient_against_autograd():
    g = th.Generator().manual_seed(0)
    xs = th.rand(3, 6, 2, generator=g, dtype=th.float64) * 2 - 1
    ys = th.rand(3, 4, 2, generator=g, dtype=th.float64) * 2 - 1
    kappa, kappa_grad = adaptive_rbf_kernel(xs, ys)
    assert kappa.shape == (3, 6, 4) and kappa_grad.shape == (3, 6, 4, 2)
    for s in range(3):
        d2 = ((xs[s, :, None] - ys[s, None]) ** 2).sum(-1)
        h = d2.flatten().sort().values[d2.numel() // 2] / math.log(6)  # the upper median
        th.testing.assert_close(kappa[s], th.exp(-d2 / h))
        for i in range(6):
            for j in range(4):
                x = xs[s, i].clone().requires_grad_(True)
                (grad,) = th.autograd.grad(th.exp(-((x - ys[s, j]) ** 2).sum() / h), x)
                th.testing.assert_close(kappa_grad[s, i, j], grad)


def test_svgd_direction_is_the_empirical_stein_direction():
    g = th.Generator().manual_seed(1)
    fixed = th.rand(2, 5, 3, generator=g, dtype=th.float64) * 2 - 1
    updated = th.rand(2, 4, 3, generator=g, dtype=th.float64) * 2 - 1
    grad_log_p = th.randn(2, 5, 3, generator=g, dtype=th.float64)
    direction = svgd_direction(fixed, grad_log_p, updated)
    kappa, kappa_grad = adaptive_rbf_kernel(fixed, updated)
    for s in range(2):
        for j in range(4):
            expected = sum(kappa[s, i, j] * grad_log_p[s, i] + kappa_grad[s, i, j] for i in range(5)) / 5
            th.testing.assert_close(direction[s, j], expected)


def test_svgd_moves_particles_towards_a_known_density():
    """Plain SVGD with this direction turns particles into samples of N(0.3, 0.2²) (log p's gradient -(a-0.3)/0.04)."""
    particles = th.rand(1, 200, 1, generator=th.Generator().manual_seed(2), dtype=th.float64) * 2 - 1
    for _ in range(500):
        particles = particles + 0.01 * svgd_direction(particles, -(particles - 0.3) / 0.04, particles)
    assert particles.mean().item() == pytest.approx(0.3, abs=0.01)
    assert particles.std().item() == pytest.approx(0.2, abs=0.03)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: soft_value(th.zeros(4), 1), "q_values must be (batch, n_particles)"),
        (lambda: soft_value(th.zeros(4, 2), 0), "action_dim must be a positive integer, got 0"),
        (lambda: soft_value(th.zeros(4, 2), 1, alpha=0.0), "alpha must be positive, got 0.0"),
        (lambda: adaptive_rbf_kernel(th.zeros(2, 3, 2), th.zeros(2, 3, 1)), "equal batch and d"),
        (lambda: adaptive_rbf_kernel(th.zeros(2, 1, 2), th.zeros(2, 3, 2)), "need K_x >= 2"),
        (lambda: svgd_direction(th.zeros(2, 3, 2), th.zeros(2, 3, 1), th.zeros(2, 3, 2)), "must have the shape of fixed_actions"),
    ],
)
def test_loss_functions_reject_bad_shapes(call, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        call()


@pytest.mark.slow
def test_learns_pendulum_within_15k_steps():
    """The zero-noise policy's mean return passes -400 within 15k steps (evaluated every 1000 from 3000).

    The authors' settings except: reward scale 10 (α = 0.1 per unit of Pendulum's reward) and a Polyak
    target (τ = 0.005 every step) in place of a copy every 1000 steps, which on a 15k-step budget
    would give the Q-function 14 fixed targets. With seed 0 this passes at 8000 steps (-203), and the
    return stays between -104 and -175 from 9000 to 13000 steps.
    """
    model = SQL("MlpPolicy", "Pendulum-v1", learning_starts=1000, reward_scale=10, tau=0.005, target_update_interval=1, seed=0)
    checks.assert_learns_pendulum(model, first=2000, budget=15_000)


def test_same_seed_gives_identical_parameters():
    def parameters(seed):
        model = small_model(seed=seed)
        model.learn(200)
        return model.policy.state_dict()

    checks.assert_seed_fixes_parameters(parameters, differing="q_net.q_net.0.weight")


def test_target_is_copied_every_target_update_interval():
    model = small_model(target_update_interval=30, learning_starts=40)
    model.learn(100)  # 60 updates: copies after the 30th and the 60th
    for key, value in model.q_net.state_dict().items():
        assert th.equal(model.q_net_target.state_dict()[key], value), key
    model.learn(10, reset_num_timesteps=False)
    assert not th.equal(model.q_net_target.q_net[0].weight, model.q_net.q_net[0].weight)


def test_networks_evaluate_many_actions_per_state():
    model = small_model()
    obs = th.randn(5, 3)
    actions = model.actor.actions_for(obs, 7)
    assert actions.shape == (5, 7, 1) and bool((actions.abs() < 1).all())
    q_many = model.q_net(obs, actions)
    assert q_many.shape == (5, 7)
    th.testing.assert_close(q_many[:, 2:3], model.q_net(obs, actions[:, 2]))
    shared = model.q_net(obs, actions[:1])  # one set of actions for every state
    th.testing.assert_close(shared[3], model.q_net(obs[3:4].expand(7, -1), actions[0]).squeeze(1))
    # the deterministic action is the zero-noise sample; sampled ones differ
    deterministic = model.actor(obs, deterministic=True)
    th.testing.assert_close(deterministic, model.actor.f_net(th.cat([obs, th.zeros(5, 1)], dim=1)))
    assert not th.equal(model.actor(obs), deterministic)


def test_save_load_round_trip(tmp_path):
    model = small_model(reward_scale=30.0, target_update_interval=50, value_n_particles=8, kernel_n_particles=10,
                        kernel_update_ratio=0.3, policy_kwargs={"net_arch": {"pi": [16], "qf": [24, 24]}})
    model.learn(150)
    loaded = checks.assert_round_trip(
        model, tmp_path / "model",
        ("reward_scale", "target_update_interval", "value_n_particles", "kernel_n_particles", "kernel_update_ratio", "tau"))
    assert loaded.policy._get_constructor_parameters()["net_arch"] == {"pi": [16], "qf": [24, 24]}


def test_policy_alone_round_trips(tmp_path):
    model = small_model(policy_kwargs={"net_arch": [16, 8]})
    model.policy.save(tmp_path / "policy.pth")
    policy = SQLPolicy.load(tmp_path / "policy.pth")
    obs = th.randn(4, 3)
    th.testing.assert_close(policy.q_net(obs, th.zeros(4, 1)), model.q_net(obs, th.zeros(4, 1)))
    th.testing.assert_close(policy(obs, deterministic=True), model.policy(obs, deterministic=True))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"reward_scale": 0.0}, "reward_scale must be positive, got 0.0"),
        ({"target_update_interval": 0}, "target_update_interval must be an integer >= 1, got 0"),
        ({"value_n_particles": 2.5}, "value_n_particles must be an integer >= 1, got 2.5"),
        ({"kernel_n_particles": 2}, "kernel_n_particles must be an integer >= 3, got 2"),
        ({"kernel_update_ratio": 0.0}, "kernel_update_ratio=0.0 of kernel_n_particles=16 moves 0 particles"),
        ({"kernel_update_ratio": 0.95}, "kernel_update_ratio=0.95 of kernel_n_particles=16 moves 15 particles"),
        ({"policy_kwargs": {"net_arch": {"pi": [8]}}}, "net_arch as a dict needs exactly the keys 'pi' and 'qf', got ['pi']"),
    ],
)
def test_bad_arguments_raise_clear_errors(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        SQL("MlpPolicy", "Pendulum-v1", **kwargs)


def test_vec_env_callbacks_and_tensorboard(tmp_path):
    checks.assert_vec_env_callbacks_and_tensorboard(
        small_model, tmp_path, "sql", ("train/critic_loss", "train/actor_loss", "train/soft_value", "train/svgd_norm"))
