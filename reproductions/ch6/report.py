"""Chapter 6 report: every table and figure id of the chapter (Tables 6.1-6.10, Figures
6.1-6.4), from records only."""

from __future__ import annotations

from harness.report import Artefact, ReportContext, drawn_by
from reproductions.ch6 import (
    common,
    fig_6_1_6_2,
    fig_6_3_6_4,
    tab_6_1,
    tab_6_2_6_3_6_4,
    tab_6_5,
    tab_6_6_6_7,
    tab_6_8_6_9_6_10,
    why_degenerate,
)

IDS = ("Tab 6.1", "Tab 6.2", "Tab 6.3", "Tab 6.4", "Tab 6.5", "Tab 6.6", "Tab 6.7", "Tab 6.8", "Tab 6.9", "Tab 6.10",
       "Fig 6.1", "Fig 6.2", "Fig 6.3", "Fig 6.4")

GLANCE = ("NL below LL on Experiment B", "NL keeps improving")  # shown in the README
HEADLINE = "Fig 6.4"  # drawn under the report's Answers: NL against LL over 30 refinement iterations

BASE_NOTES = """
- **Profiles.** `smoke` checks the pipeline (a few hundred images, one to three iterations); `quick`
  uses class-stratified subsets of 2,000 training and 1,000 validation images per problem (the thesis:
  10,000 and 2,000) and fewer runs than the thesis (its tables state 20, 10, 10, 10, 5, 5 runs), sized
  for about two hours on 2 cores; `full` is the thesis's data and run counts. Misclassified counts
  are printed with their share of the set, so that thesis and this run compare as percentages.
- **Counts are means ± standard deviation over runs**, as in the thesis; `n=` is the number of runs.
  The "budget" column states what the records hold (images, runs), not what was planned.
- **Master problem.** (6.6) is solved with HiGHS (dual simplex); its duals u are vertices with entries
  0 or λ = 1/(ν|T|), so the active set R (6.9) has about ν|T| points. An interior-point solver
  (Clarabel) returns a strictly interior u in which almost every point is positive: `tests/test_master.py`
  shows it, and the active-set rule u_j > 10⁻³·λ is what makes R robust to the solver.
- **Times** are the DDA loop on one CPU thread of this machine (PyTorch CPU), data loading excluded; the
  thesis's are TensorFlow 2.3 with GUROBI on an i7-1165G7. Compare ratios, not seconds.
- **Verdicts** are computed from the records by `reproductions/ch6/verdicts.py` with the harness's rules
  (`harness/verdicts.py`): runs paired by seed, the effect (a mean difference) with a 95 % Student-t
  interval; "supported" needs the interval to exclude 0 in the claimed direction, fewer than 3 runs an arm
  is "not resolved", "at this budget" marks every verdict of a reduced profile. A correlation over the
  refinement iterations (Figs 6.3/6.4) is averaged over runs in Fisher's z (atanh ρ, each run's |ρ|
  clipped to 0.95) and its interval mapped back, so it stays in (−1, +1); the plain mean of ρ gave
  intervals that missed their 95 % by simulation.
- **Baselines the thesis lacks** (LPBoost and bagging with the same learners; one CNN with about the
  parameters of 12 learners) are printed beside Tables 6.3, 6.4, 6.6 and 6.7.
- **Degenerate learners** (scores nearly constant over T, or almost all of T in one class) never enter
  the master problem: they are refitted with a new seed up to twice, then the phase ends; each record
  lists every learner fitted (`learners` in `summary.json`: its errors on its fit set, on T and on the
  validation set, its output spread, its α, whether it was rejected). See "Why refinement learners
  degenerate" below.
"""



def _data_notes(ctx: ReportContext) -> str:
    recs = common.records(ctx)
    if recs.empty:
        return ""
    lines = common.data_notes(recs, stand_in_where="in Figure 6.2")
    sizes = sorted({(int(a), int(b)) for a, b in zip(recs["n_train"], recs["n_val"]) if a == a})
    if sizes and any(s != common.THESIS_SIZES for s in sizes):
        lines.append("- **Reduced data:** " + ", ".join(f"{a}/{b}" for a, b in sizes)
                     + f" training/validation images per problem (the thesis: {common.THESIS_SIZES[0]}/{common.THESIS_SIZES[1]}).")
    return "\n".join(lines)


def build(ctx: ReportContext) -> tuple[list[Artefact], str]:
    arts: list[Artefact] = []
    for script in (tab_6_1, tab_6_2_6_3_6_4, tab_6_5, tab_6_6_6_7, tab_6_8_6_9_6_10, fig_6_1_6_2, fig_6_3_6_4):
        arts += drawn_by(script, script.build(ctx))
    order = {fid: i for i, fid in enumerate(IDS)}
    arts.sort(key=lambda a: order.get(a.id, len(IDS)))
    missing = [fid for fid in IDS if fid not in {a.id for a in arts}]
    if missing:  # a script that forgot an id must not make it vanish from the report
        raise RuntimeError(f"chapter 6 report lacks {missing}")
    return arts, BASE_NOTES.rstrip() + "\n" + _data_notes(ctx) + why_degenerate.section(ctx)
