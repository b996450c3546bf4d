"""The training step's dense matrix products through oneDNN rather than the BLAS library (MKL).

PyTorch's CPU build multiplies float32 matrices with MKL, which on this project's AMD EPYC machines
takes a slower code path than oneDNN (bundled with PyTorch as MKL-DNN): one 256 x 256 by 256 x 255
product, one thread, measured about 2x faster through ``torch.ops.mkldnn._linear_pointwise`` than
through ``torch.addmm``. The functions below are linear layers whose forward and backward products
all go through oneDNN, with autograd formulas of their own; the arithmetic is the same, only the order
of the float32 sums inside each product differs (results agree to ~1e-6 relative).

Why not ``torch.compile``: inductor's CPU code for the critic and actor losses' forward and backward
passes (Hopper-v4, thesis networks, batch 256) measured 9.45 ms CPU against eager's 9.46, after 80 s of
compilation; it keeps the matrix products, about three quarters of the step, in the same BLAS calls.

``backward(inputs=...)`` prunes the gradients nobody asked for (C-DSAC's actor loss flows through the
critics without their weight gradients); a custom autograd function is called regardless, so each
backward asks the engine (``_will_engine_execute_node``) which of its inputs' gradients it will use.
"""

from __future__ import annotations

import torch as th
from torch import nn
from torch.nn import functional as F

#: The choices of :func:`check_implementation`: ``"eager"`` is PyTorch's own kernels (SB3's code as it
#: is), ``"onednn"`` the dense products of this module.
IMPLEMENTATIONS = ("eager", "onednn")

#: Below this size of a matrix dimension the BLAS library is as fast or faster (tiny output layers,
#: single-row predictions): those products stay with it.
SMALL = 16


def available() -> bool:
    """Whether this PyTorch build has oneDNN's linear kernel."""
    return th.backends.mkldnn.is_available() and hasattr(th.ops.mkldnn, "_linear_pointwise")


def check_implementation(implementation: str, device: th.device) -> None:
    """Raise ``ValueError`` unless ``implementation`` is one of :data:`IMPLEMENTATIONS` and can run on ``device``."""
    if implementation not in IMPLEMENTATIONS:
        raise ValueError(f"Unknown implementation {implementation!r}; accepted: {', '.join(map(repr, IMPLEMENTATIONS))}")
    if implementation == "onednn" and (th.device(device).type != "cpu" or not available()):
        raise ValueError(f"implementation 'onednn' needs the CPU and a PyTorch build with oneDNN, got device {device} "
                         f"(oneDNN available: {available()}); use implementation='eager'")


def default_implementation(device: th.device) -> str:
    """``"onednn"`` where it can run (the CPU with oneDNN), ``"eager"`` elsewhere."""
    return "onednn" if th.device(device).type == "cpu" and available() else "eager"


def _mm(a: th.Tensor, b_t: th.Tensor, bias: th.Tensor | None = None) -> th.Tensor:
    """a @ b_t.T (+ bias): a (m, k), b_t (n, k).

    By oneDNN unless the output has few columns (a critic's (Q, σ) layer, an actor's mean) or the sum is
    short (a first layer's few inputs), where the BLAS library is faster in the right layout: for few
    columns as the transpose b_t @ a.T with b_t contiguous, for a short sum with both factors contiguous
    (measured: 10-25 µs against 45-120 µs for the other layouts). The result is contiguous.
    """
    if a.device.type != "cpu" or b_t.shape[0] < SMALL:
        b_t = b_t.contiguous()
        out = th.mm(b_t, a.t()) if bias is None else th.addmm(bias.unsqueeze(1), b_t, a.t())
        return out.t().contiguous()
    if a.shape[1] < SMALL:
        a, b = a.contiguous(), b_t.t().contiguous()
        return th.mm(a, b) if bias is None else th.addmm(bias, a, b)
    return th.ops.mkldnn._linear_pointwise(a, b_t, bias, "none", [], "")


def _needed(ctx, index: int) -> bool:
    """Whether the autograd engine will use the gradient of the function's input ``index``."""
    if not ctx.needs_input_grad[index]:
        return False
    node = ctx.next_functions[index][0]
    if node is None:
        return False
    try:
        return th._C._will_engine_execute_node(node)
    except RuntimeError:  # autograd.grad() with leaf inputs cannot tell: compute the gradient
        return True


