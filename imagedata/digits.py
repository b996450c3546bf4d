"""scikit-learn's 8x8 digits: 1,797 images shipped with scikit-learn, for fast tests."""

from __future__ import annotations

import numpy as np

from imagedata.common import ImageDataset

DIGITS_CLASSES = tuple(str(i) for i in range(10))
SOURCE_DIGITS = "scikit-learn digits"


def load_digits_dataset(test_fraction: float = 0.25, seed: int = 0) -> ImageDataset:
    """Digits as N x 1 x 8 x 8 float32 in [0, 1] (pixel values 0..16 divided by 16).

    The data set has no official test split; a stratified split with ``seed`` is made here.
    """
    from sklearn.datasets import load_digits
    from sklearn.model_selection import train_test_split

    if not 0.0 < test_fraction < 1.0:
        raise ValueError(f"test_fraction must lie in (0, 1); got {test_fraction!r}")
    d = load_digits()
    x = (d.images.astype(np.float32) / np.float32(16.0))[:, None]
    y = d.target.astype(np.int64)
    x_tr, x_te, y_tr, y_te = train_test_split(x, y, test_size=test_fraction, random_state=seed, stratify=y)
    return ImageDataset("digits", x_tr, y_tr, x_te, y_te, DIGITS_CLASSES, SOURCE_DIGITS, "sklearn.datasets.load_digits")
