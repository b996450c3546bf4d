"""What the chapter 4 figure and table scripts share: records, labels, and the summaries and verdict
rules every claim is judged by (pure functions on DataFrames, tested on synthetic data).

Readings (written down here and in the report):

* Equal wall-clock time. Figures 4.3 and 4.4 compare the variants in hours. A comparison is made at
  the common horizon ``T``: the shortest of the compared runs' wall-clock times, so that every run
  has data up to ``T``. Wall-clock time is the harness's ``wall_time_s`` (training plus periodic
  evaluation, on this machine, two jobs at a time).
* A run's value at ``T`` is the mean of its last :data:`WINDOW` evaluations at or before ``T``
  (with 5 episodes per evaluation, 15 episodes per seed): one evaluation is too noisy for rates.
* "Task-solving": a success rate of at least :data:`SOLVED` (0.5) over those episodes.
* Seeds decide an ordering only when they do not overlap: every seed of one variant above every
  seed of the other (:func:`rank_order`). With 3 seeds each, such a split in a given direction has a
  chance of 1 in 20 (1 / C(6, 3)) when both variants are equally good. Otherwise the verdict is "not
  testable at this budget".
"""

from __future__ import annotations

import math
import textwrap
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from harness.aggregate import load_curves, load_records
from harness.report import ReportContext, steps_label

WINDOW = 3  # evaluations averaged per run at a horizon
SOLVED = 0.5  # success rate that counts as solving the task
MIN_SEEDS = 2  # fewer seeds than this on either side: no ordering
SUICIDE_RATE = 0.5  # naive-reward episodes ended early (no success) for "suicide" to count
SUICIDE_MARGIN = 0.25  # ... and at least this much more often than under the shaped reward

SUPPORTED = "supported"
CONTRADICTED = "contradicted"
NOT_TESTABLE = "not testable at this budget"

# Figures 4.3 and 4.4: (joint-control experiment, RL-IK experiment).
FIGURE_PAIRS = {"Fig 4.3": ("ppo_joint", "ppo_ik"), "Fig 4.4": ("td3_joint", "td3_ik")}
# The termination comparison: (naive-reward experiment, shaped-reward experiment), both PPO-IK.
REWARD_PAIR = ("reward_naive", "ppo_ik")

# Ways an episode ends early without success, by the agent's own doing: a crash, a move that times out
# (both cost the collision penalty), or a cube knocked off the table (costs nothing extra).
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


def curves(ctx: ReportContext) -> pd.DataFrame:
    return prepare_curves(load_curves(ctx.results_root, ctx.profile, ctx.chapter))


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


def is_ik(ctx: ReportContext, env_id: str) -> bool:
    spec = ctx.cfg["envs"].get(env_id) or {}
    return str(spec.get("entry_point", env_id)).endswith("IKEnv") or "WallIK" in env_id


def experiment_label(ctx: ReportContext, experiment: str) -> str:
    """``PPO``, ``PPO-IK``, ``PPO-IK (naive reward)``: the thesis's names."""
    exp = ctx.cfg["experiments"][experiment]
    algo = exp["algorithms"][0]
    env = exp["envs"][0]
    name = (ctx.cfg["algorithms"][algo] or {}).get("label", algo) + ("-IK" if is_ik(ctx, env) else "")
    reward = ((ctx.cfg["envs"].get(env) or {}).get("kwargs") or {}).get("reward")
    return name + (" (naive reward)" if reward == "naive" else "")


COLORS = {"ppo_joint": "#8c564b", "ppo_ik": "#ff7f0e", "td3_joint": "#9467bd", "td3_ik": "#2ca02c", "reward_naive": "#d62728"}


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
        parts.append(f"{exp} {'/'.join(_k(s) for s in steps)} steps")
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


def _k(x: int) -> str:
    return steps_label(x, k_from=10_000)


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


def rank_order(a: dict[int, float] | list[float], b: dict[int, float] | list[float], min_seeds: int = MIN_SEEDS) -> str:
    """``"b>a"`` when every seed of b is above every seed of a, ``"b<a"`` for the reverse,
    ``"overlap"`` otherwise, ``"too few"`` with fewer than ``min_seeds`` seeds on either side."""
    va = list(a.values()) if isinstance(a, dict) else list(a)
    vb = list(b.values()) if isinstance(b, dict) else list(b)
    if len(va) < min_seeds or len(vb) < min_seeds:
        return "too few"
    if min(vb) > max(va):
        return "b>a"
    if max(vb) < min(va):
        return "b<a"
    return "overlap"


def mean(v: dict[int, float]) -> float:
    return float(np.mean(list(v.values()))) if v else math.nan


def fmt(x: float, nd: int = 2) -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{nd}f}"


@dataclass
class Verdict:
    claim: str
    verdict: str
    evidence: str
    numbers: dict = field(default_factory=dict)

    def line(self) -> str:
        return f"{self.claim}: **{self.verdict}** ({self.evidence})"


