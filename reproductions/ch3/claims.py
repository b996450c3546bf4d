"""The chapter's stated results (thesis 3.5.3), each put to a test that can fail, with a verdict.

Per run two numbers are read from its evaluation curve (deterministic policy, separately seeded env):

* **final**: the mean of its last :data:`LAST_EVALS` evaluations (the end of training, less noisy
  than the single last point);
* **learning speed**: the mean over all its evaluations, i.e. the area under the curve divided by
  its length. "Reaches the level considerably faster" shows here as a larger value.

Two algorithms are compared by the difference of their means over seeds, with a 95 % bootstrap
interval (seeds resampled within each algorithm, :data:`BOOT_REPS` repetitions, fixed seed). An
ordering counts only when the interval excludes 0 and each side has at least :data:`MIN_SEEDS`
seeds; otherwise the verdict is "not resolved".

What a budget can test: claims about the end of training (values after 1M steps, "outperforms")
are tested only by runs of the thesis's length; under a reduced budget they are "not testable at
this budget". Claims about learning speed are tested at any budget, over the steps that were run,
and the verdict says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from harness.report import Artefact, ReportContext
from reproductions.ch3 import common

LAST_EVALS = 3
BOOT_REPS = 10_000
BOOT_SEED = 0
MIN_SEEDS = 3
THESIS_STEPS = 1_000_000
ID = "Claims"
NOT_TESTABLE = "not testable at this budget"


@dataclass
class Comparison:
    a: str
    b: str
    env: str
    metric: str
    mean_a: float
    mean_b: float
    n_a: int
    n_b: int
    low: float  # 95 % interval of mean_a - mean_b
    high: float
    steps: int

    @property
    def resolved(self) -> bool:
        return self.n_a >= MIN_SEEDS and self.n_b >= MIN_SEEDS and (self.low > 0 or self.high < 0)

    @property
    def a_ahead(self) -> bool:
        return self.resolved and self.low > 0

    @property
    def b_ahead(self) -> bool:
        return self.resolved and self.high < 0

    def text(self, ctx: ReportContext) -> str:
        return (f"{common.label(ctx, self.a)} {self.mean_a:.0f} (n={self.n_a}) vs {common.label(ctx, self.b)} "
                f"{self.mean_b:.0f} (n={self.n_b}): difference 95 % CI [{self.low:.0f}, {self.high:.0f}]")


def per_run(curves: pd.DataFrame) -> pd.DataFrame:
    """One row per run: algorithm, env, seed, final, speed, steps (the last evaluated step)."""
    rows = []
    if curves.empty or not {"algorithm", "env", "seed", "step", "eval_return_mean"} <= set(curves.columns):
        return pd.DataFrame(rows, columns=["algorithm", "env", "seed", "final", "speed", "steps"])  # nothing run yet
    for (algo, env, seed), g in curves.groupby(["algorithm", "env", "seed"]):
        g = g.sort_values("step")
        y = g["eval_return_mean"].to_numpy(dtype=float)
        if len(y) == 0 or not np.all(np.isfinite(y)):
            continue
        rows.append({"algorithm": algo, "env": env, "seed": seed, "final": float(y[-LAST_EVALS:].mean()),
                     "speed": float(y.mean()), "steps": int(g["step"].max())})
    return pd.DataFrame(rows, columns=["algorithm", "env", "seed", "final", "speed", "steps"])


def compare(runs: pd.DataFrame, a: str, b: str, env: str, metric: str) -> Comparison | None:
    """``a`` against ``b`` on ``env`` by ``metric`` (``final`` or ``speed``); None when either has no run."""
    xa = runs[(runs["algorithm"] == a) & (runs["env"] == env)]
    xb = runs[(runs["algorithm"] == b) & (runs["env"] == env)]
    if xa.empty or xb.empty:
        return None
    va, vb = xa[metric].to_numpy(), xb[metric].to_numpy()
    low, high = bootstrap_difference(va, vb)
    return Comparison(a, b, env, metric, float(va.mean()), float(vb.mean()), len(va), len(vb), low, high,
                      int(min(xa["steps"].min(), xb["steps"].min())))


def bootstrap_difference(va: np.ndarray, vb: np.ndarray, reps: int = BOOT_REPS, seed: int = BOOT_SEED) -> tuple[float, float]:
    """95 % percentile interval of mean(va) - mean(vb), seeds resampled within each group."""
    rng = np.random.default_rng(seed)
    da = rng.choice(va, size=(reps, len(va)), replace=True).mean(axis=1)
    db = rng.choice(vb, size=(reps, len(vb)), replace=True).mean(axis=1)
    low, high = np.quantile(da - db, [0.025, 0.975])
    return float(low), float(high)


def _full_length(c: Comparison | None) -> bool:
    return c is not None and c.steps >= THESIS_STEPS


def _speed_verdict(c: Comparison | None, faster: str, budget_steps: str) -> str:
    """Verdict on "``faster`` learns faster", from the mean over evaluations."""
    if c is None:
        return NOT_TESTABLE + " (not run)"
    if min(c.n_a, c.n_b) < MIN_SEEDS:
        return f"not resolved over {budget_steps} (fewer than {MIN_SEEDS} seeds a side)"
    if not c.resolved:
        return f"not resolved over {budget_steps}"
    ahead = c.a if c.a_ahead else c.b
    return (f"supported over {budget_steps}" if ahead == faster else f"contradicted over {budget_steps}")


def evaluate(ctx: ReportContext) -> list[dict[str, str]]:
    """One row per claim: id, thesis text, what was tested, this run's numbers, verdict."""
    runs = per_run(common.curves(ctx))
    fig35 = per_run(common.curves(ctx, "fig_3_5"))
    statements = {s["id"]: s["text"] for s in (ctx.reference.get("Fig 3.4", {}).get("statements") or [])}
    statements.update({s["id"]: s["text"] for s in (ctx.reference.get("Fig 3.5", {}).get("statements") or [])})
    out = []

    def row(cid, tested, c_list, verdict):
        ours = "; ".join(c.text(ctx) + f" [{c.metric}, {common._k(c.steps)} steps]" for c in c_list if c is not None) or "—"
        out.append({"id": cid, "thesis": statements.get(cid, ""), "tested": tested, "ours": ours, "verdict": verdict})

    def end_of_training(cid, env, want):
        """``want(c)`` is the claim about C-DSAC against SAC at the end of 1M steps."""
        c = compare(runs, "cdsac", "sac", env, "final")
        if not _full_length(c):
            row(cid, f"final return (mean of last {LAST_EVALS} evaluations) after 1M steps, C-DSAC vs SAC", [c],
                NOT_TESTABLE + (" (not run)" if c is None else f" ({common._k(c.steps)} of 1M steps)"))
            return
        if not c.resolved:
            row(cid, "final return after 1M steps, C-DSAC vs SAC", [c], "not resolved (intervals overlap 0)")
            return
        row(cid, "final return after 1M steps, C-DSAC vs SAC", [c], "supported" if want(c) else "contradicted")

    # Humanoid: C-DSAC clearly ahead of SAC, about 5730 after 1M steps
    c = compare(runs, "cdsac", "sac", "Humanoid-v4", "final")
    if _full_length(c) and c.resolved:
        near = abs(c.mean_a - 5730) / 5730 <= 0.15
        verdict = ("supported" if c.a_ahead and near else
                   "partly supported: ahead of SAC, but not near 5730" if c.a_ahead else "contradicted")
        row("humanoid", "final return after 1M steps: C-DSAC ahead of SAC and within 15 % of 5730", [c], verdict)
    else:
        end_of_training("humanoid", "Humanoid-v4", lambda c: c.a_ahead)

    # Hopper: same level, C-DSAC considerably faster
    speed = compare(runs, "cdsac", "sac", "Hopper-v4", "speed")
    steps = common._k(speed.steps) + " steps" if speed is not None else ""
    final = compare(runs, "cdsac", "sac", "Hopper-v4", "final")
    verdict = _speed_verdict(speed, "cdsac", steps)
    if _full_length(final) and speed is not None and speed.resolved:
        verdict = ("supported" if speed.a_ahead and not final.resolved else
                   "partly supported: faster, but the final levels differ" if speed.a_ahead else "contradicted")
    row("hopper", "learning speed (mean return over all evaluations), C-DSAC vs SAC; at 1M steps also equal final levels",
        [speed, final if _full_length(final) else None], verdict)

    # Walker2d and Ant: C-DSAC ahead of SAC at the end
    end_of_training("walker", "Walker2d-v4", lambda c: c.a_ahead)
    end_of_training("ant", "Ant-v4", lambda c: c.a_ahead)

    # HalfCheetah: C-DSAC below 10,000 and behind SAC
    final = compare(runs, "cdsac", "sac", "HalfCheetah-v4", "final")
    speed = compare(runs, "cdsac", "sac", "HalfCheetah-v4", "speed")
    if _full_length(final):
        verdict = ("supported" if final.b_ahead and final.mean_a < 10_000 else
                   "not resolved (intervals overlap 0)" if not final.resolved else "contradicted")
        row("halfcheetah", "final return after 1M steps: C-DSAC below 10,000 and behind SAC", [final], verdict)
    else:
        steps = common._k(speed.steps) + " steps" if speed is not None else ""
        row("halfcheetah", "at a reduced budget: learning speed, SAC vs C-DSAC (the 1M-step claim is not testable)",
            [speed], _speed_verdict(speed, "sac", steps))

    # Figure 3.5: SAC rebuilt from the C-DSAC code far behind SB3's SAC
    both = pd.concat([fig35, runs[runs["algorithm"] == "sac"]], ignore_index=True)
    c = compare(both, "sac_cdsac_code", "sac", "HalfCheetah-v4", "final")
    if c is None:
        row("sac_from_cdsac", "rebuilt SAC vs SB3's SAC on HalfCheetah", [], NOT_TESTABLE + " (not run)")
    else:
        # the rebuilt SAC shares SB3's actor, optimiser and hyperparameters: a gap means an implementation difference
        where = "after 1M steps" if _full_length(c) else f"over {common._k(c.steps)} steps"
        if min(c.n_a, c.n_b) < MIN_SEEDS:
            verdict = f"not resolved (fewer than {MIN_SEEDS} seeds a side)"
        elif c.b_ahead:
            verdict = f"supported {where}: SB3's SAC ahead"
        elif c.a_ahead:
            verdict = f"contradicted {where}: the rebuilt SAC ahead"
        elif _full_length(c):
            verdict = "contradicted after 1M steps: no gap resolved between the rebuilt and SB3's SAC"
        else:
            verdict = f"not resolved {where}"
        row("sac_from_cdsac", "final return, SAC rebuilt from the C-DSAC code vs SB3's SAC (same hyperparameters)", [c], verdict)
    return out


