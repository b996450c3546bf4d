"""The chapter's claims, checked against records through the harness's verdict engine.

Each function takes a DataFrame with one row per run (columns named in its docstring) or per
iteration, and returns a :class:`harness.verdicts.Verdict`. Nothing is hard-coded: a verdict
changes when the records do. The rules are :mod:`harness.verdicts`'s: runs of two arms are paired
by seed, the effect is the mean difference with its 95 % Student-t interval, "supported" needs the
interval to exclude 0 in the claimed direction, fewer than 3 runs an arm is "not resolved", a claim
over every problem is "mixed" when the problems resolve in opposite directions, and a claim that
states a size ("about twice") is "partly supported" when only its direction holds.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from harness import verdicts as V
from harness.verdicts import Verdict

BAND = (0.5, 0.6, 0.7)  # Table 6.5: "nu around 0.5-0.7 is best"
ABOUT_TWICE = (1.5, 2.5)  # Tables 6.1/6.2: "a factor of approximately two", "the computational time is doubled"


def per_seed(df: pd.DataFrame, metric: str) -> dict[int, float]:
    """``{seed: mean of metric}`` over the complete values of ``df``."""
    if df is None or df.empty or metric not in df:
        return {}
    d = df.assign(**{metric: pd.to_numeric(df[metric], errors="coerce")}).dropna(subset=[metric])
    return {int(s): float(v) for s, v in d.groupby("seed")[metric].mean().items()}


def _digits(values: dict[int, float]) -> int:
    big = max((abs(v) for v in values.values()), default=0.0)
    return 1 if big >= 10 else 2


def better_everywhere(groups: dict[str, tuple[pd.DataFrame, pd.DataFrame]], metric: str, what_a: str, what_b: str,
                      lower_is_better: bool = True, *, profile: str, claim: str = "", quote: str = "") -> Verdict:
    """Claim: ``metric`` is better (lower by default) for a than for b in every group (e.g. problem).
    The effect per group is mean(a) − mean(b), paired by seed."""
    parts = []
    for g, (a, b) in groups.items():
        pa, pb = per_seed(a, metric), per_seed(b, metric)
        if not pa or not pb:
            parts.append(V.not_testable(g, f"{g}: no complete runs of {what_a if not pa else what_b}", profile=profile))
            continue
        e = V.difference(pa, pb, f"{g}: {metric} {what_a} − {what_b}", digits=_digits({**pa, **pb}))
        parts.append(V.directional(e, -1 if lower_is_better else 1, g, profile=profile))
    return V.combine(parts, claim, profile=profile, quote=quote)


def lower_everywhere(groups, metric, what_a, what_b, **kw) -> Verdict:
    return better_everywhere(groups, metric, what_a, what_b, lower_is_better=True, **kw)


def column_lower(runs: pd.DataFrame, col_a: str, col_b: str, metric: str, what_a: str, what_b: str,
                 group: str, **kw) -> Verdict:
    """Claim: per run, column ``col_a`` is lower than column ``col_b`` of the same row (e.g. the final
    ensemble's errors against its initial learner's), as :func:`lower_everywhere` over one ``group``;
    ``metric`` names the quantity in the verdict's text."""
    def as_metric(col):
        return runs.assign(**{metric: runs[col]}) if col in runs else runs.iloc[0:0]
    return lower_everywhere({group: (as_metric(col_a), as_metric(col_b))}, metric, what_a, what_b, **kw)


def lower_by_factor(a: pd.DataFrame, b: pd.DataFrame, metric: str, what_a: str, what_b: str,
                    band: tuple[float, float] = ABOUT_TWICE, *, profile: str, claim: str = "",
                    quote: str = "") -> Verdict:
    """Claim: ``metric`` is lower for a than for b, by a factor mean(b) / mean(a) inside ``band``.
    Direction and size are judged apart (:func:`harness.verdicts.sized`)."""
    pa, pb = per_seed(a, metric), per_seed(b, metric)
    if not pa or not pb:
        return V.not_testable(claim, f"runs of both {what_a} and {what_b} are needed", profile=profile, quote=quote)
    e = V.difference(pa, pb, f"{metric} {what_a} − {what_b}", digits=_digits({**pa, **pb}))
    direction = V.directional(e, -1, claim, profile=profile, quote=quote)
    paired = e.paired
    factor = float(np.mean(list(pb.values())) / np.mean(list(pa.values())))
    seeds = sorted(set(pa) & set(pb)) if paired else None
    ci = V.ratio_interval([pb[s] for s in seeds] if paired else list(pb.values()),
                           [pa[s] for s in seeds] if paired else list(pa.values()), paired)
    return V.sized(direction, factor, band, f"factor {what_b}/{what_a}", ci)


