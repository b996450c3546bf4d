"""Figure 3.4: evaluation return against env steps, mean ± std over seeds, one panel per task."""

from __future__ import annotations

import numpy as np

from harness import plotting
from harness.report import Artefact, ReportContext
from reproductions.ch3 import common, curves


def build(ctx: ReportContext) -> Artefact:
    plotting.style()
    cur = common.curves(ctx)
    recs = common.records(ctx)
    budget = common.budget_of(ctx, recs)
    if cur.empty:
        return Artefact("Fig 3.4", "Learning curves per task, every algorithm", "not run", budget=budget)
    import matplotlib.pyplot as plt

    envs = [e for e in common.env_order(ctx) if e in set(cur["env"])]
    algos = [a for a in common.algo_order(ctx) if a in set(cur["algorithm"])]
    files = []
    for env in envs:
        fig, ax = plt.subplots(figsize=(4.2, 3.0))
        curves.draw(ax, cur, env, ctx, algos)
        ax.legend(loc="upper left")
        plotting.budget_note(ax, f"{ctx.profile}: {budget}")
        files += plotting.save(fig, ctx.figures_dir / f"fig_3_4_{env}")
    ncol = min(3, len(envs))
    nrow = int(np.ceil(len(envs) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.0 * ncol, 3.0 * nrow), squeeze=False)
    for ax, env in zip(axes.flat, envs):
        curves.draw(ax, cur, env, ctx, algos)
    for ax in list(axes.flat)[len(envs):]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    # below the panels (bbox_inches="tight" grows the canvas to hold it), clear of the x labels
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=len(algos))
    fig.suptitle(f"Figure 3.4 ({ctx.profile} profile: {budget}); shaded: ± 1 std over seeds; legend: (seeds)")
    combined = plotting.save(fig, ctx.figures_dir / "fig_3_4")
    incomplete = int((cur.drop_duplicates(["algorithm", "env", "seed"])["state"] != "complete").sum())
    md = (f"Deterministic evaluation return every `eval_freq` steps, mean ± std over seeds, per task. "
          f"Algorithms: {', '.join(common.label(ctx, a) for a in algos)}.")
    if incomplete:
        md += f" {incomplete} run(s) are still incomplete and drawn as far as they got."
    full = set(envs) == set(common.env_order(ctx))
    return Artefact("Fig 3.4", "Learning curves per task, every algorithm", "generated" if full and not incomplete else "partial",
                    files=combined + [f for f in files if f.suffix == ".png"], thesis="curves, 1M steps, 5 seeds",
                    ours=f"{len(envs)} task(s), {len(algos)} algorithm(s)", budget=budget, markdown=md)
