"""How narrow the task is (not in the thesis): the scripted 8-move solution with Gaussian noise of std S
on every action, its success and lift rates against S, on the fixed and the random start.

The records are the ``narrowness`` experiment's (a harness task, :func:`reproductions.ch4.task.noise_sweep`):
one curve row per noise level, every level on the same episodes' starts and noise draws. The rates get
Wilson 95 % intervals over the level's episodes. The searches' exploration scales are drawn beside the
curves (read from ``config.yaml``): PPO's initial policy std, ``exp(log_std_init)``, and TD3's Gaussian
action noise, both in the same action units (actions lie in [-1, 1], the noise is added before the clip).

How to read it: the noise is added to the *solution*, so the curve is the width of the solution's basin,
what a policy whose mean had already found the solution could afford to explore. A policy that explores
more widely than the curve allows succeeds too rarely by chance to be taught by its successes; one that
explores less must first find the grasp with that little noise.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from harness import plotting
from harness.aggregate import load_curves
from harness.records import write_csv_atomic
from harness.report import Artefact, ReportContext
from reproductions.ch4 import common

ID = "Narrowness"
TITLE = "How narrow the task is: the scripted solution's success under action noise (not in the thesis)"
EXPERIMENT = "narrowness"
Z95 = 1.959963984540054


def wilson(successes: float, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (95 % by default)."""
    if n <= 0:
        return float("nan"), float("nan")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def _is_ik_search(cfg: dict, name: str) -> bool:
    """Whether every experiment that runs search ``name``'s trials runs them on the RL-IK env (the noise
    of this artefact is in the IK env's action units; a joint-control action is another space)."""
    envs = []
    for exp in cfg.get("experiments", {}).values():
        algos = exp.get("algorithms", [])
        if any(a == name or ((cfg["algorithms"].get(a) or {}).get("search") or {}).get("name") == name for a in algos):
            envs += exp.get("envs", [])
    return bool(envs) and all(common.is_ik_env(cfg, e) for e in envs)


def exploration_scales(cfg: dict) -> list[dict]:
    """The RL-IK searches' exploration scales in action units, each search's drawn range.

    PPO: ``hyperparams.policy_kwargs.log_std_init`` drawn uniform in [a, b] gives an initial std in
    [exp(a), exp(b)]. TD3: ``hyperparams.action_noise.sigma`` drawn uniform in [a, b]."""
    out = []
    for name, spec in (cfg.get("searches") or {}).items():
        if not _is_ik_search(cfg, name):
            continue
        space = spec.get("space") or {}
        log_std = (space.get("hyperparams.policy_kwargs.log_std_init") or {}).get("uniform")
        if log_std:
            out.append({"search": name, "what": "initial policy std", "lo": math.exp(log_std[0]), "hi": math.exp(log_std[1])})
        sigma = (space.get("hyperparams.action_noise.sigma") or {}).get("uniform")
        if sigma:
            out.append({"search": name, "what": "action noise σ", "lo": float(sigma[0]), "hi": float(sigma[1])})
    return out


def level_rows(cur: pd.DataFrame) -> pd.DataFrame:
    """One row per (env, noise level) with the rates, their Wilson intervals and the termination shares."""
    rows = []
    for (env, noise), g in cur.groupby(["env", "noise"]):
        r = g.iloc[0]
        n = int(r["episodes"])
        row = {"env": env, "noise": float(noise), "episodes": n,
               "success_rate": float(r["success_rate"]), "lift_rate": float(r["lift_rate"])}
        for rate in ("success", "lift"):
            row[f"{rate}_lo"], row[f"{rate}_hi"] = wilson(round(row[f"{rate}_rate"] * n), n)
        for c in sorted(c for c in g.columns if c.startswith("termination=")):
            row[c] = float(np.nan_to_num(r[c])) / n
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["env", "noise"]).reset_index(drop=True)


def exploration_of(row: dict) -> tuple[str, float] | None:
    """A search trial's exploration scale in action units, from its drawn values (a :func:`search.trial_rows`
    row): PPO's initial policy std exp(log_std_init), or TD3's action noise σ; None if it drew neither."""
    if row.get("policy_kwargs.log_std_init") is not None:
        return "initial policy std", math.exp(float(row["policy_kwargs.log_std_init"]))
    if row.get("action_noise.sigma") is not None:
        return "action noise σ", float(row["action_noise.sigma"])
    return None


def success_at(levels: pd.DataFrame, env: str, noise: float) -> float:
    """The scripted solution's success rate on ``env`` at noise std ``noise``, interpolated linearly between
    the measured levels (NaN outside them or without records of ``env``)."""
    d = levels[levels["env"] == env].sort_values("noise")
    if d.empty or not d["noise"].min() <= noise <= d["noise"].max():
        return float("nan")
    return float(np.interp(noise, d["noise"], d["success_rate"]))


def is_fixed_start(cfg: dict, env_id: str) -> bool:
    """Whether ``env_id``'s cube starts at the same place every episode (``start_region: 0``)."""
    return float(((cfg["envs"].get(env_id) or {}).get("kwargs") or {}).get("start_region", 1.0)) == 0.0


