"""The energy-distance losses of C-DSAC against scipy quadrature of ∫(F_a - F_b)² dx (eq. 3.3)."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from scipy import integrate, special

from agents.cdsac.losses import cramer_gaussian, cramer_gaussian_fast, cramer_gaussian_grid, cramer_gmm

th.set_num_threads(1)
# quad warns of round-off when it reaches 1e-11 relative accuracy; the results are still far inside the tolerances
pytestmark = pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")

# Offsets (in standard deviations) where the integrand changes shape; quad integrates between them.
BREAKS = (-40.0, -12.0, -6.0, -3.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0, 6.0, 12.0, 40.0)


def mixture_cdf(x: float, weights, means, stds) -> float:
    return sum(w * (special.ndtr((x - m) / s) if s > 0 else float(x >= m)) for w, m, s in zip(weights, means, stds))


def quad_energy(p: tuple, q: tuple) -> float:
    """∫(F_P - F_Q)² dx by adaptive quadrature for mixtures p, q = (weights, means, stds)."""
    points = sorted({m + k * s for mix in (p, q) for m, s in zip(mix[1], mix[2]) for k in BREAKS})
    total = 0.0
    for a, b in zip(points[:-1], points[1:]):
        if b > a:
            total += integrate.quad(lambda x: (mixture_cdf(x, *p) - mixture_cdf(x, *q)) ** 2, a, b,
                                    epsabs=0.0, epsrel=1e-11, limit=200)[0]
    return total


def quad_cramer(mu_a: float, sigma_a: float, mu_b: float, sigma_b: float) -> float:
    return quad_energy(([1.0], [mu_a], [sigma_a]), ([1.0], [mu_b], [sigma_b]))


def random_gaussian_pairs(n: int, seed: int) -> list[tuple[float, float, float, float]]:
    """σ log-uniform on [0.01, 1000]; mean differences of all magnitudes; every fourth target a Dirac."""
    rng = np.random.default_rng(seed)
    pairs = []
    for i in range(n):
        sigma_a = 10 ** rng.uniform(-2, 3)
        sigma_b = 0.0 if i % 4 == 0 else 10 ** rng.uniform(-2, 3)
        mu_a = rng.normal() * 10 ** rng.uniform(-2, 3)
        mu_b = mu_a + rng.normal() * 10 ** rng.uniform(-2, 3)
        pairs.append((mu_a, sigma_a, mu_b, sigma_b))
    return pairs


def test_closed_form_matches_quadrature():
    for mu_a, sigma_a, mu_b, sigma_b in random_gaussian_pairs(60, seed=0):
        closed = cramer_gaussian(th.tensor(mu_a, dtype=th.float64), sigma_a, mu_b, sigma_b).item()
        reference = quad_cramer(mu_a, sigma_a, mu_b, sigma_b)
        assert closed == pytest.approx(reference, rel=1e-5), (mu_a, sigma_a, mu_b, sigma_b)


def test_closed_form_is_elementwise_and_broadcasts():
    pairs = random_gaussian_pairs(12, seed=1)
    mu_a, sigma_a, mu_b, sigma_b = (th.tensor(col, dtype=th.float64) for col in zip(*pairs))
    batched = cramer_gaussian(mu_a.reshape(6, 2), sigma_a.reshape(6, 2), mu_b.reshape(6, 2), sigma_b.reshape(6, 2))
    single = th.stack([cramer_gaussian(*(t[i] for t in (mu_a, sigma_a, mu_b, sigma_b))) for i in range(12)])
    assert batched.shape == (6, 2)
    th.testing.assert_close(batched.flatten(), single)
    # A (batch, critics) prediction against a (batch, 1) target, as in the critic loss
    out = cramer_gaussian(mu_a.reshape(6, 2), sigma_a.reshape(6, 2), mu_b[:6].reshape(6, 1), sigma_b[:6].reshape(6, 1))
    assert out.shape == (6, 2)
    assert out[3, 1].item() == pytest.approx(cramer_gaussian(mu_a[7], sigma_a[7], mu_b[3], sigma_b[3]).item())


def test_grid_approaches_closed_form_as_grid_grows():
    for mu_a, sigma_a, mu_b, sigma_b in [(0.0, 1.0, 0.5, 2.0), (3.0, 0.2, -1.0, 0.0), (10.0, 5.0, 100.0, 40.0)]:
        exact = quad_cramer(mu_a, sigma_a, mu_b, sigma_b)
        errors = [
            abs(cramer_gaussian_grid(th.tensor(mu_a, dtype=th.float64), sigma_a, mu_b, sigma_b, n_points=n).item() - exact)
            for n in (11, 31, 101, 1001)
        ]
        assert all(later < earlier for earlier, later in zip(errors, errors[1:])), errors
        assert errors[-1] < 1e-2 * exact


def test_gradient_in_q_matches_finite_difference_of_quadrature():
    for mu_a, sigma_a, mu_b, sigma_b in random_gaussian_pairs(12, seed=2):
        mu = th.tensor(mu_a, dtype=th.float64, requires_grad=True)
        cramer_gaussian(mu, sigma_a, mu_b, sigma_b).backward()
        step = 1e-3 * max(sigma_a, sigma_b)
        finite_difference = (quad_cramer(mu_a + step, sigma_a, mu_b, sigma_b) - quad_cramer(mu_a - step, sigma_a, mu_b, sigma_b)) / (2 * step)
        assert mu.grad.item() == pytest.approx(finite_difference, abs=1e-6), (mu_a, sigma_a, mu_b, sigma_b)
        # and it is the closed form 2Φ(m/s) - 1 of the gradient weight Ψ
        s = np.hypot(sigma_a, sigma_b)
        assert mu.grad.item() == pytest.approx(2 * special.ndtr((mu_a - mu_b) / s) - 1, abs=1e-12)


def test_gradient_in_q_is_minus_two_b():
    """∂C/∂Q = -2B(Q, σ) with B of eq. (3.14), i.e. Lemma 3.8 without its extra factor 1/σ."""
    for mu_a, sigma_a, mu_b, sigma_b in [(0.0, 3.0, 1.0, 0.5), (5.0, 0.1, 4.0, 2.0), (0.0, 50.0, 10.0, 0.0)]:
        mu = th.tensor(mu_a, dtype=th.float64, requires_grad=True)
        cramer_gaussian(mu, sigma_a, mu_b, sigma_b).backward()
        cdf_b = (lambda x: special.ndtr((x - mu_b) / sigma_b)) if sigma_b > 0 else (lambda x: float(x >= mu_b))  # noqa: B023 (used within this pass)
        integrand = lambda x: (special.ndtr((x - mu_a) / sigma_a) - cdf_b(x)) * np.exp(-0.5 * ((x - mu_a) / sigma_a) ** 2) / (sigma_a * np.sqrt(2 * np.pi))  # noqa: B023 (used within this pass)
        points = sorted({mu_a + k * sigma_a for k in BREAKS} | {mu_b})
        b = sum(integrate.quad(integrand, lo, hi, epsabs=1e-13, limit=200)[0] for lo, hi in zip(points[:-1], points[1:]))
        assert mu.grad.item() == pytest.approx(-2 * b, abs=1e-8)


def test_sigma_gradient_matches_finite_difference():
    mu_a, sigma_a, mu_b, sigma_b = 0.3, 1.7, -0.4, 0.9
    sigma = th.tensor(sigma_a, dtype=th.float64, requires_grad=True)
    cramer_gaussian(th.tensor(mu_a, dtype=th.float64), sigma, mu_b, sigma_b).backward()
    step = 1e-4
    finite_difference = (quad_cramer(mu_a, sigma_a + step, mu_b, sigma_b) - quad_cramer(mu_a, sigma_a - step, mu_b, sigma_b)) / (2 * step)
    assert sigma.grad.item() == pytest.approx(finite_difference, abs=1e-6)


def test_dirac_target_and_two_diracs_have_finite_gradients():
    mu = th.tensor([0.0, 1.0, -2.0], dtype=th.float64, requires_grad=True)
    sigma = th.tensor([0.0, 0.0, 0.5], dtype=th.float64, requires_grad=True)
    target_mu = th.tensor([0.0, 0.0, 0.0], dtype=th.float64)
    value = cramer_gaussian(mu, sigma, target_mu, 0.0)
    value.sum().backward()
    # two Diracs: ∫(F_a - F_b)² = |m|, whose derivative in μ is sign(m) (0 at m = 0, where the clamp holds it)
    assert value[:2].tolist() == pytest.approx([0.0, 1.0], abs=1e-12)
    # against a Dirac target, ∂d/∂μ = Ψ = erf(m/(√2σ)) and ∂d/∂σ = √(2/π)exp(-m²/(2σ²)) - 1/√π
    m, s = -2.0, 0.5
    assert mu.grad.tolist() == pytest.approx([0.0, 1.0, special.erf(m / (np.sqrt(2) * s))], abs=1e-12)
    assert sigma.grad[2].item() == pytest.approx(np.sqrt(2 / np.pi) * np.exp(-0.5 * (m / s) ** 2) - 1 / np.sqrt(np.pi), abs=1e-12)
    assert th.isfinite(sigma.grad).all()  # at σ = 0 itself the one-sided derivative is not defined
    # the grid loss against a Dirac target: off the Dirac, its gradient is the closed form's Ψ to the
    # grid's accuracy; at m = 0 the Dirac's step falls on a grid point and only finiteness holds
    grid_mu = mu.detach().clone().requires_grad_()
    grid_value = cramer_gaussian_grid(grid_mu, sigma.detach().clamp_min(0.1), target_mu, 0.0)
    grid_value.sum().backward()
    assert th.isfinite(grid_value[0]) and th.isfinite(grid_mu.grad[0])
    assert grid_mu.grad[1:].tolist() == pytest.approx(mu.grad[1:].tolist(), abs=1e-3)


def test_training_loss_matches_autograd_of_the_closed_form():
    """The hand-written derivatives of the training loop's loss equal autograd's, broadcasting included."""
    generator = th.Generator().manual_seed(0)
    mu_a = th.randn(64, 2, dtype=th.float64, generator=generator) * 10
    sigma_a = 10 ** (th.rand(64, 2, dtype=th.float64, generator=generator) * 5 - 2)
    mu_b = th.randn(64, 1, dtype=th.float64, generator=generator) * 10
    sigma_b = 10 ** (th.rand(64, 1, dtype=th.float64, generator=generator) * 5 - 2)
    sigma_b[::4] = 0.0  # Dirac targets
    weights = th.rand(64, 2, dtype=th.float64, generator=generator)
    results = []
    for loss in (cramer_gaussian, cramer_gaussian_fast):
        inputs = [t.clone().requires_grad_() for t in (mu_a, sigma_a, mu_b, sigma_b)]
        value = loss(*inputs)
        results.append((value, th.autograd.grad((weights * value).sum(), inputs)))
    (reference, reference_grads), (fast, fast_grads) = results
    th.testing.assert_close(fast, reference)
    for fast_grad, reference_grad in zip(fast_grads, reference_grads):
        th.testing.assert_close(fast_grad, reference_grad)  # values, shapes and dtypes


@pytest.mark.parametrize("loss", [cramer_gaussian, cramer_gaussian_grid])
def test_shape_mismatch_names_the_shapes(loss):
    with pytest.raises(ValueError, match=r"\(3,\).*\(4,\)"):
        loss(th.zeros(3), th.ones(4), 0.0, 1.0)


@pytest.mark.parametrize("loss", [cramer_gaussian, cramer_gaussian_grid])
def test_negative_sigma_raises(loss):
    with pytest.raises(ValueError, match="sigma_b must be non-negative"):
        loss(th.zeros(2), th.ones(2), th.zeros(2), th.tensor([1.0, -0.5]))
    with pytest.raises(ValueError, match="sigma_a must be non-negative"):
        loss(0.0, -1.0, 0.0, 1.0)


def test_grid_rejects_bad_grid_arguments():
    with pytest.raises(ValueError, match="n_points"):
        cramer_gaussian_grid(0.0, 1.0, 0.0, 1.0, n_points=1)
    with pytest.raises(ValueError, match="bound"):
        cramer_gaussian_grid(0.0, 1.0, 0.0, 1.0, bound=0.0)


def test_mixture_energy_distance_matches_quadrature():
    rng = np.random.default_rng(3)
    for _ in range(6):
        p = (rng.dirichlet([1.0, 1.0]), rng.normal(0, 5, 2), 10 ** rng.uniform(-1, 1, 2))
        q = (rng.dirichlet([1.0, 1.0, 1.0]), rng.normal(0, 5, 3), 10 ** rng.uniform(-1, 1, 3))
        closed = cramer_gmm(*(th.tensor(a, dtype=th.float64) for a in (*p, *q))).item()
        assert closed == pytest.approx(quad_energy(p, q), rel=1e-6)


def test_mixture_of_one_kernel_is_the_gaussian_case_and_batches():
    mu_a, sigma_a, mu_b, sigma_b = 1.0, 2.0, -3.0, 0.5
    one = th.ones(1, dtype=th.float64)
    value = cramer_gmm(one, one * mu_a, one * sigma_a, one, one * mu_b, one * sigma_b)
    assert value.item() == pytest.approx(cramer_gaussian(th.tensor(mu_a, dtype=th.float64), sigma_a, mu_b, sigma_b).item())
    means = th.randn(5, 2, generator=th.Generator().manual_seed(0))
    target = (th.tensor([0.5, 0.5]), th.tensor([13.0, 17.0]), th.ones(2))
    batch = cramer_gmm(th.full((5, 2), 0.5), means, th.ones(5, 2), *target)
    rows = th.stack([cramer_gmm(th.full((2,), 0.5), means[i], th.ones(2), *target) for i in range(5)])
    th.testing.assert_close(batch, rows)  # a batch of mixtures is its rows, one by one
    with pytest.raises(ValueError, match="one shape"):
        cramer_gmm(th.ones(2), th.ones(3), th.ones(2), one, one, one)


def test_figures_3_1_and_3_2_build(tmp_path):
    from reproductions.ch3 import fig_3_1_3_2

    report = fig_3_1_3_2.build(tmp_path, "smoke")
    assert report["ids"] == ["Fig 3.1", "Fig 3.2"]
    assert sorted(p.rsplit("/", 1)[-1] for p in report["files"]) == ["fig_3_1.pdf", "fig_3_1.png", "fig_3_2.pdf", "fig_3_2.png"]
    assert all((tmp_path / p.rsplit("/", 1)[-1]).stat().st_size > 0 for p in report["files"])
    assert "extra factor 1/σ" in report["markdown"]
