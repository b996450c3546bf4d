"""Tables 6.2 (with vs without generation phase, Experiment B) and 6.3/6.4 (LL vs NL on
Experiments A and B), with LPBoost (the algorithm DDA builds on) as a third column and the
baselines the thesis lacks beside them. LPBoost has no initial row of its own: its first learner
is fitted with the linear loss, DDA's with the cross-entropy.

Rows as in the thesis: runs, initial misclassified counts (the initial learner, shared by the
arms), final misclassified train/validation counts and total time (the DDA loop, data loading
excluded). The "with generation phase" column of Table 6.2 is the NL column of Table 6.4, as
in the thesis (the two columns are identical there).
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pandas as pd

from harness.report import Artefact, ReportContext
from harness.verdicts import Verdict
from reproductions.ch6 import common, verdicts

ROWS = [("Initial nr. Miss-classified train", "initial_misclassified_train", "train"),
        ("Initial nr. Miss-classified val", "initial_misclassified_val", "val"),
        ("nr. Miss-classified train", "misclassified_train", "train"),
        ("nr. Miss-classified val", "misclassified_val", "val"),
        ("Total time (s)", "dda_time_s", None)]


def _cat(*frames: pd.DataFrame) -> pd.DataFrame:
    """Concatenate the non-empty frames (an empty frame when all are)."""
    frames = [f for f in frames if f is not None and not f.empty]
    if not frames:
        return pd.DataFrame()
    with warnings.catch_warnings():  # all-NA metric columns (e.g. LL-only fields) are expected
        warnings.simplefilter("ignore", FutureWarning)
        return pd.concat(frames, ignore_index=True)


def _table(ctx, arms: list[tuple[str, pd.DataFrame, dict]], ref_initial: dict, csv_name: str):
    """arms: (column name, runs, thesis values for that column)."""
    sizes = {}
    for _, df, _ in arms:
        if not df.empty:
            sizes = {"train": int(df["n_train"].iloc[0]), "val": int(df["n_val"].iloc[0])}
            break
    tsizes = {"train": common.THESIS_SIZES[0], "val": common.THESIS_SIZES[1]}
    header = [""] + [f"{w}: {name}" for name, _, _ in arms for w in ("thesis", "this run")]
    rows = [["nr. Runs"] + [x for _, df, t in arms for x in (t.get("runs", "—"), len(df))]]
    csv = []
    for label, metric, which in ROWS:
        cells = [label]
        for name, df, t in arms:
            key = metric.replace("initial_", "")
            # an arm the thesis does not have (t empty, e.g. LPBoost) has no thesis value, initial rows included
            tv = (ref_initial if metric.startswith("initial_") and t else t).get("time_s" if metric == "dda_time_s" else key)
            cells.append(common.fmt_thesis(tv, tsizes.get(which), 2 if which is None else 0))
            vals = df[metric] if metric in df else []
            cells.append(common.fmt_count(vals, sizes.get(which)) if which else common.fmt_ms(vals, 1, n=False))
            m, s, k = common.mean_std(vals)
            csv.append({"row": label, "column": name, "thesis_mean": tv[0] if tv else None,
                        "thesis_std": tv[1] if tv else None, "mean": m, "std": s, "runs": k,
                        "set_size": sizes.get(which)})
        rows.append(cells)
    return common.md_table(header, rows), common.write_rows_csv(ctx, csv_name, csv)


def _baseline_rows(ctx, env: str, dda_nl: pd.DataFrame) -> str:
    """Validation errors of the baselines on one problem, beside DDA NL."""
    base = common.records(ctx, "baselines")
    rows = []
    n_va = int(dda_nl["n_val"].iloc[0]) if not dda_nl.empty else None
    entries = [("DDA NL (final ensemble)", dda_nl, "misclassified_val", "total_params"),
               ("best single learner of the NL ensemble (by val.)", dda_nl, "best_learner_misclassified_val", "learner_params"),
               ("initial learner (trained on all of T)", dda_nl, "initial_misclassified_val", "learner_params")]
    entries.append((common.label(ctx, "dda_nl_all"), common.sub(common.records(ctx, "all_data"), "dda_nl_all", env),
                    "misclassified_val", "total_params"))
    entries.append((common.label(ctx, "lpboost_t69") + " (learners on all of T, linear loss)",
                    common.sub(common.records(ctx, "ll_nl"), "lpboost_t69", env), "misclassified_val", "total_params"))
    for alg in ("bagging_t69", "bigcnn_t69"):
        entries.append((common.label(ctx, alg), common.sub(base, alg, env), "misclassified_val", "total_params"))
    for name, df, metric, params in entries:
        if df.empty or metric not in df:
            rows.append([name, "—", "—", "—"])
            continue
        n_va = int(df["n_val"].iloc[0])
        whole_run = metric == "misclassified_val"  # a member of an ensemble has no time of its own
        rows.append([name, common.fmt_count(df[metric], n_va), common.fmt_ms(df[params], 0, n=False),
                     common.fmt_ms(df["dda_time_s"], 1, n=False) if whole_run else "—"])
    return ("Baselines (not in the thesis), validation misclassified:\n\n"
            + common.md_table(["method", "val. misclassified", "parameters", "time (s)"], rows))


def build(ctx: ReportContext) -> list[Artefact]:
    arts = []
    ll_nl = common.records(ctx, "ll_nl")
    ref = ctx.reference
    verdict_all = verdicts.nl_beats_ll(ll_nl.assign(variant=ll_nl["algorithm"].map({"dda_nl": "NL", "dda_ll": "LL"}))
                                       if not ll_nl.empty else ll_nl, profile=ctx.profile,
                                       claim="NL below LL on both problems", quote=common.quote(ctx, "Tab 6.4", 0))

    # ---- Table 6.2
    nogen = common.sub(common.records(ctx, "gen_phase"), "dda_nl_nogen", common.HARD)
    withgen = common.sub(ll_nl, "dda_nl", common.HARD)
    r62 = (ref.get("Tab 6.2") or {}).get("values", {})
    cov = common.coverage(ctx, ["gen_phase"])
    cov2 = common.coverage(ctx, ["ll_nl"], ["dda_nl"], [common.HARD])
    status = common.status_of({k: cov[k] + cov2[k] for k in cov})
    title = "DDA with and without the generation phase, Experiment B"
    if nogen.empty and withgen.empty:
        arts.append(Artefact("Tab 6.2", title, status, thesis="val 723 → 576; time ×2"))
    else:
        md, files = _table(ctx, [("without gen. phase", nogen, {**r62.get("without", {}), "runs": 10}),
                                 ("with gen. phase", withgen, {**r62.get("with", {}), "runs": 10})],
                           r62.get("initial", {}), "tab_6_2")
        v = verdicts.generation_phase_helps(withgen, nogen, profile=ctx.profile,
                                            claim="the generation phase lowers validation error at about twice the time",
                                            quote=common.quote(ctx, "Tab 6.2", 0))
        note = (f"\n\nData: {common.env_label(ctx, common.HARD)}, {common.data_label(_cat(nogen, withgen))}. "
                "The 'with' column is the NL arm of Table 6.4's runs (experiment `ll_nl`), as the thesis's own columns "
                "coincide. Times: the DDA loop on one CPU thread (the thesis: TensorFlow on a 4-core i7).\n\n"
                f"- {v}")
        ratio = (withgen["dda_time_s"].mean() / nogen["dda_time_s"].mean()) if not nogen.empty and not withgen.empty else float("nan")
        arts.append(Artefact("Tab 6.2", title, status, files=files, thesis="val 723 → 576 of 2000; time 206 → 412 s (×2.0)",
                             ours=(f"val {common.fmt_ms(nogen.get('misclassified_val', []), 0, n=False)} → "
                                   f"{common.fmt_ms(withgen.get('misclassified_val', []), 0, n=False)} of "
                                   f"{int((withgen if not withgen.empty else nogen)['n_val'].iloc[0])}; time ×{ratio:.2f}"),
                             budget=common.budget_of(_cat(nogen, withgen)), markdown=md + note, script=__file__,
                             claims=[v]))

    # ---- Tables 6.3 and 6.4
    for fid, env, key in (("Tab 6.3", common.EASY, "Tab 6.3"), ("Tab 6.4", common.HARD, "Tab 6.4")):
        r = (ref.get(key) or {}).get("values", {})
        ll, nl = common.sub(ll_nl, "dda_ll", env), common.sub(ll_nl, "dda_nl", env)
        lpb = common.sub(ll_nl, "lpboost_t69", env)
        status = common.status_of(common.coverage(ctx, ["ll_nl"], envs=[env]))
        title = f"LL vs NL, {common.PAIR_NAME[env]}"
        thesis = (f"val LL {r.get('LL', {}).get('misclassified_val', ['?'])[0]} vs NL "
                  f"{r.get('NL', {}).get('misclassified_val', ['?'])[0]} of 2000")
        if ll.empty and nl.empty:
            arts.append(Artefact(fid, title, status, thesis=thesis))
            continue
        md, files = _table(ctx, [("LL variant", ll, {**r.get("LL", {}), "runs": 10}),
                                 ("NL variant", nl, {**r.get("NL", {}), "runs": 10}),
                                 ("LPBoost (not in the thesis)", lpb, {})], r.get("initial", {}),
                           key.lower().replace(" ", "_").replace(".", "_"))
        v = verdicts.nl_beats_ll(_cat(ll.assign(variant="LL"), nl.assign(variant="NL")), profile=ctx.profile,
                                 claim=f"NL below LL on {common.PAIR_NAME[env]}", quote=common.quote(ctx, "Tab 6.4", 0))
        nl = common.with_generation_end(ctx, "ll_nl", nl)
        v_init, v_gen = _improvement_verdicts(nl, ctx.profile)
        ll_init, ll_gen = _improvement_verdicts(common.with_generation_end(ctx, "ll_nl", ll), ctx.profile, "LL")
        t_init = (r.get("initial") or {}).get("misclassified_val")
        init_note = ""
        if t_init and not nl.empty and "initial_misclassified_val" in nl:
            pt = 100 * t_init[0] / common.THESIS_SIZES[1]
            po = 100 * nl["initial_misclassified_val"].mean() / nl["n_val"].iloc[0]
            gap = ("a learner near chance" if pt >= 40 else "a far weaker learner than this run's" if pt > 1.5 * po
                   else "a learner of about this run's strength")
            init_note = (f" (the thesis's initial learner misclassifies {pt:.1f} % of its validation set, this run's "
                         f"{po:.1f} %: the thesis's ensemble is measured against {gap})")
        # not a claim of the thesis: does DDA's data reduction help against the algorithm it builds on?
        v_lpb = verdicts.lower_everywhere({common.PAIR_NAME[env]: (nl, lpb)}, "misclassified_val", "DDA NL", "LPBoost",
                                          profile=ctx.profile,
                                          claim="not in the thesis: DDA NL (learners on R) below LPBoost (learners on T)")
        size_md = _data_size_section(ctx, env, nl)
        if env == common.HARD:
            v_init = replace(v_init, caveat=_init_caveat(ctx, env, nl))
        md += (f"\n\nData: {common.env_label(ctx, env)}, {common.data_label(_cat(ll, nl))}; at most 10 refinement "
               "iterations, stopped earlier by (6.13) with ε = 1e-3 (the thesis does not state its refinement length).\n\n"
               + _baseline_rows(ctx, env, nl)
               + f"\n\n- {v}"
               + f"\n- {verdict_all}"
               + f"\n- {v_init}{init_note}"
               + f"\n- {v_gen}"
               + f"\n- {ll_init}"
               + f"\n- {ll_gen}"
               + f"\n- {v_lpb}"
               + size_md)
        arts.append(Artefact(fid, title, status, files=files, thesis=thesis,
                             ours=(f"val LL {common.fmt_ms(ll['misclassified_val'], 0, n=False)} vs NL "
                                   f"{common.fmt_ms(nl['misclassified_val'], 0, n=False)} of "
                                   f"{int(_cat(ll, nl)['n_val'].iloc[0])}"),
                             budget=common.budget_of(_cat(ll, nl)), markdown=md, script=__file__,
                             claims=[v, v_init]))
    return arts


def _improvement_verdicts(nl: pd.DataFrame, profile: str, arm: str = "NL") -> tuple[Verdict, Verdict]:
    """The thesis's tables imply that DDA's final ensemble makes fewer validation errors than the
    initial learner (its rows "Initial nr." against the last) and than the ensemble the generation
    phase leaves (what the refinement phase is for); both checked per run, paired. ``nl`` needs
    :func:`common.with_generation_end`'s columns."""
    metric = "validation errors"
    implied = "(implied by the tables, not a sentence of the thesis)"
    v_init = verdicts.column_lower(nl, "misclassified_val", "initial_misclassified_val", metric,
                                   "final ensemble", "initial learner", arm, profile=profile,
                                   claim=f"implied: the final ensemble beats its initial learner ({arm}) {implied}")
    v_gen = verdicts.column_lower(nl, "misclassified_val", "generation_end_misclassified_val", metric,
                                  "final ensemble", "end of generation phase", arm, profile=profile,
                                  claim=f"implied: the refinement phase improves on the generation phase's ensemble ({arm}) "
                                        f"{implied}")
    return v_init, v_gen


