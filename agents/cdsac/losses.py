"""Squared Cramér (energy) distance between Gaussian return distributions.

The critic loss of C-DSAC is the energy distance (thesis eq. 3.3)

    d_e(U, V) = ∫ (F_U(x) - F_V(x))² dx

between the predicted return distribution N(Q, σ²) and the soft distributional Bellman target
N(Q', σ'²) (σ' = 0, a Dirac, at terminal states). Two evaluations are provided:

* :func:`cramer_gaussian`, the exact closed form through the identity
  ∫(F_U - F_V)² dx = E|U - V| - ½E|U - U'| - ½E|V - V'| (U' and V' independent copies), whose
  terms are folded-normal means for Gaussians (:func:`cramer_gaussian_fast` is the same with
  hand-written derivatives, for the training loop);
* :func:`cramer_gaussian_grid`, the numerical integration used by the thesis's implementation
  (Table 3.1: 31 "Gauss grid points", "Gauss bounds 15σ").

:func:`cramer_gmm` extends the closed form to Gaussian mixtures (the GMM experiment of
Section 2.3.5.2).

All functions are elementwise over broadcast parameter tensors, differentiable and raise
``ValueError`` on shapes that do not broadcast or on negative standard deviations.
"""

from __future__ import annotations

import functools
import math

import torch as th

SQRT_PI = math.sqrt(math.pi)
SQRT_2 = math.sqrt(2.0)
SQRT_2_OVER_PI = math.sqrt(2.0 / math.pi)

ArrayLike = th.Tensor | float


def _to_tensors(params: tuple[ArrayLike, ...]) -> list[th.Tensor]:
    """Convert to tensors of one floating dtype (the tensors' common one) on the tensors' device."""
    tensors = [p for p in params if isinstance(p, th.Tensor)]
    dtype = functools.reduce(th.promote_types, [t.dtype for t in tensors]) if tensors else th.get_default_dtype()
    if not dtype.is_floating_point:
        dtype = th.get_default_dtype()
    device = tensors[0].device if tensors else None
    return [th.as_tensor(p, dtype=dtype, device=device) for p in params]


def _as_tensors(name: str, **params: ArrayLike) -> list[th.Tensor]:
    """Convert the parameters to tensors and check that their shapes broadcast."""
    converted = _to_tensors(tuple(params.values()))
    try:
        th.broadcast_shapes(*(t.shape for t in converted))
    except RuntimeError as error:
        shapes = ", ".join(f"{key} {tuple(t.shape)}" for key, t in zip(params, converted, strict=True))
        raise ValueError(f"{name}: parameter shapes do not broadcast: {shapes}") from error
    return converted


def _check_non_negative(name: str, **sigmas: th.Tensor) -> None:
    for key, sigma in sigmas.items():
        if bool((sigma < 0).any()):
            raise ValueError(f"{name}: {key} must be non-negative, got minimum {sigma.min().item():.6g}")


def gaussian_mean_abs_difference(
    mu_a: th.Tensor, sigma_a: th.Tensor, mu_b: th.Tensor, sigma_b: th.Tensor
) -> th.Tensor:
    """E|X_a - X_b| for independent X_a ~ N(mu_a, sigma_a²), X_b ~ N(mu_b, sigma_b²), unchecked.

    X_a - X_b ~ N(m, s²) with m = mu_a - mu_b, s² = sigma_a² + sigma_b², and the folded-normal mean
    is E|D| = s·sqrt(2/π)·exp(-m²/(2s²)) + m·(1 - 2Φ(-m/s)), with 1 - 2Φ(-z) = erf(z/√2).
    """
    variance = sigma_a * sigma_a + sigma_b * sigma_b
    # Clamping s away from zero keeps two Diracs (s = 0) finite with zero-not-NaN gradients:
    # z = m/s is then ±huge and the expression tends to |m|.
    s = th.sqrt(variance.clamp_min(th.finfo(variance.dtype).tiny))
    m = mu_a - mu_b
    z = m / s
    return s * SQRT_2_OVER_PI * th.exp(-0.5 * z * z) + m * th.erf(z / SQRT_2)


def cramer_gaussian_unchecked(
    mu_a: th.Tensor, sigma_a: th.Tensor, mu_b: th.Tensor, sigma_b: th.Tensor
) -> th.Tensor:
    """:func:`cramer_gaussian` without argument checks."""
    # E|X_a - X_a'| = 2σ_a/√π for two independent copies of a Gaussian, so the two self-terms give
    # (σ_a + σ_b)/√π.
    return gaussian_mean_abs_difference(mu_a, sigma_a, mu_b, sigma_b) - (sigma_a + sigma_b) / SQRT_PI


