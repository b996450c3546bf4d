"""The chapter's claims, checked against records: pure functions of per-run tables.

Each function takes a DataFrame with one row per run (columns named in its docstring) or per
iteration, and returns a :class:`Verdict`. Nothing is hard-coded: a verdict changes when the
records do. The rules, shared by all claims:

* ``supported``: the claimed direction holds for the mean on every problem/arm the claim covers
  and, where runs are paired by seed, in more than half of the pairs;
* ``not supported``: the opposite direction holds for the mean everywhere;
* ``mixed``: neither;
* any of these is prefixed ``inconclusive:`` when an arm has fewer than :data:`MIN_RUNS` runs;
* ``no data`` when an arm is missing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

MIN_RUNS = 3
BAND = (0.5, 0.6, 0.7)  # Table 6.5: "nu around 0.5-0.7 is best"
ABOUT_TWICE = (1.5, 2.5)  # Table 6.2: "the computational time is doubled"


@dataclass(frozen=True)
class Verdict:
    label: str  # supported | not supported | mixed | no data, possibly "inconclusive: ..."
    text: str

    def __str__(self) -> str:
        return f"**{self.label}**: {self.text}"


def _finish(label: str, text: str, n_min: int) -> Verdict:
    if label != "no data" and n_min < MIN_RUNS:
        label = f"inconclusive: {label}"
        text += f" (fewest runs per arm: {n_min} < {MIN_RUNS})"
    return Verdict(label, text)


@dataclass(frozen=True)
class Comparison:
    mean_a: float
    mean_b: float
    n_a: int
    n_b: int
    wins: int  # paired seeds where a is better than b
    pairs: int
    lower_is_better: bool = True

    @property
    def a_better(self) -> bool:
        return self.mean_a < self.mean_b if self.lower_is_better else self.mean_a > self.mean_b

    @property
    def b_at_least_as_good(self) -> bool:
        return not self.a_better

    @property
    def majority(self) -> bool:
        return self.pairs == 0 or self.wins > self.pairs / 2


def compare(a: pd.DataFrame, b: pd.DataFrame, metric: str, lower_is_better: bool = True) -> Comparison | None:
    """Is ``metric`` better (lower, or higher) in runs ``a`` than in runs ``b``? Paired by ``seed``."""
    a = a.dropna(subset=[metric]) if not a.empty and metric in a else a.iloc[0:0]
    b = b.dropna(subset=[metric]) if not b.empty and metric in b else b.iloc[0:0]
    if a.empty or b.empty:
        return None
    pa = a.groupby("seed")[metric].mean()
    pb = b.groupby("seed")[metric].mean()
    common = pa.index.intersection(pb.index)
    better = pa.loc[common] < pb.loc[common] if lower_is_better else pa.loc[common] > pb.loc[common]
    return Comparison(float(a[metric].mean()), float(b[metric].mean()), len(a), len(b), int(better.sum()),
                      len(common), lower_is_better)


def compare_lower(a: pd.DataFrame, b: pd.DataFrame, metric: str) -> Comparison | None:
    return compare(a, b, metric, lower_is_better=True)


def better_everywhere(groups: dict[str, tuple[pd.DataFrame, pd.DataFrame]], metric: str, what_a: str, what_b: str,
                      lower_is_better: bool = True) -> Verdict:
    """Claim: ``metric`` is better (lower by default) for a than for b in every group (e.g. problem)."""
    comps = {g: compare(a, b, metric, lower_is_better) for g, (a, b) in groups.items()}
    if not comps or any(c is None for c in comps.values()):
        missing = [g for g, c in comps.items() if c is None]
        return Verdict("no data", f"no complete runs for {', '.join(missing) or 'any group'}")
    word = "lower" if lower_is_better else "higher"
    parts = [f"{g}: {c.mean_a:.1f} vs {c.mean_b:.1f}, {what_a} {word} in {c.wins}/{c.pairs} paired runs"
             for g, c in comps.items()]
    if all(c.a_better and c.majority for c in comps.values()):
        label = "supported"
    elif all(c.b_at_least_as_good for c in comps.values()):
        label = "not supported"
    else:
        label = "mixed"
    n_min = min(min(c.n_a, c.n_b) for c in comps.values())
    return _finish(label, f"mean {metric}, {what_a} vs {what_b}: " + "; ".join(parts), n_min)


def lower_everywhere(groups, metric, what_a, what_b) -> Verdict:
    return better_everywhere(groups, metric, what_a, what_b, lower_is_better=True)


def column_lower(runs: pd.DataFrame, col_a: str, col_b: str, metric: str, what_a: str, what_b: str,
                 group: str) -> Verdict:
    """Claim: per run, column ``col_a`` is lower than column ``col_b`` of the same row (e.g. the final
    ensemble's errors against its initial learner's), as :func:`lower_everywhere` over one ``group``;
    ``metric`` names the quantity in the verdict's text."""
    def as_metric(col):
        return runs.assign(**{metric: runs[col]}) if col in runs else runs.iloc[0:0]
    return lower_everywhere({group: (as_metric(col_a), as_metric(col_b))}, metric, what_a, what_b)


