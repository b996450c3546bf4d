"""Figures 4.3 (PPO vs PPO-IK) and 4.4 (TD3 vs TD3-IK): return and success rate of the deterministic
policy against wall-clock hours (as the thesis plots them) and against env steps.

Each panel shows the mean over seeds (line) and its 95 % t-interval (band: mean ± t(n−1) s/√n; none
for one seed); against hours every run is first interpolated onto a common time grid that ends at the
shortest run, so that the mean is over every seed at every point. Where runs have at most ``SPARSE``
evaluations (the smoke and quick profiles), each run's evaluations are also drawn as dots. Against steps the x axis is logarithmic: an RL-IK step is a whole planned move,
and the variants' step counts differ by about two orders of magnitude (the thesis's reason for
plotting hours). The dashed line marks the common horizon T at which the verdicts are read. Below
each figure: the wall-clock time at which each run first reached a success rate of 0.5 in an
evaluation, or "not within" its length.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

from harness import plotting
from harness.records import write_csv_atomic
from harness.report import Artefact, ReportContext
from reproductions.ch4 import common

METRICS = (("eval_return_mean", "evaluation return"), ("eval_is_success", "success rate"))
SPARSE = 12  # runs with at most this many evaluations also show each evaluation as a marker
TITLES = {"Fig 4.3": "PPO and PPO-IK: return and success against wall-clock time and env steps",
          "Fig 4.4": "TD3 and TD3-IK: return and success against wall-clock time and env steps"}


def _runs(cur: pd.DataFrame, experiment: str, x: str, metric: str) -> list[pd.DataFrame]:
    """The evaluations of ``metric`` of each run (seed) of ``experiment``, sorted by ``x``."""
    sub = cur[(cur["experiment"] == experiment) & cur[metric].notna()] if metric in cur else cur.iloc[0:0]
    return [r.sort_values(x) for _, r in sub.groupby("seed")]


def mean_on_grid(cur: pd.DataFrame, experiment: str, x: str, metric: str, n: int = 60):
    """(grid, mean, half-width of its 95 % t-interval, n_seeds) of ``metric`` over the runs of ``experiment``,
    interpolated on ``x``."""
    runs = _runs(cur, experiment, x, metric)
    if not runs:
        return None
    lo = max(float(r[x].min()) for r in runs)
    hi = min(float(r[x].max()) for r in runs)
    if hi <= lo:
        grid = np.array([hi])
    elif x == "step":
        grid = np.unique(np.geomspace(lo, hi, n))
    else:
        grid = np.linspace(lo, hi, n)
    ys = np.array([np.interp(grid, r[x].astype(float), r[metric].astype(float)) for r in runs])
    n_runs = len(runs)
    if n_runs > 1:  # half-width of the 95 % t-interval of the mean over seeds
        half = stats.t.ppf(0.975, n_runs - 1) * ys.std(axis=0, ddof=1) / np.sqrt(n_runs)
    else:
        half = np.zeros(len(grid))
    return grid, ys.mean(axis=0), half, n_runs


def _mantissa(v: float) -> int:
    """The leading digit of ``v`` (> 0) rounded, e.g. 2 for 2000 or 1.99e4."""
    return int(round(v / 10 ** np.floor(np.log10(v) + 1e-9)))


def short_count(v: float) -> str:
    """A step count as a short tick label: 500, 3k, 20k, 1.5M."""
    if not np.isfinite(v) or v <= 0:
        return ""
    for div, suffix in ((1e6, "M"), (1e3, "k")):
        if v >= div:
            return f"{v / div:.3g}{suffix}"
    return f"{v:.3g}"


def _draw(ax, cur, experiments, labels, x, metric, ylabel, T=None) -> bool:
    """Draw one panel; True where it also shows each run's evaluations as dots."""
    dots = False
    for exp in experiments:
        res = mean_on_grid(cur, exp, x, metric)
        if res is None:
            continue
        grid, m, half, n = res
        c = common.color(exp)
        ax.plot(grid, m, color=c, lw=1.5, label=f"{labels[exp]} ({n})", marker="o" if len(grid) == 1 else None)
        ax.fill_between(grid, m - half, m + half, color=c, alpha=0.2, lw=0)
        runs = _runs(cur, exp, x, metric)
        if max(len(r) for r in runs) <= SPARSE:  # few evaluations: show where the data are, not only the interpolation
            dots = True
            for r in runs:
                ax.plot(r[x].astype(float), r[metric].astype(float), ls="none", marker="o", ms=3.5, color=c, alpha=0.7)
    if x == "step":
        from matplotlib.ticker import FuncFormatter

        ax.set_xscale("log")
        # short labels (3k, 20k, 1M) at the decades and at 2 and 5 between them: matplotlib's own labels
        # every minor tick in full where the runs span about one decade, and they overlap
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: short_count(v)))
        ax.xaxis.set_minor_formatter(FuncFormatter(lambda v, _: short_count(v) if _mantissa(v) in (2, 5) else ""))
        ax.set_xlabel("env steps (RL-IK: moves), log scale")
    else:
        ax.set_xlabel("wall-clock time [h]")
        ax.set_xlim(left=0)
        if T is not None and np.isfinite(T):
            ax.axvline(T, color="0.5", ls="--", lw=0.8)
    ax.set_ylabel(ylabel)
    if metric == "eval_is_success":
        ax.set_ylim(-0.05, 1.05)
    return dots


