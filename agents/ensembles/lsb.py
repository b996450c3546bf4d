"""Latent Space Boosting (thesis chapter 7, Algorithm 7.1).

An ensemble of feature extractors ("latent space base learners") g_1, ..., g_Q whose latent
features are concatenated and fed to a combination MLP phi_hat (Figure 7.1):

    f_hat(x) = phi_hat(g_1(x), ..., g_Q(x)),    f(x) = argmax_m f_hat_m(x).

Algorithm 7.1 as implemented by :class:`LatentSpaceBoosting`:

1. partition the training set T into p disjoint subsets S_1, ..., S_p (:func:`partition`);
2. on every S_j fit an extractor g with its own head phi_tilde, f = phi_tilde o g, by minimising
   the cross-entropy (7.2) (:func:`fit_latent_learner`); the extractor joins G, the head is used
   only for fitting;
3. fit the combination MLP on the concatenated latent features of all of T with every extractor
   frozen (7.4) (:func:`fit_combiner`);
4. S = the training points the current ensemble misclassifies (:func:`misclassified_indices`);
5. fit a new extractor + head on S with the diversity term of (7.3) and add it to G;
6. refit the combination MLP on all of T (a fresh MLP, extractors frozen);
7. repeat 4-6 until ``max_learners`` extractors, no misclassified training point is left, or the
   validation accuracy has not improved for ``patience`` added learners.

Readings of the thesis chosen here (the chapter does not fix them):

* **The diversity term of (7.3).** (7.3) minimises ``sum_S L(f(x, w), y) - delta ||w_bar(G) - w||^2``.
  ``w`` is the parameter vector of the new learner being fitted, ``w_bar(G)`` the element-wise
  mean of the parameter vectors of all extractors already in G (the p initial ones and every
  diverse one added so far; they share one architecture, so the mean is taken tensor by tensor).
  The sign is the thesis's: the term is *subtracted* from a loss that is minimised, so a larger
  distance lowers the objective and the new learner is pushed *away* from the ensemble's average.
  Its gradient with respect to w is ``-2 delta (w - w_bar)`` (:func:`diversity_term`); w_bar is a
  constant (the earlier learners are not refitted). By default w and w_bar are the extractor's
  parameters only, because G is a set of transformations g and the heads never enter the
  ensemble; ``diversity_params="all"`` includes the heads (every learner has one) as well.
  The term is unbounded below; the finite number of epochs is what bounds the drift.
* **Scale of delta.** The loss is the mini-batch *mean* of the cross-entropy, as usual for SGD,
  and the diversity term is added once per step; ``delta`` here therefore equals the thesis's
  delta times |S| (the sum in (7.3) is |S| times the mean). ``diversity_norm="mean"`` divides the
  squared distance by the number of parameters so that one delta suits extractors of any size;
  the default ``"sum"`` is the plain squared norm of (7.3). ``delta = 0`` is the ablation (no
  diversity term; the new learner is then fitted on S alone, as in steps 4-5 without (7.3)).
* **The new learner starts from a fresh random initialisation**, not from w_bar (at w_bar the
  term's gradient vanishes).
* **Partition**: a seeded random split into p parts of (almost) equal size; ``"stratified"`` deals
  every class out evenly instead.
* **Stopping on validation data**: after each added learner the validation accuracy is compared
  with the best so far; ``patience`` added learners without an improvement of more than
  ``min_improvement`` stop the loop, and with ``restore_best`` the ensemble is cut back to the
  size with the best validation accuracy (earliest on ties). Without validation data the loop
  runs to ``max_learners`` (or until no training point is misclassified).
* **Combination layer**: refitted from a fresh initialisation after every added learner (Figure
  7.1, "retrain the classifier on the new G"). The extractors are frozen by computing their
  latent features once under ``torch.no_grad`` and training only the MLP on them; their
  parameters also have ``requires_grad`` switched off once they are in G.

Everything runs on the CPU in the calling thread (no data-loader workers); set
``torch.set_num_threads`` as the caller sees fit. All randomness (initialisations, mini-batch
orders, the partition) derives from ``LSBConfig.seed``, so a fit is repeatable.
"""

