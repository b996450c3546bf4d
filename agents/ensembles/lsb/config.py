"""Hyper-parameters of Latent Space Boosting (thesis chapter 7) and the checks every part of it shares.

:class:`LSBConfig` holds the extractor, head, combination MLP and Algorithm 7.1 settings;
:func:`derive_seed` gives every model its own random stream; :func:`check_data` validates images
and labels. Re-exported by the package :mod:`agents.ensembles.lsb`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from agents.ensembles.learners import ACTIVATIONS

EXTRACTORS = ("cnn", "mlp")
PARTITIONS = ("random", "stratified")
DIVERSITY_PARAMS = ("extractor", "all")
DIVERSITY_NORMS = ("sum", "mean")
# roles in the seed derivation (one stream per model so that adding a learner changes nothing else)
ROLE_PARTITION, ROLE_INITIAL, ROLE_DIVERSE, ROLE_COMBINER, ROLE_SINGLE = range(5)


def check_positive_int(name: str, v) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise ValueError(f"{name} must be a positive integer; got {v!r}")


def _layer_tuple(name: str, v, allow_empty: bool) -> tuple[int, ...]:
    t = tuple(v)
    if (not t and not allow_empty) or any(isinstance(c, bool) or not isinstance(c, (int, np.integer)) or c < 1
                                         for c in t):
        raise ValueError(f"{name} must be a {'' if allow_empty else 'non-empty '}sequence of positive "
                         f"integers; got {v!r}")
    return tuple(int(c) for c in t)


@dataclass(frozen=True)
class LSBConfig:
    """Hyper-parameters of Latent Space Boosting.

    Extractor (the latent space base learner g):
        extractor: ``"cnn"`` (convolution stack of the chapter 6 learners: ``conv_layers``
            channels, ``filter_size`` kernels with "same" padding, ``pool_size`` max-pooling while
            the image is large enough) or ``"mlp"`` (fully connected ``mlp_layers``); either is
            followed by a linear map to ``latent_dim`` units and ``activation``: that output is
            the latent space.
        head_layers: hidden units of the head phi_tilde between latent space and the M logits
            (empty: one linear layer).
        epochs, learning_rate, batch_size: Adam fitting of (7.2); ``diverse_epochs`` (None = the
            same) for (7.3).
    Combination MLP (7.4):
        combiner_layers: hidden units (empty: a linear layer on the concatenated features);
        combiner_epochs, combiner_learning_rate, combiner_batch_size.
    Algorithm 7.1:
        p: number of subsets of the partition (initial learners); partition: ``"random"`` or
            ``"stratified"``.
        max_learners: stop when G holds this many extractors (>= p; p = no boosting round).
        delta: weight of the diversity term of (7.3) (>= 0; 0 = ablation); diversity_params:
            ``"extractor"`` or ``"all"``; diversity_norm: ``"sum"`` or ``"mean"`` (see the module
            docstring).
        patience, min_improvement, restore_best: validation stopping rule.
        seed: the single source of randomness.
    """

    extractor: str = "cnn"
    conv_layers: tuple[int, ...] = (16, 16)
    filter_size: tuple[int, int] = (3, 3)
    pool_size: tuple[int, int] = (2, 2)
    mlp_layers: tuple[int, ...] = (64,)
    latent_dim: int = 16
    activation: str = "relu"
    head_layers: tuple[int, ...] = ()
    epochs: int = 20
    diverse_epochs: int | None = None
    learning_rate: float = 1e-3
    batch_size: int = 32
    combiner_layers: tuple[int, ...] = (64,)
    combiner_epochs: int = 20
    combiner_learning_rate: float = 1e-3
    combiner_batch_size: int = 64
    p: int = 4
    partition: str = "random"
    max_learners: int = 8
    delta: float = 0.0
    diversity_params: str = "extractor"
    diversity_norm: str = "sum"
    patience: int = 1
    min_improvement: float = 0.0
    restore_best: bool = True
    seed: int = 0

    def __post_init__(self):
        if self.extractor not in EXTRACTORS:
            raise ValueError(f"extractor must be one of {EXTRACTORS}; got {self.extractor!r}")
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {sorted(ACTIVATIONS)}; got {self.activation!r}")
        if self.partition not in PARTITIONS:
            raise ValueError(f"partition must be one of {PARTITIONS}; got {self.partition!r}")
        if self.diversity_params not in DIVERSITY_PARAMS:
            raise ValueError(f"diversity_params must be one of {DIVERSITY_PARAMS}; got {self.diversity_params!r}")
        if self.diversity_norm not in DIVERSITY_NORMS:
            raise ValueError(f"diversity_norm must be one of {DIVERSITY_NORMS}; got {self.diversity_norm!r}")
        object.__setattr__(self, "conv_layers", _layer_tuple("conv_layers", self.conv_layers, False))
        object.__setattr__(self, "mlp_layers", _layer_tuple("mlp_layers", self.mlp_layers, True))
        object.__setattr__(self, "head_layers", _layer_tuple("head_layers", self.head_layers, True))
        object.__setattr__(self, "combiner_layers", _layer_tuple("combiner_layers", self.combiner_layers, True))
        for name in ("filter_size", "pool_size"):
            v = tuple(getattr(self, name))
            if len(v) != 2:
                raise ValueError(f"{name} must be a pair of positive integers; got {getattr(self, name)!r}")
            object.__setattr__(self, name, _layer_tuple(name, v, False))
        for name in ("latent_dim", "epochs", "batch_size", "combiner_epochs", "combiner_batch_size", "p",
                     "max_learners", "patience"):
            check_positive_int(name, getattr(self, name))
        if self.diverse_epochs is not None:
            check_positive_int("diverse_epochs", self.diverse_epochs)
        if self.max_learners < self.p:
            raise ValueError(f"max_learners must be >= p (the initial learners); got max_learners="
                             f"{self.max_learners}, p={self.p}")
        for name in ("learning_rate", "combiner_learning_rate"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v <= 0:
                raise ValueError(f"{name} must be a finite number > 0; got {v!r}")
        d = self.delta
        if isinstance(d, bool) or not isinstance(d, (int, float)) or not np.isfinite(d) or d < 0:
            raise ValueError(f"delta must be a finite number >= 0; got {d!r}")
        m = self.min_improvement
        if isinstance(m, bool) or not isinstance(m, (int, float)) or not np.isfinite(m) or m < 0:
            raise ValueError(f"min_improvement must be a finite number >= 0; got {m!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer; got {self.seed!r}")

    def to_dict(self) -> dict:
        return asdict(self)


def derive_seed(seed: int, role: int, index: int = 0) -> int:
    """A 31-bit seed for one model or split, derived from the run seed, a role and an index."""
    return int(np.random.SeedSequence([int(seed), int(role), int(index)]).generate_state(1)[0] >> 1)




def check_data(x, y, name: str = "x", n_classes: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Images as float32 (N, C, H, W) and labels as int64 (N,) in 0..M-1; ValueError otherwise."""
    x = np.asarray(x)
    y = np.asarray(y)
    if x.ndim != 4 or len(x) == 0:
        raise ValueError(f"{name} must be a non-empty array of images (N, C, H, W); got shape {x.shape}")
    if not np.issubdtype(x.dtype, np.number) or not np.all(np.isfinite(x)):
        raise ValueError(f"{name} must hold finite numbers; got dtype {x.dtype}")
    if y.ndim != 1 or len(y) != len(x):
        raise ValueError(f"labels for {name} must be 1-D with one label per image ({len(x)}); got shape {y.shape}")
    if y.dtype.kind not in "iu" and not (y.dtype.kind == "f" and np.all(y == np.round(y))):
        raise ValueError(f"labels for {name} must be integer class indices; got dtype {y.dtype}")
    y = y.astype(np.int64)
    if y.min() < 0 or (n_classes is not None and y.max() >= n_classes):
        hi = "" if n_classes is None else f"..{n_classes - 1}"
        raise ValueError(f"labels for {name} must lie in 0{hi}; got values {np.unique(y)[:10].tolist()}")
    return x.astype(np.float32, copy=False), y

