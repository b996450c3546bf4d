"""DSAC-T as a Stable-Baselines3 algorithm: its critic gradient, learning, reproducibility, save/load and errors."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import torch as th

from agents.dsact import DSACT, DSACTPolicy
from agents.dsact.losses import clipped_target, dsact_critic_loss
from tests import sb3_checks as checks

th.set_num_threads(1)

SMALL = {"net_arch": [32, 32]}


def small_model(env="Pendulum-v1", **kwargs) -> DSACT:
    kwargs.setdefault("policy_kwargs", SMALL)
    return checks.small(DSACT, env, **kwargs)


def critic_batch(seed: int = 0, batch: int = 64, n_critics: int = 2):
    """Predicted (Q, σ), targets y_q and y_z (some far outside Q ± 3b), and b."""
    g = th.Generator().manual_seed(seed)
    q = th.randn(batch, n_critics, generator=g, dtype=th.float64) * 3
    sigma = th.rand(batch, n_critics, generator=g, dtype=th.float64) * 2 + 0.05
    target_q = th.randn(batch, 1, generator=g, dtype=th.float64) * 3
    target_z = target_q + th.randn(batch, 1, generator=g, dtype=th.float64) * 4
    running_std = th.tensor([0.7, 1.3], dtype=th.float64)[:n_critics]
    return q.requires_grad_(True), sigma.requires_grad_(True), target_q, target_z, running_std


def test_critic_gradient_is_the_adjusted_gaussian_likelihood_gradient():
    """At ε_σ = 0 the surrogate's gradient is (b² + ε_ω)·∂ℓ/∂Q at y_q and (b² + ε_ω)·∂ℓ/∂σ at the clipped y_z,
    ℓ(y; Q, σ) = log σ + (y - Q)²/(2σ²), each from autograd of ℓ itself (averaged over the batch)."""
    q, sigma, target_q, target_z, b = critic_batch()
    clip = 3.0
    dsact_critic_loss(q, sigma, target_q, target_z, b, clip, epsilon_omega=0.1, epsilon_sigma=0.0).backward()

    # the written formula: ℓ with the mean's target y_q and the std's target clip(y_z, Q - 3b, Q + 3b)
    q_ref, sigma_ref = q.detach().clone().requires_grad_(True), sigma.detach().clone().requires_grad_(True)
    lower, upper = q_ref.detach() - clip * b, q_ref.detach() + clip * b
    clipped = th.minimum(th.maximum(target_z.expand_as(q_ref), lower), upper)
    assert bool((clipped != target_z).any()) and bool((clipped == target_z).any()), "both clipped and unclipped cases"
    nll_mean = th.log(sigma_ref.detach()) + (target_q - q_ref) ** 2 / (2 * sigma_ref.detach() ** 2)
    nll_std = th.log(sigma_ref) + (clipped - q_ref.detach()) ** 2 / (2 * sigma_ref**2)
    omega = b**2 + 0.1
    ((omega * (nll_mean + nll_std)).sum() / q.shape[0]).backward()

    th.testing.assert_close(q.grad, q_ref.grad)
    th.testing.assert_close(sigma.grad, sigma_ref.grad)


def test_critic_gradient_with_epsilon_sigma_matches_the_closed_form():
    q, sigma, target_q, target_z, b = critic_batch(seed=1)
    dsact_critic_loss(q, sigma, target_q, target_z, b, 3.0, epsilon_omega=0.1, epsilon_sigma=0.1).backward()
    qd, sd = q.detach().numpy(), sigma.detach().numpy()
    bn, yq, yz = b.numpy(), target_q.numpy(), target_z.numpy()
    clipped = np.clip(yz, qd - 3 * bn, qd + 3 * bn)
    n = qd.shape[0]
    expected_q = (bn**2 + 0.1) * -(yq - qd) / (sd**2 + 0.1) / n
    expected_sigma = (bn**2 + 0.1) * -((clipped - qd) ** 2 - sd**2) / (sd**3 + 0.1) / n
    np.testing.assert_allclose(q.grad.numpy(), expected_q, rtol=1e-12)
    np.testing.assert_allclose(sigma.grad.numpy(), expected_sigma, rtol=1e-12)


def test_clipped_target_bounds_per_critic():
    q = th.zeros(3, 2)
    out = clipped_target(q, th.tensor([[10.0], [-10.0], [0.5]]), th.tensor([1.0, 2.0]))
    th.testing.assert_close(out, th.tensor([[3.0, 6.0], [-3.0, -6.0], [0.5, 0.5]]))


@pytest.mark.parametrize(
    ("shapes", "message"),
    [
        ({"std": (8, 3)}, "mean and std must both be (batch, n_critics)"),
        ({"target_mean": (7, 1)}, "target_mean must be (batch, 1) or (batch, n_critics)"),
        ({"target_sample": (8, 3)}, "target_sample must be (batch, 1) or (batch, n_critics)"),
        ({"running_std": (1,)}, "running_std must be (n_critics,) = (2,)"),
    ],
)
def test_critic_loss_rejects_mismatched_shapes(shapes, message):
    sizes = {"mean": (8, 2), "std": (8, 2), "target_mean": (8, 1), "target_sample": (8, 1), "running_std": (2,), **shapes}
    tensors = {k: th.rand(v) + 0.1 for k, v in sizes.items()}
    with pytest.raises(ValueError, match=re.escape(message)):
        dsact_critic_loss(**tensors)


@pytest.mark.slow
def test_learns_pendulum_within_12k_steps():
    """The deterministic policy's mean return passes -400 within 12k steps (evaluated every 1000 from 3000).

    DSAC-T's defaults (learned α, policy delay 2, ξ = 3b, ε = 0.1) with (64, 64) GELU networks and lr 3e-4,
    1000 random steps; with seed 0 this passes at 9000 steps (the default three layers of 256 at lr 1e-4
    were at -694 after 6000 steps, slower on this budget).
    """
    model = DSACT("MlpPolicy", "Pendulum-v1", learning_starts=1000, learning_rate=3e-4,
                  policy_kwargs={"net_arch": [64, 64]}, seed=0)
    checks.assert_learns_pendulum(model, first=2000, budget=12_000)


def test_same_seed_gives_identical_parameters():
    def parameters(seed):
        model = small_model(seed=seed)
        model.learn(200)
        return {**model.policy.state_dict(), "running_std": model.running_std.clone()}

    checks.assert_seed_fixes_parameters(parameters, differing="critic.z_net.0.weight")


def test_actor_alpha_and_targets_move_every_policy_delay_updates():
    model = small_model(policy_delay=3, learning_starts=40)
    model.learn(100)  # 60 critic updates
    assert model._n_updates == 60
    assert model.critic.optimizer.state_dict()["state"][0]["step"].item() == 60
    assert model.actor.optimizer.state_dict()["state"][0]["step"].item() == 20
    assert model.ent_coef_optimizer.state_dict()["state"][0]["step"].item() == 20
    # the target actor is a Polyak average of the actor, not a copy and not the initial weights
    actor, target = model.actor.latent_pi[0].weight, model.actor_target.latent_pi[0].weight
    assert not th.equal(actor, target)
    assert (actor - target).abs().max() < (actor - small_model().actor.latent_pi[0].weight).abs().max()


def test_tau_zero_freezes_the_targets_and_b():
    """tau=0, valid for SB3's SAC (frozen targets): the target critics and actor keep their initial weights,
    b (tau_b follows tau) keeps the first batch's mean σ, and the critics and actor still learn."""
    model = small_model(tau=0.0, policy_delay=1, learning_starts=40)
    initial = {name: p.detach().clone() for name, p in model.policy.named_parameters()}
    seen = []
    train = model.train

    def spy(*args, **kwargs):
        train(*args, **kwargs)
        seen.append(model.running_std.clone())

    model.train = spy
    model.learn(60)
    assert model.tau_b == 0.0 and len(seen) == 20
    assert all(th.equal(b, seen[0]) for b in seen) and bool(th.isfinite(seen[0]).all())
    for name, p in model.policy.named_parameters():
        frozen = name.startswith(("critic_target.", "actor_target."))
        assert th.equal(p, initial[name]) == frozen, name


