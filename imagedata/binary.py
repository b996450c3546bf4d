"""Binary problems of thesis section 6.4 and the data-set dispatcher.

CIFAR-10 classes 3 (cat) vs 8 (ship) is the "easy" problem, 3 vs 2 (bird) the "hard" one; each
uses the 10,000 training images of the two classes and their 2,000 test images as validation set.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from imagedata.cifar10 import load_cifar10
from imagedata.common import DatasetNotFoundError, ImageDataset, spec_candidates
from imagedata.digits import load_digits_dataset
from imagedata.idx import load_fashion_mnist, load_mnist
from imagedata.sampling import stratified_indices

CIFAR10_PAIRS = {"easy": (3, 8), "hard": (3, 2)}
CIFAR10_PAIR_SIZES = (10_000, 2_000)  # training, validation images per problem

DATASETS = ("cifar10", "mnist", "fashion-mnist", "digits")


def load_dataset(name: str, data_dir: os.PathLike | str | None = None, *, classes=None,
                 cache_dir: os.PathLike | str | bool | None = None) -> ImageDataset:
    """Load a data set by name: "cifar10", "mnist", "fashion-mnist" or "digits"."""
    key = name.lower().replace("_", "-")
    if key in ("cifar10", "cifar-10"):
        return load_cifar10(data_dir, classes, cache_dir=cache_dir)
    if key == "mnist":
        return load_mnist(data_dir)
    if key == "fashion-mnist":
        return load_fashion_mnist(data_dir)
    if key == "digits":
        return load_digits_dataset()
    raise ValueError(f"unknown data set {name!r}; accepted: {list(DATASETS)}")


@dataclass(frozen=True)
class BinaryPair:
    """A two-class problem with labels +1 (``class_pos``) and -1 (``class_neg``)."""

    x_train: np.ndarray
    y_train: np.ndarray
    x_val: np.ndarray
    y_val: np.ndarray
    class_pos: int
    class_neg: int
    class_names: tuple[str, str]
    source: str
    train_index: np.ndarray  # rows of the data set's training split, in returned order
    val_index: np.ndarray  # rows of its test split

    @property
    def n_train(self) -> int:
        return len(self.y_train)

    @property
    def n_val(self) -> int:
        return len(self.y_val)


def binary_pair(
    dataset: ImageDataset | str,
    class_pos: int | str,
    class_neg: int | str,
    n_train: int | None = None,
    n_val: int | None = None,
    seed: int = 0,
    *,
    data_dir: os.PathLike | str | None = None,
    cache_dir: os.PathLike | str | bool | None = None,
) -> BinaryPair:
    """Binary problem ``class_pos`` (+1) vs ``class_neg`` (-1).

    Training images come from the data set's training split, validation images from its test
    split. ``n_train`` / ``n_val`` default to every image of the two classes; smaller values
    draw a class-stratified subset. The order is shuffled; everything depends only on ``seed``.

    Args:
        dataset: a loaded ImageDataset or a name for :func:`load_dataset` (then only the two
            classes are decoded).
        class_pos, class_neg: class indices or names.
    """
    if isinstance(dataset, str):
        classes = (class_pos, class_neg) if dataset.lower().replace("_", "-") in ("cifar10", "cifar-10") else None
        dataset = load_dataset(dataset, data_dir, classes=classes, cache_dir=cache_dir)
    pos, neg = dataset.class_index(class_pos), dataset.class_index(class_neg)
    if pos == neg:
        raise ValueError(f"class_pos and class_neg must differ; both are {pos} ({dataset.classes[pos]})")
    rng = np.random.default_rng(seed)

    def split(x, y, n, what):
        rows = np.flatnonzero((y == pos) | (y == neg))
        if rows.size == 0:
            raise ValueError(f"{dataset.name} has no {what} images of classes {pos} and {neg}")
        # class_pos is drawn first and gets its share rounded half to even: the draws the committed
        # chapter 6 records were made with
        pick = rows[stratified_indices(np.where(y[rows] == pos, 0, 1), n, rng, what, rounding="half_even")]
        return x[pick], np.where(y[pick] == pos, 1, -1).astype(np.int64), pick

    x_tr, y_tr, i_tr = split(dataset.x_train, dataset.y_train, n_train, "n_train")
    x_va, y_va, i_va = split(dataset.x_test, dataset.y_test, n_val, "n_val")
    return BinaryPair(x_tr, y_tr, x_va, y_va, pos, neg,
                      (dataset.classes[pos], dataset.classes[neg]), dataset.source, i_tr, i_va)


def cifar10_pair(difficulty: str = "easy", n_train: int | None = CIFAR10_PAIR_SIZES[0],
                 n_val: int | None = CIFAR10_PAIR_SIZES[1], seed: int = 0, *,
                 data_dir: os.PathLike | str | None = None,
                 cache_dir: os.PathLike | str | bool | None = None) -> BinaryPair:
    """The chapter's CIFAR-10 problems: "easy" = 3 vs 8, "hard" = 3 vs 2."""
    if difficulty not in CIFAR10_PAIRS:
        raise ValueError(f"difficulty must be one of {sorted(CIFAR10_PAIRS)}; got {difficulty!r}")
    pos, neg = CIFAR10_PAIRS[difficulty]
    return binary_pair("cifar10", pos, neg, n_train, n_val, seed, data_dir=data_dir, cache_dir=cache_dir)


