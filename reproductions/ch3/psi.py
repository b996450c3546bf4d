"""Confidence-driven updates, observed: |Ψ| against σ from C-DSAC's real training batches (Prop. 3.10).

Section 3.4.1 argues that the critic's gradient weight Ψ = ∂d_e/∂Q shrinks where the predicted σ is
large, so that uncertain (s, a) pairs move the Q-model little. :func:`eval_hook` keeps, at evaluation
points, the most recent training samples (σ, Ψ, Q − Q′, σ′) of a C-DSAC run (``CDSAC.psi_samples``) in the
record as ``psi_samples.csv``; :func:`build` plots |Ψ| against σ over all C-DSAC runs of the profile,
beside the analytic curve of Figure 3.1, and against s/|Q − Q′| (s = √(σ² + σ′²)), where every sample
falls on the one curve 2Φ(1/x) − 1 if the loss behaves as the closed form says.

Config: ``eval_hooks: ["reproductions.ch3.psi:eval_hook"]`` in a profile (kept rows per call:
:data:`ROWS_PER_CALL`, a uniform subsample of the model's recent samples).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from harness.records import read_csv, write_csv_atomic

FILE = "psi_samples.csv"
ROWS_PER_CALL = 256
COLUMNS = ["step", "sigma", "psi", "td_error", "target_sigma"]


def eval_hook(model, hook_ctx: dict[str, Any]) -> dict[str, float]:
    """Append a subsample of ``model.psi_samples`` to the record's ``psi_samples.csv``; C-DSAC only.

    Rows of this step or later (left by a run that was cut off and resumed) are replaced, so a resumed
    run's file equals an uninterrupted one's up to the samples themselves."""
    samples = getattr(model, "psi_samples", None)
    if samples is None or len(samples) == 0:
        return {}
    step = int(hook_ctx["step"])
    rng = np.random.default_rng(hook_ctx["seed"])
    keep = np.sort(rng.choice(len(samples), size=min(ROWS_PER_CALL, len(samples)), replace=False))
    path = Path(hook_ctx["record"]) / FILE
    rows = [r for r in read_csv(path) if int(r["step"]) < step]
    rows += [{"step": step, **{c: float(v) for c, v in zip(COLUMNS[1:], row)}} for row in samples[keep]]
    write_csv_atomic(path, rows, COLUMNS)
    psi_abs = np.abs(samples[:, 1])
    return {"psi_abs_mean": float(psi_abs.mean()), "sigma_mean": float(samples[:, 0].mean())}


def load(ctx) -> Any:
    """All ``psi_samples.csv`` rows of the profile's C-DSAC matrix runs, with env and seed."""
    import pandas as pd

    from reproductions.ch3 import common

    recs = common.records(ctx)
    frames = []
    for _, r in recs.iterrows() if not recs.empty else []:
        path = Path(r["path"]) / FILE
        if r["algorithm"] == "cdsac" and path.exists():
            df = pd.read_csv(path)
            df["env"], df["seed"] = r["env"], r["seed"]
            frames.append(df)
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=COLUMNS + ["env", "seed"])


