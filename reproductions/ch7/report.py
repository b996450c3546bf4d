"""Chapter 7 report, from records only: Latent Space Boosting against its baselines.

The chapter reports no numbers (lines 3226-3232), so the ids are its statements: Algorithm 7.1
(accuracy per added learner), the efficiency of section 7.1 (accuracy against parameter count of
every model), the diversity term of (7.3) (with and without it) and the verdict of section 7.4.
Figure 7.1 is a schematic of the architecture, which ``agents/ensembles/lsb.py`` implements; it
has no data to reproduce.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from harness import plotting
from harness.report import Artefact, ReportContext
from reproductions.ch6 import common
from reproductions.ch7 import verdicts

IDS = ("Alg 7.1", "Sec 7.4 accuracy per parameter", "Sec 7.4 diversity", "Sec 7.4 verdict")
EXPERIMENTS = ("lsb_multiclass", "baselines_multiclass", "binary")
ORDER = ("lsb", "lsb_nodiv", "bagging", "dda", "single", "single_big")
COLORS = {"lsb": "#d62728", "lsb_nodiv": "#ff9896", "bagging": "#1f77b4", "dda": "#2ca02c", "single": "#7f7f7f",
          "single_big": "#9467bd"}
CURVED = ("lsb", "lsb_nodiv", "bagging", "dda")  # methods with one row per ensemble size

BASE_NOTES = """
- **The thesis gives no numbers, data sets, architectures, δ or budgets for this chapter**; every such
  value here is this project's choice (`reproductions/ch7/config.yaml` says which). Its verdict is
  checked as two parts: a *reduction* of the generalisation loss (LSB's test accuracy above that of
  one learner of its architecture) and *not worth its cost* (the parameters and time LSB adds do not
  beat a wide CNN with the ensemble's parameter count or bagging).
- **Models.** Every learner (LSB's extractors with their heads, the single learner, bagging's
  learners) has the same CNN: two 3×3 convolutions with max-pooling and a latent layer, a linear head.
  The wide CNN scales its channels and latent width by one factor until it has the parameters of an
  LSB ensemble of the maximum size. DDA (binary pair only) uses chapter 6's own learners, so its
  parameter count is its own; it counts every learner DDA fitted, also those with weight 0.
- **Parameter counts** are what a model needs at prediction time: LSB's extractors and combination
  MLP (the heads only serve the fitting), every learner of bagging and DDA.
- **LSB's model** is the ensemble size with the best validation accuracy (the stopping rule of
  Algorithm 7.1 read with `restore_best`); its curve is run to the maximum size so that the accuracy per
  added learner is visible. The validation images are held out of the training split; the test images
  come from the data set's test split and take no part in any choice.
- **Means over runs** (seeds); bands in the figures are the range over runs. Times are fitting times on
  one CPU thread of this machine, data loading excluded.
- **Verdicts** are computed from the records by `reproductions/ch7/verdicts.py`; with fewer than 3 runs
  per arm they are marked "inconclusive", at the smoke budget "not testable at this budget".