def nl_beats_ll(runs: pd.DataFrame, metric: str = "misclassified_val", *, profile: str, claim: str = "NL below LL",
                quote: str = "") -> Verdict:
    """Tables 6.3/6.4: NL has fewer validation errors than LL on every problem.

    ``runs``: columns ``env``, ``variant`` ("NL"/"LL"), ``seed`` and ``metric``.
    """
    if runs.empty:
        return V.not_testable(claim, "no complete LL/NL runs", profile=profile, quote=quote)
    groups = {env: (g[g["variant"] == "NL"], g[g["variant"] == "LL"]) for env, g in runs.groupby("env")}
    return lower_everywhere(groups, metric, "NL", "LL", profile=profile, claim=claim, quote=quote)


def generation_phase_helps(with_gen: pd.DataFrame, without: pd.DataFrame, metric: str = "misclassified_val",
                           time: str = "dda_time_s", *, profile: str, claim: str = "", quote: str = "") -> Verdict:
    """Table 6.2: the generation phase lowers validation error (the direction) at about twice the
    time (the size: mean time with / without inside :data:`ABOUT_TWICE`).

    Both frames: columns ``seed``, ``metric`` and ``time``.
    """
    pw, po = per_seed(with_gen, metric), per_seed(without, metric)
    if not pw or not po:
        return V.not_testable(claim, "runs with and without the generation phase are both needed", profile=profile,
                              quote=quote)
    e = V.difference(pw, po, f"{metric} with − without", digits=_digits({**pw, **po}))
    direction = V.directional(e, -1, claim, profile=profile, quote=quote)
    tw, to = per_seed(with_gen, time), per_seed(without, time)
    ratio = float(np.mean(list(tw.values())) / np.mean(list(to.values())))
    ci = V.ratio_interval(list(tw.values()), list(to.values()), paired=False)
    return V.sized(direction, ratio, ABOUT_TWICE, "time ratio with/without", ci)


def nu_band_best(runs: pd.DataFrame, metric: str = "misclassified_val", band=BAND, *, profile: str, claim: str = "",
                 quote: str = "") -> Verdict:
    """Table 6.5: a nu in 0.5-0.7 gives fewer validation errors than any nu outside it.

    The effect is the best in-band nu (lowest mean) minus the best nu outside the band, paired by
    seed: the claim holds when even the best outside nu is worse. Choosing both arms by their means
    favours a difference, which the interval (of these two arms' runs) does not account for.
    ``runs``: columns ``nu``, ``seed``, ``metric``.
    """
    if runs.empty:
        return V.not_testable(claim, "no complete runs", profile=profile, quote=quote)
    runs = runs.assign(nu=runs["nu"].astype(float))
    means = runs.groupby("nu")[metric].mean().sort_index()
    inside = means[[any(np.isclose(nu, b) for b in band) for nu in means.index]]
    outside = means[[not any(np.isclose(nu, b) for b in band) for nu in means.index]]
    text = "mean " + metric + " per ν: " + ", ".join(f"{nu:g}: {v:.1f}" for nu, v in means.items())
    if inside.empty or outside.empty:
        return V.not_testable(claim, text + " (needs ν inside and outside the band)", profile=profile, quote=quote)
    nu_in, nu_out = float(inside.idxmin()), float(outside.idxmin())
    pin = per_seed(runs[np.isclose(runs["nu"], nu_in)], metric)
    pout = per_seed(runs[np.isclose(runs["nu"], nu_out)], metric)
    e = V.difference(pin, pout, f"{metric} ν = {nu_in:g} − ν = {nu_out:g} (best inside − best outside)",
                     digits=_digits({**pin, **pout}))
    return V.directional(e, -1, claim, profile=profile, note=text, quote=quote)