def _sum_to_shape(gradient: th.Tensor, shape: th.Size) -> th.Tensor:
    """Undo broadcasting: sum ``gradient`` over the dimensions that were expanded to reach its shape."""
    if gradient.shape == shape:
        return gradient
    leading = gradient.dim() - len(shape)
    dims = tuple(range(leading)) + tuple(i + leading for i, n in enumerate(shape) if n == 1 and gradient.shape[i + leading] != 1)
    return gradient.sum(dim=dims, keepdim=True).reshape(shape)


class _CramerGaussianFast(th.autograd.Function):
    """Closed-form energy distance with its closed-form first derivatives.

    With m = mu_a - mu_b, s² = sigma_a² + sigma_b², z = m/s and φ, Φ the standard normal density
    and CDF: ∂C/∂mu_a = 2Φ(z) - 1 = erf(z/√2) (the gradient weight Ψ of Prop. 3.10),
    ∂C/∂sigma_a = 2φ(z)·sigma_a/s - 1/√π, and the same with the roles of a and b swapped
    (∂C/∂mu_b = -Ψ). A handful of kernels instead of the few dozen autograd records for the
    expression, which matters in the training loop's small tensors.
    """

    @staticmethod
    def forward(ctx, mu_a, sigma_a, mu_b, sigma_b):  # noqa: D102
        variance = sigma_a * sigma_a + sigma_b * sigma_b
        s = th.sqrt(variance.clamp_min(th.finfo(variance.dtype).tiny))
        m = mu_a - mu_b
        z = m / s
        two_pdf = SQRT_2_OVER_PI * th.exp(-0.5 * z * z)  # 2φ(z)
        psi = th.erf(z / SQRT_2)  # 2Φ(z) - 1
        ctx.save_for_backward(psi, two_pdf, s, sigma_a, sigma_b)
        ctx.shapes = (mu_a.shape, sigma_a.shape, mu_b.shape, sigma_b.shape)
        return s * two_pdf + m * psi - (sigma_a + sigma_b) / SQRT_PI

    @staticmethod
    @th.autograd.function.once_differentiable
    def backward(ctx, grad_output):  # noqa: D102
        psi, two_pdf, s, sigma_a, sigma_b = ctx.saved_tensors
        shape_mu_a, shape_sigma_a, shape_mu_b, shape_sigma_b = ctx.shapes
        need_mu_a, need_sigma_a, need_mu_b, need_sigma_b = ctx.needs_input_grad
        grad_mu_a = grad_sigma_a = grad_mu_b = grad_sigma_b = None
        if need_mu_a or need_mu_b:
            grad_psi = grad_output * psi
            grad_mu_a = _sum_to_shape(grad_psi, shape_mu_a) if need_mu_a else None
            grad_mu_b = _sum_to_shape(-grad_psi, shape_mu_b) if need_mu_b else None
        if need_sigma_a or need_sigma_b:
            weight = grad_output * two_pdf / s
            if need_sigma_a:
                grad_sigma_a = _sum_to_shape(weight * sigma_a - grad_output / SQRT_PI, shape_sigma_a)
            if need_sigma_b:
                grad_sigma_b = _sum_to_shape(weight * sigma_b - grad_output / SQRT_PI, shape_sigma_b)
        return grad_mu_a, grad_sigma_a, grad_mu_b, grad_sigma_b


def cramer_gaussian_fast(mu_a: th.Tensor, sigma_a: th.Tensor, mu_b: th.Tensor, sigma_b: th.Tensor) -> th.Tensor:
    """:func:`cramer_gaussian` for the training loop: no argument checks (σ ≥ σ_min > 0 there) and
    hand-written first derivatives (not twice differentiable). Arguments must be tensors."""
    return _CramerGaussianFast.apply(mu_a, sigma_a, mu_b, sigma_b)