@pytest.mark.parametrize("options", [{}, {"ent_coef": 0.1}, {"ent_coef_learning_rate": None}], ids=["auto", "fixed", "shared-lr"])
def test_save_load_round_trip(tmp_path, options):
    model = small_model(policy_delay=1, tau_b=0.05, clip_multiplier=2.5, epsilon_omega=0.2, epsilon_sigma=0.3,
                        policy_kwargs={"net_arch": [16, 16], "sigma_min": 0.01, "sigma_max": 50.0}, **options)
    model.learn(150)
    loaded = checks.assert_round_trip(
        model, tmp_path / "model",
        ("policy_delay", "tau_b", "clip_multiplier", "epsilon_omega", "epsilon_sigma", "ent_coef", "ent_coef_learning_rate"),
        tensors=("running_std",))
    constructor = loaded.policy._get_constructor_parameters()
    assert (constructor["sigma_min"], constructor["sigma_max"], constructor["net_arch"]) == (0.01, 50.0, [16, 16])


def test_policy_alone_round_trips(tmp_path):
    model = small_model()
    model.policy.save(tmp_path / "policy.pth")
    policy = DSACTPolicy.load(tmp_path / "policy.pth")
    obs = th.randn(4, 3)
    th.testing.assert_close(policy.critic(obs, th.zeros(4, 1)), model.critic(obs, th.zeros(4, 1)))
    th.testing.assert_close(policy.actor_target(obs, deterministic=True), model.actor_target(obs, deterministic=True))


