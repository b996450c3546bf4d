"""The chapter's stated results (thesis 3.5.2, and 3.5.3 for Figure 3.5), each put to a test that can fail, with a verdict.

Per run two numbers are read from its evaluation curve (deterministic policy, separately seeded env):

* **final**: the mean of its last :data:`LAST_EVALS` evaluations (the end of training, less noisy
  than the single last point);
* **learning speed**: the mean over all its evaluations, i.e. the area under the curve divided by
  its length. "Reaches the level considerably faster" shows here as a larger value.

The Hopper claim ("reach the same average rollout [...] considerably faster") is judged by the two
primary measures of :mod:`reproductions.ch3.learning_speed`, fixed before the medium profile's runs
existed: the area under the curve (the learning speed above) and the steps to SAC's level; both must
resolve in C-DSAC's favour, and their disagreement is "mixed". Its secondary measures are tabled.

Two algorithms are compared through :mod:`harness.verdicts`: the effect is the mean over seeds of
the per-seed difference (runs paired by seed; both algorithms share the seeds), with its 95 %
Student-t interval; an ordering counts only when the interval excludes 0 and each side has at least
3 seeds, otherwise the verdict is "not resolved".

What a budget can test: claims about the end of training (values after 1M steps, "outperforms")
are tested only by runs of the thesis's length; under a reduced budget they are "not testable at
this budget". Claims about learning speed are tested at any budget, over the steps that were run,
and the verdict says so ("at this budget").
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from harness import verdicts as V
from harness.report import Artefact, ReportContext, steps_label
from harness.verdicts import Verdict
from reproductions.ch3 import common
from reproductions.ch3 import learning_speed as ls

LAST_EVALS = 3
THESIS_STEPS = 1_000_000
HUMANOID_LEVEL = 5730  # "reaches an average reward of about 5730" (line 2194), C-DSAC after 1M steps
HUMANOID_CLAIM = (f"Humanoid: C-DSAC ahead of SAC after 1M steps, near {HUMANOID_LEVEL} (at a reduced budget: the lead "
                  "by area under the curve and best-model return)")
ID = "Claims"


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


def per_seed(runs: pd.DataFrame, algorithm: str, env: str, metric: str) -> dict[int, float]:
    x = runs[(runs["algorithm"] == algorithm) & (runs["env"] == env)]
    return {int(seed): float(v) for seed, v in zip(x["seed"], x[metric])}


def steps_of(runs: pd.DataFrame, algorithms: tuple[str, ...], env: str) -> int:
    """The fewest steps any of these runs reached (0 without runs)."""
    x = runs[runs["algorithm"].isin(algorithms) & (runs["env"] == env)]
    return int(x["steps"].min()) if not x.empty else 0


def compare(runs: pd.DataFrame, a: str, b: str, env: str, metric: str, ctx: ReportContext | None = None) -> V.Effect | None:
    """``a`` − ``b`` on ``env`` by ``metric`` (``final`` or ``speed``), paired by seed when both have
    the same seeds; None when either has no run."""
    va, vb = per_seed(runs, a, env, metric), per_seed(runs, b, env, metric)
    if not va or not vb:
        return None
    name = (f"{metric} {common.label(ctx, a) if ctx else a} − {common.label(ctx, b) if ctx else b}, {env}, "
            f"{steps_label(steps_of(runs, (a, b), env))} steps")
    return V.difference(va, vb, name, digits=0)


def _hopper_curves(ctx: ReportContext) -> dict[str, dict[int, tuple[np.ndarray, np.ndarray]]]:
    """{algorithm: {seed: (steps, returns)}} of C-DSAC's and SAC's Hopper runs."""
    curves = common.curves(ctx)
    out: dict[str, dict[int, tuple[np.ndarray, np.ndarray]]] = {"cdsac": {}, "sac": {}}
    if curves.empty or not {"algorithm", "env", "seed", "step", "eval_return_mean"} <= set(curves.columns):
        return out
    hop = curves[(curves["env"] == "Hopper-v4") & curves["algorithm"].isin(list(out))]
    for (algo, seed), g in hop.groupby(["algorithm", "seed"]):
        g = g.sort_values("step")
        y = g["eval_return_mean"].to_numpy(dtype=float)
        if len(y) and np.all(np.isfinite(y)):
            out[algo][int(seed)] = (g["step"].to_numpy(dtype=float), y)
    return out


def hopper_measures(ctx: ReportContext) -> tuple[dict[str, V.Effect], dict[str, str]]:
    """The Hopper learning-speed measures of :mod:`reproductions.ch3.learning_speed`, each as an
    effect C-DSAC vs SAC paired by seed (signed so that a positive effect means C-DSAC is faster or
    higher), and a note per measure (the level, how many runs never reached it)."""
    runs = _hopper_curves(ctx)
    cd, sac = runs["cdsac"], runs["sac"]
    if not cd or not sac:
        return {}, {}
    budget = min(float(s[-1]) for s, _ in [*cd.values(), *sac.values()])
    gaps = [np.diff(s) for s, _ in [*cd.values(), *sac.values()] if len(s) > 1]
    spacing = float(np.median(np.concatenate(gaps))) if gaps else budget  # eval_freq, as the curves show it
    censor = budget + spacing
    T = steps_label(int(budget))
    effects: dict[str, V.Effect] = {}
    notes: dict[str, str] = {}

    def per_seed_of(fn, arm):
        return {seed: fn(s[s <= budget], r[s <= budget]) for seed, (s, r) in arm.items()}

    effects["auc"] = V.difference(per_seed_of(ls.area_under_curve, cd), per_seed_of(ls.area_under_curve, sac),
                                  f"area under the curve to {T} steps C-DSAC − SAC", digits=0)

    def to_level(level, key, name):
        a = {seed: ls.steps_to_level(s[s <= budget], r[s <= budget], level, censor) for seed, (s, r) in cd.items()}
        b = {seed: ls.steps_to_level(s[s <= budget], r[s <= budget], level, censor) for seed, (s, r) in sac.items()}
        # SAC's steps minus C-DSAC's: positive when C-DSAC gets there first
        effects[key] = V.difference({k: v[0] for k, v in b.items()}, {k: v[0] for k, v in a.items()}, name, digits=0)
        notes[key] = (f"level {level:.0f}; runs that never reach it within {T} steps (counted as {steps_label(int(censor))}): "
                      f"C-DSAC {sum(not v[1] for v in a.values())} of {len(a)}, SAC {sum(not v[1] for v in b.values())} of {len(b)}")

    sac_finals = [(s[s <= budget], r[s <= budget]) for s, r in sac.values()]
    to_level(ls.sac_level(sac_finals), "to_sac_level",
             f"steps to {ls.LEVEL_FRACTION:.0%} of SAC's final return, SAC − C-DSAC")
    for level in ls.FIXED_LEVELS:
        to_level(level, f"to_{level:.0f}", f"steps to a return of {level:.0f}, SAC − C-DSAC")
    for at in ls.AT_STEPS:
        if at > budget:
            continue
        a = {seed: ls.return_at(s, r, at, spacing) for seed, (s, r) in cd.items()}
        b = {seed: ls.return_at(s, r, at, spacing) for seed, (s, r) in sac.items()}
        a, b = {k: v for k, v in a.items() if v is not None}, {k: v for k, v in b.items() if v is not None}
        if a and b:
            effects[f"at_{at}"] = V.difference(a, b, f"return at {steps_label(at)} steps C-DSAC − SAC", digits=0)
    return effects, notes


def hopper_speed(ctx: ReportContext, quote: str) -> Verdict:
    """"C-DSAC reaches SAC's level considerably faster on Hopper": both primary measures of
    :mod:`reproductions.ch3.learning_speed` must resolve in C-DSAC's favour (mixed when they disagree)."""
    claim = "Hopper: C-DSAC reaches SAC's level faster (area under the curve and steps to SAC's level)"
    effects, notes = hopper_measures(ctx)
    if not effects:
        return V.not_testable(claim, "not run", profile=ctx.profile, quote=quote)
    parts = [V.directional(effects["auc"], +1, profile=ctx.profile),
             V.directional(effects["to_sac_level"], +1, profile=ctx.profile, note=notes["to_sac_level"])]
    return V.combine(parts, claim, profile=ctx.profile, quote=quote)


