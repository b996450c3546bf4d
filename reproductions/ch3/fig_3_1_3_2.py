"""Figures 3.1 and 3.2: the critic's gradient weight Ψ = ∂C/∂Q and its error ΔΨ as functions of σ.

C(Q, σ) = ∫(F_{Q,σ} - F_{Q',σ'})² dx is the energy distance to a fixed target N(Q', σ'²) (Section 3.4.1).
Both figures are computed twice:

* the true derivative, by autograd through :func:`agents.cdsac.losses.cramer_gaussian` (exact closed
  form), checked at marked points against -2·B(Q, σ) with B of eq. (3.14) by scipy quadrature;
* Lemma 3.8's expression -(2/σ)·B(Q, σ), with B by the same quadrature.

They differ by the factor 1/σ: the lemma's proof uses ∂F_{Q,σ}/∂Q = -φ_{Q,σ}/σ, but φ_{Q,σ}(x) =
f((x - Q)/σ)/σ already holds the 1/σ, so ∂F_{Q,σ}/∂Q = -φ_{Q,σ} and ∂C/∂Q = -2B = 2Φ(m/s) - 1 with
m = Q - Q', s = sqrt(σ² + σ'²). The module's ``build`` writes both figures and a report section with
the numbers behind this finding.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import torch as th
from scipy import integrate, special

from agents.cdsac.losses import cramer_gaussian
from harness import plotting

SIGMA_RANGE = (0.01, 1000.0)  # [σ_min, σ_max] of Table 3.1
TARGET_MEAN = 0.0  # Q' (Fig 3.1)
TARGET_SIGMA = 0.01  # σ' = σ_min: a sharp target, so that σ alone sets the width s
MEAN_GAPS = (0.1, 1.0, 10.0, 100.0)  # Q - Q' (Fig 3.1)
EXACT_GAP = 1.0  # Y* - Q (Fig 3.2): the exact target lies one unit above the prediction
OVERESTIMATIONS = (0.1, 1.0, 10.0, 100.0)  # δ = Ỹ - Y* (Fig 3.2)
N_SIGMAS = 400
N_CHECKS = 13  # quadrature points per curve


def true_gradient(q: float, sigmas: np.ndarray, target_mean: float, target_sigma: float) -> np.ndarray:
    """∂C/∂Q at each σ by autograd through the closed-form energy distance."""
    q_tensor = th.full((len(sigmas),), q, dtype=th.float64, requires_grad=True)
    value = cramer_gaussian(q_tensor, th.as_tensor(sigmas, dtype=th.float64), target_mean, target_sigma)
    (gradient,) = th.autograd.grad(value.sum(), q_tensor)
    return gradient.numpy()


def b_quadrature(q: float, sigma: float, target_mean: float, target_sigma: float) -> float:
    """B(Q, σ) = ∫(F_{Q,σ} - F_{Q',σ'}) φ_{Q,σ} dx, eq. (3.14), by adaptive quadrature."""

    def integrand(x: float) -> float:
        density = math.exp(-0.5 * ((x - q) / sigma) ** 2) / (sigma * math.sqrt(2 * math.pi))
        return (special.ndtr((x - q) / sigma) - special.ndtr((x - target_mean) / target_sigma)) * density

    # φ_{Q,σ} lives on Q ± 40σ; the target's CDF steps within a few σ' of Q'.
    breaks = {q + k * sigma for k in (-40, -8, -3, -1, 0, 1, 3, 8, 40)}
    breaks |= {target_mean + k * target_sigma for k in (-8, -1, 0, 1, 8)}
    points = sorted(p for p in breaks if q - 40 * sigma <= p <= q + 40 * sigma)
    return sum(integrate.quad(integrand, a, b, epsabs=1e-14, epsrel=1e-10, limit=200)[0] for a, b in zip(points[:-1], points[1:]))


def lemma_gradient(q: float, sigma: float, target_mean: float, target_sigma: float) -> float:
    """Lemma 3.8's -(2/σ)·B(Q, σ)."""
    return -2.0 / sigma * b_quadrature(q, sigma, target_mean, target_sigma)


def _loglog_panel(ax, title: str, ylabel: str) -> None:
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("predicted standard deviation σ")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.set_xlim(*SIGMA_RANGE)


