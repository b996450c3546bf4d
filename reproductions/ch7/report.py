"""Chapter 7 report, from records only: Latent Space Boosting against its baselines.

The chapter reports no numbers (lines 3226-3232), so the ids are its statements: Algorithm 7.1
(accuracy per added learner), the efficiency of section 7.1 (accuracy against parameter count of
every model), the diversity term of (7.3) (with and without it) and the verdict of section 7.4.
Figure 7.1 is a schematic of the architecture, which ``agents/ensembles/lsb/`` implements; it
has no data to reproduce.
"""

from __future__ import annotations

import pandas as pd

from harness.report import Artefact, ReportContext, drawn_by
from reproductions.ch7 import alg_7_1, common, sec_7_4

GLANCE = ("a slight reduction in generalisation loss",)  # shown in the README
HEADLINE = "Sec 7.4 accuracy per parameter"  # drawn under the report's Answers
IDS = ("Alg 7.1", "Sec 7.4 accuracy per parameter", "Sec 7.4 diversity", "Sec 7.4 verdict")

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
- **Verdicts** are computed from the records by `reproductions/ch7/verdicts.py` with the harness's rules
  (`harness/verdicts.py`): test-accuracy differences over runs paired by seed with a 95 % Student-t interval;
  fewer than 3 runs an arm is "not resolved", "at this budget" marks a reduced profile, and the smoke budget is
  "not testable at this budget".
"""


def _data_notes(runs: pd.DataFrame, profile: str) -> str:
    if runs.empty:
        return ""
    lines = common.data_notes(runs)
    if profile != "full":
        lines.append(f"- **Reduced data and training ({profile} profile):** {common.budget(runs)}; the full profile uses "
                     "every image of each data set, 30 epochs per learner and up to 12 learners.")
    return "\n".join(lines)


def build(ctx: ReportContext) -> tuple[list[Artefact], str]:
    arts = drawn_by(alg_7_1, alg_7_1.build(ctx)) + drawn_by(sec_7_4, sec_7_4.build(ctx))
    missing = [fid for fid in IDS if fid not in {a.id for a in arts}]
    if missing:
        raise RuntimeError(f"chapter 7 report lacks {missing}")
    return arts, BASE_NOTES.rstrip() + "\n" + _data_notes(common.runs(ctx), ctx.profile)
