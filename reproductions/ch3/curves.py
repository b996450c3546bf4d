"""Learning-curve panels shared by Figures 3.4 and 3.5 and the ablation figure."""

from __future__ import annotations

import pandas as pd

from harness import plotting
from harness.report import ReportContext
from reproductions.ch3 import common


def draw(ax, cur: pd.DataFrame, env: str, ctx: ReportContext, algos: list[str]) -> None:
    """Mean ± std over seeds of the evaluation return of each algorithm on one task."""
    for algo in algos:
        c = cur[(cur["env"] == env) & (cur["algorithm"] == algo)]
        if c.empty:
            continue
        piv = c.pivot_table(index="step", columns="seed", values="eval_return_mean")
        mean, std = piv.mean(axis=1), piv.std(axis=1).fillna(0.0)
        ax.plot(piv.index, mean, color=plotting.color(algo), label=f"{common.label(ctx, algo)} ({piv.shape[1]})", lw=1.4)
        ax.fill_between(piv.index, mean - std, mean + std, color=plotting.color(algo), alpha=0.2, lw=0)
    ax.set_title(env)
    ax.set_xlabel("env steps")
    ax.set_ylabel("evaluation return")


def final_stats(cur: pd.DataFrame, algo: str, env: str) -> tuple[float, float, int] | None:
    """Mean and std over seeds of each run's last evaluation, and the number of runs."""
    c = cur[(cur["env"] == env) & (cur["algorithm"] == algo)]
    if c.empty:
        return None
    last = c.sort_values("step").groupby("seed")["eval_return_mean"].last()
    return float(last.mean()), float(last.std()) if len(last) > 1 else 0.0, int(len(last))
