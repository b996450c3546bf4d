"""VGG-style CNN base learners of DDA (thesis section 6.4, Tables 6.9 and 6.10).

A base learner h maps an image to a score in [-1, 1] (6.3). It is a stack of 2-D convolutions
(``conv_layers`` channels each, ``filter_size`` kernels, "same" padding), each followed by the
hidden activation and ``pool_size`` max-pooling, then fully connected layers ``fc_layers`` whose
last entry is the single output unit. The last-layer activation decides how the output reaches
[-1, 1]:

* tanh: already in [-1, 1];
* sigmoid: s in [0, 1] rescaled to 2 s - 1 (section 6.4);
* relu: clipped to [0, 1], then rescaled like sigmoid.

Two training losses:

* "bce": binary cross-entropy (6.17) on p = (h + 1) / 2 with labels (y + 1) / 2 and the clipping
  Q; minimising it maximises the log-likelihood objective of (6.11);
* "linear": the pricing objective (6.10)/(6.18), maximise sum_j u_j y_j h(x_j) with the master's
  dual weights u (uniform weights without them).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, replace

import numpy as np
import torch
from torch import nn

ACTIVATIONS = {"tanh": nn.Tanh, "sigmoid": nn.Sigmoid, "relu": nn.ReLU}
LOSSES = ("bce", "linear")
INITS = ("torch", "keras")
BCE_EPS = 1e-7  # epsilon of (6.17)


@dataclass(frozen=True)
class LearnerConfig:
    """Hyper-parameters of one CNN base learner (names follow Tables 6.9/6.10)."""

    conv_layers: tuple[int, ...] = (32, 32, 16)
    filter_size: tuple[int, int] = (2, 2)
    pool_size: tuple[int, int] = (2, 2)
    fc_layers: tuple[int, ...] = (8, 1)
    activation: str = "tanh"
    last_activation: str = "tanh"
    loss: str = "bce"
    learning_rate: float = 1e-3
    batch_size: int = 50
    epochs: int = 5  # "Episodes" in the tables
    # loss "linear" only: the first warmup_epochs of the epochs minimise the (equally weighted)
    # cross-entropy (6.17) instead, then the linear loss takes over. Not in the thesis: a learner
    # trained with the linear loss from a fresh initialisation collapses to the constant learner
    # of the weighted majority class (its tanh output saturates and its gradient vanishes), a local
    # optimum of (6.10) far below what the same network reaches from a cross-entropy start (see
    # reproductions/ch6, "Why refinement learners degenerate"). 0 = the linear loss throughout.
    warmup_epochs: int = 0
    # weight initialisation: "torch" (PyTorch's layer defaults: Kaiming-uniform weights, uniform
    # biases) or "keras" (Keras's defaults, which the thesis's TensorFlow 2.3 implementation had:
    # Glorot-uniform weights, zero biases). With a relu output unit (Table 6.10's weak learners),
    # a negative initial bias can make the unit dead on every input: a constant learner that no
    # gradient revives; zero biases start it at the kink.
    init: str = "torch"

    def __post_init__(self):
        if self.init not in INITS:
            raise ValueError(f"init must be one of {INITS}; got {self.init!r}")
        if self.activation not in ACTIVATIONS or self.last_activation not in ACTIVATIONS:
            raise ValueError(f"activation and last_activation must be one of {sorted(ACTIVATIONS)}; "
                             f"got {self.activation!r}, {self.last_activation!r}")
        if self.loss not in LOSSES:
            raise ValueError(f"loss must be one of {LOSSES}; got {self.loss!r}")
        if not self.fc_layers or self.fc_layers[-1] != 1:
            raise ValueError(f"fc_layers must end with the single output unit 1; got {self.fc_layers}")
        if self.batch_size < 1 or self.epochs < 1 or not self.learning_rate > 0:
            raise ValueError(f"batch_size, epochs must be >= 1 and learning_rate > 0; got "
                             f"{self.batch_size}, {self.epochs}, {self.learning_rate}")
        if not 0 <= self.warmup_epochs < self.epochs or (self.warmup_epochs and self.loss != "linear"):
            raise ValueError(f"warmup_epochs must lie in [0, epochs) = [0, {self.epochs}) and needs loss 'linear'; "
                             f"got {self.warmup_epochs} with loss {self.loss!r}")

    def to_dict(self) -> dict:
        return asdict(self)


# Table 6.9 (NL/LL comparison); the LL variant uses loss="linear" in the refinement phase.
TABLE_6_9_GENERATION = LearnerConfig(epochs=5)
TABLE_6_9_REFINEMENT = LearnerConfig(epochs=8)
# Table 6.10: strong and weak base learners (same for generation and refinement).
TABLE_6_10_STRONG = LearnerConfig(conv_layers=(64, 32, 32), fc_layers=(15, 1), last_activation="sigmoid",
                                  batch_size=25, epochs=7)
TABLE_6_10_WEAK = replace(TABLE_6_10_STRONG, last_activation="relu")


class VGGNet(nn.Module):
    """The CNN of a base learner; ``forward`` returns scores in [-1, 1], shape (N,)."""

    def __init__(self, in_shape: tuple[int, int, int], config: LearnerConfig):
        super().__init__()
        c, h, w = in_shape
        act = ACTIVATIONS[config.activation]
        feats: list[nn.Module] = []
        ph, pw = config.pool_size
        for channels in config.conv_layers:
            # explicit "same" padding: torch's padding="same" copies the input for even kernels
            kh, kw = config.filter_size
            pad = ((kw - 1) // 2, kw - 1 - (kw - 1) // 2, (kh - 1) // 2, kh - 1 - (kh - 1) // 2)
            feats += [nn.ZeroPad2d(pad), nn.Conv2d(c, channels, config.filter_size), act()]
            # small inputs (8x8 digits) run out of pixels before the layers run out
            if h >= ph and w >= pw:
                feats.append(nn.MaxPool2d(config.pool_size))
                h, w = h // ph, w // pw
            c = channels
        self.features = nn.Sequential(*feats)
        dims = [c * h * w, *config.fc_layers]
        head: list[nn.Module] = [nn.Flatten()]
        for i, (a, b) in enumerate(zip(dims[:-1], dims[1:])):
            head.append(nn.Linear(a, b))
            head.append(act() if i < len(dims) - 2 else ACTIVATIONS[config.last_activation]())
        self.head = nn.Sequential(*head)
        self.last_activation = config.last_activation
        if config.init == "keras":
            for m in self.modules():
                if isinstance(m, (nn.Conv2d, nn.Linear)):
                    nn.init.xavier_uniform_(m.weight)
                    nn.init.zeros_(m.bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        z = self.head(self.features(x)).squeeze(1)
        if self.last_activation == "tanh":
            return z
        if self.last_activation == "relu":
            z = z.clamp(0.0, 1.0)
        return 2.0 * z - 1.0  # [0, 1] -> [-1, 1]


def bce_loss(h: torch.Tensor, y_pm: torch.Tensor, weight: torch.Tensor | None = None) -> torch.Tensor:
    """Binary cross-entropy (6.17), averaged over the batch: labels in {-1, 1}, scores h in [-1, 1].

    ``weight``: per-point weights, scaled by :func:`fit_base_learner` to mean 1 over the whole fit
    set, so that the loss is the batch mean of ``weight * loss`` (Keras's ``sample_weight``
    reduction): a batch that holds little weight contributes little. (Dividing by the batch's own
    weight sum instead, as this function did before, gives a batch with one weighted point the
    pull of a full batch; on all of T with the duals u, zero outside R, that is most batches.)
    """
    t = (y_pm + 1.0) / 2.0  # (6.17) uses labels in {0, 1}
    q = ((h + 1.0) / 2.0).clamp(BCE_EPS, 1.0 - BCE_EPS)  # Q
    ll = t * torch.log(q + BCE_EPS) + (1.0 - t) * torch.log(1.0 - q + BCE_EPS)
    if weight is None:
        return -ll.mean()
    return -(weight * ll).mean()


def linear_loss(h: torch.Tensor, y_pm: torch.Tensor, weight: torch.Tensor | None = None) -> torch.Tensor:
    """Negative pricing objective (6.10)/(6.18), averaged over the batch: -mean_j w_j y_j h(x_j)
    with the duals u as weights, scaled to mean 1 over the fit set (see :func:`bce_loss`)."""
    if weight is None:
        return -(y_pm * h).mean()
    return -(weight * y_pm * h).mean()


def channels_last(x: torch.Tensor) -> torch.Tensor:
    """Image batches (N, C, H, W) in channels-last memory order; other tensors unchanged.

    Speed only: on CPU, max-pooling an NCHW (contiguous) tensor is ~9x slower than pooling a
    channels-last one, and it dominated fit and predict; fitting runs ~2.5x and predicting ~3x
    faster with the net and its inputs channels-last (one thread, Table 6.9 learner, CIFAR-10).
    Outputs differ from NCHW only by float rounding (~1e-5).
    """
    return x.contiguous(memory_format=torch.channels_last) if x.ndim == 4 else x


@torch.no_grad()
def forward_batches(module: nn.Module, x: np.ndarray, batch_size: int) -> torch.Tensor:
    """``module(x)`` in eval mode and without gradients, ``batch_size`` images at a time."""
    module.eval()
    return torch.cat([module(channels_last(torch.as_tensor(x[i:i + batch_size], dtype=torch.float32)))
                      for i in range(0, len(x), batch_size)])


def train_minibatches(modules: list[nn.Module], batch_loss: Callable[[torch.Tensor], torch.Tensor], n: int,
                      epochs: int, batch_size: int, learning_rate: float, generator: torch.Generator,
                      after_epoch: Callable[[int], None] | None = None) -> list[float]:
    """Adam on the parameters of ``modules`` over seeded mini-batch orders of n points.

    ``batch_loss(indices)`` returns the loss of one mini-batch; ``after_epoch(epoch)`` (1-based)
    runs after every epoch, after which the modules are put back in training mode. Returns the
    mean loss per epoch. The fitting loop of chapter 6's base learners and of chapter 7's
    extractors, heads and combination MLP.
    """
    opt = torch.optim.Adam([p for m in modules for p in m.parameters()], lr=learning_rate)
    for m in modules:
        m.train()
    history = []
    for epoch in range(1, epochs + 1):
        order = torch.randperm(n, generator=generator)
        total = 0.0
        for i in range(0, n, batch_size):
            b = order[i:i + batch_size]
            loss = batch_loss(b)
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(b)
        history.append(total / n)
        if after_epoch is not None:
            after_epoch(epoch)
            for m in modules:
                m.train()
    return history


def count_parameters(net: nn.Module) -> int:
    """Trainable parameters of a network (weights and biases)."""
    return int(sum(p.numel() for p in net.parameters() if p.requires_grad))


class BaseLearner:
    """A trained CNN with ``predict(x) -> scores in [-1, 1]``."""

    def __init__(self, net: VGGNet, config: LearnerConfig, history: list[float], n_fit: int):
        self.net = net
        self.config = config
        self.history = history  # mean training loss per epoch
        self.n_fit = n_fit  # images it was fitted on

    @property
    def n_parameters(self) -> int:
        return count_parameters(self.net)

    def predict(self, x: np.ndarray, batch_size: int = 256) -> np.ndarray:
        # float32 rounding can leave 2s-1 a hair outside [-1, 1]; the master requires the range
        return np.clip(forward_batches(self.net, x, batch_size).double().numpy(), -1.0, 1.0)


def fit_base_learner(
    x: np.ndarray,
    y: np.ndarray,
    config: LearnerConfig,
    sample_weight: np.ndarray | None = None,
    seed: int = 0,
    on_epoch: Callable[[int, VGGNet], None] | None = None,
) -> BaseLearner:
    """Train a base learner on images x (N, C, H, W) with labels y in {-1, 1}.

    Args:
        sample_weight: per-image weights (the duals u for the linear loss); None = uniform.
        seed: initialises the weights and the mini-batch order.
        on_epoch: called as ``on_epoch(epoch, net)`` after every epoch (1-based), e.g. to log
            validation errors; it must leave the network's weights alone.
    """
    x = np.asarray(x, dtype=np.float32)
    y = np.asarray(y)
    if x.ndim != 4 or len(x) != len(y) or len(x) == 0:
        raise ValueError(f"x must be (N, C, H, W) with N = len(y) > 0; got {x.shape} and {y.shape}")
    if not np.all(np.isin(y, (-1, 1))):
        raise ValueError(f"labels must be -1 or +1; got {np.unique(y)[:5].tolist()}")
    gen = torch.Generator().manual_seed(int(seed))
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        net = VGGNet(tuple(x.shape[1:]), config)
    net = net.to(memory_format=torch.channels_last)
    xt = channels_last(torch.from_numpy(x))
    yt = torch.as_tensor(y, dtype=torch.float32)
    wt = None
    if sample_weight is not None:
        w = np.asarray(sample_weight, dtype=np.float64)
        if w.shape != (len(x),) or not np.all(np.isfinite(w)) or np.any(w < 0) or not w.sum() > 0:
            raise ValueError(f"sample_weight must be {len(x)} finite non-negative values with a positive sum; "
                             f"got shape {w.shape}, sum {w.sum() if w.size else 0.0}")
        wt = torch.as_tensor(w / w.mean(), dtype=torch.float32)  # mean 1: the losses' batch means stay on scale
    def batch_loss_of(loss_fn):
        return lambda b: loss_fn(net(xt[b]), yt[b], None if wt is None else wt[b])

    # (loss, epochs) stages: the cross-entropy warm-up of a linear-loss learner, then its loss
    stages = [(bce_loss, config.warmup_epochs)] if config.warmup_epochs else []
    stages.append((bce_loss if config.loss == "bce" else linear_loss, config.epochs - config.warmup_epochs))
    history: list[float] = []
    for loss_fn, n_epochs in stages:
        done = len(history)
        history += train_minibatches([net], batch_loss_of(loss_fn), len(xt), n_epochs, config.batch_size,
                                     config.learning_rate, gen,
                                     None if on_epoch is None else (lambda epoch, d=done: on_epoch(d + epoch, net)))
    return BaseLearner(net, config, history, len(x))