def _ordering_verdict(order: str, higher_is_claim: bool = True) -> str:
    if order == "b>a":
        return SUPPORTED if higher_is_claim else CONTRADICTED
    if order == "b<a":
        return CONTRADICTED if higher_is_claim else SUPPORTED
    return NOT_TESTABLE


def compare_wallclock(cur: pd.DataFrame, joint_exp: str, ik_exp: str, labels: tuple[str, str]) -> dict:
    """Success rate and return of the joint-control and RL-IK variants at their common horizon."""
    T = common_horizon(cur, [joint_exp, ik_exp])
    out = {"T_hours": T, "labels": labels}
    for metric in ("eval_is_success", "eval_return_mean"):
        a = values_at(cur, joint_exp, metric, T) if not math.isnan(T) else {}
        b = values_at(cur, ik_exp, metric, T) if not math.isnan(T) else {}
        out[metric] = {"joint": a, "ik": b, "order": rank_order(a, b)}
    return out


def verdict_faster(cmp: dict) -> list[Verdict]:
    """Figure 4.3: RL-IK reaches a task-solving policy sooner in wall-clock time, and is ahead in return."""
    jl, il = cmp["labels"]
    T = cmp["T_hours"]
    s, r = cmp["eval_is_success"], cmp["eval_return_mean"]
    sj, si = mean(s["joint"]), mean(s["ik"])
    ev = f"at T = {fmt(T, 3)} h: success {il} {fmt(si)} vs {jl} {fmt(sj)}"
    if math.isnan(T) or not s["joint"] or not s["ik"]:
        v1 = Verdict(f"{il} solves the task sooner than {jl}", NOT_TESTABLE, "one of the variants has no runs")
    elif s["order"] == "too few":
        v1 = Verdict(f"{il} solves the task sooner than {jl}", NOT_TESTABLE, f"{ev}; fewer than {MIN_SEEDS} seeds")
    elif si >= SOLVED and s["order"] == "b>a":
        v1 = Verdict(f"{il} solves the task sooner than {jl}", SUPPORTED, ev)
    elif sj >= SOLVED and sj >= si:
        v1 = Verdict(f"{il} solves the task sooner than {jl}", CONTRADICTED, ev)
    else:
        why = "no variant reaches a success rate of 0.5" if max(si, sj) < SOLVED else "seeds overlap"
        v1 = Verdict(f"{il} solves the task sooner than {jl}", NOT_TESTABLE, f"{ev}; {why}")
    rj, ri = mean(r["joint"]), mean(r["ik"])
    ev2 = f"return at T: {il} {fmt(ri)} vs {jl} {fmt(rj)} ({len(r['ik'])} vs {len(r['joint'])} seeds, {_order_words(r['order'], il, jl)})"
    v2 = Verdict(f"{il} has the higher return at equal wall-clock time", _ordering_verdict(r["order"]), ev2)
    return [v1, v2]


def verdict_td3(cmp: dict) -> list[Verdict]:
    """Figure 4.4: neither variant solves the task in the time; TD3-IK ends at a higher (suboptimal) return."""
    jl, il = cmp["labels"]
    T = cmp["T_hours"]
    s, r = cmp["eval_is_success"], cmp["eval_return_mean"]
    sj, si = mean(s["joint"]), mean(s["ik"])
    if math.isnan(T) or not s["joint"] or not s["ik"]:
        v1 = Verdict(f"neither {jl} nor {il} solves the task", NOT_TESTABLE, "one of the variants has no runs")
    elif s["order"] == "too few":
        v1 = Verdict(f"neither {jl} nor {il} solves the task", NOT_TESTABLE, f"fewer than {MIN_SEEDS} seeds")
    else:
        ev = f"success at T = {fmt(T, 3)} h: {il} {fmt(si)}, {jl} {fmt(sj)}; weak evidence: T is a small budget"
        v1 = Verdict(f"neither {jl} nor {il} solves the task", SUPPORTED if max(si, sj) < SOLVED else CONTRADICTED, ev)
    rj, ri = mean(r["joint"]), mean(r["ik"])
    ev2 = f"return at T: {il} {fmt(ri)} vs {jl} {fmt(rj)} ({_order_words(r['order'], il, jl)})"
    v2 = Verdict(f"{il} ends at a higher return than {jl}", _ordering_verdict(r["order"]), ev2)
    return [v1, v2]


def _order_words(order: str, b_label: str, a_label: str) -> str:
    return {"b>a": f"every {b_label} seed above every {a_label} seed", "b<a": f"every {b_label} seed below every {a_label} seed",
            "overlap": "seeds overlap", "too few": f"fewer than {MIN_SEEDS} seeds"}[order]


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


