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

import time
from dataclasses import asdict, dataclass

import numpy as np
import torch
from torch import nn

from agents.ensembles.lsb.config import (
    PARTITIONS,
    ROLE_COMBINER,
    ROLE_DIVERSE,
    ROLE_INITIAL,
    ROLE_PARTITION,
    LSBConfig,
    check_data,
    check_positive_int,
    derive_seed,
)
from agents.ensembles.lsb.learners import (
    LatentLearner,
    fit_combiner,
    fit_latent_learner,
    freeze,
    latent_features,
    mean_parameters,
)

# ------------------------------------------------------------------------------------ partition


def partition(y: np.ndarray, p: int, seed: int, method: str = "random") -> list[np.ndarray]:
    """Split the indices 0..N-1 into p disjoint, non-empty, sorted parts of (almost) equal size.

    ``method="random"``: a seeded permutation cut into p pieces; ``"stratified"``: every class's
    points (in seeded random order) are dealt round-robin, continuing where the previous class
    stopped, so every part gets its share of every class.
    """
    check_positive_int("p", p)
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

    def fit(self, x, y, x_val=None, y_val=None, n_classes: int | None = None, on_step=None) -> LatentSpaceBoosting:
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
        check_positive_int("n_classes", n_classes)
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
        parts = partition(y, cfg.p, derive_seed(cfg.seed, ROLE_PARTITION), cfg.partition)
        own_correct = 0
        for j, idx in enumerate(parts):
            learner = fit_latent_learner(x[idx], y[idx], n_classes, cfg, derive_seed(cfg.seed, ROLE_INITIAL, j),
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
            learner = fit_latent_learner(x[S], y[S], n_classes, cfg, derive_seed(cfg.seed, ROLE_DIVERSE,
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
                                                derive_seed(self.config.seed, ROLE_COMBINER, q)))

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
