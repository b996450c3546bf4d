"""The searches for settings that learn (issue 13): every trial of every ``search_*`` experiment, its
drawn values, and how far it got, ranked; and the trials' success curves.

A trial is one record (``harness/search.py`` expands the config's ``searches`` into algorithm
entries). Its outcome is read as the rest of the chapter reads runs: the mean of its last
:data:`~reproductions.ch4.common.WINDOW` evaluations (success rate, return, share of episodes with the
cube lifted), plus the best success rate of any evaluation. Trials are ranked by the last-window
success rate, then the cube-lifted share, then the return. The search runs on seed 100, never a
reported seed, so picking its best trial biases no reported number.
"""

from __future__ import annotations

from dataclasses import asdict

import pandas as pd

from harness import plotting
from harness.config import resolve_jobs
from harness.records import write_csv_atomic
from harness.report import Artefact, ReportContext
from reproductions.ch4 import common, narrowness

ID = "Search"
TITLE = "Searches for settings that learn: every trial, ranked (not in the thesis)"
PREFIX = "search_"
CRASH = "eval_termination=collision"
OUTCOMES = ("success_last", "success_best", "lifted_last", "lifted_best", "crash_last", "return_last")


def trial_rows(ctx: ReportContext, cur: pd.DataFrame, experiment: str) -> list[dict]:
    """One row per record of ``experiment``: a setting on one env (an experiment may run its settings
    on several envs, e.g. both readings of the cube's start)."""
    rows = []
    sub = cur[cur["experiment"] == experiment]
    for (algo, env), c in sub.groupby(["algorithm", "env"]):
        spec = (ctx.cfg["algorithms"].get(algo) or {}).get("search") or {}
        c = c.sort_values("step")
        last = c.tail(common.WINDOW)
        row = {"experiment": experiment, "search": spec.get("name", experiment[len(PREFIX):]), "trial": algo, "env": env,
               "index": spec.get("trial"), "state": c["state"].iloc[0],
               "moves": int(c["step"].max()), "hours": float(c["wall_time_s"].max()) / 3600.0,
               "success_last": float(last["eval_is_success"].mean()) if "eval_is_success" in c else float("nan"),
               "success_best": float(c["eval_is_success"].max()) if "eval_is_success" in c else float("nan"),
               "lifted_last": float(last["eval_cube_lifted"].mean()) if "eval_cube_lifted" in c else float("nan"),
               "lifted_best": float(c["eval_cube_lifted"].max()) if "eval_cube_lifted" in c else float("nan"),
               # the share of the last evaluations' episodes that ended in a crash ("suicide", Sec. 2.1.4.2)
               "crash_last": float(last[CRASH].fillna(0.0).mean()) if CRASH in c else 0.0,
               "return_last": float(last["eval_return_mean"].mean())}
        for key, value in (spec.get("values") or {}).items():
            row[key.split(".", 1)[1]] = value
        rows.append(row)
    return sorted(rows, key=rank_key)


def rank_key(row: dict) -> tuple[float, ...]:
    """Trials rank by last-window success, then cube lifted, then return (best first; NaN last)."""
    return tuple(-(x if x == x else -1.0) for x in (row["success_last"], row["lifted_last"], row["return_last"]))


def _env_label(ctx: ReportContext, env_id: str) -> str:
    return (ctx.cfg["envs"].get(env_id) or {}).get("label", env_id)


def _fmt_value(v) -> str:
    if isinstance(v, float):
        return f"{v:.3g}"
    if isinstance(v, dict):
        return "/".join(f"{k}{list(x)}" for k, x in v.items()).replace(" ", "")
    return str(v).replace(" ", "")


