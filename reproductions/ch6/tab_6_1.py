"""Table 6.1: fixed (5 iterations) vs relative stopping of the generation phase.

Every quantity is taken one iteration after the generation phase (the runs stop there): the
fraction of the columns present at the end of the generation phase (initial learner included)
whose weight alpha is 0 in the first refinement master problem, the number of generation
iterations, and the misclassified counts of that ensemble.
"""

from __future__ import annotations

import pandas as pd

from harness.report import Artefact, ReportContext
from reproductions.ch6 import common, verdicts

EXP, FIX, REL = "gen_stop", "dda_fix5", "dda_rel"
ROWS = [  # (label, metric, reference key, is a count of which set)
    ("Inactivated col. (frac.)", "generation_inactive_frac", "inactive_frac", None),
    ("Iterations", "n_generation_iters", "iterations", None),
    ("nr. Miss-classified train", "after_generation_misclassified_train", "misclassified_train", "train"),
    ("nr. Miss-classified val.", "after_generation_misclassified_val", "misclassified_val", "val"),
]


def stop_rules(curves: pd.DataFrame, sigma: float = 0.2) -> pd.DataFrame:
    """For runs that made every generation iteration (Fix 5), the iteration at which each reading
    of line 11 would have stopped: the listing's |R ∩ R_prev| > sigma |R| and the text's
    "change below sigma", |R ∩ R_prev| > (1 - sigma) |R| (None: it would not have stopped)."""
    rows = []
    if curves.empty or "active_overlap_frac" not in curves:
        return pd.DataFrame()
    for (alg, env, seed), c in curves[curves["phase"] == "generation"].groupby(["algorithm", "env", "seed"]):
        c = c.sort_values("iteration")
        frac = c["active_overlap_frac"].astype(float).to_numpy()
        it = c["iteration"].to_numpy()
        listing = next((int(i) for i, f in zip(it, frac) if f > sigma), None)
        text = next((int(i) for i, f in zip(it, frac) if f > 1 - sigma), None)
        rows.append({"algorithm": alg, "env": env, "seed": seed, "overlap_fracs": [round(float(f), 3) for f in frac],
                     "stop_listing": listing, "stop_text": text})
    return pd.DataFrame(rows)


def build(ctx: ReportContext) -> Artefact:
    recs = common.records(ctx, EXP)
    ref = (ctx.reference.get("Tab 6.1") or {}).get("values", {})
    cov = common.coverage(ctx, [EXP])
    status = common.status_of(cov)
    title = "Fixed vs relative stopping of the generation phase (one iteration after it)"
    if recs.empty:
        return Artefact("Tab 6.1", title, status, thesis="inactive 0.49 vs 0.29; val 335 vs 649")
    n_tr, n_va = int(recs["n_train"].iloc[0]), int(recs["n_val"].iloc[0])
    fix, rel = common.sub(recs, FIX), common.sub(recs, REL)
    rows, csv = [], []
    for name, metric, key, which in ROWS:
        size = {"train": n_tr, "val": n_va}.get(which)
        tsize = {"train": common.THESIS_SIZES[0], "val": common.THESIS_SIZES[1]}.get(which)
        digits = 2 if which is None else 0
        cells = [name]
        for arm, df in (("fix5", fix), ("relative", rel)):
            t = (ref.get(arm) or {}).get(key)
            cells.append(common.fmt_thesis(t, tsize, digits))
            cells.append(common.fmt_count(df[metric], size) if which else common.fmt_ms(df[metric], digits))
            m, s, k = common.mean_std(df[metric]) if metric in df else (float("nan"), 0, 0)
            csv.append({"row": name, "arm": arm, "thesis_mean": t[0] if t else None, "thesis_std": t[1] if t else None,
                        "mean": m, "std": s, "runs": k, "set_size": size})
        rows.append(cells)
    header = ["", "thesis: Fix 5", "this run: Fix 5", "thesis: relative", "this run: relative"]
    md = [common.md_table(header, rows), ""]
    md.append(f"Data: {common.env_label(ctx, common.EASY)}, {common.data_label(recs)}. Thesis counts are out of "
              f"10,000/2,000 images, ours out of {n_tr}/{n_va}; percentages make them comparable. The thesis does not "
              "name Table 6.1's instance: its validation counts fit Experiment A only.")
    # what the two readings of line 11 would have done on the Fix-5 runs
    rules = stop_rules(common.curves(ctx, EXP).pipe(lambda c: c[c["algorithm"] == FIX] if not c.empty else c))
    if not rules.empty:
        def dist(col):
            v = rules[col]
            return ", ".join(f"{k}: {n}" for k, n in v.fillna("none").astype(str).value_counts().sort_index().items())
        md.append("")
        md.append("Line 11 of Algorithm 6.1 stops when |R ∩ R̂| > σ|R|; the text (\"the minimum change in the active data "
                  "set to continue\") reads as stopping once the change falls below σ, i.e. |R ∩ R̂| > (1 − σ)|R|. We "
                  "run the listing's rule. On the Fix-5 runs (which log the overlap of every iteration) the listing's rule "
                  f"would have stopped at iteration {dist('stop_listing')}; the text's at {dist('stop_text')} "
                  "(counts of runs).")
        csv_rules = rules.assign(overlap_fracs=rules["overlap_fracs"].astype(str)).to_dict("records")
    else:
        csv_rules = []
    v_inactive = verdicts.lower_everywhere({"A": (rel, fix)}, "generation_inactive_frac", "relative", "Fix 5",
                                           profile=ctx.profile, claim="the relative criterion leaves fewer inactive columns",
                                           quote=common.quote(ctx, "Tab 6.1", 0))
    v_val = verdicts.lower_by_factor(fix, rel, "after_generation_misclassified_val", "Fix 5", "relative",
                                     profile=ctx.profile,
                                     claim="more generation iterations generalise better, by a factor of about two",
                                     quote=common.quote(ctx, "Tab 6.1", 1))
    md += ["", f"- {v_inactive}", f"- {v_val} (thesis: 649 / 335 = 1.94)."]
    files = common.write_rows_csv(ctx, "tab_6_1", csv) + common.write_rows_csv(ctx, "tab_6_1_stop_rules", csv_rules)
    ours = (f"inactive {common.fmt_ms(fix['generation_inactive_frac'], 2, n=False)} vs "
            f"{common.fmt_ms(rel['generation_inactive_frac'], 2, n=False)}; val "
            f"{common.fmt_ms(fix['after_generation_misclassified_val'], 0, n=False)} vs "
            f"{common.fmt_ms(rel['after_generation_misclassified_val'], 0, n=False)} of {n_va}")
    return Artefact("Tab 6.1", title, status, files=files,
                    thesis="inactive 0.49 vs 0.29; iterations 5 vs 2.6; val 335 vs 649 of 2000",
                    ours=ours, budget=common.budget_of(recs),
                    markdown="\n".join(md), script=__file__, claims=[v_inactive, v_val])