def cramer_gaussian(mu_a: ArrayLike, sigma_a: ArrayLike, mu_b: ArrayLike, sigma_b: ArrayLike) -> th.Tensor:
    """Energy distance ∫(F_a(x) - F_b(x))² dx between N(mu_a, sigma_a²) and N(mu_b, sigma_b²) (eq. 3.3).

    Exact closed form, elementwise over the broadcast shape of the four arguments. ``sigma_b = 0``
    (a Dirac target at a terminal state) is valid, and so is ``sigma_a = sigma_b = 0`` (the value is
    then |mu_a - mu_b|, with finite gradients). Its gradient in ``mu_a`` is the gradient weight Ψ
    of Proposition 3.10, 2Φ(m/s) - 1 with m = mu_a - mu_b and s² = sigma_a² + sigma_b².

    :param mu_a: mean of the first distribution (the prediction Q)
    :param sigma_a: standard deviation of the first distribution, >= 0
    :param mu_b: mean of the second distribution (the target Q')
    :param sigma_b: standard deviation of the second distribution, >= 0
    :return: tensor of the broadcast shape
    :raises ValueError: if the shapes do not broadcast or a standard deviation is negative
    """
    mu_a, sigma_a, mu_b, sigma_b = _as_tensors(
        "cramer_gaussian", mu_a=mu_a, sigma_a=sigma_a, mu_b=mu_b, sigma_b=sigma_b
    )
    _check_non_negative("cramer_gaussian", sigma_a=sigma_a, sigma_b=sigma_b)
    return cramer_gaussian_unchecked(mu_a, sigma_a, mu_b, sigma_b)


def _normal_cdf(x: th.Tensor, mu: th.Tensor, sigma: th.Tensor) -> th.Tensor:
    """F_{mu,sigma}(x), a right-continuous unit step at mu where sigma = 0."""
    is_dirac = sigma == 0
    # Dividing by a placeholder 1 on the Dirac branch keeps NaNs out of the unselected branch,
    # which would otherwise leak into the gradient of th.where.
    safe_sigma = th.where(is_dirac, th.ones_like(sigma), sigma)
    gauss = th.special.ndtr((x - mu) / safe_sigma)
    return th.where(is_dirac, (x >= mu).to(x.dtype), gauss)


def cramer_gaussian_grid_unchecked(
    mu_a: th.Tensor,
    sigma_a: th.Tensor,
    mu_b: th.Tensor,
    sigma_b: th.Tensor,
    n_points: int = 31,
    bound: float = 15.0,
) -> th.Tensor:
    """:func:`cramer_gaussian_grid` without argument checks, for the training loop."""
    mu_a, sigma_a, mu_b, sigma_b = th.broadcast_tensors(mu_a, sigma_a, mu_b, sigma_b)
    with th.no_grad():
        # The grid is a quadrature rule, not part of the model: the integrand vanishes at its ends
        # (both CDFs are ~0 or ~1 beyond 15σ), so moving the ends would not change the value.
        low = th.minimum(mu_a - bound * sigma_a, mu_b - bound * sigma_b)
        high = th.maximum(mu_a + bound * sigma_a, mu_b + bound * sigma_b)
        steps = th.linspace(0.0, 1.0, n_points, dtype=mu_a.dtype, device=mu_a.device)
        x = low.unsqueeze(-1) + (high - low).unsqueeze(-1) * steps
    cdf_a = _normal_cdf(x, mu_a.unsqueeze(-1), sigma_a.unsqueeze(-1))
    cdf_b = _normal_cdf(x, mu_b.unsqueeze(-1), sigma_b.unsqueeze(-1))
    return th.trapezoid((cdf_a - cdf_b) ** 2, x, dim=-1)


def cramer_gaussian_grid(
    mu_a: ArrayLike,
    sigma_a: ArrayLike,
    mu_b: ArrayLike,
    sigma_b: ArrayLike,
    n_points: int = 31,
    bound: float = 15.0,
) -> th.Tensor:
    """Energy distance between two Gaussians by numerical integration on a grid (eq. 3.3).

    The thesis's implementation integrates numerically with "Gauss grid points 31" and "Gauss
    bounds 15σ" (Table 3.1) without saying more. Read here as: for every element, one grid of
    ``n_points`` equally spaced points shared by both distributions, spanning the union of
    [mu_a - bound·sigma_a, mu_a + bound·sigma_a] and [mu_b - bound·sigma_b, mu_b + bound·sigma_b]
    (so a Dirac target contributes its location), with the trapezoidal rule applied to
    (F_a - F_b)². Outside the span the integrand is below Φ(-15)² ≈ 1e-101. The grid itself
    carries no gradient; with 31 points its spacing is about σ when the two distributions
    overlap, and the relative error grows when their means are many σ apart (the step from 0 to 1
    of each CDF then falls between a few grid points). The other plausible reading, 31 nodes of a
    Gauss(-Hermite or -Legendre) quadrature rule, is a more accurate rule for the same integral; both
    readings approximate the value that :func:`cramer_gaussian` gives exactly, which is why the
    closed form is the default and the grid an ablation (``CDSAC(cramer="grid")``).

    :param mu_a: mean of the first distribution (the prediction Q)
    :param sigma_a: standard deviation of the first distribution, >= 0
    :param mu_b: mean of the second distribution (the target Q')
    :param sigma_b: standard deviation of the second distribution, >= 0
    :param n_points: number of grid points, >= 2
    :param bound: half-width of each distribution's span in its standard deviations, > 0
    :return: tensor of the broadcast shape
    :raises ValueError: on non-broadcastable shapes, negative standard deviations, or bad grid
        arguments
    """
    if int(n_points) != n_points or n_points < 2:
        raise ValueError(f"cramer_gaussian_grid: n_points must be an integer >= 2, got {n_points!r}")
    if not bound > 0:
        raise ValueError(f"cramer_gaussian_grid: bound must be positive, got {bound!r}")
    mu_a, sigma_a, mu_b, sigma_b = _as_tensors(
        "cramer_gaussian_grid", mu_a=mu_a, sigma_a=sigma_a, mu_b=mu_b, sigma_b=sigma_b
    )
    _check_non_negative("cramer_gaussian_grid", sigma_a=sigma_a, sigma_b=sigma_b)
    return cramer_gaussian_grid_unchecked(mu_a, sigma_a, mu_b, sigma_b, int(n_points), float(bound))


