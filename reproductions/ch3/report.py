"""Chapter 3 report: every table and figure id of the chapter, from records only."""

from __future__ import annotations

from harness.report import Artefact, ReportContext
from reproductions.ch3 import fig_3_3, fig_3_4, rliable_aggregate, tab_3_1_3_2, tab_3_3

NOTES = """
- **Profiles.** `smoke` checks the pipeline (hundreds of steps); `quick` is a reduced budget sized for
  two hours on 2 cores; `full` is the thesis's protocol (1M steps, 5 seeds, evaluation every 1000 steps).
  Every figure carries its budget in a corner label.
- **Learning curves** show the deterministic (mean-action) policy's return on a separately seeded
  evaluation env; shaded bands are ± 1 standard deviation over seeds, as in the thesis.
- **Normalised scores** (rliable): 0 = uniform random policy, 1 = the thesis's best C-DSAC model on that
  task (Table 3.3). IQM is the mean of the middle 50 % of runs × tasks; intervals are 95 % stratified
  bootstrap intervals. With fewer than about 5 runs per task the intervals are not trustworthy.
- **Table 3.3** re-evaluates each run's best model (the periodic evaluation with the highest mean) on fresh
  episodes; under reduced budgets it is a snapshot of early training.
- **Failed jobs** are listed with their error; a diverged run is a result, not a gap.
"""


def build(ctx: ReportContext) -> list[Artefact]:
    arts: list[Artefact] = []
    arts += tab_3_1_3_2.build(ctx)
    arts.append(fig_3_3.build(ctx))
    arts.append(fig_3_4.build(ctx))
    arts.append(tab_3_3.build(ctx))
    arts.append(rliable_aggregate.build(ctx))
    return arts
