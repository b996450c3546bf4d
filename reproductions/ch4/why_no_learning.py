"""The report section "Why no agent learns the task" (issue 37): each candidate cause of the claim arms'
and the searches' failure, the recorded experiment that tests it, the rule for its outcome (written in
``config.yaml`` before the runs) and what the records say.

Drawn from the records of ``why_observation``, ``why_exploration``, ``why_staged``, ``why_grasped_start``,
``why_combined`` (training arms: ppo_ik_t25 with one change each, seeds 200-202), ``why_budget`` (H5: the
combined setting at four times their moves), ``why_noise_dims`` and ``reward_order`` (no learner), and of
the claim arm ``ppo_ik`` as the training arms' baseline (at each arm's own budget) and for H5's slope; the
entries from unrecorded probes (H11-H15, H4 (c), H17) are :mod:`reproductions.ch4.why_probes`'s, and H16 is read
from the TD3-IK claim arm ``td3_ik_staged``. A
hypothesis whose runs have no records yet says so; a training arm with fewer than
:data:`harness.verdicts.MIN_RUNS` complete runs is "not resolved".
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from harness.aggregate import load_curves, load_records
from harness.report import ReportContext, md_table
from harness.verdicts import MIN_RUNS, t_interval, welch_interval
from reproductions.ch4 import common
from reproductions.ch4.grasp_rules import (
    RELEASE_CLIFF,
    descent_outcome,
    num,
    pct,
    placed_envs,
    release_outcome,
    tilt_outcome,
)
from reproductions.ch4.why_probes import LATE_PROBES, PROBE_HYPS

BASELINE = "ppo_ik"  # the claim arm: ppo_ik_t25 on the fixed start, transport over the wall, 49152 moves
# (experiment, hypothesis, what it changes), in reading order
ARMS = [
    ("why_observation", "H1", "relative observation (no branch cut) + VecNormalize on observations"),
    ("why_exploration", "H2", "initial std 0.05 on position, 0.37 on orientation and gripper"),
    ("why_staged", "H3", "staged reward in place of the shaped one"),
    ("why_grasped_start", "H4", "half the training resets from the scripted grasp (a departure from the thesis)"),
    ("why_combined", "H1+H2+H3", "all three faithful changes together"),
    ("why_budget", "H5 (b)", "H1+H2+H3 with four times the moves"),
    ("why_quiet", "H6 (b)", "why_budget's setting with quiet exploration: std 0.05 on position, roll and pitch"),
    ("why_raw", "H7 (a)", "why_quiet's setting without VecNormalize, the claim arm's budget"),
]
#: every experiment of the section (smoke and medium profiles only, on seeds no reported run uses)
EXPERIMENTS = tuple(a[0] for a in ARMS) + ("why_noise_dims", "reward_order", "why_landscape", "why_grasp_tilt",
                                                "why_closed_descent", "why_false_grip", "why_release")
#: H6's rule compares these blends (the first step from the zero action) under this noise and reward
LANDSCAPE_STEP = (0.0, 0.25)
LANDSCAPE_NOISE = "blend_perdim"
#: H5 (a)'s rule: a mean slope (return per 10k moves over a run's second half) whose interval lies below
#: this is "flat or falling": no rise that would matter within a thesis-scale budget
FLAT_SLOPE = 1.0
SLOPE_PER = 10_000
LEARNS_SHARE = 2 / 3  # of an arm's seeds that must reach a success rate >= common.SOLVED in some evaluation
NOISE_LEVEL = 0.15  # the std at which why_noise_dims compares the groups of dimensions
#: the claim arms on this section's reading: PPO-IK counts as solving the task there when its evaluation success
#: rate reaches common.SOLVED in some evaluation in at least TARGET_SEEDS of its TARGET_OF seeds
TARGET_SEEDS, TARGET_OF = 3, 5
SHAPED_OF = "ppo_ik_t25"


def _curves(ctx: ReportContext, experiment: str) -> pd.DataFrame:
    cur = load_curves(ctx.results_root, ctx.profile, ctx.chapter, experiment, complete_only=True)
    return cur.sort_values(["seed", "step"]) if not cur.empty and "step" in cur else cur


def _col(df: pd.DataFrame, name: str) -> pd.Series:
    return pd.to_numeric(df[name], errors="coerce").fillna(0.0) if name in df else pd.Series(0.0, index=df.index)


def arm_stats(cur: pd.DataFrame, budget: int | None = None) -> dict | None:
    """Per-seed outcomes of a training arm's complete runs (``budget``: only evaluations at or before that
    many moves): the best success rate of any evaluation, and the lift rate, crash rate, success rate and
    return over the last :data:`common.WINDOW` evaluations; None without runs."""
    if cur.empty:
        return None
    if budget is not None:
        cur = cur[pd.to_numeric(cur["step"]) <= budget]
    seeds = []
    for seed, run in cur.groupby("seed"):
        last = run.tail(common.WINDOW)
        seeds.append({"seed": int(seed), "moves": int(pd.to_numeric(run["step"]).max()),
                      "best_success": float(_col(run, "eval_is_success").max()),
                      "success_last": float(_col(last, "eval_is_success").mean()),
                      "lift_last": float(_col(last, "eval_cube_lifted").mean()),
                      "crash_last": float(_col(last, "eval_termination=collision").mean()),
                      "return_last": float(pd.to_numeric(last["eval_return_mean"]).mean())})
    if not seeds:
        return None
    df = pd.DataFrame(seeds)
    return {"runs": len(df), "moves": int(df["moves"].max()),
            "reached": int((df["best_success"] >= common.SOLVED).sum()),
            **{k: float(df[k].mean()) for k in ("best_success", "success_last", "lift_last", "crash_last", "return_last")}}


def first_lift_moves(cur: pd.DataFrame) -> list[int]:
    """Per seed (sorted): the moves of the first evaluation in which the cube was lifted (seeds that never
    lift it are left out)."""
    out = []
    for _, run in cur.groupby("seed") if not cur.empty else []:
        hit = run[_col(run, "eval_cube_lifted") > 0]
        if not hit.empty:
            out.append(int(pd.to_numeric(hit["step"]).min()))
    return sorted(out)


def late_slopes(cur: pd.DataFrame) -> list[float]:
    """Per seed: the least-squares slope of the evaluation return against moves over the run's second half
    (its last ``ceil(n / 2)`` evaluations), in return per :data:`SLOPE_PER` moves."""
    out = []
    for _, run in cur.groupby("seed") if not cur.empty else []:
        late = run.tail(math.ceil(len(run) / 2))
        x, y = pd.to_numeric(late["step"]).to_numpy(float), pd.to_numeric(late["eval_return_mean"]).to_numpy(float)
        if len(late) >= 2 and np.ptp(x) > 0:
            out.append(float(np.polyfit(x, y, 1)[0]) * SLOPE_PER)
    return out


def _ci(lo: float, hi: float, none: str = "none: no spread") -> str:
    """``[lo, hi]`` of a 95 % interval for the text, or ``none`` where there is no interval (NaN)."""
    return none if lo != lo else f"[{lo:+.2f}, {hi:+.2f}]"


def _by_interval(lo: float, hi: float, txt: str, above: str, below: str, below_at: float = 0.0) -> str:
    """A rule's outcome from its interval: ``above`` where it lies above 0, ``below`` where it lies below
    ``below_at``, else "not resolved" (also without an interval), with ``txt`` in brackets."""
    if lo > 0:
        return f"**{above}** ({txt})"
    if hi < below_at:
        return f"**{below}** ({txt})"
    return f"**not resolved** ({txt})"


def rising_outcome(slopes: list[float]) -> str:
    """H5 (a)'s rule (config.yaml, before the analysis): the one-arm Student-t 95 % interval of the mean
    late slope above 0: "still rising"; below :data:`FLAT_SLOPE`: "flat or falling"; else "not resolved"."""
    if len(slopes) < MIN_RUNS:
        return f"**not resolved** ({len(slopes)} of {MIN_RUNS} runs)"
    lo, hi = t_interval(slopes)
    ci = (f"mean slope {np.mean(slopes):+.2f} return per {SLOPE_PER:,} moves, 95 % CI "
          f"{_ci(lo, hi, 'none: identical runs')}, n = {len(slopes)}")
    return _by_interval(lo, hi, ci, "still rising", "flat or falling", below_at=FLAT_SLOPE)


def training_outcome(arm: dict | None, base_lift: float) -> str:
    """The training arms' rule (config.yaml, before the runs)."""
    if arm is None:
        return "**not run yet** (no complete records in this profile)"
    if arm["runs"] < MIN_RUNS:
        return f"**not resolved** ({arm['runs']} of {MIN_RUNS} runs)"
    if arm["reached"] >= math.ceil(LEARNS_SHARE * arm["runs"] - 1e-9):
        return "**learns the task**"
    if arm["lift_last"] > base_lift:
        return "**lifts more, does not learn**"
    return "**not shown at this budget**"


