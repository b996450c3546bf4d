"""One verdict engine for every chapter: the vocabulary, the rules and the interval behind each claim.

Vocabulary (:data:`LABELS`):

* ``supported``: the 95 % interval of the effect excludes 0 in the claimed direction;
* ``contradicted``: it excludes 0 the other way;
* ``not resolved``: it contains 0, or an arm has fewer than :data:`MIN_RUNS` runs (always, however
  far apart two runs a side are);
* ``partly supported``: a claim that states a size ("about twice") whose direction is supported and
  whose size is not (direction and size are judged apart, :func:`sized`);
* ``mixed``: the claim's readings (two sampling rates, two problems of "on every problem") resolve in
  opposite directions (:func:`combine`);
* ``not testable at this budget``: the claim is about something the profile does not run (the end
  of 1M steps under a reduced budget, a success rate nobody reaches).

Every label but the last carries "at this budget" when the profile is not ``full``, and every cell
prints n per arm, the effect and its interval (:meth:`Verdict.cell`).

The interval. Runs of two arms that share seeds are paired (the effect is the mean of the per-seed
differences, its interval Student-t with n − 1 degrees of freedom); otherwise the arms are taken
apart (the effect is the difference of the means, its interval Welch's, which does not assume equal
variances); one arm against a fixed value (a share against 0.5, a correlation against 0) is the
Student-t interval of its runs' mean (:func:`t_interval`, :func:`welch_interval`, ``scipy.stats``).
A size ("about twice") gets Fieller's interval of the ratio of the means (:func:`ratio_interval`).

Why Student-t and not the percentile bootstrap used before: with 3-6 runs an arm a bootstrap over
runs is far too narrow (it never widens for the few runs it resamples). Simulated through
:func:`difference` and :func:`directional` (paired normal runs, no effect, 3000 cases each), the
bootstrap called a non-effect "supported" in 13.9 % of cases at n = 3, 8.7 % at n = 5 and 5.0 % at
n = 10, against the 2.5 % a one-sided 95 % statement promises. Measured the same way for these
intervals (4000 cases per cell; ``tests/test_verdicts.py`` repeats it in every ``make test``), the
rate of "supported" in the claimed direction (and of "contradicted", the other) under no effect:

============  =====================================  =====================================
runs           paired (n = 3 / 4 / 5 / 6 / 10)        unpaired, Welch (same n)
============  =====================================  =====================================
normal         2.6 / 2.5 / 2.5 / 2.8 / 2.1 %          1.6 / 1.6 / 2.2 / 2.4 / 2.6 %
log-normal     1.3 / 1.2 / 1.4 / 1.6 / 1.1 %          0.8 / 0.7 / 1.1 / 1.3 / 1.6 %
Pareto (2.5)   1.2 / 0.9 / 1.1 / 1.1 / 1.4 %          1.3 / 1.1 / 0.9 / 1.2 / 1.2 %
============  =====================================  =====================================

(Monte-Carlo error about ±0.25 points.) Two arms drawn from one skewed, heavy-tailed distribution
differ symmetrically, and the t interval is conservative for heavy tails. The price: an effect must be
larger to be found: a per-run difference of 3 standard deviations of the runs is found in about 90 % of
cases at n = 5, 1.5 standard deviations in 44 %. One arm against a fixed value is the exception: a
strongly skewed per-run quantity (log-normal, no effect) gives the t interval's wrong-side rate of
16-22 % at these n; the one-arm claims here are shares, correlations and accuracy differences
bounded on both sides, and their verdicts say n.

Identical runs (no spread) give no interval, whatever their mean: a verdict on them is "not resolved"
(the cell says "identical runs"). A claim that something is never reached ("neither variant solves
the task") is "not testable at this budget" unless some run of an arm of the same figure, or of a
positive control, reaches it (:func:`unreached`, :func:`never_reached`): otherwise the budget cannot
tell "does not reach" from "does not reach yet".

A claim over runs paired by seed, the effect the mean difference of a per-run measure::

    effect = difference({0: 812.0, 1: 790.5, 2: 845.1}, {0: 701.3, 1: 760.0, 2: 699.8}, "speed C-DSAC − SAC")
    verdict = directional(effect, +1, "C-DSAC learns faster than SAC", profile="medium")
    verdict.cell()  # 'not resolved at this budget (speed C-DSAC − SAC +95.50, 95 % CI [...] (n = 3/3 paired))'
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np
from scipy import stats

SUPPORTED = "supported"
PARTLY = "partly supported"
CONTRADICTED = "contradicted"
MIXED = "mixed"
NOT_RESOLVED = "not resolved"
NOT_TESTABLE = "not testable at this budget"
LABELS = (SUPPORTED, PARTLY, CONTRADICTED, MIXED, NOT_RESOLVED, NOT_TESTABLE)

MIN_RUNS = 3
CONFIDENCE = 0.95


@dataclass(frozen=True)
class Effect:
    """An effect and its 95 % interval: ``estimate`` is mean(a) − mean(b) (or of the per-run values
    for one arm), ``n_a``/``n_b`` the runs behind it (equal when paired)."""

    name: str  # what is measured, e.g. "validation errors, NL − LL"
    estimate: float
    low: float
    high: float
    n_a: int
    n_b: int | None = None  # None: one arm (a per-run value against a fixed reference)
    paired: bool = False
    digits: int = 2
    no_interval: str = ""  # why there is no interval (too few runs, identical runs); "" when there is one

    def text(self) -> str:
        d = self.digits
        n = f"n = {self.n_a}" if self.n_b is None else f"n = {self.n_a}/{self.n_b}{' paired' if self.paired else ''}"
        if not np.isfinite(self.low):
            return f"{self.name} {self.estimate:+.{d}f} ({n}, {self.no_interval or TOO_FEW})"
        return f"{self.name} {self.estimate:+.{d}f}, 95 % CI [{self.low:+.{d}f}, {self.high:+.{d}f}] ({n})"

    @property
    def n_min(self) -> int:
        return min(self.n_a, self.n_b if self.n_b is not None else self.n_a)


@dataclass(frozen=True)
class Verdict:
    """A claim, its label, the effects it rests on and the words that go with them."""

    label: str
    claim: str = ""
    effects: tuple[Effect, ...] = ()
    note: str = ""  # what else the reader needs (readings, a factor, why not testable)
    profile: str = "full"
    quote: str = ""  # the thesis's words, with their line
    parts: tuple[Verdict, ...] = field(default=(), repr=False)
    caveat: str = ""  # what limits the verdict beyond its numbers (another reading, another data size): CLAIMS.md prints it

    def __post_init__(self) -> None:
        if self.label not in LABELS:
            raise ValueError(f"verdict label {self.label!r} not in {LABELS}")

    @property
    def reduced(self) -> bool:
        return self.profile != "full"

    @property
    def shown_label(self) -> str:
        """The label as printed: "at this budget" added whenever the profile is not ``full``."""
        if self.reduced and self.label != NOT_TESTABLE:
            return f"{self.label} at this budget"
        return self.label

    @property
    def evidence(self) -> str:
        bits = [e.text() for e in self.effects] + ([self.note] if self.note else [])
        return "; ".join(bits)

    def cell(self) -> str:
        """One table cell: label, n per arm, effect and interval."""
        ev = self.evidence
        return f"{self.shown_label} ({ev})" if ev else self.shown_label

    def line(self) -> str:
        """A bullet of a report section: the claim, the label in bold, the evidence."""
        ev = self.evidence
        head = f"{self.claim}: " if self.claim else ""
        return f"{head}**{self.shown_label}**" + (f" ({ev})" if ev else "") + (f". *Caveat:* {self.caveat}" if self.caveat else "")

    def __str__(self) -> str:
        return self.line()


# ---------------------------------------------------------------------------------- intervals

ZERO_SPREAD = "identical runs: no spread, so no interval"
TOO_FEW = "too few runs for an interval"


@lru_cache(maxsize=256)
def _t_quantile(df: float) -> float:
    return float(stats.t.ppf(1 - (1 - CONFIDENCE) / 2, df))


def _no_interval(*arms: np.ndarray) -> str:
    """Why ``arms`` give no interval ("" when they do): fewer than 2 runs in an arm, or no spread."""
    if any(a.size < 2 for a in arms):
        return TOO_FEW
    if all(not np.ptp(a) > 1e-9 * max(1.0, float(np.max(np.abs(a)))) for a in arms):  # float noise is no spread
        return ZERO_SPREAD
    return ""


def t_interval(values: Sequence[float]) -> tuple[float, float]:
    """95 % Student-t interval of the mean of ``values`` (n − 1 degrees of freedom); NaN for fewer
    than 2 runs or runs without spread (identical values are no evidence of how far the mean could be)."""
    v = np.asarray(values, float)
    if _no_interval(v):
        return float("nan"), float("nan")
    half = _t_quantile(v.size - 1) * float(v.std(ddof=1)) / np.sqrt(v.size)
    return float(v.mean() - half), float(v.mean() + half)


def _welch_df(sa: float, sb: float, na: int, nb: int) -> float:
    """Welch–Satterthwaite degrees of freedom of two squared standard errors ``sa``, ``sb`` (of na, nb runs)."""
    return (sa + sb) ** 2 / ((sa ** 2 / (na - 1) if sa else 0.0) + (sb ** 2 / (nb - 1) if sb else 0.0))


def welch_interval(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """95 % Welch interval of mean(a) − mean(b) (unpaired arms, variances not assumed equal; the
    Welch–Satterthwaite degrees of freedom); NaN when an arm has fewer than 2 runs or neither has spread."""
    va, vb = np.asarray(a, float), np.asarray(b, float)
    if _no_interval(va, vb):
        return float("nan"), float("nan")
    sa, sb = va.var(ddof=1) / va.size, vb.var(ddof=1) / vb.size
    df = _welch_df(sa, sb, va.size, vb.size)
    half = _t_quantile(float(df)) * float(np.sqrt(sa + sb))
    d = float(va.mean() - vb.mean())
    return d - half, d + half


def ratio_interval(a: Sequence[float], b: Sequence[float], paired: bool) -> tuple[float, float]:
    """95 % Fieller interval of mean(a) / mean(b) (a size claim such as "about twice").

    The set of ratios r for which mean(a) − r·mean(b) is inside its Student-t interval (paired: the
    per-run a − r·b, n − 1 degrees of freedom; unpaired: Welch's). Unbounded (NaN) when mean(b) is not
    itself clear of 0 at this level, or the runs give no interval."""
    va, vb = np.asarray(a, float), np.asarray(b, float)
    if _no_interval(va, vb) or (paired and va.size != vb.size):
        return float("nan"), float("nan")
    ma, mb = float(va.mean()), float(vb.mean())
    if paired:
        cov = np.cov(va, vb, ddof=1) / va.size
        saa, sbb, sab = float(cov[0, 0]), float(cov[1, 1]), float(cov[0, 1])
        t = _t_quantile(va.size - 1)
    else:
        saa, sbb, sab = float(va.var(ddof=1) / va.size), float(vb.var(ddof=1) / vb.size), 0.0
        df = _welch_df(saa, sbb, va.size, vb.size)
        t = _t_quantile(float(df))
    # (ma − r mb)² ≤ t² (saa − 2 r sab + r² sbb): a quadratic A r² + B r + C ≤ 0
    A, B, C = mb ** 2 - t ** 2 * sbb, -2 * (ma * mb - t ** 2 * sab), ma ** 2 - t ** 2 * saa
    disc = B ** 2 - 4 * A * C
    if A <= 0 or disc < 0:
        return float("nan"), float("nan")
    root = np.sqrt(disc)
    return float((-B - root) / (2 * A)), float((-B + root) / (2 * A))


# ---------------------------------------------------------------------------------- effects


def _values(x: Mapping[int, float] | Sequence[float]) -> np.ndarray:
    return np.array(list(x.values()) if isinstance(x, Mapping) else list(x), float)


def difference(a: Mapping[int, float] | Sequence[float], b: Mapping[int, float] | Sequence[float], name: str,
               paired: bool | None = None, digits: int = 2) -> Effect:
    """The effect mean(a) − mean(b) with its 95 % interval.

    ``a`` and ``b`` are per-run values, as ``{seed: value}`` or plain sequences. ``paired=None``
    pairs by seed when both are mappings with the same seeds; ``True`` insists (only the common seeds
    are used), ``False`` takes the arms apart. Paired: the Student-t interval of the mean per-seed
    difference; unpaired: Welch's interval.
    """
    if paired is None:
        paired = isinstance(a, Mapping) and isinstance(b, Mapping) and set(a) == set(b)
    if paired:
        if not (isinstance(a, Mapping) and isinstance(b, Mapping)):
            raise ValueError("paired runs need {seed: value} mappings on both sides")
        seeds = sorted(set(a) & set(b))
        d = np.array([a[s] - b[s] for s in seeds], float)
        low, high = t_interval(d)
        est = float(d.mean()) if d.size else float("nan")
        return Effect(name, est, low, high, len(seeds), len(seeds), True, digits, _no_interval(d))
    va, vb = _values(a), _values(b)
    low, high = welch_interval(va, vb)
    est = float(va.mean() - vb.mean()) if va.size and vb.size else float("nan")
    return Effect(name, est, low, high, int(va.size), int(vb.size), False, digits, _no_interval(va, vb))


def one_sample(values: Mapping[int, float] | Sequence[float], name: str, reference: float = 0.0,
               digits: int = 2) -> Effect:
    """The effect mean(values) − ``reference`` with its Student-t interval (one arm against a fixed value)."""
    v = _values(values) - reference
    low, high = t_interval(v)
    return Effect(name, float(v.mean()) if v.size else float("nan"), low, high, int(v.size), None, False, digits,
                  _no_interval(v))


RHO_CLIP = 0.95  # |ρ| a run's correlation is clipped to before Fisher's z (an exact ±1 has z = ±∞)


def mean_correlation(rhos: Mapping[int, float] | Sequence[float], name: str, digits: int = 2) -> Effect:
    """The runs' typical correlation with its 95 % interval, drawn in Fisher's z: the Student-t interval of the
    mean of z = atanh(ρ) over the runs, mapped back with tanh, so that estimate and bounds stay in (−1, +1).
    The estimate is tanh(mean z), not the mean of ρ; 0 lies in the interval exactly when it lies in the z
    interval, so a directional rule on this effect is a t-test of the z values.

    Why not the t-interval of the mean ρ: a run's ρ over few iterations is bounded, discrete and skewed
    near ±1, and by simulation (``tests/test_verdicts.py``; 3 or 5 runs of 4 to 30 iterations) that interval
    calls a non-correlation "supported" in up to 3.3 % of cases a side (2.5 % promised) and covers the mean in
    as few as 90 %. Fisher's z keeps both. Each run's |ρ| is clipped to :data:`RHO_CLIP` first (few iterations
    often give an exact ±1): 0.95 kept both rates over the simulated grid, where 0.9 and 0.999 let the
    coverage drop to 93 %."""
    r = _values(rhos)
    if np.any(np.abs(r) > 1.0 + 1e-12):
        raise ValueError(f"a correlation lies in [-1, 1]; got {r[np.abs(r) > 1.0 + 1e-12].tolist()}")
    z = np.arctanh(np.clip(r, -RHO_CLIP, RHO_CLIP))
    low, high = t_interval(z)
    est = float(np.tanh(z.mean())) if z.size else float("nan")
    return Effect(name, est, float(np.tanh(low)), float(np.tanh(high)), int(z.size), None, False, digits,
                  _no_interval(z))


# ---------------------------------------------------------------------------------- rules


def directional(effect: Effect, direction: int, claim: str = "", *, profile: str, note: str = "",
                quote: str = "") -> Verdict:
    """A claim that ``effect`` is positive (``direction=+1``) or negative (``-1``)."""
    if direction not in (1, -1):
        raise ValueError(f"direction must be +1 or -1, not {direction!r}")
    if effect.n_min < MIN_RUNS:
        extra = f"fewer than {MIN_RUNS} runs an arm"
        return Verdict(NOT_RESOLVED, claim, (effect,), "; ".join(x for x in (note, extra) if x), profile, quote)
    if effect.low > 0 or effect.high < 0:
        with_claim = (effect.low > 0) == (direction > 0)
        return Verdict(SUPPORTED if with_claim else CONTRADICTED, claim, (effect,), note, profile, quote)
    return Verdict(NOT_RESOLVED, claim, (effect,), note, profile, quote)


def absent(effect: Effect, margin: float, claim: str = "", *, profile: str, note: str = "", quote: str = "") -> Verdict:
    """A claim that something does not happen ("no longer improves"): ``effect`` is the amount by
    which it would happen. Supported when the whole interval lies below ``margin``, contradicted when
    it lies above 0, not resolved otherwise (an interval around 0 that is wider than the margin)."""
    if effect.n_min < MIN_RUNS:
        return Verdict(NOT_RESOLVED, claim, (effect,), f"fewer than {MIN_RUNS} runs an arm", profile, quote)
    if effect.low > 0:
        label = CONTRADICTED
    elif effect.high < margin:
        label = SUPPORTED
    else:
        label = NOT_RESOLVED
    note = "; ".join(x for x in (note, f"margin {margin:g}") if x)
    return Verdict(label, claim, (effect,), note, profile, quote)


def sized(direction: Verdict, size: float, band: tuple[float, float], size_name: str,
          size_interval: tuple[float, float] | None = None) -> Verdict:
    """A claim that states a size: its direction verdict and the size judged apart.

    Supported when the direction is and the size's estimate lies inside ``band``; "partly
    supported" when only the direction holds; otherwise the direction's label.
    """
    ci = (f", 95 % CI [{size_interval[0]:.2f}, {size_interval[1]:.2f}]"
          if size_interval is not None and np.isfinite(size_interval[0]) else "")
    text = f"{size_name} {size:.2f}{ci} (claimed {band[0]:g}–{band[1]:g})"
    note = "; ".join(x for x in (direction.note, text) if x)
    label = direction.label
    if label == SUPPORTED and not band[0] <= size <= band[1]:
        label = PARTLY
    return replace(direction, label=label, note=note)


def combine(parts: Iterable[Verdict], claim: str = "", *, profile: str, note: str = "", quote: str = "",
            conjunction: bool = False) -> Verdict:
    """One claim over several readings or problems ("on every problem", "at 240 Hz and 20 Hz").

    Every part supported: supported; every part contradicted: contradicted; parts resolved in
    opposite directions: mixed; every part not testable: not testable; otherwise not resolved (what
    one part shows, another leaves open). A partly supported part makes the whole partly supported
    at best. With ``conjunction`` (a claim made of parts that must all hold, such as "rises and ends
    above"), one contradicted part contradicts the whole.
    """
    parts = tuple(parts)
    if not parts:
        return Verdict(NOT_TESTABLE, claim, (), note or "no records", profile, quote)
    labels = {p.label for p in parts}
    if labels == {NOT_TESTABLE}:
        label = NOT_TESTABLE
    elif labels == {SUPPORTED}:
        label = SUPPORTED
    elif labels == {CONTRADICTED} or (conjunction and CONTRADICTED in labels):
        label = CONTRADICTED
    elif (labels & {SUPPORTED, PARTLY}) and CONTRADICTED in labels or MIXED in labels:
        label = MIXED
    elif labels <= {SUPPORTED, PARTLY}:
        label = PARTLY
    else:
        label = NOT_RESOLVED
    effects = tuple(e for p in parts for e in p.effects)
    notes = list(dict.fromkeys(n for n in [note, *(p.note for p in parts)] if n))  # each note once, in order
    caveats = list(dict.fromkeys(p.caveat for p in parts if p.caveat))
    return Verdict(label, claim, effects, "; ".join(notes), profile, quote, parts, "; ".join(caveats))


def not_testable(claim: str = "", why: str = "", *, profile: str, quote: str = "",
                 effects: tuple[Effect, ...] = ()) -> Verdict:
    return Verdict(NOT_TESTABLE, claim, effects, why, profile, quote)


def unreached(arms: Mapping[str, Mapping[int, float] | Sequence[float]], threshold: float, what: str) -> str:
    """The reach rule's test: "" when some run of some arm reaches ``threshold``, else the note that
    makes a claim about reaching it not testable.

    A claim that something is (or is not, or sooner) reached says nothing at a budget where no run
    reaches it: "does not reach" cannot be told from "does not reach yet". ``arms`` are every arm of
    the figure and any positive control (an arm the thesis says does reach it at this budget)."""
    if any(np.nanmax(_values(v)) >= threshold for v in arms.values() if len(v)):
        return ""
    return (f"no run of {', '.join(arms)} reaches a {what} of {threshold:g}: at this budget \"does not reach\" "
            f"cannot be told from \"does not reach yet\"")


def never_reached(arms: Mapping[str, Mapping[int, float] | Sequence[float]], threshold: float, what: str,
                  claim: str = "", *, controls: Mapping[str, Mapping[int, float] | Sequence[float]] | None = None,
                  profile: str, note: str = "", quote: str = "") -> Verdict:
    """A claim that no arm of ``arms`` reaches ``threshold`` of ``what`` (one rule for every chapter).

    Not testable unless some run of ``arms`` or of ``controls`` reaches it (:func:`unreached`);
    otherwise each arm's mean shortfall below ``threshold`` must be clear of 0 (:func:`directional`
    on :func:`one_sample`), every arm (:func:`combine`). Runs that all score the same give no interval,
    so identical runs are never evidence on their own."""
    why = unreached({**arms, **(controls or {})}, threshold, what)
    effects = tuple(one_sample(v, f"{what} {k} − {threshold:g}", reference=threshold) for k, v in arms.items())
    if why:
        return not_testable(claim, "; ".join(x for x in (note, why) if x), profile=profile, quote=quote,
                            effects=effects)
    parts = [directional(e, -1, k, profile=profile) for k, e in zip(arms, effects, strict=True)]
    return combine(parts, claim, profile=profile, note=note, quote=quote)


def counts(verdicts: Iterable[Verdict]) -> str:
    """``2 supported, 1 not resolved`` over the labels of ``verdicts`` (in :data:`LABELS` order)."""
    labels = [v.label for v in verdicts]
    return ", ".join(f"{labels.count(k)} {k}" for k in LABELS if labels.count(k))