def build(ctx: ReportContext) -> Artefact:
    rows = evaluate(ctx)
    budget = common.budget_of(ctx, common.records(ctx))
    header = "| claim | the thesis says | tested here | this run | verdict |\n|---|---|---|---|---|"
    lines = [header] + [f"| {r['id']} | {r['thesis']} | {r['tested']} | {r['ours']} | {r['verdict']} |" for r in rows]
    md = (f"Each stated result of Section 3.5.3, the test applied and its verdict. Per run: **final** = mean of its last "
          f"{LAST_EVALS} evaluations, **learning speed** = mean over all its evaluations (area under the curve over its "
          "length). Two algorithms are compared by the difference of their means over seeds with a 95 % bootstrap interval "
          f"(seeds resampled within each side, {BOOT_REPS} repetitions, fixed seed); an ordering counts only when the "
          f"interval excludes 0 and each side has at least {MIN_SEEDS} seeds. Claims about the end of 1M steps are tested "
          "only by runs of that length; claims about learning speed are tested over the steps that were run, and the verdict "
          "names them (`reproductions/ch3/claims.py`).\n\n" + "\n".join(lines))
    classes = ("supported", "partly supported", "contradicted", "not resolved", "not testable")
    prefix = {"supported": "supported", "partly supported": "partly", "contradicted": "contradicted",
              "not resolved": "not resolved", "not testable": "not testable"}
    counts = {k: sum(r["verdict"].startswith(prefix[k]) for r in rows) for k in classes}
    ours = ", ".join(f"{v} {k}" for k, v in counts.items() if v)
    return Artefact(ID, "The chapter's stated results, each with a verdict", "generated" if rows else "not run",
                    thesis="C-DSAC ahead of SAC on 4 of 5 tasks (Humanoid ≈ 5730), faster on Hopper, behind on HalfCheetah; rebuilt SAC ≈ 3000",
                    ours=ours, budget=budget, markdown=md)