def noise_dims_outcome(cur: pd.DataFrame, env_labels: dict[str, str]) -> tuple[str, str]:
    """H2's scripted half: (outcome, the rates it rests on)."""
    if cur.empty:
        return "**not run yet** (no complete records in this profile)", ""
    at = cur[(pd.to_numeric(cur["noise"]) - NOISE_LEVEL).abs() < 1e-9]
    parts, ok, seen = [], True, 0
    for env, sub in at.groupby("env"):
        rate = {g: float(pd.to_numeric(r["success_rate"]).mean()) for g, r in sub.groupby("group")}
        if not {"position", "orientation", "gripper"} <= set(rate):
            continue
        seen += 1
        ok &= rate["position"] < 0.5 * rate["orientation"] and rate["position"] < 0.5 * rate["gripper"]
        parts.append(f"{env_labels.get(env, env)}: position {pct(rate['position'])}, orientation "
                     f"{pct(rate['orientation'])}, gripper {pct(rate['gripper'])}"
                     + (f", all {pct(rate['all'])}" if "all" in rate else ""))
    if seen < 2:
        return "**not resolved** (fewer than both starts recorded)", "; ".join(parts)
    return ("**confirmed**" if ok else "**ruled out**"), "; ".join(parts)


def _budget(ctx: ReportContext, experiment: str) -> int:
    """An arm's moves in this report's profile (0 where it has no such profile)."""
    prof = ctx.cfg["experiments"][experiment]["profiles"].get(ctx.profile) or {}
    return int(prof.get("total_timesteps", 0))


def _reward_envs(ctx: ReportContext, recs: pd.DataFrame) -> list[tuple[str, str, bool]]:
    """(env id, reward, fixed start) of the reward_order records, claim arms' reward first."""
    out = []
    for env in recs["env"].dropna().unique():
        kw = (ctx.cfg["envs"].get(env) or {}).get("kwargs") or {}
        out.append((env, kw.get("reward", "naive"), float(kw.get("start_region", 1.0)) == 0.0))
    return sorted(out, key=lambda t: (t[1] != "shaped", not t[2]))


