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
differences); otherwise the arms are resampled apart (the effect is the difference of the means).
Either way the interval is a percentile bootstrap over runs, :data:`BOOT_REPS` resamples from a
fixed random state (:data:`RANDOM_STATE`), as rliable does, so that a redraw gives the same interval.
Why a bootstrap and not an exact sign-flip test: the reduced profiles have 3-6 runs an arm, and an
exact two-sided sign-flip test cannot reach 5 % below 6 pairs (its smallest p is 2 / 2^n), so it
would call every reduced-budget claim "not resolved" whatever the effect. The price is that a
bootstrap interval from few runs is too narrow: with n = 3 pairs it excludes 0 whenever the three
differences share a sign, which two equally good arms do with probability 1/4 (1/16 at n = 5).
That is why n is printed in every cell and why a reduced budget's verdicts say "at this budget".

A claim over runs paired by seed, the effect the mean difference of a per-run measure::

    effect = difference({0: 812.0, 1: 790.5, 2: 845.1}, {0: 701.3, 1: 760.0, 2: 699.8}, "speed C-DSAC − SAC")
    verdict = directional(effect, +1, "C-DSAC learns faster than SAC", profile="medium")
    verdict.cell()  # 'supported at this budget (speed C-DSAC − SAC +95.50, 95 % CI [...] (n = 3/3 paired))'
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

SUPPORTED = "supported"
PARTLY = "partly supported"
CONTRADICTED = "contradicted"
MIXED = "mixed"
NOT_RESOLVED = "not resolved"
NOT_TESTABLE = "not testable at this budget"
LABELS = (SUPPORTED, PARTLY, CONTRADICTED, MIXED, NOT_RESOLVED, NOT_TESTABLE)

MIN_RUNS = 3
CONFIDENCE = 0.95
BOOT_REPS = 10_000
RANDOM_STATE = 0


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

    def text(self) -> str:
        d = self.digits
        n = f"n = {self.n_a}" if self.n_b is None else f"n = {self.n_a}/{self.n_b}{' paired' if self.paired else ''}"
        if not np.isfinite(self.low):
            return f"{self.name} {self.estimate:+.{d}f} ({n}, too few runs for an interval)"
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
        return f"{head}**{self.shown_label}**" + (f" ({ev})" if ev else "")

    def __str__(self) -> str:
        return self.line()


# ---------------------------------------------------------------------------------- intervals


def _percentiles(samples: np.ndarray) -> tuple[float, float]:
    tail = (1 - CONFIDENCE) / 2
    low, high = np.quantile(samples, [tail, 1 - tail])
    return float(low), float(high)


def bootstrap_mean(values: Sequence[float], reps: int = BOOT_REPS, random_state: int = RANDOM_STATE,
                   statistic: Callable[[np.ndarray], np.ndarray] | None = None) -> tuple[float, float]:
    """95 % percentile interval of the mean of ``values`` (runs resampled with replacement)."""
    v = np.asarray(values, float)
    if v.size < 2:
        return float("nan"), float("nan")
    rng = np.random.default_rng(random_state)
    resampled = v[rng.integers(0, v.size, size=(reps, v.size))]
    return _percentiles(resampled.mean(axis=1) if statistic is None else statistic(resampled))


def bootstrap_difference(a: Sequence[float], b: Sequence[float], reps: int = BOOT_REPS,
                         random_state: int = RANDOM_STATE) -> tuple[float, float]:
    """95 % percentile interval of mean(a) − mean(b), each arm resampled apart (unpaired runs)."""
    va, vb = np.asarray(a, float), np.asarray(b, float)
    if va.size < 2 or vb.size < 2:
        return float("nan"), float("nan")
    rng = np.random.default_rng(random_state)
    da = va[rng.integers(0, va.size, size=(reps, va.size))].mean(axis=1)
    db = vb[rng.integers(0, vb.size, size=(reps, vb.size))].mean(axis=1)
    return _percentiles(da - db)


def bootstrap_ratio(a: Sequence[float], b: Sequence[float], paired: bool, reps: int = BOOT_REPS,
                    random_state: int = RANDOM_STATE) -> tuple[float, float]:
    """95 % percentile interval of mean(a) / mean(b) (a size claim such as "about twice")."""
    va, vb = np.asarray(a, float), np.asarray(b, float)
    if va.size < 2 or vb.size < 2:
        return float("nan"), float("nan")
    rng = np.random.default_rng(random_state)
    ia = rng.integers(0, va.size, size=(reps, va.size))
    ib = ia if paired else rng.integers(0, vb.size, size=(reps, vb.size))
    with np.errstate(divide="ignore", invalid="ignore"):
        return _percentiles(va[ia].mean(axis=1) / vb[ib].mean(axis=1))


# ---------------------------------------------------------------------------------- effects


def difference(a: Mapping[int, float] | Sequence[float], b: Mapping[int, float] | Sequence[float], name: str,
               paired: bool | None = None, digits: int = 2) -> Effect:
    """The effect mean(a) − mean(b) with its interval.

    ``a`` and ``b`` are per-run values, as ``{seed: value}`` or plain sequences. ``paired=None``
    pairs by seed when both are mappings with the same seeds; ``True`` insists (only the common seeds
    are used), ``False`` resamples the arms apart.
    """
    if paired is None:
        paired = isinstance(a, Mapping) and isinstance(b, Mapping) and set(a) == set(b)
    if paired:
        if not (isinstance(a, Mapping) and isinstance(b, Mapping)):
            raise ValueError("paired runs need {seed: value} mappings on both sides")
        seeds = sorted(set(a) & set(b))
        d = np.array([a[s] - b[s] for s in seeds], float)
        low, high = bootstrap_mean(d)
        est = float(d.mean()) if d.size else float("nan")
        return Effect(name, est, low, high, len(seeds), len(seeds), True, digits)
    va = np.array(list(a.values()) if isinstance(a, Mapping) else list(a), float)
    vb = np.array(list(b.values()) if isinstance(b, Mapping) else list(b), float)
    low, high = bootstrap_difference(va, vb)
    est = float(va.mean() - vb.mean()) if va.size and vb.size else float("nan")
    return Effect(name, est, low, high, int(va.size), int(vb.size), False, digits)


def one_sample(values: Mapping[int, float] | Sequence[float], name: str, reference: float = 0.0,
               digits: int = 2) -> Effect:
    """The effect mean(values) − ``reference`` with its interval (one arm against a fixed value)."""
    v = np.array(list(values.values()) if isinstance(values, Mapping) else list(values), float) - reference
    low, high = bootstrap_mean(v)
    return Effect(name, float(v.mean()) if v.size else float("nan"), low, high, int(v.size), None, False, digits)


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
    return Verdict(label, claim, effects, "; ".join(notes), profile, quote, parts)


def not_testable(claim: str = "", why: str = "", *, profile: str, quote: str = "",
                 effects: tuple[Effect, ...] = ()) -> Verdict:
    return Verdict(NOT_TESTABLE, claim, effects, why, profile, quote)


def counts(verdicts: Iterable[Verdict]) -> str:
    """``2 supported, 1 not resolved`` over the labels of ``verdicts`` (in :data:`LABELS` order)."""
    labels = [v.label for v in verdicts]
    return ", ".join(f"{labels.count(k)} {k}" for k in LABELS if labels.count(k))
