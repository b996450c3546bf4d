"""Chapter 3 report: every table and figure id of the chapter, from records only."""

from __future__ import annotations

from pathlib import Path

import agents.cdsac.losses
from harness import plotting
from harness.report import Artefact, ReportContext, computed_once, drawn_by
from reproductions.ch3 import (
    ablations,
    claims,
    fig_3_1_3_2,
    fig_3_3,
    fig_3_4,
    fig_3_5,
    overestimation_fig,
    peers,
    psi,
    rliable_aggregate,
    tab_2_1_2_2_fig_2_2_2_3,
    tab_3_1_3_2,
    tab_3_3,
)

GLANCE = ("Humanoid:", "Hopper:")  # the claims the README shows at a glance
HEADLINE = "Fig 3.4"  # drawn under the report's Answers: the learning curves behind most claims

NOTES = """
- **Profiles.** `smoke` checks the pipeline (hundreds of steps); `quick` is a reduced budget (50k steps,
  3 seeds); `medium` decides the Hopper and Humanoid claims at 300k steps and 5 seeds; `full` is the thesis's
  protocol (1M steps, 5 seeds, evaluation every 1000 steps). What each costs: the README's profile table.
  Every figure carries its budget in a corner label.
- **Learning curves** show the deterministic (mean-action) policy's return on a separately seeded
  evaluation env; shaded bands are ± 1 standard deviation over seeds, as in the thesis.
- **Normalised scores** (rliable): 0 = uniform random policy, 1 = the thesis's best C-DSAC model on that
  task (Table 3.3). IQM is the mean of the middle 50 % of runs × tasks; intervals are 95 % stratified
  bootstrap intervals. With fewer than about 5 runs per task the intervals are not trustworthy.
- **Table 3.3** re-evaluates each run's best model (the periodic evaluation with the highest mean) on fresh
  episodes; under reduced budgets it is a snapshot of early training.
- **Failed jobs** are listed with their error; a diverged run is a result, not a gap.
- **Claims** gives each stated result of Section 3.5.2 (and Figure 3.5's, of 3.5.3) a verdict from the records: supported, contradicted,
  not resolved (the seeds' 95 % Student-t interval of the difference contains 0) or not testable at this budget (a claim about
  the end of 1M steps under a reduced budget). Under `quick`, only learning-speed claims can be tested, and only
  over the steps that were run.
- **Figures 3.1/3.2 and 2.2/2.3** need no records: they are computed when the report is built (exact
  derivatives; the GMM fits at the profile's iteration counts).
- **Peers** are published numbers of other implementations, with their sources and protocols, for context only.
"""


GMM_COINCIDE = 0.02  # largest CDF gap at which two curves of Figs 2.2/2.3 are drawn on top of each other


def _computed(ctx: ReportContext, ids_titles: list[tuple[str, str]], built: dict, budget: str) -> list[Artefact]:
    """Artefacts of a section that needs no records (the figures of the analysis and of Section 2.3.5.2).

    The section's text goes with the first id; each figure id takes the files whose name it gives."""
    arts = []
    for i, (art_id, title) in enumerate(ids_titles):
        stem = art_id.lower().replace(" ", "_").replace(".", "_")
        files = [Path(f) for f in built["files"] if Path(f).stem == stem]
        thesis = ctx.reference.get(art_id, {}).get("caption", "")
        arts.append(Artefact(art_id, title, "generated", files=files, thesis=thesis, budget=budget,
                             ours="see below" if i == 0 else f"see {ids_titles[0][0]}",
                             markdown=built["markdown"] if i == 0 else ""))
    return arts


def _lemma_figures(ctx: ReportContext) -> list[Artefact]:
    built = fig_3_1_3_2.build(ctx.figures_dir, ctx.profile)
    arts = _computed(ctx, [("Fig 3.1", "∂C/∂Q against σ: autograd through the Cramér loss and Lemma 3.8"),
                           ("Fig 3.2", "ΔΨ against σ for an overestimated target")], built, "exact (no training)")
    # the verdict comes from the numbers: the lemma's value against autograd's at a σ away from 1
    import numpy as np

    q, target = fig_3_1_3_2.TARGET_MEAN + 1.0, (fig_3_1_3_2.TARGET_MEAN, fig_3_1_3_2.TARGET_SIGMA)
    ratios = [fig_3_1_3_2.lemma_gradient(q, s, *target) / float(fig_3_1_3_2.true_gradient(q, np.array([s]), *target)[0])
              for s in (0.1, 10.0)]
    if all(abs(r - 1) < 1e-3 for r in ratios):
        arts[0].verdict = "Lemma 3.8 agrees with autograd"
    else:
        arts[0].verdict = (f"Lemma 3.8 contradicted: lemma/true = {ratios[0]:.3g} at σ = 0.1, {ratios[1]:.3g} at σ = 10; "
                           "the limits of Lemma 3.9 / Prop. 3.10 still hold")
    return arts


