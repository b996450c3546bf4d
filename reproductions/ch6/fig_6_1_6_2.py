"""Figures 6.1 and 6.2: master-problem weights alpha of the learners at the end of the
generation phase (left) and one iteration later (right).

Figure 6.1 is drawn from the first seed of Table 6.1's relative-criterion runs (CIFAR-10,
Experiment A), Figure 6.2 from the six-generation-iteration runs on the MNIST-like pair (the
data set actually used is named in the title: MNIST, else a labelled stand-in).
Across all runs we also count how many generated columns become inactive.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from harness import plotting
from harness import verdicts as V
from harness.report import Artefact, ReportContext
from reproductions.ch6 import common

INACTIVE = 1e-6


def weights_at_transition(c: pd.DataFrame) -> tuple[list[float], list[float], int] | None:
    """(alpha at the last generation iteration, alpha at the first refinement iteration, number
    of generation iterations) of one run's curve."""
    gen = c[c["phase"] == "generation"].sort_values("iteration")
    ref = c[c["phase"] == "refinement"].sort_values("iteration")
    if gen.empty or ref.empty:
        return None
    return list(gen["alpha"].iloc[-1]), list(ref["alpha"].iloc[0]), int(gen["iteration"].iloc[-1])


def _plot(ctx: ReportContext, stem: str, a_end, a_next, title: str, budget: str):
    import matplotlib.pyplot as plt

    plotting.style()
    fig, axes = plt.subplots(1, 2, figsize=(8, 3), sharey=True)
    for ax, a, what in ((axes[0], a_end, "end of the generation phase"), (axes[1], a_next, "next iteration (refinement 1)")):
        x = np.arange(len(a))
        colors = ["#1f77b4" if i < len(a_end) else "#ff7f0e" for i in x]
        ax.bar(x, a, color=colors)
        ax.set_xticks(x, ["init" if i == 0 else str(i) for i in x])
        ax.set_xlabel("base learner (column)")
        ax.set_title(what)
        for i, v in zip(x, a):
            if v <= INACTIVE:
                ax.text(i, 0.005, "0", ha="center", va="bottom", fontsize=7, color="0.3")
    axes[0].set_ylabel("weight α in the master problem")
    fig.suptitle(title, fontsize=9)
    fig.text(0.99, 0.0, budget, ha="right", va="bottom", fontsize=6, color="0.45")
    return plotting.save(fig, ctx.figures_dir / stem)


