"""What the chapter 6 table and figure scripts share: the thesis's instances and sizes, the end of
the generation phase; records, coverage, labels and formatting come from :mod:`reproductions.ensembles`."""

from __future__ import annotations

import pandas as pd

from harness.report import ReportContext, md_table  # noqa: F401
from reproductions.ensembles import (  # noqa: F401
    budget_of,
    coverage,
    curves,
    data_label,
    data_notes,
    env_label,
    fmt_count,
    fmt_ms,
    job_configs,
    label,
    mean_std,
    quote,
    records,
    status_of,
    sub,
    write_rows_csv,
)

THESIS_SIZES = (10_000, 2_000)  # training, validation images of every thesis instance
EASY, HARD = "cifar10-3v8", "cifar10-3v2"
PAIR_NAME = {EASY: "Experiment A (3 vs 8)", HARD: "Experiment B (3 vs 2)"}


def with_generation_end(ctx: ReportContext, experiment: str, runs: pd.DataFrame) -> pd.DataFrame:
    """``runs`` with ``generation_end_misclassified_{train,val}``: the ensemble the generation phase
    left (the last curve row before the refinement phase; the initial learner without one), from
    the runs' curves. Not the records' ``after_generation_*``, which are one refinement iteration
    later (Table 6.1's definition)."""
    if runs.empty:
        return runs
    cur = curves(ctx, experiment)
    if cur.empty:
        return runs
    pre = cur[cur["phase"] != "refinement"]
    last = pre.groupby(["algorithm", "env", "seed"], as_index=False).tail(1)
    last = last[["algorithm", "env", "seed", "misclassified_train", "misclassified_val"]].rename(
        columns={"misclassified_train": "generation_end_misclassified_train",
                 "misclassified_val": "generation_end_misclassified_val"})
    return runs.merge(last, on=["algorithm", "env", "seed"], how="left")


def fmt_thesis(ms: list | tuple | None, size: int | None = None, digits: int = 0) -> str:
    if not ms:
        return "—"
    m, s = ms
    pct = f" ({100 * m / size:.1f} %)" if size else ""
    return f"{m:.{digits}f} ± {s:.{digits}f}{pct}"