from __future__ import annotations

import copy
import time
from dataclasses import asdict, dataclass, field
from typing import Sequence

import numpy as np
import torch
from torch import nn

from agents.ensembles.learners import ACTIVATIONS, LearnerConfig, VGGNet, count_parameters

EXTRACTORS = ("cnn", "mlp")
PARTITIONS = ("random", "stratified")
DIVERSITY_PARAMS = ("extractor", "all")
DIVERSITY_NORMS = ("sum", "mean")
# roles in the seed derivation (one stream per model so that adding a learner changes nothing else)
_ROLE_PARTITION, _ROLE_INITIAL, _ROLE_DIVERSE, _ROLE_COMBINER, _ROLE_SINGLE = range(5)


def _positive_int(name: str, v) -> None:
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
            _positive_int(name, getattr(self, name))
        if self.diverse_epochs is not None:
            _positive_int("diverse_epochs", self.diverse_epochs)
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


# ----------------------------------------------------------------------------------- data checks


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


def partition(y: np.ndarray, p: int, seed: int, method: str = "random") -> list[np.ndarray]:
    """Split the indices 0..N-1 into p disjoint, non-empty, sorted parts of (almost) equal size.

    ``method="random"``: a seeded permutation cut into p pieces; ``"stratified"``: every class's
    points (in seeded random order) are dealt round-robin, continuing where the previous class
    stopped, so every part gets its share of every class.
    """
    _positive_int("p", p)
    if method not in PARTITIONS:
        raise ValueError(f"partition must be one of {PARTITIONS}; got {method!r}")
    y = np.asarray(y)
    if p > len(y):
        raise ValueError(f"p = {p} subsets need at least p training points; got {len(y)}")
    rng = np.random.default_rng(seed)
    if method == "random":
        parts = np.array_split(rng.permutation(len(y)), p)
    else:
        order = np.concatenate([rng.permutation(np.flatnonzero(y == c)) for c in np.unique(y)])
        parts = [order[j::p] for j in range(p)]
    return [np.sort(part) for part in parts]


