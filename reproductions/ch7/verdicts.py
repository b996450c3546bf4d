"""Chapter 7's statements, checked against records: pure functions of a per-run table.

Each function takes a DataFrame with one row per run (columns ``algorithm``, ``env``, ``seed``,
``test_accuracy`` in %, and for the cost ``n_parameters`` and ``fit_wall_time_s``) and returns a
:class:`~reproductions.ch6.verdicts.Verdict`. Nothing is hard-coded: a verdict changes when the
records do. Rules:

* a comparison "A beats B" holds on a data set when A's mean test accuracy is higher and A is
  higher in more than half of the runs paired by seed;
* a verdict covers every data set that has records of all the arms it needs; with fewer than
  :data:`MIN_RUNS` runs in an arm it is prefixed ``inconclusive:``; at the smoke budget it is
  ``not testable at this budget``; without the arms, ``no data``.
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from reproductions.ch6.verdicts import Verdict

MIN_RUNS = 3
LSB, LSB0, SINGLE, BIG, BAG = "lsb", "lsb_nodiv", "single", "single_big", "bagging"
NOT_TESTABLE = "not testable at this budget"


@dataclass(frozen=True)
class Duel:
    env: str
    mean_a: float
    mean_b: float
    wins: int
    pairs: int
    n_min: int

    @property
    def diff(self) -> float:
        return self.mean_a - self.mean_b

    @property
    def a_beats_b(self) -> bool:
        return self.diff > 0 and self.wins > self.pairs / 2

    @property
    def b_at_least_as_good(self) -> bool:
        return self.diff <= 0


def duel(runs: pd.DataFrame, a: str, b: str, env: str, metric: str = "test_accuracy") -> Duel | None:
    """Arm a against arm b on one data set (higher ``metric`` is better), paired by seed."""
    ra = runs[(runs["algorithm"] == a) & (runs["env"] == env)].dropna(subset=[metric])
    rb = runs[(runs["algorithm"] == b) & (runs["env"] == env)].dropna(subset=[metric])
    if ra.empty or rb.empty:
        return None
    pa, pb = ra.groupby("seed")[metric].mean(), rb.groupby("seed")[metric].mean()
    common = pa.index.intersection(pb.index)
    wins = int((pa.loc[common] > pb.loc[common]).sum())
    return Duel(env, float(ra[metric].mean()), float(rb[metric].mean()), wins, len(common), min(len(ra), len(rb)))


def _envs(runs: pd.DataFrame, arms: tuple[str, ...]) -> list[str]:
    if runs is None or runs.empty:
        return []
    have = runs.groupby("env")["algorithm"].agg(set)
    return [e for e, algos in have.items() if set(arms) <= algos]


def _finish(label: str, text: str, n_min: int, smoke: bool) -> Verdict:
    if label == "no data":
        return Verdict(label, text)
    if smoke:
        return Verdict(NOT_TESTABLE, f"smoke records (a pipeline check): {text}")
    if n_min < MIN_RUNS:
        return Verdict(f"inconclusive: {label}", f"{text} (fewest runs per arm: {n_min} < {MIN_RUNS})")
    return Verdict(label, text)


def _pp(x: float) -> str:
    return f"{x:+.1f} pp"


def diversity_verdict(runs: pd.DataFrame, smoke: bool = False) -> Verdict:
    """"The diversity term improves the ensemble's accuracy" (line 3158): LSB with delta > 0
    against delta = 0, test accuracy of the validation-chosen ensemble."""
    envs = _envs(runs, (LSB, LSB0))
    if not envs:
        return Verdict("no data", "needs runs of LSB with and without the diversity term on one data set")
    duels = [duel(runs, LSB, LSB0, e) for e in envs]
    text = "; ".join(f"{d.env}: δ>0 {d.mean_a:.1f} % vs δ=0 {d.mean_b:.1f} % ({_pp(d.diff)}, higher in "
                     f"{d.wins}/{d.pairs} paired runs)" for d in duels)
    if all(d.a_beats_b for d in duels):
        label = "supported"
    elif all(d.b_at_least_as_good for d in duels):
        label = "not supported"
    else:
        label = "mixed"
    return _finish(label, text, min(d.n_min for d in duels), smoke)


def thesis_verdict(runs: pd.DataFrame, smoke: bool = False) -> tuple[Verdict, pd.DataFrame]:
    """"A slight reduction in generalisation loss, not worth its cost" (line 3230).

    Two parts, on every data set with the arms:

    * *reduction*: LSB (delta > 0) beats one learner of its architecture (the model each of its
      base learners is) in test accuracy;
    * *not worth its cost*: the parameters and time LSB adds buy at least as much when spent on
      an alternative: LSB does not beat the better of one wide CNN with the ensemble's parameter
      count and bagging.

    ``holds`` needs both on every data set; ``does not hold``: LSB beats one learner and both
    alternatives everywhere; ``holds, without the reduction``: LSB is no better than one learner
    anywhere (then its cost buys nothing at all); anything else is ``mixed``. Returns the
    verdict and the per-data-set table it is drawn from.
    """
    envs = _envs(runs, (LSB, SINGLE, BIG, BAG))
    if not envs:
        need = "needs runs of LSB, one learner, the wide CNN and bagging on one data set"
        return Verdict("no data", need), pd.DataFrame()
    rows, reduction, worth, none_at_all, n_min = [], [], [], [], []
    for e in envs:
        vs_single = duel(runs, LSB, SINGLE, e)
        vs_big = duel(runs, LSB, BIG, e)
        vs_bag = duel(runs, LSB, BAG, e)
        best_alt = vs_big if vs_big.mean_b >= vs_bag.mean_b else vs_bag
        r = runs[runs["env"] == e]

        def mean(algo, col):
            if col not in r:
                return float("nan")
            v = pd.to_numeric(r.loc[r["algorithm"] == algo, col], errors="coerce")
            return float(v.mean()) if v.notna().any() else float("nan")

        rows.append({
            "env": e, "lsb_test_accuracy": vs_single.mean_a, "single_test_accuracy": vs_single.mean_b,
            "gain_vs_single_pp": vs_single.diff, "lsb_wins_vs_single": f"{vs_single.wins}/{vs_single.pairs}",
            "single_big_test_accuracy": vs_big.mean_b, "bagging_test_accuracy": vs_bag.mean_b,
            "lsb_minus_best_alternative_pp": best_alt.diff,
            "lsb_parameters": mean(LSB, "n_parameters"), "single_parameters": mean(SINGLE, "n_parameters"),
            "single_big_parameters": mean(BIG, "n_parameters"), "bagging_parameters": mean(BAG, "n_parameters"),
            "parameter_ratio_lsb_to_single": mean(LSB, "n_parameters") / mean(SINGLE, "n_parameters"),
            "time_ratio_lsb_to_single": mean(LSB, "fit_wall_time_s") / mean(SINGLE, "fit_wall_time_s"),
        })
        reduction.append(vs_single.a_beats_b)
        none_at_all.append(vs_single.b_at_least_as_good)
        worth.append(vs_big.a_beats_b and vs_bag.a_beats_b)
        n_min.append(min(vs_single.n_min, vs_big.n_min, vs_bag.n_min))
    table = pd.DataFrame(rows)
    text = "; ".join(
        f"{r['env']}: LSB {r['lsb_test_accuracy']:.1f} % vs one learner {r['single_test_accuracy']:.1f} % "
        f"({_pp(r['gain_vs_single_pp'])}, {r['parameter_ratio_lsb_to_single']:.1f}x parameters, "
        f"{r['time_ratio_lsb_to_single']:.1f}x fitting time); vs the better alternative "
        f"{_pp(r['lsb_minus_best_alternative_pp'])}" for r in rows)
    if all(reduction) and not any(worth):
        label = "holds"
    elif all(none_at_all):
        label = "holds, without the reduction"
    elif all(reduction) and all(worth):
        label = "does not hold"
    else:
        label = "mixed"
    return _finish(label, text, min(n_min), smoke), table


def mean_curve(curves: pd.DataFrame, x: str, y: str) -> pd.DataFrame:
    """Mean, min and max of ``y`` over runs at every ``x`` (runs that stopped early drop out)."""
    d = curves.assign(**{y: pd.to_numeric(curves[y], errors="coerce"), x: pd.to_numeric(curves[x], errors="coerce")})
    d = d.dropna(subset=[x, y])
    if d.empty:
        return pd.DataFrame(columns=[x, "mean", "min", "max", "n"])
    g = d.groupby(x)[y]
    return pd.DataFrame({"mean": g.mean(), "min": g.min(), "max": g.max(), "n": g.size()}).reset_index()
