"""rliable aggregates over tasks and seeds: IQM, mean, median, optimality gap with 95 % stratified
bootstrap intervals; probability of improvement; performance profiles; sample-efficiency curves.

Scores are normalised per task as (score − random) / (thesis − random) with the references in
``config.yaml`` (``normalisation``): 0 is the uniform random policy, 1 the thesis's best C-DSAC model
(Table 3.3). Bootstrap: ``REPS`` repetitions, ``SEED`` as random state, so the report is stable.
"""

from __future__ import annotations

import numpy as np

from harness import aggregate, plotting
from harness.records import write_csv_atomic
from harness.report import Artefact, ReportContext
from reproductions.ch3 import common

REPS = 2000  # bootstrap repetitions (quick and full profiles)
SMOKE_REPS = 200  # the smoke profile checks the pipeline, not the intervals
SEED = 0
METRIC = "final_eval_return"
# Pairs for the probability of improvement, where both algorithms were run.
PAIRS = [("cdsac", "sac"), ("cdsac", "tqc"), ("sac", "td3"), ("sac", "ddpg"), ("sac", "ppo"), ("td3", "ddpg")]


def build(ctx: ReportContext) -> Artefact:
    import matplotlib.pyplot as plt

    plotting.style()
    reps = SMOKE_REPS if ctx.profile == "smoke" else REPS
    recs = common.records(ctx)
    budget = common.budget_of(ctx, recs)
    done = recs[recs["state"] == "complete"] if not recs.empty else recs
    if done.empty:
        return Artefact("rliable", "Aggregate over tasks: IQM, P(improvement), profiles, sample efficiency", "not run", budget=budget)
    low, high = common.references(ctx)
    envs = [e for e in common.env_order(ctx) if e in set(done["env"])]
    algos = [a for a in common.algo_order(ctx) if a in set(done["algorithm"])]
    scores = aggregate.score_matrices(done, METRIC, algos, envs, low, high)
    if not scores:
        return Artefact("rliable", "Aggregate over tasks", "not run", budget=budget,
                        markdown="No algorithm has a complete record on every task yet.")
    point, ci, names = aggregate.aggregate_intervals(scores, reps=reps, seed=SEED)
    rows = []
    for algo in scores:
        row = {"algorithm": algo, "runs": scores[algo].shape[0], "tasks": scores[algo].shape[1]}
        for i, n in enumerate(names):
            row[n] = point[algo][i]
            row[f"{n} lo"] = ci[algo][0, i]
            row[f"{n} hi"] = ci[algo][1, i]
        rows.append(row)
    table_csv = ctx.tables_dir / "rliable_aggregates.csv"
    write_csv_atomic(table_csv, rows)

    pairs = [(x, y) for x, y in PAIRS if x in scores and y in scores]
    poi_point, poi_ci = aggregate.probability_of_improvement(scores, pairs, reps=reps, seed=SEED)
    taus = np.linspace(-0.1, 1.5, 33)
    prof_point, prof_ci = aggregate.performance_profiles(scores, taus, reps=reps, seed=SEED)
    steps, se_point, se_ci = aggregate.sample_efficiency(common.curves(ctx), list(scores), envs, low, high,
                                                         reps=reps, seed=SEED)

    fig, axes = plt.subplots(1, 4, figsize=(16, 3.4))
    for i, n in enumerate(names):
        ax = axes[i]
        for j, algo in enumerate(scores):
            lo, hi = ci[algo][:, i]
            ax.barh(j, hi - lo, left=lo, height=0.6, color=plotting.color(algo), alpha=0.75)
            ax.plot([point[algo][i]] * 2, [j - 0.3, j + 0.3], color="k", lw=1.2)
        ax.set_yticks(range(len(scores)), [common.label(ctx, a) for a in scores] if i == 0 else [""] * len(scores))
        ax.set_title(n)
        ax.set_xlabel("normalised score")
    plotting.budget_note(axes[-1], f"{ctx.profile}: {budget}; {reps} bootstrap reps")
    agg_files = plotting.save(fig, ctx.figures_dir / "rliable_aggregates")

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.4))
    ax = axes[0]
    for algo in scores:
        ax.plot(taus, prof_point[algo], color=plotting.color(algo), label=common.label(ctx, algo))
        ax.fill_between(taus, prof_ci[algo][0], prof_ci[algo][1], color=plotting.color(algo), alpha=0.2, lw=0)
    ax.set_xlabel("normalised score τ")
    ax.set_ylabel("fraction of runs with score > τ")
    ax.set_title("Performance profiles")
    ax.legend()
    ax = axes[1]
    for k, (x, y) in enumerate(pairs):
        key = f"{x},{y}"
        lo, hi = poi_ci[key]
        ax.barh(k, hi - lo, left=lo, height=0.6, color=plotting.color(x), alpha=0.75)
        ax.plot([poi_point[key]] * 2, [k - 0.3, k + 0.3], color="k", lw=1.2)
    ax.axvline(0.5, color="0.5", ls="--", lw=0.8)
    ax.set_yticks(range(len(pairs)), [f"P({common.label(ctx, x)} > {common.label(ctx, y)})" for x, y in pairs])
    ax.set_xlim(0, 1)
    ax.set_title("Probability of improvement")
    ax = axes[2]
    for algo in se_point:
        ax.plot(steps, se_point[algo], color=plotting.color(algo), label=common.label(ctx, algo))
        ax.fill_between(steps, se_ci[algo][0], se_ci[algo][1], color=plotting.color(algo), alpha=0.2, lw=0)
    ax.set_xlabel("env steps")
    ax.set_ylabel("IQM normalised score")
    ax.set_title("Sample efficiency")
    plotting.budget_note(ax, f"{ctx.profile}: {budget}")
    more_files = plotting.save(fig, ctx.figures_dir / "rliable_profiles")

    lines = ["Normalised score = (score − random) / (thesis − random) per task; "
             f"metric `{METRIC}` (last evaluation); {reps} stratified-bootstrap repetitions, random state {SEED}.", "",
             "| algorithm | runs × tasks | IQM [95 % CI] | mean [95 % CI] | median | optimality gap |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {common.label(ctx, r['algorithm'])} | {r['runs']} × {r['tasks']} | {r['IQM']:.3f} [{r['IQM lo']:.3f}, {r['IQM hi']:.3f}] | "
                     f"{r['Mean']:.3f} [{r['Mean lo']:.3f}, {r['Mean hi']:.3f}] | {r['Median']:.3f} | {r['Optimality Gap']:.3f} |")
    if pairs:
        lines += ["", "| comparison | P(X > Y) [95 % CI] |", "|---|---|"]
        for x, y in pairs:
            key = f"{x},{y}"
            lines.append(f"| {common.label(ctx, x)} vs {common.label(ctx, y)} | {poi_point[key]:.2f} [{poi_ci[key][0]:.2f}, {poi_ci[key][1]:.2f}] |")
    if any(s.shape[0] < 3 for s in scores.values()):
        lines += ["", "Fewer than 3 runs per task: the intervals are bootstrap artefacts, not uncertainty estimates."]
    return Artefact("rliable", "Aggregate over tasks: IQM, P(improvement), profiles, sample efficiency",
                    "generated", files=agg_files + more_files + [table_csv], thesis="(not in the thesis)",
                    ours=", ".join(f"{common.label(ctx, a)} IQM {point[a][1]:.2f}" for a in scores), budget=budget,
                    markdown="\n".join(lines))