def misclassified_indices(predictions: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Sorted indices j with predictions[j] != y[j] (step 4 of Algorithm 7.1)."""
    predictions = np.asarray(predictions)
    y = np.asarray(y)
    if predictions.shape != y.shape:
        raise ValueError(f"predictions and labels must have the same shape; got {predictions.shape} and {y.shape}")
    return np.flatnonzero(predictions != y)


# -------------------------------------------------------------------------------------- models


def _channels_last(x: torch.Tensor) -> torch.Tensor:
    # CPU max-pooling is much faster on channels-last tensors (see learners._channels_last)
    return x.contiguous(memory_format=torch.channels_last) if x.ndim == 4 else x


def _mlp(dims: Sequence[int], activation: str, last_activation: bool) -> list[nn.Module]:
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(dims[:-1], dims[1:])):
        layers.append(nn.Linear(a, b))
        if i < len(dims) - 2 or last_activation:
            layers.append(ACTIVATIONS[activation]())
    return layers


def build_extractor(in_shape: tuple[int, int, int], config: LSBConfig) -> nn.Sequential:
    """The transformation g: images (N, C, H, W) -> latent features (N, latent_dim).

    The convolution stack is the chapter 6 learner's (:class:`VGGNet`'s ``features``), so the
    architectures of the two chapters line up.
    """
    layers: list[nn.Module] = []
    if config.extractor == "cnn":
        cnn = VGGNet(in_shape, LearnerConfig(conv_layers=config.conv_layers, filter_size=config.filter_size,
                                            pool_size=config.pool_size, fc_layers=(1,),
                                            activation=config.activation, last_activation=config.activation))
        with torch.no_grad():
            flat = int(np.prod(cnn.features(torch.zeros(1, *in_shape)).shape[1:]))
        layers += [cnn.features, nn.Flatten()]
        dims = [flat, config.latent_dim]
    else:
        layers.append(nn.Flatten())
        dims = [int(np.prod(in_shape)), *config.mlp_layers, config.latent_dim]
    layers += _mlp(dims, config.activation, last_activation=True)
    return nn.Sequential(*layers)


def build_head(n_classes: int, config: LSBConfig) -> nn.Sequential:
    """The head phi_tilde of one learner: latent features -> M logits."""
    return nn.Sequential(*_mlp([config.latent_dim, *config.head_layers, n_classes], config.activation, False))


def build_combiner(n_extractors: int, n_classes: int, config: LSBConfig) -> nn.Sequential:
    """The combination MLP phi_hat: Q * latent_dim concatenated features -> M logits."""
    return nn.Sequential(*_mlp([n_extractors * config.latent_dim, *config.combiner_layers, n_classes],
                               config.activation, False))


def _params(module: nn.Module) -> list[torch.Tensor]:
    return list(module.parameters())


def mean_parameters(modules: Sequence[nn.Module]) -> list[torch.Tensor]:
    """w_bar(G): element-wise mean of the parameters of equally shaped modules (detached)."""
    if not modules:
        raise ValueError("the mean parameters need at least one learner")
    groups = [_params(m) for m in modules]
    shapes = [[t.shape for t in g] for g in groups]
    if any(s != shapes[0] for s in shapes):
        raise ValueError("all learners must share one architecture to average their parameters")
    return [torch.stack([g[i].detach() for g in groups]).mean(0) for i in range(len(groups[0]))]


def diversity_term(params: Sequence[torch.Tensor], reference: Sequence[torch.Tensor], delta: float,
                   norm: str = "sum") -> torch.Tensor:
    """The diversity term of (7.3), ``-delta * ||w_bar - w||^2``, differentiable in ``params`` (w).

    ``reference`` is w_bar (constants). With ``norm="mean"`` the squared distance is divided by
    the number of parameters. Adding this to a minimised loss pushes w away from w_bar; its
    gradient is ``-2 delta (w - w_bar)`` (divided by the parameter count for ``"mean"``).
    """
    params = list(params)
    reference = list(reference)
    if len(params) != len(reference) or any(p.shape != r.shape for p, r in zip(params, reference)):
        raise ValueError("params and reference must be matching lists of tensors")
    if norm not in DIVERSITY_NORMS:
        raise ValueError(f"diversity_norm must be one of {DIVERSITY_NORMS}; got {norm!r}")
    if not np.isfinite(delta) or delta < 0:
        raise ValueError(f"delta must be a finite number >= 0; got {delta!r}")
    sq = sum(((p - r.to(p.dtype)) ** 2).sum() for p, r in zip(params, reference))
    if norm == "mean":
        sq = sq / sum(p.numel() for p in params)
    return -float(delta) * sq


def squared_distance(module: nn.Module, reference: Sequence[torch.Tensor]) -> float:
    """||w_bar - w||^2 of a module's parameters (for the records)."""
    with torch.no_grad():
        return float(sum(((p - r) ** 2).sum() for p, r in zip(_params(module), reference)))


@dataclass
class LatentLearner:
    """A fitted latent space base learner: extractor g and head phi_tilde (f = phi_tilde o g)."""

    extractor: nn.Sequential
    head: nn.Sequential
    kind: str  # "initial", "diverse" or "single"
    n_fit: int  # points it was fitted on
    loss_history: list[float] = field(default_factory=list)  # mean objective per epoch
    distance_to_mean: float | None = None  # ||w_bar - w||^2 after fitting (diverse learners)

    @property
    def n_extractor_parameters(self) -> int:
        return sum(p.numel() for p in self.extractor.parameters())

    @property
    def n_head_parameters(self) -> int:
        return sum(p.numel() for p in self.head.parameters())

    @property
    def n_parameters(self) -> int:
        """Extractor plus head: the size of this learner as a stand-alone classifier."""
        return self.n_extractor_parameters + self.n_head_parameters

    @torch.no_grad()
    def latent(self, x: np.ndarray, batch_size: int = 512) -> np.ndarray:
        """g(x) as float32 (N, latent_dim)."""
        return _batched(self.extractor, x, batch_size)

    @torch.no_grad()
    def predict(self, x: np.ndarray, batch_size: int = 512) -> np.ndarray:
        """argmax of phi_tilde(g(x)): the learner's own class predictions."""
        self.head.eval()
        z = torch.from_numpy(self.latent(x, batch_size))
        return self.head(z).argmax(1).numpy()