def ensemble_beats_best_learner(runs: dict[str, pd.DataFrame], ensemble: str = "val_accuracy",
                                learner: str = "best_learner_val_accuracy", *, profile: str, claim: str = "",
                                quote: str = "") -> Verdict:
    """Tables 6.6/6.7: the ensemble's validation accuracy exceeds its best member's, per run (the
    effect is the mean of ensemble − best learner over runs, in points).

    ``runs``: name (e.g. "strong") -> frame with columns ``seed``, ``ensemble`` and ``learner``.
    """
    parts = []
    for name, df in runs.items():
        if df.empty:
            parts.append(V.not_testable(name, f"no complete {name} runs", profile=profile))
            continue
        diff = pd.to_numeric(df[ensemble], errors="coerce") - pd.to_numeric(df[learner], errors="coerce")
        e = V.one_sample(diff.dropna().to_list(), f"{name}: ensemble − best learner (points)")
        parts.append(V.directional(e, +1, name, profile=profile))
    return V.combine(parts, claim, profile=profile, quote=quote)


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's rank correlation (average ranks for ties); NaN for constant input."""
    from scipy.stats import spearmanr

    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 3 or np.all(x == x[0]) or np.all(y == y[0]):
        return float("nan")
    return float(spearmanr(x, y).statistic)


def diversity_grows_as_error_falls(curves: pd.DataFrame, diversity: str = "diversity_train",
                                   error: str = "misclassified_val", group: str = "variant", *, profile: str,
                                   claim: str = "", quote: str = "") -> Verdict:
    """Figures 6.3/6.4: over the refinement iterations of each run, average diversity and
    validation error move in opposite directions: the runs' Spearman ρ is negative, in every group (its
    mean over runs in Fisher's z, :func:`harness.verdicts.mean_correlation`).

    ``curves``: one row per iteration with columns ``run`` (an id), ``group``, ``diversity``, ``error``.
    """
    if curves.empty:
        return V.not_testable(claim, "no iteration curves", profile=profile, quote=quote)
    parts = []
    for g, c in curves.groupby(group):
        rhos = np.array([spearman(r[diversity].to_numpy(), r[error].to_numpy()) for _, r in c.groupby("run")])
        rhos = rhos[~np.isnan(rhos)]
        if rhos.size == 0:
            parts.append(V.not_testable(g, f"{g}: too few iterations", profile=profile))
            continue
        parts.append(V.directional(V.mean_correlation(rhos, f"{g}: Spearman ρ(diversity, val. error)"), -1, g,
                                   profile=profile))
    return V.combine(parts, claim, profile=profile, quote=quote)


def improves_after(curves: pd.DataFrame, start: int, error: str = "misclassified_val") -> dict[str, tuple[dict, dict]]:
    """Per group (``variant``): ({run: error at refinement iteration ``start``}, {run: error at the
    last one}), for the runs that go on past ``start``.

    ``curves``: refinement rows with columns ``variant``, ``run``, ``iteration`` and ``error``.
    """
    out = {}
    for var, c in curves.groupby("variant"):
        at_start, at_last = {}, {}
        for i, (_, r) in enumerate(c.groupby("run")):
            r = r.sort_values("iteration")
            at = r[r["iteration"] == start]
            if at.empty or r["iteration"].iloc[-1] <= start:
                continue
            at_start[i] = float(at[error].iloc[0])
            at_last[i] = float(r[error].iloc[-1])
        if at_start:
            out[var] = (at_start, at_last)
    return out


def keeps_improving(pair: tuple[dict, dict] | None, start: int, expect: bool, what: str, margin: float, *,
                    profile: str, claim: str = "", quote: str = "") -> Verdict:
    """Claim: after iteration ``start`` the error still falls (``expect`` True: the improvement
    error(start) − error(last) is positive) or no longer does (False: the improvement is below
    ``margin``, :func:`harness.verdicts.absent`)."""
    if pair is None:
        return V.not_testable(claim, f"no {what} run goes past refinement iteration {start}", profile=profile,
                              quote=quote)
    at_start, at_last = pair
    e = V.difference(at_start, at_last, f"{what}: validation errors at iteration {start} − at the last", paired=True,
                     digits=1)
    if expect:
        return V.directional(e, +1, claim, profile=profile, quote=quote)
    return V.absent(e, margin, claim, profile=profile, quote=quote)
