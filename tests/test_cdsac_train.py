"""``CDSAC.train()`` against independent computations: SAC mode is SB3's SAC; the target's σ is
discounted as its mean (γ^n with n-step returns); gSDE and ``target_update_interval`` behave as SAC's."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch as th
from stable_baselines3 import SAC

from agents.cdsac import CDSAC
from tests.test_cdsac_pinned import RecordingLogger

th.set_num_threads(1)

HIDDEN = [32, 32]


def filled_model(**kwargs) -> CDSAC:
    """C-DSAC on Pendulum with small networks and 300 uniformly random transitions in its buffer."""
    kwargs.setdefault("policy_kwargs", {"net_arch": {"pi": HIDDEN, "qf": HIDDEN}})
    kwargs.setdefault("implementation", "eager")  # SB3's kernels, as SAC's (oneDNN's: test_cdsac_fast)
    model = CDSAC("MlpPolicy", "Pendulum-v1", learning_starts=10_000, seed=0, device="cpu", **kwargs)
    model.learn(300)  # collects only: learning starts later
    model.set_logger(RecordingLogger())
    return model


def copy_weights_into_sac(model: CDSAC, sac: SAC) -> None:
    """SB3 SAC's actor and critics set to C-DSAC's: the stacked critic layer i is SAC's qf<i>, transposed."""
    sac.actor.load_state_dict(model.actor.state_dict())
    stacked = [layer for layer in model.critic.z_net if hasattr(layer, "weight")]
    with th.no_grad():
        for i, q_net in enumerate(sac.critic.q_networks):
            linears = [layer for layer in q_net if isinstance(layer, th.nn.Linear)]
            for linear, layer in zip(linears, stacked, strict=True):
                linear.weight.copy_(layer.weight[i].T)
                linear.bias.copy_(layer.bias[i, 0])
    sac.critic_target.load_state_dict(sac.critic.state_dict())
    model.critic_target.load_state_dict(model.critic.state_dict())


def train_both(model, sac, gradient_steps: int) -> None:
    for algorithm in (model, sac):
        th.manual_seed(7)
        np.random.seed(7)  # the replay buffer samples with NumPy's global generator
        algorithm.train(gradient_steps, batch_size=64)


@pytest.mark.parametrize(
    "options",
    [{"ent_coef": 0.2}, {"ent_coef": "auto"}, {"ent_coef": 0.2, "use_sde": True}, {"ent_coef": 0.2, "target_update_interval": 2},
     {"ent_coef": 0.2, "n_steps": 3}],
    ids=["fixed-alpha", "auto-alpha", "gsde", "target-interval-2", "n-steps-3"],
)
def test_sac_mode_is_sb3_sac(options):
    """From the same weights and batches, CDSAC(distributional=False) and SB3's SAC end with the same
    parameters (actor, critics, targets, log α) and log the same losses.

    To float32 rounding, not bit for bit: C-DSAC evaluates its twin critics as one batched matrix
    product (``StackedLinear``), whose bias gradients sum over the batch in another order than SAC's
    per-critic ``nn.Linear``; the parameters then differ in their last bit or two (about 1e-9 after
    five updates of size ~1e-4: one learning-rate step too many or too few, or a loss scaled by two,
    would be 1e5 times the tolerance).
    """
    model = filled_model(distributional=False, **options)
    sac = SAC("MlpPolicy", "Pendulum-v1", learning_starts=10_000, seed=1, device="cpu",
              policy_kwargs={"net_arch": HIDDEN}, **options)
    sac.set_logger(RecordingLogger())
    sac.replay_buffer = copy.deepcopy(model.replay_buffer)
    copy_weights_into_sac(model, sac)
    before = [p.detach().clone() for p in model.critic.parameters()]

    train_both(model, sac, gradient_steps=5)

    close = {"rtol": 1e-6, "atol": 1e-8}
    for mine, theirs in zip(model.actor.parameters(), sac.actor.parameters(), strict=True):
        th.testing.assert_close(mine, theirs, **close)
    for critic, sac_critic in ((model.critic, sac.critic), (model.critic_target, sac.critic_target)):
        stacked = [layer for layer in critic.z_net if hasattr(layer, "weight")]
        for i, q_net in enumerate(sac_critic.q_networks):
            linears = [layer for layer in q_net if isinstance(layer, th.nn.Linear)]
            for linear, layer in zip(linears, stacked, strict=True):
                th.testing.assert_close(layer.weight[i].T, linear.weight, **close)
                th.testing.assert_close(layer.bias[i, 0], linear.bias, **close)
    if model.log_ent_coef is not None:
        th.testing.assert_close(model.log_ent_coef, sac.log_ent_coef, **close)
    records, sac_records = model.logger.records, sac.logger.records
    assert [key for key, _ in records] == [key for key, _ in sac_records]
    np.testing.assert_allclose([v for _, v in records], [v for _, v in sac_records], rtol=1e-6)
    # the critics moved by far more than the tolerance: the comparison is not of two untouched copies
    assert min((p - b).abs().max().item() for p, b in zip(model.critic.parameters(), before, strict=True)) > 1e-4