def higher_everywhere(groups, metric, what_a, what_b) -> Verdict:
    return better_everywhere(groups, metric, what_a, what_b, lower_is_better=False)


def lower_by_factor(a: pd.DataFrame, b: pd.DataFrame, metric: str, what_a: str, what_b: str,
                    band: tuple[float, float] = ABOUT_TWICE) -> Verdict:
    """Claim: ``metric`` is lower for a than for b, by a factor mean(b) / mean(a) inside ``band``.

    Direction and size are judged apart: the direction as in :func:`lower_everywhere` (mean and most
    seed pairs); a right direction with a factor outside the band is "partly supported".
    """
    c = compare_lower(a, b, metric)
    if c is None:
        return Verdict("no data", f"runs of both {what_a} and {what_b} are needed")
    factor = c.mean_b / c.mean_a if c.mean_a > 0 else float("inf")
    text = (f"mean {metric} {c.mean_a:.1f} ({what_a}) vs {c.mean_b:.1f} ({what_b}), {what_a} lower in {c.wins}/{c.pairs} "
            f"paired runs; factor {what_b}/{what_a} {factor:.2f} (claimed: {band[0]}–{band[1]})")
    if c.a_better and c.majority:
        label = "supported" if band[0] <= factor <= band[1] else "partly supported (lower, factor off)"
    elif c.b_at_least_as_good:
        label = "not supported"
    else:
        label = "mixed"
    return _finish(label, text, min(c.n_a, c.n_b))


def nl_beats_ll(runs: pd.DataFrame, metric: str = "misclassified_val") -> Verdict:
    """Tables 6.3/6.4: NL has fewer validation errors than LL on every problem.

    ``runs``: columns ``env``, ``variant`` ("NL"/"LL"), ``seed`` and ``metric``.
    """
    if runs.empty:
        return Verdict("no data", "no complete LL/NL runs")
    groups = {env: (g[g["variant"] == "NL"], g[g["variant"] == "LL"]) for env, g in runs.groupby("env")}
    return lower_everywhere(groups, metric, "NL", "LL")


def generation_phase_helps(with_gen: pd.DataFrame, without: pd.DataFrame, metric: str = "misclassified_val",
                           time: str = "dda_time_s") -> Verdict:
    """Table 6.2: the generation phase lowers validation error at about twice the time.

    Both frames: columns ``seed``, ``metric`` and ``time``.
    """
    c = compare_lower(with_gen, without, metric)
    if c is None:
        return Verdict("no data", "runs with and without the generation phase are both needed")
    ratio = float(with_gen[time].mean() / without[time].mean())
    about_twice = ABOUT_TWICE[0] <= ratio <= ABOUT_TWICE[1]
    lower = c.a_better and c.majority
    text = (f"validation errors {c.mean_a:.1f} with vs {c.mean_b:.1f} without (with lower in {c.wins}/{c.pairs} "
            f"paired runs); time ratio with/without {ratio:.2f} (\"about twice\": {ABOUT_TWICE[0]}–{ABOUT_TWICE[1]})")
    if lower and about_twice:
        label = "supported"
    elif lower:
        label = "partly supported (lower error, time ratio off)"
    elif c.b_at_least_as_good:
        label = "not supported"
    else:
        label = "mixed"
    return _finish(label, text, min(c.n_a, c.n_b))


def nu_band_best(runs: pd.DataFrame, metric: str = "misclassified_val", band=BAND) -> Verdict:
    """Table 6.5: the nu with the lowest mean validation error lies in 0.5-0.7.

    ``runs``: columns ``nu``, ``metric``.
    """
    if runs.empty:
        return Verdict("no data", "no complete runs")
    means = runs.groupby("nu")[metric].mean().sort_index()
    counts = runs.groupby("nu")[metric].count()
    best = float(means.idxmin())
    in_band = any(np.isclose(best, b) for b in band)
    band_mean = means[[any(np.isclose(n, b) for b in band) for n in means.index]]
    outside = means[[not any(np.isclose(n, b) for b in band) for n in means.index]]
    text = (f"lowest mean {metric} at nu = {best:g} ({means.min():.1f}); "
            + ", ".join(f"{n:g}: {v:.1f}" for n, v in means.items()))
    if band_mean.empty or outside.empty:
        return _finish("no data", text + " (needs nu inside and outside the band)", int(counts.min()))
    label = "supported" if in_band else "not supported"
    text += f"; best inside the band {band_mean.min():.1f} vs best outside {outside.min():.1f}"
    return _finish(label, text, int(counts.min()))


