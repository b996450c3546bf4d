"""Ablations the thesis did not run: C-DSAC with its numerical (grid) loss and with automatic α,
against C-DSAC with the closed-form loss and fixed α from the matrix experiment."""

from __future__ import annotations

import numpy as np
import pandas as pd

from harness import plotting
from harness import verdicts as V
from harness.report import Artefact, ReportContext
from reproductions.ch3 import claims, common, curves

ALGOS = ["cdsac", "cdsac_grid", "cdsac_auto"]


def build(ctx: ReportContext) -> Artefact:
    import matplotlib.pyplot as plt

    title = "Ablations: grid vs closed-form Cramér loss, automatic vs fixed α"
    abl = common.curves(ctx, "ablations")
    if abl.empty:
        return Artefact("ablations", title, "not run", thesis="(not in the thesis)")
    base = common.curves(ctx)
    envs = [e for e in common.env_order(ctx) if e in set(abl["env"])]
    base = base[(base["algorithm"] == "cdsac") & base["env"].isin(envs)] if not base.empty else base
    cur = pd.concat([c for c in (abl, base) if not c.empty], ignore_index=True)
    budget = common.budget_of(ctx, common.records(ctx, "ablations"))
    plotting.style()
    ncol = min(3, len(envs))
    nrow = int(np.ceil(len(envs) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.0 * nrow), squeeze=False)
    for ax, env in zip(axes.flat, envs):
        curves.draw(ax, cur, env, ctx, ALGOS)
        ax.legend(loc="upper left")
    for ax in list(axes.flat)[len(envs):]:
        ax.axis("off")
    plotting.budget_note(axes.flat[0], f"{ctx.profile}: {budget}")
    files = plotting.save(fig, ctx.figures_dir / "ablations")
    rows = ["| env | " + " | ".join(common.label(ctx, a) for a in ALGOS) + " |", "|---|" + "---|" * len(ALGOS)]
    for env in envs:
        cells = []
        for a in ALGOS:
            st = curves.final_stats(cur, a, env)
            cells.append(f"{st[0]:.0f} ± {st[1]:.0f} (n={st[2]})" if st else "—")
        rows.append(f"| {env} | " + " | ".join(cells) + " |")
    md = "Final evaluation return, mean ± std over runs.\n\n" + "\n".join(rows) + "\n\n" + _differences(ctx, cur, envs)
    return Artefact("ablations", title, "generated", files=files, thesis="(not in the thesis)",
                    ours=f"{len(envs)} task(s)", budget=budget, markdown=md)


def _differences(ctx: ReportContext, cur: pd.DataFrame, envs: list[str]) -> str:
    """Each ablation against C-DSAC (closed loss, fixed α) by the two numbers of the claims section."""
    runs = claims.per_run(cur)
    rows = ["| env | variant | metric | variant value | C-DSAC value | difference, 95 % Student-t CI | reading |",
            "|---|---|---|---|---|---|---|"]
    for env in envs:
        for a in ALGOS[1:]:
            for metric, name in (("final", f"final (mean of last {claims.LAST_EVALS} evaluations)"),
                                 ("speed", "learning speed (mean over evaluations)")):
                e = claims.compare(runs, a, "cdsac", env, metric, ctx)
                if e is None:
                    continue
                va = claims.per_seed(runs, a, env, metric)
                vb = claims.per_seed(runs, "cdsac", env, metric)
                if e.n_min < V.MIN_RUNS:
                    reading = f"no ordering (fewer than {V.MIN_RUNS} seeds a side)"
                elif not (e.low > 0 or e.high < 0):  # contains 0, or no interval (identical runs)
                    reading = "no difference resolved"
                else:
                    reading = f"{common.label(ctx, a if e.low > 0 else 'cdsac')} ahead"
                rows.append(f"| {env} | {common.label(ctx, a)} | {name} | {np.mean(list(va.values())):.0f} (n={len(va)}) | "
                            f"{np.mean(list(vb.values())):.0f} (n={len(vb)}) | {e.estimate:+.0f} [{e.low:+.0f}, {e.high:+.0f}] | "
                            f"{reading} |")
    if len(rows) == 2:
        return ""
    return ("Each variant against C-DSAC (closed-form loss, fixed α), with the same test as the claims "
            "section below; an ordering is read only when the interval excludes 0 and both sides have at "
            f"least {V.MIN_RUNS} seeds.\n\n" + "\n".join(rows))