def build(ctx):
    from scipy import special

    from harness import plotting
    from harness.report import Artefact
    from reproductions.ch3 import common

    art_id, title = "Ψ vs σ", "Confidence-driven updates observed: |Ψ| against σ in C-DSAC's training batches"
    thesis = "argued (Lemma 3.9, Prop. 3.10): Ψ → 0 as σ grows, so uncertain pairs update the critic less"
    df = load(ctx)
    budget = common.budget_of(ctx, common.records(ctx))
    if df.empty:
        return Artefact(art_id, title, "not run", thesis=thesis, budget=budget,
                        markdown="No C-DSAC record with `psi_samples.csv` (the profile's `eval_hooks` must name "
                                 "`reproductions.ch3.psi:eval_hook`).")
    import matplotlib.pyplot as plt

    plotting.style()
    sigma, psi = df["sigma"].to_numpy(), np.abs(df["psi"].to_numpy())
    gap = np.abs(df["td_error"].to_numpy())
    s = np.sqrt(sigma**2 + df["target_sigma"].to_numpy() ** 2)
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.6))
    envs = sorted(df["env"].unique())
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for colour, env in zip(colours, envs):
        m = (df["env"] == env).to_numpy()
        axes[0].scatter(sigma[m], np.maximum(psi[m], 1e-6), s=3, alpha=0.3, color=colour, label=env, rasterized=True)
        x = s[m] / np.maximum(gap[m], 1e-12)
        axes[1].scatter(x, np.maximum(psi[m], 1e-6), s=3, alpha=0.3, color=colour, label=env, rasterized=True)
    grid = np.logspace(-2, 3, 300)
    for g in (0.1, 1.0, 10.0):
        axes[0].plot(grid, special.erf(g / np.sqrt(2 * grid**2)), "--", color="0.3", lw=0.8)
        axes[0].annotate(f"|Q−Q′| = {g:g}", (grid[-60], special.erf(g / np.sqrt(2 * grid[-60] ** 2))), fontsize=6, color="0.3")
    x = np.logspace(-3, 4, 300)
    axes[1].plot(x, special.erf(1 / (np.sqrt(2) * x)), "-", color="k", lw=1.2, label="2Φ(1/x) − 1 (closed form)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(1e-6, 2)
        ax.set_ylabel("|Ψ| = |∂d_e/∂Q|")
    axes[0].set_xlabel("predicted σ")
    axes[0].set_title("|Ψ| against σ (dashed: Fig 3.1's true curve, σ′ = 0)")
    axes[1].set_xlabel("x = √(σ² + σ′²) / |Q − Q′|")
    axes[1].set_title("the same samples against σ in units of the TD error")
    axes[1].legend(loc="lower left", markerscale=3)
    plotting.budget_note(axes[1], f"{ctx.profile}: {budget}")
    files = plotting.save(fig, ctx.figures_dir / "psi_vs_sigma")

    # How much σ alone says about |Ψ|, against σ measured in units of the TD error
    log_sigma, log_x = np.log(sigma), np.log(s / np.maximum(gap, 1e-12))
    rho_sigma = float(_spearman(log_sigma, psi))
    rho_x = float(_spearman(log_x, psi))
    closed = special.erf(df["td_error"].to_numpy() / np.sqrt(2 * s**2))
    worst = float(np.max(np.abs(closed - df["psi"].to_numpy())))
    lo, hi = np.quantile(sigma, [0.1, 0.9])
    small, large = psi[sigma <= lo], psi[sigma >= hi]
    md = (f"{len(df)} samples (σ, Ψ, Q − Q′, σ′) from the training batches of {df.groupby(['env', 'seed']).ngroups} C-DSAC "
          f"run(s), kept at evaluation points. Every observed Ψ equals the closed form 2Φ((Q − Q′)/s) − 1 to {worst:.1e}. "
          f"Spearman correlation of |Ψ| with σ: {rho_sigma:+.2f}; with s/|Q − Q′|: {rho_x:+.2f}. "
          f"Mean |Ψ| in the lowest decile of σ (σ ≤ {lo:.3g}): {small.mean():.3f}; in the highest (σ ≥ {hi:.3g}): {large.mean():.3f}. "
          "Ψ shrinks with σ only in units of the TD error (right panel): a large σ damps the update of a pair whose "
          "mean error is smaller than σ, and leaves the update of a pair with a larger error at full weight.")
    if rho_sigma < -0.3 and large.mean() < small.mean():
        verdict = "supported: |Ψ| falls with σ in the training batches"
    elif rho_sigma > 0.3:
        verdict = "contradicted: |Ψ| rises with σ in the training batches"
    else:
        verdict = "not resolved: σ alone does not order |Ψ|"
    if ctx.profile == "smoke":
        verdict = "not testable at this budget"
    elif ctx.profile != "full":
        verdict = verdict.replace(":", " at this budget:", 1)
    return Artefact(art_id, title, "generated", files=files, thesis=thesis, budget=budget, verdict=verdict,
                    ours=f"ρ(|Ψ|, σ) = {rho_sigma:+.2f}; ρ(|Ψ|, s/|Q−Q′|) = {rho_x:+.2f}", markdown=md)


def _spearman(a: np.ndarray, b: np.ndarray) -> float:
    from scipy import stats

    if len(a) < 3 or np.all(a == a[0]) or np.all(b == b[0]):
        return float("nan")
    return float(stats.spearmanr(a, b).statistic)
