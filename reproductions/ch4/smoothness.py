"""Smoothness of RL-IK against joint-level control (Section 4.3, advantage 2): joint-space path length
and jerk of the trained policies' evaluation episodes.

The environments measure every episode from the simulator's arm joint positions sampled at a fixed
rate (:class:`envs.panda.pick_place.JointSmoothness`): path length, mean squared jerk (third finite
difference) and the log10 dimensionless jerk, which divides out the movement's duration and amplitude.
Two sampling rates are reported, because they answer different questions:

* 240 Hz (every physics step): the motion as simulated, including how the position servo follows each
  new target. In the joint env the target jumps every 50 ms and the servo snaps to it; RL-IK moves its
  target at every physics step along the LM iterates at a bounded joint speed.
* 20 Hz (the joint env's control rate): the sequence of commanded configurations, closer to the
  "planned" trajectory; it does not see the servo's snaps between two commands.

The thesis attributes RL-IK's smoothness to "joint updates that align with consistent spatial
directions dictated by the LMA solver"; at 240 Hz part of any difference is the low-level controller.
Values are each run's last :data:`~reproductions.ch4.common.WINDOW` evaluations, mean over seeds.
"""

from __future__ import annotations

import numpy as np

from harness import plotting
from harness.records import write_csv_atomic
from harness.report import Artefact, ReportContext
from reproductions.ch4 import common

ID = "Smoothness"
TITLE = "Joint-space path length and jerk: RL-IK against joint control (Sec. 4.3)"
MARKDOWN = """
Every evaluation episode is measured from the simulator's arm joint positions, sampled at a fixed rate from the
reset on (`envs/panda/pick_place.py: JointSmoothness`): the joint-space path length Σ‖q_k − q_(k−1)‖, the mean
squared jerk (third finite difference over dt³) and the log10 dimensionless jerk log10(T⁵/L² ∫‖q‴‖² dt), which
divides out the movement's duration T and path length L (lower is smoother). Two sampling rates, because they
answer different questions: **240 Hz** (every physics step) is the motion as simulated, including how the
position servo follows each new target (in the joint env the target jumps every 50 ms and the servo snaps to it;
RL-IK moves its target at every physics step along the LM iterates at a bounded joint speed); **20 Hz** (the
joint env's control rate) is the sequence of commanded configurations, closer to the planned path, blind to the
servo's snaps between two commands. The thesis attributes the smoothness to "joint updates that align with
consistent spatial directions dictated by the LMA solver"; at 240 Hz part of any difference is the low-level
controller. Values: each run's last evaluations (mean of 3), mean over seeds; the verdict reads the
dimensionless jerk at both rates: supported when both resolve smoother, "mixed" when they resolve in opposite
directions, not resolved otherwise.
"""
PANELS = ("eval_joint_log_dimensionless_jerk", "eval_joint_log_dimensionless_jerk_20hz", "eval_joint_path_length")


def build(ctx: ReportContext) -> Artefact:
    plotting.style()
    cur = common.curves(ctx)
    recs = common.records(ctx)
    pairs = list(common.figure_pairs(ctx).values())
    exps = [e for p in pairs for e in p]
    budget = common.budget_of(recs, exps)
    ref = ctx.reference.get(ID) or {}
    present = [e for e in exps if not cur.empty and e in set(cur["experiment"])]
    if not present:
        return Artefact(ID, TITLE, "not run", thesis=ref.get("short", ""), budget=budget,
                        markdown="No records of the joint-control or RL-IK experiments at this profile.")
    import matplotlib.pyplot as plt

    labels = {e: common.experiment_label(ctx, e) for e in exps}
    rows = []
    for exp in present:
        per_metric = {m: common.values_at(cur, exp, m) for m in common.SMOOTHNESS_METRICS}
        for seed in sorted({s for v in per_metric.values() for s in v}):
            rows.append({"variant": labels[exp], "experiment": exp, "seed": seed,
                         **{m.removeprefix("eval_"): per_metric[m].get(seed) for m in common.SMOOTHNESS_METRICS}})
    quote = " ".join(f"“{s['text'].strip()}”" for s in ref.get("statements", [])) + f" (line {ref.get('lines', '')})"
    verdicts = [common.verdict_smoothness(cur, j, i, (labels[j], labels[i]), profile=ctx.profile, quote=quote)
                for j, i in pairs if j in present or i in present]

    fig, axes = plt.subplots(1, len(PANELS), figsize=(3.2 * len(PANELS), 3.2))
    order = [e for e in exps if e in present]
    for ax, metric in zip(axes, PANELS):
        for k, exp in enumerate(order):
            vals = [r[metric.removeprefix("eval_")] for r in rows if r["experiment"] == exp and r[metric.removeprefix("eval_")] is not None]
            if not vals:
                continue
            ax.scatter(np.full(len(vals), k) + np.linspace(-0.08, 0.08, len(vals)), vals, color=common.color(exp), s=14, zorder=3)
            ax.hlines(np.mean(vals), k - 0.25, k + 0.25, color=common.color(exp), lw=2)
        ax.set_xticks(range(len(order)), [labels[e] for e in order], fontsize=7, rotation=20)
        ax.set_title(common.SMOOTHNESS_METRICS[metric], fontsize=8)
    axes[0].set_ylabel("lower = smoother")
    fig.suptitle("Smoothness of the trained policies' evaluation episodes: dots per seed, bar = mean", fontsize=9)
    plotting.budget_note(axes[-1], common.budget_label(ctx.profile, budget, 45))
    files = plotting.save(fig, ctx.figures_dir / "smoothness")
    table = ctx.tables_dir / "smoothness.csv"
    if rows:
        write_csv_atomic(table, rows)
        files.append(table)

    header = ["variant", "seeds"] + list(common.SMOOTHNESS_METRICS.values())
    md_rows = []
    for exp in order:
        sub = [r for r in rows if r["experiment"] == exp]
        cells = [labels[exp], str(len(sub))]
        for m in common.SMOOTHNESS_METRICS:
            v = [r[m.removeprefix("eval_")] for r in sub if r[m.removeprefix("eval_")] is not None]
            nd = 0 if "mean_sq" in m else 2
            cells.append(f"{np.mean(v):.{nd}{'e' if 'mean_sq' in m else 'f'}}" if v else "—")
        md_rows.append(cells)
    md = [MARKDOWN.strip(), "",
          "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    md += ["| " + " | ".join(r) + " |" for r in md_rows]
    md += [""] + [f"- {v.line()}" for v in verdicts]
    md += ["", "A policy that barely moves has a short path and little jerk; the dimensionless jerk is the measure the verdict "
           "uses because it does not reward that. The verdict reads it at 240 Hz (the simulation) and at 20 Hz (the commanded "
           "path); where the two resolve in opposite directions it is \"mixed\": the difference then lies in the low-level "
           "control rather than in the planned path."]
    md += ["", f"Thesis (line {ref.get('lines', '')}): " + " ".join(f"“{s['text'].strip()}”" for s in ref.get("statements", []))]
    ours = "; ".join(f"{v.claim}: " + "; ".join(f"{e.name} {e.estimate:+.2f}" for e in v.effects) for v in verdicts)
    incomplete = common.unfinished(recs, exps)
    status = "generated" if len(present) == len(exps) and not incomplete else "partial"
    return Artefact(ID, TITLE, status, files=files, thesis=ref.get("short", ""), ours=ours, budget=budget,
                    claims=verdicts, markdown="\n".join(md))
