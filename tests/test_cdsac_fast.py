"""C-DSAC's oneDNN kernels (``implementation="onednn"``, :mod:`agents.onednn`) against the eager step.

The eager step (PyTorch's own kernels) is the reference pinned bit for bit in ``test_cdsac_pinned``; the
oneDNN step must do the same arithmetic, so from one state and one batch it must give the same losses,
gradients and new parameters to float32 rounding (the sums inside each matrix product run in another
order), and it must really run through oneDNN.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch as th
from torch.nn import functional as F

from agents import onednn
from agents.cdsac import CDSAC
from tests.test_cdsac_pinned import RecordingLogger

th.set_num_threads(1)

#: Relative tolerance of the comparison: float32 products of a few hundred terms summed in another order
#: differ by ~1e-7 relative; a wrong transpose, a missing bias gradient or a loss scaled by two by O(1).
RTOL = 1e-5

pytestmark = pytest.mark.skipif(not onednn.available(), reason="this PyTorch build has no oneDNN")


@pytest.fixture
def counted_products(monkeypatch) -> list[tuple]:
    """Every product of :mod:`agents.onednn`, as (rows, inner, columns)."""
    calls: list[tuple] = []
    product = onednn._mm

    def counting(a, b_t, bias=None):
        calls.append((a.shape[0], a.shape[1], b_t.shape[0]))
        return product(a, b_t, bias)

    monkeypatch.setattr(onednn, "_mm", counting)
    return calls


def close(actual: th.Tensor, expected: th.Tensor, what: str) -> None:
    """Equal to RTOL relative to the tensor's largest entry (entries near zero get the same absolute slack)."""
    scale = expected.abs().max().item()
    th.testing.assert_close(actual, expected, rtol=RTOL, atol=RTOL * scale, msg=lambda m: f"{what}: {m}")


def trained_pair(**options) -> tuple[CDSAC, CDSAC]:
    """An eager C-DSAC after 50 updates on Pendulum (thesis networks, Adam moments filled) and its copy on oneDNN."""
    eager = CDSAC("MlpPolicy", "Pendulum-v1", learning_starts=250, seed=0, device="cpu", implementation="eager", **options)
    eager.learn(300)
    fast = copy.deepcopy(eager)
    fast.implementation = "onednn"
    onednn.use_onednn(fast.policy, True)
    for model in (eager, fast):
        model.set_logger(RecordingLogger())
    return eager, fast


@pytest.mark.parametrize("options", [{}, {"ent_coef": "auto"}, {"cramer": "grid"}, {"distributional": False}],
                         ids=["closed", "auto-alpha", "grid", "sac-mode"])
def test_onednn_step_equals_the_eager_step(options, counted_products):
    """One gradient step from the same state and batch: the same logged losses, gradients of every
    parameter (those of the step's last backward pass: the critic's, the actor's, log α's) and new
    parameters (targets included), to float32 rounding."""
    eager, fast = trained_pair(**options)
    before = {name: p.detach().clone() for name, p in eager.policy.named_parameters()}
    counted_products.clear()
    for model in (eager, fast):
        th.manual_seed(7)
        np.random.seed(7)  # the replay buffer samples with NumPy's global generator
        model.train(1, batch_size=256)
    # the eager step never touches the oneDNN functions; the fast one sends every product of its two
    # networks' forward and backward passes through them
    assert len(counted_products) >= 30, counted_products
    assert any(min(shape) >= onednn.SMALL for shape in counted_products)

    logged, fast_logged = dict(eager.logger.records), dict(fast.logger.records)
    assert logged.keys() == fast_logged.keys()
    for key, value in logged.items():
        assert fast_logged[key] == pytest.approx(value, rel=RTOL, abs=1e-7), key
    moved = 0.0
    for (name, p), q in zip(eager.policy.named_parameters(), fast.policy.parameters(), strict=True):
        assert (p.grad is None) == (q.grad is None), name
        if p.grad is not None:
            close(q.grad, p.grad, f"gradient of {name}")
        # the new parameters: their step from the common start, within the tolerance of its size
        step, fast_step = p.detach() - before[name], q.detach() - before[name]
        th.testing.assert_close(fast_step, step, rtol=RTOL, atol=RTOL * p.abs().max().item(), msg=name)
        moved = max(moved, step.abs().max().item())
    if eager.log_ent_coef is not None:
        close(fast.log_ent_coef.grad, eager.log_ent_coef.grad, "gradient of log α")
        close(fast.log_ent_coef.detach(), eager.log_ent_coef.detach(), "log α")
    assert moved > 1e-5  # the step moved the parameters: the comparison is not of two untouched copies
    # and the two kernels did differ: bit-identical gradients would mean oneDNN never ran
    assert any(not th.equal(p.grad, q.grad) for p, q in zip(eager.critic.parameters(), fast.critic.parameters(), strict=True))


