"""What the chapter 4 figure and table scripts share: records, labels, and the summaries and verdict
rules every claim is judged by (pure functions on DataFrames, tested on synthetic data).

Readings (written down here and in the report):

* Equal wall-clock time. Figures 4.3 and 4.4 compare the variants in hours. A comparison is made at
  the common horizon ``T``: the shortest of the compared runs' wall-clock times, so that every run
  has data up to ``T``. Wall-clock time is the harness's ``wall_time_s`` (training plus periodic
  evaluation, one core per run, two jobs at a time). Runs of one profile may come from several sessions'
  machines; the figures list each arm's machines (:func:`machines_of`) and the report's head compares
  their speed.
* A run's value at ``T`` is the mean of its last :data:`WINDOW` evaluations at or before ``T``
  (with 5 episodes per evaluation, 15 episodes per seed): one evaluation is too noisy for rates.
* "Task-solving": a success rate of at least :data:`SOLVED` (0.5) over those episodes.
* Verdicts are :mod:`harness.verdicts`'s: the effect is the difference of the two variants' means
  over seeds with Welch's 95 % interval, the variants taken apart (unpaired). Why not paired, though
  the arms share seed numbers: a seed fixes a run's network initialisation, exploration noise and
  cube starts, but the variants consume them differently (another env, another algorithm, another
  number of episodes), so seed k of one variant has no more in common with seed k of the other than
  with any other seed; whatever positive correlation the shared start draws leave only widens Welch's
  interval; and the TD3 arms have 3 seeds where the PPO arms have 5. Supported or contradicted only
  when the interval excludes 0; a claim read at two rates that resolve in opposite directions is
  "mixed"; a claim about solving the task (reaching :data:`SOLVED`) is "not testable at this budget"
  when no run of any arm of Figures 4.3/4.4 reaches it (the reach rule, :func:`harness.verdicts.unreached`).
"""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pandas as pd

from harness import verdicts as V
from harness.aggregate import load_curves, load_records
from harness.config import jobs_for
from harness.errors import ConfigError
from harness.report import ReportContext, steps_label
from harness.verdicts import Verdict

WINDOW = 3  # evaluations averaged per run at a horizon
SOLVED = 0.5  # success rate that counts as solving the task

# Figures 4.3 and 4.4: (joint-control experiment, RL-IK experiment).
FIGURE_PAIRS = {"Fig 4.3": ("ppo_joint", "ppo_ik"), "Fig 4.4": ("td3_joint", "td3_ik")}
# The termination comparison: (naive-reward experiment, shaped-reward experiment), both PPO-IK.
REWARD_PAIR = ("reward_naive", "ppo_ik")
# The claim arms of issue 37's reading (the staged reward, the relative observation and quiet exploration, the
# fixes the root-cause section confirmed), medium profile only; where a profile has records of them, Figures
# 4.3/4.4, the smoothness and the terminations' shaped side are drawn from them, else from FIGURE_PAIRS.
STAGED_PAIRS = {"Fig 4.3": ("ppo_joint_staged", "ppo_ik_staged"), "Fig 4.4": ("td3_joint_staged", "td3_ik_staged")}
READINGS = {"staged": STAGED_PAIRS, "shaped": FIGURE_PAIRS}
READING_TEXT = {
    "staged": "the staged reward with a placed stage, the relative observation, quiet exploration and a grip only "
              "with the cube between the fingers (the fixes of \"Why no agent learns the task\"; the claim arms' first reading, the shaped "
              "reward, is that section's baseline)",
    "shaped": "the shaped reward of Section 4.4 with the search's weights",
}


def reading(ctx: ReportContext) -> str:
    """The reading the figures of this profile are drawn on: ``"staged"`` where the profile defines its claim
    arms and every one of them has complete records (so that no figure or verdict of the first reading is
    dropped before the new one can be drawn on both sides of each comparison), else ``"shaped"``."""
    defined = [e for pair in STAGED_PAIRS.values() for e in pair if e in ctx.cfg["experiments"]
               and ctx.profile in (ctx.cfg["experiments"][e].get("profiles") or {})]
    if defined:
        cur = load_curves(ctx.results_root, ctx.profile, ctx.chapter, complete_only=True)
        if not cur.empty and set(defined) <= set(cur["experiment"]):
            return "staged"
    return "shaped"


