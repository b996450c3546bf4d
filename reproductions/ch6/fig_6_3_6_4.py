"""Figures 6.3 and 6.4, both on Experiment B (3 vs 2): per iteration of DDA, NL (left) and LL
(right): (a, b) misclassified share of the training and validation sets, (c, d) the master
objective (6.5) over the refinement iterations, (e, f) the average diversity (6.12) on the training
set. Lines are the mean over runs, bands the range.

Figure 6.3's caption says Experiment B (line 3119); the paragraph before it (line 2953) defines
Experiment A in passing. We follow the caption: Figure 6.3 shows the runs of Table 6.4 (refinement
stopped by (6.13), at most 10 iterations), Figure 6.4 the 30-iteration runs of experiment
``refine30`` (line 2967: "we fix the number of iterations"). The claim that LL stops improving
after the sixth iteration belongs to Figure 6.4 only. ``refine30`` also holds Experiment A runs;
they are tabulated in ``fig_6_4_experiment_a.csv`` and carry no claim of the thesis.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pandas as pd

from harness import plotting
from harness.report import Artefact, ReportContext
from harness.verdicts import Verdict
from reproductions.ch6 import common, verdicts

EXP = "refine30"
FIGS = {"Fig 6.3": ("ll_nl", common.HARD), "Fig 6.4": (EXP, common.HARD)}
VARIANT = {"dda_nl_30": "NL", "dda_ll_30": "LL", "dda_nl": "NL", "dda_ll": "LL"}
IMPROVE_MARGIN = 0.005  # "does not improve": by less than half a percent of the validation set


def iteration_table(cur: pd.DataFrame) -> pd.DataFrame:
    """Curves with a running iteration index ``k`` (0 = initial learner) and error rates in %."""
    if cur.empty:
        return cur
    c = cur.copy()
    for col in ("n_learners", "misclassified_train", "misclassified_val", "master_objective", "diversity_train",
                "diversity_val", "iteration", "learner_misclassified_train", "learner_misclassified_val",
                "active_set_size"):
        if col in c:
            c[col] = pd.to_numeric(c[col], errors="coerce")
    c["variant"] = c["algorithm"].map(VARIANT)
    c["k"] = c.groupby(["algorithm", "env", "seed"]).cumcount()
    c["run"] = c["algorithm"] + "/" + c["env"] + "/" + c["seed"].astype(str)
    return c


def _band(ax, c: pd.DataFrame, x: str, y: str, color: str, label: str, scale: pd.Series | float = 1.0):
    d = c.assign(_v=c[y] * scale).dropna(subset=["_v"])
    if d.empty:
        return
    g = d.groupby(x)["_v"]
    m, lo, hi = g.mean(), g.min(), g.max()
    ax.plot(m.index, m.values, "-o", ms=2.5, color=color, label=label)
    ax.fill_between(m.index, lo.values, hi.values, color=color, alpha=0.2, lw=0)


def _plot(ctx: ReportContext, fid: str, c: pd.DataFrame, budget: str, data: str) -> list:
    import matplotlib.pyplot as plt

    plotting.style()
    fig, axes = plt.subplots(3, 2, figsize=(9, 8), sharex="col")
    for j, var in enumerate(("NL", "LL")):
        d = c[c["variant"] == var]
        ax = axes[0, j]
        if not d.empty:
            _band(ax, d, "k", "misclassified_train", "#1f77b4", "train", 100.0 / d["n_train"])
            _band(ax, d, "k", "misclassified_val", "#d62728", "validation", 100.0 / d["n_val"])
        ax.set_ylabel("misclassified (%)")
        ax.set_title(f"({'ab'[j]}) misclassification, {var} variant")
        ax.legend()
        r = d[d["phase"] == "refinement"] if not d.empty else d
        if not r.empty:  # where the refinement phase starts (first run's)
            for a in axes[:, j]:
                a.axvline(r.groupby("run")["k"].min().min() - 0.5, color="0.6", ls=":", lw=1)
        ax = axes[1, j]
        if not r.empty:
            _band(ax, r, "k", "master_objective", "#2ca02c", "master objective (6.5)")
        ax.set_ylabel("objective ρ − λΣξ")
        ax.set_title(f"({'cd'[j]}) master objective, refinement, {var}")
        ax = axes[2, j]
        if not d.empty:
            _band(ax, d, "k", "diversity_train", "#9467bd", "train")
            _band(ax, d, "k", "diversity_val", "#8c564b", "validation")
        ax.set_ylabel("average diversity (6.12)")
        ax.set_xlabel("iteration (learners added; 0 = initial)")
        ax.set_title(f"({'ef'[j]}) average diversity, {var}")
        ax.legend()
    fig.suptitle(f"{fid}: {data}", fontsize=9)
    plotting.budget_note(axes[2, 1], f"{ctx.profile}: {budget}")
    return plotting.save(fig, ctx.figures_dir / fid.lower().replace(" ", "_").replace(".", "_"))


def _plateau(c: pd.DataFrame) -> dict[str, tuple[float, float, float]]:
    """Per variant: mean validation error (%) at iteration 6 of refinement, at the last one, and the best."""
    out = {}
    for var, d in c[c["phase"] == "refinement"].groupby("variant"):
        d = d.assign(err=100.0 * d["misclassified_val"] / d["n_val"])
        per_it = d.groupby("iteration")["err"].mean()
        at6 = float(per_it.loc[6]) if 6 in per_it.index else float("nan")
        out[var] = (at6, float(per_it.iloc[-1]), float(per_it.min()))
    return out


def refinement_course(c: pd.DataFrame) -> pd.DataFrame:
    """Per run: validation error (%) of the ensemble the generation phase left (its last
    non-refinement row), the highest and the last during refinement, and the first refinement
    iteration at which the error is back at or below the generation phase's (NaN: never)."""
    rows = []
    for (var, run), d in c.groupby(["variant", "run"]):
        d = d.sort_values("k")
        err = 100.0 * d["misclassified_val"] / d["n_val"]
        ref = d["phase"] == "refinement"
        if not ref.any() or ref.all():
            continue
        start = float(err[~ref].iloc[-1])
        e_ref, it_ref = err[ref], d.loc[ref, "iteration"]
        back = it_ref[e_ref.to_numpy() <= start]
        rows.append({"variant": var, "run": run, "seed": int(d["seed"].iloc[0]), "after_generation": start,
                     "peak": float(e_ref.max()), "last": float(e_ref.iloc[-1]),
                     "back_at": float(back.iloc[0]) if len(back) else float("nan")})
    return pd.DataFrame(rows)