def hopper_table(ctx: ReportContext) -> str:
    """Every Hopper learning-speed measure, primary and secondary, as a Markdown table."""
    effects, notes = hopper_measures(ctx)
    if not effects:
        return ""
    rows = [f"| {'primary' if k in ('auc', 'to_sac_level') else 'secondary'} | {e.text()} | {notes.get(k, '')} |"
            for k, e in effects.items()]
    return ("\n\n**Hopper learning speed, every measure** (defined in `reproductions/ch3/learning_speed.py` before the "
            "medium runs existed; positive = C-DSAC faster or higher; paired by seed, 95 % Student-t interval):\n\n"
            "| measure | effect | note |\n|---|---|---|\n" + "\n".join(rows))


def best_model_per_seed(ctx: ReportContext, algorithm: str, env: str) -> dict[int, float]:
    """{seed: the best model's re-evaluated mean return} of the complete matrix records (Table 3.3's values)."""
    recs = common.records(ctx)
    if recs.empty or "best_model_eval_mean" not in recs:
        return {}
    x = recs[(recs["state"] == "complete") & (recs["algorithm"] == algorithm) & (recs["env"] == env)]
    x = x.dropna(subset=["best_model_eval_mean"])
    return {int(seed): float(v) for seed, v in zip(x["seed"], x["best_model_eval_mean"])}