def figure_pairs(ctx: ReportContext) -> dict[str, tuple[str, str]]:
    """Figures 4.3/4.4's (joint, RL-IK) experiments on this profile's :func:`reading`."""
    return READINGS[reading(ctx)]


def reward_pair(ctx: ReportContext) -> tuple[str, str]:
    """The terminations' (naive-reward, other-reward PPO-IK) experiments on this profile's :func:`reading`."""
    return REWARD_PAIR[0], figure_pairs(ctx)["Fig 4.3"][1]

# Ways an episode ends early without success: a crash, a move that times out (both cost the collision
# penalty), or a cube knocked off the table (costs nothing extra). Only the crash is the thesis's
# "suicide" (colliding with the wall, Section 2.1.4.2); the move time-out is a rule of our IK env.
EARLY_ENDS = ("collision", "time_limit", "cube_dropped")
TERMINATION_LABELS = {
    "success": "success",
    "collision": "collision",
    "time_limit": "move time limit",
    "cube_dropped": "cube dropped",
    "move_limit": "move budget used up",
    "None": "episode cap (max_episode_steps)",
}


# ---------------------------------------------------------------- records
def records(ctx: ReportContext) -> pd.DataFrame:
    return load_records(ctx.results_root, ctx.profile, ctx.chapter)


def curves(ctx: ReportContext, complete_only: bool = True) -> pd.DataFrame:
    """Evaluation curves (with ``hours``); of complete records only unless ``complete_only`` is
    False: a run still going would cut every common horizon at its current time."""
    return prepare_curves(load_curves(ctx.results_root, ctx.profile, ctx.chapter, complete_only=complete_only))


def unfinished(recs: pd.DataFrame, experiments: list[str]) -> int:
    """Records of ``experiments`` that are not complete (running, interrupted, failed or corrupt)."""
    if recs.empty:
        return 0
    return int((recs[recs["experiment"].isin(experiments)]["state"] != "complete").sum())


def defined_runs(ctx: ReportContext, experiment: str) -> int:
    """How many runs the report's profile defines for ``experiment`` (0 where it has no such profile)."""
    try:
        return len(jobs_for(f"{ctx.chapter}/{experiment}", ctx.profile)[1])
    except ConfigError:
        return 0


def machines_of(recs: pd.DataFrame, experiment: str) -> str:
    """The machines the complete records of ``experiment`` ran on (``machine``: CPU model and clock) with
    their counts, e.g. ``"AMD EPYC at 2596 MHz (4), AMD EPYC at 1996 MHz (1)"``; ``"no complete runs"`` when
    there are none, ``"not recorded"`` when no record names one. A wall-clock comparison is fair only between
    arms that ran on machines alike."""
    sub = recs[(recs["experiment"] == experiment) & (recs["state"] == "complete")] if not recs.empty else recs
    if sub.empty:
        return "no complete runs"
    if "machine" not in sub:
        return "not recorded"
    counts = sub["machine"].dropna().value_counts()
    if counts.empty:
        return "not recorded"
    missing = len(sub) - int(counts.sum())
    return ", ".join(f"{m} ({n})" for m, n in counts.items()) + (f", not recorded ({missing})" if missing else "")


def prepare_curves(cur: pd.DataFrame) -> pd.DataFrame:
    """Fill the per-cause fractions that a run's evaluation did not see with 0 and add ``hours``."""
    if cur.empty:
        return cur
    cur = cur.copy()
    frac_cols = [c for c in cur.columns if c.startswith(("eval_termination=", "eval_collision_with="))]
    if frac_cols:
        has_info = cur[frac_cols].notna().any(axis=1)
        cur.loc[has_info, frac_cols] = cur.loc[has_info, frac_cols].fillna(0.0)
    cur["hours"] = cur["wall_time_s"].astype(float) / 3600.0
    cur["early_end_rate"] = sum(cur[c] if c in cur else 0.0 for c in (f"eval_termination={v}" for v in EARLY_ENDS))
    return cur


