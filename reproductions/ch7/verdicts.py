"""Chapter 7's statements, checked against records through the harness's verdict engine.

Each function takes a DataFrame with one row per run (columns ``algorithm``, ``env``, ``seed``,
``test_accuracy`` in %, and for the cost ``n_parameters`` and ``fit_wall_time_s``) and returns a
:class:`harness.verdicts.Verdict`. Nothing is hard-coded: a verdict changes when the records do.
The rules are :mod:`harness.verdicts`'s: "A beats B" on a data set is the mean test-accuracy
difference A − B over runs paired by seed with a 95 % Student-t interval; a claim over every data set
with the arms is "mixed" when data sets resolve in opposite directions; fewer than 3 runs an arm is
"not resolved"; the smoke budget is "not testable at this budget".
"""

from __future__ import annotations

import pandas as pd

from harness import verdicts as V
from harness.verdicts import Verdict

LSB, LSB0, SINGLE, BIG, BAG = "lsb", "lsb_nodiv", "single", "single_big", "bagging"


def per_seed(runs: pd.DataFrame, algorithm: str, env: str, metric: str = "test_accuracy") -> dict[int, float]:
    r = runs[(runs["algorithm"] == algorithm) & (runs["env"] == env)]
    v = pd.to_numeric(r[metric], errors="coerce") if metric in r else pd.Series(dtype=float)
    r = r.assign(_v=v).dropna(subset=["_v"])
    return {int(s): float(x) for s, x in r.groupby("seed")["_v"].mean().items()}


def duel(runs: pd.DataFrame, a: str, b: str, env: str, what: str, *, profile: str,
         metric: str = "test_accuracy") -> Verdict:
    """Claim: arm a has the higher ``metric`` than arm b on ``env`` (effect a − b in points, paired by seed)."""
    e = V.difference(per_seed(runs, a, env, metric), per_seed(runs, b, env, metric), f"{env}: {what} (pp)", digits=1)
    return V.directional(e, +1, env, profile=profile)


def _envs(runs: pd.DataFrame, arms: tuple[str, ...]) -> list[str]:
    if runs is None or runs.empty:
        return []
    have = runs.groupby("env")["algorithm"].agg(set)
    return [e for e, algos in have.items() if set(arms) <= algos]


def _smoke(v: Verdict) -> Verdict:
    if v.profile == "smoke":
        return V.not_testable(v.claim, "smoke records (a pipeline check): " + v.evidence, profile=v.profile,
                              quote=v.quote, effects=())
    return v


def diversity_verdict(runs: pd.DataFrame, *, profile: str, quote: str = "") -> Verdict:
    """"The diversity term improves the ensemble's accuracy" (line 3158): LSB with delta > 0
    against delta = 0, test accuracy of the validation-chosen ensemble, on every data set."""
    claim = "the diversity term improves the ensemble's accuracy"
    envs = _envs(runs, (LSB, LSB0))
    if not envs:
        return V.not_testable(claim, "needs runs of LSB with and without the diversity term on one data set",
                              profile=profile, quote=quote)
    parts = [duel(runs, LSB, LSB0, e, "LSB δ>0 − δ=0", profile=profile) for e in envs]
    return _smoke(V.combine(parts, claim, profile=profile, quote=quote))


def thesis_verdict(runs: pd.DataFrame, *, profile: str, quote: str = "") -> tuple[Verdict, pd.DataFrame]:
    """"A slight reduction in generalisation loss, not worth its cost" (line 3230).

    Two parts, on every data set with the arms:

    * *reduction*: LSB (delta > 0) beats one learner of its architecture (the model each of its
      base learners is) in test accuracy;
    * *not worth its cost*: the better of one wide CNN with the ensemble's parameter count and
      bagging beats LSB (the parameters and time LSB adds buy more when spent on an alternative).

    The claim is :func:`harness.verdicts.combine` of the two parts over every data set. Returns the
    verdict and the per-data-set table it is drawn from.
    """
    claim = "a slight reduction in generalisation loss, not worth its cost"
    envs = _envs(runs, (LSB, SINGLE, BIG, BAG))
    if not envs:
        need = "needs runs of LSB, one learner, the wide CNN and bagging on one data set"
        return V.not_testable(claim, need, profile=profile, quote=quote), pd.DataFrame()
    rows, parts = [], []
    for e in envs:
        r = runs[runs["env"] == e]

        def mean(algo, col, r=r):
            if col not in r:
                return float("nan")
            v = pd.to_numeric(r.loc[r["algorithm"] == algo, col], errors="coerce")
            return float(v.mean()) if v.notna().any() else float("nan")

        best_alt = BIG if mean(BIG, "test_accuracy") >= mean(BAG, "test_accuracy") else BAG
        reduction = duel(runs, LSB, SINGLE, e, "LSB − one learner", profile=profile)
        not_worth = duel(runs, best_alt, LSB, e, f"{best_alt} − LSB", profile=profile)
        parts += [reduction, not_worth]
        gain, alt_gap = reduction.effects[0], not_worth.effects[0]
        rows.append({
            "env": e, "lsb_test_accuracy": mean(LSB, "test_accuracy"), "single_test_accuracy": mean(SINGLE, "test_accuracy"),
            "gain_vs_single_pp": gain.estimate, "gain_low_pp": gain.low, "gain_high_pp": gain.high,
            "single_big_test_accuracy": mean(BIG, "test_accuracy"), "bagging_test_accuracy": mean(BAG, "test_accuracy"),
            "lsb_minus_best_alternative_pp": -alt_gap.estimate, "lsb_minus_best_alternative_low_pp": -alt_gap.high,
            "lsb_minus_best_alternative_high_pp": -alt_gap.low,
            "lsb_parameters": mean(LSB, "n_parameters"), "single_parameters": mean(SINGLE, "n_parameters"),
            "single_big_parameters": mean(BIG, "n_parameters"), "bagging_parameters": mean(BAG, "n_parameters"),
            "parameter_ratio_lsb_to_single": mean(LSB, "n_parameters") / mean(SINGLE, "n_parameters"),
            "time_ratio_lsb_to_single": mean(LSB, "fit_wall_time_s") / mean(SINGLE, "fit_wall_time_s"),
            "runs": gain.n_min,
        })
    return _smoke(V.combine(parts, claim, profile=profile, quote=quote)), pd.DataFrame(rows)


def mean_curve(curves: pd.DataFrame, x: str, y: str) -> pd.DataFrame:
    """Mean, min and max of ``y`` over runs at every ``x`` (runs that stopped early drop out)."""
    d = curves.assign(**{y: pd.to_numeric(curves[y], errors="coerce"), x: pd.to_numeric(curves[x], errors="coerce")})
    d = d.dropna(subset=[x, y])
    if d.empty:
        return pd.DataFrame(columns=[x, "mean", "min", "max", "n"])
    g = d.groupby(x)[y]
    return pd.DataFrame({"mean": g.mean(), "min": g.min(), "max": g.max(), "n": g.size()}).reset_index()