class _Linear(th.autograd.Function):
    """x @ weight.T + bias, x (batch, in), weight (out, in), bias (out,) or None: ``F.linear``."""

    @staticmethod
    def forward(ctx, x, weight, bias):  # noqa: D102
        ctx.save_for_backward(x, weight)
        ctx.has_bias = bias is not None
        return _mm(x, weight, bias)

    @staticmethod
    @th.autograd.function.once_differentiable
    def backward(ctx, grad):  # noqa: D102
        x, weight = ctx.saved_tensors
        grad = grad.contiguous()
        grad_x = _mm(grad, weight.t()) if _needed(ctx, 0) else None
        grad_weight = _mm(grad.t(), x.t()) if _needed(ctx, 1) else None
        grad_bias = grad.sum(0) if ctx.has_bias and _needed(ctx, 2) else None
        return grad_x, grad_weight, grad_bias


class _StackedLinear(th.autograd.Function):
    """bias + x @ weight per member: bias (n, 1, out), x (n, batch, in), weight (n, in, out): ``th.baddbmm``."""

    @staticmethod
    def forward(ctx, bias, x, weight):  # noqa: D102
        ctx.save_for_backward(x, weight)
        return th.stack([_mm(x[k], weight[k].t(), bias[k, 0]) for k in range(weight.shape[0])])

    @staticmethod
    @th.autograd.function.once_differentiable
    def backward(ctx, grad):  # noqa: D102
        x, weight = ctx.saved_tensors
        grad = grad.contiguous()
        members = range(weight.shape[0])
        grad_bias = grad.sum(1, keepdim=True) if _needed(ctx, 0) else None
        grad_x = th.stack([_mm(grad[k], weight[k]) for k in members]) if _needed(ctx, 1) else None
        grad_weight = th.stack([_mm(x[k].t(), grad[k].t()) for k in members]) if _needed(ctx, 2) else None
        return grad_bias, grad_x, grad_weight


def linear(x: th.Tensor, weight: th.Tensor, bias: th.Tensor | None) -> th.Tensor:
    """``F.linear`` through oneDNN, for inputs of any leading shape; ``F.linear`` itself for fewer than
    :data:`SMALL` rows (acting on one observation: oneDNN takes 4x as long there)."""
    if x.numel() < SMALL * x.shape[-1]:
        return F.linear(x, weight, bias)
    if x.dim() == 2:
        return _Linear.apply(x, weight, bias)
    return _Linear.apply(x.reshape(-1, x.shape[-1]), weight, bias).reshape(*x.shape[:-1], weight.shape[0])


def stacked_linear(bias: th.Tensor, x: th.Tensor, weight: th.Tensor) -> th.Tensor:
    """``th.baddbmm(bias, x, weight)`` through oneDNN (bias (n, 1, out), x (n, batch, in), weight (n, in, out));
    ``th.baddbmm`` itself for fewer than :data:`SMALL` rows."""
    if x.shape[1] < SMALL:
        return th.baddbmm(bias, x, weight)
    return _StackedLinear.apply(bias, x, weight)


class Linear(nn.Linear):
    """``nn.Linear`` that multiplies through oneDNN while its ``onednn`` is true (the same parameters
    and state dict; :func:`use_onednn` switches it)."""

    onednn = False

    def forward(self, x: th.Tensor) -> th.Tensor:  # noqa: D102
        if self.onednn:
            return linear(x, self.weight, self.bias)
        return super().forward(x)


def use_onednn(module: nn.Module, enabled: bool) -> None:
    """Switch every linear layer of ``module`` to oneDNN's products or back.

    Switched on, plain ``nn.Linear`` layers (SB3's actor) become :class:`Linear`, which keeps their
    parameters, state dict keys and random initialisation (the class changes, nothing is rebuilt);
    layers with an ``onednn`` attribute (:class:`agents.gaussian_critic.StackedLinear`) have it set.
    """
    for layer in module.modules():
        if type(layer) is nn.Linear and enabled:
            layer.__class__ = Linear
        if isinstance(layer, Linear) or hasattr(layer, "onednn"):
            layer.onednn = enabled