def _init_caveat(ctx, env: str, nl: pd.DataFrame) -> str:
    """Where Table 6.4's implied claim (final ensemble below its initial learner) stands beside this
    table's own setting: at the data size of ``data_size`` and at ν = 0.5 (Table 6.5's runs)."""
    if nl.empty or "initial_misclassified_val" not in nl:
        return ""
    bits = [f"this verdict is at {int(nl['n_train'].iloc[0])} training images and ν = {float(nl['nu'].iloc[0]):g}"
            if "nu" in nl else f"this verdict is at {int(nl['n_train'].iloc[0])} training images"]
    big = common.with_generation_end(ctx, SIZE_EXP, common.sub(common.records(ctx, SIZE_EXP), "dda_nl", env))
    if not big.empty and int(big["n_train"].iloc[0]) != int(nl["n_train"].iloc[0]):
        v_big, _ = _improvement_verdicts(big, ctx.profile)
        bits.append(f"at {int(big['n_train'].iloc[0])} images it is {v_big.shown_label} ({len(big)} runs)")
    nu = common.records(ctx, "nu")
    if not nu.empty and {"nu", "initial_misclassified_val", "misclassified_val"} <= set(nu.columns):
        at = nu[np.isclose(nu["nu"].astype(float), 0.5)]
        if not at.empty:
            wins = int((at["misclassified_val"].astype(float) < at["initial_misclassified_val"].astype(float)).sum())
            bits.append(f"at ν = 0.5 (Table 6.5's runs) the final ensemble beats its initial learner in {wins} of {len(at)} runs")
    return "; ".join(bits)


