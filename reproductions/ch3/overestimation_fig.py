"""Overestimation, measured: the critic's estimate against the discounted (soft) return obtained
from the same state-action pairs (Fujimoto et al., 2018), at evaluation points, for SAC, C-DSAC and
TQC (and the other algorithms that ran). See :mod:`harness.overestimation` for the estimator.

The thesis argues (3.4.2) that confidence-driven updates damp overestimation but does not measure it.
"""

from __future__ import annotations

import numpy as np

from harness import plotting
from harness.report import Artefact, ReportContext
from reproductions.ch3 import common

COL = "hook/q_bias"


def build(ctx: ReportContext) -> Artefact:
    import matplotlib.pyplot as plt

    title = "Overestimation: critic estimate minus the return obtained"
    cur = common.curves(ctx)
    if cur.empty or COL not in cur:
        return Artefact("overestimation", title, "not run", thesis="argued (3.4.2), not measured")
    cur = cur[cur[COL].notna()]
    envs = [e for e in common.env_order(ctx) if e in set(cur["env"])]
    algos = [a for a in common.algo_order(ctx) if a in set(cur["algorithm"])]
    plotting.style()
    ncol = min(3, len(envs))
    nrow = int(np.ceil(len(envs) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.0 * nrow), squeeze=False)
    rows = ["| env | " + " | ".join(common.label(ctx, a) for a in algos) + " |", "|---|" + "---|" * len(algos)]
    for ax, env in zip(axes.flat, envs):
        cells = []
        for algo in algos:
            c = cur[(cur["env"] == env) & (cur["algorithm"] == algo)]
            if c.empty:
                cells.append("—")
                continue
            piv = c.pivot_table(index="step", columns="seed", values=COL)
            m, sd = piv.mean(axis=1), piv.std(axis=1).fillna(0.0)
            ax.plot(piv.index, m, color=plotting.color(algo), label=common.label(ctx, algo))
            ax.fill_between(piv.index, m - sd, m + sd, color=plotting.color(algo), alpha=0.2, lw=0)
            last = c.sort_values("step").groupby("seed")[COL].last()
            rel = c.sort_values("step").groupby("seed")["hook/q_bias_relative"].last()
            cells.append(f"{last.mean():+.1f} ({100 * rel.mean():+.0f} %)")
        ax.axhline(0, color="0.5", lw=0.8, ls="--")
        ax.set_title(env)
        ax.set_xlabel("env steps")
        ax.set_ylabel("Q estimate − return")
        ax.legend(loc="best")
        rows.append(f"| {env} | " + " | ".join(cells) + " |")
    for ax in list(axes.flat)[len(envs):]:
        ax.axis("off")
    budget = common.budget_of(ctx, common.records(ctx))
    plotting.budget_note(axes.flat[0], f"{ctx.profile}: {budget}")
    files = plotting.save(fig, ctx.figures_dir / "overestimation")
    md = ("Mean of Q(s, a) − G(s, a) over the state-action pairs of two stochastic-policy episodes per "
          "measurement (steps within 200 of a time-limit truncation left out); positive means overestimation. "
          "Table: the last measurement, mean over runs, with the bias relative to the mean |return| in brackets.\n\n"
          + "\n".join(rows))
    return Artefact("overestimation", title, "generated", files=files, thesis="argued (3.4.2), not measured",
                    ours=f"{len(algos)} algorithm(s), {len(envs)} task(s)", budget=budget, markdown=md)