def is_ik_env(cfg: dict, env_id: str) -> bool:
    """Whether ``env_id`` is an RL-IK env (one action = one planned TCP pose, one env step = one move), by
    its entry point in the chapter's config; an env the config does not declare is not one."""
    return str((cfg["envs"].get(env_id) or {}).get("entry_point", "")).endswith(":PandaPickPlaceWallIKEnv")


def experiment_label(ctx: ReportContext, experiment: str) -> str:
    """``PPO``, ``PPO-IK``, ``PPO-IK (naive reward)``: the thesis's names."""
    exp = ctx.cfg["experiments"][experiment]
    algo = exp["algorithms"][0]
    env = exp["envs"][0]
    name = (ctx.cfg["algorithms"][algo] or {}).get("label", algo) + ("-IK" if is_ik_env(ctx.cfg, env) else "")
    reward = ((ctx.cfg["envs"].get(env) or {}).get("kwargs") or {}).get("reward")
    return name + (" (naive reward)" if reward == "naive" else "")


COLORS = {"ppo_joint": "#8c564b", "ppo_ik": "#ff7f0e", "td3_joint": "#9467bd", "td3_ik": "#2ca02c", "reward_naive": "#d62728",
          "ppo_joint_staged": "#8c564b", "ppo_ik_staged": "#ff7f0e", "td3_joint_staged": "#9467bd", "td3_ik_staged": "#2ca02c"}


def color(experiment: str) -> str:
    return COLORS.get(experiment, "#7f7f7f")


def budget_of(recs: pd.DataFrame, experiments: list[str]) -> str:
    """``ppo_joint 200k steps, ppo_ik 5120 steps; 3 seed(s); 0.21 h per run`` (minutes below 0.1 h),
    from the complete records."""
    if recs.empty:
        return "—"
    done = recs[(recs["state"] == "complete") & recs["experiment"].isin(experiments)]
    if done.empty or "total_timesteps" not in done:
        return "—"
    parts = []
    for exp in experiments:
        d = done[done["experiment"] == exp]
        if d.empty:
            continue
        steps = sorted({int(s) for s in d["total_timesteps"].dropna()})
        parts.append(f"{exp} {'/'.join(steps_label(s, k_from=10_000) for s in steps)} steps")
    seeds = done.groupby("experiment")["seed"].nunique()
    n = f"{seeds.min()}" if seeds.min() == seeds.max() else f"{seeds.min()}–{seeds.max()}"
    hours = done["wall_time_s"].dropna().astype(float) / 3600.0
    if hours.empty:
        return f"{', '.join(parts)}; {n} seed(s)"
    per_run = f"{hours.mean():.2f} h" if hours.mean() >= 0.1 else f"{hours.mean() * 60:.1f} min"
    return f"{', '.join(parts)}; {n} seed(s); {per_run} per run"


def budget_label(profile: str, budget: str, width: int = 60) -> str:
    """The corner label of a figure, wrapped so that it stays within one panel."""
    return "\n".join(textwrap.wrap(f"{profile}: {budget}", width))


# ---------------------------------------------------------------- summaries
def run_end_hours(cur: pd.DataFrame) -> pd.Series:
    """Last evaluation's wall-clock time (hours) per run (experiment, seed)."""
    return cur.groupby(["experiment", "seed"])["hours"].max()


def common_horizon(cur: pd.DataFrame, experiments: list[str]) -> float:
    """The shortest run among ``experiments``: every run has evaluations up to it. NaN without runs."""
    ends = run_end_hours(cur[cur["experiment"].isin(experiments)])
    return float(ends.min()) if not ends.empty else math.nan