def reward_section(ctx: ReportContext) -> tuple[str, list[str]]:
    """H3's first half: the outcome, and the table of returns (markdown lines)."""
    recs = load_records(ctx.results_root, ctx.profile, ctx.chapter, "reward_order")
    cur = _curves(ctx, "reward_order")
    if recs.empty or cur.empty:
        return "**not run yet** (no complete records in this profile)", []
    recs = recs[recs["state"] == "complete"]
    envs = _reward_envs(ctx, recs)
    order = {env: bool(r) for env, r in zip(recs["env"], recs["strict_order"])}
    shaped = [order[e] for e, rw, _ in envs if rw == "shaped"]
    staged = [order[e] for e, rw, _ in envs if rw == "staged"]
    if not shaped or not staged:
        outcome = "**not resolved** (both rewards are needed)"
    elif all(shaped):
        outcome = "**ruled out**"
    elif all(staged):
        outcome = "**confirmed**"
    else:
        outcome = "**not resolved** (the staged reward breaks the order too)"
    names = {e: (f"{'claim arms’ shaped reward (' + SHAPED_OF + ')' if rw == 'shaped' else 'staged reward'}, "
                 f"{'fixed start' if fixed else 'random start (mean of 5)'}") for e, rw, fixed in envs}
    policies = list(dict.fromkeys(cur["policy"]))
    rows = []
    for p in policies:
        row = [f"`{p}`"]
        for env, _, _ in envs:
            r = cur[(cur["env"] == env) & (cur["policy"] == p)]
            row.append(num(float(pd.to_numeric(r["return_mean"]).mean())) if not r.empty else "—")
        r = cur[cur["policy"] == p].iloc[0]
        row.append(f"{r.get('description', '')}; ends: {r.get('ends', '')}")
        rows.append(row)
    lines = ["", md_table(["policy"] + [names[e] for e, _, _ in envs] + ["what it does; how it ends"], rows), ""]
    broken = []
    for env, rw, _ in envs:
        if not order[env]:
            broken.append(f"{names[env]}: the order breaks"
                          + (f" ({_beaten_stops(cur[cur['env'] == env])})" if rw == "shaped" else ""))
    if broken:
        lines += ["; ".join(broken) + ".", ""]
    return outcome, lines


def last_returns(cur: pd.DataFrame, budget: int) -> list[float]:
    """Per seed: the mean evaluation return over the last :data:`common.WINDOW` evaluations at or before
    ``budget`` moves."""
    if cur.empty:
        return []
    cur = cur[pd.to_numeric(cur["step"]) <= budget]
    return [float(pd.to_numeric(run.tail(common.WINDOW)["eval_return_mean"]).mean()) for _, run in cur.groupby("seed")]


def normalize_outcome(raw: list[float], normed: list[float], budget: int) -> str:
    """H7 (b)'s rule (config.yaml, before the run): the return over the last evaluations at or before
    ``budget`` moves, without minus with VecNormalize, unpaired, Welch's 95 % interval."""
    if len(raw) < MIN_RUNS or len(normed) < MIN_RUNS:
        return f"**not resolved** ({len(raw)} and {len(normed)} of {MIN_RUNS} runs)"
    lo, hi = welch_interval(raw, normed)
    txt = (f"return at ≤ {budget:,} moves without − with VecNormalize {np.mean(raw) - np.mean(normed):+.2f}, 95 % CI "
           f"{_ci(lo, hi)}, n = {len(raw)}/{len(normed)}")
    return _by_interval(lo, hi, txt, "confirmed", "ruled out")


def landscape_step(cur: pd.DataFrame, env: str | None, algorithm: str) -> tuple[float, float, str] | None:
    """The paired difference of the return at blend 0.25 minus blend 0 (:data:`LANDSCAPE_STEP`) of one
    (noise, reward) path: its Student-t 95 % interval over the episodes and its text; None without both."""
    if cur.empty or env is None:
        return None
    sub = cur[(cur["algorithm"] == algorithm) & (cur["env"] == env)]
    by = {b: r.set_index("episode")["return"].astype(float) for b, r in sub.groupby(pd.to_numeric(sub["blend"]))}
    lo_b, hi_b = LANDSCAPE_STEP
    if lo_b not in by or hi_b not in by:
        return None
    d = (by[hi_b] - by[lo_b]).dropna()
    lo, hi = t_interval(d.to_numpy())
    txt = f"return at blend {hi_b:g} − blend {lo_b:g} {d.mean():+.2f}, 95 % CI {_ci(lo, hi)}, n = {len(d)} episodes paired"
    return lo, hi, txt


def landscape_outcome(cur: pd.DataFrame, staged_env: str | None, algorithm: str = LANDSCAPE_NOISE,
                      words: tuple[str, str] = ("confirmed", "ruled out")) -> str:
    """H6's rule (config.yaml, before the run) on ``algorithm``'s noise under the staged reward: ``words[0]``
    if the interval of :func:`landscape_step` lies below 0, ``words[1]`` if above, else "not resolved".
    The fix's rule (``blend_quiet``) reads the other way round: its words are given in that order."""
    if cur.empty or staged_env is None:
        return "**not run yet** (no complete records in this profile)"
    step = landscape_step(cur, staged_env, algorithm)
    if step is None:
        return "**not resolved** (the blends of the rule are missing)" if (cur["algorithm"] == algorithm).any() else \
            "**not run yet** (no complete records in this profile)"
    lo, hi, txt = step
    return _by_interval(lo, hi, txt, above=words[1], below=words[0])


