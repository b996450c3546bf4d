"""Termination causes under the naive reward of Section 2.1.4.2 against the shaped reward of Section 4.4
(PPO-IK, same step budget): the thesis's "suicide" finding.

Every periodic evaluation counts how its deterministic episodes ended (``info["termination"]``: success,
collision, move time limit, cube dropped, move budget used up) and what a collision was with
(``info["collision_with"]``: table, wall, tray). The table gives the fractions in each run's last
:data:`~reproductions.ch4.common.WINDOW` evaluations (and its first ones, to show what was learnt),
averaged over seeds; the figure stacks them and follows, over training, the fraction of episodes the
agent ends early without success: a crash or a move that times out (both cost the collision penalty) or
a cube knocked off the table.
"""

from __future__ import annotations

import pandas as pd

from harness import plotting
from harness.records import write_csv_atomic
from harness.report import Artefact, ReportContext
from reproductions.ch4 import common

ID = "Terminations"
TITLE = "Termination causes: naive reward (Sec. 2.1.4.2) against shaped reward (Sec. 4.4), PPO-IK"
CAUSES = ("success", "collision", "time_limit", "cube_dropped", "move_limit", "None")
CAUSE_COLORS = {"success": "#2ca02c", "collision": "#d62728", "time_limit": "#ff7f0e", "cube_dropped": "#9467bd",
                "move_limit": "#7f7f7f", "None": "#c7c7c7"}


def tables(cur: pd.DataFrame, experiments: list[str]) -> list[dict]:
    rows = []
    for exp in experiments:
        for when, first in (("first evaluations", True), ("last evaluations", False)):
            t = common.termination_table(cur, exp, first=first)
            if not t:
                continue
            row = {"experiment": exp, "when": when, "seeds": int(cur[cur["experiment"] == exp]["seed"].nunique())}
            for c in CAUSES:
                row[c] = t.get(f"eval_termination={c}", 0.0)
            row["early_ends"] = t.get("early_end_rate", 0.0)
            for obj in ("wall", "table", "tray"):
                row[f"collision_with_{obj}"] = t.get(f"eval_collision_with={obj}", 0.0)
            row["cube_lifted"] = t.get("eval_cube_lifted")
            row["moves_per_episode"] = t.get("eval_ep_len_mean")
            row["return"] = t.get("eval_return_mean")
            rows.append(row)
    return rows