def _build_one(ctx, fid, exp, algorithm, title, thesis, claim_n_inactive=None) -> Artefact:
    recs = common.records(ctx, exp)
    recs = common.sub(recs, algorithm)
    cur = common.curves(ctx, exp)
    cur = cur[cur["algorithm"] == algorithm] if not cur.empty else cur
    status = common.status_of(common.coverage(ctx, [exp], [algorithm]))
    if recs.empty or cur.empty:
        return Artefact(fid, title, status, thesis=thesis)
    per_run = []
    for seed, c in cur.groupby("seed"):
        w = weights_at_transition(c)
        if w is None:
            continue
        a_end, a_next, n_gen = w
        a_next_old = np.asarray(a_next[:len(a_end)])
        per_run.append({"seed": seed, "generation_iters": n_gen, "columns": len(a_end),
                        "generated_inactive_next": int((a_next_old[1:] <= INACTIVE).sum()),
                        "all_inactive_next": int((a_next_old <= INACTIVE).sum()),
                        "new_column_active": bool(a_next[-1] > INACTIVE), "alpha_end": a_end, "alpha_next": a_next})
    if not per_run:
        return Artefact(fid, title, "partial", thesis=thesis, markdown="No run has both a generation and a refinement iteration.")
    first = min(per_run, key=lambda r: r["seed"])
    source = common.data_label(recs)
    stand_in = bool(recs["data_stand_in"].map(lambda v: v is True or v == 1).any()) if "data_stand_in" in recs else False
    data_set = ", ".join(sorted(set(recs["data_set"].astype(str))))
    budget = common.budget_of(recs)
    name = f"{data_set}" + (" (STAND-IN for MNIST)" if stand_in else "")
    files = _plot(ctx, fid.lower().replace(" ", "_").replace(".", "_"), first["alpha_end"], first["alpha_next"],
                  f"{fid}: learner weights, {name}, {source}, seed {first['seed']}", f"{ctx.profile}: {budget}")
    df = pd.DataFrame(per_run)
    gen_cols = df["columns"] - 1
    md = [f"Seed {first['seed']} is drawn; the blue bars are the columns of the generation phase (initial learner "
          f"first), orange the refinement learner added next. Data: {name}; source {source}."]
    if stand_in:
        md.append(f"**Stand-in:** the thesis used MNIST, which was not found; the figure uses {data_set} instead.")
    md.append(f"Over {len(df)} run(s): {df['generation_iters'].mean():.1f} generation iterations; generated learners "
              f"inactive one iteration later: {df['generated_inactive_next'].sum()} of {int(gen_cols.sum())} "
              f"(mean per run {df['generated_inactive_next'].mean():.1f} of {gen_cols.mean():.1f}); the new refinement "
              f"column is active in {int(df['new_column_active'].sum())}/{len(df)} runs.")
    csv = df.assign(alpha_end=df["alpha_end"].astype(str), alpha_next=df["alpha_next"].astype(str)).to_dict("records")
    files += common.write_rows_csv(ctx, fid.lower().replace(" ", "_").replace(".", "_"), csv)
    ours = (f"{df['generated_inactive_next'].mean():.1f} of {gen_cols.mean():.1f} generated learners inactive next; "
            f"{df['generation_iters'].mean():.1f} generation iterations")
    share = (df["generated_inactive_next"] / gen_cols.where(gen_cols > 0)).dropna()
    quote = common.quote(ctx, fid, 0)
    if claim_n_inactive is None:
        # "In the best case, the generated columns remain active": a case that can happen, not a rule; the
        # claim holds when some run shows it (all generated learners active one iteration later)
        verdict = best_case(share.to_list(), ctx.profile, quote)
    else:
        # "four out of six ... have zero weight in the next phase": most of them drop out
        verdict = V.directional(V.one_sample(share.to_list(), "share of generated learners inactive next − 0.5",
                                             reference=0.5), +1, "most generated learners get weight 0 next",
                                profile=ctx.profile, note=f"thesis: {claim_n_inactive} of 6", quote=quote)
    return Artefact(fid, title, status, files=files, thesis=thesis, ours=ours, budget=budget,
                    markdown="\n\n".join(md + [f"- {verdict}"]), claims=[verdict])


def best_case(shares: list[float], profile: str, quote: str) -> V.Verdict:
    """Fig 6.1's claim, "in the best case, the generated columns remain active" (line 2898): that the
    case occurs, as Figure 6.1 shows it once (Fig 6.2 being the other case). Supported when at least one
    run keeps every generated learner active one iteration later; otherwise not resolved (not seen in
    n runs: the best case may be rarer). The share inactive over runs is shown with its interval."""
    claim = "the generated learners can all stay active in the next iteration (the best case)"
    if not shares:
        return V.not_testable(claim, "no runs", profile=profile, quote=quote)
    e = V.one_sample(shares, "share of generated learners inactive next")
    seen = sum(1 for x in shares if x == 0)
    label = V.SUPPORTED if seen else V.NOT_RESOLVED
    return V.Verdict(label, claim, (e,), f"every generated learner active next in {seen} of {len(shares)} runs",
                     profile, quote)


def build(ctx: ReportContext) -> list[Artefact]:
    return [
        _build_one(ctx, "Fig 6.1", "gen_stop", "dda_rel", "Learner weights across the end of the generation phase (CIFAR-10)",
                   "2 generation iterations; all generated learners stay active"),
        _build_one(ctx, "Fig 6.2", "gen_mnist", "dda_gen6", "Learner weights across the end of six generation iterations (MNIST-like)",
                   "4 of 6 generated learners get weight 0 next", claim_n_inactive=4),
    ]