def refinement_learners(c: pd.DataFrame) -> pd.DataFrame:
    """Per variant: how the refinement learners (each fitted on the active set R only) do on the
    whole training set: mean share misclassified, and the share that miss exactly half of both
    class-balanced sets, as a learner with one constant output does."""
    r = c[c["phase"] == "refinement"].dropna(subset=["learner_misclassified_train", "learner_misclassified_val"])
    if r.empty:
        return pd.DataFrame()
    r = r.assign(err=100.0 * r["learner_misclassified_train"] / r["n_train"],
                 const=(2 * r["learner_misclassified_train"] == r["n_train"]) & (2 * r["learner_misclassified_val"] == r["n_val"]))
    return r.groupby("variant").agg(learners=("err", "size"), train_error=("err", "mean"),
                                    constant_share=("const", "mean"), active_set=("active_set_size", "mean"))


def _course_text(course: pd.DataFrame, profile: str) -> tuple[str, dict[str, Verdict]]:
    parts, vs = [], {}
    for var, d in course.groupby("variant"):
        back = d["back_at"].dropna()
        its = f"{back.min():.0f}" if len(back) and back.min() == back.max() else f"{back.min():.0f}–{back.max():.0f}"
        when = (f"back at or below it in {len(back)}/{len(d)} runs (first at refinement iteration {its})"
                if len(back) else f"never back at or below it in {len(d)} runs")
        parts.append(f"{var}: {d['after_generation'].mean():.1f} % after the generation phase, highest "
                     f"{d['peak'].mean():.1f} % during refinement, {d['last'].mean():.1f} % at the end; {when}")
        vs[var] = verdicts.column_lower(d, "last", "after_generation", "validation error (%)", "end of refinement",
                                        "end of generation", var, profile=profile,
                                        claim=f"implied: the refinement phase improves on the generation phase's "
                                              f"ensemble ({var}; not a sentence of the thesis)")
    return "; ".join(parts), vs