def matching_env(cfg: dict, env_id: str) -> str | None:
    """The narrowness env with the same start reading as ``env_id`` (fixed or drawn from the region)."""
    for e in cfg["experiments"].get(EXPERIMENT, {}).get("envs", []):
        if is_fixed_start(cfg, e) == is_fixed_start(cfg, env_id):
            return e
    return None


def load_levels(ctx: ReportContext) -> pd.DataFrame:
    cur = load_curves(ctx.results_root, ctx.profile, ctx.chapter, EXPERIMENT, complete_only=True)
    return pd.DataFrame() if cur.empty or "noise" not in cur else level_rows(cur)


def build(ctx: ReportContext) -> Artefact:
    levels = load_levels(ctx)
    if levels.empty:
        return Artefact(ID, TITLE, "not run",
                        markdown=f"No records of `{EXPERIMENT}` at this profile "
                                 f"(`python -m harness run ch4/{EXPERIMENT} --profile {ctx.profile}`).")
    import matplotlib.pyplot as plt

    envs = [e for e in ctx.cfg["experiments"][EXPERIMENT]["envs"] if e in set(levels["env"])]
    scales = exploration_scales(ctx.cfg)
    plotting.style()
    fig, axes = plt.subplots(1, len(envs), figsize=(5.2 * len(envs), 3.6), squeeze=False, sharey=True)
    shades = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd"]
    for ax, env in zip(axes[0], envs):
        d = levels[levels["env"] == env]
        x = d["noise"].to_numpy()
        for rate, color, name in (("success", "#d62728", "success"), ("lift", "#555555", "cube lifted")):
            ax.plot(x, d[f"{rate}_rate"], "-o", ms=3, color=color, label=name)
            ax.fill_between(x, d[f"{rate}_lo"], d[f"{rate}_hi"], color=color, alpha=0.15, lw=0)
        for k, sc in enumerate(scales):  # below the curves: the range each search drew its exploration from
            y = -0.06 - 0.07 * k
            ax.fill_between([sc["lo"], sc["hi"]], y - 0.025, y + 0.025, color=shades[k % len(shades)], alpha=0.7, lw=0,
                            label=f"{sc['search']} search: {sc['what']}")
        ax.set_xscale("symlog", linthresh=0.01)
        ax.set_xlim(0, max(0.5, float(x.max()) * 1.1))
        ax.set_ylim(-0.04 - 0.07 * len(scales), 1.02)
        ax.set_yticks([0.0, 0.25, 0.5, 0.75, 1.0])
        ax.set_xlabel("std of the noise on every action (action units; actions in [-1, 1])")
        ax.set_title((ctx.cfg["envs"].get(env) or {}).get("label", env), fontsize=8)
    axes[0][0].set_ylabel(f"share of {int(levels['episodes'].iloc[0])} episodes")
    axes[0][-1].legend(loc="upper right", fontsize=6)
    files = plotting.save(fig, ctx.figures_dir / "narrowness")
    table = ctx.tables_dir / "narrowness.csv"
    write_csv_atomic(table, levels.to_dict("records"))
    files.append(table)

    header = ["env", "noise std", "episodes", "success [95 % CI]", "cube lifted [95 % CI]",
              *[f"ends: {c.split('=', 1)[1]}" for c in levels.columns if c.startswith("termination=")]]
    md = [f"The scripted 8-move solution (`envs/panda/check_scripted.py`) with Gaussian noise on every action, "
          f"{int(levels['episodes'].iloc[0])} episodes a level, every level on the same episodes' starts and noise "
          "draws (`tables/narrowness.csv`; intervals are Wilson 95 % intervals over the episodes; the termination "
          "columns are shares of the episodes). The noise is added to the solution itself, so the curve is the width "
          "of the solution's basin: how much a policy whose mean had found the solution could still explore. "
          "The bars below the curves are the ranges the RL-IK searches drew their exploration scales from "
          "(`config.yaml`: PPO's initial policy std, exp(log_std_init), and TD3's action noise σ).", "",
          "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    term_cols = [c for c in levels.columns if c.startswith("termination=")]
    for _, r in levels.iterrows():
        md.append(f"| {(ctx.cfg['envs'].get(r['env']) or {}).get('label', r['env'])} | {r['noise']:g} | {r['episodes']} | "
                  f"{r['success_rate']:.2f} [{r['success_lo']:.2f}, {r['success_hi']:.2f}] | "
                  f"{r['lift_rate']:.2f} [{r['lift_lo']:.2f}, {r['lift_hi']:.2f}] | "
                  + " | ".join(f"{r[c]:.2f}" for c in term_cols) + " |")
    md.append("")
    # the one-line summary: where the solution's success falls below one half, on each start
    parts = []
    for env in envs:
        d = levels[levels["env"] == env]
        below = d[d["success_rate"] < common.SOLVED]
        first = f"{below['noise'].iloc[0]:g}" if not below.empty else "none of the levels"
        label = (ctx.cfg["envs"].get(env) or {}).get("label", env)
        parts.append(f"{label}: success below {common.SOLVED} from noise {first}")
    status = "generated" if len(envs) == len(ctx.cfg["experiments"][EXPERIMENT]["envs"]) else "partial"
    return Artefact(ID, TITLE, status, files=files, budget=f"{int(levels['episodes'].iloc[0])} episodes a level, "
                                                         f"{levels['noise'].nunique()} levels",
                    ours="; ".join(parts), markdown="\n".join(md))