SIZE_EXP = "data_size"
SIZE_ROWS = [("initial learner", "initial_misclassified_val"),
             ("ensemble at the end of the generation phase", "generation_end_misclassified_val"),
             ("one refinement iteration later (Table 6.1's \"after generation\")", "after_generation_misclassified_val"),
             ("final ensemble", "misclassified_val"),
             ("best single learner of the ensemble (by val.)", "best_learner_misclassified_val")]


def _data_size_section(ctx, env: str, nl: pd.DataFrame) -> str:
    """DDA NL of this table (``nl``, with :func:`common.with_generation_end`'s columns) beside the same
    runs at another data size (experiment ``data_size``, in the quick profile at the thesis's
    10,000/2,000 images), with the implied claims there."""
    big = common.with_generation_end(ctx, SIZE_EXP, common.sub(common.records(ctx, SIZE_EXP), "dda_nl", env))
    if big.empty or nl.empty:
        return ""
    sizes = lambda df: f"{int(df['n_train'].iloc[0])}/{int(df['n_val'].iloc[0])}"  # noqa: E731
    if sizes(big) == sizes(nl):
        return ""
    header = ["validation misclassified", f"this table ({sizes(nl)} images, {len(nl)} runs)",
              f"`{SIZE_EXP}` ({sizes(big)} images, {len(big)} runs)"]
    rows = [[name] + [common.fmt_count(df[m], int(df["n_val"].iloc[0])) if m in df else "—" for df in (nl, big)]
            for name, m in SIZE_ROWS]
    rows.append(["refinement iterations"] + [common.fmt_ms(df["n_refinement_iters"], 1, n=False)
                                             if "n_refinement_iters" in df else "—" for df in (nl, big)])
    rows.append(["time (s)"] + [common.fmt_ms(df["dda_time_s"], 1, n=False) for df in (nl, big)])
    v_init, v_gen = _improvement_verdicts(big, ctx.profile)
    return ("\n\nThe same DDA NL runs at another data size (not in the thesis: experiment `data_size`, "
            f"{common.data_label(big)}), to tell what the reduced data does to the column above:\n\n"
            + common.md_table(header, rows)
            + f"\n\n- At {sizes(big)} images: {v_init}"
            + f"\n- At {sizes(big)} images: {v_gen}")