def humanoid_lead(ctx: ReportContext, runs: pd.DataFrame, quote: str) -> Verdict:
    """Humanoid at a reduced budget: "C-DSAC clearly outperforms SAC" read as a lead that must already
    show over the steps run (C-DSAC at 1M steps about where SAC is after about 4M, line 2194). Two
    measures, both C-DSAC − SAC paired by seed, both must resolve in C-DSAC's favour: the area under
    the curve to the budget (the mean over all evaluations) and the best model's re-evaluated return
    (Table 3.3's value). Where each arm's best model stands against the thesis's 5730 (C-DSAC after
    1M steps) is stated beside it, at this budget, not judged."""
    env = "Humanoid-v4"
    claim = HUMANOID_CLAIM
    steps = steps_label(steps_of(runs, ("cdsac", "sac"), env))
    auc = V.difference(per_seed(runs, "cdsac", env, "speed"), per_seed(runs, "sac", env, "speed"),
                       f"area under the curve to {steps} steps C-DSAC − SAC", digits=0)
    parts = [V.directional(auc, +1, "area under the curve", profile=ctx.profile)]
    best = {a: best_model_per_seed(ctx, a, env) for a in ("cdsac", "sac")}
    note = ""
    if best["cdsac"] and best["sac"]:
        e = V.difference(best["cdsac"], best["sac"], "best-model return C-DSAC − SAC", digits=0)
        parts.append(V.directional(e, +1, "best model", profile=ctx.profile))
        note = (f"at {steps} steps, best models (mean over seeds): C-DSAC "
                f"{np.mean(list(best['cdsac'].values())):.0f} ({100 * np.mean(list(best['cdsac'].values())) / HUMANOID_LEVEL:.0f} % "
                f"of the thesis's {HUMANOID_LEVEL} at 1M), SAC {np.mean(list(best['sac'].values())):.0f} "
                f"({100 * np.mean(list(best['sac'].values())) / HUMANOID_LEVEL:.0f} %)")
    return V.combine(parts, claim, profile=ctx.profile, note=note, quote=quote, conjunction=True)


def evaluate(ctx: ReportContext) -> list[Verdict]:
    """One verdict per claim of Section 3.5.2 (and Figure 3.5's of 3.5.3), in the order of the text."""
    runs = per_run(common.curves(ctx))
    fig35 = per_run(common.curves(ctx, "fig_3_5"))
    statements = {s["id"]: s["text"] for s in (ctx.reference.get("Fig 3.4", {}).get("statements") or [])}
    statements.update({s["id"]: s["text"] for s in (ctx.reference.get("Fig 3.5", {}).get("statements") or [])})
    prof = ctx.profile
    out: list[Verdict] = []

    def full_length(algos, env):
        return steps_of(runs, algos, env) >= THESIS_STEPS

    def end_of_training(cid, env, claim, direction):
        e = compare(runs, "cdsac", "sac", env, "final", ctx)
        if e is None or not full_length(("cdsac", "sac"), env):
            why = "not run" if e is None else f"{steps_label(steps_of(runs, ('cdsac', 'sac'), env))} of 1M steps"
            return V.not_testable(claim, why, profile=prof, quote=statements.get(cid, ""))
        return V.directional(e, direction, claim, profile=prof, quote=statements.get(cid, ""))

    # Humanoid: C-DSAC clearly ahead of SAC, about 5730 after 1M steps (a size: within 15 %); at a reduced
    # budget the lead itself, by learning speed and by the best model (the claim's own size is for 1M steps)
    claim = HUMANOID_CLAIM
    if full_length(("cdsac", "sac"), "Humanoid-v4") or compare(runs, "cdsac", "sac", "Humanoid-v4", "speed") is None:
        v = end_of_training("humanoid", "Humanoid-v4", claim, +1)
        if v.label != V.NOT_TESTABLE:
            level = float(np.mean(list(per_seed(runs, "cdsac", "Humanoid-v4", "final").values())))
            v = V.sized(v, level / HUMANOID_LEVEL, (0.85, 1.15), f"C-DSAC's final return / {HUMANOID_LEVEL}")
    else:
        v = humanoid_lead(ctx, runs, statements.get("humanoid", ""))
    out.append(v)

    # Hopper: same level, C-DSAC considerably faster (learning speed at any budget), by the two measures
    # fixed in reproductions/ch3/learning_speed.py before the medium profile's runs existed
    out.append(hopper_speed(ctx, statements.get("hopper", "")))

    out.append(end_of_training("walker", "Walker2d-v4", "Walker2d: C-DSAC ahead of SAC after 1M steps", +1))
    out.append(end_of_training("ant", "Ant-v4", "Ant: C-DSAC ahead of SAC after 1M steps", +1))

    # HalfCheetah: C-DSAC below 10,000 and behind SAC; at a reduced budget its learning speed
    if full_length(("cdsac", "sac"), "HalfCheetah-v4"):
        out.append(end_of_training("halfcheetah", "HalfCheetah-v4", "HalfCheetah: C-DSAC behind SAC after 1M steps", -1))
    else:
        speed = compare(runs, "cdsac", "sac", "HalfCheetah-v4", "speed", ctx)
        claim = "HalfCheetah: C-DSAC behind SAC (at a reduced budget: learning speed; the 1M-step claim is not testable)"
        q = statements.get("halfcheetah", "")
        out.append(V.not_testable(claim, "not run", profile=prof, quote=q) if speed is None else
                   V.directional(speed, -1, claim, profile=prof, quote=q))

    # Figure 3.5: SAC rebuilt from the C-DSAC code far behind SB3's SAC (same actor, optimiser, hyperparameters)
    parts = [d for d in (fig35, runs[runs["algorithm"] == "sac"]) if not d.empty]
    both = pd.concat(parts, ignore_index=True) if parts else runs.iloc[0:0]
    e = compare(both, "sac_cdsac_code", "sac", "HalfCheetah-v4", "final", ctx)
    claim = "Fig 3.5: SAC rebuilt from the C-DSAC code behind SB3's SAC"
    q = statements.get("sac_from_cdsac", "")
    if e is None:
        out.append(V.not_testable(claim, "not run", profile=prof, quote=q))
    elif not steps_of(both, ("sac_cdsac_code", "sac"), "HalfCheetah-v4") >= THESIS_STEPS:
        # "after one million iterations": an end-of-training claim, tested by runs of that length only
        steps = steps_label(steps_of(both, ("sac_cdsac_code", "sac"), "HalfCheetah-v4"))
        out.append(V.not_testable(claim, f"{steps} of 1M steps; the gap at that length is shown, not judged",
                                  profile=prof, quote=q, effects=(e,)))
    else:
        out.append(V.directional(e, -1, claim, profile=prof, quote=q))
    return out