"""

NOTES = BASE_NOTES


# ------------------------------------------------------------------------------------- data


def _runs(ctx: ReportContext) -> pd.DataFrame:
    return common.records(ctx)


def _curves(ctx: ReportContext) -> pd.DataFrame:
    cur = common.curves(ctx)
    if cur.empty:
        return cur
    for col in ("n_learners", "n_parameters", "train_accuracy", "val_accuracy", "test_accuracy", "distance_to_mean",
                "step"):
        if col in cur:
            cur[col] = pd.to_numeric(cur[col], errors="coerce")
    return cur


def _envs(ctx: ReportContext, df: pd.DataFrame) -> list[str]:
    order = list(ctx.cfg["envs"])
    have = set(df["env"]) if df is not None and not df.empty else set()
    return [e for e in order if e in have]


def _status(ctx: ReportContext, experiments=EXPERIMENTS, methods=None) -> str:
    return common.status_of(common.coverage(ctx, experiments, methods))


def _budget(runs: pd.DataFrame) -> str:
    if runs is None or runs.empty:
        return "—"
    sizes = sorted({(int(a), int(b), int(c)) for a, b, c in zip(runs["n_train"], runs["n_val"], runs["n_test"])
                    if a == a})
    n = runs.groupby(["algorithm", "env"])["seed"].nunique()
    k = f"{n.min()}" if n.min() == n.max() else f"{n.min()}–{n.max()}"
    return ", ".join(f"{a}/{b}/{c}" for a, b, c in sizes) + f" train/val/test images, {k} runs"


def _budget_note(runs: pd.DataFrame, profile: str) -> str:
    return f"{profile}: {_budget(runs)}"


def _ms(values) -> str:
    return common.fmt_ms(values, 1, n=False)


# ----------------------------------------------------------------------------------- figures


def _band(ax, stats: pd.DataFrame, x: str, color: str, label: str, style: str = "-o") -> None:
    if stats.empty:
        return
    ax.plot(stats[x], stats["mean"], style, ms=3, color=color, label=label)
    ax.fill_between(stats[x], stats["min"], stats["max"], color=color, alpha=0.15, lw=0)


def _hline(ax, runs: pd.DataFrame, algo: str, env: str, metric: str, ctx) -> None:
    r = common.sub(runs, algo, env)
    if r.empty or metric not in r:
        return
    v = pd.to_numeric(r[metric], errors="coerce").mean()
    if np.isfinite(v):
        ax.axhline(v, ls="--", lw=1, color=COLORS[algo], label=common.label(ctx, algo))


def _legend(fig, axes) -> None:
    """One legend for the figure: every label of every panel, once."""
    seen: dict[str, object] = {}
    for ax in np.ravel(axes):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    if seen:
        # below the panels (save() draws with bbox_inches="tight", so it is kept)
        fig.legend(list(seen.values()), list(seen), loc="upper center", ncol=min(4, len(seen)),
                   bbox_to_anchor=(0.5, 0.0))


def _fig_per_learner(ctx: ReportContext, runs: pd.DataFrame, cur: pd.DataFrame) -> list:
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    envs = _envs(ctx, cur)
    plotting.style()
    fig, axes = plt.subplots(2, len(envs), figsize=(4 * len(envs), 6), squeeze=False)
    for j, env in enumerate(envs):
        for i, metric in enumerate(("train_accuracy", "test_accuracy")):
            ax = axes[i, j]
            for algo in CURVED:
                c = common.sub(cur, algo, env)
                if not c.empty:
                    _band(ax, verdicts.mean_curve(c, "n_learners", metric), "n_learners", COLORS[algo],
                          common.label(ctx, algo))
            for algo in ("single", "single_big"):
                _hline(ax, runs, algo, env, metric, ctx)
            ax.set_title(f"{common.env_label(ctx, env)}: {metric.split('_')[0]}", fontsize=9)
            ax.set_xlabel("learners in the ensemble")
            ax.set_ylabel("accuracy (%)")
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        plotting.budget_note(axes[1, j], _budget_note(common.sub(runs, env=env), ctx.profile))
    _legend(fig, axes)
    return plotting.save(fig, ctx.figures_dir / "fig_7_accuracy_per_learner")


def _fig_per_parameter(ctx: ReportContext, runs: pd.DataFrame, cur: pd.DataFrame) -> list:
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    envs = _envs(ctx, runs)
    plotting.style()
    fig, axes = plt.subplots(1, len(envs), figsize=(4 * len(envs), 3.6), squeeze=False)
    for j, env in enumerate(envs):
        ax = axes[0, j]
        for algo in CURVED:
            c = common.sub(cur, algo, env)
            if c.empty:
                continue
            acc = verdicts.mean_curve(c, "n_learners", "test_accuracy")
            par = verdicts.mean_curve(c, "n_learners", "n_parameters")
            m = acc.merge(par[["n_learners", "mean"]], on="n_learners", suffixes=("", "_params"))
            ax.plot(m["mean_params"], m["mean"], "-o", ms=3, color=COLORS[algo], label=common.label(ctx, algo))
            r = common.sub(runs, algo, env)  # the model each run ends with (LSB: the validation-best size)
            ax.scatter(r["n_parameters"], r["test_accuracy"], marker="x", s=18, color=COLORS[algo])
        for algo in ("single", "single_big"):
            r = common.sub(runs, algo, env)
            if not r.empty:
                ax.scatter(r["n_parameters"], r["test_accuracy"], marker="s", s=22, color=COLORS[algo],
                           label=common.label(ctx, algo))
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())  # minor-tick labels of a short log range overlap
        ax.set_title(common.env_label(ctx, env), fontsize=9)
        ax.set_xlabel("parameters at prediction time")
        ax.set_ylabel("test accuracy (%)")
        plotting.budget_note(ax, _budget_note(common.sub(runs, env=env), ctx.profile))
    _legend(fig, axes)
    return plotting.save(fig, ctx.figures_dir / "fig_7_accuracy_vs_parameters")


def _fig_diversity(ctx: ReportContext, runs: pd.DataFrame, cur: pd.DataFrame) -> list:
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    lsb = cur[cur["algorithm"].isin(("lsb", "lsb_nodiv"))] if not cur.empty else cur
    envs = _envs(ctx, lsb)
    plotting.style()
    fig, axes = plt.subplots(2, max(1, len(envs)), figsize=(4 * max(1, len(envs)), 6), squeeze=False)
    for j, env in enumerate(envs):
        for algo in ("lsb", "lsb_nodiv"):
            c = common.sub(lsb, algo, env)
            if c.empty:
                continue
            _band(axes[0, j], verdicts.mean_curve(c, "n_learners", "test_accuracy"), "n_learners", COLORS[algo],
                  common.label(ctx, algo) + " (test)")
            _band(axes[0, j], verdicts.mean_curve(c, "n_learners", "train_accuracy"), "n_learners", COLORS[algo],
                  common.label(ctx, algo) + " (train)", style=":")
            d = c[c["added"] == "diverse"] if "added" in c else c.iloc[0:0]
            if not d.empty and "distance_to_mean" in d:
                _band(axes[1, j], verdicts.mean_curve(d, "n_learners", "distance_to_mean"), "n_learners",
                      COLORS[algo], common.label(ctx, algo))
        axes[0, j].set_title(common.env_label(ctx, env), fontsize=9)
        axes[0, j].set_ylabel("accuracy (%)")
        axes[1, j].set_ylabel("‖w̄(G) − w‖² of the added learner")
        axes[1, j].set_xlabel("learners in the ensemble")
        for ax in axes[:, j]:
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        plotting.budget_note(axes[1, j], _budget_note(common.sub(runs, env=env), ctx.profile))
    _legend(fig, axes[:1])
    axes[1, 0].legend(loc="best")
    return plotting.save(fig, ctx.figures_dir / "fig_7_diversity")


# ------------------------------------------------------------------------------------ tables


def _models_table(ctx: ReportContext, runs: pd.DataFrame) -> tuple[str, list]:
    rows, csv = [], []
    for env in _envs(ctx, runs):
        for algo in ORDER:
            r = common.sub(runs, algo, env)
            if r.empty:
                continue
            params = pd.to_numeric(r["n_parameters"], errors="coerce")
            test = pd.to_numeric(r["test_accuracy"], errors="coerce")
            rows.append([common.env_label(ctx, env), common.label(ctx, algo), _ms(r["train_accuracy"]),
                         _ms(r["val_accuracy"]), _ms(r["test_accuracy"]), f"{params.mean():,.0f}",
                         _ms(r["n_learners"]), _ms(100_000 * test / params), _ms(r["fit_wall_time_s"]), len(r)])
            csv.append({"env": env, "algorithm": algo, "runs": len(r),
                        **{f"{k}_mean": float(pd.to_numeric(r[k], errors="coerce").mean())
                           for k in ("train_accuracy", "val_accuracy", "test_accuracy", "n_parameters", "n_learners",
                                     "fit_wall_time_s")},
                        "test_accuracy_std": float(test.std(ddof=1)) if len(r) > 1 else 0.0,
                        "test_accuracy_per_1e5_parameters": float((100_000 * test / params).mean())})
    header = ["data", "model", "train acc. (%)", "val. acc. (%)", "test acc. (%)", "parameters", "learners",
              "test acc. per 10⁵ parameters", "fitting time (s)", "runs"]
    md = common.md_table(header, rows) if rows else "No records yet."
    return md, common.write_rows_csv(ctx, "tab_7_models", csv)


def _per_learner_table(ctx: ReportContext, cur: pd.DataFrame) -> list:
    out = []
    for (algo, env), c in (cur.groupby(["algorithm", "env"]) if not cur.empty else []):
        if algo not in CURVED:
            continue
        acc = {m: verdicts.mean_curve(c, "n_learners", m) for m in ("train_accuracy", "val_accuracy", "test_accuracy",
                                                                     "n_parameters")}
        for _, r in acc["test_accuracy"].iterrows():
            q = r["n_learners"]
            row = {"env": env, "algorithm": algo, "n_learners": int(q), "runs": int(r["n"])}
            for m, s in acc.items():
                hit = s[s["n_learners"] == q]
                row[f"{m}_mean"] = float(hit["mean"].iloc[0]) if not hit.empty else None
            out.append(row)
    return common.write_rows_csv(ctx, "tab_7_per_learner", out)


# ------------------------------------------------------------------------------------- build


def _thesis(ctx: ReportContext, fid: str) -> str:
    ref = ctx.reference.get(fid) or {}
    st = ref.get("statements") or []
    return st[0] if st else ""


def _data_notes(runs: pd.DataFrame, profile: str) -> str:
    if runs.empty:
        return ""
    lines = []
    sources = common.data_label(runs)
    if sources:
        lines.append(f"- **Data used by these records:** {sources}.")
    if "JPEG" in sources:
        lines.append("  The CIFAR-10 images come from a copy re-encoded as JPEG (lossy), so every CIFAR-10 number here "
                     "is labelled \"JPEG copy\"; with the original python batches in the data directory they are used "
                     "instead.")
    if "data_stand_in" in runs:
        si = runs[runs["data_stand_in"].map(lambda v: v is True or v == 1)]
        if not si.empty:
            lines.append(f"- **Stand-in:** {', '.join(sorted(set(si['data_wanted'].astype(str))))} was not found; "
                         f"{', '.join(sorted(set(si['data_set'].astype(str))))} is used instead.")
    if profile != "full":
        lines.append(f"- **Reduced data and training ({profile} profile):** {_budget(runs)}; the full profile uses "
                     "every image of each data set, 30 epochs per learner and up to 12 learners.")
    return "\n".join(lines)


def build(ctx: ReportContext) -> list[Artefact]:
    global NOTES
    runs, cur = _runs(ctx), _curves(ctx)
    smoke = ctx.profile == "smoke"
    have = not runs.empty
    budget = _budget(runs)
    arts: list[Artefact] = []

    # Algorithm 7.1: accuracy per added learner
    files = _fig_per_learner(ctx, runs, cur) if have else []
    files += _per_learner_table(ctx, cur) if have else []
    ours = []
    for env in _envs(ctx, runs):
        c = common.sub(cur, "lsb", env)
        if c.empty:
            continue
        s = verdicts.mean_curve(c, "n_learners", "test_accuracy")
        ours.append(f"{env}: LSB test {s['mean'].iloc[0]:.1f} % with {int(s['n_learners'].iloc[0])} learners → "
                    f"{s['mean'].iloc[-1]:.1f} % with {int(s['n_learners'].iloc[-1])}")
    arts.append(Artefact("Alg 7.1", "Accuracy (train, test) per added learner: LSB δ > 0 and δ = 0, bagging, DDA; "
                         "one learner and the wide CNN as lines", _status(ctx, methods=("lsb", "lsb_nodiv")), files,
                         thesis=_thesis(ctx, "Alg 7.1"), ours="; ".join(ours), budget=budget))

    # accuracy against parameter count, every model
    md, tab = _models_table(ctx, runs)
    files = (_fig_per_parameter(ctx, runs, cur) if have else []) + tab
    ours = []
    for env in _envs(ctx, runs):
        r = common.sub(runs, env=env).assign(test_accuracy=lambda d: pd.to_numeric(d["test_accuracy"], errors="coerce"))
        best = r.groupby("algorithm")["test_accuracy"].mean().sort_values(ascending=False)
        if not best.empty:
            ours.append(f"{env}: best test accuracy {common.label(ctx, best.index[0])} ({best.iloc[0]:.1f} %)")
    arts.append(Artefact("Sec 7.4 accuracy per parameter", "Test accuracy against parameter count of every model; "
                         "accuracy (train/val/test), parameters and time per model", _status(ctx), files,
                         thesis=_thesis(ctx, "Sec 7.4 accuracy per parameter"), ours="; ".join(ours), budget=budget,
                         markdown="Means ± standard deviation over runs. LSB's row is the validation-chosen ensemble "
                                  "size.\n\n" + md))

    # with and without the diversity term
    div = verdicts.diversity_verdict(runs, smoke)
    files = _fig_diversity(ctx, runs, cur) if have else []
    arts.append(Artefact("Sec 7.4 diversity", "With and without the diversity term of (7.3): accuracy per added "
                         "learner and the added learner's distance to the ensemble's mean parameters",
                         _status(ctx, methods=("lsb", "lsb_nodiv")), files, thesis=_thesis(ctx, "Sec 7.4 diversity"),
                         ours=div.text, budget=budget, verdict=div.label, markdown=str(div)))

    # the chapter's verdict
    v, table = verdicts.thesis_verdict(runs, smoke)
    files = common.write_rows_csv(ctx, "tab_7_verdict", table.to_dict("records")) if not table.empty else []
    md = str(v)
    if not table.empty:
        rows = [[common.env_label(ctx, r["env"]), f"{r['lsb_test_accuracy']:.1f}", f"{r['single_test_accuracy']:.1f}",
                 f"{r['gain_vs_single_pp']:+.1f}", r["lsb_wins_vs_single"], f"{r['single_big_test_accuracy']:.1f}",
                 f"{r['bagging_test_accuracy']:.1f}", f"{r['lsb_minus_best_alternative_pp']:+.1f}",
                 f"{r['parameter_ratio_lsb_to_single']:.1f}x", f"{r['time_ratio_lsb_to_single']:.1f}x"]
                for _, r in table.iterrows()]
        md += "\n\n" + common.md_table(["data", "LSB test (%)", "one learner (%)", "gain (pp)", "LSB higher (runs)",
                                        "wide CNN (%)", "bagging (%)", "LSB − better alternative (pp)",
                                        "parameters LSB / one", "fitting time LSB / one"], rows)
    arts.append(Artefact("Sec 7.4 verdict", "\"A slight reduction in generalisation loss, not worth its cost\" at this "
                         "budget", _status(ctx), files, thesis=" ".join((ctx.reference.get("Sec 7.4 verdict") or {})
                                                                        .get("statements", [])[:2]),
                         ours=v.text, budget=budget, verdict=v.label, markdown=md))

    missing = [fid for fid in IDS if fid not in {a.id for a in arts}]
    if missing:
        raise RuntimeError(f"chapter 7 report lacks {missing}")
    NOTES = BASE_NOTES.rstrip() + "\n" + _data_notes(runs, ctx.profile)
    return arts
