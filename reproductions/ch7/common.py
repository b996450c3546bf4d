"""What the chapter 7 scripts share: its records and curves, the budget and data labels, the
colours and the band/line/legend drawing of its figures."""

from __future__ import annotations

import numpy as np
import pandas as pd

from harness.report import ReportContext
from reproductions import ensembles
from reproductions.ensembles import data_label, data_notes, env_label, label, md_table, sub, write_rows_csv  # noqa: F401

EXPERIMENTS = ("lsb_multiclass", "baselines_multiclass", "binary")
ORDER = ("lsb", "lsb_nodiv", "bagging", "dda", "single", "single_big")
COLORS = {"lsb": "#d62728", "lsb_nodiv": "#ff9896", "bagging": "#1f77b4", "dda": "#2ca02c", "single": "#7f7f7f",
          "single_big": "#9467bd"}
CURVED = ("lsb", "lsb_nodiv", "bagging", "dda")  # methods with one row per ensemble size


def runs(ctx: ReportContext) -> pd.DataFrame:
    return ensembles.records(ctx)


def curves(ctx: ReportContext) -> pd.DataFrame:
    cur = ensembles.curves(ctx)
    if cur.empty:
        return cur
    for col in ("n_learners", "n_parameters", "train_accuracy", "val_accuracy", "test_accuracy", "distance_to_mean",
                "step"):
        if col in cur:
            cur[col] = pd.to_numeric(cur[col], errors="coerce")
    return cur


def envs_in(ctx: ReportContext, df: pd.DataFrame) -> list[str]:
    order = list(ctx.cfg["envs"])
    have = set(df["env"]) if df is not None and not df.empty else set()
    return [e for e in order if e in have]


def status(ctx: ReportContext, experiments=EXPERIMENTS, methods=None) -> str:
    return ensembles.status_of(ensembles.coverage(ctx, experiments, methods))


def budget(runs: pd.DataFrame) -> str:
    if runs is None or runs.empty:
        return "—"
    sizes = sorted({(int(a), int(b), int(c)) for a, b, c in zip(runs["n_train"], runs["n_val"], runs["n_test"])
                    if a == a})
    n = runs.groupby(["algorithm", "env"])["seed"].nunique()
    k = f"{n.min()}" if n.min() == n.max() else f"{n.min()}–{n.max()}"
    return ", ".join(f"{a}/{b}/{c}" for a, b, c in sizes) + f" train/val/test images, {k} runs"


def budget_note(runs: pd.DataFrame, profile: str) -> str:
    return f"{profile}: {budget(runs)}"


def mean_sd(values) -> str:
    return ensembles.fmt_ms(values, 1, n=False)


def band(ax, stats: pd.DataFrame, x: str, color: str, label: str, style: str = "-o") -> None:  # noqa: F811 (the legend label; shadows the re-export)
    if stats.empty:
        return
    ax.plot(stats[x], stats["mean"], style, ms=3, color=color, label=label)
    ax.fill_between(stats[x], stats["min"], stats["max"], color=color, alpha=0.15, lw=0)


def hline(ax, runs: pd.DataFrame, algo: str, env: str, metric: str, ctx) -> None:
    r = ensembles.sub(runs, algo, env)
    if r.empty or metric not in r:
        return
    v = pd.to_numeric(r[metric], errors="coerce").mean()
    if np.isfinite(v):
        ax.axhline(v, ls="--", lw=1, color=COLORS[algo], label=ensembles.label(ctx, algo))


def legend(fig, axes) -> None:
    """One legend for the figure: every label of every panel, once."""
    seen: dict[str, object] = {}
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    if seen:
        # below the panels (save() draws with bbox_inches="tight", so it is kept)
        fig.legend(list(seen.values()), list(seen), loc="upper center", ncol=min(4, len(seen)),
                   bbox_to_anchor=(0.5, 0.0))


def thesis_statement(ctx: ReportContext, fid: str) -> str:
    ref = ctx.reference.get(fid) or {}
    st = ref.get("statements") or []
    return st[0] if st else ""