def landscape_lines(ctx: ReportContext, cur: pd.DataFrame) -> tuple[str, list[str]]:
    """H6: the outcome, and a table of the noisy return, crash rate and lift rate along the path."""
    if cur.empty:
        return landscape_outcome(cur, None) + "; the fix, " + landscape_outcome(cur, None), []
    rewards = {e: (ctx.cfg["envs"].get(e) or {}).get("kwargs", {}).get("reward", "naive") for e in cur["env"].unique()}
    staged = next((e for e, r in rewards.items() if r == "staged"), None)
    crash = cur["termination"].astype(str).isin(["collision", "time_limit"])
    cur = cur.assign(crash=crash.astype(float), blend=pd.to_numeric(cur["blend"]))
    blends = sorted(cur["blend"].unique())
    algos = ctx.cfg["algorithms"]
    rows = []
    for (algo, env), sub in cur.groupby(["algorithm", "env"], sort=False):
        label = (f"{'staged reward' if rewards[env] == 'staged' else 'claim arms’ shaped reward (' + SHAPED_OF + ')'}, "
                 f"{algos.get(algo, {}).get('label', algo).split(', ')[-1]}")
        cells = []
        for b in blends:
            r = sub[sub["blend"] == b]
            cells.append("—" if r.empty else f"{r['return'].astype(float).mean():.2f} ({pct(r['crash'].mean())} crash, "
                         f"{pct(r['cube_lifted'].astype(float).mean())} lift)")
        rows.append([label, *cells])
    table = md_table(["reward, exploration noise"] + [f"blend {b:g}" for b in blends], rows)
    fix = landscape_outcome(cur, staged, "blend_quiet", ("it does not", "the fix removes the push"))
    zero = cur[cur["blend"] == 0.0].groupby("algorithm")["crash"].mean()
    falls = []  # the staged paths whose mean return falls below the zero action's at every blend short of 1
    for algo, sub in cur[cur["env"] == staged].groupby("algorithm"):
        m = sub.groupby("blend")["return"].apply(lambda r: r.astype(float).mean())
        inner = [b for b in m.index if 0.0 < b < 1.0]
        if 0.0 in m.index and inner and all(m[b] < m[0.0] for b in inner):
            falls.append(f"{algos.get(algo, {}).get('label', algo).split(', ')[-1]}: {m[0.0]:.2f} at 0, "
                         f"{min(m[b] for b in inner):.2f} at worst" + (f", {m[1.0]:.2f} at 1" if 1.0 in m.index else ""))
    crashes = ", ".join(f"{algos.get(a, {}).get('label', a).split(', ')[-1]} {pct(v)}" for a, v in zero.items())
    after: list[str] = []
    if len(zero):
        note = ("Read after the runs, not a rule's outcome: (1) how often the zero action's episodes crash or time out "
                f"under each exploration noise ({crashes}; the same moves under either reward): the noise a learner "
                "starts with decides how many of its training episodes end in the collision penalty, whatever it has "
                "learnt.")
        if falls:
            note += (" (2) The straight path ends where the scripted solution's last move goes, above the tray, so a "
                     "blend short of 1, which never grips, ends far from the cube: under the staged reward's potential "
                     "(its reach term counts where the episode ends) the path falls below the zero action's return at every "
                     f"blend short of 1 under {len(falls)} of the noises ({'; '.join(falls)}), with or without crashes. The path measures how the eight moves "
                     "must be found together, not the slope a learner sees at the zero action, which a training arm "
                     "tests (H6 (b)).")
        after = ["", note]
    return landscape_outcome(cur, staged) + "; the fix, " + fix, [*after, "", "H6's path, mean noisy return per blend (0: the zero action, 1: the "
                                                "scripted solution), with how many episodes crash or time out and lift "
                                                "the cube:", "", table, ""]


def _beaten_stops(cur: pd.DataFrame) -> str:
    """Which crashes return at least as much as which stopping policies (by mean return)."""
    from envs.panda.handwritten import CRASHES, ORDER

    ret = {p: float(pd.to_numeric(r["return_mean"]).mean()) for p, r in cur.groupby("policy")}
    out = []
    for c in CRASHES:
        beaten = [s for s in ORDER if s in ret and c in ret and ret[c] >= ret[s]]
        if beaten:
            out.append(f"`{c}` ≥ `{beaten[0]}`" + (f" and {len(beaten) - 1} stop(s) below it" if len(beaten) > 1 else ""))
    return ", ".join(out) or "the stops are out of order"


def _lift_and_end(run: pd.DataFrame) -> str:
    """One run's first lift and its state over its last evaluations, as the H9 (b) and H10 (b) texts give them."""
    lift = first_lift_moves(run)
    a = arm_stats(run)
    return ("first lift at " + (f"{lift[0]:,} moves" if lift else "no evaluation")
            + f"; over its last 3 evaluations of {a['moves']:,} moves lift rate {pct(a['lift_last'])}, "
            f"return {num(a['return_last'])}, best success {pct(a['best_success'])}")


