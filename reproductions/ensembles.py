"""What the image-classification chapters (6 and 7) share: complete records with their metric lists,
the coverage of a profile's jobs, labels and formatting. A chapter's own readings stay in its folder."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from harness.aggregate import load_curves, load_records
from harness.config import resolve_jobs
from harness.records import Record, read_json
from harness.report import ReportContext, md_table  # noqa: F401  (re-exported: the chapters' tables use it)


def records(ctx: ReportContext, experiment: str | None = None) -> pd.DataFrame:
    """Complete records (one row each) with their scalar metrics, lists under ``metrics_full``."""
    df = load_records(ctx.results_root, ctx.profile, ctx.chapter, experiment)
    if df.empty:
        return df
    df = df[df["state"] == "complete"].copy()
    df["metrics_full"] = [((Record(Path(p)).summary() or {}).get("metrics") or {}) for p in df["path"]]
    return df.reset_index(drop=True)


def curves(ctx: ReportContext, experiment: str | None = None) -> pd.DataFrame:
    df = load_curves(ctx.results_root, ctx.profile, ctx.chapter, experiment, complete_only=True)
    if not df.empty and "alpha" in df:
        df["alpha"] = [json.loads(a) if isinstance(a, str) else ([float(a)] if a is not None and not _nan(a) else [])
                       for a in df["alpha"]]
    return df


def _nan(x) -> bool:
    return isinstance(x, float) and math.isnan(x)


def coverage(ctx: ReportContext, experiments: Iterable[str], methods: Iterable[str] | None = None,
             envs: Iterable[str] | None = None) -> dict[str, int]:
    """Jobs the profile defines for these experiments (optionally some methods/envs) and their states;
    ``other``: complete records of the same methods and data sets whose config is not the profile's
    current one (e.g. from an earlier version of the config)."""
    out = {"expected": 0, "complete": 0, "failed": 0, "incomplete": 0, "other": 0}
    methods = set(methods) if methods is not None else None
    envs = set(envs) if envs is not None else None
    expected_dirs: set[Path] = set()
    prefixes: set[tuple[Path, str]] = set()
    for exp in experiments:
        spec = ctx.cfg["experiments"].get(exp) or {}
        if ctx.profile not in (spec.get("profiles") or {}):
            continue
        for job in resolve_jobs(ctx.cfg, exp, ctx.profile):
            if (methods is not None and job.algorithm not in methods) or (envs is not None and job.env not in envs):
                continue
            out["expected"] += 1
            d = job.record_dir(ctx.results_root)
            expected_dirs.add(d)
            state = Record(d).state()
            if state in out:
                out[state] += 1
            prefixes.add((d.parent, f"{job.algorithm}__{job.env}__"))
    for parent, prefix in prefixes:
        for d in parent.glob(prefix + "seed*") if parent.exists() else []:
            if d not in expected_dirs and Record(d).state() == "complete":
                out["other"] += 1
    return out


def status_of(cov: dict[str, int]) -> str:
    """``generated`` when every job is complete, ``partial`` when some are (or when only records of
    another config are there), else ``failed``/``not run``."""
    if cov["expected"] and cov["complete"] == cov["expected"]:
        return "generated"
    if cov["complete"] or cov.get("other"):
        return "partial"
    if cov["failed"]:
        return "failed"
    return "not run"


def budget_of(df: pd.DataFrame, what: str = "runs") -> str:
    """``2000/1000 images, 5 runs`` from the records themselves (what was run, not what was planned)."""
    if df is None or df.empty:
        return "—"
    sizes = sorted({(int(a), int(b)) for a, b in zip(df["n_train"], df["n_val"]) if not _nan(a)})
    s = ", ".join(f"{a}/{b}" for a, b in sizes)
    runs = df.groupby(["algorithm", "env"])["seed"].nunique()
    n = f"{runs.min()}" if runs.min() == runs.max() else f"{runs.min()}–{runs.max()}"
    return f"{s} train/val images, {n} {what}"


def data_label(df: pd.DataFrame) -> str:
    """The data copies behind these records, e.g. 'CIFAR-10 (JPEG copy)'."""
    if df is None or df.empty or "data_source" not in df:
        return ""
    return ", ".join(sorted({str(s) for s in df["data_source"].dropna()}))


# How the reports name the data sets of imagedata.binary.DATASETS
DATA_SET_NAMES = {"cifar10": "CIFAR-10", "mnist": "MNIST", "fashion-mnist": "Fashion-MNIST", "digits": "scikit-learn digits"}


def data_set_names(values: Iterable[Any]) -> str:
    """``values`` (data set keys, e.g. "fashion-mnist") as the report names them, sorted and joined."""
    return ", ".join(sorted({DATA_SET_NAMES.get(str(v), str(v)) for v in values}))


def data_notes(df: pd.DataFrame, stand_in_where: str = "") -> list[str]:
    """The report's notes on the data behind ``df``'s records: the copies used, what a JPEG copy of
    CIFAR-10 changes, and which wanted data set had a stand-in (``stand_in_where`` says where it is
    used, e.g. "in Figure 6.2")."""
    if df is None or df.empty:
        return []
    lines = []
    sources = data_label(df)
    if sources:
        lines.append(f"- **Data used by these records:** {sources}.")
    if "JPEG" in sources:
        lines.append("  The CIFAR-10 images come from a copy re-encoded as JPEG (lossy): pixel values differ slightly "
                     "from the original CIFAR-10 batches, so every CIFAR-10 number here is labelled \"JPEG copy\". "
                     "With the original python batches in the data directory they are used instead.")
    if "data_stand_in" in df:
        si = df[df["data_stand_in"].map(lambda v: v is True or v == 1)]
        if not si.empty:
            where = f" {stand_in_where}" if stand_in_where else ""
            lines.append(f"- **Stand-in:** {data_set_names(si['data_wanted'])} was not found; "
                         f"{data_set_names(si['data_set'])} is used instead{where}.")
    return lines


def quote(ctx: ReportContext, fid: str, i: int = 0) -> str:
    """The ``i``-th statement of ``fid`` in ``reference.yaml`` (the thesis's words, with their line), or ""."""
    st = (ctx.reference.get(fid) or {}).get("statements") or []
    return st[i] if i < len(st) else ""


def label(ctx: ReportContext, algorithm: str) -> str:
    return (ctx.cfg["algorithms"].get(algorithm) or {}).get("label", algorithm)


def env_label(ctx: ReportContext, env: str) -> str:
    return (ctx.cfg["envs"].get(env) or {}).get("label", env)


def sub(df: pd.DataFrame, algorithm: str | None = None, env: str | None = None) -> pd.DataFrame:
    if df is None or df.empty:
        return pd.DataFrame()
    m = pd.Series(True, index=df.index)
    if algorithm is not None:
        m &= df["algorithm"] == algorithm
    if env is not None:
        m &= df["env"] == env
    return df[m]




def mean_std(values: Iterable[float]) -> tuple[float, float, int]:
    v = np.asarray([x for x in values if x is not None and not _nan(x)], dtype=float)
    if v.size == 0:
        return float("nan"), float("nan"), 0
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0, int(v.size)


def fmt_ms(values: Iterable[float], digits: int = 0, n: bool = True) -> str:
    m, s, k = mean_std(values)
    if k == 0:
        return "—"
    return f"{m:.{digits}f} ± {s:.{digits}f}" + (f" (n={k})" if n else "")


def fmt_count(values: Iterable[float], size: int | None) -> str:
    """``412 ± 30 (20.6 %, n=5)``: a misclassified count with its share of the set."""
    m, s, k = mean_std(values)
    if k == 0:
        return "—"
    pct = f"{100 * m / size:.1f} %, " if size else ""
    return f"{m:.0f} ± {s:.0f} ({pct}n={k})"


def write_rows_csv(ctx: ReportContext, name: str, rows: list[dict[str, Any]]) -> list[Path]:
    from harness.records import write_csv_atomic

    if not rows:
        return []
    path = ctx.tables_dir / f"{name}.csv"
    write_csv_atomic(path, rows)
    return [path]


def job_configs(df: pd.DataFrame) -> dict[tuple[str, str], dict]:
    """(algorithm, env) -> the resolved config of its first record (``job.json``)."""
    out: dict[tuple[str, str], dict] = {}
    for _, r in (df.iterrows() if df is not None and not df.empty else []):
        key = (r["algorithm"], r["env"])
        p = Path(r["path"]) / "job.json"
        if key not in out and p.exists():
            out[key] = read_json(p)["config"]
    return out