def build(out_dir: Path, profile: str) -> dict:
    """Draw Figures 3.1 and 3.2 into ``out_dir``; the profile does not change anything (seconds)."""
    del profile  # exact computations, no budget to scale
    out_dir = Path(out_dir)
    plotting.style()
    import matplotlib.pyplot as plt

    sigmas = np.logspace(math.log10(SIGMA_RANGE[0]), math.log10(SIGMA_RANGE[1]), N_SIGMAS)
    checks = np.logspace(math.log10(SIGMA_RANGE[0]), math.log10(SIGMA_RANGE[1]), N_CHECKS)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    worst_check = 0.0

    # Figure 3.1: ∂C/∂Q for a prediction Q above a fixed target N(Q', σ'²)
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.6), sharey=True)
    for colour, gap in zip(colours, MEAN_GAPS):
        q = TARGET_MEAN + gap
        gradient = true_gradient(q, sigmas, TARGET_MEAN, TARGET_SIGMA)
        minus_two_b = np.array([-2 * b_quadrature(q, s, TARGET_MEAN, TARGET_SIGMA) for s in checks])
        worst_check = max(worst_check, float(np.max(np.abs(true_gradient(q, checks, TARGET_MEAN, TARGET_SIGMA) - minus_two_b))))
        lemma = np.array([lemma_gradient(q, s, TARGET_MEAN, TARGET_SIGMA) for s in sigmas[::8]])
        axes[0].plot(sigmas, gradient, color=colour, label=f"Q − Q′ = {gap:g}")
        axes[0].plot(checks, minus_two_b, "o", color=colour, ms=3, mfc="none")
        axes[1].plot(sigmas[::8], lemma, "--", color=colour, label=f"Q − Q′ = {gap:g}")
        axes[1].plot(sigmas, gradient, color=colour, alpha=0.25)
    _loglog_panel(axes[0], "true ∂C/∂Q (autograd; ○ = −2B by quadrature)", "∂C/∂Q")
    _loglog_panel(axes[1], "Lemma 3.8: −(2/σ)·B(Q, σ) (faint: true)", "")
    axes[0].legend(loc="lower left")
    plotting.budget_note(axes[1], f"target Q′ = {TARGET_MEAN:g}, σ′ = {TARGET_SIGMA:g}")
    files = plotting.save(fig, out_dir / "fig_3_1")

    # Figure 3.2: ΔΨ = |Ψ̃ - Ψ*| between a noisy target Ỹ = N(Y* + δ, σ'²) and the exact Y* = N(Q + 1, σ'²)
    q = 0.0
    exact_mean = q + EXACT_GAP
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.6), sharey=True)
    delta_psi_true: dict[float, np.ndarray] = {}
    for colour, delta in zip(colours, OVERESTIMATIONS):
        psi_exact = true_gradient(q, sigmas, exact_mean, TARGET_SIGMA)
        psi_noisy = true_gradient(q, sigmas, exact_mean + delta, TARGET_SIGMA)
        delta_psi_true[delta] = np.abs(psi_noisy - psi_exact)
        lemma = np.array([
            abs(lemma_gradient(q, s, exact_mean + delta, TARGET_SIGMA) - lemma_gradient(q, s, exact_mean, TARGET_SIGMA))
            for s in sigmas[::8]
        ])
        axes[0].plot(sigmas, np.maximum(delta_psi_true[delta], 1e-300), color=colour, label=f"δ = {delta:g}")
        axes[1].plot(sigmas[::8], lemma, "--", color=colour, label=f"δ = {delta:g}")
        axes[1].plot(sigmas, delta_psi_true[delta], color=colour, alpha=0.25)
    axes[0].plot(sigmas, 2 / sigmas, ":", color="0.3", label="2/σ (bound in Prop. 3.11's proof)")
    axes[1].plot(sigmas, 2 / sigmas, ":", color="0.3")
    _loglog_panel(axes[0], "true ΔΨ (autograd)", "ΔΨ = |Ψ̃ − Ψ*|")
    _loglog_panel(axes[1], "from Lemma 3.8 (faint: true)", "")
    axes[0].set_ylim(1e-6, 1e3)
    axes[0].legend(loc="lower left")
    plotting.budget_note(axes[1], f"Q = {q:g}, Y* = N({exact_mean:g}, {TARGET_SIGMA:g}²), Ỹ = N({exact_mean:g} + δ, {TARGET_SIGMA:g}²)")
    files += plotting.save(fig, out_dir / "fig_3_2")

    return {"ids": ["Fig 3.1", "Fig 3.2"], "files": [str(p) for p in files], "markdown": _markdown(worst_check, delta_psi_true, sigmas)}