def one_hour_text(cur: pd.DataFrame) -> str:
    """H10 (b), read from ``why_one_hour``'s run (no rule): where the claim arm stood after its hour."""
    if cur.empty:
        return "not run yet"
    return "; ".join(f"seed {seed}: {_lift_and_end(run)}" for seed, run in cur.groupby("seed"))


GRIP_RETURN = 0.9  # an evaluation return at or above this under the staged reward reaches at least the grip stage


def false_grip_text(cur: pd.DataFrame) -> str:
    """H9 (b), read from ``why_false_grip``'s run (no rule): the moves of its first evaluation at the grip stage's
    return, of its first lift, and its state at the end."""
    if cur.empty:
        return "not run yet"
    parts = []
    for seed, run in cur.groupby("seed"):
        steps = pd.to_numeric(run["step"])
        grip = steps[pd.to_numeric(run["eval_return_mean"]) >= GRIP_RETURN]
        parts.append(f"seed {seed}: return at the grip stage's level (≥ {GRIP_RETURN:g}) from "
                     + (f"{int(grip.min()):,} moves" if not grip.empty else "no evaluation") + ", "
                     + _lift_and_end(run))
    return "; ".join(parts)


def _row(label: str, a: dict | None, runs: str | None = None) -> list[str]:
    """A row of the section's arm tables (``runs``: the runs column's text, else the count of runs)."""
    if a is None:
        return [label, runs or "0", "—", "—", "—", "—", "—", "—"]
    return [label, runs or str(a["runs"]), f"{a['moves']:,}", f"{a['reached']} of {a['runs']}", pct(a["best_success"]),
            pct(a["lift_last"]), pct(a["crash_last"]), num(a["return_last"])]


ARM_HEADER = ["arm", "runs", "moves", f"seeds with success ≥ {common.SOLVED} in some evaluation",
              "best success (mean of seeds)", "cube lifted, last 3 evaluations", "crash, last 3 evaluations",
              "return, last 3 evaluations (own reward)"]


def target_outcome(reached: int, complete: int, planned: int) -> str:
    """The claim arms' target on PPO-IK (:data:`TARGET_SEEDS` of :data:`TARGET_OF` seeds reach a success rate
    ≥ common.SOLVED in some evaluation), from ``reached`` of ``complete`` runs of the ``planned`` ones."""
    if reached >= TARGET_SEEDS:
        return f"**met** ({reached} of {complete} complete seeds)"
    if reached + (planned - complete) < TARGET_SEEDS:
        return f"**not met** ({reached} of {complete} complete seeds; the {planned - complete} to run cannot change it)"
    return (f"**open**: {reached} of {complete} complete seeds so far, {planned - complete} of {planned} still to "
            "run")


def claim_arm_lines(ctx: ReportContext) -> list[str]:
    """The claim arms on this section's reading (``common.STAGED_PAIRS``), each with its runs so far, and
    PPO-IK's target; empty where the profile defines none of them."""
    arms = [e for pair in common.STAGED_PAIRS.values() for e in reversed(pair) if common.defined_runs(ctx, e)]
    if not arms:
        return []
    rows, stats = [], {}
    for e in arms:
        stats[e] = arm_stats(_curves(ctx, e))
        done = stats[e]["runs"] if stats[e] else 0
        rows.append(_row(f"`{e}`", stats[e], f"{done} of {common.defined_runs(ctx, e)}"))
    ik = common.STAGED_PAIRS["Fig 4.3"][1]
    planned = common.defined_runs(ctx, ik)
    a = stats.get(ik)
    reached, complete = (a["reached"], a["runs"]) if a else (0, 0)
    if planned >= TARGET_OF:
        target = target_outcome(reached, complete, planned)
    else:  # a smaller profile: the target is the claim profile's, so only the count is given
        target = (f"not judged on this profile's {planned} seed(s) ({reached} of {complete} complete seeds reach it; "
                  "the medium profile runs the 5)")
    return ["", "### The claim arms on this reading", "",
            "The fixes this section confirmed, for every variant alike: the staged reward (H3), the relative "
            "observation (H1), no VecNormalize (H7), a grip only with the cube between the fingers (H9), a placed stage "
            "(H10) and, on the IK env, quiet exploration (H6, H2); and, on the IK env, H11's fix (the gripper's open "
            "command kept in reach), which these arms test; each variant "
            "otherwise with its search's best setting, as the first claim arms. Figures 4.3/4.4, the smoothness and "
            f"the terminations are drawn from them once they have records. The target, fixed before their runs: PPO-IK's evaluation success rate reaches {common.SOLVED} in some evaluation in at least "
            f"{TARGET_SEEDS} of its {TARGET_OF} seeds: {target}.", "",
            md_table(ARM_HEADER, rows), ""]


TRUST_ARM, TRUST_OF = "td3_ik_staged", 3  # H16's arm and the seeds its rule counts