def ensemble_beats_best_learner(runs: dict[str, pd.DataFrame], ensemble: str = "val_accuracy",
                                learner: str = "best_learner_val_accuracy") -> Verdict:
    """Tables 6.6/6.7: the ensemble's validation accuracy exceeds its best member's, per run.

    ``runs``: name (e.g. "strong") -> frame with columns ``ensemble`` and ``learner`` (accuracies).
    """
    parts, labels, n_min = [], [], 10**9
    for name, df in runs.items():
        if df.empty:
            return Verdict("no data", f"no complete {name} runs")
        diff = df[ensemble] - df[learner]
        wins = int((diff > 0).sum())
        n_min = min(n_min, len(df))
        parts.append(f"{name}: ensemble − best learner {diff.mean():+.2f} points, ensemble higher in {wins}/{len(df)} runs")
        labels.append("supported" if diff.mean() > 0 and wins > len(df) / 2 else
                      "not supported" if diff.mean() <= 0 else "mixed")
    if not labels:
        return Verdict("no data", "no runs")
    label = labels[0] if len(set(labels)) == 1 else "mixed"
    return _finish(label, "; ".join(parts), n_min)


def spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's rank correlation (average ranks for ties); NaN for constant input."""
    from scipy.stats import spearmanr

    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.size < 3 or np.all(x == x[0]) or np.all(y == y[0]):
        return float("nan")
    return float(spearmanr(x, y).statistic)


def diversity_grows_as_error_falls(curves: pd.DataFrame, diversity: str = "diversity_train",
                                   error: str = "misclassified_val", group: str = "variant") -> Verdict:
    """Figures 6.3/6.4: over the refinement iterations of each run, average diversity and
    validation error move in opposite directions (Spearman rho < 0), in most runs of each group.

    ``curves``: one row per iteration with columns ``run`` (an id), ``group``, ``diversity``, ``error``.
    """
    if curves.empty:
        return Verdict("no data", "no iteration curves")
    parts, labels, n_min = [], [], 10**9
    for g, c in curves.groupby(group):
        rhos = np.array([spearman(r[diversity].to_numpy(), r[error].to_numpy()) for _, r in c.groupby("run")])
        rhos = rhos[~np.isnan(rhos)]
        n_min = min(n_min, len(rhos))
        if rhos.size == 0:
            parts.append(f"{g}: too few iterations")
            labels.append("no data")
            continue
        neg = int((rhos < 0).sum())
        parts.append(f"{g}: median Spearman ρ(diversity, val. error) {np.median(rhos):+.2f}, negative in {neg}/{rhos.size} runs")
        labels.append("supported" if np.median(rhos) < 0 and neg > rhos.size / 2 else
                      "not supported" if np.median(rhos) >= 0 else "mixed")
    if "no data" in labels:
        return Verdict("no data", "; ".join(parts))
    label = labels[0] if len(set(labels)) == 1 else "mixed"
    return _finish(label, "; ".join(parts), n_min)


def improves_after(curves: pd.DataFrame, start: int, error: str = "misclassified_val") -> dict[str, Comparison]:
    """Per group (``variant``): the error at refinement iteration ``start`` against the error at the
    last one, paired by run. ``Comparison.a_better`` means the last is lower (still improving).

    ``curves``: refinement rows with columns ``variant``, ``run``, ``iteration`` and ``error``.
    """
    out = {}
    for var, c in curves.groupby("variant"):
        first, last = [], []
        for _, r in c.groupby("run"):
            r = r.sort_values("iteration")
            at = r[r["iteration"] == start]
            if at.empty or r["iteration"].iloc[-1] <= start:
                continue
            first.append(float(at[error].iloc[0]))
            last.append(float(r[error].iloc[-1]))
        if first:
            f, l_ = np.array(first), np.array(last)
            out[var] = Comparison(float(l_.mean()), float(f.mean()), len(l_), len(f), int((l_ < f).sum()), len(f))
    return out


def keeps_improving(comp: Comparison | None, start: int, expect: bool, what: str) -> Verdict:
    """Claim: after iteration ``start`` the error still falls (``expect`` True) or no longer does (False)."""
    if comp is None:
        return Verdict("no data", f"no {what} run reaches iteration {start}")
    text = (f"{what}: validation errors {comp.mean_b:.1f} at refinement iteration {start} vs {comp.mean_a:.1f} at the last, "
            f"lower at the last in {comp.wins}/{comp.pairs} runs")
    falls = comp.a_better and comp.majority
    flat = not comp.a_better and comp.wins <= comp.pairs / 2
    label = ("supported" if falls else "not supported" if flat else "mixed") if expect else \
            ("supported" if flat else "not supported" if falls else "mixed")
    return _finish(label, text, comp.n_a)