def values_at(cur: pd.DataFrame, experiment: str, metric: str, hours: float | None = None, window: int = WINDOW) -> dict[int, float]:
    """Per seed: the mean of ``metric`` over the last ``window`` evaluations at or before ``hours``
    (every evaluation when ``hours`` is None). Seeds without such an evaluation are left out."""
    out: dict[int, float] = {}
    sub = cur[cur["experiment"] == experiment]
    if sub.empty or metric not in sub:
        return out
    for seed, run in sub.groupby("seed"):
        run = run.sort_values("step")
        if hours is not None:
            run = run[run["hours"] <= hours + 1e-12]
        vals = run[metric].dropna().tail(window)
        if not vals.empty:
            out[int(seed)] = float(vals.mean())
    return out


def first_solved_hours(cur: pd.DataFrame, experiment: str) -> dict[int, tuple[float | None, float]]:
    """Per seed: (wall-clock hours of the first evaluation whose success rate is at least :data:`SOLVED`,
    or None when none is, and the run's length in hours)."""
    out: dict[int, tuple[float | None, float]] = {}
    sub = cur[cur["experiment"] == experiment]
    if sub.empty or "eval_is_success" not in sub:
        return out
    for seed, run in sub.groupby("seed"):
        run = run.sort_values("step")
        hit = run[run["eval_is_success"] >= SOLVED]
        out[int(seed)] = (float(hit["hours"].iloc[0]) if not hit.empty else None, float(run["hours"].max()))
    return out


def mean(v: dict[int, float]) -> float:
    return float(np.mean(list(v.values()))) if v else math.nan


def fmt(x: float, nd: int = 2) -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


def compare_wallclock(cur: pd.DataFrame, joint_exp: str, ik_exp: str, labels: tuple[str, str]) -> dict:
    """Success rate and return of the joint-control and RL-IK variants at their common horizon."""
    T = common_horizon(cur, [joint_exp, ik_exp])
    out = {"T_hours": T, "labels": labels}
    for metric in ("eval_is_success", "eval_return_mean"):
        a = values_at(cur, joint_exp, metric, T) if not math.isnan(T) else {}
        b = values_at(cur, ik_exp, metric, T) if not math.isnan(T) else {}
        out[metric] = {"joint": a, "ik": b}
    return out


def _ik_minus_joint(values: dict, what: str, il: str, jl: str) -> V.Effect:
    return V.difference(values["ik"], values["joint"], f"{what} {il} − {jl}", paired=False)


def _ik_higher_return(r: dict, claim: str, il: str, jl: str, at: str, *, profile: str, quote: str) -> Verdict:
    """The return half of Figures 4.3 and 4.4: RL-IK's return above joint control's at time ``at``."""
    if not r["joint"] or not r["ik"]:
        return V.not_testable(claim, "one of the variants has no runs", profile=profile, quote=quote)
    return V.directional(_ik_minus_joint(r, "return", il, jl), +1, claim, profile=profile, note=at, quote=quote)


def verdict_faster(cmp: dict, *, profile: str, quote: str = "") -> list[Verdict]:
    """Figure 4.3: RL-IK reaches a task-solving policy sooner in wall-clock time, and is ahead in return."""
    jl, il = cmp["labels"]
    T = cmp["T_hours"]
    s, r = cmp["eval_is_success"], cmp["eval_return_mean"]
    claim = f"{il} solves the task sooner than {jl}"
    at = f"at T = {fmt(T, 3)} h"
    if math.isnan(T) or not s["joint"] or not s["ik"]:
        v1 = V.not_testable(claim, "one of the variants has no runs", profile=profile, quote=quote)
    else:
        e = _ik_minus_joint(s, "success rate", il, jl)
        why = V.unreached({il: s["ik"], jl: s["joint"]}, SOLVED, "success rate")
        if why:
            v1 = V.not_testable(claim, f"{at} {why}", profile=profile, quote=quote, effects=(e,))
        else:
            v1 = V.directional(e, +1, claim, profile=profile, note=at, quote=quote)
    return [v1, _ik_higher_return(r, f"{il} has the higher return at equal wall-clock time", il, jl, at,
                                  profile=profile, quote=quote)]