def verdict_terminations(cur: pd.DataFrame, naive_exp: str = REWARD_PAIR[0], shaped_exp: str = REWARD_PAIR[1]) -> list[Verdict]:
    """Section 2.1.4.2: under the naive reward the agent learns to end episodes early (by a crash, a
    time-out or a dropped cube) far more often than under the shaped reward, and its crashes are into
    the wall.

    Supported: at the end of training at least :data:`SUICIDE_RATE` of the naive runs' episodes end
    early, :data:`SUICIDE_MARGIN` more than under the shaped reward, every naive seed above every shaped
    seed. Contradicted: every naive seed below every shaped seed, or the naive runs improved their
    return in every seed (they learnt something) and still end early no more often than the shaped
    ones. Anything else: not testable at this budget.
    """
    naive = values_at(cur, naive_exp, "early_end_rate")
    shaped = values_at(cur, shaped_exp, "early_end_rate")
    out = []
    claim = "naive reward: the agent learns to end episodes early by crashing (suicide)"
    if not naive or not shaped:
        out.append(Verdict(claim, NOT_TESTABLE, "naive or shaped runs missing"))
    else:
        vn, vs = mean(naive), mean(shaped)
        first = values_at_first(cur, naive_exp, "early_end_rate")
        gain = {k: values_at(cur, naive_exp, "eval_return_mean").get(k, math.nan) - v
                for k, v in values_at_first(cur, naive_exp, "eval_return_mean").items()}
        learnt = bool(gain) and all(g > 0 for g in gain.values())
        ln = mean(values_at(cur, naive_exp, "eval_ep_len_mean"))
        ls = mean(values_at(cur, shaped_exp, "eval_ep_len_mean"))
        order = rank_order(shaped, naive)
        ev = (f"episodes ended early (crash, time-out, dropped cube) at the end of training: naive {fmt(vn)} "
              f"(first evaluations {fmt(mean(first))}) vs shaped {fmt(vs)}; moves per episode {fmt(ln, 1)} vs {fmt(ls, 1)}; "
              f"{_order_words(order, 'naive', 'shaped')}")
        if order == "too few":
            verdict = NOT_TESTABLE
        elif vn >= SUICIDE_RATE and vn - vs >= SUICIDE_MARGIN and order == "b>a":
            verdict = SUPPORTED
        elif order == "b<a" or (learnt and vn <= vs):
            verdict = CONTRADICTED
        else:
            verdict = NOT_TESTABLE
        out.append(Verdict(claim, verdict, ev, {"naive": naive, "shaped": shaped, "naive_first": first, "return_gain": gain}))
    claim = "naive reward: the crash is into the wall"
    shares = collision_shares(termination_table(cur, naive_exp)) if naive else {}
    if not shares:
        out.append(Verdict(claim, NOT_TESTABLE, "no collisions in the naive runs' last evaluations"))
    else:
        top = max(shares, key=shares.get)
        ev = "share of the naive runs' final collisions: " + ", ".join(f"{k} {fmt(v)}" for k, v in sorted(shares.items()))
        if top == "wall" and shares["wall"] >= 0.5:
            verdict = SUPPORTED
        elif top != "wall":
            verdict = CONTRADICTED
        else:
            verdict = NOT_TESTABLE
        out.append(Verdict(claim, verdict, ev, shares))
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


def verdict_smoothness(cur: pd.DataFrame, joint_exp: str, ik_exp: str, labels: tuple[str, str]) -> Verdict:
    """Section 4.3, advantage 2: RL-IK moves more smoothly. Judged on the dimensionless jerk of the
    trained policies' evaluation episodes (lower is smoother), at 240 Hz; the 20 Hz reading is reported
    beside it because the two can disagree (see the report)."""
    jl, il = labels
    a = values_at(cur, joint_exp, "eval_joint_log_dimensionless_jerk")
    b = values_at(cur, ik_exp, "eval_joint_log_dimensionless_jerk")
    a20 = values_at(cur, joint_exp, "eval_joint_log_dimensionless_jerk_20hz")
    b20 = values_at(cur, ik_exp, "eval_joint_log_dimensionless_jerk_20hz")
    claim = f"{il} moves more smoothly than {jl}"
    if not a or not b:
        return Verdict(claim, NOT_TESTABLE, "one of the variants has no runs")
    order, order20 = rank_order(a, b), rank_order(a20, b20)
    verdict = _ordering_verdict(order, higher_is_claim=False)
    ev = (f"log10 dimensionless jerk {il} {fmt(mean(b))} vs {jl} {fmt(mean(a))} at 240 Hz ({_order_words(order, il, jl)}); "
          f"at 20 Hz {fmt(mean(b20))} vs {fmt(mean(a20))} ({_order_words(order20, il, jl)})")
    if {order, order20} == {"b>a", "b<a"}:
        ev += "; the two rates disagree: the difference is in the low-level control, not in the commanded path"
    return Verdict(claim, verdict, ev, {"240hz": (a, b), "20hz": (a20, b20), "order_20hz": order20})
