"""The models of Latent Space Boosting (thesis chapter 7) and how each is fitted.

A latent space base learner is an extractor g (images -> latent features) with a head phi_tilde
(latent features -> class logits), fitted with (7.2), or with the diversity term of (7.3) added
(:func:`fit_latent_learner`); the combination MLP phi_hat is fitted on the concatenated latent
features of frozen extractors, (7.4) (:func:`fit_combiner`). The fitting loop and the batched
forward pass are chapter 6's (:mod:`agents.ensembles.learners`). Re-exported by the package
:mod:`agents.ensembles.lsb`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import torch
from torch import nn

from agents.ensembles.learners import (
    ACTIVATIONS,
    LearnerConfig,
    VGGNet,
    channels_last,
    forward_batches,
    train_minibatches,
)
from agents.ensembles.lsb.config import (
    DIVERSITY_NORMS,
    ROLE_SINGLE,
    LSBConfig,
    check_data,
    check_positive_int,
    derive_seed,
)


def _latent_batches(module: nn.Module, x: np.ndarray, batch_size: int) -> np.ndarray:
    return forward_batches(module, x, batch_size).numpy()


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
        return _latent_batches(self.extractor, x, batch_size)

    @torch.no_grad()
    def predict(self, x: np.ndarray, batch_size: int = 512) -> np.ndarray:
        """argmax of phi_tilde(g(x)): the learner's own class predictions."""
        self.head.eval()
        z = torch.from_numpy(self.latent(x, batch_size))
        return self.head(z).argmax(1).numpy()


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
    check_positive_int("epochs", epochs)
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
    xt = channels_last(torch.from_numpy(x))
    yt = torch.from_numpy(y)
    ce = nn.CrossEntropyLoss()

    def batch_loss(b: torch.Tensor) -> torch.Tensor:
        loss = ce(head(extractor(xt[b])), yt[b])
        if diverse and delta > 0:
            loss = loss + diversity_term(div_params, reference, delta, config.diversity_norm)
        return loss

    history = train_minibatches([extractor, head], batch_loss, len(xt), epochs, config.batch_size,
                                config.learning_rate, gen)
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
    return np.concatenate([_latent_batches(g, x, batch_size) for g in extractors], axis=1)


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
    ce = nn.CrossEntropyLoss()
    train_minibatches([combiner], lambda b: ce(combiner(zt[b]), yt[b]), len(zt), config.combiner_epochs,
                      config.combiner_batch_size, config.combiner_learning_rate, gen)
    return combiner.eval()


def fit_single_learner(x: np.ndarray, y: np.ndarray, config: LSBConfig, n_classes: int | None = None,
                       seed: int | None = None) -> LatentLearner:
    """One extractor + head fitted on all of (x, y) with (7.2): the single-learner baseline."""
    x, y = check_data(x, y, "x")
    n_classes = int(y.max()) + 1 if n_classes is None else n_classes
    seed = derive_seed(config.seed, ROLE_SINGLE) if seed is None else seed
    return fit_latent_learner(x, y, n_classes, config, seed, kind="single")
