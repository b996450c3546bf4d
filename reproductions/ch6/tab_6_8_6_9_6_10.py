"""Tables 6.8-6.10: the meta-parameters and base-learner configurations, thesis beside what the
records of this run actually used (read from their summaries, not from the config file)."""

from __future__ import annotations

from dataclasses import asdict

import pandas as pd

from harness.report import Artefact, ReportContext
from reproductions.ch6 import common
from reproductions.ch6.task import DDAJobParams

# thesis row name -> LearnerConfig field
LEARNER_ROWS = [("Learning Rate", "learning_rate"), ("Loss", "loss"), ("Activation Function", "activation"),
                ("Last Layer Activation", "last_activation"), ("Batch Size", "batch_size"), ("Episodes (epochs)", "epochs"),
                ("Layers", "conv_layers"), ("Filter Size", "filter_size"), ("Max. Pooling Filter", "pool_size"),
                ("FC-Layers", "fc_layers")]


def _fmt(v) -> str:
    if isinstance(v, (list, tuple)):
        return "(" + ", ".join(str(x) for x in v) + ")"
    if isinstance(v, float):
        return f"{v:g}"
    return "—" if v is None else str(v)


def _used(df: pd.DataFrame, phase: str, field: str) -> str:
    vals = sorted({_fmt(((m.get("learner_configs") or {}).get(phase) or {}).get(field)) for m in df["metrics_full"]})
    return " / ".join(vals) if vals else "—"


def _learner_table(ctx: ReportContext, ref: dict, arms: list[tuple[str, str, pd.DataFrame, str]]) -> str:
    """arms: (column name, thesis key, records, learner phase in the records)."""
    header = ["Parameter"] + [f"{w}: {name}" for name, _, _, _ in arms for w in ("thesis", "this run")]
    rows = [["Architecture"] + [x for _, k, _, _ in arms for x in (ref.get(k, {}).get("architecture", "—"), "VGG-style CNN")]]
    for label, field in LEARNER_ROWS:
        cells = [label]
        for _, key, df, phase in arms:
            cells.append(_fmt(ref.get(key, {}).get(field)))
            cells.append(_used(df, phase, field) if not df.empty else "—")
        rows.append(cells)
    return common.md_table(header, rows)


def build(ctx: ReportContext) -> list[Artefact]:
    arts = []
    ll_nl = common.records(ctx, "ll_nl")
    sw = common.records(ctx, "strong_weak")
    status_llnl = common.status_of(common.coverage(ctx, ["ll_nl"]))
    status_sw = common.status_of(common.coverage(ctx, ["strong_weak"], ["dda_strong", "dda_weak"]))

    # ---- Table 6.8
    ref8 = (ctx.reference.get("Tab 6.8") or {}).get("values", {})
    title8 = "DECOLEARN meta-parameters"
    if ll_nl.empty:
        arts.append(Artefact("Tab 6.8", title8, status_llnl, thesis="ν = 0.2, σ = 0.2, threshold 0"))
    else:
        nl = common.sub(ll_nl, "dda_nl")
        cfgs = common.job_configs(nl)
        given = next(iter(cfgs.values()))["params"] if cfgs else {}
        p = asdict(DDAJobParams(**given))  # the defaults the job ran with, too
        rows = [["Nu (ν)", _fmt(ref8.get("nu")), _fmt(p.get("nu"))],
                ["Generation model type", ref8.get("generation_model", "—"), "CNN"],
                ["Refinement model type", ref8.get("refinement_model", "—"), "CNN"],
                ["Combining mechanism", ref8.get("combining", "—"), "weighted average, weights α of the master LP (6.5)"],
                ["Active data threshold φ", _fmt(ref8.get("active_threshold")),
                 f"u_j > {_fmt(p.get('active_tol'))}·λ (HiGHS vertex duals are 0 or λ; the threshold guards against round-off)"],
                ["Min. generation phase change σ", _fmt(ref8.get("sigma")), _fmt(p.get("sigma"))],
                ["Generation stop", "relative (line 11)", f"{p.get('generation_stop')}, at most {p.get('max_generation_iters')} iterations"],
                ["Refinement stop", "not stated", f"at most {p.get('refinement_iters')} iterations, (6.13) with ε = {_fmt(p.get('stop_eps'))}"],
                ["LP solver", "GUROBI 9.5.1", f"{p.get('solver')} (cvxpy/highspy)"]]
        arts.append(Artefact("Tab 6.8", title8, status_llnl, thesis="ν = 0.2, σ = 0.2, threshold 0",
                             ours=f"ν = {_fmt(p.get('nu'))}, σ = {_fmt(p.get('sigma'))}, threshold {_fmt(p.get('active_tol'))}·λ",
                             budget=common.budget_of(nl),
                             markdown=common.md_table(["Parameter", "thesis", "this run (dda_nl)"], rows)))

    # ---- Table 6.9
    ref9 = (ctx.reference.get("Tab 6.9") or {}).get("values", {})
    title9 = "Base learners of the NL/LL comparison"
    if ll_nl.empty:
        arts.append(Artefact("Tab 6.9", title9, status_llnl, thesis="(32, 32, 16) conv, FC (8, 1), 5 | 8 epochs"))
    else:
        nl, ll = common.sub(ll_nl, "dda_nl"), common.sub(ll_nl, "dda_ll")
        md = _learner_table(ctx, ref9, [("generation", "generation", nl, "generation"),
                                        ("refinement NL", "refinement", nl, "refinement"),
                                        ("refinement LL", "refinement", ll, "refinement")])
        md += ("\n\nThe thesis lists the loss as \"BCE/LL\": BCE (6.17) for the NL variant, the u-weighted linear loss "
               "(6.18) in the LL variant's refinement phase. The initial learner is not stated; it is the generation "
               "learner here. Outputs are mapped to [−1, 1] (sigmoid and clipped relu as 2z − 1).")
        arts.append(Artefact("Tab 6.9", title9, status_llnl, thesis="(32, 32, 16) conv, FC (8, 1), 5 | 8 epochs",
                             ours=f"conv {_used(nl, 'refinement', 'conv_layers')}, epochs {_used(nl, 'generation', 'epochs')} | "
                                  f"{_used(nl, 'refinement', 'epochs')}",
                             budget=common.budget_of(ll_nl), markdown=md))

    # ---- Table 6.10
    ref10 = (ctx.reference.get("Tab 6.10") or {}).get("values", {})
    title10 = "Strong and weak base learners"
    if sw.empty:
        arts.append(Artefact("Tab 6.10", title10, status_sw, thesis="(64, 32, 32) conv, FC (15, 1); sigmoid vs relu"))
    else:
        s, w = common.sub(sw, "dda_strong"), common.sub(sw, "dda_weak")
        md = _learner_table(ctx, ref10, [("strong", "strong", s, "refinement"), ("weak", "weak", w, "refinement")])
        md += "\n\nGeneration and refinement learners are identical, as in the thesis."
        arts.append(Artefact("Tab 6.10", title10, status_sw, thesis="(64, 32, 32) conv, FC (15, 1); sigmoid vs relu",
                             ours=f"conv {_used(s, 'refinement', 'conv_layers')}; {_used(s, 'refinement', 'last_activation')} vs "
                                  f"{_used(w, 'refinement', 'last_activation')}",
                             budget=common.budget_of(pd.concat([d for d in (s, w) if not d.empty])), markdown=md))
    return arts