def diversity_trend_note(ref_rows: pd.DataFrame) -> str:
    """How far average diversity simply follows the iteration count (median Spearman rho per variant)."""
    parts = []
    for var, c in ref_rows.groupby("variant"):
        rhos = [verdicts.spearman(r["iteration"].to_numpy(), r["diversity_train"].to_numpy()) for _, r in c.groupby("run")]
        rhos = [x for x in rhos if x == x]
        if rhos:
            parts.append(f"{var} {np.median(rhos):+.2f}")
    if not parts:
        return ""
    return (". Average diversity against the iteration count itself: median Spearman ρ " + ", ".join(parts)
            + "; where it is near +1, the diversity–error correlation is the error's trend over iterations as much "
              "as a link between the two")


def _build_one(ctx: ReportContext, fid: str, exp: str, env: str, cur_all: pd.DataFrame, recs: pd.DataFrame) -> Artefact:
    length = "30 refinement iterations" if exp == EXP else "refinement stopped by (6.13), the runs of Table 6.4"
    title = f"Misclassification, master objective and diversity per iteration, {common.PAIR_NAME[env]}, {length}"
    statements = (ctx.reference.get(fid) or {}).get("statements", [])
    thesis = textwrap.shorten("; ".join(statements), 160, placeholder=" …") or "—"
    status = common.status_of(common.coverage(ctx, [exp], envs=[env]))
    c = cur_all[cur_all["env"] == env] if not cur_all.empty else cur_all
    r = common.sub(recs, env=env)
    if c.empty or r.empty:
        return Artefact(fid, title, status, thesis=thesis)
    budget = common.budget_of(r)
    data = f"{common.env_label(ctx, env)}, {common.data_label(r)}"
    files = _plot(ctx, fid, c, budget, data)
    ref_rows = c[c["phase"] == "refinement"]
    profile = ctx.profile
    # as the thesis words it, per variant: "the same tendency" for each variant's error (line 2967), and a
    # correlation with the generalisation error found with the NL variant (lines 2553, 3016, 3024)
    v_divs = [verdicts.diversity_grows_as_error_falls(
        ref_rows[ref_rows["variant"] == var] if "variant" in ref_rows else ref_rows, group="variant", profile=profile,
        claim=claim, quote=common.quote(ctx, "Fig 6.4", q))
        for var, claim, q in (("LL", "LL: diversity has the same tendency as the validation error (refinement iterations)", 1),
                              ("NL", "NL: diversity correlates with the validation error, rising as it falls "
                                     "(refinement iterations)", 2))]
    v_nl = verdicts.nl_beats_ll(r.assign(variant=r["algorithm"].map(VARIANT)), profile=profile,
                                claim="NL ends with fewer validation errors than LL", quote=common.quote(ctx, fid, 0))
    pl = _plateau(c)
    plateau_txt = "; ".join((f"{var}: {a:.1f} % after 6 refinement iterations, " if a == a else f"{var}: ")
                            + f"{b:.1f} % after the last, best {m:.1f} %" for var, (a, b, m) in sorted(pl.items()))
    course_txt, v_course = _course_text(refinement_course(c), profile)
    rl = refinement_learners(c)
    claims = [v_nl]
    after6_lines = []
    if exp == EXP:  # the claims of line 2967, made of the 30-iteration runs
        after6 = verdicts.improves_after(ref_rows, 6)
        margin = IMPROVE_MARGIN * float(r["n_val"].iloc[0])
        v_nl6 = verdicts.keeps_improving(after6.get("NL"), 6, True, "NL", margin, profile=profile,
                                         claim="NL keeps improving after the sixth iteration",
                                         quote=common.quote(ctx, fid, 0))
        v_ll6 = verdicts.keeps_improving(after6.get("LL"), 6, False, "LL", margin, profile=profile,
                                         claim="LL does not improve after the sixth iteration",
                                         quote=common.quote(ctx, fid, 0))
        claims += [v_nl6, v_ll6]
        after6_lines = [f"- {v_nl6}", f"- {v_ll6} (\"does not improve\": by less than {100 * IMPROVE_MARGIN:g} % "
                        "of the validation set, the whole interval below that margin)"]
    claims += v_divs
    md = [f"Data: {data}. Refinement iterations run: {common.fmt_ms(r['n_refinement_iters'], 0, n=False)}.",
          "",
          f"- Validation error (mean over runs): {plateau_txt}.",
          f"- Course of the refinement phase (validation error, mean over runs): {course_txt}.",
          *([f"- Refinement learners, each fitted on the active set R alone (mean |R| of the "
             f"{int(r['n_train'].iloc[0])} training images: "
             + ", ".join(f"{v} {row.active_set:.0f}" for v, row in rl.iterrows())
             + "), on the whole training set: "
             + "; ".join(f"{v}: {row.train_error:.1f} % misclassified on average, {100 * row.constant_share:.0f} % of "
                         f"{row.learners:.0f} miss exactly half of both sets, as a constant output does"
                         for v, row in rl.iterrows())
             + ". Near chance on T is what fitting on R alone gives (R holds the points the ensemble gets wrong or "
               "nearly so); what such a learner adds is margin on R."] if not rl.empty else []),
          *after6_lines,
          *(f"- {v}" for _, v in sorted(v_course.items())),
          f"- {v_nl}",
          *(f"- {v}" for v in v_divs[:-1]),
          f"- {v_divs[-1]}" + diversity_trend_note(ref_rows)]
    csv = (c[["algorithm", "seed", "phase", "iteration", "k", "misclassified_train", "misclassified_val", "master_objective",
              "diversity_train", "diversity_val", "n_train", "n_val"]].to_dict("records")
           if {"n_train", "n_val"} <= set(c.columns) else [])
    files += common.write_rows_csv(ctx, fid.lower().replace(" ", "_").replace(".", "_"), csv)
    ours = plateau_txt or "—"
    return Artefact(fid, title, status, files=files, thesis=thesis, ours=ours, budget=budget, markdown="\n".join(md),
                    claims=claims)