def kernels_note(ctx: ReportContext) -> str:
    """Which kernels (``implementation``: recorded per run, outside the config hash) each C-DSAC arm of the
    matrix ran with; an arm whose runs mix kernels is named as such (its spread is then not one method's)."""
    recs = common.records(ctx)
    if recs.empty or "implementation" not in recs:
        return ""
    x = recs[(recs["state"] == "complete") & (recs["algorithm"] == "cdsac") & (recs["experiment"] == "matrix")]
    parts, mixed = [], []
    for env, sub in x.groupby("env"):
        counts = sub["implementation"].fillna("eager").value_counts().sort_index()
        parts.append(f"{env} " + ", ".join(f"{k} ({n} run{'s' if n > 1 else ''})" for k, n in counts.items()))
        if len(counts) > 1:
            mixed.append(env)
    if not parts:
        return ""
    return ("\n\n**C-DSAC's kernels** per task (`implementation`, recorded with each run; the same mathematics, "
            "`agents/onednn.py`): " + "; ".join(parts) + "."
            + (f" **Mixed kernels** in the arm of {', '.join(mixed)}: its runs are not all one implementation."
               if mixed else " Every arm ran on one implementation."))


def build(ctx: ReportContext) -> Artefact:
    verdicts = evaluate(ctx)
    budget = common.budget_of(ctx, common.records(ctx))
    md = (f"Each stated result of Section 3.5.2 (and Figure 3.5's, of Section 3.5.3) and its verdict. Per run: **final** = mean of its last {LAST_EVALS} "
          "evaluations, **learning speed** = mean over all its evaluations (area under the curve over its length). "
          "C-DSAC and SAC are compared by the mean over seeds of their per-seed difference (paired by seed) with its 95 % "
          "Student-t interval (`harness/verdicts.py`); an ordering counts "
          f"only when the interval excludes 0 and each side has at least {V.MIN_RUNS} seeds. Claims about the end of 1M "
          "steps are tested only by runs of that length; claims about learning speed are tested over the steps that were "
          "run (`reproductions/ch3/claims.py`).\n\n" + "\n".join(f"- {v}" for v in verdicts) + hopper_table(ctx) + kernels_note(ctx))
    return Artefact(ID, "The chapter's stated results, each with a verdict", "generated" if verdicts else "not run",
                    thesis="C-DSAC ahead of SAC on 4 of 5 tasks (Humanoid ≈ 5730), faster on Hopper, behind on HalfCheetah; rebuilt SAC ≈ 3000",
                    ours=V.counts(verdicts), budget=budget, markdown=md, claims=verdicts)
