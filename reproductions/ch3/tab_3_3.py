"""Table 3.3: the best model of each run re-evaluated over ``final_eval_episodes`` episodes (100 in the thesis)."""

from __future__ import annotations

from harness.records import write_csv_atomic
from harness.report import Artefact, ReportContext
from reproductions.ch3 import common


def build(ctx: ReportContext) -> Artefact:
    recs = common.records(ctx)
    ref = (ctx.reference.get("Tab 3.3") or {}).get("values", {})
    budget = common.budget_of(ctx, recs)
    done = recs[(recs["state"] == "complete")] if not recs.empty else recs
    col = "best_model_eval_mean"
    rows, csv_rows = [], []
    algos = [a for a in common.algo_order(ctx) if not done.empty and a in set(done["algorithm"])]
    for env in common.env_order(ctx):
        thesis = ref.get(env, {})
        t = thesis.get("target")
        cells = [env, f"{t[0]} ± {t[1]}" if t else "—"]
        online = thesis.get("online")
        cells[1] += f" (online {online[0]} ± {online[1]})" if online else ""
        for algo in algos:
            sub = done[(done["env"] == env) & (done["algorithm"] == algo)] if col in done else done.iloc[0:0]
            sub = sub.dropna(subset=[col]) if col in sub else sub
            if sub.empty:
                cells.append("—")
                continue
            m, s, n = sub[col].mean(), sub[col].std() if len(sub) > 1 else 0.0, len(sub)
            eps = int(sub["best_model_eval_episodes"].iloc[0]) if "best_model_eval_episodes" in sub else 0
            cells.append(f"{m:.0f} ± {s:.0f} (n={n}, {eps} ep.)")
            diff = f"{m - t[0]:+.0f}" if t and algo == "cdsac" else ""
            csv_rows.append({"env": env, "algorithm": algo, "mean_over_runs": m, "std_over_runs": s, "runs": n,
                             "episodes": eps, "thesis_cdsac_target": t[0] if t else None, "diff_vs_thesis": diff})
        rows.append(cells)
    header = ["env", "thesis (C-DSAC, 100 ep.)"] + [common.label(ctx, a) for a in algos]
    md = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + ["| " + " | ".join(r) + " |" for r in rows]
    note = ("Each cell: mean ± std over runs of the best model's (highest periodic evaluation) mean return, "
            "re-evaluated on fresh episodes. The thesis reports one number per task for C-DSAC (its 'Target' "
            "and 'Online' labels are not explained; we read them as the target and online critic networks' checkpoints).")
    files = []
    if csv_rows:
        path = ctx.tables_dir / "tab_3_3.csv"
        write_csv_atomic(path, csv_rows)
        files.append(path)
    has_cdsac = "cdsac" in algos
    status = "generated" if has_cdsac and ctx.profile == "full" else ("partial" if csv_rows else "not run")
    return Artefact("Tab 3.3", "Best model per run, re-evaluated (100 episodes in the thesis)", status, files=files,
                    thesis="C-DSAC: Hopper 3352, Ant 4375, Humanoid 5715, HalfCheetah 9124, Walker 4808",
                    ours="see table" if csv_rows else "—", budget=budget,
                    markdown=note + "\n\n" + "\n".join(md) + ("" if has_cdsac else "\n\nC-DSAC was not part of this run's records."))