def effort_rows(ctx: ReportContext, rows: list[dict]) -> list[dict]:
    """The search effort each variant got (issue 13: the joint-control baselines get the IK variants'
    effort): per search (one variant: PPO-IK, TD3-IK, PPO or TD3 with joint control), over every experiment
    that ran its trials, the complete trials, the distinct settings, the env steps and hours they took,
    and how far the best got."""
    out = []
    for name in dict.fromkeys(r["search"] for r in rows):
        done = [r for r in rows if r["search"] == name and r["state"] == "complete"]
        if not done:
            continue
        best = min(done, key=rank_key)
        out.append({
            "search": name,
            "variant": ((ctx.cfg.get("searches") or {}).get(name) or {}).get("description", name),
            "experiments": " ".join(sorted({r["experiment"] for r in done})),
            "trials": len(done),
            "settings": len({r["trial"] for r in done}),
            "env_steps": int(sum(r["moves"] for r in done)),
            "hours": float(sum(r["hours"] for r in done)),
            "ever_lifted": sum(r["lifted_best"] > 0 for r in done),
            "ever_succeeded": sum(r["success_best"] > 0 for r in done),
            "solved": sum(r["success_last"] >= common.SOLVED for r in done),
            "best_trial": best["trial"],
            "best_success_last": best["success_last"],
            "best_lifted_last": best["lifted_last"],
        })
    return out


def _exploration_note(ctx: ReportContext, levels: pd.DataFrame, best: dict) -> str:
    """How the best RL-IK trial explores, beside the scripted solution's success under that much noise."""
    scale = narrowness.exploration_of(best)
    env = narrowness.matching_env(ctx.cfg, best["env"]) if common.is_ik_env(ctx.cfg, best["env"]) else None
    if scale is None or env is None or levels.empty:
        return ""
    p = narrowness.success_at(levels, env, scale[1])
    if p != p:
        return ""
    return (f" The best trial explores with {scale[0]} {scale[1]:.2f} (action units); the scripted solution with that "
            f"much noise on every move succeeds in {p:.0%} of episodes on the same start (Narrowness).")


def _weights(env_kwargs: dict) -> dict:
    """The shaped reward's weights of an env's kwargs, the defaults filled in."""
    from envs.panda.reward import ShapedReward

    return asdict(ShapedReward(**(env_kwargs.get("shaped") or {})))


def _why_markdown(ctx: ReportContext, rows: list[dict], levels: pd.DataFrame,
                  weights: dict[tuple[str, str, str], dict]) -> list[str]:
    """What the records say about why trials fail, where none succeeds: how far the cube got, how the trials
    that lifted it ended, and how narrow the solution is against the exploration searched."""
    done = [r for r in rows if r["state"] == "complete"]
    if not done or any(r["success_last"] >= common.SOLVED for r in done):
        return []
    lifted = [r for r in done if r["lifted_best"] > 0]
    crashed = [r for r in lifted if r["crash_last"] > 0.5]
    # a crash costs at most collision_early; the grip and grasp bonuses are paid once and never taken back
    w = [weights.get((r["experiment"], r["trial"], r["env"])) for r in crashed]
    cheap = [x for x in w if x and x["collision_early"] < x["grip_bonus"] + x["grasp_bonus"]]
    parts = [f"no complete trial of any search reaches a last-window success rate of {common.SOLVED} "
             f"({sum(r['success_best'] > 0 for r in done)} of {len(done)} ever succeed in an evaluation)",
             f"{len(lifted)} of {len(done)} lift the cube in some evaluation, and {len(crashed)} of those {len(lifted)} end "
             "their last evaluations in a crash more often than not"
             + (f"; for {len(cheap)} of these {len(crashed)} the crash costs less than the one-off grip and grasp bonuses it "
                "follows (collision_early < grip_bonus + grasp_bonus; the bonuses are never taken back), so grabbing the "
                "bonuses and crashing pays more than never touching the cube" if crashed else "")]
    if not levels.empty:
        starts = []
        for env in dict.fromkeys(levels["env"]):
            d = levels[levels["env"] == env].sort_values("noise")
            below = d[d["success_rate"] < common.SOLVED]
            if not below.empty:
                label = "fixed start" if narrowness.is_fixed_start(ctx.cfg, env) else "random start"
                starts.append(f"{below['noise'].iloc[0]:g} ({label})")
        scales = narrowness.exploration_scales(ctx.cfg)
        if starts and scales:
            parts.append("the solution's basin is narrow: with Gaussian noise on every move the scripted solution succeeds "
                         f"in less than half its episodes from noise {' and '.join(starts)} on, while the RL-IK searches "
                         "explored at " + ", ".join(f"{s['lo']:.2f}-{s['hi']:.2f} ({s['search']}, {s['what']})" for s in scales)
                         + " (Narrowness): exploring that widely, a policy succeeds too rarely by chance to learn from it, "
                           "and one exploring less must first find the grasp with that little noise")
    return ["**Why no trial solves the task, from these records:** " + "; ".join(parts) + ".", ""]