def cramer_gmm(
    weights_p: ArrayLike,
    mu_p: ArrayLike,
    sigma_p: ArrayLike,
    weights_q: ArrayLike,
    mu_q: ArrayLike,
    sigma_q: ArrayLike,
) -> th.Tensor:
    """Energy distance ∫(F_P - F_Q)² dx between two Gaussian mixtures, in closed form.

    P = Σ_k w_k N(mu_k, sigma_k²) and Q likewise; the last dimension indexes the kernels (the two
    mixtures may have different numbers of kernels), leading dimensions broadcast. By
    ∫(F_P - F_Q)² = E|X - Y| - ½E|X - X'| - ½E|Y - Y'| and linearity of expectation over the
    mixture components, each term is a weighted sum of pairwise Gaussian E|·| (folded-normal means).
    Weights are used as given (normalise them beforehand).

    :param weights_p: kernel weights of P, shape (..., K)
    :param mu_p: kernel means of P, shape (..., K)
    :param sigma_p: kernel standard deviations of P, shape (..., K), >= 0
    :param weights_q: kernel weights of Q, shape (..., L)
    :param mu_q: kernel means of Q, shape (..., L)
    :param sigma_q: kernel standard deviations of Q, shape (..., L), >= 0
    :return: tensor of the broadcast leading shape
    :raises ValueError: if the parameters of one mixture have different shapes, the leading shapes
        do not broadcast, or a standard deviation is negative
    """
    weights_p, mu_p, sigma_p, weights_q, mu_q, sigma_q = _as_mixture_tensors(
        weights_p, mu_p, sigma_p, weights_q, mu_q, sigma_q
    )
    _check_non_negative("cramer_gmm", sigma_p=sigma_p, sigma_q=sigma_q)

    def cross_term(w_1, mu_1, s_1, w_2, mu_2, s_2):
        # Σ_kl w_k w_l E|X_k - Y_l| over all kernel pairs: (..., K, 1) against (..., 1, L).
        pair_weights = w_1.unsqueeze(-1) * w_2.unsqueeze(-2)
        pair_abs = gaussian_mean_abs_difference(mu_1.unsqueeze(-1), s_1.unsqueeze(-1), mu_2.unsqueeze(-2), s_2.unsqueeze(-2))
        return (pair_weights * pair_abs).sum(dim=(-2, -1))

    p, q = (weights_p, mu_p, sigma_p), (weights_q, mu_q, sigma_q)
    return cross_term(*p, *q) - 0.5 * cross_term(*p, *p) - 0.5 * cross_term(*q, *q)


def _as_mixture_tensors(*params: ArrayLike) -> list[th.Tensor]:
    """Convert (weights, means, stds) of P then Q to tensors and check their shapes."""
    converted = _to_tensors(params)
    names = ("weights_p", "mu_p", "sigma_p", "weights_q", "mu_q", "sigma_q")
    for first in (0, 3):
        group = converted[first : first + 3]
        if len({t.shape for t in group}) != 1 or group[0].dim() == 0:
            shapes = ", ".join(f"{names[first + i]} {tuple(t.shape)}" for i, t in enumerate(group))
            raise ValueError(f"cramer_gmm: the parameters of one mixture need one shape (..., K): {shapes}")
    try:
        th.broadcast_shapes(converted[0].shape[:-1], converted[3].shape[:-1])
    except RuntimeError as error:
        raise ValueError(
            f"cramer_gmm: leading shapes do not broadcast: P {tuple(converted[0].shape)}, Q {tuple(converted[3].shape)}"
        ) from error
    return converted