def test_defaults_are_dsact_networks():
    model = DSACT("MlpPolicy", "Pendulum-v1", seed=0)
    hidden = [m for m in model.actor.latent_pi if isinstance(m, th.nn.Linear)]
    assert [m.out_features for m in hidden] == [256, 256, 256]
    assert isinstance(model.actor.latent_pi[1], th.nn.GELU)
    assert model.critic.z_net[4].weight.shape == (2, 256, 256) and model.critic.z_net[6].weight.shape == (2, 256, 2)
    z = model.critic(th.randn(5, 3), th.zeros(5, 1))
    assert z.shape == (5, 2, 2) and bool((z[..., 1] >= math.exp(-8)).all())


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"policy_delay": 0}, "policy_delay must be an integer >= 1, got 0"),
        ({"policy_delay": 1.5}, "policy_delay must be an integer >= 1, got 1.5"),
        ({"tau_b": -0.1}, "tau_b must be in [0, 1], got -0.1"),
        ({"clip_multiplier": -3.0}, "clip_multiplier must be positive, got -3.0"),
        ({"epsilon_omega": -0.1}, "epsilon_omega must be non-negative, got -0.1"),
        ({"epsilon_sigma": math.nan}, "epsilon_sigma must be non-negative, got nan"),
        ({"ent_coef_learning_rate": 0.0}, "ent_coef_learning_rate must be positive or None, got 0.0"),
        ({"ent_coef": "automatic"}, "ent_coef must be a number, 'auto' or 'auto_<initial value>', got 'automatic'"),
        ({"ent_coef": "auto_x"}, "ent_coef must be a number, 'auto' or 'auto_<initial value>', got 'auto_x'"),
        ({"ent_coef": "auto_-1"}, "The initial value of ent_coef must be greater than 0, got 'auto_-1'"),
        ({"policy_kwargs": {"sigma_min": 2.0, "sigma_max": 1.0}}, "sigma bounds reversed"),
    ],
)
def test_bad_arguments_raise_clear_errors(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        DSACT("MlpPolicy", "Pendulum-v1", **kwargs)


def test_vec_env_callbacks_and_tensorboard(tmp_path):
    checks.assert_vec_env_callbacks_and_tensorboard(
        small_model, tmp_path, "dsact",
        ("train/critic_std", "train/critic_nll", "train/running_std", "train/critic_loss", "train/actor_loss", "train/ent_coef"))


def test_overestimation_reads_the_smaller_critic_mean():
    """The harness's overestimation measure takes DSAC-T's own target choice: the smaller of the two means."""
    from harness.overestimation import critic_estimate

    model = small_model()
    obs = np.random.default_rng(1).normal(size=(6, 3)).astype(np.float32)
    actions = np.random.default_rng(2).uniform(-2, 2, size=(6, 1)).astype(np.float32)
    z = model.critic(th.as_tensor(obs), th.as_tensor(model.policy.scale_action(actions)))
    np.testing.assert_allclose(critic_estimate(model, obs, actions), z[..., 0].min(dim=1).values.detach().numpy(), rtol=1e-6)