def verdict_td3(cmp: dict, *, profile: str, quote: str = "", controls: dict | None = None) -> list[Verdict]:
    """Figure 4.4: neither variant solves the task in the time (each variant's success rate below
    :data:`SOLVED`, its interval included); TD3-IK ends at a higher (suboptimal) return.

    "Neither solves" follows the reach rule (:func:`harness.verdicts.never_reached`): testable only
    when some run reaches :data:`SOLVED`, of these arms or of ``controls`` ({label: {seed: success
    rate}}, Figure 4.3's PPO arms at their own horizon: the thesis has PPO-IK solve the task)."""
    jl, il = cmp["labels"]
    T = cmp["T_hours"]
    s, r = cmp["eval_is_success"], cmp["eval_return_mean"]
    claim = f"neither {jl} nor {il} solves the task"
    at = f"at T = {fmt(T, 3)} h"
    if math.isnan(T) or not s["joint"] or not s["ik"]:
        v1 = V.not_testable(claim, "one of the variants has no runs", profile=profile, quote=quote)
    else:
        v1 = V.never_reached({il: s["ik"], jl: s["joint"]}, SOLVED, "success rate", claim,
                             controls={f"{k} (Fig 4.3)": v for k, v in (controls or {}).items() if v},
                             profile=profile, note=at, quote=quote)
    return [v1, _ik_higher_return(r, f"{il} ends at a higher return than {jl}", il, jl, at, profile=profile, quote=quote)]


# ---------------------------------------------------------------- terminations
def termination_table(cur: pd.DataFrame, experiment: str, window: int = WINDOW, first: bool = False) -> dict[str, float]:
    """Mean over seeds of each termination cause's fraction (and of early ends and episode length) in
    the last ``window`` evaluations of each run (the first ``window`` with ``first=True``)."""
    sub = cur[cur["experiment"] == experiment]
    if sub.empty:
        return {}
    cols = [c for c in sub.columns if c.startswith(("eval_termination=", "eval_collision_with="))]
    cols += [c for c in ("early_end_rate", "eval_ep_len_mean", "eval_return_mean", "eval_is_success", "eval_cube_lifted") if c in sub]
    per_seed = []
    for _, run in sub.groupby("seed"):
        run = run.sort_values("step")
        part = run.head(window) if first else run.tail(window)
        per_seed.append(part[cols].astype(float).mean())
    return pd.DataFrame(per_seed).mean().to_dict()


def collision_shares(table: dict[str, float]) -> dict[str, float]:
    """Share of each object among the collisions (``collision_with`` fractions renormalised)."""
    objs = {k.split("=", 1)[1]: v for k, v in table.items() if k.startswith("eval_collision_with=") and k != "eval_collision_with=None"}
    total = sum(objs.values())
    return {k: v / total for k, v in objs.items()} if total > 0 else {}


def verdict_terminations(cur: pd.DataFrame, naive_exp: str = REWARD_PAIR[0], shaped_exp: str = REWARD_PAIR[1], *,
                         profile: str, quote: str = "") -> list[Verdict]:
    """Section 2.1.4.2: under the naive reward the agent *learns* to end episodes by crashing
    (suicide), and the crash is into the wall.

    "Learns to crash" is read as two effects, both per seed of the naive runs: the crash rate
    (episodes ending in a collision; not the move time-outs, a rule of our IK env) rises from the
    first evaluations to the last, and at the end it is above the shaped-reward runs'. Supported
    when both are; contradicted when either resolves the other way; otherwise not resolved. The wall
    claim: among the naive runs' final collisions, the wall's share is above one half.
    """
    crash = "eval_termination=collision"
    naive, shaped = values_at(cur, naive_exp, crash), values_at(cur, shaped_exp, crash)
    first = values_at_first(cur, naive_exp, crash)
    out = []
    claim = "naive reward: the agent learns to end episodes by crashing (suicide)"
    if not naive or not shaped:
        out.append(V.not_testable(claim, "naive or shaped runs missing", profile=profile, quote=quote))
    else:
        early = mean(values_at(cur, naive_exp, "early_end_rate"))
        early_first = mean(values_at_first(cur, naive_exp, "early_end_rate"))
        rise = V.directional(V.difference(naive, first, "crash rate naive, last − first evaluations", paired=True),
                             +1, "rises", profile=profile)
        above = V.directional(V.difference(naive, shaped, "final crash rate naive − shaped", paired=False), +1,
                              "above shaped", profile=profile)
        note = (f"any early end (crash, IK move time-out, dropped cube): naive {fmt(early)} at the end, "
                f"{fmt(early_first)} in the first evaluations")
        out.append(V.combine([rise, above], claim, profile=profile, note=note, quote=quote, conjunction=True))
    claim = "naive reward: the crash is into the wall"
    per_seed = wall_shares(cur, naive_exp) if naive else {}
    if not per_seed:
        out.append(V.not_testable(claim, "no collisions in the naive runs' last evaluations", profile=profile,
                                  quote=quote))
    else:
        shares = collision_shares(termination_table(cur, naive_exp))
        note = "share of the naive runs' final collisions: " + ", ".join(f"{k} {fmt(v)}" for k, v in sorted(shares.items()))
        out.append(V.directional(V.one_sample(per_seed, "wall share of collisions − 0.5", reference=0.5), +1, claim,
                                 profile=profile, note=note, quote=quote))
    return out