def _effort_markdown(effort: list[dict]) -> list[str]:
    header = ["search", "variant", "complete trials", "settings", "env steps", "hours", "ever lifted the cube",
              "ever succeeded", f"success (last 3) ≥ {common.SOLVED}", "best trial (success / cube lifted, last 3)"]
    md = ["**Search effort per variant** (complete trials over every experiment that ran the search's settings; "
          "hours are the trials' own wall-clock time, one core each; `tables/search_effort.csv`):", "",
          "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    md += [f"| `{e['search']}` | {e['variant']} | {e['trials']} | {e['settings']} | {e['env_steps']:,} | {e['hours']:.1f} | "
           f"{e['ever_lifted']} | {e['ever_succeeded']} | {e['solved']} | `{e['best_trial']}` "
           f"({common.fmt(e['best_success_last'])} / {common.fmt(e['best_lifted_last'])}) |" for e in effort]
    return md + [""]


def build(ctx: ReportContext) -> Artefact:
    searches = [e for e in ctx.cfg["experiments"] if e.startswith(PREFIX)]
    cur = common.curves(ctx, complete_only=False)  # running trials are listed, marked as such
    present = [e for e in searches if not cur.empty and e in set(cur["experiment"])]
    if not present:
        return Artefact(ID, TITLE, "not run",
                        markdown=f"No trials of {', '.join(f'`{e}`' for e in searches)} at this profile "
                                 f"(`python -m harness run ch4/<search> --profile medium`).")
    import matplotlib.pyplot as plt

    plotting.style()
    md, files, all_rows = [], [], []
    levels = narrowness.load_levels(ctx)  # the scripted solution under action noise, if its records exist
    weights: dict[tuple[str, str, str], dict] = {}
    # success on top (what the claim is about); the return below shows how far trials got where none succeeds
    # one column per search, at most four to a row; each search has its success panel above its return panel
    ncols = min(4, len(present))
    nrows = -(-len(present) // ncols)
    fig, axes = plt.subplots(2 * nrows, ncols, figsize=(4.6 * ncols, 5.8 * nrows), squeeze=False)
    def panels(k):  # search k's success and return panels
        row, col = divmod(k, ncols)
        return axes[2 * row][col], axes[2 * row + 1][col]

    for k in range(len(present), nrows * ncols):  # the unused cells of the last row
        for ax in panels(k):
            ax.set_visible(False)
    for k, exp in enumerate(present):
        ax, ax_ret = panels(k)
        rows = trial_rows(ctx, cur, exp)
        all_rows += rows
        # the search whose trials the experiment runs: search_<name> runs <name>'s, and another experiment
        # may run the same trials elsewhere (search_ppo_ik_forfeit: ppo_ik's on the fixed start with the forfeit)
        name = ((ctx.cfg["algorithms"].get(rows[0]["trial"]) or {}).get("search") or {}).get("name", exp[len(PREFIX):])
        spec = (ctx.cfg.get("searches") or {}).get(name, {})
        jobs = resolve_jobs(ctx.cfg, exp, ctx.profile)
        planned = len(jobs)
        for j in jobs:  # the reward weights each trial ran under (its env's, with the trial's merged in)
            weights[(exp, j.algorithm, j.env)] = _weights(j.config.get("env_kwargs") or {})
        done = sum(r["state"] == "complete" for r in rows)
        keys = [k for k in rows[0] if k not in ("experiment", "search", "trial", "env", "index", "state", "moves", "hours", *OUTCOMES)]
        several = len({r["env"] for r in rows}) > 1 or len(ctx.cfg["experiments"][exp].get("envs", [])) > 1
        label = (lambda r: f"{r['trial']} ({_env_label(ctx, r['env'])})") if several else (lambda r: r["trial"])  # noqa: E731
        header = ["rank", "trial", "success (last 3)", "best success", "cube lifted (last 3)", "cube ever lifted",
                  "crashes (last 3)", "return (last 3)", "moves", "hours", *keys]
        body = [[str(i + 1), label(r) + ("" if r["state"] == "complete" else " (running)"),
                 *(common.fmt(r[k]) for k in OUTCOMES), str(r["moves"]), f"{r['hours']:.2f}",
                 *(_fmt_value(r.get(k)) for k in keys)] for i, r in enumerate(rows)]
        best = rows[0]
        solved = [r for r in rows if r["success_last"] >= common.SOLVED]
        # the experiment says which env and budget its trials ran on; the search's own description is the fallback
        what = ctx.cfg["experiments"][exp].get("description") or spec.get("description", "")
        md += [f"**`{exp}`** ({what}, on {', '.join(f'`{e}`' for e in sorted({r['env'] for r in rows}))}): "
               f"{done} of {planned} trials complete"
               f"{'' if len(rows) == done else f', {len(rows) - done} running'}; trials with a last-window success rate "
               f"of at least {common.SOLVED}: {len(solved)}. Best: `{label(best)}` (success {common.fmt(best['success_last'])}, "
               f"cube lifted {common.fmt(best['lifted_last'])}, return {common.fmt(best['return_last'])}). "
               f"Trials whose policy lifted the cube in any evaluation: {sum(r['lifted_best'] > 0 for r in rows)}; "
               f"trials whose last evaluations end in a crash more often than not: {sum(r['crash_last'] > 0.5 for r in rows)}."
               f"{_exploration_note(ctx, levels, best)}", "",
               "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        md += ["| " + " | ".join(c for c in r) + " |" for r in body] + [""]
        sub = cur[cur["experiment"] == exp]
        for r in rows:
            c = sub[(sub["algorithm"] == r["trial"]) & (sub["env"] == r["env"])].sort_values("step")
            top = r is best
            look = dict(color="#d62728" if top else "#7f7f7f", lw=1.6 if top else 0.6, alpha=1.0 if top else 0.5,
                        label=f"best: {label(r)}" if top else None, zorder=3 if top else 1)
            if "eval_is_success" in c:
                ax.plot(c["step"], c["eval_is_success"], **look)
            ax_ret.plot(c["step"], c["eval_return_mean"], **look)
        ax.set_ylabel("evaluation success rate")
        ax.set_ylim(-0.05, 1.05)
        ax.set_title(f"{exp}: {len(rows)} trials", fontsize=8)
        ax.legend(loc="upper left", fontsize=7)
        ik = all(common.is_ik_env(ctx.cfg, e) for e in ctx.cfg["experiments"][exp].get("envs", []))
        ax_ret.set_xlabel("env steps (moves)" if ik else "env steps")
        ax_ret.set_ylabel("evaluation return")
    files += plotting.save(fig, ctx.figures_dir / "search")
    table = ctx.tables_dir / "search.csv"
    write_csv_atomic(table, all_rows)
    files.append(table)
    effort = effort_rows(ctx, all_rows)
    effort_csv = ctx.tables_dir / "search_effort.csv"
    write_csv_atomic(effort_csv, effort)
    files.append(effort_csv)
    status = "generated" if all(r["state"] == "complete" for r in all_rows) else "partial"
    md.insert(0, "Random search (`searches:` in `config.yaml`, `harness/search.py`) on seed 100, which no reported run "
                 "uses; a trial's outcome is the mean of its last 3 evaluations (\"cube ever lifted\": the largest share of "
                 "an evaluation's episodes with the cube held off the table; \"crashes\": the share of the last "
                 "evaluations' episodes that ended in a collision). Columns after `hours` are the trial's "
                 "drawn values (hyperparameters and the shaped reward's weights). A trial's return is paid by its own "
                 "reward weights, so returns compare a trial's curve with itself, not trials with each other: where no "
                 "trial succeeds or lifts the cube, the ranking by return is a weak one. The figure: success rate "
                 "(top) and return (bottom) of every trial, the best in red.\n")
    md[1:1] = _effort_markdown(effort) + _why_markdown(ctx, all_rows, levels, weights)
    best_all = max(all_rows, key=lambda r: (r["success_last"], r["lifted_last"]))
    return Artefact(ID, TITLE, status, files=files, budget=f"{len(all_rows)} trials, seed 100",
                    ours=f"best success (last 3): {common.fmt(best_all['success_last'])} ({best_all['trial']}, "
                         f"{_env_label(ctx, best_all['env'])})",
                    markdown="\n".join(md))
