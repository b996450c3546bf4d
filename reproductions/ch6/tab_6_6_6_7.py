"""Tables 6.6 and 6.7: highest base-learner accuracy vs ensemble accuracy, with Table 6.10's
strong and weak learners (nu = 0.5, Experiment B), per run as in the thesis, and the two
baselines the thesis lacks (LPBoost and bagging with the same learners; one CNN with the
ensemble's parameters).

"Highest BL accuracy" is read as the thesis's columns suggest: the best training accuracy and
the best validation accuracy over the ensemble's learners, each maximised on its own. That
picks the best learner with a look at the validation set, so we also print the validation
accuracy of the learner that is best on the training set.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from harness.report import Artefact, ReportContext
from reproductions.ch6 import common, verdicts

EXP = "strong_weak"
ARMS = {"Tab 6.6": ("strong", "dda_strong", "lpboost_strong", "bagging_strong", "bigcnn_strong"),
        "Tab 6.7": ("weak", "dda_weak", "lpboost_weak", "bagging_weak", "bigcnn_weak")}
COLS = ("best_learner_train_accuracy", "best_learner_val_accuracy", "train_accuracy", "val_accuracy")


def _thesis_means(ref_values) -> tuple[float, float, float, float] | None:
    if not ref_values:
        return None
    a = np.asarray(ref_values, dtype=float)
    return tuple(a.mean(axis=0))


def _build_one(ctx: ReportContext, fid: str, recs: pd.DataFrame) -> Artefact:
    kind, dda_alg, lpb_alg, bag_alg, big_alg = ARMS[fid]
    ref = (ctx.reference.get(fid) or {}).get("values") or []
    tm = _thesis_means(ref)
    thesis = (f"mean over {len(ref)} runs: best learner val {tm[1]:.1f} %, ensemble val {tm[3]:.1f} %"
              if tm else "—")
    title = f"Highest base-learner vs ensemble accuracy, {kind} learners (Table 6.10), ν = 0.5"
    status = common.status_of(common.coverage(ctx, [EXP], [dda_alg, lpb_alg, bag_alg, big_alg]))
    dda = common.sub(recs, dda_alg, common.HARD)
    if dda.empty:
        return Artefact(fid, title, status, thesis=thesis)
    dda = dda.sort_values("seed")
    rows, csv = [], []
    for i in range(max(len(ref), len(dda))):
        t = ref[i] if i < len(ref) else None
        r = dda.iloc[i] if i < len(dda) else None
        cells = [f"Run {i + 1}"]
        for j, col in enumerate(COLS):
            cells.append("—" if t is None else f"{t[j]:.2f}")
            cells.append("—" if r is None else f"{float(r[col]):.2f}")
        rows.append(cells)
        if r is not None:
            csv.append({"run": i + 1, "seed": int(r["seed"]), **{c: float(r[c]) for c in COLS},
                        "best_train_learner_val_accuracy": float(r["best_train_learner_val_accuracy"]),
                        "n_learners": int(r["n_learners"]), "n_active_learners": int(r["n_active_learners"])})
    mean_cells = ["mean"]
    for j, col in enumerate(COLS):
        mean_cells.append("—" if tm is None else f"{tm[j]:.2f}")
        mean_cells.append(f"{dda[col].astype(float).mean():.2f}")
    rows.append(mean_cells)
    header = ["", "thesis: BL train", "this run: BL train", "thesis: BL val.", "this run: BL val.",
              "thesis: ens. train", "this run: ens. train", "thesis: ens. val.", "this run: ens. val."]
    md = [common.md_table(header, rows), ""]
    md.append(f"Accuracies in %. Data: {common.env_label(ctx, common.HARD)}, {common.data_label(dda)}; the thesis does "
              "not name the instance (its accuracies fit Experiment B). Ensemble sizes (learners, with α > 0): "
              f"{common.fmt_ms(dda['n_learners'], 1, n=False)}, {common.fmt_ms(dda['n_active_learners'], 1, n=False)}. "
              "Validation accuracy of the learner best on the training set (no look at validation data): "
              f"{common.fmt_ms(dda['best_train_learner_val_accuracy'], 2, n=False)} %.")
    # baselines
    base_rows = [["DDA ensemble", common.fmt_ms(dda["val_accuracy"], 2, n=False), common.fmt_ms(dda["total_params"], 0, n=False),
                  common.fmt_ms(dda["dda_time_s"], 1, n=False), str(len(dda))]]
    for alg in (lpb_alg, bag_alg, big_alg):
        b = common.sub(recs, alg, common.HARD)
        base_rows.append([common.label(ctx, alg),
                          common.fmt_ms(b["val_accuracy"], 2, n=False) if not b.empty else "—",
                          common.fmt_ms(b["total_params"], 0, n=False) if not b.empty else "—",
                          common.fmt_ms(b["dda_time_s"], 1, n=False) if not b.empty else "—", str(len(b))])
    md += ["", "Baselines (not in the thesis), validation accuracy (%):", "",
           common.md_table(["method", "val. accuracy", "parameters", "time (s)", "runs"], base_rows)]
    low = dda[dda["val_accuracy"].astype(float) <= 50.0]
    if not low.empty:
        dead = [int(r["seed"]) for _, r in low.iterrows()
                if str((r.get("metrics_full") or {}).get("outcome", "")).startswith("no ensemble")]
        md += ["", f"**{len(low)} run(s) end at or below chance** (seeds {', '.join(str(int(s)) for s in low['seed'])})"
               + (f"; in {len(dead)} of them (seeds {', '.join(map(str, dead))}) the initial learner was degenerate in every "
                  "fit (a relu output unit that died: the learner calls every image one class), so no ensemble was "
                  "built and the run's outcome is that constant learner" if dead else "")
               + ". These runs are part of the method's outcome with these learners and stay in the verdict; the "
               "second reading below leaves them out."]
    claim = f"the ensemble can be more accurate than its best base learner ({kind} learners)"
    v = verdicts.ensemble_beats_best_learner({kind: dda}, profile=ctx.profile, claim=claim,
                                             quote=common.quote(ctx, "Tab 6.7", 1))
    # the thesis hedges ("have the potential to reach"): tested as the mean over runs, a stronger statement
    v = replace(v, caveat="the thesis says the ensembles \"have the potential to reach\" a better accuracy: the test "
                          "(the mean over runs) asks more than that, so \"not resolved\" does not contradict it")
    md += ["", f"- {v}"]
    lpb = common.sub(recs, lpb_alg, common.HARD)
    v_lpb = verdicts.better_everywhere({kind: (dda, lpb)}, "val_accuracy", "DDA", "LPBoost", lower_is_better=False,
                                       profile=ctx.profile,
                                       claim=f"not in the thesis: DDA more accurate than LPBoost ({kind} learners)")
    md += [f"- {v_lpb}"]
    gen_end = common.with_generation_end(ctx, EXP, dda)
    for col, what in (("initial_misclassified_val", "initial learner"),
                      ("generation_end_misclassified_val", "end of generation phase")):
        md.append("- " + str(verdicts.column_lower(
            gen_end, "misclassified_val", col, "validation errors", "final ensemble", what, kind, profile=ctx.profile,
            claim=f"implied: the final ensemble beats the {what} ({kind} learners; implied by the tables, not a "
                  "sentence of the thesis)")))
    rest = dda[dda["val_accuracy"].astype(float) > 50.0]
    if not low.empty and not rest.empty:
        v_rest = verdicts.ensemble_beats_best_learner({f"{kind}, runs above chance only": rest}, profile=ctx.profile,
                                                      claim=f"the same claim over the {len(rest)} run(s) above chance only")
        md += [f"- {v_rest}"]
    files = common.write_rows_csv(ctx, fid.lower().replace(" ", "_").replace(".", "_"), csv)
    ours = (f"mean over {len(dda)} runs: best learner val {dda['best_learner_val_accuracy'].astype(float).mean():.1f} %, "
            f"ensemble val {dda['val_accuracy'].astype(float).mean():.1f} %")
    return Artefact(fid, title, status, files=files, thesis=thesis, ours=ours, budget=common.budget_of(dda),
                    markdown="\n".join(md), script=__file__, claims=[v])


def build(ctx: ReportContext) -> list[Artefact]:
    recs = common.records(ctx, EXP)
    return [_build_one(ctx, fid, recs) for fid in ARMS]