def trust_region_outcome(cur: pd.DataFrame, planned: int) -> str:
    """H16's rule (config.yaml, written before the arm's first run): "supported" if some evaluation succeeds in
    ≥ common.SOLVED of its episodes in ≥ 2 of 3 seeds; "not supported" if no evaluation of any seed succeeds once;
    else "not resolved". Counted over the complete runs; "open" until every seed is complete, unless supported."""
    a = arm_stats(cur)
    if planned < TRUST_OF:
        return f"not judged on this profile's {planned} seed(s) (the medium profile runs {TRUST_OF})"
    if a is None:
        return "**not run yet** (no complete records in this profile)"
    best = float(_col(cur, "eval_is_success").max())
    txt = (f"{a['reached']} of {a['runs']} complete seeds reach {common.SOLVED} in some evaluation, the best "
           f"evaluation's success {pct(best)}; over the last 3 evaluations the cube is lifted in {pct(a['lift_last'])}"
           f" and the return is {num(a['return_last'])}, mean of seeds")
    need = math.ceil(LEARNS_SHARE * TRUST_OF - 1e-9)
    if a["reached"] >= need:
        return f"**supported** ({txt})"
    if a["runs"] < planned:  # a seed still to run could still change "not supported" or "not resolved"
        return f"**open**, {a['runs']} of {planned} seeds complete ({txt})"
    return f"**{'not supported' if best == 0 else 'not resolved'}** ({txt})"


def trust_premise(cur: pd.DataFrame, ref: pd.DataFrame) -> str:
    """Whether H16's arm reached the fixed point its hypothesis is about: the share of its evaluations (complete
    runs) that lift the cube against PPO-IK's claim arm's (``ref``); empty when either has no runs."""
    if cur.empty or ref.empty:
        return ""
    own, base = float(_col(cur, "eval_cube_lifted").mean()), float(_col(ref, "eval_cube_lifted").mean())
    txt = f"TD3-IK's evaluations lift the cube in {pct(own)} of their episodes, PPO-IK's (`ppo_ik_staged`) in {pct(base)}"
    if own < base / 2:
        return (f"; {txt}: TD3-IK rarely reaches the lifted fixed point the hypothesis is about, so this outcome "
                "says little about the crossing")
    return f"; {txt}"