def _gmm(ctx: ReportContext) -> list[Artefact]:
    built = tab_2_1_2_2_fig_2_2_2_3.build(ctx.figures_dir, ctx.profile)
    budget = f"{ctx.profile}: {tab_2_1_2_2_fig_2_2_2_3.ITERATIONS[ctx.profile][0]} pre-fit + {tab_2_1_2_2_fig_2_2_2_3.ITERATIONS[ctx.profile][1]} fit iterations"
    arts = _computed(ctx, [("Tab 2.1", "GMM fits, simple network: configuration and fitted parameters"),
                           ("Tab 2.2", "GMM fits, complex network: configuration and fitted parameters"),
                           ("Fig 2.2", "GMM network inp → 10 → out fitted under the energy distance"),
                           ("Fig 2.3", "GMM network inp → 256 → 256 → out fitted under the energy distance")], built, budget)
    # The thesis: the small network's CDFs coincide with the targets', the large network's visibly do not.
    # Tested by the largest CDF gap sup|F_fit - F_target| of each of the 4 fits per network.
    gaps = {s.figure: [tab_2_1_2_2_fig_2_2_2_3.cdf_gap(s, r) for r in built["results"][s.table].values()] for s in tab_2_1_2_2_fig_2_2_2_3.SETTINGS}
    small, large = gaps["Fig 2.2"], gaps["Fig 2.3"]
    text = lambda g: ", ".join(f"{x:.3f}" for x in g)  # noqa: E731
    for art, g, coincide in ((arts[2], small, True), (arts[3], large, False)):
        art.ours = f"largest CDF gap per fit: {text(g)}"
        if ctx.profile == "smoke":
            art.verdict = "not testable at this budget"
            continue
        elif coincide:
            art.verdict = (f"supported: every fit within a CDF gap of {GMM_COINCIDE:.2f}" if max(g) <= GMM_COINCIDE
                           else "contradicted: a fit's CDF stays visibly off the target's")
        else:
            art.verdict = ("supported: the large network's fits stay visibly off the targets" if max(g) > GMM_COINCIDE
                           else "contradicted: the large network fits as closely as the small one")
        if ctx.profile != "full":  # the fits run the profile's iteration counts
            art.verdict = art.verdict.replace(":", " at this budget:", 1)
    arts[2].markdown = (f"**Test of the thesis's reading.** A fit counts as coinciding with its target when the largest gap "
                        f"between the two CDFs, sup|F_fit − F_target|, is at most {GMM_COINCIDE} (the width of a line in "
                        f"the CDF panels). Small network (Fig 2.2): {text(small)}; large network (Fig 2.3): {text(large)}.")
    return arts


def build(ctx: ReportContext) -> list[Artefact]:
    arts: list[Artefact] = []
    # computed, not read from records: stored with their inputs' fingerprint, so a redraw on another CPU keeps them
    here = Path(__file__)
    arts += drawn_by(tab_2_1_2_2_fig_2_2_2_3, computed_once(
        ctx, "gmm", [tab_2_1_2_2_fig_2_2_2_3, agents.cdsac.losses, plotting, here], lambda: _gmm(ctx)))
    arts += drawn_by(fig_3_1_3_2, computed_once(
        ctx, "lemma", [fig_3_1_3_2, agents.cdsac.losses, plotting, here], lambda: _lemma_figures(ctx)))
    for script in (tab_3_1_3_2, fig_3_3, fig_3_4, tab_3_3, rliable_aggregate, fig_3_5, ablations, overestimation_fig, psi,
                   claims, peers):
        arts += drawn_by(script, script.build(ctx))
    # Figure 3.5's verdict is the claims section's (one test, one wording)
    fig35 = next(a for a in arts if a.id == "Fig 3.5")
    claim35 = next((v for v in next(a for a in arts if a.id == claims.ID).claims if v.claim.startswith("Fig 3.5")), None)
    if claim35 is not None:
        fig35.verdict = claim35.cell()
    return arts