def _markdown(worst_check: float, delta_psi_true: dict[float, np.ndarray], sigmas: np.ndarray) -> str:
    table_sigmas = (0.01, 0.1, 1.0, 10.0, 100.0, 1000.0)
    rows = ["| σ | true ∂C/∂Q = 2Φ(m/s) − 1 | Lemma 3.8 −(2/σ)B | ratio lemma/true |", "|---|---|---|---|"]
    q = TARGET_MEAN + 1.0
    for s in table_sigmas:
        true = float(true_gradient(q, np.array([s]), TARGET_MEAN, TARGET_SIGMA)[0])
        lemma = lemma_gradient(q, s, TARGET_MEAN, TARGET_SIGMA)
        rows.append(f"| {s:g} | {true:.4g} | {lemma:.4g} | {lemma / true:.4g} |")
    # A counterexample to the proof's bound ΔΨ ≤ 2/σ: δ = 100 at σ = 10
    i = int(np.argmin(np.abs(sigmas - 10.0)))
    violating = delta_psi_true[100.0][i]
    beyond_bound = {
        d: (float(sigmas[v > 2 / sigmas].min()), float(sigmas[v > 2 / sigmas].max()))
        for d, v in delta_psi_true.items()
        if np.any(v > 2 / sigmas)
    }
    return f"""\
**What was computed.** The gradient weight Ψ = ∂C/∂Q of the energy distance
C(Q, σ) = ∫(F_{{Q,σ}} − F_{{Q′,σ′}})² dx, for σ log-spaced over [σ_min, σ_max] = [0.01, 1000]
(Table 3.1), by autograd through the closed-form `cramer_gaussian`, and Lemma 3.8's expression
−(2/σ)·B(Q, σ) with B of eq. (3.14) by scipy quadrature. The autograd values agree with −2B by
quadrature to {worst_check:.1e} (largest absolute difference at the marked points).

**Targets used.** Fig 3.1: target N(Q′ = {TARGET_MEAN:g}, σ′ = {TARGET_SIGMA:g}) (σ′ = σ_min, so that σ
alone sets the width), predictions Q − Q′ ∈ {{{", ".join(f"{g:g}" for g in MEAN_GAPS)}}}. Fig 3.2: prediction
Q = 0, exact target Y* = N({EXACT_GAP:g}, {TARGET_SIGMA:g}²), noisy target Ỹ = N({EXACT_GAP:g} + δ, {TARGET_SIGMA:g}²) with
overestimation δ ∈ {{{", ".join(f"{d:g}" for d in OVERESTIMATIONS)}}}; ΔΨ = |Ψ̃ − Ψ*|.

**Finding: Lemma 3.8 carries an extra factor 1/σ.** Its proof writes ∂F_{{Q,σ}}/∂Q = −φ_{{Q,σ}}/σ, but
φ_{{Q,σ}}(x) = f((x − Q)/σ)/σ already contains the 1/σ, so ∂F_{{Q,σ}}/∂Q = −φ_{{Q,σ}} and

  ∂C/∂Q = −2·B(Q, σ) = 2Φ(m/s) − 1,  m = Q − Q′, s = √(σ² + σ′²).

For Q − Q′ = 1, σ′ = {TARGET_SIGMA:g}:

{chr(10).join(rows)}

The lemma's value is the true one divided by σ: 100× too large at σ = 0.01, 1000× too small at σ = 1000.

**Consequences for Lemma 3.9 and Propositions 3.10/3.11.** The true |Ψ| is bounded by 1 and saturates
at 1 while s ≪ |Q − Q′| (the loss acts like the absolute error |Q − Q′| on the mean), and decays as
√(2/π)·|Q − Q′|/σ once σ ≫ |Q − Q′|, σ′. So the limits stated in Lemma 3.9, Prop. 3.10 (Ψ → 0 as
σ → ∞) and Prop. 3.11 (ΔΨ → 0) still hold, but the proofs' route through the 2/σ factor does not,
and the weighting is by the TD error measured in units of σ, not by σ alone: Ψ "quickly reducing" with σ
(the thesis's Fig 3.1) is the shape of the lemma's curve, not of the true gradient, which is flat up to
σ ≈ |Q − Q′|. The correct bound is ΔΨ ≤ min(2, √(2/π)·δ/s). The proof's bound ΔΨ ≤ 2/σ is violated:
at σ = 10 with δ = 100 the true ΔΨ is {violating:.3f} > 2/σ = 0.2. Over the plotted range ΔΨ > 2/σ for
{"; ".join(f"δ = {d:g} at σ ∈ [{lo:.3g}, {hi:.3g}]" for d, (lo, hi) in beyond_bound.items())} (for large σ,
ΔΨ ≈ √(2/π)·δ/σ, above 2/σ whenever δ > √(2π) ≈ 2.5). For small σ, ΔΨ is near 0 unless the
overestimation moves the target past the prediction: both gradients saturate at the same sign.
"""