def constant_target_sigma(model: CDSAC, raw: float) -> float:
    """Make every target critic predict σ̄ = σ_min + softplus(raw) and return that σ̄ (float32)."""
    last = model.critic_target.z_net[-1]
    with th.no_grad():
        last.weight[..., 1] = 0.0
        last.bias[..., 1] = raw
    return float(model.critic_target.sigma_min + th.nn.functional.softplus(th.tensor(raw)))


def captured_targets(model: CDSAC) -> tuple[np.ndarray, th.Tensor, th.Tensor]:
    """One gradient step; return the sampled buffer indices, the target σ' and the dones passed to the loss."""
    seen = {}
    get_samples, loss = model.replay_buffer._get_samples, model.cramer_loss

    def spy_samples(batch_inds, env=None):
        seen["inds"] = batch_inds.copy()
        seen["data"] = get_samples(batch_inds, env)
        return seen["data"]

    def spy_loss(q, sigma, target_q, target_sigma):
        seen["target_sigma"] = target_sigma.clone()
        return loss(q, sigma, target_q, target_sigma)

    model.replay_buffer._get_samples, model.cramer_loss = spy_samples, spy_loss
    np.random.seed(3)
    model.train(1, batch_size=128)
    return seen["inds"], seen["target_sigma"], seen["data"].dones


@pytest.mark.parametrize("n_steps", [1, 3])
def test_target_sigma_is_discounted_by_gamma_to_the_n(n_steps):
    """σ' = γ^k σ̄ with k = min(n, steps to the newest transition): the n-step target's law is
    Σγ^j r_j + γ^n Z̄, so its σ scales as its bootstrapped mean does (the docstring's promise)."""
    model = filled_model(n_steps=n_steps, gamma=0.9)
    sigma_bar = constant_target_sigma(model, raw=2.0)
    inds, target_sigma, dones = captured_targets(model)
    assert not bool(dones.any())  # Pendulum never terminates and 300 steps stay inside one episode
    # NStepReplayBuffer stops a return at the newest transition (pos - 1), whose successor is unknown
    steps = np.minimum(n_steps, model.replay_buffer.pos - inds)
    expected = th.tensor(0.9**steps * sigma_bar, dtype=th.float32)[:, None]
    th.testing.assert_close(target_sigma, expected, rtol=2e-6, atol=0)
    if n_steps == 3:
        assert (steps == 3).mean() > 0.9


def test_gsde_resamples_the_noise_at_every_gradient_step_and_trains_log_std():
    model = filled_model(use_sde=True)
    calls = []
    reset_noise = model.actor.reset_noise
    model.actor.reset_noise = lambda *args, **kwargs: (calls.append(1), reset_noise(*args, **kwargs))[1]
    log_std = model.actor.log_std.detach().clone()
    model.train(4, batch_size=64)
    assert len(calls) == 4
    assert not th.equal(model.actor.log_std, log_std)  # gSDE's exploration matrix is learned


def test_target_update_interval_polyak_updates_every_nth_gradient_step():
    """θ̄ ← τθ + (1 - τ)θ̄ after gradient steps 0 and 2 of 4 with interval 2, from the critic's
    parameters right after each of those steps (recorded independently of train())."""
    model = filled_model(target_update_interval=2, tau=0.1)
    target = [p.detach().clone() for p in model.critic_target.parameters()]
    after_step = []
    step = model.critic.optimizer.step

    def recording_step(*args, **kwargs):
        result = step(*args, **kwargs)
        after_step.append([p.detach().clone() for p in model.critic.parameters()])
        return result

    model.critic.optimizer.step = recording_step
    model.train(4, batch_size=64)
    assert len(after_step) == 4
    for updated in (after_step[0], after_step[2]):
        target = [0.1 * theta + 0.9 * theta_bar for theta, theta_bar in zip(updated, target, strict=True)]
    for expected, actual in zip(target, model.critic_target.parameters(), strict=True):
        th.testing.assert_close(actual, expected, rtol=1e-6, atol=1e-7)
    # and not after step 3: the target is not the one updated from the last critic too
    wrong = [0.1 * theta + 0.9 * theta_bar for theta, theta_bar in zip(after_step[3], target, strict=True)]
    assert not all(th.allclose(w, a) for w, a in zip(wrong, model.critic_target.parameters(), strict=True))
