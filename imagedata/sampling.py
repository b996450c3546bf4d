"""Class-stratified subsets: the draws of training, validation and test images of chapters 6 and 7."""

from __future__ import annotations

import numpy as np

ROUNDINGS = ("largest_remainder", "half_even")


def class_counts(counts: np.ndarray, n: int, rounding: str = "largest_remainder") -> np.ndarray:
    """How many of ``n`` draws each class gets so that the shares of ``counts`` are kept.

    ``"largest_remainder"``: every class gets the floor of its exact share ``n * count / total``,
    the draws left over go to the largest fractional parts (an exact tie to the earlier class).
    ``"half_even"``: two classes only; the first gets its exact share rounded half to even
    (Python's ``round``), the second the rest. The two differ only when the first class's share
    is exactly k + 1/2 with k even; each is the rounding some committed records were drawn with
    (chapter 7's problems and chapter 6's binary pairs respectively), so both stay.
    """
    counts = np.asarray(counts)
    exact = counts * n / counts.sum()
    if rounding == "half_even":
        if len(counts) != 2:
            raise ValueError(f"rounding 'half_even' splits between two classes; got {len(counts)}")
        first = int(round(exact[0]))
        return np.array([first, n - first])
    if rounding != "largest_remainder":
        raise ValueError(f"unknown rounding {rounding!r}; accepted: {', '.join(ROUNDINGS)}")
    take = np.floor(exact).astype(int)
    for j in np.argsort(-(exact - take), kind="stable")[: n - take.sum()]:
        take[j] += 1
    return take


def stratified_indices(y: np.ndarray, n: int | None, rng: np.random.Generator, what: str,
                       rounding: str = "largest_remainder") -> np.ndarray:
    """n indices of ``y`` keeping the class shares (:func:`class_counts`), in random order; all if n is None.

    Each class's indices are drawn without replacement in ascending order of the class label,
    then the whole draw is shuffled. ``what`` names n in the error for a size out of range.
    """
    idx = np.arange(len(y))
    if n is None or n == len(idx):
        return rng.permutation(idx)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 0 < n <= len(idx):
        raise ValueError(f"{what} must lie in 1..{len(idx)} (the images available); got {n!r}")
    classes, counts = np.unique(y, return_counts=True)
    take = class_counts(counts, n, rounding)
    chosen = np.concatenate([rng.choice(idx[y == c], k, replace=False) for c, k in zip(classes, take)])
    return rng.permutation(chosen)