def check_against(function, reference, inputs: tuple[th.Tensor, ...], upstream: th.Tensor, what: str) -> None:
    """``function(*inputs)`` equals ``reference(*inputs)``, and so do the gradients of every input."""
    expected = reference(*inputs)
    expected_grads = th.autograd.grad(expected, inputs, upstream)
    actual = function(*inputs)
    close(actual, expected, what)
    for i, (got, want) in enumerate(zip(th.autograd.grad(actual, inputs, upstream), expected_grads, strict=True)):
        close(got, want, f"{what}: gradient of input {i}")


@pytest.mark.parametrize("shape", [(64, 3, 256), (64, 256, 255), (64, 255, 2), (20, 256, 256), (1, 256, 256)], ids=str)
def test_linear_and_stacked_linear_match_torch(shape):
    """Values and gradients of every input, against ``F.linear`` and ``th.baddbmm``, over the small-dimension
    branches (few inputs, few outputs, few rows, one row: PyTorch's own functions) and the oneDNN one."""
    rows, inner, columns = shape
    generator = th.Generator().manual_seed(0)

    def randn(*size):
        return th.randn(*size, generator=generator, requires_grad=True)

    check_against(onednn.linear, F.linear, (randn(rows, inner), randn(columns, inner), randn(columns)),
                  th.randn(rows, columns, generator=generator), "linear")
    check_against(onednn.stacked_linear, th.baddbmm, (randn(2, 1, columns), randn(2, rows, inner), randn(2, inner, columns)),
                  th.randn(2, rows, columns, generator=generator), "stacked linear")


def test_backward_computes_only_the_gradients_asked_for(counted_products):
    """``backward(inputs=[x])`` (the actor's loss through the critics) skips the weight gradient's product."""
    x = th.randn(32, 64, requires_grad=True)
    weight = th.randn(48, 64, requires_grad=True)
    y = onednn.linear(x, weight, None)
    counted_products.clear()
    y.sum().backward(inputs=[x])
    assert counted_products == [(32, 48, 64)] and weight.grad is None and x.grad is not None
    counted_products.clear()
    onednn.linear(x, weight, None).sum().backward()
    assert weight.grad is not None and len(counted_products) == 3  # forward, input and weight gradients


def test_default_choice_save_load_and_errors(tmp_path):
    """New models on the CPU get oneDNN; the choice survives save/load; a model saved before the choice
    existed loads as eager; a bad value names what is accepted."""
    model = CDSAC("MlpPolicy", "Pendulum-v1", learning_starts=50, batch_size=32, seed=0, device="cpu")
    assert model.implementation == "onednn" == CDSAC.default_implementation("cpu")
    assert model.critic.z_net[0].onednn and model.actor.mu.onednn and model.critic_target.z_net[0].onednn
    model.learn(60)
    model.save(tmp_path / "fast")
    loaded = CDSAC.load(tmp_path / "fast", device="cpu")
    assert loaded.implementation == "onednn" and loaded.actor.latent_pi[0].onednn
    th.testing.assert_close(loaded.actor.mu.weight, model.actor.mu.weight, rtol=0, atol=0)
    del model.implementation  # what a model saved by the code before the option looks like
    model.save(tmp_path / "old")
    old = CDSAC.load(tmp_path / "old", device="cpu")
    assert old.implementation == "eager" and not old.critic.z_net[0].onednn and type(old.actor.mu) is th.nn.Linear
    eager = CDSAC("MlpPolicy", "Pendulum-v1", seed=0, device="cpu", implementation="eager")
    assert not eager.critic.z_net[0].onednn and type(eager.actor.mu) is th.nn.Linear
    with pytest.raises(ValueError, match=r"Unknown implementation 'compiled'; accepted: 'eager', 'onednn'"):
        CDSAC("MlpPolicy", "Pendulum-v1", device="cpu", implementation="compiled")