def _iterations(ctx: ReportContext, exp: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    recs = common.records(ctx, exp)
    cur = iteration_table(common.curves(ctx, exp))
    if not cur.empty and not recs.empty:
        # set sizes per run, for error rates
        sizes = recs[["algorithm", "env", "seed", "n_train", "n_val"]]
        cur = cur.merge(sizes, on=["algorithm", "env", "seed"], how="left")
    return recs, cur


def build(ctx: ReportContext) -> list[Artefact]:
    arts = []
    for fid, (exp, env) in FIGS.items():
        recs, cur = _iterations(ctx, exp)
        arts.append(_build_one(ctx, fid, exp, env, cur, recs))
    # the 30-iteration runs on Experiment A: no figure of the thesis; their per-run end points as data
    recs, cur = _iterations(ctx, EXP)
    if not cur.empty:
        a = cur[cur["env"] == common.EASY]
        rows = [{"variant": var, "seed": int(seed), "refinement_iterations": int((d["phase"] == "refinement").sum()),
                 "misclassified_val_last": float(d["misclassified_val"].iloc[-1]), "n_val": int(d["n_val"].iloc[0])}
                for (var, seed), d in a.groupby(["variant", "seed"])] if not a.empty else []
        files = common.write_rows_csv(ctx, "fig_6_4_experiment_a", rows)
        if files and arts[-1].files:
            arts[-1].files += files
            arts[-1].markdown += ("\n\nThe same 30-iteration runs on Experiment A (3 vs 8), not a figure of the thesis: "
                                  "their last validation errors per run are in the data file below.")
    return arts