def load_binary_problem(spec: dict, n_train: int | None = None, n_val: int | None = None, seed: int = 0, *,
                        data_dir: os.PathLike | str | None = None,
                        cache_dir: os.PathLike | str | bool | None = None) -> tuple[BinaryPair, dict]:
    """A binary problem described by a config mapping, with stand-ins for missing data sets.

    ``spec`` is either one data set, ``{dataset: "cifar10", classes: [3, 8], n_train: 10000,
    n_val: 2000}``, or an ordered list of them under ``candidates`` (each with its own
    ``dataset`` and ``classes``, the list's ``n_train``/``n_val`` shared): the first one found
    is used, so that e.g. MNIST falls back to Fashion-MNIST and then to scikit-learn's digits.
    ``n_train``/``n_val`` arguments override the spec's; None means every image of the two
    classes. For a stand-in (any candidate but the first) the sizes are capped at what it has.

    Returns the pair and what was used: ``{"dataset", "classes", "source", "wanted",
    "stand_in", "tried", "n_train", "n_val"}``; ``source`` names the copy (e.g.
    "CIFAR-10 (JPEG copy)") and ``tried`` the data sets that were missing, with their errors.

    Raises:
        DatasetNotFoundError: if no candidate is found (the last candidate's error).
        ValueError: for a malformed spec.
    """
    candidates = spec_candidates(spec, "binary problem")
    want_train = spec.get("n_train") if n_train is None else n_train
    want_val = spec.get("n_val") if n_val is None else n_val
    tried: list[str] = []
    last_error: Exception | None = None
    for i, cand in enumerate(candidates):
        if not isinstance(cand, dict) or "dataset" not in cand or len(cand.get("classes") or []) != 2:
            raise ValueError(f"candidate {i} must be {{dataset: name, classes: [pos, neg]}}; got {cand!r}")
        name, (pos, neg) = cand["dataset"], cand["classes"]
        key = name.lower().replace("_", "-")
        try:
            classes = (pos, neg) if key in ("cifar10", "cifar-10") else None
            ds = load_dataset(name, data_dir, classes=classes, cache_dir=cache_dir)
        except DatasetNotFoundError as exc:
            tried.append(f"{name}: {str(exc).splitlines()[0]}")
            last_error = exc
            continue
        nt, nv = want_train, want_val
        if i > 0:  # a stand-in: take at most what it has
            p_, n_ = ds.class_index(pos), ds.class_index(neg)
            have_tr = int(np.isin(ds.y_train, (p_, n_)).sum())
            have_va = int(np.isin(ds.y_test, (p_, n_)).sum())
            nt = None if nt is None or nt >= have_tr else nt
            nv = None if nv is None or nv >= have_va else nv
        pair = binary_pair(ds, pos, neg, nt, nv, seed)
        info = {"dataset": name, "classes": [pos, neg], "class_names": list(pair.class_names),
                "source": pair.source, "wanted": candidates[0]["dataset"], "stand_in": i > 0,
                "tried": tried, "n_train": pair.n_train, "n_val": pair.n_val}
        return pair, info
    raise last_error  # type: ignore[misc]