@torch.no_grad()
def _batched(module: nn.Module, x: np.ndarray, batch_size: int) -> np.ndarray:
    module.eval()
    out = [module(_channels_last(torch.as_tensor(x[i:i + batch_size], dtype=torch.float32)))
           for i in range(0, len(x), batch_size)]
    return torch.cat(out).numpy()


def fit_latent_learner(x: np.ndarray, y: np.ndarray, n_classes: int, config: LSBConfig, seed: int, *,
                       reference: Sequence[torch.Tensor] | None = None, delta: float = 0.0,
                       epochs: int | None = None, kind: str = "initial") -> LatentLearner:
    """Fit extractor + head on (x, y): (7.2), or (7.3) when ``reference`` (w_bar) is given.

    The objective per mini-batch is the mean cross-entropy plus :func:`diversity_term` of the
    parameters named by ``config.diversity_params``. ``seed`` sets the initialisation and the
    mini-batch order; ``epochs`` defaults to ``config.epochs``.
    """
    x, y = check_data(x, y, "x", n_classes)
    epochs = config.epochs if epochs is None else epochs
    _positive_int("epochs", epochs)
    gen = torch.Generator().manual_seed(int(seed))
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        extractor = build_extractor(tuple(x.shape[1:]), config)
        head = build_head(n_classes, config)
    extractor = extractor.to(memory_format=torch.channels_last)
    diverse = reference is not None
    div_params = _params(extractor) + (_params(head) if config.diversity_params == "all" else [])
    if diverse and len(reference) != len(div_params):
        raise ValueError(f"reference has {len(reference)} tensors; the learner's diversity parameters "
                         f"({config.diversity_params!r}) have {len(div_params)}")
    xt = _channels_last(torch.from_numpy(x))
    yt = torch.from_numpy(y)
    opt = torch.optim.Adam(_params(extractor) + _params(head), lr=config.learning_rate)
    ce = nn.CrossEntropyLoss()
    history = []
    extractor.train()
    head.train()
    for _ in range(epochs):
        order = torch.randperm(len(xt), generator=gen)
        total = 0.0
        for i in range(0, len(order), config.batch_size):
            b = order[i:i + config.batch_size]
            loss = ce(head(extractor(xt[b])), yt[b])
            if diverse and delta > 0:
                loss = loss + diversity_term(div_params, reference, delta, config.diversity_norm)
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(b)
        history.append(total / len(order))
    extractor.eval()
    head.eval()
    dist = None
    if diverse:
        with torch.no_grad():
            dist = float(sum(((p - r) ** 2).sum() for p, r in zip(div_params, reference)))
    return LatentLearner(extractor, head, kind, len(x), history, dist)


def freeze(module: nn.Module) -> nn.Module:
    """Switch off gradients of a module's parameters and put it in eval mode."""
    for p in module.parameters():
        p.requires_grad_(False)
    return module.eval()


def latent_features(extractors: Sequence[nn.Module], x: np.ndarray, batch_size: int = 512) -> np.ndarray:
    """The concatenation (g_1(x), ..., g_Q(x)) as float32 (N, Q * latent_dim), without gradients."""
    if not extractors:
        raise ValueError("latent features need at least one extractor")
    return np.concatenate([_batched(g, x, batch_size) for g in extractors], axis=1)


