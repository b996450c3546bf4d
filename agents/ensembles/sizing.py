"""Widen a learner until its parameter count matches a target: the "one big learner" baselines.

Chapter 6 compares DDA with one CNN of about as many parameters as the ensemble, chapter 7 LSB
with one extractor + head of about as many as its ensemble; both widen the learner by one factor
and search the factor by bisection. What "widen" and "count" mean is each chapter's own.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

Config = TypeVar("Config")


def widen_to_parameters(config: Config, target: int, count: Callable[[Config], int],
                        widen: Callable[[Config, float], Config], bisection_steps: int) -> tuple[Config, float]:
    """The widening ``widen(config, f)`` whose ``count`` is closest to ``target``, and its factor f >= 1.

    f = 1 if ``config`` already has ``target`` parameters or more; otherwise f is bracketed by
    doubling, narrowed by ``bisection_steps`` halvings (the count is a step function of f, since
    widths are rounded), and the better of the bracket's two ends is returned.
    """
    def at(f: float) -> int:
        return count(widen(config, f))

    if count(config) >= target:
        return config, 1.0
    lo, hi = 1.0, 2.0
    while at(hi) < target:
        lo, hi = hi, hi * 2
    for _ in range(bisection_steps):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if at(mid) < target else (lo, mid)
    best = min((lo, hi), key=lambda f: abs(at(f) - target))
    return widen(config, best), best