def wall_shares(cur: pd.DataFrame, experiment: str, window: int = WINDOW) -> dict[int, float]:
    """Per seed: the wall's share among the collisions of the last ``window`` evaluations (seeds
    without a collision left out)."""
    out = {}
    sub = cur[cur["experiment"] == experiment]
    for seed, run in sub.groupby("seed"):
        shares = collision_shares(termination_table(run, experiment, window))
        if shares:
            out[int(seed)] = shares.get("wall", 0.0)
    return out


def values_at_first(cur: pd.DataFrame, experiment: str, metric: str, window: int = WINDOW) -> dict[int, float]:
    """Per seed: the mean of ``metric`` over the first ``window`` evaluations."""
    out: dict[int, float] = {}
    sub = cur[cur["experiment"] == experiment]
    if sub.empty or metric not in sub:
        return out
    for seed, run in sub.groupby("seed"):
        vals = run.sort_values("step")[metric].dropna().head(window)
        if not vals.empty:
            out[int(seed)] = float(vals.mean())
    return out


# ---------------------------------------------------------------- smoothness
SMOOTHNESS_METRICS = {
    "eval_joint_log_dimensionless_jerk": "log10 dimensionless jerk, 240 Hz",
    "eval_joint_log_dimensionless_jerk_20hz": "log10 dimensionless jerk, 20 Hz",
    "eval_joint_mean_sq_jerk": "mean squared jerk [rad²/s⁶], 240 Hz",
    "eval_joint_path_length": "joint-space path length [rad]",
}


def verdict_smoothness(cur: pd.DataFrame, joint_exp: str, ik_exp: str, labels: tuple[str, str], *, profile: str,
                       quote: str = "") -> Verdict:
    """Section 4.3, advantage 2: RL-IK moves more smoothly. Judged on the dimensionless jerk of the
    trained policies' evaluation episodes (lower is smoother), read at 240 Hz (the simulation) and at
    20 Hz (the commanded path); when the two readings resolve in opposite directions the verdict is
    "mixed"."""
    jl, il = labels
    claim = f"{il} moves more smoothly than {jl}"
    parts = []
    for metric, rate in (("eval_joint_log_dimensionless_jerk", "240 Hz"),
                         ("eval_joint_log_dimensionless_jerk_20hz", "20 Hz")):
        a, b = values_at(cur, joint_exp, metric), values_at(cur, ik_exp, metric)
        if not a or not b:
            continue
        e = V.difference(b, a, f"log10 dimensionless jerk {il} − {jl}, {rate}", paired=False)
        parts.append(V.directional(e, -1, rate, profile=profile))
    if not parts:
        return V.not_testable(claim, "one of the variants has no runs", profile=profile, quote=quote)
    return V.combine(parts, claim, profile=profile, quote=quote)