def fit_combiner(features: np.ndarray, y: np.ndarray, n_extractors: int, n_classes: int, config: LSBConfig,
                 seed: int) -> nn.Sequential:
    """Fit the combination MLP (7.4) on precomputed latent features of all of T.

    The extractors do not take part (their features are fixed inputs), which is what freezing
    them in (7.4) amounts to.
    """
    features = np.asarray(features, dtype=np.float32)
    if features.ndim != 2 or features.shape[1] != n_extractors * config.latent_dim or len(features) != len(y):
        raise ValueError(f"features must be (N, {n_extractors} * {config.latent_dim}) with N = len(y) = {len(y)}; "
                         f"got {features.shape}")
    gen = torch.Generator().manual_seed(int(seed))
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        combiner = build_combiner(n_extractors, n_classes, config)
    zt = torch.from_numpy(features)
    yt = torch.as_tensor(np.asarray(y), dtype=torch.int64)
    opt = torch.optim.Adam(combiner.parameters(), lr=config.combiner_learning_rate)
    ce = nn.CrossEntropyLoss()
    combiner.train()
    for _ in range(config.combiner_epochs):
        order = torch.randperm(len(zt), generator=gen)
        for i in range(0, len(order), config.combiner_batch_size):
            b = order[i:i + config.combiner_batch_size]
            loss = ce(combiner(zt[b]), yt[b])
            opt.zero_grad()
            loss.backward()
            opt.step()
    return combiner.eval()


def fit_single_learner(x: np.ndarray, y: np.ndarray, config: LSBConfig, n_classes: int | None = None,
                       seed: int | None = None) -> LatentLearner:
    """One extractor + head fitted on all of (x, y) with (7.2): the single-learner baseline."""
    x, y = check_data(x, y, "x")
    n_classes = int(y.max()) + 1 if n_classes is None else n_classes
    seed = derive_seed(config.seed, _ROLE_SINGLE) if seed is None else seed
    return fit_latent_learner(x, y, n_classes, config, seed, kind="single")


# ------------------------------------------------------------------------------------ algorithm


@dataclass
class StepRecord:
    """The ensemble after one extractor was added (or after the p initial ones)."""

    n_learners: int
    added: str  # "initial" (the p learners of steps 1-3) or "diverse"
    train_accuracy: float
    val_accuracy: float | None
    n_parameters: int  # extractors + combination MLP (heads are fitting aids only)
    n_extractor_parameters: int
    n_combiner_parameters: int
    working_set_size: int  # |S_j| summed for the initial step, |S| for a diverse learner
    learner_accuracy_on_working_set: float  # the new learner's own head on what it was fitted on
    distance_to_mean: float | None  # ||w_bar - w||^2 of a diverse learner after fitting
    seconds: float

    def to_dict(self) -> dict:
        return asdict(self)