def section(ctx: ReportContext) -> str:
    """The markdown of the section (empty when none of its experiments has records)."""
    recs = load_records(ctx.results_root, ctx.profile, ctx.chapter)
    if recs.empty or not recs["experiment"].isin(EXPERIMENTS).any():
        return ""
    budgets = {e: _budget(ctx, e) for e, _, _ in ARMS}
    screen = budgets["why_combined"] or max(budgets.values())  # the screening budget of H1-H4's arms
    base_cur = _curves(ctx, BASELINE)
    base_all = arm_stats(base_cur)
    lifts = first_lift_moves(base_cur)
    base_at = {b: arm_stats(base_cur, budget=b) for b in sorted(set(budgets.values()))}
    base_lift = {b: (a["lift_last"] if a else float("nan")) for b, a in base_at.items()}
    arms = {e: arm_stats(_curves(ctx, e)) for e, _, _ in ARMS}

    rows = [_row(f"baseline: claim arm `{BASELINE}`, whole run", base_all)]
    rows += [_row(f"baseline: claim arm `{BASELINE}`, evaluations at ≤ {b:,} moves", a) for b, a in base_at.items()]
    rows += [_row(f"{h}: `{e}` ({what})", arms[e]) for e, h, what in ARMS]
    lines = ["", "## Why no agent learns the task", "",
             "The first medium claim arms (shaped reward) and 167 search trials never succeed once. Each candidate cause below names the "
             "runs that test it, on seeds no reported run uses (200-202), and the rule for its outcome, written in "
             "`config.yaml` before the runs; the outcome is computed from the records "
             "(`reproductions/ch4/why_no_learning.py`). The training arms are `ppo_ik_t25` (the claim arms' PPO-IK "
             f"setting) on the claim arms' task (fixed start, transport over the wall) with one change each and "
             f"{screen:,} moves (a screening budget), evaluated from the task's start; their baseline is "
             "the claim arm itself at the same number of moves. Training-arm rule: **learns the task** if at least "
             f"2 of its 3 seeds reach a success rate ≥ {common.SOLVED} in some evaluation; else **lifts more, does "
             "not learn** if its lift rate over the last 3 evaluations is above the claim arm's over its last 3 "
             "evaluations at or before the arm's budget ("
             + ", ".join(f"{pct(v)} at ≤ {b:,} moves" for b, v in base_lift.items())
             + f"); else **not shown at this budget**; with fewer than {MIN_RUNS} runs, **not resolved**. The "
             "returns are each arm's own reward (not comparable across rewards).", "",
             md_table(ARM_HEADER, rows), ""]
    labels = {e: (ctx.cfg["envs"].get(e) or {}).get("label", e) for e in ctx.cfg["envs"]}
    nd_outcome, nd_rates = noise_dims_outcome(_curves(ctx, "why_noise_dims"), labels)
    rw_outcome, rw_lines = reward_section(ctx)
    land_outcome, land_lines = landscape_lines(ctx, _curves(ctx, "why_landscape"))
    tilt_out, tilt_rates = tilt_outcome(_curves(ctx, "why_grasp_tilt"))
    descent_out, descent_lines = descent_outcome(_curves(ctx, "why_closed_descent"))
    release_out, release_lines = release_outcome(_curves(ctx, "why_release"), placed_envs(ctx.cfg))

    def out(e: str) -> str:
        return training_outcome(arms[e], base_lift.get(budgets[e], float("nan")))

    hyps = [
        ("H1, the observation.", "The default observation's TCP roll sits at ±π for the top-down grasp, so it "
         "jumps by 2π between moves of the scripted solution, and it has no "
         "relative vectors and no grasp flag. The `relative` observation (`envs/panda/observation.py`, both envs) "
         "has none of that (tested: no entry jumps by π or more along the scripted episodes; a 1e-3 change of the "
         "TCP pose moves it by less than 1e-2; the grasp flag is 1 while held, 0 on the table).",
         f"`why_observation` by the training-arm rule: {out('why_observation')}."),
        ("H2, exploration per dimension.", "The solution's basin is narrow in position, wide in orientation, and "
         "PPO's one std for all dimensions explores position at the orientation's scale.",
         f"(a) `why_noise_dims`, the scripted solution with noise of std {NOISE_LEVEL} on one group of dimensions: "
         "**confirmed** (position is the narrow dimension) if on both starts position-only noise succeeds less than "
         f"half as often as orientation-only and as gripper-only noise: {nd_outcome}"
         + (f" ({nd_rates})" if nd_rates else "") + ". (b) `why_exploration` by the training-arm rule: "
         f"{out('why_exploration')}."),
        ("H3, the reward's geometry.", "The shaped reward's one-off bonuses and progress terms are kept whatever "
         "follows, so crashes late in the task return more than the stops before them, and a learner's plateaus "
         "(hover, grip, lift) are not ordered by progress.",
         "(a) `reward_order`, hand-written policies: **confirmed** if under the claim arms' reward the strict order "
         "success > carry over the tray and hold > carry over the wall and hold > grasp and hold > grip > hover > "
         f"every crash fails on some start, and under the staged reward it holds on every start: {rw_outcome}. "
         f"(b) `why_staged` by the training-arm rule: {out('why_staged')}."),
        ("H4, where episodes start (a separate reading, a departure from the thesis).", "After the grasp the task "
         "is easy; the grasp is the needle, and starting half the training episodes from it lets the learner see "
         "what follows.", f"`why_grasped_start` by the training-arm rule (evaluated from the task's start): "
         f"{out('why_grasped_start')}."),
        ("H1 + H2 + H3 together.", "The three faithful changes are needed together.",
         f"`why_combined` by the training-arm rule: {out('why_combined')}."),
        ("H5, budget (asked only after the others).", "The claim arm's hour is too short: its curve is still "
         "rising at the end. For scale: its seeds first lift the cube in an evaluation at "
         + (", ".join(f"{m:,}" for m in lifts) + " moves" if lifts else "no evaluation")
         + f" ({len(lifts)} of {base_all['runs'] if base_all else 0} seeds).",
         "(a) no new runs: per seed the least-squares slope of the claim arm's evaluation return over the second "
         f"half of its run; **still rising** if the Student-t 95 % interval of the mean slope lies above 0, **flat "
         f"or falling** if it lies below {FLAT_SLOPE:g} return per {SLOPE_PER:,} moves, else **not resolved**: "
         f"{rising_outcome(late_slopes(base_cur))}. (b) `why_budget`, the H1+H2+H3 setting with "
         f"{budgets['why_budget']:,} moves, by the training-arm rule: {out('why_budget')}."),
        ("H6, the landscape an exploring learner sees.", "Found from H5's runs, whose deterministic policy drifts "
         "away from progress: under the staged reward's heavy crash penalty every step from the zero action towards "
         "the cube loses return under exploration noise (noisy targets near the cube and the table crash), so a "
         "policy-gradient learner is pushed away from the cube however long it trains.",
         "`why_landscape` (no learner), the noisy return along the straight path in action space from the zero action "
         "(an untrained policy's mean) to the scripted solution, 30 episodes per point paired across points: "
         "**confirmed** if under the staged reward with the per-dimension noise (the arms of `why_combined` and "
         "`why_budget`) the return at blend 0.25 minus blend 0 has its Student-t 95 % interval below 0, **ruled out** "
         "if above, else **not resolved**; the fix candidate `blend_quiet` (std 0.05 on position, roll and pitch, "
         "0.135 on yaw, 0.37 on the gripper) on the same path, with the rule read the other way round (**the fix "
         f"removes the push** if that interval lies above 0, **it does not** if below): {land_outcome}. (b) `why_quiet`, `why_budget`'s setting with quiet "
         f"exploration, by the training-arm rule: {out('why_quiet')}."),
        ("H7, VecNormalize on a fixed start.", "Found after H6 (b)'s runs, by short unrecorded probes on seed 0 "
         "(with the quiet std the policy's last move came closer to the cube without VecNormalize on either "
         "observation, not with it): on the fixed start the resting cube's pose entries barely vary (a running std "
         "of about 3e-4 in `why_quiet`'s saved statistics), so VecNormalize scales the cube's physics jitter up to "
         "unit size and a nudge of the cube to its clip value: the policy's inputs are noise.",
         f"(a) `why_raw`, `why_quiet`'s setting without VecNormalize and with {budgets['why_raw']:,} moves, by the "
         f"training-arm rule: {out('why_raw')}. (b) the return over the last 3 evaluations at or before "
         f"{budgets['why_quiet']:,} moves, `why_raw` − `why_quiet` (same reward; unpaired, Welch's 95 % interval): "
         "**confirmed** if the interval lies above 0, **ruled out** if below, else **not resolved**: "
         + normalize_outcome(last_returns(_curves(ctx, "why_raw"), budgets["why_quiet"]),
                             last_returns(_curves(ctx, "why_quiet"), budgets["why_quiet"]), budgets["why_quiet"]) + "."),
        ("H8, a tilted grasp.", "Found while the claim arm on this reading ran, by an unrecorded probe of "
         "`ppo_ik_staged`'s first seed at about 100k moves: its policy returns about 1.0 (the grip stage) from 37k "
         "moves on, gripping with roll and pitch about 10 and 8 degrees off top-down, and raising its own grip pose "
         "loses the grip. Hypothesis: the grip stage pays for a tilted grasp from which no lift holds.",
         "`why_grasp_tilt` (no learner), the scripted grasp with its roll or pitch tilted, then a 5 cm lift under "
         "the quiet noise, 20 episodes per angle: **confirmed** if on some axis an angle reaches the grip stage in "
         "≥ 80 % of the episodes and holds the cube after the lift in ≤ 20 %, while the level grasp holds it in "
         "≥ 80 %; **ruled out** if wherever the grip is reached in ≥ 80 % the cube is held in ≥ 50 %; else **not "
         f"resolved**: {tilt_out}" + (f" ({tilt_rates})" if tilt_rates else "") + "."),
        ("H9, a false grip.", "After H8: the same rollout closes the gripper a move early, 2.5 cm above the cube's "
         "top, and descends with it closed; the grip stage registers there. Hypothesis: the grip check (gripper "
         "closed, both fingers touching the cube) also holds for closed fingers pressed onto the cube's top, a "
         "grip from which no lift can follow.",
         "`why_closed_descent` (no learner), the gripper closed above the cube or open, down to heights above the "
         "scripted grasp, then a 5 cm lift under the quiet noise, 20 episodes per case: **confirmed** if at some "
         "height the closed descent reaches the grip stage in ≥ 80 % of the episodes and holds the cube after the "
         "lift in ≤ 20 %, while the open descent at the scripted height holds it in ≥ 80 %; **ruled out** if the "
         f"closed descent reaches the grip stage in ≤ 20 % at every height; else **not resolved**: {descent_out} "
         "(table below). (b) Read from a record, no rule: `why_false_grip`, the PPO-IK claim arm's first run on "
         "this reading before the fix (`grip_check` \"touch\"): " + false_grip_text(_curves(ctx, "why_false_grip"))
         + ". The fix, `grip_check` \"between\" (a grip needs the fingers at least half the cube's width apart), "
         "is tested (`tests/test_panda_root_cause.py`) and every claim arm on this reading uses it."),
        ("H10, a release cliff.", "Found from the claim arm's first run with H9's fix (kept as `why_one_hour`, "
         "read below) by an unrecorded probe: trained on from its final model for another 120k moves, it rose from "
         "return 4.02 to about 5.5, the carry stage's ceiling, and stayed there, holding the cube low inside the "
         "tray with the gripper pitched about 13°. Opened there, one finger stays on the cube, so the success state "
         "(at rest, no finger touching) is not reached, and the open gripper with the cube in the tray is in the "
         "reach stage: the release move pays about -5.9 where holding pays -0.1; opened a move earlier and then "
         "moved up, the same policy succeeds (return 8.6). Hypothesis: from the carry plateau the release is a "
         "cliff, not a step.",
         "`why_release` (no learner), the scripted carry, then a release in the tray with the pitch tilted and at "
         "heights above the scripted release, under the quiet noise, and a move up, 20 episodes per case, on the "
         "claim arms' env and on the same env with a placed stage (the gripper open with the cube inside the tray, "
         "8.5, between carry 7 and success 10), the same noise draws: **confirmed** if on the claim arms' env some "
         "case leaves the cube inside the tray in ≥ 80 % of the episodes, reaches success in the release move in "
         f"≤ 20 %, and its release move's mean reward is below {RELEASE_CLIFF:g}, while with the placed stage the "
         "same case's is above 0; **ruled out** if every case that leaves the cube inside the tray in ≥ 80 % "
         f"reaches success in the release move in ≥ 80 %; else **not resolved**: {release_out} (table below). (b) "
         "Read from a record, no rule: `why_one_hour`, the claim arm with H9's fix after the first arms' hour: "
         + one_hour_text(_curves(ctx, "why_one_hour")) + ". The fix, the placed stage (`StagedReward.place`), is "
         "tested (`tests/test_panda_root_cause.py`) and every claim arm on this reading uses it."),
        *PROBE_HYPS,
        ("H16, the trust region.", "After H13-H15 and H4 (c): PPO-IK's policy settles at a fixed point in front "
         "of the wall, and success needs a few large changes of the mean there (the 17 cm crossing, about 9 std). "
         "PPO's clipped update moves the mean a fraction of a std per update, and the std must stay small for the "
         "grasp. TD3's actor follows the critic's gradient with no trust region.",
         f"the TD3-IK claim arm `{TRUST_ARM}` (below), the same task, reward and exploration scale: **supported** "
         f"if some evaluation succeeds in ≥ {common.SOLVED} of its episodes in at least 2 of 3 seeds, **not "
         "supported** if no evaluation of any seed succeeds once, else **not resolved**; a support would not "
         "confirm it, as TD3 differs from PPO in more than the trust region (off-policy, a learnt critic). Outcome: "
         + trust_region_outcome(_curves(ctx, TRUST_ARM), common.defined_runs(ctx, TRUST_ARM))
         + trust_premise(_curves(ctx, TRUST_ARM), _curves(ctx, "ppo_ik_staged")) + "."),
        *LATE_PROBES,
    ]
    for i, (name, what, test) in enumerate(hyps, 1):
        lines.append(f"{i}. **{name}** {what}" + (f" Test and outcome: {test}" if test else ""))
    lines += rw_lines + land_lines + descent_lines + release_lines + claim_arm_lines(ctx)
    return "\n".join(lines) + "\n"