def build_one(ctx: ReportContext, fid: str, cur: pd.DataFrame, recs: pd.DataFrame) -> Artefact:
    joint_exp, ik_exp = common.figure_pairs(ctx)[fid]
    exps = [joint_exp, ik_exp]
    labels = {e: common.experiment_label(ctx, e) for e in exps}
    budget = common.budget_of(recs, exps)
    ref = ctx.reference.get(fid) or {}
    thesis = ref.get("short", "")
    present = [e for e in exps if not cur.empty and e in set(cur["experiment"])]
    if not present:
        defined = {e: common.defined_runs(ctx, e) for e in exps}
        said = " and ".join(f"{n} of `{e}`" for e, n in defined.items() if n)
        more = (f" The profile defines {said} (`python -m harness status {ctx.chapter} --profile {ctx.profile}`"
                " lists them)." if said else "")
        return Artefact(fid, TITLES[fid], "not run", thesis=thesis, budget=budget,
                        markdown=f"No complete records of `{joint_exp}` or `{ik_exp}` at this profile.{more}")
    import matplotlib.pyplot as plt

    cmp = common.compare_wallclock(cur, joint_exp, ik_exp, (labels[joint_exp], labels[ik_exp]))
    quote = " ".join(f"“{s['text'].strip()}” (line {s.get('line')})" for s in ref.get("statements", [])[:1])
    if fid == "Fig 4.3":
        verdicts = common.verdict_faster(cmp, profile=ctx.profile, quote=quote)
    else:  # Figure 4.3's arms are the positive control of "neither TD3 variant solves the task"
        pj, pi = common.figure_pairs(ctx)["Fig 4.3"]
        ppo = common.compare_wallclock(cur, pj, pi, (common.experiment_label(ctx, pj), common.experiment_label(ctx, pi)))
        controls = {ppo["labels"][1]: ppo["eval_is_success"]["ik"], ppo["labels"][0]: ppo["eval_is_success"]["joint"]}
        verdicts = common.verdict_td3(cmp, profile=ctx.profile, quote=quote, controls=controls)
    T = cmp["T_hours"]
    stem = "fig_4_3" if fid == "Fig 4.3" else "fig_4_4"
    fig, axes = plt.subplots(2, 2, figsize=(8.4, 6.0), squeeze=False)
    dots = False
    for i, (metric, ylabel) in enumerate(METRICS):
        dots |= _draw(axes[i, 0], cur, exps, labels, "hours", metric, ylabel, T)
        dots |= _draw(axes[i, 1], cur, exps, labels, "step", metric, ylabel)
    axes[0, 0].legend(loc="best")
    plotting.budget_note(axes[1, 1], common.budget_label(ctx.profile, budget), below=True)
    fig.suptitle(f"Figure {fid.split()[1]} ({ctx.profile} profile): mean and 95 % t-interval over seeds; legend: (seeds); "
                 + ("dots: each run's evaluations; " if dots else "") + "dashed: common horizon T",
                 fontsize=9)
    files = plotting.save(fig, ctx.figures_dir / stem)

    solved_at = {exp: common.first_solved_hours(cur, exp) for exp in exps}
    rows = []
    for role, exp in (("joint", joint_exp), ("ik", ik_exp)):
        for seed in sorted(set(cmp["eval_return_mean"][role]) | set(cmp["eval_is_success"][role])):
            rows.append({"variant": labels[exp], "experiment": exp, "seed": seed, "T_hours": T,
                         "return_at_T": cmp["eval_return_mean"][role].get(seed), "success_at_T": cmp["eval_is_success"][role].get(seed),
                         "first_solved_hours": solved_at[exp].get(seed, (None, None))[0]})
    table = ctx.tables_dir / f"{stem}_at_T.csv"
    if rows:
        write_csv_atomic(table, rows)
        files.append(table)
    incomplete = common.unfinished(recs, exps)
    status = "generated" if len(present) == 2 and not incomplete else "partial"
    md = [f"Reading: {common.READING_TEXT[common.reading(ctx)]}.", "",
          f"Deterministic evaluation every `eval_freq` steps ({ctx.profile} profile). Left: against wall-clock time "
          "(training and evaluation, one core per run beside another job, on the machines listed below); right: against env steps. "
          f"Values at the common horizon T = {common.fmt(T, 3)} h are the mean of each run's last {common.WINDOW} evaluations "
          f"up to T; a success rate of {common.SOLVED} counts as solving the task.", ""]
    md += [f"- {v.line()}" for v in verdicts]
    md += ["", f"First evaluation at a success rate of at least {common.SOLVED} (wall-clock hours; the run's length when never):", ""]
    for exp in exps:
        per_seed = solved_at[exp]
        if per_seed:
            cells = [f"seed {seed}: {common.fmt(h, 3)} h" if h is not None else f"seed {seed}: not within {common.fmt(length, 3)} h"
                     for seed, (h, length) in sorted(per_seed.items())]
            md.append(f"- {labels[exp]}: " + "; ".join(cells) + f" ({sum(h is not None for h, _ in per_seed.values())} of {len(per_seed)} runs)")
    md += ["", "Machines of the complete runs (CPU model and clock, where the records hold them; wall-clock times compare "
           "fairly only between like machines): "
           + "; ".join(f"{labels[exp]}: {common.machines_of(recs, exp)}" for exp in exps) + "."]
    if incomplete:
        md += ["", f"{incomplete} run(s) are incomplete and drawn as far as they got."]
    if len(present) < 2:
        md += ["", f"Only `{present[0]}` has records: the comparison needs both `{joint_exp}` and `{ik_exp}`."]
    md += ["", "Thesis (line " + ", ".join(str(s.get("line")) for s in ref.get("statements", [])) + "): "
           + " ".join(f"“{s['text'].strip()}”" for s in ref.get("statements", []))]
    r, s = cmp["eval_return_mean"], cmp["eval_is_success"]
    ours = (f"at T = {common.fmt(T, 3)} h: success {labels[ik_exp]} {common.fmt(common.mean(s['ik']))} vs {labels[joint_exp]} "
            f"{common.fmt(common.mean(s['joint']))}; return {common.fmt(common.mean(r['ik']))} vs {common.fmt(common.mean(r['joint']))}")
    return Artefact(fid, TITLES[fid], status, files=files, thesis=thesis, ours=ours, budget=budget,
                    claims=verdicts, markdown="\n".join(md))


def build(ctx: ReportContext) -> list[Artefact]:
    plotting.style()
    cur = common.curves(ctx)
    recs = common.records(ctx)
    return [build_one(ctx, fid, cur, recs) for fid in common.figure_pairs(ctx)]