class LatentSpaceBoosting:
    """Latent Space Boosting (Algorithm 7.1); see the module docstring for the readings taken.

    >>> model = LatentSpaceBoosting(LSBConfig(p=2, max_learners=4)).fit(x, y, x_val, y_val)
    >>> model.predict(x_test), model.history  # one StepRecord per ensemble size

    After :meth:`fit`:

    * ``learners``: every fitted :class:`LatentLearner` in order of addition (also those cut
      off by ``restore_best``); the ensemble uses the first ``n_learners`` extractors;
    * ``combiners[Q]``: the combination MLP fitted for the first Q extractors, so that
      ``predict(x, n_learners=Q)`` evaluates any intermediate ensemble;
    * ``working_sets``: the training indices each learner was fitted on (the p subsets, then
      each misclassified set S);
    * ``history``: :class:`StepRecord` per ensemble size, ``stop_reason`` and ``best_n_learners``.
    """

    def __init__(self, config: LSBConfig | None = None, **overrides):
        if config is None:
            config = LSBConfig(**overrides)
        elif overrides:
            config = LSBConfig(**{**config.to_dict(), **overrides})
        if not isinstance(config, LSBConfig):
            raise ValueError(f"config must be an LSBConfig; got {type(config).__name__}")
        self.config = config
        self._reset()

    def _reset(self) -> None:
        self.learners: list[LatentLearner] = []
        self.combiners: dict[int, nn.Sequential] = {}
        self.working_sets: list[np.ndarray] = []
        self.history: list[StepRecord] = []
        self.n_learners = 0
        self.n_classes: int | None = None
        self.input_shape: tuple[int, ...] | None = None
        self.stop_reason: str | None = None
        self.best_n_learners: int | None = None

    # --------------------------------------------------------------------------- fitting

    def fit(self, x, y, x_val=None, y_val=None, n_classes: int | None = None, on_step=None) -> "LatentSpaceBoosting":
        """Run Algorithm 7.1 on the training set (x, y); (x_val, y_val) drives early stopping.

        x: images (N, C, H, W); y: class indices 0..M-1 (M = ``n_classes``, else the largest
        label seen in y or y_val plus one). ``on_step(record, model)``, when given, is called after
        every ensemble size is recorded in :attr:`history` (for progress and per-size logging).
        """
        cfg = self.config
        x, y = check_data(x, y, "x")
        has_val = x_val is not None or y_val is not None
        if has_val:
            if x_val is None or y_val is None:
                raise ValueError("give both x_val and y_val, or neither")
            x_val, y_val = check_data(x_val, y_val, "x_val")
            if x_val.shape[1:] != x.shape[1:]:
                raise ValueError(f"x_val images must have the training images' shape {x.shape[1:]}; "
                                 f"got {x_val.shape[1:]}")
        seen = max(int(y.max()), int(y_val.max()) if has_val else 0) + 1
        if n_classes is None:
            n_classes = seen
        _positive_int("n_classes", n_classes)
        if n_classes < 2 or seen > n_classes:
            raise ValueError(f"n_classes must be >= 2 and cover every label (largest + 1 = {seen}); got {n_classes}")
        if len(x) < cfg.p:
            raise ValueError(f"p = {cfg.p} subsets need at least p training points; got {len(x)}")
        self._reset()
        self._on_step = on_step
        self.n_classes = n_classes
        self.input_shape = tuple(x.shape[1:])

        # steps 1-3
        t0 = time.perf_counter()
        parts = partition(y, cfg.p, derive_seed(cfg.seed, _ROLE_PARTITION), cfg.partition)
        own_correct = 0
        for j, idx in enumerate(parts):
            learner = fit_latent_learner(x[idx], y[idx], n_classes, cfg, derive_seed(cfg.seed, _ROLE_INITIAL, j),
                                         kind="initial")
            self._add(learner, idx)
            own_correct += int((learner.predict(x[idx]) == y[idx]).sum())
        feats = latent_features([lr.extractor for lr in self.learners], x)
        feats_val = latent_features([lr.extractor for lr in self.learners], x_val) if has_val else None
        self._refit(feats, y)
        pred = self._predict_features(feats)
        self._record("initial", pred, y, feats_val, y_val, len(x), own_correct / len(x), None, t0)
        best_val = self.history[-1].val_accuracy
        self.best_n_learners, stale = cfg.p, 0
        self.stop_reason = "max_learners"

        # steps 4-7
        while len(self.learners) < cfg.max_learners:
            t0 = time.perf_counter()
            S = misclassified_indices(pred, y)
            if len(S) == 0:
                self.stop_reason = "no_misclassified"
                break
            which = "all" if cfg.diversity_params == "all" else "extractor"
            modules = [lr.extractor if which == "extractor" else nn.ModuleList([lr.extractor, lr.head])
                       for lr in self.learners]
            reference = mean_parameters(modules)
            learner = fit_latent_learner(x[S], y[S], n_classes, cfg, derive_seed(cfg.seed, _ROLE_DIVERSE,
                                                                                 len(self.learners)),
                                         reference=reference, delta=cfg.delta, epochs=cfg.diverse_epochs,
                                         kind="diverse")
            self._add(learner, S)
            feats = np.concatenate([feats, learner.latent(x)], axis=1)
            if has_val:
                feats_val = np.concatenate([feats_val, learner.latent(x_val)], axis=1)
            self._refit(feats, y)
            pred = self._predict_features(feats)
            own = float(np.mean(learner.predict(x[S]) == y[S]))
            self._record("diverse", pred, y, feats_val, y_val, len(S), own, learner.distance_to_mean, t0)
            if has_val:
                v = self.history[-1].val_accuracy
                if v > best_val + cfg.min_improvement:
                    best_val, self.best_n_learners, stale = v, len(self.learners), 0
                else:
                    stale += 1
                    if stale >= cfg.patience:
                        self.stop_reason = "no_improvement"
                        break
            else:
                self.best_n_learners = len(self.learners)
        if not has_val:
            self.best_n_learners = len(self.learners)
        self.n_learners = self.best_n_learners if (has_val and cfg.restore_best) else len(self.learners)
        return self

    def _add(self, learner: LatentLearner, idx: np.ndarray) -> None:
        freeze(learner.extractor)
        freeze(learner.head)
        self.learners.append(learner)
        self.working_sets.append(np.asarray(idx))
        self.n_learners = len(self.learners)

    def _refit(self, feats: np.ndarray, y: np.ndarray) -> None:
        q = len(self.learners)
        self.combiners[q] = freeze(fit_combiner(feats, y, q, self.n_classes, self.config,
                                                derive_seed(self.config.seed, _ROLE_COMBINER, q)))

    @torch.no_grad()
    def _predict_features(self, feats: np.ndarray, q: int | None = None) -> np.ndarray:
        q = self.n_learners if q is None else q
        return self.combiners[q](torch.from_numpy(feats[:, :q * self.config.latent_dim])).argmax(1).numpy()

    def _record(self, added, pred, y, feats_val, y_val, ws, own, dist, t0) -> None:
        q = len(self.learners)
        val = None if feats_val is None else float(np.mean(self._predict_features(feats_val, q) == y_val))
        ext = sum(lr.n_extractor_parameters for lr in self.learners)
        comb = sum(p.numel() for p in self.combiners[q].parameters())
        self.history.append(StepRecord(q, added, float(np.mean(pred == y)), val, ext + comb, ext, comb,
                                       int(ws), float(own), dist, time.perf_counter() - t0))
        if getattr(self, "_on_step", None) is not None:
            self._on_step(self.history[-1], self)

    # ------------------------------------------------------------------------ prediction

    def _check_fitted(self, n_learners: int | None) -> int:
        if not self.combiners:
            raise RuntimeError("fit the model first")
        q = self.n_learners if n_learners is None else n_learners
        if q not in self.combiners:
            raise ValueError(f"n_learners must be one of the fitted ensemble sizes {sorted(self.combiners)}; got {q!r}")
        return q

    def _check_x(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=np.float32)
        if x.ndim != 4 or x.shape[1:] != self.input_shape:
            raise ValueError(f"x must be images (N, {', '.join(map(str, self.input_shape))}); got shape {x.shape}")
        return x

    def latent(self, x, n_learners: int | None = None) -> np.ndarray:
        """The concatenated latent features of the first ``n_learners`` extractors."""
        q = self._check_fitted(n_learners)
        return latent_features([lr.extractor for lr in self.learners[:q]], self._check_x(x))

    @torch.no_grad()
    def decision_function(self, x, n_learners: int | None = None) -> np.ndarray:
        """f_hat(x): the combination MLP's logits (N, M)."""
        q = self._check_fitted(n_learners)
        return self.combiners[q](torch.from_numpy(self.latent(x, q))).numpy()

    def predict(self, x, n_learners: int | None = None) -> np.ndarray:
        """f(x) = argmax_m f_hat_m(x) (step 8)."""
        return self.decision_function(x, n_learners).argmax(1)

    def score(self, x, y, n_learners: int | None = None) -> float:
        """Accuracy on (x, y)."""
        x, y = check_data(x, y, "x")
        return float(np.mean(self.predict(x, n_learners) == y))

    # ------------------------------------------------------------------------ bookkeeping

    def parameter_counts(self, n_learners: int | None = None) -> dict:
        """Parameters of every model: per extractor and head, the combination MLP, the total."""
        q = self._check_fitted(n_learners)
        used = self.learners[:q]
        ext = [lr.n_extractor_parameters for lr in used]
        comb = sum(p.numel() for p in self.combiners[q].parameters())
        return {
            "extractors": ext,
            "heads": [lr.n_head_parameters for lr in used],
            "combiner": comb,
            "single_learner": used[0].n_parameters,  # one extractor + head
            "total": sum(ext) + comb,  # what the ensemble needs at prediction time
        }

    def history_dicts(self) -> list[dict]:
        return [r.to_dict() for r in self.history]