def build(ctx: ReportContext) -> Artefact:
    plotting.style()
    naive_exp, shaped_exp = common.reward_pair(ctx)
    exps = [naive_exp, shaped_exp]
    cur = common.curves(ctx)
    recs = common.records(ctx)
    budget = common.budget_of(recs, exps)
    ref = ctx.reference.get(ID) or {}
    present = [e for e in exps if not cur.empty and e in set(cur["experiment"])]
    if not present:
        return Artefact(ID, TITLE, "not run", thesis=ref.get("short", ""), budget=budget,
                        markdown=f"No records of `{naive_exp}` or `{shaped_exp}` at this profile.")
    import matplotlib.pyplot as plt

    labels = {e: common.experiment_label(ctx, e) for e in exps}
    rows = tables(cur, present)
    quote = " ".join(f"“{s['text'].strip()}”" for s in ref.get("statements", [])) + f" (lines {ref.get('lines', '')})"
    verdicts = common.verdict_terminations(cur, naive_exp, shaped_exp, profile=ctx.profile, quote=quote)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9.0, 3.4), gridspec_kw={"width_ratios": [1.1, 1]})
    short = {naive_exp: "naive", shaped_exp: "shaped"}
    bars = [(f"{short[r['experiment']]}\n{r['when'].split()[0]}", r) for r in rows]
    for i, (_, r) in enumerate(bars):
        bottom = 0.0
        for c in CAUSES:
            if r[c] > 0:
                ax1.bar(i, r[c], bottom=bottom, color=CAUSE_COLORS[c], label=common.TERMINATION_LABELS[c])
                bottom += r[c]
    handles, names = ax1.get_legend_handles_labels()
    uniq = dict(zip(names, handles))
    ax1.legend(uniq.values(), uniq.keys(), loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=7)
    ax1.set_xticks(range(len(bars)), [b[0] for b in bars], fontsize=7)
    ax1.set_ylabel("fraction of evaluation episodes")
    ax1.set_ylim(0, 1.02)
    ax1.set_title("how episodes end, PPO-IK (first / last evaluations)", fontsize=8)
    for exp in present:
        sub = cur[cur["experiment"] == exp]
        piv = sub.pivot_table(index="step", columns="seed", values="early_end_rate")
        m, s = piv.mean(axis=1), piv.std(axis=1).fillna(0.0)
        ax2.plot(piv.index, m, color=common.color(exp), label=f"{labels[exp]} ({piv.shape[1]})")
        ax2.fill_between(piv.index, m - s, m + s, color=common.color(exp), alpha=0.2, lw=0)
    ax2.set_xlabel("env steps (moves)")
    ax2.set_ylabel("fraction ended early")
    ax2.set_ylim(-0.05, 1.05)
    ax2.legend(loc="best")
    ax2.set_title("episodes ended early (crash, time-out, dropped cube)", fontsize=8)
    plotting.budget_note(ax2, common.budget_label(ctx.profile, budget))
    files = plotting.save(fig, ctx.figures_dir / "terminations")
    table = ctx.tables_dir / "terminations.csv"
    write_csv_atomic(table, rows)
    files.append(table)

    header = ["run", "when", "success", "collision", "time-out", "move budget", "dropped or cap", "wall", "table", "tray", "cube lifted",
              "moves/ep", "return"]
    md_rows = []
    for r in rows:
        other = r["cube_dropped"] + r["None"]
        md_rows.append([labels[r["experiment"]], r["when"], *(common.fmt(r[c]) for c in ("success", "collision", "time_limit", "move_limit")),
                        common.fmt(other), *(common.fmt(r[f"collision_with_{o}"]) for o in ("wall", "table", "tray")),
                        common.fmt(r["cube_lifted"]), common.fmt(r["moves_per_episode"], 1), common.fmt(r["return"])])
    md = ["Fractions of evaluation episodes by how they ended, and what collisions were with (as fractions of all episodes), "
          f"in each run's first and last {common.WINDOW} evaluations, mean over seeds; “cube lifted” is the fraction of "
          "episodes in which the gripper held the cube off the table at some point (the thesis's “initial attempts to pick "
          "up the object”); “dropped or cap” counts a cube knocked off the table and episodes cut by `max_episode_steps`. "
          "The naive reward is the thesis's "
          "r = col − d + I_goal − n (1 − I_goal) with c = 10 and at most 8 moves: surviving 8 moves costs at least 36 in move "
          "costs, a crash on the first move about 11, so ending early is what this reward pays for.", "",
          "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    md += ["| " + " | ".join(str(c) for c in r) + " |" for r in md_rows]
    md += [""] + [f"- {v.line()}" for v in verdicts]
    if len(present) < 2:
        missing = next(e for e in exps if e != present[0])
        how = (f"run `python -m harness run ch4 --profile {ctx.profile}`" if common.defined_runs(ctx, missing)
               else f"the {ctx.profile} profile defines no `{missing}` runs; the quick and full profiles do")
        md += ["", f"Only `{present[0]}` has records; the comparison needs both `{naive_exp}` and `{shaped_exp}` ({how})."]
    md += ["", f"Thesis (lines {ref.get('lines', '')}): " + " ".join(f"“{s['text'].strip()}”" for s in ref.get("statements", []))]
    last = {r["experiment"]: r for r in rows if r["when"] == "last evaluations"}
    ours = "; ".join(f"{labels[e]}: early ends {common.fmt(last[e]['early_ends'])}, wall {common.fmt(last[e]['collision_with_wall'])}"
                     for e in exps if e in last)
    incomplete = common.unfinished(recs, exps)
    status = "generated" if len(present) == 2 and not incomplete else "partial"
    return Artefact(ID, TITLE, status, files=files, thesis=ref.get("short", ""), ours=ours, budget=budget,
                    claims=verdicts, markdown="\n".join(md))
